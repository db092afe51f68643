// Diffuse image-based lighting from the irradiance table (DIFFUSE_IBL_IRRADIANCE_MAP; lookdev/environment/irradiance.py):
// E(N), the exact clamped-cosine convolution of the environment, read bilinearly from a small latlong table in
// the environment's own frame and scaled by env_intensity. numpy twin: lookdev.environment.irradiance.lookup.
// Included whatever the mode (an include inside a false #if would still count as included); no uniform outside
// the mode's block.
#include "environment/latlong.glsl"

#if DIFFUSE_IBL_MODE == DIFFUSE_IBL_IRRADIANCE_MAP
uniform sampler2D t_irradiance;

// Ramamoorthi and Hanrahan 2001, E(n) without SH truncation: the table computed when the environment loads.
vec3 irradiance_map(vec3 N) {
    return textureLod(t_irradiance, latlong_uv(latlong_unrotate(N, u_env_rotation)), 0.0).rgb * u_env_intensity;
}
#endif
