//! The flattened system: one state vector, one residual. Evaluating it runs the components'
//! phases in order and, first, solves the algebraic unknowns (valve-piston strokes, junction
//! pressures, later coupler coordinates) by Newton-Raphson with a coloured finite-difference
//! Jacobian, block by block (the blocks are the strongly connected components found at compile
//! time). The integrator sees an ODE  M ẏ = f(t, y)  with a constant sparse M.

use crate::components::{Component, Ctx, EventIo, Io, Layout, PortKind};
use nalgebra::DMatrix;

pub struct Net {
    pub kind: PortKind,
    pub owner: Option<(usize, usize)>,
    pub unknown: Option<usize>,
    pub members: Vec<(usize, usize)>,
    pub name: String,
}

/// Newton-Raphson settings for the algebraic unknowns.
/// Newton step tolerance of a pneumatic junction, relative to its 1e5 Pa scale.
pub const ALGEBRAIC_TOLERANCE: f64 = 1e-11;
pub const ALGEBRAIC_MAX_ITERATIONS: usize = 60;
/// Newton iterations after which the steps are halved.
const DAMPED_AFTER_ITERATIONS: usize = 12;
/// A chord iteration contracting slower than this refreshes its Jacobian.
const CONTRACTION_RATE: f64 = 0.3;
/// The first step from a Jacobian of an earlier solve proves convergence only below this
/// fraction of the tolerance.
const STALE_JACOBIAN_ACCEPT: f64 = 1e-3;
/// Steps below this many ulps of an unknown's value count as converged (round-off).
const ROUNDOFF_ULPS: f64 = 16.0;

pub struct System {
    pub name: String,
    pub comps: Vec<Box<dyn Component>>,
    pub instance_names: Vec<String>,
    pub instance_kinds: Vec<&'static str>,
    pub layouts: Vec<Layout>,
    pub nets: Vec<Net>,
    pub y0: Vec<f64>,
    pub y_scale: Vec<f64>,
    pub state_names: Vec<String>,
    pub d0: Vec<f64>,
    pub discrete_names: Vec<String>,
    pub n_comp_res: usize,
    pub n_zc: usize,
    pub output_offset: Vec<usize>,
    pub output_names: Vec<String>,
    pub output_units: Vec<&'static str>,
    pub z_net: Vec<usize>,
    pub z_scale: Vec<f64>,
    /// Newton-Raphson converges when every step is below this (absolute, the unknown's unit).
    pub z_tolerance: Vec<f64>,
    pub z0: Vec<f64>,
    pub junctions: Vec<usize>,
    pub row_of_z: Vec<usize>,
    /// The blocks of unknowns, in the order they are solved.
    pub algebraic_blocks: Vec<AlgebraicBlock>,
    /// Constant mass matrix (row, col, value).
    pub mass: Vec<(usize, usize, f64)>,
    pub mass_identity: bool,
    /// Jacobian pattern: for each column (state), the rows it enters.
    pub jac_cols: Vec<Vec<usize>>,
    pub colours: Vec<Vec<usize>>,
    /// Jacobian pattern of the DAE in x = (y, z): for each column, the rows it enters (row
    /// n_y + k is the residual matched to unknown k).
    pub dae_cols: Vec<Vec<usize>>,
    pub dae_colours: Vec<Vec<usize>>,
    /// The algebraic unknowns that are DAE unknowns (x[n_y + k] is unknown `dae_z[k]`); the
    /// others are solved inside the evaluation.
    pub dae_z: Vec<usize>,
    pub n_components_graph: usize,
    /// The blocks solved inside every evaluation of the DAE residual.
    blocks_in_f: Vec<usize>,
    /// Components that own a net (phase 1), have residuals, flows, states.
    owners: Vec<usize>,
    residual_comps: Vec<usize>,
    flow_comps: Vec<usize>,
    state_comps: Vec<usize>,
    discrete_comps: Vec<usize>,
    /// Per component: number of outputs and of discrete states (the specs allocate names).
    n_outputs: Vec<usize>,
    n_discrete: Vec<usize>,
}

