// The illumination models: Blinn-Phong and Gooch (src/reference/shading.rs) and glTF's
// metallic-roughness BRDF (src/reference/brdf.rs), each mirroring its f64 twin.
#ifndef LIGHTING_GLSL
#define LIGHTING_GLSL
#include "frame.glsl"
#include "shadow.glsl"

// The scene's light count where it has at most FRAME_LIGHTS, which the frame block holds: a
// pipeline constant, so the loop over them has a known length and is unrolled (a count read
// from the uniform buffer kept lavapipe's loop, a measurable share of the demo frame).
layout(constant_id = SPEC_LIGHT_COUNT) const int LIGHT_COUNT = 1;
// More lights: every light is in the light buffer, and a pixel loops over the global list and
// its tile's (render/light_tiles.rs: Olsson & Assarsson's tiled shading, binned on the CPU).
layout(constant_id = SPEC_LIGHT_TILED) const bool LIGHT_TILED = false;
// Some light falls off or is a spot (else each arrives with its plain colour), and some
// material emits: per-frame facts, so a pixel pays only for what the scene uses.
layout(constant_id = SPEC_LIGHT_SHAPED) const bool LIGHT_SHAPED = false;
layout(constant_id = SPEC_EMISSIVE) const bool EMISSIVE = false;
// The PBR model's specular anti-aliasing, SPECULAR_AA_* (a stage with no footprint passes a
// zero one: the lobe at its normal).
layout(constant_id = SPEC_SPECULAR_AA) const int SPECULAR_AA = SPECULAR_AA_OFF;

// An environment lights the view's model (src/render/environment.rs): PBR's indirect light,
// Blinn-Phong's ambient light.
layout(constant_id = SPEC_ENVIRONMENT) const bool ENVIRONMENT = false;
// Its layers: ENVIRONMENT_LEVELS prefiltered radiances (perceptual roughness k / (levels - 1)),
// then the cosine-weighted mean radiance (irradiance / pi); equirectangular
// (src/common/environment.rs's `direction_uv`).
layout(set = 0, binding = 6) uniform sampler2DArray environment_maps;

layout(set = 0, binding = 3, std430) readonly buffer LightBlock { Light all_lights[]; };
// A (first, count) pair per tile, then the lists of indices into all_lights.
layout(set = 0, binding = 4, std430) readonly buffer LightListBlock { uint light_lists[]; };

// The lights a point is shaded with: the global list's and a tile's ranges in light_lists;
// and what of each shadow slot's light reaches the point (`with_shadows`).
struct LightList { uint global_first; uint global_count; uint first; uint count; vec4 shadow; };

// The lights of the cluster holding G-buffer pixel `frag` at camera-relative position `pos`:
// its tile's slice at the point's view depth (the view's w row: every side-by-side view's;
// render/light_tiles.rs's `Slices::of`).
LightList light_list(vec2 frag, vec3 pos) {
    if (!LIGHT_TILED) return LightList(0u, 0u, 0u, 0u, vec4(1.0));
    uvec2 tile = min(uvec2(frag) / uint(LIGHT_TILE), uvec2(frame.light_tiles.xy) - 1u);
    mat4 m = frame.views[0].view_proj;
    float depth = dot(vec4(m[0][3], m[1][3], m[2][3], m[3][3]), vec4(pos, 1.0));
    float s = floor(log2(max(depth, 1e-30)) * frame.light_tiles.z + frame.light_tiles.w);
    uint slice = uint(clamp(s, 0.0, float(LIGHT_SLICES - 1)));
    uint c = (tile.y * uint(frame.light_tiles.x) + tile.x) * uint(LIGHT_SLICES) + slice;
    return LightList(uint(frame.light_lists.x), uint(frame.light_lists.y), light_lists[2u * c], light_lists[2u * c + 1u], vec4(1.0));
}

// Every light, for a stage without a pixel (per-vertex lighting).
LightList every_light() {
    return LightList(uint(frame.light_lists.z), uint(frame.light_lists.w), 0u, 0u, vec4(1.0));
}

