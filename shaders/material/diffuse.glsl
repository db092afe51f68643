// Diffuse models (Gotanda 2012 sec 3-4 and the sec 5 anchors). Pure functions, no uniforms; numpy twin:
// lookdev/shading/diffuse.py. Equation numbers follow equations.md (the project's math reference, shared/docs/) ("EQ.md").
// Every model returns outgoing radiance per unit irradiance, Lr = f_r * N.L (E0 = 1), as RGB.
//
// Robustness (EQ.md sec 7): N, L, E are normalised; N.L <= 0 gives 0; an eye below DIFFUSE_EPS is bent onto the
// horizon, E <- normalize(E + (EPS - N.E) N), so s_q = E.L - (N.E)(N.L) keeps its meaning (Eq 18);
// min(1, N.L/N.E) is N.L / max(N.L, N.E, EPS); Eq 24 and Eq 25 are clamped at 0.
// Roughness (Eq 21): with ROUGHNESS_FROM_SHININESS, QON / Eq 24 / Eq 25 use their printed shininess forms and
// the other models sigma = sqrt(2/s); FON / EON use Fujii's r = clamp(sigma, 0, 1).

#include "constants.glsl"
#include "material/bent_ibl.glsl"
const float DIFFUSE_PI = LOOKDEV_PI;
const float DIFFUSE_INV_PI = 0.318309886183791;
const float DIFFUSE_EPS = LOOKDEV_EPS;
const float DIFFUSE_SHININESS_MIN = 1.0e-6;
const float DIFFUSE_C1_FON = 0.287793409210806;  // 1/2 - 2/(3 pi)
const float DIFFUSE_C2_FON = 0.0724882124569239;  // 2/3 - 28/(15 pi)
const float DIFFUSE_ON_FULL_K0 = 0.17719655636374;

// arccos to 2e-8 (Abramowitz & Stegun 4.4.46): the driver's acos is not trusted (llvmpipe's errs by 1.6e-4).
float diffuse_acos(float x) {
    float a = abs(clamp(x, -1.0, 1.0));
    float p = -0.0012624911;
    p = p * a + 0.0066700901;
    p = p * a - 0.0170881256;
    p = p * a + 0.0308918810;
    p = p * a - 0.0501743046;
    p = p * a + 0.0889789874;
    p = p * a - 0.2145988016;
    p = p * a + 1.5707963050;
    float r = sqrt(1.0 - a) * p;
    return x < 0.0 ? DIFFUSE_PI - r : r;
}

vec3 diffuse_normalize(vec3 v) {
    return v * inversesqrt(max(dot(v, v), 1.0e-30));
}

// EQ.md sec 7 input rules; returns (max(N.L, 0), N.E >= EPS, s_q = E.L - (N.E)(N.L)) (Eq 18).
vec3 diffuse_geometry(vec3 N, vec3 L, vec3 E) {
    N = diffuse_normalize(N);
    L = diffuse_normalize(L);
    E = diffuse_normalize(E);
    E = diffuse_normalize(E + max(DIFFUSE_EPS - dot(N, E), 0.0) * N);
    float nl = dot(N, L);
    float ne = dot(N, E);
    return vec3(max(nl, 0.0), ne, dot(E, L) - ne * nl);
}

// Eq 21 (EQ.md sec 3, DERIVED): sigma^2 = 2/s, s floored at DIFFUSE_SHININESS_MIN.
float diffuse_sigma_from_shininess(float s) {
    return sqrt(2.0 / max(s, DIFFUSE_SHININESS_MIN));
}

// Eq 10 (ON 1994 Eq 30): A = 1 - 0.5 s2/(s2+0.33), B = 0.45 s2/(s2+0.09).
vec2 on_qon_coefficients(float sigma) {
    float s2 = sigma * sigma;
    return vec2(1.0 - 0.5 * s2 / (s2 + 0.33), 0.45 * s2 / (s2 + 0.09));
}

// Eq 23 (rend2 USE_OREN_NAYAR): A = 1 - 1/(2 + 0.33 s), B = 1/(2.22222 + 0.1 s).
vec2 on_qon_coefficients_shininess(float s) {
    return vec2(1.0 - 1.0 / (2.0 + 0.33 * s), 1.0 / (2.22222 + 0.1 * s));
}

// Eq 24/25, sigma form (EQ.md sec 3, DERIVED): C1' = 1 - 0.5 s2/(s2+0.65), C2 = 0.45 s2/(s2+0.09).
vec2 on_eq25_coefficients(float sigma) {
    float s2 = sigma * sigma;
    return vec2(1.0 - 0.5 * s2 / (s2 + 0.65), 0.45 * s2 / (s2 + 0.09));
}

