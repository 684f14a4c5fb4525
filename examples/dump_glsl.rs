//! Profiling aid: prints the shading shader `render` generates for a scene (f32, the default
//! pass options as lavapipe 25 runs them: values in the uniform buffer, texels through device
//! addresses), as glslang compiles it (the includes are the files under glsl/ and
//! src/models/*/).
//!
//! `cargo run --release --example dump_glsl SCENE.toml`
fn main() {
    let path = std::env::args().nth(1).expect("a scene file");
    let p = shadelab::scene::pipeline::prepare(std::path::Path::new(&path)).expect("the scene");
    let plan = shadelab::pass::shadergen::generate(&p.scene, shadelab::pass::shadergen::Precision::F32);
    print!("{}", plan.source);
}
