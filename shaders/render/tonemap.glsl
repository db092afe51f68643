// Tone-mapping operators and the sRGB encoding; the numpy twin is lookdev/shading/tonemap.py.

vec3 tonemap_linear(vec3 x) { return clamp(x, 0.0, 1.0); }

// Reinhard et al. 2002, "Photographic Tone Reproduction", Eq 3 on each channel.
vec3 tonemap_reinhard(vec3 x) { return x / (1.0 + x); }

// Narkowicz 2015, "ACES Filmic Tone Mapping Curve" (fit of the ACES RRT+ODT, input pre-scaled by 0.6).
vec3 tonemap_aces(vec3 x) {
    x *= 0.6;
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

// Khronos PBR Neutral tone mapper (Khronos 3D Commerce, 2024 reference implementation).
vec3 tonemap_neutral(vec3 color) {
    const float start_compression = 0.8 - 0.04;
    const float desaturation = 0.15;
    float x = min(color.r, min(color.g, color.b));
    float offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
    color -= offset;
    float peak = max(color.r, max(color.g, color.b));
    if (peak < start_compression) return color;
    const float d = 1.0 - start_compression;
    float new_peak = 1.0 - d * d / (peak + d - start_compression);
    color *= new_peak / peak;
    float g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
    return mix(color, vec3(new_peak), g);
}

// Wrensch 2023, "Minimal AgX Implementation" (iolite-engine.com/blog_posts/minimal_agx_implementation), a fit of
// Troy Sobotka's AgX (Blender 4's default view transform), default look: inset matrix, log2 encoding of
// [2^-10, 2^6.5] x middle grey 0.18, the sixth-order fit of the default contrast sigmoid, outset matrix, 2.2 power.
vec3 agx_contrast(vec3 x) {
    vec3 x2 = x * x;
    vec3 x4 = x2 * x2;
    return 15.5 * x4 * x2 - 40.14 * x4 * x + 31.96 * x4 - 6.868 * x2 * x + 0.4298 * x2 + 0.1191 * x - 0.00232;
}

vec3 tonemap_agx(vec3 color) {
    const mat3 inset = mat3(0.842479062253094, 0.0423282422610123, 0.0423756549057051,
                            0.0784335999999992, 0.878468636469772, 0.0784336,
                            0.0792237451477643, 0.0791661274605434, 0.879142973793104);
    const mat3 outset = mat3(1.19687900512017, -0.0528968517574562, -0.0529716355144438,
                             -0.0980208811401368, 1.15190312990417, -0.0980434501171241,
                             -0.0990297440797205, -0.0989611768448433, 1.15107367264116);
    const float min_ev = -12.47393;   // log2(2^-10 0.18)
    const float max_ev = 4.026069;    // log2(2^6.5 0.18)
    vec3 v = clamp(log2(max(inset * color, vec3(1e-10))), min_ev, max_ev);
    v = agx_contrast((v - min_ev) / (max_ev - min_ev));
    return clamp(pow(max(outset * v, vec3(0.0)), vec3(2.2)), 0.0, 1.0);
}

// IEC 61966-2-1 sRGB encoding.
vec3 srgb_encode(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}
