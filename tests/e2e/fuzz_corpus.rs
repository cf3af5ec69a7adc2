//! Replays every committed fuzz input (`fuzz/corpus/<target>/`) through the fuzz
//! targets' bodies, so a crash the fuzzer once found stays fixed.

use motion_tests::{fuzzing, root};

fn replay(target: &str, body: fn(&[u8])) {
    let dir = root().join("fuzz/corpus").join(target);
    let entries = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let mut count = 0;
    for entry in entries {
        let path = entry.expect("corpus entry").path();
        let data = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let outcome = std::panic::catch_unwind(|| body(&data));
        assert!(outcome.is_ok(), "fuzz input {} panics", path.display());
        count += 1;
    }
    assert!(count > 0, "the {target} corpus is empty");
}

#[test]
fn parse_corpus_replays_without_panics() {
    replay("parse", fuzzing::parse);
}

#[test]
fn design_corpus_replays_without_panics() {
    replay("design", fuzzing::design);
}

#[test]
fn motion_corpus_replays_without_panics() {
    replay("motion", fuzzing::motion);
}

#[test]
fn mcap_corpus_replays_without_panics() {
    replay("mcap", fuzzing::mcap);
}

#[test]
fn db3_corpus_replays_without_panics() {
    replay("db3", fuzzing::db3);
}

#[test]
fn ros1_corpus_replays_without_panics() {
    replay("ros1", fuzzing::ros1);
}
