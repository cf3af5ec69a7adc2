//! USD text (`.usda`) of a sampled motion, docs/math.md §17: a `Scope` holding one
//! `Xform` named after the motion, its `xformOp:transform` time-sampled at every frame
//! (time code `k` is frame `k`), and the path of its origin as a linear `BasisCurves`;
//! with a camera, a `Camera` prim under the `Xform`.

use std::io::Write;

use motion_core::{DerivativeOrder, MotionError, Pose};

use crate::UpAxis;
use crate::gltf::{Camera, CameraConvention};
use crate::write::{Export, Sampling, motion_colour, spaced};

/// The aperture ratio of USD's default camera (horizontal over vertical), kept.
const ASPECT: f64 = 20.955 / 15.2908;

/// Frames per chunk of text.
const CHUNK: usize = 4096;

/// Writes the sampled motion as USD text.
pub(crate) fn write_usda_motion<W: Write + ?Sized>(
    export: &Export,
    sampling: &Sampling,
    out: &mut W,
) -> Result<(), MotionError> {
    let motion = &export.design.motion;
    let duration = export.gltf.duration;
    if !(duration > 0.0 && duration.is_finite()) {
        return Err(MotionError::InvalidDuration { value: duration });
    }
    // the frames' parameters and the seconds they span
    let (us, seconds) = match sampling.times {
        Some(times) => {
            let us = times.parameters().to_vec();
            let span = export.time_span.map_or(duration, |s| s.seconds());
            let (first, last) = (us.first().copied(), us.last().copied());
            let seconds = match (first, last) {
                (Some(a), Some(b)) => (b - a) * span,
                _ => 0.0,
            };
            (us, seconds)
        }
        None => {
            let us = match spaced(export, sampling.spacing)? {
                Some(us) => us,
                None => motion.spaced_parameters(export.resolution, sampling.spacing)?,
            };
            let seconds = export.time_span.map_or(duration, |s| s.seconds());
            (us, seconds)
        }
    };
    if us.len() < 2 {
        return Err(MotionError::TooFewPoses {
            found: us.len(),
            needed: 2,
            why: "to animate a USD prim",
        });
    }
    let steps = (us.len() - 1) as f64;
    let rate = steps / seconds;
    if !(rate > 0.0 && rate.is_finite()) {
        return Err(MotionError::InvalidTimeSpan { seconds });
    }
    let mut frames = Vec::new();
    motion.sample_at(&us, DerivativeOrder::Pose, &mut frames)?;
    let up = export.gltf.up;
    let poses: Vec<Pose> = frames.iter().map(|f| in_usd_axes(&f.pose, up)).collect();

    let (mode, method) = (export.design.mode, motion.method());
    let name = identifier(&format!("{mode} {method}"));
    let [r, g, b] = motion_colour(mode, method).map(linear);
    let last = us.len() - 1;
    let mut text = String::with_capacity(1024);
    text.push_str("#usda 1.0\n(\n");
    text.push_str(&format!("    defaultPrim = \"{name}_motion\"\n"));
    text.push_str(&format!(
        "    doc = \"rational-motion {}: {mode} {method}, {} frames\"\n",
        env!("CARGO_PKG_VERSION"),
        us.len()
    ));
    text.push_str(&format!("    endTimeCode = {last}\n"));
    text.push_str(&format!("    framesPerSecond = {}\n", num(rate)));
    text.push_str("    metersPerUnit = 1\n");
    text.push_str("    startTimeCode = 0\n");
    text.push_str(&format!("    timeCodesPerSecond = {}\n", num(rate)));
    text.push_str(&format!("    upAxis = \"{}\"\n", usd_up(up)));
    text.push_str(")\n\n");
    text.push_str(&format!("def Scope \"{name}_motion\"\n{{\n"));
    text.push_str(&format!("    def Xform \"{name}\"\n    {{\n"));
    text.push_str("        matrix4d xformOp:transform.timeSamples = {\n");
    out.write_all(text.as_bytes())?;
    for (c, chunk) in poses.chunks(CHUNK).enumerate() {
        let mut buf = String::with_capacity(chunk.len() * 200);
        for (i, pose) in chunk.iter().enumerate() {
            buf.push_str(&format!(
                "            {}: {},\n",
                c * CHUNK + i,
                row_matrix(pose)
            ));
        }
        out.write_all(buf.as_bytes())?;
    }
    let mut text = String::from("        }\n");
    text.push_str("        uniform token[] xformOpOrder = [\"xformOp:transform\"]\n");
    if let Some(camera) = export.gltf.camera {
        text.push_str(&camera_prim(camera, &poses));
    }
    text.push_str("    }\n\n");
    text.push_str(&format!("    def BasisCurves \"{name}_path\"\n    {{\n"));
    text.push_str("        uniform token type = \"linear\"\n");
    text.push_str(&format!(
        "        int[] curveVertexCounts = [{}]\n",
        poses.len()
    ));
    text.push_str(&format!(
        "        color3f[] primvars:displayColor = [({}, {}, {})]\n",
        num(r as f64),
        num(g as f64),
        num(b as f64)
    ));
    text.push_str("        point3f[] points = [");
    out.write_all(text.as_bytes())?;
    for (c, chunk) in poses.chunks(CHUNK).enumerate() {
        let mut buf = String::with_capacity(chunk.len() * 60);
        for (i, pose) in chunk.iter().enumerate() {
            if c + i > 0 {
                buf.push_str(", ");
            }
            let t = pose.translation();
            buf.push_str(&format!("({}, {}, {})", num(t.x), num(t.y), num(t.z)));
        }
        out.write_all(buf.as_bytes())?;
    }
    let width = extent(&poses) * 0.002;
    let text = format!(
        "]\n        float[] widths = [{}] (\n            interpolation = \"constant\"\n        )\n    }}\n}}\n",
        num(width)
    );
    out.write_all(text.as_bytes())?;
    Ok(())
}

