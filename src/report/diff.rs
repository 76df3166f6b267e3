//! The `diff` report's PSD plot. The report as text, Markdown and JSON is
//! `ridegen_report::diff`, re-exported here.

pub use ridegen_report::diff::*;

use crate::plot::{self, Figure, Legend, Panel, Series, Stroke};

/// The weighted PSD of `output` old vs new in `case`: `(frequencies, psd)` per side.
pub fn psd_figure(
    output: &str,
    case: &str,
    old: (&[f64], &[f64]),
    new: (&[f64], &[f64]),
    band: (f64, f64),
) -> Figure {
    let series = |label: &str, (f, p): (&[f64], &[f64]), color, stroke| Series {
        label: label.to_string(),
        points: f.iter().copied().zip(p.iter().copied()).collect(),
        color,
        stroke,
        width: 2,
    };
    Figure {
        title: format!("{output}: weighted acceleration PSD, old vs new ({case})"),
        panels: vec![Panel {
            title: "frequency-weighted (ISO 2631-1), wheelbase-filtered".into(),
            x_label: "frequency [Hz]".into(),
            y_label: "weighted PSD [(m/s²)²/Hz]".into(),
            x_range: band,
            y_range: None,
            y_floor: plot::PSD_FLOOR,
            series: vec![
                series("old", old, plot::PALETTE[0], Stroke::Dashed),
                series("new", new, plot::PALETTE[1], Stroke::Solid),
            ],
            legend: Legend::UpperRight,
        }],
        panel_width: 900,
        height: 600,
    }
}
