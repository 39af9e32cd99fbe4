//! The renderer's errors are values a caller can match on, not strings: each condition a caller
//! can cause (an unknown name, bad data, an image that cannot be read back) is its own variant
//! with the facts it names, and its message still says what happened.

use piazza::assets::MeshData;
use piazza::render::materials::TextureUpload;
use piazza::render::{Renderer, RendererDesc};
use piazza::testing::GpuTest;
use piazza::vk::error::ReadbackProblem;
use piazza::vk::VkError;

fn renderer(gpu: &GpuTest) -> Renderer {
    Renderer::new(&gpu.ctx.device, &RendererDesc::headless(32, 18)).expect("renderer")
}

#[test]
fn an_unknown_target_is_an_unknown_name_and_an_unrendered_one_a_readback_problem() {
    let gpu = GpuTest::new();
    let mut renderer = renderer(&gpu);
    match renderer.read_target("no-such-target") {
        Err(VkError::Unknown { kind: "render target", id }) => assert_eq!(id, "\"no-such-target\""),
        other => panic!("expected an unknown render target, got {other:?}"),
    }
    match renderer.read_target("output") {
        Err(e @ VkError::Readback { problem: ReadbackProblem::NothingRendered, .. }) => {
            assert_eq!(e.to_string(), "output: nothing has been rendered into it yet")
        }
        other => panic!("expected nothing rendered, got {other:?}"),
    }
    match renderer.read_shadow_layer(99) {
        Err(VkError::Readback { problem, .. }) => {
            assert!(
                matches!(problem, ReadbackProblem::NothingRendered | ReadbackProblem::NoLayer { .. }),
                "{problem:?}"
            )
        }
        other => panic!("expected a readback problem, got {other:?}"),
    }
    gpu.assert_no_validation_errors();
}

#[test]
fn bad_mesh_and_texture_data_name_what_is_wrong_with_what() {
    let gpu = GpuTest::new();
    let mut renderer = renderer(&gpu);
    let empty = MeshData::new("empty.obj", Vec::new(), Vec::new());
    match renderer.add_mesh(&empty) {
        Err(e @ VkError::InvalidData { .. }) => assert_eq!(e.to_string(), "empty.obj: mesh has no triangles"),
        other => panic!("expected invalid mesh data, got {other:?}"),
    }
    let texels = [255u8; 4 * 4 * 4 - 4];
    let short = TextureUpload { name: "short.png", width: 4, height: 4, srgb: true, levels: vec![&texels] };
    match renderer.add_texture(&short) {
        Err(VkError::InvalidData { what, problem }) => {
            assert_eq!(what, "short.png");
            assert!(problem.contains("4x4 RGBA8"), "{problem}");
        }
        other => panic!("expected invalid texture data, got {other:?}"),
    }
    let cube = TextureUpload { name: "sky", width: 4, height: 4, srgb: true, levels: vec![&texels] };
    assert!(matches!(renderer.add_cube_map(&cube), Err(VkError::InvalidData { .. })));
    gpu.assert_no_validation_errors();
}
