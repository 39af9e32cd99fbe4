//! The viewer's state once the window exists: the Vulkan objects, the scene, the camera and the
//! frame loop; what each action does. `viewer.rs` turns window events into calls here.

use super::capture::NextFrameCapture;
use super::clock::SceneClock;
use super::dynamic_resolution::DynamicResolution;
use super::headless::load_scene;
use super::input::InputState;
use super::keymap::{help_text, Action};
use super::rig::{CameraRig, ControllerKind, SceneSphere};
use super::screenshot::{default_dir, take_screenshot, ShotTarget};
use super::shader_watch::ShaderWatch;
use super::toggles::Toggles;
use super::viewer::{ShadowBudget, ViewerDesc};
use super::watch::Watcher;
use super::workbench::{self, PanelInputs, Settings, Workbench};
use crate::assets::Assets;
use crate::render::present::PresentTarget;
use crate::render::recovery::FaultPoint;
use crate::render::scene_upload::SceneGpu;
use crate::render::{Renderer, RendererDesc};
use crate::scene::Scene;
use crate::vk::swapchain::{Surface, Swapchain};
use crate::vk::{Context, ContextDesc, VkError, VkResult};
use anyhow::Context as _;
use ash::vk;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

/// A frame longer than this (a stall, a breakpoint) moves the camera as if it were this long.
const MAX_FRAME_SECONDS: f32 = 0.1;
const TITLE_INTERVAL: Duration = Duration::from_millis(500);

/// Teardown order: renderer, swapchain, surface, context, then the window the surface used.
pub struct Session {
    renderer: Renderer,
    swapchain: Option<Swapchain>,
    surface: Arc<Surface>,
    pub ctx: Context,
    pub window: Arc<Window>,
    desc: ViewerDesc,
    scene: Scene,
    assets: Assets,
    gpu_scene: SceneGpu,
    rig: CameraRig,
    clock: SceneClock,
    pub input: InputState,
    watcher: Watcher,
    /// Shader hot reload, when there is a GLSL folder to watch.
    shader_watch: Option<ShaderWatch>,
    /// Frames presented so far.
    pub frames: u64,
    last_frame: Instant,
    last_title: Instant,
    needs_resize: bool,
    pub minimised: bool,
    /// Screenshots to write after the next presented frame.
    shots: Vec<ShotTarget>,
    /// RenderDoc captures of the next frame (F12), where piazza runs under RenderDoc.
    capture: NextFrameCapture,
    /// Parts of the frame the number keys turned off.
    toggles: Toggles,
    show_hud: bool,
    show_help: bool,
    /// The last frame's error, so a failure that repeats every frame is printed once.
    last_frame_error: Option<String>,
    /// The egui panel (F1); no Vulkan of its own (the renderer's `panel` pass draws it).
    pub workbench: Workbench,
    /// The render scale's controller (`--target-fps`), when dynamic resolution is on.
    dynamic_resolution: Option<DynamicResolution>,
    /// What the last frame showed, to tell a still view from a moving one.
    last_view: Option<LastView>,
    /// The scene's variant revision the renderer's object list was last built at: a variant
    /// switch changes draws' materials, which the frame's object changes do not say.
    drawn_variants: u64,
}

/// What dynamic resolution compares a frame with to tell whether anything on screen moved
/// (objects say so themselves, through the frame's object changes).
struct LastView {
    view_proj: glam::Mat4,
    lights: Vec<crate::render::Light>,
    /// Each deformed mesh's morph weights and joint matrices.
    poses: Vec<(Vec<f32>, Vec<glam::Mat4>)>,
}

fn sphere(scene: &Scene, assets: &Assets) -> SceneSphere {
    let (center, radius) = scene.bounding_sphere(assets);
    SceneSphere { center, radius }
}

