//! A car body on tangent track (the arc-length coordinate s of the thesis's trajectory
//! coordinates, eq. 53-62, on a track with no curvature or superelevation; a constant grade
//! enters through gravity). Newton's law along the track:
//!
//!   m dv/dt = F_couplers - (F_brake + A) σ(v) - B v - C v |v| - m g grade,   ds/dt = v
//!
//! with the Davis running resistance A + B v + C v², the brake shoes' retarding force F_brake
//! from the brake cylinder (eq. 20), and σ(v) = tanh(v / v_ε): friction opposes motion, and near
//! standstill acts as a stiff viscous damper instead of reversing. A braked car held by a
//! coupler force below its brake force then creeps at v_ε artanh(F / F_brake), about
//! `standstill_velocity` at most: the documented price of a smooth model. Wheelset rotational
//! inertia is not included.

use crate::components::*;
use crate::units::Dim;

const G: f64 = 9.80665;

pub struct CarBody {
    ports: Vec<PortSpec>,
    mass: f64,
    davis_a: f64,
    davis_b: f64,
    davis_c: f64,
    grade: f64,
    standstill_velocity: f64,
    s0: f64,
    v0: f64,
}

pub const CAR_BODY: Kind = Kind {
    name: "car_body",
    doc: "Car body on the track's arc length: states s, v. Ports: `position` (mechanical, owned; \
          couplers put forces into it), `velocity` (signal out), `brake_force` (signal in, N, the \
          brake cylinder's retarding force). Davis resistance A + B v + C v^2 and a constant grade.",
    params: &[
        param("mass", Dim::MASS, "body mass"),
        param_or("davis_a", Dim::FORCE, 0.0, "Davis constant term A (N)"),
        param_or("davis_b", Dim::DAMPING, 0.0, "Davis linear term B (N s/m)"),
        param_or("davis_c", Dim::QUADRATIC_DRAG, 0.0, "Davis quadratic term C (N s2/m2)"),
        param_or("grade", Dim::NONE, 0.0, "track grade, rise over run, positive uphill in the direction of +s"),
        param_or("standstill_velocity", Dim::VELOCITY, 0.01, "v_eps of the friction's tanh near standstill"),
        param_or("s0", Dim::LENGTH, 0.0, "initial position along the track"),
        param_or("v0", Dim::VELOCITY, 0.0, "initial velocity"),
    ],
    build: |p| {
        Ok(Box::new(CarBody {
            ports: vec![
                PortSpec::new("position", PortKind::Mechanical, PortRole::Owner),
                PortSpec::new("velocity", PortKind::Signal, PortRole::Owner),
                PortSpec::new("brake_force", PortKind::Signal, PortRole::Sense),
            ],
            mass: p.positive("mass")?,
            davis_a: p.non_negative("davis_a")?,
            davis_b: p.non_negative("davis_b")?,
            davis_c: p.non_negative("davis_c")?,
            grade: p.get("grade"),
            standstill_velocity: p.positive("standstill_velocity")?,
            s0: p.get("s0"),
            v0: p.get("v0"),
        }))
    },
};

impl CarBody {
    /// Resisting force (N, along +s) at velocity v with brake force `brake`: brakes, Davis, grade.
    pub fn resistance(&self, v: f64, brake: f64) -> f64 {
        let sigma = (v / self.standstill_velocity).tanh();
        -(brake.max(0.0) + self.davis_a) * sigma
            - self.davis_b * v
            - self.davis_c * v * v.abs()
            - self.mass * G * self.grade
    }
}

impl Component for CarBody {
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    fn states(&self) -> Vec<StateSpec> {
        vec![
            StateSpec { name: "s".into(), init: self.s0, scale: 1.0 },
            StateSpec { name: "v".into(), init: self.v0, scale: 1.0 },
        ]
    }
    fn outputs(&self) -> Vec<OutputSpec> {
        vec![
            OutputSpec { name: "s".into(), unit: "m" },
            OutputSpec { name: "v".into(), unit: "m/s" },
            OutputSpec { name: "coupler_force".into(), unit: "N" },
            OutputSpec { name: "mass".into(), unit: "kg" },
        ]
    }
    fn sparsity(&self) -> Option<Vec<(Out, In)>> {
        Some(vec![
            (Out::Potential(0), In::State(0)),
            (Out::Potential(1), In::State(1)),
            (Out::Deriv(0), In::State(1)),
            (Out::Deriv(1), In::State(1)),
            (Out::Deriv(1), In::Port(2)),
            (Out::Deriv(1), In::Inflow(0)),
        ])
    }
    fn potentials(&self, io: &mut Io) {
        io.set_potential(0, io.state(0));
        io.set_potential(1, io.state(1));
    }
    fn derivatives(&self, io: &mut Io) {
        let v = io.state(1);
        io.set_deriv(0, v);
        io.set_deriv(1, (io.inflow(0) + self.resistance(v, io.p(2))) / self.mass);
    }
    fn eval_outputs(&self, io: &mut Io, out: &mut [f64]) {
        out[0] = io.state(0);
        out[1] = io.state(1);
        out[2] = io.inflow(0);
        out[3] = self.mass;
    }
}
