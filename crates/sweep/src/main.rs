//! The `drillsweep` command line.

use std::process::ExitCode;

fn main() -> ExitCode {
    match drillsweep::cli::main() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("drillsweep: error: {e:#}");
            ExitCode::from(2)
        }
    }
}
