//! Boundary particles laid before the fill (thesis 2.4.1, fig 2.7 a-c and fig 5.8): corner particles,
//! rows along the specimen edges, the rim ring of a Brazilian disc and the borehole lining ring.
//!
//! A row runs from a fixed start particle to a fixed end particle. Every particle touches the
//! boundary and its predecessor; the last one gets the radius that makes it touch the end particle
//! as well, so the row is closed without gaps and the loaded surface is smooth.

use super::geom::{
    add, apollonius, circle_intersection, cross, dist, dot, norm, scale, sub, Tangent, Vec2,
};
use super::Draw;

/// One particle of a boundary row.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RowDisc {
    /// Centre [m].
    pub p: Vec2,
    /// Radius [m].
    pub r: f64,
    /// Arc-length coordinate of the centre along a straight edge [m] (unused on rings).
    pub s: f64,
}

/// The geometry a row follows.
trait RowPath {
    /// Particle of radius `r` that touches `prev` and the boundary, one step further along.
    fn next(&self, prev: RowDisc, r: f64) -> Option<RowDisc>;
    /// The one particle that touches `prev`, `end` and the boundary (any radius), if there is room.
    fn closing(&self, prev: RowDisc, end: RowDisc) -> Option<RowDisc>;
    /// How far a point lies inside the specimen, measured from this boundary [m].
    fn depth(&self, p: Vec2) -> f64;
}

/// Can an interior particle of radius `probe` reach `x`? It cannot when `x` is recessed between
/// larger neighbours `l` and `r`: a particle resting on both would stay clear of `x`, and `x`
/// would be left with only its two row contacts.
fn exposed<P: RowPath>(path: &P, l: RowDisc, x: RowDisc, r: RowDisc, probe: f64) -> bool {
    let inner = [1.0, -1.0]
        .into_iter()
        .filter_map(|side| circle_intersection(l.p, l.r + probe, r.p, r.r + probe, side))
        .max_by(|a, b| path.depth(*a).total_cmp(&path.depth(*b)));
    match inner {
        // The neighbours are too far apart for the probe to bridge them: x lies open.
        None => true,
        Some(c) => dist(c, x.p) <= x.r + probe,
    }
}

/// Row along a straight edge: centre = origin + s * along + r * inward.
struct StraightRow {
    origin: Vec2,
    along: Vec2,
    inward: Vec2,
}

impl StraightRow {
    fn at(&self, s: f64, r: f64) -> RowDisc {
        RowDisc {
            p: add(
                self.origin,
                add(scale(self.along, s), scale(self.inward, r)),
            ),
            r,
            s,
        }
    }
}

impl RowPath for StraightRow {
    fn next(&self, prev: RowDisc, r: f64) -> Option<RowDisc> {
        // Two discs resting on a line and touching each other are 2 sqrt(r1 r2) apart along it.
        Some(self.at(prev.s + 2.0 * (prev.r * r).sqrt(), r))
    }

    fn closing(&self, prev: RowDisc, end: RowDisc) -> Option<RowDisc> {
        // end.s - prev.s = 2 sqrt(r) (sqrt(prev.r) + sqrt(end.r))
        let span = end.s - prev.s;
        if span <= 0.0 {
            return None;
        }
        let root = span / (2.0 * (prev.r.sqrt() + end.r.sqrt()));
        let r = root * root;
        Some(self.at(prev.s + 2.0 * (prev.r * r).sqrt(), r))
    }

    fn depth(&self, p: Vec2) -> f64 {
        dot(sub(p, self.origin), self.inward)
    }
}

/// Ring inside a circular rim (centre `c`, radius `rim`), laid counter-clockwise.
struct RimRing {
    c: Vec2,
    rim: f64,
}

impl RowPath for RimRing {
    fn next(&self, prev: RowDisc, r: f64) -> Option<RowDisc> {
        if r >= self.rim {
            return None;
        }
        // Left of centre -> prev is the counter-clockwise intersection.
        let p = circle_intersection(self.c, self.rim - r, prev.p, prev.r + r, 1.0)?;
        Some(RowDisc { p, r, s: 0.0 })
    }

