// Uniform blocks shared by every pass. Mirrors src/render/uniforms.rs (std140, offsets
// asserted there field by field); change both. MAX_VIEWS, MAX_LIGHTS, MAX_MATERIALS and the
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

struct Light {
    vec4 position;  // w = 0: xyz is the direction towards the light; w = 1: a point or spot light's position
    vec4 color;     // rgb: colour * intensity
    vec4 spot;      // xyz: a spot's unit axis, w: its cone's scale
    vec4 params;    // x: the falloff's nearest distance (0: no falloff), y: 1 / range (0: none), z: the cone's offset, w: 1 for a spot
};

layout(set = 0, binding = 0, std140) uniform FrameBlock {
    View views[MAX_VIEWS];
    Light lights[MAX_LIGHTS];
    vec4 ambient;           // rgb ambient light, w unused (the light count is LIGHT_COUNT)
    vec4 gooch;             // b, y, alpha, beta
    vec4 highlight;         // rgb Gooch highlight colour, w = highlight on (1) / off (0)
    vec4 contour;           // relative depth threshold, normal cos threshold, width px, unused
    vec4 contour_color;     // rgb line colour (the detector is a pipeline variant)
    vec4 background_top;    // linear rgb at the top row
    vec4 background_bottom; // linear rgb at the bottom row
    vec4 extent;            // width, height, 1/width, 1/height of the whole image (a tile's too)
    vec4 options;           // x: energy-normalized specular, y: a tile's first row in the image,
                            // z: absolute depth threshold
} frame;

struct Material {
    vec4 base_color;   // rgb k_d (linear), a: alpha (opacity)
    vec4 coeffs;       // ambient strength, specular strength, shininess, image texture index + 1 (0: none)
    vec4 wood_light;   // rgb, w = rings per unit radius
    vec4 wood_dark;    // rgb, w = ring wobble (noise amplitude, in rings)
    vec4 wood_params;  // x: noise frequency (per object-space unit), y: turbulence octaves, z: ring fall width
    vec4 emissive;     // rgb: emitted radiance (linear), added under every model; w: alpha cutoff (< 0: none)
};

layout(set = 0, binding = 1, std140) uniform MaterialBlock {
    Material materials[MAX_MATERIALS];
};

// The background gradient (linear) at G-buffer row `row` (a pixel centre, in the tile's rows:
// the full image's gradient, a tile's rows offset).
vec3 background_at(float row) {
    return mix(frame.background_top.rgb, frame.background_bottom.rgb, (row + frame.options.y) * frame.extent.w);
}

#endif
