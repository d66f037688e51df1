//! An algebraic junction: two equal orifices in series with no volume between them. The
//! junction pressure is an algebraic unknown solved by Newton-Raphson inside every residual
//! evaluation; the series flow must equal A3 through the A4 equivalent area A/sqrt(2), and the
//! two orifice flows must balance.

use consist::physics::{orifice_flow_a3, series_area, ATMOSPHERE_PA};
use consist::solver::{simulate, Options};

#[test]
fn series_orifices_through_a_junction_match_the_a4_area() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("series.yaml");
    std::fs::write(
        &path,
        r#"
components:
  tank: {kind: reservoir, volume: "100 m3", p0: "90 psig"}
  first: {kind: orifice, area: "1 mm2"}
  second: {kind: orifice, area: "1 mm2"}
  air: {kind: atmosphere}
connections:
  - [tank.port, first.a]
  - [first.b, second.a]
  - [second.b, air.port]
"#,
    )
    .unwrap();
    let (_flat, sys) = consist::load_system(&path).unwrap();
    assert_eq!(sys.n_algebraic(), 1, "the junction pressure is the one algebraic unknown");
    let run = simulate(&sys, &consist::solver::Plan::plain(10.0, 1.0), &Options::default(), &mut |_| {}).unwrap();
    let p_tank = run.output(&sys, "tank.p").unwrap();
    let m1 = run.output(&sys, "first.flow").unwrap();
    let m2 = run.output(&sys, "second.flow").unwrap();
    let a4 = series_area(1e-6, 1e-6);
    assert!((a4 - 1e-6 / 2f64.sqrt()).abs() < 1e-15);
    for k in 0..run.times.len() {
        let expected = orifice_flow_a3(a4, p_tank[k], ATMOSPHERE_PA);
        assert!((m1[k] - m2[k]).abs() <= 1e-9 * expected, "junction does not balance: {} vs {}", m1[k], m2[k]);
        assert!(
            (m1[k] / expected - 1.0).abs() < 1e-4,
            "t = {}: series flow {} vs A4 {}",
            run.times[k],
            m1[k],
            expected
        );
    }
}
