//! The solver: integrates a [`System`] through a [`Plan`] (a scenario bound to the system's
//! indices) with TR-BDF2 on the DAE in x = (y, z).
//!
//! The pipeline, one module per stage:
//! - `integrator`: one accepted step at a time; returns why it stopped (an internal step, a
//!   root found, the stop time reached);
//! - `events`: zero-crossing location and merging on the dense output, the event iteration;
//! - `triggers`: the scenario's commands on a condition (`when:`), located as zero crossings;
//! - `recording`: samples from the dense output, the stop condition, the [`Sink`] they go to
//!   (the in-memory [`Run`], or files as the run goes);
//! - `trbdf2` and `linear`: the method, its Newton iteration and the sparse LU;
//! - `multirate`: a window of car bodies refined by substeps when a step's error is theirs.
//!
//! [`simulate_into`] is the driver loop: it sets the stop time to the next command or component
//! time event, steps, records, and handles the events; between steps it asks whether to stop (an
//! interrupt). A failed or stopped run is a [`Partial`] that keeps its samples so far.

pub mod banded;
pub mod body_chain;
pub mod events;
pub mod integrator;
pub mod linear;
pub mod multirate;
pub mod plan;
pub mod recording;
pub mod segments;
pub mod static_lu;
pub mod trbdf2;
pub mod triggers;

use crate::error::Result;
use crate::system::System;
use integrator::{same_instant, Integrator, StopReason};
pub use plan::{Command, Compare, Plan, Recording, Trigger, Until};
pub use recording::{Columns, Run, RunInfo, Sample, Sink, Subset};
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
    /// A step-size increase below this factor keeps the step (and the LU) unchanged; 1.0 never
    /// keeps it.
    pub keep_step_below: f64,
    /// A step whose Newton iteration failed (with a fresh Jacobian) is retried at this fraction
    /// of its size ...
    pub newton_failure_step_factor: f64,
    /// ... and the next steps stay below this fraction of the size that failed ...
    pub newton_cap_after_failure: f64,
    /// ... a cap that grows by this factor per accepted step, and is lifted once it exceeds
    /// this many times the size that failed (`Integrator::h_newton_failed`).
    pub newton_cap_growth: f64,
    pub newton_cap_lift: f64,
    /// Zero crossings are located to this time resolution, s.
    pub event_time_tolerance: f64,
    /// Crossings within this time after the first one are handled at one event, s.
    pub event_merge_window: f64,
    pub newton: NewtonOptions,
    /// Print every step attempt and event to stderr (`OK`, `ER` error test failed, `NF` Newton
    /// failed with the unknowns it moved most, `EV` event): the default is on when the
    /// environment variable `CONSIST_TRACE_STEPS` is set, so any command can be traced
    /// (README "Measuring performance").
    pub trace_steps: bool,
    /// Multirate steps: a step whose local error fails only at a few car bodies is kept for the
    /// rest and those bodies are refined by substeps (`multirate.rs`). `None` for single-rate
    /// steps throughout (the environment variable `CONSIST_SINGLE_RATE` sets it so for any
    /// command, to compare).
    pub multirate: Option<multirate::Settings>,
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
            // 1.0: every step takes the controller's size. Holding h for the LU's reuse (1.5
            // until session 26) held the step through the brake pipe's flow front as it travels
            // down the train, about 25 % below what the error allowed, for a time proportional to
            // the train's length; a refactorisation on the kept pivot sequence costs a few rhs
            // evaluations (`static_lu.rs`). On the `stop` scenarios: 300 ECP cars 531 -> 472
            // steps, 75 ECP cars 455 -> 460; instructions 24.05 -> 23.54 G and 5.60 -> 5.83 G.
            keep_step_below: 1.0,
            // 0.5, 0.5 and 1.1 rather than 0.25, 0.5 and 1.2 (with 10 rather than 7 Newton
            // iterations): on the `stop` scenarios 31 % fewer evaluations at 75 ECP cars, 15 %
            // at 300, 14 % on the conventional train, 37 % fewer LU factorisations at 300 (README
            // "Where the cost went").
            newton_failure_step_factor: 0.5,
            newton_cap_after_failure: 0.5,
            newton_cap_growth: 1.1,
            // 2 rather than 1 or 4: on the S-4200 rack 17 % fewer evaluations than without, as
            // many as 1, fewer than 4; on the trains, with the stage predictor, 4 % fewer on the
            // 75-car ECP stop, as many on the others (README "Where the cost went").
            newton_cap_lift: 2.0,
            event_time_tolerance: 1e-4,
            event_merge_window: 2e-3,
            newton: NewtonOptions::default(),
            trace_steps: std::env::var_os("CONSIST_TRACE_STEPS").is_some(),
            multirate: match std::env::var_os("CONSIST_SINGLE_RATE") {
                Some(_) => None,
                None => Some(multirate::Settings::default()),
            },
        }
    }
}

