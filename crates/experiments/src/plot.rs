//! Charts with plotters, each written twice: SVG (vector, text as text) and PNG
//! (bitmap, text drawn with the DejaVu Sans font embedded in this crate, so no
//! system font is needed). Line charts have axis labels with units and a legend.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::ExperimentError;

/// How a line is drawn, so that kinds of lines read apart without colour.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum LineStyle {
    /// Solid: the paper's methods.
    #[default]
    Solid,
    /// Dotted: our methods.
    Dotted,
    /// Dashed: reference levels (the planner, the bound, a target).
    Dashed,
}

/// One line of a chart: a legend label and its points, with an optional
/// spread (`±` half-width per point) drawn as a shaded band or error bars.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// `(x, y)` points in x order.
    pub points: Vec<(f64, f64)>,
    /// Half-width of the band around each point (same length as `points`), or empty.
    pub spread: Vec<f64>,
    /// Draw the spread as error bars with caps (a few points) instead of a
    /// shaded band (a curve).
    pub bars: bool,
    /// The line's style.
    pub style: LineStyle,
    /// Its colour, an index into the colour-blind-safe palette (Okabe and Ito
    /// 2008, plus grey: nine colours, taken modulo): give a method the same
    /// index in every figure.
    pub color: usize,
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
    /// The y values are counts: ticks at whole numbers only. (The x axis gets
    /// whole-number ticks whenever every x value is whole.)
    pub y_counts: bool,
}

/// Okabe and Ito's colour-blind-safe palette and grey, in the order the
/// figures use them (blue, vermillion, bluish green, orange, reddish purple,
/// sky blue, yellow, black, grey).
const PALETTE: [RGBColor; 9] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(230, 159, 0),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(240, 228, 66),
    RGBColor(0, 0, 0),
    RGBColor(153, 153, 153),
];

/// Colour `index` of the palette (taken modulo its length).
pub(crate) fn palette(index: usize) -> RGBColor {
    PALETTE[index % PALETTE.len()]
}

/// At most this many tick labels per axis.
const MAX_TICKS: usize = 10;

/// Tick labels for an axis spanning `range` that should show only whole
/// numbers: how many, so that their spacing is at least 1.
fn whole_ticks(range: (f64, f64)) -> usize {
    let span = (range.1 - range.0).floor().max(0.0) as usize;
    (span + 1).clamp(2, MAX_TICKS)
}

