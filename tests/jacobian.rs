//! The coloured finite-difference Jacobians against dense finite-difference Jacobians that
//! perturb one unknown at a time, for every model in models/, at random state points around y0
//! and in every discrete configuration the models' scenarios pass through:
//!
//! - the ODE's (`System::jacobian` on `Patterns::ode_columns`) against `System::rhs`, every
//!   algebraic unknown solved inside each evaluation;
//! - the DAE's the solver integrates (`System::dae_jacobian` on `Patterns::dae_columns`) against
//!   `System::dae_residual`, in x = (y, z_dae): the states and the algebraic unknowns the stepper
//!   solves with them (the coupler nodes stay solved inside each evaluation).
//!
//! A dense entry that is non-zero outside the declared pattern means the pattern is incomplete
//! (the Newton matrix would miss a coupling); a pattern entry that differs means the colouring
//! mixed two columns that share a row. The random points stay within 30 % of y0, where the
//! valve pistons rest on their stops; the small models are also checked far from y0, where they
//! stroke.

mod common;
use common::*;
use consist::system::System;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestError, TestRunner};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// A coloured entry may differ from the dense one by this much of its row's norm.
const IN_PATTERN_TOLERANCE: f64 = 1e-6;
/// A dense entry outside the pattern may be this large beside its row's norm (round-off).
const OUTSIDE_PATTERN_TOLERANCE: f64 = 1e-9;
/// A dense check costs n evaluations of n rows per point. Above this many unknowns the DAE is not
/// checked, and the ODE only at y0 (the 300-car train: 5374 unknowns, 4174 states; the 25-, 75-
/// and 150-car trains, 2696 unknowns, have the same structure).
const MAX_DENSE_UNKNOWNS: usize = 3000;
/// Models up to this many unknowns are also checked at this many random points far from y0.
const MAX_FAR_UNKNOWNS: usize = 120;
const FAR_POINTS: u32 = 256;
/// The algebraic DAE unknowns are moved off their solution by up to this fraction of their scale:
/// the stepper's Newton iterates are not consistent either.
const Z_PERTURBATION: f64 = 1e-6;

struct Case {
    name: String,
    sys: System,
    /// Discrete-state vectors to test in: initial, and after each scenario command.
    ds: Vec<Vec<f64>>,
}

