//! piazza's command line. Everything it runs lives in the library; this file only parses and
//! reports.

use anyhow::Context as _;
use clap::{Args, Parser, Subcommand};
use piazza::app::headless::{calibrate_headless, render_headless, HeadlessDesc, HeadlessRender};
use piazza::app::output::{free_output_path, parse_size, scene_stem, write_png};
use piazza::app::overrides::{parse_post_arg, parse_tonemap, Overrides, PostList};
use piazza::app::viewer::{run_viewer, ViewerDesc};
use piazza::profile::calibration::Calibration;
use piazza::profile::report::{ProfileReport, RunInfo, ValidationSummary};
use piazza::profile::table::{pass_table, profile_table};
use piazza::profile::trace::chrome_trace_with_one_off;
use piazza::render::anisotropy::AnisotropicFilter;
use piazza::render::gpu_cull::CullingMode;
use piazza::scene::TonemapOperator;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const DEFAULT_SCENE: &str = "scenes/piazza.jsonc";

#[derive(Parser)]
#[command(name = "piazza", version, about = "A real-time deferred renderer and scene viewer on raw Vulkan")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Scene for the default `view` command.
    scene: Option<PathBuf>,
    #[command(flatten)]
    global: Global,
}

#[derive(Args, Clone)]
struct Global {
    /// Device to render with: an index or part of a name (see `piazza devices`).
    #[arg(long, global = true, value_name = "NAME|INDEX")]
    gpu: Option<String>,
    /// Run with the Khronos validation layer (synchronization validation on); prints the counts
    /// at exit and fails on any error.
    #[arg(long, global = true)]
    validation: bool,
    /// More logging (-v info, -vv debug).
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    verbose: u8,
}

#[derive(Subcommand)]
enum Command {
    /// Open the viewer (on a machine without a display: render to a PNG instead).
    View(ViewArgs),
    /// Render one frame headless to a PNG and print per-pass GPU times.
    Render(RenderArgs),
    /// Render many frames headless and print per-pass timing statistics.
    Profile(ProfileArgs),
    /// Compare two `profile --json` reports: each pass's median and p95 before and after, the
    /// change, and whether it is beyond the run-to-run spread; fails on a regression.
    ProfileDiff(ProfileDiffArgs),
    /// Load a scene and every file it names without a GPU; report problems.
    Check { scene: Option<PathBuf> },
    /// List the Vulkan devices.
    Devices,
    /// Print the frame's render graph for a scene: its passes, what each reads and writes, and
    /// the resources (text; `--json`, or `--dot` for Graphviz).
    Graph(GraphArgs),
    /// Score a render against a golden: the Render-Fidelity metric (dB) and FLIP's mean.
    Compare(CompareArgs),
}

#[derive(Args)]
struct CompareArgs {
    /// The render being judged (its alpha > 0 pixels are the ones the metric counts).
    candidate: PathBuf,
    /// The reference image, same size.
    golden: PathBuf,
    /// Write FLIP's error map as a heat map PNG (magma: black = same, yellow = most different).
    #[arg(long, value_name = "OUT.png")]
    diff: Option<PathBuf>,
}

/// Overrides of the scene's look, shared by `render` and `profile`.
#[derive(Args, Clone, Default)]
struct LookArgs {
    /// Replace the scene's post list: comma-separated sharpen, edges, fxaa, ascii, bloom (or none).
    #[arg(long, value_name = "LIST", value_parser = parse_post_arg)]
    post: Option<PostList>,
    /// Tonemapping operator: none, reinhard, aces, agx, uncharted2, khronos_neutral, aces_hill,
    /// aces_hill_exposure_boost.
    #[arg(long, value_name = "OP", value_parser = parse_tonemap)]
    tonemap: Option<TonemapOperator>,
    /// Turn screen-space ambient occlusion off (for comparison).
    #[arg(long)]
    no_ssao: bool,
    /// Debug view: albedo, normal, roughness, metallic, depth, ao, emissive, shadow, cascades,
    /// light_tiles, velocity (one full-screen view), or the overlays wireframe, bounds, axes,
    /// lights (repeat the flag, or separate with commas, to combine them).
    #[arg(long, value_name = "VIEW", value_parser = parse_debug_view_name)]
    debug_view: Vec<String>,
    /// Anti-aliasing: taa (temporal, jittered frames against a history), fxaa (in the post
    /// chain), or none; replaces the scene's `anti_aliasing` setting and its post list's fxaa.
    #[arg(long, value_name = "taa|fxaa|none")]
    aa: Option<piazza::scene::AntiAliasing>,
}

