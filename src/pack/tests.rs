//! Property tests of the packing: brute-force checks on small specimens.

use super::*;

const RMIN: f64 = 0.5e-3;
const RMAX: f64 = 1.0e-3;
/// Overlap accepted between particles [m] (numerical only).
const OVERLAP_TOL: f64 = 1e-9 * RMIN;

fn params(shape: Shape, seed: u64) -> PackParams {
    PackParams::new(shape, RMIN, RMAX, seed)
}

fn rect(width_mm: f64, height_mm: f64) -> Shape {
    Shape::Rectangle {
        width: width_mm * 1e-3,
        height: height_mm * 1e-3,
    }
}

fn borehole_shape() -> Shape {
    Shape::RectangleWithBorehole {
        width: 0.04,
        height: 0.04,
        borehole_radius: 0.004,
        lining_radius: 0.0007,
        centre: [0.02, 0.02],
    }
}

/// Clearance of particle `i` to the specimen outline [m] (negative = sticking out).
fn outline_gap(shape: &Shape, p: [f64; 2], r: f64) -> f64 {
    let in_box = |width: f64, height: f64| {
        (p[0] - r)
            .min(p[1] - r)
            .min(width - p[0] - r)
            .min(height - p[1] - r)
    };
    match *shape {
        Shape::Rectangle { width, height } => in_box(width, height),
        Shape::Disc { diameter } => {
            let c = [0.5 * diameter, 0.5 * diameter];
            0.5 * diameter - r - dist(p, c)
        }
        Shape::RectangleWithBorehole {
            width,
            height,
            borehole_radius: hole,
            centre,
            ..
        }
        | Shape::RectangleWithCasing {
            width,
            height,
            inner_radius: hole,
            centre,
            ..
        } => in_box(width, height).min(dist(p, centre) - r - hole),
    }
}

/// All pairs closer than `gap` [m], brute force, sorted.
fn pairs_within(p: &Packing, gap: f64) -> Vec<[u32; 2]> {
    let n = p.radius.len();
    let mut out = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            if pair_gap(p, i, j) < gap {
                out.push([i as u32, j as u32]);
            }
        }
    }
    out
}

/// Checks everything a packing promises, by brute force.
fn assert_valid(shape: &Shape, p: &Packing, touch_tolerance: f64) {
    let n = p.radius.len();
    assert!(n > 0);
    assert_eq!(p.position.len(), n);
    assert_eq!(p.group.len(), n);
    let touch = touch_tolerance * RMIN;

    for i in 0..n {
        let r = p.radius[i];
        if p.group[i] != 2 {
            assert!(
                (RMIN..=RMAX).contains(&r) || (r - RMIN).abs() <= 1e-12 * RMIN,
                "radius {r} of particle {i} out of range"
            );
        }
        assert!(p.group[i] <= 2);
        let g = outline_gap(shape, p.position[i], r);
        assert!(
            g >= -OVERLAP_TOL,
            "particle {i} sticks out of the specimen by {} m",
            -g
        );
    }

    // Bonds are exactly the brute-force touching pairs, no pair overlaps.
    let touching = pairs_within(p, touch);
    assert_eq!(
        p.bonds, touching,
        "bonds differ from brute-force touching pairs"
    );
    let overlapping = pairs_within(p, -OVERLAP_TOL);
    assert!(
        overlapping.is_empty(),
        "overlapping pairs: {:?}",
        &overlapping[..overlapping.len().min(5)]
    );

    // At least three contacts each.
    let mut count = vec![0u32; n];
    for b in &p.bonds {
        assert!(b[0] < b[1]);
        count[b[0] as usize] += 1;
        count[b[1] as usize] += 1;
    }
    for (i, &c) in count.iter().enumerate() {
        assert!(
            c >= 3,
            "particle {i} (group {}) has only {c} contacts",
            p.group[i]
        );
    }
    assert_eq!(p.min_coordination, *count.iter().min().unwrap());
    let mean = 2.0 * p.bonds.len() as f64 / n as f64;
    assert!((p.mean_coordination - mean).abs() < 1e-12);
    assert!(p.porosity > 0.0 && p.porosity < 1.0);
}