// Eq 24/25 as printed (rend2 USE_TRIACE_OREN_NAYAR): C1' = 1 - 1/(2 + 0.65 s), C2 = 1/(2.22222 + 0.1 s).
vec2 on_eq25_coefficients_shininess(float s) {
    return vec2(1.0 - 1.0 / (2.0 + 0.65 * s), 1.0 / (2.22222 + 0.1 * s));
}

// FON (Fujii; EQ.md sec 5): A_F = 1/(1 + c1 r), B_F = r A_F, r clamped to [0, 1].
vec2 fon_coefficients(float r) {
    r = clamp(r, 0.0, 1.0);
    float a = 1.0 / (1.0 + DIFFUSE_C1_FON * r);
    return vec2(a, r * a);
}

// EQ.md sec 4 (DERIVED): G+(mu) = S(theta_r - mu S) + (2/3)(S/mu)(1 - S^3), stable form S mu (1+S+S^2)/(1+S).
// S = sin(theta_r) is an argument: G+ ~ (2/3) S has an infinite slope at mu = 1, where fp32 sqrt(1 - mu^2) loses
// the digits that |N x E| keeps (diffuse_ibl passes the latter).
float on_albedo_g_plus(float mu, float s) {
    mu = clamp(mu, 0.0, 1.0);
    s = clamp(s, 0.0, 1.0);
    return s * (diffuse_acos(mu) - mu * s) + (2.0 / 3.0) * s * mu * (1.0 + s + s * s) / (1.0 + s);
}

// EQ.md sec 4/sec 5: Fujii's G_F(mu) = G+(mu) - (2/3) S, S = sin(theta_r).
float on_albedo_g_fujii(float mu, float s) {
    return on_albedo_g_plus(mu, s) - (2.0 / 3.0) * clamp(s, 0.0, 1.0);
}

// sin(theta) of a cosine, for the callers that have nothing better.
float diffuse_sine(float mu) {
    return sqrt(max(1.0 - mu * mu, 0.0));
}

// Full-ON single-scatter albedo shape K(mu), fitted (lookdev/shading/diffuse.py ON_FULL_K_FIT, error <= 2e-5):
// K = t^2 (k2 + t (k3 + t (k4 + t k5))) + kl mu ln mu, t = acos(mu)/(pi/2). E1 = C1 + s2/(s2+0.09) K.
float on_full_k_fit(float mu) {
    mu = clamp(mu, 0.0, 1.0);
    float t = diffuse_acos(mu) * (2.0 / DIFFUSE_PI);
    return t * t * (0.23015964 + t * (0.00988233 + t * (0.11347206 + t * -0.17629855)))
         + 0.18094596 * mu * log(max(mu, 1.0e-30));
}

// Lambert (EQ.md sec 1, Eq 8 integrand): Lr = (rho/pi) N.L.
vec3 lambert(vec3 N, vec3 L, vec3 E, vec3 rho) {
    return rho * (DIFFUSE_INV_PI * diffuse_geometry(N, L, E).x);
}

