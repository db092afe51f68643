// Geometric specular anti-aliasing (specular_aa = geometric; numpy twin: lookdev/shading/specular_aa.py, same names).
// Projected-space NDF filtering of Tokuyoshi and Kaplanyan 2019, "Improved Geometric Specular Antialiasing"
// (I3D 2019, the isotropic filter of their listing), after Kaplanyan, Hill, Patney and Lefohn 2016, "Filtering
// Distributions of Normals for Shading Antialiasing" (HPG 2016): the normal's variation across the pixel, from its
// screen-space derivatives, is a Gaussian kernel in the slope space of the lobe; convolving a Beckmann-like lobe
// with it adds the kernel's roughness^2 to the lobe's alpha^2, clamped (kappa) so that a discontinuity does not
// turn a mirror into a diffuser.
// The surface pass (render/surface.frag) takes the derivatives of the shading normal after the normal map, so the
// map's variation across the pixel is included (its variation inside a texel of a coarser mip level is not).

// SPECULAR_AA_SCREEN_VARIANCE (sigma^2 of the pixel filter, pixels^2: 1/12, the box of lookdev's supersampling) and
// SPECULAR_AA_KAPPA (the clamp, 0.18) are defines of the specular_aa choice (lookdev/registry/models.py), declared in
// lookdev/registry/constants.py.
#ifdef SPECULAR_AA_KAPPA
// The kernel's roughness^2: min(2 sigma^2 (|dN/dx|^2 + |dN/dy|^2), kappa) (Tokuyoshi and Kaplanyan 2019,
// their listing: the slope-space covariance of the filter's footprint, isotropic by its trace).
float specular_aa_kernel2(vec3 dndx, vec3 dndy) {
    float variance = SPECULAR_AA_SCREEN_VARIANCE * (dot(dndx, dndx) + dot(dndy, dndy));
    return min(2.0 * variance, SPECULAR_AA_KAPPA);
}
#endif

// alpha^2 widened by the kernel, saturated at 1 (Tokuyoshi and Kaplanyan 2019, their listing).
float specular_aa_alpha2(float alpha2, float k2) {
    return min(alpha2 + k2, 1.0);
}

// The GGX / Beckmann roughness r (alpha = r^2, lookdev/registry/parameters.py) widened on alpha^2 = r^4
// (Tokuyoshi and Kaplanyan 2019, their listing); k2 = 0 returns r itself.
float alpha_widen_roughness(float roughness, float k2) {
    if (k2 <= 0.0) return roughness;
    float r2 = roughness * roughness;
    return sqrt(sqrt(specular_aa_alpha2(r2 * r2, k2)));
}

// The Eq 1 Blinn-Phong power widened through its equivalent roughness: alpha^2 = 2 / (s + 2) (Walter et al. 2007,
// section 5.2), alpha'^2 by the kernel, back to s' = 2 / alpha'^2 - 2 (Tokuyoshi and Kaplanyan 2019, their listing);
// k2 = 0 returns s itself.
float bp_widen_shininess(float shininess, float k2) {
    if (k2 <= 0.0) return shininess;
    float alpha2 = specular_aa_alpha2(2.0 / (max(shininess, 0.0) + 2.0), k2);
    return max(2.0 / alpha2 - 2.0, 0.0);
}