fn cases() -> Vec<Case> {
    let mut paths: Vec<_> = std::fs::read_dir(repo("models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 3, "models/ should hold the teaching models");
    paths
        .into_iter()
        .map(|p| {
            let (flat, sys) = load(&p);
            let mut ds = vec![sys.discrete().initial().to_vec()];
            for sc in &flat.scenarios {
                // every discrete configuration the scenario passes through
                let mut d = sys.discrete().initial().to_vec();
                for consist::solver::Command { index: idx, value: v, .. } in sc.plan(&sys).unwrap().commands {
                    d[idx] = v;
                    if !ds.contains(&d) {
                        ds.push(d.clone());
                    }
                }
            }
            Case { name: p.file_name().unwrap().to_string_lossy().into_owned(), sys, ds }
        })
        .collect()
}

/// The worst differences between a coloured and a dense Jacobian, each with where it was found.
#[derive(Clone, Debug, Default)]
struct Worst {
    /// In-pattern: |coloured - dense| * scale[column] / row norm.
    e_in: f64,
    at_in: String,
    /// Outside the pattern: |dense| * scale[column] / row norm.
    e_out: f64,
    at_out: String,
    /// Per column, per pattern entry: whether the dense Jacobian was non-zero there (a check of
    /// an entry that is zero at every point is a weak one).
    exercised: Vec<Vec<bool>>,
}

impl Worst {
    fn merge(&mut self, other: &Worst) {
        if other.e_in > self.e_in {
            self.e_in = other.e_in;
            self.at_in.clone_from(&other.at_in);
        }
        if other.e_out > self.e_out {
            self.e_out = other.e_out;
            self.at_out.clone_from(&other.at_out);
        }
        if self.exercised.is_empty() {
            self.exercised.clone_from(&other.exercised);
        } else {
            for (a, b) in self.exercised.iter_mut().zip(&other.exercised) {
                for (a, b) in a.iter_mut().zip(b) {
                    *a |= *b;
                }
            }
        }
    }
    /// The first check that fails, as a message.
    fn check(&self, what: &str) -> Result<(), String> {
        if self.e_out > OUTSIDE_PATTERN_TOLERANCE {
            return Err(format!(
                "{what}: {}: dense entry {:e} of the row norm outside the declared pattern",
                self.at_out, self.e_out
            ));
        }
        if self.e_in > IN_PATTERN_TOLERANCE {
            return Err(format!(
                "{what}: {}: coloured and dense differ by {:e} of the row norm",
                self.at_in, self.e_in
            ));
        }
        Ok(())
    }
    fn summary(&self) -> String {
        let at = |s: &str| if s.is_empty() { "-".to_string() } else { s.to_string() };
        let seen: usize = self.exercised.iter().flatten().filter(|&&b| b).count();
        let total: usize = self.exercised.iter().map(Vec::len).sum();
        format!(
            "worst in-pattern difference {:.2e} ({}), worst outside-pattern entry {:.2e} ({}) (of row norm); \
             {seen} of {total} pattern entries non-zero somewhere",
            self.e_in,
            at(&self.at_in),
            self.e_out,
            at(&self.at_out)
        )
    }
}

/// Compares `coloured` (per column, values in the order of `cols`) with `dense` (`dense[col][row]`),
/// in scaled units: entry (r, j) times `scale[j]`, relative to row r's largest such entry.
/// `location(r, j)` names an entry.
fn worst_difference(
    cols: &[Vec<usize>],
    coloured: &[Vec<f64>],
    dense: &[Vec<f64>],
    scale: &[f64],
    location: &dyn Fn(usize, usize) -> String,
) -> Worst {
    let n = cols.len();
    let mut row_norm = vec![0.0f64; n];
    for (col, s) in dense.iter().zip(scale) {
        for (norm, v) in row_norm.iter_mut().zip(col) {
            *norm = norm.max(v.abs() * s);
        }
    }
    let mut w = Worst { exercised: cols.iter().map(|c| vec![false; c.len()]).collect(), ..Worst::default() };
    let mut in_pattern = vec![false; n];
    for j in 0..n {
        for (k, &r) in cols[j].iter().enumerate() {
            in_pattern[r] = true;
            w.exercised[j][k] = dense[j][r] != 0.0;
            let e = (coloured[j][k] - dense[j][r]).abs() * scale[j] / row_norm[r].max(1e-300);
            if row_norm[r] > 0.0 && e > w.e_in {
                w.e_in = e;
                w.at_in = location(r, j);
            }
        }
        for r in 0..n {
            if !in_pattern[r] && dense[j][r] != 0.0 {
                let e = dense[j][r].abs() * scale[j] / row_norm[r].max(1e-300);
                if e > w.e_out {
                    w.e_out = e;
                    w.at_out = format!("missing {}", location(r, j));
                }
            }
        }
        for &r in &cols[j] {
            in_pattern[r] = false;
        }
    }
    w
}

/// The ODE's coloured Jacobian against the dense one at (y, d).
fn compare(sys: &System, y: &[f64], d: &[f64]) -> Worst {
    let n = sys.n_states();
    let mut ws = sys.workspace();
    let mut d = d.to_vec();
    sys.update_discrete(&mut ws, 0.0, y, &mut d).unwrap();
    // f0 from the warm start every probe restarts from. Restarted from its own solution, a
    // coupler's Newton-Raphson can move by round-off (3e-9 m/s2 on a body.v of 25 m/s2, the
    // 75-car train at one point in six): divided by the 1e-7 step, that would be a dense entry
    // in every column of those rows, inside the pattern and outside.
    let base = ws.warm_start();
    let mut f0 = vec![0.0; n];
    sys.rhs(&mut ws, 0.0, y, &d, &mut f0).unwrap();
    ws.set_warm_start(&base);
    let mut coloured: Vec<Vec<f64>> = sys.patterns().ode_columns().iter().map(|c| vec![0.0; c.len()]).collect();
    sys.jacobian(&mut ws, 0.0, y, &d, &f0, &mut coloured).unwrap();

    // Dense: one state at a time, the same step rule as the solver's.
    let mut dense = vec![vec![0.0; n]; n]; // dense[col][row]
    let mut yp = y.to_vec();
    for (j, col) in dense.iter_mut().enumerate() {
        yp[j] = y[j] + (y[j].abs() * 1e-7).max(sys.states().scale(j) * 1e-7);
        let h = yp[j] - y[j];
        ws.set_warm_start(&base);
        sys.rhs(&mut ws, 0.0, &yp, &d, col).unwrap();
        for (v, f) in col.iter_mut().zip(&f0) {
            *v = (*v - f) / h;
        }
        yp[j] = y[j];
    }
    let names = sys.states().names();
    worst_difference(sys.patterns().ode_columns(), &coloured, &dense, sys.states().scales(), &|r, j| {
        format!("d{}/d{}", names[r], names[j])
    })
}

/// The finite-difference step of DAE unknown `j` at value `v`: `System::dae_probe` (private)
/// restated, with the unknown's scale `unknown_scale(j)`. (`dae_probe` reads `z_scale[j - n_y]`,
/// not `z_scale[dae_z[j - n_y]]`; the two agree in every model in models/, where dae_z[k] = k
/// and every algebraic unknown has the 1e-3 m scale.)
fn dae_probe(sys: &System, j: usize, v: f64) -> f64 {
    if j < sys.n_states() {
        (v.abs() * 1e-7).max(sys.states().scale(j) * 1e-7)
    } else {
        (sys.unknown_scale(j) * 1e-7).max(v.abs() * 4.0 * f64::EPSILON.sqrt() * 1e-4)
    }
}

/// The DAE's coloured Jacobian against the dense one at the states y, the algebraic unknowns
/// solved for (y, d) and then each moved by `dz[k]` (in [-1, 1]) times `Z_PERTURBATION` of its
/// scale.
fn compare_dae(sys: &System, y: &[f64], d: &[f64], dz: &[f64]) -> Worst {
    let n_y = sys.n_states();
    let n = sys.n_unknowns();
    let mut ws = sys.workspace();
    let mut d = d.to_vec();
    sys.update_discrete(&mut ws, 0.0, y, &mut d).unwrap();
    let mut x = sys.dae_unknowns(&ws, y);
    for (k, u) in dz.iter().enumerate() {
        x[n_y + k] += u * Z_PERTURBATION * sys.unknown_scale(n_y + k);
    }
    let mut f0 = vec![0.0; n];
    // the coupler nodes solved at x, then f0 from the warm start every probe restarts from (as
    // in `compare`)
    sys.dae_residual(&mut ws, 0.0, &x, &d, &mut f0).unwrap();
    let base = ws.warm_start();
    sys.dae_residual(&mut ws, 0.0, &x, &d, &mut f0).unwrap();
    ws.set_warm_start(&base);
    let mut coloured: Vec<Vec<f64>> = sys.patterns().dae_columns().iter().map(|c| vec![0.0; c.len()]).collect();
    sys.dae_jacobian(&mut ws, 0.0, &x, &d, &f0, &mut coloured).unwrap();

    // Dense: one unknown at a time, the solver's probe, each from the same warm start.
    let mut dense = vec![vec![0.0; n]; n]; // dense[col][row]
    let mut xp = x.clone();
    for (j, col) in dense.iter_mut().enumerate() {
        xp[j] = x[j] + dae_probe(sys, j, x[j]);
        let h = xp[j] - x[j];
        ws.set_warm_start(&base);
        sys.dae_residual(&mut ws, 0.0, &xp, &d, col).unwrap();
        for (v, f) in col.iter_mut().zip(&f0) {
            *v = (*v - f) / h;
        }
        xp[j] = x[j];
    }
    let scale: Vec<f64> = (0..n).map(|j| sys.unknown_scale(j)).collect();
    let row = |r: usize| {
        if r < n_y {
            format!("d{}", sys.states().name(r))
        } else {
            format!("residual({})", sys.unknown_name(r))
        }
    };
    worst_difference(sys.patterns().dae_columns(), &coloured, &dense, &scale, &|r, j| {
        format!("{}/d({})", row(r), sys.unknown_name(j))
    })
}

fn dense_checked(sys: &System) -> bool {
    sys.n_unknowns() <= MAX_DENSE_UNKNOWNS
}

/// How `check_points` places its random points, from u drawn in `u` for each state.
struct Points {
    u: std::ops::Range<f64>,
    y: fn(&System, &[f64]) -> Vec<f64>,
    /// Also check exactly at y0 in every discrete configuration.
    at_y0: bool,
}

/// Near y0, within 30 % of each state's value (of its scale where y0 is zero).
const NEAR_Y0: Points = Points {
    u: -0.3..0.3,
    y: |sys, u| {
        sys.states()
            .initial()
            .iter()
            .zip(u)
            .zip(sys.states().scales())
            .map(|((y0, u), s)| if *y0 != 0.0 { y0 * (1.0 + u) } else { u * s })
            .collect()
    },
    at_y0: true,
};

/// Far from y0: each state between 0 and 4 times its value (within 2 of its scales where y0 is
/// zero).
const FAR_FROM_Y0: Points = Points {
    u: 0.0..4.0,
    y: |sys, u| {
        sys.states()
            .initial()
            .iter()
            .zip(u)
            .zip(sys.states().scales())
            .map(|((y0, u), s)| if *y0 != 0.0 { y0 * u } else { (u - 2.0) * s })
            .collect()
    },
    at_y0: false,
};

/// One model at `n_cases` random points (and at y0 if `points` says so), in each discrete
/// configuration, the algebraic DAE unknowns moved off their solution: its report, or the first
/// failure with it.
fn check_points(case: &Case, n_cases: u32, points: &Points) -> Result<String, String> {
    let sys = &case.sys;
    let n = sys.n_states();
    let n_z = sys.algebraic().dae_z().len();
    let dense = dense_checked(sys);
    // a failing point of a big model is not worth shrinking (each try is a dense Jacobian)
    let max_shrink_iters = if sys.n_unknowns() > 400 { 0 } else { 256 };
    let mut runner =
        TestRunner::new(Config { cases: n_cases, max_shrink_iters, failure_persistence: None, ..Config::default() });
    let worst = Mutex::new((Worst::default(), Worst::default()));
    let seconds = Mutex::new((0.0, 0.0));
    let at_point = |y: &[f64], d: &[f64], dz: &[f64]| -> Result<(), String> {
        let t = Instant::now();
        let ode = compare(sys, y, d);
        seconds.lock().unwrap().0 += t.elapsed().as_secs_f64();
        worst.lock().unwrap().0.merge(&ode);
        ode.check("ODE")?;
        if dense {
            let t = Instant::now();
            let dae = compare_dae(sys, y, d, dz);
            seconds.lock().unwrap().1 += t.elapsed().as_secs_f64();
            worst.lock().unwrap().1.merge(&dae);
            dae.check("DAE")?;
        }
        Ok(())
    };
    let strategy =
        (prop::collection::vec(points.u.clone(), n), prop::collection::vec(-1.0f64..1.0, n_z), 0..case.ds.len());
    let result = runner
        .run(&strategy, |(u, dz, di)| at_point(&(points.y)(sys, &u), &case.ds[di], &dz).map_err(TestCaseError::fail));
    let mut failure = match result {
        Ok(()) => None,
        Err(TestError::Fail(reason, (u, dz, di))) if n + n_z <= 50 => {
            Some(format!("{reason} (discrete configuration {di}, u = {u:?}, dz = {dz:?})"))
        }
        Err(TestError::Fail(reason, (_, _, di))) => Some(format!("{reason} (discrete configuration {di})")),
        Err(e) => Some(e.to_string()),
    };
    // and exactly at y0 in every discrete configuration, the unknowns consistent
    if points.at_y0 {
        for (di, d) in case.ds.iter().enumerate() {
            if let Err(e) = at_point(sys.states().initial(), d, &vec![0.0; n_z]) {
                failure.get_or_insert(format!("{e} (at y0, discrete configuration {di})"));
            }
        }
    }
    let (ode, dae) = worst.into_inner().unwrap();
    let (ode_s, dae_s) = seconds.into_inner().unwrap();
    let mut report = format!(
        "{}: {} discrete configurations, {n_cases} random points{}\n  \
         ODE ({ode_s:.1} s): {n} states, {} non-zeros, {} colours: {}",
        case.name,
        case.ds.len(),
        if points.at_y0 { " and y0" } else { "" },
        sys.jacobian_nonzeros(),
        sys.patterns().ode_colours().len(),
        ode.summary()
    );
    if dense {
        report += &format!(
            "\n  DAE ({dae_s:.1} s): {} unknowns ({n_z} algebraic), {} non-zeros, {} colours: {}",
            sys.n_unknowns(),
            sys.patterns().dae_nonzeros(),
            sys.patterns().dae_colours().len(),
            dae.summary()
        );
    } else {
        report += &format!(
            "\n  DAE: dense check skipped, and the ODE's checked at y0 only: {} unknowns is above \
             {MAX_DENSE_UNKNOWNS} (a dense check is O(n^2); the 25-, 75- and 150-car trains have the same structure)",
            sys.n_unknowns()
        );
    }
    match failure {
        None => Ok(report),
        Some(f) => Err(format!("{}: {f}\n{report}", case.name)),
    }
}

/// Prints the reports and fails with every model's first failure.
fn report(results: Vec<Result<String, String>>, start: Instant) {
    let mut failures = Vec::new();
    for r in results {
        match r {
            Ok(report) => println!("{report}"),
            Err(f) => {
                println!("FAILED {f}");
                failures.push(f.lines().next().unwrap_or_default().to_string());
            }
        }
    }
    println!("all models: {:.1} s", start.elapsed().as_secs_f64());
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Runs `f` on every item, on as many threads as there are cores (at most 4: the dense matrices
/// of the biggest models take 140 MB each), the biggest first (`size`); the results in the order
/// of `items`.
fn on_every<I: Sync, T: Send>(items: &[I], size: impl Fn(&I) -> usize, f: impl Fn(&I) -> T + Sync) -> Vec<T> {
    let mut order: Vec<usize> = (0..items.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(size(&items[i])));
    let next = AtomicUsize::new(0);
    let results: Vec<Mutex<Option<T>>> = items.iter().map(|_| Mutex::new(None)).collect();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(4);
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(&i) = order.get(k) else { break };
                let r = f(&items[i]);
                *results[i].lock().unwrap() = Some(r);
            });
        }
    });
    results.into_iter().map(|r| r.into_inner().unwrap().unwrap()).collect()
}

