//! Hardening: the CLI never overwrites or loses a user's files, and a failed render leaves no
//! partial image behind.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("piazza-harden-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn render_to(out: &Path, scene: &str) -> Output {
    Command::new(env!("CARGO_BIN_EXE_piazza"))
        .args(["render", "--size", "32x18", "-o"])
        .arg(out)
        .arg(scene)
        .output()
        .unwrap()
}

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/post.jsonc");

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

#[test]
fn bad_sizes_are_usage_errors() {
    for size in ["0x0", "99999x99999", "abc", "16x", "-4x4"] {
        let run =
            Command::new(env!("CARGO_BIN_EXE_piazza")).args(["render", &format!("--size={size}")]).output().unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{size}: {stderr}");
        assert!(stderr.contains("WIDTHxHEIGHT"), "{size}: {stderr}");
    }
}

#[test]
fn output_into_a_missing_folder_names_it_and_creates_nothing() {
    let dir = scratch("missing");
    let out = dir.join("no/such/folder/x.png");
    let run = render_to(&out, SCENE);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert!(stderr.contains(&format!("folder {} does not exist", dir.join("no/such/folder").display())), "{stderr}");
    assert!(files_in(&dir).is_empty(), "{:?}", files_in(&dir));
}

#[test]
fn output_onto_a_folder_is_refused_and_the_folder_is_untouched() {
    let dir = scratch("isdir");
    let target = dir.join("render.png");
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("keep.txt"), b"mine").unwrap();
    let run = render_to(&target, SCENE);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert!(stderr.contains("is a folder, not a file name"), "{stderr}");
    assert_eq!(files_in(&dir), ["render.png"], "no temporary file left behind");
    assert_eq!(std::fs::read(target.join("keep.txt")).unwrap(), b"mine");
}

/// Runs `cmd` with `dir` made read-only for it. Not root: the folder's permission bits do it. Root
/// ignores those, so `dir` is bind-mounted over itself read-only inside a private mount namespace
/// (`unshare --mount`), which only that process sees; a read-only mount refuses root too.
/// Returns the output and the error the write must meet; `Err` says why neither is possible here.
fn run_with_read_only(dir: &Path, cmd: &mut Command) -> Result<(Output, &'static str), String> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o555)).unwrap();
    let probe = dir.join("probe");
    let writable = std::fs::write(&probe, b"").is_ok();
    let _ = std::fs::remove_file(&probe);
    if !writable {
        let out = cmd.output().unwrap();
        std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o755)).unwrap();
        return Ok((out, "Permission denied (os error 13)"));
    }
    std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o755)).unwrap();
    // Exit 97 from the shell means the mount was refused; the probe write must then fail.
    let script = r#"mount --bind "$0" "$0" && mount -o remount,bind,ro "$0" || exit 97
if touch "$0/probe" 2>/dev/null; then exit 98; fi
exec "$@""#;
    let mut wrapped = Command::new("unshare");
    wrapped.args(["--mount", "--propagation", "private", "sh", "-c", script]).arg(dir);
    wrapped.arg(cmd.get_program()).args(cmd.get_args());
    wrapped.envs(cmd.get_envs().filter_map(|(k, v)| Some((k, v?))));
    let out = wrapped.output().map_err(|e| format!("running as root and no unshare(1): {e}"))?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    match out.status.code() {
        Some(97) => Err(format!("running as root and a read-only bind mount is not permitted here: {stderr}")),
        Some(98) => panic!("the read-only bind mount still took a write"),
        Some(1) if stderr.starts_with("unshare:") => Err(format!("running as root and unshare failed: {stderr}")),
        _ => Ok((out, "Read-only file system (os error 30)")),
    }
}

#[test]
fn output_into_a_read_only_folder_fails_with_the_reason_and_leaves_nothing() {
    let dir = scratch("readonly");
    let ro = dir.join("ro");
    std::fs::create_dir(&ro).unwrap();
    let out = ro.join("x.png");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_piazza"));
    cmd.args(["render", "--size", "32x18", "-o"]).arg(&out).arg(SCENE);
    // No way to make a read-only folder is a failure, not a pass: the test must be able to fail.
    let (run, reason) = run_with_read_only(&ro, &mut cmd).unwrap_or_else(|why| panic!("cannot run this test: {why}"));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    // The message names the file and the reason, and is the last thing printed.
    let last = stderr.lines().last().unwrap_or_default();
    assert_eq!(last, format!("piazza: writing {}: {reason}", out.display()), "{stderr}");
    println!("{last}");
    assert!(files_in(&ro).is_empty(), "{:?}", files_in(&ro));
    assert_eq!(files_in(&dir), ["ro"]);
}

#[test]
fn a_failed_render_leaves_the_users_file_as_it_was() {
    let dir = scratch("failed");
    let out = dir.join("mine.png");
    std::fs::write(&out, b"the user's own picture").unwrap();
    let scene = dir.join("broken.jsonc");
    std::fs::write(&scene, "{ \"objects\": [ { \"mesh\": \"missing.obj\" } ] }").unwrap();
    let run = render_to(&out, scene.to_str().unwrap());
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert!(stderr.contains("missing.obj"), "{stderr}");
    assert_eq!(std::fs::read(&out).unwrap(), b"the user's own picture");
    assert_eq!(files_in(&dir), ["broken.jsonc", "mine.png"]);
}

#[test]
fn a_named_output_is_replaced_whole_and_no_temporary_file_remains() {
    let dir = scratch("replace");
    let out = dir.join("x.png");
    std::fs::write(&out, b"old").unwrap();
    let run = render_to(&out, SCENE);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert_eq!(image::image_dimensions(&out).unwrap(), (32, 18));
    assert_eq!(files_in(&dir), ["x.png"]);
}
