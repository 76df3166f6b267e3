//! Log–log line charts as SVG and PNG, with one or more panels side by side.
//!
//! Text is drawn with the Ubuntu Light font shipped as bytes by `epaint_default_fonts` and
//! registered with plotters' `ab_glyph` backend under the family `sans-serif`, so no system
//! font is needed (CI machines may have none) and nothing is loaded at run time. Files are
//! written atomically ([`ridegen_analysis::output`]).

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use ridegen_analysis::output;

pub mod variation;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stroke {
    /// A solid line.
    Solid,
    /// A dashed line.
    Dashed,
    /// A line with a circle at every point.
    Markers,
    /// Circles only.
    Points,
}

/// One curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text; empty: no legend entry (a curve the title explains, such as a weighted
    /// twin drawn dashed in its unweighted curve's colour).
    pub label: String,
    /// Points `(x, y)`; a point with a non-positive or non-finite coordinate (log axes) breaks
    /// the line, and the parts outside the axes' ranges are cut ([`clip_polyline`]).
    pub points: Vec<(f64, f64)>,
    /// Colour `(r, g, b)`.
    pub color: (u8, u8, u8),
    /// Line style.
    pub stroke: Stroke,
    /// Line width, px.
    pub width: u32,
}

/// One chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Title above the chart.
    pub title: String,
    /// x-axis label (with unit).
    pub x_label: String,
    /// y-axis label (with unit).
    pub y_label: String,
    /// x range (both positive).
    pub x_range: (f64, f64),
    /// y range (both positive); `None`: from the data ([`share_y_range`] gives panels side by
    /// side a common one). Whatever lies outside is cut, never drawn along the edge.
    pub y_range: Option<(f64, f64)>,
    /// The lowest value an automatic y range reaches, relative to the largest value drawn
    /// ([`PSD_FLOOR`] for spectral densities, [`AMPLITUDE_FLOOR`] for amplitudes).
    pub y_floor: f64,
    /// The curves.
    pub series: Vec<Series>,
    /// Where the legend goes.
    pub legend: Legend,
}

/// Legend corner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Legend {
    /// Lower left.
    LowerLeft,
    /// Lower right.
    LowerRight,
    /// Upper left.
    UpperLeft,
    /// Upper right.
    UpperRight,
}

/// Panels side by side with a common title.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title.
    pub title: String,
    /// Panels, left to right.
    pub panels: Vec<Panel>,
    /// Width of one panel, px.
    pub panel_width: u32,
    /// Height, px.
    pub height: u32,
}

/// Distinct colours (Okabe–Ito, readable by colour-blind viewers).
pub const PALETTE: [(u8, u8, u8); 7] = [
    (0, 114, 178),
    (213, 94, 0),
    (0, 158, 115),
    (204, 121, 167),
    (230, 159, 0),
    (86, 180, 233),
    (0, 0, 0),
];

/// A plotting failure.
#[derive(Debug)]
pub struct PlotError(pub String);

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "cannot draw the plot: {}", self.0)
    }
}

impl std::error::Error for PlotError {}

impl From<std::io::Error> for PlotError {
    fn from(e: std::io::Error) -> Self {
        PlotError(e.to_string())
    }
}

/// Whether the bundled font registered, decided once for the process (a failure must be
/// reported by every later call too, not only the first).
static FONT: OnceLock<bool> = OnceLock::new();

fn register_font() -> Result<(), PlotError> {
    let ok = *FONT.get_or_init(|| {
        plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        )
        .is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError("the bundled font could not be read".into()))
    }
}

fn err(e: impl std::fmt::Debug) -> PlotError {
    PlotError(format!("{e:?}"))
}

fn usable(p: &(f64, f64)) -> bool {
    p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite()
}

/// The smallest and largest values a log axis spans: far enough inside the f64 range that the
/// rounding out to decades, a decade of legend headroom and the nudge below stay finite and
/// normal (plotters' log-axis tick loop never ends on an infinite bound, and a zero or
/// subnormal one has no decade).
pub const LOG_AXIS_LIMITS: (f64, f64) = (1e-300, 1e300);

