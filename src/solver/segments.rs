//! The rows of a long window of car bodies re-evaluated only where something they read has moved.
//!
//! The window of every body (`multirate.rs`) takes the run-in front's substeps for the whole
//! train, and its Newton iterations move only the few bodies at the front: the others converge at
//! the first iteration. An evaluation of every body's rows for each iteration would make the
//! substeps cost the train's length times the front's rate. Instead the window is cut into
//! segments of consecutive bodies (`Segments`, a plan built once per window), and an evaluation
//! at the same time as the last one evaluates only the segments with a body whose unknowns, or
//! whose neighbours' unknowns, changed since (`RowCache`). The other rows are the last
//! evaluation's, which is what they would be again: a segment's rows are computed by its bodies'
//! components alone (`System::window`), bit for bit as the whole window computes them, and they
//! read nothing else that changed. (The coupler nodes inside are solved again from a warm start,
//! so a reused row may differ from a recomputed one by the nodes' tolerance.)
//!
//! `Substepper::stage` leaves unchanged the bodies whose Newton increment is far below the
//! tolerance (`FROZEN_INCREMENT`), so that after the first iterations only the front's segments
//! are evaluated.
//!
//! The first increment, though, moves every body a little: the stiff gears' fast components,
//! alternating from car to car, which no predictor foresees. A body that moved by less than
//! `LINEAR_MOVE` of its tolerance changes the rows by the window's Jacobian block instead (the
//! linear model, `Linear`), so that only the segments that read a body that moved further are
//! evaluated then too (session 20: on the 300-car stop 14 657 evaluations of the window of every
//! body against 18 015).

use crate::system::{EvalError, System, Window, Workspace};

/// Bodies per segment. A segment's evaluation also solves the coupler nodes at its two ends,
/// which the neighbouring segment solves too, so short segments repeat more of that work.
pub const SEGMENT_BODIES: usize = 8;

/// Windows of fewer segments than this are evaluated whole (the bookkeeping would not pay).
pub const MIN_SEGMENTS: usize = 4;

/// A body whose Newton increment is below this, weighted by the tolerance (as the iteration's
/// convergence test), in every unknown, is not moved by that iteration: the increment is a
/// thousandth of the body's tolerance, beside the 0.02 the iteration leaves
/// (`NewtonOptions::estimated_error_tolerance`).
pub const FROZEN_INCREMENT: f64 = 1e-3;

/// A member whose unknowns all moved by less than this since the cached evaluation, weighted by
/// the tolerance, changes the rows by the Jacobian block's linear model instead of an evaluation
/// (`RowCache::evaluate` with a `Linear`). The model's error is the Jacobian's error times the
/// move: for a simplified Newton iteration that contracts at all, below the move itself, which
/// is the 0.02 of the tolerance the iteration accepts as converged
/// (`NewtonOptions::estimated_error_tolerance`).
pub const LINEAR_MOVE: f64 = 2e-2;

/// The window's Jacobian block and tolerance weights, for the rows' linear model.
pub struct Linear<'a> {
    /// Per window column, its rows (window indices) with an entry, and the entries.
    pub pattern: &'a [Vec<usize>],
    pub values: &'a [Vec<f64>],
    /// Per window unknown, one over its tolerance.
    pub weights: &'a [f64],
}

/// The segments of a window: what each evaluates and which rows it gives.
pub struct Segments {
    windows: Vec<Window>,
    /// Per segment, the window indices of its rows (in its own window's unknown order).
    rows: Vec<Vec<usize>>,
    /// Per window unknown, its member (body of the window).
    member_of: Vec<usize>,
    /// Per member, the segments whose rows read its unknowns (its own and its neighbours').
    read_by: Vec<Vec<usize>>,
}

impl Segments {
    /// The segments of `window` (its bodies in train order); `None` for a window of fewer than
    /// `MIN_SEGMENTS` segments.
    pub fn new(sys: &System, window: &Window) -> Option<Segments> {
        let bodies = window.bodies();
        let n_segments = bodies.len().div_ceil(SEGMENT_BODIES);
        if n_segments < MIN_SEGMENTS {
            return None;
        }
        let unknowns = window.unknowns();
        let mut member_of = vec![0; unknowns.len()];
        for (m, &b) in bodies.iter().enumerate() {
            for i in sys.state_unknowns(b) {
                member_of[unknowns.binary_search(&i).expect("a window body's state")] = m;
            }
        }
        let segment_of = |m: usize| m / SEGMENT_BODIES;
        // A member's unknowns are read by the rows in their Jacobian columns.
        let columns = sys.patterns().dae_columns();
        let mut read_by = vec![Vec::new(); bodies.len()];
        for (k, &j) in unknowns.iter().enumerate() {
            let readers = columns[j].iter().filter_map(|r| unknowns.binary_search(r).ok());
            read_by[member_of[k]].extend(readers.map(|r| segment_of(member_of[r])));
        }
        for s in &mut read_by {
            s.sort_unstable();
            s.dedup();
        }
        let windows: Vec<Window> = bodies.chunks(SEGMENT_BODIES).map(|b| sys.window(b)).collect();
        let rows = windows
            .iter()
            .map(|w| w.unknowns().iter().map(|i| unknowns.binary_search(i).expect("a window unknown")).collect())
            .collect();
        Some(Segments { windows, rows, member_of, read_by })
    }

