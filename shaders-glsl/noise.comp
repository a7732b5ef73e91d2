#version 450
// Evaluates perlin_noise at given points: checks the GPU noise against the f64 reference.
#include "noise.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 0, std430) readonly buffer Points { vec4 points[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Values { float values[]; };
layout(push_constant) uniform Push { uint count; uint octaves; } push;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= push.count) return;
    vec3 p = points[i].xyz;
    values[i] = push.octaves == 0u ? perlin_noise(p) : turbulence(p, int(push.octaves));
}
