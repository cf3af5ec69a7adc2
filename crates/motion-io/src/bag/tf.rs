//! `--tf PARENT:CHILD` (docs/math.md §15): the transforms of `/tf` and `/tf_static`
//! chained from one frame to another. Nothing here knows the container: a reader
//! decodes each `TransformStamped` and hands it to [`TfLinks::add`].
//!
//! A link is a pair of frames `parent -> child` (a transform's `header.frame_id` and
//! `child_frame_id`) and its transform, the child's pose in the parent's frame
//! (`p_parent = R p_child + t`). Every frame has at most one parent, so the links form
//! trees; frame names are compared without a leading `/` (ROS 1's `/base_link` is
//! `base_link`).

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::str::FromStr;

use motion_core::nalgebra::{Isometry3, Translation3, UnitQuaternion};
use motion_core::{InputFormat, Pose, TfProblem};

use crate::{Timestamps, Trajectory};

/// The topic of dynamic transforms.
pub const TF_TOPIC: &str = "/tf";

/// The topic of static transforms.
pub const TF_STATIC_TOPIC: &str = "/tf_static";

/// A frame name as compared: without a leading `/`.
fn frame(name: &str) -> &str {
    name.strip_prefix('/').unwrap_or(name)
}

/// Two frames whose chain of transforms is read: `PARENT:CHILD`, the poses of `child`
/// in `parent`'s frame.
///
/// ```
/// use motion_io::bag::TfChain;
/// let chain: TfChain = "world:base_link".parse().unwrap();
/// assert_eq!((chain.parent.as_str(), chain.child.as_str()), ("world", "base_link"));
/// let e = "world:odom:base".parse::<TfChain>().unwrap_err();
/// assert!(e.to_string().starts_with("--tf `world:odom:base`: it names 3 frames"));
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct TfChain {
    /// The frame the poses are in, without a leading `/`.
    pub parent: String,
    /// The frame whose poses they are, without a leading `/`.
    pub child: String,
}

impl FromStr for TfChain {
    type Err = TfProblem;

    fn from_str(s: &str) -> Result<Self, TfProblem> {
        let syntax = |why| TfProblem::Syntax {
            given: s.to_string(),
            why,
        };
        let parts: Vec<&str> = s.split(':').map(|p| frame(p.trim())).collect();
        match parts.as_slice() {
            [_] => Err(syntax("no `:` between the two frames")),
            [parent, child] if parent.is_empty() || child.is_empty() => {
                Err(syntax("a frame name is empty"))
            }
            [parent, child] if parent == child => Err(syntax("both frames are the same")),
            [parent, child] => Ok(Self {
                parent: parent.to_string(),
                child: child.to_string(),
            }),
            more => Err(syntax(match more.len() {
                3 => "it names 3 frames",
                _ => "it names more than 3 frames",
            })),
        }
    }
}

impl fmt::Display for TfChain {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.parent, self.child)
    }
}

/// One link of a bag's transforms, as `info` lists them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TfLink {
    /// The parent frame (`header.frame_id`).
    pub parent: String,
    /// The child frame (`child_frame_id`).
    pub child: String,
    /// Whether every transform of the link came from `/tf_static`.
    pub is_static: bool,
    /// How many transforms the link has.
    pub transforms: usize,
}

#[derive(Debug)]
struct Link {
    parent: String,
    /// Whether any transform came from `/tf`.
    dynamic: bool,
    /// In the order read until sorted by stamp.
    samples: Vec<(i64, Isometry3<f64>)>,
    sorted: bool,
}

impl Link {
    fn name(&self, child: &str) -> String {
        format!("{} -> {child}", self.parent)
    }

    /// Sorted by stamp, one transform per stamp (the last read).
    fn sort(&mut self) {
        if self.sorted {
            return;
        }
        // stable: transforms of one stamp stay in file order, and the last is kept
        self.samples.sort_by_key(|s| s.0);
        let mut kept: Vec<(i64, Isometry3<f64>)> = Vec::with_capacity(self.samples.len());
        for s in self.samples.drain(..) {
            match kept.last_mut() {
                Some(last) if last.0 == s.0 => *last = s,
                _ => kept.push(s),
            }
        }
        self.samples = kept;
        self.sorted = true;
    }

    /// The transform at `stamp`: exact at a sample, else translation lerped and
    /// rotation slerped between the two around it; `None` outside the samples.
    fn at(&self, stamp: i64) -> Option<Isometry3<f64>> {
        let i = self.samples.partition_point(|s| s.0 < stamp);
        let (t1, b) = *self.samples.get(i)?;
        if t1 == stamp {
            return Some(b);
        }
        let (t0, a) = *self.samples.get(i.checked_sub(1)?)?;
        // stamps hold int32 seconds, so differences fit i64
        let f = (stamp - t0) as f64 / (t1 - t0) as f64;
        let translation = a.translation.vector.lerp(&b.translation.vector, f);
        let rotation = slerp(&a.rotation, &b.rotation, f);
        Some(Isometry3::from_parts(
            Translation3::from(translation),
            rotation,
        ))
    }