/// A tick label: whole numbers without decimals, others as plotters writes them.
fn tick_label(v: f64, whole: bool) -> String {
    if whole {
        format!("{v:.0}")
    } else {
        let text = format!("{v:.3}");
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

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

/// Pixels right of every plot kept for its legend, so that the legend never
/// covers data.
pub(crate) const LEGEND_WIDTH: u32 = 300;

/// Draws `series` as lines with markers (and shaded spreads), an 800 × 560
/// px plot with its legend to the right of it (1100 × 560 px in all), into
/// `<stem>.svg` and `<stem>.png`; returns both paths.
pub fn line_chart(
    stem: &Path,
    axes: Axes<'_>,
    series: &[Series],
) -> Result<Vec<PathBuf>, ExperimentError> {
    let ys = y_range(series);
    both_formats!(stem, (800 + LEGEND_WIDTH, 560), |area| draw_lines(
        area, axes, series, ys, true
    ))
}

/// Draws several charts side by side, 640 × 560 px each, on one y range,
/// the legend right of the last one (the panels share their lines' labels),
/// into `<stem>.svg` and `<stem>.png`; returns both paths.
pub fn panel_chart(
    stem: &Path,
    panels: &[(Axes<'_>, Vec<Series>)],
) -> Result<Vec<PathBuf>, ExperimentError> {
    let all: Vec<Series> = panels.iter().flat_map(|p| p.1.iter().cloned()).collect();
    let ys = y_range(&all);
    let n = panels.len().max(1) as u32;
    both_formats!(stem, (640 * n + LEGEND_WIDTH, 560), |area| {
        // The last panel is wider by the legend's room.
        let (left, last) = area.split_horizontally(640 * (n - 1));
        let lefts = if n > 1 {
            left.split_evenly((1, n as usize - 1))
        } else {
            Vec::new()
        };
        for (i, (axes, series)) in panels.iter().enumerate() {
            match lefts.get(i) {
                Some(a) => draw_lines(a, *axes, series, ys, false)?,
                None => draw_lines(&last, *axes, series, ys, true)?,
            }
        }
        Ok(())
    })
}

/// The y range of `series`, spreads included, from zero, padded.
fn y_range(series: &[Series]) -> (f64, f64) {
    padded(
        series.iter().flat_map(|s| {
            s.points.iter().enumerate().flat_map(|(i, p)| {
                let w = s.spread.get(i).copied().unwrap_or(0.0);
                [p.1 - w, p.1 + w]
            })
        }),
        true,
    )
}

/// One chart into `area` on the y range `ys`; with `legend`, the legend in
/// the [`LEGEND_WIDTH`] pixels right of the plot, which the chart keeps.
fn draw_lines<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    axes: Axes<'_>,
    series: &[Series],
    ys: (f64, f64),
    legend: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let xs = padded(
        series.iter().flat_map(|s| s.points.iter().map(|p| p.0)),
        false,
    );
    let (plot, legend_area) = if legend {
        split_legend(area)
    } else {
        area.split_horizontally(area.dim_in_pixel().0)
    };
    let mut chart = ChartBuilder::on(&plot)
        .caption(axes.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(xs.0..xs.1, ys.0..ys.1)?;
    let whole_x = series
        .iter()
        .flat_map(|s| s.points.iter())
        .all(|p| p.0.fract() == 0.0);
    let x_ticks = if whole_x { whole_ticks(xs) } else { MAX_TICKS };
    let y_ticks = if axes.y_counts {
        whole_ticks(ys)
    } else {
        MAX_TICKS
    };
    let x_label = move |v: &f64| tick_label(*v, whole_x);
    let y_label = move |v: &f64| tick_label(*v, axes.y_counts);
    chart
        .configure_mesh()
        .x_desc(axes.x)
        .y_desc(axes.y)
        .x_labels(x_ticks)
        .y_labels(y_ticks)
        .x_label_formatter(&x_label)
        .y_label_formatter(&y_label)
        .axis_desc_style(("sans-serif", 16))
        .draw()?;
    for s in series {
        let color = PALETTE[s.color % PALETTE.len()];
        if s.bars && s.spread.len() == s.points.len() {
            chart.draw_series(s.points.iter().zip(&s.spread).map(|(&(x, y), &w)| {
                ErrorBar::new_vertical(x, y - w, y, y + w, color.stroke_width(2), 10)
            }))?;
        } else if s.spread.len() == s.points.len() && !s.points.is_empty() {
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
        // Dotted lines a little wider, so they read as lines.
        let width = if s.style == LineStyle::Dotted { 3 } else { 2 };
        let style = color.stroke_width(width);
        let points = s.points.iter().copied();
        match s.style {
            LineStyle::Solid => chart.draw_series(LineSeries::new(points, style))?,
            LineStyle::Dotted => chart.draw_series(DashedLineSeries::new(points, 3, 4, style))?,
            LineStyle::Dashed => chart.draw_series(DashedLineSeries::new(points, 8, 6, style))?,
        };
        if s.points.len() <= 30 {
            chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
        }
    }
    if legend {
        let entries: Vec<(String, Glyph)> = series
            .iter()
            .map(|s| {
                let color = PALETTE[s.color % PALETTE.len()];
                (s.label.clone(), Glyph::Line(s.style, color))
            })
            .collect();
        draw_legend(&legend_area, &entries)?;
    }
    Ok(())
}

/// What a legend entry shows before its label.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Glyph {
    /// A line of this style and colour.
    Line(LineStyle, RGBColor),
    /// A filled dot.
    Dot(RGBColor),
    /// A ring.
    Ring(RGBColor),
    /// A filled box.
    Box(RGBColor),
}

/// Splits `area` into the plot and the [`LEGEND_WIDTH`] pixels right of it,
/// where [`draw_legend`] draws, so that the legend never covers data.
pub(crate) fn split_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
) -> (DrawingArea<DB, Shift>, DrawingArea<DB, Shift>) {
    let (w, _) = area.dim_in_pixel();
    area.split_horizontally(w.saturating_sub(LEGEND_WIDTH))
}

/// The legend of every figure: framed, one entry per line, at the top of
/// `area` (the strip [`split_legend`] keeps beside the plot).
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, Glyph)],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    if entries.is_empty() {
        return Ok(());
    }
    let (w, _) = area.dim_in_pixel();
    let (top, step) = (48, 18);
    let wrapped: Vec<Vec<String>> = entries.iter().map(|(l, _)| wrap(l, LEGEND_CHARS)).collect();
    // Every line, and half a line between entries.
    let lines: usize = wrapped.iter().map(Vec::len).sum();
    let bottom = top + 12 + step * lines as i32 + step / 2 * (entries.len() as i32 - 1);
    area.draw(&Rectangle::new([(4, top), (w as i32 - 8, bottom)], BLACK))?;
    let mut y = top + 6 + step / 2;
    for ((_, glyph), label) in entries.iter().zip(&wrapped) {
        let x = 12;
        match *glyph {
            Glyph::Line(line, color) => {
                // The line's pattern over 24 pixels, as four strokes.
                let strokes: [(i32, i32); 4] = match line {
                    LineStyle::Solid => [(0, 6), (6, 12), (12, 18), (18, 24)],
                    LineStyle::Dotted => [(0, 2), (7, 9), (14, 16), (21, 23)],
                    LineStyle::Dashed => [(0, 9), (15, 24), (24, 24), (24, 24)],
                };
                let width = if line == LineStyle::Dotted { 3 } else { 2 };
                for (a, b) in strokes {
                    area.draw(&PathElement::new(
                        vec![(x + a, y), (x + b, y)],
                        color.stroke_width(width),
                    ))?;
                }
            }
            Glyph::Dot(color) => area.draw(&Circle::new((x + 12, y), 5, color.filled()))?,
            Glyph::Ring(color) => area.draw(&Circle::new((x + 12, y), 5, color.stroke_width(1)))?,
            Glyph::Box(color) => area.draw(&Rectangle::new(
                [(x + 4, y - 4), (x + 20, y + 4)],
                color.filled(),
            ))?,
        }
        for (k, line) in label.iter().enumerate() {
            area.draw(&Text::new(
                line.as_str(),
                (x + 32, y - 7 + step * k as i32),
                ("sans-serif", 13).into_font(),
            ))?;
        }
        // A gap of half a line between entries.
        y += step * label.len() as i32 + step / 2;
    }
    Ok(())
}

