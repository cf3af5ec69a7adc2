//! The ROS 1 bag reader on arbitrary bytes, written to a temporary file.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| motion_tests::fuzzing::ros1(data));
