//! Plots for parameter variation: a ranked sensitivity bar chart, a parallel-coordinates view
//! of a sweep and a response surface of the objective over two swept parameters.
//!
//! Like [`crate::plot`], every chart is written as `<base>.svg` and `<base>.png`, atomically
//! ([`ridegen_analysis::output`]), with text in the bundled Ubuntu Light font registered by
//! [`crate::plot`] (no system font needed). Inputs are checked before anything is drawn, so
//! a rejected chart leaves no file behind; values that cannot be drawn (NaN, ±inf,
//! non-positive on a log axis) are skipped and the subtitle says how many.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};

use crate::plot::{PlotError, register_font};
use ridegen_analysis::number::Eng;
use ridegen_analysis::output;

/// A ranked bar chart of sensitivities, one bar per parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivityChart {
    /// Title above the chart.
    pub title: String,
    /// What the bars measure, used as the value-axis label, e.g. `"∂ln a_w / ∂ln p"`.
    pub quantity: String,
    /// `(parameter, value)`; drawn ranked by |value|, the largest at the top. Non-finite
    /// values are skipped (and named in the subtitle).
    pub bars: Vec<(String, f64)>,
}

/// One axis of a [`ParallelChart`].
#[derive(Debug, Clone, PartialEq)]
pub struct ParallelAxis {
    /// Quantity name, e.g. `"k_front"`.
    pub name: String,
    /// Unit, e.g. `"N/m"`; empty for a dimensionless quantity.
    pub unit: String,
    /// Scale this axis logarithmically (its values must then be positive).
    pub log: bool,
    /// The declared design range (a swept variable's `lo..hi`): the axis spans it whatever
    /// the drawn rows reach, so a best variant inside the range does not look bound-limited.
    /// `None`: the rows' own span. A bound that cannot be drawn (non-finite, non-positive on a
    /// log axis) is ignored.
    pub range: Option<(f64, f64)>,
}

/// A sweep: one row per variant, one value per axis.
#[derive(Debug, Clone, PartialEq)]
pub struct ParallelChart {
    /// Title above the chart.
    pub title: String,
    /// The axes, left to right (at least two).
    pub axes: Vec<ParallelAxis>,
    /// One row per variant, each with exactly one value per axis. Rows with a non-finite
    /// value (a failed variant), or a non-positive one on a log axis, are skipped.
    pub rows: Vec<Vec<f64>>,
    /// Per row, whether the variant is feasible (meets the constraints); empty: every row is.
    /// Infeasible rows are drawn grey, under the feasible ones, and take no part in the colour
    /// scale or the highlight — shown, not omitted. If no drawn row is feasible, all are
    /// coloured.
    pub feasible: Vec<bool>,
    /// The axis whose value colours the lines, usually the objective (the last axis).
    pub colour_axis: usize,
    /// Row index of the variant to emphasise (the best one): drawn thick and on top.
    pub highlight: Option<usize>,
}

/// Rows drawn at most by [`parallel_coordinates`]; beyond this an evenly spaced subset (plus
/// the highlighted row) is drawn, which keeps the SVG to a few hundred kB and the picture
/// unchanged in character, since 2000 semi-transparent lines already show the density.
pub const MAX_DRAWN_ROWS: usize = 2000;

/// The viridis colour at `t` in `0..=1` (clamped; NaN maps to the low end): plotters'
/// [`ViridisRGB`] (matplotlib's default colour map by van der Walt, Smith and Firing, 2015,
/// interpolated between eight anchors), which keeps the map's perceptual uniformity and its
/// legibility in greyscale and for colour-blind readers.
pub fn viridis(t: f64) -> RGBColor {
    // plotters clamps, but cannot place NaN on the map.
    ViridisRGB::get_color(if t.is_nan() { 0.0 } else { t })
}

/// `v` for a label: three significant digits in engineering form
/// ([`ridegen_analysis::number::Eng`]: `39.4k`, `0.397`, `1.20M`, `1.23e-5`).
pub fn eng(v: f64) -> String {
    Eng::new(v).compact().to_string()
}

/// `v` with its axis's unit, SI-prefixed where the unit takes a prefix (`39.4 kN/m`).
fn eng_unit(v: f64, unit: &str) -> String {
    Eng::new(v).unit(unit).compact().to_string()
}

/// [`eng`] without trailing zeros (`1k`, `2.5k`, `500`, `0.002`): for tick labels at round
/// values, where the zeros would only add clutter.
fn eng_short(v: f64) -> String {
    Eng::new(v).trimmed().compact().to_string()
}

fn err(e: impl std::fmt::Debug) -> PlotError {
    PlotError(format!("{e:?}"))
}

const INK: RGBColor = RGBColor(40, 40, 40);
const GRID: RGBColor = RGBColor(225, 225, 225);
/// Okabe–Ito blue and vermilion (as in [`crate::plot::PALETTE`]): distinct for colour-blind
/// readers, and neither occurs in viridis, so the highlight stands out on a parallel plot.
const BLUE: RGBColor = RGBColor(0, 114, 178);
const VERMILION: RGBColor = RGBColor(213, 94, 0);
/// Infeasible variants: shown, but out of the way.
const GREY: RGBColor = RGBColor(185, 185, 185);

fn font(size: u32) -> TextStyle<'static> {
    ("sans-serif", size).into_font().color(&INK)
}

fn anchored(size: u32, h: HPos, v: VPos) -> TextStyle<'static> {
    font(size).pos(Pos::new(h, v))
}

/// Width of `text` in pixels at `size`, for sizing label areas (a rough fallback if the font
/// cannot measure it).
fn text_width(text: &str, size: u32) -> u32 {
    ("sans-serif", size)
        .into_font()
        .box_size(text)
        .map_or(text.chars().count() as u32 * size / 2, |(w, _)| w)
}

/// `text` cut with "…" so that it is at most `max` pixels wide at `size`.
fn fit(text: &str, size: u32, max: u32) -> String {
    if text_width(text, size) <= max {
        return text.to_string();
    }
    let chars: Vec<char> = text.chars().collect();
    let mut n = chars.len();
    while n > 1 {
        n -= 1;
        let s: String = chars[..n].iter().collect::<String>() + "…";
        if text_width(&s, size) <= max {
            return s;
        }
    }
    "…".into()
}

/// Height of the header strip (title, subtitle, legend line) above every chart.
const HEADER: u32 = 100;

/// One legend entry in the header: a swatch and its text.
struct Key {
    colour: RGBColor,
    text: String,
}

