// GGX's sampler, twin of sample.rs: with weight w = ks/(ks+kd) the GGX visible normals
// reflected, else the cosine lobe; pdf the mixture's. Takes w and alpha (folded on the host:
// the BRDF's own values carry alpha^2).

REAL ggx_pdf(REAL w, REAL alpha, VEC3 wo, VEC3 wi) {
    if (wo.z <= REAL(0)) return REAL(0);
    REAL spec = w > REAL(0) ? w * s_ggx_vndf_pdf(wo, wi, alpha, alpha) : REAL(0);
    return spec + (REAL(1) - w) * cosine_pdf(wo, wi);
}

bool ggx_sample(REAL w, REAL alpha, VEC3 wo, SVEC2 u, out VEC3 wi, out REAL pdf) {
    wi = VEC3(0);
    pdf = REAL(0);
    if (wo.z <= REAL(0)) return false;
    SVEC2 t = u;
    if (s_choose(w, REAL(1) - w, REAL(0), t) == 0) {
        if (!s_ggx_vndf_sample(wo, alpha, alpha, t, wi)) return false;
    } else {
        REAL p;
        if (!cosine_sample(wo, t, wi, p)) return false;
    }
    pdf = ggx_pdf(w, alpha, wo, wi);
    return pdf > REAL(0) && s_finite(pdf);
}
