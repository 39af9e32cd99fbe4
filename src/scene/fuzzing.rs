//! Entry points shared by the fuzz targets (`fuzz/`) and the test that replays their corpus
//! (`tests/fuzz_corpus.rs`), so both run exactly the same code. Each takes arbitrary bytes and
//! must return without panicking, whatever they hold.

use crate::assets::obj::parse_obj;
use crate::assets::texture::{texture_from_bytes, TextureUsage};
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

/// Largest image the texture target decodes, in pixels (4 MiB as RGBA8). The decoder's own limits
/// allow far larger images (up to 512 MiB of decoded pixels, then expanded to RGBA8 and mipped),
/// which would make each such input cost seconds and gigabytes; sides above
/// `MAX_TEXTURE_SIZE`, and so the downscale, stay reachable (16385 x 1 is small).
const TEXTURE_MAX_PIXELS: u64 = 1 << 20;

/// A texture file (PNG or JPEG by signature, anything else as TGA, as for a `.tga` path), through
/// the loader's own decode, 16-bit and greyscale expansion, downscale and mip chain. The usage
/// (colour, normal, data) comes from the length, so every seed is a plain image file.
pub fn texture(data: &[u8]) {
    let path = Path::new(FUZZ_DIR).join("fuzz.tga");
    let dimensions =
        image::ImageReader::new(std::io::Cursor::new(data)).with_guessed_format().ok().and_then(|mut r| {
            if r.format().is_none() {
                r.set_format(image::ImageFormat::Tga);
            }
            r.into_dimensions().ok()
        });
    if dimensions.is_some_and(|(w, h)| w as u64 * h as u64 > TEXTURE_MAX_PIXELS) {
        return;
    }
    let usage = [TextureUsage::Color, TextureUsage::Normal, TextureUsage::Data][data.len() % 3];
    let _ = texture_from_bytes(data, &path, usage);
}

/// glTF JSON or GLB bytes, parsed, read (every accessor of every primitive) and turned into
/// handles and scene objects, without a GPU. External buffers and images resolve under the
/// nonexistent fuzz folder, so they are missing-file errors and fallbacks, never real files.
pub fn gltf(data: &[u8]) {
    let path = Path::new(FUZZ_DIR).join("fuzz.glb");
    let Ok(model) = crate::assets::gltf::parse_gltf(data, &path) else { return };
    let _ = model.nodes.iter().filter_map(|n| n.light.as_ref()).map(crate::scene::gltf_nodes::scene_light).count();
    let _ = model.nodes.iter().filter_map(|n| n.camera.as_ref()).map(crate::scene::gltf_nodes::scene_camera).count();
    // Every channel sampled before, inside and after its range; every deformed mesh morphed and
    // skinned with identity joints (what loaded was checked, so none of this may panic).
    let mut value = Vec::new();
    for c in model.animations.iter().flat_map(|a| &a.channels) {
        value.resize(c.keyframes.components, 0.0);
        let (first, last) = c.keyframes.range();
        for t in [first - 1.0, first, (first + last) * 0.5, last, last + 1.0] {
            crate::scene::animation::sample::sample(&c.keyframes, t, c.keyframes.components == 4, &mut value);
        }
    }
    for (mesh, deform) in model.meshes.iter().filter_map(|m| Some((m, m.deform.as_ref()?))) {
        let joints = vec![glam::Mat4::IDENTITY; deform.max_joint.map_or(0, |j| j as usize + 1)];
        let weights = vec![1.0; deform.targets.len()];
        let _ = crate::scene::animation::deform::deform_vertices(&mesh.data.vertices, deform, &weights, &joints);
    }
}
