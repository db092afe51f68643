// The refracted-path layered IBL (layered_ibl = refracted; numpy twin and derivation: lookdev/shading/coat_ibl.py).
// The bottom receives L(w) T(N.w) a(w) through the coat, a(mu) = exp(-alpha / cos theta_t(mu)) (Eq 2's half path,
// Eq 4's T): under IBL the bottom diffuse's factor is a(N.E) <T a> / <T> (cosine-weighted means, GL8 as
// mean_top_transmittance), the bottom specular's a(N.E)^2 (Eq 2 at the mirror configuration).
// Included by material/layered.glsl after the Fresnel and absorption functions it uses.

// a(mu) = exp(-alpha / cos theta_t(mu)), cos theta_t floored at BP_EPS.
vec3 refracted_absorption(vec3 alpha, float mu, float n1) {
    return exp(-alpha / max(refracted_cos(mu, n1), BP_EPS));
}

// (<T a>, <T a mu>, <T a P2(mu)>), <f> = int_0^1 f(mu) 2 mu dmu, by transmitted_node's rule
// (layered.glsl).
void transmitted_moments(vec3 alpha, float n1, out vec3 m0, out vec3 m1, out vec3 m2) {
    m0 = vec3(0.0);
    m1 = vec3(0.0);
    m2 = vec3(0.0);
    for (int i = 0; i < 8; ++i) {
        float w;
        float mu = transmitted_node(i, n1, w);
        vec3 t = (w * top_transmittance(mu, n1)) * refracted_absorption(alpha, mu, n1);
        m0 += t;
        m1 += t * mu;
        m2 += t * (1.5 * mu * mu - 0.5);
    }
}

// <T a> = int_0^1 T(mu) a(mu) 2 mu dmu.
vec3 mean_transmitted_absorption(vec3 alpha, float n1) {
    vec3 m0, m1, m2;
    transmitted_moments(alpha, n1, m0, m1, m2);
    return m0;
}

// The narrower lobe T a mu against the clamped cosine (Ramamoorthi and Hanrahan 2001, Eq 8-9): r_l/r0 - 1 for
// l = 1, 2, with r0 = <T a>, r1 = (3/2) <T a mu>, r2 = 4 <T a P2>; max(1 + sum_l (r_l/r0 - 1) E_l / E, 0), 1 where
// E <= 0. irradiance = the E(N) the diffuse IBL read; band1, band2 = the SH irradiance bands at N.
vec3 coat_shape_factor(vec3 alpha, float n1, vec3 irradiance, vec3 band1, vec3 band2) {
    vec3 m0, m1, m2;
    transmitted_moments(alpha, n1, m0, m1, m2);
    vec3 r0 = max(m0, vec3(BP_TINY));
    vec3 d1 = 1.5 * m1 / r0 - 1.0;
    vec3 d2 = 4.0 * m2 / r0 - 1.0;
    bvec3 ok = greaterThan(irradiance, vec3(BP_TINY));
    vec3 ratio = max(1.0 + (d1 * band1 + d2 * band2) / mix(vec3(1.0), irradiance, vec3(ok)), vec3(0.0));
    return mix(vec3(1.0), ratio, vec3(ok));
}

// Bottom diffuse under IBL, refracted paths: a(N.E) <T a> / <T>; ne >= BP_EPS.
vec3 ibl_absorption_lambert_refracted(vec3 alpha, float ne, float n1) {
    return refracted_absorption(alpha, ne, n1) * mean_transmitted_absorption(alpha, n1)
           / max(mean_top_transmittance(n1), BP_TINY);
}

// Bottom specular under IBL, mirror configuration: Eq 2 exactly, a(N.E)^2.
vec3 ibl_absorption_mirror_refracted(vec3 alpha, float ne, float n1) {
    vec3 a = refracted_absorption(alpha, ne, n1);
    return a * a;
}
