#version 450
// Subpass 0 (geometry): one camera-facing triangle per particle the splat left to the
// rasterizer (an instance; its slot from the splat's impostor list), covering the sphere's
// silhouette exactly: the triangle lies in the plane through the centre perpendicular to the
// view ray, where the silhouette cone's section is a circle of radius r d / sqrt(d² − r²).
#include "frame.glsl"
#include "particle_draw.glsl"

layout(set = 1, binding = 3, std430) readonly buffer Lists { uint lists[]; };

layout(location = 0) out vec3 out_point;      // camera-relative point on the triangle
layout(location = 1) flat out vec4 out_sphere; // camera-relative centre, drawn radius
layout(location = 2) flat out uint out_key;

// One triangle around the circle of radius 1 (an equilateral triangle's incircle): half the
// triangles of a quad, which is what a CPU rasterizer's per-triangle setup costs.
const vec2 CORNERS[3] = vec2[3](vec2(0.0, 2.0), vec2(-1.7320508, -1.0), vec2(1.7320508, -1.0));

void main() {
    ParticleSlot p = slots[lists[push.list_base + gl_InstanceIndex]];
    View view = frame.views[push.view_index];
    vec3 c;
    float r;
    bool drawn = particle_sphere(p, emitter_draws[push.emitter], view, c, r);
    out_key = p.key;
    out_sphere = vec4(c, r);
    out_point = c;
    if (!drawn) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0); // every corner the same point: no area
        return;
    }
    vec3 right, up;
    float half_size = silhouette_circle(c, r, right, up);
    vec2 corner = CORNERS[gl_VertexIndex];
    out_point = c + (corner.x * right + corner.y * up) * half_size;
    gl_Position = view.view_proj * vec4(out_point, 1.0);
}
