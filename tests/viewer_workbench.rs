//! The workbench panel (F1) in the real viewer under Xvfb, driven by input scripts, validation
//! on: the exposure slider by keyboard, a click that selects an object and probes a floor of
//! known albedo and normal, the A/B split against headless renders with and without SSAO,
//! Save writing a new file that renders as the edited viewer did, and a selected object's
//! material edited in the Scene section (reached by scrolling the panel with the wheel).

#[path = "viewer/harness.rs"]
// Shared with tests/viewer.rs; this file uses part of it.
#[allow(dead_code)]
mod harness;

use harness::{difference, headless_render, mean_rgb, open_rgb, temp_dir, Viewer, Xvfb};
use std::path::{Path, PathBuf};
use std::time::Duration;

const LONG: Duration = Duration::from_secs(180);
/// Wide enough for the 260-point panel beside a useful image.
const SIZE: (u32, u32) = (640, 360);
/// Where the panel begins (its width plus egui's margin, at scale factor 1).
const PANEL_LEFT: u32 = 372;
const FLOOR_ALBEDO: [f32; 3] = [0.5, 0.25, 0.125];
const CAMERA: [f32; 3] = [0.0, 3.0, 6.0];

/// A floor of known albedo facing +Y with two boxes on it (creases for SSAO on each side of the
/// middle column), a camera at `CAMERA` looking at the origin.
const SCENE: &str = r#"// The workbench tests' scene.
{
  "name": "Workbench",
  "environment": { "sky_color": [0.2, 0.3, 0.5], "ambient": { "color": [1, 1, 1], "intensity": 0.6 } },
  "tonemap": { "operator": "aces", "exposure": 1.0 },
  "settings": { "shadow_map_size": 512, "cascades": 1, "ssao": { "samples": 8, "radius": 1.0 } },
  "materials": {
    "floor": { "albedo": [0.5, 0.25, 0.125], "roughness": 0.7, "metallic": 0.0 },
    "red": { "albedo": [0.8, 0.05, 0.05], "roughness": 0.4 }
  },
  "objects": [
    { "name": "camera", "position": [0, 3, 6], "look_at": [0, 0, 0], "camera": { "fov": 50 } },
    { "name": "sun", "rotation": [-50, 30, 0], "light": { "type": "directional", "intensity": 2.0, "shadows": true } },
    { "name": "floor", "scale": [20, 1, 20], "mesh": "builtin:plane", "material": "floor" },
    { "name": "box_left", "position": [-1.6, 0.5, 0], "mesh": "builtin:cube", "material": "red" },
    { "name": "box_right", "position": [1.6, 0.5, 0], "mesh": "builtin:cube", "material": "red" }
  ]
}
"#;

fn write_scene(dir: &Path) -> PathBuf {
    let path = dir.join("bench.jsonc");
    std::fs::write(&path, SCENE).unwrap();
    path
}

/// Runs the viewer on `scene` with `script` (paused, validation on) and returns its log.
fn run(x: &Xvfb, dir: &Path, scene: &Path, script: &str) -> String {
    let script_path = dir.join("script.txt");
    std::fs::write(&script_path, script).unwrap();
    let size = format!("{}x{}", SIZE.0, SIZE.1);
    let args = [
        scene.to_str().unwrap(),
        "--validation",
        "--size",
        &size,
        "--paused",
        "--input-script",
        script_path.to_str().unwrap(),
    ];
    let (ok, log) = Viewer::start(x, &args).finish(LONG);
    assert!(ok, "the viewer failed:\n{log}");
    assert!(log.contains("validation: 0 errors"), "validation errors or no summary:\n{log}");
    log
}

fn luminance(img: &image::RgbImage, x0: u32, y0: u32, w: u32, h: u32) -> f64 {
    mean_rgb(img, x0, y0, w, h).iter().sum::<f64>() / 3.0
}