// Full Oren-Nayar, ON 1994 Eq 27 (C1, C2, C3) plus the inter-reflection term L2 ~ rho^2 (EQ.md sec 3; Mitsuba
// roughdiffuse.cpp, useFastApprox = false). cos(dphi) = 0 when sin(theta) < EPS; tan((a+b)/2) = (sin a + sin b) /
// (cos a + cos b); denominators floored at EPS (sec 7). The single-scatter bracket is clamped at 0: Eq 27 goes
// negative for rough surfaces with both directions grazing and opposite (e.g. sigma = 1.37, theta = 81 deg).
vec3 on_full(vec3 N, vec3 L, vec3 E, vec3 rho, float sigma) {
    vec3 g = diffuse_geometry(N, L, E);
    float nl = g.x, ne = g.y, sq = g.z;
    float s2 = sigma * sigma;
    float sin_i = sqrt(max(1.0 - nl * nl, 0.0));
    float sin_r = sqrt(max(1.0 - ne * ne, 0.0));
    float cos_dphi = (sin_i > DIFFUSE_EPS && sin_r > DIFFUSE_EPS) ? clamp(sq / (sin_i * sin_r), -1.0, 1.0) : 0.0;
    float theta_i = diffuse_acos(nl);
    float theta_r = diffuse_acos(ne);
    float alpha = max(theta_i, theta_r), beta = min(theta_i, theta_r);
    bool light_higher = nl > ne;
    float sin_a = light_higher ? sin_r : sin_i;
    float sin_b = light_higher ? sin_i : sin_r;
    float tan_b = sin_b / max(max(nl, ne), DIFFUSE_EPS);
    float tan_half = (sin_a + sin_b) / max(min(nl, ne) + max(nl, ne), DIFFUSE_EPS);
    float t09 = s2 / (s2 + 0.09);
    float b2 = 2.0 * beta / DIFFUSE_PI;
    float ab = 4.0 * alpha * beta / (DIFFUSE_PI * DIFFUSE_PI);
    float c1 = 1.0 - 0.5 * s2 / (s2 + 0.33);
    float c2 = 0.45 * t09 * (cos_dphi >= 0.0 ? sin_a : sin_a - b2 * b2 * b2);
    float c3 = 0.125 * t09 * ab * ab;
    float single = nl * max(c1 + cos_dphi * c2 * tan_b + (1.0 - abs(cos_dphi)) * c3 * tan_half, 0.0);
    float inter = nl * (0.17 * s2 / (s2 + 0.13) * (1.0 - cos_dphi * b2 * b2));
    return rho * (DIFFUSE_INV_PI * single) + (rho * rho) * (DIFFUSE_INV_PI * inter);
}

// Eq 20 (Gotanda 2012) bracket: (N.L) A + B max(0, s_q) min(1, N.L/N.E).
vec3 on_qon_radiance(vec3 g, vec3 rho, vec2 ab) {
    float t = g.x / max(max(g.x, g.y), DIFFUSE_EPS);
    return rho * (DIFFUSE_INV_PI * (ab.x * g.x + ab.y * max(g.z, 0.0) * t));
}

// Qualitative Oren-Nayar, Eq 10 (ON 1994 Eq 30) in its shader form Eq 20 (an exact identity).
vec3 on_qualitative(vec3 N, vec3 L, vec3 E, vec3 rho, float sigma) {
    return on_qon_radiance(diffuse_geometry(N, L, E), rho, on_qon_coefficients(sigma));
}

// Eq 23 (Gotanda 2012; rend2 USE_OREN_NAYAR): Eq 20 with sigma^2 = 2/s folded into the constants.
vec3 on_qualitative_shininess(vec3 N, vec3 L, vec3 E, vec3 rho, float shininess) {
    return on_qon_radiance(diffuse_geometry(N, L, E), rho, on_qon_coefficients_shininess(shininess));
}

// Eq 24 (Gotanda 2012) bracket: C1'(N.L) + C2 s_q min(1, N.L/N.E), clamped at 0 (sec 7: it can go negative).
vec3 on_eq24_radiance(vec3 g, vec3 rho, vec2 c) {
    float t = g.x / max(max(g.x, g.y), DIFFUSE_EPS);
    return rho * (DIFFUSE_INV_PI * max(c.x * g.x + c.y * g.z * t, 0.0));
}

// Eq 24, sigma form.
vec3 on_eq24(vec3 N, vec3 L, vec3 E, vec3 rho, float sigma) {
    return on_eq24_radiance(diffuse_geometry(N, L, E), rho, on_eq25_coefficients(sigma));
}

// Eq 24 as printed (shininess constants 0.65, 2.22222, 0.1).
vec3 on_eq24_shininess(vec3 N, vec3 L, vec3 E, vec3 rho, float shininess) {
    return on_eq24_radiance(diffuse_geometry(N, L, E), rho, on_eq25_coefficients_shininess(shininess));
}

// Eq 25 (Gotanda 2012) bracket: C1'(N.L) + C2 s_q T, T = min(1, N.L/N.E) if s_q >= 0 else N.L; clamped at 0.
vec3 on_eq25_radiance(vec3 g, vec3 rho, vec2 c) {
    float t = g.z >= 0.0 ? g.x / max(max(g.x, g.y), DIFFUSE_EPS) : g.x;
    return rho * (DIFFUSE_INV_PI * max(c.x * g.x + c.y * g.z * t, 0.0));
}

// Eq 25, sigma form (EQ.md sec 3).
vec3 on_eq25(vec3 N, vec3 L, vec3 E, vec3 rho, float sigma) {
    return on_eq25_radiance(diffuse_geometry(N, L, E), rho, on_eq25_coefficients(sigma));
}

