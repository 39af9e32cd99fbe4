//! CPU spans of one frame: the steps the renderer takes on the CPU, measured with std's
//! monotonic clock, which the trace also places the GPU spans on.

use std::time::Instant;

/// One CPU step of a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct CpuSpan {
    /// `begin`, `prepare` (culling, sorting, light and object lists), `upload`, `record`,
    /// `submit`, `wait` (the fence), `timings` (reading the queries).
    pub name: &'static str,
    /// Milliseconds from [`CpuTimeline::start`].
    pub start_ms: f64,
    pub ms: f64,
}

/// The CPU side of one frame: when it began and its steps in order.
#[derive(Clone, Debug)]
pub struct CpuTimeline {
    pub start: Instant,
    pub spans: Vec<CpuSpan>,
    /// The end of the last span (where the next [`CpuTimeline::lap`] starts).
    mark: Instant,
}

impl CpuTimeline {
    pub fn start() -> CpuTimeline {
        let now = Instant::now();
        CpuTimeline { start: now, spans: Vec::new(), mark: now }
    }

    /// Closes the span `name`, from the end of the previous one (or the start) to now.
    pub fn lap(&mut self, name: &'static str) {
        let from = self.mark;
        self.span_since(name, from);
    }

    /// Records the span `name` from `from` to now (a step that does not follow the last one).
    pub fn span_since(&mut self, name: &'static str, from: Instant) {
        let now = Instant::now();
        let start_ms = from.saturating_duration_since(self.start).as_secs_f64() * 1e3;
        self.spans.push(CpuSpan { name, start_ms, ms: now.saturating_duration_since(from).as_secs_f64() * 1e3 });
        self.mark = now;
    }

    /// Milliseconds spent in steps named `name` (0 if there were none).
    pub fn ms(&self, name: &str) -> f64 {
        self.spans.iter().filter(|s| s.name == name).map(|s| s.ms).sum()
    }

    /// The first span named `name`.
    pub fn span(&self, name: &str) -> Option<&CpuSpan> {
        self.spans.iter().find(|s| s.name == name)
    }

    /// Milliseconds from the start to the end of the last span: the frame's wall time.
    pub fn end_ms(&self) -> f64 {
        self.spans.iter().map(|s| s.start_ms + s.ms).fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn laps_follow_each_other_and_the_frame_ends_at_the_last_span() {
        let mut t = CpuTimeline::start();
        std::thread::sleep(Duration::from_millis(2));
        t.lap("prepare");
        let waited = Instant::now();
        std::thread::sleep(Duration::from_millis(1));
        t.span_since("wait", waited);
        t.lap("timings");
        let [prepare, wait, timings] = &t.spans[..] else { panic!("{:?}", t.spans) };
        assert_eq!(prepare.start_ms, 0.0);
        assert!(prepare.ms >= 2.0, "{prepare:?}");
        assert!(wait.start_ms >= prepare.start_ms + prepare.ms && wait.ms >= 1.0, "{wait:?}");
        assert!((timings.start_ms - (wait.start_ms + wait.ms)).abs() < 1e-3, "{timings:?}");
        assert_eq!(t.end_ms(), timings.start_ms + timings.ms);
        assert_eq!(t.ms("wait"), wait.ms);
        assert_eq!(t.ms("none"), 0.0);
    }
}
