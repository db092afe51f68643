#version 450 core
// Geometry pass of the deferred renderer: the world-space shading normal (flipped towards the viewer on back
// faces, for two-sided shading) and position of the visible surface. The material runs afterwards once per
// pixel (surface.frag), with full SIMD occupancy instead of on the mesh's many tiny triangles.
in vec3 v_position;
in vec3 v_normal;
layout(location = 0) out vec4 o_normal;
layout(location = 1) out vec4 o_position;

void main() {
    vec3 N = normalize(v_normal);
    if (!gl_FrontFacing) N = -N;
    o_normal = vec4(N, 1.0);
    o_position = vec4(v_position, 1.0);
}
