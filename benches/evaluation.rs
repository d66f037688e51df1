//! The cost of one evaluation of the DAE residual (criterion group `evaluation`), against train
//! length: the ECP train at 25, 75, 150 and 300 cars, at its initial state (every component runs,
//! the coupler nodes are solved by their block Newton inside the evaluation). Linear scaling
//! would make the 300-car evaluation 4 times the 75-car one; the README ("Where the cost went")
//! gives the measured ratio and why it is more (the train's data outgrows the core's caches).
//! `train_N_ecp_bodies`: the rows of every body alone (`System::window_residual` on the window of
//! all bodies), what one evaluation of the bodies' substeps costs (`solver/multirate.rs`).
//!
//! Group `newton_matrix`: the stage Newton's linear algebra on the 75- and 300-car trains at their
//! initial state, W = M - c J with the coloured Jacobian there: a refactorisation on the kept
//! pivot sequence (`static_lu`, what nearly every factorisation is), one solve, and for comparison
//! a factorisation that searches for its pivots (faer's LU with partial pivoting, on the COLAMD
//! order computed once), which every factorisation was before.
//!
//! Group `bodies_newton_matrix`: the substeps' Newton matrix of the window of every body
//! (`solver/banded.rs`, kl 3 and ku 2) on the 75- and 300-car trains at their initial state: a
//! factorisation and a solve, which the substeps do once per new step size and once per Newton
//! iteration; and the same matrix by positions first (`solver/body_chain.rs`, `chain_*`), as the
//! substeps factorise it where it is diagonally dominant.
//! Run: `cargo bench --bench evaluation`.
use consist::solver::linear::NewtonMatrix;
use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;

/// The ECP train of `cars` cars at its initial state: the system, a workspace with the algebraic
/// unknowns solved there, the DAE's unknowns x and the discrete states.
fn initial_train(cars: usize) -> (consist::system::System, consist::system::Workspace, Vec<f64>, Vec<f64>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(format!("train_{cars}_ecp.yaml"));
    let (_, sys) = consist::load_system(&path).unwrap();
    let mut ws = sys.workspace();
    let (y, d) = (sys.states().initial().to_vec(), sys.discrete().initial().to_vec());
    sys.solve_algebraic(&mut ws, 0.0, &y, &d).unwrap();
    let x = sys.dae_unknowns(&ws, &y);
    (sys, ws, x, d)
}

fn evaluation(c: &mut Criterion) {
    let mut g = c.benchmark_group("evaluation");
    for cars in [25, 75, 150, 300] {
        let (sys, mut ws, x, d) = initial_train(cars);
        let mut out = vec![0.0; x.len()];
        g.bench_function(format!("train_{cars}_ecp_residual"), |b| {
            b.iter(|| sys.dae_residual(&mut ws, 0.0, &x, &d, &mut out).unwrap())
        });
        let bodies = sys.window(&sys.bodies());
        let mut rows = vec![0.0; bodies.unknowns().len()];
        g.bench_function(format!("train_{cars}_ecp_bodies"), |b| {
            b.iter(|| sys.window_residual(&mut ws, 0.0, &x, &d, &bodies, &mut rows).unwrap())
        });
    }
    g.finish();
}

fn newton_matrix(c: &mut Criterion) {
    let mut g = c.benchmark_group("newton_matrix");
    for cars in [75, 300] {
        let (sys, mut ws, x, d) = initial_train(cars);
        let mut f0 = vec![0.0; x.len()];
        sys.dae_residual(&mut ws, 0.0, &x, &d, &mut f0).unwrap();
        let mut jac: Vec<Vec<f64>> = sys.patterns().dae_columns().iter().map(|c| vec![0.0; c.len()]).collect();
        sys.dae_jacobian(&mut ws, 0.0, &x, &d, &f0, &mut jac).unwrap();
        // A stage's c = (γ/2) h at h = 10 ms; alternated so that every call factorises anew.
        let c = 0.29 * 1e-2;
        let mut w = NewtonMatrix::new(&sys).unwrap();
        w.factor(c, &jac).unwrap();
        let mut k = 0u64;
        g.bench_function(format!("train_{cars}_ecp_refactorisation"), |b| {
            b.iter(|| {
                k += 1;
                w.factor(c * (1.0 + 1e-3 * (k % 2) as f64), &jac).unwrap()
            })
        });
        let mut rhs = f0.clone();
        g.bench_function(format!("train_{cars}_ecp_solve"), |b| {
            b.iter(|| {
                rhs.copy_from_slice(&f0);
                w.solve(&mut rhs)
            })
        });
        g.bench_function(format!("train_{cars}_ecp_pivoting_factorisation"), |b| {
            b.iter(|| {
                w.forget_pivots();
                w.factor(c, &jac).unwrap()
            })
        });
    }
    g.finish();
}

fn bodies_newton_matrix(c: &mut Criterion) {
    use consist::solver::banded::BandedLu;
    use consist::solver::body_chain::BodyChainLu;
    let mut g = c.benchmark_group("bodies_newton_matrix");
    for cars in [75, 300] {
        let (sys, mut ws, x, d) = initial_train(cars);
        let bodies = sys.window(&sys.bodies());
        let Ok(jac) = consist::solver::multirate::window_jacobian(&sys, &mut ws, 0.0, &x, &d, &bodies) else {
            panic!("the bodies' Jacobian of the {cars}-car train")
        };
        let m = jac.nrows();
        let columns: Vec<Vec<usize>> = (0..m).map(|j| (0..m).filter(|&i| jac[(i, j)] != 0.0).collect()).collect();
        let (kl, ku) = BandedLu::bandwidths(&columns);
        let values: Vec<Vec<f64>> =
            columns.iter().enumerate().map(|(j, rows)| rows.iter().map(|&i| jac[(i, j)]).collect()).collect();
        // W = I - c J at a substep's c = (γ/2) h, h = 10 ms.
        let mut w = BandedLu::new(m, kl, ku);
        g.bench_function(format!("train_{cars}_ecp_factorisation"), |b| {
            b.iter(|| {
                w.set_identity_minus(0.29 * 1e-2, &columns, &values);
                assert!(w.factor())
            })
        });
        let rhs: Vec<f64> = (0..m).map(|i| (i as f64).sin()).collect();
        let mut v = rhs.clone();
        g.bench_function(format!("train_{cars}_ecp_solve"), |b| {
            b.iter(|| {
                v.copy_from_slice(&rhs);
                w.solve(&mut v)
            })
        });
        // The same W by positions first (`solver/body_chain.rs`), as the substeps factorise it.
        assert!(BodyChainLu::fits(&columns));
        let mut chain = BodyChainLu::default();
        g.bench_function(format!("train_{cars}_ecp_chain_factorisation"), |b| {
            b.iter(|| assert!(chain.factor(0.29 * 1e-2, &columns, &values)))
        });
        // ... and for a new c with J already in the chain's layout, as between two Jacobians.
        g.bench_function(format!("train_{cars}_ecp_chain_factorisation_loaded"), |b| {
            b.iter(|| assert!(chain.factor_loaded(0.29 * 1e-2)))
        });
        g.bench_function(format!("train_{cars}_ecp_chain_solve"), |b| {
            b.iter(|| {
                v.copy_from_slice(&rhs);
                chain.solve(&mut v)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, evaluation, newton_matrix, bodies_newton_matrix);
criterion_main!(benches);
