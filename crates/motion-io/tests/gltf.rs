//! glTF export: every file passes the Khronos glTF-Validator with no errors and no
//! warnings, and reads back (with the `gltf` crate) to the motion's own matrices.

use std::path::{Path, PathBuf};
use std::process::Command;

use base64::Engine as _;
use motion_core::design::{
    ControlOptions, Design, FitOptions, Parametrization, control_motion, fit,
};
use motion_core::nalgebra::{Matrix3, Matrix4, Quaternion, UnitQuaternion, Vector3};
use motion_core::{Method, MotionError, Pose};
use motion_io::{
    AnimatedBody, Export, GltfContainer, GltfOptions, GltfScene, Markers, OutputFormat, TimeSpan,
    Timestamps, UpAxis, write_gltf, write_motion,
};

fn poses(count: usize) -> Vec<Pose> {
    (0..count)
        .map(|k| {
            let a = 0.7 * k as f64;
            Pose::try_from_xyzw(
                [0.3 * a.sin(), 0.2, (a / 2.0).sin(), (a / 2.0).cos()],
                [3.0 * a.cos(), 2.0 * a.sin(), 0.5 * a],
            )
            .unwrap()
        })
        .collect()
}

/// `G` written out, independently of `UpAxis`: world coordinates to glTF's.
fn g(up: UpAxis) -> Matrix3<f64> {
    match up {
        UpAxis::PlusZ => Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0),
        UpAxis::PlusY => Matrix3::identity(),
        UpAxis::MinusY => Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0),
    }
}

/// Blender's import of y-up glTF into its z-up world: `(x, y, z) -> (x, -z, y)`.
fn blender() -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0)
}

fn conjugate(m: &Matrix4<f64>, g: &Matrix3<f64>) -> Matrix4<f64> {
    let mut h = Matrix4::identity();
    h.fixed_view_mut::<3, 3>(0, 0).copy_from(g);
    h * m * h.transpose()
}

fn trs(t: [f32; 3], q: [f32; 4]) -> Matrix4<f64> {
    let q = UnitQuaternion::new_normalize(Quaternion::new(
        q[3] as f64,
        q[0] as f64,
        q[1] as f64,
        q[2] as f64,
    ));
    Pose::new(q, Vector3::new(t[0] as f64, t[1] as f64, t[2] as f64)).to_matrix()
}

/// A file read back: the document and its one buffer.
struct Asset {
    document: gltf::Document,
    buffer: Vec<u8>,
}

fn read(bytes: &[u8]) -> Asset {
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice(bytes).unwrap();
    assert_eq!(document.buffers().len(), 1);
    let buffer = match document.buffers().next().unwrap().source() {
        gltf::buffer::Source::Bin => blob.unwrap(),
        gltf::buffer::Source::Uri(uri) => {
            let data = uri
                .strip_prefix("data:application/octet-stream;base64,")
                .unwrap();
            base64::engine::general_purpose::STANDARD
                .decode(data)
                .unwrap()
        }
    };
    Asset { document, buffer }
}

/// Per animation: its node, key times and the node's matrix at each key.
fn animations(asset: &Asset) -> Vec<(usize, Vec<f32>, Vec<Matrix4<f64>>)> {
    let buffers = |_: gltf::Buffer| Some(&asset.buffer[..]);
    asset
        .document
        .animations()
        .map(|animation| {
            let (mut node, mut times) = (None, Vec::new());
            let (mut translations, mut rotations) = (Vec::new(), Vec::new());
            assert_eq!(
                animation.channels().count(),
                2,
                "translation and rotation only"
            );
            for channel in animation.channels() {
                assert_eq!(
                    channel.sampler().interpolation(),
                    gltf::animation::Interpolation::Linear
                );
                let reader = channel.reader(buffers);
                let inputs: Vec<f32> = reader.read_inputs().unwrap().collect();
                assert!(times.is_empty() || times == inputs);
                times = inputs;
                node = Some(channel.target().node().index());
                match reader.read_outputs().unwrap() {
                    gltf::animation::util::ReadOutputs::Translations(t) => {
                        translations = t.collect()
                    }
                    gltf::animation::util::ReadOutputs::Rotations(r) => {
                        rotations = r.into_f32().collect()
                    }
                    _ => panic!("a scale or weights channel"),
                }
            }
            // hemisphere-continuous: LINEAR turns the short way
            for w in rotations.windows(2) {
                let dot: f32 = w[0].iter().zip(&w[1]).map(|(a, b)| a * b).sum();
                assert!(dot > 0.0);
            }
            assert_eq!(translations.len(), times.len());
            let matrices = translations
                .iter()
                .zip(&rotations)
                .map(|(&t, &q)| trs(t, q))
                .collect();
            (node.unwrap(), times, matrices)
        })
        .collect()
}

