//! The logical device: one graphics queue, the memory allocator, debug names and the queue of
//! retired handles.
//!
//! Teardown order (in `Drop`): wait idle, destroy every retired handle, drop the allocator, destroy
//! the device; the `Arc<Instance>` field is dropped after, so the instance outlives the device.

use super::deferred::{self, RetireQueue, Retired};
use super::error::{Context, VkError, VkResult};
use super::features::{EnabledFeatures, Features};
use super::instance::Instance;
use super::physical::DeviceInfo;
use super::promoted;
use super::shader::ShaderLibrary;
use super::support::ApiRoute;
use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use std::ffi::CStr;
use std::mem::ManuallyDrop;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

/// How to create a [`Device`].
#[derive(Clone, Debug, Default)]
pub struct DeviceDesc {
    /// Enable VK_KHR_swapchain (the viewer); headless rendering needs none.
    pub swapchain: bool,
}

pub struct Device {
    pub raw: ash::Device,
    pub info: DeviceInfo,
    pub queue: vk::Queue,
    pub queue_family: u32,
    /// Where its Vulkan 1.3 commands come from (`raw` is loaded for it: callers need not ask).
    pub route: ApiRoute,
    pub features: Features,
    pub limits: vk::PhysicalDeviceLimits,
    pub debug_utils: Option<ash::ext::debug_utils::Device>,
    /// VK_EXT_calibrated_timestamps, enabled where the device can sample its timestamp clock
    /// together with CLOCK_MONOTONIC (the clock `std::time::Instant` reads on Linux): the
    /// profile's trace places GPU spans on the CPU timeline with it.
    pub calibrated_timestamps: Option<ash::ext::calibrated_timestamps::Device>,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    retired: Mutex<RetireQueue>,
    /// The frame being recorded; frames count from 1, so 0 means "before any frame".
    frame: AtomicU64,
    /// The SPIR-V each shader stands for now (the build's, or a hot-reloaded version).
    pub shaders: ShaderLibrary,
    pub instance: Arc<Instance>,
}

