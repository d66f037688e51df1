//! Events: zero crossings of the components' `g` functions located on a step's dense output,
//! and the event iteration at an instant (discrete updates until nothing changes, then a restart
//! if the dynamics changed).
//!
//! A crossing is located by Illinois regula falsi on the step's fraction θ to
//! `Options::event_time_tolerance`, and the state is taken on the crossed side. Crossings that
//! follow within `Options::event_merge_window` are handled at the same event: fifty cars reaching
//! their target a few milliseconds apart cost one restart instead of fifty, and no decision is
//! more than the window late (a pilot valve needs about 15 ms to act).

use super::multirate::WindowSolution;
use super::trbdf2::interpolate;
use crate::system::{EvalError, System, Workspace};

/// The zero-crossing functions at the start and the end of the current step, and scratch.
pub struct RootFinder {
    pub g0: Vec<f64>,
    g1: Vec<f64>,
    g: Vec<f64>,
    xi: Vec<f64>,
}

/// Whether any function changed sign from `a` to `b` (a zero counts as crossed).
fn crossed(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).any(|(x, y)| crossed_one(*x, *y))
}

fn crossed_one(a: f64, b: f64) -> bool {
    (a > 0.0 && b <= 0.0) || (a < 0.0 && b >= 0.0)
}

/// A step from (t0, x0) over h, with its stage state and end state (the dense output).
/// A multirate step's window has its own substeps' dense output.
pub struct DenseStep<'s> {
    pub t0: f64,
    pub h: f64,
    pub x0: &'s [f64],
    pub xg: &'s [f64],
    pub x1: &'s [f64],
    pub window: Option<&'s WindowSolution>,
}

impl DenseStep<'_> {
    pub fn at(&self, theta: f64, out: &mut [f64]) {
        interpolate(self.x0, self.xg, self.x1, theta, out);
        if let Some(w) = self.window {
            w.at(self.t0 + theta * self.h, out);
        }
    }
}

impl RootFinder {
    pub fn new(sys: &System) -> RootFinder {
        let n = sys.discrete().n_zero_crossings();
        RootFinder { g0: vec![0.0; n], g1: vec![0.0; n], g: vec![0.0; n], xi: vec![0.0; sys.n_unknowns()] }
    }

    /// Evaluates the functions at the start of the next step (after an event).
    pub fn reset(&mut self, sys: &System, ws: &mut Workspace, t: f64, x: &[f64], d: &[f64]) -> Result<(), EvalError> {
        sys.zero_crossings(ws, t, x, d, &mut self.g0)
    }

    /// The step's end becomes the next step's start (no event).
    pub fn advance(&mut self) {
        std::mem::swap(&mut self.g0, &mut self.g1);
    }

    /// Looks for a crossing in `step`. Returns the fraction θ of the step at which the event
    /// is taken (the first crossing, located to `time_tolerance`, plus the merge window, at most
    /// 1), or None.
    pub fn locate(
        &mut self,
        sys: &System,
        ws: &mut Workspace,
        d: &[f64],
        step: &DenseStep,
        time_tolerance: f64,
        merge_window: f64,
    ) -> Result<Option<f64>, EvalError> {
        if sys.discrete().n_zero_crossings() == 0 {
            return Ok(None);
        }
        sys.zero_crossings(ws, step.t0 + step.h, step.x1, d, &mut self.g1)?;
        if !crossed(&self.g0, &self.g1) {
            return Ok(None);
        }
        let k =
            (0..sys.discrete().n_zero_crossings()).find(|&k| crossed_one(self.g0[k], self.g1[k])).expect("a crossing");
        let (mut lo, mut hi) = (0.0, 1.0);
        let (mut glo, mut ghi) = (self.g0[k], self.g1[k]);
        for _ in 0..50 {
            if (hi - lo) * step.h < time_tolerance {
                break;
            }
            let mut th = lo + (hi - lo) * (glo / (glo - ghi));
            if !(th > lo && th < hi) {
                th = 0.5 * (lo + hi);
            }
            step.at(th, &mut self.xi);
            sys.zero_crossings(ws, step.t0 + th * step.h, &self.xi, d, &mut self.g)?;
            if crossed(&self.g0, &self.g) {
                hi = th;
                ghi = self.g[k];
                glo *= 0.5; // Illinois
            } else {
                lo = th;
                glo = self.g[k];
                ghi *= 0.5;
            }
        }
        Ok(Some((hi + merge_window / step.h).min(1.0)))
    }
}

/// Event iteration (Modelica's): the components' discrete updates at (t, y) until none changes.
pub fn iterate_discrete(sys: &System, ws: &mut Workspace, t: f64, y: &[f64], d: &mut Vec<f64>) -> Result<(), String> {
    sys.update_discrete(ws, t, y, d).map(|_| ())
}
