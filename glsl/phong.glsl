// Phong (sheet task 2), twin of src/models/phong.rs, per light:
// I = rA*IA + rD*IC*max(0,<L,N>) + rS*IC*max(0,<R,V>)^m, R = 2<L,N>N - L,
// specular only where <L,N> > 0, x^0 = 1 (lavapipe's pow(0,0) is 0).
CVEC3 phong_radiance(CVEC3 ambient, CVEC3 diffuse, CVEC3 specular, REAL shininess,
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
        REAL spec = shininess == REAL(0) ? REAL(1) : pow_r(rv, shininess);
        CVEC3 lit = diffuse * light_color * CREAL(ln) + specular * light_color * CREAL(spec);
        result += ln > REAL(0) ? lit : CVEC3(0);
    }
    return result;
}
