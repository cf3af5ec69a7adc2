//! Playback of a body along a motion.

use super::ViewerApp;

/// Playback of a body along a motion.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Playback {
    /// Whether `u` advances by itself.
    pub playing: bool,
    /// The curve parameter of the highlighted body, 0 to 1.
    pub u: f64,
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

    /// Advances playback by `dt` seconds (time passing, not a user's change).
    pub fn advance(&mut self, dt: f32) {
        if !self.playback.playing {
            return;
        }
        let step = f64::from(dt) / f64::from(self.settings.play_seconds.max(0.1));
        self.playback.u += step;
        if self.playback.u > 1.0 {
            self.playback.u = self.playback.u.fract();
        }
    }
}
