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
        let api = api.unwrap_or(vk::API_VERSION_1_0);
        if api < vk::API_VERSION_1_3 {
            return Err(VkError::NoDevice(format!(
                " (the Vulkan loader is version {}, piazza needs 1.3)",
                version_string(api)
            )));
        }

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
        let app = vk::ApplicationInfo::default()
            .application_name(c"piazza")
            .engine_name(c"piazza")
            .api_version(vk::API_VERSION_1_3);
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
        Ok(Arc::new(Instance { entry, raw, debug_utils, messenger, counts, validation: desc.validation }))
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
