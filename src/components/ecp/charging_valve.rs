//! A two-way solenoid valve, optionally with a check valve in series: the ECP car's charging
//! path from the brake pipe to a reservoir (continuous recharge, S-4200), open while its command
//! signal is above 0.5. With `check: 1` air flows only from `a` to `b`.

use crate::components::*;
use crate::physics::orifice_flow;
use crate::units::Dim;

pub struct SolenoidValve {
    ports: Vec<PortSpec>,
    area: f64,
    check: bool,
}

pub const SOLENOID_VALVE: Kind = Kind {
    name: "solenoid_valve",
    doc: "Two-way solenoid valve (open while `command` > 0.5), with an optional check valve a -> b.",
    params: &[
        param("area", Dim::AREA, "flow area when open"),
        param_or("check", Dim::NONE, 1.0, "1: a check valve lets air flow only from a to b"),
    ],
    build: |p| {
        Ok(Box::new(SolenoidValve {
            ports: vec![
                PortSpec::new("a", PortKind::Pneumatic, PortRole::Flow),
                PortSpec::new("b", PortKind::Pneumatic, PortRole::Flow),
                PortSpec::new("command", PortKind::Signal, PortRole::Sense),
            ],
            area: p.positive("area")?,
            check: p.get("check") > 0.5,
        }))
    },
};

impl Component for SolenoidValve {
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    fn flows(&self, io: &mut Io) {
        if io.p(2) <= 0.5 {
            return;
        }
        let mut m = orifice_flow(self.area, io.p(0), io.p(1));
        if self.check {
            m = m.max(0.0);
        }
        io.add_flow(0, m);
        io.add_flow(1, -m);
    }
}
