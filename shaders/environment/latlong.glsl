// Latitude-longitude (equirectangular) mapping of docs/conventions.md; the numpy twin is lookdev/environment/latlong.py.
//   u = atan2(d.x, -d.z) / (2 pi) + 0.5      v = acos(d.y) / pi
//   d = (sin(theta) sin(phi), cos(theta), -sin(theta) cos(phi)),  phi = 2 pi (u - 0.5),  theta = pi v
// The top image row looks up (+Y), the image centre towards -Z, u = 0.75 towards +X.
//
// Texture orientation: the image is uploaded top row first, with no flip, so the texture's row 0 (t = 0 in
// OpenGL) is the image's top row and the texture is sampled at (s, t) = (u, v) directly. Use GL_REPEAT in s
// (the seam at u = 0/1 faces +Z) and GL_CLAMP_TO_EDGE in t. atan2 jumps by 2 pi at the seam, so implicit
// derivatives are wrong there: sample with textureLod (or textureGrad), never with implicit-LOD texture().
// No uniforms (the environment rotation is an argument of latlong_unrotate).

#include "constants.glsl"
const float LATLONG_PI = LOOKDEV_PI;

// docs/conventions.md "Latitude-longitude": inverse mapping; d need not be unit length (not zero).
// v = acos(d.y) / pi is computed as atan(|d.xz|, d.y) / pi, the same angle, accurate near the poles.
vec2 latlong_uv(vec3 d) {
    // atan(y, x) is undefined at x = y = 0 (the poles), where any u is right: use u = 0.5 as numpy does
    float phi = (d.x != 0.0 || d.z != 0.0) ? atan(d.x, -d.z) : 0.0;
    return vec2(phi / (2.0 * LATLONG_PI) + 0.5, atan(length(d.xz), d.y) / LATLONG_PI);
}

// docs/conventions.md "Latitude-longitude": forward mapping, unit direction
vec3 latlong_dir(vec2 uv) {
    float phi = 2.0 * LATLONG_PI * (uv.x - 0.5);
    float theta = LATLONG_PI * uv.y;
    float s = sin(theta);
    return vec3(s * sin(phi), cos(theta), -s * cos(phi));
}

// docs/conventions.md "Environment rotation": a world direction in the frame of an environment turned by `degrees` about +Y
// (the rotation undone; the lookups of env_specular.glsl and irradiance_map.glsl).
vec3 latlong_unrotate(vec3 d, float degrees) {
    float a = radians(degrees);
    float c = cos(a), s = sin(a);
    return vec3(c * d.x - s * d.z, d.y, s * d.x + c * d.z);
}
