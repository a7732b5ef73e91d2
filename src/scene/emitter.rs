//! Particle emitters and the simulation they run under: what a scene file's `emitters` and
//! `simulation` say, checked, and the deterministic emission schedule both the GPU
//! simulation (`render::particles`) and the f64 reference (`reference::particles`) follow.

use super::graph::NodeId;
use crate::shader_interface::{MAX_EMITTERS, MAX_PARTICLES};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// How a step advances position and velocity under gravity, drag and the air's velocity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// x += v dt, then v += a(x, v) dt (both from the step's start): first order, unstable
    /// for drag k once k dt > 2.
    ExplicitEuler,
    /// v += a dt, then x += v dt with the new velocity (symplectic Euler): first order.
    SemiImplicitEuler,
    /// The closed-form solution of dv/dt = g + k (w − v) with the air velocity w held for
    /// the step: exact for gravity and drag, stable for every k dt.
    Exact,
    /// Classic fourth-order Runge–Kutta on (x, v), the air velocity evaluated at each stage.
    Rk4,
}

impl Integrator {
    pub const ALL: [Integrator; 4] =
        [Integrator::ExplicitEuler, Integrator::SemiImplicitEuler, Integrator::Exact, Integrator::Rk4];

    pub fn name(self) -> &'static str {
        match self {
            Integrator::ExplicitEuler => "explicit-euler",
            Integrator::SemiImplicitEuler => "semi-implicit-euler",
            Integrator::Exact => "exact",
            Integrator::Rk4 => "rk4",
        }
    }

    /// The compute shader's `INTEGRATOR` constant.
    pub fn index(self) -> u32 {
        use crate::shader_interface as si;
        match self {
            Integrator::ExplicitEuler => si::INTEGRATOR_EXPLICIT_EULER,
            Integrator::SemiImplicitEuler => si::INTEGRATOR_SEMI_IMPLICIT_EULER,
            Integrator::Exact => si::INTEGRATOR_EXACT,
            Integrator::Rk4 => si::INTEGRATOR_RK4,
        }
    }
}

/// How collisions are found within a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum CollisionTest {
    /// The step's segment against every shape grown by the particle radius: the first
    /// contact along it, so no speed passes through a surface.
    Swept,
    /// Overlap at the step's end only (the common cheap test): fast particles tunnel
    /// through thin shapes. Kept to measure that.
    Discrete,
}

/// The simulation every emitter of a scene runs under.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Simulation {
    pub gravity: [f64; 3],
    /// Seconds per step, fixed: results do not depend on the frame rate.
    pub time_step: f64,
    pub integrator: Integrator,
    pub collisions: CollisionTest,
    /// Seeds every emitter's random numbers (with the emitter's index).
    pub seed: u32,
    /// The simulation's frame: particle positions are stored relative to it in f32 (set at
    /// load to the first emitter's node, so an emitter far from the world origin keeps its
    /// precision). Not a file field.
    #[serde(skip)]
    pub origin: DVec3,
}

impl Default for Simulation {
    fn default() -> Self {
        Self {
            gravity: [0.0, -9.81, 0.0],
            time_step: 1.0 / 120.0,
            integrator: Integrator::Exact,
            collisions: CollisionTest::Swept,
            seed: 1,
            origin: DVec3::ZERO,
        }
    }
}

impl Simulation {
    pub fn validate(&self) -> Result<(), String> {
        if !(self.time_step > 0.0 && self.time_step <= 0.1) {
            return Err(format!("simulation time_step {} must be in (0, 0.1] seconds", self.time_step));
        }
        if !self.gravity.iter().all(|g| g.is_finite() && g.abs() < 1e6) {
            return Err(format!("simulation gravity {:?} must be finite (|g| < 1e6)", self.gravity));
        }
        Ok(())
    }

    /// Steps that cover `seconds` (rounded to the nearest step).
    pub fn steps_for(&self, seconds: f64) -> u64 {
        (seconds.max(0.0) / self.time_step).round() as u64
    }
}

