// FXAA 3.11's local-contrast test (Lottes 2009/2011, "FXAA", NVIDIA white paper and FXAA 3.11 source, quality path):
// a pixel is on an edge when the luma range of its cross (itself and its four neighbours) reaches the larger of an
// absolute threshold and a fraction of its brightest luma. Shared by the edge pass (render/fxaa_edges.frag), which
// marks the pixels FXAA shades, and FXAA itself (render/fxaa.frag).
uniform sampler2D t_ldr;        // encoded colour with its luma in alpha (tonemap.frag, LUMA_ALPHA), bilinear, clamped

const float EDGE_THRESHOLD = 0.166;     // least local contrast, relative to the brightest neighbour
const float EDGE_THRESHOLD_MIN = 0.0833;  // least local contrast, absolute (dark areas)

ivec2 g_last;
float luma_px(ivec2 p, ivec2 o) { return texelFetch(t_ldr, clamp(p + o, ivec2(0), g_last), 0).a; }

// The cross's lumas (m: the pixel; n, s: the rows below and above in texel order; w, e) and its range; true on an
// edge (FXAA 3.11's early exit, inverted).
bool fxaa_cross(ivec2 px, out float m, out float n, out float s, out float w, out float e, out float range_max,
                out float range) {
    g_last = textureSize(t_ldr, 0) - 1;
    m = texelFetch(t_ldr, px, 0).a;
    n = luma_px(px, ivec2(0, -1));
    s = luma_px(px, ivec2(0, 1));
    w = luma_px(px, ivec2(-1, 0));
    e = luma_px(px, ivec2(1, 0));
    range_max = max(max(max(n, s), max(w, e)), m);
    float range_min = min(min(min(n, s), min(w, e)), m);
    range = range_max - range_min;
    return range >= max(EDGE_THRESHOLD_MIN, range_max * EDGE_THRESHOLD);
}