/// No particle of radius rmin fits anywhere: every disc of radius rmin tangent to two particles
/// (or to a particle and a straight edge) overlaps something or leaves the specimen.
fn assert_complete(shape: &Shape, p: &Packing) {
    let n = p.radius.len();
    let fits = |c: [f64; 2], skip: &[usize]| -> bool {
        if outline_gap(shape, c, RMIN) < -1e-9 * RMIN {
            return false;
        }
        (0..n).all(|k| {
            skip.contains(&k) || dist(c, p.position[k]) - p.radius[k] - RMIN >= -1e-9 * RMIN
        })
    };
    for i in 0..n {
        for j in i + 1..n {
            if pair_gap(p, i, j) > 2.0 * RMIN {
                continue;
            }
            for side in [1.0, -1.0] {
                let c = geom::circle_intersection(
                    p.position[i],
                    p.radius[i] + RMIN,
                    p.position[j],
                    p.radius[j] + RMIN,
                    side,
                );
                if let Some(c) = c {
                    assert!(
                        !fits(c, &[i, j]),
                        "a particle of radius rmin still fits at {c:?} (against {i} and {j})"
                    );
                }
            }
        }
    }
}

#[test]
fn rectangles_are_valid_and_complete() {
    let shape = rect(30.0, 60.0);
    for seed in 1..=6 {
        let p = pack(&params(shape.clone(), seed)).unwrap();
        assert_valid(&shape, &p, 1e-6);
        assert_complete(&shape, &p);
    }
}

#[test]
fn boundary_rows_touch_the_edges_and_each_other() {
    let (w, h) = (0.03, 0.06);
    let p = pack(&params(rect(30.0, 60.0), 11)).unwrap();
    let touch = 1e-6 * RMIN;
    let boundary: Vec<usize> = (0..p.radius.len()).filter(|&i| p.group[i] == 1).collect();
    assert!(boundary.len() > 100);
    for &i in &boundary {
        let [x, y] = p.position[i];
        let r = p.radius[i];
        let edge_gap = (x - r)
            .abs()
            .min((y - r).abs())
            .min((w - x - r).abs())
            .min((h - y - r).abs());
        assert!(
            edge_gap < touch,
            "boundary particle {i} is {edge_gap} m off the edge"
        );
        // Each touches two boundary neighbours: the rows are closed without gaps.
        let row_contacts = boundary
            .iter()
            .filter(|&&j| j != i && pair_gap(&p, i, j) < touch)
            .count();
        assert!(
            row_contacts >= 2,
            "boundary particle {i} has {row_contacts} row contacts"
        );
    }
    // Corner particles touch both adjacent edges.
    for &[cx, cy] in &[
        [RMAX, RMAX],
        [w - RMAX, RMAX],
        [w - RMAX, h - RMAX],
        [RMAX, h - RMAX],
    ] {
        assert!(boundary
            .iter()
            .any(|&i| dist(p.position[i], [cx, cy]) < 1e-12));
    }
}

#[test]
fn porosity_matches_thesis_range() {
    let p = pack(&params(rect(50.0, 100.0), 1)).unwrap();
    assert!(
        (0.17..=0.21).contains(&p.porosity),
        "porosity {} outside 17-21 % (thesis table 2.4: 18.9 %)",
        p.porosity
    );
}

fn bits(p: &Packing) -> Vec<u64> {
    let mut v: Vec<u64> = p.radius.iter().map(|x| x.to_bits()).collect();
    v.extend(
        p.position
            .iter()
            .flat_map(|q| [q[0].to_bits(), q[1].to_bits()]),
    );
    v.push(p.porosity.to_bits());
    v.push(p.mean_coordination.to_bits());
    v
}

#[test]
fn same_seed_same_packing_other_seed_other_packing() {
    let shape = rect(30.0, 60.0);
    let a = pack(&params(shape.clone(), 42)).unwrap();
    let b = pack(&params(shape.clone(), 42)).unwrap();
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.bonds, b.bonds);
    assert_eq!(a.group, b.group);
    let c = pack(&params(shape, 43)).unwrap();
    assert_ne!(bits(&a), bits(&c));
}

/// FNV-1a over the bits of a packing.
fn fingerprint(p: &Packing) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for x in bits(p) {
        eat(x);
    }
    for b in &p.bonds {
        eat(((b[0] as u64) << 32) | b[1] as u64);
    }
    for &g in &p.group {
        eat(g as u64);
    }
    h
}

