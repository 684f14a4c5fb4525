//! A pass's outputs read back in place from the mapped buffers: the radiance of the covered
//! pixels, the 8-bit image quantized straight from the outputs, and the raw outputs tests read.
use super::dispatch::PreparedPass;
use super::shadergen::Precision;
use super::timing::ms;
use super::upload::FrameScratch;
use crate::imageio::radiance::{quantize_chunk, Quantize, Radiance};
use crate::scene::gbuffer::GBuffer;
use crate::vk::GpuError;
use glam::DVec3;
use std::time::Instant;

impl PreparedPass<'_> {
    /// Every output in item order, read in place from the mapped buffers, as f64 with the w
    /// component (guard bits of point evaluations, 0 in the shading pass).
    fn for_each_output(&self, mut f: impl FnMut(DVec3, u32)) -> Result<(), GpuError> {
        for (_, output, _) in self.groups.iter().flat_map(|g| &g.chunks) {
            if self.sp.precision == Precision::F64 {
                output.with_contents(|src: &[[f64; 4]]| src.iter().for_each(|v| f(DVec3::new(v[0], v[1], v[2]), v[3] as u32)))?;
            } else {
                output.with_contents(|src: &[[f32; 4]]| {
                    src.iter().for_each(|v| f(DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64), v[3] as u32))
                })?;
            }
        }
        Ok(())
    }

    /// Every output's four components as f64, in item order (samplers' point evaluations).
    pub(super) fn read_all4(&self) -> Result<Vec<[f64; 4]>, GpuError> {
        let mut out = Vec::with_capacity(self.timing.invocations);
        for (_, output, _) in self.groups.iter().flat_map(|g| &g.chunks) {
            if self.sp.precision == Precision::F64 {
                output.with_contents(|src: &[[f64; 4]]| out.extend_from_slice(src))?;
            } else {
                output.with_contents(|src: &[[f32; 4]]| out.extend(src.iter().map(|v| v.map(f64::from))))?;
            }
        }
        Ok(out)
    }

    /// The 8-bit image straight from the mapped outputs, background black, without an f64
    /// radiance frame in between (what `render` writes when no EXR is asked for; the same
    /// bytes as `readback` + `Radiance::to_rgb8`).
    pub fn readback_rgb8(&mut self, gb: &GBuffer, q: Quantize) -> Result<image::RgbImage, GpuError> {
        let bytes = FrameScratch::image_bytes(gb)?;
        self.readback_rgb8_into(gb, q, bytes)
    }

    /// `readback_rgb8` into `bytes`: zeroed, 3 per pixel of the frame (FrameScratch::image).
    pub fn readback_rgb8_into(&mut self, gb: &GBuffer, q: Quantize, mut bytes: Vec<u8>) -> Result<image::RgbImage, GpuError> {
        let t = Instant::now();
        if bytes.len() != gb.pixel_count() * 3 {
            return Err(crate::vk::error_usage(format!("an 8-bit image of {} bytes for a {}x{} frame", bytes.len(), gb.width, gb.height)));
        }
        let mut at = 0;
        for (_, output, count) in self.groups.iter().flat_map(|g| &g.chunks) {
            let order = &self.order[at..at + *count as usize];
            at += *count as usize;
            self.timing.nonfinite += if self.sp.precision == Precision::F64 {
                output.with_contents(|src: &[[f64; 4]]| {
                    quantize_chunk(&mut bytes, gb, order, src, |v| (q.apply3(v[0], v[1], v[2]), v[..3].iter().all(|c| c.is_finite())))
                })?
            } else {
                output.with_contents(|src: &[[f32; 4]]| {
                    quantize_chunk(&mut bytes, gb, order, src, |v| (q.apply3_f32([v[0], v[1], v[2]]), v[..3].iter().all(|c| c.is_finite())))
                })?
            };
        }
        self.timing.readback_ms = ms(t);
        Ok(image::RgbImage::from_raw(gb.width, gb.height, bytes).expect("3 bytes per pixel"))
    }

    /// Fills every output buffer with NaN before a dispatch, so that a test can tell from the
    /// outputs alone which ones the shader wrote (one invocation per output).
    pub fn poison_outputs(&mut self) -> Result<(), GpuError> {
        for g in &mut self.groups {
            for (_, output, _) in &mut g.chunks {
                output.fill_with(|w: &mut [u32]| w.fill(0x7fc0_0000))?;
            }
        }
        Ok(())
    }

    /// Every output as the device wrote it, in output order (with compaction off, one per
    /// pixel of the frame, background included), for tests that look past the readback.
    pub fn raw_outputs(&mut self) -> Result<Vec<DVec3>, GpuError> {
        Ok(self.read_all()?.into_iter().map(|(v, _)| v).collect())
    }

    pub(super) fn read_all(&mut self) -> Result<Vec<(DVec3, u32)>, GpuError> {
        let t = Instant::now();
        let mut out = Vec::with_capacity(self.timing.invocations);
        self.for_each_output(|v, bits| out.push((v, bits)))?;
        self.timing.readback_ms = ms(t);
        Ok(out)
    }

    /// The radiance of the covered pixels: outputs scattered from the mapped buffers straight
    /// to their texels' places.
    pub fn readback(&mut self, gb: &GBuffer) -> Result<Radiance, GpuError> {
        let t = Instant::now();
        let mut img = Radiance::zeros_like(gb);
        let mut order = self.order.iter();
        let mut bad = 0;
        self.for_each_output(|v, _| {
            if let Some(&k) = order.next().filter(|&&k| k != u32::MAX) {
                bad += !v.is_finite() as usize;
                img.values[k as usize] = v;
            }
        })?;
        self.timing.nonfinite = bad;
        self.timing.readback_ms = ms(t);
        Ok(img)
    }
}
