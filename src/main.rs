//! The `consist` command line: run, check, s4200, compare (SPEC section 5).

fn main() {
    let code = consist_cli::main();
    std::process::exit(code);
}

mod consist_cli {
    include!("cli.rs");
}