// How many lights `list` holds (LIGHT_COUNT, a constant, without tiles).
int light_count(LightList list) { return LIGHT_TILED ? int(list.global_count + list.count) : LIGHT_COUNT; }

// Light `k` of `list`.
Light light_at(LightList list, int k) {
    if (!LIGHT_TILED) return frame.lights[k];
    uint i = uint(k) < list.global_count ? list.global_first + uint(k) : list.first + (uint(k) - list.global_count);
    return all_lights[light_lists[i]];
}

// The equirectangular coordinates of unit direction `d`: u = 1/2 + atan2(x, -z) / 2 pi,
// v = acos(y) / pi.
vec2 environment_uv(vec3 d) {
    return vec2(0.5 + atan(d.x, -d.z) * (0.5 / 3.14159265358979323846), acos(clamp(d.y, -1.0, 1.0)) * (1.0 / 3.14159265358979323846));
}

// The environment's cosine-weighted mean radiance around unit normal `n` (irradiance / pi).
vec3 environment_irradiance(vec3 n) {
    return textureLod(environment_maps, vec3(environment_uv(n), float(ENVIRONMENT_LEVELS)), 0.0).rgb;
}

// The environment's radiance towards `d` prefiltered for perceptual roughness `r` (the two
// nearest levels blended).
vec3 environment_radiance(vec3 d, float r) {
    float level = clamp(r, 0.0, 1.0) * float(ENVIRONMENT_LEVELS - 1);
    float below = min(floor(level), float(ENVIRONMENT_LEVELS - 2));
    vec2 uv = environment_uv(d);
    vec3 a = textureLod(environment_maps, vec3(uv, below), 0.0).rgb;
    vec3 b = textureLod(environment_maps, vec3(uv, below + 1.0), 0.0).rgb;
    return mix(a, b, level - below);
}

// Normalizes without NaN for a zero vector (returns ~0 instead).
vec3 safe_normalize(vec3 v) { return v * inversesqrt(max(dot(v, v), 1e-16)); }

// One normalize: a select of the subtrahend, not of two normalized results.
vec3 light_dir(Light light, vec3 pos) {
    return safe_normalize(light.position.xyz - (light.position.w == 0.0 ? vec3(0.0) : pos));
}

// What of `light` reaches `pos`: `l`, the unit direction towards it, and the colour it
// arrives with — its colour × intensity times the inverse-square falloff in its range window
// and a spot's cone (KHR_lights_punctual; src/scene/light.rs's `arriving`, in f64). Every model
// shades with it.
vec3 light_arriving(Light light, vec3 pos, out vec3 l) {
    if (!LIGHT_SHAPED) {
        l = light_dir(light, pos);
        return light.color.rgb;
    }
    // Selects, not branches: a CPU rasterizer runs both sides of a branch under its SIMD mask.
    vec3 to_light = light.position.xyz - (light.position.w == 0.0 ? vec3(0.0) : pos);
    float d2 = dot(to_light, to_light);
    l = to_light * inversesqrt(max(d2, 1e-16));
    float near = light.params.x;
    float d = max(sqrt(d2), near);
    float q = d * light.params.y;
    float window = light.params.y > 0.0 ? clamp(1.0 - (q * q) * (q * q), 0.0, 1.0) : 1.0;
    float falloff = near > 0.0 ? window / (d * d) : 1.0;
    float a = clamp(dot(light.spot.xyz, -l) * light.spot.w + light.params.z, 0.0, 1.0);
    float cone = light.params.w != 0.0 ? a * a : 1.0;
    return light.color.rgb * (light.position.w == 0.0 ? 1.0 : falloff * cone);
}

// The normal's change across the pixel (dn/dx, dn/dy in screen space); zero: a point, the
// exact BRDF at the pixel's centre.
struct Footprint { vec3 dx; vec3 dy; };

// The scene's light `i`.
Light light_by_index(int i) {
    if (LIGHT_TILED) return all_lights[i];
    return frame.lights[i];
}

