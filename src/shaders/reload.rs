//! Shader hot reload, the part that needs no window and no device: which of the built-in shaders
//! an edit under a GLSL folder reaches (the file itself, or a header it includes at any depth),
//! and their new SPIR-V, compiled exactly as build.rs compiles them and checked against the
//! interface the pipelines were made for. The renderer then rebuilds the pipelines that run them
//! (`Renderer::replace_shaders`).

use super::compile::{includes_in, resolve_include, stage_of, GlslCompiler};
use super::interface::Interface;
use super::{Spirv, ALL};
use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// The outcome of one recompile.
#[derive(Debug, Default)]
pub struct Recompiled {
    /// Shaders whose SPIR-V changed, with the new words.
    pub changed: Vec<(Spirv, Vec<u32>)>,
    /// Shaders the edit reached whose SPIR-V came out as it was (a comment, whitespace).
    pub unchanged: Vec<&'static str>,
    /// Shaders that failed to compile, each with the compiler's message (`path:line: error:
    /// ...`); those keep the code they ran before.
    pub errors: Vec<(&'static str, String)>,
    /// Edited stage files that no pipeline runs (a new file needs a rebuild of piazza).
    pub unknown: Vec<PathBuf>,
}

/// The GLSL folder a running piazza recompiles from.
pub struct ShaderSources {
    compiler: GlslCompiler,
}

impl ShaderSources {
    /// Sources under `root` (a copy of `glsl/`, or the checkout's own). Messages name files by
    /// their full path, so a terminal or an editor can jump to them.
    pub fn new(root: &Path) -> Result<ShaderSources, String> {
        let prefix = format!("{}/", root.display());
        Ok(ShaderSources { compiler: GlslCompiler::new(root, &prefix, !cfg!(debug_assertions))? })
    }

    pub fn root(&self) -> &Path {
        self.compiler.root()
    }

    /// The built-in shaders whose source is, or includes, one of `edited`, in `ALL`'s order.
    pub fn affected(&self, edited: &[PathBuf]) -> Vec<Spirv> {
        let edited: HashSet<PathBuf> = edited.iter().map(|p| canonical(p)).collect();
        ALL.iter().filter(|s| self.sources_of(Path::new(s.name)).iter().any(|f| edited.contains(f))).copied().collect()
    }

    /// Recompiles what `edited` reaches; `is_current` says whether words are what a shader
    /// runs now (`ShaderLibrary::is_current`), so unchanged output rebuilds nothing.
    pub fn recompile(&self, edited: &[PathBuf], is_current: impl Fn(&Spirv, &[u32]) -> bool) -> Recompiled {
        let mut out = Recompiled::default();
        for spirv in self.affected(edited) {
            match self.compiler.compile(Path::new(spirv.name)) {
                Ok((words, _warnings)) if is_current(&spirv, &words) => out.unchanged.push(spirv.name),
                Ok((words, _warnings)) => match fits_pipeline(&spirv, &words) {
                    Ok(()) => out.changed.push((spirv, words)),
                    Err(why) => {
                        let name = self.compiler.display_name(Path::new(spirv.name));
                        out.errors.push((spirv.name, format!("{name}: error: {why}")));
                    }
                },
                Err(e) => out.errors.push((spirv.name, e.trim_end().to_string())),
            }
        }
        let root = canonical(self.root());
        for path in edited.iter().filter(|p| stage_of(p).is_some()) {
            let rel = canonical(path).strip_prefix(&root).map(super::compile::slashed).unwrap_or_default();
            if !ALL.iter().any(|s| s.name == rel) {
                out.unknown.push(path.clone());
            }
        }
        out
    }

    /// `rel` and every file it includes, at any depth, as canonical paths.
    fn sources_of(&self, rel: &Path) -> HashSet<PathBuf> {
        let root = self.root();
        let mut seen = HashSet::new();
        let mut stack = vec![root.join(rel)];
        while let Some(path) = stack.pop() {
            let path = canonical(&path);
            if !seen.insert(path.clone()) {
                continue;
            }
            let Ok(source) = std::fs::read_to_string(&path) else { continue };
            let includer = path.strip_prefix(canonical(root)).unwrap_or(&path).to_path_buf();
            for (name, quoted) in includes_in(&source) {
                stack.extend(resolve_include(root, &includer, &name, quoted));
            }
        }
        seen
    }
}

/// Whether pipelines made for the build's `spirv` can run `words` (see [`Interface`]).
fn fits_pipeline(spirv: &Spirv, words: &[u32]) -> Result<(), String> {
    let (Some(built), Some(edited)) = (Interface::of(spirv.words), Interface::of(words)) else {
        return Err("shaderc's output is not SPIR-V piazza can read".to_string());
    };
    edited.mismatch(&built, spirv.name.ends_with(".frag")).map_or(Ok(()), Err)
}

/// The `glsl/` folder of the checkout piazza was built from, where it still exists: the
/// viewer's default for shader hot reload.
pub fn checkout_dir() -> Option<PathBuf> {
    Some(Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl")).filter(|p| p.is_dir())
}

/// The path with links and `..` resolved where the file exists (a deleted file stays as given).
fn canonical(path: &Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shaders;

    fn glsl() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl")
    }

    #[test]
    fn compiling_the_checkout_at_run_time_gives_the_builds_words() {
        let sources = ShaderSources::new(&glsl()).unwrap();
        let every: Vec<PathBuf> = ALL.iter().map(|s| glsl().join(s.name)).collect();
        let out = sources.recompile(&every, |s, words| s.words == words);
        assert!(out.errors.is_empty(), "{:?}", out.errors);
        let changed: Vec<_> = out.changed.iter().map(|(s, _)| s.name).collect();
        assert!(changed.is_empty(), "run-time SPIR-V differs from the build's for {changed:?}");
        assert_eq!(out.unchanged.len(), ALL.len());
    }

    #[test]
    fn a_header_edit_reaches_exactly_the_shaders_that_include_it() {
        let sources = ShaderSources::new(&glsl()).unwrap();
        let names = |edited: &str| -> Vec<&str> {
            sources.affected(&[glsl().join(edited)]).iter().map(|s| s.name).collect::<Vec<_>>()
        };
        assert_eq!(names("post/fxaa.frag"), vec!["post/fxaa.frag"]);
        let tonemap_users = names("common/tonemap.glsl");
        assert!(tonemap_users.contains(&shaders::POST_TONEMAP_FRAG.name), "{tonemap_users:?}");
        assert!(!tonemap_users.contains(&shaders::SHADOW_VERT.name), "{tonemap_users:?}");
        // Every shader that textually includes shared.glsl, directly or through another header.
        let shared_users = names("common/shared.glsl");
        for spirv in ALL {
            let source = std::fs::read_to_string(glsl().join(spirv.name)).unwrap();
            if source.contains("shared.glsl") {
                assert!(shared_users.contains(&spirv.name), "{} includes shared.glsl", spirv.name);
            }
        }
        assert!(names("nothing/here.glsl").is_empty());
    }

    #[test]
    fn includes_are_found_in_either_form_and_other_lines_are_not() {
        let found = includes_in("#version 460\n#include \"common/a.glsl\"\n  #  include <b.glsl>\n// #include x\n");
        assert_eq!(found, vec![("common/a.glsl".to_string(), true), ("b.glsl".to_string(), false)]);
    }
}
