//! Unit tests: the exact rewritten text of each rule, the refusals with their lines, the
//! compile budget on hostile input, and the f16 integer cases compiled (values checked by
//! glslang's constant folding).

use super::compile_tests::{compile, shader};
use super::{translate, ParamType, Precision, SourceError};

const PARAMS: [(&str, ParamType); 3] = [("rough", ParamType::Float), ("c", ParamType::Color), ("on", ParamType::Bool)];
const BRDF: &str = "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return L; }";

fn tr(src: &str, p: Precision) -> Result<String, SourceError> {
    translate(src, &PARAMS, "P", p)
}

/// `code` (lines before a trivial BRDF) translated, without that BRDF's line.
fn head(code: &str, p: Precision) -> String {
    let out = tr(&format!("{code}\n{BRDF}"), p).unwrap_or_else(|e| panic!("{e}\n{code}"));
    let lines: Vec<&str> = out.lines().collect();
    lines[..lines.len() - 1].join("\n")
}

/// The error of `code` (placed before a trivial BRDF).
fn refused(code: &str) -> SourceError {
    match tr(&format!("{code}\n{BRDF}"), Precision::F32) {
        Err(e) => e,
        Ok(out) => panic!("accepted:\n{code}\n->\n{out}"),
    }
}

fn assert_refused(code: &str, line: usize, words: &str) {
    let e = refused(code);
    assert_eq!(e.line, line, "{code}: {e}");
    assert!(e.message.contains(words), "{code}: `{}` lacks `{words}`", e.message);
}

#[test]
fn preprocessor_directives_are_refused_with_their_line() {
    assert_refused("#define K 2.0", 1, "preprocessor directives are not accepted in a .brdf shader; write a function or a const instead");
    assert_refused("const float a = 1.0;\n  #if 1\n#endif", 2, "preprocessor");
    assert_refused("const float a = 1.0; # pragma x", 1, "preprocessor");
    // In comments a `#` is just text.
    assert!(tr(&format!("// #define K\n/* #if\n#endif */\n{BRDF}"), Precision::F32).is_ok());
}

#[test]
fn the_compile_budget_is_checked_before_parsing() {
    // 100,000 nested parentheses: a clear error, no stack overflow.
    let deep = format!("const float a = {}1.0{};", "(".repeat(100_000), ")".repeat(100_000));
    let e = translate(&deep, &[], "P", Precision::F32).unwrap_err();
    assert!(e.message.contains("64 KiB"), "{e}");
    let deep = format!("const float a = {}1.0{};\n{BRDF}", "(".repeat(20_000), ")".repeat(20_000));
    let e = translate(&deep, &[], "P", Precision::F32).unwrap_err();
    assert!(e.message.contains("nesting deeper than 64"), "{e}");
    assert_eq!((e.line, e.col), (1, 16 + 65));
    let braces = format!("void f() {}{}\n{BRDF}", "{".repeat(100), "}".repeat(100));
    assert!(refused(&braces).message.contains("nesting deeper than 64"));
    let lines = format!("{}{BRDF}", "\n".repeat(2000));
    let e = translate(&lines, &[], "P", Precision::F32).unwrap_err();
    assert!(e.message.contains("at most 2000"), "{e}");
    let long = format!("const float a = {}1.0;\n{BRDF}", "1.0+".repeat(2000));
    let e = translate(&long, &[], "P", Precision::F32).unwrap_err();
    assert!(e.message.contains("more than 1024 tokens"), "{e}");
    // 64 nested parentheses are within the budget.
    let ok = format!("const float a = {}1.0{};\n{BRDF}", "(".repeat(63), ")".repeat(63));
    assert!(translate(&ok, &[], "P", Precision::F16).is_ok());
}

