#version 450
// Subpass 0 (geometry): writes base colour k_d (procedural wood where enabled) and the
// world normal with the material index into the G-buffer.
#include "frame.glsl"
#include "wood.glsl"

layout(set = 1, binding = 0, std140) uniform NodeBlock {
    mat4 model;
    vec4 normal_matrix[3];
    uvec4 info;
} node;

// Pipeline variant: procedural wood (1) or the material's base colour (0).
layout(constant_id = 0) const bool WOOD = false;

layout(location = 0) in vec3 in_world_normal;
layout(location = 1) in vec3 in_object_pos;

layout(location = 0) out vec4 out_albedo;
layout(location = 1) out vec4 out_normal;

void main() {
    uint index = min(node.info.x, uint(MAX_MATERIALS - 1));
    Material m = materials[index];
    vec3 kd = WOOD ? wood_color(in_object_pos, m) : m.base_color.rgb;
    // The cofactor matrix flips normals when det < 0; the winding flips too. Undo both so
    // the normal faces the side being seen. Interpolated normals are renormalized per pixel.
    bool mirrored = node.info.y != 0u;
    vec3 n = in_world_normal * (mirrored ? -1.0 : 1.0);
    n = n * inversesqrt(max(dot(n, n), 1e-30));
    if (gl_FrontFacing == mirrored) n = -n;
    out_albedo = vec4(kd, 1.0);
    out_normal = vec4(n, float(index));
}
