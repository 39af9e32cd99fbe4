//! Chrome trace-event JSON (opens in Perfetto and chrome://tracing): one CPU track with each
//! frame's steps and one GPU track with its passes, both on the CPU's monotonic clock.
//!
//! GPU timestamps count on the device's own clock. Where the device has
//! VK_EXT_calibrated_timestamps (lavapipe does), each frame's timings carry the CPU instant of
//! its first timestamp (`SpanTiming::cpu_start`, from `vkGetCalibratedTimestampsEXT` over the
//! DEVICE and CLOCK_MONOTONIC domains, sampled when the frame is read) and the trace says
//! `"calibrated"`. Otherwise the two clocks are tied at submit: each frame's first GPU timestamp
//! is placed at the instant `vkQueueSubmit2` was called (`"submit"`). The GPU cannot start
//! before that, so submit-placed spans lie at or before where they ran, and never past the fence.

use crate::render::FrameReport;
use serde_json::{json, Value};

/// How GPU spans were placed on the CPU clock (the trace's `otherData.gpu_alignment`).
pub const ALIGNMENT_SUBMIT: &str = "submit";
pub const ALIGNMENT_CALIBRATED: &str = "calibrated";
const CALIBRATED_NOTE: &str = "each frame's first GPU timestamp is placed on the CPU clock by VK_EXT_calibrated_timestamps \
     (vkGetCalibratedTimestampsEXT, DEVICE + CLOCK_MONOTONIC, sampled after the frame's fence; error: half the Instant bracket \
     of the call plus its maxDeviation, about a microsecond); later spans keep their exact offsets from it";
const ALIGNMENT_NOTE: &str = "each frame's first GPU timestamp is placed at the CPU instant vkQueueSubmit2 was called \
     (VK_EXT_calibrated_timestamps not used); GPU durations are exact, GPU start times are lower bounds";

const PID: u32 = 1;
/// Track (thread) ids.
pub const CPU_TID: u32 = 1;
pub const GPU_TID: u32 = 2;

/// Builds the trace of `frames` (the measured ones, in order), times in microseconds from the
/// first frame's start.
pub fn chrome_trace(device: &str, frames: &[FrameReport]) -> Value {
    chrome_trace_with_one_off(device, &[], frames)
}