#[test]
fn deep_trees_within_the_budget_do_not_overflow_the_stack() {
    // Nesting that no bracket shows, as dense as 64 KiB allows: an else-if chain 5,900 deep;
    // unbraced loops (their headers count in one statement's tokens) and `do` chains.
    let chain = format!("float f(float a) {{ if(a>0); {} return a; }}\n{BRDF}", "else if(a);".repeat(5900));
    assert!(chain.len() < 64 * 1024, "{}", chain.len());
    for p in [Precision::F16, Precision::F64] {
        assert!(translate(&chain, &[], "P", p).is_ok());
    }
    let loops = format!("void f() {{ int i; {} i = 1; }}\n{BRDF}", "for(;;)".repeat(9200));
    let e = translate(&loops, &[], "P", Precision::F16).unwrap_err();
    assert!(e.message.contains("more than 1024 tokens"), "{e}");
    let dos = format!("void f() {{ int i; {} i = 1; {} }}\n{BRDF}", "do ".repeat(4000), "while(i>0);".repeat(4000));
    let e = translate(&dos, &[], "P", Precision::F16).unwrap_err();
    assert!(e.message.contains("more than 1024 tokens"), "{e}");
}

#[test]
fn syntax_errors_carry_line_and_column() {
    let e = tr("const float a = 1.0;\nfloat f() {\n  return 1 +;\n}", Precision::F32).unwrap_err();
    assert_eq!((e.line, e.col), (3, 13), "{e}");
    assert!(e.message.starts_with("syntax error: unexpected `;`"), "{e}");
    assert!(e.message.len() < 120, "the long list of expected tokens is dropped: {e}");
}

#[test]
fn file_scope_is_confined() {
    let fs = "at file scope a .brdf shader may only define functions";
    assert_refused("const float a = 1.0;\n\nuniform float u;", 3, "`uniform` variable `u` is not accepted");
    assert_refused("\n\nfloat g;", 3, "global `g` needs an initializer");
    assert_refused("\n\nconst float k;", 3, "const `k` needs an initializer");
    assert_refused("\n\nbuffer B { float x; };", 3, "interface block `B` is not accepted");
    assert_refused("\n\nuniform U { float x; } u;", 3, "interface block `U`");
    assert_refused("\n\nshared float s;", 3, "`shared` variable `s`");
    assert_refused("\n\nin vec3 v;", 3, "`in` variable `v`");
    assert_refused("\n\nout vec3 o;", 3, "`out` variable `o`");
    assert_refused("\n\nlayout(local_size_x = 1) in;", 3, fs);
    assert_refused("\n\nlayout(std430) const float x = 1.0;", 3, "variable `x` is not accepted");
    assert_refused("\n\ninvariant P_x;", 3, "`invariant` is not accepted");
    assert_refused("\n\nstruct S { float x; } s;", 3, "global `s` needs an initializer");
    assert_refused("\n\nconst float a = 1.0, b;", 3, "const `b` needs an initializer");
}

#[test]
fn what_a_function_may_do_is_confined() {
    let f = |body: &str| format!("float f(float x)\n{{\n{body}\n  return x;\n}}");
    assert_refused(&f("  shared float s;"), 3, "the qualifier `shared` is not accepted on a local variable");
    assert_refused(&f("  out float s;"), 3, "the qualifier `out` is not accepted on a local");
    assert_refused(&f("  layout(location = 0) float s;"), 3, "the qualifier `layout(location = 0)` is not accepted on a local");
    assert_refused(&f("  x = gl_FragCoord.x;"), 3, "`gl_FragCoord`: names starting with gl_ are reserved");
    assert_refused(&f("  float gl_y = 1.0;"), 3, "`gl_y`");
    assert_refused(&f("  barrier();"), 3, "`barrier` is not accepted");
    assert_refused(&f("  memoryBarrierShared();"), 3, "`memoryBarrierShared`");
    assert_refused(&f("  groupMemoryBarrier();"), 3, "`groupMemoryBarrier`");
    assert_refused(&f("  int i = 0; atomicAdd(i, 1);"), 3, "`atomicAdd`");
    assert_refused(&f("  x = imageSize(x);"), 3, "`imageSize`");
    assert_refused(&f("  x = texture(x, x).x;"), 3, "`texture`");
    assert_refused(&f("  x = textureLod(x, x, 0).x;"), 3, "`textureLod`");
    assert_refused(&f("  x = subgroupAdd(x);"), 3, "`subgroupAdd`");
    assert_refused(&f("  EmitVertex();"), 3, "`EmitVertex`");
    assert_refused(&f("  if (x > 0.0) discard;"), 3, "`discard` is not accepted");
    assert_refused("float f(flat float x) { return x; }", 1, "the qualifier `flat` is not accepted on a function parameter");
    assert_refused("\nvec3 f(sampler2D s) { return vec3(0); }", 2, "type `sampler2D` is not accepted");
    assert_refused(
        "struct S {\n  layout(offset = 0) float a;\n};",
        2,
        "the qualifier `layout(offset = 0)` is not accepted on a struct field",
    );
    // What is accepted: in/out/inout/const parameters, const locals, precision qualifiers.
    let ok = "float g(in float a, out float b, inout float c, const float d) { const float k = 2.0; b = a; return k; }";
    assert!(tr(&format!("{ok}\nprecision highp float;\n{BRDF}"), Precision::F16).is_ok());
    // A user function may be named like a refused built-in: it is renamed.
    let own = "float texture(float x) { return x; }\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(texture(1.0)); }";
    let out = tr(own, Precision::F32).unwrap();
    assert!(out.contains("return vec3(P_texture(1.0));"), "{out}");
}

