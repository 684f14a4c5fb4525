// Double-precision elementary functions for the f64 path. GLSL has no double exp, log, pow,
// sin, cos, tan, asin, acos, atan or atan2; these are the project's own, accurate to a few ulp
// over the whole domain with IEEE special values (tests/math_f64.rs measures each against
// Rust's f64 functions). Constants: tools/f64_constants.py (exact integer arithmetic).
// Methods: exp by ln 2 reduction and a degree-13 Taylor polynomial; log by the atanh series of
// s = f/(2+f); pow as exp(y log x) with log in double-double; sin, cos, tan on [-pi/4, pi/4]
// after Cody-Waite reduction (three-part pi/2) below 2^20 pi/2 and Payne-Hanek reduction (the
// bits of 2/pi) above; atan by a table of atan(j/8) and a short series; asin, acos via atan2.
// Error-free transformations use Dekker's product, not fma (lavapipe lowers fma to mul + add).
// Every intermediate is `precise`: Mesa's optimiser otherwise refactors k*A + k*B into
// k*(A+B), which undoes the split constants (that cost exp 700 ulp).

// Included once: a shader with BRDF Explorer code includes it before that code
// (explorer::translate::confined_prefix), and again through math.glsl.
#ifndef MATH_F64_GLSL
#define MATH_F64_GLSL

// 2/pi in 32-bit words, most significant first (tools/f64_constants.py).
const uint TWO_OVER_PI[40] = uint[](
    0xa2f9836eu, 0x4e441529u, 0xfc2757d1u, 0xf534ddc0u, 0xdb629599u, 0x3c439041u, 0xfe5163abu, 0xdebbc561u,
    0xb7246e3au, 0x424dd2e0u, 0x06492eeau, 0x09d1921cu, 0xfe1deb1cu, 0xb129a73eu, 0xe88235f5u, 0x2ebb4484u,
    0xe99c7026u, 0xb45f7e41u, 0x3991d639u, 0x835339f4u, 0x9c845f8bu, 0xbdf9283bu, 0x1ff897ffu, 0xde05980fu,
    0xef2f118bu, 0x5a0a6d1fu, 0x6d367ecfu, 0x27cb09b7u, 0x4f463f66u, 0x9e5fea2du, 0x7527bac7u, 0xebe5f17bu,
    0x3d0739f7u, 0x8a5292eau, 0x6bfb5fb1u, 0x1f8d5d08u, 0x56033046u, 0xfc7b6babu, 0xf0cfbc20u, 0x9af4361du
);
// pi/2 = PIO2_1 + PIO2_2 + PIO2_3, the first two with 33 significant bits.
const double PIO2_1 = 1.5707963267341256lf;
const double PIO2_2 = 6.077100506303966e-11lf;
const double PIO2_3 = 2.0222662487959506e-21lf;
const double PIO2_HI = 1.5707963267948966lf;
const double PIO2_LO = 6.123233995736766e-17lf;
const double PI_HI = 3.141592653589793lf;
const double PI_LO = 1.2246467991473532e-16lf;
// atan(j/8), j = 0..8, as double-double.
const double ATAN_HI[9] = double[](0.0lf, 0.12435499454676144lf, 0.24497866312686414lf, 0.35877067027057225lf, 0.4636476090008061lf, 0.5585993153435624lf, 0.6435011087932844lf, 0.7188299996216245lf, 0.7853981633974483lf);
const double ATAN_LO[9] = double[](0.0lf, -3.1253241424539383e-18lf, 1.0698755618734451e-17lf, -2.4623815582638635e-17lf, 2.2698777452961687e-17lf, -5.4556305485916264e-18lf, 1.5834785051444286e-17lf, -2.1478388444456983e-17lf, 3.061616997868383e-17lf);
const double LN2_HI = 0.6931471806019545lf;
const double LN2_LO = -4.2009150726810846e-11lf;
const double LOG2E = 1.4426950408889634lf;

