//! `illum view`: a winit window presenting the renderer's frames (`presenter.rs`), camera
//! controls and hotkeys (`controls.rs`, `input.rs`), scripted runs (`script.rs`), bounded
//! frame statistics (`frame_stats.rs`) and state persisted between sessions (`state.rs`).

use super::cli::{PresentMode, ViewArgs};
use super::controls::{Controls, Effect};
use super::frame_stats::FrameStats;
use super::hot_reload::{Reload, Reloader};
use super::input::{self, Action};
use super::overlay::Overlay;
use super::rig::CameraRig;
use super::script::{Script, Step};
use super::selection::Selection;
use super::state::{self, SavedState, SceneKey};
use super::window_gpu::WindowGpu;
use super::window_state::{Pointer, WindowSize};
use crate::render::RenderSettings;
use crate::scene::graph::Scene;
use anyhow::{anyhow, bail, Context, Result};
use ash::vk;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::keyboard::PhysicalKey;
use winit::window::{Window, WindowId};

/// What the command line fixed for the session.
mod frame;
mod panel;

struct Options {
    /// Where the window opens (the saved position, if any).
    position: Option<[i32; 2]>,
    validation: bool,
    device: Option<String>,
    present_mode: vk::PresentModeKHR,
    max_frames: u64,
    size: PhysicalSize<u32>,
}

struct Viewer {
    gpu: Option<WindowGpu>,
    window: Option<Arc<Window>>,
    scene: Scene,
    base: RenderSettings,
    controls: Controls,
    options: Options,
    state_path: Option<PathBuf>,
    /// The saved state as loaded (other scenes' views, kept when this one is saved); this scene's key.
    saved: SavedState,
    scene_key: SceneKey,
    /// Where P's screenshots go.
    screenshots: PathBuf,
    error: Option<anyhow::Error>,
    validation_messages: Option<u64>,
    window_size: WindowSize,
    stats: FrameStats,
    title_at: Instant,
    pointer: Pointer,
    screenshot_requested: bool,
    /// Particle steps simulated in each frame slot's last frame (against its GPU time).
    steps_in_slot: [u64; crate::gpu::frame::FRAMES_IN_FLIGHT],
    script: Script,
    /// The panel (F1), made the first time it is shown; the material it edits.
    overlay: Option<Overlay>,
    panel_material: usize,
    /// The node a click picked (the GPU's pick pass), and a click waiting for its frame.
    selection: Selection,
    panel_saved: String,
    /// The panel's "Save as" name, and what it asked for after its frame.
    panel_save_as: String,
    panel_request: Option<crate::app::panel::Request>,
    /// The scene's file (none: the demo), watched and reloaded when it changes.
    reloader: Option<Reloader>,
    /// Something changed since the last frame: render one. With nothing changing, the viewer
    /// renders nothing and sleeps in the event loop (render on demand).
    dirty: bool,
    /// The pipelines still to make between frames (`viewer/frame.rs`, `warm_step`).
    warm: frame::Warm,
}

pub fn run(args: &ViewArgs) -> Result<()> {
    let script = match &args.script {
        None => Script::default(),
        Some(path) => Script::load(path)?,
    };
    let mut scene = crate::scene::staging::load_with(args.scene.as_deref(), args.settings.obj_options())?;
    // Open the display before touching the saved state: a run that cannot show a window
    // leaves the user's files exactly as they were.
    let event_loop = super::window_state::open_display()?;
    let mut home = CameraRig::from_camera(&scene.camera);
    let state_path = args.state.clone().or_else(state::default_path);
    let scene_key = SceneKey::of(args.scene.as_deref());
    let (saved, mut rig, mut view) = state::restore(state_path.as_deref(), &scene_key, home);
    let placement = saved.window;
    let mut base = RenderSettings::default();
    super::cli::ViewSettingsArgs::apply_scene(&scene, &mut base)?;
    args.settings.apply(&mut base);
    args.settings.apply_to_view(&mut view);
    // A bare OBJ saved with another up axis is loaded turned so (a scene's own camera, where
    // it has none saved, is the turned model's framing).
    let mut options = args.settings.obj_options();
    if let Some(path) = args.scene.as_deref().filter(|p| crate::scene::staging::is_model(p) && view.up != options.up) {
        options.up = view.up;
        scene = crate::scene::staging::load_with(Some(path), options)?;
        println!("{}: up axis {} (saved with its view)", path.display(), view.up.name());
        let fresh = saved.view_of(&scene_key).is_none();
        home = CameraRig::from_camera(&scene.camera);
        if fresh {
            rig = home;
        }
    }
    scene.camera = rig.camera();
    let present_mode = match args.present_mode {
        PresentMode::Fifo => vk::PresentModeKHR::FIFO,
        PresentMode::Mailbox => vk::PresentModeKHR::MAILBOX,
        PresentMode::Immediate => vk::PresentModeKHR::IMMEDIATE,
    };
    print!("{}", input::keymap_text());
    event_loop.set_control_flow(ControlFlow::Poll);
    let reloader = args.scene.as_deref().map(|p| Reloader::new(&scene, p, options));
    let mut viewer = Viewer {
        gpu: None,
        window: None,
        scene,
        base,
        controls: Controls::new(rig, home, view),
        options: Options {
            validation: args.gpu.validation,
            device: args.gpu.device.clone(),
            present_mode,
            max_frames: args.frames,
            // --size wins over the saved size; the saved position is kept either way.
            size: match (args.size, placement) {
                (Some(size), _) => PhysicalSize::new(size.width, size.height),
                (None, Some(p)) => PhysicalSize::new(p.size[0], p.size[1]),
                (None, None) => PhysicalSize::new(1280, 720),
            },
            position: placement.and_then(|p| p.position),
        },
        state_path,
        saved,
        scene_key,
        screenshots: args.screenshots.clone().or_else(state::pictures_folder).unwrap_or_else(|| PathBuf::from(".")),
        error: None,
        validation_messages: None,
        window_size: WindowSize::default(),
        stats: FrameStats::default(),
        title_at: Instant::now(),
        pointer: Pointer::default(),
        screenshot_requested: false,
        steps_in_slot: [0; crate::gpu::frame::FRAMES_IN_FLIGHT],
        script,
        reloader,
        overlay: None,
        panel_material: 0,
        selection: Selection::default(),
        panel_saved: String::new(),
        panel_save_as: String::new(),
        panel_request: None,
        dirty: true,
        warm: frame::Warm::default(),
    };
    event_loop.run_app(&mut viewer).context("event loop")?;
    viewer.shutdown();
    if let Some(e) = viewer.error.take() {
        return Err(e);
    }
    if let Some(report) = viewer.stats.report() {
        println!("{report}; {} resize events", viewer.window_size.events);
    }
    if let Some(n) = viewer.validation_messages {
        println!("{n} validation messages");
        if n != 0 {
            bail!("{n} validation messages (see above)");
        }
    }
    Ok(())
}