#[test]
fn parameters_and_file_scope_values_are_not_assigned() {
    assert_refused("void f()\n{\n  rough = 1.0;\n}", 3, "`rough` is a parameter of the .brdf file: a .brdf shader may not assign to it");
    assert_refused("void f() {\n  c.x++; }", 2, "`c` is a parameter");
    assert_refused("float PI = 3.0;\nvoid f() { PI += 1.0; }", 2, "`PI` is a file-scope constant");
    assert_refused("const float k[2] = float[](1.0, 2.0);\nvoid f() { --k[0]; }", 2, "`k` is a file-scope constant");
    assert_refused("void g(out float a) { a = 1.0; }\nvoid f() { g(c.x); }", 2, "`c` is a parameter");
    assert_refused("void f() { float x = 1.0;\n x = modf(x, rough); }", 2, "`rough` is a parameter");
    // Names the file does not declare (another snippet's globals) are not written either,
    // nor a global whose shadowing local went out of scope.
    assert_refused("void f() {\n  brdf0123_rough = 1.0; }", 2, "`brdf0123_rough` is not declared in this .brdf shader");
    assert_refused("void f() { { float rough = 0.0; rough = 1.0; }\n  rough = 2.0; }", 2, "`rough` is a parameter");
    assert_refused("void f() { float x = 1.0; for (int i = 0; i < 2; i++) { float rough; }\n  rough += x; }", 2, "`rough`");
    // Locals and parameters of the same name shadow them.
    for ok in [
        "void f(float rough) { rough = 1.0; }",
        "void f() { float rough = 0.0; rough = 1.0; }",
        "void g(in float a) {}\nvoid f() { g(rough); }",
    ] {
        assert!(tr(&format!("{ok}\n{BRDF}"), Precision::F32).is_ok(), "{ok}");
    }
}

#[test]
fn brdf_must_be_defined_with_its_signature() {
    let e = tr("float f(float x) { return x; }", Precision::F32).unwrap_err();
    assert!(e.message.contains("defines no `vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)`"), "{e}");
    let e = tr("\nvec3 BRDF(vec3 L, vec3 V) { return L; }", Precision::F32).unwrap_err();
    assert_eq!(e.line, 2);
    assert!(e.message.contains("BRDF must be defined as"), "{e}");
}

