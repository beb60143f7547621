//! The plain data of a checkpoint: what a resumed run needs to continue bit for bit, as the
//! archive stores it. The simulation fills it (`record`, `protocol`, `flow`) and restores from it;
//! the archive writes and reads it (`h5`) and depends on nothing of the simulation.

/// Everything needed to continue a run bit for bit: the state at the start of `step`.
#[derive(Debug, Clone, Default)]
pub struct Checkpoint {
    pub step: u64,
    pub dt: f64,
    pub pos: Vec<[f64; 2]>,
    pub vel: Vec<[f64; 2]>,
    pub rot: Vec<f64>,
    pub omega: Vec<f64>,
    /// Bond fn, fs, moment, broken_step.
    pub bond_f: Vec<[f64; 3]>,
    pub bond_broken: Vec<i64>,
    /// Contact pairs and history (fn, fs, kn, slip energy, slip x, slip y) and slip start.
    pub contact_ij: Vec<[u32; 2]>,
    pub contact_h: Vec<[f64; 7]>,
    pub contact_slip: Vec<i64>,
    /// Per wall: point, velocity, work, candidates with history.
    pub wall_point: Vec<[f64; 2]>,
    pub wall_work: Vec<f64>,
    pub wall_cand: Vec<Vec<u32>>,
    pub wall_h: Vec<Vec<[f64; 7]>>,
    pub wall_slip: Vec<Vec<i64>>,
    /// Neighbour list reference state.
    pub ref_pos: Vec<[f64; 2]>,
    pub ref_wall: Vec<[f64; 2]>,
    pub neighbor_builds: u64,
    /// Energies, the peak, the time, the crack counts.
    pub run: RunScalars,
    /// Recorded series (row-major, `series_cols` wide) and events so far.
    pub series: Vec<f64>,
    pub series_cols: usize,
    pub events: Vec<[f64; 10]>,
    pub frames: u64,
    /// Steps of the frames recorded so far.
    pub frame_steps: Vec<u64>,
    /// Servo, injection, axial phase, casing and wall forces.
    pub protocol: ProtocolState,
    /// The pore network, in fluid scenes.
    pub flow: Option<FlowState>,
    /// SHA-256 of the settings (but the step cap) and packing the checkpoint continues (empty
    /// before 1.2.0).
    pub resume_key: String,
}

/// The checkpoint layout this build writes and reads (`/checkpoint@format`): 2 since schema
/// 1.6.0, every value by name (attributes) and every table's columns named (`columns`); 3 since
/// the pore network lists its triangles in the order of their vertices (a fluid checkpoint's
/// per-triangle tables are in that order). A checkpoint of another layout is refused, never
/// read by position.
pub const CHECKPOINT_FORMAT: u64 = 3;

super::named_scalars! {
    /// The run's scalars in a checkpoint.
    pub struct RunScalars {
        energy_initial: "energy_initial_j_per_m",
        wall_work: "wall_work_j_per_m",
        grip_work: "grip_work_j_per_m",
        peak_stress: "peak_stress_pa",
        peak_step: "peak_step",
        time: "time_s",
        cracks_at_peak: "cracks_at_peak",
        fluid_work: "fluid_work_j_per_m",
        max_kinetic_share: "max_kinetic_share",
        cracks_tensile: "cracks_tensile",
        cracks_shear: "cracks_shear",
        slips: "slips",
    }
}

/// Column names of the checkpoint's tables (the `columns` attribute of each).
pub mod columns {
    pub const XY: [&str; 2] = ["x_m", "y_m"];
    pub const VELOCITY: [&str; 2] = ["vx_m_per_s", "vy_m_per_s"];
    pub const BOND: [&str; 3] = ["normal_force_n_per_m", "shear_force_n_per_m", "moment_n"];
    /// A contact's history (`state::ContactHistory`), its slip start apart.
    pub const HISTORY: [&str; 7] = [
        "normal_force_n_per_m",
        "shear_force_n_per_m",
        "normal_stiffness_n_per_m2",
        "slip_energy_j_per_m",
        "slip_x_m",
        "slip_y_m",
        "cohesive",
    ];
    /// An event (`physics::Event`): kind 0 tensile, 1 shear, 2 slip; j -1 for a wall.
    pub const EVENT: [&str; 10] = [
        "step",
        "kind",
        "x_m",
        "y_m",
        "energy_j_per_m",
        "i",
        "j",
        "sigma_pa",
        "tau_pa",
        "angle_rad",
    ];
}

super::named_scalars! {
    /// The protocol's scalars; a step that has not come yet is -1.
    pub struct ProtocolScalars {
        injection_step: "injection_step",
        initiation_step: "initiation_step",
        initiation_pressure: "initiation_pressure_pa",
        confined_step: "confined_step",
        axial_start_step: "axial_start_step",
        axial_start_top: "axial_start_top_y_m",
        axial_start_height: "axial_start_height_m",
        width: "width_m",
        height: "height_m",
    }
}

