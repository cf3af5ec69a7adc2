//! `motion-viewer [FILE]`: the window, or with `--screenshot` one offscreen frame.

use std::process::ExitCode;

use clap::Parser as _;
use motion_viewer::{Args, headless, window};

fn main() -> ExitCode {
    let args = Args::parse();
    let outcome = match args.screenshot.clone() {
        Some(out) => headless::run(&args, &out).map_err(|e| format!("{e:#}")),
        None => window::run_window(args).map_err(|e| e.to_string()),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("motion-viewer: {message}");
            ExitCode::FAILURE
        }
    }
}
