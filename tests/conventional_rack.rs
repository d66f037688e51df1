//! Fifty conventional cars on the 7500 ft rack behind the 26C brake valve
//! (`models/conventional_rack_50.yaml`): a full-service reduction runs down the pipe car by car,
//! no faster than the isothermal sound speed sqrt(Rg Θ) (the frictionless limit of eq. 1-11) and
//! within the published service propagation speeds (150-250 m/s, REFERENCES.md) up to that
//! limit; no car goes to emergency in service; the release reaches every car.

mod common;
use common::*;

const SERVICE: f64 = 1.0;
const EMERGENCY: f64 = 3.0;

#[test]
fn full_service_runs_down_the_rack_and_releases() {
    let (flat, sys) = load(&repo("models/conventional_rack_50.yaml"));
    let mut sc = scenario(&flat, "default");
    sc.record = None; // every state and discrete state, for the valves' modes
    let t_apply = sc.commands[0].at_s;
    let t_release = sc.commands[1].at_s;
    let run = simulate(&sys, &sc);
    let c = (RG * THETA).sqrt();
    let sample = run.times[1] - run.times[0];

    let mut onsets = Vec::new();
    for car in 0..50 {
        let k = sys.discrete().names().iter().position(|n| *n == format!("car[{car}].control_valve.mode")).unwrap();
        assert!(run.discrete.iter().all(|d| d[k] != EMERGENCY), "car {car} went to emergency in a service application");
        let onset = run.times.iter().zip(&run.discrete).find(|(_, d)| d[k] == SERVICE).map(|(t, _)| *t);
        let onset = onset.unwrap_or_else(|| panic!("car {car} never applied"));
        // Distance from the brake valve (pipe end a) to the car's tap: 75 ft + 150 ft per car.
        let x = (75.0 + 150.0 * car as f64) * 0.3048;
        assert!(
            onset - t_apply >= x / c - sample,
            "car {car} applied {:.2} s after the handle moved, before a sound wave could arrive ({:.2} s)",
            onset - t_apply,
            x / c
        );
        onsets.push((x, onset));
    }
    let (first, last) = (onsets[0], onsets[49]);
    let speed = (last.0 - first.0) / (last.1 - first.1);
    println!("service propagation car 0 -> car 49: {speed:.0} m/s (sound speed {c:.0} m/s)");
    assert!((150.0..=c).contains(&speed), "service propagation {speed:.0} m/s");

    // The release reaches every car: each cylinder falls below 5 psig by the end, the rear last.
    let end = run.times.len() - 1;
    let below = |car: usize| {
        let p = run.output(&sys, &format!("car[{car}].brake_cylinder.p")).unwrap();
        run.times.iter().zip(&p).find(|(t, p)| **t > t_release && **p < psig(5.0)).map(|(t, _)| *t)
    };
    for car in 0..50 {
        assert!(below(car).is_some(), "car {car} still applied at {:.0} s", run.times[end]);
    }
    assert!(below(0).unwrap() < below(49).unwrap(), "the head car should release first");
}

/// An emergency from the brake valve: quick action carries it to every car, at about the sound
/// speed and never ahead of it, and every cylinder reaches the emergency pressure of the single
/// car (both reservoirs equalised into the cylinder, about 20 % above full service).
#[test]
fn emergency_runs_down_the_rack_by_quick_action() {
    let (flat, sys) = load(&repo("models/conventional_rack_50.yaml"));
    let mut sc = scenario(&flat, "emergency");
    sc.record = None;
    let t_cmd = sc.commands[0].at_s;
    let run = simulate(&sys, &sc);
    let c = (RG * THETA).sqrt();
    let sample = run.times[1] - run.times[0];
    let mut trips = Vec::new();
    for car in 0..50 {
        let k = sys.discrete().names().iter().position(|n| *n == format!("car[{car}].control_valve.mode")).unwrap();
        let trip = run.times.iter().zip(&run.discrete).find(|(_, d)| d[k] == EMERGENCY).map(|(t, _)| *t);
        let trip = trip.unwrap_or_else(|| panic!("car {car} never went to emergency"));
        let x = (75.0 + 150.0 * car as f64) * 0.3048;
        assert!(
            trip - t_cmd >= x / c - sample,
            "car {car} tripped {:.3} s after the command, ahead of sound ({:.3} s)",
            trip - t_cmd,
            x / c
        );
        trips.push((x, trip));
    }
    let speed = (trips[49].0 - trips[0].0) / (trips[49].1 - trips[0].1);
    println!("emergency propagation car 0 -> car 49: {speed:.0} m/s (sound speed {c:.0} m/s)");
    assert!(speed > 0.8 * c && speed <= 1.02 * c, "emergency propagation {speed:.0} m/s");
    let end = run.times.len() - 1;
    for car in [0, 25, 49] {
        let p = (run.output(&sys, &format!("car[{car}].brake_cylinder.p")).unwrap()[end] - PA) / PSI;
        assert!((p - 76.8).abs() <= 2.0, "car {car}: emergency cylinder {p:.2} psig");
    }
}
