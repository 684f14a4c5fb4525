//! One layer of `compare`: its channels' statistics, MSE, relMSE, PSNR (by a named convention),
//! FLIP on colour layers, and the idiff verdict.
use crate::imageio::decode::{layer_of, Decoded, COLOUR};
use crate::imageio::radiance::Quantize;
use crate::lab::compare::{channel_stats, compare_values, ChannelStats, Metrics};
use crate::lab::images::{CompareError, Options, Verdict};
use glam::DVec3;
use serde::Serialize;

/// Which PSNR: shadelab's or OpenImageIO's (idiff's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
pub enum PsnrConvention {
    /// 10 log10(1 / MSE) over the colour channels (alpha left out), peak 1.
    Peak1,
    /// idiff's: every compared channel alpha included, 20 log10(peak / RMS) with the peak the
    /// largest value of the two images.
    Idiff,
}

#[derive(Clone, Debug, Serialize)]
pub struct NamedStats {
    pub channel: String,
    #[serde(flatten)]
    pub stats: ChannelStats,
}

#[derive(Clone, Debug, Serialize)]
pub struct LayerComparison {
    pub layer: String,
    /// The channels compared (present in both files).
    pub channels: Vec<String>,
    /// The layer's channels in one file only, not compared.
    pub not_compared: Vec<String>,
    /// diff's metrics (channels r g b, all; the 8-bit sRGB encoding): colour layers of R G B.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub metrics: Option<Metrics>,
    pub channel_stats: Vec<NamedStats>,
    /// Mean of the squared errors over the channels PSNR reads; NaN where a pixel is NaN or
    /// infinite on one side only.
    #[serde(serialize_with = "figure")]
    pub mse: f64,
    /// Mean of (test - ref)^2 / (ref^2 + 0.01); NaN as `mse`.
    #[serde(serialize_with = "figure")]
    pub rel_mse: f64,
    /// inf for identical images, NaN where `mse` is.
    #[serde(serialize_with = "figure")]
    pub psnr_db: f64,
    pub psnr_convention: PsnrConvention,
    pub psnr_definition: String,
    /// Mean FLIP of a colour layer (`flip_definition` says which FLIP).
    #[serde(serialize_with = "figure_opt", skip_serializing_if = "Option::is_none")]
    pub flip_mean: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flip_definition: Option<String>,
    /// HDR-FLIP's exposures: start and stop (stops), count.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flip_exposures: Option<(f64, f64, usize)>,
    pub failing_pixels: usize,
    pub warning_pixels: usize,
    pub verdict: Verdict,
}

/// The channels of `layer` that both files hold, in the reference's order, and those only one
/// holds.
fn shared_channels(r: &Decoded, t: &Decoded, layer: &str) -> (Vec<String>, Vec<String>) {
    let of = |d: &Decoded| -> Vec<String> { d.channels.iter().filter(|c| layer_of(&c.name) == layer).map(|c| c.name.clone()).collect() };
    let (a, b) = (of(r), of(t));
    let shared: Vec<String> = a.iter().filter(|n| b.contains(n)).cloned().collect();
    let alone = a.iter().chain(&b).filter(|n| !shared.contains(n)).cloned().collect();
    (shared, alone)
}

fn planes<'a>(d: &'a Decoded, names: &[String]) -> Vec<&'a [f64]> {
    names.iter().map(|n| d.channel(n).expect("a shared channel").values.as_slice()).collect()
}

/// RGB pixels of a colour layer (Y repeated for a grey one).
fn colour(d: &Decoded, names: &[String]) -> Option<Vec<DVec3>> {
    let has = |n: &str| names.iter().any(|x| x == n);
    let get = |n: &str| d.channel(n).map(|c| &c.values);
    if has("R") && has("G") && has("B") {
        let (r, g, b) = (get("R")?, get("G")?, get("B")?);
        Some((0..r.len()).map(|i| DVec3::new(r[i], g[i], b[i])).collect())
    } else if has("Y") {
        Some(get("Y")?.iter().map(|&y| DVec3::splat(y)).collect())
    } else {
        None
    }
}

type LayerResult = (LayerComparison, Option<image::RgbImage>, Option<(Vec<String>, Vec<f32>)>);

