//! glTF loading on small files built here (in memory or in a temp folder): hierarchy, every
//! attribute type, sparse and quantised accessors, topologies, alpha modes, texture transforms,
//! lights and cameras, extension refusal, malformed files (each error naming its JSON path),
//! and the shared sample models.

mod gltf_builder;

use base64::Engine;
use glam::{Mat4, Quat, Vec3};
use gltf_builder::*;
use piazza::assets::gltf::{parse_gltf, AlphaMode, GltfCamera, GltfLightKind, GltfModel};
use piazza::assets::Assets;
use piazza::scene::{Scene, ScriptRegistry};
use piazza::testing::data::gltf_data;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

fn parse(v: &Value) -> Result<GltfModel, String> {
    parse_gltf(&serde_json::to_vec(v).unwrap(), Path::new("test.gltf")).map_err(|e| e.to_string())
}

const TRIANGLE: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

/// One triangle mesh on one node, with `attributes` added to POSITION.
fn triangle_file(b: &mut Builder, extra_attributes: Value, material: Value) -> Value {
    let pos = b.positions(&TRIANGLE);
    let mut attributes = json!({ "POSITION": pos });
    if let (Some(a), Value::Object(more)) = (attributes.as_object_mut(), extra_attributes) {
        a.extend(more);
    }
    let mut prim = json!({ "attributes": attributes });
    if !material.is_null() {
        prim["material"] = json!(0);
    }
    let mut rest = json!({
        "meshes": [{ "primitives": [prim] }],
        "nodes": [{ "mesh": 0 }],
        "scenes": [{ "nodes": [0] }],
        "scene": 0,
    });
    if !material.is_null() {
        rest["materials"] = json!([material]);
    }
    b.gltf(rest)
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("piazza-gltf-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn glb_and_gltf_of_the_same_content_load_the_same() {
    let mut b = Builder::default();
    let file = triangle_file(&mut b, json!({}), Value::Null);
    let from_gltf = parse(&file).unwrap();
    let glb = b.glb(json!({
        "meshes": file["meshes"], "nodes": file["nodes"], "scenes": file["scenes"], "scene": 0
    }));
    let from_glb = parse_gltf(&glb, Path::new("test.glb")).unwrap();
    assert_eq!(from_gltf.meshes[0].data.vertices, from_glb.meshes[0].data.vertices);
    assert_eq!(from_glb.meshes[0].data.indices, [0, 1, 2]);
}

#[test]
fn missing_normals_become_flat_face_normals() {
    let mut b = Builder::default();
    let m = parse(&triangle_file(&mut b, json!({}), Value::Null)).unwrap();
    for v in &m.meshes[0].data.vertices {
        assert_eq!(v.normal, [0.0, 0.0, 1.0]);
        assert_eq!(v.color, [1.0; 4], "no COLOR_0 is opaque white");
    }
}

#[test]
fn every_attribute_component_type_converts_as_the_spec_says() {
    let mut b = Builder::default();
    // NORMAL as normalised bytes (127 = 1, -128 clamps to -1), TANGENT as normalised shorts,
    // TEXCOORD_0 as normalised unsigned shorts, TEXCOORD_1 as normalised unsigned bytes,
    // COLOR_0 as normalised unsigned bytes VEC3 (alpha 1).
    let normals: Vec<u8> = [0i8, 0, 127, 0, 0, 127, 0, 0, -128].iter().map(|&v| v as u8).collect();
    // Each element padded to 4 bytes, as the spec asks of vertex attributes.
    let normals_padded: Vec<u8> = normals.chunks(3).flat_map(|c| [c[0], c[1], c[2], 0]).collect();
    let n = b.accessor(&normals_padded, BYTE, 3, "VEC3", true);
    b.views[b.accessors[n]["bufferView"].as_u64().unwrap() as usize]["byteStride"] = json!(4);
    let t = b.accessor(&i16s(&[32767, 0, 0, 32767, 0, 32767, 0, -32767, 0, 0, 32767, 32767]), SHORT, 3, "VEC4", true);
    let uv0 = b.accessor(&u16s(&[0, 0, 65535, 0, 0, 65535]), UNSIGNED_SHORT, 3, "VEC2", true);
    let uv1 = b.accessor(&[0, 255, 255, 255, 51, 0, 0, 0], UNSIGNED_BYTE, 3, "VEC2", true);
    let color_bytes = [255u8, 0, 0, 0, 0, 255, 0, 0, 0, 0, 255, 0];
    let c = b.accessor(&color_bytes, UNSIGNED_BYTE, 3, "VEC3", true);
    b.views[b.accessors[c]["bufferView"].as_u64().unwrap() as usize]["byteStride"] = json!(4);
    let attributes = json!({ "NORMAL": n, "TANGENT": t, "TEXCOORD_0": uv0, "TEXCOORD_1": uv1, "COLOR_0": c });
    let m = parse(&triangle_file(&mut b, attributes, Value::Null)).unwrap();
    let v = &m.meshes[0].data.vertices;
    assert_eq!(v[0].normal, [0.0, 0.0, 1.0]);
    assert_eq!(v[2].normal, [0.0, 0.0, -1.0], "-128 clamps to -1");
    assert_eq!(v[0].tangent, [1.0, 0.0, 0.0, 1.0]);
    assert_eq!(v[1].tangent, [0.0, 1.0, 0.0, -1.0]);
    assert_eq!(v[2].tangent[3], 1.0);
    assert_eq!(v[1].uv, [1.0, 0.0]);
    assert_eq!(v[2].uv, [0.0, 1.0]);
    assert_eq!(v[0].uv1, [0.0, 1.0]);
    assert!((v[2].uv1[0] - 0.2).abs() < 1e-6);
    assert_eq!(v[0].color, [1.0, 0.0, 0.0, 1.0]);
    assert_eq!(v[2].color, [0.0, 0.0, 1.0, 1.0]);
}

#[test]
fn quantised_positions_load_when_khr_mesh_quantization_is_required() {
    let mut b = Builder::default();
    let p = b.accessor(&i16s(&[0, 0, 0, 0, 100, 0, 0, 0, 0, 100, 0, 0]), SHORT, 3, "VEC3", false);
    b.views[0]["byteStride"] = json!(8);
    b.accessors[p]["min"] = json!([0, 0, 0]);
    b.accessors[p]["max"] = json!([100, 100, 0]);
    let file = b.gltf(json!({
        "extensionsUsed": ["KHR_mesh_quantization"],
        "extensionsRequired": ["KHR_mesh_quantization"],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": p } }] }],
        "nodes": [{ "mesh": 0, "scale": [0.01, 0.01, 0.01] }],
        "scenes": [{ "nodes": [0] }],
    }));
    let m = parse(&file).unwrap();
    let v = &m.meshes[0].data.vertices;
    assert_eq!(v[1].position, [100.0, 0.0, 0.0]);
    assert_eq!(v[2].position, [0.0, 100.0, 0.0]);
    assert_eq!(m.nodes[0].scale, Vec3::splat(0.01));
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

#[test]
fn sparse_accessors_substitute_their_values() {
    let mut b = Builder::default();
    let base = b.positions(&TRIANGLE);
    let indices = b.view(&u16s(&[2, 0]));
    let values = b.view(&f32s(&[5.0, 6.0, 7.0, -1.0, -2.0, -3.0]));
    b.accessors[base]["sparse"] = json!({
        "count": 2,
        "indices": { "bufferView": indices, "componentType": UNSIGNED_SHORT },
        "values": { "bufferView": values },
    });
    b.accessors[base]["min"] = json!([-1, -2, -3]);
    b.accessors[base]["max"] = json!([5, 6, 7]);
    // A sparse accessor with no bufferView: zeros but for its substitutions.
    let uv_idx = b.view(&[1u8, 0, 0, 0]);
    let uv_val = b.view(&f32s(&[0.25, 0.75]));
    b.accessors.push(json!({
        "componentType": FLOAT, "count": 3, "type": "VEC2",
        "sparse": { "count": 1, "indices": { "bufferView": uv_idx, "componentType": UNSIGNED_BYTE },
                    "values": { "bufferView": uv_val } }
    }));
    let uv = b.accessors.len() - 1;
    let file = b.gltf(json!({
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": base, "TEXCOORD_0": uv } }] }],
        "nodes": [{ "mesh": 0 }],
    }));
    let m = parse(&file).unwrap();
    let v = &m.meshes[0].data.vertices;
    assert_eq!(v[0].position, [-1.0, -2.0, -3.0]);
    assert_eq!(v[1].position, [1.0, 0.0, 0.0]);
    assert_eq!(v[2].position, [5.0, 6.0, 7.0]);
    assert_eq!([v[0].uv, v[1].uv, v[2].uv], [[0.0, 0.0], [0.25, 0.75], [0.0, 0.0]]);
}

#[test]
fn strips_and_fans_become_lists_and_points_are_skipped_with_a_warning() {
    let mut b = Builder::default();
    // A strip zig-zags across the quad; a fan walks round its first corner.
    let quad = b.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]]);
    let fan = b.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]]);
    let file = b.gltf(json!({
        "meshes": [{ "primitives": [
            { "attributes": { "POSITION": quad }, "mode": 5 },
            { "attributes": { "POSITION": fan }, "mode": 6 },
            { "attributes": { "POSITION": quad }, "mode": 0 },
            { "attributes": { "POSITION": quad }, "mode": 1 },
        ] }],
        "nodes": [{ "mesh": 0 }],
    }));
    let m = parse(&file).unwrap();
    let mesh = &m.meshes[0];
    assert_eq!(mesh.data.submeshes.len(), 2);
    assert_eq!(mesh.skipped_primitives, 2);
    assert_eq!(mesh.data.triangle_count(), 4);
    // Every triangle of the strip and the fan faces +Z (counter-clockwise), as the quad does.
    for v in &mesh.data.vertices {
        assert_eq!(v.normal, [0.0, 0.0, 1.0]);
    }
    assert!(m.warnings.iter().any(|w| w.contains("2 point or line primitives skipped")), "{:?}", m.warnings);
}

