//! Writes a seeded smooth random walk of poses as a TUM (or EuRoC, KITTI...) file, for
//! benchmarks and trying the tools on large inputs.
//!
//! `cargo run --release -p motion-io --example walk -- COUNT [SEED] [FORMAT] > poses.tum`

#[path = "../../motion-core/examples/common/walk.rs"]
mod walk;

use motion_io::{InputFormat, Timestamps, write_poses};

fn main() {
    let mut args = std::env::args().skip(1);
    let count: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1000);
    let seed: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(7);
    let format: InputFormat = match args.next().map(|s| s.parse()) {
        None => InputFormat::Tum,
        Some(Ok(f)) => f,
        Some(Err(e)) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let poses = walk::smooth_walk(count, seed);
    // a 1 kHz log
    let times = match format {
        InputFormat::Euroc => Timestamps::from_nanoseconds(
            (0..count as i64)
                .map(|k| 1_403_636_579_758_555_392 + k * 1_000_000)
                .collect(),
        ),
        _ => Timestamps::from_seconds((0..count).map(|k| k as f64 * 1e-3).collect())
            .expect("finite times"),
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::with_capacity(1 << 20, stdout.lock());
    if let Err(e) = write_poses(&poses, Some(&times), format, &mut out) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
