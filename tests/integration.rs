//! The integration tests, one module per area, in one test binary: one link instead of ten, and
//! the test harness runs the areas' tests side by side on every core. Run one area with
//! `cargo test --release --test integration sand::`.

mod common;

mod analyse;
mod calibrate;
mod cli;
mod faults;
mod fingerprint;
mod flow;
mod physics;
mod radial;
mod sand;
mod sweep;
