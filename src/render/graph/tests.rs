use super::check::{check, GraphError};
use super::declare::*;
use super::execute::span_steps;
use super::plan::plan;
use crate::vk::barrier::{BufferAccess, ImageAccess};
use ash::vk;
use ash::vk::Handle as _;
use std::cell::Cell;
use std::rc::Rc;

fn image(n: u64) -> Handle {
    let range =
        vk::ImageSubresourceRange::default().aspect_mask(vk::ImageAspectFlags::COLOR).level_count(1).layer_count(1);
    let extent = vk::Extent2D { width: 4, height: 2 };
    Handle::Image { raw: vk::Image::from_raw(n), range, format: vk::Format::R16G16B16A16_SFLOAT, extent }
}

fn add_image(g: &mut Graph<'static>, name: &'static str, lifetime: Lifetime, n: u64) -> ResourceId {
    g.resource(name, lifetime, image(n), State::Image(Rc::new(Cell::new(ImageAccess::Undefined))))
}

fn add_buffer(g: &mut Graph<'static>, name: &'static str, lifetime: Lifetime, n: u64) -> ResourceId {
    let handle = Handle::Buffer { raw: vk::Buffer::from_raw(n), size: 256 };
    g.resource(name, lifetime, handle, State::Buffer(Rc::new(Cell::new(None))))
}

/// gbuffer writes albedo and depth; lighting reads both into hdr; tonemap reads hdr into the
/// exported output; `unused` writes something nobody reads.
fn deferred() -> (Graph<'static>, [ResourceId; 5]) {
    let mut g: Graph<'static> = Graph::default();
    let albedo = add_image(&mut g, "albedo", Lifetime::Transient, 1);
    let depth = add_image(&mut g, "depth", Lifetime::Transient, 2);
    let hdr = add_image(&mut g, "hdr", Lifetime::Transient, 3);
    let output = add_image(&mut g, "output", Lifetime::Transient, 4);
    let scratch = add_image(&mut g, "scratch", Lifetime::Transient, 5);
    g.export(output);
    g.pass("gbuffer", Queue::Graphics)
        .write(albedo, ImageAccess::ColorAttachmentWrite)
        .write(depth, ImageAccess::DepthAttachmentWrite)
        .record(|_| Ok(()));
    g.pass("unused", Queue::Graphics)
        .read(albedo, ImageAccess::FragmentSampled)
        .write(scratch, ImageAccess::ColorAttachmentWrite)
        .record(|_| Ok(()));
    g.pass("lighting", Queue::Graphics)
        .read(albedo, ImageAccess::FragmentSampled)
        .read(depth, ImageAccess::DepthTestedSampled)
        .write(hdr, ImageAccess::ColorAttachmentWrite)
        .record(|_| Ok(()));
    g.pass("post/tonemap", Queue::Graphics)
        .read(hdr, ImageAccess::FragmentSampled)
        .read(depth, ImageAccess::DepthTestedSampled)
        .write(output, ImageAccess::ColorAttachmentWrite)
        .record(|_| Ok(()));
    (g, [albedo, depth, hdr, output, scratch])
}

fn decls<'g>(g: &'g Graph<'static>) -> Vec<&'g PassDecl> {
    g.declarations().collect()
}

#[test]
fn a_read_of_a_transient_nobody_wrote_names_the_pass_and_the_resource() {
    let mut g: Graph<'static> = Graph::default();
    let ao = add_image(&mut g, "ao", Lifetime::Transient, 1);
    let hdr = add_image(&mut g, "hdr", Lifetime::Transient, 2);
    g.pass("lighting", Queue::Graphics)
        .read(ao, ImageAccess::FragmentSampled)
        .write(hdr, ImageAccess::ColorAttachmentWrite)
        .record(|_| Ok(()));
    let err = check(g.resources(), &decls(&g)).unwrap_err();
    assert_eq!(err, GraphError::ReadBeforeWrite { pass: "lighting".into(), resource: "ao".into() });
    assert_eq!(err.to_string(), "pass lighting reads ao, which no earlier pass of the frame writes");
}

