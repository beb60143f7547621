//! The pore-network fluid against analytic results: lattice permeability, exact mass balance
//! across network rebuilds, saturation, implicit against explicit, the pressure force on a ring.

use crate::common;

use common::{pipeline, Lcg};
use dempipe::config::{FluidSolver, Injection};
use dempipe::flow::{Flow, FlowParams};
use dempipe::pack::{lattice, Packing};
use dempipe::physics::bond::BondParams;
use dempipe::scene::Scene;
use dempipe::state::{Bonds, Contacts, Particles};

const R: f64 = 1e-3;

fn params(solver: FluidSolver) -> FlowParams {
    FlowParams {
        viscosity: 1e-3,
        bulk_modulus: 2e9,
        initial_aperture: 1e-5,
        half_aperture_force: 1e4,
        porosity: 0.1,
        initial_saturation: 0.1,
        initial_pressure: 0.0,
        gap_max: R,
        rmin: R,
        solver,
        substeps: true,
        tolerance: 1e-12,
        max_pressure: 1e9,
        sides: [None; 4],
        bounds: ([0.0, 0.0], [1.0, 1.0]),
        source: None,
        injection: None,
        time_compression: 1.0,
        casing: None,
    }
}

fn particles(pack: &Packing) -> (Particles, Option<Bonds>) {
    let p = Particles::new(&pack.position, &pack.radius, &pack.group, 2600.0);
    let bp = BondParams {
        young: 50e9,
        stiffness_ratio: 0.5,
        tensile_strength: 10e6,
        shear_strength: 100e6,
        damping: 1.0,
        section: 1.0,
        break_on_damped: false,
    };
    let b = (!pack.bonds.is_empty())
        .then(|| Bonds::build(&pack.bonds, &p.radius, &p.mass, &p.pos, &bp));
    (p, b)
}

fn extent(pack: &Packing) -> ([f64; 2], [f64; 2]) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for (x, r) in pack.position.iter().zip(&pack.radius) {
        for a in 0..2 {
            lo[a] = lo[a].min(x[a] - r);
            hi[a] = hi[a].max(x[a] + r);
        }
    }
    (lo, hi)
}

/// A hexagonal lattice with a hole of radius `hole` [m] at its centre (the "borehole").
fn lattice_with_hole(nx: usize, ny: usize, hole: f64) -> (Packing, [f64; 2]) {
    let mut pack = lattice::hexagonal(nx, ny, R);
    let (lo, hi) = extent(&pack);
    let c = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
    let keep: Vec<bool> = pack
        .position
        .iter()
        .map(|x| ((x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2)).sqrt() > hole)
        .collect();
    let mut index = vec![u32::MAX; keep.len()];
    let mut pos = Vec::new();
    for (k, x) in pack.position.iter().enumerate() {
        if keep[k] {
            index[k] = pos.len() as u32;
            pos.push(*x);
        }
    }
    pack.bonds = pack
        .bonds
        .iter()
        .filter(|b| keep[b[0] as usize] && keep[b[1] as usize])
        .map(|b| [index[b[0] as usize], index[b[1] as usize]])
        .collect();
    pack.radius = vec![R; pos.len()];
    pack.group = vec![0; pos.len()];
    pack.position = pos;
    (pack, c)
}

