//! The hydraulic end-of-car cushioning unit (EOC), a coupler option beside the friction draft gear
//! (thesis section 5.3.2, eq. 74-75; SPEC section 2 "Coupler"). It sits where a draft gear sits,
//! between a body and a coupler node, with the same sign convention (`coupler.rs`): extension
//! d = s_front - s_rear, force positive in tension, rate r = rate_share (v_front_body - v_rear_body).
//!
//! **Curves.** The unit is described by force-travel curves F_s(x), each taken at one closing
//! velocity v_s (increasing), a set for draft (d > 0) and another for buff (d < 0), each with its
//! own number of curves (up to [`MAX_CURVES`]), breakpoints (up to [`MAX_POINTS`], common to the
//! curves of a set, the last one the set's full travel h) and velocities. x = |d| - S is the
//! travel beyond the free slack S; each curve is linear between the origin and its breakpoints.
//!
//! **Spring and damping** (thesis 5.3.2). The curve force is split into the return (static) force
//! f_k(x) = F_p min(x / x_p, 1) + k_b x and the damping part D_s(x) = F_s(x) - f_k(x). The thesis's
//! spring is k_b d; a gas-charged unit also has a preload F_p (the force needed to start closing
//! it), reached here over the short travel x_p so that the force stays continuous (a step would
//! leave the coupler nodes' force balance without a root). F_p = 0 is the thesis's form.
//!
//! **Interpolation in velocity** (eq. 74) at the closing rate u >= 0:
//!
//! ```text
//!   D(x, u) = D_1(x) u / v_1                                                    u <= v_1
//!           = ((v_{s+1} - u) D_s(x) + (u - v_s) D_{s+1}(x)) / (v_{s+1} - v_s)     v_s <= u <= v_{s+1}
//!           = D_K(x) u / v_K                                                    u >= v_K
//! ```
//!
//! (the thesis's eq. 74 prints the two weights swapped; as printed it would give curve s+1 at
//! u = v_s, so the text's meaning, linear interpolation, is implemented). The force is
//! |F| = k_s min(|d|, S) + f_k(min(x, h)) + D(min(x, h), ρ⁺) + k_C (x - h)⁺, sign(F) = sign(d)
//! (eq. 75), with ρ = sign(d) r the rate at which the unit closes and ρ⁺ = max(ρ, 0).
//!
//! **Damping while closing only.** On the return stroke the oil of a hydraulic unit flows back
//! through its check valve behind the gas charge, so the return force alone acts. (Eq. 75 gives
//! the force the sign of d; a damping force reversed on the return stroke would make the force
//! fall with the travel there, and the coupler nodes' force balance would lose its unique root.)
//! With damping on closing only, and curves that rise with the travel (checked at build), the
//! force rises with the extension at every rate, so the series chain unit - knuckle - unit has
//! one equilibrium, which the block Newton-Raphson's safeguard (src/system.rs) always finds. The
//! damping opens with the rate through zero (D ∝ u below v_1), so the force is continuous in the
//! rate. At rest only the return force holds: under a steady force above the preload a hydraulic
//! unit keeps closing at the rate where damping and force balance, as real units do.

use crate::components::*;
use crate::units::Dim;

/// Most curves (closing velocities) in a set: the thesis's draft set has six (Fig. 30).
pub const MAX_CURVES: usize = 6;
/// Most breakpoints per curve, the last one the full travel.
pub const MAX_POINTS: usize = 4;

/// One set of curves (draft or buff): `n_curves` curves at increasing closing velocities, each
/// through `n_points` breakpoints at the same travels.
#[derive(Clone, Debug)]
pub struct CurveSet {
    n_curves: usize,
    n_points: usize,
    /// Closing velocity of each curve, m/s.
    velocity: [f64; MAX_CURVES],
    /// Travel beyond the slack at each breakpoint, m; the last used one is the full travel.
    travel: [f64; MAX_POINTS],
    /// force[s][n]: force of curve s at travel[n], N (spring included).
    force: [[f64; MAX_POINTS]; MAX_CURVES],
}

