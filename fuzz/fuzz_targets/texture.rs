//! Fuzz target: `piazza::scene::fuzzing::texture` must never panic, whatever the bytes.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| piazza::scene::fuzzing::texture(data));
