//! The MCAP (ROS 2 bag) reader on arbitrary bytes.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| motion_tests::fuzzing::mcap(data));
