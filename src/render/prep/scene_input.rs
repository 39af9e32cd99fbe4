//! What a frame draws, as plain data: the scene module (or a test) fills it, the renderer reads
//! it. No handles but mesh ids from [`Renderer::add_mesh`](crate::render::Renderer::add_mesh).

use crate::assets::material_layers::MaterialLayers;
use crate::render::prep::debug_settings::DebugSettings;
use crate::scene::camera::{Camera, Projection};
use crate::scene::Background;
use crate::scene::{Fog, PostEffect, TonemapOperator};
use glam::{Mat4, Vec3};

/// A mesh the renderer has uploaded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MeshId(pub usize);

/// The camera: a right-handed view looking down its local -Z, and its projection (reverse-Z).
#[derive(Clone, Copy, Debug)]
pub struct CameraView {
    /// World from camera (the camera object's world matrix; its inverse is the view matrix).
    pub world: Mat4,
    pub projection: Projection,
}

impl CameraView {
    /// A perspective camera at `eye` looking at `target`, +Y up, near 0.1, far 500.
    pub fn look_at(eye: Vec3, target: Vec3, fov_y_degrees: f32) -> CameraView {
        CameraView {
            world: Mat4::look_at_rh(eye, target, Vec3::Y).inverse(),
            projection: Projection::Perspective { fov_y: fov_y_degrees.to_radians(), near: 0.1, far: 500.0 },
        }
    }

    pub fn view(&self) -> Mat4 {
        self.world.inverse()
    }

    /// Reverse-Z for Vulkan's 0..1 depth: depth 1 at `near`, 0 at `far`. The negative-height
    /// viewport makes NDC +Y up, so there is no Y flip here.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        Camera { projection: self.projection }.projection_matrix(aspect)
    }

    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }

    pub fn position(&self) -> Vec3 {
        self.world.w_axis.truncate()
    }
}

/// A material the renderer has made a descriptor set for ([`Renderer::add_material`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MaterialId(pub usize);

/// A texture the renderer has uploaded ([`Renderer::add_texture`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TextureId(pub usize);

/// Which faces a material draws (`None`: two-sided, back faces lit with the normal flipped).
pub use crate::assets::material::Cull;

/// How a material is shaded: PBR, or unlit (albedo and emissive are the final colour).
pub use crate::assets::material::Shader;

/// Texture maps of a material; a missing map reads as neutral (white, flat normal, black
/// emissive), so factors alone describe a plain material.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MaterialMaps {
    /// sRGB colour (alpha in a).
    pub albedo: Option<TextureId>,
    /// Linear, tangent space, green up.
    pub normal: Option<TextureId>,
    /// Linear, red channel.
    pub roughness: Option<TextureId>,
    /// Linear, red channel.
    pub metallic: Option<TextureId>,
    /// Linear, red channel.
    pub ao: Option<TextureId>,
    /// sRGB colour.
    pub emissive: Option<TextureId>,
}

/// A physically based material: factors multiply their maps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Linear RGB, alpha in w.
    pub albedo: glam::Vec4,
    pub emissive: Vec3,
    pub roughness: f32,
    pub metallic: f32,
    pub normal_scale: f32,
    /// Fragments with alpha below this are discarded; `None` is opaque.
    pub alpha_cutoff: Option<f32>,
    pub uv_scale: glam::Vec2,
    pub uv_offset: glam::Vec2,
    /// Radians, counter-clockwise, applied after the scale and before the offset.
    pub uv_rotation: f32,
    /// Bit `i` set: the map at material binding `i + 1` (albedo, normal, roughness, metallic,
    /// AO, emissive) reads the second UV set.
    pub uv1_maps: u32,
    /// Roughness in G and metallic in B of their maps (glTF), instead of both in R.
    pub packed_metallic_roughness: bool,
    /// Scales the AO map's darkening: 0 ignores it, 1 uses it as is.
    pub occlusion_strength: f32,
    /// The vertex colour multiplies the albedo (glTF COLOR_0; white where a mesh has none).
    pub vertex_colors: bool,
    /// Drawn blended over what is behind it (glTF BLEND) by the forward pass, not the G-buffer.
    pub blend: bool,
    pub maps: MaterialMaps,
    pub cull: Cull,
    pub wireframe: bool,
    pub shader: Shader,
    /// The scene's `settings.max_anisotropy` for its albedo, normal and emissive maps (1: off;
    /// the device may allow less).
    pub max_anisotropy: u32,
    /// glTF's PBR extensions; a material with any is shaded again by the layered forward pass
    /// (`render/passes/forward.rs`), or only there when it transmits.
    pub layers: MaterialLayers<TextureId>,
    /// Bit `i`: layer map `i` reads the second UV set.
    pub layer_uv1_maps: u32,
}

