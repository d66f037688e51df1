//! ECP car: the cylinder follows the train brake command within the S-4200 tolerance, emergency
//! gives 120 % of full service, and de-energised solenoids leak no air.

mod common;
use common::temp_model;
use consist::model::Scenario;
use consist::solver::{simulate, Options};
use consist::units::{pa_to_psig, psig_to_pa};
use std::path::Path;

/// `models/ecp_single_car.yaml` with text replacements (each must apply), loaded from a
/// temporary directory (which the caller keeps alive while it uses the model).
fn single_car_variant(
    replacements: &[(&str, &str)],
) -> (tempfile::TempDir, consist::model::FlatModel, consist::system::System) {
    let lib = Path::new(env!("CARGO_MANIFEST_DIR")).join("library");
    let mut text = std::fs::read_to_string(model("ecp_single_car.yaml")).unwrap().replace(
        "library: [pneumatic.yaml, ecp.yaml]",
        &format!("library: [\"{0}/pneumatic.yaml\", \"{0}/ecp.yaml\"]", lib.display()),
    );
    for (from, to) in replacements {
        assert!(text.contains(from), "`{from}` is not in the model any more; update this test");
        text = text.replace(from, to);
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("variant.yaml");
    std::fs::write(&path, text).unwrap();
    let (flat, sys) = consist::load_system(&path).unwrap();
    (dir, flat, sys)
}

fn model(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name)
}