/// Draws the title, the subtitle (notes about what was skipped) and a centred row of legend
/// keys. The legend lives in the header, outside the plotting area, so it never covers data.
fn header<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    notes: &[String],
    keys: &[Key],
) -> Result<(), PlotError> {
    let (w, _) = area.dim_in_pixel();
    let cx = w as i32 / 2;
    area.draw(&Text::new(
        title.to_string(),
        (cx, 12),
        anchored(26, HPos::Center, VPos::Top),
    ))
    .map_err(err)?;
    if !notes.is_empty() {
        let note = fit(&notes.join(" · "), 16, w.saturating_sub(40));
        area.draw(&Text::new(note, (cx, 46), anchored(16, HPos::Center, VPos::Top)))
            .map_err(err)?;
    }
    let widths: Vec<i32> = keys
        .iter()
        .map(|k| 22 + text_width(&k.text, 16) as i32 + 28)
        .collect();
    let mut x = cx - widths.iter().sum::<i32>() / 2;
    for (k, kw) in keys.iter().zip(&widths) {
        area.draw(&Rectangle::new([(x, 72), (x + 16, 86)], k.colour.filled()))
            .map_err(err)?;
        area.draw(&Text::new(
            k.text.clone(),
            (x + 22, 79),
            anchored(16, HPos::Left, VPos::Center),
        ))
        .map_err(err)?;
        x += kw;
    }
    Ok(())
}

/// A chart ready to draw on any backend: everything checked and laid out.
trait Render {
    fn size(&self) -> (u32, u32);
    fn render<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError>;
}

/// Writes `<base>.svg` and `<base>.png` atomically; returns both paths.
fn write_both(chart: &impl Render, base: &Path) -> Result<Vec<PathBuf>, PlotError> {
    register_font()?;
    let size = chart.size();
    let svg_path = base.with_extension("svg");
    let mut svg = String::new();
    chart.render(SVGBackend::with_string(&mut svg, size).into_drawing_area())?;
    output::write_atomic(&svg_path, svg.as_bytes())?;
    let png_path = base.with_extension("png");
    output::write_atomic_with(&png_path, |tmp| {
        chart.render(BitMapBackend::new(tmp, size).into_drawing_area())
    })?;
    Ok(vec![svg_path, png_path])
}

// ---------------------------------------------------------------------------------------
// Sensitivity bar chart
// ---------------------------------------------------------------------------------------

/// A [`SensitivityChart`] checked and ranked.
struct Bars<'a> {
    chart: &'a SensitivityChart,
    /// Finite bars, largest |value| first.
    ranked: Vec<(&'a str, f64)>,
    notes: Vec<String>,
    label_width: u32,
}

const BAR_LABEL_SIZE: u32 = 17;
/// Vertical space per bar, px: 60 bars still get a readable label each.
const BAR_PITCH: u32 = 28;

/// Writes a horizontal bar chart of `chart.bars`, ranked by |value| (largest at the top),
/// negative values left of the zero line, positive right, as `<base>.svg` and `<base>.png`;
/// returns both paths. The height grows with the number of bars.
///
/// Errors: no bars at all, or a file that cannot be written. Non-finite values are skipped
/// and named in the subtitle; if none is left the chart is drawn empty with that note, so a
/// study still gets a plot that says what went wrong.
pub fn sensitivity_chart(chart: &SensitivityChart, base: &Path) -> Result<Vec<PathBuf>, PlotError> {
    if chart.bars.is_empty() {
        return Err(PlotError(format!(
            "the sensitivity chart '{}' has no bars",
            chart.title
        )));
    }
    register_font()?; // measuring the labels needs the font
    let mut ranked: Vec<(&str, f64)> = chart
        .bars
        .iter()
        .filter(|b| b.1.is_finite())
        .map(|(n, v)| (n.as_str(), *v))
        .collect();
    // Stable sort: equal magnitudes keep the caller's order.
    ranked.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    let mut notes = Vec::new();
    let skipped: Vec<String> = chart
        .bars
        .iter()
        .filter(|b| !b.1.is_finite())
        .map(|(n, v)| format!("{n} ({v})"))
        .collect();
    if !skipped.is_empty() {
        const NAMED: usize = 6;
        let more = skipped.len().saturating_sub(NAMED);
        let mut list = skipped[..skipped.len().min(NAMED)].join(", ");
        if more > 0 {
            list += &format!(" and {more} more");
        }
        notes.push(format!("{} non-finite value(s) not drawn: {list}", skipped.len()));
    }
    if !ranked.is_empty() && ranked.iter().all(|b| b.1 == 0.0) {
        notes.push("all values are zero".into());
    }
    let longest = ranked
        .iter()
        .map(|b| text_width(b.0, BAR_LABEL_SIZE))
        .max()
        .unwrap_or(0);
    // The label column fits the longest name up to 420 px (a third of the width); longer names
    // are cut with "…" rather than squeezing the bars.
    let label_width = longest.clamp(60, 420) + 16;
    write_both(
        &Bars {
            chart,
            ranked,
            notes,
            label_width,
        },
        base,
    )
}