impl Session {
    pub fn new(event_loop: &ActiveEventLoop, desc: &ViewerDesc) -> anyhow::Result<Session> {
        let (mut scene, assets) = load_scene(&desc.scene, desc.camera.as_deref(), desc.time)?;
        if let Some(name) = &desc.variant {
            scene.choose_variant(name).map_err(|e| anyhow::anyhow!("--variant {name}: {e}"))?;
        }
        let attributes = Window::default_attributes()
            .with_title(format!("{} - piazza", scene.name))
            .with_inner_size(winit::dpi::PhysicalSize::new(desc.size.0, desc.size.1));
        let window = Arc::new(event_loop.create_window(attributes).context("creating the window")?);
        let display = event_loop.display_handle().context("display handle")?.as_raw();
        let surface_extensions = ash_window::enumerate_required_extensions(display)
            .context("surface extensions")?
            .iter()
            // SAFETY: ash-window returns pointers to static extension-name strings.
            .map(|&p| unsafe { std::ffi::CStr::from_ptr(p) })
            .collect();
        let ctx = Context::new(&ContextDesc {
            validation: desc.validation,
            gpu: desc.gpu.clone(),
            surface_extensions,
            max_api: None,
        })?;
        let handle = window.window_handle().context("window handle")?.as_raw();
        let surface = Surface::new(&ctx.instance, display, handle)?;
        let size = window.inner_size();
        let extent = vk::Extent2D { width: size.width.max(1), height: size.height.max(1) };
        let swapchain = Swapchain::new(&ctx.device, &surface, extent, desc.vsync, None)?;
        let (renderer, gpu_scene) = new_renderer(&ctx, swapchain.extent, &assets, &scene, desc)?;
        let camera = scene.camera(&assets);
        let drawn_variants = scene.variant_revision();
        let rig =
            CameraRig::new(ControllerKind::Orbit, &camera.world, camera.camera.projection, sphere(&scene, &assets));
        let now = Instant::now();
        let watcher = Watcher::for_scene(&desc.scene);
        println!(
            "viewer: {} ({} scene files watched under {}); H for help",
            scene.name,
            watcher.len(),
            watcher.root().display()
        );
        let shader_watch = desc.shaders.as_deref().and_then(|root| match ShaderWatch::new(root) {
            Ok(w) => {
                println!("shaders: hot reload on, {} files watched under {}", w.len(), w.root().display());
                Some(w)
            }
            Err(e) => {
                eprintln!("shaders: no hot reload: {e}");
                None
            }
        });
        let mut workbench = Workbench::new(&window);
        if desc.input_script.is_some() {
            workbench.use_frame_clock(); // scripted clicks and drags are timed in frames
        }
        let dynamic_resolution = dynamic_resolution(desc, &ctx.device.info);
        Ok(Session {
            workbench,
            renderer,
            swapchain: Some(swapchain),
            surface,
            ctx,
            window,
            desc: desc.clone(),
            scene,
            assets,
            gpu_scene,
            rig,
            clock: SceneClock::new(desc.time, desc.paused, now),
            input: InputState::default(),
            watcher,
            shader_watch,
            frames: 0,
            last_frame: now,
            last_title: now - TITLE_INTERVAL,
            needs_resize: false,
            minimised: false,
            shots: Vec::new(),
            capture: NextFrameCapture::new(),
            toggles: Toggles { occlusion: desc.occlusion, ..Toggles::default() },
            show_hud: false,
            show_help: false,
            last_frame_error: None,
            dynamic_resolution,
            last_view: None,
            drawn_variants,
        })
    }

    /// The window's size changed; 0 in either dimension means minimised (nothing to draw into).
    pub fn resized(&mut self, width: u32, height: u32) {
        self.minimised = width == 0 || height == 0;
        self.needs_resize = true;
    }

    pub fn request_screenshot(&mut self, target: ShotTarget) {
        self.shots.push(target);
    }

