//! SVG charts for run reports: a line chart (one line per series, error bars where a series has
//! them) and a grouped bar chart (one bar per group and category, whiskers where a bar has an
//! interval).
//!
//! Every chart is drawn with `plotters`' SVG backend into a `String` of [`SIZE_PX`], the size the
//! pages show it at (1:1: an `<img>` at its natural size, a report's inline SVG), so that its text
//! is the size it is written at: tick labels, legend and axis titles 14 px, the title 16 px, never
//! below 12 px on screen. The picture is a column of three parts ([`frame`]): the title, wrapped to
//! the width so that it is never clipped ([`super::text`]); the plot; and the legend in rows under
//! the plot, outside the data it names. Text is emitted as SVG `<text>` (the viewer picks the
//! font), so no font files are needed. Non-finite values are skipped rather than drawn; a chart
//! with nothing finite to show is [`ReportError::NoData`], and [`notice_svg`] draws a chart's
//! frame that says why it holds no lines.

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::text::{width_px, wrap};
use super::ReportError;

/// Picture size of every chart, in pixels: the size the pages show it at.
pub const SIZE_PX: (u32, u32) = (640, 420);

/// The title's font size (SVG px).
pub(super) const TITLE_PX: f64 = 16.0;
/// Axis titles ("angle (deg)").
pub(super) const AXIS_DESC_PX: f64 = 14.0;
/// Tick labels.
pub(super) const TICK_PX: f64 = 14.0;
/// Legend entries.
pub(super) const LEGEND_PX: f64 = 14.0;
/// The height of a line of the title or of the legend.
const LINE_PX: i32 = 20;
/// Space at the picture's edges.
const EDGE_PX: i32 = 10;

/// Series colours (cycled when there are more series than colours).
pub(super) const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// A text style of `px` SVG pixels: plotters writes `size / 1.24` as the SVG font size.
pub(super) fn font(px: f64) -> TextStyle<'static> {
    TextStyle::from(("sans-serif", px * 1.24).into_font())
}

/// How a legend entry shows its series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Swatch {
    /// A line (a line chart's series).
    Line,
    /// A filled box (a bar group).
    Box,
    /// A dot of this radius (a scatter group).
    Dot(u32),
    /// A whisker: what the black intervals are.
    Whisker,
}

/// One entry of a legend.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct LegendItem {
    /// What it names.
    pub name: String,
    /// Its colour.
    pub colour: RGBColor,
    /// How it shows.
    pub swatch: Swatch,
}

/// The legend's entries placed in rows across `width`: per row, (entry, x).
fn legend_rows(items: &[LegendItem], width: i32) -> Vec<Vec<(usize, i32)>> {
    let mut rows: Vec<Vec<(usize, i32)>> = Vec::new();
    let mut x = EDGE_PX;
    for (i, item) in items.iter().enumerate() {
        let w = 28 + width_px(&item.name, LEGEND_PX).ceil() as i32 + 18;
        if rows.is_empty() || (x + w > width - EDGE_PX && x > EDGE_PX) {
            rows.push(Vec::new());
            x = EDGE_PX;
        }
        rows.last_mut().expect("a row").push((i, x));
        x += w;
    }
    rows
}

/// Draws a picture's frame on `root`: white, `title` wrapped over the top, `legend` in rows along
/// the bottom; returns the area between them, for the plot.
pub(super) fn frame<'a>(
    root: &DrawingArea<SVGBackend<'a>, Shift>,
    title: &str,
    legend: &[LegendItem],
) -> Result<DrawingArea<SVGBackend<'a>, Shift>, ReportError> {
    root.fill(&WHITE).map_err(plot_err)?;
    let (w, h) = root.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    let lines = if title.is_empty() {
        Vec::new()
    } else {
        wrap(title, f64::from(w - 2 * EDGE_PX), TITLE_PX)
    };
    let style = font(TITLE_PX).pos(Pos::new(HPos::Center, VPos::Top));
    for (k, line) in lines.iter().enumerate() {
        root.draw(&Text::new(
            line.as_str(),
            (w / 2, EDGE_PX + k as i32 * LINE_PX),
            style.clone(),
        ))
        .map_err(plot_err)?;
    }
    let top = if lines.is_empty() {
        EDGE_PX
    } else {
        EDGE_PX + lines.len() as i32 * LINE_PX + 4
    };
    let rows = legend_rows(legend, w);
    let bottom = if rows.is_empty() {
        EDGE_PX
    } else {
        rows.len() as i32 * LINE_PX + EDGE_PX
    };
    let label = font(LEGEND_PX).pos(Pos::new(HPos::Left, VPos::Center));
    for (r, row) in rows.iter().enumerate() {
        let y = h - bottom + r as i32 * LINE_PX + LINE_PX / 2;
        for &(i, x) in row {
            let item = &legend[i];
            let c = item.colour;
            match item.swatch {
                Swatch::Line => root
                    .draw(&PathElement::new(
                        vec![(x, y), (x + 20, y)],
                        c.stroke_width(2),
                    ))
                    .map_err(plot_err)?,
                Swatch::Box => root
                    .draw(&Rectangle::new(
                        [(x + 3, y - 6), (x + 17, y + 6)],
                        c.filled(),
                    ))
                    .map_err(plot_err)?,
                Swatch::Dot(size) => root
                    .draw(&Circle::new((x + 10, y), size.min(8), c.filled()))
                    .map_err(plot_err)?,
                Swatch::Whisker => {
                    for l in [
                        vec![(x + 10, y - 7), (x + 10, y + 7)],
                        vec![(x + 6, y - 7), (x + 14, y - 7)],
                        vec![(x + 6, y + 7), (x + 14, y + 7)],
                    ] {
                        root.draw(&PathElement::new(l, BLACK.stroke_width(2)))
                            .map_err(plot_err)?;
                    }
                }
            }
            root.draw(&Text::new(item.name.as_str(), (x + 28, y), label.clone()))
                .map_err(plot_err)?;
        }
    }
    Ok(root.margin(top, bottom, 0, 0))
}

