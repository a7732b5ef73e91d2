// Blinn-Phong and Gooch shading. Mirrors src/reference/shading.rs.
#ifndef LIGHTING_GLSL
#define LIGHTING_GLSL
#include "frame.glsl"

// The scene's light count (<= MAX_LIGHTS), a pipeline constant: a loop of known length is
// unrolled, where a count read from the uniform buffer kept lavapipe's loop (a measurable
// share of the demo frame).
layout(constant_id = SPEC_LIGHT_COUNT) const int LIGHT_COUNT = 1;
// Some light falls off or is a spot (else each arrives with its plain colour), and some
// material emits: per-frame facts, so a pixel pays only for what the scene uses.
layout(constant_id = SPEC_LIGHT_SHAPED) const bool LIGHT_SHAPED = false;
layout(constant_id = SPEC_EMISSIVE) const bool EMISSIVE = false;

// Normalizes without NaN for a zero vector (returns ~0 instead).
vec3 safe_normalize(vec3 v) { return v * inversesqrt(max(dot(v, v), 1e-16)); }

// One normalize: a select of the subtrahend, not of two normalized results.
vec3 light_dir(Light light, vec3 pos) {
    return safe_normalize(light.position.xyz - (light.position.w == 0.0 ? vec3(0.0) : pos));
}

// What of light `i` reaches `pos`: `l`, the unit direction towards it, and the colour it
// arrives with — its colour × intensity times the inverse-square falloff in its range window
// and a spot's cone (KHR_lights_punctual; src/scene/light.rs's `arriving`, in f64). Every model
// shades with it.
vec3 light_arriving(int i, vec3 pos, out vec3 l) {
    Light light = frame.lights[i];
    if (!LIGHT_SHAPED) {
        l = light_dir(light, pos);
        return light.color.rgb;
    }
    // Selects, not branches: a CPU rasterizer runs both sides of a branch under its SIMD mask.
    vec3 to_light = light.position.xyz - (light.position.w == 0.0 ? vec3(0.0) : pos);
    float d2 = dot(to_light, to_light);
    l = to_light * inversesqrt(max(d2, 1e-16));
    float near = light.params.x;
    float d = max(sqrt(d2), near);
    float q = d * light.params.y;
    float window = light.params.y > 0.0 ? clamp(1.0 - (q * q) * (q * q), 0.0, 1.0) : 1.0;
    float falloff = near > 0.0 ? window / (d * d) : 1.0;
    float a = clamp(dot(light.spot.xyz, -l) * light.spot.w + light.params.z, 0.0, 1.0);
    float cone = light.params.w != 0.0 ? a * a : 1.0;
    return light.color.rgb * (light.position.w == 0.0 ? 1.0 : falloff * cone);
}

vec3 blinn_phong(vec3 n, vec3 v, vec3 pos, vec3 kd, Material m) {
    vec3 color = frame.ambient.rgb * m.coeffs.x * kd;
    float shininess = max(m.coeffs.z, 1e-4);          // pow(0, <=0) is undefined
    float norm = frame.options.x != 0.0 ? (shininess + 8.0) / (8.0 * 3.14159265358979323846) : 1.0;
    for (int i = 0; i < LIGHT_COUNT; ++i) {
        vec3 l;
        vec3 arriving = light_arriving(i, pos, l);
        float ndl = dot(n, l);
        vec3 lv = l + v;                              // zero when l = -v
        vec3 h = lv * inversesqrt(max(dot(lv, lv), 1e-8));
        float ndh = max(dot(n, h), 0.0);              // pow(x < 0, y) is undefined
        // A select, not a multiply: the unlit side gets no specular, and no NaN survives.
        float spec = ndl > 0.0 ? m.coeffs.y * norm * pow(ndh, shininess) : 0.0;
        color += arriving * (max(ndl, 0.0) * kd + spec);
    }
    return EMISSIVE ? color + m.emissive.rgb : color;
}

// Gooch et al. 1998 define the tone for one key light: t = (1 + n.l) / 2 blends cool to
// warm. With several lights the tone is the mean of each light's t weighted by its luminance
// (exactly the paper's with one light, and never outside [cool, warm], the paper's point);
// each light adds its highlight, scaled by its luminance relative to the brightest light and by
// the material's specular strength (a matte material, specular 0, has none).
// No light with any luminance: the cool tone.
float luminance(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }

vec3 gooch(vec3 n, vec3 v, vec3 pos, vec3 kd, Material m) {
    float weighted_t = 0.0, weight_sum = 0.0, weight_max = 0.0, highlight = 0.0;
    for (int i = 0; i < LIGHT_COUNT; ++i) {
        vec3 l;
        float w = max(luminance(light_arriving(i, pos, l)), 0.0);
        float ndl = dot(n, l);
        weighted_t += w * (1.0 + ndl) * 0.5;          // lit side warm, unclamped
        weight_sum += w;
        weight_max = max(weight_max, w);
        vec3 r = 2.0 * ndl * n - l;
        float s = (frame.highlight.w != 0.0 && ndl > 0.0) ? clamp(100.0 * dot(r, v) - 97.0, 0.0, 1.0) : 0.0;
        highlight = max(highlight, s * w);
    }
    float t = weight_sum > 0.0 ? weighted_t / weight_sum : 0.0;
    vec3 k_cool = vec3(0.0, 0.0, frame.gooch.x) + frame.gooch.z * kd;
    vec3 k_warm = vec3(frame.gooch.y, frame.gooch.y, 0.0) + frame.gooch.w * kd;
    vec3 color = t * k_warm + (1.0 - t) * k_cool;
    float strength = clamp(m.coeffs.y, 0.0, 1.0);
    // Emission adds to the tone: the surface's own light, which no key light shades.
    return mix(color, frame.highlight.rgb, (weight_max > 0.0 ? highlight / weight_max : 0.0) * strength) + (EMISSIVE ? m.emissive.rgb : vec3(0.0));
}

#endif
