#version 450 core
// Background: the environment seen through each pixel, optionally blurred by walking down the prefiltered chain.
#include "env_specular.glsl"

uniform mat4 u_inv_view_proj;
in vec2 v_uv;
out vec4 o_color;

void main() {
    vec4 far = u_inv_view_proj * vec4(v_uv * 2.0 - 1.0, 1.0, 1.0);
    vec4 near = u_inv_view_proj * vec4(v_uv * 2.0 - 1.0, -1.0, 1.0);
    vec3 d = normalize(far.xyz / far.w - near.xyz / near.w);
    o_color = vec4(env_sample_lod(d, u_background_blur * u_env_max_lod), 1.0);
}
