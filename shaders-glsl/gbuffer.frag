#version 450
// Subpass 0 (geometry): writes base colour k_d (procedural wood where enabled) with the
// material index in its alpha, and the surface texel (world normal and 1/z) into the G-buffer.
#include "frame.glsl"
#include "wood.glsl"
#include "surface.glsl"
#include "albedo.glsl"
#include "depth.glsl"
#include "coverage.glsl"
#include "sphere.glsl"
#include "material_texel.glsl"

// The node's block as gbuffer.vert passes it on (flat): material index and mirrored flag, the
// eye in object space, the cofactor matrix's columns.
layout(location = 5) flat in uvec3 in_info;
layout(location = 6) flat in vec4 in_eye_object;
layout(location = 7) flat in vec3 in_cofactor[3];

// Pipeline variant: procedural wood (1) or the material's base colour (0).
layout(constant_id = SPEC_WOOD) const bool WOOD = false;
// Per-vertex lighting variant: the interpolated lit colour replaces k_d.
layout(constant_id = SPEC_PER_VERTEX) const bool PER_VERTEX = false;
// Analytic sphere variant: the tessellation only decides coverage (the silhouette); the
// pixel's surface point — its normal and its depth, which the shading subpass turns back
// into the point — comes from intersecting its view ray with the exact unit sphere, so
// shading does not depend on tessellation.
layout(constant_id = SPEC_SPHERE) const bool SPHERE = false;
// Band-limited wood variant: turbulence keeps only the octaves the pixel's footprint (the
// screen-space derivatives of the object position) resolves.
layout(constant_id = SPEC_BAND_LIMIT) const bool BAND_LIMIT = false;
// Surface-attribute variant: the vertex colour and the material's texture (MTL map_Kd, glTF's
// base colour texture) multiply k_d, the texture sampled with mipmaps at the interpolated
// texture coordinates (OBJ's v runs up from the image's bottom).
layout(constant_id = SPEC_TEXTURED) const bool TEXTURED = false;
layout(set = 2, binding = 0) uniform sampler2D textures[MAX_TEXTURES];
// Alpha-mask variant: a pixel whose alpha (the material's, times the vertex colour's and the
// texture's) is under the material's cutoff is not drawn (glTF's alpha mode MASK).
layout(constant_id = SPEC_ALPHA_MASK) const bool ALPHA_MASK = false;
// Analytic anti-aliasing variant: COVERAGE_SPHERE or COVERAGE_PLANE (the unit square of a
// plane node, COVERAGE_CUBE the silhouette of a cube node) keeps only the pixels the exact outline covers wholly; fringe.frag blends the
// partly covered ones over the surface the G-buffer then holds there (COVERAGE_NONE: off).
layout(constant_id = SPEC_COVERAGE) const int COVERAGE = COVERAGE_NONE;

layout(location = 0) in vec3 in_world_normal;
layout(location = 1) in vec3 in_object_pos;
layout(location = 2) in vec3 in_lit;
layout(location = 3) flat in vec4 in_depth_plane;
layout(location = 4) in vec2 in_uv;
layout(location = 10) in vec4 in_color;
layout(location = 11) in vec2 in_uv2;
layout(location = 12) in vec4 in_tangent;
// Material-texel variant: the material reads metalness, roughness, occlusion or emission from
// textures, which this draw writes to the material texel (the shading subpass reads it).
layout(constant_id = SPEC_MATERIAL_TEXELS) const bool MATERIAL_TEXELS = false;

layout(location = 0) out vec4 out_albedo;
layout(location = 1) out SURFACE_T out_surface;
layout(location = 2) out vec2 out_material;

// The texel of material texture `index_plus_one` (a material's `maps` entry, > 0) at the
// coordinate set its `MAP_SECOND_UV_*` bit in `bits` names, sampled with mipmaps (illum's v
// runs up: the image's rows run down). The index is the draw's material's: dynamically
// uniform, so the sampler array may take it.
vec4 map_texel(float index_plus_one, uint bits, uint second_bit) {
    vec2 uv = (bits & second_bit) != 0u ? in_uv2 : in_uv;
    return texture(textures[min(uint(index_plus_one) - 1u, uint(MAX_TEXTURES - 1))], vec2(uv.x, 1.0 - uv.y));
}

layout(push_constant) uniform Push { uint view_index; } push;

