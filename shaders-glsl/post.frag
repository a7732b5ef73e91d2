#version 450
// Post-process pass: contour lines by edge detection on the G-buffer's depth (as 1/z) and
// normals (neighbouring pixels, so through samplers, not input attachments), then the sRGB
// output.
#include "frame.glsl"
#include "surface.glsl"

layout(set = 1, binding = 0) uniform sampler2D hdr_tex;
layout(set = 1, binding = 1) uniform usampler2D surface_tex;

layout(location = 0) out vec4 out_color;

// Pipeline variant: 0 no contours, 1 depth + normals (default), 2 absolute depth (baseline).
layout(constant_id = 0) const int DETECTOR = 0;
// Drawn once per viewport (scissored), so a view's pixels know their view.
layout(push_constant) uniform Push { uint view_index; } push;

struct Sample { bool covered; float w; float z; vec3 n; };

Sample fetch(ivec2 p, ivec2 lo, ivec2 hi) {
    uvec2 t = texelFetch(surface_tex, clamp(p, lo, hi), 0).xy;
    Sample s;
    s.covered = surface_covered(t);
    s.w = surface_w(t);
    s.z = 1.0 / s.w;
    s.n = surface_normal(t);
    return s;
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

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    View view = frame.views[push.view_index];
    ivec2 lo = ivec2(view.viewport.xy);
    ivec2 hi = lo + ivec2(view.viewport.zw) - 1;
    // The shading subpass wrote covered pixels with alpha 1 over the cleared alpha 0; the
    // rest is the background gradient.
    vec4 hdr = texelFetch(hdr_tex, p, 0);
    bool covered = hdr.a > 0.0;
    float y = gl_FragCoord.y * frame.extent.w;
    vec3 color = covered ? hdr.rgb : mix(frame.background_top.rgb, frame.background_bottom.rgb, y);
    if (DETECTOR != 0 && covered) {
        Sample c = fetch(p, lo, hi);
        int w = max(int(frame.contour.z), 1);
        // Straight-line code: a loop costs lavapipe its mask bookkeeping on every pixel.
        Sample left = fetch(p - ivec2(w, 0), lo, hi), right = fetch(p + ivec2(w, 0), lo, hi);
        Sample down = fetch(p - ivec2(0, w), lo, hi), up = fetch(p + ivec2(0, w), lo, hi);
        bool edge = DETECTOR == 2
            ? edge_absolute(c, left, right) || edge_absolute(c, down, up)
            : edge_default(c, left, right) || edge_default(c, down, up);
        if (edge) color = frame.contour_color.rgb;
    }
    // A NaN or Inf never reaches the screen as an undefined value: it shows as magenta,
    // which the stability tests look for.
    if (any(isnan(color)) || any(isinf(color))) color = vec3(1.0, 0.0, 1.0);
    // The target is an sRGB format: the hardware encodes on write.
    out_color = vec4(clamp(color, 0.0, 1.0), 1.0);
}
