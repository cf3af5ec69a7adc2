//! glTF 2.0 scenes of animated bodies: `.glb` (binary) or `.gltf` (JSON with the buffer
//! embedded as a base64 data URI), docs/math.md §13.
//!
//! Each motion is one node carrying a small body mesh (the three axes, x red, y green,
//! z blue, and a hub in the motion's colour) with one animation of two channels,
//! `translation` and `rotation`, `LINEAR` samplers keyed at every sampled frame; the
//! path of its origin is a static `LINE_STRIP` beside it. Data poses may ride along as
//! static markers. Everything is written in glTF's y-up axes by [`UpAxis`]: a pose `M`
//! becomes `G M G^T`, the body mesh's vertices `G v`.

use std::io::Write;

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use rayon::prelude::*;
use serde_json::{Value, json};

use crate::UpAxis;
use motion_core::{DerivativeOrder, Motion, MotionError, Pose, check_resolution};

/// The default length of an animation without time parameters, in seconds.
pub const DEFAULT_DURATION: f64 = 5.0;

/// Colours of the body axes, x red, y green, z blue (gamma-space RGB, as the viewer's).
pub const AXIS_COLOURS: [[f32; 3]; 3] = [[0.92, 0.22, 0.2], [0.3, 0.82, 0.25], [0.3, 0.52, 0.95]];

/// The body axes are this fraction of the diagonal of the box around every position.
const AXES_FRACTION: f64 = 0.08;

/// The two containers of a glTF asset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GltfContainer {
    /// `.glb`: a binary header, the JSON chunk and the binary chunk.
    Glb,
    /// `.gltf`: JSON text, the buffer embedded as a base64 `data:` URI.
    Gltf,
}

/// One moving body: a node and its animation.
#[derive(Debug, Clone, Copy)]
pub struct AnimatedBody<'a> {
    /// The node's and the animation's name.
    pub name: &'a str,
    /// Gamma-space RGB, 0 to 1 per channel: the hub of the body and its path.
    pub colour: [f32; 3],
    /// Key times in seconds, from 0 or later, strictly increasing (also at f32 precision).
    pub times: &'a [f64],
    /// The pose at each key time, in world axes.
    pub poses: &'a [Pose],
}

/// The most keys one animation gets from [`AnimationKeys::sample`]: 44 bytes each stay
/// within a 4 GiB buffer.
pub const MAX_KEYS: usize = 1 << 26;

/// A motion sampled for animation: `resolution + 1` frames at `u = z / resolution`, keyed
/// at `u` times a length in seconds.
#[derive(Debug, Clone, PartialEq)]
pub struct AnimationKeys {
    /// Key times in seconds, `0` to the length.
    pub times: Vec<f64>,
    /// The poses there, in world axes.
    pub poses: Vec<Pose>,
}

impl AnimationKeys {
    /// Samples `motion` at `resolution` steps (in parallel) over `seconds` (`tau_m - tau_0`
    /// with time parameters, else the animation's chosen length).
    ///
    /// ```
    /// use motion_core::{Pose, design::{control_motion, ControlOptions}};
    /// use motion_io::AnimationKeys;
    /// let poses = [Pose::identity(), Pose::try_from_xyzw([0., 0., 1., 1.], [1., 0., 0.]).unwrap()];
    /// let design = control_motion(&poses, &ControlOptions { degree: 1, ..Default::default() }).unwrap();
    /// let keys = AnimationKeys::sample(&design.motion, 4, 2.0).unwrap();
    /// assert_eq!(keys.times, [0.0, 0.5, 1.0, 1.5, 2.0]);
    /// assert!(keys.poses[4].approx_eq(&poses[1], 1e-12));
    /// ```
    ///
    /// # Errors
    /// [`MotionError::InvalidResolution`] for 0, [`MotionError::InvalidDuration`] for
    /// `seconds` not positive and finite, [`MotionError::TooLarge`] above [`MAX_KEYS`]
    /// keys or where memory is short, [`MotionError::VanishingRealPart`] where the
    /// motion has no rotation.
    pub fn sample(motion: &Motion, resolution: usize, seconds: f64) -> Result<Self, MotionError> {
        check_resolution(resolution)?;
        if !(seconds > 0.0 && seconds.is_finite()) {
            return Err(MotionError::InvalidDuration { value: seconds });
        }
        let too_large = |count| MotionError::TooLarge {
            count,
            what: "glTF keys",
            change: "choose a smaller resolution (a glTF buffer holds at most 4 GiB)",
        };
        let count = resolution
            .checked_add(1)
            .filter(|&c| c <= MAX_KEYS)
            .ok_or(too_large(resolution))?;
        let mut poses = Vec::new();
        poses
            .try_reserve_exact(count)
            .map_err(|_| too_large(count))?;
        poses.resize(count, Pose::identity());
        const CHUNK: usize = 4096;
        poses
            .par_chunks_mut(CHUNK)
            .enumerate()
            .try_for_each(|(c, chunk)| {
                let start = c * CHUNK;
                let mut frames = Vec::with_capacity(chunk.len());
                motion.sample_range(
                    resolution,
                    start..start + chunk.len(),
                    DerivativeOrder::Pose,
                    &mut frames,
                )?;
                for (pose, frame) in chunk.iter_mut().zip(&frames) {
                    *pose = frame.pose;
                }
                Ok::<_, MotionError>(())
            })?;
        // u_z = z / r exactly as sampled, the last key exactly the length
        let times = (0..count)
            .map(|z| match z == resolution {
                true => seconds,
                false => z as f64 / resolution as f64 * seconds,
            })
            .collect();
        Ok(Self { times, poses })
    }

