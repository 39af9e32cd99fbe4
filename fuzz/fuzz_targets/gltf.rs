//! Fuzz target: `piazza::scene::fuzzing::gltf` must never panic, whatever the bytes (JSON or GLB).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| piazza::scene::fuzzing::gltf(data));
