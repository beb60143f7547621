//! Constructive particle packing of a rock specimen (thesis section 2.4.1, fig 2.7; borehole
//! lining after fig 5.8).
//!
//! Place in the pipeline: config -> **pack** -> scene. This module is pure geometry: it takes a
//! specimen shape and a radius range and returns particle centres, radii, groups and the touching
//! pairs that become bonds. It imports nothing else from the crate.
//!
//! Procedure:
//! 1. boundary particles: for a rectangle, four corner particles (radius rmax) touching both
//!    adjacent edges, then a row along each edge, every particle touching the edge and its
//!    predecessor, the last one sized to touch the next corner too; for a disc, a ring touching
//!    the rim, closed the same way; for a borehole, additionally a ring of equal particles lining
//!    the borehole wall. Row radii are drawn uniformly but a draw is replaced by the nearest
//!    radius that keeps the row closable and leaves no row particle recessed between larger
//!    neighbours, where no interior particle could reach it;
//! 2. fill: an advancing front puts each new particle, with a fresh uniform radius, tangent to two
//!    particles already laid at the lowest open pocket. A radius too large for the lowest pocket
//!    goes on to the next one; a pocket that has refused 8 radii takes the largest particle that
//!    fits, which then touches a third neighbour. The fill ends when no particle of radius rmin
//!    fits anywhere inside the boundary particles (the notches between boundary particles and the
//!    edge stay empty);
//! 3. contact repair (thesis: "the radius of the particle is modified and/or the position of the
//!    particle changed so that the number of contact points become at least three"): see
//!    `repair`.
//!
//! Portability: all decisions use `+ - * /` and `sqrt` only, a ChaCha8 stream, explicit
//! tie-breaks by index and no hash-map iteration, so one seed gives the bit-identical packing on
//! every platform.
//!
//! Limits: with rmax/rmin below about 1.5 a corner particle can be out of reach of every interior
//! particle (the square corner of nearly equal discs) and may keep only its two row contacts; the
//! packing's `min_coordination` reports it.

mod assembly;
mod boundary;
mod curve;
pub mod fabric;
mod fill;
mod geom;
pub mod lattice;
mod repair;
#[cfg(test)]
mod tests;

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

use assembly::Assembly;
pub use fill::Order;
#[cfg(test)]
use geom::dist;
use geom::{Tangent, Vec2};

/// Specimen outline.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Rectangle [0,width] x [0,height] [m].
    Rectangle { width: f64, height: f64 },
    /// Disc of the given diameter [m], centred at (diameter/2, diameter/2) (Brazilian test).
    Disc { diameter: f64 },
    /// Rectangle with a central circular borehole of radius `borehole_radius` [m], its wall lined by a
    /// ring of equal particles of radius `lining_radius` [m] (thesis fig 5.8), centred at `centre` [m].
    RectangleWithBorehole {
        width: f64,
        height: f64,
        borehole_radius: f64,
        lining_radius: f64,
        centre: [f64; 2],
    },
    /// Rectangle with a cased borehole (thesis fig 6.12): a ring of equal particles of radius
    /// `thickness / 2` [m] around a bore of radius `inner_radius` [m] centred at `centre` [m], with
    /// one slit of clear width `slit_width` [m] facing +x. Ring particles get group 5 and no bonds
    /// among themselves (the casing moves as one rigid body).
    RectangleWithCasing {
        width: f64,
        height: f64,
        inner_radius: f64,
        thickness: f64,
        slit_width: f64,
        centre: [f64; 2],
    },
}

/// What to pack.
#[derive(Clone, Debug, PartialEq)]
pub struct PackParams {
    pub shape: Shape,
    /// Smallest / largest particle radius [m]; radii drawn uniform in [rmin, rmax].
    pub rmin: f64,
    pub rmax: f64,
    pub seed: u64,
    /// Gap below which two particles count as touching and get a bond, relative to rmin. Default 1e-6.
    /// Accepted: 1e-9 to 0.1.
    pub touch_tolerance: f64,
    /// Which open pocket the fill takes next.
    pub order: Order,
    /// How the packing is laid relative to the specimen (for invariance checks).
    pub orientation: Orientation,
}

/// How a packing is laid relative to the specimen: a result that changes with this beyond the
/// seed-to-seed scatter is an artefact of the packing (DESIGN section 4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Orientation {
    /// Packed as it stands.
    AsPacked,
    /// Packed for the specimen turned by 90 deg, then turned back: (x, y) -> (W - y, x).
    Turned,
    /// Packed for the specimen mirrored in y, then mirrored back: (x, y) -> (x, H - y).
    Mirrored,
}

