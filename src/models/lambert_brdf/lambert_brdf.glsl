// Lambert BRDF (sheet task 3a), twin of mod.rs: getRadiance = albedo.
CVEC3 lambert_brdf(CVEC3 albedo, Geometry g) {
    return albedo;
}
