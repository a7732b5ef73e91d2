//! The bench's peer-scene rows: the glTF scenes Sascha Willems' examples draw, from their own
//! cameras at the bench's size — `treasure_smooth` as `inputattachments` shows it,
//! `samplebuilding` as `subpasses` does — each with the peer's work (Blinn-Phong, no wood,
//! no particles, anti-aliasing and lines off) and with illum's defaults: headless GPU time,
//! and the frame and GPU time in a real window where a display exists. Given the peers' own
//! frame times (`--peer-times`, the output of a peer timing script: `name median_ms mean_ms`
//! per line, measured in the same run), each windowed frame gets its ratio to the peer's.
//! Writes peer-scenes.json.

use crate::common::settings::{Antialiasing, Model, RenderSettings};
use crate::render::headless::Headless;
use crate::scene::camera::Camera;
use crate::stats::Summary;
use anyhow::Result;
use glam::{DMat3, DVec3};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A peer's scene and camera (`base/camera.hpp`'s first-person camera: position, and rotation
/// in degrees about x, then y, then z).
pub struct PeerScene {
    pub file: &'static str,
    pub example: &'static str,
    pub position: [f64; 3],
    pub rotation_deg: [f64; 3],
}

/// The scenes, with the cameras their examples set (`examples/<example>/<example>.cpp`).
pub const SCENES: [PeerScene; 2] = [
    PeerScene {
        file: "treasure_smooth.gltf",
        example: "inputattachments",
        position: [1.65, 1.75, -6.15],
        rotation_deg: [-12.75, 380.0, 0.0],
    },
    PeerScene {
        file: "samplebuilding.gltf",
        example: "subpasses",
        position: [-3.2, 1.0, 5.9],
        rotation_deg: [0.5, 210.05, 0.0],
    },
];

/// The peer's camera in the glTF's own world. The peer loads the file with y negated (its
/// FlipY flag) and views it with V = R · T(position), R = Rx · Ry · Rz, through a projection
/// that keeps view-space +y pointing down the screen: the eye sits at −position, and the view
/// direction and screen up are R⁻¹'s −z and −y, each with y negated back into glTF's world.
pub fn camera(scene: &PeerScene) -> Camera {
    let [rx, ry, rz] = scene.rotation_deg.map(f64::to_radians);
    let r = DMat3::from_rotation_x(rx) * DMat3::from_rotation_y(ry) * DMat3::from_rotation_z(rz);
    let to_world = |v: DVec3| v * DVec3::new(1.0, -1.0, 1.0);
    let eye = to_world(-DVec3::from(scene.position));
    let forward = to_world(r.transpose() * DVec3::NEG_Z);
    let up = to_world(r.transpose() * DVec3::NEG_Y);
    Camera { eye, target: eye + forward, up, fov_y_deg: 60.0, near: 0.1, far: 256.0 }
}

/// What a row draws: the peer's work, or illum's defaults.
fn work(peer: bool) -> RenderSettings {
    match peer {
        true => RenderSettings {
            model: Model::BlinnPhong,
            wood: false,
            contours: Some(false),
            aa: Antialiasing::Off,
            particle_time: None,
            ..RenderSettings::default()
        },
        false => RenderSettings { particle_time: None, ..RenderSettings::default() },
    }
}

/// The viewer's flags for the same work.
fn flags(peer: bool) -> &'static [&'static str] {
    match peer {
        true => &["--model", "blinn-phong", "--texture", "off", "--contours", "off", "--aa", "off"],
        false => &[],
    }
}

#[derive(Serialize)]
struct Row {
    scene: &'static str,
    example: &'static str,
    work: &'static str,
    headless_gpu_median_ms: f64,
    window_frame_median_ms: Option<f64>,
    window_gpu_median_ms: Option<f64>,
    peer_frame_median_ms: Option<f64>,
}

/// A scene file beside a copy of the glTF in `dir`, with the peer's camera (the glTF files are
/// single files: their buffers are data URIs).
fn scene_file(dir: &Path, scene: &PeerScene) -> Result<PathBuf> {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models/gltf").join(scene.file);
    std::fs::copy(&source, dir.join(scene.file)).map_err(|e| anyhow::anyhow!("{}: {e}", source.display()))?;
    let c = camera(scene);
    let json = serde_json::json!({
        "version": 1,
        "camera": {"eye": c.eye.to_array(), "target": c.target.to_array(), "up": c.up.to_array(),
                   "fov_y_deg": c.fov_y_deg, "near": c.near, "far": c.far},
        "nodes": [{"name": scene.example, "shape": {"gltf": {"path": scene.file}}}]
    });
    let path = dir.join(format!("{}.json", scene.example));
    crate::files::write_file(&path, json.to_string().as_bytes()).map_err(anyhow::Error::msg)?;
    Ok(path)
}

