//! The connection between two car bodies (thesis section 5, eq. 63-85, SPEC section 2 "Coupler"):
//! two draft gears in series with the coupler pair (shanks, heads and knuckles) between them,
//!
//! ```text
//!   front body ── draft_gear ── node 1 ── knuckle ── node 2 ── draft_gear ── rear body
//! ```
//!
//! composed in YAML as the part `coupler` of `library/couplers.yaml`. Nodes 1 and 2 are the
//! thesis's non-inertial coordinates (the slider displacements d_d^i, d_d^j of eq. 77 in one
//! dimension): mechanical nets with no owner, so the compiler makes their positions algebraic
//! unknowns closed by a force balance, solved by Newton-Raphson inside every evaluation (the
//! quasi-static equilibrium of eq. 85). On tangent track the shank rotations α (eq. 79-80) are
//! zero. On a route the knuckle, which meets both bodies' flanges, carries the coupling's
//! geometry on a curve (src/track/vehicle.rs: shanks free on their pivots, so both lie on the line
//! between the pivots; the coupling's length is the pivots' distance, its angles and lateral
//! forces are outputs).
//!
//! **Sign convention** (both kinds). Each element has a `front` and a `rear` mechanical port; its
//! extension is d = s_front - s_rear (positive = draft, tension; negative = buff, compression;
//! every body starts at s = 0, so d = 0 at rest). The element's force F(d, ...) is positive in
//! tension: it pulls the front end back with -F and the rear end forward with +F. A Flow port
//! records the force *into* the element, `add_flow(front, F)`, `add_flow(rear, -F)`, so a body's
//! inflow is the force the element puts on it.
//!
//! **Draft gear** (`draft_gear`, thesis eq. 70-73). With x = |d| - S the travel beyond the slack
//! S and L(x) the loading curve, four linear segments through (0, 0), (t1, F1) ... (t4, F4), t4 the
//! full travel h:
//!
//! ```text
//!   |F| = k_s min(|d|, S)                                           slack (regularised)
//!       + M(x) + H(x) μ(|r|)/μ_k tanh(ρ / v_ε) + c_C ρ w(x)          x > 0
//!   M(x) = (1 + u)/2 L(x),            H(x) = (1 - u)/2 L(x)         x <= h
//!   M(x) = (1 + u)/2 F4 + k_C (x - h), H(x) = (1 - u)/2 F4          x > h   (eq. 70)
//! ```
//!
//! with sign(F) = sign(d), r the gear's deflection rate, ρ = sign(d) r the loading rate (positive
//! while |d| grows), u the unloading ratio (the unloading curve is u L(x); a friction wedge's
//! release force is a fixed fraction of its loading force), k_C the solid ("chassis") stiffness
//! and c_C the chassis damping of eq. 70, engaged over the first millimetre beyond full travel
//! (w = clamp((x - h) / 1 mm, 0, 1)) so the force stays continuous. Loading (ρ >> v_ε) follows L,
//! unloading follows u L, and the change between them is the smooth tanh of width v_ε: the thesis's
//! steep hysteresis segments 2 and 3 (Fig. 29) without a switching state, so the implicit solver
//! sees no discontinuity. The friction coefficient of the wedge (eq. 72) falls from μ_s at rest to
//! μ_k at V_f and stays there, here by a C1 cubic: μ/μ_k = 1 + (μ_s/μ_k - 1)(1 - 3q² + 2q³),
//! q = min(|r|/V_f, 1); the published curves are taken as the kinetic ones. The friction force
//! (eq. 73, μ N with the normal force N proportional to the spring force) is the half-gap H;
//! μ/μ_k is capped at (1 + u)/(1 - u) so that static friction never reverses the unloading force.
//!
//! The price of the smooth law: at rest (r = 0) the force is the mid curve M, so a gear held at
//! a constant force between the curves creeps towards M at a rate of order v_ε instead of
//! sticking, as the car body's friction creeps at its `standstill_velocity`.
//!
//! **Deflection rate.** A gear between a body and a node cannot read the node's velocity (the
//! node is an algebraic position). The gear's rate is therefore taken from the two bodies of the
//! coupling, r = rate_share (v_front_body - v_rear_body), read on the `front_velocity` and
//! `rear_velocity` signal ports: with two equal gears and a stiff knuckle each gear takes half the
//! coupling's deflection rate (rate_share 0.5), and in any series arrangement of gears loading
//! with positive stiffness every element loads and unloads with the sign of the coupling's rate.
//! TPS (`CouplingSystem.cpp`) does the same: two couplers in series split the deflection by an
//! iterated force balance, and their damping acts on the bodies' relative velocity. A lone gear
//! straight between two bodies uses rate_share 1.
//!
//! **Knuckle** (`knuckle`, thesis eq. 81): the two mated couplers, rigid bodies joined by a
//! spring k_rr beyond the knuckle free slack (draft and buff slack separately):
//! F = k_s d + k (d - S_draft) for d > S_draft, F = k_s d + k (d + S_buff) for d < -S_buff.
//! The knuckle damping c_rr of eq. 81 would need the knuckle's own rate and is not modelled;
//! the coupling's dissipation is in the gears. `library/couplers.yaml` puts the coupling's free
//! slack in the two gears and none in the knuckle: a slack dead zone in the middle element made
//! the nodes' Newton iteration cycle from a cold start at some states (a stiff-soft-stiff chain
//! with an inflection between iterate and root); with the slack at the gears it converges at
//! every state tried (tests/coupler.rs).
//!
//! **Regularisation.** Every element keeps a small stiffness k_s (`slack_stiffness`) in its slack
//! range, so each node's force balance has a nonzero derivative even when everything around it
//! is slack, and Newton-Raphson always has a finite step.

