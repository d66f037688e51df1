//! TR-BDF2 (Bank et al. 1985; Hosea & Shampine 1996): a one-step, L-stable, second-order
//! implicit method: a trapezoidal stage to t + γh and a BDF2 stage to t + h, γ = 2 - √2, with the
//! same Newton matrix W = M - (γ/2) h J for both stages. The local error is estimated from the
//! three derivative samples and filtered through W (Shampine's device for stiff components).
//! A one-step method restarts cleanly at events: nothing from before the event is reused.

use super::linear::{FactorError, Factored, NewtonMatrix};
use crate::system::{EvalError, System, Workspace};

pub const GAMMA: f64 = 2.0 - std::f64::consts::SQRT_2;
const D: f64 = GAMMA / 2.0;
/// Leading local-error constant of TR-BDF2.
pub const ERR_CONST: f64 = (-3.0 * GAMMA * GAMMA + 4.0 * GAMMA - 2.0) / (12.0 * (2.0 - GAMMA));

pub struct Tolerances {
    pub rtol: f64,
    /// Absolute tolerance relative to each state's declared scale.
    pub atol: f64,
    pub norm: ErrorNorm,
}

/// How weighted errors (error / (atol scale + rtol |x|)) are combined into one number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorNorm {
    /// Root mean square, as CVODE, IDA and DASSL: the cost of a long train does not grow with
    /// its length merely because more cars each contribute a small error (the figures are the
    /// max norm's within their pinned tolerances; README "Solver").
    Rms,
    /// The largest weighted error.
    Max,
}

/// The stage Newton iteration's settings.
#[derive(Clone, Debug)]
pub struct NewtonOptions {
    pub max_iterations: usize,
    /// Converged when the weighted increment is below this (the error tolerance is 1).
    pub increment_tolerance: f64,
    /// ... or when the increment times rate / (1 - rate), the distance left, is below this.
    pub estimated_error_tolerance: f64,
    /// A contraction rate above this refreshes the Jacobian once per stage.
    pub refresh_above_rate: f64,
    /// A contraction rate above this (after two iterations) fails the stage.
    pub fail_above_rate: f64,
    /// The Newton matrix is refactorised when h differs from the h it was factorised for by more
    /// than this fraction.
    pub refactor_above: f64,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        NewtonOptions {
            max_iterations: 10,
            increment_tolerance: 1e-3,
            estimated_error_tolerance: 0.02,
            refresh_above_rate: 0.5,
            fail_above_rate: 0.9,
            refactor_above: 0.3,
        }
    }
}

#[derive(Default, Debug, Clone, serde::Serialize)]
pub struct Stats {
    pub steps: u64,
    pub rejected_error: u64,
    pub rejected_newton: u64,
    pub jacobians: u64,
    /// Refreshes of the bodies' Jacobian columns alone (`Stepper::stage`).
    pub motion_jacobians: u64,
    pub factorizations: u64,
    /// Factorisations that searched for their pivots; the others reused the last pivot sequence
    /// (`static_lu`).
    pub pivoting_factorizations: u64,
    /// Calls of f(t, y) by the stepper (Newton iterations, Jacobian columns).
    pub rhs_evaluations: u64,
    /// Evaluations of the components' phases, all purposes (f, algebraic Newton, outputs, events).
    pub phase_evaluations: u64,
    /// Evaluations of one block of algebraic unknowns (the Newton-Raphson inside f).
    pub block_evaluations: u64,
    pub events: u64,
    /// Multirate steps (`multirate.rs`): steps whose window of bodies was refined by substeps,
    /// the substeps and their rejections, and evaluations of a window's rows (each a few bodies'
    /// components; not in `rhs_evaluations`).
    pub multirate_steps: u64,
    pub window_substeps: u64,
    pub window_substep_rejections: u64,
    /// Jacobian blocks of a window by its own differences (`MultirateStats::jacobians`).
    pub window_jacobians: u64,
    pub window_evaluations: u64,
    /// Evaluations of a long window by its segments where bodies moved (`segments.rs`; not in
    /// `window_evaluations`), and the segments they evaluated.
    pub window_partial_evaluations: u64,
    pub window_segment_evaluations: u64,
    /// ... of which those that moved some rows by the linear model (`segments::LINEAR_MOVE`).
    pub window_linear_evaluations: u64,
    /// The segments those gave by their linear model.
    pub window_modelled_segments: u64,
    /// The car bodies all window evaluations ran, whole, by segments and small (the bodies'
    /// substeps' work in units of one body's components).
    pub window_body_evaluations: u64,
    /// Steps whose bodies were all integrated by substeps (`MultirateStats::mechanics_steps`).
    pub mechanics_steps: u64,
    /// Factorisations of a window's Newton matrix, and those of them by the banded LU with
    /// pivoting (the others by positions first, `solver/body_chain.rs`).
    pub window_factorizations: u64,
    pub window_banded_factorizations: u64,
}

