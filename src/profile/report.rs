//! The profile of a run: per-pass GPU statistics (nested as the spans were), CPU steps,
//! counters and the warm-up cost. `piazza profile` prints it as a table or as one JSON object
//! (the schema is in docs/performance.md).

use super::memory::MemorySample;
use super::stats::{summarize, Summary};
use crate::render::FrameReport;
use crate::vk::pipeline_stats::PipelineCounts;
use serde::ser::{Serialize, SerializeMap, Serializer};

/// What was profiled, and how.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct RunInfo {
    pub device: String,
    pub scene: String,
    pub size: [u32; 2],
    pub warmup_frames: usize,
    pub culling: bool,
    /// `gpu`, `cpu` or `none` (the mode the frames ran with).
    pub culling_mode: String,
    /// Whether two-phase occlusion culling ran (GPU culling with `--occlusion on`).
    pub occlusion: bool,
    /// Who filtered textures anisotropically: `sampler` or `shader` (`--anisotropy`, resolved).
    pub anisotropy: String,
    /// Reading the scene file and every file it names (CPU only), milliseconds.
    pub load_ms: f64,
    /// Context creation, renderer creation and scene upload, milliseconds.
    pub setup_ms: f64,
}

/// Median, p95 and max milliseconds over the measured frames.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Stat {
    pub median_ms: f64,
    pub p95_ms: f64,
    pub max_ms: f64,
}

impl From<Summary> for Stat {
    fn from(s: Summary) -> Stat {
        Stat { median_ms: s.median, p95_ms: s.p95, max_ms: s.max }
    }
}

fn stat(samples: &[f64]) -> Stat {
    summarize(samples).map(Stat::from).unwrap_or_default()
}

/// One GPU span's statistics, with the spans recorded inside it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PassStats {
    /// Full path: `post/fxaa`.
    pub name: String,
    #[serde(flatten)]
    pub stat: Stat,
    /// Median as a fraction of the frame's median GPU time (top-level passes sum to about 1).
    pub share: f64,
    /// CPU milliseconds of the work behind the pass, where it has its own (the workbench
    /// panel's egui layout and tessellation, `profile --panel`); absent from the JSON otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cpu: Option<Stat>,
    /// With `--stats`: the pass's vertex-shader, clipping (primitives), fragment-shader and
    /// compute-shader invocations, its children's included, each the median over the measured
    /// frames; absent from the JSON otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pipeline: Option<PipelineCounts>,
    pub children: Vec<PassStats>,
}

/// Named statistics that serialize as a JSON object in their order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Ordered(pub Vec<(String, Stat)>);

impl Serialize for Ordered {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (name, stat) in &self.0 {
            map.serialize_entry(name, stat)?;
        }
        map.end()
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Counters {
    pub draws: u32,
    pub culled: u32,
    pub triangles: u64,
    pub pipeline_binds: u32,
    pub descriptor_binds: u32,
    pub vertex_buffer_binds: u32,
    pub pipelines_created: u64,
}

/// The first warm-up frame against the steady (measured) frames.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Warmup {
    pub frames: usize,
    /// CPU wall time of the first frame, from the start of its submit to its fence.
    pub first_frame_wall_ms: f64,
    pub first_frame_gpu_ms: f64,
    pub steady_wall_median_ms: f64,
    pub steady_gpu_median_ms: f64,
    /// first_frame_wall_ms / steady_wall_median_ms.
    pub wall_ratio: f64,
    /// first_frame_gpu_ms / steady_gpu_median_ms.
    pub gpu_ratio: f64,
}

/// The frame graph of the last measured frame, and its CPU cost over the measured frames.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct GraphReport {
    pub passes: usize,
    /// Passes culled (nothing read what they write).
    pub culled: usize,
    pub resources: usize,
    pub barriers: usize,
    /// The transients' memory: each alone; as the frame binds them (the targets' shared blocks
    /// counted once); and if every transient were aliased as the plan says.
    pub transient_bytes: u64,
    pub aliased_bytes: u64,
    pub planned_bytes: u64,
    /// The targets' and the passes' images' device memory as bound (sharing blocks), and each alone.
    pub target_bytes: u64,
    pub target_bytes_alone: u64,
    /// Declaring the passes (with what they make for the frame), and checking, culling and
    /// planning the graph; the passes' own recording is not counted.
    pub declare_ms: Stat,
    pub plan_ms: Stat,
}

/// What the shadow cache did over the measured frames: views rendered, and kept from an
/// earlier frame (a still scene under a still camera renders none after its first frame).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct ShadowCacheReport {
    pub rendered: u64,
    pub kept: u64,
    /// Of `kept`: cascades that were due and waited for `--shadow-budget`.
    pub deferred: u64,
}

