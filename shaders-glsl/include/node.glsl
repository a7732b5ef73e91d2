// The per-node uniform block (dynamic offset). Mirrors NodeUniform in src/render/uniforms.rs.
#ifndef NODE_GLSL
#define NODE_GLSL

layout(set = 1, binding = 0, std140) uniform NodeBlock {
    mat4 model;            // object → camera-relative world
    vec4 normal_matrix[3]; // cofactor of mat3(model), scaled: finite for zero and negative scale
    uvec4 info;            // x: material index, y: 1 when det(model) < 0
    vec4 eye_object;       // xyz: the eye in object space; w: 1 when the eye is outside the shape
} node;

mat3 cofactor_matrix() {
    return mat3(node.normal_matrix[0].xyz, node.normal_matrix[1].xyz, node.normal_matrix[2].xyz);
}

#endif
