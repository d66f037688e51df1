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

/// tanh(x), the smooth sign of the vehicles' laws (a gear's loading/unloading switch, the
/// standstill of resistance and brake forces), by one `exp`: `f64::tanh` (glibc's, an `expm1`
/// and a division) was a fifth of an evaluation of the car bodies' rows, and this is about
/// half its cost. Within 3e-16 of `f64::tanh` in absolute terms (`tests::tanh_is_libms`);
/// these laws multiply it by a force, so the relative accuracy it gives up near 0 is not seen.
#[inline]
pub fn tanh(x: f64) -> f64 {
    let a = x.abs();
    // 1 - tanh(19.1) = 2 e^-38.2 is below half an ulp of 1.
    if a > 19.1 {
        return 1.0f64.copysign(x);
    }
    (1.0 - 2.0 / ((2.0 * a).exp() + 1.0)).copysign(x)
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

#[cfg(test)]
mod tests {
    #[test]
    fn tanh_is_libms() {
        let mut worst: f64 = 0.0;
        for k in -400_000..=400_000 {
            let x = k as f64 * 6.1e-5; // -24.4 .. 24.4, through the cut at 19.1
            let (ours, libm) = (super::tanh(x), x.tanh());
            worst = worst.max((ours - libm).abs());
            assert_eq!(ours, -super::tanh(-x), "odd at {x}");
        }
        assert!(worst <= 3e-16, "largest difference {worst:e}");
        assert_eq!(super::tanh(0.0), 0.0);
        assert_eq!(super::tanh(1e300), 1.0);
        assert_eq!(super::tanh(f64::NEG_INFINITY), -1.0);
        assert!(super::tanh(f64::NAN).is_nan());
    }
}
