//! Radiance images and their files: 8-bit PNG in the convention's quantization, float EXR.
use crate::error::Result;
use crate::gbuffer::GBuffer;
use crate::scene::Convention;
use glam::DVec3;
use image::{ImageBuffer, RgbImage, Rgba, RgbaImage};
use rayon::prelude::*;
use std::path::Path;
use std::sync::Arc;

/// Linear radiance of the covered pixels of a frame (the background is zero).
#[derive(Clone, Debug)]
pub struct Radiance {
    pub width: u32,
    pub height: u32,
    /// Row-major pixel index of each value, ascending: the G-buffer's `index`.
    pub index: Arc<[u32]>,
    /// One value per covered pixel, in `index` order.
    pub values: Vec<DVec3>,
}

/// How 8-bit values are made from radiance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantize {
    /// The framework's floor(clamp(v, 0, 1) * 255).
    Floor,
    /// round(clamp(v, 0, 1) * 255), linear.
    Round,
    /// The sRGB transfer curve, then rounded.
    Srgb,
}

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

/// The PNG encoding of a render: the convention's, with `--srgb` or `--linear` where they
/// apply (the exact convention); on the seed convention either flag is an error.
pub fn png_encoding(c: Convention, srgb: bool, linear: bool) -> std::result::Result<(Quantize, PngTag), String> {
    match (c, srgb, linear) {
        (Convention::Seed, false, false) => Ok((Quantize::Floor, PngTag::Untagged)),
        (Convention::Seed, ..) => Err(format!(
            "--{} applies to the exact convention; a seed-convention scene is written as the framework writes it (untagged floor(255 v))",
            if srgb { "srgb" } else { "linear" }
        )),
        (Convention::Exact, true, true) => Err("--srgb and --linear exclude each other".into()),
        (Convention::Exact, _, true) => Ok((Quantize::Round, PngTag::Linear)),
        (Convention::Exact, _, false) => Ok((Quantize::Srgb, PngTag::Srgb)),
    }
}

impl Quantize {
    pub fn for_convention(c: Convention, srgb: bool) -> Quantize {
        match (c, srgb) {
            (Convention::Seed, _) => Quantize::Floor,
            (Convention::Exact, false) => Quantize::Round,
            (Convention::Exact, true) => Quantize::Srgb,
        }
    }

    pub fn apply(self, v: f64) -> u8 {
        // NaN maps to 0 here as in clamp(NaN) on the GPU; the shading never produces one.
        let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
        match self {
            Quantize::Floor => floor_u8(v * 255.0),
            Quantize::Round => round_u8(v * 255.0),
            Quantize::Srgb => srgb_thresholds().partition_point(|&t| t <= v) as u8,
        }
    }

    /// One RGB triple.
    pub fn apply3(self, r: f64, g: f64, b: f64) -> [u8; 3] {
        [self.apply(r), self.apply(g), self.apply(b)]
    }
}

/// The sRGB encoding of v in [0, 1] as the formula gives it: the transfer curve, then rounded.
fn srgb_formula(v: f64) -> u8 {
    let s = if v <= 0.0031308 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 };
    round_u8(s * 255.0)
}

/// For each level k in 1..=255 the smallest v in [0, 1] that `srgb_formula` takes to k or
/// above, found by bisection over the bit patterns of non-negative doubles (ordered as the
/// values are). The formula is non-decreasing, so the number of thresholds at or below v is
/// its value, bit for bit: 8 comparisons instead of a pow per channel (a 1080p readback spent
/// 10 ms of its 13-18 in pow). `tests` check the two agree.
fn srgb_thresholds() -> &'static [f64; 255] {
    static T: std::sync::OnceLock<[f64; 255]> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        let mut t = [0.0; 255];
        for (k, slot) in t.iter_mut().enumerate() {
            let level = k as u8 + 1;
            let (mut lo, mut hi) = (0u64, 1f64.to_bits());
            // Invariant: formula(lo) < level <= formula(hi).
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if srgb_formula(f64::from_bits(mid)) >= level {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            *slot = f64::from_bits(hi);
        }
        t
    })
}

/// Writes (row-major pixel index, quantized triple) pairs into an RGB8 frame (quantizing is
/// the part worth doing in parallel; placing the triples is a copy).
pub fn place_rgb8<'a>(frame: &mut [u8], pixels: impl Iterator<Item = (u32, &'a [u8; 3])>) {
    for (i, c) in pixels {
        frame[3 * i as usize..3 * i as usize + 3].copy_from_slice(c);
    }
}

/// floor(y) for y in [0, 255] (truncation is the floor of a non-negative number).
fn floor_u8(y: f64) -> u8 {
    y as u8
}

/// round(y), halves away from zero, for y in [0, 255], without the libm call: y - trunc(y)
/// is exact in this range, so the comparison decides exactly as `f64::round` does.
fn round_u8(y: f64) -> u8 {
    let t = y as u8;
    t + (y - t as f64 >= 0.5) as u8
}

