//! The pore network's topology (DESIGN section 6): a Delaunay triangulation of particle centres
//! (spade), its edges (candidate channels) and the grouping of triangles into domains (union-find
//! across edges that are not channels).

use spade::{DelaunayTriangulation, HasPosition, Point2, PositionInTriangulation, Triangulation};

/// No triangle or no domain on this side.
pub const OUTSIDE: u32 = u32::MAX;
/// Edge not on the convex hull.
pub const INTERIOR: u8 = u8::MAX;

/// Sides of the specimen box, for hull edges.
pub const LEFT: u8 = 0;
pub const RIGHT: u8 = 1;
pub const BOTTOM: u8 = 2;
pub const TOP: u8 = 3;

/// Triangles below this area (relative to rmin^2) are merged with a neighbour: a sliver has no
/// room for fluid and its tiny volume would make eq 5.4 arbitrarily stiff.
pub const SLIVER_AREA: f64 = 1e-2;

struct Site {
    p: Point2<f64>,
    index: u32,
}

impl HasPosition for Site {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.p
    }
}

/// Triangles, their edges and which triangles lie on each side of an edge.
#[derive(Debug, Clone, Default)]
pub struct Topology {
    /// Particle storage indices of each triangle, counter-clockwise at triangulation time.
    pub tri: Vec<[u32; 3]>,
    /// Edges as particle pairs (i < j), sorted.
    pub edge: Vec<[u32; 2]>,
    /// The triangles on the two sides of an edge; the second is OUTSIDE for a hull edge.
    pub edge_tri: Vec<[u32; 2]>,
    /// For hull edges the side of the specimen box it lies on, else INTERIOR.
    pub edge_side: Vec<u8>,
    /// The three edges of each triangle (edge k is opposite vertex k).
    pub tri_edge: Vec<[u32; 3]>,
    /// Each particle's triangle corners (3 t + k), by triangle: particle i's are
    /// `corners[corner_start[i]..corner_start[i + 1]]`, in the order of a sweep over the
    /// triangles, so a sum gathered per particle adds in the same order as that sweep.
    pub corner_start: Vec<u32>,
    pub corners: Vec<u32>,
    /// Each particle's edges, ascending: particle i's are
    /// `edges_of[edge_start[i]..edge_start[i + 1]]`.
    pub edge_start: Vec<u32>,
    pub edges_of: Vec<u32>,
}

pub type Locator = Box<dyn Fn([f64; 2]) -> u32 + Send + Sync>;

/// Delaunay triangulation of `pos`; returns the topology and a point locator (point -> triangle)
/// for remapping fluid onto it.
pub fn triangulate(pos: &[[f64; 2]], bounds: ([f64; 2], [f64; 2])) -> (Topology, Locator) {
    let sites: Vec<Site> = pos
        .iter()
        .enumerate()
        .map(|(k, x)| Site {
            p: Point2::new(x[0], x[1]),
            index: k as u32,
        })
        .collect();
    let dt: DelaunayTriangulation<Site> =
        DelaunayTriangulation::bulk_load(sites).expect("finite, distinct particle centres");
    let mut faces: Vec<([u32; 3], usize)> = dt
        .inner_faces()
        .map(|f| {
            let v = f.vertices();
            let mut t = [v[0].data().index, v[1].data().index, v[2].data().index];
            if signed_area(pos, t) < 0.0 {
                t.swap(1, 2);
            }
            (t, f.fix().index())
        })
        .collect();
    // Triangles in the order of their vertices (the particles are numbered along a curve, so
    // this keeps a particle's triangles near each other in memory); the key is unique.
    faces.sort_unstable_by_key(|(t, _)| {
        let mut k = *t;
        k.sort_unstable();
        k
    });
    // spade face index -> our triangle index
    let mut face_map = vec![OUTSIDE; dt.num_all_faces()];
    let mut tri = Vec::with_capacity(faces.len());
    for (t, f) in faces {
        face_map[f] = tri.len() as u32;
        tri.push(t);
    }
    let topo = Topology::from_triangles(tri, pos, bounds);
    let locate = move |x: [f64; 2]| -> u32 {
        let face = match dt.locate(Point2::new(x[0], x[1])) {
            PositionInTriangulation::OnFace(f) => Some(f.index()),
            PositionInTriangulation::OnEdge(e)
            | PositionInTriangulation::OutsideOfConvexHull(e) => {
                let e = dt.directed_edge(e);
                e.face()
                    .as_inner()
                    .or_else(|| e.rev().face().as_inner())
                    .map(|f| f.fix().index())
            }
            PositionInTriangulation::OnVertex(v) => dt
                .vertex(v)
                .out_edges()
                .find_map(|e| e.face().as_inner())
                .map(|f| f.fix().index()),
            PositionInTriangulation::NoTriangulation => None,
        };
        face.map_or(OUTSIDE, |f| face_map[f])
    };
    (topo, Box::new(locate))
}

