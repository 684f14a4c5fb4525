//! `shadelab compare REF TEST`: any two images (PNG or EXR, any producer) compared with the
//! metrics of `diff` plus MSE, relMSE, PSNR and FLIP, with idiff's thresholds and exit codes.
use crate::compare::{compare_values, Metrics};
use crate::output::Quantize;
use glam::DVec3;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// An image as values: PNG samples / 255 (as encoded), EXR samples as stored.
pub struct Values {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<DVec3>,
    /// The 8-bit sRGB form FLIP reads: the PNG's bytes, or the EXR clamped and sRGB-encoded.
    pub ldr: Vec<u8>,
}

/// Why a comparison could not be made, with idiff's exit codes.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("{}: cannot read the image: {message}", path.display())]
    Unreadable { path: PathBuf, message: String },
    #[error("the images differ in size: {} is {}x{}, {} is {}x{}", a.display(), aw, ah, b.display(), bw, bh)]
    SizeMismatch { a: PathBuf, aw: u32, ah: u32, b: PathBuf, bw: u32, bh: u32 },
}

impl CompareError {
    /// idiff's: 3 for a size mismatch, 4 for a file that cannot be read.
    pub fn exit_code(&self) -> i32 {
        match self {
            CompareError::SizeMismatch { .. } => 3,
            CompareError::Unreadable { .. } => 4,
        }
    }
}

pub fn read(path: &Path) -> Result<Values, CompareError> {
    let unreadable = |message: String| CompareError::Unreadable { path: path.to_path_buf(), message };
    let bytes = crate::fsutil::read_input(path, 1 << 32).map_err(|e| unreadable(e.to_string()))?;
    let img = image::load_from_memory(&bytes).map_err(|e| unreadable(e.to_string()))?;
    let is_float = matches!(img, image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_));
    let rgb = img.to_rgb32f();
    let (width, height) = rgb.dimensions();
    let pixels: Vec<DVec3> = rgb.pixels().map(|p| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)).collect();
    let ldr = if is_float { pixels.iter().flat_map(|p| Quantize::Srgb.apply3(p.x, p.y, p.z)).collect() } else { img.to_rgb8().into_raw() };
    Ok(Values { width, height, pixels, ldr })
}

/// idiff's thresholds: a pixel fails (warns) where its largest channel error exceeds `fail`
/// (`warn`); the comparison fails (warns) where more than `fail_percent` (`warn_percent`) of
/// the pixels do.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Thresholds {
    pub fail: f64,
    pub warn: f64,
    pub fail_percent: f64,
    pub warn_percent: f64,
}

