#version 450
// Subpass 0 (geometry): the exact sphere behind each impostor pixel. The view ray meets the
// particle's sphere; the pixel gets that point's normal, its 1/z and its depth (written, so
// particles and meshes occlude each other exactly), and the emitter's material — so both
// illumination models, contours, wood and anti-aliasing treat particles like any surface.
#include "frame.glsl"
#include "wood.glsl"
#include "surface.glsl"
#include "particle_draw.glsl"

layout(constant_id = SPEC_WOOD) const bool WOOD = false;
layout(constant_id = SPEC_BAND_LIMIT) const bool BAND_LIMIT = false;

layout(location = 0) in vec3 in_point;
layout(location = 1) flat in vec4 in_sphere;
layout(location = 2) flat in uint in_key;

layout(location = 0) out vec4 out_albedo;
layout(location = 1) out uvec2 out_surface;

// Which part of the wood each particle shows: a point of noise space from its key.
vec3 grain_offset(uint key) {
    uint h = key * 747796405u + 2891336453u;
    return vec3(float(h & 1023u), float((h >> 10) & 1023u), float((h >> 20) & 1023u)) * 0.37;
}

void main() {
    vec3 dir = normalize(in_point);
    vec3 c = in_sphere.xyz;
    float r = in_sphere.w;
    float b = dot(dir, c);
    vec3 q = c - b * dir; // the centre's offset from the ray
    float h2 = r * r - dot(q, q);
    if (h2 < 0.0) discard;
    float t = b - sqrt(h2);
    vec3 point = t * dir;
    vec3 n = (point - c) / r;
    uint index = min(emitter_draws[push.emitter].info.x, uint(MAX_MATERIALS - 1));
    Material m = materials[index];
    vec3 kd = m.base_color.rgb;
    if (WOOD) {
        // The pixel's footprint on the particle: its distance over the focal length in pixels.
        float footprint = BAND_LIMIT ? max(t / pixel.x, 1e-30) : 0.0;
        kd = wood_color(point - c + grain_offset(in_key), m, footprint);
    }
    View view = frame.views[push.view_index];
    vec4 clip = view.view_proj * vec4(point, 1.0);
    gl_FragDepth = clip.z / clip.w;
    out_albedo = vec4(kd, float(index));
    out_surface = surface_pack(n, 1.0 / clip.w);
}
