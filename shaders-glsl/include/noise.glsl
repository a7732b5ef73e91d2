// Ken Perlin's Improved Noise (2002), with integer hashing. Mirrors src/reference/noise.rs.
#ifndef NOISE_GLSL
#define NOISE_GLSL

// Perlin's permutation as adjacent pairs, entry i = p[i] | p[i + 1] << 16, four per uvec4,
// in a uniform buffer (set 0, binding 2): a dynamically indexed constant array is copied
// per invocation by some drivers (lavapipe), and every lookup is a gather on a CPU
// rasterizer, so one lookup serves both p[i] and p[i + 1].
layout(set = 0, binding = 2, std140) uniform NoiseBlock {
    uvec4 PERM_PAIRS[64];
};

// (p[i], p[i + 1]) of Perlin's doubled 512-entry table, whose period is 256.
ivec2 perm2(int i) {
    int j = i & 255;
    uint pair = PERM_PAIRS[j >> 2][j & 3];
    return ivec2(pair & 0xFFFFu, pair >> 16);
}

float lerp(float t, float a, float b) { return a + t * (b - a); }

float fade(float t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

// The 12 cube-edge gradients, chosen by the low 4 hash bits (4 repeated to fill 16).
float grad(int hash, float x, float y, float z) {
    int h = hash & 15;
    float u = h < 8 ? x : y;
    float v = h < 4 ? y : ((h == 12 || h == 14) ? x : z);
    return ((h & 1) == 0 ? u : -u) + ((h & 2) == 0 ? v : -v);
}

float perlin_noise(vec3 p) {
    // The fraction p - floor(p) is exact in float. The lattice cell is wrapped to the 256
    // period before the int conversion, so huge coordinates cannot overflow it.
    vec3 f = floor(p);
    ivec3 cell = ivec3(f - 256.0 * floor(f / 256.0)) & 255;
    int X = cell.x, Y = cell.y, Z = cell.z;
    float x = p.x - f.x, y = p.y - f.y, z = p.z - f.z;
    float u = fade(x), v = fade(y), w = fade(z);
    // Perlin's A = p[X] + Y, AA = p[A] + Z, AB = p[A + 1] + Z, B = p[X + 1] + Y, ...
    ivec2 pX = perm2(X) + Y;                    // (A, B)
    ivec2 pA = perm2(pX.x) + Z, pB = perm2(pX.y) + Z; // (AA, AB), (BA, BB)
    ivec2 hAA = perm2(pA.x), hAB = perm2(pA.y);   // (p[AA], p[AA + 1]), (p[AB], p[AB + 1])
    ivec2 hBA = perm2(pB.x), hBB = perm2(pB.y);
    // Perlin's lerp(t, a, b) = a + t (b - a), as the reference (GLSL mix rounds differently).
    return lerp(w, lerp(v, lerp(u, grad(hAA.x, x, y, z), grad(hBA.x, x - 1.0, y, z)),
                           lerp(u, grad(hAB.x, x, y - 1.0, z), grad(hBB.x, x - 1.0, y - 1.0, z))),
                   lerp(v, lerp(u, grad(hAA.y, x, y, z - 1.0), grad(hBA.y, x - 1.0, y, z - 1.0)),
                           lerp(u, grad(hAB.y, x, y - 1.0, z - 1.0), grad(hBB.y, x - 1.0, y - 1.0, z - 1.0))));
}

// Perlin (1985) turbulence: sum of |noise| over octaves, each twice the frequency, half the weight.
float turbulence(vec3 p, int octaves) {
    float sum = 0.0, amplitude = 1.0;
    for (int i = 0; i < octaves; ++i) {
        sum += abs(perlin_noise(p)) * amplitude;
        p *= 2.0;
        amplitude *= 0.5;
    }
    return sum;
}

// The mean of |noise| for improved Perlin noise: what an octave too fine for the pixel is
// replaced by (src/reference/noise.rs measures it: MEAN_ABS_NOISE).
const float MEAN_ABS_NOISE = 0.2204;

// Turbulence with only the octaves the pixel resolves. `footprint` is the pixel's size in
// noise units; octave i (frequency 2^i) is below the pixel's Nyquist rate while
// i < L = log2(1 / (2 footprint)). It keeps full weight up to L - 1, fades out over [L - 1, L],
// and every dropped octave is replaced by its mean — so the sum keeps its average, loses the
// detail that would alias, and the noise is not evaluated at all where it is dropped.
float turbulence_band_limited(vec3 p, int octaves, float footprint) {
    float limit = log2(1.0 / max(footprint, 1e-30));
    int kept = clamp(int(ceil(limit)), 0, octaves);
    float sum = 0.0, amplitude = 1.0;
    for (int i = 0; i < kept; ++i) {
        float w = clamp(limit - float(i), 0.0, 1.0);
        sum += amplitude * mix(MEAN_ABS_NOISE, abs(perlin_noise(p)), w);
        p *= 2.0;
        amplitude *= 0.5;
    }
    // Octaves kept .. octaves - 1 at their mean: amplitudes 2^-kept + ... + 2^-(octaves-1).
    return sum + MEAN_ABS_NOISE * 2.0 * (amplitude - exp2(-float(octaves)));
}

// The gradient vector g of grad(hash, x, y, z) = g · (x, y, z).
vec3 grad_vector(int hash) {
    int h = hash & 15;
    float su = (h & 1) == 0 ? 1.0 : -1.0, sv = (h & 2) == 0 ? 1.0 : -1.0;
    vec3 g = vec3(0.0);
    if (h < 8) g.x += su; else g.y += su;
    if (h < 4) g.y += sv; else if (h == 12 || h == 14) g.x += sv; else g.z += sv;
    return g;
}

// Improved noise (x) and its analytic gradient (yzw): the trilinear blend of the corners'
// gradient ramps, differentiated through the quintic fade. Mirrors perlin_noise_grad in
// src/reference/noise.rs (the particles' curl-noise wind).
vec4 perlin_noise_grad(vec3 p) {
    vec3 f = floor(p);
    ivec3 cell = ivec3(f - 256.0 * floor(f / 256.0)) & 255;
    vec3 t = p - f;
    vec3 u = t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
    vec3 du = 30.0 * t * t * (t - 1.0) * (t - 1.0);
    ivec2 pX = perm2(cell.x) + cell.y;
    ivec2 pA = perm2(pX.x) + cell.z, pB = perm2(pX.y) + cell.z;
    ivec2 hAA = perm2(pA.x), hAB = perm2(pA.y), hBA = perm2(pB.x), hBB = perm2(pB.y);
    // Corner (i, j, k) at index i + 2 j + 4 k.
    int hashes[8] = int[8](hAA.x, hBA.x, hAB.x, hBB.x, hAA.y, hBA.y, hAB.y, hBB.y);
    float value = 0.0;
    vec3 gradient = vec3(0.0);
    for (int c = 0; c < 8; ++c) {
        vec3 corner = vec3(float(c & 1), float((c >> 1) & 1), float(c >> 2));
        vec3 g = grad_vector(hashes[c]);
        float ramp = dot(g, t - corner);
        vec3 w = mix(1.0 - u, u, corner);
        vec3 dw = mix(-du, du, corner);
        float weight = w.x * w.y * w.z;
        value += weight * ramp;
        gradient += weight * g + ramp * vec3(dw.x * w.y * w.z, w.x * dw.y * w.z, w.x * w.y * dw.z);
    }
    return vec4(value, gradient);
}

#endif
