//! What the debug views and overlays show (set by the scene, the CLI and the viewer's keys):
//! plain data the frame's preparation reads; the passes that draw them are passes/debug.

use crate::render::scene_input::CameraView;
use glam::Mat4;

/// A full-screen view of one intermediate, shown raw (no tonemapping). Data views (normal,
/// roughness, metallic, depth, AO, shadow) write their value as the display byte (`v * 255`);
/// colour views (albedo, emissive) write the linear colour, which the sRGB output encodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DebugView {
    Albedo,
    /// World-space normal as `n * 0.5 + 0.5`.
    Normal,
    Roughness,
    Metallic,
    /// Distance from the camera, log-scaled from near (black) to far (white); empty is white.
    Depth,
    /// Screen-space AO (1 = open, white).
    Ao,
    /// Emissive radiance, clamped to 1.
    Emissive,
    /// The 2D shadow-map layers (cascades and spot lights), tiled, or one of them; reverse-Z, so
    /// near the light is white.
    Shadow,
    /// The shaded image tinted by the cascade each pixel samples (first shadowed sun), with the
    /// cascades' light-space boxes drawn as lines.
    Cascades,
    /// The shaded image tinted by how many lights each 16 x 16 tile loops over (blue 1, green
    /// 4, yellow 8, red 16 or more; untinted: none), tile edges marked.
    LightTiles,
    /// Screen motion since the frame before (the G-buffer's velocity, what TAA reprojects by):
    /// mid grey still, red for rightward and green for upward, full at 8 pixels a frame.
    Velocity,
}

impl DebugView {
    /// The number the view shader switches on (`glsl/debug/views.frag`).
    pub(crate) fn mode(self) -> u32 {
        self as u32
    }
}

/// Everything the debug pass draws this frame; the default draws nothing.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DebugSettings {
    pub view: Option<DebugView>,
    /// Triangle edges over the image (polygon-mode line, else line lists).
    pub wireframe: bool,
    /// Each object's world AABB, exactly as the frustum culler tests it.
    pub bounds: bool,
    /// Each object's local axes: X red, Y green, Z blue, as long as its transform's columns.
    pub axes: bool,
    /// Direction arrows, spot cones, point-light range spheres.
    pub lights: bool,
    /// Lines ignore depth (drawn over everything) instead of being hidden behind geometry.
    pub on_top: bool,
    /// Force the line-list wireframe even where the device has `fillModeNonSolid` (tests).
    pub line_list_wireframe: bool,
    /// For [`DebugView::Shadow`]: one 2D layer; `None` tiles every layer in use.
    pub shadow_layer: Option<u32>,
    /// Extra view volumes to outline (clip-from-world matrices: other cameras, light views).
    pub frusta: Vec<Mat4>,
    /// Freeze culling: the renderer culls against this view-projection instead of the camera's,
    /// and the debug pass outlines it, so a user can fly out and see what was kept.
    pub frozen_culling: Option<Mat4>,
}

/// The names `--debug-view` takes, in the order `--help` lists them.
pub const DEBUG_VIEW_NAMES: [&str; 15] = [
    "albedo",
    "normal",
    "roughness",
    "metallic",
    "depth",
    "ao",
    "emissive",
    "shadow",
    "cascades",
    "light_tiles",
    "velocity",
    "wireframe",
    "bounds",
    "axes",
    "lights",
];

impl DebugSettings {
    /// Whether there is anything to draw (the renderer records no debug pass otherwise).
    pub fn is_active(&self) -> bool {
        self.view.is_some()
            || self.wireframe
            || self.bounds
            || self.axes
            || self.lights
            || !self.frusta.is_empty()
            || self.frozen_culling.is_some()
    }

    /// Whether any lines are drawn (overlays other than the wireframe).
    pub fn has_lines(&self) -> bool {
        self.bounds
            || self.axes
            || self.lights
            || !self.frusta.is_empty()
            || self.frozen_culling.is_some()
            || self.view == Some(DebugView::Cascades)
    }

