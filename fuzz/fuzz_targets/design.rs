//! Fits and control-point motions on arbitrary poses and options, sampled and written.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| motion_tests::fuzzing::design(data));