double inf_d() { return packDouble2x32(uvec2(0u, 0x7ff00000u)); }
double nan_d() { return packDouble2x32(uvec2(0u, 0x7ff80000u)); }
bool signbit_d(double x) { return (unpackDouble2x32(x).y >> 31) != 0u; }
// 2^k for -1022 <= k <= 1023.
double pow2_d(int k) { return packDouble2x32(uvec2(0u, uint(k + 1023) << 20)); }

double ef_sum(double a, double b, out double e) {
    precise double s = a + b;
    precise double bb = s - a;
    precise double err = (a - (s - bb)) + (b - bb);
    e = err;
    return s;
}

double ef_prod(double a, double b, out double e) {
    precise double ca = 134217729.0lf * a;
    precise double ah = ca - (ca - a);
    precise double al = a - ah;
    precise double cb = 134217729.0lf * b;
    precise double bh = cb - (cb - b);
    precise double bl = b - bh;
    precise double p = a * b;
    precise double err = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
    e = err;
    return p;
}

// Double-double arithmetic: x = high part, y = low part.
dvec2 dd_norm(double s, double e) {
    precise double t;
    precise double h = ef_sum(s, e, t);
    return dvec2(h, t);
}
dvec2 dd_add(dvec2 a, dvec2 b) {
    precise double e;
    precise double s = ef_sum(a.x, b.x, e);
    return dd_norm(s, e + (a.y + b.y));
}
dvec2 dd_mul(dvec2 a, dvec2 b) {
    precise double e;
    precise double p = ef_prod(a.x, b.x, e);
    return dd_norm(p, e + (a.x * b.y + a.y * b.x));
}

// p * 2^k with one rounding, also where the result is subnormal; p in [0.5, 2].
double scale_d(double p, int k) {
    if (k > 1023) return (p * 2.0lf) * pow2_d(k - 1);
    if (k >= -1022) return p * pow2_d(k);
    // A subnormal result: p * 2^(k + 1022) is exact (normal), the multiplication by 2^-1022
    // rounds once. (Multiplying by the subnormal 2^-1074 instead came out wrong on lavapipe.)
    if (k < -1076) return 0.0lf;
    return (p * pow2_d(k + 1022)) * pow2_d(-1022);
}

// (e^r - 1 - r) / r^2, Taylor to r^13 (|r| <= 0.35: the rest is below 5e-18); exp_d and
// expm1_core share it.
double exp_taylor_q(double r) {
    precise double q = 1.0lf / 6227020800.0lf;
    q = q * r + 1.0lf / 479001600.0lf;
    q = q * r + 1.0lf / 39916800.0lf;
    q = q * r + 1.0lf / 3628800.0lf;
    q = q * r + 1.0lf / 362880.0lf;
    q = q * r + 1.0lf / 40320.0lf;
    q = q * r + 1.0lf / 5040.0lf;
    q = q * r + 1.0lf / 720.0lf;
    q = q * r + 1.0lf / 120.0lf;
    q = q * r + 1.0lf / 24.0lf;
    q = q * r + 1.0lf / 6.0lf;
    q = q * r + 0.5lf;
    return q;
}

// exp(z.x + z.y) for |z.x| up to about 746.
double exp_core(dvec2 z) {
    precise double k = round(z.x * LOG2E);
    if (k > 1024.0lf) return inf_d();
    if (k < -1076.0lf) return 0.0lf;
    // k * LN2_HI is exact, and so is the subtraction (Sterbenz).
    precise double r = (z.x - k * LN2_HI) - k * LN2_LO + z.y;
    // e^r - 1 = r + r^2 q.
    precise double q = exp_taylor_q(r);
    precise double em1 = r + r * r * q;
    return scale_d(1.0lf + em1, int(k));
}

double exp_d(double x) {
    if (isnan(x)) return x;
    if (x > 709.782712893384lf) return inf_d();
    if (x < -745.1332191019412lf) return 0.0lf;
    return exp_core(dvec2(x, 0.0lf));
}

