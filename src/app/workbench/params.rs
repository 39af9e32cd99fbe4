//! The passes' live parameters: read from each frame as the scene file made it, edited in the
//! panel, and written back over every later frame until reset (before the number-key toggles,
//! so a toggle still turns its pass off).

use crate::render::ibl::SceneEnvironment;
use crate::render::scene_input::SsaoSettings;
use crate::render::RenderScene;
use crate::scene::{Background, Fog, FogMode, PostEffect, TonemapOperator};

/// Every operator, as the scene file names them.
pub const TONEMAP_OPERATORS: [(TonemapOperator, &str); 8] = [
    (TonemapOperator::None, "none"),
    (TonemapOperator::Reinhard, "reinhard"),
    (TonemapOperator::Aces, "aces"),
    (TonemapOperator::Agx, "agx"),
    (TonemapOperator::Uncharted2, "uncharted2"),
    (TonemapOperator::KhronosNeutral, "khronos_neutral"),
    (TonemapOperator::AcesHill, "aces_hill"),
    (TonemapOperator::AcesHillExposureBoost, "aces_hill_exposure_boost"),
];

pub fn tonemap_name(op: TonemapOperator) -> &'static str {
    TONEMAP_OPERATORS.iter().find(|(o, _)| *o == op).map_or("?", |(_, n)| n)
}

/// What the panel can change about a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    pub exposure: f32,
    pub tonemap: TonemapOperator,
    pub ssao: Option<SsaoSettings>,
    /// PCF radius in texels.
    pub shadow_filter: u32,
    /// Every light's depth and normal bias (the panel edits them together).
    pub shadow_bias: f32,
    pub shadow_normal_bias: f32,
    pub fog: Option<Fog>,
    /// The post chain with its parameters (the panel edits values, not the order).
    pub post: Vec<PostEffect>,
    /// The environment map's live look (intensity, rotation, background); `None` without a map.
    pub environment: Option<SceneEnvironment>,
}

impl Settings {
    pub fn read(frame: &RenderScene) -> Settings {
        let light = frame.lights.first();
        Settings {
            exposure: frame.exposure,
            tonemap: frame.tonemap,
            ssao: frame.ssao,
            shadow_filter: frame.shadows.filter,
            shadow_bias: light.map_or(crate::render::scene_input::DEFAULT_SHADOW_BIAS, |l| l.shadow_bias),
            shadow_normal_bias: light
                .map_or(crate::render::scene_input::DEFAULT_SHADOW_NORMAL_BIAS, |l| l.shadow_normal_bias),
            fog: frame.fog,
            post: frame.post.clone(),
            environment: frame.environment,
        }
    }

    pub fn write(&self, frame: &mut RenderScene) {
        frame.exposure = self.exposure;
        frame.tonemap = self.tonemap;
        frame.ssao = self.ssao;
        frame.shadows.filter = self.shadow_filter;
        for light in &mut frame.lights {
            light.shadow_bias = self.shadow_bias;
            light.shadow_normal_bias = self.shadow_normal_bias;
        }
        frame.fog = self.fog;
        frame.post.clone_from(&self.post);
        // The look only: the map itself stays the scene's (a reload may have replaced it).
        if let (Some(edit), Some(env)) = (self.environment, frame.environment.as_mut()) {
            env.background = edit.background;
            env.intensity = edit.intensity;
            env.rotation_degrees = edit.rotation_degrees;
            env.background_blur = edit.background_blur;
        }
    }
}

/// The panel's edits: `None` until something is changed (the scene's values apply).
#[derive(Clone, Debug, Default)]
pub struct Params {
    pub edited: Option<Settings>,
}

impl Params {
    /// Writes the edits over `frame`.
    pub fn apply(&self, frame: &mut RenderScene) {
        if let Some(s) = &self.edited {
            s.write(frame);
        }
    }

