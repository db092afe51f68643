// Gotanda 2010 AmbientBRDF (equations.md section 1): the Eq 1 specular pre-integrated under constant radiance,
// R(N.E, s, F0) = F0 A + B, read from the table of lookdev/shading/ambient_brdf.py (numpy twin:
// ambient_brdf_lookup / ambient_specular there). Texture layout: width n_mu, height n_s, RG = (A, B) for the exact
// normalisation; texel (j, i) holds mu = j/(n_mu-1) and s with log2(1+s)/log2(1+S_MAX) = i/(n_s-1), so the first
// and last texel centres lie on mu = 0, 1 and s = 0, S_MAX.
#include "material/specular.glsl"
#include "material/table.glsl"

uniform sampler2D t_ambient_brdf;

#include "constants.glsl"
const float AMBIENT_BRDF_S_MAX = LOOKDEV_S_MAX;

// Row coordinate in [0, 1] of a shininess: t = log2(1 + s)/log2(1 + S_MAX).
float ambient_brdf_t(float s) {
    return log2(1.0 + max(s, 0.0)) / log2(1.0 + AMBIENT_BRDF_S_MAX);
}

// (A, B) at (N.E, s) (table.glsl: bilinear between texel centres, clamped to the edge).
vec2 ambient_brdf(float NE, float s) {
    return table_lookup(t_ambient_brdf, vec2(NE, ambient_brdf_t(s)));
}

// Gotanda 2010 AmbientBRDF R(N.E, s, F0) = (F0 A + B) K(s)/K_exact(s): A and B are linear in the normalisation K(s),
// so the linear normalisation rescales the exact table. N.E clamped to [BP_EPS, 1] (the Eq 1 back-facing policy).
vec3 ambient_specular(float NE, float s, vec3 f0) {
    vec2 ab = ambient_brdf(max(NE, BP_EPS), s);
    return (f0 * ab.x + ab.y) * (bp_norm(s) / bp_norm_exact(s));
}
