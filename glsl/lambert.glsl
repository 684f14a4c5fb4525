// Lambert renderer (sheet task 1), twin of src/models/lambert.rs:
// I = I_light * <L,N> * albedo where <L,N> > 0.
VEC3 lambert_radiance(REAL albedo, VEC3 light_color, Geometry g) {
    return g.ln > REAL(0) ? light_color * g.ln * albedo : VEC3(0);
}
