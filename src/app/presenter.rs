//! The viewer's presentation: the window surface, its swapchain, the post pass's framebuffer
//! per swapchain image, the image-available semaphore per frame slot, and screenshots (a copy
//! of a presented image to the host, written as PNG).

use crate::gpu::frame::FRAMES_IN_FLIGHT;
use crate::gpu::render_pass::Framebuffer;
use crate::gpu::swapchain::{Acquired, Presented, Semaphore, Surface, Swapchain, SwapchainDesc};
use crate::gpu::{Buffer, BufferDesc, Device};
use crate::image::RgbaImage;
use crate::render::passes::readback::Readback;
use crate::render::Renderer;
use anyhow::{anyhow, bail, Result};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::path::PathBuf;
use std::sync::Arc;

pub struct Presenter {
    // Field order is drop order: framebuffers before the swapchain views they use, the
    // swapchain before its surface. The owner waits for the device before dropping this.
    framebuffers: Vec<Framebuffer>,
    swapchain: Swapchain,
    image_available: Vec<Semaphore>,
    /// Host-visible copy of one swapchain image, made on the first screenshot.
    screenshot: Option<Buffer>,
    surface: Surface,
    present_mode: vk::PresentModeKHR,
    /// Frames rendered but not presented because the window had changed size since their
    /// image was acquired (presenting them would only be SUBOPTIMAL).
    pub withheld: u64,
    /// SUBOPTIMAL presents after a check that found the surface the swapchain's size, and
    /// that query it at another size right after: the window was resized during the present.
    pub raced: Vec<(vk::Extent2D, vk::Extent2D)>,
    /// SUBOPTIMAL presents with no such proof (counted as validation failures by the viewer).
    pub unexplained_suboptimal: u64,
    device: Arc<Device>,
}

