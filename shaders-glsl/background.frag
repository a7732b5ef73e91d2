#version 450
// Subpass 1 of the direct G-buffer pass (a frame with nothing for the post-process pass to
// do): the background gradient where nothing was drawn. A read-only depth test passes only the
// pixels still at the cleared depth (the triangle lies at that depth), before the shader runs.
#include "frame.glsl"

layout(location = 0) out vec4 out_color;
#ifdef MSAA
// MSAA's direct pass (background_ms.frag) also has the single-sample surface: uncovered here.
layout(location = 1) out uvec2 out_surface;
#endif

layout(early_fragment_tests) in;

void main() {
    // As the post pass draws it: the full image's gradient, a tile's rows offset.
    vec3 color = background_at(gl_FragCoord.y);
    // The target is an sRGB format: the hardware encodes on write.
    out_color = vec4(clamp(color, 0.0, 1.0), 1.0);
#ifdef MSAA
    out_surface = uvec2(0u);
#endif
}
