//! Physics against analytic solutions: two-particle spring periods, bond strength and crack
//! classification, energy conservation, the stable time step and the guard.

use crate::common;
use common::*;
use dempipe::integrate;
use dempipe::pack::lattice;
use dempipe::physics::EventKind;
use dempipe::scene::Scene;

const DRY: &str = "scene: relax\nnumerics:\n  damping: 0\n";

/// Mean period of upward zero crossings of a sampled signal.
fn period(t: &[f64], s: &[f64]) -> f64 {
    let mut cross = Vec::new();
    for k in 1..s.len() {
        if s[k - 1] < 0.0 && s[k] >= 0.0 {
            let w = -s[k - 1] / (s[k] - s[k - 1]);
            cross.push(t[k - 1] + w * (t[k] - t[k - 1]));
        }
    }
    assert!(cross.len() >= 5, "only {} crossings", cross.len());
    (cross[cross.len() - 1] - cross[0]) / (cross.len() - 1) as f64
}

/// Run with a small step so the leapfrog's own frequency error ((w dt)^2/24) stays far below 0.5%.
fn oscillate(set: impl Fn(&mut Scene), probe: impl Fn(&Scene) -> f64) -> (f64, Scene) {
    let r = 1e-3;
    let pack = two_discs(r);
    let s0 = scene(DRY, &pack);
    let dt = s0.dt_critical / 40.0;
    let mut s = scene(&format!("{DRY}  dt: {dt:e}\n"), &pack);
    set(&mut s);
    let (mut t, mut v) = (Vec::new(), Vec::new());
    for _ in 0..20000 {
        integrate::step(&mut s).unwrap();
        t.push(s.time);
        v.push(probe(&s));
    }
    (period(&t, &v), s)
}

#[test]
fn two_bonded_discs_axial_mode_matches_analytic_frequency() {
    let (p, s) = oscillate(
        |s| {
            s.particles.vel[0] = [-1e-4, 0.0];
            s.particles.vel[1] = [1e-4, 0.0];
        },
        |s| s.bonds.as_ref().unwrap().state[0].fn_,
    );
    let b = s.bonds.as_ref().unwrap();
    let m = s.particles.mass[0];
    // Reduced mass m/2: omega^2 = 2 kn / m.
    let expect = 2.0 * std::f64::consts::PI / (2.0 * b.kn[0] / m).sqrt();
    assert!(
        (p - expect).abs() / expect < 5e-3,
        "period {p:e} vs {expect:e}"
    );
}

#[test]
fn two_bonded_discs_shear_rotation_mode_matches_analytic_frequency() {
    // The mode orthogonal to rigid rotation: opposite transverse velocities, equal spins.
    let (p, s) = oscillate(
        |s| {
            let m = s.particles.mass[0];
            let i = 1.0 / s.particles.inv_inertia[0];
            let l = 2.0 * s.particles.radius[0];
            let u = 1e-4;
            s.particles.vel[0] = [0.0, u];
            s.particles.vel[1] = [0.0, -u];
            s.particles.omega[0] = u * m * l / (2.0 * i);
            s.particles.omega[1] = u * m * l / (2.0 * i);
        },
        |s| s.bonds.as_ref().unwrap().state[0].fs,
    );
    let b = s.bonds.as_ref().unwrap();
    let m = s.particles.mass[0];
    let i = 1.0 / s.particles.inv_inertia[0];
    let l = b.length[0];
    let w2 = b.ks[0] * (2.0 / m + l * l / (2.0 * i));
    let expect = 2.0 * std::f64::consts::PI / w2.sqrt();
    assert!(
        (p - expect).abs() / expect < 5e-3,
        "period {p:e} vs {expect:e}"
    );
}

