//! Physical devices: listing them for `piazza devices` and choosing one to render with.

use super::error::{Context, VkError, VkResult};
use super::instance::{version_string, Instance};
use super::support::{self, ApiRoute, Offered};
use ash::vk;
use std::ffi::CStr;

/// What `piazza devices` shows about one device, and what selection ranks by.
#[derive(Clone, Debug)]
pub struct DeviceInfo {
    pub index: usize,
    pub raw: vk::PhysicalDevice,
    pub name: String,
    pub kind: vk::PhysicalDeviceType,
    /// The version piazza uses the device at: its own, capped by the instance's (1.3, or lower
    /// under `PIAZZA_VULKAN_API`).
    pub api_version: u32,
    /// What it offers of the parts piazza needs beyond 1.2 core, by the route `api_version` takes.
    pub offered: Offered,
    /// The driver's name and version string (VkPhysicalDeviceDriverProperties), e.g.
    /// `llvmpipe` / `Mesa 22.3.6`.
    pub driver_name: String,
    pub driver_info: String,
    /// A queue family that does graphics (and so transfer); `None` if the device has none.
    pub graphics_queue_family: Option<u32>,
    pub timestamp_period_ns: f32,
    /// Valid bits of timestamps on the graphics queue (0: no timestamps there).
    pub timestamp_valid_bits: u32,
    pub vendor_id: u32,
    pub device_id: u32,
    /// Identifies pipeline-cache data this device (and driver version) accepts.
    pub pipeline_cache_uuid: [u8; 16],
}

impl DeviceInfo {
    pub fn kind_name(&self) -> &'static str {
        match self.kind {
            vk::PhysicalDeviceType::DISCRETE_GPU => "discrete GPU",
            vk::PhysicalDeviceType::INTEGRATED_GPU => "integrated GPU",
            vk::PhysicalDeviceType::VIRTUAL_GPU => "virtual GPU",
            vk::PhysicalDeviceType::CPU => "CPU",
            _ => "other",
        }
    }

    /// Where its Vulkan 1.3 parts come from; `None` below 1.2.
    pub fn route(&self) -> Option<ApiRoute> {
        ApiRoute::for_version(self.api_version)
    }

    /// What it lacks of what piazza requires, each named; empty when usable.
    pub fn missing(&self) -> Vec<String> {
        let mut missing = support::missing(self.api_version, &self.offered);
        if self.graphics_queue_family.is_none() {
            missing.push("a graphics queue".into());
        }
        missing
    }

    pub fn usable(&self) -> bool {
        self.missing().is_empty()
    }

    /// One line for `piazza devices`.
    pub fn summary(&self) -> String {
        let missing = self.missing();
        let state = match self.route() {
            _ if !missing.is_empty() => format!(" [unusable: lacks {}]", missing.join(", ")),
            Some(ApiRoute::Extensions12) => " (Vulkan 1.3 parts through extensions)".into(),
            _ => String::new(),
        };
        format!(
            "{}: {} ({}), Vulkan {}, driver {} {}{state}",
            self.index,
            self.name,
            self.kind_name(),
            version_string(self.api_version),
            self.driver_name,
            self.driver_info,
        )
    }
}

/// Every physical device the loader reports, in its order.
pub fn list_devices(instance: &Instance) -> VkResult<Vec<DeviceInfo>> {
    // SAFETY: queries on a live instance.
    let devices = unsafe { instance.raw.enumerate_physical_devices() }.call("vkEnumeratePhysicalDevices")?;
    Ok(devices.into_iter().enumerate().map(|(index, pd)| describe(instance, index, pd)).collect())
}

