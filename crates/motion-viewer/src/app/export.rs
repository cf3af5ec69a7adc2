//! Writing files: a motion with the CLI's writer, and the (edited) poses. Both write
//! atomically, as the CLI does: a temporary file beside the target, renamed over it
//! once everything is written, so a failure never leaves a partial file.

use std::io::{BufWriter, Write};
use std::path::Path;

use motion_core::arc::Spacing;
use motion_io::{
    Camera, CameraConvention, DEFAULT_FOV, Export, InputFormat, OutputFormat, Sampling,
    write_motion_with, write_poses,
};

use super::ViewerApp;
use super::time::TimeAxis;
use crate::error::{ViewerError, WriteProblem};
use crate::layers::MotionKind;

/// How an export samples its motions and what the animation moves, as motion-cli's
/// `--spacing`, `--camera` and `--fov` say it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExportOptions {
    /// Frames at equal steps of `u`, or of arc length: constant speed (docs/math.md
    /// §16).
    pub spacing: Spacing,
    /// glTF and USD: animate a camera looking this way instead of the axes
    /// (docs/math.md §17); the other formats have no camera.
    pub camera: Option<CameraConvention>,
    /// The camera's vertical field of view in degrees, in `(0, 180)`.
    pub fov: f64,
}

impl Default for ExportOptions {
    fn default() -> Self {
        Self {
            spacing: Spacing::Uniform,
            camera: None,
            fov: DEFAULT_FOV,
        }
    }
}

impl ExportOptions {
    /// The camera to animate in `format`: `None` without one, or for a format that has
    /// none.
    ///
    /// # Errors
    /// [`MotionError::InvalidFieldOfView`](motion_core::MotionError::InvalidFieldOfView)
    /// for a field of view outside `(0, 180)`.
    pub fn camera_for(
        &self,
        format: OutputFormat,
    ) -> Result<Option<Camera>, motion_core::MotionError> {
        let animated = matches!(
            format,
            OutputFormat::Glb | OutputFormat::Gltf | OutputFormat::Usda
        );
        self.camera
            .filter(|_| animated)
            .map(|c| Camera::try_new(c, self.fov))
            .transpose()
    }
}

/// Writes `path` through `write`, atomically: the bytes go to a temporary file in the
/// same directory, which replaces `path` only when `write` and the flush succeeded.
/// On failure the old file (if any) is untouched and the temporary is removed.
///
/// # Errors
/// [`ViewerError::Write`] naming `path`, with the file system's or the writer's reason.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> Result<(), WriteProblem>,
) -> Result<(), ViewerError> {
    let fail = |error: WriteProblem| ViewerError::Write {
        path: path.to_path_buf(),
        error,
    };
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    builder.prefix(".motion-viewer.").suffix(".tmp");
    // an existing file keeps its permissions; a new one gets what File::create gives
    // (0o666 less the umask, which the open call applies)
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        let mode = std::fs::metadata(path).map_or(0o666, |m| m.permissions().mode() & 0o7777);
        builder.permissions(std::fs::Permissions::from_mode(mode));
    }
    let temp = builder.tempfile_in(dir).map_err(|e| fail(e.into()))?;
    let mut out = BufWriter::with_capacity(1 << 20, temp);
    write(&mut out).map_err(fail)?;
    let temp = out.into_inner().map_err(|e| fail(e.into_error().into()))?;
    temp.as_file().sync_all().map_err(|e| fail(e.into()))?;
    temp.persist(path).map_err(|e| fail(e.error.into()))?;
    Ok(())
}

