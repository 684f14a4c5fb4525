//! What a lighting model declares about itself, once: its scene name, its keys (kind, default,
//! bounds and why), its GLSL, its f64 twin, its guards and its stress cases with their error
//! bounds. Scene parsing, both shaders' parameter packing and calls, the include lists, `eval`,
//! `stress`, `bench` and the model tables (docs/models.md, README) are all derived from these declarations;
//! `models::MODELS` lists them.
use super::geometry::{Geometry, Lit};
pub use super::guards::Guard;
use glam::DVec3;

/// How a parameter is held, checked, packed and typed in GLSL.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// [r, g, b], each component within [min, max]; CVEC3 in GLSL.
    Color,
    /// A quantity that exceeds f16's range in ordinary use (CREAL: f32 in f16 mode).
    Range,
    /// A shape quantity of the working precision (REAL).
    Shape,
    /// One of the names; passed as its index, a literal int in the specialised shader.
    Enum(&'static [&'static str]),
    /// true/false (also 0/1); a literal int in the specialised shader.
    Bool,
    /// An integer the host derives from the values (never a scene key): a literal int.
    Int,
}

impl Kind {
    /// Values it occupies in a packed parameter list.
    pub const fn width(self) -> usize {
        match self {
            Kind::Color => 3,
            _ => 1,
        }
    }
    /// Decided when the shader is generated (a literal), not a scene constant.
    pub const fn structural(self) -> bool {
        matches!(self, Kind::Enum(_) | Kind::Bool | Kind::Int)
    }
}

/// One key of a model.
#[derive(Clone, Copy, Debug)]
pub struct Param {
    pub key: &'static str,
    pub kind: Kind,
    /// None: the key is required.
    pub default: Option<&'static [f64]>,
    /// The accepted interval (per component for colours); `zero` also accepts exactly 0.
    pub min: f64,
    pub max: f64,
    pub zero: bool,
    /// Why the interval ends where it does (the message and docs/models.md say it).
    pub why: &'static str,
    /// What the value is, for "missing key" messages and the model table.
    pub doc: &'static str,
    /// Outside [min, max] is a warning, not an error (a BRDF Explorer file's slider range).
    pub soft: bool,
}

impl Param {
    pub const fn new(key: &'static str, kind: Kind, min: f64, max: f64, why: &'static str, doc: &'static str) -> Param {
        Param { key, kind, default: None, min, max, zero: false, why, doc, soft: false }
    }
    /// A colour within 0..=MAX_COLOR.
    pub const fn color(key: &'static str, doc: &'static str) -> Param {
        Param::new(key, Kind::Color, 0.0, MAX_COLOR, "radiance must stay finite in f32", doc)
    }
    pub const fn choice(key: &'static str, names: &'static [&'static str], doc: &'static str) -> Param {
        Param::new(key, Kind::Enum(names), 0.0, (names.len() - 1) as f64, "", doc).or(&[0.0])
    }
    pub const fn flag(key: &'static str, doc: &'static str) -> Param {
        Param::new(key, Kind::Bool, 0.0, 1.0, "", doc).or(&[0.0])
    }
    /// With a default.
    pub const fn or(mut self, default: &'static [f64]) -> Param {
        self.default = Some(default);
        self
    }
    /// Exactly 0 is accepted besides [min, max].
    pub const fn or_zero(mut self) -> Param {
        self.zero = true;
        self
    }
    pub fn accepts(&self, x: f64) -> bool {
        x.is_finite() && ((self.zero && x == 0.0) || (self.min..=self.max).contains(&x))
    }
    /// The default as a scene file writes it ("polar", true, [0.82, 0.67, 0.16], 4); None
    /// where the key is required.
    pub fn default_text(&self) -> Option<String> {
        let d = self.default?;
        Some(match self.kind {
            Kind::Enum(names) => format!("\"{}\"", names[d[0] as usize]),
            Kind::Bool => (d[0] != 0.0).to_string(),
            Kind::Color => format!("[{}, {}, {}]", d[0], d[1], d[2]),
            _ => d[0].to_string(),
        })
    }

    /// "in 1e-4..=100 (the Beckmann m; ...)", as messages and docs/models.md print it.
    pub fn interval(&self) -> String {
        let zero = if self.zero { "0 or " } else { "" };
        let why = if self.why.is_empty() { String::new() } else { format!(" ({})", self.why) };
        format!("{zero}in {}..={}{why}", short(self.min), short(self.max))
    }
}

/// Bounds as people write them: 0, 1, 100, 1e-4, 1e6.
pub fn short(x: f64) -> String {
    if x == 0.0 || (x.abs() >= 1e-2 && x.abs() <= 100.0) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Largest accepted colour component (the numeric contract, docs/models.md).
pub const MAX_COLOR: f64 = 1e6;

/// Is a model a BRDF (an entry of a `brdf` material) or a renderer of its own (a shading)?
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// getRadiance(V, L, N): no cosine, no light colour. GLSL: `f(params..., g)`.
    Brdf,
    /// A whole per-light renderer. GLSL: `f(params..., lc, la, g)`.
    Shading,
}

/// Values set by key: (key, its packed values).
pub type Set = &'static [(&'static str, &'static [f64])];
/// Labelled override sets.
pub type Cases = &'static [(&'static str, Set)];

