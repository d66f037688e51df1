//! Multirate steps for a train whose local error sits at a few car bodies: the slack run-in
//! front, which needs about 14 steps a second wherever it is and travels down the train at about
//! 4 cars a second (README "Where the cost went"). With one step size the whole train pays for
//! it for a time proportional to its length.
//!
//! Refinement (Savcenco, Hundsdorfer & Verwer 2007, "A multirate time stepping strategy for
//! stiff ordinary differential equations", BIT 47): a step of TR-BDF2 over the whole system whose
//! local error fails only at a few bodies is kept for everything else when the rest's error
//! passes; those bodies and a few on each side (the window) are then integrated again over the
//! step in substeps of their own, reading everything else from the whole step's dense output,
//! and their substeps' values replace the whole step's. The rest's local error is measured in
//! the single-rate norm (weighted, root mean square over all the DAE's unknowns), the window's in
//! the same norm over its own unknowns; each must pass. The bodies just outside the window take
//! their states from the substeps' quadrature of their rows (`Multirate::edge_states`): the
//! couplers at the window's edges then push both sides with the same force at the same instants,
//! and the momentum they carry is conserved. (Held windows inside the train, which would lengthen
//! the run-in's steps further, were tried and are not used: README "Where the cost went",
//! session 17.)
//!
//! Every body apart (session 18): when nothing but the bodies reads their unknowns
//! (`mechanics_mask`), a step whose stages stopped converging at the bodies and converged on the
//! rest (`Stepper::set_mechanics`) is kept for the rest, and the window is every body: no edge.
//! Its Newton matrix is banded (`banded.rs`); `Block` holds the window's Jacobian block and
//! refreshes a few bodies' columns by a small window's evaluations when a substep's Newton
//! iteration slows.
//!
//! A long window (session 19, `segments.rs`): after a stage's first Newton iteration only the
//! front's bodies still move, so later evaluations at the same time evaluate only the segments
//! of 8 bodies that read a body that moved, and bodies far below their tolerance stay put;
//! bodies that moved little change the rows by the window's Jacobian block (session 20).

use super::banded::BandedLu;
use super::body_chain::BodyChainLu;
use super::segments::{freeze_converged, At, Linear, RowCache, Segments};
use super::trbdf2::{dense_weights, interpolate, StepFailure, ERR_CONST, GAMMA};
use super::NewtonOptions;
use crate::system::{System, Window, Workspace};
use nalgebra::DMatrix;

const D: f64 = GAMMA / 2.0;

/// How many times a stage's Newton iteration may refresh the columns near its worst body
/// (`Substepper::refresh_near`) before a slow contraction fails it; a failure with a Jacobian
/// from before the substep recomputes the window's whole Jacobian. Once (sessions 18-20): on the
/// 300-car stop 307 whole Jacobians, 1 550 885 bodies evaluated; twice 165 and 1 219 494; three
/// times 142 and 1 187 776 (75 cars: 97 / 55 / 56 Jacobians, 272 881 / 251 088 / 258 361 bodies).
const NEAR_REFRESHES: usize = 3;

/// When and how wide a window is used.
#[derive(Clone, Debug)]
pub struct Settings {
    /// A body is at the front when its share of the step's squared local error is at least this
    /// fraction of the largest body's.
    pub flag_fraction: f64,
    /// ... and the window is used only when the bodies at the front carry at least this share of
    /// the squared local error of the whole step (else the error is elsewhere: a valve's transient).
    pub min_error_share: f64,
    /// Bodies on each side of the front in the window.
    pub buffer_bodies: usize,
    /// A window of more than this fraction of the bodies is not used (single-rate is cheaper).
    pub max_window_fraction: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings { flag_fraction: 0.05, min_error_share: 0.5, buffer_bodies: 3, max_window_fraction: 0.25 }
    }
}

/// Counts for `summary.json`.
#[derive(Default, Debug, Clone, serde::Serialize)]
pub struct MultirateStats {
    /// Steps taken with a window, and their substeps.
    pub multirate_steps: u64,
    pub substeps: u64,
    pub substep_rejections: u64,
    /// Jacobian blocks of a window by its own differences (one evaluation per colour, counted in
    /// `window_evaluations`).
    pub jacobians: u64,
    /// Evaluations of a window's rows (each costs its few bodies' components) ...
    pub window_evaluations: u64,
    /// ... and those of a long window that evaluated only the segments where a body moved
    /// (`segments.rs`), with the segments they evaluated.
    pub partial_evaluations: u64,
    pub segment_evaluations: u64,
    /// ... of which those that moved some rows by the window's linear model instead.
    pub linear_evaluations: u64,
    /// The segments given by their linear model in those.
    pub modelled_segments: u64,
    /// Steps whose stages converged on the brake side alone and whose bodies were all
    /// integrated by substeps (`Multirate::use_all_bodies`); counted in `multirate_steps` too.
    pub mechanics_steps: u64,
    /// Factorisations of a window's Newton matrix, and of those the ones by the banded LU with
    /// pivoting (the others by positions first, `body_chain.rs`).
    pub factorizations: u64,
    pub banded_factorizations: u64,
}

/// One substep of the window: its start, size, and the window's unknowns at its start, stage
/// and end (dense output, as a step's).
pub struct Substep {
    pub t0: f64,
    pub h: f64,
    pub u0: Vec<f64>,
    pub ug: Vec<f64>,
    pub u1: Vec<f64>,
    /// The same for the bodies just outside the window, by the substeps' quadrature of their
    /// rows (`Multirate::edge_states`; empty before).
    pub edge: [Vec<f64>; 3],
}

/// The window's solution over a step.
pub struct WindowSolution {
    /// The window's DAE unknowns.
    pub unknowns: Vec<usize>,
    pub substeps: Vec<Substep>,
    /// The window's unknowns at the step's end, and their derivative there.
    pub at_end: Vec<f64>,
    pub f_end: Vec<f64>,
    /// The DAE unknowns of the bodies just outside the window (`Substep::edge`).
    pub edge_unknowns: Vec<usize>,
}

impl WindowSolution {
    /// Overwrites the window's unknowns in `out` with their value at time `t` of the substeps.
    pub fn at(&self, t: f64, out: &mut [f64]) {
        let Some(k) = self.substeps.iter().position(|s| t <= s.t0 + s.h).or(self.substeps.len().checked_sub(1)) else {
            return;
        };
        let s = &self.substeps[k];
        let theta = ((t - s.t0) / s.h).clamp(0.0, 1.0);
        let mut u = vec![0.0; s.u0.len()];
        interpolate(&s.u0, &s.ug, &s.u1, theta, &mut u);
        for (&i, v) in self.unknowns.iter().zip(u) {
            out[i] = v;
        }
        if !s.edge[0].is_empty() {
            let mut e = vec![0.0; s.edge[0].len()];
            interpolate(&s.edge[0], &s.edge[1], &s.edge[2], theta, &mut e);
            for (&i, v) in self.edge_unknowns.iter().zip(e) {
                out[i] = v;
            }
        }
    }
}

/// The window in use.
struct Active {
    /// Indices into `Multirate::bodies`.
    members: Vec<usize>,
    window: Window,
    /// Per DAE unknown: in the window.
    mask: Vec<bool>,
    /// The unknowns outside the window that the window's rows read (the Jacobian pattern).
    reads: Vec<usize>,
    /// The window's Jacobian block and Newton matrix (taken out while the substeps run).
    block: Block,
    /// The bodies just outside the window, whose rows the edge couplers reach, and what those
    /// rows read outside the window (`Multirate::edge_states`).
    edge: Window,
    edge_reads: Vec<usize>,
}

