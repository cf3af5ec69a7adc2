//! The pose file formats: their names and shapes, shared by the parsers and their
//! errors.

use std::fmt;
use std::str::FromStr;

use crate::time::TimeUnit;

/// The pose file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InputFormat {
    /// Rotation rows `x y z w`, then translation rows `x y z 0` (the original program's).
    Seed,
    /// `timestamp tx ty tz qx qy qz qw` (the TUM RGB-D benchmark's), seconds.
    Tum,
    /// `timestamp,px,py,pz,qw,qx,qy,qz[,...]` (the EuRoC MAV dataset's), integer
    /// nanoseconds, quaternion scalar first, further columns ignored.
    Euroc,
    /// A row-major 3x4 matrix per line (the KITTI odometry benchmark's).
    Kitti,
    /// `{"poses": [{"rotation": [x,y,z,w], "translation": [x,y,z]}, ...]}`.
    Json,
    /// An MCAP file (ROS 2's bag format) of `geometry_msgs` poses, CDR-encoded, their
    /// `header.stamp` integer nanoseconds (docs/math.md §15).
    Mcap,
    /// A ROS 2 bag of rosbag2's sqlite3 storage: a `.db3` file (or a bag directory of
    /// them), CDR-encoded messages as in MCAP.
    Rosbag2,
    /// A ROS 1 bag (`#ROSBAG V2.0`), chunks uncompressed, bz2 or lz4, messages in
    /// ROS 1's serialisation.
    Rosbag1,
}

impl InputFormat {
    /// All formats.
    pub const ALL: [InputFormat; 8] = [
        Self::Seed,
        Self::Tum,
        Self::Euroc,
        Self::Kitti,
        Self::Json,
        Self::Mcap,
        Self::Rosbag2,
        Self::Rosbag1,
    ];

    /// The name used on command lines.
    pub fn name(self) -> &'static str {
        match self {
            Self::Seed => "seed",
            Self::Tum => "tum",
            Self::Euroc => "euroc",
            Self::Kitti => "kitti",
            Self::Json => "json",
            Self::Mcap => "mcap",
            Self::Rosbag2 => "rosbag2",
            Self::Rosbag1 => "rosbag1",
        }
    }

    /// The unit of the format's timestamps, `None` for formats without them (JSON's
    /// optional times are seconds).
    pub fn time_unit(self) -> Option<TimeUnit> {
        match self {
            Self::Tum | Self::Json => Some(TimeUnit::Seconds),
            Self::Euroc | Self::Mcap | Self::Rosbag2 | Self::Rosbag1 => Some(TimeUnit::Nanoseconds),
            Self::Seed | Self::Kitti => None,
        }
    }

    /// Values per line of a text format (EuRoC: at least this many).
    pub fn width(self) -> Option<usize> {
        match self {
            Self::Seed => Some(4),
            Self::Tum | Self::Euroc => Some(8),
            Self::Kitti => Some(12),
            Self::Json | Self::Mcap | Self::Rosbag2 | Self::Rosbag1 => None,
        }
    }

    /// What a valid file looks like, for parse error messages (`expected ...`).
    pub fn example(self) -> &'static str {
        match self {
            Self::Seed => "expected N rotation rows `x y z w` then N translation rows `x y z 0`",
            Self::Tum => "expected lines `timestamp tx ty tz qx qy qz qw`",
            Self::Euroc => {
                "expected lines `timestamp,px,py,pz,qw,qx,qy,qz` (integer nanoseconds, quaternion scalar first)"
            }
            Self::Kitti => "expected lines of 12 numbers, a row-major 3x4 matrix",
            Self::Json => {
                r#"expected {"poses": [{"rotation": [x,y,z,w], "translation": [x,y,z]}, ...]}"#
            }
            Self::Mcap => {
                "expected an MCAP file with a topic of geometry_msgs/msg/PoseStamped, \
                 PoseWithCovarianceStamped, TransformStamped, nav_msgs/msg/Odometry or nav_msgs/msg/Path"
            }
            Self::Rosbag2 => {
                "expected a rosbag2 .db3 (SQLite) bag with a topic of geometry_msgs poses"
            }
            Self::Rosbag1 => {
                "expected a ROS 1 bag (#ROSBAG V2.0) with a topic of geometry_msgs poses"
            }
        }
    }
}

impl fmt::Display for InputFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for InputFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| {
                format!("unknown input format `{s}`: choose seed, tum, euroc, kitti, json, mcap, rosbag2 or rosbag1")
            })
    }
}
