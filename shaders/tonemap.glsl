// Tone-mapping operators and the sRGB encoding; the numpy twin is lookdev/tonemap.py.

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

// IEC 61966-2-1 sRGB encoding.
vec3 srgb_encode(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}
