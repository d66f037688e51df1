//! The compiler: a flat model (primitive instances and connections) into one [`System`].
//!
//! [`compile`] is a list of stages, each a function returning a typed product that the later
//! stages read (ARCHITECTURE.md, section 3):
//!
//! 1. `build`: each instance's component, built once, and the global port numbering (`Parts`);
//! 2. `nets`: union-find over connected ports, validated (`Nets`);
//! 3. `layout`: where states, residual rows, discrete states, zero crossings and outputs sit
//!    in the system's vectors (`Vectors`);
//! 4. `unknowns`: nets without an owner become algebraic unknowns, junctions get balance rows
//!    (`Unknowns`);
//! 5. `structure`: dependencies (`deps`), a matching of rows to unknowns, the BLT blocks and
//!    what evaluates them, which blocks f solves inside (`Structure`);
//! 6. `pattern`: the Jacobian patterns of the ODE and of the DAE, coloured (`Patterns`);
//! 7. `assemble`: the `System`.
//!
//! Every stage reports its errors at the YAML location of what is wrong (the first error in
//! instance, connection and net order). No stage searches a list inside a loop over the model:
//! lookups go through tables (a component's dependencies by output, a port by name, whether a
//! net is a junction), so that compiling grows with the model's size and the density of the
//! patterns it produces (issue 10: a 100 000-element brake pipe).

mod build;
mod deps;
mod layout;
mod nets;
mod pattern;
mod structure;
mod unknowns;

use crate::error::Result;
use crate::model::FlatModel;
use crate::system::System;
use build::Parts;
use layout::Vectors;
use nets::Nets;
use pattern::Patterns;
use structure::Structure;
use unknowns::Unknowns;

pub fn compile(model: &FlatModel) -> Result<System> {
    let parts: Parts = build::components(model)?;
    let mut nets: Nets = nets::connect(model, &parts)?;
    let vectors: Vectors = layout::place(model, &parts, &nets);
    let unknowns: Unknowns = unknowns::assign(model, &parts, &mut nets, &vectors)?;
    let structure: Structure = structure::analyse(model, &parts, &nets, &vectors, &unknowns)?;
    let patterns: Patterns = pattern::derive(&parts, &nets, &vectors, &structure);
    Ok(assemble(model, parts, nets, vectors, unknowns, structure, patterns))
}

/// Stage 7: the products moved into the system's fields.
fn assemble(
    model: &FlatModel,
    parts: Parts,
    nets: Nets,
    vectors: Vectors,
    unknowns: Unknowns,
    structure: Structure,
    patterns: Patterns,
) -> System {
    let mut sys = System::empty(model.name.clone());
    sys.instance_names = model.instances.iter().map(|i| i.name.clone()).collect();
    sys.instance_kinds = model.instances.iter().map(|i| i.kind.name).collect();
    sys.comps = parts.comps;
    sys.nets = nets.nets;
    sys.n_components_graph = nets.n_subsystems;

    sys.layouts = vectors.layouts;
    sys.state_names = vectors.state_names;
    sys.y0 = vectors.y0;
    sys.y_scale = vectors.y_scale;
    sys.n_comp_res = vectors.n_comp_res;
    sys.discrete_names = vectors.discrete_names;
    sys.d0 = vectors.d0;
    sys.n_zc = vectors.n_zc;
    sys.output_offset = vectors.output_offset;
    sys.output_names = vectors.output_names;
    sys.output_units = vectors.output_units;

    sys.z_net = unknowns.z_net;
    sys.z_scale = unknowns.z_scale;
    sys.z_tolerance = unknowns.z_tolerance;
    sys.z0 = unknowns.z0;
    sys.junctions = unknowns.junctions;

    sys.row_of_z = structure.row_of_z;
    sys.algebraic_blocks = structure.algebraic_blocks;
    sys.dae_z = structure.dae_z;

    sys.mass = patterns.mass;
    sys.mass_identity = patterns.mass_identity;
    sys.jac_cols = patterns.jac_cols;
    sys.colours = patterns.colours;
    sys.dae_cols = patterns.dae_cols;
    sys.dae_colours = patterns.dae_colours;
    sys.finish();
    sys
}
