//! The simulation loop: integrate a [`System`] through a [`Scenario`] with TR-BDF2, stopping
//! exactly at commands, sample times and components' time events, locating zero crossings
//! (a controller threshold) by re-stepping to them, and restarting cleanly after each event.

pub mod linear;
pub mod trbdf2;

use crate::error::{Error, Result};
use crate::model::scenario::{Compare, Scenario};
use crate::system::{EvalError, System};
use trbdf2::{interpolate, StepFailure, Stepper};
pub use trbdf2::{Stats, Tolerances};

#[derive(Clone, Debug)]
pub struct Options {
    pub rtol: f64,
    pub atol: f64,
    pub h_initial: f64,
    pub h_max: f64,
    /// Step size after a discrete state changed.
    pub h_after_event: f64,
    /// Zero crossings are located to this time resolution, s.
    pub event_time_tolerance: f64,
    /// Crossings within this time after the first one are handled at one event, s.
    pub event_merge_window: f64,
    /// What each sample keeps.
    pub record: Recording,
}

/// What a run keeps at each sample.
#[derive(Clone, Debug, Default)]
pub enum Recording {
    /// Every state, output and discrete state.
    #[default]
    All,
    /// Only these outputs (indices into `System::output_names`), no states or discrete states:
    /// long runs of large models keep their memory small.
    Outputs(Vec<usize>),
}

impl Default for Options {
    fn default() -> Self {
        Options {
            rtol: 1e-5,
            atol: 1e-6,
            h_initial: 1e-4,
            h_max: f64::INFINITY,
            h_after_event: 1e-3,
            event_time_tolerance: 1e-4,
            event_merge_window: 2e-3,
            record: Recording::All,
        }
    }
}

/// Samples of a run: at t = 0, every `sample_s`, and at the end.
pub struct Run {
    pub times: Vec<f64>,
    /// States at each sample (empty unless `Recording::All`).
    pub states: Vec<Vec<f64>>,
    /// Recorded outputs at each sample, in the order of `output_columns`.
    pub outputs: Vec<Vec<f64>>,
    /// The `System` output index of each recorded output column.
    pub output_columns: Vec<usize>,
    /// Discrete states (solenoid commands, controller modes, the brake command) at each sample.
    pub discrete: Vec<Vec<f64>>,
    pub stats: Stats,
    pub t_end: f64,
    pub stop_reason: String,
    pub wall_time_s: f64,
}

impl Run {
    /// The column of system output `k` in `outputs`, if it was recorded.
    pub fn column(&self, k: usize) -> Option<usize> {
        match self.output_columns.get(k) {
            Some(&c) if c == k => Some(k), // everything recorded: the identity
            _ => self.output_columns.iter().position(|&c| c == k),
        }
    }
    pub fn output(&self, sys: &System, name: &str) -> Option<Vec<f64>> {
        let c = self.column(sys.output_index(name)?)?;
        Some(self.outputs.iter().map(|o| o[c]).collect())
    }
    pub fn state(&self, sys: &System, name: &str) -> Option<Vec<f64>> {
        let k = sys.state_names.iter().position(|n| n == name)?;
        Some(self.states.iter().map(|s| s[k]).collect())
    }
}

fn eval_error(t: f64, e: EvalError) -> Error {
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
        StepFailure::Newton => Error::Solver { t, msg: "Newton iteration failed".into() },
    }
}

/// A scenario command resolved to the discrete state it sets.
struct ResolvedCommand {
    at: f64,
    index: usize,
    value: f64,
}

/// The outputs a scenario's `record:` list selects, or `Recording::All` without one.
pub fn resolve_recording(sys: &System, sc: &Scenario) -> Result<Recording> {
    let Some(patterns) = &sc.record else { return Ok(Recording::All) };
    let mut cols = Vec::new();
    for (pattern, origin) in patterns {
        let matched: Vec<usize> = (0..sys.output_names.len())
            .filter(|&k| crate::model::scenario::glob_match(pattern, &sys.output_names[k]))
            .collect();
        if matched.is_empty() {
            return Err(origin.error(format!(
                "`{pattern}` matches no output of this model{}",
                crate::model::library::suggest(pattern, sys.output_names.iter().map(String::as_str))
            )));
        }
        for k in matched {
            if !cols.contains(&k) {
                cols.push(k);
            }
        }
    }
    Ok(Recording::Outputs(cols))
}

