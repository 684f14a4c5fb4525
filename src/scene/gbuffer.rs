//! The G-buffer: what the CPU rasterizer leaves for both shading paths, and its EXR/PNG dumps.
use crate::error::{Error, Result};
use image::{ImageBuffer, Luma, Rgb, Rgba};
use std::path::Path;
use std::sync::Arc;

/// Material id of a pixel that no triangle covers.
pub const NO_MATERIAL: u32 = u32::MAX;

/// One pixel. f32 storage: both the f64 CPU reference and the GPU read these same values, so
/// their comparison measures shading error alone.
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct Texel {
    /// World-space position.
    pub position: [f32; 3],
    /// Camera distance along the view axis (-z_c); +inf where uncovered.
    pub depth: f32,
    /// Raw interpolated normal (not renormalized).
    pub normal: [f32; 3],
    pub material: u32,
}

impl Texel {
    pub const EMPTY: Texel = Texel { position: [0.0; 3], depth: f32::INFINITY, normal: [0.0; 3], material: NO_MATERIAL };
    pub fn covered(&self) -> bool {
        self.material != NO_MATERIAL
    }
}

/// The covered pixels of a frame: only they are stored (a 1080p teapot frame covers about a
/// fifth of its pixels, and a dense frame costs the page faults of 66 MB before any shading).
#[derive(Clone, Debug)]
pub struct GBuffer {
    pub width: u32,
    pub height: u32,
    /// Row-major pixel index (row 0 at the top) of each covered texel, ascending; shared with
    /// the radiance images shaded from this G-buffer.
    pub index: Arc<[u32]>,
    /// The covered texels, in `index` order; page-aligned so that the shading pass's input
    /// buffer can be this memory itself.
    pub texels: crate::base::alloc::PageVec<Texel>,
}

impl GBuffer {
    /// From a dense row-major frame (uncovered texels are dropped).
    pub fn from_dense(width: u32, height: u32, dense: &[Texel]) -> GBuffer {
        assert_eq!(dense.len(), width as usize * height as usize, "a dense frame has width x height texels");
        let (index, texels): (Vec<u32>, Vec<Texel>) =
            dense.iter().enumerate().filter(|(_, t)| t.covered()).map(|(i, t)| (i as u32, *t)).unzip();
        GBuffer { width, height, index: index.into(), texels: crate::base::alloc::PageVec::from_slice(&texels) }
    }

    /// The whole frame, uncovered pixels as `Texel::EMPTY` (dumps, tests).
    pub fn dense(&self) -> Vec<Texel> {
        let mut d = vec![Texel::EMPTY; self.pixel_count()];
        for (&i, t) in self.index.iter().zip(&self.texels) {
            d[i as usize] = *t;
        }
        d
    }

    /// The texel at row-major pixel `i` (`Texel::EMPTY` where uncovered).
    pub fn texel_at(&self, i: usize) -> Texel {
        match self.index.binary_search(&(i as u32)) {
            Ok(k) => self.texels[k],
            Err(_) => Texel::EMPTY,
        }
    }

    pub fn covered_count(&self) -> usize {
        self.texels.len()
    }

