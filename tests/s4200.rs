//! The S-4200 suite on the 50-car rack, asserted on the measured figures against the S-4200
//! requirements (SPEC section 4), and the repeated application against the mass balance.

use consist::s4200::{find_cars, recorded_cars, run_suite, TestResult};
use consist::units::{pa_to_psig, psig_to_pa, ATMOSPHERE_PA};
use std::path::Path;

fn rack() -> (consist::model::FlatModel, consist::system::System) {
    consist::load_system(&Path::new(env!("CARGO_MANIFEST_DIR")).join("models/s4200_rack_50.yaml")).unwrap()
}

fn fig(r: &TestResult, k: &str) -> f64 {
    r.figures
        .get(k)
        .and_then(|v| v.as_f64())
        .unwrap_or_else(|| panic!("{}: figure `{k}` missing or not finite: {:?}", r.name, r.figures))
}

#[test]
fn s4200_figures_on_the_50_car_rack() {
    let (_, sys) = rack();
    assert_eq!(find_cars(&sys).len(), 50);
    let results = run_suite(&sys, 0, &|_, _| {}).unwrap().results;
    let get = |n: &str| &results.iter().find(|(r, _)| r.name == n).unwrap().0;

    let fs = get("full_service");
    assert!(fig(fs, "buildup_s") <= 10.0, "full service build-up {} s", fig(fs, "buildup_s"));
    assert!(fig(fs, "hold_error_psi") <= 2.0, "full service hold error {} psi", fig(fs, "hold_error_psi"));
    assert!(fig(fs, "release_s") <= 15.0, "full service release {} s", fig(fs, "release_s"));
    assert!(fs.pass);

    let ms = get("minimum_service");
    assert!(
        (fig(ms, "held_psig_min") - 9.6).abs() <= 2.0 && (fig(ms, "held_psig_max") - 9.6).abs() <= 2.0,
        "{:?}",
        ms.figures
    );
    assert!(ms.pass);

    let em = get("emergency");
    assert!(fig(em, "buildup_s") <= 10.0, "emergency build-up {} s", fig(em, "buildup_s"));
    assert!(
        (fig(em, "held_psig_min") - 76.8).abs() <= 2.0 && (fig(em, "held_psig_max") - 76.8).abs() <= 2.0,
        "{:?}",
        em.figures
    );
    assert!(em.pass);

    let gr = get("graduated");
    assert!(fig(gr, "max_tracking_error_psi") <= 2.0, "graduated error {} psi", fig(gr, "max_tracking_error_psi"));
    assert!(gr.pass);

    // Repeated full service: the first application reaches 64 psig; the second is bounded below
    // by the mass balance of the auxiliary reservoir and the cylinder at the moment of the
    // second command (charging from the pipe only adds air) and above by the target band.
    // S-4200 sets no time for the second application; the suite gives it a window and reports
    // how long it took. It takes longer than the first: the reservoirs have not recharged.
    let (rep, run) = results.iter().find(|(r, _)| r.name == "repeated_full_service").unwrap();
    assert!(fig(rep, "first_peak_psig") >= 62.0, "{:?}", rep.figures);
    assert!(fig(rep, "second_peak_psig") >= 62.0, "{:?}", rep.figures);
    assert!(fig(rep, "second_buildup_s") <= fig(rep, "second_window_s"), "{:?}", rep.figures);
    assert!(fig(rep, "first_buildup_s") < fig(rep, "second_buildup_s"), "{:?}", rep.figures);
    assert!(fig(rep, "highest_psig") <= 66.0, "{:?}", rep.figures);
    assert!(rep.pass);
    let v_aux = 40967e-6 + 4439.1e-6; // thesis Table 2
    let (v_dead, v_swept) = (4839.3e-6, 10296e-6);
    let t2 = consist::s4200::test_plans().into_iter().find(|p| p.0 == "repeated_full_service").unwrap().2[2].0;
    let k2 = run.times.iter().position(|&t| t >= t2 - 1e-9).unwrap();
    for car in recorded_cars(&sys, run) {
        let p_aux = run.outputs[k2][car.auxiliary];
        let p_cyl = run.outputs[k2][car.cylinder];
        assert!(pa_to_psig(p_cyl) < 1.0, "{} not released before the second application", car.name);
        // Air in aux + released cylinder, spread over aux + cylinder at shoe contact.
        let bound = (p_aux * v_aux + ATMOSPHERE_PA * v_dead) / (v_aux + v_dead + v_swept);
        let peak = run.outputs[k2..].iter().map(|o| o[car.cylinder]).fold(f64::NEG_INFINITY, f64::max);
        assert!(
            peak >= bound - 100.0,
            "{}: second peak {:.2} psig below the mass-balance bound {:.2} psig",
            car.name,
            pa_to_psig(peak),
            pa_to_psig(bound)
        );
        assert!(peak <= psig_to_pa(66.0), "{}: second peak {:.2} psig over the band", car.name, pa_to_psig(peak));
    }
}
