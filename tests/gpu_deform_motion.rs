//! Motion vectors of deformed meshes: the G-buffer's velocity target (RG16F, half the NDC motion
//! since the frame before) for SimpleSkin, skinned on the GPU, from one pose to the next while
//! the object and the camera stand still, so all the motion is the skinning's. The reference is
//! the CPU's: `scene::animation::deform` at both times, projected, and each pixel's velocity
//! interpolated over the triangle covering it as the rasteriser does (perspective-correct
//! barycentrics of the pixel centre). A pass that used this frame's deformed positions for last
//! frame's too (the rest of the scene's motion vectors) would write 0 there.

use glam::{Mat4, Vec2, Vec3, Vec4, Vec4Swizzles};
use piazza::assets::{Assets, Vertex};
use piazza::render::scene_upload::SceneGpu;
use piazza::render::RenderScene;
use piazza::scene::animation::deform::deform_vertices;
use piazza::scene::{Scene, ScriptRegistry};
use piazza::testing::data::data_file;
use piazza::testing::GpuTest;

const SIZE: (u32, u32) = (160, 160);
/// The two times: SimpleSkin's upper joint turns through 0.5 to 1.0 s.
const BEFORE: f64 = 0.6;
const NOW: f64 = 0.7;

/// The deformed object's vertices in world space at the scene's current time, with its indices.
fn world_vertices(scene: &Scene, assets: &Assets, frame: &RenderScene) -> (Vec<Vec3>, Vec<u32>) {
    let deforms = scene.deforms();
    assert_eq!(deforms.len(), 1, "SimpleSkin has one skinned mesh");
    let d = &deforms[0];
    let rest = &assets.mesh(d.source).vertices;
    let posed: Vec<Vertex> = deform_vertices(rest, d.deform, d.weights, &d.joints);
    let target = frame.deforms[0].target;
    let world = frame.objects.iter().find(|o| o.mesh == target).expect("an object draws the deformed copy").world;
    let points = posed.iter().map(|v| world.transform_point3(Vec3::from(v.position))).collect();
    (points, assets.mesh(d.target).indices.clone())
}

/// Per pixel (row-major), the velocity the G-buffer should write where a triangle covers the
/// pixel centre at least `margin` pixels inside its edges (`None` elsewhere): the nearest such
/// triangle's clip positions now and before, interpolated perspective-correctly.
fn expected_velocity(now: &[Vec3], before: &[Vec3], indices: &[u32], vp: Mat4, margin: f32) -> Vec<Option<Vec2>> {
    let (w, h) = (SIZE.0 as f32, SIZE.1 as f32);
    let clip = |p: Vec3| vp * p.extend(1.0);
    let screen = |c: Vec4| Vec2::new((c.x / c.w * 0.5 + 0.5) * w, (0.5 - c.y / c.w * 0.5) * h);
    let mut out: Vec<Option<(f32, Vec2)>> = vec![None; (SIZE.0 * SIZE.1) as usize];
    for tri in indices.chunks_exact(3) {
        let k = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
        let c_now = k.map(|i| clip(now[i]));
        let c_before = k.map(|i| clip(before[i]));
        let s = c_now.map(screen);
        let area = (s[1] - s[0]).perp_dot(s[2] - s[0]);
        if area.abs() < 1e-6 {
            continue;
        }
        let lo = s[0].min(s[1]).min(s[2]).floor().max(Vec2::ZERO);
        let hi = s[0].max(s[1]).max(s[2]).ceil().min(Vec2::new(w - 1.0, h - 1.0));
        for y in lo.y as u32..=hi.y as u32 {
            for x in lo.x as u32..=hi.x as u32 {
                let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                // Screen-space barycentrics, and each edge's distance in pixels.
                let b = [
                    (s[2] - s[1]).perp_dot(p - s[1]),
                    (s[0] - s[2]).perp_dot(p - s[2]),
                    (s[1] - s[0]).perp_dot(p - s[0]),
                ]
                .map(|e| e / area);
                let edges = [(s[1], s[2]), (s[2], s[0]), (s[0], s[1])];
                let inside =
                    (0..3).all(|i| b[i] >= 0.0 && b[i] * area.abs() / (edges[i].1 - edges[i].0).length() >= margin);
                if !inside {
                    continue;
                }
                let persp = [0, 1, 2].map(|i| b[i] / c_now[i].w);
                let sum: f32 = persp.iter().sum();
                let lerp = |c: &[Vec4; 3]| (0..3).map(|i| c[i] * persp[i]).fold(Vec4::ZERO, |a, v| a + v) / sum;
                let (n, bf) = (lerp(&c_now), lerp(&c_before));
                let depth = n.z / n.w; // reverse-Z: larger is nearer
                                       // In UV units, as the G-buffer writes it: NDC spans 2, +y up; UV spans 1, +v down.
                let v = Vec2::new(0.5, -0.5) * (n.xy() / n.w - bf.xy() / bf.w);
                let slot = &mut out[(y * SIZE.0 + x) as usize];
                if slot.is_none_or(|(d, _)| depth > d) {
                    *slot = Some((depth, v));
                }
            }
        }
    }
    out.into_iter().map(|o| o.map(|(_, v)| v)).collect()
}

