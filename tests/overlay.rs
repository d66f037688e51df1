//! The overlay layout (`models/overlay_single_car.yaml`): the same car type answers the trainline
//! in ECP mode and the brake pipe with ECP cut out, and each mode leaves the other's signal alone.
//! References: S-4200's full service (64 ± 2 psig) and release (below 5 psig); the AB valve's
//! equalisation of the shared reservoir into the cylinder, computed as in tests/control_valve.rs.

mod common;
use common::*;

#[test]
fn overlay_car_brakes_by_trainline_in_ecp_mode_and_by_pipe_when_cut_out() {
    let (flat, sys) = load(&repo("models/overlay_single_car.yaml"));
    let run = simulate(&sys, &scenario(&flat, "default"));
    let at = |t: f64| run.times.iter().position(|&s| s >= t - 1e-9).unwrap();
    let psig_of = |name: &str, t: f64| (run.output(&sys, name).unwrap()[at(t)] - PA) / PSI;
    let (ecp, pneumatic) = ("ecp.ecp.brake_cylinder.p", "pneumatic.ecp.brake_cylinder.p");

    // Trainline full service (5-30 s): the ECP car holds 64 +- 2 psig; the cut-out car does not
    // apply (at most the light service its AB valve makes of the pipe's sag, below S-4200's 5 psig).
    for t in [15.0, 20.0, 29.0] {
        assert!((psig_of(ecp, t) - 64.0).abs() <= 2.0, "t = {t}: ECP car {:.2} psig", psig_of(ecp, t));
        assert!(
            psig_of(pneumatic, t) < 5.0,
            "t = {t}: cut-out car {:.2} psig on a trainline command",
            psig_of(pneumatic, t)
        );
    }
    // Pipe reduction of 26 psi (40-90 s): the cut-out car applies through its AB valve and the
    // open cut-out valve to the equalisation of its reservoir into the cylinder; the ECP car's
    // cut-out valve is shut and it stays released.
    let p_cut = psig_of(pneumatic, 89.0);
    assert!((60.0..70.0).contains(&p_cut), "cut-out car on a 26 psi reduction: {p_cut:.2} psig");
    let aux = psig_of("pneumatic.ecp.auxiliary_reservoir.p", 89.0);
    assert!((p_cut - aux).abs() < 0.5, "not equalised: cylinder {p_cut:.2}, reservoir {aux:.2} psig");
    for t in [50.0, 70.0, 89.0] {
        assert!(psig_of(ecp, t) < 1.0, "t = {t}: ECP car {:.2} psig on a pipe reduction", psig_of(ecp, t));
    }
    // Recharging the pipe releases the cut-out car.
    assert!(psig_of(pneumatic, 149.0) < 5.0, "cut-out car not released: {:.2} psig", psig_of(pneumatic, 149.0));
}
