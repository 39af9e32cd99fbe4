//! The viewer under Xvfb, launched as a process (winit allows one event loop per process), with
//! validation on: screenshots against headless renders and the window's own pixels, resizes down
//! to 16x9 and a simulated minimise (with its CPU time), scene, material and shader hot reload, and the
//! README's controls table against the code's key map.

#[path = "viewer/harness.rs"]
mod harness;

use harness::{cpu_seconds, difference, headless_render, mean_rgb, open_rgb, save, temp_dir, Viewer, Xvfb};
use std::time::{Duration, Instant};

const SCENE: &str = "scenes/piazza.jsonc";
const LONG: Duration = Duration::from_secs(120);

fn assert_clean_exit(viewer: Viewer) {
    let (ok, log) = viewer.finish(LONG);
    assert!(ok, "the viewer failed:\n{log}");
    assert!(log.contains("validation: 0 errors"), "validation errors or no summary:\n{log}");
}

#[test]
fn viewer_presents_frames_and_closes_cleanly_under_validation() {
    let x = Xvfb::start();
    let viewer = Viewer::start(&x, &["--validation", "--size", "160x90", "--max-frames", "20"]);
    assert_clean_exit(viewer);
}

#[test]
fn screenshot_with_time_paused_matches_a_headless_render_and_the_window() {
    let x = Xvfb::start();
    let dir = temp_dir("match");
    let shot = dir.join("viewer.png");
    let shot_arg = shot.to_str().unwrap();
    let mut viewer = Viewer::start(
        &x,
        &[
            SCENE,
            "--validation",
            "--size",
            "320x180",
            "--paused",
            "--screenshot-at",
            "5",
            "--screenshot-path",
            shot_arg,
        ]
        .into_iter()
        .chain(["--input-script", "-"])
        .collect::<Vec<_>>(),
    );
    viewer.wait_for("screenshot: wrote", LONG);
    // Time is paused and nothing moves, so the window shows the screenshot's frame: capture the
    // swapchain's BGRA pixels as X holds them to check the present path's channel order too.
    std::thread::sleep(Duration::from_millis(300));
    let screen = x.capture(&dir.join("screen.png"));
    viewer.send("+0 quit");
    assert_clean_exit(viewer);

    let viewer_img = open_rgb(&shot);
    assert_eq!(viewer_img.dimensions(), (320, 180), "the screenshot has the window's size");
    let headless = headless_render(SCENE, (320, 180), &[], &dir.join("headless.png"));
    let (mean, share) = difference(&viewer_img, &headless, 8);
    println!("viewer vs headless: mean {mean:.4}, {:.3}% of pixels off by > 8", share * 100.0);
    assert!(mean < 0.5 && share < 0.002, "viewer vs headless: mean {mean:.3}, {:.3}% of pixels off", share * 100.0);

    // Without a window manager the window sits at the screen's top-left corner.
    let window = image::imageops::crop_imm(&screen, 0, 0, 320, 180).to_image();
    let (mean, share) = difference(&viewer_img, &window, 8);
    println!("screenshot vs window: mean {mean:.4}, {:.3}% of pixels off by > 8", share * 100.0);
    assert!(mean < 0.5 && share < 0.002, "screenshot vs window: mean {mean:.3}, {:.3}% off", share * 100.0);
    let sky = mean_rgb(&window, 0, 0, 320, 10);
    assert!(sky[2] > sky[0] + 20.0, "the sky is blue in the window (red and blue not swapped): {sky:?}");
    let _ = std::fs::remove_dir_all(&dir); // kept when a test fails, for a look
}

