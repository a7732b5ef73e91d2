//! The particles as the reference ray-caster sees them: the f64 simulation run to the frame's
//! time, its live particles as exact spheres, binned by the screen tiles they can cover so a
//! ray tests only the few spheres near it.

use super::particles::ParticleSim;
use crate::common::settings::RenderSettings;
use crate::common::view::ViewSetup;
use crate::scene::graph::Scene;
use glam::{DVec3, DVec4};

/// Bin size in pixels.
const BIN: f64 = 8.0;

pub struct Sphere {
    pub center: DVec3,
    pub radius: f64,
    pub material: usize,
    /// Emission index (which part of the wood it shows).
    pub key: u32,
}

pub struct ParticleSpheres {
    pub spheres: Vec<Sphere>,
    /// Per view: bins of `BIN` pixels, row-major over the whole image, holding sphere indices.
    bins: Vec<Vec<Vec<u32>>>,
    columns: usize,
    rows: usize,
}

/// Which part of the wood a particle shows (particle.frag's `grain_offset`).
pub fn grain_offset(key: u32) -> DVec3 {
    let h = key.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    DVec3::new((h & 1023) as f64, ((h >> 10) & 1023) as f64, ((h >> 20) & 1023) as f64) * 0.37
}

impl ParticleSpheres {
    /// The frame's particles (none when the settings turn them off or hide them).
    pub fn new(scene: &Scene, settings: &RenderSettings, views: &[ViewSetup], width: u32, height: u32) -> Self {
        let (columns, rows) = ((width as f64 / BIN).ceil() as usize, (height as f64 / BIN).ceil() as usize);
        let mut out = Self { spheres: Vec::new(), bins: Vec::new(), columns, rows };
        let Some(time) = settings.particle_time.filter(|_| settings.particles_visible) else { return out };
        if scene.emitters.is_empty() || scene.emitters.iter().any(|e| e.node >= scene.nodes.len()) {
            return out;
        }
        let mut sim = ParticleSim::new(scene);
        sim.run(scene.simulation.steps_for(time));
        out.spheres = sim
            .spheres()
            .into_iter()
            .map(|(center, radius, e, key)| Sphere { center, radius, material: scene.emitters[e].material, key })
            .collect();
        for view in views {
            let mut bins = vec![Vec::new(); columns * rows];
            let r = view.rect;
            for (i, s) in out.spheres.iter().enumerate() {
                let c = view.view_proj * DVec4::from((s.center, 1.0));
                // Pixel rectangle of the sphere's projection, conservatively: the centre's
                // projection ± the radius at the nearest depth, grown by a bin.
                let (x0, x1, y0, y1) = if c.w <= s.radius * 1.01 {
                    (0.0, width as f64, 0.0, height as f64)
                } else {
                    let (nx, ny) = (c.x / c.w, c.y / c.w);
                    let m = &view.view_proj;
                    let row = |i: usize| (m.x_axis[i].powi(2) + m.y_axis[i].powi(2) + m.z_axis[i].powi(2)).sqrt();
                    let scale = row(0).max(row(1));
                    let rad_ndc = scale * s.radius / (c.w - s.radius) * 1.5;
                    let px = |n: f64, off: i32, size: u32| (n * 0.5 + 0.5) * size as f64 + off as f64;
                    let (wx, wy) = (r.extent.width as f64, r.extent.height as f64);
                    let grow = (rad_ndc * wx.max(wy)).max(1.0) + BIN;
                    let (cx, cy) = (px(nx, r.offset.x, r.extent.width), px(ny, r.offset.y, r.extent.height));
                    (cx - grow, cx + grow, cy - grow, cy + grow)
                };
                let bx = |x: f64| ((x / BIN).floor().max(0.0) as usize).min(columns - 1);
                let by = |y: f64| ((y / BIN).floor().max(0.0) as usize).min(rows - 1);
                if x1 < 0.0 || y1 < 0.0 || x0 > width as f64 || y0 > height as f64 {
                    continue;
                }
                for row in by(y0)..=by(y1) {
                    for col in bx(x0)..=bx(x1) {
                        bins[row * columns + col].push(i as u32);
                    }
                }
            }
            out.bins.push(bins);
        }
        out
    }

    /// The nearest sphere the ray (origin, unit dir) through pixel point (x, y) of view
    /// `view` hits: (t, sphere index).
    pub fn hit(&self, view: usize, x: f64, y: f64, origin: DVec3, dir: DVec3) -> Option<(f64, usize)> {
        if self.spheres.is_empty() {
            return None;
        }
        let (col, row) = ((x / BIN) as usize, (y / BIN) as usize);
        let bin = self.bins.get(view)?.get(row.min(self.rows - 1) * self.columns + col.min(self.columns - 1))?;
        let mut best: Option<(f64, usize)> = None;
        for &i in bin {
            let s = &self.spheres[i as usize];
            let m = origin - s.center;
            let b = m.dot(dir);
            let q = m - dir * b;
            let h2 = s.radius * s.radius - q.dot(q);
            if h2 < 0.0 {
                continue;
            }
            let t = -b - h2.sqrt();
            if t > 1e-9 && best.is_none_or(|(bt, _)| t < bt) {
                best = Some((t, i as usize));
            }
        }
        best
    }
}