#[test]
fn single_car_follows_a_command_staircase() {
    let (flat, sys) = consist::load_system(&model("ecp_single_car.yaml")).unwrap();
    let sc = flat.scenarios.iter().find(|s| s.name == "default").unwrap().clone();
    let run = simulate(&sys, &sc.plan(&sys).unwrap(), &Options::default(), &mut |_| {}).unwrap();
    let p = run.output(&sys, "car.brake_cylinder.p").unwrap();
    // (command time, TBC %) from the scenario; the target is TBC % of 64 psig.
    let steps: Vec<(f64, f64)> = sc.commands.iter().map(|c| (c.at_s, c.value)).collect();
    let mut checked = 0;
    for (k, &(t0, tbc)) in steps.iter().enumerate() {
        let t1 = steps.get(k + 1).map(|s| s.0).unwrap_or(sc.duration_s);
        let target = 64.0 * tbc / 100.0;
        // Settled: the last 3 s of each step.
        for (i, &t) in run.times.iter().enumerate() {
            if t >= t1 - 3.0 && t < t1 - 1e-9 {
                let err = pa_to_psig(p[i]) - if tbc >= 120.0 { 76.8 } else { target };
                // A zero command is a full release: below 5 psig, as S-4200's release criterion.
                if tbc == 0.0 {
                    assert!(pa_to_psig(p[i]) < 5.0, "t = {t}: released cylinder at {} psig", pa_to_psig(p[i]));
                } else {
                    assert!(
                        err.abs() <= 2.0,
                        "t = {t}: TBC {tbc} %, cylinder {:.2} psig, error {err:.2} psi (step from {t0} s)",
                        pa_to_psig(p[i])
                    );
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 100, "too few settled samples checked: {checked}");
}

#[test]
fn emergency_gives_120_percent_of_full_service() {
    let (flat, sys) = consist::load_system(&model("ecp_single_car.yaml")).unwrap();
    let mut sc = flat.scenarios[0].clone();
    sc.commands.retain(|c| c.value >= 120.0);
    sc.commands[0].at_s = 1.0;
    sc.duration_s = 20.0;
    let run = simulate(&sys, &sc.plan(&sys).unwrap(), &Options::default(), &mut |_| {}).unwrap();
    let p = run.output(&sys, "car.brake_cylinder.p").unwrap();
    let final_psig = pa_to_psig(*p.last().unwrap());
    assert!((final_psig - 76.8).abs() <= 2.0, "emergency cylinder pressure {final_psig:.2} psig, expected 76.8 +- 2");
    // Both reservoirs fed the cylinder: the emergency reservoir fell from 90 psig.
    let em = run.output(&sys, "car.emergency_reservoir.p").unwrap();
    let em_min = em.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        pa_to_psig(em_min) < 89.0,
        "emergency reservoir never supplied the cylinder (min {:.2} psig)",
        pa_to_psig(em_min)
    );
}

/// A manifold with all four solenoids de-energised: the pilots vent, the pistons sit on their
/// seats, and no air moves between the reservoirs, the cylinder and the atmosphere.
#[test]
fn de_energised_manifold_leaks_no_air() {
    // The library files are found in the crate's library/ (README, "Library search").
    let model = temp_model(
        "manifold.yaml",
        r#"
library: [pneumatic.yaml, ecp.yaml]
components:
  aux: {kind: auxiliary_reservoir}
  em: {kind: emergency_reservoir}
  cylinder: {kind: freight_brake_cylinder, p0: "30 psig"}
  control_port: {kind: reservoir, volume: "0.1 L", p0: "30 psig"}
  atmosphere: {kind: atmosphere}
  off: {kind: signal_source, value: 0}
  vent: {kind: ecp_manifold_valve}
  application: {kind: ecp_manifold_valve}
  emergency: {kind: ecp_manifold_valve}
  cutout: {kind: ecp_cutout_valve}
connections:
  - [aux.port, application.inlet, vent.supply, vent.lower, application.supply, application.lower, emergency.supply, emergency.lower, cutout.supply, cutout.lower]
  - [em.port, emergency.inlet]
  - [cylinder.port, application.outlet, emergency.outlet, vent.inlet, cutout.outlet]
  - [control_port.port, cutout.inlet]
  - [atmosphere.port, vent.outlet, vent.atmosphere, vent.middle, application.atmosphere, application.middle, emergency.atmosphere, emergency.middle, cutout.atmosphere, cutout.middle]
  - [off.out, vent.command, application.command, emergency.command, cutout.command]
"#,
    );
    let path = &model.path;
    let (_flat, sys) = consist::load_system(path).unwrap();
    let sc = Scenario::plain("hold", 60.0, 0.5);
    let run = simulate(&sys, &sc.plan(&sys).unwrap(), &Options::default(), &mut |_| {}).unwrap();
    for (name, p_expected) in
        [("aux.p", psig_to_pa(90.0)), ("em.p", psig_to_pa(90.0)), ("cylinder.p", psig_to_pa(30.0))]
    {
        let p = run.output(&sys, name).unwrap();
        for v in &p {
            assert!((v - p_expected).abs() < 1e-6 * p_expected, "{name} moved to {v} Pa from {p_expected} Pa");
        }
    }
    // The pistons rest on their seats.
    for valve in ["vent.piston.x", "application.piston.x", "emergency.piston.x"] {
        let x = run.output(&sys, valve).unwrap();
        assert!(x.iter().all(|v| *v == 0.0), "{valve} lifted: {:?}", x.iter().copied().fold(0.0, f64::max));
    }
}

/// Fail-safe: the end-of-train device falls silent at 10.5 s. Its last beacon was at 10 s, so the
/// third missed beacon is due at 13 s and the CCD declares the loss half a period later, 13.5 s;
/// until then the brake stays released, afterwards it reaches emergency within the S-4200 10 s.
#[test]
fn silent_end_of_train_device_brings_emergency_after_three_missed_beacons() {
    let (flat, sys) = consist::load_system(&model("ecp_single_car.yaml")).unwrap();
    let sc = flat.scenarios.iter().find(|s| s.name == "eot_failure").unwrap().clone();
    let silent_at = sc.commands[0].at_s;
    let (period, missed) = (1.0, 3.0);
    let detected_at = (silent_at / period).floor() * period + (missed + 0.5) * period;
    let run = simulate(&sys, &sc.plan(&sys).unwrap(), &Options::default(), &mut |_| {}).unwrap();
    let p = run.output(&sys, "car.brake_cylinder.p").unwrap();
    for (k, &t) in run.times.iter().enumerate() {
        let psig = pa_to_psig(p[k]);
        if t < detected_at - 1e-9 {
            assert!(psig < 0.5, "t = {t}: brake applied ({psig:.2} psig) before the loss was due at {detected_at} s");
        }
        if t >= detected_at + 10.0 {
            assert!((psig - 76.8).abs() <= 2.0, "t = {t}: {psig:.2} psig, expected emergency 76.8 +- 2");
        }
    }
    // It did apply, right after the deadline.
    let k = run.times.iter().position(|&t| t >= detected_at + 0.5).unwrap();
    assert!(pa_to_psig(p[k]) > 1.0, "no application 0.5 s after the loss at {detected_at} s");
}

/// The network broadcasts critical loss only when the quorum (the reporting CCD and two others)
/// agree: two reports are not enough, three are.
#[test]
fn critical_loss_needs_a_quorum_of_three() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("network.yaml");
    std::fs::write(
        &path,
        r#"
components:
  report: {kind: signal_source, value: 0, count: 4}
  network: {kind: ecp_network, cars: 4}
  heu: {kind: head_end_unit}
connections:
  - for: i in 0..4
    connect: ["report[{i}].out", "network.loss[{i}]"]
  - [network.critical_loss, heu.critical_loss]
scenarios:
  default:
    duration: "3 s"
    sample: "0.5 s"
    events:
      - {at: "1 s", set: {"report[0].value": 1, "report[1].value": 1}}
      - {at: "2 s", set: {"report[3].value": 1}}
"#,
    )
    .unwrap();
    let (flat, sys) = consist::load_system(&path).unwrap();
    let sc = flat.scenarios[0].clone();
    // The scenario runs (its targets resolve); then the same steps are replayed on the discrete
    // states directly, where the network's decision can be read.
    let run = simulate(&sys, &sc.plan(&sys).unwrap(), &Options::default(), &mut |_| {}).unwrap();
    assert_eq!(run.t_end, 3.0);
    let k_command = sys.discrete_index("heu.tbc_percent").unwrap();
    let k_critical = sys.discrete_index("network.critical_loss").unwrap();
    let mut d = sys.discrete().initial().to_vec();
    let mut ws = sys.workspace();
    let y = sys.states().initial().to_vec();
    // Two reports: no broadcast.
    d[sys.discrete_index("report[0].value").unwrap()] = 1.0;
    d[sys.discrete_index("report[1].value").unwrap()] = 1.0;
    sys.update_discrete(&mut ws, 1.0, &y, &mut d).unwrap();
    assert_eq!(d[k_critical], 0.0);
    assert_eq!(d[k_command], 0.0);
    // A third: critical loss, and the head end commands emergency (120 %).
    d[sys.discrete_index("report[3].value").unwrap()] = 1.0;
    sys.update_discrete(&mut ws, 2.0, &y, &mut d).unwrap();
    assert_eq!(d[k_critical], 1.0);
    assert_eq!(d[k_command], 120.0);
}

/// The trainline delivers the command after its latency: with 0.5 s the cylinder stays released
/// until 1.5 s for a command at 1 s, and then applies.
#[test]
fn trainline_latency_delays_the_application() {
    let (_dir, flat, sys) =
        single_car_variant(&[("trainline: {kind: trainline}", "trainline: {kind: trainline, latency: \"0.5 s\"}")]);
    let mut sc = flat.scenarios.iter().find(|s| s.name == "default").unwrap().clone();
    sc.duration_s = 4.0;
    sc.commands.retain(|c| c.at_s < 4.0);
    let command_at = sc.commands[0].at_s;
    let run = simulate(&sys, &sc.plan(&sys).unwrap(), &Options::default(), &mut |_| {}).unwrap();
    let p = run.output(&sys, "car.brake_cylinder.p").unwrap();
    for (k, &t) in run.times.iter().enumerate() {
        if t < command_at + 0.5 - 1e-9 {
            assert!(
                pa_to_psig(p[k]) < 0.05,
                "t = {t}: applied before the command arrived ({:.3} psig)",
                pa_to_psig(p[k])
            );
        }
    }
    let k = run.times.iter().position(|&t| t >= command_at + 1.5).unwrap();
    assert!(pa_to_psig(p[k]) > 5.0, "not applied 1 s after delivery: {:.3} psig", pa_to_psig(p[k]));
}

/// A cut-out car (`ecp_mode: 0`) ignores the trainline: its cylinder stays released and its
/// auxiliary reservoir keeps its air, while the command goes to 100 %.
#[test]
fn cut_out_car_does_not_brake() {
    let (_dir, flat, sys) = single_car_variant(&[("car: {kind: ecp_car}", "car: {kind: ecp_car, ecp_mode: 0}")]);
    let mut sc = flat.scenarios.iter().find(|s| s.name == "default").unwrap().clone();
    sc.duration_s = 40.0;
    sc.commands.retain(|c| c.at_s < 40.0);
    assert!(sc.commands.iter().any(|c| c.value >= 100.0));
    let run = simulate(&sys, &sc.plan(&sys).unwrap(), &Options::default(), &mut |_| {}).unwrap();
    let p = run.output(&sys, "car.brake_cylinder.p").unwrap();
    let aux = run.output(&sys, "car.auxiliary_reservoir.p").unwrap();
    assert!(
        p.iter().all(|v| pa_to_psig(*v) < 0.01),
        "cut-out car braked: max {:.3} psig",
        p.iter().map(|v| pa_to_psig(*v)).fold(f64::MIN, f64::max)
    );
    assert!(aux.iter().all(|v| (pa_to_psig(*v) - 90.0).abs() < 0.01), "auxiliary reservoir moved");
}

/// A brake-pipe emergency vent applies emergency on an ECP car too (SPEC section 2): the pipe,
/// here a 100 L volume at 90 psig, is vented at 2 s; once it falls below the CCD's
/// 45 psig threshold the car applies emergency without any trainline command.
#[test]
fn pipe_vent_applies_emergency_without_a_command() {
    let (_dir, flat, sys) = single_car_variant(&[
        (
            "brake_pipe: {kind: supply, pressure: \"90 psig\"}",
            "brake_pipe: {kind: reservoir, volume: \"100 L\", p0: \"90 psig\"}\n  vent: {kind: orifice, area: \"1 cm2\", open: 0}\n  outside: {kind: atmosphere}",
        ),
        ("  - [brake_pipe.port, car.brake_pipe]", "  - [brake_pipe.port, car.brake_pipe, vent.a]\n  - [vent.b, outside.port]"),
    ]);
    let mut sc = flat.scenarios.iter().find(|s| s.name == "default").unwrap().clone();
    sc.duration_s = 20.0;
    sc.commands.clear(); // no brake command at all
    let mut open = sc.clone();
    open.commands = vec![consist::model::Command {
        at_s: 2.0,
        target: "vent.open".into(),
        value: 1.0,
        origin: flat.scenarios[0].commands[0].origin.clone(),
    }];
    let run = simulate(&sys, &open.plan(&sys).unwrap(), &Options::default(), &mut |_| {}).unwrap();
    let pipe = run.output(&sys, "brake_pipe.p").unwrap();
    let cyl = run.output(&sys, "car.brake_cylinder.p").unwrap();
    let k45 = pipe.iter().position(|p| pa_to_psig(*p) < 45.0).expect("the pipe never fell below 45 psig");
    let t45 = run.times[k45];
    for (p, t) in cyl.iter().zip(&run.times).take(k45.saturating_sub(1)) {
        assert!(pa_to_psig(*p) < 0.05, "t = {t}: applied before the pipe reached 45 psig");
    }
    let final_psig = pa_to_psig(*cyl.last().unwrap());
    println!("pipe below 45 psig at {t45:.2} s, cylinder ends at {final_psig:.2} psig");
    assert!(
        (final_psig - 76.8).abs() <= 2.0,
        "after the vent (pipe below 45 psig at {t45:.2} s) the cylinder holds only {final_psig:.2} psig"
    );
}

/// `overrides` changes some instances of a repeated part: car 1 of three is cut out and stays
/// released while the others apply full service.
#[test]
fn overrides_cut_out_one_car_of_a_repeated_set() {
    // The library files are found in the crate's library/ (README, "Library search").
    let model = temp_model(
        "three.yaml",
        r#"
library: [pneumatic.yaml, ecp.yaml]
components:
  heu: {kind: head_end_unit}
  trainline: {kind: trainline}
  pipe: {kind: supply, pressure: "90 psig"}
  eot: {kind: end_of_train_device}
  network: {kind: ecp_network, cars: 3}
  car:
    kind: ecp_car
    count: 3
    overrides:
      "1": {ecp_mode: 0}
connections:
  - [heu.tbc, trainline.input]
  - [network.critical_loss, heu.critical_loss]
  - for: i in 0..3
    connect: ["trainline.output", "car[{i}].tbc"]
  - for: i in 0..3
    connect: ["pipe.port", "car[{i}].brake_pipe"]
  - for: i in 0..3
    connect: ["eot.beacon", "car[{i}].beacon"]
  - for: i in 0..3
    connect: ["car[{i}].beacon_lost", "network.loss[{i}]"]
  - for: i in 0..3
    connect: ["network.critical_loss", "car[{i}].critical_loss"]
scenarios:
  default:
    duration: "12 s"
    sample: "0.1 s"
    events:
      - {at: "1 s", set: {heu.tbc_percent: 100}}
"#,
    );
    let path = &model.path;
    let (flat, sys) = consist::load_system(path).unwrap();
    let run = simulate(&sys, &flat.scenarios[0].plan(&sys).unwrap(), &Options::default(), &mut |_| {}).unwrap();
    let last = |n: &str| pa_to_psig(*run.output(&sys, n).unwrap().last().unwrap());
    assert!((last("car[0].brake_cylinder.p") - 64.0).abs() <= 2.0);
    assert!((last("car[2].brake_cylinder.p") - 64.0).abs() <= 2.0);
    assert!(
        last("car[1].brake_cylinder.p") < 0.05,
        "the cut-out car braked: {:.2} psig",
        last("car[1].brake_cylinder.p")
    );
}

/// Two full-service applications, the second 15 s after releasing the first (S-4200 5.3). The
/// auxiliary reservoir has not recharged enough to fill the cylinder at once, so the application
/// valve stays open and reservoir and cylinder rise together at the rate the charging orifice
/// (A3 through 0.0201 cm2, thesis Table 2) feeds them from the 90 psig pipe, spread over the
/// reservoir and the full-stroke cylinder. Re-derived here from A3 and Table 2's volumes.
#[test]
fn repeated_application_rises_at_the_charging_orifice_rate() {
    let (flat, sys) = consist::load_system(&model("ecp_single_car.yaml")).unwrap();
    let mut sc = flat.scenarios[0].clone();
    let template = sc.commands[0].clone();
    sc.commands = [(1.0, 100.0), (11.0, 0.0), (26.0, 100.0)]
        .iter()
        .map(|&(t, v)| consist::model::Command { at_s: t, value: v, ..template.clone() })
        .collect();
    sc.duration_s = 46.0;
    let run = simulate(&sys, &sc.plan(&sys).unwrap(), &Options::default(), &mut |_| {}).unwrap();
    let (t, bc, aux) = (
        &run.times,
        run.output(&sys, "car.brake_cylinder.p").unwrap(),
        run.output(&sys, "car.auxiliary_reservoir.p").unwrap(),
    );

    let (rg_theta, pipe) = (287.05 * 300.0, psig_to_pa(90.0));
    let v_aux = (40967.0 + 4439.1) * 1e-6;
    let v_cylinder = (4839.3 + 10296.0) * 1e-6;
    let charging = |p_aux: f64| {
        let r = pipe / p_aux;
        0.6 * 0.0201e-4 * p_aux * ((r * r - 1.0) / rg_theta).sqrt()
    };
    let mut checked = 0;
    for i in 1..t.len() - 1 {
        if t[i] < 33.0 || t[i] > 43.0 {
            continue;
        }
        assert!(
            (aux[i] - bc[i]).abs() < 0.5 * 6894.757,
            "t = {}: application valve not open (aux {:.2}, cylinder {:.2} psig)",
            t[i],
            pa_to_psig(aux[i]),
            pa_to_psig(bc[i])
        );
        let rate = (bc[i + 1] - bc[i - 1]) / (t[i + 1] - t[i - 1]);
        let expected = rg_theta * charging(aux[i]) / (v_aux + v_cylinder);
        assert!(
            (rate / expected - 1.0).abs() < 0.03,
            "t = {}: cylinder rises at {rate:.1} Pa/s, the charging orifice gives {expected:.1} Pa/s",
            t[i]
        );
        checked += 1;
    }
    assert!(checked > 50, "only {checked} samples in the creep phase");
    // And the second application does reach full service (-2 psig) within the 20 s run.
    let second =
        bc.iter().zip(t).filter(|(_, &ti)| ti > 26.0).map(|(p, _)| pa_to_psig(*p)).fold(f64::NEG_INFINITY, f64::max);
    assert!(second >= 62.0, "second application peaks at {second:.2} psig");
}
