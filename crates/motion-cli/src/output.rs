//! Writing results: atomically to regular files, directly to anything else.

use std::fs::{self, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::Path;

use anyhow::{Context, bail};
use motion_core::MotionError;

/// Writes through `write` to `path`, or to standard output when there is none.
///
/// A regular file (or a new one) is written to a temporary beside it and renamed over it
/// only when everything succeeded, so an error never leaves a partial file and never
/// destroys the old one; the input file is never overwritten. Anything else (`/dev/null`,
/// a pipe, a terminal) is opened and written directly, never replaced.
pub fn write_to(
    path: Option<&Path>,
    input: Option<&Path>,
    write: impl FnOnce(&mut dyn Write) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let Some(path) = path.filter(|p| p.as_os_str() != "-") else {
        let mut out = BufWriter::with_capacity(1 << 20, io::stdout().lock());
        return write(&mut out);
    };
    let name = path.display();
    let existing = check_destination(path, input)?;
    match &existing {
        Some(meta) if !meta.is_file() => {
            let file = OpenOptions::new()
                .write(true)
                .open(path)
                .with_context(|| format!("-o {name}: cannot open"))?;
            let mut out = BufWriter::with_capacity(1 << 20, file);
            return write(&mut out).with_context(|| format!("-o {name}"));
        }
        _ => {}
    }
    let dir = parent_dir(path);
    let prefix = format!(
        ".{}.",
        path.file_name()
            .map_or("output".into(), |n| n.to_string_lossy())
    );
    let temp = temp_in(dir, existing.as_ref(), &prefix).with_context(|| {
        format!(
            "-o {name}: cannot create a temporary file in {}",
            dir.display()
        )
    })?;
    let mut out = BufWriter::with_capacity(1 << 20, temp);
    write(&mut out).with_context(|| format!("-o {name}"))?;
    let temp = out
        .into_inner()
        .map_err(|e| e.into_error())
        .with_context(|| format!("-o {name}"))?;
    temp.as_file()
        .sync_all()
        .with_context(|| format!("-o {name}"))?;
    temp.persist(path)
        .map_err(|e| e.error)
        .with_context(|| format!("-o {name}: cannot replace the file"))?;
    Ok(())
}

/// The directory `path` is in: `.` for a bare file name.
pub fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// A temporary file in `dir`, named `prefix`... `.tmp`, with the permissions of the file
/// it will replace (`existing`; the default for a new file otherwise), to be renamed
/// over that file once it is whole.
///
/// # Errors
/// When the file cannot be created in `dir`.
pub fn temp_in(
    dir: &Path,
    existing: Option<&fs::Metadata>,
    prefix: &str,
) -> io::Result<tempfile::NamedTempFile> {
    let mode = existing.map_or(0o666, |m| m.permissions().mode() & 0o7777);
    tempfile::Builder::new()
        .prefix(prefix)
        .suffix(".tmp")
        .permissions(fs::Permissions::from_mode(mode))
        .tempfile_in(dir)
}

/// The checks [`write_to`] makes before it writes to `path`: that it can be looked at,
/// is not the input file and is not a directory. Its metadata, `None` for a new file.
/// A command that writes several files checks them all first, so that one refused
/// leaves none written.
pub fn check_destination(
    path: &Path,
    input: Option<&Path>,
) -> anyhow::Result<Option<fs::Metadata>> {
    let name = path.display();
    let existing = match fs::metadata(path) {
        Ok(meta) => Some(meta),
        Err(e) if e.kind() == io::ErrorKind::NotFound => None,
        Err(e) => return Err(e).with_context(|| format!("-o {name}: cannot write there")),
    };
    if let (Some(meta), Some(input)) = (&existing, input)
        && let Ok(input_meta) = fs::metadata(input)
        && meta.dev() == input_meta.dev()
        && meta.ino() == input_meta.ino()
    {
        bail!("-o {name}: that is the input file; choose another output file");
    }
    if existing.as_ref().is_some_and(fs::Metadata::is_dir) {
        bail!("-o {name}: is a directory; give a file name");
    }
    Ok(existing)
}

/// Whether an error comes from writing to a pipe whose reader has gone.
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        cause.downcast_ref::<io::Error>().is_some_and(|io| io.kind() == io::ErrorKind::BrokenPipe)
            || matches!(cause.downcast_ref::<MotionError>(), Some(MotionError::Io(io)) if io.kind() == io::ErrorKind::BrokenPipe)
    })
}
