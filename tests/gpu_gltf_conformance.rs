//! The glTF-Validator corpus's valid files drawn: each that has a mesh is rendered headless at
//! 64x64 as a bare model (the framing camera and sun `piazza FILE` gives it; every mesh of the
//! file is uploaded, used or not), with the validation layer clean. A file with a triangle of
//! some area under a node must cover pixels; one whose triangles are all degenerate must cover
//! none. The corpus tests the JSON, not the picture: its accessors are zeros (no bufferView) or
//! data with no area, so the second case is the one it has; the first is held by a file built
//! like the corpus's sparse cases, a triangle that is zeros with a sparse substitution.

use glam::Vec3;
use piazza::assets::gltf_conformance::{corpus_files, report};
use piazza::assets::Assets;
use piazza::render::scene_upload::SceneGpu;
use piazza::scene::Scene;
use piazza::testing::data::data_dir;
use piazza::testing::GpuTest;
use std::path::{Path, PathBuf};

const SIZE: u32 = 64;

/// Whether the file loads with a mesh that has triangles, and whether a node of its scene draws
/// one of nonzero area.
fn meshes_and_visible(path: &Path) -> (bool, bool) {
    let mut assets = Assets::new();
    let Ok(asset) = assets.load_gltf(path) else { return (false, false) };
    let has_mesh = asset.meshes.iter().any(Option::is_some);
    let visible =
        asset.nodes.iter().filter_map(|n| n.mesh).filter_map(|m| asset.meshes.get(m).copied().flatten()).any(|h| {
            let mesh = assets.mesh(h);
            mesh.indices.chunks_exact(3).any(|t| {
                let p = |i: u32| Vec3::from(mesh.vertices[i as usize].position);
                (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0])).length() > 1e-9
            })
        });
    (has_mesh, visible)
}

/// Renders `path` as a bare model; returns how many pixels have depth (reverse-Z: cleared to 0).
fn covered_pixels(gpu: &GpuTest, path: &Path, shots: Option<&Path>) -> usize {
    let mut assets = Assets::new();
    let scene = Scene::load(path, &mut assets).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut frame = gpu.render(SIZE, SIZE, |r| {
        let uploaded = SceneGpu::upload(r, &assets, &scene)?;
        let mut frame = uploaded.frame(&scene, &assets);
        frame.shadows.map_size = 256;
        Ok(frame)
    });
    if let Some(dir) = shots {
        let name = path.file_stem().unwrap_or_default().to_string_lossy().into_owned();
        let parent = path.parent().and_then(Path::file_name).unwrap_or_default().to_string_lossy().into_owned();
        frame.save_png("output", &dir.join(format!("{parent}-{name}.png")));
    }
    let depth = frame.linear("depth");
    (0..SIZE).flat_map(|y| (0..SIZE).map(move |x| (x, y))).filter(|&(x, y)| depth.at(x, y).x > 0.0).count()
}

#[test]
fn every_valid_corpus_file_with_a_mesh_draws_what_it_has_with_validation_clean() {
    let dir = data_dir().join("gltf-validator");
    let files: Vec<(PathBuf, bool)> = corpus_files(&dir)
        .into_iter()
        .filter(|f| report(f).is_ok_and(|r| r.errors == 0))
        .filter_map(|f| match meshes_and_visible(&f) {
            (true, visible) => Some((f, visible)),
            (false, _) => None,
        })
        .collect();
    assert!(files.len() >= 15, "{} valid files with meshes", files.len());
    let shots = std::env::var_os("PIAZZA_GLTF_SHOTS").map(PathBuf::from);
    let gpu = GpuTest::new();
    for (f, visible) in &files {
        let covered = covered_pixels(&gpu, f, shots.as_deref());
        println!(
            "{}: {covered} pixels covered (visible triangles: {visible})",
            f.strip_prefix(&dir).unwrap_or(f).display()
        );
        if *visible {
            assert!(covered > 0, "{}: a visible triangle, nothing drawn", f.display());
        } else {
            assert_eq!(covered, 0, "{}: only degenerate triangles, yet pixels drawn", f.display());
        }
    }
    // The corpus's sparse case with area: positions that are zeros (no bufferView) with vertices
    // 1 and 2 substituted, so the triangle exists only through the sparse accessor.
    let dir = std::env::temp_dir().join(format!("piazza-gpu-gltf-sparse-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut bin = vec![1u8, 2, 0, 0];
    for v in [1.0f32, 0.0, 0.0, 0.0, 1.0, 0.0] {
        bin.extend(v.to_le_bytes());
    }
    let gltf = serde_json::json!({
        "asset": { "version": "2.0" },
        "buffers": [{ "byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64_encode(&bin)) }],
        "bufferViews": [{ "buffer": 0, "byteLength": 2 }, { "buffer": 0, "byteOffset": 4, "byteLength": 24 }],
        "accessors": [{
            "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0],
            "sparse": { "count": 2, "indices": { "bufferView": 0, "componentType": 5121 }, "values": { "bufferView": 1 } }
        }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 } }] }],
        "materials": [{ "doubleSided": true }],
        "nodes": [{ "mesh": 0 }],
        "scenes": [{ "nodes": [0] }]
    });
    let file = dir.join("sparse_on_zeros.gltf");
    std::fs::write(&file, serde_json::to_vec(&gltf).unwrap()).unwrap();
    assert_eq!(meshes_and_visible(&file), (true, true));
    let covered = covered_pixels(&gpu, &file, shots.as_deref());
    std::fs::remove_dir_all(&dir).ok();
    assert!(covered > 64, "the sparse triangle covers {covered} pixels");
    gpu.assert_no_validation_errors();
}

fn base64_encode(bytes: &[u8]) -> String {
    use base64::Engine;
    base64::engine::general_purpose::STANDARD.encode(bytes)
}
