//! Writers: sampled motions as CSV, JSON, TUM, EuRoC or glTF, and poses in every input
//! format.
//!
//! Frames are sampled and formatted in chunks on all cores and written in order, so
//! memory holds a few chunks, never the whole output.

use std::fmt;
use std::io::Write;
use std::ops::Range;
use std::path::Path;
use std::str::FromStr;

use rayon::prelude::*;

use crate::gltf::{AnimationKeys, Camera, DEFAULT_DURATION, GltfContainer, GltfScene, write_gltf};
use crate::{
    InputFormat, MOTION_FILE_VERSION, SampleTimes, Time, TimeSpan, TimeUnit, Timestamps, UpAxis,
};
use motion_core::arc::Spacing;
use motion_core::bspline::Closure;
use motion_core::design::{Design, Mode, Residuals};
use motion_core::time::ns_to_decimal_seconds;
use motion_core::{
    DerivativeOrder, Frame, Method, MotionError, Pose, PoseProblem, check_resolution,
};

/// Frames per chunk.
const CHUNK: usize = 2048;

/// The output formats of a sampled motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum OutputFormat {
    /// A header `u,m00,m01,..,m33`, then one row-major matrix per frame.
    #[default]
    Csv,
    /// One object, the saved form of the motion ([`parse_motion`](crate::parse_motion)
    /// reads it back): version, the curve (knots, control points, weights), frames,
    /// residuals.
    Json,
    /// `timestamp tx ty tz qx qy qz qw` per frame.
    Tum,
    /// glTF 2.0 binary: the motion as an animated node (docs/math.md §13).
    Glb,
    /// glTF 2.0 JSON with the buffer embedded.
    Gltf,
    /// EuRoC's header, then `timestamp,px,py,pz,qw,qx,qy,qz` per frame (integer
    /// nanoseconds, quaternion scalar first).
    Euroc,
    /// An MCAP file (a ROS 2 bag): a `geometry_msgs/msg/PoseStamped` per frame on
    /// `/motion`, stamped with the frame's time (docs/math.md §15).
    Mcap,
    /// USD text (`.usda`): an animated `Xform`, one time sample per frame, and its path
    /// (docs/math.md §17).
    Usda,
}

/// The header of EuRoC files (docs/math.md §13).
pub const EUROC_HEADER: &str = "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []";

impl OutputFormat {
    /// All formats.
    pub const ALL: [OutputFormat; 8] = [
        Self::Csv,
        Self::Json,
        Self::Tum,
        Self::Euroc,
        Self::Mcap,
        Self::Glb,
        Self::Gltf,
        Self::Usda,
    ];

    /// The name used on command lines.
    pub fn name(self) -> &'static str {
        match self {
            Self::Csv => "csv",
            Self::Json => "json",
            Self::Tum => "tum",
            Self::Euroc => "euroc",
            Self::Glb => "glb",
            Self::Gltf => "gltf",
            Self::Mcap => "mcap",
            Self::Usda => "usda",
        }
    }

    /// Whether the format is binary (not for a terminal).
    pub fn is_binary(self) -> bool {
        matches!(self, Self::Glb | Self::Mcap)
    }

    /// The format a file name's extension asks for: `.csv`, `.json`, `.tum`/`.txt`,
    /// `.mcap`, `.glb`, `.gltf` or `.usda` (EuRoC files are `.csv` too: they are asked for by name, never
    /// by extension).
    pub fn from_path(path: &Path) -> Option<Self> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "csv" => Some(Self::Csv),
            "json" => Some(Self::Json),
            "tum" | "txt" => Some(Self::Tum),
            "glb" => Some(Self::Glb),
            "gltf" => Some(Self::Gltf),
            "mcap" => Some(Self::Mcap),
            "usda" => Some(Self::Usda),
            _ => None,
        }
    }
}

impl fmt::Display for OutputFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for OutputFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown output format `{s}`: choose csv, json, tum, euroc, glb, gltf or usda"
                )
            })
    }
}

/// What to write of a designed motion.
#[derive(Debug, Clone, Copy)]
pub struct Export<'a> {
    /// The motion and how it was made.
    pub design: &'a Design,
    /// Frames are written at `u = z / resolution`, `z = 0..=resolution`.
    pub resolution: usize,
    /// Append the linear and angular velocity to each frame.
    pub velocities: bool,
    /// `(tau_0, tau_m)` when the parameters came from timestamps: TUM and EuRoC
    /// timestamps become `tau_0 + u (tau_m - tau_0)` and velocities are per second.
    pub time_span: Option<TimeSpan>,
    /// The data's timestamps when the parameters came from them, for JSON: saved
    /// (`data_times`, in `time_unit`, exact) so that sampling the saved motion at times
    /// applies the gap rule of docs/math.md §8 under any limit. Left out unless they
    /// are one per data parameter and span [`Export::time_span`].
    pub data_times: Option<&'a Timestamps>,
    /// The fit's residuals, for JSON.
    pub residuals: Option<&'a Residuals>,
    /// The animation's length and axes, for glTF.
    pub gltf: GltfOptions,
}

/// How a motion becomes a glTF animation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GltfOptions {
    /// Seconds from `u = 0` to `u = 1` when the parameters are not times (with
    /// [`Export::time_span`] the key times are `tau - tau_0`).
    pub duration: f64,
    /// The world's up axis.
    pub up: UpAxis,
    /// Animate a camera instead of the axes body (docs/math.md §17).
    pub camera: Option<Camera>,
}

