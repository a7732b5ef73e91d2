#version 450
// The pick pass (render/pick.rs): writes which draw covers the one pixel under the cursor.

// view_index as pick.vert reads it; id: the draw's index + 1 (0 is "nothing").
layout(push_constant) uniform Push { uint view_index; uint id; } push;

layout(location = 0) out uint out_id;

void main() {
    out_id = push.id;
}
