//! The particle simulation in f64, step for step the rules of shaders-glsl/particles.comp:
//! the emission schedule (`scene::emitter`), counter-based random numbers, spawning on the
//! emitter's shape, one of the integrators and the collision test (`particle_motion`).
//! Positions are relative to the simulation's origin, as on the GPU.

use super::particle_motion::{collide, integrate, Motion};
pub use crate::common::random::{emitter_seed, particle_key, pcg, uniform};
use crate::scene::collider::{colliders, Collider};
use crate::scene::emitter::{CollisionTest, Emitter, EmitterShape, Integrator, Simulation};
use crate::scene::graph::Scene;
use glam::{DMat4, DVec3};

/// An empty slot's emission index.
pub const NONE: u32 = u32::MAX;

/// One slot's state (relative to the simulation origin).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Particle {
    pub position: DVec3,
    pub velocity: DVec3,
    /// Emission index, or [`NONE`].
    pub key: u32,
    pub birth: u32,
}

impl Particle {
    pub const EMPTY: Particle = Particle { position: DVec3::ZERO, velocity: DVec3::ZERO, key: NONE, birth: 0 };
}

/// A new particle's position and velocity: a point of the emitter's shape (in `spawn`, the
/// node's transform relative to the simulation origin) and a direction in the cone around
/// the shape's axis there, moved off the surface by the particle's radius.
pub fn spawn(e: &Emitter, spawn: &DMat4, key: u32) -> (DVec3, DVec3) {
    let u = |j| uniform(key, j);
    let tau = std::f64::consts::TAU;
    let (point, axis) = match e.shape {
        EmitterShape::Point => (DVec3::ZERO, DVec3::Y),
        EmitterShape::Sphere { radius } => {
            let (z, phi) = (1.0 - 2.0 * u(0), tau * u(1));
            let s = (1.0 - z * z).max(0.0).sqrt();
            let n = DVec3::new(s * phi.cos(), z, s * phi.sin());
            (n * radius, n)
        }
        EmitterShape::Disc { radius } => {
            let (rho, phi) = (radius * u(0).sqrt(), tau * u(1));
            (DVec3::new(rho * phi.cos(), 0.0, rho * phi.sin()), DVec3::Y)
        }
    };
    let origin = spawn.transform_point3(point);
    let axis = spawn.transform_vector3(axis).normalize_or(DVec3::Y);
    let cos_t = 1.0 - u(2) * (1.0 - e.cone_deg.to_radians().cos());
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = tau * u(3);
    let helper = if axis.y.abs() < 0.999 { DVec3::Y } else { DVec3::X };
    let t = helper.cross(axis).normalize();
    let b = axis.cross(t);
    let dir = axis * cos_t + (t * phi.cos() + b * phi.sin()) * sin_t;
    (origin + axis * e.radius, dir * e.speed)
}

/// The CPU simulation of a scene's emitters.
pub struct ParticleSim {
    pub sim: Simulation,
    pub emitters: Vec<Emitter>,
    /// Each emitter's first slot in `particles`.
    pub bases: Vec<usize>,
    /// Each emitter's node transform relative to the simulation origin.
    pub spawns: Vec<DMat4>,
    /// Relative to the simulation origin.
    pub colliders: Vec<Collider>,
    pub particles: Vec<Particle>,
    /// Steps done.
    pub steps: u64,
    /// Each step integrated in this many sub-steps of dt / substeps (1: as the GPU; more: a
    /// finer truth with the same births).
    pub substeps: u32,
}

impl ParticleSim {
    /// The scene's simulation as the GPU runs it (`update_world` must have run).
    pub fn new(scene: &Scene) -> Self {
        let sim = scene.simulation.clone();
        let to_sim = DMat4::from_translation(-sim.origin);
        let mut bases = Vec::new();
        let mut total = 0;
        for e in &scene.emitters {
            bases.push(total);
            total += e.max_count as usize;
        }
        let spawns = scene.emitters.iter().map(|e| to_sim * scene.nodes[e.node].world()).collect();
        let colliders = colliders(scene)
            .into_iter()
            .map(|mut c| {
                c.center -= sim.origin;
                c
            })
            .collect();
        Self {
            sim,
            emitters: scene.emitters.clone(),
            bases,
            spawns,
            colliders,
            particles: vec![Particle::EMPTY; total],
            steps: 0,
            substeps: 1,
        }
    }

