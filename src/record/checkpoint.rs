//! The checkpoint recorder: the whole state a resume continues from, and its restoring.

use super::{Log, RecordError};
use crate::archive::checkpoint::{Checkpoint, RunScalars};
use crate::physics::{Event, EventKind};
use crate::scene::Scene;
use crate::state::ContactHistory;

fn hist_row(h: &ContactHistory) -> [f64; 7] {
    [
        h.fn_,
        h.fs,
        h.kn,
        h.slip_energy,
        h.slip_x,
        h.slip_y,
        if h.cohesive { 1.0 } else { 0.0 },
    ]
}

fn hist_from(r: &[f64; 7], slip: i64) -> ContactHistory {
    ContactHistory {
        cohesive: r[6] != 0.0,
        fn_: r[0],
        fs: r[1],
        kn: r[2],
        slip_energy: r[3],
        slip_x: r[4],
        slip_y: r[5],
        slip_start: slip,
    }
}

fn event_row(e: &Event) -> [f64; 10] {
    [
        e.step as f64,
        e.kind as u8 as f64,
        e.x,
        e.y,
        e.energy,
        e.i as f64,
        e.j.map_or(-1.0, |j| j as f64),
        e.sigma,
        e.tau,
        e.angle,
    ]
}

fn event_from(r: &[f64; 10]) -> Event {
    let kind = match r[1] as u8 {
        0 => EventKind::Tensile,
        1 => EventKind::Shear,
        _ => EventKind::Slip,
    };
    Event {
        step: r[0] as u64,
        kind,
        x: r[2],
        y: r[3],
        energy: r[4],
        i: r[5] as u32,
        j: if r[6] < 0.0 { None } else { Some(r[6] as u32) },
        sigma: r[7],
        tau: r[8],
        angle: r[9],
    }
}

/// The run's state for a resume; `key` names the settings it continues.
pub(super) fn capture(
    s: &Scene,
    log: &Log,
    ncols: usize,
    frame_steps: &[u64],
    key: &str,
) -> Checkpoint {
    let p = &s.particles;
    let (bond_f, bond_broken) = match &s.bonds {
        Some(b) => (
            b.state
                .iter()
                .map(|st| [st.fn_, st.fs, st.moment])
                .collect(),
            b.state.iter().map(|st| st.broken_step).collect(),
        ),
        None => (Vec::new(), Vec::new()),
    };
    let (ref_pos, ref_wall) = s.neighbors.reference();
    let mut series = Vec::with_capacity(log.rows.len() * (ncols + 1));
    for (st, r) in log.steps.iter().zip(&log.rows) {
        series.push(*st as f64);
        series.extend_from_slice(r);
    }
    Checkpoint {
        step: s.step,
        dt: s.dt,
        pos: p.pos.clone(),
        vel: p.vel.clone(),
        rot: p.rot.clone(),
        omega: p.omega.clone(),
        bond_f,
        bond_broken,
        contact_ij: s
            .contacts
            .i
            .iter()
            .zip(&s.contacts.j)
            .map(|(&i, &j)| [i, j])
            .collect(),
        contact_h: s.contacts.hist.iter().map(hist_row).collect(),
        contact_slip: s.contacts.hist.iter().map(|h| h.slip_start).collect(),
        wall_point: s.walls.list.iter().map(|w| w.point).collect(),
        wall_work: s.walls.list.iter().map(|w| w.work).collect(),
        wall_cand: s.walls.list.iter().map(|w| w.cand.clone()).collect(),
        wall_h: s
            .walls
            .list
            .iter()
            .map(|w| w.hist.iter().map(hist_row).collect())
            .collect(),
        wall_slip: s
            .walls
            .list
            .iter()
            .map(|w| w.hist.iter().map(|h| h.slip_start).collect())
            .collect(),
        ref_pos: ref_pos.to_vec(),
        ref_wall: ref_wall.to_vec(),
        neighbor_builds: s.neighbors.builds,
        run: RunScalars {
            energy_initial: s.energy.initial,
            wall_work: s.energy.wall_work,
            grip_work: s.protocol.grip_work,
            peak_stress: s.protocol.peak,
            peak_step: s.protocol.peak_step as f64,
            time: s.time,
            cracks_at_peak: s.protocol.cracks_at_peak as f64,
            fluid_work: s.energy.fluid_work,
            max_kinetic_share: log.max_kinetic_share,
            cracks_tensile: s.cracks_tensile as f64,
            cracks_shear: s.cracks_shear as f64,
            slips: s.slips as f64,
        },
        series,
        series_cols: ncols + 1,
        events: log.events.iter().map(event_row).collect(),
        frames: frame_steps.len() as u64,
        frame_steps: frame_steps.to_vec(),
        protocol: s.protocol.capture(&s.walls),
        flow: s.flow.as_ref().map(|f| f.capture()),
        resume_key: key.to_string(),
    }
}

