// Physically based Blinn-Phong specular: Gotanda 2010, restated as Eq 1 of Gotanda 2012 (equations.md section 1).
// numpy twin: lookdev/shading/specular.py (same names, same clamps).
// All functions take unit vectors and return radiance per unit irradiance (f_spec * N.L).
// Back-facing policy (equations.md section 7): N.L <= 0 gives 0; N.E is clamped to [BP_EPS, 1], not zeroed.

#include "constants.glsl"
const float BP_EPS = LOOKDEV_EPS;   // floor of N.E and of max(N.L, N.E) (fp32 epsilon, section 7)
const float BP_TINY = 1e-30;        // floor of n.h inside log2
const float BP_H_MIN_LENGTH = 1e-5; // |L + E| below this: L = -E, use N as the half vector
const float BP_PI = LOOKDEV_PI;

// Eq 1 exact normalisation (Gotanda 2010): K(s) = (s+2) / (4 pi (2 - 2^(-s/2))) = 1 / integral of (n.h)^s, E = n.
float bp_norm_exact(float s) {
    return (s + 2.0) / (4.0 * BP_PI * (2.0 - exp2(-0.5 * s)));
}

// Eq 1 linear normalisation (Gotanda 2010/2012): 0.0397436 s + 0.0856832.
float bp_norm_linear(float s) {
    return 0.0397436 * s + 0.0856832;
}

// Eq 1 normalisation of the configuration (the normalization choice, lookdev/registry/models.py).
float bp_norm(float s) {
    return NORMALIZATION_NORM(s);
}

// Schlick's Fresnel approximation (Eq 1's F_spec), cos clamped to [0, 1].
vec3 schlick(vec3 f0, float cos_theta) {
    float m = 1.0 - clamp(cos_theta, 0.0, 1.0);
    float m2 = m * m;
    return f0 + (1.0 - f0) * (m2 * m2 * m);
}

// h = (L + E)/|L + E| (Eq 1), N when L = -E (section 7).
vec3 half_vector(vec3 N, vec3 L, vec3 E) {
    vec3 v = L + E;
    float len = length(v);
    return len < BP_H_MIN_LENGTH ? N : v / len;
}

// (n.h)^s of Eq 1 as exp2(s log2(max(n.h, tiny))): n.h <= 0 allowed, s = 0 gives 1 (section 7).
float bp_power(float n_dot_h, float s) {
    return exp2(s * log2(max(n_dot_h, BP_TINY)));
}

// Eq 1 lobe times N.L without the Fresnel factor: K(s) (n.h)^s N.L / max(N.L, N.E), N.E >= BP_EPS; 0 if N.L <= 0.
float bp_lobe(float n_dot_l, float n_dot_e, float n_dot_h, float s) {
    if (n_dot_l <= 0.0) return 0.0;
    float ne = max(n_dot_e, BP_EPS);
    return bp_norm(s) * bp_power(n_dot_h, s) * n_dot_l / max(n_dot_l, ne);
}

// Eq 1 specular (Gotanda 2010): K(s) F_schlick(F0, L.h) (n.h)^s N.L / max(N.L, N.E), per unit irradiance.
vec3 specular_radiance(vec3 N, vec3 L, vec3 E, vec3 f0, float s) {
    vec3 h = half_vector(N, L, E);
    return bp_lobe(dot(N, L), dot(N, E), dot(N, h), s) * schlick(f0, dot(L, h));
}
