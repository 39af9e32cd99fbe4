//! OBJ loading: submeshes per material, generated normals, tangents, MTL options, bad files.

use glam::Vec3;
use piazza::assets::obj::{load_obj, parse_obj, ObjError};
use piazza::assets::{builtin_mesh, tangents::generate_tangents, MeshData, Vertex};
use piazza::testing::data::obj_corpus;
use std::path::{Path, PathBuf};

fn data(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(p)
}

fn assert_frames_orthonormal(m: &MeshData) {
    for (i, v) in m.vertices.iter().enumerate() {
        let n = Vec3::from(v.normal);
        let t = Vec3::from_slice(&v.tangent[..3]);
        assert!((n.length() - 1.0).abs() < 1e-4, "{} vertex {i}: normal {n}", m.name);
        assert!((t.length() - 1.0).abs() < 1e-4, "{} vertex {i}: tangent {t}", m.name);
        assert!(n.dot(t).abs() < 1e-4, "{} vertex {i}: n.t = {}", m.name, n.dot(t));
        assert!(v.tangent[3] == 1.0 || v.tangent[3] == -1.0, "{} vertex {i}: w = {}", m.name, v.tangent[3]);
    }
}

#[test]
fn quad_obj_has_one_submesh_per_material_flipped_v_and_generated_normals() {
    let obj = load_obj(&data("meshes/quad.obj")).unwrap();
    let m = &obj.mesh;
    assert_eq!(m.submeshes.len(), 2);
    assert_eq!((m.submeshes[0].material, m.submeshes[1].material), (Some(0), Some(1)));
    assert_eq!(m.triangle_count(), 4);
    assert_eq!((m.aabb.min, m.aabb.max), (Vec3::new(-1.0, 0.0, -1.0), Vec3::new(1.0, 0.0, 1.0)));
    // The far-left corner carries OBJ's vt (0, 1): with the origin top-left that is (0, 0).
    let far_left = m.vertices.iter().find(|v| v.position == [-1.0, 0.0, -1.0]).unwrap();
    assert_eq!(far_left.uv, [0.0, 0.0]);
    for v in &m.vertices {
        assert_eq!(v.normal, [0.0, 1.0, 0.0], "generated from counter-clockwise faces");
        assert_eq!(v.tangent, [1.0, 0.0, 0.0, 1.0], "same frame as builtin:plane");
    }
    assert_frames_orthonormal(m);
}

#[test]
fn mtl_options_backslashes_and_pbr_keys_are_read() {
    let obj = load_obj(&data("meshes/quad.obj")).unwrap();
    let [textured, plain] = [&obj.materials[0], &obj.materials[1]];
    assert_eq!(textured.name, "textured");
    assert_eq!(textured.albedo_map.as_deref(), Some(data("meshes/textures/checker.png").as_path()));
    assert_eq!((textured.uv_offset.x, textured.uv_scale), (0.1, glam::Vec2::splat(2.0)));
    assert_eq!(textured.normal_map.as_deref(), Some(data("meshes/textures/normal.png").as_path()));
    assert!(!textured.normal_map_may_be_height, "norm is a normal map");
    assert_eq!((textured.roughness, textured.metallic), (0.3, 1.0));
    assert_eq!(textured.emissive, Vec3::splat(0.5));
    assert_eq!((textured.albedo.w, textured.alpha_cutoff), (0.25, Some(0.5)));
    assert!(plain.normal_map_may_be_height);
    assert_eq!(plain.normal_scale, 2.0);
    assert!((plain.roughness - (2.0f32 / 102.0).sqrt()).abs() < 1e-6);
    assert_eq!(plain.source, data("meshes/quad.mtl"));
}

#[test]
fn broken_files_fail_with_clear_errors() {
    let err = |p: &str| load_obj(&data(p)).unwrap_err().to_string();
    assert_eq!(err("meshes/lines_only.obj"), "has no triangles (1 line element: points and lines are not drawn)");
    let d = data("meshes").display().to_string();
    assert_eq!(err("meshes/nan.obj"), format!("{d}/nan.obj:1: v: expected a finite number, found \"nan\""));
    assert_eq!(err("meshes/nope.obj"), "cannot read: No such file or directory (os error 2)");
    assert_eq!(
        load_obj(&data("meshes/bad_index.obj")).unwrap_err(),
        ObjError::Syntax {
            file: format!("{d}/bad_index.obj"),
            line: 5,
            message: "f: expected a vertex index up to 3 (the file's vertices), found 7".into()
        }
    );
}

