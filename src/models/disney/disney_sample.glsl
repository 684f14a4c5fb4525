// Disney's sampler, twin of sample.rs: a one-sample mixture of the cosine lobe, the
// anisotropic GTR2 visible normals and GTR1's normals, reflected. Takes the lobes' weights
// (wd, ws, wc), ax, ay and GTR1's a^2 and normalisation, folded on the host.

// A GTR1 normal: cos^2 theta = (1 - a2^(1 - u0)) / (1 - a2).
VEC3 disney_gtr1_normal(REAL a2, SVEC2 u) {
    REAL c2 = clamp((REAL(1) - s_pow(a2, REAL(1) - u.x)) / (REAL(1) - a2), REAL(0), REAL(1));
    REAL s = sqrt(REAL(1) - c2);
    REAL a = S_TAU * u.y;
    return VEC3(s * s_cos(a), s * s_sin(a), sqrt(c2));
}

// GTR1's D(h) <N,h>.
REAL disney_gtr1_pdf_h(VEC3 h, REAL a2, REAL norm) {
    REAL t = h.x * h.x + h.y * h.y + a2 * h.z * h.z;
    return h.z > REAL(0) && t > REAL(0) ? norm / t * h.z : REAL(0);
}

REAL disney_pdf(REAL wd, REAL ws, REAL wc, REAL ax, REAL ay, REAL a2, REAL norm, VEC3 wo, VEC3 wi) {
    VEC3 h;
    REAL vh;
    if (!s_half(wo, wi, h, vh)) return REAL(0);
    REAL coat = wc > REAL(0) ? wc * disney_gtr1_pdf_h(h, a2, norm) / (REAL(4) * vh) : REAL(0);
    return wd * cosine_pdf(wo, wi) + ws * s_ggx_vndf_pdf(wo, wi, ax, ay) + coat;
}

bool disney_sample(REAL wd, REAL ws, REAL wc, REAL ax, REAL ay, REAL a2, REAL norm, VEC3 wo, SVEC2 u, out VEC3 wi, out REAL pdf) {
    wi = VEC3(0);
    pdf = REAL(0);
    if (wo.z <= REAL(0)) return false;
    SVEC2 t = u;
    int lobe = s_choose(wd, ws, wc, t);
    if (lobe == 0) {
        REAL p;
        if (!cosine_sample(wo, t, wi, p)) return false;
    } else if (lobe == 1) {
        if (!s_ggx_vndf_sample(wo, ax, ay, t, wi)) return false;
    } else {
        wi = s_reflect(wo, disney_gtr1_normal(a2, t));
    }
    pdf = disney_pdf(wd, ws, wc, ax, ay, a2, norm, wo, wi);
    return wi.z > REAL(0) && pdf > REAL(0) && s_finite(pdf);
}