// Eq 25 as printed (rend2 USE_TRIACE_OREN_NAYAR, L-Spiro LSDOrenNayar).
vec3 on_eq25_shininess(vec3 N, vec3 L, vec3 E, vec3 rho, float shininess) {
    return on_eq25_radiance(diffuse_geometry(N, L, E), rho, on_eq25_coefficients_shininess(shininess));
}

// FON (EQ.md sec 5): (N.L)(A_F + B_F s_q/t), t = max(N.L, N.E) if s_q > 0 else 1.
float fon_bracket(vec3 g, vec2 ab) {
    float t = g.z > 0.0 ? max(max(g.x, g.y), DIFFUSE_EPS) : 1.0;
    return g.x * (ab.x + ab.y * g.z / t);
}

// FON, Fujii's improved Oren-Nayar (EQ.md sec 5; portsmouth/EON-diffuse main.glsl).
vec3 fon(vec3 N, vec3 L, vec3 E, vec3 rho, float r) {
    return rho * (DIFFUSE_INV_PI * fon_bracket(diffuse_geometry(N, L, E), fon_coefficients(r)));
}

// EON (Portsmouth, Kutz, Hill 2025; EQ.md sec 5): FON + (rho_ms/pi)(1 - E_F(mu_o))(1 - E_F(mu_i))/(1 - E_F,avg),
// with 1 - E_F(mu) = B_F (c1 - G_F(mu)/pi) and 1 - E_F,avg = B_F (c1 - c2): exact, no epsilon, 0 at r = 0.
vec3 eon(vec3 N, vec3 L, vec3 E, vec3 rho, float r) {
    vec3 g = diffuse_geometry(N, L, E);
    vec2 ab = fon_coefficients(r);
    float lobe = ab.y * (DIFFUSE_C1_FON - on_albedo_g_fujii(g.x, diffuse_sine(g.x)) * DIFFUSE_INV_PI)
                      * (DIFFUSE_C1_FON - on_albedo_g_fujii(g.y, diffuse_sine(g.y)) * DIFFUSE_INV_PI)
                      / (DIFFUSE_C1_FON - DIFFUSE_C2_FON);
    float e_avg = ab.x + DIFFUSE_C2_FON * ab.y;
    vec3 rho_ms = rho * rho * e_avg / (vec3(1.0) - rho * (1.0 - e_avg));
    return rho * (DIFFUSE_INV_PI * fon_bracket(g, ab)) + rho_ms * (DIFFUSE_INV_PI * (g.x * lobe));
}

// -- per-model IBL terms (the `albedo` and `eq28` operations of lookdev/registry/models.py), numpy twins in
// lookdev/shading/diffuse_ibl.py. x = mu = N.E, s = sin(theta_r) (see on_albedo_g_plus), ab = the model's pair.

// Lambert: Eq 26 albedo and Eq 28 scale are 1; also the neutral SH DC scale.
vec3 unit_albedo(float mu, vec3 rho) {
    return vec3(1.0);
}

// The neutral SH linear-band scale.
float unit_scale(float x) {
    return 1.0;
}

// Full ON Eq 26 (K fit, EQ.md sec 4): C1 + s2/(s2+0.09) K(mu) + rho 0.17 s2/(s2+0.13).
vec3 on_full_albedo(float mu, vec3 rho, float sigma) {
    mu = clamp(mu, 0.0, 1.0);
    float s2 = sigma * sigma;
    float single = 1.0 - 0.5 * s2 / (s2 + 0.33) + s2 / (s2 + 0.09) * on_full_k_fit(mu);
    return vec3(single) + rho * (0.17 * s2 / (s2 + 0.13));
}

// Full ON Eq 28 (DERIVED, endpoint-exact): f = C1 + rho 0.17 s2/(s2+0.13), g = s2/(s2+0.09) K(0).
vec3 on_full_eq28(float x, vec3 rho, float sigma) {
    x = clamp(x, 0.0, 1.0);
    float s2 = sigma * sigma;
    vec3 f = vec3(1.0 - 0.5 * s2 / (s2 + 0.33)) + rho * (0.17 * s2 / (s2 + 0.13));
    return f + vec3(s2 / (s2 + 0.09) * DIFFUSE_ON_FULL_K0 * (1.0 - x));
}

// QON Eq 26 closed form (EQ.md sec 4): A + (B/pi) G+(mu).
vec3 qon_albedo(float mu, float s, vec2 ab) {
    return vec3(ab.x + ab.y * DIFFUSE_INV_PI * on_albedo_g_plus(clamp(mu, 0.0, 1.0), s));
}

