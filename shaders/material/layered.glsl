// Layered Blinn-Phong (Gotanda 2012 section 2, equations.md section 2): absorption (Eq 2, Eq 3), bottom-layer Fresnel
// (Eq 4, Eq 5), the direct-light assembly and the layered IBL (Eq 6-9, exact-exponential forms).
// numpy twin: lookdev/shading/layered.py, whose docstring documents every assembly choice:
//   Lr = top + Ab [ (1 - k F0b) T_d diffuse + k F_b K(s) (n.h)^s N.L / max(N.L, N.E) ],  top = Eq 1 with F0(n1).
// n1 = coat IOR, n2 = base IOR, alpha = coat absorption (alpha d of Eq 2 = alpha' of Eq 3), k = specular scale.
#include "material/specular.glsl"
#include "material/ambient_brdf.glsl"
#if HAS_ENV
#include "environment/env_specular.glsl"
#include "environment/sh.glsl"
#include "environment/irradiance_map.glsl"
#include "material/coat_lobes.glsl"   // the specular IBL ladder at the coat's and the bottom's lobes
#endif

const float LAYER_EULER_GAMMA = 0.5772156649015329;

// The three terms of the layered response; the bottom ones already carry the coat's absorption Ab.
struct LayerTerms {
    vec3 top;
    vec3 bottom_diffuse;
    vec3 bottom_specular;
};

// -- Fresnel -----------------------------------------------------------------------------------------------------

// Eq 5's F0(n) = ((n - 1)/(n + 1))^2.
float f0_ior(float n) {
    float r = (n - 1.0) / (n + 1.0);
    return r * r;
}

// Eq 5's F_bottom(n1, n2) = ((n1 - n2)/(n1 + n2))^2.
float f0_interface(float n1, float n2) {
    float r = (n1 - n2) / (n1 + n2);
    return r * r;
}

// Unpolarised dielectric Fresnel reflectance (Eq 4's F; Born and Wolf; Walter et al. 2007 Eq 22), eta = n_t/n_i:
// (Rs + Rp)/2 with g = eta cos theta_t; TIR gives 1; exactly 0 at eta = 1.
float fresnel_dielectric(float cos_i, float eta) {
    float c = clamp(cos_i, 0.0, 1.0);
    float g2 = eta * eta - 1.0 + c * c;
    if (g2 < 0.0) return 1.0;
    float g = sqrt(g2);
    float e2c = eta * eta * c;
    float rs = (c - g) / max(c + g, BP_TINY);
    float rp = (e2c - g) / max(e2c + g, BP_TINY);
    return min(0.5 * (rs * rs + rp * rp), 1.0);
}

// 1 - F without the cancellation near grazing: 2 c g [1/(c + g)^2 + eta^2/(eta^2 c + g)^2]; TIR gives 0.
float fresnel_transmittance(float cos_i, float eta) {
    float c = clamp(cos_i, 0.0, 1.0);
    float g2 = eta * eta - 1.0 + c * c;
    if (g2 < 0.0) return 0.0;
    float g = sqrt(g2);
    float e2 = eta * eta;
    float a = c + g, b = e2 * c + g;
    return clamp(2.0 * c * g * (1.0 / max(a * a, BP_TINY) + e2 / max(b * b, BP_TINY)), 0.0, 1.0);
}

// Eq 2's refracted cosine sqrt(1 - (1 - mu^2)/n1^2); TIR clamps the argument to 0.
float refracted_cos(float mu, float n1) {
    float m = clamp(mu, 0.0, 1.0);
    return sqrt(max(1.0 - (1.0 - m * m) / (n1 * n1), 0.0));
}

// Eq 4's 1 - F(theta; 1 -> n1): one crossing of the top interface.
float top_transmittance(float mu, float n1) {
    return fresnel_transmittance(mu, n1);
}

// Eq 4 (DERIVED), non-mirror form: T(N.L) T(N.E) F(cos theta_t(L.h); n1 -> n2).
float bottom_fresnel_exact(float n1, float n2, float n_dot_l, float n_dot_e, float l_dot_h) {
    float inner = fresnel_dielectric(refracted_cos(l_dot_h, n1), n2 / n1);
    return top_transmittance(n_dot_l, n1) * top_transmittance(max(n_dot_e, BP_EPS), n1) * inner;
}

// Eq 4, mirror configuration: [1 - F(theta; 1 -> n1)]^2 F(theta_t; n1 -> n2).
float bottom_fresnel_mirror(float n1, float n2, float mu) {
    return bottom_fresnel_exact(n1, n2, mu, mu, mu);
}