/// One `--debug-view` value, checked name by name (combinations are checked in `overrides`).
fn parse_debug_view_name(s: &str) -> Result<String, String> {
    piazza::render::debug::DebugSettings::from_names(&[s])?;
    Ok(s.to_string())
}

impl LookArgs {
    fn overrides(&self) -> anyhow::Result<Overrides> {
        let debug = if self.debug_view.is_empty() {
            None
        } else {
            Some(
                piazza::render::debug::DebugSettings::from_names(&self.debug_view)
                    .map_err(|e| anyhow::anyhow!("--debug-view: {e}"))?,
            )
        };
        Ok(Overrides {
            post: self.post.clone().map(|p| p.0),
            tonemap: self.tonemap,
            no_ssao: self.no_ssao,
            debug,
            anti_aliasing: self.aa,
        })
    }
}

/// How the renderer is set up: where culling runs and who filters textures (view, render, profile).
#[derive(Args, Clone)]
struct RendererArgs {
    /// Draw every object, visible or not (to compare against frustum culling); `--culling none`.
    #[arg(long)]
    no_culling: bool,
    /// Where frustum culling runs: gpu (compute pass and indirect draws; the default where the
    /// device supports them, else cpu), cpu (sorted draw list), none.
    #[arg(long, value_name = "gpu|cpu|none", conflicts_with = "no_culling")]
    culling: Option<CullingMode>,
    /// Who filters textures anisotropically: the shader (trilinear probes along the footprint)
    /// on a CPU device such as lavapipe, the sampler on a GPU (auto), or the one named.
    #[arg(long, default_value = "auto", value_name = "auto|sampler|shader")]
    anisotropy: AnisotropicFilter,
    /// Occlusion culling (two-phase, against a depth pyramid of this frame's depth; with GPU
    /// culling): on (the default) or off, for comparison (the image is the same).
    #[arg(long, default_value = "on", value_parser = ["on", "off"])]
    occlusion: String,
    /// Shadow maps re-rendered only when their light, view or a caster in them changed: on (the
    /// default) or off, for comparison (the image is the same).
    #[arg(long, default_value = "on", value_parser = ["on", "off"])]
    shadow_cache: String,
    /// At most N shadow cascades re-rendered a frame because the light turned or a caster in
    /// them moved; the others keep their map (sampled with the view it was rendered with, so
    /// the shadow lags by at most 4 frames). `all` (the default for render and profile)
    /// re-renders every one; the viewer's default is 1 on a CPU device such as lavapipe, all
    /// on a GPU.
    #[arg(long, value_name = "N|all", value_parser = parse_shadow_budget)]
    shadow_budget: Option<ShadowBudget>,
    /// Render at this fraction of the output size per axis (0.25..1), upscaled by TAA to the
    /// output: every pass before TAA shades fewer pixels; the post chain, HUD and panel after it
    /// run at the output size. Needs TAA (`--aa taa`); ignored with FXAA or none.
    #[arg(long, default_value_t = 1.0, value_name = "0.25..1", value_parser = parse_render_scale)]
    render_scale: f32,
}

/// `--aa` of `view`: an anti-aliasing, or `scene` (`None`: the scene's own).
#[derive(Clone, Copy, Debug)]
struct ViewAntiAliasing(Option<piazza::scene::AntiAliasing>);

fn parse_view_aa(text: &str) -> Result<ViewAntiAliasing, String> {
    match text {
        "scene" => Ok(ViewAntiAliasing(None)),
        other => other.parse().map(|aa| ViewAntiAliasing(Some(aa))),
    }
}

fn parse_target_fps(text: &str) -> Result<f64, String> {
    let fps: f64 = text.parse().map_err(|_| format!("`{text}` is not a number"))?;
    if fps.is_finite() && (0.0..=1000.0).contains(&fps) {
        Ok(fps)
    } else {
        Err(format!("{fps} is outside 0..1000 (0 turns dynamic resolution off)"))
    }
}

/// `--shadow-budget`: a number of cascades a frame, or every due one.
#[derive(Clone, Copy, Debug, PartialEq)]
struct ShadowBudget(Option<u32>);

fn parse_shadow_budget(text: &str) -> Result<ShadowBudget, String> {
    match text {
        "all" => Ok(ShadowBudget(None)),
        n => n
            .parse()
            .map(|n| ShadowBudget(Some(n)))
            .map_err(|_| format!("`{n}` is neither a count of cascades nor `all`")),
    }
}

