// Oren-Nayar (sheet task 5), twin of mod.rs:
// A = 1 - 0.5 s2/(s2+0.33), B = 0.45 s2/(s2+0.09),
// getRadiance = albedo * (A + B * max(0, cos(phi_i - phi_o)) * sin(alpha) * tan(beta)).
// No angle is computed: sines are cross-product lengths, the cosine of a difference comes
// from the product formula.

// azimuth: 0 = the sheet's polar reading, 1 = Oren & Nayar's azimuth difference.
CVEC3 oren_nayar(CVEC3 albedo, REAL s2, int azimuth, Geometry g) {
    REAL a = REAL(1) - REAL(0.5) * s2 / (s2 + REAL(0.33));
    REAL b = REAL(0.45) * s2 / (s2 + REAL(0.09));
    REAL ci = g.nl;
    REAL co = max(g.nv, REAL(0));
    // Sines as |a x n|: sqrt(1 - c^2) loses all accuracy as c -> 1 (V near N). A view
    // below the horizon counts as grazing (co = 0, so = 1).
    REAL si = length(cross(g.l, g.n));
    REAL so = g.nv > REAL(0) ? length(cross(g.v, g.n)) : REAL(1);
    // The larger angle has the smaller cosine.
    bool i_larger = ci <= co;
    REAL sin_alpha = i_larger ? si : so;
    REAL cos_beta = i_larger ? co : ci;
    REAL sin_beta = i_larger ? so : si;
    REAL tan_beta = sin_beta / (cos_beta + REAL(ON_TAN_EPS));
    REAL cos_phi;
    if (azimuth == 0) {
        cos_phi = ci * co + si * so;
    } else {
        VEC3 lp = g.l - ci * g.n;
        VEC3 vp = g.v - g.nv * g.n;
        REAL ll = length(lp), lv = length(vp);
        if (ll < REAL(ON_PROJ_MIN) || lv < REAL(ON_PROJ_MIN)) {
            guards_fired |= FIRED_ON_PROJ_MIN;
            cos_phi = REAL(0);
        } else {
            cos_phi = dot(lp, vp) / (ll * lv);
        }
    }
    return albedo * CREAL(a + b * max(cos_phi, REAL(0)) * sin_alpha * tan_beta);
}
