//! The unconsolidated-sand model (thesis chapter 6): the reforming sand bond (eqs 6.1-6.7), the
//! casing that lets fluid out only through its slit, and the spring-supported walls.

use crate::common;
use common::*;
use dempipe::integrate;
use dempipe::pack::{self, PackParams, Packing};
use dempipe::physics::EventKind;
use dempipe::scene::Scene;
use dempipe::state::group;

const SAND: &str = "scene: relax\nmaterial:\n  bond: sand\n";

fn gap(s: &Scene) -> f64 {
    let p = &s.particles;
    (p.pos[1][0] - p.pos[0][0]).hypot(p.pos[1][1] - p.pos[0][1]) - p.radius[0] - p.radius[1]
}

/// Move particle 1 at `v` (x) until `stop` holds; returns the crack events seen.
fn drive(
    s: &mut Scene,
    v: f64,
    stop: impl Fn(&Scene) -> bool,
    mut each: impl FnMut(&Scene),
) -> Vec<dempipe::physics::Event> {
    s.particles.vel[1] = [v, 0.0];
    let mut ev = Vec::new();
    for _ in 0..1_000_000 {
        let out = integrate::step(s).unwrap();
        ev.extend(out.events.iter().filter(|e| e.kind != EventKind::Slip));
        each(s);
        if stop(s) {
            return ev;
        }
    }
    panic!("never reached the stop condition");
}

#[test]
fn sand_bond_breaks_at_max_strain_and_forms_again_on_contact() {
    let r = 1e-3;
    let mut s = scene(SAND, &two_discs(r));
    assert!(s.bonds.is_none(), "sand allocates no rock bonds");
    s.particles.kinematic = vec![true, true];
    let (ka, eps) = (0.3e6 / 0.01, 0.01);
    let v = 0.01;
    let reach = 2.0 * r;
    // Pull: the spring holds the pair with ka * stretch (plus its dashpot) until eps_max.
    let mut seen_pull = false;
    let first = drive(
        &mut s,
        v,
        |s| gap(s) > 1.5 * eps * reach,
        |s| {
            let g = gap(s);
            if g > 0.1 * eps * reach && g < 0.9 * eps * reach {
                // The force on particle 1 points back to particle 0.
                let f = -s.particles.force[1][0];
                let m = s.particles.mass[0];
                let ca = 2.0 * (m * ka).sqrt();
                assert!(
                    f >= ka * (g - v * s.dt) - 1e-9 && f <= ka * g + ca * v + 1e-9,
                    "pull {f:e} at stretch {g:e}"
                );
                seen_pull = true;
            }
        },
    );
    assert!(seen_pull);
    assert_eq!(first.len(), 1, "one crack: {first:?}");
    let e = first[0];
    assert_eq!(e.kind, EventKind::Tensile);
    // Broke within one step of eps_max, at sigma = -sigma_max (equal radii: D = ri + rj).
    assert!(
        -e.sigma >= 0.3e6 * (1.0 - 1e-9) && -e.sigma <= 0.3e6 + ka * v * s.dt / reach * 1.01,
        "sigma {}",
        e.sigma
    );
    assert!(!s.contacts.hist[0].cohesive);
    // Separated past eps_max: no force at all.
    integrate::step(&mut s).unwrap();
    assert_eq!(s.particles.force[1], [0.0, 0.0]);
    // Push back into contact: the spring forms again...
    drive(&mut s, -v, |s| gap(s) < -1e-6, |_| {});
    assert!(s.contacts.hist[0].cohesive, "spring re-formed on contact");
    // ...and breaks again on the next pull.
    let second = drive(&mut s, v, |s| gap(s) > 1.5 * eps * reach, |_| {});
    assert_eq!(second.len(), 1);
    assert_eq!(second[0].kind, EventKind::Tensile);
}

