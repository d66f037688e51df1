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
//!
//! And at a new time a quiet segment needs no evaluation either: each segment keeps its last
//! evaluation (its `Anchor`) from step to step, and its rows are the anchor's plus the Jacobian
//! block times the moves since, in the window's unknowns and in the reads outside it (the brake
//! cylinders). Each evaluation of an anchored segment checks that model against it, and the
//! defect found sets how long the next is trusted (`LAZY_DEFECT`, `PERIOD_GROWTH`); the front,
//! where the gears cross their kinks, fails the check and is evaluated at every stage.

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

/// A segment's linear model is trusted from its last evaluation for as long as its defect
/// there (the model's rows against the evaluated ones), weighted by the tolerance and times the
/// time since, stays below this: the error the model can have put into the bodies' states.
pub const LAZY_DEFECT: f64 = 0.1;

/// A segment's period grows at most this much at a check.
pub const PERIOD_GROWTH: f64 = 4.0;

/// The window's Jacobian block and tolerance weights, for the rows' linear model.
pub struct Linear<'a> {
    /// Per window column, its rows (window indices) with an entry, and the entries.
    pub pattern: &'a [Vec<usize>],
    pub values: &'a [Vec<f64>],
    /// The DAE unknowns outside the window that its rows read, and per read its rows and
    /// entries.
    pub reads: &'a [usize],
    pub read_pattern: &'a [Vec<usize>],
    pub read_values: &'a [Vec<f64>],
    /// Per window unknown, one over its tolerance.
    pub weights: &'a [f64],
    /// Changes whenever `values` or `read_values` do: the cache keeps each segment's entries
    /// in the order its model reads them, and copies them again only then.
    pub generation: u64,
}

/// The segments of a window: what each evaluates and which rows it gives.
pub struct Segments {
    windows: Vec<Window>,
    /// Per segment, the window indices of its rows (in its own window's unknown order).
    rows: Vec<Vec<usize>>,
    /// Per window unknown, its member (body of the window); per member the range of its
    /// unknowns, when each member's are consecutive (a body's position and velocity).
    member_of: Vec<usize>,
    member_spans: Option<Vec<std::ops::Range<usize>>>,
    /// The members' common number of unknowns, when every span has it (a train's bodies: 2).
    member_width: Option<usize>,
    /// Per member, the segments whose rows read its unknowns (its own and its neighbours').
    read_by: Vec<Vec<usize>>,
    /// Per segment, the window unknowns its rows read (sorted).
    columns: Vec<Vec<usize>>,
    /// The discrete states the window's rows depend on (indices into d).
    discrete: Vec<usize>,
    /// Per window unknown, whether it is a body's position; per member, its position's window
    /// index (`RowCache::model`: the train's travel).
    is_position: Vec<bool>,
    member_position: Vec<Option<usize>>,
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
        let mut seg_columns = vec![Vec::new(); n_segments];
        for (k, &m) in member_of.iter().enumerate() {
            read_by[m].iter().for_each(|&s| seg_columns[s].push(k));
        }
        let discrete = window.discrete_states().to_vec();
        let member_position: Vec<Option<usize>> =
            bodies.iter().map(|&b| sys.position_unknown(b).and_then(|i| unknowns.binary_search(&i).ok())).collect();
        let mut is_position = vec![false; unknowns.len()];
        member_position.iter().flatten().for_each(|&k| is_position[k] = true);
        let member_spans = consecutive_runs(&member_of, bodies.len());
        let member_width = member_spans.as_ref().and_then(|spans| {
            let width = spans.first()?.len();
            spans.iter().all(|s| s.len() == width).then_some(width)
        });
        Some(Segments {
            windows,
            rows,
            member_spans,
            member_width,
            member_of,
            read_by,
            columns: seg_columns,
            discrete,
            is_position,
            member_position,
        })
    }

    /// The number of segments.
    pub fn len(&self) -> usize {
        self.windows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.windows.is_empty()
    }
}
/// Where the window's rows are asked for: the time, the window's unknowns, the whole point
/// (the reads outside the window set at t) and the discrete states.
#[derive(Clone, Copy)]
pub struct At<'a> {
    pub t: f64,
    pub u: &'a [f64],
    pub x: &'a [f64],
    pub d: &'a [f64],
}

