//! Robustness of model loading: the shipped models and library files, damaged at random (a line
//! deleted or repeated, a value replaced by junk), must load or fail with an error - never panic.
//! A damaged file that still loads must also survive a short simulation, which may fail with an
//! error but not panic. Errors must name a file and a line.

use proptest::prelude::*;
use std::path::Path;

const MODELS: &[&str] = &[
    "two_reservoirs.yaml",
    "brake_cylinder_fill.yaml",
    "ecp_valve.yaml",
    "ecp_single_car.yaml",
    "conventional_single_car.yaml",
    "brake_valve_26c.yaml",
];
const LIBRARIES: &[&str] =
    &["pneumatic.yaml", "ecp.yaml", "brake_pipe.yaml", "head_end.yaml", "conventional.yaml", "locomotive.yaml"];
/// A model that uses each library file.
fn user_of(library: &str) -> &'static str {
    match library {
        "conventional.yaml" => "conventional_single_car.yaml",
        "locomotive.yaml" => "brake_valve_26c.yaml",
        _ => "s4200_rack_50.yaml",
    }
}
const JUNK: &[&str] = &[
    "",
    "x",
    "-1",
    "0",
    "1e400",
    "nan",
    "\"12 parsecs\"",
    "\"-5 psig\"",
    "[",
    "{kind: reservoir}",
    "$nope",
    "\"0 s\"",
    "[a, b]",
    "~",
    "\"1e-300 m2\"",
];

#[derive(Clone, Debug)]
enum Damage {
    DeleteLine(usize),
    RepeatLine(usize),
    /// Replace the text after the `k`-th `:` on a line with junk.
    ReplaceValue(usize, usize),
}

fn damage(text: &str, d: &Damage) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let n = lines.len();
    match *d {
        Damage::DeleteLine(i) => {
            lines.remove(i % n);
        }
        Damage::RepeatLine(i) => {
            let l = lines[i % n].clone();
            lines.insert(i % n, l);
        }
        Damage::ReplaceValue(i, j) => {
            let l = &lines[i % n];
            if let Some(pos) = l.find(':') {
                let junk = JUNK[j % JUNK.len()];
                lines[i % n] = format!("{} {junk}", &l[..=pos]);
            }
        }
    }
    lines.join("\n") + "\n"
}

fn damage_strategy() -> impl Strategy<Value = Damage> {
    prop_oneof![
        any::<usize>().prop_map(Damage::DeleteLine),
        any::<usize>().prop_map(Damage::RepeatLine),
        (any::<usize>(), any::<usize>()).prop_map(|(i, j)| Damage::ReplaceValue(i, j)),
    ]
}

/// Write the model and all library files into a fresh directory, one of them damaged, and load.
fn load_damaged(model: &str, damaged_library: Option<&str>, d: &Damage) -> Result<(), String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    for lib in LIBRARIES {
        let text = std::fs::read_to_string(root.join("library").join(lib)).unwrap();
        let text = if damaged_library == Some(*lib) { damage(&text, d) } else { text };
        std::fs::write(dir.path().join(lib), text).unwrap();
    }
    let text = std::fs::read_to_string(root.join("models").join(model)).unwrap();
    let text = if damaged_library.is_none() { damage(&text, d) } else { text };
    let path = dir.path().join(model);
    std::fs::write(&path, text).unwrap();
    match consist::load_system(&path) {
        Err(e) => {
            // A damaged connection may be reported where the dangling port is declared, so the
            // error must name one of the files (with its line), not necessarily the damaged one.
            let msg = e.to_string();
            let located = LIBRARIES.iter().chain([&model]).any(|f| {
                let at = format!("{}:", dir.path().join(f).display());
                msg.find(&at).is_some_and(|k| msg[k + at.len()..].starts_with(|c: char| c.is_ascii_digit()))
            });
            if !located {
                return Err(format!("error names no file and line: {msg}"));
            }
            Ok(())
        }
        Ok((flat, sys)) => {
            // Whatever still loads must run (briefly) without a panic; an error is fine.
            if let Some(mut sc) = flat.scenarios.first().cloned() {
                sc.duration_s = sc.duration_s.min(2.0);
                sc.commands.retain(|c| c.at_s <= sc.duration_s);
                if let Ok(plan) = sc.plan(&sys) {
                    let _ = consist::solver::simulate(&sys, &plan, &Default::default(), &mut |_| {});
                }
            }
            Ok(())
        }
    }
}

proptest! {
    // A fixed seed keeps CI reproducible; `PROPTEST_CASES=5000 PROPTEST_RNG_SEED=<n>` explores further.
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(4200), ..ProptestConfig::default() })]

    #[test]
    fn damaged_model_never_panics(m in 0..MODELS.len(), d in damage_strategy()) {
        let r = std::panic::catch_unwind(|| load_damaged(MODELS[m], None, &d));
        prop_assert!(r.is_ok(), "panic on {} with {:?}", MODELS[m], d);
        let r = r.unwrap();
        prop_assert!(r.is_ok(), "{} with {:?}: {}", MODELS[m], d, r.unwrap_err());
    }

    #[test]
    fn damaged_library_never_panics(l in 0..LIBRARIES.len(), d in damage_strategy()) {
        let r = std::panic::catch_unwind(|| load_damaged(user_of(LIBRARIES[l]), Some(LIBRARIES[l]), &d));
        prop_assert!(r.is_ok(), "panic on {} with {:?}", LIBRARIES[l], d);
        let r = r.unwrap();
        prop_assert!(r.is_ok(), "{} with {:?}: {}", LIBRARIES[l], d, r.unwrap_err());
    }
}
