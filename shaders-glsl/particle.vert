#version 450
// Subpass 0 (geometry): one camera-facing quad per particle slot (an instance), covering the
// sphere's silhouette exactly: the quad lies in the plane through the centre perpendicular
// to the view ray, where the silhouette cone's section is a circle of radius r d / sqrt(d² − r²).
// Empty slots collapse to a point and draw nothing.
#include "frame.glsl"
#include "particle_draw.glsl"

layout(location = 0) out vec3 out_point;      // camera-relative point on the quad
layout(location = 1) flat out vec4 out_sphere; // camera-relative centre, drawn radius
layout(location = 2) flat out uint out_key;

// One triangle around the circle of radius 1 (an equilateral triangle's incircle): half the
// triangles of a quad, which is what a CPU rasterizer's per-triangle setup costs.
const vec2 CORNERS[3] = vec2[3](vec2(0.0, 2.0), vec2(-1.7320508, -1.0), vec2(1.7320508, -1.0));

void main() {
    ParticleSlot p = slots[gl_InstanceIndex];
    EmitterDraw d = emitter_draws[push.emitter];
    View view = frame.views[push.view_index];
    vec3 c = p.position + d.offset_radius.xyz;
    // View depth: the view-projection's w row is the unit forward vector (camera-relative).
    float depth = view.view_proj[0][3] * c.x + view.view_proj[1][3] * c.y + view.view_proj[2][3] * c.z + view.view_proj[3][3];
    // A particle smaller than the smallest drawn radius (in pixels) is drawn at that radius, so
    // it always covers a pixel centre: it never blinks in and out as it moves (it is larger on
    // screen than it is; see README).
    float r = max(d.offset_radius.w, pixel.y * max(depth, 0.0) / pixel.x);
    float dist = length(c);
    out_key = p.key;
    out_sphere = vec4(c, r);
    out_point = c;
    if (p.key == 0xFFFFFFFFu || dist <= r * 1.0001 || depth <= 0.0) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0); // every corner the same point: no area
        return;
    }
    vec3 dir = c / dist;
    vec3 helper = abs(dir.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 right = normalize(cross(helper, dir));
    vec3 up = cross(dir, right);
    float half_size = r * dist * inversesqrt(dist * dist - r * r);
    vec2 corner = CORNERS[gl_VertexIndex];
    out_point = c + (corner.x * right + corner.y * up) * half_size;
    gl_Position = view.view_proj * vec4(out_point, 1.0);
}
