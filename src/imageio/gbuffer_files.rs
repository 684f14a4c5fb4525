//! The G-buffer's files: position, normal and depth as EXR with PNG previews in a directory,
//! or one multi-channel EXR with the camera's matrices.
use crate::error::{Error, Result};
use crate::imageio::png::save_in;
use crate::scene::gbuffer::{GBuffer, Texel, NO_MATERIAL};
use image::{ImageBuffer, Luma, Rgb, Rgba};
use std::path::Path;

/// The files `GBuffer::write_dir` writes into its directory.
pub const DIR_FILES: [&str; 6] = ["position.exr", "normal.exr", "depth.exr", "normal.png", "depth.png", "coverage.png"];

impl GBuffer {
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
