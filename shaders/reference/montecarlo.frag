#version 450 core
// Monte Carlo IBL ground truth (lookdev/reference/montecarlo.py): multi-sample MIS (balance heuristic) over
// environment luminance, cosine and Blinn-Phong (or the configuration's declared) lobes, each technique a randomised Kronecker sequence;
// estimator L_env(L) material_direct(N, L, E) / p(L), plus the extracted
// bright texels (the sun) summed texel by texel, one jittered direction in each; two control variates: c (N.L) L_env
// (exact irradiance) and beta m(L) (m = the BRDF residual, its integral the exact directional albedo, added on the
// CPU: lookdev/reference/mc_albedo.py); the mixture weights per point (t_mc_weights). Pilot passes write, instead of
// the estimate, what the CPU chooses those from: u_mc_pilot = 1, beta's sums (sum w L_env, sum w) with
// w = (Y(m) / p)^2; u_mc_pilot = 2, the second moment of the estimate under each of four candidate mixtures
// (columns of u_mc_candidates), sum Y(g)^2 / (p_k p) for the samples g drawn from p. latlong.glsl comes first:
// material.glsl includes it inside `#if HAS_ENV`, and every file is included once.
#include "environment/latlong.glsl"
#include "material/material.glsl"
#include "reference/mc_sampling.glsl"

uniform sampler2D t_mc_normal;       // packed points: N
uniform sampler2D t_mc_eye;          // packed points: E
uniform sampler2D t_mc_control;      // packed points: control-variate coefficient c (RGB)
uniform sampler2D t_mc_beta;         // packed points: albedo control-variate coefficient beta (RGB; 0 = none)
uniform sampler2D t_mc_weights;      // packed points: mixture weights (environment, cosine, lobe A, lobe B)
uniform int u_mc_pilot;              // 1: beta's sums; 2: the candidates' second moments (instead of the estimate)
uniform mat4 u_mc_candidates;        // u_mc_pilot = 2: four candidate mixtures, one per column
uniform sampler2D t_mc_env;          // radiance less the bright texels, texel (i, j) = column i, row j (0 = top)
uniform sampler2D t_mc_sun;          // 2 rows x count: (i, j, solid angle) of each bright texel; its radiance
uniform sampler2D t_mc_env_pdf;      // solid-angle pdf of luminance sampling, per texel
uniform sampler2D t_mc_marginal;     // (H + 1) x 1 CDF over rows
uniform sampler2D t_mc_conditional;  // (W + 1) x H CDF over columns, per row
uniform int u_mc_count;
uniform int u_mc_index0;             // the first point's index in the whole point set (a tile's offset): seeds the hash
uniform int u_mc_width;
uniform int u_mc_samples;
uniform uint u_mc_seed;
uniform vec2 u_mc_lobe_s;            // Blinn-Phong powers of lobes A and B
uniform int u_mc_sun_count;          // bright texels in t_mc_sun
uniform int u_mc_lobe_declared;      // 1: lobe A is the single-layer lobe's own sampler (LOBE_SAMPLE_H, LOBE_PDF_H)
out vec4 o_color;

// frac(phi_5^-i) * 2^32, i = 1..4 (phi_5 = 1.1673039782614187, the real root of x^6 = x + 1): Roberts' R_5 sequence
const uvec4 MC_ALPHA_A = uvec4(3679390609u, 3152041523u, 2700274805u, 2313257605u);
// frac(phi_2^-i) * 2^32, i = 1, 2 (phi_2 = 1.3247179572447460, the plastic number, x^3 = x + 1): R_2
const uvec2 MC_ALPHA_2 = uvec2(3242174889u, 2447445414u);

// pcg4d (Jarzynski and Olano 2020, "Hash Functions for GPU Rendering")
uvec4 mc_pcg4d(uvec4 v) {
    v = v * 1664525u + 1013904223u;
    v.x += v.y * v.w; v.y += v.z * v.x; v.z += v.x * v.y; v.w += v.y * v.z;
    v ^= v >> 16u;
    v.x += v.y * v.w; v.y += v.z * v.x; v.z += v.x * v.y; v.w += v.y * v.z;
    return v;
}

