//! Every numerical guard of the shading formulas, defined once. The GLSL side receives these
//! values as `#define`s (see `glsl_defines`), so both sides cut at the same thresholds.
//! Each guard changes results only within its threshold of the singularity it names.
//! Thresholds that are compared against are powers of two: exact in f64, f32 and f16 alike,
//! so that CPU and GPU cut at exactly the same value.
use glam::DVec3;

/// Vectors shorter than this normalize to zero instead of 0/0: zero-length interpolated
/// normals, a light at the surface point, L = -V in the half vector. A zero direction makes
/// every cosine 0, so the light contributes nothing there.
pub const NORMALIZE_MIN_LEN: f64 = 1.0 / (1u64 << 33) as f64; // 1.16e-10

/// Cook-Torrance: |<V,N>| below this divides by +-this instead (silhouettes, where the
/// interpolated normal turns away from the eye).
pub const CT_VN_MIN: f64 = 1.0 / (1u64 << 20) as f64; // 9.54e-7

/// Beckmann D: where the exponent t = (1-<N,H>^2)/(<N,H>^2 m^2) exceeds this, D = 0. This is
/// where exp(-t) underflows while 1/<N,H>^4 overflows (0 * inf); the D it drops is below
/// e^-100 (1 + 100 m^2)^2 / (4 m^2), under 1e-35 for m <= 100.
pub const CT_EXPONENT_MAX: f64 = 100.0;

/// Oren-Nayar: tan(beta) = sin(beta) / (cos(beta) + this), the sheet's own constant.
pub const ON_TAN_EPS: f64 = 1e-4;

/// Oren-Nayar azimuth: tangent-plane projections of L or V shorter than this have no azimuth;
/// the cosine term is 0 there.
pub const ON_PROJ_MIN: f64 = 1.0 / (1u64 << 13) as f64; // 1.22e-4

/// Bits recording which guard fired (stress tests compare them with the GPU's).
pub const FIRED_NORMALIZE: u32 = 1;
pub const FIRED_CT_VN: u32 = 2;
pub const FIRED_CT_EXPONENT: u32 = 4;
pub const FIRED_ON_PROJ: u32 = 8;
pub const GUARD_NAMES: [(u32, &str); 4] = [
    (FIRED_NORMALIZE, "NORMALIZE_MIN_LEN"),
    (FIRED_CT_VN, "CT_VN_MIN"),
    (FIRED_CT_EXPONENT, "CT_EXPONENT_MAX"),
    (FIRED_ON_PROJ, "ON_PROJ_MIN"),
];

thread_local! {
    static FIRED: std::cell::Cell<u32> = const { std::cell::Cell::new(0) };
}

/// Records that a guard fired on this thread. Only the (rare) guarded branch pays for it.
#[cold]
pub fn fired(bit: u32) {
    FIRED.with(|f| f.set(f.get() | bit));
}

/// The guards that fired on this thread since the last call, and a reset.
pub fn take_fired() -> u32 {
    FIRED.with(|f| f.replace(0))
}

/// normalize(v), or zero where |v| < NORMALIZE_MIN_LEN.
pub fn safe_normalize(v: DVec3) -> DVec3 {
    let len = v.length();
    // (GLSL adds `len > 0`: in f16 the threshold rounds to 0, and zero must still be caught.)
    if len >= NORMALIZE_MIN_LEN {
        v / len
    } else {
        fired(FIRED_NORMALIZE);
        DVec3::ZERO
    }
}

/// The guards as GLSL defines, printed so that the shader parses them exactly.
pub fn glsl_defines() -> Vec<(String, String)> {
    [
        ("NORMALIZE_MIN_LEN", NORMALIZE_MIN_LEN),
        ("CT_VN_MIN", CT_VN_MIN),
        ("CT_EXPONENT_MAX", CT_EXPONENT_MAX),
        ("ON_TAN_EPS", ON_TAN_EPS),
        ("ON_PROJ_MIN", ON_PROJ_MIN),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), format!("{v:e}")))
    .chain(GUARD_NAMES.iter().map(|(bit, name)| (format!("FIRED_{name}"), format!("{bit}u"))))
    .collect()
}
