//! The thresholds and limits of input checks, named once so that the checks and the
//! messages that report them agree.

/// Quaternions with a norm below this are rejected as zero.
pub const MIN_QUATERNION_NORM: f64 = 1e-9;

/// How far a 3x3 block read as a rotation may be from one: the largest entry of
/// `R^T R - I`, and `|det R - 1|`.
pub const ROTATION_TOLERANCE: f64 = 1e-5;

/// The highest degree the library evaluates (scratch space for basis functions lives on
/// the stack).
pub const MAX_DEGREE: usize = 15;

/// The largest sampling resolution: frame indices and counts stay well inside `usize`.
pub const MAX_RESOLUTION: usize = u32::MAX as usize;
