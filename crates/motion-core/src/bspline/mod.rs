//! B-splines in R^8: basis functions, knot vectors, curves and the global fits.

mod banded;
pub mod basis;
mod curve;
mod cyclic;
mod knots;
mod penalty;
mod periodic;
mod pieces;
mod refine;
mod smooth;
mod solve;

pub use curve::BSplineCurve;
pub use curve::check_weights;
pub(crate) use knots::SpanFinder;
pub use knots::{Closure, KnotVector};
pub use periodic::{interpolate_closed, least_squares_closed};
pub(crate) use pieces::{BasisPieces, Pieces};
pub(crate) use smooth::check_smoothing;
pub use smooth::{AUTO_LOG10_RANGE, Smoothed, Smoothing, SmoothingScore, smooth, smooth_closed};
pub(crate) use solve::check_params;
pub use solve::{Ends, interpolate, least_squares};
