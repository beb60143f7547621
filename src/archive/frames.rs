//! Plain data of the frames the archive records beside the particles: the pore network's state.
//! The simulation fills it (`flow::Flow::frame`); `h5` appends it to `/flow`.

/// One recorded state of the network, particle ids in place of storage indices.
#[derive(Debug, Clone, Default)]
pub struct FlowFrame {
    pub pressure: Vec<f64>,
    pub saturation: Vec<f64>,
    pub volume: Vec<f64>,
    /// Mean centre of each domain's bounding particles [m].
    pub centroid: Vec<[f64; 2]>,
    /// Number of bounding particles of each domain, then the particles themselves.
    pub vertex_count: Vec<u32>,
    pub vertices: Vec<u32>,
    pub channel_i: Vec<u32>,
    pub channel_j: Vec<u32>,
    pub aperture: Vec<f64>,
    pub flow_rate: Vec<f64>,
}
