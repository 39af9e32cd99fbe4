//! Wavefront OBJ meshes: parsed by [`super::obj_parse`] (errors with their line), one index per
//! corner, faces triangulated by [`super::polygon`], one submesh per material, normals generated
//! when the file has none, Lengyel tangents, object-space bounds, `u32` indices. OBJ's V runs up
//! from the bottom; ours runs down from the top, so V is flipped here.

use super::material::MaterialDesc;
use super::mesh::{MeshData, Submesh, Vertex};
use super::mtl::material_from_mtl;
use super::mtl_parse::parse_mtl_text;
use super::obj_parse::{parse_obj_text, Corner, MaterialLibraries, ObjFaces, NONE};
use super::obj_text::decode_text;
use super::polygon::triangulate;
use super::tangents::{generate_normals, generate_tangents};
use std::collections::HashMap;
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
    /// A malformed line: `file:line: keyword: expected ..., found ...`.
    #[error("{file}:{line}: {message}")]
    Syntax { file: String, line: usize, message: String },
    /// No faces; the line and point elements it skipped are counted.
    #[error("has no triangles ({}: points and lines are not drawn)", skipped_text(*.lines, *.points, "no faces"))]
    NoTriangles { lines: usize, points: usize },
    #[error("has more than 4294967295 vertices")]
    TooLarge,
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
    let mut warnings = Vec::new();
    let text = decode_text(name, bytes, &mut warnings);
    let mut libraries = Libraries { obj: name, dir, read, materials: Vec::new(), by_name: HashMap::new(), warnings };
    let faces = parse_obj_text(&text, &mut libraries).map_err(|(line, message)| ObjError::Syntax {
        file: name.to_string(),
        line,
        message,
    })?;
    let Libraries { materials, mut warnings, .. } = libraries;
    if faces.models.is_empty() {
        return Err(ObjError::NoTriangles { lines: faces.skipped_lines, points: faces.skipped_points });
    }
    if faces.skipped_lines + faces.skipped_points > 0 {
        let skipped = skipped_text(faces.skipped_lines, faces.skipped_points, "");
        warnings.push(format!("{name}: {skipped} skipped: points and lines are not drawn"));
    }
    if let Some(line) = faces.non_finite_normal {
        warnings.push(format!("{name}:{line}: vn: not a finite number; its object's normals are generated instead"));
    }
    if let Some(line) = faces.non_finite_texcoord {
        warnings.push(format!("{name}:{line}: vt: not a finite number; its object has no texture coordinates"));
    }
    if let Some(line) = faces.texcoord_indices_without_vt {
        warnings.push(format!("{name}:{line}: f: texcoord indices in a file with no vt; ignored"));
    }
    if let Some(line) = faces.normal_indices_without_vn {
        warnings
            .push(format!("{name}:{line}: f: normal indices in a file with no vn; ignored (normals are generated)"));
    }
    let models = export_models(&faces);
    let descs: Vec<MaterialDesc> = materials
        .iter()
        .map(|(m, file)| material_from_mtl(m, file, file.parent().unwrap_or(dir), &mut warnings))
        .collect();
    let mesh = build_mesh(name, &models, descs.len())?;
    Ok(ObjMesh { mesh, materials: descs, warnings })
}

/// "1 triangle", "2 triangles".
pub fn count(n: usize, what: &str) -> String {
    format!("{n} {what}{}", if n == 1 { "" } else { "s" })
}

/// "2 line elements and 1 point element" (or `none` when there are neither).
fn skipped_text(lines: usize, points: usize, none: &str) -> String {
    match (lines, points) {
        (0, 0) => none.to_string(),
        (l, 0) => count(l, "line element"),
        (0, p) => count(p, "point element"),
        (l, p) => format!("{} and {}", count(l, "line element"), count(p, "point element")),
    }
}

/// The MTL libraries an OBJ names, loaded as `mtllib` lines are met (so `usemtl` finds what was
/// loaded before it, as in tobj); missing or malformed ones are warnings with the default
/// material in their place.
struct Libraries<'a> {
    obj: &'a str,
    dir: &'a Path,
    read: &'a FileReader<'a>,
    /// Each material with the MTL file it came from.
    materials: Vec<(tobj::Material, PathBuf)>,
    by_name: HashMap<String, usize>,
    warnings: Vec<String>,
}

