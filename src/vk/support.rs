//! What piazza needs beyond Vulkan 1.2 core, and where a device provides it: core Vulkan 1.3, or
//! Vulkan 1.2 and one extension per part (RenderDoc 1.24 presents lavapipe as 1.2 with them).
//! Pure data, so device selection is tested without a device; `physical.rs` fills it in.

use ash::vk;
use std::ffi::CStr;

/// Where the Vulkan 1.3 commands and features piazza uses come from on a device.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ApiRoute {
    /// Vulkan 1.3: every part is core.
    Core13,
    /// Vulkan 1.2: each part from the extension it was promoted from (`PARTS`).
    Extensions12,
}

impl ApiRoute {
    /// The route for a device used at version `api`; `None` below Vulkan 1.2.
    pub fn for_version(api: u32) -> Option<ApiRoute> {
        match api {
            v if v >= vk::API_VERSION_1_3 => Some(ApiRoute::Core13),
            v if v >= vk::API_VERSION_1_2 => Some(ApiRoute::Extensions12),
            _ => None,
        }
    }
}

/// The parts piazza uses, as one device offers them: each `true` where the feature is on in the
/// core struct (1.3), or its extension is listed and the extension's feature is on (1.2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Offered {
    pub dynamic_rendering: bool,
    pub synchronization2: bool,
    /// `demote` (GLSL_EXT_demote_to_helper_invocation) in the G-buffer's alpha test.
    pub demote_to_helper_invocation: bool,
    /// Dynamic cull mode and front face (mirrored transforms, shadow casters).
    pub extended_dynamic_state: bool,
    /// DEPTH_ATTACHMENT_OPTIMAL and DEPTH_READ_ONLY layouts for depth-only images (core 1.2).
    pub separate_depth_stencil_layouts: bool,
    /// Optional: relaxed interface matching (a vec4 output read as a vec2).
    pub maintenance4: bool,
}

/// A device with every part (tests).
#[cfg(test)]
pub(crate) const EVERY_PART: Offered = Offered {
    dynamic_rendering: true,
    synchronization2: true,
    demote_to_helper_invocation: true,
    extended_dynamic_state: true,
    separate_depth_stencil_layouts: true,
    maintenance4: true,
};

/// One part: its feature's name, the extension that offers it on 1.2 (`None`: core in 1.2), and
/// whether piazza can run without it.
pub struct Part {
    pub feature: &'static str,
    pub extension: Option<&'static CStr>,
    pub required: bool,
    pub offered: fn(&Offered) -> bool,
}

/// Every part, in the order messages list them.
pub const PARTS: [Part; 6] = [
    Part {
        feature: "dynamicRendering",
        extension: Some(ash::khr::dynamic_rendering::NAME),
        required: true,
        offered: |o| o.dynamic_rendering,
    },
    Part {
        feature: "synchronization2",
        extension: Some(ash::khr::synchronization2::NAME),
        required: true,
        offered: |o| o.synchronization2,
    },
    Part {
        feature: "shaderDemoteToHelperInvocation",
        extension: Some(ash::ext::shader_demote_to_helper_invocation::NAME),
        required: true,
        offered: |o| o.demote_to_helper_invocation,
    },
    Part {
        feature: "extendedDynamicState",
        extension: Some(ash::ext::extended_dynamic_state::NAME),
        required: true,
        offered: |o| o.extended_dynamic_state,
    },
    Part {
        feature: "separateDepthStencilLayouts",
        extension: None,
        required: true,
        offered: |o| o.separate_depth_stencil_layouts,
    },
    Part {
        feature: "maintenance4",
        extension: Some(ash::khr::maintenance4::NAME),
        required: false,
        offered: |o| o.maintenance4,
    },
];

/// What a device used at version `api` lacks of what piazza requires, each named as the device
/// would offer it (`VK_KHR_dynamic_rendering (dynamicRendering)` on 1.2, `dynamicRendering` on
/// 1.3); empty when it has everything.
pub fn missing(api: u32, offered: &Offered) -> Vec<String> {
    let Some(route) = ApiRoute::for_version(api) else {
        return vec!["Vulkan 1.2 or later".into()];
    };
    PARTS
        .iter()
        .filter(|p| p.required && !(p.offered)(offered))
        .map(|p| match (route, p.extension) {
            (ApiRoute::Extensions12, Some(ext)) => format!("{} ({})", ext.to_string_lossy(), p.feature),
            _ => p.feature.to_string(),
        })
        .collect()
}

/// The device extensions to enable for `route`: on 1.2, each offered part's; on 1.3, none.
pub fn extensions(route: ApiRoute, offered: &Offered) -> Vec<&'static CStr> {
    match route {
        ApiRoute::Core13 => Vec::new(),
        ApiRoute::Extensions12 => PARTS.iter().filter(|p| (p.offered)(offered)).filter_map(|p| p.extension).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_device_with_every_part_lacks_nothing_on_either_route() {
        assert!(missing(vk::API_VERSION_1_3, &EVERY_PART).is_empty());
        assert!(missing(vk::API_VERSION_1_2, &EVERY_PART).is_empty());
    }

    #[test]
    fn vulkan_1_2_without_extensions_names_each_missing_extension() {
        let bare = Offered { separate_depth_stencil_layouts: true, ..Offered::default() };
        assert_eq!(
            missing(vk::API_VERSION_1_2, &bare),
            [
                "VK_KHR_dynamic_rendering (dynamicRendering)",
                "VK_KHR_synchronization2 (synchronization2)",
                "VK_EXT_shader_demote_to_helper_invocation (shaderDemoteToHelperInvocation)",
                "VK_EXT_extended_dynamic_state (extendedDynamicState)",
            ]
        );
    }

    #[test]
    fn an_optional_part_missing_is_not_a_lack_and_its_extension_is_not_enabled() {
        let no_m4 = Offered { maintenance4: false, ..EVERY_PART };
        assert!(missing(vk::API_VERSION_1_2, &no_m4).is_empty());
        let exts = extensions(ApiRoute::Extensions12, &no_m4);
        assert!(!exts.contains(&ash::khr::maintenance4::NAME), "{exts:?}");
        assert!(exts.contains(&ash::khr::dynamic_rendering::NAME), "{exts:?}");
        assert!(extensions(ApiRoute::Core13, &EVERY_PART).is_empty());
    }

    #[test]
    fn below_vulkan_1_2_nothing_helps() {
        assert_eq!(missing(vk::API_VERSION_1_1, &EVERY_PART), ["Vulkan 1.2 or later"]);
        assert_eq!(ApiRoute::for_version(vk::API_VERSION_1_1), None);
        assert_eq!(ApiRoute::for_version(vk::make_api_version(0, 1, 3, 230)), Some(ApiRoute::Core13));
    }
}