/// Integrate `sys` through `plan`, holding every sample in memory. `progress` is called with
/// the time of each sample. A failure returns the error (the samples are lost); a caller that
/// must keep them streams to a sink with [`simulate_into`].
pub fn simulate(sys: &System, plan: &Plan, opts: &Options, progress: &mut dyn FnMut(f64)) -> Result<Run> {
    let mut run = Run::new(recording::Columns::of(sys, plan)?.outputs);
    let info = simulate_into(sys, plan, opts, &mut run, progress, &|| None)?;
    run.finish(&info);
    Ok(run)
}

/// Why a run ends early and still counts as a result (the outputs so far are kept).
#[derive(Debug)]
pub enum Cut {
    /// `stop()` returned this reason (an interrupt): the run ends at the last accepted step.
    Stopped(String),
    /// The solver failed; the samples before the failure were handed to the sink.
    Failed(crate::error::Error),
}

/// A run that did not reach its end: how far it got, and why.
#[derive(Debug)]
pub struct Partial {
    pub info: RunInfo,
    pub cut: Cut,
}

impl From<Box<Partial>> for crate::error::Error {
    fn from(p: Box<Partial>) -> Self {
        match p.cut {
            Cut::Failed(e) => e,
            Cut::Stopped(why) => crate::error::Error::Solver { t: p.info.t_end, msg: why },
        }
    }
}

/// Integrate `sys` through `plan`, handing each sample to `sink` as it is taken. `stop` is asked
/// between steps whether to end now (an interrupt); it returns the reason. The result says how
/// the run went; a run that failed or was stopped is a [`Partial`] whose samples up to
/// `info.t_end` have reached the sink.
pub fn simulate_into(
    sys: &System,
    plan: &Plan,
    opts: &Options,
    sink: &mut dyn recording::Sink,
    progress: &mut dyn FnMut(f64),
    stop: &dyn Fn() -> Option<String>,
) -> std::result::Result<RunInfo, Box<Partial>> {
    let wall = std::time::Instant::now();
    let mut recorder = match recording::Recorder::new(sys, plan, sink) {
        Ok(r) => r,
        Err(e) => return Err(Box::new(Partial { info: RunInfo::default(), cut: Cut::Failed(e) })),
    };
    let settings = recording::Settings { rtol: opts.rtol, atol: opts.atol, norm: format!("{:?}", opts.norm) };
    let mut d = sys.discrete().initial().to_vec();
    let next_cmd = apply_commands(plan, 0, 0.0, &mut d);
    let mut integ = match Integrator::new(sys, opts, 0.0, d, opts.h_initial.min(plan.sample_s)) {
        Ok(i) => i,
        Err(e) => {
            let mut info = recorder.info;
            info.complete = false;
            info.stop_reason = format!("failed: {e}");
            info.settings = settings;
            info.wall_time_s = wall.elapsed().as_secs_f64();
            return Err(Box::new(Partial { info, cut: Cut::Failed(e) }));
        }
    };
    let ended = drive(sys, plan, opts, &mut integ, &mut recorder, next_cmd, progress, stop);
    let mut info = std::mem::take(&mut recorder.info);
    info.stats = integ.stepper.stats.clone();
    info.stats.phase_evaluations = integ.stepper.ws.phase_evaluations;
    info.stats.block_evaluations = integ.stepper.ws.block_evaluations;
    info.stats.window_body_evaluations = integ.stepper.ws.window_body_evaluations;
    integ.multirate_stats(&mut info.stats);
    info.settings = settings;
    info.wall_time_s = wall.elapsed().as_secs_f64();
    match ended {
        Ok(()) => Ok(info),
        Err(cut) => {
            info.complete = false;
            info.stop_reason = match &cut {
                Cut::Stopped(why) => why.clone(),
                Cut::Failed(e) => format!("failed: {e}"),
            };
            Err(Box::new(Partial { info, cut }))
        }
    }
}

