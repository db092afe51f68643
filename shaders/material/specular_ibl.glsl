// Specular image-based lighting of the single-layer lobe, by SPECULAR_IBL_MODE (lookdev/registry/models.py): one ladder for
// every lobe, which calls the lobe's declared operations (LOBE_AMBIENT, LOBE_ENV, LOBE_POWER, LOBE_TABLE,
// LOBE_TAP_A/B, LOBE_FIT, LOBE_RADIANCE, LOBE_SAMPLE_H, LOBE_PDF_H) and never tests which lobe it has. The numpy twins
// are lookdev/shading/specular_ibl.py and lookdev/shading/lobe_ibl.py. Both return k-free outgoing radiance: the
// integral over the sphere of L_env(L) f_spec(N, L, E) N.L, with f_spec the configuration's lobe.
//   split_sum:  per Fresnel term, SPECULAR_IBL_TAPS reads of the chain along the plane of incidence at the level
//               of the lobe's width across it: the stretched grazing lobe as an anisotropic footprint of isotropic
//               reads (lookdev/shading/lobe_taps.py; specular_ibl_taps, the lobe's tap tables).
//   split_sum_classic: the lobe's AmbientBRDF (LOBE_AMBIENT) x the prefiltered chain along R = reflect(-E, N)
//               at the lobe's Phong power (LOBE_ENV, env_specular).
//   split_sum_dominant: the same along the lobe's dominant direction (specular_ibl_dominant).
//   split_sum_fitted: per Fresnel term, the chain along the lobe's mean direction at the level of its spread
//               (lookdev/shading/lobe_fit.py; specular_ibl_fitted, the lobe's fit table).
//   importance: importance sampling of the lobe and of the environment, combined by multiple importance sampling
//               (Veach 1997, the power heuristic; PBRT 4, Pharr, Jakob and Humphreys 2023, sec. 13.4): u_ibl_samples
//               half vectors h drawn from the lobe's distribution (LOBE_SAMPLE_H: the normalised Blinn-Phong p_h =
//               (s+1)/(2 pi) (n.h)^s, or D(h) n.h of a microfacet lobe, Walter et al. 2007 Eq 35-36), L =
//               reflect(-E, h), p_b = p_h / (4 E.h), and as many directions drawn from the environment by
//               luminance (t_env_samples, lookdev/environment/sampling.py: one table for every pixel, p_e = lum(L) /
//               sum lum Omega); each sample the texel of the sharp environment (level 0 of the chain, read as
//               texels: the piecewise-constant environment the brute force integrates), weighted by the lobe's
//               f N.L (LOBE_RADIANCE) / p. No filtered read, so nothing survives a growing sample count: the
//               estimate is consistent, and a sun or a lamp of a few texels is found by the environment's
//               samples where the lobe's miss it. The same weighted samples estimate the lobe under L = 1, whose
//               exact value LOBE_AMBIENT gives: LOBE_AMBIENT x sum(w f L / p) / sum(w f / p), so a constant
//               environment is exact at any sample count (where no sample counts, the split sum's lookup along R
//               stands in).
#include "material/specular.glsl"
#include "material/ggx.glsl"
#include "material/ambient_brdf.glsl"
#include "environment/env_specular.glsl"

#include "constants.glsl"
#if LAYERED && !defined(u_shininess)
#error "a layered program includes the ladder through material/coat_lobes.glsl (the shininess of each lobe)"
#endif
const float SPECULAR_IBL_PI = LOOKDEV_PI;

#if SPECULAR_IBL_MODE == SPECULAR_IBL_IMPORTANCE
// (count, 2) RGBA32F (EnvSamples.table): row 0 (direction in the environment frame, p_e), row 1 (radiance,
// 1 / sum lum Omega); that scale is 0 where there is nothing to sample
uniform sampler2D t_env_samples;
const vec3 SPECULAR_IBL_LUMINANCE = vec3(0.2126, 0.7152, 0.0722);   // ITU-R BT.709 (environment.image.LUMINANCE)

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

// The texel of the sharp environment (the chain's level 0, texelFetch: u wraps, v clamps) along world L, before
// u_env_intensity (nearest_texel in the numpy twin).
vec3 specular_ibl_texel(vec3 L) {
    vec2 uv = latlong_uv(env_unrotate(L));
    ivec2 size = textureSize(t_env_prefiltered, 0);
    ivec2 t = ivec2(floor(uv * vec2(size)));
    t.x = ((t.x % size.x) + size.x) % size.x;
    t.y = clamp(t.y, 0, size.y - 1);
    return texelFetch(t_env_prefiltered, t, 0).rgb;
}

// The power heuristic (Veach 1997, Eq 9.13, beta = 2) of a technique of n_a p_a against one of n_b p_b.
float specular_ibl_mis(float a, float b) {
    return a * a / max(a * a + b * b, 1e-30);
}

