//! Pose edits as values: the pose a move, a turn or typed Euler angles make of a
//! pose. The interface computes them and pushes [`Action::MovePose`](super::Action);
//! nothing here changes the app.

use glam::{DQuat, EulerRot};
use motion_core::Pose;

/// `pose` moved by `delta` in world coordinates; `None` if that is not a pose (a
/// non-finite value).
pub fn translated(pose: &Pose, delta: [f64; 3]) -> Option<Pose> {
    let t = pose.translation();
    let moved = [t[0] + delta[0], t[1] + delta[1], t[2] + delta[2]];
    Pose::try_from_xyzw(pose.rotation_xyzw(), moved).ok()
}

/// `pose` turned by `angle` radians about world axis `axis` (0, 1, 2) through its
/// origin.
pub fn rotated(pose: &Pose, axis: usize, angle: f64) -> Option<Pose> {
    let mut dir = glam::DVec3::ZERO;
    dir[axis.min(2)] = 1.0;
    let q = DQuat::from_axis_angle(dir, angle) * quaternion(pose);
    with_rotation(pose, q)
}

/// `pose` with the rotation of roll, pitch and yaw in degrees
/// (`R = Rz(yaw) Ry(pitch) Rx(roll)`).
pub fn with_euler(pose: &Pose, degrees: [f64; 3]) -> Option<Pose> {
    let [roll, pitch, yaw] = degrees.map(f64::to_radians);
    with_rotation(pose, DQuat::from_euler(EulerRot::ZYX, yaw, pitch, roll))
}

/// Roll, pitch and yaw of `pose` in degrees (`R = Rz(yaw) Ry(pitch) Rx(roll)`).
pub fn euler_degrees(pose: &Pose) -> [f64; 3] {
    let (yaw, pitch, roll) = quaternion(pose).to_euler(EulerRot::ZYX);
    // `+ 0.0` turns -0 into 0, which the fields would show as "-0.0"
    [roll, pitch, yaw].map(|a| a.to_degrees() + 0.0)
}

fn quaternion(pose: &Pose) -> DQuat {
    let [x, y, z, w] = pose.rotation_xyzw();
    DQuat::from_xyzw(x, y, z, w)
}

fn with_rotation(pose: &Pose, q: DQuat) -> Option<Pose> {
    // keep the quaternion's sign, so alignment sees what the file had
    let q = if q.dot(quaternion(pose)) < 0.0 { -q } else { q };
    let t = pose.translation();
    Pose::try_from_xyzw([q.x, q.y, q.z, q.w], [t[0], t[1], t[2]]).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_angles_round_trip_and_turns_keep_the_origin() {
        let pose = Pose::try_from_xyzw([0., 0., 0., 1.], [1., 2., 3.]).unwrap();
        let e = [10.0, -20.0, 30.0];
        let turned = with_euler(&pose, e).unwrap();
        for (a, b) in euler_degrees(&turned).iter().zip(e) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        assert_eq!(turned.translation(), pose.translation());
        let quarter = rotated(&pose, 2, std::f64::consts::FRAC_PI_2).unwrap();
        assert!((euler_degrees(&quarter)[2] - 90.0).abs() < 1e-9);
        let moved = translated(&pose, [1.0, 0.0, -3.0]).unwrap();
        assert_eq!(moved.translation()[0], 2.0);
        assert_eq!(moved.translation()[2], 0.0);
        assert!(translated(&pose, [f64::NAN, 0.0, 0.0]).is_none());
    }
}
