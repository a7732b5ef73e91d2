// Depth conventions. Mirrors inverse_view_z in src/scene/camera.rs.
#ifndef DEPTH_GLSL
#define DEPTH_GLSL

// 1 / z_view: affine in depth, so linear in screen space across any plane.
// reversed-Z: z = n f / (n + d (f - n)); standard: z = n f / (f - d (f - n)).
float inverse_view_z(float d, float n, float f, bool reversed) {
    return reversed ? (n + d * (f - n)) / (n * f) : (f - d * (f - n)) / (n * f);
}

#endif
