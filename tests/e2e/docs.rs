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

/// Every section cited in `text`, with its line: each `§N` (so `docs/math.md §N` and a
/// bare `§N` alike), `§N.M` as section `N`, and both ends of a range `§N-§M` or `§N-M`.
fn citations(text: &str) -> Vec<(usize, u32)> {
    let mut found = Vec::new();
    for (line, l) in text.lines().enumerate() {
        for (at, sign) in l.match_indices('§') {
            let rest = &l[at + sign.len()..];
            let Some((n, rest)) = leading_number(rest) else {
                continue;
            };
            found.push((line + 1, n));
            // the far end of a range written without its own sign: `§4-5`
            if let Some(end) = rest.strip_prefix(['-', '–'])
                && let Some((m, _)) = leading_number(end)
            {
                found.push((line + 1, m));
            }
        }
    }
    found
}

/// The number `text` starts with, and what follows it.
fn leading_number(text: &str) -> Option<(u32, &str)> {
    let end = text
        .find(|c: char| !c.is_ascii_digit())
        .unwrap_or(text.len());
    Some((text[..end].parse().ok()?, &text[end..]))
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

/// The files at the top that may cite it too.
const CITING_FILES: [&str; 2] = ["README.md", "CONTRIBUTING.md"];

#[test]
fn every_math_reference_resolves_to_a_section() {
    let root = motion_tests::root();
    let math = std::fs::read_to_string(root.join("docs/math.md")).expect("docs/math.md exists");
    let sections = sections(&math);
    assert_eq!(
        sections,
        (1..=14).chain([16, 17]).collect(),
        "docs/math.md has sections 1 to 14, 16 and 17 (15 is kept for ROS bags)"
    );
    let mut found = Vec::new();
    let mut cite = |path: &Path, text: &str| {
        for (line, n) in citations(text) {
            found.push((format!("{}:{line}", path.display()), n));
        }
    };
    for dir in CITING {
        each_file(&root.join(dir), &mut cite);
    }
    for file in CITING_FILES {
        if let Ok(text) = std::fs::read_to_string(root.join(file)) {
            cite(&root.join(file), &text);
        }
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
    for file in CITING_FILES {
        if let Ok(text) = std::fs::read_to_string(root.join(file)) {
            scan(&root.join(file), &text);
        }
    }
    assert!(outside.is_empty(), "cite docs/math.md instead: {outside:?}");
}

#[test]
fn citations_are_found_bare_in_ranges_and_with_subsections() {
    // built at run time, so that this file does not cite these sections itself
    let text = format!(
        "see docs/math.md {s}4\nas {s}2 and {s}12 show, {s}9-{s}10 and {s}5-6\n{s}11.3, not {s}x or {s}",
        s = '\u{a7}'
    );
    assert_eq!(
        citations(&text),
        [
            (1, 4),
            (2, 2),
            (2, 12),
            (2, 9),
            (2, 10),
            (2, 5),
            (2, 6),
            (3, 11)
        ]
    );
}