#[test]
fn sand_bond_carries_no_compression() {
    // The same pair pushed together with and without a sand spring: identical forces.
    let r = 1e-3;
    let mut loose_pack = two_discs(r);
    loose_pack.bonds.clear();
    let mut sand = scene(SAND, &two_discs(r));
    let mut loose = scene(SAND, &loose_pack);
    for s in [&mut sand, &mut loose] {
        s.particles.kinematic = vec![true, true];
        s.particles.vel[1] = [-0.01, 0.0];
    }
    let mut compared = 0;
    for _ in 0..3000 {
        // Forces of a step are those at the positions it starts from.
        let touching = gap(&sand) < 0.0;
        integrate::step(&mut sand).unwrap();
        integrate::step(&mut loose).unwrap();
        assert_eq!(sand.particles.force[1], loose.particles.force[1]);
        if touching {
            assert!(sand.particles.force[1][0] > 0.0, "contact pushes apart");
            compared += 1;
        }
    }
    assert!(compared > 1000);
}

/// A small cased specimen (60 x 60 mm, radii 1-2 mm) and its scene.
fn cased(extra: &str) -> (Packing, Scene) {
    let yaml = format!(
        "scene: hydrofrac_sand\nspecimen:\n  width: 60 mm\n  height: 60 mm\n  rmin: 1 mm\n  rmax: 2 mm\n{extra}"
    );
    let pl = pipeline(&yaml);
    let pack = pack::pack(&PackParams::of(&pl)).expect("pack");
    let s = Scene::build(&pl, &pack).expect("scene");
    (pack, s)
}

/// Every channel touching the casing is the slit or starts at one of the two slit particles,
/// and the borehole domain's only channel to the rest of the network is the slit.
fn assert_flow_only_through_slit(s: &Scene) {
    let f = s.flow.as_ref().unwrap();
    let casing = s.protocol.casing.as_ref().unwrap();
    let slit = casing.slit_pair();
    let is_casing = |q: u32| s.particles.group[q as usize] == group::CASING;
    let bore = f.dom.tri_domain[f.dom.source_tri as usize];
    let mut slit_channels = 0;
    for (e, &[i, j]) in f.topo.edge.iter().enumerate() {
        if !f.edges.channel[e] {
            continue;
        }
        if is_casing(i) || is_casing(j) {
            // Only the slit particles and sand in the window in front of the slit.
            let seal = f.params.casing.as_ref().unwrap();
            let in_window = |q: u32| {
                let x = s.particles.pos[q as usize];
                let c = seal.centre;
                !is_casing(q) && (x[1] - c[1]).atan2(x[0] - c[0]).abs() <= seal.window
            };
            assert!(
                slit.contains(&i) || slit.contains(&j) || in_window(i) || in_window(j),
                "channel {i}-{j} runs along the casing"
            );
        }
        let t = f.topo.edge_tri[e];
        let sides = [
            f.dom.tri_domain[t[0] as usize],
            if t[1] == u32::MAX {
                u32::MAX
            } else {
                f.dom.tri_domain[t[1] as usize]
            },
        ];
        if sides.contains(&bore) && sides[0] != sides[1] {
            let mut pair = [i, j];
            pair.sort();
            let mut want = slit;
            want.sort();
            assert_eq!(pair, want, "borehole drains through {i}-{j}, not the slit");
            slit_channels += 1;
        }
    }
    assert_eq!(slit_channels, 1);
}

