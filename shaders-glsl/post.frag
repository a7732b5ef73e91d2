#version 450
// Post-process pass: contour lines by edge detection on the G-buffer's depth (as 1/z) and
// normals (neighbouring pixels, so through samplers, not input attachments), the box filter
// of supersampled G-buffer pixels, then the sRGB output.
#include "frame.glsl"
#include "surface.glsl"

layout(set = 1, binding = 0) uniform sampler2D hdr_tex;
layout(set = 1, binding = 1) uniform usampler2D surface_tex;

layout(location = 0) out vec4 out_color;

// Pipeline variant: DETECTOR_NONE, DETECTOR_DEPTH_NORMAL (default) or DETECTOR_ABSOLUTE_DEPTH
// (the weak baseline).
layout(constant_id = SPEC_DETECTOR) const int DETECTOR = DETECTOR_NONE;
// Pipeline variant: contour lines wider than 1 px (neighbours `width` pixels away, all
// fetched). At 1 px the neighbour inside the pixel's 2x2 quad comes from a fine derivative
// of the centre sample instead of a fetch: 3 fetches per pixel, not 5.
layout(constant_id = SPEC_WIDE) const bool WIDE = false;
// Pipeline variant: G-buffer pixels per output pixel along each axis. Above 1 every G-buffer
// pixel gets its background or contour colour, the contour detector's neighbours SUPERSAMPLE
// times further away (the line keeps its width in output pixels), and the output pixel is
// their mean in linear light: a box filter over the pixel's square.
layout(constant_id = SPEC_SUPERSAMPLE) const int SUPERSAMPLE = 1;
// Drawn once per viewport (scissored), so a view's pixels know their view.
layout(push_constant) uniform Push { uint view_index; } push;

struct Sample { bool covered; float w; float z; vec3 n; };

Sample sample_of(vec3 n, float w) {
    Sample s;
    s.covered = surface_covered(w);
    s.w = w;
    s.z = 1.0 / w;
    s.n = n;
    return s;
}

Sample fetch(ivec2 p, ivec2 lo, ivec2 hi) {
    uvec2 t = texelFetch(surface_tex, clamp(p, lo, hi), 0).xy;
    return sample_of(surface_normal(t), surface_w(t));
}

// The quad partner's sample from the centre's: v + d on an even row or column (the partner
// follows), v - d on an odd one. Every lane of the quad fetched its own clamped texel (a
// helper lane outside the view fetched the clamped edge), so this equals fetching the
// partner with the same clamp.
Sample partner(Sample c, vec4 d, bool even) {
    vec4 v = vec4(c.n, c.w) + (even ? d : -d);
    return sample_of(v.xyz, v.w);
}

// Depth + normals (default): silhouettes against the background, depth discontinuities by a
// relative second difference of 1/z (zero on any plane, at any angle or distance), creases by
// the angle between neighbouring normals.
bool edge_default(Sample c, Sample a, Sample b) {
    if (!a.covered || !b.covered) return true;
    if (abs(a.w + b.w - 2.0 * c.w) > frame.contour.x * c.w) return true;
    return dot(c.n, a.n) < frame.contour.y || dot(c.n, b.n) < frame.contour.y;
}

// The weak baseline: absolute jumps of linear depth only (fires on grazing and distant planes).
bool edge_absolute(Sample c, Sample a, Sample b) {
    if (!a.covered || !b.covered) return true;
    return abs(a.z - c.z) > frame.options.z || abs(b.z - c.z) > frame.options.z;
}

// The background gradient at G-buffer row `row` (a pixel centre, in the tile's rows).
vec3 background(float row) {
    return mix(frame.background_top.rgb, frame.background_bottom.rgb, (row + frame.options.y) * frame.extent.w);
}

bool edge(Sample c, Sample ax, Sample bx, Sample ay, Sample by) {
    return DETECTOR == DETECTOR_ABSOLUTE_DEPTH
        ? edge_absolute(c, ax, bx) || edge_absolute(c, ay, by)
        : edge_default(c, ax, bx) || edge_default(c, ay, by);
}

