// Lambert BRDF (sheet task 3a), twin of src/models/lambert_brdf.rs: getRadiance = albedo.
CVEC3 lambert_brdf(CVEC3 albedo) {
    return albedo;
}