/// A strongly connected block of algebraic unknowns and what evaluates its rows. Blocks come in
/// topological order: a block's rows read only its own unknowns and those of earlier blocks, so
/// solving them one after the other (block Gauss-Seidel) is exact.
pub struct AlgebraicBlock {
    pub unknowns: Vec<usize>,
    /// The residual row matched to each unknown.
    pub rows: Vec<usize>,
    /// Owners whose potential reads one of the unknowns, evaluated first.
    pub potential_comps: Vec<usize>,
    pub residual_comps: Vec<usize>,
    /// The flow components on the block's junctions, and the junction nets.
    pub flow_comps: Vec<usize>,
    pub junction_nets: Vec<usize>,
    /// Solved inside every evaluation of the DAE residual (a coupler's nodes) rather than by
    /// the stepper's Newton iteration with the states.
    pub solved_in_f: bool,
    /// For a block of mechanical nodes, the body positions around it. A translation of the
    /// whole coupling leaves its force balance unchanged, so each solve starts from the last
    /// solution moved by the bodies' mean displacement since (between two steps the train moves
    /// metres, tens of times the gears' segments).
    pub anchor_nets: Vec<usize>,
}

/// Where the algebraic Newton-Raphson starts from: the unknowns, for blocks of mechanical nodes
/// the anchor positions those unknowns belong to, and the blocks' chord Jacobians. Finite
/// differences restore it before each probe, so that every probe is the same function of the
/// states (a converged solution still depends on its start within the tolerance).
#[derive(Clone, Debug)]
pub struct WarmStart {
    z: Vec<f64>,
    anchors: Vec<Vec<f64>>,
    inverse: Vec<Vec<f64>>,
    inverse_valid: Vec<bool>,
}

/// Scratch memory for evaluations.
pub struct Workspace {
    pot: Vec<f64>,
    net_flow: Vec<f64>,
    res: Vec<f64>,
    dydt_scratch: Vec<f64>,
    /// Algebraic unknowns: the last converged values, the warm start of the next solve.
    pub z: Vec<f64>,
    /// Per block: the inverse of its Jacobian (row-major, n x n), reused (chord Newton) until
    /// convergence slows, and whether it is valid.
    block_inverse: Vec<Vec<f64>>,
    block_inverse_valid: Vec<bool>,
    /// Newton's residuals and steps of the block being solved.
    block_residual: Vec<f64>,
    block_step: Vec<f64>,
    /// Per block: the anchors' positions at its last solution (NaN before the first).
    block_anchors: Vec<Vec<f64>>,
    /// How many times every component's phases ran (the unit of work).
    pub phase_evaluations: u64,
    /// How many times one block's components ran (inside the algebraic Newton-Raphson).
    pub block_evaluations: u64,
}

impl Workspace {
    pub fn warm_start(&self) -> WarmStart {
        WarmStart {
            z: self.z.clone(),
            anchors: self.block_anchors.clone(),
            inverse: self.block_inverse.clone(),
            inverse_valid: self.block_inverse_valid.clone(),
        }
    }
    pub fn set_warm_start(&mut self, w: &WarmStart) {
        self.z.copy_from_slice(&w.z);
        for (a, b) in self.block_anchors.iter_mut().zip(&w.anchors) {
            a.copy_from_slice(b);
        }
        for (a, b) in self.block_inverse.iter_mut().zip(&w.inverse) {
            a.copy_from_slice(b);
        }
        self.block_inverse_valid.copy_from_slice(&w.inverse_valid);
    }
}

impl std::fmt::Display for EvalError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EvalError::Algebraic(m) => f.write_str(m),
            EvalError::NotFinite(s) => write!(f, "the derivative of `{s}` is not finite (NaN or infinite)"),
        }
    }
}

#[derive(Debug)]
pub enum EvalError {
    /// Newton on the algebraic unknowns did not converge; names the worst unknown.
    Algebraic(String),
    /// A derivative is not finite; names the state.
    NotFinite(String),
}

impl System {
    pub fn empty(name: String) -> System {
        System {
            name,
            comps: Vec::new(),
            instance_names: Vec::new(),
            instance_kinds: Vec::new(),
            layouts: Vec::new(),
            nets: Vec::new(),
            y0: Vec::new(),
            y_scale: Vec::new(),
            state_names: Vec::new(),
            d0: Vec::new(),
            discrete_names: Vec::new(),
            n_comp_res: 0,
            n_zc: 0,
            output_offset: Vec::new(),
            output_names: Vec::new(),
            output_units: Vec::new(),
            z_net: Vec::new(),
            z_scale: Vec::new(),
            z_tolerance: Vec::new(),
            z0: Vec::new(),
            junctions: Vec::new(),
            row_of_z: Vec::new(),
            algebraic_blocks: Vec::new(),
            mass: Vec::new(),
            mass_identity: true,
            jac_cols: Vec::new(),
            colours: Vec::new(),
            dae_cols: Vec::new(),
            dae_colours: Vec::new(),
            dae_z: Vec::new(),
            n_components_graph: 0,
            blocks_in_f: Vec::new(),
            owners: Vec::new(),
            residual_comps: Vec::new(),
            flow_comps: Vec::new(),
            state_comps: Vec::new(),
            discrete_comps: Vec::new(),
            n_outputs: Vec::new(),
            n_discrete: Vec::new(),
        }
    }

