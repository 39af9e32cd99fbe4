//! The frame graph's own CPU work, hot, without a device: the demo's graph at 1280x720 (its
//! shape read from `benches/data/demo_graph.json`, written by `piazza graph scenes/piazza.jsonc
//! --size 1280x720 --json`: 22 passes over 29 resources, the targets and Hi-Z's pyramid in their blocks of shared
//! memory) declared pass by pass, then checked, culled and tested against its blocks
//! (`Graph::transients_to_remake`, what every frame runs before recording). What `profile`
//! reports as `declare_ms` adds the passes' own preparation and the frame's cold caches.
//! `cargo bench --bench frame_graph -- --measurement-time 3`.

use ash::vk;
use ash::vk::Handle as _;
use criterion::{criterion_group, criterion_main, Criterion};
use piazza::render::graph::{AliasSlot, Graph, Handle, Lifetime, Queue, ResourceId, State};
use piazza::vk::barrier::{BufferAccess, ImageAccess};
use serde_json::Value;
use std::cell::Cell;
use std::collections::HashMap;
use std::hint::black_box;
use std::rc::Rc;
use std::time::Duration;

/// Names are leaked once as the shape is read, as a frame's are literals.
struct ResourceShape {
    name: &'static str,
    lifetime: Lifetime,
    image: bool,
    block: Option<u32>,
    exported: bool,
    /// The image it is a mip of (Hi-Z's levels): the parts of one image share one handle.
    part_of: Option<&'static str>,
}

/// A pass: its name, queue and uses (resource, reads, writes).
struct PassShape {
    name: &'static str,
    queue: Queue,
    uses: Vec<(String, bool, bool)>,
}

struct Shape {
    resources: Vec<ResourceShape>,
    passes: Vec<PassShape>,
}

fn shape() -> Shape {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/data/demo_graph.json");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let json: Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"));
    let resources = json["resources"]
        .as_array()
        .expect("resources")
        .iter()
        .map(|r| {
            let lifetime = match r["lifetime"].as_str() {
                Some("transient") => Lifetime::Transient,
                Some("history") => Lifetime::History,
                _ => Lifetime::Imported,
            };
            // The culler's buffers are the graph's only buffers in the demo.
            let image = !r["name"].as_str().unwrap_or("").starts_with("cull_");
            let block = r["memory_block"].as_u64().map(|b| b as u32);
            let name = leak(r["name"].as_str().unwrap_or(""));
            let part_of = r["part_of"].as_str().map(leak);
            ResourceShape { name, lifetime, image, block, exported: r["exported"] == true, part_of }
        })
        .collect();
    let name = |e: &Value| e.as_str().or_else(|| e["resource"].as_str()).unwrap_or("").to_string();
    let passes = json["passes"]
        .as_array()
        .expect("passes")
        .iter()
        .map(|p| {
            let queue = match p["queue"].as_str() {
                Some("compute") => Queue::Compute,
                Some("transfer") => Queue::Transfer,
                _ => Queue::Graphics,
            };
            let reads: Vec<String> = p["reads"].as_array().unwrap().iter().map(name).collect();
            let writes: Vec<String> = p["writes"].as_array().unwrap().iter().map(name).collect();
            let mut uses: Vec<(String, bool, bool)> =
                reads.iter().map(|r| (r.clone(), true, writes.contains(r))).collect();
            uses.extend(writes.iter().filter(|w| !reads.contains(w)).map(|w| (w.clone(), false, true)));
            PassShape { name: leak(p["name"].as_str().unwrap_or("")), queue, uses }
        })
        .collect();
    Shape { resources, passes }
}

/// The graph of `shape`, declared as a frame declares it: resources, then passes with their
/// uses and a record closure each.
fn declare(shape: &Shape, blocks: &[AliasSlot]) -> Graph<'static> {
    let mut g = Graph::default();
    let range =
        vk::ImageSubresourceRange::default().aspect_mask(vk::ImageAspectFlags::COLOR).level_count(1).layer_count(1);
    let extent = vk::Extent2D { width: 1280, height: 720 };
    let mut ids: HashMap<&str, ResourceId> = HashMap::new();
    for (i, r) in shape.resources.iter().enumerate() {
        let (name, lifetime) = (r.name, &r.lifetime);
        let id = if r.image {
            let first_part = r.part_of.and_then(|of| shape.resources.iter().position(|s| s.part_of == Some(of)));
            let raw = vk::Image::from_raw(first_part.unwrap_or(i) as u64 + 1);
            let handle = Handle::Image { raw, range, format: vk::Format::R16G16B16A16_SFLOAT, extent };
            let state = State::Image(Rc::new(Cell::new(ImageAccess::Undefined)));
            let id = g.resource(name, *lifetime, handle, state);
            if let Some(b) = r.block {
                g.set_alias(id, blocks[b as usize].clone());
            }
            id
        } else {
            let handle = Handle::Buffer { raw: vk::Buffer::from_raw(i as u64 + 1), size: 4096 };
            g.resource(name, *lifetime, handle, State::Buffer(Rc::new(Cell::new(None))))
        };
        if r.exported {
            g.export(id);
        }
        ids.insert(name, id);
    }
    for p in &shape.passes {
        let mut pass = g.pass(p.name, p.queue);
        for (resource, reads, writes) in &p.uses {
            let id = ids[resource.as_str()];
            let image = shape.resources[id_index(&shape.resources, resource)].image;
            pass = match (image, reads, writes) {
                (true, true, true) => pass.modify(id, ImageAccess::ColorAttachmentWrite),
                (true, false, _) => pass.write(id, ImageAccess::ColorAttachmentWrite),
                (true, true, false) => pass.read(id, ImageAccess::FragmentSampled),
                (false, true, true) => pass.modify_buffer(id, BufferAccess::ComputeReadWrite),
                (false, false, _) => pass.write_buffer(id, BufferAccess::TransferDst),
                (false, true, false) => pass.read_buffer(id, BufferAccess::ShaderRead),
            };
        }
        pass.record(|_| Ok(()));
    }
    g
}

fn leak(name: &str) -> &'static str {
    Box::leak(name.to_string().into_boxed_str())
}

fn id_index(resources: &[ResourceShape], name: &str) -> usize {
    resources.iter().position(|r| r.name == name).expect("a resource the passes name")
}

fn bench(c: &mut Criterion) {
    let shape = shape();
    let blocks: Vec<AliasSlot> = (0..8).map(|heap| AliasSlot { heap, last_use: Rc::new(Cell::default()) }).collect();
    let g = declare(&shape, &blocks);
    assert_eq!(g.transients_to_remake(false).expect("the demo's graph checks"), None, "its blocks fit its lives");
    println!("demo graph: {} passes, {} resources", shape.passes.len(), shape.resources.len());
    let mut group = c.benchmark_group("frame_graph");
    group.bench_function("declare_demo", |b| b.iter(|| black_box(declare(&shape, &blocks))));
    group.bench_function("check_demo", |b| b.iter(|| black_box(g.transients_to_remake(false).unwrap())));
    group.bench_function("declare_and_check_demo", |b| {
        b.iter(|| {
            let g = declare(&shape, &blocks);
            black_box(g.transients_to_remake(false).unwrap())
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_millis(500));
    targets = bench
}
criterion_main!(benches);
