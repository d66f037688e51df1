//! The compiler: a flat model (primitive instances and connections) into one [`System`].
//!
//! 1. Build each instance's component and a petgraph graph of instances joined by connections.
//! 2. Union-find over connected ports gives the nets: one potential per net (alias elimination
//!    while building, as Modelica and ModelingToolkit do). Validation: unknown or dangling ports,
//!    a pneumatic port joined to a mechanical one, two components owning one net, a signal input
//!    with no source.
//! 3. Nets without an owner become algebraic unknowns; a pneumatic one gets a flow-balance row.
//!    A maximum matching of algebraic rows to unknowns (petgraph) proves the system structurally
//!    regular, or names the unmatched unknown or row with its YAML location.
//! 4. The Jacobian pattern of the state derivatives is derived from the components' declared
//!    dependencies through the algebraic unknowns, then coloured for finite differences.

use crate::components::{Component, In, Layout, Out, PortKind, PortRole};
use crate::error::{Error, Result};
use crate::model::{FlatModel, Instance};
use crate::system::{AlgebraicBlock, Net, System};
use petgraph::graph::UnGraph;
use petgraph::unionfind::UnionFind;
use std::collections::{BTreeSet, HashMap};

fn all_deps(c: &dyn Component) -> Vec<(Out, In)> {
    if let Some(s) = c.sparsity() {
        return s;
    }
    let ports = c.ports();
    let mut outs = Vec::new();
    let mut ins = Vec::new();
    for k in 0..c.states().len() {
        outs.push(Out::Deriv(k));
        ins.push(In::State(k));
    }
    for r in 0..c.n_residuals() {
        outs.push(Out::Residual(r));
    }
    for (p, spec) in ports.iter().enumerate() {
        match spec.role {
            PortRole::Owner => {
                outs.push(Out::Potential(p));
                ins.push(In::Inflow(p));
            }
            PortRole::Flow => {
                outs.push(Out::Flow(p));
                ins.push(In::Port(p));
            }
            PortRole::Sense => ins.push(In::Port(p)),
        }
    }
    let mut v = Vec::new();
    for &o in &outs {
        for &i in &ins {
            // An owned potential is computed from states and read ports, never from inflows.
            if matches!(o, Out::Potential(_)) && matches!(i, In::Inflow(_)) {
                continue;
            }
            v.push((o, i));
        }
    }
    v
}

#[derive(Default, Clone)]
struct Deps {
    y: BTreeSet<usize>,
    z: BTreeSet<usize>,
}

impl Deps {
    fn extend(&mut self, o: &Deps) {
        self.y.extend(o.y.iter().copied());
        self.z.extend(o.z.iter().copied());
    }
}

