//! Shader hot reload without a window: a copy of `glsl/` is edited, recompiled at run time and
//! handed to the renderer, which rebuilds exactly the pipelines running the edited shader; a
//! compile error changes nothing; a renderer made afterwards (a scene reload) runs the new code;
//! undoing the edit brings back the build's SPIR-V; a header edit rebuilds the mesh pipelines of
//! the shaders whose code changed. Validation is on throughout.

use glam::{Mat4, Vec3};
use piazza::assets::builtin_mesh;
use piazza::render::scene_input::SsaoSettings;
use piazza::render::{CameraView, DrawObject, Light, Material, Pixels, RenderScene, Renderer, RendererDesc};
use piazza::scene::TonemapOperator;
use piazza::shaders::reload::ShaderSources;
use piazza::shaders::{self};
use piazza::testing::GpuTest;
use piazza::vk::VkResult;
use std::path::{Path, PathBuf};

fn glsl_copy(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("piazza-shader-reload-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    piazza::testing::copy_tree(&Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl"), &dir).unwrap();
    dir
}

/// A lit grey cube on a floor under a blue-grey sky.
fn scene(r: &mut Renderer) -> VkResult<RenderScene> {
    let grey = r.add_material("grey", &Material::plain(Vec3::splat(0.7), 0.8, 0.0))?;
    let plane = r.add_mesh(&builtin_mesh("plane").unwrap())?;
    let cube = r.add_mesh(&builtin_mesh("cube").unwrap())?;
    let object = |mesh, world| DrawObject { mesh, world, material: grey, index_range: None, cast_shadows: true };
    Ok(RenderScene {
        camera: CameraView::look_at(Vec3::new(0.0, 1.6, 3.0), Vec3::new(0.0, 0.3, 0.0), 50.0),
        objects: vec![
            object(plane, Mat4::from_scale(Vec3::splat(20.0))),
            object(cube, Mat4::from_translation(Vec3::new(0.0, 0.5, 0.0))),
        ],
        lights: vec![Light::directional(Vec3::new(-0.3, -1.0, -0.5), Vec3::ONE, 3.0)],
        ambient: Vec3::splat(0.2),
        sky_color: Vec3::new(0.2, 0.3, 0.7),
        tonemap: TonemapOperator::None,
        ..RenderScene::default()
    })
}

fn output(r: &mut Renderer, scene: &RenderScene) -> Pixels {
    r.render_and_wait(scene).unwrap();
    r.read_target("output").unwrap()
}

/// The mean absolute difference between `a` with its red and blue swapped and `b`, in 8-bit
/// levels (0: `b` is exactly `a` with red and blue swapped).
fn swapped_difference(a: &Pixels, b: &Pixels) -> f64 {
    let (a, b) = (a.to_srgb8(), b.to_srgb8());
    let sum: u64 = a
        .chunks_exact(4)
        .zip(b.chunks_exact(4))
        .map(|(p, q)| (p[2].abs_diff(q[0]) as u64) + (p[1].abs_diff(q[1]) as u64) + (p[0].abs_diff(q[2]) as u64))
        .sum();
    sum as f64 / (a.len() / 4 * 3) as f64
}

fn difference(a: &Pixels, b: &Pixels) -> f64 {
    let (a, b) = (a.to_srgb8(), b.to_srgb8());
    let sum: u64 = a.iter().zip(&b).map(|(p, q)| p.abs_diff(*q) as u64).sum();
    sum as f64 / a.len() as f64
}

