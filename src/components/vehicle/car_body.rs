//! A car body on the track: the arc-length coordinate s of the thesis's trajectory coordinates
//! (eq. 53-62), with the body held to the track (y, z and the three relative angles of eq. 58
//! zero: the wheel-rail contact takes the lateral and vertical forces). Newton's law along it:
//!
//!   m dv/dt = F_couplers - (F_brake + A + F_curve) σ(v) - B v - C v |v| - F_grade,   ds/dt = v
//!
//! with the Davis running resistance A + B v + C v², the brake shoes' retarding force F_brake
//! from the brake cylinder (eq. 20), and σ(v) = tanh(v / v_ε): friction opposes motion, and near
//! standstill acts as a stiff viscous damper instead of reversing. A braked car held by a
//! coupler force below its brake force then creeps at v_ε artanh(F / F_brake), about
//! `standstill_velocity` at most: the documented price of a smooth model. Wheelset rotational
//! inertia is not included.
//!
//! **Without a route** the track is tangent and F_grade = m g `grade` (a constant grade), as the
//! thesis's section 6 trains run. **On a route** (the model's `route:` section, src/track) the
//! body's centre stands at σ = σ0 + s, σ0 its place in the train; its trucks are at σ ± a (a half
//! the `truck_centres`) and:
//! - F_grade = m g (sin θ(σ + a) + sin θ(σ - a)) / 2, the derivative of m g times the mean height
//!   of the trucks (src/track/vehicle.rs), so gravity is conservative;
//! - F_curve = m g (r(κ(σ + a)) + r(κ(σ - a))) / 2, each truck carrying half the weight at its own
//!   curvature, r = a_c |κ| / (1 - b_c |κ|) (src/track/resistance.rs: AREA or Röckl);
//! - the body's trajectory frame (x, y, z, heading, pitch, roll at its centre on the centreline)
//!   is an output, and four states integrate the energy taken out of the body since t = 0 by the
//!   brakes, the running resistance, the curve resistance and the couplers, so that a run's energy
//!   budget can be closed (kinetic + potential at t = 0 = the same at t + the four);
//! - two zero crossings watch the trucks reach the route's ends: the run then stops with an
//!   error naming the body and the time.
//!
//! The generalized mass along s is m: the rotational inertia about the vertical axis adds
//! I κ² (under 1e-4 m at a 3-degree curve) and the quadratic velocity terms of the velocity
//! transformation (eq. 62) are of the same order; both are left out.
//!
//! The body's `flange` is a connector (src/compiler/nets.rs): `flange:s`, the position net that
//! the couplers put their forces into, and `flange:v`, its velocity, so a coupler always reads the
//! position and the velocity of the same body.

use crate::components::*;
use crate::track::{resistance, vehicle, Route};
use crate::units::Dim;
use std::sync::Arc;

const G: f64 = 9.80665;
/// Nominal magnitude of the energy states, J (their absolute tolerance is 1e-6 of it).
const ENERGY_SCALE_J: f64 = 1e6;

pub struct CarBody {
    mass: f64,
    davis_a: f64,
    davis_b: f64,
    davis_c: f64,
    grade: f64,
    standstill_velocity: f64,
    s0: f64,
    v0: f64,
    length: f64,
    truck_centres: f64,
    curve_coefficient: f64,
    curve_offset: f64,
    on_route: Option<OnRoute>,
}

/// The body's route and its place on it.
struct OnRoute {
    route: Arc<Route>,
    sigma0: f64,
    half_truck_centres: f64,
}

