//! The panel's Variants section: per glTF object whose file has KHR_materials_variants, a menu
//! of its variants (and `default`, each primitive's own material). Picking one re-points the
//! object's draws at that variant's materials, which were loaded with the file, so the switch
//! shows on the next frame with nothing reloaded (the session sees the scene's variant revision
//! change and has the renderer compare its objects again).

use crate::scene::{Scene, DEFAULT_VARIANT};

/// Lays out the section; switches `scene`'s variants as they are picked.
pub fn ui(ui: &mut egui::Ui, scene: &mut Scene) {
    let mut picked = None;
    for (i, m) in scene.variant_models().iter().enumerate() {
        ui.push_id(i, |ui| {
            let label = format!("{} variant", m.object);
            egui::ComboBox::from_label(label).selected_text(m.active_name()).show_ui(ui, |ui| {
                let choices = std::iter::once((None, DEFAULT_VARIANT))
                    .chain(m.variants.iter().enumerate().map(|(v, summary)| (Some(v), summary.name.as_str())));
                for (v, name) in choices {
                    if ui.selectable_label(m.active == v, name).clicked() && m.active != v {
                        picked = Some((i, v));
                    }
                }
            });
        });
    }
    if let Some((model, variant)) = picked {
        scene.set_variant(model, variant);
        let m = &scene.variant_models()[model];
        println!("variant: {}: {}", m.object, m.active_name());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::workbench::test_ui::{click, frame, gltf_scene};

    #[test]
    fn the_menu_lists_the_variants_and_picking_one_switches_the_shoe() {
        let mut scene = gltf_scene("shoe", "gltf-ext/models/MaterialsVariantsShoe/glTF/MaterialsVariantsShoe.gltf");
        let ctx = egui::Context::default();
        let drawn = frame(&ctx, &mut scene, ui);
        for label in ["shoe variant", DEFAULT_VARIANT] {
            assert!(drawn.iter().any(|(t, _)| t == label), "{label:?} missing from {drawn:?}");
        }
        click(&ctx, &mut scene, ui, DEFAULT_VARIANT);
        let menu = frame(&ctx, &mut scene, ui);
        for label in ["midnight", "beach", "street"] {
            assert!(menu.iter().any(|(t, _)| t == label), "the open menu lacks {label:?}: {menu:?}");
        }
        let before = scene.variant_revision();
        click(&ctx, &mut scene, ui, "beach");
        assert_eq!(scene.variant_models()[0].active_name(), "beach");
        assert!(scene.variant_revision() > before);
        let shown = frame(&ctx, &mut scene, ui);
        assert!(shown.iter().any(|(t, _)| t == "beach"), "the menu shows the pick: {shown:?}");
    }
}