    fn closing(&self, prev: RowDisc, end: RowDisc) -> Option<RowDisc> {
        let rim = Tangent::Circle {
            c: self.c,
            rho: self.rim,
            sigma: -1.0,
        };
        let a = sub(prev.p, self.c);
        let b = sub(end.p, self.c);
        // At the start of the ring, or with half a turn or more still to go, there is plenty of
        // room: report an unbounded closing radius.
        let plenty = RowDisc {
            p: prev.p,
            r: f64::INFINITY,
            s: 0.0,
        };
        if dist(prev.p, end.p) == 0.0 || cross(a, b) <= 0.0 {
            return Some(plenty);
        }
        let mut best: Option<RowDisc> = None;
        for (p, r) in apollonius(prev.p, prev.r, &Tangent::particle(end.p, end.r), &rim)
            .into_iter()
            .flatten()
        {
            let q = sub(p, self.c);
            // Between prev and end going counter-clockwise, and really inside the rim.
            let between = cross(a, q) > 0.0 && cross(q, b) > 0.0;
            let inside = (norm(q) + r - self.rim).abs() <= 1e-9 * r;
            let larger = match &best {
                None => true,
                Some(d) => r > d.r,
            };
            if between && inside && larger {
                best = Some(RowDisc { p, r, s: 0.0 });
            }
        }
        best
    }

    fn depth(&self, p: Vec2) -> f64 {
        self.rim - dist(p, self.c)
    }
}

/// Error raised while laying a row: the row cannot be closed with radii in range.
#[derive(Debug)]
pub(crate) struct RowClosureFailed;

/// Neighbours of a row's start and end particles that lie on the adjacent rows, if laid already:
/// the corner particles must stay reachable from the interior as well.
#[derive(Clone, Copy, Default)]
struct Corners {
    before_start: Option<RowDisc>,
    after_end: Option<RowDisc>,
}

