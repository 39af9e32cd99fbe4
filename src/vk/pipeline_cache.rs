//! A `VkPipelineCache` persisted to disk. The file's header (length, version, vendor, device,
//! cache UUID) is checked before the data is handed to the driver: a corrupt or foreign file is
//! discarded with a warning, never trusted.

use super::deferred::Retired;
use super::device::Device;
use super::error::{Context, VkResult};
use super::physical::DeviceInfo;
use ash::vk;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// `VkPipelineCacheHeaderVersionOne` is 32 bytes.
const HEADER_LEN: usize = 32;

pub struct PipelineCache {
    pub raw: vk::PipelineCache,
    path: Option<PathBuf>,
    device: Arc<Device>,
}

/// `$XDG_CACHE_HOME/piazza/pipeline-cache.bin`, else `~/.cache/piazza/pipeline-cache.bin`.
pub fn default_cache_path() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))?;
    Some(base.join("piazza").join("pipeline-cache.bin"))
}

/// Checks that `data` starts with a version-one header for this device.
pub fn check_header(data: &[u8], info: &DeviceInfo) -> Result<(), String> {
    if data.len() < HEADER_LEN {
        return Err(format!("{} bytes is shorter than a cache header", data.len()));
    }
    let word = |i: usize| u32::from_le_bytes([data[i], data[i + 1], data[i + 2], data[i + 3]]);
    let (len, version, vendor, device) = (word(0), word(4), word(8), word(12));
    if len as usize != HEADER_LEN || version != vk::PipelineCacheHeaderVersion::ONE.as_raw() as u32 {
        return Err(format!("unknown header (length {len}, version {version})"));
    }
    if vendor != info.vendor_id || device != info.device_id {
        return Err(format!(
            "made for device {vendor:#x}:{device:#x}, this is {:#x}:{:#x}",
            info.vendor_id, info.device_id
        ));
    }
    if data[16..32] != info.pipeline_cache_uuid {
        return Err("made by another driver version (cache UUID differs)".into());
    }
    Ok(())
}

impl PipelineCache {
    /// Loads the cache at `path` if it is valid for this device; `None` keeps it in memory only.
    pub fn new(device: &Arc<Device>, path: Option<&Path>) -> VkResult<PipelineCache> {
        let initial = path.and_then(|p| match std::fs::read(p) {
            Ok(data) => match check_header(&data, &device.info) {
                Ok(()) => Some(data),
                Err(why) => {
                    log::warn!("{}: discarding the pipeline cache: {why}", p.display());
                    None
                }
            },
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => {
                log::warn!("{}: cannot read the pipeline cache: {e}", p.display());
                None
            }
        });
        let info = vk::PipelineCacheCreateInfo::default().initial_data(initial.as_deref().unwrap_or(&[]));
        // SAFETY: the data's header was checked for this device; the driver validates the rest.
        let raw = unsafe { device.raw.create_pipeline_cache(&info, None) }.call("vkCreatePipelineCache")?;
        device.set_name(raw, "pipeline cache");
        Ok(PipelineCache { raw, path: path.map(Path::to_path_buf), device: device.clone() })
    }

    /// Writes the cache to its file (through a temporary file and a rename).
    pub fn save(&self) -> Result<(), String> {
        let Some(path) = &self.path else { return Ok(()) };
        // SAFETY: reading a live cache.
        let data = unsafe { self.device.raw.get_pipeline_cache_data(self.raw) }.map_err(|e| e.to_string())?;
        let dir = path.parent().ok_or("no folder")?;
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let tmp = path.with_extension("partial");
        std::fs::write(&tmp, &data).map_err(|e| format!("{}: {e}", tmp.display()))?;
        std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
    }
}

impl Drop for PipelineCache {
    fn drop(&mut self) {
        if let Err(e) = self.save() {
            log::warn!("saving the pipeline cache: {e}");
        }
        self.device.retire(Retired::PipelineCache(self.raw));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info() -> DeviceInfo {
        DeviceInfo {
            index: 0,
            raw: vk::PhysicalDevice::null(),
            name: "test".into(),
            kind: vk::PhysicalDeviceType::CPU,
            api_version: vk::API_VERSION_1_3,
            offered: Default::default(),
            driver_name: String::new(),
            driver_info: String::new(),
            graphics_queue_family: Some(0),
            timestamp_period_ns: 1.0,
            timestamp_valid_bits: 64,
            vendor_id: 0x10005,
            device_id: 0,
            pipeline_cache_uuid: [7; 16],
        }
    }

    fn header(vendor: u32, uuid: [u8; 16]) -> Vec<u8> {
        let mut h = Vec::new();
        for w in [32u32, 1, vendor, 0] {
            h.extend(w.to_le_bytes());
        }
        h.extend(uuid);
        h.extend([1, 2, 3]); // driver payload
        h
    }

    #[test]
    fn accepts_its_own_device_and_rejects_corrupt_or_foreign_data() {
        assert_eq!(check_header(&header(0x10005, [7; 16]), &info()), Ok(()));
        assert!(check_header(&[1, 2, 3], &info()).unwrap_err().contains("shorter"));
        assert!(check_header(&header(0x10de, [7; 16]), &info()).unwrap_err().contains("made for device"));
        assert!(check_header(&header(0x10005, [8; 16]), &info()).unwrap_err().contains("UUID"));
        let mut bad_version = header(0x10005, [7; 16]);
        bad_version[4] = 9;
        assert!(check_header(&bad_version, &info()).unwrap_err().contains("unknown header"));
    }
}
