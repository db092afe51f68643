#version 450 core
// The irradiance table (lookdev/environment/irradiance.py): for the output texel's normal n, the exact clamped-cosine
// convolution E(n) = sum over every texel t of the source of L_t max(0, n.w_t) Omega_t (w_t the texel centre,
// Omega_t its exact solid angle, docs/conventions.md), i.e. Ramamoorthi and Hanrahan 2001's E(n) with no SH
// truncation. The numpy twin is lookdev.environment.irradiance.irradiance_table.
#include "environment/latlong.glsl"

uniform sampler2D t_source;    // RGB radiance, texel (i, j) = column i, row j (row 0 = top)
in vec2 v_uv;
out vec4 o_color;

void main() {
    vec3 n = latlong_dir(v_uv);
    ivec2 size = textureSize(t_source, 0);
    vec3 sum = vec3(0.0);
    for (int j = 0; j < size.y; ++j) {
        float theta0 = LATLONG_PI * float(j) / float(size.y);
        float theta1 = LATLONG_PI * float(j + 1) / float(size.y);
        float omega = (2.0 * LATLONG_PI / float(size.x)) * (cos(theta0) - cos(theta1));
        float v = (float(j) + 0.5) / float(size.y);
        vec3 row = vec3(0.0);
        for (int i = 0; i < size.x; ++i) {
            float c = dot(n, latlong_dir(vec2((float(i) + 0.5) / float(size.x), v)));
            if (c > 0.0) row += c * texelFetch(t_source, ivec2(i, j), 0).rgb;
        }
        sum += omega * row;
    }
    o_color = vec4(sum, 1.0);
}
