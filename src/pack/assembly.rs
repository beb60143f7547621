//! The growing particle assembly: particle arrays, the neighbour grid and clearance queries.

use super::geom::{dist, Tangent, Vec2};

/// Uniform grid over the specimen's bounding box for neighbour queries.
struct Grid {
    x0: f64,
    y0: f64,
    /// Cell edge [m] (twice the largest radius).
    cell: f64,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<u32>>,
}

impl Grid {
    fn new(lo: Vec2, hi: Vec2, cell: f64) -> Self {
        let nx = (((hi[0] - lo[0]) / cell).ceil() as usize).max(1);
        let ny = (((hi[1] - lo[1]) / cell).ceil() as usize).max(1);
        Grid {
            x0: lo[0],
            y0: lo[1],
            cell,
            nx,
            ny,
            cells: vec![Vec::new(); nx * ny],
        }
    }

    #[inline]
    fn coord(&self, v: f64, origin: f64, n: usize) -> usize {
        let c = ((v - origin) / self.cell).floor();
        if c <= 0.0 {
            0
        } else {
            (c as usize).min(n - 1)
        }
    }

    #[inline]
    fn cell_of(&self, p: Vec2) -> usize {
        self.coord(p[1], self.y0, self.ny) * self.nx + self.coord(p[0], self.x0, self.nx)
    }

    /// Calls `f` for every particle filed in a cell that meets the square of half-side `reach`
    /// around `p`.
    #[inline]
    fn visit(&self, p: Vec2, reach: f64, mut f: impl FnMut(u32)) {
        let ix0 = self.coord(p[0] - reach, self.x0, self.nx);
        let ix1 = self.coord(p[0] + reach, self.x0, self.nx);
        let iy0 = self.coord(p[1] - reach, self.y0, self.ny);
        let iy1 = self.coord(p[1] + reach, self.y0, self.ny);
        for iy in iy0..=iy1 {
            for ix in ix0..=ix1 {
                for &k in &self.cells[iy * self.nx + ix] {
                    f(k);
                }
            }
        }
    }
}

/// Particles laid so far, with the specimen boundary they must stay inside.
pub(crate) struct Assembly {
    /// Centres [m].
    pub pos: Vec<Vec2>,
    /// Radii [m].
    pub rad: Vec<f64>,
    /// 0 interior, 1 boundary row, 2 borehole lining.
    pub group: Vec<u8>,
    /// False for particles taken out again during contact repair (dropped from the result).
    pub alive: Vec<bool>,
    /// Specimen boundary pieces; a particle is inside when its clearance to each is >= 0.
    pub walls: Vec<Tangent>,
    /// Smallest and largest fill radius [m].
    pub rmin: f64,
    pub rmax: f64,
    /// Largest radius present (the lining ring may exceed rmax) [m].
    pub r_big: f64,
    /// Overlap accepted when placing, well inside the reported 1e-9 rmin [m].
    pub place_tol: f64,
    /// Gap below which two particles count as touching [m].
    pub touch_gap: f64,
    grid: Grid,
}

/// Something a trial disc runs into.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Hit {
    Particle(u32),
    Wall(u32),
}

impl Assembly {
    pub(crate) fn new(
        lo: Vec2,
        hi: Vec2,
        walls: Vec<Tangent>,
        rmin: f64,
        rmax: f64,
        touch_gap: f64,
    ) -> Self {
        Assembly {
            pos: Vec::new(),
            rad: Vec::new(),
            group: Vec::new(),
            alive: Vec::new(),
            walls,
            rmin,
            rmax,
            r_big: rmax,
            place_tol: 1e-11 * rmin,
            touch_gap,
            grid: Grid::new(lo, hi, 2.0 * rmax),
        }
    }

    pub(crate) fn len(&self) -> usize {
        self.pos.len()
    }

    pub(crate) fn add(&mut self, p: Vec2, r: f64, group: u8) -> u32 {
        let i = self.pos.len() as u32;
        self.pos.push(p);
        self.rad.push(r);
        self.group.push(group);
        self.alive.push(true);
        if r > self.r_big {
            self.r_big = r;
        }
        let c = self.grid.cell_of(p);
        self.grid.cells[c].push(i);
        i
    }