/// Where on its node an emitter creates particles (node-local, before the node's transform).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum EmitterShape {
    /// At the node's origin, thrown along its +y axis within the cone.
    Point,
    /// On a sphere of this radius, thrown along the surface normal within the cone.
    Sphere { radius: f64 },
    /// On a disc of this radius in the node's xz plane, thrown along +y within the cone.
    Disc { radius: f64 },
}

impl EmitterShape {
    /// The compute shader's shape id and radius.
    pub fn gpu(self) -> (u32, f64) {
        match self {
            EmitterShape::Point => (0, 0.0),
            EmitterShape::Sphere { radius } => (1, radius),
            EmitterShape::Disc { radius } => (2, radius),
        }
    }
}

/// A particle emitter attached to a scene node.
#[derive(Clone, Debug, PartialEq)]
pub struct Emitter {
    pub name: String,
    pub node: NodeId,
    pub shape: EmitterShape,
    /// Particles per second.
    pub rate: f64,
    /// Seconds a particle lives.
    pub lifetime: f64,
    /// Initial speed (units per second) and the cone's half-angle around the emission axis.
    pub speed: f64,
    pub cone_deg: f64,
    /// Particle radius (world units).
    pub radius: f64,
    pub material: usize,
    /// Slots: at most this many particles live at once (the oldest is replaced).
    pub max_count: u32,
    /// Linear drag k (1/s): dv/dt = g + k (w − v).
    pub drag: f64,
    /// Peak air speed of the curl-noise wind w (units per second); 0: still air.
    pub turbulence: f64,
    /// Spatial frequency of the wind (per world unit).
    pub turbulence_scale: f64,
    /// Normal velocity kept after a bounce (0..=1).
    pub restitution: f64,
    /// Coulomb friction coefficient of a bounce (tangential speed lost per normal impulse).
    pub friction: f64,
}

impl Emitter {
    /// Emission indices handed out before step `n` (all of them: the stream is endless).
    /// Particle k is born at the start of the step n with emitted(n) <= k < emitted(n + 1).
    pub fn emitted(&self, n: u64, dt: f64) -> u64 {
        (n as f64 * dt * self.rate).floor() as u64
    }

    /// Steps a particle lives: integrated in steps birth .. birth + life_steps.
    pub fn life_steps(&self, dt: f64) -> u64 {
        ((self.lifetime / dt).round() as u64).max(1)
    }

    /// Particles alive after `steps` steps: those born in the last `life_steps` steps, at
    /// most the slots (older ones were replaced).
    pub fn alive(&self, steps: u64, dt: f64) -> u64 {
        let from = steps.saturating_sub(self.life_steps(dt));
        (self.emitted(steps, dt) - self.emitted(from, dt)).min(self.max_count as u64)
    }

    /// Checks every value; `time_step` is the simulation's. The message names the emitter.
    pub fn validate(&self, time_step: f64) -> Result<(), String> {
        let name = crate::files::quote(&self.name);
        if self.max_count == 0 || self.max_count as usize > MAX_PARTICLES {
            return Err(format!("emitter {name}: max_count {} must be in 1..={MAX_PARTICLES}", self.max_count));
        }
        let checks = [
            ("rate", self.rate, 0.0, 1e9),
            ("lifetime", self.lifetime, 0.0, 1e6),
            ("speed", self.speed, -1.0, 1e6),
            ("cone_deg", self.cone_deg, -1.0, 180.0),
            ("radius", self.radius, 0.0, 1e6),
            ("drag", self.drag, -1.0, 1e6),
            ("turbulence", self.turbulence, -1.0, 1e6),
            ("turbulence_scale", self.turbulence_scale, -1.0, 1e6),
            ("restitution", self.restitution, -1.0, 1.0),
            ("friction", self.friction, -1.0, 1e3),
        ];
        for (field, v, above, at_most) in checks {
            // `above` -1 means ">= 0", 0 means "> 0".
            let low_ok = if above < 0.0 { v >= 0.0 } else { v > above };
            if !(v.is_finite() && low_ok && v <= at_most) {
                let low = if above < 0.0 { "0 <=" } else { "0 <" };
                return Err(format!("emitter {name}: {field} {v} must be finite with {low} {field} <= {at_most}"));
            }
        }
        let (_, shape_radius) = self.shape.gpu();
        if !(shape_radius.is_finite() && shape_radius >= 0.0) {
            return Err(format!("emitter {name}: shape radius {shape_radius} must be finite and >= 0"));
        }
        let per_step = self.rate * time_step;
        if per_step > self.max_count as f64 {
            return Err(format!(
                "emitter {name}: rate × time_step = {per_step} particles per step exceeds max_count {}",
                self.max_count
            ));
        }
        Ok(())
    }
}

