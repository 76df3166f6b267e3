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

fn decade_range(panel: &Panel) -> (f64, f64) {
    if let Some(r) = panel.y_range {
        return r;
    }
    let (lo, hi) = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| usable(p) && p.0 >= panel.x_range.0 && p.0 <= panel.x_range.1)
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)));
    if !(lo.is_finite() && hi > 0.0) {
        return (0.1, 10.0);
    }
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
    let x_decades = (panel.x_range.1 / panel.x_range.0).log10();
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
            (panel.x_range.0 * (1.0 - 1e-9)..panel.x_range.1 * (1.0 + 1e-9)).log_scale(),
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