/// Per state: the inverse of its mass-matrix row's sum (1 where the row is the unit row; for
/// the brake pipe's consistent finite-element rows, the lumped mass), for the stage predictor.
fn lumped_inverse_mass(sys: &System) -> Vec<f64> {
    let n_y = sys.n_states();
    if sys.patterns().mass_is_identity() {
        return vec![1.0; n_y];
    }
    let mut sums = vec![0.0; n_y];
    for &(r, _, v) in sys.patterns().mass() {
        sums[r] += v;
    }
    sums.iter().map(|&m| if m != 0.0 { 1.0 / m } else { 0.0 }).collect()
}

/// An attempted step.
pub struct Step {
    pub y1: Vec<f64>,
    /// The trapezoidal stage at t + γh.
    pub yg: Vec<f64>,
    pub f1: Vec<f64>,
    pub err: f64,
    /// False when the stages converged on the brake side only and the bodies' unknowns stand
    /// at their predictions (`Stepper::set_mechanics`): `err` is then the brake side's alone,
    /// and the bodies are still to be integrated over the step.
    pub mechanics_converged: bool,
}

/// How a stage's Newton iteration ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Stage {
    Converged,
    /// Converged on every unknown but the bodies', which stopped converging and were put back to
    /// their predictions (only with `Stepper::set_mechanics`).
    RestOnly,
    Failed,
}

/// The weights of y0, yg and y1 in the dense output at θ (`interpolate`).
pub fn dense_weights(theta: f64) -> [f64; 3] {
    let g = GAMMA;
    [(theta - g) * (theta - 1.0) / g, theta * (theta - 1.0) / (g * (g - 1.0)), theta * (theta - g) / (1.0 - g)]
}

/// Dense output: the quadratic through y0 (θ = 0), yg (θ = γ) and y1 (θ = 1), second order like
/// the method itself.
pub fn interpolate(y0: &[f64], yg: &[f64], y1: &[f64], theta: f64, out: &mut [f64]) {
    let [l0, lg, l1] = dense_weights(theta);
    for i in 0..out.len() {
        out[i] = l0 * y0[i] + lg * yg[i] + l1 * y1[i];
    }
}

pub enum StepFailure {
    Eval(EvalError),
    /// The Newton matrix could not be factorised; the message names the unknowns involved.
    Factorisation(String),
}

/// Names of at most `n` unknowns, for solver messages.
fn unknown_names(sys: &System, unknowns: &[usize], n: usize) -> String {
    let mut names: Vec<String> = unknowns.iter().take(n).map(|&i| format!("`{}`", sys.unknown_name(i))).collect();
    if unknowns.len() > n {
        names.push(format!("and {} more", unknowns.len() - n));
    }
    names.join(", ")
}

impl StepFailure {
    fn factorisation(sys: &System, h: f64, e: FactorError) -> StepFailure {
        StepFailure::Factorisation(match e {
            FactorError::NonFinite(u) => format!(
                "the Jacobian has NaN or infinite entries (step h = {h:.3e} s) at {}",
                unknown_names(sys, &u, 5)
            ),
            FactorError::Singular { detail, empty } if empty.is_empty() => format!(
                "the LU factorisation of the Newton matrix failed (step h = {h:.3e} s): it is singular ({detail}); no row or column is empty, so the singularity involves several unknowns"
            ),
            FactorError::Singular { detail, empty } => format!(
                "the LU factorisation of the Newton matrix failed (step h = {h:.3e} s): it is singular ({detail}); nothing depends on, or nothing is decided by, {}",
                unknown_names(sys, &empty, 5)
            ),
        })
    }
}

