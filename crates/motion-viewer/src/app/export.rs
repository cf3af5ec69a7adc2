//! Writing files: a motion with the CLI's writer, and the (edited) poses. Both write
//! atomically, as the CLI does: a temporary file beside the target, renamed over it
//! once everything is written, so a failure never leaves a partial file.

use std::io::{BufWriter, Write};
use std::path::Path;

use motion_core::design::Parametrization;
use motion_io::{Export, InputFormat, OutputFormat, write_motion, write_poses};

use super::ViewerApp;
use crate::error::{ViewerError, WriteProblem};
use crate::layers::MotionKind;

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
    /// Writes motion `kind` (shown and computed) to `path` with the CLI's writer;
    /// returns the note for the user.
    ///
    /// # Errors
    /// [`ViewerError::NotComputed`] for a hidden or uncomputed motion,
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
        let time_span =
            if result.spec.fit_options().map(|o| o.params) == Some(Parametrization::Time) {
                self.doc.timestamps().and_then(|t| t.span())
            } else {
                None
            };
        let export = Export {
            design: &result.design,
            resolution: result.resolution,
            velocities: false,
            time_span,
            data_times: time_span.and(self.doc.timestamps()),
            residuals: result.residuals.as_ref(),
            gltf: self.gltf_options(),
        };
        write_atomically(path, |out| Ok(write_motion(format, &export, out)?))?;
        Ok(format!(
            "wrote {} frames of the {} motion to {}",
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