/// The most decades a log axis spans: the ratio of its bounds must stay finite (plotters
/// counts the decades as `ln(hi/lo)`; at `1e300/1e-300` that is infinite and its tick loop
/// never ends).
pub const MAX_AXIS_DECADES: f64 = 300.0;

/// A drawable log-axis range from any `(lo, hi)`: both finite and positive inside
/// [`LOG_AXIS_LIMITS`], `lo < hi` (a degenerate range becomes a decade around its value), at
/// most [`MAX_AXIS_DECADES`]
/// decades. A bound that is not usable (NaN, infinite, not positive) is replaced from the
/// other one, or both by `0.1..10`.
pub fn log_axis_range(lo: f64, hi: f64) -> (f64, f64) {
    let (min, max) = LOG_AXIS_LIMITS;
    let ok = |v: f64| v.is_finite() && v > 0.0;
    let (lo, hi) = match (ok(lo), ok(hi)) {
        (true, true) => (lo.min(hi), lo.max(hi)),
        (true, false) => (lo, lo * 100.0),
        (false, true) => (hi / 100.0, hi),
        (false, false) => return (0.1, 10.0),
    };
    let mut lo = lo.clamp(min, max / 10.0);
    let mut hi = hi.clamp(min * 10.0, max);
    if hi <= lo * (1.0 + 1e-6) {
        // Degenerate (or nearly): a decade around the value, inside the limits.
        let mid = (lo * hi).sqrt().clamp(min * 10.0, max / 10.0);
        (lo, hi) = (mid / 10f64.sqrt(), mid * 10f64.sqrt());
    }
    if hi.log10() - lo.log10() > MAX_AXIS_DECADES {
        // 10^-300 relative to a large `hi` may underflow: work in exponents.
        lo = 10f64.powf(hi.log10() - MAX_AXIS_DECADES).max(min);
    }
    (lo, hi)
}

/// A drawable linear-axis range from any `(lo, hi)`: finite bounds whose difference is finite
/// (at most ±1e307 each) and wide enough to be split into ticks (a relative width of 1e-9 at
/// least). plotters' linear tick search never ends on an infinite width.
pub fn linear_axis_range(lo: f64, hi: f64) -> (f64, f64) {
    const LIMIT: f64 = 1e307;
    let fix = |v: f64| if v.is_nan() { 0.0 } else { v.clamp(-LIMIT, LIMIT) };
    let (lo, hi) = (fix(lo).min(fix(hi)), fix(lo).max(fix(hi)));
    let scale = lo.abs().max(hi.abs());
    if hi - lo > scale * 1e-9 && hi - lo > f64::MIN_POSITIVE {
        return (lo, hi);
    }
    let mid = 0.5 * lo + 0.5 * hi;
    let half = if mid.abs() > 1e-300 {
        (mid.abs() * 1e-6).max(1e-300)
    } else {
        1.0
    };
    ((mid - half).max(-LIMIT), (mid + half).min(LIMIT))
}

/// The lowest value an automatic range of a power spectral density reaches, relative to the
/// largest value drawn: six decades (60 dB of power) — below that a response spectrum is
/// numerical dust that only pushes the interesting part of the plot into a corner.
pub const PSD_FLOOR: f64 = 1e-6;

/// The same for amplitudes (a band r.m.s., a transfer modulus): the square root of
/// [`PSD_FLOOR`], the same 60 dB.
pub const AMPLITUDE_FLOOR: f64 = 1e-3;

/// The smallest and largest drawable y value of `panel`'s series within its x range.
fn data_extent(panel: &Panel) -> Option<(f64, f64)> {
    let (x0, x1) = (
        panel.x_range.0.min(panel.x_range.1),
        panel.x_range.1.max(panel.x_range.0),
    );
    let (lo, hi) = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| usable(p) && p.0 >= x0 && p.0 <= x1)
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)));
    (lo.is_finite() && hi > 0.0 && hi.is_finite()).then_some((lo, hi))
}

