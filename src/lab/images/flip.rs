//! NVIDIA's FLIP on linear RGB frames: LDR-FLIP (the clamped values, sRGB-encoded) and
//! HDR-FLIP (the paper's definition: the largest LDR-FLIP per pixel over a bracket of exposures
//! of the ACES-tone-mapped frames, the bracket from the reference's luminance). The nv-flip crate
//! computes LDR-FLIP alone, on 8-bit input: each exposure is therefore quantized to 8 bits,
//! where NVIDIA's tool keeps floats.
use crate::imageio::radiance::Quantize;
use glam::DVec3;
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
pub enum FlipKind {
    /// HDR-FLIP where both files are EXR, LDR-FLIP otherwise (as NVIDIA's tool chooses).
    Auto,
    Ldr,
    Hdr,
}

/// A FLIP result: its mean, the per-pixel error map (magma) and what was computed.
pub struct Flip {
    pub mean: f64,
    pub map: image::RgbImage,
    pub definition: String,
    /// HDR-FLIP's exposure bracket (start, stop, count).
    pub exposures: Option<(f64, f64, usize)>,
}

/// ACES as FLIP has it (0.6 pre-exposure folded in): (a x^2 + b x + c) / (d x^2 + e x + f).
const ACES: [f64; 6] = [0.6 * 0.6 * 2.51, 0.6 * 0.03, 0.0, 0.6 * 0.6 * 2.43, 0.6 * 0.59, 0.14];

fn aces(x: f64) -> f64 {
    let t = ACES;
    (x * x * t[0] + x * t[1] + t[2]) / (x * x * t[3] + x * t[4] + t[5])
}

fn luminance(p: DVec3) -> f64 {
    0.2126 * p.x + 0.7152 * p.y + 0.0722 * p.z
}

/// FLIP's exposure bracket: from the exposure that maps the largest reference luminance to
/// 0.85 after tone mapping to the one that maps the median there; at least two exposures, about
/// one per stop.
pub fn exposures(reference: &[DVec3]) -> (f64, f64, usize) {
    let t = 0.85;
    let (a, b, c) = (ACES[0] - t * ACES[3], ACES[1] - t * ACES[4], ACES[2] - t * ACES[5]);
    let d1 = -0.5 * (b / a);
    let x_max = d1 + (d1 * d1 - c / a).sqrt();
    let mut y: Vec<f64> = reference.iter().map(|p| luminance(*p)).filter(|v| !v.is_nan()).collect();
    if y.len() < 2 {
        return (0.0, 0.0, 2);
    }
    y.sort_by(f64::total_cmp);
    let m = y.len() / 2 - 1;
    // No lower than f32's epsilon, as NVIDIA's tool has it: a render on a black background
    // has median 0 (its bracket then runs to about 24 stops).
    let median = (0.5 * (y[m] + y[m + 1])).max(f32::EPSILON as f64);
    let y_max = y[y.len() - 1].max(f32::EPSILON as f64);
    let (start, stop) = ((x_max / y_max).log2(), (x_max / median).log2());
    let n = (stop - start).ceil().max(2.0);
    let n = if n.is_finite() { n as usize } else { 2 };
    (start, stop, n)
}

fn srgb8(p: &[DVec3], scale: f64, tone_map: bool) -> Vec<u8> {
    p.iter()
        .flat_map(|v| {
            let v = *v * scale;
            let m = |x: f64| if tone_map { aces(x) } else { x };
            Quantize::Srgb.apply3(m(v.x), m(v.y), m(v.z))
        })
        .collect()
}

fn ldr_map(w: u32, h: u32, r: &[u8], t: &[u8]) -> Vec<f32> {
    let f = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(w, h, r),
        nv_flip::FlipImageRgb8::with_data(w, h, t),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    f.to_vec()
}

/// FLIP of `test` against `reference` (linear RGB, row-major, `w` x `h`).
pub fn flip(w: u32, h: u32, reference: &[DVec3], test: &[DVec3], hdr: bool) -> Flip {
    let (errors, definition, bracket) = if hdr {
        let (start, stop, n) = exposures(reference);
        let step = if n > 1 { (stop - start) / (n - 1) as f64 } else { 0.0 };
        let mut max = vec![0f32; reference.len()];
        for i in 0..n {
            let scale = 2f64.powf(start + i as f64 * step);
            let e = ldr_map(w, h, &srgb8(reference, scale, true), &srgb8(test, scale, true));
            max.iter_mut().zip(e).for_each(|(m, e)| *m = m.max(e));
        }
        let d = format!("HDR-FLIP (ACES, {n} exposures {start:.2} to {stop:.2} stops, each sRGB 8-bit; 67 pixels per degree)");
        (max, d, Some((start, stop, n)))
    } else {
        let e = ldr_map(w, h, &srgb8(reference, 1.0, false), &srgb8(test, 1.0, false));
        (e, "LDR-FLIP (linear values clamped to [0,1], sRGB 8-bit; 67 pixels per degree)".to_string(), None)
    };
    let image = nv_flip::FlipImageFloat::with_data(w, h, &errors);
    let mean = errors.iter().map(|&e| e as f64).sum::<f64>() / errors.len().max(1) as f64;
    let map = image.apply_color_lut(&nv_flip::magma_lut());
    let map = image::RgbImage::from_raw(w, h, map.to_vec()).expect("3 bytes per pixel");
    Flip { mean, map, definition, exposures: bracket }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bracket_maps_the_extremes_to_085() {
        let px: Vec<DVec3> = [0.5, 1.0, 2.0, 8.0].iter().map(|&v| DVec3::splat(v)).collect();
        let (start, stop, n) = exposures(&px);
        // The largest luminance (8) at `start`, the median (1.5) at `stop`, tone-map to 0.85.
        assert!((aces(8.0 * 2f64.powf(start)) - 0.85).abs() < 1e-9);
        assert!((aces(1.5 * 2f64.powf(stop)) - 0.85).abs() < 1e-9);
        assert_eq!(n, ((stop - start).ceil() as usize).max(2));
    }

    #[test]
    fn identical_frames_score_zero() {
        let px: Vec<DVec3> = (0..64).map(|i| DVec3::new(i as f64 / 16.0, 0.5, 0.1)).collect();
        assert_eq!(flip(8, 8, &px, &px, true).mean, 0.0);
        assert_eq!(flip(8, 8, &px, &px, false).mean, 0.0);
    }
}
