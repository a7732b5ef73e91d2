//! `illum view`: a winit window with an ash-window surface and swapchain, 2 frames in flight,
//! camera controls, hotkeys and state persisted between sessions.

use super::cli::{PresentMode, ViewArgs};
use super::controls::{Controls, Effect};
use super::input::{self, Action};
use super::rig::CameraRig;
use super::state::{self, Loaded, SavedState, ViewState, STATE_VERSION};
use crate::gpu::frame::FRAMES_IN_FLIGHT;
use crate::gpu::swapchain::{Acquired, Presented, Semaphore, Surface, Swapchain, SwapchainDesc};
use crate::gpu::{Buffer, BufferDesc, Device, DeviceDesc, Instance, InstanceDesc};
use crate::image::RgbaImage;
use crate::render::renderer::Readback;
use crate::render::renderpass::Framebuffer;
use crate::render::{Renderer, RendererDesc, RenderSettings};
use crate::scene::graph::Scene;
use anyhow::{anyhow, bail, Context, Result};
use ash::vk;
use gpu_allocator::MemoryLocation;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use serde::Deserialize;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

/// The GPU side of the viewer. Field order is drop order (after waiting for the device).
struct Gpu {
    framebuffers: Vec<Framebuffer>,
    swapchain: Swapchain,
    image_available: Vec<Semaphore>,
    screenshot: Option<Buffer>,
    renderer: Renderer,
    surface: Surface,
    device: Arc<Device>,
    instance: Arc<Instance>,
}

impl Drop for Gpu {
    fn drop(&mut self) {
        let _ = self.renderer.wait_idle();
        let _ = self.device.wait_idle();
    }
}

/// A scripted step for automated runs (`--script`): at frame `frame`, do one thing.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Step {
    pub frame: u64,
    #[serde(default)]
    pub key: Option<String>,
    #[serde(default)]
    pub resize: Option<[u32; 2]>,
    #[serde(default)]
    pub minimize: bool,
    #[serde(default)]
    pub restore: bool,
    #[serde(default)]
    pub orbit: Option<[f64; 2]>,
}

struct Viewer {
    gpu: Option<Gpu>,
    window: Option<Arc<Window>>,
    scene: Scene,
    base: RenderSettings,
    controls: Controls,
    args: ViewArgsOwned,
    state_path: Option<PathBuf>,
    error: Option<anyhow::Error>,
    validation_messages: Option<u64>,
    size: PhysicalSize<u32>,
    minimized: bool,
    recreate: bool,
    frames: u64,
    last_frame: Option<Instant>,
    frame_ms: Vec<f64>,
    gpu_ms: Vec<f64>,
    title_at: Instant,
    cursor: Option<(f64, f64)>,
    buttons: (bool, bool),
    screenshot_requested: bool,
    script: Vec<Step>,
    resize_events: u64,
}

struct ViewArgsOwned {
    validation: bool,
    device: Option<String>,
    present_mode: vk::PresentModeKHR,
    max_frames: u64,
    size: PhysicalSize<u32>,
}

pub fn run(args: &ViewArgs) -> Result<()> {
    let script = match &args.script {
        None => Vec::new(),
        Some(path) => {
            let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
            serde_json::from_str(&text).map_err(|e| anyhow!("{}:{}:{}: {e}", path.display(), e.line(), e.column()))?
        }
    };
    run_script(args, script)
}