// QON Eq 28 (DERIVED): f = A, g = B/2.
vec3 qon_eq28(float x, vec2 ab) {
    return vec3(ab.x + 0.5 * ab.y * (1.0 - clamp(x, 0.0, 1.0)));
}

// Printed (unclamped) Eq 24: Eq 26 albedo and Eq 28 scale are both C1' (EQ.md sec 4).
vec3 eq24_albedo(float mu, vec2 ab) {
    return vec3(ab.x);
}

// Eq 25 / FON Eq 26 closed form (EQ.md sec 4/sec 5): C1 + (C2/pi) G_F(mu).
vec3 fujii_albedo(float mu, float s, vec2 ab) {
    return vec3(ab.x + ab.y * DIFFUSE_INV_PI * on_albedo_g_fujii(clamp(mu, 0.0, 1.0), s));
}

// Eq 25 / FON Eq 28 (DERIVED): f = C1, g = C2 c1, c1 = G_F(0)/pi.
vec3 fujii_eq28(float x, vec2 ab) {
    return vec3(ab.x + DIFFUSE_C1_FON * ab.y * (1.0 - clamp(x, 0.0, 1.0)));
}

// EON: rho_ms / rho = rho E_avg / (1 - rho (1 - E_avg)), finite at rho = 0.
vec3 eon_ms_ratio(vec3 rho, vec2 ab) {
    float e_avg = ab.x + DIFFUSE_C2_FON * ab.y;
    return rho * e_avg / (vec3(1.0) - rho * (1.0 - e_avg));
}

// EON Eq 26 (EQ.md sec 5): m + (1 - m) E_F(mu), m = rho_ms/rho.
vec3 eon_albedo(float mu, float s, vec3 rho, vec2 ab) {
    vec3 m = eon_ms_ratio(rho, ab);
    return m + (vec3(1.0) - m) * fujii_albedo(mu, s, ab);
}

// EON Eq 28 (DERIVED): m + (1-m) A_F, (1-m) B_F c1.
vec3 eon_eq28(float x, vec3 rho, vec2 ab) {
    vec3 m = eon_ms_ratio(rho, ab);
    return m + (vec3(1.0) - m) * ab.x + (vec3(1.0) - m) * (DIFFUSE_C1_FON * ab.y) * (1.0 - clamp(x, 0.0, 1.0));
}

// Eq 29 (SOURCED-PARTIAL; S DERIVED, EQ.md sec 4): S = 1 - 0.3 sigma (1 + x), sigma and x clamped to [0, 1];
// half-strength S_half = (1 + S)/2 (Figure 10 caption).
float diffuse_eq29_scale(float sigma, float x, bool half_strength) {
    float s = 1.0 - 0.3 * clamp(sigma, 0.0, 1.0) * (1.0 + clamp(x, 0.0, 1.0));
    return half_strength ? 0.5 * (1.0 + s) : s;
}

// every model declared with its own file (Variant.glsl in lookdev/registry/models.py), generated: defined before the dispatch
#include "material/models.glsl"

// -- dispatch: each is the macro the configuration's defines name (lookdev/registry/models.py), never an #if ladder --

// The configuration's diffuse model: Lr = f_r N.L per unit irradiance.
vec3 diffuse_radiance(vec3 N, vec3 L, vec3 E, vec3 rho, float sigma, float shininess) {
    return DIFFUSE_RADIANCE(N, L, E, rho, sigma, shininess);
}

// Eq 26 per unit rho (the SH_DIFFUSE_EXACT DC scale). s = sin(theta_r) (see on_albedo_g_plus).
vec3 diffuse_directional_albedo(float mu, float s, vec3 rho, float sigma, float shininess) {
    return DIFFUSE_ALBEDO(clamp(mu, 0.0, 1.0), s, rho, sigma, shininess);
}

// Eq 28 (SOURCED-PARTIAL; f, g DERIVED, endpoint-exact): DC scale f + g (1 - N.E), per unit rho.
vec3 diffuse_eq28_scale(float x, vec3 rho, float sigma, float shininess) {
    return DIFFUSE_EQ28(x, rho, sigma, shininess);
}

// Multiplier of the SH DC (L00) band by the configuration's sh_diffuse; x = N.E, s = sin(theta_r).
vec3 diffuse_sh_dc_scale(float x, float s, vec3 rho, float sigma, float shininess) {
    return SH_DIFFUSE_DC(x, s, rho, sigma, shininess);
}

