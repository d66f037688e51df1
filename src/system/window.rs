//! A window: a few car bodies whose rows of the DAE residual are evaluated by the components that
//! compute them alone. The multirate step (`solver::multirate`) integrates such a window in
//! short substeps (the slack run-in front) while the rest of the train takes one long step, and a
//! substep must cost what the window's components cost, not the train's.
//!
//! The rows are every state of the window's bodies. They are computed by the bodies themselves and
//! by every component that puts a flow (a coupler force) into one of their nets; those read the
//! potentials of their nets (set by their owners, or solved by the coupler nodes' blocks inside
//! f). Nothing else enters those rows, so the evaluation gives them bit for bit as the whole one
//! does (`tests/multirate.rs` checks it on every train model).

use super::{Ctx, EvalError, PortRole, System, Workspace};

/// What one evaluation of a window's rows runs.
pub struct Window {
    bodies: Vec<usize>,
    /// The DAE unknowns whose rows the window computes (every state of its bodies), sorted.
    unknowns: Vec<usize>,
    /// Owners of every net the window's components and coupler blocks read.
    owners: Vec<usize>,
    /// The coupler-node blocks (solved inside f) on the window's components' nets.
    blocks: Vec<usize>,
    /// The bodies and every component with a flow into one of their nets, in phase order.
    residual_comps: Vec<usize>,
    flow_comps: Vec<usize>,
    derivative_comps: Vec<usize>,
    /// The nets those components put flows into (zeroed before their flows).
    flow_nets: Vec<usize>,
    /// Algebraic unknowns on the nets read: (index into `Workspace::z`, net) ...
    algebraic_nets: Vec<(usize, usize)>,
    /// ... and those of them that are the stepper's DAE unknowns: (index into x, into
    /// `Workspace::z`); the others are the coupler nodes, solved here.
    dae_reads: Vec<(usize, usize)>,
    /// The discrete states of every component the evaluation runs (indices into d), sorted:
    /// nothing else in d changes the window's rows.
    discrete: Vec<usize>,
}

impl Window {
    /// The DAE unknowns whose rows the window computes, sorted.
    pub fn unknowns(&self) -> &[usize] {
        &self.unknowns
    }
    /// The body components of the window.
    pub fn bodies(&self) -> &[usize] {
        &self.bodies
    }
    /// The discrete states its rows depend on (indices into d, sorted).
    pub fn discrete_states(&self) -> &[usize] {
        &self.discrete
    }
}

impl System {
    /// The car bodies: components with a velocity state (unit m/s), in component order.
    pub fn bodies(&self) -> Vec<usize> {
        let comps = &self.components;
        (0..comps.len()).filter(|&c| comps.declaration(c).states.iter().any(|s| s.unit == "m/s")).collect()
    }

    /// The DAE unknown of body `c`'s position along the track (its first state in metres), if it
    /// has one.
    pub fn position_unknown(&self, c: usize) -> Option<usize> {
        let k = self.components.declaration(c).states.iter().position(|s| s.unit == "m")?;
        Some(self.components.layout(c).state_offset + k)
    }

    /// The DAE unknowns of component `c`'s states.
    pub fn state_unknowns(&self, c: usize) -> std::ops::Range<usize> {
        let first = self.components.layout(c).state_offset;
        first..first + self.components.declaration(c).n_states(self.components.get(c).repeats())
    }

    fn port_role(&self, c: usize, p: usize) -> PortRole {
        let kind = self.components.declaration(c);
        match kind.ports.get(p) {
            Some(port) => port.role,
            None => kind.repeated_ports[(p - kind.ports.len()) % kind.repeated_ports.len()].role,
        }
    }

