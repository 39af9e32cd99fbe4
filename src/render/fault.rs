//! Fault injection: the points of a frame where a test can make it fail, so the renderer's
//! recovery (recovery.rs) is exercised on real frames.

/// The points of a frame where a test can make it fail ([`crate::render::Renderer::inject_fault`]), in
/// the order the frame reaches them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaultPoint {
    /// Culling, sorting and light binning.
    Prepare,
    /// Reallocating shadow maps, targets or the skybox binding for a changed scene.
    Resources,
    /// Writing the frame's uniform and storage buffers.
    Upload,
    /// Inside the pass of this name (a top-level pass such as `"lighting"`), after its debug
    /// label and timestamp span have opened.
    Pass(&'static str),
    /// Just before `vkQueueSubmit2`, after the command buffer has ended.
    Submit,
}

/// The top-level passes a [`FaultPoint::Pass`] can name.
pub const FAULT_PASSES: [&str; 8] = ["shadow", "gbuffer", "ssao", "lighting", "post", "debug", "hud", "present"];

impl FaultPoint {
    /// `prepare`, `resources`, `upload`, `submit`, or `pass NAME` (one of [`FAULT_PASSES`]).
    pub fn parse(text: &str) -> Option<FaultPoint> {
        let words: Vec<&str> = text.split_whitespace().collect();
        Some(match words.as_slice() {
            ["prepare"] => FaultPoint::Prepare,
            ["resources"] => FaultPoint::Resources,
            ["upload"] => FaultPoint::Upload,
            ["submit"] => FaultPoint::Submit,
            ["pass", name] => FaultPoint::Pass(FAULT_PASSES.iter().copied().find(|p| p == name)?),
            _ => return None,
        })
    }
}

/// The error a fault injection produces.
pub fn injected(point: FaultPoint) -> crate::vk::VkError {
    crate::vk::VkError::InjectedFault(format!("{point:?}"))
}