// Eq 5 (DERIVED): (1 - F0(n1))^2 ((n1 - n2)/(n1 + n2))^2.
float bottom_fresnel_constant(float n1, float n2) {
    float t = 1.0 - f0_ior(n1);
    return t * t * f0_interface(n1, n2);
}

// Eq 4 or Eq 5 by the bottom_fresnel choice (lookdev/registry/models.py).
float bottom_fresnel(float n1, float n2, float n_dot_l, float n_dot_e, float l_dot_h) {
    return BOTTOM_FRESNEL_DIRECT(n1, n2, n_dot_l, n_dot_e, l_dot_h);
}

// T_d exact: T(N.L) T(N.E) (Eq 4 factors).
float top_transmission_exact(float n1, float n_dot_l, float n_dot_e) {
    return top_transmittance(n_dot_l, n1) * top_transmittance(max(n_dot_e, BP_EPS), n1);
}

// T_d constant: (1 - F0(n1))^2 (Eq 5 factors).
float top_transmission_constant(float n1) {
    float t = 1.0 - f0_ior(n1);
    return t * t;
}

// T_d of the bottom_fresnel choice.
float top_transmission(float n1, float n_dot_l, float n_dot_e) {
    return BOTTOM_FRESNEL_TRANSMISSION(n1, n_dot_l, n_dot_e);
}

// Node i of the 8-point Gauss-Legendre rule for int_0^1 f(mu) 2 mu dmu: in mu for n1 >= 1; in g = n1 cos theta_t
// (mu dmu = g dg) for n1 < 1, which removes the square-root edge at the critical angle. Returns mu, its weight in w.
float transmitted_node(int i, float n1, out float w) {
    const float X[8] = float[8](0.019855071751231912, 0.10166676129318664, 0.2372337950418355, 0.4082826787521751,
                                0.5917173212478248, 0.7627662049581645, 0.8983332387068134, 0.9801449282487681);
    const float W[8] = float[8](0.05061426814518853, 0.11119051722668721, 0.15685332293894344, 0.18134189168918083,
                                0.18134189168918083, 0.15685332293894344, 0.11119051722668721, 0.05061426814518853);
    bool below = n1 < 1.0;
    float scale = min(n1, 1.0);
    float g = scale * X[i];
    w = W[i] * (below ? 2.0 * g * scale : 2.0 * X[i]);
    return below ? sqrt(max(g * g + 1.0 - n1 * n1, 0.0)) : X[i];
}

// Cosine-weighted hemispherical mean of T, int_0^1 T(mu) 2 mu dmu (transmitted_node's rule).
float mean_top_transmittance(float n1) {
    float total = 0.0;
    for (int i = 0; i < 8; ++i) {
        float w;
        float mu = transmitted_node(i, n1, w);
        total += w * top_transmittance(mu, n1);
    }
    return total;
}

// -- absorption --------------------------------------------------------------------------------------------------

// Eq 2 (Bouguer-Lambert-Beer, refracted paths; WW 2007): exp(-alpha (1/cos theta_i' + 1/cos theta_r')), each
// refracted cosine floored at BP_EPS (n1 = 1 or TIR: the factor underflows to 0 for alpha > 0, stays 1 at alpha = 0).
vec3 absorption_exact(vec3 alpha, float n_dot_l, float n_dot_e, float n1) {
    float cl = max(refracted_cos(n_dot_l, n1), BP_EPS);
    float ce = max(refracted_cos(max(n_dot_e, BP_EPS), n1), BP_EPS);
    return exp(-alpha * (1.0 / cl + 1.0 / ce));
}

// Bound of each reciprocal of the clamped Eq 3 (section 7): 1/sqrt(1 - 1/n1^2), denominator floored at BP_EPS.
float reciprocal_bound(float n1) {
    return 1.0 / max(sqrt(max(1.0 - 1.0 / (n1 * n1), 0.0)), BP_EPS);
}

// min(1/max(mu, BP_EPS), reciprocal_bound(n1)): Eq 3's reciprocal term, clamped.
float clamped_reciprocal(float mu, float n1) {
    return min(1.0 / max(mu, BP_EPS), reciprocal_bound(n1));
}

// Eq 3 clamped (section 7): clamp(1 - alpha' (r(N.L) + r(N.E)), 0, 1).
vec3 absorption_linear(vec3 alpha, float n_dot_l, float n_dot_e, float n1) {
    float recip = clamped_reciprocal(n_dot_l, n1) + clamped_reciprocal(n_dot_e, n1);
    return clamp(1.0 - alpha * recip, 0.0, 1.0);
}

// No absorption: Ab = 1 (mu only gives the numpy twin its shape).
vec3 no_absorption(float mu) {
    return vec3(1.0);
}