fn describe(instance: &Instance, index: usize, raw: vk::PhysicalDevice) -> DeviceInfo {
    let mut driver = vk::PhysicalDeviceDriverProperties::default();
    let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
    // SAFETY: `raw` came from this instance; the chain borrows locals.
    unsafe { instance.raw.get_physical_device_properties2(raw, &mut props2) };
    let props = props2.properties;
    let families = unsafe { instance.raw.get_physical_device_queue_family_properties(raw) };
    let graphics_queue_family = families
        .iter()
        .position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS) && f.timestamp_valid_bits > 0)
        .or_else(|| families.iter().position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS)))
        .map(|i| i as u32);
    let timestamp_valid_bits = graphics_queue_family.map_or(0, |f| families[f as usize].timestamp_valid_bits);
    // Patch levels aside (the low 12 bits), the lower of the device's and the instance's.
    let patchless = |v: u32| v & !0xfff;
    let api_version = if patchless(props.api_version) > patchless(instance.api_version) {
        instance.api_version
    } else {
        props.api_version
    };
    let text = |s: Result<&std::ffi::CStr, _>| {
        s.map(|c: &std::ffi::CStr| c.to_string_lossy().into_owned()).unwrap_or_default()
    };
    DeviceInfo {
        index,
        raw,
        name: text(props.device_name_as_c_str()),
        kind: props.device_type,
        api_version,
        offered: offered(instance, raw, api_version),
        driver_name: text(driver.driver_name_as_c_str()),
        driver_info: text(driver.driver_info_as_c_str()),
        graphics_queue_family,
        timestamp_period_ns: props.limits.timestamp_period,
        timestamp_valid_bits,
        vendor_id: props.vendor_id,
        device_id: props.device_id,
        pipeline_cache_uuid: props.pipeline_cache_uuid,
    }
}

/// What `raw`, used at version `api`, offers of piazza's parts: from the core 1.3 features, or on
/// 1.2 from each listed extension's feature struct (only listed ones are chained: a struct of an
/// extension the device lacks is not valid in the query).
fn offered(instance: &Instance, raw: vk::PhysicalDevice, api: u32) -> Offered {
    // SAFETY: `raw` came from this instance.
    let listed = unsafe { instance.raw.enumerate_device_extension_properties(raw) }.unwrap_or_default();
    let has = |name: &CStr| listed.iter().any(|e| e.extension_name_as_c_str() == Ok(name));
    let on = |b: vk::Bool32| b == vk::TRUE;
    let mut v12 = vk::PhysicalDeviceVulkan12Features::default();
    if api >= vk::API_VERSION_1_3 {
        let mut v13 = vk::PhysicalDeviceVulkan13Features::default();
        let mut query = vk::PhysicalDeviceFeatures2::default().push_next(&mut v12).push_next(&mut v13);
        // SAFETY: the chain borrows locals; both structs are core at this version.
        unsafe { instance.raw.get_physical_device_features2(raw, &mut query) };
        return Offered {
            dynamic_rendering: on(v13.dynamic_rendering),
            synchronization2: on(v13.synchronization2),
            demote_to_helper_invocation: on(v13.shader_demote_to_helper_invocation),
            // Core 1.3 commands without a feature bit.
            extended_dynamic_state: true,
            separate_depth_stencil_layouts: on(v12.separate_depth_stencil_layouts),
            maintenance4: on(v13.maintenance4),
        };
    }
    let mut rendering = vk::PhysicalDeviceDynamicRenderingFeaturesKHR::default();
    let mut sync2 = vk::PhysicalDeviceSynchronization2FeaturesKHR::default();
    let mut demote = vk::PhysicalDeviceShaderDemoteToHelperInvocationFeaturesEXT::default();
    let mut dynamic_state = vk::PhysicalDeviceExtendedDynamicStateFeaturesEXT::default();
    let mut m4 = vk::PhysicalDeviceMaintenance4FeaturesKHR::default();
    let mut query = vk::PhysicalDeviceFeatures2::default().push_next(&mut v12);
    if has(ash::khr::dynamic_rendering::NAME) {
        query = query.push_next(&mut rendering);
    }
    if has(ash::khr::synchronization2::NAME) {
        query = query.push_next(&mut sync2);
    }
    if has(ash::ext::shader_demote_to_helper_invocation::NAME) {
        query = query.push_next(&mut demote);
    }
    if has(ash::ext::extended_dynamic_state::NAME) {
        query = query.push_next(&mut dynamic_state);
    }
    if has(ash::khr::maintenance4::NAME) {
        query = query.push_next(&mut m4);
    }
    // SAFETY: the chain borrows locals and holds only structs of listed extensions.
    unsafe { instance.raw.get_physical_device_features2(raw, &mut query) };
    Offered {
        dynamic_rendering: on(rendering.dynamic_rendering),
        synchronization2: on(sync2.synchronization2),
        demote_to_helper_invocation: on(demote.shader_demote_to_helper_invocation),
        extended_dynamic_state: on(dynamic_state.extended_dynamic_state),
        separate_depth_stencil_layouts: on(v12.separate_depth_stencil_layouts),
        maintenance4: on(m4.maintenance4),
    }
}

