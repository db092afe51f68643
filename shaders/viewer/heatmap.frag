#version 450 core
// Viewer only: heat map of the per-pixel difference between a lane and the reference lane, both images the
// lanes' display-referred output (sRGB-encoded values in [0, 1], same size). The error is the RMS over the
// three channels, times u_gain, through an inferno-like ramp (black: equal, white: >= 1 / gain).
uniform sampler2D t_lane;
uniform sampler2D t_ref;
uniform float u_gain;
out vec4 o_color;

// five stops close to matplotlib's inferno at 0, 1/4, 1/2, 3/4 and 1
vec3 heat(float t) {
    const vec3 c0 = vec3(0.0);                      // exactly black: equal pixels
    const vec3 c1 = vec3(0.3320, 0.0600, 0.4300);
    const vec3 c2 = vec3(0.7350, 0.2150, 0.3300);
    const vec3 c3 = vec3(0.9780, 0.5570, 0.0350);
    const vec3 c4 = vec3(0.9880, 0.9980, 0.6450);
    float x = clamp(t, 0.0, 1.0) * 4.0;
    if (x < 1.0) return mix(c0, c1, x);
    if (x < 2.0) return mix(c1, c2, x - 1.0);
    if (x < 3.0) return mix(c2, c3, x - 2.0);
    return mix(c3, c4, x - 3.0);
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec3 d = texelFetch(t_lane, p, 0).rgb - texelFetch(t_ref, p, 0).rgb;
    o_color = vec4(heat(sqrt(dot(d, d) / 3.0) * u_gain), 1.0);
}