pub(super) fn restore(
    s: &mut Scene,
    cp: &Checkpoint,
    log: &mut Log,
    ncols: usize,
) -> Result<(), RecordError> {
    let n = s.particles.len();
    if cp.pos.len() != n || cp.series_cols != ncols + 1 || cp.wall_point.len() != s.walls.list.len()
    {
        return Err(RecordError::Resume(format!(
            "checkpoint has {} particles, {} series columns and {} walls; the scene has {n}, {} and {}",
            cp.pos.len(),
            cp.series_cols,
            cp.wall_point.len(),
            ncols + 1,
            s.walls.list.len()
        )));
    }
    if cp.dt.to_bits() != s.dt.to_bits() {
        return Err(RecordError::Resume(format!(
            "checkpoint time step {:e} s differs from the scene's {:e} s",
            cp.dt, s.dt
        )));
    }
    let p = &mut s.particles;
    p.pos.clone_from(&cp.pos);
    p.vel.clone_from(&cp.vel);
    p.rot.clone_from(&cp.rot);
    p.omega.clone_from(&cp.omega);
    if let Some(b) = &mut s.bonds {
        for (k, st) in b.state.iter_mut().enumerate() {
            st.fn_ = cp.bond_f[k][0];
            st.fs = cp.bond_f[k][1];
            st.moment = cp.bond_f[k][2];
            st.broken_step = cp.bond_broken[k];
        }
    }
    s.contacts.i = cp.contact_ij.iter().map(|p| p[0]).collect();
    s.contacts.j = cp.contact_ij.iter().map(|p| p[1]).collect();
    s.contacts.bond = cp
        .contact_ij
        .iter()
        .map(|p| s.neighbors.bond_of(p[0], p[1]))
        .collect();
    s.contacts.hist = cp
        .contact_h
        .iter()
        .zip(&cp.contact_slip)
        .map(|(h, &sl)| hist_from(h, sl))
        .collect();
    for (w, wall) in s.walls.list.iter_mut().enumerate() {
        wall.point = cp.wall_point[w];
        wall.work = cp.wall_work[w];
        wall.cand.clone_from(&cp.wall_cand[w]);
        wall.hist = cp.wall_h[w]
            .iter()
            .zip(&cp.wall_slip[w])
            .map(|(h, &sl)| hist_from(h, sl))
            .collect();
    }
    s.neighbors
        .set_reference(&cp.ref_pos, &cp.ref_wall, cp.neighbor_builds);
    s.forces.set_contacts(n, &s.contacts, s.bonds.as_ref());
    let r = &cp.run;
    s.energy.initial = r.energy_initial;
    s.energy.wall_work = r.wall_work;
    s.energy.fluid_work = r.fluid_work;
    s.protocol.grip_work = r.grip_work;
    s.protocol.peak = r.peak_stress;
    s.protocol.peak_step = r.peak_step as u64;
    s.protocol.cracks_at_peak = r.cracks_at_peak as u64;
    s.step = cp.step;
    s.time = r.time;
    s.cracks_tensile = r.cracks_tensile as u64;
    s.cracks_shear = r.cracks_shear as u64;
    s.slips = r.slips as u64;
    log.max_kinetic_share = r.max_kinetic_share;
    for row in cp.series.chunks_exact(cp.series_cols) {
        log.steps.push(row[0] as u64);
        log.rows.push(row[1..].to_vec());
    }
    log.events = cp.events.iter().map(event_from).collect();
    s.protocol
        .restore(&cp.protocol, &mut s.walls)
        .map_err(|e| RecordError::Resume(format!("checkpoint: {e}")))?;
    if let Some(f) = &mut s.flow {
        let Some(st) = &cp.flow else {
            return Err(RecordError::Resume(
                "the checkpoint holds no fluid state for this fluid scene".into(),
            ));
        };
        f.restore(st, &s.particles, s.bonds.as_ref(), &s.contacts)
            .map_err(|e| RecordError::Resume(format!("checkpoint: {e}")))?;
    }
    Ok(())
}
