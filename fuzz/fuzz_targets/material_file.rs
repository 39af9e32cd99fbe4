//! Fuzz target: `piazza::scene::fuzzing::material_file` must never panic, whatever the bytes.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| piazza::scene::fuzzing::material_file(data));
