//! Golden files for the bundled default, and the README's sample output.
//!
//! `UPDATE_GOLDEN=1 cargo test -p motion-tests golden` rewrites the files after an
//! intended change; review the diff before committing it.

use motion_tests::{assert_ok, cli, root};

use crate::Scratch;

const GOLDEN: &[(&str, &[&str])] = &[
    (
        "fit-degree3-ctrl4.csv",
        &["fit", "--degree", "3", "--ctrl", "4", "poses.txt"],
    ),
    (
        "fit-polar-degree2-ctrl3.csv",
        &[
            "fit",
            "--method",
            "polar",
            "--degree",
            "2",
            "--ctrl",
            "3",
            "poses.txt",
        ],
    ),
    (
        "bspline-degree2.csv",
        &["bspline", "--degree", "2", "poses.txt"],
    ),
    (
        "fit-resolution10.json",
        &["fit", "--format", "json", "--resolution", "10", "poses.txt"],
    ),
    (
        "fit-degree3-resolution10.tum",
        &["fit", "--format", "tum", "--resolution", "10", "poses.txt"],
    ),
];

/// Numbers may differ in the last bits across platforms; everything else must match.
fn same(expected: &str, actual: &str) -> Result<(), String> {
    let tokens = |s: &str| -> Vec<String> {
        s.split(|c: char| {
            c == ','
                || c == ' '
                || c == '\n'
                || c == '['
                || c == ']'
                || c == '{'
                || c == '}'
                || c == ':'
        })
        .map(str::to_string)
        .collect()
    };
    let (e, a) = (tokens(expected), tokens(actual));
    if e.len() != a.len() {
        return Err(format!("{} tokens expected, {} found", e.len(), a.len()));
    }
    for (i, (x, y)) in e.iter().zip(&a).enumerate() {
        match (x.parse::<f64>(), y.parse::<f64>()) {
            (Ok(p), Ok(q)) if (p - q).abs() <= 1e-12 * p.abs().max(1.0) => {}
            (Ok(p), Ok(q)) => return Err(format!("token {i}: {p} expected, {q} found")),
            _ if x == y => {}
            _ => return Err(format!("token {i}: `{x}` expected, `{y}` found")),
        }
    }
    Ok(())
}

#[test]
fn outputs_for_the_bundled_default_match_the_golden_files() {
    let s = Scratch::new();
    let update = std::env::var_os("UPDATE_GOLDEN").is_some();
    for (name, args) in GOLDEN {
        let run = motion_tests::motion_cli(s.path(), args, b"");
        assert_ok!(run);
        let path = root().join("tests/golden").join(name);
        if update {
            std::fs::write(&path, &run.stdout).expect("write golden file");
            continue;
        }
        let expected =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        if let Err(diff) = same(&expected, &run.stdout) {
            panic!(
                "{name} differs from `motion-cli {}`: {diff}",
                args.join(" ")
            );
        }
    }
}

#[test]
fn the_readme_shows_real_output() {
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README.md");
    let mut lines = readme.lines();
    let prompt = "$ motion-cli fit --degree 3 --ctrl 4 assets/poses.txt | head -4";
    lines
        .find(|l| *l == prompt)
        .expect("the README shows the canonical call");
    let shown: Vec<&str> = lines.take(4).collect();
    let s = Scratch::new();
    let run = cli!(s; "fit", "--degree", "3", "--ctrl", "4", "poses.txt");
    assert_ok!(run);
    let actual: Vec<&str> = run.stdout.lines().take(4).collect();
    for (shown, actual) in shown.iter().zip(&actual) {
        // the README may cut a row after a comma with "...": what it shows must be the
        // real start of the row, numbers equal to the last bits that may differ
        let shown = shown.strip_suffix(",...").unwrap_or(shown);
        let fields = shown.split(',').count();
        let start: Vec<&str> = actual.split(',').take(fields).collect();
        if let Err(diff) = same(shown, &start.join(",")) {
            panic!("README shows `{shown}`, the program writes `{actual}`: {diff}");
        }
    }
}

#[test]
fn the_comparison_catches_a_changed_number() {
    assert!(same("u,1.0\n0.5,2.0\n", "u,1.0\n0.5,2.0000000000001\n").is_ok());
    assert!(same("u,1.0\n0.5,2.0\n", "u,1.0\n0.5,2.001\n").is_err());
    assert!(same("u,1.0\n", "v,1.0\n").is_err());
    assert!(same("u,1.0\n", "u,1.0\n1\n").is_err());
}
