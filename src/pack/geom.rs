//! Plane geometry for packing: vectors, tangency constructions and clearances.
//!
//! Everything here uses only `+ - * /` and `sqrt`, which IEEE 754 rounds correctly, so the same
//! inputs give bit-identical results on every platform.

/// A point or vector in the plane [m].
pub(crate) type Vec2 = [f64; 2];

#[inline]
pub(crate) fn sub(a: Vec2, b: Vec2) -> Vec2 {
    [a[0] - b[0], a[1] - b[1]]
}

#[inline]
pub(crate) fn add(a: Vec2, b: Vec2) -> Vec2 {
    [a[0] + b[0], a[1] + b[1]]
}

#[inline]
pub(crate) fn scale(a: Vec2, s: f64) -> Vec2 {
    [a[0] * s, a[1] * s]
}

#[inline]
pub(crate) fn dot(a: Vec2, b: Vec2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

#[inline]
pub(crate) fn cross(a: Vec2, b: Vec2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

#[inline]
pub(crate) fn norm(a: Vec2) -> f64 {
    dot(a, a).sqrt()
}

#[inline]
pub(crate) fn dist(a: Vec2, b: Vec2) -> f64 {
    norm(sub(a, b))
}

/// Something a new particle can be tangent to: a particle, the inside of a containing circle, or a
/// straight specimen edge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Tangent {
    /// Circle of centre `c` [m]; a disc of radius r touches it when `|p - c| = rho + sigma * r`.
    /// `sigma = +1`: from outside (a particle, a borehole wall); `sigma = -1`: from inside (the
    /// rim of a Brazilian disc).
    Circle { c: Vec2, rho: f64, sigma: f64 },
    /// Straight edge with inward unit normal `n`; the admissible side is `n . p >= d` [m].
    Line { n: Vec2, d: f64 },
}

impl Tangent {
    /// Particle of radius `r` at `c` seen as an obstacle.
    pub(crate) fn particle(c: Vec2, r: f64) -> Self {
        Tangent::Circle {
            c,
            rho: r,
            sigma: 1.0,
        }
    }

    /// Clearance [m] between a disc (centre `p`, radius `r`) and this object: positive = free,
    /// zero = touching, negative = overlap.
    #[inline]
    pub(crate) fn gap(&self, p: Vec2, r: f64) -> f64 {
        match *self {
            Tangent::Circle { c, rho, sigma } => {
                if sigma > 0.0 {
                    dist(p, c) - rho - r
                } else {
                    rho - r - dist(p, c)
                }
            }
            Tangent::Line { n, d } => dot(n, p) - d - r,
        }
    }

    /// Centre of a disc of radius `r` tangent to the particle (`a`, `ra`) and to this object, on
    /// `side` (+1 or -1) of the construction; `None` when the disc cannot reach both.
    pub(crate) fn tangent_with(&self, a: Vec2, ra: f64, r: f64, side: f64) -> Option<Vec2> {
        match *self {
            Tangent::Circle { c, rho, sigma } => {
                circle_intersection(a, ra + r, c, rho + sigma * r, side)
            }
            Tangent::Line { n, d } => {
                // Offset of the new centre from `a`: (r - t) along the normal, +-h along the edge.
                let t = dot(n, a) - d;
                let normal = r - t;
                let h2 = (ra + r) * (ra + r) - normal * normal;
                if h2 < 0.0 {
                    return None;
                }
                let along = side * h2.sqrt();
                let tangent_dir = [-n[1], n[0]];
                Some(add(a, add(scale(n, normal), scale(tangent_dir, along))))
            }
        }
    }
}

/// Intersection of the circle (`a`, `ra`) with the circle (`b`, `rb`): the point to the left of
/// a -> b for `side = +1`, to the right for `side = -1`. `None` if they do not meet.
pub(crate) fn circle_intersection(a: Vec2, ra: f64, b: Vec2, rb: f64, side: f64) -> Option<Vec2> {
    if ra <= 0.0 || rb <= 0.0 {
        return None;
    }
    let ab = sub(b, a);
    let d2 = dot(ab, ab);
    if d2 == 0.0 {
        return None;
    }
    let d = d2.sqrt();
    // Distance from `a` to the chord, measured along a -> b.
    let along = (d2 + ra * ra - rb * rb) / (2.0 * d);
    let mut h2 = ra * ra - along * along;
    if h2 < 0.0 {
        // Circles that just touch can come out a hair apart after rounding.
        if h2 > -1e-24 * ra * ra {
            h2 = 0.0;
        } else {
            return None;
        }
    }
    let e = scale(ab, 1.0 / d);
    let perp = [-e[1], e[0]];
    Some(add(a, add(scale(e, along), scale(perp, side * h2.sqrt()))))
}

/// Discs of radius r tangent from outside to the particle (`base`, `base_r`) and tangent to `t1`
/// and `t2` (problem of Apollonius, linearised by subtracting the tangency equations).
/// Returns up to two (centre [m], radius [m]) with r > 0.
pub(crate) fn apollonius(
    base: Vec2,
    base_r: f64,
    t1: &Tangent,
    t2: &Tangent,
) -> [Option<(Vec2, f64)>; 2] {
    // Each other tangency, relative to `base`, becomes  row . p = u + v r.
    let linear = |t: &Tangent| -> (Vec2, f64, f64) {
        match *t {
            Tangent::Circle { c, rho, sigma } => {
                let ck = sub(c, base);
                let u = 0.5 * (dot(ck, ck) + base_r * base_r - rho * rho);
                let v = base_r - sigma * rho;
                (ck, u, v)
            }
            Tangent::Line { n, d } => (n, d - dot(n, base), 1.0),
        }
    };
    let (m1, u1, v1) = linear(t1);
    let (m2, u2, v2) = linear(t2);
    let det = cross(m1, m2);
    let none = [None, None];
    if det.abs() <= 1e-12 * norm(m1) * norm(m2) {
        return none;
    }
    // p = a + b r
    let a = [
        (m2[1] * u1 - m1[1] * u2) / det,
        (m1[0] * u2 - m2[0] * u1) / det,
    ];
    let b = [
        (m2[1] * v1 - m1[1] * v2) / det,
        (m1[0] * v2 - m2[0] * v1) / det,
    ];
    // |a + b r|^2 = (base_r + r)^2
    let qa = dot(b, b) - 1.0;
    let qb = dot(a, b) - base_r; // half the linear coefficient
    let qc = dot(a, a) - base_r * base_r;
    let mut roots = [f64::NAN, f64::NAN];
    if qa.abs() <= 1e-14 * (qb.abs() + qc.abs().sqrt()) {
        if qb != 0.0 {
            roots[0] = -qc / (2.0 * qb);
        }
    } else {
        let mut disc = qb * qb - qa * qc;
        if disc < 0.0 {
            if disc > -1e-12 * qb * qb {
                disc = 0.0;
            } else {
                return none;
            }
        }
        // Stable pair of roots.
        let q = -(qb + if qb >= 0.0 { disc.sqrt() } else { -disc.sqrt() });
        if q != 0.0 {
            roots[0] = q / qa;
            roots[1] = qc / q;
        } else {
            roots[0] = 0.0;
        }
    }
    let mut out = none;
    for (slot, &r) in out.iter_mut().zip(roots.iter()) {
        if r.is_finite() && r > 0.0 {
            *slot = Some((add(base, add(a, scale(b, r))), r));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intersection_touches_both_circles() {
        let p = circle_intersection([0.0, 0.0], 2.0, [3.0, 0.0], 2.0, 1.0).unwrap();
        assert!((dist(p, [0.0, 0.0]) - 2.0).abs() < 1e-14);
        assert!((dist(p, [3.0, 0.0]) - 2.0).abs() < 1e-14);
        assert!(p[1] > 0.0);
        let q = circle_intersection([0.0, 0.0], 2.0, [3.0, 0.0], 2.0, -1.0).unwrap();
        assert!(q[1] < 0.0);
        assert!(circle_intersection([0.0, 0.0], 1.0, [3.0, 0.0], 1.0, 1.0).is_none());
    }

    #[test]
    fn apollonius_three_equal_discs() {
        // Three unit discs at the corners of an equilateral triangle of side 2: the inner
        // Soddy circle has radius 2/sqrt(3) - 1.
        let s3 = 3f64.sqrt();
        let c1 = [0.0, 0.0];
        let c2 = [2.0, 0.0];
        let c3 = [1.0, s3];
        let sols = apollonius(
            c1,
            1.0,
            &Tangent::particle(c2, 1.0),
            &Tangent::particle(c3, 1.0),
        );
        let inner = 2.0 / s3 - 1.0;
        let found = sols.iter().flatten().any(|&(p, r)| {
            (r - inner).abs() < 1e-12
                && (dist(p, c1) - 1.0 - r).abs() < 1e-12
                && (dist(p, c3) - 1.0 - r).abs() < 1e-12
        });
        assert!(found, "{sols:?}");
    }

    #[test]
    fn apollonius_with_line_and_rim() {
        // Disc tangent to a unit particle at (0,1), the line y = 0 and a unit particle at (2,1).
        let sols = apollonius(
            [0.0, 1.0],
            1.0,
            &Tangent::particle([2.0, 1.0], 1.0),
            &Tangent::Line {
                n: [0.0, 1.0],
                d: 0.0,
            },
        );
        let ok = sols.iter().flatten().any(|&(p, r)| {
            (p[0] - 1.0).abs() < 1e-12 && (p[1] - r).abs() < 1e-12 && (r - 0.25).abs() < 1e-12
        });
        assert!(ok, "{sols:?}");
        // Disc inside a rim of radius 3 at the origin, touching it and two unit particles.
        let rim = Tangent::Circle {
            c: [0.0, 0.0],
            rho: 3.0,
            sigma: -1.0,
        };
        let a = [2.0, 0.0];
        let b = [0.0, 2.0];
        let sols = apollonius(a, 1.0, &Tangent::particle(b, 1.0), &rim);
        let ok = sols.iter().flatten().any(|&(p, r)| {
            rim.gap(p, r).abs() < 1e-12
                && (dist(p, a) - 1.0 - r).abs() < 1e-12
                && (dist(p, b) - 1.0 - r).abs() < 1e-12
        });
        assert!(ok, "{sols:?}");
    }
}