/// Preference among usable devices: discrete > integrated > virtual > CPU > other.
fn rank(kind: vk::PhysicalDeviceType) -> u32 {
    match kind {
        vk::PhysicalDeviceType::DISCRETE_GPU => 4,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 3,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 1,
        _ => 0,
    }
}

/// Picks the device to use: `wanted` is an index or a case-insensitive part of the name; without
/// it, the best-ranked usable device (the first of equals, in loader order).
pub fn choose_device(devices: &[DeviceInfo], wanted: Option<&str>) -> VkResult<DeviceInfo> {
    let usable: Vec<&DeviceInfo> = devices.iter().filter(|d| d.usable()).collect();
    let listing = || {
        if devices.is_empty() {
            "none".to_string()
        } else {
            devices.iter().map(|d| format!("{} {:?}", d.index, d.name)).collect::<Vec<_>>().join(", ")
        }
    };
    if let Some(wanted) = wanted {
        let found = match wanted.parse::<usize>() {
            Ok(i) => devices.iter().find(|d| d.index == i),
            Err(_) => devices.iter().find(|d| d.name.to_lowercase().contains(&wanted.to_lowercase())),
        };
        return match found {
            Some(d) if d.usable() => Ok(d.clone()),
            Some(d) => Err(VkError::Unsupported {
                device: format!("--gpu {wanted:?} is {}, which", d.name),
                lacks: format!(
                    "lacks {} (piazza needs Vulkan 1.3, or 1.2 with those extensions)",
                    d.missing().join(", ")
                ),
            }),
            None => Err(VkError::NoSuchDevice { wanted: wanted.to_string(), available: listing() }),
        };
    }
    usable.iter().copied().max_by_key(|d| (rank(d.kind), std::cmp::Reverse(d.index))).cloned().ok_or_else(|| {
        let lacking =
            devices.iter().map(|d| format!("{} {:?}, which lacks {}", d.index, d.name, d.missing().join(", ")));
        VkError::NoDevice(if devices.is_empty() {
            String::new()
        } else {
            format!(" (found: {})", lacking.collect::<Vec<_>>().join("; "))
        })
    })
}

#[cfg(test)]
mod tests {
    use super::super::support::EVERY_PART;
    use super::*;

    fn dev(index: usize, name: &str, kind: vk::PhysicalDeviceType, api: u32) -> DeviceInfo {
        DeviceInfo {
            index,
            raw: vk::PhysicalDevice::null(),
            name: name.into(),
            kind,
            api_version: api,
            offered: EVERY_PART,
            driver_name: String::new(),
            driver_info: String::new(),
            graphics_queue_family: Some(0),
            timestamp_period_ns: 1.0,
            timestamp_valid_bits: 64,
            vendor_id: 0,
            device_id: 0,
            pipeline_cache_uuid: [0; 16],
        }
    }

    /// Vulkan 1.2 as RenderDoc 1.24 presents lavapipe: every extension piazza needs, listed.
    fn v12_with_extensions(index: usize, name: &str) -> DeviceInfo {
        dev(index, name, vk::PhysicalDeviceType::CPU, vk::API_VERSION_1_2)
    }

    /// Vulkan 1.2 with core 1.2's features and none of the extensions.
    fn v12_without_extensions(index: usize, name: &str) -> DeviceInfo {
        let offered = Offered { separate_depth_stencil_layouts: true, ..Offered::default() };
        DeviceInfo { offered, ..dev(index, name, vk::PhysicalDeviceType::DISCRETE_GPU, vk::API_VERSION_1_2) }
    }