    pub(crate) fn finish(&mut self) {
        self.blocks_in_f = (0..self.algebraic_blocks.len()).filter(|&b| self.algebraic_blocks[b].solved_in_f).collect();
        self.owners = (0..self.comps.len())
            .filter(|&c| self.comps[c].ports().iter().any(|p| p.role == crate::components::PortRole::Owner))
            .collect();
        self.residual_comps = (0..self.comps.len()).filter(|&c| self.comps[c].n_residuals() > 0).collect();
        self.flow_comps = (0..self.comps.len())
            .filter(|&c| self.comps[c].ports().iter().any(|p| p.role == crate::components::PortRole::Flow))
            .collect();
        self.n_outputs = self.comps.iter().map(|c| c.outputs().len()).collect();
        self.n_discrete = self.comps.iter().map(|c| c.discrete_states().len()).collect();
        self.state_comps = (0..self.comps.len()).filter(|&c| !self.comps[c].states().is_empty()).collect();
        self.discrete_comps = (0..self.comps.len())
            .filter(|&c| !self.comps[c].discrete_states().is_empty() || self.comps[c].n_zero_crossings() > 0)
            .collect();
    }

    pub fn n_states(&self) -> usize {
        self.y0.len()
    }
    pub fn n_algebraic(&self) -> usize {
        self.z_net.len()
    }
    pub fn jacobian_nonzeros(&self) -> usize {
        self.jac_cols.iter().map(Vec::len).sum()
    }
    /// Unknowns of the DAE: the states, then the algebraic unknowns.
    pub fn n_unknowns(&self) -> usize {
        self.n_states() + self.dae_z.len()
    }
    /// Nominal magnitude of DAE unknown `i` (tolerances and finite-difference steps).
    pub fn unknown_scale(&self, i: usize) -> f64 {
        let n_y = self.n_states();
        if i < n_y {
            self.y_scale[i]
        } else {
            self.z_scale[self.dae_z[i - n_y]]
        }
    }
    /// Name of DAE unknown `i` for messages: a state, or the net of an algebraic unknown.
    pub fn unknown_name(&self, i: usize) -> String {
        let n_y = self.n_states();
        if i < n_y {
            self.state_names[i].clone()
        } else {
            format!("algebraic {}", self.nets[self.z_net[self.dae_z[i - n_y]]].name)
        }
    }
    /// Initial DAE unknowns: the states' initial values and the unknowns in `ws` (solve them
    /// first with `solve_algebraic` for a consistent start).
    pub fn dae_unknowns(&self, ws: &Workspace, y: &[f64]) -> Vec<f64> {
        let mut x = y.to_vec();
        x.extend(self.dae_z.iter().map(|&z| ws.z[z]));
        x
    }

    pub fn workspace(&self) -> Workspace {
        let n_rows = self.n_comp_res + self.junctions.len();
        Workspace {
            pot: vec![0.0; self.nets.len()],
            net_flow: vec![0.0; self.nets.len()],
            res: vec![0.0; n_rows],
            dydt_scratch: vec![0.0; self.n_states()],
            z: self.z0.clone(),
            block_inverse: self.algebraic_blocks.iter().map(|b| vec![0.0; b.unknowns.len().pow(2)]).collect(),
            block_inverse_valid: vec![false; self.algebraic_blocks.len()],
            block_residual: Vec::new(),
            block_step: Vec::new(),
            block_anchors: self.algebraic_blocks.iter().map(|b| vec![f64::NAN; b.anchor_nets.len()]).collect(),
            phase_evaluations: 0,
            block_evaluations: 0,
        }
    }

