//! The viewer's on-screen panel (F1): egui, fed by egui-winit, drawn by egui-ash-renderer in
//! a render pass of its own after the post-process pass, on the swapchain image — or, for
//! `illum capture --overlay`, on the headless output image with no window behind it. Versions
//! chosen to line up with the project's: egui-ash-renderer 0.13 uses ash 0.38 and
//! gpu-allocator 0.28, egui-winit 0.36 uses winit 0.30.

use crate::gpu::command::CommandPool;
use crate::gpu::render_pass::{attachment, single_subpass, RenderPass};
use crate::gpu::{Device, GpuError, GpuResult, VkContext};
use ash::vk;
use egui_ash_renderer::{Options, RenderMode, Renderer};
use std::sync::{Arc, Mutex};
use winit::window::Window;

pub struct Overlay {
    pub ctx: egui::Context,
    /// The window's input (none headless: the panel is drawn, not used).
    state: Option<egui_winit::State>,
    // Field order is drop order: the renderer's buffers and textures before the allocator.
    renderer: Renderer<egui_ash_renderer::allocator::GpuAllocator>,
    _allocator: Arc<Mutex<gpu_allocator::vulkan::Allocator>>,
    framebuffers: Vec<vk::Framebuffer>,
    framebuffer_extent: vk::Extent2D,
    render_pass: RenderPass,
    uploads: CommandPool,
    /// What the last `run` produced, drawn by `record`.
    primitives: Vec<egui::ClippedPrimitive>,
    pixels_per_point: f32,
    /// The panel's right edge in points, as the last `run` laid it out.
    pub panel_right: f32,
    /// Textures egui asked to free, freed once the frames that used them are done.
    to_free: Vec<egui::TextureId>,
    /// The panel is shown (the labels are, whether it is or not).
    pub visible: bool,
    /// Side by side: each view's label (`app::view_labels`).
    pub labels: Vec<super::view_labels::ViewLabel>,
    device: Arc<Device>,
}

impl Overlay {
    /// The output pixels the panel covers at the image's left (0 while hidden): the views are
    /// laid out beside them (`RenderSettings::panel_width`).
    pub fn covered_left(&self) -> u32 {
        if self.visible {
            (self.panel_right * self.pixels_per_point).ceil() as u32
        } else {
            0
        }
    }
}

fn err(context: &'static str) -> impl Fn(egui_ash_renderer::RendererError) -> GpuError {
    move |e| GpuError::Setup(format!("{context}: {e}"))
}

/// Where the panel is drawn: a window's swapchain images (left for presentation) or the
/// headless output image (left for the copy to the host).
pub enum OverlayTarget<'a> {
    Window(&'a Window),
    Headless,
}

