//! The window surface and its swapchain. A swapchain has one render-finished semaphore per
//! image (there may be 3 or more under Xvfb): reusing one per frame in flight would let a frame
//! signal a semaphore the presentation engine still waits on.

use super::command::Semaphore;
use super::device::Device;
use super::error::{Context, VkError, VkResult};
use super::instance::Instance;
use ash::vk;
use raw_window_handle::{RawDisplayHandle, RawWindowHandle};
use std::sync::Arc;

/// A `VkSurfaceKHR`; one owner, destroyed after every swapchain made from it (they hold an Arc).
pub struct Surface {
    pub raw: vk::SurfaceKHR,
    pub loader: ash::khr::surface::Instance,
    instance: Arc<Instance>,
}

impl Surface {
    pub fn new(instance: &Arc<Instance>, display: RawDisplayHandle, window: RawWindowHandle) -> VkResult<Arc<Surface>> {
        // SAFETY: the handles come from a live winit window that outlives the surface (the
        // viewer drops the surface before the window).
        let raw = unsafe { ash_window::create_surface(&instance.entry, &instance.raw, display, window, None) }
            .call("vkCreate*SurfaceKHR")?;
        let loader = ash::khr::surface::Instance::new(&instance.entry, &instance.raw);
        Ok(Arc::new(Surface { raw, loader, instance: instance.clone() }))
    }
}

impl Drop for Surface {
    fn drop(&mut self) {
        // SAFETY: every swapchain of this surface holds an Arc to it, so none is alive.
        unsafe { self.loader.destroy_surface(self.raw, None) };
        let _ = &self.instance;
    }
}

pub struct Swapchain {
    pub raw: vk::SwapchainKHR,
    pub images: Vec<vk::Image>,
    /// One colour view per image, for the draw fallback; owned here and destroyed right before
    /// the swapchain (not through the retire queue, which would free them after their images).
    pub views: Vec<vk::ImageView>,
    pub method: PresentMethod,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    pub present_mode: vk::PresentModeKHR,
    /// One per image, signalled by the frame that renders into it, waited on by present.
    pub render_finished: Vec<Semaphore>,
    loader: ash::khr::swapchain::Device,
    device: Arc<Device>,
    surface: Arc<Surface>,
}

/// FIFO for vsync; otherwise MAILBOX, else IMMEDIATE, else FIFO (always available).
pub fn choose_present_mode(available: &[vk::PresentModeKHR], vsync: bool) -> vk::PresentModeKHR {
    if vsync {
        return vk::PresentModeKHR::FIFO;
    }
    [vk::PresentModeKHR::MAILBOX, vk::PresentModeKHR::IMMEDIATE]
        .into_iter()
        .find(|m| available.contains(m))
        .unwrap_or(vk::PresentModeKHR::FIFO)
}

/// How the finished frame reaches a swapchain image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PresentMethod {
    /// `vkCmdBlitImage` from the sRGB output (the image allows TRANSFER_DST, its format
    /// BLIT_DST, and it is sRGB, so the blit keeps the encoding).
    Blit,
    /// A full-screen triangle sampling the output into the image as a colour attachment;
    /// `encode_srgb` when the image is UNORM, so the shader applies the sRGB curve the
    /// hardware would otherwise apply on write (stored linear, the picture would be too dark).
    Draw { encode_srgb: bool },
}

/// Whether `format` is one of the 8-bit sRGB colour formats (the hardware encodes on write).
pub fn is_srgb(format: vk::Format) -> bool {
    matches!(format, vk::Format::B8G8R8A8_SRGB | vk::Format::R8G8B8A8_SRGB | vk::Format::A8B8G8R8_SRGB_PACK32)
}