/// An automatic log range around the data `lo..hi`: from the data's minimum, but no lower
/// than `floor` times its maximum (a [`PSD_FLOOR`] or [`AMPLITUDE_FLOOR`]), to its maximum,
/// with a margin of 5 % of the span below and above — and above, for a legend of `legend_rows`
/// entries in an upper corner, 10 % plus 5 % per entry more (at most 50 %), so that the legend
/// sits over empty space. No rounding out to whole decades: the ticks are placed inside
/// whatever range the data has ([`log_ticks`]).
fn auto_range(lo: f64, hi: f64, floor: f64, legend_rows: Option<usize>) -> (f64, f64) {
    let floor = if floor > 0.0 && floor < 1.0 {
        floor
    } else {
        PSD_FLOOR
    };
    let (lo, hi) = log_axis_range(lo.max(hi * floor), hi);
    // At least a factor of two, so that a flat curve still sits inside a readable range.
    let span = (hi.log10() - lo.log10()).max(0.3);
    let top = legend_rows.map_or(0.05, |n| (0.15 + 0.05 * n as f64).min(0.55));
    log_axis_range(
        10f64.powf(lo.log10() - 0.05 * span),
        10f64.powf(hi.log10() + top * span),
    )
}

/// The number of legend entries of `panel` if its legend is in an upper corner.
fn legend_on_top(panel: &Panel) -> Option<usize> {
    matches!(panel.legend, Legend::UpperLeft | Legend::UpperRight)
        .then(|| panel.series.iter().filter(|s| !s.label.is_empty()).count())
}

/// The y range `panel` is drawn with: its own, or [`auto_range`] of its data.
fn y_range(panel: &Panel) -> (f64, f64) {
    if let Some((lo, hi)) = panel.y_range {
        return log_axis_range(lo, hi);
    }
    match data_extent(panel) {
        Some((lo, hi)) => auto_range(lo, hi, panel.y_floor, legend_on_top(panel)),
        None => (0.1, 10.0),
    }
}

/// Gives every panel one y range, the automatic range of all their data together (so that
/// panels side by side compare at a glance), each panel's floor the smallest of theirs.
pub fn share_y_range(panels: &mut [Panel]) {
    let extents: Vec<(f64, f64)> = panels.iter().filter_map(data_extent).collect();
    let Some(lo) = extents.iter().map(|e| e.0).reduce(f64::min) else {
        return;
    };
    let hi = extents.iter().map(|e| e.1).fold(0.0, f64::max);
    let floor = panels.iter().map(|p| p.y_floor).fold(1.0, f64::min);
    let on_top = panels.iter().filter_map(legend_on_top).max();
    let range = auto_range(lo, hi, floor, on_top);
    for p in panels {
        p.y_range = Some(range);
    }
}

/// Tick values of a log axis over `lo..=hi`: powers of ten beyond three decades, 1, 2 and 5
/// times them down to 1.2 decades, every integer mantissa below — so that a range less than a
/// decade wide still has a few round values. plotters' own log ticks start at the first power
/// of ten above the lower bound, and a range inside one decade would get none.
pub fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let (a, b) = (lo.log10(), hi.log10());
    if !(a.is_finite() && b.is_finite() && b > a) {
        return Vec::new();
    }
    let decades = b - a;
    let mantissas: &[f64] = if decades > 3.0 {
        &[1.0]
    } else if decades >= 1.2 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
    };
    // Beyond ~12 decades every other power of ten, and so on: at most about 12 labels.
    let step = (decades / 12.0).ceil().max(1.0) as i32;
    let mut ticks = Vec::new();
    let (first, last) = (a.floor() as i32, b.ceil() as i32);
    for e in first..=last {
        if step > 1 && e.rem_euclid(step) != 0 {
            continue;
        }
        for m in mantissas {
            let t = m * 10f64.powi(e);
            if t >= lo * (1.0 - 1e-9) && t <= hi * (1.0 + 1e-9) {
                ticks.push(t);
            }
        }
    }
    ticks
}

