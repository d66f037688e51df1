//! Brake cylinder (thesis eq. 17-20, Table 2): stroke and piston force at steady pressures,
//! the mass-to-pressure inversion, and the reservoir-to-cylinder fill of
//! models/brake_cylinder_fill.yaml against the mass balance.

mod common;
use common::*;

// Table 2, restated here in SI.
const S_P: f64 = 506.7e-4; // piston area, m2
const K_C: f64 = 14593.0; // return spring, N/m
const V_SWEPT: f64 = 10296e-6; // max swept volume, m3
const V_0: f64 = 4839.3e-6; // cylinder piping (dead) volume, m3
const ETA: f64 = 0.65;
const MU: f64 = 0.35;
const LEVERAGE: f64 = 10.0;

fn u_con() -> f64 {
    V_SWEPT / S_P // = 10296 / 506.7 cm = 20.32 cm
}
/// Eq. 19, clamped at 0 and at shoe contact (f_f = 0).
fn stroke_eq19(p: f64) -> f64 {
    ((p - PA) * S_P / K_C).clamp(0.0, u_con())
}
/// Eq. 18, zero before contact.
fn force_eq18(p: f64) -> f64 {
    ((p - PA) * S_P - K_C * u_con()).max(0.0)
}

const CYLINDER: &str = r#"kind: brake_cylinder
    piston_area: "506.7 cm2"
    spring_rate: "14593 N/m"
    dead_volume: "4839.3 cm3"
    swept_volume: "10296 cm3"
    leverage: 10
    efficiency: 0.65
    shoe_friction: 0.35"#;

fn held_model() -> TempModel {
    let yaml = format!(
        r#"
name: held_cylinder
components:
  supply: {{kind: supply, pressure: "0 psig"}}
  pipe: {{kind: orifice, area: "0.5 cm2"}}
  cyl:
    {CYLINDER}
connections:
  - [supply.port, pipe.a]
  - [pipe.b, cyl.port]
scenarios:
  default:
    duration: "140 s"
    sample: "0.5 s"
    events:
      - {{at: "0 s", set: {{supply.pressure: "0 psig"}}}}
      - {{at: "20 s", set: {{supply.pressure: "3 psig"}}}}
      - {{at: "40 s", set: {{supply.pressure: "8 psig"}}}}
      - {{at: "60 s", set: {{supply.pressure: "8.6 psig"}}}}
      - {{at: "80 s", set: {{supply.pressure: "30 psig"}}}}
      - {{at: "100 s", set: {{supply.pressure: "64 psig"}}}}
      - {{at: "120 s", set: {{supply.pressure: "1.5 psig"}}}}
"#
    );
    temp_model("held.yaml", &yaml)
}

#[test]
fn hand_values_of_table_2() {
    // u_con = 10296 / 506.7 cm = 20.3197 cm; contact pressure K u_con / S = 58 522 Pa = 8.488 psi
    assert!((u_con() - 0.203197).abs() < 1e-6);
    let p_contact_gauge = K_C * u_con() / S_P;
    assert!((p_contact_gauge - 58_519.6).abs() < 5.0, "{p_contact_gauge}");
    // SPEC section 4: about 44 kN car retarding force at 64 psig
    let f = ETA * MU * LEVERAGE * force_eq18(psig(64.0));
    assert!((f - 44_122.0).abs() < 10.0, "{f}");
}

