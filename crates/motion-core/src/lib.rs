//! Rational B-spline rigid-body motions.
//!
//! Poses (a rotation and a translation each) become points of R^8 in an image space:
//! dual quaternions ([`space::DualQuatSpace`]) or their polar decomposition into
//! double quaternions ([`space::PolarSpace`]). B-spline machinery runs there
//! ([`bspline`]): the poses as control points, exact interpolation, or least-squares
//! approximation with fewer control points ([`design`]). The curve maps back to
//! SE(3) by one rational map ([`Motion`]), sampled to 4x4 matrices. Timestamps, kept
//! exactly as files write them, are in [`time`]; the file formats themselves (pose
//! files in, motions out) are the `motion-io` crate's.
//!
//! The math is written down in the repository's `docs/math.md`. Conventions: quaternions are
//! stored `(x, y, z, w)`, scalar last; a pose maps a body point `p` to `q p q* + t`;
//! matrices are written row-major, translation in the last column.
//!
//! ```
//! use motion_core::{Pose, design::{fit, FitOptions}};
//! // a quarter turn about z while moving to x = 2
//! let poses = [
//!     Pose::try_from_xyzw([0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0]).unwrap(),
//!     Pose::try_from_xyzw([0.0, 0.0, 0.38, 0.92], [1.0, 0.0, 0.0]).unwrap(),
//!     Pose::try_from_xyzw([0.0, 0.0, 0.71, 0.71], [2.0, 1.0, 0.0]).unwrap(),
//! ];
//! let options = FitOptions { degree: 2, ..FitOptions::default() };
//! let design = fit(&poses, None, &options).unwrap();
//! let frames = design.motion.sample(100).unwrap();
//! assert_eq!(frames.len(), 101);
//! assert!((frames[100][(0, 3)] - 2.0).abs() < 1e-12); // ends on the last pose
//! ```

pub mod arc;
pub mod bspline;
pub mod design;
mod error;
pub mod eval;
mod format;
pub mod gaps;
pub mod imu;
mod limits;
mod motion;
mod parametrization;
mod pose;
pub mod space;
pub mod time;

/// nalgebra, whose types the API uses (matrices, quaternions), at the version it uses.
pub use nalgebra;

pub use error::{
    BagProblem, InsertProblem, KnotProblem, MotionError, MotionFileProblem, ParseProblem,
    PoseProblem, Result, TfProblem, WeightProblem,
};
pub use format::InputFormat;
pub use limits::{MAX_RESOLUTION, MIN_QUATERNION_NORM, ROTATION_TOLERANCE};
pub use motion::{
    Acceleration, DEFAULT_RESOLUTION, DerivativeOrder, Frame, Motion, Sampler, Velocity,
    check_resolution,
};
pub use pose::Pose;
pub use space::{ImageSpace, Method, Point8};
