#version 450
// Mesh anti-aliasing, after the shading: six vertices per edge the frame keeps (silhouettes
// from the eye, creases whose faces are seen, boundaries: src/render/passes/mesh_edges.rs),
// each edge a quad ACROSS_PX to either side of its projection and PAST_END_PX past its ends,
// which mesh_edges.frag blends.
// Geometric post-process anti-aliasing (Persson 2011) draws the same band as lines.
#include "frame.glsl"

layout(push_constant) uniform Push { uint view_index; uint node_index; uint first_edge; } push;

#define NODE_INDEX push.node_index
// The mesh edge layout: globals, the post pass's samplers, the node blocks.
#define NODE_SET 2
#include "node.glsl"

// The frame's kept edges (src/render/edge_stream.rs, GpuEdge); a draw's run starts at
// first_edge.
struct Edge {
    vec4 a;  // xyz endpoint, w the EDGE_* kind
    vec4 b;
};
layout(set = 3, binding = 0, std430) readonly buffer Edges { Edge edges[]; };

// The projected edge in framebuffer pixels (a.xy, b.xy) and 1/view depth at its ends.
layout(location = 0) flat out vec4 out_line;
layout(location = 1) flat out vec2 out_inv_w;
layout(location = 2) flat out uint out_kind;

// mesh_edges.frag takes the pixels whose centre lies within one pixel of the edge along the
// minor axis (so within one pixel across it) and whose square's extent along the major axis
// meets the segment's (so within half a pixel past an end along that axis).
const float ACROSS_PX = 1.01;
const float PAST_END_PX = 0.75;
// The quad's corners: (end, side) for two triangles.
const vec2 CORNERS[6] = vec2[6](vec2(0, -1), vec2(0, 1), vec2(1, 1), vec2(0, -1), vec2(1, 1), vec2(1, -1));
const vec4 NO_BAND = vec4(2.0, 2.0, 0.5, 1.0);

void main() {
    View view = frame.views[push.view_index];
    Edge edge = edges[push.first_edge + uint(gl_VertexIndex) / 6u];
    vec4 in_a = edge.a, in_b = edge.b;
    out_kind = uint(in_a.w);
    out_line = vec4(0.0);
    out_inv_w = vec2(0.0);
    mat4 object_to_clip = view.view_proj * node_model();
    vec4 ca = object_to_clip * vec4(in_a.xyz, 1.0), cb = object_to_clip * vec4(in_b.xyz, 1.0);
    // Clipped to the near plane (clip w is the view depth).
    float near = view.depth.x;
    if (ca.w < near && cb.w < near) {
        gl_Position = NO_BAND;
        return;
    }
    if (ca.w < near) ca = mix(ca, cb, (near - ca.w) / (cb.w - ca.w));
    if (cb.w < near) cb = mix(cb, ca, (near - cb.w) / (ca.w - cb.w));
    vec2 scale = 0.5 * view.viewport.zw;
    vec2 pa = view.viewport.xy + (ca.xy / ca.w + 1.0) * scale;
    vec2 pb = view.viewport.xy + (cb.xy / cb.w + 1.0) * scale;
    vec2 e = pb - pa;
    float len = length(e);
    if (len < 1e-4) {
        gl_Position = NO_BAND; // a point: it covers nothing
        return;
    }
    out_line = vec4(pa, pb);
    out_inv_w = vec2(1.0 / ca.w, 1.0 / cb.w);
    vec2 along = e / len, across = vec2(-along.y, along.x);
    vec2 corner = CORNERS[gl_VertexIndex % 6];
    vec2 p = (corner.x == 0.0 ? pa - along * PAST_END_PX : pb + along * PAST_END_PX) + across * (corner.y * ACROSS_PX);
    gl_Position = vec4((p - view.viewport.xy) / scale - 1.0, 0.5, 1.0);
}
