#version 450 core
// First stage of the non-finite pixel count (lookdev/viewer/nonfinite.py): each fragment of a ceil(region / BLOCK)
// target counts the NaN and Inf pixels (any channel) of its BLOCK x BLOCK block of the linear HDR image,
// within the region shown; the CPU adds the few thousand block counts.
uniform sampler2D t_hdr;
uniform ivec4 u_region;        // x, y, w, h in pixels of the image
out vec4 o_count;

const int BLOCK = 16;

void main() {
    ivec2 start = u_region.xy + ivec2(gl_FragCoord.xy) * BLOCK;
    ivec2 stop = min(start + BLOCK, u_region.xy + u_region.zw);
    float nan_count = 0.0;
    float inf_count = 0.0;
    for (int y = start.y; y < stop.y; ++y) {
        for (int x = start.x; x < stop.x; ++x) {
            vec3 c = texelFetch(t_hdr, ivec2(x, y), 0).rgb;
            if (any(isnan(c))) {
                nan_count += 1.0;
            } else if (any(isinf(c))) {
                inf_count += 1.0;
            }
        }
    }
    o_count = vec4(nan_count, inf_count, 0.0, 1.0);
}
