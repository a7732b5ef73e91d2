#version 450
#extension GL_EXT_control_flow_attributes : require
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
// Pipeline variant: FXAA 3.11 (Lottes 2011, the "quality" algorithm) on the shaded image and
// the background before contour lines are drawn over it, so lines keep their width and colour.
layout(constant_id = SPEC_FXAA) const bool FXAA = false;
// Pipeline variant: the output image holds the background, copied in before this pass
// (src/render/background.rs, exactly sRGB-encoded), which loads it: a pixel that would show
// only background (nothing covered in its footprint, no line, unchanged by FXAA) is left as it
// is. Else every pixel is written, the background from background_at.
layout(constant_id = SPEC_BACKGROUND_LOADED) const bool BACKGROUND_LOADED = false;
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

bool edge(Sample c, Sample ax, Sample bx, Sample ay, Sample by) {
    return DETECTOR == DETECTOR_ABSOLUTE_DEPTH
        ? edge_absolute(c, ax, bx) || edge_absolute(c, ay, by)
        : edge_default(c, ax, bx) || edge_default(c, ay, by);
}

// The colour of G-buffer pixel q before contours: shaded where covered, else the background
// (the view's edge pixels repeat at its border).
vec3 color_at(ivec2 q, ivec2 lo, ivec2 hi) {
    q = clamp(q, lo, hi);
    vec4 hdr = texelFetch(hdr_tex, q, 0);
    return hdr.a > 0.0 ? display_color(hdr.rgb) : background_at(float(q.y) + 0.5);
}

// FXAA's luma: of the gamma-2 encoded colour (close to perceptual), as FXAA expects.
float luma_of(vec3 c) {
    return dot(sqrt(clamp(c, 0.0, 1.0)), vec3(0.299, 0.587, 0.114));
}

float luma_at(ivec2 q, ivec2 lo, ivec2 hi) {
    return luma_of(color_at(q, lo, hi));
}

// FXAA 3.11 quality: the thresholds of its "quality" presets, sub-pixel blending at 0.5 (its
// "sharper" setting: at the default 0.75 the wood grain blurred more, FLIP rose); the edge search in whole-texel
// steps reaching 1, 3 and 7 pixels (preset 10 reaches 1.5, 4.5 and 16.5), each tap the mean of
// the texel and the one across (the reference's bilinear tap halfway between the rows).
const float FXAA_EDGE_THRESHOLD = 0.166;
const float FXAA_EDGE_THRESHOLD_MIN = 0.0833;
const float FXAA_SUBPIX = 0.5;

// A texel fetch is what costs on a CPU rasterizer, so the pixel's 2x2 quad supplies what it
// can of the 3x3 luma neighbourhood: fine derivatives give the luma of the pixel's
// horizontal, vertical and diagonal partners, and of the partners of the two neighbours
// fetched across from them; the far corner is fetched only on an edge. (Selects, not an
// indexed array: a runtime index would put the array in memory on every lane.)
vec3 fxaa(ivec2 p, ivec2 lo, ivec2 hi, vec3 color_m) {
    float m = luma_of(color_m);
    // Towards the quad partners: +1 on an even column (row), -1 on an odd one.
    bool ex = (p.x & 1) == 0, ey = (p.y & 1) == 0;
    float sx = ex ? 1.0 : -1.0, sy = ey ? 1.0 : -1.0;
    // In uniform control flow: the partner's value is v + d on an even lane, v - d on an odd.
    float px = m + sx * dFdxFine(m);
    float py = m + sy * dFdyFine(m);
    float pxy = px + sy * dFdyFine(px);
    float bx = luma_at(p + ivec2(ex ? -1 : 1, 0), lo, hi);
    float by = luma_at(p + ivec2(0, ey ? -1 : 1), lo, hi);
    float bx_y = bx + sy * dFdyFine(bx);   // at (-sx, sy)
    float by_x = by + sx * dFdxFine(by);   // at (sx, -sy)
    float e = ex ? px : bx, w = ex ? bx : px;
    float s = ey ? py : by, n = ey ? by : py;
    float range_max = max(max(max(n, s), max(w, e)), m);
    float range_min = min(min(min(n, s), min(w, e)), m);
    float range = range_max - range_min;
    if (range < max(FXAA_EDGE_THRESHOLD_MIN, range_max * FXAA_EDGE_THRESHOLD)) return color_m;
    float far = luma_at(p - ivec2(int(sx), int(sy)), lo, hi);   // at (-sx, -sy)
    // Corner (dx, dy) from which of the four it is relative to the partner side.
    float se = ex ? (ey ? pxy : by_x) : (ey ? bx_y : far);
    float ne = ex ? (ey ? by_x : pxy) : (ey ? far : bx_y);
    float sw = ex ? (ey ? bx_y : far) : (ey ? pxy : by_x);
    float nw = ex ? (ey ? far : bx_y) : (ey ? by_x : pxy);
    // Edge direction: horizontal (the step across it is vertical) or vertical.
    float edge_horz = abs(nw - 2.0 * w + sw) + 2.0 * abs(n - 2.0 * m + s) + abs(ne - 2.0 * e + se);
    float edge_vert = abs(nw - 2.0 * n + ne) + 2.0 * abs(w - 2.0 * m + e) + abs(sw - 2.0 * s + se);
    bool horz = edge_horz >= edge_vert;
    // Sub-pixel aliasing: how far the 3x3 low-pass differs from the centre.
    float subpix_a = 2.0 * (n + s + w + e) + (nw + ne + sw + se);
    float subpix_c = clamp(abs(subpix_a / 12.0 - m) / range, 0.0, 1.0);
    float subpix_f = (-2.0 * subpix_c + 3.0) * subpix_c * subpix_c;
    float luma_n = horz ? n : w, luma_s = horz ? s : e;
    float gradient_n = luma_n - m, gradient_s = luma_s - m;
    bool pair_n = abs(gradient_n) >= abs(gradient_s);
    float gradient = max(abs(gradient_n), abs(gradient_s));
    ivec2 across = horz ? ivec2(0, pair_n ? -1 : 1) : ivec2(pair_n ? -1 : 1, 0);
    ivec2 along = horz ? ivec2(1, 0) : ivec2(0, 1);
    float half_nn = 0.5 * ((pair_n ? luma_n : luma_s) + m);
    bool m_below = m - half_nn < 0.0;
    float scaled = 0.25 * gradient;
    // Walk both ways along the edge, halfway between the row and the row across, to its ends;
    // the first taps lie in the 3x3.
    float first_n = horz ? w + (pair_n ? nw : sw) : n + (pair_n ? nw : ne);
    float first_p = horz ? e + (pair_n ? ne : se) : s + (pair_n ? sw : se);
    float end_n = 0.5 * first_n - half_nn, end_p = 0.5 * first_p - half_nn;
    bool done_n = abs(end_n) >= scaled, done_p = abs(end_p) >= scaled;
    int dist_n = 1, dist_p = 1;
    [[unroll]] for (int step = 2; step <= 4; step *= 2) {
        if (!done_n) {
            dist_n += step;
            ivec2 q = p - along * dist_n;
            end_n = 0.5 * (luma_at(q, lo, hi) + luma_at(q + across, lo, hi)) - half_nn;
            done_n = abs(end_n) >= scaled;
        }
        if (!done_p) {
            dist_p += step;
            ivec2 q = p + along * dist_p;
            end_p = 0.5 * (luma_at(q, lo, hi) + luma_at(q + across, lo, hi)) - half_nn;
            done_p = abs(end_p) >= scaled;
        }
    }
    // Distances in pixels from this pixel to the span's ends, as FXAA measures them.
    float dn = float(dist_n), dp = float(dist_p);
    bool toward_n = dn < dp;
    bool good = ((toward_n ? end_n : end_p) < 0.0) != m_below;
    float offset = good ? 0.5 - min(dn, dp) / (dn + dp) : 0.0;
    offset = max(offset, subpix_f * subpix_f * FXAA_SUBPIX);
    // The reference's bilinear tap `offset` pixels across: a blend with the neighbour there.
    return mix(color_m, color_at(p + across, lo, hi), clamp(offset, 0.0, 1.0));
}