/// A segment's last evaluation (its anchor): the time, the unknowns its rows read and the reads
/// outside the window there, and its rows; and how long its linear model is trusted from it.
struct Anchor {
    t: f64,
    u: Vec<f64>,
    r: Vec<f64>,
    f: Vec<f64>,
    period: f64,
}

// By hand for `clone_from`: every attempt saves the anchors (`RowCache::start_attempt`), and
// into the last attempt's vectors that costs no allocation.
impl Clone for Anchor {
    fn clone(&self) -> Anchor {
        Anchor { t: self.t, u: self.u.clone(), r: self.r.clone(), f: self.f.clone(), period: self.period }
    }
    fn clone_from(&mut self, source: &Anchor) {
        self.t = source.t;
        self.u.clone_from(&source.u);
        self.r.clone_from(&source.r);
        self.f.clone_from(&source.f);
        self.period = source.period;
    }
}

/// The rows of a long window: each segment's last evaluation, and the rows of the segments that
/// need none by their linear model from it (`Linear`).
pub struct RowCache {
    /// The last call's time (NaN: none) and window unknowns, against which the Newton
    /// iteration's moves are measured.
    t: f64,
    u: Vec<f64>,
    /// The discrete states the anchors were taken with (those the rows depend on,
    /// `Segments::discrete`): a change invalidates them.
    d: Vec<f64>,
    /// The window's rows as last given.
    f: Vec<f64>,
    anchors: Vec<Option<Anchor>>,
    /// The anchors at the start of the current attempt (`start_attempt`).
    saved: Vec<Option<Anchor>>,
    /// Per read, the segments whose rows read it (from `Linear::read_pattern`, on first use).
    read_segments: Vec<Vec<usize>>,
    /// Per segment, its reads (indices into `Linear::reads`).
    segment_reads: Vec<Vec<usize>>,
    /// Per segment, the linear model's terms: (its row's position, the column's position among
    /// its columns, the column, the entry's index in the column, and for a position column the
    /// position among its columns of the row's own body's position, else the number of its
    /// columns: `RowCache::model` keeps a zero move there, so that no term branches), and
    /// the same for its reads (u32: the model runs over every quiet segment at each new time,
    /// through memory).
    terms: Vec<Vec<[u32; 5]>>,
    read_terms: Vec<Vec<[u32; 5]>>,
    /// Per segment, the Jacobian's entries of its terms and read terms, in their order, as of
    /// the `Linear::generation` stored beside them.
    term_values: Vec<Vec<f64>>,
    read_term_values: Vec<Vec<f64>>,
    term_generation: Vec<Option<u64>>,
    /// Scratch: a segment's moves since its anchor, per column and per read.
    moves: Vec<f64>,
    read_moves: Vec<f64>,
    /// Scratch: per member whether it moved beyond the linear model and whether it moved at
    /// all, per segment whether it is evaluated and whether its model is to be computed.
    large: Vec<bool>,
    moved: Vec<bool>,
    stale: Vec<bool>,
    dirty: Vec<bool>,
    segment_rows: Vec<f64>,
    /// Evaluations of some segments only, and the segments they evaluated.
    pub partial_evaluations: u64,
    pub segment_evaluations: u64,
    /// Partial evaluations that gave some rows by the linear model, and the segments so given.
    pub linear_evaluations: u64,
    pub modelled_segments: u64,
    /// Set when a segment's linear model failed its check (`LAZY_DEFECT`): the rows just
    /// given differ from the model's by more than a Newton iteration's change.
    pub model_failed: bool,
}

