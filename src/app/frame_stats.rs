//! The viewer's frame statistics: frame and GPU times of the recent frames in fixed-size
//! windows (memory does not grow with the session), for the title and the closing report.

use crate::render::GpuTimes;
use crate::stats::Summary;
use std::time::Instant;

/// The GPU passes timed apart, as the panel's graph names them.
pub const PASSES: [&str; 6] = ["shadows", "simulation", "geometry", "particles", "shading", "post"];

fn pass_times(t: &GpuTimes) -> [f64; PASSES.len()] {
    [t.shadows_ms, t.simulation_ms, t.geometry_ms, t.particles_ms, t.shading_ms, t.post_ms]
}

/// Frames whose times are kept: about 17 s at 60 Hz.
pub const WINDOW: usize = 1024;

/// The last `WINDOW` values, oldest overwritten first.
#[derive(Debug, Default)]
struct Window {
    values: Vec<f64>,
    next: usize,
}

impl Window {
    fn push(&mut self, v: f64) {
        if self.values.len() < WINDOW {
            self.values.push(v);
        } else {
            self.values[self.next] = v;
        }
        self.next = (self.next + 1) % WINDOW;
    }

    /// The most recent value.
    fn last(&self) -> Option<f64> {
        let i = if self.next == 0 { self.values.len().checked_sub(1)? } else { self.next - 1 };
        self.values.get(i).copied()
    }

    /// The most recent `n` values, oldest first.
    fn latest(&self, n: usize) -> Vec<f64> {
        let (len, n) = (self.values.len(), n.min(self.values.len()));
        (0..n).rev().map(|k| self.values[(self.next + len - 1 - k) % len]).collect()
    }

    /// Mean of the most recent `n` values.
    fn recent_mean(&self, n: usize) -> f64 {
        let n = n.min(self.values.len());
        if n == 0 {
            return 0.0;
        }
        let len = self.values.len();
        (0..n).map(|k| self.values[(self.next + len - 1 - k) % len]).sum::<f64>() / n as f64
    }
}

#[derive(Debug, Default)]
pub struct FrameStats {
    /// Frames rendered in the whole session.
    pub frames: u64,
    last_frame: Option<Instant>,
    /// Whether the first interval (start-up, the first pipelines) was skipped already.
    warmed_up: bool,
    frame_ms: Window,
    gpu_ms: Window,
    /// Each of [`PASSES`], per frame.
    passes: [Window; PASSES.len()],
    /// The last finished frame's shadow map layers: drawn, and kept unchanged.
    pub shadow_layers: Option<(u32, u32)>,
}

impl FrameStats {
    /// Records a frame that started at `now`, with the GPU time it measured for an earlier one.
    pub fn frame(&mut self, now: Instant, gpu: Option<GpuTimes>) {
        if let Some(t) = self.last_frame {
            if self.warmed_up {
                self.frame_ms.push((now - t).as_secs_f64() * 1e3);
            }
            self.warmed_up = true;
        }
        if let Some(g) = gpu {
            self.gpu_ms.push(g.total_ms);
            for (window, ms) in self.passes.iter_mut().zip(pass_times(&g)) {
                window.push(ms);
            }
        }
        self.last_frame = Some(now);
        self.frames += 1;
    }

    /// The viewer goes idle (renders on demand): the gap until the next frame is not a frame
    /// time, and camera motion must not jump across it.
    /// The most recent frame times (ms) and GPU times, oldest first, at most `n` of each.
    pub fn recent(&self, n: usize) -> (Vec<f64>, Vec<f64>) {
        (self.frame_ms.latest(n), self.gpu_ms.latest(n))
    }

    /// The most recent GPU times of each pass of [`PASSES`], oldest first, at most `n` each.
    pub fn recent_passes(&self, n: usize) -> Vec<(&'static str, Vec<f64>)> {
        PASSES.iter().zip(&self.passes).map(|(&name, w)| (name, w.latest(n))).collect()
    }

    pub fn pause(&mut self) {
        self.last_frame = None;
    }

    /// Seconds since the last recorded frame (0 before the first).
    pub fn since_last(&self, now: Instant) -> f64 {
        self.last_frame.map_or(0.0, |t| (now - t).as_secs_f64())
    }

    /// Mean frame time over the last 30 frames, for the title.
    /// The recent frames' mean interval; `None` while frames come only on demand (a still
    /// scene draws one frame per change: there is no interval to show).
    pub fn title_ms(&self) -> Option<f64> {
        (!self.frame_ms.values.is_empty()).then(|| self.frame_ms.recent_mean(30))
    }

    pub fn last_gpu_ms(&self) -> Option<f64> {
        self.gpu_ms.last()
    }

    /// "N frames: median frame time X ms (last K), GPU median Y ms", or `None` before two
    /// frame intervals were measured.
    pub fn report(&self) -> Option<String> {
        if self.frame_ms.values.is_empty() {
            return None;
        }
        let frame = Summary::of(&self.frame_ms.values);
        let gpu = if self.gpu_ms.values.is_empty() {
            String::new()
        } else {
            format!(", GPU median {:.2} ms", Summary::of(&self.gpu_ms.values).median)
        };
        Some(format!("{} frames: median frame time {:.2} ms (last {}){gpu}", self.frames, frame.median, frame.count))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn windows_stay_bounded_and_keep_the_latest() {
        let mut stats = FrameStats::default();
        let t0 = Instant::now();
        for i in 0..(3 * WINDOW as u64) {
            let gpu = GpuTimes { total_ms: i as f64, post_ms: 0.5 * i as f64, ..GpuTimes::default() };
            stats.frame(t0 + Duration::from_millis(10 * i), Some(gpu));
        }
        assert_eq!(stats.frames, 3 * WINDOW as u64);
        assert_eq!(stats.frame_ms.values.len(), WINDOW);
        assert_eq!(stats.gpu_ms.values.len(), WINDOW);
        assert_eq!(stats.last_gpu_ms(), Some((3 * WINDOW - 1) as f64));
        let passes = stats.recent_passes(4);
        assert!(passes.iter().all(|(_, v)| v.len() == 4) && stats.passes.iter().all(|w| w.values.len() == WINDOW));
        let post = &passes.iter().find(|(n, _)| *n == "post").expect("post").1;
        assert_eq!(post.last().copied(), Some(0.5 * (3 * WINDOW - 1) as f64), "the latest last");
        assert!((stats.title_ms().expect("intervals") - 10.0).abs() < 1e-6);
        let report = stats.report().expect("frames were timed");
        assert!(
            report.starts_with(&format!("{} frames: median frame time 10.00 ms (last {WINDOW})", 3 * WINDOW)),
            "{report}"
        );
    }
}
