// The specular IBL ladder (material/specular_ibl.glsl, SPECULAR_IBL_MODE) at a layered material's two Blinn-Phong
// lobes, the coat's (coat_shininess, F0(n1)) and the bottom's (shininess, its Fresnel factored out: f0 = 1); numpy
// twin lookdev/shading/coat_lobes.py. The ladder reads its lobe through the registry's LOBE_* operations, which
// read the Blinn-Phong lobe's shininess as u_shininess (lookdev/registry/models.py SPECULAR): in a layered program
// that name is, inside the ladder only, the shininess of the lobe being shaded (coat_lobe_shininess, set by
// coat_lobe_ibl), so both lobes go through the one ladder. Included before the ladder (material/material.glsl,
// material/layered.glsl), which it includes itself.
#if LAYERED
float coat_lobe_shininess = 0.0;   // the shininess of the layered lobe the ladder shades now
#define u_shininess coat_lobe_shininess
#endif
#include "material/specular_ibl.glsl"
#if LAYERED
#undef u_shininess

// The ladder's k-free outgoing radiance of the Blinn-Phong lobe of shininess s with Schlick's f0 under the
// environment (the integral of L_env(L) f_s(N, L, E) N.L over the sphere, by SPECULAR_IBL_MODE).
vec3 coat_lobe_ibl(vec3 N, vec3 E, vec3 f0, float s) {
    coat_lobe_shininess = s;
    return specular_ibl(N, E, f0);
}
#endif