/// Guards portability: the packing for a fixed seed must be the same bits on every platform and
/// build profile, for each fill order. If the algorithm is changed on purpose, update the
/// expected values.
#[test]
fn fixed_seed_fingerprint() {
    let mut got = Vec::new();
    for order in [Order::Deposition, Order::Random, Order::Radial] {
        let mut prm = params(rect(20.0, 20.0), 7);
        prm.order = order;
        let p = pack(&prm).unwrap();
        got.push((order, p.radius.len(), fingerprint(&p)));
    }
    assert_eq!(
        got,
        [
            (Order::Deposition, 183, 13_712_491_672_168_063_960),
            (Order::Random, 186, 17_058_389_880_131_346_273),
            (Order::Radial, 194, 16_862_674_063_469_786_439),
        ],
        "fingerprint changed"
    );
}

/// Particles are numbered along the curve, not in laying order: a bond joins particles whose
/// indices are close. On a 60 x 60 mm square (1,628 particles, seed 3) nine bonds in ten join
/// particles within 2.5% of the count of each other along the Hilbert curve, against 18% in the
/// random fill's laying order (measured; the laying order's median is small, its tail long).
#[test]
fn bonded_particles_are_numbered_close_together() {
    let p = pack(&params(rect(60.0, 60.0), 3)).unwrap();
    let n = p.radius.len() as f64;
    let mut gaps: Vec<u32> = p.bonds.iter().map(|b| b[1] - b[0]).collect();
    gaps.sort_unstable();
    let p90 = gaps[gaps.len() * 9 / 10] as f64;
    assert!(
        p90 < 0.06 * n,
        "90th percentile index distance {p90} of {n} particles"
    );
}

/// Touching pairs (gap below `gap` [m]) by a sweep along x, sorted.
fn touching_pairs(p: &Packing, gap: f64) -> Vec<[u32; 2]> {
    let mut by_x: Vec<u32> = (0..p.radius.len() as u32).collect();
    by_x.sort_by(|&a, &b| p.position[a as usize][0].total_cmp(&p.position[b as usize][0]));
    let rbig = p.radius.iter().copied().fold(0.0, f64::max);
    let mut out = Vec::new();
    for (k, &i) in by_x.iter().enumerate() {
        for &j in &by_x[k + 1..] {
            let dx = p.position[j as usize][0] - p.position[i as usize][0];
            if dx > 2.0 * rbig + gap {
                break;
            }
            if pair_gap(p, i as usize, j as usize) < gap {
                out.push([i.min(j), i.max(j)]);
            }
        }
    }
    out.sort_unstable();
    out
}

/// The specimens of the shipped pipelines: (what, shape, rmin, rmax) [m].
fn shipped_specimens() -> Vec<(&'static str, Shape, f64, f64)> {
    let mm = 1e-3;
    vec![
        ("UCS 100 x 200 mm", rect(100.0, 200.0), 0.5 * mm, 1.0 * mm),
        (
            "Brazilian disc d 100 mm",
            Shape::Disc {
                diameter: 100.0 * mm,
            },
            0.5 * mm,
            1.0 * mm,
        ),
        (
            "lined borehole 100 x 100 mm",
            Shape::RectangleWithBorehole {
                width: 100.0 * mm,
                height: 100.0 * mm,
                borehole_radius: 10.0 * mm,
                lining_radius: 0.5 * mm,
                centre: [50.0 * mm, 50.0 * mm],
            },
            0.5 * mm,
            1.0 * mm,
        ),
        (
            "cased borehole 200 x 200 mm",
            Shape::RectangleWithCasing {
                width: 200.0 * mm,
                height: 200.0 * mm,
                inner_radius: 10.0 * mm,
                thickness: 2.0 * mm,
                slit_width: 0.5 * mm,
                centre: [100.0 * mm, 100.0 * mm],
            },
            1.0 * mm,
            2.0 * mm,
        ),
    ]
}

/// Is the fabric isotropic to the tolerances: |phi_xx - phi_yy| and |phi_xy| at most
/// 0.02, every 15-degree rose bin within 20 % of the mean?
fn isotropic(f: &fabric::Fabric) -> bool {
    f.deviator() <= 0.02 && f.phi[2].abs() <= 0.02 && f.rose_spread() <= 0.2
}