/// Like [`chrome_trace`], with one-off work before the frames (the IBL precompute at load),
/// each shown as a span named `one-off i` on both tracks, placed on the same clock.
pub fn chrome_trace_with_one_off(device: &str, one_off: &[FrameReport], measured: &[FrameReport]) -> Value {
    let frames: Vec<&FrameReport> = one_off.iter().chain(measured).collect();
    let label = |index: usize| {
        if index < one_off.len() {
            format!("one-off {index}")
        } else {
            format!("frame {}", index - one_off.len())
        }
    };
    let mut events = vec![
        meta("process_name", 0, json!({ "name": "piazza profile" })),
        meta("thread_name", CPU_TID, json!({ "name": "CPU" })),
        meta("thread_name", GPU_TID, json!({ "name": format!("GPU: {device}") })),
        meta("thread_sort_index", CPU_TID, json!({ "sort_index": 0 })),
        meta("thread_sort_index", GPU_TID, json!({ "sort_index": 1 })),
    ];
    let epoch = frames.iter().find_map(|f| f.cpu.as_ref()).map(|c| c.start);
    // Calibrated only if every frame with GPU spans has its first one placed.
    let calibrated = frames.iter().any(|f| !f.passes.is_empty())
        && frames.iter().all(|f| f.passes.first().is_none_or(|p| p.cpu_start.is_some()));
    let alignment = if calibrated { ALIGNMENT_CALIBRATED } else { ALIGNMENT_SUBMIT };
    for (index, frame) in frames.iter().enumerate() {
        let (Some(epoch), Some(cpu)) = (epoch, frame.cpu.as_ref()) else { continue };
        let origin = cpu.start.saturating_duration_since(epoch).as_nanos() as i64;
        let at = |ms: f64| origin + (ms * 1e6).round() as i64;
        let name = label(index);
        // Frames keep their own numbering (`args.frame`); one-off work is `args.one_off`.
        let (key, number) = if index < one_off.len() { ("one_off", index) } else { ("frame", index - one_off.len()) };
        let tagged = |mut args: Value| {
            args[key] = json!(number);
            args
        };
        events.push(complete(&name, "cpu", CPU_TID, origin, at(cpu.end_ms()), tagged(json!({}))));
        for span in &cpu.spans {
            let args = tagged(json!({}));
            events.push(complete(span.name, "cpu", CPU_TID, at(span.start_ms), at(span.start_ms + span.ms), args));
        }

        let gpu_origin = match frame.passes.first().and_then(|p| p.cpu_start) {
            // The first span starts at the frame's GPU origin (start_ms 0).
            Some(instant) if calibrated => signed_ns(instant, epoch),
            _ => {
                let Some(submit) = cpu.span("submit") else { continue };
                at(submit.start_ms)
            }
        };
        let gpu_at = |ms: f64| gpu_origin + (ms * 1e6).round() as i64;
        let gpu_end = frame.passes.iter().filter(|p| p.depth == 0).map(|p| gpu_at(p.start_ms + p.ms)).max();
        let args = tagged(json!({ "alignment": alignment }));
        events.push(complete(&name, "gpu", GPU_TID, gpu_origin, gpu_end.unwrap_or(gpu_origin), args));
        for pass in &frame.passes {
            let mut args = tagged(json!({ "depth": pass.depth, "alignment": alignment }));
            // `--stats`: the pass's pipeline statistics, beside its time.
            if let Some(c) = frame.pipeline_stats.iter().find(|c| c.name == pass.name) {
                args["pipeline"] = json!(c.counts);
            }
            events.push(complete(
                &pass.name,
                "gpu",
                GPU_TID,
                gpu_at(pass.start_ms),
                gpu_at(pass.start_ms + pass.ms),
                args,
            ));
        }
    }
    json!({
        "traceEvents": events,
        "displayTimeUnit": "ms",
        "otherData": {
            "device": device,
            "frames": measured.len(),
            "one_off": one_off.len(),
            "gpu_alignment": alignment,
            "gpu_alignment_note": if calibrated { CALIBRATED_NOTE } else { ALIGNMENT_NOTE },
            "clock": "CPU: std::time::Instant (monotonic); GPU: timestamp queries x timestampPeriod, masked to timestampValidBits",
        },
    })
}

/// Nanoseconds from `epoch` to `instant`, negative where it is earlier.
fn signed_ns(instant: std::time::Instant, epoch: std::time::Instant) -> i64 {
    match instant.checked_duration_since(epoch) {
        Some(d) => d.as_nanos() as i64,
        None => -(epoch.duration_since(instant).as_nanos() as i64),
    }
}

fn meta(name: &str, tid: u32, args: Value) -> Value {
    json!({ "ph": "M", "name": name, "pid": PID, "tid": tid, "args": args })
}