impl Render for Bars<'_> {
    fn size(&self) -> (u32, u32) {
        (
            1200,
            (HEADER + 140 + BAR_PITCH * self.ranked.len() as u32).max(560),
        )
    }

    fn render<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        root.fill(&WHITE).map_err(err)?;
        let (top, body) = root.split_vertically(HEADER);
        let mut keys = Vec::new();
        if self.ranked.iter().any(|b| b.1 > 0.0) {
            keys.push(Key {
                colour: BLUE,
                text: "positive".into(),
            });
        }
        if self.ranked.iter().any(|b| b.1 < 0.0) {
            keys.push(Key {
                colour: VERMILION,
                text: "negative".into(),
            });
        }
        header(&top, &self.chart.title, &self.notes, &keys)?;

        let n = self.ranked.len();
        let lo = self.ranked.iter().fold(0.0_f64, |m, b| m.min(b.1));
        let hi = self.ranked.iter().fold(0.0_f64, |m, b| m.max(b.1));
        let span = hi - lo;
        // Room past the bar ends for the printed values; a side without bars gets none, so
        // an all-positive chart starts at the zero line.
        let (x0, x1) = if span == 0.0 {
            (-1.0, 1.0)
        } else {
            (
                if lo < 0.0 { lo - 0.16 * span } else { 0.0 },
                if hi > 0.0 { hi + 0.16 * span } else { 0.0 },
            )
        };
        let rows = n.max(1) as f64;
        let (x0, x1) = crate::plot::linear_axis_range(x0, x1);
        let mut cc = ChartBuilder::on(&body)
            .margin(16)
            .margin_right(28)
            .x_label_area_size(56)
            .y_label_area_size(self.label_width)
            .build_cartesian_2d(x0..x1, 0.0..rows)
            .map_err(err)?;
        let tick_span = x1 - x0;
        cc.configure_mesh()
            .disable_y_mesh()
            .y_labels(0)
            .x_labels(10)
            .x_desc(&self.chart.quantity)
            .x_label_formatter(&|v| tick(*v, tick_span))
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .light_line_style(TRANSPARENT)
            .bold_line_style(GRID)
            .draw()
            .map_err(err)?;

        // Rank r sits in row n-1-r, since y grows upwards and the largest goes on top.
        let row_px = {
            let (_, ys) = cc.plotting_area().get_pixel_range();
            (ys.end - ys.start) as f64 / rows
        };
        let thickness = (row_px * 0.7).min(40.0);
        let pad = ((row_px - thickness) / 2.0).max(0.0) as u32;
        for (r, &(_, v)) in self.ranked.iter().enumerate() {
            let y = (n - 1 - r) as f64;
            let colour = if v < 0.0 { VERMILION } else { BLUE };
            let mut bar = Rectangle::new([(v.min(0.0), y), (v.max(0.0), y + 1.0)], colour.filled());
            bar.set_margin(pad, pad, 0, 0);
            cc.draw_series(std::iter::once(bar)).map_err(err)?;
            let (h, dx) = if v < 0.0 {
                (HPos::Right, -6)
            } else {
                (HPos::Left, 6)
            };
            let label =
                EmptyElement::at((v, y + 0.5)) + Text::new(eng(v), (dx, 0), anchored(15, h, VPos::Center));
            cc.draw_series(std::iter::once(label)).map_err(err)?;
        }
        // The zero line over the bars, so that short bars still show which side they are on.
        cc.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, 0.0), (0.0, rows)],
            INK.stroke_width(2),
        )))
        .map_err(err)?;

        // Category labels: drawn by hand at each bar's centre because plotters' key points on
        // a numeric axis do not fall on every row once there are many.
        for (r, &(name, _)) in self.ranked.iter().enumerate() {
            let (px, py) = cc.backend_coord(&(x0, (n - 1 - r) as f64 + 0.5));
            let text = fit(name, BAR_LABEL_SIZE, self.label_width - 16);
            root.draw(&Text::new(
                text,
                (px - 8, py),
                anchored(BAR_LABEL_SIZE, HPos::Right, VPos::Center),
            ))
            .map_err(err)?;
        }
        root.present().map_err(err)?;
        Ok(())
    }
}

/// A tick label on a linear axis of width `span`: as many significant digits as the tick
/// spacing (a tenth of the span) needs, at least three, without trailing zeros, in engineering
/// form (`20k`, `0.55`, `39.4k`); never `-0`.
fn tick(v: f64, span: f64) -> String {
    if v.abs() <= span * 1e-9 || v == 0.0 {
        return "0".into();
    }
    Eng::new(v)
        .digits(tick_digits(v, span))
        .trimmed()
        .compact()
        .to_string()
}

/// The significant digits a value `v` on a scale of width `span` needs for steps of a tenth of
/// the span to differ: at least three, at most six.
fn tick_digits(v: f64, span: f64) -> usize {
    let needed = v.abs().max(span).log10().floor() - (span / 10.0).log10().floor() + 1.0;
    if needed.is_finite() {
        (needed as i64).clamp(3, 6) as usize
    } else {
        3
    }
}

// ---------------------------------------------------------------------------------------
// Parallel coordinates
// ---------------------------------------------------------------------------------------

/// Per-axis scale: values are mapped through `log10` when the axis is logarithmic, then
/// normalised to `lo..hi` of the drawn rows.
#[derive(Debug, Clone, Copy)]
struct Scale {
    log: bool,
    lo: f64,
    hi: f64,
}

impl Scale {
    fn forward(&self, v: f64) -> f64 {
        if self.log { v.log10() } else { v }
    }

    /// Position in `0..=1`; the middle for an axis on which every row has the same value.
    fn unit(&self, v: f64) -> f64 {
        if self.hi > self.lo {
            (self.forward(v) - self.lo) / (self.hi - self.lo)
        } else {
            0.5
        }
    }

    fn value_at(&self, t: f64) -> f64 {
        let x = self.lo + t * (self.hi - self.lo);
        if self.log { 10f64.powf(x) } else { x }
    }
}

/// A sweep checked and prepared for drawing (shared by the parallel plot and the response
/// surface).
struct Sweep<'a> {
    chart: &'a ParallelChart,
    scales: Vec<Scale>,
    /// The colour axis's scale over the coloured (feasible) rows.
    colour_scale: Scale,
    /// Per row: drawn grey (infeasible while others are feasible).
    grey: Vec<bool>,
    /// Indices of the rows that can be drawn.
    valid: Vec<usize>,
    /// The highlighted row, if it can be drawn.
    highlight: Option<usize>,
    notes: Vec<String>,
}

fn axis_title(a: &ParallelAxis) -> String {
    if a.unit.is_empty() {
        a.name.clone()
    } else {
        format!("{} [{}]", a.name, a.unit)
    }
}

