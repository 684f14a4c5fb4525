//! Per-scene specialisation of the shading compute shader: only the models and BRDF terms the
//! scene uses are included, the light count is a compile-time constant, and each material's
//! parameters are read at offsets fixed in the generated code. Parameter *values* live in a
//! buffer, so editing a colour or roughness reuses the cached SPIR-V.
pub use crate::base::precision::Precision;
use crate::models::{guards, reflectance, Brdf, Convention, Instance, Kind, Role, Shading, MODELS};
pub use crate::pass::math_check_f32::F32Math;
use crate::scene::Scene;
use std::collections::BTreeSet;
use std::fmt::Write;
use std::sync::OnceLock;

/// How the arithmetic is written: the accuracy techniques can be traded for speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, serde::Serialize)]
pub enum MathVariant {
    /// A light's cosine as a plain f32 dot where it is at least PLAIN_COS_MIN, in double-f32
    /// from unnormalized vectors below (near the terminator), pow5 by multiplication (default).
    Accurate,
    /// As accurate, every light's cosine in double-f32 (the default before 2026-12-14).
    ErrorFree,
    /// As accurate, the cosines' numerators from f64 products instead (exact: an f32 times an
    /// f32 fits in an f64; needs shaderFloat64).
    F64Products,
    /// Plain dot products of normalized vectors, pow5 by multiplication.
    Fast,
    /// Plain dot products, pow(x, 5.0) as a library call.
    Library,
}

/// The savings a pass can switch off, each to measure what it buys (`shadelab bench
/// --switches`). `PassOptions::default()` has everything on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct PassOptions {
    /// Only covered pixels are uploaded and get an invocation (off: the whole G-buffer,
    /// background invocations return 0).
    pub compact: bool,
    /// One pipeline per material, pixels binned by material (off: one pipeline, a dynamic
    /// switch on the texel's material id).
    pub material_pipelines: bool,
    /// Per-scene code: only used models and BRDF terms, the light count as a constant,
    /// zero ambient dropped (off: one generic shader that interprets a material table).
    pub specialize: bool,
    /// Skip the BRDF terms of lights behind the surface (off: evaluate, then select 0).
    pub early_exit: bool,
    /// 16-byte texels: f32x3 position + octahedral 2x16-bit normal (the normal's length,
    /// which the seed convention's <L,N> weight uses, is lost: its error is measured).
    pub packed: bool,
    pub math: MathVariant,
    /// How the scene's values reach the specialised shader.
    pub constants: Constants,
    /// Up to this many lights the light loop is unrolled, each light's values folded into its
    /// copy of the code; more lights loop over constant arrays (Constants::Buffer: over the
    /// buffer). Unrolled code shades faster, but lavapipe builds its pipeline more slowly, in
    /// proportion to the light count (bench --switches measures both).
    pub max_unrolled_lights: usize,
    /// With unrolled lights, every value (eye, lights, material parameters) is read from a
    /// uniform buffer instead of specialization constants: the compiled shader then depends
    /// on the scene's structure only, so an edited value reuses it (and its kept driver
    /// binary). lavapipe loads uniform-buffer values once per SIMD group; a light loop keeps
    /// constant arrays.
    pub uniform_values: bool,
    /// The texels are read and the radiance written through buffer device addresses (push
    /// constants) instead of storage-buffer bindings: lavapipe gathers such loads and
    /// scatters such stores, where it reads a storage buffer lane by lane with a bounds
    /// check per component. Only where the device has bufferDeviceAddress.
    pub device_addresses: bool,
    /// The f32 elementary functions BRDF Explorer files call: glsl/math_f32.glsl's, or the
    /// driver's built-ins (`--f32-math driver`).
    pub f32_math: F32Math,
}

impl Default for PassOptions {
    fn default() -> Self {
        PassOptions {
            compact: true,
            material_pipelines: true,
            specialize: true,
            early_exit: true,
            packed: false,
            math: MathVariant::Accurate,
            constants: Constants::Spec,
            max_unrolled_lights: DEFAULT_UNROLLED_LIGHTS,
            uniform_values: true,
            device_addresses: true,
            f32_math: F32Math::Accurate,
        }
    }
}

impl PassOptions {
    /// Per-material pipelines need the compacted, binned list; packed texels carry no
    /// material id and need per-material pipelines.
    pub fn normalized(mut self) -> PassOptions {
        if !self.compact {
            self.material_pipelines = false;
        }
        if !self.material_pipelines {
            self.packed = false;
        }
        if self.packed {
            self.device_addresses = false;
        }
        self
    }
}

