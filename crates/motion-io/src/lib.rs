//! The file formats of rational-motion: pose files in ([`read_poses`],
//! [`parse_poses`]), motions out ([`write_motion`], and glTF scenes of several motions:
//! [`write_gltf`]) and back in from their JSON ([`read_motion`], [`parse_motion`]),
//! poses out again ([`write_poses`]), sample times ([`SampleTimes`], [`read_times`]),
//! IMU readings as CSV ([`write_imu`]) and up axes ([`UpAxis`]). The math is
//! motion-core's; the time types are [`motion_core::time`]'s, re-exported here.
//!
//! Inputs, detected from the first line unless forced:
//! - `seed`: `N` rotation rows `x y z w`, then `N` translation rows `x y z 0`;
//! - `tum`: `timestamp tx ty tz qx qy qz qw` per line, times in seconds;
//! - `euroc`: `timestamp,px,py,pz,qw,qx,qy,qz[,...]` per line (quaternion scalar first,
//!   further columns ignored), times in integer nanoseconds, a `#timestamp,...` header;
//! - `kitti`: 12 numbers per line, a row-major 3x4 matrix `[R | t]`;
//! - `json`: `{"poses": [{"rotation": [x,y,z,w], "translation": [x,y,z]}, ...]}`, each
//!   pose with an optional `"time"`;
//! - `mcap`: an MCAP file (ROS 2's bag format), detected by its magic bytes, of
//!   `geometry_msgs` poses on one topic, their `header.stamp` exact nanoseconds
//!   ([`bag`], docs/math.md §15);
//! - `rosbag2`: a rosbag2 `.db3` (SQLite) bag, detected by SQLite's magic, or a ROS 2
//!   bag directory of them (read by path: [`read_path`]), messages as in MCAP;
//! - `rosbag1`: a ROS 1 bag (`#ROSBAG V2.0`), chunks uncompressed, bz2 or lz4, ROS 1's
//!   `geometry_msgs/PoseStamped` and the others, stamps exact nanoseconds.
//!
//! Text formats separate numbers by whitespace or commas and allow `#` comments and
//! blank lines.
//!
//! A TUM file in, its fit out as TUM again, sampled at 5 instants of the same times:
//!
//! ```
//! use motion_core::design::{fit, FitOptions};
//! use motion_io::{parse_poses, write_motion, Export, InputFormat, OutputFormat};
//! let text = "10.0 0 0 0 0 0 0 1\n10.5 1 0 0 0 0 0.38 0.92\n11.0 2 1 0 0 0 0.71 0.71\n";
//! let poses = parse_poses(text.as_bytes(), None).unwrap();
//! assert_eq!(poses.format, InputFormat::Tum);
//! let options = FitOptions { degree: 2, ..FitOptions::default() };
//! let design = fit(&poses.poses, poses.timestamps.as_ref(), &options).unwrap();
//! let export = Export {
//!     design: &design,
//!     resolution: 4,
//!     velocities: false,
//!     time_span: poses.time_span(),
//!     data_times: poses.timestamps.as_ref(),
//!     residuals: None,
//!     gltf: Default::default(),
//! };
//! let mut out = Vec::new();
//! write_motion(OutputFormat::Tum, &export, &mut out).unwrap();
//! let out = String::from_utf8(out).unwrap();
//! let last: Vec<f64> = out.lines().last().unwrap().split(' ').map(|v| v.parse().unwrap()).collect();
//! assert_eq!(last[..4], [11.0, 2.0, 1.0, 0.0]); // the last pose, at its own time
//! assert_eq!(out.lines().filter(|l| !l.starts_with('#')).count(), 5);
//! ```

pub mod bag;
mod decimal;
mod gltf;
mod imu_csv;
mod instants;
mod json;
mod parse;
mod saved;
mod up;
mod usd;
mod write;