/// A bonded pair spinning as one rigid body stores no shear force (the rotation term of eq 2.2
/// cancels the transverse motion); a wrong sign of that term would store ks L w t.
#[test]
fn a_rigidly_rotating_bonded_pair_carries_no_shear_force() {
    let pack = two_discs(1e-3);
    let s0 = scene(DRY, &pack);
    let dt = s0.dt_critical / 40.0;
    let mut s = scene(&format!("{DRY}  dt: {dt:e}\n"), &pack);
    let x = &s.particles.pos;
    let (c, half) = (0.5 * (x[0][0] + x[1][0]), 0.5 * (x[1][0] - x[0][0]));
    assert!((x[0][1] - x[1][1]).abs() < 1e-12 && half > 0.0 && c.is_finite());
    let w = 10.0; // rad/s: the pair turns by w t = 0.02 rad over the run
    s.particles.vel[0] = [0.0, -w * half];
    s.particles.vel[1] = [0.0, w * half];
    s.particles.omega = vec![w, w];
    let steps = (0.02 / w / dt) as usize;
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        integrate::step(&mut s).unwrap();
        worst = worst.max(s.bonds.as_ref().unwrap().state[0].fs.abs());
    }
    let b = s.bonds.as_ref().unwrap();
    let wrong_sign = b.ks[0] * b.length[0] * 0.02;
    assert!(
        worst < 1e-3 * wrong_sign,
        "shear force {worst:e} N/m under rigid rotation (a wrong sign would give {wrong_sign:e})"
    );
}

#[test]
fn two_bonded_discs_counter_rotation_mode_matches_analytic_frequency() {
    let (p, s) = oscillate(
        |s| {
            s.particles.omega[0] = -0.1;
            s.particles.omega[1] = 0.1;
        },
        |s| s.bonds.as_ref().unwrap().state[0].moment,
    );
    let b = s.bonds.as_ref().unwrap();
    let i = 1.0 / s.particles.inv_inertia[0];
    let expect = 2.0 * std::f64::consts::PI / (2.0 * b.kr[0] / i).sqrt();
    assert!(
        (p - expect).abs() / expect < 5e-3,
        "period {p:e} vs {expect:e}"
    );
}

/// Pull or shear a bond with kinematic particles until it breaks.
fn break_bond(v: [f64; 2]) -> dempipe::physics::Event {
    let pack = two_discs(1e-3);
    let mut s = scene("scene: relax\n", &pack);
    s.particles.kinematic = vec![true, true];
    s.particles.vel[1] = v;
    for _ in 0..2_000_000 {
        let out = integrate::step(&mut s).unwrap();
        if let Some(e) = out.events.first() {
            return *e;
        }
    }
    panic!("bond never broke");
}

#[test]
fn bond_breaks_at_tensile_strength_and_is_tensile() {
    let e = break_bond([0.01, 0.0]);
    let sc = 26e6;
    assert_eq!(e.kind, EventKind::Tensile);
    assert!(-e.sigma >= sc, "broke below strength: {}", e.sigma);
    // One step of stretch at most past the strength.
    let pack = two_discs(1e-3);
    let s = scene("scene: relax\n", &pack);
    let b = s.bonds.as_ref().unwrap();
    let step_stress = b.kn[0] * 0.01 * s.dt / b.diameter[0];
    assert!(
        -e.sigma - sc <= step_stress * 1.0001,
        "overshoot {}",
        -e.sigma - sc
    );
    assert!(e.tau.abs() < 1e-6 * sc);
    assert!((e.energy - (e.sigma * 2e-3).powi(2) / (2.0 * b.kn[0])).abs() / e.energy < 1e-9);
}

#[test]
fn bond_breaks_at_shear_strength_and_is_shear() {
    let e = break_bond([0.0, 0.05]);
    assert_eq!(e.kind, EventKind::Shear);
    assert!(
        e.tau.abs() >= 235e6 && e.tau.abs() < 235e6 * 1.001,
        "tau {}",
        e.tau
    );
}