use crate::components::*;
use crate::track::vehicle::{self, CoupledEnd, Coupling};
use crate::track::Route;
use crate::units::Dim;
use std::sync::{Arc, Mutex};

/// Length over which the chassis damping engages beyond full travel (keeps F continuous).
const SOLID_DAMPING_RAMP: f64 = 1e-3;

pub struct DraftGear {
    slack: f64,
    slack_stiffness: f64,
    travel: [f64; 4],
    force: [f64; 4],
    unloading_ratio: f64,
    solid_stiffness: f64,
    solid_damping: f64,
    static_friction_ratio: f64,
    friction_velocity: f64,
    hysteresis_velocity: f64,
    rate_share: f64,
}

declare_kind! {
    pub mod draft_gear {
        name: "draft_gear",
        doc: "Friction draft gear between `front` and `rear` (mechanical, force F > 0 in tension on the \
              extension d = s_front - s_rear): slack, a four-segment loading curve, unloading at \
              `unloading_ratio` of it (hysteresis weighted by tanh of the rate), solid stiffness beyond \
              full travel (thesis eq. 70-73). Its rate is rate_share (v_front - v_rear) from the signal \
              ports `front_velocity`, `rear_velocity` (the coupling's bodies).",
        ports: {
            FRONT = "front", Mechanical, Flow, "the front end (pulled back by a tension force)";
            REAR = "rear", Mechanical, Flow, "the rear end (pulled forward by a tension force)";
            FRONT_VELOCITY = "front_velocity", Signal, Sense, "velocity of the coupling's front body";
            REAR_VELOCITY = "rear_velocity", Signal, Sense, "velocity of the coupling's rear body";
        },
        params: [
            param_or("slack", Dim::LENGTH, 0.0, "free play each way before the gear engages (S of eq. 70)"),
            param_or("slack_stiffness", Dim::STIFFNESS, 1e5, "small stiffness kept in the slack range (regularisation)"),
            param("travel_1", Dim::LENGTH, "gear travel beyond the slack at the 1st breakpoint").positive(),
            param("travel_2", Dim::LENGTH, "travel at the 2nd breakpoint").positive(),
            param("travel_3", Dim::LENGTH, "travel at the 3rd breakpoint").positive(),
            param("travel_4", Dim::LENGTH, "full travel h (4th breakpoint); solid beyond").positive(),
            param("force_1", Dim::FORCE, "loading force at travel_1").non_negative(),
            param("force_2", Dim::FORCE, "loading force at travel_2").non_negative(),
            param("force_3", Dim::FORCE, "loading force at travel_3").non_negative(),
            param("force_4", Dim::FORCE, "loading force at full travel").non_negative(),
            param_or("unloading_ratio", Dim::NONE, 1.0, "unloading force over loading force (1: no hysteresis)").fraction(),
            param("solid_stiffness", Dim::STIFFNESS, "k_C of eq. 70 beyond full travel"),
            param_or("solid_damping", Dim::DAMPING, 0.0, "c_C of eq. 70 beyond full travel"),
            param_or("static_friction_ratio", Dim::NONE, 1.0, "mu_s / mu_k of the wedge (eq. 72)").within(1.0, f64::INFINITY),
            param_or("friction_velocity", Dim::VELOCITY, 0.05, "V_f of eq. 72: rate at which mu reaches mu_k").positive(),
            param_or("hysteresis_velocity", Dim::VELOCITY, 0.01, "v_eps: width of the tanh between loading and unloading").positive(),
            param_or(
                "rate_share",
                Dim::NONE,
                1.0,
                "the gear's share of the rate v_front - v_rear (0.5 for two equal gears)",
            ).fraction(),
        ],
        outputs: {
            DEFLECTION = "deflection", "m", "extension d = s_front - s_rear (positive in draft)";
            FORCE = "force", "N", "gear force, positive in tension";
            RATE = "rate", "m/s", "the gear's deflection rate";
        },
        build: |p| {
            let travel =
                [p.positive("travel_1")?, p.positive("travel_2")?, p.positive("travel_3")?, p.positive("travel_4")?];
            let force = [
                p.non_negative("force_1")?,
                p.non_negative("force_2")?,
                p.non_negative("force_3")?,
                p.non_negative("force_4")?,
            ];
            for k in 1..4 {
                if travel[k] <= travel[k - 1] {
                    return Err(format!("parameter `travel_{}` must exceed `travel_{k}`", k + 1));
                }
                if force[k] < force[k - 1] {
                    return Err(format!("parameter `force_{}` must not be below `force_{k}`", k + 1));
                }
            }
            let unloading_ratio = p.non_negative("unloading_ratio")?;
            if unloading_ratio > 1.0 {
                return Err(format!("parameter `unloading_ratio` must be at most 1, got {unloading_ratio}"));
            }
            Ok(Box::new(DraftGear {
                slack: p.non_negative("slack")?,
                slack_stiffness: p.non_negative("slack_stiffness")?,
                travel,
                force,
                unloading_ratio,
                solid_stiffness: p.non_negative("solid_stiffness")?,
                solid_damping: p.non_negative("solid_damping")?,
                static_friction_ratio: p.non_negative("static_friction_ratio")?,
                friction_velocity: p.positive("friction_velocity")?,
                hysteresis_velocity: p.positive("hysteresis_velocity")?,
                rate_share: p.non_negative("rate_share")?,
            }))
        },
    }
}

