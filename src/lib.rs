//! shadelab: a headless shading laboratory. A CPU rasterizer fills a G-buffer, lighting models
//! run as Vulkan compute shaders, and an f64 CPU evaluation of the same formulas checks them.
pub mod alloc;
pub mod bench;
pub mod compare;
pub mod cpu;
pub mod error;
pub mod font;
pub mod fsutil;
pub mod gbuffer;
pub mod gpu;
pub mod mesh;
pub mod models;
pub mod output;
pub mod params;
pub mod pipeline;
pub mod plot;
pub mod raster;
pub mod render;
pub mod scene;
pub mod shadergen;
pub mod stress;
pub mod teapot;

pub use error::{Error, Result};
