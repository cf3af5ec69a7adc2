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

/// Every `docs/math.md §N` (and `§N-§M`) cited in the files under `dir`, with where.
fn citations(dir: &Path, found: &mut Vec<(String, u32)>) {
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
            citations(&path, found);
            continue;
        }
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        for (line, l) in text.lines().enumerate() {
            for (at, _) in l.match_indices("docs/math.md §") {
                let rest = &l[at + "docs/math.md ".len()..];
                for part in rest.split(['-', '–']).take(2) {
                    let Some(digits) = part.strip_prefix('§') else {
                        break;
                    };
                    let n: String = digits.chars().take_while(char::is_ascii_digit).collect();
                    if let Ok(n) = n.parse() {
                        found.push((format!("{}:{}", path.display(), line + 1), n));
                    }
                }
            }
        }
    }
}

#[test]
fn every_math_reference_resolves_to_a_section() {
    let root = motion_tests::root();
    let math = std::fs::read_to_string(root.join("docs/math.md")).expect("docs/math.md exists");
    let sections = sections(&math);
    assert_eq!(
        sections,
        (1..=13).collect(),
        "docs/math.md has sections 1 to 13"
    );
    let mut found = Vec::new();
    for dir in ["crates", "tests", "fuzz", "bench", "docs"] {
        citations(&root.join(dir), &mut found);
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
    for dir in ["crates", "tests", "fuzz", "bench", "docs"] {
        scan(&root.join(dir), &mut outside);
    }
    scan_file(&root.join("README.md"), &mut outside);
    assert!(outside.is_empty(), "cite docs/math.md instead: {outside:?}");
}

fn scan(dir: &Path, out: &mut Vec<String>) {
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
            scan(&path, out);
        } else if path != Path::new(file!()) && !path.ends_with("e2e/docs.rs") {
            scan_file(&path, out);
        }
    }
}

fn scan_file(path: &Path, out: &mut Vec<String>) {
    let Ok(text) = std::fs::read_to_string(path) else {
        return;
    };
    for (line, l) in text.lines().enumerate() {
        if l.contains("MOTION.md") || l.contains("spec section") || l.contains("../shared") {
            out.push(format!("{}:{}: {}", path.display(), line + 1, l.trim()));
        }
    }
}
