//! Pipelines are created once and cached; the on-disk pipeline cache survives bad files.

use piazza::render::demo::demo_scene;
use piazza::render::{Renderer, RendererDesc};
use piazza::testing::GpuTest;
use piazza::vk::pipeline_cache::check_header;

#[test]
fn a_static_scene_creates_no_pipeline_after_its_first_frame() {
    let gpu = GpuTest::new();
    let mut renderer = Renderer::new(&gpu.ctx.device, &RendererDesc::headless(64, 36)).unwrap();
    let scene = demo_scene(&mut renderer, 0.0).unwrap();
    let first = renderer.render_and_wait(&scene).unwrap().pipelines_created;
    assert!(first >= 1);
    for _ in 0..4 {
        assert_eq!(renderer.render_and_wait(&scene).unwrap().pipelines_created, first);
    }
}

#[test]
fn sorted_draws_bind_each_pipeline_and_material_once() {
    let gpu = GpuTest::new();
    let mut renderer = Renderer::new(&gpu.ctx.device, &RendererDesc::headless(64, 36)).unwrap();
    let mut scene = demo_scene(&mut renderer, 0.0).unwrap();
    // Interleave many copies of the three objects, so an unsorted walk would rebind constantly.
    let base = scene.objects.clone();
    scene.objects = (0..30).flat_map(|_| base.iter().copied()).collect();
    let report = renderer.render_and_wait(&scene).unwrap();
    assert_eq!(report.gbuffer.draws, 90);
    assert_eq!(report.gbuffer.pipeline_binds, 1, "one pipeline in the scene");
    assert_eq!(report.gbuffer.descriptor_binds, 3, "three materials");
    assert_eq!(report.gbuffer.vertex_buffer_binds, 1, "three meshes, all in the one mesh pool");
}

#[test]
fn a_corrupt_pipeline_cache_file_is_discarded_and_replaced() {
    let dir = std::env::temp_dir().join(format!("piazza-pipeline-cache-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("pipeline-cache.bin");
    std::fs::write(&path, b"this is not a pipeline cache at all, just 40+ bytes of junk").unwrap();
    let gpu = GpuTest::new();
    {
        let desc = RendererDesc { pipeline_cache: Some(path.clone()), ..RendererDesc::headless(32, 18) };
        let mut renderer = Renderer::new(&gpu.ctx.device, &desc).expect("a corrupt cache must not stop the renderer");
        let scene = demo_scene(&mut renderer, 0.0).unwrap();
        renderer.render_and_wait(&scene).unwrap();
    }
    let saved = std::fs::read(&path).unwrap();
    assert_eq!(check_header(&saved, &gpu.ctx.device.info), Ok(()), "the junk was replaced by a valid cache");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A pipeline keeps the layout it was made with alive: the pass's own handle to the layout may
/// go (and the device destroy everything retired) and the pipeline still rebuilds, on a live
/// layout, with no validation error. (With a borrowed raw handle the rebuild would name a
/// destroyed layout.)
#[test]
fn a_pipeline_rebuilds_after_its_makers_layout_handle_is_gone() {
    use piazza::render::targets::OUTPUT_FORMAT;
    use piazza::shaders;
    use piazza::vk::descriptor::DescriptorSetLayout;
    use piazza::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout};
    use piazza::vk::pipeline_cache::PipelineCache;
    let gpu = GpuTest::new();
    let device = &gpu.ctx.device;
    // The HUD's interface: one sampled image in set 0, 8 bytes of push constants.
    let sampled = (0, ash::vk::DescriptorType::COMBINED_IMAGE_SAMPLER, ash::vk::ShaderStageFlags::FRAGMENT);
    let set_layout = DescriptorSetLayout::new(device, "kept layout set", &[sampled]).expect("set layout");
    let layout = PipelineLayout::graphics(device, "short-lived layout", &[set_layout.raw], 8).expect("layout");
    let mut desc = GraphicsPipelineDesc::new("kept layout", shaders::FULLSCREEN_VERT, shaders::HUD_FRAG);
    desc.color_formats = vec![OUTPUT_FORMAT];
    desc.cull_mode = ash::vk::CullModeFlags::NONE;
    let cache = std::sync::Arc::new(PipelineCache::new(device, None).expect("cache"));
    let mut pipeline = Pipeline::graphics(device, &layout, &desc, &cache).expect("pipeline");
    drop(layout);
    device.wait_idle().expect("idle");
    device.collect_garbage(u64::MAX);
    pipeline.rebuild().expect("rebuild with the kept layout");
    gpu.assert_no_validation_errors();
}