/// Lays a row from `start` (already placed) to `end` (already placed).
///
/// Radii are drawn uniformly; a draw that would leave a gap no radius in [rmin, rmax] can close is
/// replaced by the nearest radius that keeps the row closable (this is the "adjust the last two"
/// step). `fixed` are particles already laid that the row must not overlap.
#[allow(clippy::too_many_arguments)]
fn lay_row<P: RowPath>(
    path: &P,
    start: RowDisc,
    end: RowDisc,
    corners: Corners,
    fixed: &[(Vec2, f64)],
    draw: &mut Draw,
    rmin: f64,
    rmax: f64,
    overlap_tol: f64,
) -> Result<Vec<RowDisc>, RowClosureFailed> {
    // Closures here take rows by reference: rustc 1.95 can miscompile a by-value struct argument
    // of a closure that the closure modifies, writing the change back into the caller's copy
    // (rust-lang/rust#155241).
    let free_of_fixed = |q: &RowDisc, placed: &[RowDisc]| {
        fixed
            .iter()
            .all(|&(p, r)| dist(p, q.p) - r - q.r >= -overlap_tol)
            && placed
                .iter()
                .all(|d| dist(d.p, q.p) - d.r - q.r >= -overlap_tol)
    };
    // Can the gap between `from` and `end` be closed exactly with radii in [rmin, rmax]?
    // With k particles of rmax the closing radius is smallest; with k of rmin it is largest. Take
    // the fewest k for which rmax particles leave a closing radius <= rmax; the row is closable
    // iff k particles of rmin still leave a closing radius >= rmin (by continuity a mix then hits
    // both bounds).
    let closable = |from: &RowDisc| -> bool {
        let mut k = 0usize;
        let mut t = *from;
        loop {
            match path.closing(t, end) {
                Some(q) if q.r > rmax => match path.next(t, rmax) {
                    // Running into the end particle means the closing radius is below rmax.
                    Some(n) if dist(n.p, end.p) - n.r - end.r >= -overlap_tol => {
                        t = n;
                        k += 1;
                    }
                    _ => break,
                },
                _ => break,
            }
        }
        let mut t = *from;
        for _ in 0..k {
            match path.next(t, rmin) {
                Some(n) if dist(n.p, end.p) - n.r - end.r >= -overlap_tol => t = n,
                _ => return false,
            }
        }
        matches!(path.closing(t, end), Some(q) if q.r >= rmin * (1.0 - 1e-12))
    };

    if !closable(&start) {
        return Err(RowClosureFailed);
    }
    // A ring closes on its own first particle.
    let ring = dist(start.p, end.p) == 0.0;
    // Candidate radii tried after the drawn one, nearest first.
    const STEPS: usize = 32;
    let ladder: Vec<f64> = (0..=STEPS)
        .map(|k| rmin + (rmax - rmin) * (k as f64 / STEPS as f64))
        .collect();

    // Probe for recessed particles: a mid-sized interior particle must be able to reach each one.
    let probe = 0.5 * (rmin + rmax);
    let mut placed: Vec<RowDisc> = Vec::new();
    let mut prev = start;
    loop {
        match path.closing(prev, end) {
            Some(q) if q.r <= rmax => {
                let earlier = &placed[..placed.len().saturating_sub(1)];
                if q.r >= rmin * (1.0 - 1e-12) && free_of_fixed(&q, earlier) {
                    placed.push(q);
                    return Ok(placed);
                }
                return Err(RowClosureFailed);
            }
            Some(_) => {}
            None => return Err(RowClosureFailed),
        }
        let r = draw.radius();
        let mut order: Vec<f64> = ladder.clone();
        order.sort_by(|x, y| (x - r).abs().total_cmp(&(y - r).abs()).then(x.total_cmp(y)));
        let pp = if placed.len() >= 2 {
            Some(placed[placed.len() - 2])
        } else if placed.len() == 1 {
            Some(start)
        } else {
            None
        };
        // Is every particle around q reachable from the interior? Looks ahead to the closing
        // particle when q would be the last but one.
        let open_around = |q: &RowDisc| -> bool {
            let q = *q;
            let behind = match pp {
                Some(pp) => exposed(path, pp, prev, q, probe),
                None => match corners.before_start {
                    Some(b) => exposed(path, b, prev, q, probe),
                    None => true,
                },
            };
            if !behind {
                return false;
            }
            match path.closing(q, end) {
                Some(z) if z.r <= rmax => {
                    let after = if ring {
                        placed.first().copied()
                    } else {
                        corners.after_end
                    };
                    exposed(path, prev, q, z, probe)
                        && exposed(path, q, z, end, probe)
                        && match after {
                            Some(a) => exposed(path, z, end, a, probe),
                            None => true,
                        }
                }
                _ => true,
            }
        };
        let mut accepted = None;
        // First pass keeps the row free of recesses; the second only insists on closing it.
        'passes: for strict in [true, false] {
            for c in std::iter::once(r).chain(order.iter().copied()) {
                let Some(q) = path.next(prev, c) else {
                    continue;
                };
                if dist(q.p, end.p) - q.r - end.r < -overlap_tol {
                    continue;
                }
                // The predecessor is touched on purpose; check the rest.
                let earlier = &placed[..placed.len().saturating_sub(1)];
                if !free_of_fixed(&q, earlier) || !closable(&q) || (strict && !open_around(&q)) {
                    continue;
                }
                accepted = Some(q);
                break 'passes;
            }
        }
        let q = accepted.ok_or(RowClosureFailed)?;
        placed.push(q);
        prev = q;
    }
}

/// A boundary particle: centre [m], radius [m].
pub(crate) type Seed = (Vec2, f64);

