//! Wavefront OBJ meshes through tobj: one index, triangulated, one submesh per material, normals
//! generated when the file has none, Lengyel tangents, object-space bounds, `u32` indices.
//! OBJ's V runs up from the bottom; ours runs down from the top, so V is flipped here.

use super::material::MaterialDesc;
use super::mesh::{MeshData, Submesh, Vertex};
use super::mtl::material_from_mtl;
use super::tangents::{generate_normals, generate_tangents};
use std::cell::RefCell;
use std::collections::HashMap;
use std::io::{BufReader, Cursor};
use std::path::{Path, PathBuf};

/// A loaded OBJ: the mesh, the MTL materials its submeshes index, and what went wrong along the
/// way that did not stop it (a missing MTL, say).
#[derive(Clone, Debug)]
pub struct ObjMesh {
    pub mesh: MeshData,
    /// `Submesh::material` indexes this list.
    pub materials: Vec<MaterialDesc>,
    pub warnings: Vec<String>,
}

/// Why an OBJ could not become a mesh.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ObjError {
    #[error("cannot read: {0}")]
    Io(String),
    #[error("cannot parse: {0}")]
    Parse(tobj::LoadError),
    #[error("has no triangles (points and lines are not drawn)")]
    NoTriangles,
    #[error("vertex {0} has a position that is not a finite number")]
    NonFinitePosition(usize),
    #[error("has more than 4294967295 vertices")]
    TooLarge,
    #[error("the OBJ parser failed unexpectedly: {0}")]
    ParserPanicked(String),
}

/// Reads the files an OBJ refers to (its MTL libraries), relative to the OBJ's folder.
pub type FileReader<'a> = dyn Fn(&Path) -> Result<Vec<u8>, String> + 'a;

/// Loads the OBJ at `path` and the MTL files it names.
pub fn load_obj(path: &Path) -> Result<ObjMesh, ObjError> {
    let bytes = std::fs::read(path).map_err(|e| ObjError::Io(e.to_string()))?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let path = &super::paths::normalize(path);
    parse_obj(&path.display().to_string(), &bytes, dir, &|p| std::fs::read(p).map_err(|e| e.to_string()))
}

/// Parses OBJ `bytes` named `name`; MTL libraries are read through `read` from `dir`.
pub fn parse_obj(name: &str, bytes: &[u8], dir: &Path, read: &FileReader) -> Result<ObjMesh, ObjError> {
    let warnings = RefCell::new(Vec::new());
    // tobj reads text lines and gives up with "read error" at the first invalid UTF-8 byte
    // (Latin-1 comments and object names are common): read such a file with replacement
    // characters instead, and say where.
    let lossy;
    let bytes = match std::str::from_utf8(bytes) {
        Ok(_) => bytes,
        Err(e) => {
            let line = 1 + bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count();
            warnings.borrow_mut().push(format!("{name}:{line}: not UTF-8 text; read with replacement characters"));
            lossy = String::from_utf8_lossy(bytes).into_owned();
            lossy.as_bytes()
        }
    };
    check_face_indices(std::str::from_utf8(bytes).unwrap_or_default())?;
    let libraries: RefCell<Vec<(PathBuf, usize)>> = RefCell::new(Vec::new());
    let load_mtl = |lib: &Path| load_libraries(name, lib, dir, read, &warnings, &libraries);
    let options = tobj::LoadOptions { single_index: true, triangulate: true, ignore_points: true, ignore_lines: true };
    // tobj is third-party code fed arbitrary files: a panic in it must become an error, not
    // take the viewer down.
    let parsed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        tobj::load_obj_buf(&mut BufReader::new(Cursor::new(bytes)), &options, load_mtl)
    }))
    .map_err(|p| ObjError::ParserPanicked(panic_text(&p)))?;
    let (models, materials) = parsed.map_err(ObjError::Parse)?;
    let mut warnings = warnings.into_inner();
    let materials = materials.unwrap_or_default();
    let mut descs = Vec::with_capacity(materials.len());
    let mut libs = libraries.into_inner().into_iter();
    let mut current: Option<(PathBuf, usize)> = None;
    for m in &materials {
        while current.as_ref().map_or(true, |(_, left)| *left == 0) {
            current = libs.next().or_else(|| Some((PathBuf::from(name), usize::MAX)));
        }
        if let Some((file, left)) = current.as_mut() {
            *left -= 1;
            let mtl_dir = file.parent().unwrap_or(dir).to_path_buf();
            descs.push(material_from_mtl(m, file, &mtl_dir, &mut warnings));
        }
    }
    let mesh = build_mesh(name, &models, descs.len())?;
    Ok(ObjMesh { mesh, materials: descs, warnings })
}