impl DraftGear {
    /// The loading curve L(x) for 0 <= x <= h (linear between the breakpoints).
    fn loading(&self, x: f64) -> f64 {
        let (mut x0, mut f0) = (0.0, 0.0);
        for k in 0..4 {
            let (x1, f1) = (self.travel[k], self.force[k]);
            if x <= x1 {
                return f0 + (f1 - f0) * (x - x0) / (x1 - x0);
            }
            (x0, f0) = (x1, f1);
        }
        self.force[3]
    }

    /// μ(|r|) / μ_k (eq. 72, C1 cubic between rest and V_f).
    fn friction_factor(&self, r: f64) -> f64 {
        let q = (r.abs() / self.friction_velocity).min(1.0);
        1.0 + (self.static_friction_ratio - 1.0) * (1.0 - q * q * (3.0 - 2.0 * q))
    }

    /// Gear force (N, > 0 in tension) at extension `d` and deflection rate `r`.
    pub fn force(&self, d: f64, r: f64) -> f64 {
        let sign = if d >= 0.0 { 1.0 } else { -1.0 };
        let mut f = self.slack_stiffness * d.abs().min(self.slack);
        let x = d.abs() - self.slack;
        if x > 0.0 {
            let h = self.travel[3];
            let u = self.unloading_ratio;
            let (mid, half_gap) = if x <= h {
                let l = self.loading(x);
                (0.5 * (1.0 + u) * l, 0.5 * (1.0 - u) * l)
            } else {
                let f4 = self.force[3];
                (0.5 * (1.0 + u) * f4 + self.solid_stiffness * (x - h), 0.5 * (1.0 - u) * f4)
            };
            let rho = sign * r;
            // Static friction may widen the gap only as far as a zero unloading force.
            let factor = if u < 1.0 { self.friction_factor(r).min((1.0 + u) / (1.0 - u)) } else { 1.0 };
            f += mid + half_gap * factor * super::tanh(rho / self.hysteresis_velocity);
            if x > h {
                f += self.solid_damping * rho * ((x - h) / SOLID_DAMPING_RAMP).min(1.0);
            }
        }
        sign * f
    }