// log(x) as double-double, x positive and finite.
dvec2 log_core(double x) {
    int k = 0;
    uvec2 b = unpackDouble2x32(x);
    if (b.y < 0x00100000u) { // subnormal
        x *= 18014398509481984.0lf; // 2^54
        k = -54;
        b = unpackDouble2x32(x);
    }
    k += int(b.y >> 20) - 1023;
    b.y = (b.y & 0x000fffffu) | 0x3ff00000u;
    precise double m = packDouble2x32(b); // in [1, 2)
    if (m > 1.4142135623730951lf) {
        m *= 0.5lf;
        k += 1;
    }
    precise double f = m - 1.0lf; // exact (Sterbenz)
    // s = f / (2 + f) in double-double.
    precise double dl;
    precise double dh = ef_sum(2.0lf, f, dl);
    precise double sh = f / dh;
    precise double pe;
    precise double p = ef_prod(sh, dh, pe);
    precise double sl = (((f - p) - pe) - sh * dl) / dh;
    // 2 atanh(s) = 2s + s R, R = 2s^2/3 + 2s^4/5 + ...; log(1 + f) = f - s (f - R). pow
    // multiplies the log by up to ~700/|log x|, so R is kept in double-double too: z = s^2
    // and the leading 2/3, the tail in double.
    precise dvec2 sd = dvec2(sh, sl);
    precise dvec2 zd = dd_mul(sd, sd);
    precise double z = zd.x;
    precise double T = 2.0lf / 25.0lf;
    T = T * z + 2.0lf / 23.0lf;
    T = T * z + 2.0lf / 21.0lf;
    T = T * z + 2.0lf / 19.0lf;
    T = T * z + 2.0lf / 17.0lf;
    T = T * z + 2.0lf / 15.0lf;
    T = T * z + 2.0lf / 13.0lf;
    T = T * z + 2.0lf / 11.0lf;
    T = T * z + 2.0lf / 9.0lf;
    T = T * z + 2.0lf / 7.0lf;
    T = T * z + 2.0lf / 5.0lf;
    precise dvec2 c = dd_add(dvec2(0.6666666666666666lf, 3.700743415417188e-17lf), dvec2(T * z, 0.0lf));
    precise dvec2 R = dd_mul(zd, c);
    precise dvec2 fr = dd_add(dvec2(f, 0.0lf), -R);
    precise dvec2 st = dd_mul(sd, fr);
    precise dvec2 l1 = dd_add(dvec2(f, 0.0lf), -st);
    precise double dk = double(k);
    return dd_add(dvec2(dk * LN2_HI, dk * LN2_LO), l1);
}

double log_d(double x) {
    if (isnan(x)) return x;
    if (x < 0.0lf) return nan_d();
    if (x == 0.0lf) return -inf_d();
    if (isinf(x)) return x;
    precise dvec2 l = log_core(x);
    return l.x + l.y;
}

double pow_d(double x, double y) {
    if (y == 0.0lf || x == 1.0lf) return 1.0lf;
    if (isnan(x) || isnan(y)) return nan_d();
    bool yint = y == floor(y);
    bool yodd = yint && abs(y) < 9007199254740992.0lf && mod(y, 2.0lf) != 0.0lf;
    precise double ax = abs(x);
    if (isinf(y)) {
        if (ax == 1.0lf) return 1.0lf;
        return ((ax < 1.0lf) == (y < 0.0lf)) ? inf_d() : 0.0lf;
    }
    bool neg = signbit_d(x) && yodd;
    if (x == 0.0lf) return y < 0.0lf ? (neg ? -inf_d() : inf_d()) : (neg ? -0.0lf : 0.0lf);
    if (isinf(x)) {
        precise double r = y < 0.0lf ? 0.0lf : inf_d();
        return neg ? -r : r;
    }
    if (x < 0.0lf && !yint) return nan_d();
    precise dvec2 l = log_core(ax);
    // y log|x|, bounded before the exact product (whose splitting would overflow).
    precise double z = y * l.x;
    precise double r;
    if (z > 710.0lf) {
        r = inf_d();
    } else if (z < -746.0lf) {
        r = 0.0lf;
    } else {
        precise double ze;
        precise double zh = ef_prod(y, l.x, ze);
        r = exp_core(dvec2(zh, ze + y * l.y));
    }
    return neg ? -r : r;
}

