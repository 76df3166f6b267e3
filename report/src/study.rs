//! A study's outputs: `report.md` and `results.csv` (the plots and the writer of the files are
//! the CLI's); the text table the CLI prints; the JSON summary.

use super::json::{self, named};
use ridegen_analysis::study::time_domain::TimeDomainResults;
use ridegen_runtime::metrics::comfort_reactions;
use ridegen_runtime::road::RoadClass;
use ridegen_runtime::weighting::Weighting;
use std::fmt::Write;
use std::path::{Path, PathBuf};

use super::boundary::{FDP_8H_VERTICAL, REDUCED_COMFORT_DIVISOR};
use ridegen_analysis::response::{TotalValue, vibration_totals};
use ridegen_analysis::study::run::{ModeResults, StudyResults};
use ridegen_analysis::study::{Quantity, Study};

/// A failure writing the outputs.
#[derive(Debug)]
pub struct ReportError(pub String);

impl std::fmt::Display for ReportError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ReportError {}

/// Significant digits of the values in tables, CSV and snapshots.
pub const DIGITS: usize = 4;

/// `v` to [`DIGITS`] significant digits.
pub fn sig(v: f64) -> String {
    sig_n(v, DIGITS)
}

/// `v` to `n` significant digits, dimensionless ([`ridegen_analysis::number::Eng`]).
pub fn sig_n(v: f64, n: usize) -> String {
    ridegen_analysis::number::Eng::new(v).digits(n).to_string()
}

fn weighting_name(w: Option<Weighting>) -> &'static str {
    w.map_or("none", Weighting::name)
}

fn class_of(gd: f64) -> String {
    RoadClass::classify(gd).map_or_else(|| "-".into(), |c| c.letter().to_string())
}

