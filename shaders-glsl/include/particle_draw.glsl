// What the particle drawing stages read (set 1): the particle slots the compute shader wrote,
// the per-emitter draw data, and the geometry every path shares (the drawn sphere, the ray
// through a pixel). Mirrors src/render/particle_data.rs. Bindings 2–4 (the splat's per-pixel
// nearest particle, its lists and indirect draws) are declared by the shaders that use them,
// each with the access it needs.
#ifndef PARTICLE_DRAW_GLSL
#define PARTICLE_DRAW_GLSL

struct ParticleSlot {
    vec3 position; // relative to the simulation origin
    uint key;      // emission index; 0xFFFFFFFF: empty
    vec3 velocity;
    uint birth;
};

struct EmitterDraw {
    vec4 offset_radius; // xyz: simulation origin relative to the eye; w: particle radius
    uvec4 info;         // x: material index, y: first slot, z: slots, w: wooden (1) or not (0)
};

layout(set = 1, binding = 0, std430) readonly buffer Slots { ParticleSlot slots[]; };
layout(set = 1, binding = 1, std140) uniform DrawBlock {
    vec4 pixel;   // x: focal length in G-buffer pixels; y: the smallest drawn radius in pixels
    uvec4 counts; // x: slots of every emitter, y: emitters, z, w: G-buffer width and height
    EmitterDraw emitter_draws[MAX_EMITTERS];
};

// list_base: where this draw's particle (or tile) indices start in the splat's lists.
layout(push_constant) uniform Push { uint view_index; uint emitter; uint list_base; } push;

// Square tiles of the G-buffer the splat resolves (index = row * tiles_x + column).
uint splat_tiles_x() { return (counts.z + SPLAT_TILE - 1u) / SPLAT_TILE; }
uint splat_tiles() { return splat_tiles_x() * ((counts.w + SPLAT_TILE - 1u) / SPLAT_TILE); }

// Where the lists binding's parts start: particles drawn as impostors (per view, each emitter
// at its first slot), tiles to resolve (per view), then a flag word per tile (a bit per view).
uint impostor_list(uint view_index) { return view_index * counts.x; }
uint tile_list(uint view_index) { return MAX_VIEWS * counts.x + view_index * splat_tiles(); }
uint tile_flags() { return MAX_VIEWS * counts.x + MAX_VIEWS * splat_tiles(); }

// Indirect draws: one per (view, emitter) of impostors, then one per view of tiles.
uint impostor_draw(uint view_index, uint emitter) { return view_index * MAX_EMITTERS + emitter; }
uint tile_draw(uint view_index) { return MAX_VIEWS * MAX_EMITTERS + view_index; }

// The emitter whose slots hold `slot`.
uint emitter_of(uint slot) {
    uint e = 0u;
    for (uint i = 1u; i < counts.y; i++) {
        if (slot >= emitter_draws[i].info.y) e = i;
    }
    return e;
}

// The sphere drawn for particle `p` (camera-relative centre `c`, radius `r`); false where
// nothing is drawn: an empty slot, or the camera inside or in front of the sphere's centre.
// A particle smaller than the smallest drawn radius (in pixels) is drawn at that radius, so
// it always covers a pixel centre: it never blinks in and out as it moves (it is larger on
// screen than it is; see README).
bool particle_sphere(ParticleSlot p, EmitterDraw d, View view, out vec3 c, out float r) {
    c = p.position + d.offset_radius.xyz;
    // View depth: the view-projection's w row is the unit forward vector (camera-relative).
    float depth = view.view_proj[0][3] * c.x + view.view_proj[1][3] * c.y + view.view_proj[2][3] * c.z + view.view_proj[3][3];
    r = max(d.offset_radius.w, pixel.y * max(depth, 0.0) / pixel.x);
    return p.key != 0xFFFFFFFFu && length(c) > r * 1.0001 && depth > 0.0;
}

// A camera-relative point on the view ray through G-buffer position `xy` (a pixel centre is
// at .5) of `view`, at NDC depth 0.5.
vec3 ray_towards(View view, vec2 xy) {
    vec2 ndc = (xy - view.viewport.xy) / view.viewport.zw * 2.0 - 1.0;
    vec4 p = view.inv_view_proj * vec4(ndc, 0.5, 1.0);
    return p.xyz / p.w - view.eye.xyz;
}

// The plane through the sphere's centre (camera-relative `c`, radius `r`) perpendicular to the
// view ray, where the silhouette cone's section is a circle of radius r d / sqrt(d² − r²):
// two unit axes in it and that radius.
float silhouette_circle(vec3 c, float r, out vec3 right, out vec3 up) {
    float dist = length(c);
    vec3 dir = c / dist;
    vec3 helper = abs(dir.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    right = normalize(cross(helper, dir));
    up = cross(dir, right);
    return r * dist * inversesqrt(dist * dist - r * r);
}

// The unit camera-relative ray through G-buffer position `xy` of `view`.
vec3 pixel_ray(View view, vec2 xy) {
    return normalize(ray_towards(view, xy));
}

#endif