declare_kind! {
    pub mod car_body {
        name: "car_body",
        doc: "Car body on the track's arc length: states s, v. Ports: `flange` (a connector: `flange:s`, \
              the position net the couplers put their forces into, and `flange:v`, its velocity), \
              `brake_force` (signal in, N, the brake cylinder's retarding force). Davis resistance \
              A + B v + C v^2 and a constant grade; on a route (the model's `route:` section) grade and \
              curve resistance from where its trucks are, its trajectory frame as outputs and four \
              energy states.",
        ports: {
            FLANGE_S = "flange:s", Mechanical, Owner, "position s along the track; couplers put their forces into it";
            FLANGE_V = "flange:v", Signal, Owner, "velocity v, m/s";
            BRAKE_FORCE = "brake_force", Signal, Sense, "the brake shoes' retarding force, N";
        },
        params: [
            param("mass", Dim::MASS, "body mass").positive(),
            param_or("davis_a", Dim::FORCE, 0.0, "Davis constant term A (N)").non_negative(),
            param_or("davis_b", Dim::DAMPING, 0.0, "Davis linear term B (N s/m)"),
            param_or("davis_c", Dim::QUADRATIC_DRAG, 0.0, "Davis quadratic term C (N s2/m2)"),
            param_or("grade", Dim::NONE, 0.0, "track grade without a route, rise over run, positive uphill in the direction of +s").within(-1.0, 1.0),
            param_or("standstill_velocity", Dim::VELOCITY, 0.01, "v_eps of the friction's tanh near standstill").positive(),
            param_or("s0", Dim::LENGTH, 0.0, "initial position along the track").any(),
            param_or("v0", Dim::VELOCITY, 0.0, "initial velocity"),
            param_or("length", Dim::LENGTH, 0.0, "length over the coupler pulling faces (needed on a route)"),
            param_or("truck_centres", Dim::LENGTH, 0.0, "distance between the truck centres (needed on a route)"),
            param_or("curve_resistance_coefficient", Dim::LENGTH, 0.0, "a_c of the curve resistance a_c / (R - b_c) per unit weight"),
            param_or("curve_resistance_offset", Dim::LENGTH, 0.0, "b_c of the curve resistance a_c / (R - b_c)"),
        ],
        states: {
            S = "s", "m", "position along the track";
            V = "v", "m/s", "velocity along the track";
        },
        repeated_states("optional: on a route"): {
            E_BRAKE = "e_brake", "J", "energy the brakes took from the body since t = 0";
            E_RESISTANCE = "e_resistance", "J", "energy the running resistance took";
            E_CURVE = "e_curve", "J", "energy the curve resistance took";
            E_COUPLERS = "e_couplers", "J", "energy the couplers took (their forces' work on the body, negated)";
        },
        outputs: {
            S = "s", "m", "position along the track";
            V = "v", "m/s", "velocity";
            COUPLER_FORCE = "coupler_force", "N", "sum of the coupler forces on the body, along +s";
            MASS = "mass", "kg", "body mass";
        },
        repeated_outputs("optional: on a route"): {
            ROUTE_S = "route_s", "m", "arc length of the body's centre on the route";
            X = "x", "m", "centreline position at the body's centre: x";
            Y = "y", "m", "y (to the left of the route's start)";
            Z = "z", "m", "height";
            HEADING = "heading", "rad", "heading, counter-clockwise from the route's start";
            PITCH = "pitch", "rad", "pitch, nose up";
            ROLL = "roll", "rad", "roll from the cant, left side up";
            GRADE_FORCE = "grade_force", "N", "gravity along the track, from the trucks' grades";
            CURVE_FORCE = "curve_force", "N", "curve resistance, from the trucks' curvatures";
            E_KINETIC = "e_kinetic", "J", "kinetic energy m v^2 / 2";
            E_POTENTIAL = "e_potential", "J", "potential energy m g z, z the mean height of the truck centres";
            E_BRAKE = "e_brake", "J", "energy the brakes took from the body since t = 0 (the state)";
            E_RESISTANCE = "e_resistance", "J", "energy the running resistance took (the state)";
            E_CURVE = "e_curve", "J", "energy the curve resistance took (the state)";
            E_COUPLERS = "e_couplers", "J", "energy the couplers took (the state)";
        },
        build: |p| {
            Ok(Box::new(CarBody {
                mass: p.positive("mass")?,
                davis_a: p.non_negative("davis_a")?,
                davis_b: p.non_negative("davis_b")?,
                davis_c: p.non_negative("davis_c")?,
                grade: p.get("grade"),
                standstill_velocity: p.positive("standstill_velocity")?,
                s0: p.get("s0"),
                v0: p.get("v0"),
                length: p.non_negative("length")?,
                truck_centres: p.non_negative("truck_centres")?,
                curve_coefficient: p.non_negative("curve_resistance_coefficient")?,
                curve_offset: p.non_negative("curve_resistance_offset")?,
                on_route: None,
            }))
        },
    }
}
use car_body::{output, port, state};

