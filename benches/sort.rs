//! Draw-list sorting: 10k draws over 8 pipelines and 64 materials, sorted from random order and
//! re-sorted from last frame's order (exactly sorted, or with depths moved by a camera step),
//! with Rust's stable sort (driftsort) and `sort_unstable` (ipnsort) side by side. Prints the
//! binds a walk of the list costs unsorted and sorted once. `cargo bench --bench sort`.

use std::time::Duration;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use piazza::render::draw_list::{DrawEntry, DrawList, KeyIds, SortKey};

mod common;
use common::Rng;

const DRAWS: u32 = 10_000;

/// Each draw: a material of 64 (material m uses pipeline m % 8: a material names its shader),
/// one of 200 meshes, a depth 0.5..200.
fn scene(rng: &mut Rng) -> Vec<(KeyIds, f32)> {
    (0..DRAWS)
        .map(|_| {
            let material = rng.below(64);
            let ids = KeyIds { pass: 1, pipeline: material % 8, material, mesh: rng.below(200) };
            (ids, 0.5 + 199.5 * rng.unit())
        })
        .collect()
}

fn entries(draws: &[(KeyIds, f32)]) -> Vec<DrawEntry> {
    let key = |ids: KeyIds, depth: f32| SortKey::opaque(ids, depth).unwrap_or_default();
    draws.iter().zip(0u32..).map(|(&(ids, depth), draw)| DrawEntry { key: key(ids, depth), draw }).collect()
}

fn bench_sort(c: &mut Criterion) {
    let mut rng = Rng(1);
    let draws = scene(&mut rng);
    let random = entries(&draws);
    let mut sorted = random.clone();
    sorted.sort_unstable();
    // Next frame after a small camera step: every depth moves by up to 1%, in last frame's order.
    let moved_draws: Vec<(KeyIds, f32)> = draws.iter().map(|&(ids, d)| (ids, d * (0.99 + 0.02 * rng.unit()))).collect();
    let moved_keys = entries(&moved_draws);
    let moved: Vec<DrawEntry> =
        sorted.iter().map(|e| DrawEntry { key: moved_keys[e.draw as usize].key, draw: e.draw }).collect();

    let walk = |list: &[DrawEntry]| {
        let mut l = DrawList::new();
        list.iter().for_each(|e| l.push(e.key, e.draw));
        l.bind_counts()
    };
    let misordered = moved.windows(2).filter(|w| w[0] > w[1]).count();
    println!("binds unsorted: {:?}", walk(&random));
    println!("binds sorted:   {:?}", walk(&sorted));
    println!("camera step: {misordered} of {DRAWS} adjacent pairs out of order in last frame's order");

    let mut group = c.benchmark_group("sort_10k_draws");
    let cases: [(&str, &Vec<DrawEntry>); 3] = [("random", &random), ("sorted", &sorted), ("camera_step", &moved)];
    for (name, input) in cases {
        group.bench_function(format!("{name}/stable"), |b| {
            b.iter_batched_ref(|| input.clone(), |v| v.sort(), BatchSize::LargeInput)
        });
        group.bench_function(format!("{name}/unstable"), |b| {
            b.iter_batched_ref(|| input.clone(), |v| v.sort_unstable(), BatchSize::LargeInput)
        });
    }
    // The whole per-frame path: keys in, last frame's list updated, sorted.
    let keys: Vec<Option<SortKey>> = moved_keys.iter().map(|e| Some(e.key)).collect();
    let mut last_frame = DrawList::new();
    sorted.iter().for_each(|e| last_frame.push(e.key, e.draw));
    group.bench_function("camera_step/DrawList::rebuild", |b| {
        b.iter_batched_ref(|| last_frame.clone(), |l| l.rebuild(&keys), BatchSize::LargeInput)
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().measurement_time(Duration::from_secs(2)).warm_up_time(Duration::from_millis(500));
    targets = bench_sort
}
criterion_main!(benches);