// `lights` with what of each shadow-casting light reaches `pos` on a surface of unit normal `n`
// (shadow.glsl): looked up once per pixel, before a model's loop over its lights (in the loop
// the lookups made it too large for the shader compiler to unroll).
LightList with_shadows(LightList lights, vec3 pos, vec3 n) {
    vec4 shadow = vec4(1.0);
    for (int slot = 0; slot < SHADOWED; ++slot) {
        Light light = light_by_index(int(frame.shadow_lights[slot].w));
        shadow[slot] = shadow_visibility(slot, light.position.xyz, pos, n, light_dir(light, pos));
    }
    return LightList(lights.global_first, lights.global_count, lights.first, lights.count, shadow);
}

// What of `light` gets past its shadow casters, as `with_shadows` found it (1: a light that
// casts none).
float light_shadow(Light light, LightList lights) {
    if (SHADOWED == 0) return 1.0;
    // A select, not a branch on the light's uniform slot (shadow.glsl's `shadow_visibility`
    // says why).
    float shadow = lights.shadow[clamp(int(light.color.w) - 1, 0, 3)];
    return light.color.w > 0.0 ? shadow : 1.0;
}

// `light_arriving` past the light's shadow casters.
vec3 light_reaching(Light light, vec3 pos, LightList lights, out vec3 l) {
    return light_arriving(light, pos, l) * light_shadow(light, lights);
}

vec3 blinn_phong(vec3 n, vec3 v, vec3 pos, vec3 kd, Material m, LightList lights) {
    // Under an environment the ambient light is its mean radiance around the normal.
    vec3 ambient = ENVIRONMENT ? environment_irradiance(n) : frame.ambient.rgb;
    vec3 color = ambient * m.coeffs.x * kd;
    float shininess = max(m.coeffs.z, 1e-4);          // pow(0, <=0) is undefined
    float norm = frame.options.x != 0.0 ? (shininess + 8.0) / (8.0 * 3.14159265358979323846) : 1.0;
    for (int i = 0; i < light_count(lights); ++i) {
        vec3 l;
        vec3 arriving = light_reaching(light_at(lights, i), pos, lights, l);
        float ndl = dot(n, l);
        vec3 lv = l + v;                              // zero when l = -v
        vec3 h = lv * inversesqrt(max(dot(lv, lv), 1e-8));
        float ndh = max(dot(n, h), 0.0);              // pow(x < 0, y) is undefined
        // A select, not a multiply: the unlit side gets no specular, and no NaN survives.
        float spec = ndl > 0.0 ? m.coeffs.y * norm * pow(ndh, shininess) : 0.0;
        color += arriving * (max(ndl, 0.0) * kd + spec);
    }
    return EMISSIVE ? color + m.emissive.rgb : color;
}

// Gooch et al. 1998 define the tone for one key light: t = (1 + n.l) / 2 blends cool to
// warm. With several lights the tone is the mean of each light's t weighted by its luminance
// (exactly the paper's with one light, and never outside [cool, warm], the paper's point);
// each light adds its highlight, scaled by its luminance relative to the brightest light and by
// the material's specular strength (a matte material, specular 0, has none).
// No light with any luminance: the cool tone.
float luminance(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }

