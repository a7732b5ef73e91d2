#version 450
// Advances every slot of one emitter by one fixed time step: births from the emission
// schedule (the push constants), deaths by age, motion by the integrator, contacts by the
// collision test. One invocation per slot; slots are independent, so a step is one dispatch.
// Mirrors src/reference/particles.rs (ParticleSim::step).
#include "particle_motion.glsl"

layout(local_size_x = 64) in;

// Pipeline variants: the integrator and the collision test (INTEGRATOR_*, see
// src/shader_interface.rs) — the bench compares them; a scene chooses one.
layout(constant_id = SPEC_INTEGRATOR) const int INTEGRATOR = INTEGRATOR_EXACT;
layout(constant_id = SPEC_DISCRETE) const bool DISCRETE = false;

layout(set = 0, binding = 0, std430) buffer State { Particle particles[]; };
layout(set = 0, binding = 1, std430) readonly buffer Sim {
    vec4 gravity_dt;   // xyz: gravity; w: time step
    uvec4 counts;      // x: colliders
    EmitterSim emitters[MAX_EMITTERS];
    Collider colliders[MAX_COLLIDERS];
};

// The emitter, the step's number, and the emission indices born in it: [begin, end).
layout(push_constant) uniform Push { uint emitter; uint step; uint begin; uint end; } push;

void collide(EmitterSim e, vec3 x0, vec3 x1, vec3 v1, float dt, out vec3 x, out vec3 v) {
    float r = e.motion.w, eps = 1e-3 * e.motion.w;
    uint count = min(counts.x, uint(MAX_COLLIDERS));
    if (DISCRETE) {
        x = x1;
        v = v1;
        for (uint i = 0u; i < count; ++i) {
            vec3 surface, n;
            if (overlap(colliders[i], r, x, surface, n)) {
                x = surface + n * eps;
                v = bounce(e, v, n);
            }
        }
        return;
    }
    vec3 p0 = x0, p1 = x1;
    v = v1;
    float time_left = dt;
    for (int bounces = 0; bounces < MAX_BOUNCES; ++bounces) {
        vec3 d = p1 - p0;
        float best = 2.0;
        vec3 normal = vec3(0.0);
        for (uint i = 0u; i < count; ++i) {
            float t;
            vec3 n;
            if (segment_hit(colliders[i], r, p0, d, t, n) && t < best) {
                best = t;
                normal = n;
            }
        }
        if (best > 1.0) {
            x = p1;
            return;
        }
        v = bounce(e, v, normal);
        time_left *= 1.0 - best;
        p0 = p0 + d * best + normal * eps;
        p1 = p0 + v * time_left;
    }
    // Out of bounces within this step: stay at the last contact.
    x = p0;
}

void main() {
    EmitterSim e = emitters[push.emitter];
    uint slot = gl_GlobalInvocationID.x;
    if (slot >= e.info.y) return;
    uint index = e.info.x + slot;
    Particle p = particles[index];
    uint k;
    if (newest_birth(push.begin, push.end, slot, e.info.y, k)) {
        spawn(e, particle_key(e.info.z, slot, k / e.info.y), p.position, p.velocity);
        p.key = k;
        p.birth = push.step;
    } else if (p.key != NONE && push.step - p.birth >= e.info.w) {
        p.key = NONE;
    }
    if (p.key != NONE) {
        vec3 x1, v1;
        integrate(INTEGRATOR, e, gravity_dt.xyz, p.position, p.velocity, gravity_dt.w, x1, v1);
        collide(e, p.position, x1, v1, gravity_dt.w, p.position, p.velocity);
    }
    particles[index] = p;
}