/// The signed area of triangle `t` [m^2], positive when counter-clockwise.
pub fn signed_area(pos: &[[f64; 2]], t: [u32; 3]) -> f64 {
    let (a, b, c) = (pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]);
    0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]))
}

/// Items of `stride` members each (particles of a triangle or an edge, the domain of a
/// triangle), listed flat in `items`, grouped by member (a counting sort, so each member's items
/// keep their order): the start of each of the `n` members' runs, and the runs of item positions
/// divided by `stride`.
pub(super) fn incidence(items: &[u32], stride: usize, n: usize) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; n + 1];
    for &v in items {
        start[v as usize + 1] += 1;
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut next = start.clone();
    let mut runs = vec![0u32; items.len()];
    for (c, &v) in items.iter().enumerate() {
        runs[next[v as usize] as usize] = (c / stride) as u32;
        next[v as usize] += 1;
    }
    (start, runs)
}

impl Topology {
    /// Edges and adjacency of a triangle list (also used to restore a checkpointed network).
    pub fn from_triangles(
        tri: Vec<[u32; 3]>,
        pos: &[[f64; 2]],
        bounds: ([f64; 2], [f64; 2]),
    ) -> Topology {
        let mut half: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(3 * tri.len());
        for (t, v) in tri.iter().enumerate() {
            for k in 0..3u8 {
                let a = v[(k as usize + 1) % 3];
                let b = v[(k as usize + 2) % 3];
                half.push((a.min(b), a.max(b), t as u32, k));
            }
        }
        half.sort_unstable();
        let mut edge = Vec::new();
        let mut edge_tri = Vec::new();
        let mut tri_edge = vec![[0u32; 3]; tri.len()];
        let mut k = 0;
        while k < half.len() {
            let (a, b, t, side) = half[k];
            let e = edge.len() as u32;
            edge.push([a, b]);
            tri_edge[t as usize][side as usize] = e;
            if k + 1 < half.len() && half[k + 1].0 == a && half[k + 1].1 == b {
                let (_, _, t2, side2) = half[k + 1];
                tri_edge[t2 as usize][side2 as usize] = e;
                edge_tri.push([t, t2]);
                k += 2;
            } else {
                edge_tri.push([t, OUTSIDE]);
                k += 1;
            }
        }
        let (lo, hi) = bounds;
        let edge_side = edge
            .iter()
            .zip(&edge_tri)
            .map(|(e, t)| {
                if t[1] != OUTSIDE {
                    return INTERIOR;
                }
                let (a, b) = (pos[e[0] as usize], pos[e[1] as usize]);
                let m = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
                let d = [m[0] - lo[0], hi[0] - m[0], m[1] - lo[1], hi[1] - m[1]];
                let mut best = 0;
                for s in 1..4 {
                    if d[s] < d[best] {
                        best = s;
                    }
                }
                best as u8
            })
            .collect();
        // Corner 3 t + k of triangle t at each particle, in triangle order.
        let (corner_start, corners) = incidence(tri.as_flattened(), 1, pos.len());
        let (edge_start, edges_of) = incidence(edge.as_flattened(), 2, pos.len());
        Topology {
            tri,
            edge,
            edge_tri,
            edge_side,
            tri_edge,
            corner_start,
            corners,
            edge_start,
            edges_of,
        }
    }

    /// The triangle containing `x`, if any (brute force; used once per rebuild).
    pub fn containing(&self, pos: &[[f64; 2]], x: [f64; 2]) -> Option<u32> {
        self.tri
            .iter()
            .position(|t| {
                let p = [pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]];
                (0..3).all(|k| {
                    let (a, b) = (p[k], p[(k + 1) % 3]);
                    (b[0] - a[0]) * (x[1] - a[1]) - (b[1] - a[1]) * (x[0] - a[0]) >= 0.0
                })
            })
            .map(|t| t as u32)
    }
}

