//! Throughput benchmarks: particle-steps per second of the step loop, outside the test suite.
//!
//! `cargo bench --bench dem -- CASE THREADS [STEPS]` with CASE one of
//! - `ucs`: the thesis UCS specimen of `pipelines/ucs_granite.yaml` (about 9,300 bonded discs;
//!   with its calibration's fitted material if it is fitted, else its starting material);
//!   `ucs@F`: the same specimen with its width and height times F (about 9,300 F^2 discs, the
//!   same grains): the cost per particle-step against N (`benches/scaling.py`);
//! - `A`, `B`: the peers' common start state (`PEERS_DATA`, default `../shared/bench/peers/data`):
//!   10,000 spheres in the plane, linear contacts kn = 1e5 N/m, ks = 2/7 kn, friction 0.5,
//!   dt = 7.5e-7 s, skin 0.15 mm; A: gravity and four walls, the top one moving down at 0.05 m/s;
//!   B: 18,158 bonds between glued platen strips, the top strip moving down at 0.05 m/s;
//! - `B1`, `B1dry`: thesis hydrofrac case B1 (`pipelines/hydrofrac_granite_B1.yaml`, about 18,500
//!   bonded discs, servo walls, borehole) with the pore network injecting, and the same scene with
//!   the fluid removed: the cost of the fluid; `B1/N`: B1 with the network advancing every N-th
//!   step (`numerics.fluid_every: N`).
//! - `sand`, `sanddry`, `sandfull`: the main job (`pipelines/hydrofrac_sand.yaml`, about 4,650
//!   grains) stepped through its protocol until the injection has begun, then timed while it
//!   injects; `sanddry` the same state with the pore network removed (the dry sand step, no
//!   rotational springs), `sandfull` the thesis-size model (`hydrofrac_sand_full.yaml`).
//!
//! Prints one line: case, threads, particles, steps, wall seconds, particle-steps/s, the set-up's
//! wall time (packing and scene build), and the heap per particle: the most live during the
//! set-up (packing included), held at the start of the timed loop, and the most live during it
//! (what the simulation needs, without the binary's pages and thread stacks that the peak RSS
//! also counts).
//! `benches/run_benches.sh` runs them all under `/usr/bin/time` for the peak RSS.

use dempipe::config;
use dempipe::pack::Packing;
use dempipe::scene::Scene;
use dempipe::state::{ContactHistory, Wall};
use std::alloc::{GlobalAlloc, Layout, System};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use std::time::Instant;

/// The system allocator, counting the bytes live and the most live since the last reset.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(by: usize) {
    let now = LIVE.fetch_add(by, Relaxed) + by;
    PEAK.fetch_max(now, Relaxed);
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Relaxed);
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                grew(new_size - layout.size());
            } else {
                LIVE.fetch_sub(layout.size() - new_size, Relaxed);
            }
        }
        p
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

fn read_columns(path: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            l.split_whitespace()
                .map(|t| t.parse().expect("number"))
                .collect()
        })
        .collect()
}