/// A bond that breaks between neighbour-list rebuilds hands its pair to the contact law in the
/// step it breaks: the contact kernel leaves pairs held by intact bonds alone and the particles'
/// sums leave them out until a bond breaks, and then the broken bond's pair must push at once.
#[test]
fn a_pressed_pair_pushes_in_the_step_its_bond_breaks() {
    let r = 1e-3;
    let mut pack = two_discs(r);
    // Pressed 20 um together, then sheared until the bond breaks (kinematic discs).
    pack.position[1][0] -= 0.02 * r;
    let mut s = scene("scene: relax\n", &pack);
    s.particles.kinematic = vec![true, true];
    s.particles.vel[1] = [0.0, 0.05];
    let slot = (0..s.contacts.len())
        .find(|&k| (s.contacts.i[k], s.contacts.j[k]) == (0, 1))
        .expect("the pair is a neighbour");
    for _ in 0..2_000_000 {
        let broke = !integrate::step(&mut s).unwrap().events.is_empty();
        let fn_ = s.contacts.hist[slot].fn_;
        let f = s.particles.force[1];
        if !broke {
            assert_eq!(fn_, 0.0, "the contact law acted on a bonded pair");
            continue;
        }
        assert!(s.bonds.as_ref().unwrap().intact_count() == 0);
        assert!(fn_ > 0.0, "no contact force in the step the bond broke");
        // Pushed apart along x (the pair lies along x; the shear spring starts afresh).
        assert!(
            f[0] > 0.9 * fn_ && f[0] < 1.1 * fn_,
            "force {f:?}, contact {fn_:e}"
        );
        return;
    }
    panic!("bond never broke");
}

/// Total energy at integer steps: elastic energy at x_n with the mean of the half-step velocities.
fn energy_at_steps(s: &mut Scene, steps: usize, every: usize) -> Vec<f64> {
    let mut out = Vec::new();
    for k in 0..steps {
        let before = s.particles.vel.clone();
        let wb = s.particles.omega.clone();
        integrate::step(s).unwrap();
        if k % every == 0 {
            let p = &s.particles;
            let mut ke = 0.0;
            for q in 0..p.len() {
                let v = [
                    (before[q][0] + p.vel[q][0]) / 2.0,
                    (before[q][1] + p.vel[q][1]) / 2.0,
                ];
                let w = (wb[q] + p.omega[q]) / 2.0;
                ke +=
                    0.5 * p.mass[q] * (v[0] * v[0] + v[1] * v[1]) + 0.5 * w * w / p.inv_inertia[q];
            }
            out.push(ke + s.bonds.as_ref().unwrap().strain_energy());
        }
    }
    out
}

fn agitated_lattice(yaml: &str) -> Scene {
    let pack = lattice::hexagonal(10, 10, 0.5e-3);
    let mut s = scene(yaml, &pack);
    let mut rng = Lcg(7);
    for q in 0..s.particles.len() {
        s.particles.vel[q] = [1e-3 * rng.next(), 1e-3 * rng.next()];
        s.particles.omega[q] = 1.0 * rng.next();
    }
    s.energy.initial = s.total_energy();
    s
}

#[test]
fn undamped_bonded_assembly_conserves_energy() {
    // Undamped, the critical step is three times the damped one; at half of it the integer-step
    // energy estimate is accurate enough to see a drift of 1e-4 (at 0.8 it reads 2e-4, at 0.2 3e-6).
    let safety = 0.4;
    let mut s = agitated_lattice(&format!("{DRY}  safety: {safety}\n"));
    let e = energy_at_steps(&mut s, 100_000, 10);
    let w = 500;
    let first: f64 = e[..w].iter().sum::<f64>() / w as f64;
    let last: f64 = e[e.len() - w..].iter().sum::<f64>() / w as f64;
    let drift = (last - first).abs() / first;
    assert!(drift < 1e-4, "energy drift {drift:e}");
    assert_eq!(s.cracks_tensile + s.cracks_shear, 0);
}

