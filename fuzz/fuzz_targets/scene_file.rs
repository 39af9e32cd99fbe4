//! Fuzz target: `piazza::scene::fuzzing::scene_file` must never panic, whatever the bytes.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| piazza::scene::fuzzing::scene_file(data));
