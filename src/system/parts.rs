//! The parts of a compiled [`System`](super::System), each read-only after compilation: the
//! compiler constructs them (`pub(crate)` constructors), everyone else reads them through
//! methods. Scratch memory is elsewhere ([`Workspace`](super::Workspace)).

use crate::components::{Component, DiscreteDecl, Kind, Layout, PortKind, PortRole, Slots};
use std::ops::Range;

/// The component instances, in instance order: each one's component, instance name, kind and
/// layout (its offsets into the system's vectors and the net of each port).
pub struct Components {
    comps: Vec<Box<dyn Component>>,
    names: Vec<String>,
    kinds: Vec<&'static Kind>,
    layouts: Vec<Layout>,
    /// What an evaluation reads of the layouts, compact (`Slots`): per instance its state,
    /// residual and discrete offsets and the range of its ports in `port_nets`.
    slots: Vec<[u32; 5]>,
    port_nets: Vec<u32>,
}

impl Components {
    pub(crate) fn new(
        comps: Vec<Box<dyn Component>>,
        names: Vec<String>,
        kinds: Vec<&'static Kind>,
        layouts: Vec<Layout>,
    ) -> Self {
        assert!(names.len() == comps.len() && kinds.len() == comps.len() && layouts.len() == comps.len());
        let narrow = |v: usize| u32::try_from(v).expect("offsets fit in 32 bits (limits.rs bounds the model)");
        let mut port_nets = Vec::with_capacity(layouts.iter().map(|l| l.port_net.len()).sum());
        let slots = layouts
            .iter()
            .map(|l| {
                let first = port_nets.len();
                port_nets.extend(l.port_net.iter().map(|&n| narrow(n)));
                let at = [l.state_offset, l.residual_offset, l.discrete_offset, first, port_nets.len()];
                at.map(narrow)
            })
            .collect();
        Components { comps, names, kinds, layouts, slots, port_nets }
    }
    pub fn len(&self) -> usize {
        self.comps.len()
    }
    pub fn is_empty(&self) -> bool {
        self.comps.is_empty()
    }
    /// The component of instance `c`.
    pub fn get(&self, c: usize) -> &dyn Component {
        self.comps[c].as_ref()
    }
    /// The instance name (dotted, `car[3].brake.cylinder`).
    pub fn name(&self, c: usize) -> &str {
        &self.names[c]
    }
    pub fn names(&self) -> &[String] {
        &self.names
    }
    /// The primitive kind's name (`reservoir`).
    pub fn kind(&self, c: usize) -> &'static str {
        self.kinds[c].name
    }
    /// The primitive kind's declaration (ports, parameters, states, outputs).
    pub fn declaration(&self, c: usize) -> &'static Kind {
        self.kinds[c]
    }
    pub fn layout(&self, c: usize) -> &Layout {
        &self.layouts[c]
    }
    /// Instance `c`'s slots, as its evaluation reads them.
    #[inline]
    pub fn slots(&self, c: usize) -> Slots<'_> {
        let [state_offset, residual_offset, discrete_offset, first, end] = self.slots[c];
        Slots {
            state_offset,
            residual_offset,
            discrete_offset,
            port_net: &self.port_nets[first as usize..end as usize],
        }
    }
    /// The instance named `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

/// A net: connected ports sharing one potential.
pub struct Net {
    pub(crate) kind: PortKind,
    /// The port (component, local port) that computes the potential, if any.
    pub(crate) owner: Option<(usize, usize)>,
    /// The algebraic unknown of a net without an owner.
    pub(crate) unknown: Option<usize>,
    pub(crate) members: Vec<(usize, usize)>,
    pub(crate) name: String,
}

