//! Poses in and out: `Trajectory`, `read_poses`, `write_poses`, and the three forms a
//! `poses` argument takes.

use std::fs::File;
use std::io::BufReader;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use motion_core::nalgebra::{Matrix3, Vector3};
use motion_core::{MotionError as CoreError, ParseProblem, Pose, PoseProblem, ROTATION_TOLERANCE};
use motion_io::{InputFormat, TfChain, Timestamps, Trajectory as CoreTrajectory};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rayon::prelude::*;

use crate::array::{self, with_rows};
use crate::error::{at, core, error, in_file};

/// Poses with optional timestamps: what `read_poses` returns and what `fit` and
/// `bspline` take.
///
/// `Trajectory(poses, times=None)` builds one from an `(N, 4, 4)` array of matrices
/// or a pair `(quaternions (N, 4) x y z w, translations (N, 3))`.
///
/// >>> import numpy as np, rational_motion as rm
/// >>> t = rm.Trajectory((np.array([[0, 0, 0, 1.0]] * 2), np.array([[0, 0, 0], [1.0, 0, 0]])))
/// >>> len(t), t.matrices().shape, t.times is None
/// (2, (2, 4, 4), True)
#[derive(Debug)]
#[pyclass(frozen, module = "rational_motion")]
pub struct Trajectory {
    pub(crate) inner: CoreTrajectory,
}

#[pymethods]
impl Trajectory {
    #[new]
    #[pyo3(signature = (poses, times=None))]
    fn new(poses: &Bound<'_, PyAny>, times: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let (poses, timestamps) = poses_arg(poses, times)?;
        Ok(Self {
            inner: CoreTrajectory::from_poses(poses, timestamps),
        })
    }

    fn __len__(&self) -> usize {
        self.inner.poses.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Trajectory({} poses, format={:?}, times={})",
            self.inner.poses.len(),
            self.inner.format.name(),
            if self.inner.timestamps.is_some() {
                "yes"
            } else {
                "None"
            }
        )
    }

    /// The timestamps in seconds, `(N,)`, or `None` when the poses have none.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.inner
            .timestamps
            .as_ref()
            .map(|t| {
                let s = t.to_seconds();
                let n = s.len();
                array::array(py, s, &[n])
            })
            .transpose()
    }

    /// The rotations as unit quaternions `x y z w`, `(N, 4)`, signs as given.
    #[getter]
    fn quaternions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let values = self
            .inner
            .poses
            .iter()
            .flat_map(|p| p.rotation_xyzw())
            .collect();
        array::table(py, values, 4)
    }

    /// The translations, `(N, 3)`.
    #[getter]
    fn translations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let values = self
            .inner
            .poses
            .iter()
            .flat_map(|p| p.translation().iter().copied().collect::<Vec<_>>())
            .collect();
        array::table(py, values, 3)
    }

    /// The format the poses were read in (`"seed"`, `"tum"`, `"euroc"`, `"kitti"`,
    /// `"json"`, `"mcap"`, `"rosbag2"`, `"rosbag1"`; `"json"` for poses built in Python).
    #[getter]
    fn format(&self) -> &'static str {
        self.inner.format.name()
    }

    /// What the reader noted, one sentence each: the stamps a `tf` chain dropped.
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.inner.notes.clone()
    }

    /// The poses as 4x4 matrices `[[R, t], [0, 0, 0, 1]]`, `(N, 4, 4)`.
    fn matrices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let ms: Vec<_> = self.inner.poses.iter().map(Pose::to_matrix).collect();
        array::matrices(py, &ms)
    }
}

