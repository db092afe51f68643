#version 450 core
// The background's full-screen triangle (on the far plane, like fullscreen.vert) with the world-space view ray
// of each vertex. On the far plane view-space z is constant, so the ray (far point minus near point) is linear
// in screen space and interpolates exactly: the fragment shader only normalises it.
uniform mat4 u_inv_view_proj;
out vec3 v_dir;

void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2)) * 2.0 - 1.0;
    vec4 far = u_inv_view_proj * vec4(p, 1.0, 1.0);
    vec4 near = u_inv_view_proj * vec4(p, -1.0, 1.0);
    v_dir = far.xyz / far.w - near.xyz / near.w;
    gl_Position = vec4(p, 1.0, 1.0);
}
