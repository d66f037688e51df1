//! The 26C locomotive automatic brake valve, as three generic kinds that YAML composes
//! (`library/locomotive.yaml`, part `automatic_brake_valve_26c`; SPEC section 2, thesis section 1.2).
//!
//! - `automatic_brake_handle`: the handle quadrant. It turns a position into signals: the
//!   equalizing-reservoir (ER) target pressure, `cut_in` (brake-pipe cut-off valve open) and
//!   `emergency` (the handle's brake-pipe vent open).
//! - `regulating_valve`: self-lapping regulator that holds a reservoir (the ER) at a signalled
//!   target, charging from a supply and exhausting through a choke.
//! - `relay_valve`: self-lapping relay that makes its delivery follow a sensed control pressure
//!   (the ER), supplying from the main reservoir or exhausting to atmosphere.
//!
//! The thesis omits the valves' equations (they are in Specchia, Afshari & Shabana 2013), so the
//! two valves are the proportional regulator of the feed valve (`pneumatic/feed_valve.rs`) made
//! two-sided: each passage opens linearly with the pressure error over a band, and passes the
//! orifice law A3. Lapped (error zero) both passages are shut, as the real self-lapping valves
//! do; the areas are continuous in the pressures, which keeps Newton well behaved.
//!
//! Handle positions (the discrete state `position`, set by scenarios; `cutoff_in` is the cut-off
//! pilot valve, 1 in, 0 out):
//!
//! | value | position | ER target |
//! |---|---|---|
//! | 0 | release (charge and release) | release pressure |
//! | 1 | minimum reduction | release - minimum reduction |
//! | 1 < x < 2 | service zone | reduction linear from minimum (x = 1) to full (x = 2) |
//! | 2 | full service | release - full-service reduction |
//! | 3 | suppression | as full service (the penalty reset it also does is not modelled) |
//! | 4 | handle off | atmosphere, at the service rate |
//! | 5 | emergency | atmosphere, ER vented; pipe vented, cut-off valve closed |
//!
//! A real quadrant has detents, so other values snap onto it (`quantise_position`).

use crate::components::*;
use crate::physics::{orifice_flow, ATMOSPHERE_PA};
use crate::units::{Dim, PSI_PA};

/// Fraction of a passage open at pressure error `error` (positive opens) over `band`.
fn opening(error: f64, band: f64) -> f64 {
    (error / band).clamp(0.0, 1.0)
}

// ---------------------------------------------------------------------------------------------
// Handle

pub const RELEASE: f64 = 0.0;
pub const MINIMUM: f64 = 1.0;
pub const FULL_SERVICE: f64 = 2.0;
pub const HANDLE_OFF: f64 = 4.0;
pub const EMERGENCY: f64 = 5.0;

/// Snap a commanded position onto the quadrant: below 0.5 release; 0.5-1 minimum reduction (the
/// first detent, as the HEU raises a small command to minimum service); 1-2 kept (service zone);
/// up to 2.5 full service; then the nearest of suppression, handle off, emergency; above 5
/// emergency. A non-number is taken as emergency: an undefined command must not release brakes.
pub fn quantise_position(x: f64) -> f64 {
    if x.is_nan() {
        EMERGENCY
    } else if x < 0.5 {
        RELEASE
    } else if x < MINIMUM {
        MINIMUM
    } else if x <= FULL_SERVICE {
        x
    } else if x < 2.5 {
        FULL_SERVICE
    } else {
        x.round().min(EMERGENCY)
    }
}

pub struct BrakeHandle {
    ports: Vec<PortSpec>,
    release: f64,
    minimum: f64,
    full: f64,
    position0: f64,
}

