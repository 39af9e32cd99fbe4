//! Replays every fuzz corpus file through the same entry points the fuzz targets call, so a
//! crash the fuzzer found (and saved into the corpus) stays fixed under a plain `cargo test`.

use std::path::Path;

fn replay(target: &str, run: fn(&[u8])) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.path()).collect();
    files.sort();
    assert!(!files.is_empty(), "{} has no corpus", dir.display());
    for f in files {
        let bytes = std::fs::read(&f).unwrap();
        run(&bytes);
        // Every prefix too: truncated files are the commonest bad input.
        for cut in (0..bytes.len()).step_by((bytes.len() / 16).max(1)) {
            run(&bytes[..cut]);
        }
    }
}

#[test]
fn scene_file_corpus_never_panics() {
    replay("scene_file", piazza::scene::fuzzing::scene_file);
}

#[test]
fn material_file_corpus_never_panics() {
    replay("material_file", piazza::scene::fuzzing::material_file);
}

#[test]
fn obj_mtl_corpus_never_panics() {
    replay("obj_mtl", piazza::scene::fuzzing::obj_mtl);
}

#[test]
fn texture_corpus_never_panics() {
    replay("texture", piazza::scene::fuzzing::texture);
}

#[test]
fn gltf_corpus_never_panics() {
    replay("gltf", piazza::scene::fuzzing::gltf);
}