pub struct Stepper<'a> {
    pub sys: &'a System,
    pub ws: Workspace,
    pub w: NewtonMatrix,
    jac: Vec<Vec<f64>>,
    /// The time of the point the bodies' columns of `jac` were last computed at.
    jac_bodies_t: f64,
    jac_fresh: bool,
    jac_valid: bool,
    factored_h: f64,
    pub tol: Tolerances,
    newton: NewtonOptions,
    pub stats: Stats,
    /// f at the start of the step, valid for (t, y) of the last accepted step.
    pub f_n: Vec<f64>,
    pub f_n_valid: bool,
    weights: Vec<f64>,
    pub last_error: Vec<f64>,
    /// The last Newton failure of a stage: the unknowns with the largest weighted increments
    /// (index, weighted increment), worst first; cleared by a converged stage.
    pub newton_failure: Vec<(usize, f64)>,
    /// Per DAE unknown: a body's position or velocity (`System::motion_unknowns`) ...
    motion: Vec<bool>,
    /// ... and a colouring of their Jacobian columns alone: a few evaluations where the whole
    /// Jacobian takes all the DAE's colours.
    motion_colours: Vec<Vec<usize>>,
    /// Per state: the inverse lumped mass of its row (`lumped_inverse_mass`, the stage predictor).
    inverse_mass: Vec<f64>,
    /// Per DAE unknown: a body's state, when nothing else reads the bodies (`set_mechanics`);
    /// empty otherwise. With it, whether the next step's stages hold the bodies from the start.
    mechanics: Vec<bool>,
    pub hold_bodies: bool,
}

impl<'a> Stepper<'a> {
    pub fn new(sys: &'a System, tol: Tolerances, newton: NewtonOptions) -> Result<Self, String> {
        let n = sys.n_unknowns();
        let motion = sys.motion_unknowns();
        Ok(Stepper {
            sys,
            ws: sys.workspace(),
            w: NewtonMatrix::new(sys)?,
            jac: sys.patterns().dae_columns().iter().map(|c| vec![0.0; c.len()]).collect(),
            jac_bodies_t: f64::NEG_INFINITY,
            jac_fresh: false,
            jac_valid: false,
            factored_h: f64::NAN,
            tol,
            newton,
            stats: Stats::default(),
            f_n: vec![0.0; n],
            f_n_valid: false,
            weights: vec![1.0; n],
            last_error: vec![0.0; n],
            newton_failure: Vec::new(),
            motion_colours: crate::compiler::colour_columns(sys.patterns().dae_columns(), n, |j| motion[j]),
            inverse_mass: lumped_inverse_mass(sys),
            motion,
            mechanics: Vec::new(),
            hold_bodies: false,
        })
    }

    /// Marks the bodies' unknowns (`mask`) as a part that no other row reads: a stage whose
    /// Newton iteration stops converging at them then goes on with them held at their
    /// predictions, and converges on the rest alone (the rest's rows and its block of the Newton
    /// matrix do not involve them, so its solution is the same), for the caller to integrate the
    /// bodies over the step by substeps (`multirate.rs`).
    pub fn set_mechanics(&mut self, mask: Vec<bool>) {
        self.mechanics = mask;
    }

    /// Whether a discrete change at (t, x) from `d_old` to `d_new` changed the derivative. Many
    /// changes do not (a beacon count, a controller mode that drives no valve yet); those keep the
    /// step size and the LU. Both sides are evaluated with their unknowns solved from the same
    /// start, so an unchanged system compares equal. Leaves x's unknowns consistent with `d_new`
    /// and `f_n` valid for it.
    pub fn dynamics_changed(
        &mut self,
        t: f64,
        x: &mut [f64],
        d_old: &[f64],
        d_new: &[f64],
    ) -> Result<bool, StepFailure> {
        let n_y = self.sys.n_states();
        let mut f_old = vec![0.0; x.len()];
        let mut x_old = x.to_vec();
        self.consistent(t, &mut x_old, d_old)?;
        self.rhs(t, &x_old, d_old, &mut f_old)?;
        self.consistent(t, x, d_new)?;
        let mut f = vec![0.0; x.len()];
        self.rhs(t, x, d_new, &mut f)?;
        let changed = f[..n_y] != f_old[..n_y] || x[n_y..] != x_old[n_y..];
        self.f_n = f;
        self.f_n_valid = true;
        Ok(changed)
    }