impl Default for GltfOptions {
    fn default() -> Self {
        Self {
            duration: DEFAULT_DURATION,
            up: UpAxis::default(),
            camera: None,
        }
    }
}

impl Export<'_> {
    /// The time of parameter `u` in seconds: `u` itself without a time span.
    fn seconds_at(&self, u: f64, buf: &mut Vec<u8>, num: &mut Num) {
        match self.time_span.map(|s| s.time_at(u)) {
            Some(Time::Nanoseconds(ns)) => {
                let mut text = String::new();
                ns_to_decimal_seconds(ns, &mut text);
                buf.extend_from_slice(text.as_bytes());
            }
            Some(Time::Seconds(s)) => num.put(buf, s),
            None => num.put(buf, u),
        }
    }

    /// The time of parameter `u` in integer nanoseconds, `tau_0 + round(u T)` in
    /// integers; a span in seconds is converted first (each end to the nanosecond of its
    /// shortest decimal). Without a span, `u` seconds.
    fn nanoseconds_at(&self, u: f64) -> i64 {
        match self.time_span {
            Some(span) => {
                let ns = TimeSpan {
                    first: span.first.to_unit(TimeUnit::Nanoseconds),
                    last: span.last.to_unit(TimeUnit::Nanoseconds),
                };
                ns.time_at(u).nanoseconds()
            }
            None => (u * 1e9).round() as i64,
        }
    }
}

/// The axes velocities and accelerations are written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Axes {
    /// The world frame: `t'`, `omega`, `t''`, `alpha` as they are.
    #[default]
    World,
    /// The body frame: `R^T` applied to all four (docs/math.md §9).
    Body,
}

impl Axes {
    /// Both, in the order the command line lists them.
    pub const ALL: [Axes; 2] = [Axes::World, Axes::Body];

    /// The name used on command lines: `world` or `body`.
    pub fn name(self) -> &'static str {
        match self {
            Axes::World => "world",
            Axes::Body => "body",
        }
    }
}

/// Where a motion is sampled beyond its resolution's grid, and what each frame carries
/// beyond [`Export`]'s pose and velocity.
#[derive(Debug, Clone, Copy, Default)]
pub struct Sampling<'a> {
    /// Append the linear acceleration `t''` of the origin and the angular acceleration
    /// `alpha` (per second squared with time parameters).
    pub accelerations: bool,
    /// The axes of the derivatives.
    pub axes: Axes,
    /// Sample at these times instead of `u = z / resolution`: rows carry their times
    /// (CSV's first column `t`, seconds; TUM seconds and EuRoC nanoseconds as written
    /// in the times' texts; glTF keys at `tau - tau_0`, which must then increase). Needs
    /// [`Export::time_span`].
    pub times: Option<&'a SampleTimes>,
    /// How the `resolution + 1` frames are spaced when there are no `times`: uniformly
    /// in `u`, or at equal arc length (docs/math.md §16; CSV's and JSON's `u` are then
    /// those parameters, glTF's and USD's keys at constant speed).
    pub spacing: Spacing,
}

/// Writes the sampled motion in `format`, as [`write_motion`] does, at the times and
/// with the derivatives `sampling` asks for.
///
/// ```
/// use motion_core::{Pose, design::{fit, FitOptions, Parametrization}};
/// use motion_io::{write_motion_with, Export, OutputFormat, Sampling, SampleTimes, TimeUnit, Timestamps};
/// let poses: Vec<Pose> = (0..4).map(|k| Pose::try_from_xyzw([0., 0., 0., 1.], [k as f64, 0., 0.]).unwrap()).collect();
/// let stamps = Timestamps::parse_texts(["10.0", "10.5", "11.0", "11.5"], TimeUnit::Seconds).unwrap();
/// let design = fit(&poses, Some(&stamps), &FitOptions { params: Parametrization::Time, ..Default::default() }).unwrap();
/// let span = stamps.span().unwrap();
/// let at = Timestamps::parse_texts(["10.50", "11.25"], TimeUnit::Seconds).unwrap();
/// let times = SampleTimes::at(&at, span, false).unwrap();
/// let export = Export { design: &design, resolution: 1, velocities: true, time_span: Some(span), data_times: None, residuals: None, gltf: Default::default() };
/// let sampling = Sampling { times: Some(&times), accelerations: true, ..Default::default() };
/// let mut out = Vec::new();
/// write_motion_with(OutputFormat::Tum, &export, &sampling, &mut out).unwrap();
/// let text = String::from_utf8(out).unwrap();
/// assert!(text.lines().nth(1).unwrap().starts_with("10.50 1.0 0.0 0.0 "));
/// ```
///
/// # Errors
/// As [`write_motion`]; [`MotionError::NeedsTimeParameters`] for times without a time
/// span; [`MotionError::InvalidTime`] for times that have no nanosecond form (EuRoC).
pub fn write_motion_with<W: Write + ?Sized>(
    format: OutputFormat,
    export: &Export,
    sampling: &Sampling,
    out: &mut W,
) -> Result<(), MotionError> {
    check_resolution(export.resolution)?;
    if sampling.times.is_some() && export.time_span.is_none() {
        return Err(MotionError::NeedsTimeParameters {
            what: "sampling at times",
        });
    }
    let rows = Rows::new(export, sampling, format)?;
    match format {
        OutputFormat::Csv => write_csv(&rows, out)?,
        OutputFormat::Tum => write_tum(&rows, out)?,
        OutputFormat::Euroc => write_euroc(&rows, out)?,
        OutputFormat::Json => write_json(&rows, out)?,
        OutputFormat::Glb => write_gltf_motion(export, sampling, GltfContainer::Glb, out)?,
        OutputFormat::Gltf => write_gltf_motion(export, sampling, GltfContainer::Gltf, out)?,
        OutputFormat::Mcap => {
            // the frames as EuRoC text first: exact (shortest round-trip numbers,
            // integer nanoseconds), and the one sampler that writes every format
            let mut text = Vec::new();
            write_euroc(&rows, &mut text)?;
            let frames = crate::parse_poses(&text, Some(InputFormat::Euroc))?;
            let options = crate::McapOptions::default();
            crate::write_mcap(&frames.poses, frames.timestamps.as_ref(), &options, out)?
        }
        OutputFormat::Usda => crate::usd::write_usda_motion(export, sampling, out)?,
    }
    out.flush()?;
    Ok(())
}

