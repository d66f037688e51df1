//! ECP brake components (AAR S-4200; thesis sections 2.3 and 3): the head-end unit that issues
//! the train brake command, the trainline that carries it, the car control device (CCD) that
//! drives the manifold's solenoids, and the solenoid charging valve of continuous recharge.
//! The manifold valves themselves are composites in `library/ecp.yaml`.

mod ccd;
mod charging_valve;
mod failsafe;
mod head_end;

pub use ccd::CarControlDevice;

use super::Kind;

pub static KINDS: &[Kind] = &[
    head_end::HEAD_END_UNIT,
    head_end::TRAINLINE,
    ccd::CAR_CONTROL_DEVICE,
    charging_valve::SOLENOID_VALVE,
    failsafe::END_OF_TRAIN_DEVICE,
    failsafe::ECP_NETWORK,
];