#[test]
fn an_imported_or_history_resource_may_be_read_before_it_is_written() {
    let mut g: Graph<'static> = Graph::default();
    let env = add_image(&mut g, "environment", Lifetime::Imported, 1);
    let visible = add_buffer(&mut g, "visibility", Lifetime::History, 2);
    let out = add_image(&mut g, "output", Lifetime::Transient, 3);
    g.export(out);
    g.pass("cull", Queue::Compute).modify_buffer(visible, BufferAccess::ComputeReadWrite).record(|_| Ok(()));
    g.pass("sky", Queue::Graphics)
        .read(env, ImageAccess::FragmentSampled)
        .write(out, ImageAccess::ColorAttachmentWrite)
        .record(|_| Ok(()));
    assert_eq!(check(g.resources(), &decls(&g)), Ok(vec![true, true]), "history writers are kept for the next frame");
}

#[test]
fn a_pass_whose_writes_nothing_reads_is_culled_and_the_rest_kept() {
    let (g, _) = deferred();
    assert_eq!(check(g.resources(), &decls(&g)), Ok(vec![true, false, true, true]));
}

#[test]
fn side_effects_keep_a_pass_and_what_it_reads() {
    let mut g: Graph<'static> = Graph::default();
    let a = add_image(&mut g, "a", Lifetime::Transient, 1);
    let b = add_image(&mut g, "b", Lifetime::Transient, 2);
    g.pass("write a", Queue::Graphics).write(a, ImageAccess::ColorAttachmentWrite).record(|_| Ok(()));
    g.pass("overwrite a", Queue::Graphics).write(a, ImageAccess::ColorAttachmentWrite).record(|_| Ok(()));
    g.pass("write b", Queue::Graphics).write(b, ImageAccess::ColorAttachmentWrite).record(|_| Ok(()));
    g.pass("readback", Queue::Transfer).read(a, ImageAccess::TransferSrc).side_effects().record(|_| Ok(()));
    // The first write of `a` is discarded by the second before anyone reads it.
    assert_eq!(check(g.resources(), &decls(&g)), Ok(vec![false, true, false, true]));
}

#[test]
fn two_passes_of_one_name_are_refused() {
    let mut g: Graph<'static> = Graph::default();
    let a = add_image(&mut g, "a", Lifetime::Imported, 1);
    for _ in 0..2 {
        g.pass("hud", Queue::Graphics).modify(a, ImageAccess::ColorAttachmentWrite).side_effects().record(|_| Ok(()));
    }
    assert_eq!(check(g.resources(), &decls(&g)), Err(GraphError::DuplicatePass { pass: "hud".into() }));
}

#[test]
fn barriers_follow_each_resource_from_its_last_use() {
    let (g, [albedo, depth, hdr, output, _]) = deferred();
    let d = decls(&g);
    let kept = check(g.resources(), &d).unwrap();
    let plan1 = plan(g.resources(), &d, &kept);
    let img = Access::Image;
    use ImageAccess as I;
    // First frame: every image comes from UNDEFINED; the culled pass plans nothing.
    assert_eq!(
        plan1[0].iter().map(|t| (t.resource, t.from, t.to, t.discard)).collect::<Vec<_>>(),
        vec![
            (albedo, img(I::Undefined), img(I::ColorAttachmentWrite), true),
            (depth, img(I::Undefined), img(I::DepthAttachmentWrite), true),
        ]
    );
    assert!(plan1[1].is_empty());
    assert_eq!(
        plan1[2].iter().map(|t| (t.resource, t.from, t.to)).collect::<Vec<_>>(),
        vec![
            (albedo, img(I::ColorAttachmentWrite), img(I::FragmentSampled)),
            (depth, img(I::DepthAttachmentWrite), img(I::DepthTestedSampled)),
            (hdr, img(I::Undefined), img(I::ColorAttachmentWrite)),
        ]
    );
    // Depth stays DepthTestedSampled from lighting to tonemap: two reads, no barrier.
    assert_eq!(plan1[3].iter().map(|t| t.resource).collect::<Vec<_>>(), vec![hdr, output]);
    // The second frame starts from where the first left every image.
    let plan2 = plan(g.resources(), &d, &kept);
    assert_eq!(plan2[0][0].from, img(I::FragmentSampled));
    assert_eq!(plan2[0][1].from, img(I::DepthTestedSampled));
    // Forgotten (a frame recorded but never submitted): from UNDEFINED again.
    let State::Image(albedo_state) = &g.resources()[0].state else { unreachable!() };
    albedo_state.set(I::Undefined);
    assert_eq!(plan(g.resources(), &d, &kept)[0][0].from, img(I::Undefined));
}

