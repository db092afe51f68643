#version 450 core
// FXAA 3.11, quality preset 12 (Lottes 2009/2011, "FXAA", NVIDIA white paper and FXAA 3.11 source), on the
// display-referred image (after tone mapping and the sRGB encoding, as the algorithm expects): a pixel whose
// 3x3 neighbourhood has local luma contrast above the edge thresholds is resampled across its edge, by the
// distance to the edge's ends found along it in 5 steps (1, 1.5, 2, 4, 12 texels), blended with the sub-pixel
// term (3x3 low pass) for sub-pixel features. Luma is Rec. 601 of the encoded colour, written into alpha by
// the display pass. The same shader serves the viewer while moving and a one-sample headless render
// (lookdev/render/renderer.py, aa_motion = fxaa).
#include "render/fxaa_edge.glsl"
uniform vec2 u_rcp_frame;       // 1 / image size
out vec4 o_color;

const float SUBPIX = 0.75;              // the sub-pixel term's amount (FXAA 3.11 default)
const int STEPS = 5;
const float STEP[5] = float[5](1.0, 1.5, 2.0, 4.0, 12.0);

float luma_at(vec2 uv) { return textureLod(t_ldr, uv, 0.0).a; }       // the edge search: between texels

// Drawn depth-tested against the edge pass's marks (render/fxaa_edges.frag): only edge pixels run this.
void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec2 pos = gl_FragCoord.xy * u_rcp_frame;
    float m, n, s, w, e, range_max, range;
    fxaa_cross(px, m, n, s, w, e, range_max, range);
    float nw = luma_px(px, ivec2(-1, -1)), se = luma_px(px, ivec2(1, 1));
    float ne = luma_px(px, ivec2(1, -1)), sw = luma_px(px, ivec2(-1, 1));
    // the edge's orientation: second differences across rows against across columns (weighted 1-2-1)
    float edge_horz = abs(nw + sw - 2.0 * w) + 2.0 * abs(n + s - 2.0 * m) + abs(ne + se - 2.0 * e);
    float edge_vert = abs(nw + ne - 2.0 * n) + 2.0 * abs(w + e - 2.0 * m) + abs(sw + se - 2.0 * s);
    bool horz = edge_horz >= edge_vert;
    // the sub-pixel term: how far the centre stands out of its 3x3 low pass (weights 2 for sides, 1 corners)
    float lowpass = (2.0 * (n + s + w + e) + (nw + ne + sw + se)) / 12.0;
    float subpix_c = clamp(abs(lowpass - m) / range, 0.0, 1.0);
    float subpix = (-2.0 * subpix_c + 3.0) * subpix_c * subpix_c;    // smoothstep
    subpix = subpix * subpix * SUBPIX;
    // the two neighbours across the edge; step towards the one with the larger gradient
    float l1 = horz ? n : w, l2 = horz ? s : e;
    float g1 = l1 - m, g2 = l2 - m;
    bool pair1 = abs(g1) >= abs(g2);
    float gradient_scaled = 0.25 * max(abs(g1), abs(g2));
    float step_len = horz ? u_rcp_frame.y : u_rcp_frame.x;
    if (pair1) step_len = -step_len;
    float luma_pair = 0.5 * ((pair1 ? l1 : l2) + m);              // the edge's mid luma
    vec2 pos_b = pos;
    if (horz) pos_b.y += 0.5 * step_len; else pos_b.x += 0.5 * step_len;
    vec2 along = horz ? vec2(u_rcp_frame.x, 0.0) : vec2(0.0, u_rcp_frame.y);
    // walk both ways along the edge until the luma leaves the edge's mid luma by a quarter of its gradient
    vec2 pos_n = pos_b - along * STEP[0], pos_p = pos_b + along * STEP[0];
    float end_n = luma_at(pos_n) - luma_pair, end_p = luma_at(pos_p) - luma_pair;
    bool done_n = abs(end_n) >= gradient_scaled, done_p = abs(end_p) >= gradient_scaled;
    for (int i = 1; i < STEPS && !(done_n && done_p); ++i) {
        if (!done_n) { pos_n -= along * STEP[i]; end_n = luma_at(pos_n) - luma_pair; }
        if (!done_p) { pos_p += along * STEP[i]; end_p = luma_at(pos_p) - luma_pair; }
        done_n = done_n || abs(end_n) >= gradient_scaled;
        done_p = done_p || abs(end_p) >= gradient_scaled;
    }
    float dst_n = horz ? pos.x - pos_n.x : pos.y - pos_n.y;
    float dst_p = horz ? pos_p.x - pos.x : pos_p.y - pos.y;
    bool nearer_n = dst_n < dst_p;
    float dst = min(dst_n, dst_p);
    // only an end whose luma lies on the other side of the mid luma than the centre's bounds the span
    bool centre_below = m - luma_pair < 0.0;
    bool good = ((nearer_n ? end_n : end_p) < 0.0) != centre_below;
    float offset = good ? 0.5 - dst / (dst_n + dst_p) : 0.0;
    offset = max(offset, subpix);
    vec2 uv = pos;
    if (horz) uv.y += offset * step_len; else uv.x += offset * step_len;
    o_color = vec4(textureLod(t_ldr, uv, 0.0).rgb, 1.0);
}
