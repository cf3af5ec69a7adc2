//! Time along a motion whose parameters are times, and its speeds and accelerations.
//!
//! A fit with time parameters has `u(tau) = (tau - tau_0) / (tau_m - tau_0)`
//! (docs/math.md §8): core's [`TimeSpan::parameter`], the formula of the data
//! parameters, maps a time to `u`, and [`TimeSpan::time_at`] maps back. Playback, its
//! slider and the plots of speed and acceleration read time through [`TimeAxis`].

use motion_core::{DerivativeOrder, Frame, Motion, MotionError};
use motion_io::{Time, TimeSpan};

/// The time axis of a time-parametrised motion: seconds since the first pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeAxis {
    span: TimeSpan,
}

impl TimeAxis {
    /// The axis of `span`, when it has a positive, finite length.
    pub fn new(span: TimeSpan) -> Option<Self> {
        let seconds = span.seconds();
        (seconds > 0.0 && seconds.is_finite()).then_some(Self { span })
    }

    /// The first and last time.
    pub fn span(&self) -> TimeSpan {
        self.span
    }

    /// `tau_m - tau_0` in seconds.
    pub fn seconds(&self) -> f64 {
        self.span.seconds()
    }

    /// Seconds since the first pose at parameter `u`.
    pub fn seconds_at(&self, u: f64) -> f64 {
        self.span.time_at(u).seconds_since(self.span.first)
    }

    /// The absolute time at parameter `u`, in the timestamps' unit.
    pub fn time_at(&self, u: f64) -> Time {
        self.span.time_at(u)
    }

    /// The parameter `u` of `seconds` since the first pose, by core's data-parameter
    /// formula, clamped into `[0, 1]`.
    pub fn u_at(&self, seconds: f64) -> f64 {
        let tau = match self.span.first {
            Time::Seconds(first) => Time::Seconds(first + seconds),
            Time::Nanoseconds(first) => {
                Time::Nanoseconds(first.saturating_add((seconds * 1e9).round() as i64))
            }
        };
        let u = self.span.parameter(tau);
        if u.is_nan() { 0.0 } else { u.clamp(0.0, 1.0) }
    }
}

/// Points of each plotted derivative series.
pub const DERIVATIVE_POINTS: usize = 3000;

/// Speed and acceleration magnitudes along a motion, for plotting: `(x, value)`
/// pairs, `x` in seconds since the first pose with a time axis, else `u` (values then
/// per unit `u`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Derivatives {
    /// Whether `x` is seconds (values per second) rather than `u`.
    pub in_seconds: bool,
    /// `|v|`, the speed of the body's origin.
    pub speed: Vec<[f64; 2]>,
    /// `|omega|`, the angular speed (radians).
    pub angular_speed: Vec<[f64; 2]>,
    /// `|t''|`, the linear acceleration magnitude.
    pub acceleration: Vec<[f64; 2]>,
    /// `|alpha|`, the angular acceleration magnitude (radians).
    pub angular_acceleration: Vec<[f64; 2]>,
}

impl Derivatives {
    /// The magnitudes at `points` equally spaced parameters from 0 to 1 (at least
    /// 2), by core's sampling with velocities and accelerations, per second when
    /// `time` is given ([`Frame::per_time`]).
    ///
    /// # Errors
    /// Core's sampling error (a vanishing rotation part).
    pub fn of(
        motion: &Motion,
        time: Option<&TimeAxis>,
        points: usize,
    ) -> Result<Self, MotionError> {
        let n = points.max(2);
        let us: Vec<f64> = (0..n).map(|k| k as f64 / (n - 1) as f64).collect();
        let mut frames = Vec::with_capacity(n);
        motion.sample_at(&us, DerivativeOrder::Acceleration, &mut frames)?;
        let mut out = Self {
            in_seconds: time.is_some(),
            ..Self::default()
        };
        for f in frames {
            let f: Frame = time.map_or(f, |t| f.per_time(t.seconds()));
            let x = time.map_or(f.u, |t| t.seconds_at(f.u));
            let v = f.velocity.unwrap_or_default();
            let a = f.acceleration.unwrap_or_default();
            out.speed.push([x, v.linear.norm()]);
            out.angular_speed.push([x, v.angular.norm()]);
            out.acceleration.push([x, a.linear.norm()]);
            out.angular_acceleration.push([x, a.angular.norm()]);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use motion_core::Pose;
    use motion_core::design::{ControlOptions, control_motion};

    fn seconds(a: f64, b: f64) -> TimeSpan {
        TimeSpan {
            first: Time::Seconds(a),
            last: Time::Seconds(b),
        }
    }

    #[test]
    fn seconds_and_parameters_round_trip_in_both_units() {
        let axis = TimeAxis::new(seconds(100.0, 104.0)).unwrap();
        assert_eq!(axis.seconds(), 4.0);
        assert_eq!(axis.u_at(1.0), 0.25);
        assert_eq!(axis.seconds_at(0.75), 3.0);
        assert_eq!(axis.u_at(-3.0), 0.0);
        assert_eq!(axis.u_at(9.0), 1.0);
        let ns = TimeAxis::new(TimeSpan {
            first: Time::Nanoseconds(1_403_636_579_758_555_392),
            last: Time::Nanoseconds(1_403_636_581_758_555_392),
        })
        .unwrap();
        assert_eq!(ns.u_at(0.5), 0.25);
        assert_eq!(ns.seconds_at(0.25), 0.5);
        assert_eq!(
            ns.time_at(0.5),
            Time::Nanoseconds(1_403_636_580_758_555_392)
        );
        assert!(TimeAxis::new(seconds(3.0, 3.0)).is_none(), "no length");
    }

    #[test]
    fn a_straight_line_has_constant_speed_per_second() {
        // the origin moves 2 units in u: 0.5 units per second over 4 seconds
        let b = Pose::try_from_xyzw([0., 0., 0., 1.], [2., 0., 0.]).unwrap();
        let options = ControlOptions {
            degree: 1,
            radius: Some(1.0),
            ..Default::default()
        };
        let motion = control_motion(&[Pose::identity(), b], &options)
            .unwrap()
            .motion;
        let axis = TimeAxis::new(seconds(10.0, 14.0)).unwrap();
        let d = Derivatives::of(&motion, Some(&axis), 5).unwrap();
        assert!(d.in_seconds);
        let xs: Vec<f64> = d.speed.iter().map(|p| p[0]).collect();
        assert_eq!(xs, [0.0, 1.0, 2.0, 3.0, 4.0]);
        for p in &d.speed {
            assert!((p[1] - 0.5).abs() < 1e-12, "{p:?}");
        }
        assert!(d.angular_speed.iter().all(|p| p[1] < 1e-12));
        assert!(d.acceleration.iter().all(|p| p[1] < 1e-9));
        let per_u = Derivatives::of(&motion, None, 3).unwrap();
        assert_eq!(per_u.speed[1], [0.5, 2.0]);
    }
}