    /// Solves x's algebraic unknowns for its states at (t, d) by the system's block Newton-Raphson
    /// (a consistent start after an event), warm-started from x's.
    pub fn consistent(&mut self, t: f64, x: &mut [f64], d: &[f64]) -> Result<(), StepFailure> {
        let n_y = self.sys.n_states();
        for (k, &z) in self.sys.algebraic().dae_z().iter().enumerate() {
            self.ws.z[z] = x[n_y + k];
        }
        self.sys.solve_algebraic(&mut self.ws, t, &x[..n_y], d).map_err(StepFailure::Eval)?;
        for (k, &z) in self.sys.algebraic().dae_z().iter().enumerate() {
            x[n_y + k] = self.ws.z[z];
        }
        Ok(())
    }

    /// After a discrete event that changed the dynamics (`dynamics_changed` has already
    /// evaluated the new derivative): the Jacobian is kept but marked stale (a switch changes a
    /// few entries; Newton refreshes it if it stops converging).
    pub fn restart(&mut self) {
        self.jac_fresh = false;
    }

    fn rhs(&mut self, t: f64, x: &[f64], d: &[f64], out: &mut [f64]) -> Result<(), StepFailure> {
        self.stats.rhs_evaluations += 1;
        self.sys.dae_residual(&mut self.ws, t, x, d, out).map_err(StepFailure::Eval)
    }

    fn set_weights(&mut self, x: &[f64]) {
        for (i, (w, xi)) in self.weights.iter_mut().zip(x).enumerate() {
            *w = 1.0 / (self.tol.atol * self.sys.unknown_scale(i) + self.tol.rtol * xi.abs());
        }
    }

    /// Weighted max norm over all unknowns (Newton increments).
    pub fn norm(&self, v: &[f64]) -> f64 {
        self.norm_range(v, 0..v.len())
    }

    /// Weighted max norm over the states only (the local error: the algebraic unknowns follow
    /// the states, and at a kink of a piecewise law they move by more than their own tolerance).
    pub fn state_norm(&self, v: &[f64]) -> f64 {
        let n_y = self.sys.n_states();
        self.norm_range(v, 0..n_y)
    }

    /// Weighted norm over the unknowns that are not the bodies' (`set_mechanics`), as the whole
    /// norm with the bodies' entries zero.
    fn rest_norm(&self, v: &[f64]) -> f64 {
        let weighted =
            v.iter().zip(&self.weights).zip(&self.mechanics).map(|((a, w), &m)| if m { 0.0 } else { (a * w).abs() });
        match self.tol.norm {
            ErrorNorm::Max => weighted.fold(0.0, f64::max),
            ErrorNorm::Rms => (weighted.map(|e| e * e).sum::<f64>() / v.len().max(1) as f64).sqrt(),
        }
    }

    fn norm_range(&self, v: &[f64], r: std::ops::Range<usize>) -> f64 {
        let weighted = v[r.clone()].iter().zip(&self.weights[r.clone()]).map(|(a, w)| (a * w).abs());
        match self.tol.norm {
            ErrorNorm::Max => weighted.fold(0.0, f64::max),
            ErrorNorm::Rms => (weighted.map(|e| e * e).sum::<f64>() / r.len().max(1) as f64).sqrt(),
        }
    }

    pub fn ensure_f_n(&mut self, t: f64, y: &[f64], d: &[f64]) -> Result<(), StepFailure> {
        if !self.f_n_valid {
            let mut f = std::mem::take(&mut self.f_n);
            let r = self.rhs(t, y, d, &mut f);
            self.f_n = f;
            r?;
            self.f_n_valid = true;
        }
        Ok(())
    }

