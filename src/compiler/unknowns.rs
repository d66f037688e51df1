//! Stage 4: ownership and algebraic unknowns. A net with no owner becomes an unknown `z`, in net
//! order. A pneumatic one is a junction closed by its flow balance; a mechanical one between
//! force elements (a coupler's knuckle) is a junction closed by its force balance; a mechanical
//! one read by `Sense` ports only (a valve stroke) is closed by a component residual. A signal
//! with no owner has no source, which is an error. Each unknown gets its scale, its Newton
//! tolerance and its start value.

use super::build::Parts;
use super::layout::Vectors;
use super::nets::Nets;
use crate::components::{PortKind, PortRole};
use crate::error::Result;
use crate::model::FlatModel;
use crate::system::ALGEBRAIC_TOLERANCE;

/// The algebraic unknowns and the junction rows.
pub(super) struct Unknowns {
    /// The net of each unknown.
    pub z_net: Vec<usize>,
    pub z_scale: Vec<f64>,
    pub z_tolerance: Vec<f64>,
    pub z0: Vec<f64>,
    /// The nets closed by a balance row; row `n_comp_res + j` is the balance of `junctions[j]`.
    pub junctions: Vec<usize>,
    /// Per net: whether it is one of `junctions` (a lookup table, instead of a search).
    pub is_junction: Vec<bool>,
    /// Rows: the component residuals, then the junction balances.
    pub n_rows: usize,
}

impl Unknowns {
    pub fn n_z(&self) -> usize {
        self.z_net.len()
    }
}

/// Numbers the unknowns and records each in its net (`Net::unknown`).
pub(super) fn assign(model: &FlatModel, parts: &Parts, nets: &mut Nets, vectors: &Vectors) -> Result<Unknowns> {
    let mut u = Unknowns {
        z_net: Vec::new(),
        z_scale: Vec::new(),
        z_tolerance: Vec::new(),
        z0: Vec::new(),
        junctions: Vec::new(),
        is_junction: vec![false; nets.nets.len()],
        n_rows: 0,
    };
    for (k, net) in nets.nets.iter_mut().enumerate() {
        if net.owner.is_some() {
            continue;
        }
        match net.kind {
            PortKind::Signal => {
                let (c, p) = net.members[0];
                return Err(model.instances[c].origin.error(format!(
                    "signal `{}.{}` has no source: connect it to a signal output",
                    model.instances[c].name,
                    parts.port(c, p).name
                )));
            }
            PortKind::Pneumatic => {
                net.unknown = Some(u.z_net.len());
                u.z_net.push(k);
                u.z_scale.push(1e5);
                u.z_tolerance.push(1e5 * ALGEBRAIC_TOLERANCE);
                u.z0.push(crate::physics::ATMOSPHERE_PA);
                u.junctions.push(k);
            }
            PortKind::Mechanical => {
                net.unknown = Some(u.z_net.len());
                u.z_net.push(k);
                u.z_scale.push(1e-3);
                u.z0.push(0.0);
                // A node between force elements (a coupler's knuckle between two draft gears) is
                // closed by its force balance, as a pneumatic junction by its flow balance; a
                // stroke read by `Sense` ports only is closed by the component that declares a
                // residual for it (a valve piston).
                if net.members.iter().any(|&(c, p)| parts.port(c, p).role == PortRole::Flow) {
                    u.junctions.push(k);
                    // A nanometre. Positions of a kilometre carry a force round-off of k x ulp,
                    // about 1e-4 N on the stiffest element (6.5e8 N/m); on a draft gear in its
                    // slack (1e5 N/m) that alone is a 1e-9 m Newton step. The balance is then
                    // good to under a newton.
                    u.z_tolerance.push(1e-9);
                } else {
                    u.z_tolerance.push(1e-3 * ALGEBRAIC_TOLERANCE);
                }
            }
        }
    }
    for &k in &u.junctions {
        u.is_junction[k] = true;
    }
    u.n_rows = vectors.n_comp_res + u.junctions.len();
    Ok(u)
}
