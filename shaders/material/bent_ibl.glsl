// The view-bent irradiance of the Oren-Nayar models (sh_diffuse = bent; numpy twin and the table builder:
// lookdev/shading/bent_ibl.py, whose docstring derives it). The model's transfer f_r (N.L)+ has the Eq 26 albedo
// as its DC term and a first moment leaning from N towards E by beta(N.E, sigma); a clamped cosine around
// D = cos(beta) N + sin(beta) t (t the unit tangential part of E) has the same DC and l = 1 direction, so
// L_o ~ albedo E(D) rho/pi with one irradiance lookup along D (Ramamoorthi and Hanrahan 2001; the lobe fit of
// Sloan 2008, "Stupid Spherical Harmonics Tricks"). beta comes from a pre-integrated table per model
// (t_bend, a block per model: column N.E, row sigma/(1 + sigma) over BEND_U_MAX), with the band-2 correction
// (k_N, k_t, k_c) of the transfer's shape beside it in channels 1-3 (bent_ibl.py, "Band 2"; applied by
// diffuse_ibl in material/diffuse.glsl from the SH band 2).
#include "constants.glsl"
#include "material/table.glsl"

uniform sampler2D t_bend;   // the models' tables stacked, BEND_ROWS rows each, in lookdev.registry.models.bent_models() order

const float BEND_U_MAX = 10.0 / 11.0;   // sigma = 10, the top of the sigma range (bent_ibl.U_MAX)
const int BEND_ROWS = 17;               // bent_ibl.BEND_ROWS

// beta at (x = N.E, sigma) in block `model` of t_bend, bilinear between texel centres inside the block (table.glsl).
float bend_lookup(int model, float x, float sigma) {
    float s = max(sigma, 0.0);
    float r = clamp(s / (1.0 + s) / BEND_U_MAX, 0.0, 1.0);
    float rows = float(textureSize(t_bend, 0).y);
    float y = (float(model * BEND_ROWS) + r * float(BEND_ROWS - 1)) / (rows - 1.0);
    return table_lookup(t_bend, vec2(clamp(x, 0.0, 1.0), y)).x;
}

// (k_N, k_t, k_c) at (x = N.E, sigma) in block `model` of t_bend, as bend_lookup.
vec3 band2_lookup(int model, float x, float sigma) {
    float s = max(sigma, 0.0);
    float r = clamp(s / (1.0 + s) / BEND_U_MAX, 0.0, 1.0);
    float rows = float(textureSize(t_bend, 0).y);
    float y = (float(model * BEND_ROWS) + r * float(BEND_ROWS - 1)) / (rows - 1.0);
    return table_lookup4(t_bend, vec2(clamp(x, 0.0, 1.0), y)).yzw;
}

// Lambert, and every sh_diffuse value but bent: no bend.
float no_bend(float x) {
    return 0.0;
}

// Lambert, and every sh_diffuse value but bent: no band-2 correction.
vec3 no_band2(float x) {
    return vec3(0.0);
}

// The chosen model's band-2 correction coefficients: its block DIFFUSE_BEND_BLOCK of t_bend.
vec3 diffuse_band2(float x, float sigma) {
    return band2_lookup(max(DIFFUSE_BEND_BLOCK, 0), x, sigma);
}

// The chosen model's bend: its block DIFFUSE_BEND_BLOCK of t_bend (lookdev.registry.models.bent_models: the block of each
// model declaring the table, from the declarations, never numbered by hand).
float diffuse_bend(float x, float sigma) {
    return bend_lookup(max(DIFFUSE_BEND_BLOCK, 0), x, sigma);
}

// D = cos(beta) N + sin(beta) t, t = (E - (N.E) N)/|E - (N.E) N|; N where beta = 0 (N, E unit).
vec3 bent_normal(vec3 N, vec3 E, float bend) {
    if (bend == 0.0) return N;
    vec3 et = E - dot(N, E) * N;
    vec3 d = cos(bend) * N + sin(bend) * et / max(length(et), LOOKDEV_EPS);
    return normalize(d);
}