    fn update_jacobian(&mut self, t: f64, y: &[f64], d: &[f64]) -> Result<(), StepFailure> {
        self.ensure_f_n(t, y, d)?;
        let f0 = self.f_n.clone();
        self.sys.dae_jacobian(&mut self.ws, t, y, d, &f0, &mut self.jac).map_err(StepFailure::Eval)?;
        self.stats.jacobians += 1;
        self.stats.rhs_evaluations += self.sys.patterns().dae_colours().len() as u64;
        self.jac_bodies_t = t;
        self.jac_fresh = true;
        self.jac_valid = true;
        self.factored_h = f64::NAN;
        Ok(())
    }

    /// Factorises W for step h, unless the factorisation at hand is for a step within
    /// `NewtonOptions::refactor_above` of it: the Newton iteration then converges at a rate of
    /// about that relative difference, to the same solution (as CVODE reuses its Newton matrix).
    fn factor(&mut self, h: f64) -> Result<(), StepFailure> {
        let close = (h / self.factored_h - 1.0).abs() <= self.newton.refactor_above;
        if !close {
            let how = self.w.factor(D * h, &self.jac).map_err(|e| StepFailure::factorisation(self.sys, h, e))?;
            self.stats.factorizations += 1;
            self.stats.pivoting_factorizations += u64::from(how == Factored::Pivoted);
            self.factored_h = h;
        }
        Ok(())
    }

