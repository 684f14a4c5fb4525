//! The specialised generator: a scene's shader with only the models and BRDF terms it uses, its
//! light count and values folded in; and the GLSL pieces every generator shares (the header,
//! the includes, the scene constants).
use super::generic::generate_generic;
use super::options::{bounded_cost, Constants, MathVariant, PassOptions, MAX_CONSTANT_LIGHTS, PLAIN_COS_MIN};
use super::plan::{uniform_bytes, ShaderPlan, UserCode, LIGHT_STRIDE, MIN_UNIFORM_RANGE, SAMPLE_VECS, SPEC_PARAM_BASE};
use super::{F32Math, Precision};
use crate::models::{guards, reflectance, Body, Brdf, Builtin, Convention, Instance, Kind, Shading, MODELS};
use crate::scene::Scene;
use std::collections::BTreeSet;
use std::fmt::Write;

pub(super) struct Gen {
    pub(super) params: Vec<f64>,
    pub(super) used: BTreeSet<&'static str>,
    early_exit: bool,
    /// Some model reads the tangent frame.
    pub(super) frame: bool,
    /// The per-pixel terms of the models called (type, function): declared once before the
    /// lights (`pixel_terms`), passed to every call (`pixel_var`).
    pixels: BTreeSet<(&'static str, &'static str)>,
    precision: Precision,
    /// The wrappers of BRDF Explorer files (after the scene constants).
    pub(super) snippets: String,
    explorers: usize,
    /// The files' user regions (before everything of the pass) and what to check of them.
    pub(super) regions: String,
    pub(super) user_code: Vec<UserCode>,
    pub(super) f32_math: F32Math,
    /// The regions of f32 samples the calls read (measured tables, compensation tables): each
    /// a region of the params buffer after the named values (`append_tables`), never
    /// constants; one per distinct slice.
    pub(super) tables: Vec<&'static [f32]>,
}

impl Gen {
    pub(super) fn new(early_exit: bool, precision: Precision) -> Gen {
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
            tables: Vec::new(),
        }
    }
}

/// `K{i}`, the name of scene constant i in the generated code.
fn k(i: usize) -> String {
    format!("K{i}")
}
pub(super) fn c3(o: usize) -> String {
    format!("CVEC3(K{o}, K{}, K{})", o + 1, o + 2)
}
fn g3(o: usize) -> String {
    format!("GEOM_VEC3(K{o}, K{}, K{})", o + 1, o + 2)
}

impl Gen {
    /// Appends values to the parameter block and returns the offset of the first.
    pub(super) fn push(&mut self, v: &[f64]) -> usize {
        let at = self.params.len();
        self.params.extend_from_slice(v);
        at
    }
    pub(super) fn push3(&mut self, v: glam::DVec3) -> usize {
        self.push(&v.to_array())
    }

    /// The call of one model's GLSL function with its values as scene constants (structural
    /// values as literals), then `tail` (the geometry, and a renderer's light).
    fn call(&mut self, i: &Instance, tail: &str) -> String {
        match &i.model.body {
            Body::Builtin(b) => self.call_builtin(i, b, tail),
            Body::File(file) => self.call_file(i, file),
            Body::Measured(m) => self.call_measured(i, m),
        }
    }

    /// A measured table's call: its region of the params buffer (TABLE_BASE_k, defined by
    /// `append_tables`) and the lookup as a literal.
    fn call_measured(&mut self, i: &Instance, m: &'static crate::models::measured::Measured) -> String {
        self.frame = true;
        if self.used.insert(crate::models::measured::model::GLSL.0) {
            let _ = writeln!(self.snippets, "#include \"{}\"", crate::models::measured::model::GLSL.0);
        }
        let k = self.region(&m.device);
        format!("measured_eval(TABLE_BASE_{k}, {}, g)", i.values[0] as i32)
    }

    /// The index of the region holding `samples` (added on first use).
    fn region(&mut self, samples: &'static [f32]) -> usize {
        let same = |t: &&[f32]| std::ptr::eq(t.as_ptr(), samples.as_ptr()) && t.len() == samples.len();
        self.tables.iter().position(same).unwrap_or_else(|| {
            self.tables.push(samples);
            self.tables.len() - 1
        })
    }

    /// Appends the regions' samples to the params after every named value (so that no
    /// constant names them) and defines where each starts.
    pub(super) fn append_tables(&mut self, src: &mut String) {
        for (k, t) in self.tables.iter().enumerate() {
            let _ = writeln!(src, "#define TABLE_BASE_{k} {}u", self.params.len());
            self.params.extend(t.iter().map(|&v| v as f64));
        }
    }

    /// A BRDF Explorer file's call: its wrapper over the confined user code.
    fn call_file(&mut self, i: &Instance, file: &'static crate::models::brdf_file::file::BrdfFile) -> String {
        // Every value a scene constant (bools too: the file reads them as expressions).
        let first = self.push(&i.values);
        let name = format!("explorer{}", self.explorers);
        self.explorers += 1;
        self.frame = true;
        self.add_user_code(file);
        self.snippets.push_str(&crate::models::brdf_file::translate::wrapper(file, &name, first, self.precision));
        format!("{name}(g)")
    }

