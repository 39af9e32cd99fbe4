//! For the panel sections' tests: a scene holding one glTF, one egui frame of a section over
//! it with given input events and the texts it drew, and a click on one of them as a person
//! makes it (move, press, release).

use crate::assets::Assets;
use crate::scene::{Scene, ScriptRegistry};
use egui::{Event, Pos2, Rect};

/// A section of the panel that edits the scene.
pub type Section = fn(&mut egui::Ui, &mut Scene);

/// A scene of one object `name` holding the glTF at `model` (under `tests/data/`).
pub fn gltf_scene(name: &str, model: &str) -> Scene {
    let model = crate::testing::data::data_file(model);
    let text = serde_json::json!({ "objects": [{ "name": name, "gltf": model }] }).to_string();
    let file = model.with_extension("scene.json");
    Scene::from_str(&file, &text, &mut Assets::new(), &ScriptRegistry::builtin()).unwrap_or_else(|e| panic!("{e}"))
}

/// Every text a frame drew, with where.
fn texts(shape: &egui::Shape, out: &mut Vec<(String, Rect)>) {
    match shape {
        egui::Shape::Text(t) => out.push((t.galley.text().to_string(), t.galley.rect.translate(t.pos.to_vec2()))),
        egui::Shape::Vec(v) => v.iter().for_each(|s| texts(s, out)),
        _ => {}
    }
}

/// One 400 x 600 frame of `section` over `scene` in a central panel, with `events`; the texts
/// it drew (popups included).
pub fn frame_with(ctx: &egui::Context, scene: &mut Scene, section: Section, events: Vec<Event>) -> Vec<(String, Rect)> {
    let screen = Rect::from_min_size(Pos2::ZERO, egui::vec2(400.0, 600.0));
    let input = egui::RawInput { screen_rect: Some(screen), events, ..Default::default() };
    let output = ctx.run(input, |ctx| {
        egui::CentralPanel::default().show(ctx, |u| section(u, scene));
    });
    let mut out = Vec::new();
    output.shapes.iter().for_each(|c| texts(&c.shape, &mut out));
    out
}

/// [`frame_with`] without events.
pub fn frame(ctx: &egui::Context, scene: &mut Scene, section: Section) -> Vec<(String, Rect)> {
    frame_with(ctx, scene, section, Vec::new())
}

/// Clicks the first text `label` that `section` draws.
pub fn click(ctx: &egui::Context, scene: &mut Scene, section: Section, label: &str) {
    let drawn = frame(ctx, scene, section);
    let at = drawn.iter().find(|(t, _)| t == label).unwrap_or_else(|| panic!("no {label:?} in {drawn:?}")).1.center();
    let button = |pressed| Event::PointerButton {
        pos: at,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: Default::default(),
    };
    frame_with(ctx, scene, section, vec![Event::PointerMoved(at)]);
    frame_with(ctx, scene, section, vec![button(true)]);
    frame_with(ctx, scene, section, vec![button(false)]);
}
