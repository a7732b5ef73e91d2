// What the particle impostor stages read (set 1): the particle slots the compute shader
// wrote and the per-emitter draw data. Mirrors src/render/particle_data.rs.
#ifndef PARTICLE_DRAW_GLSL
#define PARTICLE_DRAW_GLSL

struct ParticleSlot {
    vec3 position; // relative to the simulation origin
    uint key;      // emission index; 0xFFFFFFFF: empty
    vec3 velocity;
    uint birth;
};

struct EmitterDraw {
    vec4 offset_radius; // xyz: simulation origin relative to the eye; w: particle radius
    uvec4 info;         // x: material index
};

layout(set = 1, binding = 0, std430) readonly buffer Slots { ParticleSlot slots[]; };
layout(set = 1, binding = 1, std140) uniform DrawBlock {
    vec4 pixel;         // x: focal length in G-buffer pixels; y: the smallest drawn radius in pixels
    EmitterDraw emitter_draws[MAX_EMITTERS];
};

layout(push_constant) uniform Push { uint view_index; uint emitter; } push;

#endif
