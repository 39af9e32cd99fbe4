//! Hardening: broken OBJ, MTL and image files (tests/data/bad), each rejected with a message
//! naming the problem or repaired / replaced by a fallback with one warning, never a panic.

use piazza::assets::texture::{decode_rgba8, load_cube_map, load_texture, MAX_TEXTURE_SIZE};
use piazza::assets::{load_obj, Assets, MaterialDesc, MeshData, TextureUsage};
use std::path::{Path, PathBuf};

fn bad(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad").join(p)
}

fn obj_err(p: &str) -> String {
    load_obj(&bad(p)).map(|_| ()).unwrap_err().to_string()
}

fn mesh(p: &str) -> MeshData {
    load_obj(&bad(p)).unwrap_or_else(|e| panic!("{p}: {e}")).mesh
}

#[track_caller]
fn assert_finite_frames(m: &MeshData) {
    assert!(m.indices.iter().all(|&i| (i as usize) < m.vertices.len()), "{}: index out of range", m.name);
    for (i, v) in m.vertices.iter().enumerate() {
        let all = v.position.iter().chain(&v.normal).chain(&v.uv).chain(&v.tangent);
        assert!(all.clone().all(|x| x.is_finite()), "{} vertex {i}: {v:?}", m.name);
        let n = glam::Vec3::from(v.normal);
        assert!((n.length() - 1.0).abs() < 1e-3, "{} vertex {i}: normal {n}", m.name);
    }
}

#[test]
fn malformed_obj_files_fail_with_a_message_naming_the_line() {
    let d = bad("meshes").display().to_string();
    assert_eq!(obj_err("meshes/empty.obj"), "has no triangles (no faces: points and lines are not drawn)");
    assert_eq!(
        obj_err("meshes/only_short_faces.obj"),
        "has no triangles (1 line element and 1 point element: points and lines are not drawn)"
    );
    assert_eq!(
        obj_err("meshes/inf_position.obj"),
        format!("{d}/inf_position.obj:2: v: expected a finite number, found \"inf\"")
    );
    assert_eq!(
        obj_err("meshes/truncated_number.obj"),
        format!("{d}/truncated_number.obj:3: v: expected 3 numbers (x y z), found \"0 1\"")
    );
    assert_eq!(
        obj_err("meshes/zero_index.obj"),
        format!(
            "{d}/zero_index.obj:4: f: expected a vertex index from 1 (or negative, counting back), found 0 in \"0\""
        )
    );
    assert_eq!(
        obj_err("meshes/negative_index.obj"),
        format!(
            "{d}/negative_index.obj:5: f: expected a vertex index from -3 (the vertices so far), found -9 in \"-9\""
        )
    );
    // Through a scene, the message names the scene's field and then the OBJ's line.
    let scene = format!("{{ \"objects\": [ {{ \"mesh\": \"{}\" }} ] }}", bad("meshes/zero_index.obj").display());
    let e = piazza::scene::Scene::from_str(
        Path::new("scenes/a.jsonc"),
        &scene,
        &mut Assets::new(),
        &piazza::scene::ScriptRegistry::builtin(),
    )
    .map(|_| ())
    .unwrap_err()
    .to_string();
    assert_eq!(
        e,
        format!(
            "scenes/a.jsonc:1:26: objects[0].mesh: {d}/zero_index.obj:4: f: expected a vertex index from 1 (or negative, counting back), found 0 in \"0\""
        )
    );
}

#[test]
fn truncated_files_and_short_faces_keep_their_whole_triangles() {
    // The last face is cut off after two vertices; faces of one or two vertices are skipped.
    assert_eq!(mesh("meshes/truncated.obj").triangle_count(), 1);
    assert_eq!(mesh("meshes/short_faces.obj").triangle_count(), 1);
}

