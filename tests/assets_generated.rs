//! The committed `assets/` are what the generator writes: it runs into a temporary folder and
//! every file must match (meshes byte for byte, images as decoded pixels), with nothing missing
//! and no committed generated file left over.

use std::path::{Path, PathBuf};

fn files_under(root: &Path, dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files_under(root, &path, out);
        } else {
            out.push(path.strip_prefix(root).unwrap().to_path_buf());
        }
    }
}

#[test]
fn generator_reproduces_the_committed_assets() {
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let fresh = std::env::temp_dir().join(format!("piazza-gen-assets-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&fresh);
    let mut written = piazza::assets::gen::write_all(&fresh).unwrap();
    written.sort();

    let mut on_disk = Vec::new();
    files_under(&committed, &committed, &mut on_disk);
    on_disk.sort();
    assert_eq!(on_disk, written, "assets/ holds other files than the generator writes");

    let mut mismatched = Vec::new();
    for rel in &written {
        let (a, b) = (committed.join(rel), fresh.join(rel));
        let same = match rel.extension().and_then(|e| e.to_str()) {
            Some("png") => {
                let (ia, ib) = (image::open(&a).unwrap(), image::open(&b).unwrap());
                ia.color() == ib.color() && ia.dimensions_eq(&ib) && ia.as_bytes() == ib.as_bytes()
            }
            _ => std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(),
        };
        if !same {
            mismatched.push(rel.display().to_string());
        }
    }
    assert!(
        mismatched.is_empty(),
        "the generator no longer reproduces {mismatched:?}; if the change is intended, run \
         `cargo run --release --bin gen-assets` and commit assets/"
    );
    std::fs::remove_dir_all(&fresh).unwrap();
}

trait Dimensions {
    fn dimensions_eq(&self, other: &Self) -> bool;
}

impl Dimensions for image::DynamicImage {
    fn dimensions_eq(&self, other: &Self) -> bool {
        self.width() == other.width() && self.height() == other.height()
    }
}

#[test]
fn generated_meshes_load_with_uvs_and_normals() {
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    for (rel, asset) in piazza::assets::gen::assets() {
        if let piazza::assets::gen::Generated::Obj(text) = asset {
            assert!(text.contains("\nvt ") && text.contains("\nvn "), "{} lacks UVs or normals", rel.display());
            let mesh = piazza::assets::load_obj(&committed.join(&rel));
            assert!(mesh.is_ok(), "{} does not load: {:?}", rel.display(), mesh.err());
        }
    }
}
