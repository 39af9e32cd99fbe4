//! The one GLSL -> SPIR-V compiler, used by build.rs (which includes this file with `#[path]`,
//! so it names nothing from the crate) and by shader hot reload at run time: the same options
//! and the same include rules give the same words for the same source.
//!
//! `#include "x"` resolves against the including file's folder, then the root (`glsl/`);
//! `#include <x>` against the root only. Shaders are named `{prefix}{path under the root}` in
//! messages: `glsl/post/fxaa.frag:12: error: ...` in a build, the full path at run time.

use std::path::{Path, PathBuf};

/// The shader stages piazza compiles, by file extension.
pub const STAGES: [(&str, shaderc::ShaderKind); 3] = [
    ("vert", shaderc::ShaderKind::Vertex),
    ("frag", shaderc::ShaderKind::Fragment),
    ("comp", shaderc::ShaderKind::Compute),
];

/// The stage a file compiles as; `None` for headers (`.glsl`) and everything else.
pub fn stage_of(path: &Path) -> Option<shaderc::ShaderKind> {
    let ext = path.extension()?.to_str()?;
    STAGES.iter().find(|(e, _)| *e == ext).map(|(_, k)| *k)
}

/// `rel` with forward slashes, the form shader names use on every platform.
pub fn slashed(rel: &Path) -> String {
    rel.to_string_lossy().replace('\\', "/")
}

/// Where `#include` of `name` from the file `includer` (a path under `root`) points, if the file
/// exists: the includer's folder first for quoted includes, then the root.
pub fn resolve_include(root: &Path, includer: &Path, name: &str, relative: bool) -> Option<PathBuf> {
    let mut candidates = Vec::with_capacity(2);
    if relative {
        candidates.push(root.join(includer).parent().map_or_else(|| root.to_path_buf(), Path::to_path_buf));
    }
    candidates.push(root.to_path_buf());
    candidates.into_iter().map(|dir| dir.join(name)).find(|p| p.is_file())
}

/// The `#include` lines of `source`, as (name, quoted). A textual scan, for working out which
/// shaders a header edit touches; it may over-count (an include under `#if 0`), never under-count.
pub fn includes_in(source: &str) -> Vec<(String, bool)> {
    source
        .lines()
        .filter_map(|line| {
            let rest = line.trim_start().strip_prefix('#')?.trim_start().strip_prefix("include")?.trim();
            let (open, close, quoted) = match rest.chars().next()? {
                '"' => ('"', '"', true),
                '<' => ('<', '>', false),
                _ => return None,
            };
            let inner = rest.strip_prefix(open)?;
            inner.find(close).map(|end| (inner[..end].to_string(), quoted))
        })
        .collect()
}

pub struct GlslCompiler {
    compiler: shaderc::Compiler,
    root: PathBuf,
    prefix: String,
    optimise: bool,
}

impl GlslCompiler {
    /// Compiles files under `root`, naming them `{prefix}{rel}`; `optimise` for release builds
    /// (debug builds keep debug info instead).
    pub fn new(root: &Path, prefix: &str, optimise: bool) -> Result<GlslCompiler, String> {
        let compiler = shaderc::Compiler::new().map_err(|e| format!("shaderc: could not create a compiler: {e}"))?;
        Ok(GlslCompiler { compiler, root: root.to_path_buf(), prefix: prefix.to_string(), optimise })
    }

    pub fn root(&self) -> &Path {
        &self.root
    }

    /// What messages call the file `rel` (a path under the root).
    pub fn display_name(&self, rel: &Path) -> String {
        format!("{}{}", self.prefix, slashed(rel))
    }

    /// SPIR-V for the stage file `rel` (a path under the root), with any warnings; or the
    /// compiler's messages, each line starting `name:line:`.
    pub fn compile(&self, rel: &Path) -> Result<(Vec<u32>, String), String> {
        let name = self.display_name(rel);
        let kind = stage_of(rel).ok_or_else(|| format!("{name}: not a .vert, .frag or .comp file"))?;
        let source = std::fs::read_to_string(self.root.join(rel)).map_err(|e| format!("{name}: {e}"))?;
        let options = self.options()?;
        let artifact =
            self.compiler.compile_into_spirv(&source, kind, &name, "main", Some(&options)).map_err(|e| match e {
                // The compiler's own `name:line: error: ...` lines, without shaderc's heading.
                shaderc::Error::CompilationError(_, messages) => messages.trim_end().to_string(),
                other => format!("{name}: {other}"),
            })?;
        Ok((artifact.as_binary().to_vec(), artifact.get_warning_messages()))
    }

    fn options(&self) -> Result<shaderc::CompileOptions<'static>, String> {
        let mut o = shaderc::CompileOptions::new().map_err(|e| format!("shaderc: could not create options: {e}"))?;
        // Vulkan 1.2 (SPIR-V 1.5): a 1.2 device (RenderDoc 1.24's view of lavapipe) rejects
        // SPIR-V 1.6, and nothing here needs it; `demote` comes from its extension instead.
        o.set_target_env(shaderc::TargetEnv::Vulkan, shaderc::EnvVersion::Vulkan1_2 as u32);
        o.set_source_language(shaderc::SourceLanguage::GLSL);
        o.set_warnings_as_errors();
        if self.optimise {
            o.set_optimization_level(shaderc::OptimizationLevel::Performance);
        } else {
            o.set_generate_debug_info();
        }
        // The constants shared with Rust: one source (constants.rs), defined in every shader.
        for (name, value) in super::constants::GLSL_MACROS {
            o.add_macro_definition(name, Some(&value.literal()));
        }
        let (root, prefix) = (self.root.clone(), self.prefix.clone());
        o.set_include_callback(move |name, kind, includer, _depth| {
            let includer_rel = Path::new(includer.strip_prefix(prefix.as_str()).unwrap_or(includer));
            let relative = kind == shaderc::IncludeType::Relative;
            let path = resolve_include(&root, includer_rel, name, relative).ok_or_else(|| {
                format!("cannot find include \"{name}\" (looked next to {includer} and in {})", root.display())
            })?;
            let content = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            let rel = path.strip_prefix(&root).unwrap_or(&path);
            Ok(shaderc::ResolvedInclude { resolved_name: format!("{prefix}{}", slashed(rel)), content })
        });
        Ok(o)
    }
}