    /// A RenderDoc capture of the next frame (F12, or an input script's `capture`).
    pub fn request_capture(&mut self) {
        self.capture.request();
    }

    /// Makes the next frame fail at `point` (input scripts' `fault`, for tests of recovery).
    pub fn inject_fault(&mut self, point: FaultPoint) {
        self.renderer.inject_fault(point);
    }

    /// Does a one-shot action; returns false for Quit, which the event loop carries out.
    pub fn act(&mut self, action: Action) -> bool {
        match action {
            Action::SwitchController => {
                self.rig.switch();
                println!("camera: {} controller", self.rig.kind.name());
            }
            Action::CycleCamera => self.cycle_camera(),
            Action::FrameScene => self.rig.frame_scene(),
            Action::PauseTime => {
                self.clock.toggle(Instant::now());
                println!("scene time {}", if self.clock.paused() { "paused" } else { "running" });
            }
            Action::Reload => self.reload(),
            Action::Screenshot => self.shots.push(ShotTarget::Timestamped(default_dir())),
            Action::CaptureFrame => self.capture.request(),
            Action::Help => {
                self.show_help = !self.show_help;
                if self.show_help {
                    print!("{}", help_text());
                }
            }
            Action::Hud => self.show_hud = !self.show_hud,
            Action::Panel => println!("panel {}", if self.workbench.toggle() { "shown" } else { "hidden" }),
            Action::CycleDebugView => println!("debug view: {}", self.toggles.cycle_view()),
            Action::FreezeCulling => {
                let e = self.renderer.extent();
                let aspect = e.width as f32 / e.height.max(1) as f32;
                self.toggles.frozen = match self.toggles.frozen {
                    Some(_) => None,
                    None => Some(self.rig.view().view_projection(aspect)),
                };
                println!("culling {}", if self.toggles.frozen.is_some() { "frozen" } else { "follows the camera" });
            }
            Action::Toggle(t) => {
                let (name, on) = self.toggles.flip(t);
                self.renderer.set_culling(self.toggles.culling);
                self.renderer.set_occlusion(self.toggles.occlusion);
                println!("{name} {}", if on { "on" } else { "off" });
            }
            Action::Animation(cmd) => match crate::scene::animation::controls::apply(&mut self.scene, cmd) {
                Some(done) => println!("{done}"),
                None => println!("animation: {} has no animated glTF", self.scene.name),
            },
            Action::Quit => return false,
            // Held keys and drags reach the camera through `InputState`, not here.
            _ => {}
        }
        true
    }

    /// Draws every glTF that has the variant `name` with it (`default`: their own materials),
    /// saying what changed (the input script's `variant NAME`); a name none has is reported and
    /// changes nothing.
    pub fn choose_variant(&mut self, name: &str) {
        match self.scene.choose_variant(name) {
            Ok(()) => {
                let models: Vec<String> =
                    self.scene.variant_models().iter().map(|m| format!("{}: {}", m.object, m.active_name())).collect();
                println!("variant: {}", models.join(", "));
            }
            Err(e) => eprintln!("variant: {e}"),
        }
    }

    /// Jumps to the scene's next camera (in file order, wrapping around).
    fn cycle_camera(&mut self) {
        let nodes: Vec<_> = self.scene.cameras().filter_map(|c| c.node).collect();
        if nodes.is_empty() {
            println!("camera: {} has no cameras", self.scene.name);
            return;
        }
        let current = self.scene.active_camera_node().and_then(|n| nodes.iter().position(|&m| m == n));
        let next = nodes[current.map_or(0, |i| (i + 1) % nodes.len())];
        let name = self.scene.object(next).name.clone();
        if let Err(e) = self.scene.set_active_camera(&name) {
            eprintln!("camera: {e}");
            return;
        }
        let camera = self.scene.camera(&self.assets);
        self.rig.reset_to(&camera.world, camera.camera.projection);
        // A jump to another viewpoint: last frame's pixels are no history for this one.
        self.renderer.cut();
        println!("camera: {name}");
    }