/// One named line of a [`Chart`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Name shown in the legend.
    pub name: String,
    /// `(x, y)` points in drawing order; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    /// Per point the half-length of its error bar (an uncertainty of a measured value), drawn
    /// from y − e to y + e; empty for none, and a non-finite or non-positive one is not drawn.
    pub errors: Vec<f64>,
}

impl Series {
    /// A series without error bars.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series {
            name: name.into(),
            points,
            errors: Vec::new(),
        }
    }

    /// Its finite points with their error bars (0 where there is none).
    fn drawn(&self) -> Vec<((f64, f64), f64)> {
        self.points
            .iter()
            .enumerate()
            .filter(|(_, p)| p.0.is_finite() && p.1.is_finite())
            .map(|(i, &p)| {
                let e = self.errors.get(i).copied().unwrap_or(0.0);
                (p, if e.is_finite() && e > 0.0 { e } else { 0.0 })
            })
            .collect()
    }
}

/// What a line chart shows: title, axis labels and the series.
#[derive(Debug, Clone, Copy)]
pub struct Chart<'a> {
    /// Caption above the plot (may be empty), wrapped to the chart's width.
    pub title: &'a str,
    /// Label of the horizontal axis, including its unit.
    pub x_label: &'a str,
    /// Label of the vertical axis, including its unit.
    pub y_label: &'a str,
    /// The lines to draw, one colour each.
    pub series: &'a [Series],
}

/// Draws `chart` as a [`SIZE_PX`] SVG line chart with point markers, error bars where a series
/// has them, axis labels, a mesh and a legend under the plot.
///
/// Axis ranges come from the finite points (and their error bars) with 5 % padding on each side;
/// a zero-width range is widened by ±10 % of its value (±1 around zero).
///
/// # Errors
/// [`ReportError::NoData`] if no series has a finite point,
/// [`ReportError::InvalidInput`] if the data range overflows `f64`,
/// [`ReportError::Plot`] if the backend fails.
pub fn line_chart_svg(chart: &Chart) -> Result<String, ReportError> {
    let drawn: Vec<Vec<((f64, f64), f64)>> = chart.series.iter().map(Series::drawn).collect();
    let all = drawn.iter().flatten();
    let xs = min_max(all.clone().map(|(p, _)| p.0));
    let ys = min_max(all.flat_map(|&(p, e)| [p.1 - e, p.1 + e]));
    let (Some(xs), Some(ys)) = (xs, ys) else {
        return Err(ReportError::NoData(format!(
            "line chart '{}' has no finite points in its {} series",
            chart.title,
            chart.series.len()
        )));
    };
    let x_range = padded_range(xs, 0.0, "x")?;
    let y_range = padded_range(ys, 0.0, "y")?;
    let legend: Vec<LegendItem> = chart
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| LegendItem {
            name: s.name.clone(),
            colour: PALETTE[i % PALETTE.len()],
            swatch: Swatch::Line,
        })
        .collect();

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE_PX).into_drawing_area();
        let area = frame(&root, chart.title, &legend)?;
        let mut cc = ChartBuilder::on(&area)
            .margin_left(EDGE_PX)
            .margin_right(24)
            .margin_top(6)
            .x_label_area_size(52)
            .y_label_area_size(84)
            .build_cartesian_2d(x_range, y_range)
            .map_err(plot_err)?;
        cc.configure_mesh()
            .label_style(font(TICK_PX))
            .axis_desc_style(font(AXIS_DESC_PX))
            .x_desc(chart.x_label)
            .y_desc(chart.y_label)
            .draw()
            .map_err(plot_err)?;
        for (i, points) in drawn.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            let line: Vec<(f64, f64)> = points.iter().map(|(p, _)| *p).collect();
            cc.draw_series(LineSeries::new(line, colour.stroke_width(2)).point_size(3))
                .map_err(plot_err)?;
            let x_span = cc.x_range().end - cc.x_range().start;
            let cap = 0.008 * x_span;
            for &((x, y), e) in points.iter().filter(|(_, e)| *e > 0.0) {
                for l in [
                    vec![(x, y - e), (x, y + e)],
                    vec![(x - cap, y - e), (x + cap, y - e)],
                    vec![(x - cap, y + e), (x + cap, y + e)],
                ] {
                    cc.draw_series(LineSeries::new(l, colour.stroke_width(1)))
                        .map_err(plot_err)?;
                }
            }
        }
        root.present().map_err(plot_err)?;
    }
    Ok(svg)
}

