#version 450 core
// Supersampling (lookdev/render/accumulation.py): one jittered sample's linear HDR pixel times u_weight. Added into
// the float32 sum with blending ONE, ONE (u_weight = 1); read back from the sum into the HDR target as the mean
// (u_weight = 1 / samples). A non-finite sample stays non-finite in the mean (the checks downstream see it).
uniform sampler2D t_hdr;
uniform float u_weight;
out vec4 o_color;

void main() {
    o_color = vec4(texelFetch(t_hdr, ivec2(gl_FragCoord.xy), 0).rgb * u_weight, 1.0);
}
