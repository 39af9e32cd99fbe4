//! KHR_materials_variants in the manager: per glTF mesh, the material each submesh takes under
//! each variant of its file. Every material of a glTF is made when the file loads (used by a
//! primitive or not), so every variant's materials are already handles, and on the GPU once the
//! scene is uploaded: choosing a variant re-points draws at them, and nothing reloads.

use super::gltf::GltfModel;
use super::manager::{Assets, MaterialHandle, MeshHandle};

/// One mesh's materials under its file's variants.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct MeshVariants {
    /// Per variant, per submesh: the material it takes (`None`: its own).
    by_variant: Vec<Vec<Option<MaterialHandle>>>,
}

impl MeshVariants {
    /// Mesh `mesh` of `model` as a table, its glTF material indices made handles by
    /// `handle`; `None` when no primitive of it is mapped by any variant.
    pub fn of_mesh(
        model: &GltfModel,
        mesh: usize,
        handle: impl Fn(usize) -> Option<MaterialHandle>,
    ) -> Option<MeshVariants> {
        let m = model.meshes.get(mesh)?;
        let mapped = |p: usize| model.variants.primitive(mesh, p);
        if m.primitives.iter().all(|&p| mapped(p).mappings.is_empty()) {
            return None;
        }
        let by_variant = (0..model.variants.names.len())
            .map(|v| m.primitives.iter().map(|&p| mapped(p).material(v).and_then(&handle)).collect())
            .collect();
        Some(MeshVariants { by_variant })
    }

    /// Submesh `submesh`'s material under `variant`, if the variant maps it.
    pub fn material(&self, variant: usize, submesh: usize) -> Option<MaterialHandle> {
        self.by_variant.get(variant)?.get(submesh).copied().flatten()
    }
}

/// What one variant of a glTF changes, for summaries (`piazza check`) and the viewer's menu.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VariantSummary {
    pub name: String,
    /// Drawn primitives (submeshes) its mappings list.
    pub mapped: usize,
    /// Of those, the ones it gives a material other than their own.
    pub changed: usize,
}

impl VariantSummary {
    /// Every variant of `model`, counted over the primitives it draws.
    pub fn of_model(model: &GltfModel) -> Vec<VariantSummary> {
        let names = &model.variants.names;
        let mut out: Vec<VariantSummary> =
            names.iter().map(|name| VariantSummary { name: name.clone(), mapped: 0, changed: 0 }).collect();
        for (i, m) in model.meshes.iter().enumerate() {
            for (&p, &own) in m.primitives.iter().zip(&m.materials) {
                for (v, summary) in out.iter_mut().enumerate() {
                    if let Some(material) = model.variants.primitive(i, p).material(v) {
                        summary.mapped += 1;
                        summary.changed += usize::from(Some(material) != own);
                    }
                }
            }
        }
        out
    }
}

impl Assets {
    /// Submesh `submesh` of `mesh`'s own material under `variant` of its glTF (`None`: no
    /// variant): the variant's mapping where it has one, else the submesh's own (see
    /// [`Assets::submesh_material`]).
    pub fn submesh_material_in(
        &self,
        mesh: MeshHandle,
        submesh: usize,
        variant: Option<usize>,
    ) -> Option<MaterialHandle> {
        let mapped = variant.and_then(|v| self.mesh_variants.get(&mesh.index())?.material(v, submesh));
        mapped.or_else(|| self.submesh_material(mesh, submesh))
    }

    /// Mesh `mesh`'s materials under its file's variants (a glTF mesh that has mappings).
    pub(super) fn set_mesh_variants(&mut self, mesh: MeshHandle, variants: MeshVariants) {
        self.mesh_variants.insert(mesh.index(), variants);
    }

    /// Mesh `source`'s variant table for its copy `copy` too (a deformed copy draws the same
    /// materials).
    pub(super) fn copy_mesh_variants(&mut self, source: MeshHandle, copy: MeshHandle) {
        if let Some(v) = self.mesh_variants.get(&source.index()).cloned() {
            self.mesh_variants.insert(copy.index(), v);
        }
    }
}
