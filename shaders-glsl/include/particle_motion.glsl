// One particle's step in f32: random numbers, spawning, the wind, the integrators and the
// collision tests. Mirrors src/reference/particles.rs and particle_motion.rs line for line;
// the data layouts mirror src/render/particle_data.rs (std430). Needs noise.glsl.
#ifndef PARTICLE_MOTION_GLSL
#define PARTICLE_MOTION_GLSL
#include "noise.glsl"

const uint NONE = 0xFFFFFFFFu;
const float TAU = 6.28318530717958647692;

struct Particle {
    vec3 position; // relative to the simulation origin
    uint key;      // emission index, NONE: empty slot
    vec3 velocity;
    uint birth;    // the step it was born in
};

struct EmitterSim {
    mat4 spawn;   // the node's transform relative to the simulation origin
    vec4 shape;   // x: 0 point, 1 sphere, 2 disc; y: shape radius; z: cos(cone half-angle); w: speed
    vec4 motion;  // x: drag k; y: turbulence (air speed); z: turbulence scale; w: particle radius
    vec4 contact; // x: restitution; y: friction
    uvec4 info;   // x: first slot; y: slots; z: seed; w: life steps
};

struct Collider {
    vec4 center_kind; // xyz: centre; w: 0 sphere, 1 plane, 2 box
    vec4 axes[3];     // xyz: unit axis; w: half-size along it (sphere: axes[0].w = radius)
};

