//! The glTF conformance table (docs/gltf-conformance.md): every file of the Khronos
//! glTF-Validator's test corpus (`tests/data/gltf-validator`, at 434283b), the validator's
//! verdict on it (its `.report.json`) beside what piazza's loader makes of it. Written by
//! `cargo run --release --bin gltf-conformance`; a test regenerates it and compares.

use super::obj::count;
use super::Assets;
use std::collections::BTreeSet;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Validator error codes whose fault changes what piazza would read: a file that has one must
/// be refused, or load with a warning naming that code (`tests/gltf_conformance.rs` holds the
/// loader to this). The validator's other errors are about what piazza does not read
/// (animations, skins, morph targets), about the JSON's form where the meaning is
/// plain (EMPTY_ENTITY, min/max, UNDECLARED_EXTENSION), or are refused by the crate's
/// validation where they matter (UNRESOLVED_REFERENCE, TYPE_MISMATCH).
pub const DATA_CODES: &[&str] = &[
    "ACCESSOR_INDEX_OOB",
    "ACCESSOR_INVALID_FLOAT",
    "ACCESSOR_NON_CLAMPED",
    "ACCESSOR_SMALL_BYTESTRIDE",
    "ACCESSOR_SPARSE_COUNT_OUT_OF_RANGE",
    "ACCESSOR_TOO_LONG",
    "BUFFER_BYTE_LENGTH_MISMATCH",
    "BUFFER_MISSING_GLB_DATA",
    "BUFFER_VIEW_INVALID_BYTE_STRIDE",
    "BUFFER_VIEW_TOO_BIG_BYTE_STRIDE",
    "BUFFER_VIEW_TOO_LONG",
    "CAMERA_XMAG_YMAG_ZERO",
    "CAMERA_ZFAR_LEQUAL_ZNEAR",
    "GLB_CHUNK_LENGTH_UNALIGNED",
    "GLB_CHUNK_TOO_BIG",
    "GLB_DUPLICATE_CHUNK",
    "GLB_EMPTY_CHUNK",
    "GLB_INVALID_MAGIC",
    "GLB_INVALID_VERSION",
    "GLB_LENGTH_MISMATCH",
    "GLB_LENGTH_TOO_SMALL",
    "GLB_UNEXPECTED_BIN_CHUNK",
    "GLB_UNEXPECTED_END_OF_CHUNK_DATA",
    "GLB_UNEXPECTED_END_OF_CHUNK_HEADER",
    "GLB_UNEXPECTED_END_OF_HEADER",
    "GLB_UNEXPECTED_FIRST_CHUNK",
    "IMAGE_DATA_INVALID",
    "IMAGE_UNEXPECTED_EOS",
    "INVALID_JSON",
    "IO_ERROR",
    "KHR_LIGHTS_PUNCTUAL_LIGHT_SPOT_ANGLES",
    "KHR_MATERIALS_VARIANTS_NON_UNIQUE_VARIANT",
    "MESH_PRIMITIVE_INDICES_ACCESSOR_WITH_BYTESTRIDE",
    "MESH_PRIMITIVE_UNEQUAL_ACCESSOR_COUNT",
    "NODE_LOOP",
    "NODE_PARENT_OVERRIDE",
    "SCENE_NON_ROOT_NODE",
    "UNKNOWN_ASSET_MAJOR_VERSION",
];

/// The validator's report of one file.
#[derive(Clone, Debug, Default)]
pub struct Report {
    pub errors: usize,
    /// The codes of its errors (severity 0), sorted, each once.
    pub error_codes: Vec<String>,
}

/// Reads `<file>.report.json` beside `file`.
pub fn report(file: &Path) -> Result<Report, String> {
    let path = PathBuf::from(format!("{}.report.json", file.display()));
    let text = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let json: serde_json::Value = serde_json::from_slice(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let issues = &json["issues"];
    let errors = issues["numErrors"].as_u64().ok_or_else(|| format!("{}: no issues.numErrors", path.display()))?;
    let codes: BTreeSet<String> = issues["messages"]
        .as_array()
        .into_iter()
        .flatten()
        .filter(|m| m["severity"].as_u64() == Some(0))
        .filter_map(|m| m["code"].as_str().map(str::to_string))
        .collect();
    Ok(Report { errors: errors as usize, error_codes: codes.into_iter().collect() })
}

/// What piazza's loader made of one file.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Loaded with no warning: a one-line summary.
    Loads(String),
    /// Loaded: the summary and the warnings.
    Warned(String, Vec<String>),
    /// Not loaded: the error.
    Refused(String),
}

impl Outcome {
    pub fn refused(&self) -> bool {
        matches!(self, Outcome::Refused(_))
    }

    /// Every message (warnings, or the error).
    pub fn messages(&self) -> Vec<&str> {
        match self {
            Outcome::Loads(_) => Vec::new(),
            Outcome::Warned(_, w) => w.iter().map(String::as_str).collect(),
            Outcome::Refused(e) => vec![e.as_str()],
        }
    }
}