/// The forces on a body besides the couplers', N, each positive as it opposes motion (grade:
/// positive uphill).
struct Resisting {
    brake: f64,
    davis: f64,
    curve: f64,
    grade: f64,
}

impl CarBody {
    /// The body's resisting forces at (s, v) with brake force `brake`.
    fn resisting(&self, s: f64, v: f64, brake: f64) -> Resisting {
        let sigma = super::tanh(v / self.standstill_velocity);
        let davis = self.davis_a * sigma + self.davis_b * v + self.davis_c * v * v.abs();
        let brake = brake.max(0.0) * sigma;
        let weight = self.mass * G;
        match &self.on_route {
            None => Resisting { brake, davis, curve: 0.0, grade: weight * self.grade },
            Some(r) => {
                let (at, a) = (r.sigma0 + s, r.half_truck_centres);
                let per_weight = |x: f64| {
                    resistance::per_weight(r.route.curvature(x), self.curve_coefficient, self.curve_offset)
                        .unwrap_or(f64::NAN)
                };
                let curve = 0.5 * weight * (per_weight(at + a) + per_weight(at - a)) * sigma;
                Resisting { brake, davis, curve, grade: weight * vehicle::mean_sin_pitch(&r.route, at, a) }
            }
        }
    }
}

impl Component for CarBody {
    fn repeats(&self) -> Repeats {
        let on = usize::from(self.on_route.is_some());
        Repeats { states: on, outputs: on, ..Repeats::default() }
    }
    fn initial_states(&self) -> Vec<StateInit> {
        let mut v = vec![StateInit::new(self.s0, 1.0), StateInit::new(self.v0, 1.0)];
        if self.on_route.is_some() {
            v.extend([StateInit::new(0.0, ENERGY_SCALE_J); 4]);
        }
        v
    }
    fn sparsity(&self) -> Option<Vec<(Out, In)>> {
        let mut v = vec![
            (Out::Potential(port::FLANGE_S), In::State(state::S)),
            (Out::Potential(port::FLANGE_V), In::State(state::V)),
            (Out::Deriv(state::S), In::State(state::V)),
        ];
        let mut rows = vec![state::V];
        if self.on_route.is_some() {
            rows.extend([state::E_BRAKE, state::E_RESISTANCE, state::E_CURVE, state::E_COUPLERS]);
        }
        for row in rows {
            v.extend([
                (Out::Deriv(row), In::State(state::S)),
                (Out::Deriv(row), In::State(state::V)),
                (Out::Deriv(row), In::Port(port::BRAKE_FORCE)),
                (Out::Deriv(row), In::Inflow(port::FLANGE_S)),
            ]);
        }
        Some(v)
    }
    fn potentials(&self, io: &mut Io) {
        io.set_potential(port::FLANGE_S, io.state(state::S));
        io.set_potential(port::FLANGE_V, io.state(state::V));
    }
    fn derivatives(&self, io: &mut Io) {
        let (s, v) = (io.state(state::S), io.state(state::V));
        let r = self.resisting(s, v, io.p(port::BRAKE_FORCE));
        let couplers = io.inflow(port::FLANGE_S);
        io.set_deriv(state::S, v);
        io.set_deriv(state::V, (couplers - r.brake - r.davis - r.curve - r.grade) / self.mass);
        if self.on_route.is_some() {
            io.set_deriv(state::E_BRAKE, r.brake * v);
            io.set_deriv(state::E_RESISTANCE, r.davis * v);
            io.set_deriv(state::E_CURVE, r.curve * v);
            io.set_deriv(state::E_COUPLERS, -couplers * v);
        }
    }
    fn eval_outputs(&self, io: &mut Io, out: &mut [f64]) {
        let (s, v) = (io.state(state::S), io.state(state::V));
        out[output::S] = s;
        out[output::V] = v;
        out[output::COUPLER_FORCE] = io.inflow(port::FLANGE_S);
        out[output::MASS] = self.mass;
        if let Some(on) = &self.on_route {
            let at = on.sigma0 + s;
            let f = on.route.frame(at);
            let r = self.resisting(s, v, io.p(port::BRAKE_FORCE));
            out[output::ROUTE_S] = at;
            out[output::X] = f.r[0];
            out[output::Y] = f.r[1];
            out[output::Z] = f.r[2];
            out[output::HEADING] = f.heading;
            out[output::PITCH] = f.pitch;
            out[output::ROLL] = f.roll;
            out[output::GRADE_FORCE] = -r.grade;
            out[output::CURVE_FORCE] = r.curve;
            out[output::E_KINETIC] = 0.5 * self.mass * v * v;
            out[output::E_POTENTIAL] = self.mass * G * vehicle::mean_height(&on.route, at, on.half_truck_centres);
            out[output::E_BRAKE] = io.state(state::E_BRAKE);
            out[output::E_RESISTANCE] = io.state(state::E_RESISTANCE);
            out[output::E_CURVE] = io.state(state::E_CURVE);
            out[output::E_COUPLERS] = io.state(state::E_COUPLERS);
        }
    }
    fn n_zero_crossings(&self) -> usize {
        if self.on_route.is_some() {
            2
        } else {
            0
        }
    }
    fn zero_crossings(&self, io: &mut Io, g: &mut [f64]) {
        if let Some(on) = &self.on_route {
            let at = on.sigma0 + io.state(state::S);
            g[0] = on.route.end() - (at + on.half_truck_centres);
            g[1] = (at - on.half_truck_centres) - on.route.start();
        }
    }
    fn fault(&self, io: &EventIo) -> Option<String> {
        let on = self.on_route.as_ref()?;
        let at = on.sigma0 + io.state(state::S);
        let (front, rear) = (at + on.half_truck_centres, at - on.half_truck_centres);
        if front > on.route.end() {
            Some(format!(
                "ran off the end of the route: its leading truck reached {front:.3} m, the route ends at {} m",
                on.route.end()
            ))
        } else if rear < on.route.start() {
            Some(format!(
                "ran off the start of the route: its trailing truck reached {rear:.3} m, the route starts at {} m",
                on.route.start()
            ))
        } else {
            None
        }
    }
    fn track_role(&self) -> Option<TrackRole> {
        Some(TrackRole::Body { port: port::FLANGE_S, length: self.length, truck_centres: self.truck_centres })
    }
    fn attach_route(&mut self, route: &Arc<Route>, places: &[Option<Placement>]) -> Result<(), String> {
        let place = places[port::FLANGE_S].ok_or("a body on a route was not placed")?;
        if self.grade != 0.0 {
            return Err("parameter `grade` is given by the route on a route: leave it 0".into());
        }
        // The curve-resistance formula's range (src/track/resistance.rs).
        let k_max = route.max_curvature();
        if resistance::per_weight(k_max, self.curve_coefficient, self.curve_offset).is_none() {
            return Err(format!(
                "the route's sharpest curve (radius {:.1} m) is outside the curve-resistance formula's range (radius above {} m)",
                1.0 / k_max,
                2.0 * self.curve_offset
            ));
        }
        self.on_route =
            Some(OnRoute { route: route.clone(), sigma0: place.sigma0, half_truck_centres: 0.5 * place.truck_centres });
        Ok(())
    }
}