/// The shared GLSL files, embedded so that the binary needs no source tree at run time.
const COMMON_GLSL: &[(&str, &str)] = &[
    ("prelude.glsl", include_str!("../../glsl/prelude.glsl")),
    ("math.glsl", include_str!("../../glsl/math.glsl")),
    ("math_f64.glsl", include_str!("../../glsl/math_f64.glsl")),
    ("math_f32.glsl", include_str!("../../glsl/math_f32.glsl")),
    ("guards.glsl", include_str!("../../glsl/guards.glsl")),
    ("geometry.glsl", include_str!("../../glsl/geometry.glsl")),
    ("generic.glsl", include_str!("../../glsl/generic.glsl")),
    ("main.glsl", include_str!("../../glsl/main.glsl")),
    ("eval_main.glsl", include_str!("../../glsl/eval_main.glsl")),
    ("stream_copy.comp", include_str!("../../glsl/stream_copy.comp")),
];

/// Every GLSL file the shaders may include: the shared ones, the reflectance renderer and each
/// model's own (from its declaration).
pub fn glsl_sources() -> &'static [(&'static str, &'static str)] {
    static ALL: OnceLock<Vec<(&'static str, &'static str)>> = OnceLock::new();
    ALL.get_or_init(|| {
        let mut v = COMMON_GLSL.to_vec();
        v.push(reflectance::GLSL);
        v.extend(MODELS.iter().map(|m| m.glsl));
        v
    })
}

/// How the scene's constants (eye, lights, material parameters) reach the specialised shader.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, serde::Serialize)]
pub enum Constants {
    /// Specialization constants (default): the SPIR-V depends only on the scene's structure,
    /// a changed colour or roughness rebuilds a pipeline without recompiling GLSL, and the
    /// driver folds the values into the code as if they were literals.
    Spec,
    /// Literals written into the GLSL source: every value change recompiles.
    Literal,
    /// Read from the params storage buffer by every invocation (the old default).
    Buffer,
}

/// Where a light's plain f32 cosine is at least this, MathVariant::Accurate keeps it: its
/// relative error is then below 4u / PLAIN_COS_MIN = 1.9e-6 (u = 2^-24); below, the cosine is
/// recomputed error-free. On lavapipe 25 this took the heavy pass from 11.6 to 10.4 ms and
/// the 8-light Lambert pass from 6.1 to 5.0 ms (Intel Xeon, 11 interleaved rounds); the
/// heavy scene's largest pixel error stayed 3.4e-7, its one-light variant's rose from 4.3e-7 to
/// 6.9e-7 (bench --switches: "math: error-free cosines everywhere").
pub const PLAIN_COS_MIN: f64 = 0.125;

/// Values per light in the params block: position, colour, ambient (prelude.glsl's
/// LIGHT_STRIDE).
pub const LIGHT_STRIDE: usize = 9;
/// Vectors per point-evaluation sample: V, L, N, X, Y (prelude.glsl's SAMPLE_VECS).
pub const SAMPLE_VECS: usize = 5;
// prelude.glsl's `struct Texel { vec4 pd; vec4 nm; }`.
const _: () = assert!(std::mem::size_of::<crate::scene::gbuffer::Texel>() == 32);

/// maxUniformBufferRange every Vulkan device offers: a larger block of values stays in
/// specialization constants.
const MIN_UNIFORM_RANGE: u64 = 16384;

/// Lights up to this count take their values as constants (unrolled, or in constant arrays);
/// more lights are read from the params buffer in a loop, so that neither the code nor the
/// specialization data grow without bound.
pub const MAX_CONSTANT_LIGHTS: usize = 32;

/// The default of `PassOptions::max_unrolled_lights`. On lavapipe 25 (Intel Xeon, heavy scene
/// of 8 lights, 1080p) unrolling all 8 gives a 9.5-10.3 ms pass against 13.7-14.2 ms for the
/// loop over constant arrays (10.3-11.0 ms with the values in a uniform buffer). Its shader
/// takes ~25 ms longer to build, but with `uniform_values` that is paid once per scene
/// structure: the kept driver binary serves every later render, edited values included.
pub const DEFAULT_UNROLLED_LIGHTS: usize = 8;

/// The first specialization constant_id of the scene constants: K{i} is constant_id
/// SPEC_PARAM_BASE + i (0 is the workgroup size, 1 the material).
pub const SPEC_PARAM_BASE: u32 = 16;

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

fn uniform_bytes(count: usize, precision: Precision) -> u64 {
    (count.div_ceil(4) * 4 * precision.param_bytes()) as u64
}

struct Gen {
    params: Vec<f64>,
    used: BTreeSet<&'static str>,
    early_exit: bool,
    /// Some model reads the tangent frame.
    frame: bool,
    /// The per-pixel terms of the models called (type, function): declared once before the
    /// lights (`pixel_terms`), passed to every call (`pixel_var`).
    pixels: BTreeSet<(&'static str, &'static str)>,
    precision: Precision,
    /// The wrappers of BRDF Explorer files (after the scene constants).
    snippets: String,
    explorers: usize,
    /// The files' user regions (before everything of the pass) and what to check of them.
    regions: String,
    user_code: Vec<UserCode>,
    f32_math: F32Math,
}

