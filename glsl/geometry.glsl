// Twin of src/models/geometry.rs: the directions one light sees at one point.
struct Geometry {
    VEC3 n;   // normalized normal, zero where the interpolated normal has no length
    VEC3 l;   // to the light, normalized
    VEC3 v;   // to the eye, normalized
    VEC3 x;   // tangent frame (X, Y, N right-handed; TANGENT_FRAME only, else zero)
    VEC3 y;
    CREAL ln; // <L,N> weight: raw normal in the seed convention (any length), normalized in exact
    REAL nl;  // <L,N> and <V,N> with the normalized normal, accurate near 0
    REAL nv;
};

// The geometry of a direction triple and its frame (point evaluations): cosines from the
// vectors.
Geometry directions_geometry(VEC3 v, VEC3 l, VEC3 n, VEC3 x, VEC3 y) {
    Geometry g;
    g.n = n;
    g.l = l;
    g.v = v;
    g.x = x;
    g.y = y;
    g.nl = dot(l, n);
    g.nv = dot(v, n);
    g.ln = CREAL(g.nl);
    return g;
}

#if (PRECISION_F32 || PRECISION_F16) && !ACCURATE_COSINES
float dot_of_difference(vec3 a, vec3 p, vec3 n) {
    return dot(a - p, n);
}
#elif (PRECISION_F32 || PRECISION_F16) && COSINES_F64_PRODUCTS
// <a - p, n> from exact f64 differences and products (24-bit by 24-bit mantissas fit in 53),
// rounded twice: more accurate than the double-f32 sum below, and fewer instructions.
float dot_of_difference(vec3 a, vec3 p, vec3 n) {
    dvec3 d = dvec3(a) - dvec3(p);
    return float(dot(d, dvec3(n)));
}
#elif PRECISION_F32 || PRECISION_F16
// <a - p, n> as if in twice the precision (error-free transformations, Ogita-Rump-Oishi):
// near the terminator <L,N> is a small difference of O(1) products, and the plain f32 dot
// of normalized vectors loses ~1e-7 absolute there, i.e. ~1e-7/<L,N> relative.
float two_sum(float a, float b, out float e) {
    precise float s = a + b;
    precise float bb = s - a;
    precise float err = (a - (s - bb)) + (b - bb);
    e = err;
    return s;
}

// Dekker's product with Veltkamp splitting, not fma: lavapipe lowers fma to mul + add.
float two_prod(float a, float b, out float e) {
    precise float ca = 4097.0 * a;
    precise float ah = ca - (ca - a);
    precise float al = a - ah;
    precise float cb = 4097.0 * b;
    precise float bh = cb - (cb - b);
    precise float bl = b - bh;
    precise float p = a * b;
    precise float err = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
    e = err;
    return p;
}

float dot_of_difference(vec3 a, vec3 p, vec3 n) {
    precise float s = 0.0;
    precise float c = 0.0;
    for (int k = 0; k < 3; ++k) {
        float dl;
        float dh = two_sum(a[k], -p[k], dl);  // a - p = dh + dl exactly
        float qe;
        float q = two_prod(dh, n[k], qe);  // dh * n = q + qe exactly
        float se;
        s = two_sum(s, q, se);
        c += qe + se + dl * n[k];
    }
    return s + c;
}
#else
double dot_of_difference(dvec3 a, dvec3 p, dvec3 n) {
    return dot(a - p, n);
}
#endif

// Twin of Geometry::upper_half: false where <N,L> or <N,V> < 0 or L or V is zero (the model
// returns 0); else H, <N,H>, |N x H|^2 and <V,H> = <L,H> = |L+V| / 2 (no cancellation as
// L -> -V, reciprocal).
struct Half {
    VEC3 h;
    REAL nh;
    REAL s2;
    REAL vh;
};

bool upper_half(Geometry g, out Half f) {
    if (g.nl < REAL(0) || g.nv < REAL(0) || g.l == VEC3(0) || g.v == VEC3(0)) return false;
    f.h = VEC3(safe_normalize(GEOM_VEC3(g.l + g.v)));
    f.nh = dot(g.n, f.h);
    VEC3 nxh = cross(g.n, f.h);
    f.s2 = dot(nxh, nxh);
    f.vh = REAL(0.5) * length(g.l + g.v);
    return true;
}