// The coat's absorption by the absorption choice (none / Eq 2 / clamped Eq 3, lookdev/registry/models.py).
vec3 absorption(vec3 alpha, float n_dot_l, float n_dot_e, float n1) {
    return ABSORPTION_DIRECT(alpha, n_dot_l, n_dot_e, n1);
}

#include "material/coat_ibl.glsl"

// -- E3 and the IBL absorption factors ---------------------------------------------------------------------------

// Exponential integral E3(x), x >= 0: x < 1 power series (A-S 5.1.12), x >= 1 continued fraction (A-S 5.1.22),
// evaluated backwards from depth 24; E3(0) = 1/2 exactly.
float expint_e3(float x) {
    x = max(x, 0.0);
    if (x < 1.0) {
        float term = 0.5 * x * x;
        float sum = 0.5 - x + 0.5 * x * x * (1.5 - LAYER_EULER_GAMMA - log(max(x, BP_TINY)));
        for (int k = 3; k <= 16; ++k) {
            term *= -x / float(k);
            sum -= term / float(k - 2);
        }
        return sum;
    }
    float t = x + 3.0 + 48.0;
    for (int k = 24; k >= 1; --k) t = x + 3.0 + 2.0 * float(k - 1) - float(k) * (float(k) + 2.0) / t;
    return exp(-x) / t;
}

// Bottom specular IBL absorption, mirror assumption N.L = N.E (Eq 6), linear: clamp(1 - 2 alpha' r(N.E), 0, 1)
// (Eq 7's factor, clamped reciprocal as in Eq 3); ne = max(N.E, BP_EPS).
vec3 ibl_absorption_mirror_linear(vec3 alpha, float ne, float n1) {
    return clamp(1.0 - alpha * (2.0 * clamped_reciprocal(ne, n1)), 0.0, 1.0);
}

// Bottom specular IBL absorption, mirror assumption (Eq 6), exponential: exp(-2 alpha'/N.E).
vec3 ibl_absorption_mirror_exponential(vec3 alpha, float ne) {
    return exp(-alpha * (2.0 / ne));
}

// Bottom specular IBL absorption by the absorption and layered_ibl choices.
vec3 ibl_absorption_mirror(vec3 alpha, float n_dot_e, float n1) {
    float ne = max(n_dot_e, BP_EPS);
    return ABSORPTION_MIRROR(alpha, ne, n1);
}

// Eq 8 with the clamped reciprocals: (1/pi) int (r(N.L) + r(N.E)) N.L dL = 2 - 1/R + r(N.E), R = reciprocal_bound.
float lambert_reciprocal_average(float n_dot_e, float n1) {
    return 2.0 - 1.0 / reciprocal_bound(n1) + clamped_reciprocal(n_dot_e, n1);
}

// Bottom diffuse IBL absorption, cosine-weighted over L (Eq 8/9), linear: clamp(1 - alpha' (2 - 1/R + r(N.E)), 0, 1).
vec3 ibl_absorption_lambert_linear(vec3 alpha, float ne, float n1) {
    return clamp(1.0 - alpha * lambert_reciprocal_average(ne, n1), 0.0, 1.0);
}

// Bottom diffuse IBL absorption (Eq 8/9), exponential: 2 E3(alpha') exp(-alpha'/N.E).
vec3 ibl_absorption_lambert_exponential(vec3 alpha, float ne) {
    return 2.0 * vec3(expint_e3(alpha.r), expint_e3(alpha.g), expint_e3(alpha.b)) * exp(-alpha / ne);
}

// Bottom diffuse IBL absorption by the absorption and layered_ibl choices.
vec3 ibl_absorption_lambert(vec3 alpha, float n_dot_e, float n1) {
    float ne = max(n_dot_e, BP_EPS);
    return ABSORPTION_LAMBERT(alpha, ne, n1);
}

// T_d under IBL, exact: T(N.E) x cosine-weighted mean of T; ne = max(N.E, BP_EPS).
float ibl_top_transmission_exact(float n1, float ne) {
    return top_transmittance(ne, n1) * mean_top_transmittance(n1);
}

// T_d under IBL by the bottom_fresnel choice (constant: (1 - F0(n1))^2).
float ibl_top_transmission(float n1, float n_dot_e) {
    return BOTTOM_FRESNEL_IBL_TRANSMISSION(n1, max(n_dot_e, BP_EPS));
}

// -- assembly ----------------------------------------------------------------------------------------------------

