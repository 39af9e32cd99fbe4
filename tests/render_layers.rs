//! The renderer's shape, kept true: its modules import each other in layers (no circle of
//! more than two files in src/render), and the frame graph records every barrier outside
//! src/vk but for the IBL precompute's one-off submission.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn render_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src/render")
}

/// Every .rs file under `dir`, relative to it.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display())) {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

/// A file's module path under `render` (`passes/ssao`, `graph` for graph/mod.rs, "" for mod.rs).
fn module_of(file: &Path) -> Vec<String> {
    let mut parts: Vec<String> = file.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    let last = parts.pop().unwrap();
    if last != "mod.rs" {
        parts.push(last.trim_end_matches(".rs").to_string());
    }
    parts
}

/// The module graph: file module -> the file modules its code (tests left out) names.
fn imports() -> BTreeMap<String, BTreeSet<String>> {
    let dir = render_dir();
    let files = rust_files(&dir);
    let modules: BTreeSet<String> = files.iter().map(|f| module_of(f).join("/")).collect();
    // `render::ssao` is `render::passes::ssao` (render/mod.rs re-exports the folders' modules).
    let mut alias: BTreeMap<String, String> = BTreeMap::new();
    for m in &modules {
        let parts: Vec<&str> = m.split('/').collect();
        if parts.len() == 2 && ["passes", "resources", "prep"].contains(&parts[0]) {
            alias.insert(parts[1].to_string(), m.clone());
        }
    }
    let resolve = |mut parts: Vec<String>| -> Option<String> {
        if let Some(first) = parts.first() {
            if let Some(real) = alias.get(first).filter(|_| !modules.contains(first)) {
                let mut full: Vec<String> = real.split('/').map(String::from).collect();
                full.extend(parts.drain(1..));
                parts = full;
            }
        }
        (1..=parts.len()).rev().map(|k| parts[..k].join("/")).find(|m| modules.contains(m))
    };
    let mut graph = BTreeMap::new();
    for file in &files {
        let module = module_of(file);
        let source = std::fs::read_to_string(dir.join(file)).unwrap();
        let code = source.split("#[cfg(test)]").next().unwrap_or("");
        let mut deps = BTreeSet::new();
        for (prefix, up) in [("crate::render::", None), ("super::super::", Some(2)), ("super::", Some(1))] {
            let mut rest = code;
            while let Some(at) = rest.find(prefix) {
                let before = rest[..at].chars().last();
                rest = &rest[at + prefix.len()..];
                if prefix == "super::" && rest.starts_with("super::") || before.is_some_and(|c| c == ':') {
                    continue; // part of a longer prefix
                }
                let path: Vec<String> = rest
                    .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                    .next()
                    .unwrap_or("")
                    .split("::")
                    .filter(|s| !s.is_empty())
                    .map(String::from)
                    .collect();
                let base: Vec<String> = match up {
                    None => Vec::new(),
                    // A file's `super` is its folder's parent module, a mod.rs's the folder's
                    // parent: one level up from either's module path.
                    Some(n) => module[..module.len().saturating_sub(n)].to_vec(),
                };
                let full: Vec<String> = base.into_iter().chain(path).collect();
                if let Some(target) = resolve(full) {
                    if target != module.join("/") && !target.is_empty() {
                        deps.insert(target);
                    }
                }
            }
        }
        graph.insert(module.join("/"), deps);
    }
    graph
}

/// The strongly connected components of more than one module (Tarjan's algorithm).
fn circles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct State<'g> {
        graph: &'g BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'g str, usize>,
        low: BTreeMap<&'g str, usize>,
        stack: Vec<&'g str>,
        on_stack: BTreeSet<&'g str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'g>(s: &mut State<'g>, v: &'g str) {
        let i = s.index.len();
        s.index.insert(v, i);
        s.low.insert(v, i);
        s.stack.push(v);
        s.on_stack.insert(v);
        for w in s.graph.get(v).into_iter().flatten() {
            let w = w.as_str();
            if !s.index.contains_key(w) {
                visit(s, w);
                let lw = s.low[w];
                s.low.insert(v, s.low[v].min(lw));
            } else if s.on_stack.contains(w) {
                let iw = s.index[w];
                s.low.insert(v, s.low[v].min(iw));
            }
        }
        if s.low[v] == s.index[v] {
            let mut c = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on_stack.remove(w);
                c.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if c.len() > 1 {
                c.sort();
                s.out.push(c);
            }
        }
    }
    let mut s = State {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in graph.keys() {
        if !s.index.contains_key(v.as_str()) {
            visit(&mut s, v);
        }
    }
    s.out
}

#[test]
fn src_render_has_no_import_circle_of_more_than_two_files() {
    let graph = imports();
    assert!(graph.len() > 60, "too few modules found under {}: {}", render_dir().display(), graph.len());
    // The finder sees real imports: the frame list imports its passes, a pass the graph.
    assert!(graph["passes"].contains("passes/ssao") && graph["passes/ssao"].contains("graph"), "{graph:?}");
    let big: Vec<_> = circles(&graph).into_iter().filter(|c| c.len() > 2).collect();
    assert!(big.is_empty(), "import circles in src/render: {big:?}");
}

#[test]
fn the_graph_depends_on_no_pass() {
    let graph = imports();
    for (module, deps) in graph.iter().filter(|(m, _)| m.starts_with("graph")) {
        let outside: Vec<_> = deps.iter().filter(|d| !d.starts_with("graph") && *d != "fault").collect();
        assert!(outside.is_empty(), "{module} imports {outside:?}");
    }
}

#[test]
fn outside_src_vk_only_the_graph_executor_and_the_ibl_precompute_record_barriers() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let recording: Vec<String> = rust_files(&dir)
        .into_iter()
        .filter(|f| !f.starts_with("vk"))
        .filter(|f| {
            let code = std::fs::read_to_string(dir.join(f)).unwrap();
            ["cmd_barriers(", "image_barrier(", "buffer_barrier(", "cmd_pipeline_barrier"]
                .iter()
                .any(|c| code.contains(c))
        })
        .map(|f| f.display().to_string())
        .collect();
    assert_eq!(recording, ["render/graph/execute.rs", "render/resources/ibl/precompute.rs"]);
}
