#version 450 core
// Surface pass: direct lights plus image-based lighting, in linear HDR radiance.
// Which terms exist is decided by the configuration's defines (lookdev/config.py), never by a uniform.
#include "material/material.glsl"

in vec3 v_position;
in vec3 v_normal;
out vec4 o_color;

uniform vec3 u_camera_pos;
#if LIGHT_COUNT > 0
uniform vec3 u_light_dir[LIGHT_COUNT];     // unit vectors towards each light, world space
uniform float u_light_weight[LIGHT_COUNT]; // per-light multiplier on light_intensity * light_color
#endif

void main() {
    vec3 N = normalize(v_normal);
    // Two-sided shading: open meshes show their inside; shade back faces with the flipped normal.
    if (!gl_FrontFacing) N = -N;
    vec3 E = normalize(u_camera_pos - v_position);
    vec3 radiance = vec3(0.0);
#if DEBUG_MODE == DEBUG_NORMAL
    o_color = vec4(N * 0.5 + 0.5, 1.0);
    return;
#elif DEBUG_MODE == DEBUG_N_DOT_E
    o_color = vec4(vec3(clamp(dot(N, E), 0.0, 1.0)), 1.0);
    return;
#endif
#if LIGHT_COUNT > 0
    for (int i = 0; i < LIGHT_COUNT; ++i) {
        radiance += material_direct(N, u_light_dir[i], E) * (u_light_intensity * u_light_weight[i]) * u_light_color;
    }
#endif
#if HAS_ENV
    radiance += material_ibl(N, E);
#endif
    o_color = vec4(radiance, 1.0);
}
