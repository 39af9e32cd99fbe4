//! The Scene section: the object tree, the selected object's transform (edited live), its
//! material's factors (albedo, roughness, metallic, emissive: edited live, the renderer
//! rewrites that material's uniforms) and its light (colour and intensity, edited live).
//!
//! Clicking the image selects the nearest object whose world AABB the pixel's ray enters: the
//! renderer has no object-id target, so picking is a CPU ray against the culler's boxes, which
//! can pick a box's empty corner over the object behind it.

use crate::assets::{Aabb, Assets, MaterialHandle};
use crate::scene::{NodeId, ObjectKind, Scene};
use glam::{EulerRot, Mat4, Quat, Vec3, Vec4};

#[derive(Default)]
pub struct SceneSelection {
    pub selected: Option<NodeId>,
    /// Nodes whose transform or light the panel changed, for Save.
    pub edited: Vec<NodeId>,
    /// Materials the panel changed, for Save.
    pub edited_materials: Vec<MaterialHandle>,
    /// Materials changed this frame, for the renderer (the session drains it).
    pub changed_materials: Vec<MaterialHandle>,
}

/// The mesh object whose world AABB the ray through `pixel` (top-left origin) enters first.
pub fn pick(
    scene: &Scene,
    assets: &Assets,
    inverse_view_proj: Mat4,
    pixel: (f32, f32),
    extent: (u32, u32),
) -> Option<NodeId> {
    let x = pixel.0 / extent.0.max(1) as f32 * 2.0 - 1.0;
    let y = 1.0 - pixel.1 / extent.1.max(1) as f32 * 2.0;
    let at = |depth: f32| {
        let p = inverse_view_proj * Vec4::new(x, y, depth, 1.0);
        p.truncate() / p.w
    };
    // Reverse-Z: depth 1 is the near plane.
    let (origin, through) = (at(1.0), at(0.5));
    let direction = (through - origin).normalize_or_zero();
    scene
        .objects()
        .filter_map(|o| match &o.kind {
            ObjectKind::Mesh(m) => {
                let world = assets.mesh(m.mesh).aabb.transformed(&scene.world_matrix(o.node));
                ray_box(origin, direction, &world).map(|t| (t, o.node))
            }
            _ => None,
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, node)| node)
}

/// Where the ray enters `b` (0 when it starts inside), by the slab method; `None` if it misses.
fn ray_box(origin: Vec3, direction: Vec3, b: &Aabb) -> Option<f32> {
    let inv = direction.recip();
    let (t0, t1) = ((b.min - origin) * inv, (b.max - origin) * inv);
    let near = t0.min(t1).max_element().max(0.0);
    let far = t0.max(t1).min_element();
    (near <= far && far.is_finite()).then_some(near)
}

impl SceneSelection {
    pub fn ui(&mut self, ui: &mut egui::Ui, scene: &mut Scene, assets: &mut Assets) {
        let roots = scene.hierarchy().roots().to_vec();
        egui::ScrollArea::vertical().id_salt("object tree").max_height(140.0).show(ui, |ui| {
            for root in roots {
                self.tree(ui, scene, root);
            }
        });
        let Some(node) = self.selected else {
            ui.label("nothing selected (click an object in the image or the tree)");
            return;
        };
        ui.separator();
        let object = scene.object(node);
        ui.label(format!("{} ({})", object.name, object.kind_name()));
        let mut local = *scene.hierarchy().local(node);
        let (y, x, z) = local.rotation.to_euler(EulerRot::YXZ);
        let mut euler = Vec3::new(x, y, z).map(f32::to_degrees);
        let mut changed = false;
        ui.horizontal(|ui| {
            ui.label("position");
            for v in [&mut local.position.x, &mut local.position.y, &mut local.position.z] {
                changed |= ui.add(egui::DragValue::new(v).speed(0.05)).changed();
            }
        });
        ui.horizontal(|ui| {
            ui.label("rotation");
            for v in [&mut euler.x, &mut euler.y, &mut euler.z] {
                changed |= ui.add(egui::DragValue::new(v).speed(1.0).suffix("°")).changed();
            }
        });
        ui.horizontal(|ui| {
            ui.label("scale");
            for v in [&mut local.scale.x, &mut local.scale.y, &mut local.scale.z] {
                changed |= ui.add(egui::DragValue::new(v).speed(0.02).range(0.001..=1000.0)).changed();
            }
        });
        if changed {
            self.mark_edited(node);
            let r = euler.map(f32::to_radians);
            local.rotation = Quat::from_euler(EulerRot::YXZ, r.y, r.x, r.z);
            if let Err(e) = scene.hierarchy_mut().set_local(node, local) {
                ui.colored_label(egui::Color32::RED, e.to_string());
            }
        }
        match &mut scene.object_mut(node).kind {
            ObjectKind::Mesh(m) => match m.material {
                Some(h) => {
                    if material_ui(ui, assets, h) {
                        self.changed_materials.push(h);
                        if !self.edited_materials.contains(&h) {
                            self.edited_materials.push(h);
                        }
                    }
                }
                None => {
                    ui.label("material: the mesh's own");
                }
            },
            ObjectKind::Light(light) => {
                let before = (light.color, light.intensity, light.shadows);
                let mut rgb = light.color.to_array();
                ui.horizontal(|ui| {
                    ui.label("colour");
                    ui.color_edit_button_rgb(&mut rgb);
                });
                light.color = Vec3::from_array(rgb);
                ui.add(egui::Slider::new(&mut light.intensity, 0.0..=100.0).text("intensity").logarithmic(true));
                ui.checkbox(&mut light.shadows, "casts shadows");
                if before != (light.color, light.intensity, light.shadows) && !self.edited.contains(&node) {
                    self.edited.push(node);
                }
            }
            ObjectKind::Camera(_) | ObjectKind::Empty => {}
        }
    }

