//! glTF meshes into [`MeshData`]: one submesh per triangle primitive (strips and fans turned
//! into lists, points and lines skipped with a counted warning), attributes converted from
//! whatever component type they are stored in, flat normals and MikkTSpace tangents where the
//! file has none.

use super::accessor::{read_floats, read_indices, Floats};
use super::deform::{self, MeshDeform};
use super::error::{At, GltfError};
use super::geometry::{deindex, flat_normals, mikktspace_tangents, weld, weld_sources};
use crate::assets::{Aabb, MeshData, Submesh, Vertex};
use glam::Vec3;
use gltf::mesh::{Mode, Semantic};

/// A mesh and, per submesh, the glTF material index its primitive names (`None`: the default).
#[derive(Clone, Debug)]
pub struct GltfMesh {
    pub data: MeshData,
    pub materials: Vec<Option<usize>>,
    /// Per submesh, the index of the primitive it was made from (skipped primitives leave gaps).
    pub primitives: Vec<usize>,
    /// Point and line primitives left out.
    pub skipped_primitives: usize,
    /// Skin influences and morph targets, per vertex of `data` (`None`: the mesh has neither).
    pub deform: Option<MeshDeform>,
}

/// Triangle-list indices from `mode`'s topology (spec 3.7.2.1's strip and fan orderings), or
/// `None` for points and lines.
pub fn triangle_list(mode: Mode, indices: &[u32]) -> Option<Vec<u32>> {
    let n = indices.len();
    match mode {
        Mode::Triangles => Some(indices[..n - n % 3].to_vec()),
        Mode::TriangleStrip => Some(
            (0..n.saturating_sub(2))
                .flat_map(|i| {
                    if i % 2 == 0 {
                        [indices[i], indices[i + 1], indices[i + 2]]
                    } else {
                        [indices[i + 1], indices[i], indices[i + 2]]
                    }
                })
                .collect(),
        ),
        Mode::TriangleFan => {
            Some((1..n.saturating_sub(1)).flat_map(|i| [indices[i], indices[i + 1], indices[0]]).collect())
        }
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip => None,
    }
}

fn finite(at: At, path: &str, f: &Floats) -> Result<(), GltfError> {
    match f.data.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(at.err(path, format!("element {} is not a finite number", i / f.components.max(1)))),
        None => Ok(()),
    }
}

/// The buffer with no data (no uri in a .gltf, or a GLB's placeholder beyond the first) that
/// one of the primitive's accessors reads, if any: the file is valid (an extension may provide
/// the data), but piazza has nothing to read.
fn placeholder_buffer(prim: &gltf::Primitive, buffers: &[Vec<u8>]) -> Option<usize> {
    let accessors = prim.attributes().map(|(_, a)| a).chain(prim.indices());
    accessors.filter_map(|a| a.view()).find_map(|v| {
        let b = v.buffer();
        let empty = buffers.get(b.index()).is_some_and(Vec::is_empty);
        (empty && v.length() > 0 && matches!(b.source(), gltf::buffer::Source::Bin)).then_some(b.index())
    })
}

/// Reads one primitive's attribute, checking its element count and that it is finite.
fn attribute(
    at: At,
    prim: &gltf::Primitive,
    path: &str,
    semantic: Semantic,
    count: usize,
    buffers: &[Vec<u8>],
) -> Result<Option<Floats>, GltfError> {
    let Some(accessor) = prim.get(&semantic) else { return Ok(None) };
    let name = semantic.to_string();
    let here = format!("{path}.attributes.{name}");
    let f = read_floats(at, &here, &accessor, buffers)?;
    if f.count() != count {
        return Err(at.err(here, format!("has {} elements, POSITION has {count}", f.count())));
    }
    finite(at, &here, &f)?;
    Ok(Some(f))
}

