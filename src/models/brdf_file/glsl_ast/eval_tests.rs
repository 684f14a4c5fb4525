//! The values of the integer cases, evaluated: each case is a `float f()` translated at f16 and
//! f32, compiled by glslang, its loops marked Unroll and the whole optimized by spirv-opt
//! (inlining, unrolling, constant folding), and what is left of `main` (straight-line code on
//! constants: SPIRV-Tools does not fold half arithmetic) run by a tiny evaluator of that
//! SPIR-V text. The reference is the value GLSL gives at f32 (stated per case).

use super::compile_tests::compile;
use super::{translate, Precision};
use std::collections::HashMap;
use std::process::Command;

fn run(tool: &str, args: &[&str]) -> String {
    let out = Command::new(tool).args(args).output().unwrap_or_else(|e| panic!("run {tool}: {e}"));
    assert!(out.status.success(), "{tool} {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The value `main` stores: `f()` of `code` translated at `p`.
fn value_of(code: &str, p: Precision, name: &str) -> f64 {
    let out = translate(&format!("{code}\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) {{ return L; }}"), &[], "P", p).unwrap();
    let ext = match p {
        Precision::F16 => "#extension GL_EXT_shader_explicit_arithmetic_types_float16 : require\n".to_string(),
        Precision::F32 => super::compile_tests::float_library(),
        Precision::F64 => String::new(),
    };
    let src = format!(
        "#version 450\n{ext}layout(local_size_x = 1) in;\nlayout(std430, binding = 0) buffer Out {{ float result[]; }};\n{out}\nvoid main() {{ result[0] = float(P_f()); }}\n"
    );
    compile(&src, name).unwrap();
    let dir = std::env::temp_dir().join(format!("glsl_ast_tests_{}", std::process::id()));
    let spv = dir.join(format!("{name}.spv"));
    let (spv, unrolled, opt) = (spv.to_str().unwrap(), format!("{name}.u"), format!("{name}.o"));
    let (unrolled, opt) = (dir.join(unrolled), dir.join(opt));
    // Every loop marked Unroll (spirv-opt unrolls only those).
    let unroll = |l: &str| match l.strip_suffix(" None") {
        Some(head) if l.contains("OpLoopMerge") => format!("{head} Unroll\n"),
        _ => format!("{l}\n"),
    };
    let asm: String = run("spirv-dis", &[spv]).lines().map(unroll).collect();
    std::fs::write(unrolled.with_extension("spvasm"), asm).unwrap();
    let (ua, u, o) = (unrolled.with_extension("spvasm"), unrolled.with_extension("spv"), opt.with_extension("spv"));
    run("spirv-as", &["--target-env", "vulkan1.1", ua.to_str().unwrap(), "-o", u.to_str().unwrap()]);
    run("spirv-opt", &["--loop-unroll", "-O", u.to_str().unwrap(), "-o", o.to_str().unwrap()]);
    run("spirv-opt", &["-O", o.to_str().unwrap(), "-o", o.to_str().unwrap()]);
    evaluate(&run("spirv-dis", &[o.to_str().unwrap()])).unwrap_or_else(|m| panic!("{name}: {m}"))
}

/// A number as spirv-dis writes it: decimal, or a hex float (`0x1.8p+1`).
fn number(s: &str) -> Option<f64> {
    let (neg, t) = s.strip_prefix('-').map_or((false, s), |t| (true, t));
    let v = match t.strip_prefix("0x") {
        Some(h) => {
            let (mant, exp) = h.split_once('p')?;
            let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
            let mut m = u64::from_str_radix(int, 16).ok()? as f64;
            for (k, c) in frac.chars().enumerate() {
                m += c.to_digit(16)? as f64 / 16f64.powi(k as i32 + 1);
            }
            m * 2f64.powi(exp.parse().ok()?)
        }
        None => t.parse().ok()?,
    };
    Some(if neg { -v } else { v })
}

/// The value of the last `OpStore` of the disassembly, its operands computed from constants.
fn evaluate(dis: &str) -> Result<f64, String> {
    let mut v: HashMap<&str, f64> = HashMap::new();
    let mut stored = None;
    for line in dis.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        let arg = |k: usize| w.get(k).and_then(|a| v.get(a).copied()).ok_or(format!("operand {k} of `{line}`"));
        let r = match w.as_slice() {
            ["OpStore", _, val] => {
                stored = v.get(val).copied();
                continue;
            }
            [id, "=", op, ..] => (id, *op),
            _ => continue,
        };
        let value = match r.1 {
            "OpConstant" => number(w[4]).ok_or(format!("constant `{line}`"))?,
            "OpConstantTrue" => 1.0,
            "OpConstantFalse" => 0.0,
            "OpConvertSToF" | "OpConvertUToF" | "OpFConvert" | "OpCopyObject" => arg(4)?,
            "OpFAdd" | "OpIAdd" => arg(4)? + arg(5)?,
            "OpFSub" | "OpISub" => arg(4)? - arg(5)?,
            "OpFMul" | "OpIMul" => arg(4)? * arg(5)?,
            "OpFDiv" => arg(4)? / arg(5)?,
            "OpSDiv" => (arg(4)? / arg(5)?).trunc(),
            "OpFNegate" | "OpSNegate" => -arg(4)?,
            "OpFOrdGreaterThan" | "OpSGreaterThan" => f64::from(arg(4)? > arg(5)?),
            "OpFOrdLessThan" | "OpSLessThan" => f64::from(arg(4)? < arg(5)?),
            "OpSelect" => {
                if arg(4)? != 0.0 {
                    arg(5)?
                } else {
                    arg(6)?
                }
            }
            "OpExtInst" => match w[5] {
                "Pow" => arg(6)?.powf(arg(7)?),
                "FMax" => arg(6)?.max(arg(7)?),
                "FMin" => arg(6)?.min(arg(7)?),
                "FClamp" => arg(6)?.clamp(arg(7)?, arg(8)?),
                "Fma" => arg(6)? * arg(7)? + arg(8)?,
                other => return Err(format!("extended instruction {other}")),
            },
            "OpAccessChain" | "OpVariable" | "OpLabel" | "OpTypeInt" | "OpTypeFloat" | "OpTypeBool" | "OpExtInstImport" => continue,
            op if op.starts_with("OpType") || op == "OpFunction" || op == "OpConstantComposite" => continue,
            op => return Err(format!("unknown instruction {op}: `{line}`")),
        };
        v.insert(r.0, value);
    }
    stored.ok_or_else(|| "no value stored".to_string())
}

#[test]
fn integer_cases_give_the_f32_values_at_f16() {
    let cases = [
        ("float f() { float s = 0; for (int i = 0; i < 4; i++) s += i; return s; }", 6.0),
        ("float f() { float x = 1/2; return x + 1/2 * 3.0; }", 0.0),
        // A float division is one: the evaluation tells 0.5 from 0.
        ("float f() { float h = 1.0; return h / 2 + 1 / 2; }", 0.5),
        ("float f() { int i = 2; float x = i * 0.5; return x; }", 1.0),
        ("float f() { float x = 3.0; float s = 0; for (int k = 1; k <= 3; k++) s += pow(x, k); return s + max(x, 0); }", 42.0),
        ("float f() { float x = 0.5; float y = x > 0 ? 1 : 2; return y + 7 / 2 * x; }", 2.5),
        ("float f() { float s = 10; for (int i = 0; i < 3; i++) { s -= i; s *= 2; } return s; }", 72.0),
    ];
    for (k, (code, want)) in cases.iter().enumerate() {
        for p in [Precision::F16, Precision::F32] {
            let got = value_of(code, p, &format!("eval{k}_{p:?}"));
            assert_eq!(got, *want, "{code} at {p:?}");
        }
    }
}