void main() {
    uint index = min(in_info.x, uint(MAX_MATERIALS - 1));
    Material m = materials[index];
    vec3 object_pos = in_object_pos;
    vec3 world_normal = in_world_normal;
    if (SPHERE) {
        object_pos = sphere_point(in_object_pos, in_eye_object);
        world_normal = mat3(in_cofactor[0], in_cofactor[1], in_cofactor[2]) * object_pos;
    }
    // In uniform control flow (the variants are constants): derivatives need the whole quad.
    vec2 unused_centre;
    float coverage = 1.0;
    if (COVERAGE == COVERAGE_SPHERE && in_eye_object.w != 0.0) coverage = sphere_coverage(in_object_pos, in_eye_object.xyz, unused_centre);
    if (COVERAGE == COVERAGE_PLANE) coverage = plane_coverage(in_object_pos, unused_centre);
    if (COVERAGE == COVERAGE_CUBE && in_eye_object.w != 0.0 && in_info.z != 0u) coverage = cube_coverage(in_object_pos, in_eye_object.xyz, unused_centre);
    float footprint = 0.0;
    if (WOOD && BAND_LIMIT) footprint = max(length(dFdx(object_pos)), length(dFdy(object_pos)));
    vec3 kd = PER_VERTEX ? in_lit : (WOOD ? wood_color(object_pos, m, BAND_LIMIT ? max(footprint, 1e-30) : 0.0) : m.base_color.rgb);
    // The index is the draw's material's: dynamically uniform, so the sampler array may take it.
    uint texture_index = uint(m.coeffs.w);
    // Vertex colours multiply k_d (white where a mesh has texture coordinates only).
    float alpha = m.base_color.a;
    if (TEXTURED && !WOOD) {
        kd *= in_color.rgb;
        alpha *= in_color.a;
    }
    uint map_bits = uint(m.map_params.z);
    if (TEXTURED && texture_index > 0u) {
        vec4 texel = map_texel(float(texture_index), map_bits, MAP_SECOND_UV_BASE);
        kd *= texel.rgb;
        alpha *= texel.a;
    }
    // glTF 2.0 §3.9.3: metalness in B, roughness in G, times the factors; occlusion in R, towards
    // 1 by the strength; the emission's colour (sRGB, the sampler decodes it).
    MaterialTexel texel = MaterialTexel(m.pbr.x, m.pbr.y, 1.0, vec3(1.0));
    if (MATERIAL_TEXELS && m.maps.x > 0.0) {
        vec4 mr = map_texel(m.maps.x, map_bits, MAP_SECOND_UV_METALLIC_ROUGHNESS);
        texel.metallic *= mr.b;
        texel.roughness *= mr.g;
    }
    if (MATERIAL_TEXELS && m.maps.z > 0.0) texel.occlusion = 1.0 + m.map_params.y * (map_texel(m.maps.z, map_bits, MAP_SECOND_UV_OCCLUSION).r - 1.0);
    if (MATERIAL_TEXELS && m.maps.w > 0.0) texel.emission = map_texel(m.maps.w, map_bits, MAP_SECOND_UV_EMISSIVE).rgb;
    vec3 tangent_normal = vec3(0.0, 0.0, 1.0);
    if (TEXTURED && m.maps.y > 0.0) {
        // (2 texel - 1) with x and y scaled (§3.9.3's normalTexture.scale).
        tangent_normal = map_texel(m.maps.y, map_bits, MAP_SECOND_UV_NORMAL).xyz * 2.0 - 1.0;
        tangent_normal.xy *= m.map_params.x;
    }
    // The cofactor matrix flips normals when det < 0; the winding flips too. Undo both so
    // the normal faces the side being seen. Interpolated normals are renormalized per pixel.
    bool mirrored = in_info.y != 0u;
    vec3 n = world_normal * (mirrored ? -1.0 : 1.0);
    n = n * inversesqrt(max(dot(n, n), 1e-30));
    if (TEXTURED && m.maps.y > 0.0) {
        // The tangent frame: the interpolated tangent and the bitangent cross(n, t) · w made
        // here (MikkTSpace's pixel shader; glTF 2.0 §3.7.2.1), the cross product's sign undone
        // for a mirrored node as the normal's was. A vertex without a tangent (zero) reads as
        // its normal.
        vec3 t = in_tangent.xyz;
        vec3 b = cross(n, t) * (in_tangent.w < 0.0 ? -1.0 : 1.0) * (mirrored ? -1.0 : 1.0);
        vec3 mapped = t * tangent_normal.x + b * tangent_normal.y + n * tangent_normal.z;
        n = mapped * inversesqrt(max(dot(mapped, mapped), 1e-30));
    }
    if (gl_FrontFacing == mirrored) n = -n;
    // After every derivative: the partly covered pixels are left to the surface behind, and
    // the pixels a mask cuts out to whatever lies behind them.
    if (coverage < GBUFFER_FULL) discard;
    if (ALPHA_MASK && alpha < m.emissive.w) discard;
    out_albedo = albedo_pack(kd, index);
    if (MATERIAL_TEXELS) out_material = material_texel_pack(texel);
    View view = frame.views[push.view_index];
    float w = inverse_view_z(gl_FragCoord.z, view.depth.x, view.depth.y, view.depth.z != 0.0);
    if (SPHERE) {
        // The exact point's view depth, not the inscribed mesh's: clip w is the view depth
        // (the matrix's w row is the unit forward vector in camera-relative space). The depth
        // test still uses the mesh's depth; only coverage and ordering come from it.
        w = 1.0 / (dot(in_depth_plane.xyz, object_pos) + in_depth_plane.w);
    }
    out_surface = surface_pack(n, w);
}
