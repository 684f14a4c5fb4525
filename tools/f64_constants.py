#!/usr/bin/env python3
"""Prints the constants of glsl/math_f64.glsl, computed here with exact integer arithmetic:
the bits of 2/pi as 32-bit words (Payne-Hanek reduction), pi/2 in parts, and atan(j/8) as
double-double. Run: python3 tools/f64_constants.py"""
from fractions import Fraction

BITS = 1600

def atan_inv_fixed(n, bits):
    """atan(1/n) * 2^bits, truncated, by the Taylor series in integers."""
    one = 1 << (bits + 20)
    x = one // n
    n2 = n * n
    total, k, term = 0, 0, x
    while term:
        total += term // (2 * k + 1) if k % 2 == 0 else -(term // (2 * k + 1))
        term //= n2
        k += 1
    return total >> 20

def pi_fixed(bits):
    # Machin: pi = 16 atan(1/5) - 4 atan(1/239)
    return 16 * atan_inv_fixed(5, bits + 8) - 4 * atan_inv_fixed(239, bits + 8) >> 8

PI = Fraction(pi_fixed(BITS), 1 << BITS)

def words_2_over_pi(n):
    f = Fraction(2) / PI
    out = []
    for _ in range(n):
        f *= 1 << 32
        w = int(f)
        out.append(w)
        f -= w
    return out

def to_double_parts(x, parts, bits_per_part):
    """x as a sum of doubles; all but the last with `bits_per_part` significant bits."""
    out = []
    for i in range(parts):
        if i == parts - 1:
            out.append(float(x))
            break
        # round x to bits_per_part significant bits
        e = x.numerator.bit_length() - x.denominator.bit_length()
        scale = Fraction(2) ** (bits_per_part - 1 - e)
        v = Fraction(round(x * scale)) / scale
        out.append(float(v))
        x -= Fraction(float(v))
    return out

def dd(x):
    hi = float(x)
    lo = float(x - Fraction(hi))
    return hi, lo

def atan_frac(x, terms=200):
    # atan of a rational in [0, 1] via atan(x) = 2 atan(x / (1 + sqrt(1+x^2))) is messy in
    # rationals; use the Euler series atan(x) = sum 2^(2k) (k!)^2 / (2k+1)! x^(2k+1)/(1+x^2)^(k+1)
    s = Fraction(0)
    y = x * x / (1 + x * x)
    term = x / (1 + x * x)
    for k in range(terms):
        s += term
        term = term * y * Fraction(2 * k + 2, 2 * k + 3)
    return s

if __name__ == "__main__":
    w = words_2_over_pi(40)
    print("// 2/pi in 32-bit words, most significant first (tools/f64_constants.py).")
    print("const uint TWO_OVER_PI[40] = uint[](")
    print(",\n".join("    " + ", ".join(f"0x{v:08x}u" for v in w[i:i + 8]) for i in range(0, 40, 8)))
    print(");")
    p = to_double_parts(PI / 2, 3, 33)
    print("// pi/2 = PIO2_1 + PIO2_2 + PIO2_3, the first two with 33 significant bits.")
    for i, v in enumerate(p):
        print(f"const double PIO2_{i + 1} = {v!r}lf;")
    hi, lo = dd(PI / 2)
    print(f"const double PIO2_HI = {hi!r}lf;\nconst double PIO2_LO = {lo!r}lf;")
    hi, lo = dd(PI)
    print(f"const double PI_HI = {hi!r}lf;\nconst double PI_LO = {lo!r}lf;")
    print("// atan(j/8), j = 0..8, as double-double.")
    at = [dd(atan_frac(Fraction(j, 8))) for j in range(9)]
    print("const double ATAN_HI[9] = double[](" + ", ".join(f"{a[0]!r}lf" for a in at) + ");")
    print("const double ATAN_LO[9] = double[](" + ", ".join(f"{a[1]!r}lf" for a in at) + ");")
    # ln 2 = 2 atanh(1/3); LN2_HI with 32 significant bits (k * LN2_HI exact for |k| < 2^21).
    third, ln2, k = Fraction(1, 3), Fraction(0), 0
    while k < 120:
        ln2 += 2 * third ** (2 * k + 1) / (2 * k + 1)
        k += 1
    h, l = to_double_parts(ln2, 2, 32)
    print(f"const double LN2_HI = {h!r}lf;\nconst double LN2_LO = {l!r}lf;")
    hi, lo = dd(1 / ln2)
    print(f"const double LOG2E = {hi!r}lf;")
