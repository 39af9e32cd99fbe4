//! The per-pass timing table.

use super::stats::summarize;
use crate::render::FrameReport;
use std::fmt::Write as _;

/// A table of every pass over `frames`: median, p95 and max GPU milliseconds and the share of
/// the frame (top-level passes sum to the frame; children are indented under their parent).
pub fn pass_table(frames: &[FrameReport]) -> String {
    let Some(first) = frames.first() else { return String::from("no frames\n") };
    let mut out = String::new();
    let _ = writeln!(out, "{:<28} {:>9} {:>9} {:>9} {:>7}", "pass (GPU)", "median ms", "p95 ms", "max ms", "share");
    let frame_total = |f: &FrameReport| f.passes.iter().filter(|p| p.depth == 0).map(|p| p.ms).sum::<f64>();
    let totals: Vec<f64> = frames.iter().map(frame_total).collect();
    let frame_median = summarize(&totals).map_or(0.0, |s| s.median);
    for pass in &first.passes {
        let samples: Vec<f64> = frames.iter().filter_map(|f| f.gpu_ms(&pass.name)).collect();
        let Some(s) = summarize(&samples) else { continue };
        let leaf = pass.name.rsplit('/').next().unwrap_or(&pass.name);
        let label = format!("{}{}", "  ".repeat(pass.depth), leaf);
        let share = if frame_median > 0.0 { 100.0 * s.median / frame_median } else { 0.0 };
        let _ = writeln!(out, "{label:<28} {:>9.3} {:>9.3} {:>9.3} {:>6.1}%", s.median, s.p95, s.max, share);
    }
    if let Some(s) = summarize(&totals) {
        let _ = writeln!(out, "{:<28} {:>9.3} {:>9.3} {:>9.3} {:>6.1}%", "frame", s.median, s.p95, s.max, 100.0);
    }
    if let Some(last) = frames.last() {
        let g = &last.gbuffer;
        let _ = writeln!(
            out,
            "gbuffer: {} draws, {} culled, {} triangles; binds: {} pipeline, {} descriptor, {} vertex buffer",
            g.draws, g.culled, g.triangles, g.pipeline_binds, g.descriptor_binds, g.vertex_buffer_binds
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vk::query::SpanTiming;

    fn frame(forward: f64, tonemap: f64) -> FrameReport {
        let span = |name: &str, depth, ms| SpanTiming { name: name.into(), depth, ms };
        FrameReport {
            passes: vec![span("forward", 0, forward), span("post", 0, tonemap), span("post/tonemap", 1, tonemap)],
            cpu_record_ms: 0.1,
            ..Default::default()
        }
    }

    #[test]
    fn children_are_indented_and_do_not_count_twice_in_the_frame() {
        let table = pass_table(&[frame(3.0, 1.0), frame(5.0, 1.0), frame(4.0, 1.0)]);
        let lines: Vec<&str> = table.lines().collect();
        assert!(lines[1].starts_with("forward ") && lines[1].contains("4.000"), "{table}");
        assert!(lines[3].starts_with("  tonemap"), "{table}");
        assert!(lines[4].starts_with("frame") && lines[4].contains("5.000"), "{table}");
        assert!(lines[1].contains("80.0%"), "{table}");
    }
}