/// The window's Jacobian block, its Newton matrix, and what refreshes a few bodies' columns.
#[derive(Default)]
struct Block {
    /// Per window column, its rows (window indices) with an entry; a colouring of the columns
    /// for their differences; the block's bandwidths.
    pattern: Vec<Vec<usize>>,
    colours: Vec<Vec<usize>>,
    bandwidths: (usize, usize),
    values: Vec<Vec<f64>>,
    /// The time of the point the values were computed at as a whole (by the window's own
    /// differences, or in the whole Jacobian they were copied from).
    values_t: f64,
    /// Whether the values are to be recomputed, and whether they were computed at this
    /// substep's start (a Newton failure then shrinks the substep, else it recomputes them).
    valid: bool,
    fresh: bool,

    /// W = I - c J factorised.
    w: WindowMatrix,
    /// The window's bodies (components), per window unknown its member, per member its window
    /// unknowns and its neighbours in the window.
    member_bodies: Vec<usize>,
    member_of: Vec<usize>,
    member_unknowns: Vec<Vec<usize>>,
    member_neighbours: Vec<Vec<usize>>,
    /// Per member, when used: the rows of it, its neighbours and theirs, the columns they read
    /// and the small window that evaluates those rows (`Block::ensure_near`,
    /// `Substepper::refresh_near`).
    near: std::collections::HashMap<usize, Near>,
    /// A long window's segments (`segments.rs`); `None` for a short one.
    segments: Option<Segments>,
    /// The DAE unknowns outside the window its rows read; per read, its rows (window indices)
    /// and the Jacobian's entries there (for the rows' linear model); the reads coloured.
    reads: Vec<usize>,
    read_pattern: Vec<Vec<usize>>,
    read_values: Vec<Vec<f64>>,
    read_colours: Vec<Vec<usize>>,
    /// Counts the changes of `values` and `read_values` (`segments::Linear::generation`).
    generation: u64,
    /// A long window's rows by segments, kept from step to step (`segments::RowCache`).
    cache: RowCache,
    /// The last substep of the last refined step, for the next step's first predictor.
    last_substep: Option<Substep>,
}

/// A window's Newton matrix W = I - c J, factorised by positions first (`body_chain.rs`) where
/// its pattern and values allow, else by the banded LU with pivoting; the storage of both kept
/// for the next factorisation.
#[derive(Default)]
struct WindowMatrix {
    chain: Option<BodyChainLu>,
    /// The `Block::generation` of the J the chain holds.
    chain_generation: Option<u64>,
    banded: Option<BandedLu>,
    factored: Option<Factored>,
    c: f64,
    /// Factorisations since the counts were last taken, all and by the banded LU.
    factorizations: u64,
    banded_factorizations: u64,
}

#[derive(Clone, Copy)]
enum Factored {
    Chain,
    Banded,
}

impl WindowMatrix {
    fn new(pattern: &[Vec<usize>]) -> WindowMatrix {
        let chain = BodyChainLu::fits(pattern).then(BodyChainLu::default);
        WindowMatrix { chain, c: f64::NAN, ..WindowMatrix::default() }
    }

    /// Factorises W = I - c J for J of `generation` (`Block::generation`: the chain keeps J
    /// in its own layout from one factorisation to the next); false when W is singular.
    fn factor(&mut self, c: f64, jacobian: (&[Vec<usize>], &[Vec<f64>], u64), (kl, ku): (usize, usize)) -> bool {
        let (pattern, values, generation) = jacobian;
        self.c = c;
        self.factored = None;
        self.factorizations += 1;
        if let Some(chain) = &mut self.chain {
            if self.chain_generation != Some(generation) {
                chain.load_jacobian(pattern, values);
                self.chain_generation = Some(generation);
            }
            if chain.factor_loaded(c) {
                self.factored = Some(Factored::Chain);
                return true;
            }
        }
        self.banded_factorizations += 1;
        let banded = self.banded.get_or_insert_with(|| BandedLu::new(pattern.len(), kl, ku));
        banded.set_identity_minus(c, pattern, values);
        if banded.factor() {
            self.factored = Some(Factored::Banded);
        }
        self.factored.is_some()
    }

    /// Solves W x = b in place (after a successful `factor`).
    fn solve(&self, b: &mut [f64]) {
        match self.factored.expect("factorised") {
            Factored::Chain => self.chain.as_ref().expect("the chain's storage").solve(b),
            Factored::Banded => self.banded.as_ref().expect("the banded storage").solve(b),
        }
    }
}

/// A few bodies' Jacobian rows, the columns they read, and the window that evaluates them.
struct Near {
    /// Window indices of the columns, coloured; per column, per row of its pattern, the row's
    /// index in `rows` when it is one of the refreshed rows (else the entry is kept).
    colours: Vec<Vec<usize>>,
    row_in_rows: Vec<Vec<Option<usize>>>,
    columns: Vec<usize>,
    rows: Window,
}

impl Block {
    fn new(
        sys: &System,
        window: &Window,
        reads: &[usize],
        member_bodies: Vec<usize>,
        member_neighbours: Vec<Vec<usize>>,
    ) -> Block {
        let unknowns = window.unknowns();
        let pattern = block_pattern(sys, unknowns);
        let read_pattern: Vec<Vec<usize>> = {
            let columns = sys.patterns().dae_columns();
            reads.iter().map(|&j| columns[j].iter().filter_map(|r| unknowns.binary_search(r).ok()).collect()).collect()
        };
        let member_unknowns: Vec<Vec<usize>> = member_bodies
            .iter()
            .map(|&b| sys.state_unknowns(b).filter_map(|i| unknowns.binary_search(&i).ok()).collect())
            .collect();
        let mut member_of = vec![0; unknowns.len()];
        for (m, list) in member_unknowns.iter().enumerate() {
            list.iter().for_each(|&k| member_of[k] = m);
        }
        let segments = Segments::new(sys, window);
        Block {
            segments,
            reads: reads.to_vec(),
            read_values: read_pattern.iter().map(|rows| vec![0.0; rows.len()]).collect(),
            read_colours: crate::compiler::colour_columns(&read_pattern, pattern.len(), |_| true),
            read_pattern,
            cache: RowCache::new(),
            colours: crate::compiler::colour_columns(&pattern, pattern.len(), |_| true),
            bandwidths: BandedLu::bandwidths(&pattern),
            values: pattern.iter().map(|rows| vec![0.0; rows.len()]).collect(),
            values_t: f64::NEG_INFINITY,
            w: WindowMatrix::new(&pattern),
            pattern,
            member_bodies,
            member_of,
            member_unknowns,
            member_neighbours,
            ..Block::default()
        }
    }

    /// Factorises W = I - c J, unless it is factorised for a c within `refactor_above` of it;
    /// false when W is singular.
    fn factor(&mut self, c: f64, refactor_above: f64) -> bool {
        if self.w.factored.is_some() && (c / self.w.c - 1.0).abs() <= refactor_above {
            return true;
        }
        self.w.factor(c, (&self.pattern, &self.values, self.generation), self.bandwidths)
    }

    /// Forgets the factorisation (the next `factor` makes a new one), keeping its storage.
    fn drop_lu(&mut self) {
        self.w.factored = None;
    }

    /// The rows' linear model (`segments::Linear`) with tolerance weights `weights`.
    fn linear<'b>(&'b self, weights: &'b [f64]) -> Linear<'b> {
        Linear {
            pattern: &self.pattern,
            values: &self.values,
            reads: &self.reads,
            read_pattern: &self.read_pattern,
            read_values: &self.read_values,
            weights,
            generation: self.generation,
        }
    }