/// The unit's return force f_k(x) = F_p min(x / x_p, 1) + k_b x (N, x >= 0 the travel, m).
#[derive(Clone, Copy, Debug)]
pub struct ReturnSpring {
    pub preload: f64,
    pub preload_travel: f64,
    pub stiffness: f64,
}

impl ReturnSpring {
    pub fn force(&self, x: f64) -> f64 {
        let ramp = if self.preload > 0.0 { (x / self.preload_travel).min(1.0) } else { 0.0 };
        self.preload * ramp + self.stiffness * x
    }
}

impl CurveSet {
    /// The set `side` ("draft" or "buff") from the parameters, checked: counts within bounds,
    /// velocities and travels positive and increasing, no value beyond the counts, every curve at
    /// or above the return force and rising with the travel, a faster curve never below a slower
    /// one, and the fastest curve's damping part not falling with the travel (it is extrapolated
    /// above v_K, eq. 74).
    fn from_params(p: &Params, side: &str, spring: &ReturnSpring) -> Result<CurveSet, String> {
        let count = |name: &str, max: usize| -> Result<usize, String> {
            let n = p.count(name)?;
            if n == 0 || n > max {
                return Err(format!("parameter `{name}` must be between 1 and {max}, got {n}"));
            }
            Ok(n)
        };
        let n_curves = count(&format!("{side}_curves"), MAX_CURVES)?;
        let n_points = count(&format!("{side}_points"), MAX_POINTS)?;
        let mut set = CurveSet {
            n_curves,
            n_points,
            velocity: [0.0; MAX_CURVES],
            travel: [0.0; MAX_POINTS],
            force: [[0.0; MAX_POINTS]; MAX_CURVES],
        };
        let beyond = |name: String, limit: &str, n: usize| -> Result<(), String> {
            if p.get(&name) != 0.0 {
                return Err(format!(
                    "parameter `{name}` is given but `{side}_{limit}` is {n}: the lengths do not match"
                ));
            }
            Ok(())
        };
        for s in 0..MAX_CURVES {
            let name = format!("{side}_velocity_{}", s + 1);
            if s >= n_curves {
                beyond(name, "curves", n_curves)?;
                for n in 0..MAX_POINTS {
                    beyond(format!("{side}_force_{}_{}", s + 1, n + 1), "curves", n_curves)?;
                }
                continue;
            }
            set.velocity[s] = p.positive(&name)?;
            if s > 0 && set.velocity[s] <= set.velocity[s - 1] {
                return Err(format!(
                    "parameter `{name}` ({} m/s) must exceed `{side}_velocity_{s}` ({} m/s): the curves' velocities increase",
                    set.velocity[s],
                    set.velocity[s - 1]
                ));
            }
        }
        for n in 0..MAX_POINTS {
            let name = format!("{side}_travel_{}", n + 1);
            if n >= n_points {
                beyond(name, "points", n_points)?;
                for s in 0..n_curves {
                    beyond(format!("{side}_force_{}_{}", s + 1, n + 1), "points", n_points)?;
                }
                continue;
            }
            set.travel[n] = p.positive(&name)?;
            if n > 0 && set.travel[n] <= set.travel[n - 1] {
                return Err(format!(
                    "parameter `{name}` ({} m) must exceed `{side}_travel_{n}` ({} m): the travel increases along a curve",
                    set.travel[n],
                    set.travel[n - 1]
                ));
            }
        }
        for s in 0..n_curves {
            for n in 0..n_points {
                let name = format!("{side}_force_{}_{}", s + 1, n + 1);
                let f = p.non_negative(&name)?;
                let fk = spring.force(set.travel[n]);
                if f < fk {
                    return Err(format!(
                        "parameter `{name}` ({f:.0} N) is below the return force at that travel ({fk:.0} N): a curve includes the spring and preload"
                    ));
                }
                if n > 0 && f < set.force[s][n - 1] {
                    return Err(format!(
                        "parameter `{name}` must not be below `{side}_force_{}_{n}`: a curve rises with the travel",
                        s + 1
                    ));
                }
                if s > 0 && f < set.force[s - 1][n] {
                    return Err(format!(
                        "parameter `{name}` must not be below `{side}_force_{s}_{}`: a faster closing takes more force",
                        n + 1
                    ));
                }
                set.force[s][n] = f;
            }
        }
        // Between the breakpoints and the preload's kink every curve and the return force are
        // linear, so checking there covers the whole travel: no curve below the return force,
        // and the fastest curve's damping part, extrapolated above v_K (eq. 74), not falling
        // with the travel (else the force would fall with it there). A part per million covers
        // values rounded in a library file.
        let mut kinks: Vec<f64> = set.travel[..n_points].to_vec();
        if spring.preload > 0.0 && spring.preload_travel < set.full_travel() {
            kinks.push(spring.preload_travel);
        }
        kinks.sort_by(f64::total_cmp);
        let last = n_curves - 1;
        let mut prev: f64 = 0.0;
        for &x in &kinks {
            let fk = spring.force(x);
            for s in 0..n_curves {
                if set.curve(s, x) < fk * (1.0 - 1e-6) {
                    return Err(format!(
                        "parameter `{side}_force_{}_1`: curve {} passes below the return force ({fk:.0} N at {x:.4} m, the preload's end): a curve includes the spring and preload",
                        s + 1,
                        s + 1
                    ));
                }
            }
            let damping = set.curve(last, x) - fk;
            if damping < prev - 1e-6 * prev.abs().max(1.0) {
                return Err(format!(
                    "parameter `{side}_force_{}_*`: the fastest curve's damping part (curve less return force) falls with the travel near {x:.4} m; above `{side}_velocity_{}` it is extrapolated and the force would fall with the travel",
                    last + 1,
                    last + 1
                ));
            }
            prev = damping;
        }
        Ok(set)
    }

