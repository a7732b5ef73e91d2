#version 450
// Object-space contour lines, in the post pass: a segment is a rectangle the line's width
// across and its length along (butt ends: the segments of a smooth polyline meet with slivers
// of overlap and gap too thin to see, where longer ends would overlap by the width); a pixel
// shows the line colour over the part of its square the rectangle covers, box-filtered:
// blended over the post pass's output by that fraction (in linear light: the target is sRGB).
// The rectangle's area in the square is the product of its two strips' (across and along),
// exact wherever the pixel lies beside the segment's length, approximate only within half a
// pixel of an end.
//
// A line is hidden where the surface on both sides of the segment lies clearly nearer than
// it (the G-buffer's 1/z against the segment's), read next to it and a little further out: a
// silhouette has its far side behind it (the further read finds it where a mesh's rasterized
// outline lies a little outside its smooth silhouette), a crease's two faces meet at it.
#include "frame.glsl"
#include "surface.glsl"
#include "coverage.glsl"

layout(set = 1, binding = 1) uniform usampler2D surface_tex;

layout(push_constant) uniform Push { uint view_index; uint node_index; uint first_edge; } push;

layout(constant_id = SPEC_SUPERSAMPLE) const int SUPERSAMPLE = 1;
// The lines' own truth: the pixel centre decides (one sample), as an image rendered at a
// multiple of the size with lines as many times wider, box-filtered back, integrates.
layout(constant_id = SPEC_LINE_ONE_SAMPLE) const bool ONE_SAMPLE = false;

layout(location = 0) flat in vec4 in_line;
layout(location = 1) flat in vec2 in_inv_w;
layout(location = 2) flat in uint in_kind;

layout(location = 0) out vec4 out_color;

// How much nearer than the segment both sides may be before it counts as hidden (relative
// 1/z): a silhouette's surface recedes from it; a valley crease's faces lie a little in front.
const float HIDDEN_SILHOUETTE = 0.002;
const float HIDDEN_CREASE = 0.03;
// Where the two sides are read: this far across the segment and further (output pixels).
const float SIDE_PX = 0.75;
const float FAR_SIDE_PX = 2.0;

// The fraction of the pixel's square between the lines dot(x, n) = lo and = hi (x relative
// to the pixel centre).
float strip(float lo, float hi, vec2 n) {
    return max(box_coverage(hi, n) - box_coverage(lo, n), 0.0);
}

float inv_depth_at(vec2 p, ivec2 lo, ivec2 hi) {
    ivec2 q = clamp(ivec2(floor(p * float(SUPERSAMPLE))), lo, hi);
    return surface_w(texelFetch(surface_tex, q, 0).xy);
}

void main() {
    View view = frame.views[push.view_index];
    ivec2 lo = ivec2(view.viewport.xy), hi = lo + ivec2(view.viewport.zw) - 1;
    vec2 c = gl_FragCoord.xy;
    vec2 a = in_line.xy, e = in_line.zw - a;
    float len = length(e);
    vec2 u = len > 1e-6 ? e / len : vec2(1.0, 0.0), n = vec2(-u.y, u.x);
    float half_width = 0.5 * max(frame.contour.z, 1.0);
    // The pixel centre in the segment's frame: along from a, across from the line.
    float along = dot(c - a, u), across = dot(c - a, n);
    float coverage;
    if (ONE_SAMPLE) {
        bool inside = along >= 0.0 && along <= len && abs(across) <= half_width;
        coverage = inside ? 1.0 : 0.0;
    } else {
        coverage = strip(-half_width - across, half_width - across, n)
                 * strip(-along, len - along, u);
    }
    if (coverage <= 0.0) discard;
    // Visibility at the segment's point nearest to the pixel, read on both sides of it.
    float t = len > 1e-6 ? clamp(along / len, 0.0, 1.0) : 0.0;
    vec2 s = a + t * e;
    float inv_w = mix(in_inv_w.x, in_inv_w.y, t);
    float tolerance = in_kind == EDGE_CREASE ? HIDDEN_CREASE : HIDDEN_SILHOUETTE;
    float near_side = min(inv_depth_at(s + SIDE_PX * n, lo, hi), inv_depth_at(s - SIDE_PX * n, lo, hi));
    float far_side = min(inv_depth_at(s + FAR_SIDE_PX * n, lo, hi), inv_depth_at(s - FAR_SIDE_PX * n, lo, hi));
    if (min(near_side, far_side) > inv_w * (1.0 + tolerance)) discard;
    out_color = vec4(frame.contour_color.rgb, coverage);
}
