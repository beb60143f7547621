//! Least-squares fits and bounding boxes shared by the scenes (run time) and the analyses (archives only). A leaf
//! module: it imports nothing of the crate, so `analyse` may use it without the simulation.

/// Least-squares slope of `y` against `x` (pairs by position). `None` below two points or when
/// every `x` is the same.
pub fn slope(x: &[f64], y: &[f64]) -> Option<f64> {
    let m = x.len().min(y.len());
    if m < 2 {
        return None;
    }
    let (x, y, n) = (&x[..m], &y[..m], m as f64);
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
    }
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The bounding box of points: lowest and highest x and y [m]. Infinite (lo > hi) without points.
pub fn bounds<'a>(points: impl IntoIterator<Item = &'a [f64; 2]>) -> ([f64; 2], [f64; 2]) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    (lo, hi)
}

/// The centroid of a point cloud and the orientation [rad] of its major principal axis (the
/// major eigenvector of the covariance), in (-pi/2, pi/2]. `None` for an empty cloud.
pub fn principal_axis(points: &[[f64; 2]]) -> Option<([f64; 2], f64)> {
    if points.is_empty() {
        return None;
    }
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p[0]).sum::<f64>() / n;
    let my = points.iter().map(|p| p[1]).sum::<f64>() / n;
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for p in points {
        let (dx, dy) = (p[0] - mx, p[1] - my);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    let mut a = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    if a <= -std::f64::consts::FRAC_PI_2 {
        a += std::f64::consts::PI;
    }
    Some(([mx, my], a))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_of_a_line_and_of_degenerate_data() {
        let x: Vec<f64> = (0..10).map(|k| k as f64 * 0.3).collect();
        let y: Vec<f64> = x.iter().map(|v| 2.5 * v - 1.0).collect();
        assert!((slope(&x, &y).unwrap() - 2.5).abs() < 1e-12);
        assert_eq!(slope(&[1.0], &[2.0]), None);
        assert_eq!(slope(&[1.0, 1.0], &[2.0, 3.0]), None);
    }

    #[test]
    fn bounds_of_points() {
        let (lo, hi) = bounds(&[[1.0, -2.0], [-3.0, 4.0], [0.5, 0.5]]);
        assert_eq!((lo, hi), ([-3.0, -2.0], [1.0, 4.0]));
        let (lo, hi) = bounds(&[]);
        assert!(lo[0] > hi[0] && lo[1] > hi[1]);
    }

    #[test]
    fn principal_axis_of_a_tilted_line() {
        for deg in [-60.0f64, 0.0, 30.0, 89.0, 90.0] {
            let (c, s) = (deg.to_radians().cos(), deg.to_radians().sin());
            let pts: Vec<[f64; 2]> = (0..21)
                .map(|k| [1.0 + (k as f64 - 10.0) * c, 2.0 + (k as f64 - 10.0) * s])
                .collect();
            let (m, a) = principal_axis(&pts).unwrap();
            assert!((m[0] - 1.0).abs() < 1e-12 && (m[1] - 2.0).abs() < 1e-12);
            assert!(
                (a.to_degrees() - deg).abs() < 1e-9,
                "{deg}: {}",
                a.to_degrees()
            );
        }
    }
}