/// tobj's material callback: `mtllib a.mtl b.mtl` arrives as one path, so when it does not exist
/// as a whole, each word is tried as its own library. Missing libraries become warnings.
fn load_libraries(
    obj: &str,
    lib: &Path,
    dir: &Path,
    read: &FileReader,
    warnings: &RefCell<Vec<String>>,
    libraries: &RefCell<Vec<(PathBuf, usize)>>,
) -> tobj::MTLLoadResult {
    let written = lib.to_string_lossy().replace('\\', "/");
    let whole = super::paths::resolve(dir, &written);
    let candidates: Vec<PathBuf> = if read(&whole).is_ok() || !written.contains(' ') {
        vec![whole]
    } else {
        written.split_whitespace().map(|w| super::paths::resolve(dir, w)).collect()
    };
    let mut all = Vec::new();
    let mut names = HashMap::new();
    for path in candidates {
        let bytes = match read(&path) {
            Ok(b) => b,
            Err(e) => {
                warnings.borrow_mut().push(format!("{obj}: cannot read material library {}: {e}", path.display()));
                continue;
            }
        };
        // As for the OBJ: invalid UTF-8 would stop tobj with "read error".
        let text = match String::from_utf8(bytes) {
            Ok(text) => text,
            Err(e) => String::from_utf8_lossy(e.as_bytes()).into_owned(),
        };
        let bytes = match expand_grey_colours(&text) {
            Ok(Some(fixed)) => fixed.into_bytes(),
            Ok(None) => text.into_bytes(),
            Err((line, e)) => {
                warnings.borrow_mut().push(format!("{}:{line}: cannot parse material library: {e}", path.display()));
                continue;
            }
        };
        match tobj::load_mtl_buf(&mut BufReader::new(Cursor::new(bytes))) {
            Ok((mats, _)) => {
                libraries.borrow_mut().push((path.clone(), mats.len()));
                for m in mats {
                    names.insert(m.name.clone(), all.len());
                    all.push(m);
                }
            }
            Err(e) => warnings.borrow_mut().push(format!("{}: cannot parse material library: {e}", path.display())),
        }
    }
    Ok((all, names.into_iter().collect()))
}

