//! The OBJ conformance table (docs/obj-conformance.md): every OBJ in the corpus
//! (`tests/data/obj`: tinyobjloader's models and tobj's fixtures), what piazza makes of
//! it beside what tinyobjloader's own tester (tests/tester.cc at b5346fa) expects. Written by
//! `cargo run --release --bin obj-conformance`; a test regenerates it and compares.

use super::obj::{count, load_obj};
use std::collections::BTreeSet;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Per corpus file: what tinyobjloader's tester asserts of it ("" when it has no test), and why
/// piazza differs where it does so on purpose ("" when it agrees).
const EXPECTED: &[(&str, &str, &str)] = &[
    (
        "tinyobjloader/catmark_torus_creases0.obj",
        "loads; 1 shape; 8 subdivision tags",
        "`t` tags are not read (no subdivision)",
    ),
    ("tinyobjloader/colorspace-issue-184.obj", "loads; 1 shape, 1 material; map_Kd `-colorspace sRGB`", ""),
    ("tinyobjloader/cornell_box.obj", "loads", ""),
    ("tinyobjloader/cube.obj", "loads; 6 shapes named by `g`", ""),
    ("tinyobjloader/cube-vertexcol.obj", "loads; 8 vertex colours", "vertex colours are read and not used"),
    (
        "tinyobjloader/invalid-face-definition.obj",
        "loads; 1 shape with 0 indices",
        "nothing to draw is an error: a scene would show nothing",
    ),
    ("tinyobjloader/invalid-relative-texture-index.obj", "fails (texcoord index before the first)", ""),
    ("tinyobjloader/invalid-relative-vertex-index.obj", "fails (vertex index before the first)", ""),
    ("tinyobjloader/issue-138.obj", "loads; 2 shapes, 2 materials", ""),
    ("tinyobjloader/issue-140-zero-face-idx.obj", "fails (index 0)", ""),
    (
        "tinyobjloader/issue-162-smoothing-group.obj",
        "loads; 2 shapes with smoothing groups",
        "smoothing groups are not read: normals are smooth per object",
    ),
    ("tinyobjloader/issue-235-usemtl-then-o.obj", "loads; 2 shapes, 2 materials", ""),
    (
        "tinyobjloader/issue-244-mtl-searchpaths.obj",
        "loads with no warning; 2 shapes, 2 materials (MTL found on a search path)",
        "MTL files are looked for beside the OBJ only",
    ),
    ("tinyobjloader/issue-246-usemtl-whitespace.obj", "loads with no warning; 1 material, used", ""),
    ("tinyobjloader/issue-248-texres-texopt.obj", "loads with no warning; map_Kd `input.jpg` after `-texres 512`", ""),
    ("tinyobjloader/issue-295-trianguation-failure.obj", "loads with no warning; 28 triangles", ""),
    ("tinyobjloader/issue-92.obj", "loads; 1 material; map_Kd `tmp.png` (trailing space dropped)", ""),
    ("tinyobjloader/issue-95.obj", "loads; 1 material with transmittance (Kt)", "transmittance is not used"),
    ("tinyobjloader/issue-95-2.obj", "loads; 1 material with transmittance (Tf)", "transmittance is not used"),
    ("tinyobjloader/leading-decimal-dot-issue-201.obj", "loads; 1 shape, 1 material; `.575869` read", ""),
    (
        "tinyobjloader/leading-zero-in-exponent-notation-issue-210.obj",
        "loads; 1 shape, 1 material; `0.8e-001` read",
        "",
    ),
    (
        "tinyobjloader/line-prim.obj",
        "loads; 1 shape of 2 polylines (8 line indices), no faces",
        "lines are not drawn; with nothing else to draw that is an error",
    ),
    ("tinyobjloader/map-bump.obj", "loads; 2 materials; map_Bump `bump.jpg`", ""),
    ("tinyobjloader/mtl filename with whitespace issue46.obj", "loads; 1 material, `green`", ""),
    ("tinyobjloader/mtllib-multiple-files-issue-112.obj", "loads; 1 material", ""),
    ("tinyobjloader/norm-texopt.obj", "loads; 1 shape, 1 material; `norm -bm 3`", ""),
    (
        "tinyobjloader/pbr-mat-ext.obj",
        "loads; 1 material with PBR values and maps",
        "sheen, clearcoat and anisotropy are not used",
    ),
    (
        "tinyobjloader/points-prim.obj",
        "loads; 1 shape of 8 points, no faces",
        "points are not drawn; with nothing else to draw that is an error",
    ),
    ("tinyobjloader/refl.obj", "loads; 5 materials; refl `reflection.tga`", "reflection maps are not used"),
    (
        "tinyobjloader/texture-filename-with-whitespace.obj",
        "loads with no error; map_Kd `texture 01.png`, bump `bump 01.png -bm 2`",
        "",
    ),
    (
        "tinyobjloader/texture-options-issue-85.obj",
        "loads; 1 shape, 3 materials; every texture option read",
        "options other than -o, -s and -bm are skipped, not used",
    ),
    ("tinyobjloader/tr-and-d-issue-43.obj", "loads; 2 materials, dissolve 0.75 (d over Tr)", ""),
    ("tinyobjloader/usemtl-issue-104.obj", "loads; 1 shape (`usemtl` on the last line)", ""),
];

