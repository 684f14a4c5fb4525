// Oren-Nayar (sheet task 5), twin of src/models/oren_nayar.rs:
// A = 1 - 0.5 s2/(s2+0.33), B = 0.45 s2/(s2+0.09),
// getRadiance = albedo * (A + B * max(0, cos(phi_i - phi_o)) * sin(alpha) * tan(beta)).
// No angle is computed: sines from cosines, the cosine of a difference by the product formula.
REAL sin_from_cos(REAL c) {
    return sqrt(max(REAL(1) - c * c, REAL(0)));
}

// azimuth: 0 = the sheet's polar reading, 1 = Oren & Nayar's azimuth difference.
VEC3 oren_nayar(VEC3 albedo, REAL s2, int azimuth, VEC3 v, VEC3 l, VEC3 n) {
    REAL a = REAL(1) - REAL(0.5) * s2 / (s2 + REAL(0.33));
    REAL b = REAL(0.45) * s2 / (s2 + REAL(0.09));
    REAL ci = dot(l, n);
    REAL co = max(dot(v, n), REAL(0));
    REAL si = sin_from_cos(ci), so = sin_from_cos(co);
    REAL cos_alpha = min(ci, co), cos_beta = max(ci, co);
    REAL sin_alpha = sin_from_cos(cos_alpha);
    REAL tan_beta = sin_from_cos(cos_beta) / (cos_beta + REAL(ON_TAN_EPS));
    REAL cos_phi;
    if (azimuth == 0) {
        cos_phi = ci * co + si * so;
    } else {
        VEC3 lp = l - dot(l, n) * n;
        VEC3 vp = v - dot(v, n) * n;
        REAL ll = length(lp), lv = length(vp);
        cos_phi = (ll < REAL(ON_PROJ_MIN) || lv < REAL(ON_PROJ_MIN)) ? REAL(0) : dot(lp, vp) / (ll * lv);
    }
    return albedo * (a + b * max(cos_phi, REAL(0)) * sin_alpha * tan_beta);
}