pub const BRAKE_HANDLE: Kind = Kind {
    name: "automatic_brake_handle",
    doc: "26C automatic brake valve handle. Discrete states `position` (0 release, 1 minimum reduction, \
          1-2 service zone, 2 full service, 3 suppression, 4 handle off, 5 emergency; other values snap \
          to the quadrant) and `cutoff_in` (1 cut in, 0 out). Signals: `target` (ER pressure, Pa), \
          `cut_in` (cut-off valve open), `emergency` (vent open).",
    params: &[
        param_or(
            "release_pressure",
            Dim::PRESSURE,
            90.0 * PSI_PA + ATMOSPHERE_PA,
            "ER (and pipe) pressure in release, absolute: the regulating valve's adjustment",
        ),
        param("minimum_reduction", Dim::PRESSURE, "ER reduction at minimum reduction (a difference)"),
        param("full_service_reduction", Dim::PRESSURE, "ER reduction at full service (a difference)"),
        param_or("position", Dim::NONE, RELEASE, "initial handle position, 0-5 as `position`"),
    ],
    build: |p| {
        let release = p.positive("release_pressure")?;
        let minimum = p.positive("minimum_reduction")?;
        let full = p.positive("full_service_reduction")?;
        if release <= ATMOSPHERE_PA {
            return Err(format!(
                "parameter `release_pressure` must be above atmospheric, got {:.2} psig",
                (release - ATMOSPHERE_PA) / PSI_PA
            ));
        }
        if full < minimum {
            return Err(format!(
                "parameter `full_service_reduction` ({:.2} psi) must not be below `minimum_reduction` ({:.2} psi)",
                full / PSI_PA,
                minimum / PSI_PA
            ));
        }
        if release - full <= ATMOSPHERE_PA {
            return Err(format!(
                "parameter `full_service_reduction` ({:.2} psi) must leave the full-service ER pressure above atmospheric (release {:.2} psig)",
                full / PSI_PA,
                (release - ATMOSPHERE_PA) / PSI_PA
            ));
        }
        let position0 = p.get("position");
        if !position0.is_finite() {
            return Err(format!("parameter `position` must be a number, got {position0}"));
        }
        Ok(Box::new(BrakeHandle {
            ports: vec![
                PortSpec::new("target", PortKind::Signal, PortRole::Owner),
                PortSpec::new("cut_in", PortKind::Signal, PortRole::Owner),
                PortSpec::new("emergency", PortKind::Signal, PortRole::Owner),
            ],
            release,
            minimum,
            full,
            position0: quantise_position(position0),
        }))
    },
};

impl BrakeHandle {
    /// ER target pressure (absolute) at a quantised position.
    pub fn target(&self, position: f64) -> f64 {
        if position >= HANDLE_OFF {
            ATMOSPHERE_PA
        } else if position >= FULL_SERVICE {
            // full service, and suppression (3), which reduces as full service does
            self.release - self.full
        } else if position >= MINIMUM {
            self.release - self.minimum - (position - MINIMUM) * (self.full - self.minimum)
        } else {
            self.release
        }
    }
}

impl Component for BrakeHandle {
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    /// Signals follow discrete states only.
    fn sparsity(&self) -> Option<Vec<(Out, In)>> {
        Some(Vec::new())
    }
    fn discrete_states(&self) -> Vec<DiscreteSpec> {
        vec![
            DiscreteSpec { name: "position".into(), init: self.position0 },
            DiscreteSpec { name: "cutoff_in".into(), init: 1.0 },
        ]
    }
    fn outputs(&self) -> Vec<OutputSpec> {
        vec![OutputSpec { name: "target".into(), unit: "Pa" }]
    }
    fn potentials(&self, io: &mut Io) {
        // Quantised again so that a state set without an event iteration still means a position.
        let position = quantise_position(io.discrete(0));
        let emergency = position >= EMERGENCY;
        io.set_potential(0, self.target(position));
        // Emergency closes the cut-off valve whether cut in or not, so the relay valve cannot
        // feed the venting pipe (the 26C vents "whether brake valve is cut in or out").
        io.set_potential(1, if io.discrete(1) > 0.5 && !emergency { 1.0 } else { 0.0 });
        io.set_potential(2, if emergency { 1.0 } else { 0.0 });
    }
    fn eval_outputs(&self, io: &mut Io, out: &mut [f64]) {
        out[0] = io.p(0);
    }
    /// Scenario values land here first (event iteration): snap them onto the quadrant.
    fn update_discrete(&self, io: &mut EventIo) {
        io.set_discrete(0, quantise_position(io.discrete(0)));
        io.set_discrete(1, if io.discrete(1) > 0.5 { 1.0 } else { 0.0 });
    }
}

// ---------------------------------------------------------------------------------------------
// Regulating and relay valves: one self-lapping valve, two ways of reading its target

/// Port indices of a self-lapping valve: `regulated` is held at the pressure read on `target`
/// (a signal for the regulating valve, a sensed pneumatic pressure for the relay valve).
#[derive(Clone, Copy)]
struct Ports {
    supply: usize,
    regulated: usize,
    atmosphere: usize,
    target: usize,
}

/// A self-lapping valve: `supply` -> `regulated` opens in proportion to (target - p) over `band`,
/// `regulated` -> `atmosphere` in proportion to (p - target); A3 flows through each opening.
pub struct SelfLappingValve {
    ports: Vec<PortSpec>,
    at: Ports,
    supply_area: f64,
    exhaust_area: f64,
    band: f64,
}