impl Default for RowCache {
    fn default() -> Self {
        RowCache {
            t: f64::NAN,
            u: Vec::new(),
            d: Vec::new(),
            f: Vec::new(),
            anchors: Vec::new(),
            saved: Vec::new(),
            read_segments: Vec::new(),
            segment_reads: Vec::new(),
            terms: Vec::new(),
            read_terms: Vec::new(),
            term_values: Vec::new(),
            read_term_values: Vec::new(),
            term_generation: Vec::new(),
            moves: Vec::new(),
            read_moves: Vec::new(),
            large: Vec::new(),
            moved: Vec::new(),
            stale: Vec::new(),
            dirty: Vec::new(),
            segment_rows: Vec::new(),
            partial_evaluations: 0,
            segment_evaluations: 0,
            linear_evaluations: 0,
            modelled_segments: 0,
            model_failed: false,
        }
    }
}

impl RowCache {
    pub fn new() -> RowCache {
        RowCache::default()
    }

    /// Records a whole evaluation of the window's rows `f` at `at`: every segment's anchor (after
    /// checking the linear model against it).
    pub fn store(&mut self, segments: &Segments, linear: Option<&Linear>, at: At, f: &[f64]) {
        self.prepare(segments, linear, at.d);
        self.t = at.t;
        self.u.clear();
        self.u.extend_from_slice(at.u);
        self.f.clear();
        self.f.extend_from_slice(f);
        for s in 0..segments.len() {
            self.anchor(segments, linear, s, at);
        }
    }

    /// A substep's attempt starts: the anchors are kept as they are, to be restored if it fails
    /// (`fail_attempt`): a failed Newton iteration's iterates are no points to linearise about.
    pub fn start_attempt(&mut self) {
        self.saved.clone_from(&self.anchors);
    }

    /// The attempt failed: the anchors it took are dropped for those before it.
    pub fn fail_attempt(&mut self) {
        if self.saved.len() == self.anchors.len() {
            std::mem::swap(&mut self.anchors, &mut self.saved);
        }
        self.t = f64::NAN;
    }

    pub fn clear(&mut self) {
        self.t = f64::NAN;
        self.anchors.iter_mut().for_each(|a| *a = None);
    }

    /// Before a call: the anchors dropped if the discrete states changed, the reads' layout.
    fn prepare(&mut self, segments: &Segments, linear: Option<&Linear>, d: &[f64]) {
        self.check_discrete(segments, d);
        if let Some(l) = linear {
            self.ensure_reads(segments, l);
        }
    }

    /// Drops the anchors when the discrete states the rows depend on changed (the rows are then
    /// another function; a valve's switch elsewhere in the train changes nothing here). Every
    /// call checks; a run of substeps checks first too, before its first attempt saves the
    /// anchors (`start_attempt`), so that a failed attempt cannot restore anchors of other
    /// discrete states.
    pub fn check_discrete(&mut self, segments: &Segments, d: &[f64]) {
        let read = &segments.discrete;
        let same = self.d.len() == read.len() && read.iter().zip(&self.d).all(|(&i, a)| a.to_bits() == d[i].to_bits());
        if !same || self.anchors.len() != segments.len() {
            self.d.clear();
            self.d.extend(read.iter().map(|&i| d[i]));
            self.anchors.clear();
            self.anchors.resize_with(segments.len(), || None);
            self.t = f64::NAN;
        }
    }

