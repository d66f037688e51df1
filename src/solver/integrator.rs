//! One accepted step at a time, diffsol-style: `Integrator::step` takes a step of TR-BDF2
//! (retrying with smaller steps until one is accepted), clips it to land on the stop time, looks
//! for zero crossings on its dense output, and says why it stopped. The caller's loop
//! (`simulate`) records samples and handles the events.

use super::events::{DenseStep, RootFinder};
use super::multirate::{Multirate, Start, WindowFailure, WindowSolution};
use super::trbdf2::{Step, StepFailure, Stepper, Tolerances};
use super::Options;
use crate::error::{Error, Result};
use crate::system::{EvalError, System};

/// Why `Integrator::step` returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// An ordinary accepted step.
    InternalStep,
    /// A zero crossing: the integrator stands at the event, the discrete states not yet updated.
    RootFound,
    /// The step landed on the stop time.
    TstopReached,
}

pub struct Integrator<'a> {
    sys: &'a System,
    opts: &'a Options,
    pub stepper: Stepper<'a>,
    pub t: f64,
    /// The DAE unknowns x = (y, z).
    pub x: Vec<f64>,
    pub d: Vec<f64>,
    h: f64,
    /// A Newton failure caps the next steps below the size that failed; the cap relaxes by
    /// `Options::newton_cap_growth` per accepted step. Without it the error estimate grows h
    /// back to the failing size at once, and every other attempt fails (the relative
    /// velocities of slack-coupled cars crossing zero make the gears' hysteresis switch inside
    /// the step).
    h_newton_cap: f64,
    /// The size of the last failed step: the cap is lifted once it has grown
    /// `Options::newton_cap_lift` times past it. A failure in a valve's fast transient does not
    /// recur once the transient is over, and a cap growing by 1.1 a step kept the S-4200 rack's
    /// steps far below what the error allows for seconds after each; where failures recur (the
    /// run-in front moving from coupler to coupler) the next failure sets the cap again.
    h_newton_failed: f64,
    t_stop: f64,
    roots: RootFinder,
    /// The last step, for dense output: its start, size, start state and stage state, and its
    /// end state (x may stand inside it, at an event).
    last_t0: f64,
    last_h: f64,
    last_x0: Vec<f64>,
    last_xg: Vec<f64>,
    last_x1: Vec<f64>,
    /// Multirate refinement (`multirate.rs`), when the options ask for it and the system has
    /// bodies; the window's substeps of the last attempt, and of the last accepted step (its dense
    /// output there).
    multirate: Option<Multirate>,
    pending_window: Option<WindowSolution>,
    last_window: Option<WindowSolution>,
}

pub(super) fn eval_error(t: f64, e: EvalError) -> Error {
    match e {
        EvalError::Algebraic(m) => Error::Solver { t, msg: m },
        EvalError::NotFinite(s) => {
            Error::Solver { t, msg: format!("the derivative of `{s}` is not finite (NaN or infinite)") }
        }
    }
}

fn step_error(t: f64, f: StepFailure) -> Error {
    match f {
        StepFailure::Eval(e) => eval_error(t, e),
        StepFailure::Factorisation(msg) => Error::Solver { t, msg },
    }
}

/// Times closer than this are the same instant.
pub fn same_instant(t: f64) -> f64 {
    1e-12 * t.abs().max(1.0)
}

