//! Regular hexagonal packing of equal discs: analytic test cases and benchmarks.

use super::Packing;

/// `nx` x `ny` discs of radius `r` [m] in a hexagonal (triangular) lattice, touching neighbours
/// bonded; the lower-left disc touches x = 0 and y = 0.
pub fn hexagonal(nx: usize, ny: usize, r: f64) -> Packing {
    let dy = r * 3f64.sqrt();
    let mut position = Vec::with_capacity(nx * ny);
    for row in 0..ny {
        let shift = if row % 2 == 1 { r } else { 0.0 };
        for col in 0..nx {
            position.push([r + shift + 2.0 * r * col as f64, r + dy * row as f64]);
        }
    }
    let n = position.len();
    let mut bonds = Vec::new();
    let tol = 1e-9 * r;
    for i in 0..n {
        for j in i + 1..n {
            let d = ((position[j][0] - position[i][0]).powi(2)
                + (position[j][1] - position[i][1]).powi(2))
            .sqrt();
            if (d - 2.0 * r).abs() < tol {
                bonds.push([i as u32, j as u32]);
            }
        }
    }
    let width = 2.0 * r * nx as f64 + r;
    let height = dy * (ny.max(1) - 1) as f64 + 2.0 * r;
    let area: f64 = n as f64 * std::f64::consts::PI * r * r;
    let mut count = vec![0u32; n];
    for b in &bonds {
        count[b[0] as usize] += 1;
        count[b[1] as usize] += 1;
    }
    Packing {
        fabric: super::fabric::Fabric::of(&position, bonds.iter().copied()),
        radius: vec![r; n],
        position,
        group: vec![0; n],
        mean_coordination: 2.0 * bonds.len() as f64 / n.max(1) as f64,
        min_coordination: count.iter().copied().min().unwrap_or(0),
        bonds,
        porosity: 1.0 - area / (width * height),
    }
}