impl Presenter {
    /// A swapchain of `extent` on `surface`; call [`attach`](Self::attach) with the renderer
    /// made for its format before the first frame.
    pub fn new(
        device: &Arc<Device>,
        surface: Surface,
        extent: vk::Extent2D,
        present_mode: vk::PresentModeKHR,
    ) -> Result<Self> {
        let swapchain = Swapchain::new(device, &surface, &SwapchainDesc { extent, present_mode }, None)?;
        let image_available = (0..FRAMES_IN_FLIGHT)
            .map(|i| Semaphore::new(device, &format!("image available (frame {i})")))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            framebuffers: Vec::new(),
            swapchain,
            image_available,
            screenshot: None,
            surface,
            present_mode,
            withheld: 0,
            raced: Vec::new(),
            unexplained_suboptimal: 0,
            device: device.clone(),
        })
    }

    pub fn format(&self) -> vk::Format {
        self.swapchain.format
    }

    pub fn extent(&self) -> vk::Extent2D {
        self.swapchain.extent
    }

    /// Makes the post pass's framebuffer for every swapchain image.
    pub fn attach(&mut self, renderer: &Renderer) -> Result<()> {
        let extent = self.swapchain.extent;
        self.framebuffers = (self.swapchain.views.iter().enumerate())
            .map(|(i, &view)| renderer.output_framebuffer(view, extent, &format!("swapchain framebuffer {i}")))
            .collect::<Result<_, _>>()?;
        Ok(())
    }

    /// Replaces the swapchain with one of `extent` and resizes the renderer to match.
    pub fn recreate(&mut self, extent: vk::Extent2D, renderer: &mut Renderer) -> Result<()> {
        // The presentation engine and every frame may still use the old images, views and
        // semaphores: one wait for the whole device covers both.
        self.device.wait_idle()?;
        self.framebuffers.clear();
        let desc = SwapchainDesc { extent, present_mode: self.present_mode };
        let fresh = Swapchain::new(&self.device, &self.surface, &desc, Some(&self.swapchain))?;
        if fresh.format != self.swapchain.format {
            bail!("the surface format changed from {:?} to {:?}", self.swapchain.format, fresh.format);
        }
        self.swapchain = fresh; // the old one is idle (waited above) and dropped here
        renderer.resize(self.swapchain.extent)?;
        self.attach(renderer)?;
        self.screenshot = None;
        Ok(())
    }

    /// Acquires the next image for frame slot `slot`: `None` when the swapchain is out of
    /// date (nothing acquired: recreate and skip the frame), else the image index and
    /// whether to recreate after presenting it.
    pub fn acquire(&self, slot: usize) -> Result<Option<(u32, bool)>> {
        Ok(match self.swapchain.acquire(self.image_available[slot].raw)? {
            Acquired::OutOfDate => None,
            Acquired::Image { index, suboptimal } => Some((index, suboptimal)),
        })
    }

    /// The semaphore slot `slot`'s submission waits on before writing its image.
    pub fn image_available(&self, slot: usize) -> vk::Semaphore {
        self.image_available[slot].raw
    }

    /// The semaphore the frame rendering image `index` signals and its present waits on.
    pub fn render_finished(&self, index: u32) -> vk::Semaphore {
        self.swapchain.render_finished[index as usize]
    }

    /// The swapchain's image views (the panel draws into them).
    pub fn image_views(&self) -> &[vk::ImageView] {
        &self.swapchain.views
    }

    pub fn framebuffer(&self, index: u32) -> &Framebuffer {
        &self.framebuffers[index as usize]
    }

    /// Whether swapchain images can be copied to the host (screenshots).
    pub fn can_screenshot(&self) -> bool {
        self.swapchain.transfer_src
    }

    /// Whether swapchain images take copies (TRANSFER_DST): the renderer copies the direct
    /// frame's background in. Decided once, for the renderer's passes: a recreated swapchain
    /// asks for the same usage of the same surface.
    pub fn takes_copies(&self) -> bool {
        self.swapchain.transfer_dst
    }

    /// Whether the swapchain's images can be copied from (mesh anti-aliasing reads a copy).
    pub fn gives_copies(&self) -> bool {
        self.swapchain.transfer_src
    }

    /// Swapchain image `index`.
    pub fn image(&self, index: u32) -> vk::Image {
        self.swapchain.images[index as usize]
    }

    /// Makes the screenshot buffer if there is none yet. Only where
    /// [`can_screenshot`](Self::can_screenshot).
    pub fn prepare_screenshot(&mut self) -> Result<()> {
        if self.screenshot.is_none() {
            let e = self.swapchain.extent;
            let desc = BufferDesc {
                name: "screenshot",
                size: e.width as u64 * e.height as u64 * 4,
                usage: vk::BufferUsageFlags::TRANSFER_DST,
                location: MemoryLocation::GpuToCpu,
            };
            self.screenshot = Some(Buffer::new(&self.device, &desc)?);
        }
        Ok(())
    }

    /// The copy of image `index` into the screenshot buffer; `None` before
    /// [`prepare_screenshot`](Self::prepare_screenshot).
    pub fn screenshot_copy(&self, index: u32) -> Option<Readback<'_>> {
        let buffer = self.screenshot.as_ref()?;
        let image = self.swapchain.images[index as usize];
        Some(Readback { image, extent: self.swapchain.extent, layout: vk::ImageLayout::PRESENT_SRC_KHR, buffer })
    }

    /// What the presents met of the window system, for the report at exit.
    pub fn races(&self) -> Races {
        Races { withheld: self.withheld, raced: self.raced.clone() }
    }

    /// Presents image `index`; `true` when the swapchain should be recreated.
    ///
    /// On X11 the surface's extent is the window's, which the X server changes whenever a
    /// client (a window manager, `xdotool windowsize`) asks, with no way for the application
    /// to hold it still. So: the extent is checked first, and a frame for an old size is not
    /// presented at all (the recreate destroys the old swapchain, which releases its image);
    /// a resize that lands between that check and the present still makes it SUBOPTIMAL —
    /// which the spec allows ("the swapchain no longer matches the surface properties
    /// exactly, but can still be used to present") and which the best-practices layer reports
    /// for every such present. Each one is matched with a second query that finds the window
    /// at another size, and recorded in `raced` as the proof.
    pub fn present(&mut self, index: u32) -> Result<bool> {
        let expected = self.swapchain.extent;
        if self.surface.current_extent(&self.device)?.is_some_and(|e| e != expected) {
            self.withheld += 1;
            return Ok(true);
        }
        Ok(match self.swapchain.present(index)? {
            Presented::Ok => false,
            Presented::OutOfDate => true,
            Presented::Suboptimal => {
                match self.surface.current_extent(&self.device)? {
                    Some(now) if now != expected => self.raced.push((expected, now)),
                    _ => self.unexplained_suboptimal += 1,
                }
                true
            }
        })
    }

    /// Writes the screenshot buffer as `illum-screenshot-<local date and time>.png` in
    /// `folder` (made if missing). The frame that filled it must have finished (its fence).
    pub fn save_screenshot(&self, folder: &std::path::Path) -> Result<PathBuf> {
        let buffer = self.screenshot.as_ref().ok_or_else(|| anyhow!("no screenshot was taken"))?;
        let e = self.swapchain.extent;
        let bytes = buffer.mapped()?;
        let bgra = matches!(self.swapchain.format, vk::Format::B8G8R8A8_SRGB | vk::Format::B8G8R8A8_UNORM);
        let mut image = RgbaImage::new(e.width, e.height);
        for (dst, src) in image.data.chunks_exact_mut(4).zip(bytes.chunks_exact(4)) {
            dst.copy_from_slice(&if bgra { [src[2], src[1], src[0], 255] } else { [src[0], src[1], src[2], 255] });
        }
        std::fs::create_dir_all(folder).map_err(|e| anyhow!("screenshot folder {}: {e}", folder.display()))?;
        let path = screenshot_path(folder, std::time::SystemTime::now());
        image.write_png(&path).map_err(|e| anyhow!(e))?;
        Ok(path)
    }
}