/// Reads a pose file: seed, TUM, EuRoC, KITTI, JSON, an MCAP, rosbag2 `.db3` or ROS 1
/// bag, detected unless `format` names one (the CLI's `--input-format`), or a ROS 2 bag
/// directory; `topic` chooses a bag's topic (the CLI's `--topic`; default: its only
/// topic of poses), or `tf` a chain of its `/tf` and `/tf_static` (the CLI's `--tf`,
/// any of the three bag formats): `"parent:child"` or a pair `("parent", "child")`,
/// the poses of `child` in `parent`'s frame. Stamps a chain drops are in `notes`.
///
/// >>> import rational_motion as rm
/// >>> t = rm.read_poses("assets/poses.txt")  # doctest: +SKIP
/// >>> t.quaternions.shape  # doctest: +SKIP
/// (4, 4)
///
/// Raises `MotionError` with `file:line:column` for a bad value.
#[pyfunction]
#[pyo3(signature = (path, format=None, *, topic=None, tf=None))]
pub fn read_poses(
    py: Python<'_>,
    path: PathBuf,
    format: Option<&str>,
    topic: Option<String>,
    tf: Option<&Bound<'_, PyAny>>,
) -> PyResult<Trajectory> {
    let format = format
        .map(|f| f.parse::<InputFormat>().map_err(|e| at("format", e)))
        .transpose()?;
    let tf = tf.map(tf_chain).transpose()?;
    if let (Some(topic), Some(chain)) = (&topic, &tf) {
        return Err(error(format!(
            "topic {topic:?} and tf \"{chain}\" both choose the poses: give one of them"
        )));
    }
    let name = path.display().to_string();
    let options = motion_io::ReadOptions::new()
        .format(format)
        .topic(topic)
        .tf(tf);
    let inner = if path.join("metadata.yaml").is_file() {
        // a ROS 2 bag directory
        py.detach(|| motion_io::read_path(&path, &options))
    } else {
        let file = File::open(&path).map_err(|e| error(format!("{name}: cannot open: {e}")))?;
        py.detach(|| motion_io::read_poses_with(BufReader::new(file), &options))
    }
    .map_err(|e| in_file(e, &name))?;
    Ok(Trajectory { inner })
}

/// `tf=`: `"parent:child"` or a pair of frame names.
fn tf_chain(tf: &Bound<'_, PyAny>) -> PyResult<TfChain> {
    let text = match tf.extract::<String>() {
        Ok(text) => text,
        Err(_) => match tf.extract::<(String, String)>() {
            Ok((parent, child)) if parent.contains(':') || child.contains(':') => {
                return Err(at("tf", "a frame name holds `:`"));
            }
            Ok((parent, child)) => format!("{parent}:{child}"),
            Err(_) => {
                return Err(at(
                    "tf",
                    "give \"parent:child\" or a pair (\"parent\", \"child\") of frame names",
                ));
            }
        },
    };
    text.parse::<TfChain>().map_err(|e| at("tf", e))
}

/// Writes poses to a pose file in `format` (`"seed"`, `"tum"`, `"euroc"`, `"kitti"`,
/// `"json"`; default TUM with times, seed without), atomically (a temporary file
/// beside it, then a rename). `poses` as `fit` takes them; `times` in seconds.
#[pyfunction]
#[pyo3(signature = (path, poses, times=None, *, format=None))]
pub fn write_poses(
    py: Python<'_>,
    path: PathBuf,
    poses: &Bound<'_, PyAny>,
    times: Option<&Bound<'_, PyAny>>,
    format: Option<&str>,
) -> PyResult<()> {
    let (poses, timestamps) = poses_arg(poses, times)?;
    let format = match format {
        Some(f) => f.parse::<InputFormat>().map_err(|e| at("format", e))?,
        None if timestamps.is_some() => InputFormat::Tum,
        None => InputFormat::Seed,
    };
    let name = path.display().to_string();
    crate::motion::write_atomically(py, &path, |w| {
        motion_io::write_poses(&poses, timestamps.as_ref(), format, w)
            .map_err(|e| in_file(e, &name))
    })
}

/// The poses of a `poses` argument, with the timestamps `times` gives (seconds) or,
/// for a `Trajectory`, its own.
pub fn poses_arg(
    poses: &Bound<'_, PyAny>,
    times: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Vec<Pose>, Option<Timestamps>)> {
    let (list, own_times) = if let Ok(t) = poses.cast::<Trajectory>() {
        let t = t.get();
        (t.inner.poses.clone(), t.inner.timestamps.clone())
    } else if let Ok(pair) = poses.cast::<PyTuple>() {
        if pair.len() != 2 {
            return Err(error(format!(
                "poses: a tuple must be (quaternions, translations), got {} items",
                pair.len()
            )));
        }
        (from_pair(&pair.get_item(0)?, &pair.get_item(1)?)?, None)
    } else {
        (from_matrices(poses)?, None)
    };
    let timestamps = match times {
        Some(t) => Some(times_arg(t, list.len())?),
        None => own_times,
    };
    Ok((list, timestamps))
}