/// tobj 4.0.5 turns a relative (negative) face index reaching before the first element into a
/// huge `usize`, then computes `vt * 2 + 1` and `vn * 3 + 2` unchecked: an overflow panic with
/// overflow checks, a wrapped (possibly in-range) index without. Such texcoord and normal
/// indices, and any beyond `u32::MAX`, get the error tobj gives an out-of-range index.
fn check_face_indices(text: &str) -> Result<(), ObjError> {
    let (mut texcoords, mut normals) = (0usize, 0usize);
    for line in text.lines() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("vt") => texcoords += 1,
            Some("vn") => normals += 1,
            Some("f") => {
                for vertex in words {
                    let mut parts = vertex.split('/').skip(1);
                    let out_of_range = |part: Option<&str>, count: usize| {
                        part.and_then(|p| p.parse::<isize>().ok()).is_some_and(|x| {
                            x.unsigned_abs() > u32::MAX as usize || (x < 0 && x.unsigned_abs() > count)
                        })
                    };
                    if out_of_range(parts.next(), texcoords) {
                        return Err(ObjError::Parse(tobj::LoadError::FaceTexCoordOutOfBounds));
                    }
                    if out_of_range(parts.next(), normals) {
                        return Err(ObjError::Parse(tobj::LoadError::FaceNormalOutOfBounds));
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// tobj 4.0.5 panics (`parse_float3`'s unwrap) on a `Ka`, `Kd`, `Ks` or `Ke` line with fewer than
/// three values. The MTL spec lets one value stand for a grey (`Kd 0.5` is `Kd 0.5 0.5 0.5`), so
/// that is expanded (`Some` is the rewritten text); none or two numbers are refused with the line.
fn expand_grey_colours(text: &str) -> Result<Option<String>, (usize, String)> {
    let mut fixed: Option<Vec<String>> = None;
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let Some(key @ ("Ka" | "Kd" | "Ks" | "Ke")) = words.next() else { continue };
        let values: Vec<&str> = words.collect();
        let grey = match values[..] {
            // Three or more, or a word that is not a number: tobj's own checks apply.
            [_, _, _, ..] => continue,
            _ if values.iter().any(|v| v.parse::<f32>().is_err()) => continue,
            [v] => v,
            _ => {
                return Err((i + 1, format!("{key} needs 3 numbers (or 1 for a grey), found \"{}\"", values.join(" "))))
            }
        };
        let lines = fixed.get_or_insert_with(|| text.lines().map(str::to_owned).collect());
        lines[i] = format!("{key} {grey} {grey} {grey}");
    }
    Ok(fixed.map(|lines| lines.join("\n")))
}

fn panic_text(p: &Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_default()
}

/// Concatenates tobj's models, grouped by material in order of first use, into one mesh.
fn build_mesh(name: &str, models: &[tobj::Model], material_count: usize) -> Result<MeshData, ObjError> {
    let mut groups: Vec<(Option<usize>, Vec<&tobj::Mesh>)> = Vec::new();
    for model in models.iter().filter(|m| !m.mesh.indices.is_empty()) {
        let id = model.mesh.material_id.filter(|&i| i < material_count);
        match groups.iter_mut().find(|(g, _)| *g == id) {
            Some((_, list)) => list.push(&model.mesh),
            None => groups.push((id, vec![&model.mesh])),
        }
    }
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    let mut submeshes = Vec::new();
    for (material, meshes) in groups {
        let first_index = indices.len() as u32;
        for m in meshes {
            append(&mut vertices, &mut indices, m)?;
        }
        let index_count = indices.len() as u32 - first_index;
        submeshes.push(Submesh { first_index, index_count, material });
    }
    if indices.is_empty() {
        return Err(ObjError::NoTriangles);
    }
    generate_tangents(&mut vertices, &indices);
    let mut mesh = MeshData::new(name, vertices, indices);
    mesh.submeshes = submeshes;
    Ok(mesh)
}

/// Appends one tobj mesh, flipping V and generating normals when it has none.
fn append(vertices: &mut Vec<Vertex>, indices: &mut Vec<u32>, m: &tobj::Mesh) -> Result<(), ObjError> {
    let count = m.positions.len() / 3;
    let base = vertices.len();
    if base + count > u32::MAX as usize {
        return Err(ObjError::TooLarge);
    }
    let has_normals = m.normals.len() == count * 3 && m.normals.iter().all(|v| v.is_finite());
    let has_uvs = m.texcoords.len() == count * 2 && m.texcoords.iter().all(|v| v.is_finite());
    for i in 0..count {
        let position = [m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]];
        if !position.iter().all(|v| v.is_finite()) {
            return Err(ObjError::NonFinitePosition(i));
        }
        let normal =
            if has_normals { [m.normals[3 * i], m.normals[3 * i + 1], m.normals[3 * i + 2]] } else { [0.0; 3] };
        let uv = if has_uvs { [m.texcoords[2 * i], 1.0 - m.texcoords[2 * i + 1]] } else { [0.0; 2] };
        vertices.push(Vertex { position, normal, uv, ..Vertex::default() });
    }
    // Triangles pointing past the vertices tobj gave are dropped rather than trusted.
    let local: Vec<u32> =
        m.indices.chunks_exact(3).filter(|t| t.iter().all(|&i| (i as usize) < count)).flatten().copied().collect();
    let added = &mut vertices[base..];
    if has_normals {
        for v in added.iter_mut() {
            v.normal = glam::Vec3::from(v.normal).try_normalize().unwrap_or(glam::Vec3::Y).into();
        }
    } else {
        generate_normals(added, &local);
    }
    indices.extend(local.iter().map(|&i| i + base as u32));
    Ok(())
}
