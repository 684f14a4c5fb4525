//! `compare`: any two images, idiff's thresholds and exit statuses.
use super::diff::print_metrics;
use super::{parse_threshold, Outcome};
use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct CompareArgs {
    /// The reference image (PNG or EXR).
    reference: PathBuf,
    /// The image under test (PNG or EXR), the same size.
    test: PathBuf,
    /// A pixel fails where its largest channel error exceeds this (idiff's -fail).
    #[arg(long, default_value_t = 1e-6, value_parser = parse_threshold)]
    fail: f64,
    /// A pixel warns where its largest channel error exceeds this (idiff's -warn).
    #[arg(long, default_value_t = f64::INFINITY, value_parser = parse_threshold)]
    warn: f64,
    /// The comparison fails where more than this percentage of pixels fail (idiff's -failpercent).
    #[arg(long, default_value_t = 0.0, value_parser = parse_threshold)]
    fail_percent: f64,
    /// The comparison warns where more than this percentage of pixels warn.
    #[arg(long, default_value_t = 0.0, value_parser = parse_threshold)]
    warn_percent: f64,
    /// Write the per-pixel absolute error as an EXR.
    #[arg(long)]
    error_map: Option<PathBuf>,
    /// Write the FLIP error map (magma) as a PNG.
    #[arg(long)]
    flip: Option<PathBuf>,
    /// Print the result as one JSON object.
    #[arg(long)]
    json: bool,
    /// The layer to compare: RGBA (R G B A, or Y), a channel prefix (P for P.X P.Y P.Z, N),
    /// a plain channel (Z, materialId), or all. Default: RGBA where both files have it, else all.
    #[arg(long)]
    layer: Option<String>,
    /// PSNR's convention: peak1 (colour channels, peak 1) or idiff (every channel, peak = the
    /// images' largest value).
    #[arg(long, value_enum, default_value_t = shadelab::lab::images::PsnrConvention::Peak1)]
    psnr: shadelab::lab::images::PsnrConvention,
    /// Which FLIP: auto (HDR-FLIP for two EXRs, else LDR-FLIP), ldr or hdr.
    #[arg(long, value_enum, default_value_t = shadelab::lab::images::flip::FlipKind::Auto)]
    flip_kind: shadelab::lab::images::flip::FlipKind,
    /// How a PNG without sRGB or gAMA chunk is decoded: srgb or linear (seed-convention renders).
    #[arg(long, value_enum, default_value_t = shadelab::imageio::decode::Untagged::Srgb)]
    untagged_png: shadelab::imageio::decode::Untagged,
}

pub fn run(args: CompareArgs) -> Result<Outcome> {
    let CompareArgs {
        reference,
        test,
        fail,
        warn,
        fail_percent,
        warn_percent,
        error_map,
        flip,
        json,
        layer,
        psnr,
        flip_kind,
        untagged_png,
    } = args;
    let thresholds = shadelab::lab::images::Thresholds { fail, warn, fail_percent, warn_percent };
    let o = shadelab::lab::images::Options { thresholds, layer, psnr, flip: flip_kind, untagged_png, keep_error: error_map.is_some() };
    let mut inputs = shadelab::base::fsutil::Inputs::new("compare");
    inputs.add(&reference);
    inputs.add(&test);
    let terminal = error_map.iter().map(|p| ("--error-map", p)).chain(flip.iter().map(|p| ("--flip", p)));
    if let Err(e) = terminal.into_iter().try_for_each(|(option, p)| super::refuse_terminal_for(option, p)) {
        // Exit 4, as for an unreadable image: no comparison was made.
        return Ok(Outcome::Refused { message: e.to_string(), code: 4 });
    }
    if let Err(e) = error_map.iter().chain(&flip).try_for_each(|out| inputs.check_file(out)) {
        // Exit 4, as for an unreadable image: no comparison was made.
        return Ok(Outcome::Refused { message: e.to_string(), code: 4 });
    }
    let (c, maps) = match shadelab::lab::images::compare_files(&reference, &test, &o) {
        Ok(r) => r,
        Err(e) => return Ok(Outcome::Refused { message: e.to_string(), code: e.exit_code() }),
    };
    if let (Some(p), Some((names, e))) = (&error_map, &maps.abs_error) {
        shadelab::lab::images::write_error_map(p, c.width, c.height, names, e)?;
    }
    if let (Some(p), Some(map)) = (&flip, &maps.flip) {
        shadelab::imageio::png::save_as(p, map)?;
    }
    if json {
        println!("{}", c.to_json());
    } else {
        print_comparison(&c);
    }
    Ok(Outcome::Verdict(c.verdict.exit_code()))
}

fn print_comparison(c: &shadelab::lab::images::Comparison) {
    println!("{} against {} ({}x{}), both decoded to linear values:", c.test.display(), c.reference.display(), c.width, c.height);
    println!("  reference: {}\n  test: {}", c.decoding.reference, c.decoding.test);
    for l in &c.layers {
        let skipped = if l.not_compared.is_empty() { String::new() } else { format!(" (in one file only: {})", l.not_compared.join(" ")) };
        println!("layer {}: channels {}{skipped}", l.layer, l.channels.join(" "));
        if let Some(m) = &l.metrics {
            print_metrics("  diff's metrics (8-bit: the sRGB encoding)", m);
        } else {
            for s in &l.channel_stats {
                println!(
                    "  {:<10} max abs {:.3e}  rmse {:.3e}  nan {}  inf {}",
                    s.channel, s.stats.max_abs, s.stats.rmse, s.stats.nan, s.stats.inf
                );
            }
        }
        println!("MSE {:.3e}  relMSE {:.3e}  PSNR {:.2} dB [{}]", l.mse, l.rel_mse, l.psnr_db, l.psnr_definition);
        if let (Some(f), Some(d)) = (l.flip_mean, &l.flip_definition) {
            println!("FLIP {f:.3e} [{d}]");
        }
        let t = c.thresholds;
        println!("{} pixels over --fail {:e}, {} over --warn {:e}: {:?}", l.failing_pixels, t.fail, l.warning_pixels, t.warn, l.verdict);
    }
}
