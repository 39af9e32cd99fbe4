//! `piazza profile-diff`: two real `profile --json` reports of one scene compared (a run
//! against itself is no regression), a report with one pass made slower fails, and a broken
//! file is named with its line.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn piazza(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_piazza")).args(args).output().expect("running piazza");
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    (out.status.success(), text)
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("piazza-profile-diff-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_profile_against_itself_is_no_regression_and_a_slower_pass_is_one() {
    let dir = scratch("real");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/ssao.jsonc");
    let out = Command::new(env!("CARGO_BIN_EXE_piazza"))
        .args(["profile", scene.to_str().unwrap(), "--size", "96x54", "--frames", "6", "--warmup", "1", "--json"])
        .output()
        .expect("profiling");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let base = dir.join("base.json");
    std::fs::write(&base, &out.stdout).unwrap();
    let (ok, text) = piazza(&["profile-diff", base.to_str().unwrap(), base.to_str().unwrap()]);
    assert!(ok, "{text}");
    for pass in ["frame", "ssao", "ssao/blur", "lighting"] {
        let line = text.lines().find(|l| l.split_whitespace().next() == Some(pass)).unwrap_or_else(|| panic!("{text}"));
        assert!(line.ends_with("within spread") && line.contains("+0.0%"), "{line}");
    }
    // The same report with lighting three times as slow (and its p95 with it).
    let mut slower: Value = serde_json::from_slice(&out.stdout).unwrap();
    let lighting = slower["passes"].as_array_mut().unwrap().iter_mut().find(|p| p["name"] == "lighting").unwrap();
    for key in ["median_ms", "p95_ms", "max_ms"] {
        lighting[key] = Value::from(lighting[key].as_f64().unwrap() * 3.0 + 1.0);
    }
    let new = dir.join("new.json");
    std::fs::write(&new, serde_json::to_string(&slower).unwrap()).unwrap();
    let (ok, text) = piazza(&["profile-diff", base.to_str().unwrap(), new.to_str().unwrap(), "--threshold", "10"]);
    assert!(!ok, "a regression must fail: {text}");
    assert!(text.lines().any(|l| l.starts_with("lighting") && l.ends_with("REGRESSION")), "{text}");
    assert!(text.contains("regressed past 10%: lighting"), "{text}");
    // Read the other way round it is faster: no regression.
    let (ok, text) = piazza(&["profile-diff", new.to_str().unwrap(), base.to_str().unwrap()]);
    assert!(ok && text.lines().any(|l| l.starts_with("lighting") && l.ends_with("faster")), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_broken_report_is_named_with_its_line_and_column() {
    let dir = scratch("broken");
    let broken = dir.join("broken.json");
    std::fs::write(&broken, "{\n  \"passes\": [\n    {\"name\": \"shadow\",,}\n  ]\n}\n").unwrap();
    let (ok, text) = piazza(&["profile-diff", broken.to_str().unwrap(), broken.to_str().unwrap()]);
    assert!(!ok, "{text}");
    assert!(text.contains(&format!("{}:3:", broken.display())) && text.contains("not JSON"), "{text}");
    let missing = dir.join("missing.json");
    let (ok, text) = piazza(&["profile-diff", missing.to_str().unwrap(), broken.to_str().unwrap()]);
    assert!(!ok && text.contains("missing.json: cannot read"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}
