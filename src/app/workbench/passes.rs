//! The Passes section: each pass's and sub-pass's GPU time as the median over the last second,
//! and a rolling graph of the last 300 frames (GPU time per top-level pass stacked, CPU time
//! beside it).

use crate::render::FrameReport;
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Frames the graph shows.
pub const GRAPH_FRAMES: usize = 300;
/// The window the medians are taken over.
const MEDIAN_WINDOW: Duration = Duration::from_secs(1);

/// One finished frame's timings.
#[derive(Clone, Debug)]
struct Sample {
    at: Instant,
    /// (full pass name, depth, GPU ms), in recording order.
    passes: Vec<(String, usize, f64)>,
    cpu_ms: f64,
}

#[derive(Default)]
pub struct PassHistory {
    samples: VecDeque<Sample>,
}

impl PassHistory {
    /// Keeps `report` (the renderer's latest finished frame) as of `now`.
    pub fn push(&mut self, report: &FrameReport, now: Instant) {
        let passes = report.passes.iter().map(|p| (p.name.clone(), p.depth, p.ms)).collect();
        self.samples.push_back(Sample { at: now, passes, cpu_ms: report.cpu_record_ms });
        while self.samples.len() > GRAPH_FRAMES {
            self.samples.pop_front();
        }
    }

    /// (name, depth, median GPU ms over the last second) of every pass of the latest frame.
    pub fn medians(&self, now: Instant) -> Vec<(String, usize, f64)> {
        let Some(latest) = self.samples.back() else { return Vec::new() };
        let recent: Vec<&Sample> = self.samples.iter().filter(|s| now.duration_since(s.at) <= MEDIAN_WINDOW).collect();
        latest
            .passes
            .iter()
            .map(|(name, depth, _)| {
                let times: Vec<f64> =
                    recent.iter().filter_map(|s| s.passes.iter().find(|p| &p.0 == name).map(|p| p.2)).collect();
                (name.clone(), *depth, median(times))
            })
            .collect()
    }

    /// The median CPU recording time over the last second.
    pub fn cpu_median(&self, now: Instant) -> f64 {
        median(self.samples.iter().filter(|s| now.duration_since(s.at) <= MEDIAN_WINDOW).map(|s| s.cpu_ms).collect())
    }

    /// The table and the graph.
    pub fn ui(&self, ui: &mut egui::Ui, now: Instant, panel_cpu_ms: f64) {
        let medians = self.medians(now);
        egui::Grid::new("pass times").num_columns(2).striped(true).show(ui, |ui| {
            for (name, depth, ms) in &medians {
                let leaf = name.rsplit('/').next().unwrap_or(name);
                ui.label(format!("{}{leaf}", "  ".repeat(*depth)));
                ui.label(format!("{ms:.3} ms"));
                ui.end_row();
            }
            ui.label("CPU record");
            ui.label(format!("{:.3} ms", self.cpu_median(now)));
            ui.end_row();
            ui.label("panel CPU");
            ui.label(format!("{panel_cpu_ms:.3} ms"));
            ui.end_row();
        });
        self.graph(ui, &medians);
    }

