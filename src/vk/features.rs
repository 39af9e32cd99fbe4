//! The features a device is created with: the optional ones piazza turns on where offered (each
//! with a fallback), and the structs `vkCreateDevice` chains for the route (core 1.3's, or on 1.2
//! each extension's).

use super::support::{self, ApiRoute, Offered};
use ash::vk;
use std::ffi::CStr;

/// Optional features piazza turns on where the device has them; each `false` has a fallback.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Features {
    /// Wireframe through polygon mode LINE; without it the debug view draws line lists.
    pub fill_mode_non_solid: bool,
    /// Shadow casters behind a cascade's near plane still cast; without it cascades are padded.
    pub depth_clamp: bool,
    /// Point-light shadows in one cube-map array; without it fewer point lights cast shadows.
    pub image_cube_array: bool,
    /// Anisotropic texture filtering; without it trilinear.
    pub sampler_anisotropy: bool,
    /// Debug lines wider than one pixel; without it one pixel.
    pub wide_lines: bool,
    /// GPU-driven draws: multiDrawIndirect, drawIndirectFirstInstance and drawIndirectCount
    /// together; without them culling runs on the CPU.
    pub indirect_draws: bool,
    /// Pipeline-statistics queries (`profile --stats`); without them it says so and is refused.
    pub pipeline_statistics: bool,
}

impl Features {
    /// The optional features `have` (core) and `have12` offer.
    pub fn offered(have: &vk::PhysicalDeviceFeatures, have12: &vk::PhysicalDeviceVulkan12Features) -> Features {
        Features {
            fill_mode_non_solid: have.fill_mode_non_solid == vk::TRUE,
            depth_clamp: have.depth_clamp == vk::TRUE,
            image_cube_array: have.image_cube_array == vk::TRUE,
            sampler_anisotropy: have.sampler_anisotropy == vk::TRUE,
            wide_lines: have.wide_lines == vk::TRUE,
            indirect_draws: have.multi_draw_indirect == vk::TRUE
                && have.draw_indirect_first_instance == vk::TRUE
                && have12.draw_indirect_count == vk::TRUE,
            pipeline_statistics: have.pipeline_statistics_query == vk::TRUE,
        }
    }

    /// One line per feature that is off: what piazza does instead (logged once, at device
    /// creation; the frame is the same where the line says so).
    pub fn fallbacks(&self) -> Vec<&'static str> {
        [
            (self.fill_mode_non_solid, "no fillModeNonSolid: wireframe drawn as line lists"),
            (self.depth_clamp, "no depthClamp: shadow cascades padded toward the light instead"),
            (self.image_cube_array, "no imageCubeArray: the renderer refuses the device (point-light shadows need it)"),
            (self.sampler_anisotropy, "no samplerAnisotropy: material maps filtered trilinearly"),
            (self.wide_lines, "no wideLines: debug lines 1 pixel wide"),
            (
                self.indirect_draws,
                "no multiDrawIndirect/drawIndirectFirstInstance/drawIndirectCount: culling on the CPU (same frame)",
            ),
            (self.pipeline_statistics, "no pipelineStatisticsQuery: `profile --stats` unavailable"),
        ]
        .into_iter()
        .filter(|(on, _)| !on)
        .map(|(_, fallback)| fallback)
        .collect()
    }
}

/// The feature structs of one `vkCreateDevice`, and the extensions the route needs. Built whole,
/// then chained once (`chain`), so every pointer the create-info holds is into this value.
pub struct EnabledFeatures {
    core: vk::PhysicalDeviceFeatures,
    v12: vk::PhysicalDeviceVulkan12Features<'static>,
    v13: vk::PhysicalDeviceVulkan13Features<'static>,
    rendering: vk::PhysicalDeviceDynamicRenderingFeaturesKHR<'static>,
    sync2: vk::PhysicalDeviceSynchronization2FeaturesKHR<'static>,
    demote: vk::PhysicalDeviceShaderDemoteToHelperInvocationFeaturesEXT<'static>,
    dynamic_state: vk::PhysicalDeviceExtendedDynamicStateFeaturesEXT<'static>,
    maintenance4: vk::PhysicalDeviceMaintenance4FeaturesKHR<'static>,
    route: ApiRoute,
    /// The route's extensions (none on 1.3).
    pub extensions: Vec<&'static CStr>,
}

