//! The device's command table for its route: on Vulkan 1.2, each Vulkan 1.3 command piazza calls
//! is loaded from the extension it was promoted from, into the slot of its core name. Callers
//! call `device.raw.cmd_begin_rendering(..)` on either route and never ask which is live.
//!
//! This is sound because a promoted command is an alias in the Vulkan registry: the core and
//! extension commands have one signature and one behaviour (`vkCmdBeginRenderingKHR` *is*
//! `vkCmdBeginRendering`). It is the same table ash's own extension loaders
//! (`ash::khr::dynamic_rendering::Device`, ...) fill, kept in ash's core slots so the ~30 places
//! that record commands stay as they are.

use super::support::ApiRoute;
use ash::vk;
use std::ffi::{c_void, CStr};

/// Every Vulkan 1.3 command piazza calls, with the extension command it was promoted from.
/// tests/vulkan12_commands.rs fails if the source calls a 1.3 command missing here.
pub const PROMOTED_COMMANDS: [(&CStr, &CStr); 7] = [
    // VK_KHR_dynamic_rendering
    (c"vkCmdBeginRendering", c"vkCmdBeginRenderingKHR"),
    (c"vkCmdEndRendering", c"vkCmdEndRenderingKHR"),
    // VK_KHR_synchronization2
    (c"vkCmdPipelineBarrier2", c"vkCmdPipelineBarrier2KHR"),
    (c"vkQueueSubmit2", c"vkQueueSubmit2KHR"),
    (c"vkCmdWriteTimestamp2", c"vkCmdWriteTimestamp2KHR"),
    // VK_EXT_extended_dynamic_state
    (c"vkCmdSetCullMode", c"vkCmdSetCullModeEXT"),
    (c"vkCmdSetFrontFace", c"vkCmdSetFrontFaceEXT"),
];

/// The name to look `command` up by on `route`.
pub fn lookup_name(command: &CStr, route: ApiRoute) -> &CStr {
    match route {
        ApiRoute::Core13 => command,
        ApiRoute::Extensions12 => {
            PROMOTED_COMMANDS.iter().find(|(core, _)| *core == command).map_or(command, |(_, ext)| ext)
        }
    }
}

/// `device`'s command table (it was created from `instance` with the extensions of `route`).
pub fn load_device(instance: &ash::Instance, device: vk::Device, route: ApiRoute) -> ash::Device {
    let get_device_proc_addr = instance.fp_v1_0().get_device_proc_addr;
    // SAFETY: `device` is a live device of `instance`; each name found is a command of the
    // device's version or of an extension enabled on it (the 1.2 route enables every one whose
    // commands `PROMOTED_COMMANDS` maps to), with the signature of the core slot it fills. A
    // command not found is left to ash's stub, which panics naming it if called.
    unsafe {
        ash::Device::load_with(
            |name| {
                let pfn = get_device_proc_addr(device, lookup_name(name, route).as_ptr());
                std::mem::transmute::<vk::PFN_vkVoidFunction, *const c_void>(pfn)
            },
            device,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_promoted_command_is_its_core_name_with_the_extension_suffix() {
        for (core, ext) in PROMOTED_COMMANDS {
            let (core, ext) = (core.to_str().unwrap(), ext.to_str().unwrap());
            let suffix = ext.strip_prefix(core).unwrap_or_else(|| panic!("{ext} is not {core} with a suffix"));
            assert!(["KHR", "EXT"].contains(&suffix), "{ext}");
        }
    }

    #[test]
    fn the_1_2_route_looks_up_extension_names_and_leaves_the_rest() {
        assert_eq!(lookup_name(c"vkCmdBeginRendering", ApiRoute::Extensions12), c"vkCmdBeginRenderingKHR");
        assert_eq!(lookup_name(c"vkCmdSetCullMode", ApiRoute::Extensions12), c"vkCmdSetCullModeEXT");
        assert_eq!(lookup_name(c"vkCmdBeginRendering", ApiRoute::Core13), c"vkCmdBeginRendering");
        assert_eq!(lookup_name(c"vkCmdDraw", ApiRoute::Extensions12), c"vkCmdDraw");
    }
}