impl Net {
    pub fn kind(&self) -> PortKind {
        self.kind
    }
    /// The port (component, local port) that computes the potential, if any.
    pub fn owner(&self) -> Option<(usize, usize)> {
        self.owner
    }
    /// The algebraic unknown of a net without an owner.
    pub fn unknown(&self) -> Option<usize> {
        self.unknown
    }
    /// The ports (component, local port) on the net.
    pub fn members(&self) -> &[(usize, usize)] {
        &self.members
    }
    /// The owner's port name, else the first member's (`tank_a.port`).
    pub fn name(&self) -> &str {
        &self.name
    }
}

/// The nets, and how many connected sub-systems they form.
pub struct Nets {
    nets: Vec<Net>,
    n_subsystems: usize,
}

impl Nets {
    pub(crate) fn new(nets: Vec<Net>, n_subsystems: usize) -> Self {
        Nets { nets, n_subsystems }
    }
    pub fn len(&self) -> usize {
        self.nets.len()
    }
    pub fn is_empty(&self) -> bool {
        self.nets.is_empty()
    }
    pub fn get(&self, k: usize) -> &Net {
        &self.nets[k]
    }
    pub fn name(&self, k: usize) -> &str {
        &self.nets[k].name
    }
    pub fn iter(&self) -> std::slice::Iter<'_, Net> {
        self.nets.iter()
    }
    /// Connected sub-systems: instances joined by connections.
    pub fn n_subsystems(&self) -> usize {
        self.n_subsystems
    }
}

/// The continuous state space y: per state its initial value, its nominal magnitude (the
/// scale of tolerances and finite-difference steps) and its name.
pub struct States {
    initial: Vec<f64>,
    scales: Vec<f64>,
    names: Vec<String>,
}

impl States {
    pub(crate) fn new(initial: Vec<f64>, scales: Vec<f64>, names: Vec<String>) -> Self {
        assert!(scales.len() == initial.len() && names.len() == initial.len());
        States { initial, scales, names }
    }
    pub fn len(&self) -> usize {
        self.initial.len()
    }
    pub fn is_empty(&self) -> bool {
        self.initial.is_empty()
    }
    /// y0.
    pub fn initial(&self) -> &[f64] {
        &self.initial
    }
    pub fn scale(&self, i: usize) -> f64 {
        self.scales[i]
    }
    pub fn scales(&self) -> &[f64] {
        &self.scales
    }
    pub fn name(&self, i: usize) -> &str {
        &self.names[i]
    }
    pub fn names(&self) -> &[String] {
        &self.names
    }
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

/// The discrete part: the discrete states d (initial values, names, each component's range)
/// and how many zero-crossing functions the components declare.
pub struct Discrete {
    initial: Vec<f64>,
    names: Vec<String>,
    decls: Vec<&'static DiscreteDecl>,
    /// Per component: the index of its first discrete state.
    offsets: Vec<usize>,
    n_zero_crossings: usize,
}

impl Discrete {
    pub(crate) fn new(
        initial: Vec<f64>,
        names: Vec<String>,
        decls: Vec<&'static DiscreteDecl>,
        offsets: Vec<usize>,
        n_zero_crossings: usize,
    ) -> Self {
        assert!(names.len() == initial.len() && decls.len() == initial.len());
        Discrete { initial, names, decls, offsets, n_zero_crossings }
    }
    /// The declaration of discrete state `k`: its dimension, allowed values, whether a scenario
    /// may set it ([`DiscreteDecl::stored_value`] checks a scenario value against it).
    pub fn declaration(&self, k: usize) -> &'static DiscreteDecl {
        self.decls[k]
    }
    pub fn len(&self) -> usize {
        self.initial.len()
    }
    pub fn is_empty(&self) -> bool {
        self.initial.is_empty()
    }
    /// d0.
    pub fn initial(&self) -> &[f64] {
        &self.initial
    }
    pub fn name(&self, k: usize) -> &str {
        &self.names[k]
    }
    pub fn names(&self) -> &[String] {
        &self.names
    }
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
    /// The discrete states of component `c`.
    pub fn of_component(&self, c: usize) -> Range<usize> {
        self.offsets[c]..self.offsets.get(c + 1).copied().unwrap_or(self.initial.len())
    }
    pub fn n_zero_crossings(&self) -> usize {
        self.n_zero_crossings
    }
}

