//! What a frame's passes declare: the resources they use, how, and the code that records them.
//! The frame is still a list, read top to bottom; each entry now says what it reads and writes.

use super::super::pass::PassContext;
use crate::vk::barrier::{BufferAccess, ImageAccess};
use crate::vk::VkResult;
use ash::vk;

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
pub struct Resource {
    pub name: String,
    pub lifetime: Lifetime,
    pub handle: Handle,
    /// Read after the frame (the output a readback copies, the swapchain image presented): the
    /// passes that write it are never culled.
    pub exported: bool,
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
    pub name: String,
    pub queue: Queue,
    pub uses: Vec<Use>,
    /// Kept whatever reads its results: it has effects outside the graph (a readback to the
    /// host, a presented image).
    pub side_effects: bool,
}

/// Records a pass: the command buffer context (spans already open, barriers already recorded)
/// and the frame's work, `W` (the passes' own state, which they borrow mutably one at a time).
pub type Record<'a, W> = Box<dyn FnOnce(&mut PassContext, &mut W) -> VkResult<()> + 'a>;

/// A frame's graph: its resources and its passes in recording order.
pub struct Graph<'a, W> {
    pub(super) resources: Vec<Resource>,
    pub(super) passes: Vec<(PassDecl, Record<'a, W>)>,
}

impl<'a, W> Default for Graph<'a, W> {
    fn default() -> Self {
        Graph { resources: Vec::new(), passes: Vec::new() }
    }
}

impl<'a, W> Graph<'a, W> {
    /// Adds a resource; a name may be given once.
    pub fn resource(&mut self, name: &str, lifetime: Lifetime, handle: Handle) -> ResourceId {
        debug_assert!(self.resources.iter().all(|r| r.name != name), "resource {name} declared twice");
        self.resources.push(Resource { name: name.to_string(), lifetime, handle, exported: false });
        ResourceId(self.resources.len() as u32 - 1)
    }

    /// Marks `id` as read after the frame, so its writers are kept.
    pub fn export(&mut self, id: ResourceId) {
        self.resources[id.0 as usize].exported = true;
    }

    /// Starts the declaration of the pass `name`, which ends with [`PassBuilder::record`].
    pub fn pass(&mut self, name: impl Into<String>, queue: Queue) -> PassBuilder<'_, 'a, W> {
        let decl = PassDecl { name: name.into(), queue, uses: Vec::new(), side_effects: false };
        PassBuilder { graph: self, decl }
    }

    pub fn resources(&self) -> &[Resource] {
        &self.resources
    }

    pub fn declarations(&self) -> impl Iterator<Item = &PassDecl> {
        self.passes.iter().map(|(d, _)| d)
    }

    pub fn resource_named(&self, name: &str) -> Option<ResourceId> {
        self.resources.iter().position(|r| r.name == name).map(|i| ResourceId(i as u32))
    }
}

pub struct PassBuilder<'g, 'a, W> {
    graph: &'g mut Graph<'a, W>,
    decl: PassDecl,
}

impl<'g, 'a, W> PassBuilder<'g, 'a, W> {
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

    /// The pass has effects outside the graph; it is never culled.
    pub fn side_effects(mut self) -> Self {
        self.decl.side_effects = true;
        self
    }

    /// Ends the declaration with the code that records the pass.
    pub fn record(self, record: impl FnOnce(&mut PassContext, &mut W) -> VkResult<()> + 'a) {
        self.graph.passes.push((self.decl, Box::new(record)));
    }
}
