// The per-node blocks: one std430 array element per draw, which the instanced draws index.
// Mirrors NodeUniform in src/render/uniforms.rs. A shader defines NODE_INDEX before including
// this file (gl_InstanceIndex in the vertex stages, which counts from the draw's first
// instance) and reads its node as `node`; fragment stages get what they need passed on flat.
#ifndef NODE_GLSL
#define NODE_GLSL

struct Node {
    mat4 model;            // object → camera-relative world
    vec4 normal_matrix[3]; // cofactor of mat3(model), scaled: finite for zero and negative scale
    uvec4 info;            // x: material index, y: 1 when det(model) < 0, z: a cube whose
                           // corners are all in front of the eye (analytic anti-aliasing)
    vec4 eye_object;       // xyz: the eye in object space; w: 1 when the eye is outside the shape
};

layout(set = 1, binding = 0, std430) readonly buffer NodeBlock {
    Node nodes[];
};

#define node nodes[NODE_INDEX]

mat3 cofactor_matrix() {
    return mat3(node.normal_matrix[0].xyz, node.normal_matrix[1].xyz, node.normal_matrix[2].xyz);
}

#endif
