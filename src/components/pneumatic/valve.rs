//! The quasi-static valve piston of the ECP manifold valves and the passage it opens
//! (thesis eq. 24-28, 32-35, 39-43, 48-52).
//!
//! The piston's mass is neglected (eq. 25): its stroke x is an algebraic unknown, closed by the
//! residual x - clamp((P_u S_u - P_m S_m - P_l S_l - L) / k, 0, x_max) = 0. The chamber above the
//! piston reads x for its volume, so x and the chamber pressure form an algebraic loop that the
//! system solves by Newton-Raphson inside each residual evaluation.

use crate::components::*;
use crate::units::Dim;
use std::f64::consts::PI;

pub struct ValvePiston {
    ports: Vec<PortSpec>,
    upper_area: f64,
    middle_area: f64,
    lower_area: f64,
    spring_rate: f64,
    preload: f64,
    max_stroke: f64,
}

pub const VALVE_PISTON: Kind = Kind {
    name: "valve_piston",
    doc:
        "Massless valve piston: force balance of three pressure faces and a spring, stroke clamped to [0, max_stroke].",
    params: &[
        param("upper_area", Dim::AREA, "face on the pilot chamber, S_k,1"),
        param("middle_area", Dim::AREA, "middle face, S_k,2"),
        param("lower_area", Dim::AREA, "face on the lower chamber, S_k,3"),
        param("spring_rate", Dim::STIFFNESS, "return spring k"),
        param_or("preload", Dim::FORCE, 0.0, "spring preload L"),
        param("max_stroke", Dim::LENGTH, "stroke limit x_max"),
    ],
    build: |p| {
        Ok(Box::new(ValvePiston {
            ports: vec![
                PortSpec::new("upper", PortKind::Pneumatic, PortRole::Sense),
                PortSpec::new("middle", PortKind::Pneumatic, PortRole::Sense),
                PortSpec::new("lower", PortKind::Pneumatic, PortRole::Sense),
                PortSpec::new("stroke", PortKind::Mechanical, PortRole::Sense),
            ],
            upper_area: p.non_negative("upper_area")?,
            middle_area: p.non_negative("middle_area")?,
            lower_area: p.non_negative("lower_area")?,
            spring_rate: p.positive("spring_rate")?,
            preload: p.get("preload"),
            max_stroke: p.positive("max_stroke")?,
        }))
    },
};

impl ValvePiston {
    /// Equilibrium stroke for given pressures (eq. 25), clamped to the stops.
    pub fn equilibrium_stroke(&self, p_upper: f64, p_middle: f64, p_lower: f64) -> f64 {
        let f = p_upper * self.upper_area - p_middle * self.middle_area - p_lower * self.lower_area - self.preload;
        (f / self.spring_rate).clamp(0.0, self.max_stroke)
    }
}

impl Component for ValvePiston {
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    fn n_residuals(&self) -> usize {
        1
    }
    fn outputs(&self) -> Vec<OutputSpec> {
        vec![OutputSpec { name: "x".into(), unit: "m" }]
    }
    fn residuals(&self, io: &mut Io) {
        let x = io.p(3);
        let r = x - self.equilibrium_stroke(io.p(0), io.p(1), io.p(2));
        io.set_residual(0, r);
    }
    fn eval_outputs(&self, io: &mut Io, out: &mut [f64]) {
        out[0] = io.p(3);
    }
}

/// The passage a valve piston opens: area πD x (closed at rest) or πD (x_max - x) (open at
/// rest, as the cut-out valve's eq. 28), flow law A3 between `a` and `b`.
pub struct ValvePassage {
    ports: Vec<PortSpec>,
    diameter: f64,
    max_stroke: f64,
    open_at_rest: bool,
}

pub const VALVE_PASSAGE: Kind = Kind {
    name: "valve_passage",
    doc: "Stroke-dependent passage: A = pi D x, or pi D (x_max - x) when open at rest (eq. 28, 43, 52).",
    params: &[
        param("diameter", Dim::LENGTH, "passage diameter D"),
        param("max_stroke", Dim::LENGTH, "stroke limit x_max"),
        param_or("open_at_rest", Dim::NONE, 0.0, "1: open at zero stroke (cut-out valve), 0: closed at rest"),
    ],
    build: |p| {
        Ok(Box::new(ValvePassage {
            ports: vec![
                PortSpec::new("a", PortKind::Pneumatic, PortRole::Flow),
                PortSpec::new("b", PortKind::Pneumatic, PortRole::Flow),
                PortSpec::new("stroke", PortKind::Mechanical, PortRole::Sense),
            ],
            diameter: p.positive("diameter")?,
            max_stroke: p.positive("max_stroke")?,
            open_at_rest: p.get("open_at_rest") > 0.5,
        }))
    },
};

impl ValvePassage {
    pub fn area(&self, stroke: f64) -> f64 {
        let x = stroke.clamp(0.0, self.max_stroke);
        let opening = if self.open_at_rest { self.max_stroke - x } else { x };
        PI * self.diameter * opening
    }
}

impl Component for ValvePassage {
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    fn outputs(&self) -> Vec<OutputSpec> {
        vec![OutputSpec { name: "area".into(), unit: "m2" }]
    }
    fn flows(&self, io: &mut Io) {
        let m = crate::physics::orifice_flow(self.area(io.p(2)), io.p(0), io.p(1));
        io.add_flow(0, m);
        io.add_flow(1, -m);
    }
    fn eval_outputs(&self, io: &mut Io, out: &mut [f64]) {
        out[0] = self.area(io.p(2));
    }
}
