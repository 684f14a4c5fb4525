//! `shadelab compare REF TEST`: any two images (PNG or EXR, any producer) compared with the
//! metrics of `diff` plus MSE, relMSE, PSNR and FLIP, with idiff's thresholds and exit codes.
//! One rule for every figure: each file is decoded to linear values by its own tags (an sRGB
//! PNG through the sRGB curve, a gAMA 1.0 PNG as is, an EXR as stored), and FLIP sees those
//! linear values sRGB-encoded, whichever file they came from.
pub mod flip;
pub mod layer;
use crate::imageio::decode::{Decoded, Untagged};
use crate::lab::images::flip::FlipKind;
pub use crate::lab::images::layer::{LayerComparison, PsnrConvention};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Why a comparison could not be made, with idiff's exit codes.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("{}: cannot read the image: {message}", path.display())]
    Unreadable { path: PathBuf, message: String },
    #[error("the images differ in size: {} is {}x{}, {} is {}x{}", a.display(), aw, ah, b.display(), bw, bh)]
    SizeMismatch { a: PathBuf, aw: u32, ah: u32, b: PathBuf, bw: u32, bh: u32 },
    /// A layer asked for that a file lacks, or layers without a channel in common.
    #[error("{message}")]
    Layer { message: String },
}

impl CompareError {
    /// idiff's: 3 for a size mismatch, 4 for a file that cannot be read (or lacks the layer).
    pub fn exit_code(&self) -> i32 {
        match self {
            CompareError::SizeMismatch { .. } => 3,
            CompareError::Unreadable { .. } | CompareError::Layer { .. } => 4,
        }
    }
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

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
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

/// What to compare and how.
#[derive(Clone, Debug)]
pub struct Options {
    pub thresholds: Thresholds,
    /// A layer's name (`RGBA`, `P`, `N`, `Z`, `materialId`, ...), `all`, or None: the colour
    /// layer where both files have one, else every layer.
    pub layer: Option<String>,
    pub psnr: PsnrConvention,
    pub flip: FlipKind,
    pub untagged_png: Untagged,
    /// Keep the per-pixel absolute error of the first layer compared.
    pub keep_error: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            thresholds: Thresholds::default(),
            layer: None,
            psnr: PsnrConvention::Peak1,
            flip: FlipKind::Auto,
            untagged_png: Untagged::Srgb,
            keep_error: false,
        }
    }
}

/// How each file was decoded.
#[derive(Clone, Debug, Serialize)]
pub struct Decoding {
    pub reference: String,
    pub test: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    pub reference: PathBuf,
    pub test: PathBuf,
    pub width: u32,
    pub height: u32,
    pub decoding: Decoding,
    pub thresholds: Thresholds,
    /// The worst of the layers' verdicts.
    pub verdict: Verdict,
    pub layers: Vec<LayerComparison>,
}

impl Comparison {
    /// The JSON form: one layer's figures at the top level (beside the files and the
    /// decoding); several layers as a `layers` list.
    pub fn to_json(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).expect("plain data");
        if self.layers.len() == 1 {
            let layer = v["layers"][0].take();
            let map = v.as_object_mut().expect("an object");
            map.remove("layers");
            if let serde_json::Value::Object(fields) = layer {
                map.extend(fields);
            }
        }
        v
    }
}

/// What `compare_files` gives besides the figures: the FLIP error image (magma) of the
/// first colour layer, and the first layer's per-pixel absolute error where asked for.
pub struct Maps {
    pub flip: Option<image::RgbImage>,
    /// (channel names, interleaved absolute errors).
    pub abs_error: Option<(Vec<String>, Vec<f32>)>,
}

fn load(path: &Path, untagged: Untagged) -> Result<Decoded, CompareError> {
    let unreadable = |message: String| CompareError::Unreadable { path: path.to_path_buf(), message };
    let bytes = crate::base::fsutil::read_input(path, 1 << 32).map_err(|e| unreadable(e.to_string()))?;
    crate::imageio::decode::read(&bytes, untagged).map_err(unreadable)
}

/// The layers to compare: the one asked for, every one (`all`), or by default the colour
/// layer where both files have it, else all the reference's layers that the test shares.
fn chosen_layers(r: &Decoded, t: &Decoded, asked: Option<&str>, paths: (&Path, &Path)) -> Result<Vec<String>, CompareError> {
    use crate::imageio::decode::{layers, COLOUR};
    let (lr, lt) = (layers(r), layers(t));
    let listed = |l: &[String]| l.join(", ");
    match asked {
        Some("all") | None => {
            // (A colour layer of alpha alone, as in a G-buffer, is no picture to default to.)
            let picture = |d: &Decoded| d.channel("Y").is_some() || ["R", "G", "B"].iter().all(|c| d.channel(c).is_some());
            if asked.is_none() && picture(r) && picture(t) {
                return Ok(vec![COLOUR.to_string()]);
            }
            let shared: Vec<String> = lr.iter().filter(|l| lt.contains(l)).cloned().collect();
            if shared.is_empty() {
                let message =
                    format!("no layer in common: {} has {}, {} has {}", paths.0.display(), listed(&lr), paths.1.display(), listed(&lt));
                return Err(CompareError::Layer { message });
            }
            Ok(shared)
        }
        Some(name) => {
            for (l, p) in [(&lr, paths.0), (&lt, paths.1)] {
                if !l.iter().any(|x| x == name) {
                    let message = format!("{} has no layer {name} (it has {})", p.display(), listed(l));
                    return Err(CompareError::Layer { message });
                }
            }
            Ok(vec![name.to_string()])
        }
    }
}

/// Compares `test` against `reference` (each file read once).
pub fn compare_files(reference: &Path, test: &Path, o: &Options) -> Result<(Comparison, Maps), CompareError> {
    let (r, g) = (load(reference, o.untagged_png)?, load(test, o.untagged_png)?);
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
    let hdr = match o.flip {
        FlipKind::Auto => r.is_float && g.is_float,
        k => k == FlipKind::Hdr,
    };
    let mut maps = Maps { flip: None, abs_error: None };
    let mut layers = Vec::new();
    for name in chosen_layers(&r, &g, o.layer.as_deref(), (reference, test))? {
        let keep = o.keep_error && layers.is_empty();
        let (c, flip, err) = crate::lab::images::layer::compare_layer(&r, &g, &name, o, hdr, keep)?;
        if maps.flip.is_none() {
            maps.flip = flip;
        }
        if err.is_some() {
            maps.abs_error = err;
        }
        layers.push(c);
    }
    let verdict = layers.iter().map(|l| l.verdict).max().unwrap_or(Verdict::Pass);
    let decoding = Decoding { reference: r.decoding.clone(), test: g.decoding.clone() };
    let c = Comparison {
        reference: reference.into(),
        test: test.into(),
        width: r.width,
        height: r.height,
        decoding,
        thresholds: o.thresholds,
        verdict,
        layers,
    };
    Ok((c, maps))
}

/// The per-pixel absolute error (`Maps::abs_error`) as an EXR, its channels named as the
/// layer's.
pub fn write_error_map(out: &Path, width: u32, height: u32, names: &[String], abs_error: &[f32]) -> crate::Result<()> {
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    crate::imageio::exr::write(out, width, height, crate::imageio::exr::planar(&names, abs_error)?, Default::default())
}
