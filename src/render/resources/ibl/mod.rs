//! Image-based lighting: each HDR environment the scene names becomes, once, on the GPU
//! (`precompute.rs`), a mipmapped environment cube, a GGX-prefiltered specular cube, a
//! Charlie-prefiltered cube for the sheen lobe, an irradiance cube and (shared by all) the
//! split-sum DFG table; this module owns those images,
//! binds them to the lighting pass and the sky, and keeps the precompute's timings, which
//! `profile` reports as one-off work (they never fall into a warm-up frame).

mod precompute;

use crate::assets::environment::EnvironmentImage;
use crate::render::readback::{read_image_level, Pixels};
use crate::render::scene_input::CubeMapId;
pub use crate::render::scene_input::{EnvironmentId, SceneEnvironment};
use crate::scene::Background;
use crate::vk::barrier::ImageAccess;
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::upload::upload_image;
use crate::vk::{Device, Image, ImageDesc, Sampler, VkError, VkResult};
use ash::vk;
use std::sync::Arc;

/// Texel format of every IBL image (lavapipe has no RGB formats; storage needs no sRGB).
pub const IBL_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// Largest face of the environment cube (a 2048 x 1024 map gives 512).
pub const ENVIRONMENT_MAX_FACE: u32 = 512;
/// Face of the prefiltered cube's mip 0 (the mirror), and its mip count: mip m holds
/// perceptual roughness m / (PREFILTERED_MIPS - 1).
pub const PREFILTERED_FACE: u32 = 128;
pub const PREFILTERED_MIPS: u32 = 6;
/// GGX samples per prefiltered texel (PDF-based source mips keep this low without fireflies).
pub const PREFILTER_SAMPLES: u32 = 128;
pub const IRRADIANCE_FACE: u32 = 16;
/// Face of the environment mip the irradiance sums over (every texel of it).
pub const IRRADIANCE_SOURCE_FACE: u32 = 16;
/// The DFG table is DFG_SIZE^2 over (NoV, perceptual roughness), DFG_SAMPLES each.
pub const DFG_SIZE: u32 = 128;
pub const DFG_SAMPLES: u32 = 512;

/// What the precompute bakes into the cubes. Scenes bake the default (intensity 1, unturned)
/// and apply their own intensity and rotation live ([`SceneEnvironment`]), so the panel can
/// change them without a re-bake; a baked look is kept for the tests that compare the two.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IblDesc {
    /// Multiplies the map's radiance (lighting and background).
    pub intensity: f32,
    /// Degrees about +Y.
    pub rotation_degrees: f32,
}

impl Default for IblDesc {
    fn default() -> Self {
        IblDesc { intensity: 1.0, rotation_degrees: 0.0 }
    }
}

/// `FrameUniforms::environment` for `environment` (identity without one): x intensity, y cos
/// and z sin of the rotation, w the background's prefiltered mip (`blur`) or -1 (the bound
/// cube's own LOD). `max_lod` is the prefiltered cube's last mip.
pub fn look_uniform(environment: Option<&SceneEnvironment>, max_lod: f32) -> glam::Vec4 {
    let Some(e) = environment else { return glam::Vec4::new(1.0, 1.0, 0.0, -1.0) };
    let radians = e.rotation_degrees.to_radians();
    let mip = match e.background {
        Background::Blur => e.background_blur.clamp(0.0, 1.0) * max_lod,
        Background::Map | Background::Color => -1.0,
    };
    glam::Vec4::new(e.intensity, radians.cos(), radians.sin(), mip)
}

/// What the composite pass draws where nothing is: an uploaded skybox or an environment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SkyBinding {
    Cube(CubeMapId),
    /// The environment cube (`map`) or one prefiltered mip (`blur`).
    Environment(EnvironmentId, Background),
}

/// Which precomputed image to read back (tests).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IblImage {
    Environment { face: u32, mip: u32 },
    Prefiltered { face: u32, mip: u32 },
    Sheen { face: u32, mip: u32 },
    Irradiance { face: u32 },
    Dfg,
}

/// One environment's images.
pub struct EnvironmentMaps {
    pub environment: Image,
    pub prefiltered: Image,
    /// Prefiltered with the Charlie distribution, mip m at sheen roughness m / (mips - 1), as
    /// the glTF Sample Renderer filters its sheen environment.
    pub sheen: Image,
    pub irradiance: Image,
}

/// What shading samples of an environment (or of the placeholders).
#[derive(Clone, Copy, Debug)]
pub struct IblViews {
    /// (prefiltered, irradiance, DFG): the split-sum terms every lit pass reads.
    pub split_sum: [vk::ImageView; 3],
    /// The Charlie-prefiltered cube the sheen lobe reads (the forward pass's layered materials).
    pub sheen: vk::ImageView,
    pub sampler: vk::Sampler,
}

/// Every environment loaded, the shared DFG table, and the placeholders bound when a frame has
/// no environment.
/// One precompute's GPU spans (`ibl/...`) and CPU steps, as a frame reports its own.
#[derive(Clone, Debug, Default)]
pub struct OneOffReport {
    pub passes: Vec<crate::vk::query::SpanTiming>,
    pub cpu: Option<crate::render::cpu_timeline::CpuTimeline>,
}

pub struct IblState {
    maps: Vec<EnvironmentMaps>,
    dfg: Option<Image>,
    placeholder_cube: Image,
    placeholder_dfg: Image,
    /// Trilinear, clamped: what shading samples the cubes and the table with.
    sampler: Sampler,
    /// The environment the lighting set points at (`None`: placeholders).
    bound: Option<EnvironmentId>,
    /// One report per precompute, in order: GPU spans `ibl/...` and CPU steps.
    one_off: Vec<OneOffReport>,
    /// The precompute's kernels are made through it.
    cache: Arc<PipelineCache>,
    device: Arc<Device>,
}

