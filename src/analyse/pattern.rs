//! Fracture pattern of a sand hydraulic-fracturing run (thesis 6.2.2, 6.5): NF no fracture, SF
//! shear fracture, CE cavity expansion, LF linear fracture, BF branched fracture.
//!
//! The features come from the archive alone: the broken-bond network connected to the casing
//! slit (each bond position counted once, however often a sand bond broke and formed again), its
//! length, width, orientation, tips and branch points; the fluid-invaded region at the last flow
//! frame; the porosity change in front of the slit; and the shape of the borehole pressure-time
//! curve (fig 6.14). An ordered rule list decides; the first rule that fires names the pattern.

use super::input::Event;
use crate::config::analyse::PatternParams;
use std::collections::BTreeSet;

/// The casing ring (group 5) at one frame: centre [m], outer and inner radius [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Casing {
    pub centre: [f64; 2],
    pub outer: f64,
    pub inner: f64,
}

impl Casing {
    /// The ring's particles (their centres and radii); `None` when there are fewer than three.
    pub fn from_particles(pos: &[[f64; 2]], radius: &[f64]) -> Option<Casing> {
        if pos.len() < 3 {
            return None;
        }
        let n = pos.len() as f64;
        let c = [
            pos.iter().map(|p| p[0]).sum::<f64>() / n,
            pos.iter().map(|p| p[1]).sum::<f64>() / n,
        ];
        let (mut outer, mut inner) = (0.0f64, f64::INFINITY);
        for (p, r) in pos.iter().zip(radius) {
            let d = dist(*p, c);
            outer = outer.max(d + r);
            inner = inner.min(d - r);
        }
        Some(Casing {
            centre: c,
            outer,
            inner: inner.max(0.0),
        })
    }
    /// The slit faces +x: its mouth is on the outer surface of the ring on the +x ray.
    pub fn mouth(&self) -> [f64; 2] {
        [self.centre[0] + self.outer, self.centre[1]]
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// Crack positions with every bond counted once (a sand bond may break, form again on contact
/// and break again: its first break stands for all), in the order they first broke.
pub fn unique_cracks(events: &[Event]) -> Vec<[f64; 2]> {
    let mut seen = BTreeSet::new();
    let mut out = Vec::new();
    for e in events.iter().filter(|e| e.kind.is_crack()) {
        let j = e.j.unwrap_or(u32::MAX);
        if seen.insert((e.i.min(j), e.i.max(j))) {
            out.push([e.x, e.y]);
        }
    }
    out
}

/// Principal axes of a point set: the unit axis of largest spread `u` (pointing away from
/// `origin` on average), and the spread along `u` and across it (max minus min projection).
fn principal(points: &[[f64; 2]], origin: [f64; 2]) -> ([f64; 2], f64, f64) {
    let Some(([mx, my], theta)) = crate::stats::principal_axis(points) else {
        return ([1.0, 0.0], 0.0, 0.0);
    };
    let mut u = [theta.cos(), theta.sin()];
    if (mx - origin[0]) * u[0] + (my - origin[1]) * u[1] < 0.0 {
        u = [-u[0], -u[1]];
    }
    let v = [-u[1], u[0]];
    let (mut a0, mut a1, mut b0, mut b1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in points {
        let (dx, dy) = (p[0] - origin[0], p[1] - origin[1]);
        let a = dx * u[0] + dy * u[1];
        let b = dx * v[0] + dy * v[1];
        a0 = a0.min(a);
        a1 = a1.max(a);
        b0 = b0.min(b);
        b1 = b1.max(b);
    }
    (u, a1 - a0, b1 - b0)
}

/// The broken-bond network reachable from the slit mouth and its shape.
#[derive(Debug, Clone, Default)]
pub struct Network {
    /// Indices (into the crack list) of the slit-connected cracks.
    pub connected: Vec<usize>,
    /// Farthest reach from the mouth along the principal axis [m].
    pub length: f64,
    /// Spread along and across the principal axis, mouth included [m].
    pub extent: f64,
    pub width: f64,
    /// extent / max(width, one particle diameter).
    pub aspect: f64,
    /// Principal axis from +x, towards the fracture [deg], in (-180, 180].
    pub orientation_deg: f64,
    /// Ends of the pruned skeleton (the mouth not counted) and its junctions of three or more
    /// arms (the mouth not counted); arms at the mouth.
    pub tips: usize,
    pub branches: usize,
    pub mouth_arms: usize,
}

/// The slit-connected network: cracks linked when closer than `link`, seeded by those within
/// `seed` of the mouth. Its skeleton is the minimum spanning tree of the cracks and the mouth,
/// with every arm shorter than `min_arm` [m] that ends in a tip pruned (repeatedly, shortest
/// first), so the grains' zig-zag does not count as branching. `floor` [m] is the least width.
pub fn network(
    cracks: &[[f64; 2]],
    mouth: [f64; 2],
    link: f64,
    seed: f64,
    min_arm: f64,
    floor: f64,
) -> Network {
    // Breadth-first over a cell grid of side `link`.
    let cell = |p: [f64; 2]| ((p[0] / link).floor() as i64, (p[1] / link).floor() as i64);
    let mut grid: std::collections::BTreeMap<(i64, i64), Vec<usize>> = Default::default();
    for (k, p) in cracks.iter().enumerate() {
        grid.entry(cell(*p)).or_default().push(k);
    }
    let mut reached = vec![false; cracks.len()];
    let mut queue: std::collections::VecDeque<usize> = Default::default();
    for (k, p) in cracks.iter().enumerate() {
        if dist(*p, mouth) <= seed {
            reached[k] = true;
            queue.push_back(k);
        }
    }
    while let Some(k) = queue.pop_front() {
        let (cx, cy) = cell(cracks[k]);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for &m in grid.get(&(cx + dx, cy + dy)).into_iter().flatten() {
                    if !reached[m] && dist(cracks[k], cracks[m]) <= link {
                        reached[m] = true;
                        queue.push_back(m);
                    }
                }
            }
        }
    }
    let connected: Vec<usize> = (0..cracks.len()).filter(|&k| reached[k]).collect();
    if connected.is_empty() {
        return Network {
            aspect: f64::NAN,
            orientation_deg: f64::NAN,
            ..Network::default()
        };
    }
    let pts: Vec<[f64; 2]> = connected.iter().map(|&k| cracks[k]).collect();
    let mut with_mouth = pts.clone();
    with_mouth.push(mouth);
    let (u, extent, width) = principal(&with_mouth, mouth);
    let length = pts
        .iter()
        .map(|p| (p[0] - mouth[0]) * u[0] + (p[1] - mouth[1]) * u[1])
        .fold(0.0, f64::max);
    let (tips, branches, mouth_arms) = skeleton(&with_mouth, min_arm);
    Network {
        connected,
        length,
        extent,
        width,
        aspect: extent / width.max(floor),
        orientation_deg: u[1].atan2(u[0]).to_degrees(),
        tips,
        branches,
        mouth_arms,
    }
}

/// Tips, branch points and mouth arms of the pruned minimum spanning tree of `pts` (the last
/// point is the mouth, which is never pruned and never counted as a tip or branch).
fn skeleton(pts: &[[f64; 2]], min_arm: f64) -> (usize, usize, usize) {
    let n = pts.len();
    let root = n - 1;
    // Prim's algorithm on the complete graph, from the mouth.
    let mut adj: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    let mut best = vec![f64::INFINITY; n];
    let mut from = vec![usize::MAX; n];
    let mut done = vec![false; n];
    best[root] = 0.0;
    for _ in 0..n {
        let Some(k) = (0..n)
            .filter(|&k| !done[k])
            .min_by(|&a, &b| best[a].total_cmp(&best[b]).then(a.cmp(&b)))
        else {
            break;
        };
        done[k] = true;
        if from[k] != usize::MAX {
            adj[k].push((from[k], best[k]));
            adj[from[k]].push((k, best[k]));
        }
        for m in 0..n {
            if !done[m] {
                let d = dist(pts[k], pts[m]);
                if d < best[m] {
                    best[m] = d;
                    from[m] = k;
                }
            }
        }
    }
    let mut alive = vec![true; n];
    let degree = |adj: &Vec<Vec<(usize, f64)>>, alive: &Vec<bool>, k: usize| {
        adj[k].iter().filter(|(m, _)| alive[*m]).count()
    };
    loop {
        // Every arm from a tip to the nearest junction (or the mouth): its nodes and length.
        let mut shortest: Option<(f64, Vec<usize>)> = None;
        for leaf in 0..n {
            if !alive[leaf] || leaf == root || degree(&adj, &alive, leaf) != 1 {
                continue;
            }
            let (mut prev, mut at, mut len) = (usize::MAX, leaf, 0.0);
            let mut nodes = vec![leaf];
            let end = loop {
                let next = adj[at]
                    .iter()
                    .find(|(m, _)| alive[*m] && *m != prev)
                    .copied();
                let Some((m, d)) = next else { break None };
                len += d;
                if m == root || degree(&adj, &alive, m) >= 3 {
                    break Some(m);
                }
                if degree(&adj, &alive, m) == 1 {
                    break None; // the whole tree is one path
                }
                nodes.push(m);
                prev = at;
                at = m;
            };
            if end.is_some() && len < min_arm && shortest.as_ref().is_none_or(|(l, _)| len < *l) {
                shortest = Some((len, nodes));
            }
        }
        match shortest {
            Some((_, nodes)) => {
                for k in nodes {
                    alive[k] = false;
                }
            }
            None => break,
        }
    }
    let tips = (0..n)
        .filter(|&k| k != root && alive[k] && degree(&adj, &alive, k) == 1)
        .count();
    let branches = (0..n)
        .filter(|&k| k != root && alive[k] && degree(&adj, &alive, k) >= 3)
        .count();
    (tips, branches, degree(&adj, &alive, root))
}

/// Shape of a borehole pressure-time curve (fig 6.14).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveShape {
    /// NF: a smooth rise to a plateau.
    Smooth,
    /// CE: a sudden fall of the slope without a large drop.
    Kink,
    /// LF and BF: a peak, a drop, then a plateau.
    PeakDrop,
}

