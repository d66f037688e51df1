//! The flattened system: one state vector, one residual. Evaluating it runs the components'
//! phases in order and, first, solves the algebraic unknowns (valve-piston strokes, junction
//! pressures, later coupler coordinates) by Newton-Raphson with a coloured finite-difference
//! Jacobian, block by block (the blocks are the strongly connected components found at compile
//! time). The integrator sees an ODE  M ẏ = f(t, y)  with a constant sparse M.
//!
//! The compiled system is read-only data in typed parts (`parts.rs`: components, nets, states,
//! discrete states, outputs, algebraic unknowns, Jacobian patterns), each read through methods;
//! the scratch memory of evaluations is in [`Workspace`].

mod force_balance;
mod parts;
mod window;

pub use parts::{Algebraic, AlgebraicBlock, Components, Discrete, Net, Nets, Outputs, Patterns, PatternsMut, States};
pub use window::Window;

use crate::components::{Component, Ctx, EventIo, Io, PortKind, PortRole};
use nalgebra::DMatrix;
use parts::Phases;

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

/// The compiled system, read-only: its parts, each with a small read API, and the index lists
/// of the evaluation phases. Scratch memory is in [`Workspace`].
pub struct System {
    name: String,
    components: Components,
    nets: Nets,
    states: States,
    discrete: Discrete,
    outputs: Outputs,
    algebraic: Algebraic,
    patterns: Patterns,
    phases: Phases,
    /// The phases restricted to the mechanical components, for the Jacobian columns of the car
    /// bodies' positions and velocities (`motion_jacobian_columns`); `None` when a row those
    /// columns reach is not the mechanics' alone.
    motion_phases: Option<Phases>,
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
    /// A block's unknowns before its Newton-Raphson, kept for the safeguarded restart.
    block_start: Vec<f64>,
    block_step: Vec<f64>,
    /// Per block: the anchors' positions at its last solution (NaN before the first).
    block_anchors: Vec<Vec<f64>>,
    /// How many times every component's phases ran (the unit of work).
    pub phase_evaluations: u64,
    /// How many times one block's components ran (inside the algebraic Newton-Raphson).
    pub block_evaluations: u64,
    /// How many car bodies' components the window evaluations ran (`System::window_residual`):
    /// the bodies' substeps' work, in units of one body.
    pub window_body_evaluations: u64,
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
    /// The system from its parts (the compiler's last stage).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        name: String,
        components: Components,
        nets: Nets,
        states: States,
        discrete: Discrete,
        outputs: Outputs,
        algebraic: Algebraic,
        patterns: Patterns,
    ) -> System {
        let phases = Phases::new(&components, &outputs);
        let mut sys = System {
            name,
            components,
            nets,
            states,
            discrete,
            outputs,
            algebraic,
            patterns,
            phases,
            motion_phases: None,
        };
        sys.motion_phases = sys.mechanical_phases();
        sys
    }

    /// The phases of the mechanical components alone (those with a port on a mechanical net),
    /// provided that every row the motion unknowns' Jacobian columns reach is computed by them: a
    /// state of a kept component, every flow into whose ports comes from kept components, or the
    /// balance of a mechanical junction. Every owner still sets its potentials. Then an evaluation
    /// of the kept components gives every entry of those columns, the other rows being left as
    /// they were. `None` when a reached row is not the mechanics' alone.
    fn mechanical_phases(&self) -> Option<Phases> {
        let comps = &self.components;
        let net_of = |c: usize| comps.slots(c).port_net.iter().map(|&n| n as usize);
        let kept: Vec<bool> =
            (0..comps.len()).map(|c| net_of(c).any(|n| self.nets.get(n).kind() == PortKind::Mechanical)).collect();
        let role = |c: usize, p: usize| {
            let kind = comps.declaration(c);
            match kind.ports.get(p) {
                Some(port) => port.role,
                None => kind.repeated_ports[(p - kind.ports.len()) % kind.repeated_ports.len()].role,
            }
        };
        // Every component that puts a flow into net n is kept.
        let flows_kept =
            |n: usize| self.nets.get(n).members().iter().all(|&(c, p)| kept[c] || role(c, p) != PortRole::Flow);
        let n_y = self.n_states();
        let mut owner_of_state = vec![usize::MAX; n_y];
        for c in 0..comps.len() {
            let first = comps.layout(c).state_offset;
            let n = comps.declaration(c).n_states(comps.get(c).repeats());
            owner_of_state[first..first + n].iter_mut().for_each(|o| *o = c);
        }
        let row_is_mechanical = |r: usize| {
            if r < n_y {
                let c = owner_of_state[r];
                c != usize::MAX && kept[c] && net_of(c).all(flows_kept)
            } else {
                let net = self.algebraic.net(self.algebraic.dae_z()[r - n_y]);
                self.nets.get(net).kind() == PortKind::Mechanical && flows_kept(net)
            }
        };
        let motion = self.motion_unknowns();
        let columns = self.patterns.dae_columns();
        let mut reached = (0..columns.len()).filter(|&j| motion[j]).flat_map(|j| columns[j].iter().copied()).peekable();
        let closed = reached.peek().is_some() && reached.all(row_is_mechanical);
        closed.then(|| self.phases.restricted(|c| kept[c]))
    }

    /// Whether the car bodies' Jacobian columns are refreshed by the mechanical components alone
    /// (`mechanical_phases`).
    pub fn has_mechanical_phases(&self) -> bool {
        self.motion_phases.is_some()
    }

    /// The model's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The component instances: components, names, kinds, layouts.
    pub fn components(&self) -> &Components {
        &self.components
    }
    pub fn nets(&self) -> &Nets {
        &self.nets
    }
    /// The continuous states y: initial values, scales, names.
    pub fn states(&self) -> &States {
        &self.states
    }
    /// The discrete states d and the number of zero crossings.
    pub fn discrete(&self) -> &Discrete {
        &self.discrete
    }
    /// The outputs' names, units and components (their values: [`System::eval_outputs`]).
    pub fn outputs(&self) -> &Outputs {
        &self.outputs
    }
    /// The algebraic unknowns z, their rows and blocks.
    pub fn algebraic(&self) -> &Algebraic {
        &self.algebraic
    }
    /// The Jacobian patterns, their colourings and the mass matrix.
    pub fn patterns(&self) -> &Patterns {
        &self.patterns
    }
    /// The patterns, to be altered by tests that check that a dropped entry is detected.
    #[doc(hidden)]
    pub fn patterns_mut_for_tests(&mut self) -> PatternsMut<'_> {
        self.patterns.as_mut()
    }

    pub fn n_states(&self) -> usize {
        self.states.len()
    }
    pub fn n_algebraic(&self) -> usize {
        self.algebraic.len()
    }
    pub fn jacobian_nonzeros(&self) -> usize {
        self.patterns.ode_nonzeros()
    }
    /// Unknowns of the DAE: the states, then the algebraic unknowns.
    pub fn n_unknowns(&self) -> usize {
        self.n_states() + self.algebraic.dae_z().len()
    }
    /// Nominal magnitude of DAE unknown `i` (tolerances and finite-difference steps).
    pub fn unknown_scale(&self, i: usize) -> f64 {
        let n_y = self.n_states();
        if i < n_y {
            self.states.scale(i)
        } else {
            self.algebraic.scale(self.algebraic.dae_z()[i - n_y])
        }
    }
    /// Name of DAE unknown `i` for messages: a state, or the net of an algebraic unknown.
    pub fn unknown_name(&self, i: usize) -> String {
        let n_y = self.n_states();
        if i < n_y {
            self.states.name(i).to_string()
        } else {
            format!("algebraic {}", self.algebraic_net_name(self.algebraic.dae_z()[i - n_y]))
        }
    }
    /// Per DAE unknown (states, then the stepper's algebraic unknowns): whether it is a
    /// position or a velocity state, by its declared unit (a car body's s and v; the coupler
    /// nodes are solved inside f and are not DAE unknowns). The stepper refreshes their Jacobian
    /// columns alone when its Newton iteration slows at one of them (`Stepper::stage`).
    pub fn motion_unknowns(&self) -> Vec<bool> {
        let mut mask = vec![false; self.n_unknowns()];
        let comps = &self.components;
        let is_motion = |d: &crate::components::StateDecl| matches!(d.unit, "m" | "m/s");
        for c in 0..comps.len() {
            let kind = comps.declaration(c);
            let first = comps.layout(c).state_offset;
            for (k, m) in mask[first..first + kind.n_states(comps.get(c).repeats())].iter_mut().enumerate() {
                *m = match kind.states.get(k) {
                    Some(d) => is_motion(d),
                    None => is_motion(&kind.repeated_states[(k - kind.states.len()) % kind.repeated_states.len()]),
                };
            }
        }
        mask
    }
    /// The name of algebraic unknown `k`'s net.
    fn algebraic_net_name(&self, k: usize) -> &str {
        self.nets.name(self.algebraic.net(k))
    }
    /// Initial DAE unknowns: the states' initial values and the unknowns in `ws` (solve them
    /// first with `solve_algebraic` for a consistent start).
    pub fn dae_unknowns(&self, ws: &Workspace, y: &[f64]) -> Vec<f64> {
        let mut x = y.to_vec();
        x.extend(self.algebraic.dae_z().iter().map(|&z| ws.z[z]));
        x
    }

    pub fn workspace(&self) -> Workspace {
        let blocks = self.algebraic.blocks();
        Workspace {
            pot: vec![0.0; self.nets.len()],
            net_flow: vec![0.0; self.nets.len()],
            res: vec![0.0; self.algebraic.n_rows()],
            dydt_scratch: vec![0.0; self.n_states()],
            z: self.algebraic.initial().to_vec(),
            block_inverse: blocks.iter().map(|b| vec![0.0; b.unknowns().len().pow(2)]).collect(),
            block_inverse_valid: vec![false; blocks.len()],
            block_residual: Vec::new(),
            block_start: Vec::new(),
            block_step: Vec::new(),
            block_anchors: blocks.iter().map(|b| vec![f64::NAN; b.anchor_nets().len()]).collect(),
            phase_evaluations: 0,
            block_evaluations: 0,
            window_body_evaluations: 0,
        }
    }

    pub fn discrete_index(&self, name: &str) -> Option<usize> {
        self.discrete.index(name)
    }
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.outputs.index(name)
    }
    pub fn instance_index(&self, name: &str) -> Option<usize> {
        self.components.index(name)
    }

    /// Runs one phase of the components `comps`.
    fn run_phase(&self, ctx: &mut Ctx, comps: &[usize], phase: fn(&dyn Component, &mut Io)) {
        for &c in comps {
            phase(self.components.get(c), &mut Io { ctx, at: self.components.slots(c) });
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
        for (k, &net) in self.algebraic.nets().iter().enumerate() {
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
            self.run_phase(&mut ctx, &self.phases.owners, |c, io| c.potentials(io));
        }
        for b in 0..self.algebraic.blocks().len() {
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
            self.run_phase(&mut ctx, &self.phases.flows, |c, io| c.flows(io));
            if full {
                self.run_phase(&mut ctx, &self.phases.derivatives, |c, io| c.derivatives(io));
            }
            ws.phase_evaluations += 1;
        }
        ws.dydt_scratch = scratch;
        result
    }

    /// Evaluates block `b`'s rows at the unknowns in `ws.z`: its unknowns' potentials, the
    /// owners that read them, its residuals and its junctions' flow balances.
    fn evaluate_block(&self, ws: &mut Workspace, b: usize, t: f64, y: &[f64], d: &[f64]) {
        let block = &self.algebraic.blocks()[b];
        for &k in block.unknowns() {
            ws.pot[self.algebraic.net(k)] = ws.z[k];
        }
        let Workspace { pot, net_flow, res, dydt_scratch, .. } = ws;
        let mut ctx = Ctx { t, y, d, pot, net_flow, res, dydt: dydt_scratch };
        self.run_phase(&mut ctx, block.potential_comps(), |c, io| c.potentials(io));
        self.run_phase(&mut ctx, block.residual_comps(), |c, io| c.residuals(io));
        if !block.junction_nets().is_empty() {
            for &net in block.junction_nets() {
                ctx.net_flow[net] = 0.0;
            }
            self.run_phase(&mut ctx, block.flow_comps(), |c, io| c.flows(io));
            let n_comp_res = self.algebraic.n_component_rows();
            for &row in block.rows() {
                if row >= n_comp_res {
                    ctx.res[row] = ctx.net_flow[self.algebraic.junctions()[row - n_comp_res]];
                }
            }
        }
        ws.block_evaluations += 1;
    }

    /// Finite-difference Jacobian of block `b`'s rows at `ws.z` (whose residuals are
    /// `ws.block_residual`), inverted into `ws.block_inverse[b]`.
    fn block_jacobian(&self, ws: &mut Workspace, b: usize, t: f64, y: &[f64], d: &[f64]) -> Result<(), EvalError> {
        let block = &self.algebraic.blocks()[b];
        let n = block.unknowns().len();
        let mut a = DMatrix::<f64>::zeros(n, n);
        for (col, &k) in block.unknowns().iter().enumerate() {
            let z = ws.z[k];
            // Small beside the unknown's tolerance scale, not its value: a coupler node 1 km
            // down the track must not be probed across a draft gear's kink.
            let h = (self.algebraic.scale(k) * 1e-7).max(z.abs() * 4.0 * f64::EPSILON.sqrt() * 1e-4);
            ws.z[k] = z + h;
            self.evaluate_block(ws, b, t, y, d);
            let h = ws.z[k] - z;
            for (row, &r) in block.rows().iter().enumerate() {
                a[(row, col)] = (ws.res[r] - ws.block_residual[row]) / h;
            }
            ws.z[k] = z;
        }
        let singular = || {
            EvalError::Algebraic(format!(
                "singular Jacobian for the unknown at `{}`",
                self.algebraic_net_name(block.unknowns()[0])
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
        let block = &self.algebraic.blocks()[b];
        if block.anchor_nets().is_empty() {
            return;
        }
        let moved: f64 = block.anchor_nets().iter().zip(&ws.block_anchors[b]).map(|(&net, a)| ws.pot[net] - a).sum();
        let shift = moved / block.anchor_nets().len() as f64;
        if shift.is_finite() {
            for &k in block.unknowns() {
                ws.z[k] += shift;
            }
        }
    }

    /// Solves block `b`, warm-started from `ws.z`: by the chord Newton-Raphson below and, for a
    /// block of mechanical nodes where that fails (a cold start across the kinks of a soft
    /// cushioning unit and a stiff knuckle), again from the same start by the safeguarded solve
    /// of `force_balance.rs`, which converges from any state. Runs where the plain iteration
    /// converges are unchanged.
    fn solve_block(&self, ws: &mut Workspace, b: usize, t: f64, y: &[f64], d: &[f64]) -> Result<(), EvalError> {
        let block = &self.algebraic.blocks()[b];
        if !block.solved_in_f() {
            return self.solve_block_newton(ws, b, t, y, d);
        }
        // The start is kept in workspace scratch: this runs for every coupler block in every
        // evaluation, so it must not allocate.
        let mut start = std::mem::take(&mut ws.block_start);
        start.clear();
        start.extend(block.unknowns().iter().map(|&k| ws.z[k]));
        let solved = match self.solve_block_newton(ws, b, t, y, d) {
            Ok(()) => Ok(()),
            Err(plain) => {
                for (&k, &z) in block.unknowns().iter().zip(&start) {
                    ws.z[k] = if z.is_finite() { z } else { self.algebraic.initial()[k] };
                }
                self.follow_anchors(ws, b);
                self.solve_force_balance(ws, b, t, y, d, plain)
            }
        };
        ws.block_start = start;
        solved
    }

    /// Solves block `b` by Newton-Raphson, warm-started from `ws.z`. The block's inverse
    /// Jacobian is kept between calls (chord iteration) and refreshed when the iteration stops
    /// contracting. On return the workspace holds the block's evaluation at its solution.
    fn solve_block_newton(&self, ws: &mut Workspace, b: usize, t: f64, y: &[f64], d: &[f64]) -> Result<(), EvalError> {
        let block = &self.algebraic.blocks()[b];
        let n = block.unknowns().len();
        ws.block_residual.resize(n, 0.0);
        ws.block_step.resize(n, 0.0);
        self.follow_anchors(ws, b);
        let mut fresh = false;
        let mut prev_step = f64::INFINITY;
        let mut last = (block.unknowns()[0], f64::NAN);
        for iter in 0..ALGEBRAIC_MAX_ITERATIONS {
            self.evaluate_block(ws, b, t, y, d);
            for (g, &r) in ws.block_residual.iter_mut().zip(block.rows()) {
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
            let mut worst = block.unknowns()[0];
            for (i, &k) in block.unknowns().iter().enumerate() {
                let step: f64 = -(0..n).map(|j| inv[i * n + j] * ws.block_residual[j]).sum::<f64>();
                ws.block_step[i] = step;
                // Relative to the unknown's tolerance, floored at a few ulps of its value: a
                // coupler node 1 km down the track cannot be placed closer than ~1e-13 m.
                let s = (step / (self.algebraic.tolerance(k) + ws.z[k].abs() * ROUNDOFF_ULPS * f64::EPSILON)).abs();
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
                if block.potential_comps().is_empty() && max_step >= STALE_JACOBIAN_ACCEPT {
                    // Nothing has read these unknowns but the block's own rows, which the full
                    // pass after the blocks evaluates again: take the last Newton step too, so
                    // the solution is good well below the tolerance and finite differences of
                    // f do not see the iteration's history. A step already far below the
                    // tolerance is round-off and is not taken: restarting from a solution then
                    // returns it unchanged.
                    for (i, &k) in block.unknowns().iter().enumerate() {
                        ws.z[k] += ws.block_step[i];
                        ws.pot[self.algebraic.net(k)] = ws.z[k];
                    }
                } else if !ws_at_z {
                    self.evaluate_block(ws, b, t, y, d);
                }
                for (a, &net) in ws.block_anchors[b].iter_mut().zip(block.anchor_nets()) {
                    *a = ws.pot[net];
                }
                return Ok(());
            }
            if !max_step.is_finite() {
                return Err(EvalError::Algebraic(format!(
                    "Newton-Raphson on `{}` diverged",
                    self.algebraic_net_name(worst)
                )));
            }
            // Piecewise-linear laws (a draft gear's segments) can make full Newton steps cycle
            // between the two sides of a kink; half steps then contract onto the root.
            let damping = if iter >= DAMPED_AFTER_ITERATIONS { 0.5 } else { 1.0 };
            for (i, &k) in block.unknowns().iter().enumerate() {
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
            self.algebraic_net_name(last.0), last.1
        )))
    }

    /// The first algebraic block, in evaluation order, whose Newton-Raphson fails at (t, y, d)
    /// with a singular Jacobian (a junction whose balance does not depend on its own pressure:
    /// a restriction into a closed port); `None` when every block solves or fails otherwise.
    /// For `check`'s diagnosis of a model that cannot be evaluated.
    pub fn singular_block(&self, ws: &mut Workspace, t: f64, y: &[f64], d: &[f64]) -> Option<usize> {
        for (k, &net) in self.algebraic.nets().iter().enumerate() {
            ws.pot[net] = ws.z[k];
        }
        {
            let Workspace { pot, net_flow, res, dydt_scratch, .. } = ws;
            let mut ctx = Ctx { t, y, d, pot, net_flow, res, dydt: dydt_scratch };
            self.run_phase(&mut ctx, &self.phases.owners, |c, io| c.potentials(io));
        }
        for b in 0..self.algebraic.blocks().len() {
            if self.solve_block(ws, b, t, y, d).is_ok() {
                continue;
            }
            // Probe the Jacobian at the block's start, where the failure began.
            for &k in self.algebraic.blocks()[b].unknowns() {
                ws.z[k] = self.algebraic.initial()[k];
            }
            self.evaluate_block(ws, b, t, y, d);
            let rows = self.algebraic.blocks()[b].rows();
            ws.block_residual.resize(rows.len(), 0.0);
            for (g, &r) in ws.block_residual.iter_mut().zip(rows) {
                *g = ws.res[r];
            }
            let singular = self.block_jacobian(ws, b, t, y, d).is_err();
            ws.block_inverse_valid[b] = false;
            return singular.then_some(b);
        }
        None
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
            return Err(EvalError::NotFinite(self.states.name(k).to_string()));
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
        self.dae_residual_by(ws, t, x, d, out, &self.phases)
    }

    /// [`System::dae_residual`] as `phases` evaluate it (rows no component of theirs computes
    /// keep what `out` held).
    fn dae_residual_by(
        &self,
        ws: &mut Workspace,
        t: f64,
        x: &[f64],
        d: &[f64],
        out: &mut [f64],
        phases: &Phases,
    ) -> Result<(), EvalError> {
        self.evaluate_phases_at(ws, t, x, d, Some(out), phases)?;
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
        self.evaluate_phases_at(ws, t, x, d, out, &self.phases)
    }

    /// [`System::evaluate_at`] running `phases` (all of them, or the mechanical ones).
    fn evaluate_phases_at(
        &self,
        ws: &mut Workspace,
        t: f64,
        x: &[f64],
        d: &[f64],
        out: Option<&mut [f64]>,
        phases: &Phases,
    ) -> Result<(), EvalError> {
        let n_y = self.n_states();
        let (y, z) = x.split_at(n_y);
        for (k, &zk) in self.algebraic.dae_z().iter().enumerate() {
            ws.z[zk] = z[k];
        }
        for (k, &net) in self.algebraic.nets().iter().enumerate() {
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
            self.run_phase(&mut ctx, &phases.owners, |c, io| c.potentials(io));
        }
        for &b in self.algebraic.blocks_in_f() {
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
            self.run_phase(&mut ctx, &phases.residuals, |c, io| c.residuals(io));
            self.run_phase(&mut ctx, &phases.flows, |c, io| c.flows(io));
            let n_comp_res = self.algebraic.n_component_rows();
            for (j, &net) in self.algebraic.junctions().iter().enumerate() {
                ctx.res[n_comp_res + j] = ctx.net_flow[net];
            }
            if has_out {
                self.run_phase(&mut ctx, &phases.derivatives, |c, io| c.derivatives(io));
                for (gk, &z) in g.iter_mut().zip(self.algebraic.dae_z()) {
                    *gk = ctx.res[self.algebraic.row(z)];
                }
            }
        }
        ws.dydt_scratch = scratch;
        ws.phase_evaluations += 1;
        Ok(())
    }

    /// Coloured finite-difference Jacobian of the DAE residual at x, values in the order of
    /// `patterns().dae_columns()`.
    pub fn dae_jacobian(
        &self,
        ws: &mut Workspace,
        t: f64,
        x: &[f64],
        d: &[f64],
        f0: &[f64],
        values: &mut [Vec<f64>],
    ) -> Result<(), EvalError> {
        self.dae_jacobian_columns(ws, t, x, d, f0, values, self.patterns.dae_colours())
    }

    /// [`System::dae_jacobian`] of the columns in `colours` only (a colouring of a subset of
    /// the columns, `compiler::colour_columns`); the other values are left as they are.
    #[allow(clippy::too_many_arguments)]
    pub fn dae_jacobian_columns(
        &self,
        ws: &mut Workspace,
        t: f64,
        x: &[f64],
        d: &[f64],
        f0: &[f64],
        values: &mut [Vec<f64>],
        colours: &[Vec<usize>],
    ) -> Result<(), EvalError> {
        self.jacobian_columns_by(ws, t, x, d, f0, values, colours, &self.phases)
    }

    /// [`System::dae_jacobian_columns`] for a colouring of the car bodies' positions and
    /// velocities (`motion_unknowns`): each probe evaluates the mechanical components only, when
    /// the system's structure allows it (`mechanical_phases`), about half the work of a whole
    /// evaluation on the ECP trains. The entries are those of the whole evaluation: the rows these
    /// columns reach are computed by the same components from the same potentials.
    #[allow(clippy::too_many_arguments)]
    pub fn motion_jacobian_columns(
        &self,
        ws: &mut Workspace,
        t: f64,
        x: &[f64],
        d: &[f64],
        f0: &[f64],
        values: &mut [Vec<f64>],
        colours: &[Vec<usize>],
    ) -> Result<(), EvalError> {
        let phases = self.motion_phases.as_ref().unwrap_or(&self.phases);
        self.jacobian_columns_by(ws, t, x, d, f0, values, colours, phases)
    }

    /// The coloured differences of the DAE residual as `phases` evaluate it.
    #[allow(clippy::too_many_arguments)]
    fn jacobian_columns_by(
        &self,
        ws: &mut Workspace,
        t: f64,
        x: &[f64],
        d: &[f64],
        f0: &[f64],
        values: &mut [Vec<f64>],
        colours: &[Vec<usize>],
        phases: &Phases,
    ) -> Result<(), EvalError> {
        let columns = self.patterns.dae_columns();
        let probe = |j: usize, v: f64| self.dae_probe(j, v);
        coloured_differences(ws, x, f0, columns, colours, probe, values, |ws, xp, fp| {
            self.dae_residual_by(ws, t, xp, d, fp, phases)
        })
    }

    /// Finite-difference step for DAE unknown `j` at value `v`.
    fn dae_probe(&self, j: usize, v: f64) -> f64 {
        let n_y = self.n_states();
        if j < n_y {
            (v.abs() * 1e-7).max(self.states.scale(j) * 1e-7)
        } else {
            // Small beside the unknown's tolerance scale, not its value: a coupler node 1 km
            // down the track must not be probed across a draft gear's kink.
            (self.algebraic.scale(self.algebraic.dae_z()[j - n_y]) * 1e-7)
                .max(v.abs() * 4.0 * f64::EPSILON.sqrt() * 1e-4)
        }
    }

    /// Potentials of every net after a full evaluation at (t, y, d).
    pub fn potentials(&self, ws: &mut Workspace, t: f64, y: &[f64], d: &[f64]) -> Result<Vec<f64>, EvalError> {
        let mut dy = vec![0.0; self.n_states()];
        self.rhs(ws, t, y, d, &mut dy)?;
        Ok(ws.pot.clone())
    }

    /// Outputs of every component at (t, y, d) (as `Component::eval_outputs`; their names and
    /// units: [`System::outputs`]).
    pub fn eval_outputs(
        &self,
        ws: &mut Workspace,
        t: f64,
        y: &[f64],
        d: &[f64],
        out: &mut [f64],
    ) -> Result<(), EvalError> {
        self.eval_outputs_of(ws, t, y, d, out, &self.phases.outputs)
    }

    /// The components whose outputs include any of `outputs` (indices into `outputs().names()`).
    pub fn output_components(&self, outputs: &[usize]) -> Vec<usize> {
        (0..self.components.len())
            .filter(|&c| {
                let r = self.outputs.of_component(c);
                !r.is_empty() && outputs.iter().any(|k| r.contains(k))
            })
            .collect()
    }

    /// Outputs of the components `comps` at (t, y, d); the other entries of `out` are left as
    /// they are.
    pub fn eval_outputs_of(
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
            let at = self.components.slots(c);
            self.components.get(c).eval_outputs(&mut Io { ctx: &mut ctx, at }, &mut out[self.outputs.of_component(c)]);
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
        if self.discrete.n_zero_crossings() == 0 {
            return Ok(());
        }
        self.evaluate_at(ws, t, x, d, None)?;
        let y = &x[..self.n_states()];
        let mut dy = std::mem::take(&mut ws.dydt_scratch);
        let mut ctx = Ctx { t, y, d, pot: &mut ws.pot, net_flow: &mut ws.net_flow, res: &mut ws.res, dydt: &mut dy };
        for &c in &self.phases.discrete {
            let comp = self.components.get(c);
            let n = comp.n_zero_crossings();
            if n == 0 {
                continue;
            }
            let off = self.components.layout(c).zero_crossing_offset;
            comp.zero_crossings(&mut Io { ctx: &mut ctx, at: self.components.slots(c) }, &mut g[off..off + n]);
        }
        ws.dydt_scratch = dy;
        Ok(())
    }

    /// Earliest time event requested by a component after `t`.
    pub fn next_time_event(&self, t: f64, d: &[f64]) -> Option<f64> {
        self.phases
            .discrete
            .iter()
            .filter_map(|&c| self.components.get(c).next_time_event(t, &d[self.discrete.of_component(c)]))
            .filter(|&te| te > t)
            .min_by(|a, b| a.total_cmp(b))
    }

    /// Event iteration: update discrete states until none changes (Modelica's event iteration).
    pub fn update_discrete(&self, ws: &mut Workspace, t: f64, y: &[f64], d: &mut Vec<f64>) -> Result<usize, String> {
        for round in 0..50 {
            let pot = self.potentials(ws, t, y, d).map_err(|e| e.to_string())?;
            let before = d.clone();
            for &c in &self.phases.discrete {
                let mut io = EventIo { t, y, pot: &pot, d, at: self.components.slots(c) };
                self.components.get(c).update_discrete(&mut io);
            }
            if *d == before {
                for &c in &self.phases.discrete {
                    let io = EventIo { t, y, pot: &pot, d, at: self.components.slots(c) };
                    if let Some(msg) = self.components.get(c).fault(&io) {
                        return Err(format!("`{}` {msg}", self.components.name(c)));
                    }
                }
                return Ok(round);
            }
        }
        Err("discrete states keep changing at one instant (event chattering)".into())
    }

    /// Coloured finite-difference Jacobian of f at (t, y), values in the order of
    /// `patterns().ode_columns()`.
    pub fn jacobian(
        &self,
        ws: &mut Workspace,
        t: f64,
        y: &[f64],
        d: &[f64],
        f0: &[f64],
        values: &mut [Vec<f64>],
    ) -> Result<(), EvalError> {
        let (columns, colours) = (self.patterns.ode_columns(), self.patterns.ode_colours());
        let probe = |j: usize, v: f64| (v.abs() * 1e-7).max(self.states.scale(j) * 1e-7);
        coloured_differences(ws, y, f0, columns, colours, probe, values, |ws, yp, fp| self.rhs(ws, t, yp, d, fp))
    }
}

/// Coloured finite differences around x (where f is `f0`): the columns of each colour are probed
/// together by `probe(j, x_j)`, `eval` gives f there, and each column's rows take the change. Every
/// probe starts from the workspace's warm start at the call, which is restored at the end.
#[allow(clippy::too_many_arguments)]
fn coloured_differences(
    ws: &mut Workspace,
    x: &[f64],
    f0: &[f64],
    columns: &[Vec<usize>],
    colours: &[Vec<usize>],
    probe: impl Fn(usize, f64) -> f64,
    values: &mut [Vec<f64>],
    mut eval: impl FnMut(&mut Workspace, &[f64], &mut [f64]) -> Result<(), EvalError>,
) -> Result<(), EvalError> {
    let mut xp = x.to_vec();
    let mut fp = vec![0.0; f0.len()];
    let base = ws.warm_start();
    for group in colours {
        for &j in group {
            xp[j] = x[j] + probe(j, x[j]);
        }
        ws.set_warm_start(&base);
        eval(ws, &xp, &mut fp)?;
        for &j in group {
            let h = xp[j] - x[j];
            for (k, &r) in columns[j].iter().enumerate() {
                values[j][k] = (fp[r] - f0[r]) / h;
            }
            xp[j] = x[j];
        }
    }
    ws.set_warm_start(&base);
    Ok(())
}
