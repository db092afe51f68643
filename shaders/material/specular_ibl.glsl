// Specular image-based lighting of the single-layer Eq 1 lobe, by SPECULAR_IBL_MODE (lookdev/models.py); the numpy
// twin is lookdev/shading/specular_ibl.py. Both return k-free outgoing radiance: the integral over the sphere of
// L_env(L) f_spec(N, L, E) N.L, with f_spec the Eq 1 Blinn-Phong of Gotanda 2010.
//   split_sum:  per Fresnel term, SPECULAR_IBL_TAPS reads of the chain along the plane of incidence at the level
//               of the lobe's width across it: the stretched grazing lobe as an anisotropic footprint of isotropic
//               reads (lookdev/shading/lobe_taps.py; specular_ibl_taps).
//   split_sum_classic: AmbientBRDF R(N.E, s, F0) x the prefiltered chain along R = reflect(-E, N) (env_specular).
//   split_sum_fitted: per Fresnel term, the chain along the lobe's mean direction at the level of its spread
//               (lookdev/shading/lobe_fit.py; specular_ibl_fitted).
//   importance: filtered importance sampling (Colbert and Krivanek 2007, "GPU-based importance sampling",
//               GPU Gems 3 ch. 20): u_ibl_samples half vectors h drawn from the normalised Blinn-Phong
//               distribution p_h = (s+1)/(2 pi) (n.h)^s, L = reflect(-E, h), p_L = p_h / (4 E.h); each L read
//               from the chain level whose Phong lobe has the sample's solid angle 1/(n p_L); the samples give the
//               lobe-weighted mean radiance, and AmbientBRDF (the same integral under L = 1) its scale, so a
//               constant environment is exact at any sample count (where every sample falls below the
//               horizon, the split sum's lookup along R stands in).
//   GGX (specular = ggx, specular_ibl_ggx): the same modes on the GGX lobe: split_sum_classic its table x the
//               chain at the Blinn-Phong power of the same width, split_sum and split_sum_fitted their GGX tables;
//               importance half vectors from the GGX distribution
//               (Walter et al. 2007 Eq 35-36; Karis 2013), p_h = D(h) n.h, p_L = p_h / (4 E.h).
#include "material/specular.glsl"
#include "material/ggx.glsl"
#include "material/ambient_brdf.glsl"
#include "env_specular.glsl"

#include "constants.glsl"
const float SPECULAR_IBL_PI = LOOKDEV_PI;
// levels above the sample's own footprint (lookdev.shading.specular_ibl.LOD_BIAS): Colbert and Krivanek's +1
const float SPECULAR_IBL_LOD_BIAS = 1.0;

#if SPECULAR_IBL_MODE == SPECULAR_IBL_IMPORTANCE
// Hammersley point i of n (Colbert and Krivanek 2007 sec. 20.4: a deterministic low-discrepancy set).
vec2 specular_ibl_hammersley(uint i, uint n) {
    return vec2(float(i) / float(n), float(bitfieldReverse(i)) * 2.3283064365386963e-10);
}

// The tangent frame (T, B, N) the importance samples are drawn in.
void specular_ibl_basis(vec3 N, out vec3 T, out vec3 B) {
    vec3 up = abs(N.y) < 0.999 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    T = normalize(cross(up, N));
    B = cross(N, T);
}

// The half vector at polar angle (cos_h, sin_h) from N and azimuth 2 pi u in the frame (T, B, N).
vec3 specular_ibl_half(vec3 N, vec3 T, vec3 B, float cos_h, float sin_h, float u) {
    float phi = 2.0 * SPECULAR_IBL_PI * u;
    return cos(phi) * sin_h * T + sin(phi) * sin_h * B + cos_h * N;
}

// Chain level of a sample of solid angle omega = 1/(n p_L): the Phong power whose lobe 2 pi / (p + 1) is omega,
// one level wider (Colbert and Krivanek 2007 Eq 20-4 and its +1 bias, with the chain's own level <-> power
// mapping, lookdev/prefilter.py), clamped to the chain after the bias: the footprint shrinks as 1/n and the level
// reaches 0, so no filter survives a growing sample count (consistent; importance_lod in the numpy twin).
float specular_ibl_lod(float omega) {
    float p = max(2.0 * SPECULAR_IBL_PI / omega - 1.0, 1e-6);
    return clamp(0.5 * log2(u_env_p0 / p) + SPECULAR_IBL_LOD_BIAS, 0.0, u_env_max_lod);
}

