#version 450 core
// Display transform: exposure, a tone-mapping operator chosen by TONEMAP_MODE, then the sRGB encoding.
// The numpy twin is lookdev/shading/tonemap.py; tests compare them.
#include "render/tonemap.glsl"

uniform sampler2D t_hdr;
uniform float u_exposure;    // EV
uniform int u_mark_nonfinite;   // debug view: non-finite (NaN, Inf) pixels painted magenta
in vec2 v_uv;
out vec4 o_color;

void main() {
    // the HDR image has the output's size: fetch the pixel itself (a filtered read would spread a NaN)
    vec3 raw = texelFetch(t_hdr, ivec2(gl_FragCoord.xy), 0).rgb;
    if (u_mark_nonfinite != 0 && (any(isnan(raw)) || any(isinf(raw)))) {
        o_color = vec4(1.0, 0.0, 1.0, LUMA_ALPHA != 0 ? 0.413 : 1.0);   // (magenta's luma for FXAA)
        return;
    }
    vec3 hdr = max(raw, vec3(0.0)) * exp2(u_exposure);
#if TONEMAP_MODE == TONEMAP_LINEAR
    vec3 ldr = tonemap_linear(hdr);
#elif TONEMAP_MODE == TONEMAP_REINHARD
    vec3 ldr = tonemap_reinhard(hdr);
#elif TONEMAP_MODE == TONEMAP_ACES
    vec3 ldr = tonemap_aces(hdr);
#elif TONEMAP_MODE == TONEMAP_NEUTRAL
    vec3 ldr = tonemap_neutral(hdr);
#else
    vec3 ldr = tonemap_agx(hdr);
#endif
    vec3 encoded = srgb_encode(ldr);
#if LUMA_ALPHA
    o_color = vec4(encoded, dot(encoded, vec3(0.299, 0.587, 0.114)));   // FXAA's luma (fxaa.frag)
#else
    o_color = vec4(encoded, 1.0);
#endif
}
