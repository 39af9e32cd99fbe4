//! Entry points shared by the fuzz targets (`fuzz/`) and the test that replays their corpus
//! (`tests/fuzz_corpus.rs`), so both run exactly the same code. Each takes arbitrary bytes and
//! must return without panicking, whatever they hold.

use crate::assets::obj::parse_obj;
use crate::assets::Assets;
use crate::scene::{parse_material_str, Scene, ScriptRegistry};
use std::path::Path;

/// Where fuzzed files pretend to live: a folder that does not exist, so relative paths in the
/// input resolve to missing files instead of whatever is on disk.
const FUZZ_DIR: &str = "/nonexistent-piazza-fuzz";

/// A scene file, loaded fully (builtin meshes, materials, behaviours) without a GPU.
pub fn scene_file(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let mut assets = Assets::new();
    if let Ok(mut scene) =
        Scene::from_str(&Path::new(FUZZ_DIR).join("scene.jsonc"), text, &mut assets, &ScriptRegistry::builtin())
    {
        let _ = scene.draws(&assets);
        let _ = scene.lights().count();
        let _ = scene.camera(&assets);
        scene.advance_to(0.1);
    }
}

/// A material file.
pub fn material_file(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let _ = parse_material_str(&Path::new(FUZZ_DIR).join("m.json"), text, "fuzzed");
}

/// An OBJ and its MTL: the bytes before the first NUL are the OBJ, the rest is served as every
/// material library it asks for.
pub fn obj_mtl(data: &[u8]) {
    let (obj, mtl) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let mtl = mtl.to_vec();
    let _ = parse_obj("fuzz.obj", obj, Path::new(FUZZ_DIR), &|_| Ok(mtl.clone()));
}
