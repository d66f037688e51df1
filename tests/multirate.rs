//! The multirate refinement (`solver/multirate.rs`) against the whole system: a window's rows
//! evaluated by its own components equal the whole evaluation's on every model with car bodies,
//! its difference Jacobian is the whole one's block, and a refined run ends where single-rate
//! steps do.

use consist::system::System;
use std::path::{Path, PathBuf};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn models_with_bodies() -> Vec<(String, System)> {
    let mut paths: Vec<_> = std::fs::read_dir(repo("models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    paths.sort();
    paths
        .into_iter()
        .map(|p| (p.file_stem().unwrap().to_string_lossy().into_owned(), consist::load_system(&p).unwrap().1))
        .filter(|(_, sys)| !sys.bodies().is_empty())
        .collect()
}

/// A state with every body moved off its initial position and speed (s: a few centimetres of
/// slack taken up or run in; v: a few cm/s apart), so that every gear carries a force; the
/// algebraic unknowns solved for it. Returns the workspace, the DAE unknowns and the discrete
/// states.
fn moving_state(sys: &System) -> (consist::system::Workspace, Vec<f64>, Vec<f64>) {
    let mut ws = sys.workspace();
    let (mut y, d) = (sys.states().initial().to_vec(), sys.discrete().initial().to_vec());
    for (k, &b) in sys.bodies().iter().enumerate() {
        let r = sys.state_unknowns(b);
        y[r.start] += 0.02 * ((k * 7 % 5) as f64 - 2.0);
        y[r.start + 1] += 0.03 * ((k * 3 % 4) as f64 - 1.5);
    }
    sys.solve_algebraic(&mut ws, 0.0, &y, &d).unwrap();
    let x = sys.dae_unknowns(&ws, &y);
    (ws, x, d)
}

/// At a state with every body moving at its own speed (so every gear carries a force), the rows
/// of a window at the head, one in the middle and one at the tail, evaluated by the window's
/// components alone, are bit for bit the whole evaluation's.
#[test]
fn window_rows_are_the_whole_evaluations() {
    let cases = models_with_bodies();
    assert!(cases.len() >= 8, "{} models with bodies", cases.len());
    for (name, sys) in &cases {
        let (mut ws, x, d) = moving_state(sys);
        let bodies = sys.bodies();
        let start = ws.warm_start();
        let mut whole = vec![0.0; x.len()];
        sys.dae_residual(&mut ws, 1.0, &x, &d, &mut whole).unwrap();
        let n = bodies.len();
        let windows = [0..n.min(3), n / 2..(n / 2 + 5).min(n), n.saturating_sub(2)..n];
        for range in windows {
            let w = sys.window(&bodies[range.clone()]);
            assert!(!w.unknowns().is_empty());
            ws.set_warm_start(&start);
            let mut rows = vec![f64::NAN; w.unknowns().len()];
            sys.window_residual(&mut ws, 1.0, &x, &d, &w, &mut rows).unwrap();
            for (k, &i) in w.unknowns().iter().enumerate() {
                assert_eq!(
                    rows[k].to_bits(),
                    whole[i].to_bits(),
                    "{name}: bodies {range:?}, row `{}`: window {} against whole {}",
                    sys.unknown_name(i),
                    rows[k],
                    whole[i]
                );
            }
        }
    }
}

/// A window's rows read no discrete state but those it names (`Window::discrete_states`, which
/// the segments' row cache compares to keep its anchors across a valve's switch elsewhere): with
/// every other discrete state NaN, the rows of the window of every body are bit for bit the
/// same, on every model with bodies. And on the ECP train the brake side's are not among them.
#[test]
fn window_rows_read_only_their_own_discrete_states() {
    for (name, sys) in &models_with_bodies() {
        let (mut ws, x, d) = moving_state(sys);
        let w = sys.window(&sys.bodies());
        let start = ws.warm_start();
        let mut rows = vec![0.0; w.unknowns().len()];
        sys.window_residual(&mut ws, 1.0, &x, &d, &w, &mut rows).unwrap();
        let mut poisoned = vec![f64::NAN; d.len()];
        w.discrete_states().iter().for_each(|&i| poisoned[i] = d[i]);
        ws.set_warm_start(&start);
        let mut again = vec![0.0; w.unknowns().len()];
        sys.window_residual(&mut ws, 1.0, &x, &poisoned, &w, &mut again).unwrap();
        for (k, (a, b)) in rows.iter().zip(&again).enumerate() {
            assert_eq!(a.to_bits(), b.to_bits(), "{name}: row `{}`", sys.unknown_name(w.unknowns()[k]));
        }
        if name == "train_75_ecp" {
            assert!(w.discrete_states().len() < d.len() / 2, "{name}: {} of {}", w.discrete_states().len(), d.len());
        }
    }
}

/// The window's Jacobian block by its own differences equals the whole coloured Jacobian's
/// entries there.
#[test]
fn window_jacobian_is_the_whole_jacobians_block() {
    let path = repo("models/train_75_ecp.yaml");
    let (_, sys) = consist::load_system(&path).unwrap();
    let (mut ws, x, d) = moving_state(&sys);
    let bodies = sys.bodies();
    let mut f0 = vec![0.0; x.len()];
    sys.dae_residual(&mut ws, 1.0, &x, &d, &mut f0).unwrap();
    let mut jac: Vec<Vec<f64>> = sys.patterns().dae_columns().iter().map(|c| vec![0.0; c.len()]).collect();
    sys.dae_jacobian(&mut ws, 1.0, &x, &d, &f0, &mut jac).unwrap();
    for w in [sys.window(&bodies[30..40]), sys.window(&bodies)] {
        assert_window_block(&sys, &mut ws, &x, &d, &jac, &w);
    }
}

/// The window's coloured differences against the whole Jacobian `jac`'s entries.
fn assert_window_block(
    sys: &System,
    ws: &mut consist::system::Workspace,
    x: &[f64],
    d: &[f64],
    jac: &[Vec<f64>],
    w: &consist::system::Window,
) {
    let block = consist::solver::multirate::window_jacobian(sys, ws, 1.0, x, d, w).unwrap_or_else(|_| panic!());
    let cols = sys.patterns().dae_columns();
    for (b, &j) in w.unknowns().iter().enumerate() {
        let largest = jac[j].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, &i) in w.unknowns().iter().enumerate() {
            let whole = cols[j].iter().position(|&r| r == i).map_or(0.0, |k| jac[j][k]);
            let ours = block[(a, b)];
            assert!(
                (ours - whole).abs() <= 1e-5 * largest,
                "d `{}` / d `{}`: window {ours} against whole {whole}",
                sys.unknown_name(i),
                sys.unknown_name(j)
            );
        }
    }
}

/// The multirate refinement against single-rate steps on the 75-car stops, ECP and conventional
/// (an independent integration at the same tolerance): the run refines windows and integrates
/// every body apart from the brake side in more than 20 steps (nothing on the brake side reads
/// the bodies), factorises the windows' Newton matrices by positions first, takes fewer
/// whole-system evaluations, and every body ends where the single-rate
/// run puts it, within 0.05 m and 1 mm/s; the stopping distances agree within 0.05 m
/// (tests/figures.rs pins them to 0.5 m).
#[test]
fn refined_run_ends_where_the_single_rate_run_does() {
    for model in ["train_75_ecp", "train_75_conventional"] {
        refined_run_ends_where_single_rate_does(model);
    }
}

fn refined_run_ends_where_single_rate_does(model: &str) {
    let path = repo(&format!("models/{model}.yaml"));
    let (flat, sys) = consist::load_system(&path).unwrap();
    let plan = flat.scenarios.iter().find(|s| s.name == "stop").unwrap().plan(&sys).unwrap();
    let multirate = consist::solver::Options {
        multirate: Some(consist::solver::multirate::Settings::default()),
        ..Default::default()
    };
    let single = consist::solver::Options { multirate: None, ..multirate.clone() };
    let runs = [&multirate, &single].map(|o| consist::solver::simulate(&sys, &plan, o, &mut |_| {}).unwrap());
    let (refined, reference) = (&runs[0], &runs[1]);
    assert!(refined.stats.multirate_steps > 20, "{model}: {:?}", refined.stats);
    assert!(refined.stats.mechanics_steps > 20, "{model}: {:?}", refined.stats);
    // The windows' Newton matrices are diagonally dominant in the velocities: at least nine in
    // ten factorised by positions first (solver/body_chain.rs), not by the pivoting banded LU.
    let (all, banded) = (refined.stats.window_factorizations, refined.stats.window_banded_factorizations);
    assert!(all > 0 && 10 * banded <= all, "{model}: {banded} of {all} window factorisations banded");
    assert_eq!(reference.stats.multirate_steps, 0);
    assert!(
        refined.stats.rhs_evaluations < reference.stats.rhs_evaluations,
        "{} against {}",
        refined.stats.rhs_evaluations,
        reference.stats.rhs_evaluations
    );
    let last = |run: &consist::solver::Run, name: &str| {
        let o = sys.output_index(name).unwrap_or_else(|| panic!("no output {name}"));
        let k = run.output_columns.iter().position(|&c| c == o).unwrap_or_else(|| panic!("{name} not recorded"));
        run.outputs.last().unwrap()[k]
    };
    for b in sys.bodies() {
        let name = sys.components().name(b);
        let (s, v) = (format!("{name}.s"), format!("{name}.v"));
        let ds = (last(refined, &s) - last(reference, &s)).abs();
        let dv = (last(refined, &v) - last(reference, &v)).abs();
        assert!(ds < 0.05 && dv < 1e-3, "{model}: {s}: {ds} m apart, {v}: {dv} m/s apart");
    }
}

/// The window of every body starts its substeps with the whole Jacobian's block unless it computed
/// its own at a later point: the whole Jacobian is kept for many steps, and its bodies' columns
/// were from the brake application while the run-in front's substeps recomputed the window's
/// (on the 300-car stop 142 window Jacobians with the whole one copied at every step, 20 so).
#[test]
fn the_window_keeps_its_jacobian_when_newer_than_the_whole_ones() {
    let sys = consist::load_system(&repo("models/train_25_ecp.yaml")).unwrap().1;
    let mut mr = consist::solver::multirate::Multirate::new(&sys, Default::default()).unwrap();
    mr.use_all_bodies(&sys);
    let columns = sys.patterns().dae_columns();
    let constant = |v: f64| -> Vec<Vec<f64>> { columns.iter().map(|rows| vec![v; rows.len()]).collect() };
    let (first, second) = (constant(1.0), constant(2.0));
    let entries = |mr: &consist::solver::multirate::Multirate| -> Vec<f64> {
        mr.window_jacobian_values().expect("a window").iter().flatten().copied().collect()
    };
    mr.set_jacobian(1.0, |j| (&columns[j][..], &first[j][..]));
    let at_one = entries(&mr);
    assert!(!at_one.is_empty() && at_one.iter().all(|&v| v == 1.0), "copied from the whole Jacobian at t = 1");
    mr.set_jacobian(0.5, |j| (&columns[j][..], &second[j][..]));
    assert_eq!(entries(&mr), at_one, "a whole Jacobian from before the block's is not copied");
    mr.set_jacobian(2.0, |j| (&columns[j][..], &second[j][..]));
    assert!(entries(&mr).iter().all(|&v| v == 2.0), "a later whole Jacobian is");
}

/// A stage that holds the bodies solves the brake side as the whole stage does: nothing on the
/// brake side reads the bodies, so W is block triangular (`Stepper::set_mechanics`). One step
/// of 10 ms from the 75-car ECP stop at 6 s (the brakes applying since 5 s), held from its start
/// against not held: the brake side's unknowns agree within their Newton tolerance (the increment
/// test is at 1e-3 of the error tolerance; 0.05 of it is allowed per unknown), and the held step
/// leaves the bodies to the caller.
#[test]
fn a_held_stage_solves_the_brake_side_as_the_whole_stage() {
    use consist::solver::trbdf2::{Stepper, Tolerances};
    let path = repo("models/train_75_ecp.yaml");
    let (flat, sys) = consist::load_system(&path).unwrap();
    let mut plan = flat.scenarios.iter().find(|s| s.name == "stop").unwrap().plan(&sys).unwrap();
    plan.duration_s = 6.0;
    plan.recording = consist::solver::Recording::All;
    let opts = consist::solver::Options::default();
    let run = consist::solver::simulate(&sys, &plan, &opts, &mut |_| {}).unwrap();
    let (y, d) = (run.states.last().unwrap().clone(), run.discrete.last().unwrap().clone());
    let mut ws = sys.workspace();
    sys.solve_algebraic(&mut ws, 6.0, &y, &d).unwrap();
    let x = sys.dae_unknowns(&ws, &y);
    let mechanics = consist::solver::multirate::Multirate::new(&sys, Default::default())
        .and_then(|m| m.mechanics_mask())
        .expect("the ECP train's brake side does not read the bodies");
    let step = |hold: bool| {
        let tol = Tolerances { rtol: opts.rtol, atol: opts.atol, norm: opts.norm };
        let mut st = Stepper::new(&sys, tol, opts.newton.clone()).unwrap();
        st.set_mechanics(mechanics.clone());
        st.hold_bodies = hold;
        st.attempt(6.0, &x, &d, 1e-2).unwrap_or_else(|_| panic!("the step failed")).expect("Newton converged")
    };
    let (held, whole) = (step(true), step(false));
    assert!(!held.mechanics_converged && whole.mechanics_converged);
    let mut moved = 0;
    for i in 0..x.len() {
        if mechanics[i] {
            continue;
        }
        let tol = opts.atol * sys.unknown_scale(i) + opts.rtol * x[i].abs();
        let (a, b) = (held.y1[i], whole.y1[i]);
        assert!((a - b).abs() <= 0.05 * tol, "`{}`: held {a} against whole {b} (tolerance {tol})", sys.unknown_name(i));
        moved += usize::from((b - x[i]).abs() > tol);
    }
    assert!(moved > 100, "only {moved} brake-side unknowns moved by more than their tolerance");
}

/// The 75-car ECP train at a moving state (`moving_state`), its window of every body and that
/// window's segments, for the tests of `solver/segments.rs`.
struct EveryBody {
    sys: System,
    ws: consist::system::Workspace,
    x: Vec<f64>,
    d: Vec<f64>,
    window: consist::system::Window,
    segments: consist::solver::segments::Segments,
    start: consist::system::WarmStart,
}

impl EveryBody {
    fn new() -> EveryBody {
        let (_, sys) = consist::load_system(&repo("models/train_75_ecp.yaml")).unwrap();
        let (ws, x, d) = moving_state(&sys);
        let window = sys.window(&sys.bodies());
        let segments = consist::solver::segments::Segments::new(&sys, &window).expect("78 bodies make segments");
        let start = ws.warm_start();
        EveryBody { sys, ws, x, d, window, segments, start }
    }

    /// The whole window's rows at (t, x), from the moving state's warm start.
    fn rows(&mut self, t: f64, x: &[f64]) -> Vec<f64> {
        self.ws.set_warm_start(&self.start);
        let mut rows = vec![f64::NAN; self.window.unknowns().len()];
        self.sys.window_residual(&mut self.ws, t, x, &self.d, &self.window, &mut rows).unwrap();
        rows
    }

    /// The window's unknowns in x.
    fn u_of(&self, x: &[f64]) -> Vec<f64> {
        self.window.unknowns().iter().map(|&i| x[i]).collect()
    }

    /// The window's Jacobian block at the moving state: per column its rows and entries.
    fn jacobian_columns(&mut self) -> (Vec<Vec<usize>>, Vec<Vec<f64>>) {
        self.ws.set_warm_start(&self.start);
        let Ok(jacobian) =
            consist::solver::multirate::window_jacobian(&self.sys, &mut self.ws, 1.0, &self.x, &self.d, &self.window)
        else {
            panic!("the window Jacobian at a moving state")
        };
        let m = self.window.unknowns().len();
        let pattern: Vec<Vec<usize>> = (0..m).map(|j| (0..m).filter(|&i| jacobian[(i, j)] != 0.0).collect()).collect();
        let values = (0..m).map(|j| pattern[j].iter().map(|&i| jacobian[(i, j)]).collect()).collect();
        (pattern, values)
    }
}

/// A long window's rows evaluated by segments where bodies moved (`solver/segments.rs`) are bit
/// for bit the whole window's evaluation at the new point, and only the segments that read a
/// moved body are evaluated; with every body moved, the cache declines.
#[test]
fn segment_rows_are_the_whole_windows() {
    use consist::solver::segments::{At, RowCache};
    let mut c = EveryBody::new();
    let (x, d, bodies) = (c.x.clone(), c.d.clone(), c.sys.bodies());
    let mut cache = RowCache::new();
    let before = c.rows(1.0, &x);
    cache.store(&c.segments, None, At { t: 1.0, u: &c.u_of(&x), x: &x, d: &d }, &before);
    // Two neighbouring cars in the middle take up 5 mm more slack and move 1 cm/s faster.
    let mut moved = x.clone();
    for &b in &bodies[40..42] {
        let r = c.sys.state_unknowns(b);
        moved[r.start] += 0.005;
        moved[r.start + 1] += 0.01;
    }
    c.ws.set_warm_start(&c.start);
    let mut by_segments = vec![f64::NAN; c.window.unknowns().len()];
    let at = At { t: 1.0, u: &c.u_of(&moved), x: &moved, d: &d };
    let used = cache.evaluate(&c.sys, &mut c.ws, &c.segments, None, at, &mut by_segments).unwrap();
    assert!(used, "two moved bodies: the cache evaluates their segments");
    assert!(
        (1..=3).contains(&cache.segment_evaluations),
        "{} of {} segments evaluated for two moved bodies",
        cache.segment_evaluations,
        c.segments.len()
    );
    let reference = c.rows(1.0, &moved);
    let changed = reference.iter().zip(&before).filter(|(a, b)| a != b).count();
    assert!(changed >= 4, "the moved bodies change their own and their neighbours' rows ({changed})");
    for (k, &i) in c.window.unknowns().iter().enumerate() {
        assert_eq!(
            by_segments[k].to_bits(),
            reference[k].to_bits(),
            "row `{}`: by segments {} against the whole window {}",
            c.sys.unknown_name(i),
            by_segments[k],
            reference[k]
        );
    }
    // Every body moved: the whole window is cheaper, and the cache says so.
    let mut everywhere = x.clone();
    for &b in &bodies {
        everywhere[c.sys.state_unknowns(b).start] += 0.001;
    }
    let at = At { t: 1.0, u: &c.u_of(&everywhere), x: &everywhere, d: &d };
    assert!(!cache.evaluate(&c.sys, &mut c.ws, &c.segments, None, at, &mut by_segments).unwrap());
}

/// The window's linear model by its Jacobian block alone (no reads outside the window).
fn model_without_reads<'a>(
    pattern: &'a [Vec<usize>],
    values: &'a [Vec<f64>],
    weights: &'a [f64],
) -> consist::solver::segments::Linear<'a> {
    consist::solver::segments::Linear {
        pattern,
        values,
        reads: &[],
        read_pattern: &[],
        read_values: &[],
        weights,
        generation: 0,
    }
}