    /// Whether the panel should rewrite a material (the session takes the changes).
    pub fn take_changed_materials(&mut self) -> Vec<MaterialHandle> {
        std::mem::take(&mut self.changed_materials)
    }

    fn mark_edited(&mut self, node: NodeId) {
        if !self.edited.contains(&node) {
            self.edited.push(node);
        }
    }

    fn tree(&mut self, ui: &mut egui::Ui, scene: &Scene, node: NodeId) {
        let object = scene.object(node);
        let children = scene.hierarchy().children(node);
        let label = format!("{} ({})", object.name, object.kind_name());
        let selected = self.selected == Some(node);
        if children.is_empty() {
            if ui.selectable_label(selected, label).clicked() {
                self.selected = Some(node);
            }
        } else {
            let id = ui.make_persistent_id(("node", node.index()));
            egui::collapsing_header::CollapsingState::load_with_default_open(ui.ctx(), id, true)
                .show_header(ui, |ui| {
                    if ui.selectable_label(selected, label).clicked() {
                        self.selected = Some(node);
                    }
                })
                .body(|ui| {
                    for &child in children {
                        self.tree(ui, scene, child);
                    }
                });
        }
    }
}

/// Material `h`'s factors as widgets; true when one changed.
fn material_ui(ui: &mut egui::Ui, assets: &mut Assets, h: MaterialHandle) -> bool {
    let m = assets.material_mut(h);
    let before = (m.albedo, m.roughness, m.metallic, m.emissive);
    ui.label(format!("material {}", m.name));
    let mut rgb = m.albedo.truncate().to_array();
    ui.horizontal(|ui| {
        ui.label("base colour");
        ui.color_edit_button_rgb(&mut rgb);
    });
    m.albedo = Vec3::from_array(rgb).extend(m.albedo.w);
    ui.add(egui::Slider::new(&mut m.roughness, 0.0..=1.0).text("roughness"));
    ui.add(egui::Slider::new(&mut m.metallic, 0.0..=1.0).text("metallic"));
    ui.horizontal(|ui| {
        ui.label("emissive");
        for v in [&mut m.emissive.x, &mut m.emissive.y, &mut m.emissive.z] {
            ui.add(egui::DragValue::new(v).speed(0.02).range(0.0..=100.0));
        }
    });
    before != (m.albedo, m.roughness, m.metallic, m.emissive)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ray_enters_the_nearer_box_and_misses_one_beside_it() {
        let b = Aabb { min: Vec3::splat(-1.0), max: Vec3::splat(1.0) };
        assert_eq!(ray_box(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z, &b), Some(4.0));
        assert_eq!(ray_box(Vec3::new(3.0, 0.0, 5.0), -Vec3::Z, &b), None);
        assert_eq!(ray_box(Vec3::ZERO, Vec3::X, &b), Some(0.0), "inside: enters at once");
        assert_eq!(ray_box(Vec3::new(0.0, 0.0, 5.0), Vec3::Z, &b), None, "behind the ray");
    }
}
