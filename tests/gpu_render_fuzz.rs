//! The render-level fuzz of issue 37: mutated scenes and glTF files rendered headless (not only
//! parsed), as `piazza render` renders them, with the Khronos validation layer on. Every input in
//! `tests/data/render-fuzz/crashes/` (each once a panic) is rendered on every run, then a bounded
//! number of mutations of `seeds/` (`PIAZZA_RENDER_FUZZ_CASES` for more, `PIAZZA_RENDER_FUZZ_SEED`
//! for another sequence, `PIAZZA_RENDER_FUZZ_VERBOSE=1` to print each refusal). A file that does not load fails with an error naming it; one that loads
//! renders with no panic, no error and no validation error. See tests/data/render-fuzz/README.md.

use piazza::app::headless::{load_scene, render_headless, HeadlessDesc};
use piazza::testing::data::data_file;
use piazza::testing::golden::output_dir;
use piazza::testing::Lcg;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

/// Mutated cases per `make test`: each is a Vulkan context, a renderer and two frames.
const DEFAULT_CASES: u32 = 12;
const SIZE: (u32, u32) = (64, 48);

#[derive(Debug, PartialEq)]
enum Outcome {
    Rendered,
    /// Did not load, with this error (which names the file).
    Refused(String),
}

fn desc(scene: &Path) -> HeadlessDesc {
    HeadlessDesc::new(scene, SIZE)
}

/// Loads and renders `path` as `piazza render` does; `Err` is the failure to report.
fn render(path: &Path) -> Result<Outcome, String> {
    let run = || -> Result<Outcome, String> {
        if let Err(e) = load_scene(path, None, 0.0) {
            let text = format!("{e:#}");
            let name = path.file_name().unwrap_or_default().to_string_lossy();
            return if text.contains(name.as_ref()) {
                Ok(Outcome::Refused(text))
            } else {
                Err(format!("the load error does not name the file: {text}"))
            };
        }
        let result = render_headless(&desc(path)).map_err(|e| format!("rendering failed: {e:#}"))?;
        let counts = result.validation.ok_or("no validation counts: the layer was not on")?;
        if counts.errors() > 0 {
            return Err(format!("{} validation error(s):\n{}", counts.errors(), counts.error_report()));
        }
        Ok(Outcome::Rendered)
    };
    match catch_unwind(AssertUnwindSafe(run)) {
        Ok(result) => result,
        Err(panic) => {
            let message = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Err(format!("panicked: {message}"))
        }
    }
}

fn files(dir: &str, keep: impl Fn(&Path) -> bool) -> Vec<PathBuf> {
    let dir = data_file(format!("render-fuzz/{dir}"));
    let mut files: Vec<PathBuf> =
        std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.path()).filter(|p| keep(p)).collect();
    files.sort();
    assert!(!files.is_empty(), "{}: no inputs", dir.display());
    files
}

fn is_input(p: &Path) -> bool {
    p.extension().is_some_and(|e| e == "jsonc" || e == "gltf" || e == "obj")
}

/// The byte ranges of the numbers in `text` outside strings and `//` comments.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let (mut spans, mut i, mut in_string) = (Vec::new(), 0, false);
    while i < bytes.len() {
        let c = bytes[i];
        if in_string {
            in_string = c != b'"';
            i += if c == b'\\' { 2 } else { 1 };
        } else if c == b'"' {
            in_string = true;
            i += 1;
        } else if c == b'/' && bytes.get(i + 1) == Some(&b'/') {
            while i < bytes.len() && bytes[i] != b'\n' {
                i += 1;
            }
        } else if c == b'-' || c.is_ascii_digit() {
            let start = i;
            i += 1;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || b".eE+-".contains(&bytes[i])) {
                i += 1;
            }
            if text[start..i].parse::<f64>().is_ok() {
                spans.push((start, i));
            }
        } else {
            i += 1;
        }
    }
    spans
}

