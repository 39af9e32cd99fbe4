//! Viewer screenshots: the renderer's output target (RGBA8 sRGB, the image before it is blitted
//! into the BGRA swapchain) written as `piazza-YYYYMMDD-HHMMSS.png` in the current folder, never
//! over an existing file, or to a path a test names.

use super::output::{free_output_path, write_png};
use crate::render::Renderer;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

/// Where a screenshot goes.
#[derive(Clone, Debug, PartialEq)]
pub enum ShotTarget {
    /// `piazza-<UTC time>.png` in `dir`, or `...-1.png` etc. when taken.
    Timestamped(PathBuf),
    /// Exactly this path (tests and `--screenshot-path`).
    Path(PathBuf),
}

/// `piazza-YYYYMMDD-HHMMSS` for a time (UTC: the standard library has no time zones).
pub fn timestamp_stem(time: SystemTime) -> String {
    let secs = time.duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let (days, rem) = ((secs / 86_400) as i64, secs % 86_400);
    let (y, m, d) = civil_from_days(days);
    format!("piazza-{y:04}{m:02}{d:02}-{:02}{:02}{:02}", rem / 3600, rem / 60 % 60, rem % 60)
}

/// Year, month, day of a count of days since 1970-01-01 (Howard Hinnant's `civil_from_days`).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

/// Reads the output target of the frame just submitted (the readback is queued after it, so it
/// sees the finished frame) and writes it. Returns the path and size written.
pub fn take_screenshot(renderer: &mut Renderer, target: &ShotTarget) -> anyhow::Result<(PathBuf, u32, u32)> {
    let pixels = renderer.read_target("output")?;
    let path = match target {
        ShotTarget::Path(p) => p.clone(),
        ShotTarget::Timestamped(dir) => free_output_path(dir, &timestamp_stem(SystemTime::now())),
    };
    write_png(&path, pixels.width, pixels.height, &pixels.to_srgb8())?;
    Ok((path, pixels.width, pixels.height))
}

/// The folder timestamped screenshots go to: the current one.
pub fn default_dir() -> PathBuf {
    Path::new(".").to_path_buf()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn timestamps_name_the_utc_date_and_time() {
        assert_eq!(timestamp_stem(UNIX_EPOCH), "piazza-19700101-000000");
        // 2024-02-29 13:05:09 UTC, a leap day.
        let t = UNIX_EPOCH + Duration::from_secs(1_709_211_909);
        assert_eq!(timestamp_stem(t), "piazza-20240229-130509");
        let t = UNIX_EPOCH + Duration::from_secs(951_868_799); // 2000-02-29 23:59:59
        assert_eq!(timestamp_stem(t), "piazza-20000229-235959");
    }
}
