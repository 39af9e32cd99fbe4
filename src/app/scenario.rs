//! `piazza render MODEL --scenario S.json`: a loaded model drawn as the Render-Fidelity
//! generator draws it in the glTF Sample Viewer: the scenario's camera (from the model's
//! bounds, `scene::scenario`), a transparent background unless `renderSkybox`, no post effects,
//! no SSAO or fog (the Sample Viewer has neither), exposure 1.

use crate::assets::mesh::Aabb;
use crate::assets::Assets;
use crate::render::{CameraView, RenderScene};
use crate::scene::scenario::Scenario;
use crate::scene::{Projection, Scene};
use glam::Mat4;

/// The scene's extents as the Sample Viewer's `getSceneExtents` takes them: each mesh's world
/// box (its bounds through its node's world matrix) grown to the cube around that box's
/// bounding sphere, all of them together. (The viewer does this per primitive; piazza's mesh
/// bounds cover all of a mesh's primitives.) Only the near and far planes depend on it.
pub fn scene_bounds(scene: &Scene, assets: &Assets) -> Aabb {
    scene.draws(assets).iter().fold(Aabb::EMPTY, |b, d| {
        let world = assets.mesh(d.mesh).aabb.transformed(&d.world);
        if world.is_empty() {
            return b;
        }
        let radius = glam::Vec3::splat(world.half_extent().length());
        b.union(&Aabb { min: world.center() - radius, max: world.center() + radius })
    })
}

/// Turns `frame` (the scene as loaded) into the scenario's frame, for an image of `size`.
pub fn apply(scenario: &Scenario, scene: &Scene, assets: &Assets, size: (u32, u32), frame: &mut RenderScene) {
    let bounds = scene_bounds(scene, assets);
    let bounds = if bounds.is_empty() { Aabb { min: glam::Vec3::ZERO, max: glam::Vec3::ZERO } } else { bounds };
    let aspect = size.0 as f32 / size.1.max(1) as f32;
    let camera = scenario.camera(bounds.min, bounds.max, aspect);
    frame.camera = CameraView {
        world: Mat4::from_rotation_translation(camera.rotation, camera.position),
        projection: Projection::Perspective { fov_y: camera.fov_y, near: camera.near, far: camera.far },
    };
    frame.transparent_background = !scenario.render_skybox;
    if !scenario.render_skybox {
        frame.skybox = None;
    }
    if let Some(hdr) = &scenario.lighting {
        // TODO(issue 17, ibl branch): light with the HDR (intensity 1, rotation 0) once piazza
        // has image-based lighting; until then the render says so rather than pretend.
        log::warn!(
            "{}: lighting {}: HDR environment lighting is not in this build; lit by the model's own lights",
            scenario.file.display(),
            hdr.display()
        );
    }
    frame.exposure = 1.0;
    frame.post.clear();
    frame.ssao = None;
    frame.fog = None;
}