#[test]
fn u8_u16_and_u32_indices_all_read() {
    for (component, bytes) in [
        (UNSIGNED_BYTE, vec![2u8, 1, 0, 0]),
        (UNSIGNED_SHORT, u16s(&[2, 1, 0])),
        (UNSIGNED_INT, [2u32, 1, 0].iter().flat_map(|v| v.to_le_bytes()).collect()),
    ] {
        let mut b = Builder::default();
        let pos = b.positions(&TRIANGLE);
        let idx = b.accessor(&bytes, component, 3, "SCALAR", false);
        let file = b.gltf(json!({
            "meshes": [{ "primitives": [{ "attributes": { "POSITION": pos }, "indices": idx }] }],
            "nodes": [{ "mesh": 0 }],
        }));
        let m = parse(&file).unwrap();
        // Clockwise as indexed: the flat normal faces -Z.
        assert_eq!(m.meshes[0].data.vertices.len(), 3);
        assert!(m.meshes[0].data.vertices.iter().all(|v| v.normal == [0.0, 0.0, -1.0]), "component {component}");
    }
}

#[test]
fn missing_tangents_under_a_normal_map_come_from_mikktspace() {
    let mut b = Builder::default();
    let n = b.accessor(&f32s(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0]), FLOAT, 3, "VEC3", false);
    let uv = b.accessor(&f32s(&[0.0, 1.0, 1.0, 1.0, 0.0, 0.0]), FLOAT, 3, "VEC2", false);
    let mut file =
        triangle_file(&mut b, json!({ "NORMAL": n, "TEXCOORD_0": uv }), json!({ "normalTexture": { "index": 0 } }));
    file["textures"] = json!([{ "source": 0 }]);
    file["images"] = json!([{ "uri": "normal.png" }]);
    let m = parse(&file).unwrap();
    for v in &m.meshes[0].data.vertices {
        assert!((Vec3::from_slice(&v.tangent[..3]) - Vec3::X).length() < 1e-4, "{:?}", v.tangent);
        // Bitangent up the image (+Y here, where v decreases), as a green-up map expects.
        assert_eq!(v.tangent[3], 1.0);
    }
}