#[test]
fn an_obj_that_is_not_utf8_loads_with_a_warning_naming_the_line() {
    let obj = load_obj(&bad("meshes/not_utf8.obj")).unwrap();
    assert_eq!(obj.mesh.triangle_count(), 1);
    assert_eq!(
        obj.warnings,
        [format!("{}:1: not UTF-8 text; read with replacement characters", bad("meshes/not_utf8.obj").display())]
    );
}

#[test]
fn repairable_geometry_loads_with_finite_normals_and_tangents() {
    // Degenerate triangles (all three corners equal, or collinear) and a NaN normal.
    let m = mesh("meshes/degenerate.obj");
    assert_eq!(m.triangle_count(), 4);
    assert_finite_frames(&m);
    let m = mesh("meshes/nan_normal.obj");
    assert_finite_frames(&m);
    // No UVs: tangents still come out finite, unit length and perpendicular to the normal.
    let m = mesh("meshes/no_uvs.obj");
    assert_eq!(m.triangle_count(), 4);
    assert_finite_frames(&m);
    for v in &m.vertices {
        let (n, t) = (glam::Vec3::from(v.normal), glam::Vec3::from_slice(&v.tangent[..3]));
        assert!((t.length() - 1.0).abs() < 1e-3 && n.dot(t).abs() < 1e-3, "{v:?}");
    }
}

#[test]
fn mtl_problems_are_warnings_and_missing_textures_fall_back() {
    let warnings = |p: &str| {
        let o = load_obj(&bad(p)).unwrap_or_else(|e| panic!("{p}: {e}"));
        assert_eq!(o.mesh.triangle_count(), 1, "{p}: the geometry still loads");
        o.warnings
    };
    let dir = bad("meshes");
    let d = dir.display();
    assert_eq!(
        warnings("meshes/missing_mtl.obj"),
        [format!(
            "{d}/missing_mtl.obj:1: cannot read material library {d}/nowhere.mtl: No such file or directory (os error 2)"
        )]
    );
    assert_eq!(
        warnings("meshes/bad_mtl.obj"),
        [format!("{d}/bad.mtl:3: not UTF-8 text; read with replacement characters"), format!("{d}/bad.mtl:2: Kd: expected 3 finite numbers (or 1 for a grey), found \"1 oops\"; the library is not used (its materials are the default)")]
    );
    assert_eq!(
        warnings("meshes/latin1_mtl.obj"),
        [
            format!("{d}/latin1.mtl:3: not UTF-8 text; read with replacement characters"),
            format!("{d}/latin1.mtl:3: Ns: expected a finite number, found \"\u{FFFD}\u{FFFD}\"; the library is not used (its materials are the default)"),
        ]
    );
    assert!(warnings("meshes/missing_textures.obj").is_empty(), "textures are looked at when materials are made");

    let mut assets = Assets::new();
    assets.load_obj(&bad("meshes/missing_textures.obj")).unwrap();
    let t = bad("textures").display().to_string();
    assert_eq!(
        assets.warnings(),
        [
            format!("{d}/missing_textures.mtl: material \"skin\": cannot load texture {d}/no_such_albedo.png: cannot read: No such file or directory (os error 2); using fallback:checker"),
            format!("{d}/missing_textures.mtl: material \"skin\": cannot load texture {t}/corrupt.jpg: cannot decode: Format error decoding Jpeg: \"Premature End of image\"; using fallback:flat-normal"),
            format!("{d}/missing_textures.mtl: material \"skin\": cannot load texture {d}/no_such_roughness.png: cannot read: No such file or directory (os error 2); using fallback:white"),
        ]
    );
}

#[test]
fn broken_images_fail_with_a_message() {
    let err = |p: &str| load_texture(&bad(p), TextureUsage::Color).map(|_| ()).unwrap_err().to_string();
    assert_eq!(err("textures/truncated.png"), "cannot decode: unexpected end of file");
    assert_eq!(err("textures/zero_size.png"), "cannot decode: Format error decoding Png: Invalid image dimensions");
    assert_eq!(err("textures/empty.png"), "cannot decode: unexpected end of file");
    assert_eq!(err("textures/corrupt.jpg"), "cannot decode: Format error decoding Jpeg: \"Premature End of image\"");
    assert_eq!(err("textures/nope.png"), "cannot read: No such file or directory (os error 2)");
}

