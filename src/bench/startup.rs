//! Start-up time: the viewer's first frame from an empty driver shader cache (cold), with the
//! driver's cache only, and with both caches warm, each run as a `capture` process of its own.

use std::time::Instant;

/// Process start to first frame written by `illum capture`, from no cache at all to every
/// cache warm, and where a warm start's time went.
#[derive(Clone, Copy, Debug)]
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
    /// The cold run's own account (its stderr): the first frame's pipeline creation and GPU
    /// time, where a CPU driver compiles each shader variant at its first draw.
    pub cold_pipelines_ms: f64,
    pub cold_gpu_ms: f64,
    /// The best warm run's own account: setup (instance, device, renderer), the first
    /// frame's pipeline creation and its GPU time; NaN where it printed none.
    pub warm_setup_ms: f64,
    pub warm_pipelines_ms: f64,
    pub warm_gpu_ms: f64,
}

/// A number printed right after `key` in `text`, NaN where there is none.
fn number_after(text: &str, key: &str) -> f64 {
    let number = text
        .find(key)
        .map(|at| &text[at + key.len()..])
        .and_then(|rest| rest.split(|c: char| !(c.is_ascii_digit() || c == '.')).next().and_then(|n| n.parse().ok()));
    number.unwrap_or(f64::NAN)
}

/// [`Startup`] of `illum capture` with the particles at `time` seconds.
pub(super) fn startup_time(width: u32, height: u32, time: f64) -> Option<Startup> {
    let exe = std::env::current_exe().ok()?;
    let tmp = std::env::temp_dir().join(format!("illum-startup-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let driver_cache = tmp.join("driver-cache");
    std::fs::create_dir_all(&driver_cache).ok()?;
    let (out, cache) = (tmp.join("frame.png"), tmp.join("pipelines.bin"));
    // (ms, stderr) of one capture; the pipeline cache file removed first where `fresh`.
    let run = |fresh: bool| -> Option<(f64, String)> {
        if fresh {
            let _ = std::fs::remove_file(&cache);
        }
        let t = Instant::now();
        let output = std::process::Command::new(&exe)
            .args(["capture", "--frames", "1", "--size", &format!("{width}x{height}"), "--out"])
            .arg(&out)
            .args(["--time", &time.to_string()])
            .env("ILLUM_PIPELINE_CACHE", &cache)
            .env("MESA_SHADER_CACHE_DIR", &driver_cache)
            .env("__GL_SHADER_DISK_CACHE_PATH", &driver_cache)
            .env_remove("MESA_SHADER_CACHE_DISABLE")
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .output()
            .ok()?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        output.status.success().then(|| (ms, String::from_utf8_lossy(&output.stderr).into_owned()))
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
    // "… setup N ms, wall …", "first frame: pipelines created in N ms … GPU N ms".
    Some(Startup {
        cold_ms: cold.0,
        driver_cache_ms: driver_only.0,
        warm_ms: warm.0,
        pipeline_cache_bytes,
        cold_pipelines_ms: number_after(&cold.1, "pipelines created in "),
        cold_gpu_ms: number_after(&cold.1, "of recording, GPU "),
        warm_setup_ms: number_after(&warm.1, "; setup "),
        warm_pipelines_ms: number_after(&warm.1, "pipelines created in "),
        warm_gpu_ms: number_after(&warm.1, "of recording, GPU "),
    })
}