/// A [`SIZE_PX`] SVG holding only `title` and `message` (e.g. "no finite data"): what is served
/// in place of a chart that cannot be drawn, so that a page showing it still shows something, and
/// says why. Hand-written text (the title wrapped as a chart's is), so it cannot fail.
pub fn notice_svg(title: &str, message: &str) -> String {
    let (w, h) = SIZE_PX;
    let mut lines = String::new();
    for (k, line) in wrap(title, f64::from(w) - 20.0, TITLE_PX)
        .iter()
        .enumerate()
    {
        lines.push_str(&format!(
            "<text x=\"{cx}\" y=\"{y}\" text-anchor=\"middle\" font-family=\"sans-serif\" \
             font-size=\"{TITLE_PX}\">{}</text>\n",
            super::escape::markup(line),
            cx = w / 2,
            y = 30 + 20 * k,
        ));
    }
    format!(
        "<svg width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" \
         xmlns=\"http://www.w3.org/2000/svg\">\n\
         <rect x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" fill=\"#FFFFFF\" stroke=\"#000000\"/>\n\
         {lines}<text x=\"{cx}\" y=\"{cy}\" text-anchor=\"middle\" font-family=\"sans-serif\" \
         font-size=\"{AXIS_DESC_PX}\" fill=\"#595959\">{message}</text>\n</svg>\n",
        cx = w / 2,
        cy = h / 2,
        message = super::escape::markup(message),
    )
}

/// Draws a [`SIZE_PX`] SVG bar chart with one cluster of bars per category
/// and one bar (and legend entry) per group, e.g. categories = lug types and
/// groups = thrust, rolling resistance, tractive force.
///
/// `groups[g].1[c]` is the value of group `g` for `categories[c]`. Bars grow
/// from a drawn zero line, so negative values point down. The value axis
/// always includes zero and is padded by 5 %. Non-finite values leave a gap.
///
/// # Errors
/// [`ReportError::Mismatch`] if a group's length differs from the number of
/// categories, [`ReportError::NoData`] if there are no categories, no groups
/// or no finite values, [`ReportError::InvalidInput`] if the value range
/// overflows `f64`, [`ReportError::Plot`] if the backend fails.
pub fn grouped_bar_chart_svg(
    title: &str,
    y_label: &str,
    categories: &[String],
    groups: &[(String, Vec<f64>)],
) -> Result<String, ReportError> {
    let bars: Vec<IntervalBars> = groups
        .iter()
        .map(|(name, values)| IntervalBars {
            name: name.clone(),
            values: values.clone(),
            half_widths: vec![None; values.len()],
        })
        .collect();
    bar_chart_with_intervals_svg(title, y_label, categories, &bars)
}

/// One group of bars of [`bar_chart_with_intervals_svg`]: a value per category and the
/// half-width of its interval (None: no whisker).
#[derive(Debug, Clone, PartialEq)]
pub struct IntervalBars {
    /// Name shown in the legend.
    pub name: String,
    /// One value per category; a non-finite one leaves a gap.
    pub values: Vec<f64>,
    /// Per category the interval's half-width, drawn as a whisker from value − h to value + h.
    pub half_widths: Vec<Option<f64>>,
}