/// Every `.gltf` and `.glb` under `dir`, at any depth, sorted.
pub fn corpus_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = entry.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|e| e == "gltf" || e == "glb") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

/// Loads `path` through the resource manager (parse, buffers, every image decoded), as
/// `piazza check` does; `dir` is cut from the paths in messages.
pub fn outcome(path: &Path, dir: &Path) -> Outcome {
    let prefix = format!("{}/", dir.display());
    let strip = |s: &str| s.replace(&prefix, "");
    let mut assets = Assets::new();
    match assets.load_gltf(path) {
        Ok(a) => {
            let drawn = a.meshes.iter().filter(|m| m.is_some()).count();
            let summary = format!(
                "{}, {}, {}, {}",
                count(a.nodes.len(), "node"),
                format_args!("{drawn} mesh{}", if drawn == 1 { "" } else { "es" }),
                count(a.triangles, "triangle"),
                count(a.materials, "material")
            );
            let warnings: Vec<String> = assets.warnings().iter().map(|w| strip(w)).collect();
            if warnings.is_empty() {
                Outcome::Loads(summary)
            } else {
                Outcome::Warned(summary, warnings)
            }
        }
        Err(e) => Outcome::Refused(strip(&e.to_string())),
    }
}

/// Everything the table shows of one file.
pub struct Row {
    /// Relative to the corpus, with `/`.
    pub file: String,
    pub report: Report,
    pub outcome: Outcome,
}

/// Every corpus file's row.
pub fn rows(dir: &Path) -> Vec<Row> {
    corpus_files(dir)
        .into_iter()
        .map(|path| Row {
            file: path.strip_prefix(dir).unwrap_or(&path).to_string_lossy().replace('\\', "/"),
            report: report(&path).unwrap_or_default(),
            outcome: outcome(&path, dir),
        })
        .collect()
}

fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// The whole of docs/gltf-conformance.md for the corpus in `dir`.
pub fn conformance_table(dir: &Path) -> String {
    let rows = rows(dir);
    let tally = |valid: bool, pick: fn(&Outcome) -> bool| {
        rows.iter().filter(|r| (r.report.errors == 0) == valid && pick(&r.outcome)).count()
    };
    let loads = |o: &Outcome| matches!(o, Outcome::Loads(_));
    let warned = |o: &Outcome| matches!(o, Outcome::Warned(..));
    let refused = |o: &Outcome| o.refused();
    let mut s = String::from(
        "# glTF conformance\n\n\
         Every file of the Khronos glTF-Validator's test corpus (`tests/data/gltf-validator/`: the\n\
         validator's `test/` folder at commit 434283b), the validator's verdict on it (its\n\
         `.report.json`: the number of errors and their codes), and what piazza's loader makes of it:\n\
         it loads, loads with warnings, or is refused, with the message a user sees. Regenerate with\n\
         `cargo run --release --bin gltf-conformance` (it rewrites this file);\n\
         `tests/gltf_conformance.rs` fails when this file and the loader disagree, when a valid file\n\
         is refused for another reason than the ones below, and when a file with an error that\n\
         changes what piazza reads (`DATA_CODES` in `src/assets/gltf_conformance.rs`) loads without a\n\
         warning naming that code.\n\n\
         A file loads as `piazza check FILE` loads it: JSON or GLB, buffers, every image decoded (an\n\
         image no material uses too). Nodes are the default scene's; meshes are those with\n\
         triangles. A valid file may still be refused when it needs what piazza does not have: a\n\
         buffer or image on the network (piazza reads files beside the glTF and data URIs), a\n\
         `minVersion` above 2.0 (spec 3.2: such an implementation must not load it), or a required\n\
         extension piazza lacks. Animations and skins are not read (a warning says so), so their\n\
         errors do not stop a load.\n\n",
    );
    let _ = writeln!(s, "| | files | loads | loads with warnings | refused |\n| --- | ---: | ---: | ---: | ---: |");
    for (name, valid) in [("valid (0 errors)", true), ("invalid (1 or more errors)", false)] {
        let n = rows.iter().filter(|r| (r.report.errors == 0) == valid).count();
        let _ = writeln!(
            s,
            "| {name} | {n} | {} | {} | {} |",
            tally(valid, loads),
            tally(valid, warned),
            tally(valid, refused)
        );
    }
    s.push_str("\n| file | validator | piazza |\n| --- | --- | --- |\n");
    for r in &rows {
        let verdict = if r.report.errors == 0 {
            "valid".to_string()
        } else {
            format!("{}: {}", count(r.report.errors, "error"), r.report.error_codes.join(", "))
        };
        let piazza = match &r.outcome {
            Outcome::Loads(summary) => format!("loads: {summary}"),
            Outcome::Warned(summary, warnings) => {
                let list: Vec<String> = warnings.iter().map(|w| format!("<br>warning: {}", cell(w))).collect();
                format!("loads with warnings: {summary}{}", list.join(""))
            }
            Outcome::Refused(e) => format!("**refused**: {}", cell(e)),
        };
        let _ = writeln!(s, "| `{}` | {verdict} | {piazza} |", r.file);
    }
    s
}
