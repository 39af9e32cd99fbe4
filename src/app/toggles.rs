//! The renderer toggles the viewer's keys flip: the number keys turn one part of the frame off
//! for comparison; the debug keys cycle the full-screen debug views, switch the overlays and
//! freeze culling. Applied to every frame's scene before it is drawn.

use crate::render::debug::{DebugSettings, DebugView};
use crate::render::RenderScene;
use crate::scene::PostEffect;

/// The full-screen debug views V cycles through, after the shaded image.
const VIEW_CYCLE: [DebugView; 11] = [
    DebugView::Albedo,
    DebugView::Normal,
    DebugView::Roughness,
    DebugView::Metallic,
    DebugView::Depth,
    DebugView::Ao,
    DebugView::Emissive,
    DebugView::Shadow,
    DebugView::Cascades,
    DebugView::LightTiles,
    DebugView::Velocity,
];

/// Which parts of the frame are on. All on by default (as the scene file says).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Toggles {
    pub ssao: bool,
    pub shadows: bool,
    pub post: bool,
    pub fog: bool,
    pub culling: bool,
    /// Occlusion culling (with GPU culling; `--occlusion` sets where it starts).
    pub occlusion: bool,
    /// Index into the view cycle; `None` is the shaded image.
    pub view: Option<usize>,
    pub wireframe: bool,
    pub bounds: bool,
    pub axes: bool,
    pub gizmos: bool,
    /// Each post effect kind on its own: sharpen, edges, ASCII, FXAA, bloom.
    pub effects: [bool; 5],
    /// The camera view-projection culling was frozen at (`K`); the debug pass outlines it.
    pub frozen: Option<glam::Mat4>,
}

/// A toggle, by what it turns off.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Toggle {
    Ssao,
    Shadows,
    Post,
    Fog,
    Culling,
    Occlusion,
    Wireframe,
    Bounds,
    Axes,
    Gizmos,
    /// One post effect kind (index into [`EFFECT_NAMES`]).
    Effect(usize),
}

/// The post effect kinds the viewer toggles one by one, in their key order.
pub const EFFECT_NAMES: [&str; 5] = ["sharpen", "edges", "ascii", "fxaa", "bloom"];

fn effect_index(e: &PostEffect) -> usize {
    match e {
        PostEffect::Sharpen { .. } => 0,
        PostEffect::Edges { .. } => 1,
        PostEffect::Ascii(..) => 2,
        PostEffect::Fxaa => 3,
        PostEffect::Bloom { .. } => 4,
    }
}

impl Default for Toggles {
    fn default() -> Self {
        Toggles {
            ssao: true,
            shadows: true,
            post: true,
            fog: true,
            culling: true,
            occlusion: true,
            view: None,
            wireframe: false,
            bounds: false,
            axes: false,
            gizmos: false,
            effects: [true; 5],
            frozen: None,
        }
    }
}

impl Toggles {
    /// Flips `t`; returns its name and new state for the log line.
    pub fn flip(&mut self, t: Toggle) -> (&'static str, bool) {
        let (name, flag) = match t {
            Toggle::Ssao => ("SSAO", &mut self.ssao),
            Toggle::Shadows => ("shadows", &mut self.shadows),
            Toggle::Post => ("post effects", &mut self.post),
            Toggle::Fog => ("fog", &mut self.fog),
            Toggle::Culling => ("frustum culling", &mut self.culling),
            Toggle::Occlusion => ("occlusion culling", &mut self.occlusion),
            Toggle::Wireframe => ("wireframe", &mut self.wireframe),
            Toggle::Bounds => ("bounds", &mut self.bounds),
            Toggle::Axes => ("axes", &mut self.axes),
            Toggle::Gizmos => ("light gizmos", &mut self.gizmos),
            Toggle::Effect(i) => {
                let i = i.min(EFFECT_NAMES.len() - 1);
                (EFFECT_NAMES[i], &mut self.effects[i])
            }
        };
        *flag = !*flag;
        (name, *flag)
    }