/// [`grouped_bar_chart_svg`] with a whisker on each bar: the interval value ± half-width (e.g. a
/// 95 % confidence interval of a mean over replicate beds). The value axis covers the whiskers;
/// the legend, under the plot, says what a whisker is.
///
/// # Errors
/// As [`grouped_bar_chart_svg`]; a group whose half-widths do not match its values is
/// [`ReportError::Mismatch`].
pub fn bar_chart_with_intervals_svg(
    title: &str,
    y_label: &str,
    categories: &[String],
    groups: &[IntervalBars],
) -> Result<String, ReportError> {
    if let Some(g) = groups
        .iter()
        .find(|g| g.values.len() != categories.len() || g.half_widths.len() != g.values.len())
    {
        return Err(ReportError::Mismatch(format!(
            "bar group '{}' has {} values and {} intervals but there are {} categories",
            g.name,
            g.values.len(),
            g.half_widths.len(),
            categories.len()
        )));
    }
    let ends = |g: &IntervalBars| -> Vec<f64> {
        g.values
            .iter()
            .zip(&g.half_widths)
            .flat_map(|(&v, h)| {
                let h = h.filter(|h| h.is_finite()).unwrap_or(0.0);
                [v - h, v + h]
            })
            .collect()
    };
    let values = groups.iter().flat_map(ends);
    let Some((lo, hi)) = min_max(values.filter(|v| v.is_finite())) else {
        return Err(ReportError::NoData(format!(
            "bar chart '{title}' has no finite values ({} categories, {} groups)",
            categories.len(),
            groups.len()
        )));
    };
    let y_range = padded_range((lo.min(0.0), hi.max(0.0)), 0.0, "value")?;
    let n = categories.len();
    let x_range = CategoryAxis {
        n,
        inner: (-0.5..n as f64 - 0.5).into(),
    };
    let cluster_width = 0.8;
    let bar_width = cluster_width / groups.len() as f64;
    let whiskers = groups.iter().any(|g| {
        g.values
            .iter()
            .zip(&g.half_widths)
            .any(|(v, h)| v.is_finite() && h.is_some_and(|h| h.is_finite()))
    });
    let mut legend: Vec<LegendItem> = groups
        .iter()
        .enumerate()
        .map(|(g, bars)| LegendItem {
            name: bars.name.clone(),
            colour: PALETTE[g % PALETTE.len()],
            swatch: Swatch::Box,
        })
        .collect();
    if whiskers {
        legend.push(LegendItem {
            name: "95 % interval".into(),
            colour: BLACK,
            swatch: Swatch::Whisker,
        });
    }

    let labels = CategoryLabels::of(categories);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE_PX).into_drawing_area();
        let area = frame(&root, title, &legend)?;
        let mut cc = ChartBuilder::on(&area)
            .margin_left(EDGE_PX)
            .margin_right(EDGE_PX)
            .margin_top(6)
            .x_label_area_size(labels.area_px)
            .y_label_area_size(84)
            .build_cartesian_2d(x_range, y_range)
            .map_err(plot_err)?;
        let category_name = |x: &f64| {
            let c = x.round();
            if !labels.upright && c >= 0.0 && (c as usize) < n {
                categories[c as usize].clone()
            } else {
                String::new()
            }
        };
        cc.configure_mesh()
            .disable_x_mesh()
            .label_style(font(TICK_PX))
            .axis_desc_style(font(AXIS_DESC_PX))
            .x_labels(n)
            .x_label_formatter(&category_name)
            .y_desc(y_label)
            .draw()
            .map_err(plot_err)?;
        for (g, bars_of) in groups.iter().enumerate() {
            let colour = PALETTE[g % PALETTE.len()];
            let left_of = |c: usize| c as f64 - cluster_width / 2.0 + g as f64 * bar_width;
            let bars = bars_of
                .values
                .iter()
                .enumerate()
                .filter(|(_, v)| v.is_finite())
                .map(|(c, &v)| {
                    let (left, right) =
                        (left_of(c) + 0.05 * bar_width, left_of(c) + 0.95 * bar_width);
                    Rectangle::new([(left, v.max(0.0)), (right, v.min(0.0))], colour.filled())
                });
            cc.draw_series(bars).map_err(plot_err)?;
            // the whiskers: a vertical line from v − h to v + h with caps a third of a bar wide
            for (c, (&v, h)) in bars_of.values.iter().zip(&bars_of.half_widths).enumerate() {
                let Some(h) = h.filter(|h| h.is_finite() && v.is_finite()) else {
                    continue;
                };
                let mid = left_of(c) + 0.5 * bar_width;
                let cap = bar_width / 6.0;
                let lines = [
                    vec![(mid, v - h), (mid, v + h)],
                    vec![(mid - cap, v - h), (mid + cap, v - h)],
                    vec![(mid - cap, v + h), (mid + cap, v + h)],
                ];
                for l in lines {
                    cc.draw_series(LineSeries::new(l, BLACK.stroke_width(2)))
                        .map_err(plot_err)?;
                }
            }
        }
        let zero_line = [(-0.5, 0.0), (n as f64 - 0.5, 0.0)];
        cc.draw_series(LineSeries::new(zero_line, BLACK.stroke_width(1)))
            .map_err(plot_err)?;
        if labels.upright {
            // each name read upwards, its end under its tick
            let style = font(TICK_PX)
                .transform(FontTransform::Rotate270)
                .pos(Pos::new(HPos::Right, VPos::Center));
            let bottom = cc.y_range().start;
            for (c, name) in labels.names.iter().enumerate() {
                let (x, y) = cc.backend_coord(&(c as f64, bottom));
                root.draw(&Text::new(name.as_str(), (x, y + 8), style.clone()))
                    .map_err(plot_err)?;
            }
        }
        root.present().map_err(plot_err)?;
    }
    Ok(svg)
}

/// How a bar chart's category names go under it: across, when each fits the room its cluster has;
/// else read upwards, shortened to [`UPRIGHT_MAX_PX`] with an ellipsis.
struct CategoryLabels {
    /// Read upwards.
    upright: bool,
    /// The names as drawn.
    names: Vec<String>,
    /// The height of the label area under the plot.
    area_px: u32,
}

/// The longest a name read upwards may be, px.
const UPRIGHT_MAX_PX: f64 = 150.0;

