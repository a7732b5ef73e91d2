#version 450
// Subpass 0 (geometry): transforms a mesh node into the G-buffer.
#include "frame.glsl"
#include "lighting.glsl"
#include "wood.glsl"

// Pipeline variant: per-vertex (Gouraud) lighting, the bench's weaker method. Per-pixel
// lighting (the default) happens in the shading subpass instead.
layout(constant_id = SPEC_WOOD) const bool WOOD = false;
layout(constant_id = SPEC_PER_VERTEX) const bool PER_VERTEX = false;
layout(constant_id = SPEC_VERTEX_MODEL) const int VERTEX_MODEL = MODEL_BLINN_PHONG;

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
// Texture coordinates (vertex binding 1) in the textured variant; the position's x, y otherwise,
// never used then.
layout(location = 2) in vec2 in_uv;
// The vertex colour (binding 1, glTF's COLOR_0; white where a mesh has coordinates only) in the
// textured variant; the position's bytes otherwise, never used then.
layout(location = 3) in vec4 in_color;
// The second texture coordinates and the tangent (xyz, the bitangent's sign in w; zero: none),
// binding 1 in the textured variant; the position's bytes otherwise, never used then.
layout(location = 4) in vec2 in_uv2;
layout(location = 5) in vec4 in_tangent;
layout(constant_id = SPEC_TEXTURED) const bool TEXTURED = false;

#define NODE_INDEX gl_InstanceIndex
#include "node.glsl"

layout(push_constant) uniform Push { uint view_index; } push;

layout(location = 0) out vec3 out_world_normal;
layout(location = 1) out vec3 out_object_pos;
layout(location = 2) out vec3 out_lit;
// The node's view-depth plane in object space: view depth = dot(xyz, p) + w for an object
// point p (clip w is the view depth, and the matrix's w row is the unit forward vector in
// camera-relative space). Constant per draw; the analytic sphere variant reads it per pixel.
layout(location = 3) flat out vec4 out_depth_plane;
layout(location = 4) out vec2 out_uv;
// What the fragment stage needs of the node block, passed on flat: a per-triangle constant
// there, where an indexed storage-buffer read would be a gather on every pixel of a CPU
// rasterizer's SIMD lanes. x: material index, y: mirrored, z: a cube's outline may be
// anti-aliased (all its corners in front of the eye); the eye in object space; the
// cofactor matrix's columns (the analytic sphere's normal).
layout(location = 5) flat out uvec3 out_info;
layout(location = 6) flat out vec4 out_eye_object;
layout(location = 7) flat out vec3 out_cofactor[3];
layout(location = 10) out vec4 out_color;
layout(location = 11) out vec2 out_uv2;
// The tangent in camera-relative world space (the model matrix's, as directions are, made unit
// at the vertex: the normal is unit, and the node's scale must not weigh the texel's x and y
// against its z), and the bitangent's sign (gbuffer.frag makes the bitangent per pixel, as
// MikkTSpace asks).
layout(location = 12) out vec4 out_tangent;

void main() {
    vec4 world = node_model() * vec4(in_position, 1.0);
    mat3 cofactor = cofactor_matrix();
    out_world_normal = cofactor * in_normal;
    out_object_pos = in_position;
    out_uv = in_uv;
    out_color = in_color;
    out_uv2 = TEXTURED ? in_uv2 : vec2(0.0);
    vec3 tangent = mat3(node_model()) * in_tangent.xyz;
    out_tangent = TEXTURED ? vec4(tangent * inversesqrt(max(dot(tangent, tangent), 1e-30)), in_tangent.w) : vec4(0.0);
    out_info = node_info().xyz;
    out_eye_object = node_eye_object();
    out_cofactor = vec3[3](cofactor[0], cofactor[1], cofactor[2]);
    View view = frame.views[push.view_index];
    gl_Position = view.view_proj * world;
    vec4 w_row = vec4(view.view_proj[0][3], view.view_proj[1][3], view.view_proj[2][3], view.view_proj[3][3]);
    out_depth_plane = vec4(transpose(mat3(node_model())) * w_row.xyz, dot(w_row, node_model()[3]));
    out_lit = vec3(0.0);
    if (PER_VERTEX) {
        Material m = materials[min(node_info().x, uint(MAX_MATERIALS - 1))];
        vec3 kd = WOOD ? wood_color(in_position, m, 0.0) : m.base_color.rgb;
        vec3 n = safe_normalize(out_world_normal * (node_info().y != 0u ? -1.0 : 1.0));
        vec3 v = safe_normalize(view.eye.xyz - world.xyz);
        if (dot(n, v) < 0.0) n = -n; // two-sided, decided per vertex
        out_lit = shade_model(VERTEX_MODEL, n, v, world.xyz, kd, m, every_light(), Footprint(vec3(0.0), vec3(0.0)));
    }
}
