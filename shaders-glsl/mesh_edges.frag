#version 450
// Mesh anti-aliasing, in the post pass: a pixel the projected edge crosses shows the surface
// beyond the edge over the part of its square beyond it. That surface is the neighbour across
// the edge (along the minor axis, Persson's geometric post-process AA); the part is the exact
// area of the square beyond the line (box_coverage), counted along the segment only, so the
// edges meeting at a vertex share a pixel instead of both taking it whole. Blended over the
// post pass's output by that fraction (in linear light: the target is sRGB).
#include "frame.glsl"
#include "surface.glsl"
#include "coverage.glsl"

// The image the neighbours are read from: the post pass's HDR input, or after a direct frame
// the output's copy (SOURCE_FINAL: final colours, the background in them).
layout(set = 1, binding = 0) uniform sampler2D hdr_tex;
layout(constant_id = SPEC_EDGE_SOURCE_FINAL) const bool SOURCE_FINAL = false;
layout(set = 1, binding = 1) uniform usampler2D surface_tex;

layout(push_constant) uniform Push { uint view_index; uint node_index; uint first_edge; } push;

layout(location = 0) flat in vec4 in_line;
layout(location = 1) flat in vec2 in_inv_w;
layout(location = 2) flat in uint in_kind;

layout(location = 0) out vec4 out_color;

// How much nearer than the edge both pixels beside it may be before the edge counts as
// hidden: a silhouette has its far side behind it; a crease's two faces meet at it, and a
// valley's both lie a little in front.
const float HIDDEN_SILHOUETTE = 0.01;
const float HIDDEN_CREASE = 0.03;

// The pixel's colour as the post pass writes it (the fringe's coverage over the background).
vec3 color_at(ivec2 q) {
    vec4 hdr = texelFetch(hdr_tex, q, 0);
    if (SOURCE_FINAL) return hdr.rgb;
    return clamp(over_background(hdr, float(q.y) + 0.5), 0.0, 1.0);
}

float inv_depth_at(ivec2 q) {
    return surface_w(texelFetch(surface_tex, q, 0).xy);
}

void main() {
    View view = frame.views[push.view_index];
    ivec2 lo = ivec2(view.viewport.xy), hi = lo + ivec2(view.viewport.zw) - 1;
    vec2 c = gl_FragCoord.xy;
    vec2 a = in_line.xy, b = in_line.zw, e = b - a;
    bool x_major = abs(e.x) >= abs(e.y);
    // Along the major axis: where the pixel's centre is on the segment (t) and the line's
    // offset from the centre along the minor axis (d).
    float major = x_major ? e.x : e.y, minor = x_major ? e.y : e.x;
    float cm = x_major ? c.x : c.y, cn = x_major ? c.y : c.x;
    float am = x_major ? a.x : a.y, an = x_major ? a.y : a.x;
    float t = (cm - am) / major;
    float d = an + t * minor - cn;
    if (abs(d) >= 1.0) discard;
    ivec2 p = ivec2(c);
    ivec2 across = x_major ? ivec2(0, d > 0.0 ? 1 : -1) : ivec2(d > 0.0 ? 1 : -1, 0);
    ivec2 q = clamp(p + across, lo, hi);
    // The square's area beyond the line: the line at perpendicular distance |d| cos from the
    // centre, its normal n.
    vec2 n = normalize(vec2(-e.y, e.x));
    float s = abs(d) * abs(major) / length(e);
    float beyond = 1.0 - box_coverage(s, n);
    // The part of the pixel's extent along the major axis that the segment spans.
    float lo_m = min(am, am + major), hi_m = max(am, am + major);
    float spanned = clamp(min(hi_m, cm + 0.5) - max(lo_m, cm - 0.5), 0.0, 1.0);
    float weight = beyond * spanned;
    // Hidden: both pixels hold surfaces clearly nearer than the edge.
    float inv_w = mix(in_inv_w.x, in_inv_w.y, clamp(t, 0.0, 1.0));
    float tolerance = in_kind == EDGE_CREASE ? HIDDEN_CREASE : HIDDEN_SILHOUETTE;
    float nearest_far = min(inv_depth_at(p), inv_depth_at(q));
    if (weight <= 0.0 || nearest_far > inv_w * (1.0 + tolerance)) discard;
    out_color = vec4(color_at(q), weight);
}
