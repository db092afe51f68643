// The environment's brightest texels as exact lights (env_lights, lookdev/environment/lights.py; numpy twin
// lookdev/shading/env_lights.py, whose docstring states the rule): the specular of the split texels, the lobe's own
// BRDF (LOBE_RADIANCE) integrated over each light's block of texels of excess radiance L_t - R_t, beside the
// specular IBL of the remainder R that t_env_prefiltered then holds (structured importance sampling's split,
// Agarwal et al. 2003). A light is a point of its block's irradiance where the lobe is wide beside the block or
// the block lies in the lobe's tail; otherwise each split texel of its block is summed as k x k sub-cells (the
// brute force's quadrature, lookdev/reference/brute_force.py).
#include "environment/latlong.glsl"
#include "constants.glsl"

// (count, 3 + b^2) RGBA32F (EnvLights.table): row 0 the directions (environment frame), row 1 the irradiances,
// row 2 (column, row, w, h) of the block's first texel and the environment's size, rows 3 + b r + c the excess
// radiance of the block's texel (c, r)
uniform sampler2D t_env_lights;
uniform int u_env_light_count;

#if !LAYERED   // a layered material shades the lights through its coat (material/coat_lights.glsl)
// Sub-cells per texel side: the smallest power of two up to LOOKDEV_LIGHT_MAX_SUBCELLS with LOOKDEV_LIGHT_CELLS
// cells across the lobe's narrow axis `width` (env_lights.subcells in the twin).
int env_lights_subcells(float texel, float width) {
    float need = texel * LOOKDEV_LIGHT_CELLS / max(width, 1e-30);
    float k = exp2(ceil(log2(max(need, 1.0))));
    return int(min(k, LOOKDEV_LIGHT_MAX_SUBCELLS));
}

// One split texel (c, r) of excess radiance `excess` as k x k sub-cells at their centres, each with its exact
// solid angle (2 pi / (w k)) (cos theta_top - cos theta_bottom).
vec3 env_lights_texel(vec3 N, vec3 E, int c, int r, vec2 size, int k, vec3 excess) {
    vec3 sum = vec3(0.0);
    float fk = float(k);
    for (int y = 0; y < k; ++y) {
        float top = LATLONG_PI * (float(r) + float(y) / fk) / size.y;
        float bottom = LATLONG_PI * (float(r) + float(y + 1) / fk) / size.y;
        float omega = 2.0 * LATLONG_PI / (size.x * fk) * (cos(top) - cos(bottom));
        float v = (float(r) + (float(y) + 0.5) / fk) / size.y;
        for (int x = 0; x < k; ++x) {
            float u = (float(c) + (float(x) + 0.5) / fk) / size.x;
            vec3 L = latlong_unrotate(latlong_dir(vec2(u, v)), -u_env_rotation);   // environment frame -> world
            sum += LOBE_RADIANCE(N, L, E, u_f0) * omega;
        }
    }
    return sum * excess;
}

vec3 env_lights_specular(vec3 N, vec3 E) {
    int rows = textureSize(t_env_lights, 0).y;
    int b = int(round(sqrt(float(rows - 3))));
    float n_dot_e = dot(N, E);
    float ne = max(n_dot_e, LOOKDEV_EPS);
    float s = max(LOBE_POWER(ne), 1e-6);
    float width = 2.0 * ne / sqrt(s);                                 // the reflected lobe's narrow axis
    float theta_c = acos(min(1.0, exp(log(LOOKDEV_LIGHT_NEAR) / s)));
    vec3 R = 2.0 * n_dot_e * N - E;
    vec2 size = texelFetch(t_env_lights, ivec2(0, 2), 0).zw;          // the environment's (w, h)
    float texel = 2.0 * LATLONG_PI / max(size.x, 1.0);
    float side = float(b) * texel;
    // the lobe wide beside a block: every light a point; else those in the lobe's cone over their texels
    bool narrow = side * LOOKDEV_LIGHT_CELLS > width;
    float cos_cone = cos(min(LATLONG_PI, sqrt(2.0) * side + 2.0 * theta_c));
    int k = env_lights_subcells(texel, width);
    vec3 sum = vec3(0.0);
    // the points: every light where the lobe is wide beside a block (the loop as tight as a point light's)
    for (int i = 0; i < u_env_light_count; ++i) {
        // environment frame -> world: the inverse of env_unrotate
        vec3 L = latlong_unrotate(texelFetch(t_env_lights, ivec2(i, 0), 0).xyz, -u_env_rotation);
        if (!narrow || dot(R, L) <= cos_cone) sum += LOBE_RADIANCE(N, L, E, u_f0) * texelFetch(t_env_lights,
                                                                                              ivec2(i, 1), 0).rgb;
    }
    if (!narrow) return sum * u_env_intensity;
    // the lights in the narrow lobe's cone, texel by texel in sub-cells
    for (int i = 0; i < u_env_light_count; ++i) {
        vec3 L = latlong_unrotate(texelFetch(t_env_lights, ivec2(i, 0), 0).xyz, -u_env_rotation);
        if (dot(R, L) <= cos_cone) continue;
        vec4 at = texelFetch(t_env_lights, ivec2(i, 2), 0);            // (column, row, w, h)
        for (int t = 0; t < b * b; ++t) {
            vec3 excess = texelFetch(t_env_lights, ivec2(i, 3 + t), 0).rgb;
            int r = int(at.y) + t / b;
            if (all(equal(excess, vec3(0.0))) || r >= int(at.w)) continue;
            sum += env_lights_texel(N, E, int(at.x) + t % b, r, at.zw, k, excess);
        }
    }
    return sum * u_env_intensity;
}
#endif