#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct ValidationSummary {
    pub errors: u32,
    pub warnings: u32,
}

/// The whole profile; serializes to the JSON object `piazza profile --json` prints.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct ProfileReport {
    pub device: String,
    pub scene: String,
    pub size: [u32; 2],
    pub frames: usize,
    pub warmup_frames: usize,
    pub culling: bool,
    /// `gpu`, `cpu` or `none`.
    pub culling_mode: String,
    /// Whether two-phase occlusion culling ran (GPU culling with `--occlusion on`).
    pub occlusion: bool,
    /// `sampler` or `shader`: who filtered textures anisotropically.
    pub anisotropy: String,
    /// GPU culling's counters of the last measured frame (`null` when not culled on the GPU).
    pub gpu_cull: Option<crate::render::gpu_cull::CullCounters>,
    pub passes: Vec<PassStats>,
    /// The sum of the top-level passes per frame.
    pub frame_median_ms: f64,
    pub frame_p95_ms: f64,
    pub frame_max_ms: f64,
    /// CPU steps in frame order, then `frame` (the wall time from submit start to timings read).
    pub cpu: Ordered,
    /// From the last measured frame (a static scene draws the same every frame).
    pub counters: Counters,
    pub graph: GraphReport,
    pub shadow_cache: ShadowCacheReport,
    pub warmup: Warmup,
    pub load_ms: f64,
    pub setup_ms: f64,
    /// GPU work done once before the frames (the IBL precompute, `ibl/...`), each span's
    /// milliseconds (median = p95 = max: one sample), summed over the one-off submissions.
    pub one_off: Vec<PassStats>,
    /// `null` unless run with `--validation`.
    pub validation: Option<ValidationSummary>,
    /// `null` unless run with `--memory`: resident memory after the upload (frame 0), frames 1,
    /// 10, 100, 1000, ... and the last frame (warm-up frames counted).
    pub memory: Option<Vec<MemorySample>>,
    /// `null` unless run with `--calibrate`: the floor passes at the same size, and every pass
    /// above as a multiple of the copy floor.
    pub calibration: Option<super::calibration::Calibration>,
}

/// The workbench panel's GPU pass (`render::passes`), drawn after the HUD.
pub const PANEL_PASS: &str = "panel";

/// GPU milliseconds of a frame: its top-level spans, which follow each other.
pub fn gpu_frame_ms(frame: &FrameReport) -> f64 {
    frame.passes.iter().filter(|p| p.depth == 0).map(|p| p.ms).sum()
}

fn graph_report(measured: &[FrameReport]) -> GraphReport {
    let Some(last) = measured.last().map(|f| f.graph) else { return GraphReport::default() };
    let declare: Vec<f64> = measured.iter().map(|f| f.graph.declare_ms).collect();
    let plan: Vec<f64> = measured.iter().map(|f| f.graph.plan_ms).collect();
    GraphReport {
        passes: last.passes,
        culled: last.culled,
        resources: last.resources,
        barriers: last.barriers,
        transient_bytes: last.transient_bytes,
        aliased_bytes: last.aliased_bytes,
        planned_bytes: last.planned_bytes,
        target_bytes: last.target_memory.bound,
        target_bytes_alone: last.target_memory.alone,
        declare_ms: stat(&declare),
        plan_ms: stat(&plan),
    }
}

fn wall_ms(frame: &FrameReport) -> Option<f64> {
    frame.cpu.as_ref().map(|c| c.end_ms())
}

