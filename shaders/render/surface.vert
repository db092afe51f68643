#version 450 core
in vec3 in_position;
in vec3 in_normal;

uniform mat4 u_model;        // framing: centre and scale the mesh into the unit sphere
uniform mat4 u_view_proj;

out vec3 v_position;         // world space
out vec3 v_normal;           // world space, not normalised (interpolated)
#if GBUFFER_UV
in vec2 in_uv;
out vec2 v_uv;
#endif
#if GBUFFER_PART
in float in_part;            // index of the mesh part (per-part materials, lookdev/render/part_passes.py)
flat out float v_part;
#endif
#if GBUFFER_TANGENT
in vec4 in_tangent;          // unit tangent and handedness w (lookdev/mesh/parts.py)
out vec4 v_tangent;
#endif

void main() {
    vec4 world = u_model * vec4(in_position, 1.0);
    v_position = world.xyz;
    v_normal = mat3(u_model) * in_normal;   // u_model is a uniform scale + translation: no inverse-transpose needed
    gl_Position = u_view_proj * world;
#if GBUFFER_UV
    v_uv = in_uv;
#endif
#if GBUFFER_PART
    v_part = in_part;
#endif
#if GBUFFER_TANGENT
    v_tangent = vec4(mat3(u_model) * in_tangent.xyz, in_tangent.w);
#endif
}
