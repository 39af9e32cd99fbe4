//! Frustum culling of 100k world boxes, three ways in one run: the branchless p-vertex test over
//! structure-of-arrays, the per-box test that stops at the first rejecting plane (array of
//! structs), and bounding spheres over structure-of-arrays. Prints how many each keeps once.
//! `cargo bench --bench cull`.

use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use glam::Vec3;
use piazza::assets::mesh::Aabb;
use piazza::render::cull::{AabbSoa, Frustum, SphereSoa};
use piazza::render::CameraView;

const BOXES: usize = 100_000;

/// SplitMix64: deterministic data without a dependency.
struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }
}

fn bench_cull(c: &mut Criterion) {
    // A city block of objects around the camera: 100k boxes 0.5..8 units in a 400-unit cube.
    let mut rng = Rng(3);
    let boxes: Vec<Aabb> = (0..BOXES)
        .map(|_| {
            let centre = Vec3::new(rng.range(-200.0, 200.0), rng.range(-200.0, 200.0), rng.range(-200.0, 200.0));
            let half = Vec3::new(rng.range(0.25, 4.0), rng.range(0.25, 4.0), rng.range(0.25, 4.0));
            Aabb { min: centre - half, max: centre + half }
        })
        .collect();
    let soa: AabbSoa = boxes.iter().copied().collect();
    let mut spheres = SphereSoa::default();
    boxes.iter().for_each(|b| spheres.push_aabb(b));
    let camera = CameraView::look_at(Vec3::new(0.0, 2.0, 0.0), Vec3::new(1.0, 1.5, -3.0), 60.0);
    let frustum = Frustum::from_view_projection(&camera.view_projection(16.0 / 9.0));

    let mut visible = Vec::with_capacity(BOXES);
    frustum.visible_indices(&soa, &mut visible);
    let by_box = visible.len();
    frustum.visible_sphere_indices(&spheres, &mut visible);
    let by_sphere = visible.len();
    println!(
        "kept of {BOXES}: boxes {by_box} ({:.1}%), spheres {by_sphere} ({:+.1}% more than boxes)",
        100.0 * by_box as f64 / BOXES as f64,
        100.0 * (by_sphere as f64 / by_box as f64 - 1.0)
    );

    let mut group = c.benchmark_group("cull_100k_boxes");
    group.bench_function("soa_branchless", |b| b.iter(|| frustum.visible_indices(&soa, &mut visible)));
    group.bench_function("aos_early_out", |b| {
        b.iter(|| {
            visible.clear();
            visible.extend(boxes.iter().zip(0u32..).filter(|(b, _)| frustum.intersects(b)).map(|(_, i)| i));
        })
    });
    group.bench_function("soa_sphere", |b| b.iter(|| frustum.visible_sphere_indices(&spheres, &mut visible)));
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_millis(500));
    targets = bench_cull
}
criterion_main!(benches);
