//! The numerical guards: the shared ones are defined here, each model declares its own in its
//! unit (`Model::guards`). The GLSL side receives every threshold as a `#define` (see
//! `glsl_defines`), so both sides cut at the same values; each guard changes results only
//! within its threshold of the singularity it names. Thresholds that are compared against are
//! powers of two: exact in f64, f32 and f16 alike, so that CPU and GPU cut at exactly the same
//! value.
use glam::DVec3;
use std::sync::OnceLock;

pub static NORMALIZE_MIN_LEN: Guard = Guard {
    name: "NORMALIZE_MIN_LEN",
    value: 1.0 / (1u64 << 33) as f64, // 1.16e-10
    why: "a vector shorter than this normalizes to 0 instead of 0/0: zero-length interpolated normals (degenerate meshes), a light at the surface point, L = -V in the half vector. A zero direction makes every cosine 0, so that light contributes nothing (Phong keeps its ambient term); GGX, Disney D and clearcoat are 0 where H is zero.",
    fires: true,
};

pub static FRAME_R2_MIN: Guard = Guard {
    name: "FRAME_R2_MIN",
    value: 1.0 / (1u128 << 64) as f64, // 5.4e-20
    why: "the tangent frame (Frisvad's, `models::geometry::tangent_frame`; anisotropic models read it) is continuous but at N = -z: where x^2 + y^2 of a normal below the equator is smaller than this, N is -z to working precision and the frame is X = +x, Y = -y.",
    fires: true,
};

/// The shared guards, then every model's, in registry order: a guard's FIRED bit is 1 << its
/// index here.
pub fn all() -> &'static [&'static Guard] {
    static ALL: OnceLock<Vec<&'static Guard>> = OnceLock::new();
    ALL.get_or_init(|| {
        let mut v: Vec<&'static Guard> = vec![&NORMALIZE_MIN_LEN, &FRAME_R2_MIN];
        for m in super::MODELS {
            for g in m.guards {
                if !v.iter().any(|h| std::ptr::eq(*h, *g)) {
                    v.push(g);
                }
            }
        }
        // The bits travel in an f32 (the eval shader's w component): exact up to 2^24.
        assert!(v.len() <= 24, "too many guards for the FIRED bits");
        v
    })
}

/// The FIRED bit of a guard.
pub fn bit(g: &Guard) -> u32 {
    1 << all().iter().position(|h| std::ptr::eq(*h, g)).expect("guard not in the registry")
}

/// A numerical guard: a threshold near a singularity, cut the same way on CPU and GPU.
#[derive(Debug)]
pub struct Guard {
    /// Also the GLSL define (and FIRED_<name>, its bit).
    pub name: &'static str,
    pub value: f64,
    /// What it prevents, for the guard table (`shadelab models`, docs/models.md): the one place
    /// a guard's reason is written (its static has no doc comment repeating it).
    pub why: &'static str,
    /// It cuts (and records a FIRED bit); false for a constant of the formula itself.
    pub fires: bool,
}

thread_local! {
    static FIRED: std::cell::Cell<u32> = const { std::cell::Cell::new(0) };
}

/// Records that a guard fired on this thread. Only the (rare) guarded branch pays for it.
#[cold]
pub fn fired(g: &Guard) {
    let b = bit(g);
    FIRED.with(|f| f.set(f.get() | b));
}

/// The guards that fired on this thread since the last call, and a reset.
pub fn take_fired() -> u32 {
    FIRED.with(|f| f.replace(0))
}

/// normalize(v), or zero where |v| < NORMALIZE_MIN_LEN.
pub fn safe_normalize(v: DVec3) -> DVec3 {
    let len = v.length();
    // (GLSL adds `len > 0`: in f16 the threshold rounds to 0, and zero must still be caught.)
    if len >= NORMALIZE_MIN_LEN.value {
        v / len
    } else {
        fired(&NORMALIZE_MIN_LEN);
        DVec3::ZERO
    }
}

/// Every guard as GLSL defines (NAME value, FIRED_NAME bit), printed so that the shader parses
/// the values exactly.
pub fn glsl_defines() -> Vec<(String, String)> {
    all()
        .iter()
        .flat_map(|g| [(g.name.to_string(), format!("{:e}", g.value)), (format!("FIRED_{}", g.name), format!("{}u", bit(g)))])
        .collect()
}
