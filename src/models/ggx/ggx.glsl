// GGX (Walter et al. 2007, BRDF Explorer's walter.brdf), twin of mod.rs:
// kd/pi + ks D G F / (4 <N,L><N,V>), 0 where <N,L> < 0 or <N,V> < 0.
// The host passes kd/pi, ks, a2 = alpha^2, a2/pi and ior^2 - 1 (parameter-only terms folded
// in f64).

// The file's smithG_GGX(c) / c = 2 / (c + sqrt(c^2 + a2 (1 - c^2))), here halved: finite at
// c = 0. A range quantity: 1/alpha reaches 1e4.
CREAL ggx_smith_over_cos(REAL c, CREAL a2) {
    CREAL cc = CREAL(c);
    return CREAL(1) / (cc + sqrt(cc * cc + a2 * (CREAL(1) - cc * cc)));
}

// The dielectric Fresnel term, c = <V,H> >= 0, e = ior^2 - 1 > 0 (folded on the host in f64:
// rounding ior = 1.001 to f32 alone costs 1e-4 of F). g - c is computed as e / (g + c)
// (g^2 - c^2 = e): the subtraction cancels as ior -> 1 (1.2e-4 of f32 at ior 1.001).
REAL ggx_fresnel(REAL c, REAL e) {
    REAL g = sqrt(e + c * c);
    REAL gmc = e / (g + c);
    REAL a = gmc / (g + c);
    REAL b = (c * (g + c) - REAL(1)) / (c * gmc + REAL(1));
    return REAL(0.5) * a * a * (REAL(1) + b * b);
}

// multiscatter (multiscatter.rs): the compensation table, read as Table::e_at reads it.
#include "energy_table.glsl"

CVEC3 ggx(CREAL kd_pi, CREAL ks, CREAL a2, CREAL a2_pi, REAL ior2m1, int use_fresnel, int use_ms, CREAL ms_scale, REAL ms_row,
          CREAL ms_fy, uint ms_base, Geometry g) {
    REAL nl = g.nl, nv = g.nv;
    Half f;
    if (!upper_half(g, f)) return CVEC3(0);
    REAL nh = f.nh, vh = f.vh;
    // <N,H>^2 (a2 - 1) + 1 as |N x H|^2 + <N,H>^2 a2 (no cancellation as <N,H> -> 1); 0 only
    // where H is (NORMALIZE_MIN_LEN fired), D = 0 there.
    CREAL t = CREAL(f.s2) + CREAL(nh * nh) * a2;
    CREAL d = t > CREAL(0) ? a2_pi / (t * t) : CREAL(0);
    REAL fr = use_fresnel != 0 ? ggx_fresnel(vh, ior2m1) : REAL(1);
    CREAL spec = ks * d * CREAL(fr) * ggx_smith_over_cos(nl, a2) * ggx_smith_over_cos(nv, a2);
    if (use_ms != 0 && ms_scale != CREAL(0)) {
        uint k = uint(ms_row);
        spec += ms_scale * energy_table_loss(ms_base, CREAL(nl), CREAL(nv), k, ms_fy);
    }
    return CVEC3(kd_pi + spec);
}