/// What the row writers need: the export, the sampling, and the times' texts in the
/// output's unit.
struct Rows<'a> {
    export: &'a Export<'a>,
    sampling: &'a Sampling<'a>,
    /// The times' texts: seconds, or nanoseconds for EuRoC.
    texts: Option<Timestamps>,
    /// The frames' parameters when they are not the grid `z / resolution`: the times'
    /// or those of equal arc length.
    parameters: Option<Vec<f64>>,
}

impl<'a> Rows<'a> {
    fn new(
        export: &'a Export<'a>,
        sampling: &'a Sampling<'a>,
        format: OutputFormat,
    ) -> Result<Self, MotionError> {
        let unit = match format {
            OutputFormat::Euroc | OutputFormat::Mcap => TimeUnit::Nanoseconds,
            _ => TimeUnit::Seconds,
        };
        let texts = sampling.times.map(|t| t.times_in(unit)).transpose()?;
        let parameters = match sampling.times {
            Some(t) => Some(t.parameters().to_vec()),
            None => spaced(export, sampling.spacing)?,
        };
        Ok(Self {
            export,
            sampling,
            texts,
            parameters,
        })
    }

    fn order(&self) -> DerivativeOrder {
        if self.sampling.accelerations {
            DerivativeOrder::Acceleration
        } else if self.export.velocities {
            DerivativeOrder::Velocity
        } else {
            DerivativeOrder::Pose
        }
    }

    /// Row `k`'s time, in seconds: the given text, else `tau_0 + u T`, else `u`.
    fn seconds(&self, k: usize, f: &Frame, buf: &mut Vec<u8>, num: &mut Num) {
        match &self.texts {
            Some(t) => buf.extend_from_slice(t.text(k).as_bytes()),
            None => self.export.seconds_at(f.u, buf, num),
        }
    }

    /// Row `k`'s time in integer nanoseconds.
    fn nanoseconds(&self, k: usize, f: &Frame, buf: &mut Vec<u8>) {
        match &self.texts {
            Some(t) => buf.extend_from_slice(t.text(k).as_bytes()),
            None => buf.extend_from_slice(
                itoa::Buffer::new()
                    .format(self.export.nanoseconds_at(f.u))
                    .as_bytes(),
            ),
        }
    }

    /// The derivative columns of a row, velocities then accelerations, as asked.
    fn derivatives(&self, f: &Frame, buf: &mut Vec<u8>, num: &mut Num) {
        let velocity = f.velocity.filter(|_| self.export.velocities);
        let vectors = velocity
            .map(|v| [v.linear, v.angular])
            .into_iter()
            .chain(f.acceleration.map(|a| [a.linear, a.angular]))
            .flatten();
        for v in vectors {
            for x in v.iter() {
                buf.push(b',');
                num.put(buf, *x);
            }
        }
    }
}

/// Writes the sampled motion in `format`.
///
/// ```
/// use motion_core::{Pose, design::{control_motion, ControlOptions}};
/// use motion_io::{write_motion, Export, OutputFormat};
/// let poses = [Pose::identity(), Pose::try_from_xyzw([0., 0., 0., 1.], [1., 0., 0.]).unwrap()];
/// let design = control_motion(&poses, &ControlOptions { degree: 1, ..Default::default() }).unwrap();
/// let export = Export { design: &design, resolution: 2, velocities: false, time_span: None, data_times: None, residuals: None, gltf: Default::default() };
/// let mut out = Vec::new();
/// write_motion(OutputFormat::Csv, &export, &mut out).unwrap();
/// let text = String::from_utf8(out).unwrap();
/// assert_eq!(text.lines().nth(2).unwrap(), "0.5,1.0,0.0,0.0,0.5,0.0,1.0,0.0,0.0,0.0,0.0,1.0,0.0,0.0,0.0,0.0,1.0");
/// ```
///
/// glTF formats write one animated body keyed at every frame, named and coloured after
/// the motion (`bspline` green, `dq` fits magenta, `polar` fits blue, as in the viewer);
/// velocities are not part of them.
///
/// # Errors
/// [`MotionError::InvalidResolution`], [`MotionError::InvalidDuration`] for a glTF
/// duration that is not positive and finite, [`MotionError::VanishingRealPart`] where
/// the motion has no rotation, the errors of [`write_gltf`], [`MotionError::Io`] when
/// writing fails (what was written before stays written: write to a temporary file to
/// keep outputs whole).
pub fn write_motion<W: Write + ?Sized>(
    format: OutputFormat,
    export: &Export,
    out: &mut W,
) -> Result<(), MotionError> {
    write_motion_with(format, export, &Sampling::default(), out)
}