impl<'a> Sweep<'a> {
    fn new(chart: &'a ParallelChart) -> Result<Self, PlotError> {
        let fail = |why: String| Err(PlotError(format!("the sweep chart '{}' {why}", chart.title)));
        let k = chart.axes.len();
        if k < 2 {
            return fail(format!("needs at least two axes, it has {k}"));
        }
        if chart.rows.is_empty() {
            return fail("has no rows".into());
        }
        if let Some((i, r)) = chart.rows.iter().enumerate().find(|(_, r)| r.len() != k) {
            return fail(format!("has {} values in row {i}, but {k} axes", r.len()));
        }
        if chart.colour_axis >= k {
            return fail(format!(
                "colours by axis {}, but has only {k} axes",
                chart.colour_axis
            ));
        }
        if !chart.feasible.is_empty() && chart.feasible.len() != chart.rows.len() {
            return fail(format!(
                "has {} feasibility flags, but {} rows",
                chart.feasible.len(),
                chart.rows.len()
            ));
        }
        if let Some(h) = chart.highlight.filter(|&h| h >= chart.rows.len()) {
            return fail(format!(
                "highlights row {h}, but has only {} rows",
                chart.rows.len()
            ));
        }
        let drawable = |r: &[f64]| {
            r.iter()
                .zip(&chart.axes)
                .all(|(v, a)| v.is_finite() && (!a.log || *v > 0.0))
        };
        let valid: Vec<usize> = (0..chart.rows.len())
            .filter(|&i| drawable(&chart.rows[i]))
            .collect();
        if valid.is_empty() {
            return fail(format!(
                "has no drawable row: all {} are infeasible (non-finite, or non-positive on a log axis)",
                chart.rows.len()
            ));
        }
        let feasible = |i: usize| chart.feasible.get(i).copied().unwrap_or(true);
        let any_feasible = valid.iter().any(|&i| feasible(i));
        let grey: Vec<bool> = (0..chart.rows.len())
            .map(|i| any_feasible && !feasible(i))
            .collect();
        let span = |j: usize, a: &ParallelAxis, rows: &mut dyn Iterator<Item = usize>| {
            let f = |v: f64| if a.log { v.log10() } else { v };
            let (lo, hi) = rows
                .map(|i| f(chart.rows[i][j]))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v), hi.max(v))
                });
            Scale { log: a.log, lo, hi }
        };
        let scales: Vec<Scale> = chart
            .axes
            .iter()
            .enumerate()
            .map(|(j, a)| {
                let mut s = span(j, a, &mut valid.iter().copied());
                // The declared range, where it can be drawn.
                if let Some((lo, hi)) = a.range {
                    for b in [lo, hi] {
                        if b.is_finite() && (!a.log || b > 0.0) {
                            let t = s.forward(b);
                            (s.lo, s.hi) = (s.lo.min(t), s.hi.max(t));
                        }
                    }
                }
                s
            })
            .collect();
        let c = chart.colour_axis;
        let colour_scale = span(
            c,
            &chart.axes[c],
            &mut valid.iter().copied().filter(|&i| !grey[i]),
        );
        let mut notes = Vec::new();
        let skipped = chart.rows.len() - valid.len();
        if skipped > 0 {
            notes.push(format!(
                "{skipped} of {} variants failed or not drawable, skipped",
                chart.rows.len()
            ));
        }
        let greyed = valid.iter().filter(|&&i| grey[i]).count();
        if greyed > 0 {
            notes.push(format!("{greyed} infeasible in grey"));
        } else if !any_feasible && !chart.feasible.is_empty() {
            notes.push("none feasible".into());
        }
        let highlight = chart
            .highlight
            .filter(|&h| valid.binary_search(&h).is_ok() && !grey[h]);
        if let (Some(h), None) = (chart.highlight, highlight) {
            notes.push(format!("highlighted variant #{h} is not drawable"));
        }
        Ok(Sweep {
            chart,
            scales,
            colour_scale,
            grey,
            valid,
            highlight,
            notes,
        })
    }

    /// Sorts `rows` into drawing order: those whose colour is nearest the highlight's (or the
    /// lowest, the usual optimum of a minimised objective such as a_w) last, i.e. on top, so
    /// that the good region is not buried under the rest.
    fn order(&self, rows: &mut [usize]) {
        let c = self.chart.colour_axis;
        let unit = |i: usize| self.colour_scale.unit(self.chart.rows[i][c]);
        let key = self.highlight.map_or(0.0, unit);
        // Grey (infeasible) rows first, i.e. underneath.
        rows.sort_by(|&a, &b| {
            self.grey[b]
                .cmp(&self.grey[a])
                .then((unit(b) - key).abs().total_cmp(&(unit(a) - key).abs()))
                .then(a.cmp(&b))
        });
    }

    fn colour(&self, row: usize) -> RGBColor {
        if self.grey[row] {
            return GREY;
        }
        let c = self.chart.colour_axis;
        viridis(self.colour_scale.unit(self.chart.rows[row][c]))
    }

    /// The highlight's legend key (shared by both sweep charts).
    fn highlight_key(&self) -> Option<Key> {
        self.highlight.map(|h| {
            let c = self.chart.colour_axis;
            Key {
                colour: VERMILION,
                text: format!(
                    "best variant #{h}: {} = {}",
                    self.chart.axes[c].name,
                    eng_unit(self.chart.rows[h][c], &self.chart.axes[c].unit)
                ),
            }
        })
    }
}

/// Draws a vertical colour bar for the colour axis in `x..x+w`, `top..bottom` (pixels), with
/// its title above and min/middle/max values to its right.
fn colour_bar<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    sweep: &Sweep,
    (x, w): (i32, i32),
    (top, bottom): (i32, i32),
) -> Result<(), PlotError> {
    let c = sweep.chart.colour_axis;
    let scale = sweep.colour_scale;
    // Four-pixel bands: smooth to the eye, and few enough elements to keep the SVG small.
    let mut y = top;
    while y < bottom {
        let y1 = (y + 4).min(bottom);
        let t = 1.0 - f64::from(y - top) / f64::from((bottom - top).max(1));
        root.draw(&Rectangle::new([(x, y), (x + w, y1)], viridis(t).filled()))
            .map_err(err)?;
        y = y1;
    }
    root.draw(&Rectangle::new([(x, top), (x + w, bottom)], INK.stroke_width(1)))
        .map_err(err)?;
    let ticks: &[f64] = if scale.hi > scale.lo {
        &[0.0, 0.25, 0.5, 0.75, 1.0]
    } else {
        &[0.5]
    };
    for &t in ticks {
        let py = bottom - (t * f64::from(bottom - top)).round() as i32;
        root.draw(&PathElement::new(
            vec![(x + w, py), (x + w + 5, py)],
            INK.stroke_width(1),
        ))
        .map_err(err)?;
        // As many digits as the bar's quarter steps need (1.30, 1.305, 1.31 — not 1.31 twice).
        let label = if scale.log {
            eng(scale.value_at(t))
        } else {
            let (v, span) = (scale.value_at(t), (scale.hi - scale.lo) * 2.5);
            Eng::new(v).digits(tick_digits(v, span)).compact().to_string()
        };
        root.draw(&Text::new(
            label,
            (x + w + 8, py),
            anchored(15, HPos::Left, VPos::Center),
        ))
        .map_err(err)?;
    }
    let axis = &sweep.chart.axes[c];
    let title = axis_title(axis) + if axis.log { " (log)" } else { "" };
    // Above the top tick label (which is centred on the bar's top edge, reaching ~9 px above
    // it) with a clear gap, centred on the bar but kept inside the image.
    let (image_w, _) = root.dim_in_pixel();
    let title = fit(&title, 16, 290);
    let tw = text_width(&title, 16) as i32;
    let cx = (x + w / 2).min(image_w as i32 - 8 - tw / 2);
    root.draw(&Text::new(
        title,
        (cx, top - 22),
        anchored(16, HPos::Center, VPos::Bottom),
    ))
    .map_err(err)?;
    Ok(())
}

