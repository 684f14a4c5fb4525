// The unspecialised shader (PassOptions::specialize off): every model compiled in, the light
// count and the materials read from the params block and interpreted at run time. It exists
// to measure what per-scene specialisation buys.
CVEC3 shade_material(uint material, Geometry g, int i) {
    uint o = uint(prm[MATERIAL_TABLE + material]);
    int kind = int(prm[o]);
    if (kind == 0) return lambert_radiance(C(o + 1u), light_color(i), g);
    if (kind == 1) return phong_radiance(C3(o + 1u), C3(o + 4u), C3(o + 7u), P(o + 10u), -1, light_color(i), light_ambient(i), g);
#if EARLY_EXIT
    if (!(g.ln > CREAL(0))) return CVEC3(0);
#endif
    CVEC3 sum = CVEC3(0);
    int count = int(prm[o + 1u]);
    for (int k = 0; k < count; ++k) {
        uint b = o + 2u + 7u * uint(k);
        int type = int(prm[b]);
        if (type == 0) {
            sum += lambert_brdf(C3(b + 1u));
        } else if (type == 1) {
            sum += cook_torrance(C3(b + 1u), C(b + 4u), P(b + 5u), C(b + 6u), g);
        } else {
            sum += oren_nayar(C3(b + 1u), P(b + 4u), type - 2, g);
        }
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
