//! The f64 elementary functions of glsl/math_f64.glsl evaluated on the device, one call per
//! argument pair: how tests/math_f64.rs measures them against Rust's f64 functions (all 17 GLSL
//! functions the library supplies in double, and the expm1 that sinh and tanh are built on).
use super::session::GpuShader;
use crate::vk::{run, Buffer, BufferRange, ComputePipeline, Dispatch, GpuError};

/// The functions, by the names `eval_f64_math` takes, and their GLSL calls on (a.x, a.y).
pub const FUNCTIONS: &[(&str, &str)] = &[
    ("exp", "exp_d(a.x)"),
    ("log", "log_d(a.x)"),
    ("pow", "pow_d(a.x, a.y)"),
    ("sin", "sin_d(a.x)"),
    ("cos", "cos_d(a.x)"),
    ("tan", "tan_d(a.x)"),
    ("asin", "asin_d(a.x)"),
    ("acos", "acos_d(a.x)"),
    ("atan", "atan_d(a.x)"),
    ("atan2", "atan2_d(a.x, a.y)"),
    ("exp2", "exp2_d(a.x)"),
    ("log2", "log2_d(a.x)"),
    ("expm1", "expm1_d(a.x)"),
    ("sinh", "sinh_d(a.x)"),
    ("cosh", "cosh_d(a.x)"),
    ("tanh", "tanh_d(a.x)"),
    ("radians", "radians_d(a.x)"),
    ("degrees", "degrees_d(a.x)"),
];

const ENTRY: &str = "#version 450
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Args { dvec2 args[]; };
layout(std430, binding = 1) writeonly buffer Results { double results[]; };
layout(push_constant) uniform Push { uint count; } pc;
#include \"math_f64.glsl\"
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) return;
    dvec2 a = args[i];
    results[i] = CALL;
}
";

impl GpuShader {
    /// `function` (a name of FUNCTIONS) at each argument pair (the second is used by pow and
    /// atan2 only), on the device in f64.
    pub fn eval_f64_math(&self, function: &str, args: &[[f64; 2]]) -> Result<Vec<f64>, GpuError> {
        self.require(crate::base::precision::Precision::F64)?;
        let call = FUNCTIONS
            .iter()
            .find(|f| f.0 == function)
            .map(|f| f.1)
            .ok_or_else(|| crate::vk::error::usage(format!("no f64 function {function}")))?;
        if args.is_empty() {
            return Ok(Vec::new());
        }
        self.run_math_entry("math_f64.comp", ENTRY, &[("CALL".into(), call.into())], args)
    }

    /// One invocation per argument pair of `entry` (a math check shader: arguments at binding
    /// 0, results at binding 1, the count as a push constant), shared by the f64 and f32 checks.
    pub(crate) fn run_math_entry<A: bytemuck::Pod, R: bytemuck::Pod>(
        &self,
        name: &str,
        entry: &str,
        defines: &[(String, String)],
        args: &[A],
    ) -> Result<Vec<R>, GpuError> {
        let spirv = self.compiler().compile_source(name, entry, defines)?.spirv;
        let pipeline = ComputePipeline::new(&self.ctx, &spirv, 2, 4, crate::vk::pipeline::Specialization::new())?;
        let mut input = Buffer::new(&self.ctx, std::mem::size_of_val(args) as u64, "math args")?;
        input.write(args)?;
        let output = Buffer::new(&self.ctx, (args.len() * std::mem::size_of::<R>()) as u64, "math results")?;
        let count = args.len() as u32;
        let dispatch = Dispatch {
            bindings: vec![BufferRange::whole(&input).read_only(), BufferRange::whole(&output)],
            push: count.to_le_bytes().to_vec(),
            groups: [count.div_ceil(64), 1, 1],
        };
        run(&self.ctx, &pipeline, &[dispatch])?;
        self.check_validation()?;
        output.read(args.len())
    }
}