/// Corner particles and the four edge rows of a `width` x `height` rectangle.
///
/// Corner particles have radius rmax: then any two row particles next to a corner are at least a
/// quarter turn apart around it and cannot overlap each other.
pub(crate) fn rectangle_rows(
    width: f64,
    height: f64,
    draw: &mut Draw,
    rmin: f64,
    rmax: f64,
    overlap_tol: f64,
) -> Result<Vec<Seed>, &'static str> {
    let rc = rmax;
    // (origin, along, inward, side length, name) in laying order: bottom, right, top, left.
    let sides: [(Vec2, Vec2, Vec2, f64, &'static str); 4] = [
        ([0.0, 0.0], [1.0, 0.0], [0.0, 1.0], width, "bottom"),
        ([width, 0.0], [0.0, 1.0], [-1.0, 0.0], height, "right"),
        ([width, height], [-1.0, 0.0], [0.0, -1.0], width, "top"),
        ([0.0, height], [0.0, -1.0], [1.0, 0.0], height, "left"),
    ];
    let corner = |k: usize| -> Vec2 {
        let (o, a, n, _, _) = sides[k];
        add(o, add(scale(a, rc), scale(n, rc)))
    };
    let mut out: Vec<Seed> = (0..4).map(|k| (corner(k), rc)).collect();
    let mut first_of_bottom: Option<RowDisc> = None;
    let mut last_of_previous: Option<RowDisc> = None;
    for (k, &(origin, along, inward, len, name)) in sides.iter().enumerate() {
        let path = StraightRow {
            origin,
            along,
            inward,
        };
        let start = RowDisc {
            p: corner(k),
            r: rc,
            s: rc,
        };
        let end_p = corner((k + 1) % 4);
        let end = RowDisc {
            p: end_p,
            r: rc,
            s: dot(sub(end_p, origin), along),
        };
        debug_assert!((end.s - (len - rc)).abs() <= 1e-9 * len);
        // Rows not laid yet are represented by the most favourable neighbour they can give a
        // corner, a particle of rmin, so that each corner stays reachable from the interior.
        let virtual_first = |j: usize| -> RowDisc {
            let (o, a, n, _, _) = sides[j % 4];
            let s = rc + 2.0 * (rc * rmin).sqrt();
            RowDisc {
                p: add(o, add(scale(a, s), scale(n, rmin))),
                r: rmin,
                s: 0.0,
            }
        };
        let virtual_last = |j: usize| -> RowDisc {
            let (o, a, n, l, _) = sides[j % 4];
            let s = l - rc - 2.0 * (rc * rmin).sqrt();
            RowDisc {
                p: add(o, add(scale(a, s), scale(n, rmin))),
                r: rmin,
                s: 0.0,
            }
        };
        let corners = Corners {
            before_start: Some(last_of_previous.unwrap_or_else(|| virtual_last(k + 3))),
            after_end: Some(if k == 3 {
                first_of_bottom.expect("bottom row laid")
            } else {
                virtual_first(k + 1)
            }),
        };
        let row = lay_row(
            &path,
            start,
            end,
            corners,
            &out,
            draw,
            rmin,
            rmax,
            overlap_tol,
        )
        .map_err(|_| name)?;
        if k == 0 {
            first_of_bottom = row.first().copied();
        }
        last_of_previous = row.last().copied();
        out.extend(row.iter().map(|d| (d.p, d.r)));
    }
    Ok(out)
}

/// Lays a fresh stretch of boundary row on `wall` between the boundary particles `a` and `b`
/// (centre [m], radius [m]), both resting on it, replacing whatever lay between them. `a_out` and
/// `b_out` are the row particles beyond `a` and `b`, kept reachable from the interior. Used by
/// the contact repair; `None` if the stretch cannot be closed.
#[allow(clippy::too_many_arguments)]
pub(crate) fn relay_stretch(
    wall: &Tangent,
    a: Seed,
    b: Seed,
    a_out: Option<Seed>,
    b_out: Option<Seed>,
    fixed: &[Seed],
    draw: &mut Draw,
    rmin: f64,
    rmax: f64,
    overlap_tol: f64,
) -> Option<Vec<Seed>> {
    // The two walls differ in the row's path and in how far along it a disc lies.
    let ends = Ends { a, b, a_out, b_out };
    let limits = (rmin, rmax, overlap_tol);
    match *wall {
        Tangent::Line { n, d } => {
            let origin = scale(n, d);
            let mut along = [-n[1], n[0]];
            if dot(sub(b.0, a.0), along) < 0.0 {
                along = scale(along, -1.0);
            }
            let path = StraightRow {
                origin,
                along,
                inward: n,
            };
            relay_on(
                &path,
                |p| dot(sub(p, origin), along),
                ends,
                fixed,
                draw,
                limits,
            )
        }
        Tangent::Circle { c, rho, sigma } if sigma < 0.0 => {
            // Rings are laid counter-clockwise: start from whichever end lies clockwise.
            let ends = if cross(sub(a.0, c), sub(b.0, c)) > 0.0 {
                ends
            } else {
                Ends {
                    a: b,
                    b: a,
                    a_out: b_out,
                    b_out: a_out,
                }
            };
            let path = RimRing { c, rim: rho };
            relay_on(&path, |_| 0.0, ends, fixed, draw, limits)
        }
        Tangent::Circle { .. } => None,
    }
}

