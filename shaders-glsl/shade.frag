#version 450
// Subpass 1 (shading): reads this pixel's G-buffer through input attachments and applies the
// view's illumination model, writing linear HDR colour.
// Built three times (build.rs): as is, one sample per pixel; over MSAA's 4-sample G-buffer
// the deferred-MSAA edge mask — shade_ms_classify.frag marks each pixel whose four samples
// agree (agrees() below), then shade_ms.frag shades those once and the others once per
// sample, averaged in linear light with the covered fraction in alpha (premultiplied; the
// post pass puts the background behind — or, writing the output directly, this shader).
#include "frame.glsl"
#include "lighting.glsl"
#include "surface.glsl"
#include "albedo.glsl"
#include "material_texel.glsl"

#ifdef MSAA
layout(input_attachment_index = 0, set = 1, binding = 0) uniform subpassInputMS g_albedo;
layout(input_attachment_index = 1, set = 1, binding = 1) uniform subpassInputMS g_surface;
layout(input_attachment_index = 2, set = 1, binding = 2) uniform subpassInputMS g_material;
#else
layout(input_attachment_index = 0, set = 1, binding = 0) uniform subpassInput g_albedo;
layout(input_attachment_index = 1, set = 1, binding = 1) uniform usubpassInput g_surface;
layout(input_attachment_index = 2, set = 1, binding = 2) uniform subpassInput g_material;
#endif
// Some draw of the frame wrote the material texel (its material reads textures per texel).
layout(constant_id = SPEC_MATERIAL_TEXELS) const bool MATERIAL_TEXELS = false;

// The view ray scaled to unit view depth (shade.vert).
layout(location = 0) in vec3 in_ray;

layout(push_constant) uniform Push { uint view_index; } push;

// Pipeline variant: the illumination model (MODEL_BLINN_PHONG, MODEL_GOOCH, MODEL_PBR), or
// SHADE_PASSTHROUGH when subpass 0 lit per vertex and the G-buffer colour is final. A
// read-only depth test passes covered pixels only (depth beyond the cleared value) before
// the shader runs; the post pass fills the background, which costs a full-screen draw less.
// (MSAA: the test is against the 1-sample edge mask instead — a 4-sample depth cannot share a
// subpass with the 1-sample colour — which the classifier leaves cleared where no sample is
// covered.)
layout(constant_id = SPEC_SHADE_MODEL) const int MODEL = MODEL_BLINN_PHONG;
// Pipeline variant: the output image itself is the target (no post-process pass): the colour
// is clamped and a NaN or Inf shown as magenta here, as the post pass would.
layout(constant_id = SPEC_DIRECT) const bool DIRECT = false;

// Alpha 1 over the cleared alpha 0 tells the post pass this pixel is covered.
layout(location = 0) out vec4 out_color;
#ifdef MSAA
// The pixel's surface as one sample, for the post pass's contour detector (cleared to
// uncovered where no shading draw runs).
layout(location = 1) out uvec2 out_surface;
#endif

// The depth test (read-only) runs before the shader: culled pixels cost nothing. (MSAA: the
// edge mask's test; the classifying draw, shade_ms_classify.frag, writes that depth.)
#ifndef MSAA_CLASSIFY_DRAW
layout(early_fragment_tests) in;
#endif

// The direct pass's output (no post pass): clamped, a NaN or Inf shown as magenta.
vec3 direct_output(vec3 color) {
    if (any(isnan(color)) || any(isinf(color))) return vec3(1.0, 0.0, 1.0);
    return clamp(color, 0.0, 1.0);
}

