// A compensation table's E~ (models/energy/table.rs, Table::e_at): RES_R x RES_MU f32 at
// `base` in the params buffer, mu fastest (ENERGY_TABLE_RES_MU, defined by the generator from
// table::RES_MU), nodes 2^-10 (1 - i/(res - 1)) along both axes, bilinear in (ln mu, ln r),
// clamped; the r row k and its weight fy are folded on the host (r is a parameter).
#ifndef ENERGY_TABLE_GLSL
#define ENERGY_TABLE_GLSL
CREAL energy_table_e(uint base, CREAL mu, uint k, CREAL fy) {
#if PRECISION_F64
    CREAL u = CREAL(1) + log2_d(max(mu, CREAL(1.0 / 1024.0))) / CREAL(10);
#else
    CREAL u = CREAL(1) + log2(max(mu, CREAL(1.0 / 1024.0))) / CREAL(10);
#endif
    CREAL x = clamp(u * CREAL(ENERGY_TABLE_RES_MU - 1u), CREAL(0), CREAL(ENERGY_TABLE_RES_MU - 1u));
    uint i = min(uint(x), ENERGY_TABLE_RES_MU - 2u);
    CREAL fx = x - CREAL(i);
    uint r0 = base + k * ENERGY_TABLE_RES_MU + i, r1 = r0 + ENERGY_TABLE_RES_MU;
    CREAL a = CREAL(prm[r0]), b = CREAL(prm[r0 + 1u]), c = CREAL(prm[r1]), d = CREAL(prm[r1 + 1u]);
    CREAL lo = a + (b - a) * fx;
    CREAL hi = c + (d - c) * fx;
    return lo + (hi - lo) * fy;
}

// The compensation lobe without its scale: (1 - E~(<N,L>)) (1 - E~(<N,V>)), the product taken
// the same way in both orders (reciprocal to the last bit, as Table's twin).
CREAL energy_table_loss(uint base, CREAL nl, CREAL nv, uint k, CREAL fy) {
    return (CREAL(1) - energy_table_e(base, nl, k, fy)) * (CREAL(1) - energy_table_e(base, nv, k, fy));
}
#endif