    /// The rows of member `m`, its neighbours and theirs, and every column those rows read,
    /// with the small window that evaluates those rows. (The rows of `m` and its neighbours
    /// alone: on the 300-car stop 31 window Jacobians and 26.76 G instructions against 31 and
    /// 26.32 G; 75 cars 15 and 5.90 G against 9 and 5.83 G.)
    ///
    /// Whole rows, not whole columns: a row whose entries came from two points is not the
    /// linearisation of anything. A body's rows read the positions of its neighbours only through
    /// the couplers' extensions, so at one point their position entries sum to zero and the rows'
    /// linear model (`segments::Linear`) is blind to the train's own travel; with the columns of
    /// three bodies refreshed as the front passed, the rows at the edges of each refresh kept
    /// entries from before, summed to 10-36 s⁻² in the run-in's wake on the 300-car stop, and
    /// modelled the 0.2 m a substep travels as 2-7 m/s² of acceleration, so every segment
    /// there failed its check and was evaluated at every stage (README "Where the cost went",
    /// session 23).
    fn ensure_near(&mut self, sys: &System, m: usize) {
        if !self.near.contains_key(&m) {
            let within_one = |k: usize| std::iter::once(k).chain(self.member_neighbours[k].iter().copied());
            let mut row_members: Vec<usize> = within_one(m).flat_map(within_one).collect();
            row_members.sort_unstable();
            row_members.dedup();
            let mut column_members: Vec<usize> = row_members.iter().flat_map(|&k| within_one(k)).collect();
            column_members.sort_unstable();
            column_members.dedup();
            let columns: Vec<usize> =
                column_members.iter().flat_map(|&k| self.member_unknowns[k].iter().copied()).collect();
            let rows = sys.window(&row_members.iter().map(|&k| self.member_bodies[k]).collect::<Vec<_>>());
            // The small window's unknowns are its bodies' states: in window indices, sorted alike.
            let mut sorted: Vec<usize> =
                row_members.iter().flat_map(|&k| self.member_unknowns[k].iter().copied()).collect();
            sorted.sort_unstable();
            let row_in_rows: Vec<Vec<Option<usize>>> = columns
                .iter()
                .map(|&j| self.pattern[j].iter().map(|r| sorted.binary_search(r).ok()).collect())
                .collect();
            // Columns that share none of the refreshed rows share a colour.
            let local_pattern: Vec<Vec<usize>> =
                row_in_rows.iter().map(|rows| rows.iter().flatten().copied().collect()).collect();
            let colours = crate::compiler::colour_columns(&local_pattern, sorted.len(), |_| true)
                .into_iter()
                .map(|c| c.into_iter().map(|k| columns[k]).collect())
                .collect();
            self.near.insert(m, Near { colours, row_in_rows, columns, rows });
        }
    }
}

/// Where a substep starts: the window's unknowns and their derivative there, and the substep
/// before it in this step (for the predictors; `None` for the first, and in a short window).
struct SubstepStart<'a> {
    u0: &'a [f64],
    f0: &'a [f64],
    previous: Option<&'a Substep>,
}

/// An attempted substep: the stage and end values, the derivative at the end, the local error.
struct SubstepResult {
    ug: Vec<f64>,
    u1: Vec<f64>,
    f1: Vec<f64>,
    est: Vec<f64>,
}

pub struct Multirate {
    pub settings: Settings,
    /// The body components, and per DAE unknown the body it belongs to.
    bodies: Vec<usize>,
    body_of: Vec<Option<usize>>,
    /// Per body: the bodies its rows read (its coupled neighbours).
    neighbours: Vec<Vec<usize>>,
    /// Per DAE row: the columns with an entry.
    row_columns: Vec<Vec<usize>>,
    active: Option<Active>,
    /// The window of every body, kept while a smaller one is in use (it is costly to build).
    all_bodies: Option<Active>,
    /// Whether no row but the bodies' own reads a body's unknowns (the brake side does not
    /// depend on the train's motion): the bodies can then be integrated apart as a whole.
    separable: bool,
    /// The last accepted substep's size: the next step's substeps start at twice it.
    h_sub: f64,
    pub stats: MultirateStats,
}

/// A failed attempt of the window's substeps.
pub enum WindowFailure {
    Step(StepFailure),
    /// The substeps collapsed below the smallest step: the step is to be retried smaller.
    Collapsed,
}

impl From<StepFailure> for WindowFailure {
    fn from(f: StepFailure) -> Self {
        WindowFailure::Step(f)
    }
}

/// What the substeps need of the whole step and of the tolerances.
pub struct Start<'s> {
    pub t: f64,
    pub h: f64,
    /// The whole step's start, stage and end (its dense output, read outside the window).
    pub x0: &'s [f64],
    pub xg: &'s [f64],
    pub x1: &'s [f64],
    /// f at the start (the residual's state rows are the derivatives times M).
    pub f0: &'s [f64],
    pub d: &'s [f64],
    pub rtol: f64,
    pub atol: f64,
    pub newton: &'s NewtonOptions,
    pub h_min: f64,
}

impl Multirate {
    /// `None` for a system without car bodies.
    pub fn new(sys: &System, settings: Settings) -> Option<Multirate> {
        let bodies = sys.bodies();
        if bodies.len() < 2 {
            return None;
        }
        let n = sys.n_unknowns();
        let mut body_of = vec![None; n];
        for (k, &b) in bodies.iter().enumerate() {
            sys.state_unknowns(b).for_each(|i| body_of[i] = Some(k));
        }
        let mut row_columns = vec![Vec::new(); n];
        for (j, rows) in sys.patterns().dae_columns().iter().enumerate() {
            for &r in rows {
                row_columns[r].push(j);
            }
        }
        let neighbours = bodies
            .iter()
            .enumerate()
            .map(|(k, &b)| {
                let mut nb: Vec<usize> = sys
                    .state_unknowns(b)
                    .flat_map(|r| row_columns[r].iter().filter_map(|&j| body_of[j]))
                    .filter(|&o| o != k)
                    .collect();
                nb.sort_unstable();
                nb.dedup();
                nb
            })
            .collect();
        // The substeps assume unit mass rows on the bodies' states.
        let unit = sys.patterns().mass_is_identity()
            || bodies.iter().all(|&b| {
                sys.state_unknowns(b).all(|r| {
                    let entries: Vec<_> = sys.patterns().mass().iter().filter(|e| e.0 == r).collect();
                    entries.len() == 1 && entries[0].1 == r && entries[0].2 == 1.0
                })
            });
        let separable = (0..n).all(|r| body_of[r].is_some() || row_columns[r].iter().all(|&j| body_of[j].is_none()));
        unit.then(|| Multirate {
            settings,
            bodies,
            body_of,
            neighbours,
            row_columns,
            active: None,
            all_bodies: None,
            separable,
            h_sub: f64::INFINITY,
            stats: MultirateStats::default(),
        })
    }

