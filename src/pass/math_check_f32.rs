//! The f32 elementary functions on the device, one call per argument pair: the driver's
//! built-ins and glsl/math_f32.glsl's replacements side by side, how tests/math_f32.rs measures
//! both against Rust's f64 functions rounded to f32.
use super::session::GpuShader;
use crate::models::brdf_file::f32_math::{F32Math, REPLACED};
use crate::vk::GpuError;

/// Every GLSL float function measured, by name, with its argument count.
pub const FUNCTIONS: &[(&str, usize)] = &[
    ("exp", 1),
    ("exp2", 1),
    ("log", 1),
    ("log2", 1),
    ("pow", 2),
    ("sqrt", 1),
    ("inversesqrt", 1),
    ("sin", 1),
    ("cos", 1),
    ("tan", 1),
    ("asin", 1),
    ("acos", 1),
    ("atan", 1),
    ("atan2", 2),
    ("sinh", 1),
    ("cosh", 1),
    ("tanh", 1),
    ("asinh", 1),
    ("acosh", 1),
    ("atanh", 1),
    ("div", 2),
];

/// The GLSL call of `function` on (a.x, a.y): the library's NAME_f for the REPLACED ones
/// (the driver's built-in under MATH_F32_DRIVER), else the built-in.
fn call(function: &str, args: usize) -> String {
    let name = match function {
        "div" => return "a.x / a.y".into(),
        f if REPLACED.contains(&f) => format!("{f}_f"),
        f => f.to_string(),
    };
    if args == 2 {
        format!("{name}(a.x, a.y)")
    } else {
        format!("{name}(a.x)")
    }
}

const ENTRY: &str = "#version 450
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Args { vec2 args[]; };
layout(std430, binding = 1) writeonly buffer Results { float results[]; };
layout(push_constant) uniform Push { uint count; } pc;
#include \"math_f32.glsl\"
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) return;
    vec2 a = args[i];
    results[i] = CALL;
}
";

impl GpuShader {
    /// `function` (a name of FUNCTIONS) at each argument pair (the second is used by the
    /// two-argument functions only), on the device in f32 by `math`'s implementation.
    pub fn eval_f32_math(&self, function: &str, args: &[[f32; 2]], math: F32Math) -> Result<Vec<f32>, GpuError> {
        let n = FUNCTIONS
            .iter()
            .find(|f| f.0 == function)
            .map(|f| f.1)
            .ok_or_else(|| crate::vk::error::usage(format!("no f32 function {function}")))?;
        if args.is_empty() {
            return Ok(Vec::new());
        }
        let mut defines = vec![("CALL".to_string(), call(function, n))];
        if math == F32Math::Driver {
            defines.push(("MATH_F32_DRIVER".to_string(), "1".to_string()));
        }
        self.run_math_entry("math_f32.comp", ENTRY, &defines, args)
    }
}
