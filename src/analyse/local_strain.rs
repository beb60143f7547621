//! Local strains (thesis 4.4.3, figs 4.10-4.11): the specimen split into a grid of 3 x 3
//! regions, each with its own four-particle gauge placed as the specimen's (eqs 2.26-2.27 at 90%
//! of the region's width and height), read at every frame beside the axial stress of the series.
//! Where a shear band crosses a region its local axial strain keeps growing after the peak while
//! the others recover (fig 4.11a); under radial control all of them recover (fig 4.11b).
//!
//! Regions are numbered 1-9 row by row from the top left (5 is the middle). The box is the
//! bounding box of the particle centres at the first frame, which is also the reference state.

use super::input::Archive;
use super::AnalyseError;
use crate::gauge;

/// Regions per side of the grid.
pub const GRID: usize = 3;
/// Regions in all.
pub const REGIONS: usize = GRID * GRID;

/// The gauge of one region.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// 1-9, row by row from the top left.
    pub number: u8,
    /// The region's box at the first frame: x0, y0, x1, y1 [m].
    pub bounds: [f64; 4],
    /// Particles 1-4 of its gauge (indices into the run's particles).
    pub particles: [usize; 4],
}

/// Local strains of every region at every frame.
#[derive(Debug, Clone, Default)]
pub struct LocalStrains {
    pub regions: Vec<Region>,
    pub frame: Vec<usize>,
    pub step: Vec<u64>,
    /// [s]
    pub time: Vec<f64>,
    /// Axial stress of the series at the frame's time [Pa].
    pub stress: Vec<f64>,
    /// Per frame and region: local axial and radial strain (compression positive).
    pub axial: Vec<[f64; REGIONS]>,
    pub radial: Vec<[f64; REGIONS]>,
}

impl LocalStrains {
    /// The region whose local axial strain grew most from the peak of stress to the last frame,
    /// and that growth; `None` without a frame after the peak.
    pub fn most_localized(&self) -> Option<(u8, f64)> {
        let peak =
            (0..self.stress.len()).max_by(|&a, &b| self.stress[a].total_cmp(&self.stress[b]))?;
        let last = self.axial.len().checked_sub(1).filter(|&l| l > peak)?;
        (0..self.regions.len())
            .map(|r| {
                (
                    self.regions[r].number,
                    self.axial[last][r] - self.axial[peak][r],
                )
            })
            .max_by(|a, b| a.1.total_cmp(&b.1))
    }
}

/// Place the nine gauges on the first frame's positions `first`.
pub fn place(first: &[[f64; 2]]) -> Vec<Region> {
    let (lo, hi) = crate::stats::bounds(first);
    let (w, h) = ((hi[0] - lo[0]) / GRID as f64, (hi[1] - lo[1]) / GRID as f64);
    let mut out = Vec::with_capacity(REGIONS);
    for row in 0..GRID {
        for col in 0..GRID {
            // Row 0 is the top of the specimen.
            let origin = [lo[0] + col as f64 * w, hi[1] - (row + 1) as f64 * h];
            let particles = gauge::targets(origin, w, h).map(|t| gauge::nearest(first, t));
            out.push(Region {
                number: (row * GRID + col + 1) as u8,
                bounds: [origin[0], origin[1], origin[0] + w, origin[1] + h],
                particles,
            });
        }
    }
    out
}

/// The local strains of one frame's positions `now` against the first frame's `first`.
pub fn read(
    regions: &[Region],
    first: &[[f64; 2]],
    now: &[[f64; 2]],
) -> ([f64; REGIONS], [f64; REGIONS]) {
    let (mut axial, mut radial) = ([f64::NAN; REGIONS], [f64::NAN; REGIONS]);
    for (k, r) in regions.iter().enumerate().take(REGIONS) {
        let (a, b) = gauge::strains(r.particles.map(|q| first[q]), r.particles.map(|q| now[q]));
        axial[k] = a;
        radial[k] = b;
    }
    (axial, radial)
}

