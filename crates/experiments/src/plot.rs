//! Charts with plotters, each written twice: SVG (vector, text as text) and PNG
//! (bitmap, text drawn with the DejaVu Sans font embedded in this crate, so no
//! system font is needed). Line charts have axis labels with units and a legend.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::ExperimentError;

/// One line of a chart: a legend label and its points, with an optional
/// spread (`±` half-width per point) drawn as a shaded band.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// `(x, y)` points in x order.
    pub points: Vec<(f64, f64)>,
    /// Half-width of the band around each point (same length as `points`), or empty.
    pub spread: Vec<f64>,
    /// Drawn dashed: a reference level rather than a method.
    pub dashed: bool,
}

/// Axis titles (with units) and the chart title.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axes<'a> {
    /// Chart title.
    pub title: &'a str,
    /// x-axis title with its unit.
    pub x: &'a str,
    /// y-axis title with its unit.
    pub y: &'a str,
}

const PALETTE: [RGBColor; 7] = [
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
];

fn plot_err(path: &Path, e: impl std::fmt::Display) -> ExperimentError {
    ExperimentError::Plot {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// The `[min, max]` of `values` widened by 5 % (and to a unit range if flat).
fn padded(values: impl Iterator<Item = f64>, from_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    if from_zero {
        lo = lo.min(0.0);
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 };
    (lo - pad, hi + pad)
}

/// DejaVu Sans (Bitstream Vera licence, `assets/DejaVuSans-LICENSE.txt`), the
/// `sans-serif` of the figures: it draws the PNGs' text and sizes the SVGs'.
const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Registers [`FONT`] as plotters' `sans-serif` once per process.
fn register_sans_serif() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            register_font("sans-serif", FontStyle::Normal, FONT)
                .map_err(|_| "the embedded DejaVu Sans font does not parse".to_string())
        })
        .clone()
}

/// Draws one figure with `draw` into `<stem>.svg` and `<stem>.png`, `size`
/// pixels, on a white background; returns both paths. `draw` is called once per
/// format (a macro, because it must be generic over the drawing backend).
macro_rules! both_formats {
    ($stem:expr, $size:expr, |$area:ident| $draw:expr) => {{
        let stem: &std::path::Path = $stem;
        let svg = stem.with_extension("svg");
        let png = stem.with_extension("png");
        $crate::plot::register_font_for(&svg)?;
        {
            let $area = plotters::prelude::SVGBackend::new(&svg, $size).into_drawing_area();
            $crate::plot::paint(&$area, &svg, |$area| $draw)?;
        }
        {
            let $area = plotters::prelude::BitMapBackend::new(&png, $size).into_drawing_area();
            $crate::plot::paint(&$area, &png, |$area| $draw)?;
        }
        Ok::<_, $crate::ExperimentError>(vec![svg, png])
    }};
}
pub(crate) use both_formats;

/// Makes sure the font is registered before drawing into `path` (both backends
/// measure text with it).
pub(crate) fn register_font_for(path: &Path) -> Result<(), ExperimentError> {
    register_sans_serif().map_err(|reason| plot_err(path, reason))
}

/// Fills `area` white, draws into it and writes the file `path`.
pub(crate) fn paint<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    path: &Path,
    draw: impl FnOnce(&DrawingArea<DB, Shift>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>,
) -> Result<(), ExperimentError> {
    area.fill(&WHITE).map_err(|e| plot_err(path, e))?;
    draw(area).map_err(|e| plot_err(path, e))?;
    area.present().map_err(|e| plot_err(path, e))
}

/// Draws `series` as lines with markers (and shaded spreads), 800 × 560 px,
/// into `<stem>.svg` and `<stem>.png`; returns both paths.
pub fn line_chart(
    stem: &Path,
    axes: Axes<'_>,
    series: &[Series],
) -> Result<Vec<PathBuf>, ExperimentError> {
    both_formats!(stem, (800, 560), |area| draw_lines(area, axes, series))
}

fn draw_lines<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    axes: Axes<'_>,
    series: &[Series],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let xs = padded(
        series.iter().flat_map(|s| s.points.iter().map(|p| p.0)),
        false,
    );
    let ys = padded(
        series.iter().flat_map(|s| {
            s.points.iter().enumerate().flat_map(|(i, p)| {
                let w = s.spread.get(i).copied().unwrap_or(0.0);
                [p.1 - w, p.1 + w]
            })
        }),
        true,
    );
    let mut chart = ChartBuilder::on(area)
        .caption(axes.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(xs.0..xs.1, ys.0..ys.1)?;
    chart
        .configure_mesh()
        .x_desc(axes.x)
        .y_desc(axes.y)
        .axis_desc_style(("sans-serif", 16))
        .draw()?;
    for (k, s) in series.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        if s.spread.len() == s.points.len() && !s.points.is_empty() {
            let upper = s.points.iter().zip(&s.spread).map(|(p, w)| (p.0, p.1 + w));
            let lower = s
                .points
                .iter()
                .zip(&s.spread)
                .rev()
                .map(|(p, w)| (p.0, p.1 - w));
            chart.draw_series(std::iter::once(Polygon::new(
                upper.chain(lower).collect::<Vec<_>>(),
                color.mix(0.2).filled(),
            )))?;
        }
        let style = color.stroke_width(2);
        let drawn = if s.dashed {
            chart.draw_series(DashedLineSeries::new(s.points.iter().copied(), 8, 6, style))?
        } else {
            chart.draw_series(LineSeries::new(s.points.iter().copied(), style))?
        };
        let dashed = s.dashed;
        drawn.label(s.label.as_str()).legend(move |(x, y)| {
            // A dashed legend entry is two short strokes.
            let gap = if dashed { 4 } else { 0 };
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (8, 0)], style)
                + PathElement::new(vec![(8 + gap, 0), (20, 0)], style)
        });
        if s.points.len() <= 30 {
            chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
        }
    }
    draw_legend(&mut chart)
}

/// The legend of every figure: upper right, framed, on a near-opaque white.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
}