#[test]
fn writes_after_writes_are_ordered_and_reads_after_reads_are_not() {
    use super::plan::needs_barrier;
    use ImageAccess as I;
    let img = Access::Image;
    assert!(needs_barrier(img(I::ColorAttachmentWrite), img(I::ColorAttachmentWrite)), "two overlays in turn");
    assert!(needs_barrier(img(I::ComputeStorage), img(I::ComputeStorage)));
    assert!(!needs_barrier(img(I::FragmentSampled), img(I::FragmentSampled)));
    assert!(needs_barrier(img(I::FragmentSampled), img(I::DepthTestedSampled)), "a layout change");
    let buf = Access::Buffer;
    assert!(!needs_barrier(buf(BufferAccess::IndirectRead), buf(BufferAccess::IndirectRead)));
    assert!(needs_barrier(buf(BufferAccess::ComputeReadWrite), buf(BufferAccess::IndirectRead)));
}

#[test]
fn a_buffers_first_use_needs_no_barrier_and_later_ones_do() {
    let mut g: Graph<'static> = Graph::default();
    let commands = add_buffer(&mut g, "commands", Lifetime::Imported, 9);
    g.pass("cull", Queue::Compute)
        .modify_buffer(commands, BufferAccess::ComputeReadWrite)
        .side_effects()
        .record(|_| Ok(()));
    g.pass("draw", Queue::Graphics).read_buffer(commands, BufferAccess::IndirectRead).side_effects().record(|_| Ok(()));
    let d = decls(&g);
    let kept = check(g.resources(), &d).unwrap();
    let p = plan(g.resources(), &d, &kept);
    assert!(p[0].is_empty());
    assert_eq!(
        (p[1][0].from, p[1][0].to),
        (Access::Buffer(BufferAccess::ComputeReadWrite), Access::Buffer(BufferAccess::IndirectRead))
    );
    // Next frame, the culler waits for last frame's indirect reads.
    let p = plan(g.resources(), &d, &kept);
    assert_eq!(p[0][0].from, Access::Buffer(BufferAccess::IndirectRead));
}

#[test]
fn passes_under_one_path_share_its_spans() {
    let open = |s: &[&str]| s.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    assert_eq!(span_steps(&open(&[]), "post/bloom/down1", true), (0, 0));
    assert_eq!(span_steps(&open(&["post", "bloom", "down1"]), "post/bloom/down2", true), (1, 2));
    assert_eq!(span_steps(&open(&["post", "bloom", "mix"]), "post/tonemap", true), (2, 1));
    assert_eq!(span_steps(&open(&["post", "tonemap"]), "debug", true), (2, 0));
    assert_eq!(span_steps(&open(&["hud"]), "hud", true), (1, 0), "a leaf is never shared");
    // Untimed steps open their parents only, and share them.
    assert_eq!(span_steps(&open(&["gbuffer"]), "hiz/level0", false), (1, 0));
    assert_eq!(span_steps(&open(&["hiz"]), "hiz/level1", false), (0, 1));
    assert_eq!(span_steps(&open(&["hiz"]), "cull_late", true), (1, 0));
    assert_eq!(span_steps(&open(&["lighting"]), "neutral_ao", false), (1, 0), "no span at all");
}