    fn call_builtin(&mut self, i: &Instance, b: &Builtin, tail: &str) -> String {
        let m = i.model;
        self.used.insert(b.glsl.0);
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
        if let Some(region) = b.region {
            args.push(region(&i.values).map_or_else(|| "0u".to_string(), |t| format!("TABLE_BASE_{}", self.region(t))));
        }
        if let Some(px) = &b.pixel {
            self.pixels.insert((px.ty, px.function));
            args.push(pixel_var(px.function));
        }
        args.push(tail.to_string());
        format!("{}({})", b.function, args.join(", "))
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
    pub(super) fn pixel_terms(&self, n: &str, v: &str, nv: &str) -> String {
        let mut s = String::new();
        for (ty, f) in &self.pixels {
            let _ = writeln!(s, "    {ty} {} = {f}({n}, {v}, {nv});", pixel_var(f));
        }
        s
    }

    pub(super) fn brdf_term(&mut self, b: &Brdf) -> String {
        self.call(b, "g")
    }

    /// The statement that adds one light's contribution of one material to `acc`; the light's
    /// colour and ambient are `lc` and `la`.
    pub(super) fn material(&mut self, s: &Shading) -> String {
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
pub(super) fn declare_constants(src: &mut String, params: &[f64], names: &[usize], mode: Constants, precision: Precision) -> Vec<usize> {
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
pub(super) fn header(precision: Precision, seed: bool, lights: usize, eval: bool, frame: bool, o: &PassOptions, regions: &str) -> String {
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
    let _ = writeln!(src, "#define ENERGY_TABLE_RES_MU {}u", crate::models::energy::table::RES_MU);
    for (k, v) in guards::glsl_defines() {
        let _ = writeln!(src, "#define {k} {v}");
    }
    for f in ["prelude.glsl", "math.glsl", "guards.glsl", "geometry.glsl"] {
        let _ = writeln!(src, "#include \"{f}\"");
    }
    src
}

/// The used model files, in registry order.
pub(super) fn includes(src: &mut String, used: &BTreeSet<&'static str>) {
    let files = std::iter::once(reflectance::GLSL.0).chain(MODELS.iter().filter_map(|m| m.builtin()).map(|b| b.glsl.0));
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

/// `generate` under `o`, bounded by the scene's size (`bounded_cost`): the specialised shader,
/// or the generic one where specialisation is off.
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
    // (also what Constants::Buffer measures).
    let constant_lights = o.constants != Constants::Buffer && scene.lights.len() <= MAX_CONSTANT_LIGHTS;
    let unroll = constant_lights && scene.lights.len() <= o.max_unrolled_lights;
    // Unrolled code reads every value from the uniform binding (within the size every Vulkan
    // device allows); a loop keeps constant arrays.
    let values_uniform = unroll
        && o.uniform_values
        && o.constants == Constants::Spec
        && uniform_bytes(g.params.len(), precision) <= MIN_UNIFORM_RANGE
        && g.tables.is_empty();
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
        uniform_values(&mut src, g.params.len(), precision);
    }
    let spec_params = declare_constants(&mut src, &g.params, &names, o.constants, precision);
    g.append_tables(&mut src);
    src.push_str(&g.snippets);
    let body = material_switch(&cases, o.material_pipelines);
    shade_pixel(&mut src, &g, scene.lights.len(), &body, unroll, constant_lights);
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

/// The specialised shader's `shade_pixel`: the view and the per-pixel terms, then `body` (one
/// light's code for every material) for each light: unrolled, as a loop over constant arrays,
/// or as a loop over the params buffer.
fn shade_pixel(src: &mut String, g: &Gen, lights: usize, body: &str, unroll: bool, constant_lights: bool) {
    src.push_str("\nlayout(constant_id = 1) const uint MATERIAL = 0u;\n");
    src.push_str("\nCVEC3 shade_pixel(uint material, GEOM_VEC3 p, GEOM_VEC3 raw_n) {\n");
    let _ = writeln!(src, "    CVEC3 acc = CVEC3(0);\n    View w = make_view(p, raw_n, {});", g3(0));
    src.push_str(&g.pixel_terms("VEC3(w.n)", "VEC3(w.v)", "REAL(w.nv)"));
    if unroll {
        for i in 0..lights {
            let b = 3 + LIGHT_STRIDE * i;
            let _ = writeln!(src, "    {{ // light {i}\n        Geometry g = make_geometry(w, {});", g3(b));
            let _ = writeln!(src, "        CVEC3 lc = {};\n        CVEC3 la = {};", c3(b + 3), c3(b + 6));
            let _ = writeln!(src, "{body}    }}");
        }
    } else if constant_lights {
        // Constant arrays indexed by the loop counter (Mesa 25 keeps them as constant data).
        let n = lights;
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
}

/// The uniform block holding all `count` values, and K{i} naming each.
fn uniform_values(src: &mut String, count: usize, precision: Precision) {
    // std140 packs an array of vec4 (dvec4) tightly: the params buffer's own layout.
    let vec4 = if precision == Precision::F64 { "dvec4" } else { "vec4" };
    let _ = writeln!(src, "\nlayout(std140, binding = 3) uniform Values {{ {vec4} values_u[{}]; }};", count.div_ceil(4));
    for i in 0..count {
        let _ = writeln!(src, "#define K{i} values_u[{}][{}]", i / 4, i % 4);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pass::shadergen::{generate_eval, EvalTarget};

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
