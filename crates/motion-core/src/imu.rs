//! A synthetic IMU: the gyroscope and accelerometer readings of a body that follows a
//! motion, with optional noise (docs/math.md §10).
//!
//! The sensor sits at the body origin, along the body axes. With `R` the rotation,
//! `omega` the angular velocity and `t''` the acceleration of the origin (world frame,
//! per second), the gyroscope reads `R^T omega` and the accelerometer the specific
//! force `R^T (t'' - g)`: a body at rest reads `-g`, `+9.81` m/s^2 on its up axis.
//!
//! Noise follows the continuous-time model of Kalibr's `imu.yaml`: white noise of
//! densities `sigma_g`, `sigma_a` and biases that random-walk with densities
//! `sigma_bg`, `sigma_ba`. At a step `dt` a reading adds `b + sigma / sqrt(dt) n` and the
//! bias steps by `sigma_b sqrt(dt) n`, `n ~ N(0, I)`.

use nalgebra::Vector3;
use rand_chacha::ChaCha20Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};
use rayon::prelude::*;

use crate::{DerivativeOrder, Motion, MotionError};

/// Gravity in the world frame unless told otherwise: `(0, 0, -9.81)` m/s^2 (z up).
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// Samples per parallel work item.
const CHUNK: usize = 4096;

/// The noise model of Kalibr's `imu.yaml`, in its units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuNoise {
    /// Gyroscope white noise density `sigma_g`, rad/s/sqrt(Hz).
    pub gyro_density: f64,
    /// Accelerometer white noise density `sigma_a`, m/s^2/sqrt(Hz).
    pub accel_density: f64,
    /// Gyroscope bias random walk `sigma_bg`, rad/s^2/sqrt(Hz).
    pub gyro_random_walk: f64,
    /// Accelerometer bias random walk `sigma_ba`, m/s^3/sqrt(Hz).
    pub accel_random_walk: f64,
}

impl ImuNoise {
    /// The model from `[sigma_g, sigma_a, sigma_bg, sigma_ba]`, in that order (as on
    /// command lines).
    ///
    /// ```
    /// use motion_core::imu::ImuNoise;
    /// let noise = ImuNoise::try_new([1.7e-4, 2.0e-3, 1.9e-5, 3.0e-3]).unwrap();
    /// assert_eq!(noise.accel_density, 2.0e-3);
    /// assert!(ImuNoise::try_new([1.0, -1.0, 0.0, 0.0]).is_err());
    /// ```
    ///
    /// # Errors
    /// [`MotionError::InvalidImuNoise`] naming the first value that is negative, NaN or
    /// infinite.
    pub fn try_new(sigmas: [f64; 4]) -> Result<Self, MotionError> {
        const NAMES: [&str; 4] = ["sigma_g", "sigma_a", "sigma_bg", "sigma_ba"];
        if let Some(i) = sigmas.iter().position(|s| !(s.is_finite() && *s >= 0.0)) {
            return Err(MotionError::InvalidImuNoise {
                name: NAMES[i],
                value: sigmas[i],
            });
        }
        let [
            gyro_density,
            accel_density,
            gyro_random_walk,
            accel_random_walk,
        ] = sigmas;
        Ok(Self {
            gyro_density,
            accel_density,
            gyro_random_walk,
            accel_random_walk,
        })
    }
}

/// How to simulate the sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuOptions {
    /// Gravity in the world frame, m/s^2.
    pub gravity: Vector3<f64>,
    /// Noise, or exact readings.
    pub noise: Option<ImuNoise>,
    /// The seed of the noise: one seed, one sequence of readings, on every platform and
    /// version (ChaCha20's stream and a Box-Muller transform written here).
    pub seed: u64,
}

impl Default for ImuOptions {
    fn default() -> Self {
        Self {
            gravity: Vector3::from(DEFAULT_GRAVITY),
            noise: None,
            seed: 0,
        }
    }
}

