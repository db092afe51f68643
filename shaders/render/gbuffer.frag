#version 450 core
// Geometry pass of the deferred renderer: the world-space shading normal (flipped towards the viewer on back
// faces, for two-sided shading) and position of the visible surface. The material runs afterwards once per
// pixel (surface.frag), with full SIMD occupancy instead of on the mesh's many tiny triangles.
in vec3 v_position;
in vec3 v_normal;
layout(location = 0) out vec4 o_normal;
layout(location = 1) out vec4 o_position;
#if GBUFFER_UV
// texture coordinates and their screen derivatives, for the maps the shading pass samples (maps.glsl)
in vec2 v_uv;
layout(location = 2) out vec4 o_uv;
layout(location = 3) out vec4 o_uv_dy;
#endif
#if GBUFFER_PART
flat in float v_part;        // written to the position target's w: the shading pass of each part reads it
#endif
#if GBUFFER_TANGENT
// the tangent frame of a normal map (normal_map.glsl): T orthogonalised against N (Gram-Schmidt) and w, both
// flipped with N on back faces so that B = w cross(N, T) keeps its direction
in vec4 v_tangent;
layout(location = 4) out vec4 o_tangent;
#endif

void main() {
    vec3 N = normalize(v_normal);
    if (!gl_FrontFacing) N = -N;
    o_normal = vec4(N, 1.0);
#if GBUFFER_PART
    o_position = vec4(v_position, v_part);
#else
    o_position = vec4(v_position, 1.0);
#endif
#if GBUFFER_UV
    o_uv = vec4(v_uv, dFdx(v_uv));
    o_uv_dy = vec4(dFdy(v_uv), 0.0, 0.0);
#endif
#if GBUFFER_TANGENT
    vec3 T = v_tangent.xyz - dot(v_tangent.xyz, N) * N;
    T *= inversesqrt(max(dot(T, T), 1e-30));
    o_tangent = vec4(T, gl_FrontFacing ? v_tangent.w : -v_tangent.w);
#endif
}