/// Characters of a legend line: longer labels wrap at spaces.
const LEGEND_CHARS: usize = 38;

/// `text` in lines of at most `width` characters, broken at spaces (a
/// longer word keeps its own line).
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split(' ') {
        match lines.last_mut() {
            Some(line) if line.chars().count() + 1 + word.chars().count() <= width => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Legend labels wrap at spaces within the width, a long word alone.
    #[test]
    fn legend_labels_wrap_at_spaces() {
        assert_eq!(
            wrap("GreedyDeadline + BCD (ours)", 38),
            ["GreedyDeadline + BCD (ours)"]
        );
        assert_eq!(
            wrap(
                "DRL + BCD (paper's formulation) [served + 0.5 shaping], mean of 3 seeds",
                38
            ),
            [
                "DRL + BCD (paper's formulation)",
                "[served + 0.5 shaping], mean of 3",
                "seeds"
            ]
        );
        assert_eq!(
            wrap("a averyveryverylongword b", 5),
            ["a", "averyveryverylongword", "b"]
        );
    }

    /// Whole-number axes get one label per unit up to ten, never a fraction;
    /// other labels lose trailing zeros.
    #[test]
    fn ticks_of_counts_are_whole() {
        assert_eq!(whole_ticks((-0.2, 3.4)), 4);
        assert_eq!(whole_ticks((-2.5, 52.5)), MAX_TICKS);
        assert_eq!(whole_ticks((0.1, 0.3)), 2);
        assert_eq!(tick_label(50.0, true), "50");
        assert_eq!(tick_label(2.5, false), "2.5");
        assert_eq!(tick_label(0.125, false), "0.125");
        assert_eq!(tick_label(3.0, false), "3");
    }
}
