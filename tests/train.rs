//! The thesis's 75-car, 3-locomotive train (section 6.2) with ECP and with conventional brakes,
//! full service held until it stops (`stop` scenario of models/train_75_*.yaml): the energy
//! budget closes (kinetic energy = brake-shoe work + running resistance + what the draft gears
//! dissipate), the ECP train stops within the bound of SPEC section 4's consistency check, the
//! conventional train, whose application runs down the pipe, stops farther, and its run-in puts
//! its couplers in harder compression.

mod common;
use common::*;
use consist::solver::Run;
use consist::system::System;

struct Stop {
    distance_m: f64,
    kinetic_j: f64,
    brake_work_j: f64,
    resistance_work_j: f64,
    peak_compression_n: f64,
    brake_force_n: f64,
}

fn stop(model: &str) -> Stop {
    let (flat, sys) = load(&repo(&format!("models/{model}.yaml")));
    let run = simulate(&sys, &scenario(&flat, "stop"));
    budget(&sys, &run)
}

fn budget(sys: &System, run: &Run) -> Stop {
    let figures = consist::train::figures(sys, run, None).expect("a train");
    let end = (1..run.times.len())
        .find(|&i| figures.com_v[i] < consist::train::STOPPED_M_PER_S)
        .expect("the train never stopped");
    let integrate = |f: &dyn Fn(usize) -> f64| {
        (1..=end).map(|i| 0.5 * (f(i - 1) + f(i)) * (run.times[i] - run.times[i - 1])).sum::<f64>()
    };
    let (mut kinetic, mut brake, mut resistance, mut brake_force) = (0.0, 0.0, 0.0, 0.0);
    for v in sys.outputs().names().iter().filter_map(|n| n.strip_suffix(".body.v")) {
        let vel = run.output(sys, &format!("{v}.body.v")).unwrap();
        let mass = run.output(sys, &format!("{v}.body.mass")).unwrap()[0];
        kinetic += 0.5 * mass * (vel[0] * vel[0] - vel[end] * vel[end]);
        // Davis coefficients of library/vehicle.yaml, restated: car or locomotive.
        let (a, b, c) = if v.starts_with("loco") { (1708.0, 54.93, 0.9816) } else { (1274.0, 42.69, 0.9816) };
        let sigma = |i: usize| (vel[i] / 0.01).tanh();
        resistance += integrate(&|i| (a * sigma(i) + b * vel[i] + c * vel[i] * vel[i].abs()) * vel[i]);
        if let Some(fb) = run.output(sys, &format!("{v}.brake.brake_cylinder.retarding_force")) {
            brake += integrate(&|i| fb[i] * sigma(i) * vel[i]);
            brake_force += fb[end];
        }
    }
    let peak_compression_n = -figures.coupler_extremes_n.iter().map(|e| e.1).fold(0.0, f64::min);
    Stop {
        distance_m: figures.com_s[end] - figures.com_s[0],
        kinetic_j: kinetic,
        brake_work_j: brake,
        resistance_work_j: resistance,
        peak_compression_n,
        brake_force_n: brake_force,
    }
}

#[test]
fn ecp_and_conventional_trains_stop_on_their_energy_budgets() {
    let (ecp, conventional) = std::thread::scope(|s| {
        let e = s.spawn(|| stop("train_75_ecp"));
        let c = s.spawn(|| stop("train_75_conventional"));
        (e.join().unwrap(), c.join().unwrap())
    });
    for (name, r) in [("ECP", &ecp), ("conventional", &conventional)] {
        // What the brakes and the resistance did not absorb went into the draft gears' friction:
        // positive, and small.
        let gears = r.kinetic_j - r.brake_work_j - r.resistance_work_j;
        println!(
            "{name}: stopped in {:.1} m; kinetic {:.4e} J = brakes {:.4e} + resistance {:.4e} + draft gears {:.3e}; peak compression {:.1} kN",
            r.distance_m, r.kinetic_j, r.brake_work_j, r.resistance_work_j, gears, r.peak_compression_n / 1e3
        );
        assert!(
            gears > -1e-3 * r.kinetic_j && gears < 0.02 * r.kinetic_j,
            "{name}: energy budget leaves {gears:.3e} J of {:.3e} J",
            r.kinetic_j
        );
    }
    // SPEC section 4: 75 cars at about 44 kN stop the 10 230 t train from 29.1 m/s in roughly
    // 1.45 km with no propagation delay. Bound it: all the final brake force from the command at
    // 5 s, no resistance (upper), and the same with all the resistance at its 29.1 m/s value (lower).
    let (mass, v0) = (10_230.3e3, 29.1);
    let f = ecp.brake_force_n;
    assert!((f / 75.0 - 44_000.0).abs() < 1_000.0, "ECP brake force per car {:.0} N", f / 75.0);
    let upper = v0 * 5.0 + mass * v0 * v0 / (2.0 * f) + v0 * 4.0; // plus a 4 s build-up at full speed
    let resistance_at_v0 =
        75.0 * (1274.0 + 42.69 * v0 + 0.9816 * v0 * v0) + 3.0 * (1708.0 + 54.93 * v0 + 0.9816 * v0 * v0);
    let lower = v0 * 5.0 + mass * v0 * v0 / (2.0 * (f + resistance_at_v0));
    assert!(
        ecp.distance_m > lower && ecp.distance_m < upper,
        "ECP train stopped in {:.1} m, bounds {lower:.1}-{upper:.1} m",
        ecp.distance_m
    );
    assert!(
        conventional.distance_m > ecp.distance_m,
        "conventional {:.1} m, ECP {:.1} m",
        conventional.distance_m,
        ecp.distance_m
    );
    assert!(
        conventional.peak_compression_n > ecp.peak_compression_n,
        "peak compression: conventional {:.1} kN, ECP {:.1} kN",
        conventional.peak_compression_n / 1e3,
        ecp.peak_compression_n / 1e3
    );
}
