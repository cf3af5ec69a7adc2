//! End-to-end tests: the built binaries run on real files.

mod bags;
mod closed;
mod commands;
mod design;
mod docs;
mod errors;
mod eval;
mod files;
mod formats;
mod fuzz_corpus;
mod gaps;
mod gltf;
mod golden;
mod saved;
mod timed;

use std::path::{Path, PathBuf};

/// A scratch directory holding a copy of the bundled default poses as `poses.txt`.
#[derive(Debug)]
pub(crate) struct Scratch {
    dir: tempfile::TempDir,
}

impl Default for Scratch {
    fn default() -> Self {
        Self::new()
    }
}

impl Scratch {
    pub(crate) fn new() -> Self {
        let dir = tempfile::tempdir().expect("temporary directory");
        std::fs::copy(
            motion_tests::root().join("assets/poses.txt"),
            dir.path().join("poses.txt"),
        )
        .expect("copy poses");
        Self { dir }
    }

    pub(crate) fn path(&self) -> &Path {
        self.dir.path()
    }

    /// Writes a file and returns its name.
    pub(crate) fn file(&self, name: &str, contents: impl AsRef<[u8]>) -> String {
        std::fs::write(self.dir.path().join(name), contents).expect("write test file");
        name.to_string()
    }

    pub(crate) fn join(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    pub(crate) fn read(&self, name: &str) -> String {
        std::fs::read_to_string(self.join(name)).unwrap_or_else(|e| panic!("read {name}: {e}"))
    }

    /// The names of the files in the directory, sorted.
    pub(crate) fn listing(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(self.path())
            .expect("list")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        self.path()
    }
}

/// The bundled poses as (quaternion xyzw, translation).
pub(crate) fn default_poses() -> Vec<([f64; 4], [f64; 3])> {
    let text = std::fs::read_to_string(motion_tests::root().join("assets/poses.txt"))
        .expect("assets/poses.txt");
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            l.split_whitespace()
                .map(|v| v.parse().expect("number"))
                .collect()
        })
        .collect();
    let n = rows.len() / 2;
    (0..n)
        .map(|k| {
            (
                [rows[k][0], rows[k][1], rows[k][2], rows[k][3]],
                [rows[n + k][0], rows[n + k][1], rows[n + k][2]],
            )
        })
        .collect()
}

/// Parses JSON output.
pub(crate) fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text)
        .unwrap_or_else(|e| panic!("invalid JSON ({e}): {}", &text[..text.len().min(300)]))
}

/// Numbers of a JSON array.
pub(crate) fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}
