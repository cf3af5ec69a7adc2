use rayon::prelude::*;

use crate::{Motion, MotionError, Pose};

/// The error of a fit at one data pose.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Residual {
    /// `|t(ubar_k) - t_k|`, in the input's length unit.
    pub translation: f64,
    /// The angle between `R(ubar_k)` and the pose's rotation, in degrees.
    pub rotation_deg: f64,
}

/// Limits on residuals: a length and, optionally, an angle in degrees.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Tolerance {
    /// Largest translation error allowed.
    pub translation: f64,
    /// Largest rotation error allowed, in degrees (unlimited when `None`).
    pub rotation_deg: Option<f64>,
}

/// The maxima and RMS of a fit's residuals: a row of a residual table.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ResidualSummary {
    /// Largest translation error.
    pub max_translation: f64,
    /// Root mean square translation error.
    pub rms_translation: f64,
    /// Largest rotation error in degrees.
    pub max_rotation_deg: f64,
    /// Root mean square rotation error in degrees.
    pub rms_rotation_deg: f64,
}

/// Per-pose residuals of a fit, with their maxima and RMS.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Residuals {
    /// One per data pose.
    pub per_pose: Vec<Residual>,
}

impl Residuals {
    /// The residuals of `motion` at `params` against `poses`.
    ///
    /// # Errors
    /// [`MotionError::ParameterOutOfRange`] for a parameter outside `[0, 1]`,
    /// [`MotionError::VanishingRealPart`] where the motion has no rotation.
    pub fn compute(motion: &Motion, poses: &[Pose], params: &[f64]) -> Result<Self, MotionError> {
        let per_pose = poses
            .par_iter()
            .zip(params)
            .with_min_len(4096)
            .map(|(pose, &u)| {
                let fitted = motion.pose_at(u)?;
                Ok(Residual {
                    translation: (fitted.translation() - pose.translation()).norm(),
                    rotation_deg: fitted.angle_to(pose).to_degrees(),
                })
            })
            .collect::<Result<Vec<_>, MotionError>>()?;
        Ok(Self { per_pose })
    }

    /// Largest translation error.
    pub fn max_translation(&self) -> f64 {
        self.per_pose
            .iter()
            .map(|r| r.translation)
            .fold(0.0, f64::max)
    }

    /// Largest rotation error in degrees.
    pub fn max_rotation_deg(&self) -> f64 {
        self.per_pose
            .iter()
            .map(|r| r.rotation_deg)
            .fold(0.0, f64::max)
    }

    /// Root mean square translation error.
    pub fn rms_translation(&self) -> f64 {
        rms(
            self.per_pose.iter().map(|r| r.translation),
            self.per_pose.len(),
        )
    }

    /// Root mean square rotation error in degrees.
    pub fn rms_rotation_deg(&self) -> f64 {
        rms(
            self.per_pose.iter().map(|r| r.rotation_deg),
            self.per_pose.len(),
        )
    }

    /// The four figures at once, for a display that shows them on every frame.
    ///
    /// ```
    /// use motion_core::design::{Residual, Residuals};
    ///
    /// let r = Residuals {
    ///     per_pose: vec![
    ///         Residual { translation: 3.0, rotation_deg: 1.0 },
    ///         Residual { translation: 4.0, rotation_deg: 0.0 },
    ///     ],
    /// };
    /// let s = r.summary();
    /// assert_eq!(s.max_translation, 4.0);
    /// assert!((s.rms_translation - 12.5f64.sqrt()).abs() < 1e-15);
    /// assert_eq!(s.max_rotation_deg, 1.0);
    /// assert!((s.rms_rotation_deg - 0.5f64.sqrt()).abs() < 1e-15);
    /// ```
    pub fn summary(&self) -> ResidualSummary {
        ResidualSummary {
            max_translation: self.max_translation(),
            rms_translation: self.rms_translation(),
            max_rotation_deg: self.max_rotation_deg(),
            rms_rotation_deg: self.rms_rotation_deg(),
        }
    }

    /// Whether every residual stays within `tolerance`.
    pub fn within(&self, tolerance: Tolerance) -> bool {
        self.max_translation() <= tolerance.translation
            && tolerance
                .rotation_deg
                .is_none_or(|deg| self.max_rotation_deg() <= deg)
    }
}

fn rms(values: impl Iterator<Item = f64>, count: usize) -> f64 {
    if count == 0 {
        0.0
    } else {
        (values.map(|v| v * v).sum::<f64>() / count as f64).sqrt()
    }
}