vec4 mc_uniform4(uvec4 v) {
    return vec4(mc_pcg4d(v) >> 8u) * (1.0 / 16777216.0);   // [0, 1), 24 bits
}

// largest k in [0, n) with cdf[k] <= u, for a CDF of n + 1 entries from 0 to 1 (u < 1): a zero-weight entry is
// never returned
int mc_search(sampler2D cdf, int row, int n, float u) {
    int lo = 0, hi = n;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (texelFetch(cdf, ivec2(mid, row), 0).r <= u) lo = mid; else hi = mid;
    }
    return lo;
}

ivec2 mc_texel(vec3 d) {
    ivec2 size = textureSize(t_mc_env, 0);
    vec2 uv = latlong_uv(d);
    int i = int(floor(uv.x * float(size.x)));
    i = ((i % size.x) + size.x) % size.x;
    int j = clamp(int(floor(uv.y * float(size.y))), 0, size.y - 1);
    return ivec2(i, j);
}

// a direction uniform in solid angle inside latlong texel (i, j) (docs/conventions.md mapping)
vec3 mc_texel_direction(int i, int j, vec2 u) {
    ivec2 size = textureSize(t_mc_env, 0);
    float c0 = cos(MC_PI * float(j) / float(size.y));
    float c1 = cos(MC_PI * float(j + 1) / float(size.y));
    float ct = mix(c0, c1, u.x);
    float st = sqrt(max(1.0 - ct * ct, 0.0));
    float phi = 2.0 * MC_PI * ((float(i) + u.y) / float(size.x) - 0.5);
    return vec3(st * sin(phi), ct, -st * cos(phi));
}