// One output pixel from one G-buffer pixel (no supersampling).
vec3 single(ivec2 p, ivec2 lo, ivec2 hi) {
    // The shading subpass wrote covered pixels with alpha 1 over the cleared alpha 0; the
    // rest is the background gradient.
    vec4 hdr = texelFetch(hdr_tex, p, 0);
    bool covered = hdr.a > 0.0;
    vec3 color = covered ? hdr.rgb : background(gl_FragCoord.y);
    if (DETECTOR != DETECTOR_NONE) {
        // Outside any branch: derivatives need the whole quad in uniform control flow.
        Sample c = fetch(p, lo, hi);
        // Straight-line code: a loop costs lavapipe its mask bookkeeping on every pixel.
        // The detectors are symmetric in the two neighbours of an axis.
        Sample ax, bx, ay, by;
        if (WIDE) {
            int w = max(int(frame.contour.z), 1);
            ax = fetch(p - ivec2(w, 0), lo, hi); bx = fetch(p + ivec2(w, 0), lo, hi);
            ay = fetch(p - ivec2(0, w), lo, hi); by = fetch(p + ivec2(0, w), lo, hi);
        } else {
            vec4 v = vec4(c.n, c.w);
            bool even_x = (p.x & 1) == 0, even_y = (p.y & 1) == 0;
            ax = partner(c, dFdxFine(v), even_x);
            ay = partner(c, dFdyFine(v), even_y);
            bx = fetch(p + ivec2(even_x ? -1 : 1, 0), lo, hi);
            by = fetch(p + ivec2(0, even_y ? -1 : 1), lo, hi);
        }
        if (covered && edge(c, ax, bx, ay, by)) color = frame.contour_color.rgb;
    }
    return color;
}

// One output pixel from its SUPERSAMPLE x SUPERSAMPLE G-buffer pixels, box-filtered.
vec3 supersampled(ivec2 p, ivec2 lo, ivec2 hi) {
    int w = max(int(frame.contour.z), 1) * SUPERSAMPLE;
    vec3 sum = vec3(0.0);
    for (int j = 0; j < SUPERSAMPLE; ++j) {
        for (int i = 0; i < SUPERSAMPLE; ++i) {
            ivec2 q = p * SUPERSAMPLE + ivec2(i, j);
            vec4 hdr = texelFetch(hdr_tex, q, 0);
            vec3 color = hdr.a > 0.0 ? hdr.rgb : background(float(q.y) + 0.5);
            if (DETECTOR != DETECTOR_NONE && hdr.a > 0.0) {
                Sample c = fetch(q, lo, hi);
                Sample ax = fetch(q - ivec2(w, 0), lo, hi), bx = fetch(q + ivec2(w, 0), lo, hi);
                Sample ay = fetch(q - ivec2(0, w), lo, hi), by = fetch(q + ivec2(0, w), lo, hi);
                if (edge(c, ax, bx, ay, by)) color = frame.contour_color.rgb;
            }
            sum += color;
        }
    }
    return sum / float(SUPERSAMPLE * SUPERSAMPLE);
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    View view = frame.views[push.view_index];
    // The view's G-buffer pixels, where the detector's fetches clamp.
    ivec2 lo = ivec2(view.viewport.xy);
    ivec2 hi = lo + ivec2(view.viewport.zw) - 1;
    vec3 color = SUPERSAMPLE == 1 ? single(p, lo, hi) : supersampled(p, lo, hi);
    // A NaN or Inf never reaches the screen as an undefined value: it shows as magenta,
    // which the stability tests look for.
    if (any(isnan(color)) || any(isinf(color))) color = vec3(1.0, 0.0, 1.0);
    // The target is an sRGB format: the hardware encodes on write.
    out_color = vec4(clamp(color, 0.0, 1.0), 1.0);
}