impl CurveShape {
    pub fn name(self) -> &'static str {
        match self {
            CurveShape::Smooth => "smooth",
            CurveShape::Kink => "kink",
            CurveShape::PeakDrop => "peak-drop",
        }
    }
}

/// Measures of the pressure-time curve while injecting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Curve {
    pub shape: CurveShape,
    /// Peak pressure [Pa] and its time [s].
    pub peak: f64,
    pub peak_time: f64,
    /// (peak - lowest pressure after the peak) / peak.
    pub drop: f64,
    /// Last pressure / peak.
    pub final_ratio: f64,
    /// Largest slope before over slope after on the rise, and where [s, Pa].
    pub kink_ratio: f64,
    pub kink_time: f64,
    pub kink_pressure: f64,
    /// Slope over the last tenth of the rows (at least 3) over the mean rise rate to the peak:
    /// about 1 while the pressure still climbs as before, about 0 at a plateau.
    pub end_rise: f64,
}

/// Least-squares slope of p against t over rows a..=b.
fn slope(t: &[f64], p: &[f64], a: usize, b: usize) -> f64 {
    crate::stats::slope(&t[a..=b], &p[a..=b]).unwrap_or(0.0)
}

/// The curve's shape from the rows while injecting. The kink ratio compares least-squares
/// slopes over windows of a twentieth of the rise (at least 3 rows) either side of each row of
/// the rise whose slope before is at least a fifth of the mean rise rate (so a plateau's noise
/// is not a kink); a slope after at or below zero counts as a ratio of 1000.
pub fn curve(t: &[f64], p: &[f64], peak_drop: f64, kink_ratio: f64) -> Option<Curve> {
    let n = t.len().min(p.len());
    if n < 8 {
        return None;
    }
    let k_pk = (0..n).fold(0, |b, k| if p[k] > p[b] { k } else { b });
    let peak = p[k_pk];
    if peak <= 0.0 {
        return None;
    }
    let low = p[k_pk..n].iter().copied().fold(f64::INFINITY, f64::min);
    let drop = (peak - low) / peak;
    let final_ratio = p[n - 1] / peak;
    let w = ((k_pk + 1) / 20).max(3);
    let mean_rate = if t[k_pk] > t[0] {
        (peak - p[0]) / (t[k_pk] - t[0])
    } else {
        0.0
    };
    let (mut kr, mut kt, mut kp) = (1.0, f64::NAN, f64::NAN);
    if mean_rate > 0.0 && k_pk >= 2 * w {
        for k in w..=k_pk - w {
            let before = slope(t, p, k - w, k);
            if before < 0.2 * mean_rate {
                continue;
            }
            let after = slope(t, p, k, k + w);
            let ratio = if after > before / 1000.0 {
                before / after
            } else {
                1000.0
            };
            if ratio > kr * (1.0 + 1e-9) {
                (kr, kt, kp) = (ratio, t[k], p[k]);
            }
        }
    }
    let tail = (n / 10).max(3).min(n - 1);
    let end_rise = if mean_rate > 0.0 {
        slope(t, p, n - 1 - tail, n - 1) / mean_rate
    } else {
        0.0
    };
    let shape = if drop >= peak_drop {
        CurveShape::PeakDrop
    } else if kr >= kink_ratio {
        CurveShape::Kink
    } else {
        CurveShape::Smooth
    };
    Some(Curve {
        shape,
        peak,
        peak_time: t[k_pk],
        drop,
        final_ratio,
        kink_ratio: kr,
        kink_time: kt,
        kink_pressure: kp,
        end_rise,
    })
}