/// Checks the emitters together: their count and their total slots.
pub fn validate_all(emitters: &[Emitter]) -> Result<(), String> {
    if emitters.len() > MAX_EMITTERS {
        return Err(format!("{} emitters, at most {MAX_EMITTERS} are supported", emitters.len()));
    }
    let total: u64 = emitters.iter().map(|e| e.max_count as u64).sum();
    if total > MAX_PARTICLES as u64 {
        return Err(format!("the emitters' max_count add up to {total}, beyond the limit of {MAX_PARTICLES}"));
    }
    Ok(())
}

/// The scene file's form of an emitter: node and material by name.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmitterFile {
    #[serde(default)]
    pub name: String,
    /// The node it is attached to (its transform places the shape).
    pub node: String,
    pub shape: EmitterShape,
    pub rate: f64,
    pub lifetime: f64,
    #[serde(default = "default_speed")]
    pub speed: f64,
    #[serde(default = "default_cone")]
    pub cone_deg: f64,
    #[serde(default = "default_radius")]
    pub radius: f64,
    #[serde(default)]
    pub material: Option<String>,
    pub max_count: u32,
    #[serde(default)]
    pub drag: f64,
    #[serde(default)]
    pub turbulence: f64,
    #[serde(default = "one")]
    pub turbulence_scale: f64,
    #[serde(default = "default_restitution")]
    pub restitution: f64,
    #[serde(default = "default_friction")]
    pub friction: f64,
}

fn default_speed() -> f64 {
    1.0
}
fn default_cone() -> f64 {
    20.0
}
fn default_radius() -> f64 {
    0.02
}
fn one() -> f64 {
    1.0
}
fn default_restitution() -> f64 {
    0.4
}
fn default_friction() -> f64 {
    0.3
}

#[cfg(test)]
mod tests {
    use super::*;

    fn emitter() -> Emitter {
        Emitter {
            name: "e".into(),
            node: 0,
            shape: EmitterShape::Point,
            rate: 300.0,
            lifetime: 2.0,
            speed: 1.0,
            cone_deg: 10.0,
            radius: 0.02,
            material: 0,
            max_count: 1000,
            drag: 0.5,
            turbulence: 0.0,
            turbulence_scale: 1.0,
            restitution: 0.5,
            friction: 0.3,
        }
    }

    #[test]
    fn the_schedule_does_not_depend_on_how_steps_are_grouped() {
        let e = emitter();
        let dt = 1.0 / 120.0;
        assert_eq!(e.emitted(0, dt), 0);
        assert_eq!(e.emitted(120, dt), 300);
        let births: u64 = (0..120).map(|n| e.emitted(n + 1, dt) - e.emitted(n, dt)).sum();
        assert_eq!(births, 300);
        assert_eq!(e.life_steps(dt), 240);
        assert_eq!(e.alive(120, dt), 300);
        assert_eq!(e.alive(10_000, dt), 600);
    }

    #[test]
    fn counts_and_steps_out_of_range_are_errors() {
        let mut e = emitter();
        e.max_count = 0;
        assert!(e.validate(0.01).unwrap_err().contains("max_count 0"));
        e.max_count = MAX_PARTICLES as u32 + 1;
        assert!(e.validate(0.01).unwrap_err().contains("max_count"));
        e.max_count = 2;
        assert!(e.validate(0.01).unwrap_err().contains("per step"));
        let s = Simulation { time_step: 0.0, ..Simulation::default() };
        assert!(s.validate().unwrap_err().contains("time_step 0"));
        let many = vec![Emitter { max_count: MAX_PARTICLES as u32, ..emitter() }; 2];
        assert!(validate_all(&many).unwrap_err().contains("beyond the limit"));
    }
}
