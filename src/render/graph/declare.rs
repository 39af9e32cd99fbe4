//! What a frame's passes declare: the resources they use, how, and the code that records them.
//! The frame is still a list, read top to bottom; each entry now says what it reads and writes.

use super::context::PassContext;
use super::transient::AliasSlot;
use crate::vk::barrier::{BufferAccess, ImageAccess};
pub use crate::vk::barrier::{BufferState, ImageState};
use crate::vk::VkResult;
use ash::vk;
use std::borrow::Cow;

/// A pass's or a resource's name: most are literals, kept without an allocation each frame;
/// those made from a number or a label (`hiz_level3`, `post/ascii#1/edges`) own theirs.
pub type Name = Cow<'static, str>;

/// A resource of one frame's graph (an index into [`Graph::resources`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ResourceId(pub(super) u32);

/// Where a resource's contents come from and how long they live.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lifetime {
    /// Made outside the frame and kept: its contents may be read before any pass writes them
    /// (environment cubes, the mesh pool, the swapchain image, last frame's culling results).
    Imported,
    /// Made for the frame's size and meaningful only within a frame: a pass must write it before
    /// another reads it.
    Transient,
    /// Kept across frames for the next one to read: a read before this frame's first write is a
    /// read of last frame's contents (GPU culling's visibility from the frame before).
    History,
}

/// The Vulkan object behind a resource, and the part of it the resource is.
#[derive(Clone, Copy, Debug)]
pub enum Handle {
    Image { raw: vk::Image, range: vk::ImageSubresourceRange, format: vk::Format, extent: vk::Extent2D },
    Buffer { raw: vk::Buffer, size: u64 },
}

impl Handle {
    /// Whether both name the same object (and, for images, the same first mip and layer).
    pub fn same(&self, other: &Handle) -> bool {
        match (self, other) {
            (Handle::Image { raw: a, range: ra, .. }, Handle::Image { raw: b, range: rb, .. }) => {
                a == b && ra.base_mip_level == rb.base_mip_level && ra.base_array_layer == rb.base_array_layer
            }
            (Handle::Buffer { raw: a, .. }, Handle::Buffer { raw: b, .. }) => a == b,
            _ => false,
        }
    }

    /// Bytes the resource takes on the device (an estimate for images: texel size times texels
    /// over every mip and layer of the range).
    pub fn bytes(&self) -> u64 {
        match *self {
            Handle::Buffer { size, .. } => size,
            Handle::Image { range, format, extent, .. } => {
                let texel = texel_bytes(format);
                let layers = range.layer_count.max(1) as u64;
                (0..range.level_count.max(1))
                    .map(|m| {
                        let mip = range.base_mip_level + m;
                        let (w, h) = ((extent.width >> mip).max(1) as u64, (extent.height >> mip).max(1) as u64);
                        w * h * texel * layers
                    })
                    .sum()
            }
        }
    }
}

fn texel_bytes(format: vk::Format) -> u64 {
    use vk::Format as F;
    match format {
        F::R8_UNORM => 1,
        F::D16_UNORM => 2,
        F::R16G16B16A16_SFLOAT => 8,
        F::R32G32B32A32_SFLOAT => 16,
        // RGBA8 in its encodings, D32, R32F, B10G11R11 and the rest of the 4-byte formats.
        _ => 4,
    }
}

#[derive(Clone, Debug)]
pub enum State {
    Image(ImageState),
    Buffer(BufferState),
}

#[derive(Clone, Debug)]
pub struct Resource {
    pub name: Name,
    pub lifetime: Lifetime,
    pub handle: Handle,
    pub state: State,
    /// Read after the frame (the output a readback copies, the swapchain image presented): the
    /// passes that write it are never culled.
    pub exported: bool,
    /// How what reads it after the frame uses it (the presentation engine, the host): the
    /// executor's last barrier moves it there.
    pub final_access: Option<Access>,
    /// The memory it shares with other transients, if any (`transient.rs`).
    pub alias: Option<AliasSlot>,
    /// The image it is a part of (one mip of a chain whose levels are resources of their own).
    pub part_of: Option<&'static str>,
}

/// How a pass uses a resource: the access fixes stages, access mask and layout (barrier.rs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    Image(ImageAccess),
    Buffer(BufferAccess),
}