    /// The same simulation with another integrator (and sub-steps).
    pub fn with_integrator(mut self, integrator: Integrator, substeps: u32) -> Self {
        self.sim.integrator = integrator;
        self.substeps = substeps.max(1);
        self
    }

    pub fn with_collisions(mut self, test: CollisionTest) -> Self {
        self.sim.collisions = test;
        self
    }

    pub fn motion(e: &Emitter, sim: &Simulation) -> Motion {
        Motion {
            gravity: DVec3::from(sim.gravity),
            drag: e.drag,
            turbulence: e.turbulence,
            turbulence_scale: e.turbulence_scale,
            radius: e.radius,
            restitution: e.restitution,
            friction: e.friction,
        }
    }

    /// Runs step `self.steps`: births, deaths, motion and contacts of every slot.
    pub fn step(&mut self) {
        let (n, dt) = (self.steps, self.sim.time_step);
        for (ei, e) in self.emitters.iter().enumerate() {
            let m = e.max_count as u64;
            let (begin, end) = (e.emitted(n, dt) as u32, e.emitted(n + 1, dt) as u32);
            let seed = emitter_seed(self.sim.seed, ei);
            let motion = Self::motion(e, &self.sim);
            let life = e.life_steps(dt);
            let sub = dt / self.substeps as f64;
            for slot in 0..e.max_count {
                let p = &mut self.particles[self.bases[ei] + slot as usize];
                if let Some(k) = newest_birth(begin, end, slot, e.max_count) {
                    let (x, v) = spawn(e, &self.spawns[ei], particle_key(seed, slot, (k as u64 / m) as u32));
                    *p = Particle { position: x, velocity: v, key: k, birth: n as u32 };
                } else if p.key != NONE && (n as u32).wrapping_sub(p.birth) as u64 >= life {
                    p.key = NONE;
                }
                if p.key == NONE {
                    continue;
                }
                let (mut x, mut v) = (p.position, p.velocity);
                for _ in 0..self.substeps {
                    let (x1, v1) = integrate(&motion, self.sim.integrator, x, v, sub);
                    (x, v) = collide(&motion, self.sim.collisions, &self.colliders, x, x1, v1, sub);
                }
                (p.position, p.velocity) = (x, v);
            }
        }
        self.steps += 1;
    }

    pub fn run(&mut self, steps: u64) {
        for _ in 0..steps {
            self.step();
        }
    }

    /// Live particles in world space: (centre, radius, emitter index, emission index).
    pub fn spheres(&self) -> Vec<(DVec3, f64, usize, u32)> {
        let mut out = Vec::new();
        for (ei, e) in self.emitters.iter().enumerate() {
            let slots = &self.particles[self.bases[ei]..self.bases[ei] + e.max_count as usize];
            for p in slots.iter().filter(|p| p.key != NONE) {
                out.push((p.position + self.sim.origin, e.radius, ei, p.key));
            }
        }
        out
    }
}

/// The newest emission index in [begin, end) that lands in `slot` of `count` slots.
pub fn newest_birth(begin: u32, end: u32, slot: u32, count: u32) -> Option<u32> {
    if end <= begin {
        return None;
    }
    let last = end - 1;
    // The largest k <= last with k ≡ slot (mod count).
    let k = last - (last % count + count - slot) % count;
    (k >= begin && k <= last).then_some(k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hash_matches_the_published_pcg_constants() {
        // pcg(0): state = 2891336453; the output below is the permuted word.
        let state: u32 = 2_891_336_453;
        let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
        assert_eq!(pcg(0), (word >> 22) ^ word);
        assert_ne!(pcg(1), pcg(2));
        let u = uniform(12345, 0);
        assert!((0.0..1.0).contains(&u));
    }

    #[test]
    fn births_land_in_their_slots() {
        assert_eq!(newest_birth(0, 3, 1, 8), Some(1));
        assert_eq!(newest_birth(0, 3, 5, 8), None);
        assert_eq!(newest_birth(8, 10, 1, 8), Some(9));
        assert_eq!(newest_birth(5, 21, 2, 8), Some(18));
        assert_eq!(newest_birth(4, 4, 4, 8), None);
    }
}
