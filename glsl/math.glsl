// exp and pow in the working precision. GLSL has no double exp/log: the f64 path brings its
// own, accurate to a few ulp (range reduction by ln 2, Taylor series, atanh series for log).
#if PRECISION_F64
double exp_r(double x) {
    if (x < -745.0) return 0.0;
    double k = round(x * 1.4426950408889634);
    // ln 2 split in two parts so that k * ln2 is exact to 2^-60.
    double r = (x - k * 6.93147180369123816490e-01) - k * 1.90821492927058770002e-10;
    double p = 1.0;
    for (int i = 14; i >= 1; --i) p = 1.0 + p * r / double(i);
    return ldexp(p, int(k));
}

double log_r(double x) {
    int e;
    double m = frexp(x, e);
    if (m < 0.70710678118654752440) { m *= 2.0; e -= 1; }
    double s = (m - 1.0) / (m + 1.0);
    double s2 = s * s;
    double t = 0.0;
    for (int k = 12; k >= 1; --k) t = s2 * (1.0 / double(2 * k + 1) + t);
    return double(e) * 6.93147180559945309417e-01 + 2.0 * s * (1.0 + t);
}

// x >= 0; pow(0, y > 0) = 0. y = 0 is the caller's case (x^0 = 1).
double pow_r(double x, double y) { return x > 0.0 ? exp_r(y * log_r(x)) : 0.0; }
#else
REAL exp_r(REAL x) { return exp(x); }
REAL pow_r(REAL x, REAL y) { return x > REAL(0) ? pow(x, y) : REAL(0); }
#endif
// exp of a range quantity (CREAL).
#if PRECISION_F64
double exp_c(double x) { return exp_r(x); }
#else
float exp_c(float x) { return exp(x); }
#endif