/// Builds the mesh; `normal_map_uv(mesh, primitive)` is `Some(uses TEXCOORD_1)` when a material the
/// primitive may be drawn with (its own, or a variant's) has a normal map, which is when missing
/// tangents are generated.
pub fn mesh(
    at: At,
    mesh: &gltf::Mesh,
    buffers: &[Vec<u8>],
    normal_map_uv: &dyn Fn(&gltf::Mesh, &gltf::Primitive) -> Option<bool>,
    warnings: &mut Vec<String>,
) -> Result<GltfMesh, GltfError> {
    let mut vertices: Vec<Vertex> = Vec::new();
    let mut indices: Vec<u32> = Vec::new();
    let mut submeshes = Vec::new();
    let mut materials = Vec::new();
    let mut primitives = Vec::new();
    let mut skipped = 0;
    let mut deform_data: Option<MeshDeform> = None;
    let targets = mesh.primitives().map(|p| p.morph_targets().len()).max().unwrap_or(0);
    for prim in mesh.primitives() {
        let path = format!("meshes[{}].primitives[{}]", mesh.index(), prim.index());
        let Some(pos_accessor) = prim.get(&Semantic::Positions) else {
            warnings.push(format!("{}: {path}: has no POSITION; skipped", at.0.display()));
            continue;
        };
        if let Some(b) = placeholder_buffer(&prim, buffers) {
            warnings.push(format!(
                "{}: {path}: reads buffers[{b}], which has no data (no uri, and not the GLB's BIN chunk); skipped",
                at.0.display()
            ));
            continue;
        }
        let pos_path = format!("{path}.attributes.POSITION");
        let positions = read_floats(at, &pos_path, &pos_accessor, buffers)?;
        if positions.components != 3 {
            return Err(at.err(pos_path, "expected VEC3"));
        }
        finite(at, &pos_path, &positions)?;
        let count = positions.count();
        let raw_indices = match prim.indices() {
            Some(a) => {
                let here = format!("{path}.indices");
                let ix = read_indices(at, &here, &a, buffers)?;
                if let Some(bad) = ix.iter().position(|&i| i as usize >= count) {
                    return Err(
                        at.err(here, format!("index {} (element {bad}) is past the vertex count {count}", ix[bad]))
                    );
                }
                ix
            }
            None => (0..count as u32).collect(),
        };
        let Some(list) = triangle_list(prim.mode(), &raw_indices) else {
            skipped += 1;
            continue;
        };
        if list.is_empty() {
            continue;
        }
        let normals = attribute(at, &prim, &path, Semantic::Normals, count, buffers)?;
        let tangents = attribute(at, &prim, &path, Semantic::Tangents, count, buffers)?;
        let uv0 = attribute(at, &prim, &path, Semantic::TexCoords(0), count, buffers)?;
        let uv1 = attribute(at, &prim, &path, Semantic::TexCoords(1), count, buffers)?;
        let mut colors = attribute(at, &prim, &path, Semantic::Colors(0), count, buffers)?;
        if let Some(c) = colors.as_mut() {
            if let Some(i) = c.data.iter().position(|v| !(0.0..=1.0).contains(v)) {
                warnings.push(at.warning(
                    &format!("{path}.attributes.COLOR_0"),
                    format_args!("element {} is outside 0..1; clamped", i / c.components.max(1)),
                    "ACCESSOR_NON_CLAMPED",
                ));
                c.data.iter_mut().for_each(|v| *v = v.clamp(0.0, 1.0));
            }
        }
        let mut local: Vec<Vertex> = (0..count)
            .map(|i| {
                let mut v = Vertex { position: positions.get(i), ..Vertex::default() };
                if let Some(n) = &normals {
                    v.normal = Vec3::from(n.get::<3>(i)).normalize_or(Vec3::Y).into();
                }
                if let Some(t) = &tangents {
                    v.tangent = t.get(i);
                    v.tangent[3] = if v.tangent[3] < 0.0 { -1.0 } else { 1.0 };
                }
                if let Some(uv) = &uv0 {
                    v.uv = uv.get(i);
                }
                if let Some(uv) = &uv1 {
                    v.uv1 = uv.get(i);
                }
                if let Some(c) = &colors {
                    let rgba: [f32; 4] = c.get(i);
                    v.color = [rgba[0], rgba[1], rgba[2], if c.components == 4 { rgba[3] } else { 1.0 }];
                }
                v
            })
            .collect();
        let material = prim.material().index();
        let tangent_uv =
            normal_map_uv(mesh, &prim).filter(|&uv1_set| if uv1_set { uv1.is_some() } else { uv0.is_some() });
        let prim_deform = deform::primitive(at, &prim, &path, count, buffers)?;
        let deformed = prim_deform.influences.is_some() || !prim_deform.targets.is_empty();
        if prim_deform.targets.len() != targets && targets > 0 {
            return Err(at
                .err(
                    format!("{path}.targets"),
                    format!("has {} morph targets where another primitive has {targets}", prim_deform.targets.len()),
                )
                .with_code("MESH_PRIMITIVES_UNEQUAL_TARGETS_COUNT"));
        }
        let mut sources: Vec<u32> = (0..count as u32).collect();
        let mut list = list;
        if normals.is_none() || (tangents.is_none() && tangent_uv.is_some()) {
            let mut corners = deindex(&local, &list);
            if normals.is_none() {
                flat_normals(&mut corners);
            }
            if let (None, Some(uv1_set)) = (&tangents, tangent_uv) {
                if !mikktspace_tangents(&mut corners, uv1_set) {
                    warnings
                        .push(format!("{}: {path}: MikkTSpace found no tangents; no normal mapping", at.0.display()));
                }
            }
            if deformed {
                (local, list, sources) = weld_sources(corners, &list);
            } else {
                (local, list) = weld(corners);
            }
        }
        if deformed || deform_data.is_some() {
            let d = deform_data.get_or_insert_with(MeshDeform::default);
            deform::append(d, &prim_deform, &sources, vertices.len(), targets);
        }
        let base = vertices.len() as u32;
        submeshes.push(Submesh {
            first_index: indices.len() as u32,
            index_count: list.len() as u32,
            material: Some(materials.len()),
        });
        materials.push(material);
        primitives.push(prim.index());
        indices.extend(list.iter().map(|i| i + base));
        vertices.extend(local);
    }
    if skipped > 0 {
        warnings.push(format!(
            "{}: meshes[{}]: {skipped} point or line primitive{} skipped (piazza draws triangles)",
            at.0.display(),
            mesh.index(),
            if skipped == 1 { "" } else { "s" }
        ));
    }
    let name = format!(
        "{}#{}",
        at.0.display(),
        mesh.name().map_or_else(|| format!("meshes[{}]", mesh.index()), str::to_string)
    );
    let aabb = Aabb::from_points(vertices.iter().map(|v| Vec3::from(v.position)));
    if let Some(d) = deform_data.as_mut() {
        pad_to(d, vertices.len());
        let weights = mesh.weights().unwrap_or(&[]);
        d.default_weights = (0..targets).map(|t| weights.get(t).copied().unwrap_or(0.0)).collect();
        d.max_joint = d.influences.as_ref().and_then(|inf| inf.iter().flat_map(|v| v.joints).max());
    }
    Ok(GltfMesh {
        data: MeshData { name, vertices, indices, submeshes, aabb },
        materials,
        primitives,
        skipped_primitives: skipped,
        deform: deform_data,
    })
}

/// Rows for vertices of primitives that came after the last deformed one (all zero).
fn pad_to(d: &mut MeshDeform, n: usize) {
    if let Some(inf) = d.influences.as_mut() {
        inf.resize(n, deform::Influences::default());
    }
    for t in &mut d.targets {
        t.positions.resize(n, [0.0; 3]);
        t.normals.resize(n, [0.0; 3]);
        t.tangents.resize(n, [0.0; 3]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_alternate_winding_and_fans_share_the_first_vertex() {
        assert_eq!(triangle_list(Mode::TriangleStrip, &[0, 1, 2, 3]).unwrap(), [0, 1, 2, 2, 1, 3]);
        assert_eq!(triangle_list(Mode::TriangleFan, &[0, 1, 2, 3]).unwrap(), [1, 2, 0, 2, 3, 0]);
        assert_eq!(triangle_list(Mode::Triangles, &[0, 1, 2, 3]).unwrap(), [0, 1, 2]);
        assert!(triangle_list(Mode::Lines, &[0, 1]).is_none());
    }
}
