//! The Vulkan 1.2 route (dynamic rendering, synchronization2, demote and extended dynamic state
//! from their extensions, as under RenderDoc 1.24) on lavapipe, capped to 1.2: the device takes
//! that route, validation (synchronization validation on) reports nothing, and the frame is the
//! same, pixel for pixel, as on the 1.3 route.

use ash::vk;
use piazza::app::headless::load_scene;
use piazza::render::scene_upload::SceneGpu;
use piazza::render::Pixels;
use piazza::testing::GpuTest;
use piazza::vk::support::ApiRoute;
use std::path::Path;

/// materials.jsonc has alpha-tested (demoted) texels, mirrored and shadow-casting objects: every
/// part the 1.2 route takes from an extension.
const SCENE: &str = "scenes/materials.jsonc";

fn render(gpu: &GpuTest) -> Pixels {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(SCENE);
    let (scene, assets) = load_scene(&path, None, 2.0).unwrap_or_else(|e| panic!("{SCENE}: {e}"));
    let mut frame = gpu.render(320, 180, |renderer| {
        let uploaded = SceneGpu::upload(renderer, &assets, &scene)?;
        let mut frame = uploaded.frame(&scene, &assets);
        frame.shadows.map_size = 512;
        Ok(frame)
    });
    frame.pixels("output")
}

#[test]
fn vulkan_1_2_route_renders_the_same_frame_as_1_3_without_validation_errors() {
    let core = {
        let gpu = GpuTest::new();
        assert_eq!(gpu.ctx.device.route, ApiRoute::Core13, "lavapipe is a Vulkan 1.3 device");
        render(&gpu)
    };
    let gpu = GpuTest::at_api(vk::API_VERSION_1_2);
    assert_eq!(gpu.ctx.device.route, ApiRoute::Extensions12);
    assert!(gpu.ctx.device.info.api_version < vk::API_VERSION_1_3);
    let extensions = render(&gpu);
    assert_eq!((core.width, core.height), (extensions.width, extensions.height));
    let differing = core.bytes.iter().zip(&extensions.bytes).filter(|(a, b)| a != b).count();
    assert_eq!(differing, 0, "the 1.2 route's frame differs from 1.3's in {differing} bytes");
}
