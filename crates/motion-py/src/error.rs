//! `rational_motion.MotionError` and where a core error is placed.

use motion_core::MotionError as CoreError;
use pyo3::PyErr;
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;

create_exception!(
    rational_motion,
    MotionError,
    PyValueError,
    "Bad input or options: the message says where (file:line:column, or the argument) and what to change."
);

/// A `MotionError` with `message`.
pub fn error(message: impl Into<String>) -> PyErr {
    MotionError::new_err(message.into())
}

/// A core error about an argument: `argument: message`.
pub fn at(argument: &str, e: impl std::fmt::Display) -> PyErr {
    error(format!("{argument}: {e}"))
}

/// A core error placed as the CLI places it (`locate` in motion-cli), with the
/// keyword argument in place of the option: `degree: ...` for `--degree: ...`.
pub fn core(e: CoreError) -> PyErr {
    let argument = match &e {
        CoreError::Knots(_) => Some("knots"),
        CoreError::Weights(_) => Some("weights"),
        CoreError::DegreeOutOfRange { .. } => Some("degree"),
        CoreError::ControlCountOutOfRange { .. } => Some("ctrl"),
        CoreError::InvalidRadius { .. } => Some("radius"),
        CoreError::InvalidResolution { .. } => Some("resolution"),
        CoreError::InvalidDuration { .. } => Some("duration"),
        CoreError::InsertKnot { .. } => Some("insert"),
        CoreError::SmoothingDegree { .. }
        | CoreError::InvalidSmoothing { .. }
        | CoreError::SmoothingSingular { .. } => Some("smooth"),
        CoreError::ToleranceWithSmoothing => Some("tolerance with smooth"),
        CoreError::MissingTimestamps => Some("params=\"time\""),
        _ => None,
    };
    match argument {
        Some(a) => at(a, e),
        None => error(e.to_string()),
    }
}

/// A core error about the file `name`, placed at its line and column where it has them.
pub fn in_file(e: CoreError, name: &str) -> PyErr {
    match e {
        CoreError::Parse {
            line,
            column,
            problem,
        } => error(format!("{name}:{line}:{column}: {problem}")),
        e => error(format!("{name}: {e}")),
    }
}
