// The environment's brightest texels as exact lights (env_lights, lookdev/environment/lights.py; numpy twin
// lookdev/shading/env_lights.py): the specular of the split texels, sum_t f(N, w_t, E) N.w_t (L_t - R_t) Omega_t
// with the lobe's own BRDF (LOBE_RADIANCE), beside the specular IBL of the remainder R that t_env_prefiltered then
// holds (structured importance sampling's split, Agarwal et al. 2003).
#include "environment/latlong.glsl"

uniform sampler2D t_env_lights;   // (count, 2) RGBA32F: row 0 the directions (environment frame), row 1 irradiances
uniform int u_env_light_count;

#if !LAYERED   // a layered material shades the lights through its coat (material/coat_lights.glsl)
vec3 env_lights_specular(vec3 N, vec3 E) {
    vec3 sum = vec3(0.0);
    for (int i = 0; i < u_env_light_count; ++i) {
        // environment frame -> world: the inverse of env_unrotate
        vec3 L = latlong_unrotate(texelFetch(t_env_lights, ivec2(i, 0), 0).xyz, -u_env_rotation);
        sum += LOBE_RADIANCE(N, L, E, u_f0) * texelFetch(t_env_lights, ivec2(i, 1), 0).rgb;
    }
    return sum * u_env_intensity;
}
#endif
