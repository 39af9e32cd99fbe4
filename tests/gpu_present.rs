//! The present fallback (a full-screen draw where the swapchain does not allow a blit, or is
//! UNORM) gives the same display bytes as the output image, measured on an offscreen image of
//! each kind of format, without a swapchain.

use ash::vk;
use piazza::app::headless::load_scene;
use piazza::render::present_draw::DrawTarget;
use piazza::render::readback::read_image_layer;
use piazza::render::scene_upload::SceneGpu;
use piazza::render::{Pixels, Renderer, RendererDesc};
use piazza::testing::GpuTest;
use piazza::vk::barrier::ImageAccess;
use piazza::vk::{Image, ImageDesc};
use std::path::Path;

const W: u32 = 160;
const H: u32 = 90;

/// The largest difference of any channel (RGB) between two RGBA8 images of the same size.
fn worst_channel(a: &Pixels, b: &Pixels) -> u8 {
    assert_eq!((a.width, a.height), (b.width, b.height));
    a.bytes
        .chunks_exact(4)
        .zip(b.bytes.chunks_exact(4))
        .map(|(p, q)| (0..3).map(|i| p[i].abs_diff(q[i])).max().unwrap_or(0))
        .max()
        .unwrap_or(0)
}

fn drawn_into(gpu: &GpuTest, renderer: &mut Renderer, format: vk::Format, encode_srgb: bool) -> Pixels {
    let device = &gpu.ctx.device;
    let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
    let image = Image::new(device, &ImageDesc::new_2d("fake swapchain image", renderer.extent(), format, usage))
        .expect("image");
    let target = DrawTarget { image: image.raw, view: image.view, format, extent: renderer.extent(), encode_srgb };
    renderer.draw_output_into(&target, ImageAccess::Undefined, ImageAccess::TransferSrc).expect("present draw");
    let mut access = ImageAccess::TransferSrc;
    read_image_layer(device, &image, &mut access, 0).expect("read back")
}

#[test]
fn the_present_draw_gives_the_outputs_display_bytes_in_srgb_and_unorm_images() {
    let gpu = GpuTest::new();
    let mut renderer = Renderer::new(&gpu.ctx.device, &RendererDesc::headless(W, H)).expect("renderer");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/materials.jsonc");
    let (scene, assets) = load_scene(&path, None, 0.0).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let uploaded = SceneGpu::upload(&mut renderer, &assets, &scene).expect("upload");
    let mut frame = uploaded.frame(&scene, &assets);
    frame.shadows.map_size = 512;
    renderer.render_and_wait(&frame).expect("frame");
    let output = renderer.read_target("output").expect("output");

    let srgb = drawn_into(&gpu, &mut renderer, vk::Format::R8G8B8A8_SRGB, false);
    assert!(worst_channel(&srgb, &output) <= 1, "sRGB image: off by {}", worst_channel(&srgb, &output));
    let unorm = drawn_into(&gpu, &mut renderer, vk::Format::R8G8B8A8_UNORM, true);
    assert!(worst_channel(&unorm, &output) <= 1, "UNORM image, encoded: off by {}", worst_channel(&unorm, &output));
    // What a blit (or a draw without the encode) into UNORM stores: linear values, too dark.
    let linear = drawn_into(&gpu, &mut renderer, vk::Format::R8G8B8A8_UNORM, false);
    assert!(worst_channel(&linear, &output) > 40, "storing linear values must be visibly wrong");
    gpu.assert_no_validation_errors();
}