impl Gen {
    fn new(early_exit: bool, precision: Precision) -> Gen {
        Gen {
            params: Vec::new(),
            used: BTreeSet::new(),
            early_exit,
            frame: false,
            pixels: BTreeSet::new(),
            precision,
            f32_math: F32Math::Accurate,
            snippets: String::new(),
            explorers: 0,
            regions: String::new(),
            user_code: Vec::new(),
        }
    }
}

/// `K{i}`, the name of scene constant i in the generated code.
fn k(i: usize) -> String {
    format!("K{i}")
}
fn c3(o: usize) -> String {
    format!("CVEC3(K{o}, K{}, K{})", o + 1, o + 2)
}
fn g3(o: usize) -> String {
    format!("GEOM_VEC3(K{o}, K{}, K{})", o + 1, o + 2)
}

impl Gen {
    /// Appends values to the parameter block and returns the offset of the first.
    fn push(&mut self, v: &[f64]) -> usize {
        let at = self.params.len();
        self.params.extend_from_slice(v);
        at
    }
    fn push3(&mut self, v: glam::DVec3) -> usize {
        self.push(&v.to_array())
    }

    /// The call of one model's GLSL function with its values as scene constants (structural
    /// values as literals), then `tail` (the geometry, and a renderer's light).
    fn call(&mut self, i: &Instance, tail: &str) -> String {
        let m = i.model;
        if let Some(file) = m.snippet {
            // Every value a scene constant (bools too: the file reads them as expressions).
            let first = self.push(&i.values);
            let name = format!("explorer{}", self.explorers);
            self.explorers += 1;
            self.frame = true;
            self.add_user_code(file);
            self.snippets.push_str(&crate::models::brdf_file::translate::wrapper(file, &name, first, self.precision));
            return format!("{name}(g)");
        }
        self.used.insert(m.glsl.0);
        self.frame |= m.frame;
        let values = m.gpu_values(&i.values);
        let mut args = Vec::new();
        let mut at = 0;
        for kind in m.gpu_kinds() {
            args.push(match kind {
                Kind::Color => c3(self.push(&values[at..at + 3])),
                Kind::Range => format!("CREAL({})", k(self.push(&values[at..at + 1]))),
                Kind::Shape => format!("REAL({})", k(self.push(&values[at..at + 1]))),
                Kind::Enum(_) | Kind::Bool | Kind::Int => format!("{}", values[at] as i32),
            });
            at += kind.width();
        }
        if let Some(px) = &m.pixel {
            self.pixels.insert((px.ty, px.function));
            args.push(pixel_var(px.function));
        }
        args.push(tail.to_string());
        format!("{}({})", m.function, args.join(", "))
    }

    /// A file's user region, once per shader however many materials use the file.
    fn add_user_code(&mut self, file: &crate::models::brdf_file::file::BrdfFile) {
        use crate::models::brdf_file::translate;
        if self.user_code.iter().any(|u| u.params == translate::param_globals(file) && u.path == file.path) {
            return;
        }
        self.regions.push_str(&translate::region(file, self.precision));
        // Messages (a confinement refusal, a timeout) name the line of the BRDF function.
        let at = file.shader.lines().position(|l| l.contains("BRDF")).map_or(file.shader_line, |k| file.shader_line + k);
        self.user_code.push(UserCode {
            origin: format!("{}:{at}", file.path.display()),
            path: file.path.clone(),
            check: translate::check_module_with(file, self.precision, self.f32_math),
            params: translate::param_globals(file),
        });
    }

    /// The declarations of the per-pixel terms the calls read, from the pixel's N, V and
    /// <V,N> (`n`, `v`, `nv`: GLSL expressions of the working precision's types).
    fn pixel_terms(&self, n: &str, v: &str, nv: &str) -> String {
        let mut s = String::new();
        for (ty, f) in &self.pixels {
            let _ = writeln!(s, "    {ty} {} = {f}({n}, {v}, {nv});", pixel_var(f));
        }
        s
    }

    fn brdf_term(&mut self, b: &Brdf) -> String {
        self.call(b, "g")
    }

    /// The statement that adds one light's contribution of one material to `acc`; the light's
    /// colour and ambient are `lc` and `la`.
    fn material(&mut self, s: &Shading) -> String {
        match s {
            Shading::Model(i) => format!("acc += {};", self.call(i, "lc, la, g")),
            Shading::Brdf { brdfs } => {
                self.used.insert(reflectance::GLSL.0);
                let terms: Vec<String> = brdfs.iter().map(|b| self.brdf_term(b)).collect();
                let sum = terms.join("\n                + ");
                if self.early_exit {
                    format!("if (g.ln > CREAL(0)) acc += reflectance_radiance({sum}, lc, g);")
                } else {
                    format!("acc += g.ln > CREAL(0) ? reflectance_radiance({sum}, lc, g) : CVEC3(0);")
                }
            }
        }
    }
}