/// With the window's Jacobian block (`segments::Linear`), bodies that moved by less than
/// `LINEAR_MOVE` of their tolerance change the rows by the block's linear model and only the
/// segments that read a body that moved further are evaluated: those rows are bit for bit the
/// whole window's, and every other row that the small moves changed is at least a hundred times
/// closer to the whole window's than the unchanged row was.
#[test]
fn small_moves_change_the_rows_by_the_jacobian_block() {
    use consist::solver::segments::{At, RowCache, LINEAR_MOVE};
    let mut c = EveryBody::new();
    let (x, d, bodies) = (c.x.clone(), c.d.clone(), c.sys.bodies());
    let (pattern, values) = c.jacobian_columns();
    let m = c.window.unknowns().len();
    // Tolerances of 1 cm and 1 cm/s: every body moves 0.1 mm and 0.1 mm/s, alternately forwards
    // and back (below LINEAR_MOVE; the stiff gears' fast components move so), two cars in the
    // middle 5 cm and 10 cm/s (far above). (The linear model's error is second order: at 10 µm
    // it is 10 times smaller still against the rows' change.)
    let weights = vec![1e2; m];
    const { assert!(1e-4 * 1e2 < LINEAR_MOVE && 5e-2 * 1e2 > LINEAR_MOVE) };
    let mut moved = x.clone();
    for (k, &b) in bodies.iter().enumerate() {
        let r = c.sys.state_unknowns(b);
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        let (ds, dv) = if (40..42).contains(&k) { (5e-2, 1e-1) } else { (sign * 1e-4, sign * 1e-4) };
        moved[r.start] += ds;
        moved[r.start + 1] += dv;
    }
    let before = c.rows(1.0, &x);
    let linear = model_without_reads(&pattern, &values, &weights);
    let mut cache = RowCache::new();
    cache.store(&c.segments, Some(&linear), At { t: 1.0, u: &c.u_of(&x), x: &x, d: &d }, &before);
    let mut rows = vec![f64::NAN; m];
    c.ws.set_warm_start(&c.start);
    let at = At { t: 1.0, u: &c.u_of(&moved), x: &moved, d: &d };
    let used = cache.evaluate(&c.sys, &mut c.ws, &c.segments, Some(&linear), at, &mut rows).unwrap();
    assert!(used && cache.linear_evaluations == 1, "small moves everywhere: the linear model is used");
    assert!((1..=3).contains(&cache.segment_evaluations), "{} segments evaluated", cache.segment_evaluations);
    let reference = c.rows(1.0, &moved);
    let (mut exact, mut modelled) = (0, 0);
    for (k, &i) in c.window.unknowns().iter().enumerate() {
        let (got, want, old) = (rows[k], reference[k], before[k]);
        if got.to_bits() == want.to_bits() {
            exact += 1;
        } else {
            modelled += 1;
            assert!(
                (got - want).abs() <= 0.01 * (old - want).abs(),
                "row `{}`: linear model {got}, whole window {want}, before the moves {old}",
                c.sys.unknown_name(i)
            );
        }
    }
    assert!(exact >= 8 && modelled >= 100, "{exact} rows evaluated, {modelled} by the linear model");
}