    fn extension_and_rate(&self, io: &Io) -> (f64, f64) {
        DRAFT_GEAR_PORTS.extension_and_rate(io, self.rate_share)
    }
}

const DRAFT_GEAR_PORTS: super::FlangePorts = {
    use draft_gear::port::{FRONT, FRONT_VELOCITY, REAR, REAR_VELOCITY};
    super::FlangePorts { front: FRONT, rear: REAR, front_velocity: FRONT_VELOCITY, rear_velocity: REAR_VELOCITY }
};

impl Component for DraftGear {
    fn sparsity(&self) -> Option<Vec<(Out, In)>> {
        Some(DRAFT_GEAR_PORTS.sparsity())
    }
    fn flows(&self, io: &mut Io) {
        let (d, r) = self.extension_and_rate(io);
        let f = self.force(d, r);
        io.add_flow(draft_gear::port::FRONT, f);
        io.add_flow(draft_gear::port::REAR, -f);
    }
    fn eval_outputs(&self, io: &mut Io, out: &mut [f64]) {
        use draft_gear::output;
        let (d, r) = self.extension_and_rate(io);
        out[output::DEFLECTION] = d;
        out[output::FORCE] = self.force(d, r);
        out[output::RATE] = r;
    }
}

pub struct Knuckle {
    slack_draft: f64,
    slack_buff: f64,
    stiffness: f64,
    slack_stiffness: f64,
    coupler_length: f64,
    on_route: Option<CouplingOnRoute>,
}

/// A coupling's route and the two coupled ends (src/track/vehicle.rs).
struct CouplingOnRoute {
    route: Arc<Route>,
    front: (f64, CoupledEnd),
    rear: (f64, CoupledEnd),
    /// Distance between the pivots at t = 0, where the coupling is at rest.
    length0: f64,
    /// The last geometry computed, by the bodies' positions it was computed at: the coupler
    /// nodes' Newton iteration evaluates the knuckle many times at the same body positions, and
    /// the geometry (eight centreline points and tangents) is most of its cost. A memo of a pure
    /// function; a thread that finds it locked computes without it.
    last: Mutex<Option<([u64; 2], Coupling)>>,
}

impl CouplingOnRoute {
    /// The coupling's geometry at the bodies' displacements (s_front, s_rear).
    fn geometry(&self, sf: f64, sr: f64) -> Coupling {
        let key = [sf.to_bits(), sr.to_bits()];
        let mut memo = self.last.try_lock().ok();
        if let Some(Some((k, c))) = memo.as_deref() {
            if *k == key {
                return *c;
            }
        }
        let c = vehicle::coupling(&self.route, self.front.0 + sf, self.front.1, self.rear.0 + sr, self.rear.1);
        if let Some(m) = memo.as_mut() {
            **m = Some((key, c));
        }
        c
    }
}