#[test]
fn coloured_jacobian_equals_dense_for_every_model() {
    let start = Instant::now();
    let cases = cases();
    let results = on_every(
        &cases,
        |c| c.sys.n_unknowns(),
        |case| {
            // fewer random points for big models (a dense Jacobian costs n evaluations)
            let n = case.sys.n_unknowns();
            let n_cases = if !dense_checked(&case.sys) {
                0
            } else if n > 400 {
                4
            } else if n > 50 {
                12
            } else {
                48
            };
            check_points(case, n_cases, &NEAR_Y0)
        },
    );
    report(results, start);
}

/// The small models far from y0. Near y0 (and at the scenarios' samples: a piston crosses its
/// travel between two) every valve piston rests on a stop, where its force balance reads no
/// pressure and those entries are zero in both Jacobians; far from it the pistons stroke.
#[test]
fn coloured_jacobian_equals_dense_far_from_y0() {
    let start = Instant::now();
    let cases: Vec<Case> = cases().into_iter().filter(|c| c.sys.n_unknowns() <= MAX_FAR_UNKNOWNS).collect();
    let results = on_every(&cases, |c| c.sys.n_unknowns(), |case| check_points(case, FAR_POINTS, &FAR_FROM_Y0));
    report(results, start);
}

/// The ODE comparison can fail: a dense Jacobian of a coupled model has entries off the diagonal,
/// and dropping one from the pattern is detected.
#[test]
fn comparison_detects_a_missing_pattern_entry() {
    let (_, mut sys) = load(&repo("models/two_reservoirs.yaml"));
    let w = compare(&sys, sys.states().initial(), sys.discrete().initial());
    assert!(w.check("ODE").is_ok() && w.e_out == 0.0, "{w:?}");
    // remove d(tank_b.m)/d(tank_a.m) from the pattern: column 0 loses row 1
    sys.patterns_mut_for_tests().ode_columns[0].retain(|&r| r != 1);
    let w = compare(&sys, sys.states().initial(), sys.discrete().initial());
    assert!(w.e_out > 0.1, "a missing coupling must show up: {w:?}");
    assert!(w.at_out.contains("tank_b") && w.at_out.contains("tank_a"), "{w:?}");
}

