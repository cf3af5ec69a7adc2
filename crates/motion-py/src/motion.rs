//! `Motion`: a designed motion, sampled to numpy arrays.

use std::io::Write;
use std::path::Path;
use std::sync::OnceLock;

use motion_core::arc::Spacing;
use motion_core::design::{Design, Residuals};
use motion_core::gaps::{Gaps, MaxGap};
use motion_core::imu::{DEFAULT_GRAVITY, ImuNoise, ImuOptions, simulate};
use motion_core::nalgebra::Vector3;
use motion_core::{DEFAULT_RESOLUTION, DerivativeOrder, Frame, Pose};
use motion_io::{
    Camera, CameraConvention, DEFAULT_FOV, Export, GltfOptions, OutputFormat, SampleTimes,
    Sampling, TimeSpan, Timestamps, parse_motion, write_motion_with,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::array::{self, vector};
use crate::error::{at, core, error};

/// The data poses of a fit (for its residuals, computed on first use) or its
/// residuals as given.
#[derive(Debug)]
pub struct Fitted {
    poses: Vec<Pose>,
    residuals: OnceLock<Option<Residuals>>,
}

impl Fitted {
    /// The poses a fit was made from, with the residuals when the fit computed them.
    pub fn new(poses: Vec<Pose>, residuals: Option<Residuals>) -> Self {
        let cell = OnceLock::new();
        if let Some(r) = residuals {
            let _ = cell.set(Some(r));
        }
        Self {
            poses,
            residuals: cell,
        }
    }

    /// Residuals known (or known to be none) without poses.
    fn given(residuals: Option<Residuals>) -> Self {
        let cell = OnceLock::new();
        let _ = cell.set(residuals);
        Self {
            poses: Vec::new(),
            residuals: cell,
        }
    }

    /// No data poses: the poses were control points.
    pub fn none() -> Self {
        Self::given(None)
    }
}

/// A rational B-spline rigid-body motion, made by `fit`, `bspline`,
/// `Motion.from_json` or `refine`. Immutable; safe to share between threads.
///
/// The curve parameter `u` runs over `[0, 1]`; with time parameters
/// (`params="time"`), `u = (tau - tau_0) / (tau_m - tau_0)` and velocities are per
/// second, as in the CLI's output.
///
/// >>> import numpy as np, rational_motion as rm
/// >>> m = rm.fit((np.array([[0, 0, 0, 1.0]] * 3), np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0.0]])), degree=2)
/// >>> m.degree, m.method, m.mode
/// (2, 'dq', 'interpolation')
/// >>> m.velocities(4)[:, 0].round(6).tolist()
/// [2.0, 2.0, 2.0, 2.0, 2.0]
#[derive(Debug)]
#[pyclass(frozen, module = "rational_motion")]
pub struct Motion {
    design: Design,
    time_span: Option<TimeSpan>,
    /// The data's times, for the gap rule (fits with time parameters; saved motions
    /// that record them).
    data_times: Option<Timestamps>,
    fitted: Fitted,
    notes: Vec<String>,
}

impl Motion {
    /// The Python object of a design.
    pub fn new(
        design: Design,
        time_span: Option<TimeSpan>,
        data_times: Option<Timestamps>,
        fitted: Fitted,
        notes: Vec<String>,
    ) -> Self {
        Self {
            design,
            time_span,
            data_times,
            fitted,
            notes,
        }
    }

    /// The residuals, computed on first use for fits.
    fn residuals_value(&self, py: Python<'_>) -> PyResult<Option<&Residuals>> {
        if let Some(r) = self.fitted.residuals.get() {
            return Ok(r.as_ref());
        }
        let computed = py
            .detach(|| self.design.residuals(&self.fitted.poses).transpose())
            .map_err(core)?;
        Ok(self.fitted.residuals.get_or_init(|| computed).as_ref())
    }

    /// The curve parameters of `u`, of `times`, or of the sampling at `resolution`
    /// spaced as `spacing` says (which only the last one takes).
    fn parameters(
        &self,
        py: Python<'_>,
        resolution: usize,
        u: Option<&Bound<'_, PyAny>>,
        times: Option<&Bound<'_, PyAny>>,
        max_gap: Option<f64>,
        spacing: Spacing,
    ) -> PyResult<Vec<f64>> {
        if spacing != Spacing::Uniform && (u.is_some() || times.is_some()) {
            return Err(at(
                "spacing",
                "spaces the frames of a resolution; leave it out with u or times",
            ));
        }
        match (u, times) {
            (Some(_), Some(_)) => Err(error("give u or times, not both")),
            (Some(u), None) => Ok(vector(u, "u")?.0),
            (None, Some(t)) => self.times_to_u(t, "times", max_gap),
            (None, None) => {
                motion_core::check_resolution(resolution).map_err(core)?;
                py.detach(|| self.design.motion.spaced_parameters(resolution, spacing))
                    .map_err(spaced)
            }
        }
    }

    /// Times in seconds to curve parameters, through the fit's time span; times in
    /// gaps of the data (longer than `max_gap` seconds, default ten median steps)
    /// refused as times outside are.
    fn times_to_u(
        &self,
        times: &Bound<'_, PyAny>,
        what: &str,
        max_gap: Option<f64>,
    ) -> PyResult<Vec<f64>> {
        let rule = MaxGap::from_option(max_gap).map_err(|e| at("max_gap", e))?;
        let span = self.time_span.ok_or_else(|| {
            at(
                what,
                "the motion's parameters are not times: fit timestamped poses with params=\"time\" (the default with times)",
            )
        })?;
        let (seconds, _) = vector(times, what)?;
        let times = Timestamps::from_seconds(seconds).map_err(|e| at(what, e))?;
        // the CLI's --at: the data parameters' own formula, times outside refused
        let mut sampled = SampleTimes::at(&times, span, false).map_err(|e| at(what, e))?;
        if let Some(data) = &self.data_times {
            sampled = sampled
                .excluding_gaps(&Gaps::of(data, rule), false)
                .map_err(|e| at(what, e))?;
        }
        Ok(sampled.parameters().to_vec())
    }

    /// Frames at `us` with the derivatives `order` asks for, without the GIL.
    fn frames(&self, py: Python<'_>, us: &[f64], order: DerivativeOrder) -> PyResult<Vec<Frame>> {
        let mut frames = Vec::new();
        py.detach(|| self.design.motion.sample_at(us, order, &mut frames))
            .map_err(core)?;
        Ok(frames)
    }

    /// Seconds per unit `u` inverted, as the CLI scales velocities.
    fn per_second(&self) -> f64 {
        match self.time_span.map(|s| s.seconds()) {
            Some(seconds) if seconds > 0.0 => 1.0 / seconds,
            _ => 1.0,
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn derivatives<'py>(
        &self,
        py: Python<'py>,
        resolution: usize,
        u: Option<&Bound<'py, PyAny>>,
        times: Option<&Bound<'py, PyAny>>,
        frame: &str,
        order: DerivativeOrder,
        max_gap: Option<f64>,
        spacing: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let spacing = spacing_named(spacing)?;
        let body = match frame {
            "world" => false,
            "body" => true,
            other => {
                return Err(at(
                    "frame",
                    format!("unknown frame `{other}`: choose world or body"),
                ));
            }
        };
        let us = self.parameters(py, resolution, u, times, max_gap, spacing)?;
        let frames = self.frames(py, &us, order)?;
        let scale = self.per_second();
        let mut values = Vec::with_capacity(6 * frames.len());
        for f in frames {
            let f = if body { f.in_body() } else { f };
            let (linear, angular, s) = match order {
                DerivativeOrder::Acceleration => {
                    let a = f.acceleration.unwrap_or_default();
                    (a.linear, a.angular, scale * scale)
                }
                _ => {
                    let v = f.velocity.unwrap_or_default();
                    (v.linear, v.angular, scale)
                }
            };
            values.extend(linear.iter().chain(angular.iter()).map(|x| x * s));
        }
        array::table(py, values, 6)
    }

    fn export<'a>(
        &'a self,
        py: Python<'_>,
        resolution: usize,
        velocities: bool,
        gltf: GltfOptions,
    ) -> PyResult<Export<'a>> {
        Ok(Export {
            design: &self.design,
            resolution,
            velocities,
            time_span: self.time_span,
            data_times: self.data_times.as_ref(),
            residuals: self.residuals_value(py)?,
            gltf,
        })
    }
}