#[test]
fn the_random_fill_has_no_preferred_direction() {
    for (what, shape, rmin, rmax) in shipped_specimens() {
        for seed in 1..=3 {
            let p = pack(&PackParams::new(shape.clone(), rmin, rmax, seed)).unwrap();
            let touching = fabric::Fabric::of(&p.position, touching_pairs(&p, 1e-6 * rmin));
            for (pairs, f) in [("bonds", &p.fabric), ("touching pairs", &touching)] {
                assert!(isotropic(f), "{what}, seed {seed}, {pairs}: {f:?}");
            }
            // Thesis table 2.4: 18.9 % at rmax / rmin = 2.
            assert!(
                (0.179..=0.199).contains(&p.porosity),
                "{what}, seed {seed}: porosity {}",
                p.porosity
            );
            assert!(p.min_coordination >= 3, "{what}, seed {seed}");
        }
    }
}

/// The check above can fail: sequential deposition leaves a vertical fabric (phi_yy > phi_xx,
/// few bonds near the horizontal).
#[test]
fn the_deposition_fill_has_a_vertical_fabric() {
    let mut prm = params(rect(100.0, 200.0), 1);
    prm.order = Order::Deposition;
    let f = pack(&prm).unwrap().fabric;
    assert!(
        !isotropic(&f) && f.phi[1] - f.phi[0] > 0.1 && f.rose[0] < 0.6,
        "{f:?}"
    );
}

#[test]
fn disc_is_valid_with_closed_rim_ring() {
    let diameter = 0.03;
    let shape = Shape::Disc { diameter };
    let c = [0.5 * diameter, 0.5 * diameter];
    let touch = 1e-6 * RMIN;
    for seed in 1..=3 {
        let p = pack(&params(shape.clone(), seed)).unwrap();
        assert_valid(&shape, &p, 1e-6);
        assert_complete(&shape, &p);
        let ring: Vec<usize> = (0..p.radius.len()).filter(|&i| p.group[i] == 1).collect();
        assert!(ring.len() > 40);
        for &i in &ring {
            let rim_gap = 0.5 * diameter - p.radius[i] - dist(p.position[i], c);
            assert!(
                rim_gap.abs() < touch,
                "ring particle {i} is {rim_gap} m off the rim"
            );
            let ring_contacts = ring
                .iter()
                .filter(|&&j| j != i && pair_gap(&p, i, j) < touch)
                .count();
            assert_eq!(
                ring_contacts, 2,
                "ring particle {i} touches {ring_contacts} ring neighbours"
            );
        }
    }
}

#[test]
fn borehole_is_lined_by_a_closed_ring_of_equal_particles() {
    let shape = borehole_shape();
    let Shape::RectangleWithBorehole {
        borehole_radius,
        lining_radius,
        centre,
        ..
    } = shape
    else {
        unreachable!()
    };
    let touch = 1e-6 * RMIN;
    for seed in 1..=3 {
        let p = pack(&params(shape.clone(), seed)).unwrap();
        assert_valid(&shape, &p, 1e-6);
        assert_complete(&shape, &p);
        let lining: Vec<usize> = (0..p.radius.len()).filter(|&i| p.group[i] == 2).collect();
        assert!(lining.len() >= 3);
        let r0 = p.radius[lining[0]];
        // Adjusted slightly so that the ring closes.
        assert!((r0 - lining_radius).abs() < 0.1 * lining_radius);
        for &i in &lining {
            assert_eq!(p.radius[i], r0, "lining particles differ in radius");
            let wall_gap = dist(p.position[i], centre) - p.radius[i] - borehole_radius;
            assert!(
                wall_gap.abs() < touch,
                "lining particle {i} is {wall_gap} m off the borehole wall"
            );
            let ring_contacts = lining
                .iter()
                .filter(|&&j| j != i && pair_gap(&p, i, j) < touch)
                .count();
            assert_eq!(
                ring_contacts, 2,
                "lining particle {i} touches {ring_contacts} lining neighbours"
            );
        }
        for i in 0..p.radius.len() {
            let inside = borehole_radius - (dist(p.position[i], centre) - p.radius[i]);
            assert!(
                inside <= OVERLAP_TOL,
                "particle {i} reaches {inside} m into the borehole"
            );
        }
        let hole = std::f64::consts::PI * borehole_radius * borehole_radius;
        let solid: f64 = p.radius.iter().map(|r| std::f64::consts::PI * r * r).sum();
        assert!((p.porosity - (1.0 - solid / (0.04 * 0.04 - hole))).abs() < 1e-12);
    }
}