    /// Solve M (x - base) - D h (f_fixed + f(x)) = 0 for one stage by simplified Newton,
    /// `mass_rhs` = M base + D h f_fixed precomputed. With `rest_only` (the step's first stage
    /// held the bodies) the bodies' unknowns stay where they are and only the rest is solved.
    #[allow(clippy::too_many_arguments)]
    fn stage(
        &mut self,
        t: f64,
        h: f64,
        x: &mut [f64],
        mass_rhs: &[f64],
        d: &[f64],
        fx: &mut [f64],
        rest_only: bool,
    ) -> Result<Stage, StepFailure> {
        let n = x.len();
        let n_y = self.sys.n_states();
        let mut mx = vec![0.0; n];
        let mut prev = f64::INFINITY;
        let mut refreshed = false;
        let mut motion_refreshed = false;
        let mut held = rest_only;
        let predicted = if self.mechanics.is_empty() { Vec::new() } else { x.to_vec() };
        let mut it = 0;
        let nw = self.newton.clone();
        while it < nw.max_iterations {
            match self.rhs(t, x, d, fx) {
                // The bodies' iterate is one their couplers cannot be solved at: with the bodies
                // integrated apart, they are held and the rest goes on.
                Err(StepFailure::Eval(_)) if !held && !self.mechanics.is_empty() => {
                    self.hold_bodies_at(x, &predicted);
                    (held, prev, it) = (true, f64::INFINITY, 0);
                    continue;
                }
                r => r?,
            }
            self.w.mass_times(self.sys, x, &mut mx);
            // State rows: M (base - x) + D h f; algebraic rows: g (the matrix has -dg/dx there).
            let mut r: Vec<f64> =
                (0..n).map(|i| if i < n_y { mass_rhs[i] + D * h * fx[i] - mx[i] } else { fx[i] }).collect();
            if held {
                // The rest's solution does not involve the bodies' rows (W is block triangular);
                // zeroed, their values cannot enter it through the LU's rounding either.
                self.zero_bodies(&mut r);
            }
            self.w.solve(&mut r);
            if held {
                self.zero_bodies(&mut r);
            }
            let dn = if held { self.rest_norm(&r) } else { self.norm(&r) };
            // Not converging at a body, with nothing else reading the bodies: hold them at their
            // predictions and solve the rest alone; the caller integrates the bodies.
            if !dn.is_finite() {
                if !held && self.moves_a_body_most(&r) {
                    self.hold_bodies_at(x, &predicted);
                    (held, prev, it) = (true, f64::INFINITY, 0);
                    continue;
                }
                self.note_newton_failure(&r);
                return Ok(Stage::Failed);
            }
            let rate = dn / prev;
            // Slow contraction: the flow laws are strongly nonlinear near equilibrium (a pilot
            // chamber filling), so refresh the Jacobian at the current iterate once and go on.
            if it > 0 && rate > nw.refresh_above_rate && !refreshed {
                // Slow at a body (a gear's slack edge or hysteresis switch between the iterate and
                // the step's start): the bodies' columns alone are refreshed, once; the iteration
                // then fails or converges as before, and a failure refreshes everything (or, when
                // the bodies can be integrated apart, holds them).
                let f0 = fx.to_vec();
                let worst = self.worst_increment(&r);
                if self.motion[worst] && !motion_refreshed && !self.motion_colours.is_empty() {
                    let colours = &self.motion_colours;
                    self.sys
                        .motion_jacobian_columns(&mut self.ws, t, x, d, &f0, &mut self.jac, colours)
                        .map_err(StepFailure::Eval)?;
                    self.stats.motion_jacobians += 1;
                    self.stats.rhs_evaluations += colours.len() as u64;
                    self.jac_bodies_t = t;
                    motion_refreshed = true;
                } else if !held && self.moves_a_body_most(&r) {
                    self.hold_bodies_at(x, &predicted);
                    (held, prev, it) = (true, f64::INFINITY, 0);
                    continue;
                } else {
                    self.sys.dae_jacobian(&mut self.ws, t, x, d, &f0, &mut self.jac).map_err(StepFailure::Eval)?;
                    self.stats.jacobians += 1;
                    self.stats.rhs_evaluations += self.sys.patterns().dae_colours().len() as u64;
                    self.jac_bodies_t = t;
                    self.jac_fresh = true;
                    refreshed = true;
                }
                self.factored_h = f64::NAN;
                self.factor(h)?;
                prev = f64::INFINITY;
                it = 0;
                continue;
            }
            for i in 0..n {
                x[i] += r[i];
            }
            let left = dn * rate / (1.0 - rate.min(nw.fail_above_rate));
            if dn < nw.increment_tolerance || (it > 0 && left < nw.estimated_error_tolerance) {
                // The derivative at the solution from the stage equation itself,
                // f = (M x - mass_rhs) / (D h), to Newton's tolerance: no evaluation more.
                self.w.mass_times(self.sys, x, &mut mx);
                for i in 0..n {
                    fx[i] = if i < n_y { (mx[i] - mass_rhs[i]) / (D * h) } else { 0.0 };
                }
                self.newton_failure.clear();
                return Ok(if held { Stage::RestOnly } else { Stage::Converged });
            }
            let failing = (it > 1 && rate > nw.fail_above_rate) || it + 1 >= nw.max_iterations;
            if failing && !held && self.moves_a_body_most(&r) {
                self.hold_bodies_at(x, &predicted);
                (held, prev, it) = (true, f64::INFINITY, 0);
                continue;
            }
            if it > 1 && rate > nw.fail_above_rate {
                self.note_newton_failure(&r);
                return Ok(Stage::Failed);
            }
            prev = dn;
            it += 1;
            if it >= nw.max_iterations {
                self.note_newton_failure(&r);
            }
        }
        Ok(Stage::Failed)
    }

    /// Whether the Newton increment `r` moves a body most, the bodies being separable
    /// (`set_mechanics`).
    fn moves_a_body_most(&self, r: &[f64]) -> bool {
        !self.mechanics.is_empty() && self.mechanics[self.worst_increment(r)]
    }

    /// Puts the bodies' unknowns of x back to their `predicted` values.
    fn hold_bodies_at(&self, x: &mut [f64], predicted: &[f64]) {
        for (i, &m) in self.mechanics.iter().enumerate() {
            if m {
                x[i] = predicted[i];
            }
        }
    }

    /// Zeroes the bodies' entries of v.
    fn zero_bodies(&self, v: &mut [f64]) {
        v.iter_mut().zip(&self.mechanics).filter(|(_, &m)| m).for_each(|(e, _)| *e = 0.0);
    }

    /// The unknown that the Newton increment `r` moves most, weighted by its tolerance.
    fn worst_increment(&self, r: &[f64]) -> usize {
        let weighted = r.iter().zip(&self.weights).map(|(v, w)| (v * w).abs());
        weighted.enumerate().fold((0, -1.0), |best, (i, e)| if e > best.1 { (i, e) } else { best }).0
    }

