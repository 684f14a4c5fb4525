//! BRDF Explorer's `.brdf` files as models of the lab: parsing (`file`), the translation of
//! their GLSL on its syntax tree (`glsl_ast`) into a confined region of the shader
//! (`translate`), the check of that region's SPIR-V (`confine`), and the model each file
//! becomes (`model`).
pub mod confine;
pub mod f32_math;
pub mod file;
pub mod glsl_ast;
pub mod model;
pub mod translate;