/// One IMU sample, in the body frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ImuReading {
    /// Angular velocity `R^T omega`, rad/s.
    pub gyro: Vector3<f64>,
    /// Specific force `R^T (t'' - g)`, m/s^2.
    pub accel: Vector3<f64>,
}

/// The readings of an IMU riding on `motion` at the curve parameters `us`, where the
/// parameter is time: `u = (tau - tau_0) / span`, `span = tau_m - tau_0` in seconds.
/// Rates come out per second. Noise, if any, uses the steps
/// `dt_k = (u_k - u_(k-1)) span` (the first sample the step after it), so it needs
/// strictly increasing parameters.
///
/// ```
/// use motion_core::{Pose, design::{ControlOptions, control_motion}, imu::{simulate, ImuOptions}};
/// // a body at rest, z up: the accelerometer reads +9.81 on z
/// let rest = Pose::try_from_xyzw([0., 0., 0., 1.], [1., 2., 3.]).unwrap();
/// let motion = control_motion(&[rest, rest], &ControlOptions { degree: 1, radius: Some(1.0), ..Default::default() }).unwrap().motion;
/// let readings = simulate(&motion, &[0.0, 0.5, 1.0], 10.0, &ImuOptions::default()).unwrap();
/// assert!((readings[1].accel.z - 9.81).abs() < 1e-12 && readings[1].gyro.norm() < 1e-12);
/// ```
///
/// # Errors
/// [`MotionError::InvalidTimeSpan`] unless `span` is positive and finite,
/// [`MotionError::InvalidGravity`] for non-finite gravity,
/// [`MotionError::ParameterOutOfRange`] for a parameter outside `[0, 1]`,
/// [`MotionError::ImuNoiseSteps`] for noise on fewer than two samples or on parameters
/// that do not increase, [`MotionError::VanishingRealPart`] where the rotation is
/// undefined.
pub fn simulate(
    motion: &Motion,
    us: &[f64],
    span: f64,
    options: &ImuOptions,
) -> Result<Vec<ImuReading>, MotionError> {
    if !(span.is_finite() && span > 0.0) {
        return Err(MotionError::InvalidTimeSpan { seconds: span });
    }
    let g = options.gravity;
    if !g.iter().all(|x| x.is_finite()) {
        return Err(MotionError::InvalidGravity {
            x: g.x,
            y: g.y,
            z: g.z,
        });
    }
    if options.noise.is_some() {
        check_steps(us)?;
    }
    let sampler = motion.sampler(us.len());
    let chunks: Vec<Result<Vec<ImuReading>, MotionError>> = us
        .par_chunks(CHUNK)
        .map(|chunk| {
            let mut frames = Vec::with_capacity(chunk.len());
            sampler.frames_at(chunk, DerivativeOrder::Acceleration, &mut frames)?;
            Ok(frames
                .iter()
                .map(|f| {
                    let f = f.per_time(span);
                    let r = f.pose.rotation();
                    let (v, a) = (
                        f.velocity.unwrap_or_default(),
                        f.acceleration.unwrap_or_default(),
                    );
                    ImuReading {
                        gyro: r.inverse_transform_vector(&v.angular),
                        accel: r.inverse_transform_vector(&(a.linear - g)),
                    }
                })
                .collect())
        })
        .collect();
    let mut readings = Vec::with_capacity(us.len());
    for chunk in chunks {
        readings.extend(chunk?);
    }
    if let Some(noise) = options.noise {
        add_noise(&mut readings, us, span, &noise, options.seed);
    }
    Ok(readings)
}

fn check_steps(us: &[f64]) -> Result<(), MotionError> {
    if us.len() < 2 {
        return Err(MotionError::ImuNoiseSteps {
            index: 0,
            why: "it is the only sample",
        });
    }
    match (1..us.len()).find(|&k| !(us[k] > us[k - 1])) {
        Some(index) => Err(MotionError::ImuNoiseSteps {
            index,
            why: "it is not later than the sample before it",
        }),
        None => Ok(()),
    }
}