#[derive(Debug, Clone, Default)]
pub struct ProtocolState {
    pub scalars: ProtocolScalars,
    /// Per wall: force and elastic force [N/m], velocity [m/s].
    pub walls: Vec<[f64; 6]>,
    /// Servo-held walls: wall index and the spring's hold point [m] (NaN before the hand-over).
    pub servo: Vec<[f64; 3]>,
    /// Strain gauges: particle (storage index) and start position [m].
    pub gauges: Vec<[f64; 3]>,
    /// Plateau window samples: step, time [s], borehole pressure [Pa].
    pub plateau: Vec<[f64; 3]>,
    /// Rigid casing: centre [m], angle [rad], velocity [m/s], angular velocity [rad/s].
    pub casing: Vec<f64>,
    /// Radial control: platen speed [m/s], lag and relative error at the last adjustment,
    /// intervals repeated, intervals missed (empty without radial control).
    pub control: Vec<f64>,
}

/// The network's state between two steps.
#[derive(Debug, Clone, Default)]
pub struct FlowState {
    /// Positions of the last triangulation [m].
    pub tri_ref: Vec<[f64; 2]>,
    /// Per edge: reference gap, aperture [m], conductance [m^2/(Pa s)], flow rate [m^2/s].
    pub edge_values: Vec<[f64; 4]>,
    /// Per edge: forced-open, open and channel bits, and the casing kind.
    pub edge_flags: Vec<u8>,
    pub edge_kind: Vec<u8>,
    /// Edges whose flow rate the last fluid step wrote (they carry drag until the next one).
    pub moved: Vec<u32>,
    /// Domain of each triangle.
    pub tri_domain: Vec<u32>,
    /// Per domain: volume [m^2], capacity [m^2], fluid [m^2], pressure [Pa], held pressure [Pa]
    /// (NaN when free).
    pub domain_values: Vec<[f64; 5]>,
    /// Flow pressures of the last step [Pa] and the domains its solve set.
    pub flux_p: Vec<f64>,
    pub flux_set: Vec<u32>,
    /// Injected, drained [m^2], boundary in, out [m^2/s], injection rate [m^2/s], borehole volume
    /// [m^2].
    pub scalars: [f64; 6],
    /// Source triangle, injecting (0/1), neighbour builds seen, domain rebuilds,
    /// retriangulations, solver iterations, sub-steps, flow pressures stale (0/1).
    pub counts: [u64; 8],
    /// The fluid force held on each particle since the network last advanced [N/m] (a
    /// checkpoint without it, written before the forces were held, is refused).
    pub force: Vec<[f64; 2]>,
}

/// Column names of the protocol's tables and lists.
pub mod protocol {
    pub const WALL: [&str; 6] = [
        "force_x_n_per_m",
        "force_y_n_per_m",
        "elastic_force_x_n_per_m",
        "elastic_force_y_n_per_m",
        "velocity_x_m_per_s",
        "velocity_y_m_per_s",
    ];
    pub const SERVO: [&str; 3] = ["wall", "hold_x_m", "hold_y_m"];
    pub const GAUGE: [&str; 3] = ["particle", "start_x_m", "start_y_m"];
    pub const PLATEAU: [&str; 3] = ["step", "time_s", "borehole_pressure_pa"];
    pub const CASING: [&str; 6] = [
        "centre_x_m",
        "centre_y_m",
        "angle_rad",
        "velocity_x_m_per_s",
        "velocity_y_m_per_s",
        "angular_velocity_rad_per_s",
    ];
    pub const CONTROL: [&str; 5] = [
        "platen_speed_m_per_s",
        "lag",
        "error",
        "rollbacks",
        "misses",
    ];
}

/// Column names of the pore network's tables and lists (the order of `FlowState`'s).
pub mod flow {
    pub const EDGE: [&str; 4] = [
        "gap_ref_m",
        "aperture_m",
        "conductance_m2_per_pa_s",
        "flow_rate_m2_per_s",
    ];
    pub const DOMAIN: [&str; 5] = [
        "volume_m2",
        "capacity_m2",
        "fluid_m2",
        "pressure_pa",
        "held_pressure_pa",
    ];
    pub const SCALARS: [&str; 6] = [
        "injected_m2",
        "drained_m2",
        "boundary_in_m2_per_s",
        "boundary_out_m2_per_s",
        "injection_rate_m2_per_s",
        "borehole_volume_m2",
    ];
    pub const COUNTS: [&str; 8] = [
        "source_triangle",
        "injecting",
        "neighbor_builds_seen",
        "domain_rebuilds",
        "retriangulations",
        "solver_iterations",
        "substeps",
        "flux_stale",
    ];
    pub const FORCE: [&str; 2] = ["force_x_n_per_m", "force_y_n_per_m"];
}
