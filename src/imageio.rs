//! Image files: EXR through the `exr` crate, PNG and EXR decoded to linear, the radiance
//! images a render writes, and the metadata render files carry.
pub mod decode;
pub mod exr;
pub mod facts;
pub mod format;
pub mod gbuffer_files;
pub mod png;
pub mod radiance;