/// The variable holding a model's per-pixel terms: `px_cook_torrance` for `cook_torrance_pixel`.
fn pixel_var(function: &str) -> String {
    format!("px_{}", function.trim_end_matches("_pixel"))
}

/// A scene constant as a GLSL literal of the working precision (exact: the shortest decimal
/// that rounds back to the same f32 or f64).
fn literal(v: f64, precision: Precision) -> String {
    if precision == Precision::F64 {
        if v.is_finite() {
            format!("{v:e}lf")
        } else {
            format!("({}1.0lf / 0.0lf)", if v < 0.0 { "-" } else { "" })
        }
    } else {
        let f = v as f32;
        if f.is_finite() {
            format!("{f:e}")
        } else {
            format!("uintBitsToFloat({:#x}u)", f.to_bits())
        }
    }
}

/// Declares K{i} for the indices in `names` the way `mode` hands them over; returns the
/// indices that become specialization constants.
fn declare_constants(src: &mut String, params: &[f64], names: &[usize], mode: Constants, precision: Precision) -> Vec<usize> {
    let ty = if precision == Precision::F64 { "double" } else { "float" };
    let zero = if precision == Precision::F64 { "0.0lf" } else { "0.0" };
    src.push_str("\n// Scene constants (shadergen::Constants).\n");
    for &i in names {
        let _ = match mode {
            Constants::Spec => writeln!(src, "layout(constant_id = {}) const {ty} K{i} = {zero};", SPEC_PARAM_BASE as usize + i),
            Constants::Literal => writeln!(src, "const {ty} K{i} = {};", literal(params[i], precision)),
            Constants::Buffer => writeln!(src, "#define K{i} prm[{i}u]"),
        };
    }
    if mode == Constants::Spec {
        names.to_vec()
    } else {
        Vec::new()
    }
}

/// Version, precision, the user regions of BRDF Explorer files (`regions`: first, before any
/// resource or macro of the pass, see explorer::translate), then convention, light count, pass
/// options and guard defines, the common includes.
fn header(precision: Precision, seed: bool, lights: usize, eval: bool, frame: bool, o: &PassOptions, regions: &str) -> String {
    // Device addresses are never on with user code (bounded_cost), so the text before the
    // regions is exactly what their confinement check compiled.
    assert!(regions.is_empty() || !o.device_addresses, "user code in a pass with device addresses");
    let mut src = crate::models::brdf_file::translate::confined_prefix(precision, !regions.is_empty(), o.f32_math);
    src.push_str(regions);
    if o.device_addresses {
        src.push_str("#extension GL_EXT_buffer_reference : require\n");
    }
    for p in Precision::ALL {
        let _ = writeln!(src, "#define PRECISION_{} {}", p.name().to_uppercase(), (p == precision) as i32);
    }
    let _ = writeln!(src, "#define SEED {}", seed as i32);
    let _ = writeln!(src, "#define LIGHT_COUNT {lights}");
    let _ = writeln!(src, "#define EVAL_ENTRY {}", eval as i32);
    let _ = writeln!(src, "#define TANGENT_FRAME {}", frame as i32);
    let _ = writeln!(src, "#define COMPACT {}", o.compact as i32);
    let _ = writeln!(src, "#define MATERIAL_PIPELINES {}", o.material_pipelines as i32);
    let _ = writeln!(src, "#define EARLY_EXIT {}", o.early_exit as i32);
    let _ = writeln!(src, "#define PACKED {}", o.packed as i32);
    let _ = writeln!(src, "#define DEVICE_ADDRESS {}", o.device_addresses as i32);
    let accurate = matches!(o.math, MathVariant::Accurate | MathVariant::ErrorFree | MathVariant::F64Products);
    let _ = writeln!(src, "#define ACCURATE_COSINES {}", accurate as i32);
    let _ = writeln!(src, "#define PLAIN_COSINES_FIRST {}", (o.math == MathVariant::Accurate) as i32);
    let _ = writeln!(src, "#define PLAIN_COS_MIN {PLAIN_COS_MIN:?}");
    let _ = writeln!(src, "#define COSINES_F64_PRODUCTS {}", (o.math == MathVariant::F64Products) as i32);
    let _ = writeln!(src, "#define POW5_LIBRARY {}", (o.math == MathVariant::Library) as i32);
    // The generic shader reads the light count from the params block (offset 3).
    let _ = writeln!(src, "#define LIGHT_BASE {}u", if o.specialize { 3 } else { 4 });
    let _ = writeln!(src, "#define LIGHT_STRIDE {LIGHT_STRIDE}u\n#define SAMPLE_VECS {SAMPLE_VECS}u");
    for (k, v) in guards::glsl_defines() {
        let _ = writeln!(src, "#define {k} {v}");
    }
    for f in ["prelude.glsl", "math.glsl", "guards.glsl", "geometry.glsl"] {
        let _ = writeln!(src, "#include \"{f}\"");
    }
    src
}

