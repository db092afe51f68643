#version 450 core
// FXAA's edge pass: every pixel is copied, and its depth is 0 on an edge (FXAA 3.11's local-contrast test, render/fxaa_edge.glsl)
// and 1 elsewhere, so that FXAA (render/fxaa.frag), drawn on the far plane with the depth test `>`, shades the
// edge pixels only. A software rasteriser rejects the other pixels before shading, by blocks; a shader that
// discards them instead still runs to its end on llvmpipe (docs/antialiasing.md measures both).
#include "render/fxaa_edge.glsl"
out vec4 o_color;

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    float m, n, s, w, e, range_max, range;
    gl_FragDepth = fxaa_cross(px, m, n, s, w, e, range_max, range) ? 0.0 : 1.0;
    o_color = vec4(texelFetch(t_ldr, px, 0).rgb, 1.0);    // the pixel as it is; FXAA rewrites the edge pixels
}
