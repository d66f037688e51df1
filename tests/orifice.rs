//! Orifice flow law, thesis eq. A3 and A4 (SPEC section 2), and its regularisation near r = 1.

mod common;
use common::*;
use consist::physics::{orifice_flow, orifice_flow_a3, series_area};

const AREA: f64 = 2.01e-6; // 0.0201 cm2, thesis Table 2 aux-pipe area

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Hand-computed values of A3 (not from any code): 0.6 A sqrt(|Pf^2 - Pe^2|) / sqrt(Rg Θ).
#[test]
fn a3_matches_hand_values() {
    let sqrt_rt = (287.05f64 * 300.0).sqrt(); // 293.453...
    assert!((sqrt_rt - 293.4535).abs() < 1e-3);
    // 90 psig into atmosphere: Pf = 721853.13 Pa, Pe = 101325 Pa.
    let pf: f64 = 90.0 * 6894.757 + 101325.0;
    let expect = 0.6 * AREA * (pf * pf - 101325.0f64 * 101325.0f64).sqrt() / sqrt_rt;
    assert!(rel(orifice_flow_a3(AREA, pf, 101325.0), expect) < 1e-12);
    // Written out by hand: sqrt(721853.13^2 - 101325^2) = 714706.1 Pa.
    assert!(rel(expect, 0.6 * AREA * 714_706.1 / 293.4535) < 1e-5, "{expect}");
}

/// A3 as implemented equals the independent re-derivation at many pressure ratios, both
/// directions, subsonic and sonic (r > 1.9), at several absolute levels.
#[test]
fn a3_equals_independent_derivation() {
    let ratios = [0.05, 0.2, 0.5, 0.8, 0.95, 0.999, 1.001, 1.05, 1.3, 1.6, 1.893, 1.9, 2.0, 2.5, 4.0, 7.0, 10.0, 30.0];
    let mut worst: f64 = 0.0;
    for &pe in &[2.0e4, PA, 3.0e5, 1.0e6] {
        for &r in &ratios {
            let pf = r * pe;
            let want = a3_reference(AREA, pf, pe);
            let got = orifice_flow_a3(AREA, pf, pe);
            worst = worst.max(rel(got, want));
            // the reverse direction: same magnitude, opposite sign, reference by its own formula
            let want_rev = a3_reference(AREA, pe, pf);
            let got_rev = orifice_flow_a3(AREA, pe, pf);
            worst = worst.max(rel(got_rev, want_rev));
            assert!(want_rev.signum() == -want.signum());
            // the sign: flow into e is positive when f is at the higher pressure
            assert_eq!(got > 0.0, r > 1.0, "sign at r = {r}");
        }
    }
    println!("A3 vs independent derivation: worst relative difference {worst:.3e}");
    assert!(worst < 1e-12, "worst {worst:e}");
    assert_eq!(orifice_flow_a3(AREA, PA, PA), 0.0);
}

/// The regularised law used by the solver equals A3 within 0.1 % wherever |r - 1| > 1e-3
/// (dense sweep), and within the 6.3e-4 its documentation claims.
#[test]
fn regularised_flow_within_tolerance_of_a3() {
    let mut worst: f64 = 0.0;
    let mut worst_at = 0.0;
    let mut n = 0;
    let mut check = |r: f64, pe: f64| {
        if (r - 1.0).abs() <= 1e-3 {
            return;
        }
        let (pf, pe) = (r * pe, pe);
        for (a, b) in [(pf, pe), (pe, pf)] {
            let reg = orifice_flow(AREA, a, b);
            let exact = a3_reference(AREA, a, b);
            let d = rel(reg, exact);
            assert!(reg.signum() == exact.signum(), "sign differs at r = {r}");
            if d > worst {
                worst = d;
                worst_at = r;
            }
            n += 1;
        }
    };
    for &pe in &[2.0e4, PA, 4.0e5, 1.0e6] {
        // log-spaced over two decades either side of r = 1
        for k in 0..=20_000 {
            let r = 10f64.powf(-2.0 + 4.0 * k as f64 / 20_000.0);
            check(r, pe);
        }
        // dense just outside the excluded band, both sides
        for k in 0..=20_000 {
            let s = 1.0000001e-3 * (1.0 + 99.0 * k as f64 / 20_000.0); // 1e-3 .. 0.1
            check(1.0 + s, pe);
            check(1.0 - s, pe);
        }
    }
    println!("regularised orifice vs A3: worst relative deviation {worst:.3e} at r = {worst_at} over {n} points (|r-1| > 1e-3)");
    assert!(worst < 1e-3, "regularised flow deviates from A3 by {worst:e} at r = {worst_at}");
    assert!(worst < 6.3e-4, "documented bound 6.3e-4 exceeded: {worst:e} at r = {worst_at}");
}