// sin and cos of r = x + y on [-pi/4, pi/4] (|y| tiny against x).
double ksin_d(double x, double y) {
    precise double z = x * x;
    precise double p = -1.0lf / 1307674368000.0lf;
    p = p * z + 1.0lf / 6227020800.0lf;
    p = p * z - 1.0lf / 39916800.0lf;
    p = p * z + 1.0lf / 362880.0lf;
    p = p * z - 1.0lf / 5040.0lf;
    p = p * z + 1.0lf / 120.0lf;
    p = p * z - 1.0lf / 6.0lf;
    p *= z;
    // sin(x + y) = sin x + y cos x, cos x ~ 1 - z/2.
    return x + (x * p + (y - 0.5lf * z * y));
}

double kcos_d(double x, double y) {
    precise double z = x * x;
    precise double c = 1.0lf / 20922789888000.0lf;
    c = c * z - 1.0lf / 87178291200.0lf;
    c = c * z + 1.0lf / 479001600.0lf;
    c = c * z - 1.0lf / 3628800.0lf;
    c = c * z + 1.0lf / 40320.0lf;
    c = c * z - 1.0lf / 720.0lf;
    c = c * z + 1.0lf / 24.0lf;
    precise double hz = 0.5lf * z;
    precise double w = 1.0lf - hz;
    // 1 - hz rounded, its rounding error recovered; cos(x + y) = cos x - x y.
    return w + (((1.0lf - w) - hz) + (z * z * c - x * y));
}

// x = n pi/2 + r, |r| <= pi/4 (slightly more near the reduction's edges), r as double-double.
dvec2 rem_pio2(double x, out int n) {
    precise double ax = abs(x);
    if (ax <= 0.7853981633974483lf) {
        n = 0;
        return dvec2(x, 0.0lf);
    }
    if (ax < 1647099.3291652855lf) { // 2^20 pi/2: k * PIO2_1 and k * PIO2_2 are exact
        precise double k = round(x * 0.6366197723675814lf);
        precise double r = x - k * PIO2_1; // exact (Sterbenz)
        precise double e1;
        precise double h = ef_sum(r, -(k * PIO2_2), e1);
        precise double pe;
        precise double p3 = ef_prod(k, PIO2_3, pe);
        n = int(k);
        return dd_add(dvec2(h, e1), dvec2(-p3, -pe));
    }
    // Payne-Hanek: |x| = M 2^t with M a 53-bit integer; |x| 2/pi mod 4 from seven 32-bit words
    // of 2/pi starting at the first that contributes below 4.
    uvec2 b = unpackDouble2x32(ax);
    int t = int(b.y >> 20) - 1075;
    uint ml[2] = uint[](b.x, (b.y & 0x000fffffu) | 0x00100000u);
    int i0 = t >= 2 ? (t - 2) / 32 : 0;
    uint wl[7];
    for (int k = 0; k < 7; ++k) wl[k] = TWO_OVER_PI[i0 + 6 - k];
    uint P[9] = uint[](0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u);
    for (int i = 0; i < 2; ++i) {
        uint carry = 0u;
        for (int k = 0; k < 7; ++k) {
            uint hi, lo, c1, c2;
            umulExtended(ml[i], wl[k], hi, lo);
            uint s = uaddCarry(P[i + k], lo, c1);
            s = uaddCarry(s, carry, c2);
            P[i + k] = s;
            carry = hi + c1 + c2;
        }
        P[i + 7] = carry;
    }
    // The binary point of |x| 2/pi sits at bit q of P.
    int q = 32 * (i0 + 7) - t;
    int jt = q / 32, part = q - 32 * jt;
    uint ip = part == 0 ? P[jt] : ((P[jt] >> uint(part)) | (jt + 1 < 9 ? P[jt + 1] << uint(32 - part) : 0u));
    n = int(ip & 3u);
    precise dvec2 f = dvec2(0.0lf);
    uint top = part == 0 ? 0u : (P[jt] & ((1u << uint(part)) - 1u));
    f = dd_add(f, dvec2(double(top) * pow2_d(32 * jt - q), 0.0lf));
    for (int j = jt - 1; j >= max(jt - 5, 0); --j) {
        f = dd_add(f, dvec2(double(P[j]) * pow2_d(32 * j - q), 0.0lf));
    }
    if (f.x >= 0.5lf) {
        f = dd_add(f, dvec2(-1.0lf, 0.0lf));
        n += 1;
    }
    precise dvec2 r = dd_mul(f, dvec2(PIO2_HI, PIO2_LO));
    if (x < 0.0lf) {
        r = -r;
        n = -n;
    }
    return r;
}

