//! Fixed-volume reservoirs (thesis eq. 15, A2) joined by orifices: equalisation to the mass
//! balance, exact mass conservation, and a blow-down against an independent fine-step RK4.

mod common;
use common::*;

fn check_equalisation(path: &std::path::Path, duration_s: f64, tanks: &[(&str, f64, f64)]) {
    let (flat, sys) = load(path);
    let mut sc = scenario(&flat, "default");
    sc.duration_s = duration_s;
    let run = simulate(&sys, &sc);
    let p_eq = tanks.iter().map(|(_, p, v)| p * v).sum::<f64>() / tanks.iter().map(|(_, _, v)| v).sum::<f64>();
    let mut worst: f64 = 0.0;
    for (name, p0, _) in tanks {
        let p = series(&run, &sys, &format!("{name}.p"));
        assert!((p[0] - p0).abs() < 1e-6 * p0, "{name}: initial pressure {} vs {p0}", p[0]);
        let fin = *p.last().unwrap();
        let e = (fin - p_eq).abs() / p_eq;
        println!("{}: {name} final {fin:.3} Pa, mass balance {p_eq:.3} Pa, relative error {e:.3e}", path.display());
        worst = worst.max(e);
    }
    assert!(worst < 1e-3, "equalisation error {worst:e}");
    // mass conservation over the whole run, every sample
    let m = total_mass(&run, &sys);
    let m0 = m[0];
    // and the initial mass is the ideal-gas mass of the initial fills, computed here
    let m_ideal: f64 = tanks.iter().map(|(_, p, v)| p * v / (RG * THETA)).sum();
    assert!((m0 - m_ideal).abs() < 1e-12 * m_ideal, "initial mass {m0} vs {m_ideal}");
    let drift = m.iter().map(|x| (x - m0).abs() / m0).fold(0.0, f64::max);
    println!("{}: total air mass drift {drift:.3e} (relative, max over {} samples)", path.display(), m.len());
    assert!(drift < 1e-6, "mass drift {drift:e}");
}

#[test]
fn two_reservoirs_equalise_and_conserve_mass() {
    // models/two_reservoirs.yaml: 40 L at 90 psig, 20 L at 0 psig, orifice 0.0201 cm2
    check_equalisation(
        &repo("models/two_reservoirs.yaml"),
        300.0,
        &[("tank_a", psig(90.0), 0.040), ("tank_b", PA, 0.020)],
    );
}

#[test]
fn three_reservoirs_in_mixed_units_equalise() {
    let m = temp_model(
        "three.yaml",
        r#"
name: three
components:
  a: {kind: reservoir, volume: "40967 cm3", piping_volume: "4439.1 cm3", p0: "90 psig"}
  b: {kind: reservoir, volume: "0.012 m3", p0: "300 kPa"}
  c: {kind: reservoir, volume: "5 L", p0: "2 bar"}
  ab: {kind: orifice, area: "0.0236 cm2"}
  bc: {kind: orifice, area: "2 mm2", series_area: "4 mm2"}
connections:
  - [a.port, ab.a]
  - [ab.b, b.port, bc.a]
  - [bc.b, c.port]
scenarios:
  default:
    duration: "10 s"
"#,
    );
    check_equalisation(
        &m.path,
        600.0,
        &[("a", psig(90.0), 0.040967 + 0.0044391), ("b", 3.0e5, 0.012), ("c", 2.0e5, 0.005)],
    );
}

/// RK4 of dP/dt = -RgΘ/V * ṁ(P, Pa) with ṁ eq. A3 (independent implementation), tiny steps.
fn rk4_blowdown(p0: f64, v: f64, area: f64, p_atm: f64, t_end: f64, dt: f64, samples: &[f64]) -> Vec<f64> {
    let f = |p: f64| -(RG * THETA) / v * a3_reference(area, p, p_atm);
    let mut out = Vec::with_capacity(samples.len());
    let (mut t, mut p) = (0.0f64, p0);
    for &ts in samples {
        assert!(ts <= t_end + 1e-9);
        while t < ts - 1e-12 {
            let h = dt.min(ts - t);
            let k1 = f(p);
            let k2 = f(p + 0.5 * h * k1);
            let k3 = f(p + 0.5 * h * k2);
            let k4 = f(p + h * k3);
            p += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            t += h;
        }
        out.push(p);
    }
    out
}