/// Timestamps in seconds, one per pose.
fn times_arg(times: &Bound<'_, PyAny>, count: usize) -> PyResult<Timestamps> {
    let values = with_rows(times, &[], "times", |v, _| Ok(v.to_vec()))?;
    let n = values.len();
    if n != count {
        return Err(at(
            "times",
            CoreError::TimestampCount {
                found: n,
                poses: count,
            },
        ));
    }
    Timestamps::from_seconds(values).map_err(|e| at("times", e))
}

/// Poses from an `(N, 4, 4)` array of matrices (row-major, translation in the last
/// column, bottom row `0 0 0 1`), checked as KITTI rotations are.
fn from_matrices(obj: &Bound<'_, PyAny>) -> PyResult<Vec<Pose>> {
    with_rows(obj, &[4, 4], "poses", |values, _| {
        convert(
            values.par_chunks_exact(16),
            values.chunks_exact(16),
            matrix_pose,
        )
    })
}

/// The pose of matrix `index`, `m` its 16 values row-major.
fn matrix_pose((index, m): (usize, &[f64])) -> PyResult<Pose> {
    let invalid = |problem: String| error(format!("poses[{index}]: {problem}"));
    if !m.iter().all(|x| x.is_finite()) {
        return Err(invalid(
            PoseProblem::NonFinite { part: "matrix" }.to_string(),
        ));
    }
    if m[12..] != [0.0, 0.0, 0.0, 1.0] {
        return Err(invalid(format!(
            "the bottom row is {:?}: a rigid transform's is [0, 0, 0, 1]",
            &m[12..]
        )));
    }
    let r = Matrix3::new(m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]);
    let t = Vector3::new(m[3], m[7], m[11]);
    Pose::try_from_rotation_matrix(&r, t, ROTATION_TOLERANCE).map_err(|(deviation, determinant)| {
        invalid(
            ParseProblem::NotARotation {
                deviation,
                determinant,
            }
            .to_string(),
        )
    })
}

/// Poses from quaternions `(N, 4)` `x y z w` (normalised, as files are read) and
/// translations `(N, 3)`.
fn from_pair(q: &Bound<'_, PyAny>, t: &Bound<'_, PyAny>) -> PyResult<Vec<Pose>> {
    with_rows(q, &[4], "quaternions", |qs, n| {
        with_rows(t, &[3], "translations", |ts, m| {
            if n != m {
                return Err(error(format!(
                    "poses: {n} quaternions but {m} translations: give one of each per pose"
                )));
            }
            convert(
                qs.par_chunks_exact(4).zip(ts.par_chunks_exact(3)),
                qs.chunks_exact(4).zip(ts.chunks_exact(3)),
                |(index, (q, t)): (usize, (&[f64], &[f64]))| {
                    Pose::try_from_xyzw([q[0], q[1], q[2], q[3]], [t[0], t[1], t[2]])
                        .map_err(|problem| core(CoreError::InvalidPose { index, problem }))
                },
            )
        })
    })
}

/// The poses of `items` by `pose`, converted on all cores straight into one vector (the
/// one copy into core's layout); on failure the error of the first bad item, as a
/// sequential read reports it.
fn convert<I, P>(
    items: P,
    mut sequential: impl Iterator<Item = I>,
    pose: impl Fn((usize, I)) -> PyResult<Pose> + Sync + Send,
) -> PyResult<Vec<Pose>>
where
    P: IndexedParallelIterator<Item = I>,
    I: Send,
{
    let failed = AtomicUsize::new(usize::MAX);
    let mut poses = Vec::new();
    items
        .enumerate()
        .map(|(index, item)| {
            pose((index, item)).unwrap_or_else(|_| {
                failed.fetch_min(index, Ordering::Relaxed);
                Pose::default()
            })
        })
        .collect_into_vec(&mut poses);
    match failed.into_inner() {
        usize::MAX => Ok(poses),
        index => match sequential.nth(index) {
            Some(item) => {
                pose((index, item)).and(Err(error(format!("poses[{index}]: could not be read"))))
            }
            None => Err(error(format!("poses[{index}]: could not be read"))),
        },
    }
}
