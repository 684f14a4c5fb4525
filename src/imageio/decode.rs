//! Reading any PNG or EXR as named channels of linear values: the png crate for PNG, the exr
//! crate for EXR (one codec per format). Each file is decoded by its own tags, so that a PNG
//! and an EXR of one render hold the same numbers.

/// One channel of a whole frame, row-major from the top.
pub struct Channel {
    pub name: String,
    pub values: Vec<f64>,
}

/// A decoded image: its channels and how they were decoded (said in `compare`'s output).
pub struct Decoded {
    pub width: u32,
    pub height: u32,
    pub channels: Vec<Channel>,
    pub decoding: String,
    /// Floating-point samples (an EXR): what makes `--flip-kind auto` choose HDR-FLIP.
    pub is_float: bool,
}

impl Decoded {
    pub fn channel(&self, name: &str) -> Option<&Channel> {
        self.channels.iter().find(|c| c.name == name)
    }
}

/// How an untagged PNG (no sRGB, gAMA or iCCP chunk) is read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
pub enum Untagged {
    /// As sRGB, what viewers assume.
    Srgb,
    /// As linear values (shadelab's seed-convention PNGs).
    Linear,
}

/// The PNG transfer function: what turns a sample in [0, 1] into linear radiance.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Transfer {
    Srgb,
    /// gAMA's exponent g (encoded = linear^g): linear = encoded^(1/g).
    Gamma(f64),
}

impl Transfer {
    fn decode(self, e: f64) -> f64 {
        match self {
            Transfer::Srgb => srgb_to_linear(e),
            Transfer::Gamma(1.0) => e,
            Transfer::Gamma(g) => e.powf(1.0 / g),
        }
    }
}

/// The sRGB curve's inverse (IEC 61966-2-1).
pub fn srgb_to_linear(e: f64) -> f64 {
    if e <= 0.04045 {
        e / 12.92
    } else {
        ((e + 0.055) / 1.055).powf(2.4)
    }
}

/// Decodes a PNG or EXR by its signature (the caller names the file in errors).
pub fn read(bytes: &[u8], untagged: Untagged) -> Result<Decoded, String> {
    if bytes.starts_with(b"\x89PNG") {
        read_png(bytes, untagged)
    } else if bytes.starts_with(&[0x76, 0x2f, 0x31, 0x01]) {
        read_exr(bytes)
    } else {
        Err("neither a PNG nor an OpenEXR file (no PNG or EXR signature)".to_string())
    }
}

fn read_png(bytes: &[u8], untagged: Untagged) -> Result<Decoded, String> {
    let mut d = png::Decoder::new(std::io::Cursor::new(bytes));
    // Palettes and bit depths under 8 expand to 8-bit samples, tRNS to an alpha channel.
    d.set_transformations(png::Transformations::EXPAND);
    let mut r = d.read_info().map_err(|e| e.to_string())?;
    let info = r.info();
    let (width, height) = (info.width, info.height);
    let (transfer, tag) = if info.srgb.is_some() {
        (Transfer::Srgb, "sRGB chunk: the sRGB curve".to_string())
    } else if let Some(g) = info.gama_chunk {
        let g = g.into_value() as f64;
        (Transfer::Gamma(g), format!("gAMA {g}: linear = value^(1/{g})"))
    } else if untagged == Untagged::Linear {
        (Transfer::Gamma(1.0), "untagged, read as linear (--untagged-png linear)".to_string())
    } else {
        (Transfer::Srgb, "untagged, read as sRGB (--untagged-png srgb)".to_string())
    };
    let buf_len = r.output_buffer_size().ok_or("the PNG is too large")?;
    crate::base::alloc::check_frame_fits(width, height, 8, "the PNG's pixels").map_err(|e| e.to_string())?;
    let mut buf = vec![0; buf_len];
    let frame = r.next_frame(&mut buf).map_err(|e| e.to_string())?;
    let names: &[&str] = match frame.color_type {
        png::ColorType::Grayscale => &["Y"],
        png::ColorType::GrayscaleAlpha => &["Y", "A"],
        png::ColorType::Rgb => &["R", "G", "B"],
        _ => &["R", "G", "B", "A"],
    };
    let sixteen = frame.bit_depth == png::BitDepth::Sixteen;
    let n = names.len();
    let sample = |k: usize| -> f64 {
        if sixteen {
            u16::from_be_bytes([buf[2 * k], buf[2 * k + 1]]) as f64 / 65535.0
        } else {
            buf[k] as f64 / 255.0
        }
    };
    let count = width as usize * height as usize;
    let channels = names
        .iter()
        .enumerate()
        .map(|(c, &name)| {
            // Alpha is linear coverage in every PNG, whatever the colour tags say.
            let decode = |e: f64| if name == "A" { e } else { transfer.decode(e) };
            Channel { name: name.to_string(), values: (0..count).map(|i| decode(sample(i * n + c))).collect() }
        })
        .collect();
    let depth = if sixteen { 16 } else { 8 };
    Ok(Decoded { width, height, channels, decoding: format!("PNG {depth}-bit {}, {tag}", names.join("")), is_float: false })
}