#[test]
fn the_json_names_reads_writes_and_history_reads() {
    let mut g: Graph<'static> = Graph::default();
    let visible = add_buffer(&mut g, "visibility", Lifetime::History, 2);
    g.pass("cull", Queue::Compute).modify_buffer(visible, BufferAccess::ComputeReadWrite).record(|_| Ok(()));
    g.pass("cull_late", Queue::Compute).modify_buffer(visible, BufferAccess::ComputeReadWrite).record(|_| Ok(()));
    let view = super::export::GraphView::of(&g);
    let json = view.to_json();
    assert_eq!(json["passes"][0]["reads"][0], serde_json::json!({"resource": "visibility", "history": true}));
    assert_eq!(json["passes"][1]["reads"][0], serde_json::json!("visibility"), "this frame's, once written");
    assert_eq!(json["passes"][0]["writes"][0], serde_json::json!("visibility"));
    assert_eq!(json["passes"][0]["queue"], "compute");
    assert_eq!(json["imported"], serde_json::json!(["visibility"]));
    let dot = view.to_dot();
    assert!(dot.contains("\"r:visibility\" -> \"p:cull\" [style=dashed];"), "{dot}");
    assert!(dot.contains("\"r:visibility\" -> \"p:cull_late\";"), "{dot}");
}

#[test]
fn an_images_bytes_cover_its_mips_and_layers() {
    let Handle::Image { raw, range, format, .. } = image(1) else { unreachable!() };
    let extent = vk::Extent2D { width: 8, height: 4 };
    let range = range.level_count(3).layer_count(2);
    // (8*4 + 4*2 + 2*1) texels * 8 bytes * 2 layers.
    assert_eq!(Handle::Image { raw, range, format, extent }.bytes(), 42 * 8 * 2);
}

#[test]
fn transients_whose_lifetimes_do_not_overlap_share_memory_in_the_plan() {
    let (g, _) = deferred();
    let d = decls(&g);
    let kept = check(g.resources(), &d).unwrap();
    let plan = super::alias::plan(g.resources(), &super::transient::spans(g.resources(), &d, &kept));
    // Each test image is 4x2 RGBA16F: 64 bytes. albedo and depth live in passes 0-2, hdr 2-3,
    // output 3-end; scratch is only used by the culled pass, so it takes nothing.
    assert_eq!(plan.transient_bytes, 4 * 64);
    // albedo lives 0..=2, depth 0..=3 (tonemap reads it), hdr 2..=3, output 3..=end: albedo and
    // output can share a heap; nothing else can.
    assert_eq!((plan.heaps, plan.planned_bytes), (3, 3 * 64));
    // None of them is bound to shared memory: as bound, each takes its own.
    assert_eq!(plan.aliased_bytes, 4 * 64);
}

fn requirement(size: u64, types: u32) -> vk::MemoryRequirements {
    vk::MemoryRequirements { size, alignment: 256, memory_type_bits: types }
}

#[test]
fn images_share_a_block_only_when_their_lives_and_memory_types_allow() {
    use super::transient::plan_heaps;
    // a lives in passes 0-2, b 3-5, c 1-4 (overlapping both), d is never used, e accepts
    // another memory type, f lives alone.
    let reqs = [
        requirement(100, 0b01),
        requirement(80, 0b11),
        requirement(90, 0b01),
        requirement(10, 0b01),
        requirement(50, 0b10),
        requirement(70, 0b01),
    ];
    let lives = [Some((0, 2)), Some((3, 5)), Some((1, 4)), None, Some((0, 0)), Some((1, 4))];
    let heaps = plan_heaps(&reqs, &lives);
    // Largest first: a opens block 0; c overlaps a, opens another; b joins a; f overlaps both a
    // (1-4 vs 0-2) and c; d (unused) joins a's block; e's type matches none but b's, which is
    // in a's block (types narrowed to 0b01), so it stays alone.
    assert_eq!(heaps[0], heaps[1]);
    assert_eq!(heaps[0], heaps[3]);
    assert_ne!(heaps[0], heaps[2]);
    assert_eq!(heaps[0], Some(0), "blocks numbered by their first image");
    assert_eq!(heaps[2], None, "c shares with nobody: its own memory");
    assert_eq!((heaps[4], heaps[5]), (None, None));
}