/// The regularised law is finite-sloped and zero at r = 1, and strictly increasing in P_f.
#[test]
fn regularised_flow_smooth_at_equal_pressures() {
    for &p in &[2.0e4, PA, 5.0e5] {
        assert_eq!(orifice_flow(AREA, p, p), 0.0);
        let h = p * 1e-9;
        let slope = (orifice_flow(AREA, p + h, p) - orifice_flow(AREA, p - h, p)) / (2.0 * h);
        assert!(slope.is_finite() && slope > 0.0, "slope {slope}");
        // monotone across r = 1
        let mut last = f64::NEG_INFINITY;
        for k in -2000..=2000 {
            let pf = p * (1.0 + k as f64 * 1e-5);
            let m = orifice_flow(AREA, pf, p);
            assert!(m > last, "not increasing at r = {}", pf / p);
            last = m;
        }
    }
}

proptest::proptest! {
    /// Swapping the two sides reverses the flow exactly (mass leaves one volume as it enters the other).
    #[test]
    fn antisymmetric(p1 in 1.0e3f64..2.0e6, p2 in 1.0e3f64..2.0e6, area in 1e-8f64..1e-3) {
        let a = orifice_flow(area, p1, p2);
        let b = orifice_flow(area, p2, p1);
        proptest::prop_assert!((a + b).abs() <= 1e-15 * a.abs().max(1e-300), "{} vs {}", a, b);
        let a3 = orifice_flow_a3(area, p1, p2);
        let b3 = orifice_flow_a3(area, p2, p1);
        proptest::prop_assert!((a3 + b3).abs() <= 1e-12 * a3.abs().max(1e-300));
        // linear in area
        let a2 = orifice_flow(2.0 * area, p1, p2);
        proptest::prop_assert!((a2 - 2.0 * a).abs() <= 1e-14 * a.abs().max(1e-300));
    }

    /// Near r = 1 (inside the regularised band) the law stays antisymmetric and bounded by A3.
    #[test]
    fn regularisation_is_bounded_by_a3(p in 1.0e4f64..1.0e6, s in -1.0e-3f64..1.0e-3) {
        let pf = p * (1.0 + s);
        let reg = orifice_flow(AREA, pf, p);
        let exact = a3_reference(AREA, pf, p);
        proptest::prop_assert!(reg.abs() <= exact.abs() * (1.0 + 1e-12) + 1e-300);
        proptest::prop_assert!(reg == 0.0 || reg.signum() == exact.signum());
    }
}

/// Series areas, eq. A4: A = Ae Af / sqrt(Ae^2 + Af^2).
#[test]
fn series_area_a4() {
    assert!(rel(series_area(1.0, 1.0), 1.0 / 2f64.sqrt()) < 1e-15);
    assert!(rel(series_area(3.0, 4.0), 12.0 / 5.0) < 1e-15);
    assert!(rel(series_area(4.0, 3.0), 12.0 / 5.0) < 1e-15);
    // Table 2 areas: cylinder-aux 0.0236 cm2 in series with aux-pipe 0.0201 cm2
    let (ae, af): (f64, f64) = (2.36e-6, 2.01e-6);
    let want = ae * af / (ae * ae + af * af).sqrt();
    assert!(rel(series_area(ae, af), want) < 1e-14);
    assert!(rel(want, 1.5302e-6) < 1e-4, "{want}"); // hand value
                                                    // a tiny orifice in series with a huge one is the tiny one; smaller than either always
    assert!(rel(series_area(1e-6, 1.0), 1e-6) < 1e-9);
    for &(a, b) in &[(1e-6, 2e-6), (5e-5, 1e-7), (3e-4, 3e-4)] {
        let s = series_area(a, b);
        assert!(s < a && s < b);
    }
    assert_eq!(series_area(0.0, 1e-6), 0.0);
}

/// The `orifice` component with `series_area` passes the A4 area into A3: checked through a
/// compiled model between two fixed pressures.
#[test]
fn orifice_component_uses_series_area() {
    let m = temp_model(
        "series.yaml",
        r#"
name: series
components:
  high: {kind: supply, pressure: "90 psig"}
  low: {kind: atmosphere}
  o: {kind: orifice, area: "0.0236 cm2", series_area: "0.0201 cm2"}
  o_plain: {kind: orifice, area: "0.0446 cm2"}
connections:
  - [high.port, o.a, o_plain.a]
  - [o.b, o_plain.b, low.port]
"#,
    );
    let (_, sys) = load(&m.path);
    let mut ws = sys.workspace();
    let mut out = vec![0.0; sys.outputs().len()];
    sys.eval_outputs(&mut ws, 0.0, sys.states().initial(), sys.discrete().initial(), &mut out).unwrap();
    let k = sys.output_index("o.flow").unwrap();
    let kp = sys.output_index("o_plain.flow").unwrap();
    let a = 2.36e-6 * 2.01e-6 / (2.36e-6f64.powi(2) + 2.01e-6f64.powi(2)).sqrt();
    let want = a3_reference(a, psig(90.0), PA);
    println!("series orifice flow {:.6e} kg/s, A3 reference {:.6e}", out[k], want);
    assert!(rel(out[k], want) < 1e-6, "{} vs {}", out[k], want);
    assert!(rel(out[kp], a3_reference(4.46e-6, psig(90.0), PA)) < 1e-6);
}