pub fn compile(model: &FlatModel) -> Result<System> {
    // 1. Components and their ports.
    let mut comps: Vec<Box<dyn Component>> = Vec::new();
    for inst in &model.instances {
        let c = (inst.kind.build)(&inst.params).map_err(|e| inst.origin.error(format!("`{}`: {e}", inst.name)))?;
        comps.push(c);
    }
    let n_inst = comps.len();
    let mut port_base = Vec::with_capacity(n_inst);
    let mut n_ports = 0;
    for c in &comps {
        port_base.push(n_ports);
        n_ports += c.ports().len();
    }
    let port_of = |inst: &Instance, ci: usize, name: &str, origin: &crate::model::library::Origin| -> Result<usize> {
        let ports = comps[ci].ports();
        ports.iter().position(|p| p.name == name).ok_or_else(|| {
            origin.error(format!(
                "`{}` (kind `{}`) has no port `{name}`{} (ports: {})",
                inst.name,
                inst.kind.name,
                crate::model::library::suggest(name, ports.iter().map(|p| p.name.as_str())),
                ports.iter().map(|p| p.name.as_str()).collect::<Vec<_>>().join(", ")
            ))
        })
    };

    // 2. Union-find over ports; a graph of instances.
    let mut uf = UnionFind::<usize>::new(n_ports);
    let mut graph = UnGraph::<usize, ()>::new_undirected();
    let nodes: Vec<_> = (0..n_inst).map(|i| graph.add_node(i)).collect();
    let mut connected = vec![false; n_ports];
    let mut seen_pairs = std::collections::HashSet::new();
    for conn in &model.connections {
        let mut first: Option<(usize, usize)> = None;
        let mut in_this = BTreeSet::new();
        for pr in &conn.ports {
            let inst = &model.instances[pr.instance];
            let local = port_of(inst, pr.instance, &pr.port, &pr.origin)?;
            let gp = port_base[pr.instance] + local;
            if !in_this.insert(gp) {
                return Err(pr
                    .origin
                    .error(format!("port `{}.{}` appears twice in one connection", inst.name, pr.port)));
            }
            connected[gp] = true;
            if let Some((fi, fgp)) = first {
                let (ka, kb) = (comps[fi].ports()[fgp - port_base[fi]].kind, comps[pr.instance].ports()[local].kind);
                if ka != kb {
                    return Err(pr.origin.error(format!(
                        "cannot connect {} port `{}.{}` to {} port `{}.{}`",
                        kb.name(),
                        inst.name,
                        pr.port,
                        ka.name(),
                        model.instances[fi].name,
                        comps[fi].ports()[fgp - port_base[fi]].name
                    )));
                }
                let key = (fgp.min(gp), fgp.max(gp));
                if !seen_pairs.insert(key) {
                    return Err(pr.origin.error(format!("connection to `{}.{}` is made twice", inst.name, pr.port)));
                }
                uf.union(fgp, gp);
                graph.update_edge(nodes[fi], nodes[pr.instance], ());
            } else {
                first = Some((pr.instance, gp));
            }
        }
    }
    for (ci, c) in comps.iter().enumerate() {
        for (p, spec) in c.ports().iter().enumerate() {
            // An output nobody reads, or a body with nothing coupled to it (its net carries no
            // force), may stay unconnected; every other port must be connected.
            let unread_output =
                spec.role == PortRole::Owner && matches!(spec.kind, PortKind::Signal | PortKind::Mechanical);
            if !connected[port_base[ci] + p] && !unread_output {
                let inst = &model.instances[ci];
                return Err(inst.origin.error(format!(
                    "port `{}` of `{}` (kind `{}`, {} {:?}) is not connected (a dangling port)",
                    spec.name,
                    inst.name,
                    inst.kind.name,
                    spec.kind.name(),
                    spec.role
                )));
            }
        }
    }

    // Nets.
    let mut net_of_root: HashMap<usize, usize> = HashMap::new();
    let mut nets: Vec<Net> = Vec::new();
    let mut layouts: Vec<Layout> = vec![Layout::default(); n_inst];
    for (ci, c) in comps.iter().enumerate() {
        for (p, spec) in c.ports().iter().enumerate() {
            let root = uf.find(port_base[ci] + p);
            let net = *net_of_root.entry(root).or_insert_with(|| {
                nets.push(Net {
                    kind: spec.kind,
                    owner: None,
                    unknown: None,
                    members: Vec::new(),
                    name: String::new(),
                });
                nets.len() - 1
            });
            layouts[ci].port_net.push(net);
            nets[net].members.push((ci, p));
            if spec.role == PortRole::Owner {
                if let Some((oc, op)) = nets[net].owner {
                    return Err(model.instances[ci].origin.error(format!(
                        "`{}.{}` and `{}.{}` both define the pressure of one net: merge the volumes into one component or put an orifice between them",
                        model.instances[oc].name,
                        comps[oc].ports()[op].name,
                        model.instances[ci].name,
                        spec.name
                    )));
                }
                nets[net].owner = Some((ci, p));
            }
        }
    }
    for net in nets.iter_mut() {
        let (c, p) = net.owner.unwrap_or(net.members[0]);
        net.name = format!("{}.{}", model.instances[c].name, comps[c].ports()[p].name);
    }

    // 3. Layout of states, residual rows, discrete states, zero crossings, outputs.
    let mut sys = System::empty(model.name.clone());
    for (ci, c) in comps.iter().enumerate() {
        let lay = &mut layouts[ci];
        lay.state_offset = sys.y0.len();
        for s in c.states() {
            sys.state_names.push(format!("{}.{}", model.instances[ci].name, s.name));
            sys.y0.push(s.init);
            sys.y_scale.push(s.scale.abs().max(1e-30));
        }
        lay.residual_offset = sys.n_comp_res;
        sys.n_comp_res += c.n_residuals();
        lay.discrete_offset = sys.d0.len();
        for d in c.discrete_states() {
            sys.discrete_names.push(format!("{}.{}", model.instances[ci].name, d.name));
            sys.d0.push(d.init);
        }
        lay.zero_crossing_offset = sys.n_zc;
        sys.n_zc += c.n_zero_crossings();
        sys.output_offset.push(sys.output_names.len());
        for o in c.outputs() {
            sys.output_names.push(format!("{}.{}", model.instances[ci].name, o.name));
            sys.output_units.push(o.unit);
        }
    }
    let n_y = sys.y0.len();
    for (k, net) in nets.iter_mut().enumerate() {
        if net.owner.is_none() {
            match net.kind {
                PortKind::Signal => {
                    let (c, p) = net.members[0];
                    return Err(model.instances[c].origin.error(format!(
                        "signal `{}.{}` has no source: connect it to a signal output",
                        model.instances[c].name,
                        comps[c].ports()[p].name
                    )));
                }
                PortKind::Pneumatic => {
                    net.unknown = Some(sys.z_net.len());
                    sys.z_net.push(k);
                    sys.z_scale.push(1e5);
                    sys.z_tolerance.push(1e5 * crate::system::ALGEBRAIC_TOLERANCE);
                    sys.z0.push(crate::physics::ATMOSPHERE_PA);
                    sys.junctions.push(k);
                }
                PortKind::Mechanical => {
                    net.unknown = Some(sys.z_net.len());
                    sys.z_net.push(k);
                    sys.z_scale.push(1e-3);
                    sys.z0.push(0.0);
                    // A node between force elements (a coupler's knuckle between two draft
                    // gears) is closed by its force balance, as a pneumatic junction by its
                    // flow balance; a stroke read by `Sense` ports only is closed by the
                    // component that declares a residual for it (a valve piston).
                    if net.members.iter().any(|&(c, p)| comps[c].ports()[p].role == PortRole::Flow) {
                        sys.junctions.push(k);
                        // A nanometre. Positions of a kilometre carry a force round-off of
                        // k x ulp, about 1e-4 N on the stiffest element (6.5e8 N/m); on a draft
                        // gear in its slack (1e5 N/m) that alone is a 1e-9 m Newton step. The
                        // balance is then good to under a newton.
                        sys.z_tolerance.push(1e-9);
                    } else {
                        sys.z_tolerance.push(1e-3 * crate::system::ALGEBRAIC_TOLERANCE);
                    }
                }
            }
        }
    }
    let n_z = sys.z_net.len();
    let n_rows = sys.n_comp_res + sys.junctions.len();

    // 4. Structural dependencies.
    let deps: Vec<Vec<(Out, In)>> = comps.iter().map(|c| all_deps(c.as_ref())).collect();
    // Owned potentials: depend on the owner's states and on unknown nets it reads.
    let mut pot_deps: Vec<Deps> = vec![Deps::default(); nets.len()];
    for (k, net) in nets.iter().enumerate() {
        if let Some(z) = net.unknown {
            pot_deps[k].z.insert(z);
        }
    }
    for (k, net) in nets.iter().enumerate() {
        let Some((oc, op)) = net.owner else { continue };
        let mut d = Deps::default();
        for &(o, i) in &deps[oc] {
            if o != Out::Potential(op) {
                continue;
            }
            match i {
                In::State(s) => {
                    d.y.insert(layouts[oc].state_offset + s);
                }
                In::Port(p) => {
                    let n2 = layouts[oc].port_net[p];
                    if nets[n2].owner.is_some() && n2 != k {
                        return Err(model.instances[oc].origin.error(format!(
                            "`{}` computes a pressure from port `{}`, whose net has an owner: owners may read only their states and algebraic nets",
                            model.instances[oc].name,
                            comps[oc].ports()[p].name
                        )));
                    }
                    if let Some(z) = nets[n2].unknown {
                        d.z.insert(z);
                    }
                }
                In::Inflow(_) => {}
            }
        }
        pot_deps[k] = d;
    }
    let flow_deps = |ci: usize, port: usize| -> Deps {
        let mut d = Deps::default();
        for &(o, i) in &deps[ci] {
            if o == Out::Flow(port) {
                in_deps(&mut d, ci, i, &layouts, &pot_deps, &nets, &deps, true);
            }
        }
        d
    };
    fn in_deps(
        d: &mut Deps,
        ci: usize,
        i: In,
        layouts: &[Layout],
        pot: &[Deps],
        nets: &[Net],
        deps: &[Vec<(Out, In)>],
        shallow: bool,
    ) {
        match i {
            In::State(s) => {
                d.y.insert(layouts[ci].state_offset + s);
            }
            In::Port(p) => d.extend(&pot[layouts[ci].port_net[p]]),
            In::Inflow(p) => {
                if shallow {
                    return;
                }
                let net = layouts[ci].port_net[p];
                for &(c2, p2) in &nets[net].members {
                    if c2 == ci && p2 == p {
                        continue;
                    }
                    for &(o, i2) in &deps[c2] {
                        if o == Out::Flow(p2) {
                            in_deps(d, c2, i2, layouts, pot, nets, deps, true);
                        }
                    }
                }
            }
        }
    }
    // Rows: component residuals then junction balances.
    let mut row_deps: Vec<Deps> = vec![Deps::default(); n_rows];
    let mut row_origin: Vec<String> = vec![String::new(); n_rows];
    for (ci, c) in comps.iter().enumerate() {
        for r in 0..c.n_residuals() {
            let row = layouts[ci].residual_offset + r;
            row_origin[row] =
                format!("residual {r} of `{}` (kind `{}`)", model.instances[ci].name, model.instances[ci].kind.name);
            for &(o, i) in &deps[ci] {
                if o == Out::Residual(r) {
                    in_deps(&mut row_deps[row], ci, i, &layouts, &pot_deps, &nets, &deps, false);
                }
            }
        }
    }
    for (j, &net) in sys.junctions.iter().enumerate() {
        let row = sys.n_comp_res + j;
        row_origin[row] = if nets[net].kind == PortKind::Mechanical {
            format!("force balance of the node at `{}`", nets[net].name)
        } else {
            format!("flow balance of the junction at `{}`", nets[net].name)
        };
        for &(c2, p2) in &nets[net].members {
            let d = flow_deps(c2, p2);
            row_deps[row].extend(&d);
        }
    }

    // Maximum matching of rows to unknowns.
    let mut bg = UnGraph::<(), ()>::new_undirected();
    let row_nodes: Vec<_> = (0..n_rows).map(|_| bg.add_node(())).collect();
    let z_nodes: Vec<_> = (0..n_z).map(|_| bg.add_node(())).collect();
    for (r, d) in row_deps.iter().enumerate() {
        for &z in &d.z {
            bg.add_edge(row_nodes[r], z_nodes[z], ());
        }
    }
    let matching = petgraph::algo::maximum_matching(&bg);
    let mut row_of_z = vec![usize::MAX; n_z];
    for z in 0..n_z {
        match matching.mate(z_nodes[z]) {
            Some(rn) => row_of_z[z] = rn.index(),
            None => {
                let net = &nets[sys.z_net[z]];
                let (c, _) = net.members[0];
                return Err(model.instances[c].origin.error(format!(
                    "structurally singular: the {} at `{}` has no equation to determine it (no component closes this net)",
                    if net.kind == PortKind::Mechanical { "position" } else { "pressure" },
                    net.name
                )));
            }
        }
    }
    for r in 0..n_rows {
        if matching.mate(row_nodes[r]).is_none() {
            return Err(Error::Input {
                loc: crate::error::Location {
                    file: model.source.as_ref().map(|s| s.path.clone()).unwrap_or_default(),
                    ..Default::default()
                },
                msg: format!(
                    "structurally singular: {} determines no unknown (an over-determined sub-system)",
                    row_origin[r]
                ),
            });
        }
    }
    sys.row_of_z = row_of_z;

    // Blocks of unknowns in topological order, each with the components that evaluate its rows.
    let z_blocks = blocks(&sys, &row_deps);
    sys.algebraic_blocks = block_evaluation_sets(&sys, &z_blocks, &comps, &layouts, &nets, &pot_deps);
    // Which unknowns the stepper solves with the states (the DAE's), and which stay solved inside
    // every evaluation: the force balances of coupler nodes. Their elements are piecewise linear
    // with stiffness jumping 6500-fold at a slack edge; solved exactly inside f, the stepper sees
    // the smooth series force, while in the stage Newton a Jacobian from the other side of an
    // edge stalls the iteration (measured: ten times the Newton failures on the 75-car train).
    let mut z_in_f = vec![false; n_z];
    for (b, block) in z_blocks.iter().enumerate() {
        let nested = block.iter().any(|&z| {
            let net = sys.z_net[z];
            nets[net].kind == PortKind::Mechanical && sys.junctions.contains(&net)
        });
        sys.algebraic_blocks[b].solved_in_f = nested;
        for &z in block {
            z_in_f[z] = nested;
        }
    }
    sys.dae_z = (0..n_z).filter(|&z| !z_in_f[z]).collect();
    let mut dae_col_of_z = vec![usize::MAX; n_z];
    for (k, &z) in sys.dae_z.iter().enumerate() {
        dae_col_of_z[z] = n_y + k;
    }
    // Each unknown's dependences, closed through the unknowns it reads, one block after the
    // other in topological order: on the states alone (the ODE, every unknown solved inside f),
    // and on the DAE's unknowns (only the unknowns solved inside f closed).
    let mut z_ydeps: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); n_z];
    let mut z_dae_deps: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); n_z];
    for block in &z_blocks {
        let (mut ode, mut dae) = (BTreeSet::new(), BTreeSet::new());
        for &z in block {
            let d = &row_deps[sys.row_of_z[z]];
            ode.extend(d.y.iter().copied());
            dae.extend(d.y.iter().copied());
            for &z2 in d.z.iter().filter(|z2| !block.contains(z2)) {
                ode.extend(z_ydeps[z2].iter().copied());
                if z_in_f[z2] {
                    dae.extend(z_dae_deps[z2].iter().copied());
                } else {
                    dae.insert(dae_col_of_z[z2]);
                }
            }
            if !z_in_f[z] {
                dae.extend(d.z.iter().filter(|z2| !z_in_f[**z2]).map(|&z2| dae_col_of_z[z2]));
            }
        }
        for &z in block {
            z_ydeps[z] = ode.clone();
            z_dae_deps[z] = dae.clone();
        }
    }
    // The DAE columns an input set (states and unknowns) enters.
    let dae_columns = |d: &Deps| -> BTreeSet<usize> {
        let mut c: BTreeSet<usize> = d.y.clone();
        for &z in &d.z {
            if z_in_f[z] {
                c.extend(z_dae_deps[z].iter().copied());
            } else {
                c.insert(dae_col_of_z[z]);
            }
        }
        c
    };

    // State-derivative pattern: of the ODE f(y) with every unknown solved inside (`cols`), and
    // of the DAE in x = (y, z_dae) (`dae_cols`; row n_y + k is the residual matched to the k-th
    // DAE unknown).
    let n_x = n_y + sys.dae_z.len();
    let mut cols: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); n_y];
    let mut dae_cols: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); n_x];
    for (ci, c) in comps.iter().enumerate() {
        for k in 0..c.states().len() {
            let row = layouts[ci].state_offset + k;
            let mut d = Deps::default();
            for &(o, i) in &deps[ci] {
                if o == Out::Deriv(k) {
                    in_deps(&mut d, ci, i, &layouts, &pot_deps, &nets, &deps, false);
                }
            }
            let mut ys = d.y.clone();
            for z in &d.z {
                ys.extend(z_ydeps[*z].iter().copied());
            }
            ys.insert(row);
            for j in ys {
                cols[j].insert(row);
            }
            for j in dae_columns(&d) {
                dae_cols[j].insert(row);
            }
            dae_cols[row].insert(row);
        }
    }
    for (k, &z) in sys.dae_z.iter().enumerate() {
        for j in dae_columns(&row_deps[sys.row_of_z[z]]) {
            dae_cols[j].insert(n_y + k);
        }
        dae_cols[n_y + k].insert(n_y + k);
    }
    // Mass matrix.
    for (ci, c) in comps.iter().enumerate() {
        let off = layouts[ci].state_offset;
        match c.mass_matrix() {
            Some(entries) => {
                sys.mass_identity = false;
                for (r, cc, v) in entries {
                    sys.mass.push((off + r, off + cc, v));
                    cols[off + cc].insert(off + r);
                    dae_cols[off + cc].insert(off + r);
                }
            }
            None => {
                for k in 0..c.states().len() {
                    sys.mass.push((off + k, off + k, 1.0));
                }
            }
        }
    }
    let jac_cols: Vec<Vec<usize>> = cols.into_iter().map(|s| s.into_iter().collect()).collect();
    sys.colours = colour(&jac_cols, n_y);
    sys.jac_cols = jac_cols;
    let dae_cols: Vec<Vec<usize>> = dae_cols.into_iter().map(|s| s.into_iter().collect()).collect();
    sys.dae_colours = colour(&dae_cols, n_x);
    sys.dae_cols = dae_cols;
    sys.n_components_graph = petgraph::algo::connected_components(&graph);
    sys.instance_names = model.instances.iter().map(|i| i.name.clone()).collect();
    sys.instance_kinds = model.instances.iter().map(|i| i.kind.name).collect();
    sys.comps = comps;
    sys.layouts = layouts;
    sys.nets = nets;
    sys.finish();
    Ok(sys)
}