impl Default for Thresholds {
    /// idiff's defaults.
    fn default() -> Self {
        Thresholds { fail: 1e-6, warn: f64::INFINITY, fail_percent: 0.0, warn_percent: 0.0 }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Verdict {
    Pass,
    Warn,
    Fail,
}

impl Verdict {
    /// idiff's exit codes: 0 pass, 1 warn, 2 fail.
    pub fn exit_code(self) -> i32 {
        match self {
            Verdict::Pass => 0,
            Verdict::Warn => 1,
            Verdict::Fail => 2,
        }
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    pub reference: PathBuf,
    pub test: PathBuf,
    pub width: u32,
    pub height: u32,
    pub metrics: Metrics,
    /// Mean of the squared errors over every channel; NaN where a pixel is NaN or infinite on
    /// one side only (see `difference`).
    #[serde(serialize_with = "figure")]
    pub mse: f64,
    /// Mean of (test - ref)^2 / (ref^2 + 0.01); NaN as `mse`.
    #[serde(serialize_with = "figure")]
    pub rel_mse: f64,
    /// 10 log10(1 / MSE): peak 1; inf for identical images, NaN where `mse` is.
    #[serde(serialize_with = "figure")]
    pub psnr_db: f64,
    /// Mean LDR FLIP (NVIDIA's, on the sRGB 8-bit images, 67 pixels per degree).
    #[serde(serialize_with = "figure")]
    pub flip_mean: f64,
    pub failing_pixels: usize,
    pub warning_pixels: usize,
    pub thresholds: Thresholds,
    pub verdict: Verdict,
}

/// What `compare_files` gives besides the figures: the FLIP error image (magma), and the
/// per-pixel absolute error (R G B, interleaved) where asked for.
pub struct Maps {
    pub flip: image::RgbImage,
    pub abs_error: Option<Vec<f32>>,
}

/// Compares `test` against `reference` (each file read once).
pub fn compare_files(reference: &Path, test: &Path, t: Thresholds, keep_error: bool) -> Result<(Comparison, Maps), CompareError> {
    let (r, g) = (read(reference)?, read(test)?);
    if (r.width, r.height) != (g.width, g.height) {
        return Err(CompareError::SizeMismatch {
            a: reference.into(),
            aw: r.width,
            ah: r.height,
            b: test.into(),
            bw: g.width,
            bh: g.height,
        });
    }
    let metrics = compare_values(&g.pixels, &r.pixels, Quantize::Round);
    let n = r.pixels.len().max(1) as f64;
    let (mut mse, mut rel) = (0.0, 0.0);
    let (mut failing, mut warning) = (0, 0);
    for (a, b) in g.pixels.iter().zip(&r.pixels) {
        let d = difference(*a, *b);
        mse += d.length_squared() / 3.0;
        rel += (0..3).map(|c| d[c] * d[c] / (b[c] * b[c] + 0.01)).sum::<f64>() / 3.0;
        // (glam's max_element would pass over a NaN channel: a NaN anywhere fails the pixel.)
        let e = if d.is_nan() { f64::INFINITY } else { d.abs().max_element() };
        failing += (e > t.fail) as usize;
        warning += (e > t.warn) as usize;
    }
    let (mse, rel_mse) = (mse / n, rel / n);
    let flip = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(r.width, r.height, &r.ldr),
        nv_flip::FlipImageRgb8::with_data(g.width, g.height, &g.ldr),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    let flip_mean = nv_flip::FlipPool::from_image(&flip).mean() as f64;
    let map = flip.apply_color_lut(&nv_flip::magma_lut());
    let map = image::RgbImage::from_raw(r.width, r.height, map.to_vec()).expect("3 bytes per pixel");
    let abs_error = keep_error.then(|| g.pixels.iter().zip(&r.pixels).flat_map(|(a, b)| (*a - *b).abs().as_vec3().to_array()).collect());
    let pct = |k: usize| 100.0 * k as f64 / n;
    let verdict = if pct(failing) > t.fail_percent {
        Verdict::Fail
    } else if pct(warning) > t.warn_percent {
        Verdict::Warn
    } else {
        Verdict::Pass
    };
    let c = Comparison {
        reference: reference.into(),
        test: test.into(),
        width: r.width,
        height: r.height,
        metrics,
        mse,
        rel_mse,
        psnr_db: psnr(mse),
        flip_mean,
        failing_pixels: failing,
        warning_pixels: warning,
        thresholds: t,
        verdict,
    };
    Ok((c, Maps { flip: map, abs_error }))
}

/// test - reference per channel; NaN where either side is NaN or infinite, unless both hold
/// the same value (NaN and NaN, or one infinity): a test that is not finite where its
/// reference is fails that pixel and poisons every mean it enters.
fn difference(test: DVec3, reference: DVec3) -> DVec3 {
    let channel = |t: f64, r: f64| {
        if t.is_finite() && r.is_finite() {
            t - r
        } else if t == r || (t.is_nan() && r.is_nan()) {
            0.0
        } else {
            f64::NAN
        }
    };
    DVec3::new(channel(test.x, reference.x), channel(test.y, reference.y), channel(test.z, reference.z))
}

/// 10 log10(1 / mse): inf for identical images, NaN for a NaN mse (`mse > 0.0` is false
/// for NaN, which made a NaN image "inf dB").
fn psnr(mse: f64) -> f64 {
    if mse.is_nan() {
        f64::NAN
    } else if mse > 0.0 {
        10.0 * (1.0 / mse).log10()
    } else {
        f64::INFINITY
    }
}

/// JSON has no NaN or infinity (serde_json writes both as null, which tells neither apart
/// from a missing figure): such a figure is the string "NaN", "inf" or "-inf".
fn figure<S: serde::Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    match *x {
        x if x.is_finite() => s.serialize_f64(x),
        x if x.is_nan() => s.serialize_str("NaN"),
        x => s.serialize_str(if x > 0.0 { "inf" } else { "-inf" }),
    }
}

/// The per-pixel absolute error (`Maps::abs_error`) as an EXR (R G B).
pub fn write_error_map(out: &Path, width: u32, height: u32, abs_error: &[f32]) -> crate::Result<()> {
    crate::exrfile::write(out, width, height, crate::exrfile::planar(&["R", "G", "B"], abs_error)?, Default::default())
}
