//! One particle's motion over one step in f64: the wind (curl noise), the four integrators
//! and the collision tests. shaders-glsl/include/particle_motion.glsl is the same code in f32.

use super::noise::perlin_noise_grad;
use crate::scene::collider::{Collider, ColliderKind};
use crate::scene::emitter::{CollisionTest, Integrator};
use glam::DVec3;

/// Offsets of the second and third noise fields of the vector potential (any values far
/// apart in noise space, so the three fields are independent).
pub const POTENTIAL_OFFSETS: [[f64; 3]; 2] = [[31.416, -47.853, 12.679], [-23.41, 19.07, 53.29]];

/// Bounces resolved within one step before the particle stays at its last contact.
pub use crate::shader_interface::MAX_BOUNCES;

/// What moves one particle: its emitter's constants and the simulation's.
#[derive(Clone, Copy, Debug)]
pub struct Motion {
    pub gravity: DVec3,
    pub drag: f64,
    pub turbulence: f64,
    pub turbulence_scale: f64,
    pub radius: f64,
    pub restitution: f64,
    pub friction: f64,
}

/// The air's velocity at `p`: the curl of a vector potential of three improved-Perlin fields
/// (Bridson, Houriham & Nordenstam, "Curl-noise for procedural fluid flow", SIGGRAPH 2007):
/// divergence-free by construction, so the wind neither gathers nor thins the particles.
pub fn wind(m: &Motion, p: DVec3) -> DVec3 {
    if m.turbulence == 0.0 {
        return DVec3::ZERO;
    }
    let q = p * m.turbulence_scale;
    let grad = |o: [f64; 3]| DVec3::from(perlin_noise_grad(q.x + o[0], q.y + o[1], q.z + o[2]).1);
    let (g1, g2, g3) = (grad([0.0; 3]), grad(POTENTIAL_OFFSETS[0]), grad(POTENTIAL_OFFSETS[1]));
    // curl (ψ1, ψ2, ψ3) = (∂y ψ3 − ∂z ψ2, ∂z ψ1 − ∂x ψ3, ∂x ψ2 − ∂y ψ1)
    DVec3::new(g3.y - g2.z, g1.z - g3.x, g2.x - g1.y) * m.turbulence
}

fn acceleration(m: &Motion, x: DVec3, v: DVec3) -> DVec3 {
    m.gravity + (wind(m, x) - v) * m.drag
}

/// φ1 = (1 − e^(−k dt)) / k and φ2 = (dt − φ1) / k, by their series where k dt is small.
pub fn drag_factors(k: f64, dt: f64) -> (f64, f64) {
    let u = k * dt;
    if u < 1e-3 {
        (
            dt * (1.0 - u / 2.0 + u * u / 6.0 - u * u * u / 24.0),
            dt * dt * (0.5 - u / 6.0 + u * u / 24.0 - u * u * u / 120.0),
        )
    } else {
        let phi1 = -(-u).exp_m1() / k;
        (phi1, (dt - phi1) / k)
    }
}

/// Advances (x, v) by `dt` with `integrator`, collisions aside.
pub fn integrate(m: &Motion, integrator: Integrator, x: DVec3, v: DVec3, dt: f64) -> (DVec3, DVec3) {
    match integrator {
        Integrator::ExplicitEuler => (x + v * dt, v + acceleration(m, x, v) * dt),
        Integrator::SemiImplicitEuler => {
            let v1 = v + acceleration(m, x, v) * dt;
            (x + v1 * dt, v1)
        }
        Integrator::Exact => {
            let f = m.gravity + wind(m, x) * m.drag;
            let (phi1, phi2) = drag_factors(m.drag, dt);
            (x + v * phi1 + f * phi2, v * (1.0 - m.drag * phi1) + f * phi1)
        }
        Integrator::Rk4 => {
            let a1 = acceleration(m, x, v);
            let (x2, v2) = (x + v * (dt / 2.0), v + a1 * (dt / 2.0));
            let a2 = acceleration(m, x2, v2);
            let (x3, v3) = (x + v2 * (dt / 2.0), v + a2 * (dt / 2.0));
            let a3 = acceleration(m, x3, v3);
            let (x4, v4) = (x + v3 * dt, v + a3 * dt);
            let a4 = acceleration(m, x4, v4);
            (x + (v + v2 * 2.0 + v3 * 2.0 + v4) * (dt / 6.0), v + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (dt / 6.0))
        }
    }
}

