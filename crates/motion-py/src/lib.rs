//! Python bindings of rational-motion: the `rational_motion` module.
//!
//! The API mirrors `motion-cli`: [`read_poses`](poses::read_poses), `fit`, `bspline`,
//! [`evaluate`](eval::evaluate) (the CLI's `eval`) and a `Motion` that samples 4x4 matrices, velocities, accelerations and IMU
//! readings, with the options spelled as the command line spells them (keyword
//! arguments) and resolved by the same step (`motion_args`), so the numbers are the
//! CLI's. Arrays come in and go out as numpy arrays; the GIL is released while core
//! fits and samples. Errors are `rational_motion.MotionError`, a `ValueError`, with
//! the CLI's messages prefixed by the argument they are about.
//!
//! Built by maturin (`pip install ./crates/motion-py`); the pytest suite lives in
//! `crates/motion-py/tests/`.

mod array;
mod design;
mod error;
mod eval;
mod motion;
mod poses;

use pyo3::prelude::*;

/// The native half of the `rational_motion` package (re-exported by its `__init__`).
#[pymodule]
fn _rational_motion(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("MotionError", py.get_type::<error::MotionError>())?;
    m.add("DEFAULT_RESOLUTION", motion_core::DEFAULT_RESOLUTION)?;
    m.add("DEFAULT_DEGREE", motion_core::design::DEFAULT_DEGREE)?;
    m.add_class::<poses::Trajectory>()?;
    m.add_class::<motion::Motion>()?;
    m.add_function(wrap_pyfunction!(poses::read_poses, m)?)?;
    m.add_function(wrap_pyfunction!(poses::write_poses, m)?)?;
    m.add_function(wrap_pyfunction!(design::fit, m)?)?;
    m.add_function(wrap_pyfunction!(design::bspline, m)?)?;
    m.add_function(wrap_pyfunction!(eval::evaluate, m)?)?;
    Ok(())
}