/// Porosity of the disc of radius `radius` [m] centred `radius` in front of the slit mouth (so
/// it touches the casing at the mouth and holds none of it), from the particles whose centres lie
/// in it; and their number.
pub fn disc_porosity(
    pos: &[[f64; 2]],
    radius: &[f64],
    skip: &[bool],
    mouth: [f64; 2],
    r_disc: f64,
) -> (f64, usize) {
    let c = [mouth[0] + r_disc, mouth[1]];
    let (mut solid, mut n) = (0.0, 0);
    for k in 0..pos.len() {
        if !skip[k] && dist(pos[k], c) <= r_disc {
            solid += std::f64::consts::PI * radius[k] * radius[k];
            n += 1;
        }
    }
    let area = std::f64::consts::PI * r_disc * r_disc;
    ((1.0 - solid / area).max(0.0), n)
}

/// The fluid-invaded region: saturated domains above a pressure, the borehole left out.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Invaded {
    /// Apparent area [m2 per m].
    pub area: f64,
    /// Spread of the domain centroids along and across their principal axis [m].
    pub extent: f64,
    pub width: f64,
    pub aspect: f64,
    pub domains: usize,
}

/// Domains with saturation >= 0.999 and pressure >= `p_min` whose centroid lies outside the
/// borehole (farther than the casing's inner radius from its centre).
pub fn invaded(fl: &super::input::FlowFrame, casing: &Casing, p_min: f64, floor: f64) -> Invaded {
    let sel: Vec<usize> = (0..fl.pressure.len())
        .filter(|&k| {
            fl.saturation[k] >= 0.999
                && fl.pressure[k] >= p_min
                && fl.centroid[k][0].is_finite()
                && dist(fl.centroid[k], casing.centre) > casing.inner
        })
        .collect();
    let pts: Vec<[f64; 2]> = sel.iter().map(|&k| fl.centroid[k]).collect();
    let (_, extent, width) = principal(&pts, casing.mouth());
    Invaded {
        area: sel.iter().fold(0.0, |a, &k| a + fl.volume[k]),
        extent,
        width,
        aspect: if pts.is_empty() {
            f64::NAN
        } else {
            extent / width.max(floor)
        },
        domains: sel.len(),
    }
}