#[test]
fn stable_at_computed_dt_and_guard_fires_at_four_times() {
    let mut ok = agitated_lattice(DRY);
    for k in 0..20_000 {
        integrate::step(&mut ok).unwrap();
        if k % 100 == 0 {
            integrate::guard(&ok, ([-1.0, -1.0], [1.0, 1.0])).unwrap();
        }
    }
    let four = format!("{DRY}  safety: {}\n", 4.0 * 0.8);
    let mut bad = agitated_lattice(&four);
    let mut fired = None;
    for k in 0..20_000 {
        if let Err(e) = integrate::step(&mut bad) {
            fired = Some(e.to_string());
            break;
        }
        if k % 100 == 0 {
            if let Err(e) = integrate::guard(&bad, ([-1.0, -1.0], [1.0, 1.0])) {
                fired = Some(e.to_string());
                break;
            }
        }
    }
    let msg = fired.expect("the guard did not fire at 4x the stable time step");
    assert!(
        msg.contains("step ")
            && (msg.contains("energy") || msg.contains("not finite") || msg.contains("overlap")),
        "{msg}"
    );
}

#[test]
fn shuffling_storage_leaves_forces_by_id_unchanged() {
    let base = lattice::hexagonal(8, 8, 0.5e-3);
    let n = base.radius.len();
    // A permutation and the same packing stored in that order.
    let mut order: Vec<usize> = (0..n).collect();
    let mut rng = Lcg(3);
    for k in (1..n).rev() {
        let j = ((rng.next() + 1.0) / 2.0 * (k + 1) as f64) as usize % (k + 1);
        order.swap(k, j);
    }
    let mut inv = vec![0usize; n];
    for (new, &old) in order.iter().enumerate() {
        inv[old] = new;
    }
    let mut shuffled = base.clone();
    shuffled.radius = order.iter().map(|&o| base.radius[o]).collect();
    shuffled.position = order.iter().map(|&o| base.position[o]).collect();
    shuffled.group = order.iter().map(|&o| base.group[o]).collect();
    let mut bonds: Vec<[u32; 2]> = base
        .bonds
        .iter()
        .map(|b| {
            let (a, c) = (inv[b[0] as usize] as u32, inv[b[1] as usize] as u32);
            [a.min(c), a.max(c)]
        })
        .collect();
    bonds.sort();
    shuffled.bonds = bonds;
    let run = |pack: &dempipe::pack::Packing, map: &dyn Fn(usize) -> usize| -> Vec<[f64; 3]> {
        let mut s = scene(DRY, pack);
        let mut rng = Lcg(11);
        // Same perturbation per original particle.
        let mut dv = vec![[0.0; 3]; n];
        for d in dv.iter_mut() {
            *d = [1e-3 * rng.next(), 1e-3 * rng.next(), rng.next()];
        }
        for q in 0..n {
            let o = map(q);
            s.particles.vel[q] = [dv[o][0], dv[o][1]];
            s.particles.omega[q] = dv[o][2];
        }
        for _ in 0..50 {
            integrate::step(&mut s).unwrap();
        }
        let mut f = vec![[0.0; 3]; n];
        for q in 0..n {
            let o = map(q);
            f[o] = [
                s.particles.force[q][0],
                s.particles.force[q][1],
                s.particles.torque[q],
            ];
        }
        f
    };
    let a = run(&base, &|q| q);
    let b = run(&shuffled, &|q| order[q]);
    let scale = a
        .iter()
        .map(|f| f[0].abs().max(f[1].abs()))
        .fold(0.0, f64::max);
    assert!(scale > 0.0);
    for k in 0..n {
        for c in 0..2 {
            assert!(
                (a[k][c] - b[k][c]).abs() <= 1e-9 * scale,
                "particle {k}: {:?} vs {:?}",
                a[k],
                b[k]
            );
        }
    }
}

