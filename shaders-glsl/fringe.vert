#version 450
// Subpass 1, after the shading (analytic anti-aliasing): a band along an analytic shape's
// exact outline, MARGIN_PX to either side, generated from gl_VertexIndex: a ring around a
// sphere's silhouette circle, a frame around a plane's square, or a ring around a cube's
// silhouette polygon. fringe.frag blends the
// pixels in it that the outline covers in part; gbuffer.frag left them to what lies behind.
#include "frame.glsl"

#define NODE_INDEX gl_InstanceIndex
#include "node.glsl"

layout(constant_id = SPEC_COVERAGE) const int COVERAGE = COVERAGE_SPHERE;

layout(push_constant) uniform Push { uint view_index; } push;

// The band's point in object space (the silhouette circle's plane, or the plane y = 0):
// interpolated, the point where each pixel's ray meets that plane.
layout(location = 0) out vec3 out_object_pos;
layout(location = 1) flat out uint out_node;
layout(location = 2) flat out vec4 out_eye_object;

// Half the band's width in pixels: every pixel the outline crosses has its centre within
// 0.71 px of it; the rest covers the sagitta of the band's chords (< 0.25 px).
const float MARGIN_PX = 1.5;

// Two triangles per segment: (i, inner) (i, outer) (i + 1, outer), (i, inner) (i + 1, outer)
// (i + 1, inner).
const int STEP[6] = int[6](0, 0, 1, 0, 1, 1);
const bool OUTER[6] = bool[6](false, true, true, false, true, false);

// The screen-space rate (pixels per object unit) of the projection of p + t dir at t = 0;
// zero where p is behind the eye.
vec2 screen_rate(mat4 object_to_clip, View view, vec3 p, vec3 dir) {
    vec4 c = object_to_clip * vec4(p, 1.0);
    vec4 u = object_to_clip * vec4(dir, 0.0);
    if (c.w <= 1e-6) return vec2(0.0);
    return (u.xy * c.w - c.xy * u.w) / (c.w * c.w) * 0.5 * view.viewport.zw;
}

// Object units along `dir` that move the projection of p MARGIN_PX pixels away from the
// outline through p whose direction is `along` (measured across the outline's projection:
// at a grazing view a step along dir moves mostly along the outline), at most `cap`; 0 where
// p is behind the eye (a band's part there is clipped, and the one in front, near the eye,
// needs less and less).
float margin(mat4 object_to_clip, View view, vec3 p, vec3 dir, vec3 along, float cap) {
    if ((object_to_clip * vec4(p, 1.0)).w <= 1e-6) return 0.0;
    vec2 d = screen_rate(object_to_clip, view, p, dir);
    vec2 t = screen_rate(object_to_clip, view, p, along);
    float len = length(t);
    float across = len > 0.0 ? abs(d.x * t.y - d.y * t.x) / len : length(d);
    return across > 0.0 ? min(MARGIN_PX / across, cap) : cap;
}

// A vertex of no band: every triangle of it has zero area outside the view.
const vec4 NO_BAND = vec4(2.0, 2.0, 0.5, 1.0);

