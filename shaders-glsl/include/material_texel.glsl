// The G-buffer's material texel (R32G32_SFLOAT, src/render/targets.rs MATERIAL_FORMAT): what a
// pixel's material textures say of its metalness, roughness, occlusion and emission, written by
// the draws whose material has such textures (SPEC_MATERIAL_TEXELS) and read by the shading
// subpass for those materials only (`material_reads_texels`). Each channel holds an integer
// under 2^24, exact in f32: x = roughness (10 bits) + 1024 (metalness (7 bits) + 128 occlusion
// (7 bits)); y = the emission's sRGB bytes, r + 256 (g + 256 b). Mirrors
// src/reference/texture.rs's `MaterialTexel::quantized`.
#ifndef MATERIAL_TEXEL_GLSL
#define MATERIAL_TEXEL_GLSL

struct MaterialTexel {
    float metallic;
    float roughness;
    float occlusion;
    // Linear, multiplying the material's emissive factor.
    vec3 emission;
};

float texel_srgb_encode(float c) {
    c = clamp(c, 0.0, 1.0);
    return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

float texel_srgb_decode(float c) {
    return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
}

vec2 material_texel_pack(MaterialTexel t) {
    uint r = uint(clamp(t.roughness, 0.0, 1.0) * 1023.0 + 0.5);
    uint m = uint(clamp(t.metallic, 0.0, 1.0) * 127.0 + 0.5);
    uint o = uint(clamp(t.occlusion, 0.0, 1.0) * 127.0 + 0.5);
    uvec3 e = uvec3(vec3(texel_srgb_encode(t.emission.r), texel_srgb_encode(t.emission.g), texel_srgb_encode(t.emission.b)) * 255.0 + 0.5);
    return vec2(float(r + 1024u * (m + 128u * o)), float(e.r + 256u * (e.g + 256u * e.b)));
}

MaterialTexel material_texel_unpack(vec2 v) {
    uint x = uint(v.x), y = uint(v.y);
    vec3 e = vec3(float(y & 255u), float((y >> 8) & 255u), float(y >> 16)) / 255.0;
    return MaterialTexel(float((x >> 10) & 127u) / 127.0, float(x & 1023u) / 1023.0, float(x >> 17) / 127.0,
                         vec3(texel_srgb_decode(e.r), texel_srgb_decode(e.g), texel_srgb_decode(e.b)));
}

// Whether material `m` reads its texel (a metallic-roughness, occlusion or emissive texture).
bool material_reads_texels(Material m) {
    return m.maps.x > 0.0 || m.maps.z > 0.0 || m.maps.w > 0.0;
}

// `m` with its texel's values: metalness and roughness replaced, the ambient strength times
// the occlusion (and the occlusion kept for an environment's light), the emission times the texel's; and where a metallic-roughness texture gives
// Blinn-Phong and Gooch their parameters (MAP_FLAG_BLINN_PHONG_PER_TEXEL), the specular strength
// and shininess from them and the pixel's base colour `kd` (src/scene/gltf/material.rs's
// `blinn_phong`: s = 2 / α² − 2 with α = roughness², k_s = F0 (s + 8) / 8).
Material material_with_texel(Material m, MaterialTexel t, vec3 kd) {
    m.pbr = vec4(t.metallic, t.roughness, t.roughness, t.occlusion);
    m.coeffs.x *= t.occlusion;
    m.emissive.rgb *= t.emission;
    if ((uint(m.map_params.w) & MAP_FLAG_BLINN_PHONG_PER_TEXEL) != 0u) {
        float highlight = t.metallic * (1.0 - t.roughness);
        float alpha = max(t.roughness * t.roughness, 1e-3);
        float shininess = clamp(2.0 / (alpha * alpha) - 2.0, 1.0, 4096.0);
        vec3 base = clamp(kd, 0.0, 1.0);
        float f0 = 0.04 + (max(base.r, max(base.g, base.b)) - 0.04) * highlight;
        m.coeffs.y = min(f0 * (shininess + 8.0) / 8.0, 1.0);
        m.coeffs.z = shininess;
    }
    return m;
}

#endif