fn parse_time_step(text: &str) -> Result<f64, String> {
    let step: f64 = text.parse().map_err(|_| format!("`{text}` is not a number"))?;
    if step.is_finite() && step > 0.0 && step <= 60.0 {
        Ok(step)
    } else {
        Err(format!("{step} is outside (0, 60] seconds"))
    }
}

fn parse_render_scale(text: &str) -> Result<f32, String> {
    let scale: f32 = text.parse().map_err(|_| format!("`{text}` is not a number"))?;
    if (piazza::render::MIN_RENDER_SCALE..=1.0).contains(&scale) {
        Ok(scale)
    } else {
        Err(format!("{scale} is outside {}..1", piazza::render::MIN_RENDER_SCALE))
    }
}

impl RendererArgs {
    fn culling_mode(&self) -> CullingMode {
        culling_mode(self.culling, self.no_culling)
    }

    fn occlusion(&self) -> bool {
        self.occlusion == "on"
    }

    fn shadow_cache(&self) -> bool {
        self.shadow_cache == "on"
    }

    fn viewer_shadow_budget(&self) -> piazza::app::viewer::ShadowBudget {
        use piazza::app::viewer::ShadowBudget as B;
        match self.shadow_budget {
            None => B::DeviceDefault,
            Some(ShadowBudget(None)) => B::All,
            Some(ShadowBudget(Some(n))) => B::Cascades(n),
        }
    }
}

impl Default for RendererArgs {
    fn default() -> RendererArgs {
        RendererArgs {
            no_culling: false,
            culling: None,
            anisotropy: AnisotropicFilter::Auto,
            occlusion: "on".into(),
            shadow_cache: "on".into(),
            shadow_budget: None,
            render_scale: 1.0,
        }
    }
}

#[derive(Args)]
struct ViewArgs {
    scene: Option<PathBuf>,
    /// Wait for vertical sync (FIFO); `off` prefers MAILBOX, then IMMEDIATE.
    #[arg(long, default_value = "on", value_parser = ["on", "off"])]
    vsync: String,
    /// Window size in pixels.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    size: (u32, u32),
    /// Camera to start from (default: the scene's first).
    #[arg(long)]
    camera: Option<String>,
    /// KHR_materials_variants variant to start with (the workbench panel's Variants menu
    /// switches it live).
    #[arg(long, value_name = "NAME")]
    variant: Option<String>,
    #[command(flatten)]
    renderer: RendererArgs,
    /// Scene time to start at, in seconds.
    #[arg(long, default_value_t = 0.0)]
    time: f64,
    /// Start with scene time paused (P resumes).
    #[arg(long)]
    paused: bool,
    /// Anti-aliasing: taa (the default: jittered frames against a history, which also
    /// upscales), fxaa (in the post chain), none, or scene (as the scene file says, which is
    /// what `render` draws).
    #[arg(long, default_value = "taa", value_name = "taa|fxaa|none|scene", value_parser = parse_view_aa)]
    aa: ViewAntiAliasing,
    /// Dynamic resolution: the render scale follows the GPU's frame times to hold N frames a
    /// second (with TAA), back to 1 on a still view; 0 turns it off. Default: 15 on a CPU device
    /// such as lavapipe, off on a GPU.
    #[arg(long, value_name = "N", value_parser = parse_target_fps)]
    target_fps: Option<f64>,
    /// GLSL folder to watch for shader hot reload (default: the glsl/ folder of the checkout
    /// piazza was built from, when it exists).
    #[arg(long, value_name = "DIR")]
    shaders: Option<PathBuf>,
    /// Close after N frames (tests under Xvfb).
    #[arg(long, hide = true, alias = "max-frames", value_name = "N")]
    exit_after_frames: Option<u64>,
    /// Timed key, mouse, resize and screenshot events, one per line (`-`: stdin, as they
    /// arrive); the format is in src/app/script.rs.
    #[arg(long, hide = true, value_name = "FILE")]
    input_script: Option<PathBuf>,
    /// Write a screenshot after frame N.
    #[arg(long, hide = true, value_name = "N")]
    screenshot_at: Option<u64>,
    /// Where --screenshot-at writes (default: piazza-YYYYMMDD-HHMMSS.png here).
    #[arg(long, hide = true, requires = "screenshot_at", value_name = "FILE")]
    screenshot_path: Option<PathBuf>,
}