    /// width x height.
    pub fn pixel_count(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// Writes position.exr, normal.exr, depth.exr and PNG previews (`DIR_FILES`) into `dir`, all or nothing:
    /// the files are renamed into place together, and a directory this call created is
    /// removed again when the dump fails.
    pub fn write_dir(&self, dir: &Path) -> Result<()> {
        // The largest frame of the dump, RGBA f32 positions, and the EXR encoder's copy of it.
        crate::base::alloc::check_frame_fits(self.width, self.height, 32, "the G-buffer dump's frames")?;
        let created = !dir.exists();
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let written = self.write_files(dir);
        if written.is_err() && created {
            let _ = std::fs::remove_dir(dir); // only when still empty: the batch left nothing
        }
        written
    }

    /// The whole G-buffer as one multi-channel EXR (scanline, ZIP): P.X P.Y P.Z (world
    /// position), N.X N.Y N.Z (the raw interpolated normal), Z (camera depth, +inf where
    /// uncovered), materialId (u32, 0xFFFFFFFF where uncovered), A (coverage, half), with
    /// the camera (worldToCamera, worldToNDC on the exact convention; the projection and
    /// convention as text attributes).
    pub fn write_exr(&self, path: &Path, scene: &crate::scene::Scene) -> Result<()> {
        use exr::prelude::FlatSamples;
        // Nine 4-byte planes and a half one.
        crate::base::alloc::check_frame_fits(self.width, self.height, 38, "the G-buffer EXR's channels")?;
        let n = self.pixel_count();
        let plane = |what: &str, fill: f32| -> Result<Vec<f32>> {
            let mut v: Vec<f32> = crate::base::alloc::zeroed_or_error(n, what)?;
            if fill != 0.0 {
                v.iter_mut().for_each(|x| *x = fill);
            }
            Ok(v)
        };
        let mut f: Vec<Vec<f32>> = Vec::new();
        for name in ["P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z"] {
            f.push(plane(name, 0.0)?);
        }
        let mut z = plane("Z", f32::INFINITY)?;
        let mut id = vec![NO_MATERIAL; n];
        let mut a = vec![exr::prelude::f16::ZERO; n];
        for (&i, t) in self.index.iter().zip(&self.texels) {
            let i = i as usize;
            for c in 0..3 {
                f[c][i] = t.position[c];
                f[3 + c][i] = t.normal[c];
            }
            z[i] = t.depth;
            id[i] = t.material;
            a[i] = exr::prelude::f16::ONE;
        }
        let names = ["P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z"];
        let mut channels: Vec<crate::imageio::exr::Chan> = names
            .iter()
            .zip(f)
            .map(|(name, v)| crate::imageio::exr::Chan { name: name.to_string(), samples: FlatSamples::F32(v) })
            .collect();
        channels.push(crate::imageio::exr::Chan { name: "Z".into(), samples: FlatSamples::F32(z) });
        channels.push(crate::imageio::exr::Chan { name: "materialId".into(), samples: FlatSamples::U32(id) });
        channels.push(crate::imageio::exr::Chan { name: "A".into(), samples: FlatSamples::F16(a) });
        let c = &scene.camera;
        let convention = if scene.convention == crate::scene::Convention::Seed { "seed" } else { "exact" };
        let projection = match scene.convention {
            crate::scene::Convention::Seed => {
                "seed: sx = cx + fx x_c/z_c, sy = cy + fy y_c/z_c (row 0 at the top, mirrored), pixels sampled at integer coordinates"
            }
            crate::scene::Convention::Exact => "exact pinhole: sx = cx + fx x_c/(-z_c), sy = cy - fy y_c/(-z_c), pixel centres at +0.5",
        };
        let attrs = crate::imageio::exr::Attributes {
            world_to_camera: Some(crate::imageio::exr::world_to_camera(c)),
            // The seed's projection is not a pinhole in these terms: its text attribute says it.
            world_to_ndc: (scene.convention == crate::scene::Convention::Exact)
                .then(|| crate::imageio::exr::world_to_ndc(c, self.width, self.height)),
            // Typed as OpenEXR's v2f (they were text).
            v2f: vec![("focalPx", c.focal.map(|v| v as f32)), ("principalPx", c.principal.map(|v| v as f32))],
            text: vec![
                ("background", "uncovered pixels: Z = +inf, materialId = 4294967295 (0xFFFFFFFF), A = 0, P and N = 0".to_string()),
                ("convention", convention.to_string()),
                ("projection", projection.to_string()),
                ("precision", "f32 (rasterized in f64)".to_string()),
                ("device", "shadelab CPU rasterizer".to_string()),
                ("materials", scene.materials.iter().enumerate().map(|(i, m)| format!("{i}={}", m.name)).collect::<Vec<_>>().join(" ")),
            ],
        };
        crate::imageio::exr::write(path, self.width, self.height, channels, attrs)
    }

    /// The six files of the dump, renamed into place together.
    /// Writes `DIR_FILES`.
    fn write_files(&self, dir: &Path) -> Result<()> {
        let mut batch = crate::base::fsutil::Batch::new();
        let b = &mut batch;
        self.save_frame::<Rgba<f32>>(b, dir, "position.exr", |t, px| {
            px.copy_from_slice(&[t.position[0], t.position[1], t.position[2], 1.0])
        })?;
        self.save_frame::<Rgb<f32>>(b, dir, "normal.exr", |t, px| px.copy_from_slice(&t.normal))?;
        // Depth once (not as three equal channels): a Z channel, +inf where uncovered.
        let mut z: Vec<f32> = crate::base::alloc::zeroed_or_error(self.pixel_count(), "depth.exr")?;
        z.iter_mut().for_each(|x| *x = f32::INFINITY);
        for (&i, t) in self.index.iter().zip(&self.texels) {
            z[i as usize] = t.depth;
        }
        let chan = vec![crate::imageio::exr::Chan { name: "Z".into(), samples: exr::prelude::FlatSamples::F32(z) }];
        crate::imageio::exr::write_in(b, &dir.join("depth.exr"), self.width, self.height, chan, Default::default())?;
        self.save_frame::<Rgb<u8>>(b, dir, "normal.png", |t, px| {
            px.copy_from_slice(&t.normal.map(|c| ((c.clamp(-1.0, 1.0) * 0.5 + 0.5) * 255.0).round() as u8))
        })?;
        // Depth preview: near is white, far is dark, the covered range stretched to 32..255.
        let (near, far) = self.texels.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), t| (a.min(t.depth), b.max(t.depth)));
        let span = (far - near).max(1e-20);
        self.save_frame::<Luma<u8>>(b, dir, "depth.png", |t, px| px[0] = (255.0 - (t.depth - near) / span * 223.0).round() as u8)?;
        self.save_frame::<Luma<u8>>(b, dir, "coverage.png", |_, px| px[0] = 255)?;
        batch.commit().map_err(|e| Error::io(dir, e))
    }

    /// One file of the dump into `batch`: a zeroed frame (the background) with each covered
    /// pixel's channels set by `pixel`, made just before it is saved and dropped after, so the
    /// dump holds one frame at a time and never a dense copy of the G-buffer.
    fn save_frame<P>(
        &self,
        batch: &mut crate::base::fsutil::Batch,
        dir: &Path,
        name: &str,
        pixel: impl Fn(&Texel, &mut [P::Subpixel]),
    ) -> Result<()>
    where
        P: image::Pixel + image::PixelWithColorType,
        P::Subpixel: bytemuck::Zeroable,
        [P::Subpixel]: image::EncodableLayout,
    {
        let mut img = self.frame::<P>(name)?;
        let channels = P::CHANNEL_COUNT as usize;
        let px: &mut [P::Subpixel] = &mut img;
        for (&i, t) in self.index.iter().zip(&self.texels) {
            let i = i as usize * channels;
            pixel(t, &mut px[i..i + channels]);
        }
        save_in(batch, &dir.join(name), &img)
    }

    /// A zeroed width x height image, or the out-of-memory error naming `what`.
    fn frame<P>(&self, what: &str) -> Result<ImageBuffer<P, Vec<P::Subpixel>>>
    where
        P: image::Pixel,
        P::Subpixel: bytemuck::Zeroable,
    {
        let n = self.pixel_count() * P::CHANNEL_COUNT as usize;
        let data = crate::base::alloc::zeroed_or_error(n, &format!("{what} ({}x{})", self.width, self.height))?;
        Ok(ImageBuffer::from_raw(self.width, self.height, data).expect("sized for the frame"))
    }
}