/// The driver loop: step, record, handle commands and events, until the end, `until`, a failure
/// or `stop`.
#[allow(clippy::too_many_arguments)]
fn drive(
    sys: &System,
    plan: &Plan,
    opts: &Options,
    integ: &mut Integrator,
    recorder: &mut recording::Recorder,
    mut next_cmd: usize,
    progress: &mut dyn FnMut(f64),
    stop: &dyn Fn() -> Option<String>,
) -> std::result::Result<(), Cut> {
    let t_end = plan.duration_s;
    let mut watcher = triggers::Watcher::new(sys, plan);
    // A condition that holds at the start fires there.
    let d_before = integ.d.clone();
    if fire(&mut watcher, integ).map_err(Cut::Failed)? {
        integ.handle_event(&d_before).map_err(Cut::Failed)?;
    }
    let x0 = integ.x.clone();
    if recorder.record(integ, 0.0, &x0).map_err(Cut::Failed)? {
        return Ok(());
    }
    while integ.t < t_end - same_instant(t_end) {
        if let Some(why) = stop() {
            // The integrator stands on an accepted step with its events handled: a valid last sample.
            if recorder.last_time() != Some(integ.t) {
                let (x, t) = (integ.x.clone(), integ.t);
                recorder.record(integ, t, &x).map_err(Cut::Failed)?;
            }
            return Err(Cut::Stopped(why));
        }
        let mut t_stop = t_end;
        if let Some(c) = plan.commands.get(next_cmd) {
            t_stop = t_stop.min(c.at_s);
        }
        if let Some(te) = sys.next_time_event(integ.t, &integ.d) {
            t_stop = t_stop.min(te);
        }
        integ.set_stop_time(t_stop);
        let reason = integ.step().map_err(Cut::Failed)?;
        // Before recording: a located condition moves the integrator back into the step.
        let step_start = integ.last_step_start();
        let triggered = watcher.locate(integ, step_start, opts.event_time_tolerance).map_err(Cut::Failed)?;
        if recorder.record_step(integ, progress).map_err(Cut::Failed)? {
            return Ok(());
        }
        let t = integ.t;
        let d_before = integ.d.clone();
        let mut event = reason == StopReason::RootFound || triggered;
        if triggered {
            fire(&mut watcher, integ).map_err(Cut::Failed)?;
        }
        let after = apply_commands(plan, next_cmd, t, &mut integ.d);
        if after > next_cmd {
            next_cmd = after;
            event = true;
        }
        if sys.next_time_event(t - 2.0 * same_instant(t), &integ.d).is_some_and(|te| te <= t + same_instant(t)) {
            event = true;
        }
        if event {
            integ.handle_event(&d_before).map_err(Cut::Failed)?;
        }
    }
    if recorder.last_time() != Some(integ.t) {
        let (x, t) = (integ.x.clone(), integ.t);
        recorder.record(integ, t, &x).map_err(Cut::Failed)?;
    }
    Ok(())
}

/// Applies the commands of the triggers whose condition holds now; whether any fired.
fn fire(watcher: &mut triggers::Watcher, integ: &mut Integrator) -> Result<bool> {
    let fired = watcher.fire_now(integ)?;
    for t in &fired {
        for &(index, value) in &t.sets {
            integ.d[index] = value;
        }
    }
    Ok(!fired.is_empty())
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
