//! What moves a mesh's vertices besides its node: skin influences (JOINTS_n / WEIGHTS_n) and
//! morph targets (POSITION / NORMAL / TANGENT deltas), read per primitive and kept per vertex of
//! the built mesh, so the renderer's deform pass and the CPU reference index them alike.

use super::accessor::{read_floats, Floats};
use super::error::{At, GltfError};
use gltf::mesh::Semantic;

/// Joint influences per vertex piazza reads: JOINTS_0/WEIGHTS_0 and JOINTS_1/WEIGHTS_1.
pub const MAX_INFLUENCES: usize = 8;

/// A vertex's joints (indices into its node's skin's `joints`) and weights, normalised to sum 1;
/// a vertex of a primitive without skin attributes has all-zero weights (left in bind pose).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Influences {
    pub joints: [u16; MAX_INFLUENCES],
    pub weights: [f32; MAX_INFLUENCES],
}

/// One morph target's deltas per vertex (zero where the target gives none).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MorphTarget {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub tangents: Vec<[f32; 3]>,
}

/// A mesh's deform data, per vertex of its built `MeshData`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshDeform {
    /// `None`: no primitive has skin attributes.
    pub influences: Option<Vec<Influences>>,
    pub targets: Vec<MorphTarget>,
    /// The mesh's `weights` (zeros where it gives none), one per target.
    pub default_weights: Vec<f32>,
    /// The largest joint index any vertex uses (checked against the skin at load).
    pub max_joint: Option<u16>,
}

impl MeshDeform {
    pub fn is_skinned(&self) -> bool {
        self.influences.is_some()
    }
}

/// One primitive's deform data, per vertex of the primitive (before any welding).
#[derive(Default)]
pub struct PrimitiveDeform {
    pub influences: Option<Vec<Influences>>,
    pub targets: Vec<MorphTarget>,
}

fn finite(at: At, path: &str, f: &Floats) -> Result<(), GltfError> {
    match f.data.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(at
            .err(path, format!("element {} is not a finite number", i / f.components.max(1)))
            .with_code("ACCESSOR_INVALID_FLOAT")),
        None => Ok(()),
    }
}

