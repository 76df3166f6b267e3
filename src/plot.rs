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
    /// Legend text.
    pub label: String,
    /// Points `(x, y)`; points with a non-positive or non-finite coordinate are skipped (log
    /// axes).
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
    /// y range (both positive); `None`: from the data, rounded out to decades.
    pub y_range: Option<(f64, f64)>,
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

fn decade_range(panel: &Panel) -> (f64, f64) {
    let (ylo, yhi) = decade_range_raw(panel);
    log_axis_range(ylo, yhi)
}

fn decade_range_raw(panel: &Panel) -> (f64, f64) {
    if let Some(r) = panel.y_range {
        return r;
    }
    let (lo, hi) = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| {
            usable(p)
                && p.0 >= panel.x_range.0.min(panel.x_range.1)
                && p.0 <= panel.x_range.1.max(panel.x_range.0)
        })
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)));
    if !(lo.is_finite() && hi > 0.0) {
        return (0.1, 10.0);
    }
    // Inside the limits before rounding out (10^ceil(log10(1e308)) and the headroom overflow).
    let (min, max) = LOG_AXIS_LIMITS;
    let (lo, hi) = (lo.clamp(min, max / 100.0), hi.clamp(min, max / 100.0));
    let mut hi = 10f64.powf(hi.log10().ceil());
    if matches!(panel.legend, Legend::UpperLeft | Legend::UpperRight) {
        hi *= 10.0; // a decade of headroom for the legend
    }
    // At most MAX_DECADES decades: deep notches are clipped at the bottom edge.
    let lo = 10f64.powf(lo.log10().floor()).max(hi * 10f64.powi(-MAX_DECADES));
    if hi / lo < 10.0 { (hi / 10.0, hi) } else { (lo, hi) }
}

/// The most decades an automatic y range spans.
pub const MAX_DECADES: i32 = 5;

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel) -> Result<(), PlotError> {
    let (ylo, yhi) = decade_range(panel);
    let (xlo, xhi) = log_axis_range(panel.x_range.0, panel.x_range.1);
    let x_decades = (xhi / xlo).log10();
    let y_decades = (yhi / ylo).log10();
    // Nudge the range outwards so that a bound on a power of ten is seen as one (plotters
    // places log ticks from the first power of ten at or above the lower bound).
    let (ylo, yhi) = (ylo * (1.0 - 1e-9), yhi * (1.0 + 1e-9));
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(78)
        .build_cartesian_2d(
            (xlo * (1.0 - 1e-9)..xhi * (1.0 + 1e-9)).log_scale(),
            (ylo..yhi).log_scale(),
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
        .x_label_formatter(&|v| tick(*v, x_decades))
        .y_label_formatter(&|v| tick(*v, y_decades))
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(225, 225, 225))
        .draw()
        .map_err(err)?;
    for s in &panel.series {
        let color = RGBColor(s.color.0, s.color.1, s.color.2);
        let style = ShapeStyle::from(color).stroke_width(s.width.max(1));
        let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(usable).collect();
        let width = s.width.max(1);
        match s.stroke {
            Stroke::Solid => {
                chart
                    .draw_series(LineSeries::new(pts, style))
                    .map_err(err)?
                    .label(&s.label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(width))
                    });
            }
            Stroke::Dashed => {
                chart
                    .draw_series(DashedLineSeries::new(pts, 8, 5, style))
                    .map_err(err)?
                    .label(&s.label)
                    .legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (9, 0)], color.stroke_width(width))
                            + PathElement::new(vec![(15, 0), (24, 0)], color.stroke_width(width))
                    });
            }
            Stroke::Markers => {
                chart
                    .draw_series(LineSeries::new(pts.clone(), style))
                    .map_err(err)?
                    .label(&s.label)
                    .legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (24, 0)], color.stroke_width(width))
                            + Circle::new((12, 0), 3, color.filled())
                    });
                chart
                    .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, color.filled())))
                    .map_err(err)?;
            }
            Stroke::Points => {
                chart
                    .draw_series(pts.into_iter().map(|p| Circle::new(p, 4, color.filled())))
                    .map_err(err)?
                    .label(&s.label)
                    .legend(move |(x, y)| Circle::new((x + 12, y), 4, color.filled()));
            }
        }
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

/// Tick labels on a log axis spanning `decades`: only at mantissas 1, 2 and 5 (only at whole
/// decades beyond three decades), plain decimals without trailing zeros, scientific outside
/// 1e-3..1e4.
fn tick(v: f64, decades: f64) -> String {
    let a = v.abs();
    if a == 0.0 || !a.is_finite() {
        return String::new();
    }
    let mantissa = a / 10f64.powf(a.log10().floor());
    let near = |m: f64| (mantissa - m).abs() < 1e-6 * m || (mantissa - 10.0 * m).abs() < 1e-5 * m;
    let shown = near(1.0) || (decades <= 3.0 && (near(2.0) || near(5.0)));
    if !shown {
        String::new()
    } else if !(1e-3..1e4).contains(&a) {
        format!("{v:.0e}")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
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
