//! Where `piazza render` writes: the user's `-o` path as given, or `<scene>.png` in the current
//! folder without ever overwriting a file that is already there.

use std::path::{Path, PathBuf};

/// `dir/<stem>.png`, or `dir/<stem>-1.png`, `-2`, ... : the first name not taken.
pub fn free_output_path(dir: &Path, stem: &str) -> PathBuf {
    let first = dir.join(format!("{stem}.png"));
    if !first.exists() {
        return first;
    }
    (1..).map(|i| dir.join(format!("{stem}-{i}.png"))).find(|p| !p.exists()).unwrap_or(first)
}

/// The file stem a scene's renders are named after (`scenes/piazza.jsonc` -> `piazza`).
pub fn scene_stem(scene: &Path) -> String {
    scene
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "piazza".into())
}

/// Writes `rgba` (8-bit sRGB) as a PNG through a temporary file and a rename, so a failed or
/// interrupted write never leaves a truncated image where the user expects one.
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> anyhow::Result<()> {
    use anyhow::Context as _;
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !dir.is_dir() {
        anyhow::bail!("{}: folder {} does not exist", path.display(), dir.display());
    }
    if path.is_dir() {
        anyhow::bail!("{}: is a folder, not a file name", path.display());
    }
    let tmp = dir.join(format!(".{}.partial", path.file_name().map(|n| n.to_string_lossy()).unwrap_or_default()));
    let written = image::save_buffer_with_format(
        &tmp,
        rgba,
        width,
        height,
        image::ExtendedColorType::Rgba8,
        image::ImageFormat::Png,
    )
    .with_context(|| format!("writing {}", path.display()))
    .and_then(|()| {
        std::fs::rename(&tmp, path).with_context(|| format!("moving the image into place at {}", path.display()))
    });
    if written.is_err() {
        // Whatever part of the temporary file was written is no use to anyone.
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// Parses `--size WxH` (`1280x720`).
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(|| format!("expected WIDTHxHEIGHT like 1280x720, found {s:?}"))?;
    let parse = |v: &str| v.trim().parse::<u32>().ok().filter(|&n| (1..=16384).contains(&n));
    match (parse(w), parse(h)) {
        (Some(w), Some(h)) => Ok((w, h)),
        _ => Err(format!("expected WIDTHxHEIGHT with each side 1..=16384, found {s:?}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn never_picks_a_name_that_exists() {
        let dir = std::env::temp_dir().join(format!("piazza-output-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        assert_eq!(free_output_path(&dir, "demo"), dir.join("demo.png"));
        std::fs::write(dir.join("demo.png"), b"mine").unwrap();
        std::fs::write(dir.join("demo-1.png"), b"mine too").unwrap();
        assert_eq!(free_output_path(&dir, "demo"), dir.join("demo-2.png"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn size_parses_and_rejects_nonsense() {
        assert_eq!(parse_size("320x180"), Ok((320, 180)));
        assert!(parse_size("320").is_err());
        assert!(parse_size("0x180").is_err());
        assert!(parse_size("axb").is_err());
        assert!(parse_size("99999x10").is_err());
    }

    #[test]
    fn scene_stem_names_renders_after_the_scene() {
        assert_eq!(scene_stem(Path::new("scenes/piazza.jsonc")), "piazza");
        assert_eq!(scene_stem(Path::new("")), "piazza");
    }
}