// The chain at lod for an importance sample: from level 1 up the trilinear read; below it level 0 is the texel
// itself (texelFetch, the piecewise-constant environment the brute force integrates) blended with level 1, so
// that as lod -> 0 the read tends to the environment rather than to its bilinear reconstruction
// (importance_read in the numpy twin).
vec3 specular_ibl_read(vec3 L, float lod) {
    if (lod >= 1.0) return env_sample_lod(L, lod);
    vec2 uv = latlong_uv(env_unrotate(L));
    ivec2 size = textureSize(t_env_prefiltered, 0);
    ivec2 t = ivec2(floor(uv * vec2(size)));
    t.x = ((t.x % size.x) + size.x) % size.x;   // u wraps
    t.y = clamp(t.y, 0, size.y - 1);            // v clamps
    vec3 sharp = texelFetch(t_env_prefiltered, t, 0).rgb * u_env_intensity;
    return lod <= 0.0 ? sharp : mix(sharp, env_sample_lod(L, 1.0), lod);
}

// Colbert and Krivanek 2007: filtered importance sampling of the Eq 1 lobe (Gotanda 2010), see the file header.
vec3 specular_ibl_importance(vec3 N, vec3 E, float s, vec3 f0) {
    float ne = max(dot(N, E), BP_EPS);
    vec3 T, B;
    specular_ibl_basis(N, T, B);
    int n = max(u_ibl_samples, 1);
    vec3 sum = vec3(0.0);
    vec3 weight = vec3(0.0);
    for (int i = 0; i < n; ++i) {
        vec2 xi = specular_ibl_hammersley(uint(i), uint(n));
        float cos_h = pow(1.0 - xi.y, 1.0 / (s + 1.0));   // inverse CDF of (s+1) (n.h)^s sin dtheta
        vec3 h = specular_ibl_half(N, T, B, cos_h, sqrt(max(0.0, 1.0 - cos_h * cos_h)), xi.x);
        float eh = dot(E, h);
        vec3 L = 2.0 * eh * h - E;
        float nl = dot(N, L);
        if (nl <= 0.0 || eh <= 0.0) continue;
        // p_L = (s+1)/(2 pi) (n.h)^s / (4 E.h); f N.L / p_L = K F N.L / max(N.L, N.E) 8 pi E.h / (s+1)
        float p_l = (s + 1.0) / (2.0 * SPECULAR_IBL_PI) * bp_power(cos_h, s) / (4.0 * eh);
        vec3 w = schlick(f0, eh) * (nl / max(nl, ne) * eh);
        sum += w * specular_ibl_read(L, specular_ibl_lod(1.0 / (float(n) * max(p_l, 1e-30))));
        weight += w;
    }
    // every sample below the horizon (few samples at grazing): the split sum's lookup along R, never black
    vec3 R = 2.0 * dot(N, E) * N - E;
    vec3 mean = weight.g > 0.0 ? sum / max(weight, vec3(1e-30)) : env_specular(R, s);
    return ambient_specular(ne, s, f0) * mean;
}

// Colbert and Krivanek 2007 on the GGX lobe (ggx.glsl): u_ibl_samples half vectors from D(h) n.h, inverse CDF
// cos^2 th = (1 - xi) / (1 + (a^2 - 1) xi) (Walter et al. 2007 Eq 35; Karis 2013), L = reflect(-E, h),
// p_L = D n.h / (4 E.h); f N.L / p_L = 4 V F N.L E.h / n.h, so the samples give the lobe-weighted mean radiance
// and ggx_ambient (the same integral under L = 1) its scale, as for the Eq 1 lobe above.
vec3 specular_ibl_importance_ggx(vec3 N, vec3 E, float roughness, vec3 f0) {
    float ne = max(dot(N, E), BP_EPS);
    float a = ggx_alpha(roughness);
    vec3 T, B;
    specular_ibl_basis(N, T, B);
    int n = max(u_ibl_samples, 1);
    vec3 sum = vec3(0.0);
    vec3 weight = vec3(0.0);
    for (int i = 0; i < n; ++i) {
        vec2 xi = specular_ibl_hammersley(uint(i), uint(n));
        float cos2_h = (1.0 - xi.y) / (1.0 + (a * a - 1.0) * xi.y);
        float cos_h = sqrt(cos2_h);
        float sin2_h = max(0.0, 1.0 - cos2_h);
        vec3 h = specular_ibl_half(N, T, B, cos_h, sqrt(sin2_h), xi.x);
        float eh = dot(E, h);
        vec3 L = 2.0 * eh * h - E;
        float nl = dot(N, L);
        if (nl <= 0.0 || eh <= 0.0) continue;
        float p_l = ggx_d(cos_h, sin2_h, a) * cos_h / (4.0 * eh);
        vec3 w = schlick(f0, eh) * (ggx_visibility(nl, ne, a) * nl * eh / max(cos_h, 1e-30));
        sum += w * specular_ibl_read(L, specular_ibl_lod(1.0 / (float(n) * max(p_l, 1e-30))));
        weight += w;
    }
    vec3 R = 2.0 * dot(N, E) * N - E;
    vec3 mean = weight.g > 0.0 ? sum / max(weight, vec3(1e-30)) : env_specular(R, ggx_bp_power(roughness));
    return ggx_ambient(ne, roughness, f0) * mean;
}
#endif