/// The first contact of the segment p0 → p0 + d with `c` grown by `r`: (t in [0, 1], unit
/// normal towards the particle). A particle already touching and moving in hits at t = 0.
pub fn segment_hit(c: &Collider, r: f64, p0: DVec3, d: DVec3) -> Option<(f64, DVec3)> {
    match c.kind {
        ColliderKind::Sphere => {
            let reach = c.half[0] + r;
            let m = p0 - c.center;
            let b = m.dot(d);
            let cc = m.dot(m) - reach * reach;
            if cc <= 0.0 {
                return (b < 0.0).then(|| (0.0, m.normalize_or(c.axes[1])));
            }
            let a = d.dot(d);
            let disc = b * b - a * cc;
            if b >= 0.0 || disc < 0.0 {
                return None;
            }
            let t = (-b - disc.sqrt()) / a;
            (t <= 1.0).then(|| (t, (m + d * t).normalize_or(c.axes[1])))
        }
        ColliderKind::Plane => {
            let n = c.axes[1];
            let s0 = (p0 - c.center).dot(n);
            let side = if s0 >= 0.0 { 1.0 } else { -1.0 };
            let (a0, a1) = (side * s0, side * (s0 + d.dot(n)));
            if a1 >= r || a1 >= a0 {
                return None;
            }
            let t = if a0 > r { (a0 - r) / (a0 - a1) } else { 0.0 };
            let q = p0 + d * t - c.center;
            let inside = q.dot(c.axes[0]).abs() <= c.half[0] && q.dot(c.axes[2]).abs() <= c.half[2];
            inside.then_some((t, n * side))
        }
        ColliderKind::Box => {
            let o = [0, 1, 2].map(|i| (p0 - c.center).dot(c.axes[i]));
            let dl = [0, 1, 2].map(|i| d.dot(c.axes[i]));
            let h = [0, 1, 2].map(|i| c.half[i] + r);
            if (0..3).all(|i| o[i].abs() <= h[i]) {
                // Touching or inside: out through the nearest face, if moving into it.
                let i = (0..3).min_by(|&a, &b| (h[a] - o[a].abs()).total_cmp(&(h[b] - o[b].abs())))?;
                let n = c.axes[i] * if o[i] >= 0.0 { 1.0 } else { -1.0 };
                return (d.dot(n) < 0.0).then_some((0.0, n));
            }
            let (mut enter, mut exit, mut normal) = (f64::NEG_INFINITY, f64::INFINITY, DVec3::ZERO);
            for i in 0..3 {
                if dl[i].abs() < 1e-300 {
                    if o[i].abs() > h[i] {
                        return None;
                    }
                    continue;
                }
                let (t1, t2) = ((-h[i] - o[i]) / dl[i], (h[i] - o[i]) / dl[i]);
                let (near, far) = if t1 < t2 { (t1, t2) } else { (t2, t1) };
                if near > enter {
                    enter = near;
                    normal = c.axes[i] * -dl[i].signum();
                }
                exit = exit.min(far);
            }
            (enter <= exit && (0.0..=1.0).contains(&enter)).then_some((enter, normal))
        }
    }
}

/// Whether a particle at `p` overlaps `c` grown by `r`: the surface point it is pushed out
/// to and the normal there (the discrete test).
fn overlap(c: &Collider, r: f64, p: DVec3) -> Option<(DVec3, DVec3)> {
    let m = p - c.center;
    match c.kind {
        ColliderKind::Sphere => {
            let (reach, dist) = (c.half[0] + r, m.length());
            let n = m.normalize_or(c.axes[1]);
            (dist < reach).then(|| (c.center + n * reach, n))
        }
        ColliderKind::Plane => {
            let s = m.dot(c.axes[1]);
            let inside = m.dot(c.axes[0]).abs() <= c.half[0] && m.dot(c.axes[2]).abs() <= c.half[2];
            let n = c.axes[1] * if s >= 0.0 { 1.0 } else { -1.0 };
            (s.abs() < r && inside).then(|| (p + n * (r - s.abs()), n))
        }
        ColliderKind::Box => {
            let o = [0, 1, 2].map(|i| m.dot(c.axes[i]));
            let depth = [0, 1, 2].map(|i| c.half[i] + r - o[i].abs());
            if depth.iter().any(|&d| d <= 0.0) {
                return None;
            }
            let i = (0..3).min_by(|&a, &b| depth[a].total_cmp(&depth[b]))?;
            let n = c.axes[i] * if o[i] >= 0.0 { 1.0 } else { -1.0 };
            Some((p + n * depth[i], n))
        }
    }
}

/// The velocity after a bounce off a surface with normal `n`: the normal part reversed and
/// scaled by the restitution, the tangential part slowed by Coulomb friction (at most to 0).
pub fn bounce(m: &Motion, v: DVec3, n: DVec3) -> DVec3 {
    let vn = v.dot(n);
    if vn >= 0.0 {
        return v;
    }
    let impulse = -(1.0 + m.restitution) * vn;
    let tangent = v - n * vn;
    let speed = tangent.length();
    let kept = if speed > 0.0 { (1.0 - m.friction * impulse / speed).max(0.0) } else { 0.0 };
    tangent * kept - n * (vn * m.restitution)
}

/// Moves a particle from `x0` to the integrator's `x1` (velocity `v1`), resolving contacts.
pub fn collide(
    m: &Motion,
    test: CollisionTest,
    colliders: &[Collider],
    x0: DVec3,
    x1: DVec3,
    v1: DVec3,
    dt: f64,
) -> (DVec3, DVec3) {
    let eps = 1e-3 * m.radius;
    match test {
        CollisionTest::Discrete => {
            let (mut x, mut v) = (x1, v1);
            for c in colliders {
                if let Some((surface, n)) = overlap(c, m.radius, x) {
                    x = surface + n * eps;
                    v = bounce(m, v, n);
                }
            }
            (x, v)
        }
        CollisionTest::Swept => {
            let (mut p0, mut p1, mut v, mut time_left) = (x0, x1, v1, dt);
            for _ in 0..MAX_BOUNCES {
                let d = p1 - p0;
                let first =
                    colliders.iter().filter_map(|c| segment_hit(c, m.radius, p0, d)).min_by(|a, b| a.0.total_cmp(&b.0));
                let Some((t, n)) = first else { return (p1, v) };
                v = bounce(m, v, n);
                time_left *= 1.0 - t;
                p0 = p0 + d * t + n * eps;
                p1 = p0 + v * time_left;
            }
            // Out of bounces within this step: stay at the last contact.
            (p0, v)
        }
    }
}