    /// Sets the window's Jacobian block from the whole Jacobian's values, `column(j)` giving DAE
    /// column j's rows and values, computed at time `computed_at` (the substeps start with it; a
    /// substep's Newton failure recomputes it by the window's own differences). A block the
    /// window computed later itself is kept: the whole Jacobian's bodies' columns can be many
    /// steps old (on the 300-car stop, 55 whole Jacobians against 195 steps of substeps).
    pub fn set_jacobian<'j>(&mut self, computed_at: f64, column: impl Fn(usize) -> (&'j [usize], &'j [f64])) {
        if let Some(a) = self.active.as_mut() {
            let unknowns = a.window.unknowns();
            let block = &mut a.block;
            if block.values_t <= computed_at {
                for (b, &j) in unknowns.iter().enumerate() {
                    let (rows, values) = column(j);
                    for (k, &r) in block.pattern[b].iter().enumerate() {
                        let at = rows.iter().position(|&i| i == unknowns[r]);
                        block.values[b][k] = at.map_or(0.0, |p| values[p]);
                    }
                }
                for (k, &j) in block.reads.iter().enumerate() {
                    let (rows, values) = column(j);
                    for (e, &r) in block.read_pattern[k].iter().enumerate() {
                        let at = rows.iter().position(|&i| i == unknowns[r]);
                        block.read_values[k][e] = at.map_or(0.0, |p| values[p]);
                    }
                }
                block.values_t = computed_at;
                block.generation += 1;
            }
            block.valid = true;
            block.fresh = false;
            block.drop_lu();
        }
    }

    /// The window's Jacobian block by columns (window indices), when there is a window.
    pub fn window_jacobian_values(&self) -> Option<&[Vec<f64>]> {
        self.active.as_ref().map(|a| &a.block.values[..])
    }

    /// Chooses the window from a whole step's local errors (`weighted_error`, error times weight
    /// per DAE unknown): the bodies within `Settings::flag_fraction` of the largest body's share,
    /// when together they carry `Settings::min_error_share` of it. Returns whether there is one.
    pub fn choose(&mut self, sys: &System, weighted_error: &[f64]) -> bool {
        let n = weighted_error.len() as f64;
        let mut per_body = vec![0.0; self.bodies.len()];
        let mut total = 0.0;
        for (i, e) in weighted_error.iter().enumerate() {
            let e2 = e * e / n;
            total += e2;
            if let Some(b) = self.body_of[i] {
                per_body[b] += e2;
            }
        }
        let largest = per_body.iter().copied().fold(0.0, f64::max);
        if largest <= 0.0 || !largest.is_finite() {
            self.drop_window();
            return false;
        }
        let front: Vec<usize> =
            (0..per_body.len()).filter(|&b| per_body[b] >= self.settings.flag_fraction * largest).collect();
        let share: f64 = front.iter().map(|&b| per_body[b]).sum::<f64>() / total;
        if share < self.settings.min_error_share {
            self.drop_window();
            return false;
        }
        self.use_window(sys, front)
    }

    /// The whole step's error outside the window, in the single-rate norm.
    pub fn complement_error(&self, weighted_error: &[f64]) -> f64 {
        let Some(a) = &self.active else { return f64::INFINITY };
        let n = weighted_error.len() as f64;
        let sum: f64 = weighted_error.iter().zip(&a.mask).filter(|(_, &m)| !m).map(|(e, _)| e * e).sum();
        (sum / n).sqrt()
    }

    /// Per DAE unknown, whether it is a body's, when the bodies can be integrated apart (no
    /// other row reads them; `Stepper::set_mechanics`).
    pub fn mechanics_mask(&self) -> Option<Vec<bool>> {
        self.separable.then(|| self.body_of.iter().map(Option::is_some).collect())
    }

    /// Makes the window every body (no edge: nothing outside reads them), for a step whose
    /// stages converged on the brake side alone. Only when `mechanics_mask` is `Some`.
    pub fn use_all_bodies(&mut self, sys: &System) {
        if self.active.as_ref().is_some_and(|a| a.members.len() == self.bodies.len()) {
            return;
        }
        if let Some(all) = self.all_bodies.take() {
            self.active = Some(all);
            return;
        }
        let all: Vec<usize> = (0..self.bodies.len()).collect();
        let saved = self.settings.max_window_fraction;
        self.settings.max_window_fraction = 1.0;
        self.use_window(sys, all);
        self.settings.max_window_fraction = saved;
    }

    /// No window in use; the window of every body is kept for its next use.
    fn drop_window(&mut self) {
        match self.active.take() {
            Some(a) if a.members.len() == self.bodies.len() => self.all_bodies = Some(a),
            _ => {}
        }
    }

    /// The window of `front` and its buffer; false (and no window) when it is too wide.
    fn use_window(&mut self, sys: &System, mut members: Vec<usize>) -> bool {
        for _ in 0..self.settings.buffer_bodies {
            let next: Vec<usize> = members.iter().flat_map(|&b| self.neighbours[b].iter().copied()).collect();
            members.extend(next);
            members.sort_unstable();
            members.dedup();
        }
        if members.len() as f64 > self.settings.max_window_fraction * self.bodies.len() as f64 {
            self.drop_window();
            return false;
        }
        if self.active.as_ref().is_some_and(|a| a.members == members) {
            return true;
        }
        self.drop_window();
        let window = sys.window(&members.iter().map(|&b| self.bodies[b]).collect::<Vec<_>>());
        let mut mask = vec![false; sys.n_unknowns()];
        window.unknowns().iter().for_each(|&i| mask[i] = true);
        let mut reads: Vec<usize> =
            window.unknowns().iter().flat_map(|&r| self.row_columns[r].iter().copied()).filter(|&j| !mask[j]).collect();
        reads.sort_unstable();
        reads.dedup();
        let outside: Vec<usize> = members
            .iter()
            .flat_map(|&b| self.neighbours[b].iter().copied())
            .filter(|b| !members.contains(b))
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .collect();
        let edge = sys.window(&outside.iter().map(|&b| self.bodies[b]).collect::<Vec<_>>());
        let mut edge_reads: Vec<usize> = edge
            .unknowns()
            .iter()
            .flat_map(|&r| self.row_columns[r].iter().copied())
            .chain(edge.unknowns().iter().copied())
            .filter(|&j| !mask[j])
            .collect();
        edge_reads.sort_unstable();
        edge_reads.dedup();
        let member_bodies = members.iter().map(|&b| self.bodies[b]).collect();
        let member_neighbours = members
            .iter()
            .map(|&b| self.neighbours[b].iter().filter_map(|o| members.binary_search(o).ok()).collect())
            .collect();
        let block = Block::new(sys, &window, &reads, member_bodies, member_neighbours);
        self.active = Some(Active { members, window, mask, reads, block, edge, edge_reads });
        true
    }

    /// The states of the bodies just outside the window over the substeps, by the substeps'
    /// quadrature: their rows evaluated at each substep's three instants, with the window at its
    /// substeps' values and everything else on the whole step's dense output (`start`), combined
    /// as the substep's stages combine them (TR-BDF2's weights √2/4, √2/4, γ/2 at the end). The
    /// edge couplers then push the bodies on both sides with the same force at the same instants,
    /// so the momentum they carry across the window's edge is conserved; the whole step's own
    /// quadrature, two samples of the window's motion, left the run-in front's neighbours
    /// 0.035 m/s off (README "Where the cost went"). The values go into `window`'s substeps (its
    /// dense output); returns the edge unknowns' values at the step's end.
    pub fn edge_states(
        &mut self,
        sys: &System,
        ws: &mut Workspace,
        start: &Start,
        window: &mut WindowSolution,
    ) -> Result<Vec<(usize, f64)>, StepFailure> {
        let Some(a) = self.active.as_ref().filter(|a| !a.edge.unknowns().is_empty()) else { return Ok(Vec::new()) };
        let rows = a.edge.unknowns();
        let mut x = start.x0.to_vec();
        let mut f = [vec![0.0; rows.len()], vec![0.0; rows.len()], vec![0.0; rows.len()]];
        let mut e: Vec<f64> = rows.iter().map(|&i| start.x0[i]).collect();
        let w = std::f64::consts::SQRT_2 / 4.0;
        for sub in &mut window.substeps {
            for (k, (frac, u)) in [(0.0, &sub.u0), (GAMMA, &sub.ug), (1.0, &sub.u1)].into_iter().enumerate() {
                let tau = sub.t0 + frac * sub.h;
                let [l0, lg, l1] = dense_weights((tau - start.t) / start.h);
                for &i in &a.edge_reads {
                    x[i] = l0 * start.x0[i] + lg * start.xg[i] + l1 * start.x1[i];
                }
                for (&i, &v) in window.unknowns.iter().zip(u.iter()) {
                    x[i] = v;
                }
                sys.window_residual(ws, tau, &x, start.d, &a.edge, &mut f[k]).map_err(StepFailure::Eval)?;
                self.stats.window_evaluations += 1;
            }
            let h = sub.h;
            let eg: Vec<f64> = (0..rows.len()).map(|i| e[i] + D * h * (f[0][i] + f[1][i])).collect();
            let e1: Vec<f64> = (0..rows.len()).map(|i| e[i] + h * (w * (f[0][i] + f[1][i]) + D * f[2][i])).collect();
            sub.edge = [std::mem::replace(&mut e, e1.clone()), eg, e1];
        }
        window.edge_unknowns = rows.to_vec();
        Ok(rows.iter().copied().zip(e).collect())
    }

    /// The window's substeps over the whole step, everything else read from its dense output.
    pub fn refine(&mut self, sys: &System, ws: &mut Workspace, start: &Start) -> Result<WindowSolution, WindowFailure> {
        let mut active = self.active.take().expect("refine with a window");
        let result = self.substeps(sys, ws, start, start.h, &mut active);
        self.active = Some(active);
        result
    }

    fn substeps(
        &mut self,
        sys: &System,
        ws: &mut Workspace,
        start: &Start,
        h_step: f64,
        a: &mut Active,
    ) -> Result<WindowSolution, WindowFailure> {
        let unknowns = a.window.unknowns().to_vec();
        let rate: Vec<[f64; 3]> = a.reads.iter().map(|&i| [start.x0[i], start.xg[i], start.x1[i]]).collect();
        let mut sub = Substepper {
            sys,
            ws,
            d: start.d,
            x: start.x0.to_vec(),
            reads_at: f64::NAN,
            t0: start.t,
            h_step,
            reads: &a.reads,
            rate: &rate,
            window: &a.window,
            unknowns: &unknowns,
            // The window's own RMS: each body at the front is held to the tolerance whatever the
            // train's length. Over all the DAE's unknowns (the single-rate norm), a cushioned
            // coupler's impact peak came out 8 % low at rtol 1e-5 (795 kN against 862
            // single-rate); with it, 851 kN.
            n_total: unknowns.len() as f64,
            weights: vec![0.0; unknowns.len()],
            evaluations: 0,
            cache: RowCache::new(),
            frozen: Vec::new(),
        };
        let t_end = start.t + h_step;
        let mut t = start.t;
        let mut u: Vec<f64> = unknowns.iter().map(|&i| start.x0[i]).collect();
        let mut fu: Vec<f64> = unknowns.iter().map(|&i| start.f0[i]).collect();
        // The substeps start at twice the last accepted one (at most the whole step).
        let mut h = (2.0 * self.h_sub).min(h_step);
        let mut substeps: Vec<Substep> = Vec::new();
        let mut block = std::mem::take(&mut a.block);
        block.drop_lu();
        sub.cache = std::mem::take(&mut block.cache);
        if let Some(segments) = &block.segments {
            sub.cache.check_discrete(segments, start.d);
        }
        let last_substep = block.last_substep.take();
        let mut failure = None;
        while t < t_end - 1e-12 * t_end.abs().max(1.0) {
            if t + 1.05 * h >= t_end {
                h = t_end - t;
            }
            if h < start.h_min {
                failure = Some(WindowFailure::Collapsed);
                break;
            }
            sub.set_weights(&u, start.atol, start.rtol);
            if !block.valid {
                if let Err(e) = self.refresh_jacobian(&mut sub, t, &u, &mut block) {
                    failure = Some(e.into());
                    break;
                }
            }
            if !block.factor(D * h, start.newton.refactor_above) {
                // Singular: a smaller substep, or a fresh Jacobian first.
                self.stats.substep_rejections += 1;
                shrink_or_refresh(&mut block, &mut h);
                continue;
            }
            let previous = previous_substep(&block, &substeps, last_substep.as_ref(), t, &u);
            sub.cache.start_attempt();
            let from = SubstepStart { u0: &u, f0: &fu, previous };
            let attempt = match sub.attempt(t, h, from, &mut block, start.newton) {
                Ok(at) => at,
                Err(e) => {
                    failure = Some(e.into());
                    break;
                }
            };
            let Some(s) = attempt else {
                sub.cache.fail_attempt();
                self.stats.substep_rejections += 1;
                shrink_or_refresh(&mut block, &mut h);
                continue;
            };
            let err2 = sub.squared_norm(&s.est);
            if err2 > 1.0 {
                sub.cache.fail_attempt();
                self.stats.substep_rejections += 1;
                h *= (0.9 * err2.powf(-1.0 / 6.0)).clamp(0.1, 0.9);
                continue;
            }
            let (u0, edge) = (std::mem::take(&mut u), [Vec::new(), Vec::new(), Vec::new()]);
            substeps.push(Substep { t0: t, h, u0, ug: s.ug, u1: s.u1.clone(), edge });
            self.stats.substeps += 1;
            self.h_sub = h;
            block.fresh = false;
            t += h;
            u = s.u1;
            fu = s.f1;
            // The step size is kept when it would grow by less than 1.5 (its factorisation then
            // serves again).
            let factor = if err2 == 0.0 { 4.0 } else { (0.9 * err2.powf(-1.0 / 6.0)).clamp(0.2, 4.0) };
            if !(1.0..1.5).contains(&factor) {
                h *= factor;
            }
        }
        self.count_evaluations(&mut sub, &mut block);
        block.cache = std::mem::take(&mut sub.cache);
        a.block = block;
        if let Some(f) = failure {
            return Err(f);
        }
        if let Some(last) = substeps.last() {
            a.block.last_substep = Some(Substep {
                t0: last.t0,
                h: last.h,
                u0: last.u0.clone(),
                ug: last.ug.clone(),
                u1: last.u1.clone(),
                edge: Default::default(),
            });
        }
        Ok(WindowSolution { unknowns, substeps, at_end: u, f_end: fu, edge_unknowns: Vec::new() })
    }

    /// The window's Jacobian block anew at (t, u), and for a long window its entries in the
    /// reads outside it; the factorisation is dropped.
    fn refresh_jacobian(
        &mut self,
        sub: &mut Substepper,
        t: f64,
        u: &[f64],
        block: &mut Block,
    ) -> Result<(), StepFailure> {
        // (The entries change from here, also when a difference fails half-way.)
        block.generation += 1;
        let rows = sub.jacobian(t, u, &block.pattern, &block.colours, &mut block.values)?;
        sub.read_jacobian(t, u, &rows, block)?;
        self.stats.jacobians += 1;
        block.generation += 1;
        block.values_t = t;
        block.valid = true;
        block.fresh = true;
        block.drop_lu();
        Ok(())
    }

    /// Adds the substepper's evaluation and factorisation counts to the statistics.
    fn count_evaluations(&mut self, sub: &mut Substepper, block: &mut Block) {
        self.stats.factorizations += std::mem::take(&mut block.w.factorizations);
        self.stats.banded_factorizations += std::mem::take(&mut block.w.banded_factorizations);
        self.stats.window_evaluations += sub.evaluations;
        self.stats.partial_evaluations += std::mem::take(&mut sub.cache.partial_evaluations);
        self.stats.segment_evaluations += std::mem::take(&mut sub.cache.segment_evaluations);
        self.stats.linear_evaluations += std::mem::take(&mut sub.cache.linear_evaluations);
        self.stats.modelled_segments += std::mem::take(&mut sub.cache.modelled_segments);
    }
}

