//! Dynamic resolution: the viewer's controller that picks the render scale from the GPU's frame
//! times so the frame rate holds a target, and gives the resolution back once the view is still.
//!
//! The shape follows the engines' heuristics (Unreal's dynamic resolution, Filament's
//! `DynamicResolutionOptions`): the cost of a frame is taken as proportional to the pixels it
//! shades, the controller looks at a short history of frames rendered at the current scale (the
//! median, so one hitch does not move it), drops at once when over budget and climbs only with
//! headroom to spare, in quantised steps, so the targets are not made again every frame. On a
//! still view the frame rate no longer matters (TAA accumulates the same picture), so the scale
//! climbs back to 1 a step at a time; the first moving frame returns to the budget's scale.

use std::collections::VecDeque;

use crate::render::MIN_RENDER_SCALE;

/// The frame rate a CPU device (lavapipe) holds by default: interactive, at a scale the demo
/// can reach there.
pub const CPU_DEVICE_TARGET_FPS: f64 = 15.0;
/// The scale moves in steps of this (per axis): each change remakes the render targets.
pub const SCALE_STEP: f32 = 0.05;
/// Frames at one scale the controller waits for before judging it (the report lags the frame
/// in flight, and the first frame at a new size pays for its targets).
const SETTLE_FRAMES: usize = 2;
/// Frames whose median it judges the scale by.
const WINDOW: usize = 6;
/// Over this fraction of the budget, the scale drops.
const DROP_ABOVE: f64 = 1.0;
/// The scale climbs only to where the predicted cost stays under this fraction of the budget.
const CLIMB_BELOW: f64 = 0.85;
/// The most it climbs in one change (it may drop any amount at once).
const MAX_CLIMB: f32 = 2.0 * SCALE_STEP;
/// Still frames before the scale starts climbing back to 1.
const STILL_FRAMES: u32 = 4;

/// The render scale the viewer asks for, frame by frame.
#[derive(Clone, Debug)]
pub struct DynamicResolution {
    budget_ms: f64,
    scale: f32,
    /// GPU milliseconds of the frames rendered at `scale`, newest last.
    samples: VecDeque<f64>,
    /// Reports still to skip at this scale before its samples count.
    settling: usize,
    /// The scale the budget asked for, kept while a still view climbs past it.
    budget_scale: f32,
    /// Consecutive frames in which nothing on screen moved.
    still_frames: u32,
}

impl DynamicResolution {
    /// A controller that holds `target_fps` frames a second, starting at full resolution.
    pub fn new(target_fps: f64) -> DynamicResolution {
        DynamicResolution {
            budget_ms: 1e3 / target_fps.max(1e-3),
            scale: 1.0,
            samples: VecDeque::with_capacity(WINDOW),
            settling: SETTLE_FRAMES,
            budget_scale: 1.0,
            still_frames: 0,
        }
    }

    /// The render scale for the next frame.
    pub fn scale(&self) -> f32 {
        self.scale
    }

    /// The GPU time a frame may take, milliseconds.
    pub fn budget_ms(&self) -> f64 {
        self.budget_ms
    }

    /// A new frame rate to hold, from the next frame on (the panel's slider).
    pub fn set_target_fps(&mut self, fps: f64) {
        self.budget_ms = 1e3 / fps.max(1e-3);
        self.samples.clear();
    }

    /// Whether the scale is above the budget's because the view is still.
    pub fn refining(&self) -> bool {
        self.scale > self.budget_scale
    }

    /// Takes the GPU time of a finished frame rendered at `rendered_at`, and whether the frame
    /// about to be drawn moves (camera or objects); returns the scale to render it at.
    pub fn update(&mut self, gpu_ms: f64, rendered_at: f32, moving: bool) -> f32 {
        self.still_frames = if moving { 0 } else { self.still_frames.saturating_add(1) };
        if moving && self.refining() {
            // Back to what the budget affords; what a still view measured says nothing of it.
            self.settle_at(self.budget_scale);
            return self.scale;
        }
        if (rendered_at - self.scale).abs() < 1e-4 && gpu_ms.is_finite() && gpu_ms > 0.0 {
            if self.settling > 0 {
                self.settling -= 1;
            } else {
                if self.samples.len() == WINDOW {
                    self.samples.pop_front();
                }
                self.samples.push_back(gpu_ms);
            }
        }
        if self.still_frames >= STILL_FRAMES {
            if self.scale < 1.0 && self.samples.len() >= SETTLE_FRAMES {
                self.move_to(self.scale + SCALE_STEP); // the budget's scale stays
            }
            return self.scale;
        }
        if let Some(next) = self.judge() {
            self.settle_at(next);
        }
        self.scale
    }