vec3 mc_sample_env(vec4 u) {
    ivec2 size = textureSize(t_mc_env, 0);
    int j = mc_search(t_mc_marginal, 0, size.y, u.x);
    int i = mc_search(t_mc_conditional, j, size.x, u.y);
    return mc_texel_direction(i, j, u.zw);
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    int index = p.y * u_mc_width + p.x;
    if (index >= u_mc_count) { o_color = vec4(0.0); return; }
    vec3 N = normalize(texelFetch(t_mc_normal, p, 0).xyz);
    vec3 E = normalize(texelFetch(t_mc_eye, p, 0).xyz);
    vec3 c = texelFetch(t_mc_control, p, 0).rgb;
    vec3 beta = texelFetch(t_mc_beta, p, 0).rgb;
    vec4 pilot = vec4(0.0);
    // multi-sample MIS (Veach 1997, section 9.2): each technique draws a fixed count n_t of the u_mc_samples, and
    // the balance heuristic weighs every sample by f / sum_t n_t p_t, i.e. f / (N p) with the mixture weights
    // n_t / N; the counts follow the point's mixture (t_mc_weights), the cosine technique keeps at least one
    vec4 wanted = texelFetch(t_mc_weights, p, 0);
    int total = u_mc_samples;
    int n_env = int(floor(wanted.x * float(total) + 0.5));
    int n_cos = max(int(floor(wanted.y * float(total) + 0.5)), 1);
    int n_b = wanted.w > 0.0 ? int(floor(wanted.w * float(total) + 0.5)) : 0;
    n_env = min(n_env, total - n_cos);
    n_b = min(n_b, total - n_cos - n_env);
    int n_a = wanted.z > 0.0 ? total - n_env - n_cos - n_b : 0;
    n_cos = total - n_env - n_a - n_b;
    vec4 w = vec4(n_env, n_cos, n_a, n_b) / float(total);
    ivec3 ends = ivec3(n_env, n_env + n_cos, n_env + n_cos + n_a);
    vec3 sum = vec3(0.0);
    // randomised quasi-Monte Carlo per technique: its j-th sample is the j-th point of a Kronecker sequence
    // (Roberts 2018: R_2, alpha = phi_2^-1, phi_2^-2, for the 2-d techniques; the first four alphas of R_5 for the
    // environment's 4-d draw) in 32-bit fixed point, Cranley-Patterson rotated by a hash of (point, batch seed,
    // technique); each batch is an independent estimate
    for (int k = 0; k < total; ++k) {
        int t = k < ends.x ? 0 : (k < ends.y ? 1 : (k < ends.z ? 2 : 3));
        uint j = uint(k - (t == 0 ? 0 : ends[t - 1]));
        uvec4 shift = mc_pcg4d(uvec4(uint(index + u_mc_index0), u_mc_seed, uint(t), 0x85ebca6bu));
        vec4 b = t == 0 ? vec4((shift + j * MC_ALPHA_A) >> 8u) * (1.0 / 16777216.0)
                        : vec4(vec2((shift.xy + j * MC_ALPHA_2) >> 8u) * (1.0 / 16777216.0), 0.0, 0.0);
        vec3 L;
        if (t == 0) L = mc_sample_env(b);
        else if (t == 1) L = mc_sample_cos(N, b.xy);
        else if (t == 2) L = u_mc_lobe_declared != 0 ? mc_sample_declared(N, E, b.xy)
                                                     : mc_sample_lobe(N, E, b.xy, u_mc_lobe_s.x);
        else L = mc_sample_lobe(N, E, b.xy, u_mc_lobe_s.y);
        if (dot(N, L) <= 0.0) continue;
        // the techniques' pdfs (each where it can draw L; a lobe of weight 0 is not evaluated)
        vec4 pt = vec4(0.0, max(dot(N, L), 0.0) / MC_PI, 0.0, 0.0);
        if (w.x > 0.0) pt.x = texelFetch(t_mc_env_pdf, mc_texel(L), 0).r;
        if (w.z > 0.0) pt.z = u_mc_lobe_declared != 0 ? mc_pdf_declared(N, E, L)
                                                       : mc_pdf_lobe(N, E, L, u_mc_lobe_s.x);
        if (w.w > 0.0) pt.w = mc_pdf_lobe(N, E, L, u_mc_lobe_s.y);
        float pdf = dot(w, pt);
        if (pdf <= 0.0) continue;
        // control variates c (N.L)+ L_env and beta m(L), whose integrals c E(N) and beta a_m(E) the CPU adds
        vec3 f = material_direct(N, L, E) - c * max(dot(N, L), 0.0);
        vec3 env = texelFetch(t_mc_env, mc_texel(L), 0).rgb;
        sum += f * (env - beta) / pdf;
        const vec3 Y = vec3(0.2126, 0.7152, 0.0722);   // Rec. 709 luminance (environment.LUMINANCE)
        if (u_mc_pilot == 1) {
            float y = dot(f, Y) / pdf;
            pilot += y * y * vec4(env, 1.0);
        } else if (u_mc_pilot == 2) {
            float g = dot(f * (env - beta), Y);
            pilot += g * g / (pdf * (pt * u_mc_candidates));   // p_k = dot(candidate k, pt)
        }
    }
    if (u_mc_pilot != 0) { o_color = pilot; return; }
    sum /= float(total);
    // the bright texels: integral over texel t of [f - c (N.L)+] L_t, one direction uniform in its solid angle
    for (int t = 0; t < u_mc_sun_count; ++t) {
        vec3 texel = texelFetch(t_mc_sun, ivec2(t, 0), 0).xyz;
        vec2 u = mc_uniform4(uvec4(uint(index + u_mc_index0), u_mc_seed, uint(t), 0x165667b1u)).xy;
        vec3 L = mc_texel_direction(int(texel.x), int(texel.y), u);
        if (dot(N, L) <= 0.0) continue;
        vec3 f = material_direct(N, L, E) - c * dot(N, L);
        sum += f * texelFetch(t_mc_sun, ivec2(t, 1), 0).rgb * texel.z;
    }
    o_color = vec4(sum, 1.0);
}
