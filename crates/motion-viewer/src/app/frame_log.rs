//! Frame timing printed to stderr when `MOTION_VIEWER_FRAME_LOG` is set (for
//! measuring); with the value `orbit` the camera also turns, so every frame redraws
//! the 3D view.

use std::time::{Duration, Instant};

/// Frames and interface time since the last line printed.
#[derive(Debug)]
pub(super) struct FrameLog {
    since: Instant,
    frames: u32,
    ui_time: Duration,
    worst: Duration,
    /// Turn the camera a little every frame.
    pub orbit: bool,
}

impl FrameLog {
    /// The log the environment asks for, if any.
    pub fn from_env() -> Option<Self> {
        std::env::var_os("MOTION_VIEWER_FRAME_LOG").map(|v| Self::new(v == "orbit"))
    }

    fn new(orbit: bool) -> Self {
        Self {
            since: Instant::now(),
            frames: 0,
            ui_time: Duration::ZERO,
            worst: Duration::ZERO,
            orbit,
        }
    }

    /// Counts a frame whose interface took `ui_time`; every 2 s prints a line.
    pub fn frame(&mut self, ui_time: Duration, poses: usize, bodies: usize) {
        self.frames += 1;
        self.ui_time += ui_time;
        self.worst = self.worst.max(ui_time);
        let elapsed = self.since.elapsed();
        if elapsed >= Duration::from_secs(2) {
            eprintln!(
                "motion-viewer: {:.1} frames/s, ui {:.2} ms mean, {:.2} ms worst, {poses} poses, {bodies} bodies",
                f64::from(self.frames) / elapsed.as_secs_f64(),
                self.ui_time.as_secs_f64() * 1e3 / f64::from(self.frames.max(1)),
                self.worst.as_secs_f64() * 1e3,
            );
            *self = Self::new(self.orbit);
        }
    }
}
