//! Every shown motion in one glTF file: each its own node and animation, named and
//! coloured as in the view, with the data poses as static markers (docs/math.md §13),
//! written through core's [`write_gltf`] and put in place atomically.

use std::path::Path;

use motion_core::arc::Spacing;
use motion_core::design::Parametrization;
use motion_core::{MotionError, Pose};
use motion_io::{
    AnimatedBody, AnimationKeys, Camera, GltfContainer, GltfScene, Markers, OutputFormat, TimeSpan,
    UpAxis, write_gltf,
};

use super::compute::MotionResult;
use super::export::write_atomically;
use super::time::TimeAxis;
use crate::error::ViewerError;
use crate::layers::{Layer, MotionKind};

/// What goes into a scene file besides the motions.
#[derive(Debug, Clone, Copy)]
pub struct SceneExport<'a> {
    /// The data poses, written as static markers (empty: none).
    pub data: &'a [Pose],
    /// The span of the motions fitted with time parameters (the input's
    /// `(tau_0, tau_m)`, or a closed loop's, one step longer: docs/math.md §16): their
    /// key times are `tau - tau_0`.
    pub time_span: Option<TimeSpan>,
    /// Seconds from `u = 0` to `u = 1` for the other motions.
    pub duration: f64,
    /// The world's up axis.
    pub up: UpAxis,
    /// Keys at equal steps of `u`, or of arc length (constant speed, docs/math.md §16).
    pub spacing: Spacing,
    /// Each motion a camera instead of the axes (docs/math.md §17).
    pub camera: Option<Camera>,
}

/// glTF's container for an output path: `.gltf` is JSON, anything else binary `.glb`.
pub fn container_for(path: &Path) -> GltfContainer {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("gltf") => GltfContainer::Gltf,
        _ => GltfContainer::Glb,
    }
}

/// The glTF file of `motions` (each at its own resolution), in `container`.
///
/// # Errors
/// A motion whose frames cannot be sampled, an invalid `duration`
/// ([`MotionError::InvalidDuration`]), and the errors of [`write_gltf`].
pub fn scene_bytes(
    motions: &[&MotionResult],
    scene: &SceneExport,
    container: GltfContainer,
) -> Result<Vec<u8>, MotionError> {
    let duration = scene.duration;
    if !(duration > 0.0 && duration.is_finite()) {
        return Err(MotionError::InvalidDuration { value: duration });
    }
    let mut keys = Vec::with_capacity(motions.len());
    for result in motions {
        let timed = result.spec.fit_options().map(|o| o.params) == Some(Parametrization::Time);
        let seconds = match scene.time_span.filter(|_| timed) {
            Some(s) => s.seconds(),
            None => duration,
        };
        let motion = &result.design.motion;
        let sampled = match scene.spacing {
            Spacing::Uniform => AnimationKeys::sample(motion, result.resolution, seconds)?,
            // constant speed: key k at k T / N, as motion-cli's glTF output keys it
            Spacing::Arc => {
                let us = motion.spaced_parameters(result.resolution, Spacing::Arc)?;
                let n = result.resolution as f64;
                let times = (0..us.len()).map(|k| k as f64 / n * seconds).collect();
                AnimationKeys::at(motion, &us, times)?
            }
        };
        keys.push((result.spec.kind, sampled));
    }
    let bodies: Vec<AnimatedBody> = keys
        .iter()
        .map(|(kind, sampled)| AnimatedBody {
            name: body_name(*kind),
            colour: kind.colour(),
            times: &sampled.times,
            poses: &sampled.poses,
        })
        .collect();
    let markers = [Markers {
        name: "data poses",
        colour: Layer::Data.colour(),
        poses: scene.data,
    }];
    let markers: &[Markers] = if scene.data.is_empty() { &[] } else { &markers };
    let mut out = Vec::new();
    write_gltf(
        &GltfScene {
            bodies: &bodies,
            markers,
            up: scene.up,
            camera: scene.camera,
        },
        container,
        &mut out,
    )?;
    Ok(out)
}

/// The name of a motion's node and animation: the panel's name of its layer.
pub fn body_name(kind: MotionKind) -> &'static str {
    kind.label()
}