#[test]
fn a_clearcoat_normal_map_or_an_anisotropy_map_alone_gets_mikktspace_tangents_too() {
    for extension in [
        json!({ "KHR_materials_clearcoat": { "clearcoatFactor": 1.0, "clearcoatNormalTexture": { "index": 0 } } }),
        json!({ "KHR_materials_anisotropy": { "anisotropyStrength": 0.5, "anisotropyTexture": { "index": 0 } } }),
    ] {
        let mut b = Builder::default();
        let n = b.accessor(&f32s(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0]), FLOAT, 3, "VEC3", false);
        let uv = b.accessor(&f32s(&[0.0, 1.0, 1.0, 1.0, 0.0, 0.0]), FLOAT, 3, "VEC2", false);
        let mut file =
            triangle_file(&mut b, json!({ "NORMAL": n, "TEXCOORD_0": uv }), json!({ "extensions": extension }));
        file["textures"] = json!([{ "source": 0 }]);
        file["images"] = json!([{ "uri": "map.png" }]);
        let m = parse(&file).unwrap();
        for v in &m.meshes[0].data.vertices {
            assert!((Vec3::from_slice(&v.tangent[..3]) - Vec3::X).length() < 1e-4, "{extension}: {:?}", v.tangent);
        }
    }
}

#[test]
fn materials_carry_alpha_modes_sides_unlit_emissive_strength_and_texture_transforms() {
    let mut b = Builder::default();
    let mut file = triangle_file(&mut b, json!({}), json!({}));
    file["materials"] = json!([
        { "name": "opaque" },
        { "alphaMode": "MASK", "alphaCutoff": 0.25, "doubleSided": true },
        { "alphaMode": "BLEND", "pbrMetallicRoughness": { "baseColorFactor": [1, 0.5, 0.25, 0.5] } },
        { "extensions": { "KHR_materials_unlit": {}, "KHR_materials_emissive_strength": { "emissiveStrength": 4.0 } },
          "emissiveFactor": [1, 0.5, 0] },
        { "pbrMetallicRoughness": { "baseColorTexture": { "index": 0, "texCoord": 1,
            "extensions": { "KHR_texture_transform": { "offset": [0.5, 0.25], "rotation": 0.5, "scale": [2, 3] } } } },
          "occlusionTexture": { "index": 0, "strength": 0.5, "texCoord": 1 } },
    ]);
    file["textures"] = json!([{ "source": 0, "sampler": 0 }]);
    file["samplers"] = json!([{ "wrapS": 33071, "wrapT": 33648, "magFilter": 9728, "minFilter": 9729 }]);
    file["images"] = json!([{ "uri": "missing.png" }]);
    file["extensionsUsed"] = json!(["KHR_materials_unlit", "KHR_materials_emissive_strength", "KHR_texture_transform"]);
    let m = parse(&file).unwrap();
    let mats = &m.materials;
    assert_eq!(mats[0].alpha, AlphaMode::Opaque);
    assert_eq!((mats[0].metallic, mats[0].roughness), (1.0, 1.0), "spec defaults");
    assert_eq!(mats[1].alpha, AlphaMode::Mask(0.25));
    assert!(mats[1].double_sided && !mats[0].double_sided);
    assert_eq!(mats[2].alpha, AlphaMode::Blend);
    assert_eq!(mats[2].base_color.w, 0.5);
    assert!(mats[3].unlit);
    assert_eq!(mats[3].emissive, Vec3::new(4.0, 2.0, 0.0));
    let t = mats[4].base_color_texture.unwrap();
    assert_eq!(t.tex_coord, 1);
    let tr = t.transform.unwrap();
    assert_eq!((tr.offset.to_array(), tr.rotation, tr.scale.to_array()), ([0.5, 0.25], 0.5, [2.0, 3.0]));
    assert_eq!(mats[4].occlusion_strength, 0.5);
    let s = m.textures[0].sampler;
    use piazza::assets::Wrap;
    assert_eq!((s.wrap_u, s.wrap_v), (Wrap::ClampToEdge, Wrap::MirroredRepeat));
    assert!(s.mag_nearest && s.no_mipmaps && !s.min_nearest);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

#[test]
fn a_mesh_with_only_points_draws_nothing_and_says_so_where_it_used_to_fail_the_upload() {
    // A valid file (the render fuzz found it): its one mesh has no triangles, so there is nothing
    // for the renderer to upload; the node stays as a transform, the mesh is skipped by name.
    let mut b = Builder::default();
    let quad = b.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]]);
    let file = b.gltf(json!({
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": quad }, "mode": 0 }] }],
        "nodes": [{ "mesh": 0, "name": "dots" }],
    }));
    let dir = temp_dir("points-only");
    let path = dir.join("points.gltf");
    std::fs::write(&path, serde_json::to_vec(&file).unwrap()).unwrap();
    let mut assets = Assets::new();
    let asset = assets.load_gltf(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(asset.meshes, [None]);
    assert_eq!(assets.meshes().count(), 0, "an empty mesh reached the manager (the renderer refuses those)");
    assert!(assets.warnings().iter().any(|w| w.contains("meshes[0] has no triangles")), "{:?}", assets.warnings());
    let scene = piazza::scene::model_scene::model_scene(&path, &mut Assets::new(), &ScriptRegistry::builtin())
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(scene.objects().any(|o| o.name.ends_with("/dots")), "the node is kept as an empty");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
#[allow(clippy::approx_constant, reason = "a quarter turn as a glTF file writes it: 0.7071068, not the constant")]
fn node_hierarchy_keeps_trs_matrices_and_negative_scale_in_a_scene() {
    let dir = temp_dir("hierarchy");
    let mut b = Builder::default();
    let pos = b.positions(&TRIANGLE);
    let child_matrix = Mat4::from_scale_rotation_translation(
        Vec3::new(-1.0, 1.0, 1.0),
        Quat::from_rotation_y(0.5),
        Vec3::new(0.0, 2.0, 0.0),
    );
    let file = b.gltf(json!({
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": pos } }] }],
        "nodes": [
            { "name": "root", "translation": [1, 0, 0], "rotation": [0, 0.7071068, 0, 0.7071068], "children": [1] },
            { "name": "child", "matrix": child_matrix.to_cols_array(), "mesh": 0, "children": [2] },
            { "name": "leaf", "translation": [0, 0, 3], "mesh": 0 },
            { "name": "not in the scene", "mesh": 0 },
        ],
        "scenes": [{ "nodes": [3] }, { "nodes": [0] }],
        "scene": 1,
    }));
    std::fs::write(dir.join("model.gltf"), serde_json::to_vec(&file).unwrap()).unwrap();
    std::fs::write(
        dir.join("scene.json"),
        r#"{ "objects": [ { "name": "model", "position": [0, 0, -5], "gltf": "model.gltf" } ] }"#,
    )
    .unwrap();
    let mut assets = Assets::new();
    let scene = Scene::load(&dir.join("scene.json"), &mut assets).unwrap();
    let world = |name: &str| scene.world_matrix(scene.find(name).unwrap_or_else(|| panic!("no {name}")));
    let root = Mat4::from_translation(Vec3::new(0.0, 0.0, -5.0))
        * Mat4::from_rotation_translation(Quat::from_xyzw(0.0, 0.7071068, 0.0, 0.7071068), Vec3::X);
    let expect_leaf = root * child_matrix * Mat4::from_translation(Vec3::new(0.0, 0.0, 3.0));
    assert!(world("model/root").abs_diff_eq(root, 1e-5));
    assert!(world("model/root/child").abs_diff_eq(root * child_matrix, 1e-5), "{}", world("model/root/child"));
    assert!(world("model/root/child/leaf").abs_diff_eq(expect_leaf, 1e-5));
    assert!(scene.find("model/not in the scene").is_none(), "only the default scene is loaded");
    let draws = scene.draws(&assets);
    assert_eq!(draws.len(), 2);
    assert!(draws.iter().all(|d| d.flips_winding), "the child's mirror flips both meshes' winding");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn punctual_lights_and_cameras_become_scene_lights_and_cameras() {
    let b = Builder::default();
    let file = b.gltf(json!({
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": { "KHR_lights_punctual": { "lights": [
            { "type": "point", "color": [1, 0.5, 0.25], "intensity": 20, "range": 7 },
            { "type": "spot", "intensity": 100, "spot": { "innerConeAngle": 0.2, "outerConeAngle": 0.6 } },
            { "type": "directional", "intensity": 3 },
        ] } },
        "cameras": [
            { "type": "perspective", "perspective": { "yfov": 0.8, "znear": 0.05, "zfar": 80 } },
            { "type": "orthographic", "orthographic": { "xmag": 3, "ymag": 2, "znear": 0.1, "zfar": 50 } },
        ],
        "nodes": [
            { "extensions": { "KHR_lights_punctual": { "light": 0 } } },
            { "extensions": { "KHR_lights_punctual": { "light": 1 } } },
            { "extensions": { "KHR_lights_punctual": { "light": 2 } } },
            { "camera": 0 }, { "camera": 1 },
        ],
        "scenes": [{ "nodes": [0, 1, 2, 3, 4] }],
    }));
    let m = parse(&file).unwrap();
    let lights: Vec<_> = m.nodes.iter().filter_map(|n| n.light).collect();
    assert_eq!(lights[0].kind, GltfLightKind::Point { range: Some(7.0) });
    assert_eq!(lights[0].color, Vec3::new(1.0, 0.5, 0.25));
    assert_eq!(lights[1].kind, GltfLightKind::Spot { range: None, inner_cone: 0.2, outer_cone: 0.6 });
    assert_eq!(lights[2].kind, GltfLightKind::Directional);
    use piazza::scene::gltf_nodes::{scene_camera, scene_light};
    use piazza::scene::light::LightKind;
    let point = scene_light(&lights[0]);
    assert_eq!((point.kind, point.intensity), (LightKind::Point { range: 7.0 }, 20.0));
    // No range: cut off where 100 cd / d^2 falls to 1e-3, d = sqrt(1e5).
    match scene_light(&lights[1]).kind {
        LightKind::Spot { range, inner_angle, outer_angle } => {
            assert!((range - 1e5f32.sqrt()).abs() < 1e-2, "{range}");
            assert_eq!((inner_angle, outer_angle), (0.2, 0.6));
        }
        other => panic!("{other:?}"),
    }
    let cams: Vec<_> = m.nodes.iter().filter_map(|n| n.camera).collect();
    assert_eq!(cams[0], GltfCamera::Perspective { yfov: 0.8, znear: 0.05, zfar: Some(80.0) });
    use piazza::scene::camera::Projection;
    assert_eq!(scene_camera(&cams[0]).projection, Projection::Perspective { fov_y: 0.8, near: 0.05, far: 80.0 });
    assert_eq!(scene_camera(&cams[1]).projection, Projection::Orthographic { height: 4.0, near: 0.1, far: 50.0 });
}

