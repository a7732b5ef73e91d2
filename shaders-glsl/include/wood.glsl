// Procedural wood: rings around the object-space y axis (the grain), their radius wobbled by
// turbulence, shaped by a saw wave whose falling edge is smoothed with a half cosine.
// Mirrors src/reference/wood.rs.
#ifndef WOOD_GLSL
#define WOOD_GLSL
#include "noise.glsl"

const float PI = 3.14159265358979323846;

// Rises linearly from 0 to 1 over [0, 1 - fall), then falls back to 0 along a half cosine.
float saw_sine(float t, float fall) {
    float rise = 1.0 - fall;
    return t < rise ? t / rise : 0.5 + 0.5 * cos(PI * (t - rise) / fall);
}

// `footprint`: the pixel's size in object units for band-limited turbulence; 0: every octave.
vec3 wood_color(vec3 object_pos, Material m, float footprint) {
    vec3 p = object_pos * m.wood_params.x;
    int octaves = int(m.wood_params.y);
    float turb = footprint > 0.0 ? turbulence_band_limited(p, octaves, footprint * m.wood_params.x)
                                 : turbulence(p, octaves);
    float r = length(p.xz) * m.wood_light.w + m.wood_dark.w * turb;
    float ring = saw_sine(r - floor(r), m.wood_params.z);
    return mix(m.wood_light.rgb, m.wood_dark.rgb, ring);
}

#endif
