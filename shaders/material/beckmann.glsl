// The Beckmann microfacet lobe (Walter et al. 2007, "Microfacet Models for Refraction through Rough Surfaces"):
// the distribution of Eq 25, D(m) = exp(-tan^2(theta_m)/a^2) / (pi a^2 cos^4(theta_m)), Smith's separable
// masking-shadowing G = G1(L) G1(E) (Eq 23) with G1 the rational approximation of Eq 27, Schlick's Fresnel and the
// microfacet BRDF of Eq 20, f = F D G / (4 N.L N.E); alpha = roughness^2 as for GGX. numpy twin:
// lookdev/shading/beckmann.py (same names, same clamps). The `beckmann` value of the `specular` choice
// (lookdev/registry/models.py), with its image-based-lighting operations below (the one ladder of specular_ibl.glsl reads
// them as LOBE_*). Policy of the other lobes (equations.md section 7): N.L <= 0 gives 0, N.E clamped to
// [BP_EPS, 1], the half vector N when L = -E.
#include "material/specular.glsl"
#include "material/ggx.glsl"
#include "material/table.glsl"

uniform sampler2D t_beckmann_brdf;          // (A, B) under constant radiance (beckmann.py beckmann_table)
uniform sampler2D t_lobe_taps_beckmann_a;   // the tapped split sum's tables (beckmann.py, lookdev/shading/lobe_taps.py)
uniform sampler2D t_lobe_taps_beckmann_b;
uniform sampler2D t_lobe_fit_beckmann;      // the fitted split sum's (lookdev/shading/lobe_fit.py)

#include "constants.glsl"
const float BECKMANN_ALPHA_MIN = 1.0e-3;   // alpha floor (ggx.ALPHA_MIN): roughness 0 would be a delta lobe

// alpha = max(roughness^2, BECKMANN_ALPHA_MIN).
float beckmann_alpha(float roughness) {
    return max(roughness * roughness, BECKMANN_ALPHA_MIN);
}

// Walter 2007 Eq 25: D(m) = exp(-tan^2/a^2) / (pi a^2 cos^4), tan^2 = |n x m|^2 / (n.m)^2 (fp32 keeps |n x m|^2
// near the mirror direction); 0 for n.m <= 0.
float beckmann_d(float n_dot_h, float sin2_h, float a) {
    if (n_dot_h <= 0.0) return 0.0;
    float c2 = n_dot_h * n_dot_h;
    float a2 = a * a;
    return exp(-sin2_h / (c2 * a2)) / (LOOKDEV_PI * a2 * c2 * c2);
}

// Walter 2007 Eq 27: Smith's G1 for Beckmann, b = 1/(a tan theta):
// (3.535 b + 2.181 b^2)/(1 + 2.276 b + 2.577 b^2) for b < 1.6, else 1; 0 for cos <= 0.
float beckmann_g1(float cos_v, float a) {
    if (cos_v <= 0.0) return 0.0;
    float s = sqrt(max(1.0 - cos_v * cos_v, 0.0));
    if (cos_v >= 1.6 * a * s) return 1.0;
    float b = cos_v / (a * s);
    return (3.535 * b + 2.181 * b * b) / (1.0 + 2.276 * b + 2.577 * b * b);
}

// Beckmann specular per unit irradiance: F D G / (4 N.E) (Walter 2007 Eq 20 times N.L).
vec3 beckmann_radiance(vec3 N, vec3 L, vec3 E, vec3 f0, float roughness) {
    float n_dot_l = dot(N, L);
    if (n_dot_l <= 0.0) return vec3(0.0);
    float n_dot_e = max(dot(N, E), BP_EPS);
    vec3 v = ggx_unit(L) + ggx_unit(E);         // L, E renormalised (ggx_unit)
    vec3 h = dot(v, v) < BP_H_MIN_LENGTH * BP_H_MIN_LENGTH ? N : ggx_unit(v);
    vec3 c = cross(N, h);
    float a = beckmann_alpha(roughness);
    float g = beckmann_g1(n_dot_l, a) * beckmann_g1(n_dot_e, a);
    return (beckmann_d(dot(N, h), dot(c, c), a) * g / (4.0 * n_dot_e)) * schlick(f0, dot(L, h));
}

// The Blinn-Phong power of the same distribution, s = 2/alpha^2 - 2 (Walter 2007 section 5.2, the Phong-Beckmann
// correspondence): the level of the prefiltered chain the lobe reads.
float beckmann_bp_power(float roughness) {
    float a = beckmann_alpha(roughness);
    return max(2.0 / (a * a) - 2.0, 0.0);
}

float beckmann_prefilter_power(float NE, float roughness) {
    return beckmann_bp_power(roughness);
}

// (A, B) of the lobe pre-integrated under constant radiance: column N.E, row roughness (table.glsl).
vec2 beckmann_brdf(float NE, float roughness) {
    return table_lookup(t_beckmann_brdf, vec2(NE, roughness));
}

// The lobe under constant radiance: F0 A + B (the split-sum pre-integration), N.E >= BP_EPS.
vec3 beckmann_ambient(float NE, float roughness, vec3 f0) {
    vec2 ab = beckmann_brdf(max(NE, BP_EPS), roughness);
    return f0 * ab.x + ab.y;
}

vec4 beckmann_tap_a(float NE, float roughness) {
    return table_lookup4(t_lobe_taps_beckmann_a, vec2(NE, roughness));
}

vec4 beckmann_tap_b(float NE, float roughness) {
    return table_lookup4(t_lobe_taps_beckmann_b, vec2(NE, roughness));
}

vec4 beckmann_fit(float NE, float roughness) {
    return table_lookup4(t_lobe_fit_beckmann, vec2(NE, roughness));
}

// cos of a half vector drawn from D(m) n.m: tan^2 = -a^2 ln(1 - u) (Walter 2007 Eq 28).
float beckmann_sample_h(float u, float roughness) {
    float a = beckmann_alpha(roughness);
    return inversesqrt(1.0 - a * a * log(max(1.0 - u, 1e-30)));
}

// The half-vector pdf p_h = D(m) n.m (Walter 2007 Eq 24 with Eq 28's sampling).
float beckmann_pdf_h(float cos_h, float sin2_h, float roughness) {
    return beckmann_d(cos_h, sin2_h, beckmann_alpha(roughness)) * cos_h;
}

// f N.L / p_L without the Fresnel term, up to the constant 4 of the other lobes: G E.h / (4 N.E n.h).
float beckmann_sample_weight(float nl, float ne, float eh, float cos_h, float roughness) {
    float a = beckmann_alpha(roughness);
    return beckmann_g1(nl, a) * beckmann_g1(ne, a) * eh / (4.0 * ne * max(cos_h, 1e-30));
}