impl ViewerApp {
    /// Writes motion `kind` (shown and computed) to `path` with the CLI's writer, spaced
    /// and with the camera of [`ExportOptions`]; returns the note for the user.
    ///
    /// # Errors
    /// [`ViewerError::NotComputed`] for a hidden or uncomputed motion,
    /// [`ViewerError::Motion`] for a field of view outside `(0, 180)`,
    /// [`ViewerError::Write`] when the file cannot be written (the old one stays).
    pub(super) fn export_motion(
        &self,
        kind: MotionKind,
        format: OutputFormat,
        path: &Path,
    ) -> Result<String, ViewerError> {
        let result = self
            .motion(kind)
            .ok_or(ViewerError::NotComputed(kind.label()))?;
        // the fit's own span (a closed loop's ends one step after its last time), as
        // motion-cli fit writes it
        let time_span = result.time.as_ref().map(TimeAxis::span);
        let closed = result.spec.fit_options().is_some_and(|o| o.closed);
        // a loop's span ends one step after its last time: its data times do not fill it
        let data_times = time_span.and(self.doc.timestamps()).filter(|_| !closed);
        let export = Export {
            design: &result.design,
            resolution: result.resolution,
            velocities: false,
            time_span,
            data_times,
            residuals: result.residuals.as_ref(),
            gltf: motion_io::GltfOptions {
                camera: self.export_options.camera_for(format)?,
                ..self.gltf_options()
            },
        };
        let sampling = Sampling {
            spacing: self.export_options.spacing,
            ..Sampling::default()
        };
        write_atomically(path, |out| {
            Ok(write_motion_with(format, &export, &sampling, out)?)
        })?;
        let spaced = match self.export_options.spacing {
            Spacing::Uniform => "",
            Spacing::Arc => " at equal arc length",
        };
        Ok(format!(
            "wrote {} frames{spaced} of the {} motion to {}",
            result.resolution + 1,
            kind.label(),
            path.display()
        ))
    }

