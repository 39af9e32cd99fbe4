//! The panel's Animation section: per animated glTF object, play / pause, speed, looping, a
//! scrub bar over its longest playing clip and the clip choice. The same controls as the keys
//! (`scene::animation::controls`), for one object at a time.

use crate::scene::animation::controls::{choice_label, MAX_SPEED, MIN_SPEED};
use crate::scene::animation::{ClipChoice, GltfAnimator};
use crate::scene::Scene;

/// Lays out the section; edits `scene`'s animators and poses them again when one changed.
pub fn ui(ui: &mut egui::Ui, scene: &mut Scene) {
    let now = scene.time();
    let mut changed = false;
    for (i, a) in scene.animators_mut().iter_mut().enumerate() {
        ui.push_id(i, |ui| changed |= animator(ui, a, now));
    }
    if changed {
        scene.apply_behaviours();
    }
}

/// One object's controls; true when something changed.
fn animator(ui: &mut egui::Ui, a: &mut GltfAnimator, now: f64) -> bool {
    let mut changed = false;
    ui.label(egui::RichText::new(&a.object).strong());
    ui.horizontal(|ui| {
        let paused = a.playback.paused();
        if ui.button(if paused { "play" } else { "pause" }).clicked() {
            a.playback.set_paused(!paused, now);
            changed = true;
        }
        let mut looping = a.playback.looping;
        if ui.checkbox(&mut looping, "loop").changed() {
            a.playback.looping = looping;
            changed = true;
        }
    });
    let mut speed = a.playback.speed;
    let slider = egui::Slider::new(&mut speed, MIN_SPEED..=MAX_SPEED).logarithmic(true).text("speed");
    if ui.add(slider).changed() {
        a.playback.set_speed(speed, now);
        changed = true;
    }
    // The scrub bar spans the longest clip that plays; past its end (not looping) it shows the end.
    let duration = a.duration() as f64;
    let mut t = a.playback.time(now);
    if a.playback.looping && duration > 0.0 {
        t = t.rem_euclid(duration);
    }
    let mut shown = t.min(duration);
    let bar = egui::Slider::new(&mut shown, 0.0..=duration.max(1e-3)).text("s").fixed_decimals(2);
    if ui.add_enabled(duration > 0.0, bar).changed() {
        a.playback.set_paused(true, now); // scrubbing holds the pose where it is let go
        a.playback.seek(shown, now);
        changed = true;
    }
    let current = a.playback.clips;
    let choices = [ClipChoice::All, ClipChoice::None].into_iter().chain((0..a.clips().len()).map(ClipChoice::One));
    let labelled: Vec<(ClipChoice, String)> = choices.map(|c| (c, choice_label(a, c))).collect();
    egui::ComboBox::from_label("clip").selected_text(choice_label(a, current)).show_ui(ui, |ui| {
        for (c, label) in labelled {
            if ui.selectable_label(c == current, label).clicked() && c != current {
                a.playback.clips = c;
                changed = true;
            }
        }
    });
    changed
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assets::Assets;
    use crate::scene::ScriptRegistry;
    use egui::{Event, Pos2, Rect};

    fn box_animated() -> Scene {
        let model = crate::testing::data::data_file("gltf-ext/models/BoxAnimated/glTF/BoxAnimated.gltf");
        let text = serde_json::json!({ "objects": [{ "name": "box", "gltf": model }] }).to_string();
        let file = model.with_extension("scene.json");
        Scene::from_str(&file, &text, &mut Assets::new(), &ScriptRegistry::builtin()).unwrap_or_else(|e| panic!("{e}"))
    }

    /// Every text the frame drew, with where.
    fn texts(shape: &egui::Shape, out: &mut Vec<(String, Rect)>) {
        match shape {
            egui::Shape::Text(t) => out.push((t.galley.text().to_string(), t.galley.rect.translate(t.pos.to_vec2()))),
            egui::Shape::Vec(v) => v.iter().for_each(|s| texts(s, out)),
            _ => {}
        }
    }

    /// One frame of the section with `events`; returns the texts it drew.
    fn frame(ctx: &egui::Context, scene: &mut Scene, events: Vec<Event>) -> Vec<(String, Rect)> {
        let screen = Rect::from_min_size(Pos2::ZERO, egui::vec2(400.0, 600.0));
        let input = egui::RawInput { screen_rect: Some(screen), events, ..Default::default() };
        let output = ctx.run(input, |ctx| {
            egui::CentralPanel::default().show(ctx, |u| ui(u, scene));
        });
        let mut out = Vec::new();
        output.shapes.iter().for_each(|c| texts(&c.shape, &mut out));
        out
    }

    /// Clicks the widget labelled `label` (as a person does: move, press, release).
    fn click(ctx: &egui::Context, scene: &mut Scene, label: &str) {
        let drawn = frame(ctx, scene, Vec::new());
        let at =
            drawn.iter().find(|(t, _)| t == label).unwrap_or_else(|| panic!("no {label:?} in {drawn:?}")).1.center();
        let button = |pressed| Event::PointerButton {
            pos: at,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: Default::default(),
        };
        frame(ctx, scene, vec![Event::PointerMoved(at)]);
        frame(ctx, scene, vec![button(true)]);
        frame(ctx, scene, vec![button(false)]);
    }

    #[test]
    fn the_sections_pause_button_and_loop_box_change_the_objects_playback() {
        let mut scene = box_animated();
        let ctx = egui::Context::default();
        let drawn = frame(&ctx, &mut scene, Vec::new());
        for label in ["box", "pause", "loop", "speed", "all clips"] {
            assert!(drawn.iter().any(|(t, _)| t == label), "{label:?} missing from {drawn:?}");
        }
        assert!(!scene.animators()[0].playback.paused());
        click(&ctx, &mut scene, "pause");
        assert!(scene.animators()[0].playback.paused(), "the pause button pauses the object's clips");
        assert!(frame(&ctx, &mut scene, Vec::new()).iter().any(|(t, _)| t == "play"), "and becomes play");
        click(&ctx, &mut scene, "loop");
        assert!(scene.animators()[0].playback.looping, "the loop box loops them");
    }
}
