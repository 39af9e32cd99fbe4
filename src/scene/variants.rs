//! KHR_materials_variants in a scene: each glTF object whose file has variants, which of them
//! its meshes draw with, and choosing one (the `variant` field of a scene file's glTF object,
//! `--variant`, the viewer's menu and its input scripts). A choice sets the `variant` of the
//! object's mesh objects; [`Scene::draws`] resolves each submesh's material through it, so a
//! switch re-points draws at materials already loaded, and nothing reloads.

use super::hierarchy::NodeId;
use super::object::{Object, ObjectKind};
use super::Scene;
use crate::assets::VariantSummary;
use std::path::PathBuf;

/// The name that picks each primitive's own material, where no variant is called that.
pub const DEFAULT_VARIANT: &str = "default";

/// One glTF object of the scene whose file has variants.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelVariants {
    /// The glTF object's name (`shoe`; its nodes are `shoe/...`).
    pub object: String,
    /// The glTF file.
    pub file: PathBuf,
    /// The file's variants, by index, with what each changes.
    pub variants: Vec<VariantSummary>,
    /// The mesh objects made from the file's nodes.
    pub(crate) meshes: Vec<NodeId>,
    /// The variant drawn (`None`: each primitive's own material).
    pub active: Option<usize>,
}

impl ModelVariants {
    /// The variant called `name`: `Ok(None)` for [`DEFAULT_VARIANT`] when no variant has that
    /// name, an error listing the variants for a name the file lacks.
    pub fn parse(&self, name: &str) -> Result<Option<usize>, String> {
        match self.variants.iter().position(|v| v.name == name) {
            Some(i) => Ok(Some(i)),
            None if name == DEFAULT_VARIANT => Ok(None),
            None => Err(format!(
                "{} has no variant \"{name}\" (its variants: {}; or {DEFAULT_VARIANT})",
                self.file.display(),
                self.names().join(", ")
            )),
        }
    }

    /// Makes `variant` the active one and points the model's mesh objects (in `objects`, the
    /// scene's, indexed by node) at it.
    pub(crate) fn apply(&mut self, objects: &mut [Object], variant: Option<usize>) {
        self.active = variant;
        for &node in &self.meshes {
            if let Some(ObjectKind::Mesh(mesh)) = objects.get_mut(node.index()).map(|o| &mut o.kind) {
                mesh.variant = variant;
            }
        }
    }

    pub fn names(&self) -> Vec<&str> {
        self.variants.iter().map(|v| v.name.as_str()).collect()
    }

    /// How the viewer and `check` name the active choice.
    pub fn active_name(&self) -> &str {
        self.active.and_then(|i| self.variants.get(i)).map_or(DEFAULT_VARIANT, |v| v.name.as_str())
    }
}

impl Scene {
    /// The glTF objects that have variants, in file order.
    pub fn variant_models(&self) -> &[ModelVariants] {
        &self.variant_models
    }

    /// Counts every variant change, so a viewer that keeps the renderer's object list between
    /// frames knows when the materials of its draws changed.
    pub fn variant_revision(&self) -> u64 {
        self.variant_revision
    }

    /// Draws every glTF object that has a variant called `name` with it (`--variant`, the
    /// input script's `variant NAME`); [`DEFAULT_VARIANT`] draws every one with its own
    /// materials. A name no glTF in the scene has is an error listing theirs.
    pub fn choose_variant(&mut self, name: &str) -> Result<(), String> {
        if self.variant_models.is_empty() {
            return Err(format!("{}: no glTF in it has KHR_materials_variants variants", self.file.display()));
        }
        let mut chosen = Vec::new();
        let mut errors = Vec::new();
        for (i, m) in self.variant_models.iter().enumerate() {
            match m.parse(name) {
                Ok(v) => chosen.push((i, v)),
                Err(e) => errors.push(e),
            }
        }
        if chosen.is_empty() {
            return Err(errors.join("; "));
        }
        for (i, v) in chosen {
            self.set_variant(i, v);
        }
        Ok(())
    }

    /// Draws glTF object `model` (an index into [`Scene::variant_models`]) with `variant`
    /// (`None`: its own materials; an index past its variants is ignored).
    pub fn set_variant(&mut self, model: usize, variant: Option<usize>) {
        let Some(m) = self.variant_models.get_mut(model) else { return };
        if variant.is_some_and(|v| v >= m.variants.len()) || m.active == variant {
            return;
        }
        m.apply(&mut self.objects, variant);
        self.variant_revision += 1;
    }

    /// Chooses, in each glTF object that has variants, what the same object of `before` (an
    /// earlier load of the scene) had chosen, by name, where it still has it.
    pub fn keep_variants_of(&mut self, before: &Scene) {
        for old in &before.variant_models {
            let same = self.variant_models.iter().position(|m| m.object == old.object);
            if let Some(i) = same {
                if let Ok(v) = self.variant_models[i].parse(old.active_name()) {
                    self.set_variant(i, v);
                }
            }
        }
    }
}
