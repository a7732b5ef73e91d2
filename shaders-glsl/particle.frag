#version 450
// Subpass 0 (geometry): the exact sphere behind each impostor pixel. The view ray meets the
// particle's sphere; the pixel gets that point's normal, its 1/z and its depth (written, so
// particles and meshes occlude each other exactly), and the emitter's material — so both
// illumination models, contours, wood and anti-aliasing treat particles like any surface.
#include "particle_surface.glsl"

layout(constant_id = SPEC_WOOD) const bool WOOD = false;
layout(constant_id = SPEC_BAND_LIMIT) const bool BAND_LIMIT = false;

layout(location = 0) in vec3 in_point;
layout(location = 1) flat in vec4 in_sphere;
layout(location = 2) flat in uint in_key;

layout(location = 0) out vec4 out_albedo;
layout(location = 1) out SURFACE_T out_surface;

void main() {
    vec3 dir = normalize(in_point);
    float h2 = sphere_half_chord2(dir, in_sphere.xyz, in_sphere.w);
    if (h2 < 0.0) discard;
    EmitterDraw d = emitter_draws[push.emitter];
    View view = frame.views[push.view_index];
    particle_texel(dir, in_sphere.xyz, in_sphere.w, h2, in_key, d, view, WOOD, BAND_LIMIT, out_albedo, out_surface,
                   gl_FragDepth);
}