/// Reads `prim`'s skin attributes and morph targets (`count` vertices; `path` the primitive's
/// JSON path). Joints must be unsigned byte or short (the spec's types); weights are normalised
/// to sum 1, and a vertex whose weights sum to zero is an error, as the validator has it.
pub fn primitive(
    at: At,
    prim: &gltf::Primitive,
    path: &str,
    count: usize,
    buffers: &[Vec<u8>],
) -> Result<PrimitiveDeform, GltfError> {
    let mut out = PrimitiveDeform::default();
    // Skin attributes without data (no view: zeros, or a placeholder buffer) are left
    // unchecked by the validator; piazza draws such a primitive unskinned.
    let readable = |s: Semantic| prim.get(&s).is_some_and(|a| super::animation::has_data(&a, buffers));
    let has_joints = readable(Semantic::Joints(0)) && readable(Semantic::Weights(0));
    if has_joints {
        let mut influences = vec![Influences::default(); count];
        for set in 0..2u32 {
            let (Some(j), Some(w)) = (prim.get(&Semantic::Joints(set)), prim.get(&Semantic::Weights(set))) else {
                break;
            };
            let jpath = format!("{path}.attributes.JOINTS_{set}");
            let wpath = format!("{path}.attributes.WEIGHTS_{set}");
            if !matches!(j.data_type(), gltf::accessor::DataType::U8 | gltf::accessor::DataType::U16) || j.normalized()
            {
                return Err(at
                    .err(jpath, "expected unsigned byte or short joint indices")
                    .with_code("MESH_PRIMITIVE_ACCESSOR_INVALID_FORMAT"));
            }
            let joints = read_floats(at, &jpath, &j, buffers)?;
            let weights = read_floats(at, &wpath, &w, buffers)?;
            finite(at, &wpath, &weights)?;
            for (f, p) in [(&joints, &jpath), (&weights, &wpath)] {
                if f.components != 4 {
                    return Err(at
                        .err(p.as_str(), "expected VEC4")
                        .with_code("MESH_PRIMITIVE_ACCESSOR_INVALID_FORMAT"));
                }
                if f.count() != count {
                    return Err(at.err(p.as_str(), format!("has {} elements, POSITION has {count}", f.count())));
                }
            }
            for (i, v) in influences.iter_mut().enumerate() {
                let (jv, wv): ([f32; 4], [f32; 4]) = (joints.get(i), weights.get(i));
                for c in 0..4 {
                    v.joints[set as usize * 4 + c] = jv[c] as u16;
                    v.weights[set as usize * 4 + c] = wv[c].max(0.0);
                }
            }
        }
        for (i, v) in influences.iter_mut().enumerate() {
            let sum: f32 = v.weights.iter().sum();
            if sum <= 0.0 || !sum.is_finite() {
                return Err(at
                    .err(format!("{path}.attributes.WEIGHTS_0"), format!("vertex {i}'s joint weights sum to zero"))
                    .with_code("ACCESSOR_JOINTS_WEIGHTS_NON_NORMALIZED"));
            }
            v.weights.iter_mut().for_each(|w| *w /= sum);
            // A joint of weight zero is never read, so its index cannot fault (the validator
            // allows any index there); point it at joint 0.
            for k in 0..MAX_INFLUENCES {
                if v.weights[k] == 0.0 {
                    v.joints[k] = 0;
                }
            }
        }
        out.influences = Some(influences);
    }
    for (t, target) in prim.morph_targets().enumerate() {
        let mut m = MorphTarget {
            positions: vec![[0.0; 3]; count],
            normals: vec![[0.0; 3]; count],
            tangents: vec![[0.0; 3]; count],
        };
        let attributes =
            [("POSITION", target.positions()), ("NORMAL", target.normals()), ("TANGENT", target.tangents())];
        for (k, (name, accessor)) in attributes.into_iter().enumerate() {
            let Some(accessor) = accessor else { continue };
            let here = format!("{path}.targets[{t}].{name}");
            let f = read_floats(at, &here, &accessor, buffers)?;
            finite(at, &here, &f)?;
            if f.components != 3 {
                return Err(at.err(here, "expected VEC3").with_code("MESH_PRIMITIVE_ACCESSOR_INVALID_FORMAT"));
            }
            if f.count() != count {
                return Err(at.err(here, format!("has {} elements, POSITION has {count}", f.count())));
            }
            let dst = match k {
                0 => &mut m.positions,
                1 => &mut m.normals,
                _ => &mut m.tangents,
            };
            for (i, d) in dst.iter_mut().enumerate() {
                *d = f.get(i);
            }
        }
        out.targets.push(m);
    }
    Ok(out)
}

/// Appends primitive deform data `p` for the built vertices whose primitive-local source
/// indices are `sources`, onto `mesh` (which holds the earlier primitives' `before` vertices).
pub fn append(mesh: &mut MeshDeform, p: &PrimitiveDeform, sources: &[u32], before: usize, targets: usize) {
    if p.influences.is_some() && mesh.influences.is_none() {
        mesh.influences = Some(vec![Influences::default(); before]);
    }
    if let Some(all) = mesh.influences.as_mut() {
        match &p.influences {
            Some(inf) => all.extend(sources.iter().map(|&s| inf[s as usize])),
            None => all.extend(std::iter::repeat_n(Influences::default(), sources.len())),
        }
    }
    while mesh.targets.len() < targets {
        mesh.targets.push(MorphTarget {
            positions: vec![[0.0; 3]; before],
            normals: vec![[0.0; 3]; before],
            tangents: vec![[0.0; 3]; before],
        });
    }
    for (t, dst) in mesh.targets.iter_mut().enumerate() {
        let src = p.targets.get(t);
        let pick = |v: Option<&Vec<[f32; 3]>>, s: u32| v.map_or([0.0; 3], |v| v[s as usize]);
        dst.positions.extend(sources.iter().map(|&s| pick(src.map(|m| &m.positions), s)));
        dst.normals.extend(sources.iter().map(|&s| pick(src.map(|m| &m.normals), s)));
        dst.tangents.extend(sources.iter().map(|&s| pick(src.map(|m| &m.tangents), s)));
    }
}