/// Compares one layer of `t` against `r`.
pub fn compare_layer(r: &Decoded, t: &Decoded, layer: &str, o: &Options, hdr: bool, keep_error: bool) -> Result<LayerResult, CompareError> {
    let (names, not_compared) = shared_channels(r, t, layer);
    if names.is_empty() {
        return Err(CompareError::Layer { message: format!("layer {layer}: no channel in both files ({})", not_compared.join(" ")) });
    }
    let (rc, tc) = (planes(r, &names), planes(t, &names));
    let n = r.width as usize * r.height as usize;
    let th = o.thresholds;
    // Alpha stays out of shadelab's PSNR and relMSE, unless it is all the layer holds.
    let alone = names.iter().all(|n| n == "A");
    let is_alpha: Vec<bool> = names.iter().map(|n| layer == COLOUR && n == "A" && !alone).collect();
    let Sums { sq, rel, peak, failing, warning } = sums(&rc, &tc, &is_alpha, th);
    let colour_count = is_alpha.iter().filter(|a| !**a).count().max(1) as f64;
    let nf = n.max(1) as f64;
    let mse = sq.iter().zip(&is_alpha).filter(|(_, a)| !**a).map(|(s, _)| s).sum::<f64>() / (nf * colour_count);
    let (psnr_db, psnr_definition) = match o.psnr {
        PsnrConvention::Peak1 => (psnr(mse, 1.0), format!("10 log10(1/MSE): {}, peak 1", colour_names(&names, &is_alpha))),
        PsnrConvention::Idiff => {
            let all = sq.iter().sum::<f64>() / (nf * names.len() as f64);
            (psnr(all, peak), format!("idiff's 20 log10(peak/RMS): {}, peak {peak} (the images' largest value)", names.join(" ")))
        }
    };
    let channel_stats = names
        .iter()
        .enumerate()
        .map(|(c, name)| NamedStats {
            channel: name.clone(),
            stats: channel_stats(&mut (0..n).map(|i| (tc[c][i], rc[c][i])).collect::<Vec<_>>()),
        })
        .collect();
    let (rgb_r, rgb_t) = (colour(r, &names), colour(t, &names));
    let (mut metrics, mut flip) = (None, None);
    if let (true, Some(a), Some(b)) = (layer == COLOUR, &rgb_r, &rgb_t) {
        // Levels of the sRGB encoding of both sides' linear values.
        metrics = names.iter().any(|x| x == "R").then(|| compare_values(b, a, Quantize::Srgb));
        flip = Some(crate::lab::images::flip::flip(r.width, r.height, a, b, hdr));
    }
    let abs_error = keep_error.then(|| {
        let v = (0..n).flat_map(|i| (0..names.len()).map(move |c| (i, c))).map(|(i, c)| (tc[c][i] - rc[c][i]).abs() as f32).collect();
        (names.clone(), v)
    });
    let pct = |k: usize| 100.0 * k as f64 / nf;
    let verdict = if pct(failing) > th.fail_percent {
        Verdict::Fail
    } else if pct(warning) > th.warn_percent {
        Verdict::Warn
    } else {
        Verdict::Pass
    };
    let c = LayerComparison {
        layer: layer.to_string(),
        channels: names.clone(),
        not_compared,
        metrics,
        channel_stats,
        mse,
        rel_mse: rel / nf,
        psnr_db,
        psnr_convention: o.psnr,
        psnr_definition,
        flip_mean: flip.as_ref().map(|f| f.mean),
        flip_definition: flip.as_ref().map(|f| f.definition.clone()),
        flip_exposures: flip.as_ref().and_then(|f| f.exposures),
        failing_pixels: failing,
        warning_pixels: warning,
        verdict,
    };
    Ok((c, flip.map(|f| f.map), abs_error))
}

/// Per-channel squared errors, the relMSE sum, the largest finite value (idiff's peak), and
/// the pixels over the fail and warn thresholds.
struct Sums {
    sq: Vec<f64>,
    rel: f64,
    peak: f64,
    failing: usize,
    warning: usize,
}

fn sums(rc: &[&[f64]], tc: &[&[f64]], is_alpha: &[bool], th: crate::lab::images::Thresholds) -> Sums {
    let mut s = Sums { sq: vec![0.0; rc.len()], rel: 0.0, peak: 0.0, failing: 0, warning: 0 };
    let colour_count = is_alpha.iter().filter(|a| !**a).count().max(1) as f64;
    for i in 0..rc.first().map_or(0, |c| c.len()) {
        let mut e_max = 0f64;
        for c in 0..rc.len() {
            let (a, b) = (tc[c][i], rc[c][i]);
            let d = difference(a, b);
            s.sq[c] += d * d;
            if !is_alpha[c] {
                s.rel += d * d / (b * b + 0.01) / colour_count;
            }
            // (f64::max would pass over a NaN channel: a NaN anywhere fails the pixel.)
            e_max = if d.is_nan() { f64::INFINITY } else { e_max.max(d.abs()) };
            s.peak = [a, b].iter().filter(|v| v.is_finite()).fold(s.peak, |p, v| p.max(*v));
        }
        s.failing += (e_max > th.fail) as usize;
        s.warning += (e_max > th.warn) as usize;
    }
    s
}

fn colour_names(names: &[String], is_alpha: &[bool]) -> String {
    names.iter().zip(is_alpha).filter(|(_, a)| !**a).map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(" ")
}

/// test - reference; NaN where either side is NaN or infinite, unless both hold the same
/// value (NaN and NaN, or one infinity): a test that is not finite where its reference is
/// fails that pixel and poisons every mean it enters.
fn difference(t: f64, r: f64) -> f64 {
    if t.is_finite() && r.is_finite() {
        t - r
    } else if t == r || (t.is_nan() && r.is_nan()) {
        0.0
    } else {
        f64::NAN
    }
}

/// 10 log10(peak^2 / mse): inf for identical images, NaN for a NaN mse (`mse > 0.0` is false
/// for NaN, which made a NaN image "inf dB").
fn psnr(mse: f64, peak: f64) -> f64 {
    if mse.is_nan() {
        f64::NAN
    } else if mse > 0.0 {
        10.0 * (peak * peak / mse).log10()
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

fn figure_opt<S: serde::Serializer>(x: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match x {
        Some(x) => figure(x, s),
        None => s.serialize_none(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn psnr_of_known_errors() {
        assert!((psnr(1e-4, 1.0) - 40.0).abs() < 1e-12);
        assert!((psnr(1e-4, 10.0) - 60.0).abs() < 1e-12);
        assert!(psnr(0.0, 1.0).is_infinite() && psnr(f64::NAN, 1.0).is_nan());
    }

    #[test]
    fn non_finite_differences_follow_the_rule() {
        assert_eq!(difference(f64::INFINITY, f64::INFINITY), 0.0);
        assert_eq!(difference(f64::NAN, f64::NAN), 0.0);
        assert!(difference(f64::NAN, 1.0).is_nan() && difference(1.0, f64::INFINITY).is_nan());
        assert_eq!(difference(0.75, 0.5), 0.25);
    }
}