    /// Takes particle `i` out of the assembly (its slot stays, marked dead).
    pub(crate) fn remove(&mut self, i: u32) {
        let c = self.grid.cell_of(self.pos[i as usize]);
        let cell = &mut self.grid.cells[c];
        let k = cell.binary_search(&i).expect("particle filed in its cell");
        cell.remove(k);
        self.alive[i as usize] = false;
    }

    /// Puts a removed particle `i` back where it was.
    pub(crate) fn restore(&mut self, i: u32) {
        let c = self.grid.cell_of(self.pos[i as usize]);
        let cell = &mut self.grid.cells[c];
        let at = cell.partition_point(|&x| x < i);
        cell.insert(at, i);
        self.alive[i as usize] = true;
    }

    /// Moves particle `i` to a new centre and radius.
    pub(crate) fn relocate(&mut self, i: u32, p: Vec2, r: f64) {
        let old = self.grid.cell_of(self.pos[i as usize]);
        let new = self.grid.cell_of(p);
        if old != new {
            let cell = &mut self.grid.cells[old];
            let k = cell.binary_search(&i).expect("particle filed in its cell");
            cell.remove(k);
            // Keep cells sorted by index so visiting order never depends on move history.
            let cell = &mut self.grid.cells[new];
            let at = cell.partition_point(|&x| x < i);
            cell.insert(at, i);
        }
        self.pos[i as usize] = p;
        self.rad[i as usize] = r;
    }

    /// Visits particles whose centres may lie within `reach` of `p`.
    #[inline]
    pub(crate) fn near(&self, p: Vec2, reach: f64, f: impl FnMut(u32)) {
        self.grid.visit(p, reach, f);
    }

    /// Clearance of a trial disc to the wall `w`.
    #[inline]
    pub(crate) fn wall_gap(&self, w: u32, p: Vec2, r: f64) -> f64 {
        self.walls[w as usize].gap(p, r)
    }

    /// Distance of a point from the nearest piece of specimen boundary [m].
    pub(crate) fn depth(&self, p: Vec2) -> f64 {
        self.walls
            .iter()
            .map(|w| w.gap(p, 0.0))
            .fold(f64::INFINITY, f64::min)
    }

    /// Tightest clearance [m] of a trial disc (`p`, `r`) to particles and walls, ignoring
    /// `skip`; returns (clearance, what). Clearance is +inf when nothing is near.
    pub(crate) fn tightest(&self, p: Vec2, r: f64, skip: &[Hit]) -> (f64, Option<Hit>) {
        let mut best = (f64::INFINITY, None);
        self.near(p, r + self.r_big, |k| {
            let hit = Hit::Particle(k);
            if skip.contains(&hit) {
                return;
            }
            let g = dist(p, self.pos[k as usize]) - self.rad[k as usize] - r;
            if g < best.0 {
                best = (g, Some(hit));
            }
        });
        for w in 0..self.walls.len() as u32 {
            let hit = Hit::Wall(w);
            if skip.contains(&hit) {
                continue;
            }
            let g = self.wall_gap(w, p, r);
            if g < best.0 {
                best = (g, Some(hit));
            }
        }
        best
    }

    /// The tangency object behind a hit.
    pub(crate) fn tangent_of(&self, h: Hit) -> Tangent {
        match h {
            Hit::Particle(k) => Tangent::particle(self.pos[k as usize], self.rad[k as usize]),
            Hit::Wall(w) => self.walls[w as usize],
        }
    }

    /// Particles touching particle `i` (gap below the touch tolerance), in index order.
    pub(crate) fn contacts(&self, i: u32, out: &mut Vec<u32>) {
        out.clear();
        let p = self.pos[i as usize];
        let r = self.rad[i as usize];
        self.near(p, r + self.r_big + self.touch_gap, |k| {
            if k != i && dist(p, self.pos[k as usize]) - self.rad[k as usize] - r < self.touch_gap {
                out.push(k);
            }
        });
        out.sort_unstable();
    }

    /// Number of particles touching particle `i`.
    pub(crate) fn contact_count(&self, i: u32) -> u32 {
        let p = self.pos[i as usize];
        let r = self.rad[i as usize];
        let mut n = 0;
        self.near(p, r + self.r_big + self.touch_gap, |k| {
            if k != i && dist(p, self.pos[k as usize]) - self.rad[k as usize] - r < self.touch_gap {
                n += 1;
            }
        });
        n
    }
}
