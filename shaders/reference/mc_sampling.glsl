// Direction sampling of the Monte Carlo ground truth (shaders/reference/montecarlo.frag): the cosine lobe around N,
// the normalised Blinn-Phong half-vector lobe, p_h = (s+1)/(2 pi) (n.h)^s, p_L = p_h / (4 E.h), and, in a program
// with the material's macros, the half vectors of the configuration's declared lobe (its `sample_h` and `pdf_h`
// operations, lookdev/registry/models.py SPECULAR), p_L = p_h / (4 E.h) (Walter et al. 2007 Eq 14, 35-36), with their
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

// The declared lobe's half vectors (LOBE_SAMPLE_H: the inverse CDF of cos theta_h; phi uniform), L = reflect; the
// pdf p_L = LOBE_PDF_H(n.h, |n x h|^2) / (4 E.h), |n x h|^2 as the lobes' GLSL takes it
#ifdef LOBE_SAMPLE_H
vec3 mc_sample_declared(vec3 N, vec3 E, vec2 u) {
    return mc_reflect_about_half(N, E, LOBE_SAMPLE_H(u.x), u.y);
}

float mc_pdf_declared(vec3 N, vec3 E, vec3 L) {
    vec3 h;
    float nh, eh;
    if (!mc_half_vector(N, E, L, h, nh, eh)) return 0.0;
    vec3 c = cross(N, h);
    return LOBE_PDF_H(nh, dot(c, c)) / (4.0 * eh);
}
#endif
