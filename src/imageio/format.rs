//! The image format a file name asks for: PNG or OpenEXR, by extension.
use crate::error::{Error, Result};
use std::path::Path;

/// PNG or OpenEXR, by extension; any other is refused.
pub fn image_format(path: &Path) -> Result<image::ImageFormat> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("png") => Ok(image::ImageFormat::Png),
        Some("exr") => Ok(image::ImageFormat::OpenExr),
        _ => Err(Error::Image { path: path.to_path_buf(), message: "unsupported image extension (use .png or .exr)".into() }),
    }
}

/// The format of an output: by extension, or `default` for a stream (`-`, a FIFO, a device),
/// which has none to go by.
pub fn output_format(path: &Path, default: image::ImageFormat) -> Result<image::ImageFormat> {
    if path.extension().is_none() && crate::base::fsutil::is_stream(path) {
        return Ok(default);
    }
    image_format(path)
}