// The normal's screen-space change for the PBR model's specular anti-aliasing (lighting.glsl's
// `Footprint`), taken in uniform control flow from the pixel's G-buffer normal `n` and 1/z
// `w`, across neighbours of the same surface only: one beyond a depth jump or uncovered
// contributes nothing.
Footprint normal_footprint(vec3 n, float w) {
    if (MODEL != MODEL_PBR || SPECULAR_AA == SPECULAR_AA_OFF) return Footprint(vec3(0.0), vec3(0.0));
    vec3 dx = dFdxFine(n), dy = dFdyFine(n);
    float wx = dFdxFine(w), wy = dFdyFine(w);
    // A normal turning faster than this a pixel is a crease or a rim, not one smooth patch.
    const float MAX_TURN2 = 0.25;
    bool sx = abs(wx) <= 0.05 * w && dot(dx, dx) <= MAX_TURN2, sy = abs(wy) <= 0.05 * w && dot(dy, dy) <= MAX_TURN2;
    return Footprint(sx ? dx : vec3(0.0), sy ? dy : vec3(0.0));
}

// The colour of one G-buffer sample seen along `ray` (scaled to unit view depth), its normal's
// change across the pixel `footprint`.
// `material`: the sample's material texel, read where MATERIAL_TEXELS.
vec3 shade(View view, vec3 ray, SURFACE_T surface, vec4 albedo, vec2 material, Footprint footprint) {
    // A covered pixel has w = 1/z_view > 0; the floor keeps a degenerate depth finite.
    vec3 pos = view.eye.xyz + ray / max(surface_w(surface), 1e-30);
    vec3 v = safe_normalize(-ray);
    vec3 n = surface_normal(surface);
    vec3 kd = albedo.rgb;
    Material m = materials[min(albedo_material(albedo), uint(MAX_MATERIALS - 1))];
    if (MATERIAL_TEXELS && material_reads_texels(m)) m = material_with_texel(m, material_texel_unpack(material), kd);
    return MODEL == SHADE_PASSTHROUGH ? kd : shade_model(MODEL, n, v, pos, kd, m, light_list(gl_FragCoord.xy, pos), footprint);
}

#ifdef MSAA
// The standard 4-sample locations (Vulkan spec, "Multisampling": standardSampleLocations),
// relative to the pixel's centre in pixels (framebuffer y down).
const vec2 SAMPLE_OFFSETS[4] = vec2[4](vec2(-0.125, -0.375), vec2(0.375, -0.125), vec2(-0.375, 0.125), vec2(0.125, 0.375));

// The edge mask: whether a sample shades as sample 0 does. Both uncovered, or the same
// material with depth, normal and base colour within thresholds: a pixel inside a surface whose
// four samples two triangles of one smooth mesh cover holds values that differ only by rounding
// (interpolation is continuous across a shared edge), and shading it once at the centre costs
// less than 1/255; anything else (a silhouette, a crease, another material) is an edge.
// The material texels `t` and `t0` are compared only where some draw wrote them: exactly
// (texel-varying metalness or emission makes an edge as a varying base colour does).
bool agrees(vec4 s, vec4 a, vec2 t, vec4 s0, vec4 a0, vec2 t0) {
    bool covered = surface_covered(surface_w(s)), covered0 = surface_covered(surface_w(s0));
    if (!covered || !covered0) return covered == covered0;
    return abs(s.z - s0.z) <= 1e-4 * s0.z && all(lessThanEqual(abs(s.xy - s0.xy), vec2(2e-4)))
        && albedo_material(a) == albedo_material(a0) && all(lessThanEqual(abs(a.rgb - a0.rgb), vec3(0.004)))
        && (!MATERIAL_TEXELS || t == t0);
}

// Which of the shading draws of the MSAA subpass (MSAA_SHADE_ONCE, MSAA_SHADE_SAMPLES; the
// first draw, MSAA_CLASSIFY, is its own module: build.rs's shade_ms_classify.frag). A CPU
// rasterizer runs both sides of a branch under its SIMD mask, so shading once and per sample
// are separate draws that an early depth test against the edge mask restricts to their pixels;
// a block of pixels none of which passes costs nothing.
layout(constant_id = SPEC_MSAA_STEP) const int STEP = MSAA_SHADE_ONCE;