    /// The parameter widgets, starting from the edits or else `scene` (this frame's values).
    /// `focus_first` gives the exposure slider the keyboard focus.
    pub fn ui(&mut self, ui: &mut egui::Ui, scene: &Settings, focus_first: bool) {
        let mut s = self.edited.clone().unwrap_or_else(|| scene.clone());
        let exposure = ui.add(egui::Slider::new(&mut s.exposure, 0.0..=8.0).text("exposure").step_by(0.1));
        if focus_first {
            exposure.request_focus();
        }
        egui::ComboBox::from_label("tonemap").selected_text(tonemap_name(s.tonemap)).show_ui(ui, |ui| {
            for (op, name) in TONEMAP_OPERATORS {
                ui.selectable_value(&mut s.tonemap, op, name);
            }
        });
        ui.separator();
        let mut ssao_on = s.ssao.is_some();
        ui.checkbox(&mut ssao_on, "SSAO");
        s.ssao = match (ssao_on, s.ssao) {
            (true, None) => Some(SsaoSettings::default()),
            (false, _) => None,
            (true, some) => some,
        };
        if let Some(ssao) = s.ssao.as_mut() {
            ui.add(egui::Slider::new(&mut ssao.radius, 0.05..=4.0).text("SSAO radius"));
            ui.add(egui::Slider::new(&mut ssao.samples, 1..=64).text("SSAO samples"));
            ui.checkbox(&mut ssao.half_res, "SSAO half resolution");
        }
        ui.separator();
        ui.add(egui::Slider::new(&mut s.shadow_filter, 0..=4).text("shadow PCF radius"));
        ui.add(egui::Slider::new(&mut s.shadow_bias, 0.0..=0.2).text("shadow bias"));
        ui.add(egui::Slider::new(&mut s.shadow_normal_bias, 0.0..=8.0).text("shadow normal bias"));
        ui.separator();
        environment_ui(ui, s.environment.as_mut());
        ui.separator();
        match s.fog.as_mut() {
            Some(fog) => match &mut fog.mode {
                FogMode::Linear { start, end } => {
                    ui.add(egui::Slider::new(start, 0.0..=200.0).text("fog start"));
                    ui.add(egui::Slider::new(end, 0.0..=400.0).text("fog end"));
                }
                FogMode::Exponential { density } | FogMode::ExponentialSquared { density } => {
                    ui.add(egui::Slider::new(density, 0.0..=0.5).text("fog density"));
                }
            },
            None => {
                ui.label("fog: none in this scene");
            }
        }
        for effect in &mut s.post {
            match effect {
                PostEffect::Sharpen { strength } => {
                    ui.add(egui::Slider::new(strength, 0.0..=1.0).text("sharpen"));
                }
                PostEffect::Edges { threshold, .. } => {
                    ui.add(egui::Slider::new(threshold, 0.0..=1.0).text("edges threshold"));
                }
                PostEffect::Ascii(a) => {
                    ui.add(egui::Slider::new(&mut a.cell, 4..=64).text("ASCII cell"));
                    ui.add(egui::Slider::new(&mut a.exposure, 0.1..=4.0).text("ASCII exposure"));
                }
                PostEffect::Fxaa => {
                    ui.label("FXAA (no parameters)");
                }
                PostEffect::Bloom { intensity, radius } => {
                    ui.add(egui::Slider::new(intensity, 0.0..=1.0).text("bloom intensity"));
                    ui.add(egui::Slider::new(radius, 0.1..=4.0).text("bloom radius"));
                }
            }
        }
        if self.edited.is_some() && ui.button("back to the scene's values").clicked() {
            self.edited = None;
            return;
        }
        if s != *scene || self.edited.is_some() {
            self.edited = Some(s);
        }
    }
}

/// The environment's intensity, rotation and background: all applied at lookup, so changing
/// them re-bakes nothing (only the background mode rebinds the sky's cube).
fn environment_ui(ui: &mut egui::Ui, environment: Option<&mut SceneEnvironment>) {
    let Some(env) = environment else {
        ui.label("environment: no map in this scene");
        return;
    };
    ui.add(egui::Slider::new(&mut env.intensity, 0.0..=8.0).text("environment intensity"));
    ui.add(egui::Slider::new(&mut env.rotation_degrees, -180.0..=180.0).text("environment rotation").suffix("°"));
    egui::ComboBox::from_label("background").selected_text(background_name(env.background)).show_ui(ui, |ui| {
        for mode in [Background::Map, Background::Blur, Background::Color] {
            ui.selectable_value(&mut env.background, mode, background_name(mode));
        }
    });
    if env.background == Background::Blur {
        ui.add(egui::Slider::new(&mut env.background_blur, 0.0..=1.0).text("background blur"));
    }
}

/// A background mode as the scene file names it.
pub fn background_name(mode: Background) -> &'static str {
    match mode {
        Background::Map => "map",
        Background::Blur => "blur",
        Background::Color => "color",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edits_are_written_over_every_later_frame_and_nothing_before_an_edit() {
        let mut frame = RenderScene { exposure: 1.0, ..RenderScene::default() };
        let mut params = Params::default();
        params.apply(&mut frame);
        assert_eq!(frame.exposure, 1.0);
        let mut s = Settings::read(&frame);
        s.exposure = 2.5;
        s.tonemap = TonemapOperator::Agx;
        params.edited = Some(s);
        let mut next = RenderScene::default();
        params.apply(&mut next);
        assert_eq!((next.exposure, next.tonemap), (2.5, TonemapOperator::Agx));
    }
}

#[cfg(test)]
mod operator_tests {
    use super::*;

    /// The panel offers every operator, under the name the scene format reads: a variant added
    /// to the enum stops this match compiling until it is listed.
    #[test]
    fn the_panel_lists_every_tonemap_operator_by_its_scene_file_name() {
        let slot = |op: TonemapOperator| match op {
            TonemapOperator::None => 0,
            TonemapOperator::Reinhard => 1,
            TonemapOperator::Aces => 2,
            TonemapOperator::Agx => 3,
            TonemapOperator::Uncharted2 => 4,
            TonemapOperator::KhronosNeutral => 5,
            TonemapOperator::AcesHill => 6,
            TonemapOperator::AcesHillExposureBoost => 7,
        };
        for (i, (op, name)) in TONEMAP_OPERATORS.iter().enumerate() {
            assert_eq!(slot(*op), i, "{name}");
            let parsed: TonemapOperator = serde_json::from_str(&format!("\"{name}\"")).expect(name);
            assert_eq!(parsed, *op, "{name}");
        }
    }
}