fn write_csv<W: Write + ?Sized>(rows: &Rows, out: &mut W) -> Result<(), MotionError> {
    let mut header = String::from(if rows.texts.is_some() { "t" } else { "u" });
    for r in 0..4 {
        for c in 0..4 {
            header.push_str(&format!(",m{r}{c}"));
        }
    }
    if rows.export.velocities {
        header.push_str(",vx,vy,vz,wx,wy,wz");
    }
    if rows.sampling.accelerations {
        header.push_str(",ax,ay,az,alphax,alphay,alphaz");
    }
    header.push('\n');
    out.write_all(header.as_bytes())?;
    write_frames(rows, out, |k, f, buf, num| {
        match rows.texts {
            Some(_) => rows.seconds(k, f, buf, num),
            None => num.put(buf, f.u),
        }
        let m = f.pose.to_matrix();
        for r in 0..4 {
            for c in 0..4 {
                buf.push(b',');
                num.put(buf, m[(r, c)]);
            }
        }
        rows.derivatives(f, buf, num);
        buf.push(b'\n');
    })
}

fn write_tum<W: Write + ?Sized>(rows: &Rows, out: &mut W) -> Result<(), MotionError> {
    out.write_all(b"# timestamp tx ty tz qx qy qz qw\n")?;
    write_frames(rows, out, |k, f, buf, num| {
        rows.seconds(k, f, buf, num);
        for x in f
            .pose
            .translation()
            .iter()
            .chain(f.pose.rotation().coords.iter())
        {
            buf.push(b' ');
            num.put(buf, *x);
        }
        buf.push(b'\n');
    })
}

fn write_euroc<W: Write + ?Sized>(rows: &Rows, out: &mut W) -> Result<(), MotionError> {
    out.write_all(EUROC_HEADER.as_bytes())?;
    out.write_all(b"\n")?;
    write_frames(rows, out, |k, f, buf, num| {
        rows.nanoseconds(k, f, buf);
        euroc_fields(buf, num, &f.pose);
    })
}

/// `,px,py,pz,qw,qx,qy,qz` and the line's end.
fn euroc_fields(buf: &mut Vec<u8>, num: &mut Num, pose: &Pose) {
    let q = pose.rotation_xyzw();
    for x in pose.translation().iter().chain(&[q[3], q[0], q[1], q[2]]) {
        buf.push(b',');
        num.put(buf, *x);
    }
    buf.push(b'\n');
}

fn write_json<W: Write + ?Sized>(rows: &Rows, out: &mut W) -> Result<(), MotionError> {
    let export = rows.export;
    let design = export.design;
    let motion = &design.motion;
    let curve = motion.curve();
    let mut head = Vec::new();
    let num = &mut Num::default();
    head.extend_from_slice(
        format!(
            "{{\"version\":{MOTION_FILE_VERSION},\"mode\":\"{}\",\"method\":\"{}\",\"degree\":{},\"radius\":",
            design.mode,
            motion.method(),
            motion.degree()
        )
        .as_bytes(),
    );
    num.put(&mut head, motion.radius());
    if motion.is_closed() {
        // periodic knots, the last `degree` control points repeating the first
        head.extend_from_slice(b",\"closed\":true");
        if motion.closure() == Some(Closure::AntiPeriodic) {
            // the repeated control points are the first ones negated
            head.extend_from_slice(b",\"closure\":\"anti-periodic\"");
        }
    }
    head.extend_from_slice(b",\"knots\":");
    num.array(&mut head, curve.knots().as_slice());
    if let Some(params) = &design.params {
        head.extend_from_slice(b",\"params\":");
        num.array(&mut head, params);
    }
    if let Some(score) = &design.smoothing {
        // the weight used and its GCV score (null where undefined: an interpolation)
        head.extend_from_slice(b",\"smoothing\":{\"lambda\":");
        num.put(&mut head, score.lambda);
        head.extend_from_slice(b",\"gcv\":");
        match score.gcv {
            Some(gcv) => num.put(&mut head, gcv),
            None => head.extend_from_slice(b"null"),
        }
        head.push(b'}');
    }
    if let Some(span) = export.time_span {
        // in the input's unit, nanoseconds as exact integers
        head.extend_from_slice(b",\"time_span\":");
        num.times(&mut head, [span.first, span.last]);
        head.extend_from_slice(format!(",\"time_unit\":\"{}\"", span.unit()).as_bytes());
        // only times that read back: one per data parameter, from the span's first to last
        let fits = |d: &Timestamps| {
            design.params.as_ref().is_none_or(|p| p.len() == d.len()) && d.span() == Some(span)
        };
        let data = export.data_times.and_then(|d| d.to_unit(span.unit()).ok());
        if let Some(data) = data.filter(fits) {
            head.extend_from_slice(b",\"data_times\":");
            num.times(&mut head, data.iter());
        }
    }
    head.extend_from_slice(b",\"control_points\":[");
    for (i, p) in curve.control_points().iter().enumerate() {
        if i > 0 {
            head.push(b',');
        }
        num.array(&mut head, p.as_slice());
    }
    head.extend_from_slice(b"],\"weights\":");
    num.array(&mut head, curve.weights());
    if export.velocities || rows.sampling.accelerations {
        head.extend_from_slice(match rows.sampling.axes {
            Axes::World => b",\"derivative_axes\":\"world\"",
            Axes::Body => b",\"derivative_axes\":\"body\"",
        });
    }
    head.extend_from_slice(b",\"frames\":[");
    out.write_all(&head)?;
    write_frames(rows, out, |k, f, buf, num| {
        if k != 0 {
            buf.push(b',');
        }
        buf.extend_from_slice(b"{\"u\":");
        num.put(buf, f.u);
        if rows.texts.is_some() {
            // the time as given, a JSON number
            buf.extend_from_slice(b",\"t\":");
            rows.seconds(k, f, buf, num);
        }
        buf.extend_from_slice(b",\"matrix\":[");
        let m = f.pose.to_matrix();
        for r in 0..4 {
            if r > 0 {
                buf.push(b',');
            }
            num.array(buf, &[m[(r, 0)], m[(r, 1)], m[(r, 2)], m[(r, 3)]]);
        }
        buf.push(b']');
        if let Some(v) = f.velocity.filter(|_| export.velocities) {
            buf.extend_from_slice(b",\"velocity\":{\"linear\":");
            num.array(buf, v.linear.as_slice());
            buf.extend_from_slice(b",\"angular\":");
            num.array(buf, v.angular.as_slice());
            buf.push(b'}');
        }
        if let Some(a) = f.acceleration {
            buf.extend_from_slice(b",\"acceleration\":{\"linear\":");
            num.array(buf, a.linear.as_slice());
            buf.extend_from_slice(b",\"angular\":");
            num.array(buf, a.angular.as_slice());
            buf.push(b'}');
        }
        buf.push(b'}');
    })?;
    let mut tail = Vec::from(&b"]"[..]);
    if let Some(r) = export.residuals {
        tail.extend_from_slice(b",\"residuals\":{\"max_translation\":");
        num.put(&mut tail, r.max_translation());
        tail.extend_from_slice(b",\"rms_translation\":");
        num.put(&mut tail, r.rms_translation());
        tail.extend_from_slice(b",\"max_rotation_deg\":");
        num.put(&mut tail, r.max_rotation_deg());
        tail.extend_from_slice(b",\"rms_rotation_deg\":");
        num.put(&mut tail, r.rms_rotation_deg());
        tail.extend_from_slice(b",\"per_pose\":[");
        for (i, p) in r.per_pose.iter().enumerate() {
            if i > 0 {
                tail.push(b',');
            }
            tail.extend_from_slice(b"{\"translation\":");
            num.put(&mut tail, p.translation);
            tail.extend_from_slice(b",\"rotation_deg\":");
            num.put(&mut tail, p.rotation_deg);
            tail.push(b'}');
        }
        tail.extend_from_slice(b"]}");
    }
    tail.extend_from_slice(b"}\n");
    out.write_all(&tail)?;
    Ok(())
}

