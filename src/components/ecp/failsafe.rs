//! ECP fail-safe (thesis section 2.3, S-4200): the end-of-train device (EOT) beacons once a
//! second; a CCD that misses `missed_beacons` consecutive beacons reports a loss on the trainline
//! network; when a quorum of CCDs (the one plus two others) report it, the network broadcasts a
//! critical loss and every CCD, and the head-end unit, apply emergency.

use crate::components::*;
use crate::units::Dim;

/// The end-of-train device: its `beacon` output counts the beacons sent. A scenario sets
/// `eot.healthy: 0` to make it fall silent.
pub struct EndOfTrainDevice {
    ports: Vec<PortSpec>,
    period: f64,
}

pub const END_OF_TRAIN_DEVICE: Kind = Kind {
    name: "end_of_train_device",
    doc: "ECP end-of-train device: a beacon every `beacon_period` while healthy.",
    params: &[param_or("beacon_period", Dim::TIME, 1.0, "interval between beacons (thesis 2.3: once a second)")],
    build: |p| {
        Ok(Box::new(EndOfTrainDevice {
            ports: vec![PortSpec::new("beacon", PortKind::Signal, PortRole::Owner)],
            period: p.positive("beacon_period")?,
        }))
    },
};

// Discrete states of the EOT.
const EOT_COUNT: usize = 0;
const EOT_HEALTHY: usize = 1;
const EOT_LAST_SLOT: usize = 2;

impl Component for EndOfTrainDevice {
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    fn sparsity(&self) -> Option<Vec<(Out, In)>> {
        Some(Vec::new())
    }
    fn discrete_states(&self) -> Vec<DiscreteSpec> {
        vec![
            DiscreteSpec { name: "beacons".into(), init: 0.0 },
            DiscreteSpec { name: "healthy".into(), init: 1.0 },
            DiscreteSpec { name: "last_slot".into(), init: 0.0 },
        ]
    }
    fn potentials(&self, io: &mut Io) {
        io.set_potential(0, io.discrete(EOT_COUNT));
    }
    fn next_time_event(&self, t: f64, _d: &[f64]) -> Option<f64> {
        Some(((t / self.period).floor() + 1.0) * self.period)
    }
    fn update_discrete(&self, io: &mut EventIo) {
        let slot = (io.t / self.period).round();
        let on_slot = (io.t - slot * self.period).abs() < 1e-9 && slot > io.discrete(EOT_LAST_SLOT);
        if on_slot {
            io.set_discrete(EOT_LAST_SLOT, slot);
            if io.discrete(EOT_HEALTHY) > 0.5 {
                io.set_discrete(EOT_COUNT, io.discrete(EOT_COUNT) + 1.0);
            }
        }
    }
}

/// The trainline network's view of the CCDs' beacon reports: `critical_loss` is 1 once at least
/// `quorum` cars report a loss (latched: S-4200 treats it as an emergency until reset).
pub struct EcpNetwork {
    ports: Vec<PortSpec>,
    quorum: f64,
}

pub const ECP_NETWORK: Kind = Kind {
    name: "ecp_network",
    doc: "Critical-loss consensus: broadcast when `quorum` cars report missed beacons (ports `loss[0..cars]`, `critical_loss`).",
    params: &[
        param("cars", Dim::NONE, "number of CCDs reporting"),
        param_or("quorum", Dim::NONE, 3.0, "reports needed: the CCD plus 2 others agreeing (thesis 2.3)"),
    ],
    build: |p| {
        let n = p.count("cars")?;
        let quorum = p.get("quorum");
        if n == 0 {
            return Err("parameter `cars` must be at least 1".into());
        }
        if quorum.is_nan() || quorum < 1.0 {
            return Err(format!("parameter `quorum` must be at least 1, got {quorum}"));
        }
        let mut ports: Vec<PortSpec> = (0..n).map(|i| PortSpec::new(format!("loss[{i}]"), PortKind::Signal, PortRole::Sense)).collect();
        ports.push(PortSpec::new("critical_loss", PortKind::Signal, PortRole::Owner));
        Ok(Box::new(EcpNetwork { ports, quorum }))
    },
};

impl Component for EcpNetwork {
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    fn sparsity(&self) -> Option<Vec<(Out, In)>> {
        Some(Vec::new())
    }
    fn discrete_states(&self) -> Vec<DiscreteSpec> {
        vec![DiscreteSpec { name: "critical_loss".into(), init: 0.0 }]
    }
    fn potentials(&self, io: &mut Io) {
        let out = self.ports.len() - 1;
        io.set_potential(out, io.discrete(0));
    }
    fn update_discrete(&self, io: &mut EventIo) {
        let reports = (0..self.ports.len() - 1).filter(|&i| io.p(i) > 0.5).count() as f64;
        if reports >= self.quorum {
            io.set_discrete(0, 1.0);
        }
    }
}