    /// The reads of each segment, from the linear model's pattern (once).
    fn ensure_reads(&mut self, segments: &Segments, linear: &Linear) {
        if self.read_segments.len() == linear.reads.len() && self.segment_reads.len() == segments.len() {
            return;
        }
        self.segment_reads = vec![Vec::new(); segments.len()];
        self.read_segments = linear
            .read_pattern
            .iter()
            .map(|rows| {
                let mut segs: Vec<usize> = rows.iter().map(|&r| segments.member_of[r] / SEGMENT_BODIES).collect();
                segs.sort_unstable();
                segs.dedup();
                segs
            })
            .collect();
        for (k, segs) in self.read_segments.iter().enumerate() {
            segs.iter().for_each(|&s| self.segment_reads[s].push(k));
        }
        let index = |i: usize| u32::try_from(i).expect("a window index");
        // Window columns: a body's position is measured from the position of the row's own body.
        let terms_of = |s: usize, columns: &[usize], pattern: &[Vec<usize>], window_columns: bool| {
            let rows = &segments.rows[s];
            let mut terms = Vec::new();
            for (c, &j) in columns.iter().enumerate() {
                for (e, r) in pattern[j].iter().enumerate() {
                    if let Some(p) = rows.iter().position(|q| q == r) {
                        let own = (window_columns && segments.is_position[j])
                            .then(|| segments.member_position[segments.member_of[*r]])
                            .flatten()
                            .and_then(|k| columns.iter().position(|&q| q == k));
                        terms.push([index(p), index(c), index(j), index(e), index(own.unwrap_or(columns.len()))]);
                    }
                }
            }
            terms
        };
        self.terms = (0..segments.len()).map(|s| terms_of(s, &segments.columns[s], linear.pattern, true)).collect();
        self.read_terms =
            (0..segments.len()).map(|s| terms_of(s, &self.segment_reads[s], linear.read_pattern, false)).collect();
        self.term_values = vec![Vec::new(); segments.len()];
        self.read_term_values = vec![Vec::new(); segments.len()];
        self.term_generation = vec![None; segments.len()];
    }

    /// Copies segment `s`'s Jacobian entries into its terms' order, unless they are current.
    fn ensure_term_values(&mut self, linear: &Linear, s: usize) {
        if self.term_generation[s] == Some(linear.generation) {
            return;
        }
        let entry = |values: &[Vec<f64>], t: &[u32; 5]| values[t[2] as usize][t[3] as usize];
        self.term_values[s].clear();
        self.term_values[s].extend(self.terms[s].iter().map(|t| entry(linear.values, t)));
        self.read_term_values[s].clear();
        self.read_term_values[s].extend(self.read_terms[s].iter().map(|t| entry(linear.read_values, t)));
        self.term_generation[s] = Some(linear.generation);
    }

    /// Segment `s`'s rows by the linear model from its anchor, at window unknowns u and point x,
    /// into `out` (its rows, in `Segments::rows` order).
    ///
    /// The positions' moves are taken from the move of the row's own body: a body's rows read the
    /// train's positions through the couplers' extensions (and on a route through the grade and
    /// curvature under it, which change over tens of metres), so the train's travel since the
    /// anchor, metres at a few m/s, changes them by nothing. Multiplied by the travel, the
    /// position entries' sum over a row, which is zero but for the differences' error (about
    /// 1e-5 s⁻² between quiet bodies, more where a difference crossed a gear's kink), was the
    /// model's largest defect. What the grade's change along the travel would add is left to the
    /// check (`anchor`).
    fn model(&mut self, segments: &Segments, linear: &Linear, s: usize, u: &[f64], x: &[f64], out: &mut Vec<f64>) {
        self.ensure_term_values(linear, s);
        let a = self.anchors[s].as_ref().expect("an anchor");
        self.moves.clear();
        self.moves.extend(segments.columns[s].iter().zip(&a.u).map(|(&j, &au)| u[j] - au));
        // The move of a term whose column is not a position (its own body's position is none).
        self.moves.push(0.0);
        self.read_moves.clear();
        self.read_moves.extend(self.segment_reads[s].iter().zip(&a.r).map(|(&k, &ar)| x[linear.reads[k]] - ar));
        out.clear();
        out.extend_from_slice(&a.f);
        for (&[p, c, _, _, own], &v) in self.terms[s].iter().zip(&self.term_values[s]) {
            out[p as usize] += v * (self.moves[c as usize] - self.moves[own as usize]);
        }
        for (&[p, c, ..], &v) in self.read_terms[s].iter().zip(&self.read_term_values[s]) {
            out[p as usize] += v * self.read_moves[c as usize];
        }
    }

