//! Recording: the samples of a run, at t = 0, every `sample_s` (read from each step's dense
//! output), and at the end; the stop condition is tested at each sample.

use super::integrator::{eval_error, same_instant, Integrator};
use super::plan::{Plan, Recording};
use super::trbdf2::Stats;
use crate::error::Result;
use crate::system::System;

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
    /// The tolerances the run was made with.
    pub settings: Settings,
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
        let k = sys.states().names().iter().position(|n| n == name)?;
        Some(self.states.iter().map(|s| s[k]).collect())
    }
}

/// The settings that decide a run's accuracy, written to its summary.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Settings {
    pub rtol: f64,
    pub atol: f64,
    pub norm: String,
}

pub struct Recorder<'a> {
    sys: &'a System,
    plan: &'a Plan,
    everything: bool,
    /// The components whose outputs are recorded or tested by `until`.
    comps: Vec<usize>,
    out: Vec<f64>,
    xi: Vec<f64>,
    next_sample: u64,
    pub run: Run,
}

impl<'a> Recorder<'a> {
    pub fn new(sys: &'a System, plan: &'a Plan) -> Result<Recorder<'a>> {
        let (output_columns, everything) = match &plan.recording {
            Recording::All => ((0..sys.outputs().len()).collect::<Vec<_>>(), true),
            Recording::Outputs(cols) => {
                if let Some(&bad) = cols.iter().find(|&&k| k >= sys.outputs().len()) {
                    return Err(crate::error::Error::Usage(format!(
                        "recording asks for output {bad}, the model has {}",
                        sys.outputs().len()
                    )));
                }
                (cols.clone(), false)
            }
        };
        let mut wanted = output_columns.clone();
        wanted.extend(plan.until.as_ref().map(|u| u.output));
        Ok(Recorder {
            sys,
            plan,
            everything,
            comps: sys.output_components(&wanted),
            out: vec![0.0; sys.outputs().len()],
            xi: vec![0.0; sys.n_unknowns()],
            next_sample: 0,
            run: Run {
                times: Vec::new(),
                states: Vec::new(),
                outputs: Vec::new(),
                output_columns,
                discrete: Vec::new(),
                stats: Stats::default(),
                settings: Settings::default(),
                t_end: 0.0,
                stop_reason: "duration".into(),
                wall_time_s: 0.0,
            },
        })
    }

    /// Records a sample at (t, x); true when the stop condition holds there. The outputs are
    /// evaluated with the algebraic unknowns solved exactly for the sampled states (warm-started
    /// from the dense output's), so that every recorded sample satisfies the algebraic equations
    /// (tests/valve_piston.rs holds eq. 25 at every sample to 1e-9 of the stroke).
    pub fn record(&mut self, integ: &mut Integrator, t: f64, x: &[f64]) -> Result<bool> {
        let (sys, n_y) = (self.sys, self.sys.n_states());
        let ws = &mut integ.stepper.ws;
        for (k, &z) in sys.algebraic().dae_z().iter().enumerate() {
            ws.z[z] = x[n_y + k];
        }
        sys.eval_outputs_of(ws, t, &x[..n_y], &integ.d, &mut self.out, &self.comps).map_err(|e| eval_error(t, e))?;
        let run = &mut self.run;
        run.times.push(t);
        if self.everything {
            run.states.push(x[..n_y].to_vec());
            run.outputs.push(self.out.clone());
            run.discrete.push(integ.d.clone());
        } else {
            run.outputs.push(run.output_columns.iter().map(|&k| self.out[k]).collect());
        }
        self.next_sample += 1;
        let hit = self.plan.until.as_ref().is_some_and(|u| u.holds(&self.out));
        if hit {
            run.stop_reason = format!("until: {}", self.plan.until.as_ref().map(|u| u.name.as_str()).unwrap_or(""));
            run.t_end = t;
        }
        Ok(hit)
    }

    /// Records the samples that fall in the last step (up to the integrator's time). Returns
    /// true when the stop condition held at one of them (recording stops there).
    pub fn record_step(&mut self, integ: &mut Integrator, progress: &mut dyn FnMut(f64)) -> Result<bool> {
        let (t_new, t_end) = (integ.t, self.plan.duration_s);
        loop {
            let ts = self.next_sample as f64 * self.plan.sample_s;
            if ts > t_new + same_instant(t_new) || ts > t_end + same_instant(t_end) {
                return Ok(false);
            }
            let mut xi = std::mem::take(&mut self.xi);
            integ.interpolate(ts, &mut xi);
            progress(ts);
            let hit = self.record(integ, ts, &xi);
            self.xi = xi;
            if hit? {
                return Ok(true);
            }
        }
    }
}
