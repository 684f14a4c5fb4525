// BRDF framework / reflectance renderer (sheet task 3), twin of mod.rs:
// per light where <L,N> > 0, the sum of getRadiance over the material's BRDFs, weighted by
// <L,N> and multiplied by the light colour. The generated code evaluates the sum only where
// g.ln > 0 and hands it here.
CVEC3 reflectance_radiance(CVEC3 brdf_sum, CVEC3 light_color, Geometry g) {
    return brdf_sum * g.ln * light_color;
}
