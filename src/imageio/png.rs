//! Image files written safely: the format a name asks for, PNG encoding (8 or 16 bits, the
//! colour tags, text chunks), and saving through the output-file machinery (base::fsutil).
use crate::error::{Error, Result};
use crate::imageio::format::output_format;
use image::ImageBuffer;
use std::path::Path;

/// How a render's PNG is encoded and tagged (the `png` chunk that tells a viewer).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PngTag {
    /// No colour chunk: the seed convention's floor(255 v), byte for byte the framework's.
    Untagged,
    /// sRGB-encoded values with an sRGB chunk (the exact convention's default).
    Srgb,
    /// Linear values with gAMA 1.0 (`--linear`).
    Linear,
}

/// Encodes `img` in the format of `path`'s extension, streamed to a temporary file that is
/// renamed into place (`fsutil::write_atomic_with`).
pub fn save_as<P, C>(path: &Path, img: &ImageBuffer<P, C>) -> Result<()>
where
    P: image::Pixel + image::PixelWithColorType,
    [P::Subpixel]: image::EncodableLayout,
    C: std::ops::Deref<Target = [P::Subpixel]>,
{
    let mut batch = crate::base::fsutil::Batch::new();
    save_in(&mut batch, path, img)?;
    batch.commit().map_err(|e| Error::io(path, e))
}

/// How a PNG is encoded: colour type, 8 or 16 bits (big-endian samples), colour chunk, filter.
#[derive(Clone, Copy, Debug)]
pub struct PngSpec {
    pub color: png::ColorType,
    pub sixteen: bool,
    pub tag: crate::imageio::png::PngTag,
    pub filter: png::Filter,
}

/// An image as PNG through the `png` crate, with `tag`'s colour chunk. Fast deflate: a
/// 1080p render in a few ms instead of ~40 (the default level), at a file about 20 % larger.
/// `filter`: Paeth for renders (within 2 % of adaptive filtering's size, 20 % faster: a 1080p
/// heavy render in 3.1 against 3.9 ms, 201 against 198 KB; examples/png_probe.rs), adaptive
/// for pictures (plots and previews came out 4 % larger with Paeth).
pub fn encode_png(
    w: impl std::io::Write,
    width: u32,
    height: u32,
    bytes: &[u8],
    spec: PngSpec,
    text: &[(&str, String)],
) -> std::result::Result<(), png::EncodingError> {
    let PngSpec { color, sixteen, tag, filter } = spec;
    let mut enc = png::Encoder::new(w, width, height);
    enc.set_color(color);
    enc.set_depth(if sixteen { png::BitDepth::Sixteen } else { png::BitDepth::Eight });
    enc.set_compression(png::Compression::Fast);
    enc.set_filter(filter);
    match tag {
        crate::imageio::png::PngTag::Untagged => {}
        crate::imageio::png::PngTag::Srgb => {
            // gAMA and cHRM beside sRGB, PNG's fallback values, for readers that ignore sRGB.
            enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
            enc.set_source_gamma(png::ScaledFloat::from_scaled(45455));
            enc.set_source_chromaticities(png::SourceChromaticities::new((0.3127, 0.329), (0.64, 0.33), (0.3, 0.6), (0.15, 0.06)));
        }
        crate::imageio::png::PngTag::Linear => enc.set_source_gamma(png::ScaledFloat::new(1.0)),
    }
    for (k, v) in text {
        enc.add_text_chunk(k.to_string(), v.clone())?;
    }
    let mut writer = enc.write_header()?;
    writer.write_image_data(bytes)?;
    writer.finish()
}

/// A render's PNG into `batch`, tagged as `tag` says.
pub fn save_png_in(
    batch: &mut crate::base::fsutil::Batch,
    path: &Path,
    img: &image::RgbImage,
    tag: crate::imageio::png::PngTag,
) -> Result<()> {
    save_png_text_in(batch, path, img, tag, &[])
}

