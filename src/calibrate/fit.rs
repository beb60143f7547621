//! The fitting method: a quasi-Newton step in coordinates where what is known about the model is
//! exact. With z = (ln Ep, ln alpha, s = (ln sigma_c + ln tau_c)/2, d = ln(tau_c/sigma_c), ln w0)
//! and measured y = (ln E, nu, ln UCS, ln T, ln k):
//! - ln E moves one for one with ln Ep and not at all with the strengths (E scales exactly with Ep);
//! - nu depends on alpha (and the packing), not on Ep or s;
//! - the strengths move one for one with s and not with Ep: all bond strengths scaled together
//!   scale the quasi-static response (the bonds break at proportionally larger displacements,
//!   where every contact force is proportionally larger), so E and nu, read at half the peak,
//!   do not move with s either;
//! - ln k moves three for one with ln w0 (the cubic law at fixed geometry).
//!
//! These entries of the Jacobian are fixed; the others (E and the strengths against alpha, the
//! strengths against d, nu against alpha, and E and nu against d, through bonds that crack
//! before half the peak) start from priors (nu from the triangular lattice's (1 - alpha)/(3 +
//! alpha)) and are learnt from the trials by a weighted least-squares fit around the best trial,
//! ridged towards the priors (robust to the scatter of a cracking specimen, unlike a secant
//! update). Each step solves the linearised problem from the best trial in least squares,
//! weighted by the tolerances, within a trust region that grows after a better trial and shrinks
//! after a worse one, and inside the bounds.
//! `next` is a pure function of the trials so far: replaying them gives the same step, which is
//! how an interrupted calibration resumes.

use crate::config::calibrate::{FreeSpec, TargetSpec, Tolerance};
use crate::config::{Param, Target};
use crate::sweep::format_value;

/// What a calibration fits.
#[derive(Debug, Clone)]
pub struct Problem {
    pub targets: Vec<TargetSpec>,
    pub free: Vec<FreeSpec>,
    /// Start value of each free parameter, in `free` order [SI].
    pub start: Vec<f64>,
    /// Sand: Hertz contacts, so E follows Ep only nearly one for one (learnt, not fixed).
    pub granular: bool,
}

/// One trial: its parameters (in `free` order) and the measured macro-properties (in `targets`
/// order, NaN where the trial measured nothing).
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    pub params: Vec<f64>,
    pub measured: Vec<f64>,
}

/// What to do after the trials so far.
#[derive(Debug, Clone, PartialEq)]
pub enum Next {
    /// Run a trial with these parameters.
    Try(Vec<f64>),
    /// The latest trial meets every tolerance.
    Converged,
    /// The free parameters cannot reach a target (pinned at a bound) or the fit stopped moving.
    Unreachable(String),
    /// A trial measured nothing for a target.
    Failed(String),
}

/// Largest change of a learnt coordinate per trial (a factor of 3), and the smallest trust radius.
const MAX_STEP: f64 = 1.0986;
const MIN_STEP: f64 = 0.01;
/// A typical step of a trial [ln units], the scale of the priors' weight.
const TYPICAL_STEP: f64 = 0.3;
/// Trials in a row that do not beat the best one before the fit gives up: the targets are then
/// beyond these parameters (a saturating property) or within the trials' scatter.
const STALL: usize = 4;

/// Coordinates of the solve.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Coord {
    LnParam(Param),
    /// (ln sigma_c + ln tau_c) / 2.
    StrengthScale,
    /// ln(tau_c / sigma_c).
    StrengthRatio,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Entry {
    Fixed(f64),
    Learnt(f64),
}

impl Entry {
    fn value(self) -> f64 {
        match self {
            Entry::Fixed(v) | Entry::Learnt(v) => v,
        }
    }
}

struct Model {
    coords: Vec<Coord>,
    /// rows: targets; columns: coords.
    jac: Vec<Vec<Entry>>,
}

fn idx(free: &[FreeSpec], p: Param) -> Option<usize> {
    free.iter().position(|f| f.param == p)
}

/// Both strengths free and two strength targets: their scale and ratio are the coordinates.
fn joint_strengths(pr: &Problem) -> bool {
    let n = pr.targets.iter().filter(|t| is_strength(t.target)).count();
    idx(&pr.free, Param::TensileStrength).is_some()
        && idx(&pr.free, Param::ShearStrength).is_some()
        && n == 2
}