/// The peers' median frame times from `path` (`name median_ms mean_ms` lines).
fn peer_times(path: Option<&Path>) -> Result<Vec<(String, f64)>> {
    let Some(path) = path else { return Ok(Vec::new()) };
    let text = std::fs::read_to_string(path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(text
        .lines()
        .filter_map(|l| {
            let mut words = l.split_whitespace();
            Some((words.next()?.to_string(), words.next()?.parse().ok()?))
        })
        .collect())
}

/// Measures every scene twice (`quick`: the first, few frames, no window) with `timing` (the
/// bench's size); writes peer-scenes.json into `out` and returns the report's lines.
pub fn measure(
    (timing, extent): (&mut Headless, ash::vk::Extent2D),
    out: &Path,
    frames: usize,
    quick: bool,
    peers: Option<&Path>,
) -> Result<String> {
    let dir = std::env::temp_dir().join(format!("illum-bench-peer-scenes-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let peers = peer_times(peers)?;
    let (width, height) = (extent.width, extent.height);
    let scenes = if quick { &SCENES[..1] } else { &SCENES[..] };
    let mut rows = Vec::new();
    for scene in scenes {
        let path = scene_file(&dir, scene)?;
        let mut loaded = crate::scene::file::load(&path)?;
        for peer in [true, false] {
            let (_, reports) = timing.capture(&mut loaded, &work(peer), frames as u32 + 3)?;
            let gpu: Vec<f64> =
                reports[3.min(reports.len() - 1)..].iter().filter_map(|r| r.gpu.map(|g| g.total_ms)).collect();
            let windowed = match quick {
                true => Err("quick run".to_string()),
                false => super::windowed::measure(width, height, frames as u32, Some(&path), flags(peer)),
            };
            let (frame, window_gpu) = windowed.map_or((None, None), |(f, g)| (Some(f), g));
            rows.push(Row {
                scene: scene.file,
                example: scene.example,
                work: if peer { "the peer's" } else { "illum's defaults" },
                headless_gpu_median_ms: Summary::of(&gpu).median,
                window_frame_median_ms: frame,
                window_gpu_median_ms: window_gpu,
                peer_frame_median_ms: peers.iter().find(|(n, _)| n == scene.example).map(|p| p.1),
            });
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    let n = timing.validation_messages();
    anyhow::ensure!(n == 0, "{n} validation messages in the peer-scene rows");
    let json = serde_json::to_string_pretty(&rows)?;
    crate::files::write_file(&out.join("peer-scenes.json"), json.as_bytes()).map_err(anyhow::Error::msg)?;
    Ok(report(&rows, (width, height)))
}

fn report(rows: &[Row], (width, height): (u32, u32)) -> String {
    let mut text = format!("peer scenes at {width}x{height}, from the peers' cameras (peer-scenes.json):\n");
    let ms = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2} ms"));
    for r in rows {
        let ratio = match (r.window_frame_median_ms, r.peer_frame_median_ms) {
            (Some(a), Some(b)) if b > 0.0 => format!(", {:.2}x the peer's {b:.2} ms", a / b),
            _ => String::new(),
        };
        let _ = writeln!(
            text,
            "  {:<22} {:<18} {:<17} headless GPU {:.2} ms | window frame {}, GPU {}{ratio}",
            r.scene,
            r.example,
            r.work,
            r.headless_gpu_median_ms,
            ms(r.window_frame_median_ms),
            ms(r.window_gpu_median_ms)
        );
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inputattachments_camera_looks_into_the_treasure_from_its_side() {
        let c = camera(&SCENES[0]);
        assert!((c.eye - DVec3::new(-1.65, 1.75, 6.15)).length() < 1e-12);
        let forward = (c.target - c.eye).normalize();
        // Pitched down by 12.75° (the negated x rotation, flipped back), turned 20° about y.
        assert!((forward.y - (-12.75f64).to_radians().sin()).abs() < 1e-9, "{forward:?}");
        assert!(forward.z < -0.9 && c.up.y > 0.9, "{forward:?} {:?}", c.up);
        assert!(c.up.dot(forward).abs() < 1e-12);
    }
}