fn crop(img: &image::RgbImage, x0: u32, w: u32) -> image::RgbImage {
    image::imageops::crop_imm(img, x0, 0, w, img.height()).to_image()
}

#[test]
fn f1_shows_the_panel_its_focused_slider_takes_the_keys_and_esc_gives_them_back_to_the_camera() {
    let x = Xvfb::start();
    let dir = temp_dir("wb-exposure");
    let scene = write_scene(&dir);
    let shot = |n: &str| dir.join(n);
    // Tab: the fly controller, where W moves. F1 opens the panel with the focus on exposure;
    // five presses of Right add 0.5; W held while the slider has the keys moves nothing; after
    // Esc it flies forward; F1 hides the panel and the edit stays.
    let script = format!(
        "@2 key tab\n@3 screenshot {}\n@4 key f1\n@8 screenshot {}\n{}@16 screenshot {}\n\
         @17 key w down\n@20 key w up\n@22 screenshot {}\n@23 key esc\n@24 key w down\n@27 key w up\n\
         @29 screenshot {}\n@30 key f1\n@34 screenshot {}\n@35 quit\n",
        shot("before.png").display(),
        shot("panel.png").display(),
        (0..5).map(|i| format!("@{} key right\n", 10 + i)).collect::<String>(),
        shot("brighter.png").display(),
        shot("typed.png").display(),
        shot("moved.png").display(),
        shot("hidden.png").display(),
    );
    let log = run(&x, &dir, &scene, &script);
    assert!(log.contains("panel shown") && log.contains("panel hidden"), "{log}");
    let img = |n: &str| open_rgb(&shot(n));
    let (before, panel, brighter, typed, moved, hidden) = (
        img("before.png"),
        img("panel.png"),
        img("brighter.png"),
        img("typed.png"),
        img("moved.png"),
        img("hidden.png"),
    );
    let image_part = |a: &image::RgbImage, b: &image::RgbImage| {
        difference(&crop(a, 0, PANEL_LEFT - 8), &crop(b, 0, PANEL_LEFT - 8), 8).0
    };
    let panel_part = |a: &image::RgbImage, b: &image::RgbImage| {
        difference(&crop(a, PANEL_LEFT, SIZE.0 - PANEL_LEFT), &crop(b, PANEL_LEFT, SIZE.0 - PANEL_LEFT), 8).0
    };

    // The panel covers the right of the screenshot (screenshots show what the window shows) and
    // nothing left of it.
    assert!(panel_part(&before, &panel) > 20.0, "the panel is not in the screenshot");
    assert!(image_part(&before, &panel) < 0.5, "opening the panel changed the image beside it");
    let floor = |img: &image::RgbImage| luminance(img, 0, 250, 300, 100);
    let (l0, l1) = (floor(&panel), floor(&brighter));
    println!("floor luminance: exposure 1.0 {l0:.1}, 1.5 {l1:.1}");
    assert!(l1 > l0 + 8.0, "exposure 1.5 should brighten the floor ({l0:.1} -> {l1:.1})");
    let (still, flown) = (image_part(&brighter, &typed), image_part(&typed, &moved));
    println!("W while the slider has the keys: {still:.3}; W after Esc: {flown:.3}");
    assert!(still < 0.5, "W reached the camera while the panel had the keyboard ({still:.3})");
    assert!(flown > 2.0, "after Esc, W should fly the camera forward ({flown:.3})");
    // Hidden: the panel is gone, the image (edit and camera) is as it was.
    assert!(panel_part(&moved, &hidden) > 20.0, "the panel should be gone once hidden");
    assert!(image_part(&moved, &hidden) < 0.5, "hiding the panel keeps the edit and the view");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The numbers after `key` in a `probe:` line.
fn field(line: &str, key: &str, n: usize) -> Vec<f32> {
    let words: Vec<&str> = line.split_whitespace().collect();
    let at = words.iter().position(|w| *w == key).unwrap_or_else(|| panic!("no {key} in {line}"));
    words[at + 1..at + 1 + n].iter().map(|w| w.parse().unwrap()).collect()
}

#[test]
fn a_click_selects_the_object_under_it_and_freezes_the_probe_on_known_floor_values() {
    let x = Xvfb::start();
    let dir = temp_dir("wb-probe");
    let scene = write_scene(&dir);
    let (px, py) = (100u32, 300u32);
    // The floor first, then box_left (at the middle of its projected front face).
    let script = format!(
        "@3 key f1\n@5 mouse at {px} {py}\n@6 mouse left down\n@7 mouse left up\n@12 mouse at 205 170\n@13 mouse left down\n@14 mouse left up\n@18 quit\n"
    );
    let log = run(&x, &dir, &scene, &script);
    assert!(log.contains(&format!("selected: floor (pixel {px} {py})")), "{log}");
    assert!(log.contains("selected: box_left"), "{log}");
    let line =
        log.lines().find(|l| l.starts_with(&format!("probe: pixel {px} {py} "))).unwrap_or_else(|| panic!("{log}"));
    println!("{line}");

    let normal = field(line, "normal", 3);
    let albedo = field(line, "albedo", 3);
    let world = field(line, "world", 3);
    let distance = field(line, "distance", 1)[0];
    assert!((normal[1] - 1.0).abs() < 0.01 && normal[0].abs() < 0.01 && normal[2].abs() < 0.01, "normal {normal:?}");
    for (got, want) in albedo.iter().zip(FLOOR_ALBEDO) {
        // The target is 8-bit sRGB: within a step of the material's linear albedo.
        assert!((got - want).abs() < 0.006, "albedo {albedo:?}, the material says {FLOOR_ALBEDO:?}");
    }
    assert!((field(line, "roughness", 1)[0] - 0.7).abs() < 0.01 && field(line, "metallic", 1)[0] == 0.0, "{line}");

    // Independently of the depth buffer: the pixel's ray from the camera against the plane y = 0.
    let camera = piazza::render::CameraView::look_at(glam::Vec3::from(CAMERA), glam::Vec3::ZERO, 50.0);
    let inverse = camera.view_projection(SIZE.0 as f32 / SIZE.1 as f32).inverse();
    let ndc =
        glam::Vec2::new((px as f32 + 0.5) / SIZE.0 as f32 * 2.0 - 1.0, 1.0 - (py as f32 + 0.5) / SIZE.1 as f32 * 2.0);
    let unproject = |z: f32| inverse.project_point3(ndc.extend(z));
    let (near, through) = (unproject(1.0), unproject(0.5));
    let direction = (through - near).normalize();
    let hit = near + direction * (-near.y / direction.y);
    let probed = glam::Vec3::from_slice(&world);
    println!("probe world {probed}, ray-plane {hit}");
    assert!(probed.distance(hit) < 0.02, "probe world {probed} vs ray-plane {hit}");
    assert!((distance - hit.distance(glam::Vec3::from(CAMERA))).abs() < 0.02, "distance {distance}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_dragged_split_shows_ssao_on_the_left_and_off_on_the_right_like_headless_renders() {
    let x = Xvfb::start();
    let dir = temp_dir("wb-split");
    let scene = write_scene(&dir);
    let shot = dir.join("split.png");
    // Tick "A/B split", drag its line from the middle (320) to 300, hide the panel to see the
    // whole image, take the screenshot.
    let script = format!(
        "@3 key f1\n@6 mouse at 413 56\n@7 mouse left down\n@8 mouse left up\n@12 mouse at 320 180\n@13 mouse left down\n@14 mouse at 310 180\n@15 mouse at 300 180\n@16 mouse left up\n@20 key f1\n@24 screenshot {}\n@25 quit\n",
        shot.display()
    );
    run(&x, &dir, &scene, &script);
    let viewer = open_rgb(&shot);
    let scene = scene.to_str().unwrap();
    let with = headless_render(scene, SIZE, &[], &dir.join("ssao.png"));
    let without = headless_render(scene, SIZE, &["--no-ssao"], &dir.join("no-ssao.png"));
    let (left, right) = ((0, 290), (310, SIZE.0 - 310));
    let compare =
        |a: &image::RgbImage, b: &image::RgbImage, (x0, w): (u32, u32)| difference(&crop(a, x0, w), &crop(b, x0, w), 8);
    // Each half must tell the two renders apart, or the comparison below would prove nothing.
    for (name, half) in [("left", left), ("right", right)] {
        let (_, share) = compare(&with, &without, half);
        assert!(share > 0.003, "SSAO changes too little of the {name} half ({:.3}%)", share * 100.0);
    }
    let (mean_l, share_l) = compare(&viewer, &with, left);
    let (mean_r, share_r) = compare(&viewer, &without, right);
    println!(
        "left vs SSAO: mean {mean_l:.4}, {:.3}% off; right vs no SSAO: mean {mean_r:.4}, {:.3}% off",
        share_l * 100.0,
        share_r * 100.0
    );
    assert!(mean_l < 0.5 && share_l < 0.002, "left half vs the SSAO render: mean {mean_l:.3}, {:.3}%", share_l * 100.0);
    assert!(
        mean_r < 0.5 && share_r < 0.002,
        "right half vs the no-SSAO render: mean {mean_r:.3}, {:.3}%",
        share_r * 100.0
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Keyboard only: from F1's focus on exposure, Tab walks every widget of the panel in order; the
/// panel scrolls to each newly focused one (egui alone leaves it out of sight). Tab 36 is
/// box_left in the Scene section's tree (Space selects it; the Frame graph section's header,
/// between Passes and Probe, is one of the 36), 15 more the metallic slider of its
/// material, whose Right arrow raises it; F1 twice and Shift+Tab walk back up to Save.
#[test]
fn keyboard_only_reaches_the_scene_section_edits_a_material_and_saves() {
    let x = Xvfb::start();
    let dir = temp_dir("wb-keyboard");
    let scene = write_scene(&dir);
    let shot = |n: &str| dir.join(n);
    let mut script = format!("@3 key f1\n@5 screenshot {}\n", shot("opened.png").display());
    let mut frame = 6;
    // `n` presses of `key`, one a frame.
    let keys = |key: &str, n: usize, frame: &mut u32, script: &mut String| {
        for _ in 0..n {
            script.push_str(&format!("@{frame} key {key}\n"));
            *frame += 1;
        }
    };
    keys("tab", 36, &mut frame, &mut script);
    frame += 2;
    keys("space", 1, &mut frame, &mut script);
    keys("tab", 15, &mut frame, &mut script);
    // Pauses, as a person makes: a widget takes its keys (a slider the arrows, a button Space)
    // from the frame after it took the focus; before that egui moves the focus with arrows too.
    frame += 2;
    keys("right", 40, &mut frame, &mut script);
    frame += 3;
    script.push_str(&format!("@{frame} screenshot {}\n", shot("edited.png").display()));
    frame += 1;
    // F1 twice: the panel reopens with the focus on exposure (scrolled back up to it); four
    // Shift+Tabs walk back over the Parameters and A/B headers and the split's checkbox to Save.
    keys("f1", 2, &mut frame, &mut script);
    frame += 2;
    keys("shift down", 1, &mut frame, &mut script);
    keys("tab", 4, &mut frame, &mut script);
    keys("shift up", 1, &mut frame, &mut script);
    frame += 2;
    keys("space", 1, &mut frame, &mut script);
    script.push_str(&format!("@{} quit\n", frame + 3));
    let log = run(&x, &dir, &scene, &script);
    let saved_path = dir.join("bench.edited.jsonc");
    assert!(log.contains(&format!("saved: {}", saved_path.display())), "Save was not reached by Tab:\n{log}");
    let saved = std::fs::read_to_string(&saved_path).unwrap();
    let metallic = saved_material(&saved, "red")["metallic"].as_f64().unwrap_or_else(|| panic!("{saved}"));
    println!("saved red metallic {metallic:.3}");
    assert!(metallic > 0.3 && metallic < 1.0, "40 presses of Right on the metallic slider: {metallic} (was 0)");

    // The panel followed the focus down to the material (it no longer shows its top), and the
    // box changed as metallic rose.
    let (opened, edited) = (open_rgb(&shot("opened.png")), open_rgb(&shot("edited.png")));
    let panel = |img: &image::RgbImage| crop(img, PANEL_LEFT, SIZE.0 - PANEL_LEFT);
    let (scrolled, _) = difference(&panel(&opened), &panel(&edited), 8);
    let box_part = |img: &image::RgbImage| image::imageops::crop_imm(img, 190, 120, 60, 65).to_image();
    let (box_change, _) = difference(&box_part(&opened), &box_part(&edited), 8);
    println!("panel changed by {scrolled:.1}, the box by {box_change:.1}");
    assert!(scrolled > 10.0, "the panel did not scroll to the focused widget ({scrolled:.1})");
    assert!(box_change > 3.0, "raising metallic did not change the box ({box_change:.1})");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A loaded machine's slow frames, made certain: the Save button's press and release straddle a
/// 1.5 s stall of the wall clock with no frames drawn (a simulated minimise), longer than egui's
/// 0.8 s for a click. Scripts count in frames, and so does egui under a script, so it stays a
/// click. (With egui on the wall clock it became a long press: no save; the A/B test's checkbox
/// failed so under load, and its drag then turned the camera.)
#[test]
fn a_scripted_click_stays_a_click_when_the_wall_clock_stalls_between_press_and_release() {
    let x = Xvfb::start();
    let dir = temp_dir("wb-stall");
    let scene = write_scene(&dir);
    let script = "@3 key f1\n@6 mouse at 551 13\n@7 mouse left down\n@8 resize 0 0\n+1500 resize 640 360\n\
                  @10 mouse left up\n@14 quit\n";
    let log = run(&x, &dir, &scene, script);
    assert!(log.contains("script: minimised"), "{log}");
    let saved = dir.join("bench.edited.jsonc");
    assert!(log.contains(&format!("saved: {}", saved.display())), "the click was not taken as a click:\n{log}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn save_writes_new_files_beside_the_scene_that_render_as_the_edited_viewer() {
    let x = Xvfb::start();
    let dir = temp_dir("wb-save");
    let scene = write_scene(&dir);
    let shot = dir.join("viewer.png");
    // Exposure 1.5 by keyboard, Save (the button beside the heading) twice, hide, screenshot.
    let script = format!(
        "@3 key f1\n{}@12 mouse at 551 13\n@13 mouse left down\n@14 mouse left up\n@16 mouse left down\n@17 mouse left up\n@19 key f1\n@23 screenshot {}\n@24 quit\n",
        (0..5).map(|i| format!("@{} key right\n", 5 + i)).collect::<String>(),
        shot.display()
    );
    let log = run(&x, &dir, &scene, &script);
    let (first, second) = (dir.join("bench.edited.jsonc"), dir.join("bench.edited-1.jsonc"));
    assert!(log.contains(&format!("saved: {}", first.display())), "{log}");
    assert!(log.contains(&format!("saved: {}", second.display())), "a second save takes a new name:\n{log}");
    assert_eq!(std::fs::read_to_string(&scene).unwrap(), SCENE, "the original is never overwritten");
    let saved = std::fs::read_to_string(&first).unwrap();
    assert!(saved.starts_with("// Saved by the piazza workbench from bench.jsonc"), "{saved}");
    assert!(saved.contains("\"exposure\": 1.5"), "{saved}");

    let viewer = open_rgb(&shot);
    let reloaded = headless_render(first.to_str().unwrap(), SIZE, &[], &dir.join("reloaded.png"));
    let original = headless_render(scene.to_str().unwrap(), SIZE, &[], &dir.join("original.png"));
    let (mean, share) = difference(&viewer, &reloaded, 8);
    println!("viewer after the edit vs the saved file: mean {mean:.4}, {:.3}% off", share * 100.0);
    assert!(mean < 0.5 && share < 0.002, "the saved file renders as the viewer did (mean {mean:.3})");
    let (mean_original, _) = difference(&viewer, &original, 8);
    assert!(mean_original > 3.0, "and not as the original did ({mean_original:.3})");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_panel_scales_with_the_window_scale_factor() {
    let x = Xvfb::start();
    let dir = temp_dir("wb-scale");
    let scene = write_scene(&dir);
    let (one, two) = (dir.join("scale1.png"), dir.join("scale2.png"));
    let size = format!("{}x{}", SIZE.0, SIZE.1);
    for (factor, shot) in [("1", &one), ("2", &two)] {
        let script = dir.join(format!("script{factor}.txt"));
        std::fs::write(&script, format!("@3 key f1\n@6 screenshot {}\n@7 quit\n", shot.display())).unwrap();
        let args = [
            scene.to_str().unwrap(),
            "--validation",
            "--size",
            &size,
            "--paused",
            "--input-script",
            script.to_str().unwrap(),
        ];
        // winit's X11 backend takes the scale factor from this variable when it is set.
        let viewer = Viewer::start_with_env(&x, &args, &[("WINIT_X11_SCALE_FACTOR", factor)]);
        let (ok, log) = viewer.finish(LONG);
        assert!(ok && log.contains("validation: 0 errors"), "{log}");
    }
    // Where the panel's background (egui's dark grey 27) begins, the leftmost over a few rows.
    let edge = |img: &image::RgbImage| {
        (300..340)
            .step_by(10)
            .filter_map(|y| (0..SIZE.0).find(|&x| img.get_pixel(x, y).0.iter().all(|&c| c.abs_diff(27) <= 3)))
            .min()
            .unwrap_or(SIZE.0)
    };
    let (e1, e2) = (edge(&open_rgb(&one)), edge(&open_rgb(&two)));
    let (w1, w2) = (SIZE.0 - e1, SIZE.0 - e2);
    println!("panel width: scale 1 {w1} px, scale 2 {w2} px");
    // About PANEL_WIDTH (260) points of background at scale 1, then twice that.
    assert!((240..=290).contains(&w1), "at scale 1 the panel is {w1} px wide");
    assert!(w2.abs_diff(2 * w1) <= 6, "at scale 2 it is twice as wide ({w1} -> {w2} px)");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The `material` object of a saved scene (its comment line first).
fn saved_material(saved: &str, material: &str) -> serde_json::Value {
    let body = saved.split_once('\n').map_or(saved, |(_, rest)| rest);
    let root: serde_json::Value = serde_json::from_str(body).unwrap_or_else(|e| panic!("{e}:\n{saved}"));
    root["materials"][material].clone()
}

#[test]
fn a_selected_objects_material_edited_in_the_scene_section_changes_the_image_and_is_saved() {
    let x = Xvfb::start();
    let dir = temp_dir("wb-material");
    let scene = write_scene(&dir);
    let shot = |n: &str| dir.join(n);
    // Select box_left by clicking it. The wheel over the panel scrolls it to its end, where the
    // Scene section shows the box's material "red": a click on the roughness slider's rail sets
    // 0.7; the base colour button opens egui's colour picker, a click on its hue bar at two
    // thirds turns the colour blue, a click on the box closes the picker. The wheel back up,
    // Save (the button beside the heading), F1 hides the panel, screenshot. (Positions are
    // egui's layout of this scene at 640x360, scale factor 1.)
    let script = format!(
        "@3 key f1\n@5 mouse at 205 170\n@6 mouse left down\n@7 mouse left up\n@9 screenshot {}\n\
         @10 mouse at 500 200\n@11 wheel -40\n\
         @21 mouse at 460 284\n@22 mouse left down\n@23 mouse left up\n\
         @25 mouse at 497 262\n@26 mouse left down\n@27 mouse left up\n\
         @31 mouse at 543 345\n@32 mouse left down\n@33 mouse left up\n\
         @37 mouse at 205 170\n@38 mouse left down\n@39 mouse left up\n@42 screenshot {}\n\
         @43 mouse at 500 200\n@44 wheel 40\n@53 mouse at 551 13\n@54 mouse left down\n@55 mouse left up\n\
         @57 key f1\n@61 screenshot {}\n@62 quit\n",
        shot("selected.png").display(),
        shot("edited.png").display(),
        shot("viewer.png").display(),
    );
    let log = run(&x, &dir, &scene, &script);
    assert!(log.contains("selected: box_left"), "{log}");
    let saved_path = dir.join("bench.edited.jsonc");
    assert!(log.contains(&format!("saved: {}", saved_path.display())), "{log}");

    // The box (left of the panel) turned from red to blue in the viewer; the floor did not change.
    let (selected, edited) = (open_rgb(&shot("selected.png")), open_rgb(&shot("edited.png")));
    let box_rgb = |img: &image::RgbImage| mean_rgb(img, 190, 120, 60, 65);
    let (before, after) = (box_rgb(&selected), box_rgb(&edited));
    println!("the box's mean sRGB: before {before:.0?}, after {after:.0?}");
    assert!(before[0] > 2.0 * before[2], "the box should start red: {before:?}");
    assert!(after[2] > 2.0 * after[0], "the box should be blue after the edit: {after:?}");
    let floor_part = |img: &image::RgbImage| image::imageops::crop_imm(img, 0, 250, 300, 100).to_image();
    let (floor_change, _) = difference(&floor_part(&selected), &floor_part(&edited), 8);
    assert!(floor_change < 0.5, "the edit reached the floor ({floor_change:.3})");

    // Save wrote the edited factors into the red material (inline in the scene) and left the
    // floor's alone; the original is untouched.
    assert_eq!(std::fs::read_to_string(&scene).unwrap(), SCENE, "the original is never overwritten");
    let saved = std::fs::read_to_string(&saved_path).unwrap();
    let red = saved_material(&saved, "red");
    println!("saved red: {red}");
    let roughness = red["roughness"].as_f64().unwrap_or_else(|| panic!("{saved}"));
    assert!((roughness - 0.7).abs() < 0.05, "roughness {roughness} (was 0.4)");
    let albedo: Vec<f64> = red["albedo"].as_array().unwrap().iter().filter_map(|v| v.as_f64()).collect();
    assert!(albedo[2] > 0.5 && albedo[0] < 0.15 && albedo[1] < 0.15, "albedo {albedo:?} (was red)");
    let floor = saved_material(&saved, "floor");
    assert_eq!((floor["roughness"].as_f64(), floor["albedo"][0].as_f64()), (Some(0.7), Some(0.5)), "{saved}");

    // A headless render of the saved file is what the edited viewer showed, not the original.
    let viewer = open_rgb(&shot("viewer.png"));
    let reloaded = headless_render(saved_path.to_str().unwrap(), SIZE, &[], &dir.join("reloaded.png"));
    let original = headless_render(scene.to_str().unwrap(), SIZE, &[], &dir.join("original.png"));
    let (mean, share) = difference(&viewer, &reloaded, 8);
    println!("viewer after the edit vs the saved file: mean {mean:.4}, {:.3}% off", share * 100.0);
    assert!(mean < 0.5 && share < 0.002, "the saved file renders as the viewer did (mean {mean:.3})");
    let (mean_original, _) = difference(&viewer, &original, 8);
    assert!(mean_original > 3.0, "and not as the original did ({mean_original:.3})");
    let _ = std::fs::remove_dir_all(&dir);
}