/// The two ends of a stretch to relay and the row particles beyond them.
#[derive(Clone, Copy)]
struct Ends {
    a: Seed,
    b: Seed,
    a_out: Option<Seed>,
    b_out: Option<Seed>,
}

/// `relay_stretch` on one path: `along(p)` is how far along the path a centre `p` lies.
fn relay_on<P: RowPath>(
    path: &P,
    along: impl Fn(Vec2) -> f64,
    ends: Ends,
    fixed: &[Seed],
    draw: &mut Draw,
    (rmin, rmax, overlap_tol): (f64, f64, f64),
) -> Option<Vec<Seed>> {
    let disc = |q: Seed| RowDisc {
        p: q.0,
        r: q.1,
        s: along(q.0),
    };
    let corners = Corners {
        before_start: ends.a_out.map(disc),
        after_end: ends.b_out.map(disc),
    };
    let row = lay_row(
        path,
        disc(ends.a),
        disc(ends.b),
        corners,
        fixed,
        draw,
        rmin,
        rmax,
        overlap_tol,
    )
    .ok()?;
    Some(row.iter().map(|d| (d.p, d.r)).collect())
}

/// Ring of boundary particles inside the rim of a disc of radius `rim` centred at `c`.
pub(crate) fn rim_ring(
    c: Vec2,
    rim: f64,
    draw: &mut Draw,
    rmin: f64,
    rmax: f64,
    overlap_tol: f64,
) -> Result<Vec<Seed>, RowClosureFailed> {
    let r0 = draw.radius();
    let first = RowDisc {
        p: [c[0] + (rim - r0), c[1]],
        r: r0,
        s: 0.0,
    };
    let path = RimRing { c, rim };
    // The ring's first particle is both the start and the end of the row.
    let row = lay_row(
        &path,
        first,
        first,
        Corners::default(),
        &[],
        draw,
        rmin,
        rmax,
        overlap_tol,
    )?;
    let mut out = vec![(first.p, first.r)];
    out.extend(row.iter().map(|d| (d.p, d.r)));
    Ok(out)
}

/// Does a chain of `n` equal particles of radius `r`, resting on the outside of a circle of radius
/// `wall` and each touching the previous, reach a full turn? Uses the exact step rotation:
/// sin(step/2) = r / (wall + r).
fn ring_reaches_full_turn(wall: f64, r: f64, n: usize) -> bool {
    let (cos_t, sin_t) = ring_step(wall, r);
    let mut u: Vec2 = [1.0, 0.0];
    for _ in 0..n {
        let v = [u[0] * cos_t - u[1] * sin_t, u[0] * sin_t + u[1] * cos_t];
        // Crossing the positive x axis from below closes a turn (each step is below half a turn).
        if u[1] < 0.0 && v[1] >= 0.0 && v[0] > 0.0 {
            return true;
        }
        u = v;
    }
    false
}

/// cos and sin of the angular step between touching equal particles of radius `r` on a circle of
/// radius `wall + r`.
fn ring_step(wall: f64, r: f64) -> (f64, f64) {
    let s = r / (wall + r); // sine of the half step
    let cos_t = 1.0 - 2.0 * s * s;
    let sin_t = 2.0 * s * (1.0 - s * s).sqrt();
    (cos_t, sin_t)
}