vec3 gooch(vec3 n, vec3 v, vec3 pos, vec3 kd, Material m, LightList lights) {
    float weighted_t = 0.0, weight_sum = 0.0, weight_max = 0.0, highlight = 0.0;
    for (int i = 0; i < light_count(lights); ++i) {
        vec3 l;
        Light light = light_at(lights, i);
        float w = max(luminance(light_arriving(light, pos, l)), 0.0);
        float ndl = dot(n, l);
        // A cast shadow scales the lit side's n.l: the tone goes towards the terminator's as
        // the light is hidden, smoothly with the filtered lookup (the light's weight stays).
        float shadow = light_shadow(light, lights);
        weighted_t += w * (1.0 + (ndl > 0.0 ? shadow * ndl : ndl)) * 0.5;   // lit side warm, unclamped
        weight_sum += w;
        weight_max = max(weight_max, w);
        vec3 r = 2.0 * ndl * n - l;
        float s = (frame.highlight.w != 0.0 && ndl > 0.0) ? clamp(100.0 * dot(r, v) - 97.0, 0.0, 1.0) : 0.0;
        highlight = max(highlight, s * w * shadow);
    }
    float t = weight_sum > 0.0 ? weighted_t / weight_sum : 0.0;
    vec3 k_cool = vec3(0.0, 0.0, frame.gooch.x) + frame.gooch.z * kd;
    vec3 k_warm = vec3(frame.gooch.y, frame.gooch.y, 0.0) + frame.gooch.w * kd;
    vec3 color = t * k_warm + (1.0 - t) * k_cool;
    float strength = clamp(m.coeffs.y, 0.0, 1.0);
    // Emission adds to the tone: the surface's own light, which no key light shades.
    return mix(color, frame.highlight.rgb, (weight_max > 0.0 ? highlight / weight_max : 0.0) * strength) + (EMISSIVE ? m.emissive.rgb : vec3(0.0));
}

// glTF 2.0's metallic-roughness BRDF (its specification's Appendix B): GGX distribution,
// height-correlated Smith visibility (Heitz 2014), Schlick's Fresnel with F0 = mix(0.04, base,
// metallic), Lambert diffuse (1 - F) base (1 - metallic) / pi. Each light adds
// pi f E (n.l): the pi makes a white Lambert surface facing a light as bright as Blinn-Phong's
// diffuse. f64 twin: src/reference/brdf.rs.
const float PBR_PI = 3.14159265358979323846;
const float PBR_MIN_ALPHA = 0.002;           // roughness 0 would make D a delta

// D with |n x h|^2 for 1 - (n.h)^2, which keeps the peak's precision in f32 (Filament's form);
// the denominator is at least a2 for a unit h, and bounded by it where h is none (l = -v).
float ggx_distribution(float ndh, float cross2, float a2) {
    float k = sqrt(a2) / max(cross2 + ndh * ndh * a2, a2);
    return k * k * (1.0 / PBR_PI);
}

// V = G / (4 n.l n.v), height-correlated; n.l > 0 and n.v > 0.
float smith_visibility(float ndl, float ndv, float a2) {
    float gv = ndl * sqrt(ndv * ndv * (1.0 - a2) + a2);
    float gl = ndv * sqrt(ndl * ndl * (1.0 - a2) + a2);
    return 0.5 / max(gv + gl, 1e-30);
}

vec3 schlick_fresnel(vec3 f0, float vdh) {
    float m = clamp(1.0 - vdh, 0.0, 1.0);
    float m2 = m * m;
    return f0 + (1.0 - f0) * (m2 * m2 * m);
}

// The frame's 16 x 16 tables over view cosine and a2^(1/4) (perceptual roughness), read
// bilinearly (reference::brdf::AlbedoTable::lookup): the lobe's directional albedo E with F = 1
// (`bias` false), or its Schlick share B (true: AlbedoTable::bias).
float brdf_entry(bool bias, int i, int j) {
    int k = i * BRDF_TABLE_SIZE + j;
    return bias ? frame.brdf_bias[k >> 2][k & 3] : frame.brdf_albedo[k >> 2][k & 3];
}

float brdf_table(bool bias, float mu, float a2) {
    const float last = float(BRDF_TABLE_SIZE - 1);
    float x = clamp(mu * last, 0.0, last), y = clamp(sqrt(sqrt(a2)) * last, 0.0, last);
    int i = min(int(x), BRDF_TABLE_SIZE - 2), j = min(int(y), BRDF_TABLE_SIZE - 2);
    float fx = x - float(i), fy = y - float(j);
    float top = mix(brdf_entry(bias, i, j), brdf_entry(bias, i, j + 1), fy);
    float bottom = mix(brdf_entry(bias, i + 1, j), brdf_entry(bias, i + 1, j + 1), fy);
    return mix(top, bottom, fx);
}