declare_kind! {
    pub mod knuckle {
        name: "knuckle",
        doc: "The two mated couplers between two draft gears (thesis eq. 81): free slack in draft and \
              in buff, then a linear spring. Ports `front`, `rear` (mechanical); force > 0 in tension on \
              d = s_front - s_rear; `front_body`, `rear_body` (flanges of the coupled bodies). On a \
              route the coupling's length is the distance between the two pivots on the curve, its \
              angles to the cars and lateral forces are outputs (src/track/vehicle.rs).",
        ports: {
            FRONT = "front", Mechanical, Flow, "the front coupler's side";
            REAR = "rear", Mechanical, Flow, "the rear coupler's side";
            FRONT_BODY_S = "front_body:s", Mechanical, Flow, "the front body's position (the geometry's forces on a curve)";
            FRONT_BODY_V = "front_body:v", Signal, Sense, "the front body's velocity";
            REAR_BODY_S = "rear_body:s", Mechanical, Flow, "the rear body's position";
            REAR_BODY_V = "rear_body:v", Signal, Sense, "the rear body's velocity";
        },
        params: [
            param("slack_draft", Dim::LENGTH, "free slack before the knuckles bear in draft"),
            param("slack_buff", Dim::LENGTH, "free slack before the coupler faces bear in buff"),
            param("stiffness", Dim::STIFFNESS, "k_rr of eq. 81 once in contact"),
            param_or("slack_stiffness", Dim::STIFFNESS, 1e5, "small stiffness kept everywhere (regularisation)"),
            param_or("coupler_length", Dim::LENGTH, 0.0, "each coupler's pivot (in its draft-gear pocket) to its pulling face"),
        ],
        outputs: {
            DEFLECTION = "deflection", "m", "extension d = s_front - s_rear";
            FORCE = "force", "N", "knuckle force, positive in tension";
        },
        repeated_outputs("optional: on a route"): {
            ANGLE_FRONT = "angle_front", "rad", "coupler line from the front car's axis, counter-clockwise";
            ANGLE_REAR = "angle_rear", "rad", "coupler line from the rear car's axis, counter-clockwise";
            LATERAL_FRONT = "lateral_front", "N", "the coupler force across the front car's axis, to its left";
            LATERAL_REAR = "lateral_rear", "N", "the coupler force across the rear car's axis, to its left";
            LONGITUDINAL_FRONT = "longitudinal_front", "N", "the coupler force along the front car's axis (pull > 0)";
            LONGITUDINAL_REAR = "longitudinal_rear", "N", "the coupler force along the rear car's axis (pull > 0)";
        },
        build: |p| {
            Ok(Box::new(Knuckle {
                slack_draft: p.non_negative("slack_draft")?,
                slack_buff: p.non_negative("slack_buff")?,
                stiffness: p.non_negative("stiffness")?,
                slack_stiffness: p.non_negative("slack_stiffness")?,
                coupler_length: p.non_negative("coupler_length")?,
                on_route: None,
            }))
        },
    }
}
use knuckle::{output as knuckle_output, port as knuckle_port};

impl Knuckle {
    /// Knuckle force (N, > 0 in tension) at extension `d`.
    pub fn force(&self, d: f64) -> f64 {
        let contact = if d > self.slack_draft {
            d - self.slack_draft
        } else if d < -self.slack_buff {
            d + self.slack_buff
        } else {
            0.0
        };
        self.slack_stiffness * d + self.stiffness * contact
    }