#if SPECULAR_IBL_MODE == SPECULAR_IBL_SPLIT_SUM_DOMINANT
// The lobe's dominant direction: R bent towards N as the lobe widens (Lagarde and de Rousiers 2014, "Moving
// Frostbite to PBR", Listing 22, lerp(N, R, (1 - a)(sqrt(1 - a) + a))), with the GGX width a of the Blinn-Phong
// power s, a^2 = 2 / (s + 2) (Walter et al. 2007 sec. 5.2).
vec3 specular_ibl_dominant(vec3 N, vec3 R, float s) {
    float a = sqrt(2.0 / (s + 2.0));
    float t = (1.0 - a) * (sqrt(1.0 - a) + a);
    return normalize(mix(N, R, t));
}
#endif

#if SPECULAR_IBL_MODE == SPECULAR_IBL_SPLIT_SUM
const int SPECULAR_IBL_TAPS = 3;   // reads per Fresnel term (lookdev.shading.lobe_taps.TAPS): one RGBA table texel

// One Fresnel term of the tapped split sum (lookdev/shading/lobe_taps.py): tap = (delta_1, delta_2, delta_3, q),
// the mean over k of the chain along the plane of incidence at theta_k = acos(N.E) - delta_k from N towards R
// (t the in-plane unit direction towards R), all at lod = 0.5 log2(p0) - q, the lobe's width across the plane.
vec3 specular_ibl_taps_term(vec3 N, vec3 t, float theta_r, vec4 tap) {
    float lod = clamp(0.5 * log2(u_env_p0) - tap.w, 0.0, u_env_max_lod);
    vec3 sum = vec3(0.0);
    for (int k = 0; k < SPECULAR_IBL_TAPS; ++k) {
        float theta = theta_r - tap[k];
        sum += env_sample_lod(cos(theta) * N + sin(theta) * t, lod);
    }
    return sum / float(SPECULAR_IBL_TAPS);
}

// The tapped split sum: F0 A taps_A + B taps_B, ab = (A, B) the lobe's pre-integrated table (exact under a
// constant environment).
vec3 specular_ibl_taps(vec3 N, vec3 E, vec4 tap_a, vec4 tap_b, vec2 ab, vec3 f0) {
    float ne = dot(N, E);
    vec3 t = ne * N - E;                      // R = ne N + t: the in-plane direction towards R
    float len = length(t);
    t = len > 1e-6 ? t / len : vec3(0.0);     // head-on: the taps coincide on N
    float theta_r = acos(clamp(ne, 0.0, 1.0));
    return f0 * ab.x * specular_ibl_taps_term(N, t, theta_r, tap_a)
         + ab.y * specular_ibl_taps_term(N, t, theta_r, tap_b);
}
uniform sampler2D t_lobe_taps_bp_a;   // the lobe's tables, one per Fresnel term (a program keeps those it reads)
uniform sampler2D t_lobe_taps_bp_b;
uniform sampler2D t_lobe_taps_ggx_a;
uniform sampler2D t_lobe_taps_ggx_b;
#endif

#if SPECULAR_IBL_MODE == SPECULAR_IBL_SPLIT_SUM_FITTED
// The split sum per Fresnel term along the lobe's fitted direction at the level of its fitted spread
// (lookdev/shading/lobe_fit.py): fit = (delta_A, q_A, delta_B, q_B) at (N.E, the lobe's parameter), the direction
// at theta = acos(N.E) - delta from N towards R in the plane of incidence, q = 0.5 log2(p) of the moment-matched
// Phong lobe; ab = (A, B) the lobe's pre-integrated table. F0 A chain(d_A, lod_A) + B chain(d_B, lod_B),
// lod = 0.5 log2(p0) - q.
vec3 specular_ibl_fitted(vec3 N, vec3 E, vec4 fit, vec2 ab, vec3 f0) {
    float ne = dot(N, E);
    vec3 t = ne * N - E;                      // R = ne N + t: the in-plane direction towards R
    float len = length(t);
    t = len > 1e-6 ? t / len : vec3(0.0);     // head-on: the lobe is symmetric about N (theta = 0)
    float theta_r = acos(clamp(ne, 0.0, 1.0));
    vec3 d_a = cos(theta_r - fit.x) * N + sin(theta_r - fit.x) * t;
    vec3 d_b = cos(theta_r - fit.z) * N + sin(theta_r - fit.z) * t;
    float lod0 = 0.5 * log2(u_env_p0);
    vec3 a = env_sample_lod(d_a, clamp(lod0 - fit.y, 0.0, u_env_max_lod));
    vec3 b = env_sample_lod(d_b, clamp(lod0 - fit.w, 0.0, u_env_max_lod));
    return f0 * ab.x * a + ab.y * b;
}
uniform sampler2D t_lobe_fit_bp;    // the lobe's table (a program keeps the one its lobe reads)
uniform sampler2D t_lobe_fit_ggx;
#endif

