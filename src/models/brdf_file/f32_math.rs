//! The f32 arithmetic a `.brdf` file's code calls at f32: the accurate library of
//! glsl/math_f32.glsl (each function the f64 one rounded once) or the driver's built-ins.

/// The functions glsl/math_f32.glsl replaces (`NAME_f`): those whose lavapipe error is above
/// 2 ulp somewhere in their domain (tests/math_f32.rs measures both).
pub const REPLACED: &[&str] = &[
    "exp", "exp2", "log", "log2", "pow", "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "asinh", "acosh",
    "atanh",
];

/// Which implementation of the f32 functions a shader calls.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub enum F32Math {
    /// glsl/math_f32.glsl's NAME_f for the REPLACED functions.
    #[default]
    Accurate,
    /// The driver's built-ins.
    Driver,
}

impl F32Math {
    pub fn name(self) -> &'static str {
        match self {
            F32Math::Accurate => "accurate",
            F32Math::Driver => "driver",
        }
    }
}