    /// Samples `motion` at the parameters `us`, keyed at `times` (seconds from the start,
    /// one per parameter: `tau_k - tau_0` when the parameters come from times).
    ///
    /// ```
    /// use motion_core::{Pose, design::{control_motion, ControlOptions}};
    /// use motion_io::AnimationKeys;
    /// let poses = [Pose::identity(), Pose::try_from_xyzw([0., 0., 0., 1.], [2., 0., 0.]).unwrap()];
    /// let design = control_motion(&poses, &ControlOptions { degree: 1, ..Default::default() }).unwrap();
    /// let keys = AnimationKeys::at(&design.motion, &[0.25, 0.5], vec![1.0, 2.0]).unwrap();
    /// assert_eq!(keys.poses[1].translation().x, 1.0);
    /// ```
    ///
    /// # Errors
    /// [`MotionError::TimestampCount`] unless there is one time per parameter, and the
    /// errors of [`Motion::sample_at`].
    pub fn at(motion: &Motion, us: &[f64], times: Vec<f64>) -> Result<Self, MotionError> {
        if times.len() != us.len() {
            return Err(MotionError::TimestampCount {
                found: times.len(),
                poses: us.len(),
            });
        }
        let mut frames = Vec::new();
        motion.sample_at(us, DerivativeOrder::Pose, &mut frames)?;
        let poses = frames.iter().map(|f| f.pose).collect();
        Ok(Self { times, poses })
    }

    /// The keys as a body named `name` in `colour` (gamma-space RGB).
    pub fn body<'a>(&'a self, name: &'a str, colour: [f32; 3]) -> AnimatedBody<'a> {
        AnimatedBody {
            name,
            colour,
            times: &self.times,
            poses: &self.poses,
        }
    }
}

/// Static poses shown as small bodies (the data poses of a fit, say).
#[derive(Debug, Clone, Copy)]
pub struct Markers<'a> {
    /// The name of the group node; each marker is named `"{name} {k}"`.
    pub name: &'a str,
    /// Gamma-space RGB of the markers' hubs.
    pub colour: [f32; 3],
    /// The poses, in world axes.
    pub poses: &'a [Pose],
}

/// What a glTF file holds.
#[derive(Debug, Clone, Copy)]
pub struct GltfScene<'a> {
    /// The moving bodies, each its own node and animation.
    pub bodies: &'a [AnimatedBody<'a>],
    /// Groups of static markers.
    pub markers: &'a [Markers<'a>],
    /// The world's up axis; the file is in glTF's y-up axes.
    pub up: UpAxis,
    /// Each body a camera instead of the axes (docs/math.md §17).
    pub camera: Option<Camera>,
}

/// Which way a camera pose's body axes look.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
pub enum CameraConvention {
    /// Looking along the body's `+z`, `-y` up (SLAM and TUM camera poses):
    /// `R_cam = R diag(1, -1, -1)`.
    #[default]
    #[serde(rename = "opencv")]
    OpenCv,
    /// Looking along the body's `-z`, `+y` up (glTF's own): `R_cam = R`.
    #[serde(rename = "opengl")]
    OpenGl,
}

impl CameraConvention {
    /// Both, in the order the command line lists them.
    pub const ALL: [CameraConvention; 2] = [CameraConvention::OpenCv, CameraConvention::OpenGl];

    /// The name used on command lines: `opencv` or `opengl`.
    pub fn name(self) -> &'static str {
        match self {
            CameraConvention::OpenCv => "opencv",
            CameraConvention::OpenGl => "opengl",
        }
    }

    /// The body-frame rotation `K` with `R_cam = R K`: a half turn about `x` for
    /// OpenCV, none for OpenGL.
    pub fn correction(self) -> UnitQuaternion<f64> {
        match self {
            CameraConvention::OpenCv => {
                UnitQuaternion::new_unchecked(Quaternion::new(0.0, 1.0, 0.0, 0.0))
            }
            CameraConvention::OpenGl => UnitQuaternion::identity(),
        }
    }
}

