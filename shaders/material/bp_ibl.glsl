// The Eq 1 Blinn-Phong lobe's image-based-lighting operations (Gotanda 2010), the `blinn_phong` value's `power`,
// `table`, `tap_a`, `tap_b`, `fit`, `sample_h`, `pdf_h` and `weight` of the `specular` choice (lookdev/registry/models.py),
// which material/specular_ibl.glsl's one ladder calls as LOBE_*; numpy twin: lookdev/shading/bp_ibl.py.
#include "material/specular.glsl"
#include "material/ambient_brdf.glsl"
#include "material/table.glsl"
#include "constants.glsl"

uniform sampler2D t_lobe_taps_bp_a;   // the tapped split sum's tables, one per Fresnel term (lookdev/shading/lobe_taps.py)
uniform sampler2D t_lobe_taps_bp_b;
uniform sampler2D t_lobe_fit_bp;      // the fitted split sum's (lookdev/shading/lobe_fit.py)

// The Phong power of the prefiltered chain the lobe reads: the shininess itself (env_specular).
float bp_prefilter_power(float NE, float s) {
    return s;
}

// (A, B) of the lobe under constant radiance, in the configuration's normalisation (Gotanda 2010 AmbientBRDF).
vec2 bp_brdf(float NE, float s) {
    return ambient_brdf(NE, s) * (bp_norm(s) / bp_norm_exact(s));
}

// The tapped split sum's (delta_1..3, q) of the A and B terms at (N.E, s) (lookdev/shading/lobe_taps.py).
vec4 bp_tap_a(float NE, float s) {
    return table_lookup4(t_lobe_taps_bp_a, vec2(NE, ambient_brdf_t(s)));
}

vec4 bp_tap_b(float NE, float s) {
    return table_lookup4(t_lobe_taps_bp_b, vec2(NE, ambient_brdf_t(s)));
}

// The fitted split sum's (delta_A, q_A, delta_B, q_B) at (N.E, s) (lookdev/shading/lobe_fit.py).
vec4 bp_fit(float NE, float s) {
    return table_lookup4(t_lobe_fit_bp, vec2(NE, ambient_brdf_t(s)));
}

// cos of the half vector at u: the inverse CDF of (s+1) (n.h)^s sin dtheta (Colbert and Krivanek 2007).
float bp_sample_h(float u, float s) {
    return pow(1.0 - u, 1.0 / (s + 1.0));
}

// The half-vector pdf p_h = (s+1)/(2 pi) (n.h)^s of the normalised Blinn-Phong distribution.
float bp_pdf_h(float cos_h, float sin2_h, float s) {
    return (s + 1.0) / (2.0 * LOOKDEV_PI) * bp_power(cos_h, s);
}

// f N.L / p_L without the Fresnel term and up to a constant (the importance estimate normalises by the weights):
// K F N.L / max(N.L, N.E) 8 pi E.h / (s+1) -> N.L / max(N.L, N.E) E.h.
float bp_sample_weight(float nl, float ne, float eh) {
    return nl / max(nl, ne) * eh;
}
