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
    /// For each unknown column, the unknowns whose rows it enters.
    pub z_pattern: Vec<Vec<usize>>,
    pub z_colours: Vec<Vec<usize>>,
    pub z_blocks: Vec<Vec<usize>>,
    /// Constant mass matrix (row, col, value).
    pub mass: Vec<(usize, usize, f64)>,
    pub mass_identity: bool,
    /// Jacobian pattern: for each column (state), the rows it enters.
    pub jac_cols: Vec<Vec<usize>>,
    pub colours: Vec<Vec<usize>>,
    pub n_components_graph: usize,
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

/// Scratch memory for evaluations.
pub struct Workspace {
    pot: Vec<f64>,
    net_flow: Vec<f64>,
    res: Vec<f64>,
    dydt_scratch: Vec<f64>,
    /// Algebraic unknowns: the last converged values, the warm start of the next solve.
    pub z: Vec<f64>,
    /// Inverses of the algebraic blocks' Jacobians, reused (chord Newton) until convergence slows.
    zjac_inv: Vec<DMatrix<f64>>,
    zjac_valid: bool,
    /// Newton's residuals and steps, kept to spare an allocation per evaluation.
    z_residual: Vec<f64>,
    z_step: Vec<f64>,
    /// How many times the components' phases ran (the unit of work).
    pub phase_evaluations: u64,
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
            z_pattern: Vec::new(),
            z_colours: Vec::new(),
            z_blocks: Vec::new(),
            mass: Vec::new(),
            mass_identity: true,
            jac_cols: Vec::new(),
            colours: Vec::new(),
            n_components_graph: 0,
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