// Section 2 direct-light assembly of one directional light (unit N, L, E), per unit irradiance; `diffuse` is the
// bottom's diffuse_radiance. k = 0 when HAS_SPECULAR = 0 (the bottom specular is compiled out).
LayerTerms layered_direct_terms(vec3 N, vec3 L, vec3 E, vec3 diffuse, float shininess, float k, float n1, float n2,
                                float coat_shininess, vec3 alpha) {
    float n_dot_l = dot(N, L), n_dot_e = dot(N, E);
    vec3 h = half_vector(N, L, E);
    LayerTerms t;
    t.top = specular_radiance(N, L, E, vec3(f0_ior(n1)), coat_shininess);
    vec3 ab = absorption(alpha, n_dot_l, n_dot_e, n1);
    float weight = (1.0 - k * f0_interface(n1, n2)) * top_transmission(n1, n_dot_l, n_dot_e);
    t.bottom_diffuse = ab * weight * diffuse;
    t.bottom_specular = vec3(0.0);
#if HAS_SPECULAR
    float lobe = k * bottom_fresnel(n1, n2, n_dot_l, n_dot_e, dot(L, h))
                   * bp_lobe(n_dot_l, n_dot_e, dot(N, h), shininess);
    t.bottom_specular = ab * lobe;
#endif
    return t;
}

#include "material/coat_lights.glsl"

#if HAS_ENV && LAYERED
// Section 2 layered IBL (Eq 6-9, the exponential or the refracted forms by LAYERED_IBL_MODE; refracted also
// corrects the bottom diffuse for its narrower lobe, coat_shape_factor); `diffuse_ibl_rad` is the bottom's
// diffuse_ibl. top = the ladder at the coat's lobe, I(s_c, F0(n1)); bottom specular = k Ab_mirror F_b,mirror
// I(s, 1) (Eq 7); bottom diffuse = (1 - k F0b) Ab_lambert T_d,IBL diffuse_ibl (Eq 9). I(s, f0) is the specular IBL
// ladder (coat_lobe_ibl, SPECULAR_IBL_MODE): the paper's split sum R(N.E, s, f0) Env(R, s) for split_sum_classic,
// R = reflect(-E, N). ENV_LIGHTS: material_ibl adds the split texels through the coat (coat_env_lights).
LayerTerms layered_ibl_terms(vec3 N, vec3 E, vec3 diffuse_ibl_rad, float shininess, float k, float n1, float n2,
                             float coat_shininess, vec3 alpha) {
    float n_dot_e = dot(N, E);
    float ne = max(n_dot_e, BP_EPS);
    LayerTerms t;
    t.top = coat_lobe_ibl(N, E, vec3(f0_ior(n1)), coat_shininess);
    float weight = (1.0 - k * f0_interface(n1, n2)) * ibl_top_transmission(n1, ne);
    t.bottom_diffuse = ibl_absorption_lambert(alpha, ne, n1) * weight * diffuse_ibl_rad;
#if LAYERED_IBL_MODE == LAYERED_IBL_REFRACTED && SH_BANDS > 2
    // the narrower lobe T a mu of the refracted paths (material/coat_ibl.glsl): SH bands 1 and 2 at N, against
    // the irradiance the diffuse IBL read
#if DIFFUSE_IBL_MODE == DIFFUSE_IBL_IRRADIANCE_MAP
    vec3 irradiance = irradiance_map(N);
#else
    vec3 irradiance = max(sh_irradiance(N), vec3(0.0));
#endif
    t.bottom_diffuse *= coat_shape_factor(alpha, n1, irradiance, sh_irradiance_band(1, N), sh_irradiance_band(2, N));
#endif
    t.bottom_specular = vec3(0.0);
#if HAS_SPECULAR
    float fb = BOTTOM_FRESNEL_MIRROR(n1, n2, ne);
    vec3 lobe = coat_lobe_ibl(N, E, vec3(1.0), shininess);
    t.bottom_specular = ibl_absorption_mirror(alpha, ne, n1) * (k * fb) * lobe;
#endif
    return t;
}
#endif

// The layer_solo choice's pieces (lookdev/registry/models.py): a term itself, the sum of two, or nothing.
vec3 layer_term(vec3 x) {
    return x;
}

vec3 layer_sum(vec3 a, vec3 b) {
    return a + b;
}

vec3 layer_zero(vec3 x) {
    return vec3(0.0);
}

// layer_solo: both, the top alone, or the bottom's contribution alone; returns (diffuse part, specular part).
void combine_layers(LayerTerms t, out vec3 diffuse_part, out vec3 specular_part) {
    diffuse_part = LAYER_DIFFUSE(t.top, t.bottom_diffuse, t.bottom_specular);
    specular_part = LAYER_SPECULAR(t.top, t.bottom_diffuse, t.bottom_specular);
}