/// The trend checks: how many of the groups follow each trend, for the paper and both modes.
#[derive(Debug, Clone, PartialEq)]
pub struct Trend {
    /// What is checked.
    pub what: String,
    /// (holds, groups) for the reference values.
    pub paper: (usize, usize),
    /// (holds, groups) per mode, in the order [iso, calibrated].
    pub modes: Vec<(&'static str, usize, usize)>,
}

fn strictly(values: &[f64], increasing: bool) -> bool {
    values
        .windows(2)
        .all(|w| if increasing { w[1] > w[0] } else { w[1] < w[0] })
}

/// Speed, load and road trends of the reference output.
pub fn trends(study: &Study, results: &StudyResults) -> Vec<Trend> {
    let Some(reference) = &study.reference else {
        return Vec::new();
    };
    let (nr, nl, ns) = (study.roads.len(), study.loads.len(), study.speeds_kmh.len());
    let modes: Vec<&ModeResults> = std::iter::once(&results.iso)
        .chain(results.calibrated.as_ref())
        .collect();
    type Getter<'a> = Box<dyn Fn(usize, usize, usize) -> Option<f64> + 'a>;
    let mut sources: Vec<(&'static str, Getter)> =
        vec![("paper", Box::new(|r, l, s| reference.values[r][l][s]))];
    for m in &modes {
        let m: &ModeResults = m;
        sources.push((m.name, Box::new(move |r, l, s| m.reference_value(study, r, l, s))));
    }
    let count = |get: &Getter, groups: &[Vec<(usize, usize, usize)>], increasing: bool| {
        let mut holds = 0;
        let mut n = 0;
        for g in groups {
            let vals: Option<Vec<f64>> = g.iter().map(|&(r, l, s)| get(r, l, s)).collect();
            if let Some(vals) = vals {
                n += 1;
                holds += usize::from(strictly(&vals, increasing));
            }
        }
        (holds, n)
    };
    type Groups = Vec<Vec<(usize, usize, usize)>>;
    let speed_groups: Groups = (0..nr)
        .flat_map(|r| (0..nl).map(move |l| (0..ns).map(|s| (r, l, s)).collect()))
        .collect();
    let load_groups: Groups = (0..nr)
        .flat_map(|r| (0..ns).map(move |s| (0..nl).map(|l| (r, l, s)).collect()))
        .collect();
    let road_groups: Groups = (0..nl)
        .flat_map(|l| (0..ns).map(move |s| (0..nr).map(|r| (r, l, s)).collect()))
        .collect();
    let loads = study
        .loads
        .iter()
        .map(|l| l.name.as_str())
        .collect::<Vec<_>>()
        .join(" → ");
    let roads = study
        .roads
        .iter()
        .map(|r| r.name.as_str())
        .collect::<Vec<_>>()
        .join(" > ");
    let checks: [(String, Groups, bool); 3] = [
        (
            format!(
                "a_w rises with speed ({}; per road and load)",
                study
                    .speeds_kmh
                    .iter()
                    .map(|v| format!("{v}"))
                    .collect::<Vec<_>>()
                    .join(" → ")
            ),
            speed_groups,
            true,
        ),
        (
            format!("a_w falls with load ({loads}; per road and speed)"),
            load_groups,
            false,
        ),
        (
            format!("roads rank {roads} (per load and speed)"),
            road_groups,
            false,
        ),
    ];
    checks
        .into_iter()
        .map(|(what, groups, inc)| {
            let mut it = sources
                .iter()
                .map(|(name, get)| (*name, count(get, &groups, inc)));
            let paper = it.next().map_or((0, 0), |x| x.1);
            Trend {
                what,
                paper,
                modes: it.map(|(n, (h, g))| (n, h, g)).collect(),
            }
        })
        .collect()
}

/// The residual range of a mode, `(min, max)` of `value/paper − 1`.
pub fn residual_range(study: &Study, mode: &ModeResults) -> Option<(f64, f64)> {
    let r = study.reference.as_ref()?;
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for ri in 0..study.roads.len() {
        for li in 0..study.loads.len() {
            for si in 0..study.speeds_kmh.len() {
                if let (Some(p), Some(m)) = (r.values[ri][li][si], mode.reference_value(study, ri, li, si)) {
                    let e = m / p - 1.0;
                    lo = lo.min(e);
                    hi = hi.max(e);
                }
            }
        }
    }
    lo.is_finite().then_some((lo, hi))
}

/// The comparison table (text, for the terminal).
pub fn table_text(study: &Study, results: &StudyResults) -> String {
    let mut s = String::new();
    let title = study.title.as_deref().unwrap_or(&study.name);
    let _ = writeln!(s, "{title}");
    let out = study
        .reference
        .as_ref()
        .map_or(&study.outputs[0], |r| &study.outputs[r.output]);
    let q = study
        .reference
        .as_ref()
        .map_or(Quantity::WeightedRms, |r| r.quantity);
    let _ = writeln!(
        s,
        "{} {} ({}) [{}], band {}–{} Hz, {} points\n",
        out.name,
        q.name(),
        weighting_name(out.weighting),
        out.unit,
        study.band.lo_hz(),
        study.band.hi_hz(),
        study.points
    );
    let cal = results.calibrated.as_ref();
    // Only the columns the study has: the reference values and their ratios with a `reference:`,
    // the calibrated mode with a calibration; a study of the user's own has road, load, speed
    // and ridegen's value.
    let reference = study.reference.is_some();
    let mut header = vec![format!("{:<12} {:<8} {:>6}", "road", "load", "km/h")];
    if reference {
        header.push(format!("  {:>8}", "paper"));
    }
    header.push(format!(
        "  {:>9}",
        if reference || cal.is_some() {
            "ISO class"
        } else {
            "ridegen"
        }
    ));
    if reference {
        header.push(format!(" {:>7}", "ratio"));
    }
    if cal.is_some() {
        header.push(format!("  {:>10}", "calibrated"));
        if reference {
            header.push(format!(" {:>7}", "ratio"));
        }
    }
    let _ = writeln!(s, "{}", header.concat());
    for (ri, road) in study.roads.iter().enumerate() {
        for (li, load) in study.loads.iter().enumerate() {
            for (si, v) in study.speeds_kmh.iter().enumerate() {
                let paper = study.reference.as_ref().and_then(|r| r.values[ri][li][si]);
                let iso = results.iso.reference_value(study, ri, li, si).unwrap_or_else(|| {
                    let o = results.iso.values[ri][li][si][0];
                    o.weighted_rms
                });
                let c = cal.and_then(|m| m.reference_value(study, ri, li, si));
                let ratio = |m: Option<f64>| match (m, paper) {
                    (Some(m), Some(p)) => sig_n(m / p, 3),
                    _ => "-".into(),
                };
                let mut row = vec![format!("{:<12} {:<8} {:>6}", road.name, load.name, v)];
                if reference {
                    row.push(format!("  {:>8}", paper.map_or_else(|| "-".into(), sig)));
                }
                row.push(format!("  {:>9}", sig(iso)));
                if reference {
                    row.push(format!(" {:>7}", ratio(Some(iso))));
                }
                if cal.is_some() {
                    row.push(format!("  {:>10}", c.map_or_else(|| "-".into(), sig)));
                    if reference {
                        row.push(format!(" {:>7}", ratio(c)));
                    }
                }
                let _ = writeln!(s, "{}", row.concat());
            }
        }
    }
    if !results.calibration.is_empty() {
        let _ = writeln!(
            s,
            "\ncalibrated Gd(n0) per road (least squares on ln a_w, one scale per road):"
        );
        for (road, c) in study.roads.iter().zip(&results.calibration) {
            let _ = writeln!(
                s,
                "  {:<12} {} m³ (class {}; stated {} = {} m³, ×{})",
                road.name,
                sig_n(c.gd_n0, 3),
                class_of(c.gd_n0),
                road.spec,
                sig_n(c.stated_gd_n0, 3),
                sig_n(c.gd_n0 / c.stated_gd_n0, 3)
            );
        }
    }
    for mode in std::iter::once(&results.iso).chain(cal) {
        if let Some((lo, hi)) = residual_range(study, mode) {
            let _ = writeln!(
                s,
                "residuals ({}): {:+.1} % to {:+.1} %",
                mode.name,
                100.0 * lo,
                100.0 * hi
            );
        }
    }
    let tr = trends(study, results);
    if !tr.is_empty() {
        let _ = writeln!(
            s,
            "\ntrend checks (groups where the trend holds; predictions, not fits):"
        );
        for t in &tr {
            let modes: Vec<String> = t.modes.iter().map(|(n, h, g)| format!("{n} {h}/{g}")).collect();
            let _ = writeln!(
                s,
                "  {}: paper {}/{}, {}",
                t.what,
                t.paper.0,
                t.paper.1,
                modes.join(", ")
            );
        }
    }
    s
}

/// Writes `results.csv` to `out`: one row per mode, road, load, speed and output. Numbers as
/// before the `csv` crate wrote them: `gd_n0_m3`, `rms` and `weighted_rms` as `{:.6e}`, the
/// speed and reference as Rust prints them, the ratio with six decimals; text fields quoted
/// where RFC 4180 needs it.
pub fn write_results_csv<W: std::io::Write>(
    study: &Study,
    results: &StudyResults,
    out: W,
) -> std::io::Result<()> {
    let mut csv = csv::Writer::from_writer(out);
    csv.write_record([
        "mode",
        "road",
        "road_spec",
        "gd_n0_m3",
        "load",
        "speed_kmh",
        "output",
        "unit",
        "weighting",
        "rms",
        "weighted_rms",
        "reference",
        "reference_source",
        "ratio",
    ])?;
    for mode in std::iter::once(&results.iso).chain(results.calibrated.as_ref()) {
        for (ri, road) in study.roads.iter().enumerate() {
            for (li, load) in study.loads.iter().enumerate() {
                for (si, v) in study.speeds_kmh.iter().enumerate() {
                    for (oi, o) in study.outputs.iter().enumerate() {
                        let val = mode.values[ri][li][si][oi];
                        let (reference, source, ratio) = match &study.reference {
                            Some(r) if r.output == oi => match r.values[ri][li][si] {
                                Some(p) => {
                                    let m = match r.quantity {
                                        Quantity::WeightedRms => val.weighted_rms,
                                        Quantity::Rms => val.rms,
                                    };
                                    (format!("{p}"), r.source.as_str(), format!("{:.6}", m / p))
                                }
                                None => (String::new(), "", String::new()),
                            },
                            _ => (String::new(), "", String::new()),
                        };
                        let row: [&str; 14] = [
                            mode.name,
                            &road.name,
                            &road.spec,
                            &format!("{:.6e}", mode.roads[ri].gd_n0),
                            &load.name,
                            &v.to_string(),
                            &o.name,
                            o.unit,
                            weighting_name(o.weighting),
                            &format!("{:.6e}", val.rms),
                            &format!("{:.6e}", val.weighted_rms),
                            &reference,
                            source,
                            &ratio,
                        ];
                        csv.write_record(row)?;
                    }
                }
            }
        }
    }
    csv.flush()
}

/// The plots' output index: the reference output, else the first output.
pub fn plot_output(study: &Study) -> usize {
    study.reference.as_ref().map_or(0, |r| r.output)
}

/// What the road input is: one track for a pitch-plane model, else the two tracks' relation.
pub fn tracks_sentence(study: &Study) -> String {
    tracks_line(study)
}

/// The warnings a study's run prints and its report keeps: each output zero by structure under
/// the study's road input.
pub fn zero_by_structure_warnings(study: &Study, results: &StudyResults) -> Vec<String> {
    let input = study
        .tracks
        .as_ref()
        .map_or_else(|| "one road track".to_string(), |t| t.describe());
    results
        .zero_by_structure()
        .into_iter()
        .map(|o| {
            format!(
                "warning: output '{}' is zero by structure on {input}: the tracks' contributions cancel at every frequency, so its values are round-off, not a response (choose another coherence in `tracks:`, e.g. isotropic)",
                study.outputs[o].name
            )
        })
        .collect()
}

fn tracks_line(study: &Study) -> String {
    match &study.tracks {
        None => "Every contact is on the centre line: one road track (a pitch-plane model)".into(),
        Some(t) => {
            let mut s = t.describe();
            if let Some(c) = s.get_mut(0..1) {
                c.make_ascii_uppercase();
            }
            s.push_str(
                "; the output PSD is the full cross-spectral sum over the lines the wheels run on, `G Σ_pq Γ_pq Re(T_p T_q*)` (`tracks:` in the study file)",
            );
            s
        }
    }
}

/// `a/b/../c` → `a/c` (lexically, for display only).
fn tidy_path(p: &Path) -> PathBuf {
    use std::path::Component;
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::ParentDir if matches!(out.components().next_back(), Some(Component::Normal(_))) => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other.as_os_str()),
        }
    }
    out
}

