// Uniform blocks shared by every pass. Mirrors src/render/uniforms.rs (std140, offsets
// asserted there field by field); change both. MAX_VIEWS, FRAME_LIGHTS, MAX_MATERIALS and the
// MODEL_* ids are macros that build.rs defines from src/shader_interface.rs.
#ifndef FRAME_GLSL
#define FRAME_GLSL

struct View {
    mat4 view_proj;
    mat4 inv_view_proj;
    vec4 eye;       // xyz: camera position (world)
    vec4 viewport;  // x, y, width, height in pixels
    vec4 depth;     // near, far, reversed-Z (1) or standard (0), unused
};

struct ShadowLayer {
    mat4 view_proj; // camera-relative position -> the map's clip space (reversed depth)
    vec4 params;    // x: a texel's world size (at unit depth where perspective), y: perspective (1),
                    // z, w: unused
    vec4 light;     // w = 1: the light's camera-relative position; w = 0: the direction its light travels
    vec4 casters;   // the casters' footprint in the map's coordinates (min u, min v, max u, max v)
};

struct Light {
    vec4 position;  // w = 0: xyz is the direction towards the light; w = 1: a point or spot light's position
    vec4 color;     // rgb: colour * intensity, w: its shadow slot + 1 (shadow.glsl; 0: none)
    vec4 spot;      // xyz: a spot's unit axis, w: its cone's scale
    vec4 params;    // x: the falloff's nearest distance (0: no falloff), y: 1 / range (0: none), z: the cone's offset, w: 1 for a spot
};

layout(set = 0, binding = 0, std140) uniform FrameBlock {
    View views[MAX_VIEWS];
    Light lights[FRAME_LIGHTS];   // the scene's first lights (all of them without tiles)
    vec4 ambient;           // rgb ambient light, w unused (the light count is LIGHT_COUNT)
    vec4 gooch;             // b, y, alpha, beta
    vec4 highlight;         // rgb Gooch highlight colour, w = highlight on (1) / off (0)
    vec4 contour;           // relative depth threshold, normal cos threshold, width px, unused
    vec4 contour_color;     // rgb line colour (the detector is a pipeline variant)
    vec4 background_top;    // linear rgb at the top row
    vec4 background_bottom; // linear rgb at the bottom row
    vec4 extent;            // width, height, 1/width, 1/height of the whole image (a tile's too)
    vec4 options;           // x: energy-normalized specular, y: a tile's first row in the image,
                            // z: absolute depth threshold, w: tone mapping (1: PBR Neutral)
    vec4 pbr;               // x: the widened specular anti-aliasing's variance, y: energy
                            // compensation on (1), z: unused, w: the widening's bound
    vec4 light_tiles;       // tiles per row, per column; a depth z's slice: log2(z) * z + w
    vec4 light_lists;       // in light_lists: the global list's first and count, every light's
    vec4 brdf_albedo[BRDF_TABLE_SIZE * BRDF_TABLE_SIZE / 4]; // E(mu_o, alpha^2), row-major
    vec4 shadow;            // map size in texels, 1 / size, the normal offset in texels, unused
    vec4 shadow_splits;     // the view depth where each cascade ends
    vec4 shadow_lights[MAX_SHADOWED_LIGHTS]; // per shadow slot: first layer, layer count, cube (1), light index
    ShadowLayer shadow_layers[MAX_SHADOW_LAYERS];
    vec4 brdf_bias[BRDF_TABLE_SIZE * BRDF_TABLE_SIZE / 4]; // B(mu_o, alpha^2): the lobe's Schlick share
    vec4 fresnel_cosine[BRDF_TABLE_SIZE / 4]; // Q(mu_o): the Lambert part's Fresnel loss from everywhere
} frame;

struct Material {
    vec4 base_color;   // rgb k_d (linear), a: alpha (opacity)
    vec4 coeffs;       // ambient strength, specular strength, shininess, image texture index + 1 (0: none)
    vec4 wood_light;   // rgb, w = rings per unit radius
    vec4 wood_dark;    // rgb, w = ring wobble (noise amplitude, in rings)
    vec4 wood_params;  // x: noise frequency (per object-space unit), y: turbulence octaves, z: ring fall width
    vec4 emissive;     // rgb: emitted radiance (linear), added under every model; w: alpha cutoff (< 0: none)
    vec4 pbr;          // metallic, roughness, the dark wood rings' roughness, occlusion of indirect light
    vec4 maps;         // metallic-roughness, normal, occlusion, emissive texture index + 1 (0: none)
    vec4 map_params;   // normal scale, occlusion strength, MAP_SECOND_UV_* bits, MAP_FLAG_* bits
};

layout(set = 0, binding = 1, std140) uniform MaterialBlock {
    Material materials[MAX_MATERIALS];
};

// A scene colour (linear HDR) as the display receives it (linear, before the sRGB encoding):
// unchanged, or through Khronos PBR Neutral (Khronos Group, ToneMapping repository, 2024) where
// the frame asks for it (options.w = 1; such a frame always has a post pass, which applies it). The background gradient is illum's backdrop, not scene
// light, and does not pass through it. f64 twin: src/common/color.rs's `pbr_neutral`.
vec3 display_color(vec3 c) {
    if (frame.options.w == 0.0) return c;
    c = max(c, vec3(0.0));
    const float start = 0.8 - 0.04, desaturation = 0.15;
    float x = min(c.r, min(c.g, c.b));
    c -= x < 0.08 ? x - 6.25 * x * x : 0.04;
    float peak = max(c.r, max(c.g, c.b));
    if (peak < start) return c;
    const float d = 1.0 - start;
    float new_peak = 1.0 - d * d / (peak + d - start);
    c *= new_peak / peak;
    float g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
    return mix(c, vec3(new_peak), g);
}

// The background gradient (linear) at G-buffer row `row` (a pixel centre, in the tile's rows:
// the full image's gradient, a tile's rows offset).
vec3 background_at(float row) {
    return mix(frame.background_top.rgb, frame.background_bottom.rgb, (row + frame.options.y) * frame.extent.w);
}

// A pixel of the shading's premultiplied HDR output (alpha: its covered fraction) over the
// background at row `row`, its scene colour through `display_color`.
vec3 over_background(vec4 hdr, float row) {
    vec3 background = background_at(row);
    if (frame.options.w == 0.0 || hdr.a <= 0.0) return hdr.rgb + (1.0 - hdr.a) * background;
    return display_color(hdr.rgb / hdr.a) * hdr.a + (1.0 - hdr.a) * background;
}

#endif