    fn range(&self) -> String {
        match (self.samples.first(), self.samples.last()) {
            (Some(a), Some(b)) => format!("{} s to {} s", seconds(a.0), seconds(b.0)),
            _ => "none".into(),
        }
    }
}

/// The shorter arc from `a` to `b` at `f`; nalgebra declines two rotations too close
/// to tell apart, which are then lerped (the same to rounding).
fn slerp(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>, f: f64) -> UnitQuaternion<f64> {
    a.try_slerp(b, f, 1e-12).unwrap_or_else(|| {
        let b = if a.coords.dot(&b.coords) < 0.0 {
            -b.coords
        } else {
            b.coords
        };
        UnitQuaternion::new_normalize(motion_core::nalgebra::Quaternion::from(
            a.coords.lerp(&b, f),
        ))
    })
}

/// Nanoseconds as exact decimal seconds.
fn seconds(ns: i64) -> String {
    let sign = if ns < 0 { "-" } else { "" };
    let abs = ns.unsigned_abs();
    format!("{sign}{}.{:09}", abs / 1_000_000_000, abs % 1_000_000_000)
}

/// One step of a chain: a link (by its child frame), inverted when the chain climbs
/// it from child to parent.
struct Step<'a> {
    child: &'a str,
    inverse: bool,
}

/// The poses of a chain: one per stamp kept, with the notes about stamps dropped.
#[derive(Debug, Clone, PartialEq)]
pub struct Chained {
    /// `T = T_1 T_2 .. T_k`, the child's pose in the parent's frame.
    pub poses: Vec<Pose>,
    /// Each pose's stamp, integer nanoseconds.
    pub stamps: Vec<i64>,
    /// What the user should know: stamps dropped outside a link's range.
    pub notes: Vec<String>,
}

impl Chained {
    /// The poses as a trajectory read from a file of `format`.
    pub(crate) fn into_trajectory(self, format: InputFormat) -> Trajectory {
        let mut t =
            Trajectory::from_poses(self.poses, Some(Timestamps::from_nanoseconds(self.stamps)));
        t.format = format;
        t.notes = self.notes;
        t
    }
}

/// A bag's transforms gathered link by link, from any container.
#[derive(Debug, Default)]
pub struct TfLinks {
    /// By child frame: each frame has one parent.
    links: BTreeMap<String, Link>,
}

impl TfLinks {
    /// No links.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds one transform: `parent -> child` at `stamp` (integer nanoseconds), the
    /// child's pose in the parent's frame, from `/tf_static` when `is_static`. The
    /// quaternion `[x, y, z, w]` is normalised.
    ///
    /// # Errors
    /// What is wrong with the transform, for the reader to place at its message: an
    /// empty frame, a frame its own parent, a child of two parents, a quaternion that
    /// is zero or a number that is not finite.
    pub fn add(
        &mut self,
        parent: &str,
        child: &str,
        stamp: i64,
        translation: [f64; 3],
        rotation: [f64; 4],
        is_static: bool,
    ) -> Result<(), String> {
        let (parent, child) = (frame(parent), frame(child));
        if parent.is_empty() || child.is_empty() {
            return Err(format!(
                "an empty frame (header.frame_id `{parent}`, child_frame_id `{child}`)"
            ));
        }
        if parent == child {
            return Err(format!("frame `{child}` is its own parent"));
        }
        let pose = Pose::try_from_xyzw(rotation, translation).map_err(|p| p.to_string())?;
        let iso = Isometry3::from_parts(Translation3::from(*pose.translation()), *pose.rotation());
        let link = self.links.entry(child.to_string()).or_insert_with(|| Link {
            parent: parent.to_string(),
            dynamic: false,
            samples: Vec::new(),
            sorted: true,
        });
        if link.parent != parent {
            return Err(format!(
                "frame `{child}` is the child of `{}` in an earlier transform and of `{parent}` here: \
                 a frame has one parent in a tf tree",
                link.parent
            ));
        }
        link.dynamic |= !is_static;
        if link.samples.last().is_some_and(|s| s.0 > stamp) {
            link.sorted = false;
        }
        link.samples.push((stamp, iso));
        Ok(())
    }

    /// Whether no transform was added.
    pub fn is_empty(&self) -> bool {
        self.links.is_empty()
    }

    /// Every link, by parent then child frame.
    pub fn links(&self) -> Vec<TfLink> {
        let mut out: Vec<TfLink> = self
            .links
            .iter()
            .map(|(child, l)| TfLink {
                parent: l.parent.clone(),
                child: child.clone(),
                is_static: !l.dynamic,
                transforms: l.samples.len(),
            })
            .collect();
        out.sort_by(|a, b| (&a.parent, &a.child).cmp(&(&b.parent, &b.child)));
        out
    }