// One output pixel from one G-buffer pixel (no supersampling); `only_background`: nothing
// but the background shows in it.
vec3 single(ivec2 p, ivec2 lo, ivec2 hi, out bool only_background) {
    // The shading subpass wrote covered pixels with alpha 1 over the cleared alpha 0; the
    // rest is the background gradient.
    // (Clamped to the view: a helper lane outside it stands in for the edge pixel, which the
    // FXAA's quad derivatives rely on.)
    vec4 hdr = texelFetch(hdr_tex, clamp(p, lo, hi), 0);
    bool covered = hdr.a > 0.0;
    // Premultiplied over the background: the analytic anti-aliasing's fringe leaves the
    // covered fraction in alpha (a view beside one with contour lines goes through here).
    vec3 color = over_background(hdr, gl_FragCoord.y);
    // Lines are drawn on covered pixels only.
    only_background = !covered;
    // Outside any branch: the neighbourhood comes partly from quad derivatives.
    if (FXAA) {
        vec3 blended = fxaa(p, lo, hi, color);
        only_background = only_background && blended == color;
        color = blended;
    }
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

// One output pixel from its SUPERSAMPLE x SUPERSAMPLE G-buffer pixels, box-filtered;
// `only_background`: none of them is covered (lines are drawn on covered ones only).
vec3 supersampled(ivec2 p, ivec2 lo, ivec2 hi, out bool only_background) {
    int w = max(int(frame.contour.z), 1) * SUPERSAMPLE;
    vec3 sum = vec3(0.0);
    only_background = true;
    for (int j = 0; j < SUPERSAMPLE; ++j) {
        for (int i = 0; i < SUPERSAMPLE; ++i) {
            ivec2 q = p * SUPERSAMPLE + ivec2(i, j);
            vec4 hdr = texelFetch(hdr_tex, q, 0);
            only_background = only_background && hdr.a <= 0.0;
            vec3 color = hdr.a > 0.0 ? display_color(hdr.rgb) : background_at(float(q.y) + 0.5);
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
    bool only_background;
    vec3 color = SUPERSAMPLE == 1 ? single(p, lo, hi, only_background) : supersampled(p, lo, hi, only_background);
    // The copied background is already there (after every derivative: FXAA's quad needs
    // this lane).
    if (BACKGROUND_LOADED && only_background) discard;
    // A NaN or Inf never reaches the screen as an undefined value: it shows as magenta,
    // which the stability tests look for.
    if (any(isnan(color)) || any(isinf(color))) color = vec3(1.0, 0.0, 1.0);
    // The target is an sRGB format: the hardware encodes on write.
    out_color = vec4(clamp(color, 0.0, 1.0), 1.0);
}