/// The DAE comparison can fail too: an entry missing from `dae_columns` (a state's row, an algebraic
/// unknown's residual row) shows up outside the pattern, and two columns that share a row in one
/// colour show up inside it.
#[test]
fn dae_comparison_detects_a_missing_pattern_entry_and_a_bad_colouring() {
    // the ECP manifold valve with its solenoid energised: the piston stroke is a DAE unknown
    let model = || {
        let (_, sys) = load(&repo("models/ecp_valve.yaml"));
        let mut d = sys.discrete().initial().to_vec();
        d[sys.discrete_index("solenoid.value").expect("solenoid.value")] = 1.0;
        let unknown = |name: &str| (0..sys.n_unknowns()).find(|&j| sys.unknown_name(j) == name).expect(name);
        let (stroke, receiver, reservoir) =
            (unknown("algebraic valve.chamber.stroke"), unknown("receiver.m"), unknown("auxiliary_reservoir.m"));
        (sys, d, stroke, receiver, reservoir)
    };
    let (sys, d, stroke, receiver, reservoir) = model();
    // the pilot chamber filled until the piston is between its stops (at y0 it rests on the
    // lower one, and its force balance reads no pressure)
    let stroke_at = |factor: f64| {
        let mut y = sys.states().initial().to_vec();
        y[(0..sys.n_states()).find(|&j| sys.states().name(j) == "valve.chamber.m").unwrap()] *= factor;
        let (mut ws, mut d) = (sys.workspace(), d.clone());
        sys.update_discrete(&mut ws, 0.0, &y, &mut d).unwrap();
        (sys.dae_unknowns(&ws, &y)[stroke], y)
    };
    let full_stroke = stroke_at(6.0).0;
    assert!(stroke_at(1.0).0 == 0.0 && full_stroke > 0.0);
    let y = (10..60)
        .map(|k| stroke_at(k as f64 / 10.0))
        .find(|(s, _)| *s > 0.2 * full_stroke && *s < 0.8 * full_stroke)
        .expect("a chamber pressure with the piston between its stops")
        .1;
    let no_dz = vec![0.0; sys.algebraic().dae_z().len()];
    let w = compare_dae(&sys, &y, &d, &no_dz);
    assert!(w.check("DAE").is_ok() && w.e_out == 0.0, "{w:?}");

    // d(receiver.m)/dt no longer depends on the stroke
    let (mut sys, ..) = model();
    assert!(sys.patterns().dae_columns()[stroke].contains(&receiver));
    sys.patterns_mut_for_tests().dae_columns[stroke].retain(|&r| r != receiver);
    let w = compare_dae(&sys, &y, &d, &no_dz);
    assert!(w.e_out > 0.1, "a missing coupling must show up: {w:?}");
    assert!(w.at_out.contains("dreceiver.m/") && w.at_out.contains("stroke"), "{w:?}");

    // the piston's force balance no longer depends on the auxiliary reservoir's pressure
    let (mut sys, ..) = model();
    assert!(sys.patterns().dae_columns()[reservoir].contains(&stroke));
    sys.patterns_mut_for_tests().dae_columns[reservoir].retain(|&r| r != stroke);
    let w = compare_dae(&sys, &y, &d, &no_dz);
    assert!(w.e_out > 0.1, "a missing coupling must show up: {w:?}");
    assert!(w.at_out.contains("residual(algebraic valve.chamber.stroke)/d(auxiliary_reservoir.m)"), "{w:?}");

    // the reservoir and the stroke in one colour: they share the rows of both
    let (mut sys, ..) = model();
    sys.patterns_mut_for_tests().dae_colours.retain(|c| !c.contains(&stroke));
    sys.patterns_mut_for_tests().dae_colours.iter_mut().find(|c| c.contains(&reservoir)).unwrap().push(stroke);
    let w = compare_dae(&sys, &y, &d, &no_dz);
    assert!(w.e_in > 0.1, "mixed columns must show up: {w:?}");
}