// The Eq 1 specular under the environment (SPECULAR_IBL_MODE), N.E clamped to BP_EPS (section 7).
vec3 specular_ibl(vec3 N, vec3 E, float s, vec3 f0) {
    float n_dot_e = dot(N, E);
#if SPECULAR_IBL_MODE == SPECULAR_IBL_IMPORTANCE
    return specular_ibl_importance(N, E, s, f0);
#elif SPECULAR_IBL_MODE == SPECULAR_IBL_SPLIT_SUM
    float ne = max(n_dot_e, BP_EPS);
    vec2 at = vec2(ne, ambient_brdf_t(s));
    return specular_ibl_taps(N, E, table_lookup4(t_lobe_taps_bp_a, at), table_lookup4(t_lobe_taps_bp_b, at),
                             ambient_brdf(ne, s) * (bp_norm(s) / bp_norm_exact(s)), f0);
#elif SPECULAR_IBL_MODE == SPECULAR_IBL_SPLIT_SUM_FITTED
    float ne = max(n_dot_e, BP_EPS);
    vec4 fit = table_lookup4(t_lobe_fit_bp, vec2(ne, ambient_brdf_t(s)));
    return specular_ibl_fitted(N, E, fit, ambient_brdf(ne, s) * (bp_norm(s) / bp_norm_exact(s)), f0);
#elif SPECULAR_IBL_MODE == SPECULAR_IBL_SPLIT_SUM_DOMINANT
    vec3 R = specular_ibl_dominant(N, 2.0 * n_dot_e * N - E, s);
    return ambient_specular(max(n_dot_e, BP_EPS), s, f0) * env_specular(R, s);
#else   // split_sum_classic
    vec3 R = 2.0 * n_dot_e * N - E;
    return ambient_specular(max(n_dot_e, BP_EPS), s, f0) * env_specular(R, s);
#endif
}

// The GGX lobe under the environment (SPECULAR_IBL_MODE), N.E clamped to BP_EPS: split_sum_classic is the lobe's
// LOBE_AMBIENT x LOBE_ENV (ggx_ambient x the chain at ggx_bp_power), split_sum_dominant the same along the dominant
// direction of that power, importance specular_ibl_importance_ggx.
vec3 specular_ibl_ggx(vec3 N, vec3 E, float roughness, vec3 f0) {
    float n_dot_e = dot(N, E);
#if SPECULAR_IBL_MODE == SPECULAR_IBL_IMPORTANCE
    return specular_ibl_importance_ggx(N, E, roughness, f0);
#elif SPECULAR_IBL_MODE == SPECULAR_IBL_SPLIT_SUM
    float ne = max(n_dot_e, BP_EPS);
    vec2 at = vec2(ne, roughness);
    return specular_ibl_taps(N, E, table_lookup4(t_lobe_taps_ggx_a, at), table_lookup4(t_lobe_taps_ggx_b, at),
                             ggx_brdf(ne, roughness), f0);
#elif SPECULAR_IBL_MODE == SPECULAR_IBL_SPLIT_SUM_FITTED
    float ne = max(n_dot_e, BP_EPS);
    return specular_ibl_fitted(N, E, table_lookup4(t_lobe_fit_ggx, vec2(ne, roughness)), ggx_brdf(ne, roughness), f0);
#else   // split_sum_classic, split_sum_dominant
    float s = ggx_bp_power(roughness);
    vec3 R = 2.0 * n_dot_e * N - E;
#if SPECULAR_IBL_MODE == SPECULAR_IBL_SPLIT_SUM_DOMINANT
    R = specular_ibl_dominant(N, R, s);
#endif
    return ggx_ambient(max(n_dot_e, BP_EPS), roughness, f0) * env_specular(R, s);
#endif
}
