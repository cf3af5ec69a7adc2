//! Reading by path: a ROS 2 bag directory (`metadata.yaml` and the `.mcap` or `.db3`
//! files it lists, read in its order as one bag), a bag file (MCAP, `.db3`, ROS 1), or
//! a single file of any other format.

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

use motion_core::{BagProblem, InputFormat, MotionError};
use yaml_rust2::YamlLoader;

use super::db3::Db3;
use super::mcap::McapFile;
use super::ros1::Ros1;
use super::{Channel, Container, TfLink, TfLinks, Topic, TopicPoses, check, choose};
use crate::{ReadOptions, Trajectory, read_poses_with};

/// The storage of a ROS 2 bag directory and the bag files its `metadata.yaml` lists,
/// as paths.
fn bag_files(dir: &Path) -> Result<(InputFormat, Vec<PathBuf>), MotionError> {
    let path = dir.join("metadata.yaml");
    let name = path.display().to_string();
    let problem = |problem: String| {
        MotionError::Bag(BagProblem::Metadata {
            path: name.clone(),
            problem,
        })
    };
    let text = std::fs::read_to_string(&path).map_err(|e| {
        problem(format!(
            "cannot read it ({e}): a ROS 2 bag directory holds metadata.yaml beside its .mcap files"
        ))
    })?;
    let docs = YamlLoader::load_from_str(&text).map_err(|e| problem(e.to_string()))?;
    let info = &docs.first().map(|d| &d["rosbag2_bagfile_information"]);
    let Some(info) = info.filter(|i| !i.is_badvalue()) else {
        return Err(problem(
            "no rosbag2_bagfile_information: not a rosbag2 metadata file".into(),
        ));
    };
    let storage = match info["storage_identifier"].as_str().unwrap_or("") {
        "mcap" => InputFormat::Mcap,
        "sqlite3" => InputFormat::Rosbag2,
        other => {
            return Err(problem(format!(
                "storage_identifier is `{other}`: mcap and sqlite3 bags are read"
            )));
        }
    };
    let files = info["relative_file_paths"]
        .as_vec()
        .ok_or_else(|| problem("no relative_file_paths list".into()))?;
    let files: Vec<PathBuf> = files
        .iter()
        .map(|f| f.as_str().map(|f| dir.join(f)))
        .collect::<Option<_>>()
        .ok_or_else(|| {
            problem("relative_file_paths holds something other than file names".into())
        })?;
    if files.is_empty() {
        return Err(problem("relative_file_paths is empty".into()));
    }
    Ok((storage, files))
}

fn in_file(path: &Path) -> impl Fn(MotionError) -> MotionError + '_ {
    move |e| match e {
        MotionError::Bag(problem) => MotionError::Bag(BagProblem::InFile {
            file: path.display().to_string(),
            problem: Box::new(problem),
        }),
        e => e,
    }
}

fn io_in_file(path: &Path, e: std::io::Error) -> MotionError {
    MotionError::Io(std::io::Error::new(
        e.kind(),
        format!("{}: {e}", path.display()),
    ))
}

fn read_file(path: &Path) -> Result<Vec<u8>, MotionError> {
    std::fs::read(path).map_err(|e| io_in_file(path, e))
}

/// A bag file of `format` at `path`, open.
fn open(path: &Path, format: InputFormat) -> Result<Box<dyn Container>, MotionError> {
    Ok(match format {
        InputFormat::Rosbag2 => Box::new(Db3::open(path)?),
        InputFormat::Rosbag1 => Box::new(Ros1::open(path)?),
        _ => Box::new(McapFile::owned(read_file(path)?)),
    })
}

/// The bag files of a bag, open, with their channels.
pub(crate) type Files = Vec<(Box<dyn Container>, Vec<Channel>)>;

/// A container's channels: for reading some (`to_read`: quicker where it has an index,
/// the pass that reads them checks every chunk), or every one counted by a pass.
fn channels_of(bag: &dyn Container, to_read: bool) -> Result<Vec<Channel>, MotionError> {
    if to_read {
        bag.channels_to_read()
    } else {
        bag.channels()
    }
}

/// The files of a bag directory, open, errors naming the file.
fn open_dir(dir: &Path, to_read: bool) -> Result<(InputFormat, Files), MotionError> {
    let (format, paths) = bag_files(dir)?;
    let files = paths
        .iter()
        .map(|path| {
            // SQLite and rosbag open files themselves: a missing one is named here
            std::fs::metadata(path).map_err(|e| io_in_file(path, e))?;
            let bag = open(path, format).map_err(in_file(path))?;
            let channels = channels_of(bag.as_ref(), to_read).map_err(in_file(path))?;
            Ok((bag, channels))
        })
        .collect::<Result<_, MotionError>>()?;
    Ok((format, files))
}