    /// Makes `self.f`'s rows of segment `s` (just evaluated at `at`) its anchor.
    /// Before, the linear model from the old anchor is checked against them: its defect, times
    /// the time it was trusted and weighted by the tolerance, sets how long the new one is.
    fn anchor(&mut self, segments: &Segments, linear: Option<&Linear>, s: usize, at: At) {
        let (t, u, x) = (at.t, at.u, at.x);
        let rows = &segments.rows[s];
        let mut period = 0.0;
        if let (Some(l), Some(old)) = (linear, self.anchors[s].as_ref()) {
            let age = t - old.t;
            period = if age < 0.0 { 0.0 } else { old.period };
            if age > 0.0 {
                let mut modelled = std::mem::take(&mut self.segment_rows);
                self.model(segments, l, s, u, x, &mut modelled);
                let defect = rows
                    .iter()
                    .zip(&modelled)
                    .map(|(&r, &m)| ((self.f[r] - m) * l.weights[r]).abs())
                    .fold(0.0, f64::max)
                    * age;
                self.segment_rows = modelled;
                // The defect grows as the square of the time from the anchor, its integral as
                // the cube. A model that failed is not used again until one passes.
                self.model_failed |= defect > LAZY_DEFECT;
                period = if defect > LAZY_DEFECT {
                    0.0
                } else if defect > 0.0 {
                    age * (0.9 * (LAZY_DEFECT / defect).cbrt()).min(PERIOD_GROWTH)
                } else {
                    PERIOD_GROWTH * age
                };
            }
        }
        let (u_cols, r_reads) = match linear {
            Some(l) => (
                segments.columns[s].iter().map(|&j| u[j]).collect(),
                self.segment_reads.get(s).map_or(Vec::new(), |rs| rs.iter().map(|&k| x[l.reads[k]]).collect()),
            ),
            None => (segments.columns[s].iter().map(|&j| u[j]).collect(), Vec::new()),
        };
        let f = rows.iter().map(|&r| self.f[r]).collect();
        self.anchors[s] = Some(Anchor { t, u: u_cols, r: r_reads, f, period });
    }

    /// The window's rows at `at` into `out`, evaluating only the segments that need it, when no
    /// more than half of them do (`At::x` is the point, `Substepper::set_point` at (t, u)).
    /// Returns `Ok(false)` when the window is to be evaluated whole instead.
    ///
    /// Without `linear`, a segment is evaluated when something its rows read changed since its
    /// last evaluation, at the same time only. With it, a segment is evaluated when it reads a
    /// body that moved by `LINEAR_MOVE` of its tolerance or more since the last call at this
    /// time (the Newton iteration's moves), or when its linear model's period is over; the other
    /// segments' rows are their linear model from their last evaluation.
    pub fn evaluate(
        &mut self,
        sys: &System,
        ws: &mut Workspace,
        segments: &Segments,
        linear: Option<&Linear>,
        at: At,
        out: &mut [f64],
    ) -> Result<bool, EvalError> {
        self.prepare(segments, linear, at.d);
        // Exact equality: the moves are measured from the last call at this very time.
        #[allow(clippy::float_cmp)]
        let same_t = self.t == at.t && self.u.len() == at.u.len();
        if (!same_t && linear.is_none()) || self.f.len() != at.u.len() {
            return Ok(false);
        }
        self.mark_moves(segments, linear, same_t, at.u);
        if 2 * self.mark_stale(segments, linear, at.t) > segments.len() {
            return Ok(false);
        }
        if let Some(l) = linear {
            self.model_quiet(segments, l, at);
        }
        self.evaluate_stale(sys, ws, segments, linear, at)?;
        self.partial_evaluations += 1;
        self.t = at.t;
        self.u.copy_from_slice(at.u);
        out.copy_from_slice(&self.f);
        Ok(true)
    }

