//! What a shader hot reload costs, step by step: finding the shaders an edit reaches (the
//! include scan over `glsl/`), compiling one with shaderc as build.rs does, and rebuilding the
//! pipelines that run it on a real device (one pipeline for `post/tonemap.frag`, twelve for
//! `fullscreen.vert`). The viewer adds its polling on top: a change is seen within one 250 ms
//! poll and acted on after one more (the settle).
//!
//! Run: `cargo bench --bench shader_reload -- --measurement-time 3`. Lavapipe caches compiled
//! pipelines in Mesa's shader cache, so repeated rebuilds measure cache hits unless
//! `MESA_SHADER_CACHE_DISABLE=true` is set.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use piazza::render::{Renderer, RendererDesc};
use piazza::shaders::compile::GlslCompiler;
use piazza::shaders::reload::ShaderSources;
use piazza::shaders::{self, Spirv};
use piazza::vk::{Context, ContextDesc};
use std::path::{Path, PathBuf};

fn glsl() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl")
}

fn bench_shader_reload(c: &mut Criterion) {
    let sources = ShaderSources::new(&glsl()).expect("shader sources");
    let mut group = c.benchmark_group("shader_reload");
    let header = [glsl().join("common/shared.glsl")];
    group.bench_function("affected_by_shared_glsl", |b| b.iter(|| black_box(sources.affected(&header))));
    let compiler = GlslCompiler::new(&glsl(), "glsl/", true).expect("compiler");
    for spirv in [shaders::POST_TONEMAP_FRAG, shaders::LIGHTING_FRAG, shaders::FULLSCREEN_VERT] {
        group.bench_function(format!("compile/{}", spirv.name), |b| {
            b.iter(|| black_box(compiler.compile(Path::new(spirv.name)).expect("compiles")))
        });
    }
    match Context::new(&ContextDesc { validation: false, gpu: None, surface_extensions: vec![], max_api: None }) {
        Ok(ctx) => {
            let mut renderer = Renderer::new(&ctx.device, &RendererDesc::headless(64, 36)).expect("renderer");
            for spirv in [shaders::POST_TONEMAP_FRAG, shaders::FULLSCREEN_VERT] {
                // The build's own words: the library keeps no replacement, the pipelines rebuild.
                let same: Vec<(Spirv, Vec<u32>)> = vec![(spirv, spirv.words.to_vec())];
                let rebuilt = renderer.replace_shaders(&same).expect("rebuild");
                println!(
                    "rebuilding for {} remakes {} pipelines on {}",
                    spirv.name,
                    rebuilt.len(),
                    ctx.device.info.name
                );
                group.bench_function(format!("rebuild/{}", spirv.name), |b| {
                    b.iter(|| black_box(renderer.replace_shaders(&same).expect("rebuild")))
                });
            }
        }
        Err(e) => println!("shader_reload: no Vulkan device, pipeline rebuilds not measured: {e}"),
    }
    group.finish();
}

criterion_group!(benches, bench_shader_reload);
criterion_main!(benches);