/// After a failed factorisation or Newton iteration: half the substep when the Jacobian is
/// fresh, else the same substep with a fresh Jacobian.
fn shrink_or_refresh(block: &mut Block, h: &mut f64) {
    if block.fresh {
        *h *= 0.5;
    } else {
        block.valid = false;
    }
}

/// The substep before the one starting at (t, u), for the stage predictors of a long window:
/// the last accepted one, or for the first the last substep of the step before when this step
/// starts where it ended.
fn previous_substep<'p>(
    block: &Block,
    substeps: &'p [Substep],
    carried: Option<&'p Substep>,
    t: f64,
    u: &[f64],
) -> Option<&'p Substep> {
    block.segments.as_ref()?;
    match substeps.last() {
        Some(s) => Some(s),
        None => carried.filter(|p| (p.t0 + p.h - t).abs() <= 1e-12 * t.abs().max(1.0) && p.u1 == u),
    }
}

/// The window's Jacobian block at x by the substeps' differences (for tests).
pub fn window_jacobian(
    sys: &System,
    ws: &mut Workspace,
    t: f64,
    x: &[f64],
    d: &[f64],
    window: &Window,
) -> Result<DMatrix<f64>, StepFailure> {
    let unknowns = window.unknowns().to_vec();
    let mut sub = Substepper {
        sys,
        ws,
        d,
        x: x.to_vec(),
        reads_at: f64::NAN,
        t0: t,
        h_step: 1.0,
        reads: &[],
        rate: &[],
        window,
        unknowns: &unknowns,
        n_total: x.len() as f64,
        weights: vec![1.0; unknowns.len()],
        evaluations: 0,
        cache: RowCache::new(),
        frozen: Vec::new(),
    };
    let u: Vec<f64> = unknowns.iter().map(|&i| x[i]).collect();
    let pattern = block_pattern(sys, &unknowns);
    let colours = crate::compiler::colour_columns(&pattern, pattern.len(), |_| true);
    let mut values: Vec<Vec<f64>> = pattern.iter().map(|rows| vec![0.0; rows.len()]).collect();
    sub.jacobian(t, &u, &pattern, &colours, &mut values)?;
    // (The base rows it returns are not needed here.)
    let mut jac = DMatrix::zeros(u.len(), u.len());
    for (b, rows) in pattern.iter().enumerate() {
        for (k, &a) in rows.iter().enumerate() {
            jac[(a, b)] = values[b][k];
        }
    }
    Ok(jac)
}

