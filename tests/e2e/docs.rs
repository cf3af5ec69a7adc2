//! The math document is in the repository, and every reference to it resolves.

use std::collections::BTreeSet;
use std::path::Path;

/// The section numbers that stand as headings (`## N. Title`) in docs/math.md.
fn sections(math: &str) -> BTreeSet<u32> {
    math.lines()
        .filter_map(|l| l.strip_prefix("## "))
        .filter_map(|l| l.split_once(". "))
        .filter_map(|(n, _)| n.parse().ok())
        .collect()
}

/// Calls `visit` with the path and text of every text file under `dir` (build output,
/// hidden folders and fuzz corpora left out).
fn each_file(dir: &Path, visit: &mut dyn FnMut(&Path, &str)) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name == "target" || name.starts_with('.') || name == "corpus" {
            continue;
        }
        if path.is_dir() {
            each_file(&path, visit);
        } else if let Ok(text) = std::fs::read_to_string(&path) {
            visit(&path, &text);
        }
    }
}

/// Every `docs/math.md §N` (and `§N-§M`) cited in `text`, with its line.
fn citations(text: &str) -> Vec<(usize, u32)> {
    let mut found = Vec::new();
    for (line, l) in text.lines().enumerate() {
        for (at, _) in l.match_indices("docs/math.md §") {
            let rest = &l[at + "docs/math.md ".len()..];
            for part in rest.split(['-', '–']).take(2) {
                let Some(digits) = part.strip_prefix('§') else {
                    break;
                };
                let n: String = digits.chars().take_while(char::is_ascii_digit).collect();
                if let Ok(n) = n.parse() {
                    found.push((line + 1, n));
                }
            }
        }
    }
    found
}

/// What citing a document outside the repository looks like: the contract's file
/// name, its section form, the folder beside the checkout (spelled in pieces, so that
/// this file does not cite them itself).
const OUTSIDE: [&str; 3] = [
    concat!("MOTION", ".md"),
    concat!("spec ", "section"),
    concat!("../", "shared"),
];

/// The folders whose files may cite the math.
const CITING: [&str; 5] = ["crates", "tests", "fuzz", "bench", "docs"];

#[test]
fn every_math_reference_resolves_to_a_section() {
    let root = motion_tests::root();
    let math = std::fs::read_to_string(root.join("docs/math.md")).expect("docs/math.md exists");
    let sections = sections(&math);
    assert_eq!(
        sections,
        (1..=14).collect(),
        "docs/math.md has sections 1 to 14"
    );
    let mut found = Vec::new();
    for dir in CITING {
        each_file(&root.join(dir), &mut |path, text| {
            for (line, n) in citations(text) {
                found.push((format!("{}:{line}", path.display()), n));
            }
        });
    }
    assert!(found.len() > 20, "the code cites the math: {found:?}");
    let broken: Vec<_> = found
        .iter()
        .filter(|(_, n)| !sections.contains(n))
        .collect();
    assert!(
        broken.is_empty(),
        "references to missing sections: {broken:?}"
    );
}

#[test]
fn nothing_cites_a_document_outside_the_repository() {
    let root = motion_tests::root();
    let mut outside = Vec::new();
    let mut scan = |path: &Path, text: &str| {
        for (line, l) in text.lines().enumerate() {
            if OUTSIDE.iter().any(|pattern| l.contains(pattern)) {
                outside.push(format!("{}:{}: {}", path.display(), line + 1, l.trim()));
            }
        }
    };
    for dir in CITING {
        each_file(&root.join(dir), &mut scan);
    }
    if let Ok(readme) = std::fs::read_to_string(root.join("README.md")) {
        scan(&root.join("README.md"), &readme);
    }
    assert!(outside.is_empty(), "cite docs/math.md instead: {outside:?}");
}