fn is_strength(t: Target) -> bool {
    matches!(
        t,
        Target::Ucs | Target::BrazilianStrength | Target::TensileStrength
    )
}

fn coords(pr: &Problem) -> Vec<Coord> {
    let joint = joint_strengths(pr);
    let both_free = idx(&pr.free, Param::TensileStrength).is_some()
        && idx(&pr.free, Param::ShearStrength).is_some();
    let mut c = Vec::new();
    for f in &pr.free {
        match f.param {
            Param::TensileStrength | Param::ShearStrength if both_free => {}
            p => c.push(Coord::LnParam(p)),
        }
    }
    if both_free {
        c.push(Coord::StrengthScale);
        if joint {
            c.push(Coord::StrengthRatio);
        }
    }
    c
}

/// The measured value in solve units: ln for relative targets, as is for nu.
fn y_of(t: &TargetSpec, v: f64) -> f64 {
    match t.target.tolerance_kind() {
        Tolerance::Relative => v.ln(),
        Tolerance::Absolute => v,
    }
}

/// Tolerance in solve units.
fn y_tol(t: &TargetSpec) -> f64 {
    match t.target.tolerance_kind() {
        Tolerance::Relative => (1.0 + t.tolerance).ln(),
        Tolerance::Absolute => t.tolerance,
    }
}

/// nu of a triangular lattice of normal and shear springs, (1 - alpha) / (3 + alpha), and its
/// slope against ln alpha: the prior for nu(alpha).
fn lattice_nu_slope(alpha: f64) -> f64 {
    -4.0 * alpha / (3.0 + alpha).powi(2)
}

/// Slope of the friction angle against ln mu at the start [rad]: a 2D assembly of discs
/// saturates near 25-30 deg however rough its grains (rolling takes over), so the prior is small.
const FRICTION_ANGLE_SLOPE: f64 = 0.07;

fn prior(pr: &Problem, coords: &[Coord], z0: &[f64]) -> Vec<Vec<Entry>> {
    let alpha0 = coords
        .iter()
        .position(|c| *c == Coord::LnParam(Param::StiffnessRatio))
        .map_or(0.5, |k| z0[k].exp());
    let single_strength = |t: Target, p: Param| -> f64 {
        // Only one strength free: how much of the target it carries (a guess, then learnt).
        match (t, p) {
            (Target::Ucs, Param::ShearStrength) => 0.6,
            (Target::Ucs, _) => 0.4,
            (_, Param::TensileStrength) => 0.9,
            _ => 0.1,
        }
    };
    pr.targets
        .iter()
        .map(|t| {
            coords
                .iter()
                .map(|c| match (t.target, *c) {
                    // Linear bonds: E scales exactly with Ep. Hertz contacts: nearly (2D Hertz
                    // is linear in 1/Ep up to a logarithm), so the slope is learnt from 1.
                    (Target::YoungModulus, Coord::LnParam(Param::YoungModulus)) => {
                        if pr.granular {
                            Entry::Learnt(1.0)
                        } else {
                            Entry::Fixed(1.0)
                        }
                    }
                    (Target::FrictionAngle, Coord::LnParam(Param::Friction)) => {
                        Entry::Learnt(FRICTION_ANGLE_SLOPE)
                    }
                    // Cohesion (absolute, in Pa): assumed to grow with what binds and
                    // interlocks the grains, in proportion to the target.
                    (Target::Cohesion, Coord::LnParam(Param::Friction)) => {
                        Entry::Learnt(0.3 * t.value)
                    }
                    (
                        Target::Cohesion,
                        Coord::LnParam(
                            Param::BondMaxStress | Param::TensileStrength | Param::ShearStrength,
                        )
                        | Coord::StrengthScale,
                    ) => Entry::Learnt(0.5 * t.value),
                    // The peak of a granular assembly is a matter of forces, not stiffness,
                    // except through the overlaps: learnt from 0.
                    (Target::FrictionAngle | Target::Cohesion, _) => Entry::Learnt(0.0),
                    (Target::YoungModulus, Coord::LnParam(Param::Friction)) => Entry::Learnt(0.1),
                    (Target::PoissonRatio, Coord::LnParam(Param::Friction)) => Entry::Learnt(0.0),
                    (s, Coord::LnParam(Param::Friction | Param::BondMaxStress))
                        if is_strength(s) =>
                    {
                        Entry::Learnt(0.1)
                    }
                    (Target::YoungModulus, Coord::LnParam(Param::StiffnessRatio)) => {
                        Entry::Learnt(0.2)
                    }
                    (Target::PoissonRatio, Coord::LnParam(Param::StiffnessRatio)) => {
                        Entry::Learnt(lattice_nu_slope(alpha0))
                    }
                    // Bonds that crack before half the peak soften the secant: learnt, from 0.
                    (Target::YoungModulus | Target::PoissonRatio, Coord::StrengthRatio) => {
                        Entry::Learnt(0.0)
                    }
                    (Target::Permeability, Coord::LnParam(Param::InitialAperture)) => {
                        Entry::Fixed(3.0)
                    }
                    (s, Coord::StrengthScale) if is_strength(s) => Entry::Fixed(1.0),
                    (Target::Ucs, Coord::StrengthRatio) => Entry::Learnt(0.5),
                    (s, Coord::StrengthRatio) if is_strength(s) => Entry::Learnt(-0.4),
                    (s, Coord::LnParam(p @ (Param::TensileStrength | Param::ShearStrength)))
                        if is_strength(s) =>
                    {
                        Entry::Learnt(single_strength(s, p))
                    }
                    (s, Coord::LnParam(Param::StiffnessRatio)) if is_strength(s) => {
                        Entry::Learnt(0.0)
                    }
                    _ => Entry::Fixed(0.0),
                })
                .collect()
        })
        .collect()
}