float specular_albedo(float mu, float a2) { return brdf_table(false, mu, a2); }

float specular_bias(float mu, float a2) { return brdf_table(true, mu, a2); }

// Q(mu): the mean of (1 - v.h)^5 over cosine-weighted light (reference::brdf::fresnel_cosine).
float fresnel_cosine(float mu) {
    const float last = float(BRDF_TABLE_SIZE - 1);
    float x = clamp(mu * last, 0.0, last);
    int i = min(int(x), BRDF_TABLE_SIZE - 2);
    float a = frame.fresnel_cosine[i >> 2][i & 3], b = frame.fresnel_cosine[(i + 1) >> 2][(i + 1) & 3];
    return mix(a, b, x - float(i));
}

// The roughness at a point of colour `base`: the material's, blended towards the dark wood
// rings' (m.pbr.z, equal to m.pbr.y where no wood is drawn) by where `base` lies between the
// two ring colours.
float pbr_roughness(vec3 base, Material m) {
    vec3 span = m.wood_dark.rgb - m.wood_light.rgb;
    float ring = clamp(dot(base - m.wood_light.rgb, span) / max(dot(span, span), 1e-8), 0.0, 1.0);
    return mix(m.pbr.y, m.pbr.z, ring);
}

// The specular lobe pi D V (n.l) at normal `n` (unit), light `l`, view `v`, half vector `h`.
float pbr_lobe(vec3 n, vec3 l, vec3 v, vec3 h, float a2) {
    float ndl = dot(n, l);
    vec3 c = cross(n, h);
    float lobe = PBR_PI * ggx_distribution(max(dot(n, h), 0.0), dot(c, c), a2)
        * smith_visibility(max(ndl, 1e-4), max(dot(n, v), 1e-4), a2) * ndl;
    return ndl > 0.0 ? lobe : 0.0;
}


// Specular anti-aliasing (common::settings::SpecularAa). SUBPIXEL: the lobe is the mean over
// the pixel's 2x2 ordered grid of normals n + (+-1/4) dn/dx + (+-1/4) dn/dy — the pixel's
// integral of the lobe over its normals, which vary across it far faster than the light and
// view directions do. WIDENED: the lobe at n with alpha^2 + 2 sigma^2 (|dn/dx|^2 + |dn/dy|^2),
// sigma^2 = frame.pbr.x, the widening bounded by frame.pbr.w (Tokuyoshi & Kaplanyan 2021).
const vec2 SUBPIXEL_NORMALS[4] = vec2[4](vec2(-0.25, -0.25), vec2(0.25, -0.25), vec2(-0.25, 0.25), vec2(0.25, 0.25));