/// The pose in the axes the file declares: as it is for `z` and `y` up; for `-y`,
/// turned half about `x` into `y` up (`G M G^T`, USD knows only `Y` and `Z`).
fn in_usd_axes(pose: &Pose, up: UpAxis) -> Pose {
    match up {
        UpAxis::PlusZ | UpAxis::PlusY => *pose,
        UpAxis::MinusY => up.pose_to_gltf(pose),
    }
}

/// The `upAxis` token.
fn usd_up(up: UpAxis) -> &'static str {
    match up {
        UpAxis::PlusZ => "Z",
        UpAxis::PlusY | UpAxis::MinusY => "Y",
    }
}

/// The matrix in USD's row-vector form, `M^T`: rows the columns of `R`, then `t`.
fn row_matrix(pose: &Pose) -> String {
    let m = pose.to_matrix();
    let row = |c: usize| {
        format!(
            "({}, {}, {}, {})",
            num(m[(0, c)]),
            num(m[(1, c)]),
            num(m[(2, c)]),
            num(m[(3, c)])
        )
    };
    format!("( {}, {}, {}, {} )", row(0), row(1), row(2), row(3))
}

/// The `Camera` prim: USD's camera looks along its local `-z` with `+y` up, so an
/// OpenCV pose turns it half about `x` (`R_cam = R diag(1, -1, -1)`).
fn camera_prim(camera: Camera, poses: &[Pose]) -> String {
    let focal = 50.0;
    let vertical = 2.0 * focal * (camera.fov().to_radians() / 2.0).tan();
    let near = (extent(poses) * 1e-3).max(1e-6);
    let mut text = String::from("\n        def Camera \"camera\"\n        {\n");
    text.push_str(&format!(
        "            float2 clippingRange = ({}, 1000000)\n",
        num(near)
    ));
    text.push_str(&format!("            float focalLength = {}\n", num(focal)));
    text.push_str(&format!(
        "            float horizontalAperture = {}\n",
        num(vertical * ASPECT)
    ));
    text.push_str("            token projection = \"perspective\"\n");
    text.push_str(&format!(
        "            float verticalAperture = {}\n",
        num(vertical)
    ));
    if camera.convention() == CameraConvention::OpenCv {
        text.push_str("            float xformOp:rotateX = 180\n");
        text.push_str("            uniform token[] xformOpOrder = [\"xformOp:rotateX\"]\n");
    }
    text.push_str("        }\n");
    text
}

/// The diagonal of the box around the positions, or 1 when they coincide.
fn extent(poses: &[Pose]) -> f64 {
    let mut lo = nalgebra::Vector3::repeat(f64::INFINITY);
    let mut hi = nalgebra::Vector3::repeat(f64::NEG_INFINITY);
    for p in poses {
        lo = lo.inf(p.translation());
        hi = hi.sup(p.translation());
    }
    let d = (hi - lo).norm();
    if d.is_finite() && d > 0.0 { d } else { 1.0 }
}

/// A USD prim name: letters, digits and `_`, not starting with a digit.
fn identifier(name: &str) -> String {
    let mut id: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if !id.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        id.insert(0, '_');
    }
    id
}

/// Shortest round-trip text of a float.
fn num(x: f64) -> String {
    ryu::Buffer::new().format(x).to_string()
}

