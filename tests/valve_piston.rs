//! Quasi-static valve piston (thesis eq. 24-25, 35, Table 2): the stroke clamps at 0 and at
//! x_max, follows eq. 25 in between, and the passage area is πDx.

mod common;
use common::*;
use std::f64::consts::PI;

// Table 2 (vent, auxiliary and emergency valves), SI.
const S_UPPER: f64 = 0.5e-4;
const S_LOWER: f64 = 0.085e-4;
const K: f64 = 3500.0;
const X_MAX: f64 = 0.15e-2;
const D_PASSAGE: f64 = 0.5e-2;

fn eq25(p_u: f64, p_m: f64, p_l: f64, s_m: f64, preload: f64) -> f64 {
    ((p_u * S_UPPER - p_m * s_m - p_l * S_LOWER - preload) / K).clamp(0.0, X_MAX)
}

#[test]
fn ecp_valve_model_clamps_at_both_stops() {
    let (flat, sys) = load(&repo("models/ecp_valve.yaml"));
    // The thesis gives no middle area or preload: read the library's choice, check the rest
    // against Table 2.
    let piston = &flat.instances[flat.instance_index("valve.piston").unwrap()].params;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    assert!(close(piston.get("upper_area"), S_UPPER) && close(piston.get("lower_area"), S_LOWER));
    assert!(close(piston.get("spring_rate"), K) && close(piston.get("max_stroke"), X_MAX));
    let (s_m, preload) = (piston.get("middle_area"), piston.get("preload"));

    let run = simulate(&sys, &scenario(&flat, "default"));
    let x = series(&run, &sys, "valve.piston.x");
    let pu = series(&run, &sys, "valve.chamber.p");
    let paux = series(&run, &sys, "auxiliary_reservoir.p");
    let area = series(&run, &sys, "valve.passage.area");
    let prec = series(&run, &sys, "receiver.p");
    let (mut n_closed, mut n_open, mut n_after) = (0, 0, 0);
    let mut worst_eq25: f64 = 0.0;
    let mut t_full = f64::NAN;
    for (k, &t) in run.times.iter().enumerate() {
        assert!(x[k] >= 0.0 && x[k] <= X_MAX * (1.0 + 1e-12), "t = {t}: stroke {} outside [0, x_max]", x[k]);
        // eq. 25 at the sample's own pressures (middle face at atmosphere)
        let xe = eq25(pu[k], PA, paux[k], s_m, preload);
        worst_eq25 = worst_eq25.max((x[k] - xe).abs());
        assert!((x[k] - xe).abs() < 1e-9 * X_MAX, "t = {t}: stroke {} vs eq. 25 {xe}", x[k]);
        assert!((area[k] - PI * D_PASSAGE * x[k]).abs() <= 1e-12 * PI * D_PASSAGE * X_MAX, "passage area at t = {t}");
        if t <= 0.5 {
            assert!(x[k].abs() < 1e-15, "t = {t}: stroke {} before the command", x[k]);
            n_closed += 1;
        }
        if t_full.is_nan() && x[k] >= X_MAX * (1.0 - 1e-12) {
            t_full = t;
        }
        if (0.6..=3.0).contains(&t) {
            assert!((x[k] - X_MAX).abs() < 1e-12, "t = {t}: energised stroke {} is not x_max", x[k]);
            n_open += 1;
        }
        if t >= 3.1 {
            assert!(x[k].abs() < 1e-15, "t = {t}: stroke {} after de-energising", x[k]);
            n_after += 1;
        }
    }
    println!(
        "ecp_valve: stroke 0 on {n_closed} samples before 0.5 s, x_max on {n_open} samples while energised (full from t = {t_full} s), 0 on {n_after} samples after 3.1 s; worst |x - eq.25| {worst_eq25:.2e} m"
    );
    assert!(n_closed > 50 && n_open > 400 && n_after > 300);
    assert!(t_full > 0.5 && t_full < 0.6);
    // The receiver gains air only while the passage is open.
    assert!((at(&run, &prec, 0.5) - at(&run, &prec, 0.0)).abs() < 1e-6);
    assert!(at(&run, &prec, 3.0) > at(&run, &prec, 0.5) + 1e5);
    assert!((at(&run, &prec, 5.0) - at(&run, &prec, 3.2)).abs() < 1e-6 * at(&run, &prec, 5.0));
}