/// Elastic loading of a bonded specimen is self-similar in Ep: with Ep and Ew times 4 and the
/// platen twice as fast, every stiffness (and strength) is 4x, every dashpot 2x and the stable step half, so the
/// stress-strain record is the same with stresses 4x: E scales exactly linearly with Ep.
#[test]
fn young_modulus_scales_linearly_with_particle_modulus() {
    use dempipe::pack::{pack, PackParams, Shape};
    use dempipe::protocol::measure;
    let packing = pack(&PackParams::new(
        Shape::Rectangle {
            width: 0.016,
            height: 0.032,
        },
        0.5e-3,
        1.0e-3,
        5,
    ))
    .unwrap();
    let run = |ep: f64, v: f64| -> (measure::Elastic, f64) {
        let yaml = format!(
            "scene: ucs\nspecimen:\n  width: 16 mm\n  height: 32 mm\nmaterial:\n  young_modulus: {ep:e}\n  \
             tensile_strength: {:e}\n  shear_strength: {:e}\nplaten:\n  young_modulus: {:e}\nloading:\n  velocity: {v}\n",
            ep / 87.0,
            ep / 8.7,
            ep * 200.0 / 87.0
        );
        let mut s = scene(&yaml, &packing);
        let (mut st, mut ax, mut ra) = (vec![0.0], vec![0.0], vec![0.0]);
        for k in 0..60000 {
            integrate::step(&mut s).unwrap();
            if k % 500 == 499 {
                let r = s.reading();
                st.push(r.stress);
                ax.push(r.axial_strain);
                ra.push(r.radial_strain);
            }
        }
        assert_eq!(s.cracks_tensile + s.cracks_shear, 0, "must stay elastic");
        (measure::secant_elastic(&st, &ax, &ra).unwrap(), s.dt)
    };
    let (a, dt_a) = run(87e9, 0.2);
    let (b, dt_b) = run(4.0 * 87e9, 0.4);
    assert_eq!(dt_b, dt_a / 2.0);
    assert!(
        (b.young / a.young - 4.0).abs() < 1e-9,
        "E ratio {}",
        b.young / a.young
    );
    assert!((b.poisson - a.poisson).abs() < 1e-12);
    assert!(a.young > 1e10 && a.young < 2e11, "E = {}", a.young);
}