fn blowdown_case(yaml: &str, p0: f64, v: f64, area: f64, t_end: f64, name: &str) {
    let m = temp_model("blowdown.yaml", yaml);
    let (flat, sys) = load(&m.path);
    let run = simulate(&sys, &scenario(&flat, "default"));
    assert!((run.t_end - t_end).abs() < 1e-9);
    let p = series(&run, &sys, name);
    let reference = rk4_blowdown(p0, v, area, PA, t_end, 1e-4, &run.times);
    // the reference converges: halving the step changes it by far less than the tolerance
    let coarse = rk4_blowdown(p0, v, area, PA, t_end, 2e-4, &run.times);
    let ref_err = reference.iter().zip(&coarse).map(|(a, b)| (a - b).abs() / a).fold(0.0, f64::max);
    assert!(ref_err < 1e-5, "reference not converged: {ref_err:e}");
    let mut worst: f64 = 0.0;
    let mut worst_gauge: f64 = 0.0;
    let mut worst_t = 0.0;
    let g0 = (p0 - PA).abs();
    for (k, (&ps, &pr)) in p.iter().zip(&reference).enumerate() {
        let e = (ps - pr).abs() / pr;
        if e > worst {
            worst = e;
            worst_t = run.times[k];
        }
        // deviation relative to the remaining pressure difference, while it is not tiny
        if (pr - PA).abs() > 0.02 * g0 {
            worst_gauge = worst_gauge.max((ps - pr).abs() / (pr - PA).abs());
        }
    }
    println!(
        "{name}: {} samples to {t_end} s; max deviation from RK4 {worst:.3e} of absolute pressure (at t = {worst_t}), {worst_gauge:.3e} of the remaining gauge difference; final {:.1} Pa vs {:.1} Pa",
        p.len(),
        p.last().unwrap(),
        reference.last().unwrap()
    );
    assert!(worst < 5e-3, "max deviation {worst:e} at t = {worst_t}");
    assert!(worst_gauge < 5e-3, "gauge-relative deviation {worst_gauge:e}");
}

#[test]
fn reservoir_blowdown_matches_fine_rk4() {
    // 10 L at 90 psig venting through the thesis's cylinder exhaust area 0.0446 cm2
    blowdown_case(
        r#"
name: blowdown
components:
  tank: {kind: reservoir, volume: "10 L", p0: "90 psig"}
  vent: {kind: orifice, area: "0.0446 cm2"}
  air: {kind: atmosphere}
connections:
  - [tank.port, vent.a]
  - [vent.b, air.port]
scenarios:
  default:
    duration: "40 s"
    sample: "0.1 s"
"#,
        psig(90.0),
        0.010,
        4.46e-6,
        40.0,
        "tank.p",
    );
}

#[test]
fn reservoir_filling_from_supply_matches_fine_rk4() {
    // the other direction and the other port order: a tank below atmospheric (0.2 bar absolute)
    // fills from the atmosphere, the tank on the orifice's port `a`
    blowdown_case(
        r#"
name: fill
components:
  tank: {kind: reservoir, volume: "5 L", p0: "0.2 bar"}
  feed: {kind: orifice, area: "0.0201 cm2"}
  air: {kind: atmosphere}
connections:
  - [air.port, feed.b]
  - [feed.a, tank.port]
scenarios:
  default:
    duration: "20 s"
    sample: "0.05 s"
"#,
        2.0e4,
        0.005,
        2.01e-6,
        20.0,
        "tank.p",
    );
}