    /// Keeps the three unknowns that the failed Newton increment `r` moved most (weighted).
    fn note_newton_failure(&mut self, r: &[f64]) {
        let mut moved: Vec<(usize, f64)> = r
            .iter()
            .zip(&self.weights)
            .enumerate()
            .map(|(i, (v, w))| (i, if (v * w).is_finite() { (v * w).abs() } else { f64::INFINITY }))
            .collect();
        moved.sort_by(|a, b| b.1.total_cmp(&a.1));
        moved.truncate(3);
        self.newton_failure = moved;
    }

    /// One attempt of a step of size h from (t, y). Returns the step (new state, the stage state
    /// for dense output, the derivative at the new state, the weighted error norm), or `None`
    /// when Newton failed. On return the workspace holds the evaluation at the new state.
    pub fn attempt(&mut self, t: f64, y: &[f64], d: &[f64], h: f64) -> Result<Option<Step>, StepFailure> {
        let n = y.len();
        self.ensure_f_n(t, y, d)?;
        if !self.jac_valid {
            self.update_jacobian(t, y, d)?;
        }
        self.set_weights(y);
        loop {
            self.factor(h)?;
            // Stage 1: trapezoid to t + γh.
            let mut my = vec![0.0; n];
            self.w.mass_times(self.sys, y, &mut my);
            let rhs1: Vec<f64> = (0..n).map(|i| my[i] + D * h * self.f_n[i]).collect();
            // Predictor: an explicit Euler step to t + γh, y' = f on the states with a unit mass
            // row and f over the lumped mass on the brake pipe's rows; the algebraic unknowns start
            // where they are. Started from y itself, the stage's first Newton increment was the
            // whole step, often across a gear's kink: over seven rtols the predictor takes the
            // 75-car ECP stop from 16 953 to 9778 evaluations and its spread from ±30 % to ±4 %
            // (README "Where the cost went").
            let mut yg = y.to_vec();
            for (i, yi) in yg[..self.sys.n_states()].iter_mut().enumerate() {
                *yi += GAMMA * h * self.inverse_mass[i] * self.f_n[i];
            }
            let mut fg = vec![0.0; n];
            let hold = self.hold_bodies && !self.mechanics.is_empty();
            let stage1 = self.stage(t + GAMMA * h, h, &mut yg, &rhs1, d, &mut fg, hold)?;
            let ok1 = stage1 != Stage::Failed;
            let mut stage2 = Stage::Failed;
            let mut y1 = vec![0.0; n];
            let mut f1 = vec![0.0; n];
            if ok1 {
                // Stage 2: BDF2 to t + h.
                let ag = 1.0 / (GAMMA * (2.0 - GAMMA));
                let an = (1.0 - GAMMA) * (1.0 - GAMMA) / (GAMMA * (2.0 - GAMMA));
                let comb: Vec<f64> = (0..n).map(|i| ag * yg[i] - an * y[i]).collect();
                let mut rhs2 = vec![0.0; n];
                self.w.mass_times(self.sys, &comb, &mut rhs2);
                // predictor: extrapolate through y and yg
                for i in 0..n {
                    y1[i] = y[i] + (yg[i] - y[i]) / GAMMA;
                }
                stage2 = self.stage(t + h, h, &mut y1, &rhs2, d, &mut f1, stage1 == Stage::RestOnly)?;
            }
            if ok1 && stage2 != Stage::Failed {
                let mechanics_converged = stage1 == Stage::Converged && stage2 == Stage::Converged;
                let n_y = self.sys.n_states();
                let mut est: Vec<f64> = (0..n)
                    .map(|i| {
                        if i >= n_y {
                            return 0.0;
                        }
                        ERR_CONST * 2.0 * h * ((f1[i] - fg[i]) / (1.0 - GAMMA) - (fg[i] - self.f_n[i]) / GAMMA)
                    })
                    .collect();
                // Held, the bodies' estimate is of their predictions; the rest's does not involve
                // them (W is block triangular), zeroed before and after the solve.
                if !mechanics_converged {
                    self.zero_bodies(&mut est);
                }
                self.w.solve(&mut est);
                if !mechanics_converged {
                    self.zero_bodies(&mut est);
                }
                let err = self.state_norm(&est);
                self.last_error = est;
                return Ok(Some(Step { y1, yg, f1, err, mechanics_converged }));
            }
            self.stats.rejected_newton += 1;
            if !self.jac_fresh {
                self.update_jacobian(t, y, d)?;
                continue;
            }
            return Ok(None);
        }
    }