/// Writes a parallel-coordinates plot of a sweep as `<base>.svg` and `<base>.png`; returns
/// both paths.
///
/// Every axis is vertical and spans the drawn rows' min..max together with its declared range
/// ([`ParallelAxis::range`]; of log10 of the values for a log axis), with its name and unit
/// below it and its ends printed. Lines are coloured on viridis by `colour_axis` (infeasible
/// rows grey, underneath), with a colour bar at the right; the
/// highlighted row is drawn thick, in vermilion, on top. Beyond [`MAX_DRAWN_ROWS`] drawable
/// rows an evenly spaced subset is drawn (plus the highlight), as the subtitle says.
///
/// Errors: fewer than two axes, no rows, a row whose length differs from the axis count, a
/// colour axis or highlight out of range, no drawable row at all, or a file that cannot be
/// written.
pub fn parallel_coordinates(chart: &ParallelChart, base: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let mut sweep = Sweep::new(chart)?;
    let n = sweep.valid.len();
    let mut drawn: Vec<usize> = if n > MAX_DRAWN_ROWS {
        // Evenly spaced by index, so the same input always gives the same picture.
        (0..MAX_DRAWN_ROWS)
            .map(|k| sweep.valid[k * n / MAX_DRAWN_ROWS])
            .collect()
    } else {
        sweep.valid.clone()
    };
    if n > MAX_DRAWN_ROWS {
        sweep.notes.push(format!(
            "showing {MAX_DRAWN_ROWS} of {n} drawable variants (evenly spaced subset)"
        ));
    } else {
        sweep.notes.insert(0, format!("{n} variants"));
    }
    drawn.retain(|&i| Some(i) != sweep.highlight);
    sweep.order(&mut drawn);
    write_both(&Parallel { sweep, drawn }, base)
}

struct Parallel<'a> {
    sweep: Sweep<'a>,
    /// Rows to draw, in drawing order (the highlight excluded: it is drawn last).
    drawn: Vec<usize>,
}

/// Pixel geometry of the parallel plot.
const PAR_LEFT: i32 = 100;
const PAR_RIGHT_MARGIN: i32 = 230;
const PAR_TOP_GAP: i32 = 44;
const PAR_BOTTOM: i32 = 110;

impl Render for Parallel<'_> {
    fn size(&self) -> (u32, u32) {
        let k = self.sweep.chart.axes.len() as u32;
        ((150 * k + 340).max(1200), 800)
    }

    fn render<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let chart = self.sweep.chart;
        let (w, h) = self.size();
        root.fill(&WHITE).map_err(err)?;
        let mut keys = Vec::new();
        keys.extend(self.sweep.highlight_key());
        header(&root, &chart.title, &self.sweep.notes, &keys)?;

        let k = chart.axes.len();
        let (left, right) = (PAR_LEFT, w as i32 - PAR_RIGHT_MARGIN);
        let (top, bottom) = (HEADER as i32 + PAR_TOP_GAP, h as i32 - PAR_BOTTOM);
        let ax = |j: usize| left + ((right - left) as f64 * j as f64 / (k - 1) as f64).round() as i32;
        let ay = |t: f64| bottom - (t * f64::from(bottom - top)).round() as i32;

        // Quartile guides: a light grid to read positions between the printed ends.
        for t in [0.0, 0.25, 0.5, 0.75, 1.0] {
            root.draw(&PathElement::new(
                vec![(left, ay(t)), (right, ay(t))],
                GRID.stroke_width(1),
            ))
            .map_err(err)?;
        }

        let polyline = |row: usize| -> Vec<(i32, i32)> {
            (0..k)
                .map(|j| (ax(j), ay(self.sweep.scales[j].unit(chart.rows[row][j]))))
                .collect()
        };
        // Thin, semi-transparent lines: dense bundles read as darker, single outliers stay
        // faint, and thousands of lines do not turn into a solid block.
        let m = self.drawn.len().max(1) as f64;
        let alpha = (10.0 / m.sqrt()).clamp(0.12, 0.9);
        let width = if m <= 50.0 { 2 } else { 1 };
        for &row in &self.drawn {
            let style = self.sweep.colour(row).mix(alpha).stroke_width(width);
            root.draw(&PathElement::new(polyline(row), style)).map_err(err)?;
        }

        // Axes over the lines, so that they stay visible under dense bundles.
        for (j, a) in chart.axes.iter().enumerate() {
            let x = ax(j);
            root.draw(&PathElement::new(
                vec![(x, top), (x, bottom)],
                INK.stroke_width(2),
            ))
            .map_err(err)?;
            let s = self.sweep.scales[j];
            let (lo, hi) = (s.value_at(0.0), s.value_at(1.0));
            let end = |t: String, y: i32, v: VPos| {
                root.draw(&Text::new(t, (x, y), anchored(15, HPos::Center, v)))
                    .map_err(err)
            };
            if s.hi > s.lo {
                end(eng(hi), top - 10, VPos::Bottom)?;
                end(eng(lo), bottom + 10, VPos::Top)?;
            } else {
                end(format!("all {}", eng(lo)), top - 10, VPos::Bottom)?;
            }
            let slot = (((right - left) / (k as i32 - 1)) - 8).max(40) as u32;
            root.draw(&Text::new(
                fit(&a.name, 18, slot),
                (x, bottom + 36),
                anchored(18, HPos::Center, VPos::Top),
            ))
            .map_err(err)?;
            let mut unit = if a.unit.is_empty() {
                String::from("[–]")
            } else {
                format!("[{}]", a.unit)
            };
            if a.log {
                unit += " log";
            }
            root.draw(&Text::new(
                fit(&unit, 15, slot),
                (x, bottom + 62),
                anchored(15, HPos::Center, VPos::Top),
            ))
            .map_err(err)?;
        }

        if let Some(row) = self.sweep.highlight {
            let pts = polyline(row);
            root.draw(&PathElement::new(pts.clone(), WHITE.stroke_width(8)))
                .map_err(err)?;
            root.draw(&PathElement::new(pts.clone(), VERMILION.stroke_width(4)))
                .map_err(err)?;
            for p in pts {
                root.draw(&Circle::new(p, 5, VERMILION.filled())).map_err(err)?;
            }
        }

        colour_bar(&root, &self.sweep, (w as i32 - 150, 24), (top, bottom))?;
        root.present().map_err(err)?;
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// Response surface
// ---------------------------------------------------------------------------------------

/// Writes the response surface of a sweep over two of its axes as `<base>.svg` and
/// `<base>.png`: each drawable row is a point at (`x_axis`, `y_axis`) coloured on viridis by
/// the colour axis (the objective), with a colour bar at the right and the highlighted row
/// ringed. When the rows form a full grid over the two axes (each pair once) the points are
/// drawn as filled cells, a heat map; otherwise as dots. Log axes are drawn in decades.
///
/// Errors: as [`parallel_coordinates`], plus an axis index out of range or `x_axis ==
/// y_axis`.
pub fn response_surface(
    chart: &ParallelChart,
    x_axis: usize,
    y_axis: usize,
    base: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut sweep = Sweep::new(chart)?;
    let k = chart.axes.len();
    if x_axis >= k || y_axis >= k || x_axis == y_axis {
        return Err(PlotError(format!(
            "the response surface '{}' needs two different axes below {k}, not {x_axis} and {y_axis}",
            chart.title
        )));
    }
    sweep.notes.insert(0, format!("{} variants", sweep.valid.len()));
    let grid = Grid::detect(&sweep, x_axis, y_axis);
    write_both(
        &Surface {
            sweep,
            x_axis,
            y_axis,
            grid,
        },
        base,
    )
}

