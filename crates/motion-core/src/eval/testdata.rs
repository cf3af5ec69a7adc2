//! Test helpers: a seeded random source and a Nelder-Mead minimiser.

use nalgebra::Vector3;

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
