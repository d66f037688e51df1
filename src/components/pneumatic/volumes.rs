//! Volumes: the fixed reservoir (eq. 15) and the variable pilot chamber (eq. 22-23).
//!
//! Both keep the air *mass* as their state, so mass is conserved exactly by construction and a
//! moving wall needs no dV/dt term: P = m Rg Θ / V(x) is the isothermal form of eq. A2 integrated.

use crate::components::*;
use crate::physics::{ATMOSPHERE_PA, RT};
use crate::units::Dim;

/// A fixed-volume reservoir (auxiliary, emergency, main, equalising).
pub struct Reservoir {
    ports: Vec<PortSpec>,
    volume: f64,
    p0: f64,
}

pub const RESERVOIR: Kind = Kind {
    name: "reservoir",
    doc: "Fixed volume of air, isothermal (thesis eq. 15). State: air mass.",
    params: &[
        param("volume", Dim::VOLUME, "reservoir volume"),
        param_or("piping_volume", Dim::VOLUME, 0.0, "piping volume that shares the reservoir's pressure"),
        param_or("p0", Dim::PRESSURE, ATMOSPHERE_PA, "initial absolute pressure"),
    ],
    build: |p| {
        Ok(Box::new(Reservoir {
            ports: vec![PortSpec::new("port", PortKind::Pneumatic, PortRole::Owner)],
            volume: p.positive("volume")? + p.non_negative("piping_volume")?,
            p0: p.positive("p0")?,
        }))
    },
};

impl Reservoir {
    pub fn volume(&self) -> f64 {
        self.volume
    }
}

impl Component for Reservoir {
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    fn states(&self) -> Vec<StateSpec> {
        vec![StateSpec { name: "m".into(), init: self.p0 * self.volume / RT, scale: ATMOSPHERE_PA * self.volume / RT }]
    }
    fn outputs(&self) -> Vec<OutputSpec> {
        vec![OutputSpec { name: "p".into(), unit: "Pa" }]
    }
    fn sparsity(&self) -> Option<Vec<(Out, In)>> {
        Some(vec![(Out::Potential(0), In::State(0)), (Out::Deriv(0), In::Inflow(0))])
    }
    fn potentials(&self, io: &mut Io) {
        io.set_potential(0, io.state(0) * RT / self.volume);
    }
    fn derivatives(&self, io: &mut Io) {
        io.set_deriv(0, io.inflow(0));
    }
    fn eval_outputs(&self, io: &mut Io, out: &mut [f64]) {
        out[0] = io.p(0);
    }
}

/// A chamber whose volume grows with a piston stroke: V = V0 + S x (eq. 23).
pub struct Chamber {
    ports: Vec<PortSpec>,
    v0: f64,
    area: f64,
    p0: f64,
}

pub const CHAMBER: Kind = Kind {
    name: "chamber",
    doc: "Variable-volume chamber V = V0 + S x, x read from the `stroke` port (thesis eq. 22-23). State: air mass.",
    params: &[
        param("initial_volume", Dim::VOLUME, "volume at zero stroke V0"),
        param("area", Dim::AREA, "piston area S that sweeps the chamber"),
        param_or("p0", Dim::PRESSURE, ATMOSPHERE_PA, "initial absolute pressure"),
    ],
    build: |p| {
        Ok(Box::new(Chamber {
            ports: vec![
                PortSpec::new("port", PortKind::Pneumatic, PortRole::Owner),
                PortSpec::new("stroke", PortKind::Mechanical, PortRole::Sense),
            ],
            v0: p.positive("initial_volume")?,
            area: p.non_negative("area")?,
            p0: p.positive("p0")?,
        }))
    },
};

impl Chamber {
    fn volume(&self, x: f64) -> f64 {
        // A stroke iterate below -V0/S would give a negative volume; the piston clamps x >= 0.
        (self.v0 + self.area * x).max(0.01 * self.v0)
    }
}

impl Component for Chamber {
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    fn states(&self) -> Vec<StateSpec> {
        vec![StateSpec { name: "m".into(), init: self.p0 * self.v0 / RT, scale: ATMOSPHERE_PA * self.v0 / RT }]
    }
    fn outputs(&self) -> Vec<OutputSpec> {
        vec![OutputSpec { name: "p".into(), unit: "Pa" }]
    }
    fn sparsity(&self) -> Option<Vec<(Out, In)>> {
        Some(vec![(Out::Potential(0), In::State(0)), (Out::Potential(0), In::Port(1)), (Out::Deriv(0), In::Inflow(0))])
    }
    fn potentials(&self, io: &mut Io) {
        let v = self.volume(io.p(1));
        io.set_potential(0, io.state(0) * RT / v);
    }
    fn derivatives(&self, io: &mut Io) {
        io.set_deriv(0, io.inflow(0));
    }
    fn eval_outputs(&self, io: &mut Io, out: &mut [f64]) {
        out[0] = io.p(0);
    }
}
