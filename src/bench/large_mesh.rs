//! The bench's large-mesh row: a 2-million-triangle OBJ (a torus of 1000 × 1000 quads, no
//! normals, 76 MB — the size of ordinary scans) written to a temporary folder, loaded as a
//! user's file is, and drawn: where the time goes (read, parse, crease normals, GPU upload
//! with the first frame).

use crate::common::settings::RenderSettings;
use crate::render::headless::Headless;
use crate::scene::obj;
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::io::Write as _;

/// Writes a torus of `n` × `n` quads (2 n² triangles) as OBJ text, no normals.
pub fn write_torus(path: &std::path::Path, n: usize) -> Result<()> {
    let file = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut out = std::io::BufWriter::new(file);
    let (big, small) = (1.0f64, 0.35f64);
    for i in 0..n {
        let u = std::f64::consts::TAU * i as f64 / n as f64;
        for j in 0..n {
            let v = std::f64::consts::TAU * j as f64 / n as f64;
            let r = big + small * v.cos();
            writeln!(out, "v {:.6} {:.6} {:.6}", r * u.cos(), small * v.sin(), r * u.sin())?;
        }
    }
    for i in 0..n {
        for j in 0..n {
            let at = |a: usize, b: usize| (a % n) * n + (b % n) + 1;
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            writeln!(out, "f {a} {d} {c}\nf {a} {c} {b}")?;
        }
    }
    out.flush()?;
    Ok(())
}

/// Loads and draws the torus; the report's lines.
pub fn measure(h: &mut Headless, quick: bool) -> Result<String> {
    let n = if quick { 100 } else { 1000 };
    let dir = std::env::temp_dir().join(format!("illum-bench-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let path = dir.join("torus.obj");
    write_torus(&path, n)?;
    let bytes = std::fs::metadata(&path)?.len();
    let started = std::time::Instant::now();
    let (mesh, times) = obj::load_timed(&path, &dir, None).map_err(|e| anyhow::anyhow!("{e}"))?;
    let load = started.elapsed().as_secs_f64();
    let triangles = mesh.triangle_count();
    let data = mesh.vertices.len() * 24 + mesh.indices.len() * 4;
    // The timed mesh on the default stage (as `illum view torus.obj` shows it), not a second load.
    let mut scene = crate::scene::staging::stage(mesh, &path).map_err(|e| anyhow::anyhow!("{e}"))?;
    let (_, reports) =
        h.capture(&mut scene, &RenderSettings { particle_time: None, ..RenderSettings::default() }, 3)?;
    let _ = std::fs::remove_dir_all(&dir);
    let first = reports.first().map_or(0.0, |r| r.cpu_record_ms);
    let later = reports.last().and_then(|r| r.gpu).map_or(0.0, |g| g.total_ms);
    let mut text = String::new();
    let _ = writeln!(
        text,
        "large mesh: {triangles} triangles ({:.1} MB OBJ, {:.1} MB of vertices and indices): load {load:.2} s \
         (read {:.2}, parse {:.2}, normals {:.2}); upload with the first frame {first:.0} ms; GPU frame {later:.1} ms",
        bytes as f64 / 1e6,
        data as f64 / 1e6,
        times.read,
        times.parse,
        times.normals
    );
    Ok(text)
}