/// A stress subject: the model with some values fixed (Oren-Nayar's two phi readings are two
/// subjects), its base values, its extreme cases and its error bounds.
#[derive(Debug)]
pub struct Stress {
    /// The name `stress --model` and the reports use.
    pub id: &'static str,
    /// Base values as (key, values) overrides of the declared defaults.
    pub base: Set,
    /// Each case: a label and overrides of the base.
    pub cases: Cases,
    /// Keys whose magnitude sets the output's scale (the relative error's floor is 1e-3 of
    /// it); none: scale 1.
    pub scale_keys: &'static [&'static str],
    /// Further override sets (of the base) shown in the reciprocity and directional-albedo
    /// tables besides the base.
    pub energy: &'static [Set],
    /// Max relative error in the well-conditioned region: (f32, f16). About twice the largest
    /// error seen over 10^6 random pairs plus the sweeps (seed 1); tests hold every subject to
    /// them, docs/accuracy.md and docs/accuracy-notes.md print them.
    pub bounds: (f64, f64),
}

/// The f64 twin: the packed parameter values (declaration order, `Kind::width` each), the
/// light (renderers use it) and the geometry.
pub type Twin = fn(&[f64], &Lit, &Geometry) -> DVec3;

/// Everything one lighting model is.
#[derive(Debug)]
pub struct Model {
    /// Under `shading =` (Role::Shading) or `model =` (Role::Brdf).
    pub name: &'static str,
    /// Unique over both roles: labels, reports and `stress --model` ("lambert-brdf").
    pub id: &'static str,
    pub role: Role,
    /// Its origin and formula in one line (the model tables of the README and docs/models.md).
    pub summary: &'static str,
    pub params: &'static [Param],
    /// What the model is made of: a built-in unit or a BRDF Explorer file.
    pub body: Body,
    /// Reads the tangent frame (Geometry x, y).
    pub frame: bool,
    pub guards: &'static [&'static Guard],
    pub stress: &'static [Stress],
    /// The formula as its source writes it, where the model has one.
    pub reference: Option<Reference>,
}

