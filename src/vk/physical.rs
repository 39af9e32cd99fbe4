//! Physical devices: listing them for `piazza devices` and choosing one to render with.

use super::error::{Context, VkError, VkResult};
use super::instance::{version_string, Instance};
use ash::vk;

/// What `piazza devices` shows about one device, and what selection ranks by.
#[derive(Clone, Debug)]
pub struct DeviceInfo {
    pub index: usize,
    pub raw: vk::PhysicalDevice,
    pub name: String,
    pub kind: vk::PhysicalDeviceType,
    pub api_version: u32,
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

    pub fn usable(&self) -> bool {
        self.api_version >= vk::API_VERSION_1_3 && self.graphics_queue_family.is_some()
    }

    /// One line for `piazza devices`.
    pub fn summary(&self) -> String {
        format!(
            "{}: {} ({}), Vulkan {}, driver {} {}{}",
            self.index,
            self.name,
            self.kind_name(),
            version_string(self.api_version),
            self.driver_name,
            self.driver_info,
            if self.usable() { "" } else { " [unusable: needs Vulkan 1.3 and a graphics queue]" }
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
    let text = |s: Result<&std::ffi::CStr, _>| {
        s.map(|c: &std::ffi::CStr| c.to_string_lossy().into_owned()).unwrap_or_default()
    };
    DeviceInfo {
        index,
        raw,
        name: text(props.device_name_as_c_str()),
        kind: props.device_type,
        api_version: props.api_version,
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
                lacks: "Vulkan 1.3 or a graphics queue (piazza needs both)".into(),
            }),
            None => Err(VkError::NoSuchDevice { wanted: wanted.to_string(), available: listing() }),
        };
    }
    usable.iter().copied().max_by_key(|d| (rank(d.kind), std::cmp::Reverse(d.index))).cloned().ok_or_else(|| {
        VkError::NoDevice(if devices.is_empty() { String::new() } else { format!(" (found: {})", listing()) })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dev(index: usize, name: &str, kind: vk::PhysicalDeviceType, api: u32) -> DeviceInfo {
        DeviceInfo {
            index,
            raw: vk::PhysicalDevice::null(),
            name: name.into(),
            kind,
            api_version: api,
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
    fn skips_devices_below_vulkan_1_3() {
        let devices = [
            dev(0, "old GPU", vk::PhysicalDeviceType::DISCRETE_GPU, vk::API_VERSION_1_2),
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
