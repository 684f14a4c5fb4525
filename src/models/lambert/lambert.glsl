// Lambert renderer (sheet task 1), twin of mod.rs:
// I = I_light * <L,N> * albedo where <L,N> > 0.
CVEC3 lambert_radiance(CREAL albedo, CVEC3 light_color, CVEC3 light_ambient, Geometry g) {
    return g.ln > CREAL(0) ? light_color * g.ln * albedo : CVEC3(0);
}