/// A complete ("X") event from `start_ns` to `end_ns`; times are rounded to the nanosecond
/// first, so spans nested in exact arithmetic stay nested.
fn complete(name: &str, category: &str, tid: u32, start_ns: i64, end_ns: i64, args: Value) -> Value {
    json!({
        "ph": "X",
        "name": name,
        "cat": category,
        "pid": PID,
        "tid": tid,
        "ts": start_ns as f64 / 1e3,
        "dur": (end_ns - start_ns).max(0) as f64 / 1e3,
        "args": args,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::cpu::CpuTimeline;
    use crate::vk::query::SpanTiming;

    #[test]
    fn gpu_spans_start_at_submit_and_keep_their_nesting() {
        let mut cpu = CpuTimeline::start();
        cpu.lap("record");
        cpu.lap("submit");
        cpu.lap("wait");
        let submit_us = cpu.span("submit").unwrap().start_ms * 1e3;
        let span =
            |name: &str, depth, start_ms, ms| SpanTiming { name: name.into(), depth, ms, start_ms, cpu_start: None };
        let frame = FrameReport {
            passes: vec![span("gbuffer", 0, 0.0, 1.0), span("post", 0, 1.25, 0.5), span("post/fxaa", 1, 1.5, 0.25)],
            cpu: Some(cpu),
            ..Default::default()
        };
        let trace = chrome_trace("test", &[frame]);
        let events = trace["traceEvents"].as_array().unwrap();
        let gpu: Vec<&Value> = events.iter().filter(|e| e["ph"] == "X" && e["tid"] == GPU_TID).collect();
        let names: Vec<&str> = gpu.iter().map(|e| e["name"].as_str().unwrap()).collect();
        assert_eq!(names, ["frame 0", "gbuffer", "post", "post/fxaa"]);
        let ts = |i: usize| gpu[i]["ts"].as_f64().unwrap();
        let dur = |i: usize| gpu[i]["dur"].as_f64().unwrap();
        assert!((ts(0) - submit_us).abs() < 1e-3, "{} vs {submit_us}", ts(0));
        assert!((dur(0) - 1750.0).abs() < 1e-6);
        assert!((ts(3) - ts(0) - 1500.0).abs() < 1e-6 && (dur(3) - 250.0).abs() < 1e-6);
        assert_eq!(trace["otherData"]["gpu_alignment"], "submit");
        assert!(events.iter().any(|e| e["ph"] == "M" && e["args"]["name"] == "CPU"));
    }

    #[test]
    fn calibrated_spans_start_at_their_calibrated_instant() {
        let mut cpu = CpuTimeline::start();
        cpu.lap("record");
        cpu.lap("submit");
        std::thread::sleep(std::time::Duration::from_millis(1));
        cpu.lap("wait");
        // The GPU began 200 us after the timeline's start (after submit, unlike the fallback).
        let first = cpu.start + std::time::Duration::from_micros(200);
        let span = |name: &str, depth, start_ms, ms, cpu_start| SpanTiming {
            name: name.into(),
            depth,
            ms,
            start_ms,
            cpu_start,
        };
        let frame = FrameReport {
            passes: vec![span("gbuffer", 0, 0.0, 0.5, Some(first)), span("post", 0, 0.6, 0.2, None)],
            cpu: Some(cpu),
            ..Default::default()
        };
        let trace = chrome_trace("test", std::slice::from_ref(&frame));
        assert_eq!(trace["otherData"]["gpu_alignment"], "calibrated");
        let events = trace["traceEvents"].as_array().unwrap();
        let gpu: Vec<&Value> = events.iter().filter(|e| e["ph"] == "X" && e["tid"] == GPU_TID).collect();
        assert!((gpu[0]["ts"].as_f64().unwrap() - 200.0).abs() < 1e-6, "{}", gpu[0]);
        assert!((gpu[2]["ts"].as_f64().unwrap() - 800.0).abs() < 1e-6, "{}", gpu[2]);
        assert_eq!(gpu[2]["args"]["alignment"], "calibrated");
        // One frame without a calibration makes the whole trace fall back to submit.
        let mut plain = frame;
        plain.passes.iter_mut().for_each(|p| p.cpu_start = None);
        assert_eq!(chrome_trace("test", &[plain])["otherData"]["gpu_alignment"], "submit");
    }

    #[test]
    fn one_off_work_precedes_the_frames_which_keep_their_numbering() {
        let report = |name: &str| {
            let mut cpu = CpuTimeline::start();
            cpu.lap("submit");
            let pass = SpanTiming { name: name.into(), depth: 0, ms: 1.0, start_ms: 0.0, cpu_start: None };
            FrameReport { passes: vec![pass], cpu: Some(cpu), ..Default::default() }
        };
        let trace = chrome_trace_with_one_off("test", &[report("ibl")], &[report("gbuffer")]);
        let events = trace["traceEvents"].as_array().unwrap();
        let named = |n: &str| events.iter().find(|e| e["ph"] == "X" && e["name"] == n).unwrap().clone();
        assert_eq!(named("ibl")["args"]["one_off"], 0);
        assert!(named("ibl")["args"]["frame"].is_null());
        assert_eq!(named("gbuffer")["args"]["frame"], 0);
        assert!(named("one-off 0")["ts"].as_f64().unwrap() <= named("frame 0")["ts"].as_f64().unwrap());
        assert_eq!((trace["otherData"]["frames"].as_u64(), trace["otherData"]["one_off"].as_u64()), (Some(1), Some(1)));
    }
}