    /// Full travel h (the last breakpoint).
    pub fn full_travel(&self) -> f64 {
        self.travel[self.n_points - 1]
    }

    /// Curve s at travel x (0 <= x <= h), linear between the origin and the breakpoints.
    pub fn curve(&self, s: usize, x: f64) -> f64 {
        let (mut x0, mut f0) = (0.0, 0.0);
        for n in 0..self.n_points {
            let (x1, f1) = (self.travel[n], self.force[s][n]);
            if x <= x1 {
                return f0 + (f1 - f0) * (x - x0) / (x1 - x0);
            }
            (x0, f0) = (x1, f1);
        }
        f0
    }

    /// Damping force D(x, u) at travel x (clamped to the full travel) and closing rate u >= 0
    /// (eq. 74).
    pub fn damping(&self, spring: &ReturnSpring, x: f64, u: f64) -> f64 {
        let x = x.clamp(0.0, self.full_travel());
        let fk = spring.force(x);
        let d = |s: usize| self.curve(s, x) - fk;
        let v = &self.velocity;
        let k = self.n_curves - 1;
        if u <= v[0] {
            return d(0) * u / v[0];
        }
        for s in 0..k {
            if u <= v[s + 1] {
                return ((v[s + 1] - u) * d(s) + (u - v[s]) * d(s + 1)) / (v[s + 1] - v[s]);
            }
        }
        d(k) * u / v[k]
    }
}

pub struct CushioningUnit {
    slack: f64,
    slack_stiffness: f64,
    spring: ReturnSpring,
    solid_stiffness: f64,
    rate_share: f64,
    draft: CurveSet,
    buff: CurveSet,
}

