#version 450 core
// Viewer only: first stage of the RMSE reduction between a lane and the reference lane (display-referred
// values, same size). Each fragment of a ceil(size / BLOCK) target sums (a - b)^2 per channel over its
// BLOCK x BLOCK block, and the number of pixels summed; the CPU adds the few thousand block sums in float64.
uniform sampler2D t_lane;
uniform sampler2D t_ref;
uniform ivec2 u_size;          // image size in pixels
out vec4 o_sum;

const int BLOCK = 16;

void main() {
    ivec2 start = ivec2(gl_FragCoord.xy) * BLOCK;
    ivec2 stop = min(start + BLOCK, u_size);
    vec3 s = vec3(0.0);
    for (int y = start.y; y < stop.y; ++y) {
        for (int x = start.x; x < stop.x; ++x) {
            vec3 d = texelFetch(t_lane, ivec2(x, y), 0).rgb - texelFetch(t_ref, ivec2(x, y), 0).rgb;
            s += d * d;
        }
    }
    ivec2 n = max(stop - start, ivec2(0));
    o_sum = vec4(s, float(n.x * n.y));
}