#[test]
fn touch_tolerance_changes_only_the_bonds() {
    let shape = rect(30.0, 60.0);
    let mut q = params(shape.clone(), 5);
    let a = pack(&q).unwrap();
    q.touch_tolerance = 1e-3;
    let b = pack(&q).unwrap();
    // A wider tolerance can only find more touching pairs.
    assert!(b.bonds.len() >= a.bonds.len());
    assert_eq!(b.bonds, pairs_within(&b, 1e-3 * RMIN));
}

#[test]
fn radii_stay_in_range_and_fill_the_range() {
    let p = pack(&params(rect(50.0, 100.0), 3)).unwrap();
    let interior: Vec<f64> = (0..p.radius.len())
        .filter(|&i| p.group[i] == 0)
        .map(|i| p.radius[i])
        .collect();
    let small = interior.iter().filter(|&&r| r < 0.6e-3).count() as f64 / interior.len() as f64;
    let large = interior.iter().filter(|&&r| r > 0.9e-3).count() as f64 / interior.len() as f64;
    // Uniform draws give 20 % in each band; small pockets shift some weight to small radii.
    assert!(small > 0.15 && small < 0.45, "share of small radii {small}");
    assert!(large > 0.10 && large < 0.25, "share of large radii {large}");
}

#[test]
fn invalid_input_is_rejected() {
    let e = |p: PackParams| pack(&p).unwrap_err();
    assert!(matches!(
        e(PackParams::new(rect(30.0, 60.0), 0.0, RMAX, 1)),
        PackError::InvalidRadii { .. }
    ));
    assert!(matches!(
        e(PackParams::new(rect(30.0, 60.0), RMAX, RMIN, 1)),
        PackError::InvalidRadii { .. }
    ));
    assert!(matches!(
        e(PackParams::new(rect(30.0, 60.0), f64::NAN, RMAX, 1)),
        PackError::InvalidRadii { .. }
    ));
    assert!(matches!(
        e(params(rect(5.0, 60.0), 1)),
        PackError::ShapeTooSmall { .. }
    ));
    assert!(matches!(
        e(params(Shape::Disc { diameter: 0.005 }, 1)),
        PackError::ShapeTooSmall { .. }
    ));
    assert!(matches!(
        e(params(rect(-30.0, 60.0), 1)),
        PackError::InvalidDimension { .. }
    ));
    let mut t = params(rect(30.0, 60.0), 1);
    t.touch_tolerance = 0.0;
    assert!(matches!(e(t.clone()), PackError::InvalidTolerance(_)));
    t.touch_tolerance = f64::NAN;
    assert!(matches!(e(t), PackError::InvalidTolerance(_)));
    let off_centre = Shape::RectangleWithBorehole {
        width: 0.04,
        height: 0.04,
        borehole_radius: 0.004,
        lining_radius: 0.0007,
        centre: [0.006, 0.02],
    };
    assert!(matches!(
        e(params(off_centre, 1)),
        PackError::BoreholeNotInside { .. }
    ));
    let coarse = Shape::RectangleWithBorehole {
        width: 0.04,
        height: 0.04,
        borehole_radius: 0.0001,
        lining_radius: 0.001,
        centre: [0.02, 0.02],
    };
    assert!(matches!(
        e(params(coarse, 1)),
        PackError::LiningTooCoarse { .. }
    ));
    // Messages say what is wrong.
    let msg = e(PackParams::new(rect(30.0, 60.0), RMAX, RMIN, 1)).to_string();
    assert!(msg.contains("rmin") && msg.contains("rmax"), "{msg}");
}

/// Timing probe: `cargo test --release -- --ignored --nocapture timing`.
#[test]
#[ignore]
fn timing_probe() {
    for (w, h) in [(100.0, 200.0), (104.0, 208.0), (328.0, 656.0)] {
        let t = std::time::Instant::now();
        let p = pack(&params(rect(w, h), 1)).unwrap();
        let dt = t.elapsed().as_secs_f64();
        println!(
            "{w} x {h} mm: {} particles in {dt:.2} s, porosity {:.4}, mean coordination {:.3}, min {}",
            p.radius.len(),
            p.porosity,
            p.mean_coordination,
            p.min_coordination
        );
        assert!(p.min_coordination >= 3);
    }
}