/// The pieces of the polyline `points` inside `x`×`y` (both positive ranges; log axes): a
/// segment that leaves the range is cut where it crosses the edge — in log coordinates, so the
/// cut lies on the drawn line —, never drawn along the edge; a point that cannot be drawn on
/// log axes (zero, negative, non-finite) breaks the line.
pub fn clip_polyline(points: &[(f64, f64)], x: (f64, f64), y: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let l = |v: f64| v.log10();
    let (x0, x1, y0, y1) = (l(x.0), l(x.1), l(y.0), l(y.1));
    let inside = |p: &(f64, f64)| usable(p) && (x0..=x1).contains(&l(p.0)) && (y0..=y1).contains(&l(p.1));
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    let mut flush = |run: &mut Vec<(f64, f64)>| {
        if !run.is_empty() {
            runs.push(std::mem::take(run));
        }
    };
    if points.len() == 1 && inside(&points[0]) {
        return vec![vec![points[0]]];
    }
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        if !usable(&a) || !usable(&b) {
            flush(&mut run);
            continue;
        }
        // Liang–Barsky in log coordinates.
        let (ax, ay, bx, by) = (l(a.0), l(a.1), l(b.0), l(b.1));
        let (dx, dy) = (bx - ax, by - ay);
        let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
        let mut visible = true;
        for (pk, qk) in [(-dx, ax - x0), (dx, x1 - ax), (-dy, ay - y0), (dy, y1 - ay)] {
            if pk == 0.0 {
                if qk < 0.0 {
                    visible = false;
                }
            } else {
                let r = qk / pk;
                if pk < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if !visible || t0 > t1 {
            flush(&mut run);
            continue;
        }
        let at = |t: f64| (10f64.powf(ax + t * dx), 10f64.powf(ay + t * dy));
        let start = if t0 == 0.0 { a } else { at(t0) };
        let end = if t1 == 1.0 { b } else { at(t1) };
        if run.last() != Some(&start) {
            flush(&mut run);
            run.push(start);
        }
        run.push(end);
        if t1 < 1.0 {
            flush(&mut run);
        }
    }
    flush(&mut run);
    runs
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel) -> Result<(), PlotError> {
    let (ylo, yhi) = y_range(panel);
    let (xlo, xhi) = log_axis_range(panel.x_range.0, panel.x_range.1);
    let (x_ticks, y_ticks) = (log_ticks(xlo, xhi), log_ticks(ylo, yhi));
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(78)
        .build_cartesian_2d(
            (xlo * (1.0 - 1e-9)..xhi * (1.0 + 1e-9))
                .log_scale()
                .with_key_points(x_ticks),
            (ylo * (1.0 - 1e-9)..yhi * (1.0 + 1e-9))
                .log_scale()
                .with_key_points(y_ticks),
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .x_labels(60)
        .y_labels(60)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(225, 225, 225))
        .draw()
        .map_err(err)?;
    let clip = |pts: &[(f64, f64)]| clip_polyline(pts, (xlo, xhi), (ylo, yhi));
    let in_range = |p: &(f64, f64)| usable(p) && p.0 >= xlo && p.0 <= xhi && p.1 >= ylo && p.1 <= yhi;
    for s in &panel.series {
        let color = RGBColor(s.color.0, s.color.1, s.color.2);
        let width = s.width.max(1);
        let style = ShapeStyle::from(color).stroke_width(width);
        if !s.label.is_empty() {
            // The legend entry is an empty series, so a curve entirely out of range still
            // has its key.
            let anno = chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(err)?
                .label(&s.label);
            match s.stroke {
                Stroke::Solid => {
                    anno.legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(width))
                    });
                }
                Stroke::Dashed => {
                    anno.legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (9, 0)], color.stroke_width(width))
                            + PathElement::new(vec![(15, 0), (24, 0)], color.stroke_width(width))
                    });
                }
                Stroke::Markers => {
                    anno.legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (24, 0)], color.stroke_width(width))
                            + Circle::new((12, 0), 3, color.filled())
                    });
                }
                Stroke::Points => {
                    anno.legend(move |(x, y)| Circle::new((x + 12, y), 4, color.filled()));
                }
            }
        }
        match s.stroke {
            Stroke::Solid | Stroke::Markers => {
                for run in clip(&s.points) {
                    chart.draw_series(LineSeries::new(run, style)).map_err(err)?;
                }
            }
            Stroke::Dashed => {
                for run in clip(&s.points) {
                    chart
                        .draw_series(DashedLineSeries::new(run, 8, 5, style))
                        .map_err(err)?;
                }
            }
            Stroke::Points => {}
        }
        let radius = match s.stroke {
            Stroke::Markers => 3,
            Stroke::Points => 4,
            Stroke::Solid | Stroke::Dashed => continue,
        };
        chart
            .draw_series(
                s.points
                    .iter()
                    .filter(|p| in_range(p))
                    .map(|&p| Circle::new(p, radius, color.filled())),
            )
            .map_err(err)?;
    }
    chart
        .configure_series_labels()
        .position(match panel.legend {
            Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
            Legend::UpperRight => SeriesLabelPosition::UpperRight,
            Legend::LowerRight => SeriesLabelPosition::LowerRight,
            Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
        })
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .draw()
        .map_err(err)?;
    Ok(())
}