vec3 pbr(vec3 n, vec3 v, vec3 pos, vec3 base, Material m, LightList lights, Footprint footprint) {
    float metallic = m.pbr.x;
    float roughness = pbr_roughness(base, m);
    float alpha = max(roughness * roughness, PBR_MIN_ALPHA);
    float spread = dot(footprint.dx, footprint.dx) + dot(footprint.dy, footprint.dy);
    float widening = SPECULAR_AA == SPECULAR_AA_WIDENED ? min(2.0 * frame.pbr.x * spread, frame.pbr.w) : 0.0;
    float a2 = min(alpha * alpha + widening, 1.0);
    float ndv = max(dot(n, v), 1e-4);                // grazing: V divides by n.v
    vec3 f0 = mix(vec3(0.04), base, metallic);
    // Energy compensation: the lobe scaled by 1 + F0 (1/E - 1) (Fdez-Aguera 2019).
    vec3 compensated = 1.0 + f0 * (1.0 / specular_albedo(ndv, a2) - 1.0);
    vec3 scale = frame.pbr.y != 0.0 ? compensated : vec3(1.0);
    vec3 color = frame.ambient.rgb * m.coeffs.x * base * (1.0 - metallic);
    if (ENVIRONMENT) {
        // The environment's light alone, no ambient term (Karis 2013's split sum): the lobe
        // reflects the radiance prefiltered at the reflected direction times F0 A + B
        // (E = A + B) and the compensation; the Lambert part the mean radiance around n
        // times its Fresnel loss F0 + (1 - F0) Q; both times the occlusion (reference/environment.rs
        // integrates the same BRDF).
        // Read towards the lobe's dominant direction, which leans from the mirror direction to
        // the normal as the surface roughens (Lagarde & de Rousiers 2014, "Moving Frostbite to
        // PBR": the prefiltering's n = v = r assumption misses it at grazing views).
        float b = specular_bias(ndv, a2), e = specular_albedo(ndv, a2);
        float alpha_linear = sqrt(a2), smooth_share = 1.0 - alpha_linear;
        vec3 dominant = safe_normalize(mix(n, reflect(-v, n), smooth_share * (sqrt(smooth_share) + alpha_linear)));
        vec3 lobe = (f0 * (e - b) + b) * scale * environment_radiance(dominant, sqrt(alpha_linear));
        float q = fresnel_cosine(ndv);
        vec3 lambert = base * (1.0 - metallic) * (1.0 - (f0 + (1.0 - f0) * q)) * environment_irradiance(n);
        color = (lobe + lambert) * m.pbr.w;
    }
    for (int i = 0; i < light_count(lights); ++i) {
        vec3 l;
        vec3 arriving = light_reaching(light_at(lights, i), pos, lights, l);
        float ndl = dot(n, l);
        vec3 lv = l + v;
        vec3 h = lv * inversesqrt(max(dot(lv, lv), 1e-16));
        vec3 f = schlick_fresnel(f0, abs(dot(v, h)));
        vec3 diffuse = (1.0 - f) * base * (1.0 - metallic) * max(ndl, 0.0);
        float lobe = pbr_lobe(n, l, v, h, a2);
        if (SPECULAR_AA == SPECULAR_AA_SUBPIXEL) {
            // D, the factor that varies fastest, averaged over the sub-pixel normals
            // n_k = n + o_k.x dn/dx + o_k.y dn/dy: n_k.h and |n_k x h|^2 from the centre's and
            // the derivatives' products with h (straight-line code: no loop, no branch).
            vec3 c = cross(n, h), cx = cross(footprint.dx, h), cy = cross(footprint.dy, h);
            float ch = dot(n, h), xh = dot(footprint.dx, h), yh = dot(footprint.dy, h);
            float d = 0.0;
            for (int k = 0; k < 4; ++k) {
                vec2 o = SUBPIXEL_NORMALS[k];
                vec3 nk = n + o.x * footprint.dx + o.y * footprint.dy;
                float inv2 = 1.0 / max(dot(nk, nk), 1e-8);
                vec3 ck = c + o.x * cx + o.y * cy;
                float hk = max(ch + o.x * xh + o.y * yh, 0.0);
                d += ggx_distribution(hk * sqrt(inv2), dot(ck, ck) * inv2, a2);
            }
            float centre = ggx_distribution(max(ch, 0.0), dot(c, c), a2);
            lobe *= centre > 0.0 ? 0.25 * d / centre : 0.0;
        }
        // A select: the unlit side gets nothing, and no NaN survives.
        color += ndl > 0.0 ? arriving * (diffuse + f * scale * lobe) : vec3(0.0);
    }
    return EMISSIVE ? color + m.emissive.rgb : color;
}

// The colour of illumination model `model` (MODEL_*): every stage that lights calls this.
vec3 shade_model(int model, vec3 n, vec3 v, vec3 pos, vec3 kd, Material m, LightList lights, Footprint footprint) {
    LightList shadowed = with_shadows(lights, pos, n);
    if (model == MODEL_GOOCH) return gooch(n, v, pos, kd, m, shadowed);
    if (model == MODEL_PBR) return pbr(n, v, pos, kd, m, shadowed, footprint);
    return blinn_phong(n, v, pos, kd, m, shadowed);
}

#endif
