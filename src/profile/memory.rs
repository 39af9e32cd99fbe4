//! Process memory after each frame (`piazza profile --memory`): the resident set now (`VmRSS`)
//! and its peak so far (`VmHWM`), read from `/proc/self/status`, so a long run shows whether
//! memory stays bounded. Linux only; elsewhere there are no samples.

/// Resident memory after a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct MemorySample {
    /// Frames rendered so far, warm-up frames included; 0 is after the scene was uploaded,
    /// before the first frame.
    pub frame: usize,
    /// Resident set size now (`VmRSS`), KiB.
    pub rss_kib: u64,
    /// The largest resident set so far (`VmHWM`), KiB.
    pub peak_rss_kib: u64,
}

/// `(VmRSS, VmHWM)` in KiB from the text of `/proc/<pid>/status`.
pub fn parse_status(status: &str) -> Option<(u64, u64)> {
    let field = |name: &str| {
        status.lines().find_map(|l| l.strip_prefix(name)).and_then(|rest| {
            let rest = rest.trim_start_matches(':').trim();
            rest.strip_suffix("kB").unwrap_or(rest).trim().parse::<u64>().ok()
        })
    };
    Some((field("VmRSS")?, field("VmHWM")?))
}

/// This process's memory now, labelled as after `frame` frames; `None` where `/proc` is absent.
pub fn sample(frame: usize) -> Option<MemorySample> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let (rss_kib, peak_rss_kib) = parse_status(&status)?;
    Some(MemorySample { frame, rss_kib, peak_rss_kib })
}

/// The samples worth printing: after upload (frame 0), frames 1, 10, 100, 1000, ... and the last.
pub fn checkpoints(samples: &[MemorySample]) -> Vec<MemorySample> {
    let last = samples.last().map(|s| s.frame);
    let decade = |mut n: usize| {
        while n >= 10 && n % 10 == 0 {
            n /= 10;
        }
        n <= 1
    };
    samples.iter().copied().filter(|s| decade(s.frame) || Some(s.frame) == last).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_resident_and_peak_from_proc_status() {
        let status = "Name:\tpiazza\nVmPeak:\t 9000 kB\nVmHWM:\t  4321 kB\nVmRSS:\t  1234 kB\nThreads:\t3\n";
        assert_eq!(parse_status(status), Some((1234, 4321)));
        assert_eq!(parse_status("Name: x\n"), None);
    }

    #[test]
    fn this_process_has_a_resident_set_no_larger_than_its_peak() {
        if let Some(s) = sample(7) {
            assert_eq!(s.frame, 7);
            assert!(s.rss_kib > 0 && s.rss_kib <= s.peak_rss_kib, "{s:?}");
        }
    }

    #[test]
    fn checkpoints_are_powers_of_ten_and_the_last_frame() {
        let samples: Vec<MemorySample> =
            (0..=1203).map(|frame| MemorySample { frame, rss_kib: 1, peak_rss_kib: 1 }).collect();
        let frames: Vec<usize> = checkpoints(&samples).iter().map(|s| s.frame).collect();
        assert_eq!(frames, [0, 1, 10, 100, 1000, 1203]);
    }
}
