//! OBJ loading with and without the mesh cache: tobj's parse alone, piazza's whole load (parse,
//! vertex assembly, normals where missing, tangents), and a load from the binary mesh cache
//! (`src/assets/mesh_cache.rs`), on the generated tower (`assets/meshes/tower.obj`, the largest
//! generated mesh) and its MTL-free geometry.
//!
//! Run: `cargo bench --bench obj_load -- --measurement-time 2`

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use piazza::assets::load_obj;
use piazza::assets::mesh_cache::MeshCache;
use std::io::{BufReader, Cursor};
use std::path::Path;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let obj = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes/tower.obj");
    let bytes = std::fs::read(&obj).expect("assets/meshes/tower.obj (cargo run --release --bin gen-assets)");
    let cache_dir = std::env::temp_dir().join(format!("piazza-bench-mesh-cache-{}", std::process::id()));
    let cache = MeshCache::new(&cache_dir);
    cache.store(&obj, &load_obj(&obj).expect("the tower loads"));
    assert!(cache.load(&obj).is_some(), "the bench needs a warm cache entry");

    let mut group = c.benchmark_group("obj_load");
    group.measurement_time(Duration::from_secs(2)).sample_size(30);
    group.bench_function("tobj_parse", |b| {
        b.iter(|| {
            let mut reader = BufReader::new(Cursor::new(&bytes));
            black_box(tobj::load_obj_buf(&mut reader, &tobj::GPU_LOAD_OPTIONS, |_| Ok(Default::default())).ok())
        })
    });
    group.bench_function("load_with_tangents", |b| b.iter(|| black_box(load_obj(&obj).ok())));
    group.bench_function("mesh_cache_hit", |b| b.iter(|| black_box(cache.load(&obj))));
    group.finish();
    let _ = std::fs::remove_dir_all(&cache_dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
