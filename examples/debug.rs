fn main() {
    let (_f, sys) = consist::load_system(std::path::Path::new("models/ecp_valve.yaml")).unwrap();
    let mut ws = sys.workspace();
    let y = vec![0.314104026387806, 5.312151575571517e-5, 0.08411473190501546];
    for dv in [0.0, 1.0] {
        let d = vec![dv];
        let mut dy = vec![0.0; 3];
        sys.rhs(&mut ws, 0.0, &y, &d, &mut dy).unwrap();
        let pot = sys.potentials(&mut ws, 0.0, &y, &d).unwrap();
        println!("d={dv} dy={dy:?} pot={pot:?}");
    }
}