impl Access {
    /// Whether the access writes (so it must be ordered after every earlier use).
    pub fn writes(self) -> bool {
        match self {
            Access::Image(a) => matches!(
                a,
                ImageAccess::ColorAttachmentWrite
                    | ImageAccess::DepthAttachmentWrite
                    | ImageAccess::ComputeStorage
                    | ImageAccess::TransferDst
            ),
            Access::Buffer(a) => matches!(a, BufferAccess::TransferDst | BufferAccess::ComputeReadWrite),
        }
    }
}

/// What a pass does with a resource.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Reads what an earlier pass (or an earlier frame, for an imported resource) left.
    Read,
    /// Writes over what it holds, reading it too (depth tested and written, an overlay drawn
    /// over the output).
    Modify,
    /// Writes every texel it keeps; the old contents are discarded (the barrier's old layout is
    /// `UNDEFINED`).
    Discard,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Use {
    pub resource: ResourceId,
    pub access: Access,
    pub mode: Mode,
}

impl Use {
    pub fn reads(&self) -> bool {
        self.mode != Mode::Discard
    }

    pub fn writes(&self) -> bool {
        self.mode != Mode::Read
    }
}

/// The queue work a pass records.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Queue {
    Graphics,
    Compute,
    Transfer,
}

impl Queue {
    pub fn name(self) -> &'static str {
        match self {
            Queue::Graphics => "graphics",
            Queue::Compute => "compute",
            Queue::Transfer => "transfer",
        }
    }
}

/// A pass's declaration. `name` is a path (`post/bloom/down1`): the executor opens one
/// labelled, timed span per segment, so consecutive passes under `post/` share the `post` span.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PassDecl {
    pub name: Name,
    pub queue: Queue,
    pub uses: Vec<Use>,
    /// Kept whatever reads its results: it has effects outside the graph (a readback to the
    /// host, a presented image).
    pub side_effects: bool,
    /// Recorded inside its parent's spans without one of its own: a step of a pass that is
    /// timed as a whole (the culler's reset and dispatch, Hi-Z's levels, an upload and the
    /// draw that reads it).
    pub untimed: bool,
}

/// Records a pass into the command buffer context, its spans open and its barriers recorded.
pub type Record<'a> = Box<dyn FnOnce(&mut PassContext) -> VkResult<()> + 'a>;

/// A frame's graph: its resources and its passes in recording order. `'a`: what the passes'
/// record closures borrow (the passes themselves, the frame's inputs).
#[derive(Default)]
pub struct Graph<'a> {
    pub(super) resources: Vec<Resource>,
    pub(super) passes: Vec<(PassDecl, Record<'a>)>,
}

impl<'a> Graph<'a> {
    /// Adds a resource. Adding the same one again (same name and handle: an effect listed twice)
    /// gives the id it already has.
    pub fn resource(&mut self, name: impl Into<Name>, lifetime: Lifetime, handle: Handle, state: State) -> ResourceId {
        let name = name.into();
        // The handle first: comparing it reads the resource itself, a name reads another line.
        if let Some(i) = self.resources.iter().position(|r| r.handle.same(&handle) && r.name == name) {
            return ResourceId(i as u32);
        }
        debug_assert!(self.resources.iter().all(|r| r.name != name), "two resources named {name}");
        debug_assert_eq!(matches!(handle, Handle::Image { .. }), matches!(state, State::Image(_)));
        self.resources.push(Resource {
            name,
            lifetime,
            handle,
            state,
            exported: false,
            final_access: None,
            alias: None,
            part_of: None,
        });
        ResourceId(self.resources.len() as u32 - 1)
    }

    /// Adds an image whose last use `state` keeps.
    pub fn image(
        &mut self,
        name: impl Into<Name>,
        lifetime: Lifetime,
        image: &crate::vk::Image,
        state: &ImageState,
    ) -> ResourceId {
        let (raw, range, format, extent) = (image.raw, image.full_range(), image.format, image.extent);
        self.resource(name, lifetime, Handle::Image { raw, range, format, extent }, State::Image(state.clone()))
    }

    /// Adds a transient image the graph made ([`super::transient::make_transients`]), with the
    /// memory it shares, if any.
    pub fn transient_image(
        &mut self,
        name: impl Into<Name>,
        image: &crate::vk::Image,
        state: &ImageState,
        alias: Option<&AliasSlot>,
    ) -> ResourceId {
        let id = self.image(name, Lifetime::Transient, image, state);
        if let Some(slot) = alias {
            self.set_alias(id, slot.clone());
        }
        id
    }