/// The outputs: per output its name and unit, and each component's range of them.
pub struct Outputs {
    /// Per component: the index of its first output.
    offsets: Vec<usize>,
    names: Vec<String>,
    units: Vec<&'static str>,
}

impl Outputs {
    pub(crate) fn new(offsets: Vec<usize>, names: Vec<String>, units: Vec<&'static str>) -> Self {
        assert!(units.len() == names.len());
        Outputs { offsets, names, units }
    }
    pub fn len(&self) -> usize {
        self.names.len()
    }
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }
    pub fn name(&self, k: usize) -> &str {
        &self.names[k]
    }
    pub fn names(&self) -> &[String] {
        &self.names
    }
    pub fn unit(&self, k: usize) -> &'static str {
        self.units[k]
    }
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
    /// The outputs of component `c`.
    pub fn of_component(&self, c: usize) -> Range<usize> {
        self.offsets[c]..self.offsets.get(c + 1).copied().unwrap_or(self.names.len())
    }
}

/// A strongly connected block of algebraic unknowns and what evaluates its rows. Blocks come in
/// topological order: a block's rows read only its own unknowns and those of earlier blocks, so
/// solving them one after the other (block Gauss-Seidel) is exact.
pub struct AlgebraicBlock {
    pub(crate) unknowns: Vec<usize>,
    pub(crate) rows: Vec<usize>,
    pub(crate) potential_comps: Vec<usize>,
    pub(crate) residual_comps: Vec<usize>,
    pub(crate) flow_comps: Vec<usize>,
    pub(crate) junction_nets: Vec<usize>,
    pub(crate) solved_in_f: bool,
    pub(crate) anchor_nets: Vec<usize>,
}

impl AlgebraicBlock {
    pub fn unknowns(&self) -> &[usize] {
        &self.unknowns
    }
    /// The residual row matched to each unknown.
    pub fn rows(&self) -> &[usize] {
        &self.rows
    }
    /// Owners whose potential reads one of the unknowns, evaluated first.
    pub fn potential_comps(&self) -> &[usize] {
        &self.potential_comps
    }
    pub fn residual_comps(&self) -> &[usize] {
        &self.residual_comps
    }
    /// The flow components on the block's junctions.
    pub fn flow_comps(&self) -> &[usize] {
        &self.flow_comps
    }
    /// The block's junction nets.
    pub fn junction_nets(&self) -> &[usize] {
        &self.junction_nets
    }
    /// Solved inside every evaluation of the DAE residual (a coupler's nodes) rather than by
    /// the stepper's Newton iteration with the states.
    pub fn solved_in_f(&self) -> bool {
        self.solved_in_f
    }
    /// For a block of mechanical nodes, the body positions around it. A translation of the
    /// whole coupling leaves its force balance unchanged, so each solve starts from the last
    /// solution moved by the bodies' mean displacement since (between two steps the train moves
    /// metres, tens of times the gears' segments).
    pub fn anchor_nets(&self) -> &[usize] {
        &self.anchor_nets
    }
}

/// The algebraic unknowns z (valve strokes, junction pressures, coupler nodes): per unknown its
/// net, scale, Newton tolerance and start value; the rows that close them (the component
/// residuals, then one balance row per junction) and the row matched to each; the blocks they
/// are solved in; which of them the stepper solves with the states (`dae_z`).
pub struct Algebraic {
    nets: Vec<usize>,
    scales: Vec<f64>,
    tolerances: Vec<f64>,
    initial: Vec<f64>,
    n_component_rows: usize,
    junctions: Vec<usize>,
    row_of: Vec<usize>,
    blocks: Vec<AlgebraicBlock>,
    blocks_in_f: Vec<usize>,
    dae_z: Vec<usize>,
}