// The four samples' texels (a constant-indexed loop: they stay in registers).
void load_samples(out SURFACE_T s[4], out vec4 a[4], out vec2 t[4]) {
    for (int i = 0; i < 4; i++) {
        s[i] = SURFACE_TEXEL(subpassLoad(g_surface, i));
        a[i] = subpassLoad(g_albedo, i);
        t[i] = MATERIAL_TEXELS ? subpassLoad(g_material, i).xy : vec2(0.0);
    }
}

void main() {
    View view = frame.views[push.view_index];
    SURFACE_T s[4];
    vec4 a[4];
    vec2 t[4];
    load_samples(s, a, t);
#ifdef MSAA_CLASSIFY_DRAW
    {
        // The edge mask (a 1-sample depth, cleared to MSAA_MASK_CLEAR = 0.5 where no sample is
        // covered: neither shading draw runs there): MSAA_MASK_SAME (0) or MSAA_MASK_EDGE (1),
        // src/shader_interface.rs. No colour is written (the pipeline's write mask is empty).
        bool same = true;
        for (int i = 1; i < 4; i++) same = same && agrees(s[i], a[i], t[i], s[0], a[0], t[0]);
        if (same && !surface_covered(surface_w(s[0]))) discard;
        gl_FragDepth = same ? 0.0 : 1.0;
        return;
    }
#endif
    Footprint footprint = normal_footprint(surface_normal(s[0]), surface_w(s[0]));
    if (STEP == MSAA_SHADE_ONCE) {
        // Inside a surface: one shading, at the pixel's centre.
        out_surface = surface_pack_single(surface_normal(s[0]), surface_w(s[0]));
        vec3 color = shade(view, in_ray, s[0], a[0], t[0], footprint);
        out_color = vec4(DIRECT ? direct_output(color) : color, 1.0);
        return;
    }
    // An edge: each covered sample shaded along its own ray (the ray's step per pixel from
    // its derivatives, taken before any branch); uncovered samples are background.
    vec3 ray_dx = dFdxFine(in_ray), ray_dy = dFdyFine(in_ray);
    vec3 sum = vec3(0.0);
    float covered = 0.0;
    // The contour detector's texel: the surface most samples hold (what a single sample at
    // the centre most likely hits), the nearer of two halves; background if it is most.
    int best = 0;
    float best_score = -1.0;
    for (int i = 0; i < 4; i++) {
        float votes = 0.0;
        for (int j = 0; j < 4; j++) votes += agrees(s[j], a[j], t[j], s[i], a[i], t[i]) ? 1.0 : 0.0;
        // w < 1/z_near keeps the tie-break below one vote.
        float score = votes + 0.5 * clamp(surface_w(s[i]) * view.depth.x, 0.0, 1.0);
        if (score > best_score) {
            best = i;
            best_score = score;
        }
        if (!surface_covered(surface_w(s[i]))) continue;
        vec3 ray = in_ray + SAMPLE_OFFSETS[i].x * ray_dx + SAMPLE_OFFSETS[i].y * ray_dy;
        sum += shade(view, ray, s[i], a[i], t[i], footprint);
        covered += 1.0;
    }
    out_surface = surface_pack_single(surface_normal(s[best]), surface_w(s[best]));
    // Direct: the background behind the uncovered samples here (no post pass to put it).
    out_color = DIRECT ? vec4(direct_output(0.25 * (sum + (4.0 - covered) * background_at(gl_FragCoord.y))), 1.0)
                       : vec4(0.25 * sum, 0.25 * covered);
}
#else
void main() {
    View view = frame.views[push.view_index];
    SURFACE_T surface = SURFACE_TEXEL(subpassLoad(g_surface));
    Footprint footprint = normal_footprint(surface_normal(surface), surface_w(surface));
    vec2 material = MATERIAL_TEXELS ? subpassLoad(g_material).xy : vec2(0.0);
    vec3 color = shade(view, in_ray, surface, subpassLoad(g_albedo), material, footprint);
    out_color = vec4(DIRECT ? direct_output(color) : color, 1.0);
}
#endif
