//! The per-pass timing table.

use super::report::{PassStats, ProfileReport, Stat};
use super::stats::summarize;
use crate::render::FrameReport;
use crate::vk::pipeline_stats::PipelineCounts;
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
        if let Some(cull) = &last.gpu_cull {
            let _ = writeln!(out, "{}", cull.summary());
        }
    }
    out
}

/// The columns `profile --stats` adds to each pass's row.
const STATS_HEADING: &str = "   vertices primitives  fragments    compute";

/// Puts a pass's pipeline statistics on the end of the row just written.
fn counts(out: &mut String, c: &PipelineCounts) {
    out.pop();
    let _ = writeln!(out, " {:>10} {:>10} {:>10} {:>10}", c.vertices, c.primitives, c.fragments, c.compute);
}

/// One row: label, median, p95, max and (for GPU passes) the share of the frame.
fn row(out: &mut String, label: &str, s: &Stat, share: Option<f64>) {
    let share = share.map_or(String::new(), |x| format!("{:>6.1}%", 100.0 * x));
    let _ = writeln!(out, "{label:<28} {:>9.3} {:>9.3} {:>9.3} {share:>7}", s.median_ms, s.p95_ms, s.max_ms);
}

/// `piazza profile`'s table: device and resolution, then GPU passes (median, p95, max, share of
/// the frame), CPU steps, counters and the warm-up cost.
pub fn profile_table(report: &ProfileReport) -> String {
    let mut out = String::new();
    let [w, h] = report.size;
    let _ = writeln!(
        out,
        "{} at {w}x{h}: {} frames after {} warm-up frames, culling {}",
        report.device,
        report.frames,
        report.warmup_frames,
        if report.culling_mode.is_empty() {
            if report.culling {
                "on"
            } else {
                "off"
            }
        } else {
            &report.culling_mode
        }
    );
    let stats = report.passes.iter().any(|p| p.pipeline.is_some());
    let _ = write!(out, "{:<28} {:>9} {:>9} {:>9} {:>7}", "pass (GPU)", "median ms", "p95 ms", "max ms", "share");
    let _ = writeln!(out, "{}", if stats { STATS_HEADING } else { "" });
    fn walk(out: &mut String, passes: &[PassStats], depth: usize) {
        for p in passes {
            let leaf = p.name.rsplit('/').next().unwrap_or(&p.name);
            row(out, &format!("{}{leaf}", "  ".repeat(depth)), &p.stat, Some(p.share));
            if let Some(c) = &p.pipeline {
                counts(out, c);
            }
            if let Some(cpu) = &p.cpu {
                row(out, &format!("{}{leaf} (CPU)", "  ".repeat(depth)), cpu, None);
            }
            walk(out, &p.children, depth + 1);
        }
    }
    walk(&mut out, &report.passes, 0);
    let frame = Stat { median_ms: report.frame_median_ms, p95_ms: report.frame_p95_ms, max_ms: report.frame_max_ms };
    row(&mut out, "frame", &frame, Some(1.0));
    if stats {
        let mut total = PipelineCounts::default();
        for c in report.passes.iter().filter_map(|p| p.pipeline.as_ref()) {
            total += c;
        }
        counts(&mut out, &total);
    }
    let _ = writeln!(out, "{:<28} {:>9} {:>9} {:>9}", "step (CPU)", "median ms", "p95 ms", "max ms");
    for (name, stat) in &report.cpu.0 {
        row(&mut out, name, stat, None);
    }
    let c = &report.counters;
    let _ = writeln!(
        out,
        "gbuffer: {} draws, {} culled, {} triangles; binds: {} pipeline, {} descriptor, {} vertex buffer; {} pipelines created",
        c.draws, c.culled, c.triangles, c.pipeline_binds, c.descriptor_binds, c.vertex_buffer_binds, c.pipelines_created
    );
    if let Some(cull) = &report.gpu_cull {
        let _ = writeln!(out, "{}", cull.summary());
    }
    let s = &report.shadow_cache;
    let _ = writeln!(
        out,
        "shadow cache: {} views rendered, {} kept ({} of them waiting for the refresh budget), over {} frames",
        s.rendered, s.kept, s.deferred, report.frames
    );
    let g = &report.graph;
    let mib = |b: u64| b as f64 / (1u64 << 20) as f64;
    let _ = writeln!(
        out,
        "graph: {} passes ({} culled), {} resources, {} barriers; transients {:.1} MiB alone, {:.1} MiB aliased \
         ({:.1} MiB planned); declared in {:.3} ms, planned in {:.3} ms (CPU medians)",
        g.passes,
        g.culled,
        g.resources,
        g.barriers,
        mib(g.transient_bytes),
        mib(g.aliased_bytes),
        mib(g.planned_bytes),
        g.declare_ms.median_ms,
        g.plan_ms.median_ms
    );
    let _ = writeln!(
        out,
        "targets' and passes' images' device memory: {:.1} MiB sharing blocks, {:.1} MiB each alone",
        mib(g.target_bytes),
        mib(g.target_bytes_alone)
    );
    let wu = &report.warmup;
    if wu.frames > 0 {
        let _ = writeln!(
            out,
            "first warm-up frame: {:.1} ms wall ({:.0}x the steady median), {:.1} ms GPU ({:.1}x); scene load {:.0} ms, setup {:.0} ms",
            wu.first_frame_wall_ms, wu.wall_ratio, wu.first_frame_gpu_ms, wu.gpu_ratio, report.load_ms, report.setup_ms
        );
    }
    if !report.one_off.is_empty() {
        let _ = writeln!(out, "{:<28} {:>9}", "one-off at load (GPU)", "ms");
        fn one_off(out: &mut String, passes: &[PassStats], depth: usize) {
            for p in passes {
                let leaf = p.name.rsplit('/').next().unwrap_or(&p.name);
                let _ = writeln!(out, "{:<28} {:>9.2}", format!("{}{leaf}", "  ".repeat(depth)), p.stat.median_ms);
                one_off(out, &p.children, depth + 1);
            }
        }
        one_off(&mut out, &report.one_off, 0);
    }
    if let Some(samples) = &report.memory {
        let _ = writeln!(out, "{:<28} {:>9} {:>9}", "memory after frame", "RSS MiB", "peak MiB");
        let mib = |kib: u64| kib as f64 / 1024.0;
        for s in samples {
            let _ = writeln!(out, "{:<28} {:>9.1} {:>9.1}", s.frame, mib(s.rss_kib), mib(s.peak_rss_kib));
        }
    }
    if let Some(calibration) = &report.calibration {
        out.push_str(&calibration.table());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vk::query::SpanTiming;

    #[test]
    fn profile_table_heads_with_the_device_and_indents_children() {
        let span = |name: &str, depth, ms| SpanTiming { name: name.into(), depth, ms, start_ms: 0.0, cpu_start: None };
        let frames =
            [FrameReport { passes: vec![span("post", 0, 2.0), span("post/fxaa", 1, 1.0)], ..Default::default() }];
        let run = super::super::report::RunInfo { device: "llvmpipe".into(), size: [320, 180], ..Default::default() };
        let table = profile_table(&ProfileReport::new(&run, &frames, &[]));
        let lines: Vec<&str> = table.lines().collect();
        assert!(lines[0].starts_with("llvmpipe at 320x180: 1 frames"), "{table}");
        assert!(lines[2].starts_with("post ") && lines[2].contains("100.0%"), "{table}");
        assert!(lines[3].starts_with("  fxaa") && lines[3].contains("50.0%"), "{table}");
        assert!(lines[4].starts_with("frame"), "{table}");
    }

    fn frame(forward: f64, tonemap: f64) -> FrameReport {
        let span = |name: &str, depth, ms| SpanTiming { name: name.into(), depth, ms, start_ms: 0.0, cpu_start: None };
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