#[test]
fn top_level_names_and_parameters_are_prefixed_but_never_fields() {
    let code = "struct S { float k; vec3 c; };\n\
                const float k = 1.0;\n\
                float sqr(float x) { return x*x; }\n\
                float g(S s, vec3 v) { S t = S(k, c.rgb); return sqr(s.k) + t.c.r + v.x + c.x * rough + float(on); }\n\
                float h(float rough) { float sqr = rough; return sqr; }";
    let want = "struct P_S { float k; vec3 c; };\n\
                const float P_k = 1.0;\n\
                float P_sqr(float x) { return x*x; }\n\
                float g(P_S s, vec3 v) { P_S t = P_S(P_k, P_c.rgb); return P_sqr(s.k) + t.c.r + v.x + P_c.x * P_rough + float(P_on); }\n\
                float h(float P_rough) { float P_sqr = P_rough; return P_sqr; }";
    // `g` and `h` are prefixed too; fix the expectation for them.
    let want = want.replace("float g(", "float P_g(").replace("float h(", "float P_h(");
    assert_eq!(head(code, Precision::F32), want);
    assert!(tr(&format!("{code}\n{BRDF}"), Precision::F32)
        .unwrap()
        .ends_with("vec3 P_BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return L; }"));
}

#[test]
fn types_literals_and_functions_follow_the_precision() {
    let code = "float f(vec3 v, mat3 m, mat2x3 n) { float a[2] = float[2](1.5, 2.); return 2*pow(v[0], 2.2) + atan(v.y, v.x) + atan(.5) + 1e-3 + 3.0f + exp(1.0F) + a[1] + 1.0lf; }";
    let d = "double P_f(dvec3 v, dmat3 m, dmat2x3 n) { double a[2] = double[2](1.5lf, 2.lf); return 2*pow_d(v[0], 2.2lf) + atan2_d(v.y, v.x) + atan_d(.5lf) + 1e-3lf + 3.0lf + exp_d(1.0lf) + a[1] + 1.0lf; }";
    assert_eq!(head(code, Precision::F64), d);
    let h = "float16_t P_f(f16vec3 v, f16mat3 m, f16mat2x3 n) { float16_t a[2] = float16_t[2](1.5hf, 2.hf); return 2.0hf*pow(v[0], 2.2hf) + atan(v.y, v.x) + atan(.5hf) + 1e-3hf + 3.0hf + exp(1.0hf) + a[1] + 1.0lf; }";
    assert_eq!(head(code, Precision::F16), h);
    // At f32 only the calls change: glsl/math_f32.glsl's names.
    let f = "float P_f(vec3 v, mat3 m, mat2x3 n) { float a[2] = float[2](1.5, 2.); return 2*pow_f(v[0], 2.2) + atan2_f(v.y, v.x) + atan_f(.5) + 1e-3 + 3.0f + exp_f(1.0F) + a[1] + 1.0lf; }";
    assert_eq!(head(code, Precision::F32), f);
    // A user function named like a double built-in is the user's at f64.
    assert_eq!(
        head("float exp(float x) { return x; }\nfloat g() { return exp(1.0); }", Precision::F64),
        "double P_exp(double x) { return x; }\ndouble P_g() { return P_exp(1.0lf); }"
    );
}

#[test]
fn comments_lines_and_precision_statements() {
    let code = "// float vec3 1/2 exp\nprecision highp float;\n/* mat3\n  2 */ const highp float a = 1.0; // 3.0";
    let h = head(code, Precision::F16);
    assert_eq!(h, "// float vec3 1/2 exp\n                      \n/* mat3\n  2 */ const       float16_t P_a = 1.0hf; // 3.0");
    assert_eq!(h.lines().count(), code.lines().count());
    assert_eq!(head(code, Precision::F32), code.replace(" a =", " P_a ="));
}

#[test]
fn an_unqualified_global_with_an_initializer_becomes_a_const() {
    assert_eq!(head("float PI = 3.14, TAU = 6.28;", Precision::F64), "const double P_PI = 3.14lf, P_TAU = 6.28lf;");
}