    /// Loads the scene file again with every file it names. A broken file keeps the scene on
    /// screen and prints the loader's error (file:line:col and what was expected).
    pub fn reload(&mut self) {
        let started = Instant::now();
        let (mut scene, assets) = match load_scene(&self.desc.scene, None, 0.0) {
            Ok(loaded) => loaded,
            Err(e) => {
                eprintln!("reload failed, keeping the previous scene: {e:#}");
                return;
            }
        };
        // The same camera, if the new scene still has it; the controller keeps its pose anyway.
        if let Some(name) = self.scene.active_camera_node().map(|n| self.scene.object(n).name.clone()) {
            let _ = scene.set_active_camera(&name);
        }
        // And the variants chosen, where the new scene's models still have them.
        scene.keep_variants_of(&self.scene);
        match self.replace_scene(scene, assets) {
            Ok(()) => println!(
                "reloaded {} in {:.0} ms (frame {})",
                self.desc.scene.display(),
                started.elapsed().as_secs_f64() * 1e3,
                self.frames
            ),
            Err(e) => eprintln!("reload failed, keeping the previous scene: {e:#}"),
        }
    }

    /// Puts `scene` on screen in place of the current one, with a fresh renderer rather than
    /// uploading into the old one: the old scene's meshes and materials go with it instead of
    /// piling up over many reloads. On an error the current scene stays.
    fn replace_scene(&mut self, scene: Scene, assets: Assets) -> anyhow::Result<()> {
        let extent = self.renderer.extent();
        self.ctx.device.wait_idle()?;
        let (renderer, gpu_scene) = new_renderer(&self.ctx, extent, &assets, &scene, &self.desc)?;
        self.renderer = renderer;
        self.gpu_scene = gpu_scene;
        self.workbench.renderer_replaced(&self.window);
        self.rig.set_sphere(sphere(&scene, &assets));
        self.scene = scene;
        self.assets = assets;
        Ok(())
    }

    /// Opens `path`, a scene file or a bare model (.gltf, .glb, .obj), in place of the current
    /// scene, as a file dropped on the window does: its own camera, a fresh renderer, its files
    /// watched from now on. A file that does not load keeps the current scene and says why.
    pub fn open(&mut self, path: &Path) {
        let started = Instant::now();
        let current = self.desc.scene.clone();
        let keeping = |e: &anyhow::Error| eprintln!("open failed, keeping {}: {e:#}", current.display());
        let (scene, assets) = match load_scene(path, None, 0.0) {
            Ok(loaded) => loaded,
            Err(e) => return keeping(&e),
        };
        let camera = scene.camera(&assets);
        if let Err(e) = self.replace_scene(scene, assets) {
            return keeping(&e);
        }
        self.rig.reset_to(&camera.world, camera.camera.projection);
        self.watcher = Watcher::for_scene(path);
        self.desc.scene = path.to_path_buf();
        self.window.set_title(&self.title());
        println!(
            "opened {} in {:.0} ms (frame {})",
            path.display(),
            started.elapsed().as_secs_f64() * 1e3,
            self.frames
        );
    }

    /// Reloads the scene or recompiles shaders when a watched file changed (between frames).
    pub fn poll_files(&mut self) {
        if self.watcher.poll().is_some() {
            self.reload();
        }
        if let Some(shaders) = self.shader_watch.as_mut() {
            shaders.poll(&mut self.renderer, self.frames);
        }
    }

    /// Recreates the swapchain and, with it, every screen-sized target.
    fn recreate(&mut self) -> VkResult<()> {
        let size = self.window.inner_size();
        let extent = vk::Extent2D { width: size.width.max(1), height: size.height.max(1) };
        let old = self.swapchain.take();
        let swapchain = Swapchain::new(&self.ctx.device, &self.surface, extent, self.desc.vsync, old)?;
        self.renderer.resize(swapchain.extent)?;
        self.swapchain = Some(swapchain);
        self.needs_resize = false;
        Ok(())
    }