    pub fn workspace(&self) -> Workspace {
        let n_rows = self.n_comp_res + self.junctions.len();
        Workspace {
            pot: vec![0.0; self.nets.len()],
            net_flow: vec![0.0; self.nets.len()],
            res: vec![0.0; n_rows],
            dydt_scratch: vec![0.0; self.n_states()],
            z: self.z0.clone(),
            zjac_inv: Vec::new(),
            zjac_valid: false,
            z_residual: vec![0.0; self.z_net.len()],
            z_step: vec![0.0; self.z_net.len()],
            phase_evaluations: 0,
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

    /// Phases 1-3 (and 4 when `dydt` is given) at the unknowns `z`. Without `dydt`, only what the
    /// algebraic rows need: potentials, residuals, and flows when there are junctions.
    fn phases(&self, ws: &mut Workspace, t: f64, y: &[f64], d: &[f64], z: &[f64], dydt: Option<&mut [f64]>) {
        for (k, &net) in self.z_net.iter().enumerate() {
            ws.pot[net] = z[k];
        }
        let full = dydt.is_some();
        let need_flows = full || !self.junctions.is_empty();
        if need_flows {
            ws.net_flow.iter_mut().for_each(|v| *v = 0.0);
        }
        let mut scratch = std::mem::take(&mut ws.dydt_scratch);
        let dy: &mut [f64] = match dydt {
            Some(d) => d,
            None => &mut scratch,
        };
        {
            let mut ctx = Ctx { t, y, d, pot: &mut ws.pot, net_flow: &mut ws.net_flow, res: &mut ws.res, dydt: dy };
            for &c in &self.owners {
                self.comps[c].potentials(&mut Io { ctx: &mut ctx, lay: &self.layouts[c] });
            }
            for &c in &self.residual_comps {
                self.comps[c].residuals(&mut Io { ctx: &mut ctx, lay: &self.layouts[c] });
            }
            if need_flows {
                for &c in &self.flow_comps {
                    self.comps[c].flows(&mut Io { ctx: &mut ctx, lay: &self.layouts[c] });
                }
                for (j, &net) in self.junctions.iter().enumerate() {
                    ctx.res[self.n_comp_res + j] = ctx.net_flow[net];
                }
            }
            if full {
                for &c in &self.state_comps {
                    self.comps[c].derivatives(&mut Io { ctx: &mut ctx, lay: &self.layouts[c] });
                }
            }
        }
        ws.dydt_scratch = scratch;
        ws.phase_evaluations += 1;
    }

    /// Phases 3 (unless already done for the junctions) and 4 after `solve_algebraic`.
    fn finish_phases(&self, ws: &mut Workspace, t: f64, y: &[f64], d: &[f64], dydt: &mut [f64]) {
        let mut ctx = Ctx { t, y, d, pot: &mut ws.pot, net_flow: &mut ws.net_flow, res: &mut ws.res, dydt };
        if self.junctions.is_empty() {
            ctx.net_flow.iter_mut().for_each(|v| *v = 0.0);
            for &c in &self.flow_comps {
                self.comps[c].flows(&mut Io { ctx: &mut ctx, lay: &self.layouts[c] });
            }
        }
        for &c in &self.state_comps {
            self.comps[c].derivatives(&mut Io { ctx: &mut ctx, lay: &self.layouts[c] });
        }
    }

    /// Residual row matched to unknown k.
    fn row(&self, ws: &Workspace, k: usize) -> f64 {
        ws.res[self.row_of_z[k]]
    }

    /// Coloured finite-difference Jacobian of the algebraic rows at z, inverted block by block.
    fn algebraic_jacobian(
        &self,
        ws: &mut Workspace,
        t: f64,
        y: &[f64],
        d: &[f64],
        z: &[f64],
        g: &[f64],
    ) -> Result<(), EvalError> {
        let n_z = z.len();
        let mut zp = z.to_vec();
        let mut jac: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n_z]; // per column: (row-unknown, value)
        for group in &self.z_colours {
            zp.copy_from_slice(z);
            for &j in group {
                // Small beside the unknown's tolerance scale, not its value: a coupler node
                // 1 km down the track must not be probed across a draft gear's kink.
                zp[j] += (self.z_scale[j] * 1e-7).max(z[j].abs() * 4.0 * f64::EPSILON.sqrt() * 1e-4);
            }
            self.phases(ws, t, y, d, &zp, None);
            for &j in group {
                let h = zp[j] - z[j];
                for &k in &self.z_pattern[j] {
                    jac[j].push((k, (self.row(ws, k) - g[k]) / h));
                }
            }
        }
        ws.zjac_inv.clear();
        for block in &self.z_blocks {
            let n = block.len();
            let mut a = DMatrix::<f64>::zeros(n, n);
            for (bi, &k) in block.iter().enumerate() {
                for &(row, v) in &jac[k] {
                    if let Some(ri) = block.iter().position(|&b| b == row) {
                        a[(ri, bi)] = v;
                    }
                }
            }
            let inv = a.try_inverse().filter(|m| m.iter().all(|v| v.is_finite())).ok_or_else(|| {
                EvalError::Algebraic(format!(
                    "singular Jacobian for the unknown at `{}`",
                    self.nets[self.z_net[block[0]]].name
                ))
            })?;
            ws.zjac_inv.push(inv);
        }
        ws.zjac_valid = true;
        Ok(())
    }

    /// Solve the algebraic unknowns for (t, y, d) by Newton-Raphson, warm-started from `ws.z`.
    /// The block Jacobians are kept between calls (chord iteration) and refreshed when the
    /// iteration stops contracting.
    pub fn solve_algebraic(&self, ws: &mut Workspace, t: f64, y: &[f64], d: &[f64]) -> Result<(), EvalError> {
        let n_z = self.z_net.len();
        if n_z == 0 {
            return Ok(());
        }
        let mut z = std::mem::take(&mut ws.z);
        let mut g = std::mem::take(&mut ws.z_residual);
        let mut dz = std::mem::take(&mut ws.z_step);
        let mut fresh = false;
        let mut prev_step = f64::INFINITY;
        let mut last = (0, f64::NAN);
        let mut result = Err(EvalError::Algebraic(String::new()));
        for iter in 0..ALGEBRAIC_MAX_ITERATIONS {
            self.phases(ws, t, y, d, &z, None);
            for (k, gk) in g.iter_mut().enumerate() {
                *gk = self.row(ws, k);
            }
            let mut ws_at_z = true;
            if !ws.zjac_valid {
                if let Err(e) = self.algebraic_jacobian(ws, t, y, d, &z, &g) {
                    (ws.z, ws.z_residual, ws.z_step) = (z, g, dz);
                    return Err(e);
                }
                fresh = true;
                ws_at_z = false;
            }
            let mut max_step: f64 = 0.0;
            let mut worst = 0;
            // Piecewise-linear laws (a draft gear's segments) can make full Newton steps cycle
            // between the two sides of a kink; half steps then contract onto the root.
            let damping = if iter >= DAMPED_AFTER_ITERATIONS { 0.5 } else { 1.0 };
            for (block, inv) in self.z_blocks.iter().zip(&ws.zjac_inv) {
                let mut block_max: f64 = 0.0;
                for (bi, &k) in block.iter().enumerate() {
                    let mut step = 0.0;
                    for (bj, &kj) in block.iter().enumerate() {
                        step -= inv[(bi, bj)] * g[kj];
                    }
                    dz[k] = step;
                    // Relative to the unknown's tolerance, floored at a few ulps of its value: a
                    // coupler node 1 km down the track cannot be placed closer than ~1e-13 m.
                    let s = (step / (self.z_tolerance[k] + z[k].abs() * ROUNDOFF_ULPS * f64::EPSILON)).abs();
                    let s = if s.is_nan() { f64::INFINITY } else { s };
                    block_max = block_max.max(s);
                    if !(s <= max_step) {
                        max_step = s;
                        worst = k;
                    }
                }
                // A block already within its tolerance stays where it is while others iterate:
                // otherwise its round-off jitter would leak into finite differences taken on
                // states it does not depend on.
                if block_max >= 1.0 {
                    for &k in block {
                        z[k] += damping * dz[k];
                    }
                }
            }
            if max_step < 1.0 {
                // The workspace must hold phases 1-2 at (almost exactly) the solution; the last
                // step is below tolerance, so the evaluation before it stands unless a Jacobian
                // evaluation overwrote it.
                if !ws_at_z {
                    self.phases(ws, t, y, d, &z, None);
                }
                result = Ok(());
                break;
            }
            if !max_step.is_finite() {
                result = Err(EvalError::Algebraic(format!(
                    "Newton-Raphson on `{}` diverged",
                    self.nets[self.z_net[worst]].name
                )));
                break;
            }
            // A Jacobian that no longer contracts well is refreshed (full Newton from here): the
            // flow laws are steep near equal pressures, so a Jacobian from far away is poor.
            if max_step > 0.3 * prev_step || (!fresh && iter > 2) {
                ws.zjac_valid = false;
            }
            prev_step = max_step;
            last = (worst, max_step);
        }
        if let Err(EvalError::Algebraic(m)) = &result {
            if m.is_empty() {
                // Built only on failure: this loop runs inside every residual evaluation.
                result = Err(EvalError::Algebraic(format!(
                    "Newton-Raphson on `{}` did not converge in {ALGEBRAIC_MAX_ITERATIONS} iterations (last step {:.3e} times its tolerance)",
                    self.nets[self.z_net[last.0]].name, last.1
                )));
            }
        }
        if result.is_err() {
            ws.zjac_valid = false;
        }
        (ws.z, ws.z_residual, ws.z_step) = (z, g, dz);
        result
    }

    /// f(t, y): solve the algebraic unknowns, then the state derivatives.
    pub fn rhs(&self, ws: &mut Workspace, t: f64, y: &[f64], d: &[f64], dydt: &mut [f64]) -> Result<(), EvalError> {
        if self.z_net.is_empty() {
            let z = std::mem::take(&mut ws.z);
            self.phases(ws, t, y, d, &z, Some(dydt));
            ws.z = z;
        } else {
            // Newton leaves phases 1-2 (and 3 when there are junctions) evaluated at the solution.
            self.solve_algebraic(ws, t, y, d)?;
            self.finish_phases(ws, t, y, d, dydt);
        }
        if let Some(k) = dydt.iter().position(|v| !v.is_finite()) {
            return Err(EvalError::NotFinite(self.state_names[k].clone()));
        }
        Ok(())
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

    /// Potentials of every net at (t, y, d) in the workspace: the algebraic solve, or phase 1 alone
    /// when there are no algebraic unknowns.
    fn evaluate_potentials(&self, ws: &mut Workspace, t: f64, y: &[f64], d: &[f64]) -> Result<(), EvalError> {
        self.solve_algebraic(ws, t, y, d)?;
        if self.z_net.is_empty() {
            let z = std::mem::take(&mut ws.z);
            self.phases(ws, t, y, d, &z, None);
            ws.z = z;
        }
        Ok(())
    }

    /// Zero-crossing functions at (t, y, d).
    pub fn zero_crossings(
        &self,
        ws: &mut Workspace,
        t: f64,
        y: &[f64],
        d: &[f64],
        g: &mut [f64],
    ) -> Result<(), EvalError> {
        if self.n_zc == 0 {
            return Ok(());
        }
        self.evaluate_potentials(ws, t, y, d)?;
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
        let z_base = ws.z.clone();
        for group in &self.colours {
            for &j in group {
                yp[j] = y[j] + (y[j].abs() * 1e-7).max(self.y_scale[j] * 1e-7);
            }
            ws.z.copy_from_slice(&z_base);
            self.rhs(ws, t, &yp, d, &mut fp)?;
            for &j in group {
                let h = yp[j] - y[j];
                for (k, &r) in self.jac_cols[j].iter().enumerate() {
                    values[j][k] = (fp[r] - f0[r]) / h;
                }
                yp[j] = y[j];
            }
        }
        ws.z.copy_from_slice(&z_base);
        Ok(())
    }
}