#[test]
fn lattice_permeability_matches_the_analytic_network_conductance() {
    // Equal touching discs: every channel has w = w0 and Lp = 2r, conductance C = w0^3/(24 mu r).
    // The domains form a honeycomb of these conductances, whose sheet conductance is C/sqrt(3),
    // so k = mu C / sqrt(3) = w0^3 / (24 sqrt(3) r).
    let (nx, ny) = (80, 40);
    let pack = lattice::hexagonal(nx, ny, R);
    let (lo, hi) = extent(&pack);
    let yaml = format!(
        "scene: permeability\nspecimen: {{width: {} m, height: {} m, rmin: 1 mm, rmax: 1 mm}}\n\
         fluid: {{viscosity: 1 mPa.s, initial_aperture: 10 um}}\nloading: {{max_steps: 100000}}\n",
        hi[0], hi[1]
    );
    let pl = pipeline(&yaml);
    let mut s = Scene::build(&pl, &pack).expect("scene");
    assert!(s.frozen && s.flow.is_some());
    let mut steady = false;
    for _ in 0..2000 {
        dempipe::integrate::step(&mut s).expect("step");
        let f = s.flow.as_ref().unwrap();
        if f.ledger.boundary_in > 0.0
            && (f.ledger.boundary_in - f.ledger.boundary_out).abs() < 1e-9 * f.ledger.boundary_in
        {
            steady = true;
            break;
        }
    }
    assert!(steady, "no steady state");
    let f = s.flow.as_ref().unwrap();
    let w0: f64 = 1e-5;
    let k_exact = w0.powi(3) / (24.0 * 3f64.sqrt() * R);
    // Interior gradient: least-squares slope of pressure against the domain centroid's x over
    // the middle half of the specimen, flux per unit height through the lattice's rows.
    let p = &s.particles;
    let (mut sx, mut sy, mut sxx, mut sxy, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (t, v) in f.topo.tri.iter().enumerate() {
        let x = v.iter().map(|&q| p.pos[q as usize][0]).sum::<f64>() / 3.0;
        if x > lo[0] + 0.25 * (hi[0] - lo[0]) && x < lo[0] + 0.75 * (hi[0] - lo[0]) {
            let pr = f.dom.pressure[f.dom.tri_domain[t] as usize];
            sx += x;
            sy += pr;
            sxx += x * x;
            sxy += x * pr;
            n += 1.0;
        }
    }
    let slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    let rows_height = (ny - 1) as f64 * 3f64.sqrt() * R;
    let q = 0.5 * (f.ledger.boundary_in + f.ledger.boundary_out);
    let k = 1e-3 * q / rows_height / slope.abs();
    let err = (k - k_exact).abs() / k_exact;
    assert!(
        err < 0.01,
        "k = {k:e} m2, analytic {k_exact:e} m2 ({:.3}%)",
        100.0 * err
    );
    // Eq 5.12 with the nominal specimen size includes the inlet and outlet rows: close, not exact.
    let dp = 0.1e6;
    let k512 = q * 1e-3 * (hi[0] - lo[0]) / ((hi[1] - lo[1]) * dp);
    assert!(
        (k512 - k_exact).abs() / k_exact < 0.1,
        "eq 5.12: {k512:e} vs {k_exact:e}"
    );
}

/// Injection into the hole of a lattice whose particles are shaken so that channels open and
/// close and the triangulation is rebuilt: the fluid volume balance must hold each step.
#[test]
fn mass_balance_is_exact_across_network_rebuilds() {
    let (pack, c) = lattice_with_hole(30, 30, 4.0 * R);
    let (mut p, _b) = particles(&pack);
    let (lo, hi) = extent(&pack);
    let mut prm = params(FluidSolver::Implicit);
    prm.bounds = (lo, hi);
    prm.sides = [Some(0.0), None, None, None];
    prm.source = Some(c);
    prm.injection = Some(Injection::FlowRate(1e-7));
    // Random shaking squeezes pores far beyond anything physical: no pressure limit here.
    prm.max_pressure = f64::INFINITY;
    let contacts = Contacts::default();
    let mut f = Flow::build(prm, &p, None, &contacts, 0);
    f.ledger.injecting = true;
    let stored0 = f.stored();
    let mut rng = Lcg(7);
    let mut builds = 0u64;
    let dt = 1e-4;
    let (mut regroups, mut retri) = (0, 0);
    for step in 0..400u64 {
        if step % 20 == 10 {
            // Shake: gaps open past gap_max and close again; large moves re-triangulate.
            let amp = if step % 100 == 10 { 0.4 * R } else { 0.1 * R };
            for x in p.pos.iter_mut() {
                x[0] += amp * rng.next();
                x[1] += amp * rng.next();
            }
            builds += 1;
        }
        f.step(&p, None, &contacts, builds, dt, step, 1, 0)
            .expect("flow step");
        let lhs = f.ledger.injected - f.ledger.drained;
        let rhs = f.stored() - stored0;
        let scale = f.ledger.injected.max(stored0);
        assert!(
            (lhs - rhs).abs() <= 1e-9 * scale,
            "step {step}: injected - drained = {lhs:e}, stored change = {rhs:e}"
        );
        regroups = f.counters.domain_rebuilds;
        retri = f.counters.retriangulations;
    }
    assert!(
        regroups + retri > 10 && retri > 1,
        "regroupings {regroups}, re-triangulations {retri}"
    );
}

#[test]
fn an_unsaturated_domain_keeps_zero_pressure_until_full() {
    let (pack, c) = lattice_with_hole(24, 24, 3.0 * R);
    let (p, _) = particles(&pack);
    let (lo, hi) = extent(&pack);
    let mut prm = params(FluidSolver::Implicit);
    prm.bounds = (lo, hi);
    prm.source = Some(c);
    prm.injection = Some(Injection::FlowRate(2e-5));
    let contacts = Contacts::default();
    let mut f = Flow::build(prm, &p, None, &contacts, 0);
    f.ledger.injecting = true;
    let src = f.dom.tri_domain[f.dom.source_tri as usize] as usize;
    let mut filled = 0;
    let mut was_dry = vec![false; f.domains()];
    for step in 0..3000u64 {
        f.step(&p, None, &contacts, 0, 1e-4, step, 1, 0)
            .expect("flow step");
        for (d, dry) in was_dry.iter_mut().enumerate() {
            if d == src {
                continue;
            }
            let s = f.dom.fluid[d] / f.dom.capacity[d];
            if s < 1.0 - 1e-12 {
                assert_eq!(f.dom.pressure[d], 0.0, "domain {d} at S = {s} has pressure");
                *dry = true;
            } else if s > 1.0 + 1e-9 {
                assert!(
                    f.dom.pressure[d] > 0.0,
                    "domain {d} at S = {s} has no pressure"
                );
                if *dry {
                    filled += 1;
                    *dry = false;
                }
            }
        }
    }
    assert!(
        filled >= 3,
        "only {filled} domains went from dry to pressurized (borehole {:e} Pa, {} saturated, injected {:e})",
        f.borehole_pressure(),
        f.saturated(),
        f.ledger.injected
    );
    assert!(f.borehole_pressure() > 0.0);
}

fn borehole_history(
    solver: FluidSolver,
    kf: f64,
    mu: f64,
    dt: f64,
    steps: u64,
    substeps: bool,
) -> Result<(Vec<f64>, u32), String> {
    let (pack, c) = lattice_with_hole(24, 24, 3.0 * R);
    let (p, _) = particles(&pack);
    let (lo, hi) = extent(&pack);
    let mut prm = params(solver);
    prm.bounds = (lo, hi);
    prm.sides = [Some(0.0); 4];
    prm.source = Some(c);
    prm.bulk_modulus = kf;
    prm.viscosity = mu;
    prm.substeps = substeps;
    prm.initial_saturation = 1.0;
    prm.injection = Some(Injection::PressureRate(1e9));
    let contacts = Contacts::default();
    let mut f = Flow::build(prm, &p, None, &contacts, 0);
    f.ledger.injecting = true;
    let mut h = Vec::new();
    for step in 0..steps {
        f.step(&p, None, &contacts, 0, dt, step, 1, 0)
            .map_err(|e| e.to_string())?;
        h.push(f.borehole_pressure());
    }
    Ok((h, f.counters.substeps))
}

#[test]
fn implicit_and_explicit_agree_where_explicit_is_stable() {
    let dt = 2e-6;
    let (imp, _) = borehole_history(FluidSolver::Implicit, 2e9, 1e-3, dt, 400, true).unwrap();
    let (exp, _) = borehole_history(FluidSolver::Explicit, 2e9, 1e-3, dt, 400, true).unwrap();
    let pmax = imp.iter().cloned().fold(0.0, f64::max);
    assert!(pmax > 1e4, "borehole pressure {pmax}");
    for (k, (a, b)) in imp.iter().zip(&exp).enumerate().skip(40) {
        assert!(
            (a - b).abs() <= 0.01 * a.abs().max(0.05 * pmax),
            "step {k}: implicit {a:e} explicit {b:e}"
        );
    }
}

#[test]
fn implicit_is_stable_for_real_water_where_explicit_needs_substeps() {
    // Real water (Kf = 2.1 GPa), low viscosity, at a typical mechanical step.
    // A sand-like mechanical step: ten times the explicit limit of these channels.
    let (kf, mu, dt) = (2.1e9, 0.05e-3, 2e-6);
    let (imp, _) = borehole_history(FluidSolver::Implicit, kf, mu, dt, 200, true).unwrap();
    assert!(imp.iter().all(|p| p.is_finite() && *p >= 0.0 && *p < 1e8));
    let err = borehole_history(FluidSolver::Explicit, kf, mu, dt, 200, false).unwrap_err();
    assert!(
        err.contains("unstable") && err.contains("fluid_substeps"),
        "{err}"
    );
    // With sub-steps, explicit takes the number the stability formula predicts and agrees.
    let (pack, c) = lattice_with_hole(24, 24, 3.0 * R);
    let (p, _) = particles(&pack);
    let (lo, hi) = extent(&pack);
    let mut prm = params(FluidSolver::Explicit);
    prm.bounds = (lo, hi);
    prm.sides = [Some(0.0); 4];
    prm.source = Some(c);
    prm.bulk_modulus = kf;
    prm.viscosity = mu;
    prm.initial_saturation = 1.0;
    let f = Flow::build(prm, &p, None, &Contacts::default(), 0);
    let predicted = (dt / (0.9 * f.explicit_limit())).ceil() as u32;
    let (exp, n) = borehole_history(FluidSolver::Explicit, kf, mu, dt, 200, true).unwrap();
    assert!(predicted > 5, "explicit limit {:e} s", f.explicit_limit());
    assert_eq!(n, predicted);
    let last = (imp[199], exp[199]);
    assert!((last.0 - last.1).abs() <= 0.01 * last.0, "{last:?}");
}

#[test]
fn uniform_pressure_in_a_ring_gives_zero_net_force_and_the_hoop_load() {
    let n = 24usize;
    let big_r = 20e-3;
    let r = big_r * (std::f64::consts::PI / n as f64).sin();
    let pos: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            [big_r * a.cos(), big_r * a.sin()]
        })
        .collect();
    let bonds: Vec<[u32; 2]> = (0..n)
        .map(|k| {
            let (a, b) = (k as u32, ((k + 1) % n) as u32);
            [a.min(b), a.max(b)]
        })
        .collect();
    let mut sorted = bonds.clone();
    sorted.sort();
    let pack = Packing {
        fabric: dempipe::pack::fabric::Fabric::of(&pos, sorted.iter().copied()),
        radius: vec![r; n],
        position: pos,
        group: vec![0; n],
        bonds: sorted,
        porosity: 0.0,
        mean_coordination: 2.0,
        min_coordination: 2,
    };
    let (mut p, b) = particles(&pack);
    let mut prm = params(FluidSolver::Implicit);
    prm.bounds = ([-big_r - r, -big_r - r], [big_r + r, big_r + r]);
    let mut f = Flow::build(prm, &p, b.as_ref(), &Contacts::default(), 0);
    assert_eq!(f.domains(), 1, "the ring's inside is one domain");
    let pr = 5e6;
    f.dom.pressure[0] = pr;
    f.update_forces(&p);
    f.add_forces(&mut p);
    let net = p
        .force
        .iter()
        .fold([0.0, 0.0], |a, x| [a[0] + x[0], a[1] + x[1]]);
    let radial = 2.0 * pr * r * (std::f64::consts::PI / n as f64).cos();
    assert!(net[0].hypot(net[1]) < 1e-9 * radial, "net force {net:?}");
    for (k, x) in p.pos.iter().enumerate() {
        let fr = (p.force[k][0] * x[0] + p.force[k][1] * x[1]) / big_r;
        assert!(
            (fr - radial).abs() < 1e-9 * radial,
            "particle {k}: {fr} vs {radial}"
        );
    }
    // The resultant on the upper half equals P times the wetted span, 2 R cos^2(pi/N): twice the
    // hoop load the ring's bonds must carry.
    let upper: f64 = p
        .pos
        .iter()
        .zip(&p.force)
        .filter(|(x, _)| x[1] > 1e-12)
        .map(|(_, f)| f[1])
        .sum();
    let hoop2 = 2.0 * pr * big_r * (std::f64::consts::PI / n as f64).cos().powi(2);
    assert!((upper - hoop2).abs() < 1e-9 * hoop2, "{upper} vs {hoop2}");
}

