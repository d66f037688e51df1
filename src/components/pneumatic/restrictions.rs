//! Restrictions: the orifice (eq. A3, A4) and the three-way solenoid pilot.

use crate::components::*;
use crate::physics::{orifice_flow, series_area};
use crate::units::Dim;

/// A fixed orifice between ports `a` and `b`; its discrete state `open` (1/0) lets a scenario
/// open or close it (a vent, a cock).
pub struct Orifice {
    ports: Vec<PortSpec>,
    area: f64,
    open: f64,
}

pub const ORIFICE: Kind = Kind {
    name: "orifice",
    doc: "Orifice, isothermal flow law A3 regularised at r = 1; optional second area in series (A4).",
    params: &[
        param("area", Dim::AREA, "orifice area"),
        param_or("series_area", Dim::AREA, 0.0, "area of a second orifice in series (0: none), eq. A4"),
        param_or("open", Dim::NONE, 1.0, "1 open, 0 closed at t = 0"),
    ],
    build: |p| {
        let a = p.non_negative("area")?;
        let s = p.non_negative("series_area")?;
        Ok(Box::new(Orifice {
            ports: vec![
                PortSpec::new("a", PortKind::Pneumatic, PortRole::Flow),
                PortSpec::new("b", PortKind::Pneumatic, PortRole::Flow),
            ],
            area: if s > 0.0 { series_area(a, s) } else { a },
            open: p.get("open"),
        }))
    },
};

impl Orifice {
    pub fn effective_area(&self) -> f64 {
        self.area
    }
}

impl Component for Orifice {
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    fn discrete_states(&self) -> Vec<DiscreteSpec> {
        vec![DiscreteSpec { name: "open".into(), init: self.open }]
    }
    fn outputs(&self) -> Vec<OutputSpec> {
        vec![OutputSpec { name: "flow".into(), unit: "kg/s" }]
    }
    fn flows(&self, io: &mut Io) {
        let m = if io.discrete(0) > 0.5 { orifice_flow(self.area, io.p(0), io.p(1)) } else { 0.0 };
        io.add_flow(0, m);
        io.add_flow(1, -m);
    }
    fn eval_outputs(&self, io: &mut Io, out: &mut [f64]) {
        out[0] = if io.discrete(0) > 0.5 { orifice_flow(self.area, io.p(0), io.p(1)) } else { 0.0 };
    }
}

/// Three-way pilot solenoid: energised (command > 0.5) it feeds `outlet` from `supply` through
/// `supply_area`; de-energised it closes the supply and vents `outlet` to `exhaust` through
/// `exhaust_area`, as real three-way pilots do (the thesis leaves the vent out).
pub struct SolenoidPilot {
    ports: Vec<PortSpec>,
    supply_area: f64,
    exhaust_area: f64,
}

pub const SOLENOID_PILOT: Kind = Kind {
    name: "solenoid_pilot",
    doc: "Three-way solenoid pilot: energised supply -> outlet, de-energised outlet -> exhaust.",
    params: &[
        param("supply_area", Dim::AREA, "pilot orifice open when energised (thesis A_k,1)"),
        param("exhaust_area", Dim::AREA, "exhaust orifice open when de-energised"),
    ],
    build: |p| {
        Ok(Box::new(SolenoidPilot {
            ports: vec![
                PortSpec::new("supply", PortKind::Pneumatic, PortRole::Flow),
                PortSpec::new("outlet", PortKind::Pneumatic, PortRole::Flow),
                PortSpec::new("exhaust", PortKind::Pneumatic, PortRole::Flow),
                PortSpec::new("command", PortKind::Signal, PortRole::Sense),
            ],
            supply_area: p.positive("supply_area")?,
            exhaust_area: p.positive("exhaust_area")?,
        }))
    },
};

impl Component for SolenoidPilot {
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    fn flows(&self, io: &mut Io) {
        if io.p(3) > 0.5 {
            let m = orifice_flow(self.supply_area, io.p(0), io.p(1));
            io.add_flow(0, m);
            io.add_flow(1, -m);
        } else {
            let m = orifice_flow(self.exhaust_area, io.p(1), io.p(2));
            io.add_flow(1, m);
            io.add_flow(2, -m);
        }
    }
}
