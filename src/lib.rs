//! shadelab: a headless shading laboratory. A CPU rasterizer fills a G-buffer, lighting models
//! run as Vulkan compute shaders, and an f64 CPU evaluation of the same formulas checks them.
pub mod alloc;
pub mod bench;
pub mod cache;
pub mod compare;
pub mod cpu;
pub mod error;
pub mod explore;
pub mod explorer;
pub mod exrfile;
pub mod flipscore;
pub mod fsutil;
pub mod gbuffer;
pub mod imagefile;
pub mod images;
pub mod images_layer;
pub mod limits;
pub mod manpage;

pub mod mesh;
pub mod models;
pub mod output;
pub mod params;
pub mod pass;
pub mod pipeline;
pub mod precision;
pub mod raster;
pub mod render;
pub mod render_facts;
pub mod report;
pub mod scene;
pub mod setting;
pub mod stress;
pub mod sweep;
pub mod timing;
pub mod vk;

pub use error::{Error, Result};