pub fn run_script(args: &ViewArgs, script: Vec<Step>) -> Result<()> {
    let mut scene = super::scene_arg::load(args.scene.as_deref()).map_err(|e| anyhow!(e))?;
    // Open the display before touching the saved state: a run that cannot show a window
    // leaves the user's files exactly as they were.
    let event_loop = EventLoop::new().context("cannot open a window (no display?); use `illum capture` headless")?;
    let home = CameraRig::from_camera(&scene.camera);
    let state_path = args.state.clone().or_else(state::default_path);
    let (rig, mut view) = match state_path.as_deref().map(state::load) {
        None | Some(Loaded::FirstRun) => (home, ViewState::default()),
        Some(Loaded::Restored(s)) => (s.camera, s.view),
        Some(Loaded::Corrupt { reason, kept }) => {
            eprintln!("illum: the saved state was unusable ({reason}); kept it as {} and started from defaults", kept.display());
            (home, ViewState::default())
        }
    };
    let mut base = RenderSettings::default();
    args.settings.apply(&mut base);
    if let Some(m) = args.settings.model {
        view.model = m.into();
        view.contours = view.model == crate::render::Model::Gooch;
    }
    if let Some(t) = args.settings.texture {
        view.texture = t.on();
    }
    if let Some(c) = args.settings.contours {
        view.contours = c.on();
    }
    if args.settings.compare {
        view.compare = true;
    }
    scene.camera = rig.camera();
    let present_mode = match args.present_mode {
        PresentMode::Fifo => vk::PresentModeKHR::FIFO,
        PresentMode::Mailbox => vk::PresentModeKHR::MAILBOX,
        PresentMode::Immediate => vk::PresentModeKHR::IMMEDIATE,
    };
    print!("{}", input::keymap_text());
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut viewer = Viewer {
        gpu: None,
        window: None,
        scene,
        base,
        controls: Controls::new(rig, home, view),
        args: ViewArgsOwned {
            validation: args.gpu.validation,
            device: args.gpu.device.clone(),
            present_mode,
            max_frames: args.frames,
            size: PhysicalSize::new(args.size.width, args.size.height),
        },
        state_path,
        error: None,
        validation_messages: None,
        size: PhysicalSize::new(0, 0),
        minimized: false,
        recreate: false,
        frames: 0,
        last_frame: None,
        frame_ms: Vec::new(),
        gpu_ms: Vec::new(),
        title_at: Instant::now(),
        cursor: None,
        buttons: (false, false),
        screenshot_requested: false,
        script,
        resize_events: 0,
    };
    event_loop.run_app(&mut viewer).context("event loop")?;
    viewer.shutdown();
    if let Some(e) = viewer.error.take() {
        return Err(e);
    }
    report_times(&viewer);
    if let Some(n) = viewer.validation_messages {
        println!("{n} validation messages");
        if n != 0 {
            bail!("{n} validation messages (see above)");
        }
    }
    Ok(())
}

fn report_times(v: &Viewer) {
    if v.frame_ms.len() < 2 {
        return;
    }
    let mut f = v.frame_ms[1..].to_vec();
    f.sort_by(f64::total_cmp);
    let mut g = v.gpu_ms.clone();
    g.sort_by(f64::total_cmp);
    let gpu = if g.is_empty() { String::new() } else { format!(", GPU median {:.2} ms", g[g.len() / 2]) };
    println!("{} frames: median frame time {:.2} ms{gpu}; {} resize events", v.frames, f[f.len() / 2], v.resize_events);
}