/// Along a trajectory, a segment whose linear model passed its check at its last evaluation is
/// given by the model at the next time, and the model's rows are as close to the evaluated ones
/// as its check promised (`LAZY_DEFECT`, the defect weighted by the tolerance and times the age,
/// within the 8 times a doubled period can grow it by).
#[test]
fn quiet_segments_follow_their_linear_model_in_time() {
    use consist::solver::segments::{At, RowCache, LAZY_DEFECT};
    let mut c = EveryBody::new();
    let (x0, d) = (c.x.clone(), c.d.clone());
    let (pattern, values) = c.jacobian_columns();
    let m = c.window.unknowns().len();
    let weights: Vec<f64> = c.u_of(&x0).iter().map(|u| 1.0 / (1e-6 + 1e-5 * u.abs())).collect();
    let linear = model_without_reads(&pattern, &values, &weights);
    // The bodies move along their derivatives at the start (the rows are d(s, v)/dt).
    let f0 = c.rows(1.0, &x0);
    let unknowns = c.window.unknowns().to_vec();
    let along = |tau: f64| {
        let mut x = x0.clone();
        for (k, &i) in unknowns.iter().enumerate() {
            x[i] += tau * f0[k];
        }
        x
    };
    let mut cache = RowCache::new();
    cache.store(&c.segments, Some(&linear), At { t: 1.0, u: &c.u_of(&x0), x: &x0, d: &d }, &f0);
    let mut rows = vec![f64::NAN; m];
    let dt = 1e-3;
    // The next time: no model has been checked yet, so the cache declines; the whole rows there
    // check every segment's model.
    let (x1, x2) = (along(dt), along(2.0 * dt));
    c.ws.set_warm_start(&c.start);
    let at1 = At { t: 1.0 + dt, u: &c.u_of(&x1), x: &x1, d: &d };
    assert!(!cache.evaluate(&c.sys, &mut c.ws, &c.segments, Some(&linear), at1, &mut rows).unwrap());
    let f1 = c.rows(1.0 + dt, &x1);
    cache.store(&c.segments, Some(&linear), at1, &f1);
    c.ws.set_warm_start(&c.start);
    let at2 = At { t: 1.0 + 2.0 * dt, u: &c.u_of(&x2), x: &x2, d: &d };
    let used = cache.evaluate(&c.sys, &mut c.ws, &c.segments, Some(&linear), at2, &mut rows);
    assert!(used.unwrap(), "the models passed their checks: the cache gives the rows");
    assert!(
        cache.modelled_segments >= 5,
        "{} of {} segments by their model",
        cache.modelled_segments,
        c.segments.len()
    );
    let f2 = c.rows(1.0 + 2.0 * dt, &x2);
    let changed = f2.iter().zip(&f1).filter(|(a, b)| a != b).count();
    assert!(changed > m / 2, "the rows changed along the trajectory ({changed} of {m})");
    for (k, &i) in unknowns.iter().enumerate() {
        let defect = (rows[k] - f2[k]).abs() * weights[k] * dt;
        assert!(
            defect <= 8.0 * LAZY_DEFECT,
            "row `{}`: {} against {} evaluated (defect {defect:.3e})",
            c.sys.unknown_name(i),
            rows[k],
            f2[k]
        );
    }
}
