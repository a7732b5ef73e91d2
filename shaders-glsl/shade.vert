#version 450
// Subpass 1's full-screen triangle, carrying each pixel's view ray: the camera-relative
// direction through the pixel, scaled to unit view depth, so the shaded point is
// eye + ray * z_view with z_view = 1 / w from the surface texel. The ray is affine in
// screen space and the triangle has w = 1, so interpolation gives it exactly: no inverse
// view-projection per pixel, and no depth read.
#include "frame.glsl"

layout(push_constant) uniform Push { uint view_index; } push;

layout(location = 0) out vec3 out_ray;

// A point on the view ray through `ndc`, relative to the eye, at NDC depth 0.5 (a finite
// depth for either depth convention; every point of one NDC depth has the same view depth).
vec3 towards(View view, vec2 ndc) {
    vec4 p = view.inv_view_proj * vec4(ndc, 0.5, 1.0);
    return p.xyz / p.w - view.eye.xyz;
}

void main() {
    vec2 ndc = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2) * 2.0 - 1.0;
    gl_Position = vec4(ndc, 0.0, 1.0);
    View view = frame.views[push.view_index];
    // Clip w is the view depth: in camera-relative space (eye at the origin) the matrix's w
    // row is the unit forward vector. Read from the matrix, it stays the camera's axis for a
    // tile of a larger image too, whose NDC centre is not on that axis.
    vec3 forward = vec3(view.view_proj[0][3], view.view_proj[1][3], view.view_proj[2][3]);
    vec3 d = towards(view, ndc);
    out_ray = d / dot(d, forward);
}