/// Above these sizes the per-scene code would cost more to build than it saves: a material
/// pipeline each for hundreds of materials (55 s for 300 on lavapipe), or one specialised term
/// per BRDF for hundreds of BRDFs (4 s for 200, minutes for 800). There the pass falls back to
/// one pipeline with a switch on the material, or to the generic interpreting shader, so that
/// build time stays linear in the scene and small.
pub const MAX_MATERIAL_PIPELINES: usize = 16;
pub const MAX_SPECIALISED_TERMS: usize = 64;

/// The options a scene of this size gets (see MAX_MATERIAL_PIPELINES).
pub fn bounded_cost(scene: &Scene, mut o: PassOptions) -> PassOptions {
    let used = used_materials(scene);
    let terms: usize = used.iter().map(|&m| scene.materials[m].shading.instances().len()).sum();
    if used.len() > MAX_MATERIAL_PIPELINES {
        o.material_pipelines = false;
    }
    // Unrolled lights repeat every term once per light; a light loop holds each term once,
    // so too many copies fall back to the loop first.
    if terms * scene.lights.len() > MAX_SPECIALISED_TERMS {
        o.max_unrolled_lights = o.max_unrolled_lights.min(scene.lights.len().saturating_sub(1));
    }
    if terms > MAX_SPECIALISED_TERMS {
        o.specialize = false;
    }
    // BRDF Explorer files exist only as per-scene code: the generic interpreter knows the
    // registry's models (and its material table holds every material, used or not), so a
    // scene with one is specialised even where the caller switched that off.
    // User code never runs beside device addresses: robust buffer access (where the device
    // has it) then bounds every access of the pass, and no pointer into memory is in scope.
    if scene.materials.iter().any(|m| m.shading.instances().iter().any(|i| i.model.snippet.is_some())) {
        o.specialize = true;
        o.device_addresses = false;
    }
    o.normalized()
}

/// The used model files, in registry order.
fn includes(src: &mut String, used: &BTreeSet<&'static str>) {
    let files = std::iter::once(reflectance::GLSL.0).chain(MODELS.iter().map(|m| m.glsl.0));
    for f in files.filter(|f| used.contains(f)) {
        let _ = writeln!(src, "#include \"{f}\"");
    }
}

/// The materials some object uses: only they get code (and pipelines).
pub fn used_materials(scene: &Scene) -> BTreeSet<usize> {
    scene.objects.iter().map(|o| o.material).collect()
}

/// Generates the compute shader that shades `scene`'s G-buffer at `precision`.
pub fn generate(scene: &Scene, precision: Precision) -> ShaderPlan {
    generate_with(scene, precision, &PassOptions::default())
}