/// Every `.obj` under `dir`'s sub-folders, sorted.
pub fn corpus_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .flat_map(|d| std::fs::read_dir(d.path()).into_iter().flatten().flatten())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "obj"))
        .collect();
    files.sort();
    files
}

/// What piazza makes of one file, with `dir` cut from the paths in messages.
pub fn describe(path: &Path, dir: &Path) -> String {
    let prefix = format!("{}/", dir.display());
    let strip = |s: &str| s.replace(&prefix, "").replace('|', "\\|");
    match load_obj(path) {
        Ok(obj) => {
            let textures: BTreeSet<&PathBuf> = obj
                .materials
                .iter()
                .flat_map(|m| {
                    [&m.albedo_map, &m.normal_map, &m.roughness_map, &m.metallic_map, &m.ao_map, &m.emissive_map]
                })
                .flatten()
                .collect();
            let mut s = format!(
                "{}, {}, {} named",
                count(obj.mesh.triangle_count(), "triangle"),
                count(obj.materials.len(), "material"),
                count(textures.len(), "texture")
            );
            for w in &obj.warnings {
                let _ = write!(s, "<br>warning: {}", strip(w));
            }
            s
        }
        Err(e) => format!("**error**: {}", strip(&e.to_string())),
    }
}

/// The whole of docs/obj-conformance.md for the corpus in `dir`.
pub fn conformance_table(dir: &Path) -> String {
    let mut s = String::from(
        "# OBJ conformance\n\n\
         Every OBJ file in the corpus (`tests/data/obj/`: tinyobjloader's test models, tobj's\n\
         fixtures, Keenan Crane's spot), what piazza's loader makes of it, beside what tinyobjloader's own\n\
         tester (`tests/tester.cc` at commit b5346fa) asserts of it, and why piazza differs where it does on\n\
         purpose. Regenerate with `cargo run --release --bin obj-conformance` (it rewrites this file);\n\
         `tests/assets_obj_conformance.rs` fails when this file and the loader disagree.\n\n\
         Triangles are after triangulation (quads split along a diagonal, larger polygons by ear\n\
         clipping); materials are the MTL materials loaded (an unknown `usemtl` draws with the default\n\
         material); textures are the distinct image files the materials name (a missing one is a warning\n\
         when the scene loads it, not here).\n\n\
         | file | piazza | tinyobjloader's tester expects | where piazza differs on purpose |\n\
         | --- | --- | --- | --- |\n",
    );
    for path in corpus_files(dir) {
        let rel = path.strip_prefix(dir).unwrap_or(&path).to_string_lossy().replace('\\', "/");
        let (expects, differs) =
            EXPECTED.iter().find(|(f, _, _)| *f == rel).map_or(("(no test)", ""), |(_, e, d)| (*e, *d));
        let _ = writeln!(s, "| `{rel}` | {} | {expects} | {differs} |", describe(&path, dir));
    }
    s
}