impl Overlay {
    pub fn new(
        device: &Arc<Device>,
        target: OverlayTarget<'_>,
        format: vk::Format,
        frames_in_flight: usize,
    ) -> GpuResult<Self> {
        let layout = match target {
            OverlayTarget::Window(_) => vk::ImageLayout::PRESENT_SRC_KHR,
            OverlayTarget::Headless => vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        };
        let render_pass = overlay_pass(device, format, layout)?;
        let allocator = gpu_allocator::vulkan::Allocator::new(&gpu_allocator::vulkan::AllocatorCreateDesc {
            instance: device.instance.raw.clone(),
            device: device.raw.clone(),
            physical_device: device.physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .map_err(|source| GpuError::Alloc { name: "overlay allocator".into(), source })?;
        let allocator = Arc::new(Mutex::new(allocator));
        let options =
            Options { in_flight_frames: frames_in_flight, srgb_framebuffer: is_srgb(format), ..Default::default() };
        let renderer = Renderer::with_gpu_allocator(
            allocator.clone(),
            device.raw.clone(),
            RenderMode::RenderPass(render_pass.raw),
            options,
        )
        .map_err(err("the overlay renderer"))?;
        let ctx = egui::Context::default();
        let max_side = device.properties.limits.max_image_dimension2_d as usize;
        let state = match target {
            OverlayTarget::Window(window) => Some(egui_winit::State::new(
                ctx.clone(),
                egui::ViewportId::ROOT,
                window,
                Some(window.scale_factor() as f32),
                None,
                Some(max_side),
            )),
            OverlayTarget::Headless => None,
        };
        Ok(Self {
            ctx,
            state,
            renderer,
            _allocator: allocator,
            framebuffers: Vec::new(),
            framebuffer_extent: vk::Extent2D::default(),
            render_pass,
            uploads: CommandPool::new(device, "overlay uploads")?,
            primitives: Vec::new(),
            pixels_per_point: 1.0,
            panel_right: 0.0,
            to_free: Vec::new(),
            visible: false,
            labels: Vec::new(),
            device: device.clone(),
        })
    }

    /// Passes a window event to the panel; `true` when the panel used it (the camera must not).
    pub fn on_window_event(&mut self, window: &Window, event: &winit::event::WindowEvent) -> bool {
        match self.state.as_mut() {
            Some(state) if self.visible => state.on_window_event(window, event).consumed,
            _ => false,
        }
    }

    /// Runs the panel's UI for this frame and uploads the textures it changed. Call after
    /// the frame slot's fence (textures egui frees are freed here, a frame later). `window`:
    /// the window whose input the panel takes; none headless.
    pub fn run(&mut self, window: Option<&Window>, ui: impl FnMut(&mut egui::Ui)) -> GpuResult<()> {
        self.primitives.clear();
        if !self.to_free.is_empty() {
            self.device.wait_idle()?;
            for id in std::mem::take(&mut self.to_free) {
                self.renderer.free_texture(id).map_err(err("freeing overlay textures"))?;
            }
        }
        if !self.visible && self.labels.is_empty() {
            return Ok(());
        }
        let input = match (self.state.as_mut(), window) {
            (Some(state), Some(window)) => state.take_egui_input(window),
            // Headless: one still frame of the framebuffer's size, at one pixel per point.
            _ => {
                let e = self.framebuffer_extent;
                let size = egui::vec2(e.width as f32, e.height as f32);
                egui::RawInput {
                    screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, size)),
                    ..Default::default()
                }
            }
        };
        let (visible, labels) = (self.visible, &self.labels);
        let mut panel = ui;
        let output = self.ctx.run_ui(input, |root| {
            if visible {
                panel(root);
            }
            super::view_labels::paint(root.ctx(), labels);
        });
        if let (Some(state), Some(window)) = (self.state.as_mut(), window) {
            state.handle_platform_output(window, output.platform_output);
        }
        for (id, deltas) in &output.textures_delta.set {
            for delta in deltas {
                self.renderer
                    .set_texture(self.device.queue, self.uploads.raw, *id, delta)
                    .map_err(err("uploading overlay textures"))?;
            }
        }
        self.to_free.extend(output.textures_delta.free.iter().copied());
        self.pixels_per_point = output.pixels_per_point;
        self.primitives = self.ctx.tessellate(output.shapes, output.pixels_per_point);
        Ok(())
    }

    /// Makes a framebuffer per swapchain image view (again when the swapchain changed).
    ///
    /// # Safety
    /// No frame in flight may use the old framebuffers (the caller waited after a recreate).
    pub unsafe fn fit(&mut self, views: &[vk::ImageView], extent: vk::Extent2D) -> GpuResult<()> {
        if self.framebuffer_extent == extent && self.framebuffers.len() == views.len() {
            return Ok(());
        }
        self.device.wait_idle()?;
        self.destroy_framebuffers();
        for &view in views {
            let attachments = [view];
            let info = vk::FramebufferCreateInfo::default()
                .render_pass(self.render_pass.raw)
                .attachments(&attachments)
                .width(extent.width)
                .height(extent.height)
                .layers(1);
            // SAFETY: the view and the pass are live; destroyed before them (Drop, fit).
            let fb = unsafe { self.device.raw.create_framebuffer(&info, None) }.ctx("vkCreateFramebuffer")?;
            self.framebuffers.push(fb);
        }
        self.framebuffer_extent = extent;
        Ok(())
    }

