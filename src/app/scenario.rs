//! `piazza render MODEL --scenario S.json`: a loaded model drawn as the Render-Fidelity
//! generator draws it in the glTF Sample Viewer: the scenario's camera (from the model's
//! bounds, `scene::scenario`), lit by the scenario's HDR through `environment.map` at intensity
//! 1 and rotation 0 with no light added (the Sample Viewer adds its default lights only without
//! an environment), tonemapped with ACES_HILL_EXPOSURE_BOOST at exposure 1, the environment
//! behind the model if `renderSkybox` and a transparent background otherwise, no post effects,
//! no SSAO or fog (the Sample Viewer has neither).

use crate::assets::mesh::Aabb;
use crate::assets::mesh_cache::MeshCache;
use crate::assets::Assets;
use crate::render::{CameraView, RenderScene};
use crate::scene::environment::{Background, TonemapOperator};
use crate::scene::model_scene::{is_model_file, model_scene_with, ModelLook};
use crate::scene::scenario::Scenario;
use crate::scene::script::ScriptRegistry;
use crate::scene::{Projection, Scene};
use anyhow::Context as _;
use glam::Mat4;
use std::path::Path;

/// Loads the model (or scene file) at `path` for `scenario`, lit as the scenario says: with a
/// `lighting` HDR (a missing or malformed one is an error naming the scenario and the file) a
/// bare model gets no default sun, sky or post effects ([`ModelLook::OwnLightsOnly`]), a scene
/// file keeps its lights, and the HDR becomes the environment map; without one a bare model
/// keeps the default look.
pub fn load_scene(path: &Path, scenario: &Scenario, time: f64) -> anyhow::Result<(Scene, Assets)> {
    let mut assets = Assets::new().with_mesh_cache(MeshCache::default_dir().map(MeshCache::new));
    let registry = ScriptRegistry::builtin();
    let loaded = if is_model_file(path) {
        let look = if scenario.lighting.is_some() { ModelLook::OwnLightsOnly } else { ModelLook::Default };
        model_scene_with(path, &mut assets, &registry, look)
    } else {
        Scene::load_with(path, &mut assets, &registry)
    };
    let mut scene = loaded.map_err(|e| anyhow::anyhow!("{e}"))?;
    for warning in &scene.warnings {
        log::warn!("{warning}");
    }
    scene.advance_to(time);
    if let Some(hdr) = &scenario.lighting {
        light_with_environment(&mut scene, hdr).with_context(|| format!("{}: lighting", scenario.file.display()))?;
    }
    scene.tonemap.operator = TonemapOperator::AcesHillExposureBoost;
    scene.tonemap.exposure = 1.0;
    Ok((scene, assets))
}

/// piazza's `environment.rotation` (degrees about +Y) that shows an equirectangular map as the
/// Sample Viewer does at its rotation 0. Its panorama-to-cube shader reads the map at
/// `u = 0.5 + atan(z, x) / 2pi`, so the image's centre column faces +X and u = 0.75 faces +Z;
/// piazza puts the centre at -Z and u = 0.75 at +X (`assets::environment::equirect_direction`).
/// Turning piazza's map by -90 degrees (direction d sees the map at R(+90) d, which takes +X to
/// -Z) lines the two up: the MetalRoughSpheres background and reflections then match the
/// reference render, and Box goes from -15.6 to -22.8 dB.
pub const SAMPLE_VIEWER_ENVIRONMENT_ROTATION: f32 = -90.0;

/// Makes `hdr` the scene's environment map at the generator's settings: intensity 1, rotation
/// 0 (the Sample Viewer's, [`SAMPLE_VIEWER_ENVIRONMENT_ROTATION`] in piazza's terms), the map
/// itself as the background (shown only with `renderSkybox`, see [`apply`]).
fn light_with_environment(scene: &mut Scene, hdr: &Path) -> anyhow::Result<()> {
    let image = crate::assets::environment::load_environment(hdr)?;
    scene.environment.map = Some(hdr.to_path_buf());
    scene.environment.intensity = 1.0;
    scene.environment.rotation = SAMPLE_VIEWER_ENVIRONMENT_ROTATION;
    scene.environment.background = Background::Map;
    scene.environment_map = Some(std::sync::Arc::new(image));
    Ok(())
}

/// The scene's extents as the Sample Viewer's `getSceneExtents` takes them: each mesh's world
/// box (its bounds through its node's world matrix) grown to the cube around that box's
/// bounding sphere, all of them together. (The viewer does this per primitive; piazza's mesh
/// bounds cover all of a mesh's primitives.) Only the near and far planes depend on it.
pub fn scene_bounds(scene: &Scene, assets: &Assets) -> Aabb {
    // The rest pose, as the Sample Viewer frames a model before any animation plays: rest
    // transforms, and a deformed mesh's undeformed bounds.
    scene.draws(assets).iter().fold(Aabb::EMPTY, |b, d| {
        let world = assets.mesh(scene.rest_mesh(d.mesh)).aabb.transformed(&scene.rest_world(d.node));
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
    frame.sample_viewer_sky = true;
    if !scenario.render_skybox {
        frame.skybox = None;
    }
    frame.exposure = 1.0;
    frame.post.clear();
    frame.ssao = None;
    frame.fog = None;
}
