//! What the passes share when they record: attachments loaded or written, the viewport, and
//! full-screen triangles (bounded to geometry or to the sky by a read-only depth test). The
//! context they record into is the graph's ([`PassContext`]).

use crate::vk::Device;
use ash::vk;

pub use crate::render::graph::PassContext;

/// A colour attachment drawn over what it holds (load, store): overlays and later passes.
pub fn kept_color(view: vk::ImageView) -> vk::RenderingAttachmentInfo<'static> {
    vk::RenderingAttachmentInfo::default()
        .image_view(view)
        .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::LOAD)
        .store_op(vk::AttachmentStoreOp::STORE)
}

/// The scene depth, tested against as it is (load, store).
pub fn kept_depth(view: vk::ImageView) -> vk::RenderingAttachmentInfo<'static> {
    vk::RenderingAttachmentInfo::default()
        .image_view(view)
        .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::LOAD)
        .store_op(vk::AttachmentStoreOp::STORE)
}

/// The viewport piazza uses everywhere: negative height, so NDC +Y is up and row 0 is the top.
pub fn viewport(extent: vk::Extent2D) -> vk::Viewport {
    vk::Viewport {
        x: 0.0,
        y: extent.height as f32,
        width: extent.width as f32,
        height: -(extent.height as f32),
        min_depth: 0.0,
        max_depth: 1.0,
    }
}

/// Sets the viewport and scissor to the whole of `extent`.
pub fn set_viewport(device: &Device, cmd: vk::CommandBuffer, extent: vk::Extent2D) {
    let scissor = vk::Rect2D { offset: vk::Offset2D::default(), extent };
    // SAFETY: `cmd` is recording with a pipeline that has dynamic viewport and scissor.
    unsafe {
        device.raw.cmd_set_viewport(cmd, 0, &[viewport(extent)]);
        device.raw.cmd_set_scissor(cmd, 0, &[scissor]);
    }
}

/// Draws one full-screen triangle with `pipeline` into `target` (every pixel is written, so its
/// old contents are not loaded), with `sets` bound from set 0.
pub fn record_fullscreen(
    ctx: &PassContext,
    target: vk::ImageView,
    extent: vk::Extent2D,
    pipeline: vk::Pipeline,
    layout: vk::PipelineLayout,
    sets: &[vk::DescriptorSet],
) {
    let color = written_color(target, vk::AttachmentLoadOp::DONT_CARE);
    draw_fullscreen(ctx, extent, (&[color], None), &[pipeline], layout, sets);
}

/// Like [`record_fullscreen`], into several targets at once (the fragment shader's outputs in
/// the order of `targets`).
pub fn record_fullscreen_into(
    ctx: &PassContext,
    targets: &[vk::ImageView],
    extent: vk::Extent2D,
    pipeline: vk::Pipeline,
    layout: vk::PipelineLayout,
    sets: &[vk::DescriptorSet],
) {
    let colors: Vec<_> = targets.iter().map(|&t| written_color(t, vk::AttachmentLoadOp::DONT_CARE)).collect();
    draw_fullscreen(ctx, extent, (&colors, None), &[pipeline], layout, sets);
}

/// Like [`record_fullscreen`], but only where geometry was drawn: `target` is cleared to `clear`
/// and the triangle, at the far plane, is depth-tested (read-only) against `depth`, in
/// `ImageAccess::DepthTestedSampled`, with a pipeline whose test passes where depth is nearer
/// than far (`GraphicsPipelineDesc::on_geometry`). The sky's pixels then run no fragment shader:
/// the early depth test rejects them, where a branch on the sampled depth would still run the
/// shader for them on llvmpipe (which skips a group of pixels only once its mask is empty after
/// the depth test) and would cost a warp's worth of lanes on a GPU.
#[allow(clippy::too_many_arguments)]
pub fn record_fullscreen_on_geometry(
    ctx: &PassContext,
    target: vk::ImageView,
    clear: [f32; 4],
    depth: vk::ImageView,
    extent: vk::Extent2D,
    pipeline: vk::Pipeline,
    layout: vk::PipelineLayout,
    sets: &[vk::DescriptorSet],
) {
    let color = written_color(target, vk::AttachmentLoadOp::CLEAR)
        .clear_value(vk::ClearValue { color: vk::ClearColorValue { float32: clear } });
    draw_fullscreen(ctx, extent, (&[color], Some(read_only_depth(depth))), &[pipeline], layout, sets);
}

