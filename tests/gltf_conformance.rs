//! The glTF loader against the Khronos glTF-Validator's test corpus (tests/data/gltf-validator):
//! every valid file loads (but the refusals the docs name), every file with an error that
//! changes what piazza reads is refused or warned about with the validator's code, `piazza
//! check` agrees, and docs/gltf-conformance.md says what the loader does now.

use piazza::assets::gltf_conformance::{conformance_table, rows, Outcome, Row, DATA_CODES};
use piazza::testing::data::data_dir;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The corpus, canonical (the table names files relative to it).
fn corpus() -> PathBuf {
    let dir = data_dir().join("gltf-validator");
    std::fs::canonicalize(&dir).unwrap_or_else(|e| panic!("{}: {e} (see tests/data/README.md)", dir.display()))
}

/// Every file's row, loaded once for the tests of this binary.
fn corpus_rows() -> &'static [Row] {
    static ROWS: OnceLock<Vec<Row>> = OnceLock::new();
    ROWS.get_or_init(|| rows(&corpus()))
}

#[test]
fn the_corpus_is_all_there_with_a_report_per_file() {
    let rows = corpus_rows();
    assert_eq!(rows.len(), 372, "the validator's test/ at 434283b has 372 .gltf and .glb files");
    assert_eq!(rows.iter().filter(|r| r.report.errors == 0).count(), 129);
    for r in rows {
        assert!(r.report.errors == 0 || !r.report.error_codes.is_empty(), "{}: no report read", r.file);
    }
}

/// Why a valid file may be refused: what piazza does not have, each said in the message.
const ALLOWED_REFUSALS: &[&str] =
    &["piazza reads no network", "piazza reads glTF 2.0", "which piazza does not support"];

#[test]
fn every_valid_file_loads_but_for_the_network_a_later_min_version_or_a_missing_extension() {
    let mut refused = Vec::new();
    for r in corpus_rows().iter().filter(|r| r.report.errors == 0) {
        if let Outcome::Refused(e) = &r.outcome {
            assert!(ALLOWED_REFUSALS.iter().any(|a| e.contains(a)), "{}: a valid file is refused: {e}", r.file);
            refused.push(r.file.as_str());
        }
    }
    assert_eq!(refused, ["base/data/asset/min_version_valid.gltf", "base/data/buffer/non_relative_uri.gltf"]);
}

#[test]
fn every_data_error_is_refused_or_warned_about_with_the_validators_code() {
    let mut checked = 0;
    for r in corpus_rows() {
        for code in r.report.error_codes.iter().filter(|c| DATA_CODES.contains(&c.as_str())) {
            checked += 1;
            let named = r.outcome.messages().iter().any(|m| m.contains(&format!("({code})")));
            assert!(r.outcome.refused() || named, "{}: {code} neither refused nor warned: {:?}", r.file, r.outcome);
        }
    }
    assert!(checked >= 50, "{checked}");
}

#[test]
fn refusals_and_warnings_name_the_file_and_a_json_path_or_glb_byte() {
    for r in corpus_rows() {
        let name = Path::new(&r.file).file_name().unwrap().to_string_lossy().into_owned();
        if let Outcome::Refused(e) = &r.outcome {
            assert!(e.starts_with(&r.file), "{}: {e}", r.file);
            let rest = &e[r.file.len()..];
            let located = rest.starts_with(": GLB byte ")
                || rest.starts_with(": not JSON")
                || rest.starts_with(": cannot read")
                || rest.starts_with(": top level: ")
                || rest.split(": ").nth(1).and_then(|p| p.split(['[', '.']).next()).is_some_and(|head| {
                    !head.is_empty() && head.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                });
            assert!(located, "{}: the error names no JSON path: {e}", r.file);
        }
        if let Outcome::Warned(_, warnings) = &r.outcome {
            for w in warnings {
                assert!(w.contains(&name) || w.contains(&r.file[..r.file.rfind('/').unwrap_or(0)]), "{}: {w}", r.file);
            }
        }
    }
}

#[test]
fn piazza_check_agrees_with_the_table() {
    let dir = corpus();
    for r in corpus_rows() {
        let report = piazza::scene::check_scene(&dir.join(&r.file));
        assert_eq!(
            report.is_ok(),
            !r.outcome.refused(),
            "{}: check says {:?}, the table {:?}",
            r.file,
            report.errors,
            r.outcome
        );
    }
}

#[test]
fn the_conformance_table_in_the_docs_is_what_the_loader_does_now() {
    let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/gltf-conformance.md");
    let committed = std::fs::read_to_string(&doc).unwrap_or_default();
    let now = conformance_table(&corpus());
    assert_eq!(now.lines().filter(|l| l.starts_with("| `")).count(), 372);
    if committed != now {
        let diff: Vec<String> = now
            .lines()
            .zip(committed.lines().chain(std::iter::repeat("")))
            .filter(|(a, b)| a != b)
            .take(5)
            .map(|(a, b)| format!("now:  {a}\ndocs: {b}"))
            .collect();
        panic!("{} is stale (cargo run --release --bin gltf-conformance):\n{}", doc.display(), diff.join("\n"));
    }
}