    /// Stacked GPU bars per frame (one colour per top-level pass) on the left, the CPU time as
    /// bars on the right, both on one millisecond scale.
    fn graph(&self, ui: &mut egui::Ui, medians: &[(String, usize, f64)]) {
        let top: Vec<&str> = medians.iter().filter(|p| p.1 == 0).map(|p| p.0.as_str()).collect();
        let width = ui.available_width().max(60.0);
        let (rect, _) = ui.allocate_exact_size(egui::vec2(width, 70.0), egui::Sense::hover());
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 2.0, egui::Color32::from_black_alpha(120));
        let gpu_total = |s: &Sample| s.passes.iter().filter(|p| p.1 == 0).map(|p| p.2).sum::<f64>();
        let peak = self.samples.iter().map(|s| gpu_total(s).max(s.cpu_ms)).fold(0.1, f64::max);
        let (gpu_w, gap) = (rect.width() * 0.7, 4.0);
        let bar = gpu_w / GRAPH_FRAMES as f32;
        let cpu_x0 = rect.left() + gpu_w + gap;
        let cpu_bar = (rect.right() - cpu_x0) / GRAPH_FRAMES as f32;
        let scale = rect.height() / peak as f32;
        // Newest at the right edge, as a rolling graph fills in from the right.
        let skip = GRAPH_FRAMES - self.samples.len();
        for (i, s) in self.samples.iter().enumerate() {
            let i = i + skip;
            let mut y = rect.bottom();
            for (name, depth, ms) in &s.passes {
                if *depth != 0 {
                    continue;
                }
                let k = top.iter().position(|t| t == name).unwrap_or(top.len());
                let h = *ms as f32 * scale;
                let x = rect.left() + i as f32 * bar;
                painter.rect_filled(
                    egui::Rect::from_min_max(egui::pos2(x, y - h), egui::pos2(x + bar.max(1.0), y)),
                    0.0,
                    pass_colour(k),
                );
                y -= h;
            }
            let x = cpu_x0 + i as f32 * cpu_bar;
            let h = s.cpu_ms as f32 * scale;
            painter.rect_filled(
                egui::Rect::from_min_max(
                    egui::pos2(x, rect.bottom() - h),
                    egui::pos2(x + cpu_bar.max(1.0), rect.bottom()),
                ),
                0.0,
                egui::Color32::from_gray(200),
            );
        }
        let label = format!("GPU by pass | CPU   top {peak:.1} ms");
        painter.text(
            rect.left_top(),
            egui::Align2::LEFT_TOP,
            label,
            egui::FontId::monospace(9.0),
            egui::Color32::WHITE,
        );
        ui.horizontal_wrapped(|ui| {
            for (k, name) in top.iter().enumerate() {
                ui.colored_label(pass_colour(k), *name);
            }
        });
    }
}

fn pass_colour(k: usize) -> egui::Color32 {
    const COLOURS: [egui::Color32; 8] = [
        egui::Color32::from_rgb(230, 159, 0),
        egui::Color32::from_rgb(86, 180, 233),
        egui::Color32::from_rgb(0, 158, 115),
        egui::Color32::from_rgb(240, 228, 66),
        egui::Color32::from_rgb(0, 114, 178),
        egui::Color32::from_rgb(213, 94, 0),
        egui::Color32::from_rgb(204, 121, 167),
        egui::Color32::from_rgb(150, 150, 150),
    ];
    COLOURS[k % COLOURS.len()]
}

/// The median of `values` (the mean of the middle two for an even count); 0 for none.
fn median(mut values: Vec<f64>) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        (values[n / 2 - 1] + values[n / 2]) / 2.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vk::query::SpanTiming;

    fn report(lighting_ms: f64) -> FrameReport {
        let span = |name: &str, depth, ms| SpanTiming { name: name.into(), depth, ms, start_ms: 0.0, cpu_start: None };
        FrameReport {
            passes: vec![span("lighting", 0, lighting_ms), span("post", 0, 1.0), span("post/tonemap", 1, 0.5)],
            cpu_record_ms: 2.0,
            ..FrameReport::default()
        }
    }

    #[test]
    fn medians_cover_the_last_second_only_and_keep_300_frames() {
        let t0 = Instant::now();
        let mut h = PassHistory::default();
        h.push(&report(100.0), t0); // older than a second at the end: not in the median
        for (i, ms) in [1.0, 9.0, 2.0].into_iter().enumerate() {
            h.push(&report(ms), t0 + Duration::from_millis(1500 + i as u64));
        }
        let m = h.medians(t0 + Duration::from_millis(1600));
        assert_eq!(m[0], ("lighting".into(), 0, 2.0));
        assert_eq!(m[2], ("post/tonemap".into(), 1, 0.5));
        for _ in 0..400 {
            h.push(&report(1.0), t0);
        }
        assert_eq!(h.samples.len(), GRAPH_FRAMES);
    }

    #[test]
    fn the_median_of_an_even_count_is_the_mean_of_the_middle_two() {
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(median(Vec::new()), 0.0);
    }
}
