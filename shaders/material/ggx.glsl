// GGX specular: the Trowbridge-Reitz distribution (Walter et al. 2007, Eq 33) with Smith height-correlated
// masking-shadowing (Heitz 2014, Eq 99) and Schlick's Fresnel; alpha = roughness^2 (the glTF / Filament convention).
// numpy twin: lookdev/shading/ggx.py (same names, same clamps). The `ggx` value of the `specular` choice
// (lookdev/registry/models.py). Policy of the Blinn-Phong lobe (equations.md section 7): N.L <= 0 gives 0, N.E is clamped to
// [BP_EPS, 1], the half vector is N when L = -E.
#include "material/specular.glsl"
#include "material/table.glsl"

uniform sampler2D t_ggx_brdf;

#include "constants.glsl"
const float GGX_ALPHA_MIN = 1.0e-3;   // alpha floor: roughness 0 would be a delta lobe
const float GGX_PI = LOOKDEV_PI;

// alpha = max(roughness^2, GGX_ALPHA_MIN).
float ggx_alpha(float roughness) {
    return max(roughness * roughness, GGX_ALPHA_MIN);
}

// Walter 2007 Eq 33, D(h) = a^2 / (pi ((n.h)^2 (a^2 - 1) + 1)^2), written a^2 / (pi (|n x h|^2 + (n.h)^2 a^2)^2)
// so that fp32 keeps 1 - (n.h)^2 = |n x h|^2 near the mirror direction; 0 for n.h <= 0.
float ggx_d(float n_dot_h, float sin2_h, float a) {
    if (n_dot_h <= 0.0) return 0.0;
    float a2 = a * a;
    float d = sin2_h + n_dot_h * n_dot_h * a2;
    return a2 / (GGX_PI * d * d);
}

// Heitz 2014 Eq 99 (height-correlated Smith G2) divided by 4 N.L N.E:
// V = 0.5 / (N.E sqrt((N.L)^2 (1 - a^2) + a^2) + N.L sqrt((N.E)^2 (1 - a^2) + a^2)).
float ggx_visibility(float n_dot_l, float n_dot_e, float a) {
    float a2 = a * a;
    float lambda_l = n_dot_e * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);
    float lambda_e = n_dot_l * sqrt(n_dot_e * n_dot_e * (1.0 - a2) + a2);
    return 0.5 / (lambda_l + lambda_e);
}

// v / |v| with one Newton step on inversesqrt. Near the mirror direction D depends on |n x h|^2 ~ alpha^2, the
// difference of nearly opposite components of L and E: the driver's normalisation (a few ulp on llvmpipe) moved
// D by 1e-4 relative at roughness 0.05, so L, E and h are renormalised here (measured: 1.1e-4 -> 4.7e-5 RMS).
vec3 ggx_unit(vec3 v) {
    float d = max(dot(v, v), 1.0e-30);
    float r = inversesqrt(d);
    return v * (r * (1.5 - 0.5 * d * r * r));
}

// GGX specular, per unit irradiance: D(h) V F_schlick(F0, L.h) N.L (Walter 2007 Eq 20 with Heitz 2014's G2).
vec3 ggx_radiance(vec3 N, vec3 L, vec3 E, vec3 f0, float roughness) {
    float n_dot_l = dot(N, L);
    if (n_dot_l <= 0.0) return vec3(0.0);
    float n_dot_e = max(dot(N, E), BP_EPS);
    vec3 v = ggx_unit(L) + ggx_unit(E);         // L, E renormalised (see ggx_unit)
    vec3 h = dot(v, v) < BP_H_MIN_LENGTH * BP_H_MIN_LENGTH ? N : ggx_unit(v);
    vec3 c = cross(N, h);
    float a = ggx_alpha(roughness);
    return (ggx_d(dot(N, h), dot(c, c), a) * ggx_visibility(n_dot_l, n_dot_e, a) * n_dot_l) * schlick(f0, dot(L, h));
}

// The Blinn-Phong power whose lobe matches the GGX distribution's (s = 2/alpha^2 - 2, Walter 2007 section 5.2): the
// level of the prefiltered chain a GGX lobe reads.
float ggx_bp_power(float roughness) {
    float a = ggx_alpha(roughness);
    return max(2.0 / (a * a) - 2.0, 0.0);
}

// (A, B) of the GGX lobe pre-integrated under constant radiance (lookdev/shading/ggx.py ggx_table): column
// mu = N.E = j/(n-1), row roughness = i/(n-1), bilinear between texel centres (table.glsl).
vec2 ggx_brdf(float NE, float roughness) {
    return table_lookup(t_ggx_brdf, vec2(NE, roughness));
}

// The GGX lobe under constant radiance: F0 A + B (the split-sum pre-integration; Karis 2013), N.E >= BP_EPS.
vec3 ggx_ambient(float NE, float roughness, vec3 f0) {
    vec2 ab = ggx_brdf(max(NE, BP_EPS), roughness);
    return f0 * ab.x + ab.y;
}

// -- the lobe's image-based-lighting operations (the `ggx` value's power, table, tap_a, tap_b, fit, sample_h, pdf_h,
// weight; lookdev/registry/models.py), which material/specular_ibl.glsl's one ladder calls as LOBE_*.
uniform sampler2D t_lobe_taps_ggx_a;   // the tapped split sum's tables (lookdev/shading/lobe_taps.py)
uniform sampler2D t_lobe_taps_ggx_b;
uniform sampler2D t_lobe_fit_ggx;      // the fitted split sum's (lookdev/shading/lobe_fit.py)

// The Phong power of the prefiltered chain the lobe reads (ggx_bp_power).
float ggx_prefilter_power(float NE, float roughness) {
    return ggx_bp_power(roughness);
}

// The tapped split sum's (delta_1..3, q) of the A and B terms at (N.E, roughness).
vec4 ggx_tap_a(float NE, float roughness) {
    return table_lookup4(t_lobe_taps_ggx_a, vec2(NE, roughness));
}

vec4 ggx_tap_b(float NE, float roughness) {
    return table_lookup4(t_lobe_taps_ggx_b, vec2(NE, roughness));
}

// The fitted split sum's (delta_A, q_A, delta_B, q_B) at (N.E, roughness).
vec4 ggx_fit(float NE, float roughness) {
    return table_lookup4(t_lobe_fit_ggx, vec2(NE, roughness));
}

// cos of the half vector at u: cos^2 = (1 - u) / (1 + (a^2 - 1) u), the inverse CDF of D(h) n.h (Walter et al.
// 2007 Eq 35; Karis 2013).
float ggx_sample_h(float u, float roughness) {
    float a = ggx_alpha(roughness);
    return sqrt((1.0 - u) / (1.0 + (a * a - 1.0) * u));
}

// The half-vector pdf p_h = D(h) n.h.
float ggx_pdf_h(float cos_h, float sin2_h, float roughness) {
    return ggx_d(cos_h, sin2_h, ggx_alpha(roughness)) * cos_h;
}

// f N.L / p_L without the Fresnel term, up to a constant: 4 V N.L E.h / n.h -> V N.L E.h / n.h.
float ggx_sample_weight(float nl, float ne, float eh, float cos_h, float roughness) {
    return ggx_visibility(nl, ne, ggx_alpha(roughness)) * nl * eh / max(cos_h, 1e-30);
}
