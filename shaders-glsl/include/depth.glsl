// Depth conventions. Mirrors src/render/contour.rs docs and src/reference/contour.rs.
#ifndef DEPTH_GLSL
#define DEPTH_GLSL

// True when depth d belongs to a surface (not the cleared background).
bool covered(float d, bool reversed) { return reversed ? d > 0.0 : d < 1.0; }

// 1 / z_view: affine in depth, so linear in screen space across any plane.
// reversed-Z: z = n f / (n + d (f - n)); standard: z = n f / (f - d (f - n)).
float inverse_view_z(float d, float n, float f, bool reversed) {
    return reversed ? (n + d * (f - n)) / (n * f) : (f - d * (f - n)) / (n * f);
}

#endif