/// `a` equals `b` to f32 precision: rotation entries to 1e-6, translations relative
/// to the motion's size.
fn assert_close(a: &Matrix4<f64>, b: &Matrix4<f64>, scale: f64, what: &str) {
    let r = (a.fixed_view::<3, 3>(0, 0) - b.fixed_view::<3, 3>(0, 0)).amax();
    let t = (a.fixed_view::<3, 1>(0, 3) - b.fixed_view::<3, 1>(0, 3)).amax();
    assert!(r < 1e-6, "{what}: rotation off by {r}");
    assert!(t < 4e-7 * scale, "{what}: translation off by {t}");
}

/// The validator's install folder (an npm prefix): `GLTF_VALIDATOR_DIR`, else
/// `target/tools/gltf-validator` in the workspace, where `scripts/test` puts it.
fn validator_dir() -> PathBuf {
    std::env::var_os("GLTF_VALIDATOR_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace().join("target/tools/gltf-validator"))
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn has(program: &str) -> bool {
    Command::new(program).arg("--version").output().is_ok()
}

/// Runs the Khronos glTF-Validator on `files`; asserts no errors and no warnings.
/// Installs it (npm) where missing; skips, loudly, only where node is absent.
fn validate(files: &[PathBuf]) {
    if !has("node") {
        eprintln!(
            "WARNING: node is not installed: the glTF files of this test were NOT checked by the \
             Khronos glTF-Validator (scripts/test installs node and the validator)"
        );
        return;
    }
    let dir = validator_dir();
    if !dir.join("node_modules/gltf-validator").is_dir() {
        assert!(
            has("npm"),
            "node without npm: cannot install gltf-validator"
        );
        let status = Command::new("npm")
            .args(["install", "--silent", "--no-audit", "--no-fund", "--prefix"])
            .arg(&dir)
            .arg("gltf-validator@2.0.0-dev.3.10")
            .status()
            .unwrap();
        assert!(status.success(), "npm install gltf-validator failed");
    }
    let out = Command::new("node")
        .arg(workspace().join("scripts/gltf-validate.cjs"))
        .arg(&dir)
        .args(files)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let reports: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(reports.len(), files.len());
    for r in reports {
        assert_eq!(r["errors"], 0, "{r}");
        assert_eq!(r["warnings"], 0, "{r}");
    }
}

struct Case {
    name: &'static str,
    design: Design,
    time_span: Option<TimeSpan>,
}

fn cases() -> Vec<Case> {
    let poses = poses(7);
    let times: Vec<f64> = (0..poses.len())
        .map(|k| 1000.0 + 0.4 * k as f64 + 0.05 * (k * k) as f64)
        .collect();
    let stamps = Timestamps::from_seconds(times.clone()).unwrap();
    let timed = FitOptions {
        params: Parametrization::Time,
        method: Method::Polar,
        control_points: Some(5),
        ..FitOptions::default()
    };
    vec![
        Case {
            name: "fit",
            design: fit(&poses, None, &FitOptions::default()).unwrap(),
            time_span: None,
        },
        Case {
            name: "bspline",
            design: control_motion(
                &poses,
                &ControlOptions {
                    degree: 2,
                    weights: Some(vec![1.0, 3.0, 1.0, 0.5, 1.0, 2.0, 1.0]),
                    ..ControlOptions::default()
                },
            )
            .unwrap(),
            time_span: None,
        },
        Case {
            name: "time",
            design: fit(&poses, Some(&stamps), &timed).unwrap(),
            time_span: stamps.span(),
        },
    ]
}

#[test]
fn motions_export_valid_gltf_that_reads_back_to_their_matrices() {
    let dir = tempfile_dir();
    let resolution = 300;
    let mut files = Vec::new();
    for case in cases() {
        for up in UpAxis::ALL {
            for format in [OutputFormat::Glb, OutputFormat::Gltf] {
                let duration = 2.5;
                let export = Export {
                    design: &case.design,
                    resolution,
                    velocities: false,
                    time_span: case.time_span,
                    data_times: None,
                    residuals: None,
                    gltf: GltfOptions {
                        duration,
                        up,
                        camera: None,
                    },
                };
                let mut bytes = Vec::new();
                write_motion(format, &export, &mut bytes).unwrap();
                let what = format!("{} {up} {format}", case.name);
                if format == OutputFormat::Glb {
                    assert_eq!(&bytes[..4], b"glTF");
                } else {
                    let v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
                    assert_eq!(v["asset"]["version"], "2.0");
                }
                let asset = read(&bytes);
                let anims = animations(&asset);
                assert_eq!(anims.len(), 1, "{what}");
                let (node, times, matrices) = &anims[0];
                assert_eq!(times.len(), resolution + 1);
                let span = case.time_span.map_or(duration, |s| s.seconds());
                let motion = &case.design.motion;
                let size = 10.0;
                for (z, (time, m)) in times.iter().zip(matrices).enumerate() {
                    let u = z as f64 / resolution as f64;
                    assert!(
                        (*time as f64 - u * span).abs() <= 1e-6 * span,
                        "{what}: key {z} at {time}"
                    );
                    let expected = motion.matrix_at(u).unwrap();
                    assert_close(m, &conjugate(&expected, &g(up)), size, &what);
                    if up == UpAxis::PlusZ {
                        // Blender's import shows the motion's own numbers
                        assert_close(&conjugate(m, &blender()), &expected, size, &what);
                    }
                }
                // the node rests at the first pose; the path is the origin's
                let doc = &asset.document;
                let n = doc.nodes().nth(*node).unwrap();
                let (t, q, s) = n.transform().decomposed();
                assert_eq!(s, [1.0; 3]);
                assert_close(&trs(t, q), &matrices[0], size, &what);
                let path = doc
                    .meshes()
                    .find(|m| m.name().is_some_and(|s| s.ends_with(" path")))
                    .unwrap();
                let prim = path.primitives().next().unwrap();
                assert_eq!(prim.mode(), gltf::mesh::Mode::LineStrip);
                let points: Vec<[f32; 3]> = prim
                    .reader(|_| Some(&asset.buffer[..]))
                    .read_positions()
                    .unwrap()
                    .collect();
                assert_eq!(points.len(), resolution + 1);
                for (p, m) in points.iter().zip(matrices) {
                    for i in 0..3 {
                        assert_eq!(p[i] as f64, m[(i, 3)]);
                    }
                }
                let file = dir.join(format!(
                    "{}-{}.{format}",
                    case.name,
                    up.name().replace('-', "minus")
                ));
                std::fs::write(&file, &bytes).unwrap();
                files.push(file);
            }
        }
    }
    files.push(scene_file(&dir));
    validate(&files);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Two bodies and the data poses as markers, in one file.
fn scene_file(dir: &Path) -> PathBuf {
    let data = poses(5);
    // alternating signs: the writer makes them continuous
    let signed: Vec<Pose> = data
        .iter()
        .enumerate()
        .map(|(k, p)| {
            if k % 2 == 1 {
                p.with_flipped_sign()
            } else {
                *p
            }
        })
        .collect();
    let times = [0.0, 0.5, 1.0, 2.0, 4.0];
    let bodies = [
        AnimatedBody {
            name: "dq",
            colour: [0.94, 0.1, 0.86],
            times: &times,
            poses: &signed,
        },
        AnimatedBody {
            name: "polar",
            colour: [0.16, 0.42, 1.0],
            times: &times[..4],
            poses: &data[1..],
        },
    ];
    let markers = [Markers {
        name: "data",
        colour: [1.0, 0.86, 0.1],
        poses: &data,
    }];
    let scene = GltfScene {
        bodies: &bodies,
        markers: &markers,
        up: UpAxis::MinusY,
        camera: None,
    };
    let mut bytes = Vec::new();
    write_gltf(&scene, GltfContainer::Glb, &mut bytes).unwrap();
    let asset = read(&bytes);
    let anims = animations(&asset);
    assert_eq!(anims.len(), 2);
    let names: Vec<&str> = asset
        .document
        .animations()
        .map(|a| a.name().unwrap())
        .collect();
    assert_eq!(names, ["dq", "polar"]);
    for ((node, t, matrices), body) in anims.iter().zip(&bodies) {
        assert_eq!(
            asset.document.nodes().nth(*node).unwrap().name(),
            Some(body.name)
        );
        assert_eq!(t.len(), body.times.len());
        for (m, p) in matrices.iter().zip(body.poses) {
            assert_close(
                m,
                &conjugate(&p.to_matrix(), &g(UpAxis::MinusY)),
                10.0,
                body.name,
            );
        }
    }
    // the markers: a group node whose children sit at the data poses
    let group = asset
        .document
        .nodes()
        .find(|n| n.name() == Some("data"))
        .unwrap();
    let children: Vec<_> = group.children().collect();
    assert_eq!(children.len(), data.len());
    for (k, (child, p)) in children.iter().zip(&data).enumerate() {
        assert_eq!(child.name(), Some(format!("data {k}").as_str()));
        let (t, q, _) = child.transform().decomposed();
        assert_close(
            &trs(t, q),
            &conjugate(&p.to_matrix(), &g(UpAxis::MinusY)),
            10.0,
            "marker",
        );
    }
    let file = dir.join("scene.glb");
    std::fs::write(&file, &bytes).unwrap();
    file
}

fn tempfile_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("motion-gltf-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn bad_key_times_and_durations_are_errors() {
    let data = poses(3);
    let body = |times: &'static [f64]| AnimatedBody {
        name: "m",
        colour: [1.0; 3],
        times,
        poses: &data,
    };
    let write = |b: AnimatedBody| {
        let scene = GltfScene {
            bodies: &[b],
            markers: &[],
            up: UpAxis::PlusZ,
            camera: None,
        };
        write_gltf(&scene, GltfContainer::Glb, &mut Vec::new())
    };
    assert!(matches!(
        write(body(&[0.0, 1.0])),
        Err(MotionError::TimestampCount { found: 2, poses: 3 })
    ));
    for (times, index) in [
        (&[-1.0, 0.0, 1.0][..], 0),
        (&[0.0, f64::NAN, 1.0][..], 1),
        (&[0.0, 1.0, 1.0][..], 2),
        // distinct in f64, equal in f32
        (&[0.0, 1.0, 1.0 + 1e-12][..], 2),
    ] {
        let times: &'static [f64] = Vec::leak(times.to_vec());
        match write(body(times)) {
            Err(MotionError::InvalidKeyTime { index: i, .. }) => assert_eq!(i, index),
            other => panic!("{times:?}: {other:?}"),
        }
    }
    let options = FitOptions {
        degree: 2,
        ..FitOptions::default()
    };
    let design = fit(&data, None, &options).unwrap();
    for duration in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let export = Export {
            design: &design,
            resolution: 10,
            velocities: false,
            time_span: None,
            data_times: None,
            residuals: None,
            gltf: GltfOptions {
                duration,
                up: UpAxis::PlusZ,
                camera: None,
            },
        };
        let err = write_motion(OutputFormat::Glb, &export, &mut Vec::new()).unwrap_err();
        assert!(matches!(err, MotionError::InvalidDuration { .. }), "{err}");
        assert!(err.to_string().contains("positive number of seconds"));
    }
}

#[test]
fn keys_at_given_parameters_match_the_grid() {
    use motion_io::AnimationKeys;
    let design = fit(&poses(6), None, &FitOptions::default()).unwrap();
    let grid = AnimationKeys::sample(&design.motion, 10, 2.0).unwrap();
    let us: Vec<f64> = (0..=10).map(|z| z as f64 / 10.0).collect();
    let at = AnimationKeys::at(&design.motion, &us, grid.times.clone()).unwrap();
    assert_eq!(grid.times.last(), Some(&2.0));
    for (a, b) in grid.poses.iter().zip(&at.poses) {
        assert!(a.approx_eq(b, 1e-12));
    }
    assert!(matches!(
        AnimationKeys::at(&design.motion, &us, vec![0.0]),
        Err(MotionError::TimestampCount {
            found: 1,
            poses: 11
        })
    ));
    assert!(matches!(
        AnimationKeys::sample(&design.motion, 10, 0.0),
        Err(MotionError::InvalidDuration { .. })
    ));
}

/// Sampling at given times: the keys sit at `tau - tau_0`, the poses are the motion's
/// there; times that repeat cannot key an animation.
#[test]
fn keys_at_sample_times() {
    use motion_io::{SampleTimes, Sampling, TimeUnit, Timestamps, write_motion_with};
    let data = poses(5);
    let texts = ["100.0", "100.5", "101.5", "102.0", "104.0"];
    let stamps = Timestamps::parse_texts(texts, TimeUnit::Seconds).unwrap();
    let options = FitOptions {
        params: Parametrization::Time,
        ..FitOptions::default()
    };
    let design = fit(&data, Some(&stamps), &options).unwrap();
    let span = stamps.span().unwrap();
    let export = Export {
        design: &design,
        resolution: 3,
        velocities: false,
        time_span: Some(span),
        data_times: None,
        residuals: None,
        gltf: GltfOptions::default(),
    };
    let rate = SampleTimes::rate(span, 4.0).unwrap();
    let sampling = Sampling {
        times: Some(&rate),
        ..Default::default()
    };
    let mut bytes = Vec::new();
    write_motion_with(OutputFormat::Glb, &export, &sampling, &mut bytes).unwrap();
    let anims = animations(&read(&bytes));
    let (_, times, matrices) = &anims[0];
    assert_eq!(times.len(), 17, "4 Hz over 4 s");
    for (k, (t, m)) in times.iter().zip(matrices).enumerate() {
        assert!((*t as f64 - 0.25 * k as f64).abs() < 1e-6);
        let expected = design.motion.matrix_at(k as f64 / 16.0).unwrap();
        assert_close(m, &conjugate(&expected, &g(UpAxis::PlusZ)), 10.0, "rate");
    }
    let repeated = Timestamps::parse_texts(["101", "101"], TimeUnit::Seconds).unwrap();
    let at = SampleTimes::at(&repeated, span, false).unwrap();
    let sampling = Sampling {
        times: Some(&at),
        ..Default::default()
    };
    let err = write_motion_with(OutputFormat::Gltf, &export, &sampling, &mut Vec::new());
    assert!(
        matches!(err, Err(MotionError::InvalidKeyTime { index: 1, .. })),
        "{err:?}"
    );
}

/// Cameras (docs/math.md §17) at constant speed (§16): the node's rotation is
/// `G R_cam`, `R_cam = R diag(1, -1, -1)` for opencv and `R` for opengl; Blender's
/// import (`B (G R_cam)`, the importer's quarter turn for cameras undoing the change
/// of axes) shows `R_cam` for z-up data; the keys are at `k T / N` and the arc
/// parameters; every file validator-clean.
#[test]
fn cameras_at_constant_speed_are_valid_and_turned_by_the_convention() {
    use motion_core::arc::Spacing;
    use motion_io::{Camera, CameraConvention, Sampling, write_motion_with};
    // its own folder: the other test removes the shared one when it ends
    let dir = tempfile_dir().with_extension("cameras");
    std::fs::create_dir_all(&dir).unwrap();
    let resolution = 60;
    let design = fit(&poses(7), None, &FitOptions::default()).unwrap();
    let motion = &design.motion;
    let us = motion.arc_table().unwrap().parameters(resolution).unwrap();
    let flip = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
    let mut files = Vec::new();
    for convention in CameraConvention::ALL {
        for up in UpAxis::ALL {
            for format in [OutputFormat::Glb, OutputFormat::Gltf] {
                let what = format!("{} {up} {format}", convention.name());
                let export = Export {
                    design: &design,
                    resolution,
                    velocities: false,
                    time_span: None,
                    data_times: None,
                    residuals: None,
                    gltf: GltfOptions {
                        duration: 3.0,
                        up,
                        camera: Some(Camera::try_new(convention, 45.0).unwrap()),
                    },
                };
                let sampling = Sampling {
                    spacing: Spacing::Arc,
                    ..Default::default()
                };
                let mut bytes = Vec::new();
                write_motion_with(format, &export, &sampling, &mut bytes).unwrap();
                let asset = read(&bytes);
                let camera = asset.document.cameras().next().expect("a camera");
                match camera.projection() {
                    gltf::camera::Projection::Perspective(p) => {
                        assert!(
                            (p.yfov() as f64 - 45f64.to_radians()).abs() < 1e-6,
                            "{what}"
                        )
                    }
                    _ => panic!("{what}: not perspective"),
                }
                let anims = animations(&asset);
                let (node, times, matrices) = &anims[0];
                let n = asset.document.nodes().nth(*node).unwrap();
                assert!(n.camera().is_some() && n.mesh().is_none(), "{what}");
                // no body mesh nor its material left unused: the path alone
                let meshes: Vec<_> = asset.document.meshes().filter_map(|m| m.name()).collect();
                assert_eq!(meshes, ["interpolation dq path"], "{what}");
                assert_eq!(asset.document.materials().count(), 1, "{what}");
                assert_eq!(times.len(), resolution + 1);
                for (k, (time, m)) in times.iter().zip(matrices).enumerate() {
                    let t = k as f64 / resolution as f64 * 3.0;
                    assert!((*time as f64 - t).abs() < 1e-6, "{what}: key {k} at {time}");
                    let pose = motion.matrix_at(us[k]).unwrap();
                    let r = pose.fixed_view::<3, 3>(0, 0).into_owned();
                    let r_cam = match convention {
                        CameraConvention::OpenCv => r * flip,
                        CameraConvention::OpenGl => r,
                    };
                    let rot = m.fixed_view::<3, 3>(0, 0).into_owned();
                    assert!((rot - g(up) * r_cam).amax() < 1e-6, "{what}: key {k}");
                    let t = m.fixed_view::<3, 1>(0, 3).into_owned();
                    let want = g(up) * pose.fixed_view::<3, 1>(0, 3);
                    assert!((t - want).amax() < 1e-5, "{what}: key {k}");
                    if up == UpAxis::PlusZ {
                        assert!((blender() * rot - r_cam).amax() < 1e-6, "{what}: Blender");
                    }
                }
                let file = dir.join(format!(
                    "camera-{}-{}.{format}",
                    convention.name(),
                    up.name().replace('-', "minus")
                ));
                std::fs::write(&file, &bytes).unwrap();
                files.push(file);
            }
        }
    }
    validate(&files);
    std::fs::remove_dir_all(&dir).unwrap();
}