impl<'a> Integrator<'a> {
    /// Starts at (t0, d0) from the system's initial states, with the algebraic unknowns solved
    /// for them (the caller has applied the commands at t0 and iterated the discrete states).
    pub fn new(sys: &'a System, opts: &'a Options, t0: f64, d0: Vec<f64>, h0: f64) -> Result<Integrator<'a>> {
        let tol = Tolerances { rtol: opts.rtol, atol: opts.atol, norm: opts.norm };
        let mut stepper = Stepper::new(sys, tol, opts.newton.clone()).map_err(|e| Error::Solver { t: t0, msg: e })?;
        let mut d = d0;
        super::events::iterate_discrete(sys, &mut stepper.ws, t0, sys.states().initial(), &mut d)
            .map_err(|m| Error::Solver { t: t0, msg: m })?;
        let x = sys.dae_unknowns(&stepper.ws, sys.states().initial());
        let multirate = opts.multirate.clone().and_then(|s| Multirate::new(sys, s));
        if let Some(mr) = &multirate {
            if let Some(mask) = mr.mechanics_mask() {
                stepper.set_mechanics(mask);
            }
        }
        let mut roots = RootFinder::new(sys);
        roots.reset(sys, &mut stepper.ws, t0, &x, &d).map_err(|e| eval_error(t0, e))?;
        Ok(Integrator {
            sys,
            opts,
            stepper,
            t: t0,
            last_x0: x.clone(),
            last_xg: x.clone(),
            last_x1: x.clone(),
            x,
            d,
            h: h0,
            h_newton_cap: f64::INFINITY,
            h_newton_failed: f64::INFINITY,
            t_stop: f64::INFINITY,
            roots,
            last_t0: t0,
            last_h: 0.0,
            multirate,
            pending_window: None,
            last_window: None,
        })
    }

    /// The next step lands on `t` if it would pass it.
    pub fn set_stop_time(&mut self, t: f64) {
        self.t_stop = t;
    }

    /// The DAE unknowns at time `t` of the last step (dense output), into `out`.
    pub fn interpolate(&self, t: f64, out: &mut [f64]) {
        let theta = if self.last_h > 0.0 { ((t - self.last_t0) / self.last_h).clamp(0.0, 1.0) } else { 1.0 };
        self.dense().at(theta, out);
    }

    fn dense(&self) -> DenseStep<'_> {
        DenseStep {
            t0: self.last_t0,
            h: self.last_h,
            x0: &self.last_x0,
            xg: &self.last_xg,
            x1: &self.last_x1,
            window: self.last_window.as_ref(),
        }
    }

    /// The start of the last step.
    pub fn last_step_start(&self) -> f64 {
        self.last_t0
    }

    /// Moves the integrator back to time `t` inside the last step (a located `when:`
    /// condition, `triggers.rs`): the state from the dense output, the derivative there not yet
    /// known. The caller handles an event at `t`, which resets the zero-crossing functions.
    pub fn stand_at(&mut self, t: f64) {
        let mut x = std::mem::take(&mut self.x);
        self.interpolate(t, &mut x);
        self.x = x;
        self.t = t;
        self.stepper.f_n_valid = false;
    }

    /// One accepted step (see the module documentation).
    pub fn step(&mut self) -> Result<StopReason> {
        let (h_used, clipped, step) = self.accepted_step()?;
        let t0 = self.t;
        self.last_t0 = t0;
        self.last_h = h_used;
        std::mem::swap(&mut self.last_x0, &mut self.x);
        self.last_xg.copy_from_slice(&step.yg);
        self.last_x1.copy_from_slice(&step.y1);
        self.last_window = self.pending_window.take();
        let root = {
            let dense = DenseStep {
                t0,
                h: h_used,
                x0: &self.last_x0,
                xg: &self.last_xg,
                x1: &self.last_x1,
                window: self.last_window.as_ref(),
            };
            self.roots
                .locate(
                    self.sys,
                    &mut self.stepper.ws,
                    &self.d,
                    &dense,
                    self.opts.event_time_tolerance,
                    self.opts.event_merge_window,
                )
                .map_err(|e| eval_error(t0 + h_used, e))?
        };
        self.x.clone_from(&self.last_x1);
        match root {
            Some(theta) if theta < 1.0 => {
                self.t = t0 + theta * h_used;
                let mut x = std::mem::take(&mut self.x);
                self.dense().at(theta, &mut x);
                self.x = x;
                self.stepper.f_n_valid = false;
                Ok(StopReason::RootFound)
            }
            _ => {
                self.t = if clipped { self.t_stop } else { t0 + h_used };
                self.stepper.accepted(step.f1);
                if root.is_some() {
                    return Ok(StopReason::RootFound);
                }
                self.roots.advance();
                Ok(if clipped { StopReason::TstopReached } else { StopReason::InternalStep })
            }
        }
    }

    /// Attempts steps from (t, x), shrinking h until one passes the error test; adapts h for
    /// the next step. Returns the size used, whether it was clipped to the stop time, and the
    /// step.
    fn accepted_step(&mut self) -> Result<(f64, bool, Step)> {
        let t = self.t;
        loop {
            let mut hh = self.h.min(self.opts.h_max);
            let clipped = t + 1.05 * hh >= self.t_stop;
            if clipped {
                hh = self.t_stop - t;
            }
            match self.attempt(t, hh)? {
                Some(step) if step.err <= 1.0 => {
                    let factor = if step.err == 0.0 { 4.0 } else { (0.9 * step.err.powf(-1.0 / 3.0)).clamp(0.2, 4.0) };
                    // Keep h when the change is small, so the LU can be reused.
                    let mut newh = if (1.0..self.opts.keep_step_below).contains(&factor) { hh } else { hh * factor };
                    if newh > self.h_newton_cap {
                        newh = self.h_newton_cap.max(hh);
                    }
                    self.h_newton_cap *= self.opts.newton_cap_growth;
                    if self.h_newton_cap > self.opts.newton_cap_lift * self.h_newton_failed {
                        self.h_newton_cap = f64::INFINITY;
                    }
                    if !clipped || newh < self.h {
                        self.h = newh;
                    }
                    self.trace(|| {
                        let worst = self.worst_errors(1).into_iter().next();
                        let (e, i) = worst.unwrap_or((0.0, 0));
                        format!("OK t={t:.6} h={hh:.3e} err={:.2} worst {}={e:.1}", step.err, self.sys.unknown_name(i))
                    });
                    return Ok((hh, clipped, step));
                }
                Some(step) => {
                    self.trace(|| format!("ER t={t:.6} h={hh:.3e} err={:.2}", step.err));
                    self.stepper.stats.rejected_error += 1;
                    self.h = hh * (0.9 * step.err.powf(-1.0 / 3.0)).clamp(0.1, 0.9);
                }
                None => {
                    self.h = hh * self.opts.newton_failure_step_factor;
                    self.h_newton_cap = hh * self.opts.newton_cap_after_failure;
                    self.h_newton_failed = hh;
                    self.trace(|| {
                        let moved = self.stepper.newton_failure.iter();
                        let moved: Vec<String> =
                            moved.map(|&(i, e)| format!("{}={e:.1}", self.sys.unknown_name(i))).collect();
                        format!("NF t={t:.6} h={hh:.3e} {}", moved.join(" "))
                    });
                }
            }
            // A NaN step (a NaN error estimate, a zero-length step) fails here too, instead of
            // retrying for ever.
            if self.h.is_nan() || self.h < self.opts.h_min {
                return Err(self.collapse_error());
            }
        }
    }

    /// One attempt at size h. When its local error fails only at a few bodies and passes
    /// everywhere else, those bodies are refined by substeps (`multirate.rs`): they take the
    /// substeps' values, their outside neighbours the substeps' quadrature of their rows, and the
    /// attempt's error is the rest's.
    fn attempt(&mut self, t: f64, h: f64) -> Result<Option<Step>> {
        self.pending_window = None;
        let step = self.stepper.attempt(t, &self.x, &self.d, h).map_err(|f| step_error(t, f))?;
        let Some(mr) = self.multirate.as_mut() else { return Ok(step) };
        let (mut step, rest) = match step {
            // The brake side converged and the bodies did not: every body by substeps, when the
            // brake side's error passes.
            Some(step) if !step.mechanics_converged => {
                if step.err > 1.0 {
                    return Ok(Some(step));
                }
                mr.use_all_bodies(self.sys);
                mr.stats.mechanics_steps += 1;
                let rest = step.err;
                (step, rest)
            }
            Some(mut step) if step.err > 1.0 => {
                let errors = self.stepper.weighted_last_error();
                if !mr.choose(self.sys, &errors) {
                    return Ok(Some(step));
                }
                let rest = mr.complement_error(&errors);
                if rest > 1.0 {
                    step.err = rest;
                    return Ok(Some(step));
                }
                (step, rest)
            }
            accepted_or_failed => return Ok(accepted_or_failed),
        };
        let stepper = &self.stepper;
        mr.set_jacobian(stepper.jacobian_bodies_time(), |j| stepper.jacobian_column(j));
        let (f0, newton) = (self.stepper.f_n.clone(), self.stepper.newton_options().clone());
        let start = Start {
            t,
            h,
            x0: &self.x,
            xg: &step.yg,
            x1: &step.y1,
            f0: &f0,
            d: &self.d,
            rtol: self.opts.rtol,
            atol: self.opts.atol,
            newton: &newton,
            h_min: self.opts.h_min,
        };
        mr.stats.multirate_steps += 1;
        let mut window = match mr.refine(self.sys, &mut self.stepper.ws, &start) {
            Ok(w) => w,
            // The substeps collapsed: the attempt fails its error test as it stands, or, when the
            // bodies had not converged, as a Newton failure.
            Err(WindowFailure::Collapsed) if !step.mechanics_converged => return Ok(None),
            Err(WindowFailure::Collapsed) => return Ok(Some(step)),
            Err(WindowFailure::Step(f)) => return Err(step_error(t, f)),
        };
        let edge = mr.edge_states(self.sys, &mut self.stepper.ws, &start, &mut window).map_err(|f| step_error(t, f))?;
        for (i, value) in edge {
            step.y1[i] = value;
        }
        for (k, &i) in window.unknowns.iter().enumerate() {
            step.y1[i] = window.at_end[k];
            step.f1[i] = window.f_end[k];
        }
        // The stage values, for the root finder's and the samples' quadratic, from the substeps
        // (the window's and its edge's).
        window.at(t + super::trbdf2::GAMMA * h, &mut step.yg);
        step.err = rest;
        let n = window.substeps.len();
        // Bodies that needed several substeps will again: the next step holds them from its
        // start instead of iterating on them first.
        self.stepper.hold_bodies = !step.mechanics_converged && n > 1;
        self.trace(|| format!("MR t={t:.6} h={h:.3e} window {} unknowns, {n} substeps", window.unknowns.len()));
        self.pending_window = Some(window);
        Ok(Some(step))
    }

    /// Adds the multirate refinement's counts to `stats`.
    pub fn multirate_stats(&self, stats: &mut super::Stats) {
        if let Some(m) = &self.multirate {
            stats.multirate_steps = m.stats.multirate_steps;
            stats.window_substeps = m.stats.substeps;
            stats.window_substep_rejections = m.stats.substep_rejections;
            stats.window_evaluations = m.stats.window_evaluations;
            stats.window_partial_evaluations = m.stats.partial_evaluations;
            stats.window_segment_evaluations = m.stats.segment_evaluations;
            stats.window_linear_evaluations = m.stats.linear_evaluations;
            stats.window_modelled_segments = m.stats.modelled_segments;
            stats.window_jacobians = m.stats.jacobians;
            stats.mechanics_steps = m.stats.mechanics_steps;
            stats.window_factorizations = m.stats.factorizations;
            stats.window_banded_factorizations = m.stats.banded_factorizations;
        }
    }

    /// One line of the step trace (`Options::trace_steps`), built only when it is on.
    fn trace(&self, line: impl FnOnce() -> String) {
        if self.opts.trace_steps {
            eprintln!("{}", line());
        }
    }

    /// The `n` largest weighted local errors of the last attempt (error, unknown), largest first.
    fn worst_errors(&self, n: usize) -> Vec<(f64, usize)> {
        let (sys, st, x) = (self.sys, &self.stepper, &self.x);
        let mut worst: Vec<(f64, usize)> = st
            .last_error
            .iter()
            .enumerate()
            .map(|(i, e)| ((e / (st.tol.atol * sys.unknown_scale(i) + st.tol.rtol * x[i].abs())).abs(), i))
            .collect();
        worst.sort_by(|a, b| b.0.total_cmp(&a.0));
        worst.truncate(n);
        worst
    }

    /// The step size collapsed: name the three unknowns with the largest weighted errors.
    fn collapse_error(&self) -> Error {
        let (sys, st, x) = (self.sys, &self.stepper, &self.x);
        let names: Vec<String> = self
            .worst_errors(3)
            .iter()
            .map(|(e, i)| format!("`{}` = {:.6e} (error {:.2e})", sys.unknown_name(*i), x[*i], e))
            .collect();
        // The last attempt failed in Newton (not in the error test): say so, with the unknowns
        // its increments moved most.
        if !st.newton_failure.is_empty() {
            let moved: Vec<String> = st
                .newton_failure
                .iter()
                .map(|&(i, e)| {
                    format!("`{}` = {:.6e} (increment {:.2e} times its tolerance)", sys.unknown_name(i), x[i], e)
                })
                .collect();
            return Error::Solver {
                t: self.t,
                msg: format!(
                    "step size collapsed below {:e} s: the Newton iteration of the implicit stages did not converge; the unknowns it moved most: {}",
                    self.opts.h_min,
                    moved.join(", ")
                ),
            };
        }
        Error::Solver {
            t: self.t,
            msg: format!(
                "step size collapsed below {:e} s (local error test); states that misbehaved: {}",
                self.opts.h_min,
                names.join(", ")
            ),
        }
    }

    /// At an event instant, after the caller has changed `d` from `d_before` (commands): the
    /// event iteration, then, if the dynamics changed, a restart with a small step (a switch
    /// starts a fast transient: a pilot chamber fills in about 15 ms).
    pub fn handle_event(&mut self, d_before: &[f64]) -> Result<()> {
        let (sys, t, n_y) = (self.sys, self.t, self.sys.n_states());
        for (k, &z) in sys.algebraic().dae_z().iter().enumerate() {
            self.stepper.ws.z[z] = self.x[n_y + k];
        }
        super::events::iterate_discrete(sys, &mut self.stepper.ws, t, &self.x[..n_y], &mut self.d)
            .map_err(|m| Error::Solver { t, msg: m })?;
        self.stepper.stats.events += 1;
        self.trace(|| format!("EV t={t:.6} changed={}", self.d != d_before));
        if self.d != d_before
            && self.stepper.dynamics_changed(t, &mut self.x, d_before, &self.d).map_err(|f| step_error(t, f))?
        {
            self.stepper.restart();
            self.h = self.h.min(self.opts.h_after_event);
        }
        self.roots.reset(sys, &mut self.stepper.ws, t, &self.x, &self.d).map_err(|e| eval_error(t, e))
    }
}
