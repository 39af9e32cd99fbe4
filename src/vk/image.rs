//! Images with their default view: one owner for both, destroyed through the retire queue.

use super::deferred::Retired;
use super::device::Device;
use super::error::{Context, VkError, VkResult};
use super::memory::{allocate_gpu_only, SharedMemory};
use ash::vk;
use gpu_allocator::vulkan::Allocation;
use std::sync::Arc;

/// How to create an [`Image`]: 2D, 2D array or cube (array).
#[derive(Clone, Debug)]
pub struct ImageDesc<'a> {
    pub name: &'a str,
    pub extent: vk::Extent2D,
    pub format: vk::Format,
    pub usage: vk::ImageUsageFlags,
    pub mip_levels: u32,
    /// Array layers; a multiple of 6 for a cube map.
    pub layers: u32,
    pub cube: bool,
    /// View it as an array (2D array / cube array) even with one layer (or one cube), so
    /// shaders can declare `sampler2DArray` / `samplerCubeArray` whatever the count.
    pub array: bool,
}

impl<'a> ImageDesc<'a> {
    /// A single-mip, single-layer 2D image.
    pub fn new_2d(name: &'a str, extent: vk::Extent2D, format: vk::Format, usage: vk::ImageUsageFlags) -> Self {
        ImageDesc { name, extent, format, usage, mip_levels: 1, layers: 1, cube: false, array: false }
    }
}

pub struct Image {
    pub raw: vk::Image,
    /// A view of every mip and layer.
    pub view: vk::ImageView,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    pub mip_levels: u32,
    pub layers: u32,
    pub aspect: vk::ImageAspectFlags,
    pub name: String,
    /// Views of parts of the image ([`Image::sub_view`]), owned here so none outlives it.
    sub_views: Vec<vk::ImageView>,
    memory: Memory,
    device: Arc<Device>,
}

/// Which part of an image a [`Image::sub_view`] shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SubView {
    /// One array layer as a 2D image (a render target for one shadow view).
    Layer(u32),
    /// Every layer as one 2D array (a cube-map array read face by face).
    LayersAs2dArray,
    /// Every layer of one mip: a cube (`cube`, sampled) or a 2D array (storage).
    Mip { mip: u32, cube: bool },
    /// One mip of a single-layer image as a plain 2D image (a storage target per level).
    Mip2d(u32),
}

pub fn is_depth_format(format: vk::Format) -> bool {
    matches!(
        format,
        vk::Format::D16_UNORM | vk::Format::D32_SFLOAT | vk::Format::D24_UNORM_S8_UINT | vk::Format::D32_SFLOAT_S8_UINT
    )
}

/// What an [`Image`]'s memory is.
enum Memory {
    /// Its own allocation.
    Own(Allocation),
    /// Memory it shares with images whose uses never overlap its own (aliasing).
    Shared(Arc<SharedMemory>),
    /// Not bound yet.
    Unbound,
}

/// An image made but not yet bound to memory: its requirements decide which memory it can share.
pub struct UnboundImage {
    image: Image,
    view_type: vk::ImageViewType,
    pub requirements: vk::MemoryRequirements,
}

impl Image {
    pub fn new(device: &Arc<Device>, desc: &ImageDesc) -> VkResult<Image> {
        Image::unbound(device, desc)?.bind_own()
    }