/// What the rules look at.
#[derive(Debug, Clone, Default)]
pub struct Features {
    /// Casing outer radius Rc and borehole radius Rb [m].
    pub casing_radius: f64,
    pub borehole_radius: f64,
    pub cracks: usize,
    pub net: Network,
    /// Direction of sigma_max from +x [deg]: 0 when confining_x >= confining_y, else 90.
    pub sigma_max_deg: f64,
    pub porosity_increase: f64,
    pub curve: Option<Curve>,
}

impl Features {
    /// Acute angle between the fracture's axis and sigma_max [deg], in [0, 90].
    pub fn angle_to_sigma_max(&self) -> f64 {
        let d = (self.net.orientation_deg - self.sigma_max_deg).rem_euclid(180.0);
        d.min(180.0 - d)
    }
}

/// One rule of the decision list.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    pub name: &'static str,
    pub pattern: &'static str,
    pub text: String,
    pub fires: bool,
}

/// The ordered rules with their thresholds filled in, each evaluated on `f`.
pub fn rules(f: &Features, s: &PatternParams) -> Vec<Rule> {
    let rc = f.casing_radius;
    let n = &f.net;
    let few = n.connected.len() < s.min_cracks as usize;
    let cavity = f.porosity_increase >= s.cavity_porosity_increase;
    let long = n.length >= s.long_fracture * rc;
    let straight = n.aspect >= s.linear_aspect;
    let shape = f.curve.map(|c| c.shape);
    let breakdown = shape == Some(CurveShape::PeakDrop);
    let angle = f.angle_to_sigma_max();
    let rb = f.borehole_radius;
    // Still climbing at the end, no drop: the run stopped before the pattern settled.
    let rising = f
        .curve
        .is_some_and(|c| c.shape != CurveShape::PeakDrop && c.end_rise >= s.rising_share);
    let rule = |name, pattern, text: String, fires| Rule {
        name,
        pattern,
        text,
        fires,
    };
    vec![
        rule(
            "R1",
            "NF",
            format!(
                "R1 NF: fewer than {} cracks connected to the slit, porosity in front of the slit up by less than {}, and the pressure no longer rising (end slope < {} of the mean rise)",
                s.min_cracks, s.cavity_porosity_increase, s.rising_share
            ),
            few && !cavity && !rising,
        ),
        rule(
            "R2",
            "CE",
            format!(
                "R2 CE: porosity in front of the slit up by at least {} and no fracture from the slit as long as {} casing radii",
                s.cavity_porosity_increase, s.long_fracture
            ),
            cavity && !long,
        ),
        rule(
            "R3",
            "LF",
            format!(
                "R3 LF: connected fracture length >= {} casing radii, aspect >= {}, no branch with arms >= {} casing radii, tips <= 2",
                s.long_fracture, s.linear_aspect, s.branch_min_length
            ),
            long && straight && n.branches == 0 && n.tips <= 2,
        ),
        rule(
            "R4",
            "BF",
            format!(
                "R4 BF: connected fracture length >= {} casing radii, branched (a junction of arms >= {} casing radii, or more than 2 tips) or curved (aspect < {})",
                s.long_fracture, s.branch_min_length, s.linear_aspect
            ),
            long && (n.branches > 0 || n.tips > 2 || !straight),
        ),
        rule(
            "R5",
            "CE",
            format!(
                "R5 CE: a kink in the pressure-time curve (slope ratio >= {}) without a drop of {} of the peak, and the connected fracture shorter than {} casing radii",
                s.kink_ratio, s.peak_drop, s.long_fracture
            ),
            shape == Some(CurveShape::Kink) && !long,
        ),
        rule(
            "R6",
            "SF",
            format!(
                "R6 SF: a short fracture from the slit ({}-{} borehole radii) at {}-{} degrees to sigma_max",
                s.shear_length_min, s.shear_length_max, s.shear_angle_min, s.shear_angle_max
            ),
            !few && n.length >= s.shear_length_min * rb
                && n.length <= s.shear_length_max * rb
                && angle >= s.shear_angle_min
                && angle <= s.shear_angle_max,
        ),
        // A breakdown with a fracture from the slit is a fracture, however short: it takes the
        // thesis class its shape is nearest to (R3's and R4's tests without their length).
        rule(
            "R3s",
            "LF",
            format!(
                "R3s LF: a breakdown (peak-drop curve) with a fracture connected to the slit ({} cracks or more) shorter than {} casing radii, straight (aspect >= {}, no branch, tips <= 2)",
                s.min_cracks, s.long_fracture, s.linear_aspect
            ),
            breakdown && !few && straight && n.branches == 0 && n.tips <= 2,
        ),
        rule(
            "R4s",
            "BF",
            format!(
                "R4s BF: a breakdown (peak-drop curve) with a fracture connected to the slit ({} cracks or more) shorter than {} casing radii, branched or curved",
                s.min_cracks, s.long_fracture
            ),
            breakdown && !few,
        ),
        rule(
            "R7",
            "NF",
            "R7 NF: none of the above and the pressure no longer rising (no breakdown, or no fracture connected to the slit: cracks near the slit, but no fracture, cavity, kink or shear fracture)"
                .into(),
            !rising && (!breakdown || few),
        ),
        rule(
            "R8",
            "UN",
            format!(
                "R8 UN (undetermined): none of the above while the pressure still rises at the end (end slope >= {} of the mean rise); run longer",
                s.rising_share
            ),
            true,
        ),
    ]
}