/// The surface format to present in: 8-bit sRGB with the sRGB colour space (BGRA, then RGBA),
/// else any format in that colour space (encoded in the shader when UNORM), else the first.
pub fn choose_surface_format(formats: &[vk::SurfaceFormatKHR]) -> Option<vk::SurfaceFormatKHR> {
    let srgb_space = |f: &&vk::SurfaceFormatKHR| f.color_space == vk::ColorSpaceKHR::SRGB_NONLINEAR;
    [vk::Format::B8G8R8A8_SRGB, vk::Format::R8G8B8A8_SRGB]
        .iter()
        .find_map(|want| formats.iter().filter(srgb_space).find(|f| f.format == *want))
        .or_else(|| formats.iter().filter(srgb_space).find(|f| is_srgb(f.format)))
        .or_else(|| formats.iter().find(srgb_space))
        .or(formats.first())
        .copied()
}

/// OPAQUE where the surface supports it (the frame has no meaningful alpha), else the first
/// mode it does support, in the order that disturbs the picture least.
pub fn choose_composite_alpha(supported: vk::CompositeAlphaFlagsKHR) -> vk::CompositeAlphaFlagsKHR {
    use vk::CompositeAlphaFlagsKHR as A;
    [A::OPAQUE, A::INHERIT, A::PRE_MULTIPLIED, A::POST_MULTIPLIED]
        .into_iter()
        .find(|a| supported.contains(*a))
        .unwrap_or(A::OPAQUE)
}

/// Blit where the image usage, the format's features and its encoding allow; a draw otherwise.
pub fn choose_present_method(
    format: vk::Format,
    usage: vk::ImageUsageFlags,
    features: vk::FormatFeatureFlags,
) -> PresentMethod {
    let can_blit =
        usage.contains(vk::ImageUsageFlags::TRANSFER_DST) && features.contains(vk::FormatFeatureFlags::BLIT_DST);
    if can_blit && is_srgb(format) {
        PresentMethod::Blit
    } else {
        PresentMethod::Draw { encode_srgb: !is_srgb(format) }
    }
}

