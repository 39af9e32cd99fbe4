//! Passes made on first use: the frame asks for one by its type where it declares it
//! (`registry.with::<SsaoPass>(|ssao| ssao.add(...))`), and a pass it has not made yet is made before the frame is
//! declared again. A pass here is one file: its struct, how it is made ([`MakePass`]), what
//! it keeps that the renderer reaches ([`FramePass`]: pipelines for hot reload, sets to point
//! at new targets, images to forget after a failed frame) and its declaration. Adding one
//! touches that file and the one line of `Passes::record` that declares it.

use crate::render::resources::targets::Targets;
use crate::vk::pipeline::Pipeline;
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::{Device, VkResult};
use ash::vk;
use std::any::{Any, TypeId};
use std::cell::RefCell;
use std::sync::Arc;

/// What a pass is made from.
pub struct PassSetup<'a> {
    pub device: &'a Arc<Device>,
    pub cache: &'a Arc<PipelineCache>,
    /// The frame's set layout (set 0 of every pass's pipelines), owned by the renderer.
    pub frame_layout: vk::DescriptorSetLayout,
    pub targets: &'a Targets,
}

/// What the renderer reaches in a pass besides its declaration. Each has a default for a pass
/// that keeps no such thing.
pub trait FramePass: Any {
    /// Its pipelines, for shader hot reload to rebuild.
    fn pipelines(&mut self) -> Vec<&mut Pipeline> {
        Vec::new()
    }

    /// Points its sets at new targets (the device is idle).
    fn resize(&mut self, _device: &Arc<Device>, _targets: &Targets) -> VkResult<()> {
        Ok(())
    }

    /// Forgets what its own images hold, after a frame failed mid-recording.
    fn forget_contents(&mut self) {}
}

/// How a pass is made.
pub trait MakePass: FramePass + Sized {
    fn make(setup: &PassSetup) -> VkResult<Self>;
}

type Maker = fn(&PassSetup) -> VkResult<Box<dyn FramePass>>;

fn make_boxed<T: MakePass>(setup: &PassSetup) -> VkResult<Box<dyn FramePass>> {
    Ok(Box::new(T::make(setup)?))
}

/// The passes made on first use, and those a declaration asked for that are not made yet.
#[derive(Default)]
pub struct PassRegistry {
    made: Vec<Box<dyn FramePass>>,
    wanted: RefCell<Vec<(TypeId, Maker)>>,
}

impl PassRegistry {
    /// The pass `T`, or `None` the first time it is asked for: it is made before the frame is
    /// declared again ([`PassRegistry::make_wanted`]).
    pub fn get<T: MakePass>(&self) -> Option<&T> {
        let made = self.made.iter().find_map(|p| (p.as_ref() as &dyn Any).downcast_ref::<T>());
        if made.is_none() {
            let mut wanted = self.wanted.borrow_mut();
            if !wanted.iter().any(|(id, _)| *id == TypeId::of::<T>()) {
                wanted.push((TypeId::of::<T>(), make_boxed::<T>));
            }
        }
        made
    }

    /// Declares with the pass `T` (`declare` runs once it is made: see [`PassRegistry::get`]).
    pub fn with<'s, T: MakePass>(&'s self, declare: impl FnOnce(&'s T)) {
        if let Some(pass) = self.get::<T>() {
            declare(pass);
        }
    }

    /// Whether a declaration asked for a pass not made yet.
    pub fn wants_more(&self) -> bool {
        !self.wanted.borrow().is_empty()
    }

    /// Makes every pass asked for and not made yet.
    pub fn make_wanted(&mut self, setup: &PassSetup) -> VkResult<()> {
        for (_, make) in std::mem::take(self.wanted.get_mut()) {
            self.made.push(make(setup)?);
        }
        Ok(())
    }

    /// Every pass made, for the renderer's hooks (hot reload, resize, a failed frame).
    pub fn iter_mut(&mut self) -> impl Iterator<Item = &mut Box<dyn FramePass>> {
        self.made.iter_mut()
    }

    #[cfg(test)]
    fn insert(&mut self, pass: Box<dyn FramePass>) {
        self.made.push(pass);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Counter(u32);
    impl FramePass for Counter {
        fn forget_contents(&mut self) {
            self.0 += 1;
        }
    }
    impl MakePass for Counter {
        fn make(_: &PassSetup) -> VkResult<Self> {
            Ok(Counter(0))
        }
    }

    struct Other;
    impl FramePass for Other {}
    impl MakePass for Other {
        fn make(_: &PassSetup) -> VkResult<Self> {
            Ok(Other)
        }
    }

    #[test]
    fn a_pass_not_made_yet_is_asked_for_once_and_found_by_its_type_once_made() {
        let mut registry = PassRegistry::default();
        assert!(!registry.wants_more());
        assert!(registry.get::<Counter>().is_none());
        assert!(registry.get::<Counter>().is_none());
        assert_eq!(registry.wanted.borrow().len(), 1, "asked for twice, wanted once");
        registry.wanted.get_mut().clear(); // what make_wanted does, without a device
        registry.insert(Box::new(Counter(7)));
        assert_eq!(registry.get::<Counter>().map(|c| c.0), Some(7));
        assert!(!registry.wants_more());
        assert!(registry.get::<Other>().is_none(), "another type is not the one made");
        assert!(registry.wants_more());
        registry.iter_mut().for_each(|p| p.forget_contents());
        assert_eq!(registry.get::<Counter>().map(|c| c.0), Some(8), "the hooks reach the pass");
    }
}
