// Cook-Torrance's sampler, twin of sample.rs: Beckmann normals (density D(h) <N,h>, D
// normalised) reflected; pdf D <N,h> / (4 <V,h>). Takes m (the declared roughness).

// A Beckmann normal of width m: tan^2 = -m^2 ln(1 - u0); false where that is not finite.
bool cook_torrance_normal(REAL m, SVEC2 u, out VEC3 h) {
    h = VEC3(0);
    REAL t2 = -m * m * s_log1p(-u.x);
    if (!s_finite(t2)) return false;
    REAL c = REAL(1) / sqrt(REAL(1) + t2);
    REAL s = sqrt(t2 / (REAL(1) + t2));
    REAL a = S_TAU * u.y;
    h = VEC3(s * s_cos(a), s * s_sin(a), c);
    return true;
}

// D(h) <N,h>, with tan^2 = |N x h|^2 / <N,h>^2.
REAL cook_torrance_pdf_h(VEC3 h, REAL m) {
    REAL c = h.z;
    if (c <= REAL(0)) return REAL(0);
    REAL t = (h.x * h.x + h.y * h.y) / (c * c * m * m);
    return s_exp(-t) / (S_PI * m * m * c * c * c);
}

REAL cook_torrance_pdf(REAL m, VEC3 wo, VEC3 wi) {
    VEC3 h;
    REAL vh;
    if (!s_half(wo, wi, h, vh)) return REAL(0);
    return cook_torrance_pdf_h(h, m) / (REAL(4) * vh);
}

bool cook_torrance_sample(REAL m, VEC3 wo, SVEC2 u, out VEC3 wi, out REAL pdf) {
    wi = VEC3(0);
    pdf = REAL(0);
    VEC3 h;
    if (wo.z <= REAL(0) || !cook_torrance_normal(m, u, h)) return false;
    wi = s_reflect(wo, h);
    if (wi.z <= REAL(0)) return false;
    pdf = cook_torrance_pdf(m, wo, wi);
    return pdf > REAL(0) && s_finite(pdf);
}