#[test]
fn a_missing_mtl_is_a_warning_and_the_geometry_still_loads() {
    let obj = load_obj(&data("meshes/missing_mtl.obj")).unwrap();
    assert_eq!(obj.mesh.triangle_count(), 1);
    assert_eq!(obj.mesh.submeshes[0].material, None);
    assert_eq!(obj.warnings.len(), 1);
    let expected = format!(
        "{}:1: cannot read material library {}: ",
        data("meshes/missing_mtl.obj").display(),
        data("meshes/nowhere.mtl").display()
    );
    assert!(obj.warnings[0].starts_with(&expected), "{}", obj.warnings[0]);
}

#[test]
fn garbage_never_panics() {
    let inputs: [&[u8]; 6] = [
        b"f 1 2 3",
        b"v 1 2 3\nf 1 1 1\n",
        b"f -5 -6 -7\nv 0 0 0",
        b"\xff\xfe",
        b"vt 0\nvn 0 0\n",
        b"v 1e40 0 0\nv 0 0 0\nv 0 1 0\nf 1 2 3",
    ];
    for bytes in inputs {
        let _ = parse_obj("garbage.obj", bytes, Path::new(""), &|_| Err("none".into()));
    }
}

fn regenerate(m: &MeshData) -> Vec<Vertex> {
    let mut v = m.vertices.clone();
    for x in &mut v {
        x.tangent = [0.0; 4];
    }
    generate_tangents(&mut v, &m.indices);
    v
}

#[test]
fn lengyel_tangents_match_the_builtin_analytic_frames() {
    for name in ["plane", "cylinder", "cube", "sphere", "torus"] {
        let m = builtin_mesh(name).unwrap();
        let got = regenerate(&m);
        let mut compared = 0;
        let mut used = vec![false; m.vertices.len()];
        m.indices.iter().for_each(|&i| used[i as usize] = true);
        for (i, (g, want)) in got.iter().zip(&m.vertices).enumerate() {
            let n = Vec3::from(want.normal);
            if !used[i] {
                continue; // a grid point that only touched collapsed triangles
            }
            // Poles and seams have no single analytic answer; compare where the surface is regular.
            if name == "sphere" && n.y.abs() > 0.95 {
                continue;
            }
            let (tg, tw) = (Vec3::from_slice(&g.tangent[..3]), Vec3::from_slice(&want.tangent[..3]));
            assert!(tg.dot(tw) > 0.97, "builtin:{name} vertex {i}: {tg} vs analytic {tw}");
            assert_eq!(g.tangent[3], want.tangent[3], "builtin:{name} vertex {i}: handedness");
            compared += 1;
        }
        assert!(compared > m.vertices.len() / 2, "builtin:{name}: compared only {compared}");
    }
}

#[test]
fn every_corpus_obj_loads_or_fails_clearly_never_panics() {
    let dir = obj_corpus();
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .flat_map(|d| std::fs::read_dir(d.path()).into_iter().flatten().flatten())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "obj"))
        .collect();
    files.sort();
    assert!(files.len() > 40, "found only {} OBJ files", files.len());
    let (mut ok, mut failed) = (0, 0);
    for f in &files {
        match load_obj(f) {
            Ok(obj) => {
                assert_frames_orthonormal(&obj.mesh);
                assert!(obj.mesh.indices.iter().all(|&i| (i as usize) < obj.mesh.vertices.len()), "{}", f.display());
                let covered: u32 = obj.mesh.submeshes.iter().map(|s| s.index_count).sum();
                assert_eq!(covered as usize, obj.mesh.indices.len(), "{}", f.display());
                ok += 1;
            }
            Err(e) => {
                let text = e.to_string();
                assert!(!text.is_empty(), "{}: {text}", f.display());
                println!("{}: {text}", f.display());
                failed += 1;
            }
        }
    }
    println!("{ok} loaded, {failed} refused with an error");
    assert!(ok > failed, "most of the corpus is valid geometry");
}