double sin_d(double x) {
    if (isnan(x) || isinf(x)) return nan_d();
    if (x == 0.0lf) return x; // -0 (ksin_d's sum gives +0)
    int n;
    precise dvec2 r = rem_pio2(x, n);
    n &= 3;
    if (n == 0) return ksin_d(r.x, r.y);
    if (n == 1) return kcos_d(r.x, r.y);
    if (n == 2) return -ksin_d(r.x, r.y);
    return -kcos_d(r.x, r.y);
}

double cos_d(double x) {
    if (isnan(x) || isinf(x)) return nan_d();
    int n;
    precise dvec2 r = rem_pio2(x, n);
    n &= 3;
    if (n == 0) return kcos_d(r.x, r.y);
    if (n == 1) return -ksin_d(r.x, r.y);
    if (n == 2) return -kcos_d(r.x, r.y);
    return ksin_d(r.x, r.y);
}

double tan_d(double x) {
    if (isnan(x) || isinf(x)) return nan_d();
    if (x == 0.0lf) return x; // -0
    int n;
    precise dvec2 r = rem_pio2(x, n);
    precise double s = ksin_d(r.x, r.y), c = kcos_d(r.x, r.y);
    return (n & 1) == 0 ? s / c : -c / s;
}

// atan(a) for 0 <= a <= 1 as double-double: atan(j/8) + atan(u), u = (a - j/8)/(1 + a j/8).
dvec2 atan_core(double a) {
    int j = int(round(a * 8.0lf));
    precise double c = double(j) * 0.125lf;
    precise double u = (a - c) / (1.0lf + a * c);
    precise double z = u * u;
    precise double p = -1.0lf / 15.0lf;
    p = p * z + 1.0lf / 13.0lf;
    p = p * z - 1.0lf / 11.0lf;
    p = p * z + 1.0lf / 9.0lf;
    p = p * z - 1.0lf / 7.0lf;
    p = p * z + 1.0lf / 5.0lf;
    p = p * z - 1.0lf / 3.0lf;
    p *= u * z;
    precise double e;
    precise double s = ef_sum(ATAN_HI[j], u, e);
    return dd_norm(s, e + (p + ATAN_LO[j]));
}

// atan(b / a) for 0 <= b, 0 < a (or both finite), in [0, pi/2], as double-double.
dvec2 atan_ratio(double b, double a) {
    if (b <= a) return atan_core(b / a);
    return dd_add(dvec2(PIO2_HI, PIO2_LO), -atan_core(a / b));
}

double atan_d(double x) {
    if (isnan(x)) return x;
    precise double ax = abs(x);
    precise dvec2 r = isinf(x) ? dvec2(PIO2_HI, PIO2_LO) : atan_ratio(ax, 1.0lf);
    precise double v = r.x + r.y;
    return signbit_d(x) ? -v : v;
}

double atan2_d(double y, double x) {
    if (isnan(x) || isnan(y)) return nan_d();
    bool sy = signbit_d(y), sx = signbit_d(x);
    precise double ay = abs(y), ax = abs(x);
    precise dvec2 r;
    if (ay == 0.0lf) {
        r = sx ? dvec2(PI_HI, PI_LO) : dvec2(0.0lf);
    } else if (isinf(ay) && isinf(ax)) {
        r = sx ? dvec2(2.356194490192345lf, 9.184850993605148e-17lf) : dvec2(0.7853981633974483lf, 3.061616997868383e-17lf);
    } else if (ax == 0.0lf || isinf(ay)) {
        r = dvec2(PIO2_HI, PIO2_LO);
    } else if (isinf(ax)) {
        r = sx ? dvec2(PI_HI, PI_LO) : dvec2(0.0lf);
    } else {
        r = atan_ratio(ay, ax);
        if (sx) r = dd_add(dvec2(PI_HI, PI_LO), -r);
    }
    precise double v = r.x + r.y;
    return sy ? -v : v;
}