/// Greedy colouring of columns so that no row has two columns of one colour.
fn colour(cols: &[Vec<usize>], n_rows_hint: usize) -> Vec<Vec<usize>> {
    let n_rows = cols.iter().flat_map(|c| c.iter()).copied().max().map(|m| m + 1).unwrap_or(0).max(n_rows_hint);
    let mut row_colours: Vec<Vec<usize>> = vec![Vec::new(); n_rows];
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (j, rows) in cols.iter().enumerate() {
        let mut forbidden: BTreeSet<usize> = BTreeSet::new();
        for &r in rows {
            forbidden.extend(row_colours[r].iter().copied());
        }
        let c = (0..).find(|c| !forbidden.contains(c)).unwrap();
        if c == groups.len() {
            groups.push(Vec::new());
        }
        groups[c].push(j);
        for &r in rows {
            row_colours[r].push(c);
        }
    }
    groups
}

/// For each block, the components its rows need, so that Newton-Raphson on one block evaluates
/// only them: the owners whose potential reads one of its unknowns (a chamber whose volume
/// follows a piston's stroke), the components whose residuals are its rows, and the flow
/// components on its junctions.
fn block_evaluation_sets(
    sys: &System,
    z_blocks: &[Vec<usize>],
    comps: &[Box<dyn Component>],
    layouts: &[Layout],
    nets: &[Net],
    pot_deps: &[Deps],
) -> Vec<AlgebraicBlock> {
    let mut block_of_z = vec![0; sys.z_net.len()];
    for (b, block) in z_blocks.iter().enumerate() {
        for &z in block {
            block_of_z[z] = b;
        }
    }
    let mut comp_of_row = vec![usize::MAX; sys.n_comp_res];
    for (ci, c) in comps.iter().enumerate() {
        for r in 0..c.n_residuals() {
            comp_of_row[layouts[ci].residual_offset + r] = ci;
        }
    }
    let mut potential_comps: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); z_blocks.len()];
    for (k, net) in nets.iter().enumerate() {
        if let Some((owner, _)) = net.owner {
            for &z in &pot_deps[k].z {
                potential_comps[block_of_z[z]].insert(owner);
            }
        }
    }
    z_blocks
        .iter()
        .zip(potential_comps)
        .map(|(block, potential_comps)| {
            let rows: Vec<usize> = block.iter().map(|&z| sys.row_of_z[z]).collect();
            let mut residual_comps = BTreeSet::new();
            let mut flow_comps = BTreeSet::new();
            let mut junction_nets = Vec::new();
            for &row in &rows {
                if row < sys.n_comp_res {
                    residual_comps.insert(comp_of_row[row]);
                } else {
                    let net = sys.junctions[row - sys.n_comp_res];
                    junction_nets.push(net);
                    for &(c, p) in &nets[net].members {
                        if comps[c].ports()[p].role == PortRole::Flow {
                            flow_comps.insert(c);
                        }
                    }
                }
            }
            // A node between force elements follows the bodies it joins: their positions are
            // the anchors of its warm start.
            let mut anchor_nets = BTreeSet::new();
            for &c in &flow_comps {
                for (p, spec) in comps[c].ports().iter().enumerate() {
                    let net = layouts[c].port_net[p];
                    if spec.kind == PortKind::Mechanical && nets[net].owner.is_some() {
                        anchor_nets.insert(net);
                    }
                }
            }
            let mechanical = block.iter().all(|&z| nets[sys.z_net[z]].kind == PortKind::Mechanical);
            AlgebraicBlock {
                anchor_nets: if mechanical { anchor_nets.into_iter().collect() } else { Vec::new() },
                unknowns: block.clone(),
                rows,
                potential_comps: potential_comps.into_iter().collect(),
                residual_comps: residual_comps.into_iter().collect(),
                flow_comps: flow_comps.into_iter().collect(),
                junction_nets,
                solved_in_f: true,
            }
        })
        .collect()
}

/// Strongly connected blocks of the algebraic unknowns (BLT), each solved as one dense system.
fn blocks(sys: &System, row_deps: &[Deps]) -> Vec<Vec<usize>> {
    let n_z = sys.z_net.len();
    let mut g = petgraph::graph::DiGraph::<usize, ()>::new();
    let nodes: Vec<_> = (0..n_z).map(|z| g.add_node(z)).collect();
    for z in 0..n_z {
        for &z2 in &row_deps[sys.row_of_z[z]].z {
            if z2 != z {
                g.add_edge(nodes[z2], nodes[z], ());
            }
        }
    }
    let mut scc = petgraph::algo::tarjan_scc(&g);
    scc.reverse(); // topological order: a block after the blocks it reads
    scc.into_iter().map(|b| b.into_iter().map(|n| g[n]).collect()).collect()
}
