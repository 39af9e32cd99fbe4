//! SPIR-V modules, from the constants build.rs generates (`crate::shaders`), and the library
//! that says which SPIR-V each shader stands for now.

use super::deferred::Retired;
use super::device::Device;
use super::error::{Context, VkResult};
use ash::vk;
use std::borrow::Cow;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, MutexGuard};

/// SPIR-V words with the shader's path under `glsl/`, for names and messages.
#[derive(Clone, Copy, Debug)]
pub struct Spirv {
    pub name: &'static str,
    pub words: &'static [u32],
}

/// What each shader stands for now: the build's SPIR-V unless shader hot reload replaced it.
/// The device owns it and every shader module is made through it, so a pipeline created after
/// a reload (a mesh pipeline first needed later, a renderer made for a reloaded scene) gets the
/// new code as well as the pipelines the reload rebuilt.
#[derive(Default)]
pub struct ShaderLibrary {
    replaced: Mutex<HashMap<&'static str, Arc<[u32]>>>,
}

impl ShaderLibrary {
    fn lock(&self) -> MutexGuard<'_, HashMap<&'static str, Arc<[u32]>>> {
        self.replaced.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The words `spirv` stands for now.
    pub fn current(&self, spirv: &Spirv) -> Cow<'static, [u32]> {
        match self.lock().get(spirv.name) {
            Some(words) => Cow::Owned(words.to_vec()),
            None => Cow::Borrowed(spirv.words),
        }
    }

    /// Whether `words` is what `spirv` stands for now.
    pub fn is_current(&self, spirv: &Spirv, words: &[u32]) -> bool {
        self.lock().get(spirv.name).map_or(spirv.words, |w| &w[..]) == words
    }

    /// Makes `spirv` stand for `words` (the build's own words drop the replacement); returns
    /// what it stood for before, for [`ShaderLibrary::restore`].
    pub fn replace(&self, spirv: &Spirv, words: &[u32]) -> Option<Arc<[u32]>> {
        let mut replaced = self.lock();
        if words == spirv.words {
            replaced.remove(spirv.name)
        } else {
            replaced.insert(spirv.name, words.into())
        }
    }

    /// Undoes a [`ShaderLibrary::replace`].
    pub fn restore(&self, spirv: &Spirv, previous: Option<Arc<[u32]>>) {
        let mut replaced = self.lock();
        match previous {
            Some(words) => replaced.insert(spirv.name, words),
            None => replaced.remove(spirv.name),
        };
    }

    /// The shaders that no longer run the build's code, sorted.
    pub fn replaced(&self) -> Vec<&'static str> {
        let mut names: Vec<_> = self.lock().keys().copied().collect();
        names.sort_unstable();
        names
    }
}

/// A shader module; one owner. Modules are only needed while pipelines are created.
pub struct ShaderModule {
    pub raw: vk::ShaderModule,
    pub name: &'static str,
    device: Arc<Device>,
}

impl ShaderModule {
    /// A module of the code `spirv` stands for now (see [`ShaderLibrary`]).
    pub fn new(device: &Arc<Device>, spirv: &Spirv) -> VkResult<ShaderModule> {
        let words = device.shaders.current(spirv);
        let info = vk::ShaderModuleCreateInfo::default().code(&words);
        // SAFETY: shaderc produced valid SPIR-V 1.5 (Vulkan 1.2), in build.rs or at hot reload.
        let raw = unsafe { device.raw.create_shader_module(&info, None) }.call("vkCreateShaderModule")?;
        device.set_name(raw, spirv.name);
        Ok(ShaderModule { raw, name: spirv.name, device: device.clone() })
    }
}

impl Drop for ShaderModule {
    fn drop(&mut self) {
        self.device.retire(Retired::ShaderModule(self.raw));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BUILT: Spirv = Spirv { name: "test.frag", words: &[1, 2, 3] };

    #[test]
    fn a_replacement_stands_until_restored_and_the_builds_words_drop_it() {
        let library = ShaderLibrary::default();
        assert!(library.is_current(&BUILT, &[1, 2, 3]));
        let previous = library.replace(&BUILT, &[4, 5]);
        assert!(previous.is_none());
        assert_eq!(&library.current(&BUILT)[..], &[4, 5]);
        assert_eq!(library.replaced(), vec!["test.frag"]);
        let newer = library.replace(&BUILT, &[6]);
        library.restore(&BUILT, newer);
        assert_eq!(&library.current(&BUILT)[..], &[4, 5], "restore brings back the words before");
        library.replace(&BUILT, &[1, 2, 3]);
        assert!(library.replaced().is_empty(), "the build's own words are no replacement");
        assert!(matches!(library.current(&BUILT), Cow::Borrowed(_)));
    }
}