    /// The next full-screen debug view (after the last, back to the shaded image); its name.
    pub fn cycle_view(&mut self) -> &'static str {
        self.view = match self.view {
            None => Some(0),
            Some(i) if i + 1 < VIEW_CYCLE.len() => Some(i + 1),
            Some(_) => None,
        };
        self.view.map_or("shaded", |i| view_name(VIEW_CYCLE[i]))
    }

    /// Takes away from `frame` what is toggled off and adds the debug views asked for (culling
    /// on/off is the renderer's, not the scene's).
    pub fn apply(&self, frame: &mut RenderScene) {
        frame.debug = DebugSettings {
            view: self.view.map(|i| VIEW_CYCLE[i]),
            wireframe: self.wireframe,
            bounds: self.bounds,
            axes: self.axes,
            lights: self.gizmos,
            frozen_culling: self.frozen,
            ..std::mem::take(&mut frame.debug)
        };
        if !self.ssao {
            frame.ssao = None;
        }
        if !self.shadows {
            frame.lights.iter_mut().for_each(|l| l.shadows = false);
        }
        if !self.post {
            frame.post.clear();
        }
        frame.post.retain(|e| self.effects[effect_index(e)]);
        if !self.fog {
            frame.fog = None;
        }
    }

    /// What is off, for the window title (empty when everything is on).
    pub fn off_list(&self) -> String {
        let parts = [
            (self.ssao, "SSAO"),
            (self.shadows, "shadows"),
            (self.post, "post"),
            (self.fog, "fog"),
            (self.culling, "culling"),
            (self.occlusion, "occlusion"),
        ];
        let effects = self.effects.iter().copied().zip(EFFECT_NAMES);
        let off: Vec<&str> = parts.into_iter().chain(effects).filter(|(on, _)| !on).map(|(_, n)| n).collect();
        if off.is_empty() {
            String::new()
        } else {
            format!(" - off: {}", off.join(", "))
        }
    }
}

fn view_name(v: DebugView) -> &'static str {
    match v {
        DebugView::Albedo => "albedo",
        DebugView::Normal => "normal",
        DebugView::Roughness => "roughness",
        DebugView::Metallic => "metallic",
        DebugView::Depth => "depth",
        DebugView::Ao => "ao",
        DebugView::Emissive => "emissive",
        DebugView::Shadow => "shadow",
        DebugView::Cascades => "cascades",
        DebugView::LightTiles => "light_tiles",
        DebugView::Velocity => "velocity",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::scene_input::SsaoSettings;
    use crate::render::Light;

    #[test]
    fn toggling_off_removes_only_that_part_and_toggling_again_restores_it() {
        let mut frame =
            RenderScene { post: vec![PostEffect::Fxaa], ssao: Some(SsaoSettings::default()), ..RenderScene::default() };
        let mut sun = Light::directional(glam::Vec3::NEG_Y, glam::Vec3::ONE, 1.0);
        sun.shadows = true;
        frame.lights.push(sun);
        let mut t = Toggles::default();
        assert_eq!(t.flip(Toggle::Shadows), ("shadows", false));
        let mut f = frame.clone();
        t.apply(&mut f);
        assert!(!f.lights[0].shadows && f.ssao.is_some() && f.post.len() == 1);
        assert_eq!(t.off_list(), " - off: shadows");
        t.flip(Toggle::Shadows);
        t.flip(Toggle::Post);
        t.flip(Toggle::Ssao);
        let mut f = frame.clone();
        t.apply(&mut f);
        assert!(f.lights[0].shadows && f.ssao.is_none() && f.post.is_empty());
    }

    #[test]
    fn the_occlusion_toggle_flips_occlusion_culling_alone_and_the_title_says_it_is_off() {
        let mut t = Toggles::default();
        assert_eq!(t.flip(Toggle::Occlusion), ("occlusion culling", false));
        assert!(t.culling && !t.occlusion);
        assert_eq!(t.off_list(), " - off: occlusion");
        assert_eq!(t.flip(Toggle::Occlusion), ("occlusion culling", true));
        assert_eq!(t.off_list(), "");
    }

    #[test]
    fn the_view_cycle_visits_every_view_and_returns_to_the_shaded_image() {
        let mut t = Toggles::default();
        let names: Vec<&str> = (0..12).map(|_| t.cycle_view()).collect();
        assert_eq!(names.first(), Some(&"albedo"));
        assert_eq!(names[8], "cascades");
        assert_eq!(names[9], "light_tiles");
        assert_eq!(names[10], "velocity");
        assert_eq!(names[11], "shaded");
        t.flip(Toggle::Bounds);
        let mut f = RenderScene::default();
        t.apply(&mut f);
        assert!(f.debug.bounds && f.debug.view.is_none() && f.debug.is_active());
    }

    #[test]
    fn one_effect_can_be_turned_off_and_the_others_keep_their_order() {
        let mut t = Toggles::default();
        assert_eq!(t.flip(Toggle::Effect(1)), ("edges", false));
        let mut f = RenderScene {
            post: vec![
                PostEffect::Sharpen { strength: 0.5 },
                PostEffect::Edges { threshold: 0.1, color: glam::Vec3::ZERO },
                PostEffect::Fxaa,
            ],
            ..RenderScene::default()
        };
        t.apply(&mut f);
        assert_eq!(f.post, vec![PostEffect::Sharpen { strength: 0.5 }, PostEffect::Fxaa]);
    }
}