impl SelfLappingValve {
    /// (supply -> regulated, regulated -> atmosphere) mass flows, kg/s.
    fn flows_kg_s(&self, io: &Io) -> (f64, f64) {
        let a = self.at;
        let (p_s, p_r, p_a, target) = (io.p(a.supply), io.p(a.regulated), io.p(a.atmosphere), io.p(a.target));
        let supply = orifice_flow(self.supply_area * opening(target - p_r, self.band), p_s, p_r);
        let exhaust = orifice_flow(self.exhaust_area * opening(p_r - target, self.band), p_r, p_a);
        (supply, exhaust)
    }
}

impl Component for SelfLappingValve {
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    fn outputs(&self) -> Vec<OutputSpec> {
        vec![
            OutputSpec { name: "supply_flow".into(), unit: "kg/s" },
            OutputSpec { name: "exhaust_flow".into(), unit: "kg/s" },
        ]
    }
    /// The target only senses; the supply flow does not see the atmosphere, nor the exhaust the
    /// supply.
    fn sparsity(&self) -> Option<Vec<(Out, In)>> {
        let a = self.at;
        let mut v = Vec::new();
        for i in [a.supply, a.regulated, a.target] {
            v.push((Out::Flow(a.supply), In::Port(i)));
        }
        for i in [a.supply, a.regulated, a.atmosphere, a.target] {
            v.push((Out::Flow(a.regulated), In::Port(i)));
        }
        for i in [a.regulated, a.atmosphere, a.target] {
            v.push((Out::Flow(a.atmosphere), In::Port(i)));
        }
        Some(v)
    }
    fn flows(&self, io: &mut Io) {
        let (supply, exhaust) = self.flows_kg_s(io);
        io.add_flow(self.at.supply, supply);
        io.add_flow(self.at.regulated, exhaust - supply);
        io.add_flow(self.at.atmosphere, -exhaust);
    }
    fn eval_outputs(&self, io: &mut Io, out: &mut [f64]) {
        let (supply, exhaust) = self.flows_kg_s(io);
        out[0] = supply;
        out[1] = exhaust;
    }
}

pub const REGULATING_VALVE: Kind = Kind {
    name: "regulating_valve",
    doc: "Self-lapping regulating valve holding `reservoir` at the `target` signal (Pa): charges from \
          `supply` through `charging_area` when below, exhausts to `atmosphere` through `exhaust_area` \
          when above, each opening in proportion to the error over `band`. Flow law A3.",
    params: &[
        param("charging_area", Dim::AREA, "supply-to-reservoir area, fully open"),
        param("exhaust_area", Dim::AREA, "reservoir-to-atmosphere area (the service-rate choke), fully open"),
        param_or("band", Dim::PRESSURE, 0.5 * PSI_PA, "pressure error at which a passage is fully open"),
    ],
    build: |p| {
        Ok(Box::new(SelfLappingValve {
            ports: vec![
                PortSpec::new("supply", PortKind::Pneumatic, PortRole::Flow),
                PortSpec::new("reservoir", PortKind::Pneumatic, PortRole::Flow),
                PortSpec::new("atmosphere", PortKind::Pneumatic, PortRole::Flow),
                PortSpec::new("target", PortKind::Signal, PortRole::Sense),
            ],
            at: Ports { supply: 0, regulated: 1, atmosphere: 2, target: 3 },
            supply_area: p.non_negative("charging_area")?,
            exhaust_area: p.non_negative("exhaust_area")?,
            band: p.positive("band")?,
        }))
    },
};

pub const RELAY_VALVE: Kind = Kind {
    name: "relay_valve",
    doc: "Self-lapping relay valve: `pipe` follows the pressure sensed at `control` (the ER). Supply \
          (`supply` -> `pipe`) opens in proportion to (p_control - p_pipe) over `band`, exhaust \
          (`pipe` -> `atmosphere`) to (p_pipe - p_control), up to their maximum areas. Flow law A3.",
    params: &[
        param("supply_area", Dim::AREA, "supply-to-pipe area, fully open"),
        param("exhaust_area", Dim::AREA, "pipe-to-atmosphere area, fully open"),
        param_or("band", Dim::PRESSURE, PSI_PA, "pressure error at which a passage is fully open"),
    ],
    build: |p| {
        Ok(Box::new(SelfLappingValve {
            ports: vec![
                PortSpec::new("supply", PortKind::Pneumatic, PortRole::Flow),
                PortSpec::new("control", PortKind::Pneumatic, PortRole::Sense),
                PortSpec::new("pipe", PortKind::Pneumatic, PortRole::Flow),
                PortSpec::new("atmosphere", PortKind::Pneumatic, PortRole::Flow),
            ],
            at: Ports { supply: 0, regulated: 2, atmosphere: 3, target: 1 },
            supply_area: p.non_negative("supply_area")?,
            exhaust_area: p.non_negative("exhaust_area")?,
            band: p.positive("band")?,
        }))
    },
};