    fn port_nets(&self, c: usize) -> impl Iterator<Item = usize> + '_ {
        self.components.slots(c).port_net.iter().map(|&n| n as usize)
    }

    /// The evaluation plan of the rows of `bodies` (body components, `System::bodies`).
    pub fn window(&self, bodies: &[usize]) -> Window {
        let n_comps = self.components.len();
        let mut kept = vec![false; n_comps];
        for &b in bodies {
            kept[b] = true;
            for net in self.port_nets(b) {
                for &(c, p) in self.nets.get(net).members() {
                    if self.port_role(c, p) == PortRole::Flow {
                        kept[c] = true;
                    }
                }
            }
        }
        let kept_list: Vec<usize> = (0..n_comps).filter(|&c| kept[c]).collect();
        let mut net_read = vec![false; self.nets.len()];
        for &c in &kept_list {
            self.port_nets(c).for_each(|n| net_read[n] = true);
        }
        // The coupler blocks whose nodes the kept components sit on, and every net their own
        // components read (a coupler's far gear reads the neighbouring body's flange).
        let blocks: Vec<usize> = self
            .algebraic
            .blocks_in_f()
            .iter()
            .copied()
            .filter(|&b| self.algebraic.blocks()[b].unknowns().iter().any(|&k| net_read[self.algebraic.net(k)]))
            .collect();
        for &b in &blocks {
            let block = &self.algebraic.blocks()[b];
            let comps = block.potential_comps().iter().chain(block.residual_comps()).chain(block.flow_comps());
            for &c in comps {
                self.port_nets(c).for_each(|n| net_read[n] = true);
            }
        }
        // The owners of the nets read, from the nets (a scan of every owner's ports cost the
        // train's size for each small window).
        let mut owns_a_read = vec![false; n_comps];
        for n in (0..self.nets.len()).filter(|&n| net_read[n]) {
            if let Some((o, _)) = self.nets.get(n).owner() {
                owns_a_read[o] = true;
            }
        }
        let mut flow_nets: Vec<usize> = kept_list.iter().flat_map(|&c| self.port_nets(c)).collect();
        flow_nets.sort_unstable();
        flow_nets.dedup();
        let algebraic_nets: Vec<(usize, usize)> = (0..self.algebraic.len())
            .filter(|&k| net_read[self.algebraic.net(k)])
            .map(|k| (k, self.algebraic.net(k)))
            .collect();
        let n_y = self.n_states();
        let mut algebraic_read = vec![false; self.algebraic.len()];
        algebraic_nets.iter().for_each(|&(k, _)| algebraic_read[k] = true);
        let dae_reads = (self.algebraic.dae_z().iter().enumerate())
            .filter(|(_, &z)| algebraic_read[z])
            .map(|(j, &z)| (n_y + j, z))
            .collect();
        let filter = |list: &[usize]| list.iter().copied().filter(|&c| kept[c]).collect::<Vec<usize>>();
        let mut unknowns: Vec<usize> = bodies.iter().flat_map(|&b| self.state_unknowns(b)).collect();
        unknowns.sort_unstable();
        let owners: Vec<usize> = self.phases.owners.iter().copied().filter(|&c| owns_a_read[c]).collect();
        let (residual_comps, flow_comps, derivative_comps) =
            (filter(&self.phases.residuals), filter(&self.phases.flows), filter(&self.phases.derivatives));
        let block_comps = blocks.iter().flat_map(|&b| {
            let block = &self.algebraic.blocks()[b];
            block.potential_comps().iter().chain(block.residual_comps()).chain(block.flow_comps()).copied()
        });
        let mut discrete: Vec<usize> =
            (owners.iter().chain(&residual_comps).chain(&flow_comps).chain(&derivative_comps))
                .copied()
                .chain(block_comps)
                .flat_map(|c| self.discrete.of_component(c))
                .collect();
        discrete.sort_unstable();
        discrete.dedup();
        Window {
            bodies: bodies.to_vec(),
            unknowns,
            owners,
            blocks,
            residual_comps,
            flow_comps,
            derivative_comps,
            flow_nets,
            algebraic_nets,
            dae_reads,
            discrete,
        }
    }

    /// The window's rows of the DAE residual at x (`out[k]` for `w.unknowns()[k]`), evaluating its
    /// components alone. The coupler blocks are warm-started from the workspace as in a whole
    /// evaluation.
    pub fn window_residual(
        &self,
        ws: &mut Workspace,
        t: f64,
        x: &[f64],
        d: &[f64],
        w: &Window,
        out: &mut [f64],
    ) -> Result<(), EvalError> {
        ws.window_body_evaluations += w.bodies().len() as u64;
        let y = &x[..self.n_states()];
        for &(i, zk) in &w.dae_reads {
            ws.z[zk] = x[i];
        }
        for &(k, net) in &w.algebraic_nets {
            ws.pot[net] = ws.z[k];
        }
        let mut dy = std::mem::take(&mut ws.dydt_scratch);
        {
            let Workspace { pot, net_flow, res, .. } = ws;
            let mut ctx = Ctx { t, y, d, pot, net_flow, res, dydt: &mut [] };
            self.run_phase(&mut ctx, &w.owners, |c, io| c.potentials(io));
        }
        for &b in &w.blocks {
            if let Err(e) = self.solve_block(ws, b, t, y, d) {
                ws.block_inverse_valid[b] = false;
                ws.dydt_scratch = dy;
                return Err(e);
            }
        }
        {
            let Workspace { pot, net_flow, res, .. } = ws;
            for &net in &w.flow_nets {
                net_flow[net] = 0.0;
            }
            let mut ctx = Ctx { t, y, d, pot, net_flow, res, dydt: &mut dy };
            self.run_phase(&mut ctx, &w.residual_comps, |c, io| c.residuals(io));
            self.run_phase(&mut ctx, &w.flow_comps, |c, io| c.flows(io));
            self.run_phase(&mut ctx, &w.derivative_comps, |c, io| c.derivatives(io));
        }
        for (o, &i) in out.iter_mut().zip(&w.unknowns) {
            *o = dy[i];
        }
        ws.dydt_scratch = dy;
        if let Some(k) = out.iter().position(|v| !v.is_finite()) {
            return Err(EvalError::NotFinite(self.unknown_name(w.unknowns[k])));
        }
        Ok(())
    }
}
