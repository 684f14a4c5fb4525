// The unspecialised shader (PassOptions::specialize off): every model compiled in, the light
// count and the materials read from the params block and interpreted at run time. It exists
// to measure what per-scene specialisation buys. brdf_record and model_record are generated
// from the model registry (shadergen::interpreter).
CVEC3 shade_material(uint material, Geometry g, int i) {
    uint o = uint(prm[MATERIAL_TABLE + material]);
    if (int(prm[o]) != BRDF_SHADING_CODE) return model_record(o, i, g);
#if EARLY_EXIT
    if (!(g.ln > CREAL(0))) return CVEC3(0);
#endif
    CVEC3 sum = CVEC3(0);
    int count = int(prm[o + 1u]);
    for (int k = 0; k < count; ++k) {
        sum += brdf_record(o + 2u + RECORD_STRIDE * uint(k), g);
    }
    return g.ln > CREAL(0) ? reflectance_radiance(sum, light_color(i), g) : CVEC3(0);
}

layout(constant_id = 1) const uint MATERIAL = 0u;

CVEC3 shade_pixel(uint texel_material, GEOM_VEC3 p, GEOM_VEC3 raw_n) {
#if MATERIAL_PIPELINES
    uint material = MATERIAL;
#else
    uint material = texel_material;
#endif
    CVEC3 acc = CVEC3(0);
    View w = make_view(p, raw_n, eye_position());
    int lights = int(prm[3]);
    for (int i = 0; i < lights; ++i) {
        Geometry g = make_geometry(w, light_position(i));
        acc += shade_material(material, g, i);
    }
    return acc;
}
