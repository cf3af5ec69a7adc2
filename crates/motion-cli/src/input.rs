//! Reading the pose file or a saved motion, and placing core errors at a file, line,
//! column or option.

use std::fs::File;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow};
use motion_core::MotionError;
use motion_io::{ReadOptions, SavedMotion, Trajectory, read_motion, read_path, read_poses_with};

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

/// Opens `file` for reading, `-` standard input; with the name messages use and the
/// path (`None` for standard input). `what` names what the file should be.
fn open(file: &Path, what: &str) -> anyhow::Result<(String, Option<PathBuf>, Box<dyn Read>)> {
    if file.as_os_str() == "-" {
        return Ok(("<stdin>".into(), None, Box::new(std::io::stdin().lock())));
    }
    let name = file.display().to_string();
    let meta = std::fs::metadata(file).with_context(|| format!("cannot read {name}"))?;
    if meta.is_dir() {
        anyhow::bail!("cannot read {name}: it is a directory; give {what}");
    }
    let reader = File::open(file).with_context(|| format!("cannot read {name}"))?;
    Ok((name, Some(file.to_path_buf()), Box::new(reader)))
}

impl Input {
    /// Reads `args.file` (or standard input for `-`) and warns about renormalised
    /// quaternions.
    pub fn read(args: &InputArgs) -> anyhow::Result<Self> {
        let options = ReadOptions::new()
            .format(args.format.input_format)
            .topic(args.topic.clone())
            .tf(args.tf.clone());
        let (name, path, trajectory) = if args.file.join("metadata.yaml").is_file() {
            // a ROS 2 bag directory
            let name = args.file.display().to_string();
            let trajectory =
                read_path(&args.file, &options).map_err(|e| anyhow!(locate(&e, &name, None)))?;
            (name, Some(args.file.clone()), trajectory)
        } else {
            let (name, path, reader) = open(
                &args.file,
                "a pose file, or a ROS 2 bag directory with its metadata.yaml",
            )?;
            let trajectory =
                read_poses_with(reader, &options).map_err(|e| anyhow!(locate(&e, &name, None)))?;
            (name, path, trajectory)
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
        for n in &trajectory.notes {
            note(&format!("{name}: {n}"));
        }
        Ok(Self {
            name,
            path,
            trajectory,
        })
    }

    /// A core error placed at this file's lines.
    pub fn error(&self, e: MotionError) -> anyhow::Error {
        self.source().error(e)
    }

    /// The input's path, if it is a file.
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// Where the motion written from this input came from.
    pub fn source(&self) -> Source<'_> {
        Source {
            name: &self.name,
            path: self.path(),
            trajectory: Some(&self.trajectory),
        }
    }
}

/// A saved motion (the JSON of `--format json`) read from a file.
pub struct MotionInput {
    /// The path as the user gave it, for messages.
    pub name: String,
    /// The file, `None` for standard input.
    pub path: Option<PathBuf>,
    /// What was read.
    pub saved: SavedMotion,
}

impl MotionInput {
    /// Reads the saved motion in `file` (or standard input for `-`).
    pub fn read(file: &Path) -> anyhow::Result<Self> {
        let what = "a motion written by --format json";
        let (name, path, reader) = open(file, what)?;
        let saved = read_motion(reader).map_err(|e| anyhow!(locate(&e, &name, None)))?;
        Ok(Self { name, path, saved })
    }

    /// Where the motion written from this input came from.
    pub fn source(&self) -> Source<'_> {
        Source {
            name: &self.name,
            path: self.path.as_deref(),
            trajectory: None,
        }
    }
}

/// What a written motion came from: the name errors use, the file never to overwrite,
/// and the poses' lines when there are poses.
#[derive(Clone, Copy)]
pub struct Source<'a> {
    /// The input's name, for messages.
    pub name: &'a str,
    /// The input file, `None` for standard input.
    pub path: Option<&'a Path>,
    /// The poses, to place errors about one pose at its line.
    pub trajectory: Option<&'a Trajectory>,
}

impl Source<'_> {
    /// A core error placed at this input.
    pub fn error(&self, e: MotionError) -> anyhow::Error {
        match e {
            // kept typed: a closed pipe must stay recognisable
            MotionError::Io(_) => anyhow::Error::new(e).context(self.name.to_string()),
            _ => anyhow!(locate(&e, self.name, self.trajectory)),
        }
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
        MotionError::NoArcLength { .. } => format!("--spacing arc: {e}"),
        MotionError::InvalidFieldOfView { .. } => format!("--fov: {e}"),
        MotionError::InsertKnot { .. } => format!("--insert: {e}"),
        MotionError::SmoothingDegree { .. }
        | MotionError::InvalidSmoothing { .. }
        | MotionError::SmoothingSingular { .. } => format!("--smooth: {e}"),
        MotionError::ToleranceWithSmoothing => format!("--tolerance with --smooth: {e}"),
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