    fn destroy_framebuffers(&mut self) {
        for fb in self.framebuffers.drain(..) {
            // SAFETY: callers waited for the device; no frame uses the framebuffer.
            unsafe { self.device.raw.destroy_framebuffer(fb, None) };
        }
    }

    /// Draws the panel over image `index` of those [`fit`](Self::fit) was given (after the
    /// post pass left it in PRESENT_SRC_KHR, or TRANSFER_SRC_OPTIMAL headless); nothing when
    /// hidden.
    ///
    /// # Safety
    /// `cmd` must be recording outside a render pass, after the post pass wrote the image.
    pub unsafe fn record(&mut self, cmd: vk::CommandBuffer, index: u32) -> GpuResult<()> {
        if self.primitives.is_empty() {
            return Ok(());
        }
        let Some(&framebuffer) = self.framebuffers.get(index as usize) else { return Ok(()) };
        let area = vk::Rect2D { offset: vk::Offset2D::default(), extent: self.framebuffer_extent };
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(self.render_pass.raw)
            .framebuffer(framebuffer)
            .render_area(area);
        // SAFETY: guaranteed by the caller; pass and framebuffer are live.
        unsafe { self.device.raw.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE) };
        let drawn = self.renderer.cmd_draw(cmd, self.framebuffer_extent, self.pixels_per_point, &self.primitives);
        // SAFETY: the pass begun above.
        unsafe { self.device.raw.cmd_end_render_pass(cmd) };
        drawn.map_err(err("drawing the overlay"))
    }
}

impl Drop for Overlay {
    fn drop(&mut self) {
        let _ = self.device.wait_idle();
        self.destroy_framebuffers();
        // The pass goes with its field (the renderer's pipelines made with it do not need it to
        // exist to be destroyed).
    }
}

fn is_srgb(format: vk::Format) -> bool {
    matches!(format, vk::Format::B8G8R8A8_SRGB | vk::Format::R8G8B8A8_SRGB)
}

/// One subpass over the output image, keeping what the post pass wrote and leaving the image
/// in `layout`, as the post pass left it.
fn overlay_pass(device: &Arc<Device>, format: vk::Format, layout: vk::ImageLayout) -> GpuResult<RenderPass> {
    use vk::{AttachmentLoadOp as Load, AttachmentStoreOp as Store};
    let attachments = [attachment(format, Load::LOAD, Store::STORE, layout).initial_layout(layout)];
    let color = [vk::AttachmentReference { attachment: 0, layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL }];
    use vk::AccessFlags as A;
    use vk::PipelineStageFlags as S;
    let dependencies = [
        // Orders the post pass's colour writes (and its layout change) before the panel's
        // loads and blends over them.
        vk::SubpassDependency::default()
            .src_subpass(vk::SUBPASS_EXTERNAL)
            .dst_subpass(0)
            .src_stage_mask(S::COLOR_ATTACHMENT_OUTPUT)
            .dst_stage_mask(S::COLOR_ATTACHMENT_OUTPUT)
            .src_access_mask(A::COLOR_ATTACHMENT_WRITE)
            .dst_access_mask(A::COLOR_ATTACHMENT_READ | A::COLOR_ATTACHMENT_WRITE),
        // Orders the panel's writes before what follows (a screenshot copy, the present).
        vk::SubpassDependency::default()
            .src_subpass(0)
            .dst_subpass(vk::SUBPASS_EXTERNAL)
            .src_stage_mask(S::COLOR_ATTACHMENT_OUTPUT)
            .dst_stage_mask(S::TRANSFER | S::BOTTOM_OF_PIPE)
            .src_access_mask(A::COLOR_ATTACHMENT_WRITE)
            .dst_access_mask(A::TRANSFER_READ),
    ];
    single_subpass(device, &attachments, &color, None, &dependencies, "panel pass")
}

/// Shows or hides the panel, making it on first use (a message, no panel, if that fails).
pub fn toggle(overlay: &mut Option<Overlay>, gpu: &super::window_gpu::WindowGpu, window: &Window) {
    if let Some(o) = ensure(overlay, gpu, window) {
        o.visible = !o.visible;
    }
}

