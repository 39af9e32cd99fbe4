//! Draw sorting at two list sizes, 10k and 100k draws, over the same realistic state counts
//! (8 pipelines, 64 materials, 200 meshes): sorting from random order, re-sorting a coherent
//! list (last frame's order after a camera step, through `DrawList::rebuild`, the renderer's
//! per-frame path) and re-sorting a list that is already sorted. Prints the binds a walk of each
//! list costs (unsorted, sorted) beside the times. `cargo bench --bench draw_sort`.

use std::time::Duration;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use piazza::render::draw_list::{DrawEntry, DrawList, KeyIds, SortKey};

mod common;
use common::Rng;

const PIPELINES: u32 = 8;
const MATERIALS: u32 = 64;
const MESHES: u32 = 200;

/// `n` draws: a material of 64 (material m uses pipeline m % 8), a mesh of 200, depth 0.5..200.
fn scene(rng: &mut Rng, n: u32) -> Vec<(KeyIds, f32)> {
    (0..n)
        .map(|_| {
            let material = rng.below(MATERIALS);
            let ids = KeyIds { pass: 1, pipeline: material % PIPELINES, material, mesh: rng.below(MESHES) };
            (ids, 0.5 + 199.5 * rng.unit())
        })
        .collect()
}

fn keys(draws: &[(KeyIds, f32)]) -> Vec<SortKey> {
    draws.iter().map(|&(ids, depth)| SortKey::opaque(ids, depth).expect("ids fit the key")).collect()
}

fn list(entries: impl IntoIterator<Item = DrawEntry>) -> DrawList {
    let mut l = DrawList::new();
    entries.into_iter().for_each(|e| l.push(e.key, e.draw));
    l
}

fn bench_size(c: &mut Criterion, n: u32) {
    let mut rng = Rng(u64::from(n));
    let draws = scene(&mut rng, n);
    let first = keys(&draws);
    let random: Vec<DrawEntry> = first.iter().zip(0u32..).map(|(&key, draw)| DrawEntry { key, draw }).collect();
    let mut sorted = list(random.iter().copied());
    sorted.sort();
    // The next frame after a small camera step: every depth moves by up to +-1%.
    let moved: Vec<Option<SortKey>> =
        keys(&draws.iter().map(|&(ids, d)| (ids, d * (0.99 + 0.02 * rng.unit()))).collect::<Vec<_>>())
            .into_iter()
            .map(Some)
            .collect();
    let coherent: Vec<DrawEntry> =
        sorted.entries().iter().map(|e| DrawEntry { key: moved[e.draw as usize].unwrap(), draw: e.draw }).collect();
    let inversions = coherent.windows(2).filter(|w| w[0] > w[1]).count();

    let unsorted_binds = list(random.iter().copied()).bind_counts();
    let sorted_binds = sorted.bind_counts();
    let mut after = sorted.clone();
    after.rebuild(&moved);
    println!("draw_sort {n} draws ({PIPELINES} pipelines, {MATERIALS} materials, {MESHES} meshes):");
    println!("  binds random order: {unsorted_binds:?}");
    println!("  binds sorted:       {sorted_binds:?}");
    println!("  binds after rebuild (coherent): {:?}", after.bind_counts());
    println!(
        "  pipeline binds random / sorted = {:.0}x; coherent input: {inversions} of {n} adjacent pairs inverted",
        f64::from(unsorted_binds.pipelines) / f64::from(sorted_binds.pipelines.max(1))
    );

    let mut group = c.benchmark_group(format!("draw_sort_{}k", n / 1000));
    group.bench_function("random/sort_unstable", |b| {
        b.iter_batched_ref(|| random.clone(), |v| v.sort_unstable(), BatchSize::LargeInput)
    });
    group.bench_function("random/DrawList::sort", |b| {
        b.iter_batched_ref(|| list(random.iter().copied()), |l| l.sort(), BatchSize::LargeInput)
    });
    group.bench_function("coherent/DrawList::rebuild", |b| {
        b.iter_batched_ref(|| sorted.clone(), |l| l.rebuild(&moved), BatchSize::LargeInput)
    });
    group.bench_function("coherent/DrawList::resort", |b| {
        b.iter_batched_ref(|| list(coherent.iter().copied()), |l| l.resort(), BatchSize::LargeInput)
    });
    group.bench_function("sorted/DrawList::resort", |b| {
        b.iter_batched_ref(|| sorted.clone(), |l| l.resort(), BatchSize::LargeInput)
    });
    group.finish();
}

fn bench_draw_sort(c: &mut Criterion) {
    bench_size(c, 10_000);
    bench_size(c, 100_000);
}

criterion_group! {
    name = benches;
    config = Criterion::default().measurement_time(Duration::from_secs(2)).warm_up_time(Duration::from_millis(500));
    targets = bench_draw_sort
}
criterion_main!(benches);
