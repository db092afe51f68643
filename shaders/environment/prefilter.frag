#version 450 core
// One level of the prefiltered environment chain (lookdev/environment/prefilter.py): for the output texel's direction R,
// the normalised Phong-lobe average  int L(w) (R.w)^p dw / int (R.w)^p dw  over the hemisphere around R,
// estimated by filtered importance sampling (Krivanek and Colbert 2008, GPU Gems 3 ch. 20): samples drawn from
// the lobe pdf (p+1)/(2 pi) (R.w)^p, each read from the source mip whose texel solid angle matches the sample's;
// or (u_from_level >= 0) the chain's level above convolved with the kernel lobe that widens it to this level's.
#include "environment/latlong.glsl"

uniform sampler2D t_source;    // the sanitised environment with its box-filtered mip chain
uniform float u_power;         // Phong power p of this level
uniform int u_samples;
uniform vec2 u_source_size;    // level-0 size of t_source
uniform float u_from_level;    // < 0: t_source is the environment (each sample at its solid angle's mip); else the
                               // chain, read at exactly this level (the previous one: lobes compose)
in vec2 v_uv;
out vec4 o_color;

#include "constants.glsl"
const float PI = LOOKDEV_PI;

// Hammersley point i of n (radical inverse in base 2).
vec2 hammersley(uint i, uint n) {
    return vec2(float(i) / float(n), float(bitfieldReverse(i)) * 2.3283064365386963e-10);
}

void main() {
    vec3 R = latlong_dir(v_uv);
    vec3 up = abs(R.y) < 0.999 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 T = normalize(cross(up, R));
    vec3 B = cross(R, T);
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    float texel_solid_angle_base = (2.0 * PI / u_source_size.x) * (PI / u_source_size.y);
    for (int i = 0; i < u_samples; ++i) {
        vec2 xi = hammersley(uint(i), uint(u_samples));
        float cos_t = pow(1.0 - xi.y, 1.0 / (u_power + 1.0));   // inverse CDF of the (p+1) cos^p lobe
        float sin_t = sqrt(max(0.0, 1.0 - cos_t * cos_t));
        float phi = 2.0 * PI * xi.x;
        vec3 w = cos(phi) * sin_t * T + sin(phi) * sin_t * B + cos_t * R;
        float pdf = (u_power + 1.0) / (2.0 * PI) * pow(cos_t, u_power);
        float sample_solid_angle = 1.0 / (float(u_samples) * pdf);
        float texel = texel_solid_angle_base * max(sqrt(max(0.0, 1.0 - w.y * w.y)), 1e-3);
        float lod = u_from_level >= 0.0 ? u_from_level : max(0.5 * log2(sample_solid_angle / texel) + 1.0, 0.0);
        sum += textureLod(t_source, latlong_uv(w), lod).rgb;
        weight += 1.0;
    }
    o_color = vec4(sum / weight, 1.0);
}
