//! The errors of the Vulkan layer: every one names the call or object it is about.

use ash::vk;

#[derive(Debug, thiserror::Error)]
pub enum VkError {
    #[error(
        "could not load the Vulkan loader (libvulkan.so.1): {0}\n\
         install it: Debian/Ubuntu `apt-get install libvulkan1 mesa-vulkan-drivers` \
         (or run scripts/setup.sh)"
    )]
    Loader(#[from] ash::LoadingError),
    #[error(
        "the Khronos validation layer (VK_LAYER_KHRONOS_validation) is not installed\n\
         install it: Debian/Ubuntu `apt-get install vulkan-validationlayers` (or run scripts/setup.sh)"
    )]
    ValidationLayerMissing,
    #[error(
        "no usable Vulkan device was found (piazza needs Vulkan 1.3, or 1.2 with \
         VK_KHR_dynamic_rendering, VK_KHR_synchronization2, VK_EXT_shader_demote_to_helper_invocation \
         and VK_EXT_extended_dynamic_state, and a graphics queue){0}\n\
         on a machine without a GPU install Mesa's CPU driver: Debian/Ubuntu \
         `apt-get install mesa-vulkan-drivers` (or run scripts/setup.sh)"
    )]
    NoDevice(String),
    #[error("no Vulkan device matches --gpu {wanted:?}; devices: {available}")]
    NoSuchDevice { wanted: String, available: String },
    #[error("{call} failed: {result}")]
    Call { call: &'static str, result: vk::Result },
    #[error(
        "the GPU was lost during {call} (VK_ERROR_DEVICE_LOST: a driver crash, a GPU reset, or a \
         hang such as a shader that never finishes); nothing more can be drawn with this device.\n\
         run again with --validation to look for the cause; after a shader edit, look for a loop \
         that does not end"
    )]
    DeviceLost { call: &'static str },
    #[error("allocating memory for {name}: {source}")]
    Alloc { name: String, source: gpu_allocator::AllocationError },
    /// A failure a test asked for (fault injection), at the named point of a frame.
    #[error("injected fault at {0}")]
    InjectedFault(String),
    /// The device or window lacks something piazza needs (a feature, a format, a usage).
    #[error("{device} {lacks}")]
    Unsupported { device: String, lacks: String },
    /// Data handed to the renderer is not what it says it is (sizes, counts), named by `what`.
    #[error("{what}: {problem}")]
    InvalidData { what: String, problem: String },
    /// An id or name that was never added (`kind` says of what).
    #[error("no {kind} {id}")]
    Unknown { kind: &'static str, id: String },
    /// More of something than a fixed capacity holds.
    #[error("{what}: more than {limit}")]
    Limit { what: String, limit: &'static str },
    /// A write past the end of a mapped buffer.
    #[error("{buffer}: write of {len} bytes at {offset} is out of bounds (the buffer holds {size})")]
    OutOfBounds { buffer: String, offset: usize, len: usize, size: u64 },
    /// A CPU write to a buffer whose memory the CPU cannot see.
    #[error("{buffer}: memory is not host-visible (upload through staging)")]
    NotHostVisible { buffer: String },
    /// An image that cannot be read back as asked.
    #[error("{image}: {problem}")]
    Readback { image: String, problem: ReadbackProblem },
    /// A broken invariant: a bug in piazza, not something the caller did.
    #[error("internal error: {0} (a bug in piazza)")]
    Internal(String),
}

/// Why an image cannot be read back.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ReadbackProblem {
    #[error("cannot read back format {0:?}")]
    Format(vk::Format),
    #[error("nothing has been rendered into it yet")]
    NothingRendered,
    #[error("no layer {layer} (it has {layers})")]
    NoLayer { layer: u32, layers: u32 },
    #[error("no mip {mip} (it has {mips})")]
    NoMip { mip: u32, mips: u32 },
}

pub type VkResult<T> = Result<T, VkError>;

/// Attaches the name of the failing call to a raw `vk::Result`.
pub trait Context<T> {
    fn call(self, call: &'static str) -> VkResult<T>;
}

impl<T> Context<T> for Result<T, vk::Result> {
    fn call(self, call: &'static str) -> VkResult<T> {
        self.map_err(|result| match result {
            vk::Result::ERROR_DEVICE_LOST => VkError::DeviceLost { call },
            result => VkError::Call { call, result },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn device_loss_says_what_happened_and_what_to_do() {
        let lost: VkResult<()> = Err(vk::Result::ERROR_DEVICE_LOST).call("vkQueueSubmit2");
        let message = lost.unwrap_err().to_string();
        assert!(message.starts_with("the GPU was lost during vkQueueSubmit2 (VK_ERROR_DEVICE_LOST"), "{message}");
        assert!(message.contains("--validation"), "{message}");
        let other: VkResult<()> = Err(vk::Result::ERROR_OUT_OF_DEVICE_MEMORY).call("vkAllocateMemory");
        assert!(matches!(other, Err(VkError::Call { call: "vkAllocateMemory", .. })), "{other:?}");
    }
}