double asin_d(double x) {
    if (isnan(x) || abs(x) > 1.0lf) return nan_d();
    return atan2_d(x, sqrt((1.0lf - x) * (1.0lf + x)));
}

double acos_d(double x) {
    if (isnan(x) || abs(x) > 1.0lf) return nan_d();
    return atan2_d(sqrt((1.0lf - x) * (1.0lf + x)), x);
}

// Component-wise forms, as GLSL's built-ins have them.
#define MATH_D_VEC1(F) \
    dvec2 F(dvec2 a) { return dvec2(F(a.x), F(a.y)); } \
    dvec3 F(dvec3 a) { return dvec3(F(a.x), F(a.y), F(a.z)); } \
    dvec4 F(dvec4 a) { return dvec4(F(a.x), F(a.y), F(a.z), F(a.w)); }
#define MATH_D_VEC2(F) \
    dvec2 F(dvec2 a, dvec2 b) { return dvec2(F(a.x, b.x), F(a.y, b.y)); } \
    dvec3 F(dvec3 a, dvec3 b) { return dvec3(F(a.x, b.x), F(a.y, b.y), F(a.z, b.z)); } \
    dvec4 F(dvec4 a, dvec4 b) { return dvec4(F(a.x, b.x), F(a.y, b.y), F(a.z, b.z), F(a.w, b.w)); }
MATH_D_VEC1(exp_d)
MATH_D_VEC1(log_d)
MATH_D_VEC1(sin_d)
MATH_D_VEC1(cos_d)
MATH_D_VEC1(tan_d)
MATH_D_VEC1(asin_d)
MATH_D_VEC1(acos_d)
MATH_D_VEC1(atan_d)
MATH_D_VEC2(pow_d)
MATH_D_VEC2(atan2_d)

