// Pre-integrated tables (lookdev/registry/models.py `tables`): bilinear between the four surrounding texel centres, clamped
// to the edge, i.e. GL_LINEAR + CLAMP_TO_EDGE at coordinates xy in [0, 1] that put the first and last texel centres
// on 0 and 1; done from texelFetch in fp32 because hardware filtering weights are 8-bit fixed point on many GPUs.
// numpy twin: lookdev/shading/ambient_brdf.py table_lookup.

vec2 table_lookup(sampler2D table, vec2 xy01) {
    ivec2 size = textureSize(table, 0);
    vec2 xy = clamp(xy01, 0.0, 1.0) * vec2(size - ivec2(1));
    ivec2 i0 = min(ivec2(floor(xy)), size - ivec2(2));
    vec2 f = xy - vec2(i0);
    vec2 a = texelFetch(table, i0, 0).xy;
    vec2 b = texelFetch(table, i0 + ivec2(1, 0), 0).xy;
    vec2 c = texelFetch(table, i0 + ivec2(0, 1), 0).xy;
    vec2 d = texelFetch(table, i0 + ivec2(1, 1), 0).xy;
    return mix(a * (1.0 - f.x) + b * f.x, c * (1.0 - f.x) + d * f.x, f.y);
}

// The same lookup of a four-channel table (lookdev/shading/lobe_fit.py).
vec4 table_lookup4(sampler2D table, vec2 xy01) {
    ivec2 size = textureSize(table, 0);
    vec2 xy = clamp(xy01, 0.0, 1.0) * vec2(size - ivec2(1));
    ivec2 i0 = min(ivec2(floor(xy)), size - ivec2(2));
    vec2 f = xy - vec2(i0);
    vec4 a = texelFetch(table, i0, 0);
    vec4 b = texelFetch(table, i0 + ivec2(1, 0), 0);
    vec4 c = texelFetch(table, i0 + ivec2(0, 1), 0);
    vec4 d = texelFetch(table, i0 + ivec2(1, 1), 0);
    return mix(a * (1.0 - f.x) + b * f.x, c * (1.0 - f.x) + d * f.x, f.y);
}
