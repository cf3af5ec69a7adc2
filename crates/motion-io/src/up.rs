//! Which world axis points up, and the change of axes into glTF's y-up frame.

use std::fmt;
use std::str::FromStr;

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use motion_core::Pose;

/// The world's up axis: `+z` (robotics, the default), `+y` (graphics) or `-y` (camera
/// frames such as KITTI's, whose `y` points down).
///
/// glTF is y-up, and a z-up importer (Blender) turns glTF's `(x, y, z)` into its own
/// `C (x, y, z) = (x, -z, y)`. [`gltf_from_world`](Self::gltf_from_world) is the
/// rotation `G` with `C G` the identity for `+z` (so Blender shows the motion's own
/// numbers), `C` for `+y` and `C G (x, y, z) = (x, z, -y)` for `-y` (each world up
/// becomes the importer's `+z`); a pose `M` is written as `G M G^T` (docs/math.md §13).
///
/// ```
/// use motion_io::UpAxis;
/// let up: UpAxis = "-y".parse().unwrap();
/// assert_eq!(up, UpAxis::MinusY);
/// assert_eq!(up.to_string(), "-y");
/// // the world's up axis becomes glTF's +y
/// let g = UpAxis::PlusZ.gltf_from_world();
/// assert_eq!(g * nalgebra::Vector3::z(), nalgebra::Vector3::y());
/// ```
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
pub enum UpAxis {
    /// `+z` up.
    #[default]
    #[serde(rename = "z")]
    PlusZ,
    /// `+y` up.
    #[serde(rename = "y")]
    PlusY,
    /// `-y` up.
    #[serde(rename = "-y")]
    MinusY,
}

impl UpAxis {
    /// All choices, in the order the command lines list them.
    pub const ALL: [UpAxis; 3] = [UpAxis::PlusZ, UpAxis::PlusY, UpAxis::MinusY];

    /// The name used on command lines: `z`, `y` or `-y`.
    pub fn name(self) -> &'static str {
        match self {
            UpAxis::PlusZ => "z",
            UpAxis::PlusY => "y",
            UpAxis::MinusY => "-y",
        }
    }

    /// The world's up vector.
    pub fn up(self) -> Vector3<f64> {
        match self {
            UpAxis::PlusZ => Vector3::z(),
            UpAxis::PlusY => Vector3::y(),
            UpAxis::MinusY => -Vector3::y(),
        }
    }

    /// The rotation `G` taking world coordinates to glTF's: `G (x, y, z)` is
    /// `(x, z, -y)` for `+z`, `(x, y, z)` for `+y` and `(x, -y, -z)` for `-y`.
    pub fn gltf_from_world(self) -> Matrix3<f64> {
        match self {
            #[rustfmt::skip]
            UpAxis::PlusZ => Matrix3::new(
                1.0, 0.0, 0.0,
                0.0, 0.0, 1.0,
                0.0, -1.0, 0.0,
            ),
            UpAxis::PlusY => Matrix3::identity(),
            UpAxis::MinusY => Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)),
        }
    }

    /// `G` as a unit quaternion: a quarter turn about `x` for `+z` (by `-90` degrees),
    /// none for `+y`, a half turn about `x` for `-y`.
    pub fn gltf_rotation(self) -> UnitQuaternion<f64> {
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let q = match self {
            UpAxis::PlusZ => nalgebra::Quaternion::new(h, -h, 0.0, 0.0),
            UpAxis::PlusY => nalgebra::Quaternion::identity(),
            UpAxis::MinusY => nalgebra::Quaternion::new(0.0, 1.0, 0.0, 0.0),
        };
        UnitQuaternion::new_unchecked(q)
    }

    /// The pose in glTF's axes, `G M G^T`: the rotation `g q g*` (sign kept) and the
    /// translation `G t`.
    pub fn pose_to_gltf(self, pose: &Pose) -> Pose {
        let g = self.gltf_rotation();
        Pose::new(
            UnitQuaternion::new_unchecked(
                g.into_inner() * pose.rotation().into_inner() * g.conjugate().into_inner(),
            ),
            self.gltf_from_world() * pose.translation(),
        )
    }
}

impl fmt::Display for UpAxis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for UpAxis {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "z" | "+z" => Ok(UpAxis::PlusZ),
            "y" | "+y" => Ok(UpAxis::PlusY),
            "-y" => Ok(UpAxis::MinusY),
            _ => Err(format!("unknown up axis `{s}`: choose z, y or -y")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Blender's import: glTF `(x, y, z)` becomes `(x, -z, y)`.
    fn blender() -> Matrix3<f64> {
        Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0)
    }

    #[test]
    fn each_up_axis_becomes_the_importers_z() {
        for up in UpAxis::ALL {
            let g = up.gltf_from_world();
            assert!((g.transpose() * g - Matrix3::identity()).amax() < 1e-15);
            assert!((g.determinant() - 1.0).abs() < 1e-15, "{up}: a rotation");
            // glTF's up is +y; Blender's is +z
            assert!((g * up.up() - Vector3::y()).norm() < 1e-15, "{up}");
            assert!((blender() * g * up.up() - Vector3::z()).norm() < 1e-15);
            // the quaternion is the same rotation
            assert!((up.gltf_rotation().to_rotation_matrix().into_inner() - g).amax() < 1e-15);
        }
        // z-up: Blender shows the motion's own numbers
        assert!((blender() * UpAxis::PlusZ.gltf_from_world() - Matrix3::identity()).amax() < 1e-15);
    }

    #[test]
    fn poses_convert_by_conjugation() {
        let pose = Pose::try_from_xyzw([0.3, -0.2, 0.5, 0.8], [1.0, 2.0, 3.0]).unwrap();
        for up in UpAxis::ALL {
            let g = up.gltf_from_world();
            let mut expected = pose.to_matrix();
            let r = g * expected.fixed_view::<3, 3>(0, 0) * g.transpose();
            let t = g * pose.translation();
            expected.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
            expected.fixed_view_mut::<3, 1>(0, 3).copy_from(&t);
            let got = up.pose_to_gltf(&pose).to_matrix();
            assert!((got - expected).amax() < 1e-14, "{up}");
        }
    }

    #[test]
    fn names_round_trip() {
        for up in UpAxis::ALL {
            assert_eq!(up.name().parse::<UpAxis>(), Ok(up));
        }
        assert_eq!("+z".parse::<UpAxis>(), Ok(UpAxis::PlusZ));
        assert!(
            "x".parse::<UpAxis>()
                .unwrap_err()
                .contains("choose z, y or -y")
        );
    }
}