const VALVE: &str = r#"
name: interior_stroke
components:
  src: {kind: supply, pressure: "10 psig"}
  air: {kind: atmosphere}
  cmd: {kind: signal_source, value: 1}
  pilot: {kind: solenoid_pilot, supply_area: "0.0314 cm2", exhaust_area: "0.0314 cm2"}
  chamber: {kind: chamber, initial_volume: "7.6 cm3", area: "0.5 cm2"}
  piston:
    kind: valve_piston
    upper_area: "0.5 cm2"
    middle_area: "0.415 cm2"
    lower_area: "0.085 cm2"
    spring_rate: "3500 N/m"
    preload: "0.5 N"
    max_stroke: "0.15 cm"
  passage: {kind: valve_passage, diameter: "0.5 cm", max_stroke: "0.15 cm"}
  receiver: {kind: reservoir, volume: "2 L"}
connections:
  - [src.port, pilot.supply, piston.lower, passage.a]
  - [air.port, pilot.exhaust, piston.middle]
  - [cmd.out, pilot.command]
  - [pilot.outlet, chamber.port, piston.upper]
  - [piston.stroke, chamber.stroke, passage.stroke]
  - [passage.b, receiver.port]
scenarios:
  default:
    duration: "10 s"
    sample: "0.01 s"
    events:
      - {at: "2 s", set: {src.pressure: "5 psig"}}
      - {at: "4 s", set: {src.pressure: "15 psig"}}
      - {at: "6 s", set: {src.pressure: "25 psig"}}
      - {at: "8 s", set: {cmd.value: 0}}
"#;

#[test]
fn interior_equilibrium_matches_eq25() {
    let m = temp_model("valve.yaml", VALVE);
    let (flat, sys) = load(&m.path);
    let run = simulate(&sys, &scenario(&flat, "default"));
    let x = series(&run, &sys, "piston.x");
    let pu = series(&run, &sys, "chamber.p");
    const S_M: f64 = 0.415e-4;
    const L: f64 = 0.5;
    for &(t, g, interior) in
        &[(1.99, 10.0, true), (3.99, 5.0, true), (5.99, 15.0, true), (7.99, 25.0, false), (9.99, 25.0, false)]
    {
        let ps = psig(g);
        let energised = t < 8.0;
        // steady state: the pilot chamber at the supply pressure when energised, vented when not
        let p_chamber = if energised { ps } else { PA };
        assert!((at(&run, &pu, t) - p_chamber).abs() < 1e-5 * p_chamber, "t = {t}: chamber {}", at(&run, &pu, t));
        let xe = eq25(p_chamber, PA, ps, S_M, L);
        let xs = at(&run, &x, t);
        println!("t = {t}: supply {g} psig, stroke {xs:.6e} m, eq. 25 {xe:.6e} m");
        assert!((xs - xe).abs() < 1e-6 * X_MAX, "t = {t}: stroke {xs} vs eq. 25 {xe}");
        if interior {
            assert!(xe > 0.05 * X_MAX && xe < 0.95 * X_MAX, "case meant to be interior: {xe}");
        }
    }
    // hand value: at 10 psig, x = (68 947.57 Pa * 0.415 cm2 - 0.5 N) / 3500 N/m = 0.6746 mm
    assert!((at(&run, &x, 1.99) - 0.6746e-3).abs() < 1e-7);
    assert!((at(&run, &x, 7.99) - X_MAX).abs() < 1e-12, "25 psig drives the piston to its stop");
    assert!(at(&run, &x, 9.99).abs() < 1e-15, "vented pilot: piston back at rest");
}