    /// Creates the image without memory; [`UnboundImage::bind_own`] or
    /// [`UnboundImage::bind_shared`] binds it and makes its view.
    pub fn unbound(device: &Arc<Device>, desc: &ImageDesc) -> VkResult<UnboundImage> {
        let aspect =
            if is_depth_format(desc.format) { vk::ImageAspectFlags::DEPTH } else { vk::ImageAspectFlags::COLOR };
        let flags = if desc.cube { vk::ImageCreateFlags::CUBE_COMPATIBLE } else { vk::ImageCreateFlags::empty() };
        let info = vk::ImageCreateInfo::default()
            .flags(flags)
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D { width: desc.extent.width, height: desc.extent.height, depth: 1 })
            .mip_levels(desc.mip_levels)
            .array_layers(desc.layers)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(desc.usage)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: plain creation on a live device.
        let raw = unsafe { device.raw.create_image(&info, None) }.call("vkCreateImage")?;
        // SAFETY: `raw` is a live image of this device.
        let requirements = unsafe { device.raw.get_image_memory_requirements(raw) };
        let view_type = match (desc.cube, desc.layers, desc.array) {
            (true, 6, false) => vk::ImageViewType::CUBE,
            (true, _, _) => vk::ImageViewType::CUBE_ARRAY,
            (false, 1, false) => vk::ImageViewType::TYPE_2D,
            (false, _, _) => vk::ImageViewType::TYPE_2D_ARRAY,
        };
        let image = Image {
            raw,
            view: vk::ImageView::null(),
            format: desc.format,
            extent: desc.extent,
            mip_levels: desc.mip_levels,
            layers: desc.layers,
            aspect,
            name: desc.name.to_string(),
            sub_views: Vec::new(),
            memory: Memory::Unbound,
            device: device.clone(),
        };
        device.set_name(raw, desc.name);
        Ok(UnboundImage { image, view_type, requirements })
    }

    /// A view of part of the image, owned by it: retired with the image, so it cannot outlive
    /// it. Made once, when the image is set up (each call makes a new view).
    pub fn sub_view(&mut self, which: SubView) -> VkResult<vk::ImageView> {
        let range = vk::ImageSubresourceRange::default().aspect_mask(self.aspect).level_count(1);
        let (view_type, range, label) = match which {
            SubView::Layer(layer) if layer < self.layers => {
                (vk::ImageViewType::TYPE_2D, range.base_array_layer(layer).layer_count(1), format!("layer {layer}"))
            }
            SubView::LayersAs2dArray => {
                (vk::ImageViewType::TYPE_2D_ARRAY, range.layer_count(self.layers), "as 2D layers".to_string())
            }
            SubView::Mip { mip, cube } if mip < self.mip_levels => {
                let view_type = if cube { vk::ImageViewType::CUBE } else { vk::ImageViewType::TYPE_2D_ARRAY };
                (view_type, range.base_mip_level(mip).layer_count(self.layers), format!("mip {mip}"))
            }
            SubView::Mip2d(mip) if mip < self.mip_levels && self.layers == 1 => {
                (vk::ImageViewType::TYPE_2D, range.base_mip_level(mip).layer_count(1), format!("mip {mip}"))
            }
            _ => {
                return Err(VkError::InvalidData {
                    what: self.name.clone(),
                    problem: format!("no {which:?} in {} layers x {} mips", self.layers, self.mip_levels),
                })
            }
        };
        let info = vk::ImageViewCreateInfo::default()
            .image(self.raw)
            .view_type(view_type)
            .format(self.format)
            .subresource_range(range);
        // SAFETY: the range lies inside the live image (checked above); a 2D-array view of a
        // cube-compatible image is allowed.
        let view = unsafe { self.device.raw.create_image_view(&info, None) }.call("vkCreateImageView")?;
        self.device.set_name(view, &format!("{} {label}", self.name));
        self.sub_views.push(view);
        Ok(view)
    }

    /// Every mip and layer of the image.
    pub fn full_range(&self) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange::default()
            .aspect_mask(self.aspect)
            .base_mip_level(0)
            .level_count(self.mip_levels)
            .base_array_layer(0)
            .layer_count(self.layers)
    }
}

impl UnboundImage {
    /// Binds the image to memory of its own.
    pub fn bind_own(mut self) -> VkResult<Image> {
        let device = self.image.device.clone();
        let allocation = allocate_gpu_only(&device, &self.image.name, self.requirements)?;
        // SAFETY: fresh memory, large enough for `requirements`; the image was never bound.
        let bound = unsafe { device.raw.bind_image_memory(self.image.raw, allocation.memory(), allocation.offset()) };
        self.image.memory = Memory::Own(allocation);
        bound.call("vkBindImageMemory")?;
        self.finish()
    }