/// Two full-screen triangles into `target` in one rendering: `geometry` where geometry was drawn
/// and `sky` where nothing was (pipelines made with `on_geometry` and `on_sky`), so each pixel
/// is written by exactly one of them and runs only that one's code; depth-tested read-only
/// against `depth` as in [`record_fullscreen_on_geometry`].
#[allow(clippy::too_many_arguments)]
pub fn record_fullscreen_split_by_depth(
    ctx: &PassContext,
    target: vk::ImageView,
    depth: vk::ImageView,
    extent: vk::Extent2D,
    [geometry, sky]: [vk::Pipeline; 2],
    layout: vk::PipelineLayout,
    sets: &[vk::DescriptorSet],
) {
    let color = written_color(target, vk::AttachmentLoadOp::DONT_CARE);
    draw_fullscreen(ctx, extent, (&[color], Some(read_only_depth(depth))), &[geometry, sky], layout, sets);
}

/// Two full-screen triangles into `target` in one rendering, with `mask` (a depth image) as
/// scratch: `mark` writes every pixel of `target` and, through `gl_FragDepth`, 1 into `mask`
/// where `marked` should run and 0 elsewhere (depth test ALWAYS, writes on); `marked` (made with
/// `on_geometry`: it passes where the mask is above 0) then overwrites only those pixels, and
/// the others run no fragment shader. A per-pixel branch that skips work where llvmpipe would
/// otherwise run it for every group of pixels.
#[allow(clippy::too_many_arguments)]
pub fn record_fullscreen_marked(
    ctx: &PassContext,
    target: vk::ImageView,
    mask: vk::ImageView,
    extent: vk::Extent2D,
    [mark, marked]: [vk::Pipeline; 2],
    layout: vk::PipelineLayout,
    sets: &[vk::DescriptorSet],
) {
    let color = written_color(target, vk::AttachmentLoadOp::DONT_CARE);
    // Written whole by `mark` and needed only inside this rendering.
    let mask = vk::RenderingAttachmentInfo::default()
        .image_view(mask)
        .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::DONT_CARE)
        .store_op(vk::AttachmentStoreOp::DONT_CARE);
    draw_fullscreen(ctx, extent, (&[color], Some(mask)), &[mark, marked], layout, sets);
}

/// A colour attachment every pixel of which the pass writes (`load`: DONT_CARE or CLEAR).
fn written_color(view: vk::ImageView, load: vk::AttachmentLoadOp) -> vk::RenderingAttachmentInfo<'static> {
    vk::RenderingAttachmentInfo::default()
        .image_view(view)
        .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(load)
        .store_op(vk::AttachmentStoreOp::STORE)
}

/// The scene depth as a read-only attachment: loaded, never stored (STORE would count as a write
/// of a read-only layout).
fn read_only_depth(depth: vk::ImageView) -> vk::RenderingAttachmentInfo<'static> {
    vk::RenderingAttachmentInfo::default()
        .image_view(depth)
        .image_layout(vk::ImageLayout::DEPTH_STENCIL_READ_ONLY_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::LOAD)
        .store_op(vk::AttachmentStoreOp::NONE)
}

/// One full-screen triangle per pipeline, in order, inside one rendering of `extent` into the
/// (colours, depth) attachments, with `sets` bound.
fn draw_fullscreen(
    ctx: &PassContext,
    extent: vk::Extent2D,
    (colors, depth): (&[vk::RenderingAttachmentInfo], Option<vk::RenderingAttachmentInfo>),
    pipelines: &[vk::Pipeline],
    layout: vk::PipelineLayout,
    sets: &[vk::DescriptorSet],
) {
    let mut rendering = vk::RenderingInfo::default()
        .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
        .layer_count(1)
        .color_attachments(colors);
    if let Some(depth) = depth.as_ref() {
        rendering = rendering.depth_attachment(depth);
    }
    let (d, cmd) = (&ctx.device.raw, ctx.cmd);
    // SAFETY: `cmd` is recording; the caller transitioned the attachments to the layouts the
    // rendering names and every image the sets name to a readable layout.
    unsafe {
        d.cmd_begin_rendering(cmd, &rendering);
        d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, layout, 0, sets, &[]);
    }
    set_viewport(ctx.device, cmd, extent);
    for &pipeline in pipelines {
        // SAFETY: rendering was begun above; every pipeline has `layout` and dynamic viewport
        // and scissor (set above).
        unsafe {
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
            d.cmd_draw(cmd, 3, 1, 0, 0);
        }
    }
    // SAFETY: ends the rendering begun above.
    unsafe { d.cmd_end_rendering(cmd) };
}
