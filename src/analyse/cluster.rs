//! Clustering of AE: (a) space-time grouping of cracks into AE events in the manner of Hazzard and
//! Young (cracks close in space and within the time a wave needs to cross that distance are one
//! event; energies add); (b) density-based spatial clusters of event hypocentres (DBSCAN);
//! (c) the correlation dimension of the hypocentres (Grassberger-Procaccia correlation integral).

use super::input::{Event, Kind};

/// An AE event made of one or more cracks.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    pub step_start: u64,
    pub step_end: u64,
    pub time_start: f64,
    pub time_end: f64,
    /// Energy-weighted centroid [m] (the plain centroid when no energy was released).
    pub x: f64,
    pub y: f64,
    /// Summed energy [J/m].
    pub energy: f64,
    pub tensile: u64,
    pub shear: u64,
    pub slip: u64,
    /// Members (indices into the events given).
    pub members: Vec<usize>,
}

impl Group {
    pub fn size(&self) -> u64 {
        self.tensile + self.shear + self.slip
    }
    /// Mechanism of the largest share of the event's energy.
    pub fn kind(&self, events: &[Event]) -> Kind {
        let mut e = [0.0f64; 3];
        for &m in &self.members {
            e[events[m].kind as usize] += events[m].energy;
        }
        let k = (0..3).max_by(|&a, &b| e[a].total_cmp(&e[b])).unwrap_or(0);
        [Kind::Tensile, Kind::Shear, Kind::Slip][k]
    }
}

/// Group events (in time order) into AE events: an event joins the open group that holds a
/// member within `distance` [m] of it, provided the group's latest member is no older than
/// `window` [s]; the nearest such member decides between groups. Otherwise it opens a group.
pub fn group(events: &[Event], take: &[usize], distance: f64, window: f64) -> Vec<Group> {
    let mut order: Vec<usize> = take.to_vec();
    order.sort_by(|&a, &b| events[a].time.total_cmp(&events[b].time).then(a.cmp(&b)));
    let mut groups: Vec<Group> = Vec::new();
    let mut open: Vec<usize> = Vec::new();
    let d2 = distance * distance;
    for &k in &order {
        let e = &events[k];
        open.retain(|&g| e.time - groups[g].time_end <= window);
        let mut best: Option<(f64, usize)> = None;
        for &g in &open {
            for &m in &groups[g].members {
                let o = &events[m];
                let r2 = (o.x - e.x).powi(2) + (o.y - e.y).powi(2);
                if r2 <= d2 && best.is_none_or(|(b, _)| r2 < b) {
                    best = Some((r2, g));
                }
            }
        }
        let g = match best {
            Some((_, g)) => g,
            None => {
                groups.push(Group {
                    step_start: e.step,
                    step_end: e.step,
                    time_start: e.time,
                    time_end: e.time,
                    x: 0.0,
                    y: 0.0,
                    energy: 0.0,
                    tensile: 0,
                    shear: 0,
                    slip: 0,
                    members: Vec::new(),
                });
                open.push(groups.len() - 1);
                groups.len() - 1
            }
        };
        let gr = &mut groups[g];
        gr.members.push(k);
        gr.step_end = gr.step_end.max(e.step);
        gr.time_end = gr.time_end.max(e.time);
        gr.energy += e.energy.max(0.0);
        match e.kind {
            Kind::Tensile => gr.tensile += 1,
            Kind::Shear => gr.shear += 1,
            Kind::Slip => gr.slip += 1,
        }
    }
    for g in &mut groups {
        let (mut sx, mut sy, mut sw) = (0.0, 0.0, 0.0);
        for &m in &g.members {
            let w = events[m].energy.max(0.0);
            sx += w * events[m].x;
            sy += w * events[m].y;
            sw += w;
        }
        if sw > 0.0 {
            g.x = sx / sw;
            g.y = sy / sw;
        } else {
            let n = g.members.len() as f64;
            g.x = g.members.iter().map(|&m| events[m].x).sum::<f64>() / n;
            g.y = g.members.iter().map(|&m| events[m].y).sum::<f64>() / n;
        }
    }
    groups
}

/// Uniform grid of cell size `h` over points, for radius queries.
struct Grid {
    h: f64,
    lo: [f64; 2],
    nx: usize,
    ny: usize,
    start: Vec<usize>,
    items: Vec<usize>,
}