fn md_escape(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// `report.md`.
pub fn report_markdown(study: &Study, results: &StudyResults, figures: &[String]) -> String {
    let mut s = String::new();
    let title = study.title.as_deref().unwrap_or(&study.name);
    let _ = writeln!(s, "# {title}\n");
    let _ = writeln!(
        s,
        "Generated by `ridegen study {}` from the model `{}` ({} coordinates, {} road contacts). \
         Every number below is computed from the model file and the study file; {}\n",
        study.file.display(),
        tidy_path(&study.model_path).display(),
        study.derivation.coordinates.len(),
        study.derivation.inputs.len(),
        if results.calibrated.is_some() {
            "nothing is fitted except the one Gd(n0) per road type of the calibrated mode."
        } else {
            "nothing is fitted."
        }
    );
    if let Some(d) = &study.description {
        let _ = writeln!(s, "{d}\n");
    }
    let cal = results.calibrated.as_ref();
    // Headline.
    if let Some(r) = &study.reference {
        let out = &study.outputs[r.output];
        let _ = writeln!(s, "## Headline\n");
        let _ = writeln!(
            s,
            "Compared quantity: `{}` {} ({} weighting), against {}.\n",
            out.name,
            r.quantity.name(),
            weighting_name(out.weighting),
            r.source
        );
        for mode in std::iter::once(&results.iso).chain(cal) {
            if let Some((lo, hi)) = residual_range(study, mode) {
                let _ = writeln!(
                    s,
                    "- **{} mode**: ridegen/paper − 1 from {:+.1} % to {:+.1} % over all cases.",
                    mode.name,
                    100.0 * lo,
                    100.0 * hi
                );
            }
        }
        if cal.is_some() {
            let values = r
                .values
                .iter()
                .flatten()
                .flatten()
                .filter(|v| v.is_some())
                .count();
            let _ = writeln!(
                s,
                "- The calibrated mode fits **one Gd(n0) per road type** ({} numbers for {values} \
                 values); the speed and load trends inside each road are **predictions, not fits**.",
                study.roads.len()
            );
        }
        s.push('\n');
    }
    // Method.
    let _ = writeln!(s, "## Method and settings\n");
    let _ = writeln!(
        s,
        "- Frequency-domain response: per-contact transfer functions from `K − ω²M + iωC`, wheelbase \
         filtering `H = Σ_j H_j e^(−iω d_j/V)` with each contact `d_j` behind the front one (from the \
         model's axle stations), output PSD `|H|² G_r(f)`, `G_r(f) = Gd(f/V)/V` (one-sided).\n\
         - {}.{}\n\
         - Integration band {}–{} Hz, {} logarithmically spaced points, trapezoidal rule in ln f.\n\
         - Outputs: {}.\n\
         - Speeds: {} km/h.\n",
        tracks_sentence(study),
        zero_by_structure_warnings(study, results)
            .iter()
            .map(|w| format!("\n- **{}**", w.trim_start_matches("warning: ")))
            .collect::<String>(),
        study.band.lo_hz(),
        study.band.hi_hz(),
        study.points,
        study
            .outputs
            .iter()
            .map(|o| format!("`{}` ({})", o.name, weighting_name(o.weighting)))
            .collect::<Vec<_>>()
            .join(", "),
        study
            .speeds_kmh
            .iter()
            .map(|v| format!("{v}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    // Roads.
    let _ = writeln!(s, "## Roads\n");
    let calibrated = !results.calibration.is_empty();
    if calibrated {
        let _ = writeln!(
            s,
            "| road | stated spectrum | stated Gd(n0) [m³] | calibrated Gd(n0) [m³] | calibrated class | calibrated / stated | why the stated class |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    } else {
        let _ = writeln!(s, "| road | spectrum | Gd(n0) [m³] | note |");
        let _ = writeln!(s, "|---|---|---|---|");
    }
    for (ri, road) in study.roads.iter().enumerate() {
        let spectrum = format!(
            "`{}` (w = {}, n = {}–{} cycle/m)",
            road.spec, road.profile.waviness, road.profile.n_min, road.profile.n_max
        );
        let note = road.note.as_deref().map_or_else(String::new, md_escape);
        let stated = sig_n(road.profile.gd_n0, 3);
        match results.calibration.get(ri) {
            Some(c) if calibrated => {
                let _ = writeln!(
                    s,
                    "| {} | {spectrum} | {stated} | {} | {} | {} | {note} |",
                    md_escape(&road.label),
                    sig_n(c.gd_n0, 3),
                    class_of(c.gd_n0),
                    sig_n(c.gd_n0 / c.stated_gd_n0, 3),
                );
            }
            _ if calibrated => {
                let _ = writeln!(
                    s,
                    "| {} | {spectrum} | {stated} | - | - | - | {note} |",
                    md_escape(&road.label)
                );
            }
            _ => {
                let _ = writeln!(
                    s,
                    "| {} | {spectrum} | {stated} | {note} |",
                    md_escape(&road.label)
                );
            }
        }
    }
    s.push('\n');
    // Loads.
    let _ = writeln!(s, "## Loads\n");
    let _ = writeln!(s, "| load | overrides | note |");
    let _ = writeln!(s, "|---|---|---|");
    for load in &study.loads {
        let o: Vec<String> = load
            .overrides
            .iter()
            .map(|(n, v)| format!("`{n}` = {v}"))
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} |",
            md_escape(&load.label),
            if o.is_empty() {
                "(model defaults)".into()
            } else {
                o.join(", ")
            },
            load.note.as_deref().map_or_else(String::new, md_escape)
        );
    }
    s.push('\n');
    // Comparison table.
    if let Some(r) = &study.reference {
        let out = &study.outputs[r.output];
        let _ = writeln!(s, "## {} against ridegen\n", r.source);
        let _ = writeln!(
            s,
            "`{}` {} [{}], {} significant digits. Ratio = ridegen / paper.\n",
            out.name,
            r.quantity.name(),
            out.unit,
            DIGITS
        );
        if cal.is_some() {
            let _ = writeln!(
                s,
                "| road | load | speed [km/h] | paper | ISO-class mode | ratio | calibrated mode | ratio | ISO 2631-1 Annex C (paper; calibrated) |"
            );
            let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
        } else {
            let _ = writeln!(
                s,
                "| road | load | speed [km/h] | paper | ridegen | ratio | ISO 2631-1 Annex C (paper; ridegen) |"
            );
            let _ = writeln!(s, "|---|---|---|---|---|---|---|");
        }
        for (ri, road) in study.roads.iter().enumerate() {
            for (li, load) in study.loads.iter().enumerate() {
                for (si, v) in study.speeds_kmh.iter().enumerate() {
                    let p = r.values[ri][li][si];
                    let iso = results.iso.reference_value(study, ri, li, si);
                    let c = cal.and_then(|m| m.reference_value(study, ri, li, si));
                    let ratio = |m: Option<f64>| match (m, p) {
                        (Some(m), Some(p)) => sig_n(m / p, 3),
                        _ => "-".into(),
                    };
                    let label =
                        |a: Option<f64>| a.map_or_else(|| "-".into(), |a| comfort_reactions(a).to_string());
                    let dash = || "-".to_string();
                    let mut cells = vec![
                        road.name.clone(),
                        load.name.clone(),
                        v.to_string(),
                        p.map_or_else(dash, sig),
                        iso.map_or_else(dash, sig),
                        ratio(iso),
                    ];
                    // The Annex C label of the mode the table ends with.
                    let last = if cal.is_some() {
                        cells.extend([c.map_or_else(dash, sig), ratio(c)]);
                        c
                    } else {
                        iso
                    };
                    cells.push(format!("{}; {}", label(p), label(last)));
                    let _ = writeln!(s, "| {} |", cells.join(" | "));
                }
            }
        }
        s.push('\n');
    }
    // Trends.
    let tr = trends(study, results);
    if !tr.is_empty() {
        let _ = writeln!(s, "## Trend checks\n");
        let _ = writeln!(
            s,
            "Counts of groups in which the trend holds strictly. The ridegen trends are predictions of \
             the model: the calibration scales each road as a whole and cannot create or remove a speed or \
             load trend.\n"
        );
        let _ = write!(s, "| trend | paper");
        for (n, _, _) in &tr[0].modes {
            let _ = write!(s, " | ridegen ({n})");
        }
        let _ = writeln!(s, " |");
        let _ = writeln!(s, "|---|---{}|", "|---".repeat(tr[0].modes.len()));
        for t in &tr {
            let _ = write!(s, "| {} | {}/{}", md_escape(&t.what), t.paper.0, t.paper.1);
            for (_, h, g) in &t.modes {
                let _ = write!(s, " | {h}/{g}");
            }
            let _ = writeln!(s, " |");
        }
        s.push('\n');
    }
    // Observations computed from the results.
    if let Some(r) = &study.reference {
        let _ = writeln!(s, "## Observations\n");
        let (nr, nl, ns) = (study.roads.len(), study.loads.len(), study.speeds_kmh.len());
        if ns >= 2 {
            let (v0, v1) = (study.speeds_kmh[0], study.speeds_kmh[ns - 1]);
            let mean_ratio = |get: &dyn Fn(usize, usize, usize) -> Option<f64>| {
                let mut logs = Vec::new();
                for ri in 0..nr {
                    for li in 0..nl {
                        if let (Some(a), Some(b)) = (get(ri, li, 0), get(ri, li, ns - 1)) {
                            logs.push((b / a).ln());
                        }
                    }
                }
                (!logs.is_empty()).then(|| (logs.iter().sum::<f64>() / logs.len() as f64).exp())
            };
            let paper = mean_ratio(&|ri, li, si| r.values[ri][li][si]);
            let model = mean_ratio(&|ri, li, si| results.iso.reference_value(study, ri, li, si));
            let _ = writeln!(
                s,
                "- **Speed.** From {v0} to {v1} km/h the compared value grows by a factor {} in the paper and {} \
                 in ridegen (geometric means over roads and loads). For a road of waviness 2 the road velocity is \
                 white with a PSD proportional to V, so a response insensitive to the wheelbase delays would grow \
                 as √(V1/V0) = {}; the wheelbase filter moves its notches with speed and makes the growth uneven.",
                paper.map_or_else(|| "-".into(), |v| sig_n(v, 3)),
                model.map_or_else(|| "-".into(), |v| sig_n(v, 3)),
                sig_n((v1 / v0).sqrt(), 3)
            );
        }
        if nl >= 2
            && let (Some(first), Some(last)) = (results.loads.first(), results.loads.last())
        {
            let f1 = |la: &ridegen_analysis::study::run::LoadAnalysis| {
                la.modes.first().map_or(f64::NAN, |m| m.undamped_hz)
            };
            let z1 = |la: &ridegen_analysis::study::run::LoadAnalysis| {
                la.modes.first().map_or(f64::NAN, |m| m.damping_ratio)
            };
            let _ = writeln!(
                s,
                "- **Load.** With the suspension and tire parameters unchanged, the loads move the first mode \
                 from {:.2} Hz ({:.1} % damping, {}) to {:.2} Hz ({:.1} %, {}): heavier is softer and less damped \
                 relative to its mass. Whether the compared value falls with load is a prediction of the model \
                 (see the trend table), not something the calibration can produce.",
                f1(first),
                100.0 * z1(first),
                study.loads[0].name,
                f1(last),
                100.0 * z1(last),
                study.loads[nl - 1].name
            );
        }
        let bands: Vec<String> = study
            .roads
            .first()
            .map(|road| {
                study
                    .speeds_kmh
                    .iter()
                    .map(|v| format!("{:.0} Hz at {v} km/h", v / 3.6 * road.profile.n_max))
                    .collect()
            })
            .unwrap_or_default();
        if !bands.is_empty() {
            let _ = writeln!(
                s,
                "- **Road band.** The road spectra end at n_max, i.e. at V·n_max in time ({}): the spectra stop \
                 there, and the integrals have no content above.\n",
                bands.join(", ")
            );
        }
    }
    // All outputs.
    let _ = writeln!(s, "## All outputs ({} mode)\n", cal.map_or("iso8608", |m| m.name));
    let mode = cal.unwrap_or(&results.iso);
    let total_names: Vec<String> = case_totals(study, mode, 0, 0, 0)
        .into_iter()
        .map(|t| t.name)
        .collect();
    let _ = write!(s, "| road | load | speed [km/h]");
    for o in &study.outputs {
        let _ = write!(
            s,
            " | `{}` rms | `{}` a_w ({})",
            o.name,
            o.name,
            weighting_name(o.weighting)
        );
    }
    for t in &total_names {
        let _ = write!(s, " | `{t}` a_v");
    }
    let _ = writeln!(s, " |");
    let _ = writeln!(
        s,
        "|---|---|---{}{}|",
        "|---|---".repeat(study.outputs.len()),
        "|---".repeat(total_names.len())
    );
    for (ri, road) in study.roads.iter().enumerate() {
        for (li, load) in study.loads.iter().enumerate() {
            for (si, v) in study.speeds_kmh.iter().enumerate() {
                let _ = write!(s, "| {} | {} | {v}", road.name, load.name);
                for val in &mode.values[ri][li][si] {
                    let _ = write!(s, " | {} | {}", sig(val.rms), sig(val.weighted_rms));
                }
                for t in case_totals(study, mode, ri, li, si) {
                    let _ = write!(s, " | {}", sig(t.a_v));
                }
                let _ = writeln!(s, " |");
            }
        }
    }
    let _ = writeln!(
        s,
        "\nUnits: {}.\n",
        study
            .outputs
            .iter()
            .map(|o| format!("`{}` {}", o.name, o.unit))
            .collect::<Vec<_>>()
            .join(", ")
    );
    // Modes.
    if let Some(td) = &results.time_domain {
        time_domain_markdown(&mut s, study, td);
    }
    let _ = writeln!(s, "## Modes\n");
    let coords: Vec<&str> = study
        .derivation
        .coordinates
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    for (load, la) in study.loads.iter().zip(&results.loads) {
        let _ = writeln!(s, "**{}**\n", md_escape(&load.label));
        let _ = writeln!(
            s,
            "| # | undamped [Hz] | damped [Hz] | damping ratio | dominant coordinates |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|");
        for (i, m) in la.modes.iter().enumerate() {
            let dom = crate::model::dominant_motion(m.shape.as_slice(), &coords);
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                i + 1,
                sig(m.undamped_hz),
                sig(m.damped_hz),
                if m.rigid_body {
                    "rigid".into()
                } else {
                    format!("{:.1} %", 100.0 * m.damping_ratio)
                },
                dom
            );
        }
        s.push('\n');
    }
    // Assumptions.
    let _ = writeln!(s, "## Assumptions\n");
    for a in &study.assumptions {
        let _ = writeln!(s, "- {}", a.replace('\n', " "));
    }
    let assumed: Vec<_> = study.model.parameters.iter().filter(|p| p.assumed).collect();
    if !assumed.is_empty() {
        let _ = writeln!(s, "\nParameters of the model marked `assumed: true`:\n");
        let _ = writeln!(s, "| parameter | value (SI) | unit as written | note |");
        let _ = writeln!(s, "|---|---|---|---|");
        for p in assumed {
            let _ = writeln!(
                s,
                "| `{}` | {} | {} | {} |",
                p.name,
                sig_n(p.value, 6),
                p.unit,
                p.note.as_deref().map_or_else(String::new, md_escape)
            );
        }
    }
    s.push('\n');
    // Figures.
    let _ = writeln!(s, "## Figures\n");
    let _ = writeln!(
        s,
        "Spectra are of `{}` in the {} mode; every figure is written as SVG and PNG.\n",
        study.outputs[plot_output(study)].name,
        cal.map_or("iso8608", |m| m.name)
    );
    for f in figures {
        let _ = writeln!(s, "![{f}]({f}.png)\n");
    }
    // Boundary.
    let _ = writeln!(s, "## The ISO 2631:1978 eight-hour reduced-comfort boundary\n");
    let _ = writeln!(
        s,
        "Drawn on the one-third-octave plots (and, divided by each band's width, on the PSD plots). \
         Reduced comfort = fatigue-decreased proficiency (FDP) boundary / {REDUCED_COMFORT_DIVISOR}. \
         Values from ISO 2631:1978 as printed in secondary sources; **not checked against the standard \
         itself** — the 0.315 m/s² plateau at 4–8 Hz (8 h, vertical) and the 1–80 Hz axis were checked \
         against the FDP figure reproduced by INSHT (\"Vibraciones (II)\", public copy at studylib.es, \
         document 3937372), and every value follows the boundary's law (∝ f^−½ below 4 Hz, flat 4–8 Hz, \
         ∝ f above 8 Hz) within the R10 rounding (tested).\n"
    );
    let _ = writeln!(
        s,
        "| band [Hz] | FDP 8 h [m/s² r.m.s.] | reduced comfort 8 h [m/s² r.m.s.] |"
    );
    let _ = writeln!(s, "|---|---|---|");
    for (f, a) in FDP_8H_VERTICAL {
        let _ = writeln!(s, "| {f} | {a} | {} |", sig_n(a / REDUCED_COMFORT_DIVISOR, 3));
    }
    s
}

/// The study's JSON summary.
/// The model's vibration totals (ISO 2631-1 a_v) of one case, over the study's outputs of
/// those names (with the study's weightings); a total with an axis the study does not report is
/// left out.
fn case_totals(study: &Study, mode: &ModeResults, road: usize, load: usize, speed: usize) -> Vec<TotalValue> {
    let values = &mode.values[road][load][speed];
    let a_w = |name: &str| {
        study
            .outputs
            .iter()
            .position(|o| o.name == name)
            .map(|i| values[i].weighted_rms)
    };
    let mut totals = vibration_totals(&study.derivation, &a_w);
    totals.extend(ridegen_analysis::response::totals_of(
        &study.derivation,
        &study.vibration_totals,
        &a_w,
    ));
    totals
}

pub fn results_json<'a>(study: &'a Study, results: &'a StudyResults, written: &[PathBuf]) -> json::Study<'a> {
    let mode_json = |m: &'a ModeResults| {
        let mut cases = Vec::new();
        for (ri, road) in study.roads.iter().enumerate() {
            for (li, load) in study.loads.iter().enumerate() {
                for (si, &speed_kmh) in study.speeds_kmh.iter().enumerate() {
                    let outputs = named(study.outputs.iter().enumerate().map(|(oi, o)| {
                        let val = m.values[ri][li][si][oi];
                        let rms = json::OutputRms {
                            rms: val.rms,
                            weighted_rms: val.weighted_rms,
                            weighting: weighting_name(o.weighting),
                            zero_by_structure: results.loads[li].zero_by_structure[oi],
                        };
                        (o.name.as_str(), rms)
                    }));
                    let totals = case_totals(study, m, ri, li, si);
                    cases.push(json::StudyCase {
                        road: &road.name,
                        load: &load.name,
                        speed_kmh,
                        reference: study.reference.as_ref().and_then(|r| r.values[ri][li][si]),
                        outputs,
                        vibration_totals: named(totals.into_iter().map(|t| (t.name, t.a_v))),
                    });
                }
            }
        }
        json::StudyMode {
            roads: m
                .roads
                .iter()
                .zip(&study.roads)
                .map(|(p, r)| json::StudyRoad {
                    road: &r.name,
                    gd_n0_m3: p.gd_n0,
                })
                .collect(),
            cases,
        }
    };
    json::Study {
        study: &study.name,
        modes: named(
            std::iter::once(&results.iso)
                .chain(results.calibrated.as_ref())
                .map(|m| (m.name, mode_json(m))),
        ),
        files: written.iter().map(|p| p.display().to_string()).collect(),
        time_domain: results.time_domain.as_ref().map(|td| time_domain_json(study, td)),
    }
}

fn time_domain_json<'a>(study: &'a Study, td: &'a TimeDomainResults) -> json::StudyTimeDomain<'a> {
    let mut cases = Vec::new();
    for (ri, road) in study.roads.iter().enumerate() {
        for (li, load) in study.loads.iter().enumerate() {
            for (si, &speed_kmh) in study.speeds_kmh.iter().enumerate() {
                let c = td.case(ri, li, si);
                let values =
                    |v: &'a [f64]| named(study.outputs.iter().zip(v).map(|(o, &x)| (o.name.as_str(), x)));
                cases.push(json::StudyTimeDomainCase {
                    road: &road.name,
                    load: &load.name,
                    speed_kmh,
                    linear: values(&c.linear),
                    nonlinear: values(&c.nonlinear),
                    elements: c
                        .elements
                        .iter()
                        .map(|e| json::NonlinearElement {
                            element: &e.element,
                            state: e.state,
                            fraction: e.fraction,
                        })
                        .collect(),
                });
            }
        }
    }
    json::StudyTimeDomain {
        duration_s: td.duration_s,
        rate_hz: td.rate_hz,
        seed: td.seed,
        lift_off: td.lift_off.name(),
        roads: td.roads,
        cases,
    }
}

/// The time-domain comparison as a Markdown section: per case the compared output's value
/// linear and nonlinear, and each element's fraction of time in its nonlinear state.
fn time_domain_markdown(s: &mut String, study: &Study, td: &TimeDomainResults) {
    let oi = study.reference.as_ref().map_or(0, |r| r.output);
    let out = &study.outputs[oi];
    let quantity = if out.weighting.is_some() { "a_w" } else { "r.m.s." };
    let _ = writeln!(
        s,
        "## Time domain: linear against nonlinear
"
    );
    let lifting = match td.lift_off {
        ridegen_analysis::study::time_domain::LiftOff::All => {
            "every tire allowed to leave the road (`lift_off: all`)"
        }
        ridegen_analysis::study::time_domain::LiftOff::Model => "the model's nonlinear elements as declared",
    };
    let _ = writeln!(
        s,
        "Every case simulated twice on the same seeded realisation of its road ({} spectra; {} s at \
         {} Hz, seed {}): with the linear model, and with {lifting}. `{}` {quantity} in {}; the \
         fraction of the record each element spent in its nonlinear state.\n",
        td.roads, td.duration_s, td.rate_hz, td.seed, out.name, out.unit
    );
    let first = td.case(0, 0, 0);
    let mut header = "| road | load | km/h | linear | nonlinear | change |".to_string();
    let mut rule = "|---|---|---:|---:|---:|---:|".to_string();
    for e in &first.elements {
        let _ = write!(header, " {} {} |", e.element, e.state);
        rule.push_str("---:|");
    }
    let _ = writeln!(s, "{header}\n{rule}");
    for (ri, road) in study.roads.iter().enumerate() {
        for (li, load) in study.loads.iter().enumerate() {
            for (si, &speed) in study.speeds_kmh.iter().enumerate() {
                let c = td.case(ri, li, si);
                let (a, b) = (c.linear[oi], c.nonlinear[oi]);
                // No relative change of a zero linear response: a dash, not `NaN %`.
                let change = if a != 0.0 && a.is_finite() && b.is_finite() {
                    format!("{:+.2} %", 100.0 * (b / a - 1.0))
                } else {
                    "—".to_string()
                };
                let _ = write!(
                    s,
                    "| {} | {} | {} | {} | {} | {change} |",
                    road.name,
                    load.name,
                    speed,
                    sig(a),
                    sig(b),
                );
                for e in &c.elements {
                    let _ = write!(s, " {:.1} % |", 100.0 * e.fraction);
                }
                s.push('\n');
            }
        }
    }
    s.push('\n');
}