/// One to three numbers of `text` scaled by a power of ten (1e-9 to 1e9), negated or zeroed; or,
/// one case in eight, a line deleted. Returns the new text and what was done.
fn mutate(text: &str, rng: &mut Lcg) -> (String, String) {
    let mut text = text.to_string();
    if rng.below(8) == 0 {
        let lines: Vec<&str> = text.lines().collect();
        let at = rng.below(lines.len() as u32) as usize;
        let what = format!("deleted line {}", at + 1);
        let kept: Vec<&str> = lines.iter().enumerate().filter(|(i, _)| *i != at).map(|(_, l)| *l).collect();
        return (kept.join("\n"), what);
    }
    let mut done = Vec::new();
    for _ in 0..1 + rng.below(3) {
        let spans = numbers(&text);
        if spans.is_empty() {
            break;
        }
        let (start, end) = spans[rng.below(spans.len() as u32) as usize];
        let value: f64 = text[start..end].parse().unwrap_or(0.0);
        let new = match rng.below(6) {
            0 => -value,
            1 => 0.0,
            _ => {
                let power = rng.below(19) as i32 - 9;
                value * 10f64.powi(if power == 0 { 9 } else { power }) + if value == 0.0 { 1e-3 } else { 0.0 }
            }
        };
        // An integer stays one where it can (glTF indices and byte counts are integers).
        let integer = !text[start..end].contains(['.', 'e', 'E']);
        let new = if integer && new.fract() == 0.0 && new.abs() < 1e15 { format!("{new}") } else { format!("{new:e}") };
        done.push(format!("{} -> {new} at byte {start}", &text[start..end]));
        text.replace_range(start..end, &new);
    }
    (text, done.join(", "))
}

/// Keeps a failing input where the test output goes, for a person to look at and to add to
/// `crashes/` once fixed.
fn keep_failure(name: &str, text: &str) -> PathBuf {
    let dir = output_dir().join("render-fuzz");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn every_input_that_once_crashed_renders_or_is_refused_cleanly() {
    let mut failures = Vec::new();
    let crashes = files("crashes", is_input);
    for path in &crashes {
        match render(path) {
            Ok(outcome) => println!("{}: {outcome:?}", path.display()),
            Err(e) => failures.push(format!("{}: {e}", path.display())),
        }
    }
    piazza::testing::report(&format!("render fuzz: {} regression inputs rendered", crashes.len()));
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn every_seed_renders_as_it_is() {
    let seeds = files("seeds", is_input);
    for path in &seeds {
        assert_eq!(render(path), Ok(Outcome::Rendered), "{}", path.display());
    }
    piazza::testing::report(&format!("render fuzz: {} seeds rendered", seeds.len()));
}

#[test]
fn mutated_scenes_and_models_render_or_are_refused_cleanly() {
    let cases: u32 =
        std::env::var("PIAZZA_RENDER_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(DEFAULT_CASES);
    let seed: u64 = std::env::var("PIAZZA_RENDER_FUZZ_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(37);
    let seeds = files("seeds", is_input);
    let mut rng = Lcg(seed);
    let work = std::env::temp_dir().join(format!("piazza-render-fuzz-{}", std::process::id()));
    let (mut rendered, mut refused, mut failures) = (0, 0, Vec::new());
    for case in 0..cases {
        let source = &seeds[rng.below(seeds.len() as u32) as usize];
        let original = std::fs::read_to_string(source).unwrap();
        let (text, what) = mutate(&original, &mut rng);
        // Beside a copy of the seed's folder, so the files it names (Box0.bin) are found.
        std::fs::create_dir_all(&work).unwrap();
        for sibling in std::fs::read_dir(source.parent().unwrap()).unwrap().flatten() {
            std::fs::copy(sibling.path(), work.join(sibling.file_name())).unwrap();
        }
        let name = format!("case{case}-{}", source.file_name().unwrap().to_string_lossy());
        let path = work.join(&name);
        std::fs::write(&path, &text).unwrap();
        match render(&path) {
            Ok(Outcome::Rendered) => rendered += 1,
            Ok(Outcome::Refused(e)) => {
                refused += 1;
                if std::env::var_os("PIAZZA_RENDER_FUZZ_VERBOSE").is_some() {
                    println!("case {case} ({what} in {}): refused: {e}", source.display());
                }
            }
            Err(e) => {
                let kept = keep_failure(&name, &text);
                failures.push(format!(
                    "case {case} ({what} in {}): {e}\n  kept at {}",
                    source.display(),
                    kept.display()
                ));
            }
        }
    }
    std::fs::remove_dir_all(&work).ok();
    piazza::testing::report(&format!(
        "render fuzz: {cases} mutated cases (seed {seed}): {rendered} rendered, {refused} refused with an error, {} failed",
        failures.len()
    ));
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    assert_eq!(rendered + refused, cases);
    assert!(rendered > 0, "no mutated case rendered: the mutations only break the files");
}

#[test]
fn the_mutator_changes_numbers_outside_strings_and_comments() {
    let text = "// 1 2 3\n{ \"a1\": 2, \"b\": [-0.5, 1e3] }";
    let spans: Vec<&str> = numbers(text).iter().map(|&(s, e)| &text[s..e]).collect();
    assert_eq!(spans, ["2", "-0.5", "1e3"]);
    let mut rng = Lcg(1);
    let changed = (0..20).filter(|_| mutate(text, &mut rng).0 != text).count();
    assert!(changed >= 18, "{changed} of 20 mutations changed the text");
}