impl Viewer {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        if self.error.is_none() {
            self.error = Some(e);
        }
        event_loop.exit();
    }

    fn create_gpu(&mut self, window: &Arc<Window>) -> Result<Gpu> {
        let display = window.display_handle().map_err(|e| anyhow!("display handle: {e}"))?.as_raw();
        let handle = window.window_handle().map_err(|e| anyhow!("window handle: {e}"))?.as_raw();
        let required = ash_window::enumerate_required_extensions(display).context("surface extensions")?;
        // SAFETY: ash_window returns pointers to static, NUL-terminated extension names.
        let extensions = required.iter().map(|&p| unsafe { std::ffi::CStr::from_ptr(p) }).collect();
        let instance = Arc::new(Instance::new(&InstanceDesc { validation: self.args.validation, extensions })?);
        // SAFETY: the window (held in self.window) outlives the Gpu, which is dropped first.
        let surface = unsafe { Surface::new(&instance, display, handle)? };
        let device = Device::new(instance.clone(), &DeviceDesc { name_contains: self.args.device.clone(), surface: Some((&surface.loader, surface.raw)) })?;
        eprintln!("device: {} ({})", device.name, crate::gpu::device::type_name(device.properties.device_type));
        let size = window.inner_size();
        let extent = vk::Extent2D { width: size.width.max(1), height: size.height.max(1) };
        let swapchain = Swapchain::new(&device, &surface, &SwapchainDesc { extent, present_mode: self.args.present_mode }, None)?;
        let renderer = Renderer::new(&device, &RendererDesc { extent: swapchain.extent, output_format: swapchain.format, present: true })?;
        let framebuffers = make_framebuffers(&renderer, &swapchain)?;
        let image_available = (0..FRAMES_IN_FLIGHT).map(|i| Semaphore::new(&device, &format!("image available (frame {i})"))).collect::<Result<_, _>>()?;
        Ok(Gpu { framebuffers, swapchain, image_available, screenshot: None, renderer, surface, device, instance })
    }

    fn recreate_swapchain(&mut self) -> Result<()> {
        let Some(gpu) = self.gpu.as_mut() else { return Ok(()) };
        gpu.renderer.wait_idle()?;
        gpu.device.wait_idle()?;
        let extent = vk::Extent2D { width: self.size.width, height: self.size.height };
        gpu.framebuffers.clear();
        let fresh = Swapchain::new(&gpu.device, &gpu.surface, &SwapchainDesc { extent, present_mode: self.args.present_mode }, Some(&gpu.swapchain))?;
        if fresh.format != gpu.swapchain.format {
            bail!("the surface format changed from {:?} to {:?}", gpu.swapchain.format, fresh.format);
        }
        gpu.swapchain = fresh; // the old one is idle (waited above) and dropped here
        gpu.renderer.resize(gpu.swapchain.extent)?;
        gpu.framebuffers = make_framebuffers(&gpu.renderer, &gpu.swapchain)?;
        gpu.screenshot = None;
        self.recreate = false;
        Ok(())
    }

    fn redraw(&mut self) -> Result<()> {
        if self.minimized || self.size.width == 0 || self.size.height == 0 {
            return Ok(());
        }
        if self.recreate {
            self.recreate_swapchain()?;
        }
        let now = Instant::now();
        let dt = self.last_frame.map_or(0.0, |t| (now - t).as_secs_f64());
        self.controls.tick(dt);
        self.scene.camera = self.controls.rig.camera();
        let settings = self.controls.settings(&self.base);
        let Some(gpu) = self.gpu.as_mut() else { return Ok(()) };
        let slot = gpu.renderer.frames.current;
        let times = gpu.renderer.begin_frame()?;
        let index = match gpu.swapchain.acquire(gpu.image_available[slot].raw)? {
            Acquired::OutOfDate => {
                gpu.renderer.frames.abandon()?;
                self.recreate = true;
                return Ok(());
            }
            Acquired::Image { index, suboptimal } => {
                self.recreate |= suboptimal;
                index
            }
        };
        let shot = self.screenshot_requested && gpu.swapchain.transfer_src;
        if shot && gpu.screenshot.is_none() {
            let e = gpu.swapchain.extent;
            gpu.screenshot = Some(Buffer::new(&gpu.device, &BufferDesc { name: "screenshot", size: e.width as u64 * e.height as u64 * 4, usage: vk::BufferUsageFlags::TRANSFER_DST, location: MemoryLocation::GpuToCpu })?);
        }
        let readback = if shot {
            gpu.screenshot.as_ref().map(|buffer| Readback { image: gpu.swapchain.images[index as usize], extent: gpu.swapchain.extent, layout: vk::ImageLayout::PRESENT_SRC_KHR, buffer })
        } else {
            None
        };
        let wait = [(gpu.image_available[slot].raw, vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)];
        let signal = [gpu.swapchain.render_finished[index as usize]];
        gpu.renderer.render(&mut self.scene, &settings, &gpu.framebuffers[index as usize], readback, &wait, &signal)?;
        if let Presented::Recreate = gpu.swapchain.present(index)? {
            self.recreate = true;
        }
        if shot {
            self.screenshot_requested = false;
            save_screenshot(gpu)?;
        }
        if let Some(t) = self.last_frame {
            self.frame_ms.push((now - t).as_secs_f64() * 1e3);
        }
        if let Some(t) = times {
            self.gpu_ms.push(t.total_ms);
        }
        self.last_frame = Some(now);
        self.frames += 1;
        if self.title_at.elapsed().as_secs_f64() > 0.5 {
            let n = self.frame_ms.len().min(30);
            let recent = &self.frame_ms[self.frame_ms.len() - n..];
            let avg = if n == 0 { 0.0 } else { recent.iter().sum::<f64>() / n as f64 };
            if let Some(w) = &self.window {
                w.set_title(&self.controls.title(avg, self.gpu_ms.last().copied()));
            }
            self.title_at = Instant::now();
        }
        Ok(())
    }

    fn on_resize(&mut self, size: PhysicalSize<u32>) {
        self.resize_events += 1;
        if size == self.size {
            return; // repeated same-size events change nothing
        }
        self.size = size;
        self.minimized = size.width == 0 || size.height == 0;
        if !self.minimized {
            self.recreate = true;
        }
    }

    fn save_state(&self) {
        let Some(path) = &self.state_path else { return };
        let state = SavedState { version: STATE_VERSION, camera: self.controls.rig, view: self.controls.view };
        if let Err(e) = state::save(path, &state) {
            eprintln!("illum: could not save the view state: {e}");
        }
    }

    fn act(&mut self, event_loop: &ActiveEventLoop, action: Action) {
        match self.controls.press(action) {
            Effect::None => {}
            Effect::Screenshot => self.screenshot_requested = true,
            Effect::Save => self.save_state(),
            Effect::PrintKeys => print!("{}", input::keymap_text()),
            Effect::Quit => {
                self.save_state();
                event_loop.exit();
            }
        }
    }

    fn run_script_steps(&mut self, event_loop: &ActiveEventLoop) {
        let due: Vec<Step> = self.script.iter().filter(|s| s.frame == self.frames).cloned().collect();
        self.script.retain(|s| s.frame != self.frames);
        for step in due {
            if let Some(k) = &step.key {
                match key_by_name(k).and_then(input::action_for) {
                    Some(a) => {
                        self.act(event_loop, a);
                        self.controls.release(a);
                    }
                    None => eprintln!("illum: script: unknown key {k:?}"),
                }
            }
            if let Some([w, h]) = step.resize {
                if let Some(win) = &self.window {
                    if let Some(size) = win.request_inner_size(PhysicalSize::new(w, h)) {
                        self.on_resize(size);
                    }
                }
            }
            if step.minimize {
                if let Some(win) = &self.window {
                    win.set_minimized(true);
                }
                // No window manager under Xvfb: deliver what a minimize reports.
                self.on_resize(PhysicalSize::new(0, 0));
            }
            if step.restore {
                if let Some(win) = self.window.clone() {
                    win.set_minimized(false);
                    self.on_resize(win.inner_size());
                }
            }
            if let Some([dx, dy]) = step.orbit {
                self.controls.rig.orbit(dx, dy);
            }
        }
    }

    fn shutdown(&mut self) {
        if let Some(gpu) = self.gpu.take() {
            let canary = gpu.instance.canary();
            let validation = gpu.instance.validation;
            drop(gpu);
            if validation {
                self.validation_messages = Some(canary.count());
            }
        }
    }
}

