//! Who filters material maps anisotropically: the device's sampler, or the fragment shader with
//! trilinear probes along the footprint's major axis (`common/material_sample.glsl`).
//!
//! On llvmpipe an anisotropic sampler costs about ten trilinear samples wherever it is used,
//! whatever the footprint (the demo's G-buffer pass: 212-236 ms at 640x360 with any maximum from
//! 2 to 16, 23 ms with none; docs/performance.md). The shader's filter takes as many probes as the
//! footprint's elongation asks for, up to the maximum, so a surface seen face-on pays one
//! trilinear sample and a grazing one up to sixteen. On a GPU the sampler's filter is nearly free
//! and is kept.

use crate::vk::Device;
use ash::vk;
use std::str::FromStr;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AnisotropicFilter {
    /// The shader on a CPU device (lavapipe), the sampler elsewhere.
    #[default]
    Auto,
    /// `anisotropyEnable` on the samplers of albedo, normal and emissive maps.
    Sampler,
    /// Trilinear samplers, and probes in the fragment shader.
    Shader,
}

impl AnisotropicFilter {
    /// `Sampler` or `Shader`: what `Auto` means on `device`.
    pub fn resolve(self, device: &Device) -> AnisotropicFilter {
        match self {
            AnisotropicFilter::Auto if device.info.kind == vk::PhysicalDeviceType::CPU => AnisotropicFilter::Shader,
            AnisotropicFilter::Auto => AnisotropicFilter::Sampler,
            chosen => chosen,
        }
    }

    /// The material shaders' specialisation constant (`SPEC_SHADER_ANISOTROPY`): 1 when they
    /// filter, 0 when the samplers do. Call on a resolved filter.
    pub fn shader_constant(self) -> u32 {
        (self == AnisotropicFilter::Shader) as u32
    }

    pub fn name(self) -> &'static str {
        match self {
            AnisotropicFilter::Auto => "auto",
            AnisotropicFilter::Sampler => "sampler",
            AnisotropicFilter::Shader => "shader",
        }
    }
}

impl FromStr for AnisotropicFilter {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "auto" => Ok(AnisotropicFilter::Auto),
            "sampler" => Ok(AnisotropicFilter::Sampler),
            "shader" => Ok(AnisotropicFilter::Shader),
            other => Err(format!("unknown anisotropic filter {other:?} (auto, sampler or shader)")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back() {
        for f in [AnisotropicFilter::Auto, AnisotropicFilter::Sampler, AnisotropicFilter::Shader] {
            assert_eq!(f.name().parse::<AnisotropicFilter>(), Ok(f));
        }
        assert!("trilinear".parse::<AnisotropicFilter>().unwrap_err().contains("auto, sampler or shader"));
    }
}