/// A system's DAE at its initial state: the workspace after the evaluation there, x, the
/// discrete states, the residual and the coloured Jacobian.
struct InitialPoint {
    ws: consist::system::Workspace,
    x: Vec<f64>,
    d: Vec<f64>,
    f0: Vec<f64>,
    jacobian: Vec<Vec<f64>>,
}

fn initial_point(sys: &System) -> InitialPoint {
    let mut ws = sys.workspace();
    let (y, d) = (sys.states().initial().to_vec(), sys.discrete().initial().to_vec());
    sys.solve_algebraic(&mut ws, 0.0, &y, &d).unwrap();
    let x = sys.dae_unknowns(&ws, &y);
    let mut f0 = vec![0.0; x.len()];
    sys.dae_residual(&mut ws, 0.0, &x, &d, &mut f0).unwrap();
    let mut jacobian: Vec<Vec<f64>> = sys.patterns().dae_columns().iter().map(|c| vec![0.0; c.len()]).collect();
    sys.dae_jacobian(&mut ws, 0.0, &x, &d, &f0, &mut jacobian).unwrap();
    InitialPoint { ws, x, d, f0, jacobian }
}

/// The stepper's refresh of the bodies' columns alone (`System::dae_jacobian_columns` with a
/// colouring of `System::motion_unknowns`' columns) gives those columns as the full coloured
/// Jacobian does, and leaves the others as they were, on the 75-car ECP train at y0 with its
/// coupler nodes solved inside f.
#[test]
fn motion_columns_refresh_equals_the_full_jacobian_there() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/train_75_ecp.yaml");
    let (_, sys) = consist::load_system(&path).unwrap();
    let InitialPoint { mut ws, x, d, f0, jacobian: full } = initial_point(&sys);
    let columns = sys.patterns().dae_columns();
    let motion = sys.motion_unknowns();
    let colours = consist::compiler::colour_columns(columns, x.len(), |j| motion[j]);
    assert!(colours.len() < sys.patterns().dae_colours().len(), "{} colours", colours.len());
    // Both ways: every component evaluated, and the mechanical ones alone (what the stepper uses).
    assert!(sys.has_mechanical_phases(), "the train's motion columns reach the mechanics' rows only");
    for mechanical_only in [false, true] {
        let mut part: Vec<Vec<f64>> = columns.iter().map(|c| vec![f64::NAN; c.len()]).collect();
        if mechanical_only {
            sys.motion_jacobian_columns(&mut ws, 0.0, &x, &d, &f0, &mut part, &colours).unwrap();
        } else {
            sys.dae_jacobian_columns(&mut ws, 0.0, &x, &d, &f0, &mut part, &colours).unwrap();
        }
        let mut checked = 0;
        for (j, (a, b)) in full.iter().zip(&part).enumerate() {
            if motion[j] {
                let norm = a.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-300);
                for (va, vb) in a.iter().zip(b) {
                    assert!(
                        (va - vb).abs() <= 1e-9 * norm,
                        "column {j} `{}` (mechanical only: {mechanical_only}): {va} against {vb}",
                        sys.unknown_name(j)
                    );
                }
                checked += 1;
            } else {
                assert!(b.iter().all(|v| v.is_nan()), "column {j} `{}` was touched", sys.unknown_name(j));
            }
        }
        assert_eq!(checked, 2 * 78, "two columns per body (75 cars, 3 locomotives)");
    }
}

