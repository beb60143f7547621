//! The four-particle strain gauge of eqs 2.26-2.27 on plain positions: particles 1 and 3 across
//! the width at mid-height, 2 and 4 along the height at mid-width, at 90% of the gauged box's
//! width and height (fig 2.6). Shared by the run's gauges (`protocol`) and the local gauges of
//! the analysis (thesis figs 4.10-4.11); a leaf module that imports nothing of the crate.

/// Where gauge particles 1-4 are sought in the box at `origin` of `width` x `height` [m].
pub fn targets(origin: [f64; 2], width: f64, height: f64) -> [[f64; 2]; 4] {
    [
        [origin[0] + 0.05 * width, origin[1] + 0.5 * height],
        [origin[0] + 0.5 * width, origin[1] + 0.05 * height],
        [origin[0] + 0.95 * width, origin[1] + 0.5 * height],
        [origin[0] + 0.5 * width, origin[1] + 0.95 * height],
    ]
}

/// The index of the position nearest to `target` (the first of equals); 0 for none.
pub fn nearest(pos: &[[f64; 2]], target: [f64; 2]) -> usize {
    let mut best = (f64::INFINITY, 0);
    for (q, p) in pos.iter().enumerate() {
        let d = (p[0] - target[0]).powi(2) + (p[1] - target[1]).powi(2);
        if d < best.0 {
            best = (d, q);
        }
    }
    best.1
}

/// Axial strain (eq 2.26) and radial strain (eq 2.27) of gauges 1-4 now at `now` that started at
/// `start`, compression positive (a widening is a negative radial strain).
pub fn strains(start: [[f64; 2]; 4], now: [[f64; 2]; 4]) -> (f64, f64) {
    let l0 = start[3][1] - start[1][1];
    let w0 = start[2][0] - start[0][0];
    let e1 = (l0 - (now[3][1] - now[1][1])) / l0;
    let e2 = (w0 - (now[2][0] - now[0][0])) / w0;
    (e1, e2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_uniform_strain_reads_the_same_on_any_gauge_box() {
        let (e1, e2) = (2e-3, -0.6e-3);
        let map = |p: [f64; 2]| [p[0] * (1.0 - e2), p[1] * (1.0 - e1)];
        for (o, w, h) in [([0.0, 0.0], 1.0, 2.0), ([0.3, 0.7], 0.1, 0.05)] {
            let start = targets(o, w, h);
            let (a, r) = strains(start, start.map(map));
            assert!((a - e1).abs() < 1e-12 && (r - e2).abs() < 1e-12, "{a} {r}");
        }
        let pos = [[0.0, 0.0], [1.0, 1.0], [0.9, 1.1], [1.0, 1.0]];
        assert_eq!(nearest(&pos, [0.95, 1.02]), 1);
        assert_eq!(nearest(&[], [0.0, 0.0]), 0);
    }
}