#[test]
fn stroke_and_force_at_held_pressures() {
    let m = held_model();
    let (flat, sys) = load(&m.path);
    let run = simulate(&sys, &scenario(&flat, "default"));
    let p = series(&run, &sys, "cyl.p");
    let u = series(&run, &sys, "cyl.stroke");
    let fp = series(&run, &sys, "cyl.piston_force");
    let fr = series(&run, &sys, "cyl.retarding_force");
    let mass = series(&run, &sys, "cyl.m");
    // (end of hold, supply gauge psi)
    let holds = [(19.5, 0.0), (39.5, 3.0), (59.5, 8.0), (79.5, 8.6), (99.5, 30.0), (119.5, 64.0), (139.5, 1.5)];
    let mut worst_u: f64 = 0.0;
    let mut worst_f: f64 = 0.0;
    for &(t, g) in &holds {
        let ps = psig(g);
        let pc = at(&run, &p, t);
        assert!((pc - ps).abs() < 1e-5 * ps, "t = {t}: cylinder {pc} Pa has not reached supply {ps} Pa");
        let (uc, fc, rc) = (at(&run, &u, t), at(&run, &fp, t), at(&run, &fr, t));
        let (ue, fe) = (stroke_eq19(ps), force_eq18(ps));
        println!(
            "{g:5.1} psig: stroke {:.5} m (eq. 19: {:.5}), piston force {:.1} N (eq. 18: {:.1}), retarding {:.1} N",
            uc, ue, fc, fe, rc
        );
        worst_u = worst_u.max((uc - ue).abs() / u_con());
        worst_f = worst_f.max((fc - fe).abs() / force_eq18(psig(64.0)));
        assert!((uc - ue).abs() <= 1e-5 * u_con(), "stroke at {g} psig: {uc} vs {ue}");
        assert!((fc - fe).abs() <= 1e-5 * force_eq18(psig(64.0)) + 1e-9, "force at {g} psig: {fc} vs {fe}");
        assert!((rc - ETA * MU * LEVERAGE * fc).abs() <= 1e-9 * rc.abs().max(1.0), "eq. 20");
        // the held mass is the ideal-gas mass of the cylinder volume at that pressure
        let me = ps * (V_0 + S_P * ue) / (RG * THETA);
        let mc = at(&run, &mass, t);
        assert!((mc - me).abs() < 1e-5 * me, "mass at {g} psig: {mc} vs {me}");
    }
    println!("worst stroke error {worst_u:.2e} of u_con, worst force error {worst_f:.2e} of the 64 psig force");
    // regimes: free at 0, stroking at 3 and 8 psig, in contact from 8.6 psig
    // (the integrated pressure sits within solver tolerance of Pa, so the stroke within 1e-8 m of 0)
    assert!(at(&run, &u, 19.5).abs() < 1e-8 && at(&run, &fp, 19.5) == 0.0);
    assert!(at(&run, &u, 59.5) < u_con() && at(&run, &fp, 59.5) == 0.0);
    assert!((at(&run, &u, 79.5) - u_con()).abs() < 1e-12 && at(&run, &fp, 79.5) > 0.0);
}

/// The state is the air mass; the pressure is the root of P V(P) = m Rg Θ. For masses across
/// the free, stroking and contact regimes, the reported p and stroke must give back m.
#[test]
fn mass_to_pressure_inversion_round_trips() {
    let m = held_model();
    let (_, sys) = load(&m.path);
    let k = sys.states().names().iter().position(|n| n == "cyl.m").unwrap();
    let (ip, iu) = (sys.output_index("cyl.p").unwrap(), sys.output_index("cyl.stroke").unwrap());
    let mut ws = sys.workspace();
    let mut out = vec![0.0; sys.outputs().len()];
    let m_min = 0.2 * PA * V_0 / (RG * THETA);
    let m_max = psig(150.0) * (V_0 + V_SWEPT) / (RG * THETA);
    let mut last_p = 0.0;
    let mut worst: f64 = 0.0;
    let n = 4000;
    for i in 0..=n {
        let mi = m_min * (m_max / m_min).powf(i as f64 / n as f64);
        let mut y = sys.states().initial().to_vec();
        y[k] = mi;
        sys.eval_outputs(&mut ws, 0.0, &y, sys.discrete().initial(), &mut out).unwrap();
        let (p, u) = (out[ip], out[iu]);
        assert!(p > last_p, "pressure not increasing with mass at m = {mi}");
        last_p = p;
        assert!((u - stroke_eq19(p)).abs() <= 1e-12 * u_con() + 1e-15, "stroke {u} vs eq. 19 {}", stroke_eq19(p));
        let back = p * (V_0 + S_P * u) / (RG * THETA);
        worst = worst.max((back - mi).abs() / mi);
    }
    println!("mass -> pressure -> mass: worst relative round-trip error {worst:.2e} over {} masses", n + 1);
    assert!(worst < 1e-10, "{worst:e}");
}

