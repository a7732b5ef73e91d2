#version 450
// Subpass 0 (geometry): transforms a mesh node into the G-buffer.
#include "frame.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

layout(set = 1, binding = 0, std140) uniform NodeBlock {
    mat4 model;
    vec4 normal_matrix[3]; // cofactor of mat3(model): finite for zero and negative scale
    uvec4 info;            // x: material index, y: 1 when det(model) < 0
} node;

layout(push_constant) uniform Push { uint view_index; } push;

layout(location = 0) out vec3 out_world_normal;
layout(location = 1) out vec3 out_object_pos;

void main() {
    vec4 world = node.model * vec4(in_position, 1.0);
    mat3 cof = mat3(node.normal_matrix[0].xyz, node.normal_matrix[1].xyz, node.normal_matrix[2].xyz);
    out_world_normal = cof * in_normal;
    out_object_pos = in_position;
    gl_Position = frame.views[push.view_index].view_proj * world;
}
