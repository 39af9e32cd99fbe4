//! GPU culling's public types: the culling mode, a camera bucket, the read-back counters.

/// How draws are culled: on the GPU (indirect draws), on the CPU (sorted draw list), or not.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CullingMode {
    #[default]
    Gpu,
    Cpu,
    None,
}

impl std::str::FromStr for CullingMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "gpu" => Ok(CullingMode::Gpu),
            "cpu" => Ok(CullingMode::Cpu),
            "none" => Ok(CullingMode::None),
            _ => Err(format!("{s:?} is not a culling mode (gpu, cpu or none)")),
        }
    }
}

impl CullingMode {
    pub fn name(self) -> &'static str {
        match self {
            CullingMode::Gpu => "gpu",
            CullingMode::Cpu => "cpu",
            CullingMode::None => "none",
        }
    }
}

pub use crate::render::cull_buckets::CameraBucket;

/// What the cull pass found in a finished frame (read back after its fence).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct CullCounters {
    /// Objects tested against the camera (those in a camera bucket).
    pub tested: u32,
    pub frustum_culled: u32,
    /// Inside the frustum but hidden behind this frame's depth (two-phase occlusion culling).
    pub occlusion_culled: u32,
    pub drawn: u32,
    pub triangles: u64,
    /// Caster draws over every shadow view.
    pub shadow_draws: u32,
}

impl CullCounters {
    /// One line for the profile table and the HUD.
    pub fn summary(&self) -> String {
        format!(
            "gpu cull: {} tested, {} frustum-culled, {} occlusion-culled, {} drawn; {} shadow draws",
            self.tested, self.frustum_culled, self.occlusion_culled, self.drawn, self.shadow_draws
        )
    }
}
