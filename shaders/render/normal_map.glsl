// Tangent-space normal maps (numpy twin: lookdev/shading/normal_map.py). The geometry pass stores the tangent
// frame (gbuffer.frag: unit T and the handedness w, flipped with N on back faces); the shading pass rebuilds
// B = w cross(N, T) and perturbs N once per pixel, before any material code or debug view reads it.
#if GBUFFER_TANGENT
uniform sampler2D t_gbuffer_tangent;   // (T.xyz, w)
#endif
#if NORMAL_MAP
uniform sampler2D t_map_normal;
uniform sampler2D t_map_normal_mag;    // the same texture, bilinear at level 0 (maps.glsl)
uniform vec4 u_map_normal;             // (green sign: +1 OpenGL / +Y, -1 DirectX / -Y, 0, 0)

// The mapped normal, MikkTSpace convention (Mikkelsen 2008): n = 2 t - 1, n.y *= green sign, n.xy *= strength,
// N' = normalize(n.x T + n.y B + n.z N) with B = w cross(N, T) (T, N interpolated, not re-orthogonalised).
// A vector without direction (filtering between opposite texels, a texel in the plane at strength 0) is N.
vec3 normal_map_normal(vec3 N, vec4 tangent, vec3 texel, float green_sign, float strength) {
    vec3 n = 2.0 * texel - 1.0;
    n.y *= green_sign;
    n.xy *= strength;
    vec3 B = tangent.w * cross(N, tangent.xyz);
    vec3 m = n.x * tangent.xyz + n.y * B + n.z * N;
    float len2 = dot(m, m);
    return len2 > 1e-12 ? m * inversesqrt(len2) : N;
}

// A mapped normal can face away from the viewer (N.E < 0) on a visible surface; every model then sees
// back-facing geometry and shades it black. The fix: below N.E = c (NORMAL_MAP_MIN_N_DOT_E), N becomes the
// nearest unit vector with N.E = c, in the plane of N and E: N' = sqrt(1 - c^2) P + c E with P the unit part of
// N orthogonal to E (E itself when N = -E). Azimuth about the view is kept; lookdev stress checks no NaN or
// black pixel.
const float NORMAL_MAP_MIN_N_DOT_E = 0.01;
vec3 normal_map_face_viewer(vec3 N, vec3 E) {
    float n_dot_e = dot(N, E);
    if (n_dot_e >= NORMAL_MAP_MIN_N_DOT_E) return N;
    vec3 P = N - n_dot_e * E;
    float len2 = dot(P, P);
    if (len2 < 1e-12) return E;
    const float c = NORMAL_MAP_MIN_N_DOT_E;
    return sqrt(1.0 - c * c) * P * inversesqrt(len2) + c * E;
}

vec3 normal_map_apply(vec3 N, vec3 E, ivec2 pixel) {
    vec4 a = texelFetch(t_gbuffer_uv, pixel, 0);
    vec2 dy = texelFetch(t_gbuffer_uv_dy, pixel, 0).xy;
    vec3 texel = map_lookup(t_map_normal, t_map_normal_mag, a.xy, a.zw, dy).rgb;
    vec4 tangent = texelFetch(t_gbuffer_tangent, pixel, 0);
    return normal_map_face_viewer(normal_map_normal(N, tangent, texel, u_map_normal.x, u_normal_strength), E);
}
#endif
