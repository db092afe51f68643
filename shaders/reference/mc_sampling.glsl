// Direction sampling of the Monte Carlo ground truth (shaders/reference/montecarlo.frag): the cosine lobe around N,
// the normalised Blinn-Phong half-vector lobe, p_h = (s+1)/(2 pi) (n.h)^s, p_L = p_h / (4 E.h), and the GGX
// distribution of half vectors, p_h = D(h) n.h (Walter et al. 2007 Eq 35-36), p_L = p_h / (4 E.h), with their
// pdfs. tests/reference/test_mc_sampling.py checks each sampler against its pdf (chi-square, as Mitsuba tests its samplers).

#include "constants.glsl"
const float MC_PI = LOOKDEV_PI;

// orthonormal basis around n (Duff et al. 2017, "Building an Orthonormal Basis, Revisited")
void mc_basis(vec3 n, out vec3 t, out vec3 b) {
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float c = n.x * n.y * a;
    t = vec3(1.0 + s * n.x * n.x * a, s * c, -s * n.x);
    b = vec3(c, s + n.y * n.y * a, -n.y);
}

vec3 mc_sample_cos(vec3 N, vec2 u) {
    vec3 t, b;
    mc_basis(N, t, b);
    float r = sqrt(u.x), phi = 2.0 * MC_PI * u.y;
    return r * cos(phi) * t + r * sin(phi) * b + sqrt(max(1.0 - u.x, 0.0)) * N;
}

// E reflected about the half vector of polar cosine ch around N at azimuth 2 pi u (both half-vector samplers)
vec3 mc_reflect_about_half(vec3 N, vec3 E, float ch, float u) {
    vec3 t, b;
    mc_basis(N, t, b);
    float sh = sqrt(max(1.0 - ch * ch, 0.0));
    float phi = 2.0 * MC_PI * u;
    vec3 h = sh * cos(phi) * t + sh * sin(phi) * b + ch * N;
    return 2.0 * dot(E, h) * h - E;
}

// The half vector of (L, E) for the half-vector pdfs: false where it is undefined or below either surface side
bool mc_half_vector(vec3 N, vec3 E, vec3 L, out vec3 h, out float nh, out float eh) {
    h = L + E;
    float len = length(h);
    nh = 0.0;
    eh = 0.0;
    if (len < 1e-6) return false;
    h /= len;
    nh = dot(N, h);
    eh = dot(E, h);
    return nh > 0.0 && eh > 1e-7;
}

vec3 mc_sample_lobe(vec3 N, vec3 E, vec2 u, float s) {
    return mc_reflect_about_half(N, E, exp2(log2(max(u.x, 1e-30)) / (s + 1.0)), u.y);
}

float mc_pdf_lobe(vec3 N, vec3 E, vec3 L, float s) {
    vec3 h;
    float nh, eh;
    if (!mc_half_vector(N, E, L, h, nh, eh)) return 0.0;
    return (s + 1.0) / (2.0 * MC_PI) * exp2(s * log2(nh)) / (4.0 * eh);
}

// GGX half vectors (Walter et al. 2007 Eq 35-36): cos^2 th = (1 - u) / (1 + (a^2 - 1) u), phi uniform; L = reflect.
vec3 mc_sample_ggx(vec3 N, vec3 E, vec2 u, float a) {
    float c2 = (1.0 - u.x) / (1.0 + (a * a - 1.0) * u.x);
    return mc_reflect_about_half(N, E, sqrt(max(c2, 0.0)), u.y);
}

// p_L = D(h) n.h / (4 E.h), D = a^2 / (pi ((n.h)^2 (a^2 - 1) + 1)^2) (Walter et al. 2007 Eq 33), written with
// |n x h|^2 as ggx.glsl does
float mc_pdf_ggx(vec3 N, vec3 E, vec3 L, float a) {
    vec3 h;
    float nh, eh;
    if (!mc_half_vector(N, E, L, h, nh, eh)) return 0.0;
    vec3 c = cross(N, h);
    float d = dot(c, c) + nh * nh * a * a;
    return a * a / (MC_PI * d * d) * nh / (4.0 * eh);
}