pub use bag::{
    McapOptions, TfChain, TfLink, Topic, db3_topics, mcap_tf_links, mcap_topics, path_bag,
    path_tf_links, path_topics, read_db3, read_mcap, read_mcap_with, read_path, read_ros1,
    ros1_topics, write_mcap,
};
pub use gltf::{
    AXIS_COLOURS, AnimatedBody, AnimationKeys, Camera, CameraConvention, DEFAULT_DURATION,
    DEFAULT_FOV, GltfContainer, GltfScene, MAX_KEYS, Markers, write_gltf,
};
pub use imu_csv::{IMU_HEADER, write_imu};
pub use instants::SampleTimes;
pub use motion_core::InputFormat;
pub use motion_core::time::{Time, TimeProblem, TimeSpan, TimeUnit, Timestamps};
pub use parse::{ReadOptions, parse_poses, read_poses, read_poses_with, read_times};
pub use saved::{MOTION_FILE_VERSION, SavedMotion, parse_motion, read_motion};
pub use up::UpAxis;
pub use write::{
    Axes, Export, GltfOptions, OutputFormat, Sampling, write_motion, write_motion_with, write_poses,
};

use motion_core::Pose;

/// Quaternions whose norm differs from 1 by more than this are reported as renormalised.
pub const RENORMALISE_TOLERANCE: f64 = 1e-6;

/// A summary of the input quaternions that were not unit and were normalised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Renormalised {
    /// How many.
    pub count: usize,
    /// The pose whose norm was furthest from 1.
    pub worst_pose: usize,
    /// Its norm.
    pub worst_norm: f64,
}

impl Renormalised {
    fn note(summary: &mut Option<Self>, pose: usize, norm: f64) {
        if (norm - 1.0).abs() <= RENORMALISE_TOLERANCE {
            return;
        }
        match summary {
            None => {
                *summary = Some(Self {
                    count: 1,
                    worst_pose: pose,
                    worst_norm: norm,
                })
            }
            Some(s) => {
                s.count += 1;
                if (norm - 1.0).abs() > (s.worst_norm - 1.0).abs() {
                    s.worst_pose = pose;
                    s.worst_norm = norm;
                }
            }
        }
    }

    fn merge(summary: &mut Option<Self>, other: Option<Self>, offset: usize) {
        let Some(o) = other else { return };
        match summary {
            None => {
                *summary = Some(Self {
                    worst_pose: o.worst_pose + offset,
                    ..o
                })
            }
            Some(s) => {
                s.count += o.count;
                if (o.worst_norm - 1.0).abs() > (s.worst_norm - 1.0).abs() {
                    s.worst_pose = o.worst_pose + offset;
                    s.worst_norm = o.worst_norm;
                }
            }
        }
    }
}

/// Poses read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The poses, quaternions normalised, signs as given.
    pub poses: Vec<Pose>,
    /// One timestamp per pose, when the format carries them, as written.
    pub timestamps: Option<Timestamps>,
    /// The format read.
    pub format: InputFormat,
    /// The 1-based line where each pose starts (for seed files, its rotation row).
    lines: Vec<u32>,
    /// The quaternions that were not unit.
    pub renormalised: Option<Renormalised>,
    /// What the reader noted that the user should know, one sentence each (stamps a
    /// `--tf` chain dropped); the command line prints them as warnings.
    pub notes: Vec<String>,
}

impl Trajectory {
    /// Poses without a file behind them.
    pub fn from_poses(poses: Vec<Pose>, timestamps: Option<Timestamps>) -> Self {
        Self {
            lines: Vec::new(),
            poses,
            timestamps,
            format: InputFormat::Json,
            renormalised: None,
            notes: Vec::new(),
        }
    }

    /// The 1-based line where pose `index` starts, when it came from a file.
    pub fn line_of(&self, index: usize) -> Option<usize> {
        self.lines.get(index).map(|&l| l as usize)
    }

    /// The timestamps of the first and last pose.
    pub fn time_span(&self) -> Option<TimeSpan> {
        self.timestamps.as_ref()?.span()
    }
}
