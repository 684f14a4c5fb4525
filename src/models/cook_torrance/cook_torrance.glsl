// Cook-Torrance (sheet task 4), twin of mod.rs:
// getRadiance = albedo * F*D*G / (denominator * <V,N>), H = (L+V)/|L+V|.

// Beckmann D; 0 where its exponent passes CT_EXPONENT_MAX (also <N,H> = 0). The exponent's
// numerator 1 - <N,H>^2 is |N x H|^2, which keeps its accuracy as <N,H> -> 1 (for small m
// the f32 cancellation in 1 - c^2 cost 2e-3 relative at m = 0.01). A range quantity:
// 1/(4 m^2) alone passes f16's 65504 for m < 0.002.
CREAL beckmann(CREAL nh, CREAL s2, CREAL m) {
    CREAL c2 = nh * nh;
    CREAL t = s2 / (c2 * m * m);
    if (!(t <= CREAL(CT_EXPONENT_MAX))) {
        guards_fired |= FIRED_CT_EXPONENT_MAX;
        return CREAL(0);
    }
    return exp_c(-t) / (CREAL(4) * m * m * c2 * c2);
}

// G written as a comparison so that |VH| = 0 gives 1 instead of 0/0.
REAL ct_geometry(REAL nh, REAL nv, REAL nl, REAL vh) {
    REAL g = REAL(2) * abs(nh) * min(abs(nv), abs(nl));
    return g >= abs(vh) ? REAL(1) : g / abs(vh);
}

// Schlick's Fresnel; the base is kept >= 0 because 1 - |VH| can round below 0.
REAL fresnel(REAL vh, REAL r0) {
    REAL b = max(REAL(1) - abs(vh), REAL(0));
#if POW5_LIBRARY
    return r0 + (REAL(1) - r0) * pow(b, REAL(5));
#else
    return r0 + (REAL(1) - r0) * (b * b * b * b * b);
#endif
}

CVEC3 cook_torrance(CVEC3 albedo, CREAL m, REAL r0, CREAL denominator, Geometry g) {
    VEC3 h = VEC3(safe_normalize(GEOM_VEC3(g.l + g.v)));
    REAL nh = dot(g.n, h), nv = g.nv, nl = g.nl, vh = dot(g.v, h);
    VEC3 nxh = cross(g.n, h);
    REAL vn = nv;
    if (!(abs(nv) >= REAL(CT_VN_MIN))) {
        guards_fired |= FIRED_CT_VN_MIN;
        vn = nv < REAL(0) ? -REAL(CT_VN_MIN) : REAL(CT_VN_MIN);
    }
    CREAL d = beckmann(CREAL(nh), CREAL(dot(nxh, nxh)), m);
    CREAL s = CREAL(fresnel(vh, r0) * ct_geometry(nh, nv, nl, vh)) * d;
    return albedo * (s / (denominator * CREAL(vn)));
}