/// The overlay, made hidden on first use (a message and none if that fails).
pub fn ensure<'a>(
    overlay: &'a mut Option<Overlay>,
    gpu: &super::window_gpu::WindowGpu,
    window: &Window,
) -> Option<&'a mut Overlay> {
    if overlay.is_none() {
        let frames = crate::gpu::frame::FRAMES_IN_FLIGHT;
        match Overlay::new(&gpu.device, OverlayTarget::Window(window), gpu.presenter.format(), frames) {
            Ok(o) => *overlay = Some(o),
            Err(e) => eprintln!("illum: the panel is unavailable: {e}"),
        }
    }
    overlay.as_mut()
}

/// One frame of the panel: framebuffers fitted to the swapchain, the UI run with `edits`.
pub fn run_frame(
    overlay: &mut Overlay,
    window: &Window,
    gpu: &super::window_gpu::WindowGpu,
    stats: &super::frame_stats::FrameStats,
    reload_error: Option<&str>,
    edits: super::panel::Edits<'_>,
) -> GpuResult<()> {
    // SAFETY: a swapchain recreate waited for the device before its views changed.
    unsafe { overlay.fit(gpu.presenter.image_views(), gpu.presenter.extent())? };
    let (frame_ms, gpu_ms) = stats.recent(240);
    let passes = stats.recent_passes(240);
    let validation = gpu.instance.validation.then(|| gpu.instance.canary().count());
    let info = super::panel::PanelInfo {
        frame_ms: &frame_ms,
        gpu_ms: &gpu_ms,
        passes: &passes,
        shadow_layers: stats.shadow_layers,
        validation_messages: validation,
        reload_error,
    };
    let mut edits = edits;
    let mut right = 0.0;
    overlay.run(Some(window), |ui| right = super::panel::show(ui, &mut edits, &info))?;
    overlay.panel_right = right;
    Ok(())
}

/// The overlay as the viewer shows it, made to draw over a headless capture of `extent` into
/// `view`: the panel (F1) where `panel` (`illum capture --overlay`), and side by side the
/// views' labels. Its UI runs with no input, twice, so the second pass lays out with the
/// sizes the first measured; then once more with the labels of the views beside the panel.
pub fn for_capture(
    device: &Arc<Device>,
    (view, extent): (vk::ImageView, vk::Extent2D),
    scene: &mut crate::scene::Scene,
    settings: &crate::render::RenderSettings,
    panel: bool,
    validation_messages: Option<u64>,
) -> GpuResult<Overlay> {
    let format = crate::render::targets::OUTPUT_FORMAT;
    let mut overlay = Overlay::new(device, OverlayTarget::Headless, format, crate::gpu::frame::FRAMES_IN_FLIGHT)?;
    overlay.visible = panel;
    // SAFETY: a new overlay: no frame has used a framebuffer of it.
    unsafe { overlay.fit(&[view], extent)? };
    let mut view_state = super::state::ViewState {
        model: settings.model,
        contours: settings.contours_on(settings.model),
        wood: settings.wood,
        compare: settings.compare,
        aa: settings.aa,
        up: Default::default(),
        invert_orbit: false,
        shadows: settings.shadows.mode,
    };
    let mut base = settings.clone();
    let (mut material, mut selection, mut saved, mut save_as, mut request) =
        (0, None, String::new(), String::new(), None);
    let info = super::panel::PanelInfo {
        frame_ms: &[],
        gpu_ms: &[],
        passes: &[],
        shadow_layers: None,
        validation_messages,
        reload_error: None,
    };
    for pass in 0..3 {
        if pass == 2 {
            let beside = crate::render::RenderSettings { panel_width: overlay.covered_left(), ..settings.clone() };
            overlay.labels = super::view_labels::of(scene, &beside, extent);
        }
        let mut edits = super::panel::Edits {
            scene,
            view: &mut view_state,
            base: &mut base,
            selected: &mut material,
            selection: &mut selection,
            save_to: None,
            saved: &mut saved,
            save_as: &mut save_as,
            request: &mut request,
            obj: false,
        };
        let mut right = 0.0;
        overlay.run(None, |ui| right = super::panel::show(ui, &mut edits, &info))?;
        overlay.panel_right = right;
    }
    Ok(overlay)
}