// The lobe's density p_b of L (the half vector's p_h / (4 E.h)); 0 where L cannot be drawn.
float specular_ibl_pdf(vec3 N, vec3 E, vec3 L) {
    vec3 h = normalize(E + L);
    float eh = dot(E, h);
    float cos_h = clamp(dot(N, h), 0.0, 1.0);
    return eh > 0.0 ? LOBE_PDF_H(cos_h, max(0.0, 1.0 - cos_h * cos_h)) / (4.0 * eh) : 0.0;
}

// Importance sampling of the lobe and of the environment by MIS, see the file header.
vec3 specular_ibl_importance(vec3 N, vec3 E, vec3 f0) {
    float ne = max(dot(N, E), BP_EPS);
    vec3 T, B;
    specular_ibl_basis(N, T, B);
    int n = max(u_ibl_samples, 1);
    float scale = texelFetch(t_env_samples, ivec2(0, 1), 0).w;
    int m = scale > 0.0 ? min(n, textureSize(t_env_samples, 0).x) : 0;
    float fn = float(n), fm = float(m);
    vec3 num = vec3(0.0);
    vec3 den = vec3(0.0);
    for (int i = 0; i < n; ++i) {
        vec2 xi = specular_ibl_hammersley(uint(i), uint(n));
        float cos_h = LOBE_SAMPLE_H(xi.y);                // the lobe's inverse CDF
        float sin2_h = max(0.0, 1.0 - cos_h * cos_h);
        vec3 h = specular_ibl_half(N, T, B, cos_h, sqrt(sin2_h), xi.x);
        float eh = dot(E, h);
        vec3 L = 2.0 * eh * h - E;
        if (dot(N, L) <= 0.0 || eh <= 0.0) continue;
        float p_b = max(LOBE_PDF_H(cos_h, sin2_h) / (4.0 * eh), 1e-30);
        vec3 radiance = specular_ibl_texel(L);
        float p_e = dot(radiance, SPECULAR_IBL_LUMINANCE) * scale;
        vec3 c = LOBE_RADIANCE(N, L, E, f0) * (specular_ibl_mis(fn * p_b, fm * p_e) / (fn * p_b));
        num += c * radiance;
        den += c;
    }
    for (int j = 0; j < m; ++j) {
        vec4 sample_e = texelFetch(t_env_samples, ivec2(j, 0), 0);
        vec3 L = latlong_unrotate(sample_e.xyz, -u_env_rotation);   // environment frame -> world
        if (dot(N, L) <= 0.0 || dot(E, normalize(E + L)) <= 0.0) continue;
        float p_b = specular_ibl_pdf(N, E, L);
        vec3 c = LOBE_RADIANCE(N, L, E, f0) * (specular_ibl_mis(fm * sample_e.w, fn * p_b) / (fm * sample_e.w));
        num += c * texelFetch(t_env_samples, ivec2(j, 1), 0).rgb;
        den += c;
    }
    // no sample counts (few samples at grazing): the split sum's lookup along R, never black
    vec3 R = 2.0 * dot(N, E) * N - E;
    vec3 mean = den.g > 1e-30 ? num / max(den, vec3(1e-30)) * u_env_intensity : LOBE_ENV(R);
    return LOBE_AMBIENT(ne, f0) * mean;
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
#endif

#if HAS_SPECULAR || LAYERED
// The configuration's lobe under the environment (SPECULAR_IBL_MODE), N.E clamped to BP_EPS (section 7): one
// ladder, each technique reading the lobe through its declared operations (lookdev/registry/models.py, SPECULAR; they read
// the lobe's uniforms, which a program declares only where the single-layer specular exists; a layered program
// shades its coat and bottom lobes through it, material/coat_lobes.glsl).
vec3 specular_ibl(vec3 N, vec3 E, vec3 f0) {
    float n_dot_e = dot(N, E);
    float ne = max(n_dot_e, BP_EPS);
#if SPECULAR_IBL_MODE == SPECULAR_IBL_IMPORTANCE
    return specular_ibl_importance(N, E, f0);
#elif SPECULAR_IBL_MODE == SPECULAR_IBL_SPLIT_SUM
    return specular_ibl_taps(N, E, LOBE_TAP_A(ne), LOBE_TAP_B(ne), LOBE_TABLE(ne), f0);
#elif SPECULAR_IBL_MODE == SPECULAR_IBL_SPLIT_SUM_FITTED
    return specular_ibl_fitted(N, E, LOBE_FIT(ne), LOBE_TABLE(ne), f0);
#elif SPECULAR_IBL_MODE == SPECULAR_IBL_SPLIT_SUM_DOMINANT
    float s = LOBE_POWER(ne);
    vec3 R = specular_ibl_dominant(N, 2.0 * n_dot_e * N - E, s);
    return LOBE_AMBIENT(ne, f0) * env_specular(R, s);
#else   // split_sum_classic
    vec3 R = 2.0 * n_dot_e * N - E;
    return LOBE_AMBIENT(ne, f0) * LOBE_ENV(R);
#endif
}
#endif
