//! Helpers shared by the integration tests: load a model (from the repository or from YAML text
//! written to a temporary directory), run it, and independent physical constants.
#![allow(dead_code)]

use consist::model::{FlatModel, Scenario};
use consist::solver::{self, Options, Run};
use consist::system::System;
use std::path::{Path, PathBuf};

/// Constants restated from the specification (thesis Table 1), not taken from the crate.
pub const RG: f64 = 287.05;
pub const THETA: f64 = 300.0;
pub const PA: f64 = 101_325.0;
pub const PSI: f64 = 6_894.757;

pub fn psig(x: f64) -> f64 {
    x * PSI + PA
}

/// Eq. A3 re-derived independently: mass flow into e from f, r = P_f / P_e.
pub fn a3_reference(area: f64, p_f: f64, p_e: f64) -> f64 {
    let r = p_f / p_e;
    let mag = 0.6 * area * p_e * ((r * r - 1.0).abs() / (RG * THETA)).sqrt();
    if r > 1.0 {
        mag
    } else if r < 1.0 {
        -mag
    } else {
        0.0
    }
}

pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// A model file written into a fresh temporary directory (kept alive by the returned guard).
pub struct TempModel {
    pub dir: tempfile::TempDir,
    pub path: PathBuf,
}

pub fn temp_model(name: &str, yaml: &str) -> TempModel {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join(name);
    std::fs::write(&path, yaml).expect("write model");
    TempModel { dir, path }
}

pub fn load(path: &Path) -> (FlatModel, System) {
    consist::load_system(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

pub fn scenario(flat: &FlatModel, name: &str) -> Scenario {
    flat.scenarios.iter().find(|s| s.name == name).cloned().unwrap_or_else(|| panic!("no scenario `{name}`"))
}

pub fn simulate(sys: &System, sc: &Scenario) -> Run {
    let mut plan = sc.plan(sys).unwrap_or_else(|e| panic!("plan: {e}"));
    plan.recording = solver::Recording::All;
    solver::simulate(sys, &plan, &Options::default(), &mut |_| {}).unwrap_or_else(|e| panic!("simulate: {e}"))
}

/// Run a scenario recording only what its `record` list names (everything when it has none), as
/// `consist run` and `consist compare` do: the figures then come from the same samples as theirs.
pub fn simulate_recorded(sys: &System, sc: &Scenario) -> Run {
    let plan = sc.plan(sys).unwrap_or_else(|e| panic!("plan: {e}"));
    solver::simulate(sys, &plan, &Options::default(), &mut |_| {}).unwrap_or_else(|e| panic!("simulate: {e}"))
}

/// Time of a scenario's last command, the release time `consist compare` gives the recharge figure.
pub fn last_command_s(sc: &Scenario) -> Option<f64> {
    sc.commands.iter().map(|c| c.at_s).reduce(f64::max)
}

pub fn series(run: &Run, sys: &System, name: &str) -> Vec<f64> {
    run.output(sys, name).or_else(|| run.state(sys, name)).unwrap_or_else(|| {
        panic!("no output or state `{name}` (outputs: {:?}, states: {:?})", sys.outputs().names(), sys.states().names())
    })
}

/// Sum of all air-mass states (`*.m`) at each sample.
pub fn total_mass(run: &Run, sys: &System) -> Vec<f64> {
    let idx: Vec<usize> =
        sys.states().names().iter().enumerate().filter(|(_, n)| n.ends_with(".m")).map(|(k, _)| k).collect();
    assert!(!idx.is_empty(), "no mass states");
    run.states.iter().map(|y| idx.iter().map(|&k| y[k]).sum()).collect()
}

/// Value of a series at the sample nearest to time `t`.
pub fn at(run: &Run, values: &[f64], t: f64) -> f64 {
    let k = run
        .times
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - t).abs().total_cmp(&(b.1 - t).abs()))
        .map(|(k, _)| k)
        .unwrap();
    values[k]
}
