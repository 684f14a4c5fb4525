//! Radiance images and their files: 8-bit PNG in the convention's quantization, float EXR.
use crate::error::Result;
use crate::imageio::png::PngTag;
use crate::scene::gbuffer::GBuffer;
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

    /// `apply` of an f32 (what an f16 or f32 pass writes), byte for byte: sRGB by one table
    /// lookup and one comparison instead of the bisection.
    pub fn apply_f32(self, v: f32) -> u8 {
        match self {
            Quantize::Srgb => srgb_f32(v),
            _ => self.apply(v as f64),
        }
    }

    /// One f32 RGB triple.
    pub fn apply3_f32(self, [r, g, b]: [f32; 3]) -> [u8; 3] {
        [self.apply_f32(r), self.apply_f32(g), self.apply_f32(b)]
    }
}

/// The sRGB curve (IEC 61966-2-1) of a linear value in [0, 1].
pub fn linear_to_srgb(v: f64) -> f64 {
    if v <= 0.0031308 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// f32 values fall into buckets of their top bits (sign, exponent, 8 mantissa bits: 1/256 of
/// an octave). sRGB levels are at least 3e-4 apart, more than the widest bucket below 1 holds,
/// so no bucket spans more than one threshold.
const SRGB_BUCKET_SHIFT: u32 = 15;

/// One bucket: the level of its smallest value, and the smallest f32 at or above the next
/// threshold where that lies inside the bucket (else +inf).
#[derive(Clone, Copy)]
struct SrgbBucket {
    next: f32,
    base: u8,
}

/// The buckets from the one that holds the first threshold (below it every value is level 0)
/// up to 1.0, and that first bucket's index.
fn srgb_buckets() -> &'static (Vec<SrgbBucket>, u32) {
    static B: std::sync::OnceLock<(Vec<SrgbBucket>, u32)> = std::sync::OnceLock::new();
    B.get_or_init(|| {
        let t = srgb_thresholds();
        let level = |v: f32| Quantize::Srgb.apply(v as f64);
        let first = (t[0] as f32).to_bits() >> SRGB_BUCKET_SHIFT;
        let end = 1f32.to_bits() >> SRGB_BUCKET_SHIFT;
        let buckets = (first..end)
            .map(|b| {
                let lo = f32::from_bits(b << SRGB_BUCKET_SHIFT);
                let hi = f32::from_bits(((b + 1) << SRGB_BUCKET_SHIFT) - 1);
                let base = level(lo);
                let next = match level(hi) - base {
                    0 => f32::INFINITY,
                    1 => {
                        // The smallest f32 >= the threshold: for an f32 v, v >= it exactly
                        // when v as f64 >= the threshold.
                        let t = t[base as usize];
                        let f = t as f32;
                        if (f as f64) < t {
                            f.next_up()
                        } else {
                            f
                        }
                    }
                    n => unreachable!("an sRGB bucket at {lo:e} spans {n} levels"),
                };
                SrgbBucket { next, base }
            })
            .collect();
        (buckets, first)
    })
}

