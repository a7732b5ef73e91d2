// The G-buffer's base-colour target (RGBA8 sRGB, src/render/targets.rs ALBEDO_FORMAT): k_d in
// rgb, stored sRGB-encoded (8 bits where the eye needs them: the quantization step is below
// 0.5/255 of the final sRGB value at any lighting up to 1), and the material index in the
// linear alpha as index / 255 (MAX_MATERIALS ≤ 256).
#ifndef ALBEDO_GLSL
#define ALBEDO_GLSL

vec4 albedo_pack(vec3 kd, uint material) { return vec4(kd, float(material) / 255.0); }

uint albedo_material(vec4 texel) { return uint(texel.a * 255.0 + 0.5); }

#endif