#[test]
fn a_dry_scene_has_no_fluid() {
    let pack = lattice::hexagonal(10, 10, R);
    let s = Scene::build(
        &pipeline(
            "scene: relax\nspecimen: {width: 21 mm, height: 18 mm, rmin: 1 mm, rmax: 1 mm}\n",
        ),
        &pack,
    )
    .expect("scene");
    assert!(s.flow.is_none());
    let err = dempipe::config::parse(
        "scene: ucs\nfluid: {viscosity: 1 mPa.s}\n",
        std::path::Path::new("dry.yaml"),
    )
    .unwrap_err();
    assert!(
        err[0].to_string().contains("has no pore network"),
        "{}",
        err[0]
    );
}

/// A small bonded specimen with a borehole, injecting fast enough to crack within 30,000 steps.
/// gap_max of 1 um makes a broken bond stop being a channel as soon as the crack opens.
const CRACKING_BOREHOLE: &str = "\
seed: 5
scene: hydrofrac_rock
specimen: {shape: borehole, width: 50 mm, height: 50 mm, borehole_radius: 6 mm, rmin: 0.75 mm, rmax: 1.5 mm}
material: {young_modulus: 66 GPa, stiffness_ratio: 0.55, shear_strength: 157.5 MPa, tensile_strength: 15.8 MPa, friction: 0.5, poisson_ratio: 0.25}
loading: {confining_x: 10 MPa, confining_y: 5 MPa, confine_tolerance: 0.05, max_steps: 60000}
fluid: {viscosity: 0.1 mPa.s, initial_aperture: 7e-7 m, gap_max: 0.001 mm, pressurization_rate: 50 MPa/s, time_compression: 100000}
";