impl Viewer {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        if self.error.is_none() {
            self.error = Some(e);
        }
        event_loop.exit();
    }

    /// Whether frames must follow each other without input: a frame count to reach, a
    /// script to play, held movement keys flying the camera, or particles running.
    fn continuous(&self) -> bool {
        self.options.max_frames > 0
            || !self.script.is_empty()
            || !self.controls.held.is_empty()
            || self.particles_running()
    }

    /// Particles move on their own: frames must follow without input while they run.
    fn particles_running(&self) -> bool {
        self.base.particle_time.is_some() && !self.scene.emitters.is_empty() && !self.controls.particles.paused
    }

    fn save_state(&self) {
        let Some(path) = &self.state_path else { return };
        let window = self.window.as_ref().map(|w| {
            let size = w.inner_size();
            let position = w.outer_position().ok().map(|p| [p.x, p.y]);
            state::WindowPlacement { size: [size.width, size.height], position }
        });
        // A minimized window reports 0x0: keep the last size rather than one no window can take.
        let window = window.filter(|w| w.size[0] > 0 && w.size[1] > 0);
        state::save_or_say(path, &self.saved.with_view(&self.scene_key, self.controls.rig, self.controls.view, window));
    }

    fn act(&mut self, event_loop: &ActiveEventLoop, action: Action) {
        match self.controls.press(action) {
            Effect::None => {}
            Effect::Screenshot => self.screenshot_requested = true,
            Effect::Save => self.save_state(),
            Effect::PrintKeys => print!("{}", input::keymap_text()),
            Effect::TogglePanel => self.toggle_panel(),
            Effect::Quit => {
                self.save_state();
                event_loop.exit();
            }
        }
    }

    fn run_script_steps(&mut self, event_loop: &ActiveEventLoop) {
        for step in self.script.take_due(self.stats.frames) {
            self.run_step(event_loop, &step);
        }
    }

    fn run_step(&mut self, event_loop: &ActiveEventLoop, step: &Step) {
        // Script::load checked every key name against the key map.
        if let Some(action) = step.key.as_deref().and_then(input::key_by_name).and_then(input::action_for) {
            self.act(event_loop, action);
            self.controls.release(action);
        }
        let window = self.window.clone();
        if let (Some([w, h]), Some(win)) = (step.resize, &window) {
            if let Some(size) = win.request_inner_size(PhysicalSize::new(w, h)) {
                self.window_size.resized(size);
            }
        }
        if step.minimize {
            if let Some(win) = &window {
                win.set_minimized(true);
            }
            // No window manager under Xvfb: deliver what a minimize reports.
            self.window_size.resized(PhysicalSize::new(0, 0));
        }
        if let (true, Some(win)) = (step.restore, &window) {
            win.set_minimized(false);
            self.window_size.resized(win.inner_size());
        }
        if let Some([dx, dy]) = step.orbit {
            self.controls.rig.orbit(dx, dy);
        }
    }

    fn shutdown(&mut self) {
        // The panel's resources before the device they belong to.
        self.overlay = None;
        if let Some(gpu) = self.gpu.take() {
            let canary = gpu.instance.canary();
            let validation = gpu.instance.validation;
            let races = gpu.presenter.races();
            drop(gpu);
            if validation {
                self.validation_messages = Some(races.validation_messages(&canary));
            }
        }
    }
}

