//! The glTF PBR extensions' parts of a material: clearcoat, sheen, specular, IOR, transmission,
//! volume, iridescence, anisotropy and dispersion, as factors and up to twelve maps. Plain data,
//! generic over what a map is (a glTF texture reference, an asset handle, a GPU texture id), so
//! the loader, the asset store and the renderer hold the same shape.

use glam::Vec3;

/// The layer maps, in material binding order after the six core maps (`BINDING_LAYER_FIRST` in
/// shared.glsl). Each reads the channels its extension names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LayerMap {
    /// KHR_materials_clearcoat `clearcoatTexture`: R scales the factor.
    Clearcoat,
    /// `clearcoatRoughnessTexture`: G scales the roughness.
    ClearcoatRoughness,
    /// `clearcoatNormalTexture`: tangent space, green up.
    ClearcoatNormal,
    /// KHR_materials_sheen `sheenColorTexture`: sRGB RGB.
    SheenColor,
    /// `sheenRoughnessTexture`: A scales the roughness.
    SheenRoughness,
    /// KHR_materials_specular `specularTexture`: A scales the factor.
    Specular,
    /// `specularColorTexture`: sRGB RGB.
    SpecularColor,
    /// KHR_materials_transmission `transmissionTexture`: R scales the factor.
    Transmission,
    /// KHR_materials_volume `thicknessTexture`: G scales the thickness.
    Thickness,
    /// KHR_materials_iridescence `iridescenceTexture`: R scales the factor.
    Iridescence,
    /// `iridescenceThicknessTexture`: G blends the minimum to the maximum thickness.
    IridescenceThickness,
    /// KHR_materials_anisotropy `anisotropyTexture`: RG direction, B strength.
    Anisotropy,
}

/// How many layer maps a material has room for.
pub const LAYER_MAPS: usize = 12;

impl LayerMap {
    pub const ALL: [LayerMap; LAYER_MAPS] = [
        LayerMap::Clearcoat,
        LayerMap::ClearcoatRoughness,
        LayerMap::ClearcoatNormal,
        LayerMap::SheenColor,
        LayerMap::SheenRoughness,
        LayerMap::Specular,
        LayerMap::SpecularColor,
        LayerMap::Transmission,
        LayerMap::Thickness,
        LayerMap::Iridescence,
        LayerMap::IridescenceThickness,
        LayerMap::Anisotropy,
    ];

    /// The extension and property a glTF file names it by.
    pub fn gltf_name(self) -> (&'static str, &'static str) {
        match self {
            LayerMap::Clearcoat => ("KHR_materials_clearcoat", "clearcoatTexture"),
            LayerMap::ClearcoatRoughness => ("KHR_materials_clearcoat", "clearcoatRoughnessTexture"),
            LayerMap::ClearcoatNormal => ("KHR_materials_clearcoat", "clearcoatNormalTexture"),
            LayerMap::SheenColor => ("KHR_materials_sheen", "sheenColorTexture"),
            LayerMap::SheenRoughness => ("KHR_materials_sheen", "sheenRoughnessTexture"),
            LayerMap::Specular => ("KHR_materials_specular", "specularTexture"),
            LayerMap::SpecularColor => ("KHR_materials_specular", "specularColorTexture"),
            LayerMap::Transmission => ("KHR_materials_transmission", "transmissionTexture"),
            LayerMap::Thickness => ("KHR_materials_volume", "thicknessTexture"),
            LayerMap::Iridescence => ("KHR_materials_iridescence", "iridescenceTexture"),
            LayerMap::IridescenceThickness => ("KHR_materials_iridescence", "iridescenceThicknessTexture"),
            LayerMap::Anisotropy => ("KHR_materials_anisotropy", "anisotropyTexture"),
        }
    }

    /// Colour maps are sRGB-encoded (the specs say which); the rest are linear data.
    pub fn is_color(self) -> bool {
        matches!(self, LayerMap::SheenColor | LayerMap::SpecularColor)
    }

    pub fn is_normal(self) -> bool {
        self == LayerMap::ClearcoatNormal
    }

    /// Its place in the material's map array and bit in `MaterialUniforms.layers.y`.
    pub fn index(self) -> usize {
        LayerMap::ALL.iter().position(|&m| m == self).unwrap_or(0)
    }
}

/// KHR_materials_clearcoat: a second, dielectric GGX lobe over the base.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clearcoat {
    pub factor: f32,
    pub roughness: f32,
    /// The clearcoat normal map's `scale`.
    pub normal_scale: f32,
}

/// KHR_materials_sheen: a Charlie-distributed retro-reflective lobe (cloth).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sheen {
    /// Linear RGB.
    pub color: Vec3,
    pub roughness: f32,
}

/// KHR_materials_specular: the dielectric reflection's strength and F0 colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Specular {
    pub factor: f32,
    /// Linear RGB; may exceed 1 (the spec clamps F0 to 1 after multiplying).
    pub color: Vec3,
}

/// KHR_materials_volume: the medium behind a transmissive surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Volume {
    /// In the mesh's own units (scaled by the node's scale); 0 is a thin wall.
    pub thickness: f32,
    /// The distance light travels to be tinted to `attenuation_color`; infinite: no absorption.
    pub attenuation_distance: f32,
    /// Linear RGB.
    pub attenuation_color: Vec3,
}

/// KHR_materials_iridescence: a thin film over the base, thickness in nanometres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Iridescence {
    pub factor: f32,
    pub ior: f32,
    pub thickness_min: f32,
    pub thickness_max: f32,
}