impl ViewArgs {
    /// `piazza [SCENE]` with no subcommand.
    fn defaults(scene: Option<PathBuf>) -> ViewArgs {
        ViewArgs {
            scene,
            vsync: "on".into(),
            size: (1280, 720),
            camera: None,
            variant: None,
            renderer: RendererArgs::default(),
            time: 0.0,
            paused: false,
            aa: ViewAntiAliasing(Some(piazza::scene::AntiAliasing::Taa)),
            target_fps: None,
            shaders: None,
            exit_after_frames: None,
            input_script: None,
            screenshot_at: None,
            screenshot_path: None,
        }
    }
}

#[derive(Args)]
struct RenderArgs {
    scene: Option<PathBuf>,
    /// Output PNG (written even if it exists). Default: `<scene>.png` here, never overwriting.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Image size (default 1280x720, or the scenario's dimensions).
    #[arg(long, value_parser = parse_size)]
    size: Option<(u32, u32)>,
    /// Scene time in seconds (advanced in fixed 1/60 s steps, so it is reproducible).
    #[arg(long, default_value_t = 0.0)]
    time: f64,
    /// Which glTF animation clips play: all (the default), none (the rest pose), a clip's name
    /// or its index.
    #[arg(long, value_name = "NAME|INDEX|all|none")]
    animation: Option<String>,
    /// Loop each clip at its duration, as the glTF Sample Viewer plays them (default: each
    /// channel holds its last keyframe once it ends).
    #[arg(long = "loop")]
    looping: bool,
    /// Draw every glTF that has KHR_materials_variants with this variant (`piazza check MODEL`
    /// lists them; `default`: each primitive's own material, the default).
    #[arg(long, value_name = "NAME")]
    variant: Option<String>,
    /// Camera to render through (default: the scene's first).
    #[arg(long)]
    camera: Option<String>,
    #[command(flatten)]
    renderer: RendererArgs,
    /// Light every pixel with every light (to compare against light tiles; same image).
    #[arg(long)]
    no_light_culling: bool,
    /// Frame the model as this Render-Fidelity scenario does (camera, size, background);
    /// `--size` overrides its dimensions.
    #[arg(long, value_name = "SCENARIO.json")]
    scenario: Option<PathBuf>,
    /// The scenario's HDR environment instead of its `lighting` (the packed scenarios name
    /// `lightroom_14b.hdr`, which is not shipped).
    #[arg(long, value_name = "HDR", requires = "scenario")]
    env: Option<PathBuf>,
    /// Render this many times larger and shrink the image (see `--resolve`): anti-aliased edges
    /// and coverage in alpha.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=4), value_name = "N")]
    supersample: u32,
    /// How `--supersample` shrinks: box (each pixel the mean of its N x N samples in linear
    /// light, the reference anti-aliasing is measured against) or lanczos (Lanczos3 on sRGB
    /// values, as the Render-Fidelity thumbnails were made; what scripts/fidelity.py uses).
    #[arg(long, default_value = "box", value_parser = ["box", "lanczos"])]
    resolve: String,
    /// Capture the rendered frame with RenderDoc and print the capture's path (run under
    /// RenderDoc: `renderdoccmd capture -w -d . piazza render SCENE --capture`).
    #[arg(long)]
    capture: bool,
    #[command(flatten)]
    looks: LookArgs,
}