/// `Quantize::Srgb.apply(v as f64)` by the bucket table.
fn srgb_f32(v: f32) -> u8 {
    // NaN, zeros and negatives are level 0, like clamp(NaN) on the GPU.
    if v.is_nan() || v <= 0.0 {
        return 0;
    }
    if v >= 1.0 {
        return 255;
    }
    let (buckets, first) = srgb_buckets();
    match (v.to_bits() >> SRGB_BUCKET_SHIFT).checked_sub(*first) {
        None => 0,
        Some(i) => {
            let b = buckets[i as usize];
            b.base + (v >= b.next) as u8
        }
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

/// One chunk's outputs (`order`: the texel of each) into the 8-bit `frame`; `quantize` gives
/// an output's bytes and whether it was finite. Returns how many were NaN or Inf. Outputs in
/// texel order (one material, or one pipeline) are quantized straight into the frame in
/// parallel over bands of rows; others are quantized, then placed.
pub(crate) fn quantize_chunk<V: Sync>(
    frame: &mut [u8],
    gb: &GBuffer,
    order: &[u32],
    src: &[V],
    quantize: impl Fn(&V) -> ([u8; 3], bool) + Sync,
) -> usize {
    if let Some(first) = contiguous(order) {
        return quantize_into_frame(frame, gb.width as usize, &gb.index[first..first + order.len()], src, quantize);
    }
    let (quantized, bad) = quantize_outputs(src, quantize);
    let covered = order.iter().zip(&quantized).filter(|(&k, _)| k != u32::MAX);
    place_rgb8(frame, covered.map(|(&k, c)| (gb.index[k as usize], c)));
    bad
}

/// The first texel of `order` where it is a run of consecutive texels (first, first + 1, ...).
fn contiguous(order: &[u32]) -> Option<usize> {
    let first = *order.first()?;
    (first != u32::MAX && order.iter().zip(first..).all(|(&o, k)| o == k)).then_some(first as usize)
}

/// Quantizes `src[k]` into pixel `pix[k]` of the 8-bit RGB `frame` (`pix` ascending, one per
/// output), in parallel over bands of rows; returns how many outputs were NaN or Inf.
fn quantize_into_frame<V: Sync>(
    frame: &mut [u8],
    w: usize,
    pix: &[u32],
    src: &[V],
    quantize: impl Fn(&V) -> ([u8; 3], bool) + Sync,
) -> usize {
    const ROWS: usize = 16;
    frame
        .par_chunks_mut(3 * w * ROWS)
        .enumerate()
        .map(|(c, band)| {
            let lo = c * w * ROWS;
            let hi = lo + band.len() / 3;
            let (a, b) = (pix.partition_point(|&i| (i as usize) < lo), pix.partition_point(|&i| (i as usize) < hi));
            let mut bad = 0;
            for (&i, v) in pix[a..b].iter().zip(&src[a..b]) {
                let (bytes, ok) = quantize(v);
                bad += !ok as usize;
                let o = 3 * (i as usize - lo);
                band[o..o + 3].copy_from_slice(&bytes);
            }
            bad
        })
        .sum()
}

/// Quantized RGB triples of device outputs, in parallel, and how many were not finite.
fn quantize_outputs<V: Sync>(src: &[V], quantize: impl Fn(&V) -> ([u8; 3], bool) + Sync) -> (Vec<[u8; 3]>, usize) {
    let out: Vec<([u8; 3], bool)> = src.par_iter().with_min_len(4096).map(&quantize).collect();
    let bad = out.iter().filter(|(_, ok)| !*ok).count();
    (out.into_iter().map(|(c, _)| c).collect(), bad)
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
    pub fn to_rgb8(&self, q: Quantize) -> Result<RgbImage> {
        let (w, h) = (self.width, self.height);
        let mut bytes = crate::base::alloc::zeroed_or_error(w as usize * h as usize * 3, &format!("the {w}x{h} 8-bit image"))?;
        let mut quantized: Vec<[u8; 3]> = Vec::new();
        quantized
            .try_reserve_exact(self.values.len())
            .map_err(|_| crate::base::alloc::out_of_memory("the quantized pixels", self.values.len() * 3))?;
        quantized.par_extend(self.values.par_iter().with_min_len(4096).map(|p| q.apply3(p.x, p.y, p.z)));
        place_rgb8(&mut bytes, self.index.iter().copied().zip(&quantized));
        Ok(RgbImage::from_raw(w, h, bytes).expect("3 bytes per pixel"))
    }

    /// The PNG into a batch of outputs renamed together.
    pub fn write_png_in(
        &self,
        batch: &mut crate::base::fsutil::Batch,
        path: &Path,
        q: Quantize,
        tag: PngTag,
        text: &[(&str, String)],
    ) -> Result<()> {
        crate::imageio::png::save_png_text_in(batch, path, &self.to_rgb8(q)?, tag, text)
    }

    /// The 16-bit PNG (`--png16`): sRGB-encoded (`PngTag::Srgb`) or linear (`PngTag::Linear`)
    /// values, round(65535 v) after clamping to [0, 1].
    pub fn write_png16_in(&self, batch: &mut crate::base::fsutil::Batch, path: &Path, tag: PngTag, text: &[(&str, String)]) -> Result<()> {
        crate::base::alloc::check_frame_fits(self.width, self.height, 6, "the 16-bit PNG")?;
        let mut bytes = vec![0u8; self.width as usize * self.height as usize * 6];
        let encode = |v: f64| -> [u8; 2] {
            let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
            let e = if tag == PngTag::Srgb { linear_to_srgb(v) } else { v };
            ((e * 65535.0).round() as u16).to_be_bytes()
        };
        for (&i, p) in self.index.iter().zip(&self.values) {
            let at = i as usize * 6;
            for c in 0..3 {
                bytes[at + 2 * c..at + 2 * c + 2].copy_from_slice(&encode(p[c]));
            }
        }
        let spec = crate::imageio::png::PngSpec { color: png::ColorType::Rgb, sixteen: true, tag, filter: png::Filter::Paeth };
        crate::imageio::png::save_png_bytes_in(batch, path, (self.width, self.height), &bytes, spec, text)
    }

    /// The EXR, RGBA f32 linear radiance with A = coverage, into a batch of outputs renamed
    /// together.
    pub fn write_exr_in(&self, batch: &mut crate::base::fsutil::Batch, path: &Path, attrs: crate::imageio::exr::Attributes) -> Result<()> {
        let img = self.to_rgba32f()?;
        crate::imageio::exr::write_in(
            batch,
            path,
            self.width,
            self.height,
            crate::imageio::exr::planar(&["R", "G", "B", "A"], img.as_raw())?,
            attrs,
        )
    }

    fn to_rgba32f(&self) -> Result<ImageBuffer<Rgba<f32>, Vec<f32>>> {
        let (w, h) = (self.width, self.height);
        let data = crate::base::alloc::zeroed_or_error(w as usize * h as usize * 4, &format!("the {w}x{h} RGBA f32 frame"))?;
        let mut img = ImageBuffer::<Rgba<f32>, Vec<f32>>::from_raw(w, h, data).expect("4 floats per pixel");
        for (&i, p) in self.index.iter().zip(&self.values) {
            let (x, y) = (i % self.width, i / self.width);
            let p = p.as_vec3();
            img.put_pixel(x, y, Rgba([p.x, p.y, p.z, 1.0]));
        }
        Ok(img)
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
    fn quantized_outputs_count_what_is_not_finite() {
        let src = [[0.5f32, 0.25, 1.0, 0.0], [f32::NAN, 0.0, 0.0, 0.0], [0.0, f32::INFINITY, 0.0, 0.0], [2.0, -1.0, 0.0, 0.0]];
        let (q, bad) = quantize_outputs(&src, |v| (Quantize::Round.apply3_f32([v[0], v[1], v[2]]), v[..3].iter().all(|c| c.is_finite())));
        assert_eq!(bad, 2);
        assert_eq!(q[0], [128, 64, 255]);
        assert_eq!(q[3], [255, 0, 0]);
    }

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
    fn the_f32_srgb_buckets_are_the_formula() {
        let check = |v: f32| assert_eq!(Quantize::Srgb.apply_f32(v), srgb_formula((v as f64).clamp(0.0, 1.0)), "f32 {v:e}");
        // Where the two could part: every threshold and every bucket edge, with neighbours.
        let near = |bits: u32| (bits.saturating_sub(2)..=bits + 2).for_each(|b| check(f32::from_bits(b)));
        for &t in srgb_thresholds() {
            near((t as f32).to_bits());
        }
        for b in 0..=(1f32.to_bits() >> SRGB_BUCKET_SHIFT) {
            near(b << SRGB_BUCKET_SHIFT);
        }
        // And every f32 in [0, 1] on a stride, subnormals, beyond 1, negatives and NaN.
        (0..=1f32.to_bits() + 4096).step_by(89).for_each(|b| check(f32::from_bits(b)));
        [f32::MIN_POSITIVE, 1e-40, 2.0, f32::INFINITY, f32::MAX].into_iter().for_each(check);
        for v in [-0.0, -1e-30, -0.5, -1.0, f32::NEG_INFINITY, f32::NAN, -f32::NAN] {
            assert_eq!(Quantize::Srgb.apply_f32(v), 0, "{v:e}");
        }
        // Floor and round keep their f64 path.
        for v in [0.5f32, 0.3, 1.0 / 255.0, 0.999] {
            assert_eq!(Quantize::Floor.apply_f32(v), Quantize::Floor.apply(v as f64));
            assert_eq!(Quantize::Round.apply_f32(v), Quantize::Round.apply(v as f64));
        }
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
