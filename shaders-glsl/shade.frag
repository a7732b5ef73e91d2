#version 450
// Subpass 1 (shading): reads this pixel's G-buffer through input attachments and applies the
// view's illumination model, writing linear HDR colour.
#include "frame.glsl"
#include "lighting.glsl"
#include "surface.glsl"
#include "albedo.glsl"

layout(input_attachment_index = 0, set = 1, binding = 0) uniform subpassInput g_albedo;
layout(input_attachment_index = 1, set = 1, binding = 1) uniform usubpassInput g_surface;

// The view ray scaled to unit view depth (shade.vert).
layout(location = 0) in vec3 in_ray;

layout(push_constant) uniform Push { uint view_index; } push;

// Pipeline variant: the illumination model (MODEL_BLINN_PHONG or MODEL_GOOCH), or
// SHADE_PASSTHROUGH when subpass 0 lit per vertex and the G-buffer colour is final. A
// read-only depth test passes covered pixels only (depth beyond the cleared value) before
// the shader runs; the post pass fills the background, which costs a full-screen draw less.
layout(constant_id = SPEC_SHADE_MODEL) const int MODEL = MODEL_BLINN_PHONG;
// Pipeline variant: the output image itself is the target (no post-process pass): the colour
// is clamped and a NaN or Inf shown as magenta here, as the post pass would.
layout(constant_id = SPEC_DIRECT) const bool DIRECT = false;

// Alpha 1 over the cleared alpha 0 tells the post pass this pixel is covered.
layout(location = 0) out vec4 out_color;

// The depth test (read-only) runs before the shader: culled pixels cost nothing.
layout(early_fragment_tests) in;

void main() {
    View view = frame.views[push.view_index];
    uvec2 surface = subpassLoad(g_surface).xy;
    // A covered pixel has w = 1/z_view > 0; the floor keeps a degenerate depth finite.
    vec3 pos = view.eye.xyz + in_ray / max(surface_w(surface), 1e-30);
    vec3 v = safe_normalize(-in_ray);
    vec3 n = surface_normal(surface);
    vec4 albedo = subpassLoad(g_albedo);
    vec3 kd = albedo.rgb;
    Material m = materials[min(albedo_material(albedo), uint(MAX_MATERIALS - 1))];
    vec3 color = MODEL == SHADE_PASSTHROUGH ? kd : (MODEL == MODEL_GOOCH ? gooch(n, v, pos, kd) : blinn_phong(n, v, pos, kd, m));
    if (DIRECT) {
        if (any(isnan(color)) || any(isinf(color))) color = vec3(1.0, 0.0, 1.0);
        color = clamp(color, 0.0, 1.0);
    }
    out_color = vec4(color, 1.0);
}