impl ProfileReport {
    pub fn new(run: &RunInfo, measured: &[FrameReport], warmup: &[FrameReport]) -> ProfileReport {
        let totals: Vec<f64> = measured.iter().map(gpu_frame_ms).collect();
        let frame = stat(&totals);
        let flat: Vec<(usize, PassStats)> = measured
            .first()
            .map(|f| f.passes.as_slice())
            .unwrap_or_default()
            .iter()
            .map(|span| {
                let samples: Vec<f64> = measured.iter().filter_map(|f| f.gpu_ms(&span.name)).collect();
                let stat = stat(&samples);
                let share = if frame.median_ms > 0.0 { stat.median_ms / frame.median_ms } else { 0.0 };
                let pipeline = median_counts(measured, &span.name);
                (
                    span.depth,
                    PassStats { name: span.name.clone(), stat, share, cpu: None, pipeline, children: Vec::new() },
                )
            })
            .collect();

        let mut cpu = Vec::new();
        if let Some(timeline) = measured.iter().find_map(|f| f.cpu.as_ref()) {
            for span in &timeline.spans {
                if cpu.iter().any(|(name, _)| name == span.name) {
                    continue;
                }
                let samples: Vec<f64> =
                    measured.iter().filter_map(|f| f.cpu.as_ref()).map(|c| c.ms(span.name)).collect();
                cpu.push((span.name.to_string(), stat(&samples)));
            }
        }
        let walls: Vec<f64> = measured.iter().filter_map(wall_ms).collect();
        if !walls.is_empty() {
            cpu.push(("frame".to_string(), stat(&walls)));
        }

        let counters = measured.last().map_or_else(Counters::default, |f| {
            let g = &f.gbuffer;
            Counters {
                draws: g.draws,
                culled: g.culled,
                triangles: g.triangles,
                pipeline_binds: g.pipeline_binds,
                descriptor_binds: g.descriptor_binds,
                vertex_buffer_binds: g.vertex_buffer_binds,
                pipelines_created: f.pipelines_created,
            }
        });

        let steady_wall = stat(&walls).median_ms;
        let first_wall = warmup.first().and_then(wall_ms).unwrap_or(0.0);
        let first_gpu = warmup.first().map_or(0.0, gpu_frame_ms);
        let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { 0.0 };
        let warmup = Warmup {
            frames: warmup.len(),
            first_frame_wall_ms: first_wall,
            first_frame_gpu_ms: first_gpu,
            steady_wall_median_ms: steady_wall,
            steady_gpu_median_ms: frame.median_ms,
            wall_ratio: ratio(first_wall, steady_wall),
            gpu_ratio: ratio(first_gpu, frame.median_ms),
        };

        ProfileReport {
            device: run.device.clone(),
            scene: run.scene.clone(),
            size: run.size,
            frames: measured.len(),
            warmup_frames: run.warmup_frames,
            culling: run.culling,
            culling_mode: run.culling_mode.clone(),
            occlusion: run.occlusion,
            anisotropy: run.anisotropy.clone(),
            gpu_cull: measured.last().and_then(|f| f.gpu_cull),
            passes: nest(flat),
            frame_median_ms: frame.median_ms,
            frame_p95_ms: frame.p95_ms,
            frame_max_ms: frame.max_ms,
            cpu: Ordered(cpu),
            counters,
            graph: graph_report(measured),
            shadow_cache: ShadowCacheReport {
                rendered: measured.iter().map(|f| u64::from(f.shadow_views.rendered)).sum(),
                kept: measured.iter().map(|f| u64::from(f.shadow_views.kept)).sum(),
                deferred: measured.iter().map(|f| u64::from(f.shadow_views.deferred)).sum(),
            },
            warmup,
            load_ms: run.load_ms,
            setup_ms: run.setup_ms,
            one_off: Vec::new(),
            validation: None,
            memory: None,
            calibration: None,
        }
    }

    /// Puts the panel's CPU milliseconds per measured frame beside its GPU pass `panel`.
    /// Returns false when no frame recorded that pass (nothing to put them beside).
    pub fn set_panel_cpu(&mut self, samples: &[f64]) -> bool {
        match self.passes.iter_mut().find(|p| p.name == PANEL_PASS) {
            Some(pass) => {
                pass.cpu = Some(stat(samples));
                true
            }
            None => false,
        }
    }

    /// Adds the one-off GPU work (each report one submission, such as an IBL precompute).
    pub fn with_one_off(mut self, reports: &[FrameReport]) -> ProfileReport {
        let mut flat: Vec<(usize, PassStats)> = Vec::new();
        for span in reports.iter().flat_map(|r| &r.passes) {
            let one = Stat { median_ms: span.ms, p95_ms: span.ms, max_ms: span.ms };
            flat.push((
                span.depth,
                PassStats {
                    name: span.name.clone(),
                    stat: one,
                    share: 0.0,
                    cpu: None,
                    pipeline: None,
                    children: Vec::new(),
                },
            ));
        }
        self.one_off = nest(flat);
        self
    }
}

/// Turns spans listed in recording order with their depth (children right after their
/// parent) into a tree.
fn nest(flat: Vec<(usize, PassStats)>) -> Vec<PassStats> {
    fn close(open: &mut Vec<PassStats>, roots: &mut Vec<PassStats>) {
        if let Some(done) = open.pop() {
            match open.last_mut() {
                Some(parent) => parent.children.push(done),
                None => roots.push(done),
            }
        }
    }
    let mut roots = Vec::new();
    let mut open: Vec<PassStats> = Vec::new();
    for (depth, pass) in flat {
        while open.len() > depth {
            close(&mut open, &mut roots);
        }
        open.push(pass);
    }
    while !open.is_empty() {
        close(&mut open, &mut roots);
    }
    roots
}