impl Algebraic {
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        nets: Vec<usize>,
        scales: Vec<f64>,
        tolerances: Vec<f64>,
        initial: Vec<f64>,
        n_component_rows: usize,
        junctions: Vec<usize>,
        row_of: Vec<usize>,
        blocks: Vec<AlgebraicBlock>,
        dae_z: Vec<usize>,
    ) -> Self {
        let n = nets.len();
        assert!(scales.len() == n && tolerances.len() == n && initial.len() == n && row_of.len() == n);
        let blocks_in_f = (0..blocks.len()).filter(|&b| blocks[b].solved_in_f).collect();
        Algebraic { nets, scales, tolerances, initial, n_component_rows, junctions, row_of, blocks, blocks_in_f, dae_z }
    }
    pub fn len(&self) -> usize {
        self.nets.len()
    }
    pub fn is_empty(&self) -> bool {
        self.nets.is_empty()
    }
    /// The net of unknown `k`.
    pub fn net(&self, k: usize) -> usize {
        self.nets[k]
    }
    pub fn nets(&self) -> &[usize] {
        &self.nets
    }
    /// Nominal magnitude of unknown `k` (finite-difference steps).
    pub fn scale(&self, k: usize) -> f64 {
        self.scales[k]
    }
    /// Newton-Raphson converges when every step is below this (absolute, the unknown's unit).
    pub fn tolerance(&self, k: usize) -> f64 {
        self.tolerances[k]
    }
    /// z0, the first warm start.
    pub fn initial(&self) -> &[f64] {
        &self.initial
    }
    /// Rows `0..n_component_rows()` are the components' residuals.
    pub fn n_component_rows(&self) -> usize {
        self.n_component_rows
    }
    /// The nets closed by a balance row; row `n_component_rows() + j` is the balance of
    /// `junctions()[j]`.
    pub fn junctions(&self) -> &[usize] {
        &self.junctions
    }
    /// Component residual rows and junction rows.
    pub fn n_rows(&self) -> usize {
        self.n_component_rows + self.junctions.len()
    }
    /// The row matched to unknown `k`.
    pub fn row(&self, k: usize) -> usize {
        self.row_of[k]
    }
    /// The blocks of unknowns, in the order they are solved.
    pub fn blocks(&self) -> &[AlgebraicBlock] {
        &self.blocks
    }
    /// The blocks solved inside every evaluation of the DAE residual.
    pub fn blocks_in_f(&self) -> &[usize] {
        &self.blocks_in_f
    }
    /// The unknowns that are DAE unknowns (x[n_y + k] is unknown `dae_z()[k]`); the others are
    /// solved inside the evaluation.
    pub fn dae_z(&self) -> &[usize] {
        &self.dae_z
    }
}

/// The Jacobian patterns (for each column, the rows it enters) and their colourings: of the ODE
/// f(y), every algebraic unknown solved inside f, and of the DAE in x = (y, z_dae), where row
/// n_y + k is the residual matched to DAE unknown k; and the constant mass matrix M.
pub struct Patterns {
    ode_columns: Vec<Vec<usize>>,
    ode_colours: Vec<Vec<usize>>,
    dae_columns: Vec<Vec<usize>>,
    dae_colours: Vec<Vec<usize>>,
    mass: Vec<(usize, usize, f64)>,
    mass_identity: bool,
}

/// Mutable access to the patterns, for tests that check a dropped entry is detected.
#[doc(hidden)]
pub struct PatternsMut<'a> {
    pub ode_columns: &'a mut Vec<Vec<usize>>,
    pub ode_colours: &'a mut Vec<Vec<usize>>,
    pub dae_columns: &'a mut Vec<Vec<usize>>,
    pub dae_colours: &'a mut Vec<Vec<usize>>,
}

