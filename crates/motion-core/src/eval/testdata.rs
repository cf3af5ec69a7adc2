//! Test helpers: a seeded random source, a Nelder-Mead minimiser, and the trajectory
//! whose evo numbers `evo_reference.rs` holds.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::Pose;

/// SplitMix64: a small seeded generator, so that tests draw the same numbers everywhere.
#[derive(Debug, Clone)]
pub(crate) struct SplitMix(pub u64);

impl SplitMix {
    pub(crate) fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub(crate) fn uniform(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Each component uniform in `[-half, half)`.
    pub(crate) fn vector(&mut self, half: f64) -> Vector3<f64> {
        Vector3::new(
            half * (2.0 * self.uniform() - 1.0),
            half * (2.0 * self.uniform() - 1.0),
            half * (2.0 * self.uniform() - 1.0),
        )
    }

    /// A standard normal (Box-Muller).
    pub(crate) fn normal(&mut self) -> f64 {
        let u = 1.0 - self.uniform();
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// The minimum of `f` by Nelder-Mead from `start`, restarted from the best point until a
/// restart no longer improves it by more than `tol`.
pub(crate) fn nelder_mead(f: &dyn Fn(&[f64]) -> f64, start: &[f64], tol: f64) -> Vec<f64> {
    let n = start.len();
    let mut best = start.to_vec();
    let mut best_value = f(&best);
    let mut step = 1.0;
    for _ in 0..50 {
        let mut simplex: Vec<Vec<f64>> = vec![best.clone()];
        for i in 0..n {
            let mut p = best.clone();
            p[i] += step;
            simplex.push(p);
        }
        let mut values: Vec<f64> = simplex.iter().map(|p| f(p)).collect();
        for _ in 0..20_000 {
            let mut order: Vec<usize> = (0..=n).collect();
            order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
            simplex = order.iter().map(|&i| simplex[i].clone()).collect();
            values = order.iter().map(|&i| values[i]).collect();
            if values[n] - values[0] <= tol * (1.0 + values[0].abs()) {
                break;
            }
            let centroid: Vec<f64> = (0..n)
                .map(|k| simplex[..n].iter().map(|p| p[k]).sum::<f64>() / n as f64)
                .collect();
            let towards = |c: f64| -> Vec<f64> {
                (0..n)
                    .map(|k| centroid[k] + c * (simplex[n][k] - centroid[k]))
                    .collect()
            };
            let reflected = towards(-1.0);
            let fr = f(&reflected);
            if fr < values[0] {
                let expanded = towards(-2.0);
                let fe = f(&expanded);
                (simplex[n], values[n]) = if fe < fr {
                    (expanded, fe)
                } else {
                    (reflected, fr)
                };
            } else if fr < values[n - 1] {
                (simplex[n], values[n]) = (reflected, fr);
            } else {
                let contracted = if fr < values[n] {
                    towards(-0.5)
                } else {
                    towards(0.5)
                };
                let fc = f(&contracted);
                if fc < values[n].min(fr) {
                    (simplex[n], values[n]) = (contracted, fc);
                } else {
                    for i in 1..=n {
                        let p: Vec<f64> = (0..n)
                            .map(|k| simplex[0][k] + 0.5 * (simplex[i][k] - simplex[0][k]))
                            .collect();
                        values[i] = f(&p);
                        simplex[i] = p;
                    }
                }
            }
        }
        let i = (0..=n)
            .min_by(|&a, &b| values[a].total_cmp(&values[b]))
            .unwrap_or(0);
        let improved = best_value - values[i];
        if values[i] < best_value {
            best = simplex[i].clone();
            best_value = values[i];
        }
        if improved <= tol * (1.0 + best_value.abs()) && step < 1e-3 {
            break;
        }
        step *= 0.1;
    }
    best
}

/// The pose with rotation vector `rv` and translation `t`, as an isometry.
fn iso(rv: [f64; 3], t: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(t[0], t[1], t[2]),
        UnitQuaternion::from_scaled_axis(Vector3::from(rv)),
    )
}

/// The trajectory of the evo comparison: 40 ground-truth poses on a wavy path turning
/// about z, and an estimate that is the ground truth with a small per-pose error, its
/// positions scaled by 1.3, seen from another frame. The Python script that printed
/// evo's numbers builds the same poses (rotation vectors through scipy's `from_rotvec`):
///
/// ```text
/// g_k = [rotvec(0.1 sin 0.5k, 0.2 cos 0.3k, 0.15k) | (3 cos 0.2k + 0.4k, 2 sin 0.3k, 0.005 k^2)]
/// d_k = [rotvec(0.02 sin(1.7k+0.3), 0.015 cos 2.3k, 0.01 sin(0.9k+1))
///        | (0.05 sin 1.3k, 0.04 cos(1.9k+0.2), 0.03 sin 2.9k)]
/// e_k = S (g_k d_k, translation scaled by 1.3),  S = [rotvec(0.3, -0.2, 0.5) | (1, -2, 0.5)]
/// ```
pub(crate) fn evo_trajectory(n: usize) -> (Vec<Pose>, Vec<Pose>) {
    let frame = iso([0.3, -0.2, 0.5], [1.0, -2.0, 0.5]);
    let (mut gt, mut est) = (Vec::new(), Vec::new());
    for k in 0..n {
        let k = k as f64;
        let g = iso(
            [0.1 * (0.5 * k).sin(), 0.2 * (0.3 * k).cos(), 0.15 * k],
            [
                3.0 * (0.2 * k).cos() + 0.4 * k,
                2.0 * (0.3 * k).sin(),
                0.05 * k * k / 10.0,
            ],
        );
        let d = iso(
            [
                0.02 * (1.7 * k + 0.3).sin(),
                0.015 * (2.3 * k).cos(),
                0.01 * (0.9 * k + 1.0).sin(),
            ],
            [
                0.05 * (1.3 * k).sin(),
                0.04 * (1.9 * k + 0.2).cos(),
                0.03 * (2.9 * k).sin(),
            ],
        );
        let mut e = g * d;
        e.translation.vector *= 1.3;
        let e = frame * e;
        gt.push(Pose::new(g.rotation, g.translation.vector));
        est.push(Pose::new(e.rotation, e.translation.vector));
    }
    (gt, est)
}