impl Swapchain {
    /// A swapchain of `wanted` size (clamped to what the surface allows); `old` is retired.
    pub fn new(
        device: &Arc<Device>,
        surface: &Arc<Surface>,
        wanted: vk::Extent2D,
        vsync: bool,
        old: Option<Swapchain>,
    ) -> VkResult<Swapchain> {
        let pd = device.info.raw;
        // SAFETY: queries on live handles.
        let supported =
            unsafe { surface.loader.get_physical_device_surface_support(pd, device.queue_family, surface.raw) }
                .call("vkGetPhysicalDeviceSurfaceSupportKHR")?;
        if !supported {
            return Err(VkError::Unsupported {
                device: device.info.name.clone(),
                lacks: "a queue that presents to this window".into(),
            });
        }
        // SAFETY (these three queries): live physical device and surface.
        let caps = unsafe { surface.loader.get_physical_device_surface_capabilities(pd, surface.raw) }
            .call("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?;
        let formats = unsafe { surface.loader.get_physical_device_surface_formats(pd, surface.raw) }
            .call("vkGetPhysicalDeviceSurfaceFormatsKHR")?;
        let modes = unsafe { surface.loader.get_physical_device_surface_present_modes(pd, surface.raw) }
            .call("vkGetPhysicalDeviceSurfacePresentModesKHR")?;
        let format = choose_surface_format(&formats)
            .ok_or_else(|| VkError::Unsupported { device: "the window surface".into(), lacks: "any format".into() })?;
        if !caps.supported_usage_flags.contains(vk::ImageUsageFlags::COLOR_ATTACHMENT) {
            return Err(VkError::Unsupported {
                device: "the window surface".into(),
                lacks: "colour-attachment images".into(),
            });
        }
        // SAFETY: a query on a live physical device.
        let features = unsafe { device.instance.raw.get_physical_device_format_properties(pd, format.format) }
            .optimal_tiling_features;
        let method = choose_present_method(format.format, caps.supported_usage_flags, features);
        let usage = match method {
            PresentMethod::Blit => vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::COLOR_ATTACHMENT,
            PresentMethod::Draw { .. } => vk::ImageUsageFlags::COLOR_ATTACHMENT,
        };
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            vk::Extent2D {
                width: wanted.width.clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                height: wanted.height.clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            }
        };
        let mut count = caps.min_image_count + 1;
        if caps.max_image_count > 0 {
            count = count.min(caps.max_image_count);
        }
        let present_mode = choose_present_mode(&modes, vsync);
        let loader = ash::khr::swapchain::Device::new(&device.instance.raw, &device.raw);
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface.raw)
            .min_image_count(count)
            .image_format(format.format)
            .image_color_space(format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(usage)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(choose_composite_alpha(caps.supported_composite_alpha))
            .present_mode(present_mode)
            .clipped(true)
            .old_swapchain(old.as_ref().map_or(vk::SwapchainKHR::null(), |o| o.raw));
        // SAFETY: the create info names a live surface and, as the old swapchain, one not yet
        // destroyed (dropped just after).
        let raw = unsafe { loader.create_swapchain(&info, None) }.call("vkCreateSwapchainKHR")?;
        drop(old);
        // SAFETY: `raw` was just created.
        let images = unsafe { loader.get_swapchain_images(raw) }.call("vkGetSwapchainImagesKHR")?;
        let mut views = Vec::with_capacity(images.len());
        for (i, &image) in images.iter().enumerate() {
            let range = vk::ImageSubresourceRange::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .level_count(1)
                .layer_count(1);
            let info = vk::ImageViewCreateInfo::default()
                .image(image)
                .view_type(vk::ImageViewType::TYPE_2D)
                .format(format.format)
                .subresource_range(range);
            // SAFETY: `image` belongs to the swapchain just created; on an error the views made
            // so far are destroyed with it below.
            match unsafe { device.raw.create_image_view(&info, None) }.call("vkCreateImageView") {
                Ok(view) => {
                    device.set_name(view, &format!("swapchain image {i}"));
                    views.push(view);
                }
                Err(e) => {
                    // SAFETY: nothing has used the views or the swapchain yet.
                    unsafe {
                        views.iter().for_each(|&v| device.raw.destroy_image_view(v, None));
                        loader.destroy_swapchain(raw, None);
                    }
                    return Err(e);
                }
            }
        }
        let render_finished = (0..images.len())
            .map(|i| Semaphore::new(device, &format!("render finished {i}")))
            .collect::<VkResult<_>>()?;
        log::info!(
            "swapchain: {} images {:?} {}x{} {:?}, {:?}",
            images.len(),
            format.format,
            extent.width,
            extent.height,
            present_mode,
            method
        );
        Ok(Swapchain {
            raw,
            images,
            views,
            method,
            format: format.format,
            extent,
            present_mode,
            render_finished,
            loader,
            device: device.clone(),
            surface: surface.clone(),
        })
    }

    /// The next image to render into, signalling `ready` when it may be written; `None` when
    /// the swapchain is out of date and must be recreated.
    pub fn acquire(&self, ready: vk::Semaphore) -> VkResult<Option<u32>> {
        // SAFETY: `ready` is unsignalled with no pending wait (its frame slot's fence passed).
        match unsafe { self.loader.acquire_next_image(self.raw, u64::MAX, ready, vk::Fence::null()) } {
            Ok((index, _suboptimal)) => Ok(Some(index)),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(None),
            Err(result) => Err(result).call("vkAcquireNextImageKHR"),
        }
    }

    /// Presents image `index` once its render-finished semaphore signals. `Ok(false)` means the
    /// swapchain is out of date or suboptimal: recreate it.
    pub fn present(&self, index: u32) -> VkResult<bool> {
        let wait = [self.render_finished[index as usize].raw];
        let swapchains = [self.raw];
        let indices = [index];
        let info = vk::PresentInfoKHR::default().wait_semaphores(&wait).swapchains(&swapchains).image_indices(&indices);
        // SAFETY: the queue is only used from the renderer's thread.
        match unsafe { self.loader.queue_present(self.device.queue, &info) } {
            Ok(false) => Ok(true),
            Ok(true) | Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(false),
            Err(result) => Err(result).call("vkQueuePresentKHR"),
        }
    }
}