impl Patterns {
    pub(crate) fn new(
        ode_columns: Vec<Vec<usize>>,
        ode_colours: Vec<Vec<usize>>,
        dae_columns: Vec<Vec<usize>>,
        dae_colours: Vec<Vec<usize>>,
        mass: Vec<(usize, usize, f64)>,
        mass_identity: bool,
    ) -> Self {
        Patterns { ode_columns, ode_colours, dae_columns, dae_colours, mass, mass_identity }
    }
    /// The pattern of ∂f/∂y: for each state, the rows it enters.
    pub fn ode_columns(&self) -> &[Vec<usize>] {
        &self.ode_columns
    }
    /// Groups of ODE columns that share no row (one evaluation each).
    pub fn ode_colours(&self) -> &[Vec<usize>] {
        &self.ode_colours
    }
    pub fn ode_nonzeros(&self) -> usize {
        self.ode_columns.iter().map(Vec::len).sum()
    }
    /// The pattern of the DAE residual's Jacobian: for each DAE unknown, the rows it enters.
    pub fn dae_columns(&self) -> &[Vec<usize>] {
        &self.dae_columns
    }
    /// Groups of DAE columns that share no row (one evaluation each).
    pub fn dae_colours(&self) -> &[Vec<usize>] {
        &self.dae_colours
    }
    pub fn dae_nonzeros(&self) -> usize {
        self.dae_columns.iter().map(Vec::len).sum()
    }
    /// Constant mass matrix (row, col, value).
    pub fn mass(&self) -> &[(usize, usize, f64)] {
        &self.mass
    }
    /// M = I (no component declares mass-matrix entries).
    pub fn mass_is_identity(&self) -> bool {
        self.mass_identity
    }
    pub(super) fn as_mut(&mut self) -> PatternsMut<'_> {
        PatternsMut {
            ode_columns: &mut self.ode_columns,
            ode_colours: &mut self.ode_colours,
            dae_columns: &mut self.dae_columns,
            dae_colours: &mut self.dae_colours,
        }
    }
}

/// Which components run in each evaluation phase: the owners of a net (potentials), those with
/// residual rows, flows, states, and discrete states or zero crossings.
pub(super) struct Phases {
    pub(super) owners: Vec<usize>,
    pub(super) residuals: Vec<usize>,
    pub(super) flows: Vec<usize>,
    pub(super) derivatives: Vec<usize>,
    pub(super) discrete: Vec<usize>,
    /// Components with outputs.
    pub(super) outputs: Vec<usize>,
}

impl Phases {
    /// These phases with only the components `keep` selects in the residual, flow and derivative
    /// phases; every owner still sets its potentials (cheap, and it keeps the potentials the
    /// kept components read current).
    pub(super) fn restricted(&self, keep: impl Fn(usize) -> bool) -> Phases {
        let filter = |list: &[usize]| list.iter().copied().filter(|&c| keep(c)).collect();
        Phases {
            owners: self.owners.clone(),
            residuals: filter(&self.residuals),
            flows: filter(&self.flows),
            derivatives: filter(&self.derivatives),
            discrete: Vec::new(),
            outputs: Vec::new(),
        }
    }

    pub(super) fn new(components: &Components, outputs: &Outputs) -> Self {
        let all = 0..components.len();
        let c = |c: usize| components.get(c);
        let has = |i: usize, role| components.declaration(i).has_role(role, c(i).repeats());
        Phases {
            owners: all.clone().filter(|&i| has(i, PortRole::Owner)).collect(),
            residuals: all.clone().filter(|&i| c(i).n_residuals() > 0).collect(),
            flows: all.clone().filter(|&i| has(i, PortRole::Flow)).collect(),
            derivatives: all.clone().filter(|&i| components.declaration(i).n_states(c(i).repeats()) > 0).collect(),
            discrete: all
                .clone()
                .filter(|&i| !components.declaration(i).discrete.is_empty() || c(i).n_zero_crossings() > 0)
                .collect(),
            outputs: all.filter(|&i| !outputs.of_component(i).is_empty()).collect(),
        }
    }
}