    /// Adds one `--debug-view` name: overlays combine; at most one full-screen view.
    pub fn enable(&mut self, name: &str) -> Result<(), String> {
        let overlay = match name.trim() {
            "wireframe" => Some(&mut self.wireframe),
            "bounds" => Some(&mut self.bounds),
            "axes" => Some(&mut self.axes),
            "lights" => Some(&mut self.lights),
            _ => None,
        };
        if let Some(on) = overlay {
            *on = true;
            return Ok(());
        }
        let view = match name.trim() {
            "albedo" => DebugView::Albedo,
            "normal" => DebugView::Normal,
            "roughness" => DebugView::Roughness,
            "metallic" => DebugView::Metallic,
            "depth" => DebugView::Depth,
            "ao" => DebugView::Ao,
            "emissive" => DebugView::Emissive,
            "shadow" => DebugView::Shadow,
            "cascades" => DebugView::Cascades,
            "light_tiles" => DebugView::LightTiles,
            "velocity" => DebugView::Velocity,
            other => {
                return Err(format!("expected one of {}, found {other:?}", DEBUG_VIEW_NAMES.join(", ")));
            }
        };
        match self.view {
            Some(v) if v != view => Err(format!(
                "only one full-screen debug view at a time ({v:?} and {view:?}); the overlays wireframe, bounds, \
                 axes and lights combine with any of them"
            )),
            _ => {
                self.view = Some(view);
                Ok(())
            }
        }
    }

    /// Settings from repeated `--debug-view` names (a name may also be a comma-separated list).
    pub fn from_names<S: AsRef<str>>(names: &[S]) -> Result<DebugSettings, String> {
        let mut settings = DebugSettings::default();
        for name in names.iter().flat_map(|n| n.as_ref().split(',').map(str::to_owned).collect::<Vec<_>>()) {
            settings.enable(&name)?;
        }
        Ok(settings)
    }

    /// Freezes culling at `camera`'s current view (drawn at `aspect`); `None` unfreezes.
    pub fn freeze_culling(&mut self, camera: Option<&CameraView>, aspect: f32) {
        self.frozen_culling = camera.map(|c| c.view_projection(aspect));
    }

    /// The view-projection the culler should test against this frame.
    pub fn culling_view_projection(&self, camera: &CameraView, aspect: f32) -> Mat4 {
        self.frozen_culling.unwrap_or_else(|| camera.view_projection(aspect))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlays_combine_and_full_screen_views_do_not() {
        let s = DebugSettings::from_names(&["wireframe", "bounds,axes", "albedo", "lights"]).unwrap();
        assert!(s.wireframe && s.bounds && s.axes && s.lights);
        assert_eq!(s.view, Some(DebugView::Albedo));
        assert!(DebugSettings::from_names(&["albedo", "albedo"]).is_ok());
        let err = DebugSettings::from_names(&["albedo", "depth"]).unwrap_err();
        assert!(err.contains("one full-screen"), "{err}");
        let err = DebugSettings::from_names(&["bloom"]).unwrap_err();
        assert!(err.contains("\"bloom\"") && err.contains("cascades"), "{err}");
        assert!(!DebugSettings::default().is_active());
    }

    #[test]
    fn frozen_culling_replaces_the_camera_until_unfrozen() {
        let mut s = DebugSettings::default();
        let a = CameraView::look_at(glam::Vec3::new(0.0, 0.0, 5.0), glam::Vec3::ZERO, 60.0);
        let b = CameraView::look_at(glam::Vec3::new(9.0, 0.0, 5.0), glam::Vec3::ZERO, 60.0);
        s.freeze_culling(Some(&a), 1.5);
        assert_eq!(s.culling_view_projection(&b, 1.5), a.view_projection(1.5));
        assert!(s.is_active() && s.has_lines());
        s.freeze_culling(None, 1.5);
        assert_eq!(s.culling_view_projection(&b, 1.5), b.view_projection(1.5));
    }
}