/// Parameters -> coordinates.
fn to_z(pr: &Problem, coords: &[Coord], params: &[f64]) -> Vec<f64> {
    let ln = |p: Param| idx(&pr.free, p).map_or(0.0, |k| params[k].ln());
    coords
        .iter()
        .map(|c| match *c {
            Coord::LnParam(p) => ln(p),
            Coord::StrengthScale => 0.5 * (ln(Param::TensileStrength) + ln(Param::ShearStrength)),
            Coord::StrengthRatio => ln(Param::ShearStrength) - ln(Param::TensileStrength),
        })
        .collect()
}

/// Coordinates -> parameters; `base` supplies a strength ratio the coordinates do not hold.
fn to_params(pr: &Problem, coords: &[Coord], z: &[f64], base: &[f64]) -> Vec<f64> {
    let mut out = base.to_vec();
    let get = |c: Coord| coords.iter().position(|x| *x == c).map(|k| z[k]);
    for (k, c) in coords.iter().enumerate() {
        if let Coord::LnParam(p) = *c {
            if let Some(i) = idx(&pr.free, p) {
                out[i] = z[k].exp();
            }
        }
    }
    if let Some(s) = get(Coord::StrengthScale) {
        let (it, is) = (
            idx(&pr.free, Param::TensileStrength).expect("joint strengths"),
            idx(&pr.free, Param::ShearStrength).expect("joint strengths"),
        );
        let d = get(Coord::StrengthRatio).unwrap_or_else(|| base[is].ln() - base[it].ln());
        out[it] = (s - 0.5 * d).exp();
        out[is] = (s + 0.5 * d).exp();
    }
    out
}

