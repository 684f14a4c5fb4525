// Accurate f32 elementary functions for the f32 path of BRDF Explorer files. lavapipe's
// built-ins are far from correctly rounded in places (asin 3.8e3 ulp, acos 4.2e3, atan 347,
// log and log2 near 1 millions of ulp, sin/cos/tan of large arguments without their sign,
// sinh/cosh/asinh/acosh overflowing early, tanh and atanh at tiny arguments); these are within
// 1 ulp over the GLSL domains (tests/math_f32.rs measures each against Rust's f64 functions
// rounded to f32). Each is glsl/math_f64.glsl's function of the exact double of the argument,
// rounded once to float: the f64 result is within 2 ulp of f64, so the float is within 1 ulp
// (correctly rounded but where the exact value lies within 2^-28 ulp of a midpoint); pow
// takes a cheaper road, as accurate for a float.
// With MATH_F32_DRIVER defined, every NAME_f is the driver's built-in (--f32-math driver).
// Included once, before a .brdf file's code (explorer::translate::confined_prefix); at f32 the
// translation calls these names for the built-ins (explorer::glsl_ast::retype).
#ifndef MATH_F32_GLSL
#define MATH_F32_GLSL

#if defined(MATH_F32_DRIVER)
#define MATH_F_1(NAME, BUILTIN) float NAME(float x) { return BUILTIN(x); }
#define MATH_F_2(NAME, BUILTIN) float NAME(float y, float x) { return BUILTIN(y, x); }
#else
#include "math_f64.glsl"
#define MATH_F_1(NAME, BUILTIN) float NAME(float x) { return float(BUILTIN##_d(double(x))); }
#define MATH_F_2(NAME, BUILTIN) float NAME(float y, float x) { return float(BUILTIN##_d(double(y), double(x))); }
#endif

MATH_F_1(exp_f, exp)
MATH_F_1(exp2_f, exp2)
MATH_F_1(log_f, log)
MATH_F_1(log2_f, log2)
MATH_F_1(sin_f, sin)
MATH_F_1(cos_f, cos)
MATH_F_1(tan_f, tan)
MATH_F_1(asin_f, asin)
MATH_F_1(acos_f, acos)
MATH_F_1(atan_f, atan)
MATH_F_1(sinh_f, sinh)
MATH_F_1(cosh_f, cosh)
MATH_F_1(tanh_f, tanh)

#if defined(MATH_F32_DRIVER)
float atan2_f(float y, float x) { return atan(y, x); }
float asinh_f(float x) { return asinh(x); }
float acosh_f(float x) { return acosh(x); }
float atanh_f(float x) { return atanh(x); }
float pow_f(float x, float y) { return pow(x, y); }
#else
float atan2_f(float y, float x) { return float(atan2_d(double(y), double(x))); }

// exp(y log x) in plain double: a float result has |y log x| < 104, whose absolute error
// (about 104 x 2^-53) is 2e-14 of the result, far below half a float ulp (6e-8); pow_d's
// double-double log (the f64 result's accuracy) cost the pass 10x here. A negative base with
// an integer exponent is pow_d's (and the files' pow(g - c, 2)): the sign by parity; with
// any other exponent NaN.
float pow_f(float x, float y) {
    if (y == 0.0) return 1.0;
    float r = float(exp_d(double(y) * log_d(abs(double(x)))));
    if (x >= 0.0) return r;
    if (floor(y) != y) return uintBitsToFloat(0x7fc00000u);
    // |y| >= 2^24 is even.
    return abs(y) < 16777216.0 && mod(y, 2.0) == 1.0 ? -r : r;
}

// Below 2^-12 the cubic term is under 2^-25 of x: x is the rounded value (and keeps -0).
float asinh_f(float x) {
    double a = abs(double(x));
    if (a < 0.000244140625lf) return x;
    // a*a is exact in double; above 2^64 the 1 no longer counts and log(2a) is the value.
    double r = a > 18446744073709551616.0lf ? log_d(a) + 0.6931471805599453lf : log_d(a + sqrt(a * a + 1.0lf));
    return float(x < 0.0 ? -r : r);
}

// x*x - 1 is exact in double near 1 (x = 1 + e: 2e + e^2), where the cancellation would be.
float acosh_f(float x) {
    double a = double(x);
    if (a > 18446744073709551616.0lf) return float(log_d(a) + 0.6931471805599453lf);
    return float(log_d(a + sqrt(a * a - 1.0lf)));
}

// 1 + x and 1 - x are exact in double for |x| >= 2^-12; below, atanh(x) rounds to x.
float atanh_f(float x) {
    double a = double(x);
    if (abs(a) < 0.000244140625lf) return x;
    return float(0.5lf * log_d((1.0lf + a) / (1.0lf - a)));
}
#endif

#define MATH_F_VEC1(F) \
    vec2 F(vec2 a) { return vec2(F(a.x), F(a.y)); } \
    vec3 F(vec3 a) { return vec3(F(a.x), F(a.y), F(a.z)); } \
    vec4 F(vec4 a) { return vec4(F(a.x), F(a.y), F(a.z), F(a.w)); }
#define MATH_F_VEC2(F) \
    vec2 F(vec2 a, vec2 b) { return vec2(F(a.x, b.x), F(a.y, b.y)); } \
    vec3 F(vec3 a, vec3 b) { return vec3(F(a.x, b.x), F(a.y, b.y), F(a.z, b.z)); } \
    vec4 F(vec4 a, vec4 b) { return vec4(F(a.x, b.x), F(a.y, b.y), F(a.z, b.z), F(a.w, b.w)); }
MATH_F_VEC1(exp_f)
MATH_F_VEC1(exp2_f)
MATH_F_VEC1(log_f)
MATH_F_VEC1(log2_f)
MATH_F_VEC2(pow_f)
MATH_F_VEC1(sin_f)
MATH_F_VEC1(cos_f)
MATH_F_VEC1(tan_f)
MATH_F_VEC1(asin_f)
MATH_F_VEC1(acos_f)
MATH_F_VEC1(atan_f)
MATH_F_VEC2(atan2_f)
MATH_F_VEC1(sinh_f)
MATH_F_VEC1(cosh_f)
MATH_F_VEC1(tanh_f)
MATH_F_VEC1(asinh_f)
MATH_F_VEC1(acosh_f)
MATH_F_VEC1(atanh_f)

#endif