/// The spacing named as motion-cli's `--spacing` names it.
fn spacing_named(name: &str) -> PyResult<Spacing> {
    Spacing::ALL
        .into_iter()
        .find(|s| s.name() == name)
        .ok_or_else(|| {
            at(
                "spacing",
                format!("unknown spacing `{name}`: choose uniform or arc"),
            )
        })
}

/// An error of spacing frames: the arc length's placed at `spacing`, the others as
/// the CLI places them.
fn spaced(e: motion_core::MotionError) -> PyErr {
    match e {
        e @ motion_core::MotionError::NoArcLength { .. } => at("spacing=\"arc\"", e),
        e => core(e),
    }
}

/// The camera of `write`'s `camera` and `fov`, for a format that animates one.
fn camera_of(
    format: OutputFormat,
    camera: Option<&str>,
    fov: Option<f64>,
) -> PyResult<Option<Camera>> {
    let Some(name) = camera else {
        return match fov {
            Some(_) => Err(at(
                "fov",
                "is the camera's field of view: give camera=\"opencv\" or \"opengl\" too",
            )),
            None => Ok(None),
        };
    };
    let convention = CameraConvention::ALL
        .into_iter()
        .find(|c| c.name() == name)
        .ok_or_else(|| {
            at(
                "camera",
                format!("unknown camera `{name}`: choose opencv or opengl"),
            )
        })?;
    if !matches!(
        format,
        OutputFormat::Glb | OutputFormat::Gltf | OutputFormat::Usda
    ) {
        return Err(at(
            "camera",
            format!("{format} output has no camera; use format=\"glb\", \"gltf\" or \"usda\""),
        ));
    }
    Camera::try_new(convention, fov.unwrap_or(DEFAULT_FOV))
        .map(Some)
        .map_err(|e| at("fov", e))
}