fn peers_scene(data: &Path, bonded: bool) -> Scene {
    let rows = read_columns(&data.join("pack10k.txt"));
    let mut pack = Packing {
        radius: rows.iter().map(|r| r[3]).collect(),
        position: rows.iter().map(|r| [r[1], r[2]]).collect(),
        group: rows.iter().map(|r| r[4] as u8).collect(),
        bonds: Vec::new(),
        porosity: 0.0,
        mean_coordination: 0.0,
        min_coordination: 0,
        fabric: Default::default(),
    };
    if bonded {
        let mut b: Vec<[u32; 2]> = read_columns(&data.join("bonds10k.txt"))
            .iter()
            .map(|r| {
                let (i, j) = (r[0] as u32 - 1, r[1] as u32 - 1);
                [i.min(j), i.max(j)]
            })
            .collect();
        b.sort();
        pack.bonds = b;
    }
    // Damping multiplier that makes our pair dashpot 2 sqrt(m_ij k) equal the peers' gamma_n m_eff
    // (gamma_n = 8.4e4 1/s) for the mean pair (r = 0.75 mm spheres).
    let m_mean = 2650.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.75e-3f64.powi(3);
    let meff = 0.5 * m_mean;
    let beta = 8.4e4 * meff / (2.0 * (2.0 * meff * 1e5f64).sqrt());
    // Bond strength 1e6 Pa x pi r^2 for the mean pair, as a stress over our bond diameter D = 2 r.
    let strength = 1e6 * std::f64::consts::PI * 0.75e-3f64.powi(2) / 1.5e-3;
    let yaml = format!(
        "scene: relax\nspecimen:\n  rmin: 0.5 mm\n  rmax: 1.0 mm\nmaterial:\n  density: 2650 kg/m3\n  young_modulus: 1e5 Pa\n  friction: 0.5\n  \
         tensile_strength: {strength}\n  shear_strength: {strength}\n  stiffness_ratio: {}\n\
         numerics:\n  contact_law: linear\n  linear_kn: 1e5\n  linear_ks_ratio: {}\n  damping: {beta}\n  \
         skin: 0.3\n  dt: 7.5e-7\n  safety: 10\n",
        2.0 / 7.0,
        2.0 / 7.0
    );
    let pl = config::parse(&yaml, Path::new("bench.yaml")).expect("bench pipeline");
    let mut s = Scene::build(&pl, &pack).expect("scene");
    // Spheres confined to the plane (benchmark-only masses).
    let p = &mut s.particles;
    for q in 0..p.len() {
        let r = p.radius[q];
        let m = 2650.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        p.mass[q] = m;
        p.inv_mass[q] = 1.0 / m;
        p.inv_inertia[q] = 1.0 / (0.4 * m * r * r);
    }
    if let Some(b) = &mut s.bonds {
        for k in 0..b.len() {
            let (i, j) = (b.i[k] as usize, b.j[k] as usize);
            let (kn, ks) = (1e5, 2.0 / 7.0 * 1e5);
            b.kn[k] = kn;
            b.ks[k] = ks;
            b.kr[k] = 2.0 * ks * p.radius[i] * p.radius[j];
            let mij = 2.0 * p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
            b.cn[k] = beta * 2.0 * (mij * kn).sqrt();
            b.cs[k] = b.cn[k] * (ks / kn).sqrt();
            b.cr[k] = 0.0;
        }
        // Glued platen strips: group 1 fixed, group 2 moving down; not integrated.
        for q in 0..p.len() {
            match p.group[q] {
                1 => p.kinematic[q] = true,
                2 => {
                    p.kinematic[q] = true;
                    p.vel[q] = [0.0, -0.05];
                }
                _ => {}
            }
        }
    } else {
        let meta = std::fs::read_to_string(data.join("pack10k.meta")).expect("meta");
        let y_top: f64 = meta
            .lines()
            .find_map(|l| {
                l.strip_prefix("y_top_surface ")
                    .map(|v| v.trim().parse().expect("y_top"))
            })
            .expect("y_top_surface");
        s.gravity = [0.0, -9.81];
        let wall = |name, point, normal, velocity| Wall {
            name,
            point,
            normal,
            extent: [-1.0, 1.0],
            velocity,
            friction: 0.5,
            force: [0.0; 2],
            elastic_force: [0.0; 2],
            work: 0.0,
            cand: Vec::new(),
            hist: Vec::<ContactHistory>::new(),
        };
        s.walls.list = vec![
            wall("left", [0.0, 0.0], [1.0, 0.0], [0.0; 2]),
            wall("right", [0.21, 0.0], [-1.0, 0.0], [0.0; 2]),
            wall("bottom", [0.0, 0.0], [0.0, 1.0], [0.0; 2]),
            wall("top", [0.0, y_top], [0.0, -1.0], [0.0, -0.05]),
        ];
        s.neighbors
            .rebuild(&s.particles, &mut s.contacts, &mut s.walls);
        let n = s.particles.len();
        s.forces.set_contacts(n, &s.contacts, s.bonds.as_ref());
    }
    s
}

