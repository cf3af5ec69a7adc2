//! Playback of a body along a motion: in real time along a fit with time parameters
//! (seconds of motion per second, times a speed factor), else one pass from `u = 0`
//! to `u = 1` in a set number of seconds.

use super::ViewerApp;
use super::time::TimeAxis;

/// The slowest and fastest playback speed factors.
pub const SPEED_RANGE: std::ops::RangeInclusive<f64> = 0.25..=8.0;

/// Playback of a body along a motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Playback {
    /// Whether `u` advances by itself.
    pub playing: bool,
    /// The curve parameter of the highlighted body, 0 to 1.
    pub u: f64,
    /// Seconds of motion per second of playback, in real time.
    pub speed: f64,
}

impl Default for Playback {
    fn default() -> Self {
        Self {
            playing: false,
            u: 0.0,
            speed: 1.0,
        }
    }
}

impl ViewerApp {
    /// The pose of the playback body, when its motion is shown and computed.
    pub fn playback_frame(&self) -> Option<glam::Mat4> {
        let result = self.motion(self.settings.playback)?;
        let pose = result
            .design
            .motion
            .pose_at(self.playback.u.clamp(0.0, 1.0))
            .ok()?;
        Some(crate::render::scene::pose_matrix(&pose))
    }

    /// The time axis of the played motion, when playback runs in real time: a shown,
    /// computed fit with time parameters.
    pub fn playback_time(&self) -> Option<TimeAxis> {
        self.motion(self.settings.playback)?.time
    }

    /// Advances playback by `dt` seconds (time passing, not a user's change): by
    /// `dt` times the speed factor in seconds of motion, or by `dt` over the seconds
    /// per pass without times. Past the end it starts again.
    pub fn advance(&mut self, dt: f32) {
        if !self.playback.playing {
            return;
        }
        let dt = f64::from(dt);
        let u = self.playback.u;
        self.playback.u = match self.playback_time() {
            Some(axis) => {
                let seconds = axis.seconds_at(u) + dt * self.playback.speed;
                // past the end: around again
                let span = axis.seconds();
                axis.u_at(if seconds > span {
                    seconds % span
                } else {
                    seconds
                })
            }
            None => {
                let next = u + dt / f64::from(self.settings.play_seconds.max(0.1));
                if next > 1.0 { next.fract() } else { next }
            }
        };
    }
}
