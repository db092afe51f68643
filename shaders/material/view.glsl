// The debug_view choice's pieces (lookdev/registry/models.py; numpy twin: lookdev/shading/view.py): what part of the
// material the image shows.

// The shaded image: diffuse part + specular part.
vec3 view_sum(vec3 diffuse_part, vec3 specular_part) {
    return diffuse_part + specular_part;
}

// One part alone.
vec3 view_part(vec3 part) {
    return part;
}