    /// One frame: camera input, scene time, render, present; then any screenshots of it.
    pub fn draw(&mut self) -> anyhow::Result<()> {
        if self.needs_resize || self.swapchain.is_none() {
            self.recreate()?;
        }
        let now = Instant::now();
        let dt = now.duration_since(self.last_frame).as_secs_f32().min(MAX_FRAME_SECONDS);
        self.last_frame = now;
        let extent = self.renderer.extent();
        self.rig.update(&self.input.take_frame(dt, extent.height as f32));
        self.scene.advance_to(self.clock.seconds(now));
        let mut frame = self.gpu_scene.frame(&self.scene, &self.assets);
        if self.scene.variant_revision() != self.drawn_variants {
            // Other materials on the same objects: the renderer compares every object, and
            // the old look is no history for the new one.
            frame.object_changes = None;
            self.renderer.cut();
            self.drawn_variants = self.scene.variant_revision();
        }
        frame.camera = self.rig.view();
        let panel = self.run_panel(&frame, now);
        self.workbench.state.params.apply(&mut frame);
        if let Some(aa) = self.desc.anti_aliasing {
            frame.set_anti_aliasing(aa);
        }
        self.toggles.apply(&mut frame);
        let aspect = extent.width as f32 / extent.height.max(1) as f32;
        let view_proj = frame.camera.view_projection(aspect);
        self.follow_frame_rate(&frame, view_proj);
        let split = self.workbench.state.split.frames(&mut frame, view_proj, extent.width);
        if let Some((side_b, _)) = &split {
            self.renderer.render_split_side(side_b)?;
        }
        self.renderer.set_split(split.map(|(_, x)| x));
        self.renderer.set_panel(panel);
        let overlay = if self.show_help {
            Some(help_text())
        } else {
            self.show_hud.then(|| {
                let mut text =
                    hud_text(self.renderer.last_report(), self.renderer.extent(), &self.ctx.device.info.name, dt);
                // Say when what runs is no longer what was built.
                let replaced = self.ctx.device.shaders.replaced();
                if !replaced.is_empty() {
                    text.push_str(&format!("\nhot-reloaded: {}", replaced.join(", ")));
                }
                if self.workbench.visible {
                    text.push_str(&format!("\npanel CPU {:.2} ms", self.workbench.state.cpu_ms));
                }
                if let Some(control) = &self.dynamic_resolution {
                    let why = if control.refining() { ", still view: refining" } else { "" };
                    text.push_str(&format!(
                        "\ndynamic resolution: {:.0} fps target, scale {:.2}{why}",
                        1e3 / control.budget_ms(),
                        control.scale()
                    ));
                }
                text
            })
        };
        // A shader compile error stays on screen, HUD or not, until an edit fixes it.
        let error = self.shader_watch.as_ref().and_then(ShaderWatch::error_text);
        let overlay = match (error, overlay) {
            (Some(error), Some(text)) => Some(format!("{error}\n\n{text}")),
            (error, text) => error.or(text),
        };
        self.renderer.set_hud(overlay);

        let acquire = self.renderer.begin_frame()?;
        let Some(swapchain) = self.swapchain.as_ref() else { return Ok(()) };
        let Some(index) = swapchain.acquire(acquire)? else {
            self.needs_resize = true;
            return Ok(());
        };
        // From here the frame reaches its present, where a capture begun now ends.
        self.capture.begin_frame();
        let target = PresentTarget {
            image: swapchain.images[index as usize],
            view: swapchain.views[index as usize],
            format: swapchain.format,
            method: swapchain.method,
            extent: swapchain.extent,
            render_finished: swapchain.render_finished[index as usize].raw,
        };
        match self.renderer.render_and_present(&frame, target) {
            Ok(()) => self.last_frame_error = None,
            Err(e @ VkError::DeviceLost { .. }) => return Err(e.into()),
            // The renderer recovered (the image is presentable, black this once): say why,
            // once per distinct error, and go on, so a bad shader edit or a failed allocation
            // does not end the session.
            Err(e) => {
                let message = e.to_string();
                if self.last_frame_error.as_deref() != Some(message.as_str()) {
                    eprintln!("frame {} failed: {message}", self.frames + 1);
                }
                self.last_frame_error = Some(message);
            }
        }
        let presented = swapchain.present(index);
        self.frames += 1;
        self.capture.end_frame(self.frames);
        if !presented? {
            self.needs_resize = true;
        }
        if self.desc.screenshot_at == Some(self.frames) {
            let target =
                self.desc.screenshot_path.clone().map_or(ShotTarget::Timestamped(default_dir()), ShotTarget::Path);
            self.shots.push(target);
        }
        for shot in std::mem::take(&mut self.shots) {
            // A failed screenshot (a full disk, a bad path) is reported; the viewer goes on.
            match take_screenshot(&mut self.renderer, &shot) {
                Ok((path, w, h)) => println!("screenshot: wrote {} ({w}x{h}, frame {})", path.display(), self.frames),
                Err(e) => eprintln!("screenshot failed: {e:#}"),
            }
        }
        if self.last_title.elapsed() >= TITLE_INTERVAL {
            self.last_title = Instant::now();
            self.window.set_title(&self.title());
        }
        Ok(())
    }