/// The initial state of a cylinder given `p0` reproduces p0 (pressure -> mass -> pressure).
#[test]
fn initial_pressure_round_trips() {
    for g in [0.0, 4.0, 8.488, 20.0, 64.0, 76.8] {
        let yaml = format!(
            r#"
name: p0
components:
  air: {{kind: atmosphere}}
  shut: {{kind: orifice, area: "1 mm2", open: 0}}
  cyl:
    {CYLINDER}
    p0: "{g} psig"
connections:
  - [air.port, shut.a]
  - [shut.b, cyl.port]
"#
        );
        let m = temp_model("p0.yaml", &yaml);
        let (_, sys) = load(&m.path);
        let mut ws = sys.workspace();
        let mut out = vec![0.0; sys.outputs().len()];
        sys.eval_outputs(&mut ws, 0.0, sys.states().initial(), sys.discrete().initial(), &mut out).unwrap();
        let p = out[sys.output_index("cyl.p").unwrap()];
        assert!((p - psig(g)).abs() < 1e-9 * psig(g), "{g} psig: {p}");
        let m0 = sys.states().initial()[0];
        let me = psig(g) * (V_0 + S_P * stroke_eq19(psig(g))) / (RG * THETA);
        assert!((m0 - me).abs() < 1e-12 * me);
    }
}

/// Solve P (V_r + V_c(P)) = m_total Rg Θ by bisection, V_c from eq. 19.
fn equalised_pressure(p_res: f64, v_res: f64, p_cyl: f64) -> f64 {
    let m_rt = p_res * v_res + p_cyl * (V_0 + S_P * stroke_eq19(p_cyl));
    let g = |p: f64| p * (v_res + V_0 + S_P * stroke_eq19(p)) - m_rt;
    let (mut lo, mut hi) = (PA * 0.5, p_res * 2.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn brake_cylinder_fill_equalises_to_mass_balance() {
    let (flat, sys) = load(&repo("models/brake_cylinder_fill.yaml"));
    // auxiliary reservoir: 40967 + 4439.1 cm3 at 90 psig; cylinder at atmosphere (Table 2)
    let v_res = 40967e-6 + 4439.1e-6;
    let p_eq = equalised_pressure(psig(90.0), v_res, PA);
    println!("mass balance: auxiliary reservoir and cylinder equalise at {p_eq:.1} Pa = {:.3} psig", (p_eq - PA) / PSI);
    // hold the fill (no exhaust) long enough to equalise through the 0.0236 cm2 service orifice
    let mut sc = scenario(&flat, "default");
    sc.commands.clear();
    sc.duration_s = 400.0;
    let run = simulate(&sys, &sc);
    let pr = *series(&run, &sys, "auxiliary_reservoir.p").last().unwrap();
    let pc = *series(&run, &sys, "brake_cylinder.p").last().unwrap();
    let u = *series(&run, &sys, "brake_cylinder.stroke").last().unwrap();
    let e = ((pr - p_eq).abs().max((pc - p_eq).abs())) / p_eq;
    println!("fill: reservoir {pr:.1} Pa, cylinder {pc:.1} Pa, stroke {u:.4} m; error vs mass balance {e:.2e}");
    assert!(e < 1e-3, "equalisation error {e:e}");
    assert!((u - u_con()).abs() < 1e-9, "the piston is in shoe contact");
    let m = total_mass(&run, &sys);
    let drift = m.iter().map(|x| (x - m[0]).abs() / m[0]).fold(0.0, f64::max);
    assert!(drift < 1e-6, "mass drift {drift:e}");

    // The model's own scenario: air mass is conserved while the exhaust is shut (t < 30 s) and
    // the cylinder only loses air after it opens.
    let run = simulate(&sys, &scenario(&flat, "default"));
    let m = total_mass(&run, &sys);
    let mut drift: f64 = 0.0;
    for (k, &t) in run.times.iter().enumerate() {
        if t < 30.0 - 1e-9 {
            drift = drift.max((m[k] - m[0]).abs() / m[0]);
        }
    }
    println!("default scenario: mass drift before the exhaust opens {drift:.2e}");
    assert!(drift < 1e-6);
    let pc = series(&run, &sys, "brake_cylinder.p");
    assert!(at(&run, &pc, 60.0) < at(&run, &pc, 30.0));
}
