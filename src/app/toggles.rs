//! The renderer toggles the viewer's number keys flip: each turns one part of the frame off for
//! comparison, applied to every frame's scene before it is drawn.

use crate::render::RenderScene;

/// Which parts of the frame are on. All on by default (as the scene file says).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Toggles {
    pub ssao: bool,
    pub shadows: bool,
    pub post: bool,
    pub fog: bool,
    pub culling: bool,
}

/// A toggle, by what it turns off.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Toggle {
    Ssao,
    Shadows,
    Post,
    Fog,
    Culling,
}

impl Default for Toggles {
    fn default() -> Self {
        Toggles { ssao: true, shadows: true, post: true, fog: true, culling: true }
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
        };
        *flag = !*flag;
        (name, *flag)
    }

    /// Takes away from `frame` what is toggled off (culling is the renderer's, not the scene's).
    pub fn apply(&self, frame: &mut RenderScene) {
        if !self.ssao {
            frame.ssao = None;
        }
        if !self.shadows {
            frame.lights.iter_mut().for_each(|l| l.shadows = false);
        }
        if !self.post {
            frame.post.clear();
        }
        if !self.fog {
            frame.fog = None;
        }
    }

    /// What is off, for the window title (empty when everything is on).
    pub fn off_list(&self) -> String {
        let off: Vec<&str> = [
            (self.ssao, "SSAO"),
            (self.shadows, "shadows"),
            (self.post, "post"),
            (self.fog, "fog"),
            (self.culling, "culling"),
        ]
        .iter()
        .filter(|(on, _)| !on)
        .map(|(_, n)| *n)
        .collect();
        if off.is_empty() {
            String::new()
        } else {
            format!(" - off: {}", off.join(", "))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::scene_input::SsaoSettings;
    use crate::render::Light;
    use crate::scene::PostEffect;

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
}
