//! Discrete events are located, not stepped across: the CCD's charging valve closes when the
//! auxiliary reservoir crosses the recharge threshold (a zero crossing), so the reservoir ends
//! at the threshold to within the event-time tolerance times its charging rate, far closer than
//! one integration step would land.

mod common;
use common::temp_model;
use consist::model::Scenario;
use consist::solver::{simulate, Options};
use consist::units::{psig_to_pa, PSI_PA};

#[test]
fn charging_stops_exactly_at_the_recharge_threshold() {
    // The library files are found in the crate's library/ (README, "Library search").
    let model = temp_model(
        "charge.yaml",
        r#"
library: [pneumatic.yaml, ecp.yaml]
components:
  pipe: {kind: supply, pressure: "100 psig"}
  aux: {kind: auxiliary_reservoir, p0: "80 psig"}
  em: {kind: emergency_reservoir}
  cylinder: {kind: reservoir, volume: "15 L", p0: "0 psig"}
  charge: {kind: solenoid_valve, area: "0.0201 cm2", check: 1}
  ccd: {kind: ecp_car_control_device}
  zero: {kind: signal_source, value: 0}
  eot: {kind: end_of_train_device}
connections:
  - [pipe.port, charge.a, ccd.brake_pipe]
  - [charge.b, aux.port, ccd.auxiliary]
  - [em.port, ccd.emergency]
  - [cylinder.port, ccd.cylinder]
  - [zero.out, ccd.tbc, ccd.critical_loss]
  - [eot.beacon, ccd.beacon]
  - [ccd.charge_auxiliary, charge.command]
"#,
    );
    let path = &model.path;
    let (_flat, sys) = consist::load_system(path).unwrap();
    let run =
        simulate(&sys, &Scenario::plain("charge", 30.0, 0.5).plan(&sys).unwrap(), &Options::default(), &mut |_| {})
            .unwrap();
    let p = run.output(&sys, "aux.p").unwrap();
    let threshold = psig_to_pa(90.0); // recharge_threshold in library/ecp.yaml
    let last = *p.last().unwrap();
    // The reservoir charged (from 80 psig) and stopped at the threshold.
    assert!(p.iter().any(|v| *v < psig_to_pa(85.0)));
    // Charging rate at the threshold is about 2.5 kPa/s; the event time tolerance is 1e-4 s.
    println!("aux ended {:.2} Pa from the threshold", last - threshold);
    assert!(
        (last - threshold).abs() < 20.0,
        "aux ended at {:.4} psig, threshold 90 psig (off by {:.1} Pa)",
        (last - psig_to_pa(0.0)) / PSI_PA,
        last - threshold
    );
    // And it stays there: the valve is shut and the check valve holds.
    let k = run.times.iter().position(|&t| t >= 25.0).unwrap();
    assert!((p[k] - last).abs() < 1e-6 * last);
}
