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
            return Err(VkError::Other(format!("{} cannot present to this window", device.info.name)));
        }
        let caps = unsafe { surface.loader.get_physical_device_surface_capabilities(pd, surface.raw) }
            .call("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?;
        let formats = unsafe { surface.loader.get_physical_device_surface_formats(pd, surface.raw) }
            .call("vkGetPhysicalDeviceSurfaceFormatsKHR")?;
        let modes = unsafe { surface.loader.get_physical_device_surface_present_modes(pd, surface.raw) }
            .call("vkGetPhysicalDeviceSurfacePresentModesKHR")?;
        let format = formats
            .iter()
            .find(|f| f.format == vk::Format::B8G8R8A8_SRGB && f.color_space == vk::ColorSpaceKHR::SRGB_NONLINEAR)
            .or_else(|| formats.iter().find(|f| f.format == vk::Format::R8G8B8A8_SRGB))
            .or(formats.first())
            .copied()
            .ok_or_else(|| VkError::Other("the window surface offers no formats".into()))?;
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
            .image_usage(vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::COLOR_ATTACHMENT)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(vk::CompositeAlphaFlagsKHR::OPAQUE)
            .present_mode(present_mode)
            .clipped(true)
            .old_swapchain(old.as_ref().map_or(vk::SwapchainKHR::null(), |o| o.raw));
        let raw = unsafe { loader.create_swapchain(&info, None) }.call("vkCreateSwapchainKHR")?;
        drop(old);
        let images = unsafe { loader.get_swapchain_images(raw) }.call("vkGetSwapchainImagesKHR")?;
        let render_finished = (0..images.len())
            .map(|i| Semaphore::new(device, &format!("render finished {i}")))
            .collect::<VkResult<_>>()?;
        log::info!(
            "swapchain: {} images {:?} {}x{} {:?}",
            images.len(),
            format.format,
            extent.width,
            extent.height,
            present_mode
        );
        Ok(Swapchain {
            raw,
            images,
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
        // SAFETY: the device is idle, so no image of this swapchain is in use.
        unsafe { self.loader.destroy_swapchain(self.raw, None) };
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
}
