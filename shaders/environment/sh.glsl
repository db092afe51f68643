// Spherical-harmonic irradiance (Ramamoorthi and Hanrahan 2001, "An Efficient Representation for Irradiance
// Environment Maps"; equations.md section 4): E(n) = sum_l sum_m A_l L_lm Y_lm(n), A_l the clamped-cosine
// constants (pi, 2pi/3, pi/4, 0, -pi/24). The numpy twin is lookdev/environment/sh.py.
//
// u_sh holds the *irradiance-prescaled* coefficients A_l * L_lm (RGB), index l*l + l + m, as returned by
// lookdev.environment.sh.prescaled() and uploaded by the renderer; so each band term is a plain sum u_sh[k] * Y_k(n).
// SH_BANDS (1..5) and SH_COEFFS (= SH_BANDS^2) are injected by the build; bands >= SH_BANDS are never compiled.
// Only this file reads u_sh, so it declares it.
//
// Real orthonormal SH on the world direction (x, y, z), polar axis z, no Condon-Shortley phase
// (docs/conventions.md): Y_lm = SH_N_l_|m| * Q_l^|m|(z) * Re((x + i y)^|m|) for m >= 0, Im(...) for m < 0, with
// Q_l^m = P_l^m / sin^m the associated Legendre functions over sin^m (numerical recurrence in lookdev/environment/sh.py).
// SH_N_l_m are lookdev.environment.sh.normalisation(l, m) (tests/environment/test_sh.py checks the literals).

uniform vec3 u_sh[SH_COEFFS];

const float SH_N_0_0 = 0.28209479177387814;
const float SH_N_1_0 = 0.4886025119029199;
const float SH_N_1_1 = 0.48860251190292;
const float SH_N_2_0 = 0.6307831305050401;
const float SH_N_2_1 = 0.3641828101973597;
const float SH_N_2_2 = 0.18209140509867985;
const float SH_N_3_0 = 0.7463526651802308;
const float SH_N_3_1 = 0.3046971996429772;
const float SH_N_3_2 = 0.09635371475468515;
const float SH_N_3_3 = 0.0393362393284429;
const float SH_N_4_0 = 0.8462843753216345;
const float SH_N_4_1 = 0.2676186174229157;
const float SH_N_4_2 = 0.063078313050504;
const float SH_N_4_3 = 0.016858388283618388;
const float SH_N_4_4 = 0.005960340337611203;

// Band 0: Y00 = SH_N_0_0
vec3 sh_band_0() {
    return SH_N_0_0 * u_sh[0];
}

#if SH_BANDS > 1
// Band 1: Y1-1 = N y, Y10 = N z, Y11 = N x
vec3 sh_band_1(vec3 n) {
    return SH_N_1_1 * (u_sh[1] * n.y + u_sh[3] * n.x) + SH_N_1_0 * u_sh[2] * n.z;
}
#endif

#if SH_BANDS > 2
// Band 2: Q_2^0 = (3z^2 - 1)/2, Q_2^1 = 3z, Q_2^2 = 3; Re/Im((x+iy)^2) = (x^2 - y^2, 2xy)
vec3 sh_band_2(vec3 n) {
    float c2 = n.x * n.x - n.y * n.y;
    float s2 = 2.0 * n.x * n.y;
    float q1 = 3.0 * n.z;
    return SH_N_2_2 * 3.0 * (u_sh[4] * s2 + u_sh[8] * c2)
         + SH_N_2_1 * q1 * (u_sh[5] * n.y + u_sh[7] * n.x)
         + SH_N_2_0 * 0.5 * (3.0 * n.z * n.z - 1.0) * u_sh[6];
}
#endif