impl MaterialLibraries for Libraries<'_> {
    fn load(&mut self, files: Vec<String>, line: usize) {
        let obj = self.obj;
        if files.is_empty() {
            self.warnings.push(format!("{obj}:{line}: mtllib: expected a file name, found nothing"));
            return;
        }
        // A name with unescaped spaces reads as several names: the whole line wins if it exists.
        let whole = super::paths::resolve(self.dir, &files.join(" "));
        let paths: Vec<PathBuf> = if files.len() > 1 && (self.read)(&whole).is_ok() {
            vec![whole]
        } else {
            files.iter().map(|f| super::paths::resolve(self.dir, f)).collect()
        };
        for path in paths {
            let bytes = match (self.read)(&path) {
                Ok(b) => b,
                Err(e) => {
                    let message = format!("{obj}:{line}: cannot read material library {}: {e}", path.display());
                    self.warnings.push(message);
                    continue;
                }
            };
            let mtl = path.display().to_string();
            let text = decode_text(&mtl, &bytes, &mut self.warnings);
            match parse_mtl_text(&text) {
                Ok(materials) => {
                    for m in materials {
                        self.by_name.insert(m.name.clone(), self.materials.len());
                        self.materials.push((m, path.clone()));
                    }
                }
                Err((at, message)) => self
                    .warnings
                    .push(format!("{mtl}:{at}: {message}; the library is not used (its materials are the default)")),
            }
        }
    }

    fn find(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }
}

/// One tobj-shaped mesh per model: corners de-duplicated by their (v, vt, vn) within the model,
/// in first-use order, and each face triangulated ([`triangulate`]).
fn export_models(obj: &ObjFaces) -> Vec<tobj::Model> {
    let mut models = Vec::with_capacity(obj.models.len());
    let mut points = Vec::new();
    let mut local = Vec::new();
    for model in &obj.models {
        let mut mesh = tobj::Mesh { material_id: model.material, ..Default::default() };
        let corners: usize = model.faces.iter().map(|f| f.1 as usize).sum();
        let mut keys: HashMap<Corner, u32> = HashMap::with_capacity(corners);
        for &(first, count, _) in &model.faces {
            let corners = &obj.corners[first as usize..(first + count) as usize];
            local.clear();
            for c in corners {
                let next = keys.len() as u32;
                let index = *keys.entry(*c).or_insert_with(|| {
                    mesh.positions.extend_from_slice(&obj.positions[c[0] as usize]);
                    // An index into an empty list is kept in the key (as tobj keeps it) but reads nothing.
                    if c[1] != NONE && !obj.texcoords.is_empty() {
                        mesh.texcoords.extend_from_slice(&obj.texcoords[c[1] as usize]);
                    }
                    if c[2] != NONE && !obj.normals.is_empty() {
                        mesh.normals.extend_from_slice(&obj.normals[c[2] as usize]);
                    }
                    next
                });
                local.push(index);
            }
            if count == 3 {
                mesh.indices.extend_from_slice(&local);
                continue;
            }
            points.clear();
            points.extend(corners.iter().map(|c| glam::Vec3::from(obj.positions[c[0] as usize])));
            for t in triangulate(&points) {
                mesh.indices.extend(t.map(|k| local[k]));
            }
        }
        models.push(tobj::Model::new(mesh, model.name.clone()));
    }
    models
}

/// Concatenates the models, grouped by material in order of first use, into one mesh.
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
        return Err(ObjError::NoTriangles { lines: 0, points: 0 });
    }
    generate_tangents(&mut vertices, &indices);
    let mut mesh = MeshData::new(name, vertices, indices);
    mesh.submeshes = submeshes;
    Ok(mesh)
}

/// Appends one model's mesh, flipping V and generating normals when it has none.
fn append(vertices: &mut Vec<Vertex>, indices: &mut Vec<u32>, m: &tobj::Mesh) -> Result<(), ObjError> {
    let count = m.positions.len() / 3;
    let base = vertices.len();
    if base + count > u32::MAX as usize {
        return Err(ObjError::TooLarge);
    }
    let has_normals = m.normals.len() == count * 3 && m.normals.iter().all(|v| v.is_finite());
    let has_uvs = m.texcoords.len() == count * 2 && m.texcoords.iter().all(|v| v.is_finite());
    for i in 0..count {
        // Finite: the parser refuses a position that is not.
        let position = [m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]];
        let normal =
            if has_normals { [m.normals[3 * i], m.normals[3 * i + 1], m.normals[3 * i + 2]] } else { [0.0; 3] };
        let uv = if has_uvs { [m.texcoords[2 * i], 1.0 - m.texcoords[2 * i + 1]] } else { [0.0; 2] };
        vertices.push(Vertex { position, normal, uv, ..Vertex::default() });
    }
    // Triangles pointing past the model's vertices are dropped rather than trusted.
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