impl ApplicationHandler for Viewer {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        let mut attributes = Window::default_attributes().with_title("illum").with_inner_size(self.options.size);
        if let Some([x, y]) = self.options.position {
            attributes = attributes.with_position(winit::dpi::PhysicalPosition::new(x, y));
        }
        let window = match event_loop.create_window(attributes) {
            Ok(w) => Arc::new(w),
            Err(e) => return self.fail(event_loop, anyhow!("cannot create a window: {e}")),
        };
        self.window_size.size = window.inner_size();
        let o = &self.options;
        match WindowGpu::new(&window, o.validation, o.device.clone(), o.present_mode) {
            Ok(gpu) => self.gpu = Some(gpu),
            Err(e) => return self.fail(event_loop, e),
        }
        self.window = Some(window);
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        // Input and window changes may change the image; redraws and moves alone do not.
        let redraw = matches!(event, WindowEvent::RedrawRequested);
        // (Over the panel the pointer's motion is hover feedback: it redraws.)
        let panel = self.overlay.as_ref().is_some_and(|o| o.visible);
        let idle_motion =
            matches!(event, WindowEvent::CursorMoved { .. }) && !(self.pointer.left || self.pointer.right) && !panel;
        if !redraw && !idle_motion {
            self.dirty = true;
        }
        if let (Some(o), Some(w)) = (self.overlay.as_mut(), self.window.as_ref()) {
            let input = matches!(
                event,
                WindowEvent::MouseInput { .. } | WindowEvent::MouseWheel { .. } | WindowEvent::CursorMoved { .. }
            );
            if o.on_window_event(w, &event) && input {
                return; // the panel's, not the camera's
            }
        }
        match event {
            WindowEvent::CloseRequested => {
                self.save_state();
                event_loop.exit();
            }
            WindowEvent::Resized(size) => self.window_size.resized(size),
            WindowEvent::KeyboardInput { event, .. } => {
                let PhysicalKey::Code(code) = event.physical_key else { return };
                let Some(action) = input::action_for(code) else { return };
                match event.state {
                    ElementState::Pressed if !event.repeat => self.act(event_loop, action),
                    ElementState::Released => self.controls.release(action),
                    _ => {}
                }
            }
            WindowEvent::MouseInput { .. } | WindowEvent::CursorMoved { .. } | WindowEvent::MouseWheel { .. } => {
                let click = super::window_state::camera_input(&mut self.pointer, &mut self.controls, &event);
                if let Some(at) = click {
                    let size = self.window_size.size;
                    let panel = self.overlay.as_ref().map_or(0, super::overlay::Overlay::covered_left);
                    self.selection.click(at, (size.width, size.height), panel);
                }
            }
            WindowEvent::RedrawRequested => {
                self.run_script_steps(event_loop);
                if let Err(e) = self.redraw() {
                    return self.fail(event_loop, e);
                }
                if self.options.max_frames > 0 && self.stats.frames >= self.options.max_frames {
                    self.save_state();
                    event_loop.exit();
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        if let Some(r) = self.reloader.as_mut() {
            r.set_up(self.controls.view.up);
        }
        let reload = self.reloader.as_mut().map_or(Reload::None, |r| r.poll(&mut self.scene));
        if reload != Reload::None {
            if reload == Reload::Reloaded {
                self.controls.particles.restart();
            }
            self.dirty = true;
            self.title_at = Instant::now() - std::time::Duration::from_secs(1);
        }
        // A minimized window cannot take a frame: wait for the event that restores it.
        let wanted = (self.dirty || self.window_size.recreate || self.continuous()) && !self.window_size.minimized;
        if wanted {
            event_loop.set_control_flow(ControlFlow::Poll);
            self.window.iter().for_each(|w| w.request_redraw());
            // Frames running on their own (particles) never idle: one pipeline between two.
            let _ = (self.continuous() && !self.dirty) && self.warm_step(1);
        } else if self.warm_step(frame::WARM_BATCH) {
            // Idle, with pipelines to make for what a key could switch to: one batch per
            // pass through the loop, so input waits for one batch at most.
            event_loop.set_control_flow(ControlFlow::Poll);
            self.stats.pause();
        } else {
            // Sleep until the next event (or, watching the scene's files, 0.2 s: a change
            // shows within half a second); the idle gap is no frame time.
            if self.reloader.as_ref().is_some_and(Reloader::watching) {
                let at = Instant::now() + std::time::Duration::from_millis(200);
                event_loop.set_control_flow(ControlFlow::WaitUntil(at));
            } else {
                event_loop.set_control_flow(ControlFlow::Wait);
            }
            self.stats.pause();
        }
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        self.shutdown();
    }
}
