// Lambert BRDF (sheet task 3a), twin of src/models/lambert_brdf.rs: getRadiance = albedo.
VEC3 lambert_brdf(VEC3 albedo) {
    return albedo;
}
