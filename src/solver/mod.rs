//! The solver: integrates a [`System`] through a [`Plan`] (a scenario bound to the system's
//! indices) with TR-BDF2 on the DAE in x = (y, z).
//!
//! The pipeline, one module per stage:
//! - `integrator`: one accepted step at a time; returns why it stopped (an internal step, a
//!   root found, the stop time reached);
//! - `events`: zero-crossing location and merging on the dense output, the event iteration;
//! - `recording`: samples from the dense output, the stop condition, the [`Run`];
//! - `trbdf2` and `linear`: the method, its Newton iteration and the sparse LU.
//!
//! [`simulate`] is the driver loop: it sets the stop time to the next command or component time
//! event, steps, records, and handles the events.

pub mod events;
pub mod integrator;
pub mod linear;
pub mod plan;
pub mod recording;
pub mod trbdf2;

use crate::error::Result;
use crate::system::System;
use integrator::{same_instant, Integrator, StopReason};
pub use plan::{Command, Compare, Plan, Recording, Until};
pub use recording::Run;
pub use trbdf2::{ErrorNorm, NewtonOptions, Stats, Tolerances};

/// Solver settings, all named.
#[derive(Clone, Debug)]
pub struct Options {
    pub rtol: f64,
    /// Absolute tolerance relative to each unknown's declared scale.
    pub atol: f64,
    /// How the weighted errors of the unknowns are combined (local error and Newton test).
    pub norm: ErrorNorm,
    pub h_initial: f64,
    pub h_max: f64,
    /// The step size below which a run fails, s.
    pub h_min: f64,
    /// Step size after a discrete state changed the dynamics.
    pub h_after_event: f64,
    /// A step-size increase below this factor keeps the step (and the LU) unchanged.
    pub keep_step_below: f64,
    /// After a Newton failure at h, the next steps stay below this fraction of h ...
    pub newton_cap_after_failure: f64,
    /// ... a cap that grows by this factor per accepted step.
    pub newton_cap_growth: f64,
    /// Zero crossings are located to this time resolution, s.
    pub event_time_tolerance: f64,
    /// Crossings within this time after the first one are handled at one event, s.
    pub event_merge_window: f64,
    pub newton: NewtonOptions,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            rtol: 1e-5,
            atol: 1e-6,
            norm: ErrorNorm::Rms,
            h_initial: 1e-4,
            h_max: f64::INFINITY,
            h_min: 1e-12,
            h_after_event: 1e-3,
            keep_step_below: 1.5,
            newton_cap_after_failure: 0.5,
            newton_cap_growth: 1.2,
            event_time_tolerance: 1e-4,
            event_merge_window: 2e-3,
            newton: NewtonOptions::default(),
        }
    }
}

/// Integrate `sys` through `plan`. `progress` is called with the time of each sample.
pub fn simulate(sys: &System, plan: &Plan, opts: &Options, progress: &mut dyn FnMut(f64)) -> Result<Run> {
    let wall = std::time::Instant::now();
    let t_end = plan.duration_s;
    let mut d = sys.discrete().initial().to_vec();
    let mut next_cmd = apply_commands(plan, 0, 0.0, &mut d);
    let mut integ = Integrator::new(sys, opts, 0.0, d, opts.h_initial.min(plan.sample_s))?;
    let mut recorder = recording::Recorder::new(sys, plan)?;
    let x0 = integ.x.clone();
    let mut stopped = recorder.record(&mut integ, 0.0, &x0)?;
    while !stopped && integ.t < t_end - same_instant(t_end) {
        let mut t_stop = t_end;
        if let Some(c) = plan.commands.get(next_cmd) {
            t_stop = t_stop.min(c.at_s);
        }
        if let Some(te) = sys.next_time_event(integ.t, &integ.d) {
            t_stop = t_stop.min(te);
        }
        integ.set_stop_time(t_stop);
        let reason = integ.step()?;
        if recorder.record_step(&mut integ, progress)? {
            stopped = true;
            break;
        }
        let t = integ.t;
        let d_before = integ.d.clone();
        let mut event = reason == StopReason::RootFound;
        let after = apply_commands(plan, next_cmd, t, &mut integ.d);
        if after > next_cmd {
            next_cmd = after;
            event = true;
        }
        if sys.next_time_event(t - 2.0 * same_instant(t), &integ.d).is_some_and(|te| te <= t + same_instant(t)) {
            event = true;
        }
        if event {
            integ.handle_event(&d_before)?;
        }
    }
    let mut run = if stopped {
        recorder.run
    } else {
        if recorder.run.times.last() != Some(&integ.t) {
            let x = integ.x.clone();
            let t = integ.t;
            recorder.record(&mut integ, t, &x)?;
        }
        let mut run = recorder.run;
        run.t_end = integ.t;
        run
    };
    run.stats = integ.stepper.stats.clone();
    run.stats.phase_evaluations = integ.stepper.ws.phase_evaluations;
    run.stats.block_evaluations = integ.stepper.ws.block_evaluations;
    run.settings = recording::Settings { rtol: opts.rtol, atol: opts.atol, norm: format!("{:?}", opts.norm) };
    run.wall_time_s = wall.elapsed().as_secs_f64();
    Ok(run)
}

/// Applies the commands from `next` on that are due at `t`; returns the index of the next one.
fn apply_commands(plan: &Plan, mut next: usize, t: f64, d: &mut [f64]) -> usize {
    while let Some(c) = plan.commands.get(next) {
        if c.at_s > t + same_instant(t) {
            break;
        }
        d[c.index] = c.value;
        next += 1;
    }
    next
}
