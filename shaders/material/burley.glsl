// Burley's diffuse (Burley 2012, "Physically-Based Shading at Disney", section 5.3, Eq of f_d):
//   f_d = (rho/pi) (1 + (F_D90 - 1)(1 - cos theta_l)^5) (1 + (F_D90 - 1)(1 - cos theta_v)^5),
//   F_D90 = 0.5 + 2 r cos^2(theta_d),  cos theta_d = L.H, so cos^2(theta_d) = (1 + L.E)/2,
// r = u_diffuse_roughness in [0, 1]. numpy twin: lookdev/shading/burley.py (same names, same clamps). The `burley`
// value of the `diffuse` choice (lookdev/registry/models.py); the input rules of diffuse.glsl (diffuse_geometry: N.L <= 0
// gives 0, a back-facing eye is bent onto the horizon). Its directional albedo is the pre-integrated table
// t_burley_albedo (column N.E, row r), built by lookdev/shading/burley.py albedo_table.
#include "material/table.glsl"

uniform sampler2D t_burley_albedo;

// Schlick's (1 - c)^5 weight of Burley's retro-reflection, c clamped to [0, 1].
float burley_weight(float c) {
    float m = 1.0 - clamp(c, 0.0, 1.0);
    float m2 = m * m;
    return m2 * m2 * m;
}

// Burley 2012 f_d N.L per unit irradiance (see the file header); g = diffuse_geometry(N, L, E).
vec3 burley(vec3 N, vec3 L, vec3 E, vec3 rho, float roughness) {
    vec3 g = diffuse_geometry(N, L, E);
    float le = g.z + g.y * g.x;                        // L.E of the (horizon-bent) eye: s_q + (N.E)(N.L)
    float cos2_d = clamp(0.5 * (1.0 + le), 0.0, 1.0);  // cos^2 of the half angle, (1 + L.E)/2
    float fd90 = 0.5 + 2.0 * clamp(roughness, 0.0, 1.0) * cos2_d;
    float fl = 1.0 + (fd90 - 1.0) * burley_weight(g.x);
    float fv = 1.0 + (fd90 - 1.0) * burley_weight(g.y);
    return rho * (DIFFUSE_INV_PI * (g.x * fl * fv));
}

// Eq 26's directional albedo of Burley's diffuse per unit rho, (1/pi) int f_d/rho N.L dL, from the table.
vec3 burley_albedo(float mu, vec3 rho, float roughness) {
    return vec3(table_lookup(t_burley_albedo, vec2(clamp(mu, 0.0, 1.0), clamp(roughness, 0.0, 1.0))).x);
}

// Eq 28's linear DC scale, endpoint-exact as for the Oren-Nayar models: f + g (1 - x), f = a(1), g = a(0) - a(1).
vec3 burley_eq28(float x, vec3 rho, float roughness) {
    vec3 f = burley_albedo(1.0, rho, roughness);
    return f + (burley_albedo(0.0, rho, roughness) - f) * (1.0 - clamp(x, 0.0, 1.0));
}