    /// Where dynamic resolution ended (printed when the viewer closes): `None` when it is off.
    pub fn dynamic_resolution_summary(&self) -> Option<String> {
        let control = self.dynamic_resolution.as_ref()?;
        let still = if control.refining() { ", the view still" } else { "" };
        Some(format!(
            "dynamic resolution: scale {:.2} after {} frames (target {:.0} fps{still})",
            control.scale(),
            self.frames,
            1e3 / control.budget_ms()
        ))
    }

    /// Dynamic resolution: the scale for the frame about to be drawn, from the last finished
    /// frame's GPU time and whether anything on screen moves.
    fn follow_frame_rate(&mut self, frame: &crate::render::RenderScene, view_proj: glam::Mat4) {
        let Some(control) = self.dynamic_resolution.as_mut() else { return };
        let objects_moved = frame.object_changes.as_ref().is_none_or(|c| c.base.is_none() || !c.moved.is_empty());
        // A skin or morph changes shape in place: its object does not move, its pose does.
        let poses: Vec<(&[f32], &[glam::Mat4])> =
            frame.deforms.iter().map(|d| (&d.weights[..], &d.joints[..])).collect();
        let moving = objects_moved
            || self.last_view.as_ref().is_none_or(|last| {
                last.view_proj != view_proj
                    || last.lights != frame.lights
                    || last.poses.len() != poses.len()
                    || last.poses.iter().zip(&poses).any(|((w, j), (w2, j2))| w != w2 || j != j2)
            });
        self.last_view = Some(LastView {
            view_proj,
            lights: frame.lights.clone(),
            poses: poses.iter().map(|(w, j)| (w.to_vec(), j.to_vec())).collect(),
        });
        let report = self.renderer.last_report();
        let gpu_ms: f64 = report.passes.iter().filter(|p| p.depth == 0).map(|p| p.ms).sum();
        let scale = control.update(gpu_ms, report.render_scale, moving);
        self.renderer.set_render_scale(scale);
    }