#[derive(Args)]
struct ProfileArgs {
    scene: Option<PathBuf>,
    /// Frames measured after the warm-up frames.
    #[arg(long, default_value_t = 120)]
    frames: usize,
    /// Advance the scene's clock by SECONDS between measured frames (from 0), so its script,
    /// animations and lights move as in the viewer (which steps by its frame time); without it
    /// every frame shows time 0.
    #[arg(long, value_name = "SECONDS", value_parser = parse_time_step)]
    time_step: Option<f64>,
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    size: (u32, u32),
    /// Frames rendered and discarded first (the first includes shader compilation).
    #[arg(long, default_value_t = 3, value_name = "N")]
    warmup: usize,
    /// Write the measured frames as Chrome trace-event JSON (Perfetto, chrome://tracing).
    #[arg(long, value_name = "OUT.json")]
    trace: Option<PathBuf>,
    /// Print one JSON object on stdout instead of the table (schema: docs/performance.md).
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    renderer: RendererArgs,
    /// Light every pixel with every light (to compare against light tiles; same image).
    #[arg(long)]
    no_light_culling: bool,
    /// Report the process's resident and peak memory after the upload and frames 1, 10, 100,
    /// 1000, ... and the last (Linux: /proc/self/status).
    #[arg(long)]
    memory: bool,
    /// Also time the floor passes at the same size (a null pass into each target format, a copy
    /// of one target to another, N fetches per pixel) and state every pass as a multiple of the
    /// copy floor. Each floor pass is timed REPEATS times (default 15) and its median kept.
    #[arg(long, num_args = 0..=1, default_missing_value = "15", value_name = "REPEATS")]
    calibrate: Option<usize>,
    /// Draw the workbench panel over every frame, as the viewer does on F1 (sections open, a
    /// fixed input): its GPU pass `panel` and its CPU cost (egui's layout and tessellation)
    /// join the table and the JSON.
    #[arg(long)]
    panel: bool,
    /// Capture measured frame N (1 = the first after the warm-up) with RenderDoc and print the
    /// capture's path (run under RenderDoc: `renderdoccmd capture -w -d . piazza profile ...`).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    capture: Option<u64>,
    /// Add each pass's pipeline statistics (vertex-shader, clipping primitives, fragment-shader
    /// and compute-shader invocations; medians over the measured frames) to the table, the JSON
    /// (`pipeline`) and the trace (args.pipeline). The queries cost some GPU time of their own.
    #[arg(long)]
    stats: bool,
    #[command(flatten)]
    looks: LookArgs,
}

/// Rust ignores SIGPIPE, so printing into a closed pipe (`piazza render ... | head -1`) would
/// make `println!` panic; like other Unix tools, piazza ends quietly instead.
fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first in main, before any thread exists; SIG_DFL is always a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    restore_sigpipe();
    let cli = Cli::parse();
    let level = match cli.global.verbose {
        0 => "warn",
        1 => "info",
        _ => "debug",
    };
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or(level)).format_timestamp(None).init();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("piazza: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    let global = cli.global.clone();
    match cli.command {
        None => view(ViewArgs::defaults(cli.scene), &global),
        Some(Command::View(mut args)) => {
            args.scene = args.scene.or(cli.scene);
            view(args, &global)
        }
        Some(Command::Render(args)) => render(args, &global),
        Some(Command::Profile(args)) => profile(args, &global),
        Some(Command::Check { scene }) => check(&scene.unwrap_or_else(|| PathBuf::from(DEFAULT_SCENE))),
        Some(Command::Devices) => devices(&global),
        Some(Command::Graph(args)) => graph(&args, &global),
        Some(Command::ProfileDiff(args)) => profile_diff(&args),
        Some(Command::Compare(args)) => compare(&args),
    }
}

/// `--culling` and `--no-culling` as one mode (clap rejects both together).
fn culling_mode(culling: Option<CullingMode>, no_culling: bool) -> CullingMode {
    if no_culling {
        CullingMode::None
    } else {
        culling.unwrap_or_default()
    }
}

fn has_display() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"].iter().any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}

fn view(args: ViewArgs, global: &Global) -> anyhow::Result<ExitCode> {
    if !has_display() {
        eprintln!(
            "piazza: no display (DISPLAY/WAYLAND_DISPLAY unset): rendering to a PNG instead of opening the viewer"
        );
        let render_args = RenderArgs {
            scene: args.scene,
            output: None,
            size: Some(args.size),
            time: args.time,
            animation: None,
            looping: false,
            variant: args.variant,
            camera: args.camera,
            renderer: args.renderer,
            no_light_culling: false,
            scenario: None,
            env: None,
            supersample: 1,
            resolve: "box".into(),
            capture: false,
            looks: LookArgs::default(),
        };
        return render(render_args, global);
    }
    let desc = ViewerDesc {
        validation: global.validation,
        gpu: global.gpu.clone(),
        vsync: args.vsync == "on",
        size: args.size,
        camera: args.camera,
        variant: args.variant,
        time: args.time,
        paused: args.paused,
        max_frames: args.exit_after_frames,
        input_script: args.input_script,
        screenshot_at: args.screenshot_at,
        screenshot_path: args.screenshot_path,
        shaders: args.shaders.or_else(piazza::shaders::reload::checkout_dir),
        culling: args.renderer.culling_mode(),
        occlusion: args.renderer.occlusion(),
        shadow_cache: args.renderer.shadow_cache(),
        shadow_budget: args.renderer.viewer_shadow_budget(),
        render_scale: args.renderer.render_scale,
        anti_aliasing: args.aa.0,
        target_fps: args.target_fps,
        anisotropic_filter: args.renderer.anisotropy,
        ..ViewerDesc::new(args.scene.unwrap_or_else(|| PathBuf::from(DEFAULT_SCENE)))
    };
    let counts = run_viewer(desc)?;
    Ok(validation_summary(counts.as_deref(), false))
}

