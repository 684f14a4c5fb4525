//! The working precisions of the shading arithmetic, and the error each is held to.

/// Working precision of the shading arithmetic.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, clap::ValueEnum, serde::Serialize)]
pub enum Precision {
    F16,
    F32,
    F64,
}

impl Precision {
    pub const ALL: [Precision; 3] = [Precision::F16, Precision::F32, Precision::F64];
    pub fn name(self) -> &'static str {
        match self {
            Precision::F16 => "f16",
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }
    /// Bytes of one parameter value in the params buffer.
    pub fn param_bytes(self) -> usize {
        if self == Precision::F64 {
            8
        } else {
            4
        }
    }
    /// Bytes of one output pixel (a vec4 or dvec4).
    pub fn output_bytes(self) -> usize {
        4 * self.param_bytes()
    }
}

impl Precision {
    /// The largest relative error a shaded pixel may have against the f64 reference (where
    /// the reference is at least 1e-3): the bound every scene, the pixel-path hazards and the
    /// pass's switches are held to (tests/gpu_vs_cpu.rs, tests/stress.rs, tests/switches.rs),
    /// and the f64 bound of the point evaluations. Each model's f32/f16 point-evaluation
    /// bounds are in its declaration (`models::registry::Stress::bounds`).
    pub fn pixel_bound(self) -> f64 {
        match self {
            Precision::F64 => 1e-12,
            Precision::F32 => 1e-5,
            // f16 carries 11 significant bits; the formulas lose a few more (see docs).
            Precision::F16 => 5e-2,
        }
    }

    pub fn from_name(name: &str) -> Option<Precision> {
        Precision::ALL.into_iter().find(|p| p.name() == name)
    }
}