    /// One frame of the workbench panel (`None` while hidden: no egui, no probe readback): its
    /// history and probe take the renderer's latest results, then egui lays it out.
    fn run_panel(
        &mut self,
        frame: &crate::render::RenderScene,
        now: Instant,
    ) -> Option<crate::render::panel::PanelFrame> {
        // The panel's Frame graph section shows each frame's graph while the panel is open.
        self.renderer.describe_graph(self.workbench.visible);
        if !self.workbench.visible {
            self.renderer.set_probe(None);
            return None;
        }
        let e = self.renderer.extent();
        let inverse_view_proj = frame.camera.view_projection(e.width as f32 / e.height.max(1) as f32).inverse();
        let state = &mut self.workbench.state;
        state.history.push(self.renderer.last_report(), now);
        let (renderer, view) = (&self.renderer, frame.camera.view());
        state.probe.update(
            self.renderer.probe_sample(),
            inverse_view_proj,
            (e.width, e.height),
            frame.camera.position(),
            |pixel, world| renderer.probe_lighting(pixel, -(view * world.extend(1.0)).z),
        );
        let cursor = self.workbench.pointer_over_image().map(|(x, y)| (x as u32, y as u32));
        self.renderer.set_probe(self.workbench.state.probe.target(cursor));
        let mut inputs = PanelInputs {
            scene: &mut self.scene,
            assets: &mut self.assets,
            toggles: &mut self.toggles,
            settings: Settings::read(frame),
            now,
            graph: self.renderer.graph_view(),
            graph_stats: self.renderer.last_report().graph,
            render_scale: self.renderer.last_report().render_scale,
            dynamic_resolution: self.dynamic_resolution.as_mut(),
        };
        let panel = self.workbench.run(&self.window, |ctx, state| workbench::layout(ctx, state, &mut inputs));
        for h in self.workbench.state.selection.take_changed_materials() {
            let params = crate::render::materials::MaterialParams::of_asset(self.assets.material(h));
            if let Some(id) = self.gpu_scene.material(h) {
                if let Err(e) = self.renderer.edit_material(id, &params) {
                    eprintln!("editing material {}: {e}", self.assets.material(h).name);
                }
            }
        }
        self.renderer.set_culling(self.toggles.culling);
        self.renderer.set_occlusion(self.toggles.occlusion);
        if let Some(saved) = self.workbench.state.just_saved.take() {
            // Events name absolute paths under the watched root, as the save path is.
            self.watcher.ignore(std::fs::canonicalize(&saved).unwrap_or(saved));
        }
        panel
    }

    /// A click on the image (not the panel): freezes the probe there and selects the object
    /// under it.
    pub fn image_click(&mut self, (x, y): (f32, f32)) {
        if !self.workbench.visible {
            return;
        }
        let e = self.renderer.extent();
        let pixel = ((x as u32).min(e.width - 1), (y as u32).min(e.height - 1));
        self.workbench.state.probe.click(pixel);
        let inverse_view_proj = self.rig.view().view_projection(e.width as f32 / e.height.max(1) as f32).inverse();
        let picked =
            workbench::pick(&self.scene, &self.assets, inverse_view_proj, (x + 0.5, y + 0.5), (e.width, e.height));
        self.workbench.state.selection.selected = picked;
        match picked {
            Some(node) => println!("selected: {} (pixel {} {})", self.scene.object(node).name, pixel.0, pixel.1),
            None => println!("selected: nothing (pixel {} {})", pixel.0, pixel.1),
        }
    }

    /// The scene's name, the last finished frame's GPU time, the controller and a help hint.
    fn title(&self) -> String {
        let gpu: f64 = self.renderer.last_report().passes.iter().filter(|p| p.depth == 0).map(|p| p.ms).sum();
        let paused = if self.clock.paused() { " - paused" } else { "" };
        format!(
            "{} - piazza - GPU {gpu:.2} ms - {}{paused}{} - {} - H: help",
            self.scene.name,
            self.rig.kind.name(),
            self.toggles.off_list(),
            self.ctx.device.info.name
        )
    }
}