declare_kind! {
    pub mod eoc_cushioning_unit {
        name: "eoc_cushioning_unit",
        doc: "Hydraulic end-of-car cushioning unit between `front` and `rear` (mechanical; force > 0 in \
              tension on d = s_front - s_rear): a return force (preload reached over `preload_travel`, \
              plus the spring k_b) and a damping force interpolated in the closing velocity between \
              force-travel curves (thesis eq. 74-75), separate draft and buff sets of up to 6 curves x 4 \
              breakpoints, damping while the unit closes, solid beyond full travel. Rate from the signal \
              ports `front_velocity`, `rear_velocity` times `rate_share`.",
        ports: {
            FRONT = "front", Mechanical, Flow, "the front end (pulled back by a tension force)";
            REAR = "rear", Mechanical, Flow, "the rear end (pulled forward by a tension force)";
            FRONT_VELOCITY = "front_velocity", Signal, Sense, "velocity of the coupling's front body";
            REAR_VELOCITY = "rear_velocity", Signal, Sense, "velocity of the coupling's rear body";
        },
        params: [
            param_or("slack", Dim::LENGTH, 0.0, "free play each way before the unit engages"),
            param_or("slack_stiffness", Dim::STIFFNESS, 1e5, "small stiffness kept in the slack range (regularisation)"),
            param("spring_stiffness", Dim::STIFFNESS, "k_b: the return spring (thesis 5.3.2: f_Bk = k_b d)"),
            param_or("preload", Dim::FORCE, 0.0, "F_p: return force at the start of the travel (gas charge); 0: the thesis's spring alone").non_negative(),
            param_or("preload_travel", Dim::LENGTH, 0.0, "x_p: travel over which the preload is reached (must be positive with a preload)"),
            param("solid_stiffness", Dim::STIFFNESS, "stiffness beyond full travel"),
            param_or("rate_share", Dim::NONE, 1.0, "the unit's share of the rate v_front - v_rear (0.5 for two in series)").fraction(),
            param("draft_curves", Dim::NONE, "draft: number of curves (1 to 6), one per closing velocity"),
            param("draft_points", Dim::NONE, "draft: breakpoints per curve (1 to 4); the last is the full travel"),
            param_or("draft_velocity_1", Dim::VELOCITY, 0.0, "draft: closing velocity of curve 1 (increasing; 0 = unused)").non_negative(),
            param_or("draft_velocity_2", Dim::VELOCITY, 0.0, "draft: closing velocity of curve 2 (increasing; 0 = unused)").non_negative(),
            param_or("draft_velocity_3", Dim::VELOCITY, 0.0, "draft: closing velocity of curve 3 (increasing; 0 = unused)").non_negative(),
            param_or("draft_velocity_4", Dim::VELOCITY, 0.0, "draft: closing velocity of curve 4 (increasing; 0 = unused)").non_negative(),
            param_or("draft_velocity_5", Dim::VELOCITY, 0.0, "draft: closing velocity of curve 5 (increasing; 0 = unused)").non_negative(),
            param_or("draft_velocity_6", Dim::VELOCITY, 0.0, "draft: closing velocity of curve 6 (increasing; 0 = unused)").non_negative(),
            param_or("draft_travel_1", Dim::LENGTH, 0.0, "draft: travel beyond the slack at breakpoint 1 (increasing; 0 = unused)"),
            param_or("draft_travel_2", Dim::LENGTH, 0.0, "draft: travel beyond the slack at breakpoint 2 (increasing; 0 = unused)"),
            param_or("draft_travel_3", Dim::LENGTH, 0.0, "draft: travel beyond the slack at breakpoint 3 (increasing; 0 = unused)"),
            param_or("draft_travel_4", Dim::LENGTH, 0.0, "draft: travel beyond the slack at breakpoint 4 (increasing; 0 = unused)"),
            param_or("draft_force_1_1", Dim::FORCE, 0.0, "draft: force of curve 1 at breakpoint 1").non_negative(),
            param_or("draft_force_1_2", Dim::FORCE, 0.0, "draft: force of curve 1 at breakpoint 2").non_negative(),
            param_or("draft_force_1_3", Dim::FORCE, 0.0, "draft: force of curve 1 at breakpoint 3").non_negative(),
            param_or("draft_force_1_4", Dim::FORCE, 0.0, "draft: force of curve 1 at breakpoint 4").non_negative(),
            param_or("draft_force_2_1", Dim::FORCE, 0.0, "draft: force of curve 2 at breakpoint 1").non_negative(),
            param_or("draft_force_2_2", Dim::FORCE, 0.0, "draft: force of curve 2 at breakpoint 2").non_negative(),
            param_or("draft_force_2_3", Dim::FORCE, 0.0, "draft: force of curve 2 at breakpoint 3").non_negative(),
            param_or("draft_force_2_4", Dim::FORCE, 0.0, "draft: force of curve 2 at breakpoint 4").non_negative(),
            param_or("draft_force_3_1", Dim::FORCE, 0.0, "draft: force of curve 3 at breakpoint 1").non_negative(),
            param_or("draft_force_3_2", Dim::FORCE, 0.0, "draft: force of curve 3 at breakpoint 2").non_negative(),
            param_or("draft_force_3_3", Dim::FORCE, 0.0, "draft: force of curve 3 at breakpoint 3").non_negative(),
            param_or("draft_force_3_4", Dim::FORCE, 0.0, "draft: force of curve 3 at breakpoint 4").non_negative(),
            param_or("draft_force_4_1", Dim::FORCE, 0.0, "draft: force of curve 4 at breakpoint 1").non_negative(),
            param_or("draft_force_4_2", Dim::FORCE, 0.0, "draft: force of curve 4 at breakpoint 2").non_negative(),
            param_or("draft_force_4_3", Dim::FORCE, 0.0, "draft: force of curve 4 at breakpoint 3").non_negative(),
            param_or("draft_force_4_4", Dim::FORCE, 0.0, "draft: force of curve 4 at breakpoint 4").non_negative(),
            param_or("draft_force_5_1", Dim::FORCE, 0.0, "draft: force of curve 5 at breakpoint 1").non_negative(),
            param_or("draft_force_5_2", Dim::FORCE, 0.0, "draft: force of curve 5 at breakpoint 2").non_negative(),
            param_or("draft_force_5_3", Dim::FORCE, 0.0, "draft: force of curve 5 at breakpoint 3").non_negative(),
            param_or("draft_force_5_4", Dim::FORCE, 0.0, "draft: force of curve 5 at breakpoint 4").non_negative(),
            param_or("draft_force_6_1", Dim::FORCE, 0.0, "draft: force of curve 6 at breakpoint 1").non_negative(),
            param_or("draft_force_6_2", Dim::FORCE, 0.0, "draft: force of curve 6 at breakpoint 2").non_negative(),
            param_or("draft_force_6_3", Dim::FORCE, 0.0, "draft: force of curve 6 at breakpoint 3").non_negative(),
            param_or("draft_force_6_4", Dim::FORCE, 0.0, "draft: force of curve 6 at breakpoint 4").non_negative(),
            param("buff_curves", Dim::NONE, "buff: number of curves (1 to 6), one per closing velocity"),
            param("buff_points", Dim::NONE, "buff: breakpoints per curve (1 to 4); the last is the full travel"),
            param_or("buff_velocity_1", Dim::VELOCITY, 0.0, "buff: closing velocity of curve 1 (increasing; 0 = unused)").non_negative(),
            param_or("buff_velocity_2", Dim::VELOCITY, 0.0, "buff: closing velocity of curve 2 (increasing; 0 = unused)").non_negative(),
            param_or("buff_velocity_3", Dim::VELOCITY, 0.0, "buff: closing velocity of curve 3 (increasing; 0 = unused)").non_negative(),
            param_or("buff_velocity_4", Dim::VELOCITY, 0.0, "buff: closing velocity of curve 4 (increasing; 0 = unused)").non_negative(),
            param_or("buff_velocity_5", Dim::VELOCITY, 0.0, "buff: closing velocity of curve 5 (increasing; 0 = unused)").non_negative(),
            param_or("buff_velocity_6", Dim::VELOCITY, 0.0, "buff: closing velocity of curve 6 (increasing; 0 = unused)").non_negative(),
            param_or("buff_travel_1", Dim::LENGTH, 0.0, "buff: travel beyond the slack at breakpoint 1 (increasing; 0 = unused)"),
            param_or("buff_travel_2", Dim::LENGTH, 0.0, "buff: travel beyond the slack at breakpoint 2 (increasing; 0 = unused)"),
            param_or("buff_travel_3", Dim::LENGTH, 0.0, "buff: travel beyond the slack at breakpoint 3 (increasing; 0 = unused)"),
            param_or("buff_travel_4", Dim::LENGTH, 0.0, "buff: travel beyond the slack at breakpoint 4 (increasing; 0 = unused)"),
            param_or("buff_force_1_1", Dim::FORCE, 0.0, "buff: force of curve 1 at breakpoint 1").non_negative(),
            param_or("buff_force_1_2", Dim::FORCE, 0.0, "buff: force of curve 1 at breakpoint 2").non_negative(),
            param_or("buff_force_1_3", Dim::FORCE, 0.0, "buff: force of curve 1 at breakpoint 3").non_negative(),
            param_or("buff_force_1_4", Dim::FORCE, 0.0, "buff: force of curve 1 at breakpoint 4").non_negative(),
            param_or("buff_force_2_1", Dim::FORCE, 0.0, "buff: force of curve 2 at breakpoint 1").non_negative(),
            param_or("buff_force_2_2", Dim::FORCE, 0.0, "buff: force of curve 2 at breakpoint 2").non_negative(),
            param_or("buff_force_2_3", Dim::FORCE, 0.0, "buff: force of curve 2 at breakpoint 3").non_negative(),
            param_or("buff_force_2_4", Dim::FORCE, 0.0, "buff: force of curve 2 at breakpoint 4").non_negative(),
            param_or("buff_force_3_1", Dim::FORCE, 0.0, "buff: force of curve 3 at breakpoint 1").non_negative(),
            param_or("buff_force_3_2", Dim::FORCE, 0.0, "buff: force of curve 3 at breakpoint 2").non_negative(),
            param_or("buff_force_3_3", Dim::FORCE, 0.0, "buff: force of curve 3 at breakpoint 3").non_negative(),
            param_or("buff_force_3_4", Dim::FORCE, 0.0, "buff: force of curve 3 at breakpoint 4").non_negative(),
            param_or("buff_force_4_1", Dim::FORCE, 0.0, "buff: force of curve 4 at breakpoint 1").non_negative(),
            param_or("buff_force_4_2", Dim::FORCE, 0.0, "buff: force of curve 4 at breakpoint 2").non_negative(),
            param_or("buff_force_4_3", Dim::FORCE, 0.0, "buff: force of curve 4 at breakpoint 3").non_negative(),
            param_or("buff_force_4_4", Dim::FORCE, 0.0, "buff: force of curve 4 at breakpoint 4").non_negative(),
            param_or("buff_force_5_1", Dim::FORCE, 0.0, "buff: force of curve 5 at breakpoint 1").non_negative(),
            param_or("buff_force_5_2", Dim::FORCE, 0.0, "buff: force of curve 5 at breakpoint 2").non_negative(),
            param_or("buff_force_5_3", Dim::FORCE, 0.0, "buff: force of curve 5 at breakpoint 3").non_negative(),
            param_or("buff_force_5_4", Dim::FORCE, 0.0, "buff: force of curve 5 at breakpoint 4").non_negative(),
            param_or("buff_force_6_1", Dim::FORCE, 0.0, "buff: force of curve 6 at breakpoint 1").non_negative(),
            param_or("buff_force_6_2", Dim::FORCE, 0.0, "buff: force of curve 6 at breakpoint 2").non_negative(),
            param_or("buff_force_6_3", Dim::FORCE, 0.0, "buff: force of curve 6 at breakpoint 3").non_negative(),
            param_or("buff_force_6_4", Dim::FORCE, 0.0, "buff: force of curve 6 at breakpoint 4").non_negative(),
        ],
        outputs: {
            DEFLECTION = "deflection", "m", "extension d = s_front - s_rear (positive in draft)";
            FORCE = "force", "N", "unit force, positive in tension";
            DAMPING = "damping", "N", "the damping part of the force (same sign), zero on the return stroke";
            RATE = "rate", "m/s", "the unit's deflection rate";
        },
        build: |p| {
            let spring = ReturnSpring {
                preload: p.non_negative("preload")?,
                preload_travel: p.non_negative("preload_travel")?,
                stiffness: p.non_negative("spring_stiffness")?,
            };
            if spring.preload > 0.0 && spring.preload_travel <= 0.0 {
                return Err("parameter `preload_travel` must be positive with a preload (the force would jump)".into());
            }
            Ok(Box::new(CushioningUnit {
                slack: p.non_negative("slack")?,
                slack_stiffness: p.non_negative("slack_stiffness")?,
                spring,
                solid_stiffness: p.non_negative("solid_stiffness")?,
                rate_share: p.non_negative("rate_share")?,
                draft: CurveSet::from_params(p, "draft", &spring)?,
                buff: CurveSet::from_params(p, "buff", &spring)?,
            }))
        },
    }
}

