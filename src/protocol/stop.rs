//! Why a run ended: one variant per rule, with the numbers the rule compared. The text
//! (`Display`) is what `/results/stop_reason` says; `kind` is a stable name for scripts.

/// The end of a test.
#[derive(Debug, Clone, PartialEq)]
pub enum Stop {
    /// The load fell below `share` of its `peak` [Pa] with bonds broken since (platen tests).
    LoadDrop { share: f64, peak: f64 },
    /// The platen strain reached `loading.max_strain`.
    PlatenStrain { limit: f64 },
    /// Radial control: the radial strain reached `loading.max_strain`.
    RadialStrain { limit: f64 },
    /// Rock hydraulic fracturing: the borehole pressure fell below `share` of its `peak` [Pa]
    /// with cracks past it.
    Breakdown { share: f64, peak: f64 },
    /// Sand hydraulic fracturing: the borehole pressure fell below `share` of its `peak` [Pa]
    /// (the fluid found its way out).
    PressureDrop { share: f64, peak: f64 },
    /// Sand hydraulic fracturing: over `steps` the borehole pressure `moved` [Pa] less than
    /// `share` of the `closed` [Pa] a closed borehole would have gained.
    Plateau {
        moved: f64,
        steps: u64,
        share: f64,
        closed: f64,
    },
    /// Permeameter: inflow and outflow within `tolerance`.
    SteadyFlow { tolerance: f64 },
    /// `loading.max_steps` reached.
    MaxSteps { steps: u64 },
}

impl Stop {
    /// A stable name of the rule (`/results/stop_kind`).
    pub fn kind(&self) -> &'static str {
        match self {
            Stop::LoadDrop { .. } => "load_drop",
            Stop::PlatenStrain { .. } => "platen_strain",
            Stop::RadialStrain { .. } => "radial_strain",
            Stop::Breakdown { .. } => "breakdown",
            Stop::PressureDrop { .. } => "pressure_drop",
            Stop::Plateau { .. } => "plateau",
            Stop::SteadyFlow { .. } => "steady_flow",
            Stop::MaxSteps { .. } => "max_steps",
        }
    }
}

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Stop::LoadDrop { share, peak } => write!(
                f,
                "load fell below {:.0}% of its peak {peak:.4e} Pa",
                100.0 * share
            ),
            Stop::PlatenStrain { limit } => {
                write!(f, "platen strain reached loading.max_strain = {limit}")
            }
            Stop::RadialStrain { limit } => write!(
                f,
                "radial strain reached loading.max_strain = {limit} (radial control)"
            ),
            Stop::Breakdown { share, peak } => write!(
                f,
                "borehole pressure fell below {:.0}% of its peak {peak:.4e} Pa (breakdown)",
                100.0 * share
            ),
            Stop::PressureDrop { share, peak } => write!(
                f,
                "borehole pressure fell below {:.0}% of its peak {peak:.4e} Pa",
                100.0 * share
            ),
            Stop::Plateau {
                moved,
                steps,
                share,
                closed,
            } => write!(
                f,
                "borehole pressure at equilibrium: it moved {moved:.3e} Pa over the last {steps} steps, under loading.plateau_share = {share} of the {closed:.3e} Pa a closed borehole would gain"
            ),
            Stop::SteadyFlow { tolerance } => write!(
                f,
                "steady flow: inflow and outflow within loading.steady_tolerance = {tolerance:e}"
            ),
            Stop::MaxSteps { steps } => write!(f, "reached loading.max_steps = {steps}"),
        }
    }
}
