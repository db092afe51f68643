// env_lights for a layered material (numpy twin lookdev/shading/coat_lobes.py): each split texel of the environment
// (lookdev/environment/lights.py; its table as environment/env_lights.glsl reads it) shaded as a directional light
// through the coat, with the section 2 direct assembly (layered_direct_terms: the coat's lobe, and the bottom's
// diffuse and specular lobes with the top interface's transmission T(N.L) T(N.E) and the coat's absorption Ab(L, E)
// along the light's and the view's refracted paths), sum_t f(N, w_t, E) N.w_t (L_t - R_t) Omega_t per term. The
// chain the ladder reads (coat_lobes.glsl) and the SH / irradiance table the bottom's diffuse IBL reads hold the
// remainder R (the renderer binds the remainder's, lookdev/render/renderer.py), so remainder + lights is the
// environment for every term: a sun reaches the bottom along its own refracted path, which no average over
// directions of the diffuse IBL (<T a>, the bent normal) follows. Included by material/layered.glsl after the
// assembly.
#if HAS_ENV && ENV_LIGHTS && LAYERED
#include "environment/env_lights.glsl"

// The split texels' radiance per term, added to t; rho and rough = (sigma, s_d) give the bottom's diffuse_radiance
// of each light (material_diffuse_roughness), the rest as layered_direct_terms takes it.
void coat_env_lights(vec3 N, vec3 E, vec3 rho, vec2 rough, float shininess, float k, float n1, float n2,
                     float coat_shininess, vec3 alpha, inout LayerTerms t) {
    vec3 top = vec3(0.0), bottom = vec3(0.0), under = vec3(0.0);
    for (int i = 0; i < u_env_light_count; ++i) {
        // environment frame -> world: the inverse of env_unrotate
        vec3 L = latlong_unrotate(texelFetch(t_env_lights, ivec2(i, 0), 0).xyz, -u_env_rotation);
        if (dot(N, L) <= 0.0) continue;             // below the horizon: no light (material_direct's rule)
        vec3 irradiance = texelFetch(t_env_lights, ivec2(i, 1), 0).rgb;
        vec3 diffuse = diffuse_radiance(N, L, E, rho, rough.x, rough.y);
        LayerTerms d = layered_direct_terms(N, L, E, diffuse, shininess, k, n1, n2, coat_shininess, alpha);
        top += d.top * irradiance;
        under += d.bottom_diffuse * irradiance;
        bottom += d.bottom_specular * irradiance;
    }
    t.top += top * u_env_intensity;
    t.bottom_diffuse += under * u_env_intensity;
    t.bottom_specular += bottom * u_env_intensity;
}
#endif
