//! An instance and a device chosen for it: what every headless run, test and viewer starts from.

use super::device::{Device, DeviceDesc};
use super::error::VkResult;
use super::instance::{Instance, InstanceDesc};
use super::physical::{choose_device, list_devices};
use std::ffi::CStr;
use std::sync::Arc;

#[derive(Clone, Debug, Default)]
pub struct ContextDesc {
    pub validation: bool,
    /// `--gpu NAME|INDEX`.
    pub gpu: Option<String>,
    /// Surface extensions for a window; empty for headless.
    pub surface_extensions: Vec<&'static CStr>,
    /// The highest Vulkan version to use (see [`InstanceDesc::max_api`]).
    pub max_api: Option<u32>,
}

pub struct Context {
    pub device: Arc<Device>,
    pub instance: Arc<Instance>,
}

impl Context {
    pub fn new(desc: &ContextDesc) -> VkResult<Context> {
        let instance = Instance::new(&InstanceDesc {
            validation: desc.validation,
            surface_extensions: desc.surface_extensions.clone(),
            max_api: desc.max_api,
        })?;
        let devices = list_devices(&instance)?;
        let info = choose_device(&devices, desc.gpu.as_deref())?;
        let device =
            Device::new(instance.clone(), info, &DeviceDesc { swapchain: !desc.surface_extensions.is_empty() })?;
        Ok(Context { device, instance })
    }
}
