//! shadelab: a headless shading laboratory. A CPU rasterizer fills a G-buffer, lighting models
//! run as Vulkan compute shaders, and an f64 CPU evaluation of the same formulas checks them.
//!
//! The modules are layers, lowest first; each imports only from the layers below it
//! (docs/architecture.md, checked by tests/architecture.rs).
pub mod error;

pub mod base;
pub mod vk;

pub mod models;

pub mod scene;

pub mod imageio;

pub mod cpu;
pub mod figure;
pub mod pass;

pub mod eval;

pub mod lab;

pub mod report;

pub use error::{Error, Result};