// The rest of GLSL's float functions that have no double form, for BRDF Explorer files.
double exp2_d(double x) { return pow_d(2.0lf, x); }
// log(x) log2(e) with both factors in double-double: one rounding, and exact at powers of 2.
double log2_d(double x) {
    if (isnan(x) || x <= 0.0lf || isinf(x)) return log_d(x);
    precise dvec2 l = dd_mul(log_core(x), dvec2(LOG2E, 2.0355273740931033e-17lf));
    return l.x + l.y;
}
// e^x - 1 as double-double, without the cancellation of exp(x) - 1 near 0 (GLSL has no
// expm1), -40 <= x <= 709.78: x = k ln2 + r, e^x - 1 = (2^k - 1) + 2^k (e^r - 1), the first
// two terms summed exactly.
dvec2 expm1_core(double x) {
    precise double k = round(x * LOG2E);
    if (k > 52.0lf || k < -53.0lf) return dvec2(exp_core(dvec2(x, 0.0lf)) - 1.0lf, 0.0lf); // 2^k - 1 inexact
    precise double rh = x - k * LN2_HI; // exact, as in exp_core
    precise double rl0 = -(k * LN2_LO);
    precise double r = rh + rl0;
    precise double rl = (rh - r) + rl0;
    precise double q = exp_taylor_q(r);
    // e^(r + rl) - 1 = r + t, t = r^2 q + rl e^r (e^r ~ 1 + r).
    precise double t = r * r * q + rl * (1.0lf + r);
    if (k == 0.0lf) return dd_norm(r, t);
    precise double c = pow2_d(int(k));
    precise double e;
    precise double s = ef_sum(c - 1.0lf, c * r, e);
    return dd_norm(s, e + c * t);
}
double expm1_d(double x) {
    if (isnan(x) || x == 0.0lf) return x; // keeps -0
    if (x > 709.782712893384lf) return inf_d();
    if (x < -40.0lf) return -1.0lf; // e^x < 2^-57: below half an ulp of -1
    precise dvec2 t = expm1_core(x);
    return t.x + t.y;
}
// a / b rounded once, a and b double-double.
double dd_div(dvec2 a, dvec2 b) {
    precise double q = a.x / b.x;
    precise double pe;
    precise double p = ef_prod(q, b.x, pe);
    precise double r = (((a.x - p) - pe) + a.y) - q * b.y;
    return q + r / b.x;
}
// sinh and tanh from expm1 (fdlibm's forms, the divisions in double-double): no cancellation
// as x -> 0. Above 22, e^-|x| is below 2^-63 of e^|x|, and e^|x| / 2 = exp(|x| - ln 2)
// (exact in double-double) stays finite up to sinh's own overflow at 710.4758.
double sinh_d(double x) {
    if (isnan(x) || isinf(x) || x == 0.0lf) return x;
    precise double ax = abs(x);
    precise double r;
    if (ax < 3.725290298461914e-09lf) { // 2^-28: x^3/6 is below 2^-57 of x
        r = ax;
    } else if (ax < 1.0lf) { // t - t^2 / (2 (t + 1))
        precise dvec2 t = expm1_core(ax);
        precise double pe;
        precise double p = ef_prod(t.x, t.x, pe);
        precise double de;
        precise double d = ef_sum(t.x, 1.0lf, de);
        r = t.x + (t.y - 0.5lf * dd_div(dvec2(p, pe), dvec2(d, de)));
    } else if (ax < 22.0lf) { // (t + t / (t + 1)) / 2
        precise dvec2 t = expm1_core(ax);
        r = 0.5lf * t.x + (0.5lf * t.y + 0.5lf * t.x / (t.x + 1.0lf));
    } else {
        r = exp_core(dvec2(ax - LN2_HI, -LN2_LO));
    }
    return signbit_d(x) ? -r : r;
}
double cosh_d(double x) {
    if (isnan(x)) return x;
    precise double ax = abs(x);
    if (ax >= 22.0lf) return exp_core(dvec2(ax - LN2_HI, -LN2_LO));
    if (ax < 0.34657359027997264lf) { // ln2/2: 1 + t^2 / (2 (1 + t)), t = e^|x| - 1
        precise double t = expm1_d(ax);
        return 1.0lf + (t * t) / (2.0lf * (1.0lf + t));
    }
    precise double e = exp_d(ax);
    return 0.5lf * e + 0.5lf / e;
}
double tanh_d(double x) {
    if (isnan(x) || x == 0.0lf) return x;
    precise double ax = abs(x);
    precise double r;
    if (ax >= 22.0lf) {
        r = 1.0lf;
    } else if (ax < 2.7755575615628914e-17lf) { // 2^-55
        r = ax;
    } else if (ax < 1.0lf) { // -t / (t + 2), t = e^(-2|x|) - 1
        precise dvec2 t = expm1_core(-2.0lf * ax);
        precise double de;
        precise double d = ef_sum(2.0lf, t.x, de);
        r = dd_div(-t, dvec2(d, de + t.y));
    } else { // 1 - 2 / (t + 2), t = e^(2|x|) - 1
        precise dvec2 t = expm1_core(2.0lf * ax);
        r = 1.0lf - 2.0lf / (t.x + 2.0lf);
    }
    return signbit_d(x) ? -r : r;
}
double radians_d(double x) { return x * (PI_HI / 180.0lf); }
double degrees_d(double x) { return x * (180.0lf / PI_HI); }
MATH_D_VEC1(exp2_d)
MATH_D_VEC1(log2_d)
MATH_D_VEC1(expm1_d)
MATH_D_VEC1(sinh_d)
MATH_D_VEC1(cosh_d)
MATH_D_VEC1(tanh_d)
MATH_D_VEC1(radians_d)
MATH_D_VEC1(degrees_d)

#endif // MATH_F64_GLSL
