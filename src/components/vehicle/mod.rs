//! Vehicle components for longitudinal train dynamics (thesis chapters 4-5, SPEC section 2): the
//! car body moving along the track's arc length, and the coupler with its draft gears (or end-of-car cushioning units) between two bodies; the locomotive's traction, dynamic brake,
//! control stand, brake valve and distributed-power radio. A body owns a mechanical net whose
//! potential is its position s along the track and whose flow is force: couplers and traction
//! units put forces into it, and the body integrates Newton's law with the sum. Its velocity is a
//! signal the couplers and traction units read.

mod car_body;
mod coupler;
pub mod cushioning;
pub mod locomotive;

use super::{In, Io, Kind, Out};

/// The ports of a force element between two flanges (a draft gear, an end-of-car cushioning
/// unit), whose law reads the flanges' positions and the two bodies' velocities.
#[derive(Clone, Copy)]
struct FlangePorts {
    front: usize,
    rear: usize,
    front_velocity: usize,
    rear_velocity: usize,
}

impl FlangePorts {
    /// Both forces read all four ports.
    fn sparsity(self) -> Vec<(Out, In)> {
        let inputs = [self.front, self.rear, self.front_velocity, self.rear_velocity];
        [self.front, self.rear].into_iter().flat_map(|o| inputs.map(|i| (Out::Flow(o), In::Port(i)))).collect()
    }

    /// The extension d = s_front - s_rear and the element's deflection rate, `rate_share` of the
    /// bodies' relative velocity (coupler.rs, "Deflection rate").
    fn extension_and_rate(self, io: &Io, rate_share: f64) -> (f64, f64) {
        (io.p(self.front) - io.p(self.rear), rate_share * (io.p(self.front_velocity) - io.p(self.rear_velocity)))
    }
}

pub static KINDS: &[Kind] = &[
    car_body::car_body::KIND,
    coupler::draft_gear::KIND,
    coupler::knuckle::KIND,
    cushioning::eoc_cushioning_unit::KIND,
    locomotive::locomotive_control_stand::KIND,
    locomotive::locomotive_traction::KIND,
    locomotive::locomotive_brake_valve::KIND,
    locomotive::ecp_locomotive_brake_valve::KIND,
    locomotive::dp_radio::KIND,
];