/// Wider property sweep: `PACK_SWEEP_SEEDS=200 cargo test --release -- --ignored sweep`.
#[test]
#[ignore]
fn sweep() {
    let seeds: u64 = std::env::var("PACK_SWEEP_SEEDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(30);
    let shapes = [
        rect(30.0, 60.0),
        Shape::Disc { diameter: 0.03 },
        borehole_shape(),
        rect(21.0, 23.0),
    ];
    let mut failures = Vec::new();
    for shape in &shapes {
        for seed in 1..=seeds {
            let result = std::panic::catch_unwind(|| {
                let p = pack(&params(shape.clone(), seed)).expect("pack");
                assert_valid(shape, &p, 1e-6);
                assert_complete(shape, &p);
            });
            if result.is_err() {
                failures.push((shape.clone(), seed));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} failures: {failures:?}",
        failures.len()
    );
}

/// A turned or mirrored packing is a valid packing of the same specimen (inside its outline,
/// boundary rows on its edges, lining on its borehole), and another one than the plain packing.
#[test]
fn a_turned_or_mirrored_packing_is_a_valid_packing_of_the_same_specimen() {
    let casing = Shape::RectangleWithCasing {
        width: 0.06,
        height: 0.06,
        inner_radius: 0.006,
        thickness: 0.0016,
        slit_width: 0.0004,
        centre: [0.03, 0.025],
    };
    for (shape, orientations) in [
        (
            rect(30.0, 60.0),
            vec![Orientation::Turned, Orientation::Mirrored],
        ),
        (
            borehole_shape(),
            vec![Orientation::Turned, Orientation::Mirrored],
        ),
    ] {
        let plain = pack(&params(shape.clone(), 3)).unwrap();
        for o in orientations {
            let mut prm = params(shape.clone(), 3);
            prm.orientation = o;
            let p = pack(&prm).unwrap();
            assert_valid(&shape, &p, 1e-6);
            assert_ne!(p.position, plain.position, "{o:?}");
        }
    }
    // The casing (groups beyond the lining's, which `assert_valid` does not know): inside the
    // outline, slit still facing +x (the casing ring mirrored about its centre line is itself).
    let mut prm = params(casing.clone(), 2);
    prm.orientation = Orientation::Mirrored;
    let p = pack(&prm).unwrap();
    let plain = pack(&params(casing.clone(), 2)).unwrap();
    assert_eq!(
        p.group
            .iter()
            .filter(|&&g| g == crate::state::group::CASING)
            .count(),
        plain
            .group
            .iter()
            .filter(|&&g| g == crate::state::group::CASING)
            .count()
    );
    for q in [&plain, &p] {
        // The ring itself is laid about the bore by `casing_ring`, a hair inside its radius.
        for i in (0..q.radius.len()).filter(|&i| q.group[i] != crate::state::group::CASING) {
            let g = outline_gap(&casing, q.position[i], q.radius[i]);
            assert!(
                g > -OVERLAP_TOL,
                "particle {i} group {} gap {g:e}",
                q.group[i]
            );
        }
    }
    let mut prm = params(
        Shape::RectangleWithCasing {
            width: 0.06,
            height: 0.06,
            inner_radius: 0.006,
            thickness: 0.0016,
            slit_width: 0.0004,
            centre: [0.03, 0.03],
        },
        1,
    );
    prm.orientation = Orientation::Turned;
    assert_eq!(pack(&prm), Err(PackError::CannotTurnCasing));
}

/// The lining ring starts in a direction drawn from the seed: started on an axis it would put a
/// particle centre on x and a joint on y, and a result would change with the confining stresses
/// swapped (docs/results.md, "Invariance").
#[test]
fn the_lining_ring_starts_in_a_seeded_random_direction() {
    let start = |seed: u64| -> f64 {
        let p = pack(&params(borehole_shape(), seed)).unwrap();
        let i = p.group.iter().position(|&g| g == 2).unwrap();
        let d = [p.position[i][0] - 0.02, p.position[i][1] - 0.02];
        d[1].atan2(d[0])
    };
    let angles: Vec<f64> = (1..=4).map(start).collect();
    assert_eq!(start(1), angles[0], "same seed, same ring");
    for w in angles.windows(2) {
        assert!((w[0] - w[1]).abs() > 1e-6, "{angles:?}");
    }
    assert!(angles.iter().any(|a| a.abs() > 0.01), "{angles:?}");
}