impl CategoryLabels {
    fn of(categories: &[String]) -> CategoryLabels {
        let plot_px = f64::from(SIZE_PX.0) - 84.0 - 2.0 * f64::from(EDGE_PX as u32);
        let room = plot_px / categories.len().max(1) as f64 - 8.0;
        let widest = categories
            .iter()
            .map(|c| width_px(c, TICK_PX))
            .fold(0.0, f64::max);
        if widest <= room {
            return CategoryLabels {
                upright: false,
                names: categories.to_vec(),
                area_px: 36,
            };
        }
        let names: Vec<String> = categories
            .iter()
            .map(|c| {
                if width_px(c, TICK_PX) <= UPRIGHT_MAX_PX {
                    return c.clone();
                }
                let keep = (UPRIGHT_MAX_PX / (super::text::ADVANCE * TICK_PX)) as usize - 1;
                format!("{}…", c.chars().take(keep).collect::<String>())
            })
            .collect();
        let longest = names
            .iter()
            .map(|c| width_px(c, TICK_PX))
            .fold(0.0, f64::max);
        CategoryLabels {
            upright: true,
            names,
            area_px: longest.ceil() as u32 + 16,
        }
    }
}

/// Horizontal axis of the bar chart: category `c` sits at `x = c`, the axis
/// spans `-0.5..n - 0.5`, and the only tick marks are at the categories.
struct CategoryAxis {
    n: usize,
    inner: RangedCoordf64,
}

impl Ranged for CategoryAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            (0..self.n).map(|c| c as f64).collect()
        }
    }

    fn range(&self) -> Range<f64> {
        self.inner.range()
    }
}

/// The chart every scatter-like chart here draws in: f64 × f64 on an SVG backend.
pub(super) type SvgChart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The frame of the scatter-like charts ([`frame`]: white, the title wrapped above, `legend` in
/// rows under the plot) and in it the mesh with its axis labels in the house fonts, a value axis
/// area 96 px wide (room for long tick labels). `area` is where [`frame`] leaves the plot.
pub(super) fn framed<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    labels: (&str, &str),
    x_range: Range<f64>,
    y_range: Range<f64>,
) -> Result<SvgChart<'a, 'b>, ReportError> {
    framed_ticks(area, labels, x_range, y_range, XTicks::Real)
}

/// What the x axis counts: a real quantity, or whole things (lugs), whose axis labels only the
/// whole ticks, without decimals.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum XTicks {
    /// Ticks as plotters places and prints them.
    Real,
    /// Only whole ticks are labelled, as integers (`18`, not `18.0` and `18.5`).
    Whole,
}

/// [`framed`] with a choice of x ticks.
pub(super) fn framed_ticks<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    (x_label, y_label): (&str, &str),
    x_range: Range<f64>,
    y_range: Range<f64>,
    x_ticks: XTicks,
) -> Result<SvgChart<'a, 'b>, ReportError> {
    let whole = |x: &f64| {
        if (x - x.round()).abs() < 1e-9 {
            format!("{}", x.round() as i64)
        } else {
            String::new()
        }
    };
    let mut cc = ChartBuilder::on(area)
        .margin_left(10)
        .margin_right(24)
        .margin_top(6)
        .x_label_area_size(52)
        .y_label_area_size(96)
        .build_cartesian_2d(x_range, y_range)
        .map_err(plot_err)?;
    let mut mesh = cc.configure_mesh();
    mesh.label_style(font(TICK_PX))
        .axis_desc_style(font(AXIS_DESC_PX))
        .x_desc(x_label)
        .y_desc(y_label);
    if x_ticks == XTicks::Whole {
        mesh.x_label_formatter(&whole);
    }
    mesh.draw().map_err(plot_err)?;
    Ok(cc)
}