// Jarzynski & Olano, "Hash Functions for GPU Rendering" (JCGT 2020): PCG as a hash.
uint pcg(uint v) {
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

uint particle_key(uint seed, uint slot, uint generation) { return pcg(pcg(seed ^ slot) ^ (generation * 0x85EBCA6Bu)); }

float uniform01(uint key, uint j) { return float(pcg(key + j * 0x9E3779B9u) >> 8u) * (1.0 / 16777216.0); }

// The newest emission index in [begin, end) that lands in `slot` of `count` slots.
bool newest_birth(uint begin, uint end, uint slot, uint count, out uint k) {
    k = NONE;
    if (end <= begin) return false;
    uint last = end - 1u;
    k = last - (last % count + count - slot) % count;
    return k >= begin && k <= last; // k wraps below 0 when no index lands in the slot
}

vec3 normalize_or(vec3 v, vec3 fallback) {
    float l2 = dot(v, v);
    return l2 > 0.0 ? v * inversesqrt(l2) : fallback;
}

void spawn(EmitterSim e, uint key, out vec3 x, out vec3 v) {
    vec3 point = vec3(0.0), axis = vec3(0.0, 1.0, 0.0);
    uint kind = uint(e.shape.x);
    if (kind == 1u) {
        float z = 1.0 - 2.0 * uniform01(key, 0u), phi = TAU * uniform01(key, 1u);
        float s = sqrt(max(1.0 - z * z, 0.0));
        axis = vec3(s * cos(phi), z, s * sin(phi));
        point = axis * e.shape.y;
    } else if (kind == 2u) {
        float rho = e.shape.y * sqrt(uniform01(key, 0u)), phi = TAU * uniform01(key, 1u);
        point = vec3(rho * cos(phi), 0.0, rho * sin(phi));
    }
    vec3 origin = (e.spawn * vec4(point, 1.0)).xyz;
    axis = normalize_or(mat3(e.spawn) * axis, vec3(0.0, 1.0, 0.0));
    float cos_t = 1.0 - uniform01(key, 2u) * (1.0 - e.shape.z);
    float sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
    float phi = TAU * uniform01(key, 3u);
    vec3 helper = abs(axis.y) < 0.999 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 t = normalize(cross(helper, axis));
    vec3 b = cross(axis, t);
    vec3 dir = axis * cos_t + (t * cos(phi) + b * sin(phi)) * sin_t;
    x = origin + axis * e.motion.w;
    v = dir * e.shape.w;
}

const vec3 POTENTIAL_OFFSET_1 = vec3(31.416, -47.853, 12.679);
const vec3 POTENTIAL_OFFSET_2 = vec3(-23.41, 19.07, 53.29);

// Curl noise (Bridson et al. 2007): the curl of three noise fields, divergence-free.
vec3 wind(EmitterSim e, vec3 p) {
    if (e.motion.y == 0.0) return vec3(0.0);
    vec3 q = p * e.motion.z;
    vec3 g1 = perlin_noise_grad(q).yzw;
    vec3 g2 = perlin_noise_grad(q + POTENTIAL_OFFSET_1).yzw;
    vec3 g3 = perlin_noise_grad(q + POTENTIAL_OFFSET_2).yzw;
    return vec3(g3.y - g2.z, g1.z - g3.x, g2.x - g1.y) * e.motion.y;
}

vec3 acceleration(EmitterSim e, vec3 g, vec3 x, vec3 v) { return g + (wind(e, x) - v) * e.motion.x; }

// φ1 = (1 − e^(−k dt)) / k, φ2 = (dt − φ1) / k; series where k dt is small.
vec2 drag_factors(float k, float dt) {
    float u = k * dt;
    if (u < 1e-3) {
        return vec2(dt * (1.0 - u / 2.0 + u * u / 6.0 - u * u * u / 24.0),
                    dt * dt * (0.5 - u / 6.0 + u * u / 24.0 - u * u * u / 120.0));
    }
    float phi1 = (1.0 - exp(-u)) / k;
    return vec2(phi1, (dt - phi1) / k);
}

void integrate(int method, EmitterSim e, vec3 g, vec3 x, vec3 v, float dt, out vec3 x1, out vec3 v1) {
    if (method == INTEGRATOR_EXPLICIT_EULER) {
        x1 = x + v * dt;
        v1 = v + acceleration(e, g, x, v) * dt;
    } else if (method == INTEGRATOR_SEMI_IMPLICIT_EULER) {
        v1 = v + acceleration(e, g, x, v) * dt;
        x1 = x + v1 * dt;
    } else if (method == INTEGRATOR_EXACT) {
        vec3 f = g + wind(e, x) * e.motion.x;
        vec2 phi = drag_factors(e.motion.x, dt);
        x1 = x + v * phi.x + f * phi.y;
        v1 = v * (1.0 - e.motion.x * phi.x) + f * phi.x;
    } else {
        vec3 a1 = acceleration(e, g, x, v);
        vec3 x2 = x + v * (dt / 2.0), v2 = v + a1 * (dt / 2.0);
        vec3 a2 = acceleration(e, g, x2, v2);
        vec3 x3 = x + v2 * (dt / 2.0), v3 = v + a2 * (dt / 2.0);
        vec3 a3 = acceleration(e, g, x3, v3);
        vec3 x4 = x + v3 * dt, v4 = v + a3 * dt;
        vec3 a4 = acceleration(e, g, x4, v4);
        x1 = x + (v + v2 * 2.0 + v3 * 2.0 + v4) * (dt / 6.0);
        v1 = v + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (dt / 6.0);
    }
}

// The first contact of p0 → p0 + d with collider c grown by r: t in [0, 1] and the normal.
bool segment_hit(Collider c, float r, vec3 p0, vec3 d, out float t, out vec3 n) {
    t = 0.0;
    n = c.axes[1].xyz;
    uint kind = uint(c.center_kind.w);
    vec3 m = p0 - c.center_kind.xyz;
    if (kind == 0u) {
        float reach = c.axes[0].w + r;
        float b = dot(m, d), cc = dot(m, m) - reach * reach;
        if (cc <= 0.0) {
            n = normalize_or(m, c.axes[1].xyz);
            return b < 0.0;
        }
        float a = dot(d, d), disc = b * b - a * cc;
        if (b >= 0.0 || disc < 0.0) return false;
        t = (-b - sqrt(disc)) / a;
        n = normalize_or(m + d * t, c.axes[1].xyz);
        return t <= 1.0;
    }
    if (kind == 1u) {
        vec3 pn = c.axes[1].xyz;
        float s0 = dot(m, pn);
        float side = s0 >= 0.0 ? 1.0 : -1.0;
        float a0 = side * s0, a1 = side * (s0 + dot(d, pn));
        if (a1 >= r || a1 >= a0) return false;
        t = a0 > r ? (a0 - r) / (a0 - a1) : 0.0;
        vec3 q = m + d * t;
        n = pn * side;
        return abs(dot(q, c.axes[0].xyz)) <= c.axes[0].w && abs(dot(q, c.axes[2].xyz)) <= c.axes[2].w;
    }
    vec3 o = vec3(dot(m, c.axes[0].xyz), dot(m, c.axes[1].xyz), dot(m, c.axes[2].xyz));
    vec3 dl = vec3(dot(d, c.axes[0].xyz), dot(d, c.axes[1].xyz), dot(d, c.axes[2].xyz));
    vec3 h = vec3(c.axes[0].w, c.axes[1].w, c.axes[2].w) + r;
    if (all(lessThanEqual(abs(o), h))) {
        vec3 depth = h - abs(o);
        int i = depth.x <= depth.y && depth.x <= depth.z ? 0 : (depth.y <= depth.z ? 1 : 2);
        n = c.axes[i].xyz * (o[i] >= 0.0 ? 1.0 : -1.0);
        return dot(d, n) < 0.0;
    }
    float enter = -1e38, exit = 1e38;
    for (int i = 0; i < 3; ++i) {
        if (abs(dl[i]) < 1e-30) {
            if (abs(o[i]) > h[i]) return false;
            continue;
        }
        float t1 = (-h[i] - o[i]) / dl[i], t2 = (h[i] - o[i]) / dl[i];
        float near = min(t1, t2), far = max(t1, t2);
        if (near > enter) {
            enter = near;
            n = c.axes[i].xyz * (dl[i] > 0.0 ? -1.0 : 1.0);
        }
        exit = min(exit, far);
    }
    t = enter;
    return enter <= exit && enter >= 0.0 && enter <= 1.0;
}

// Overlap at p (the discrete test): the surface point to push out to, and the normal there.
bool overlap(Collider c, float r, vec3 p, out vec3 surface, out vec3 n) {
    uint kind = uint(c.center_kind.w);
    vec3 m = p - c.center_kind.xyz;
    surface = p;
    n = c.axes[1].xyz;
    if (kind == 0u) {
        float reach = c.axes[0].w + r;
        n = normalize_or(m, c.axes[1].xyz);
        surface = c.center_kind.xyz + n * reach;
        return length(m) < reach;
    }
    if (kind == 1u) {
        float s = dot(m, c.axes[1].xyz);
        bool inside = abs(dot(m, c.axes[0].xyz)) <= c.axes[0].w && abs(dot(m, c.axes[2].xyz)) <= c.axes[2].w;
        n = c.axes[1].xyz * (s >= 0.0 ? 1.0 : -1.0);
        surface = p + n * (r - abs(s));
        return abs(s) < r && inside;
    }
    vec3 o = vec3(dot(m, c.axes[0].xyz), dot(m, c.axes[1].xyz), dot(m, c.axes[2].xyz));
    vec3 depth = vec3(c.axes[0].w, c.axes[1].w, c.axes[2].w) + r - abs(o);
    if (any(lessThanEqual(depth, vec3(0.0)))) return false;
    int i = depth.x <= depth.y && depth.x <= depth.z ? 0 : (depth.y <= depth.z ? 1 : 2);
    n = c.axes[i].xyz * (o[i] >= 0.0 ? 1.0 : -1.0);
    surface = p + n * depth[i];
    return true;
}

vec3 bounce(EmitterSim e, vec3 v, vec3 n) {
    float vn = dot(v, n);
    if (vn >= 0.0) return v;
    float impulse = -(1.0 + e.contact.x) * vn;
    vec3 tangent = v - n * vn;
    float speed = length(tangent);
    float kept = speed > 0.0 ? max(1.0 - e.contact.y * impulse / speed, 0.0) : 0.0;
    return tangent * kept - n * (vn * e.contact.x);
}

#endif
