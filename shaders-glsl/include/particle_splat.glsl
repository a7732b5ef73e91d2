// The body of particle_splat.comp and particle_list.comp: one invocation per particle slot
// and view (gl_GlobalInvocationID.x, .y), run after the simulation, before the G-buffer pass.
//
// With SPLAT (64-bit buffer atomics): a particle whose silhouette spans at most
// SPLAT_MAX_PIXELS pixels is tested against the view ray of each pixel centre in its box (the
// same ray–sphere test as the impostor's fragment shader), and the hit's distance along the
// ray, with the slot index below it, goes into that pixel's word by atomicMin: the nearest
// particle per pixel, whatever order the invocations ran in (ties: the lower slot). The
// tiles it touched are listed once for the resolve (particle_resolve.vert/.frag), which
// shades each covered pixel once. On a CPU rasterizer this is what makes a dense cloud
// cheap: thousands of hidden particles per pixel cost a test and a compare each, not a
// fragment shader run each (a shader that writes depth gets no early depth test).
// Every other particle — larger, crossing the near side, or every one without SPLAT — is
// appended to its (view, emitter) impostor list, drawn indirectly by particle.vert/.frag.
#include "frame.glsl"
#include "particle_draw.glsl"

layout(local_size_x = 64) in;

#if SPLAT
layout(set = 1, binding = 2, std430) buffer Vis { uint64_t vis[]; };
#endif
layout(set = 1, binding = 3, std430) buffer Lists { uint lists[]; };
struct DrawCommand { uint vertex_count; uint instance_count; uint first_vertex; uint first_instance; };
layout(set = 1, binding = 4, std430) buffer Draws { DrawCommand draws[]; };

#if SPLAT
// The pixel box (inclusive, clipped to the view) whose centres may see the sphere; false when
// it cannot be splatted (a corner of its bounds at or behind the eye plane, or too many pixels).
bool splat_box(vec3 c, float r, View view, out ivec4 box) {
    // The square around the silhouette circle: its projection holds the silhouette's.
    vec3 right, up;
    float half_size = silhouette_circle(c, r, right, up);
    float dist = length(c);
    vec2 lo = vec2(1e30), hi = vec2(-1e30);
    for (int k = 0; k < 4; k++) {
        vec2 s = vec2((k & 1) == 0 ? -1.0 : 1.0, (k & 2) == 0 ? -1.0 : 1.0);
        vec4 clip = view.view_proj * vec4(c + (s.x * right + s.y * up) * half_size, 1.0);
        if (clip.w <= 1e-6 * dist) return false;
        vec2 px = view.viewport.xy + (clip.xy / clip.w * 0.5 + 0.5) * view.viewport.zw;
        lo = min(lo, px);
        hi = max(hi, px);
    }
    // Pixel x's centre is x + 0.5: the first and last centres inside [lo, hi].
    ivec2 vlo = ivec2(view.viewport.xy);
    ivec2 vhi = min(vlo + ivec2(view.viewport.zw), ivec2(counts.zw)) - 1;
    ivec2 a = max(ivec2(ceil(max(lo, vec2(-1e6)) - 0.5)), vlo);
    ivec2 b = min(ivec2(floor(min(hi, vec2(1e6)) - 0.5)), vhi);
    box = ivec4(a, b);
    ivec2 size = max(b - a + 1, ivec2(0));
    return size.x * size.y <= SPLAT_MAX_PIXELS;
}

// Lists tile `t` for the resolve of this view once (a flag bit per view).
void mark_tile(uint t, uint view_index) {
    uint bit = 1u << view_index;
    uint at = tile_flags() + t;
    if ((lists[at] & bit) != 0u) return; // listed already: spare the atomic
    if ((atomicOr(lists[at], bit) & bit) != 0u) return;
    uint k = atomicAdd(draws[tile_draw(view_index)].instance_count, 1u);
    lists[tile_list(view_index) + k] = t;
}
#endif

void main() {
    uint i = gl_GlobalInvocationID.x;
    uint view_index = gl_GlobalInvocationID.y;
    if (i >= counts.x) return;
    ParticleSlot p = slots[i];
    uint e = emitter_of(i);
    EmitterDraw d = emitter_draws[e];
    View view = frame.views[view_index];
    vec3 c;
    float r;
    if (!particle_sphere(p, d, view, c, r)) return;
#if SPLAT
    ivec4 box;
    if (splat_box(c, r, view, box)) {
        // The ray through G-buffer position (x, y), unnormalized, is affine in x and y (the
        // inverse view-projection's w row does not depend on NDC x and y, so every point of
        // NDC depth 0.5 has the same w): u = u0 + x ux + y uy, for every particle alike.
        vec3 u0 = ray_towards(view, vec2(0.0));
        vec3 ux = ray_towards(view, vec2(view.viewport.z, 0.0)) - u0;
        vec3 uy = ray_towards(view, vec2(0.0, view.viewport.w)) - u0;
        ux /= view.viewport.z;
        uy /= view.viewport.w;
        bool any = false;
        for (int y = box.y; y <= box.w; y++) {
            vec3 row = u0 + (float(y) + 0.5) * uy;
            for (int x = box.x; x <= box.z; x++) {
                vec3 u = row + (float(x) + 0.5) * ux;
                float rs = inversesqrt(dot(u, u));
                float b = dot(u, c) * rs; // the centre's distance along the unit ray
                vec3 q = c - (b * rs) * u; // the centre's offset from the ray
                float h2 = r * r - dot(q, q);
                if (h2 < 0.0) continue;
                float t = b - sqrt(h2);
                uint64_t v = (uint64_t(floatBitsToUint(t)) << 32) | uint64_t(i);
                uint at = uint(y) * counts.z + uint(x);
                // Positive floats order as their bits. A nearer particle there already:
                // nothing to do (the words only ever decrease), which spares most atomics.
                if (v < vis[at]) atomicMin(vis[at], v);
                any = true;
            }
        }
        if (any) {
            for (int ty = box.y / SPLAT_TILE; ty <= box.w / SPLAT_TILE; ty++) {
                for (int tx = box.x / SPLAT_TILE; tx <= box.z / SPLAT_TILE; tx++) {
                    mark_tile(uint(ty) * splat_tiles_x() + uint(tx), view_index);
                }
            }
        }
        return;
    }
#endif
    uint k = atomicAdd(draws[impostor_draw(view_index, e)].instance_count, 1u);
    lists[impostor_list(view_index) + d.info.y + k] = i;
}