#[test]
fn an_image_too_big_as_rgba8_is_refused_from_its_header_before_decoding() {
    // The header says 20000 x 20000 greyscale: 400 MB as grey (within the decoder's own limit),
    // 1.6 GB once expanded to RGBA8. The file is 65 bytes, so only the header was read.
    let err = load_texture(&bad("textures/huge_grey_header.png"), TextureUsage::Color).map(|_| ()).unwrap_err();
    assert_eq!(err.to_string(), "is 20000 x 20000: 1525 MiB as RGBA8, above the 1024 MiB a texture may take");
}

#[test]
fn cube_faces_of_different_sizes_or_not_square_fall_back_to_the_sky_colour() {
    let faces = |p: &str| load_cube_map(&bad(p)).map(|_| ()).unwrap_err();
    let s = bad("sky_sizes").display().to_string();
    assert_eq!(faces("sky_sizes"), format!("{s}/pz.png: faces must be square and the same size, found 2 x 2"));
    let o = bad("sky_oblong").display().to_string();
    assert_eq!(faces("sky_oblong"), format!("{o}/px.png: faces must be square and the same size, found 4 x 2"));
    let mut assets = Assets::new();
    let h = assets.load_skybox(&bad("sky_sizes"), Path::new("scenes/a.jsonc"), [0.1, 0.2, 0.3]);
    assert_eq!(assets.texture(h).name, "fallback:sky");
    assert_eq!(
        assets.warnings(),
        [format!("scenes/a.jsonc: environment.skybox: {s}/pz.png: faces must be square and the same size, found 2 x 2; using the sky colour")]
    );
}

#[test]
fn sixteen_bit_and_greyscale_images_become_rgba8() {
    let decode = |p: &str| decode_rgba8(&std::fs::read(bad(p)).unwrap(), Path::new(p)).unwrap();
    let (w, h, px, grey) = decode("textures/rgb16.png");
    assert_eq!((w, h, &px[..4], grey), (2, 2, &[255, 128, 0, 255][..], false), "16-bit RGB keeps the high byte");
    let (w, h, px, grey) = decode("textures/grey8.png");
    assert_eq!((w, h, grey), (4, 1, true));
    assert_eq!(px, [0, 0, 0, 255, 85, 85, 85, 255, 170, 170, 170, 255, 255, 255, 255, 255]);
    let (_, _, px, grey) = decode("textures/grey_alpha16.png");
    assert_eq!((px, grey), (vec![64, 64, 64, 128], true), "16-bit grey and alpha");
    // A greyscale file as a normal map is how a height map is recognised.
    let (_, grey) = load_texture(&bad("textures/grey8.png"), TextureUsage::Normal).unwrap();
    assert!(grey);
}

#[test]
fn images_above_the_size_limit_are_downscaled_with_a_warning() {
    let mut assets = Assets::new();
    let desc = MaterialDesc::new("m", "x.json");
    let path = bad("textures/too_wide.png");
    let h = assets.load_texture(&path, TextureUsage::Color, &desc);
    let t = assets.texture(h);
    assert_eq!((t.width, t.height), (MAX_TEXTURE_SIZE, 2));
    assert_eq!(t.mips[0].data.len(), MAX_TEXTURE_SIZE as usize * 2 * 4);
    assert_eq!(&t.mips[0].data[..4], &[200, 100, 50, 255], "a flat colour stays that colour");
    assert_eq!(
        assets.warnings(),
        [format!(
            "x.json: material \"m\": texture {} is 16400 x 2, above the 16384 limit per side: downscaled to 16384 x 2",
            path.display()
        )]
    );
}
