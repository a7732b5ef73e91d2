#version 450
// Subpass 1, after the shading (analytic anti-aliasing): a pixel an analytic shape's exact
// outline covers in part. gbuffer.frag left it to the surface behind, which the shading
// subpass has shaded (or the background drawn); this shades the shape at the covered part's
// centre — forward, with the same material, wood and illumination model — and blends it over
// with alpha = the covered fraction (in linear light: the targets are sRGB or float).
#include "frame.glsl"
#include "lighting.glsl"
#include "wood.glsl"
#include "coverage.glsl"
#include "sphere.glsl"

layout(location = 0) in vec3 in_object_pos;
layout(location = 1) flat in uint in_node;
// The eye in object space (node_eye_object()), passed flat: the quad's helper lanes, whose
// values the derivatives take, may not read a storage buffer on a CPU rasterizer.
layout(location = 2) flat in vec4 in_eye_object;

#define NODE_INDEX in_node
#include "node.glsl"

layout(constant_id = SPEC_COVERAGE) const int COVERAGE = COVERAGE_SPHERE;
layout(constant_id = SPEC_WOOD) const bool WOOD = false;
layout(constant_id = SPEC_BAND_LIMIT) const bool BAND_LIMIT = false;
layout(constant_id = SPEC_VERTEX_MODEL) const int MODEL = MODEL_BLINN_PHONG;
// Writing the output image (no post pass): clamped, a NaN or Inf as magenta, as shade.frag.
layout(constant_id = SPEC_FRINGE_DIRECT) const bool DIRECT = false;

layout(push_constant) uniform Push { uint view_index; } push;

layout(location = 0) out vec4 out_color;

void main() {
    View view = frame.views[push.view_index];
    vec3 q = in_object_pos;
    // Everything below runs in uniform control flow: the derivatives need the whole quad.
    vec2 centre;
    float coverage = COVERAGE == COVERAGE_SPHERE ? sphere_coverage(q, in_eye_object.xyz, centre)
                   : (COVERAGE == COVERAGE_CUBE ? cube_coverage(q, in_eye_object.xyz, centre) : plane_coverage(q, centre));
    // The band's plane is affine in the pixel: the covered part's centre is a step along it.
    vec3 at = q + dFdxFine(q) * centre.x + dFdyFine(q) * centre.y;
    vec3 object_point;
    vec3 object_normal;
    if (COVERAGE == COVERAGE_SPHERE) {
        object_point = sphere_point(at, in_eye_object);
        object_normal = object_point;
    } else if (COVERAGE == COVERAGE_CUBE) {
        object_point = cube_point(at, in_eye_object.xyz, object_normal);
    } else {
        object_point = vec3(clamp(at.x, -0.5, 0.5), 0.0, clamp(at.z, -0.5, 0.5));
        object_normal = vec3(0.0, 1.0, 0.0);
    }
    float footprint = 0.0;
    if (WOOD && BAND_LIMIT) footprint = max(length(dFdx(object_point)), length(dFdy(object_point)));
    // The last derivative is taken: wholly covered pixels are the G-buffer's (FRINGE_FULL sits
    // above its GBUFFER_FULL), uncovered ones nobody's. (A GPU skips the shading below for
    // them; a CPU rasterizer runs it under the SIMD mask anyway, so the bands stay thin.)
    if (coverage <= 0.0 || coverage >= FRINGE_FULL) discard;
    Material m = materials[min(node_info().x, uint(MAX_MATERIALS - 1))];
    vec3 kd = WOOD ? wood_color(object_point, m, BAND_LIMIT ? max(footprint, 1e-30) : 0.0) : m.base_color.rgb;
    // The cofactor matrix flips normals where det < 0: undone by the mirrored flag.
    vec3 n = safe_normalize(cofactor_matrix() * object_normal) * (node_info().y != 0u ? -1.0 : 1.0);
    vec3 pos = (node_model() * vec4(object_point, 1.0)).xyz;
    // The depth test at the shaded point (the band's own plane is only near it: a cube's
    // rectangle stands at its centre).
    vec4 clip = view.view_proj * vec4(pos, 1.0);
    gl_FragDepth = clip.z / clip.w;
    vec3 v = safe_normalize(view.eye.xyz - pos);
    // A plane is seen from either side; a sphere's and a cube's outward normal stays (at its silhouette it
    // is at right angles to v, where a flip would light the wrong side).
    if (COVERAGE == COVERAGE_PLANE && dot(n, v) < 0.0) n = -n;
    vec3 color = shade_model(MODEL, n, v, pos, kd, m, light_list(gl_FragCoord.xy, pos), Footprint(vec3(0.0), vec3(0.0)));
    if (DIRECT) {
        if (any(isnan(color)) || any(isinf(color))) color = vec3(1.0, 0.0, 1.0);
        color = clamp(color, 0.0, 1.0);
    }
    out_color = vec4(color, coverage);
}
