#version 450
// Object-space contour lines, in the post pass: six vertices per line segment the frame keeps
// (silhouettes, creases and boundaries of meshes and cubes, spheres' silhouette circles,
// planes' edges: src/render/passes/lines.rs), each a quad around the segment's projection
// half the line width plus MARGIN_PX to either side and MARGIN_PX past either end, which
// lines.frag covers exactly.
#include "frame.glsl"

layout(push_constant) uniform Push { uint view_index; uint node_index; uint first_edge; } push;

#define NODE_INDEX push.node_index
// The mesh edge layout: globals, the post pass's samplers, the node blocks, the segments.
#define NODE_SET 2
#include "node.glsl"

// G-buffer pixels per output pixel along each axis: the views' viewports are the G-buffer's,
// the lines are drawn in output pixels.
layout(constant_id = SPEC_SUPERSAMPLE) const int SUPERSAMPLE = 1;

struct Edge {
    vec4 a;  // xyz endpoint, w the EDGE_* kind
    vec4 b;
};
layout(set = 3, binding = 0, std430) readonly buffer Edges { Edge edges[]; };

// The projected segment in output pixels (a.xy, b.xy), 1/view depth at its ends, its kind.
layout(location = 0) flat out vec4 out_line;
layout(location = 1) flat out vec2 out_inv_w;
layout(location = 2) flat out uint out_kind;

// Beyond the line's half width: every pixel whose square the line's rectangle reaches has
// its centre within half a diagonal of it.
const float MARGIN_PX = 0.75;
const vec2 CORNERS[6] = vec2[6](vec2(0, -1), vec2(0, 1), vec2(1, 1), vec2(0, -1), vec2(1, 1), vec2(1, -1));
const vec4 NO_QUAD = vec4(2.0, 2.0, 0.5, 1.0);

void main() {
    View view = frame.views[push.view_index];
    Edge edge = edges[push.first_edge + uint(gl_VertexIndex) / 6u];
    out_kind = uint(edge.a.w);
    out_line = vec4(0.0);
    out_inv_w = vec2(0.0);
    mat4 object_to_clip = view.view_proj * node_model();
    vec4 ca = object_to_clip * vec4(edge.a.xyz, 1.0), cb = object_to_clip * vec4(edge.b.xyz, 1.0);
    // Clipped to the near plane (clip w is the view depth).
    float near = view.depth.x;
    if (ca.w < near && cb.w < near) {
        gl_Position = NO_QUAD;
        return;
    }
    if (ca.w < near) ca = mix(ca, cb, (near - ca.w) / (cb.w - ca.w));
    if (cb.w < near) cb = mix(cb, ca, (near - cb.w) / (ca.w - cb.w));
    float s = float(SUPERSAMPLE);
    vec2 origin = view.viewport.xy / s, scale = 0.5 * view.viewport.zw / s;
    vec2 pa = origin + (ca.xy / ca.w + 1.0) * scale;
    vec2 pb = origin + (cb.xy / cb.w + 1.0) * scale;
    vec2 e = pb - pa;
    float len = length(e);
    out_line = vec4(pa, pb);
    out_inv_w = vec2(1.0 / ca.w, 1.0 / cb.w);
    vec2 along = len > 1e-6 ? e / len : vec2(1.0, 0.0), across = vec2(-along.y, along.x);
    float reach = 0.5 * max(frame.contour.z, 1.0) + MARGIN_PX;
    vec2 corner = CORNERS[gl_VertexIndex % 6];
    vec2 p = (corner.x == 0.0 ? pa - along * MARGIN_PX : pb + along * MARGIN_PX) + across * (corner.y * reach);
    gl_Position = vec4((p - origin) / scale - 1.0, 0.5, 1.0);
}