    /// `frame` and its ancestors up to the root of its tree.
    fn ancestors<'a>(&'a self, start: &'a str) -> Result<Vec<&'a str>, TfProblem> {
        let mut out = vec![start];
        let mut at = start;
        while let Some(link) = self.links.get(at) {
            at = &link.parent;
            if out.contains(&at) {
                return Err(TfProblem::Loop { frame: at.into() });
            }
            out.push(at);
        }
        Ok(out)
    }

    fn check_frame(&self, name: &str) -> Result<(), TfProblem> {
        let frames: BTreeSet<&str> = self
            .links
            .iter()
            .flat_map(|(c, l)| [c.as_str(), l.parent.as_str()])
            .collect();
        if frames.contains(name) {
            return Ok(());
        }
        let list: Vec<&str> = frames.into_iter().collect();
        Err(TfProblem::UnknownFrame {
            frame: name.into(),
            frames: if list.is_empty() {
                "(none)".into()
            } else {
                list.join(", ")
            },
        })
    }

    /// The chain's steps from `parent` to `child`: up from `parent` to the lowest
    /// frame both descend from (links inverted), then down to `child`.
    fn steps<'a>(&'a self, chain: &'a TfChain) -> Result<Vec<Step<'a>>, TfProblem> {
        self.check_frame(&chain.parent)?;
        self.check_frame(&chain.child)?;
        let up = self.ancestors(&chain.parent)?;
        let down = self.ancestors(&chain.child)?;
        let Some((i, j)) = down
            .iter()
            .enumerate()
            .find_map(|(j, f)| up.iter().position(|u| u == f).map(|i| (i, j)))
        else {
            return Err(TfProblem::NoChain {
                parent: chain.parent.clone(),
                child: chain.child.clone(),
                parent_root: up.last().map(|r| r.to_string()).unwrap_or_default(),
                child_root: down.last().map(|r| r.to_string()).unwrap_or_default(),
            });
        };
        let climb = up[..i].iter().map(|&child| Step {
            child,
            inverse: true,
        });
        let descend = down[..j].iter().rev().map(|&child| Step {
            child,
            inverse: false,
        });
        Ok(climb.chain(descend).collect())
    }

    /// The poses of `chain` (docs/math.md §15): one at each stamp of the dynamic link
    /// nearest the child, the other dynamic links interpolated there (translation
    /// lerped, rotation slerped), static links at their last transform; stamps outside
    /// a dynamic link's range are dropped with a note. A chain of static links only is
    /// one pose, at the stamp of the link nearest the child.
    ///
    /// # Errors
    /// [`TfProblem::UnknownFrame`] listing the frames, [`TfProblem::NoChain`] for
    /// frames of two trees, [`TfProblem::Loop`], [`TfProblem::NoCommonStamps`] when
    /// every stamp would be dropped.
    pub fn chain(&mut self, chain: &TfChain) -> Result<Chained, TfProblem> {
        for link in self.links.values_mut() {
            link.sort();
        }
        let steps = self.steps(chain)?;
        if steps.is_empty() {
            return Err(TfProblem::Syntax {
                given: chain.to_string(),
                why: "both frames are the same",
            });
        }
        let link = |s: &Step| &self.links[s.child];
        let driver = steps
            .iter()
            .rposition(|s| link(s).dynamic)
            .unwrap_or(steps.len() - 1);
        let driving = link(&steps[driver]);
        let stamps: Vec<i64> = if driving.dynamic {
            driving.samples.iter().map(|s| s.0).collect()
        } else {
            driving.samples.last().map(|s| s.0).into_iter().collect()
        };
        let mut poses = Vec::with_capacity(stamps.len());
        let mut kept = Vec::with_capacity(stamps.len());
        // per step, the stamps it dropped
        let mut dropped = vec![0usize; steps.len()];
        'stamps: for &stamp in &stamps {
            let mut t = Isometry3::identity();
            for (k, step) in steps.iter().enumerate() {
                let l = link(step);
                let at = match l.dynamic {
                    true => l.at(stamp),
                    false => l.samples.last().map(|s| s.1),
                };
                let Some(at) = at else {
                    dropped[k] += 1;
                    continue 'stamps;
                };
                t *= if step.inverse { at.inverse() } else { at };
            }
            poses.push(Pose::new(t.rotation, t.translation.vector));
            kept.push(stamp);
        }
        let name = |k: usize| link(&steps[k]).name(steps[k].child);
        if poses.is_empty() {
            let k = dropped.iter().position(|&d| d > 0).unwrap_or(driver);
            return Err(TfProblem::NoCommonStamps {
                chain: chain.to_string(),
                driver: name(driver),
                stamps: driving.range(),
                link: name(k),
                range: link(&steps[k]).range(),
            });
        }
        let notes = dropped
            .iter()
            .enumerate()
            .filter(|(_, d)| **d > 0)
            .map(|(k, d)| {
                format!(
                    "--tf {chain}: {d} of {} stamps of {} dropped: outside the stamps of {} ({})",
                    stamps.len(),
                    name(driver),
                    name(k),
                    link(&steps[k]).range()
                )
            })
            .collect();
        Ok(Chained {
            poses,
            stamps: kept,
            notes,
        })
    }
}