/// `save_png_in` with tEXt chunks (a render's facts).
pub fn save_png_text_in(
    batch: &mut crate::base::fsutil::Batch,
    path: &Path,
    img: &image::RgbImage,
    tag: crate::imageio::png::PngTag,
    text: &[(&str, String)],
) -> Result<()> {
    let spec = PngSpec { color: png::ColorType::Rgb, sixteen: false, tag, filter: png::Filter::Paeth };
    save_png_bytes_in(batch, path, (img.width(), img.height()), img.as_raw(), spec, text)
}

/// Encoded samples (8-bit, or 16-bit big-endian) as a PNG into `batch`.
pub fn save_png_bytes_in(
    batch: &mut crate::base::fsutil::Batch,
    path: &Path,
    (width, height): (u32, u32),
    bytes: &[u8],
    spec: PngSpec,
    text: &[(&str, String)],
) -> Result<()> {
    output_format(path, image::ImageFormat::Png)?;
    let mut encode_error = None;
    batch
        .write(path, |f| {
            let mut w = std::io::BufWriter::with_capacity(1 << 20, f);
            encode_png(&mut w, width, height, bytes, spec, text).map_err(|e| {
                encode_error = Some(e.to_string());
                std::io::Error::other(e.to_string())
            })?;
            std::io::Write::flush(&mut w)
        })
        .map_err(|e| match encode_error {
            Some(message) => Error::Image { path: path.to_path_buf(), message },
            None => Error::io(path, e),
        })
}

/// Encodes `img` into `batch` (renamed into place with the batch's other files on commit).
/// 8-bit images are pictures (previews, plots, heatmaps): PNG tagged sRGB.
pub fn save_in<P, C>(batch: &mut crate::base::fsutil::Batch, path: &Path, img: &ImageBuffer<P, C>) -> Result<()>
where
    P: image::Pixel + image::PixelWithColorType,
    [P::Subpixel]: image::EncodableLayout,
    C: std::ops::Deref<Target = [P::Subpixel]>,
{
    // A stream has no extension: 8-bit images go as PNG, float ones as EXR.
    let default = if std::mem::size_of::<P::Subpixel>() == 1 { image::ImageFormat::Png } else { image::ImageFormat::OpenExr };
    let format = output_format(path, default)?;
    // Float frames go through the exr crate (scanline, ZIP): R G B (A), or Y.
    if format == image::ImageFormat::OpenExr {
        let bytes = image::EncodableLayout::as_bytes(&**img);
        let floats: &[f32] =
            bytemuck::try_cast_slice(bytes).map_err(|_| Error::Image { path: path.to_path_buf(), message: "EXR frames are f32".into() })?;
        let names: &[&'static str] = match P::CHANNEL_COUNT {
            1 => &["Y"],
            3 => &["R", "G", "B"],
            _ => &["R", "G", "B", "A"],
        };
        let (w, h) = img.dimensions();
        return crate::imageio::exr::write_in(batch, path, w, h, crate::imageio::exr::planar(names, floats)?, Default::default());
    }
    let mut encode_error = None;
    batch
        .write(path, |f| {
            let mut w = std::io::BufWriter::with_capacity(1 << 20, f);
            let color = match P::COLOR_TYPE {
                image::ExtendedColorType::L8 => png::ColorType::Grayscale,
                image::ExtendedColorType::Rgba8 => png::ColorType::Rgba,
                _ => png::ColorType::Rgb,
            };
            let (w_px, h_px) = img.dimensions();
            let spec = PngSpec { color, sixteen: false, tag: crate::imageio::png::PngTag::Srgb, filter: png::Filter::Adaptive };
            let encoded = encode_png(&mut w, w_px, h_px, image::EncodableLayout::as_bytes(&**img), spec, &[]);
            encoded.map_err(|e| {
                let io = std::io::Error::other(e.to_string());
                encode_error = Some(e.to_string());
                io
            })?;
            std::io::Write::flush(&mut w)
        })
        .map_err(|e| match encode_error {
            Some(message) => Error::Image { path: path.to_path_buf(), message },
            None => Error::io(path, e),
        })
}
