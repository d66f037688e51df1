//! The head-end unit (HEU) and the ECP trainline.
//!
//! The HEU holds the train brake command TBC in percent of full-service cylinder pressure: 0-100 %
//! in 1 % steps, a command between 0 and the minimum service raised to it, 120 % for emergency
//! (S-4200 as quoted by the thesis section 2.3). Scenarios set `heu.tbc_percent`; a critical loss
//! on the network makes the HEU command emergency itself. The trainline
//! delivers the command to every car at once, after a configurable latency (default 0).

use crate::components::*;
use crate::units::Dim;

pub struct HeadEndUnit {
    ports: Vec<PortSpec>,
    minimum_percent: f64,
}

pub const HEAD_END_UNIT: Kind = Kind {
    name: "head_end_unit",
    doc: "ECP head-end unit: issues the train brake command (percent), quantised to S-4200 rules.",
    params: &[param_or("minimum_service", Dim::NONE, 10.0, "minimum service in percent (S-4200: 10 %)")],
    build: |p| {
        let m = p.get("minimum_service");
        if !(0.0..=100.0).contains(&m) {
            return Err(format!("parameter `minimum_service` must be within 0-100 %, got {m}"));
        }
        Ok(Box::new(HeadEndUnit {
            ports: vec![
                PortSpec::new("tbc", PortKind::Signal, PortRole::Owner),
                PortSpec::new("critical_loss", PortKind::Signal, PortRole::Sense),
            ],
            minimum_percent: m,
        }))
    },
};

impl HeadEndUnit {
    /// S-4200 quantisation: 1 % steps, minimum service, 100 % cap, 120 % emergency.
    pub fn quantise(&self, requested: f64) -> f64 {
        let r = requested.round();
        if r <= 0.0 {
            0.0
        } else if r >= 120.0 {
            120.0
        } else if r > 100.0 {
            100.0
        } else {
            r.max(self.minimum_percent)
        }
    }
}

impl Component for HeadEndUnit {
    /// Signals follow discrete states only: nothing continuous depends on a continuous input here.
    fn sparsity(&self) -> Option<Vec<(Out, In)>> {
        Some(Vec::new())
    }
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    fn discrete_states(&self) -> Vec<DiscreteSpec> {
        vec![DiscreteSpec { name: "tbc_percent".into(), init: 0.0 }]
    }
    fn potentials(&self, io: &mut Io) {
        io.set_potential(0, io.discrete(0));
    }
    fn update_discrete(&self, io: &mut EventIo) {
        let requested = if io.p(1) > 0.5 { 120.0 } else { io.discrete(0) };
        io.set_discrete(0, self.quantise(requested));
    }
}

/// The trainline: output follows input after `latency`. Discrete states: delivered value,
/// pending value and its delivery time (one change in flight; a newer command overrides it).
pub struct Trainline {
    ports: Vec<PortSpec>,
    latency: f64,
}

pub const TRAINLINE: Kind = Kind {
    name: "trainline",
    doc: "ECP trainline: carries the brake command from the head end to every car after a latency.",
    params: &[param_or("latency", Dim::TIME, 0.0, "delivery delay of a command (thesis: all cars at once)")],
    build: |p| {
        Ok(Box::new(Trainline {
            ports: vec![
                PortSpec::new("input", PortKind::Signal, PortRole::Sense),
                PortSpec::new("output", PortKind::Signal, PortRole::Owner),
            ],
            latency: p.non_negative("latency")?,
        }))
    },
};

const NONE_PENDING: f64 = f64::INFINITY;

impl Component for Trainline {
    /// Signals follow discrete states only: nothing continuous depends on a continuous input here.
    fn sparsity(&self) -> Option<Vec<(Out, In)>> {
        Some(Vec::new())
    }
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    fn discrete_states(&self) -> Vec<DiscreteSpec> {
        vec![
            DiscreteSpec { name: "delivered".into(), init: 0.0 },
            DiscreteSpec { name: "pending".into(), init: 0.0 },
            DiscreteSpec { name: "pending_time".into(), init: NONE_PENDING },
        ]
    }
    fn potentials(&self, io: &mut Io) {
        io.set_potential(1, io.discrete(0));
    }
    fn next_time_event(&self, _t: f64, d: &[f64]) -> Option<f64> {
        d[2].is_finite().then_some(d[2])
    }
    fn update_discrete(&self, io: &mut EventIo) {
        let input = io.p(0);
        let t = io.t;
        if self.latency == 0.0 {
            io.set_discrete(0, input);
            return;
        }
        let (pending, due) = (io.discrete(1), io.discrete(2));
        if due.is_finite() && t >= due - 1e-12 {
            io.set_discrete(0, pending);
            io.set_discrete(2, NONE_PENDING);
        }
        let in_flight = if io.discrete(2).is_finite() { io.discrete(1) } else { io.discrete(0) };
        if input != in_flight {
            io.set_discrete(1, input);
            io.set_discrete(2, t + self.latency);
        }
    }
}
