//! The simulator's published figures, pinned to the baseline (commit d74932d, before the solver's
//! speed-up): the 75-car trains' stopping distances and coupler-force peaks (`stop` scenario), their
//! recharge times (`default` scenario) and every figure of the S-4200 suite on the 50-car rack.
//! A change to the solver, the system or the compiler that moves one of them beyond its tolerance
//! fails here; every figure that moved is listed, found against pinned.
//!
//! The pinned values were measured with the baseline binary (`target/release/consist` of that
//! commit), from the repository's root:
//!
//! ```text
//! consist compare models/train_75_ecp.yaml models/train_75_conventional.yaml --scenario stop --out S
//! consist compare models/train_75_ecp.yaml models/train_75_conventional.yaml --out D
//! consist s4200 models/s4200_rack_50.yaml --out R
//! ```
//!
//! and their raw outputs are kept in `tests/data/baseline/` (`compare_stop.json` = S/compare.json,
//! `compare_default.json` = D/compare.json, `s4200.json` = R/s4200.json).
//! `pins_match_the_saved_baseline_outputs` checks, without simulating, that the constants below are
//! the numbers of those files. The other tests run the models through the library as the command
//! line does (the scenario's `record` list, the release at the scenario's last command), one run
//! per model and scenario. Run them in release mode: `cargo test --release --test figures`.
//!
//! To change a pin on purpose: re-measure with the commands above, replace the JSON files and the
//! constants, and say in the commit why the figure moved.

mod common;
use common::*;
use consist::train::TrainFigures;
use serde_json::Value;

/// Stopping distance (centre of mass, from t = 0 until it stops): within 0.5 m.
const DISTANCE_TOL_M: f64 = 0.5;
/// Peak coupler compression: within 1.5 % of the pinned value. The ECP train's peak (at the
/// locomotives) moves by that much with the solver's settings: 56.98 kN when pinned (max norm,
/// rtol 1e-5), and with the RMS norm (issue 7; README "Solver accuracy")
///
/// | rtol    | 1e-5 | 5e-6 | 2.5e-6 | 1.25e-6 | 6.25e-7 |
/// |---------|------|------|--------|---------|---------|
/// | ECP     | 57.1 | 57.3 | 56.9   | 57.1    | 56.9    |
/// | conv.   | 128.2| 128.2| 128.1  | 128.1   | 128.1   |
///
/// (the RMS norm before the Newton step cap gave 57.7 kN at 1e-5).
const COMPRESSION_TOL_REL: f64 = 0.015;
/// Peak coupler forces from 10 ms samples: within 1 %
/// (`train_75_peak_coupler_forces_converge_with_the_sampling`).
const PEAK_TOL_REL: f64 = 0.01;
/// Time to recharge every auxiliary reservoir to 89.5 psig after the release: within 0.5 s
/// (the run samples every 0.1 s).
const RECHARGE_TOL_S: f64 = 0.5;
/// Every S-4200 figure: within 0.02, absolute, in the figure's own unit (s, psi, psig, a count).
const S4200_TOL: f64 = 0.02;

/// The baseline figures of one 75-car train.
struct Train {
    model: &'static str,
    /// `stop` scenario, m.
    stopping_distance_m: f64,
    /// `stop` scenario: the largest compression of any coupler, kN, ...
    peak_compression_kn: f64,
    /// ... at this coupler (index from the front, 0..77; coupler k joins vehicle k and k + 1) ...
    peak_compression_coupler: usize,
    /// ... give or take this many couplers (see CONVENTIONAL).
    peak_compression_coupler_tol: usize,
    /// `stop` scenario: the largest tension of any coupler in the 0.1 s samples, kN, as the
    /// baseline binary wrote it. Not checked against a run: it falls between samples (session
    /// 20, `train_75_peak_coupler_forces_converge_with_the_sampling` pins the converged peak).
    peak_tension_kn: f64,
    /// `default` scenario (release at 80 s), s after the release.
    recharge_time_s: f64,
}

const ECP: Train = Train {
    model: "train_75_ecp",
    stopping_distance_m: 1427.0155,
    // At the locomotives; the next coupler has 42.7 kN, so the coupler is pinned exactly.
    peak_compression_kn: 56.9775,
    peak_compression_coupler: 0,
    peak_compression_coupler_tol: 0,
    // At coupler 74 (242.4 kN at coupler 63).
    peak_tension_kn: 243.6078,
    recharge_time_s: 135.7,
};