// Multiplier of the SH linear (l = 1) band: Eq 29's S in EQ28_29 / EQ28_29_HALF, else 1.
float diffuse_sh_linear_scale(float x, float sigma, float shininess) {
    return SH_DIFFUSE_LINEAR(x, sigma, shininess);
}

// The bend of the irradiance lookup from N towards E: the model's table in SH_DIFFUSE_BENT, else 0.
float diffuse_sh_bend(float x, float sigma, float shininess) {
    return SH_DIFFUSE_BEND(x, sigma, shininess);
}

// The band-2 correction coefficients (k_N, k_t, k_c) of the bent read: the model's table in SH_DIFFUSE_BENT, else 0.
vec3 diffuse_sh_band2(float x, float sigma, float shininess) {
    return SH_DIFFUSE_BAND2(x, sigma, shininess);
}

#if HAS_ENV
#include "environment/sh.glsl"
#include "environment/irradiance_map.glsl"

#if SH_BANDS > 2
// What the bent read misses of the environment's SH band 2 (lookdev/shading/bent_ibl.py band2_correction):
// k_N E_2(N) + k_t E_2(t) + k_c (E_2(p) - E_2(q)), p, q = (t +- N)/sqrt 2, t the unit tangential part of E; only
// k_N E_2(N) where E is along N. N, E unit.
vec3 band2_correction(vec3 N, vec3 E, vec3 k) {
    vec3 out_n = k.x * sh_irradiance_band(2, N);
    if (k.y == 0.0 && k.z == 0.0) return out_n;
    vec3 et = E - dot(N, E) * N;
    float len = length(et);
    if (len <= LOOKDEV_EPS) return out_n;
    vec3 t = et / len;
    vec3 p = (t + N) * 0.70710678118654752;
    vec3 q = (t - N) * 0.70710678118654752;
    return out_n + k.y * sh_irradiance_band(2, t)
         + k.z * (sh_irradiance_band(2, p) - sh_irradiance_band(2, q));
}
#endif

// Diffuse SH image-based lighting (Gotanda 2012 sec 3, Eq 26-29): (rho/pi) max(0, sum_l w_l E_l(D)), with
// w_0 the Eq 28 / exact Eq 26 DC scale, w_1 Eq 29's S, w_l = 1 for l >= 2 (sec 7: N.E clamped to [0, 1], max(0, E));
// D = N, or the view-bent normal of sh_diffuse = bent (material/bent_ibl.glsl).
vec3 diffuse_ibl(vec3 N, vec3 E, vec3 rho, float sigma, float shininess) {
    N = diffuse_normalize(N);
    E = diffuse_normalize(E);
    float x = clamp(dot(N, E), 0.0, 1.0);
    float s = x > 0.0 ? min(length(cross(N, E)), 1.0) : 1.0;
    vec3 D = bent_normal(N, E, diffuse_sh_bend(x, sigma, shininess));
#if SH_BANDS > 2
    // sh_diffuse = bent: the transfer's band 2 beyond the clamped cosine's (0 for the other values)
    vec3 band2 = band2_correction(N, E, diffuse_sh_band2(x, sigma, shininess));
#else
    vec3 band2 = vec3(0.0);
#endif
#if DIFFUSE_IBL_MODE == DIFFUSE_IBL_IRRADIANCE_MAP
    // the exact irradiance (no bands): the model's DC scale multiplies all of it
    return rho * (DIFFUSE_INV_PI * max(diffuse_sh_dc_scale(x, s, rho, sigma, shininess) * irradiance_map(D) + band2,
                                       vec3(0.0)));
#endif
    vec3 irradiance = diffuse_sh_dc_scale(x, s, rho, sigma, shininess) * sh_irradiance_band(0, D) + band2;
    float linear = diffuse_sh_linear_scale(x, sigma, shininess);
    // bands written out with constant l, so each call folds to its own band (a loop over l made llvmpipe
    // evaluate every band's branch in each iteration: 5 bands cost 2.7x the whole surface pass)
#if SH_BANDS > 1
    irradiance += linear * sh_irradiance_band(1, D);
#endif
#if SH_BANDS > 2
    irradiance += sh_irradiance_band(2, D);
#endif
#if SH_BANDS > 3
    irradiance += sh_irradiance_band(3, D);
#endif
#if SH_BANDS > 4
    irradiance += sh_irradiance_band(4, D);
#endif
    return rho * (DIFFUSE_INV_PI * max(irradiance, vec3(0.0)));
}
#endif
