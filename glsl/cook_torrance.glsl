// Cook-Torrance (sheet task 4), twin of src/models/cook_torrance.rs:
// getRadiance = albedo * F*D*G / (denominator * <V,N>), H = (L+V)/|L+V|.

// Beckmann D; 0 where its exponent passes CT_EXPONENT_MAX (also <N,H> = 0).
REAL beckmann(REAL nh, REAL m) {
    REAL c2 = nh * nh;
    REAL t = (REAL(1) - c2) / (c2 * m * m);
    if (!(t <= REAL(CT_EXPONENT_MAX))) {
        guards_fired |= FIRED_CT_EXPONENT_MAX;
        return REAL(0);
    }
    return exp_r(-t) / (REAL(4) * m * m * c2 * c2);
}

// G written as a comparison so that |VH| = 0 gives 1 instead of 0/0.
REAL ct_geometry(REAL nh, REAL nv, REAL nl, REAL vh) {
    REAL g = REAL(2) * abs(nh) * min(abs(nv), abs(nl));
    return g >= abs(vh) ? REAL(1) : g / abs(vh);
}

// Schlick's Fresnel; the base is kept >= 0 because 1 - |VH| can round below 0.
REAL fresnel(REAL vh, REAL r0) {
    REAL b = max(REAL(1) - abs(vh), REAL(0));
    return r0 + (REAL(1) - r0) * (b * b * b * b * b);
}

VEC3 cook_torrance(VEC3 albedo, REAL m, REAL r0, REAL denominator, Geometry g) {
    VEC3 h = VEC3(safe_normalize(GEOM_VEC3(g.l + g.v)));
    REAL nh = dot(g.n, h), nv = g.nv, nl = g.nl, vh = dot(g.v, h);
    REAL vn = nv;
    if (!(abs(nv) >= REAL(CT_VN_MIN))) {
        guards_fired |= FIRED_CT_VN_MIN;
        vn = nv < REAL(0) ? -REAL(CT_VN_MIN) : REAL(CT_VN_MIN);
    }
    REAL s = fresnel(vh, r0) * beckmann(nh, m) * ct_geometry(nh, nv, nl, vh);
    return albedo * (s / (denominator * vn));
}