impl EnabledFeatures {
    /// Every required part (the caller checked `offered` has them), the optional ones offered.
    pub fn new(route: ApiRoute, offered: &Offered, features: &Features) -> EnabledFeatures {
        let core = vk::PhysicalDeviceFeatures::default()
            .fill_mode_non_solid(features.fill_mode_non_solid)
            .depth_clamp(features.depth_clamp)
            .image_cube_array(features.image_cube_array)
            .sampler_anisotropy(features.sampler_anisotropy)
            .wide_lines(features.wide_lines)
            .multi_draw_indirect(features.indirect_draws)
            .draw_indirect_first_instance(features.indirect_draws)
            .pipeline_statistics_query(features.pipeline_statistics);
        let v12 = vk::PhysicalDeviceVulkan12Features::default()
            .draw_indirect_count(features.indirect_draws)
            .separate_depth_stencil_layouts(true);
        // Relaxed interface matching: full-screen passes share one vertex shader whose uv output
        // not every fragment shader reads.
        let maintenance4 = offered.maintenance4;
        EnabledFeatures {
            core,
            v12,
            v13: vk::PhysicalDeviceVulkan13Features::default()
                .dynamic_rendering(true)
                .synchronization2(true)
                .shader_demote_to_helper_invocation(true)
                .maintenance4(maintenance4),
            rendering: vk::PhysicalDeviceDynamicRenderingFeaturesKHR::default().dynamic_rendering(true),
            sync2: vk::PhysicalDeviceSynchronization2FeaturesKHR::default().synchronization2(true),
            demote: vk::PhysicalDeviceShaderDemoteToHelperInvocationFeaturesEXT::default()
                .shader_demote_to_helper_invocation(true),
            dynamic_state: vk::PhysicalDeviceExtendedDynamicStateFeaturesEXT::default().extended_dynamic_state(true),
            maintenance4: vk::PhysicalDeviceMaintenance4FeaturesKHR::default().maintenance4(maintenance4),
            route,
            extensions: support::extensions(route, offered),
        }
    }

    /// `create` with the route's feature structs chained (1.3: the core struct; 1.2: one per
    /// extension). The extension names are the caller's to add, with its own.
    pub fn chain<'a>(&'a mut self, create: vk::DeviceCreateInfo<'a>) -> vk::DeviceCreateInfo<'a> {
        let create = create.enabled_features(&self.core).push_next(&mut self.v12);
        match self.route {
            ApiRoute::Core13 => create.push_next(&mut self.v13),
            ApiRoute::Extensions12 => {
                let create = create
                    .push_next(&mut self.rendering)
                    .push_next(&mut self.sync2)
                    .push_next(&mut self.demote)
                    .push_next(&mut self.dynamic_state);
                if self.extensions.contains(&ash::khr::maintenance4::NAME) {
                    create.push_next(&mut self.maintenance4)
                } else {
                    create
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_missing_optional_feature_says_what_replaces_it() {
        let all = Features {
            fill_mode_non_solid: true,
            depth_clamp: true,
            image_cube_array: true,
            sampler_anisotropy: true,
            wide_lines: true,
            indirect_draws: true,
            pipeline_statistics: true,
        };
        assert!(all.fallbacks().is_empty());
        let no_indirect = Features { indirect_draws: false, ..all };
        assert_eq!(no_indirect.fallbacks().len(), 1);
        assert!(no_indirect.fallbacks()[0].contains("culling on the CPU"), "{:?}", no_indirect.fallbacks());
        assert_eq!(Features::default().fallbacks().len(), 7);
    }
}