/// The distinct (transformed) values of a full grid over two axes, sorted.
struct Grid {
    xs: Vec<f64>,
    ys: Vec<f64>,
}

impl Grid {
    /// A grid if every (x, y) pair of the distinct values occurs exactly once and each axis
    /// has at least two values (a heat map of one column says less than dots do).
    fn detect(sweep: &Sweep, xa: usize, ya: usize) -> Option<Grid> {
        let rows = &sweep.chart.rows;
        let distinct = |j: usize| {
            let mut v: Vec<f64> = sweep
                .valid
                .iter()
                .map(|&i| sweep.scales[j].forward(rows[i][j]))
                .collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        };
        let (xs, ys) = (distinct(xa), distinct(ya));
        if xs.len() < 2 || ys.len() < 2 || xs.len() * ys.len() != sweep.valid.len() {
            return None;
        }
        let mut pairs: Vec<(f64, f64)> = sweep
            .valid
            .iter()
            .map(|&i| {
                (
                    sweep.scales[xa].forward(rows[i][xa]),
                    sweep.scales[ya].forward(rows[i][ya]),
                )
            })
            .collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        pairs.dedup();
        (pairs.len() == sweep.valid.len()).then_some(Grid { xs, ys })
    }

    /// The cell edges around `v` in sorted `vals`: halfway to the neighbours.
    fn cell(vals: &[f64], v: f64) -> (f64, f64) {
        let i = vals.partition_point(|&u| u < v).min(vals.len() - 1);
        let below = if i > 0 {
            (vals[i] - vals[i - 1]) / 2.0
        } else {
            (vals[1] - vals[0]) / 2.0
        };
        let above = if i + 1 < vals.len() {
            (vals[i + 1] - vals[i]) / 2.0
        } else {
            below
        };
        (vals[i] - below, vals[i] + above)
    }
}

struct Surface<'a> {
    sweep: Sweep<'a>,
    x_axis: usize,
    y_axis: usize,
    grid: Option<Grid>,
}

/// Tick positions (in log10 units) for a log axis over `a..=b`: [`super::log_ticks`]'s round
/// values (1, 2 and 5 times powers of ten; only powers of ten beyond three decades; every
/// integer mantissa below 1.2 decades), in the surface's log10 coordinates.
fn log_ticks(a: f64, b: f64) -> Vec<f64> {
    super::log_ticks(10f64.powf(a), 10f64.powf(b))
        .into_iter()
        .map(f64::log10)
        .collect()
}