/// The pipeline's scene, its specimen's width and height times `scale`.
fn pipeline_scene(path: &str, scale: f64) -> Scene {
    let mut pl = config::load(Path::new(path)).expect("pipeline");
    pl.specimen.width *= scale;
    pl.specimen.height *= scale;
    // A pipeline that names a calibration takes its fitted material if it is fitted, else the
    // calibration's starting material (the step costs the same): a calibration runs its trials
    // as `dempipe` processes, which this binary is not.
    if let Some(file) = pl.calibration.clone() {
        let cal =
            dempipe::calibrate::Calibration::load(&file, Some(&pl.output)).expect("calibration");
        if cal.is_fresh() {
            dempipe::calibrate::apply(
                &mut pl,
                &dempipe::calibrate::Options {
                    jobs: None,
                    quiet: true,
                    progress: false,
                    force: false,
                },
            )
            .expect("calibration");
        } else {
            eprintln!(
                "{}: not fitted (`dempipe calibrate {}`); timing its starting material",
                file.display(),
                file.display()
            );
            pl.material = cal.pipeline.material.clone();
            pl.calibration = None;
        }
    }
    let s = &pl.specimen;
    let shape = match s.shape {
        config::ShapeKind::Borehole => dempipe::pack::Shape::RectangleWithBorehole {
            width: s.width,
            height: s.height,
            borehole_radius: s.borehole_radius,
            lining_radius: s.lining_radius,
            centre: [0.5 * s.width, 0.5 * s.height],
        },
        _ => dempipe::pack::Shape::Rectangle {
            width: s.width,
            height: s.height,
        },
    };
    let params = dempipe::pack::PackParams {
        shape,
        rmin: s.rmin,
        rmax: s.rmax,
        seed: pl.seed,
        touch_tolerance: s.touch_tolerance,
        ..dempipe::pack::PackParams::of(&pl)
    };
    let pack = dempipe::pack::pack(&params).expect("pack");
    Scene::build(&pl, &pack).expect("scene")
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let case = args
        .first()
        .map(String::as_str)
        .unwrap_or("ucs")
        .to_string();
    let threads: usize = args.get(1).and_then(|t| t.parse().ok()).unwrap_or(1);
    let data = PathBuf::from(
        std::env::var("PEERS_DATA").unwrap_or_else(|_| "../shared/bench/peers/data".into()),
    );
    let steps: u64 = args
        .get(2)
        .and_then(|t| t.parse().ok())
        .unwrap_or(match case.as_str() {
            "A" => 20_000,
            "B" => 10_000,
            _ => 20_000,
        });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    pool.install(|| {
        let setup = Instant::now();
        PEAK.store(LIVE.load(Relaxed), Relaxed);
        let mut s = match case.as_str() {
            "A" => peers_scene(&data, false),
            "B" => peers_scene(&data, true),
            c if c == "B1" || c == "B1dry" || c.starts_with("B1/") => {
                let mut s = pipeline_scene("pipelines/hydrofrac_granite_B1.yaml", 1.0);
                if let Some(n) = c.strip_prefix("B1/") {
                    s.fluid_every = n.parse().expect("B1/N: N an integer");
                }
                if case == "B1dry" {
                    s.flow = None;
                } else if let Some(f) = &mut s.flow {
                    f.ledger.injecting = true;
                }
                s
            }
            "sand" | "sanddry" | "sandfull" => {
                let file = if case == "sandfull" {
                    "pipelines/hydrofrac_sand_full.yaml"
                } else {
                    "pipelines/hydrofrac_sand.yaml"
                };
                let mut s = pipeline_scene(file, 1.0);
                // Relax and confine as the run does, until the injection has begun.
                while s.protocol.injection_step.is_none() {
                    s.prepare_step();
                    dempipe::integrate::step(&mut s).expect("stable");
                }
                eprintln!("injection from step {}", s.step);
                if case == "sanddry" {
                    s.flow = None;
                }
                s
            }
            c => {
                let scale = c
                    .strip_prefix("ucs@")
                    .map_or(1.0, |f| f.parse().expect("ucs@F: F a number"));
                pipeline_scene("pipelines/ucs_granite.yaml", scale)
            }
        };
        let setup_s = setup.elapsed().as_secs_f64();
        let setup_peak = PEAK.load(Relaxed);
        let warm = 500;
        for _ in 0..warm {
            s.prepare_step();
            dempipe::integrate::step(&mut s).expect("stable");
        }
        let builds0 = s.neighbors.builds;
        let held = LIVE.load(Relaxed);
        PEAK.store(held, Relaxed);
        let t = Instant::now();
        for _ in 0..steps {
            s.prepare_step();
            dempipe::integrate::step(&mut s).expect("stable");
        }
        let wall = t.elapsed().as_secs_f64();
        let n = s.particles.len();
        let peak = PEAK.load(Relaxed);
        let active = s.contacts.hist.iter().filter(|h| h.fn_ > 0.0).count();
        println!(
            "case={case} threads={threads} particles={n} steps={steps} wall_s={wall:.2} particle_steps_per_s={:.3e} per_core={:.3e} neighbour_builds={} contacts_per_particle={:.2} pairs_per_particle={:.2} bonds_intact={} setup_s={setup_s:.2} heap_setup_peak_b_per_particle={:.0} heap_held_b_per_particle={:.0} heap_peak_b_per_particle={:.0}",
            n as f64 * steps as f64 / wall,
            n as f64 * steps as f64 / wall / threads as f64,
            s.neighbors.builds - builds0,
            active as f64 / n as f64,
            s.contacts.len() as f64 / n as f64,
            s.bonds.as_ref().map_or(0, |b| b.intact_count()),
            setup_peak as f64 / n as f64,
            held as f64 / n as f64,
            peak as f64 / n as f64,
        );
    });
}
