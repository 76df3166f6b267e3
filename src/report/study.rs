//! A study's plots (SVG and PNG) and the writer of its outputs (`report.md`, `results.csv` and
//! the plots, each atomically). Everything else of a study's report — the text table, the
//! Markdown, the CSV and the JSON summary — is `ridegen_report::study`, re-exported here.

pub use ridegen_report::study::*;

use crate::plot::{self, Figure, Legend, Panel, Series, Stroke};
use ridegen_analysis::output;
use ridegen_analysis::response::third_octave_rms;
use ridegen_analysis::study::Study;
use ridegen_analysis::study::run::StudyResults;
use ridegen_report::boundary;
use std::path::{Path, PathBuf};

/// One-third-octave bands shown: 0.5 Hz (band −3) to 80 Hz (band 19), within the study band.
fn shown_bands(study: &Study) -> impl Iterator<Item = i32> + '_ {
    (-3..=19).filter(move |&n| {
        let f = ridegen_runtime::weighting::exact_centre(n);
        f >= study.band.lo_hz() * 0.99 && f <= study.band.hi_hz() * 1.01
    })
}

fn speed_colors(i: usize) -> (u8, u8, u8) {
    plot::PALETTE[i % plot::PALETTE.len()]
}

fn spectra_figures(study: &Study, results: &StudyResults) -> Vec<(String, Figure)> {
    let mode = results.calibrated.as_ref().unwrap_or(&results.iso);
    let oi = plot_output(study);
    let out = &study.outputs[oi];
    let f = results.grid.frequencies();
    let boundary: Vec<(f64, f64)> = boundary::reduced_comfort_8h_vertical();
    let boundary_psd: Vec<(f64, f64)> = boundary
        .iter()
        .map(|&(fc, a)| (fc, a * a / (fc * (10f64.powf(0.05) - 10f64.powf(-0.05)))))
        .collect();
    let boundary_label = "ISO 2631:1978 8 h reduced comfort";
    let mode_note = if results.calibrated.is_some() {
        "calibrated roads"
    } else {
        "stated roads"
    };
    let mut figs = Vec::new();
    for (li, load) in study.loads.iter().enumerate() {
        let mut bands_panels = Vec::new();
        let mut psd_panels = Vec::new();
        for (ri, road) in study.roads.iter().enumerate() {
            let gd = mode.roads[ri].gd_n0;
            let title = format!(
                "{} (Gd(n0) = {})",
                road.label,
                ridegen_analysis::number::Eng::new(gd).unit("m³")
            );
            let mut bands = Vec::new();
            let mut psds = Vec::new();
            for (si, v) in study.speeds_kmh.iter().enumerate() {
                let psd: Vec<f64> = results.psd(mode, ri, li, si, oi).collect();
                bands.push(Series {
                    label: format!("{v} km/h"),
                    points: third_octave_rms(&results.grid, &psd, shown_bands(study)),
                    color: speed_colors(si),
                    stroke: Stroke::Markers,
                    width: 2,
                });
                psds.push(Series {
                    label: format!("{v} km/h"),
                    points: f.iter().copied().zip(psd.iter().copied()).collect(),
                    color: speed_colors(si),
                    stroke: Stroke::Solid,
                    width: 2,
                });
                // The spectrum whose integral is the reported a_w: |W(f)|² G(f).
                if let Some(w) = out.weighting {
                    psds.push(Series {
                        // The title says what the dashed twins are; the legend stays short.
                        label: String::new(),
                        points: f
                            .iter()
                            .zip(&psd)
                            .map(|(&f, &g)| (f, w.magnitude(f).powi(2) * g))
                            .collect(),
                        color: speed_colors(si),
                        stroke: Stroke::Dashed,
                        width: 2,
                    });
                }
            }
            bands.push(Series {
                label: boundary_label.into(),
                points: boundary.clone(),
                color: (0, 0, 0),
                stroke: Stroke::Dashed,
                width: 2,
            });
            psds.push(Series {
                label: format!("{boundary_label} (band r.m.s.² / bandwidth)"),
                points: boundary_psd.clone(),
                color: (0, 0, 0),
                stroke: Stroke::Dashed,
                width: 2,
            });
            let x_range = (study.band.lo_hz(), study.band.hi_hz());
            bands_panels.push(Panel {
                title: title.clone(),
                x_label: "one-third-octave band centre [Hz]".into(),
                y_label: "band r.m.s. acceleration [m/s²]".into(),
                x_range,
                y_range: None,
                y_floor: plot::AMPLITUDE_FLOOR,
                series: bands,
                legend: Legend::UpperRight,
            });
            psd_panels.push(Panel {
                title,
                x_label: "frequency [Hz]".into(),
                y_label: "acceleration PSD [(m/s²)²/Hz]".into(),
                x_range,
                y_range: None,
                y_floor: plot::PSD_FLOOR,
                series: psds,
                legend: Legend::UpperRight,
            });
        }
        // One y range for the roads (so they compare at a glance), from the data: the
        // automatic range's floor is 60 dB below the highest value (bands r.m.s., PSDs).
        plot::share_y_range(&mut bands_panels);
        plot::share_y_range(&mut psd_panels);
        figs.push((
            format!("spectra_third_octave_{}", load.name),
            Figure {
                title: format!(
                    "{}: {}, unweighted one-third-octave band r.m.s. ({mode_note})",
                    load.label, out.name
                ),
                panels: bands_panels,
                panel_width: 620,
                height: 560,
            },
        ));
        figs.push((
            format!("spectra_psd_{}", load.name),
            Figure {
                title: match out.weighting {
                    Some(w) => format!(
                        "{}: {}, PSD unweighted (solid) and {} weighted (dashed) ({mode_note})",
                        load.label,
                        out.name,
                        w.name()
                    ),
                    None => format!("{}: {}, unweighted PSD ({mode_note})", load.label, out.name),
                },
                panels: psd_panels,
                panel_width: 620,
                height: 560,
            },
        ));
    }
    figs
}