/// The local strains of a compression test's archive: `None` unless the series has an axial
/// stress and strain and the run holds at least two frames.
pub fn analyse(a: &Archive) -> Result<Option<LocalStrains>, AnalyseError> {
    let compression =
        a.series.get("axial_stress_pa").is_some() && a.series.get("axial_strain").is_some();
    if !compression || a.frame_step.len() < 2 {
        return Ok(None);
    }
    let first = super::input::read_positions(a, 0)?;
    let regions = place(&first);
    let mut out = LocalStrains {
        regions,
        ..LocalStrains::default()
    };
    for k in 0..a.frame_step.len() {
        let now = if k == 0 {
            first.clone()
        } else {
            super::input::read_positions(a, k)?
        };
        if now.len() != first.len() {
            continue;
        }
        let (ax, ra) = read(&out.regions, &first, &now);
        out.frame.push(k);
        out.step.push(a.frame_step[k]);
        out.time.push(a.frame_time[k]);
        out.stress.push(
            a.series
                .at_time("axial_stress_pa", a.frame_time[k])
                .unwrap_or(f64::NAN),
        );
        out.axial.push(ax);
        out.radial.push(ra);
    }
    Ok(Some(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A square lattice, 30 x 60 points over 30 x 60 mm.
    fn lattice() -> Vec<[f64; 2]> {
        (0..60)
            .flat_map(|j| (0..30).map(move |i| [i as f64 * 1e-3, j as f64 * 1e-3]))
            .collect()
    }

    #[test]
    fn a_uniform_strain_reads_the_same_in_every_region() {
        let first = lattice();
        let regions = place(&first);
        assert_eq!(regions.len(), REGIONS);
        assert_eq!(regions[4].number, 5);
        // Region 1 is the top left, 9 the bottom right.
        assert!(
            regions[0].bounds[1] > regions[8].bounds[1]
                && regions[0].bounds[0] < regions[8].bounds[0]
        );
        let mut seen: Vec<usize> = regions.iter().flat_map(|r| r.particles).collect();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), 4 * REGIONS, "gauges share particles");
        let now: Vec<[f64; 2]> = first
            .iter()
            .map(|p| [p[0] * 1.0004, p[1] * (1.0 - 3e-3)])
            .collect();
        let (ax, ra) = read(&regions, &first, &now);
        for k in 0..REGIONS {
            assert!((ax[k] - 3e-3).abs() < 1e-12, "region {}: {}", k + 1, ax[k]);
            assert!((ra[k] + 4e-4).abs() < 1e-12, "region {}: {}", k + 1, ra[k]);
        }
    }

    #[test]
    fn a_collapse_inside_region_five_shows_there_alone() {
        let first = lattice();
        let regions = place(&first);
        // The upper half of region 5's middle column (x 10-19 mm, y above 29.6 mm, reaching up
        // through regions 2 above it) settles by 0.1 mm.
        let now: Vec<[f64; 2]> = first
            .iter()
            .map(|p| {
                let block = p[1] > 29.6e-3 && p[0] > 9.9e-3 && p[0] < 19.1e-3;
                if block {
                    [p[0], p[1] - 1e-4]
                } else {
                    *p
                }
            })
            .collect();
        let (ax, _) = read(&regions, &first, &now);
        for (k, a) in ax.iter().enumerate() {
            if k == 4 {
                assert!(*a > 1e-3, "region 5 does not see the collapse: {a}");
            } else {
                assert!(a.abs() < 1e-12, "region {} sees the collapse: {a}", k + 1);
            }
        }
        let ls = LocalStrains {
            regions,
            frame: vec![0, 1],
            step: vec![0, 1],
            time: vec![0.0, 1.0],
            stress: vec![2.0, 1.0],
            axial: vec![[0.0; REGIONS], ax],
            radial: vec![[0.0; REGIONS]; 2],
        };
        assert_eq!(ls.most_localized().map(|m| m.0), Some(5));
    }
}
