#version 450
// Subpass 0 (geometry): the splat's resolve, one square per tile the splat listed for this
// view (an instance; two triangles), so only pixels near splatted particles run the shader.
#include "frame.glsl"
#include "particle_draw.glsl"

layout(set = 1, binding = 3, std430) readonly buffer Lists { uint lists[]; };

const vec2 CORNERS[6] = vec2[6](vec2(0, 0), vec2(1, 0), vec2(0, 1), vec2(1, 0), vec2(1, 1), vec2(0, 1));

void main() {
    uint t = lists[push.list_base + gl_InstanceIndex];
    uint tiles_x = splat_tiles_x();
    vec2 px = (vec2(t % tiles_x, t / tiles_x) + CORNERS[gl_VertexIndex]) * float(SPLAT_TILE);
    View view = frame.views[push.view_index];
    // G-buffer pixels → this view's NDC (the scissor keeps the view's rectangle).
    gl_Position = vec4((px - view.viewport.xy) / view.viewport.zw * 2.0 - 1.0, 0.0, 1.0);
}
