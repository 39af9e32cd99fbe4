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
    use crate::app::workbench::test_ui::{click, frame, gltf_scene};

    #[test]
    fn the_sections_pause_button_and_loop_box_change_the_objects_playback() {
        let mut scene = gltf_scene("box", "gltf-ext/models/BoxAnimated/glTF/BoxAnimated.gltf");
        let ctx = egui::Context::default();
        let drawn = frame(&ctx, &mut scene, ui);
        for label in ["box", "pause", "loop", "speed", "all clips"] {
            assert!(drawn.iter().any(|(t, _)| t == label), "{label:?} missing from {drawn:?}");
        }
        assert!(!scene.animators()[0].playback.paused());
        click(&ctx, &mut scene, ui, "pause");
        assert!(scene.animators()[0].playback.paused(), "the pause button pauses the object's clips");
        assert!(frame(&ctx, &mut scene, ui).iter().any(|(t, _)| t == "play"), "and becomes play");
        click(&ctx, &mut scene, ui, "loop");
        assert!(scene.animators()[0].playback.looping, "the loop box loops them");
    }
}