    /// Writes the (edited) poses to `path`: the format its extension names (`.json`,
    /// `.tum`, `.kitti`), else the format they were read in. Then shows that file.
    ///
    /// # Errors
    /// [`ViewerError::Write`] when the file cannot be written (the old one stays).
    pub(super) fn save_poses(&mut self, path: &Path) -> Result<String, ViewerError> {
        let format = match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("json") => InputFormat::Json,
            Some("tum") => InputFormat::Tum,
            Some("kitti") => InputFormat::Kitti,
            _ => self.doc.format(),
        };
        write_atomically(path, |out| {
            Ok(write_poses(
                &self.doc.poses,
                self.doc.timestamps(),
                format,
                out,
            )?)
        })?;
        // What was saved becomes what is shown, edits included, without a new framing.
        self.doc.edited = false;
        self.show_saved(path);
        Ok(format!(
            "saved {} poses ({format}) to {}",
            self.doc.poses.len(),
            path.display()
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::{Action, ExportChoice};
    use std::sync::Arc;
    use std::time::Duration;

    /// The app with its motions computed.
    fn app() -> ViewerApp {
        let mut app =
            ViewerApp::with_wake(Default::default(), &Default::default(), Arc::new(|| {}));
        assert!(app.wait_idle(Duration::from_secs(60)), "motions computed");
        app
    }

    /// Exports the dual-quaternion fit as `format` with `options` to `path`; the status.
    fn export(
        app: &mut ViewerApp,
        format: OutputFormat,
        options: ExportOptions,
        path: &Path,
    ) -> String {
        app.apply(Action::SetExport(ExportChoice {
            kind: MotionKind::DualQuat,
            format,
            scene: false,
        }));
        app.apply(Action::SetExportOptions(options));
        app.apply(Action::Export(path.to_path_buf()));
        app.status().unwrap_or_default().to_owned()
    }

    /// The lines of the `Xform`'s time samples.
    fn time_samples(text: &str) -> Vec<&str> {
        let start = text
            .find("xformOp:transform.timeSamples = {")
            .expect("time samples");
        let body = &text[start..];
        let end = body.find("\n        }").expect("their end");
        body[..end].lines().skip(1).collect()
    }

    #[test]
    fn usd_export_has_the_up_axis_and_a_time_sample_per_frame() {
        let dir = tempfile::tempdir().unwrap();
        let mut app = app();
        let frames = app.motion(MotionKind::DualQuat).unwrap().resolution + 1;
        let path = dir.path().join("dq.usda");
        let note = export(
            &mut app,
            OutputFormat::Usda,
            ExportOptions::default(),
            &path,
        );
        assert!(note.contains(&format!("wrote {frames} frames")), "{note}");
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.starts_with("#usda 1.0"),
            "{}",
            &text[..40.min(text.len())]
        );
        assert!(text.contains("upAxis = \"Z\""), "the view's +z up");
        let samples = time_samples(&text);
        assert_eq!(samples.len(), frames);
        for (k, line) in samples.iter().enumerate() {
            assert!(line.trim_start().starts_with(&format!("{k}: ")), "{line}");
        }
        assert!(!text.contains("def Camera"));

        // a camera when asked for, and its field of view checked before writing
        let camera = ExportOptions {
            camera: Some(CameraConvention::OpenCv),
            fov: 40.0,
            ..ExportOptions::default()
        };
        let cam = dir.path().join("camera.usda");
        export(&mut app, OutputFormat::Usda, camera, &cam);
        assert!(
            std::fs::read_to_string(&cam)
                .unwrap()
                .contains("def Camera \"camera\"")
        );
        let bad = dir.path().join("bad.usda");
        let note = export(
            &mut app,
            OutputFormat::Usda,
            ExportOptions {
                fov: 180.0,
                ..camera
            },
            &bad,
        );
        assert!(note.contains("field of view 180"), "{note}");
        assert!(!bad.exists());
    }

    #[test]
    fn mcap_export_reads_back_as_the_frames() {
        let dir = tempfile::tempdir().unwrap();
        let mut app = app();
        let motion = app
            .motion(MotionKind::DualQuat)
            .unwrap()
            .design
            .motion
            .clone();
        let resolution = app.motion(MotionKind::DualQuat).unwrap().resolution;
        for spacing in Spacing::ALL {
            let path = dir.path().join(format!("dq-{}.mcap", spacing.name()));
            let options = ExportOptions {
                spacing,
                ..ExportOptions::default()
            };
            let note = export(&mut app, OutputFormat::Mcap, options, &path);
            assert!(note.contains("wrote"), "{note}");
            let read = motion_io::read_path(&path, &motion_io::ReadOptions::new()).unwrap();
            assert_eq!(read.format, InputFormat::Mcap);
            let us = motion.spaced_parameters(resolution, spacing).unwrap();
            assert_eq!(read.poses.len(), us.len());
            for (k, (pose, u)) in read.poses.iter().zip(&us).enumerate() {
                let want = motion.pose_at(*u).unwrap();
                assert!(pose.approx_eq(&want, 1e-12), "{spacing:?} frame {k}");
            }
            // without times, a frame's stamp is its u in seconds
            let ns = read.timestamps.unwrap().nanoseconds().unwrap().to_vec();
            assert_eq!(ns[resolution], 1_000_000_000);
        }
    }

    fn leftovers(dir: &Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect()
    }

    #[test]
    fn a_failed_write_keeps_the_old_file_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("motion.csv");
        std::fs::write(&path, "old contents\n").unwrap();
        let e = write_atomically(&path, |out| {
            out.write_all(b"half a motion")?;
            Err(std::io::Error::other("the writer gave up").into())
        })
        .unwrap_err();
        assert!(
            e.to_string().contains("cannot write") && e.to_string().contains("gave up"),
            "{e}"
        );
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old contents\n");
        assert_eq!(leftovers(dir.path()), ["motion.csv"]);
    }

    #[test]
    fn a_successful_write_replaces_the_file_whole() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("motion.csv");
        std::fs::write(&path, "old contents that are longer\n").unwrap();
        write_atomically(&path, |out| Ok(out.write_all(b"new\n")?)).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new\n");
        assert_eq!(leftovers(dir.path()), ["motion.csv"]);
    }

    #[cfg(unix)]
    #[test]
    fn permissions_are_kept_or_as_a_new_file_gets() {
        use std::os::unix::fs::PermissionsExt as _;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("kept.txt");
        std::fs::write(&path, "x").unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o640)).unwrap();
        write_atomically(&path, |out| Ok(out.write_all(b"y")?)).unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&path), 0o640);
        let fresh = dir.path().join("fresh.txt");
        write_atomically(&fresh, |out| Ok(out.write_all(b"z")?)).unwrap();
        let created = dir.path().join("created.txt");
        std::fs::File::create(&created).unwrap();
        assert_eq!(mode(&fresh), mode(&created));
    }

    #[test]
    fn a_missing_directory_is_an_error_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no such dir").join("m.csv");
        let e = write_atomically(&path, |_| Ok(())).unwrap_err();
        assert!(e.to_string().contains("m.csv"), "{e}");
    }
}