impl Render for Surface<'_> {
    fn size(&self) -> (u32, u32) {
        (1200, 800)
    }

    fn render<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let chart = self.sweep.chart;
        let (xs, ys) = (self.sweep.scales[self.x_axis], self.sweep.scales[self.y_axis]);
        let (w, h) = self.size();
        root.fill(&WHITE).map_err(err)?;
        let keys: Vec<Key> = self.sweep.highlight_key().into_iter().collect();
        header(&root, &chart.title, &self.sweep.notes, &keys)?;

        let pad = |s: &Scale| {
            let span = if s.hi > s.lo { s.hi - s.lo } else { 1.0 };
            (s.lo - 0.04 * span, s.hi + 0.04 * span)
        };
        let (mut x0, mut x1) = pad(&xs);
        let (mut y0, mut y1) = pad(&ys);
        if let Some(g) = &self.grid {
            // Cells reach halfway to the next value, so the outer cells set the range.
            (x0, x1) = (
                Grid::cell(&g.xs, g.xs[0]).0,
                Grid::cell(&g.xs, g.xs[g.xs.len() - 1]).1,
            );
            (y0, y1) = (
                Grid::cell(&g.ys, g.ys[0]).0,
                Grid::cell(&g.ys, g.ys[g.ys.len() - 1]).1,
            );
            // The declared ranges still span the axes.
            (x0, x1) = (x0.min(xs.lo), x1.max(xs.hi));
            (y0, y1) = (y0.min(ys.lo), y1.max(ys.hi));
        }
        let (x0, x1) = crate::plot::linear_axis_range(x0, x1);
        let (y0, y1) = crate::plot::linear_axis_range(y0, y1);
        let area = root.margin(HEADER, 0, 0, 0);
        let plot_area = area.margin(0, 0, 0, 230);
        let mut cc = ChartBuilder::on(&plot_area)
            .margin(16)
            .x_label_area_size(60)
            .y_label_area_size(90)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        let desc = |a: &ParallelAxis| axis_title(a) + if a.log { " (log)" } else { "" };
        let (xd, yd) = (desc(&chart.axes[self.x_axis]), desc(&chart.axes[self.y_axis]));
        // A log axis is drawn in log10 units; plotters would put its ticks at round log10
        // values (398, 631, …), so its ticks are drawn by hand at round values instead.
        let (x_span, y_span) = (xs.hi - xs.lo, ys.hi - ys.lo);
        cc.configure_mesh()
            .x_desc(&xd)
            .y_desc(&yd)
            .x_labels(if xs.log { 0 } else { 10 })
            .y_labels(if ys.log { 0 } else { 10 })
            .x_label_formatter(&|v| tick(*v, x_span))
            .y_label_formatter(&|v| tick(*v, y_span))
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .light_line_style(TRANSPARENT)
            .bold_line_style(GRID)
            .draw()
            .map_err(err)?;

        if xs.log {
            for t in log_ticks(x0, x1) {
                cc.draw_series([PathElement::new(vec![(t, y0), (t, y1)], GRID.stroke_width(1))])
                    .map_err(err)?;
                let (px, py) = cc.backend_coord(&(t, y0));
                root.draw(&PathElement::new(
                    vec![(px, py), (px, py + 5)],
                    INK.stroke_width(1),
                ))
                .map_err(err)?;
                let style = anchored(16, HPos::Center, VPos::Top);
                root.draw(&Text::new(eng_short(10f64.powf(t)), (px, py + 8), style))
                    .map_err(err)?;
            }
        }
        if ys.log {
            for t in log_ticks(y0, y1) {
                cc.draw_series([PathElement::new(vec![(x0, t), (x1, t)], GRID.stroke_width(1))])
                    .map_err(err)?;
                let (px, py) = cc.backend_coord(&(x0, t));
                root.draw(&PathElement::new(
                    vec![(px - 5, py), (px, py)],
                    INK.stroke_width(1),
                ))
                .map_err(err)?;
                let style = anchored(16, HPos::Right, VPos::Center);
                root.draw(&Text::new(eng_short(10f64.powf(t)), (px - 8, py), style))
                    .map_err(err)?;
            }
        }

        let rows = &chart.rows;
        let at = |i: usize| (xs.forward(rows[i][self.x_axis]), ys.forward(rows[i][self.y_axis]));
        match &self.grid {
            Some(g) => {
                cc.draw_series(self.sweep.valid.iter().map(|&i| {
                    let (x, y) = at(i);
                    let (xa, xb) = Grid::cell(&g.xs, x);
                    let (ya, yb) = Grid::cell(&g.ys, y);
                    Rectangle::new([(xa, ya), (xb, yb)], self.sweep.colour(i).filled())
                }))
                .map_err(err)?;
            }
            None => {
                let n = self.sweep.valid.len();
                let (r, alpha) = if n <= 500 {
                    (6, 0.9)
                } else if n <= 5000 {
                    (4, 0.7)
                } else {
                    (2, 0.5)
                };
                let mut order = self.sweep.valid.clone();
                self.sweep.order(&mut order);
                cc.draw_series(
                    order
                        .into_iter()
                        .map(|i| Circle::new(at(i), r, self.sweep.colour(i).mix(alpha).filled())),
                )
                .map_err(err)?;
            }
        }
        if let Some(hl) = self.sweep.highlight {
            cc.draw_series([
                Circle::new(at(hl), 11, WHITE.stroke_width(5)),
                Circle::new(at(hl), 11, VERMILION.stroke_width(3)),
            ])
            .map_err(err)?;
        }
        let (top, bottom) = (HEADER as i32 + 16 + 30, h as i32 - 16 - 60);
        colour_bar(&root, &self.sweep, (w as i32 - 150, 24), (top, bottom))?;
        root.present().map_err(err)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("ridegen-variation-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    /// Both files exist; the SVG is non-empty and contains every `needle`; the PNG has the
    /// PNG signature.
    fn check(paths: &[PathBuf], needles: &[&str]) {
        assert_eq!(paths.len(), 2);
        let svg = std::fs::read_to_string(&paths[0]).unwrap();
        assert!(!svg.is_empty());
        for n in needles {
            assert!(svg.contains(n), "SVG lacks {n:?}");
        }
        let png = std::fs::read(&paths[1]).unwrap();
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "not a PNG");
    }

    fn bars(vals: &[(&str, f64)]) -> SensitivityChart {
        SensitivityChart {
            title: "Sensitivity of a_w".into(),
            quantity: "∂ln a_w / ∂ln p".into(),
            bars: vals.iter().map(|(n, v)| (n.to_string(), *v)).collect(),
        }
    }

    #[test]
    fn sensitivity_writes_both_files_with_every_name() {
        let c = bars(&[
            ("k_front", 0.42),
            ("c_rear", -0.31),
            ("m_body", -0.05),
            ("k_tyre", 0.12),
        ]);
        let paths = sensitivity_chart(&c, &tmp("sens")).unwrap();
        check(
            &paths,
            &["Sensitivity of a_w", "k_front", "c_rear", "m_body", "k_tyre"],
        );
    }

    #[test]
    fn sensitivity_ranks_by_magnitude() {
        let c = bars(&[("small", 0.1), ("big", -0.9), ("mid", 0.5)]);
        let paths = sensitivity_chart(&c, &tmp("rank")).unwrap();
        let svg = std::fs::read_to_string(&paths[0]).unwrap();
        // The labels are drawn top to bottom, in rank order.
        let pos = |s: &str| svg.find(&format!("\n{s}\n")).unwrap();
        assert!(pos("big") < pos("mid") && pos("mid") < pos("small"));
    }

    #[test]
    fn sensitivity_rejects_empty_input() {
        let e = sensitivity_chart(&bars(&[]), &tmp("empty")).unwrap_err();
        assert!(e.0.contains("no bars"), "{e}");
        assert!(!tmp("empty.svg").exists());
    }

    #[test]
    fn sensitivity_survives_nan_inf_and_zeros() {
        let c = bars(&[("a", f64::NAN), ("b", 0.0), ("c", f64::INFINITY), ("d", 0.0)]);
        let paths = sensitivity_chart(&c, &tmp("nan")).unwrap();
        check(&paths, &["a (NaN)", "c (inf)", "all values are zero"]);
        let all_nan = bars(&[("x", f64::NAN)]);
        check(
            &sensitivity_chart(&all_nan, &tmp("allnan")).unwrap(),
            &["x (NaN)"],
        );
    }

    #[test]
    fn sensitivity_handles_sixty_bars() {
        let names: Vec<String> = (0..60).map(|i| format!("param_{i:02}")).collect();
        let vals: Vec<(&str, f64)> = names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.as_str(), (i as f64 - 29.5) * 0.013))
            .collect();
        let paths = sensitivity_chart(&bars(&vals), &tmp("sixty")).unwrap();
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        check(&paths, &refs);
    }

    fn sweep(n: usize) -> ParallelChart {
        // A deterministic pseudo-random sweep (no rand dependency): a linear congruential
        // generator gives well-spread values in 0..1.
        let mut s: u64 = 12345;
        let mut next = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let rows: Vec<Vec<f64>> = (0..n)
            .map(|_| {
                let k = 10e3 + 30e3 * next();
                let c = 10f64.powf(2.5 + next());
                let m = 300.0 + 200.0 * next();
                let aw =
                    0.3 + 0.5 * ((k - 25e3) / 15e3).powi(2) + 0.2 * (c.log10() - 3.0).abs() + 0.1 * next();
                vec![k, c, m, aw]
            })
            .collect();
        let best = (0..n).min_by(|&a, &b| rows[a][3].total_cmp(&rows[b][3]));
        ParallelChart {
            title: "Front suspension sweep".into(),
            axes: vec![
                ParallelAxis {
                    name: "k_front".into(),
                    unit: "N/m".into(),
                    log: false,
                    range: None,
                },
                ParallelAxis {
                    name: "c_front".into(),
                    unit: "N·s/m".into(),
                    log: true,
                    range: None,
                },
                ParallelAxis {
                    name: "m_body".into(),
                    unit: "kg".into(),
                    log: false,
                    range: None,
                },
                ParallelAxis {
                    name: "a_w".into(),
                    unit: "m/s²".into(),
                    log: false,
                    range: None,
                },
            ],
            rows,
            feasible: Vec::new(),
            colour_axis: 3,
            highlight: best,
        }
    }

    #[test]
    fn parallel_writes_both_files_with_every_axis() {
        let paths = parallel_coordinates(&sweep(300), &tmp("par")).unwrap();
        check(
            &paths,
            &[
                "Front suspension sweep",
                "k_front",
                "c_front",
                "m_body",
                "a_w",
                "N/m",
                "best variant",
            ],
        );
    }

    #[test]
    fn parallel_rejects_bad_input() {
        let mut c = sweep(10);
        c.rows.clear();
        assert!(parallel_coordinates(&c, &tmp("p_empty")).is_err());
        let mut c = sweep(10);
        c.axes.truncate(1);
        c.rows.iter_mut().for_each(|r| r.truncate(1));
        c.colour_axis = 0;
        assert!(parallel_coordinates(&c, &tmp("p_oneaxis")).is_err());
        let mut c = sweep(10);
        c.rows[3].pop();
        assert!(parallel_coordinates(&c, &tmp("p_ragged")).is_err());
        let mut c = sweep(10);
        c.colour_axis = 9;
        assert!(parallel_coordinates(&c, &tmp("p_colour")).is_err());
        let mut c = sweep(10);
        c.highlight = Some(10);
        assert!(parallel_coordinates(&c, &tmp("p_hl")).is_err());
        assert!(!tmp("p_empty.svg").exists());
    }

    #[test]
    fn parallel_survives_nan_rows() {
        let mut c = sweep(50);
        c.rows[0][3] = f64::NAN;
        c.rows[1][1] = -5.0; // non-positive on the log axis
        c.rows[2][0] = f64::INFINITY;
        c.highlight = Some(0);
        let paths = parallel_coordinates(&c, &tmp("p_nan")).unwrap();
        check(&paths, &["3 of 50 variants", "#0 is not drawable"]);
        c.rows.iter_mut().for_each(|r| r[3] = f64::NAN);
        let e = parallel_coordinates(&c, &tmp("p_allnan")).unwrap_err();
        assert!(e.0.contains("no drawable row"), "{e}");
    }

    #[test]
    fn parallel_constant_axis_and_subset() {
        let mut c = sweep(5000);
        c.rows.iter_mut().for_each(|r| r[2] = 400.0);
        let paths = parallel_coordinates(&c, &tmp("p_big")).unwrap();
        check(&paths, &["showing 2000 of 5000", "all 400"]);
    }

    #[test]
    fn parallel_twenty_thousand_rows_in_reasonable_time() {
        let t = std::time::Instant::now();
        check(
            &parallel_coordinates(&sweep(20_000), &tmp("p_20k")).unwrap(),
            &["showing 2000 of 20000"],
        );
        // Generous: a debug build on a loaded two-core machine takes well under this.
        assert!(t.elapsed().as_secs() < 60, "{:?}", t.elapsed());
    }

    #[test]
    fn surface_scatter_and_grid() {
        let paths = response_surface(&sweep(400), 0, 1, &tmp("surf")).unwrap();
        check(
            &paths,
            &[
                "Front suspension sweep",
                "k_front [N/m]",
                "c_front [N·s/m] (log)",
                "a_w [m/s²]",
            ],
        );
        let mut g = sweep(0);
        for i in 0..12 {
            for j in 0..9 {
                let (k, c) = (10e3 + 2.5e3 * i as f64, 10f64.powf(2.5 + j as f64 / 8.0));
                g.rows.push(vec![
                    k,
                    c,
                    400.0,
                    0.3 + ((k - 25e3) / 15e3).powi(2) + (c.log10() - 3.0).abs(),
                ]);
            }
        }
        g.highlight = (0..g.rows.len()).min_by(|&a, &b| g.rows[a][3].total_cmp(&g.rows[b][3]));
        let grid = Sweep::new(&g).unwrap();
        assert!(Grid::detect(&grid, 0, 1).is_some());
        check(
            &response_surface(&g, 0, 1, &tmp("surf_grid")).unwrap(),
            &["108 variants"],
        );
        assert!(response_surface(&g, 1, 1, &tmp("surf_bad")).is_err());
        assert!(response_surface(&g, 0, 7, &tmp("surf_bad")).is_err());
    }

    #[test]
    fn labels_are_engineering_numbers() {
        assert_eq!(eng(0.0), "0");
        assert_eq!(eng(12345.0), "12.3k");
        assert_eq!(eng(0.397), "0.397");
        assert_eq!(eng(-1000.0), "-1000");
        assert_eq!(eng(999.7), "1000");
        assert_eq!(eng(f64::NAN), "NaN");
        assert_eq!(eng_unit(39_432.0, "N/m"), "39.4 kN/m");
        assert_eq!(eng_short(1000.0), "1000");
        assert_eq!(eng_short(25_000.0), "25k");
        assert_eq!(eng_short(0.002), "0.002");
        // Linear ticks: enough digits for the spacing, never an exponent at moderate values.
        assert_eq!(tick(39_400.0, 110_000.0), "39.4k");
        assert_eq!(tick(150_000.0, 130_000.0), "150k");
        assert_eq!(tick(0.55, 0.4), "0.55");
        assert_eq!(tick(1.0005, 0.002), "1.0005");
        assert_eq!(tick(1e-12, 1.0), "0");
        let t = log_ticks(2.5, 4.0);
        assert_eq!(t.len(), 5); // 500, 1000, 2000, 5000, 10000
        assert!((t[1] - 3.0).abs() < 1e-12);
        assert_eq!(log_ticks(5.0, 5.7).len(), 5); // 100k … 500k
    }

    /// Infeasible rows are kept (grey), out of the colour scale and the highlight; the declared
    /// range widens the axis beyond the drawn rows.
    #[test]
    fn infeasible_rows_are_grey_and_declared_ranges_span_the_axes() {
        let mut c = sweep(40);
        c.axes[0].range = Some((1e3, 1e5));
        c.feasible = (0..40).map(|i| i % 4 != 0).collect();
        c.rows[0][3] = 100.0; // an infeasible outlier must not stretch the colours
        c.highlight = Some(0);
        let s = Sweep::new(&c).unwrap();
        assert_eq!(s.valid.len(), 40);
        assert!(s.grey[0] && !s.grey[1]);
        assert_eq!(s.colour(0), GREY);
        assert!(s.colour_scale.hi < 2.0, "{}", s.colour_scale.hi);
        assert_eq!(s.highlight, None);
        assert_eq!((s.scales[0].lo, s.scales[0].hi), (1e3, 1e5));
        let paths = parallel_coordinates(&c, &tmp("p_grey")).unwrap();
        check(&paths, &["10 infeasible in grey", "100k"]);
        c.feasible.pop();
        assert!(parallel_coordinates(&c, &tmp("p_flags")).is_err());
    }

    #[test]
    fn viridis_ends_and_clamps() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(254, 232, 37));
        assert_eq!(viridis(2.0), viridis(1.0));
        assert_eq!(viridis(-1.0), viridis(0.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        // Halfway between the fourth and fifth of the eight anchors.
        assert_eq!(viridis(0.5), RGBColor(35, 145, 140));
    }
}