fn render(args: RenderArgs, global: &Global) -> anyhow::Result<ExitCode> {
    let scene_path = args.scene.clone().unwrap_or_else(|| PathBuf::from(DEFAULT_SCENE));
    let output = match &args.output {
        Some(path) => path.clone(),
        None => free_output_path(Path::new("."), &scene_stem(&scene_path)),
    };
    let scenario = match &args.scenario {
        Some(path) => {
            let mut scenario = piazza::scene::scenario::Scenario::load(path)?;
            if let Some(env) = &args.env {
                scenario.lighting = Some(env.clone());
            }
            Some(scenario)
        }
        None => None,
    };
    let size = args.size.or(scenario.as_ref().map(|s| s.size)).unwrap_or((1280, 720));
    let ss = args.supersample;
    let result = render_headless(&HeadlessDesc {
        scene: scene_path.clone(),
        size: (size.0 * ss, size.1 * ss),
        time: args.time,
        time_step: None,
        animation: args.animation.clone(),
        looping: args.looping,
        variant: args.variant.clone(),
        camera: args.camera.clone(),
        validation: global.validation,
        gpu: global.gpu.clone(),
        // The timed frame follows one that compiles the shaders, so its numbers are steady ones.
        warmup_frames: 1,
        frames: 1,
        culling: args.renderer.culling_mode(),
        occlusion: args.renderer.occlusion(),
        shadow_cache: args.renderer.shadow_cache(),
        shadow_budget: args.renderer.shadow_budget.and_then(|b| b.0),
        render_scale: args.renderer.render_scale,
        light_culling: !args.no_light_culling,
        anisotropic_filter: args.renderer.anisotropy,
        overrides: args.looks.overrides()?,
        memory: false,
        scenario: scenario.clone(),
        panel: false,
        describe_graph: false,
        // The kept frame is the one written to the PNG.
        capture_frame: args.capture.then_some(1),
        pipeline_stats: false,
    })?;
    let rendered = piazza::compare::RgbaImage::new(result.image.width, result.image.height, result.image.to_srgb8())
        .context("reading back the output image")?;
    let image = match args.resolve.as_str() {
        "lanczos" => piazza::compare::resize::resize_premultiplied(&rendered, size.0, size.1),
        _ => piazza::compare::resize::box_resolve_linear(&rendered, ss),
    };
    write_png(&output, image.width, image.height, &image.data)?;
    println!("wrote {} ({}x{}) on {}", output.display(), image.width, image.height, result.device_name);
    print!("{}", pass_table(&result.reports));
    print_capture(&result);
    Ok(validation_exit(&result))
}

/// The path of the RenderDoc capture was written (stderr: profile's stdout may be JSON).
fn print_capture(result: &HeadlessRender) {
    if let Some(path) = &result.capture {
        eprintln!("piazza: wrote RenderDoc capture {}", path.display());
    }
}