impl Model {
    /// The local linear model around trial `base`: the fixed entries as they are, the learnt ones
    /// (and an intercept) by weighted least squares over every trial, ridged towards the prior so
    /// that a direction no trial has explored keeps its prior slope. Trials far from the base count
    /// less (weight exp(-|dz|^2), |dz| in units of ln), so the model stays local; misfits count in
    /// units of each target's tolerance, so a few trials outweigh the prior.
    fn build(pr: &Problem, history: &[Point], base: usize) -> Model {
        let coords = coords(pr);
        let z0 = to_z(pr, &coords, &pr.start);
        let mut jac = prior(pr, &coords, &z0);
        let zs: Vec<Vec<f64>> = history
            .iter()
            .map(|p| to_z(pr, &coords, &p.params))
            .collect();
        let zb = &zs[base];
        for (i, t) in pr.targets.iter().enumerate() {
            let learnt: Vec<usize> = (0..coords.len())
                .filter(|&j| matches!(jac[i][j], Entry::Learnt(_)))
                .collect();
            if learnt.is_empty() {
                continue;
            }
            // Unknowns: intercept, then the learnt slopes (as deviations from the prior).
            let n = learnt.len() + 1;
            let mut m = vec![vec![0.0; n]; n];
            let mut rhs = vec![0.0; n];
            let tol = y_tol(t);
            for (k, p) in history.iter().enumerate() {
                let y = y_of(t, p.measured[i]);
                if !y.is_finite() {
                    continue;
                }
                let dz: Vec<f64> = zs[k].iter().zip(zb).map(|(a, b)| a - b).collect();
                let w = (-dz.iter().map(|d| d * d).sum::<f64>()).exp();
                // Residual after the fixed entries and the prior slopes.
                let known: f64 = jac[i].iter().zip(&dz).map(|(e, d)| e.value() * d).sum();
                let r = (y - known) / tol;
                let mut row = vec![1.0; n];
                for (c, &j) in learnt.iter().enumerate() {
                    row[c + 1] = dz[j] / tol;
                }
                for a in 0..n {
                    for b in 0..n {
                        m[a][b] += w * row[a] * row[b];
                    }
                    rhs[a] += w * row[a] * r;
                }
            }
            // The prior is worth one trial: a slope off by tol / TYPICAL_STEP costs as much as a
            // trial a typical step away that misses by one tolerance.
            for (c, _) in learnt.iter().enumerate() {
                m[c + 1][c + 1] += (TYPICAL_STEP / tol).powi(2);
            }
            let dev = solve_square(m, rhs);
            for (c, &j) in learnt.iter().enumerate() {
                if let Entry::Learnt(v) = &mut jac[i][j] {
                    *v += dev[c + 1];
                }
            }
        }
        Model { coords, jac }
    }
}

/// Radius of the trust region after the trials so far [ln units]: it starts at ln 2, grows by
/// half after a trial that beats every one before it and halves after one that does not.
fn trust_radius(pr: &Problem, history: &[Point]) -> f64 {
    let mut r = 2f64.ln();
    let mut best = f64::INFINITY;
    let mut best_params: &[f64] = &[];
    for (k, p) in history.iter().enumerate() {
        let s = score(pr, &p.measured);
        if k > 0 {
            r = if s < best {
                (1.5 * r).min(MAX_STEP)
            } else {
                // Half the step that failed, not just half the radius: a step shorter than
                // the radius would otherwise be tried again and again.
                let step = p
                    .params
                    .iter()
                    .zip(best_params)
                    .fold(0.0f64, |m, (a, b)| m.max((a / b).ln().abs()));
                (0.5 * r.min(step)).max(MIN_STEP)
            };
        }
        if s < best {
            best = s;
            best_params = &p.params;
        }
    }
    r
}

/// Solve a small dense square system by Gaussian elimination with partial pivoting.
fn solve_square(mut m: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))
            .unwrap_or(c);
        m.swap(c, p);
        b.swap(c, p);
        let d = m[c][c];
        if d.abs() < 1e-300 {
            continue;
        }
        let pivot = m[c].clone();
        for (i, row) in m.iter_mut().enumerate() {
            if i != c {
                let f = row[c] / d;
                if f != 0.0 {
                    for (x, p) in row.iter_mut().zip(&pivot).skip(c) {
                        *x -= f * p;
                    }
                    b[i] -= f * b[c];
                }
            }
        }
    }
    (0..n)
        .map(|j| {
            if m[j][j].abs() < 1e-300 {
                0.0
            } else {
                b[j] / m[j][j]
            }
        })
        .collect()
}

/// Signed error of each target (fraction, or absolute for nu); NaN where nothing was measured.
pub fn errors(pr: &Problem, measured: &[f64]) -> Vec<f64> {
    pr.targets
        .iter()
        .zip(measured)
        .map(|(t, m)| t.target.error(*m, t.value))
        .collect()
}

/// Worst error in units of its tolerance (at most 1 means every target is met); infinite when a
/// target was not measured.
pub fn score(pr: &Problem, measured: &[f64]) -> f64 {
    pr.targets
        .iter()
        .zip(errors(pr, measured))
        .map(|(t, e)| {
            if e.is_finite() {
                e.abs() / t.tolerance
            } else {
                f64::INFINITY
            }
        })
        .fold(0.0, f64::max)
}

