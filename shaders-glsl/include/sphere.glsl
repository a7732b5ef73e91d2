// The exact unit sphere of a generated sphere node (object space), shared by the G-buffer's
// analytic sphere variant and the analytic anti-aliasing's fringe.
#ifndef SPHERE_GLSL
#define SPHERE_GLSL

// The exact sphere point on the view ray from `eye` (xyz; w = 1 when the eye is outside)
// through q. Solved from q, not from the eye, so every term is O(1) in float. A ray that
// misses (a fringe pixel outside the silhouette) gets the sphere's point nearest to it.
vec3 sphere_point(vec3 q, vec4 eye) {
    vec3 d = q - eye.xyz;
    d *= inversesqrt(max(dot(d, d), 1e-30));
    float b = dot(q, d);
    float c = dot(q, q) - 1.0;
    float root = sqrt(max(b * b - c, 0.0));
    // Eye outside: the front surface, towards the eye; inside: the far surface.
    float s = eye.w != 0.0 ? -b - root : -b + root;
    vec3 p = q + s * d;
    return p * inversesqrt(max(dot(p, p), 1e-30));
}

#endif