/// The pattern of the DAE Jacobian's block of `unknowns` (sorted): per column, in window
/// indices, the rows with an entry.
fn block_pattern(sys: &System, unknowns: &[usize]) -> Vec<Vec<usize>> {
    let columns = sys.patterns().dae_columns();
    unknowns.iter().map(|&j| columns[j].iter().filter_map(|r| unknowns.binary_search(r).ok()).collect()).collect()
}

/// The substeps' scratch: the point the window's rows are evaluated at (the step's start, its
/// reads extrapolated, the window's unknowns set).
struct Substepper<'a> {
    sys: &'a System,
    ws: &'a mut Workspace,
    d: &'a [f64],
    x: Vec<f64>,
    /// The time `x`'s reads were last interpolated at (NaN when they hold something else): a
    /// stage's Newton iterations evaluate at one time, and the reads are the same there.
    reads_at: f64,
    t0: f64,
    h_step: f64,
    reads: &'a [usize],
    /// Per read: its values at the whole step's start, stage and end.
    rate: &'a [[f64; 3]],
    window: &'a Window,
    unknowns: &'a [usize],
    /// The count the squared norm is divided by (the window's unknowns).
    n_total: f64,
    weights: Vec<f64>,
    evaluations: u64,
    /// The last evaluation of a long window's rows, and per member whether an iteration left it
    /// unmoved (`segments.rs`).
    cache: RowCache,
    frozen: Vec<bool>,
}

