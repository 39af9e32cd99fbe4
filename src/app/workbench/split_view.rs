//! The A/B section: a split line dragged across the image, each side with its own SSAO,
//! tonemap operator and culling freeze. The renderer draws the frame twice (`render::split`):
//! side B first, kept, then side A, presented with B's columns right of the line.

use super::params::{tonemap_name, TONEMAP_OPERATORS};
use crate::render::RenderScene;
use crate::scene::TonemapOperator;
use glam::Mat4;

/// One side's toggles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Side {
    pub ssao: bool,
    /// `None`: the scene's (or the panel's) operator.
    pub tonemap: Option<TonemapOperator>,
    /// Cull against the camera as it was when this was turned on (what `K` does).
    pub freeze_culling: bool,
}

pub struct AbSplit {
    pub on: bool,
    /// The line's column as a share of the window's width.
    pub position: f32,
    /// Left of the line.
    pub a: Side,
    /// Right of the line.
    pub b: Side,
    /// The camera culling froze at, while either side freezes it.
    frozen: Option<Mat4>,
}

impl Default for AbSplit {
    /// SSAO on the left, off on the right: the comparison the issue names first.
    fn default() -> Self {
        let side = Side { ssao: true, tonemap: None, freeze_culling: false };
        AbSplit { on: false, position: 0.5, a: side, b: Side { ssao: false, ..side }, frozen: None }
    }
}

impl AbSplit {
    /// Side A's frame (`frame` itself) and, with the split on, side B's and the split column.
    pub fn frames(&mut self, frame: &mut RenderScene, view_proj: Mat4, width: u32) -> Option<(RenderScene, u32)> {
        if !self.on {
            self.frozen = None;
            return None;
        }
        if !(self.a.freeze_culling || self.b.freeze_culling) {
            self.frozen = None;
        } else if self.frozen.is_none() {
            self.frozen = Some(view_proj);
        }
        let mut b = frame.clone();
        self.apply(&self.a, frame);
        self.apply(&self.b, &mut b);
        let x = (self.position.clamp(0.0, 1.0) * width as f32).round() as u32;
        Some((b, x))
    }

    fn apply(&self, side: &Side, frame: &mut RenderScene) {
        if !side.ssao {
            frame.ssao = None;
        }
        if let Some(op) = side.tonemap {
            frame.tonemap = op;
        }
        if side.freeze_culling {
            frame.debug.frozen_culling = self.frozen;
        }
    }

    pub fn ui(&mut self, ui: &mut egui::Ui) {
        ui.checkbox(&mut self.on, "A/B split (each frame drawn twice)");
        if !self.on {
            return;
        }
        ui.add(egui::Slider::new(&mut self.position, 0.0..=1.0).text("split"));
        for (name, side) in [("A (left)", &mut self.a), ("B (right)", &mut self.b)] {
            ui.horizontal(|ui| {
                ui.label(name);
                ui.checkbox(&mut side.ssao, "SSAO");
                ui.checkbox(&mut side.freeze_culling, "freeze culling");
            });
            egui::ComboBox::from_id_salt(name).selected_text(side.tonemap.map_or("scene's", tonemap_name)).show_ui(
                ui,
                |ui| {
                    ui.selectable_value(&mut side.tonemap, None, "scene's");
                    for (op, n) in TONEMAP_OPERATORS {
                        ui.selectable_value(&mut side.tonemap, Some(op), n);
                    }
                },
            );
        }
    }

    /// The line over the image, dragged with the pointer (on top of everything but the panel).
    pub fn handle(&mut self, ctx: &egui::Context) {
        if !self.on {
            return;
        }
        let screen = ctx.screen_rect();
        let x = self.position.clamp(0.0, 1.0) * screen.width();
        egui::Area::new(egui::Id::new("split handle"))
            .fixed_pos(egui::pos2(x - 4.0, 0.0))
            .order(egui::Order::Middle)
            .show(ctx, |ui| {
                let (rect, response) = ui.allocate_exact_size(egui::vec2(8.0, screen.height()), egui::Sense::drag());
                let colour = if response.dragged() || response.hovered() {
                    egui::Color32::WHITE
                } else {
                    egui::Color32::from_gray(200)
                };
                let line = [egui::pos2(rect.center().x, rect.top()), egui::pos2(rect.center().x, rect.bottom())];
                ui.painter().line_segment(line, egui::Stroke::new(1.5, colour));
                ui.painter().text(
                    egui::pos2(rect.center().x - 6.0, rect.top() + 4.0),
                    egui::Align2::RIGHT_TOP,
                    "A",
                    egui::FontId::proportional(12.0),
                    colour,
                );
                ui.painter().text(
                    egui::pos2(rect.center().x + 6.0, rect.top() + 4.0),
                    egui::Align2::LEFT_TOP,
                    "B",
                    egui::FontId::proportional(12.0),
                    colour,
                );
                if response.dragged() {
                    self.position = (self.position + response.drag_delta().x / screen.width()).clamp(0.0, 1.0);
                }
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::scene_input::SsaoSettings;

    #[test]
    fn each_side_gets_its_own_toggles_and_the_column_follows_the_line() {
        let mut split = AbSplit { on: true, position: 0.25, ..AbSplit::default() };
        split.b.tonemap = Some(TonemapOperator::Reinhard);
        let mut a = RenderScene { ssao: Some(SsaoSettings::default()), ..RenderScene::default() };
        let (b, x) = split.frames(&mut a, Mat4::IDENTITY, 400).unwrap();
        assert_eq!(x, 100);
        assert!(a.ssao.is_some() && b.ssao.is_none());
        assert_eq!((a.tonemap, b.tonemap), (TonemapOperator::Aces, TonemapOperator::Reinhard));
        split.on = false;
        assert!(split.frames(&mut a, Mat4::IDENTITY, 400).is_none());
    }
}
