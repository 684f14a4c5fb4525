// Burley's principled BRDF (BRDF Explorer's disney.brdf), twin of mod.rs. The host passes the
// parameter-only terms (mod.rs `derived`): the diffuse colour Cdlin (1 - metallic) / pi, the
// sheen colour, Cspec0, subsurface, roughness, ax, ay, clearcoat / 4, GTR1's a^2 and
// normalisation, GTR2's 1 / (pi ax ay).

REAL disney_schlick(REAL u) {
    REAL m = clamp(REAL(1) - u, REAL(0), REAL(1));
    REAL m2 = m * m;
    return m2 * m2 * m;
}

// 1 / (c + sqrt((w.x ax)^2 + (w.y ay)^2 + c^2)); a range quantity (1 / ax reaches 1000).
CREAL disney_smith_aniso(REAL c, REAL wx, REAL wy, CREAL ax, CREAL ay) {
    CREAL cc = CREAL(c), x = CREAL(wx) * ax, y = CREAL(wy) * ay;
    return CREAL(1) / (cc + sqrt(x * x + y * y + cc * cc));
}

REAL disney_smith(REAL c, REAL a) {
    REAL b = c * c;
    return REAL(1) / (c + sqrt(a + b - a * b));
}

// multiscatter (multiscatter.rs): GGX's compensation table, read as Table::e_at reads it.
#include "energy_table.glsl"

CVEC3 disney(CVEC3 diffuse_color, CVEC3 sheen_color, CVEC3 spec0, REAL subsurface, REAL roughness,
             CREAL ax, CREAL ay, CREAL clearcoat, CREAL gtr1_a2, CREAL gtr1_norm, CREAL gtr2_norm,
             CVEC3 ms_scale, REAL ms_row, CREAL ms_fy, uint ms_base, Geometry g) {
    REAL nl = g.nl, nv = g.nv;
    Half hf;
    if (!upper_half(g, hf)) return CVEC3(0);
    VEC3 h = hf.h;
    REAL nh = hf.nh, lh = hf.vh;
    REAL fl = disney_schlick(nl), fv = disney_schlick(nv);
    REAL fd90 = REAL(0.5) + REAL(2) * lh * lh * roughness;
    REAL fd = mix(REAL(1), fd90, fl) * mix(REAL(1), fd90, fv);
    REAL fss90 = lh * lh * roughness;
    REAL fss = mix(REAL(1), fss90, fl) * mix(REAL(1), fss90, fv);
    // 1 / (<N,L> + <N,V>) in the range precision, the sum held at DISNEY_NLV_MIN.
    CREAL s = CREAL(nl) + CREAL(nv);
    if (!(s >= CREAL(DISNEY_NLV_MIN))) {
        guards_fired |= FIRED_DISNEY_NLV_MIN;
        s = CREAL(DISNEY_NLV_MIN);
    }
    CREAL ss = CREAL(1.25) * (CREAL(fss) * (CREAL(1) / s - CREAL(0.5)) + CREAL(0.5));
    CREAL diffuse = CREAL(fd) * (CREAL(1) - CREAL(subsurface)) + ss * CREAL(subsurface);
    // GTR2 (anisotropic); q = 0 only where H is zero.
    CREAL hx = CREAL(dot(h, g.x)) / ax, hy = CREAL(dot(h, g.y)) / ay;
    CREAL q = hx * hx + hy * hy + CREAL(nh * nh);
    CREAL ds = q > CREAL(0) ? gtr2_norm / (q * q) : CREAL(0);
    CREAL fh = CREAL(disney_schlick(lh));
    CVEC3 fs = spec0 * (CREAL(1) - fh) + CVEC3(fh);
    CREAL gs = disney_smith_aniso(nl, dot(g.l, g.x), dot(g.l, g.y), ax, ay) * disney_smith_aniso(nv, dot(g.v, g.x), dot(g.v, g.y), ax, ay);
    // GTR1: t = 1 + (a^2 - 1) <N,H>^2 = |N x H|^2 + a^2 <N,H>^2.
    CREAL t = CREAL(hf.s2) + gtr1_a2 * CREAL(nh * nh);
    CREAL dr = t > CREAL(0) ? gtr1_norm / t : CREAL(0);
    CREAL fr = CREAL(0.04) * (CREAL(1) - fh) + fh;
    CREAL gr = CREAL(disney_smith(nl, REAL(0.0625)) * disney_smith(nv, REAL(0.0625)));
    CVEC3 ms = ms_scale != CVEC3(0) ? ms_scale * energy_table_loss(ms_base, CREAL(nl), CREAL(nv), uint(ms_row), ms_fy) : CVEC3(0);
    return diffuse * diffuse_color + fh * sheen_color + (gs * ds) * fs + ms + CVEC3(clearcoat * gr * fr * dr);
}
