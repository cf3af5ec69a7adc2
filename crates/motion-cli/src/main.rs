//! `motion-cli`: design rational B-spline rigid-body motions from pose files and write
//! them as 4x4 matrices. A thin binary over motion-core: parsing, fitting and writing
//! all live there; this crate reads arguments, places errors and writes files safely.

mod cli;
mod commands;
mod input;
mod output;
mod plot;
mod report;

use std::io::Write;
use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // `motion-cli fit .. | head`: the reader left, which is not an error
        Err(e) if output::is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            let _ = writeln!(std::io::stderr(), "error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