    /// Per member, whether it moved since the last call (at a new time: all), and whether beyond
    /// the linear model (any move without one).
    fn mark_moves(&mut self, segments: &Segments, linear: Option<&Linear>, same_t: bool, u: &[f64]) {
        let n_members = segments.read_by.len();
        self.large.clear();
        self.large.resize(n_members, false);
        self.moved.clear();
        self.moved.resize(n_members, !same_t);
        if same_t {
            for (k, (a, b)) in u.iter().zip(&self.u).enumerate() {
                if a.to_bits() != b.to_bits() {
                    let big = linear.is_none_or(|l| ((a - b) * l.weights[k]).abs() >= LINEAR_MOVE || !a.is_finite());
                    self.moved[segments.member_of[k]] = true;
                    self.large[segments.member_of[k]] |= big;
                }
            }
        }
    }

    /// Marks the segments to evaluate at time t (they read a body that moved beyond the model,
    /// or their anchor is missing, from a later time, or past its period); returns how many.
    fn mark_stale(&mut self, segments: &Segments, linear: Option<&Linear>, t: f64) -> usize {
        self.stale.clear();
        self.stale.resize(segments.len(), false);
        for (m, _) in self.large.iter().enumerate().filter(|(_, &large)| large) {
            segments.read_by[m].iter().for_each(|&s| self.stale[s] = true);
        }
        for (s, a) in self.anchors.iter().enumerate() {
            match a {
                None => self.stale[s] = true,
                // An anchor from a later time is a failed attempt's: not a model for earlier.
                Some(a) if linear.is_some() && (t < a.t || t - a.t > a.period) => self.stale[s] = true,
                _ => {}
            }
        }
        self.stale.iter().filter(|&&s| s).count()
    }

    /// The rows of the segments not to evaluate by their linear model. A segment none of whose
    /// bodies moved since the last call at this time keeps the rows it was given then.
    fn model_quiet(&mut self, segments: &Segments, linear: &Linear, at: At) {
        self.dirty.clear();
        self.dirty.resize(segments.len(), false);
        for (m, _) in self.moved.iter().enumerate().filter(|(_, &moved)| moved) {
            segments.read_by[m].iter().for_each(|&s| self.dirty[s] = true);
        }
        let mut modelled = std::mem::take(&mut self.segment_rows);
        let mut any = false;
        for s in 0..segments.len() {
            if self.stale[s] || !self.dirty[s] {
                continue;
            }
            self.model(segments, linear, s, at.u, at.x, &mut modelled);
            for (&r, &v) in segments.rows[s].iter().zip(&modelled) {
                any |= self.f[r].to_bits() != v.to_bits();
                self.f[r] = v;
            }
            self.modelled_segments += 1;
        }
        self.segment_rows = modelled;
        self.linear_evaluations += u64::from(any);
    }

    /// Evaluates the marked segments at `at`, each becoming its own anchor.
    fn evaluate_stale(
        &mut self,
        sys: &System,
        ws: &mut Workspace,
        segments: &Segments,
        linear: Option<&Linear>,
        at: At,
    ) -> Result<(), EvalError> {
        for s in 0..segments.len() {
            if !self.stale[s] {
                continue;
            }
            self.segment_rows.resize(segments.rows[s].len(), 0.0);
            if let Err(e) = sys.window_residual(ws, at.t, at.x, at.d, &segments.windows[s], &mut self.segment_rows) {
                self.clear();
                return Err(e);
            }
            for (&r, &v) in segments.rows[s].iter().zip(&self.segment_rows) {
                self.f[r] = v;
            }
            self.anchor(segments, linear, s, at);
            self.segment_evaluations += 1;
        }
        Ok(())
    }
}