impl Substepper<'_> {
    fn set_weights(&mut self, u: &[f64], atol: f64, rtol: f64) {
        for (k, (w, &ui)) in self.weights.iter_mut().zip(u).enumerate() {
            *w = 1.0 / (atol * self.sys.unknown_scale(self.unknowns[k]) + rtol * ui.abs());
        }
    }

    /// Σ (v w)² / n over the window's n unknowns: its weighted RMS, squared.
    fn squared_norm(&self, v: &[f64]) -> f64 {
        v.iter().zip(&self.weights).map(|(a, w)| (a * w) * (a * w)).sum::<f64>() / self.n_total
    }

    /// One substep of TR-BDF2 from (t, u0) over h, or `None` when a stage's Newton iteration
    /// failed.
    fn attempt(
        &mut self,
        t: f64,
        h: f64,
        from: SubstepStart,
        block: &mut Block,
        newton: &NewtonOptions,
    ) -> Result<Option<SubstepResult>, StepFailure> {
        let SubstepStart { u0, f0, previous } = from;
        let m = u0.len();
        let rhs1: Vec<f64> = (0..m).map(|i| u0[i] + D * h * f0[i]).collect();
        // The stage predictors. In a long window, from the last substep's values alone (the
        // quadratic through its start, stage and end, then through its start and this substep's
        // start and stage): the explicit step's f0 carries the stiff gears' fast components,
        // which it multiplies by h. On the 300-car stop 18 015 window evaluations against
        // 19 163 with the explicit step, on the 75-car 8909 against 9524.
        let tg = GAMMA * h;
        let mut ug: Vec<f64> = match previous {
            Some(p) => {
                let w = lagrange([-p.h, (GAMMA - 1.0) * p.h, 0.0], tg);
                (0..m).map(|i| w[0] * p.u0[i] + w[1] * p.ug[i] + w[2] * u0[i]).collect()
            }
            None => (0..m).map(|i| u0[i] + tg * f0[i]).collect(),
        };
        let Some(fg) = self.stage(t + GAMMA * h, h, &mut ug, &rhs1, block, newton)? else { return Ok(None) };
        let ag = 1.0 / (GAMMA * (2.0 - GAMMA));
        let an = (1.0 - GAMMA) * (1.0 - GAMMA) / (GAMMA * (2.0 - GAMMA));
        let rhs2: Vec<f64> = (0..m).map(|i| ag * ug[i] - an * u0[i]).collect();
        let mut u1: Vec<f64> = match previous {
            Some(p) => {
                let w = lagrange([-p.h, 0.0, tg], h);
                (0..m).map(|i| w[0] * p.u0[i] + w[1] * u0[i] + w[2] * ug[i]).collect()
            }
            None => (0..m).map(|i| u0[i] + (ug[i] - u0[i]) / GAMMA).collect(),
        };
        let Some(f1) = self.stage(t + h, h, &mut u1, &rhs2, block, newton)? else { return Ok(None) };
        let mut est: Vec<f64> =
            (0..m).map(|i| ERR_CONST * 2.0 * h * ((f1[i] - fg[i]) / (1.0 - GAMMA) - (fg[i] - f0[i]) / GAMMA)).collect();
        block.w.solve(&mut est);
        Ok(Some(SubstepResult { ug, u1, f1, est }))
    }

    /// Solves x - D h f(t, x) = rhs by simplified Newton with the factorised W; returns f at the
    /// solution (from the stage equation, as the stepper's stages), or `None`.
    fn stage(
        &mut self,
        t: f64,
        h: f64,
        x: &mut [f64],
        rhs: &[f64],
        block: &mut Block,
        newton: &NewtonOptions,
    ) -> Result<Option<Vec<f64>>, StepFailure> {
        let m = x.len();
        let mut f = vec![0.0; m];
        let mut dx = vec![0.0; m];
        let mut prev = f64::INFINITY;
        let mut refreshed = 0;
        let mut restarted = false;
        let mut it = 0;
        while it < newton.max_iterations {
            // An iterate the coupler nodes cannot be solved at is a failed iteration: a shorter
            // substep starts closer.
            if let Err(StepFailure::Eval(_)) = self.eval_rows(t, x, &mut f, Some(block)) {
                return Ok(None);
            }
            // A segment's linear model replaced by its evaluation: the residual jumped, and the
            // contraction is measured again from here (once a stage).
            if std::mem::take(&mut self.cache.model_failed) && !restarted && it > 0 {
                restarted = true;
                (prev, it) = (f64::INFINITY, 0);
            }
            for (i, di) in dx.iter_mut().enumerate() {
                *di = rhs[i] + D * h * f[i] - x[i];
            }
            block.w.solve(&mut dx);
            let dn = self.squared_norm(&dx).sqrt();
            if !dn.is_finite() {
                return Ok(None);
            }
            if let Some(segments) = &block.segments {
                freeze_converged(segments, &mut dx, &self.weights, &mut self.frozen);
            }
            let rate = dn / prev;
            // Slow contraction: a gear's kink between the Jacobian's point and the iterate. The
            // rows of the body moving most and of two bodies on each side are refreshed there,
            // by a few evaluations of those rows alone, and the iteration starts again (up to
            // `NEAR_REFRESHES` times: the front may cross kinks at more than one coupler).
            if it > 0 && rate > newton.refresh_above_rate && refreshed < NEAR_REFRESHES {
                refreshed += 1;
                let worst =
                    (0..m).max_by(|&a, &b| (dx[a] * self.weights[a]).abs().total_cmp(&(dx[b] * self.weights[b]).abs()));
                self.refresh_near(t, x, block, block.member_of[worst.unwrap_or(0)])?;
                block.drop_lu();
                if !block.factor(D * h, 0.0) {
                    return Ok(None);
                }
                (prev, it) = (f64::INFINITY, 0);
                continue;
            }
            for (xi, di) in x.iter_mut().zip(dx.iter()) {
                *xi += di;
            }
            let left = dn * rate / (1.0 - rate.min(newton.fail_above_rate));
            if dn < newton.increment_tolerance || (it > 0 && left < newton.estimated_error_tolerance) {
                // The derivative by an evaluation at the solution, not from the stage equation:
                // that one's error is Newton's over D h, and a substep can be short.
                self.eval_rows(t, x, &mut f, Some(block))?;
                return Ok(Some(f));
            }
            if it > 1 && rate > newton.fail_above_rate {
                return Ok(None);
            }
            prev = dn;
            it += 1;
        }
        Ok(None)
    }

    /// Recomputes the Jacobian rows of window member `member`, its neighbours and theirs at the
    /// window's values `u` (`Block::ensure_near`), evaluating only the small window of those
    /// rows: a few bodies' components, not the window's. Its rows at `u` are evaluated too (the window's last
    /// rows may hold the linear model's, `segments::Linear`, which differences must not see).
    fn refresh_near(&mut self, t: f64, u: &[f64], block: &mut Block, member: usize) -> Result<(), StepFailure> {
        let sys = self.sys;
        block.ensure_near(sys, member);
        let near = &block.near[&member];
        let (colours, row_in_rows, columns, rows) = (&near.colours, &near.row_in_rows, &near.columns, &near.rows);
        let mut f = vec![0.0; rows.unknowns().len()];
        let mut fp = vec![0.0; rows.unknowns().len()];
        // The point: the last evaluation's (reads at t), with the window at u.
        self.set_point(t, u);
        self.evaluations += 1;
        sys.window_residual(self.ws, t, &self.x, self.d, rows, &mut f).map_err(StepFailure::Eval)?;
        let mut new_values: Vec<(usize, Vec<Option<f64>>)> = Vec::new();
        for colour in colours {
            let mut deltas = Vec::with_capacity(colour.len());
            for &j in colour {
                let i = self.unknowns[j];
                let delta = (u[j].abs() * 1e-7).max(sys.unknown_scale(i) * 1e-7);
                self.x[i] = u[j] + delta;
                deltas.push(delta);
            }
            self.evaluations += 1;
            sys.window_residual(self.ws, t, &self.x, self.d, rows, &mut fp).map_err(StepFailure::Eval)?;
            for (&j, delta) in colour.iter().zip(deltas) {
                let c = columns.iter().position(|&k| k == j).expect("a near column");
                let values = row_in_rows[c].iter().map(|k| k.map(|k| (fp[k] - f[k]) / delta)).collect();
                new_values.push((j, values));
                self.x[self.unknowns[j]] = u[j];
            }
        }
        for (j, values) in new_values {
            for (entry, value) in block.values[j].iter_mut().zip(values) {
                if let Some(v) = value {
                    *entry = v;
                }
            }
        }
        block.generation += 1;
        Ok(())
    }

    /// Sets the point the window's rows are evaluated at: the reads at time t, the window at u.
    fn set_point(&mut self, t: f64, u: &[f64]) {
        if t.to_bits() != self.reads_at.to_bits() {
            let [l0, lg, l1] = dense_weights((t - self.t0) / self.h_step);
            for (&i, &[a, b, c]) in self.reads.iter().zip(self.rate) {
                self.x[i] = l0 * a + lg * b + l1 * c;
            }
            self.reads_at = t;
        }
        for (&i, &v) in self.unknowns.iter().zip(u) {
            self.x[i] = v;
        }
    }

    /// The window's rows at time t and window unknowns u.
    fn eval(&mut self, t: f64, u: &[f64], out: &mut [f64]) -> Result<(), StepFailure> {
        self.eval_rows(t, u, out, None)
    }

    /// The same, for a long window (`block` with segments) by its segments where only some of
    /// them read a body that moved since the last evaluation at t, and by the block's linear
    /// model for the bodies that moved little (`segments.rs`).
    fn eval_rows(&mut self, t: f64, u: &[f64], out: &mut [f64], block: Option<&Block>) -> Result<(), StepFailure> {
        self.set_point(t, u);
        let segments = block.and_then(|b| b.segments.as_ref().map(|s| (b, s)));
        let (sys, d) = (self.sys, self.d);
        if let Some((block, segments)) = segments {
            let linear = block.linear(&self.weights);
            let at = At { t, u, x: &self.x, d };
            let by_segments = self.cache.evaluate(sys, self.ws, segments, Some(&linear), at, out);
            if by_segments.map_err(StepFailure::Eval)? {
                return Ok(());
            }
        }
        self.evaluations += 1;
        let result = sys.window_residual(self.ws, t, &self.x, d, self.window, out).map_err(StepFailure::Eval);
        match (&result, segments) {
            (Ok(()), Some((block, segments))) => {
                self.cache.store(segments, Some(&block.linear(&self.weights)), At { t, u, x: &self.x, d }, out)
            }
            (Err(_), _) => self.cache.clear(),
            _ => {}
        }
        result
    }

    /// The window's Jacobian in the reads outside it, by forward differences of the reads from
    /// the rows `f` at (t, u), one evaluation per colour (for the rows' linear model in a long
    /// window only).
    fn read_jacobian(&mut self, t: f64, u: &[f64], f: &[f64], block: &mut Block) -> Result<(), StepFailure> {
        if block.segments.is_none() || block.reads.is_empty() {
            return Ok(());
        }
        let mut fp = vec![0.0; u.len()];
        for colour in &block.read_colours {
            self.set_point(t, u);
            let mut deltas = Vec::with_capacity(colour.len());
            self.reads_at = f64::NAN;
            for &k in colour {
                let i = block.reads[k];
                let delta = (self.x[i].abs() * 1e-7).max(self.sys.unknown_scale(i) * 1e-7);
                self.x[i] += delta;
                deltas.push(delta);
            }
            self.evaluations += 1;
            self.sys.window_residual(self.ws, t, &self.x, self.d, self.window, &mut fp).map_err(StepFailure::Eval)?;
            for (&k, delta) in colour.iter().zip(deltas) {
                for (e, &r) in block.read_pattern[k].iter().enumerate() {
                    block.read_values[k][e] = (fp[r] - f[r]) / delta;
                }
            }
        }
        self.set_point(t, u);
        Ok(())
    }

    /// The window's Jacobian block by forward differences, one evaluation per colour of its
    /// columns (`pattern`: per column its rows; columns of one colour share no row).
    fn jacobian(
        &mut self,
        t: f64,
        u: &[f64],
        pattern: &[Vec<usize>],
        colours: &[Vec<usize>],
        values: &mut [Vec<f64>],
    ) -> Result<Vec<f64>, StepFailure> {
        let m = u.len();
        let mut f = vec![0.0; m];
        self.eval(t, u, &mut f)?;
        let mut up = u.to_vec();
        let mut fp = vec![0.0; m];
        let probe: Vec<f64> =
            (0..m).map(|j| (u[j].abs() * 1e-7).max(self.sys.unknown_scale(self.unknowns[j]) * 1e-7)).collect();
        for colour in colours {
            for &j in colour {
                up[j] = u[j] + probe[j];
            }
            self.eval(t, &up, &mut fp)?;
            for &j in colour {
                let delta = probe[j];
                for (k, &i) in pattern[j].iter().enumerate() {
                    values[j][k] = (fp[i] - f[i]) / delta;
                }
                up[j] = u[j];
            }
        }
        Ok(f)
    }
}

