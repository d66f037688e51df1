fn main() {
    let (f, sys) = consist::load_system(std::path::Path::new("models/ecp_valve.yaml")).unwrap();
    let mut sc = f.scenarios[0].clone();
    sc.duration_s = 3.05;
    let run = consist::solver::simulate(&sys, &sc, &Default::default(), &mut |_| {}).unwrap();
    let n = run.times.len();
    for k in n-15..n { println!("{} {:?}", run.times[k], run.states[k]); }
    println!("{:?}", run.stats);
}