fn write_gltf_motion<W: Write + ?Sized>(
    export: &Export,
    sampling: &Sampling,
    container: GltfContainer,
    out: &mut W,
) -> Result<(), MotionError> {
    let duration = export.gltf.duration;
    if !(duration > 0.0 && duration.is_finite()) {
        return Err(MotionError::InvalidDuration { value: duration });
    }
    // key times tau - tau_0 = u (tau_m - tau_0), else u times the duration
    let span = match export.time_span {
        Some(span) => span.seconds(),
        None => duration,
    };
    if !(span > 0.0 && span.is_finite()) {
        return Err(MotionError::InvalidTimeSpan { seconds: span });
    }
    let motion = &export.design.motion;
    let keys = match (sampling.times, spaced(export, sampling.spacing)?) {
        // u = (tau - tau_0) / T, so the key is at u T seconds
        (Some(times), _) => {
            let us = times.parameters();
            AnimationKeys::at(motion, us, us.iter().map(|u| u * span).collect())?
        }
        // constant speed: key k at k T / N
        (None, Some(us)) => {
            let n = export.resolution as f64;
            let seconds = (0..us.len()).map(|k| k as f64 / n * span).collect();
            AnimationKeys::at(motion, &us, seconds)?
        }
        (None, None) => AnimationKeys::sample(motion, export.resolution, span)?,
    };
    let (mode, method) = (export.design.mode, export.design.motion.method());
    let name = format!("{mode} {method}");
    let body = keys.body(&name, motion_colour(mode, method));
    let scene = GltfScene {
        bodies: &[body],
        markers: &[],
        up: export.gltf.up,
        camera: export.gltf.camera,
    };
    write_gltf(&scene, container, out)
}

/// The parameters of the `resolution + 1` frames at equal arc length; `None` for the
/// uniform grid.
pub(crate) fn spaced(export: &Export, spacing: Spacing) -> Result<Option<Vec<f64>>, MotionError> {
    match spacing {
        Spacing::Uniform => Ok(None),
        Spacing::Arc => export
            .design
            .motion
            .spaced_parameters(export.resolution, spacing)
            .map(Some),
    }
}

/// The viewer's colour of a motion: the control-point motion green, fits magenta (dual
/// quaternions) or blue (polar).
pub(crate) fn motion_colour(mode: Mode, method: Method) -> [f32; 3] {
    match (mode, method) {
        (Mode::ControlPoints, _) => [0.1, 0.82, 0.5],
        (_, Method::DualQuat) => [0.94, 0.1, 0.86],
        (_, Method::Polar) => [0.16, 0.42, 1.0],
    }
}

