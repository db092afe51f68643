#version 450 core
// Surface pass: direct lights plus image-based lighting, in linear HDR radiance, once per covered pixel from the
// G-buffer the geometry pass wrote (gbuffer.frag); the renderer depth-tests this full-screen triangle so pixels
// the mesh leaves uncovered are skipped. Which terms exist is decided by the configuration's defines
// (lookdev/registry/config.py), never by a uniform.
#include "material/material.glsl"
#include "render/visible_normal.glsl"
#include "render/maps.glsl"
#include "render/normal_map.glsl"

uniform sampler2D t_gbuffer_normal;
uniform sampler2D t_gbuffer_position;
out vec4 o_color;

uniform vec3 u_camera_pos;
#if PART_SELECT
uniform float u_part;                      // this pass shades the pixels of one mesh part (part_passes.py)
#endif
#if LIGHT_COUNT > 0
uniform vec3 u_light_dir[LIGHT_COUNT];     // unit vectors towards each light, world space
uniform float u_light_weight[LIGHT_COUNT]; // per-light multiplier on light_intensity * light_color
#endif

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
#if PART_SELECT
    if (abs(texelFetch(t_gbuffer_position, pixel, 0).w - u_part) > 0.5) discard;
#endif
#if MAP_COUNT > 0
    maps_fetch(pixel);
#endif
    vec3 N = texelFetch(t_gbuffer_normal, pixel, 0).xyz;
    vec3 position = texelFetch(t_gbuffer_position, pixel, 0).xyz;
    vec3 E = normalize(u_camera_pos - position);
    N = visible_normal(N, E);
#if NORMAL_MAP
    N = normal_map_apply(N, E, pixel);     // on the visible normal; a mapped normal facing away is turned too
#endif
#if SPECULAR_AA_MODE == SPECULAR_AA_GEOMETRIC
    // specular_aa: the lobe's parameter widened by the shading normal's variation over the pixel (its screen-space
    // derivatives, the normal map's included; material/specular_aa.glsl). Across the mesh's silhouette (a quad
    // neighbour the geometry pass did not cover: its G-buffer w is 0) the difference is not the surface's: that
    // axis adds nothing. specular_aa_lobe holds the material's value first, which LOBE_WIDEN reads as the lobe's
    // parameter (lookdev/render/specular_aa.py); every material call below reads the widened value.
    float aa_cover = texelFetch(t_gbuffer_normal, pixel, 0).w;
    vec3 aa_dndx = dFdx(N), aa_dndy = dFdy(N);
    float aa_cover_dx = dFdx(aa_cover), aa_cover_dy = dFdy(aa_cover);
    aa_dndx = aa_cover_dx == 0.0 ? aa_dndx : vec3(0.0);
    aa_dndy = aa_cover_dy == 0.0 ? aa_dndy : vec3(0.0);
    specular_aa_lobe = SPECULAR_AA_SOURCE;
    specular_aa_lobe = LOBE_WIDEN(specular_aa_kernel2(aa_dndx, aa_dndy));
#endif
    vec3 radiance = vec3(0.0);
#if DEBUG_MODE == DEBUG_NORMAL
    o_color = vec4(N * 0.5 + 0.5, 1.0);
    return;
#elif DEBUG_MODE == DEBUG_N_DOT_E
    o_color = vec4(vec3(clamp(dot(N, E), 0.0, 1.0)), 1.0);
    return;
#elif DEBUG_MODE == DEBUG_TANGENT
    o_color = vec4(texelFetch(t_gbuffer_tangent, pixel, 0).xyz * 0.5 + 0.5, 1.0);
    return;
#elif DEBUG_MODE == DEBUG_UV
    o_color = vec4(fract(texelFetch(t_gbuffer_uv, pixel, 0).xy), 0.0, 1.0);
    return;
#elif DEBUG_MODE == DEBUG_MAPPED_VALUE
    o_color = vec4(MAP_DEBUG_VALUE, 1.0);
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