/// Least squares with a small ridge: minimise |A x - b|^2 + lambda |x|^2.
fn solve(a: &[Vec<f64>], b: &[f64], lambda: f64) -> Vec<f64> {
    let n = a.first().map_or(0, Vec::len);
    let mut m = vec![vec![0.0; n]; n];
    let mut rhs = vec![0.0; n];
    for (row, bi) in a.iter().zip(b) {
        for j in 0..n {
            for k in 0..n {
                m[j][k] += row[j] * row[k];
            }
            rhs[j] += row[j] * bi;
        }
    }
    for (j, r) in m.iter_mut().enumerate() {
        r[j] += lambda;
    }
    solve_square(m, rhs)
}

/// The next step after `history` (at least one trial, the first at `start`).
pub fn next(pr: &Problem, history: &[Point]) -> Next {
    let Some(last) = history.last() else {
        return Next::Try(pr.start.clone());
    };
    for (t, m) in pr.targets.iter().zip(&last.measured) {
        if !m.is_finite() || (t.target.tolerance_kind() == Tolerance::Relative && *m <= 0.0) {
            return Next::Failed(format!(
                "trial {} measured no {} (see its runs' stop reasons)",
                history.len(),
                t.target.key()
            ));
        }
    }
    if score(pr, &last.measured) <= 1.0 {
        return Next::Converged;
    }
    // Step from the best trial so far, within the trust region the trials have earned.
    let base = best(pr, history).unwrap_or(history.len() - 1);
    if history.len() - 1 - base >= STALL {
        return Next::Unreachable(format!(
            "{}; none of the last {STALL} trials improved on trial {} (the targets may be beyond \
             what these free parameters give, or within the scatter of the trials: more seeds \
             or a larger specimen scatter less)",
            missed(pr, history),
            base + 1
        ));
    }
    let last = &history[base];
    let model = Model::build(pr, history, base);
    let radius = trust_radius(pr, history);
    let coords = &model.coords;
    let z = to_z(pr, coords, &last.params);
    // Rows weighted by their tolerance, so that each target counts in units of its tolerance.
    let a: Vec<Vec<f64>> = pr
        .targets
        .iter()
        .zip(&model.jac)
        .map(|(t, row)| row.iter().map(|e| e.value() / y_tol(t)).collect())
        .collect();
    let b: Vec<f64> = pr
        .targets
        .iter()
        .zip(&last.measured)
        .map(|(t, m)| (y_of(t, t.value) - y_of(t, *m)) / y_tol(t))
        .collect();
    // Active set: a coordinate whose parameter sits at a bound and is pushed past it is held
    // there, and the others are solved for again without it.
    let mut held = vec![false; coords.len()];
    let mut pinned: Vec<String> = Vec::new();
    let params = loop {
        let cols: Vec<usize> = (0..coords.len()).filter(|j| !held[*j]).collect();
        let sub: Vec<Vec<f64>> = a
            .iter()
            .map(|row| cols.iter().map(|&j| row[j]).collect())
            .collect();
        let step = solve(&sub, &b, 1e-6);
        let mut dz = vec![0.0; coords.len()];
        for (&j, d) in cols.iter().zip(step) {
            dz[j] = d;
        }
        limit_step(&model, &mut dz, radius, history.len() - 1 > base);
        let wanted: Vec<f64> = z.iter().zip(&dz).map(|(a, b)| a + b).collect();
        let raw = to_params(pr, coords, &wanted, &last.params);
        let mut params = raw.clone();
        let mut newly = false;
        for (k, f) in pr.free.iter().enumerate() {
            let at = |b: f64, v: f64| (v - b).abs() <= 1e-9 * b.abs();
            let side = if raw[k] < f.lo {
                Some(("lower", f.lo))
            } else if raw[k] > f.hi {
                Some(("upper", f.hi))
            } else {
                None
            };
            let Some((name, bound)) = side else { continue };
            params[k] = bound;
            if at(bound, last.params[k]) {
                if let Some(j) = hold_for(coords, f.param, &held) {
                    held[j] = true;
                    newly = true;
                    let units = match f.param.units() {
                        "1" => String::new(),
                        u => format!(" {u}"),
                    };
                    let what = format!(
                        "{} at its {name} bound {}{units}",
                        f.param.key(),
                        format_value(bound),
                    );
                    // The target this coordinate moves cannot be met if it still misses.
                    let missing: Vec<usize> = (0..pr.targets.len())
                        .filter(|&i| moved_by(coords[j], pr.targets[i].target))
                        .filter(|&i| {
                            let t = &pr.targets[i];
                            t.target.error(last.measured[i], t.value).abs() > t.tolerance
                        })
                        .collect();
                    if !missing.is_empty() {
                        return Next::Unreachable(format!(
                            "{}: the parameter that moves {} is pinned: {what}",
                            missed_of(pr, history, &missing),
                            if missing.len() == 1 { "it" } else { "them" }
                        ));
                    }
                    pinned.push(what);
                }
            }
        }
        if !newly {
            break params;
        }
    };
    pinned.dedup();
    let moved = params
        .iter()
        .zip(&last.params)
        .fold(0.0f64, |m, (a, b)| m.max((a / b).ln().abs()));
    if !pinned.is_empty() && moved < 1e-4 {
        return Next::Unreachable(format!(
            "{}; the parameters that would move them are pinned: {}",
            missed(pr, history),
            pinned.join(", ")
        ));
    }
    if moved < 1e-4 {
        return Next::Unreachable(format!(
            "{}; the fit no longer moves the parameters (the targets may be beyond what \
             these free parameters give, or within the scatter of the seeds)",
            missed(pr, history)
        ));
    }
    Next::Try(params)
}

