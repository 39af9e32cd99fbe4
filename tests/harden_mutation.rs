//! A dependency-free stand-in for `cargo fuzz` that runs under plain `cargo test`: seeded,
//! deterministic byte mutations of the fuzz corpora fed through the same entry points the fuzz
//! targets call, asserting only that nothing panics. A few thousand inputs per parser, well
//! under a second or two in release.

use std::path::Path;

/// xorshift64*: small, seeded, the same sequence on every machine.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Tokens that make parsers take their rarer paths.
const DICTIONARY: &[&[u8]] = &[
    b"{",
    b"}",
    b"[",
    b"]",
    b",",
    b":",
    b"\"",
    b"/*",
    b"*/",
    b"//",
    b"\n",
    b"1e39",
    b"-0",
    b"NaN",
    b"null",
    b"\"children\": [",
    b"\"light\": {\"type\": \"spot\"}",
    b"\"scale\": 0",
    b"\\u0000",
    b"\xff",
    b"f 1 2 3\n",
    b"f -1 -2 -3\n",
    b"v nan 0 0\n",
    b"vt 0.5\n",
    b"mtllib x.mtl\n",
    b"usemtl a\n",
    b"newmtl a\n",
    b"\0",
    b"9999999999",
    b"f 1/2/3 4//5\n",
];

fn mutate(rng: &mut Rng, input: &[u8]) -> Vec<u8> {
    let mut out = input.to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(out.len() + 1);
        match rng.below(6) {
            0 if !out.is_empty() => {
                let i = at.min(out.len() - 1);
                out[i] ^= 1 << rng.below(8);
            }
            1 => {
                let end = (at + rng.below(16)).min(out.len());
                out.drain(at..end);
            }
            2 => {
                let word = DICTIONARY[rng.below(DICTIONARY.len())];
                out.splice(at..at, word.iter().copied());
            }
            3 if !out.is_empty() => {
                // Duplicate a slice (grows nesting and repeats names).
                let start = rng.below(out.len());
                let end = (start + rng.below(64)).min(out.len());
                let piece = out[start..end].to_vec();
                out.splice(at..at, piece);
            }
            4 => out.truncate(at),
            _ => out.insert(at, rng.next() as u8),
        }
    }
    out
}

fn corpus(target: &str) -> Vec<Vec<u8>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.path()).collect();
    files.sort();
    // The deep corpus files are already covered by the replay; mutate the small ones.
    files.iter().map(|f| std::fs::read(f).unwrap()).filter(|b| b.len() < 8192).collect()
}

fn run(target: &str, seed: u64, iterations: usize, entry: fn(&[u8])) {
    let seeds = corpus(target);
    assert!(!seeds.is_empty(), "{target}: no small corpus files");
    let mut rng = Rng(seed);
    for i in 0..iterations {
        let input = mutate(&mut rng, &seeds[i % seeds.len()]);
        let result = std::panic::catch_unwind(|| entry(&input));
        assert!(
            result.is_ok(),
            "{target}: iteration {i} (seed {seed}) panicked on:\n{}",
            String::from_utf8_lossy(&input)
        );
    }
}

#[test]
fn mutated_scene_files_never_panic() {
    run("scene_file", 0x5eed_0001, 5000, piazza::scene::fuzzing::scene_file);
}

#[test]
fn mutated_material_files_never_panic() {
    run("material_file", 0x5eed_0002, 5000, piazza::scene::fuzzing::material_file);
}

#[test]
fn mutated_obj_and_mtl_files_never_panic() {
    run("obj_mtl", 0x5eed_0003, 5000, piazza::scene::fuzzing::obj_mtl);
}

#[test]
fn mutated_texture_files_never_panic() {
    run("texture", 0x5eed_0004, 5000, piazza::scene::fuzzing::texture);
}

#[test]
fn mutated_gltf_and_glb_files_never_panic() {
    run("gltf", 0x5eed_0005, 5000, piazza::scene::fuzzing::gltf);
}
