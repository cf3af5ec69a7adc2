//! Helpers for the end-to-end tests: the built binaries, run with arguments and
//! input, their output captured.

pub mod fuzzing;

/// The Rust blocks of the user docs, compiled and run as doc tests, so that their
/// examples keep working.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

/// See [`ReadmeDoctests`].
#[cfg(doctest)]
#[doc = include_str!("../docs/cli.md")]
pub struct CliDocDoctests;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;

/// The workspace root.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap_or(Path::new("."))
}

/// The path of a workspace binary, built once per test run (in the profile the tests
/// run in), so `cargo test -p motion-tests` works on its own too.
///
/// # Panics
/// When cargo cannot be run or the build fails (every test needs the binaries).
pub fn bin(package: &str) -> PathBuf {
    static BUILT: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    let dir = BUILT.get_or_init(|| {
        let exe = std::env::current_exe().map_err(|e| e.to_string())?;
        // target/<profile>/deps/e2e-hash -> target/<profile>
        let profile_dir = exe
            .parent()
            .and_then(Path::parent)
            .ok_or("no target directory")?
            .to_path_buf();
        let release = profile_dir.file_name().is_some_and(|n| n == "release");
        let mut cargo = Command::new(option_env!("CARGO").unwrap_or("cargo"));
        cargo.current_dir(root()).args([
            "build",
            "--quiet",
            "-p",
            "motion-cli",
            "--bin",
            "motion-cli",
        ]);
        if release {
            cargo.arg("--release");
        }
        let status = cargo
            .status()
            .map_err(|e| format!("cannot run cargo: {e}"))?;
        if !status.success() {
            return Err("cargo build of motion-cli failed".into());
        }
        Ok(profile_dir)
    });
    match dir {
        Ok(dir) => dir.join(package),
        Err(e) => panic!("{e}"),
    }
}

/// What a run of a binary did.
#[derive(Debug)]
pub struct Run {
    /// Exit status code (`None` if killed by a signal).
    pub code: Option<i32>,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
}

impl Run {
    /// The lines of standard error that start with `error:`.
    pub fn error_lines(&self) -> Vec<&str> {
        self.stderr
            .lines()
            .filter(|l| l.starts_with("error:"))
            .collect()
    }
}

impl From<Output> for Run {
    fn from(o: Output) -> Self {
        Self {
            code: o.status.code(),
            stdout: String::from_utf8_lossy(&o.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
        }
    }
}

/// Runs `motion-cli` with `args` in `dir`, feeding `stdin`.
///
/// # Panics
/// When the binary cannot be built, started or waited for (as [`bin`]).
pub fn motion_cli(dir: &Path, args: &[&str], stdin: &[u8]) -> Run {
    use std::io::Write;
    let mut child = Command::new(bin("motion-cli"))
        .current_dir(dir)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start motion-cli: {e}"));
    if let Some(mut input) = child.stdin.take() {
        // the program may exit before reading everything
        let _ = input.write_all(stdin);
    }
    child
        .wait_with_output()
        .expect("motion-cli did not finish")
        .into()
}

/// Parses CSV output into rows of numbers, checking the header.
///
/// # Panics
/// When the first line is not `header` or a field is not a number: the output is
/// wrong, so the test fails there.
pub fn csv_rows(text: &str, header: &str) -> Vec<Vec<f64>> {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(header), "CSV header");
    lines
        .map(|l| {
            l.split(',')
                .map(|v| {
                    v.parse::<f64>()
                        .unwrap_or_else(|_| panic!("not a number: {v} in {l}"))
                })
                .collect()
        })
        .collect()
}

/// The CSV header of matrix output.
pub const MATRIX_HEADER: &str = "u,m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23,m30,m31,m32,m33";

/// Runs motion-cli in a directory and binds the run: `cli!(dir; "fit", "x.txt")`, or
/// with standard input: `cli!(dir, stdin = bytes; "fit", "-")`.
#[macro_export]
macro_rules! cli {
    ($dir:expr; $($arg:expr),* $(,)?) => {
        $crate::motion_cli($dir.as_ref(), &[$(AsRef::<str>::as_ref(&$arg)),*], b"")
    };
    ($dir:expr, stdin = $input:expr; $($arg:expr),* $(,)?) => {
        $crate::motion_cli($dir.as_ref(), &[$(AsRef::<str>::as_ref(&$arg)),*], $input)
    };
}

/// Asserts a run failed with status 1 and exactly one error line starting with `$start`.
#[macro_export]
macro_rules! assert_error {
    ($run:expr, $start:expr) => {{
        let run = &$run;
        assert_eq!(run.code, Some(1), "status; stderr: {}", run.stderr);
        let errors = run.error_lines();
        assert_eq!(errors.len(), 1, "one error line; stderr: {}", run.stderr);
        assert!(
            errors[0].starts_with(&format!("error: {}", $start)),
            "expected `error: {}`, got `{}`",
            $start,
            errors[0]
        );
        assert!(
            run.stdout.is_empty() || !run.stdout.contains("m00"),
            "no output on error"
        );
    }};
}

/// Asserts a run succeeded.
#[macro_export]
macro_rules! assert_ok {
    ($run:expr) => {{
        let run = &$run;
        assert_eq!(run.code, Some(0), "status; stderr: {}", run.stderr);
    }};
}