pub fn generate_with(scene: &Scene, precision: Precision, o: &PassOptions) -> ShaderPlan {
    let o = bounded_cost(scene, o.normalized());
    if !o.specialize {
        return generate_generic(scene, precision, &o);
    }
    let mut g = Gen::new(o.early_exit, precision);
    g.f32_math = o.f32_math;
    g.push3(scene.camera.eye);
    for l in &scene.lights {
        g.push3(l.position);
        g.push3(l.color);
        g.push3(l.ambient);
    }
    let lights_end = g.params.len();
    // Only materials that some object uses get code.
    let used = used_materials(scene);
    let cases: Vec<(usize, String)> = used.iter().map(|&m| (m, g.material(&scene.materials[m].shading))).collect();
    // Unrolled lights take their values as constants; many lights stay a loop over the buffer
    // (the old way, also what Constants::Buffer measures).
    let constant_lights = o.constants != Constants::Buffer && scene.lights.len() <= MAX_CONSTANT_LIGHTS;
    let unroll = constant_lights && scene.lights.len() <= o.max_unrolled_lights;
    // Unrolled code reads every value from the uniform binding (within the size every Vulkan
    // device allows); a loop keeps constant arrays.
    let values_uniform =
        unroll && o.uniform_values && o.constants == Constants::Spec && uniform_bytes(g.params.len(), precision) <= MIN_UNIFORM_RANGE;
    let names: Vec<usize> = if values_uniform {
        Vec::new()
    } else {
        (0..g.params.len()).filter(|&i| constant_lights || !(3..lights_end).contains(&i)).collect()
    };

    let mut src = header(precision, scene.convention == Convention::Seed, scene.lights.len(), false, g.frame, &o, &g.regions);
    // Zero ambient dropped: Phong's ambient term is compiled out when no light has one.
    let ambient = scene.lights.iter().any(|l| l.ambient != glam::DVec3::ZERO);
    let _ = writeln!(src, "#define PHONG_AMBIENT {}", ambient as i32);
    includes(&mut src, &g.used);
    if values_uniform {
        // std140 packs an array of vec4 (dvec4) tightly: the params buffer's own layout.
        let vec4 = if precision == Precision::F64 { "dvec4" } else { "vec4" };
        let _ = writeln!(src, "\nlayout(std140, binding = 3) uniform Values {{ {vec4} values_u[{}]; }};", g.params.len().div_ceil(4));
        for i in 0..g.params.len() {
            let _ = writeln!(src, "#define K{i} values_u[{}][{}]", i / 4, i % 4);
        }
    }
    let spec_params = declare_constants(&mut src, &g.params, &names, o.constants, precision);
    src.push_str(&g.snippets);
    src.push_str("\nlayout(constant_id = 1) const uint MATERIAL = 0u;\n");
    src.push_str("\nCVEC3 shade_pixel(uint material, GEOM_VEC3 p, GEOM_VEC3 raw_n) {\n");
    let _ = writeln!(src, "    CVEC3 acc = CVEC3(0);\n    View w = make_view(p, raw_n, {});", g3(0));
    src.push_str(&g.pixel_terms("VEC3(w.n)", "VEC3(w.v)", "REAL(w.nv)"));
    let body = material_switch(&cases, o.material_pipelines);
    if unroll {
        for i in 0..scene.lights.len() {
            let b = 3 + LIGHT_STRIDE * i;
            let _ = writeln!(src, "    {{ // light {i}\n        Geometry g = make_geometry(w, {});", g3(b));
            let _ = writeln!(src, "        CVEC3 lc = {};\n        CVEC3 la = {};", c3(b + 3), c3(b + 6));
            let _ = writeln!(src, "{body}    }}");
        }
    } else if constant_lights {
        // Constant arrays indexed by the loop counter (Mesa 25 keeps them as constant data).
        let n = scene.lights.len();
        let arr = |ty: &str, name: &str, at: usize, f: fn(usize) -> String| {
            let items: Vec<String> = (0..n).map(|i| f(at + LIGHT_STRIDE * i)).collect();
            format!("    const {ty} {name}[{n}] = {ty}[]({});", items.join(", "))
        };
        let _ = writeln!(src, "{}\n{}\n{}", arr("GEOM_VEC3", "LP", 3, g3), arr("CVEC3", "LC", 6, c3), arr("CVEC3", "LA", 9, c3));
        src.push_str("    for (int i = 0; i < LIGHT_COUNT; ++i) {\n");
        src.push_str("        Geometry g = make_geometry(w, LP[i]);\n");
        src.push_str("        CVEC3 lc = LC[i];\n        CVEC3 la = LA[i];\n");
        let _ = writeln!(src, "{body}    }}");
    } else {
        src.push_str("    for (int i = 0; i < LIGHT_COUNT; ++i) {\n");
        src.push_str("        Geometry g = make_geometry(w, light_position(i));\n");
        src.push_str("        CVEC3 lc = light_color(i);\n        CVEC3 la = light_ambient(i);\n");
        let _ = writeln!(src, "{body}    }}");
    }
    src.push_str("    return acc;\n}\n\n#include \"main.glsl\"\n");
    ShaderPlan {
        source: src,
        params: g.params,
        spec_params,
        models: g.used.into_iter().collect(),
        materials: if o.material_pipelines { used.into_iter().collect() } else { vec![0] },
        options: o,
        values_uniform,
        user_code: g.user_code,
    }
}

/// The code of one light for every material: one statement, or a switch on the material.
fn material_switch(cases: &[(usize, String)], material_pipelines: bool) -> String {
    let mut s = String::new();
    if cases.len() == 1 {
        let _ = writeln!(s, "        {}", cases[0].1);
        return s;
    }
    // MATERIAL is a specialisation constant: each material's pixels run in a pipeline of
    // their own, the driver folds the switch away, and SIMD lanes never execute the
    // other materials' code (lavapipe runs every case of a divergent switch).
    s.push_str(if material_pipelines { "        switch (MATERIAL) {\n" } else { "        switch (material) {\n" });
    for (m, code) in cases {
        let _ = writeln!(s, "        case {m}u:\n            {code}\n            break;");
    }
    s.push_str("        default:\n            break;\n        }\n");
    s
}