    pub fn discrete_index(&self, name: &str) -> Option<usize> {
        self.discrete_names.iter().position(|n| n == name)
    }
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.output_names.iter().position(|n| n == name)
    }
    pub fn instance_index(&self, name: &str) -> Option<usize> {
        self.instance_names.iter().position(|n| n == name)
    }

    /// Runs one phase of the components `comps`.
    fn run_phase(&self, ctx: &mut Ctx, comps: &[usize], phase: fn(&dyn Component, &mut Io)) {
        for &c in comps {
            phase(self.comps[c].as_ref(), &mut Io { ctx, lay: &self.layouts[c] });
        }
    }

    /// One full evaluation at (t, y, d): the potentials, the algebraic unknowns block by block,
    /// every flow, and the state derivatives when `dydt` is given. Leaves the workspace holding
    /// the potentials, flows and residuals at the solution (outputs and events read them).
    fn evaluate(
        &self,
        ws: &mut Workspace,
        t: f64,
        y: &[f64],
        d: &[f64],
        dydt: Option<&mut [f64]>,
    ) -> Result<(), EvalError> {
        for (k, &net) in self.z_net.iter().enumerate() {
            ws.pot[net] = ws.z[k];
        }
        let mut scratch = std::mem::take(&mut ws.dydt_scratch);
        let full = dydt.is_some();
        let dy: &mut [f64] = match dydt {
            Some(d) => d,
            None => &mut scratch,
        };
        let mut result = Ok(());
        {
            let Workspace { pot, net_flow, res, .. } = ws;
            let mut ctx = Ctx { t, y, d, pot, net_flow, res, dydt: dy };
            self.run_phase(&mut ctx, &self.owners, |c, io| c.potentials(io));
        }
        for b in 0..self.algebraic_blocks.len() {
            if let Err(e) = self.solve_block(ws, b, t, y, d) {
                ws.block_inverse_valid[b] = false;
                result = Err(e);
                break;
            }
        }
        if result.is_ok() {
            let Workspace { pot, net_flow, res, .. } = ws;
            net_flow.iter_mut().for_each(|v| *v = 0.0);
            let mut ctx = Ctx { t, y, d, pot, net_flow, res, dydt: dy };
            self.run_phase(&mut ctx, &self.flow_comps, |c, io| c.flows(io));
            if full {
                self.run_phase(&mut ctx, &self.state_comps, |c, io| c.derivatives(io));
            }
            ws.phase_evaluations += 1;
        }
        ws.dydt_scratch = scratch;
        result
    }

    /// Evaluates block `b`'s rows at the unknowns in `ws.z`: its unknowns' potentials, the
    /// owners that read them, its residuals and its junctions' flow balances.
    fn evaluate_block(&self, ws: &mut Workspace, b: usize, t: f64, y: &[f64], d: &[f64]) {
        let block = &self.algebraic_blocks[b];
        for &k in &block.unknowns {
            ws.pot[self.z_net[k]] = ws.z[k];
        }
        let Workspace { pot, net_flow, res, dydt_scratch, .. } = ws;
        let mut ctx = Ctx { t, y, d, pot, net_flow, res, dydt: dydt_scratch };
        self.run_phase(&mut ctx, &block.potential_comps, |c, io| c.potentials(io));
        self.run_phase(&mut ctx, &block.residual_comps, |c, io| c.residuals(io));
        if !block.junction_nets.is_empty() {
            for &net in &block.junction_nets {
                ctx.net_flow[net] = 0.0;
            }
            self.run_phase(&mut ctx, &block.flow_comps, |c, io| c.flows(io));
            for &row in &block.rows {
                if row >= self.n_comp_res {
                    ctx.res[row] = ctx.net_flow[self.junctions[row - self.n_comp_res]];
                }
            }
        }
        ws.block_evaluations += 1;
    }

    /// Finite-difference Jacobian of block `b`'s rows at `ws.z` (whose residuals are
    /// `ws.block_residual`), inverted into `ws.block_inverse[b]`.
    fn block_jacobian(&self, ws: &mut Workspace, b: usize, t: f64, y: &[f64], d: &[f64]) -> Result<(), EvalError> {
        let block = &self.algebraic_blocks[b];
        let n = block.unknowns.len();
        let mut a = DMatrix::<f64>::zeros(n, n);
        for (col, &k) in block.unknowns.iter().enumerate() {
            let z = ws.z[k];
            // Small beside the unknown's tolerance scale, not its value: a coupler node 1 km
            // down the track must not be probed across a draft gear's kink.
            let h = (self.z_scale[k] * 1e-7).max(z.abs() * 4.0 * f64::EPSILON.sqrt() * 1e-4);
            ws.z[k] = z + h;
            self.evaluate_block(ws, b, t, y, d);
            let h = ws.z[k] - z;
            for (row, &r) in block.rows.iter().enumerate() {
                a[(row, col)] = (ws.res[r] - ws.block_residual[row]) / h;
            }
            ws.z[k] = z;
        }
        let singular = || {
            EvalError::Algebraic(format!(
                "singular Jacobian for the unknown at `{}`",
                self.nets[self.z_net[block.unknowns[0]]].name
            ))
        };
        let inv = a.try_inverse().filter(|m| m.iter().all(|v| v.is_finite())).ok_or_else(singular)?;
        let out = &mut ws.block_inverse[b];
        for i in 0..n {
            for j in 0..n {
                out[i * n + j] = inv[(i, j)];
            }
        }
        ws.block_inverse_valid[b] = true;
        Ok(())
    }

    /// Moves block `b`'s warm start by the mean displacement of its anchors since its last
    /// solution.
    fn follow_anchors(&self, ws: &mut Workspace, b: usize) {
        let block = &self.algebraic_blocks[b];
        if block.anchor_nets.is_empty() {
            return;
        }
        let moved: f64 = block.anchor_nets.iter().zip(&ws.block_anchors[b]).map(|(&net, a)| ws.pot[net] - a).sum();
        let shift = moved / block.anchor_nets.len() as f64;
        if shift.is_finite() {
            for &k in &block.unknowns {
                ws.z[k] += shift;
            }
        }
    }

    /// Solves block `b` by Newton-Raphson, warm-started from `ws.z`. The block's inverse
    /// Jacobian is kept between calls (chord iteration) and refreshed when the iteration stops
    /// contracting. On return the workspace holds the block's evaluation at its solution.
    fn solve_block(&self, ws: &mut Workspace, b: usize, t: f64, y: &[f64], d: &[f64]) -> Result<(), EvalError> {
        let block = &self.algebraic_blocks[b];
        let n = block.unknowns.len();
        ws.block_residual.resize(n, 0.0);
        ws.block_step.resize(n, 0.0);
        self.follow_anchors(ws, b);
        let mut fresh = false;
        let mut prev_step = f64::INFINITY;
        let mut last = (block.unknowns[0], f64::NAN);
        for iter in 0..ALGEBRAIC_MAX_ITERATIONS {
            self.evaluate_block(ws, b, t, y, d);
            for (g, &r) in ws.block_residual.iter_mut().zip(&block.rows) {
                *g = ws.res[r];
            }
            let mut ws_at_z = true;
            if !ws.block_inverse_valid[b] {
                self.block_jacobian(ws, b, t, y, d)?;
                fresh = true;
                ws_at_z = false;
            }
            let inv = &ws.block_inverse[b];
            let mut max_step: f64 = 0.0;
            let mut worst = block.unknowns[0];
            for (i, &k) in block.unknowns.iter().enumerate() {
                let step: f64 = -(0..n).map(|j| inv[i * n + j] * ws.block_residual[j]).sum::<f64>();
                ws.block_step[i] = step;
                // Relative to the unknown's tolerance, floored at a few ulps of its value: a
                // coupler node 1 km down the track cannot be placed closer than ~1e-13 m.
                let s = (step / (self.z_tolerance[k] + ws.z[k].abs() * ROUNDOFF_ULPS * f64::EPSILON)).abs();
                let s = if s.is_nan() { f64::INFINITY } else { s };
                if s > max_step || s.is_infinite() {
                    max_step = s;
                    worst = k;
                }
            }
            // A step below tolerance proves convergence only from a Jacobian that is fresh or has
            // just contracted well: a stale one from a stiffer segment of a piecewise law (a
            // draft gear out of its slack is 6500 times stiffer) gives steps that are small but
            // short of the root. A stale Jacobian's first step is trusted only when far below
            // tolerance.
            let trusted = fresh
                || (iter == 0 && max_step < STALE_JACOBIAN_ACCEPT)
                || (iter > 0 && max_step <= CONTRACTION_RATE * prev_step);
            if max_step < 1.0 && trusted {
                // The last step is below tolerance, so the evaluation before it stands unless a
                // Jacobian evaluation overwrote it.
                if block.potential_comps.is_empty() && max_step >= STALE_JACOBIAN_ACCEPT {
                    // Nothing has read these unknowns but the block's own rows, which the full
                    // pass after the blocks evaluates again: take the last Newton step too, so
                    // the solution is good well below the tolerance and finite differences of
                    // f do not see the iteration's history. A step already far below the
                    // tolerance is round-off and is not taken: restarting from a solution then
                    // returns it unchanged.
                    for (i, &k) in block.unknowns.iter().enumerate() {
                        ws.z[k] += ws.block_step[i];
                        ws.pot[self.z_net[k]] = ws.z[k];
                    }
                } else if !ws_at_z {
                    self.evaluate_block(ws, b, t, y, d);
                }
                for (a, &net) in ws.block_anchors[b].iter_mut().zip(&block.anchor_nets) {
                    *a = ws.pot[net];
                }
                return Ok(());
            }
            if !max_step.is_finite() {
                return Err(EvalError::Algebraic(format!(
                    "Newton-Raphson on `{}` diverged",
                    self.nets[self.z_net[worst]].name
                )));
            }
            // Piecewise-linear laws (a draft gear's segments) can make full Newton steps cycle
            // between the two sides of a kink; half steps then contract onto the root.
            let damping = if iter >= DAMPED_AFTER_ITERATIONS { 0.5 } else { 1.0 };
            for (i, &k) in block.unknowns.iter().enumerate() {
                ws.z[k] += damping * ws.block_step[i];
            }
            // A Jacobian that no longer contracts well is refreshed (full Newton from here): the
            // flow laws are steep near equal pressures, so a Jacobian from far away is poor.
            if max_step > CONTRACTION_RATE * prev_step || (!fresh && iter > 2) {
                ws.block_inverse_valid[b] = false;
            }
            prev_step = max_step;
            last = (worst, max_step);
        }
        Err(EvalError::Algebraic(format!(
            "Newton-Raphson on `{}` did not converge in {ALGEBRAIC_MAX_ITERATIONS} iterations (last step {:.3e} times its tolerance)",
            self.nets[self.z_net[last.0]].name, last.1
        )))
    }

    /// Solve the algebraic unknowns for (t, y, d), warm-started from `ws.z`; the workspace then
    /// holds every potential and flow at the solution.
    pub fn solve_algebraic(&self, ws: &mut Workspace, t: f64, y: &[f64], d: &[f64]) -> Result<(), EvalError> {
        self.evaluate(ws, t, y, d, None)
    }

    /// f(t, y): solve the algebraic unknowns, then the state derivatives.
    pub fn rhs(&self, ws: &mut Workspace, t: f64, y: &[f64], d: &[f64], dydt: &mut [f64]) -> Result<(), EvalError> {
        self.evaluate(ws, t, y, d, Some(dydt))?;
        if let Some(k) = dydt.iter().position(|v| !v.is_finite()) {
            return Err(EvalError::NotFinite(self.state_names[k].clone()));
        }
        Ok(())
    }

    /// The DAE residual at x = (y, z) in one pass over the components: `out[..n_y]` the state
    /// derivatives, `out[n_y + k]` the residual row matched to unknown k (zero at a solution).
    /// The stepper's Newton iteration solves the unknowns together with the states (a
    /// semi-explicit index-1 DAE), so no Newton-Raphson runs inside this evaluation.
    pub fn dae_residual(
        &self,
        ws: &mut Workspace,
        t: f64,
        x: &[f64],
        d: &[f64],
        out: &mut [f64],
    ) -> Result<(), EvalError> {
        self.evaluate_at(ws, t, x, d, Some(out))?;
        if let Some(k) = out.iter().position(|v| !v.is_finite()) {
            return Err(EvalError::NotFinite(self.unknown_name(k)));
        }
        Ok(())
    }

    /// One pass at x = (y, z) as given: potentials, residuals, flows, junction balances, and
    /// (with `out`) the derivatives and residual rows. The workspace then holds the potentials
    /// and flows at x.
    pub fn evaluate_at(
        &self,
        ws: &mut Workspace,
        t: f64,
        x: &[f64],
        d: &[f64],
        out: Option<&mut [f64]>,
    ) -> Result<(), EvalError> {
        let n_y = self.n_states();
        let (y, z) = x.split_at(n_y);
        for (k, &zk) in self.dae_z.iter().enumerate() {
            ws.z[zk] = z[k];
        }
        for (k, &net) in self.z_net.iter().enumerate() {
            ws.pot[net] = ws.z[k];
        }
        let mut scratch = std::mem::take(&mut ws.dydt_scratch);
        let has_out = out.is_some();
        let (dy, g): (&mut [f64], &mut [f64]) = match out {
            Some(o) => o.split_at_mut(n_y),
            None => (&mut scratch, &mut []),
        };
        {
            let Workspace { pot, net_flow, res, .. } = ws;
            let mut ctx = Ctx { t, y, d, pot, net_flow, res, dydt: &mut [] };
            self.run_phase(&mut ctx, &self.owners, |c, io| c.potentials(io));
        }
        for &b in &self.blocks_in_f {
            if let Err(e) = self.solve_block(ws, b, t, y, d) {
                ws.block_inverse_valid[b] = false;
                ws.dydt_scratch = scratch;
                return Err(e);
            }
        }
        {
            let Workspace { pot, net_flow, res, .. } = ws;
            net_flow.iter_mut().for_each(|v| *v = 0.0);
            let mut ctx = Ctx { t, y, d, pot, net_flow, res, dydt: dy };
            self.run_phase(&mut ctx, &self.residual_comps, |c, io| c.residuals(io));
            self.run_phase(&mut ctx, &self.flow_comps, |c, io| c.flows(io));
            for (j, &net) in self.junctions.iter().enumerate() {
                ctx.res[self.n_comp_res + j] = ctx.net_flow[net];
            }
            if has_out {
                self.run_phase(&mut ctx, &self.state_comps, |c, io| c.derivatives(io));
                for (gk, &z) in g.iter_mut().zip(&self.dae_z) {
                    *gk = ctx.res[self.row_of_z[z]];
                }
            }
        }
        ws.dydt_scratch = scratch;
        ws.phase_evaluations += 1;
        Ok(())
    }

    /// Coloured finite-difference Jacobian of the DAE residual at x, values in the order of
    /// `dae_cols`.
    pub fn dae_jacobian(
        &self,
        ws: &mut Workspace,
        t: f64,
        x: &[f64],
        d: &[f64],
        f0: &[f64],
        values: &mut [Vec<f64>],
    ) -> Result<(), EvalError> {
        let n = x.len();
        let mut xp = x.to_vec();
        let mut fp = vec![0.0; n];
        let base = ws.warm_start();
        for group in &self.dae_colours {
            for &j in group {
                xp[j] = x[j] + self.dae_probe(j, x[j]);
            }
            ws.set_warm_start(&base);
            self.dae_residual(ws, t, &xp, d, &mut fp)?;
            for &j in group {
                let h = xp[j] - x[j];
                for (k, &r) in self.dae_cols[j].iter().enumerate() {
                    values[j][k] = (fp[r] - f0[r]) / h;
                }
                xp[j] = x[j];
            }
        }
        ws.set_warm_start(&base);
        Ok(())
    }

    /// Finite-difference step for DAE unknown `j` at value `v`.
    fn dae_probe(&self, j: usize, v: f64) -> f64 {
        let n_y = self.n_states();
        if j < n_y {
            (v.abs() * 1e-7).max(self.y_scale[j] * 1e-7)
        } else {
            // Small beside the unknown's tolerance scale, not its value: a coupler node 1 km
            // down the track must not be probed across a draft gear's kink.
            (self.z_scale[self.dae_z[j - n_y]] * 1e-7).max(v.abs() * 4.0 * f64::EPSILON.sqrt() * 1e-4)
        }
    }

    /// Potentials of every net after a full evaluation at (t, y, d).
    pub fn potentials(&self, ws: &mut Workspace, t: f64, y: &[f64], d: &[f64]) -> Result<Vec<f64>, EvalError> {
        let mut dy = vec![0.0; self.n_states()];
        self.rhs(ws, t, y, d, &mut dy)?;
        Ok(ws.pot.clone())
    }

    /// Outputs of every component at (t, y, d).
    pub fn outputs(&self, ws: &mut Workspace, t: f64, y: &[f64], d: &[f64], out: &mut [f64]) -> Result<(), EvalError> {
        let all: Vec<usize> = (0..self.comps.len()).filter(|&c| self.n_outputs[c] > 0).collect();
        self.outputs_of(ws, t, y, d, out, &all)
    }

    /// The components whose outputs include any of `outputs` (indices into `output_names`).
    pub fn output_components(&self, outputs: &[usize]) -> Vec<usize> {
        (0..self.comps.len())
            .filter(|&c| {
                let (a, n) = (self.output_offset[c], self.n_outputs[c]);
                n > 0 && outputs.iter().any(|&k| k >= a && k < a + n)
            })
            .collect()
    }

    /// Outputs of the components `comps` at (t, y, d); the other entries of `out` are left as
    /// they are.
    pub fn outputs_of(
        &self,
        ws: &mut Workspace,
        t: f64,
        y: &[f64],
        d: &[f64],
        out: &mut [f64],
        comps: &[usize],
    ) -> Result<(), EvalError> {
        self.evaluate_potentials(ws, t, y, d)?;
        let mut dy = std::mem::take(&mut ws.dydt_scratch);
        let mut ctx = Ctx { t, y, d, pot: &mut ws.pot, net_flow: &mut ws.net_flow, res: &mut ws.res, dydt: &mut dy };
        for &c in comps {
            let (off, n) = (self.output_offset[c], self.n_outputs[c]);
            self.comps[c].eval_outputs(&mut Io { ctx: &mut ctx, lay: &self.layouts[c] }, &mut out[off..off + n]);
        }
        ws.dydt_scratch = dy;
        Ok(())
    }

    /// Potentials and flows of every net at (t, y, d) in the workspace.
    fn evaluate_potentials(&self, ws: &mut Workspace, t: f64, y: &[f64], d: &[f64]) -> Result<(), EvalError> {
        self.evaluate(ws, t, y, d, None)
    }

    /// Zero-crossing functions at the DAE unknowns x = (y, z) as given (a converged step's, or
    /// the dense output between two).
    pub fn zero_crossings(
        &self,
        ws: &mut Workspace,
        t: f64,
        x: &[f64],
        d: &[f64],
        g: &mut [f64],
    ) -> Result<(), EvalError> {
        if self.n_zc == 0 {
            return Ok(());
        }
        self.evaluate_at(ws, t, x, d, None)?;
        let y = &x[..self.n_states()];
        let mut dy = std::mem::take(&mut ws.dydt_scratch);
        let mut ctx = Ctx { t, y, d, pot: &mut ws.pot, net_flow: &mut ws.net_flow, res: &mut ws.res, dydt: &mut dy };
        for &c in &self.discrete_comps {
            let n = self.comps[c].n_zero_crossings();
            if n == 0 {
                continue;
            }
            let off = self.layouts[c].zero_crossing_offset;
            self.comps[c].zero_crossings(&mut Io { ctx: &mut ctx, lay: &self.layouts[c] }, &mut g[off..off + n]);
        }
        ws.dydt_scratch = dy;
        Ok(())
    }

    /// Earliest time event requested by a component after `t`.
    pub fn next_time_event(&self, t: f64, d: &[f64]) -> Option<f64> {
        self.discrete_comps
            .iter()
            .filter_map(|&c| {
                let lay = &self.layouts[c];
                let n = self.n_discrete[c];
                self.comps[c].next_time_event(t, &d[lay.discrete_offset..lay.discrete_offset + n])
            })
            .filter(|&te| te > t)
            .min_by(|a, b| a.total_cmp(b))
    }

    /// Event iteration: update discrete states until none changes (Modelica's event iteration).
    pub fn update_discrete(&self, ws: &mut Workspace, t: f64, y: &[f64], d: &mut Vec<f64>) -> Result<usize, String> {
        for round in 0..50 {
            let pot = self.potentials(ws, t, y, d).map_err(|e| e.to_string())?;
            let before = d.clone();
            for &c in &self.discrete_comps {
                let mut io = EventIo { t, y, pot: &pot, d, lay: &self.layouts[c] };
                self.comps[c].update_discrete(&mut io);
            }
            if *d == before {
                return Ok(round);
            }
        }
        Err("discrete states keep changing at one instant (event chattering)".into())
    }

    /// Coloured finite-difference Jacobian of f at (t, y), values in the order of `jac_cols`.
    pub fn jacobian(
        &self,
        ws: &mut Workspace,
        t: f64,
        y: &[f64],
        d: &[f64],
        f0: &[f64],
        values: &mut [Vec<f64>],
    ) -> Result<(), EvalError> {
        let n = self.n_states();
        let mut yp = y.to_vec();
        let mut fp = vec![0.0; n];
        let base = ws.warm_start();
        for group in &self.colours {
            for &j in group {
                yp[j] = y[j] + (y[j].abs() * 1e-7).max(self.y_scale[j] * 1e-7);
            }
            ws.set_warm_start(&base);
            self.rhs(ws, t, &yp, d, &mut fp)?;
            for &j in group {
                let h = yp[j] - y[j];
                for (k, &r) in self.jac_cols[j].iter().enumerate() {
                    values[j][k] = (fp[r] - f0[r]) / h;
                }
                yp[j] = y[j];
            }
        }
        ws.set_warm_start(&base);
        Ok(())
    }
}