    /// Binds `id` to a block of shared memory, as [`Graph::transient_image`] does for an image
    /// the graph made (for a frame described without a device: benches/frame_graph.rs).
    pub fn set_alias(&mut self, id: ResourceId, slot: AliasSlot) {
        self.resources[id.0 as usize].alias = Some(slot);
    }

    /// Adds the part `range` of the image `of` (one level of a mip chain) whose last use
    /// `state` keeps; the parts of one image are separate resources, each with its own state.
    pub fn image_part(
        &mut self,
        (name, of): (impl Into<Name>, &'static str),
        lifetime: Lifetime,
        image: &crate::vk::Image,
        range: vk::ImageSubresourceRange,
        state: &ImageState,
    ) -> ResourceId {
        let (raw, format, extent) = (image.raw, image.format, image.extent);
        let handle = Handle::Image { raw, range, format, extent };
        let id = self.resource(name, lifetime, handle, State::Image(state.clone()));
        self.resources[id.0 as usize].part_of = Some(of);
        id
    }

    /// Adds a buffer (it keeps its own last use).
    pub fn buffer(&mut self, name: impl Into<Name>, lifetime: Lifetime, buffer: &crate::vk::Buffer) -> ResourceId {
        let handle = Handle::Buffer { raw: buffer.raw, size: buffer.size };
        self.resource(name, lifetime, handle, State::Buffer(buffer.state.clone()))
    }

    /// Marks `id` as read after the frame, so its writers are kept.
    pub fn export(&mut self, id: ResourceId) {
        self.resources[id.0 as usize].exported = true;
    }

    /// Marks `id` as read after the frame as `access` (presented, read by the host): the frame
    /// ends with a barrier to it.
    pub fn export_as(&mut self, id: ResourceId, access: Access) {
        let r = &mut self.resources[id.0 as usize];
        r.exported = true;
        r.final_access = Some(access);
    }

    /// Starts the declaration of the pass `name`, which ends with [`PassBuilder::record`].
    pub fn pass(&mut self, name: impl Into<Name>, queue: Queue) -> PassBuilder<'_, 'a> {
        let decl = PassDecl { name: name.into(), queue, uses: Vec::new(), side_effects: false, untimed: false };
        PassBuilder { graph: self, decl }
    }

    pub fn resources(&self) -> &[Resource] {
        &self.resources
    }

    pub fn declarations(&self) -> impl Iterator<Item = &PassDecl> {
        self.passes.iter().map(|(d, _)| d)
    }
}

pub struct PassBuilder<'g, 'a> {
    graph: &'g mut Graph<'a>,
    decl: PassDecl,
}

impl<'g, 'a> PassBuilder<'g, 'a> {
    fn using(mut self, resource: ResourceId, access: Access, mode: Mode) -> Self {
        self.decl.uses.push(Use { resource, access, mode });
        self
    }

    /// Reads an image as `access`.
    pub fn read(self, id: ResourceId, access: ImageAccess) -> Self {
        self.using(id, Access::Image(access), Mode::Read)
    }

    /// Reads and writes an image as `access` (what it held matters).
    pub fn modify(self, id: ResourceId, access: ImageAccess) -> Self {
        self.using(id, Access::Image(access), Mode::Modify)
    }

    /// Writes an image as `access`, discarding what it held.
    pub fn write(self, id: ResourceId, access: ImageAccess) -> Self {
        self.using(id, Access::Image(access), Mode::Discard)
    }

    pub fn read_buffer(self, id: ResourceId, access: BufferAccess) -> Self {
        self.using(id, Access::Buffer(access), Mode::Read)
    }

    /// Reads and writes a buffer (or writes part of it): what it held matters.
    pub fn modify_buffer(self, id: ResourceId, access: BufferAccess) -> Self {
        self.using(id, Access::Buffer(access), Mode::Modify)
    }

    /// Writes a buffer (the parts it keeps) without reading what it held.
    pub fn write_buffer(self, id: ResourceId, access: BufferAccess) -> Self {
        self.using(id, Access::Buffer(access), Mode::Discard)
    }

    /// The pass opens no span of its own (its parent's time it).
    pub fn untimed(mut self) -> Self {
        self.decl.untimed = true;
        self
    }

    /// The pass has effects outside the graph; it is never culled.
    pub fn side_effects(mut self) -> Self {
        self.decl.side_effects = true;
        self
    }

    /// Ends the declaration with the code that records the pass.
    pub fn record(self, record: impl FnOnce(&mut PassContext) -> VkResult<()> + 'a) {
        self.graph.passes.push((self.decl, Box::new(record)));
    }
}