    /// The scale the samples ask for, if it differs from the current one.
    fn judge(&self) -> Option<f32> {
        let median = median(&self.samples)?;
        // Cost taken as proportional to the pixels shaded: the scale that fits is
        // sqrt(budget / cost) times this one. Fixed costs make this optimistic when it climbs,
        // hence the headroom, and the drop repeats until the frame fits.
        let fits = |fraction: f64| self.scale * (self.budget_ms * fraction / median).sqrt() as f32;
        if median > self.budget_ms * DROP_ABOVE {
            if self.scale <= MIN_RENDER_SCALE {
                return None;
            }
            let next = quantise_down(fits(CLIMB_BELOW)).min(self.scale - SCALE_STEP);
            return Some(next.max(MIN_RENDER_SCALE));
        }
        if self.samples.len() < WINDOW || self.scale >= 1.0 {
            return None;
        }
        let next = quantise_down(fits(CLIMB_BELOW)).min(self.scale + MAX_CLIMB).min(1.0);
        (next > self.scale + 1e-4).then_some(next)
    }

    /// Renders at `scale` from the next frame, judging it afresh.
    fn move_to(&mut self, scale: f32) {
        let scale = scale.clamp(MIN_RENDER_SCALE, 1.0);
        if (scale - self.scale).abs() > 1e-4 {
            self.samples.clear();
            self.settling = SETTLE_FRAMES;
        }
        self.scale = scale;
    }

    /// [`Self::move_to`] a scale the budget asked for.
    fn settle_at(&mut self, scale: f32) {
        self.move_to(scale);
        self.budget_scale = self.scale;
    }
}

/// The largest step of the scale grid at or below `scale`.
fn quantise_down(scale: f32) -> f32 {
    ((scale / SCALE_STEP + 1e-3).floor() * SCALE_STEP).clamp(MIN_RENDER_SCALE, 1.0)
}

