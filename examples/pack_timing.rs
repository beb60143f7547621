//! Timing probe: `cargo run --release --example pack_timing -- WIDTH_MM HEIGHT_MM [SEED [RMIN_MM
//! RMAX_MM]]` packs a rectangle (radii 0.5-1.0 mm by default) with the default fill and prints
//! time, count, porosity and coordination.
use dempipe::pack::{pack, PackParams, Shape};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, default: f64| {
        args.get(i)
            .map(|s| s.parse().expect("number"))
            .unwrap_or(default)
    };
    let (w, h) = (arg(1, 100.0), arg(2, 200.0));
    let seed = arg(3, 1.0) as u64;
    let (rmin, rmax) = (arg(4, 0.5), arg(5, 1.0));
    let shape = Shape::Rectangle {
        width: w * 1e-3,
        height: h * 1e-3,
    };
    let t = Instant::now();
    let p = pack(&PackParams::new(shape, rmin * 1e-3, rmax * 1e-3, seed)).expect("pack");
    let dt = t.elapsed().as_secs_f64();
    println!(
        "{w} x {h} mm, r {rmin}-{rmax} mm, seed {seed}: {} particles in {dt:.3} s, porosity {:.4}, mean coordination {:.3}, min {}",
        p.radius.len(),
        p.porosity,
        p.mean_coordination,
        p.min_coordination
    );
}
