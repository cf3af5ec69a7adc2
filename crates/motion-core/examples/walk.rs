//! Writes a seeded smooth random walk of poses as a TUM file, for benchmarks and
//! trying the tools on large inputs.
//!
//! `cargo run --release -p motion-core --example walk -- COUNT [SEED] > poses.tum`

#[path = "common/walk.rs"]
mod walk;

use motion_core::io::{InputFormat, write_poses};

fn main() {
    let mut args = std::env::args().skip(1);
    let count: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1000);
    let seed: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(7);
    let poses = walk::smooth_walk(count, seed);
    // a 1 kHz log
    let times: Vec<f64> = (0..count).map(|k| k as f64 * 1e-3).collect();
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::with_capacity(1 << 20, stdout.lock());
    if let Err(e) = write_poses(&poses, Some(&times), InputFormat::Tum, &mut out) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