// Twin of tangent_frame in src/models/geometry.rs: Frisvad's frame, a = 1/(1+z) written as
// (1-z)/(x^2+y^2) below the equator (no cancellation); fixed within FRAME_R2_MIN of N = -Z.
void tangent_frame(GEOM_VEC3 n, out GEOM_VEC3 x, out GEOM_VEC3 y) {
    GEOM_REAL r2 = n.x * n.x + n.y * n.y;
    GEOM_REAL a;
    if (n.z >= GEOM_REAL(0)) {
        a = GEOM_REAL(1) / (GEOM_REAL(1) + n.z);
    } else if (r2 >= GEOM_REAL(FRAME_R2_MIN)) {
        a = (GEOM_REAL(1) - n.z) / r2;
    } else {
        guards_fired |= FIRED_FRAME_R2_MIN;
        x = GEOM_VEC3(1, 0, 0);
        y = GEOM_VEC3(0, -1, 0);
        return;
    }
    GEOM_REAL b = -n.x * n.y * a;
    x = GEOM_VEC3(GEOM_REAL(1) - n.x * n.x * a, b, -n.x);
    y = GEOM_VEC3(b, GEOM_REAL(1) - n.y * n.y * a, -n.y);
}

// What a surface point sees independently of the lights: computed once per pixel.
struct View {
    GEOM_VEC3 p;
    GEOM_VEC3 raw_n;
    GEOM_VEC3 n;
    GEOM_VEC3 v;
    GEOM_VEC3 x;
    GEOM_VEC3 y;
    GEOM_REAL nlen;
    GEOM_REAL nv;
};

View make_view(GEOM_VEC3 p, GEOM_VEC3 raw_n, GEOM_VEC3 eye) {
    View w;
    w.p = p;
    w.raw_n = raw_n;
    w.n = safe_normalize(raw_n);
    GEOM_VEC3 e = eye - p;
    w.v = safe_normalize(e);
    w.nlen = length(raw_n);
    // Cosines from the unnormalized vectors: <eye - p, raw_n> / (|eye - p| |raw_n|).
    w.nv = (w.n != GEOM_VEC3(0) && w.v != GEOM_VEC3(0)) ? dot_of_difference(eye, p, raw_n) / (length(e) * w.nlen) : GEOM_REAL(0);
#if TANGENT_FRAME
    tangent_frame(w.n, w.x, w.y);
#else
    w.x = GEOM_VEC3(0);
    w.y = GEOM_VEC3(0);
#endif
    return w;
}

Geometry make_geometry(View w, GEOM_VEC3 light) {
    GEOM_VEC3 p = w.p, raw_n = w.raw_n, n = w.n, v = w.v;
    GEOM_REAL nlen = w.nlen, nv = w.nv;
    GEOM_VEC3 d = light - p;
    GEOM_VEC3 l = safe_normalize(d);
    bool lit = n != GEOM_VEC3(0) && l != GEOM_VEC3(0);
#if (PRECISION_F32 || PRECISION_F16) && PLAIN_COSINES_FIRST
    // The plain dot is within 4u |d| |raw_n| (u = 2^-24: the rounding of d and the dot's own),
    // so where the cosine is at least PLAIN_COS_MIN its relative error is below
    // 4u / PLAIN_COS_MIN; nearer the terminator the error-free sum (~100 instructions) is
    // computed, by the groups of lanes that have such a pixel only.
    GEOM_REAL dn = dot(d, raw_n);
    if (!(abs(dn) >= GEOM_REAL(PLAIN_COS_MIN) * (length(d) * nlen))) dn = dot_of_difference(light, p, raw_n);
#else
    GEOM_REAL dn = dot_of_difference(light, p, raw_n);
#endif
    GEOM_REAL nl = lit ? dn / (length(d) * nlen) : GEOM_REAL(0);
#if SEED
    // The seed convention weights with the raw normal.
    GEOM_REAL ln = lit ? dn / length(d) : GEOM_REAL(0);
#else
    GEOM_REAL ln = nl;
#endif
    Geometry g;
    g.n = VEC3(n);
    g.l = VEC3(l);
    g.v = VEC3(v);
    g.x = VEC3(w.x);
    g.y = VEC3(w.y);
    g.ln = CREAL(ln);
    g.nl = REAL(nl);
    g.nv = REAL(nv);
    return g;
}