/// Leaves unchanged (zero increment) every member whose increments `dx`, weighted by `weights`,
/// are all below `FROZEN_INCREMENT`.
pub fn freeze_converged(segments: &Segments, dx: &mut [f64], weights: &[f64], scratch: &mut Vec<bool>) {
    let converged = |v: f64, w: f64| (v * w).abs() < FROZEN_INCREMENT && v.is_finite();
    if segments.member_width == Some(2) {
        // A train's bodies (position, velocity): fixed-width members, no range per member.
        for (d, w) in dx.chunks_exact_mut(2).zip(weights.chunks_exact(2)) {
            if converged(d[0], w[0]) && converged(d[1], w[1]) {
                d.fill(0.0);
            }
        }
        return;
    }
    if let Some(spans) = &segments.member_spans {
        // Member by member: each member's flag was a read-modify-write per unknown, a chain
        // through memory across the loop.
        for span in spans {
            if dx[span.clone()].iter().zip(&weights[span.clone()]).all(|(&v, &w)| converged(v, w)) {
                dx[span.clone()].iter_mut().for_each(|v| *v = 0.0);
            }
        }
        return;
    }
    scratch.clear();
    scratch.resize(segments.read_by.len(), true);
    for ((&v, &w), &m) in dx.iter().zip(weights).zip(&segments.member_of) {
        scratch[m] &= converged(v, w);
    }
    for (v, &m) in dx.iter_mut().zip(&segments.member_of) {
        if scratch[m] {
            *v = 0.0;
        }
    }
}

/// The ranges of `member_of`'s runs when members 0 .. n each form one run of consecutive
/// entries, in order; else `None`.
fn consecutive_runs(member_of: &[usize], n: usize) -> Option<Vec<std::ops::Range<usize>>> {
    let mut spans: Vec<std::ops::Range<usize>> = Vec::with_capacity(n);
    for (k, &m) in member_of.iter().enumerate() {
        let count = spans.len();
        match spans.last_mut() {
            Some(last) if m + 1 == count => last.end = k + 1,
            _ if m == count => spans.push(k..k + 1),
            _ => return None,
        }
    }
    (spans.len() == n).then_some(spans)
}

#[cfg(test)]
mod tests {
    use super::{At, Linear, RowCache, Segments};

    /// A member's unknowns as consecutive runs: found where each member's entries are
    /// consecutive and in order (as every body's position and velocity in a train's window),
    /// refused otherwise.
    #[test]
    fn members_as_consecutive_runs() {
        assert_eq!(super::consecutive_runs(&[0, 0, 1, 1, 2], 3), Some(vec![0..2, 2..4, 4..5]));
        assert_eq!(super::consecutive_runs(&[0, 1, 0], 2), None);
        assert_eq!(super::consecutive_runs(&[1, 0], 2), None);
        assert_eq!(super::consecutive_runs(&[0, 0], 2), None);
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/train_25_ecp.yaml");
        let (_, sys) = crate::load_system(&path).expect("the 25-car train");
        let segments = Segments::new(&sys, &sys.window(&sys.bodies())).expect("segments");
        assert_eq!(segments.member_spans.as_ref().map(Vec::len), Some(sys.bodies().len()));
        assert_eq!(segments.member_width, Some(2));
    }

