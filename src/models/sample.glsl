// The shared lobes of the importance samplers, twins of sample.rs (the same operations in the
// same order, so that f64 on the device matches the f64 samplers to rounding): local frame
// N = +z, wo = V, wi = L. f32 and f64 only (the host refuses f16). GLSL has no double
// sin/cos/log/pow: the f64 path uses the project's own (math_f64.glsl).
#if PRECISION_F64
#define SVEC2 dvec2
#define S_PI 3.141592653589793lf
#define S_TAU 6.283185307179586lf
#define S_INV_PI 0.3183098861837907lf
// The largest value below 1 (choose's clamp, 1 - EPSILON/2).
#define S_BELOW_ONE 0.9999999999999999lf
#define S_MAX 1.7976931348623157e308lf
REAL s_sin(REAL x) { return sin_d(x); }
REAL s_cos(REAL x) { return cos_d(x); }
REAL s_log(REAL x) { return log_d(x); }
REAL s_exp(REAL x) { return exp_d(x); }
REAL s_pow(REAL x, REAL y) { return pow_d(x, y); }
#else
#define SVEC2 vec2
#define S_PI 3.1415927
#define S_TAU 6.2831855
#define S_INV_PI 0.31830987
#define S_BELOW_ONE 0.99999994
#define S_MAX 3.4028235e38
REAL s_sin(REAL x) { return sin(x); }
REAL s_cos(REAL x) { return cos(x); }
REAL s_log(REAL x) { return log(x); }
REAL s_exp(REAL x) { return exp(x); }
REAL s_pow(REAL x, REAL y) { return pow(x, y); }
#endif

// False for NaN and the infinities.
bool s_finite(REAL x) { return abs(x) <= S_MAX; }

// ln(1 + x) accurate for small x (Goldberg's form: the rounding of 1 + x cancels).
REAL s_log1p(REAL x) {
    REAL w = REAL(1) + x;
    return w == REAL(1) ? x : s_log(w) * (x / (w - REAL(1)));
}

// glam's normalize: v times 1/|v| (not inversesqrt).
VEC3 s_normalize(VEC3 v) {
    return v * (REAL(1) / sqrt(dot(v, v)));
}

REAL cosine_pdf(VEC3 wo, VEC3 wi) {
    return max(wi.z, REAL(0)) * S_INV_PI;
}

// Malley's method: a uniform disk point lifted to the hemisphere.
bool cosine_sample(VEC3 wo, SVEC2 u, out VEC3 wi, out REAL pdf) {
    REAL r = sqrt(u.x);
    REAL a = S_TAU * u.y;
    REAL s = s_sin(a), c = s_cos(a);
    wi = VEC3(r * c, r * s, sqrt(max(REAL(1) - u.x, REAL(0))));
    pdf = cosine_pdf(wo, wi);
    return pdf > REAL(0);
}

// wo mirrored about the unit half vector h.
VEC3 s_reflect(VEC3 wo, VEC3 h) {
    return REAL(2) * dot(wo, h) * h - wo;
}

// The half vector and <wo,h> = |wo + wi| / 2; false where either is at or below the horizon.
bool s_half(VEC3 wo, VEC3 wi, out VEC3 h, out REAL vh) {
    h = VEC3(0);
    vh = REAL(0);
    if (wo.z <= REAL(0) || wi.z <= REAL(0)) return false;
    VEC3 s = wo + wi;
    REAL len = sqrt(dot(s, s));
    if (!(len > REAL(0))) return false;
    h = s / len;
    vh = REAL(0.5) * len;
    return true;
}

// Anisotropic GGX (GTR2): D(h) = 1 / (pi ax ay q^2).
REAL s_ggx_d(VEC3 h, REAL ax, REAL ay) {
    REAL hx = h.x / ax, hy = h.y / ay;
    REAL q = hx * hx + hy * hy + h.z * h.z;
    return q > REAL(0) ? REAL(1) / (S_PI * ax * ay * q * q) : REAL(0);
}

// Smith's G1(w) / (2 <N,w>).
REAL s_ggx_g1_over_2cos(VEC3 w, REAL ax, REAL ay) {
    REAL x = ax * w.x, y = ay * w.y;
    return REAL(1) / (w.z + sqrt(w.z * w.z + x * x + y * y));
}

// A visible normal of anisotropic GGX seen from wo (Heitz 2018, listing 1).
VEC3 s_ggx_visible_normal(VEC3 wo, REAL ax, REAL ay, SVEC2 u) {
    VEC3 vh = s_normalize(VEC3(ax * wo.x, ay * wo.y, wo.z));
    REAL lensq = vh.x * vh.x + vh.y * vh.y;
    VEC3 t1 = lensq > REAL(0) ? VEC3(-vh.y, vh.x, REAL(0)) / sqrt(lensq) : VEC3(1, 0, 0);
    VEC3 t2 = cross(vh, t1);
    REAL r = sqrt(u.x);
    REAL a = S_TAU * u.y;
    REAL p1 = r * s_cos(a);
    REAL p2 = r * s_sin(a);
    REAL w = REAL(0.5) * (REAL(1) + vh.z);
    p2 = (REAL(1) - w) * sqrt(max(REAL(1) - p1 * p1, REAL(0))) + w * p2;
    VEC3 nh = t1 * p1 + t2 * p2 + vh * sqrt(max(REAL(1) - p1 * p1 - p2 * p2, REAL(0)));
    return s_normalize(VEC3(ax * nh.x, ay * nh.y, max(nh.z, REAL(0))));
}

// The density of wi drawn by reflecting wo about a visible normal; 0 below the horizon.
REAL s_ggx_vndf_pdf(VEC3 wo, VEC3 wi, REAL ax, REAL ay) {
    VEC3 h;
    REAL vh;
    if (!s_half(wo, wi, h, vh)) return REAL(0);
    return REAL(0.5) * s_ggx_d(h, ax, ay) * s_ggx_g1_over_2cos(wo, ax, ay);
}

// The VNDF lobe drawn; false where wo or wi is below the horizon.
bool s_ggx_vndf_sample(VEC3 wo, REAL ax, REAL ay, SVEC2 u, out VEC3 wi) {
    wi = VEC3(0);
    if (wo.z <= REAL(0)) return false;
    wi = s_reflect(wo, s_ggx_visible_normal(wo, ax, ay, u));
    return wi.z > REAL(0);
}

// A one-sample mixture's choice among up to three lobes (a zero weight is never chosen), u.x
// rescaled to [0,1) inside the lobe chosen.
int s_choose(REAL w0, REAL w1, REAL w2, inout SVEC2 u) {
    REAL w[3] = REAL[](w0, w1, w2);
    int last = w2 > REAL(0) ? 2 : w1 > REAL(0) ? 1 : 0;
    REAL lo = REAL(0);
    for (int i = 0; i < 3; i++) {
        if (w[i] > REAL(0) && (u.x < lo + w[i] || i == last)) {
            u.x = clamp((u.x - lo) / w[i], REAL(0), S_BELOW_ONE);
            return i;
        }
        lo += w[i];
    }
    return last;
}