#[pymethods]
impl Motion {
    fn __repr__(&self) -> String {
        format!(
            "Motion({}, degree={}, method={:?}, control_points={})",
            self.design.mode.name(),
            self.design.motion.degree(),
            self.design.motion.method().name(),
            self.design.motion.curve().control_points().len()
        )
    }

    /// The `resolution + 1` frames at `u = 0, 1/resolution, .., 1` as 4x4 matrices,
    /// `(resolution + 1, 4, 4)` (the CLI's `--resolution`); `spacing="arc"` puts them
    /// at equal arc length along the path instead, from `u = 0` to `u = 1` (constant
    /// speed, the CLI's `--spacing arc`; equal rotation angle for a motion that only
    /// turns).
    ///
    /// >>> import numpy as np, rational_motion as rm
    /// >>> m = rm.bspline((np.array([[0, 0, 0, 1.0]] * 3), np.array([[0, 0, 0], [2, 0, 0], [3, 0, 0.0]])), degree=2, radius=1.0)
    /// >>> m.sample(3, spacing="arc")[:, 0, 3].round(12).tolist()
    /// [0.0, 1.0, 2.0, 3.0]
    #[pyo3(signature = (resolution=DEFAULT_RESOLUTION, *, spacing="uniform"))]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        resolution: usize,
        spacing: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let ms = match spacing_named(spacing)? {
            Spacing::Uniform => py
                .detach(|| self.design.motion.sample(resolution))
                .map_err(core)?,
            arc => {
                let us = self.parameters(py, resolution, None, None, None, arc)?;
                let frames = self.frames(py, &us, DerivativeOrder::Pose)?;
                frames.iter().map(|f| f.pose.to_matrix()).collect()
            }
        };
        array::matrices(py, &ms)
    }

    /// The matrix at parameter `u` in `[0, 1]`: `(4, 4)` for a number, `(k, 4, 4)` for
    /// an array of parameters.
    fn at<'py>(&self, py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (us, scalar) = vector(u, "u")?;
        let frames = self.frames(py, &us, DerivativeOrder::Pose)?;
        let ms: Vec<_> = frames.iter().map(|f| f.pose.to_matrix()).collect();
        let out = array::matrices(py, &ms)?;
        if scalar { out.get_item(0) } else { Ok(out) }
    }

    /// The matrices at times in seconds (`(k, 4, 4)`), for motions fitted with time
    /// parameters. A time in a gap of the data (a step between two data times longer
    /// than `max_gap` seconds, default ten median steps; `math.inf` allows every gap)
    /// is refused as a time outside the data's times is: the motion only bridges it.
    ///
    /// >>> import numpy as np, rational_motion as rm
    /// >>> t = np.array([0, 1, 2, 3, 15, 16.0])
    /// >>> m = rm.fit((np.array([[0, 0, 0, 1.0]] * 6), np.c_[t, 0 * t, 0 * t]), times=t, degree=1)
    /// >>> float(m.at_times([2.5])[0, 0, 3].round(6))
    /// 2.5
    /// >>> m.at_times([9.0])
    /// Traceback (most recent call last):
    /// ...
    /// rational_motion.MotionError: times: time 9.0 is in a gap of the data: 12 s between its times 3.0 and 15.0 (poses 3 and 4), longer than 10 median steps (10 s) (1 of 1 times are in gaps): the motion only bridges a gap; drop those times, clip them (--clip), or allow longer gaps (--max-gap S, or --max-gap inf)
    /// >>> float(m.at_times([9.0], max_gap=float("inf"))[0, 0, 3].round(6))
    /// 9.0
    #[pyo3(signature = (times, *, max_gap=None))]
    fn at_times<'py>(
        &self,
        py: Python<'py>,
        times: &Bound<'py, PyAny>,
        max_gap: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let us = self.times_to_u(times, "times", max_gap)?;
        let frames = self.frames(py, &us, DerivativeOrder::Pose)?;
        let ms: Vec<_> = frames.iter().map(|f| f.pose.to_matrix()).collect();
        array::matrices(py, &ms)
    }

    /// Velocities `vx vy vz wx wy wz` (body origin, angular), `(k, 6)`, per unit `u`
    /// or per second with time parameters (the CLI's `--velocities`); at the sampling
    /// `resolution`, at parameters `u`, or at `times` (seconds); `frame="body"` gives
    /// them in the body frame (`R^T v`, `R^T omega`); `max_gap` as `at_times`.
    #[pyo3(signature = (resolution=DEFAULT_RESOLUTION, *, u=None, times=None, frame="world", max_gap=None, spacing="uniform"))]
    #[allow(clippy::too_many_arguments)] // one per Python keyword
    fn velocities<'py>(
        &self,
        py: Python<'py>,
        resolution: usize,
        u: Option<&Bound<'py, PyAny>>,
        times: Option<&Bound<'py, PyAny>>,
        frame: &str,
        max_gap: Option<f64>,
        spacing: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let order = DerivativeOrder::Velocity;
        self.derivatives(py, resolution, u, times, frame, order, max_gap, spacing)
    }

    /// Accelerations `ax ay az alphax alphay alphaz` (`t''` of the body origin, angular
    /// acceleration), `(k, 6)`, per unit `u` squared or per second squared with time
    /// parameters; arguments as `velocities`.
    #[pyo3(signature = (resolution=DEFAULT_RESOLUTION, *, u=None, times=None, frame="world", max_gap=None, spacing="uniform"))]
    #[allow(clippy::too_many_arguments)] // one per Python keyword
    fn accelerations<'py>(
        &self,
        py: Python<'py>,
        resolution: usize,
        u: Option<&Bound<'py, PyAny>>,
        times: Option<&Bound<'py, PyAny>>,
        frame: &str,
        max_gap: Option<f64>,
        spacing: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let order = DerivativeOrder::Acceleration;
        self.derivatives(py, resolution, u, times, frame, order, max_gap, spacing)
    }

    /// Synthetic IMU readings at `times` (seconds, increasing), `(k, 6)`: gyroscope
    /// `wx wy wz` (rad/s) then accelerometer `ax ay az` (m/s^2) in the body frame,
    /// EuRoC's `imu0` column order. `gravity` in the world frame (default
    /// `(0, 0, -9.81)`); `noise` Kalibr's `(sigma_g, sigma_a, sigma_bg, sigma_ba)`;
    /// `seed` the noise's. Needs time parameters, or `duration` (seconds from `u = 0`
    /// to `u = 1`, with `times` from 0). With time parameters, `max_gap` as
    /// `at_times`.
    #[pyo3(signature = (times, *, gravity=None, noise=None, seed=0, duration=None, max_gap=None))]
    #[allow(clippy::too_many_arguments)] // one per Python keyword
    fn imu<'py>(
        &self,
        py: Python<'py>,
        times: &Bound<'py, PyAny>,
        gravity: Option<&Bound<'py, PyAny>>,
        noise: Option<&Bound<'py, PyAny>>,
        seed: u64,
        duration: Option<f64>,
        max_gap: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (us, span) = match (self.time_span, duration) {
            (Some(_), Some(_)) => {
                return Err(at(
                    "duration",
                    "the motion's parameters are times already: leave duration out",
                ));
            }
            (Some(s), None) => (self.times_to_u(times, "times", max_gap)?, s.seconds()),
            (None, Some(d)) => {
                let (seconds, _) = vector(times, "times")?;
                (seconds.iter().map(|s| s / d).collect(), d)
            }
            (None, None) => {
                return Err(at(
                    "times",
                    "the motion's parameters are not times: give duration (seconds from u = 0 to 1) or fit with params=\"time\"",
                ));
            }
        };
        let gravity = match gravity {
            Some(g) => {
                let (g, _) = vector(g, "gravity")?;
                let [x, y, z] = g[..] else {
                    return Err(at("gravity", "give three numbers (gx, gy, gz)"));
                };
                Vector3::new(x, y, z)
            }
            None => Vector3::from(DEFAULT_GRAVITY),
        };
        let noise = noise
            .map(|n| -> PyResult<ImuNoise> {
                let (n, _) = vector(n, "noise")?;
                let [a, b, c, d] = n[..] else {
                    return Err(at(
                        "noise",
                        "give four numbers (sigma_g, sigma_a, sigma_bg, sigma_ba)",
                    ));
                };
                ImuNoise::try_new([a, b, c, d]).map_err(|e| at("noise", e))
            })
            .transpose()?;
        let options = ImuOptions {
            gravity,
            noise,
            seed,
        };
        let readings = py
            .detach(|| simulate(&self.design.motion, &us, span, &options))
            .map_err(core)?;
        let values = readings
            .iter()
            .flat_map(|r| {
                r.gyro
                    .iter()
                    .chain(r.accel.iter())
                    .copied()
                    .collect::<Vec<_>>()
            })
            .collect();
        array::table(py, values, 6)
    }

    /// The same motion with the knots `insert` (values in `(0, 1)`) inserted: one more
    /// control point per value, every frame the same to rounding. A closed loop stays
    /// closed, each value a new breakpoint (its knots are simple: not one it has).
    #[pyo3(signature = (insert))]
    fn refine(&self, py: Python<'_>, insert: &Bound<'_, PyAny>) -> PyResult<Motion> {
        let (values, _) = vector(insert, "insert")?;
        let motion = py
            .detach(|| self.design.motion.insert_knots(&values))
            .map_err(|e| at("insert", e))?;
        let residuals = self.residuals_value(py)?.cloned();
        Ok(Motion {
            design: Design {
                motion,
                ..self.design.clone()
            },
            time_span: self.time_span,
            data_times: self.data_times.clone(),
            fitted: Fitted::given(residuals),
            notes: Vec::new(),
        })
    }

    /// The degree of the B-spline.
    #[getter]
    fn degree(&self) -> usize {
        self.design.motion.degree()
    }

    /// Whether the motion is a closed loop: periodic knots, the last `degree` control
    /// points repeating the first (negated on a loop whose orientation turns once
    /// round: the same poses), the frame at `u = 1` the frame at `u = 0`.
    #[getter]
    fn closed(&self) -> bool {
        self.design.motion.is_closed()
    }

    /// The image space: `"dq"` or `"polar"`.
    #[getter]
    fn method(&self) -> &'static str {
        self.design.motion.method().name()
    }

    /// The job that made it: `"interpolation"`, `"approximation"` or `"bspline"`.
    #[getter]
    fn mode(&self) -> &'static str {
        self.design.mode.name()
    }

    /// The hyperspherical radius in effect.
    #[getter]
    fn radius(&self) -> f64 {
        self.design.motion.radius()
    }

    /// The clamped knot vector, `(n + p + 1,)`.
    #[getter]
    fn knots<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let k = self.design.motion.curve().knots().as_slice().to_vec();
        let n = k.len();
        array::array(py, k, &[n])
    }

    /// The control points in image-space coordinates, `(n, 8)`.
    #[getter]
    fn control_points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let values = self
            .design
            .motion
            .curve()
            .control_points()
            .iter()
            .flat_map(|p| p.iter().copied().collect::<Vec<_>>())
            .collect();
        array::table(py, values, 8)
    }

    /// The weights of the control points, `(n,)`.
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let w = self.design.motion.curve().weights().to_vec();
        let n = w.len();
        array::array(py, w, &[n])
    }

    /// The data parameters of the poses, `(N,)`, for fits; `None` otherwise.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.design
            .params
            .as_ref()
            .map(|p| array::array(py, p.clone(), &[p.len()]))
            .transpose()
    }

    /// Per-pose residuals of a fit, `(N, 2)`: translation error and rotation error in
    /// degrees at the data parameters; `None` for the control-point motion.
    #[getter]
    fn residuals<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let Some(r) = self.residuals_value(py)? else {
            return Ok(None);
        };
        let values = r
            .per_pose
            .iter()
            .flat_map(|r| [r.translation, r.rotation_deg])
            .collect();
        array::table(py, values, 2).map(Some)
    }

    /// The smoothing of a smoothed fit (`smooth=`): a dict with `lambda`, `gcv`
    /// (`None` where undefined), `rss`, `trace` (`tr H`) and `data_terms`; `None` for
    /// fits without smoothing and the control-point motion.
    #[getter]
    fn smoothing<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(s) = &self.design.smoothing else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("lambda", s.lambda)?;
        d.set_item("gcv", s.gcv)?;
        d.set_item("rss", s.rss)?;
        d.set_item("trace", s.trace)?;
        d.set_item("data_terms", s.data_terms)?;
        Ok(Some(d))
    }

    /// Indices of the poses whose quaternion sign hemisphere alignment flipped.
    #[getter]
    fn flipped(&self) -> Vec<usize> {
        self.design.flipped.clone()
    }

    /// The notes the CLI prints for the options chosen (such as a lower default
    /// degree for few poses).
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.notes.clone()
    }

    /// `(tau_0, tau_m)` in seconds when the parameters are times, else `None`.
    #[getter]
    fn time_span(&self) -> Option<(f64, f64)> {
        self.time_span
            .map(|s| (s.first.as_seconds(), s.last.as_seconds()))
    }

    /// The CLI's motion JSON (`-o motion.json`): the design, its frames at
    /// `resolution` (spaced as `sample`'s `spacing`) and, for fits, the residuals.
    /// `Motion.from_json` reads it back bit for bit.
    #[pyo3(signature = (resolution=DEFAULT_RESOLUTION, *, velocities=false, spacing="uniform"))]
    fn to_json(
        &self,
        py: Python<'_>,
        resolution: usize,
        velocities: bool,
        spacing: &str,
    ) -> PyResult<String> {
        let sampling = Sampling {
            spacing: spacing_named(spacing)?,
            ..Sampling::default()
        };
        let export = self.export(py, resolution, velocities, GltfOptions::default())?;
        let mut out = Vec::new();
        py.detach(|| write_motion_with(OutputFormat::Json, &export, &sampling, &mut out))
            .map_err(spaced)?;
        String::from_utf8(out).map_err(|e| error(e.to_string()))
    }

    /// A motion from the CLI's motion JSON (what `to_json` and `motion-cli fit -o
    /// x.json` write).
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<Motion> {
        let saved = py
            .detach(|| parse_motion(text.as_bytes()))
            .map_err(|e| crate::error::in_file(e, "motion JSON"))?;
        Ok(Motion {
            design: saved.design,
            time_span: saved.time_span,
            data_times: saved.data_times,
            fitted: Fitted::given(saved.residuals),
            notes: Vec::new(),
        })
    }

    /// Writes the sampled motion as the CLI's `-o` does: `format` `"csv"`, `"json"`,
    /// `"tum"`, `"euroc"`, `"mcap"`, `"glb"`, `"gltf"` or `"usda"` (default: from the
    /// extension, else CSV), `resolution` steps spaced as `sample`'s `spacing`,
    /// `velocities` columns; glTF and USD animate over `duration` seconds without time
    /// parameters (`--duration`) and, with `camera` (`"opencv"`: looking along the
    /// body's `+z`, `-y` up; `"opengl"`: along `-z`, `+y` up), a camera of vertical
    /// field of view `fov` degrees in `(0, 180)` instead of the axes. Atomically.
    #[pyo3(signature = (path, *, format=None, resolution=DEFAULT_RESOLUTION, velocities=false, spacing="uniform", camera=None, fov=None, duration=motion_io::DEFAULT_DURATION))]
    #[allow(clippy::too_many_arguments)] // one per Python keyword
    fn write(
        &self,
        py: Python<'_>,
        path: std::path::PathBuf,
        format: Option<&str>,
        resolution: usize,
        velocities: bool,
        spacing: &str,
        camera: Option<&str>,
        fov: Option<f64>,
        duration: f64,
    ) -> PyResult<()> {
        let format = match format {
            Some(f) => f.parse::<OutputFormat>().map_err(|e| at("format", e))?,
            None => OutputFormat::from_path(&path).unwrap_or(OutputFormat::Csv),
        };
        if velocities
            && matches!(
                format,
                OutputFormat::Tum | OutputFormat::Euroc | OutputFormat::Mcap
            )
        {
            return Err(at(
                "velocities",
                format!(
                    "{} output has no velocity columns; use format=\"csv\" or \"json\"",
                    match format {
                        OutputFormat::Tum => "TUM",
                        OutputFormat::Euroc => "EuRoC",
                        _ => "MCAP (PoseStamped)",
                    }
                ),
            ));
        }
        let sampling = Sampling {
            spacing: spacing_named(spacing)?,
            ..Sampling::default()
        };
        let gltf = GltfOptions {
            duration,
            camera: camera_of(format, camera, fov)?,
            ..GltfOptions::default()
        };
        let export = self.export(py, resolution, velocities, gltf)?;
        write_atomically(py, &path, |w| {
            write_motion_with(format, &export, &sampling, w).map_err(spaced)
        })
    }
}

/// Writes `path` through a temporary file beside it, renamed into place when `write`
/// succeeds (no partial output), without the GIL.
pub fn write_atomically(
    py: Python<'_>,
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> PyResult<()> + Send,
) -> PyResult<()> {
    let name = path.display().to_string();
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    py.detach(|| {
        let io = |e: std::io::Error| error(format!("{name}: {e}"));
        let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(io)?;
        {
            let mut w = std::io::BufWriter::new(tmp.as_file_mut());
            write(&mut w)?;
            w.flush().map_err(io)?;
        }
        tmp.persist(path).map_err(|e| io(e.error))?;
        Ok(())
    })
}
