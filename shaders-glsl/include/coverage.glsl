// Analytic coverage: the fraction of a pixel's square an analytic shape's exact outline
// covers, for the `analytic` anti-aliasing (gbuffer.frag keeps the pixels a shape covers
// wholly; fringe.frag blends the partly covered ones over what lies behind). tests/integrated.rs
// measures the result against the pixel-integrated truth.
//
// The outline is taken as straight across the pixel (its radius of curvature is many pixels
// wherever a pixel can be partly covered: a sphere's silhouette of radius rho px bends by
// 1 / (8 rho) px across one pixel), at signed distance s (pixels, > 0: the centre inside)
// with outward unit normal n. Then the covered area is the distribution function of
// dot(x, n) for x uniform in the unit square: the sum of two uniforms of widths |n.x|, |n.y|,
// whose density is a trapezoid.
#ifndef COVERAGE_GLSL
#define COVERAGE_GLSL

// The covered fraction of the unit square centred on the pixel by {x : dot(x, n) < s}.
float box_coverage(float s, vec2 n) {
    float a = max(abs(n.x), abs(n.y)), b = min(abs(n.x), abs(n.y));
    float t = s + 0.5 * (a + b); // distance from the square's outermost corner along -n
    if (t <= 0.0) return 0.0;
    if (t >= a + b) return 1.0;
    if (b < 1e-4) return clamp(t / a, 0.0, 1.0);
    if (t < b) return t * t / (2.0 * a * b);
    if (t <= a) return (t - 0.5 * b) / a;
    float u = a + b - t;
    return 1.0 - u * u / (2.0 * a * b);
}

// Where a sub-sample of the covered part lies on average, as an offset from the pixel centre
// (pixels): the midpoint of the covered extent along n (the square seen along n). Shading at
// it rather than at the centre keeps a sliver from being lit where the shape is not.
vec2 covered_centre(float s, vec2 n) {
    float half_width = 0.5 * (abs(n.x) + abs(n.y));
    float inner = -half_width, outer = clamp(s, -half_width, half_width);
    return n * (0.5 * (inner + outer));
}

// A signed distance in pixels from a smooth function f of the pixel (f = 0 on the outline,
// f < 0 inside) and its screen-space gradient; n is set to the outward normal.
float pixel_distance(float f, vec2 gradient, out vec2 n) {
    float g = length(gradient);
    n = g > 1e-30 ? gradient / g : vec2(1.0, 0.0);
    return g > 1e-30 ? -f / g : (f < 0.0 ? 1e30 : -1e30);
}

// The unit sphere seen from `eye` (object space) along the ray through q (a point on that
// ray): its distance from the centre minus 1, negative where the ray hits the sphere.
float sphere_outline(vec3 q, vec3 eye) {
    vec3 d = q - eye;
    d *= inversesqrt(max(dot(d, d), 1e-30));
    float b = dot(q, d);
    return sqrt(max(dot(q, q) - b * b, 0.0)) - 1.0;
}

// Coverage of the pixel by an outline from its smooth function f (f = 0 on it, f < 0 inside,
// varying per pixel; in uniform control flow: fine derivatives). `centre` is set to
// covered_centre's offset.
float outline_coverage(float f, out vec2 centre) {
    vec2 n;
    float s = pixel_distance(f, vec2(dFdxFine(f), dFdyFine(f)), n);
    centre = covered_centre(s, n);
    return box_coverage(s, n);
}

// Coverage of the pixel by the unit sphere, from the ray through q.
float sphere_coverage(vec3 q, vec3 eye, out vec2 centre) {
    return outline_coverage(sphere_outline(q, eye), centre);
}

// Coverage of the pixel by the unit square |x|, |z| <= 1/2 of the plane y = 0, from q, the
// pixel's ray's point on that plane: each pair of opposite edges as a band, the two
// multiplied (exact away from the corners, within a pixel's corner there). `centre` is the
// covered part's offset, the two bands' combined.
float plane_coverage(vec3 q, out vec2 centre) {
    vec2 nx, nz;
    float fx = abs(q.x) - 0.5, fz = abs(q.z) - 0.5;
    float sx = pixel_distance(fx, vec2(dFdxFine(fx), dFdyFine(fx)), nx);
    float sz = pixel_distance(fz, vec2(dFdxFine(fz), dFdyFine(fz)), nz);
    centre = covered_centre(sx, nx) + covered_centre(sz, nz);
    return box_coverage(sx, nx) * box_coverage(sz, nz);
}

// The unit cube [-1/2, 1/2]^3 and the ray from `eye` through q (slab test): where it enters
// (the last slab entry) and leaves (the first exit), distances along the unit direction d.
vec2 cube_slabs(vec3 q, vec3 eye, out vec3 d) {
    d = q - eye;
    d *= inversesqrt(max(dot(d, d), 1e-30));
    vec3 inv = 1.0 / mix(vec3(1e-20), d, greaterThan(abs(d), vec3(1e-20)));
    vec3 t1 = (vec3(-0.5) - eye) * inv, t2 = (vec3(0.5) - eye) * inv;
    vec3 lo = min(t1, t2), hi = max(t1, t2);
    return vec2(max(max(lo.x, lo.y), lo.z), min(min(hi.x, hi.y), hi.z));
}

// Coverage of the pixel by the unit cube's silhouette (the edges between its faces inside the
// silhouette keep one sample), from the ray through q: the outline function is how far the
// ray misses, the gap between entry and exit (negative where it hits); smooth across each
// silhouette edge, which is all a pixel's coverage needs (at a silhouette corner the two
// edges' bands meet).
float cube_coverage(vec3 q, vec3 eye, out vec2 centre) {
    vec3 d;
    vec2 span = cube_slabs(q, eye, d);
    return outline_coverage(span.x - span.y, centre);
}

// The unit cube's point where the ray from `eye` through q enters it (or, for a ray that
// misses, halfway through the slabs' gap, pulled onto the cube), and the outward axis of the
// face it lies on.
vec3 cube_point(vec3 q, vec3 eye, out vec3 normal) {
    vec3 d;
    vec2 span = cube_slabs(q, eye, d);
    vec3 p = clamp(eye + d * (span.x <= span.y ? span.x : 0.5 * (span.x + span.y)), -0.5, 0.5);
    vec3 a = abs(p);
    normal = a.x >= a.y && a.x >= a.z ? vec3(sign(p.x), 0.0, 0.0)
           : (a.y >= a.z ? vec3(0.0, sign(p.y), 0.0) : vec3(0.0, 0.0, sign(p.z)));
    return p;
}

// A pixel the shape covers this much or more is kept whole in the G-buffer; fringe.frag
// blends every pixel below FRINGE_FULL (a little above, so no pixel falls between the two).
const float GBUFFER_FULL = 0.999;
const float FRINGE_FULL = 0.9995;

#endif