#if SH_BANDS > 3
// Band 3: Q_3^0 = (5z^3 - 3z)/2, Q_3^1 = (3/2)(5z^2 - 1), Q_3^2 = 15z, Q_3^3 = 15. A_3 = 0, so the prescaled
// band-3 coefficients are zero and SH_BANDS = 4 gives the irradiance of SH_BANDS = 3; the band is still summed so
// that every one of the SH_COEFFS uploaded coefficients is used (and u_sh stays a full-size active uniform).
vec3 sh_band_3(vec3 n) {
    float x = n.x, y = n.y, z = n.z, z2 = z * z;
    float c2 = x * x - y * y, s2 = 2.0 * x * y;
    float c3 = x * c2 - y * s2, s3 = x * s2 + y * c2;
    float q0 = 0.5 * z * (5.0 * z2 - 3.0);
    float q1 = 1.5 * (5.0 * z2 - 1.0);
    float q2 = 15.0 * z;
    return SH_N_3_3 * 15.0 * (u_sh[9] * s3 + u_sh[15] * c3)
         + SH_N_3_2 * q2 * (u_sh[10] * s2 + u_sh[14] * c2)
         + SH_N_3_1 * q1 * (u_sh[11] * y + u_sh[13] * x)
         + SH_N_3_0 * q0 * u_sh[12];
}
#endif

#if SH_BANDS > 4
// Band 4: Q_4^0 = (35z^4 - 30z^2 + 3)/8, Q_4^1 = (5/2)(7z^3 - 3z), Q_4^2 = (15/2)(7z^2 - 1), Q_4^3 = 105z,
// Q_4^4 = 105; Re/Im((x+iy)^m) by the complex-power recurrence
vec3 sh_band_4(vec3 n) {
    float x = n.x, y = n.y, z = n.z, z2 = z * z;
    float c1 = x, s1 = y;
    float c2 = x * c1 - y * s1, s2 = x * s1 + y * c1;
    float c3 = x * c2 - y * s2, s3 = x * s2 + y * c2;
    float c4 = x * c3 - y * s3, s4 = x * s3 + y * c3;
    float q0 = (35.0 * z2 * z2 - 30.0 * z2 + 3.0) / 8.0;
    float q1 = 2.5 * z * (7.0 * z2 - 3.0);
    float q2 = 7.5 * (7.0 * z2 - 1.0);
    float q3 = 105.0 * z;
    return SH_N_4_4 * 105.0 * (u_sh[16] * s4 + u_sh[24] * c4)
         + SH_N_4_3 * q3 * (u_sh[17] * s3 + u_sh[23] * c3)
         + SH_N_4_2 * q2 * (u_sh[18] * s2 + u_sh[22] * c2)
         + SH_N_4_1 * q1 * (u_sh[19] * s1 + u_sh[21] * c1)
         + SH_N_4_0 * q0 * u_sh[20];
}
#endif

// Ramamoorthi and Hanrahan 2001 (equations.md section 4), one band: sum_m A_l L_lm Y_lm(n); zero for l >= SH_BANDS
vec3 sh_irradiance_band(int l, vec3 n) {
    n = normalize(n);
    if (l == 0) return sh_band_0();
#if SH_BANDS > 1
    if (l == 1) return sh_band_1(n);
#endif
#if SH_BANDS > 2
    if (l == 2) return sh_band_2(n);
#endif
#if SH_BANDS > 3
    if (l == 3) return sh_band_3(n);
#endif
#if SH_BANDS > 4
    if (l == 4) return sh_band_4(n);
#endif
    return vec3(0.0);
}

// Ramamoorthi and Hanrahan 2001 (equations.md section 4): irradiance E(n) from the prescaled coefficients
vec3 sh_irradiance(vec3 n) {
    n = normalize(n);
    vec3 e = sh_band_0();
#if SH_BANDS > 1
    e += sh_band_1(n);
#endif
#if SH_BANDS > 2
    e += sh_band_2(n);
#endif
#if SH_BANDS > 3
    e += sh_band_3(n);
#endif
#if SH_BANDS > 4
    e += sh_band_4(n);
#endif
    return e;
}
