//! A generated shader with what running it needs: its parameter block, the values passed as
//! specialization constants, its materials and user code, and the push-constant and uniform
//! layouts shared with prelude.glsl.
use super::{PassOptions, Precision};

/// Values per light in the params block: position, colour, ambient (prelude.glsl's
/// LIGHT_STRIDE).
pub const LIGHT_STRIDE: usize = 9;
/// Vectors per point-evaluation sample: V, L, N, X, Y (prelude.glsl's SAMPLE_VECS).
pub const SAMPLE_VECS: usize = 5;
// prelude.glsl's `struct Texel { vec4 pd; vec4 nm; }`.
const _: () = assert!(std::mem::size_of::<crate::scene::gbuffer::Texel>() == 32);

/// maxUniformBufferRange every Vulkan device offers: a larger block of values stays in
/// specialization constants.
pub(super) const MIN_UNIFORM_RANGE: u64 = 16384;

pub use crate::models::limits::SPEC_PARAM_BASE;

/// A generated entry point and the parameter block it reads.
#[derive(Clone, Debug)]
pub struct ShaderPlan {
    pub source: String,
    /// eye, lights, then material parameters; uploaded in the working precision (f32 for f16).
    pub params: Vec<f64>,
    /// Indices into `params` passed as specialization constants (constant_id
    /// SPEC_PARAM_BASE + index), in the working precision's PREAL type.
    pub spec_params: Vec<usize>,
    /// The model files compiled in, for reports.
    pub models: Vec<&'static str>,
    /// Materials with code (values of the MATERIAL specialisation constant).
    pub materials: Vec<usize>,
    /// The (normalized) options it was generated with.
    pub options: PassOptions,
    /// The shader reads every one of `params` from the params buffer bound a second time, as
    /// a uniform buffer (`uniform_values`); false: no such binding.
    pub values_uniform: bool,
    /// The BRDF Explorer files whose code the shader carries, each with its confinement
    /// check (compiled and checked before the shader is).
    pub user_code: Vec<UserCode>,
}

/// One `.brdf` file's code in a shader.
#[derive(Clone, Debug)]
pub struct UserCode {
    /// `file:line` of its BRDF function, for messages.
    pub origin: String,
    pub path: std::path::PathBuf,
    /// The module `explorer::confine::check` proves (explorer::translate::check_module).
    pub check: String,
    /// Its parameter globals.
    pub params: Vec<String>,
}

impl ShaderPlan {
    /// Bytes of the push constants: the item count, then (device addresses) whether the input
    /// is an index list, the texels', the output's and the index list's addresses
    /// (prelude.glsl's Push).
    pub fn push_bytes(&self) -> u32 {
        if self.options.device_addresses {
            32
        } else {
            4
        }
    }

    /// The push constants of one dispatch of `count` items, with the device addresses of the
    /// texels, the output and (a material's bin of a G-buffer read in place) the list of
    /// indices into the texels, where the plan reads through addresses.
    pub fn push(&self, count: u32, texels: Option<u64>, output: Option<u64>, index: Option<u64>) -> Vec<u8> {
        let mut v = count.to_le_bytes().to_vec();
        if self.options.device_addresses {
            v.extend((index.is_some() as u32).to_le_bytes());
            for a in [texels, output, index] {
                v.extend(a.unwrap_or(0).to_le_bytes());
            }
        }
        v
    }

    /// Bytes of the uniform binding (0 without one): the params rounded up to whole vec4s
    /// (std140), the params buffer padded to match.
    pub fn uniform_bytes(&self, precision: Precision) -> u64 {
        if self.values_uniform {
            uniform_bytes(self.params.len(), precision)
        } else {
            0
        }
    }
}

pub(super) fn uniform_bytes(count: usize, precision: Precision) -> u64 {
    (count.div_ceil(4) * 4 * precision.param_bytes()) as u64
}