fn profile(args: ProfileArgs, global: &Global) -> anyhow::Result<ExitCode> {
    let scene = args.scene.unwrap_or_else(|| PathBuf::from(DEFAULT_SCENE));
    if let Some(n) = args.capture.filter(|&n| n as usize > args.frames.max(1)) {
        anyhow::bail!("--capture {n}: the profile measures {} frames (--frames)", args.frames.max(1));
    }
    let result = render_headless(&HeadlessDesc {
        scene: scene.clone(),
        size: args.size,
        time: 0.0,
        time_step: args.time_step,
        animation: None,
        looping: false,
        variant: None,
        camera: None,
        validation: global.validation,
        gpu: global.gpu.clone(),
        warmup_frames: args.warmup,
        frames: args.frames.max(1),
        culling: args.renderer.culling_mode(),
        occlusion: args.renderer.occlusion(),
        shadow_cache: args.renderer.shadow_cache(),
        shadow_budget: args.renderer.shadow_budget.and_then(|b| b.0),
        render_scale: args.renderer.render_scale,
        light_culling: !args.no_light_culling,
        anisotropic_filter: args.renderer.anisotropy,
        overrides: args.looks.overrides()?,
        memory: args.memory,
        scenario: None,
        panel: args.panel,
        describe_graph: false,
        capture_frame: args.capture.map(|n| n as usize),
        pipeline_stats: args.stats,
    })
    .context("profiling")?;
    print_capture(&result);
    let run = RunInfo {
        device: result.device_name.clone(),
        scene: scene.display().to_string(),
        size: [args.size.0, args.size.1],
        warmup_frames: args.warmup,
        culling: args.renderer.culling_mode() != CullingMode::None,
        culling_mode: result.culling_mode.name().to_string(),
        occlusion: args.renderer.occlusion() && result.culling_mode == CullingMode::Gpu,
        anisotropy: result.anisotropic_filter.name().to_string(),
        load_ms: result.load_ms,
        setup_ms: result.setup_ms,
    };
    let mut report =
        ProfileReport::new(&run, &result.reports, &result.warmup_reports).with_one_off(&result.one_off_reports);
    report.validation =
        result.validation.as_ref().map(|c| ValidationSummary { errors: c.errors(), warnings: c.warnings() });
    report.memory = args.memory.then(|| piazza::profile::memory::checkpoints(&result.memory));
    if let Some(repeats) = args.calibrate {
        let (floors, counts) = calibrate_headless(args.size, repeats, global.gpu.clone(), global.validation)?;
        report.calibration = Some(Calibration::new(&floors, &report.passes));
        if let (Some(v), Some(c)) = (report.validation.as_mut(), counts) {
            v.errors += c.errors();
            v.warnings += c.warnings();
        }
    }
    if args.panel && !report.set_panel_cpu(&result.panel_cpu_ms) {
        anyhow::bail!("profile --panel: no frame recorded the panel pass");
    }
    if let Some(path) = &args.trace {
        let trace = chrome_trace_with_one_off(&result.device_name, &result.one_off_reports, &result.reports);
        std::fs::write(path, serde_json::to_vec(&trace)?).with_context(|| format!("writing {}", path.display()))?;
        eprintln!("piazza: wrote {} ({} frames, GPU spans aligned at submit)", path.display(), result.reports.len());
    }
    if args.json {
        // stdout holds the JSON object alone; the validation counts are inside it.
        println!("{}", serde_json::to_string_pretty(&report)?);
        let errors = report.validation.as_ref().map_or(0, |v| v.errors);
        return Ok(if errors > 0 { ExitCode::FAILURE } else { ExitCode::SUCCESS });
    }
    print!("{}", profile_table(&report));
    Ok(validation_exit(&result))
}

/// Prints the validation summary when the layer was on; non-zero exit on any error.
fn validation_exit(result: &HeadlessRender) -> ExitCode {
    validation_summary(result.validation.as_deref(), false)
}