fn make_framebuffers(renderer: &Renderer, swapchain: &Swapchain) -> Result<Vec<Framebuffer>> {
    swapchain
        .views
        .iter()
        .enumerate()
        .map(|(i, &view)| renderer.output_framebuffer(view, swapchain.extent, &format!("swapchain framebuffer {i}")).map_err(Into::into))
        .collect()
}

fn save_screenshot(gpu: &mut Gpu) -> Result<()> {
    gpu.renderer.wait_idle()?;
    let Some(buffer) = &gpu.screenshot else { return Ok(()) };
    let e = gpu.swapchain.extent;
    let bytes = buffer.mapped()?;
    let bgra = matches!(gpu.swapchain.format, vk::Format::B8G8R8A8_SRGB | vk::Format::B8G8R8A8_UNORM);
    let mut image = RgbaImage::new(e.width, e.height);
    for (dst, src) in image.data.chunks_exact_mut(4).zip(bytes.chunks_exact(4)) {
        dst.copy_from_slice(&if bgra { [src[2], src[1], src[0], 255] } else { [src[0], src[1], src[2], 255] });
    }
    let stamp = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_millis()).unwrap_or(0);
    let path = PathBuf::from(format!("illum-screenshot-{stamp}.png"));
    image.write_png(&path).map_err(|e| anyhow!(e))?;
    println!("saved {}", path.display());
    Ok(())
}

