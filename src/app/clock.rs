//! Scene time in the viewer: wall-clock seconds that can be paused and resumed (P), starting
//! from `--time`. The scene itself advances in fixed steps to whatever this says.

use std::time::Instant;

#[derive(Clone, Copy, Debug)]
pub struct SceneClock {
    /// Seconds accumulated up to `running_since` (or up to the pause).
    base: f64,
    running_since: Option<Instant>,
}

impl SceneClock {
    pub fn new(start_seconds: f64, paused: bool, now: Instant) -> SceneClock {
        SceneClock { base: start_seconds.max(0.0), running_since: (!paused).then_some(now) }
    }

    pub fn seconds(&self, now: Instant) -> f64 {
        self.base + self.running_since.map_or(0.0, |s| now.saturating_duration_since(s).as_secs_f64())
    }

    pub fn paused(&self) -> bool {
        self.running_since.is_none()
    }

    /// Pauses a running clock, resumes a paused one.
    pub fn toggle(&mut self, now: Instant) {
        match self.running_since {
            Some(_) => {
                self.base = self.seconds(now);
                self.running_since = None;
            }
            None => self.running_since = Some(now),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn paused_time_stands_still_and_resumes_where_it_stopped() {
        let t0 = Instant::now();
        let at = |s: f64| t0 + Duration::from_secs_f64(s);
        let mut clock = SceneClock::new(2.0, false, t0);
        assert!((clock.seconds(at(1.0)) - 3.0).abs() < 1e-9);
        clock.toggle(at(1.0));
        assert!(clock.paused());
        assert!((clock.seconds(at(5.0)) - 3.0).abs() < 1e-9);
        clock.toggle(at(5.0));
        assert!((clock.seconds(at(6.5)) - 4.5).abs() < 1e-9);
    }

    #[test]
    fn a_clock_started_paused_shows_its_start_time() {
        let t0 = Instant::now();
        let clock = SceneClock::new(1.5, true, t0);
        assert_eq!(clock.seconds(t0 + Duration::from_secs(10)), 1.5);
    }
}
