// The material dispatchers (numpy twin: lookdev/shading/model.py, whose docstring documents the choices).
//   material_direct(N, L, E): outgoing radiance per unit irradiance (f_r N.L) of one directional light.
//   material_ibl(N, E):       outgoing radiance from the environment (HAS_ENV only).
// Single layer, Eq 1 (Gotanda 2010):  (1 - k F0) diffuse + k specular, k = u_specular_scale; the specular is the
//                                     configuration's lobe (LOBE_RADIANCE / LOBE_AMBIENT / LOBE_ENV, lookdev/registry/models.py).
// Layered, section 2:                 lookdev/shading/layered.py / material/layered.glsl.
// Uniforms are read only where ShaderConfig.used_params() declares them (the #if conditions below mirror it).
#include "material/specular.glsl"
#include "material/ggx.glsl"
#include "material/specular_aa.glsl"
#include "material/ambient_brdf.glsl"
#include "material/diffuse.glsl"
#if HAS_ENV
#include "environment/env_specular.glsl"
#include "material/coat_lobes.glsl"   // the ladder (material/specular_ibl.glsl), at the layered lobes too
#if ENV_LIGHTS
#include "environment/env_lights.glsl"
#endif
#endif
#include "material/layered.glsl"
#include "material/view.glsl"

#include "constants.glsl"
const float MATERIAL_S_MAX = LOOKDEV_S_MAX;   // top of the shininess range

// Normalise; a zero vector stays zero (every cosine with it is 0, the shading is 0, never NaN).
vec3 material_normalize(vec3 v) {
    return v * inversesqrt(max(dot(v, v), 1e-30));
}

// The shininess the diffuse roughness reads: the material's own, not the lobe's as specular_aa widens it (the surface
// pass's prelude names it SPECULAR_AA_SOURCE_SHININESS, lookdev/render/specular_aa.py).
#ifdef SPECULAR_AA_SOURCE_SHININESS
#define MATERIAL_DIFFUSE_SHININESS SPECULAR_AA_SOURCE_SHININESS
#else
#define MATERIAL_DIFFUSE_SHININESS u_shininess
#endif

// The diffuse roughness pair (sigma, s_d) of a model that declares it (DIFFUSE_READS_SIGMA, lookdev/registry/models.py):
// from shininess, Eq 21 sigma = sqrt(2/s); from sigma, Eq 21 inverted s_d = 2/max(sigma^2, 2/S_MAX). A model that
// does not (Lambert, or one reading its own roughness uniform) gets (0, S_MAX).
vec2 material_diffuse_roughness() {
#if DIFFUSE_READS_SIGMA && ROUGHNESS_FROM_MODE == ROUGHNESS_FROM_SHININESS
    return vec2(diffuse_sigma_from_shininess(MATERIAL_DIFFUSE_SHININESS), MATERIAL_DIFFUSE_SHININESS);
#elif DIFFUSE_READS_SIGMA
    return vec2(u_sigma, 2.0 / max(u_sigma * u_sigma, 2.0 / MATERIAL_S_MAX));
#else
    return vec2(0.0, MATERIAL_S_MAX);
#endif
}

// (specular scale k, shininess s of the layered bottom lobe); (0, 0) when the specular is compiled out. The single-layer
// lobe reads its own parameters (LOBE_*: u_shininess or u_roughness), so s is 0 there.
vec2 material_specular_params() {
#if HAS_SPECULAR && LAYERED
    return vec2(u_specular_scale, u_shininess);
#elif HAS_SPECULAR
    return vec2(u_specular_scale, 0.0);
#else
    return vec2(0.0);
#endif
}

#if LAYERED
vec3 material_coat_absorption() {
#if ABSORPTION_MODE == ABSORPTION_NONE
    return vec3(0.0);
#else
    return u_coat_absorption;
#endif
}
#endif

// debug_view: the diffuse part, the specular part, or their sum (lookdev/registry/models.py).
vec3 material_view(vec3 diffuse_part, vec3 specular_part) {
    return DEBUG_VIEW(diffuse_part, specular_part);
}

#if !LAYERED && HAS_SPECULAR
// Eq 1 single layer (Gotanda 2010): ((1 - k F0) diffuse, k specular), for the direct lobe or its IBL counterpart.
void material_single_layer(vec3 diffuse, vec3 specular, float k, out vec3 diffuse_part, out vec3 specular_part) {
    diffuse_part = (1.0 - k * u_f0) * diffuse;
    specular_part = k * specular;
}
#endif

// Eq 1 (Gotanda 2010) or the section 2 layered assembly: f_r N.L of one directional light, per unit irradiance.
vec3 material_direct(vec3 N, vec3 L, vec3 E) {
    N = material_normalize(N);
    L = material_normalize(L);
    E = material_normalize(E);
    if (dot(N, L) <= 0.0) return vec3(0.0);
    vec2 rough = material_diffuse_roughness();
    vec2 spec = material_specular_params();
    vec3 diffuse = diffuse_radiance(N, L, E, u_base_color, rough.x, rough.y);
    vec3 diffuse_part, specular_part;
#if LAYERED
    LayerTerms t = layered_direct_terms(N, L, E, diffuse, spec.y, spec.x, u_coat_ior, u_base_ior, u_coat_shininess,
                                        material_coat_absorption());
    combine_layers(t, diffuse_part, specular_part);
#elif HAS_SPECULAR
    material_single_layer(diffuse, LOBE_RADIANCE(N, L, E, u_f0), spec.x, diffuse_part, specular_part);
#else
    diffuse_part = diffuse;
    specular_part = vec3(0.0);
#endif
    return material_view(diffuse_part, specular_part);
}

#if HAS_ENV
// Image-based lighting: diffuse_ibl (SH) + AmbientBRDF x env_specular (Gotanda 2010); layered: Eq 6-9 or the
// exponential forms (LAYERED_IBL_MODE), the coat's own specular with coat_shininess and F0(n1).
vec3 material_ibl(vec3 N, vec3 E) {
    N = material_normalize(N);
    E = material_normalize(E);
    vec2 rough = material_diffuse_roughness();
    vec2 spec = material_specular_params();
    vec3 diffuse = diffuse_ibl(N, E, u_base_color, rough.x, rough.y);
    vec3 diffuse_part, specular_part;
#if LAYERED
    LayerTerms t = layered_ibl_terms(N, E, diffuse, spec.y, spec.x, u_coat_ior, u_base_ior, u_coat_shininess,
                                     material_coat_absorption());
#if ENV_LIGHTS
    // the split texels through the coat, every term (the IBL above reads the remainder; material/coat_lights.glsl)
    coat_env_lights(N, E, u_base_color, rough, spec.y, spec.x, u_coat_ior, u_base_ior, u_coat_shininess,
                    material_coat_absorption(), t);
#endif
    combine_layers(t, diffuse_part, specular_part);
#elif HAS_SPECULAR
    vec3 lobe = specular_ibl(N, E, u_f0);   // SPECULAR_IBL_MODE over the lobe's declared operations (LOBE_*)
#if ENV_LIGHTS
    lobe += env_lights_specular(N, E);   // the split texels; the chain holds the remainder (env_lights)
#endif
    material_single_layer(diffuse, lobe, spec.x, diffuse_part, specular_part);
#else
    diffuse_part = diffuse;
    specular_part = vec3(0.0);
#endif
    return material_view(diffuse_part, specular_part);
}
#endif
