//! The workbench panel without a window, for `piazza profile --panel`: the same layout the
//! viewer runs on F1 (every section open, nothing selected or probed), fed a fixed input (the
//! frame's size at scale factor 1, no pointer, no keys, 1/60 s per frame), so the profiled
//! frames carry the panel's GPU pass and its CPU cost as the viewer's would.

use super::{layout, PanelInputs, Settings, WorkbenchState};
use crate::app::toggles::Toggles;
use crate::assets::Assets;
use crate::render::panel::PanelFrame;
use crate::render::{FrameReport, RenderScene};
use crate::scene::Scene;
use std::time::Instant;

/// egui's clock step per frame (the scene's fixed step), so runs are alike.
const FRAME_SECONDS: f64 = 1.0 / 60.0;

/// An egui context and the panel's state, run once per profiled frame.
pub struct HeadlessPanel {
    ctx: egui::Context,
    state: WorkbenchState,
    /// The switches the panel shows (not applied to the frame: nothing clicks them here).
    toggles: Toggles,
    /// The frame's size in pixels (= points: scale factor 1).
    size: (u32, u32),
    frames: u64,
}

impl HeadlessPanel {
    /// A panel over frames of `size` pixels.
    pub fn new(size: (u32, u32)) -> HeadlessPanel {
        HeadlessPanel {
            ctx: egui::Context::default(),
            state: WorkbenchState::default(),
            toggles: Toggles::default(),
            size,
            frames: 0,
        }
    }

    /// One panel frame over `frame`, its pass history fed `last` (the renderer's latest report,
    /// as the viewer feeds it): egui's layout and tessellation. Returns what the renderer's
    /// `panel` pass draws and the CPU milliseconds it took.
    pub fn run(
        &mut self,
        scene: &mut Scene,
        assets: &mut Assets,
        frame: &RenderScene,
        last: &FrameReport,
    ) -> (PanelFrame, f64) {
        let started = Instant::now();
        self.frames += 1;
        self.state.history.push(last, started);
        let screen = egui::vec2(self.size.0 as f32, self.size.1 as f32);
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, screen)),
            time: Some(self.frames as f64 * FRAME_SECONDS),
            predicted_dt: FRAME_SECONDS as f32,
            focused: true,
            ..Default::default()
        };
        let mut inputs = PanelInputs {
            scene,
            assets,
            toggles: &mut self.toggles,
            settings: Settings::read(frame),
            now: started,
            graph: None,
            graph_stats: last.graph,
            render_scale: last.render_scale,
            dynamic_resolution: None,
        };
        let state = &mut self.state;
        let output = self.ctx.run(input, |ctx| layout(ctx, state, &mut inputs));
        let primitives = self.ctx.tessellate(output.shapes, output.pixels_per_point);
        let ms = started.elapsed().as_secs_f64() * 1e3;
        self.state.cpu_ms = ms;
        (PanelFrame { primitives, textures: output.textures_delta, pixels_per_point: output.pixels_per_point }, ms)
    }
}
