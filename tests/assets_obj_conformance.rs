//! OBJ and MTL read as other tools read them (issue 20): lines skipped and counted, concave
//! polygons ear-clipped, `mtllib` names with escaped spaces and several per line, every MTL
//! texture option skipped with its arguments, errors with `file:line:`, UTF-16 decoded, a broken
//! MTL only a warning; the conformance table in docs kept true; and everything else loading
//! exactly as tobj loaded it before.

use glam::{Vec2, Vec3};
use piazza::assets::mtl::parse_texture_spec;
use piazza::assets::obj::{load_obj, parse_obj, ObjMesh};
use piazza::assets::obj_conformance::{conformance_table, corpus_files};
use piazza::testing::data::obj_corpus;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn parse(text: &str) -> Result<ObjMesh, String> {
    parse_obj("t.obj", text.as_bytes(), Path::new("d"), &|_| Err("no such file".into())).map_err(|e| e.to_string())
}

/// `text` with the MTL files of `files` (name, text) beside it in folder `d`.
fn parse_with(text: &str, files: &[(&str, &str)]) -> ObjMesh {
    let files: HashMap<PathBuf, String> = files.iter().map(|(n, t)| (Path::new("d").join(n), t.to_string())).collect();
    parse_obj("t.obj", text.as_bytes(), Path::new("d"), &|p| {
        files.get(p).map(|t| t.clone().into_bytes()).ok_or_else(|| format!("no such file {}", p.display()))
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

#[test]
fn line_and_point_elements_are_skipped_and_counted_never_drawn_as_faces() {
    // A face, a closed polyline over the same corners and a point: only the face is drawn.
    let obj = parse(&format!("{QUAD}f 1 2 3 4\nl 1 2 3 4 1\nl 1 3\np 2\n")).unwrap();
    assert_eq!(obj.mesh.triangle_count(), 2, "tobj made the 5-vertex line a second, doubled face");
    assert_eq!(obj.warnings, ["t.obj: 2 line elements and 1 point element skipped: points and lines are not drawn"]);
    // A wireframe-only cube is not silently drawn solid.
    let cube = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nl 1 2 3 4 1\nl 1 3\n";
    assert_eq!(parse(cube).unwrap_err(), "has no triangles (2 line elements: points and lines are not drawn)");
}

/// A C: an annulus (radii 1 and 2) from 30 to 330 degrees, 33 corners per arc, 66 in all,
/// counter-clockwise seen from +Z.
fn c_ring() -> Vec<Vec2> {
    let arc = |r: f32, from: f32, to: f32| {
        (0..33).map(move |i| {
            let a = (from + (to - from) * i as f32 / 32.0).to_radians();
            Vec2::new(r * a.cos(), r * a.sin())
        })
    };
    arc(2.0, 30.0, 330.0).chain(arc(1.0, 330.0, 30.0)).collect()
}

fn inside_polygon(p: Vec2, poly: &[Vec2]) -> bool {
    let mut inside = false;
    for (i, &a) in poly.iter().enumerate() {
        let b = poly[(i + 1) % poly.len()];
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
            inside = !inside;
        }
    }
    inside
}

fn in_triangle(p: Vec2, [a, b, c]: [Vec2; 3]) -> bool {
    let s = |a: Vec2, b: Vec2| (b - a).perp_dot(p - a);
    s(a, b) > 0.0 && s(b, c) > 0.0 && s(c, a) > 0.0
}

/// How many triangles cover each point of a grid over the ring's bounds, against whether the
/// point is inside the outline (an independent even-odd test).
fn coverage_errors(poly: &[Vec2], triangles: &[[Vec2; 3]]) -> usize {
    let mut errors = 0;
    for i in 0..200 {
        for j in 0..200 {
            // Off the lattice of corner coordinates, so no sample sits on an edge.
            let p = Vec2::new(-2.1 + 4.2 * (i as f32 + 0.37) / 200.0, -2.1 + 4.2 * (j as f32 + 0.61) / 200.0);
            let covered = triangles.iter().filter(|t| in_triangle(p, **t)).count();
            if covered != usize::from(inside_polygon(p, poly)) {
                errors += 1;
            }
        }
    }
    errors
}

#[test]
fn a_concave_ring_is_ear_clipped_to_its_exact_area_and_outline() {
    let ring = c_ring();
    let mut text: String = ring.iter().map(|p| format!("v {} {} 0\n", p.x, p.y)).collect();
    text += &format!("f {}\n", (1..=ring.len()).map(|i| i.to_string()).collect::<Vec<_>>().join(" "));
    let obj = parse(&text).unwrap();
    let m = &obj.mesh;
    assert_eq!(m.triangle_count(), ring.len() - 2);
    let tris: Vec<[Vec2; 3]> = m
        .indices
        .chunks(3)
        .map(|t| [0, 1, 2].map(|k| Vec3::from(m.vertices[t[k] as usize].position).truncate()))
        .collect();
    // Area: the shoelace formula over the outline, against the sum of the triangles.
    let shoelace: f32 = (0..ring.len()).map(|i| ring[i].perp_dot(ring[(i + 1) % ring.len()]) * 0.5).sum();
    // Analytically: 32 chords per arc, each a triangle with the centre of area R^2 sin(d) / 2,
    // outer (R = 2) minus inner (r = 1); the two radial ends add nothing.
    let exact = 32.0 * 0.5 * (300f32 / 32.0).to_radians().sin() * (4.0 - 1.0);
    assert!((shoelace - exact).abs() < 1e-4, "the outline is the C it should be: {shoelace} vs {exact}");
    let area: f32 = tris.iter().map(|[a, b, c]| (*b - *a).perp_dot(*c - *a) * 0.5).sum();
    assert!((area - shoelace).abs() < 1e-4, "triangles {area}, outline {shoelace}");
    assert!(tris.iter().all(|[a, b, c]| (*b - *a).perp_dot(*c - *a) >= 0.0), "every triangle wound as the face");
    for v in &m.vertices {
        assert!(Vec3::from(v.normal).distance(Vec3::Z) < 1e-6, "normal {:?} from the face's winding", v.normal);
    }
    // Outline: every grid point inside the C is covered once, none in its hollow or gap.
    assert_eq!(coverage_errors(&ring, &tris), 0);
    // The check can fail: the fan tobj made from corner 0 covers the gap.
    let fan: Vec<[Vec2; 3]> = (1..ring.len() - 1).map(|i| [ring[0], ring[i], ring[i + 1]]).collect();
    assert!(coverage_errors(&ring, &fan) > 1000);
}

#[test]
fn the_same_ring_tilted_out_of_every_axis_plane_is_clipped_in_its_own_plane() {
    let rotation = glam::Quat::from_euler(glam::EulerRot::XYZ, 0.7, -0.4, 0.3);
    let ring: Vec<Vec3> = c_ring().iter().map(|p| rotation * p.extend(0.0)).collect();
    let mut text: String = ring.iter().map(|p| format!("v {} {} {}\n", p.x, p.y, p.z)).collect();
    text += &format!("f {}\n", (1..=ring.len()).map(|i| i.to_string()).collect::<Vec<_>>().join(" "));
    let m = parse(&text).unwrap().mesh;
    let area: f32 = m
        .indices
        .chunks(3)
        .map(|t| {
            let [a, b, c] = [0, 1, 2].map(|k| Vec3::from(m.vertices[t[k] as usize].position));
            (b - a).cross(c - a).length() * 0.5
        })
        .sum();
    let shoelace: f32 = (0..66).map(|i| c_ring()[i].perp_dot(c_ring()[(i + 1) % 66]) * 0.5).sum();
    assert!((area - shoelace).abs() < 1e-3, "unsigned triangle area {area} = outline {shoelace}: no overlap");
}

#[test]
fn mtllib_reads_escaped_spaces_and_several_files_on_one_line() {
    let text = format!("mtllib mtl\\ file\\ with\\ spaces.mtl other.mtl\n{QUAD}usemtl a\nf 1 2 3\nusemtl b\nf 1 3 4\n");
    let obj = parse_with(&text, &[("mtl file with spaces.mtl", "newmtl a\nKd 1 0 0\n"), ("other.mtl", "newmtl b\n")]);
    assert!(obj.warnings.is_empty(), "{:?}", obj.warnings);
    let names: Vec<&str> = obj.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["a", "b"]);
    assert_eq!(obj.materials[0].source, Path::new("d/mtl file with spaces.mtl"));
    let used: Vec<Option<usize>> = obj.mesh.submeshes.iter().map(|s| s.material).collect();
    assert_eq!(used, [Some(0), Some(1)]);
    // A name with plain spaces that exists as one file is still that one file.
    let plain = parse_with(&format!("mtllib my materials.mtl\n{QUAD}f 1 2 3\n"), &[("my materials.mtl", "newmtl c\n")]);
    assert_eq!((plain.materials.len(), plain.warnings.len()), (1, 0));
}

#[test]
fn every_mtl_texture_option_is_skipped_with_its_arguments() {
    let options = [
        ("blendu", "on"),
        ("blendv", "off"),
        ("boost", "1.5"),
        ("cc", "on"),
        ("clamp", "on"),
        ("colorspace", "sRGB"),
        ("imfchan", "r"),
        ("mm", "0.1 0.9"),
        ("o", "0.5"),
        ("o", "0.5 0.25"),
        ("o", "0.5 0.25 0"),
        ("s", "2"),
        ("s", "2 3 1"),
        ("t", "0.1 0.1 0.1"),
        ("texres", "512"),
        ("type", "sphere"),
        ("bm", "0.5"),
    ];
    for (name, args) in options {
        let statement = format!("-{name} {args} dir\\my texture.png");
        let spec = parse_texture_spec(&statement).unwrap_or_else(|| panic!("{statement}: no file"));
        assert_eq!(spec.file, "dir/my texture.png", "{statement}");
    }
    let all: String = options.iter().map(|(n, a)| format!("-{n} {a} ")).collect::<String>() + "a.png";
    let spec = parse_texture_spec(&all).unwrap();
    assert_eq!(spec.file, "a.png");
    assert_eq!((spec.offset, spec.scale, spec.bump_multiplier), (Vec2::new(0.5, 0.25), Vec2::new(2.0, 3.0), Some(0.5)));
    // Through an MTL: `-colorspace sRGB` was taken as the file name before.
    let obj = parse_with(
        &format!("mtllib m.mtl\n{QUAD}usemtl m\nf 1 2 3\n"),
        &[("m.mtl", "newmtl m\nmap_Kd -colorspace sRGB -o 0.5 albedo.png\n")],
    );
    assert_eq!(obj.materials[0].albedo_map.as_deref(), Some(Path::new("d/albedo.png")));
}

#[test]
fn malformed_obj_lines_are_errors_naming_file_line_found_and_expected() {
    let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let cases = [
        (
            format!("{tri}f 0 1 2\n"),
            "t.obj:4: f: expected a vertex index from 1 (or negative, counting back), found 0 in \"0\"",
        ),
        (
            format!("{tri}f -1 -2 -4\n"),
            "t.obj:4: f: expected a vertex index from -3 (the vertices so far), found -4 in \"-4\"",
        ),
        (format!("{tri}f 1 2 4\n"), "t.obj:4: f: expected a vertex index up to 3 (the file's vertices), found 4"),
        (
            format!("{tri}vt 0 0\nf 1/1 2/2 3/1\n"),
            "t.obj:5: f: expected a texcoord index up to 1 (the file's texcoords), found 2",
        ),
        (
            format!("{tri}f 1/x 2 3\n"),
            "t.obj:4: f: expected v, v/vt, v//vn or v/vt/vn with whole-number indices, found \"1/x\"",
        ),
        ("v 0 0 3.1+e2\n".into(), "t.obj:1: v: expected a number, found \"3.1+e2\""),
        ("v 0 NaN 0\n".into(), "t.obj:1: v: expected a finite number, found \"NaN\""),
        ("v 0 0 0\nv inf 0 0\n".into(), "t.obj:2: v: expected a finite number, found \"inf\""),
        ("v 0 0\n".into(), "t.obj:1: v: expected 3 numbers (x y z), found \"0 0\""),
        ("v 0 0 0 0\n".into(), "t.obj:1: v: expected a w other than 0 (it divides x y z), found 0"),
        ("vn 0 1,5 0\n".into(), "t.obj:1: vn: expected a number, found \"1,5\""),
        (format!("{tri}usemtl\nf 1 2 3\n"), "t.obj:4: usemtl: expected a material name, found nothing"),
    ];
    for (text, want) in cases {
        assert_eq!(parse(&text).map(|_| ()).unwrap_err(), want, "{text}");
    }
}

#[test]
fn a_malformed_mtl_is_a_warning_naming_its_line_and_the_geometry_keeps_the_default_material() {
    let text = format!("mtllib m.mtl\n{QUAD}usemtl m\nf 1 2 3\n");
    for (mtl, want) in [
        ("newmtl\nKd 1 1 1\n", "d/m.mtl:1: newmtl: expected a material name, found nothing"),
        (
            "newmtl m\nKd 1 0 3.1+e2\n",
            "d/m.mtl:2: Kd: expected 3 finite numbers (or 1 for a grey), found \"1 0 3.1+e2\"",
        ),
        ("newmtl m\nd inf\n", "d/m.mtl:2: d: expected a finite number, found \"inf\""),
        ("newmtl m\nmap_Kd\n", "d/m.mtl:2: map_Kd: expected a file name (after any options), found nothing"),
    ] {
        let obj = parse_with(&text, &[("m.mtl", mtl)]);
        assert_eq!(obj.warnings, [format!("{want}; the library is not used (its materials are the default)")]);
        assert_eq!(obj.mesh.triangle_count(), 1);
        assert_eq!(obj.mesh.submeshes[0].material, None);
        assert!(obj.materials.is_empty());
    }
}

#[test]
fn utf16_files_with_a_byte_order_mark_are_decoded() {
    let text = format!("mtllib m.mtl\n{QUAD}usemtl m\nf 1 2 3 4\n");
    let utf16 =
        |t: &str| [0xFF, 0xFE].into_iter().chain(t.encode_utf16().flat_map(u16::to_le_bytes)).collect::<Vec<u8>>();
    let mtl = utf16("newmtl m\nKd 0.5 0.5 0.5\n");
    let obj = parse_obj("t.obj", &utf16(&text), Path::new("d"), &|_| Ok(mtl.clone())).unwrap();
    assert_eq!((obj.mesh.triangle_count(), obj.materials.len()), (2, 1));
    assert!(obj.warnings.is_empty(), "{:?}", obj.warnings);
    assert_eq!(obj.materials[0].albedo.x, 0.5);
}

/// The OBJ corpus, canonical (the conformance table names files relative to it).
fn corpus() -> PathBuf {
    let dir = obj_corpus();
    std::fs::canonicalize(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
}

#[test]
fn the_conformance_table_in_the_docs_is_what_the_loader_does_now() {
    let dir = corpus();
    let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/obj-conformance.md");
    let committed = std::fs::read_to_string(&doc).unwrap_or_default();
    let now = conformance_table(&dir);
    assert!(now.lines().filter(|l| l.starts_with("| `")).count() >= 40, "{now}");
    if committed != now {
        let diff: Vec<String> = now
            .lines()
            .zip(committed.lines().chain(std::iter::repeat("")))
            .filter(|(a, b)| a != b)
            .take(5)
            .map(|(a, b)| format!("now:  {a}\ndocs: {b}"))
            .collect();
        panic!("{} is stale (cargo run --release --bin obj-conformance):\n{}", doc.display(), diff.join("\n"));
    }
}

/// The mesh tobj 4 made of `path` under the loader this parser replaced: tobj's models grouped
/// by material in order of first use, concatenated (positions, UVs and indices only: normals
/// and tangents are generated from them).
fn tobj_mesh(path: &Path) -> Option<(Vec<[f32; 3]>, Vec<u32>)> {
    let options = tobj::LoadOptions { single_index: true, triangulate: true, ignore_points: true, ignore_lines: true };
    let (models, _) = tobj::load_obj(path, &options).ok()?;
    let mut groups: Vec<(Option<usize>, Vec<&tobj::Mesh>)> = Vec::new();
    for m in models.iter().filter(|m| !m.mesh.indices.is_empty()) {
        match groups.iter_mut().find(|(g, _)| *g == m.mesh.material_id) {
            Some((_, list)) => list.push(&m.mesh),
            None => groups.push((m.mesh.material_id, vec![&m.mesh])),
        }
    }
    let (mut positions, mut indices) = (Vec::new(), Vec::new());
    for m in groups.iter().flat_map(|(_, list)| list) {
        let base = positions.len() as u32;
        positions.extend(m.positions.chunks(3).map(|p| [p[0], p[1], p[2]]));
        indices.extend(m.indices.iter().map(|i| i + base));
    }
    Some((positions, indices))
}

/// What tobj read differently on purpose: (an `l` of 3 or more corners, a face of more than 4).
fn polylines_and_polygons(path: &Path) -> (bool, bool) {
    let text = String::from_utf8_lossy(&std::fs::read(path).unwrap_or_default()).into_owned();
    let has = |keyword: &str, words: usize| {
        text.lines().any(|l| l.split_whitespace().next() == Some(keyword) && l.split_whitespace().count() > words)
    };
    (has("l", 3), has("f", 5))
}

#[test]
fn files_without_polygons_or_polylines_load_exactly_as_tobj_loaded_them() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<PathBuf> = corpus_files(&corpus());
    for sub in ["assets/meshes", "tests/data/meshes", "tests/data/bad/meshes"] {
        let mut here: Vec<PathBuf> = std::fs::read_dir(root.join(sub)).unwrap().flatten().map(|e| e.path()).collect();
        here.retain(|p| p.extension().is_some_and(|e| e == "obj"));
        files.extend(here);
    }
    let (mut same, mut polygons) = (0, 0);
    for f in &files {
        let (Some((positions, indices)), Ok(ours)) = (tobj_mesh(f), load_obj(f)) else { continue };
        let (polylines, polygon) = polylines_and_polygons(f);
        if polylines {
            continue; // tobj drew them as faces: their corners are in its mesh, not ours
        }
        let mine: Vec<[f32; 3]> = ours.mesh.vertices.iter().map(|v| v.position).collect();
        assert_eq!(mine, positions, "{}: vertices", f.display());
        if polygon {
            assert_eq!(ours.mesh.indices.len(), indices.len(), "{}: n - 2 triangles per face", f.display());
            polygons += 1;
        } else {
            assert_eq!(ours.mesh.indices, indices, "{}: triangles", f.display());
            same += 1;
        }
    }
    println!("{same} files identical to tobj's mesh, {polygons} with polygons (same vertices, as many triangles)");
    assert!(same >= 30, "{same}");
}

#[test]
fn a_bare_model_is_a_scene_with_a_sun_and_a_camera_framing_it_and_its_errors_name_it_once() {
    use piazza::scene::{LightType, ObjectKind, Scene};
    let dir = std::env::temp_dir().join(format!("piazza-bare-model-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("Offset Quad.OBJ");
    std::fs::write(&model, "v 10 0 0\nv 12 0 0\nv 12 2 0\nv 10 2 0\nf 1 2 3 4\n").unwrap();
    let mut assets = piazza::assets::Assets::new();
    let scene = Scene::load(&model, &mut assets).unwrap();
    assert_eq!(scene.name, "Offset Quad");
    let lights: Vec<LightType> = scene
        .objects()
        .filter_map(|o| match &o.kind {
            ObjectKind::Light(l) => Some(l.light_type()),
            _ => None,
        })
        .collect();
    assert_eq!(lights, [LightType::Directional]);
    assert!(scene.active_camera_node().is_none(), "the framing camera is used");
    // The camera looks at the model's centre (11, 1, 0), wherever the model sits.
    let camera = scene.camera(&assets).world;
    let forward = -camera.z_axis.truncate();
    let to_centre = (Vec3::new(11.0, 1.0, 0.0) - camera.w_axis.truncate()).normalize();
    assert!(forward.dot(to_centre) > 0.9999, "{forward} vs {to_centre}");
    // A broken model names its file and line once, not as a scene file's field.
    std::fs::write(&model, "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
    let err = Scene::load(&model, &mut piazza::assets::Assets::new()).map(|_| ()).unwrap_err().to_string();
    let m = model.display();
    assert_eq!(err, format!("{m}:3: f: expected a vertex index up to 2 (the file's vertices), found 3"));
    std::fs::write(&model, "v 0 0 0\n").unwrap();
    let err = Scene::load(&model, &mut piazza::assets::Assets::new()).map(|_| ()).unwrap_err().to_string();
    assert_eq!(err, format!("{m}: has no triangles (no faces: points and lines are not drawn)"));
    let _ = std::fs::remove_dir_all(&dir);
}
