// The G-buffer texel of a particle: the exact sphere point a view ray meets, its normal, 1/z
// and depth, and the emitter's material (wood grain from the particle's key) — shared by the
// rasterized impostors (particle.frag) and the splat's resolve (particle_resolve.frag).
#ifndef PARTICLE_SURFACE_GLSL
#define PARTICLE_SURFACE_GLSL
#include "frame.glsl"
#include "wood.glsl"
#include "surface.glsl"
#include "albedo.glsl"
#include "particle_draw.glsl"

// Which part of the wood each particle shows: a point of noise space from its key.
vec3 grain_offset(uint key) {
    uint h = key * 747796405u + 2891336453u;
    return vec3(float(h & 1023u), float((h >> 10) & 1023u), float((h >> 20) & 1023u)) * 0.37;
}

// The ray `dir` (unit, from the eye) against the sphere (c, r): the squared half chord
// (negative: a miss) and the near hit's distance.
float sphere_half_chord2(vec3 dir, vec3 c, float r) {
    vec3 q = c - dot(dir, c) * dir; // the centre's offset from the ray
    return r * r - dot(q, q);
}

void particle_texel(vec3 dir, vec3 c, float r, float h2, uint key, EmitterDraw d, View view, bool wood,
                    bool band_limit, out vec4 albedo, out SURFACE_T surface, out float depth) {
    float t = dot(dir, c) - sqrt(max(h2, 0.0));
    vec3 point = t * dir;
    vec3 n = (point - c) / r;
    uint index = min(d.info.x, uint(MAX_MATERIALS - 1));
    Material m = materials[index];
    vec3 kd = m.base_color.rgb;
    if (wood) {
        // The pixel's footprint on the particle: its distance over the focal length in pixels.
        float footprint = band_limit ? max(t / pixel.x, 1e-30) : 0.0;
        kd = wood_color(point - c + grain_offset(key), m, footprint);
    }
    vec4 clip = view.view_proj * vec4(point, 1.0);
    depth = clip.z / clip.w;
    albedo = albedo_pack(kd, index);
    surface = surface_pack(n, 1.0 / clip.w);
}

#endif