    /// The time of the point the Jacobian's columns of the bodies were last computed at.
    pub fn jacobian_bodies_time(&self) -> f64 {
        self.jac_bodies_t
    }

    /// The Jacobian's column j in hand: its rows and values.
    pub fn jacobian_column(&self, j: usize) -> (&[usize], &[f64]) {
        (&self.sys.patterns().dae_columns()[j], &self.jac[j])
    }

    /// The last attempt's local error estimate times each unknown's weight.
    pub fn weighted_last_error(&self) -> Vec<f64> {
        self.last_error.iter().zip(&self.weights).map(|(e, w)| e * w).collect()
    }

    pub fn newton_options(&self) -> &NewtonOptions {
        &self.newton
    }

    /// Mark that the Jacobian is from an earlier step (it is reused until Newton struggles).
    pub fn accepted(&mut self, f1: Vec<f64>) {
        self.f_n = f1;
        self.f_n_valid = true;
        self.jac_fresh = false;
        self.stats.steps += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tank venting through two orifices in series: one state (the tank's mass) and one
    /// algebraic unknown (the pressure at the junction `first.b`) in the stepper's DAE.
    fn junction() -> System {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("junction.yaml");
        std::fs::write(
            &path,
            "name: j\ncomponents:\n  tank: {kind: reservoir, volume: \"40 L\", p0: \"90 psig\"}\n  first: {kind: orifice, area: \"1 mm2\"}\n  second: {kind: orifice, area: \"1 mm2\"}\n  air: {kind: atmosphere}\nconnections:\n  - [tank.port, first.a]\n  - [first.b, second.a]\n  - [second.b, air.port]\n",
        )
        .unwrap();
        crate::load_system(&path).unwrap().1
    }

    fn message(f: StepFailure) -> String {
        match f {
            StepFailure::Factorisation(m) => m,
            StepFailure::Eval(e) => panic!("expected a factorisation failure, got {e}"),
        }
    }

    /// With a zero Jacobian the junction's row is empty: the LU fails, and the message says so
    /// and names the junction (it used to read "the derivative of `LU factorisation failed` ...").
    #[test]
    fn singular_newton_matrix_names_the_empty_row() {
        let sys = junction();
        assert_eq!((sys.n_states(), sys.n_unknowns()), (1, 2));
        let mut w = NewtonMatrix::new(&sys).unwrap();
        let zeros: Vec<Vec<f64>> = sys.patterns().dae_columns().iter().map(|c| vec![0.0; c.len()]).collect();
        let e = w.factor(0.1, &zeros).unwrap_err();
        let m = message(StepFailure::factorisation(&sys, 0.1, e));
        assert!(m.contains("LU factorisation of the Newton matrix failed") && m.contains("singular"), "{m}");
        assert!(m.contains("`algebraic first.b`"), "{m}");
        assert!(!m.contains("tank"), "the tank's row is the mass matrix, not empty: {m}");
    }

    #[test]
    fn non_finite_jacobian_names_its_row_and_column() {
        let sys = junction();
        let mut w = NewtonMatrix::new(&sys).unwrap();
        // NaN in the column of the tank's state, on the junction's row only.
        let cols = sys.patterns().dae_columns();
        let jac: Vec<Vec<f64>> = cols
            .iter()
            .enumerate()
            .map(|(j, rows)| rows.iter().map(|&r| if j == 0 && r == 1 { f64::NAN } else { 1.0 }).collect())
            .collect();
        let m = message(StepFailure::factorisation(&sys, 0.1, w.factor(0.1, &jac).unwrap_err()));
        assert!(m.contains("NaN or infinite"), "{m}");
        assert!(m.contains("`algebraic first.b`") && m.contains("`tank."), "{m}");
    }
}