#[test]
fn resizes_down_to_tiny_and_a_minimise_keep_showing_the_scene_without_busy_waiting() {
    let x = Xvfb::start();
    let dir = temp_dir("resize");
    let sizes = [(240u32, 135u32), (16, 9), (300, 170)];
    let shot = |i: usize| dir.join(format!("shot{i}.png"));
    let script = format!(
        "@3 resize {} {}\n@8 screenshot {}\n@9 resize {} {}\n@14 screenshot {}\n\
         @15 resize 0 0\n+2500 resize {} {}\n@20 screenshot {}\n@21 quit\n",
        sizes[0].0,
        sizes[0].1,
        shot(0).display(),
        sizes[1].0,
        sizes[1].1,
        shot(1).display(),
        sizes[2].0,
        sizes[2].1,
        shot(2).display()
    );
    let script_path = dir.join("script.txt");
    std::fs::write(&script_path, script).unwrap();
    let mut viewer = Viewer::start(
        &x,
        &[SCENE, "--validation", "--size", "320x180", "--paused", "--input-script", script_path.to_str().unwrap()],
    );
    viewer.wait_for("script: minimised", LONG);
    // The script restores the window 2.5 s after minimising; measure 1.5 s inside that.
    std::thread::sleep(Duration::from_millis(200));
    let (cpu0, t0) = (cpu_seconds(viewer.pid()), Instant::now());
    std::thread::sleep(Duration::from_millis(1500));
    let (cpu, wall) = (cpu_seconds(viewer.pid()) - cpu0, t0.elapsed().as_secs_f64());
    assert_clean_exit(viewer);
    println!("minimised: {cpu:.3} s CPU in {wall:.2} s");
    assert!(cpu < 0.1 * wall, "minimised, the viewer used {cpu:.2} s of CPU in {wall:.2} s (a busy loop?)");

    for (i, &size) in sizes.iter().enumerate() {
        let img = open_rgb(&shot(i));
        assert_eq!(img.dimensions(), size, "screenshot {i} has the new window size");
        let headless = headless_render(SCENE, size, &[], &dir.join(format!("headless{i}.png")));
        let (mean, share) = difference(&img, &headless, 8);
        println!("{size:?}: mean {mean:.4}, {:.3}% of pixels off by > 8", share * 100.0);
        // A stale or wrongly sized target after a resize shows as a large difference.
        assert!(mean < 1.0 && share < 0.01, "{size:?}: mean {mean:.3}, {:.2}% of pixels off", share * 100.0);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The frame number in a viewer line ending `(... frame N)`.
fn frame_of(line: &str) -> u64 {
    let tail = &line[line.rfind("frame ").unwrap_or_else(|| panic!("no frame in {line:?}")) + 6..];
    tail.trim_end_matches(')').parse().unwrap()
}

/// Copies the viewer fixture scene (`tests/data/viewer`: a flat-sky piazza of built-in meshes)
/// and its material file into `dir`; returns the scene's path and the texts of both files.
fn copy_scene(dir: &std::path::Path) -> (std::path::PathBuf, String, String) {
    std::fs::create_dir_all(dir.join("materials")).unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/viewer");
    let original = std::fs::read_to_string(root.join("piazza.jsonc")).unwrap();
    let stone = std::fs::read_to_string(root.join("materials/stone.json")).unwrap();
    let scene = dir.join("piazza.jsonc");
    std::fs::write(&scene, &original).unwrap();
    std::fs::write(dir.join("materials/stone.json"), &stone).unwrap();
    (scene, original, stone)
}

#[test]
fn c_cycles_through_the_scene_cameras_and_wraps_around() {
    let x = Xvfb::start();
    let dir = temp_dir("cameras");
    let (scene, original, _) = copy_scene(&dir);
    let anchor = "    { \"name\": \"ground\"";
    let high =
        "    { \"name\": \"high\", \"position\": [9, 11, 9], \"look_at\": [0, 0, 0], \"camera\": { \"fov\": 45 } },\n";
    assert!(original.contains(anchor));
    std::fs::write(&scene, original.replacen(anchor, &format!("{high}{anchor}"), 1)).unwrap();
    let scene = scene.to_str().unwrap();
    let shot = |name: &str| dir.join(format!("{name}.png"));
    let script = format!(
        "@3 key c\n@5 screenshot {}\n@6 key c\n@8 screenshot {}\n@9 quit\n",
        shot("high").display(),
        shot("back").display()
    );
    std::fs::write(dir.join("script.txt"), script).unwrap();
    let script_path = dir.join("script.txt");
    let args = [scene, "--validation", "--size", "160x90", "--paused", "--input-script", script_path.to_str().unwrap()];
    assert_clean_exit(Viewer::start(&x, &args));
    for (name, extra) in [("high", &["--camera", "high"][..]), ("back", &[][..])] {
        let headless = headless_render(scene, (160, 90), extra, &dir.join(format!("{name}.headless.png")));
        let (mean, share) = difference(&open_rgb(&shot(name)), &headless, 8);
        println!("camera {name}: mean {mean:.4}, {:.3}% of pixels off by > 8", share * 100.0);
        assert!(mean < 0.5 && share < 0.005, "{name}: the viewer does not show that camera (mean {mean:.3})");
    }
    let (mean, _) = difference(&open_rgb(&shot("high")), &open_rgb(&shot("back")), 8);
    assert!(mean > 5.0, "the two cameras see the same picture (mean difference {mean:.2})");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn editing_the_scene_or_a_material_reloads_it_and_a_broken_edit_keeps_the_old_image() {
    let x = Xvfb::start();
    let dir = temp_dir("reload");
    let (scene, original, stone) = copy_scene(&dir);
    let shot = |name: &str| dir.join(format!("{name}.png"));
    let mut viewer = Viewer::start(
        &x,
        &[scene.to_str().unwrap(), "--validation", "--size", "160x90", "--paused", "--input-script", "-"],
    );
    let screenshot = |viewer: &mut Viewer, name: &str| {
        viewer.send(&format!("+0 screenshot {}", shot(name).display()));
        let line = viewer.wait_for(&format!("{name}.png"), LONG);
        (open_rgb(&shot(name)), frame_of(&line))
    };
    let (before, _) = screenshot(&mut viewer, "before");

    // A red sky: the reload is seen within a second or so, and the frames after it show it.
    let red_sky = original.replace("\"sky_color\": [0.35, 0.45, 0.65]", "\"sky_color\": [0.9, 0.1, 0.1]");
    assert_ne!(red_sky, original);
    let edited = Instant::now();
    save(&scene, &red_sky);
    let reloaded = frame_of(&viewer.wait_for("reloaded", Duration::from_secs(10)));
    let noticed = edited.elapsed();
    let (red, frame) = screenshot(&mut viewer, "red");
    println!("reload seen {noticed:?} after the edit at frame {reloaded}; first screenshot after: frame {frame}");
    assert!(noticed < Duration::from_secs(3), "the edit took {noticed:?} to reload");
    // Polling runs on wall time, so the bound is in time (a poll and a settle, ~0.5 s); the
    // frame count until then depends on the frame rate. From the reload on, every frame is new.
    assert!(frame > reloaded, "the screenshot of frame {frame} predates the reload at frame {reloaded}");
    let (sky_before, sky_red) = (mean_rgb(&before, 0, 0, 160, 6), mean_rgb(&red, 0, 0, 160, 6));
    assert!(sky_red[0] > sky_red[2] + 40.0 && sky_before[2] > sky_before[0], "sky {sky_before:?} -> {sky_red:?}");

    // A syntax error: the error names file:line:col and the red-sky image stays.
    save(&scene, &red_sky.replacen("\"name\": \"Piazza\",", "\"name\": \"Piazza\"", 1));
    let error = viewer.wait_for("reload failed", Duration::from_secs(10));
    assert!(error.contains("piazza.jsonc:"), "the error names the file and position: {error}");
    let (kept, _) = screenshot(&mut viewer, "kept");
    let (mean, _) = difference(&red, &kept, 8);
    assert!(mean < 0.01, "a broken edit changed the image (mean difference {mean:.3})");

    // Fixing the scene and turning the stone green in one save reloads both.
    save(&dir.join("materials/stone.json"), &stone.replace("[0.62, 0.52, 0.40]", "[0.05, 0.9, 0.05]"));
    save(&scene, &red_sky);
    viewer.wait_for("reloaded", Duration::from_secs(10));
    let (green, _) = screenshot(&mut viewer, "green");
    let greenish = |img: &image::RgbImage| img.pixels().filter(|p| p[1] > p[0].saturating_add(40)).count();
    assert!(greenish(&green) > 50 + greenish(&red), "stone turned green: {} -> {}", greenish(&red), greenish(&green));
    viewer.send("+0 quit");
    assert_clean_exit(viewer);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The mean absolute difference, in 8-bit levels, between `b` and `a` with red and blue swapped.
fn swapped_difference(a: &image::RgbImage, b: &image::RgbImage) -> f64 {
    let swapped = image::RgbImage::from_fn(a.width(), a.height(), |x, y| {
        let p = a.get_pixel(x, y);
        image::Rgb([p[2], p[1], p[0]])
    });
    difference(&swapped, b, 255).0
}

/// The rows below `y0`, where the HUD's panel (top-left) never reaches at this size.
fn below(img: &image::RgbImage, y0: u32) -> image::RgbImage {
    image::imageops::crop_imm(img, 0, y0, img.width(), img.height() - y0).to_image()
}

#[test]
fn editing_a_shader_rebuilds_its_pipeline_and_a_syntax_error_keeps_the_image_and_shows_the_error() {
    let x = Xvfb::start();
    let dir = temp_dir("shaders");
    let (scene, _, _) = copy_scene(&dir);
    let glsl = dir.join("glsl");
    piazza::testing::copy_tree(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl"), &glsl).unwrap();
    let shot = |name: &str| dir.join(format!("{name}.png"));
    let args = [scene.to_str().unwrap(), "--validation", "--size", "320x180", "--paused"];
    let mut viewer =
        Viewer::start(&x, &[&args[..], &["--shaders", glsl.to_str().unwrap(), "--input-script", "-"]].concat());
    viewer.wait_for("shaders: hot reload on", LONG);
    let screenshot = |viewer: &mut Viewer, name: &str| {
        viewer.send(&format!("+0 screenshot {}", shot(name).display()));
        let line = viewer.wait_for(&format!("{name}.png"), LONG);
        (open_rgb(&shot(name)), frame_of(&line))
    };
    let (before, _) = screenshot(&mut viewer, "before");

    // The composite swaps red and blue: seen within a poll and a settle, one pipeline rebuilt.
    let tonemap = glsl.join("post/tonemap.frag");
    let original = std::fs::read_to_string(&tonemap).unwrap();
    let line = "    out_color = vec4(tonemap(color * frame.exposure.x, tonemap_operator()), alpha);\n";
    assert!(original.contains(line), "the test's anchor line is in tonemap.frag");
    let swapped = original.replace(line, &format!("{line}    out_color.rgb = out_color.bgr;\n"));
    let edited = Instant::now();
    save(&tonemap, &swapped);
    let report = viewer.wait_for("shaders: recompiled", Duration::from_secs(20));
    let noticed = edited.elapsed();
    println!("{report} ({noticed:?} after the save)");
    assert!(
        report.contains(
            "rebuilt 4 pipeline(s) (tonemap geometry, tonemap sky, tonemap composite geometry, tonemap composite sky)"
        ),
        "only the tonemap pass's four pipelines (LDR, and HDR for bloom; geometry's pixels and the sky's) run \
         tonemap.frag: {report}"
    );
    assert!(noticed < Duration::from_secs(5), "the edit took {noticed:?} to reload");
    let (after, frame) = screenshot(&mut viewer, "swapped");
    assert!(frame > frame_of(&report), "the screenshot predates the reload");
    let d = swapped_difference(&before, &after);
    assert!(d < 1.0, "the viewer does not show red and blue swapped ({d:.2} levels off)");
    assert!(difference(&before, &after, 8).0 > 5.0, "the swap shows (the sky is blue)");

    // A syntax error: the message names file and line, on stderr and on screen; the scene stays.
    save(&tonemap, &swapped.replace("out_color.rgb = out_color.bgr;", "out_color.rgb = out_color.bgr"));
    let error = viewer.wait_for("shader error", Duration::from_secs(20));
    assert!(error.contains(&format!("{}:", tonemap.display())) && error.contains("error"), "{error}");
    let (broken, _) = screenshot(&mut viewer, "broken");
    let kept = difference(&below(&after, 90), &below(&broken, 90), 8).0;
    assert!(kept < 0.01, "a broken shader changed the image ({kept:.3} levels)");
    let panel = difference(&after, &broken, 8).0;
    assert!(panel > 0.5, "the error is not on screen ({panel:.3} levels of change)");

    // Fixing it (back to the original) brings the first picture back and clears the error.
    save(&tonemap, &original);
    viewer.wait_for("shaders: recompiled", Duration::from_secs(20));
    let (fixed, _) = screenshot(&mut viewer, "fixed");
    let back = difference(&before, &fixed, 8).0;
    assert!(back < 0.01, "the fixed shader does not draw the first picture ({back:.3} levels)");
    viewer.send("+0 quit");
    assert_clean_exit(viewer);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_readme_controls_table_is_the_code_key_map() {
    let readme = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let (begin, end) = ("<!-- controls:begin -->\n", "<!-- controls:end -->");
    let start = readme.find(begin).expect("README has a controls:begin marker") + begin.len();
    let stop = readme[start..].find(end).expect("README has a controls:end marker") + start;
    let expected = piazza::app::keymap::markdown_table();
    if std::env::var_os("PIAZZA_BLESS").is_some() && readme[start..stop] != expected {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md");
        std::fs::write(path, format!("{}{expected}{}", &readme[..start], &readme[stop..])).unwrap();
        return;
    }
    assert_eq!(&readme[start..stop], expected, "README controls table is stale; it should read:\n{expected}");
}

#[test]
fn the_ssao_key_turns_ssao_off_like_the_no_ssao_flag() {
    let x = Xvfb::start();
    let dir = temp_dir("toggles");
    let (scene, _, _) = copy_scene(&dir);
    let scene = scene.to_str().unwrap();
    let shot = dir.join("no-ssao.png");
    let script = format!("@3 key 1\n@5 screenshot {}\n@6 quit\n", shot.display());
    std::fs::write(dir.join("script.txt"), script).unwrap();
    let script_path = dir.join("script.txt");
    let args = [scene, "--validation", "--size", "160x90", "--paused", "--input-script", script_path.to_str().unwrap()];
    assert_clean_exit(Viewer::start(&x, &args));
    let off = headless_render(scene, (160, 90), &["--no-ssao"], &dir.join("off.headless.png"));
    let on = headless_render(scene, (160, 90), &[], &dir.join("on.headless.png"));
    let (mean_off, _) = difference(&open_rgb(&shot), &off, 8);
    let (mean_on, _) = difference(&open_rgb(&shot), &on, 8);
    assert!(mean_off < 0.5, "the viewer with SSAO toggled off should match --no-ssao (mean {mean_off:.3})");
    assert!(mean_on > mean_off, "and differ from the render with SSAO ({mean_on:.3} vs {mean_off:.3})");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A frame that fails in the window (an injected fault, mid-pass and at submit) is reported
/// once, presents a black frame, and the next frames are the scene again: no hang on the
/// swapchain semaphore or the slot's fence, validation clean.
#[test]
fn a_failed_frame_in_the_window_is_reported_and_the_next_frames_draw_the_scene() {
    let x = Xvfb::start();
    let dir = temp_dir("fault");
    let shot = dir.join("after.png");
    let mut viewer =
        Viewer::start(&x, &[SCENE, "--validation", "--size", "320x180", "--paused", "--input-script", "-"]);
    viewer.send("@3 fault pass lighting");
    viewer.wait_for("failed: injected fault at Pass(\"lighting\")", LONG);
    viewer.send("+0 fault submit");
    viewer.wait_for("failed: injected fault at Submit", LONG);
    viewer.send(&format!("+200 screenshot {}", shot.display()));
    viewer.wait_for("screenshot: wrote", LONG);
    viewer.send("+0 quit");
    assert_clean_exit(viewer);
    let after = open_rgb(&shot);
    let headless = headless_render(SCENE, (320, 180), &[], &dir.join("headless.png"));
    let (mean, share) = difference(&after, &headless, 8);
    assert!(mean < 0.5 && share < 0.002, "after the failures: mean {mean:.3}, {:.3}% of pixels off", share * 100.0);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A model dropped on the window opens in its place, framed as a headless render frames it; a
/// file that does not load keeps the scene on screen and says why.
#[test]
fn a_dropped_model_opens_in_place_of_the_scene_and_a_broken_one_keeps_it() {
    let x = Xvfb::start();
    let dir = temp_dir("drop");
    let model = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/gltf/models/BoxTextured/glTF/BoxTextured.gltf");
    assert!(model.is_file(), "the test model is missing: {}", model.display());
    let broken = dir.join("broken.gltf");
    std::fs::write(&broken, "{\"asset\": {\"version\": \"2.0\"},, }").unwrap();
    let (before, opened, kept) = (dir.join("before.png"), dir.join("opened.png"), dir.join("kept.png"));
    let mut viewer =
        Viewer::start(&x, &[SCENE, "--validation", "--size", "320x180", "--paused", "--input-script", "-"]);
    viewer.send(&format!("@3 screenshot {}", before.display()));
    viewer.wait_for("screenshot: wrote", LONG);
    viewer.send(&format!("+0 drop {}", model.display()));
    viewer.wait_for(&format!("opened {}", model.display()), LONG);
    viewer.send(&format!("+200 screenshot {}", opened.display()));
    viewer.wait_for(&format!("wrote {}", opened.display()), LONG);
    viewer.send(&format!("+0 drop {}", broken.display()));
    viewer.wait_for("open failed, keeping", LONG);
    viewer.send(&format!("+200 screenshot {}", kept.display()));
    viewer.wait_for(&format!("wrote {}", kept.display()), LONG);
    viewer.send("+0 quit");
    let (ok, log) = viewer.finish(LONG);
    assert!(ok && log.contains("validation: 0 errors"), "{log}");
    assert!(log.contains(&format!("open failed, keeping {}", model.display())), "{log}");
    assert!(log.contains("broken.gltf"), "the error names the broken file:\n{log}");
    let headless = headless_render(model.to_str().unwrap(), (320, 180), &[], &dir.join("headless.png"));
    let (mean, share) = difference(&open_rgb(&opened), &headless, 8);
    assert!(mean < 0.5 && share < 0.002, "the dropped model against its headless render: mean {mean:.3}, {share:.4}");
    let (changed, _) = difference(&open_rgb(&before), &open_rgb(&opened), 8);
    assert!(changed > 5.0, "the scene was replaced (mean difference {changed:.2})");
    let (same, _) = difference(&open_rgb(&opened), &open_rgb(&kept), 8);
    assert!(same < 0.5, "the broken drop kept the model on screen ({same:.3})");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The scale dynamic resolution ended at, from the line the viewer prints when it closes.
fn final_scale(log: &str) -> f32 {
    let line = log.lines().find(|l| l.starts_with("dynamic resolution: scale")).unwrap_or_else(|| {
        panic!("the viewer did not say where dynamic resolution ended:\n{log}");
    });
    line["dynamic resolution: scale ".len()..].split_whitespace().next().unwrap().parse().unwrap()
}

/// The viewer's defaults (TAA, dynamic resolution): while the camera moves the render scale drops
/// to hold a frame rate this machine cannot reach at full resolution, and once the view is still
/// (time paused, the camera let go) it climbs back to 1.
#[test]
fn dynamic_resolution_drops_while_the_camera_moves_and_climbs_back_to_full_on_a_still_view() {
    let x = Xvfb::start();
    let dir = temp_dir("dynamic-resolution");
    // Orbiting the camera frame after frame from frame 2 to 40, then letting go at 40.
    let drag: String = (3..40).map(|f| format!("@{f} mouse move 6 0\n")).collect();
    let run = |quit_at: u32| {
        let script = dir.join(format!("script-{quit_at}.txt"));
        std::fs::write(&script, format!("@2 mouse left down\n{drag}@40 mouse left up\n@{quit_at} quit\n")).unwrap();
        let args = [SCENE, "--validation", "--aa", "taa", "--target-fps", "60", "--paused", "--size", "320x180"];
        let viewer = Viewer::start(&x, &[&args[..], &["--input-script", script.to_str().unwrap()]].concat());
        let (ok, log) = viewer.finish(LONG);
        assert!(ok && log.contains("validation: 0 errors"), "the viewer failed or had validation errors:\n{log}");
        log
    };
    // 60 frames a second is out of lavapipe's reach at 320x180 even for this small frame.
    let moving = final_scale(&run(39));
    assert!(moving < 0.8, "while the camera moved the scale stayed at {moving}");
    let log = run(140);
    let still = final_scale(&log);
    assert_eq!(still, 1.0, "a still view stayed at scale {still}:\n{log}");
    assert!(log.contains("the view still"), "{log}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The animation keys in the window: `.` and `,` pause and scrub a glTF's clips, `m` goes
/// through the clip choices (all, the one clip, none), each screenshot the pose a headless
/// render at that animation time shows (scene time stays paused, so only the keys move it).
#[test]
fn the_animation_keys_scrub_and_choose_clips_like_render_time_and_animation() {
    let x = Xvfb::start();
    let dir = temp_dir("animation-keys");
    let model = piazza::testing::data::data_file("gltf-ext/models/SimpleSkin/glTF/SimpleSkin.gltf");
    let model = model.to_str().unwrap();
    let shot = |name: &str| dir.join(format!("{name}.png"));
    let mut script = String::new();
    // 12 steps forward (1.2 s), a screenshot, 6 back (0.6 s), a screenshot; then `m` twice:
    // one clip, then none (the rest pose).
    for frame in 3..15 {
        script += &format!("@{frame} key .\n");
    }
    script += &format!("@17 screenshot {}\n", shot("t1.2").display());
    for frame in 18..24 {
        script += &format!("@{frame} key ,\n");
    }
    script += &format!("@26 screenshot {}\n", shot("t0.6").display());
    script += &format!("@27 key m\n@28 key m\n@30 screenshot {}\n@31 quit\n", shot("rest").display());
    std::fs::write(dir.join("script.txt"), script).unwrap();
    let script_path = dir.join("script.txt");
    let args =
        [model, "--validation", "--size", "160x120", "--paused", "--input-script", script_path.to_str().unwrap()];
    let viewer = Viewer::start(&x, &args);
    let (ok, log) = viewer.finish(LONG);
    assert!(ok && log.contains("validation: 0 errors"), "the viewer failed or had validation errors:\n{log}");
    assert!(log.contains("animation paused at 1.20 s") && log.contains("animation paused at 0.60 s"), "{log}");
    assert!(log.contains("no clip (rest pose)"), "the second m chooses no clip:\n{log}");
    let cases =
        [("t1.2", &["--time", "1.2"][..]), ("t0.6", &["--time", "0.6"][..]), ("rest", &["--animation", "none"][..])];
    for (name, extra) in cases {
        let headless = headless_render(model, (160, 120), extra, &dir.join(format!("{name}.headless.png")));
        let (mean, share) = difference(&open_rgb(&shot(name)), &headless, 8);
        println!("animation {name}: mean {mean:.4}, {:.3}% of pixels off by > 8", share * 100.0);
        assert!(mean < 0.5 && share < 0.005, "{name}: the viewer does not show that pose (mean {mean:.3})");
    }
    // The poses differ from each other, so the comparisons above could fail.
    let (moved, _) = difference(&open_rgb(&shot("t1.2")), &open_rgb(&shot("rest")), 8);
    let (stepped, _) = difference(&open_rgb(&shot("t1.2")), &open_rgb(&shot("t0.6")), 8);
    assert!(moved > 2.0 && stepped > 1.0, "the poses look alike: 1.2 s vs rest {moved:.2}, vs 0.6 s {stepped:.2}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A skin that plays is motion on screen though no object moves: dynamic resolution keeps to
/// its budget instead of refining as for a still view.
#[test]
fn a_playing_skin_counts_as_motion_for_dynamic_resolution() {
    let x = Xvfb::start();
    let model = piazza::testing::data::data_file("gltf-ext/models/SimpleSkin/glTF/SimpleSkin.gltf");
    // Looping: the clip lasts 5.5 s, which 60 frames on a loaded machine can outlast, and a
    // finished clip is a still pose.
    let dir = std::env::temp_dir().join(format!("piazza-viewer-skin-motion-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("skin.json");
    let json = serde_json::json!({ "objects": [{ "name": "skin", "gltf": model, "animation": { "loop": true } }] });
    std::fs::write(&scene, json.to_string()).unwrap();
    let args = [scene.to_str().unwrap(), "--validation", "--aa", "taa", "--target-fps", "1000", "--size", "160x120"];
    let viewer = Viewer::start(&x, &[&args[..], &["--max-frames", "60"]].concat());
    let (ok, log) = viewer.finish(LONG);
    assert!(ok && log.contains("validation: 0 errors"), "the viewer failed or had validation errors:\n{log}");
    let scale = final_scale(&log);
    let _ = std::fs::remove_dir_all(&dir);
    assert!(scale < 0.5 && !log.contains("the view still"), "a playing skin was taken for a still view:\n{log}");
}

/// KHR_materials_variants in the window: started with `--variant beach`, then the input
/// script's `variant` switches live (no reload); each screenshot is what a headless render
/// with that `--variant` shows, and a name the shoe lacks is reported and changes nothing.
#[test]
fn the_variant_command_switches_the_shoe_live_like_render_variant() {
    let x = Xvfb::start();
    let dir = temp_dir("variants");
    let model =
        piazza::testing::data::data_file("gltf-ext/models/MaterialsVariantsShoe/glTF/MaterialsVariantsShoe.gltf");
    let model = model.to_str().unwrap();
    let shot = |name: &str| dir.join(format!("{name}.png"));
    let script = format!(
        "@3 screenshot {}\n@4 variant street\n@7 screenshot {}\n@8 variant sunset\n@9 variant default\n\
         @12 screenshot {}\n@13 quit\n",
        shot("beach").display(),
        shot("street").display(),
        shot("default").display()
    );
    let script_path = dir.join("script.txt");
    std::fs::write(&script_path, script).unwrap();
    let args = [
        model,
        "--validation",
        "--size",
        "160x120",
        "--paused",
        "--variant",
        "beach",
        "--input-script",
        script_path.to_str().unwrap(),
    ];
    let (ok, log) = Viewer::start(&x, &args).finish(LONG);
    assert!(ok && log.contains("validation: 0 errors"), "the viewer failed or had validation errors:\n{log}");
    assert!(log.contains("variant: MaterialsVariantsShoe: street"), "{log}");
    assert!(log.contains("has no variant \"sunset\""), "an unknown name is reported:\n{log}");
    assert!(!log.contains("reloaded"), "a switch reloads nothing:\n{log}");
    for name in ["beach", "street", "default"] {
        let headless =
            headless_render(model, (160, 120), &["--variant", name], &dir.join(format!("{name}.headless.png")));
        let (mean, share) = difference(&open_rgb(&shot(name)), &headless, 8);
        println!("variant {name}: mean {mean:.4}, {:.3}% of pixels off by > 8", share * 100.0);
        assert!(mean < 0.5 && share < 0.005, "{name}: the viewer does not show that variant (mean {mean:.3})");
    }
    // The variants differ on screen, so the comparisons above could fail.
    let (beach_street, _) = difference(&open_rgb(&shot("beach")), &open_rgb(&shot("street")), 8);
    let (street_default, _) = difference(&open_rgb(&shot("street")), &open_rgb(&shot("default")), 8);
    assert!(
        beach_street > 2.0 && street_default > 2.0,
        "the variants look alike: beach vs street {beach_street:.2}, street vs default {street_default:.2}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