impl Drop for Swapchain {
    fn drop(&mut self) {
        // Presentation has no fence to wait on: idle the device (only on resize and exit).
        let _ = self.device.wait_idle();
        // SAFETY: the device is idle, so no image or view of this swapchain is in use; views
        // go before the images they view.
        unsafe {
            self.views.iter().for_each(|&v| self.device.raw.destroy_image_view(v, None));
            self.loader.destroy_swapchain(self.raw, None);
        }
        let _ = &self.surface;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vsync_is_fifo_and_no_vsync_prefers_mailbox_then_immediate() {
        use vk::PresentModeKHR as M;
        assert_eq!(choose_present_mode(&[M::FIFO, M::MAILBOX], true), M::FIFO);
        assert_eq!(choose_present_mode(&[M::FIFO, M::IMMEDIATE, M::MAILBOX], false), M::MAILBOX);
        assert_eq!(choose_present_mode(&[M::FIFO, M::IMMEDIATE], false), M::IMMEDIATE);
        assert_eq!(choose_present_mode(&[M::FIFO], false), M::FIFO);
    }

    fn surface(format: vk::Format) -> vk::SurfaceFormatKHR {
        vk::SurfaceFormatKHR { format, color_space: vk::ColorSpaceKHR::SRGB_NONLINEAR }
    }

    #[test]
    fn an_srgb_format_is_chosen_over_a_unorm_one_listed_first() {
        use vk::Format as F;
        let offered = [surface(F::B8G8R8A8_UNORM), surface(F::R8G8B8A8_SRGB)];
        assert_eq!(choose_surface_format(&offered).map(|f| f.format), Some(F::R8G8B8A8_SRGB));
        let offered = [surface(F::R8G8B8A8_SRGB), surface(F::B8G8R8A8_SRGB)];
        assert_eq!(choose_surface_format(&offered).map(|f| f.format), Some(F::B8G8R8A8_SRGB));
        let unorm_only = [surface(F::A2B10G10R10_UNORM_PACK32), surface(F::B8G8R8A8_UNORM)];
        assert_eq!(choose_surface_format(&unorm_only).map(|f| f.format), Some(F::A2B10G10R10_UNORM_PACK32));
        assert_eq!(choose_surface_format(&[]), None);
    }

    #[test]
    fn a_unorm_or_unblittable_image_is_drawn_into_and_encoded_when_unorm() {
        use vk::{Format as F, FormatFeatureFlags as Feat, ImageUsageFlags as U};
        let all = U::TRANSFER_DST | U::COLOR_ATTACHMENT;
        assert_eq!(choose_present_method(F::B8G8R8A8_SRGB, all, Feat::BLIT_DST), PresentMethod::Blit);
        assert_eq!(
            choose_present_method(F::B8G8R8A8_SRGB, U::COLOR_ATTACHMENT, Feat::BLIT_DST),
            PresentMethod::Draw { encode_srgb: false },
            "no TRANSFER_DST usage"
        );
        assert_eq!(
            choose_present_method(F::B8G8R8A8_SRGB, all, Feat::COLOR_ATTACHMENT),
            PresentMethod::Draw { encode_srgb: false },
            "no BLIT_DST feature"
        );
        assert_eq!(
            choose_present_method(F::B8G8R8A8_UNORM, all, Feat::BLIT_DST),
            PresentMethod::Draw { encode_srgb: true },
            "a blit into UNORM would store linear values"
        );
    }

    #[test]
    fn composite_alpha_is_opaque_where_supported_else_the_first_supported() {
        use vk::CompositeAlphaFlagsKHR as A;
        assert_eq!(choose_composite_alpha(A::OPAQUE | A::INHERIT), A::OPAQUE);
        assert_eq!(choose_composite_alpha(A::INHERIT | A::PRE_MULTIPLIED), A::INHERIT);
        assert_eq!(choose_composite_alpha(A::POST_MULTIPLIED), A::POST_MULTIPLIED);
    }
}