/// The topics of all files, merged by name (counts summed, the first file's type).
fn merged(files: &Files) -> Vec<Channel> {
    let mut out: Vec<Channel> = Vec::new();
    for (_, channels) in files {
        for c in channels {
            match out.iter_mut().find(|o| o.topic.name == c.topic.name) {
                Some(o) => o.topic.messages += c.topic.messages,
                None => out.push(c.clone()),
            }
        }
    }
    out.sort_by(|a, b| a.topic.name.cmp(&b.topic.name));
    out
}

/// The bag format of the file at `path` by its first bytes, `None` for other files.
fn sniff_file(path: &Path) -> Result<Option<InputFormat>, MotionError> {
    let mut head = Vec::with_capacity(16);
    File::open(path)?.take(16).read_to_end(&mut head)?;
    Ok(super::sniff(&head))
}

/// The bag at `path`, open: a ROS 2 bag directory's files in its order, or one bag
/// file (by its magic, or `forced`), each with its channels; `None` for a file that is
/// not a bag. What any reader of a bag's topics starts from (poses, transforms);
/// `to_read` as for [`Container::channels_to_read`].
pub(crate) fn containers(
    path: &Path,
    forced: Option<InputFormat>,
    to_read: bool,
) -> Result<Option<(InputFormat, Files)>, MotionError> {
    if path.is_dir() {
        return open_dir(path, to_read).map(Some);
    }
    let format = match forced {
        Some(f @ (InputFormat::Mcap | InputFormat::Rosbag2 | InputFormat::Rosbag1)) => f,
        Some(_) => return Ok(None),
        None => match sniff_file(path)? {
            Some(f) => f,
            None => return Ok(None),
        },
    };
    let bag = open(path, format)?;
    let channels = channels_of(bag.as_ref(), to_read)?;
    Ok(Some((format, vec![(bag, channels)])))
}

/// Reads poses from `path`: a ROS 2 bag directory (its `metadata.yaml` lists `.mcap`
/// or `.db3` files, read in order as one bag), an MCAP, `.db3` or ROS 1 bag (by its
/// magic, or `options.format`), else a file of any format, detected from its content
/// or `options.format`, `options.topic` choosing a bag's topic, or `options.tf` a
/// chain of its `/tf` and `/tf_static` (any of the three containers).
///
/// # Errors
/// As [`read_poses_with`]; [`BagProblem::Metadata`] for a directory without a usable
/// `metadata.yaml`, [`BagProblem::InFile`] naming the bag file of a directory that
/// cannot be read; as [`read_mcap`](super::read_mcap), [`read_db3`](super::read_db3),
/// [`read_ros1`](super::read_ros1) and [`read_mcap_with`](super::read_mcap_with).
pub fn read_path(path: &Path, options: &ReadOptions) -> Result<Trajectory, MotionError> {
    let Some((format, files)) = containers(path, options.format, true)? else {
        let file = File::open(path)?;
        return read_poses_with(BufReader::new(file), options);
    };
    let all = merged(&files);
    if let Some(chain) = options.chain()? {
        super::tf_channels(&all, chain)?;
        let mut links = TfLinks::new();
        let mut counts = std::collections::BTreeMap::new();
        for (bag, channels) in &files {
            // each file's own schemas checked too
            if channels.iter().any(|c| super::is_tf_topic(&c.topic.name)) {
                let encodings = super::tf_channels(channels, chain)?;
                super::read_tf(bag.as_ref(), &encodings, &mut links, &mut counts)?;
            }
        }
        let chained = links.chain(chain).map_err(BagProblem::from)?;
        return Ok(chained.into_trajectory(format));
    }
    let (chosen, kind) = choose(&all, options.topic.as_deref())?;
    let mut poses = TopicPoses::new(&chosen.topic.name, kind, format);
    for (bag, channels) in &files {
        if let Some(c) = channels.iter().find(|c| c.topic.name == chosen.topic.name) {
            let encoding = check(c, kind)?;
            poses.read(bag.as_ref(), encoding)?;
        }
    }
    poses.into_trajectory()
}

/// The format and topics of a bag at `path`: an MCAP, `.db3` or ROS 1 file, or a ROS 2
/// bag directory (merged over its files); `None` for a file of another format.
///
/// # Errors
/// As [`read_path`], for a bag that cannot be read.
pub fn path_bag(path: &Path) -> Result<Option<(InputFormat, Vec<Topic>)>, MotionError> {
    Ok(containers(path, None, false)?.map(|(format, files)| {
        (
            format,
            merged(&files).into_iter().map(|c| c.topic).collect(),
        )
    }))
}

