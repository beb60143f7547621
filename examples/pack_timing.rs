//! Timing probe: `cargo run --release --example pack_timing -- WIDTH_MM HEIGHT_MM [SEED]`
//! packs a rectangle with radii 0.5-1.0 mm and prints time, count, porosity and coordination.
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
    let shape = Shape::Rectangle {
        width: w * 1e-3,
        height: h * 1e-3,
    };
    let t = Instant::now();
    let p = pack(&PackParams::new(shape, 0.5e-3, 1.0e-3, seed)).expect("pack");
    let dt = t.elapsed().as_secs_f64();
    println!(
        "{w} x {h} mm, seed {seed}: {} particles in {dt:.3} s, porosity {:.4}, mean coordination {:.3}, min {}",
        p.radius.len(),
        p.porosity,
        p.mean_coordination,
        p.min_coordination
    );
}
