//! The demo scene (`scenes/piazza.jsonc`) from JSON to CPU-resident assets (`load_scene`: the
//! scene file, every OBJ parsed with normals and tangents, every texture decoded with its mips)
//! and from there to GPU-resident (`SceneGpu::upload` into a fresh renderer: meshes, textures,
//! materials, the skybox; the renderer's own creation is set-up, not measured). Also prints the
//! whole path once. `cargo bench --bench scene_load`.

use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use piazza::app::headless::load_scene;
use piazza::render::scene_upload::SceneGpu;
use piazza::render::{Renderer, RendererDesc};
use piazza::vk::{Context, ContextDesc};

fn bench_scene_load(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/piazza.jsonc");
    let mut group = c.benchmark_group("scene_load");
    group.sample_size(10).measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_millis(500));
    group.bench_function("piazza/json_to_cpu", |b| b.iter(|| load_scene(&path, None, 0.0).expect("loading")));

    match Context::new(&ContextDesc { validation: false, gpu: None, surface_extensions: vec![], max_api: None }) {
        Ok(ctx) => {
            let (scene, assets) = load_scene(&path, None, 0.0).expect("loading");
            let fresh = || Renderer::new(&ctx.device, &RendererDesc::headless(320, 180)).expect("renderer");
            let started = Instant::now();
            let (scene2, assets2) = load_scene(&path, None, 0.0).expect("loading");
            let cpu_ms = started.elapsed().as_secs_f64() * 1e3;
            let mut r = fresh();
            let up = Instant::now();
            SceneGpu::upload(&mut r, &assets2, &scene2).expect("upload");
            ctx.device.wait_idle().expect("idle");
            let gpu_ms = up.elapsed().as_secs_f64() * 1e3;
            println!(
                "scene_load once on {}: json->cpu {cpu_ms:.1} ms, cpu->gpu {gpu_ms:.1} ms, total {:.1} ms",
                ctx.device.info.name,
                cpu_ms + gpu_ms
            );
            drop(r);
            group.bench_function("piazza/cpu_to_gpu", |b| {
                b.iter_batched(
                    fresh,
                    |mut r| {
                        SceneGpu::upload(&mut r, &assets, &scene).expect("upload");
                        ctx.device.wait_idle().expect("idle");
                        r
                    },
                    BatchSize::PerIteration,
                )
            });
        }
        Err(e) => println!("scene_load: no Vulkan device ({e}); JSON to CPU only"),
    }
    group.finish();
}

criterion_group!(benches, bench_scene_load);
criterion_main!(benches);