#[test]
fn an_unsupported_required_extension_is_refused_by_name_and_an_used_one_warned_about() {
    let mut b = Builder::default();
    let mut file = triangle_file(&mut b, json!({}), Value::Null);
    file["extensionsUsed"] = json!(["KHR_draco_mesh_compression", "EXT_fancy"]);
    let m = parse(&file).unwrap();
    assert_eq!(m.warnings.len(), 1, "{:?}", m.warnings);
    assert!(m.warnings[0].contains("KHR_draco_mesh_compression, EXT_fancy"), "{}", m.warnings[0]);
    file["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    let e = parse(&file).unwrap_err();
    assert!(e.contains("test.gltf: extensionsRequired[0]: requires extension KHR_draco_mesh_compression"), "{e}");
}

#[test]
fn the_pbr_extensions_piazza_shades_load_when_required_and_one_it_lacks_is_refused_by_name() {
    let implemented = [
        "KHR_materials_clearcoat",
        "KHR_materials_sheen",
        "KHR_materials_specular",
        "KHR_materials_ior",
        "KHR_materials_transmission",
        "KHR_materials_volume",
        "KHR_materials_iridescence",
        "KHR_materials_anisotropy",
        "KHR_materials_dispersion",
    ];
    let mut b = Builder::default();
    let material = json!({ "extensions": { "KHR_materials_clearcoat": { "clearcoatFactor": 0.5 },
                                           "KHR_materials_ior": { "ior": 1.7 } } });
    let mut file = triangle_file(&mut b, json!({}), material);
    file["extensionsUsed"] = json!(implemented);
    file["extensionsRequired"] = json!(implemented);
    let m = parse(&file).unwrap_or_else(|e| panic!("{e}"));
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    let layers = m.materials.last().expect("the file's material").layers.factors;
    assert_eq!(layers.clearcoat.map(|c| c.factor), Some(0.5));
    assert_eq!(layers.ior, Some(1.7));
    // Diffuse transmission (a thin translucent leaf) is not shaded yet.
    file["extensionsUsed"] = json!(["KHR_materials_diffuse_transmission"]);
    file["extensionsRequired"] = json!(["KHR_materials_diffuse_transmission"]);
    let e = parse(&file).unwrap_err();
    assert!(e.contains("extensionsRequired[0]: requires extension KHR_materials_diffuse_transmission"), "{e}");
}

/// A malformed variant of a good file and the words its error must contain.
fn expect_error(file: &Value, words: &[&str]) {
    let e = parse(file).expect_err("a malformed file must not load");
    for w in words {
        assert!(e.contains(w), "error {e:?} does not mention {w:?}");
    }
    assert!(e.starts_with("test.gltf: "), "{e}");
}

#[test]
fn malformed_files_are_errors_naming_the_json_path() {
    let mut b = Builder::default();
    let n = b.accessor(&f32s(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0]), FLOAT, 3, "VEC3", false);
    let idx = b.accessor(&u16s(&[0, 1, 2, 0]), UNSIGNED_SHORT, 3, "SCALAR", false);
    let mut good = triangle_file(&mut b, json!({ "NORMAL": n }), Value::Null);
    good["meshes"][0]["primitives"][0]["indices"] = json!(idx);
    good["meshes"][0]["primitives"] = json!([good["meshes"][0]["primitives"][0], good["meshes"][0]["primitives"][0]]);
    parse(&good).unwrap();
    let pos = good["meshes"][0]["primitives"][0]["attributes"]["POSITION"].as_u64().unwrap() as usize;

    let mut f = good.clone();
    f["accessors"][pos]["count"] = json!(4);
    expect_error(&f, &["meshes[0].primitives[0].attributes.POSITION", "past the end of bufferViews"]);

    let mut f = good.clone();
    f["accessors"][n]["byteOffset"] = json!(8);
    expect_error(&f, &["meshes[0].primitives[0].attributes.NORMAL", &format!("accessors[{n}]")]);

    let mut f = good.clone();
    f["bufferViews"][0]["byteLength"] = json!(100_000);
    expect_error(&f, &["bufferViews[0]", "past the end of buffers[0]"]);

    let mut f = good.clone();
    let view = f["accessors"][idx]["bufferView"].as_u64().unwrap() as usize;
    let off = f["bufferViews"][view]["byteOffset"].as_u64().unwrap() as usize;
    let mut bin = b.bin.clone();
    bin[off + 2] = 9; // index 9 of 3 vertices
    f["buffers"][0]["uri"] = json!(format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    ));
    expect_error(&f, &["meshes[0].primitives[0].indices", "index 9", "past the vertex count 3"]);

    let mut f = good.clone();
    f["buffers"][0]["uri"] = json!("data:application/octet-stream;base64,@@not base64@@");
    expect_error(&f, &["buffers[0].uri", "bad base64"]);

    let mut f = good.clone();
    f["buffers"][0]["uri"] = json!("no-such-file.bin");
    expect_error(&f, &["buffers[0].uri", "cannot read", "no-such-file.bin"]);

    let mut f = good.clone();
    let mut bin = b.bin.clone();
    let pos_off = f["bufferViews"][f["accessors"][pos]["bufferView"].as_u64().unwrap() as usize]["byteOffset"]
        .as_u64()
        .unwrap() as usize;
    bin[pos_off + 4..pos_off + 8].copy_from_slice(&f32::NAN.to_le_bytes());
    f["buffers"][0]["uri"] = json!(format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    ));
    expect_error(&f, &["meshes[0].primitives[0].attributes.POSITION", "not a finite number"]);

    let mut f = good.clone();
    f["meshes"][0]["primitives"][1]["attributes"]["TEXCOORD_0"] = json!(99);
    expect_error(&f, &["meshes[0].primitives[1].attributes"]);

    let mut f = good.clone();
    f["meshes"][0]["primitives"][1]["attributes"]["POSITION"] = json!(42);
    expect_error(&f, &["meshes[0].primitives[1].attributes.POSITION", "names accessors[42]"]);

    // Each of these made gltf 1.4.1 unwrap a None (found by tests/harden_mutation.rs).
    let mut f = good.clone();
    f["images"] = json!([{ "name": "no source" }]);
    expect_error(&f, &["images[0]", "expected a uri or a bufferView"]);
    let mut f = good.clone();
    f["cameras"] = json!([{ "type": "perspective" }]);
    expect_error(&f, &["cameras[0]", "no object for its type"]);
    let mut f = good.clone();
    f["extensions"] = json!({ "KHR_lights_punctual": { "lights": [{ "type": "spot" }] } });
    expect_error(&f, &["extensions.KHR_lights_punctual.lights[0]", "needs \"spot\""]);

    let mut f = good.clone();
    f["nodes"] = json!([{ "mesh": 0, "children": [0] }]);
    expect_error(&f, &["nodes[0]", "its own ancestor", "(NODE_LOOP)"]);
    let mut f = good.clone();
    f["scenes"] = json!([{ "nodes": [0, 0] }]);
    expect_error(&f, &["nodes[0]", "reached twice"]);

    let e = parse_gltf(b"{ not json", Path::new("test.gltf")).unwrap_err().to_string();
    assert!(e.starts_with("test.gltf: not JSON: ") && e.contains("at line 1 column"), "{e}");
    assert!(e.ends_with("(INVALID_JSON)"), "{e}");
    let e = piazza::assets::gltf::load_gltf(Path::new("/nonexistent/x.glb")).unwrap_err().to_string();
    assert!(e.starts_with("/nonexistent/x.glb: cannot read"), "{e}");
}