/// Cascades a frame the viewer re-renders on a CPU device when their light turns or a caster in
/// them moves: the demo's sinking sun turns every cascade every frame, and lavapipe spends a
/// third of the frame re-rendering them (docs/performance.md, issue 31).
pub const CPU_DEVICE_SHADOW_BUDGET: u32 = 1;

/// The controller `desc` asks for on `device`: its `--target-fps`, or the CPU device default.
fn dynamic_resolution(desc: &ViewerDesc, device: &crate::vk::physical::DeviceInfo) -> Option<DynamicResolution> {
    let fps = desc.target_fps.or_else(|| {
        (device.kind == vk::PhysicalDeviceType::CPU).then_some(super::dynamic_resolution::CPU_DEVICE_TARGET_FPS)
    })?;
    // Only TAA renders below the output size; the scene's own choice is known per frame, so
    // `--aa scene` leaves it off.
    (fps > 0.0 && desc.anti_aliasing == Some(crate::scene::AntiAliasing::Taa)).then(|| DynamicResolution::new(fps))
}

/// The HUD's lines: frame times, per-pass GPU times, counters, resolution and device.
pub fn hud_text(report: &crate::render::FrameReport, extent: vk::Extent2D, device: &str, dt: f32) -> String {
    let gpu: f64 = report.passes.iter().filter(|p| p.depth == 0).map(|p| p.ms).sum();
    let mut out = format!(
        "{device}  {}x{}\nframe {:.1} ms ({:.1} fps)  GPU {gpu:.2} ms  CPU {:.2} ms\n",
        extent.width,
        extent.height,
        dt * 1e3,
        1.0 / dt.max(1e-6),
        report.cpu_record_ms
    );
    if report.render_scale < 1.0 {
        let scaled = |n: u32| (n as f32 * report.render_scale).round() as u32;
        out.push_str(&format!(
            "render {}x{} (scale {:.2}), TAA upscales\n",
            scaled(extent.width),
            scaled(extent.height),
            report.render_scale
        ));
    }
    for p in report.passes.iter().filter(|p| p.depth <= 1) {
        let leaf = p.name.rsplit('/').next().unwrap_or(&p.name);
        out.push_str(&format!("{}{leaf:<12} {:>8.3} ms\n", "  ".repeat(p.depth), p.ms));
    }
    let g = &report.gbuffer;
    out.push_str(&format!(
        "draws {}  culled {}  triangles {}  shadow draws {}",
        g.draws, g.culled, g.triangles, report.shadow_draws
    ));
    if let Some(cull) = &report.gpu_cull {
        out.push_str(&format!("\n{}", cull.summary()));
    }
    out
}

/// A renderer for the swapchain's extent with `assets` uploaded.
fn new_renderer(
    ctx: &Context,
    extent: vk::Extent2D,
    assets: &Assets,
    scene: &Scene,
    viewer: &super::viewer::ViewerDesc,
) -> anyhow::Result<(Renderer, SceneGpu)> {
    let desc = RendererDesc {
        extent,
        frames_in_flight: 2,
        pipeline_cache: crate::vk::pipeline_cache::default_cache_path(),
        anisotropic_filter: viewer.anisotropic_filter,
    };
    let mut renderer = Renderer::new(&ctx.device, &desc)?;
    renderer.set_culling_mode(viewer.culling);
    renderer.set_occlusion(viewer.occlusion);
    renderer.set_shadow_cache(viewer.shadow_cache);
    renderer.set_shadow_budget(match viewer.shadow_budget {
        ShadowBudget::DeviceDefault => {
            (ctx.device.info.kind == vk::PhysicalDeviceType::CPU).then_some(CPU_DEVICE_SHADOW_BUDGET)
        }
        ShadowBudget::All => None,
        ShadowBudget::Cascades(n) => Some(n),
    });
    renderer.set_render_scale(viewer.render_scale);
    let gpu_scene = SceneGpu::upload(&mut renderer, assets, scene).context("uploading the scene")?;
    Ok((renderer, gpu_scene))
}