    /// The knuckle's extension and, on a route, the coupling's geometry. The series chain gear -
    /// knuckle - gear measures its extensions along the track (d = s_front - s_rear on tangent
    /// track); on a curve the knuckle adds the chain's geometric correction
    /// δ = (D - D0) - (s_front - s_rear), D the distance of the pivots, so that the chain's extensions
    /// add up to D - D0 and the coupling's force does the work F dD.
    fn extension(&self, io: &Io) -> (f64, Option<Coupling>) {
        use knuckle_port as port;
        let d = io.p(port::FRONT) - io.p(port::REAR);
        let Some(on) = &self.on_route else {
            return (d, None);
        };
        let (sf, sr) = (io.p(port::FRONT_BODY_S), io.p(port::REAR_BODY_S));
        let c = on.geometry(sf, sr);
        (d + (c.length - on.length0) - (sf - sr), Some(c))
    }
}

impl Component for Knuckle {
    fn repeats(&self) -> Repeats {
        Repeats { outputs: usize::from(self.on_route.is_some()), ..Repeats::default() }
    }
    fn sparsity(&self) -> Option<Vec<(Out, In)>> {
        use knuckle_port as port;
        // The bodies' positions enter only on a route (the geometric correction).
        let mut ports = vec![port::FRONT, port::REAR];
        if self.on_route.is_some() {
            ports.extend([port::FRONT_BODY_S, port::REAR_BODY_S]);
        }
        Some(ports.iter().flat_map(|&o| ports.iter().map(move |&i| (Out::Flow(o), In::Port(i)))).collect())
    }
    fn flows(&self, io: &mut Io) {
        use knuckle_port as port;
        let (d, geometry) = self.extension(io);
        let f = self.force(d);
        io.add_flow(port::FRONT, f);
        io.add_flow(port::REAR, -f);
        // The flow into the element at a port is F ∂d/∂x there (as the gears' F and -F).
        if let Some(c) = geometry {
            io.add_flow(port::FRONT_BODY_S, f * (c.d_front - 1.0));
            io.add_flow(port::REAR_BODY_S, f * (c.d_rear + 1.0));
        }
    }
    fn eval_outputs(&self, io: &mut Io, out: &mut [f64]) {
        use knuckle_output as output;
        let (d, geometry) = self.extension(io);
        let f = self.force(d);
        out[output::DEFLECTION] = d;
        out[output::FORCE] = f;
        if let Some(c) = geometry {
            // Tension pulls the front car back along -ê and the rear car forward along +ê.
            out[output::ANGLE_FRONT] = c.angle_front;
            out[output::ANGLE_REAR] = c.angle_rear;
            out[output::LATERAL_FRONT] = -f * c.across_front;
            out[output::LATERAL_REAR] = f * c.across_rear;
            out[output::LONGITUDINAL_FRONT] = f * c.along_front;
            out[output::LONGITUDINAL_REAR] = f * c.along_rear;
        }
    }
    fn track_role(&self) -> Option<TrackRole> {
        Some(TrackRole::Coupling { front: knuckle_port::FRONT_BODY_S, rear: knuckle_port::REAR_BODY_S })
    }
    fn attach_route(&mut self, route: &Arc<Route>, places: &[Option<Placement>]) -> Result<(), String> {
        let end = |p: Option<Placement>, which: &str| {
            let p = p.ok_or(format!("its {which} end is not on a car body"))?;
            let pivot = 0.5 * p.length - self.coupler_length;
            if pivot <= 0.5 * p.truck_centres {
                return Err(format!(
                    "the coupler pivot ({pivot:.3} m from the {which} body's centre: half its length less `coupler_length`) must lie beyond its truck ({:.3} m)",
                    0.5 * p.truck_centres
                ));
            }
            Ok((p.sigma0, CoupledEnd { half_truck_centres: 0.5 * p.truck_centres, pivot }))
        };
        let front = end(places[knuckle_port::FRONT_BODY_S], "front")?;
        let rear = end(places[knuckle_port::REAR_BODY_S], "rear")?;
        let length0 = vehicle::coupling(route, front.0, front.1, rear.0, rear.1).length;
        self.on_route = Some(CouplingOnRoute { route: route.clone(), front, rear, length0, last: Mutex::new(None) });
        Ok(())
    }
}
