// Texture maps as sources of declared parameters (lookdev/maps/spec.py documents the remap; numpy twin: maps.remap).
// The prelude declares, per mapped parameter NAME, t_map_NAME, u_map_NAME (scale, bias, log, gain), the per-pixel
// value map_NAME and `#define u_NAME map_NAME`, and MAP_FETCH_ALL assigns every map_NAME; maps_fetch runs it
// once per pixel before any material code reads a parameter. Without maps (MAP_COUNT 0) nothing here exists.
#if GBUFFER_UV
uniform sampler2D t_gbuffer_uv;      // (u, v, du/dx, dv/dx) of the visible surface (gbuffer.frag)
uniform sampler2D t_gbuffer_uv_dy;   // (du/dy, dv/dy, 0, 0)
#endif
#if MAP_COUNT > 0 || NORMAL_MAP

// value = clamp(gain * curve(scale t + bias), lo, hi), per channel; remap.z picks the curve: 0 linear, 1 exp
// (log range), 2 glTF roughness r to Blinn-Phong shininess 2 / clamp(r, R_MIN, 1)^4 - 2 (lookdev/maps/spec.py)
vec3 map_remap(vec3 t, vec4 remap, float lo, float hi) {
    vec3 v = remap.x * t + remap.y;
    if (remap.z > 1.5) {
        vec3 r2 = clamp(v, MAP_R_MIN, 1.0);
        r2 *= r2;
        v = 2.0 / (r2 * r2) - 2.0;
    } else if (remap.z > 0.5) {
        v = exp(v);
    }
    return clamp(remap.w * v, lo, hi);
}

// One lookup with the derivatives the geometry pass stored (the full-screen shading pass has no neighbouring
// fragments of the same triangle to take them from): anisotropic + trilinear through `t` where the pixel
// footprint spans more than one texel, bilinear at level 0 through `t_mag` (the same texture, another sampler)
// where it spans at most one along both screen axes (magnification, or 1:1). That is what anisotropic filtering
// means there; llvmpipe's anisotropic path instead blends neighbouring texels even at 1:1 and with an explicit
// level 0 (a checker read back at 1:1 came out 0.49-0.51 instead of 0 and 1, tests/maps/test_maps.py).
vec4 map_lookup(sampler2D t, sampler2D t_mag, vec2 uv, vec2 dx, vec2 dy) {
    vec2 size = vec2(textureSize(t, 0));
    float extent = max(length(dx * size), length(dy * size));
    return extent <= 1.001 ? texture(t_mag, uv) : textureGrad(t, uv, dx, dy);
}

vec3 map_color(sampler2D t, sampler2D t_mag, vec4 remap, vec2 uv, vec2 dx, vec2 dy, float lo, float hi) {
    return map_remap(map_lookup(t, t_mag, uv, dx, dy).rgb, remap, lo, hi);
}

float map_scalar(sampler2D t, sampler2D t_mag, vec4 remap, vec2 uv, vec2 dx, vec2 dy, float lo, float hi) {
    return map_remap(vec3(map_lookup(t, t_mag, uv, dx, dy).r), remap, lo, hi).x;
}

#endif

#if MAP_COUNT > 0
void maps_fetch(ivec2 pixel) {
    vec4 a = texelFetch(t_gbuffer_uv, pixel, 0);
    vec2 uv = a.xy, dx = a.zw, dy = texelFetch(t_gbuffer_uv_dy, pixel, 0).xy;
    MAP_FETCH_ALL
}
#endif