impl PackParams {
    /// The packing a pipeline's `specimen` section asks for.
    pub fn of(pl: &crate::config::Pipeline) -> PackParams {
        let s = &pl.specimen;
        let shape = match s.shape {
            crate::config::ShapeKind::Rectangle => Shape::Rectangle {
                width: s.width,
                height: s.height,
            },
            crate::config::ShapeKind::Disc => Shape::Disc {
                diameter: s.diameter,
            },
            crate::config::ShapeKind::Borehole => Shape::RectangleWithBorehole {
                width: s.width,
                height: s.height,
                borehole_radius: s.borehole_radius,
                lining_radius: s.lining_radius,
                centre: [
                    0.5 * s.width + s.borehole_offset[0],
                    0.5 * s.height + s.borehole_offset[1],
                ],
            },
            crate::config::ShapeKind::Casing => Shape::RectangleWithCasing {
                width: s.width,
                height: s.height,
                inner_radius: s.borehole_radius,
                thickness: s.casing_thickness,
                slit_width: s.slit_width,
                centre: [
                    0.5 * s.width + s.borehole_offset[0],
                    0.5 * s.height + s.borehole_offset[1],
                ],
            },
        };
        PackParams {
            shape,
            rmin: s.rmin,
            rmax: s.rmax,
            seed: pl.seed,
            touch_tolerance: s.touch_tolerance,
            order: match s.fill {
                crate::config::FillOrder::Random => Order::Random,
                crate::config::FillOrder::Deposition => Order::Deposition,
                crate::config::FillOrder::Radial => Order::Radial,
            },
            orientation: match s.orientation {
                crate::config::PackOrientation::AsPacked => Orientation::AsPacked,
                crate::config::PackOrientation::Turned => Orientation::Turned,
                crate::config::PackOrientation::Mirrored => Orientation::Mirrored,
            },
        }
    }

    /// Parameters with the default touch tolerance (1e-6 of rmin) and the random fill.
    pub fn new(shape: Shape, rmin: f64, rmax: f64, seed: u64) -> Self {
        PackParams {
            shape,
            rmin,
            rmax,
            seed,
            touch_tolerance: 1e-6,
            order: Order::Random,
            orientation: Orientation::AsPacked,
        }
    }
}

/// A packed specimen.
#[derive(Clone, Debug, PartialEq)]
pub struct Packing {
    /// Particle radii [m].
    pub radius: Vec<f64>,
    /// Particle centres [m].
    pub position: Vec<[f64; 2]>,
    /// 0 = interior, 1 = boundary (edge/corner particle laid first), 2 = borehole lining ring.
    pub group: Vec<u8>,
    /// Touching pairs (i < j), sorted by (i, j): these become bonds.
    pub bonds: Vec<[u32; 2]>,
    /// Void fraction of the specimen area, 0..1.
    pub porosity: f64,
    /// Mean number of touching neighbours.
    pub mean_coordination: f64,
    /// Smallest number of bonded neighbours of any particle outside the casing. Casing particles
    /// are exempt: the casing is one rigid body, so its particles carry no bonds among themselves
    /// and need none to be held (one at the slit's edge may touch a single fill particle).
    pub min_coordination: u32,
    /// Fabric tensor and orientation rose of the bonds.
    pub fabric: fabric::Fabric,
}

/// Why a specimen could not be packed.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum PackError {
    #[error(
        "invalid particle radii: rmin = {rmin} m, rmax = {rmax} m (need finite 0 < rmin <= rmax)"
    )]
    InvalidRadii { rmin: f64, rmax: f64 },
    #[error(
        "invalid touch tolerance {0} (need 1e-9 to 0.1, relative to rmin: above rounding noise, \
         below particle size)"
    )]
    InvalidTolerance(f64),
    #[error("invalid specimen {what}: {value} m (need a finite positive value)")]
    InvalidDimension { what: &'static str, value: f64 },
    #[error(
        "specimen {what} of {size} m is too small for rmax = {rmax} m (need at least {need} m)"
    )]
    ShapeTooSmall {
        what: &'static str,
        size: f64,
        rmax: f64,
        need: f64,
    },
    #[error(
        "borehole (radius {borehole_radius} m with lining particles of radius {lining_radius} m at \
         ({cx}, {cy}) m) is not inside the specimen with room for a boundary row and the fill \
         (needs {need} m clearance from every edge)"
    )]
    BoreholeNotInside {
        borehole_radius: f64,
        lining_radius: f64,
        cx: f64,
        cy: f64,
        need: f64,
    },
    #[error(
        "borehole lining radius {lining_radius} m cannot close a ring of at least 3 equal particles \
         around a borehole of radius {borehole_radius} m with less than 10 % radius adjustment"
    )]
    LiningTooCoarse {
        borehole_radius: f64,
        lining_radius: f64,
    },
    #[error(
        "a turned packing is not available for the cased borehole (its slit must face +x); use \
         specimen.orientation: mirrored"
    )]
    CannotTurnCasing,
    #[error(
        "cannot close the boundary row along the {side} with radii in [{rmin}, {rmax}] m; widen the \
         radius range or change the specimen size slightly"
    )]
    BoundaryClosure {
        side: &'static str,
        rmin: f64,
        rmax: f64,
    },
}

