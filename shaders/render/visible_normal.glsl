// The shading normal of a visible pixel, bent towards the viewer where the interpolated normal faces away.
// numpy twin: lookdev/shading/visible_normal.py (the constant and the formula are documented there).
// An interpolated vertex normal on a visible triangle can face away from the eye (N.E <= 0) on silhouettes and
// on the ring edges of the shader ball. The layered model evaluates its view-dependent factors (the coat's
// transmittance T(N.E), the absorption along the view path, the AmbientBRDF at N.E) at max(N.E, eps) there, where
// all of them vanish: the pixel turns black next to neighbours at N.E ~ 0.1. The normal is moved along E until
// N.E = VISIBLE_MIN_NE before normalising (the shading-normal adaptation of Keller et al. 2017, "The Iray Light
// Transport Simulation and Rendering System", section A.3, with E in place of the reflected direction).
const float VISIBLE_MIN_NE = 0.1;

vec3 visible_normal(vec3 N, vec3 E) {
    float n_dot_e = dot(N, E);
    if (n_dot_e >= VISIBLE_MIN_NE) return N;
    return normalize(N + (VISIBLE_MIN_NE - n_dot_e) * E);
}
