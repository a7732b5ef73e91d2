// Shadow map lookups: what of a light's visibility a point keeps (src/render/shadow_fit.rs
// fits the maps; the f64 truth is a ray to the light, src/reference/raycast.rs).
#ifndef SHADOW_GLSL
#define SHADOW_GLSL
#include "frame.glsl"

// How many lights' shadow maps the stage looks up (the frame's shadow slots), filtered as
// SHADOW_FILTER_* says.
layout(constant_id = SPEC_SHADOWS) const int SHADOWED = 0;
layout(constant_id = SPEC_SHADOW_FILTER) const int SHADOW_FILTER = SHADOW_FILTER_PCF;
// Every light's layers (reversed depth: nearer the light is greater), sampled with a depth
// comparison: lit where the point is at least as near the light as the texel.
layout(set = 0, binding = 5) uniform sampler2DArrayShadow shadow_maps;

// One bilinear comparison (Reeves, Salesin & Cook 1987's percentage-closer filter over 2x2
// texels) at map coordinates `uv` of `layer` against `depth`: the sampler's own, with zero
// gradients (level 0: valid in any stage and in non-uniform control flow).
float shadow_bilinear(vec2 uv, int layer, float depth) {
    return textureGrad(shadow_maps, vec4(uv, float(layer), depth), vec2(0.0), vec2(0.0));
}

// PCF: a 2x2 grid of bilinear comparisons a texel apart at map coordinates `q` (uv, depth),
// centred on the point — the 3x3 texels around it weighted as a tent.
float shadow_pcf(vec3 q, int layer) {
    float t = 0.5 * frame.shadow.y;
    return 0.25 * (shadow_bilinear(q.xy + vec2(-t, -t), layer, q.z) + shadow_bilinear(q.xy + vec2(t, -t), layer, q.z)
                   + shadow_bilinear(q.xy + vec2(-t, t), layer, q.z) + shadow_bilinear(q.xy + vec2(t, t), layer, q.z));
}

// `pos` (camera-relative) lifted along `n` clear of its own surface's texels in `layer` — the
// filter's reach plus a texel (frame.shadow.z), times the texel and the sine of the angle
// between n and l — and projected: map coordinates and depth. f64 twin: shadow_fit.rs's
// `normal_offset`.
vec3 shadow_coords(int layer, vec3 pos, vec3 n, float ndl) {
    ShadowLayer s = frame.shadow_layers[layer];
    float texel = s.params.x * (s.params.y != 0.0 ? (s.view_proj * vec4(pos, 1.0)).w : 1.0);
    float lift = frame.shadow.z * texel * sqrt(max(1.0 - ndl * ndl, 0.0));
    vec4 c = s.view_proj * vec4(pos + n * lift, 1.0);
    vec3 ndc = c.xyz / c.w;
    return vec3(ndc.xy * 0.5 + 0.5, ndc.z);
}

// The lookup at map coordinates `q` of `layer`, filtered as SHADOW_FILTER says.
float shadow_filter(vec3 q, int layer) {
    return SHADOW_FILTER == SHADOW_FILTER_HARD ? shadow_bilinear(q.xy, layer, q.z) : shadow_pcf(q, layer);
}

// What of the light in shadow slot `slot` reaches `pos` past its casters (1: every texel
// lit), for a surface with unit normal `n` and the unit direction `l` towards the light. A slot
// has one map, cascades (by the point's view depth, finest first) or six cube faces
// (+x, -x, +y, -y, +z, -z by the major axis of the direction from the light).
//
// The slot's kind is chosen by selects, not a branch: a branch on a uniform alone lets
// lavapipe recompile the shader with the uniform's value at every draw that binds it, keeping
// each compiled copy (Mesa's uniform inlining, lvp_inline_uniforms.c); tests/soak.rs holds
// resident memory flat across frames.
float shadow_visibility(int slot, vec3 light_pos, vec3 pos, vec3 n, vec3 l) {
    vec4 s = frame.shadow_lights[slot];
    float ndl = dot(n, l);
    // Facing away, a surface is its own caster (an attached shadow, as the truth's ray finds).
    if (ndl <= 0.0) return 0.0;
    bool cube = s.z != 0.0;
    // A cube face by the major axis of the direction from the light.
    vec3 d = pos - light_pos;
    vec3 a = abs(d);
    int axis = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
    int face = 2 * axis + (d[axis] < 0.0 ? 1 : 0);
    // Cascades: the first whose slice of the view ends beyond the point's depth (the view's
    // w row: the camera's, every side-by-side view's), the last at most.
    mat4 m = frame.views[0].view_proj;
    float depth = dot(vec4(m[0][3], m[1][3], m[2][3], m[3][3]), vec4(pos, 1.0));
    vec4 beyond = step(frame.shadow_splits, vec4(depth));
    int cascade = min(int(dot(beyond, vec4(1.0))), int(s.y) - 1);
    int layer = int(s.x) + (cube ? face : cascade);
    vec3 q = shadow_coords(layer, pos, n, ndl);
    // Beyond the last cascade nothing casts (a cube face covers its whole direction); nor
    // away from the casters' footprint, by more than the filter's taps reach: no lookup there.
    vec4 casters = frame.shadow_layers[layer].casters;
    float reach = frame.shadow.z * frame.shadow.y;
    bool beyond_map = !cube && (any(lessThan(q.xy, vec2(0.0))) || any(greaterThan(q.xy, vec2(1.0))));
    bool clear = any(lessThan(q.xy, casters.xy - reach)) || any(greaterThan(q.xy, casters.zw + reach));
    return beyond_map || clear ? 1.0 : shadow_filter(q, layer);
}

#endif
