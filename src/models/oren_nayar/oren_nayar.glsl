// Oren-Nayar (sheet task 5), twin of mod.rs:
// A = 1 - 0.5 s2/(s2+0.33), B = 0.45 s2/(s2+0.09),
// getRadiance = albedo * (A + B * max(0, cos(phi_i - phi_o)) * sin(alpha) * tan(beta)).
// No angle is computed: sines are cross-product lengths, the cosine of a difference comes
// from the product formula.

// |x| < ON_PROJ_MIN for a projection onto the tangent plane: squared in f32 and f64 (no root);
// in f16 the square of a short projection underflows, so its length is compared, as in mod.rs.
bool on_proj_short(VEC3 x) {
#if PRECISION_F16
    return length(x) < REAL(ON_PROJ_MIN);
#else
    return dot(x, x) < REAL(ON_PROJ_MIN) * REAL(ON_PROJ_MIN);
#endif
}

// azimuth: 0 = the sheet's polar reading, 1 = Oren & Nayar's azimuth difference.
CVEC3 oren_nayar(CVEC3 albedo, REAL s2, int azimuth, Geometry g) {
    REAL a = REAL(1) - REAL(0.5) * s2 / (s2 + REAL(0.33));
    REAL b = REAL(0.45) * s2 / (s2 + REAL(0.09));
    REAL ci = g.nl;
    REAL co = max(g.nv, REAL(0));
    // The larger angle has the smaller cosine.
    bool i_larger = ci <= co;
    REAL cos_beta = i_larger ? co : ci;
    // t = max(0, cos(phi)) sin(alpha) tan(beta).
    REAL t;
    if (azimuth == 0) {
        // Sines as |a x n|: sqrt(1 - c^2) loses all accuracy as c -> 1 (V near N). A view
        // below the horizon counts as grazing (co = 0, so = 1).
        REAL si = length(cross(g.l, g.n));
        REAL so = g.nv > REAL(0) ? length(cross(g.v, g.n)) : REAL(1);
        REAL sin_alpha = i_larger ? si : so;
        REAL sin_beta = i_larger ? so : si;
        REAL tan_beta = sin_beta / (cos_beta + REAL(ON_TAN_EPS));
        t = max(ci * co + si * so, REAL(0)) * sin_alpha * tan_beta;
    } else {
        // The projections onto the tangent plane have lengths |lp| = si and, above the
        // horizon, |vp| = so; {alpha, beta} = {theta_i, theta_o}, so sin(alpha) sin(beta) =
        // si so and t = max(0, <lp,vp>) / (cos(beta) + eps), over |vp| below the horizon
        // (so = 1 there): no root and one division instead of four roots and two divisions.
        VEC3 lp = g.l - ci * g.n;
        VEC3 vp = g.v - g.nv * g.n;
        if (on_proj_short(lp) || on_proj_short(vp)) {
            guards_fired |= FIRED_ON_PROJ_MIN;
            t = REAL(0);
        } else {
            t = max(dot(lp, vp), REAL(0)) / (cos_beta + REAL(ON_TAN_EPS));
            if (!(g.nv > REAL(0))) t *= inversesqrt(dot(vp, vp));
        }
    }
    return albedo * CREAL(a + b * t);
}
