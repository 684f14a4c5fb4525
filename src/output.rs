//! Radiance images and their files: 8-bit PNG in the convention's quantization, float EXR.
use crate::error::Result;
use crate::gbuffer::{save_as, GBuffer};
use crate::scene::Convention;
use glam::DVec3;
use image::{ImageBuffer, Rgba, RgbaImage};
use rayon::prelude::*;
use std::path::Path;

/// Linear radiance per pixel, row-major, background zero.
#[derive(Clone, Debug)]
pub struct Radiance {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<DVec3>,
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
            Quantize::Floor => (v * 255.0).floor() as u8,
            Quantize::Round => (v * 255.0).round() as u8,
            Quantize::Srgb => {
                let s = if v <= 0.0031308 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 };
                (s * 255.0).round() as u8
            }
        }
    }
}

impl Radiance {
    pub fn to_rgba8(&self, q: Quantize) -> RgbaImage {
        let w = self.width.max(1) as usize;
        let mut bytes = vec![255u8; self.pixels.len() * 4];
        // Rows in parallel: quantizing 2 M pixels is otherwise a visible part of a render.
        bytes.par_chunks_mut(4 * w).zip(self.pixels.par_chunks(w)).for_each(|(row, px)| {
            for (d, p) in row.chunks_exact_mut(4).zip(px) {
                d[0] = q.apply(p.x);
                d[1] = q.apply(p.y);
                d[2] = q.apply(p.z);
            }
        });
        ImageBuffer::from_raw(self.width, self.height, bytes).expect("4 bytes per pixel")
    }

    pub fn write_png(&self, path: &Path, q: Quantize) -> Result<()> {
        save_as(path, &self.to_rgba8(q))
    }

    /// RGBA f32 linear radiance, A = coverage.
    pub fn write_exr(&self, path: &Path, gb: &GBuffer) -> Result<()> {
        let img = ImageBuffer::<Rgba<f32>, _>::from_fn(self.width, self.height, |x, y| {
            let i = (y * self.width + x) as usize;
            let p = self.pixels[i].as_vec3();
            Rgba([p.x, p.y, p.z, gb.texels[i].covered() as u32 as f32])
        });
        save_as(path, &img)
    }

    pub fn zero(width: u32, height: u32) -> Radiance {
        Radiance {
            width,
            height,
            // Zeroed allocation: the OS hands out zero pages, nothing is written up front.
            pixels: bytemuck::zeroed_vec(width as usize * height as usize),
        }
    }
}