/// Samples and formats frames chunk by chunk on all cores, writing them in order:
/// the grid `u = z / resolution` or the given times, derivatives per second with time
/// parameters and in the axes asked for. `row` gets each frame's index.
fn write_frames<W, F>(rows: &Rows, out: &mut W, row: F) -> Result<(), MotionError>
where
    W: Write + ?Sized,
    F: Fn(usize, &Frame, &mut Vec<u8>, &mut Num) + Sync,
{
    let export = rows.export;
    let times = rows.parameters.as_deref();
    let count = times.map_or(export.resolution + 1, <[f64]>::len);
    let batch = CHUNK * 4 * rayon::current_num_threads();
    let motion = &export.design.motion;
    let sampler = motion.sampler(count);
    let order = rows.order();
    let span = export.time_span.map(|s| s.seconds()).filter(|&s| s > 0.0);
    let body = rows.sampling.axes == Axes::Body;
    for start in (0..count).step_by(batch) {
        let ranges: Vec<Range<usize>> = (start..(start + batch).min(count))
            .step_by(CHUNK)
            .map(|s| s..(s + CHUNK).min(count))
            .collect();
        let chunks: Vec<Result<Vec<u8>, MotionError>> = ranges
            .into_par_iter()
            .map(|range| {
                let mut frames = Vec::with_capacity(range.len());
                match times {
                    Some(us) => sampler.frames_at(&us[range.clone()], order, &mut frames)?,
                    None => {
                        motion.sample_range(export.resolution, range.clone(), order, &mut frames)?
                    }
                }
                let mut buf = Vec::with_capacity(frames.len() * 400);
                let mut num = Num::default();
                for (k, f) in range.zip(&frames) {
                    let f = span.map_or(*f, |s| f.per_time(s));
                    let f = if body { f.in_body() } else { f };
                    row(k, &f, &mut buf, &mut num);
                }
                Ok(buf)
            })
            .collect();
        for chunk in chunks {
            out.write_all(&chunk?)?;
        }
    }
    Ok(())
}

/// Shortest round-trip formatting of floats.
#[derive(Default)]
struct Num(ryu::Buffer);

impl Num {
    #[inline]
    fn put(&mut self, buf: &mut Vec<u8>, v: f64) {
        // -0.0 and 0.0 are the same number to every reader of these files
        let v = if v == 0.0 { 0.0 } else { v };
        buf.extend_from_slice(self.0.format(v).as_bytes());
    }

    fn array(&mut self, buf: &mut Vec<u8>, values: &[f64]) {
        buf.push(b'[');
        for (i, v) in values.iter().enumerate() {
            if i > 0 {
                buf.push(b',');
            }
            self.put(buf, *v);
        }
        buf.push(b']');
    }

    /// A JSON array of times: seconds as [`Num::put`] writes them, nanoseconds as exact
    /// integers.
    fn times(&mut self, buf: &mut Vec<u8>, times: impl IntoIterator<Item = Time>) {
        buf.push(b'[');
        for (i, t) in times.into_iter().enumerate() {
            if i > 0 {
                buf.push(b',');
            }
            match t {
                Time::Seconds(s) => self.put(buf, s),
                Time::Nanoseconds(ns) => {
                    buf.extend_from_slice(itoa::Buffer::new().format(ns).as_bytes())
                }
            }
        }
        buf.push(b']');
    }
}