/// The default vertical field of view of a camera, degrees.
pub const DEFAULT_FOV: f64 = 50.0;

/// A perspective camera the motion carries (docs/math.md §17).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    convention: CameraConvention,
    fov: f64,
}

impl Camera {
    /// A camera of `convention` with a vertical field of view of `fov` degrees.
    ///
    /// ```
    /// use motion_io::{Camera, CameraConvention};
    /// assert!(Camera::try_new(CameraConvention::OpenCv, 50.0).is_ok());
    /// assert!(Camera::try_new(CameraConvention::OpenCv, 180.0).is_err());
    /// ```
    ///
    /// # Errors
    /// [`MotionError::InvalidFieldOfView`] outside `(0, 180)`.
    pub fn try_new(convention: CameraConvention, fov: f64) -> Result<Self, MotionError> {
        if !(fov > 0.0 && fov < 180.0) {
            return Err(MotionError::InvalidFieldOfView { degrees: fov });
        }
        Ok(Self { convention, fov })
    }

    /// Which way it looks.
    pub fn convention(self) -> CameraConvention {
        self.convention
    }

    /// The vertical field of view, degrees.
    pub fn fov(self) -> f64 {
        self.fov
    }

    /// The camera's rotation `R_cam = R K` for a body at `pose`.
    pub fn rotation(self, pose: &Pose) -> UnitQuaternion<f64> {
        pose.rotation() * self.convention.correction()
    }
}

/// Writes `scene` as glTF 2.0.
///
/// ```
/// use motion_core::Pose;
/// use motion_io::{write_gltf, AnimatedBody, GltfContainer, GltfScene, UpAxis};
/// let poses = [Pose::identity(), Pose::try_from_xyzw([0., 0., 1., 1.], [1., 0., 0.]).unwrap()];
/// let body = AnimatedBody { name: "turn", colour: [0.9, 0.1, 0.8], times: &[0.0, 2.0], poses: &poses };
/// let scene = GltfScene { bodies: &[body], markers: &[], up: UpAxis::PlusZ, camera: None };
/// let mut glb = Vec::new();
/// write_gltf(&scene, GltfContainer::Glb, &mut glb).unwrap();
/// assert_eq!(&glb[..4], b"glTF");
/// assert_eq!(u32::from_le_bytes(glb[8..12].try_into().unwrap()) as usize, glb.len());
/// ```
///
/// # Errors
/// [`MotionError::TimestampCount`] when a body has not one time per pose,
/// [`MotionError::TooFewPoses`] when it has fewer than two, [`MotionError::InvalidKeyTime`]
/// when its times are negative, not finite, or do not strictly increase at f32 precision;
/// [`MotionError::TooLarge`] for a GLB file over 4 GiB; [`MotionError::Io`] when writing
/// fails.
pub fn write_gltf<W: Write + ?Sized>(
    scene: &GltfScene,
    container: GltfContainer,
    out: &mut W,
) -> Result<(), MotionError> {
    let (json, bin) = build(scene)?;
    match container {
        GltfContainer::Glb => write_glb(&json, &bin, out)?,
        GltfContainer::Gltf => write_embedded(json, &bin, out)?,
    }
    out.flush()?;
    Ok(())
}

/// Times and poses checked, in glTF's axes and precision.
struct Track {
    times: Vec<f32>,
    translations: Vec<[f32; 3]>,
    rotations: Vec<[f32; 4]>,
}

