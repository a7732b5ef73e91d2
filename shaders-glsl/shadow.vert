#version 450
// The shadow pass: a node's depth in one layer of the shadow map array (the push constant's
// view index names the layer; src/render/shadow_fit.rs fits it). With SPHERE_CASTER
// (shadow_sphere.vert, build.rs) the sphere's tessellation (inscribed in the unit sphere) is
// grown to enclose it, and shadow_sphere.frag writes the exact sphere's depth.
#include "frame.glsl"

layout(location = 0) in vec3 in_position;

#define NODE_INDEX gl_InstanceIndex
#include "node.glsl"

layout(push_constant) uniform Push { uint view_index; } push;

#ifdef SPHERE_CASTER
layout(location = 0) out vec3 out_object_pos;
// The light in object space: its position (perspective layers) or the direction its light
// travels (w = 0); and object space -> the layer's clip space.
layout(location = 1) flat out vec4 out_light_object;
layout(location = 2) flat out mat4 out_object_to_clip;

// Enough to enclose the unit sphere for the coarsest tessellation a sphere gets.
const float SPHERE_GROWTH = 1.25;
#endif

void main() {
    ShadowLayer layer = frame.shadow_layers[push.view_index];
    mat4 model = node_model();
#ifdef SPHERE_CASTER
    vec3 p = in_position * SPHERE_GROWTH;
    out_object_pos = p;
    mat3 inverse_linear = inverse(mat3(model));
    vec4 light = layer.light;
    out_light_object = light.w != 0.0 ? vec4(inverse_linear * (light.xyz - model[3].xyz), 1.0) : vec4(inverse_linear * light.xyz, 0.0);
    out_object_to_clip = layer.view_proj * model;
#else
    vec3 p = in_position;
#endif
    gl_Position = layer.view_proj * model * vec4(p, 1.0);
}
