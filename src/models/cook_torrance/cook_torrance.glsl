// Cook-Torrance (sheet task 4), twin of mod.rs:
// getRadiance = albedo * F*D*G / (denominator * <V,N>), H = (L+V)/|L+V|, Beckmann D, Schlick F,
// G = min(1, 2|NH| min(|NV|,|NL|) / |VH|).
// The host passes inv_m2 = 1/m^2 and k = 1/(4 m^2 denominator) (parameter-only terms folded in
// f64), and 1/<V,N> comes once per pixel (CookTorrancePixel). H itself is never formed: with
// W = L + V, <N,H> = <N,W>/|W|, |N x H|^2 = |N x W|^2/|W|^2 and <V,H> = <V,W>/|W| (for any
// lengths of L and V: the stress suite's f32-exact inputs are not quite unit), so
//   t = (1 - <N,H>^2)/(<N,H>^2 m^2) = |N x W|^2 / (<N,W>^2 m^2)   (Beckmann's exponent),
//   1/<N,H>^4 = (|W|^2/<N,W>^2)^2,   G = min(1, 2 |<N,W>| min(|NV|,|NL|) / |<V,W>|):
// two divisions per light (1/(<N,W> |W|), and G's) where the textbook form takes five and a
// normalization. |N x W|^2 rather than 1 - <N,H>^2 keeps t accurate as <N,H> -> 1 (for small m
// the f32 cancellation cost 2e-3 relative at m = 0.01).

// 1/<V,N>, |<V,N>| below CT_VN_MIN divided by +-CT_VN_MIN instead (silhouettes).
struct CookTorrancePixel {
    CREAL rcp_vn;
    bool vn_clamped;
};

CookTorrancePixel cook_torrance_pixel(VEC3 n, VEC3 v, REAL nv) {
    CookTorrancePixel px;
    px.vn_clamped = !(abs(nv) >= REAL(CT_VN_MIN));
    CREAL vn = px.vn_clamped ? (nv < REAL(0) ? -CREAL(CT_VN_MIN) : CREAL(CT_VN_MIN)) : CREAL(nv);
    px.rcp_vn = CREAL(1) / vn;
    return px;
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

// multiscatter (multiscatter.rs): the compensation table, read as Table::e_at reads it.
#include "energy_table.glsl"

// `normalized` (mod.rs's textbook): albedo F D G / (4 <N,L><N,V>), k = 1/(4 pi m^2) instead of
// 1/(4 m^2 denominator), G / (<N,L><N,V>) in place of G / <V,N>, 0 unless <N,L>, <N,V> > 0.
// `use_ms`: + ms_scale (1 - E~(<N,L>))(1 - E~(<N,V>)), times <N,L> in the sheet's form.
CVEC3 cook_torrance(CVEC3 albedo, CREAL inv_m2, REAL r0, CREAL k, int normalized, int use_ms, CVEC3 ms_scale, REAL ms_row,
                    CREAL ms_fy, uint ms_base, CookTorrancePixel px, Geometry g) {
    if (normalized != 0 && !(g.nl > REAL(0) && g.nv > REAL(0))) return CVEC3(0);
    if (normalized == 0 && px.vn_clamped) guards_fired |= FIRED_CT_VN_MIN;
    GEOM_VEC3 w = GEOM_VEC3(g.l + g.v);
    GEOM_REAL w2 = dot(w, w);
    GEOM_REAL len = sqrt(w2);
    // Where safe_normalize(L + V) would give H = 0 (L = -V), <N,H> = 0 and D = 0.
    bool no_h = !(len > GEOM_REAL(0) && len >= GEOM_REAL(NORMALIZE_MIN_LEN));
    if (no_h) guards_fired |= FIRED_NORMALIZE_MIN_LEN;
    CREAL nw = CREAL(g.nl) + CREAL(g.nv);
    CREAL vw = CREAL(dot(GEOM_VEC3(g.v), w));
    VEC3 nxw = cross(g.n, VEC3(w));
    // 1/<N,W> and 1/|W| from one division (|<N,W>| <= |W|: the product underflows only
    // where 1/<N,W>^2 passes 1e38 and t, with |N x W|^2 >= |W|^2 - <N,W>^2, its cut).
    CREAL rr = CREAL(1) / (nw * CREAL(len));
    CREAL r = CREAL(len) * rr;
    CREAL r2 = r * r;
    CREAL t = CREAL(dot(nxw, nxw)) * r2 * inv_m2;
    // 0 where t passes CT_EXPONENT_MAX: exp(-t) underflows while 1/<N,H>^4 overflows; also
    // <N,W> = 0 and NaN. A select at the end, not a return: lavapipe would mask every later
    // operation with the return's lanes.
    bool cut = no_h || !(t <= CREAL(CT_EXPONENT_MAX));
    if (cut) guards_fired |= FIRED_CT_EXPONENT_MAX;
    // 1/<N,H>^2 <= 1 + t m^2: bounded where t is, so the products stay finite (elsewhere
    // the select drops them).
    CREAL q = CREAL(w2) * r2;
    // G as a comparison: <V,W> = 0 gives 1 (0/0 otherwise); <V,H> = <V,W>/|W|.
    CREAL gw = CREAL(2) * abs(nw) * CREAL(min(abs(g.nv), abs(g.nl)));
    CREAL geo;
    if (normalized != 0) {
        // As the twin's textbook: <V,H> = |W|/2 (= <L,H>: reciprocal for directions not quite
        // unit), so <V,W> is |W|^2/2; G / (<N,L><N,V>) as geometry_over_cosines:
        // 2 <N,H> / (<V,H> max(<N,L>, <N,V>)) off G's 1 branch, no 0/0 at the horizon.
        vw = CREAL(0.5) * CREAL(w2);
        CREAL nl = CREAL(g.nl), nv = CREAL(g.nv);
        geo = gw >= vw ? CREAL(1) / (nl * nv) : CREAL(2) * nw / (vw * max(nl, nv));
    } else {
        geo = (gw >= abs(vw) ? CREAL(1) : gw / abs(vw)) * px.rcp_vn;
    }
    CREAL dg = exp_c(-t) * k * q * q * geo;
    CREAL s = CREAL(fresnel(REAL(vw * nw * rr), r0)) * dg;
    CVEC3 rad = albedo * (cut ? CREAL(0) : s);
    if (use_ms != 0 && g.nl > REAL(0) && g.nv > REAL(0)) {
        CREAL form = normalized != 0 ? CREAL(1) : CREAL(g.nl);
        rad += ms_scale * (energy_table_loss(ms_base, CREAL(g.nl), CREAL(g.nv), uint(ms_row), ms_fy) * form);
    }
    return rad;
}
