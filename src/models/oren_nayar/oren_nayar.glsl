// Oren-Nayar (sheet task 5), twin of mod.rs:
// A = 1 - 0.5 s2/(s2+0.33), B = 0.45 s2/(s2+0.09) (the host passes A and B, folded in f64),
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

// The view's terms, once per pixel: sin(theta_o) = |V x N| (polar reading; 1 below the
// horizon, which counts as grazing), and V's projection vp onto the tangent plane with the
// factor that makes |vp| count as 1 below the horizon (azimuth reading).
struct OrenNayarPixel {
    REAL so;
    VEC3 vp;
    bool vp_short;
    REAL vp_scale;
};

OrenNayarPixel oren_nayar_pixel(VEC3 n, VEC3 v, REAL nv) {
    OrenNayarPixel px;
    // sqrt(1 - c^2) loses all accuracy as c -> 1 (V near N); |V x N| does not.
    px.so = nv > REAL(0) ? length(cross(v, n)) : REAL(1);
    px.vp = v - nv * n;
    px.vp_short = on_proj_short(px.vp);
    px.vp_scale = nv > REAL(0) ? REAL(1) : inversesqrt(dot(px.vp, px.vp));
    return px;
}

// azimuth: 0 = the sheet's polar reading, 1 = Oren & Nayar's azimuth difference.
CVEC3 oren_nayar(CVEC3 albedo, REAL a, REAL b, int azimuth, OrenNayarPixel px, Geometry g) {
    REAL ci = g.nl;
    REAL co = max(g.nv, REAL(0));
    // The larger angle has the smaller cosine.
    bool i_larger = ci <= co;
    REAL cos_beta = i_larger ? co : ci;
    // t = max(0, cos(phi)) sin(alpha) tan(beta).
    REAL t;
    if (azimuth == 0) {
        REAL si = length(cross(g.l, g.n));
        REAL so = px.so;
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
        if (on_proj_short(lp) || px.vp_short) {
            guards_fired |= FIRED_ON_PROJ_MIN;
            t = REAL(0);
        } else {
            t = max(dot(lp, px.vp), REAL(0)) / (cos_beta + REAL(ON_TAN_EPS)) * px.vp_scale;
        }
    }
    return albedo * CREAL(a + b * t);
}