#[test]
fn an_edited_shader_rebuilds_only_its_pipelines_and_a_broken_one_changes_nothing() {
    let gpu = GpuTest::new();
    let dir = glsl_copy("edit");
    let sources = ShaderSources::new(&dir).unwrap();
    let device = gpu.ctx.device.clone();
    let mut renderer = Renderer::new(&device, &RendererDesc::headless(96, 64)).unwrap();
    let frame = scene(&mut renderer).unwrap();
    renderer.render_and_wait(&frame).unwrap();
    let before = output(&mut renderer, &frame);

    // The composite's last line swaps red and blue.
    let tonemap = dir.join("post/tonemap.frag");
    let original = std::fs::read_to_string(&tonemap).unwrap();
    let line = "    out_color = vec4(tonemap(color * frame.exposure.x, tonemap_operator()), alpha);\n";
    assert!(original.contains(line), "the test's anchor line is in tonemap.frag");
    let swapped = original.replace(line, &format!("{line}    out_color.rgb = out_color.bgr;\n"));
    std::fs::write(&tonemap, &swapped).unwrap();
    let out = sources.recompile(std::slice::from_ref(&tonemap), |s, w| device.shaders.is_current(s, w));
    assert!(out.errors.is_empty(), "{:?}", out.errors);
    let changed: Vec<_> = out.changed.iter().map(|(s, _)| s.name).collect();
    assert_eq!(changed, vec![shaders::POST_TONEMAP_FRAG.name]);
    let rebuilt = renderer.replace_shaders(&out.changed).unwrap();
    assert_eq!(
        rebuilt,
        ["tonemap geometry", "tonemap sky", "tonemap composite geometry", "tonemap composite sky"].map(String::from),
        "only the tonemap pass's four pipelines (LDR, and HDR for bloom; each for geometry's pixels and for the \
         sky's) run tonemap.frag"
    );
    let after = output(&mut renderer, &frame);
    let d = swapped_difference(&before, &after);
    println!(
        "after the edit: {d:.3} levels from the swapped original, {:.2} from the original",
        difference(&before, &after)
    );
    assert!(d < 0.5, "the edit did not take: {d:.2} levels from red and blue swapped");
    let moved = difference(&before, &after);
    assert!(moved > 3.0, "the sky is blue, so a swap shows: {moved:.2} levels");

    // A header edit that leaves the SPIR-V as it was (a comment) rebuilds nothing.
    let post_header = dir.join("common/post.glsl");
    let header = std::fs::read_to_string(&post_header).unwrap();
    std::fs::write(&post_header, format!("// an edit that changes no code\n{header}")).unwrap();
    let out = sources.recompile(std::slice::from_ref(&post_header), |s, w| device.shaders.is_current(s, w));
    assert!(out.changed.is_empty() && out.errors.is_empty(), "{:?} {:?}", out.changed, out.errors);
    let mut unchanged = out.unchanged.clone();
    unchanged.sort_unstable();
    assert_eq!(unchanged, vec!["post/edges.frag", "post/fxaa.frag", "post/fxaa_mark.frag", "post/sharpen.frag"]);

    // A syntax error: the message names the file and line; the old pipeline stays.
    std::fs::write(&tonemap, swapped.replace("out_color.rgb = out_color.bgr;", "out_color.rgb = out_color.bgr"))
        .unwrap();
    let out = sources.recompile(std::slice::from_ref(&tonemap), |s, w| device.shaders.is_current(s, w));
    assert!(out.changed.is_empty());
    let (name, message) = &out.errors[0];
    assert_eq!(*name, "post/tonemap.frag");
    let expected = format!("{}:", tonemap.display());
    println!("{message}");
    assert!(message.starts_with(&expected) && message.contains("error"), "{message}");
    let kept = output(&mut renderer, &frame);
    assert_eq!(difference(&after, &kept), 0.0, "a broken shader changed the image");

    // A renderer made now (the viewer makes one per scene reload) runs the reloaded code.
    let mut second = Renderer::new(&device, &RendererDesc::headless(96, 64)).unwrap();
    let second_frame = scene(&mut second).unwrap();
    second.render_and_wait(&second_frame).unwrap();
    let fresh = output(&mut second, &second_frame);
    assert!(difference(&after, &fresh) < 0.5, "a new renderer runs the build's tonemap.frag, not the edit");
    drop(second);

    // Undoing the edit is the build's SPIR-V again: no shader stays replaced.
    std::fs::write(&tonemap, &original).unwrap();
    let out = sources.recompile(std::slice::from_ref(&tonemap), |s, w| device.shaders.is_current(s, w));
    assert_eq!(out.changed.len(), 1);
    assert_eq!(out.changed[0].1, shaders::POST_TONEMAP_FRAG.words, "the undone edit compiles to the build's words");
    renderer.replace_shaders(&out.changed).unwrap();
    assert!(device.shaders.replaced().is_empty());
    let undone = output(&mut renderer, &frame);
    assert_eq!(difference(&before, &undone), 0.0, "undoing the edit brings the first image back");
    drop(renderer);
    gpu.assert_no_validation_errors();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_shared_vertex_shader_edit_rebuilds_every_pipeline_that_runs_it() {
    let gpu = GpuTest::new();
    let dir = glsl_copy("fullscreen");
    let sources = ShaderSources::new(&dir).unwrap();
    let device = gpu.ctx.device.clone();
    let mut renderer = Renderer::new(&device, &RendererDesc::headless(64, 48)).unwrap();
    let mut frame = scene(&mut renderer).unwrap();
    // With SSAO, which is made at the first frame that asks for it (passes::registry): its
    // pipelines are rebuilt like every other pass's.
    frame.ssao = Some(SsaoSettings { samples: 8, radius: 0.5, half_res: false });
    let before = output(&mut renderer, &frame);
    // A real code change with the same picture: clip coordinates scaled, w with them.
    let path = dir.join("fullscreen.vert");
    let source = std::fs::read_to_string(&path).unwrap();
    let line = "gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);";
    assert!(source.contains(line), "the anchor is in fullscreen.vert");
    std::fs::write(&path, source.replace(line, "gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0) * 1.01;")).unwrap();
    let out = sources.recompile(std::slice::from_ref(&path), |s, w| device.shaders.is_current(s, w));
    assert!(out.errors.is_empty(), "{:?}", out.errors);
    assert_eq!(out.changed.len(), 1, "{:?}", out.unchanged);
    let rebuilt = renderer.replace_shaders(&out.changed).unwrap();
    println!("fullscreen.vert rebuilt: {rebuilt:?}");
    // Lighting variants are made as frames use them: this scene's lights have no soft shadows.
    let full_screen =
        ["lighting hard shadows", "tonemap geometry", "tonemap sky", "ssao", "ssao blur", "sharpen", "fxaa", "hud"];
    for name in full_screen.into_iter().chain(["debug views"]) {
        assert!(rebuilt.iter().any(|r| r == name), "{name} runs fullscreen.vert but was not rebuilt: {rebuilt:?}");
    }
    for name in ["shadow", "debug lines"] {
        assert!(!rebuilt.iter().any(|r| r == name), "{name} does not run fullscreen.vert: {rebuilt:?}");
    }
    let after = output(&mut renderer, &frame);
    assert!(difference(&before, &after) < 0.1, "the same triangle in other clip coordinates changed the picture");
    drop(renderer);
    gpu.assert_no_validation_errors();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_edit_that_needs_a_binding_the_layout_lacks_is_refused_before_any_rebuild() {
    let dir = glsl_copy("binding");
    let sources = ShaderSources::new(&dir).unwrap();
    let path = dir.join("post/fxaa.frag");
    let source = std::fs::read_to_string(&path).unwrap();
    let extra = "layout(set = 1, binding = 9) uniform sampler2D not_in_the_layout;\n";
    let edited = source.replacen("void main() {", &format!("{extra}void main() {{"), 1);
    let edited = edited.replacen("out_color = ", "out_color = texture(not_in_the_layout, vec2(0.5)) + ", 1);
    assert_ne!(edited, source, "the anchors are in fxaa.frag");
    std::fs::write(&path, edited).unwrap();
    let out = sources.recompile(std::slice::from_ref(&path), |s, w| s.words == w);
    assert!(out.changed.is_empty(), "a shader its pipeline layout cannot run was accepted");
    let (name, message) = &out.errors[0];
    assert_eq!(*name, "post/fxaa.frag");
    let expected = format!("{}: error: uses descriptor set 1 binding 9,", path.display());
    assert!(message.starts_with(&expected), "{message}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_header_edit_rebuilds_the_mesh_pipelines_of_the_shaders_whose_code_changed() {
    let gpu = GpuTest::new();
    let dir = glsl_copy("gbuffer");
    let sources = ShaderSources::new(&dir).unwrap();
    let device = gpu.ctx.device.clone();
    let mut renderer = Renderer::new(&device, &RendererDesc::headless(64, 48)).unwrap();
    let frame = scene(&mut renderer).unwrap();
    let before = output(&mut renderer, &frame);
    // Half the albedo of lit materials: a header both G-buffer fragment shaders include, edited
    // in the branch only the lit one compiles.
    let header = dir.join("common/gbuffer_fragment.glsl");
    let source = std::fs::read_to_string(&header).unwrap();
    let lit = "    out_albedo_metallic = vec4(s.albedo.rgb, s.metallic);";
    assert!(source.contains(lit), "the anchor is in gbuffer_fragment.glsl");
    std::fs::write(&header, source.replace(lit, "    out_albedo_metallic = vec4(s.albedo.rgb * 0.5, s.metallic);"))
        .unwrap();
    let out = sources.recompile(std::slice::from_ref(&header), |s, w| device.shaders.is_current(s, w));
    assert!(out.errors.is_empty(), "{:?}", out.errors);
    let changed: Vec<_> = out.changed.iter().map(|(s, _)| s.name).collect();
    assert_eq!(changed, vec![shaders::GBUFFER_FRAG.name]);
    assert_eq!(out.unchanged, vec![shaders::GBUFFER_UNLIT_FRAG.name], "the unlit branch is untouched");
    // The scene's one material is lit: the one mesh pipeline made so far is the one rebuilt.
    let rebuilt = renderer.replace_shaders(&out.changed).unwrap();
    assert_eq!(rebuilt, vec!["gbuffer".to_string()]);
    let after = output(&mut renderer, &frame);
    let lum = |p: &Pixels| p.to_srgb8().chunks_exact(4).map(|c| c[0] as u64 + c[1] as u64 + c[2] as u64).sum::<u64>();
    assert!(lum(&after) < lum(&before), "half the albedo darkens the lit floor and cube");
    drop(renderer);
    gpu.assert_no_validation_errors();
    let _ = std::fs::remove_dir_all(&dir);
}