/// A gamma-space (sRGB) channel as the linear value USD's colours are.
fn linear(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{GltfOptions, OutputFormat, write_motion_with};
    use motion_core::arc::Spacing;
    use motion_core::design::{ControlOptions, control_motion};
    use nalgebra::{Matrix4, UnitQuaternion, Vector3};

    fn design() -> motion_core::design::Design {
        let poses = [
            Pose::identity(),
            Pose::new(
                UnitQuaternion::from_euler_angles(0.2, 0.1, 0.9),
                Vector3::new(2.0, 1.0, 0.5),
            ),
            Pose::new(
                UnitQuaternion::from_euler_angles(0.0, 0.4, 1.9),
                Vector3::new(3.0, 3.0, -1.0),
            ),
        ];
        control_motion(
            &poses,
            &ControlOptions {
                degree: 2,
                ..Default::default()
            },
        )
        .unwrap()
    }

    fn usda(design: &motion_core::design::Design, gltf: GltfOptions, spacing: Spacing) -> String {
        let export = Export {
            design,
            resolution: 8,
            velocities: false,
            time_span: None,
            data_times: None,
            residuals: None,
            gltf,
        };
        let sampling = Sampling {
            spacing,
            ..Default::default()
        };
        let mut out = Vec::new();
        write_motion_with(OutputFormat::Usda, &export, &sampling, &mut out).unwrap();
        String::from_utf8(out).unwrap()
    }

    /// The time samples read back: (time code, the 16 numbers row by row).
    fn samples(text: &str) -> Vec<(usize, Vec<f64>)> {
        let start = text.find("xformOp:transform.timeSamples = {").unwrap();
        let body = &text[start..];
        let end = body.find("\n        }").unwrap();
        body[..end]
            .lines()
            .skip(1)
            .map(|line| {
                let (code, matrix) = line.trim().split_once(": ").unwrap();
                let numbers = matrix
                    .split(|c: char| "(), ".contains(c))
                    .filter(|s| !s.is_empty())
                    .map(|s| s.parse().unwrap())
                    .collect();
                (code.parse().unwrap(), numbers)
            })
            .collect()
    }

    #[test]
    fn time_samples_are_the_frames_transposed() {
        let design = design();
        let text = usda(&design, GltfOptions::default(), Spacing::Uniform);
        assert!(text.starts_with("#usda 1.0\n"));
        assert!(text.contains("upAxis = \"Z\""));
        assert!(text.contains("metersPerUnit = 1\n"));
        // 8 steps in 5 seconds
        assert!(text.contains("timeCodesPerSecond = 1.6\n"));
        assert!(text.contains("uniform token type = \"linear\""));
        let samples = samples(&text);
        assert_eq!(samples.len(), 9);
        for (k, (code, numbers)) in samples.iter().enumerate() {
            assert_eq!(*code, k);
            let m = design.motion.matrix_at(k as f64 / 8.0).unwrap();
            let read = Matrix4::from_row_slice(numbers);
            assert!((read.transpose() - m).amax() < 1e-15, "frame {k}");
        }
    }

    #[test]
    fn arc_spacing_and_a_camera_and_minus_y_up() {
        let design = design();
        let camera = Camera::try_new(CameraConvention::OpenCv, 40.0).unwrap();
        let gltf = GltfOptions {
            up: UpAxis::MinusY,
            camera: Some(camera),
            ..Default::default()
        };
        let text = usda(&design, gltf, Spacing::Arc);
        assert!(text.contains("upAxis = \"Y\""));
        assert!(text.contains("def Camera \"camera\""));
        assert!(text.contains("float xformOp:rotateX = 180"));
        let us = design.motion.arc_table().unwrap().parameters(8).unwrap();
        for (k, (_, numbers)) in samples(&text).iter().enumerate() {
            let m = design.motion.matrix_at(us[k]).unwrap();
            // -y up: diag(1, -1, -1) M diag(1, -1, -1)
            let g = Matrix4::from_diagonal(&nalgebra::Vector4::new(1.0, -1.0, -1.0, 1.0));
            let read = Matrix4::from_row_slice(numbers).transpose();
            assert!((read - g * m * g).amax() < 1e-12, "frame {k}");
        }
        // vertical aperture 2 f tan(fov / 2)
        let want = 2.0 * 50.0 * 20f64.to_radians().tan();
        let line = text
            .lines()
            .find(|l| l.contains("verticalAperture"))
            .unwrap();
        let value: f64 = line.rsplit(' ').next().unwrap().parse().unwrap();
        assert!((value - want).abs() < 1e-12);
    }

    #[test]
    fn identifiers_are_usd_names() {
        assert_eq!(identifier("fit dq"), "fit_dq");
        assert_eq!(identifier("3d-x"), "_3d_x");
    }
}