/// Each pipeline counter of pass `name`, the median over the frames that counted it (`None`
/// where none did: statistics off, or not on this device).
fn median_counts(frames: &[FrameReport], name: &str) -> Option<PipelineCounts> {
    let counted: Vec<PipelineCounts> =
        frames.iter().filter_map(|f| f.pipeline_stats.iter().find(|c| c.name == name)).map(|c| c.counts).collect();
    if counted.is_empty() {
        return None;
    }
    let median = |counter: fn(&PipelineCounts) -> u64| {
        let mut v: Vec<u64> = counted.iter().map(counter).collect();
        v.sort_unstable();
        v[v.len() / 2]
    };
    Some(PipelineCounts {
        vertices: median(|c| c.vertices),
        primitives: median(|c| c.primitives),
        fragments: median(|c| c.fragments),
        compute: median(|c| c.compute),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::cpu::CpuTimeline;
    use crate::vk::query::SpanTiming;

    fn span(name: &str, depth: usize, start_ms: f64, ms: f64) -> SpanTiming {
        SpanTiming { name: name.into(), depth, ms, start_ms, cpu_start: None }
    }

    fn frame(gbuffer: f64) -> FrameReport {
        FrameReport {
            passes: vec![
                span("gbuffer", 0, 0.0, gbuffer),
                span("post", 0, gbuffer, 2.0),
                span("post/tonemap", 1, gbuffer, 1.5),
                span("post/tonemap/inner", 2, gbuffer, 1.0),
                span("post/fxaa", 1, gbuffer + 1.5, 0.5),
            ],
            cpu: Some(CpuTimeline::start()),
            ..Default::default()
        }
    }

    #[test]
    fn spans_nest_as_recorded_and_shares_are_of_the_median_frame() {
        let frames = [frame(1.0), frame(3.0), frame(2.0)];
        let report = ProfileReport::new(&RunInfo::default(), &frames, &frames[..1]);
        let names = |p: &[PassStats]| p.iter().map(|p| p.name.clone()).collect::<Vec<_>>();
        assert_eq!(names(&report.passes), ["gbuffer", "post"]);
        assert_eq!(names(&report.passes[1].children), ["post/tonemap", "post/fxaa"]);
        assert_eq!(names(&report.passes[1].children[0].children), ["post/tonemap/inner"]);
        assert_eq!(report.passes[0].stat, Stat { median_ms: 2.0, p95_ms: 3.0, max_ms: 3.0 });
        assert_eq!(report.frame_median_ms, 4.0);
        assert_eq!(report.passes[0].share, 0.5);
        assert_eq!(report.frames, 3);
        assert_eq!(report.warmup.first_frame_gpu_ms, 3.0);
        assert_eq!(report.warmup.gpu_ratio, 0.75);
    }

    #[test]
    fn the_panels_cpu_cost_sits_beside_its_pass_and_nowhere_else() {
        let mut with_panel = frame(1.0);
        with_panel.passes.push(span(PANEL_PASS, 0, 3.0, 0.5));
        let mut report = ProfileReport::new(&RunInfo::default(), &[with_panel.clone(), with_panel], &[]);
        assert!(report.set_panel_cpu(&[0.2, 0.4]));
        let panel = report.passes.iter().find(|p| p.name == PANEL_PASS).unwrap();
        assert_eq!(panel.cpu.map(|s| s.max_ms), Some(0.4));
        let json = serde_json::to_value(&report).unwrap();
        let with_cpu: Vec<&str> = json["passes"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| p.get("cpu").is_some())
            .map(|p| p["name"].as_str().unwrap())
            .collect();
        assert_eq!(with_cpu, [PANEL_PASS]);
        let mut without = ProfileReport::new(&RunInfo::default(), &[frame(1.0)], &[]);
        assert!(!without.set_panel_cpu(&[0.2]), "no panel pass: nothing to put the cost beside");
    }

    #[test]
    fn cpu_steps_serialize_as_an_object_in_frame_order() {
        let cpu = Ordered(vec![("submit".into(), Stat::default()), ("frame".into(), Stat::default())]);
        let json = serde_json::to_string(&cpu).unwrap();
        assert!(json.starts_with(r#"{"submit":{"median_ms":0.0"#), "{json}");
        assert!(json.find("submit") < json.find("frame"), "{json}");
    }
}