/// A tick label: the value in engineering form without trailing zeros
/// ([`ridegen_analysis::number::Eng`]: `0.01`, `0.397`, `20`, `39.4k`, `1e-6`).
fn tick(v: f64) -> String {
    ridegen_analysis::number::Eng::new(v)
        .trimmed()
        .compact()
        .to_string()
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &Figure) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(&fig.title, ("sans-serif", 26)).map_err(err)?;
    let areas = root.split_evenly((1, fig.panels.len().max(1)));
    for (area, panel) in areas.iter().zip(&fig.panels) {
        draw_panel(area, panel)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Writes `<base>.svg` and `<base>.png` atomically; returns both paths.
pub fn write_figure(fig: &Figure, base: &Path) -> Result<Vec<PathBuf>, PlotError> {
    register_font()?;
    let size = (fig.panel_width * fig.panels.len().max(1) as u32, fig.height);
    let svg_path = base.with_extension("svg");
    let mut svg = String::new();
    draw(SVGBackend::with_string(&mut svg, size).into_drawing_area(), fig)?;
    output::write_atomic(&svg_path, svg.as_bytes())?;
    let png_path = base.with_extension("png");
    output::write_atomic_with(&png_path, |tmp| {
        draw(BitMapBackend::new(tmp, size).into_drawing_area(), fig)
    })?;
    Ok(vec![svg_path, png_path])
}

/// Writes one file, SVG or PNG by the extension of `path`.
pub fn write_figure_to(fig: &Figure, path: &Path) -> Result<(), PlotError> {
    register_font()?;
    let size = (fig.panel_width * fig.panels.len().max(1) as u32, fig.height);
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("svg") => {
            let mut svg = String::new();
            draw(SVGBackend::with_string(&mut svg, size).into_drawing_area(), fig)?;
            output::write_atomic(path, svg.as_bytes())?;
            Ok(())
        }
        Some("png") => output::write_atomic_with(path, |tmp| {
            draw(BitMapBackend::new(tmp, size).into_drawing_area(), fig)
        }),
        _ => Err(PlotError(format!(
            "the plot file '{}' must end in .svg or .png",
            path.display()
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    const EXTREMES: [f64; 14] = [
        1e308,
        -1e308,
        f64::MAX,
        4e-324,
        2.2e-308,
        f64::MIN_POSITIVE,
        0.0,
        -0.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1.0,
        1e-300,
        1e300,
    ];

    #[test]
    fn log_axis_ranges_are_finite_positive_and_bounded_for_any_bounds() {
        for lo in EXTREMES {
            for hi in EXTREMES {
                let (a, b) = log_axis_range(lo, hi);
                // Written so that NaN fails.
                assert!(
                    a >= LOG_AXIS_LIMITS.0 && b <= LOG_AXIS_LIMITS.1,
                    "{lo} {hi}: {a} {b}"
                );
                assert!(b > a * (1.0 + 1e-7), "{lo} {hi}: {a} {b}");
                assert!(
                    b.log10() - a.log10() <= MAX_AXIS_DECADES + 1e-6,
                    "{lo} {hi}: {a} {b}"
                );
                assert!((b * 10.0 * (1.0 + 1e-9)).is_finite());
                assert!(
                    (b * (1.0 + 1e-9) / (a * (1.0 - 1e-9))).is_finite(),
                    "{lo} {hi}: {a} {b}"
                );
            }
        }
        assert_eq!(log_axis_range(1.0, 100.0), (1.0, 100.0));
    }

    #[test]
    fn linear_axis_ranges_have_a_finite_width_for_any_bounds() {
        for lo in EXTREMES {
            for hi in EXTREMES {
                let (a, b) = linear_axis_range(lo, hi);
                let w = b - a;
                assert!(w.is_finite() && w > 0.0, "{lo} {hi}: {a} {b}");
                assert!(w > a.abs().max(b.abs()) * 1e-12, "{lo} {hi}: {a} {b}");
            }
        }
        assert_eq!(linear_axis_range(-2.0, 3.0), (-2.0, 3.0));
    }

    fn panel(points: Vec<(f64, f64)>, x_range: (f64, f64), y_range: Option<(f64, f64)>) -> Panel {
        Panel {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_range,
            y_range,
            y_floor: PSD_FLOOR,
            series: vec![Series {
                label: "s".into(),
                points,
                color: PALETTE[0],
                stroke: Stroke::Solid,
                width: 1,
            }],
            legend: Legend::UpperRight,
        }
    }

    /// A line that dips below the range is cut where it crosses the edge (in log
    /// coordinates) and resumes where it comes back; nothing is drawn along the edge.
    #[test]
    fn polylines_are_cut_at_the_edges_not_clamped() {
        let pts = [(1.0, 1.0), (10.0, 1e-4), (100.0, 1.0)];
        let runs = clip_polyline(&pts, (1.0, 100.0), (1e-2, 10.0));
        assert_eq!(runs.len(), 2, "{runs:?}");
        // Down four decades over one: the edge 1e-2 is crossed halfway, at x = 10^0.5.
        let cut = runs[0][1];
        assert!(
            (cut.0 - 10f64.sqrt()).abs() < 1e-9 && (cut.1 - 1e-2).abs() < 1e-14,
            "{cut:?}"
        );
        assert_eq!(runs[0][0], (1.0, 1.0));
        let back = runs[1][0];
        assert!((back.0 - 10f64.powf(1.5)).abs() < 1e-9, "{back:?}");
        assert_eq!(runs[1][1], (100.0, 1.0));
        // No drawn point lies below the range.
        assert!(runs.iter().flatten().all(|p| p.1 >= 1e-2 * (1.0 - 1e-12)));
        // Entirely outside: nothing; a zero breaks the line.
        assert!(clip_polyline(&[(1.0, 1e-9), (10.0, 1e-8)], (1.0, 10.0), (1.0, 2.0)).is_empty());
        let broken = clip_polyline(
            &[(1.0, 1.0), (2.0, 1.0), (3.0, 0.0), (4.0, 1.0), (5.0, 1.0)],
            (1.0, 10.0),
            (0.1, 10.0),
        );
        assert_eq!(
            broken,
            vec![vec![(1.0, 1.0), (2.0, 1.0)], vec![(4.0, 1.0), (5.0, 1.0)]]
        );
        // A NaN point breaks it too.
        let nan = clip_polyline(
            &[(1.0, 1.0), (2.0, f64::NAN), (3.0, 1.0)],
            (1.0, 10.0),
            (0.1, 10.0),
        );
        assert!(nan.is_empty(), "{nan:?}");
    }

    /// The automatic range follows the data (not whole decades) and stops six decades below
    /// the peak of a PSD.
    #[test]
    fn automatic_ranges_follow_the_data_with_a_floor() {
        let mut p = panel(vec![(1.0, 0.31), (10.0, 0.95)], (1.0, 10.0), None);
        p.legend = Legend::LowerLeft;
        let (lo, hi) = y_range(&p);
        assert!(lo < 0.31 && lo > 0.25 && hi > 0.95 && hi < 1.1, "{lo} {hi}");
        let p = panel(vec![(1.0, 1e-20), (10.0, 2.0)], (1.0, 10.0), None);
        let (lo, hi) = y_range(&p);
        // 2e-6 less 5 % of the six-decade span below; the legend's headroom above (one
        // entry: 20 % of the span).
        assert!(lo > 0.9e-6 && lo < 2e-6, "{lo}");
        assert!(hi > 2.0 * 10f64.powf(1.1) && hi < 2.0 * 10f64.powf(1.3), "{hi}");
        let ticks = log_ticks(0.25, 1.1);
        assert_eq!(ticks.len(), 8, "{ticks:?}"); // 0.3 … 0.9, 1
        assert!((ticks[0] - 0.3).abs() < 1e-12);
        let wide = log_ticks(1e-7, 3.0);
        assert_eq!(wide.len(), 8, "{wide:?}"); // 1e-7 … 1
        assert_eq!(tick(0.397), "0.397");
        assert_eq!(tick(39_400.0), "39.4k");
        assert_eq!(tick(1e-6), "1e-6");
        let mut shared = vec![
            panel(vec![(1.0, 1.0)], (1.0, 10.0), None),
            panel(vec![(1.0, 100.0)], (1.0, 10.0), None),
        ];
        share_y_range(&mut shared);
        assert_eq!(shared[0].y_range, shared[1].y_range);
        let (lo, hi) = shared[0].y_range.unwrap();
        assert!(lo < 1.0 && hi > 100.0, "{lo} {hi}");
    }

    /// Draws near the f64 limits end, quickly: the earlier version looped in the log-axis tick
    /// generation (an infinite bound after the rounding out to decades), allocating GiB.
    #[test]
    fn panels_near_the_f64_limits_are_drawn_quickly() {
        let cases = [
            panel(vec![(1.0, 1e308), (10.0, 1.7e308)], (0.5, 80.0), None),
            panel(vec![(1.0, 1e-300), (10.0, 4e-324)], (0.5, 80.0), None),
            panel(vec![(1.0, 1e308), (10.0, 1e-300)], (0.5, 80.0), None),
            panel(vec![(1.0, 1.0)], (4e-324, 1e308), None),
            panel(vec![(1.0, 1.0)], (0.5, 80.0), Some((1e-300, f64::INFINITY))),
            panel(vec![(1.0, 1.0)], (0.5, 80.0), Some((0.0, 1e308))),
            panel(vec![(1.0, 1.0)], (80.0, 0.5), Some((5.0, 5.0))),
            panel(vec![(1.0, 1.0)], (f64::NAN, f64::NAN), Some((f64::NAN, 1.0))),
        ];
        register_font().unwrap();
        for p in cases {
            let fig = Figure {
                title: "f".into(),
                panels: vec![p.clone()],
                panel_width: 300,
                height: 200,
            };
            let t = Instant::now();
            let mut svg = String::new();
            draw(
                SVGBackend::with_string(&mut svg, (300, 200)).into_drawing_area(),
                &fig,
            )
            .unwrap();
            assert!(t.elapsed() < Duration::from_secs(5), "{p:?}: {:?}", t.elapsed());
            assert!(svg.len() < 5_000_000, "{p:?}: {} bytes", svg.len());
        }
    }
}