/// KHR_materials_anisotropy: a GGX lobe stretched along a direction in the tangent plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anisotropy {
    pub strength: f32,
    /// Radians, counter-clockwise from the tangent.
    pub rotation: f32,
}

/// The extensions' factors; `None` where a material does not use one.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LayerFactors {
    pub clearcoat: Option<Clearcoat>,
    pub sheen: Option<Sheen>,
    pub specular: Option<Specular>,
    /// KHR_materials_ior (1.5 without it).
    pub ior: Option<f32>,
    /// KHR_materials_transmission's factor.
    pub transmission: Option<f32>,
    pub volume: Option<Volume>,
    pub iridescence: Option<Iridescence>,
    pub anisotropy: Option<Anisotropy>,
    /// KHR_materials_dispersion (Abbe-number form, 20/V).
    pub dispersion: Option<f32>,
}

/// Bits of [`LayerFactors::bits`] (`SPEC_LAYERS` and `MaterialUniforms.layers.x` in the
/// shaders): each extension's code is compiled into a material's pipeline only when it has it.
pub mod bits {
    pub const CLEARCOAT: u32 = 1;
    pub const SHEEN: u32 = 2;
    pub const SPECULAR: u32 = 4;
    pub const IOR: u32 = 8;
    pub const TRANSMISSION: u32 = 16;
    pub const VOLUME: u32 = 32;
    pub const IRIDESCENCE: u32 = 64;
    pub const ANISOTROPY: u32 = 128;
    pub const DISPERSION: u32 = 256;
    pub const ALL: u32 = 511;
}

impl LayerFactors {
    /// One bit per extension the material uses ([`bits`]).
    pub fn bits(&self) -> u32 {
        [
            (self.clearcoat.is_some(), bits::CLEARCOAT),
            (self.sheen.is_some(), bits::SHEEN),
            (self.specular.is_some(), bits::SPECULAR),
            (self.ior.is_some(), bits::IOR),
            (self.transmission.is_some(), bits::TRANSMISSION),
            // Volume and dispersion act only through transmission (the specs say so).
            (self.volume.is_some() && self.transmission.is_some(), bits::VOLUME),
            (self.iridescence.is_some(), bits::IRIDESCENCE),
            (self.anisotropy.is_some(), bits::ANISOTROPY),
            (self.dispersion.is_some_and(|d| d > 0.0) && self.transmission.is_some(), bits::DISPERSION),
        ]
        .iter()
        .filter(|(on, _)| *on)
        .map(|(_, b)| b)
        .sum()
    }

    /// Whether the surface refracts what lies behind it: drawn after the opaque scene, which
    /// it samples, instead of into the G-buffer.
    pub fn transmits(&self) -> bool {
        self.transmission.is_some()
    }
}

/// A material's layers: factors and maps of type `M`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaterialLayers<M> {
    pub factors: LayerFactors,
    pub maps: [Option<M>; LAYER_MAPS],
}

impl<M> Default for MaterialLayers<M> {
    fn default() -> Self {
        MaterialLayers { factors: LayerFactors::default(), maps: [const { None }; LAYER_MAPS] }
    }
}

impl<M: Copy> MaterialLayers<M> {
    /// The same layers with every map turned into an `N` (or dropped) by `f`.
    pub fn map_maps<N>(&self, mut f: impl FnMut(M) -> Option<N>) -> MaterialLayers<N> {
        let mut maps = [const { None }; LAYER_MAPS];
        for (out, m) in maps.iter_mut().zip(self.maps) {
            *out = m.and_then(&mut f);
        }
        MaterialLayers { factors: self.factors, maps }
    }

    pub fn map(&self, which: LayerMap) -> Option<M> {
        self.maps[which.index()]
    }

    /// Bit `i` set for each map the material has (`MaterialUniforms.layers.y`).
    pub fn present_maps(&self) -> u32 {
        self.maps.iter().enumerate().filter(|(_, m)| m.is_some()).map(|(i, _)| 1u32 << i).sum()
    }

    /// Whether the material uses any extension at all (else it draws as before, G-buffer only).
    pub fn any(&self) -> bool {
        self.factors.bits() != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn volume_and_dispersion_count_only_with_transmission() {
        let mut f = LayerFactors {
            volume: Some(Volume { thickness: 1.0, attenuation_distance: 1.0, attenuation_color: Vec3::ONE }),
            dispersion: Some(1.0),
            ..Default::default()
        };
        assert_eq!(f.bits(), 0, "volume and dispersion alone change nothing");
        f.transmission = Some(1.0);
        assert_eq!(f.bits(), bits::TRANSMISSION | bits::VOLUME | bits::DISPERSION);
        f.dispersion = Some(0.0);
        assert_eq!(f.bits(), bits::TRANSMISSION | bits::VOLUME, "dispersion 0 is none");
    }

    #[test]
    fn map_indices_follow_the_binding_order_and_bits_name_present_maps() {
        for (i, m) in LayerMap::ALL.iter().enumerate() {
            assert_eq!(m.index(), i);
        }
        let mut layers = MaterialLayers::<u32>::default();
        layers.maps[LayerMap::SheenColor.index()] = Some(7);
        layers.maps[LayerMap::Anisotropy.index()] = Some(9);
        assert_eq!(layers.present_maps(), (1 << 3) | (1 << 11));
        let doubled = layers.map_maps(|m| Some(m * 2));
        assert_eq!(doubled.map(LayerMap::SheenColor), Some(14));
        assert_eq!(doubled.map(LayerMap::Clearcoat), None);
    }
}