/// Prints `validation: N errors, M warnings` (to stderr where stdout holds data a tool reads)
/// when the layer was on; the exit code fails on any error.
fn validation_summary(counts: Option<&piazza::vk::debug::ValidationCounts>, to_stderr: bool) -> ExitCode {
    let Some(counts) = counts else { return ExitCode::SUCCESS };
    let line = format!("validation: {} errors, {} warnings", counts.errors(), counts.warnings());
    if to_stderr {
        eprintln!("{line}");
    } else {
        println!("{line}");
    }
    if counts.errors() > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

#[derive(Args)]
struct ProfileDiffArgs {
    /// The report before (`piazza profile --json > base.json`).
    base: PathBuf,
    /// The report after.
    new: PathBuf,
    /// A pass slower by more than this many percent, and by more than the spread, is a
    /// regression: the exit status is then 1.
    #[arg(long, default_value_t = 5.0, value_name = "PCT")]
    threshold: f64,
}

fn profile_diff(args: &ProfileDiffArgs) -> anyhow::Result<ExitCode> {
    use piazza::profile::diff::{diff, load, table};
    let (base, new) = (load(&args.base)?, load(&args.new)?);
    let (base_name, new_name) = (args.base.display().to_string(), args.new.display().to_string());
    let deltas = diff((&base_name, &base), (&new_name, &new))?;
    print!("{}", table(&deltas, args.threshold));
    let regressed: Vec<&str> = deltas.iter().filter(|d| d.regressed(args.threshold)).map(|d| d.name.as_str()).collect();
    if regressed.is_empty() {
        println!("no pass is more than {}% slower beyond the spread", args.threshold);
        Ok(ExitCode::SUCCESS)
    } else {
        println!("regressed past {}%: {}", args.threshold, regressed.join(", "));
        Ok(ExitCode::FAILURE)
    }
}

#[derive(Args)]
struct GraphArgs {
    /// Scene or model file (default: the demo).
    scene: Option<PathBuf>,
    /// The frame's size (the transients' sizes follow it).
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    size: (u32, u32),
    /// `{"passes": [{"name", "queue", "reads", "writes"}], "imported": [...], "resources": [...]}`.
    #[arg(long, conflicts_with = "dot")]
    json: bool,
    /// A Graphviz digraph (`piazza graph --dot | dot -Tsvg > frame.svg`).
    #[arg(long)]
    dot: bool,
    #[command(flatten)]
    renderer: RendererArgs,
    #[command(flatten)]
    looks: LookArgs,
}

/// Renders two frames of the scene and prints the second's graph: a steady frame's (the first
/// also fills new buffers and uploads what the scene starts with).
fn graph(args: &GraphArgs, global: &Global) -> anyhow::Result<ExitCode> {
    let scene = args.scene.clone().unwrap_or_else(|| PathBuf::from(DEFAULT_SCENE));
    let result = render_headless(&HeadlessDesc {
        scene,
        size: args.size,
        time: 0.0,
        time_step: None,
        animation: None,
        looping: false,
        variant: None,
        camera: None,
        validation: global.validation,
        gpu: global.gpu.clone(),
        warmup_frames: 1,
        frames: 1,
        culling: args.renderer.culling_mode(),
        occlusion: args.renderer.occlusion(),
        shadow_cache: args.renderer.shadow_cache(),
        shadow_budget: args.renderer.shadow_budget.and_then(|b| b.0),
        render_scale: args.renderer.render_scale,
        light_culling: true,
        anisotropic_filter: args.renderer.anisotropy,
        overrides: args.looks.overrides()?,
        memory: false,
        scenario: None,
        panel: false,
        describe_graph: true,
        capture_frame: None,
        pipeline_stats: false,
    })?;
    let view = result.graph.as_ref().context("the frame recorded no graph")?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&view.to_json())?);
    } else if args.dot {
        print!("{}", view.to_dot());
    } else {
        print!("{}", view.to_text());
        if let Some(report) = result.reports.last() {
            println!("{}", report.graph.summary());
        }
    }
    // stdout holds the graph alone (JSON or DOT a tool reads); the validation line goes beside.
    Ok(validation_summary(result.validation.as_deref(), true))
}

fn check(scene: &Path) -> anyhow::Result<ExitCode> {
    let report = piazza::scene::check_scene(scene);
    println!("{}", report.summary.trim_end());
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    for e in &report.errors {
        eprintln!("error: {e}");
    }
    Ok(if report.is_ok() { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}

fn compare(args: &CompareArgs) -> anyhow::Result<ExitCode> {
    use piazza::compare::{compare, rf_metric, RgbaImage};
    let candidate = RgbaImage::load_png(&args.candidate)?;
    let golden = RgbaImage::load_png(&args.golden)?;
    let (result, map) = compare(&candidate, &golden)?;
    let rf = &result.rf;
    println!(
        "render-fidelity: {:.2} dB over {} px ({}; pass line {} dB)",
        rf.db(),
        rf.counted,
        if rf.passes() { "pass" } else { "FAIL" },
        rf_metric::PASS_DB
    );
    println!("flip mean: {:.4}", result.flip_mean);
    let sil = piazza::compare::silhouette::silhouette(&candidate, &golden);
    println!("silhouette iou: {:.4} (alpha > 0.5)", sil.iou);
    if rf.degenerate {
        eprintln!("piazza: warning: the candidate is uniformly black or white; the generator refuses such an image");
    }
    if let Some(path) = &args.diff {
        write_png(path, map.width, map.height, &map.heat_map_rgba8())?;
        println!("wrote {} (FLIP heat map)", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn devices(global: &Global) -> anyhow::Result<ExitCode> {
    let instance = piazza::vk::Instance::new(&piazza::vk::InstanceDesc {
        validation: global.validation,
        surface_extensions: vec![],
        max_api: None,
    })?;
    let devices = piazza::vk::physical::list_devices(&instance)?;
    if devices.is_empty() {
        println!("no Vulkan devices (install mesa-vulkan-drivers for lavapipe, or a GPU driver)");
    }
    let chosen = piazza::vk::physical::choose_device(&devices, global.gpu.as_deref()).ok().map(|d| d.index);
    for d in &devices {
        println!("{}{}", d.summary(), if Some(d.index) == chosen { "  <- chosen" } else { "" });
    }
    Ok(ExitCode::SUCCESS)
}