    #[test]
    fn chooses_vulkan_1_2_with_the_extensions_and_routes_through_them() {
        let chosen = choose_device(&[v12_with_extensions(0, "llvmpipe")], None).unwrap();
        assert_eq!(chosen.route(), Some(ApiRoute::Extensions12));
        assert!(chosen.summary().contains("through extensions"), "{}", chosen.summary());
        let v13 = dev(0, "llvmpipe", vk::PhysicalDeviceType::CPU, vk::API_VERSION_1_3);
        assert_eq!(v13.route(), Some(ApiRoute::Core13));
    }

    #[test]
    fn skips_vulkan_1_2_without_the_extensions_and_names_what_it_lacks() {
        let devices = [v12_without_extensions(0, "old GPU"), v12_with_extensions(1, "llvmpipe")];
        assert_eq!(choose_device(&devices, None).unwrap().name, "llvmpipe");
        let err = choose_device(&devices, Some("old")).unwrap_err().to_string();
        for ext in ["VK_KHR_dynamic_rendering", "VK_KHR_synchronization2", "VK_EXT_shader_demote_to_helper_invocation"]
        {
            assert!(err.contains(ext), "{err}");
        }
        assert!(devices[0].summary().contains("[unusable: lacks VK_KHR_dynamic_rendering"), "{}", devices[0].summary());
        let none = choose_device(&devices[..1], None).unwrap_err().to_string();
        assert!(none.contains("\"old GPU\", which lacks VK_KHR_dynamic_rendering (dynamicRendering)"), "{none}");
    }

    #[test]
    fn a_missing_optional_part_leaves_the_device_usable() {
        let d = DeviceInfo { offered: Offered { maintenance4: false, ..EVERY_PART }, ..v12_with_extensions(0, "x") };
        assert!(d.usable(), "{:?}", d.missing());
        let no_queue = DeviceInfo { graphics_queue_family: None, ..v12_with_extensions(0, "x") };
        assert_eq!(no_queue.missing(), ["a graphics queue"]);
    }

    #[test]
    fn prefers_discrete_over_integrated_over_cpu() {
        let v13 = vk::API_VERSION_1_3;
        let devices = [
            dev(0, "llvmpipe", vk::PhysicalDeviceType::CPU, v13),
            dev(1, "Intel UHD", vk::PhysicalDeviceType::INTEGRATED_GPU, v13),
            dev(2, "NVIDIA H100", vk::PhysicalDeviceType::DISCRETE_GPU, v13),
        ];
        assert_eq!(choose_device(&devices, None).unwrap().name, "NVIDIA H100");
        assert_eq!(choose_device(&devices[..2], None).unwrap().name, "Intel UHD");
    }

    #[test]
    fn skips_devices_below_vulkan_1_2() {
        let devices = [
            dev(0, "old GPU", vk::PhysicalDeviceType::DISCRETE_GPU, vk::API_VERSION_1_1),
            dev(1, "llvmpipe", vk::PhysicalDeviceType::CPU, vk::API_VERSION_1_3),
        ];
        assert_eq!(choose_device(&devices, None).unwrap().name, "llvmpipe");
        assert!(choose_device(&devices, Some("old")).is_err());
    }

    #[test]
    fn gpu_flag_matches_index_or_name_part() {
        let v13 = vk::API_VERSION_1_3;
        let devices = [
            dev(0, "llvmpipe (LLVM 15)", vk::PhysicalDeviceType::CPU, v13),
            dev(1, "AMD Radeon", vk::PhysicalDeviceType::DISCRETE_GPU, v13),
        ];
        assert_eq!(choose_device(&devices, Some("0")).unwrap().index, 0);
        assert_eq!(choose_device(&devices, Some("LLVMPIPE")).unwrap().index, 0);
        let err = choose_device(&devices, Some("nvidia")).unwrap_err().to_string();
        assert!(err.contains("--gpu \"nvidia\"") && err.contains("\"AMD Radeon\""), "{err}");
    }

    #[test]
    fn no_device_names_the_package() {
        let err = choose_device(&[], None).unwrap_err().to_string();
        assert!(err.contains("mesa-vulkan-drivers"), "{err}");
    }
}
