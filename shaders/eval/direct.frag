#version 450 core
// `lookdev eval`: evaluates material_direct for arbitrary (L, E) pairs in the local frame where N = +z.
// Texel (x, 2y) of t_dirs holds L and (x, 2y+1) holds E for the pair with index y*width + x.
#include "material/material.glsl"

uniform sampler2D t_dirs;
out vec4 o_color;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec3 L = texelFetch(t_dirs, ivec2(p.x, 2 * p.y), 0).xyz;
    vec3 E = texelFetch(t_dirs, ivec2(p.x, 2 * p.y + 1), 0).xyz;
    o_color = vec4(material_direct(vec3(0.0, 0.0, 1.0), L, E), 1.0);
}