impl Track {
    fn new(body: &AnimatedBody, up: UpAxis, camera: Option<Camera>) -> Result<Self, MotionError> {
        if body.times.len() != body.poses.len() {
            return Err(MotionError::TimestampCount {
                found: body.times.len(),
                poses: body.poses.len(),
            });
        }
        if body.poses.len() < 2 {
            return Err(MotionError::TooFewPoses {
                found: body.poses.len(),
                needed: 2,
                why: "to animate a glTF node",
            });
        }
        let mut times = Vec::with_capacity(body.times.len());
        for (index, &time) in body.times.iter().enumerate() {
            let t = time as f32;
            let problem = if !(time >= 0.0 && t.is_finite()) {
                Some("is negative or not finite")
            } else if times.last().is_some_and(|&previous| t <= previous) {
                Some("does not come after the key before it")
            } else {
                None
            };
            if let Some(problem) = problem {
                return Err(MotionError::InvalidKeyTime {
                    animation: body.name.to_string(),
                    index,
                    time,
                    problem,
                });
            }
            times.push(t);
        }
        let converted: Vec<([f32; 3], [f64; 4])> = body
            .poses
            .par_iter()
            .with_min_len(4096)
            .map(|pose| {
                let (t, q) = match camera {
                    Some(camera) => camera_pose(pose, camera, up),
                    None => gltf_pose(pose, up),
                };
                (t.map(|c| c as f32), q)
            })
            .collect();
        let mut translations = Vec::with_capacity(body.poses.len());
        let mut rotations = Vec::with_capacity(body.poses.len());
        let mut previous = [0.0f64, 0.0, 0.0, 1.0];
        for (t, q) in converted {
            // hemisphere continuity: LINEAR keys then turn the short way
            let dot: f64 = q.iter().zip(&previous).map(|(a, b)| a * b).sum();
            let q = if dot < 0.0 { q.map(|c| -c) } else { q };
            previous = q;
            translations.push(t);
            rotations.push(unit_f32(q));
        }
        Ok(Self {
            times,
            translations,
            rotations,
        })
    }
}

/// The pose in glTF's axes: translation `G t` and quaternion `x y z w` of `G R G^T`.
fn gltf_pose(pose: &Pose, up: UpAxis) -> ([f64; 3], [f64; 4]) {
    let p = up.pose_to_gltf(pose);
    let t = p.translation();
    ([t.x, t.y, t.z], p.rotation_xyzw())
}

/// A camera at `pose` in glTF's axes: translation `G t` and the rotation `G R_cam`: the
/// world's axes change, the camera's own do not (it looks along its local `-z`).
fn camera_pose(pose: &Pose, camera: Camera, up: UpAxis) -> ([f64; 3], [f64; 4]) {
    let t = up.gltf_from_world() * pose.translation();
    let q = up.gltf_rotation() * camera.rotation(pose);
    let c = q.coords;
    ([t.x, t.y, t.z], [c.x, c.y, c.z, c.w])
}

/// A unit quaternion rounded to f32 and renormalised there.
fn unit_f32(q: [f64; 4]) -> [f32; 4] {
    let f = q.map(|c| c as f32);
    let n = f.iter().map(|c| c * c).sum::<f32>().sqrt();
    f.map(|c| c / n)
}

