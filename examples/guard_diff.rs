//! Temporary: samples whose guard masks differ between the GPU and the CPU.
use shadelab::pass::shade::GpuShader;
use shadelab::pass::shadergen::Precision;
use shadelab::stress::*;
fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let gpu = GpuShader::new(&Default::default()).unwrap();
    let s = samples(20_000, 1);
    for case in cases(&a[0]) {
        let want = reference(&case, &s);
        let triples: Vec<_> = s.iter().map(|x| [x.v, x.l, x.n]).collect();
        for p in [Precision::F32, Precision::F64] {
            let got = gpu.eval_points(&case.target, &triples, p).unwrap();
            for (i, ((g, gb), (w, wb))) in got.iter().zip(&want).enumerate() {
                if gb != wb {
                    println!("{} {} {:?} v={:?} l={:?} gpu {gb:#b} {g} cpu {wb:#b} {w}", case.label, p.name(), s[i].family, s[i].v, s[i].l);
                }
            }
        }
    }
}