pub fn resolve_commands(sys: &System, sc: &Scenario) -> Result<Vec<(f64, usize, f64)>> {
    let mut v = Vec::new();
    for c in &sc.commands {
        let idx = sys.discrete_index(&c.target).ok_or_else(|| {
            c.origin.error(format!(
                "`{}` is not a settable state of this model{} (settable: {})",
                c.target,
                crate::model::library::suggest(&c.target, sys.discrete_names.iter().map(String::as_str)),
                if sys.discrete_names.len() > 8 {
                    format!("{}, ...", sys.discrete_names[..8].join(", "))
                } else {
                    sys.discrete_names.join(", ")
                }
            ))
        })?;
        v.push((c.at_s, idx, c.value));
    }
    Ok(v)
}

/// Integrate `sys` through `sc`. `progress` is called with the current time now and then.
pub fn simulate(sys: &System, sc: &Scenario, opts: &Options, progress: &mut dyn FnMut(f64)) -> Result<Run> {
    let wall = std::time::Instant::now();
    let commands: Vec<ResolvedCommand> =
        resolve_commands(sys, sc)?.into_iter().map(|(at, index, value)| ResolvedCommand { at, index, value }).collect();
    let until = match &sc.until {
        Some(u) => Some((
            sys.output_index(&u.output).ok_or_else(|| {
                u.origin.error(format!(
                    "`{}` is not an output of this model{}",
                    u.output,
                    crate::model::library::suggest(&u.output, sys.output_names.iter().map(String::as_str))
                ))
            })?,
            u.compare,
            u.value,
        )),
        None => None,
    };
    let mut st = Stepper::new(sys, Tolerances { rtol: opts.rtol, atol: opts.atol })
        .map_err(|e| Error::Solver { t: 0.0, msg: e })?;
    let t_end = sc.duration_s;
    let mut t = 0.0;
    let n_y = sys.n_states();
    let mut d = sys.d0.clone();
    let mut next_cmd = 0;
    let eps_t = |t: f64| 1e-12 * t.abs().max(1.0);

    let apply_commands = |t: f64, next_cmd: &mut usize, d: &mut Vec<f64>| {
        while *next_cmd < commands.len() && commands[*next_cmd].at <= t + eps_t(t) {
            d[commands[*next_cmd].index] = commands[*next_cmd].value;
            *next_cmd += 1;
        }
    };
    apply_commands(t, &mut next_cmd, &mut d);
    sys.update_discrete(&mut st.ws, t, &sys.y0, &mut d).map_err(|m| Error::Solver { t, msg: m })?;
    // The DAE unknowns x = (y, z), the algebraic ones consistent with the initial states.
    let mut x = sys.dae_unknowns(&st.ws, &sys.y0);

    let (output_columns, everything) = match &opts.record {
        Recording::All => ((0..sys.output_names.len()).collect::<Vec<_>>(), true),
        Recording::Outputs(cols) => {
            if let Some(&bad) = cols.iter().find(|&&k| k >= sys.output_names.len()) {
                return Err(Error::Usage(format!(
                    "recording asks for output {bad}, the model has {}",
                    sys.output_names.len()
                )));
            }
            (cols.clone(), false)
        }
    };
    let mut run = Run {
        times: Vec::new(),
        states: Vec::new(),
        outputs: Vec::new(),
        output_columns,
        discrete: Vec::new(),
        stats: Stats::default(),
        t_end: 0.0,
        stop_reason: "duration".into(),
        wall_time_s: 0.0,
    };
    let mut out = vec![0.0; sys.output_names.len()];
    // Only the components whose outputs are recorded, or tested by `until`, are evaluated.
    let mut wanted = run.output_columns.clone();
    wanted.extend(until.map(|u| u.0));
    let record_comps = sys.output_components(&wanted);
    // Record a sample; true when the stop condition holds.
    let mut record = |st: &mut Stepper, t: f64, x: &[f64], d: &[f64], run: &mut Run| -> Result<bool> {
        // Outputs at the unknowns solved exactly for the sampled states (warm-started from the
        // dense output's).
        let y = &x[..n_y];
        for (k, &z) in sys.dae_z.iter().enumerate() {
            st.ws.z[z] = x[n_y + k];
        }
        sys.outputs_of(&mut st.ws, t, y, d, &mut out, &record_comps).map_err(|e| eval_error(t, e))?;
        run.times.push(t);
        if everything {
            run.states.push(y.to_vec());
            run.outputs.push(out.clone());
            run.discrete.push(d.to_vec());
        } else {
            run.outputs.push(run.output_columns.iter().map(|&k| out[k]).collect());
        }
        Ok(match until {
            Some((k, Compare::Above, v)) => out[k] > v,
            Some((k, Compare::Below, v)) => out[k] < v,
            None => false,
        })
    };
    let mut stopped = record(&mut st, t, &x, &d, &mut run)?;
    let mut n_sample = 1u64;
    let mut h = opts.h_initial.min(sc.sample_s);
    let n_zc = sys.n_zc;
    let mut g0 = vec![0.0; n_zc];
    let mut g1 = vec![0.0; n_zc];
    let mut g = vec![0.0; n_zc];
    sys.zero_crossings(&mut st.ws, t, &x, &d, &mut g0).map_err(|e| eval_error(t, e))?;
    let crossed =
        |a: &[f64], b: &[f64]| a.iter().zip(b).any(|(x, y)| (*x > 0.0 && *y <= 0.0) || (*x < 0.0 && *y >= 0.0));
    let h_min = 1e-12;
    let mut yi = vec![0.0; x.len()];

    while !stopped && t < t_end - eps_t(t_end) {
        let mut t_stop = t_end;
        if next_cmd < commands.len() {
            t_stop = t_stop.min(commands[next_cmd].at);
        }
        if let Some(te) = sys.next_time_event(t, &d) {
            t_stop = t_stop.min(te);
        }
        // One accepted step, clipped to land on t_stop.
        let (t1, step, h_used) = loop {
            let mut hh = h.min(opts.h_max);
            let clipped = t + 1.05 * hh >= t_stop;
            if clipped {
                hh = t_stop - t;
            }
            match st.attempt(t, &x, &d, hh).map_err(|f| step_error(t, f))? {
                Some(step) if step.err <= 1.0 => {
                    let factor = if step.err == 0.0 { 4.0 } else { (0.9 * step.err.powf(-1.0 / 3.0)).clamp(0.2, 4.0) };
                    // Keep h when the change is small, so the LU can be reused.
                    let newh = if (1.0..1.5).contains(&factor) { hh } else { hh * factor };
                    if !clipped || newh < h {
                        h = newh;
                    }
                    let t1 = if clipped { t_stop } else { t + hh };
                    break (t1, step, hh);
                }
                Some(step) => {
                    st.stats.rejected_error += 1;
                    h = hh * (0.9 * step.err.powf(-1.0 / 3.0)).clamp(0.1, 0.9);
                }
                None => h = hh * 0.25,
            }
            if h < h_min {
                let mut worst: Vec<(f64, usize)> = st
                    .last_error
                    .iter()
                    .enumerate()
                    .map(|(i, e)| ((e / (st.tol.atol * sys.unknown_scale(i) + st.tol.rtol * x[i].abs())).abs(), i))
                    .collect();
                worst.sort_by(|a, b| b.0.total_cmp(&a.0));
                let names: Vec<String> = worst
                    .iter()
                    .take(3)
                    .map(|(e, i)| format!("`{}` = {:.6e} (error {:.2e})", sys.unknown_name(*i), x[*i], e))
                    .collect();
                return Err(Error::Solver {
                    t,
                    msg: format!("step size collapsed below {h_min:e} s; states that misbehaved: {}", names.join(", ")),
                });
            }
        };
        // Zero crossings: locate the earliest on the dense output (Illinois on θ), and take the
        // event at the interpolated state on the crossed side.
        let mut theta_end = 1.0;
        let mut event = false;
        if n_zc > 0 {
            sys.zero_crossings(&mut st.ws, t1, &step.y1, &d, &mut g1).map_err(|e| eval_error(t, e))?;
            if crossed(&g0, &g1) {
                let (mut lo, mut hi) = (0.0, 1.0);
                let k = (0..n_zc).find(|&k| (g0[k] > 0.0 && g1[k] <= 0.0) || (g0[k] < 0.0 && g1[k] >= 0.0)).unwrap();
                let (mut glo, mut ghi) = (g0[k], g1[k]);
                for _ in 0..50 {
                    if (hi - lo) * h_used < opts.event_time_tolerance {
                        break;
                    }
                    let mut th = lo + (hi - lo) * (glo / (glo - ghi));
                    if !(th > lo && th < hi) {
                        th = 0.5 * (lo + hi);
                    }
                    interpolate(&x, &step.yg, &step.y1, th, &mut yi);
                    sys.zero_crossings(&mut st.ws, t + th * h_used, &yi, &d, &mut g).map_err(|e| eval_error(t, e))?;
                    if crossed(&g0, &g) {
                        hi = th;
                        ghi = g[k];
                        glo *= 0.5; // Illinois
                    } else {
                        lo = th;
                        glo = g[k];
                        ghi *= 0.5;
                    }
                }
                // Merge the crossings that follow within the window into one event: the first
                // decision is taken at most `event_merge_window` late, and fifty cars switching
                // a few milliseconds apart cost one restart instead of fifty.
                theta_end = (hi + opts.event_merge_window / h_used).min(1.0);
                event = true;
            }
        }
        let t_new = if theta_end < 1.0 { t + theta_end * h_used } else { t1 };
        // Samples inside the step, from the dense output.
        loop {
            let ts = n_sample as f64 * sc.sample_s;
            if ts > t_new + eps_t(t_new) || ts > t_end + eps_t(t_end) {
                break;
            }
            interpolate(&x, &step.yg, &step.y1, ((ts - t) / h_used).clamp(0.0, 1.0), &mut yi);
            n_sample += 1;
            progress(ts);
            if record(&mut st, ts, &yi, &d, &mut run)? {
                stopped = true;
                run.stop_reason = format!("until: {}", sc.until.as_ref().map(|u| u.output.clone()).unwrap_or_default());
                t = ts;
                break;
            }
        }
        if stopped {
            break;
        }
        if theta_end < 1.0 {
            interpolate(&x, &step.yg, &step.y1, theta_end, &mut yi);
            x.copy_from_slice(&yi);
            st.f_n_valid = false;
        } else {
            x = step.y1;
            st.accepted(step.f1);
        }
        t = t_new;
        let d_before_event = d.clone();
        if next_cmd < commands.len() && commands[next_cmd].at <= t + eps_t(t) {
            apply_commands(t, &mut next_cmd, &mut d);
            event = true;
        }
        if let Some(te) = sys.next_time_event(t - 2.0 * eps_t(t), &d) {
            if te <= t + eps_t(t) {
                event = true;
            }
        }
        if event {
            for (k, &z) in sys.dae_z.iter().enumerate() {
                st.ws.z[z] = x[n_y + k];
            }
            sys.update_discrete(&mut st.ws, t, &x[..n_y], &mut d).map_err(|m| Error::Solver { t, msg: m })?;
            st.stats.events += 1;
            if d != d_before_event
                && st.dynamics_changed(t, &mut x, &d_before_event, &d).map_err(|f| step_error(t, f))?
            {
                st.restart();
                // A switch starts a fast transient (a pilot chamber fills in ~15 ms): restart
                // with a small step rather than fail Newton with the old one.
                h = h.min(opts.h_after_event);
            }
            if n_zc > 0 {
                sys.zero_crossings(&mut st.ws, t, &x, &d, &mut g0).map_err(|e| eval_error(t, e))?;
            }
        } else {
            std::mem::swap(&mut g0, &mut g1);
        }
    }
    if run.times.last() != Some(&t) {
        record(&mut st, t, &x, &d, &mut run)?;
    }
    run.t_end = t;
    run.stats = st.stats.clone();
    run.stats.phase_evaluations = st.ws.phase_evaluations;
    run.stats.block_evaluations = st.ws.block_evaluations;
    run.wall_time_s = wall.elapsed().as_secs_f64();
    Ok(run)
}