/// Radius source: ChaCha8 stream mapped portably to uniform [rmin, rmax].
pub(crate) struct Draw {
    rng: ChaCha8Rng,
    rmin: f64,
    rmax: f64,
}

impl Draw {
    fn new(seed: u64, rmin: f64, rmax: f64) -> Self {
        Draw {
            rng: ChaCha8Rng::seed_from_u64(seed),
            rmin,
            rmax,
        }
    }

    /// Uniform in [0, 1) from the top 53 bits: exact on every platform.
    fn unit(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A unit vector of uniformly random direction (by rejection from the square: portable,
    /// `sqrt` only).
    pub(crate) fn direction(&mut self) -> Vec2 {
        loop {
            let (x, y) = (2.0 * self.unit() - 1.0, 2.0 * self.unit() - 1.0);
            let r2 = x * x + y * y;
            if r2 > 1e-6 && r2 <= 1.0 {
                let r = r2.sqrt();
                return [x / r, y / r];
            }
        }
    }

    /// A fresh radius, uniform in [rmin, rmax] [m].
    pub(crate) fn radius(&mut self) -> f64 {
        self.rmin + (self.rmax - self.rmin) * self.unit()
    }
}

fn check_dimension(what: &'static str, value: f64) -> Result<(), PackError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(PackError::InvalidDimension { what, value })
    }
}

/// Smallest specimen side accepted, in units of rmax: room for boundary rows on both sides and a
/// few particles between them.
const MIN_SIDE_IN_RMAX: f64 = 10.0;

fn check_side(what: &'static str, size: f64, rmax: f64) -> Result<(), PackError> {
    let need = MIN_SIDE_IN_RMAX * rmax;
    if size < need {
        return Err(PackError::ShapeTooSmall {
            what,
            size,
            rmax,
            need,
        });
    }
    Ok(())
}

/// Accepted range of `touch_tolerance` (relative to rmin): tangent particles are computed to
/// about 1e-13 rmin, and a tolerance near the particle size would bond particles far apart.
const MIN_TOUCH_TOLERANCE: f64 = 1e-9;
const MAX_TOUCH_TOLERANCE: f64 = 0.1;

/// Largest relative change of the lining radius accepted to close the borehole ring.
const MAX_LINING_ADJUSTMENT: f64 = 0.1;

/// Straight specimen edges of a `width` x `height` rectangle as inward-facing lines.
fn rectangle_walls(width: f64, height: f64) -> Vec<Tangent> {
    vec![
        Tangent::Line {
            n: [0.0, 1.0],
            d: 0.0,
        },
        Tangent::Line {
            n: [-1.0, 0.0],
            d: -width,
        },
        Tangent::Line {
            n: [0.0, -1.0],
            d: -height,
        },
        Tangent::Line {
            n: [1.0, 0.0],
            d: 0.0,
        },
    ]
}

/// Packs the specimen described by `params`.
pub fn pack(params: &PackParams) -> Result<Packing, PackError> {
    pack_reporting(params, &|_| {})
}

/// Packs the specimen described by `params`, calling `report` with the number of particles laid
/// as the fill goes on (every 1024 particles).
pub fn pack_reporting(params: &PackParams, report: &dyn Fn(usize)) -> Result<Packing, PackError> {
    let laid = |shape: Shape| {
        pack_as_laid(
            &PackParams {
                shape,
                orientation: Orientation::AsPacked,
                ..params.clone()
            },
            report,
        )
    };
    let (w, h) = match params.shape {
        Shape::Rectangle { width, height }
        | Shape::RectangleWithBorehole { width, height, .. }
        | Shape::RectangleWithCasing { width, height, .. } => (width, height),
        Shape::Disc { diameter } => (diameter, diameter),
    };
    let mut p = match params.orientation {
        Orientation::AsPacked => return pack_as_laid(params, report),
        Orientation::Turned => {
            let shape = match params.shape.clone() {
                Shape::Rectangle { width, height } => Shape::Rectangle {
                    width: height,
                    height: width,
                },
                d @ Shape::Disc { .. } => d,
                Shape::RectangleWithBorehole {
                    width,
                    height,
                    borehole_radius,
                    lining_radius,
                    centre,
                } => Shape::RectangleWithBorehole {
                    width: height,
                    height: width,
                    borehole_radius,
                    lining_radius,
                    centre: [centre[1], width - centre[0]],
                },
                Shape::RectangleWithCasing { .. } => return Err(PackError::CannotTurnCasing),
            };
            let mut p = laid(shape)?;
            for q in &mut p.position {
                *q = [w - q[1], q[0]];
            }
            p
        }
        Orientation::Mirrored => {
            let mut shape = params.shape.clone();
            if let Shape::RectangleWithBorehole { centre, .. }
            | Shape::RectangleWithCasing { centre, .. } = &mut shape
            {
                centre[1] = h - centre[1];
            }
            let mut p = laid(shape)?;
            for q in &mut p.position {
                q[1] = h - q[1];
            }
            p
        }
    };
    p.fabric = fabric::Fabric::of(&p.position, p.bonds.iter().copied());
    Ok(p)
}

/// Packs the specimen of `params` as it stands (its orientation is not looked at).
fn pack_as_laid(params: &PackParams, report: &dyn Fn(usize)) -> Result<Packing, PackError> {
    let (rmin, rmax) = (params.rmin, params.rmax);
    if !(rmin.is_finite() && rmax.is_finite() && rmin > 0.0 && rmax >= rmin) {
        return Err(PackError::InvalidRadii { rmin, rmax });
    }
    let tol = params.touch_tolerance;
    if !(MIN_TOUCH_TOLERANCE..=MAX_TOUCH_TOLERANCE).contains(&tol) {
        return Err(PackError::InvalidTolerance(tol));
    }
    let touch_gap = tol * rmin;
    // Overlap allowed between boundary particles laid exactly touching (rounding only).
    let row_tol = 1e-11 * rmin;
    let mut draw = Draw::new(params.seed, rmin, rmax);

    let closure = |side: &'static str| PackError::BoundaryClosure { side, rmin, rmax };

    let (mut asm, specimen_area) = match params.shape {
        Shape::Rectangle { width, height } => {
            check_dimension("width", width)?;
            check_dimension("height", height)?;
            check_side("width", width, rmax)?;
            check_side("height", height, rmax)?;
            let mut asm = Assembly::new(
                [0.0, 0.0],
                [width, height],
                rectangle_walls(width, height),
                rmin,
                rmax,
                touch_gap,
            );
            let rows = boundary::rectangle_rows(width, height, &mut draw, rmin, rmax, row_tol)
                .map_err(closure)?;
            for (p, r) in rows {
                asm.add(p, r, 1);
            }
            (asm, width * height)
        }
        Shape::Disc { diameter } => {
            check_dimension("diameter", diameter)?;
            check_side("diameter", diameter, rmax)?;
            let rim = 0.5 * diameter;
            let c = [rim, rim];
            let walls = vec![Tangent::Circle {
                c,
                rho: rim,
                sigma: -1.0,
            }];
            let mut asm = Assembly::new(
                [0.0, 0.0],
                [diameter, diameter],
                walls,
                rmin,
                rmax,
                touch_gap,
            );
            let ring = boundary::rim_ring(c, rim, &mut draw, rmin, rmax, row_tol)
                .map_err(|_| closure("rim"))?;
            for (p, r) in ring {
                asm.add(p, r, 1);
            }
            (asm, std::f64::consts::PI * rim * rim)
        }
        Shape::RectangleWithBorehole {
            width,
            height,
            borehole_radius,
            lining_radius,
            centre,
        } => {
            check_dimension("width", width)?;
            check_dimension("height", height)?;
            check_dimension("borehole radius", borehole_radius)?;
            check_dimension("lining radius", lining_radius)?;
            check_side("width", width, rmax)?;
            check_side("height", height, rmax)?;
            // Lining ring plus a boundary row plus room for fill between them, on every side.
            let need = borehole_radius + 2.0 * lining_radius + 4.0 * rmax;
            hole_inside(centre, width, height, need, borehole_radius, lining_radius)?;
            let coarse = PackError::LiningTooCoarse {
                borehole_radius,
                lining_radius,
            };
            let start = draw.direction();
            let (lining, r_lining) =
                boundary::lining_ring(centre, borehole_radius, lining_radius, start)
                    .ok_or(coarse.clone())?;
            if (r_lining - lining_radius).abs() > MAX_LINING_ADJUSTMENT * lining_radius {
                return Err(coarse);
            }
            let ring = (lining, r_lining, 2);
            let edge = ([width, height], rmin, rmax, touch_gap, row_tol);
            holed_box(edge, centre, borehole_radius, ring, &mut draw).map_err(closure)?
        }
        Shape::RectangleWithCasing {
            width,
            height,
            inner_radius,
            thickness,
            slit_width,
            centre,
        } => {
            check_dimension("width", width)?;
            check_dimension("height", height)?;
            check_dimension("borehole radius", inner_radius)?;
            check_dimension("casing thickness", thickness)?;
            check_side("width", width, rmax)?;
            check_side("height", height, rmax)?;
            let need = inner_radius + thickness + 4.0 * rmax;
            hole_inside(centre, width, height, need, inner_radius, 0.5 * thickness)?;
            let rc = 0.5 * thickness;
            let (ring, rho) = boundary::casing_ring(centre, inner_radius, rc, slit_width).ok_or(
                PackError::LiningTooCoarse {
                    borehole_radius: inner_radius,
                    lining_radius: rc,
                },
            )?;
            // The fill keeps out of the bore and the slit: the casing's inner circle.
            let ring = (ring, rc, crate::state::group::CASING);
            let edge = ([width, height], rmin, rmax, touch_gap, row_tol);
            holed_box(edge, centre, rho - rc, ring, &mut draw).map_err(closure)?
        }
    };

    let origin = match params.shape {
        Shape::Rectangle { width, height } => [0.5 * width, 0.5 * height],
        Shape::Disc { diameter } => [0.5 * diameter, 0.5 * diameter],
        Shape::RectangleWithBorehole { centre, .. } | Shape::RectangleWithCasing { centre, .. } => {
            centre
        }
    };
    let solid = matches!(params.shape, Shape::Rectangle { .. } | Shape::Disc { .. });
    if params.order == Order::Radial && solid {
        seed_cluster(&mut asm, origin, &mut draw);
    }
    let mut front = fill::Front::new(params.order, origin, params.seed);
    for n in 0..asm.len() as u32 {
        fill::open_pockets(&asm, &mut front, n, true);
    }
    fill::fill(&mut asm, &mut front, &mut draw, report);
    repair::ensure_three_contacts(&mut asm, &mut draw);

    Ok(finish(asm, specimen_area))
}

/// Three mutually touching particles about `origin`, turned by a random angle: the nucleus a
/// radial front grows from in a specimen without a hole.
fn seed_cluster(asm: &mut Assembly, origin: Vec2, draw: &mut Draw) {
    let (r1, r2, r3) = (draw.radius(), draw.radius(), draw.radius());
    let theta = 2.0 * std::f64::consts::PI * draw.unit();
    let a = asm.add(origin, r1, 0);
    let p2 = [
        origin[0] + (r1 + r2) * theta.cos(),
        origin[1] + (r1 + r2) * theta.sin(),
    ];
    asm.add(p2, r2, 0);
    let side = if draw.unit() < 0.5 { 1.0 } else { -1.0 };
    if let Some(p3) = Tangent::particle(p2, r2).tangent_with(asm.pos[a as usize], r1, r3, side) {
        asm.add(p3, r3, 0);
    }
}

/// The hole (a ring of radius `need` about `centre`) must leave room for the boundary rows.
fn hole_inside(
    centre: [f64; 2],
    width: f64,
    height: f64,
    need: f64,
    borehole_radius: f64,
    lining_radius: f64,
) -> Result<(), PackError> {
    let [cx, cy] = centre;
    let clear = cx.min(cy).min(width - cx).min(height - cy);
    if !(cx.is_finite() && cy.is_finite()) || clear < need {
        return Err(PackError::BoreholeNotInside {
            borehole_radius,
            lining_radius,
            cx,
            cy,
            need,
        });
    }
    Ok(())
}

/// A rectangle's walls and boundary rows with a circular hole of radius `hole` at `centre` whose
/// wall is lined by `ring` (centres, radius, group): the assembly before the fill and the
/// specimen's area [m^2]. `edge`: size [m], rmin, rmax, touch gap and row tolerance [m].
fn holed_box(
    edge: ([f64; 2], f64, f64, f64, f64),
    centre: [f64; 2],
    hole: f64,
    ring: (Vec<Vec2>, f64, u8),
    draw: &mut Draw,
) -> Result<(Assembly, f64), &'static str> {
    let ([width, height], rmin, rmax, touch_gap, row_tol) = edge;
    let mut walls = rectangle_walls(width, height);
    walls.push(Tangent::particle(centre, hole));
    let mut asm = Assembly::new([0.0, 0.0], [width, height], walls, rmin, rmax, touch_gap);
    for (p, r) in boundary::rectangle_rows(width, height, draw, rmin, rmax, row_tol)? {
        asm.add(p, r, 1);
    }
    let (centres, r, group) = ring;
    for p in centres {
        asm.add(p, r, group);
    }
    Ok((asm, width * height - std::f64::consts::PI * hole * hole))
}