/// `deferred()`'s albedo and hdr bound to one block (albedo lives in gbuffer-lighting, hdr in
/// lighting-tonemap: they meet in lighting) or, with `apart`, albedo with output (0-2, 3-end).
fn aliased(apart: bool) -> (Graph<'static>, [ResourceId; 5], super::transient::AliasSlot) {
    let (mut g, ids) = deferred();
    let slot = super::transient::AliasSlot { heap: 0, last_use: Rc::new(Cell::default()) };
    let other = if apart { ids[3] } else { ids[2] };
    for id in [ids[0], other] {
        g.resources[id.0 as usize].alias = Some(slot.clone());
    }
    (g, ids, slot)
}

#[test]
fn transients_sharing_memory_and_used_at_once_are_an_overlap() {
    let (g, _, _) = aliased(false);
    let lives = g.lives().unwrap();
    assert_eq!(lives.get("albedo"), Some((0, 2)));
    assert_eq!(lives.get("output"), Some((3, 4)), "exported: to the frame's end");
    assert_eq!(lives.get("scratch"), None, "only the culled pass uses it");
    assert_eq!(g.transients_to_remake(false).unwrap(), Some(lives.clone()), "albedo and hdr meet in lighting");
    let d = decls(&g);
    let spans = super::transient::spans(g.resources(), &d, &check(g.resources(), &d).unwrap());
    assert_eq!(super::transient::overlapping(g.resources(), &spans), Some(("albedo".into(), "hdr".into())));
    let (g, _, _) = aliased(true);
    assert_eq!(g.transients_to_remake(false).unwrap(), None);
    assert_eq!(g.transients_to_remake(true).unwrap(), Some(g.lives().unwrap()), "made alone: made for its lives");
}

#[test]
fn an_image_sharing_memory_starts_each_frame_after_the_last_use_of_its_block() {
    let (g, [albedo, _, _, output, _], slot) = aliased(true);
    let d = decls(&g);
    let kept = check(g.resources(), &d).unwrap();
    let img = Access::Image;
    use ImageAccess as I;
    let frame1 = plan(g.resources(), &d, &kept);
    // output's first use follows albedo's last (lighting's read), though output itself was
    // never used: a hand-over, from UNDEFINED, with a memory barrier.
    let to_output = frame1[3].iter().find(|t| t.resource == output).unwrap();
    assert_eq!((to_output.from, to_output.discard, to_output.hand_over), (img(I::FragmentSampled), true, true));
    // It waits on every use of the block since albedo took it (its write, then lighting's read),
    // not only the last: a smaller image after a larger leaves part of the block reached only
    // through the chain of waits.
    use super::transient::BlockUses;
    let albedo_uses = BlockUses::of(I::ColorAttachmentWrite).and(BlockUses::of(I::FragmentSampled));
    assert_eq!(to_output.waits, albedo_uses);
    assert_eq!(slot.last_use.get().access, I::ColorAttachmentWrite);
    // The next frame's albedo follows the output's last use, not its own.
    let frame2 = plan(g.resources(), &d, &kept);
    let to_albedo = frame2[0].iter().find(|t| t.resource == albedo).unwrap();
    assert_eq!((to_albedo.from, to_albedo.hand_over), (img(I::ColorAttachmentWrite), true));
    // Its later uses in the frame follow its own, as any image's.
    let in_lighting = frame2[2].iter().find(|t| t.resource == albedo).unwrap();
    assert_eq!((in_lighting.from, in_lighting.hand_over), (img(I::ColorAttachmentWrite), false));
}
