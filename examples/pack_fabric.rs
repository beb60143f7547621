//! Fabric probe: `cargo run --release --example pack_fabric -- ORDER [SEEDS]` packs the shipped
//! shapes with fill order ORDER (deposition | random | radial) and prints count, time,
//! porosity, coordination and the bonds' fabric (phi_xx - phi_yy, phi_xy, worst rose bin).
use dempipe::pack::fabric::Fabric;
use dempipe::pack::{pack, Order, PackParams, Shape};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let order = match args.get(1).map(String::as_str).unwrap_or("random") {
        "deposition" => Order::Deposition,
        "radial" => Order::Radial,
        _ => Order::Random,
    };
    let seeds: u64 = args.get(2).map(|s| s.parse().expect("seeds")).unwrap_or(3);
    let mm = 1e-3;
    let shapes = [
        (
            "ucs 100x200 r0.5-1",
            Shape::Rectangle {
                width: 100.0 * mm,
                height: 200.0 * mm,
            },
            0.5,
            1.0,
        ),
        (
            "ucs 50x100 r0.5-1",
            Shape::Rectangle {
                width: 50.0 * mm,
                height: 100.0 * mm,
            },
            0.5,
            1.0,
        ),
        (
            "disc d50 r0.5-1",
            Shape::Disc {
                diameter: 50.0 * mm,
            },
            0.5,
            1.0,
        ),
        (
            "borehole 100 r0.5-1",
            Shape::RectangleWithBorehole {
                width: 100.0 * mm,
                height: 100.0 * mm,
                borehole_radius: 10.0 * mm,
                lining_radius: 0.75 * mm,
                centre: [50.0 * mm, 50.0 * mm],
            },
            0.5,
            1.0,
        ),
        (
            "casing 200 r1-2",
            Shape::RectangleWithCasing {
                width: 200.0 * mm,
                height: 200.0 * mm,
                inner_radius: 10.0 * mm,
                thickness: 2.0 * mm,
                slit_width: 2.0 * mm,
                centre: [100.0 * mm, 100.0 * mm],
            },
            1.0,
            2.0,
        ),
    ];
    for (name, shape, rmin, rmax) in shapes {
        for seed in 1..=seeds {
            let mut prm = PackParams::new(shape.clone(), rmin * mm, rmax * mm, seed);
            prm.order = order;
            let t = Instant::now();
            let p = pack(&prm).expect("pack");
            let dt = t.elapsed().as_secs_f64();
            let f = Fabric::of(&p.position, p.bonds.iter().copied());
            println!(
                "{name:22} seed {seed}: n {:6} {dt:6.2} s porosity {:.4} coord {:.3} min {} | dev {:+.4} xy {:+.4} rose max|b-1| {:.3} [{}]",
                p.radius.len(),
                p.porosity,
                p.mean_coordination,
                p.min_coordination,
                f.phi[0] - f.phi[1],
                f.phi[2],
                f.rose_spread(),
                f.rose.iter().map(|r| format!("{r:.2}")).collect::<Vec<_>>().join(" ")
            );
        }
    }
}
