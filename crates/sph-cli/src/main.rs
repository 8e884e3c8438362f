//! `sph`: run, check or benchmark a case file (the logic is the library's, so
//! that the Python module's `sph` command is the same program).

use std::process::ExitCode;

fn main() -> ExitCode {
    ExitCode::from(sph_cli::main_with_args(std::env::args()) as u8)
}
