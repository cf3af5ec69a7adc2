//! Playback of a body along a motion: in real time along a fit with time parameters
//! (seconds of motion per second, times a speed factor), else one pass from `u = 0`
//! to `u = 1` in a set number of seconds, in equal steps of `u` or, with arc spacing,
//! at constant speed along the path (docs/math.md §16).

use std::sync::Arc;

use motion_core::arc::{ArcTable, Spacing};

use super::ViewerApp;
use super::compute::MotionResult;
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
    /// How `u` advances: in equal steps of `u` (or of time, along a fit with time
    /// parameters), or of arc length (constant speed, one pass in the seconds per
    /// pass, times or not).
    pub spacing: Spacing,
}

impl Default for Playback {
    fn default() -> Self {
        Self {
            playing: false,
            u: 0.0,
            speed: 1.0,
            spacing: Spacing::Uniform,
        }
    }
}

/// The arc-length table of the played motion, computed once per motion (a new result
/// is a new motion), not per frame.
#[derive(Debug, Default)]
pub struct ArcCache {
    /// The result the table is of (kept, so its address names it while cached), and
    /// the table or why there is none (a motion that neither moves nor turns).
    entry: Option<(Arc<MotionResult>, Result<ArcTable, String>)>,
}

impl ArcCache {
    /// The table of `result`, computed when it is not the one cached.
    fn table_of(&mut self, result: &Arc<MotionResult>) -> &Result<ArcTable, String> {
        if self
            .entry
            .as_ref()
            .is_some_and(|(r, _)| !Arc::ptr_eq(r, result))
        {
            self.entry = None;
        }
        let (_, table) = self.entry.get_or_insert_with(|| {
            let table = result.design.motion.arc_table().map_err(|e| e.to_string());
            (result.clone(), table)
        });
        table
    }