/// Frames withheld and presents proven to have raced a resize (`Presenter::present`).
pub struct Races {
    pub withheld: u64,
    pub raced: Vec<(vk::Extent2D, vk::Extent2D)>,
}

impl Races {
    /// Prints what happened and returns the validation messages that count: every message,
    /// less the SuboptimalSwapchain warnings each matched by a present proven to have raced a
    /// window resize (reported, not hidden).
    pub fn validation_messages(&self, canary: &crate::gpu::debug::ValidationCanary) -> u64 {
        if self.withheld > 0 {
            println!(
                "{} frames not presented: the window had changed size since their image was acquired",
                self.withheld
            );
        }
        let proven = canary.suboptimal_swapchain().min(self.raced.len() as u64);
        if proven > 0 {
            let sizes: Vec<String> = self
                .raced
                .iter()
                .map(|(a, b)| format!("{}x{} -> {}x{}", a.width, a.height, b.width, b.height))
                .collect();
            println!(
                "{proven} SuboptimalSwapchain warnings, each from a present the window was resized during \
                 (surface extent before and after it: {})",
                sizes.join(", ")
            );
        }
        canary.count() - proven
    }
}

/// `folder/illum-screenshot-YYYY-MM-DD-HHMMSS-mmm.png` in local time at `now` (names sort as
/// the shots were taken), a millisecond later where that file exists.
pub fn screenshot_path(folder: &std::path::Path, now: std::time::SystemTime) -> PathBuf {
    let since = now.duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    let mut ms = since.as_millis() as i64;
    loop {
        let path = folder.join(format!("illum-screenshot-{}.png", local_stamp(ms)));
        if !path.exists() {
            return path;
        }
        ms += 1;
    }
}

/// Milliseconds since the epoch as local `YYYY-MM-DD-HHMMSS-mmm`.
fn local_stamp(ms: i64) -> String {
    let seconds = ms.div_euclid(1000) as libc::time_t;
    // SAFETY: `tm` is plain data, zeroed; localtime_r writes it and reads only `seconds`.
    let tm = unsafe {
        let mut tm: libc::tm = std::mem::zeroed();
        libc::localtime_r(&seconds, &mut tm);
        tm
    };
    format!(
        "{:04}-{:02}-{:02}-{:02}{:02}{:02}-{:03}",
        tm.tm_year + 1900,
        tm.tm_mon + 1,
        tm.tm_mday,
        tm.tm_hour,
        tm.tm_min,
        tm.tm_sec,
        ms.rem_euclid(1000)
    )
}

#[cfg(test)]
mod tests {
    /// Screenshot names read as a date and time, sort as taken, and never overwrite a shot.
    #[test]
    fn screenshots_are_named_by_date_and_time() {
        let dir = std::env::temp_dir().join(format!("illum-shots-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("scratch");
        let t = std::time::UNIX_EPOCH + std::time::Duration::from_millis(1_766_500_000_123);
        let first = super::screenshot_path(&dir, t);
        let name = first.file_name().and_then(|n| n.to_str()).expect("name").to_string();
        let stamp = name.trim_start_matches("illum-screenshot-").trim_end_matches(".png");
        let parts: Vec<&str> = stamp.split('-').collect();
        assert_eq!(parts.iter().map(|p| p.len()).collect::<Vec<_>>(), [4, 2, 2, 6, 3], "{name}");
        assert!(stamp.starts_with("2025-12-2") && stamp.ends_with("-123"), "{name}");
        std::fs::write(&first, b"").expect("a shot");
        let second = super::screenshot_path(&dir, t);
        assert_ne!(first, second, "the next shot in the same millisecond gets its own name");
        assert!(second > first, "and sorts after it");
        let later = super::screenshot_path(&dir, t + std::time::Duration::from_secs(3600));
        assert!(later > second, "a later shot sorts later");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
