//! The coloured finite-difference Jacobian (`System::jacobian`, built on the compiler's declared
//! sparsity pattern) against a dense finite-difference Jacobian that perturbs every state on its
//! own through `System::rhs`, for every model in models/, at random state points around y0 and
//! in every discrete configuration the models' scenarios pass through.
//!
//! A dense entry that is non-zero outside the declared pattern means the pattern is incomplete
//! (the Newton matrix would miss a coupling); a pattern entry that differs means the colouring
//! mixed two columns that share a row.

mod common;
use common::*;
use consist::system::System;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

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
            let mut ds = vec![sys.d0.clone()];
            for sc in &flat.scenarios {
                // every discrete configuration the scenario passes through
                let mut d = sys.d0.clone();
                for (_, idx, v) in consist::solver::resolve_commands(&sys, sc).unwrap() {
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

/// Worst (in-pattern relative difference, out-of-pattern relative magnitude) at (y, d).
fn compare(sys: &System, y: &[f64], d: &[f64]) -> (f64, f64, String) {
    let n = sys.n_states();
    let mut ws = sys.workspace();
    let mut d = d.to_vec();
    sys.update_discrete(&mut ws, 0.0, y, &mut d).unwrap();
    let mut f0 = vec![0.0; n];
    sys.rhs(&mut ws, 0.0, y, &d, &mut f0).unwrap();
    let base = ws.warm_start();
    let mut coloured: Vec<Vec<f64>> = sys.jac_cols.iter().map(|c| vec![0.0; c.len()]).collect();
    sys.jacobian(&mut ws, 0.0, y, &d, &f0, &mut coloured).unwrap();

    // Dense: one state at a time, the same step rule as the solver's.
    let mut dense = vec![vec![0.0; n]; n]; // dense[row][col]
    for j in 0..n {
        let mut yp = y.to_vec();
        yp[j] = y[j] + (y[j].abs() * 1e-7).max(sys.y_scale[j] * 1e-7);
        let h = yp[j] - y[j];
        ws.set_warm_start(&base);
        let mut fp = vec![0.0; n];
        sys.rhs(&mut ws, 0.0, &yp, &d, &mut fp).unwrap();
        for r in 0..n {
            dense[r][j] = (fp[r] - f0[r]) / h;
        }
    }
    // Row norms in scaled units: |J[r][j]| * y_scale[j].
    let row_norm: Vec<f64> =
        (0..n).map(|r| (0..n).map(|j| dense[r][j].abs() * sys.y_scale[j]).fold(0.0, f64::max)).collect();
    let mut worst_in: f64 = 0.0;
    let mut worst_out: f64 = 0.0;
    let mut where_ = String::new();
    for j in 0..n {
        let mut in_pattern = vec![false; n];
        for (k, &r) in sys.jac_cols[j].iter().enumerate() {
            in_pattern[r] = true;
            let scale = row_norm[r].max(1e-300);
            let e = (coloured[j][k] - dense[r][j]).abs() * sys.y_scale[j] / scale;
            if row_norm[r] > 0.0 && e > worst_in {
                worst_in = e;
                where_ = format!("d{}/d{}", sys.state_names[r], sys.state_names[j]);
            }
        }
        for r in 0..n {
            if !in_pattern[r] && dense[r][j] != 0.0 {
                let e = dense[r][j].abs() * sys.y_scale[j] / row_norm[r].max(1e-300);
                if e > worst_out {
                    worst_out = e;
                    where_ = format!("missing d{}/d{}", sys.state_names[r], sys.state_names[j]);
                }
            }
        }
    }
    (worst_in, worst_out, where_)
}

#[test]
fn coloured_jacobian_equals_dense_for_every_model() {
    for case in cases() {
        let sys = &case.sys;
        let n = sys.n_states();
        // fewer random points for big models (a dense Jacobian costs n evaluations)
        let n_cases = if n > 400 {
            4
        } else if n > 50 {
            12
        } else {
            48
        };
        let mut runner = TestRunner::new(Config { cases: n_cases, failure_persistence: None, ..Config::default() });
        let worst = std::cell::Cell::new((0.0f64, 0.0f64));
        let strategy = (prop::collection::vec(-0.3f64..0.3, n), 0..case.ds.len());
        let result = runner.run(&strategy, |(u, di)| {
            let y: Vec<f64> = sys
                .y0
                .iter()
                .zip(&u)
                .zip(&sys.y_scale)
                .map(|((y0, u), s)| if *y0 != 0.0 { y0 * (1.0 + u) } else { u * s })
                .collect();
            let (e_in, e_out, at) = compare(sys, &y, &case.ds[di]);
            let w = worst.get();
            worst.set((w.0.max(e_in), w.1.max(e_out)));
            prop_assert!(
                e_out <= 1e-9,
                "{}: {at}: dense entry {e_out:e} of the row norm outside the declared pattern",
                case.name
            );
            prop_assert!(e_in <= 1e-6, "{}: {at}: coloured and dense differ by {e_in:e} of the row norm", case.name);
            Ok(())
        });
        // and exactly at y0 in every discrete state
        for d in &case.ds {
            let (e_in, e_out, at) = compare(sys, &sys.y0, d);
            assert!(e_out <= 1e-9 && e_in <= 1e-6, "{} at y0: {at}: in-pattern {e_in:e}, outside {e_out:e}", case.name);
        }
        println!(
            "{}: {n} states, {} non-zeros, {} colours, {} discrete configurations: worst in-pattern difference {:.2e}, worst outside-pattern entry {:.2e} (of row norm)",
            case.name,
            sys.jacobian_nonzeros(),
            sys.colours.len(),
            case.ds.len(),
            worst.get().0,
            worst.get().1
        );
        result.unwrap();
    }
}

/// The test above can fail: a dense Jacobian of a coupled model has entries off the diagonal,
/// and dropping one from the pattern is detected.
#[test]
fn comparison_detects_a_missing_pattern_entry() {
    let (_, mut sys) = load(&repo("models/two_reservoirs.yaml"));
    let (e_in, e_out, _) = compare(&sys, &sys.y0.clone(), &sys.d0.clone());
    assert!(e_in <= 1e-6 && e_out == 0.0);
    // remove d(tank_b.m)/d(tank_a.m) from the pattern: column 0 loses row 1
    sys.jac_cols[0].retain(|&r| r != 1);
    let (_, e_out, at) = compare(&sys, &sys.y0.clone(), &sys.d0.clone());
    assert!(e_out > 0.1, "a missing coupling must show up: {e_out:e} {at}");
}