/// Least-squares slope of y on x.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// Oedometric compression of an elastic specimen: the lateral stress and the constrained modulus
/// are those of uniaxial strain for the elastic constants the same packing shows in uniaxial
/// compression (2D Hooke: K0 = nu', M = E'/(1 - nu'^2); plane strain nu/(1 - nu) and
/// E (1 - nu)/((1 + nu)(1 - 2 nu))). Both tests stay elastic (strong bonds); the slopes are
/// least-squares fits between 10% and 50% of the last axial stress.
///
/// M agrees within 1% (seeds 3-6, 16 x 26, 20 x 32 and 24 x 24 mm). K0 reads 0.67-0.95 of the
/// UCS's nu' taken at its sides, the same with the packing's axes swapped (so not its fabric)
/// and further from it on the smaller specimens: a layer at the walls and free sides on
/// specimens of 16-24 grains across, not traced further. The bounds catch a wrong wall, sign or
/// length (the specimen is not square: width for height is 1.6x).
#[test]
fn oedometer_k0_and_constrained_modulus_follow_from_the_ucs_constants() {
    use dempipe::pack::{pack, PackParams, Shape};
    let packing = pack(&PackParams::new(
        Shape::Rectangle {
            width: 0.016,
            height: 0.026,
        },
        0.5e-3,
        1.0e-3,
        3,
    ))
    .unwrap();
    // Rows of (axial stress, lateral stress, axial strain, lateral strain).
    let run = |scene_name: &str| -> Vec<[f64; 4]> {
        let yaml = format!(
            "scene: {scene_name}\nspecimen:\n  width: 16 mm\n  height: 26 mm\nmaterial:\n  \
             tensile_strength: 10 GPa\n  shear_strength: 10 GPa\nloading:\n  velocity: 0.2\n"
        );
        let mut s = scene(&yaml, &packing);
        // The lateral strain of the whole sides (the gauges' two particles scatter their nu'
        // from 0.08 to 0.21 over seeds 3-6): the mean x of the particles within 2 rmax of each
        // side, over the middle 80% of the height.
        let p = &s.particles;
        let (x0, x1) = (0..p.len()).fold((f64::MAX, f64::MIN), |(a, b), q| {
            (
                a.min(p.pos[q][0] - p.radius[q]),
                b.max(p.pos[q][0] + p.radius[q]),
            )
        });
        let (y0, y1) = (0..p.len()).fold((f64::MAX, f64::MIN), |(a, b), q| {
            (a.min(p.pos[q][1]), b.max(p.pos[q][1]))
        });
        let side = |left: bool| -> Vec<usize> {
            (0..p.len())
                .filter(|&q| {
                    let ([x, y], r) = (p.pos[q], p.radius[q]);
                    let near = if left {
                        x - r < x0 + 2e-3
                    } else {
                        x + r > x1 - 2e-3
                    };
                    near && y > y0 + 0.1 * (y1 - y0) && y < y1 - 0.1 * (y1 - y0)
                })
                .collect()
        };
        let (left, right) = (side(true), side(false));
        assert!(
            left.len() > 5 && right.len() > 5,
            "side bands {} {}",
            left.len(),
            right.len()
        );
        let ids = p.id.clone();
        let mean_x = |s: &Scene, set: &[usize]| {
            set.iter().map(|&q| s.particles.pos[q][0]).sum::<f64>() / set.len() as f64
        };
        let span = |s: &Scene| mean_x(s, &right) - mean_x(s, &left);
        let span0 = span(&s);
        let mut rows = Vec::new();
        // Past the platen's seating and the start-up wave, well inside the elastic range.
        while rows.len() < 2 || s.reading().platen_strain < 1.6e-3 {
            for _ in 0..400 {
                integrate::step(&mut s).unwrap();
            }
            let r = s.reading();
            // Compression positive, as the gauges.
            let lateral = (span0 - span(&s)) / span0;
            rows.push([r.stress, r.confining_x, r.axial_strain, lateral]);
        }
        assert_eq!(s.particles.id, ids, "storage order kept");
        assert_eq!(
            s.cracks_tensile + s.cracks_shear,
            0,
            "{scene_name} must stay elastic"
        );
        let last = rows.last().unwrap()[0];
        rows.retain(|r| r[0] >= 0.1 * last && r[0] <= 0.5 * last);
        assert!(
            rows.len() >= 10,
            "{scene_name}: {} rows in the window",
            rows.len()
        );
        rows
    };
    let col = |rows: &[[f64; 4]], c: usize| rows.iter().map(|r| r[c]).collect::<Vec<f64>>();
    let ucs = run("ucs");
    let e2d = slope(&col(&ucs, 2), &col(&ucs, 0));
    let nu2d = -slope(&col(&ucs, 2), &col(&ucs, 3));
    let oed = run("oedometer");
    let k0 = slope(&col(&oed, 0), &col(&oed, 1));
    let m = slope(&col(&oed, 2), &col(&oed, 0));
    let lateral = col(&oed, 3).iter().fold(0.0f64, |a, e| a.max(e.abs()));
    let axial = col(&oed, 2).last().copied().unwrap();
    eprintln!(
        "ucs: E' {e2d:.4e} nu' {nu2d:.4}; oedometer: K0 {k0:.4} (nu' {nu2d:.4}), M {m:.4e} \
         (E'/(1 - nu'^2) {:.4e}), lateral strain {lateral:.2e} at axial {axial:.2e}",
        e2d / (1.0 - nu2d * nu2d)
    );
    assert!(nu2d > 0.05 && nu2d < 0.6, "nu' {nu2d}");
    // The walls hold the specimen: its lateral strain is a small share of the axial.
    assert!(
        lateral < 0.1 * axial,
        "lateral {lateral:e}, axial {axial:e}"
    );
    let ratio = k0 / nu2d;
    assert!(ratio > 0.6 && ratio < 1.05, "K0 {k0} against nu' {nu2d}");
    let m_expected = e2d / (1.0 - nu2d * nu2d);
    assert!(
        (m / m_expected - 1.0).abs() < 0.03,
        "M {m:e} against {m_expected:e}"
    );
}