impl Device {
    pub fn new(instance: Arc<Instance>, info: DeviceInfo, desc: &DeviceDesc) -> VkResult<Arc<Device>> {
        let pd = info.raw;
        let queue_family = info
            .graphics_queue_family
            .ok_or_else(|| VkError::NoDevice(format!(" ({} has no graphics queue)", info.name)))?;

        let missing = info.missing();
        let Some(route) = info.route().filter(|_| missing.is_empty()) else {
            return Err(VkError::Unsupported {
                device: info.name.clone(),
                lacks: format!("lacks {} (piazza needs Vulkan 1.3, or 1.2 with those extensions)", missing.join(", ")),
            });
        };
        let mut have12 = vk::PhysicalDeviceVulkan12Features::default();
        let mut have = vk::PhysicalDeviceFeatures2::default().push_next(&mut have12);
        // SAFETY: `pd` belongs to `instance`; the chain borrows locals (1.2 core structs).
        unsafe { instance.raw.get_physical_device_features2(pd, &mut have) };
        let features = Features::offered(&have.features, &have12);
        for fallback in features.fallbacks() {
            log::warn!("{}: {fallback}", info.name);
        }
        if !info.offered.maintenance4 {
            log::warn!("{}: no maintenance4: shader interfaces matched strictly", info.name);
        }
        let mut enabled = EnabledFeatures::new(route, &info.offered, &features);
        let mut extensions: Vec<*const std::ffi::c_char> = enabled.extensions.iter().map(|e| e.as_ptr()).collect();
        if desc.swapchain {
            extensions.push(ash::khr::swapchain::NAME.as_ptr());
        }
        // Calibrated timestamps (profiling): where offered with both time domains piazza needs.
        let calibrated = supports_calibrated_timestamps(&instance, pd);
        if calibrated {
            extensions.push(ash::ext::calibrated_timestamps::NAME.as_ptr());
        }
        let priorities = [1.0];
        let queue_info =
            vk::DeviceQueueCreateInfo::default().queue_family_index(queue_family).queue_priorities(&priorities);
        let create = enabled.chain(
            vk::DeviceCreateInfo::default()
                .queue_create_infos(std::slice::from_ref(&queue_info))
                .enabled_extension_names(&extensions),
        );
        // SAFETY: the create-info borrows locals that outlive the call.
        let created = unsafe { instance.raw.create_device(pd, &create, None) }.call("vkCreateDevice")?;
        let raw = promoted::load_device(&instance.raw, created.handle(), route);
        let queue = unsafe { raw.get_device_queue(queue_family, 0) };
        let limits = unsafe { instance.raw.get_physical_device_properties(pd) }.limits;
        let debug_utils =
            instance.debug_utils.as_ref().map(|_| ash::ext::debug_utils::Device::new(&instance.raw, &raw));

        let calibrated_timestamps =
            calibrated.then(|| ash::ext::calibrated_timestamps::Device::new(&instance.raw, &raw));

        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.raw.clone(),
            device: raw.clone(),
            physical_device: pd,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        });
        let allocator = match allocator {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: nothing was created from the device yet; it is destroyed once, here.
                unsafe { raw.destroy_device(None) };
                return Err(VkError::Alloc { name: "the memory allocator".into(), source: e });
            }
        };
        log::info!("device: {} ({}), {route:?}, features: {features:?}", info.name, info.driver_info);
        let device = Device {
            raw,
            info,
            queue,
            queue_family,
            route,
            features,
            limits,
            debug_utils,
            calibrated_timestamps,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            retired: Mutex::new(RetireQueue::default()),
            frame: AtomicU64::new(0),
            shaders: ShaderLibrary::default(),
            instance,
        };
        device.set_name(device.queue, "graphics queue");
        Ok(Arc::new(device))
    }

    /// The allocator, locked. Never held across a call that could lock it again.
    pub fn allocator(&self) -> MutexGuard<'_, Allocator> {
        // A panic while holding the lock leaves the allocator's state intact; keep going.
        self.allocator.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Gives `object` a name that validation messages, RenderDoc and Nsight show.
    pub fn set_name<H: vk::Handle>(&self, object: H, name: &str) {
        let Some(du) = &self.debug_utils else { return };
        let Ok(name) = std::ffi::CString::new(name) else {
            return;
        };
        let info = vk::DebugUtilsObjectNameInfoEXT::default().object_handle(object).object_name(&name);
        // SAFETY: `object` is a live handle of this device; a failed name is harmless.
        let _ = unsafe { du.set_debug_utils_object_name(&info) };
    }

    /// Opens a debug label region in `cmd` (closed by [`Device::end_label`]).
    pub fn begin_label(&self, cmd: vk::CommandBuffer, name: &CStr) {
        if let Some(du) = &self.debug_utils {
            let label = vk::DebugUtilsLabelEXT::default().label_name(name);
            // SAFETY: `cmd` is recording.
            unsafe { du.cmd_begin_debug_utils_label(cmd, &label) };
        }
    }

    pub fn end_label(&self, cmd: vk::CommandBuffer) {
        if let Some(du) = &self.debug_utils {
            // SAFETY: matched with `begin_label` on the same recording `cmd`.
            unsafe { du.cmd_end_debug_utils_label(cmd) };
        }
    }

    /// Starts recording frame `n + 1` and returns its number: handles retired from now on wait
    /// for this frame's fence.
    pub fn begin_frame(&self) -> u64 {
        self.frame.fetch_add(1, Ordering::SeqCst) + 1
    }

    pub fn current_frame(&self) -> u64 {
        self.frame.load(Ordering::SeqCst)
    }

    /// Hands a handle to the retire queue; it is destroyed after the current frame completes.
    pub fn retire(&self, handle: Retired) {
        let frame = self.current_frame();
        self.retired.lock().unwrap_or_else(|e| e.into_inner()).push(frame, handle);
    }

    /// Destroys the handles whose last frame is `completed` or older. Call after that frame's
    /// fence has signalled.
    pub fn collect_garbage(&self, completed: u64) {
        let done = self.retired.lock().unwrap_or_else(|e| e.into_inner()).take_completed(completed);
        let mut allocator = self.allocator();
        for handle in done {
            // SAFETY: frame `completed` and every earlier frame have finished on the GPU.
            unsafe { deferred::destroy(&self.raw, &mut allocator, handle) };
        }
    }

    /// Names of the memory allocations still alive (after [`Device::wait_idle`], only what some
    /// owner still holds): how tests check that dropping an owner frees everything.
    pub fn live_allocations(&self) -> Vec<String> {
        self.allocator().generate_report().allocations.into_iter().map(|a| a.name).collect()
    }

    /// Waits until the GPU is idle (resize, reload, shutdown only) and frees everything retired.
    pub fn wait_idle(&self) -> VkResult<()> {
        // SAFETY: the queue is externally synchronised by the single-threaded renderer.
        unsafe { self.raw.device_wait_idle() }.call("vkDeviceWaitIdle")?;
        self.collect_garbage(u64::MAX);
        Ok(())
    }
}

/// Whether `pd` offers VK_EXT_calibrated_timestamps with the DEVICE and CLOCK_MONOTONIC domains.
fn supports_calibrated_timestamps(instance: &Instance, pd: vk::PhysicalDevice) -> bool {
    // SAFETY: `pd` belongs to `instance`.
    let Ok(extensions) = (unsafe { instance.raw.enumerate_device_extension_properties(pd) }) else {
        return false;
    };
    let name = ash::ext::calibrated_timestamps::NAME;
    if !extensions.iter().any(|e| e.extension_name_as_c_str() == Ok(name)) {
        return false;
    }
    let loader = ash::ext::calibrated_timestamps::Instance::new(&instance.entry, &instance.raw);
    // SAFETY: the extension is offered by `pd`.
    let domains = unsafe { loader.get_physical_device_calibrateable_time_domains(pd) }.unwrap_or_default();
    domains.contains(&vk::TimeDomainEXT::DEVICE) && domains.contains(&vk::TimeDomainEXT::CLOCK_MONOTONIC)
}

impl Drop for Device {
    fn drop(&mut self) {
        // SAFETY: every owner of a device handle holds an Arc<Device>, so only retired handles
        // remain; after the wait none is in use.
        unsafe {
            let _ = self.raw.device_wait_idle();
            let all = self.retired.lock().unwrap_or_else(|e| e.into_inner()).take_all();
            let mut allocator = self.allocator.lock().unwrap_or_else(|e| e.into_inner());
            for handle in all {
                deferred::destroy(&self.raw, &mut allocator, handle);
            }
            // Anything still allocated now is an owner that outlived the device: a leak.
            allocator.report_memory_leaks(log::Level::Error);
            drop(allocator);
            // gpu-allocator frees its memory blocks here, which needs the device alive.
            ManuallyDrop::drop(&mut self.allocator);
            self.raw.destroy_device(None);
        }
    }
}