/// Writes poses in one of the input formats, so that they read back as they are.
/// TUM and EuRoC files take `timestamps` (their text unchanged in the format's own
/// unit, converted exactly otherwise), or the pose index when there are none; JSON
/// carries them, in seconds, when given; MCAP as [`write_mcap`](crate::write_mcap)
/// writes it, on its default topic and frame.
///
/// ```
/// use motion_core::Pose;
/// use motion_io::{parse_poses, write_poses, InputFormat, Timestamps};
/// let poses = vec![Pose::identity(), Pose::try_from_xyzw([0., 1., 0., 1.], [1., 2., 3.]).unwrap()];
/// let mut out = Vec::new();
/// write_poses(&poses, None, InputFormat::Seed, &mut out).unwrap();
/// let back = parse_poses(&out, None).unwrap().poses;
/// assert!(back.iter().zip(&poses).all(|(a, b)| a.approx_eq(b, 1e-15)));
///
/// let times = Timestamps::from_nanoseconds(vec![1_403_636_579_758_555_392, 1_403_636_579_763_555_584]);
/// let mut out = Vec::new();
/// write_poses(&poses, Some(&times), InputFormat::Euroc, &mut out).unwrap();
/// let text = String::from_utf8(out).unwrap();
/// assert_eq!(text.lines().nth(2).unwrap(), "1403636579763555584,1.0,2.0,3.0,0.7071067811865475,0.0,0.7071067811865475,0.0");
/// ```
///
/// # Errors
/// [`MotionError::TimestampCount`] unless there is one timestamp per pose,
/// [`MotionError::InvalidPose`] for a NaN or infinite translation (it would not read
/// back), [`MotionError::InvalidTime`] when times in seconds cannot be nanoseconds
/// (EuRoC: negative, or beyond i64), and [`MotionError::Io`] when writing fails.
pub fn write_poses<W: Write + ?Sized>(
    poses: &[Pose],
    timestamps: Option<&Timestamps>,
    format: InputFormat,
    out: &mut W,
) -> Result<(), MotionError> {
    check_writable(poses, timestamps)?;
    match format {
        InputFormat::Mcap => {
            return crate::bag::write_mcap(poses, timestamps, &Default::default(), out);
        }
        InputFormat::Rosbag2 | InputFormat::Rosbag1 => {
            return Err(MotionError::Bag(motion_core::BagProblem::NotWritten {
                format,
            }));
        }
        _ => {}
    }
    // the times in the format's own unit, texts kept
    let converted = match (timestamps, format.time_unit()) {
        (Some(t), Some(unit)) if t.unit() != unit => Some(t.to_unit(unit)?),
        _ => None,
    };
    let times = converted.as_ref().or(timestamps);
    let mut buf = Vec::with_capacity(poses.len() * 120);
    let num = &mut Num::default();
    let row = |buf: &mut Vec<u8>, num: &mut Num, values: &[f64], sep: u8| {
        for (i, v) in values.iter().enumerate() {
            if i > 0 {
                buf.push(sep);
            }
            num.put(buf, *v);
        }
        buf.push(b'\n');
    };
    match format {
        InputFormat::Seed => {
            for p in poses {
                row(&mut buf, num, &p.rotation_xyzw(), b' ');
            }
            for p in poses {
                let t = p.translation();
                row(&mut buf, num, &[t.x, t.y, t.z, 0.0], b' ');
            }
        }
        InputFormat::Tum => {
            buf.extend_from_slice(b"# timestamp tx ty tz qx qy qz qw\n");
            for (k, p) in poses.iter().enumerate() {
                match times {
                    Some(t) => buf.extend_from_slice(t.text(k).as_bytes()),
                    None => num.put(&mut buf, k as f64),
                }
                let (t, q) = (p.translation(), p.rotation_xyzw());
                buf.push(b' ');
                row(
                    &mut buf,
                    num,
                    &[t.x, t.y, t.z, q[0], q[1], q[2], q[3]],
                    b' ',
                );
            }
        }
        InputFormat::Euroc => {
            buf.extend_from_slice(EUROC_HEADER.as_bytes());
            buf.push(b'\n');
            for (k, p) in poses.iter().enumerate() {
                match times {
                    Some(t) => buf.extend_from_slice(t.text(k).as_bytes()),
                    None => buf.extend_from_slice(itoa::Buffer::new().format(k).as_bytes()),
                }
                euroc_fields(&mut buf, num, p);
            }
        }
        InputFormat::Kitti => {
            for p in poses {
                let m = p.to_matrix();
                let v: Vec<f64> = (0..3)
                    .flat_map(|r| (0..4).map(move |c| m[(r, c)]))
                    .collect();
                row(&mut buf, num, &v, b' ');
            }
        }
        InputFormat::Json => {
            buf.extend_from_slice(b"{\"poses\": [\n");
            for (k, p) in poses.iter().enumerate() {
                let t = p.translation();
                buf.extend_from_slice(b"  {\"rotation\": ");
                num.array(&mut buf, &p.rotation_xyzw());
                buf.extend_from_slice(b", \"translation\": ");
                num.array(&mut buf, &[t.x, t.y, t.z]);
                if let Some(t) = times.and_then(|t| t.get(k)) {
                    buf.extend_from_slice(b", \"time\": ");
                    num.put(&mut buf, t.as_seconds());
                }
                buf.extend_from_slice(if k + 1 < poses.len() { b"},\n" } else { b"}\n" });
            }
            buf.extend_from_slice(b"]}\n");
        }
        InputFormat::Mcap | InputFormat::Rosbag2 | InputFormat::Rosbag1 => {
            unreachable!("bags are written by write_mcap, or not at all, above")
        }
    }
    out.write_all(&buf)?;
    out.flush()?;
    Ok(())
}

