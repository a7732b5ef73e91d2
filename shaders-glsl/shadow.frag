#version 450
// The shadow pass's fragments: depth only (the rasterized depth, biased); compiled with
// SPHERE_CASTER (shadow_sphere.frag, build.rs) for sphere nodes: the exact surface's depth,
// where the light's ray through the pixel meets it (src/reference/raycast.rs intersects the
// same sphere). Apart, since a shader that writes gl_FragDepth must write it everywhere.
#include "frame.glsl"

#ifdef SPHERE_CASTER
layout(location = 0) in vec3 in_object_pos;
layout(location = 1) flat in vec4 in_light_object;
layout(location = 2) flat in mat4 in_object_to_clip;
#endif

void main() {
#ifdef SPHERE_CASTER
    vec3 o = in_object_pos;
    vec3 d = in_light_object.w != 0.0 ? o - in_light_object.xyz : in_light_object.xyz;
    d *= inversesqrt(max(dot(d, d), 1e-30));
    float b = dot(o, d);
    float disc = b * b - (dot(o, o) - 1.0);
    if (disc < 0.0) discard;
    // The point nearest the light (d points away from it).
    vec3 p = o + (-b - sqrt(disc)) * d;
    vec4 clip = in_object_to_clip * vec4(p, 1.0);
    gl_FragDepth = clip.z / clip.w;
#endif
}