impl IblState {
    pub fn new(device: &Arc<Device>, cache: &Arc<PipelineCache>) -> VkResult<IblState> {
        let one = vk::Extent2D { width: 1, height: 1 };
        let black = [0u8; 8];
        let mut cube = ImageDesc::new_2d("no environment", one, IBL_FORMAT, vk::ImageUsageFlags::SAMPLED);
        cube.layers = 6;
        cube.cube = true;
        let placeholder_cube = upload_image(device, &cube, &[vec![&black[..]; 6]])?;
        let lut = ImageDesc::new_2d("no dfg table", one, IBL_FORMAT, vk::ImageUsageFlags::SAMPLED);
        let placeholder_dfg = upload_image(device, &lut, &[vec![&black[..]]])?;
        Ok(IblState {
            maps: Vec::new(),
            dfg: None,
            placeholder_cube,
            placeholder_dfg,
            sampler: Sampler::trilinear_clamp(device, "ibl trilinear")?,
            bound: None,
            one_off: Vec::new(),
            cache: cache.clone(),
            device: device.clone(),
        })
    }

    /// Precomputes `image` on the GPU (waiting for it) and returns its id; the timings are in
    /// [`IblState::one_off_reports`].
    pub fn add(&mut self, image: &EnvironmentImage, desc: &IblDesc) -> VkResult<EnvironmentId> {
        let (maps, dfg, report) = precompute::run(&self.device, &self.cache, image, desc, self.dfg.is_none())?;
        if let Some(dfg) = dfg {
            self.dfg = Some(dfg);
        }
        self.maps.push(maps);
        self.one_off.push(report);
        Ok(EnvironmentId(self.maps.len() - 1))
    }

    /// The reports of every precompute so far (GPU spans `ibl`, `ibl/cube`, ...).
    pub fn one_off_reports(&self) -> &[OneOffReport] {
        &self.one_off
    }

    fn maps(&self, id: EnvironmentId) -> VkResult<&EnvironmentMaps> {
        self.maps.get(id.0).ok_or_else(|| VkError::Unknown { kind: "environment", id: id.0.to_string() })
    }

    /// The prefiltered cube's last mip for the frame's `frame.ambient.w` (0: no environment).
    pub fn max_lod(&self, environment: Option<&SceneEnvironment>) -> f32 {
        environment.and_then(|e| self.maps.get(e.id.0)).map_or(0.0, |m| (m.prefiltered.mip_levels - 1) as f32)
    }

    /// The placeholder views, for a frame with no environment.
    pub fn placeholder_views(&self) -> IblViews {
        let cube = self.placeholder_cube.view;
        IblViews { split_sum: [cube, cube, self.placeholder_dfg.view], sheen: cube, sampler: self.sampler.raw }
    }

    /// The views and sampler the lighting and forward passes must be pointed at for
    /// `environment`, when they are not already; `None` when nothing changes. It waits for the
    /// device when it changes (a scene change, not a per-frame cost), so the caller may rewrite
    /// the passes' sets at once.
    pub fn rebind(&mut self, environment: Option<&SceneEnvironment>) -> VkResult<Option<IblViews>> {
        let wanted = environment.map(|e| e.id);
        if wanted == self.bound {
            return Ok(None);
        }
        let views = match wanted {
            None => self.placeholder_views(),
            Some(id) => {
                let maps = self.maps(id)?;
                let dfg =
                    self.dfg.as_ref().ok_or_else(|| VkError::Internal("the DFG table was never computed".into()))?;
                IblViews {
                    split_sum: [maps.prefiltered.view, maps.irradiance.view, dfg.view],
                    sheen: maps.sheen.view,
                    sampler: self.sampler.raw,
                }
            }
        };
        self.device.wait_idle()?;
        self.bound = wanted;
        Ok(Some(views))
    }

    /// What the sky shows: the environment's background when there is one (`skybox` then
    /// unused), else the skybox.
    pub fn sky(environment: Option<&SceneEnvironment>, skybox: Option<CubeMapId>) -> Option<SkyBinding> {
        match environment {
            Some(e) if e.background == Background::Color => None,
            Some(e) => Some(SkyBinding::Environment(e.id, e.background)),
            None => skybox.map(SkyBinding::Cube),
        }
    }

    /// The cube view an environment background samples (`blur` reads its mip at lookup).
    pub fn background_view(&self, id: EnvironmentId, background: Background) -> VkResult<Option<vk::ImageView>> {
        let maps = self.maps(id)?;
        Ok(match background {
            Background::Map => Some(maps.environment.view),
            Background::Blur => Some(maps.prefiltered.view),
            Background::Color => None,
        })
    }

    /// Reads back one face and mip of a precomputed image (RGBA16F).
    pub fn read(&self, id: EnvironmentId, which: IblImage) -> VkResult<Pixels> {
        let maps = self.maps(id)?;
        let (image, layer, mip) = match which {
            IblImage::Environment { face, mip } => (&maps.environment, face, mip),
            IblImage::Prefiltered { face, mip } => (&maps.prefiltered, face, mip),
            IblImage::Sheen { face, mip } => (&maps.sheen, face, mip),
            IblImage::Irradiance { face } => (&maps.irradiance, face, 0),
            IblImage::Dfg => (self.dfg.as_ref().ok_or_else(|| VkError::Internal("no DFG table".into()))?, 0, 0),
        };
        let mut access = ImageAccess::FragmentSampled;
        read_image_level(&self.device, image, &mut access, layer, mip)
    }
}