    /// Binds the image to `memory`, which other images share: the caller makes sure no two of
    /// them are in use at once, and that each use starts from `UNDEFINED` (the frame graph's
    /// aliasing).
    pub fn bind_shared(mut self, memory: &Arc<SharedMemory>) -> VkResult<Image> {
        let fits = memory.requirements.size >= self.requirements.size
            && memory.requirements.alignment % self.requirements.alignment.max(1) == 0
            && memory.requirements.memory_type_bits & self.requirements.memory_type_bits != 0;
        if !fits {
            return Err(VkError::InvalidData {
                what: self.image.name.clone(),
                problem: format!("does not fit shared memory made for {:?}", memory.requirements),
            });
        }
        let (raw_memory, offset) = memory.binding();
        let device = self.image.device.clone();
        // SAFETY: the memory is live (held through the `Arc` below), large and aligned enough
        // and of a type the image accepts (checked above); the image was never bound.
        let bound = unsafe { device.raw.bind_image_memory(self.image.raw, raw_memory, offset) };
        self.image.memory = Memory::Shared(memory.clone());
        bound.call("vkBindImageMemory")?;
        self.finish()
    }

    /// Makes the view of every mip and layer.
    fn finish(self) -> VkResult<Image> {
        let UnboundImage { mut image, view_type, .. } = self;
        let view_info = vk::ImageViewCreateInfo::default()
            .image(image.raw)
            .view_type(view_type)
            .format(image.format)
            .subresource_range(image.full_range());
        // SAFETY: the image is live and bound to memory; the view covers its whole range.
        image.view = unsafe { image.device.raw.create_image_view(&view_info, None) }.call("vkCreateImageView")?;
        image.device.set_name(image.view, &format!("{} view", image.name));
        Ok(image)
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        for view in self.sub_views.drain(..) {
            self.device.retire(Retired::ImageView(view));
        }
        if self.view != vk::ImageView::null() {
            self.device.retire(Retired::ImageView(self.view));
        }
        match std::mem::replace(&mut self.memory, Memory::Unbound) {
            Memory::Own(allocation) => self.device.retire(Retired::Image(self.raw, allocation)),
            // Retired before the memory (dropped after this), so destroyed first.
            Memory::Shared(_memory) => self.device.retire(Retired::SharedImage(self.raw)),
            // SAFETY: never bound, so never used by the GPU.
            Memory::Unbound => unsafe { self.device.raw.destroy_image(self.raw, None) },
        }
    }
}

/// A sampler; one owner, destroyed through the retire queue.
pub struct Sampler {
    pub raw: vk::Sampler,
    device: Arc<Device>,
}

impl Sampler {
    pub fn new(device: &Arc<Device>, name: &str, info: &vk::SamplerCreateInfo) -> VkResult<Sampler> {
        // SAFETY: plain creation on a live device.
        let raw = unsafe { device.raw.create_sampler(info, None) }.call("vkCreateSampler")?;
        device.set_name(raw, name);
        Ok(Sampler { raw, device: device.clone() })
    }

    /// Bilinear, clamped to the edge: for full-screen passes reading screen-sized targets.
    pub fn linear_clamp(device: &Arc<Device>, name: &str) -> VkResult<Sampler> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::LINEAR)
            .min_filter(vk::Filter::LINEAR)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(0.0);
        Sampler::new(device, name, &info)
    }
}

impl Sampler {
    /// Trilinear through every mip, clamped to the edge: for lookup tables and mip chains read
    /// by coordinate (an environment's cubes, the sheen table, a transmission source).
    pub fn trilinear_clamp(device: &Arc<Device>, name: &str) -> VkResult<Sampler> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::LINEAR)
            .min_filter(vk::Filter::LINEAR)
            .mipmap_mode(vk::SamplerMipmapMode::LINEAR)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(vk::LOD_CLAMP_NONE);
        Sampler::new(device, name, &info)
    }

    /// Nearest, clamped to the edge, mip 0: for targets read texel for texel, and for depth
    /// (no depth format is linearly filterable on lavapipe).
    pub fn nearest_clamp(device: &Arc<Device>, name: &str) -> VkResult<Sampler> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::NEAREST)
            .min_filter(vk::Filter::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(0.0);
        Sampler::new(device, name, &info)
    }
}

impl Drop for Sampler {
    fn drop(&mut self) {
        self.device.retire(Retired::Sampler(self.raw));
    }
}
