//! Scene → what one frame's particle work reads (CPU only): the simulation block of
//! particles.comp (emitters, colliders; std430) and the draw block of the impostor shaders
//! (std140), byte for byte as shaders-glsl/include/particle_motion.glsl and particle_draw.glsl
//! declare them, plus the step the frame simulates to.

use super::uniforms::{Mat4, Vec4};
use crate::common::random::emitter_seed;
use crate::common::settings::RenderSettings;
use crate::scene::collider::colliders;
use crate::scene::emitter::{CollisionTest, Emitter, Integrator};
use crate::scene::graph::Scene;
use crate::shader_interface::{MAX_COLLIDERS, MAX_EMITTERS, MAX_MATERIALS};
use bytemuck::{Pod, Zeroable};
use glam::{DMat4, DVec3};

/// One particle slot (std430: a vec3 then a uint share 16 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ParticleSlot {
    pub position: [f32; 3],
    pub key: u32,
    pub velocity: [f32; 3],
    pub birth: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct EmitterSimGpu {
    pub spawn: Mat4,
    /// kind, shape radius, cos(cone half-angle), speed.
    pub shape: Vec4,
    /// drag, turbulence, turbulence scale, particle radius.
    pub motion: Vec4,
    /// restitution, friction.
    pub contact: Vec4,
    /// first slot, slots, seed, life steps.
    pub info: [u32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct ColliderGpu {
    pub center_kind: Vec4,
    pub axes: [Vec4; 3],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct SimBlock {
    /// Gravity, time step.
    pub gravity_dt: Vec4,
    /// x: colliders.
    pub counts: [u32; 4],
    pub emitters: [EmitterSimGpu; MAX_EMITTERS],
    pub colliders: [ColliderGpu; MAX_COLLIDERS],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct EmitterDrawGpu {
    /// The simulation origin relative to the eye, particle radius.
    pub offset_radius: Vec4,
    /// x: material index, y: first slot, z: slots, w: wooden (1) or not.
    pub info: [u32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct DrawBlock {
    /// x: focal length in G-buffer pixels; y: the smallest drawn radius in pixels.
    pub pixel: Vec4,
    /// x: slots of every emitter, y: emitters, z, w: the G-buffer's width and height (set by
    /// the renderer, which knows its targets).
    pub counts: [u32; 4],
    pub draws: [EmitterDrawGpu; MAX_EMITTERS],
}

/// A particle is drawn at least this many pixels in radius: any disc of radius ≥ √2/2 covers
/// a pixel centre wherever it lies, so a sub-pixel particle never vanishes between frames.
pub const MIN_RADIUS_PX: f64 = std::f64::consts::FRAC_1_SQRT_2 + 0.01;

/// One emitter as the renderer schedules it.
#[derive(Clone, Debug, PartialEq)]
pub struct EmitterRun {
    pub emitter: Emitter,
    pub base: u32,
    pub wood: bool,
}

/// One frame's particle work.
pub struct ParticleFrame {
    pub sim: Box<SimBlock>,
    pub draw: DrawBlock,
    pub emitters: Vec<EmitterRun>,
    pub time_step: f64,
    pub integrator: Integrator,
    pub collisions: CollisionTest,
    /// The simulation state after this frame: this many steps since the start (the renderer
    /// runs the ones it has not run yet, or starts over when this is fewer).
    pub target_step: u64,
    /// A new value starts every emitter over (the viewer's restart key).
    pub epoch: u64,
    /// Draw the particles (the simulation runs either way).
    pub visible: bool,
    /// Splat the small particles (`RenderSettings::particle_splat`).
    pub splat: bool,
    /// The simulation's seed and origin (part of what makes a scene's state its own).
    pub seed: u32,
    pub origin: DVec3,
}

impl ParticleFrame {
    pub fn slots(&self) -> u32 {
        self.emitters.iter().map(|e| e.emitter.max_count).sum()
    }

    /// What must stay the same for the GPU state to carry over to this frame.
    pub fn signature(&self) -> String {
        let e: Vec<_> = self.emitters.iter().map(|r| (&r.emitter, r.base)).collect();
        let (dt, seed, origin) = (self.time_step, self.seed, self.origin);
        format!("{e:?} {dt} {:?} {:?} {} {seed} {origin}", self.integrator, self.collisions, self.epoch)
    }
}

fn v4(v: DVec3, w: f64) -> Vec4 {
    [v.x as f32, v.y as f32, v.z as f32, w as f32]
}

/// The frame's particle work, or `None` when the scene has no emitters or the settings turn
/// particles off. `eye` is the camera-relative origin; `focal_px` the focal length in
/// G-buffer pixels. `update_world` must have run.
pub fn build(scene: &Scene, settings: &RenderSettings, eye: DVec3, focal_px: f64) -> Option<ParticleFrame> {
    let time = settings.particle_time?;
    if scene.emitters.is_empty() || scene.emitters.iter().any(|e| e.node >= scene.nodes.len()) {
        return None;
    }
    let sim = &scene.simulation;
    let dt = sim.time_step;
    let mut block = SimBlock::zeroed();
    block.gravity_dt = v4(DVec3::from(sim.gravity), dt);
    let all = colliders(scene);
    block.counts[0] = all.len() as u32;
    for (slot, c) in block.colliders.iter_mut().zip(&all) {
        slot.center_kind = v4(c.center - sim.origin, c.kind as u32 as f64);
        for i in 0..3 {
            slot.axes[i] = v4(c.axes[i], c.half[i]);
        }
    }
    let to_sim = DMat4::from_translation(-sim.origin);
    let mut draw = DrawBlock { pixel: [focal_px as f32, MIN_RADIUS_PX as f32, 0.0, 0.0], ..DrawBlock::default() };
    let offset = sim.origin - eye;
    let mut runs = Vec::new();
    let mut base = 0u32;
    for (i, e) in scene.emitters.iter().enumerate().take(MAX_EMITTERS) {
        let (kind, radius) = e.shape.gpu();
        block.emitters[i] = EmitterSimGpu {
            spawn: (to_sim * scene.nodes[e.node].world()).as_mat4().to_cols_array_2d(),
            shape: [kind as f32, radius as f32, e.cone_deg.to_radians().cos() as f32, e.speed as f32],
            motion: [e.drag as f32, e.turbulence as f32, e.turbulence_scale as f32, e.radius as f32],
            contact: [e.restitution as f32, e.friction as f32, 0.0, 0.0],
            info: [base, e.max_count, emitter_seed(sim.seed, i), e.life_steps(dt) as u32],
        };
        let material = e.material.min(MAX_MATERIALS - 1);
        let wood = settings.wood && scene.materials.get(e.material).is_some_and(|m| m.wood);
        let info = [material as u32, base, e.max_count, wood as u32];
        draw.draws[i] = EmitterDrawGpu { offset_radius: v4(offset, e.radius), info };
        runs.push(EmitterRun { emitter: e.clone(), base, wood });
        base += e.max_count;
    }
    draw.counts = [base, runs.len() as u32, 0, 0];
    Some(ParticleFrame {
        sim: Box::new(block),
        draw,
        emitters: runs,
        time_step: dt,
        integrator: sim.integrator,
        collisions: sim.collisions,
        target_step: sim.steps_for(time),
        epoch: settings.particle_epoch,
        visible: settings.particles_visible,
        splat: settings.particle_splat,
        seed: sim.seed,
        origin: sim.origin,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    /// std430 (GLSL 4.6, 7.6.2.2): vec3 + uint pack into 16 bytes; structs of vec4/mat4 have
    /// no padding; arrays of them a stride of their size.
    #[test]
    fn blocks_match_the_shaders_layouts() {
        assert_eq!(
            [offset_of!(ParticleSlot, key), offset_of!(ParticleSlot, velocity), size_of::<ParticleSlot>()],
            [12, 16, 32]
        );
        assert_eq!(size_of::<EmitterSimGpu>(), 128);
        assert_eq!(size_of::<ColliderGpu>(), 64);
        assert_eq!([offset_of!(SimBlock, emitters), offset_of!(SimBlock, colliders)], [32, 32 + 128 * MAX_EMITTERS]);
        assert_eq!(
            [offset_of!(DrawBlock, counts), offset_of!(DrawBlock, draws), size_of::<EmitterDrawGpu>()],
            [16, 32, 32]
        );
    }
}
