// The G-buffer's surface target (RG32UI), written by subpass 0 and read by the shading
// subpass and the post pass. Mirrors src/render/targets.rs (SURFACE_FORMAT).
//   x: the unit world normal, octahedral-encoded as two snorm16 (angular error < 5e-5 rad)
//   y: w = 1 / z_view as f32 bits, from the depth value (so it has the depth buffer's
//      precision, standard or reversed); 0 where no surface was drawn (the cleared value)
// One texel holds everything the contour detector needs of a neighbour: one fetch, not two.
#ifndef SURFACE_GLSL
#define SURFACE_GLSL
#include "octahedral.glsl"

uvec2 surface_pack(vec3 n, float w) { return uvec2(packSnorm2x16(oct_encode(n)), floatBitsToUint(w)); }

vec3 surface_normal(uvec2 s) { return oct_decode(unpackSnorm2x16(s.x)); }

float surface_w(uvec2 s) { return uintBitsToFloat(s.y); }

// A drawn surface has w = 1/z > 0; the cleared texel reads 0.
bool surface_covered(float w) { return w > 0.0; }

#endif