/// The shader without per-scene specialisation: every model compiled in, the light count and
/// the materials read from the params block and interpreted at run time. A material record is
/// its model's code (its index in MODELS) and the model's GPU values; a `brdf` material is
/// BRDF_SHADING_CODE, the count, then one record of RECORD_STRIDE values per BRDF.
fn generate_generic(scene: &Scene, precision: Precision, o: &PassOptions) -> ShaderPlan {
    let mut p: Vec<f64> = scene.camera.eye.to_array().to_vec();
    p.push(scene.lights.len() as f64);
    for l in &scene.lights {
        p.extend(l.position.to_array());
        p.extend(l.color.to_array());
        p.extend(l.ambient.to_array());
    }
    let stride = record_stride();
    let table = p.len();
    p.extend(std::iter::repeat_n(0.0, scene.materials.len()));
    for (m, mat) in scene.materials.iter().enumerate() {
        p[table + m] = p.len() as f64;
        match &mat.shading {
            Shading::Model(i) => p.extend(record(i)),
            Shading::Brdf { brdfs } => {
                p.extend([BRDF_SHADING_CODE as f64, brdfs.len() as f64]);
                for b in brdfs {
                    let mut r = record(b);
                    r.resize(stride, 0.0);
                    p.extend(r);
                }
            }
        }
    }
    let frame = MODELS.iter().any(|m| m.frame);
    let mut src = header(precision, scene.convention == Convention::Seed, scene.lights.len(), false, frame, o, "");
    src.push_str("#define PHONG_AMBIENT 1\n");
    let all: BTreeSet<&'static str> = glsl_sources().iter().map(|f| f.0).collect();
    includes(&mut src, &all);
    let _ =
        writeln!(src, "#define MATERIAL_TABLE {table}u\n#define RECORD_STRIDE {stride}u\n#define BRDF_SHADING_CODE {BRDF_SHADING_CODE}");
    src.push_str(&interpreter());
    src.push_str("#include \"generic.glsl\"\n#include \"main.glsl\"\n");
    let used = used_materials(scene);
    let materials = if o.material_pipelines { used.into_iter().collect() } else { vec![0] };
    let models = MODELS.iter().map(|m| m.glsl.0).collect();
    ShaderPlan {
        source: src,
        params: p,
        spec_params: Vec::new(),
        models,
        materials,
        options: *o,
        values_uniform: false,
        user_code: Vec::new(),
    }
}

/// The code of a `brdf` material in the generic shader's records (after every model's).
const BRDF_SHADING_CODE: usize = 1000;

/// Values of one BRDF record: the code and the widest model's GPU values.
fn record_stride() -> usize {
    1 + MODELS.iter().filter(|m| m.role == Role::Brdf).map(|m| m.gpu_kinds().iter().map(|k| k.width()).sum::<usize>()).max().unwrap_or(0)
}

fn record(i: &Instance) -> Vec<f64> {
    let code = MODELS.iter().position(|m| std::ptr::eq(*m, i.model)).expect("a registered model");
    std::iter::once(code as f64).chain(i.model.gpu_values(&i.values)).collect()
}

/// The generic shader's dispatch on record codes: `brdf_record(b, g)` and
/// `model_record(o, i, g)`, each model's call with its values read from the record.
fn interpreter() -> String {
    let args = |m: &crate::models::Model, base: &str| -> String {
        let mut at = 1;
        let mut v = Vec::new();
        for kind in m.gpu_kinds() {
            v.push(match kind {
                Kind::Color => format!("C3({base} + {at}u)"),
                Kind::Range => format!("C({base} + {at}u)"),
                Kind::Shape => format!("P({base} + {at}u)"),
                Kind::Enum(_) | Kind::Bool | Kind::Int => format!("int(prm[{base} + {at}u])"),
            });
            at += kind.width();
        }
        // Per-pixel terms computed at the call: the interpreter hoists nothing.
        if let Some(px) = &m.pixel {
            v.push(format!("{}(g.n, g.v, g.nv)", px.function));
        }
        v.join(", ")
    };
    let mut s = String::from("\n// Generated from the model registry (shadergen::interpreter).\nCVEC3 brdf_record(uint b, Geometry g) {\n    int code = int(prm[b]);\n");
    for (c, m) in MODELS.iter().enumerate().filter(|(_, m)| m.role == Role::Brdf) {
        let _ = writeln!(s, "    if (code == {c}) return {}({}, g);", m.function, args(m, "b"));
    }
    s.push_str("    return CVEC3(0);\n}\n\nCVEC3 model_record(uint o, int i, Geometry g) {\n    int code = int(prm[o]);\n");
    for (c, m) in MODELS.iter().enumerate().filter(|(_, m)| m.role == Role::Shading) {
        let _ = writeln!(s, "    if (code == {c}) return {}({}, light_color(i), light_ambient(i), g);", m.function, args(m, "o"));
    }
    s.push_str("    return CVEC3(0);\n}\n");
    s
}

