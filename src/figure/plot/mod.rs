//! Plots as PNG, drawn with plotters: line plots on linear or log axes, scatter panels with
//! Pareto fronts, polar lobes, and colour-mapped images with a colour bar. One embedded font
//! (DejaVu Sans), so that a plot looks the same on every machine, fonts installed or not.
//!
//! Axes are plain f64 coordinates in plot units (log10 of the value on a log axis) with tick
//! positions chosen here: round values (1, 2 or 5 times a power of ten) on linear axes,
//! decades on log axes (with 2 and 5 between them on short ones).
mod axis;
mod colorbar;
mod grid_sheet;
mod hemisphere;
mod labelled;
mod legend;
mod lines;
mod panels;
mod polar;
mod scatter;
mod sheet;

pub use axis::{Axis, Scale};
pub use colorbar::{heat_image, ramp, ColorBar, Grid, EXACT_ZERO};
pub use grid_sheet::grid_sheet;
pub use hemisphere::{hemisphere, Surface};
pub use labelled::{labelled_points, LabelledPlot, LabelledSeries};
pub use legend::{Entry, Marker};
pub use lines::{lines, y_axis, LinePlot, Mark, Series};
pub use panels::{heat_panels, HeatPanel};
pub use polar::{polar, PolarPlot};
pub use scatter::{pareto_front, scatter_panels, Panel, Point};
pub use sheet::{contact_sheet, thumbnail};

use crate::{Error, Result};
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;

/// The font family every plot uses, registered once from the embedded file.
pub(crate) const FAMILY: &str = "sans-serif";
static FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

fn ensure_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is compiled in: it parses, or the build is broken.
        assert!(plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok(), "the embedded DejaVu Sans parses");
    });
}

/// A text style of `px` pixels in the plot font.
pub(crate) fn font(px: f64) -> TextStyle<'static> {
    (FAMILY, px).into_font().into()
}

pub(crate) type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// A chart on two axes of ours (their ticks and labels).
pub(crate) type Chart<'a, 'b> = ChartContext<'a, BitMapBackend<'b>, Cartesian2d<axis::Ticked, axis::Ticked>>;

/// The look of a chart's axes: label and description sizes, and the grid's bold and light
/// colours (None: no grid, as over an image).
pub(crate) struct AxesStyle {
    pub label_px: f64,
    pub desc_px: f64,
    pub grid: Option<(RGBColor, RGBColor)>,
}

/// Builds the chart of `x` and `y` from `builder` (margins, caption and label areas already
/// set) and draws its axes: ticks where the axes put them, labels as they write them.
pub(crate) fn axes_chart<'a, 'b>(
    builder: &mut ChartBuilder<'a, 'b, BitMapBackend<'b>>,
    x: &Axis,
    y: &Axis,
    style: &AxesStyle,
) -> Result<Chart<'a, 'b>> {
    let mut chart = builder.build_cartesian_2d(x.coord(), y.coord()).map_err(draw_err)?;
    let (fx, fy) = (|v: &f64| x.label_of(*v), |v: &f64| y.label_of(*v));
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(&x.label)
        .y_desc(&y.label)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(font(style.label_px))
        .axis_desc_style(font(style.desc_px));
    match style.grid {
        Some((bold, light)) => mesh.bold_line_style(bold).light_line_style(light),
        None => mesh.disable_mesh(),
    };
    mesh.draw().map_err(draw_err)?;
    Ok(chart)
}

/// Draws onto a white `w` x `h` canvas with `draw` and writes it as PNG (atomically, sRGB).
pub(crate) fn render_png(path: &Path, (w, h): (u32, u32), draw: impl FnOnce(&Area) -> Result<()>) -> Result<()> {
    render_png_on(path, image::RgbImage::from_pixel(w, h, image::Rgb([255, 255, 255])), draw)
}

/// `render_png` over the pixels of `base` (a contact sheet's tiles).
pub(crate) fn render_png_on(path: &Path, base: image::RgbImage, draw: impl FnOnce(&Area) -> Result<()>) -> Result<()> {
    ensure_font();
    let (w, h) = base.dimensions();
    let mut buf = base.into_raw();
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw(&root).map_err(|e| match e {
            Error::Image { message, .. } => Error::Image { path: path.to_path_buf(), message },
            e => e,
        })?;
        root.present().map_err(|e| plot_error(path, e))?;
    }
    let img = image::RgbImage::from_raw(w, h, buf).expect("the buffer is w*h*3 bytes");
    crate::imageio::png::save_as(path, &img)
}

/// A drawing failure (plotters reports them as its own error type).
pub(crate) fn plot_error(path: &Path, e: impl std::fmt::Debug) -> Error {
    Error::Image { path: path.to_path_buf(), message: format!("drawing the plot failed: {e:?}") }
}

/// Inside `render_png`'s closure the path is not known yet; render_png fills it in.
pub(crate) fn draw_err(e: impl std::fmt::Debug) -> Error {
    plot_error(Path::new(""), e)
}

pub(crate) fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// Colour per precision, stable across plots.
pub fn series_color(name: &str) -> [u8; 3] {
    match name {
        "f16" => [230, 120, 30],
        "f32" => [40, 110, 220],
        "f64" => [30, 160, 70],
        _ => [120, 120, 120],
    }
}

/// Twelve distinguishable colours (Paul Tol's muted and bright schemes): one per series.
pub const PALETTE: [[u8; 3]; 12] = [
    [51, 34, 136],
    [136, 204, 238],
    [68, 170, 153],
    [17, 119, 51],
    [153, 153, 51],
    [221, 204, 119],
    [204, 102, 119],
    [136, 34, 85],
    [170, 68, 153],
    [238, 102, 51],
    [0, 119, 187],
    [90, 90, 90],
];
