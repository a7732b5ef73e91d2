#version 450
// The pick pass (render/pick.rs): a node's vertices placed exactly as gbuffer.vert places
// them, with nothing else computed (the pass needs coverage and depth only).
#include "frame.glsl"

layout(location = 0) in vec3 in_position;

#define NODE_INDEX gl_InstanceIndex
#include "node.glsl"

layout(push_constant) uniform Push { uint view_index; uint id; } push;

void main() {
    gl_Position = frame.views[push.view_index].view_proj * (node_model() * vec4(in_position, 1.0));
}
