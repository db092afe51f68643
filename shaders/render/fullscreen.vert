#version 450 core
// A full-screen triangle generated from gl_VertexID; no vertex buffer needed. It lies on the far plane
// (depth 1), so a depth-tested background pass fills only the pixels no surface covered.
out vec2 v_uv;

void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    v_uv = p;
    gl_Position = vec4(p * 2.0 - 1.0, 1.0, 1.0);
}
