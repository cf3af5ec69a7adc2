//! Reading the pose file, and placing core errors at a file, line, column or option.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow};
use motion_core::MotionError;
use motion_core::io::{Trajectory, read_poses};

use crate::cli::InputArgs;

/// The poses of a file, with the name errors use.
pub struct Input {
    /// The path as the user gave it, for messages.
    pub name: String,
    /// The file, `None` for standard input.
    pub path: Option<PathBuf>,
    /// What was read.
    pub trajectory: Trajectory,
}

impl Input {
    /// Reads `args.file` (or standard input for `-`) and warns about renormalised
    /// quaternions.
    pub fn read(args: &InputArgs) -> anyhow::Result<Self> {
        let is_stdin = args.file.as_os_str() == "-";
        let name = if is_stdin {
            "<stdin>".to_string()
        } else {
            args.file.display().to_string()
        };
        let located = |e: MotionError| anyhow!(locate(&e, &name, None));
        let trajectory = if is_stdin {
            read_poses(std::io::stdin().lock(), args.input_format).map_err(located)?
        } else {
            let path = &args.file;
            let meta = std::fs::metadata(path).with_context(|| format!("cannot read {name}"))?;
            if meta.is_dir() {
                anyhow::bail!("cannot read {name}: it is a directory; give a pose file");
            }
            let file = File::open(path).with_context(|| format!("cannot read {name}"))?;
            read_poses(file, args.input_format).map_err(located)?
        };
        if let Some(r) = trajectory.renormalised {
            let line = trajectory
                .line_of(r.worst_pose)
                .map(|l| format!(" (line {l})"))
                .unwrap_or_default();
            warn(&format!(
                "{name}: {} quaternion{} not of unit norm and normalised; furthest from 1: {}{line}",
                r.count,
                if r.count == 1 { " was" } else { "s were" },
                r.worst_norm
            ));
        }
        Ok(Self {
            name,
            path: (!is_stdin).then(|| args.file.clone()),
            trajectory,
        })
    }

    /// A core error placed at this file's lines.
    pub fn error(&self, e: MotionError) -> anyhow::Error {
        match e {
            // kept typed: a closed pipe must stay recognisable
            MotionError::Io(_) => anyhow::Error::new(e).context(self.name.clone()),
            _ => anyhow!(locate(&e, &self.name, Some(&self.trajectory))),
        }
    }

    /// The input's path, if it is a file.
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }
}

/// Prefixes a core error with where to look: `file:line:column`, `file:line` for errors
/// about one pose, the option for errors about an option's value.
pub fn locate(e: &MotionError, name: &str, trajectory: Option<&Trajectory>) -> String {
    let at_pose = |index: usize| match trajectory.and_then(|t| t.line_of(index)) {
        Some(line) => format!("{name}:{line}: {e}"),
        None => format!("{name}: {e}"),
    };
    match e {
        MotionError::Parse {
            line,
            column,
            problem,
        } => format!("{name}:{line}:{column}: {problem}"),
        MotionError::InvalidPose { index, .. } => at_pose(*index),
        MotionError::TimestampsNotIncreasing { index, .. } => at_pose(*index),
        MotionError::CoincidentPoses { second, .. } => at_pose(*second),
        MotionError::RepeatedTimestamp { first, second, .. } => {
            match trajectory.and_then(|t| Some((t.line_of(*first)?, t.line_of(*second)?))) {
                Some((a, b)) => format!("{name}:{b}: {e} (lines {a} and {b})"),
                None => format!("{name}: {e}"),
            }
        }
        MotionError::Knots(_) => format!("--knots: {e}"),
        MotionError::Weights(_) => format!("--weights: {e}"),
        MotionError::DegreeOutOfRange { .. } => format!("--degree: {e}"),
        MotionError::ControlCountOutOfRange { .. } => format!("--ctrl: {e}"),
        MotionError::InvalidRadius { .. } => format!("--radius: {e}"),
        MotionError::InvalidResolution { .. } => format!("--resolution: {e}"),
        MotionError::InvalidDuration { .. } => format!("--duration: {e}"),
        MotionError::MissingTimestamps => format!("--params time: {name}: {e}"),
        _ => format!("{name}: {e}"),
    }
}

/// A warning on standard error; never changes the exit status.
pub fn warn(message: &str) {
    let _ = writeln!(std::io::stderr(), "warning: {message}");
}

/// A note on standard error.
pub fn note(message: &str) {
    let _ = writeln!(std::io::stderr(), "note: {message}");
}
