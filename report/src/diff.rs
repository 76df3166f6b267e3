//! `ridegen diff`: the comparison of two models as text, Markdown (a pull-request comment as
//! is) and JSON ([`json::Diff`]); the plot of the driver seat's weighted PSD old vs new is the CLI's.

use super::json::{self, named};
use super::study::sig;
use ridegen_analysis::diff::{Comparison, ParameterChangeKind, Violation};
use std::fmt::Write;

/// How the report is laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Aligned plain text for a terminal.
    Text,
    /// GitHub-flavoured Markdown: headings and tables.
    Markdown,
}

fn pct(r: f64) -> String {
    if r.is_nan() {
        "NaN".into()
    } else if r.is_infinite() {
        if r > 0.0 { "+∞".into() } else { "−∞".into() }
    } else {
        format!("{:+.3} %", 100.0 * r)
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(|| "—".to_string(), sig)
}

/// A parameter value in full (shortest round-trip digits).
fn full(v: Option<f64>) -> String {
    v.map_or_else(|| "—".to_string(), |x| format!("{x}"))
}

/// A table in either style: a header and rows of cells.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn new(header: &[&str]) -> Table {
        Table {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    fn push(&mut self, row: Vec<String>) {
        self.rows.push(row);
    }

    fn render(&self, style: Style, s: &mut String) {
        match style {
            Style::Markdown => {
                let esc = |c: &str| c.replace('|', "\\|");
                let _ = writeln!(
                    s,
                    "| {} |",
                    self.header.iter().map(|c| esc(c)).collect::<Vec<_>>().join(" | ")
                );
                let _ = writeln!(s, "|{}", "---|".repeat(self.header.len()));
                for r in &self.rows {
                    let _ = writeln!(
                        s,
                        "| {} |",
                        r.iter().map(|c| esc(c)).collect::<Vec<_>>().join(" | ")
                    );
                }
            }
            Style::Text => {
                let n = self.header.len();
                let mut w = vec![0usize; n];
                for r in std::iter::once(&self.header).chain(&self.rows) {
                    for (i, c) in r.iter().enumerate().take(n) {
                        w[i] = w[i].max(c.chars().count());
                    }
                }
                for r in std::iter::once(&self.header).chain(&self.rows) {
                    let mut line = String::from("  ");
                    for (i, c) in r.iter().enumerate().take(n) {
                        let pad = w[i] - c.chars().count();
                        line.push_str(c);
                        if i + 1 < n {
                            line.push_str(&" ".repeat(pad + 2));
                        }
                    }
                    let _ = writeln!(s, "{}", line.trim_end());
                }
            }
        }
    }
}

fn heading(style: Style, s: &mut String, level: usize, title: &str) {
    match style {
        Style::Markdown => {
            let _ = writeln!(s, "\n{} {title}\n", "#".repeat(level));
        }
        Style::Text => {
            if level == 1 {
                let _ = writeln!(s, "{title}");
            } else {
                let _ = writeln!(s, "\n{title}\n{}", "-".repeat(title.chars().count()));
            }
        }
    }
}

fn para(s: &mut String, text: &str) {
    let _ = writeln!(s, "{text}");
}

fn code(style: Style, t: &str) -> String {
    match style {
        Style::Markdown => format!("`{t}`"),
        Style::Text => t.to_string(),
    }
}

/// The report (text or Markdown).
pub fn render(old: &str, new: &str, c: &Comparison, violations: &[Violation], style: Style) -> String {
    let mut s = String::new();
    heading(
        style,
        &mut s,
        1,
        &format!("ridegen diff: {} → {}", code(style, old), code(style, new)),
    );
    if style == Style::Text {
        s.push('\n');
    }
    if c.changed() {
        para(
            &mut s,
            &format!(
                "{} parameter change(s), {} structural change(s), {} changed equation entr{}.",
                c.parameters.len(),
                c.structure
                    .groups()
                    .iter()
                    .map(|(_, g)| g.added.len() + g.removed.len())
                    .sum::<usize>()
                    + usize::from(c.structure.coordinates_reordered),
                c.equations.len(),
                if c.equations.len() == 1 { "y" } else { "ies" }
            ),
        );
    } else {
        para(
            &mut s,
            "No change in the model: the same parameters and values, structure and equations.",
        );
    }

    // 1. Parameters.
    heading(style, &mut s, 2, "Parameters");
    if c.parameters.is_empty() {
        para(&mut s, "No parameter changed.");
    } else {
        let mut t = Table::new(&[
            "parameter",
            "change",
            "old",
            "new",
            "unit",
            "relative",
            "source",
            "assumed",
        ]);
        for p in &c.parameters {
            let prov = |a: &Option<String>, b: &Option<String>| {
                if a == b {
                    a.clone().unwrap_or_default()
                } else {
                    format!(
                        "{} → {}",
                        a.as_deref().unwrap_or("—"),
                        b.as_deref().unwrap_or("—")
                    )
                }
            };
            let flag = |v: Option<bool>| v.map_or("—", |b| if b { "yes" } else { "no" });
            let assumed = if p.assumed.0 == p.assumed.1 {
                flag(p.assumed.0).to_string()
            } else {
                format!("{} → {}", flag(p.assumed.0), flag(p.assumed.1))
            };
            t.push(vec![
                code(style, &p.name),
                p.kind.name().to_string(),
                full(p.old),
                full(p.new),
                p.unit.clone(),
                match p.kind {
                    ParameterChangeKind::Value => p.relative_change.map_or_else(String::new, pct),
                    _ => String::new(),
                },
                prov(&p.source.0, &p.source.1),
                assumed,
            ]);
        }
        t.render(style, &mut s);
    }

    // 2. Structure.
    heading(style, &mut s, 2, "Structure");
    if c.structure.is_empty() {
        para(
            &mut s,
            "Same structure: coordinates, bodies, axles, elements, joints, points, inputs and outputs.",
        );
    } else {
        let mut t = Table::new(&["kind", "added", "removed"]);
        for (kind, g) in c.structure.groups() {
            if !g.is_empty() {
                let list = |v: &[String]| v.iter().map(|n| code(style, n)).collect::<Vec<_>>().join(", ");
                t.push(vec![kind.to_string(), list(&g.added), list(&g.removed)]);
            }
        }
        if c.structure.coordinates_reordered {
            t.push(vec!["coordinates".into(), "reordered".into(), String::new()]);
        }
        t.render(style, &mut s);
    }

    // 3. Equations.
    heading(style, &mut s, 2, "Equations");
    if c.equations.is_empty() {
        para(
            &mut s,
            "Equations unchanged: every symbolic entry of M, C, K, Kq, Cq and the output maps is the same (only numbers moved, if anything).",
        );
    } else {
        let side = |v: &Option<String>| {
            v.as_deref()
                .map_or_else(|| "(absent)".to_string(), |x| code(style, x))
        };
        match style {
            Style::Text => {
                for e in &c.equations {
                    let _ = writeln!(s, "  {}[{}, {}]", e.matrix, e.row, e.col);
                    let _ = writeln!(s, "    old: {}", side(&e.old));
                    let _ = writeln!(s, "    new: {}", side(&e.new));
                }
            }
            Style::Markdown => {
                // Long expressions fold away, so the comment stays readable.
                let _ = writeln!(
                    s,
                    "<details><summary>{} changed entr{}</summary>\n",
                    c.equations.len(),
                    if c.equations.len() == 1 { "y" } else { "ies" }
                );
                let mut t = Table::new(&["matrix", "row", "column", "old", "new"]);
                for e in &c.equations {
                    t.push(vec![
                        e.matrix.to_string(),
                        code(style, &e.row),
                        code(style, &e.col),
                        side(&e.old),
                        side(&e.new),
                    ]);
                }
                t.render(style, &mut s);
                let _ = writeln!(s, "\n</details>");
            }
        }
    }

    // 4. Modes.
    heading(style, &mut s, 2, "Modes");
    para(
        &mut s,
        "Matched by MAC on the common coordinates (greedy on the largest MAC, at least 0.5), not by index.",
    );
    s.push('\n');
    let mut t = Table::new(&[
        "old #", "new #", "old Hz", "new Hz", "Δf/f", "old ζ", "new ζ", "MAC",
    ]);
    for p in &c.modes {
        let idx = |m: Option<ridegen_analysis::diff::ModeSummary>| {
            m.map_or("—".into(), |m| (m.index + 1).to_string())
        };
        t.push(vec![
            idx(p.old),
            idx(p.new),
            opt(p.old.map(|m| m.undamped_hz)),
            opt(p.new.map(|m| m.undamped_hz)),
            p.relative_change().map_or_else(|| "unmatched".into(), pct),
            opt(p.old.map(|m| m.damping_ratio)),
            opt(p.new.map(|m| m.damping_ratio)),
            p.mac.map_or_else(|| "—".into(), |v| format!("{v:.3}")),
        ]);
    }
    t.render(style, &mut s);

    // 5. Statics.
    heading(style, &mut s, 2, "Statics");
    let mut t = Table::new(&["contact", "old N", "new N", "relative"]);
    for v in &c.contacts {
        t.push(vec![
            code(style, &v.name),
            opt(v.old),
            opt(v.new),
            v.relative_change().map_or_else(String::new, pct),
        ]);
    }
    t.render(style, &mut s);
    s.push('\n');
    let mut t = Table::new(&["deflection", "old", "new"]);
    for v in &c.deflections {
        t.push(vec![code(style, &v.name), opt(v.old), opt(v.new)]);
    }
    t.render(style, &mut s);

    // 6. Ride.
    heading(style, &mut s, 2, "Ride");
    para(
        &mut s,
        &format!(
            "Weighted r.m.s. a_w (and r.m.s.) of every output in {} case(s): {}; band {}–{} Hz, {} points. Worst change first.",
            c.cases.len(),
            c.cases
                .iter()
                .map(|k| k.label.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            c.grid.band().lo_hz(),
            c.grid.band().hi_hz(),
            c.grid.frequencies().len()
        ),
    );
    s.push('\n');
    let mut t = Table::new(&[
        "output", "case", "old a_w", "new a_w", "relative", "old rms", "new rms", "unit",
    ]);
    for o in &c.outputs {
        t.push(vec![
            code(style, &o.name),
            c.cases[o.case].label.clone(),
            sig(o.old),
            sig(o.new),
            pct(o.relative_change()),
            sig(o.old_rms),
            sig(o.new_rms),
            o.unit.to_string(),
        ]);
    }
    t.render(style, &mut s);
    for (what, names) in [
        ("old model only", &c.unpaired_outputs.removed),
        ("new model only", &c.unpaired_outputs.added),
    ] {
        if !names.is_empty() {
            let _ = writeln!(
                s,
                "\nOutputs of the {what} (not compared): {}",
                names
                    .iter()
                    .map(|n| code(style, n))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
    }

    if !violations.is_empty() {
        heading(style, &mut s, 2, "Failed rules");
        for v in violations {
            let _ = writeln!(s, "- {}: {} ({})", code(style, &v.rule), pct(v.worst), v.what);
        }
    }
    s
}

/// The JSON document.
pub fn to_json<'a>(
    old: &'a str,
    new: &'a str,
    c: &'a Comparison,
    violations: &'a [Violation],
) -> json::Diff<'a> {
    json::Diff {
        old,
        new,
        changed: c.changed(),
        parameters: c
            .parameters
            .iter()
            .map(|p| json::DiffParameter {
                name: &p.name,
                change: p.kind.name(),
                old: p.old,
                new: p.new,
                unit: &p.unit,
                relative_change: p.relative_change,
                old_source: p.source.0.as_deref(),
                new_source: p.source.1.as_deref(),
                old_assumed: p.assumed.0,
                new_assumed: p.assumed.1,
            })
            .collect(),
        structure: json::DiffStructure {
            coordinates_reordered: c.structure.coordinates_reordered,
            groups: named(c.structure.groups().into_iter().map(|(k, g)| {
                (
                    k,
                    json::DiffNames {
                        added: &g.added,
                        removed: &g.removed,
                    },
                )
            })),
        },
        equations: c
            .equations
            .iter()
            .map(|e| json::DiffEquation {
                matrix: e.matrix,
                row: &e.row,
                col: &e.col,
                old: e.old.as_deref(),
                new: e.new.as_deref(),
            })
            .collect(),
        modes: c
            .modes
            .iter()
            .map(|p| json::DiffMode {
                old_index: p.old.map(|m| m.index),
                new_index: p.new.map(|m| m.index),
                old_hz: p.old.map(|m| m.undamped_hz),
                new_hz: p.new.map(|m| m.undamped_hz),
                relative_change: p.relative_change(),
                old_damped_hz: p.old.map(|m| m.damped_hz),
                new_damped_hz: p.new.map(|m| m.damped_hz),
                old_damping_ratio: p.old.map(|m| m.damping_ratio),
                new_damping_ratio: p.new.map(|m| m.damping_ratio),
                mac: p.mac,
            })
            .collect(),
        statics: c
            .contacts
            .iter()
            .map(|v| json::DiffStatic {
                name: &v.name,
                old_n: v.old,
                new_n: v.new,
                relative_change: v.relative_change(),
            })
            .collect(),
        deflections: c
            .deflections
            .iter()
            .map(|v| json::DiffDeflection {
                name: &v.name,
                old: v.old,
                new: v.new,
            })
            .collect(),
        cases: c.cases.iter().map(|k| k.label.as_str()).collect(),
        outputs: c
            .outputs
            .iter()
            .map(|o| json::DiffOutput {
                name: &o.name,
                case: &c.cases[o.case].label,
                old: o.old,
                new: o.new,
                relative_change: o.relative_change(),
                old_rms: o.old_rms,
                new_rms: o.new_rms,
                unit: o.unit,
                weighting: o.weighting.1.map_or("none", |w| w.name()),
            })
            .collect(),
        unpaired_outputs: json::DiffNames {
            added: &c.unpaired_outputs.added,
            removed: &c.unpaired_outputs.removed,
        },
        failed_rules: violations
            .iter()
            .map(|v| json::DiffViolation {
                rule: &v.rule,
                worst: v.worst,
                what: &v.what,
            })
            .collect(),
    }
}