const CONVENTIONAL: Train = Train {
    model: "train_75_conventional",
    stopping_distance_m: 1812.4950,
    // Mid-train run-in. The peak is flat: coupler 51 has 127.966 kN, 0.06 % below coupler 52's
    // 128.039 kN (53: 127.669), so the coupler is pinned to 52 +- 1 (within the 1 % on the value,
    // couplers 50-54 could all hold the peak).
    peak_compression_kn: 128.0385,
    peak_compression_coupler: 52,
    peak_compression_coupler_tol: 1,
    // At coupler 72 (239.2 kN at coupler 75).
    peak_tension_kn: 239.4387,
    recharge_time_s: 237.2,
};

/// Every figure of the five S-4200 tests (`consist::s4200::run_suite`, worst car), with each
/// test's pass flag: (test, pass, [(figure, value)]). The figures are the suite's own, rounded to
/// 0.001. `held_s`, `second_window_s` and `steps` come from the test plans, not the solver; they
/// are pinned all the same, so that every figure the suite reports is.
/// A pinned S-4200 test: (test, pass, [(figure, value)]).
type PinnedTest = (&'static str, bool, &'static [(&'static str, f64)]);
const S4200: &[PinnedTest] = &[
    ("full_service", true, &[("buildup_s", 3.66), ("hold_error_psi", 0.22), ("held_s", 20.0), ("release_s", 6.969)]),
    (
        "minimum_service",
        true,
        &[("buildup_s", 0.587), ("held_psig_min", 9.73), ("held_psig_max", 9.73), ("held_s", 20.0)],
    ),
    ("emergency", true, &[("buildup_s", 1.362), ("held_psig_min", 76.536), ("held_psig_max", 76.555)]),
    ("graduated", true, &[("max_tracking_error_psi", 0.276), ("steps", 21.0)]),
    (
        "repeated_full_service",
        true,
        &[
            ("first_buildup_s", 3.66),
            ("first_peak_psig", 63.78),
            ("second_buildup_s", 28.525),
            ("second_peak_psig", 63.703),
            ("second_window_s", 60.0),
            ("highest_psig", 63.793),
        ],
    ),
];

/// Collects every comparison, prints it, and fails at the end listing every figure that moved.
#[derive(Default)]
struct Checks {
    moved: Vec<String>,
}

impl Checks {
    fn record(&mut self, ok: bool, line: String) {
        println!("{} {line}", if ok { "ok   " } else { "MOVED" });
        if !ok {
            self.moved.push(line);
        }
    }
    /// |found - pinned| <= tol. A missing figure (None, NaN) fails.
    fn abs(&mut self, name: &str, found: Option<f64>, pinned: f64, tol: f64, unit: &str) {
        let ok = found.is_some_and(|f| (f - pinned).abs() <= tol);
        let found = found.map_or("none".to_string(), |f| format!("{f:.4} {unit}"));
        self.record(ok, format!("{name}: found {found}, pinned {pinned:.4} {unit}, tolerance +-{tol} {unit}"));
    }
    /// |found - pinned| <= tol_rel * |pinned|.
    fn rel(&mut self, name: &str, found: f64, pinned: f64, tol_rel: f64, unit: &str) {
        let ok = (found - pinned).abs() <= tol_rel * pinned.abs();
        self.record(
            ok,
            format!(
                "{name}: found {found:.4} {unit}, pinned {pinned:.4} {unit}, tolerance +-{} % (+-{:.4} {unit})",
                tol_rel * 100.0,
                tol_rel * pinned.abs()
            ),
        );
    }
    fn index(&mut self, name: &str, found: usize, pinned: usize, tol: usize) {
        let ok = found.abs_diff(pinned) <= tol;
        self.record(ok, format!("{name}: found {found}, pinned {pinned}, tolerance +-{tol}"));
    }
    fn flag(&mut self, name: &str, found: bool, pinned: bool) {
        self.record(found == pinned, format!("{name}: found {found}, pinned {pinned}"));
    }
    fn finish(self) {
        assert!(
            self.moved.is_empty(),
            "{} figure(s) moved from the baseline:\n{}",
            self.moved.len(),
            self.moved.join("\n")
        );
    }
}

/// One run of a train model through one of its scenarios, and its figures (the release for the
/// recharge time is the scenario's last command, as in `consist compare`).
fn run_train(model: &str, scenario_name: &str) -> (TrainFigures, Option<f64>) {
    run_train_sampled(model, scenario_name, None)
}

/// The same, with the scenario's samples every `sample_s` instead of its own.
fn run_train_sampled(model: &str, scenario_name: &str, sample_s: Option<f64>) -> (TrainFigures, Option<f64>) {
    let (flat, sys) = load(&repo(&format!("models/{model}.yaml")));
    let mut sc = scenario(&flat, scenario_name);
    if let Some(dt) = sample_s {
        sc.sample_s = dt;
    }
    let release = last_command_s(&sc);
    let run = simulate_recorded(&sys, &sc);
    let figures = consist::train::figures(&sys, &run, release).unwrap_or_else(|| panic!("{model}: not a train"));
    (figures, release)
}

/// Both trains through one scenario, side by side on two threads.
fn run_both(scenario_name: &str) -> [(TrainFigures, Option<f64>); 2] {
    std::thread::scope(|s| {
        let e = s.spawn(|| run_train(ECP.model, scenario_name));
        let c = s.spawn(|| run_train(CONVENTIONAL.model, scenario_name));
        [e.join().expect("ECP run panicked"), c.join().expect("conventional run panicked")]
    })
}

/// (coupler, kN) of the largest compression and of the largest tension along the train.
fn peaks(f: &TrainFigures) -> ((usize, f64), (usize, f64)) {
    let e = &f.coupler_extremes_n;
    let (kc, c) = e.iter().enumerate().min_by(|a, b| a.1 .1.total_cmp(&b.1 .1)).expect("no couplers");
    let (kt, t) = e.iter().enumerate().max_by(|a, b| a.1 .0.total_cmp(&b.1 .0)).expect("no couplers");
    ((kc, -c.1 / 1e3), (kt, t.0 / 1e3))
}

#[test]
fn train_75_stop_figures_match_the_baseline() {
    let runs = run_both("stop");
    let mut checks = Checks::default();
    for (pin, (f, _)) in [&ECP, &CONVENTIONAL].into_iter().zip(&runs) {
        let m = pin.model;
        assert_eq!((f.vehicles, f.coupler_extremes_n.len()), (78, 77), "{m}: vehicles and couplers");
        checks.abs(
            &format!("{m} stop: stopping distance"),
            f.stopping_distance_m,
            pin.stopping_distance_m,
            DISTANCE_TOL_M,
            "m",
        );
        let ((kc, compression), (kt, tension)) = peaks(f);
        checks.rel(
            &format!("{m} stop: peak coupler compression"),
            compression,
            pin.peak_compression_kn,
            COMPRESSION_TOL_REL,
            "kN",
        );
        checks.index(
            &format!("{m} stop: coupler of the peak compression"),
            kc,
            pin.peak_compression_coupler,
            pin.peak_compression_coupler_tol,
        );
        // The peak tension of the 0.1 s samples is not checked: it falls between samples
        // (`train_75_peak_coupler_forces_converge_with_the_sampling`). Printed only.
        println!("{m} stop: peak coupler tension of the 0.1 s samples {tension:.1} kN at coupler {kt}");
    }
    checks.finish();
}

/// The converged peak coupler forces of the `stop` scenario, from samples every 10 ms. The peak
/// tensions of the 0.1 s samples (the issue's suspect figure, alternating from coupler to
/// coupler, moving with the pipe mesh) fall between samples: on the conventional train they
/// read 227.2 / 233.2 kN at rtol 1e-5 / 2e-6 (the previous solver 229.5 / 235.1), and every
/// 10 ms or 2 ms 241.5-242.1 kN in both solvers, at both tolerances, single-rate 242.0 (session
/// 20). The ECP train's peak compression is the head end's jerk at the stop, 68.5 kN at 95.85 s,
/// which the 0.1 s samples see as 57.0 kN. Pinned within 1 %: the spread of the values at
/// 10 ms and 2 ms sampling, rtol 1e-5 and 2e-6, multirate and single-rate, is at most 0.4 %.
#[test]
fn train_75_peak_coupler_forces_converge_with_the_sampling() {
    // (model, peak tension kN, peak compression kN)
    let pins = [(ECP.model, 243.3, 68.49), (CONVENTIONAL.model, 241.8, 128.14)];
    let runs = std::thread::scope(|s| {
        let handles: Vec<_> =
            pins.iter().map(|&(m, _, _)| s.spawn(move || run_train_sampled(m, "stop", Some(0.01)))).collect();
        handles.into_iter().map(|h| h.join().expect("run panicked")).collect::<Vec<_>>()
    });
    let mut checks = Checks::default();
    for ((m, tension_kn, compression_kn), (f, _)) in pins.into_iter().zip(&runs) {
        let ((_, compression), (kt, tension)) = peaks(f);
        checks.rel(
            &format!("{m} stop, 10 ms samples: peak coupler tension (at coupler {kt})"),
            tension,
            tension_kn,
            PEAK_TOL_REL,
            "kN",
        );
        checks.rel(
            &format!("{m} stop, 10 ms samples: peak coupler compression"),
            compression,
            compression_kn,
            PEAK_TOL_REL,
            "kN",
        );
    }
    checks.finish();
}

#[test]
fn train_75_recharge_times_match_the_baseline() {
    let runs = run_both("default");
    let mut checks = Checks::default();
    for (pin, (f, release)) in [&ECP, &CONVENTIONAL].into_iter().zip(&runs) {
        let m = pin.model;
        assert_eq!(*release, Some(80.0), "{m}: the `default` scenario releases at 80 s");
        checks.abs(
            &format!("{m} default: recharge time after the release at 80 s"),
            f.recharge_time_s,
            pin.recharge_time_s,
            RECHARGE_TOL_S,
            "s",
        );
    }
    checks.finish();
}

/// The unit of an S-4200 figure, from its name's suffix (`steps` is a count).
fn unit(key: &str) -> &'static str {
    ["psig", "psi", "s"].into_iter().find(|u| key.ends_with(&format!("_{u}"))).unwrap_or("")
}

#[test]
fn s4200_figures_match_the_baseline() {
    let (_, sys) = load(&repo("models/s4200_rack_50.yaml"));
    let suite = consist::s4200::run_suite(&sys, 0, &|_, _| {}).unwrap_or_else(|e| panic!("suite: {e}"));
    let mut checks = Checks::default();
    let names: Vec<&str> = suite.results.iter().map(|(r, _)| r.name).collect();
    assert_eq!(names, S4200.iter().map(|t| t.0).collect::<Vec<_>>(), "the suite's tests");
    for ((r, _), (name, pass, figures)) in suite.results.iter().zip(S4200) {
        checks.flag(&format!("s4200 {name}: pass"), r.pass, *pass);
        // Every figure the test reports is pinned, and every pinned figure is reported.
        let mut reported: Vec<&str> = r.figures.keys().map(String::as_str).collect();
        let mut pinned: Vec<&str> = figures.iter().map(|f| f.0).collect();
        reported.sort();
        pinned.sort();
        assert_eq!(reported, pinned, "s4200 {name}: figures reported vs pinned");
        for (key, value) in figures.iter() {
            // Within 0.02 in the figure's own unit.
            checks.abs(&format!("s4200 {name}: {key}"), r.figures[*key].as_f64(), *value, S4200_TOL, unit(key));
        }
    }
    checks.finish();
}

fn baseline(file: &str) -> Value {
    let path = repo(&format!("tests/data/baseline/{file}"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn number(v: &Value, what: &str) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{what}: not a number: {v}"))
}

/// No simulation: the constants above are the numbers the baseline binary wrote (to 1e-4, the
/// constants' rounding), so that a pin cannot have been mistyped.
#[test]
fn pins_match_the_saved_baseline_outputs() {
    let (stop, default, s4200) =
        (baseline("compare_stop.json"), baseline("compare_default.json"), baseline("s4200.json"));
    let close = |a: f64, b: f64, what: &str| assert!((a - b).abs() <= 1e-4, "{what}: pinned {a}, baseline file {b}");
    for (side, pin) in [("a", &ECP), ("b", &CONVENTIONAL)] {
        for (doc, scenario) in [(&stop, "stop"), (&default, "default")] {
            assert_eq!(doc[side]["model"], pin.model, "{scenario}: model {side}");
            assert_eq!(doc[side]["scenario"], scenario, "{scenario}: scenario of {side}");
        }
        let (s, d) = (&stop["train"][side], &default["train"][side]);
        let m = pin.model;
        close(pin.stopping_distance_m, number(&s["stopping_distance_m"], m), &format!("{m} stopping distance"));
        close(pin.peak_compression_kn, number(&s["peak_compression_kn"], m), &format!("{m} peak compression"));
        assert_eq!(s["peak_compression_coupler"], pin.peak_compression_coupler, "{m} peak compression coupler");
        close(pin.peak_tension_kn, number(&s["peak_tension_kn"], m), &format!("{m} peak tension"));
        close(pin.recharge_time_s, number(&d["recharge_time_s"], m), &format!("{m} recharge time"));
    }
    let tests = s4200["tests"].as_array().expect("s4200.json: tests");
    assert_eq!(tests.len(), S4200.len());
    for (t, (name, pass, figures)) in tests.iter().zip(S4200) {
        assert_eq!(t["name"], *name);
        assert_eq!(t["pass"], *pass, "{name}: pass");
        let saved = t["figures"].as_object().expect("figures");
        assert_eq!(saved.len(), figures.len(), "{name}: figures {saved:?}");
        for (key, value) in figures.iter() {
            close(*value, number(&saved[*key], key), &format!("{name} {key}"));
        }
    }
}