    /// Freezing by fixed-width members (a train's bodies) freezes what freezing member by member
    /// does, and member by member what the per-unknown flags do: increments of both signs, far
    /// below and near `FROZEN_INCREMENT`, one of a member's two converged and the other not, and
    /// a NaN (never frozen).
    #[test]
    fn freezing_by_fixed_widths_matches_by_spans_and_by_flags() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/train_25_ecp.yaml");
        let (_, sys) = crate::load_system(&path).expect("the 25-car train");
        let mut segments = Segments::new(&sys, &sys.window(&sys.bodies())).expect("segments");
        let m = segments.member_of.len();
        let weights: Vec<f64> = (0..m).map(|i| 1.0 + (i % 5) as f64).collect();
        let levels = [1e-6, -2e-4, 5e-4, -3e-3, 0.1, f64::NAN, 0.0];
        let dx: Vec<f64> = (0..m).map(|i| levels[(i * 7 + i / 3) % levels.len()] / weights[i]).collect();
        let mut scratch = Vec::new();
        let mut by_width = dx.clone();
        super::freeze_converged(&segments, &mut by_width, &weights, &mut scratch);
        segments.member_width = None;
        let mut by_span = dx.clone();
        super::freeze_converged(&segments, &mut by_span, &weights, &mut scratch);
        segments.member_spans = None;
        let mut by_flag = dx.clone();
        super::freeze_converged(&segments, &mut by_flag, &weights, &mut scratch);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&by_width), bits(&by_span));
        assert_eq!(bits(&by_span), bits(&by_flag));
        let frozen = by_width.iter().zip(&dx).filter(|(a, b)| **a == 0.0 && **b != 0.0).count();
        assert!(frozen > 0 && frozen < m, "{frozen} of {m} unknowns frozen: the case is not mixed");
    }

    /// The rows' linear model does not see the train's travel: moving every body's position by
    /// the same distance leaves every segment's modelled rows at its anchor's, even with position
    /// entries that do not sum to zero over a row (as differences across a gear's kink give);
    /// moving the velocities is modelled as the entries say.
    #[test]
    fn the_linear_model_is_blind_to_the_trains_travel() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/train_25_ecp.yaml");
        let (_, sys) = crate::load_system(&path).expect("the 25-car train");
        let window = sys.window(&sys.bodies());
        let segments = Segments::new(&sys, &window).expect("segments");
        let unknowns = window.unknowns();
        let columns = sys.patterns().dae_columns();
        let pattern: Vec<Vec<usize>> = unknowns
            .iter()
            .map(|&j| columns[j].iter().filter_map(|r| unknowns.binary_search(r).ok()).collect())
            .collect();
        // Entries that follow no law, so that no row's entries sum to zero.
        let values: Vec<Vec<f64>> = pattern
            .iter()
            .enumerate()
            .map(|(j, rows)| rows.iter().map(|&r| 1.0 + ((3 * j + 7 * r) % 5) as f64).collect())
            .collect();
        let weights = vec![1.0; unknowns.len()];
        let linear = Linear {
            pattern: &pattern,
            values: &values,
            reads: &[],
            read_pattern: &[],
            read_values: &[],
            weights: &weights,
            generation: 0,
        };
        let x = vec![0.0; sys.n_unknowns()];
        let d = sys.discrete().initial().to_vec();
        let u0: Vec<f64> = (0..unknowns.len()).map(|k| 100.0 - 3.0 * k as f64).collect();
        let f0: Vec<f64> = (0..unknowns.len()).map(|k| (k as f64).sin()).collect();
        let mut cache = RowCache::new();
        cache.store(&segments, Some(&linear), At { t: 0.0, u: &u0, x: &x, d: &d }, &f0);

        let moved =
            |shift: &dyn Fn(usize) -> f64| -> Vec<f64> { (0..unknowns.len()).map(|k| u0[k] + shift(k)).collect() };
        let travelled = moved(&|k| if segments.is_position[k] { 12.5 } else { 0.0 });
        let slowed = moved(&|k| if segments.is_position[k] { 0.0 } else { -0.25 });
        let mut out = Vec::new();
        for s in 0..segments.len() {
            cache.model(&segments, &linear, s, &travelled, &x, &mut out);
            for (p, &r) in segments.rows[s].iter().enumerate() {
                assert!((out[p] - f0[r]).abs() < 1e-9, "segment {s}, row {r}: {} against {}", out[p], f0[r]);
            }
            cache.model(&segments, &linear, s, &slowed, &x, &mut out);
            for (p, &r) in segments.rows[s].iter().enumerate() {
                let expected: f64 = f0[r]
                    + (0..unknowns.len())
                        .filter(|&j| !segments.is_position[j])
                        .filter_map(|j| pattern[j].iter().position(|&q| q == r).map(|e| values[j][e] * -0.25))
                        .sum::<f64>();
                assert!((out[p] - expected).abs() < 1e-9, "segment {s}, row {r}: {} against {expected}", out[p]);
            }
        }
        assert!(segments.is_position.iter().filter(|&&p| p).count() == sys.bodies().len());
    }
}