impl Radiance {
    /// 8-bit RGBA, background (0, 0, 0, 255).
    pub fn to_rgba8(&self, q: Quantize) -> RgbaImage {
        let mut img = RgbaImage::from_pixel(self.width, self.height, Rgba([0, 0, 0, 255]));
        let bytes: &mut [u8] = &mut img;
        for (&i, p) in self.index.iter().zip(&self.values) {
            let d = &mut bytes[4 * i as usize..4 * i as usize + 3];
            d.copy_from_slice(&[q.apply(p.x), q.apply(p.y), q.apply(p.z)]);
        }
        img
    }

    /// 8-bit RGB, background black: what the PNG holds (opaque, so no alpha channel; a
    /// zeroed frame plus the covered pixels, no pass over the whole image).
    pub fn to_rgb8(&self, q: Quantize) -> RgbImage {
        let mut bytes = vec![0u8; self.width as usize * self.height as usize * 3];
        let quantized: Vec<[u8; 3]> = self.values.par_iter().with_min_len(4096).map(|p| q.apply3(p.x, p.y, p.z)).collect();
        place_rgb8(&mut bytes, self.index.iter().copied().zip(&quantized));
        RgbImage::from_raw(self.width, self.height, bytes).expect("3 bytes per pixel")
    }

    /// The PNG into a batch of outputs renamed together.
    pub fn write_png_in(&self, batch: &mut crate::fsutil::Batch, path: &Path, q: Quantize, tag: PngTag) -> Result<()> {
        crate::gbuffer::save_png_in(batch, path, &self.to_rgb8(q), tag)
    }

    /// The EXR, RGBA f32 linear radiance with A = coverage, into a batch of outputs renamed
    /// together.
    pub fn write_exr_in(&self, batch: &mut crate::fsutil::Batch, path: &Path) -> Result<()> {
        let img = self.to_rgba32f();
        crate::exrfile::write_in(
            batch,
            path,
            self.width,
            self.height,
            crate::exrfile::planar(&["R", "G", "B", "A"], img.as_raw()),
            Default::default(),
        )
    }

    fn to_rgba32f(&self) -> ImageBuffer<Rgba<f32>, Vec<f32>> {
        let mut img = ImageBuffer::<Rgba<f32>, Vec<f32>>::new(self.width, self.height);
        for (&i, p) in self.index.iter().zip(&self.values) {
            let (x, y) = (i % self.width, i / self.width);
            let p = p.as_vec3();
            img.put_pixel(x, y, Rgba([p.x, p.y, p.z, 1.0]));
        }
        img
    }

    /// Zero radiance over the covered pixels of `gb`.
    pub fn zeros_like(gb: &GBuffer) -> Radiance {
        Radiance { width: gb.width, height: gb.height, index: gb.index.clone(), values: vec![DVec3::ZERO; gb.covered_count()] }
    }

    /// The whole frame, background zero (tests, comparisons with other images).
    pub fn dense(&self) -> Vec<DVec3> {
        let mut d = vec![DVec3::ZERO; self.width as usize * self.height as usize];
        for (&i, v) in self.index.iter().zip(&self.values) {
            d[i as usize] = *v;
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_srgb_table_is_the_formula() {
        let q = |v: f64| Quantize::Srgb.apply(v);
        // Every threshold and its neighbours (the places where the two could part).
        for &t in srgb_thresholds() {
            for v in [f64::from_bits(t.to_bits() - 1), t, f64::from_bits(t.to_bits() + 1)] {
                assert_eq!(q(v), srgb_formula(v), "at {v:e}");
            }
        }
        // Every f32 value in [0, 1] that a device writes, on a stride, and a dense f64 grid.
        let one = 1f32.to_bits();
        for bits in (0..=one).step_by(97) {
            let v = f32::from_bits(bits) as f64;
            assert_eq!(q(v), srgb_formula(v), "f32 {v:e}");
        }
        for k in 0..=1_000_000 {
            let v = k as f64 / 1e6;
            assert_eq!(q(v), srgb_formula(v), "{v}");
        }
        assert_eq!((q(-1.0), q(0.0), q(1.0), q(2.0), q(f64::NAN)), (0, 0, 255, 255, 0));
    }

    #[test]
    fn quantization_matches_floor_and_round_everywhere() {
        let mut cases: Vec<f64> = (0..=255 * 64).map(|k| k as f64 / (255.0 * 64.0)).collect();
        // Halves, their neighbours, the ends and beyond.
        for k in 0..=255 {
            let h = (k as f64 + 0.5) / 255.0;
            cases.extend([h, f64::from_bits(h.to_bits() - 1), f64::from_bits(h.to_bits() + 1)]);
        }
        cases.extend([0.0, -0.0, 1.0, -1.0, 2.0, 1e-300, f64::INFINITY, f64::NEG_INFINITY]);
        for v in cases {
            let c = v.clamp(0.0, 1.0);
            assert_eq!(Quantize::Floor.apply(v), (c * 255.0).floor() as u8, "{v:e}");
            assert_eq!(Quantize::Round.apply(v), (c * 255.0).round() as u8, "{v:e}");
        }
        assert_eq!(Quantize::Round.apply(f64::NAN), 0);
    }
}
