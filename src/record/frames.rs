//! The frame recorder's pieces: the interaction forces a frame carries.

use crate::archive::h5::FrameInteractions;
use crate::scene::Scene;

/// The bond and contact forces of the last force computation (wall contacts excluded), for
/// `/frames/interactions`; interactions carrying no force are left out.
pub(super) fn interactions(s: &Scene) -> FrameInteractions {
    let mut out = FrameInteractions::default();
    let mut push = |i: u32, j: u32, bonded: u8, f: &[f64; 4]| {
        if f[0] != 0.0 || f[1] != 0.0 {
            out.i.push(i);
            out.j.push(j);
            out.bonded.push(bonded);
            out.force.push([f[0], f[1]]);
        }
    };
    if let Some(b) = &s.bonds {
        for (k, f) in s.forces.bond_buf.iter().enumerate().take(b.len()) {
            push(b.i[k], b.j[k], 1, f);
        }
    }
    let c = &s.contacts;
    for (k, f) in s.forces.contact_buf.iter().enumerate().take(c.len()) {
        push(c.i[k], c.j[k], 0, f);
    }
    out
}