#[test]
fn truncated_and_corrupted_glb_bytes_are_errors_not_panics() {
    let mut b = Builder::default();
    let file = triangle_file(&mut b, json!({}), Value::Null);
    let glb = b.glb(json!({ "meshes": file["meshes"], "nodes": file["nodes"] }));
    parse_gltf(&glb, Path::new("t.glb")).unwrap();
    for cut in (0..glb.len()).step_by(7) {
        assert!(parse_gltf(&glb[..cut], Path::new("t.glb")).is_err() || cut == glb.len());
    }
    // Flip every byte of the header and chunk headers in turn, and a spread of body bytes.
    let mut rng = 0x9e37_79b9_u32;
    for i in 0..2000 {
        let mut bad = glb.clone();
        let at = if i < 28 {
            i
        } else {
            rng = rng.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            rng as usize % bad.len()
        };
        bad[at] ^= (rng >> 8) as u8 | 1;
        let _ = parse_gltf(&bad, Path::new("t.glb"));
    }
}

#[test]
fn every_sample_model_loads_with_its_textures() {
    let dir = gltf_data().join("models");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter_map(|model| {
            let name = model.file_name().to_string_lossy().into_owned();
            [format!("glTF/{name}.gltf"), format!("glTF-Binary/{name}.glb")]
                .iter()
                .map(|f| model.path().join(f))
                .find(|p| p.is_file())
        })
        .collect();
    files.sort();
    assert_eq!(files.len(), 13, "{files:?}");
    for f in files {
        let mut assets = Assets::new();
        let asset = assets.load_gltf(&f).unwrap_or_else(|e| panic!("{e}"));
        assert!(asset.triangles > 0, "{}", f.display());
        assert!(asset.nodes.iter().any(|n| n.mesh.is_some()), "{}", f.display());
        let fallbacks: Vec<_> = assets.warnings().iter().filter(|w| w.contains("fallback")).collect();
        assert!(fallbacks.is_empty(), "{}: {fallbacks:?}", f.display());
    }
}
