// Gotanda 2010 AmbientBRDF (equations.md section 1): the Eq 1 specular pre-integrated under constant radiance,
// R(N.E, s, F0) = F0 A + B, read from the table of lookdev/shading/ambient_brdf.py (numpy twin:
// ambient_brdf_lookup / ambient_specular there). Texture layout: width n_mu, height n_s, RG = (A, B) for the exact
// normalisation; texel (j, i) holds mu = j/(n_mu-1) and s with log2(1+s)/log2(1+S_MAX) = i/(n_s-1), so the first
// and last texel centres lie on mu = 0, 1 and s = 0, S_MAX.
#include "material/specular.glsl"

uniform sampler2D t_ambient_brdf;

const float AMBIENT_BRDF_S_MAX = 1.0e5;

// Row coordinate in [0, 1] of a shininess: t = log2(1 + s)/log2(1 + S_MAX).
float ambient_brdf_t(float s) {
    return log2(1.0 + max(s, 0.0)) / log2(1.0 + AMBIENT_BRDF_S_MAX);
}

// (A, B) at (N.E, s): bilinear between the four surrounding texel centres, clamped to the edge, i.e. GL_LINEAR +
// CLAMP_TO_EDGE at ((x + 0.5)/n_mu, (y + 0.5)/n_s); done from texelFetch in fp32 because hardware filtering
// weights are 8-bit fixed point on many GPUs.
vec2 ambient_brdf(float NE, float s) {
    ivec2 size = textureSize(t_ambient_brdf, 0);
    vec2 xy = vec2(clamp(NE, 0.0, 1.0) * float(size.x - 1), clamp(ambient_brdf_t(s), 0.0, 1.0) * float(size.y - 1));
    ivec2 i0 = min(ivec2(floor(xy)), size - ivec2(2));
    vec2 f = xy - vec2(i0);
    vec2 a = texelFetch(t_ambient_brdf, i0, 0).xy;
    vec2 b = texelFetch(t_ambient_brdf, i0 + ivec2(1, 0), 0).xy;
    vec2 c = texelFetch(t_ambient_brdf, i0 + ivec2(0, 1), 0).xy;
    vec2 d = texelFetch(t_ambient_brdf, i0 + ivec2(1, 1), 0).xy;
    return mix(a * (1.0 - f.x) + b * f.x, c * (1.0 - f.x) + d * f.x, f.y);
}

// Gotanda 2010 AmbientBRDF R(N.E, s, F0) = (F0 A + B) K(s)/K_exact(s): A and B are linear in the normalisation K(s),
// so the linear normalisation rescales the exact table. N.E clamped to [BP_EPS, 1] (the Eq 1 back-facing policy).
vec3 ambient_specular(float NE, float s, vec3 f0) {
    vec2 ab = ambient_brdf(max(NE, BP_EPS), s);
    return (f0 * ab.x + ab.y) * (bp_norm(s) / bp_norm_exact(s));
}
