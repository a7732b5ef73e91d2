// Ken Perlin's Improved Noise (2002), with integer hashing. Mirrors src/reference/noise.rs.
#ifndef NOISE_GLSL
#define NOISE_GLSL

// Perlin's permutation, four entries per ivec4, in a uniform buffer (set 0, binding 2):
// a dynamically indexed constant array is copied per invocation by some drivers (lavapipe).
layout(set = 0, binding = 2, std140) uniform NoiseBlock {
    ivec4 PERM4[64];
};

// p[i] of the doubled 512-entry table is PERM[i & 255].
int perm(int i) { int j = i & 255; return PERM4[j >> 2][j & 3]; }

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
    int A = perm(X) + Y, AA = perm(A) + Z, AB = perm(A + 1) + Z;
    int B = perm(X + 1) + Y, BA = perm(B) + Z, BB = perm(B + 1) + Z;
    // Perlin's lerp(t, a, b) = a + t (b - a), as the reference (GLSL mix rounds differently).
    return lerp(w, lerp(v, lerp(u, grad(perm(AA), x, y, z), grad(perm(BA), x - 1.0, y, z)),
                           lerp(u, grad(perm(AB), x, y - 1.0, z), grad(perm(BB), x - 1.0, y - 1.0, z))),
                   lerp(v, lerp(u, grad(perm(AA + 1), x, y, z - 1.0), grad(perm(BA + 1), x - 1.0, y, z - 1.0)),
                           lerp(u, grad(perm(AB + 1), x, y - 1.0, z - 1.0), grad(perm(BB + 1), x - 1.0, y - 1.0, z - 1.0))));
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

#endif