impl CushioningUnit {
    /// Force and its damping part (N, > 0 in tension) at extension `d` and rate `r` (m/s, d's rate).
    pub fn force_and_damping(&self, d: f64, r: f64) -> (f64, f64) {
        let sign = if d >= 0.0 { 1.0 } else { -1.0 };
        let set = if d >= 0.0 { &self.draft } else { &self.buff };
        let mut f = self.slack_stiffness * d.abs().min(self.slack);
        let mut damping = 0.0;
        let x = d.abs() - self.slack;
        if x > 0.0 {
            let h = set.full_travel();
            damping = set.damping(&self.spring, x, (sign * r).max(0.0));
            f += self.spring.force(x.min(h)) + damping + self.solid_stiffness * (x - h).max(0.0);
        }
        (sign * f, sign * damping)
    }

    fn extension_and_rate(&self, io: &Io) -> (f64, f64) {
        CUSHIONING_UNIT_PORTS.extension_and_rate(io, self.rate_share)
    }
}

const CUSHIONING_UNIT_PORTS: super::FlangePorts = {
    use eoc_cushioning_unit::port::{FRONT, FRONT_VELOCITY, REAR, REAR_VELOCITY};
    super::FlangePorts { front: FRONT, rear: REAR, front_velocity: FRONT_VELOCITY, rear_velocity: REAR_VELOCITY }
};

impl Component for CushioningUnit {
    fn sparsity(&self) -> Option<Vec<(Out, In)>> {
        Some(CUSHIONING_UNIT_PORTS.sparsity())
    }
    fn flows(&self, io: &mut Io) {
        use eoc_cushioning_unit::port::{FRONT, REAR};
        let (d, r) = self.extension_and_rate(io);
        let (f, _) = self.force_and_damping(d, r);
        io.add_flow(FRONT, f);
        io.add_flow(REAR, -f);
    }
    fn eval_outputs(&self, io: &mut Io, out: &mut [f64]) {
        use eoc_cushioning_unit::output::{DAMPING, DEFLECTION, FORCE, RATE};
        let (d, r) = self.extension_and_rate(io);
        let (f, damping) = self.force_and_damping(d, r);
        out[DEFLECTION] = d;
        out[FORCE] = f;
        out[DAMPING] = damping;
        out[RATE] = r;
    }
}
