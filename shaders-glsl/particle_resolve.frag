#version 450
// Subpass 0 (geometry): a splatted pixel's G-buffer texel. The splat left the nearest
// particle's slot in the pixel's word; the same ray–sphere hit as the splat's and the
// impostor's gives its point, normal, 1/z, depth (written: meshes and rasterized impostors
// occlude it exactly) and material. Pixels no particle covers are discarded.
#include "particle_surface.glsl"

layout(constant_id = SPEC_WOOD) const bool WOOD = false; // some emitter is wooden
layout(constant_id = SPEC_BAND_LIMIT) const bool BAND_LIMIT = false;

// The splat's 64-bit words as two halves (no 64-bit types needed here): x the slot, y the
// hit distance's bits; all ones where no particle covers the pixel. Every word the splat
// wrote lies in a tile this pass draws, so it puts back the all-ones the next frame's splat
// starts from (no clear of the whole buffer each frame).
layout(set = 1, binding = 2, std430) buffer Vis { uvec2 vis[]; };

layout(location = 0) out vec4 out_albedo;
layout(location = 1) out SURFACE_T out_surface;

void main() {
    uvec2 px = uvec2(gl_FragCoord.xy);
    uint at = px.y * counts.z + px.x;
    uvec2 word = vis[at];
    if (word.y == 0xFFFFFFFFu) discard;
    vis[at] = uvec2(0xFFFFFFFFu);
    ParticleSlot p = slots[word.x];
    EmitterDraw d = emitter_draws[emitter_of(word.x)];
    View view = frame.views[push.view_index];
    vec3 c;
    float r;
    particle_sphere(p, d, view, c, r);
    vec3 dir = pixel_ray(view, gl_FragCoord.xy);
    float h2 = sphere_half_chord2(dir, c, r);
    bool wood = WOOD && d.info.w != 0u;
    particle_texel(dir, c, r, h2, p.key, d, view, wood, BAND_LIMIT, out_albedo, out_surface, gl_FragDepth);
}
