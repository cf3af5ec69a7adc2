//! The rosbag2 `.db3` (SQLite) reader on arbitrary bytes, written to a temporary file.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| motion_tests::fuzzing::db3(data));