fn read_exr(bytes: &[u8]) -> Result<Decoded, String> {
    use exr::prelude::*;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_buffered(std::io::Cursor::new(bytes))
        .map_err(|e| e.to_string())?;
    let first = image.layer_data.first().ok_or("the EXR has no layer")?;
    let size = first.size;
    let mut channels = Vec::new();
    for layer in &image.layer_data {
        if layer.size != size {
            return Err(format!("the EXR's parts differ in size ({}x{} and {}x{})", size.0, size.1, layer.size.0, layer.size.1));
        }
        // A multi-part file's part name prefixes its channels, as OpenImageIO reads them.
        let part = layer.attributes.layer_name.as_ref().map(|t| format!("{t}."));
        for c in &layer.channel_data.list {
            let values: Vec<f64> = match &c.sample_data {
                FlatSamples::F16(v) => v.iter().map(|x| x.to_f64()).collect(),
                FlatSamples::F32(v) => v.iter().map(|&x| x as f64).collect(),
                // u32 (an id) is exact in f64, not in f32.
                FlatSamples::U32(v) => v.iter().map(|&x| x as f64).collect(),
            };
            channels.push(Channel { name: format!("{}{}", part.clone().unwrap_or_default(), c.name), values });
        }
    }
    // EXR stores channels sorted by name (A B G R): R G B A and X Y Z read better.
    channels.sort_by_key(|c| (layer_of(&c.name).to_string(), rank(&c.name), c.name.clone()));
    let list = channels.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(" ");
    Ok(Decoded { width: size.0 as u32, height: size.1 as u32, channels, decoding: format!("EXR {list}, linear as stored"), is_float: true })
}

/// The layer a channel belongs to: the name before its last dot (`P` of `P.X`); R G B A Y
/// form the colour layer `RGBA`; any other plain name (`Z`, `materialId`) is a layer alone.
pub fn layer_of(channel: &str) -> &str {
    match channel.rsplit_once('.') {
        Some((layer, _)) => layer,
        None if matches!(channel, "R" | "G" | "B" | "A" | "Y") => COLOUR,
        None => channel,
    }
}

/// A channel's place within its layer: R G B A, X Y Z, then by name.
fn rank(name: &str) -> usize {
    let last = name.rsplit('.').next().unwrap_or(name);
    ["R", "G", "B", "A", "X", "Y", "Z"].iter().position(|&x| x == last).unwrap_or(7)
}

/// The colour layer's name.
pub const COLOUR: &str = "RGBA";

/// The layers of `d`, in the order of their first channel.
pub fn layers(d: &Decoded) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for c in &d.channels {
        let l = layer_of(&c.name);
        if !v.iter().any(|x| x == l) {
            v.push(l.to_string());
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn channels_fall_into_layers() {
        assert_eq!(layer_of("P.X"), "P");
        assert_eq!(layer_of("diffuse.N.X"), "diffuse.N");
        assert_eq!(layer_of("G"), COLOUR);
        assert_eq!(layer_of("Z"), "Z");
        assert_eq!(layer_of("materialId"), "materialId");
    }

    #[test]
    fn the_srgb_inverse_undoes_the_encoding() {
        // Every 8-bit level decodes to a value that encodes to the same level.
        for k in 0..=255u8 {
            let v = srgb_to_linear(k as f64 / 255.0);
            assert_eq!(crate::imageio::radiance::Quantize::Srgb.apply(v), k, "level {k}");
        }
    }
}
