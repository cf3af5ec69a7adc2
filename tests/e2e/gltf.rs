//! glTF output from the command line: containers by extension and `--format`, key times
//! from `--duration` or the file's own seconds, axes by `--up`, and binary output
//! refused on a terminal.

use std::process::Command;

use base64::Engine as _;
use motion_tests::{MATRIX_HEADER, assert_ok, bin, cli, csv_rows};

use crate::{Scratch, json};

/// A glTF asset read by hand: the JSON document and its binary buffer.
struct Asset {
    doc: serde_json::Value,
    bin: Vec<u8>,
}

impl Asset {
    fn glb(bytes: &[u8]) -> Self {
        assert_eq!(&bytes[..4], b"glTF");
        let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        assert_eq!(word(4), 2, "version");
        assert_eq!(word(8), bytes.len(), "total length");
        let json_len = word(12);
        assert_eq!(&bytes[16..20], b"JSON");
        let doc = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
        let at = 20 + json_len;
        assert_eq!(&bytes[at + 4..at + 8], b"BIN\0");
        let bin = bytes[at + 8..at + 8 + word(at)].to_vec();
        Self { doc, bin }
    }

    fn gltf(text: &str) -> Self {
        let doc = json(text);
        let uri = doc["buffers"][0]["uri"].as_str().unwrap();
        let data = uri
            .strip_prefix("data:application/octet-stream;base64,")
            .unwrap();
        let bin = base64::engine::general_purpose::STANDARD
            .decode(data)
            .unwrap();
        Self { doc, bin }
    }