/// The first rule that fires.
pub fn classify(f: &Features, s: &PatternParams) -> Rule {
    rules(f, s)
        .into_iter()
        .find(|r| r.fires)
        .expect("the last rule always fires")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::analyse::{LINK_DISTANCE, MOUTH_DISTANCE};

    const RC: f64 = 0.012;
    const RMAX: f64 = 1e-3;
    const MOUTH: [f64; 2] = [0.112, 0.1];

    fn line(from: [f64; 2], angle_deg: f64, len: f64, step: f64) -> Vec<[f64; 2]> {
        let (c, s) = (angle_deg.to_radians().cos(), angle_deg.to_radians().sin());
        let n = (len / step).round() as usize;
        (1..=n)
            .map(|k| {
                let d = k as f64 * step;
                // A grain-scale zig-zag, as cracks between neighbouring particles lie.
                let z = if k % 2 == 0 { 0.3 * RMAX } else { -0.3 * RMAX };
                [from[0] + d * c - z * s, from[1] + d * s + z * c]
            })
            .collect()
    }

    fn net(cracks: &[[f64; 2]], s: &PatternParams) -> Network {
        network(
            cracks,
            MOUTH,
            s.link_distance.unwrap_or(LINK_DISTANCE.of(RMAX)),
            s.mouth_distance.unwrap_or(MOUTH_DISTANCE.of(RMAX)),
            s.branch_min_length * RC,
            2.0 * RMAX,
        )
    }

    fn features(
        cracks: &[[f64; 2]],
        porosity: f64,
        c: Option<Curve>,
        s: &PatternParams,
    ) -> Features {
        Features {
            casing_radius: RC,
            borehole_radius: 0.01,
            cracks: cracks.len(),
            net: net(cracks, s),
            sigma_max_deg: 0.0,
            porosity_increase: porosity,
            curve: c,
        }
    }

    fn times(n: usize) -> Vec<f64> {
        (0..n).map(|k| k as f64 * 0.01).collect()
    }

    /// Rise at 1 MPa/s to 5 MPa, drop to 3 MPa within 0.3 s, plateau.
    fn peak_drop() -> (Vec<f64>, Vec<f64>) {
        let t = times(1000);
        let p = t
            .iter()
            .map(|&t| {
                if t < 5.0 {
                    1e6 * t
                } else if t < 5.3 {
                    5e6 - 2e6 * (t - 5.0) / 0.3
                } else {
                    3e6
                }
            })
            .collect();
        (t, p)
    }

    /// Rise at 2 MPa/s to 4 MPa, then at 0.3 MPa/s: a kink, no drop.
    fn kink() -> (Vec<f64>, Vec<f64>) {
        let t = times(1000);
        let p = t
            .iter()
            .map(|&t| {
                if t < 2.0 {
                    2e6 * t
                } else {
                    4e6 + 0.3e6 * (t - 2.0)
                }
            })
            .collect();
        (t, p)
    }

    /// A smooth rise to a 3 MPa plateau, P = 3 (1 - exp(-t/2 s)) MPa, with a little noise.
    fn smooth() -> (Vec<f64>, Vec<f64>) {
        let t = times(1000);
        let p = t
            .iter()
            .enumerate()
            .map(|(k, &t)| 3e6 * (1.0 - (-t / 2.0).exp()) + 2e3 * ((k * 7919 % 13) as f64 - 6.0))
            .collect();
        (t, p)
    }

    fn shape_of((t, p): (Vec<f64>, Vec<f64>)) -> Curve {
        curve(&t, &p, 0.15, 2.5).unwrap()
    }

    #[test]
    fn a_peak_then_a_drop_then_a_plateau_is_the_peak_drop_curve() {
        let c = shape_of(peak_drop());
        assert_eq!(c.shape, CurveShape::PeakDrop);
        assert!((c.peak - 5e6).abs() < 2e4, "{c:?}");
        assert!((c.drop - 0.4).abs() < 0.01, "{c:?}");
        assert!((c.final_ratio - 0.6).abs() < 0.01);
    }

    #[test]
    fn a_sudden_fall_of_the_slope_without_a_drop_is_a_kink() {
        let c = shape_of(kink());
        assert_eq!(c.shape, CurveShape::Kink, "{c:?}");
        assert!(c.drop < 0.01);
        assert!(c.kink_ratio > 4.0 && c.kink_ratio < 8.0, "{c:?}");
        assert!((c.kink_time - 2.0).abs() < 0.1, "{c:?}");
    }

    #[test]
    fn a_smooth_rise_to_a_plateau_is_smooth() {
        let c = shape_of(smooth());
        assert_eq!(c.shape, CurveShape::Smooth, "{c:?}");
        assert!(c.kink_ratio < 2.0, "{c:?}");
        // A lower kink threshold makes the same curve's gradual bend a kink.
        assert_eq!(
            curve(&smooth().0, &smooth().1, 0.15, 1.05).unwrap().shape,
            CurveShape::Kink
        );
    }

    #[test]
    fn a_straight_line_of_cracks_from_the_slit_with_a_peak_drop_curve_is_lf() {
        let s = PatternParams::default();
        let cracks = line(MOUTH, 0.0, 0.08, 2.0 * RMAX);
        let f = features(&cracks, 0.02, Some(shape_of(peak_drop())), &s);
        assert_eq!(f.net.connected.len(), cracks.len());
        assert!((f.net.length - 0.08).abs() < 3e-3, "{:?}", f.net);
        assert!(f.net.orientation_deg.abs() < 2.0, "{:?}", f.net);
        assert_eq!((f.net.tips, f.net.branches), (1, 0), "{:?}", f.net);
        let r = classify(&f, &s);
        assert_eq!((r.pattern, r.name), ("LF", "R3"), "{r:?}");
        // Cracks of a bond that broke and re-formed count once.
        let ev: Vec<Event> = (0..6)
            .map(|k| Event {
                step: k,
                time: k as f64,
                kind: super::super::input::Kind::Tensile,
                x: 0.0,
                y: k as f64 % 2.0,
                energy: 1.0,
                i: (k % 2) as u32,
                j: Some(7),
            })
            .collect();
        assert_eq!(unique_cracks(&ev).len(), 2);
    }

    #[test]
    fn a_y_shaped_network_is_bf_and_its_branch_counts_only_with_long_arms() {
        let mut s = PatternParams::default();
        let mut cracks = line(MOUTH, 0.0, 0.05, 2.0 * RMAX);
        let fork = [MOUTH[0] + 0.05, MOUTH[1]];
        cracks.extend(line(fork, 30.0, 0.04, 2.0 * RMAX));
        cracks.extend(line(fork, -30.0, 0.04, 2.0 * RMAX));
        let f = features(&cracks, 0.02, Some(shape_of(peak_drop())), &s);
        assert_eq!((f.net.tips, f.net.branches), (2, 1), "{:?}", f.net);
        let r = classify(&f, &s);
        assert_eq!((r.pattern, r.name), ("BF", "R4"), "{r:?}");
        // Arms of 40 mm fall short of a 4-casing-radii (48 mm) minimum: no branch, and the Y is
        // then straight enough (aspect >= 2) to be linear.
        s.branch_min_length = 4.0;
        s.linear_aspect = 2.0;
        let f = features(&cracks, 0.02, Some(shape_of(peak_drop())), &s);
        assert_eq!(f.net.branches, 0, "{:?}", f.net);
        assert_eq!(classify(&f, &s).pattern, "LF");
    }

    #[test]
    fn a_long_fracture_with_a_loosened_mouth_is_still_a_fracture_not_a_cavity() {
        // After breakdown the sand at the slit loosens too; the long fracture decides.
        let s = PatternParams::default();
        let mut cracks = line(MOUTH, 0.0, 0.05, 2.0 * RMAX);
        let fork = [MOUTH[0] + 0.05, MOUTH[1]];
        cracks.extend(line(fork, 30.0, 0.04, 2.0 * RMAX));
        cracks.extend(line(fork, -30.0, 0.04, 2.0 * RMAX));
        let f = features(&cracks, 0.2, Some(shape_of(peak_drop())), &s);
        assert_eq!(classify(&f, &s).pattern, "BF");
        let straight = line(MOUTH, 0.0, 0.08, 2.0 * RMAX);
        let f = features(&straight, 0.2, Some(shape_of(peak_drop())), &s);
        assert_eq!(classify(&f, &s).pattern, "LF");
        // Cut short, the same loosened mouth is a cavity.
        let short = line(MOUTH, 0.0, 0.02, 2.0 * RMAX);
        let f = features(&short, 0.2, Some(shape_of(peak_drop())), &s);
        assert_eq!(classify(&f, &s).pattern, "CE");
    }

    fn blob() -> Vec<[f64; 2]> {
        // Cracks on a 2 mm grid filling a disc of 10 mm radius in front of the slit.
        let mut v = Vec::new();
        for a in -5i32..=5 {
            for b in -5i32..=5 {
                let p = [
                    MOUTH[0] + 0.01 + 2e-3 * a as f64,
                    MOUTH[1] + 2e-3 * b as f64,
                ];
                if dist(p, [MOUTH[0] + 0.01, MOUTH[1]]) <= 0.01 {
                    v.push(p);
                }
            }
        }
        v
    }

    #[test]
    fn a_compact_blob_with_a_kink_and_a_porosity_rise_is_ce() {
        let s = PatternParams::default();
        let cracks = blob();
        let f = features(&cracks, 0.2, Some(shape_of(kink())), &s);
        assert!(f.net.aspect < 2.0, "{:?}", f.net);
        let r = classify(&f, &s);
        assert_eq!((r.pattern, r.name), ("CE", "R2"), "{r:?}");
        // Without the porosity rise, the kink of the curve still says CE.
        let f = features(&cracks, 0.0, Some(shape_of(kink())), &s);
        assert_eq!(classify(&f, &s).name, "R5");
        // A higher cavity threshold and no kink: not CE.
        let s2 = PatternParams {
            cavity_porosity_increase: 0.5,
            ..s.clone()
        };
        let f = features(&cracks, 0.2, Some(shape_of(smooth())), &s2);
        assert_ne!(classify(&f, &s2).pattern, "CE");
    }

    #[test]
    fn a_few_scattered_cracks_with_a_smooth_curve_is_nf() {
        let s = PatternParams::default();
        let cracks: Vec<[f64; 2]> = (0..8)
            .map(|k| [0.03 + 0.02 * k as f64, 0.05 + 0.013 * (k % 3) as f64])
            .chain([[MOUTH[0] + 2e-3, MOUTH[1]]])
            .collect();
        let f = features(&cracks, 0.01, Some(shape_of(smooth())), &s);
        assert_eq!(f.net.connected.len(), 1);
        let r = classify(&f, &s);
        assert_eq!((r.pattern, r.name), ("NF", "R1"), "{r:?}");
    }

    #[test]
    fn a_curve_still_rising_at_the_end_is_undetermined_not_nf() {
        let s = PatternParams::default();
        let cracks = vec![[MOUTH[0] + 2e-3, MOUTH[1]]];
        // A steady rise that the run cut off: as steep at the end as on average.
        let t = times(1000);
        let ramp: Vec<f64> = t.iter().map(|&t| 1e6 * t).collect();
        let c = curve(&t, &ramp, 0.15, 2.5).unwrap();
        assert!((c.end_rise - 1.0).abs() < 1e-6, "{c:?}");
        let r = classify(&features(&cracks, 0.0, Some(c), &s), &s);
        assert_eq!((r.pattern, r.name), ("UN", "R8"), "{r:?}");
        // The same rise levelling off into a plateau is NF.
        let c = shape_of(smooth());
        assert!(c.end_rise < 0.1, "{c:?}");
        let r = classify(&features(&cracks, 0.0, Some(c), &s), &s);
        assert_eq!((r.pattern, r.name), ("NF", "R1"), "{r:?}");
        // A looser threshold takes the cut-off ramp for a plateau.
        let loose = PatternParams {
            rising_share: 1.5,
            ..s.clone()
        };
        let c = curve(&t, &ramp, 0.15, 2.5).unwrap();
        assert_eq!(
            classify(&features(&cracks, 0.0, Some(c), &loose), &loose).pattern,
            "NF"
        );
    }

    #[test]
    fn a_shorter_link_distance_breaks_the_line_into_no_fracture() {
        let mut s = PatternParams::default();
        let cracks = line(MOUTH, 0.0, 0.08, 2.0 * RMAX);
        let c = Some(shape_of(peak_drop()));
        assert_eq!(classify(&features(&cracks, 0.0, c, &s), &s).pattern, "LF");
        s.link_distance = Some(1.5 * RMAX);
        let f = features(&cracks, 0.0, c, &s);
        assert!(f.net.connected.len() <= 2, "{:?}", f.net);
        assert_eq!(classify(&f, &s).name, "R1");
        // And a longer required length makes the 80 mm line too short for R3: after its
        // breakdown it is a short linear fracture (R3s).
        let s = PatternParams {
            long_fracture: 8.0,
            ..PatternParams::default()
        };
        assert_eq!(classify(&features(&cracks, 0.0, c, &s), &s).name, "R3s");
    }

    /// A breakdown with a short fracture from the slit is never NF: a straight one is LF by
    /// R3s, a branched one BF by R4s; without the breakdown the same short line is NF (R7).
    #[test]
    fn a_breakdown_with_a_short_fracture_from_the_slit_is_not_nf() {
        let s = PatternParams::default();
        // 30 mm along x: shorter than 4 casing radii (the features' casing is 12 mm).
        let straight = line(MOUTH, 0.0, 0.03, 2.0 * RMAX);
        let f = features(&straight, 0.0, Some(shape_of(peak_drop())), &s);
        assert!(
            f.net.length < s.long_fracture * f.casing_radius,
            "{:?}",
            f.net
        );
        let r = classify(&f, &s);
        assert_eq!((r.pattern, r.name), ("LF", "R3s"), "{r:?}");
        // Two arms of 30 mm at +-40 deg from the mouth: branched.
        let mut forked = line(MOUTH, 40.0, 0.03, 2.0 * RMAX);
        forked.extend(line(MOUTH, -40.0, 0.03, 2.0 * RMAX));
        let f = features(&forked, 0.0, Some(shape_of(peak_drop())), &s);
        let r = classify(&f, &s);
        assert_eq!((r.pattern, r.name), ("BF", "R4s"), "{r:?} {:?}", f.net);
        // No breakdown: the pressure rose smoothly to a plateau.
        let f = features(&straight, 0.0, Some(shape_of(smooth())), &s);
        assert_eq!(classify(&f, &s).name, "R7");
    }

    #[test]
    fn a_short_diagonal_fracture_from_the_slit_is_sf() {
        let s = PatternParams::default();
        let cracks = line(MOUTH, 45.0, 0.012, 1.0 * RMAX);
        let f = features(&cracks, 0.0, Some(shape_of(smooth())), &s);
        assert!((f.angle_to_sigma_max() - 45.0).abs() < 5.0, "{:?}", f.net);
        assert_eq!(classify(&f, &s).pattern, "SF");
        // Along sigma_max it is not a shear fracture.
        let cracks = line(MOUTH, 0.0, 0.012, 1.0 * RMAX);
        let f = features(&cracks, 0.0, Some(shape_of(smooth())), &s);
        assert_eq!(classify(&f, &s).name, "R7");
    }

    #[test]
    fn the_casing_ring_gives_centre_radii_and_the_slit_mouth_on_plus_x() {
        let (pos, rad): (Vec<[f64; 2]>, Vec<f64>) = (0..36)
            .map(|k| {
                let a = (k as f64 * 10.0).to_radians();
                ([0.06 + 0.011 * a.cos(), 0.1 + 0.011 * a.sin()], 1e-3)
            })
            .unzip();
        let c = Casing::from_particles(&pos, &rad).unwrap();
        assert!((c.outer - 0.012).abs() < 1e-9 && (c.inner - 0.010).abs() < 1e-9);
        assert!(dist(c.mouth(), [0.072, 0.1]) < 1e-9);
    }
}