impl super::ViewerApp {
    /// How a glTF export of this view is timed and oriented: playback's seconds per
    /// pass for motions without time parameters, the view's up axis.
    pub fn gltf_options(&self) -> motion_io::GltfOptions {
        motion_io::GltfOptions {
            duration: f64::from(self.settings.play_seconds),
            up: self.settings.up,
            camera: None,
        }
    }

    /// Writes every shown, computed motion and the data poses (when shown) to `path`
    /// as one glTF file (`.gltf`: JSON, else binary), atomically.
    ///
    /// # Errors
    /// [`ViewerError::NothingToExport`] without a shown, computed motion,
    /// [`ViewerError::Motion`] for a camera's field of view outside `(0, 180)`,
    /// [`ViewerError::Write`] when the file cannot be written (the old one stays).
    pub(super) fn export_scene(&self, path: &Path) -> Result<String, ViewerError> {
        let motions: Vec<&MotionResult> = MotionKind::ALL
            .into_iter()
            .filter_map(|k| self.motion(k).map(|r| r.as_ref()))
            .collect();
        if motions.is_empty() {
            return Err(ViewerError::NothingToExport);
        }
        let data: &[Pose] = if self.settings.layers.get(Layer::Data) {
            &self.doc.poses
        } else {
            &[]
        };
        let options = self.gltf_options();
        let scene = SceneExport {
            data,
            // the fits' own span: a closed loop's ends one step after its last time
            time_span: motions
                .iter()
                .find_map(|r| r.time.as_ref().map(TimeAxis::span)),
            duration: options.duration,
            up: self.settings.up,
            spacing: self.export_options.spacing,
            camera: self.export_options.camera_for(OutputFormat::Glb)?,
        };
        write_atomically(path, |out| {
            let bytes = scene_bytes(&motions, &scene, container_for(path))?;
            Ok(out.write_all(&bytes)?)
        })?;
        let names: Vec<&str> = motions.iter().map(|r| r.spec.kind.label()).collect();
        Ok(format!(
            "wrote {} motions ({}) and {} data poses to {}",
            motions.len(),
            names.join(", "),
            data.len(),
            path.display()
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::compute::{JobSpec, compute};
    use crate::app::state::{Document, Settings};

    fn results() -> (Document, Vec<MotionResult>) {
        let doc = Document::bundled();
        let settings = Settings {
            resolution: Some(20),
            ..Default::default()
        };
        let results = MotionKind::ALL
            .into_iter()
            .map(|kind| {
                let spec = JobSpec::new(kind, &settings, doc.poses.len(), false, 0);
                compute(&spec, &doc.poses, None).unwrap()
            })
            .collect();
        (doc, results)
    }

    #[test]
    fn containers_follow_the_extension() {
        assert_eq!(container_for(Path::new("a.gltf")), GltfContainer::Gltf);
        assert_eq!(container_for(Path::new("a.GLTF")), GltfContainer::Gltf);
        assert_eq!(container_for(Path::new("a.glb")), GltfContainer::Glb);
        assert_eq!(container_for(Path::new("a")), GltfContainer::Glb);
    }

    #[test]
    fn a_bad_duration_is_refused_before_anything_is_written() {
        let (doc, results) = results();
        let refs: Vec<_> = results.iter().collect();
        for duration in [0.0, -1.0, f64::NAN] {
            let scene = SceneExport {
                data: &doc.poses,
                time_span: None,
                duration,
                up: UpAxis::PlusZ,
                spacing: Spacing::Uniform,
                camera: None,
            };
            let e = scene_bytes(&refs, &scene, GltfContainer::Glb).unwrap_err();
            assert!(matches!(e, MotionError::InvalidDuration { .. }), "{e}");
        }
    }

    #[test]
    fn every_motion_is_its_own_animation_and_the_keys_are_its_frames() {
        let (doc, results) = results();
        let refs: Vec<_> = results.iter().collect();
        // +y: glTF's axes are the world's, so the keys are the motion's own numbers
        let scene = SceneExport {
            data: &doc.poses,
            time_span: None,
            duration: 3.0,
            up: UpAxis::PlusY,
            spacing: Spacing::Uniform,
            camera: None,
        };
        for container in [GltfContainer::Glb, GltfContainer::Gltf] {
            let bytes = scene_bytes(&refs, &scene, container).unwrap();
            let gltf = gltf::Gltf::from_slice(&bytes).unwrap();
            let animations: Vec<_> = gltf.animations().collect();
            assert_eq!(animations.len(), 3);
            let markers = gltf
                .nodes()
                .filter(|n| n.name().is_some_and(|s| s.starts_with("data poses ")))
                .count();
            assert_eq!(markers, doc.poses.len());
            // the keys themselves from the binary chunk (the JSON form embeds the same
            // buffer as base64)
            let Some(buffer) = gltf.blob.clone() else {
                assert_eq!(container, GltfContainer::Gltf);
                continue;
            };
            for (animation, result) in animations.iter().zip(&results) {
                assert_eq!(animation.name(), Some(result.spec.kind.label()));
                let node = gltf
                    .nodes()
                    .find(|n| n.name() == Some(result.spec.kind.label()))
                    .expect("a node named after the motion");
                let translation = animation
                    .channels()
                    .find(|c| c.target().property() == gltf::animation::Property::Translation)
                    .unwrap();
                assert_eq!(translation.target().node().index(), node.index());
                let reader = translation.reader(|_| Some(&buffer));
                let times: Vec<f32> = reader.read_inputs().unwrap().collect();
                assert_eq!(times.len(), 21);
                assert_eq!(times[20], 3.0);
                let Some(gltf::animation::util::ReadOutputs::Translations(t)) =
                    reader.read_outputs()
                else {
                    panic!("translations");
                };
                for (z, key) in t.enumerate() {
                    let want = result.design.motion.pose_at(z as f64 / 20.0).unwrap();
                    let want = want.translation();
                    for c in 0..3 {
                        assert!((f64::from(key[c]) - want[c]).abs() < 1e-5, "{z} {c}");
                    }
                }
            }
        }
    }

    #[test]
    fn arc_spacing_keys_the_motions_at_equal_arc_length_and_cameras_are_added() {
        let (doc, results) = results();
        let refs: Vec<_> = results.iter().collect();
        let camera = Camera::try_new(motion_io::CameraConvention::OpenCv, 50.0).unwrap();
        let scene = SceneExport {
            data: &doc.poses,
            time_span: None,
            duration: 2.0,
            up: UpAxis::PlusY,
            spacing: Spacing::Arc,
            camera: Some(camera),
        };
        let bytes = scene_bytes(&refs, &scene, GltfContainer::Glb).unwrap();
        let gltf = gltf::Gltf::from_slice(&bytes).unwrap();
        assert_eq!(gltf.cameras().count(), results.len());
        let buffer = gltf.blob.clone().unwrap();
        for (animation, result) in gltf.animations().zip(&results) {
            let motion = &result.design.motion;
            let us = motion.spaced_parameters(20, Spacing::Arc).unwrap();
            let translation = animation
                .channels()
                .find(|c| c.target().property() == gltf::animation::Property::Translation)
                .unwrap();
            let reader = translation.reader(|_| Some(&buffer));
            let times: Vec<f32> = reader.read_inputs().unwrap().collect();
            // equal steps of time: constant speed
            assert!(
                (times[1] - 0.1).abs() < 1e-6 && times[20] == 2.0,
                "{times:?}"
            );
            let Some(gltf::animation::util::ReadOutputs::Translations(t)) = reader.read_outputs()
            else {
                panic!("translations");
            };
            for (key, u) in t.zip(&us) {
                let want = motion.pose_at(*u).unwrap();
                let want = want.translation();
                for c in 0..3 {
                    assert!((f64::from(key[c]) - want[c]).abs() < 1e-5, "{u} {c}");
                }
            }
            // not the uniform keys: the bundled motions do not move at constant speed
            let mid = motion.pose_at(0.5).unwrap();
            assert!(!motion.pose_at(us[10]).unwrap().approx_eq(&mid, 1e-3));
        }
    }
}