/// The kinds of model. Every consumer matches this exhaustively, so that a new kind (measured
/// tables, compensated lobes) is one the compiler makes each of them handle.
// The variants live in statics (the registry's declarations) and are never moved at run
// time, so the size difference costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
pub enum Body {
    /// A unit of the registry (`src/models/<unit>/`): its GLSL and its f64 twin.
    Builtin(Builtin),
    /// A BRDF Explorer file: its GLSL is the model (translated per precision), and there is no
    /// f64 CPU twin: the device's f64 result is its reference.
    File(&'static crate::models::brdf_file::file::BrdfFile),
    /// A measured table (a MERL `.binary` file): its f64 twin is the table's lookup
    /// (`Measured::eval`), its GLSL the same lookup reading the table from the params buffer.
    Measured(&'static crate::models::measured::Measured),
}

/// What a built-in model's unit provides besides its declaration.
#[derive(Debug)]
pub struct Builtin {
    /// The GLSL file (name and text) and the function it defines.
    pub glsl: (&'static str, &'static str),
    pub function: &'static str,
    pub twin: Twin,
    /// The values the GLSL function receives, computed on the host from the declared ones
    /// (terms that depend on parameters only, folded once in f64); None: the declared values.
    pub derive: Option<Derive>,
    /// The terms the model needs of the view alone (no light, no parameter), computed once per
    /// pixel before the lights instead of once per lit light; None: none.
    pub pixel: Option<Pixel>,
    /// Its importance sampler (`models::sample` holds the shared lobes); None for the shading
    /// models, which are renderers, not BRDFs.
    pub sampler: Option<Sampler>,
    /// A region of f32 samples the GLSL function reads from the params buffer (a
    /// compensation's table): the samples for an instance's declared values, None where that
    /// instance reads none. A unit with one takes the region's base (`uint`) after its values;
    /// it is `0u` where the instance reads none.
    pub region: Option<RegionFn>,
    /// Where its value kinks inside the hemisphere, for the energy rule's panel ends
    /// (`energy::rule::KinkFn`); None: smooth there.
    pub kinks: Option<crate::models::energy::rule::KinkFn>,
}

/// The samples of a unit's region for declared values (see `Builtin::region`).
pub type RegionFn = fn(&[f64]) -> Option<&'static [f32]>;

/// A sampler's draw: (values, wo, u) -> (wi, pdf), see `Sampler::sample`.
pub type SampleFn = fn(&[f64], DVec3, [f64; 2]) -> Option<(DVec3, f64)>;

/// A BRDF's importance sampler in the local frame N = +z, X = +x, Y = +y: given the view
/// direction wo = V (the twin's V) it draws the light direction wi = L.
#[derive(Clone, Copy, Debug)]
pub struct Sampler {
    /// (declared values as `Twin` takes them, wo, u in [0,1)^2) -> (wi, pdf(wo, wi) per
    /// steradian); None: a lost sample (wi below the horizon), so the pdf's mass may be < 1.
    pub sample: SampleFn,
    /// The density of `sample` at wi (0 below the horizon and where it cannot draw).
    pub pdf: fn(&[f64], DVec3, DVec3) -> f64,
    /// One line for `shadelab models` and docs/models.md.
    pub lobe: &'static str,
    /// The same sampler in GLSL, for the device.
    pub glsl: SamplerGlsl,
}

/// A sampler's GLSL twin: `<function>_sample(values..., VEC3 wo, SVEC2 u, out VEC3 wi, out REAL
/// pdf) -> bool` and `<function>_pdf(values..., VEC3 wo, VEC3 wi) -> REAL` in `glsl` (after the
/// shared lobes, `sample.glsl`), each value a REAL.
#[derive(Clone, Copy, Debug)]
pub struct SamplerGlsl {
    /// (file name, source).
    pub glsl: (&'static str, &'static str),
    pub function: &'static str,
    /// Declared values -> the functions' values, folded on the host in f64 as the f64 sampler
    /// folds them (the shading pass's `derive` folds for the BRDF, not for its sampler).
    pub values: fn(&[f64]) -> Vec<f64>,
}

/// A model's source formula transcribed literally (the same operations in the same order, in
/// f64): the independent check of the twin, which may compute the same function in another
/// form (tests/references.rs holds the twin and the device to it).
#[derive(Debug)]
pub struct Reference {
    /// The source: a file of BRDF Explorer's (in ../shared/brdf-explorer/).
    pub file: &'static str,
    /// (scene key, the file's parameter name): the declared defaults must be the file's.
    pub names: &'static [(&'static str, &'static str)],
    /// f(declared values, [L, V, N, X, Y]).
    pub formula: fn(&[f64], &[DVec3; 5]) -> DVec3,
}

/// A model's per-pixel GLSL terms: `ty function(VEC3 n, VEC3 v, REAL nv)` in its file (N, V
/// and <V,N> of the pixel, or of the sample in point evaluations); its GLSL function then
/// takes the struct before the geometry.
#[derive(Debug)]
pub struct Pixel {
    pub ty: &'static str,
    pub function: &'static str,
}

/// Parameters the GPU function takes instead of the declared ones: their kinds and the map.
#[derive(Debug)]
pub struct Derive {
    pub kinds: &'static [Kind],
    pub map: fn(&[f64]) -> Vec<f64>,
}

impl Model {
    /// Packed length of the declared values.
    pub fn width(&self) -> usize {
        self.params.iter().map(|p| p.kind.width()).sum()
    }
    /// The GPU's parameter kinds, in order.
    pub fn gpu_kinds(&self) -> Vec<Kind> {
        match &self.body {
            Body::Builtin(Builtin { derive: Some(d), .. }) => d.kinds.to_vec(),
            Body::Builtin(Builtin { derive: None, .. }) | Body::File(_) | Body::Measured(_) => self.params.iter().map(|p| p.kind).collect(),
        }
    }
    /// The values the GPU function receives.
    pub fn gpu_values(&self, values: &[f64]) -> Vec<f64> {
        match &self.body {
            Body::Builtin(Builtin { derive: Some(d), .. }) => (d.map)(values),
            Body::Builtin(Builtin { derive: None, .. }) | Body::File(_) | Body::Measured(_) => values.to_vec(),
        }
    }
    /// Every declared value at its default (None where a key is required).
    pub fn defaults(&self) -> Option<Vec<f64>> {
        let mut v = Vec::with_capacity(self.width());
        for p in self.params {
            v.extend_from_slice(p.default?);
        }
        Some(v)
    }
    /// Where key `key` starts in the packed values.
    pub fn offset(&self, key: &str) -> Option<(usize, &Param)> {
        let mut at = 0;
        for p in self.params {
            if p.key == key {
                return Some((at, p));
            }
            at += p.kind.width();
        }
        None
    }
    /// Defaults with `overrides` applied (stress subjects; panics on a key it does not have:
    /// declarations are code, checked by the registry's tests).
    pub fn values_with(&self, overrides: &[(&str, &[f64])]) -> Vec<f64> {
        let mut v: Vec<f64> =
            self.params.iter().flat_map(|p| p.default.map_or_else(|| vec![0.0; p.kind.width()], |d| d.to_vec())).collect();
        for (k, x) in overrides {
            let (at, p) = self.offset(k).unwrap_or_else(|| panic!("{}: no key {k}", self.name));
            assert_eq!(x.len(), p.kind.width(), "{}.{k}", self.name);
            v[at..at + x.len()].copy_from_slice(x);
        }
        v
    }
    /// Its f64 CPU twin as a function: every built-in model has one, a BRDF Explorer file none;
    /// a measured table's twin reads its table (`Instance::eval` calls it), so it has none here.
    pub fn twin(&self) -> Option<Twin> {
        match &self.body {
            Body::Builtin(b) => Some(b.twin),
            Body::File(_) | Body::Measured(_) => None,
        }
    }
    /// The unit's parts of a built-in model. For the registry's own list (`MODELS`), whose
    /// entries are all built-in; code that treats kinds differently matches `body` instead.
    pub fn builtin(&self) -> Option<&Builtin> {
        match &self.body {
            Body::Builtin(b) => Some(b),
            Body::File(_) | Body::Measured(_) => None,
        }
    }
    /// Its importance sampler: built-in BRDFs have one; shading models and files none.
    pub fn sampler(&self) -> Option<&Sampler> {
        self.builtin().and_then(|b| b.sampler.as_ref())
    }
    /// A user's code (a BRDF Explorer file): confined, always specialised (no interpreter
    /// record), its cost unknown, its f32 functions the `--f32-math` library's.
    pub fn is_user_code(&self) -> bool {
        match self.body {
            Body::File(_) => true,
            Body::Builtin(_) | Body::Measured(_) => false,
        }
    }
    /// Has an f64 CPU twin (`twin`).
    pub fn has_cpu_twin(&self) -> bool {
        match self.body {
            Body::Measured(_) => true,
            Body::Builtin(_) | Body::File(_) => self.twin().is_some(),
        }
    }
    pub fn keys(&self) -> Vec<&'static str> {
        self.params.iter().map(|p| p.key).collect()
    }
}

/// A model with its values: one BRDF entry or one renderer's parameters.
#[derive(Clone, Debug)]
pub struct Instance {
    pub model: &'static Model,
    /// Declaration order, `Kind::width` values each.
    pub values: Vec<f64>,
}

impl PartialEq for Instance {
    fn eq(&self, o: &Instance) -> bool {
        std::ptr::eq(self.model, o.model) && self.values == o.values
    }
}

impl Instance {
    pub fn new(model: &'static Model, values: Vec<f64>) -> Instance {
        debug_assert_eq!(values.len(), model.width(), "{}", model.name);
        Instance { model, values }
    }
    /// The model's defaults with `overrides` (see Model::values_with).
    pub fn with(model: &'static Model, overrides: &[(&str, &[f64])]) -> Instance {
        Instance::new(model, model.values_with(overrides))
    }
    /// The f64 twin's value; NaN for a model without one (`Model::twin`), which no comparison
    /// passes: callers choose a reference by `cpu::reference_for` first.
    pub fn eval(&self, lit: &Lit, g: &Geometry) -> DVec3 {
        if let Body::Measured(m) = self.model.body {
            return m.eval(&self.values, g);
        }
        match self.model.twin() {
            Some(twin) => twin(&self.values, lit, g),
            None => DVec3::splat(f64::NAN),
        }
    }
    /// A label for reports: the model name, with a structural choice where it has one
    /// ("oren-nayar" with phi = azimuth is "oren-nayar-azimuth").
    pub fn label(&self) -> String {
        let mut s = self.model.id.to_string();
        let mut at = 0;
        for p in self.model.params {
            if let Kind::Enum(names) = p.kind {
                let i = self.values[at] as usize;
                if i != 0 {
                    s = format!("{s}-{}", names[i]);
                }
            }
            at += p.kind.width();
        }
        s
    }
}

/// A model's packed values as its typed twin struct (`#[repr(C)]` of f64 fields in
/// declaration order; the registry's tests check the sizes).
pub fn cast<T: bytemuck::Pod>(values: &[f64]) -> &T {
    bytemuck::from_bytes(bytemuck::cast_slice(values))
}

/// An instance from a model's typed twin struct (the inverse of `cast`).
pub fn typed<T: bytemuck::Pod>(model: &'static Model, t: T) -> Instance {
    Instance::new(model, bytemuck::cast_slice::<T, f64>(std::slice::from_ref(&t)).to_vec())
}