/// Adds white noise and random-walk biases, in sample order. Each sample draws twelve
/// normals from one stream: gyro white, accelerometer white, gyro walk, accelerometer
/// walk (three each); the biases start at zero and step after each reading.
fn add_noise(readings: &mut [ImuReading], us: &[f64], span: f64, noise: &ImuNoise, seed: u64) {
    let mut normal = Normal::new(seed);
    let (mut bg, mut ba) = (Vector3::zeros(), Vector3::zeros());
    let step = |k: usize| (us[k.max(1)] - us[k.max(1) - 1]) * span;
    for (k, r) in readings.iter_mut().enumerate() {
        let dt = step(k);
        let white = 1.0 / dt.sqrt();
        r.gyro += bg + normal.vector() * (noise.gyro_density * white);
        r.accel += ba + normal.vector() * (noise.accel_density * white);
        let (wg, wa) = (normal.vector(), normal.vector());
        if k + 1 < us.len() {
            let walk = step(k + 1).sqrt();
            bg += wg * (noise.gyro_random_walk * walk);
            ba += wa * (noise.accel_random_walk * walk);
        }
    }
}

/// Standard normal numbers by the Box-Muller transform of ChaCha20's uniform stream:
/// both written down here, so a seed gives the same numbers whatever the versions of
/// the random crates (distribution crates may change their algorithms).
struct Normal {
    rng: ChaCha20Rng,
    spare: Option<f64>,
}

impl Normal {
    fn new(seed: u64) -> Self {
        Self {
            rng: ChaCha20Rng::seed_from_u64(seed),
            spare: None,
        }
    }

