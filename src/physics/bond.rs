//! Rock bond (thesis eqs 2.1-2.14): normal, shear and rotational springs between bonded particles,
//! break criteria and the tensile/shear classification of the crack (section 2.2.2).
//!
//! The normal force is kn times the shortening of the centre distance from its bonded value, which
//! is the integral of the thesis's increments (eq 2.1) without drift; the shear force (eq 2.2, arm
//! L/2) and the moment (eq 2.3) are incremental. Dashpots: thesis eqs 2.6-2.8 for normal and shear;
//! the rotational dashpot `2 sqrt(I_ij kr)` is our addition (the thesis is silent), so that the
//! rotation mode is damped like the others (see docs/physics.md).

use crate::state::{BondState, Bonds};

/// Elastic constants used to build bonds.
#[derive(Debug, Clone, Copy)]
pub struct BondParams {
    /// Ep [Pa]
    pub young: f64,
    /// alpha = ks/kn
    pub stiffness_ratio: f64,
    /// sigma_c [Pa]
    pub tensile_strength: f64,
    /// tau_c [Pa]
    pub shear_strength: f64,
    /// Multiplier of the thesis dashpots (1 = thesis).
    pub damping: f64,
    /// Width over which the bond forces are averaged into stresses, as a fraction of the bond
    /// diameter D (1 = eqs 2.12-2.13 as written; 0.5 = the "harmonic mean of the radius" of the
    /// prose of 2.2.1). Only the break criterion and the recorded stresses use it.
    pub section: f64,
    /// Judge the break on the spring plus dashpot forces instead of the springs alone.
    pub break_on_damped: bool,
}

