//! Constants the shaders and the Rust code share, written once, here. The GLSL compiler (build.rs
//! and hot reload, both through `compile.rs`) defines each as a macro (`#define NAME value`), so
//! a shader reads `SHADOW_NEAR` and Rust reads [`SHADOW_NEAR`], and the two cannot drift. Add a
//! constant to [`GLSL_MACROS`] to share it; shaders must not define these names themselves.

/// Near plane of point-light cube faces and spot-light maps, world units.
pub const SHADOW_NEAR: f32 = 0.05;
/// Widest tent (half-width, texels) a PCSS penumbra may ask for, and the blocker search's reach.
pub const SHADOW_MAX_KERNEL: f32 = 8.0;
/// Texels each point-light face is rendered past its 90 degrees on every side, so a filter
/// centred on a receiver near a face's edge still reads that face's texels: the widest tent
/// plus the gather's one texel.
pub const SHADOW_FACE_GUARD: f32 = SHADOW_MAX_KERNEL + 1.0;

/// The deform pass's data layout (src/render/passes/deform.rs, glsl/deform.comp), in 32-bit
/// words: per vertex of influences (four of joints, two u16 each, then eight weights), per
/// vertex per morph target (position, normal and tangent deltas), per joint in the frame's
/// data (the skin matrix, then the normal matrix as a mat4); and the workgroup size.
pub const DEFORM_INFLUENCE_WORDS: u32 = 12;
pub const DEFORM_TARGET_WORDS: u32 = 9;
pub const DEFORM_JOINT_WORDS: u32 = 32;
pub const DEFORM_GROUP: u32 = 64;
/// 32-bit words per vertex in the mesh pool (`assets::Vertex`: position, normal, uv, tangent,
/// uv1, colour), as the deform pass and the G-buffer's vertex stage index it.
pub const VERTEX_FLOATS: u32 = 18;

/// Light-tile side in pixels.
pub const LIGHT_TILE_SIZE: u32 = 16;

/// Light kinds (`GpuLight::direction_kind.w`).
pub const LIGHT_DIRECTIONAL: u32 = 0;
pub const LIGHT_POINT: u32 = 1;
pub const LIGHT_SPOT: u32 = 2;

/// Fog modes (`FrameUniforms::fog_color.w`).
pub const FOG_NONE: u32 = 0;
pub const FOG_LINEAR: u32 = 1;
pub const FOG_EXPONENTIAL: u32 = 2;
pub const FOG_EXPONENTIAL_SQUARED: u32 = 3;

/// Tonemap operators (`FrameUniforms::post.x`).
pub const TONEMAP_NONE: u32 = 0;
pub const TONEMAP_REINHARD: u32 = 1;
pub const TONEMAP_ACES: u32 = 2;
pub const TONEMAP_AGX: u32 = 3;
pub const TONEMAP_UNCHARTED2: u32 = 4;
pub const TONEMAP_KHRONOS_NEUTRAL: u32 = 5;
pub const TONEMAP_ACES_HILL: u32 = 6;
pub const TONEMAP_ACES_HILL_EXPOSURE_BOOST: u32 = 7;

/// What the camera's GPU culling found for an object (its visibility word, glsl/cull/*.comp):
/// outside the frustum (or not tested); drawn and visible (occlusion culling's phase 1 draws it
/// next frame); inside the frustum but hidden and not drawn; drawn in phase 1, then found hidden
/// (phase 2 tests it next frame).
pub const CULL_STATUS_CULLED: u32 = 0;
pub const CULL_STATUS_VISIBLE: u32 = 1;
pub const CULL_STATUS_OCCLUDED: u32 = 2;
pub const CULL_STATUS_HIDDEN_NOW: u32 = 3;

/// A `CullObject`'s `draw.w`: its camera bucket in the low bits (`CULL_NO_BUCKET`: none, the
/// object is blended and sorted on the CPU), and from bit `CULL_SHADOW_FACES_SHIFT` how it is
/// drawn into shadow maps (`SHADOW_FACES_*`).
pub const CULL_BUCKET_MASK: u32 = (1 << CULL_SHADOW_FACES_SHIFT) - 1;
pub const CULL_NO_BUCKET: u32 = CULL_BUCKET_MASK;
pub const CULL_SHADOW_FACES_SHIFT: u32 = 30;

/// How an object is drawn into shadow maps: not at all (`cast_shadows: false`), both faces (a
/// two-sided material), or only the triangles wound counter-clockwise or clockwise on screen (the
/// faces its material draws, after any mirroring transform). Each casting class has its own
/// bucket in every shadow view, drawn with its face culling.
pub const SHADOW_FACES_NONE: u32 = 0;
pub const SHADOW_FACES_BOTH: u32 = 1;
pub const SHADOW_FACES_CCW: u32 = 2;
pub const SHADOW_FACES_CW: u32 = 3;
/// Buckets per shadow view: one per casting class.
pub const SHADOW_FACE_CLASSES: u32 = 3;

/// A shared constant's value, as GLSL spells it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GlslValue {
    Float(f32),
    Uint(u32),
}

