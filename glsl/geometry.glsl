// Twin of Surface::geometry in src/models/mod.rs: the directions one light sees at one point.
struct Geometry {
    VEC3 n;   // normalized normal, zero where the interpolated normal has no length
    VEC3 l;   // to the light, normalized
    VEC3 v;   // to the eye, normalized
    REAL ln;  // <L,N> weight: raw normal in the seed convention, normalized in exact
};

Geometry make_geometry(GEOM_VEC3 p, GEOM_VEC3 raw_n, GEOM_VEC3 eye, GEOM_VEC3 light) {
    GEOM_VEC3 n = safe_normalize(raw_n);
    GEOM_VEC3 l = safe_normalize(light - p);
    GEOM_VEC3 v = safe_normalize(eye - p);
#if SEED
    GEOM_VEC3 wn = raw_n;
#else
    GEOM_VEC3 wn = n;
#endif
    GEOM_REAL ln = (n == GEOM_VEC3(0)) ? GEOM_REAL(0) : dot(l, wn);
    Geometry g;
    g.n = VEC3(n);
    g.l = VEC3(l);
    g.v = VEC3(v);
    g.ln = REAL(ln);
    return g;
}
