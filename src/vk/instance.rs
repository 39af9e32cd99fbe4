//! The Vulkan instance: loader, optional Khronos validation with synchronization validation, and
//! the per-instance debug messenger.

use super::debug::{messenger_info, ValidationCounts};
use super::error::{Context, VkError, VkResult};
use ash::vk;
use std::ffi::{c_char, CStr};
use std::sync::Arc;

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// How to create an [`Instance`].
#[derive(Clone, Debug, Default)]
pub struct InstanceDesc {
    /// Enable the Khronos validation layer with synchronization validation; an error if the
    /// layer is not installed.
    pub validation: bool,
    /// Extensions a window surface needs (from `ash_window::enumerate_required_extensions`).
    pub surface_extensions: Vec<&'static CStr>,
    /// The highest Vulkan version to use (`vk::API_VERSION_1_2` takes the extension route on a
    /// 1.3 device too); `None`: `PIAZZA_VULKAN_API` if set, else 1.3.
    pub max_api: Option<u32>,
}

/// The variable that caps the Vulkan version piazza uses (`1.2` or `1.3`), to run the 1.2 route
/// on a 1.3 driver.
pub const API_CAP_VARIABLE: &str = "PIAZZA_VULKAN_API";

/// The cap `PIAZZA_VULKAN_API` asks for, if set; an error naming it if it is not 1.2 or 1.3.
pub fn api_cap_from_env() -> VkResult<Option<u32>> {
    match std::env::var(API_CAP_VARIABLE) {
        Err(_) => Ok(None),
        Ok(v) => match v.trim() {
            "1.2" => Ok(Some(vk::API_VERSION_1_2)),
            "1.3" => Ok(Some(vk::API_VERSION_1_3)),
            other => Err(VkError::InvalidData {
                what: API_CAP_VARIABLE.into(),
                problem: format!("{other:?} is not a Vulkan version piazza runs at (1.2 or 1.3)"),
            }),
        },
    }
}

/// Owns the loader entry, the `VkInstance` and its debug messenger.
///
/// Teardown: messenger, then instance; `counts` (the messenger's user data) is dropped last.
pub struct Instance {
    pub entry: ash::Entry,
    pub raw: ash::Instance,
    /// Present when the loader offers VK_EXT_debug_utils: object names and command labels.
    pub debug_utils: Option<ash::ext::debug_utils::Instance>,
    messenger: vk::DebugUtilsMessengerEXT,
    counts: Arc<ValidationCounts>,
    validation: bool,
    /// The version asked for in `VkApplicationInfo`: the most any device is used at.
    pub api_version: u32,
}

impl Instance {
    pub fn new(desc: &InstanceDesc) -> VkResult<Arc<Instance>> {
        // SAFETY: loading the loader library runs its initialisers; it is the documented entry.
        let entry = unsafe { ash::Entry::load()? };
        // SAFETY: plain queries on a loaded entry.
        let layers =
            unsafe { entry.enumerate_instance_layer_properties() }.call("vkEnumerateInstanceLayerProperties")?;
        let extensions = unsafe { entry.enumerate_instance_extension_properties(None) }
            .call("vkEnumerateInstanceExtensionProperties")?;
        let has_layer = layers.iter().any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER));
        if desc.validation && !has_layer {
            return Err(VkError::ValidationLayerMissing);
        }
        let has_debug_utils = extensions.iter().any(|e| e.extension_name_as_c_str() == Ok(ash::ext::debug_utils::NAME));
        // SAFETY: a global query on a loaded entry point.
        let api = unsafe { entry.try_enumerate_instance_version() }.call("vkEnumerateInstanceVersion")?;
        let loader = api.unwrap_or(vk::API_VERSION_1_0);
        if loader < vk::API_VERSION_1_2 {
            return Err(VkError::NoDevice(format!(
                " (the Vulkan loader is version {}, piazza needs 1.2 or later)",
                version_string(loader)
            )));
        }
        let cap = match desc.max_api {
            Some(cap) => Some(cap),
            None => api_cap_from_env()?,
        };
        // 1.3 is the newest piazza is written against; a device newer still is used as 1.3.
        let api_version = loader.min(vk::API_VERSION_1_3).min(cap.unwrap_or(u32::MAX));

        let mut ext_names: Vec<*const c_char> = desc.surface_extensions.iter().map(|e| e.as_ptr()).collect();
        if has_debug_utils || desc.validation {
            ext_names.push(ash::ext::debug_utils::NAME.as_ptr());
        }
        let mut layer_names = Vec::new();
        if desc.validation {
            layer_names.push(VALIDATION_LAYER.as_ptr());
            // Provided by the validation layer itself.
            ext_names.push(ash::ext::validation_features::NAME.as_ptr());
        }

        let counts = Arc::new(ValidationCounts::default());
        let app =
            vk::ApplicationInfo::default().application_name(c"piazza").engine_name(c"piazza").api_version(api_version);
        let sync_validation = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&sync_validation);
        let mut messenger_ci = messenger_info(&counts);
        let mut create = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layer_names)
            .enabled_extension_names(&ext_names);
        if desc.validation {
            create = create.push_next(&mut features).push_next(&mut messenger_ci);
        }
        // SAFETY: every pointer in `create` borrows locals that outlive the call.
        let raw = match unsafe { entry.create_instance(&create, None) } {
            Ok(raw) => raw,
            // The loader's answer when it finds no driver (ICD) at all.
            Err(vk::Result::ERROR_INCOMPATIBLE_DRIVER) => {
                return Err(VkError::NoDevice(" (the Vulkan loader found no driver)".into()))
            }
            Err(result) => return Err(VkError::Call { call: "vkCreateInstance", result }),
        };

        let debug_utils =
            (has_debug_utils || desc.validation).then(|| ash::ext::debug_utils::Instance::new(&entry, &raw));
        let messenger = match (&debug_utils, desc.validation) {
            (Some(du), true) => {
                // SAFETY: `counts` outlives the messenger (dropped after it in `Drop`).
                match unsafe { du.create_debug_utils_messenger(&messenger_info(&counts), None) } {
                    Ok(m) => m,
                    Err(result) => {
                        unsafe { raw.destroy_instance(None) };
                        return Err(VkError::Call { call: "vkCreateDebugUtilsMessengerEXT", result });
                    }
                }
            }
            _ => vk::DebugUtilsMessengerEXT::null(),
        };
        Ok(Arc::new(Instance { entry, raw, debug_utils, messenger, counts, validation: desc.validation, api_version }))
    }

    /// Errors and warnings the validation layer has reported on this instance so far.
    pub fn validation(&self) -> &ValidationCounts {
        &self.counts
    }

    /// The counts, shared: they stay readable after the instance is destroyed, so messages
    /// about its own destruction are counted too.
    pub fn validation_counts(&self) -> Arc<ValidationCounts> {
        self.counts.clone()
    }

    pub fn validation_enabled(&self) -> bool {
        self.validation
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: every device and surface made from this instance holds an Arc to it, so none is
        // alive now.
        unsafe {
            if let Some(du) = &self.debug_utils {
                if self.messenger != vk::DebugUtilsMessengerEXT::null() {
                    du.destroy_debug_utils_messenger(self.messenger, None);
                }
            }
            self.raw.destroy_instance(None);
        }
    }
}

/// `1.3.239` from a packed Vulkan version.
pub fn version_string(v: u32) -> String {
    format!("{}.{}.{}", vk::api_version_major(v), vk::api_version_minor(v), vk::api_version_patch(v))
}
