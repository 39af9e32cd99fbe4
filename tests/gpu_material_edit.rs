//! A material edited after load (the workbench panel's material fields): the renderer rewrites
//! that material's uniforms in the next frame, with no wait and no new descriptor set, and the
//! frame must equal one whose material was made with the edited values from the start, while
//! an object with another material stays as it was.

use glam::{Mat4, Vec3, Vec4};
use piazza::assets::builtin_mesh;
use piazza::render::materials::MaterialParams;
use piazza::render::{CameraView, DrawObject, Light, Material, MaterialId, RenderScene, Renderer};
use piazza::testing::GpuTest;
use piazza::vk::VkResult;

const W: u32 = 160;
const H: u32 = 96;

fn before() -> Material {
    Material::plain(Vec3::splat(0.5), 0.9, 0.0)
}

fn after() -> Material {
    let mut m = Material::plain(Vec3::new(0.8, 0.1, 0.05), 0.15, 0.6);
    m.emissive = Vec3::new(0.1, 0.0, 0.0);
    m
}

/// The edited sphere on the left (material `left`), a blue one on the right; returns the left
/// sphere's material id too.
fn scene(r: &mut Renderer, left: &Material) -> VkResult<(RenderScene, MaterialId)> {
    let mesh = r.add_mesh(&builtin_mesh("sphere").unwrap())?;
    let edited = r.add_material("edited", left)?;
    let other = r.add_material("other", &Material::plain(Vec3::new(0.1, 0.2, 0.7), 0.5, 0.0))?;
    let at = |x: f32| Mat4::from_translation(Vec3::new(x, 0.0, 0.0)) * Mat4::from_scale(Vec3::splat(1.6));
    let scene = RenderScene {
        camera: CameraView::look_at(Vec3::new(0.0, 0.5, 4.0), Vec3::ZERO, 45.0),
        objects: vec![
            DrawObject { mesh, world: at(-1.0), material: edited, index_range: None, cast_shadows: true },
            DrawObject { mesh, world: at(1.0), material: other, index_range: None, cast_shadows: true },
        ],
        lights: vec![Light::directional(Vec3::new(-0.4, -1.0, -0.6), Vec3::ONE, 3.0)],
        ambient: Vec3::splat(0.2),
        ..RenderScene::default()
    };
    Ok((scene, edited))
}

fn max_difference(a: &[Vec4], b: &[Vec4], columns: std::ops::Range<u32>) -> f32 {
    let mut worst = 0.0f32;
    for y in 0..H {
        for x in columns.clone() {
            let i = (y * W + x) as usize;
            worst = worst.max((a[i] - b[i]).truncate().abs().max_element());
        }
    }
    worst
}

#[test]
fn an_edited_material_renders_as_if_it_had_been_loaded_with_the_new_values() {
    let gpu = GpuTest::new();
    let mut id = None;
    let mut edited = gpu.render(W, H, |r| {
        let (scene, m) = scene(r, &before())?;
        id = Some(m);
        Ok(scene)
    });
    let original = edited.linear("output").texels;
    let scene_now = edited.scene.clone();
    edited.renderer.edit_material(id.unwrap(), &MaterialParams::of(&after())).expect("editing the material");
    edited.renderer.render_and_wait(&scene_now).expect("the frame after the edit");
    let after_edit = edited.linear("output").texels;
    gpu.assert_no_validation_errors();
    let mut fresh = gpu.render(W, H, |r| Ok(scene(r, &after())?.0));
    let reference = fresh.linear("output").texels;

    let left = 0..W / 2;
    let changed = max_difference(&original, &after_edit, left.clone());
    let off = max_difference(&after_edit, &reference, 0..W);
    let right_moved = max_difference(&original, &after_edit, W / 2 + 8..W);
    eprintln!("edit changed the left sphere by {changed:.3}; vs loaded with it {off:.5}; right {right_moved:.5}");
    assert!(changed > 0.2, "the edit shows (left half changed by {changed})");
    assert!(off <= 1.0 / 255.0, "the edited frame is the one loaded with the values (off by {off})");
    assert!(right_moved <= 1.0 / 255.0, "the other material is untouched (moved by {right_moved})");
}