/// Scale the coordinates with learnt entries so that none moves more than `radius`; the known
/// scalings are exact and are not held back, unless a step from this base has failed already
/// (`all`): then the model does not behave as they say (a loading too fast for the statics,
/// scatter), and the step they give would only be tried again.
fn limit_step(model: &Model, dz: &mut [f64], radius: f64, all: bool) {
    let learnt: Vec<bool> = (0..dz.len())
        .map(|j| {
            all || model
                .jac
                .iter()
                .any(|row| matches!(row[j], Entry::Learnt(_)))
        })
        .collect();
    let big = dz
        .iter()
        .zip(&learnt)
        .filter(|(_, l)| **l)
        .fold(0.0f64, |m, (d, _)| m.max(d.abs()));
    if big > radius {
        for (d, l) in dz.iter_mut().zip(&learnt) {
            if *l {
                *d *= radius / big;
            }
        }
    }
}

/// The coordinate to hold when parameter `p` is pinned (for the strengths: their ratio first,
/// then their scale), if one is still free.
fn hold_for(coords: &[Coord], p: Param, held: &[bool]) -> Option<usize> {
    let find = |c: Coord| coords.iter().position(|x| *x == c).filter(|j| !held[*j]);
    find(Coord::LnParam(p)).or_else(|| match p {
        Param::TensileStrength | Param::ShearStrength => {
            find(Coord::StrengthRatio).or_else(|| find(Coord::StrengthScale))
        }
        _ => None,
    })
}

/// A value in the units people quote: GPa, MPa, mD, um; plain for ratios.
pub fn shown(units: &str, v: f64) -> String {
    if !v.is_finite() {
        return "none".into();
    }
    match units {
        "Pa" if v.abs() >= 1e9 => format!("{:.4} GPa", v / 1e9),
        "Pa" => format!("{:.4} MPa", v / 1e6),
        "m2" => format!("{:.4} mD", v / 9.869_233e-16),
        "m" => format!("{:.4} um", v * 1e6),
        "rad" => format!("{:.2} deg", v.to_degrees()),
        _ => format!("{v:.4}"),
    }
}

/// Whether a coordinate is the lever of a target (the pairing of the known scalings).
fn moved_by(c: Coord, t: Target) -> bool {
    match c {
        Coord::LnParam(Param::YoungModulus) => t == Target::YoungModulus,
        Coord::LnParam(Param::StiffnessRatio) => t == Target::PoissonRatio,
        Coord::LnParam(Param::InitialAperture) => t == Target::Permeability,
        Coord::LnParam(Param::Friction) => {
            matches!(t, Target::FrictionAngle | Target::Cohesion) || is_strength(t)
        }
        Coord::LnParam(Param::BondMaxStress) => t == Target::Cohesion,
        Coord::LnParam(_) | Coord::StrengthScale | Coord::StrengthRatio => {
            is_strength(t) || t == Target::Cohesion
        }
    }
}

/// The targets outside tolerance with the best value reached for each.
pub fn missed(pr: &Problem, history: &[Point]) -> String {
    let all: Vec<usize> = (0..pr.targets.len()).collect();
    missed_of(pr, history, &all)
}