/// The links of `/tf` and `/tf_static` of a bag at `path`: an MCAP, `.db3` or ROS 1
/// file, or a ROS 2 bag directory (over its files); `None` for a file of another
/// format.
///
/// # Errors
/// As [`read_path`], for a bag that cannot be read or a transform that does not
/// decode.
pub fn path_tf_links(path: &Path) -> Result<Option<Vec<TfLink>>, MotionError> {
    let Some((_, files)) = containers(path, None, false)? else {
        return Ok(None);
    };
    let mut links = TfLinks::new();
    let mut counts = std::collections::BTreeMap::new();
    for (bag, channels) in &files {
        let encodings = super::tf_encodings(channels);
        super::read_tf(bag.as_ref(), &encodings, &mut links, &mut counts)?;
    }
    Ok(Some(links.links()))
}

/// The topics of a bag at `path`, as [`path_bag`] without the format.
///
/// # Errors
/// As [`read_path`], for a bag that cannot be read.
pub fn path_topics(path: &Path) -> Result<Option<Vec<Topic>>, MotionError> {
    Ok(path_bag(path)?.map(|(_, topics)| topics))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{McapOptions, Timestamps, write_mcap};
    use motion_core::Pose;

    fn write_bag(dir: &Path, names: &[&str], yaml: &str) {
        for (k, name) in names.iter().enumerate() {
            let poses: Vec<Pose> = (0..3)
                .map(|j| {
                    Pose::try_from_xyzw([0., 0., 0., 1.], [(3 * k + j) as f64, 0., 0.]).unwrap()
                })
                .collect();
            let ns = (0..3)
                .map(|j| 1_700_000_000_000_000_001 + (3 * k + j) as i64)
                .collect();
            let mut out = Vec::new();
            write_mcap(
                &poses,
                Some(&Timestamps::from_nanoseconds(ns)),
                &McapOptions::default(),
                &mut out,
            )
            .unwrap();
            std::fs::write(dir.join(name), out).unwrap();
        }
        std::fs::write(dir.join("metadata.yaml"), yaml).unwrap();
    }

    const METADATA: &str = "rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 5
  relative_file_paths:
    - run_0.mcap
    - run_1.mcap
  topics_with_message_count:
    - topic_metadata:
        name: /motion
        type: geometry_msgs/msg/PoseStamped
      message_count: 3
";

    #[test]
    fn a_bag_directory_reads_its_files_in_order() {
        let dir = tempfile::tempdir().unwrap();
        write_bag(dir.path(), &["run_0.mcap", "run_1.mcap"], METADATA);
        let t = read_path(dir.path(), &ReadOptions::new()).unwrap();
        assert_eq!(t.poses.len(), 6);
        assert_eq!(t.poses[4].translation().x, 4.0);
        let ns = t.timestamps.unwrap();
        assert_eq!(ns.nanoseconds().unwrap()[5], 1_700_000_000_000_000_006);
        let topics = path_topics(dir.path()).unwrap().unwrap();
        assert_eq!(
            (topics[0].name.as_str(), topics[0].messages),
            ("/motion", 6)
        );
    }

    #[test]
    fn a_bad_directory_names_its_file() {
        let dir = tempfile::tempdir().unwrap();
        let e = read_path(dir.path(), &ReadOptions::new())
            .unwrap_err()
            .to_string();
        assert!(e.contains("metadata.yaml: cannot read it"), "{e}");
        write_bag(
            dir.path(),
            &["run_0.mcap"],
            &METADATA.replace("storage_identifier: mcap", "storage_identifier: sqlite3"),
        );
        let e = read_path(dir.path(), &ReadOptions::new())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("run_0.mcap: byte 0: not a rosbag2 .db3 (SQLite) bag"),
            "{e}"
        );
        write_bag(
            dir.path(),
            &["run_0.mcap"],
            &METADATA.replace("storage_identifier: mcap", "storage_identifier: rosbag_v2"),
        );
        let e = read_path(dir.path(), &ReadOptions::new())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("storage_identifier is `rosbag_v2`: mcap and sqlite3 bags are read"),
            "{e}"
        );
        // run_1.mcap cut short
        write_bag(dir.path(), &["run_0.mcap", "run_1.mcap"], METADATA);
        let cut = std::fs::read(dir.path().join("run_1.mcap")).unwrap();
        std::fs::write(dir.path().join("run_1.mcap"), &cut[..100]).unwrap();
        let e = read_path(dir.path(), &ReadOptions::new())
            .unwrap_err()
            .to_string();
        assert!(e.ends_with("run_1.mcap: the MCAP file ends in the middle of a record at byte 100: it is truncated"), "{e}");
    }
}
