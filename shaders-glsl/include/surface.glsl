// The G-buffer's surface target, written by subpass 0 and read by the shading subpass and the
// post pass. Mirrors src/render/targets.rs (SURFACE_FORMAT, SURFACE_MS_FORMAT).
// Single-sample (RG32UI):
//   x: the unit world normal, octahedral-encoded as two snorm16 (angular error < 5e-5 rad)
//   y: w = 1 / z_view as f32 bits, from the depth value (so it has the depth buffer's
//      precision, standard or reversed); 0 where no surface was drawn (the cleared value)
// Multisampled (SURFACE_FLOAT, RGBA32F: drivers need not multisample integer colour targets,
// lavapipe does not): xy the octahedral normal as f32, z w, a unused. It lives only inside the
// G-buffer pass; the shading subpass writes sample 0 as the single-sample texel for the post
// pass.
// One texel holds everything the contour detector needs of a neighbour: one fetch, not two.
// SURFACE_T is the texel's type; SURFACE_TEXEL(v) takes it from a load or fetch's vec4/uvec4.
#ifndef SURFACE_GLSL
#define SURFACE_GLSL
#include "octahedral.glsl"

// The single-sample texel, whichever the layout: MSAA's shading subpass writes it for the post
// pass's contour detector.
uvec2 surface_pack_single(vec3 n, float w) { return uvec2(packSnorm2x16(oct_encode(n)), floatBitsToUint(w)); }

#ifdef SURFACE_FLOAT
#define SURFACE_T vec4
#define SURFACE_TEXEL(v) (v)

SURFACE_T surface_pack(vec3 n, float w) { return vec4(oct_encode(n), w, 0.0); }

vec3 surface_normal(SURFACE_T s) { return oct_decode(s.xy); }

float surface_w(SURFACE_T s) { return s.z; }
#else
#define SURFACE_T uvec2
#define SURFACE_TEXEL(v) ((v).xy)

SURFACE_T surface_pack(vec3 n, float w) { return surface_pack_single(n, w); }

vec3 surface_normal(SURFACE_T s) { return oct_decode(unpackSnorm2x16(s.x)); }

float surface_w(SURFACE_T s) { return uintBitsToFloat(s.y); }
#endif

// A drawn surface has w = 1/z > 0; the cleared texel reads 0.
bool surface_covered(float w) { return w > 0.0; }

#endif