impl Grid {
    fn new(pts: &[[f64; 2]], h: f64) -> Grid {
        let (mut lo, mut hi) = crate::stats::bounds(pts);
        if pts.is_empty() {
            lo = [0.0; 2];
            hi = [0.0; 2];
        }
        // Cap the cell count: a tiny h over a large box must not allocate without bound.
        let h = h
            .max((hi[0] - lo[0]).max(hi[1] - lo[1]) / 4096.0)
            .max(1e-300);
        let nx = ((hi[0] - lo[0]) / h) as usize + 1;
        let ny = ((hi[1] - lo[1]) / h) as usize + 1;
        let cell = |p: &[f64; 2]| {
            let cx = (((p[0] - lo[0]) / h) as usize).min(nx - 1);
            let cy = (((p[1] - lo[1]) / h) as usize).min(ny - 1);
            cy * nx + cx
        };
        let mut start = vec![0usize; nx * ny + 1];
        for p in pts {
            start[cell(p) + 1] += 1;
        }
        for c in 0..nx * ny {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut items = vec![0usize; pts.len()];
        for (k, p) in pts.iter().enumerate() {
            let c = cell(p);
            items[fill[c]] = k;
            fill[c] += 1;
        }
        Grid {
            h,
            lo,
            nx,
            ny,
            start,
            items,
        }
    }

    /// Indices of points within `r` of `q` (ascending).
    fn within(&self, pts: &[[f64; 2]], q: [f64; 2], r: f64, out: &mut Vec<usize>) {
        out.clear();
        let span = (r / self.h).ceil() as isize;
        let cx = ((q[0] - self.lo[0]) / self.h).floor() as isize;
        let cy = ((q[1] - self.lo[1]) / self.h).floor() as isize;
        for y in (cy - span).max(0)..=(cy + span).min(self.ny as isize - 1) {
            for x in (cx - span).max(0)..=(cx + span).min(self.nx as isize - 1) {
                let c = y as usize * self.nx + x as usize;
                for &k in &self.items[self.start[c]..self.start[c + 1]] {
                    let p = pts[k];
                    if (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) <= r * r {
                        out.push(k);
                    }
                }
            }
        }
        out.sort_unstable();
    }
}

/// DBSCAN labels: cluster index per point, or -1 for noise. A core point has at least
/// `min_points` points (itself included) within `eps`. Deterministic: clusters are numbered in
/// the order of their first core point.
pub fn dbscan(pts: &[[f64; 2]], eps: f64, min_points: usize) -> Vec<i64> {
    const UNSEEN: i64 = -2;
    let grid = Grid::new(pts, eps);
    let mut label = vec![UNSEEN; pts.len()];
    let mut nb = Vec::new();
    let mut next = 0i64;
    for p in 0..pts.len() {
        if label[p] != UNSEEN {
            continue;
        }
        grid.within(pts, pts[p], eps, &mut nb);
        if nb.len() < min_points {
            label[p] = -1;
            continue;
        }
        let c = next;
        next += 1;
        label[p] = c;
        let mut queue: Vec<usize> = nb.clone();
        let mut qi = 0;
        while qi < queue.len() {
            let q = queue[qi];
            qi += 1;
            if label[q] == -1 {
                label[q] = c;
            }
            if label[q] != UNSEEN {
                continue;
            }
            label[q] = c;
            grid.within(pts, pts[q], eps, &mut nb);
            if nb.len() >= min_points {
                queue.extend(nb.iter().copied().filter(|&k| label[k] < 0));
            }
        }
    }
    label
}

/// Correlation integral C(r) (share of point pairs closer than r) at `n` radii spaced evenly in
/// log r over [r_min, r_max], and the correlation dimension: the least-squares slope of
/// log C against log r over the radii where C > 0. `None` with fewer than 10 points.
pub fn correlation_dimension(
    pts: &[[f64; 2]],
    r_min: f64,
    r_max: f64,
    n: usize,
) -> Option<(Vec<(f64, f64)>, f64)> {
    if pts.len() < 10 || !(r_max > r_min && r_min > 0.0) || n < 2 {
        return None;
    }
    let radii: Vec<f64> = (0..n)
        .map(|k| r_min * (r_max / r_min).powf(k as f64 / (n - 1) as f64))
        .collect();
    // Pairs counted by the bin of their distance, then summed up: one pass over all pairs.
    use rayon::prelude::*;
    let lr0 = r_min.ln();
    let dl = (r_max / r_min).ln() / (n - 1) as f64;
    let hist = (0..pts.len())
        .into_par_iter()
        .with_min_len(64)
        .fold(
            || vec![0u64; n + 1],
            |mut h, a| {
                for b in a + 1..pts.len() {
                    let d =
                        ((pts[a][0] - pts[b][0]).powi(2) + (pts[a][1] - pts[b][1]).powi(2)).sqrt();
                    if d > r_max {
                        continue;
                    }
                    // Smallest radius index k with d < radii[k] (index 0 if below r_min).
                    let k = if d < r_min {
                        0
                    } else {
                        ((((d.ln() - lr0) / dl).floor() as usize) + 1).min(n)
                    };
                    h[k] += 1;
                }
                h
            },
        )
        .reduce(
            || vec![0u64; n + 1],
            |mut a, b| {
                for (x, y) in a.iter_mut().zip(b) {
                    *x += y;
                }
                a
            },
        );
    let pairs = pts.len() as f64 * (pts.len() - 1) as f64 / 2.0;
    let mut acc = 0u64;
    let mut c = Vec::with_capacity(n);
    for (k, &r) in radii.iter().enumerate() {
        acc += hist[k];
        c.push((r, acc as f64 / pairs));
    }
    let fit: Vec<(f64, f64)> = c
        .iter()
        .filter(|(_, v)| *v > 0.0)
        .map(|(r, v)| (r.ln(), v.ln()))
        .collect();
    if fit.len() < 2 {
        return Some((c, f64::NAN));
    }
    let (x, y): (Vec<f64>, Vec<f64>) = fit.into_iter().unzip();
    Some((c, crate::stats::slope(&x, &y).unwrap_or(f64::NAN)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::ChaCha8Rng;
    use rand_core::{RngCore, SeedableRng};

    fn uniform(rng: &mut ChaCha8Rng) -> f64 {
        (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn ev(x: f64, y: f64, time: f64, energy: f64) -> Event {
        Event {
            step: (time * 1e6) as u64,
            time,
            kind: Kind::Tensile,
            x,
            y,
            energy,
            i: 0,
            j: Some(1),
        }
    }

    #[test]
    fn cracks_close_in_space_and_time_form_one_event_and_energies_add() {
        let e = vec![
            ev(0.0, 0.0, 0.0, 1.0),
            ev(0.001, 0.0, 1e-7, 3.0),
            // Same place, much later: a new event.
            ev(0.0, 0.0, 1e-3, 1.0),
            // Same time, far away: a new event.
            ev(0.05, 0.0, 1e-7, 1.0),
        ];
        let all: Vec<usize> = (0..e.len()).collect();
        let g = group(&e, &all, 0.002, 1e-6);
        assert_eq!(g.len(), 3, "{g:?}");
        assert_eq!(g[0].members, vec![0, 1]);
        assert!((g[0].energy - 4.0).abs() < 1e-12);
        assert!((g[0].x - 0.00075).abs() < 1e-12, "energy-weighted centroid");
        // A window too short to join them, or a distance too small: every crack is an event.
        assert_eq!(group(&e, &all, 0.002, 1e-8).len(), 4);
        assert_eq!(group(&e, &all, 0.0005, 1e-6).len(), 4);
    }

    #[test]
    fn dbscan_recovers_known_clusters_and_eps_changes_them() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let centres = [[0.0, 0.0], [0.05, 0.0], [0.0, 0.05]];
        let mut pts = Vec::new();
        let mut truth = Vec::new();
        for (c, ctr) in centres.iter().enumerate() {
            for _ in 0..100 {
                let (a, r) = (
                    uniform(&mut rng) * std::f64::consts::TAU,
                    0.004 * uniform(&mut rng).sqrt(),
                );
                pts.push([ctr[0] + r * a.cos(), ctr[1] + r * a.sin()]);
                truth.push(c as i64);
            }
        }
        // Sparse background noise.
        for _ in 0..20 {
            pts.push([
                -0.02 + 0.09 * uniform(&mut rng),
                -0.02 + 0.09 * uniform(&mut rng),
            ]);
            truth.push(-1);
        }
        let lab = dbscan(&pts, 0.0015, 5);
        let n_clusters = lab.iter().copied().max().unwrap() + 1;
        assert_eq!(n_clusters, 3);
        // Every planted point carries the label of its cluster's majority (one label each).
        for c in 0..3 {
            let labels: Vec<i64> = (0..pts.len())
                .filter(|&k| truth[k] == c)
                .map(|k| lab[k])
                .collect();
            let first = labels[0];
            let agree = labels.iter().filter(|&&l| l == first && l >= 0).count();
            assert!(agree >= 97, "cluster {c}: {agree}/100 agree");
        }
        // Most background points stay noise.
        let noise = (300..320).filter(|&k| lab[k] == -1).count();
        assert!(noise >= 15, "{noise}");
        // An eps wider than the cluster spacing joins everything into one cluster.
        let wide = dbscan(&pts, 0.03, 5);
        assert_eq!(wide.iter().copied().max().unwrap(), 0);
        // More points needed per core than any neighbourhood holds: all noise.
        assert!(dbscan(&pts, 0.0015, 500).iter().all(|&l| l == -1));
    }

    #[test]
    fn correlation_dimension_is_two_for_a_plane_and_one_for_a_line() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let plane: Vec<[f64; 2]> = (0..3000)
            .map(|_| [uniform(&mut rng), uniform(&mut rng)])
            .collect();
        let line: Vec<[f64; 2]> = (0..3000)
            .map(|_| {
                let t = uniform(&mut rng);
                [t, 0.5 * t]
            })
            .collect();
        let (_, d2) = correlation_dimension(&plane, 0.01, 0.1, 12).unwrap();
        let (_, d1) = correlation_dimension(&line, 0.01, 0.1, 12).unwrap();
        assert!((d2 - 2.0).abs() < 0.15, "{d2}");
        assert!((d1 - 1.0).abs() < 0.1, "{d1}");
    }
}
