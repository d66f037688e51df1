//! Fixed potentials: the atmosphere, a regulated supply, a signal source.

use crate::components::*;
use crate::physics::ATMOSPHERE_PA;
use crate::units::Dim;

/// The atmosphere: a net held at ambient pressure.
pub struct Atmosphere {
    ports: Vec<PortSpec>,
    pressure: f64,
}

pub const ATMOSPHERE: Kind = Kind {
    name: "atmosphere",
    doc: "Ambient air at a fixed pressure; absorbs or gives any flow.",
    params: &[param_or("pressure", Dim::PRESSURE, ATMOSPHERE_PA, "ambient pressure (thesis Table 1: 101.325 kPa)")],
    build: |p| {
        Ok(Box::new(Atmosphere {
            ports: vec![PortSpec::new("port", PortKind::Pneumatic, PortRole::Owner)],
            pressure: p.positive("pressure")?,
        }))
    },
};

impl Component for Atmosphere {
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    fn potentials(&self, io: &mut Io) {
        io.set_potential(0, self.pressure);
    }
}

/// A pressure source whose pressure is a discrete state (settable from a scenario).
pub struct Supply {
    ports: Vec<PortSpec>,
    pressure: f64,
}

pub const SUPPLY: Kind = Kind {
    name: "supply",
    doc: "Ideal pressure source (a large regulated reservoir); `pressure` can be set by scenario events.",
    params: &[param("pressure", Dim::PRESSURE, "supplied absolute pressure")],
    build: |p| {
        Ok(Box::new(Supply {
            ports: vec![PortSpec::new("port", PortKind::Pneumatic, PortRole::Owner)],
            pressure: p.positive("pressure")?,
        }))
    },
};

impl Component for Supply {
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    fn discrete_states(&self) -> Vec<DiscreteSpec> {
        vec![DiscreteSpec { name: "pressure".into(), init: self.pressure }]
    }
    fn potentials(&self, io: &mut Io) {
        io.set_potential(0, io.discrete(0));
    }
}

/// A signal held at a value that scenario events set (`command.value: 1`).
pub struct SignalSource {
    ports: Vec<PortSpec>,
    value: f64,
}

pub const SIGNAL_SOURCE: Kind = Kind {
    name: "signal_source",
    doc: "A piecewise-constant signal, set by scenario events (a switch, a command).",
    params: &[param_or("value", Dim::NONE, 0.0, "initial value")],
    build: |p| {
        Ok(Box::new(SignalSource {
            ports: vec![PortSpec::new("out", PortKind::Signal, PortRole::Owner)],
            value: p.get("value"),
        }))
    },
};

impl Component for SignalSource {
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    fn discrete_states(&self) -> Vec<DiscreteSpec> {
        vec![DiscreteSpec { name: "value".into(), init: self.value }]
    }
    fn potentials(&self, io: &mut Io) {
        io.set_potential(0, io.discrete(0));
    }
}