/// Radius at which exactly `n` equal particles close a ring around a wall of radius `wall`.
fn ring_radius_for_count(wall: f64, n: usize, guess: f64) -> f64 {
    // Bracket: the angular step grows with the radius.
    let mut lo = guess;
    let mut hi = guess;
    while ring_reaches_full_turn(wall, lo, n) {
        lo *= 0.5;
    }
    while !ring_reaches_full_turn(wall, hi, n) {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if ring_reaches_full_turn(wall, mid, n) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    // `lo` leaves at most a rounding-sized gap between the last and the first particle.
    lo
}

/// Lining ring of equal particles outside a borehole wall of radius `wall` centred at `c`
/// (thesis fig 5.8). The count is the one whose exact closing radius is nearest the requested
/// `lining_radius`; returns the centres and that radius [m].
pub(crate) fn lining_ring(
    c: Vec2,
    wall: f64,
    lining_radius: f64,
    start: Vec2,
) -> Option<(Vec<Vec2>, f64)> {
    // How many whole steps of the requested radius fit in a turn?
    let mut fit = 0usize;
    let (cos_t, sin_t) = ring_step(wall, lining_radius);
    let mut u: Vec2 = [1.0, 0.0];
    loop {
        let v = [u[0] * cos_t - u[1] * sin_t, u[0] * sin_t + u[1] * cos_t];
        fit += 1;
        if u[1] < 0.0 && v[1] >= 0.0 && v[0] > 0.0 {
            break;
        }
        if fit > 1_000_000 {
            return None;
        }
        u = v;
    }
    // `fit` steps reach a full turn: `fit` particles need a smaller radius, `fit - 1` a larger.
    let mut best: Option<(usize, f64)> = None;
    for n in [fit.saturating_sub(1), fit] {
        if n < 3 {
            continue;
        }
        let r = ring_radius_for_count(wall, n, lining_radius);
        let change = (r - lining_radius).abs();
        if best.is_none_or(|(_, b)| change < (b - lining_radius).abs()) {
            best = Some((n, r));
        }
    }
    let (n, r) = best?;
    let (cos_t, sin_t) = ring_step(wall, r);
    let rho = wall + r;
    // The first particle's direction: a ring started on an axis puts a particle centre there and
    // a joint 90 degrees on (66 particles), which favours one confining direction.
    let mut u: Vec2 = scale(start, 1.0 / norm(start));
    let mut centres = Vec::with_capacity(n);
    for _ in 0..n {
        centres.push(add(c, scale(u, rho)));
        let v = [u[0] * cos_t - u[1] * sin_t, u[0] * sin_t + u[1] * cos_t];
        // Renormalise so the ring stays on the wall despite rounding in the rotations.
        u = scale(v, 1.0 / norm(v));
    }
    Some((centres, r))
}

/// Casing ring (thesis fig 6.12b): equal particles of radius `r` around a bore of radius
/// `inner`, each touching the next, leaving one slit of clear width `slit` centred on +x. The ring
/// radius is adjusted (by bisection) so that the chain closes exactly on the slit; returns the
/// centres from the particle just above the slit counter-clockwise to the one just below it, and
/// the ring radius of the centres [m].
pub(crate) fn casing_ring(c: Vec2, inner: f64, r: f64, slit: f64) -> Option<(Vec<Vec2>, f64)> {
    // Angle between touching neighbours and across the slit on a ring of radius rho.
    let step = |rho: f64| 2.0 * (r / rho).min(1.0).asin();
    let gap = |rho: f64| 2.0 * ((r + 0.5 * slit) / rho).min(1.0).asin();
    let rho0 = inner + r;
    let turn = 2.0 * std::f64::consts::PI;
    let n = ((turn - gap(rho0)) / step(rho0)).round() as usize + 1;
    if n < 6 {
        return None;
    }
    // (n - 1) step + gap decreases with rho: bisect for the closing radius.
    let closes = |rho: f64| (n - 1) as f64 * step(rho) + gap(rho) - turn;
    let (mut lo, mut hi) = (0.5 * rho0, 2.0 * rho0);
    if closes(lo) < 0.0 || closes(hi) > 0.0 {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if closes(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let rho = 0.5 * (lo + hi);
    let (a0, da) = (0.5 * gap(rho), step(rho));
    let centres = (0..n)
        .map(|k| {
            let a = a0 + k as f64 * da;
            add(c, [rho * a.cos(), rho * a.sin()])
        })
        .collect();
    Some((centres, rho))
}
