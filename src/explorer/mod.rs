//! BRDF Explorer's `.brdf` files as models of the lab: parsing (`file`), translation of their
//! GLSL to each precision (`translate`), and the model each becomes (`model`).
pub mod file;
pub mod model;
pub mod stress;
pub mod translate;