#[test]
fn spot_model_gets_smooth_normals_and_orthonormal_tangents() {
    let dir = obj_corpus();
    let obj = load_obj(&dir.join("spot/spot_triangulated.obj")).unwrap();
    let m = &obj.mesh;
    assert!(m.triangle_count() > 5000, "{}", m.triangle_count());
    assert_frames_orthonormal(m);
    // Spot has UV seams: vertices split by UV but sharing a position get one smooth normal.
    let mut by_pos = std::collections::HashMap::new();
    for v in &m.vertices {
        let n = by_pos.entry(v.position.map(f32::to_bits)).or_insert(v.normal);
        assert_eq!(*n, v.normal, "a seam vertex has two normals");
    }
    let mirrored = m.vertices.iter().filter(|v| v.tangent[3] < 0.0).count();
    println!("spot: {} vertices, {mirrored} with w = -1", m.vertices.len());
}

/// A triangle using material `m` from `m.mtl`, whose text is `mtl`.
fn triangle_with_mtl(mtl: &'static str) -> piazza::assets::obj::ObjMesh {
    let obj = b"mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n";
    parse_obj("t.obj", obj, Path::new("d"), &|_| Ok(mtl.as_bytes().to_vec())).unwrap()
}

#[test]
fn mtl_colour_with_one_value_is_a_grey() {
    let obj = triangle_with_mtl("newmtl m\nKd 0.25\nKs 1 1 1\n");
    assert!(obj.warnings.is_empty(), "{:?}", obj.warnings);
    assert_eq!(obj.materials[0].albedo, glam::Vec4::new(0.25, 0.25, 0.25, 1.0));
}

#[test]
fn mtl_colour_with_two_values_is_a_warning_with_its_line_not_a_parser_panic() {
    // Found by the obj_mtl fuzz target: tobj 4.0.5 unwrapped a short colour and panicked.
    let obj = triangle_with_mtl("newmtl m\n# two values\nKd 1 0\n");
    assert_eq!(
        obj.warnings,
        ["d/m.mtl:3: Kd: expected 3 finite numbers (or 1 for a grey), found \"1 0\"; the library is not used (its materials are the default)"]
    );
    assert_eq!(obj.mesh.triangle_count(), 1, "the geometry still loads");
    assert_eq!(obj.mesh.submeshes[0].material, None, "with the default material");
    let obj = triangle_with_mtl("newmtl m\nKa\n");
    assert_eq!(
        obj.warnings,
        ["d/m.mtl:2: Ka: expected 3 finite numbers (or 1 for a grey), found \"\"; the library is not used (its materials are the default)"]
    );
}

#[test]
fn relative_face_indices_before_the_first_texcoord_or_normal_are_errors_with_the_line() {
    // Found by the obj_mtl fuzz target: tobj 4.0.5 multiplied such an index unchecked.
    let err = |obj: &[u8]| parse_obj("t.obj", obj, Path::new(""), &|_| Err("none".into())).unwrap_err().to_string();
    let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n";
    assert_eq!(
        err(format!("{tri}f 1/1/1 2/1/1 3/-11/1\n").as_bytes()),
        "t.obj:6: f: expected a texcoord index from -1 (the texcoords so far), found -11 in \"3/-11/1\""
    );
    assert_eq!(
        err(format!("{tri}f 1/1/1 2/1/1 3/1/-2\n").as_bytes()),
        "t.obj:6: f: expected a normal index from -1 (the normals so far), found -2 in \"3/1/-2\""
    );
    assert_eq!(
        err(format!("{tri}f 1/1/1 2/1/1 3/1/9223372036854775807\n").as_bytes()),
        "t.obj:6: f: expected a normal index up to 4294967295, found 9223372036854775807 in \"3/1/9223372036854775807\""
    );
    let ok = parse_obj("t.obj", format!("{tri}f 1/-1/-1 2/1/1 3/1/1\n").as_bytes(), Path::new(""), &|_| Err("".into()));
    assert_eq!(ok.unwrap().mesh.triangle_count(), 1, "in-range relative indices still work");
}
