//! Start-up time: the viewer's first frame from an empty driver shader cache (cold), with the
//! driver's cache only, and with both caches warm, each run as a `capture` process of its own.

use serde::{Deserialize, Serialize};
use std::time::Instant;

/// What `illum capture --report FILE` writes: its timings as JSON, for the bench to read.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CaptureTimings {
    pub frames: usize,
    /// Instance, device and renderer made (ms from the process's start).
    pub setup_ms: f64,
    /// The whole capture, PNG written (ms from the process's start).
    pub wall_ms: f64,
    /// The first frame: pipeline creation within its recording, and its GPU time (a CPU
    /// driver compiles each shader variant at its first draw).
    pub first_pipelines_ms: f64,
    pub first_record_ms: f64,
    pub first_gpu_ms: Option<f64>,
    /// Median and minimum GPU time over the timed frames.
    pub gpu_median_ms: Option<f64>,
    pub gpu_min_ms: Option<f64>,
    /// The last frame's CPU build and record.
    pub last_build_ms: f64,
    pub last_record_ms: f64,
    /// Each pass's median GPU time over the timed frames.
    #[serde(default)]
    pub pass_median_ms: Option<PassTimes>,
    /// Shadow map layers drawn over all frames, and those kept as an earlier frame drew them
    /// (nothing they see changed).
    #[serde(default)]
    pub shadow_layers_drawn: u64,
    #[serde(default)]
    pub shadow_layers_kept: u64,
}

/// A frame's GPU time by pass (`render::GpuTimes`), in milliseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PassTimes {
    pub shadows: f64,
    pub simulation: f64,
    pub particles: f64,
    pub geometry: f64,
    pub shading: f64,
    pub post: f64,
}

/// Process start to first frame written by `illum capture`, from no cache at all to every
/// cache warm, and where a warm start's time went.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Startup {
    /// The first run: no pipeline cache file and an empty driver shader cache (a fresh
    /// `MESA_SHADER_CACHE_DIR`, and `__GL_SHADER_DISK_CACHE_PATH` for NVIDIA's driver).
    pub cold_ms: f64,
    /// The driver's shader cache as the cold run left it, the pipeline cache file removed:
    /// what the driver's own cache saves.
    pub driver_cache_ms: f64,
    /// The best of two runs that find both caches.
    pub warm_ms: f64,
    /// Bytes of pipeline data the driver handed back (`vkGetPipelineCacheData`, its own
    /// 32-byte header included); NaN where no file was written.
    pub pipeline_cache_bytes: f64,
    /// The cold run's own account (its `--report`): the first frame's pipeline creation and GPU
    /// time, where a CPU driver compiles each shader variant at its first draw.
    pub cold_pipelines_ms: f64,
    pub cold_gpu_ms: f64,
    /// The best warm run's own account: setup (instance, device, renderer), the first
    /// frame's pipeline creation and its GPU time; NaN where it printed none.
    pub warm_setup_ms: f64,
    pub warm_pipelines_ms: f64,
    pub warm_gpu_ms: f64,
}

/// [`Startup`] of `illum capture` with the particles at `time` seconds.
pub(super) fn startup_time(width: u32, height: u32, time: f64) -> Option<Startup> {
    let exe = std::env::current_exe().ok()?;
    let tmp = std::env::temp_dir().join(format!("illum-startup-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let driver_cache = tmp.join("driver-cache");
    std::fs::create_dir_all(&driver_cache).ok()?;
    let (out, cache, report) = (tmp.join("frame.png"), tmp.join("pipelines.bin"), tmp.join("report.json"));
    // (ms, its own timings) of one capture; the pipeline cache file removed first where `fresh`.
    let run = |fresh: bool| -> Option<(f64, CaptureTimings)> {
        if fresh {
            let _ = std::fs::remove_file(&cache);
        }
        let t = Instant::now();
        let output = std::process::Command::new(&exe)
            .args(["capture", "--frames", "1", "--size", &format!("{width}x{height}"), "--out"])
            .arg(&out)
            .args(["--time", &time.to_string()])
            .arg("--report")
            .arg(&report)
            .env("ILLUM_PIPELINE_CACHE", &cache)
            .env("MESA_SHADER_CACHE_DIR", &driver_cache)
            .env("__GL_SHADER_DISK_CACHE_PATH", &driver_cache)
            .env_remove("MESA_SHADER_CACHE_DISABLE")
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .output()
            .ok()?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let timings = std::fs::read_to_string(&report).ok().and_then(|t| serde_json::from_str(&t).ok())?;
        output.status.success().then_some((ms, timings))
    };
    let cold = run(true);
    let driver_only = cold.as_ref().and_then(|_| run(true));
    let pipeline_cache_bytes = std::fs::metadata(&cache)
        .ok()
        .map_or(f64::NAN, |m| m.len().saturating_sub(crate::gpu::pipeline_cache::HEADER as u64) as f64);
    let warm = driver_only.as_ref().and_then(|_| Some([run(false)?, run(false)?]));
    let _ = std::fs::remove_dir_all(&tmp);
    let (cold, driver_only, [w1, w2]) = (cold?, driver_only?, warm?);
    let warm = if w1.0 <= w2.0 { w1 } else { w2 };
    Some(Startup {
        cold_ms: cold.0,
        driver_cache_ms: driver_only.0,
        warm_ms: warm.0,
        pipeline_cache_bytes,
        cold_pipelines_ms: cold.1.first_pipelines_ms,
        cold_gpu_ms: cold.1.first_gpu_ms.unwrap_or(f64::NAN),
        warm_setup_ms: warm.1.setup_ms,
        warm_pipelines_ms: warm.1.first_pipelines_ms,
        warm_gpu_ms: warm.1.first_gpu_ms.unwrap_or(f64::NAN),
    })
}