/// As [`missed`], for the targets `which`.
fn missed_of(pr: &Problem, history: &[Point], which: &[usize]) -> String {
    let best = best(pr, history).map(|k| &history[k]);
    let mut out = Vec::new();
    for (i, t) in pr.targets.iter().enumerate() {
        if !which.contains(&i) {
            continue;
        }
        let closest = history
            .iter()
            .map(|p| p.measured[i])
            .filter(|v| v.is_finite())
            .min_by(|a, b| {
                t.target
                    .error(*a, t.value)
                    .abs()
                    .total_cmp(&t.target.error(*b, t.value).abs())
            });
        let in_best = best.map(|p| p.measured[i]);
        if in_best.is_some_and(|v| t.target.error(v, t.value).abs() <= t.tolerance) {
            continue;
        }
        out.push(format!(
            "target {} {} not reached (closest {})",
            t.target.key(),
            shown(t.target.units(), t.value),
            shown(t.target.units(), closest.unwrap_or(f64::NAN)),
        ));
    }
    if out.is_empty() {
        "every target within tolerance in some trial, but not all in one".into()
    } else {
        out.join("; ")
    }
}

/// The trial with the smallest score (the first of equals).
pub fn best(pr: &Problem, history: &[Point]) -> Option<usize> {
    history
        .iter()
        .enumerate()
        .min_by(|a, b| score(pr, &a.1.measured).total_cmp(&score(pr, &b.1.measured)))
        .map(|(k, _)| k)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(target: Target, value: f64, tolerance: f64) -> TargetSpec {
        TargetSpec {
            target,
            value,
            tolerance,
        }
    }
    fn free(param: Param, lo: f64, hi: f64) -> FreeSpec {
        FreeSpec { param, lo, hi }
    }

    /// A stand-in rock with the structure of the model but couplings the prior does not know
    /// (near the small granite's numbers at table 3.1's parameters): E = 0.8 Ep (1 - 0.4 alpha),
    /// nu = 0.3 - 0.25 alpha, UCS = 1.25 tau^0.6 sigma^0.4 (1 + 0.3 alpha), T = 0.355 sigma^0.9
    /// tau^0.1.
    fn rock(p: &[f64]) -> Vec<f64> {
        let (ep, a, sc, tc) = (p[0], p[1], p[2], p[3]);
        vec![
            0.8 * ep * (1.0 - 0.4 * a),
            0.3 - 0.25 * a,
            1.25 * tc.powf(0.6) * sc.powf(0.4) * (1.0 + 0.3 * a),
            0.355 * sc.powf(0.9) * tc.powf(0.1),
        ]
    }

    fn granite_problem(start: Vec<f64>) -> Problem {
        Problem {
            targets: vec![
                spec(Target::YoungModulus, 69.25e9, 0.05),
                spec(Target::PoissonRatio, 0.244, 0.02),
                spec(Target::Ucs, 200.6e6, 0.05),
                spec(Target::BrazilianStrength, 10.2e6, 0.05),
            ],
            free: vec![
                free(Param::YoungModulus, 1e9, 1e12),
                free(Param::StiffnessRatio, 0.01, 2.0),
                free(Param::TensileStrength, 1e6, 1e9),
                free(Param::ShearStrength, 1e6, 1e10),
            ],
            start,
            granular: false,
        }
    }

    /// A stand-in sand: E = 0.25 Ep^0.97 mu^0.03 (about 100 MPa at Ep 500 MPa), and a friction
    /// angle that saturates with the grains' friction, 30 deg (1 - exp(-mu / 0.4)), and drifts
    /// slightly with Ep.
    fn sand(p: &[f64]) -> Vec<f64> {
        let (ep, mu) = (p[0], p[1]);
        vec![
            0.25 * ep.powf(0.97) * mu.powf(0.03),
            30f64.to_radians() * (1.0 - (-mu / 0.4).exp()) + 0.002 * (ep / 5e8).ln(),
        ]
    }

    fn sand_problem(phi_deg: f64) -> Problem {
        Problem {
            targets: vec![
                spec(Target::YoungModulus, 108.6e6, 0.1),
                spec(
                    Target::FrictionAngle,
                    phi_deg.to_radians(),
                    1f64.to_radians(),
                ),
            ],
            free: vec![
                free(Param::YoungModulus, 1e7, 1e10),
                free(Param::Friction, 0.05, 10.0),
            ],
            start: vec![500e6, 0.5],
            granular: true,
        }
    }

    #[test]
    fn fits_a_sand_friction_angle_on_the_saturating_curve() {
        let (end, h) = run(&sand_problem(26.0), sand, 30);
        assert_eq!(end, Next::Converged, "{h:#?}");
        eprintln!("stand-in sand: {} trials", h.len());
        assert!(h.len() <= 8, "{} trials", h.len());
    }

    #[test]
    fn a_friction_angle_beyond_the_saturation_ends_unreachable_naming_it() {
        let (end, h) = run(&sand_problem(33.0), sand, 30);
        let Next::Unreachable(m) = &end else {
            panic!("{end:?} after {} trials", h.len())
        };
        assert!(
            m.contains("target friction_angle 33.00 deg not reached"),
            "{m}"
        );
        assert!(h.len() <= 15, "{} trials: {m}", h.len());
        eprintln!("{} trials: {m}", h.len());
    }

    fn run(pr: &Problem, model: impl Fn(&[f64]) -> Vec<f64>, budget: usize) -> (Next, Vec<Point>) {
        let mut h: Vec<Point> = Vec::new();
        loop {
            match next(pr, &h) {
                Next::Try(p) => {
                    if h.len() == budget {
                        return (Next::Try(p), h);
                    }
                    let measured = model(&p);
                    h.push(Point {
                        params: p,
                        measured,
                    });
                }
                other => return (other, h),
            }
        }
    }

    #[test]
    fn fits_a_rock_with_unknown_couplings_in_a_few_trials() {
        let pr = granite_problem(vec![87e9, 0.54, 26e6, 235e6]);
        let (end, h) = run(&pr, rock, 30);
        assert_eq!(end, Next::Converged, "{h:#?}");
        eprintln!("stand-in granite: {} trials", h.len());
        assert!(h.len() <= 8, "{} trials", h.len());
    }

    #[test]
    fn recovers_known_parameters_from_a_start_40_percent_off() {
        let truth = [70e9, 0.3, 20e6, 300e6];
        let m = rock(&truth);
        let mut pr = granite_problem(vec![
            truth[0] * 1.4,
            truth[1] * 0.6,
            truth[2] * 1.4,
            truth[3] * 0.6,
        ]);
        for (t, v) in pr.targets.iter_mut().zip(&m) {
            t.value = *v;
            t.tolerance = if t.target == Target::PoissonRatio {
                0.002
            } else {
                0.005
            };
        }
        let (end, h) = run(&pr, rock, 30);
        assert_eq!(end, Next::Converged);
        eprintln!("known parameters: {} trials", h.len());
        let got = &h.last().unwrap().params;
        for (g, t) in got.iter().zip(truth) {
            assert!((g / t - 1.0).abs() < 0.05, "{got:?} vs {truth:?}");
        }
    }

    #[test]
    fn permeability_is_one_cube_root_step() {
        let pr = Problem {
            targets: vec![spec(Target::Permeability, 5e-15, 0.01)],
            free: vec![free(Param::InitialAperture, 1e-7, 1e-3)],
            start: vec![1e-5],
            granular: false,
        };
        let (end, h) = run(&pr, |p| vec![24.0 * p[0].powi(3)], 5);
        assert_eq!(end, Next::Converged);
        assert_eq!(h.len(), 2);
    }

    #[test]
    fn an_unreachable_nu_names_the_target_and_the_pinned_parameter() {
        let mut pr = granite_problem(vec![87e9, 0.54, 26e6, 235e6]);
        pr.targets[1].value = 0.45; // above the 0.3 this rock gives at alpha -> 0
        let (end, h) = run(&pr, rock, 30);
        let Next::Unreachable(m) = end else {
            panic!("{end:?} after {} trials", h.len())
        };
        assert!(
            m.contains("poisson_ratio 0.4500 not reached")
                && m.contains("stiffness_ratio at its lower bound 0.01"),
            "{m}"
        );
        assert!(h.len() < 30);
    }

    #[test]
    fn the_step_is_a_pure_function_of_the_trials() {
        let pr = granite_problem(vec![87e9, 0.54, 26e6, 235e6]);
        let (_, h) = run(&pr, rock, 4);
        let n = h.len() - 1;
        assert!(n >= 2);
        assert_eq!(next(&pr, &h[..n]), Next::Try(h[n].params.clone()));
    }
}
