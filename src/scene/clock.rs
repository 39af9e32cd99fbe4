//! Scene time: fixed 1/60 s steps from 0, so the state at a given time never depends on the
//! frame rate and `render --time T` is reproducible.

/// The length of one step, seconds.
pub const STEP: f32 = 1.0 / 60.0;
pub const STEPS_PER_SECOND: u64 = 60;

/// How many steps it takes to reach `seconds` (rounded to the nearest step; negative is 0).
pub fn steps_for(seconds: f64) -> u64 {
    if seconds.is_finite() && seconds > 0.0 {
        (seconds * STEPS_PER_SECOND as f64).round() as u64
    } else {
        0
    }
}

/// Time in seconds after `steps` steps, computed from the count (not summed), so no drift.
pub fn time_at(steps: u64) -> f64 {
    steps as f64 / STEPS_PER_SECOND as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_round_trip_without_drift() {
        assert_eq!(steps_for(2.5), 150);
        assert_eq!(time_at(150), 2.5);
        assert_eq!(steps_for(-1.0), 0);
        assert_eq!(steps_for(f64::NAN), 0);
        assert_eq!(time_at(60 * 3600), 3600.0);
    }
}