void main() {
    View view = frame.views[push.view_index];
    out_eye_object = node_eye_object();
    out_node = uint(gl_InstanceIndex);
    out_object_pos = vec3(0.0);
    mat4 object_to_clip = view.view_proj * node_model();
    int corner = gl_VertexIndex % 6;
    bool outer = OUTER[corner];
    vec3 p;
    if (COVERAGE == COVERAGE_SPHERE) {
        int i = gl_VertexIndex / 6 + STEP[corner];
        vec3 eye = node_eye_object().xyz;
        float e2 = dot(eye, eye);
        if (node_eye_object().w == 0.0 || e2 <= 1.0) {
            gl_Position = NO_BAND; // eye inside: no silhouette
            return;
        }
        // The silhouette circle: centre eye / |eye|^2, radius sqrt(1 - 1 / |eye|^2), in the
        // plane normal to the eye direction (tangent rays from the eye touch it).
        vec3 axis = eye * inversesqrt(e2);
        vec3 helper = abs(axis.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
        vec3 u = normalize(cross(axis, helper));
        vec3 w = cross(axis, u);
        vec3 centre = eye / e2;
        float r = sqrt(1.0 - 1.0 / e2);
        float theta = 6.28318530717958647692 * float(i) / float(FRINGE_SPHERE_SEGMENTS);
        vec3 dir = cos(theta) * u + sin(theta) * w;
        vec3 tangent = cross(axis, dir);
        float delta = margin(object_to_clip, view, centre + r * dir, dir, tangent, r);
        p = centre + (outer ? r + delta : max(r - delta, 0.0)) * dir;
    } else if (COVERAGE == COVERAGE_CUBE) {
        // The cube's silhouette: the convex hull of its eight projected corners (pixels),
        // a ring MARGIN_PX to either side with mitred corners, on the plane of the centre's
        // view depth (fringe.frag writes the exact depth). One segment per hull edge.
        bool outside = node_eye_object().w != 0.0;
        if (!outside || node_info().z == 0u) {
            gl_Position = NO_BAND; // eye inside, or a corner behind it
            return;
        }
        vec2 scale = 0.5 * view.viewport.zw;
        vec2 pts[8];
        vec2 mean = vec2(0.0);
        int start = 0;
        for (int k = 0; k < 8; ++k) {
            vec4 c = object_to_clip * vec4(vec3(k & 1, (k >> 1) & 1, (k >> 2) & 1) - 0.5, 1.0);
            pts[k] = c.xy / c.w * scale;
            mean += pts[k] / 8.0;
            if (pts[k].x < pts[start].x || (pts[k].x == pts[start].x && pts[k].y < pts[start].y)) start = k;
        }
        // Gift wrapping: from the leftmost corner, each next hull point has every corner on
        // one side (collinear: the farther one).
        int hull[8];
        int count = 0;
        int cur = start;
        for (int step = 0; step < 8; ++step) {
            hull[count++] = cur;
            int next = cur;
            for (int k = 0; k < 8; ++k) {
                if (k == cur) continue;
                vec2 a = pts[next] - pts[cur], b = pts[k] - pts[cur];
                float turn = a.x * b.y - a.y * b.x;
                if (next == cur || turn < 0.0 || (turn == 0.0 && dot(b, b) > dot(a, a))) next = k;
            }
            cur = next;
            if (cur == start) break;
        }
        int segment = gl_VertexIndex / 6;
        if (segment >= count) {
            gl_Position = NO_BAND; // past the hull's last edge
            return;
        }
        int v = (segment + STEP[corner]) % count;
        vec2 at = pts[hull[v]];
        vec2 before = pts[hull[(v + count - 1) % count]], after = pts[hull[(v + 1) % count]];
        // The two edges' outward normals (away from the corners' mean, inside the hull).
        vec2 e1 = normalize(at - before), e2 = normalize(after - at);
        vec2 n1 = vec2(e1.y, -e1.x), n2 = vec2(e2.y, -e2.x);
        if (dot(n1, at - mean) < 0.0) { n1 = -n1; n2 = -n2; }
        vec2 miter = normalize(n1 + n2);
        float reach = MARGIN_PX / max(dot(miter, n1), 0.25);
        // Inwards no further than the mean, so the ring's triangles never fold over.
        vec2 moved = outer ? at + miter * reach : at - miter * min(reach, 0.9 * length(at - mean));
        vec2 ndc = moved / scale;
        vec4 far_point = view.inv_view_proj * vec4(ndc, 0.5, 1.0);
        vec3 dir = far_point.xyz / far_point.w - view.eye.xyz;
        vec3 forward = vec3(view.view_proj[0][3], view.view_proj[1][3], view.view_proj[2][3]);
        float depth = (object_to_clip * vec4(0.0, 0.0, 0.0, 1.0)).w;
        vec3 world = view.eye.xyz + dir * (depth / dot(dir, forward));
        p = inverse(mat3(node_model())) * (world - node_model()[3].xyz);
    } else {
        // The square |x|, |z| <= 1/2 of y = 0, edge k from corner k to corner k + 1.
        int segment = gl_VertexIndex / 6;
        int edge = segment / int(FRINGE_EDGE_SEGMENTS);
        int i = segment % int(FRINGE_EDGE_SEGMENTS) + STEP[corner];
        const vec2 CORNERS[4] = vec2[4](vec2(-0.5, -0.5), vec2(0.5, -0.5), vec2(0.5, 0.5), vec2(-0.5, 0.5));
        vec2 a = CORNERS[edge], b = CORNERS[(edge + 1) & 3];
        vec2 at = mix(a, b, float(i) / float(FRINGE_EDGE_SEGMENTS));
        // Outward: the edge's normal; at a corner the diagonal, a margin along both edges.
        vec2 normal = vec2(b.y - a.y, a.x - b.x);
        bool is_corner = i == 0 || i == int(FRINGE_EDGE_SEGMENTS);
        vec2 out_dir = is_corner ? 2.0 * at : normal;
        vec3 q = vec3(at.x, 0.0, at.y);
        float delta;
        vec3 x_axis = vec3(1.0, 0.0, 0.0), z_axis = vec3(0.0, 0.0, 1.0);
        if (is_corner) {
            // Away from the edge along z by a step in x, and from the edge along x by one in z.
            delta = max(margin(object_to_clip, view, q, x_axis, z_axis, 0.5),
                        margin(object_to_clip, view, q, z_axis, x_axis, 0.5));
        } else {
            vec3 along = vec3(b.x - a.x, 0.0, b.y - a.y);
            delta = margin(object_to_clip, view, q, vec3(normal.x, 0.0, normal.y), along, 0.5);
        }
        // Inwards no further than the centre, so the frame's triangles never fold over.
        vec2 moved = at + (outer ? delta : -min(delta, 0.5)) * out_dir;
        p = vec3(moved.x, 0.0, moved.y);
    }
    out_object_pos = p;
    gl_Position = object_to_clip * vec4(p, 1.0);
}