    /// Uniform in the open interval `(0, 1)`: 53 random bits, centred in their cell.
    fn uniform(&mut self) -> f64 {
        ((self.rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
    }

    fn sample(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let theta = std::f64::consts::TAU * self.uniform();
        self.spare = Some(r * theta.sin());
        r * theta.cos()
    }

    fn vector(&mut self) -> Vector3<f64> {
        Vector3::new(self.sample(), self.sample(), self.sample())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Pose;
    use crate::design::{ControlOptions, FitOptions, Parametrization, control_motion, fit};

    fn at_rest(pose: Pose) -> Motion {
        let options = ControlOptions {
            degree: 1,
            radius: Some(1.0),
            ..ControlOptions::default()
        };
        control_motion(&[pose, pose], &options).unwrap().motion
    }

    fn grid(count: usize) -> Vec<f64> {
        (0..count).map(|k| k as f64 / (count - 1) as f64).collect()
    }

    #[test]
    fn a_body_at_rest_reads_gravity_on_its_up_axis() {
        // z up
        let level = Pose::try_from_xyzw([0., 0., 0.3, 0.95], [1., -2., 5.]).unwrap();
        let r = simulate(&at_rest(level), &grid(5), 2.0, &ImuOptions::default()).unwrap();
        for x in &r {
            assert!((x.accel - Vector3::new(0., 0., 9.81)).amax() < 1e-12);
            assert!(x.gyro.amax() < 1e-12);
        }
        // rotated by 90 degrees about x: the body's y axis points up
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let tilted = Pose::try_from_xyzw([h, 0., 0., h], [0., 0., 0.]).unwrap();
        let r = simulate(&at_rest(tilted), &grid(3), 1.0, &ImuOptions::default()).unwrap();
        assert!(
            (r[1].accel - Vector3::new(0., 9.81, 0.)).amax() < 1e-12,
            "{}",
            r[1].accel
        );
        // other gravity
        let options = ImuOptions {
            gravity: Vector3::new(0., -9.8, 0.),
            ..ImuOptions::default()
        };
        let r = simulate(&at_rest(Pose::identity()), &grid(2), 1.0, &options).unwrap();
        assert!((r[0].accel - Vector3::new(0., 9.8, 0.)).amax() < 1e-12);
    }

    #[test]
    fn a_screw_reads_constant_rate_and_centripetal_force() {
        // rotation w tau about z, translation (r cos w tau, r sin w tau, v tau)
        let (w, radius, v) = (0.8, 1.5, 0.3);
        let taus: Vec<f64> = (0..=1500).map(|k| k as f64 * 0.005).collect();
        let poses: Vec<Pose> = taus
            .iter()
            .map(|&tau| {
                let half = 0.5 * w * tau;
                Pose::try_from_xyzw(
                    [0., 0., half.sin(), half.cos()],
                    [radius * (w * tau).cos(), radius * (w * tau).sin(), v * tau],
                )
                .unwrap()
            })
            .collect();
        let options = FitOptions {
            degree: 5,
            control_points: Some(40),
            params: Parametrization::Time,
            ..FitOptions::default()
        };
        let design = fit(
            &poses,
            Some(&crate::time::Timestamps::from_seconds(taus.clone()).unwrap()),
            &options,
        )
        .unwrap();
        let span = taus[1500];
        let us: Vec<f64> = (0..=700).map(|k| (0.5 + k as f64 * 0.01) / span).collect();
        let r = simulate(&design.motion, &us, span, &ImuOptions::default()).unwrap();
        // in the body frame: omega = (0, 0, w); R^T t'' = (-r w^2, 0, 0); -R^T g = (0, 0, 9.81)
        let expected = Vector3::new(-radius * w * w, 0., 9.81);
        for x in &r {
            assert!(
                (x.gyro - Vector3::new(0., 0., w)).amax() < 1e-6,
                "{}",
                x.gyro
            );
            assert!((x.accel - expected).amax() < 1e-4, "{}", x.accel);
        }
    }

    /// The sample standard deviation of each coordinate.
    fn std(values: impl Iterator<Item = Vector3<f64>> + Clone) -> Vector3<f64> {
        let n = values.clone().count() as f64;
        let mean = values.clone().fold(Vector3::zeros(), |s, v| s + v) / n;
        let var = values.fold(Vector3::zeros(), |s, v| {
            s + (v - mean).component_mul(&(v - mean))
        }) / (n - 1.0);
        var.map(f64::sqrt)
    }

    /// Each coordinate's standard deviation within 1 % of the expected `eg` (gyroscope)
    /// and `ea` (accelerometer).
    fn assert_stds(sg: Vector3<f64>, sa: Vector3<f64>, eg: f64, ea: f64) {
        for i in 0..3 {
            assert!(
                (sg[i] / eg - 1.0).abs() < 0.01,
                "gyro {i}: {} vs {eg}",
                sg[i]
            );
            assert!(
                (sa[i] / ea - 1.0).abs() < 0.01,
                "accel {i}: {} vs {ea}",
                sa[i]
            );
        }
    }

    /// `count` noisy readings of a sensor whose clean readings are all zero, over
    /// `span` seconds (the noise model alone: sampling is tested above).
    fn noise_alone(count: usize, span: f64, sigmas: [f64; 4], seed: u64) -> Vec<ImuReading> {
        let mut r = vec![ImuReading::default(); count];
        add_noise(
            &mut r,
            &grid(count),
            span,
            &ImuNoise::try_new(sigmas).unwrap(),
            seed,
        );
        r
    }

    #[test]
    fn white_noise_has_the_density_over_root_dt() {
        let (count, span) = (100_001, 500.0); // 200 Hz
        let dt = span / (count - 1) as f64;
        let r = noise_alone(count, span, [1.7e-4, 2.0e-3, 0.0, 0.0], 7);
        let (sg, sa) = (
            std(r.iter().map(|x| x.gyro)),
            std(r.iter().map(|x| x.accel)),
        );
        // the sample std of 10^5 normals is within 0.7 % of sigma (3 standard errors)
        assert_stds(sg, sa, 1.7e-4 / dt.sqrt(), 2.0e-3 / dt.sqrt());
        // zero mean
        let mean = r.iter().fold(Vector3::zeros(), |s, x| s + x.accel) / count as f64;
        assert!(mean.amax() < 4.0 * 2.0e-3 / dt.sqrt() / (count as f64).sqrt());
        // neighbours independent
        let lag: f64 = r.windows(2).map(|w| w[0].gyro.x * w[1].gyro.x).sum::<f64>()
            / ((count - 1) as f64 * sg[0] * sg[0]);
        assert!(lag.abs() < 0.015, "lag-1 correlation {lag}");
    }

    #[test]
    fn bias_steps_by_the_random_walk_times_root_dt() {
        let (count, span) = (100_001, 100.0);
        let dt = span / (count - 1) as f64;
        let r = noise_alone(count, span, [0.0, 0.0, 1.9e-5, 3.0e-3], 11);
        // no white noise: consecutive readings differ by the bias steps alone
        let (sg, sa) = (
            std(r.windows(2).map(|w| w[1].gyro - w[0].gyro)),
            std(r.windows(2).map(|w| w[1].accel - w[0].accel)),
        );
        assert_stds(sg, sa, 1.9e-5 * dt.sqrt(), 3.0e-3 * dt.sqrt());
        // the first reading has no bias yet
        assert_eq!(r[0].accel, Vector3::zeros());
        // a random walk: the bias after the run has spread sigma_b sqrt(span)
        // (one walk per coordinate: only its order of magnitude is checked)
        let end = r[count - 1].accel.amax() / (3.0e-3 * span.sqrt());
        assert!(end < 5.0 && end > 1e-3, "{end}");
    }

    #[test]
    fn one_seed_one_sequence() {
        let noise = ImuNoise::try_new([1e-3, 1e-2, 1e-4, 1e-3]).unwrap();
        let run = |seed| {
            let options = ImuOptions {
                noise: Some(noise),
                seed,
                ..ImuOptions::default()
            };
            simulate(&at_rest(Pose::identity()), &grid(2_000), 10.0, &options).unwrap()
        };
        let (a, b, c) = (run(3), run(3), run(4));
        assert_eq!(a, b);
        assert_ne!(a, c);
        // the stream itself is pinned: ChaCha20 seeded with 3, through Box-Muller
        let mut n = Normal::new(3);
        let first = n.sample();
        let dt = (1.0 / 1_999.0) * 10.0;
        assert_eq!(a[0].gyro.x, first * (1e-3 * (1.0 / f64::sqrt(dt))));
    }

    #[test]
    fn bad_options_are_errors() {
        let m = at_rest(Pose::identity());
        let noisy = ImuOptions {
            noise: Some(ImuNoise::try_new([1e-3, 1e-2, 1e-4, 1e-3]).unwrap()),
            ..ImuOptions::default()
        };
        assert!(matches!(
            simulate(&m, &[0.0, 0.5, 0.5], 1.0, &noisy),
            Err(MotionError::ImuNoiseSteps { index: 2, .. })
        ));
        assert!(matches!(
            simulate(&m, &[0.5], 1.0, &noisy),
            Err(MotionError::ImuNoiseSteps { index: 0, .. })
        ));
        // without noise, repeats are fine
        assert!(simulate(&m, &[0.0, 0.5, 0.5], 1.0, &ImuOptions::default()).is_ok());
        let nan_gravity = ImuOptions {
            gravity: Vector3::new(0., f64::NAN, 0.),
            ..ImuOptions::default()
        };
        assert!(matches!(
            simulate(&m, &[0.0], 1.0, &nan_gravity),
            Err(MotionError::InvalidGravity { .. })
        ));
        assert!(matches!(
            simulate(&m, &[0.0], 0.0, &ImuOptions::default()),
            Err(MotionError::InvalidTimeSpan { .. })
        ));
        assert!(matches!(
            simulate(&m, &[1.5], 1.0, &ImuOptions::default()),
            Err(MotionError::ParameterOutOfRange { .. })
        ));
        assert!(matches!(
            ImuNoise::try_new([0.0, 0.0, f64::INFINITY, 0.0]),
            Err(MotionError::InvalidImuNoise {
                name: "sigma_bg",
                ..
            })
        ));
    }
}