impl Material {
    /// A material of plain factors and no maps.
    pub fn plain(albedo: Vec3, roughness: f32, metallic: f32) -> Material {
        Material {
            albedo: albedo.extend(1.0),
            emissive: Vec3::ZERO,
            roughness,
            metallic,
            normal_scale: 1.0,
            alpha_cutoff: None,
            uv_scale: glam::Vec2::ONE,
            uv_offset: glam::Vec2::ZERO,
            uv_rotation: 0.0,
            uv1_maps: 0,
            packed_metallic_roughness: false,
            occlusion_strength: 1.0,
            vertex_colors: false,
            blend: false,
            maps: MaterialMaps::default(),
            cull: Cull::Back,
            wireframe: false,
            shader: Shader::Pbr,
            max_anisotropy: 16,
            layers: MaterialLayers::default(),
            layer_uv1_maps: 0,
        }
    }
}

/// One mesh instance (or one submesh of it).
#[derive(Clone, Copy, Debug)]
pub struct DrawObject {
    pub mesh: MeshId,
    pub world: Mat4,
    pub material: MaterialId,
    /// `(first_index, index_count)` of a submesh; `None` draws the whole mesh.
    pub index_range: Option<(u32, u32)>,
    /// Drawn into shadow maps (the scene's `cast_shadows`), with the faces its material draws.
    pub cast_shadows: bool,
}

/// The scene's own light kinds and description (one type for both layers).
pub use crate::scene::light::{Light as LightSource, LightKind};

/// A scene light placed in the world: the scene's description of it (kind, colour, shadows:
/// [`LightSource`], reached through `Deref`, so `light.color` reads it) and where it is and
/// shines (its local -Z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    pub source: LightSource,
    pub position: Vec3,
    pub direction: Vec3,
}

impl std::ops::Deref for Light {
    type Target = LightSource;
    fn deref(&self) -> &LightSource {
        &self.source
    }
}

impl std::ops::DerefMut for Light {
    fn deref_mut(&mut self) -> &mut LightSource {
        &mut self.source
    }
}

pub use crate::scene::light::{SoftShadows, DEFAULT_SHADOW_BIAS, DEFAULT_SHADOW_NORMAL_BIAS};

impl Light {
    /// An unshadowed light of `kind` with the default biases.
    pub fn new(kind: LightKind, position: Vec3, direction: Vec3, color: Vec3, intensity: f32) -> Light {
        let source = LightSource {
            kind,
            color,
            intensity,
            shadows: false,
            shadow_bias: DEFAULT_SHADOW_BIAS,
            shadow_normal_bias: DEFAULT_SHADOW_NORMAL_BIAS,
            soft: None,
        };
        Light { source, position, direction }
    }

    pub fn directional(direction: Vec3, color: Vec3, intensity: f32) -> Light {
        Light::new(LightKind::Directional, Vec3::ZERO, direction.normalize(), color, intensity)
    }

    pub fn point(position: Vec3, range: f32, color: Vec3, intensity: f32) -> Light {
        Light::new(LightKind::Point { range }, position, -Vec3::Z, color, intensity)
    }
}

/// Screen-space ambient occlusion parameters (`settings.ssao`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SsaoSettings {
    /// Hemisphere samples per pixel (1..=64).
    pub samples: u32,
    /// World-space radius of the hemisphere.
    pub radius: f32,
    /// Sample at half resolution (then blurred and read at full resolution).
    pub half_res: bool,
}

impl Default for SsaoSettings {
    fn default() -> Self {
        SsaoSettings { samples: 16, radius: 0.5, half_res: false }
    }
}

/// A cube map the renderer has uploaded ([`Renderer::add_cube_map`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CubeMapId(pub usize);

#[derive(Clone, Debug)]
pub struct RenderScene {
    pub camera: CameraView,
    pub objects: Vec<DrawObject>,
    pub lights: Vec<Light>,
    /// Ambient light, linear RGB x intensity.
    pub ambient: Vec3,
    /// What shows where nothing is drawn when there is no skybox: the zenith colour of a
    /// vertical gradient, linear RGB.
    pub sky_color: Vec3,
    /// A six-face sky, drawn where nothing else is (unused while `environment` is set).
    pub skybox: Option<CubeMapId>,
    /// The HDR environment that lights the frame (image-based lighting; `ambient` unused then).
    pub environment: Option<SceneEnvironment>,
    pub fog: Option<Fog>,
    pub exposure: f32,
    pub tonemap: TonemapOperator,
    /// The LDR post chain, in order.
    pub post: Vec<PostEffect>,
    /// Temporal anti-aliasing (and upscaling): jittered frames resolved against a history
    /// after tonemapping, before the LDR post chain. See [`RenderScene::set_anti_aliasing`].
    pub taa: bool,
    /// `None`: SSAO off (ambient is not occluded).
    pub ssao: Option<SsaoSettings>,
    pub shadows: ShadowSettings,
    /// The debug view: full-screen views of intermediates and line overlays (off by default).
    pub debug: DebugSettings,
    /// Alpha 0 where nothing is drawn (and no sky), as the Render-Fidelity goldens are; else
    /// the output is opaque everywhere.
    pub transparent_background: bool,
    /// Look the sky up as the glTF Sample Viewer draws it (Render-Fidelity scenarios): its
    /// cube of half-size 1 around the camera is projected with 0.1 added to clip w, which is
    /// the cube seen from 0.1 behind the camera, so the background is wider than the view.
    pub sample_viewer_sky: bool,
    /// Which `objects` changed since an earlier frame, so the renderer writes only those
    /// (`None`: unknown; the renderer then compares every object with what it holds).
    pub object_changes: Option<ObjectChanges>,
    /// The meshes the deform pass morphs and skins this frame.
    pub deforms: Vec<DeformJob>,
}