/// The weights at `tau` of the quadratic through values at the three times `at`.
fn lagrange(at: [f64; 3], tau: f64) -> [f64; 3] {
    let [a, b, c] = at;
    [
        (tau - b) * (tau - c) / ((a - b) * (a - c)),
        (tau - a) * (tau - c) / ((b - a) * (b - c)),
        (tau - a) * (tau - b) / ((c - a) * (c - b)),
    ]
}

#[cfg(test)]
mod tests {
    use super::{lagrange, Factored, Multirate, Settings, WindowMatrix};
    use std::collections::BTreeSet;

    /// The window's Newton matrix by positions first where the velocities' matrix is diagonally
    /// dominant, by the banded LU where a falling stiffness (negative, as a gear's differences
    /// across a kink may give) takes the dominance away; both solve W x = b as nalgebra's dense
    /// LU of the same W does.
    #[test]
    fn the_window_matrix_falls_back_to_the_banded_lu() {
        // Three bodies: x' = v, and springs of stiffness k per mass between neighbours.
        let dense = |k: f64| {
            let mut j = nalgebra::DMatrix::<f64>::zeros(6, 6);
            for i in 0..3 {
                j[(2 * i, 2 * i + 1)] = 1.0;
                j[(2 * i + 1, 2 * i + 1)] = -0.1;
            }
            for i in 0..2 {
                for (a, b) in [(i, i + 1), (i + 1, i)] {
                    j[(2 * a + 1, 2 * a)] -= k;
                    j[(2 * a + 1, 2 * b)] += k;
                }
            }
            j
        };
        let c = 0.01;
        for (k, expected) in [(400.0, "chain"), (-4e4, "banded")] {
            let j = dense(k);
            let pattern: Vec<Vec<usize>> = (0..6).map(|col| (0..6).filter(|&r| j[(r, col)] != 0.0).collect()).collect();
            let values: Vec<Vec<f64>> =
                pattern.iter().enumerate().map(|(col, rows)| rows.iter().map(|&r| j[(r, col)]).collect()).collect();
            let mut w = WindowMatrix::new(&pattern);
            assert!(w.factor(c, (&pattern, &values, 0), (3, 2)), "k = {k}: regular");
            let used = match w.factored {
                Some(Factored::Chain) => "chain",
                Some(Factored::Banded) => "banded",
                None => "none",
            };
            assert_eq!(used, expected, "k = {k}");
            let b = [1.0, -2.0, 0.5, 3.0, -1.0, 2.0];
            let reference = (nalgebra::DMatrix::<f64>::identity(6, 6) - j * c)
                .lu()
                .solve(&nalgebra::DVector::from_row_slice(&b))
                .expect("regular");
            let mut x = b.to_vec();
            w.solve(&mut x);
            for i in 0..6 {
                assert!((x[i] - reference[i]).abs() <= 1e-12 * reference.amax(), "k = {k}, unknown {i}");
            }
        }
    }

    /// A refresh near a body recomputes whole rows: every row it gives an entry to gets all of
    /// its entries from the same point (`Block::ensure_near`), and the columns that share a colour
    /// share none of those rows. With whole columns instead, the rows at the refresh's edges
    /// mixed two points.
    #[test]
    fn a_refresh_near_a_body_recomputes_whole_rows() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/train_25_ecp.yaml");
        let (_, sys) = crate::load_system(&path).expect("the 25-car train");
        let mut mr = Multirate::new(&sys, Settings::default()).expect("bodies");
        mr.use_all_bodies(&sys);
        let block = &mut mr.active.as_mut().expect("the window of every body").block;
        let n_members = block.member_unknowns.len();
        for m in [0, 1, n_members / 2, n_members - 1] {
            block.ensure_near(&sys, m);
            let near = &block.near[&m];
            let mut updated = BTreeSet::new();
            for (c, &j) in near.columns.iter().enumerate() {
                for (e, k) in near.row_in_rows[c].iter().enumerate() {
                    if k.is_some() {
                        updated.insert((block.pattern[j][e], j));
                    }
                }
            }
            let rows: BTreeSet<usize> = updated.iter().map(|&(r, _)| r).collect();
            assert!(block.member_unknowns[m].iter().all(|k| rows.contains(k)), "member {m}'s own rows");
            for (j, column) in block.pattern.iter().enumerate() {
                for r in column.iter().filter(|r| rows.contains(r)) {
                    assert!(updated.contains(&(*r, j)), "member {m}: row {r} refreshed without its column {j}");
                }
            }
            for colour in &near.colours {
                let mut seen = BTreeSet::new();
                for &j in colour {
                    for r in block.pattern[j].iter().filter(|r| rows.contains(r)) {
                        assert!(seen.insert(*r), "member {m}: two columns of a colour share row {r}");
                    }
                }
            }
        }
    }

    /// The predictor's weights reproduce a quadratic exactly, inside and beyond their times.
    #[test]
    fn lagrange_weights_are_exact_on_quadratics() {
        let q = |t: f64| 3.0 - 2.0 * t + 0.7 * t * t;
        let at = [-0.3, -0.11, 0.0];
        for tau in [-0.2, 0.05, 0.4] {
            let w = lagrange(at, tau);
            let p: f64 = w.iter().zip(at).map(|(w, a)| w * q(a)).sum();
            assert!((p - q(tau)).abs() < 1e-12, "at {tau}: {p} against {}", q(tau));
            assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
    }
}