impl GlslValue {
    /// `0.05`, `8.0`, `16u`: a float literal always has its point, a uint its suffix.
    pub fn literal(self) -> String {
        match self {
            GlslValue::Float(v) => format!("{v:?}"),
            GlslValue::Uint(v) => format!("{v}u"),
        }
    }
}

/// Every constant the shaders see, by its GLSL name.
pub const GLSL_MACROS: &[(&str, GlslValue)] = &[
    ("SHADOW_NEAR", GlslValue::Float(SHADOW_NEAR)),
    ("SHADOW_MAX_KERNEL", GlslValue::Float(SHADOW_MAX_KERNEL)),
    ("SHADOW_FACE_GUARD", GlslValue::Float(SHADOW_FACE_GUARD)),
    ("LIGHT_TILE_SIZE", GlslValue::Uint(LIGHT_TILE_SIZE)),
    ("DEFORM_INFLUENCE_WORDS", GlslValue::Uint(DEFORM_INFLUENCE_WORDS)),
    ("DEFORM_TARGET_WORDS", GlslValue::Uint(DEFORM_TARGET_WORDS)),
    ("DEFORM_JOINT_WORDS", GlslValue::Uint(DEFORM_JOINT_WORDS)),
    ("DEFORM_GROUP", GlslValue::Uint(DEFORM_GROUP)),
    ("VERTEX_FLOATS", GlslValue::Uint(VERTEX_FLOATS)),
    ("LIGHT_DIRECTIONAL", GlslValue::Uint(LIGHT_DIRECTIONAL)),
    ("LIGHT_POINT", GlslValue::Uint(LIGHT_POINT)),
    ("LIGHT_SPOT", GlslValue::Uint(LIGHT_SPOT)),
    ("FOG_NONE", GlslValue::Uint(FOG_NONE)),
    ("FOG_LINEAR", GlslValue::Uint(FOG_LINEAR)),
    ("FOG_EXPONENTIAL", GlslValue::Uint(FOG_EXPONENTIAL)),
    ("FOG_EXPONENTIAL_SQUARED", GlslValue::Uint(FOG_EXPONENTIAL_SQUARED)),
    ("TONEMAP_NONE", GlslValue::Uint(TONEMAP_NONE)),
    ("TONEMAP_REINHARD", GlslValue::Uint(TONEMAP_REINHARD)),
    ("TONEMAP_ACES", GlslValue::Uint(TONEMAP_ACES)),
    ("TONEMAP_AGX", GlslValue::Uint(TONEMAP_AGX)),
    ("TONEMAP_UNCHARTED2", GlslValue::Uint(TONEMAP_UNCHARTED2)),
    ("TONEMAP_KHRONOS_NEUTRAL", GlslValue::Uint(TONEMAP_KHRONOS_NEUTRAL)),
    ("TONEMAP_ACES_HILL", GlslValue::Uint(TONEMAP_ACES_HILL)),
    ("TONEMAP_ACES_HILL_EXPOSURE_BOOST", GlslValue::Uint(TONEMAP_ACES_HILL_EXPOSURE_BOOST)),
    ("CULL_STATUS_CULLED", GlslValue::Uint(CULL_STATUS_CULLED)),
    ("CULL_STATUS_VISIBLE", GlslValue::Uint(CULL_STATUS_VISIBLE)),
    ("CULL_STATUS_OCCLUDED", GlslValue::Uint(CULL_STATUS_OCCLUDED)),
    ("CULL_STATUS_HIDDEN_NOW", GlslValue::Uint(CULL_STATUS_HIDDEN_NOW)),
    ("CULL_BUCKET_MASK", GlslValue::Uint(CULL_BUCKET_MASK)),
    ("CULL_NO_BUCKET", GlslValue::Uint(CULL_NO_BUCKET)),
    ("CULL_SHADOW_FACES_SHIFT", GlslValue::Uint(CULL_SHADOW_FACES_SHIFT)),
    ("SHADOW_FACES_NONE", GlslValue::Uint(SHADOW_FACES_NONE)),
    ("SHADOW_FACES_BOTH", GlslValue::Uint(SHADOW_FACES_BOTH)),
    ("SHADOW_FACES_CCW", GlslValue::Uint(SHADOW_FACES_CCW)),
    ("SHADOW_FACES_CW", GlslValue::Uint(SHADOW_FACES_CW)),
    ("SHADOW_FACE_CLASSES", GlslValue::Uint(SHADOW_FACE_CLASSES)),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_are_what_glsl_parses_as_the_right_type() {
        assert_eq!(GlslValue::Float(SHADOW_NEAR).literal(), "0.05");
        assert_eq!(GlslValue::Float(8.0).literal(), "8.0");
        assert_eq!(GlslValue::Uint(16).literal(), "16u");
    }

    #[test]
    fn every_name_is_shared_once() {
        let mut names: Vec<&str> = GLSL_MACROS.iter().map(|(n, _)| *n).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), GLSL_MACROS.len());
    }
}
