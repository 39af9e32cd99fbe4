//! The panel's layout: one side panel at the right with a section per tool.

use super::params::Settings;
use super::{WorkbenchState, PANEL_WIDTH};
use crate::app::toggles::{Toggles, EFFECT_NAMES};
use crate::assets::Assets;
use crate::scene::Scene;
use std::time::Instant;

/// What a panel frame reads (and, for the scene, edits).
pub struct PanelInputs<'a> {
    pub scene: &'a mut Scene,
    pub assets: &'a mut Assets,
    /// The number keys' pass switches, also ticked here.
    pub toggles: &'a mut Toggles,
    /// This frame's parameters as the scene file made them (before the panel's edits).
    pub settings: Settings,
    pub now: Instant,
    /// The last frame's graph (kept while the panel shows), and its size and cost.
    pub graph: Option<&'a crate::render::graph::GraphView>,
    pub graph_stats: crate::render::passes::GraphStats,
    /// The render scale the last finished frame used (1: the output size).
    pub render_scale: f32,
    /// The viewer's dynamic resolution, when on: its target frame rate is edited here.
    pub dynamic_resolution: Option<&'a mut crate::app::dynamic_resolution::DynamicResolution>,
}

/// Lays out the whole panel.
pub fn layout(ctx: &egui::Context, state: &mut WorkbenchState, inputs: &mut PanelInputs) {
    egui::SidePanel::right("workbench").exact_width(PANEL_WIDTH).resizable(false).show(ctx, |ui| {
        // Narrow sliders so each one's value and name fit beside it.
        ui.spacing_mut().slider_width = 80.0;
        egui::ScrollArea::vertical().show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.heading("piazza workbench");
                let save = ui.button("Save").on_hover_text("the edits to a new file beside the scene's");
                if save.clicked() {
                    let edits = super::save::Edits {
                        settings: state.params.edited.as_ref(),
                        nodes: &state.selection.edited,
                        materials: &state.selection.edited_materials,
                    };
                    state.saved = Some(match super::save::save_edits(inputs.scene, inputs.assets, &edits) {
                        Ok(path) => {
                            state.just_saved = Some(path.clone());
                            println!("saved: {}", path.display());
                            format!("saved {} (without the original's comments)", path.display())
                        }
                        Err(e) => {
                            eprintln!("save failed: {e:#}");
                            format!("save failed: {e:#}")
                        }
                    });
                }
            });
            if let Some(saved) = &state.saved {
                ui.small(saved.as_str());
            }
            egui::CollapsingHeader::new("A/B").default_open(true).show(ui, |ui| state.split.ui(ui));
            egui::CollapsingHeader::new("Parameters").default_open(true).show(ui, |ui| {
                state.params.ui(ui, &inputs.settings, state.focus_first);
            });
            egui::CollapsingHeader::new("Passes").default_open(true).show(ui, |ui| {
                switches(ui, inputs.toggles);
                resolution(ui, inputs.render_scale, inputs.dynamic_resolution.as_deref_mut());
                state.history.ui(ui, inputs.now, state.cpu_ms);
            });
            egui::CollapsingHeader::new("Frame graph").default_open(false).show(ui, |ui| {
                super::graph_view::ui(ui, inputs.graph, &inputs.graph_stats);
            });
            egui::CollapsingHeader::new("Probe").default_open(true).show(ui, |ui| state.probe.ui(ui));
            if !inputs.scene.animators().is_empty() {
                egui::CollapsingHeader::new("Animation").default_open(true).show(ui, |ui| {
                    super::animation_view::ui(ui, inputs.scene);
                });
            }
            if !inputs.scene.variant_models().is_empty() {
                egui::CollapsingHeader::new("Variants").default_open(true).show(ui, |ui| {
                    super::variants_view::ui(ui, inputs.scene);
                });
            }
            egui::CollapsingHeader::new("Scene").default_open(true).show(ui, |ui| {
                state.selection.ui(ui, inputs.scene, inputs.assets);
            });
            ui.small("F1 hides; Tab moves the focus, arrows change it, Esc hands the keys back");
            scroll_to_newly_focused(ui);
        });
    });
    state.split.handle(ctx);
    state.probe.marker(ctx);
}

/// egui 0.30 moves the keyboard focus (Tab, Shift+Tab) to widgets scrolled out of sight without
/// scrolling to them; keyboard-only use must see what it edits, so the panel's scroll area
/// brings the widget that just took the focus into view (called last inside it, when every
/// widget of this pass has its rect).
fn scroll_to_newly_focused(ui: &egui::Ui) {
    let Some(id) = ui.memory(|m| m.focused()) else { return };
    if let Some(response) = ui.ctx().read_response(id).filter(|r| r.gained_focus()) {
        response.scroll_to_me(None);
    }
}

/// The render scale, and dynamic resolution's target frame rate when it is on.
fn resolution(
    ui: &mut egui::Ui,
    render_scale: f32,
    control: Option<&mut crate::app::dynamic_resolution::DynamicResolution>,
) {
    ui.label(format!("render scale {render_scale:.2} per axis ({:.0}% of the pixels)", render_scale.powi(2) * 100.0));
    let Some(control) = control else {
        ui.small("dynamic resolution off (--target-fps N turns it on, with TAA)");
        return;
    };
    let mut fps = 1e3 / control.budget_ms();
    let slider = ui.add(egui::Slider::new(&mut fps, 5.0..=120.0).text("target fps").integer());
    if slider.changed() {
        control.set_target_fps(fps);
    }
    if control.refining() {
        ui.small("still view: climbing back to full resolution");
    }
}

/// The passes' on/off switches (the same flags as the number keys).
fn switches(ui: &mut egui::Ui, t: &mut Toggles) {
    ui.horizontal_wrapped(|ui| {
        ui.checkbox(&mut t.ssao, "SSAO");
        ui.checkbox(&mut t.shadows, "shadows");
        ui.checkbox(&mut t.fog, "fog");
        ui.checkbox(&mut t.culling, "culling");
        ui.checkbox(&mut t.post, "post");
        for (on, name) in t.effects.iter_mut().zip(EFFECT_NAMES) {
            ui.checkbox(on, name);
        }
        ui.checkbox(&mut t.wireframe, "wireframe");
        ui.checkbox(&mut t.bounds, "bounds");
    });
}