    /// The cached table if it is of `result`.
    fn cached(&self, result: &Arc<MotionResult>) -> Option<&Result<ArcTable, String>> {
        self.entry
            .as_ref()
            .filter(|(r, _)| Arc::ptr_eq(r, result))
            .map(|(_, t)| t)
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
    /// computed fit with time parameters, played with uniform spacing (arc spacing
    /// plays at constant speed instead).
    pub fn playback_time(&self) -> Option<TimeAxis> {
        if self.playback.spacing == Spacing::Arc {
            return None;
        }
        self.motion(self.settings.playback)?.time
    }

    /// Why arc spacing plays in equal steps of `u` instead: the played motion has no
    /// arc length (it neither moves nor turns). `None` while it plays at constant
    /// speed, with uniform spacing, or before its table is made.
    pub fn playback_arc_problem(&self) -> Option<&str> {
        if self.playback.spacing != Spacing::Arc {
            return None;
        }
        let result = self.motion(self.settings.playback)?;
        self.playback_arc
            .cached(result)?
            .as_ref()
            .err()
            .map(String::as_str)
    }

    /// The arc-length table of the played motion, made when the motion changed; `None`
    /// with uniform spacing, without a computed motion, or for a motion without arc
    /// length.
    fn playback_arc_table(&mut self) -> Option<&ArcTable> {
        if self.playback.spacing != Spacing::Arc {
            return None;
        }
        let result = self.motions[self.settings.playback.index()]
            .result
            .as_ref()
            .filter(|_| self.settings.layers.motion(self.settings.playback))?;
        self.playback_arc.table_of(result).as_ref().ok()
    }

    /// Advances playback by `dt` seconds (time passing, not a user's change): by
    /// `dt` times the speed factor in seconds of motion, or by `dt` over the seconds
    /// per pass without times, or with arc spacing by that fraction of the path's
    /// length. Past the end it starts again.
    pub fn advance(&mut self, dt: f32) {
        // the table is made as soon as arc spacing plays a new motion, playing or not,
        // so the panel can say when there is none
        let seconds_per_pass = f64::from(self.settings.play_seconds.max(0.1));
        let dt = f64::from(dt);
        let u = self.playback.u;
        let playing = self.playback.playing;
        if let Some(table) = self.playback_arc_table() {
            if playing {
                let length = table.length();
                let s = table.length_at(u) + dt / seconds_per_pass * length;
                let s = if s > length { s % length } else { s };
                self.playback.u = table.parameter_at(s);
            }
            return;
        }
        if !playing {
            return;
        }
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
                let next = u + dt / seconds_per_pass;
                if next > 1.0 { next.fract() } else { next }
            }
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::Action;
    use crate::layers::MotionKind;
    use std::time::Duration;

    fn app() -> ViewerApp {
        let mut app =
            ViewerApp::with_wake(Default::default(), &Default::default(), Arc::new(|| {}));
        assert!(app.wait_idle(Duration::from_secs(60)), "motions computed");
        app
    }

    /// The length of the body origin's path from `a` to `b`, by chords at 4000 points.
    fn path_length(app: &ViewerApp, a: f64, b: f64) -> f64 {
        let motion = &app.motion(MotionKind::DualQuat).unwrap().design.motion;
        let at = |u: f64| *motion.pose_at(u).unwrap().translation();
        let n = 4000;
        (0..n)
            .map(|k| {
                let u = |k: usize| a + (b - a) * k as f64 / n as f64;
                (at(u(k + 1)) - at(u(k))).norm()
            })
            .sum()
    }

    /// The playback parameters of 12 steps of 0.2 s from `u = 0`.
    fn played(app: &mut ViewerApp) -> Vec<f64> {
        app.apply(Action::SetPlaybackU(0.0));
        app.apply(Action::TogglePlay);
        let mut us = vec![app.playback().u];
        for _ in 0..12 {
            app.advance(0.2);
            us.push(app.playback().u);
        }
        app.apply(Action::TogglePlay);
        us
    }

    /// The path lengths between consecutive parameters.
    fn steps(app: &ViewerApp, us: &[f64]) -> Vec<f64> {
        us.windows(2)
            .map(|w| path_length(app, w[0], w[1]))
            .collect()
    }

    fn spread(steps: &[f64]) -> f64 {
        let max = steps.iter().copied().fold(f64::MIN, f64::max);
        let min = steps.iter().copied().fold(f64::MAX, f64::min);
        (max - min) / max
    }

    #[test]
    fn with_arc_spacing_equal_time_steps_are_equal_path_lengths() {
        let mut app = app();
        app.apply(Action::SetPlaybackMotion(MotionKind::DualQuat));
        app.apply(Action::SetPlaySeconds(4.0));
        // uniform in u the bundled poses' motion is not at constant speed: the
        // measurement can tell
        let us = played(&mut app);
        let uniform = steps(&app, &us);
        assert!(spread(&uniform) > 1e-2, "{uniform:?}");

        app.apply(Action::SetPlaybackSpacing(Spacing::Arc));
        let us = played(&mut app);
        let arc = steps(&app, &us);
        assert!(spread(&arc) < 1e-6, "{arc:?}");
        // 0.2 s of a 4 s pass is a twentieth of the whole path
        let whole = path_length(&app, 0.0, 1.0);
        assert!(
            (arc[0] / whole - 0.05).abs() < 1e-6,
            "{} of {whole}",
            arc[0]
        );
        assert_eq!(app.playback_arc_problem(), None);
        // the table is made once for the motion, not per frame
        let table = app.playback_arc.entry.as_ref().map(|(r, _)| Arc::as_ptr(r));
        app.advance(0.2);
        assert_eq!(
            app.playback_arc.entry.as_ref().map(|(r, _)| Arc::as_ptr(r)),
            table
        );
    }

    #[test]
    fn arc_spacing_past_the_end_starts_again_and_keeps_the_pace() {
        let mut app = app();
        app.apply(Action::SetPlaybackSpacing(Spacing::Arc));
        app.apply(Action::SetPlaySeconds(1.0));
        app.apply(Action::SetPlaybackU(0.0));
        app.apply(Action::TogglePlay);
        // 1.25 passes: a quarter of the path along
        for _ in 0..5 {
            app.advance(0.25);
        }
        let u = app.playback().u;
        let whole = path_length(&app, 0.0, 1.0);
        let along = path_length(&app, 0.0, u);
        assert!((along / whole - 0.25).abs() < 1e-6, "{along} of {whole}");
    }

    #[test]
    fn a_motion_without_arc_length_plays_in_steps_of_u_and_says_why() {
        let mut app = app();
        let still = motion_core::Pose::identity();
        for index in 0..app.doc().poses.len() {
            app.apply(Action::MovePose { index, pose: still });
        }
        // the control-point motion of identical poses stands still
        app.apply(Action::SetLayer(crate::layers::Layer::BSpline, true));
        app.apply(Action::SetPlaybackMotion(MotionKind::BSpline));
        assert!(app.wait_idle(Duration::from_secs(60)));
        assert!(app.motion(MotionKind::BSpline).is_some());
        app.apply(Action::SetPlaybackSpacing(Spacing::Arc));
        app.apply(Action::SetPlaybackU(0.0));
        app.apply(Action::TogglePlay);
        app.advance(0.5);
        let problem = app.playback_arc_problem().map(str::to_owned);
        assert!(
            problem.as_deref().is_some_and(|p| p.contains("arc")),
            "{problem:?}"
        );
        // as uniform: 0.5 s of 4 s per pass
        assert!(
            (app.playback().u - 0.125).abs() < 1e-12,
            "{}",
            app.playback().u
        );
    }
}
