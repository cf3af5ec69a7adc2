//! Reading by path: a ROS 2 bag directory (`metadata.yaml` and the `.mcap` files it
//! lists, read in its order as one bag), or a single file of any format.

use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

use motion_core::{BagProblem, MotionError};
use yaml_rust2::YamlLoader;

use super::{Channel, TfLink, TfLinks, Topic, TopicPoses, channels, check, choose};
use crate::{ReadOptions, Trajectory, read_poses_with};

/// The bag files a ROS 2 bag directory's `metadata.yaml` lists, as paths.
fn bag_files(dir: &Path) -> Result<Vec<PathBuf>, MotionError> {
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
    let storage = info["storage_identifier"].as_str().unwrap_or("");
    if storage != "mcap" {
        return Err(problem(format!(
            "storage_identifier is `{storage}`: only mcap bags are read (convert .db3 bags with `ros2 bag convert`)"
        )));
    }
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
    Ok(files)
}

/// A bag file's bytes and channels, errors naming the file; `to_read`: the channels
/// from the summary where it has one (the pass that reads them checks every chunk),
/// else from a pass over every message.
fn open(path: &Path, to_read: bool) -> Result<(Vec<u8>, Vec<Channel>), MotionError> {
    let in_file = |e: MotionError| match e {
        MotionError::Bag(problem) => MotionError::Bag(BagProblem::InFile {
            file: path.display().to_string(),
            problem: Box::new(problem),
        }),
        e => e,
    };
    let bytes = std::fs::read(path).map_err(|e| {
        MotionError::Io(std::io::Error::new(
            e.kind(),
            format!("{}: {e}", path.display()),
        ))
    })?;
    let channels = match to_read {
        true => super::topics_to_read(&bytes),
        false => channels(&bytes),
    }
    .map_err(in_file)?;
    Ok((bytes, channels))
}

/// The topics of all files, merged by name (counts summed, the first file's type).
fn merged(files: &[(Vec<u8>, Vec<Channel>)]) -> Vec<Channel> {
    let mut out: Vec<Channel> = Vec::new();
    for (_, channels) in files {
        for c in channels {
            match out.iter_mut().find(|o| o.topic.name == c.topic.name) {
                Some(o) => o.topic.messages += c.topic.messages,
                None => out.push(Channel {
                    topic: c.topic.clone(),
                    schema_encoding: c.schema_encoding.clone(),
                    schema: c.schema.clone(),
                    message_encoding: c.message_encoding.clone(),
                }),
            }
        }
    }
    out.sort_by(|a, b| a.topic.name.cmp(&b.topic.name));
    out
}

/// Reads poses from `path`: a ROS 2 bag directory (its `metadata.yaml` lists `.mcap`
/// files, read in order as one bag), else a file of any format, detected from its
/// content or `options.format`, `options.topic` choosing a bag's topic.
///
/// # Errors
/// As [`read_poses_with`]; [`BagProblem::Metadata`] for a directory without a usable
/// `metadata.yaml` (or one of `.db3` files), [`BagProblem::InFile`] naming the bag file
/// of a directory that cannot be read.
pub fn read_path(path: &Path, options: &ReadOptions) -> Result<Trajectory, MotionError> {
    if !path.is_dir() {
        let file = File::open(path)?;
        return read_poses_with(BufReader::new(file), options);
    }
    let files: Vec<(Vec<u8>, Vec<Channel>)> = bag_files(path)?
        .iter()
        .map(|f| open(f, true))
        .collect::<Result<_, _>>()?;
    let all = merged(&files);
    if let Some(chain) = options.chain()? {
        super::tf_channels(&all, chain)?;
        let mut links = TfLinks::new();
        let mut counts = std::collections::BTreeMap::new();
        for (bytes, channels) in &files {
            // each file's own schemas checked too
            if channels.iter().any(|c| is_tf(&c.topic)) {
                super::tf_channels(channels, chain)?;
                super::read_tf(bytes, &mut links, &mut counts)?;
            }
        }
        let chained = links.chain(chain).map_err(BagProblem::from)?;
        return Ok(chained.into_trajectory(motion_core::InputFormat::Mcap));
    }
    let (chosen, kind) = choose(&all, options.topic.as_deref())?;
    let mut poses = TopicPoses::new(&chosen.topic.name, kind);
    for (bytes, channels) in &files {
        if let Some(c) = channels.iter().find(|c| c.topic.name == chosen.topic.name) {
            check(c, kind)?;
            poses.read(bytes)?;
        }
    }
    poses.into_trajectory()
}

fn is_tf(topic: &Topic) -> bool {
    topic.name == super::TF_TOPIC || topic.name == super::TF_STATIC_TOPIC
}

/// The links of `/tf` and `/tf_static` of a bag at `path`: an MCAP file, or a ROS 2
/// bag directory (over its files); `None` for a file of another format.
///
/// # Errors
/// As [`read_path`], for a bag that cannot be read or a transform that does not
/// decode.
pub fn path_tf_links(path: &Path) -> Result<Option<Vec<TfLink>>, MotionError> {
    if !path.is_dir() {
        let bytes = std::fs::read(path)?;
        if !super::is_mcap(&bytes) {
            return Ok(None);
        }
        return Ok(Some(super::mcap_tf_links(&bytes)?));
    }
    let mut links = TfLinks::new();
    let mut counts = std::collections::BTreeMap::new();
    for f in bag_files(path)? {
        let (bytes, channels) = open(&f, false)?;
        let tf = channels
            .iter()
            .any(|c| is_tf(&c.topic) && super::msg::is_tf_message(&c.topic.message_type));
        if tf {
            super::read_tf(&bytes, &mut links, &mut counts)?;
        }
    }
    Ok(Some(links.links()))
}

/// The topics of a bag at `path`: an MCAP file, or a ROS 2 bag directory (merged
/// over its files); `None` for a file of another format.
///
/// # Errors
/// As [`read_path`], for a bag that cannot be read.
pub fn path_topics(path: &Path) -> Result<Option<Vec<Topic>>, MotionError> {
    if !path.is_dir() {
        let bytes = std::fs::read(path)?;
        if !super::is_mcap(&bytes) {
            return Ok(None);
        }
        return Ok(Some(super::mcap_topics(&bytes)?));
    }
    let files: Vec<(Vec<u8>, Vec<Channel>)> = bag_files(path)?
        .iter()
        .map(|f| open(f, false))
        .collect::<Result<_, _>>()?;
    Ok(Some(merged(&files).into_iter().map(|c| c.topic).collect()))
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
            e.contains("storage_identifier is `sqlite3`: only mcap bags are read"),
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