#[test]
fn integer_arithmetic_stays_integer_at_f16() {
    let cases = [
        ("float x = 1/2;", "float16_t x = float16_t(1/2);"),
        ("int i = 2; float x = i * 0.5;", "int i = 2; float16_t x = float16_t(i) * 0.5hf;"),
        ("float x = 1.0; bool b = x > 0;", "float16_t x = 1.0hf; bool b = x > 0.0hf;"),
        ("float x = 1.0; x = pow(x, 2);", "float16_t x = 1.0hf; x = pow(x, 2.0hf);"),
        ("float x = 1.0; x = max(x, 0);", "float16_t x = 1.0hf; x = max(x, 0.0hf);"),
        ("float s = 0; for (int i = 0; i < 4; i++) s += i;", "float16_t s = 0.0hf; for (int i = 0; i < 4; i++) s += float16_t(i);"),
        (
            "int i = 2; int j = i / 2 + max(1, 3); float a[4]; a[i] = 1;",
            "int i = 2; int j = i / 2 + max(1, 3); float16_t a[4]; a[i] = 1.0hf;",
        ),
        (
            "float x = 1.0; x = x * -2 + 010 + 0x10 + 3u;",
            "float16_t x = 1.0hf; x = x * -2.0hf + float16_t(010) + float16_t(0x10) + float16_t(3u);",
        ),
        ("float x = 1.0; x = on ? 1 : x; x = on ? 1 : 2;", "float16_t x = 1.0hf; x = P_on ? 1.0hf : x; x = float16_t(P_on ? 1 : 2);"),
        ("vec3 v = c * 2 + ivec3(1, 2, 3); v *= 2;", "f16vec3 v = P_c * 2.0hf + f16vec3(ivec3(1, 2, 3)); v *= 2.0hf;"),
        (
            "float x = clamp(1 - rough, 0, 1) + step(0, rough) + smoothstep(0, 1, rough);",
            "float16_t x = clamp(1.0hf - P_rough, 0.0hf, 1.0hf) + step(0.0hf, P_rough) + smoothstep(0.0hf, 1.0hf, P_rough);",
        ),
        (
            "vec3 v = vec3(0, 1, 2); float x = v.x + v.xy.y * 1; int k = ivec2(1).x + 1;",
            "f16vec3 v = f16vec3(0, 1, 2); float16_t x = v.x + v.xy.y * 1.0hf; int k = ivec2(1).x + 1;",
        ),
        ("int i = 3; float x = float(i) + ldexp(rough, i);", "int i = 3; float16_t x = float16_t(i) + ldexp(P_rough, i);"),
        (
            "float x = 1.0; x = x * (2) - -(3) + (x < 1 ? 1 : 0);",
            "float16_t x = 1.0hf; x = x * (2.0hf) - -(3.0hf) + (float16_t(x < 1.0hf ? 1 : 0));",
        ),
        (
            "float t; for (t = 0; t < 1; t += 1) {} while (t > 1) t -= 1;",
            "float16_t t; for (t = 0.0hf; t < 1.0hf; t += 1.0hf) {} while (t > 1.0hf) t -= 1.0hf;",
        ),
    ];
    // All of them compile, at f16 as at f32 and f64.
    let all: String = cases.iter().enumerate().map(|(k, (body, _))| format!("void f{k}() {{ {body} }}\n")).collect();
    for p in [Precision::F16, Precision::F32, Precision::F64] {
        let out = tr(&format!("{all}{BRDF}"), p).unwrap();
        compile(&shader(&[(&out, "P", &PARAMS)], p), &format!("integers_{p:?}")).unwrap_or_else(|m| panic!("{p:?}: {m}"));
    }
    for (body, want) in cases {
        let code = format!("void f() {{ {body} }}");
        assert_eq!(head(&code, Precision::F16), format!("void P_f() {{ {want} }}"), "{body}");
        // And GLSL at f32 needs no conversion: the code is kept.
        let f32 = code.replace("void f(", "void P_f(").replace("on ?", "P_on ?").replace("rough", "P_rough").replace("= c ", "= P_c ");
        assert_eq!(super::compile_tests::without_library_names(&head(&code, Precision::F32)), f32);
    }
}