/// Crack mode by |tau/sigma| (criteria 1-3 of section 2.2.2); stresses compression positive.
pub fn classify(sigma: f64, tau: f64) -> CrackMode {
    if sigma < 0.0 && tau.abs() <= sigma.abs() {
        CrackMode::Tensile
    } else {
        CrackMode::Shear
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CrackMode {
    Tensile,
    Shear,
}

/// Does a bond with these stresses break? (criteria 1 and 2 of section 2.2.2)
#[inline]
pub fn breaks(sigma: f64, tau: f64, p: &BondParams) -> bool {
    (sigma < 0.0 && -sigma >= p.tensile_strength) || tau.abs() >= p.shear_strength
}

impl Bonds {
    /// Bonds between the given pairs with stiffness from beam theory (eqs 2.4-2.11).
    /// `rest` is the centre distance at bonding.
    pub fn build(
        pairs: &[[u32; 2]],
        radius: &[f64],
        mass: &[f64],
        pos: &[[f64; 2]],
        p: &BondParams,
    ) -> Bonds {
        let n = pairs.len();
        let mut b = Bonds {
            state: vec![
                BondState {
                    broken_step: -1,
                    ..Default::default()
                };
                n
            ],
            ..Default::default()
        };
        for &[i, j] in pairs {
            let (i, j) = (i as usize, j as usize);
            let (ri, rj) = (radius[i], radius[j]);
            let l = ri + rj;
            let d = 4.0 * ri * rj / (ri + rj);
            let area = d; // unit thickness
            let inertia = d * d * d / 12.0;
            let kn = p.young * area / l;
            let ks = p.stiffness_ratio * kn;
            let kr = p.young * inertia / l;
            let mij = 2.0 * mass[i] * mass[j] / (mass[i] + mass[j]);
            // Moments of inertia of the discs, combined like the masses.
            let (ii, ij) = (0.5 * mass[i] * ri * ri, 0.5 * mass[j] * rj * rj);
            let iij = 2.0 * ii * ij / (ii + ij);
            let cn = p.damping * 2.0 * (mij * kn).sqrt();
            b.i.push(i as u32);
            b.j.push(j as u32);
            b.kn.push(kn);
            b.ks.push(ks);
            b.kr.push(kr);
            b.length.push(l);
            b.diameter.push(d);
            let dx = pos[j][0] - pos[i][0];
            let dy = pos[j][1] - pos[i][1];
            b.rest.push((dx * dx + dy * dy).sqrt());
            b.cn.push(cn);
            b.cs.push(cn * (ks / kn).sqrt());
            b.cr.push(p.damping * 2.0 * (iij * kr).sqrt());
        }
        b
    }
}

/// What one bond produced this step.
pub enum BondOutcome {
    /// Force on i [N/m] (j gets the opposite) and torques on i and j [N m/m].
    Force([f64; 4]),
    /// The bond broke: stresses at breakage [Pa], released energy (eq 2.14) [J/m], contact point,
    /// unit normal.
    Broke {
        sigma: f64,
        tau: f64,
        energy: f64,
        point: [f64; 2],
        normal: [f64; 2],
    },
    Inactive,
}

/// Advance one bond by one step from the half-step velocities.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn step_bond(
    b: &Bonds,
    k: usize,
    st: &mut BondState,
    xi: [f64; 2],
    xj: [f64; 2],
    vi: [f64; 2],
    vj: [f64; 2],
    wi: f64,
    wj: f64,
    ri: f64,
    dt: f64,
    step: u64,
    p: &BondParams,
) -> BondOutcome {
    if st.broken_step >= 0 {
        return BondOutcome::Inactive;
    }
    let dx = xj[0] - xi[0];
    let dy = xj[1] - xi[1];
    let dist = (dx * dx + dy * dy).sqrt();
    let n = [dx / dist, dy / dist];
    let t = [-n[1], n[0]];
    let dv = [vj[0] - vi[0], vj[1] - vi[1]];
    let vn = dv[0] * n[0] + dv[1] * n[1];
    let half = 0.5 * b.length[k];
    let vt = dv[0] * t[0] + dv[1] * t[1] - half * (wi + wj);
    st.fn_ = b.kn[k] * (b.rest[k] - dist);
    st.fs += b.ks[k] * vt * dt;
    st.moment += b.kr[k] * (wj - wi) * dt;
    let w = b.diameter[k] * p.section;
    // The dashpot forces are formed before the check only when the criterion judges them.
    let (sigma, tau) = if p.break_on_damped {
        ((st.fn_ - b.cn[k] * vn) / w, (st.fs + b.cs[k] * vt) / w)
    } else {
        (st.fn_ / w, st.fs / w)
    };
    if breaks(sigma, tau, p) {
        st.broken_step = step as i64;
        let energy = st.fn_ * st.fn_ / (2.0 * b.kn[k]) + st.fs * st.fs / (2.0 * b.ks[k]);
        let s = ri * dist / b.length[k];
        let point = [xi[0] + n[0] * s, xi[1] + n[1] * s];
        return BondOutcome::Broke {
            sigma,
            tau,
            energy,
            point,
            normal: n,
        };
    }
    let fnt = st.fn_ - b.cn[k] * vn;
    let fst = st.fs + b.cs[k] * vt;
    let m = st.moment + b.cr[k] * (wj - wi);
    let f = [-fnt * n[0] + fst * t[0], -fnt * n[1] + fst * t[1]];
    BondOutcome::Force([f[0], f[1], half * fst + m, half * fst - m])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classification_follows_tau_over_sigma() {
        assert_eq!(classify(-10.0, 5.0), CrackMode::Tensile);
        assert_eq!(classify(-10.0, 10.0), CrackMode::Tensile);
        assert_eq!(classify(-10.0, 10.5), CrackMode::Shear);
        assert_eq!(classify(5.0, 1.0), CrackMode::Shear);
    }

    #[test]
    fn break_criteria_at_strengths() {
        let p = BondParams {
            young: 1.0,
            stiffness_ratio: 1.0,
            tensile_strength: 26e6,
            shear_strength: 235e6,
            damping: 0.0,
            section: 1.0,
            break_on_damped: false,
        };
        assert!(!breaks(-25.999e6, 0.0, &p));
        assert!(breaks(-26e6, 0.0, &p));
        assert!(!breaks(1e9, 0.0, &p)); // compression alone never breaks the normal spring
        assert!(breaks(0.0, -235e6, &p));
        assert!(!breaks(0.0, 234.9e6, &p));
    }

    /// One bond between two 1 mm discs, stretched by `gap` beyond its rest length while j moves
    /// away at `vn` [m/s]; did it break?
    fn pull(gap: f64, vn: f64, p: &BondParams) -> bool {
        let r = 1e-3;
        let pos = [[0.0, 0.0], [2.0 * r, 0.0]];
        let b = Bonds::build(&[[0, 1]], &[r, r], &[1e-2, 1e-2], &pos, p);
        let mut st = b.state[0];
        let out = step_bond(
            &b,
            0,
            &mut st,
            pos[0],
            [2.0 * r + gap, 0.0],
            [0.0; 2],
            [vn, 0.0],
            0.0,
            0.0,
            r,
            1e-9,
            1,
            p,
        );
        matches!(out, BondOutcome::Broke { .. })
    }

    #[test]
    fn the_section_and_the_dashpot_options_move_the_break() {
        let base = BondParams {
            young: 87e9,
            stiffness_ratio: 0.54,
            tensile_strength: 26e6,
            shear_strength: 235e6,
            damping: 1.0,
            section: 1.0,
            break_on_damped: false,
        };
        // kn = Ep D / L with D = 2 mm and L = 2 mm: sigma = Ep gap / L.
        let at_strength = 26e6 / 87e9 * 2e-3;
        assert!(!pull(0.6 * at_strength, 0.0, &base));
        assert!(pull(1.001 * at_strength, 0.0, &base));
        let radius = BondParams {
            section: 0.5,
            ..base
        };
        assert!(
            pull(0.6 * at_strength, 0.0, &radius),
            "half the width doubles sigma"
        );
        assert!(!pull(0.49 * at_strength, 0.0, &radius));
        // A pair parting fast: the dashpot adds tension only where it is judged.
        let damped = BondParams {
            break_on_damped: true,
            ..base
        };
        assert!(!pull(0.9 * at_strength, 5.0, &base));
        assert!(pull(0.9 * at_strength, 5.0, &damped));
        assert!(!pull(0.9 * at_strength, 0.0, &damped));
    }
}
