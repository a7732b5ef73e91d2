// The per-node blocks: one std430 array element per draw, which the instanced draws index.
// Mirrors NodeUniform in src/render/uniforms.rs. A shader defines NODE_INDEX before including
// this file (gl_InstanceIndex in the vertex stages, which counts from the draw's first
// instance) and reads its node as `node`; fragment stages get what they need passed on flat.
#ifndef NODE_GLSL
#define NODE_GLSL

// 64 bytes, one cache line: the model matrix is affine (its fourth row is 0 0 0 1, not
// stored) and the material index shares a word with the flags.
struct Node {
    vec4 rows[3];          // object → camera-relative world: the model matrix's first three rows
    vec3 eye_object;       // the eye in object space
    uint bits;             // NODE_MATERIAL_MASK: material index; NODE_DET_NEGATIVE,
                           // NODE_CUBE_IN_FRONT, NODE_EYE_OUTSIDE (src/shader_interface.rs)
};

// Set 1 of the geometry layout; a layout that has it elsewhere defines NODE_SET first.
#ifndef NODE_SET
#define NODE_SET 1
#endif
layout(set = NODE_SET, binding = 0, std430) readonly buffer NodeBlock {
    Node nodes[];
};

#define node nodes[NODE_INDEX]

// The model matrix (object → camera-relative world).
mat4 node_model() {
    return transpose(mat4(node.rows[0], node.rows[1], node.rows[2], vec4(0.0, 0.0, 0.0, 1.0)));
}

// x: material index, y: 1 when det(model) < 0, z: 1 for a cube whose corners are all in
// front of the eye (analytic anti-aliasing).
uvec3 node_info() {
    uint b = node.bits;
    return uvec3(b & NODE_MATERIAL_MASK, (b & NODE_DET_NEGATIVE) != 0u ? 1u : 0u, (b & NODE_CUBE_IN_FRONT) != 0u ? 1u : 0u);
}

// xyz: the eye in object space; w: 1 when the eye is outside the shape.
vec4 node_eye_object() {
    return vec4(node.eye_object, (node.bits & NODE_EYE_OUTSIDE) != 0u ? 1.0 : 0.0);
}

// The normal matrix: the cofactor matrix of mat3(model) (the adjugate's transpose), which
// transforms normals as the inverse transpose does up to a positive factor times det's sign
// and stays finite for zero and negative scales. From the columns scaled to a largest entry
// of 1 (a positive factor: directions unchanged), so products of huge or tiny scales stay in
// f32 range. Computed here rather than stored: a node block 48 bytes smaller for the CPU to
// build and upload, for three cross products per vertex.
mat3 cofactor_matrix() {
    mat3 a = mat3(node_model());
    vec3 m = max(max(abs(a[0]), abs(a[1])), abs(a[2]));
    float biggest = max(max(m.x, m.y), m.z);
    if (biggest > 0.0 && !isinf(biggest)) a *= 1.0 / biggest;
    return mat3(cross(a[1], a[2]), cross(a[2], a[0]), cross(a[0], a[1]));
}

#endif
