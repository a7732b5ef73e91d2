#version 450
// Post-process pass: contour lines by edge detection on the G-buffer's depth and normals
// (neighbouring pixels, so through samplers, not input attachments), then the sRGB output.
#include "frame.glsl"
#include "depth.glsl"
#include "octahedral.glsl"

layout(set = 1, binding = 0) uniform sampler2D hdr_tex;
layout(set = 1, binding = 1) uniform sampler2D depth_tex;
layout(set = 1, binding = 2) uniform sampler2D normal_tex;

layout(location = 0) out vec4 out_color;

// Pipeline variant: 0 no contours, 1 depth + normals (default), 2 absolute depth (baseline).
layout(constant_id = 0) const int DETECTOR = 0;
// Drawn once per viewport (scissored), so a view's pixels know their view.
layout(push_constant) uniform Push { uint view_index; } push;

struct Sample { bool covered; float w; float z; vec3 n; };

Sample fetch(ivec2 p, ivec2 lo, ivec2 hi, View view) {
    ivec2 q = clamp(p, lo, hi);
    float d = texelFetch(depth_tex, q, 0).r;
    bool reversed = view.depth.z != 0.0;
    Sample s;
    s.covered = covered(d, reversed);
    s.w = inverse_view_z(d, view.depth.x, view.depth.y, reversed);
    s.z = 1.0 / s.w;
    s.n = oct_decode(texelFetch(normal_tex, q, 0).xy);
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
    vec3 color = texelFetch(hdr_tex, p, 0).rgb;
    if (DETECTOR != 0) {
        View view = frame.views[push.view_index];
        ivec2 lo = ivec2(view.viewport.xy);
        ivec2 hi = lo + ivec2(view.viewport.zw) - 1;
        int w = max(int(frame.contour.z), 1);
        Sample c = fetch(p, lo, hi, view);
        if (c.covered) {
            bool absolute = DETECTOR == 2;
            bool edge = false;
            for (int axis = 0; axis < 2 && !edge; ++axis) {
                ivec2 o = axis == 0 ? ivec2(w, 0) : ivec2(0, w);
                Sample a = fetch(p - o, lo, hi, view);
                Sample b = fetch(p + o, lo, hi, view);
                edge = absolute ? edge_absolute(c, a, b) : edge_default(c, a, b);
            }
            if (edge) color = frame.contour_color.rgb;
        }
    }
    // A NaN or Inf never reaches the screen as an undefined value: it shows as magenta,
    // which the stability tests look for.
    if (any(isnan(color)) || any(isinf(color))) color = vec3(1.0, 0.0, 1.0);
    // The target is an sRGB format: the hardware encodes on write.
    out_color = vec4(clamp(color, 0.0, 1.0), 1.0);
}
