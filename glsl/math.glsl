// exp and pow in the working precision. GLSL has no double exp/log: the f64 path uses the
// project's own (math_f64.glsl, within 2 ulp of correctly rounded).
#if PRECISION_F64
#include "math_f64.glsl"
double exp_r(double x) { return exp_d(x); }
// x >= 0; pow(0, y > 0) = 0. y = 0 is the caller's case (x^0 = 1).
double pow_r(double x, double y) { return x > 0.0 ? pow_d(x, y) : 0.0; }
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