/// Union-find over triangles with path halving; roots are the smallest triangle index so that
/// domain numbering does not depend on the order of unions.
pub struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    pub fn new(n: usize) -> UnionFind {
        UnionFind {
            parent: (0..n as u32).collect(),
        }
    }
    pub fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let g = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = g;
            x = g;
        }
        x
    }
    pub fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = (ra.min(rb), ra.max(rb));
            self.parent[hi as usize] = lo;
        }
    }
}

/// Group triangles into domains: triangles sharing an edge that is not a channel (`open`) are
/// one domain. Returns the domain of each triangle (numbered by first triangle) and the count.
pub fn group_domains(topo: &Topology, open: &[bool]) -> (Vec<u32>, usize) {
    let mut uf = UnionFind::new(topo.tri.len());
    for (e, t) in topo.edge_tri.iter().enumerate() {
        if t[1] != OUTSIDE && open[e] {
            uf.union(t[0], t[1]);
        }
    }
    let mut id = vec![OUTSIDE; topo.tri.len()];
    let mut dom = vec![0u32; topo.tri.len()];
    let mut count = 0u32;
    for t in 0..topo.tri.len() as u32 {
        let r = uf.find(t);
        if id[r as usize] == OUTSIDE {
            id[r as usize] = count;
            count += 1;
        }
        dom[t as usize] = id[r as usize];
    }
    (dom, count as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_with_centre_has_four_triangles_and_eight_edges() {
        let pos = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]];
        let (topo, locate) = triangulate(&pos, ([0.0, 0.0], [1.0, 1.0]));
        assert_eq!(topo.tri.len(), 4);
        assert_eq!(topo.edge.len(), 8);
        for t in &topo.tri {
            assert!(signed_area(&pos, *t) > 0.0);
        }
        let hull: Vec<u8> = topo
            .edge_side
            .iter()
            .copied()
            .filter(|&s| s != INTERIOR)
            .collect();
        assert_eq!(hull.len(), 4);
        for s in [LEFT, RIGHT, BOTTOM, TOP] {
            assert!(hull.contains(&s));
        }
        let t = locate([0.5, 0.1]);
        assert_eq!(topo.containing(&pos, [0.5, 0.1]), Some(t));
        // Everything open: one domain; nothing open: four.
        assert_eq!(group_domains(&topo, &[true; 8]).1, 1);
        assert_eq!(group_domains(&topo, &[false; 8]).1, 4);
        // The centre is a corner of all four triangles, each hull vertex of two.
        let runs: Vec<&[u32]> = (0..5)
            .map(|i| {
                &topo.corners[topo.corner_start[i] as usize..topo.corner_start[i + 1] as usize]
            })
            .collect();
        assert_eq!(
            runs.iter().map(|r| r.len()).collect::<Vec<_>>(),
            [2, 2, 2, 2, 4]
        );
        // Each hull vertex has three edges, the centre four; each edge is at both its ends.
        for i in 0..5 {
            let run = &topo.edges_of[topo.edge_start[i] as usize..topo.edge_start[i + 1] as usize];
            assert_eq!(run.len(), if i == 4 { 4 } else { 3 });
            assert!(run.windows(2).all(|w| w[0] < w[1]));
            assert!(run
                .iter()
                .all(|&e| topo.edge[e as usize].contains(&(i as u32))));
        }
    }

    /// Every corner is listed once, at its own vertex, and each particle's corners come in
    /// triangle order (the order of the serial sweep the gathered sums must repeat).
    #[test]
    fn each_particle_lists_its_corners_in_triangle_order() {
        let tri = [[0, 1, 2], [2, 1, 3], [3, 4, 2], [0, 2, 4]];
        let (start, corners) = incidence(tri.as_flattened(), 1, 6);
        assert_eq!(start, [0, 2, 4, 8, 10, 12, 12]);
        let mut seen = corners.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..12).collect::<Vec<u32>>());
        for i in 0..6 {
            let run = &corners[start[i] as usize..start[i + 1] as usize];
            assert!(run.windows(2).all(|w| w[0] < w[1]));
            assert!(run
                .iter()
                .all(|&c| tri[c as usize / 3][c as usize % 3] as usize == i));
        }
    }
}