/// The top-level properties of the JSON document, in order, without `buffers`.
type Document = Vec<(&'static str, Value)>;

/// The JSON document (without `buffers`) and the binary buffer.
fn build(scene: &GltfScene) -> Result<(Document, Vec<u8>), MotionError> {
    let up = scene.up;
    let tracks = scene
        .bodies
        .iter()
        .map(|b| Track::new(b, up, scene.camera))
        .collect::<Result<Vec<_>, _>>()?;
    let mut bin = Bin::default();
    // times, translations, rotations and the path: 44 bytes a key, plus the meshes
    let keys: usize = tracks.iter().map(|t| t.times.len()).sum();
    bin.data.reserve(44 * keys + 16 * 1024);

    let size = axes_length(scene);
    let g = up.gltf_from_world();
    // cameras alone carry no body mesh: nothing of it is written (no unused objects)
    let body_meshes = scene.camera.is_none() || scene.markers.iter().any(|m| !m.poses.is_empty());
    let (axes_prim, hub_attributes) = match body_meshes {
        true => {
            let axes = axes_mesh(&g, size);
            let axes_prim = json!({
                "attributes": {
                    "POSITION": bin.vec3(&axes.positions, Some(ARRAY_BUFFER), true),
                    "NORMAL": bin.vec3(&axes.normals, Some(ARRAY_BUFFER), false),
                    "COLOR_0": bin.vec3(&axes.colours, Some(ARRAY_BUFFER), false),
                },
                "material": 0,
                "mode": TRIANGLES,
            });
            let hub = hub_mesh(&g, size);
            let hub_attributes = json!({
                "POSITION": bin.vec3(&hub.positions, Some(ARRAY_BUFFER), true),
                "NORMAL": bin.vec3(&hub.normals, Some(ARRAY_BUFFER), false),
            });
            (axes_prim, hub_attributes)
        }
        false => (Value::Null, Value::Null),
    };

    let mut materials = match body_meshes {
        true => vec![material("axes", [1.0; 3])],
        false => Vec::new(),
    };
    let mut meshes = Vec::new();
    let mut nodes = Vec::new();
    let mut roots = Vec::new();
    let mut animations = Vec::new();
    // the material alone (`with_mesh` false) for a camera's path
    let mut body_mesh = |name: &str, colour: [f32; 3], meshes: &mut Vec<Value>, with_mesh: bool| {
        materials.push(material(name, colour));
        if !with_mesh {
            return (None, materials.len() - 1);
        }
        meshes.push(json!({
            "name": format!("{name} body"),
            "primitives": [
                axes_prim,
                { "attributes": hub_attributes, "material": materials.len() - 1, "mode": TRIANGLES },
            ],
        }));
        (Some(meshes.len() - 1), materials.len() - 1)
    };

    let mut cameras = Vec::new();
    for (body, track) in scene.bodies.iter().zip(&tracks) {
        let (mesh, material) =
            body_mesh(body.name, body.colour, &mut meshes, scene.camera.is_none());
        let node = nodes.len();
        let mut value = json!({
            "name": body.name,
            "translation": track.translations[0],
            "rotation": track.rotations[0],
        });
        match scene.camera {
            Some(camera) => {
                // near plane a hundredth of the body's axes: in scale with the scene
                cameras.push(json!({
                    "name": body.name,
                    "type": "perspective",
                    "perspective": { "yfov": camera.fov().to_radians(), "znear": 0.01 * size },
                }));
                value["camera"] = json!(cameras.len() - 1);
            }
            None => value["mesh"] = json!(mesh),
        }
        nodes.push(value);
        roots.push(node);
        let input = bin.scalar(&track.times);
        let translation = bin.vec3(&track.translations, None, false);
        let rotation = bin.vec4(&track.rotations);
        animations.push(json!({
            "name": body.name,
            "samplers": [
                { "input": input, "output": translation, "interpolation": "LINEAR" },
                { "input": input, "output": rotation, "interpolation": "LINEAR" },
            ],
            "channels": [
                { "sampler": 0, "target": { "node": node, "path": "translation" } },
                { "sampler": 1, "target": { "node": node, "path": "rotation" } },
            ],
        }));
        // its own accessor: a vertex attribute may not double as animation output
        let path = bin.vec3(&track.translations, Some(ARRAY_BUFFER), true);
        meshes.push(json!({
            "name": format!("{} path", body.name),
            "primitives": [{ "attributes": { "POSITION": path }, "material": material, "mode": LINE_STRIP }],
        }));
        roots.push(nodes.len());
        nodes.push(json!({ "name": format!("{} path", body.name), "mesh": meshes.len() - 1 }));
    }

    for set in scene.markers.iter().filter(|m| !m.poses.is_empty()) {
        let (mesh, _) = body_mesh(set.name, set.colour, &mut meshes, true);
        let first = nodes.len() + 1;
        roots.push(nodes.len());
        nodes.push(json!({
            "name": set.name,
            "children": (first..first + set.poses.len()).collect::<Vec<_>>(),
        }));
        for (k, pose) in set.poses.iter().enumerate() {
            let (t, q) = gltf_pose(pose, up);
            nodes.push(json!({
                "name": format!("{} {k}", set.name),
                "mesh": mesh,
                "translation": t.map(|c| c as f32),
                "rotation": unit_f32(q),
            }));
        }
    }

    let mut doc = vec![
        (
            "asset",
            json!({
                "version": "2.0",
                "generator": concat!("rational-motion ", env!("CARGO_PKG_VERSION")),
                "extras": { "up": up.name() },
            }),
        ),
        ("scene", json!(0)),
        ("scenes", json!([{ "nodes": roots }])),
        ("nodes", Value::Array(nodes)),
        ("meshes", Value::Array(meshes)),
        ("materials", Value::Array(materials)),
    ];
    if !cameras.is_empty() {
        doc.push(("cameras", Value::Array(cameras)));
    }
    if !animations.is_empty() {
        doc.push(("animations", Value::Array(animations)));
    }
    doc.push(("accessors", Value::Array(bin.accessors)));
    doc.push(("bufferViews", Value::Array(bin.views)));
    Ok((doc, bin.data))
}

/// The length of the body axes: a fraction of the diagonal of the box around every
/// position in the scene, or 1 when they all coincide.
fn axes_length(scene: &GltfScene) -> f64 {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    let poses = scene
        .bodies
        .iter()
        .flat_map(|b| b.poses)
        .chain(scene.markers.iter().flat_map(|m| m.poses));
    for p in poses {
        lo = lo.inf(p.translation());
        hi = hi.sup(p.translation());
    }
    let diagonal = (hi - lo).norm();
    if diagonal.is_finite() && diagonal > 0.0 {
        AXES_FRACTION * diagonal
    } else {
        1.0
    }
}

const ARRAY_BUFFER: u32 = 34962;
const FLOAT: u32 = 5126;
const LINE_STRIP: u32 = 3;
const TRIANGLES: u32 = 4;

/// A matte material of one gamma-space colour.
fn material(name: &str, colour: [f32; 3]) -> Value {
    let [r, g, b] = colour.map(linear);
    json!({
        "name": name,
        "pbrMetallicRoughness": {
            "baseColorFactor": [r, g, b, 1.0],
            "metallicFactor": 0.0,
            "roughnessFactor": 0.7,
        },
    })
}

/// A gamma-space (sRGB) channel as the linear value glTF's colours are.
fn linear(c: f32) -> f32 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The binary buffer, one 4-byte aligned buffer view per accessor.
#[derive(Default)]
struct Bin {
    data: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Bin {
    fn push<const N: usize>(
        &mut self,
        values: &[[f32; N]],
        kind: &str,
        target: Option<u32>,
        bounds: bool,
    ) -> usize {
        debug_assert!(self.data.len().is_multiple_of(4));
        let offset = self.data.len();
        self.data.reserve(values.len() * N * 4);
        for v in values {
            for c in v {
                self.data.extend_from_slice(&c.to_le_bytes());
            }
        }
        let mut view =
            json!({ "buffer": 0, "byteOffset": offset, "byteLength": values.len() * N * 4 });
        if let Some(target) = target {
            view["target"] = json!(target);
        }
        self.views.push(view);
        let mut accessor = json!({
            "bufferView": self.views.len() - 1,
            "componentType": FLOAT,
            "count": values.len(),
            "type": kind,
        });
        if bounds {
            // f32 values as f64: they read back as the very floats the validator compares
            let (mut lo, mut hi) = ([f32::INFINITY; N], [f32::NEG_INFINITY; N]);
            for v in values {
                for i in 0..N {
                    lo[i] = lo[i].min(v[i]);
                    hi[i] = hi[i].max(v[i]);
                }
            }
            accessor["min"] = json!(lo.iter().map(|&v| f64::from(v)).collect::<Vec<_>>());
            accessor["max"] = json!(hi.iter().map(|&v| f64::from(v)).collect::<Vec<_>>());
        }
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    fn scalar(&mut self, values: &[f32]) -> usize {
        let values: Vec<[f32; 1]> = values.iter().map(|&v| [v]).collect();
        self.push(&values, "SCALAR", None, true)
    }

    fn vec3(&mut self, values: &[[f32; 3]], target: Option<u32>, bounds: bool) -> usize {
        self.push(values, "VEC3", target, bounds)
    }

    fn vec4(&mut self, values: &[[f32; 4]]) -> usize {
        self.push(values, "VEC4", None, false)
    }
}

/// Flat-shaded triangles: three vertices each, no indices.
#[derive(Default)]
struct Triangles {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    colours: Vec<[f32; 3]>,
}

impl Triangles {
    /// A convex planar face, corners counter-clockwise seen from outside, fanned into
    /// triangles.
    fn face(&mut self, corners: &[Vector3<f64>], colour: [f32; 3]) {
        let normal = (corners[1] - corners[0])
            .cross(&(corners[2] - corners[0]))
            .normalize();
        for i in 1..corners.len() - 1 {
            for c in [corners[0], corners[i], corners[i + 1]] {
                self.positions.push(c.map(|x| x as f32).into());
                self.normals.push(normal.map(|x| x as f32).into());
                self.colours.push(colour);
            }
        }
    }

    /// The six faces of the box `lo..hi`.
    fn cuboid(&mut self, lo: Vector3<f64>, hi: Vector3<f64>, colour: [f32; 3]) {
        for a in 0..3 {
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            for (side, sign) in [(hi[a], 1.0), (lo[a], -1.0)] {
                let corner = |u: f64, v: f64| {
                    let mut p = Vector3::zeros();
                    p[a] = side;
                    p[b] = u;
                    p[c] = v;
                    p
                };
                // e_b x e_c = e_a: this order faces +a; reversed it faces -a
                let mut quad = [
                    corner(lo[b], lo[c]),
                    corner(hi[b], lo[c]),
                    corner(hi[b], hi[c]),
                    corner(lo[b], hi[c]),
                ];
                if sign < 0.0 {
                    quad.reverse();
                }
                self.face(&quad, colour);
            }
        }
    }

    /// A square pyramid along axis `a`: base at `base` with half width `half`, apex at `tip`.
    fn pyramid(&mut self, a: usize, base: f64, tip: f64, half: f64, colour: [f32; 3]) {
        let (b, c) = ((a + 1) % 3, (a + 2) % 3);
        let point = |along: f64, u: f64, v: f64| {
            let mut p = Vector3::zeros();
            p[a] = along;
            p[b] = u;
            p[c] = v;
            p
        };
        let ring = [(-half, -half), (half, -half), (half, half), (-half, half)]
            .map(|(u, v)| point(base, u, v));
        let apex = point(tip, 0.0, 0.0);
        for i in 0..4 {
            self.face(&[ring[i], ring[(i + 1) % 4], apex], colour);
        }
        let mut bottom = ring;
        bottom.reverse();
        self.face(&bottom, colour);
    }

    /// Every vertex and normal through the rotation `g`.
    fn rotated(mut self, g: &Matrix3<f64>) -> Self {
        for v in self.positions.iter_mut().chain(self.normals.iter_mut()) {
            let r = g * Vector3::new(v[0] as f64, v[1] as f64, v[2] as f64);
            *v = r.map(|x| x as f32).into();
        }
        self
    }
}

/// The three axes of length `size`, each a square shaft and a pyramid head, in glTF's
/// axes; colours linear.
fn axes_mesh(g: &Matrix3<f64>, size: f64) -> Triangles {
    let mut mesh = Triangles::default();
    let (shaft, neck, head) = (0.035 * size, 0.78 * size, 0.09 * size);
    for (a, colour) in AXIS_COLOURS.iter().enumerate() {
        let colour = colour.map(linear);
        let (mut lo, mut hi) = (Vector3::repeat(-shaft), Vector3::repeat(shaft));
        lo[a] = 0.0;
        hi[a] = neck;
        mesh.cuboid(lo, hi, colour);
        mesh.pyramid(a, neck, size, head, colour);
    }
    mesh.rotated(g)
}

/// The cube at the body's origin that carries its colour.
fn hub_mesh(g: &Matrix3<f64>, size: f64) -> Triangles {
    let mut mesh = Triangles::default();
    let half = Vector3::repeat(0.08 * size);
    mesh.cuboid(-half, half, [1.0; 3]);
    mesh.rotated(g)
}

fn document_bytes(doc: &[(&str, Value)], buffer: &Value) -> Vec<u8> {
    let mut map = serde_json::Map::new();
    for (key, value) in doc {
        map.insert((*key).to_string(), value.clone());
    }
    map.insert("buffers".into(), json!([buffer]));
    serde_json::to_vec(&Value::Object(map)).expect("JSON values serialise")
}

fn write_glb<W: Write + ?Sized>(
    doc: &[(&str, Value)],
    bin: &[u8],
    out: &mut W,
) -> Result<(), MotionError> {
    let mut json = document_bytes(doc, &json!({ "byteLength": bin.len() }));
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let bin_padded = bin.len().div_ceil(4) * 4;
    let total = 12 + 8 + json.len() + 8 + bin_padded;
    let total = u32::try_from(total).map_err(|_| MotionError::TooLarge {
        count: total,
        what: "bytes of GLB",
        change: "sample fewer frames: a GLB file holds at most 4 GiB",
    })?;
    out.write_all(b"glTF")?;
    out.write_all(&2u32.to_le_bytes())?;
    out.write_all(&total.to_le_bytes())?;
    out.write_all(&(json.len() as u32).to_le_bytes())?;
    out.write_all(b"JSON")?;
    out.write_all(&json)?;
    out.write_all(&(bin_padded as u32).to_le_bytes())?;
    out.write_all(b"BIN\0")?;
    out.write_all(bin)?;
    out.write_all(&[0u8; 3][..bin_padded - bin.len()])?;
    Ok(())
}

const DATA_URI: &str = "data:application/octet-stream;base64,";

fn write_embedded<W: Write + ?Sized>(
    doc: Vec<(&str, Value)>,
    bin: &[u8],
    out: &mut W,
) -> Result<(), MotionError> {
    // the document with an empty data URI, split there to stream the base64 text in
    let json = document_bytes(&doc, &json!({ "byteLength": bin.len(), "uri": DATA_URI }));
    let needle = format!("\"uri\":\"{DATA_URI}\"");
    let at = json
        .windows(needle.len())
        .rposition(|w| w == needle.as_bytes())
        .expect("the buffer's URI is in the document")
        + needle.len()
        - 1;
    out.write_all(&json[..at])?;
    let mut encoder =
        base64::write::EncoderWriter::new(&mut *out, &base64::engine::general_purpose::STANDARD);
    encoder.write_all(bin)?;
    encoder.finish()?;
    drop(encoder);
    out.write_all(&json[at..])?;
    out.write_all(b"\n")?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn signed_volume(mesh: &Triangles) -> f64 {
        mesh.positions
            .chunks(3)
            .map(|t| {
                let v = |i: usize| Vector3::new(t[i][0] as f64, t[i][1] as f64, t[i][2] as f64);
                v(0).dot(&v(1).cross(&v(2))) / 6.0
            })
            .sum()
    }

    #[test]
    fn meshes_are_closed_and_wound_outwards() {
        let g = UpAxis::PlusZ.gltf_from_world();
        // a box of 1 x 2 x 3 has volume 6, a pyramid of base 4 h^2 and height d, 4 h^2 d / 3
        let mut cuboid = Triangles::default();
        cuboid.cuboid(Vector3::zeros(), Vector3::new(1.0, 2.0, 3.0), [1.0; 3]);
        assert!((signed_volume(&cuboid) - 6.0).abs() < 1e-5);
        let mut pyramid = Triangles::default();
        pyramid.pyramid(1, 0.5, 2.0, 0.5, [1.0; 3]);
        assert!((signed_volume(&pyramid) - 1.5 / 3.0).abs() < 1e-6);
        let axes = axes_mesh(&g, 1.0);
        let expected = 3.0 * (0.07 * 0.07 * 0.78 + 4.0 * 0.09 * 0.09 * 0.22 / 3.0);
        assert!((signed_volume(&axes) - expected).abs() < 1e-6);
        // the normals point away from each face's own solid, and are unit
        for n in &axes.normals {
            let len = n.iter().map(|c| c * c).sum::<f32>().sqrt();
            assert!((len - 1.0).abs() < 1e-6);
        }
        // the blue z axis stands up in glTF: its tip is at +y
        let tip = axes
            .positions
            .iter()
            .zip(&axes.colours)
            .filter(|(_, c)| **c == AXIS_COLOURS[2].map(linear))
            .map(|(p, _)| p[1])
            .fold(f32::MIN, f32::max);
        assert!((tip - 1.0).abs() < 1e-6);
    }

    #[test]
    fn srgb_to_linear() {
        assert_eq!(linear(0.0), 0.0);
        assert_eq!(linear(1.0), 1.0);
        assert!((linear(0.5) - 0.214_041).abs() < 1e-5);
        assert_eq!(linear(f32::NAN), 0.0);
    }
}

#[cfg(test)]
mod camera_tests {
    use super::*;

    fn node_rotation(camera: Option<Camera>, up: UpAxis, pose: &Pose) -> (Value, [f64; 4]) {
        let poses = [*pose, Pose::identity()];
        let body = AnimatedBody {
            name: "cam",
            colour: [1.0; 3],
            times: &[0.0, 1.0],
            poses: &poses,
        };
        let scene = GltfScene {
            bodies: &[body],
            markers: &[],
            up,
            camera,
        };
        let (doc, _) = build(&scene).unwrap();
        let doc: serde_json::Map<String, Value> =
            doc.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
        let node = doc["nodes"][0].clone();
        let q: Vec<f64> = node["rotation"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        (Value::Object(doc), [q[0], q[1], q[2], q[3]])
    }

    #[test]
    fn an_opencv_camera_node_turns_by_g_r_diag_1_minus_1_minus_1() {
        let pose = Pose::new(
            UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1),
            Vector3::new(1.0, 2.0, 3.0),
        );
        for up in UpAxis::ALL {
            let camera = Camera::try_new(CameraConvention::OpenCv, 35.0).unwrap();
            let (doc, q) = node_rotation(Some(camera), up, &pose);
            let got = UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2]));
            let flip = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
            let want = up.gltf_from_world() * pose.rotation().to_rotation_matrix().matrix() * flip;
            let got = got.to_rotation_matrix().into_inner();
            assert!((got - want).amax() < 1e-6, "{up}: {got} against {want}");
            let yfov = doc["cameras"][0]["perspective"]["yfov"].as_f64().unwrap();
            assert!((yfov - 35f64.to_radians()).abs() < 1e-12);
            assert_eq!(doc["cameras"][0]["type"], "perspective");
            assert_eq!(doc["nodes"][0]["camera"], 0);
            assert!(doc["nodes"][0].get("mesh").is_none());
            // an OpenGL camera is the body's own rotation, in glTF's world axes
            let gl = Camera::try_new(CameraConvention::OpenGl, 35.0).unwrap();
            let (_, q) = node_rotation(Some(gl), up, &pose);
            let got = UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2]));
            let want = up.gltf_from_world() * pose.rotation().to_rotation_matrix().matrix();
            assert!((got.to_rotation_matrix().into_inner() - want).amax() < 1e-6);
        }
    }

    #[test]
    fn fields_of_view_outside_0_to_180_are_refused() {
        for fov in [0.0, -5.0, 180.0, 200.0, f64::NAN, f64::INFINITY] {
            let e = Camera::try_new(CameraConvention::OpenGl, fov).unwrap_err();
            assert!(matches!(e, MotionError::InvalidFieldOfView { .. }), "{fov}");
        }
        assert_eq!(
            Camera::try_new(CameraConvention::OpenGl, 179.5)
                .unwrap()
                .fov(),
            179.5
        );
    }
}