/// Smallest and largest value of a non-empty iterator of finite numbers.
pub(super) fn min_max(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// Axis range around finite data `[lo, hi]`: 5 % padding per side; a zero
/// (or, relative to the magnitude, vanishing) width is widened to ±10 % of
/// the value, or ±1 around zero (and around values below 1e-300). `plotters`' tick search needs a width that
/// is finite and well above `f64` rounding, hence the relative floor.
/// Finally the top is raised so that the fraction `headroom` (< 1) of the
/// axis stays free above the padded data.
pub(super) fn padded_range(
    (lo, hi): (f64, f64),
    headroom: f64,
    axis: &str,
) -> Result<Range<f64>, ReportError> {
    let magnitude = lo.abs().max(hi.abs());
    // Below ~1e-300 a tenth of the value loses precision (subnormals), so such
    // data is padded as if it were zero.
    let half_width_floor = if magnitude > 1e-300 {
        0.1 * magnitude
    } else {
        1.0
    };
    let pad = if hi - lo > 1e-6 * magnitude {
        0.05 * (hi - lo)
    } else {
        half_width_floor
    };
    let start = lo - pad;
    let range = (start, start + (hi + pad - start) / (1.0 - headroom));
    let width = range.1 - range.0;
    if !(width.is_finite() && width > 0.0 && width > 1e-9 * magnitude) {
        return Err(ReportError::InvalidInput(format!(
            "{axis} data range [{lo:e}, {hi:e}] cannot be drawn (width overflows or underflows f64)"
        )));
    }
    Ok(range.0..range.1)
}

/// Turns any `plotters` error into [`ReportError::Plot`].
pub(super) fn plot_err(e: impl std::fmt::Display) -> ReportError {
    ReportError::Plot(e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(name: &str, points: &[(f64, f64)]) -> Series {
        Series::new(name, points.to_vec())
    }

    fn chart(series: &[Series]) -> Chart<'_> {
        Chart {
            title: "Drawbar pull",
            x_label: "slip (-)",
            y_label: "force (N)",
            series,
        }
    }

    fn well_formed(svg: &str) -> bool {
        svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>")
    }

    #[test]
    fn line_chart_of_two_series_is_svg_with_both_names_and_title() {
        let s = [
            series("flat lug", &[(0.0, 1.0), (0.1, 2.0), (0.2, 2.5)]),
            series("chevron lug", &[(0.0, 0.5), (0.1, 2.5), (0.2, 3.5)]),
        ];
        let svg = line_chart_svg(&chart(&s)).unwrap();
        assert!(well_formed(&svg), "{svg}");
        assert!(svg.contains("flat lug"));
        assert!(svg.contains("chevron lug"));
        assert!(svg.contains("Drawbar pull"));
        assert!(svg.contains("slip (-)"));
        assert!(svg.contains("force (N)"));
        assert!(svg.contains(r#"width="640" height="420""#));
    }

    #[test]
    fn line_chart_draws_one_marker_per_finite_point() {
        let s = [series(
            "a",
            &[
                (0.0, 1.0),
                (f64::NAN, 2.0),
                (1.0, f64::INFINITY),
                (2.0, 3.0),
                (3.0, 1.0),
            ],
        )];
        let svg = line_chart_svg(&chart(&s)).unwrap();
        assert_eq!(svg.matches("<circle").count(), 3);
    }

    #[test]
    fn line_chart_escapes_markup_in_names() {
        let s = [series("F < 5 & \"x\"", &[(0.0, 1.0), (1.0, 2.0)])];
        let svg = line_chart_svg(&chart(&s)).unwrap();
        assert!(!svg.contains("F < 5"));
        assert!(svg.contains("F &lt; 5 &amp;"));
    }

    #[test]
    fn empty_line_chart_is_no_data() {
        assert!(matches!(
            line_chart_svg(&chart(&[])),
            Err(ReportError::NoData(_))
        ));
        let s = [
            series("empty", &[]),
            series("nan", &[(f64::NAN, 1.0), (0.0, f64::NAN)]),
        ];
        assert!(matches!(
            line_chart_svg(&chart(&s)),
            Err(ReportError::NoData(_))
        ));
    }

    #[test]
    fn single_point_and_degenerate_ranges_still_draw() {
        for p in [
            (0.0, 0.0),
            (5.0, -3.0),
            (1e-300, 1e300),
            (5e-324, -5e-324),
            (1e15, 1e15),
        ] {
            let s = [series("one", &[p])];
            let svg = line_chart_svg(&chart(&s)).unwrap();
            assert!(well_formed(&svg));
            assert_eq!(svg.matches("<circle").count(), 1, "{p:?}");
        }
        let awkward = [
            (0.0, 1e-310),
            (1e-300, 2e-300),
            (1e10, 1e10 + 1e-5),
            (-1e-20, 1e-20),
            (1e200, 1e201),
            (7.0, 7.0 + 1e-12),
            (-8e307, 8e307),
        ];
        for (a, b) in awkward {
            let s = [series("pair", &[(a, b), (b, a)])];
            let svg = line_chart_svg(&chart(&s)).unwrap();
            assert_eq!(svg.matches("<circle").count(), 2, "{a:e}..{b:e}");
        }
    }

    #[test]
    fn overflowing_range_is_invalid_input_not_panic() {
        let s = [series("huge", &[(0.0, -1.7e308), (1.0, 1.7e308)])];
        assert!(matches!(
            line_chart_svg(&chart(&s)),
            Err(ReportError::InvalidInput(_))
        ));
        let s = [series("max", &[(0.0, f64::MAX)])];
        assert!(matches!(
            line_chart_svg(&chart(&s)),
            Err(ReportError::InvalidInput(_))
        ));
    }

    /// Every text of a chart with its SVG font size (px) and its (x, y): the `<text>` elements.
    fn texts(svg: &str) -> Vec<(f64, String, f64, f64)> {
        let attr = |t: &str, name: &str| -> Option<f64> {
            t.split(&format!(" {name}=\""))
                .nth(1)?
                .split('"')
                .next()?
                .parse()
                .ok()
        };
        svg.split("<text")
            .skip(1)
            .filter_map(|t| {
                let text = t.split('>').nth(1)?.split('<').next()?.trim().to_string();
                Some((attr(t, "font-size")?, text, attr(t, "x")?, attr(t, "y")?))
            })
            .collect()
    }

    /// Issue 26: job plots were drawn at 800 px and shown at 420 (ticks about 10 px). A chart is
    /// drawn at the size the pages show it at, so its text is its SVG size on screen: 14 px and
    /// more, the title 16 px, wrapped so that no line is wider than the chart.
    #[test]
    fn chart_text_is_at_least_14_px_at_the_size_it_is_shown_and_the_title_fits() {
        let title = "Thrust and rolling resistance of a single lug over a passage — lug type-1, \
                     quick-linear";
        let s = [series("type-1", &[(0.0, 1.0), (90.0, 2.0)])];
        let svg = line_chart_svg(&Chart { title, ..chart(&s) }).unwrap();
        let all = texts(&svg);
        assert!(all.len() >= 8, "{all:?}");
        assert!(all.iter().all(|t| t.0 >= 14.0), "{all:?}");
        let lines: Vec<&(f64, String, f64, f64)> = all.iter().filter(|t| t.0 == TITLE_PX).collect();
        assert!(lines.len() >= 2, "wrapped: {lines:?}");
        assert_eq!(
            lines
                .iter()
                .map(|t| t.1.as_str())
                .collect::<Vec<_>>()
                .join(" "),
            title.replace("  ", " ")
        );
        let w = f64::from(SIZE_PX.0);
        for (size, text, x, _) in &lines {
            let half = width_px(text, *size) / 2.0;
            assert!(x - half >= 0.0 && x + half <= w, "{text} fits {w} px");
        }
    }

    /// Issue 26: legends covered data (the lug-force peak, the bar chart's whiskers). The legend
    /// is under the plot, below the x axis's title.
    #[test]
    fn the_legend_is_under_the_plot_outside_the_data() {
        let s = [
            series("horizontal (forward +)", &[(0.0, 1.0), (90.0, 2.0)]),
            series("vertical (up +)", &[(0.0, 2.0), (90.0, 1.0)]),
        ];
        let svg = line_chart_svg(&chart(&s)).unwrap();
        let all = texts(&svg);
        let y_of = |name: &str| all.iter().find(|t| t.1 == name).unwrap().3;
        let axis = y_of("slip (-)");
        for name in ["horizontal (forward +)", "vertical (up +)"] {
            assert!(y_of(name) > axis, "{name} under the axis title: {all:?}");
        }
    }

    #[test]
    fn a_measured_series_draws_its_error_bars_and_the_axis_covers_them() {
        let mut m = series("measured", &[(1.0, 5.0), (2.0, 6.0)]);
        m.errors = vec![0.5, f64::NAN];
        let svg = line_chart_svg(&chart(&[m])).unwrap();
        // one bar (three lines) for the one finite error, in the series' colour, width 1
        let c = PALETTE[0];
        let bar = format!(
            r##"stroke="#{:02X}{:02X}{:02X}" stroke-width="1""##,
            c.0, c.1, c.2
        );
        assert_eq!(svg.matches(&bar).count(), 3, "{svg}");
        // without the bar the axis would start at 5 − 5 % of the range
        let ticks: Vec<f64> = texts(&svg)
            .iter()
            .filter_map(|t| t.1.parse().ok())
            .collect();
        assert!(
            ticks.iter().any(|&t| t > 4.0 && t < 4.75),
            "the axis reaches 5 − 0.5: {ticks:?}"
        );
    }

    #[test]
    fn a_notice_is_a_chart_sized_svg_with_its_title_and_message_escaped() {
        let svg = notice_svg("Slip — lug <a>", "no finite data");
        assert!(well_formed(&svg), "{svg}");
        assert!(svg.contains(r#"width="640" height="420""#));
        assert!(svg.contains("Slip — lug &lt;a&gt;") && svg.contains(">no finite data<"));
    }

    #[test]
    fn padded_range_adds_five_percent_or_ten_percent_of_value() {
        assert_eq!(padded_range((0.0, 10.0), 0.0, "x").unwrap(), -0.5..10.5);
        assert_eq!(padded_range((20.0, 20.0), 0.0, "x").unwrap(), 18.0..22.0);
        assert_eq!(padded_range((0.0, 0.0), 0.0, "x").unwrap(), -1.0..1.0);
    }

    fn lugs() -> Vec<String> {
        ["flat", "chevron", "curved", "spade"]
            .map(String::from)
            .to_vec()
    }

    #[test]
    fn bar_chart_has_one_bar_per_value_legend_and_category_labels() {
        let groups = vec![
            ("thrust (N)".to_string(), vec![120.0, 150.0, 140.0, 160.0]),
            (
                "rolling resistance (N)".to_string(),
                vec![40.0, 45.0, -5.0, 50.0],
            ),
            (
                "tractive force (N)".to_string(),
                vec![80.0, 105.0, 145.0, f64::NAN],
            ),
        ];
        let svg = grouped_bar_chart_svg("Lug comparison", "force (N)", &lugs(), &groups).unwrap();
        assert!(well_formed(&svg));
        for text in [
            "Lug comparison",
            "force (N)",
            "thrust (N)",
            "rolling resistance (N)",
        ] {
            assert!(svg.contains(text), "missing {text}");
        }
        for lug in lugs() {
            assert!(
                svg.contains(&format!(">\n{lug}\n<")),
                "missing category {lug}"
            );
        }
        // 11 finite bars + 3 legend swatches, all filled with a palette colour.
        let filled = |c: RGBColor| format!(r##"fill="#{:02X}{:02X}{:02X}""##, c.0, c.1, c.2);
        let bars: usize = PALETTE[..3]
            .iter()
            .map(|&c| svg.matches(&filled(c)).count())
            .sum();
        assert_eq!(bars, 11 + 3);
    }

    /// Issue 26: the diagnosis report's breakdown named its groups across, over one another and
    /// past the picture's edge. Names too wide for their cluster are read upwards, shortened to fit.
    #[test]
    fn bar_names_too_wide_for_their_cluster_are_read_upwards_inside_the_picture() {
        let cats: Vec<String> = [
            "lug_force_vertical high entry",
            "sinkage low",
            "slip high",
            "lug_force_horizontal low exit and a name far too long to be read whole",
        ]
        .map(String::from)
        .to_vec();
        let groups = vec![("baseline".to_string(), vec![0.4, 0.3, 0.2, 0.1])];
        let svg =
            grouped_bar_chart_svg("Where the baseline misses", "share", &cats, &groups).unwrap();
        let upright: Vec<(String, f64, f64)> = svg
            .split("<text")
            .skip(1)
            .filter(|t| t.contains("rotate(270"))
            .map(|t| {
                let attr = |n: &str| -> f64 {
                    t.split(&format!(" {n}=\""))
                        .nth(1)
                        .unwrap()
                        .split('"')
                        .next()
                        .unwrap()
                        .parse()
                        .unwrap()
                };
                let text = t
                    .split('>')
                    .nth(1)
                    .unwrap()
                    .split('<')
                    .next()
                    .unwrap()
                    .trim()
                    .to_string();
                (text, attr("x"), attr("y"))
            })
            .filter(|(text, _, _)| !text.contains("share"))
            .collect();
        assert_eq!(upright.len(), 4, "{upright:?}");
        assert!(upright[3].0.ends_with('…'), "{upright:?}");
        for (text, _, y) in &upright {
            // read upwards from its anchor: it must end above the legend and start under the axis
            let len = width_px(text, TICK_PX);
            assert!(
                *y + len <= f64::from(SIZE_PX.1) - 20.0,
                "{text} ends at {}",
                y + len
            );
        }
        // short names stay across
        let short = grouped_bar_chart_svg("t", "N", &lugs(), &groups).unwrap();
        let turned = short
            .split("<text")
            .filter(|t| t.contains("rotate(270"))
            .count();
        assert_eq!(turned, 1, "only the axis title is turned");
    }

    #[test]
    fn mismatched_bar_group_is_mismatch() {
        let groups = vec![("thrust".to_string(), vec![1.0, 2.0, 3.0])];
        let err = grouped_bar_chart_svg("t", "N", &lugs(), &groups).unwrap_err();
        assert!(
            matches!(err, ReportError::Mismatch(ref m) if m.contains("thrust")),
            "{err}"
        );
    }

    #[test]
    fn bar_chart_without_values_is_no_data() {
        assert!(matches!(
            grouped_bar_chart_svg("t", "N", &[], &[]),
            Err(ReportError::NoData(_))
        ));
        assert!(matches!(
            grouped_bar_chart_svg("t", "N", &lugs(), &[]),
            Err(ReportError::NoData(_))
        ));
        let groups = vec![("g".to_string(), vec![f64::NAN; 4])];
        assert!(matches!(
            grouped_bar_chart_svg("t", "N", &lugs(), &groups),
            Err(ReportError::NoData(_))
        ));
    }

    #[test]
    fn padded_range_leaves_headroom_at_the_top() {
        assert_eq!(padded_range((0.0, 10.0), 0.5, "y").unwrap(), -0.5..21.5);
    }

    #[test]
    fn bar_chart_with_overflowing_range_is_invalid_input() {
        let cats = vec!["a".to_string(), "b".to_string()];
        let groups = vec![("g".to_string(), vec![-1.7e308, 1.7e308])];
        let err = grouped_bar_chart_svg("t", "N", &cats, &groups).unwrap_err();
        assert!(matches!(err, ReportError::InvalidInput(_)), "{err}");
    }

    #[test]
    fn bar_chart_of_all_zero_or_negative_values_draws() {
        let cats = vec!["only".to_string()];
        for v in [0.0, -3.0] {
            let groups = vec![("g".to_string(), vec![v])];
            let svg = grouped_bar_chart_svg("", "", &cats, &groups).unwrap();
            assert!(well_formed(&svg));
        }
    }

    #[test]
    fn interval_bars_draw_a_whisker_per_interval_and_the_axis_covers_them() {
        let bars = [IntervalBars {
            name: "thrust T".into(),
            values: vec![10.0, 4.0],
            half_widths: vec![Some(1.5), None],
        }];
        let cats = vec!["type-1".to_string(), "stub".to_string()];
        let svg = bar_chart_with_intervals_svg("t", "force (N)", &cats, &bars).unwrap();
        assert!(well_formed(&svg));
        // one whisker = three black lines of width 2 (the bar without an interval has none), and
        // the legend's whisker says what it is
        assert_eq!(
            svg.matches("stroke=\"#000000\" stroke-width=\"2\"").count(),
            3 + 3,
            "{svg}"
        );
        assert!(svg.contains("95 % interval"));
        let bad = [IntervalBars {
            name: "x".into(),
            values: vec![1.0, 2.0],
            half_widths: vec![None],
        }];
        assert!(matches!(
            bar_chart_with_intervals_svg("t", "y", &cats, &bad),
            Err(ReportError::Mismatch(_))
        ));
    }
}