/// The image format a file name asks for: PNG or OpenEXR, by extension.
/// The files `GBuffer::write_dir` writes into its directory.
pub const DIR_FILES: [&str; 6] = ["position.exr", "normal.exr", "depth.exr", "normal.png", "depth.png", "coverage.png"];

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
    pub tag: crate::imageio::radiance::PngTag,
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
        crate::imageio::radiance::PngTag::Untagged => {}
        crate::imageio::radiance::PngTag::Srgb => {
            // gAMA and cHRM beside sRGB, PNG's fallback values, for readers that ignore sRGB.
            enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
            enc.set_source_gamma(png::ScaledFloat::from_scaled(45455));
            enc.set_source_chromaticities(png::SourceChromaticities::new((0.3127, 0.329), (0.64, 0.33), (0.3, 0.6), (0.15, 0.06)));
        }
        crate::imageio::radiance::PngTag::Linear => enc.set_source_gamma(png::ScaledFloat::new(1.0)),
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
    tag: crate::imageio::radiance::PngTag,
) -> Result<()> {
    save_png_text_in(batch, path, img, tag, &[])
}

/// `save_png_in` with tEXt chunks (a render's facts).
pub fn save_png_text_in(
    batch: &mut crate::base::fsutil::Batch,
    path: &Path,
    img: &image::RgbImage,
    tag: crate::imageio::radiance::PngTag,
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
            let spec = PngSpec { color, sixteen: false, tag: crate::imageio::radiance::PngTag::Srgb, filter: png::Filter::Adaptive };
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dir_files_names_what_write_dir_writes() {
        let dir = std::env::temp_dir().join(format!("shadelab-gbuffer-names-{}", std::process::id()));
        let t = Texel { position: [0.0; 3], depth: 1.0, normal: [0.0, 0.0, 1.0], material: 0 };
        GBuffer::from_dense(2, 1, &[t, Texel::EMPTY]).write_dir(&dir).unwrap();
        let mut got: Vec<String> =
            std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        got.sort();
        let mut want = DIR_FILES.map(String::from).to_vec();
        want.sort();
        assert_eq!(got, want);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
