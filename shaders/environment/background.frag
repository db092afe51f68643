#version 450 core
// Background: the environment seen through each pixel, optionally blurred by walking down the prefiltered chain.
#include "environment/env_specular.glsl"

in vec3 v_dir;
out vec4 o_color;

void main() {
    o_color = vec4(env_sample_lod(normalize(v_dir), u_background_blur * u_env_max_lod), 1.0);
}
