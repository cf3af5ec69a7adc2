//! A seeded smooth random walk of poses, shared by the benchmarks and examples (motion-io's too).

use motion_core::Pose;
use nalgebra::{UnitQuaternion, Vector3};

/// SplitMix64: a tiny, good-enough seeded generator (no dependency for benches).
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [-1, 1).
    pub fn signed(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// `count` poses of a body whose linear and angular velocities wander smoothly.
pub fn smooth_walk(count: usize, seed: u64) -> Vec<Pose> {
    let mut rng = Rng::new(seed);
    let (mut v, mut w) = (Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 0.0, 0.5));
    let (mut t, mut q) = (Vector3::zeros(), UnitQuaternion::identity());
    let dt = 1e-3;
    let mut poses = Vec::with_capacity(count);
    for _ in 0..count {
        poses.push(Pose::new(q, t));
        v += Vector3::new(rng.signed(), rng.signed(), rng.signed()) * 0.05 - v * 0.001;
        w += Vector3::new(rng.signed(), rng.signed(), rng.signed()) * 0.02 - w * 0.001;
        t += v * dt;
        q = UnitQuaternion::from_scaled_axis(w * dt) * q;
    }
    poses
}