#[test]
fn user_functions_returns_and_constructors_convert_at_f16() {
    let code = "struct S { float a; int n; };\n\
                float h(float a, int n) { return a * n; }\n\
                float h(vec3 v) { return v.x; }\n\
                float g() { S s = S(1, 2); float a[2] = float[](1, 2); float b[2] = { 3, 4 }; return h(1, 2) + s.a + s.n + a[0] + b[1] + 1; }";
    let want = "struct P_S { float16_t a; int n; };\n\
                float16_t P_h(float16_t a, int n) { return a * float16_t(n); }\n\
                float16_t P_h(f16vec3 v) { return v.x; }\n\
                float16_t P_g() { P_S s = P_S(1.0hf, 2); float16_t a[2] = float16_t[](1.0hf, 2.0hf); float16_t b[2] = { 3.0hf, 4.0hf }; return P_h(1.0hf, 2) + s.a + float16_t(s.n) + a[0] + b[1] + 1.0hf; }";
    assert_eq!(head(code, Precision::F16), want);
    let ret = "float one() { return 1; }\nint two() { return 2; }\nfloat three() { return two() + 1; }";
    let want = "float16_t P_one() { return 1.0hf; }\nint P_two() { return 2; }\nfloat16_t P_three() { return float16_t(P_two() + 1); }";
    assert_eq!(head(ret, Precision::F16), want);
    for p in [Precision::F16, Precision::F32, Precision::F64] {
        let src = format!("{code}\n{ret}\n{BRDF}");
        let out = tr(&src, p).unwrap();
        compile(&shader(&[(&out, "P", &PARAMS)], p), &format!("conversions_{p:?}")).unwrap();
    }
}

/// The integer cases at f16 compiled, their values checked at compile time by glslang's
/// constant folding (an array of size -1 fails to compile), against the values GLSL gives at
/// f32 (checked the same way).
#[test]
fn integer_cases_compile_at_f16_with_the_f32_values() {
    let code = "const int i = 2;\n\
                const float a = 1/2;\n\
                const float b = i * 0.5;\n\
                const float d = max(b, 0) + pow(2.0, 2) + clamp(3, 0, 1);\n\
                const bool e = b > 0;\n\
                const float t = e ? 1 : b;\n\
                const float u = 7 / 2 * 1.0 + 7 % 4;\n\
                vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) {\n\
                \x20   float s = 0; for (int k = 0; k < 4; k++) s += k;\n\
                \x20   float x = 1.0; x = x > 0 ? x / 2 : 0;\n\
                \x20   return vec3(a + s, b, d) * x;\n\
                }";
    let want = [("a", "0"), ("b", "1"), ("d", "6"), ("t", "1"), ("u", "6")];
    for (p, ft) in [(Precision::F16, "float16_t"), (Precision::F32, "float")] {
        let out = translate(code, &[], "P", p).unwrap();
        let mut src = shader(&[(&out, "P", &[])], p);
        for (name, value) in want {
            src += &format!("{ft} check_{name}[(P_{name} == {ft}({value})) ? 1 : -1];\n");
        }
        src += "bool check_e[P_e ? 1 : -1];\n";
        compile(&src, &format!("values_{p:?}")).unwrap_or_else(|m| panic!("{p:?}: {m}"));
        // A wrong value is caught: the check is real.
        let wrong = src.replace("(P_a == ", "(P_a != ");
        assert!(compile(&wrong, &format!("wrong_{p:?}")).is_err());
    }
}

#[test]
fn library_names_at_f32_but_not_in_global_initializers() {
    // A file-scope const needs a constant initializer: the built-in stays (the compiler folds
    // it); inside a function the call is the library's.
    let code = "const float K = pow(2.0, 3.0);\nfloat g(float x) { return pow(x, K) + atan(x, 1.0) + atan(x); }";
    let want = "const float P_K = pow(2.0, 3.0);\nfloat P_g(float x) { return pow_f(x, P_K) + atan2_f(x, 1.0) + atan_f(x); }";
    assert_eq!(head(code, Precision::F32), want);
    assert!(head(code, Precision::F64).starts_with("const double P_K = pow(2.0lf, 3.0lf);\n"), "{}", head(code, Precision::F64));
}