fn transfer_figure(study: &Study, results: &StudyResults) -> Figure {
    let oi = plot_output(study);
    let out = &study.outputs[oi];
    let f = results.grid.frequencies();
    let panels = study
        .loads
        .iter()
        .zip(&results.loads)
        .map(|(load, la)| {
            let mut series: Vec<Series> = study
                .speeds_kmh
                .iter()
                .enumerate()
                .map(|(si, v)| Series {
                    label: format!("all contacts, {v} km/h"),
                    points: f
                        .iter()
                        .copied()
                        .zip(la.transfer_squared[0][si][oi].iter().map(|h| h.sqrt()))
                        .collect(),
                    color: speed_colors(si),
                    stroke: Stroke::Solid,
                    width: 2,
                })
                .collect();
            series.push(Series {
                label: "front contact alone".into(),
                points: f
                    .iter()
                    .copied()
                    .zip(la.front_only_squared[oi].iter().map(|h| h.sqrt()))
                    .collect(),
                color: (90, 90, 90),
                stroke: Stroke::Dashed,
                width: 2,
            });
            Panel {
                title: load.label.clone(),
                x_label: "frequency [Hz]".into(),
                y_label: format!("|H| [({})/m]", out.unit.replace("s^2", "s²")),
                x_range: (study.band.lo_hz(), study.band.hi_hz()),
                y_range: None,
                y_floor: plot::AMPLITUDE_FLOOR,
                series,
                legend: Legend::LowerLeft,
            }
        })
        .collect();
    // One y range for every load (so they compare at a glance), from the data.
    let mut panels: Vec<Panel> = panels;
    plot::share_y_range(&mut panels);
    Figure {
        title: format!("{}: transfer from road elevation, wheelbase-filtered", out.name),
        panels,
        panel_width: 620,
        height: 560,
    }
}

fn comparison_figure(study: &Study, results: &StudyResults) -> Option<Figure> {
    let r = study.reference.as_ref()?;
    let mut series = Vec::new();
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for (i, mode) in std::iter::once(&results.iso)
        .chain(results.calibrated.as_ref())
        .enumerate()
    {
        let mut pts = Vec::new();
        for ri in 0..study.roads.len() {
            for li in 0..study.loads.len() {
                for si in 0..study.speeds_kmh.len() {
                    if let (Some(p), Some(m)) =
                        (r.values[ri][li][si], mode.reference_value(study, ri, li, si))
                    {
                        pts.push((p, m));
                        lo = lo.min(p).min(m);
                        hi = hi.max(p).max(m);
                    }
                }
            }
        }
        series.push(Series {
            label: format!("ridegen, {} mode", mode.name),
            points: pts,
            color: plot::PALETTE[i],
            stroke: Stroke::Points,
            width: 2,
        });
    }
    if !(lo.is_finite() && hi > 0.0) {
        return None;
    }
    // The data's own span with a margin (the ticks are placed inside any range).
    let (lo, hi) = (lo / 1.2, hi * 1.3);
    series.push(Series {
        label: "equal".into(),
        points: vec![(lo, lo), (hi, hi)],
        color: (0, 0, 0),
        stroke: Stroke::Dashed,
        width: 1,
    });
    let out = &study.outputs[r.output];
    Some(Figure {
        title: format!(
            "{}: ridegen against {} ({} cases)",
            out.name,
            r.source,
            series[0].points.len()
        ),
        panels: vec![Panel {
            title: format!("{} {} [m/s²]", out.name, r.quantity.name()),
            x_label: format!("{} [m/s²]", r.source),
            y_label: "ridegen [m/s²]".into(),
            x_range: (lo, hi),
            y_range: Some((lo, hi)),
            y_floor: plot::AMPLITUDE_FLOOR,
            series,
            legend: Legend::UpperLeft,
        }],
        panel_width: 720,
        height: 640,
    })
}

/// Writes the plots, `results.csv` and `report.md` into `dir` (created if needed), each file
/// atomically; the report last. Returns the files written.
pub fn write_all(study: &Study, results: &StudyResults, dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    std::fs::create_dir_all(dir).map_err(|e| ReportError(format!("cannot create {}: {e}", dir.display())))?;
    let mut figures: Vec<(String, Figure)> = spectra_figures(study, results);
    figures.push(("transfer".into(), transfer_figure(study, results)));
    if let Some(f) = comparison_figure(study, results) {
        figures.push(("paper_vs_ridegen".into(), f));
    }
    let mut written = Vec::new();
    for (name, fig) in &figures {
        let paths =
            plot::write_figure(fig, &dir.join(name)).map_err(|e| ReportError(format!("{name}: {e}")))?;
        written.extend(paths);
    }
    let csv = dir.join("results.csv");
    output::write_atomic_to(&csv, |w| write_results_csv(study, results, w))
        .map_err(|e| ReportError(format!("cannot write {}: {e}", csv.display())))?;
    written.push(csv);
    let names: Vec<String> = figures.iter().map(|(n, _)| n.clone()).collect();
    let md = dir.join("report.md");
    output::write_atomic(&md, report_markdown(study, results, &names).as_bytes())
        .map_err(|e| ReportError(format!("cannot write {}: {e}", md.display())))?;
    written.push(md);
    Ok(written)
}
