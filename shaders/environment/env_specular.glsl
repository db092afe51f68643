// Environment lookups shared by the surface and background passes.
// t_env_prefiltered is a latlong mip chain (see lookdev/environment/prefilter.py): level k holds the environment convolved
// with the normalised Phong lobe (R.L)^p_k, p_k = u_env_p0 / 4^k; level 0 is the sharp environment.
// A Blinn-Phong lobe (n.h)^s is matched by the Phong lobe of power p = s/4 around the reflection vector
// (the half-angle is half the reflected angle: (cos th)^s ~ exp(-s th^2/2) = exp(-(s/4) (2 th)^2 / 2)).
#include "environment/latlong.glsl"

uniform sampler2D t_env_prefiltered;
uniform float u_env_p0;        // Phong power of level 0
uniform float u_env_max_lod;   // index of the last level

// World direction -> the environment's own frame: undo the rotation about +Y (docs/conventions.md).
vec3 env_unrotate(vec3 d) {
    return latlong_unrotate(d, u_env_rotation);
}

float env_lod_for_phong(float p) {
    // p = p0 / 4^lod  ->  lod = 0.5 * log2(p0 / p)
    return clamp(0.5 * log2(u_env_p0 / max(p, 1e-6)), 0.0, u_env_max_lod);
}

vec3 env_sample_lod(vec3 d, float lod) {
    return textureLod(t_env_prefiltered, latlong_uv(env_unrotate(d)), lod).rgb * u_env_intensity;
}

// Prefiltered radiance along R for the Blinn-Phong lobe of power s (Gotanda 2010 AmbientBRDF split, see
// equations.md section 1): the normalised lobe average of the incident radiance.
vec3 env_specular(vec3 R, float s) {
    return env_sample_lod(R, env_lod_for_phong(0.25 * s));
}