/// Two pairs overlap beyond the limit in one step; the kernel visits the pair that touched at
/// the last neighbour rebuild first, yet the error names the pair lowest in id order, so that
/// the message does not depend on the neighbour list's history (as after a resume).
#[test]
fn of_two_extreme_overlaps_the_lowest_pair_is_named() {
    let r = 0.5e-3;
    let mut pack = lattice::hexagonal(2, 2, r);
    // Pair (0, 1) 0.05 mm apart at the build, pair (2, 3) pressed together, far from the first.
    pack.radius = vec![r; 4];
    pack.position = vec![
        [0.0, 0.0],
        [2.0 * r + 5e-5, 0.0],
        [0.0, 0.01],
        [2.0 * r - 1e-6, 0.01],
    ];
    pack.group = vec![0; 4];
    pack.bonds.clear();
    let yaml = format!("{DRY}  skin: 1.5\nspecimen: {{rmin: 0.5 mm, rmax: 0.5 mm}}\n");
    let mut s = scene(&yaml, &pack);
    integrate::step(&mut s).unwrap();
    // A rebuild now puts (2, 3), which carries a force, first in the kernel's visiting order.
    s.neighbors
        .rebuild(&s.particles, &mut s.contacts, &mut s.walls);
    s.forces
        .set_contacts(s.particles.len(), &s.contacts, s.bonds.as_ref());
    // Each particle moves 0.1125 mm (below half the 0.75 mm skin: no rebuild): overlaps of 0.4 r.
    let d = 0.5 * (0.4 * r + 5e-5);
    s.particles.pos[0][0] += d;
    s.particles.pos[1][0] -= d;
    s.particles.pos[2][0] += 0.2 * r;
    s.particles.pos[3][0] -= 0.2 * r;
    let msg = match integrate::step(&mut s) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("overlaps of 0.4 r were not caught"),
    };
    assert!(msg.contains("between particles 0 and 1 exceeds"), "{msg}");
}

/// Two unbonded discs driven into each other: the guard stops the step at which their overlap
/// passes `numerics.max_overlap` of the radius, naming the pair, the overlap and the step.
#[test]
fn an_overlap_beyond_the_guard_stops_the_run_naming_the_pair() {
    let r = 1e-3;
    let mut pack = two_discs(r);
    pack.bonds.clear();
    let mut s = scene("scene: relax\n", &pack);
    s.particles.kinematic = vec![true, true];
    s.particles.vel[0] = [1.0, 0.0];
    s.particles.vel[1] = [-1.0, 0.0];
    for _ in 0..1_000_000 {
        match integrate::step(&mut s) {
            Ok(_) => continue,
            Err(integrate::Blowup::Overlap { step, detail }) => {
                let dempipe::physics::ContactFault::PairOverlap {
                    a,
                    b,
                    overlap,
                    limit,
                } = detail.clone()
                else {
                    panic!("{detail}");
                };
                assert_eq!((a, b, limit), (0, 1, 0.25));
                // The step before was within the guard: the overlap grows by 2 v dt a step.
                assert!(
                    overlap > 0.25 * r && overlap <= 0.25 * r + 2.0 * s.dt * 1.0001,
                    "{overlap:e}"
                );
                let text = integrate::Blowup::Overlap { step, detail }.to_string();
                assert!(text.starts_with(&format!("step {step}: overlap")), "{text}");
                assert!(
                    text.contains("between particles 0 and 1 exceeds 0.25 of the smaller radius"),
                    "{text}"
                );
                return;
            }
            Err(e) => panic!("{e}"),
        }
    }
    panic!("the guard never stopped the run");
}
