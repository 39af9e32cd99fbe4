//! Piazza's own per-frame preparation for 10k objects: the renderer's `prepare` (object list,
//! world AABBs, frustum culling, sort keys, `DrawList::rebuild`, the draw list), `upload` (fence
//! and command-pool reset, per-frame uniform and storage buffers) and `record` (command
//! recording of every pass), timed by the renderer's own CPU timeline (`FrameReport::cpu`) on a
//! real device (lavapipe here). The GPU's work is excluded: each frame is submitted and waited
//! for, and only the three CPU steps are summed (criterion `iter_custom`). Where no Vulkan device
//! can be created, only `cpu_replica` runs: the same cull + keys + rebuild over piazza's public
//! types without the renderer. `cargo bench --bench frame_prep`.

mod common;

use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use piazza::app::headless::load_scene;
use piazza::assets::mesh::Aabb;
use piazza::render::cull::{AabbSoa, Frustum};
use piazza::render::draw_list::{DrawList, KeyIds, SortKey};
use piazza::render::scene_upload::SceneGpu;
use piazza::render::{FrameReport, Renderer, RendererDesc};
use piazza::vk::{Context, ContextDesc};

const OBJECTS: usize = 10_000;
const STEPS: [&str; 3] = ["prepare", "upload", "record"];

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn cpu_ms(report: &FrameReport, step: &str) -> f64 {
    report.cpu.as_ref().map_or(0.0, |c| c.ms(step))
}

fn bench_frame_prep(c: &mut Criterion) {
    let path = common::write_ring_scene(OBJECTS, "cube");
    // The culling comparison's scene (docs/performance.md): 1000 spheres of 2304 triangles, so
    // the GPU frame is vertex work that culling can remove.
    println!("culling comparison scene: {}", common::write_ring_scene(1000, "sphere").display());
    let (scene, assets) = load_scene(&path, None, 0.0).expect("loading the generated scene");
    let ctx = Context::new(&ContextDesc { validation: false, gpu: None, surface_extensions: vec![], max_api: None });
    match ctx {
        Ok(ctx) => {
            // A tiny target: the GPU side is not what is measured, only waited for.
            let mut renderer = Renderer::new(&ctx.device, &RendererDesc::headless(64, 36)).expect("renderer");
            let gpu = SceneGpu::upload(&mut renderer, &assets, &scene).expect("uploading the scene");
            let frame = gpu.frame(&scene, &assets);
            for _ in 0..3 {
                renderer.render_and_wait(&frame).expect("warm-up frame");
            }
            let reports: Vec<FrameReport> = (0..30).map(|_| renderer.render_and_wait(&frame).expect("frame")).collect();
            let last = reports.last().unwrap();
            println!(
                "frame_prep: {} on {}, {} objects, {} drawn, {} culled",
                path.display(),
                ctx.device.info.name,
                frame.objects.len(),
                last.gbuffer.draws,
                last.gbuffer.culled
            );
            for step in STEPS {
                println!(
                    "  {step:8} median {:.3} ms over 30 frames",
                    median(reports.iter().map(|r| cpu_ms(r, step)).collect())
                );
            }
            let total: Vec<f64> = reports.iter().map(|r| STEPS.iter().map(|s| cpu_ms(r, s)).sum()).collect();
            println!("  prepare+upload+record median {:.3} ms", median(total));
            let gpu_ms: Vec<f64> =
                reports.iter().map(|r| r.passes.iter().filter(|p| p.depth == 0).map(|p| p.ms).sum()).collect();
            println!("  (GPU frame median {:.2} ms, not part of the measurement)", median(gpu_ms));

            let mut group = c.benchmark_group("frame_prep_10k");
            group.sample_size(10).measurement_time(Duration::from_millis(300)).warm_up_time(Duration::from_millis(100));
            for step in ["prepare", "prepare+upload+record"] {
                group.bench_function(format!("renderer/{step}"), |b| {
                    b.iter_custom(|iters| {
                        let mut total = 0.0;
                        for _ in 0..iters {
                            let r = renderer.render_and_wait(&frame).expect("frame");
                            total += match step {
                                "prepare" => cpu_ms(&r, "prepare"),
                                _ => STEPS.iter().map(|s| cpu_ms(&r, s)).sum(),
                            };
                        }
                        Duration::from_secs_f64(total / 1e3)
                    })
                });
            }
            group.finish();
            drop(renderer);
        }
        Err(e) => println!("frame_prep: no Vulkan device ({e}); measuring the CPU replica only"),
    }

    // The CPU part alone, over the same objects: world boxes, cull, keys, rebuild.
    // Built without a device: world matrices and the camera straight from the scene graph.
    let render: Vec<(glam::Mat4, u32)> = (0..OBJECTS)
        .map(|i| {
            let node = scene.find(&format!("o{i}")).expect("generated object");
            (scene.world_matrix(node), (i % 8) as u32)
        })
        .collect();
    let instance = scene.camera(&assets);
    let camera = piazza::render::CameraView { world: instance.world, projection: instance.camera.projection };
    let unit = Aabb { min: glam::Vec3::splat(-0.5), max: glam::Vec3::splat(0.5) };
    let mut boxes = AabbSoa::default();
    let mut visible = Vec::new();
    let mut keys: Vec<Option<SortKey>> = Vec::new();
    let mut list = DrawList::new();
    let mut step = || {
        boxes.clear();
        for (world, _) in &render {
            boxes.push(&unit.transformed(world));
        }
        visible.clear();
        Frustum::from_camera(&camera, 16.0 / 9.0).visible_indices(&boxes, &mut visible);
        let view = camera.view();
        keys.clear();
        keys.resize(render.len(), None);
        for &i in &visible {
            let (world, material) = render[i as usize];
            let ids = KeyIds { pass: 1, pipeline: 0, material, mesh: 0 };
            let depth = -view.transform_point3(world.w_axis.truncate()).z;
            keys[i as usize] = SortKey::opaque(ids, depth).ok();
        }
        list.rebuild(&keys);
        list.len()
    };
    let started = Instant::now();
    println!("cpu_replica: {} of {OBJECTS} visible ({:?} first run)", step(), started.elapsed());
    let mut group = c.benchmark_group("frame_prep_10k");
    group.measurement_time(Duration::from_secs(2)).warm_up_time(Duration::from_millis(500));
    group.bench_function("cpu_replica/cull+keys+rebuild", |b| b.iter_batched(|| (), |_| step(), BatchSize::SmallInput));
    group.finish();
}

criterion_group!(benches, bench_frame_prep);
criterion_main!(benches);