fn velocity(rendered: &mut piazza::testing::Rendered) -> Vec<Vec2> {
    let pixels = rendered.renderer.read_target("velocity").unwrap_or_else(|e| panic!("{e}"));
    pixels.to_linear().iter().map(|p| Vec2::new(p[0], p[1])).collect()
}

#[test]
fn a_skinned_models_velocity_is_its_cpu_skinned_motion_between_frames() {
    let model = data_file("gltf-ext/models/SimpleSkin/glTF/SimpleSkin.gltf");
    let text = serde_json::json!({ "objects": [{ "name": "m", "gltf": model }] }).to_string();
    let mut assets = Assets::new();
    let mut scene =
        Scene::from_str(&model.with_extension("scene.json"), &text, &mut assets, &ScriptRegistry::builtin())
            .unwrap_or_else(|e| panic!("{e}"));
    scene.advance_to(BEFORE);

    let gpu = GpuTest::new();
    let mut uploaded = None;
    // Two frames of the pose at BEFORE: the first one's copy held the rest pose, the second
    // one's the same pose, so neither has motion.
    let mut rendered = gpu.render(SIZE.0, SIZE.1, |r| {
        let up = SceneGpu::upload(r, &assets, &scene)?;
        let frame = up.frame(&scene, &assets);
        uploaded = Some(up);
        Ok(frame)
    });
    let uploaded = uploaded.expect("uploaded");
    let still = velocity(&mut rendered);
    let most = still.iter().map(|v| v.abs().max_element()).fold(0.0f32, f32::max);
    assert!(most == 0.0, "a pose drawn twice has no motion, and a first frame none from the rest pose: {most}");
    let first = uploaded.frame(&scene, &assets);
    let (before, _) = world_vertices(&scene, &assets, &first);

    scene.advance_to(NOW);
    let frame = uploaded.frame(&scene, &assets);
    rendered.renderer.render_and_wait(&frame).unwrap_or_else(|e| panic!("{e}"));
    gpu.assert_no_validation_errors();
    let got = velocity(&mut rendered);
    let (now, indices) = world_vertices(&scene, &assets, &frame);
    let vp = frame.camera.view_projection(SIZE.0 as f32 / SIZE.1 as f32);
    let want = expected_velocity(&now, &before, &indices, vp, 1.0);

    let (mut checked, mut moving, mut worst) = (0, 0, 0.0f32);
    for (i, w) in want.iter().enumerate() {
        let Some(w) = w else { continue };
        let g = got[i];
        // RG16F keeps 11 significant bits: 1/1024 of the value, and 1e-4 UV where it is small.
        let error = (g - *w).abs().max_element();
        let allowed = 1e-4 + w.abs().max_element() / 512.0;
        assert!(error <= allowed, "pixel {} {}: velocity {g} expected {w}", i as u32 % SIZE.0, i as u32 / SIZE.0);
        worst = worst.max(error);
        checked += 1;
        moving += usize::from(w.length() > 2.0 / SIZE.0 as f32); // more than a pixel
    }
    piazza::testing::report(&format!(
        "deform motion: {checked} pixels checked, {moving} moving more than a pixel, worst error {worst:.2e} UV"
    ));
    assert!(checked > 1000, "too few pixels covered to check ({checked})");
    assert!(moving > 200, "the skin barely moved between {BEFORE} s and {NOW} s ({moving} pixels)");
}
