//! The network as one frame of `run.h5` stores it.

use super::*;

impl Flow {
    /// The network as recorded in a frame.
    pub fn frame(&self, p: &Particles) -> FlowFrame {
        let n = self.domains();
        let mut fr = FlowFrame {
            pressure: self.dom.pressure.clone(),
            volume: self.dom.volume.clone(),
            saturation: (0..n)
                .map(|d| {
                    if !self.dom.held[d].is_nan() {
                        1.0
                    } else if self.dom.capacity[d] > 0.0 {
                        self.dom.fluid[d] / self.dom.capacity[d]
                    } else {
                        1.0
                    }
                })
                .collect(),
            ..FlowFrame::default()
        };
        // (id, storage index) of each domain's bounding particles, in id order.
        let mut verts: Vec<(u32, u32)> = Vec::new();
        for d in 0..n {
            verts.clear();
            for &t in &self.dom.dom_tri
                [self.dom.dom_offset[d] as usize..self.dom.dom_offset[d + 1] as usize]
            {
                verts.extend(
                    self.topo.tri[t as usize]
                        .iter()
                        .map(|&q| (p.id[q as usize].0, q)),
                );
            }
            verts.sort_unstable();
            verts.dedup();
            let mut c = [0.0; 2];
            for &(_, q) in &verts {
                c[0] += p.pos[q as usize][0];
                c[1] += p.pos[q as usize][1];
            }
            let m = verts.len().max(1) as f64;
            fr.centroid.push([c[0] / m, c[1] / m]);
            fr.vertex_count.push(verts.len() as u32);
            fr.vertices.extend(verts.iter().map(|v| v.0));
        }
        for e in 0..self.topo.edge.len() {
            if self.edges.channel[e] {
                let [i, j] = self.topo.edge[e];
                fr.channel_i.push(p.id[i as usize].0);
                fr.channel_j.push(p.id[j as usize].0);
                fr.aperture.push(self.edges.aperture[e]);
                fr.flow_rate.push(self.edges.flow_rate[e]);
            }
        }
        fr
    }
}