#[test]
fn casing_is_a_slit_facing_plus_x_and_lets_fluid_out_only_there() {
    let (pack, s) = cased("");
    let ring: Vec<usize> = (0..pack.radius.len())
        .filter(|&q| pack.group[q] == group::CASING)
        .collect();
    assert!(ring.len() > 20);
    // No bonds inside the ring, equal radii of half the casing thickness.
    for b in &pack.bonds {
        assert!(!(ring.contains(&(b[0] as usize)) && ring.contains(&(b[1] as usize))));
    }
    assert!(ring.iter().all(|&q| (pack.radius[q] - 1e-3).abs() < 1e-12));
    let c = s.protocol.casing.as_ref().unwrap();
    let [a, b] = c.slit_pair().map(|q| s.particles.pos[q as usize]);
    // The slit pair straddles +x symmetrically, with the slit's clear width between them.
    let mid = [
        0.5 * (a[0] + b[0]) - c.centre[0],
        0.5 * (a[1] + b[1]) - c.centre[1],
    ];
    assert!(mid[0] > 0.0 && mid[1].abs() < 1e-9, "slit at {mid:?}");
    let clear = (a[0] - b[0]).hypot(a[1] - b[1]) - 2e-3;
    assert!((clear - 0.5e-3).abs() < 1e-9, "slit width {clear:e}");
    // The tape's window: the slit and one ring particle either side, well short of the sides.
    let w = s
        .flow
        .as_ref()
        .unwrap()
        .params
        .casing
        .as_ref()
        .unwrap()
        .window;
    assert!(w > 0.1 && w < 0.6, "window {w}");
    assert_flow_only_through_slit(&s);
}

#[test]
fn spring_walls_hold_the_confining_stresses_and_the_casing_stays_rigid() {
    let (_, mut s) = cased("record:\n  frames: false\n");
    let mut at_injection = None;
    for _ in 0..200_000 {
        s.prepare_step();
        integrate::step(&mut s).unwrap();
        if s.protocol.injection_step.is_some() {
            let r = s.reading();
            at_injection = Some(r);
            break;
        }
    }
    let r = at_injection.expect("confinement reached");
    let (sx, sy) = (r.confining_x, r.confining_y);
    assert!((sx - 3e6).abs() / 3e6 < 0.02, "sigma_x {sx:e}");
    assert!((sy - 2e6).abs() / 2e6 < 0.02, "sigma_y {sy:e}");
    // Settled on springs: the walls were handed over before injection.
    assert!(s.protocol.servo.iter().all(|v| v.hold.is_some()));
    let c = s.protocol.casing.as_ref().unwrap();
    assert!(c.max_distortion(&s.particles) < 1e-15, "ring distorted");
    // The network still drains the borehole through the slit alone.
    assert_flow_only_through_slit(&s);
}

/// What the analysis says of a sand run: pattern, rule, peak borehole pressure [Pa], the acute
/// angle of the slit's fracture to sigma_max [deg] and the crack cloud's axis from +x [deg].
#[derive(Debug)]
struct Outcome {
    pattern: String,
    rule: String,
    peak_pa: f64,
    angle_deg: f64,
    orientation_deg: f64,
}

/// Run a shipped sand pipeline (optionally with changed lines) through the CLI and return what
/// its pattern analysis found.
fn classify(edit: &[(&str, &str)]) -> Outcome {
    let mut text = std::fs::read_to_string(repo().join("pipelines/hydrofrac_sand_small.yaml"))
        .expect("small sand pipeline");
    for (from, to) in edit {
        assert!(text.contains(from), "{from}");
        text = text.replace(from, to);
    }
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("cell.yaml");
    std::fs::write(&p, text).unwrap();
    run_ok(
        std::process::Command::new(bin())
            .args(["--quiet", "--threads", "1", "--out"])
            .arg(tmp.path().join("out"))
            .arg("run")
            .arg(&p),
    );
    let script = "import sys, h5py, polars as pl\np = pl.read_parquet(sys.argv[1])\nr = h5py.File(sys.argv[2], 'r')['results'].attrs\nprint(p['pattern'][0], p['rule'][0], p['peak_pressure_pa'][0], p['angle_to_sigma_max_deg'][0], r['fracture_orientation_deg'])";
    let table = tmp
        .path()
        .join("out/hydrofrac_sand_small/analysis/pattern.parquet");
    let text = run_ok(
        std::process::Command::new(python())
            .arg("-c")
            .arg(script)
            .arg(&table)
            .arg(tmp.path().join("out/hydrofrac_sand_small/run.h5")),
    );
    let w: Vec<&str> = text.split_whitespace().collect();
    Outcome {
        pattern: w[0].to_string(),
        rule: w[1].to_string(),
        peak_pa: w[2].parse().unwrap_or(f64::NAN),
        angle_deg: w[3].parse().unwrap_or(f64::NAN),
        orientation_deg: w[4].parse().unwrap_or(f64::NAN),
    }
}