/// Script key names: "M", "F5", "Escape", "W", ...
fn key_by_name(name: &str) -> Option<KeyCode> {
    let code = match name {
        "Escape" => KeyCode::Escape,
        "F5" => KeyCode::F5,
        "Space" => KeyCode::Space,
        "Shift" => KeyCode::ShiftLeft,
        n if n.len() == 1 => match n.chars().next()?.to_ascii_uppercase() {
            'M' => KeyCode::KeyM,
            'C' => KeyCode::KeyC,
            'T' => KeyCode::KeyT,
            'V' => KeyCode::KeyV,
            'P' => KeyCode::KeyP,
            'R' => KeyCode::KeyR,
            'H' => KeyCode::KeyH,
            'W' => KeyCode::KeyW,
            'A' => KeyCode::KeyA,
            'S' => KeyCode::KeyS,
            'D' => KeyCode::KeyD,
            _ => return None,
        },
        _ => return None,
    };
    Some(code)
}

impl ApplicationHandler for Viewer {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        let attributes = Window::default_attributes().with_title("illum").with_inner_size(self.args.size);
        let window = match event_loop.create_window(attributes) {
            Ok(w) => Arc::new(w),
            Err(e) => return self.fail(event_loop, anyhow!("cannot create a window: {e}")),
        };
        self.size = window.inner_size();
        match self.create_gpu(&window) {
            Ok(gpu) => self.gpu = Some(gpu),
            Err(e) => return self.fail(event_loop, e),
        }
        self.window = Some(window);
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => {
                self.save_state();
                event_loop.exit();
            }
            WindowEvent::Resized(size) => self.on_resize(size),
            WindowEvent::KeyboardInput { event, .. } => {
                let PhysicalKey::Code(code) = event.physical_key else { return };
                let Some(action) = input::action_for(code) else { return };
                match event.state {
                    ElementState::Pressed if !event.repeat => self.act(event_loop, action),
                    ElementState::Released => self.controls.release(action),
                    _ => {}
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let down = state == ElementState::Pressed;
                match button {
                    MouseButton::Left => self.buttons.0 = down,
                    MouseButton::Right => self.buttons.1 = down,
                    _ => {}
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let Some((x, y)) = self.cursor {
                    let (dx, dy) = (position.x - x, position.y - y);
                    if dx.is_finite() && dy.is_finite() {
                        if self.buttons.0 {
                            self.controls.rig.orbit(-dx * 0.006, dy * 0.006);
                        } else if self.buttons.1 {
                            self.controls.rig.look(dx * 0.004, -dy * 0.004);
                        }
                    }
                }
                self.cursor = Some((position.x, position.y));
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y as f64,
                    MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
                };
                if steps.is_finite() {
                    self.controls.rig.zoom(steps);
                }
            }
            WindowEvent::RedrawRequested => {
                self.run_script_steps(event_loop);
                if let Err(e) = self.redraw() {
                    return self.fail(event_loop, e);
                }
                if self.args.max_frames > 0 && self.frames >= self.args.max_frames {
                    self.save_state();
                    event_loop.exit();
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(w) = &self.window {
            w.request_redraw();
        }
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        self.shutdown();
    }
}