/// Bonds and statistics of the finished assembly (particles removed during repair dropped), the
/// particles numbered along a Hilbert curve over cells of rmin (`curve`): neighbours in the
/// specimen are neighbours in memory, whatever order the fill laid them in.
fn finish(asm: Assembly, specimen_area: f64) -> Packing {
    let alive: Vec<u32> = (0..asm.len() as u32)
        .filter(|&i| asm.alive[i as usize])
        .collect();
    let at: Vec<[f64; 2]> = alive.iter().map(|&i| asm.pos[i as usize]).collect();
    let order: Vec<u32> = curve::hilbert_order(&at, asm.rmin)
        .into_iter()
        .map(|k| alive[k as usize])
        .collect();
    // New index of every alive particle.
    let mut index = vec![u32::MAX; asm.len()];
    for (new, &old) in order.iter().enumerate() {
        index[old as usize] = new as u32;
    }
    let n = order.len();
    let mut bonds: Vec<[u32; 2]> = Vec::new();
    let mut count = vec![0u32; n];
    let mut contacts = Vec::new();
    let casing = crate::state::group::CASING;
    for (a, &i) in order.iter().enumerate() {
        let a = a as u32;
        asm.contacts(i, &mut contacts);
        let gi = asm.group[i as usize];
        // The casing is one rigid body: no bonds inside it.
        let mut partners: Vec<u32> = contacts
            .iter()
            .filter(|&&j| !(gi == casing && asm.group[j as usize] == casing))
            .map(|&j| index[j as usize])
            .filter(|&b| b > a)
            .collect();
        partners.sort_unstable();
        for b in partners {
            bonds.push([a, b]);
            count[a as usize] += 1;
            count[b as usize] += 1;
        }
    }
    let radius: Vec<f64> = order.iter().map(|&i| asm.rad[i as usize]).collect();
    let position: Vec<[f64; 2]> = order.iter().map(|&i| asm.pos[i as usize]).collect();
    let group: Vec<u8> = order.iter().map(|&i| asm.group[i as usize]).collect();
    let solid: f64 = radius.iter().map(|r| std::f64::consts::PI * r * r).sum();
    let mean_coordination = if n == 0 {
        0.0
    } else {
        2.0 * bonds.len() as f64 / n as f64
    };
    let min_coordination = smallest_coordination(&count, &group);
    Packing {
        fabric: fabric::Fabric::of(&position, bonds.iter().copied()),
        min_coordination,
        mean_coordination,
        porosity: 1.0 - solid / specimen_area,
        bonds,
        radius,
        position,
        group,
    }
}

/// Smallest of the bond counts `count` over the particles outside the casing (`group`): the
/// casing is one rigid body whose particles need no bonds to be held.
pub fn smallest_coordination(count: &[u32], group: &[u8]) -> u32 {
    count
        .iter()
        .zip(group)
        .filter(|(_, &g)| g != crate::state::group::CASING)
        .map(|(&c, _)| c)
        .min()
        .unwrap_or(0)
}

/// Clearance between particles `i` and `j` of a packing [m] (negative = overlap).
#[cfg(test)]
pub(crate) fn pair_gap(p: &Packing, i: usize, j: usize) -> f64 {
    dist(p.position[i], p.position[j]) - p.radius[i] - p.radius[j]
}