/// The thesis's LF cell at the lowest rate (5 mD, 100 mPa.s, q = 1; table 6.5) on the small
/// model, run to its equilibrium after breakdown: a fracture from the slit along sigma_max. The
/// small model's fracture branches or curves (BF on seeds 1-3 with the random fill, docs/results.md), so
/// the test asks for a fracture after a breakdown, LF or BF, within 20 degrees of sigma_max.
/// Its twin at 20 times the mobility (100 mD, 10 mPa.s: table 6.4's CE cell) leaks off into the
/// sand and breaks down at a lower pressure on the same packing.
#[test]
fn small_low_mobility_cell_fractures_along_sigma_max_and_more_mobility_breaks_down_lower() {
    // The two runs at once, one core each.
    let (lf, ce) = std::thread::scope(|s| {
        let lf = s.spawn(|| classify(&[("  thesis_rate: 10\n", "  thesis_rate: 1\n")]));
        let ce = s.spawn(|| classify_100md_q1("  viscosity: 10 mPa.s\n"));
        (lf.join().unwrap(), ce.join().unwrap())
    });
    assert!(
        ["LF", "BF"].contains(&lf.pattern.as_str()) && lf.angle_deg <= 20.0,
        "{lf:?}"
    );
    assert!(ce.peak_pa < lf.peak_pa, "{ce:?} against {lf:?}");
}

/// Mirroring the packing in y mirrors the hydraulic fracture and changes nothing else: the small
/// model's base cell on seed 2 (a fracture at -15.8 degrees from sigma_max, breakdown 6.1925 MPa)
/// and on the same packing mirrored (`specimen.orientation: mirrored`) give the same pattern and
/// breakdown (measured 1e-6 apart: the mirror changes only the rounding) and the fracture at
/// +15.8 degrees (docs/results.md, "Invariance").
#[test]
fn mirroring_the_small_sand_model_mirrors_its_fracture() {
    let seed = ("seed: 1\n", "seed: 2\n");
    let mirror = ("specimen:\n", "specimen:\n  orientation: mirrored\n");
    let (base, mirrored) = std::thread::scope(|s| {
        let base = s.spawn(|| classify(&[seed]));
        let mirrored = s.spawn(|| classify(&[seed, mirror]));
        (base.join().unwrap(), mirrored.join().unwrap())
    });
    assert_eq!(
        (&base.pattern, &base.rule),
        (&mirrored.pattern, &mirrored.rule),
        "{base:?} against {mirrored:?}"
    );
    assert!(
        (base.peak_pa / mirrored.peak_pa - 1.0).abs() < 1e-3,
        "{base:?} against {mirrored:?}"
    );
    // Off the axis, so that a mirror that did nothing would fail.
    assert!(base.orientation_deg.abs() > 5.0, "{base:?}");
    assert!(
        (base.orientation_deg + mirrored.orientation_deg).abs() < 2.0,
        "{base:?} against {mirrored:?}"
    );
}

/// Pattern and rule of the small model at 100 mD and q = 1 with the given viscosity line.
fn classify_100md_q1(viscosity: &str) -> Outcome {
    classify(&[
        ("  viscosity: 100 mPa.s\n", viscosity),
        (
            "  initial_aperture: 5.10 um\n",
            "  initial_aperture: 13.83 um\n",
        ),
        ("  thesis_rate: 10\n", "  thesis_rate: 1\n"),
    ])
}

/// The thesis's NF cell (100 mD, 1 mPa.s, q = 1; table 6.4): the fluid leaks off and the
/// pressure levels off (the run ends at equilibrium), no fracture.
#[test]
fn small_high_mobility_cell_does_not_fracture() {
    let nf = classify_100md_q1("  viscosity: 1 mPa.s\n");
    assert_eq!(
        (nf.pattern.as_str(), nf.rule.as_str()),
        ("NF", "R1"),
        "{nf:?}"
    );
}
