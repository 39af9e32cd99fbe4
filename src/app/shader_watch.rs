//! Shader hot reload in the viewer: watches a GLSL folder, recompiles the shaders an edit
//! reaches (shaderc at run time, exactly as build.rs does) and has the renderer rebuild the
//! pipelines that run them, and only those. A shader that fails to compile keeps its previous
//! pipelines; its message stays on screen until an edit makes it compile again.

use super::watch::{Watcher, SHADER_FILES};
use crate::render::Renderer;
use crate::shaders::reload::ShaderSources;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The HUD panel is 640 pixels wide, 80 columns of the 8-pixel font: wrap before the edge.
const ERROR_COLUMNS: usize = 78;

pub struct ShaderWatch {
    watcher: Watcher,
    sources: ShaderSources,
    /// The current compile error of each shader that has one.
    errors: BTreeMap<&'static str, String>,
}

impl ShaderWatch {
    pub fn new(root: &Path) -> Result<ShaderWatch, String> {
        if !root.is_dir() {
            return Err(format!("{}: no such folder", root.display()));
        }
        Ok(ShaderWatch {
            watcher: Watcher::new(root, SHADER_FILES),
            sources: ShaderSources::new(root)?,
            errors: BTreeMap::new(),
        })
    }

    pub fn root(&self) -> &Path {
        self.sources.root()
    }

    /// How many files are watched.
    pub fn len(&self) -> usize {
        self.watcher.len()
    }

    pub fn is_empty(&self) -> bool {
        self.watcher.is_empty()
    }

    /// The compile errors to show, paths relative to the watched folder; `None` when all compile.
    pub fn error_text(&self) -> Option<String> {
        if self.errors.is_empty() {
            return None;
        }
        let prefix = format!("{}/", self.root().display());
        let mut text = String::from("shader error (the previous version is running):");
        for line in self.errors.values().flat_map(|m| m.lines()) {
            for piece in wrap(&line.replace(&prefix, ""), ERROR_COLUMNS) {
                text.push('\n');
                text.push_str(&piece);
            }
        }
        Some(text)
    }

    /// Recompiles and rebuilds when a watched file changed (called between frames). Reports on
    /// stdout, errors on stderr; `frame` is the number of frames presented so far.
    pub fn poll(&mut self, renderer: &mut Renderer, frame: u64) {
        if let Some(edited) = self.watcher.poll() {
            self.reload(&edited, renderer, frame);
        }
    }

    fn reload(&mut self, edited: &[PathBuf], renderer: &mut Renderer, frame: u64) {
        let started = Instant::now();
        let library = &renderer.device().shaders;
        let out = self.sources.recompile(edited, |spirv, words| library.is_current(spirv, words));
        for path in &out.unknown {
            println!("shaders: {} is not a shader piazza was built with; it needs a rebuild", path.display());
        }
        for name in out.unchanged.iter().chain(out.changed.iter().map(|(s, _)| &s.name)) {
            self.errors.remove(name);
        }
        for (name, message) in &out.errors {
            eprintln!("shader error, keeping the previous pipelines: {message}");
            self.errors.insert(name, message.clone());
        }
        if out.changed.is_empty() {
            if out.errors.is_empty() && !out.unchanged.is_empty() {
                println!(
                    "shaders: {} unchanged (same SPIR-V), nothing rebuilt (frame {frame})",
                    out.unchanged.join(", ")
                );
            }
            return;
        }
        let names: Vec<&str> = out.changed.iter().map(|(s, _)| s.name).collect();
        match renderer.replace_shaders(&out.changed) {
            Ok(rebuilt) => println!(
                "shaders: recompiled {}; rebuilt {} pipeline(s) ({}) in {:.0} ms (frame {frame})",
                names.join(", "),
                rebuilt.len(),
                rebuilt.join(", "),
                started.elapsed().as_secs_f64() * 1e3
            ),
            Err(e) => {
                eprintln!("shader error, keeping the previous pipelines: rebuilding for {}: {e}", names.join(", "));
                for (spirv, _) in &out.changed {
                    self.errors.insert(spirv.name, format!("{}: the pipeline could not be rebuilt: {e}", spirv.name));
                }
            }
        }
    }
}

/// `line` cut into pieces of at most `columns` characters, at spaces where there are any;
/// continuation pieces are indented by two.
fn wrap(line: &str, columns: usize) -> Vec<String> {
    let mut pieces = Vec::new();
    let mut rest = line;
    while rest.chars().count() > columns {
        let limit = rest.char_indices().nth(columns).map_or(rest.len(), |(i, _)| i);
        let cut = rest[..limit].rfind(' ').filter(|&i| i > columns / 2).unwrap_or(limit);
        pieces.push(rest[..cut].trim_end().to_string());
        rest = rest[cut..].trim_start();
    }
    pieces.push(rest.to_string());
    for piece in pieces.iter_mut().skip(1) {
        piece.insert_str(0, "  ");
    }
    pieces
}

#[cfg(test)]
mod tests {
    use super::wrap;

    #[test]
    fn long_error_lines_wrap_at_spaces_and_short_ones_stay() {
        assert_eq!(wrap("short", 10), vec!["short"]);
        assert_eq!(wrap("post/tonemap.frag:90: error: syntax", 22), vec!["post/tonemap.frag:90:", "  error: syntax"]);
        let unbroken = "x".repeat(25);
        assert_eq!(
            wrap(&unbroken, 10),
            vec!["x".repeat(10), format!("  {}", "x".repeat(10)), format!("  {}", "x".repeat(5))]
        );
    }
}