/// One deformed mesh object's frame (`render::deform`): its copy `target` of rest mesh
/// `source`, rewritten from it with these morph weights and joint matrices (in the mesh node's
/// space; empty when not skinned).
#[derive(Clone, Debug)]
pub struct DeformJob {
    pub source: MeshId,
    pub target: MeshId,
    pub data: std::sync::Arc<crate::assets::gltf::MeshDeform>,
    pub weights: Vec<f32>,
    pub joints: Vec<Mat4>,
}

/// What changed in a frame's objects, as the scene knows it ([`crate::render::SceneGpu::frame`]): the
/// objects are those of `list` at `revision`; from `base` (an earlier revision of the same
/// list) only the objects in `moved` changed. The list never changes its length, meshes or
/// materials under one `list` id; anything else that edits `objects` must clear
/// [`RenderScene::object_changes`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ObjectChanges {
    pub list: u64,
    pub revision: u64,
    /// `None`: no earlier revision (the first frame of this list).
    pub base: Option<u64>,
    /// Indices into `objects`, each once.
    pub moved: Vec<u32>,
}

/// Shadow-map parameters (`settings` in the scene file).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowSettings {
    /// Texels per side of every shadow map (cube faces too).
    pub map_size: u32,
    /// Cascades per directional light, 1..=4.
    pub cascades: u32,
    /// PCF tent half-width minus one, in texels: 0 one bilinear footprint, 2 (the default) 6x6
    /// texels; lights with `soft` size their own.
    pub filter: u32,
    /// Camera distance the cascades cover.
    pub distance: f32,
}

impl Default for ShadowSettings {
    fn default() -> Self {
        ShadowSettings { map_size: 2048, cascades: 4, filter: 2, distance: 100.0 }
    }
}

impl Default for CameraView {
    /// At the origin looking down -Z, 60 degrees vertical field of view.
    fn default() -> Self {
        CameraView {
            world: Mat4::IDENTITY,
            projection: Projection::Perspective { fov_y: 60f32.to_radians(), near: 0.1, far: 500.0 },
        }
    }
}

impl RenderScene {
    /// Anti-aliases the frame with `aa`: TAA on or off, and FXAA taken out of the post list or
    /// kept in it (appended when the list has none).
    pub fn set_anti_aliasing(&mut self, aa: crate::scene::AntiAliasing) {
        use crate::scene::AntiAliasing;
        self.taa = aa == AntiAliasing::Taa;
        if aa == AntiAliasing::Fxaa {
            if !self.post.contains(&PostEffect::Fxaa) {
                self.post.push(PostEffect::Fxaa);
            }
        } else {
            self.post.retain(|e| *e != PostEffect::Fxaa);
        }
    }

    /// How the frame is anti-aliased now.
    pub fn anti_aliasing(&self) -> crate::scene::AntiAliasing {
        use crate::scene::AntiAliasing;
        match (self.taa, self.post.contains(&PostEffect::Fxaa)) {
            (true, _) => AntiAliasing::Taa,
            (false, true) => AntiAliasing::Fxaa,
            (false, false) => AntiAliasing::None,
        }
    }
}

impl Default for RenderScene {
    /// Nothing to draw, no light, ACES at exposure 1, no fog, no post effects, SSAO off.
    fn default() -> Self {
        RenderScene {
            camera: CameraView::default(),
            objects: Vec::new(),
            lights: Vec::new(),
            ambient: Vec3::ZERO,
            sky_color: Vec3::ZERO,
            skybox: None,
            environment: None,
            fog: None,
            exposure: 1.0,
            tonemap: TonemapOperator::Aces,
            post: Vec::new(),
            taa: false,
            ssao: None,
            shadows: ShadowSettings::default(),
            debug: DebugSettings::default(),
            transparent_background: false,
            sample_viewer_sky: false,
            object_changes: None,
            deforms: Vec::new(),
        }
    }
}

/// An environment the renderer has precomputed ([`crate::render::Renderer::add_environment`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct EnvironmentId(pub usize);

/// The environment a frame is lit by, what its background shows, and the look applied at
/// lookup (on top of whatever the bake holds), all live: changing them costs nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneEnvironment {
    pub id: EnvironmentId,
    pub background: Background,
    /// Multiplies the radiance of lighting and background.
    pub intensity: f32,
    /// Degrees the map is turned about +Y (counter-clockwise seen from above).
    pub rotation_degrees: f32,
    /// Perceptual roughness (0..1) of the prefiltered cube `background: blur` shows.
    pub background_blur: f32,
}

impl SceneEnvironment {
    /// `id` with `background`, as baked: intensity 1, unturned, blur 0.5.
    pub fn new(id: EnvironmentId, background: Background) -> SceneEnvironment {
        SceneEnvironment { id, background, intensity: 1.0, rotation_degrees: 0.0, background_blur: 0.5 }
    }
}
