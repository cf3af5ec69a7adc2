//! The residual table of `fit --report`, on standard error.

use std::io::Write;

use motion_core::design::{Design, Residuals};

use crate::input::Input;

/// Poses listed one by one up to this many; beyond it, the worst ones.
const FULL_TABLE: usize = 200;
const WORST: usize = 20;

/// Prints the per-pose residuals and their summary.
pub fn residuals(design: &Design, r: &Residuals, input: &Input) {
    let params = design.params.as_deref().unwrap_or_default();
    let mut text = format!(
        "residuals of the {} ({}, degree {}, {} control points, {} poses):\n{:>8} {:>8} {:>12} {:>12} {:>14}\n",
        design.mode,
        design.motion.method(),
        design.motion.degree(),
        design.motion.curve().knots().loop_count(),
        r.per_pose.len(),
        "pose",
        "line",
        "u",
        "translation",
        "rotation_deg"
    );
    let mut rows: Vec<usize> = (0..r.per_pose.len()).collect();
    if rows.len() > FULL_TABLE {
        rows.sort_by(|&a, &b| {
            r.per_pose[b]
                .translation
                .total_cmp(&r.per_pose[a].translation)
        });
        rows.truncate(WORST);
        rows.sort_unstable();
        text.push_str(&format!(
            "  (the {WORST} largest translation errors of {})\n",
            r.per_pose.len()
        ));
    }
    for k in rows {
        let line = input
            .trajectory
            .line_of(k)
            .map_or("-".to_string(), |l| l.to_string());
        let p = &r.per_pose[k];
        text.push_str(&format!(
            "{k:>8} {line:>8} {:>12.6} {:>12.6e} {:>14.6}\n",
            params.get(k).copied().unwrap_or(f64::NAN),
            p.translation,
            p.rotation_deg
        ));
    }
    text.push_str(&format!(
        "max translation {:.6e}, RMS {:.6e}; max rotation {:.6} deg, RMS {:.6} deg\n",
        r.max_translation(),
        r.rms_translation(),
        r.max_rotation_deg(),
        r.rms_rotation_deg()
    ));
    let _ = std::io::stderr().write_all(text.as_bytes());
}
