//! The fixed settings of a scene's fluid, the casing's seal and the error of a diverged update.

use crate::config::{FluidSolver, Injection};

/// Fixed settings of a scene's fluid.
#[derive(Debug, Clone)]
pub struct FlowParams {
    /// Viscosity used in the channels [Pa s]: the fluid's over the time compression.
    pub viscosity: f64,
    /// Kf [Pa].
    pub bulk_modulus: f64,
    /// w0 [m] and F0 [N/m] of eq 5.3.
    pub initial_aperture: f64,
    pub half_aperture_force: f64,
    /// po (eq 5.10).
    pub porosity: f64,
    /// Initial saturation of the rock's domains; at 1, they start at `initial_pressure`.
    pub initial_saturation: f64,
    pub initial_pressure: f64,
    /// Separated neighbours keep a channel below this gap [m].
    pub gap_max: f64,
    /// Smallest particle radius [m] (sliver threshold, re-triangulation distance).
    pub rmin: f64,
    pub solver: FluidSolver,
    pub substeps: bool,
    pub tolerance: f64,
    pub max_pressure: f64,
    /// Pressure held at each side (left, right, bottom, top) [Pa]; `None` is sealed.
    pub sides: [Option<f64>; 4],
    /// The specimen box, to tell which side a hull edge is on [m].
    pub bounds: ([f64; 2], [f64; 2]),
    /// Borehole centre: fluid is injected into the domain that contains it [m].
    pub source: Option<[f64; 2]>,
    pub injection: Option<Injection>,
    /// Physical-time compression (already applied to `viscosity` and the injection rate).
    pub time_compression: f64,
    /// The casing of the sand scene: fluid crosses it only through its slit.
    pub casing: Option<CasingSeal>,
}

/// Which particles form the casing ring and which pair flanks its slit. Channels between ring
/// neighbours are sealed walls, and so are channels from the casing's outer surface into the
/// sand (the rubber tape of the experiment, thesis 6.4.3): fluid leaves the borehole through the
/// slit and cannot run round the casing. The tape leaves a window at the slit: channels of the
/// two slit particles, and of sand particles in front of the slit, are ordinary, or the pores at
/// the slit's mouth would be dead ends.
#[derive(Debug, Clone)]
pub struct CasingSeal {
    /// Per particle (storage index): part of the casing.
    pub member: Vec<bool>,
    /// Storage indices of the two ring particles on either side of the slit.
    pub slit: [u32; 2],
    /// Casing centre [m] and the half-angle of the window from +x [rad].
    pub centre: [f64; 2],
    pub window: f64,
}

/// The pressure update diverged.
#[derive(Debug, Clone, thiserror::Error)]
#[error("step {step}: fluid pressure {pressure:.4e} Pa in domain {domain} near ({x:.4e}, {y:.4e}) m is not finite or exceeds numerics.max_pressure = {limit:.3e} Pa: the {solver} pressure update is unstable at {substep:.4e} s per fluid step (explicit limit {stable:.4e} s); use numerics.fluid_solver: implicit or numerics.fluid_substeps: true")]
pub struct FlowError {
    pub step: u64,
    pub domain: usize,
    pub pressure: f64,
    pub x: f64,
    pub y: f64,
    pub limit: f64,
    pub solver: &'static str,
    pub substep: f64,
    pub stable: f64,
}