    /// The floats of accessor `index`.
    fn floats(&self, index: &serde_json::Value) -> Vec<f32> {
        let accessor = &self.doc["accessors"][index.as_u64().unwrap() as usize];
        let view = &self.doc["bufferViews"][accessor["bufferView"].as_u64().unwrap() as usize];
        let start = view["byteOffset"].as_u64().unwrap() as usize;
        let len = view["byteLength"].as_u64().unwrap() as usize;
        self.bin[start..start + len]
            .chunks(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect()
    }

    /// The first animation's key times and translations.
    fn keys(&self) -> (Vec<f32>, Vec<[f32; 3]>) {
        let samplers = &self.doc["animations"][0]["samplers"];
        let times = self.floats(&samplers[0]["input"]);
        let translations = self
            .floats(&samplers[0]["output"])
            .chunks(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        (times, translations)
    }
}

/// The CSV frames' translations, for the same motion.
fn csv_translations(s: &Scratch, args: &[&str]) -> Vec<[f64; 3]> {
    let mut all = vec!["fit"];
    all.extend_from_slice(args);
    let run = motion_tests::motion_cli(s.path(), &all, b"");
    assert_ok!(run);
    csv_rows(&run.stdout, MATRIX_HEADER)
        .iter()
        .map(|r| [r[4], r[8], r[12]])
        .collect()
}

#[test]
fn glb_by_extension_with_keys_over_the_duration_in_gltf_axes() {
    let s = Scratch::new();
    let run = cli!(s; "fit", "--resolution", "20", "-o", "motion.glb", "poses.txt");
    assert_ok!(run);
    assert!(run.stdout.is_empty());
    let asset = Asset::glb(&std::fs::read(s.join("motion.glb")).unwrap());
    assert_eq!(asset.doc["asset"]["version"], "2.0");
    assert_eq!(asset.doc["animations"][0]["name"], "interpolation dq");
    let (times, translations) = asset.keys();
    assert_eq!(times.len(), 21);
    assert_eq!(times[0], 0.0);
    assert_eq!(times[20], 5.0, "the default duration");
    // z-up: (x, y, z) is written (x, z, -y)
    let expected = csv_translations(&s, &["--resolution", "20", "poses.txt"]);
    for (t, e) in translations.iter().zip(&expected) {
        let want = [e[0], e[2], -e[1]];
        for i in 0..3 {
            assert!((t[i] as f64 - want[i]).abs() < 1e-6, "{t:?} {e:?}");
        }
    }
}

#[test]
fn gltf_to_a_pipe_with_duration_up_and_time_parameters() {
    let s = Scratch::new();
    let run = cli!(s; "bspline", "--format", "gltf", "--duration", "2.5", "--up", "y", "--resolution", "10", "poses.txt");
    assert_ok!(run);
    let asset = Asset::gltf(&run.stdout);
    assert_eq!(asset.doc["animations"][0]["name"], "bspline dq");
    let (times, translations) = asset.keys();
    assert_eq!(times[10], 2.5);
    assert!((times[4] - 1.0).abs() < 1e-6);
    // y-up: the numbers as they are
    let run = cli!(s; "bspline", "--resolution", "10", "poses.txt");
    let rows = csv_rows(&run.stdout, MATRIX_HEADER);
    for (t, r) in translations.iter().zip(&rows) {
        for (i, c) in [4, 8, 12].into_iter().enumerate() {
            assert!((t[i] as f64 - r[c]).abs() < 1e-6);
        }
    }
    // -y up: (x, y, z) is written (x, -y, -z); the extension .gltf picks the container
    let run =
        cli!(s; "bspline", "--up", "-y", "--resolution", "10", "-o", "down.gltf", "poses.txt");
    assert_ok!(run);
    let (_, down) = Asset::gltf(&s.read("down.gltf")).keys();
    for (a, b) in down.iter().zip(&translations) {
        assert_eq!([a[0], -a[1], -a[2]], *b);
    }
    // time parameters: keys at tau - tau_0 seconds, whatever the duration
    let tum = s.file(
        "run.tum",
        "100 0 0 0 0 0 0 1\n100.5 1 0 0 0 0 0 1\n101 2 1 0 0 0 0 1\n104 3 1 1 0 0 0 1\n",
    );
    let run = cli!(s; "fit", "--duration", "60", "--resolution", "8", "-o", "timed.glb", &tum);
    assert_ok!(run);
    let (times, _) = Asset::glb(&std::fs::read(s.join("timed.glb")).unwrap()).keys();
    assert_eq!(times, (0..=8).map(|z| 0.5 * z as f32).collect::<Vec<_>>());
}

/// On a pseudo-terminal (util-linux `script`), `--format glb` to standard output is
/// refused and nothing reaches the terminal; `--format gltf` text is written.
#[test]
fn glb_is_refused_on_a_terminal() {
    if Command::new("script").arg("--version").output().is_err() {
        eprintln!(
            "WARNING: no `script` command: the terminal refusal is checked by unit test only"
        );
        return;
    }
    let s = Scratch::new();
    let on_terminal = |format: &str| {
        let command = format!(
            "{} fit --format {format} --resolution 2 poses.txt",
            bin("motion-cli").display()
        );
        Command::new("script")
            .current_dir(s.path())
            .args(["-qec", &command, "/dev/null"])
            .stdin(std::process::Stdio::null())
            .output()
            .unwrap()
    };
    let out = on_terminal("glb");
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(
        text.contains("error: --format glb: binary output is not written to a terminal"),
        "{text}"
    );
    assert!(!text.contains("glTF"), "no binary on the terminal");
    let out = on_terminal("gltf");
    assert_eq!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stdout).contains("\"version\":\"2.0\""));
}

/// `sample` of a saved motion writes the very file `fit` wrote, time parameters and all.
#[test]
fn sample_of_a_saved_motion_writes_the_same_gltf() {
    let s = Scratch::new();
    let tum = s.file(
        "run.tum",
        "10 0 0 0 0 0 0 1\n11 1 0 0 0 0 0.2 1\n13 2 1 0 0 0 0.4 1\n14 3 1 1 0 0 0 1\n",
    );
    let fit = cli!(s; "fit", "--resolution", "12", "--up", "-y", "-o", "fit.glb", &tum);
    assert_ok!(fit);
    let saved = cli!(s; "fit", "--resolution", "12", "-o", "motion.json", &tum);
    assert_ok!(saved);
    let sample =
        cli!(s; "sample", "--resolution", "12", "--up", "-y", "-o", "sample.glb", "motion.json");
    assert_ok!(sample);
    let (a, b) = (
        std::fs::read(s.join("fit.glb")).unwrap(),
        std::fs::read(s.join("sample.glb")).unwrap(),
    );
    assert_eq!(a, b);
    let (times, _) = Asset::glb(&a).keys();
    assert_eq!(times.last(), Some(&4.0), "tau_m - tau_0");
}
