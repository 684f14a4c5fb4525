// Phong (sheet task 2), twin of mod.rs, per light:
// I = rA*IA + rD*IC*max(0,<L,N>) + rS*IC*max(0,<R,V>)^m, R = 2<L,N>N - L,
// specular only where <L,N> > 0, x^0 = 1 (lavapipe's pow(0,0) is 0).
// int_shininess: the shininess when it is a small integer the scene specialised on, else -1.
CVEC3 phong_radiance(CVEC3 ambient, CVEC3 diffuse, CVEC3 specular, REAL shininess, int int_shininess,
                     CVEC3 light_color, CVEC3 light_ambient, Geometry g) {
    REAL ln = g.nl;
#if PHONG_AMBIENT
    CVEC3 result = ambient * light_ambient;
#else
    CVEC3 result = CVEC3(0);
#endif
#if EARLY_EXIT
    if (ln > REAL(0)) {
#else
    {
#endif
        VEC3 r = REAL(2) * ln * g.n - g.l;
        REAL rv = max(dot(r, g.v), REAL(0));
        REAL spec;
        if (int_shininess >= 0) {
            // A small integer shininess, specialised by the scene (a literal here, so the
            // loop unrolls): repeated multiplication, faster than pow and exact to rounding;
            // x^0 = 1 is the empty product.
            spec = REAL(1);
            for (int k = 0; k < int_shininess; ++k) spec *= rv;
        } else {
            spec = shininess == REAL(0) ? REAL(1) : pow_r(rv, shininess);
        }
        CVEC3 lit = diffuse * light_color * CREAL(ln) + specular * light_color * CREAL(spec);
        result += ln > REAL(0) ? lit : CVEC3(0);
    }
    return result;
}