/// The copy-only roof of a shading pass: the same entry point, bindings, texel loads and
/// radiance stores as a scene's shader, and no shading (position + normal are written back).
/// `bench` reports each pass against it.
pub fn generate_copy(precision: Precision, device_addresses: bool) -> ShaderPlan {
    let o = PassOptions { device_addresses, ..PassOptions::default() };
    let mut src = header(precision, false, 0, false, false, &o, "");
    src.push_str("#define PHONG_AMBIENT 0\nlayout(constant_id = 1) const uint MATERIAL = 0u;\n");
    src.push_str("CVEC3 shade_pixel(uint material, GEOM_VEC3 p, GEOM_VEC3 raw_n) { return CVEC3(p + raw_n); }\n");
    src.push_str("#include \"main.glsl\"\n");
    ShaderPlan {
        source: src,
        params: vec![0.0],
        spec_params: Vec::new(),
        models: Vec::new(),
        materials: vec![0],
        options: o,
        values_uniform: false,
        user_code: Vec::new(),
    }
}

/// What a point evaluation computes at each (V, L, N).
#[derive(Clone, Debug)]
pub enum EvalTarget {
    /// getRadiance of one BRDF (no cosine, no light colour).
    Brdf(Brdf),
    /// One material lit by one light of this colour and ambient (the renderers' output).
    Material { shading: Shading, color: glam::DVec3, ambient: glam::DVec3 },
}

/// Generates the point-evaluation shader of `target`: one result per (V, L, N) sample.
pub fn generate_eval(target: &EvalTarget, precision: Precision) -> ShaderPlan {
    generate_eval_with(target, precision, F32Math::Accurate)
}

/// `generate_eval` with BRDF Explorer files calling `f32_math`'s functions at f32.
pub fn generate_eval_with(target: &EvalTarget, precision: Precision, f32_math: F32Math) -> ShaderPlan {
    let mut g = Gen::new(true, precision);
    g.f32_math = f32_math;
    let body = match target {
        EvalTarget::Brdf(b) => format!("    return {};", g.brdf_term(b)),
        EvalTarget::Material { shading, color, ambient } => {
            // The layout of a scene with one light: eye, position (unused here), colour, ambient.
            g.push(&[0.0; 6]);
            g.push3(*color);
            g.push3(*ambient);
            let code = g.material(shading);
            format!("    CVEC3 acc = CVEC3(0);\n    CVEC3 lc = {};\n    CVEC3 la = {};\n    {code}\n    return acc;", c3(6), c3(9))
        }
    };
    let o = PassOptions { device_addresses: false, f32_math, ..PassOptions::default() };
    let mut src = header(precision, false, 1, true, g.frame, &o, &g.regions);
    src.push_str("#define PHONG_AMBIENT 1\n");
    includes(&mut src, &g.used);
    let names: Vec<usize> = (0..g.params.len()).collect();
    let spec_params = declare_constants(&mut src, &g.params, &names, o.constants, precision);
    src.push_str(&g.snippets);
    let px = g.pixel_terms("g.n", "g.v", "g.nv");
    let _ = write!(src, "\nCVEC3 eval_target(Geometry g) {{\n{px}{body}\n}}\n\n#include \"eval_main.glsl\"\n");
    ShaderPlan {
        source: src,
        params: g.params,
        spec_params,
        models: g.used.into_iter().collect(),
        materials: vec![0],
        options: o,
        values_uniform: false,
        user_code: g.user_code,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn heavy() -> Scene {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/heavy.toml");
        Scene::load(&path).expect("the heavy scene")
    }

    #[test]
    fn per_pixel_terms_are_computed_once_before_the_lights_and_passed_to_every_call() {
        let scene = heavy();
        assert_eq!(scene.lights.len(), 8);
        let src = generate(&scene, Precision::F32).source;
        let first_light = src.find("// light 0").expect("unrolled lights");
        for (f, var) in [("cook_torrance_pixel(", "px_cook_torrance, g)"), ("oren_nayar_pixel(", "px_oren_nayar, g)")] {
            let calls: Vec<usize> = src.match_indices(&format!("= {f}")).map(|(i, _)| i).collect();
            assert_eq!(calls.len(), 1, "{f} once per shader");
            assert!(calls[0] < first_light, "{f} before the lights");
            assert_eq!(src.matches(var).count(), 8, "{var} in each light's call");
        }
        // The generic interpreter computes them at its calls; point evaluations once each.
        let generic = generate_with(&scene, Precision::F32, &PassOptions { specialize: false, ..Default::default() }).source;
        assert!(generic.contains("cook_torrance_pixel(g.n, g.v, g.nv), g)"));
        let ct = scene.materials.iter().flat_map(|m| m.shading.instances()).find(|i| i.model.id == "cook-torrance").unwrap();
        let eval = generate_eval(&EvalTarget::Brdf(ct.clone()), Precision::F64).source;
        assert_eq!(eval.matches("= cook_torrance_pixel(g.n, g.v, g.nv);").count(), 1);
    }
}