/// Poses and timestamps that a pose file can hold: finite numbers, one time per pose.
fn check_writable(poses: &[Pose], timestamps: Option<&Timestamps>) -> Result<(), MotionError> {
    let invalid = |index, part| MotionError::InvalidPose {
        index,
        problem: PoseProblem::NonFinite { part },
    };
    if let Some(index) = poses
        .iter()
        .position(|p| !p.translation().iter().all(|v| v.is_finite()))
    {
        return Err(invalid(index, "translation"));
    }
    // Timestamps are finite by construction
    if let Some(t) = timestamps
        && t.len() != poses.len()
    {
        return Err(MotionError::TimestampCount {
            found: t.len(),
            poses: poses.len(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse_poses;
    use motion_core::design::{FitOptions, fit};

    fn poses() -> Vec<Pose> {
        (0..5)
            .map(|k| {
                let a = 0.4 * k as f64;
                Pose::try_from_xyzw(
                    [0.1 * a, 0., (a / 2.).sin(), (a / 2.).cos()],
                    [a.cos(), a.sin(), 0.2 * a],
                )
                .unwrap()
            })
            .collect()
    }

    fn export_to(format: OutputFormat, velocities: bool, resolution: usize) -> String {
        let poses = poses();
        let design = fit(&poses, None, &FitOptions::default()).unwrap();
        let residuals = design.residuals(&poses).unwrap().unwrap();
        let export = Export {
            design: &design,
            resolution,
            velocities,
            time_span: None,
            data_times: None,
            residuals: Some(&residuals),
            gltf: GltfOptions::default(),
        };
        let mut out = Vec::new();
        write_motion(format, &export, &mut out).unwrap();
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn csv_round_trips_full_precision() {
        let resolution = 3 * CHUNK + 5;
        let text = export_to(OutputFormat::Csv, true, resolution);
        let poses = poses();
        let design = fit(&poses, None, &FitOptions::default()).unwrap();
        let mut frames = Vec::new();
        design
            .motion
            .sample_range(
                resolution,
                0..resolution + 1,
                DerivativeOrder::Velocity,
                &mut frames,
            )
            .unwrap();
        let mut lines = text.lines();
        assert!(lines.next().unwrap().ends_with("m33,vx,vy,vz,wx,wy,wz"));
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), resolution + 1);
        // every number reads back to the very bits that were sampled
        let bits = |v: f64| {
            if v == 0.0 {
                0f64.to_bits()
            } else {
                v.to_bits()
            }
        };
        for (row, frame) in rows.iter().zip(&frames).step_by(97) {
            assert_eq!(row[0].to_bits(), frame.u.to_bits());
            let m = frame.pose.to_matrix();
            for r in 0..4 {
                for c in 0..4 {
                    assert_eq!(row[1 + 4 * r + c].to_bits(), bits(m[(r, c)]));
                }
            }
            let v = frame.velocity.unwrap();
            assert_eq!(row[17].to_bits(), bits(v.linear.x));
            assert_eq!(row[22].to_bits(), bits(v.angular.z));
        }
    }

    #[test]
    fn json_is_valid_and_complete() {
        let text = export_to(OutputFormat::Json, true, 10);
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["mode"], "interpolation");
        assert_eq!(v["method"], "dq");
        assert_eq!(v["degree"], 3);
        assert_eq!(v["control_points"].as_array().unwrap().len(), 5);
        assert_eq!(v["control_points"][0].as_array().unwrap().len(), 8);
        assert_eq!(v["knots"].as_array().unwrap().len(), 9);
        assert_eq!(v["params"].as_array().unwrap().len(), 5);
        assert_eq!(v["frames"].as_array().unwrap().len(), 11);
        assert_eq!(v["frames"][10]["u"], 1.0);
        assert_eq!(
            v["frames"][3]["matrix"][3],
            serde_json::json!([0.0, 0.0, 0.0, 1.0])
        );
        assert!(v["frames"][3]["velocity"]["angular"].is_array());
        assert!(v["residuals"]["max_translation"].as_f64().unwrap() < 1e-12);
        assert_eq!(v["residuals"]["per_pose"].as_array().unwrap().len(), 5);
    }

    #[test]
    fn json_carries_the_smoothing_weight_and_score() {
        let poses: Vec<Pose> = (0..12)
            .map(|k| {
                let a = 0.3 * k as f64 + 0.01 * (k % 3) as f64;
                Pose::try_from_xyzw([0., 0., (a / 2.).sin(), (a / 2.).cos()], [a, a * a, 0.])
                    .unwrap()
            })
            .collect();
        let json = |smoothing| {
            let options = FitOptions {
                smoothing,
                ..FitOptions::default()
            };
            let design = fit(&poses, None, &options).unwrap();
            let export = Export {
                design: &design,
                resolution: 2,
                velocities: false,
                time_span: None,
                data_times: None,
                residuals: None,
                gltf: GltfOptions::default(),
            };
            let mut out = Vec::new();
            write_motion(OutputFormat::Json, &export, &mut out).unwrap();
            let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
            (v, design.smoothing)
        };
        let (v, score) = json(Some(motion_core::design::Smoothing::Auto));
        let score = score.unwrap();
        assert_eq!(v["smoothing"]["lambda"].as_f64(), Some(score.lambda));
        assert_eq!(v["smoothing"]["gcv"].as_f64(), score.gcv);
        // lambda = 0 with as many control points interpolates: no score
        let (v, _) = json(Some(motion_core::design::Smoothing::Fixed(0.0)));
        assert_eq!(
            v["smoothing"],
            serde_json::json!({"lambda": 0.0, "gcv": null})
        );
        let (v, _) = json(None);
        assert!(v.get("smoothing").is_none());
    }

    #[test]
    fn tum_output_reads_back_as_poses() {
        let text = export_to(OutputFormat::Tum, false, 20);
        let back = parse_poses(text.as_bytes(), None).unwrap();
        assert_eq!(back.poses.len(), 21);
        assert_eq!(
            back.timestamps.as_ref().unwrap().get(20),
            Some(Time::Seconds(1.0))
        );
        assert!(back.poses[0].approx_eq(&poses()[0], 1e-15));
    }

    #[test]
    fn poses_round_trip_through_every_format() {
        let poses = poses();
        let values: Vec<f64> = (0..poses.len()).map(|k| 10.0 + k as f64 * 0.25).collect();
        let times = Timestamps::from_seconds(values.clone()).unwrap();
        for format in InputFormat::ALL {
            let mut out = Vec::new();
            if matches!(format, InputFormat::Rosbag2 | InputFormat::Rosbag1) {
                let e = write_poses(&poses, Some(&times), format, &mut out).unwrap_err();
                assert!(e.to_string().contains("bags are read, not written"), "{e}");
                assert!(out.is_empty(), "{format}");
                continue;
            }
            write_poses(&poses, Some(&times), format, &mut out).unwrap();
            let back = parse_poses(&out, None).unwrap();
            assert_eq!(back.format, format);
            for (a, b) in back.poses.iter().zip(&poses) {
                assert!(a.approx_eq(b, 1e-12), "{format}");
            }
            let back_times = back.timestamps.map(|t| t.to_seconds());
            match format {
                InputFormat::Tum | InputFormat::Json | InputFormat::Euroc | InputFormat::Mcap => {
                    assert_eq!(back_times.as_deref(), Some(&values[..]), "{format}")
                }
                _ => assert_eq!(back_times, None),
            }
        }
    }

    #[test]
    fn output_format_from_extension() {
        assert_eq!(
            OutputFormat::from_path(Path::new("a/b.JSON")),
            Some(OutputFormat::Json)
        );
        assert_eq!(
            OutputFormat::from_path(Path::new("b.csv")),
            Some(OutputFormat::Csv)
        );
        assert_eq!(
            OutputFormat::from_path(Path::new("b.tum")),
            Some(OutputFormat::Tum)
        );
        assert_eq!(OutputFormat::from_path(Path::new("b")), None);
    }
}