/// The DAE's colouring: no row holds two columns of one colour, and on every model it takes no
/// more colours than its densest row has entries plus two (the bound is the densest row; largest
/// first reaches it on the ECP trains and the rack, where natural order took one more).
#[test]
fn dae_colouring_is_valid_and_near_its_lower_bound() {
    for Case { name, sys, .. } in cases() {
        let cols = sys.patterns().dae_columns();
        let colours = sys.patterns().dae_colours();
        let mut colour_of = vec![usize::MAX; cols.len()];
        for (c, group) in colours.iter().enumerate() {
            for &j in group {
                assert_eq!(colour_of[j], usize::MAX, "{name}: column {j} in two colours");
                colour_of[j] = c;
            }
        }
        assert!(colour_of.iter().all(|&c| c != usize::MAX), "{name}: a column without a colour");
        let mut row_entries: Vec<Vec<usize>> = vec![Vec::new(); cols.len()];
        for (j, rows) in cols.iter().enumerate() {
            for &r in rows {
                row_entries[r].push(colour_of[j]);
            }
        }
        for (r, used) in row_entries.iter_mut().enumerate() {
            let n = used.len();
            used.sort_unstable();
            used.dedup();
            assert_eq!(used.len(), n, "{name}: row {r} has two columns of one colour");
        }
        let densest = row_entries.iter().map(Vec::len).max().unwrap_or(0);
        assert!(colours.len() <= densest + 2, "{name}: {} colours, densest row {densest}", colours.len());
        if name.contains("ecp") || name.contains("s4200") {
            assert_eq!(colours.len(), densest, "{name}");
        }
    }
}