    /// The number of segments.
    pub fn len(&self) -> usize {
        self.windows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.windows.is_empty()
    }
}
/// The last evaluation of a window's rows, and where it was taken.
pub struct RowCache {
    /// Its time (NaN: none), the window's unknowns there, and its rows.
    t: f64,
    u: Vec<f64>,
    f: Vec<f64>,
    /// Scratch: per member whether it moved and whether it moved beyond the linear model, per
    /// segment whether it is evaluated.
    moved: Vec<bool>,
    large: Vec<bool>,
    stale: Vec<bool>,
    segment_rows: Vec<f64>,
    /// Evaluations of some segments only, and the segments they evaluated.
    pub partial_evaluations: u64,
    pub segment_evaluations: u64,
    /// Partial evaluations that moved some rows by the linear model.
    pub linear_evaluations: u64,
}

impl Default for RowCache {
    fn default() -> Self {
        RowCache {
            t: f64::NAN,
            u: Vec::new(),
            f: Vec::new(),
            moved: Vec::new(),
            large: Vec::new(),
            stale: Vec::new(),
            segment_rows: Vec::new(),
            partial_evaluations: 0,
            segment_evaluations: 0,
            linear_evaluations: 0,
        }
    }
}

impl RowCache {
    pub fn new() -> RowCache {
        RowCache::default()
    }

    /// Records a whole evaluation of the window's rows `f` at (t, u).
    pub fn store(&mut self, t: f64, u: &[f64], f: &[f64]) {
        self.t = t;
        self.u.clear();
        self.u.extend_from_slice(u);
        self.f.clear();
        self.f.extend_from_slice(f);
    }

    pub fn clear(&mut self) {
        self.t = f64::NAN;
    }

    /// The window's rows at (t, u) into `out` by evaluating only the segments that read a body
    /// that moved since the last evaluation, when that evaluation was at time t and no more than
    /// half the segments are to be evaluated. With `linear`, the bodies that moved by less than
    /// `LINEAR_MOVE` change the other rows by the Jacobian block instead, and only the segments
    /// that read a body that moved further are evaluated. `x` is the point
    /// (`Substepper::set_point` at (t, u)). Returns `Ok(false)` when the window is to be
    /// evaluated whole instead.
    #[allow(clippy::too_many_arguments)]
    pub fn evaluate(
        &mut self,
        sys: &System,
        ws: &mut Workspace,
        segments: &Segments,
        linear: Option<&Linear>,
        t: f64,
        u: &[f64],
        x: &[f64],
        d: &[f64],
        out: &mut [f64],
    ) -> Result<bool, EvalError> {
        // Exact equality: the cache holds the rows at this point only.
        #[allow(clippy::float_cmp)]
        if self.t != t || self.u.len() != u.len() {
            return Ok(false);
        }
        let n_members = segments.read_by.len();
        self.moved.clear();
        self.moved.resize(n_members, false);
        self.large.clear();
        self.large.resize(n_members, false);
        for (k, (a, b)) in u.iter().zip(&self.u).enumerate() {
            if a.to_bits() != b.to_bits() {
                let m = segments.member_of[k];
                self.moved[m] = true;
                self.large[m] |= linear.is_none_or(|l| ((a - b) * l.weights[k]).abs() >= LINEAR_MOVE || !a.is_finite());
            }
        }
        self.stale.clear();
        self.stale.resize(segments.len(), false);
        for (m, _) in self.large.iter().enumerate().filter(|(_, &large)| large) {
            segments.read_by[m].iter().for_each(|&s| self.stale[s] = true);
        }
        let n_stale = self.stale.iter().filter(|&&s| s).count();
        if 2 * n_stale > segments.len() {
            return Ok(false);
        }
        if let Some(l) = linear {
            let mut used = false;
            for k in (0..u.len()).filter(|&k| self.moved[segments.member_of[k]] && !self.large[segments.member_of[k]]) {
                let delta = u[k] - self.u[k];
                for (&r, &v) in l.pattern[k].iter().zip(&l.values[k]) {
                    self.f[r] += v * delta;
                }
                used = true;
            }
            self.linear_evaluations += u64::from(used);
        }
        for s in (0..segments.len()).filter(|&s| self.stale[s]) {
            self.segment_rows.resize(segments.rows[s].len(), 0.0);
            if let Err(e) = sys.window_residual(ws, t, x, d, &segments.windows[s], &mut self.segment_rows) {
                self.clear();
                return Err(e);
            }
            for (&r, &v) in segments.rows[s].iter().zip(&self.segment_rows) {
                self.f[r] = v;
            }
            self.segment_evaluations += 1;
        }
        self.partial_evaluations += 1;
        self.u.copy_from_slice(u);
        out.copy_from_slice(&self.f);
        Ok(true)
    }
}

/// Leaves unchanged (zero increment) every member whose increments `dx`, weighted by `weights`,
/// are all below `FROZEN_INCREMENT`.
pub fn freeze_converged(segments: &Segments, dx: &mut [f64], weights: &[f64], scratch: &mut Vec<bool>) {
    scratch.clear();
    scratch.resize(segments.read_by.len(), true);
    for (k, (&v, &w)) in dx.iter().zip(weights).enumerate() {
        if (v * w).abs() >= FROZEN_INCREMENT || !v.is_finite() {
            scratch[segments.member_of[k]] = false;
        }
    }
    for (k, v) in dx.iter_mut().enumerate() {
        if scratch[segments.member_of[k]] {
            *v = 0.0;
        }
    }
}