fn median(samples: &VecDeque<f64>) -> Option<f64> {
    if samples.is_empty() {
        return None;
    }
    let mut sorted: Vec<f64> = samples.iter().copied().collect();
    sorted.sort_by(f64::total_cmp);
    Some(sorted[sorted.len() / 2])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic GPU: a fixed cost plus a cost per shaded pixel, and a noisy frame now and then.
    struct SyntheticGpu {
        fixed_ms: f64,
        full_res_pixel_ms: f64,
        frame: u64,
    }

    impl SyntheticGpu {
        fn frame_ms(&mut self, scale: f32) -> f64 {
            self.frame += 1;
            let hitch = if self.frame % 17 == 0 { 3.0 } else { 1.0 };
            (self.fixed_ms + self.full_res_pixel_ms * f64::from(scale * scale)) * hitch
        }
    }

    /// Runs `frames` frames through the controller, the report arriving one frame late as the
    /// viewer's does; returns the scale of every frame.
    fn run(control: &mut DynamicResolution, gpu: &mut SyntheticGpu, frames: usize, moving: bool) -> Vec<f32> {
        let mut in_flight: Option<(f64, f32)> = None;
        let mut scales = Vec::new();
        for _ in 0..frames {
            let scale = match in_flight {
                Some((ms, at)) => control.update(ms, at, moving),
                None => control.scale(),
            };
            in_flight = Some((gpu.frame_ms(scale), scale));
            scales.push(scale);
        }
        scales
    }

    #[test]
    fn an_expensive_frame_settles_on_the_largest_grid_scale_within_budget() {
        // 4 ms fixed + 200 ms for every full-resolution pixel: at 15 fps (66.7 ms) the scale
        // that fits is sqrt(62.7 / 200) = 0.56; with the 0.85 headroom to climb, 0.50 or 0.55.
        let mut control = DynamicResolution::new(15.0);
        let mut gpu = SyntheticGpu { fixed_ms: 4.0, full_res_pixel_ms: 200.0, frame: 0 };
        let scales = run(&mut control, &mut gpu, 200, true);
        let settled = &scales[100..];
        for s in settled {
            let cost = 4.0 + 200.0 * f64::from(s * s);
            assert!(cost <= control.budget_ms(), "scale {s} costs {cost:.1} ms, over the budget");
            assert!(*s >= 0.5 - 1e-4, "scale {s} wastes the budget: 0.50 fits");
        }
        let changes = settled.windows(2).filter(|w| w[0] != w[1]).count();
        assert!(changes <= 2, "the scale oscillates: {changes} changes in 100 frames ({settled:?})");
        for s in &scales {
            let steps = s / SCALE_STEP;
            assert!((steps - steps.round()).abs() < 1e-3, "{s} is not on the grid");
        }
    }

    #[test]
    fn a_cheap_frame_stays_at_full_resolution() {
        let mut control = DynamicResolution::new(15.0);
        let mut gpu = SyntheticGpu { fixed_ms: 2.0, full_res_pixel_ms: 20.0, frame: 0 };
        let scales = run(&mut control, &mut gpu, 100, true);
        assert!(scales.iter().all(|s| *s == 1.0), "{scales:?}");
    }

    #[test]
    fn it_drops_within_a_few_frames_when_the_cost_rises_and_climbs_back_when_it_falls() {
        let mut control = DynamicResolution::new(30.0);
        let mut gpu = SyntheticGpu { fixed_ms: 1.0, full_res_pixel_ms: 20.0, frame: 0 };
        run(&mut control, &mut gpu, 30, true);
        assert_eq!(control.scale(), 1.0);
        // A heavier view: 120 ms at full resolution, sqrt(32.3 / 120) = 0.52 fits.
        gpu.full_res_pixel_ms = 120.0;
        let scales = run(&mut control, &mut gpu, 40, true);
        let first_fit = scales.iter().position(|s| 1.0 + 120.0 * f64::from(s * s) <= control.budget_ms());
        assert!(first_fit.is_some_and(|i| i <= 12), "took too long to fit the budget: {scales:?}");
        gpu.full_res_pixel_ms = 20.0;
        let scales = run(&mut control, &mut gpu, 120, true);
        assert_eq!(scales.last(), Some(&1.0), "did not climb back: {scales:?}");
    }

    #[test]
    fn a_still_view_climbs_to_full_resolution_and_motion_returns_to_the_budget() {
        let mut control = DynamicResolution::new(15.0);
        let mut gpu = SyntheticGpu { fixed_ms: 4.0, full_res_pixel_ms: 200.0, frame: 0 };
        run(&mut control, &mut gpu, 100, true);
        let moving_scale = control.scale();
        assert!(moving_scale < 0.6, "{moving_scale}");
        let still = run(&mut control, &mut gpu, 120, false);
        assert_eq!(still.last(), Some(&1.0), "a still view stayed below full resolution: {still:?}");
        assert!(control.refining());
        let moving = run(&mut control, &mut gpu, 2, true);
        assert_eq!(moving[1], moving_scale, "the first moving frame keeps the still view's scale");
    }

    #[test]
    fn nan_and_stale_reports_do_not_move_it() {
        let mut control = DynamicResolution::new(15.0);
        for _ in 0..50 {
            control.update(f64::NAN, 1.0, true);
            control.update(500.0, 0.5, true); // rendered at another scale: not this one's cost
            control.update(0.0, 1.0, true);
        }
        assert_eq!(control.scale(), 1.0);
    }

    #[test]
    fn the_grid_rounds_down_and_stays_within_the_scale_range() {
        assert!((quantise_down(0.57) - 0.55).abs() < 1e-6);
        assert!((quantise_down(0.55) - 0.55).abs() < 1e-6);
        assert_eq!(quantise_down(0.01), MIN_RENDER_SCALE);
        assert_eq!(quantise_down(3.0), 1.0);
    }
}