/// The Newton matrix refactorised on a kept pivot sequence solves as the same matrix factorised
/// with a fresh pivot search does, on every model: W at one step size, then refactorised at
/// another (what the stepper does after an h change), against a pivoting factorisation at that
/// step size. The two solutions agree to round-off against the solution's size.
#[test]
fn refactorised_newton_matrix_solves_as_a_pivoting_one() {
    use consist::solver::linear::{Factored, NewtonMatrix};
    let (cases, mut refactorised) = (cases(), 0);
    let n_models = cases.len();
    for Case { name, sys, .. } in cases {
        let InitialPoint { f0, jacobian: jac, .. } = initial_point(&sys);
        let mut w = NewtonMatrix::new(&sys).unwrap();
        assert_eq!(w.factor(0.29e-3, &jac).unwrap(), Factored::Pivoted, "{name}: the first factorisation pivots");
        let how = w.factor(0.29e-2, &jac).unwrap();
        refactorised += usize::from(how == Factored::Refactored);
        // A right side with every row non-zero, of the residual's scale.
        let b: Vec<f64> = f0.iter().enumerate().map(|(i, v)| v + 1e-3 * (1.0 + (i as f64).sin())).collect();
        let mut kept = b.clone();
        w.solve(&mut kept);
        w.forget_pivots();
        assert_eq!(w.factor(0.29e-2, &jac).unwrap(), Factored::Pivoted, "{name}");
        let mut fresh = b.clone();
        w.solve(&mut fresh);
        let size = fresh.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let diff = kept.iter().zip(&fresh).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(diff <= 1e-9 * size, "{name} ({how:?}): solutions differ by {diff:e}, size {size:e}");
    }
    // The step size's change keeps the pivots acceptable on most models (else nothing was tested).
    assert!(2 * refactorised > n_models, "{refactorised} of {n_models} refactorised");
}
