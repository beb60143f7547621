//! The order of the packed particles along a Hilbert curve, so that particles near each other in
//! the specimen are near each other in memory: the step's loops then read their neighbours'
//! positions and forces from cache instead of from main memory (at 150,000 particles the laying
//! order made the step 37% slower). Imports only the leaf `stats`.

/// Index of cell (x, y) along the Hilbert curve that fills a 2^bits x 2^bits grid.
pub fn hilbert_index(bits: u32, mut x: u32, mut y: u32) -> u64 {
    let n = 1u64 << bits;
    let mut d = 0u64;
    let mut s = n >> 1;
    while s > 0 {
        let rx = (x as u64 & s) != 0;
        let ry = (y as u64 & s) != 0;
        d += s * s * ((3 * rx as u64) ^ ry as u64);
        // Turn the quadrant so that the curve inside it starts where the last one ended.
        if !ry {
            if rx {
                x = (n - 1) as u32 - x;
                y = (n - 1) as u32 - y;
            }
            std::mem::swap(&mut x, &mut y);
        }
        s >>= 1;
    }
    d
}

/// The particles' order along a Hilbert curve over cells of size `cell` [m]: `order[k]` is the
/// particle that comes k-th. Ties (two centres in one cell) keep their given order, so the
/// result depends on the positions alone.
pub fn hilbert_order(position: &[[f64; 2]], cell: f64) -> Vec<u32> {
    let (lo, hi) = crate::stats::bounds(position);
    let cells = ((hi[0] - lo[0]).max(hi[1] - lo[1]) / cell).max(1.0);
    let bits = (cells.log2().ceil() as u32 + 1).min(31);
    let top = (1u64 << bits) - 1;
    let cell_of = |v: f64, k: usize| (((v - lo[k]) / cell) as u64).min(top) as u32;
    let mut keyed: Vec<(u64, u32)> = position
        .iter()
        .enumerate()
        .map(|(i, p)| {
            (
                hilbert_index(bits, cell_of(p[0], 0), cell_of(p[1], 1)),
                i as u32,
            )
        })
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_curve_visits_every_cell_once_stepping_to_a_neighbour() {
        for bits in 1..=5 {
            let n = 1u32 << bits;
            let mut at = vec![None; (n * n) as usize];
            for x in 0..n {
                for y in 0..n {
                    let d = hilbert_index(bits, x, y) as usize;
                    assert!(at[d].is_none(), "cell index {d} twice");
                    at[d] = Some((x as i64, y as i64));
                }
            }
            for w in at.windows(2) {
                let (a, b) = (w[0].unwrap(), w[1].unwrap());
                assert_eq!((a.0 - b.0).abs() + (a.1 - b.1).abs(), 1, "{a:?} -> {b:?}");
            }
        }
    }

    #[test]
    fn the_order_is_a_permutation_that_keeps_neighbours_close() {
        // A 64 x 64 lattice given row by row: along the curve each particle's successor is its
        // lattice neighbour, where the row order jumps by a whole row at every row's end.
        let n = 64;
        let pos: Vec<[f64; 2]> = (0..n * n)
            .map(|k| [(k % n) as f64, (k / n) as f64])
            .collect();
        let order = hilbert_order(&pos, 1.0);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert!(seen.iter().enumerate().all(|(k, &i)| k as u32 == i));
        let far = order
            .windows(2)
            .filter(|w| {
                let (a, b) = (pos[w[0] as usize], pos[w[1] as usize]);
                (a[0] - b[0]).abs() + (a[1] - b[1]).abs() > 1.5
            })
            .count();
        assert_eq!(far, 0);
    }
}