/// The network computes apertures and flows only on the edges next to live domains and
/// measures gaps only of pairs without an intact bond. Against the same run computing every
/// edge each step (as before a recorded frame), nothing may differ in any bit, through cracking
/// and regroupings; and the channel flags equal the channel rule evaluated from scratch.
#[test]
fn skipping_dry_edges_and_bonded_pairs_changes_nothing() {
    let pl = pipeline(CRACKING_BOREHOLE);
    let pack = dempipe::pack::pack(&dempipe::pack::PackParams::of(&pl)).expect("pack");
    let mut lazy = Scene::build(&pl, &pack).expect("scene");
    let mut full = Scene::build(&pl, &pack).expect("scene");
    full.flow.as_mut().unwrap().frame_every = 1;
    let mut peak: f64 = 0.0;
    let mut partial_steps = 0;
    for step in 0..60_000 {
        for s in [&mut lazy, &mut full] {
            s.prepare_step();
            dempipe::integrate::step(s).expect("step");
        }
        let (a, b) = (lazy.flow.as_ref().unwrap(), full.flow.as_ref().unwrap());
        assert_eq!(
            a.borehole_pressure().to_bits(),
            b.borehole_pressure().to_bits(),
            "step {step}"
        );
        assert_eq!(a.dom.fluid, b.dom.fluid, "step {step}");
        assert_eq!(a.edges.flow_rate, b.edges.flow_rate, "step {step}");
        assert_eq!(lazy.particles.pos, full.particles.pos, "step {step}");
        peak = peak.max(a.borehole_pressure());
        let flowing = a.edges.flow_rate.iter().filter(|&&q| q != 0.0).count();
        if flowing > 0 && 4 * flowing < a.topo.edge.len() {
            partial_steps += 1;
        }
        if lazy.cracks_tensile + lazy.cracks_shear >= 20 {
            break;
        }
    }
    let f = lazy.flow.as_ref().unwrap();
    let cracks = lazy.cracks_tensile + lazy.cracks_shear;
    assert!(cracks >= 20, "{cracks} cracks, peak {peak:e} Pa");
    assert!(f.counters.domain_rebuilds > 0, "no regrouping");
    assert!(
        partial_steps > 1000,
        "{partial_steps} steps with a partly wet network"
    );
    // The channel rule from scratch: an intact bond, or a gap under gap_max.
    let (p, bonds) = (&lazy.particles, lazy.bonds.as_ref().unwrap());
    let mut broken_channels = 0;
    for (e, &[i, j]) in f.topo.edge.iter().enumerate() {
        let (i, j) = (i as usize, j as usize);
        let k = (0..bonds.len()).find(|&k| {
            let (a, b) = (bonds.i[k] as usize, bonds.j[k] as usize);
            (a.min(b), a.max(b)) == (i.min(j), i.max(j))
        });
        let intact = k.is_some_and(|k| bonds.intact(k));
        let d = [p.pos[j][0] - p.pos[i][0], p.pos[j][1] - p.pos[i][1]];
        let gap = (d[0] * d[0] + d[1] * d[1]).sqrt() - p.radius[i] - p.radius[j];
        assert_eq!(
            f.edges.channel[e],
            intact || gap < f.params.gap_max,
            "edge {e} ({i}, {j})"
        );
        if k.is_some() && !intact && !f.edges.channel[e] {
            broken_channels += 1;
        }
    }
    assert!(broken_channels > 0, "no broken bond opened a crack");
}
