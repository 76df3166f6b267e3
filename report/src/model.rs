//! A model's documents — `check`, `matrices` (numeric and `--symbolic`), `modes`, `static` —
//! and the error documents of `--format json`: each built as its [`json`] type from the
//! analysis results, and rendered as JSON text, plain text or LaTeX. JSON field names are a
//! contract (see the README).

use crate::json::{self, named, pretty};
use nalgebra::DMatrix;
use ridegen_analysis::interpreted::{InterpretedModel, StaticEquilibrium};
use ridegen_model_spec::derive::{Derivation, SymMatrix};
use ridegen_model_spec::diagnostics::{Diagnostics, Severity};
use ridegen_model_spec::spec::Model;
use ridegen_model_spec::symbolic::latex_name;
use ridegen_runtime::modes::Mode;
use std::fmt::Write;

/// The failure document of located diagnostics.
pub fn diagnostics(d: &Diagnostics) -> json::Failure<'_> {
    json::Failure {
        ok: false,
        diagnostics: d
            .items
            .iter()
            .map(|x| json::Diagnostic {
                severity: if x.severity == Severity::Error {
                    "error"
                } else {
                    "warning"
                },
                file: &x.file,
                line: x.pos.line,
                column: x.pos.column,
                path: &x.path,
                message: &x.message,
                hint: x.hint.as_deref(),
                notes: x
                    .notes
                    .iter()
                    .map(|n| json::Note {
                        line: n.pos.line,
                        column: n.pos.column,
                        message: &n.message,
                    })
                    .collect(),
            })
            .collect(),
    }
}

/// [`diagnostics`] as JSON text.
pub fn diagnostics_json(d: &Diagnostics) -> String {
    pretty(&diagnostics(d))
}

/// The error object for an error without a location in a file: `line`, `column`, `path` and
/// `hint` are null, `file` the command's input.
pub fn error<'a>(file: Option<&'a str>, message: &'a str) -> json::UnlocatedFailure<'a> {
    json::UnlocatedFailure {
        ok: false,
        diagnostics: [json::Unlocated {
            severity: "error",
            file,
            line: None,
            column: None,
            path: None,
            message,
            hint: None,
        }],
    }
}

/// [`error`] as JSON text.
pub fn error_json(file: Option<&str>, message: &str) -> String {
    pretty(&error(file, message))
}

fn names(d: &Derivation) -> (Vec<&str>, Vec<&str>) {
    (
        d.coordinates.iter().map(|c| c.name.as_str()).collect(),
        d.inputs.iter().map(|c| c.name.as_str()).collect(),
    )
}

pub fn check_text(model: &Model, d: &Derivation) -> String {
    // The file's parameters; one the loader adds (standard gravity `g`, when the file does not
    // declare it) has no position and is named apart.
    let declared: Vec<_> = model.parameters.iter().filter(|p| p.pos.is_some()).collect();
    let assumed = declared.iter().filter(|p| p.assumed).count();
    let implicit: Vec<&str> = model
        .parameters
        .iter()
        .filter(|p| p.pos.is_none())
        .map(|p| p.name.as_str())
        .collect();
    let mut s = format!(
        "ok: {} — {} coordinates, {} road inputs, {} outputs, {} parameters ({} assumed){}\n",
        model.name,
        d.coordinates.len(),
        d.inputs.len(),
        d.outputs.len(),
        declared.len(),
        assumed,
        if implicit.is_empty() {
            String::new()
        } else {
            format!(", and standard gravity {}", implicit.join(", "))
        }
    );
    let _ = writeln!(s, "coordinates: {}", names(d).0.join(", "));
    if !d.eliminated.is_empty() {
        let _ = writeln!(
            s,
            "eliminated:  {}",
            d.eliminated
                .iter()
                .map(|e| e.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let _ = writeln!(s, "road inputs: {}", names(d).1.join(", "));
    let _ = writeln!(
        s,
        "outputs:     {}",
        d.outputs
            .iter()
            .map(|o| o.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
    s
}

/// `ridegen check --format json`.
pub fn check<'a>(model: &'a Model, d: &'a Derivation) -> json::Check<'a> {
    let (coordinates, inputs) = names(d);
    json::Check {
        ok: true,
        model: &model.name,
        coordinates,
        eliminated: d.eliminated.iter().map(|e| e.name.as_str()).collect(),
        inputs,
        outputs: d.outputs.iter().map(|o| o.name.as_str()).collect(),
        parameters: model
            .parameters
            .iter()
            .map(|p| json::Parameter {
                name: &p.name,
                value: p.value,
                unit_si: p.dimension.si_unit(),
                unit: &p.unit,
                source: p.source.as_deref(),
                assumed: p.assumed,
                note: p.note.as_deref(),
            })
            .collect(),
        warnings: model.warnings.iter().map(|w| w.to_string()).collect(),
    }
}

/// [`check`] as JSON text.
pub fn check_json(model: &Model, d: &Derivation) -> String {
    pretty(&check(model, d))
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// `ridegen matrices --format json`.
pub fn matrices<'a>(
    m: &'a InterpretedModel,
    params: &ridegen_model_spec::spec::ParameterSet,
) -> json::Matrices<'a> {
    let (coordinates, inputs) = names(m.derivation);
    let offsets = ridegen_analysis::response::contact_offsets(&m.derivation.model, params)
        .ok()
        .map(|c| c.into_iter().map(|(_, d)| d).collect());
    json::Matrices {
        coordinates,
        inputs,
        m: rows(&m.mass),
        c: rows(&m.damping),
        k: rows(&m.stiffness),
        kq: rows(&m.input_stiffness),
        cq: rows(&m.input_damping),
        input_offsets_m: offsets,
        outputs: m
            .derivation
            .outputs
            .iter()
            .zip(&m.numeric.outputs)
            .map(|(map, o)| json::OutputMap {
                name: &map.name,
                unit: map.unit,
                displacement: &o.displacement,
                velocity: &o.velocity,
                acceleration: &o.acceleration,
                road: &o.road,
                road_rate: &o.road_rate,
            })
            .collect(),
    }
}

/// [`matrices`] as JSON text.
pub fn matrices_json(m: &InterpretedModel, params: &ridegen_model_spec::spec::ParameterSet) -> String {
    pretty(&matrices(m, params))
}

/// A matrix entry: 6 significant digits without trailing zeros
/// ([`ridegen_analysis::number::Eng`]).
fn num(v: f64) -> String {
    ridegen_analysis::number::Eng::new(v)
        .digits(6)
        .trimmed()
        .to_string()
}

fn table(title: &str, unit: &str, m: &DMatrix<f64>, rows_names: &[&str], col_names: &[&str]) -> String {
    let mut s = format!("{title} [{unit}]\n");
    let cells: Vec<Vec<String>> = (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| num(m[(i, j)])).collect())
        .collect();
    let first = rows_names.iter().map(|n| n.len()).max().unwrap_or(0);
    let widths: Vec<usize> = (0..m.ncols())
        .map(|j| {
            cells
                .iter()
                .map(|r| r[j].len())
                .max()
                .unwrap_or(0)
                .max(col_names[j].len())
        })
        .collect();
    let _ = write!(s, "{:first$}", "");
    for (j, n) in col_names.iter().enumerate() {
        let _ = write!(s, "  {:>w$}", n, w = widths[j]);
    }
    s.push('\n');
    for (i, r) in cells.iter().enumerate() {
        let _ = write!(s, "{:first$}", rows_names[i]);
        for (j, c) in r.iter().enumerate() {
            let _ = write!(s, "  {:>w$}", c, w = widths[j]);
        }
        s.push('\n');
    }
    s
}

pub fn matrices_text(m: &InterpretedModel) -> String {
    let (q, r) = names(m.derivation);
    let mut s = format!(
        "model: {}   (M q'' + C q' + K q = Kq r + Cq r'; SI units, rows and columns in coordinate order)\n\n",
        m.derivation.model.name
    );
    s += &table("M: mass", "kg, kg*m, kg*m^2", &m.mass, &q, &q);
    s.push('\n');
    s += &table("C: damping", "N*s/m, N*s, N*m*s", &m.damping, &q, &q);
    s.push('\n');
    s += &table("K: stiffness", "N/m, N, N*m", &m.stiffness, &q, &q);
    s.push('\n');
    s += &table("Kq: road-input stiffness", "N/m, N", &m.input_stiffness, &q, &r);
    s.push('\n');
    s += &table("Cq: road-input damping", "N*s/m, N*s", &m.input_damping, &q, &r);
    s
}

pub fn matrices_latex(m: &InterpretedModel) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "% ridegen: {} (numeric, SI)", m.derivation.model.name);
    for (name, mat) in [
        ("M", &m.mass),
        ("C", &m.damping),
        ("K", &m.stiffness),
        ("K_q", &m.input_stiffness),
        ("C_q", &m.input_damping),
    ] {
        let _ = writeln!(s, "{name} = \\begin{{bmatrix}}");
        let lines: Vec<String> = (0..mat.nrows())
            .map(|i| {
                (0..mat.ncols())
                    .map(|j| num(mat[(i, j)]))
                    .collect::<Vec<_>>()
                    .join(" & ")
            })
            .collect();
        let _ = writeln!(s, "{}", lines.join(" \\\\\n"));
        let _ = writeln!(s, "\\end{{bmatrix}}\n");
    }
    s
}

/// `ridegen matrices --symbolic --format json`.
pub fn symbolic(d: &Derivation) -> json::SymbolicMatrices<'_> {
    let (coordinates, inputs) = names(d);
    let set = |entry: &dyn Fn(&SymMatrix, usize, usize) -> String| {
        let rows = |m: &SymMatrix| -> Vec<Vec<String>> {
            (0..m.rows)
                .map(|i| (0..m.cols).map(|j| entry(m, i, j)).collect())
                .collect()
        };
        json::SymbolicSet {
            m: rows(&d.mass),
            c: rows(&d.damping),
            k: rows(&d.stiffness),
            kq: rows(&d.input_stiffness),
            cq: rows(&d.input_damping),
        }
    };
    json::SymbolicMatrices {
        coordinates,
        inputs,
        text: set(&|m, i, j| m.get(i, j).to_text()),
        latex: set(&|m, i, j| m.get(i, j).to_latex(&latex_name)),
    }
}

/// [`symbolic`] as JSON text.
pub fn symbolic_json(d: &Derivation) -> String {
    pretty(&symbolic(d))
}

/// `ridegen modes --format json`.
pub fn modes<'a>(d: &'a Derivation, modes: &[Mode]) -> json::Modes<'a> {
    let (q, _) = names(d);
    json::Modes {
        model: &d.model.name,
        modes: modes
            .iter()
            .map(|m| json::Mode {
                undamped_hz: m.undamped_hz,
                damped_hz: m.damped_hz,
                damping_ratio: m.damping_ratio,
                rigid_body: m.rigid_body,
                shape: named(q.iter().copied().zip(m.shape.iter().copied())),
            })
            .collect(),
        coordinates: q,
    }
}

/// [`modes`] as JSON text.
pub fn modes_json(d: &Derivation, modes: &[Mode]) -> String {
    pretty(&self::modes(d, modes))
}

pub fn modes_text(d: &Derivation, modes: &[Mode]) -> String {
    let (q, _) = names(d);
    let mut s = format!(
        "model: {} — {} modes (shapes: undamped, largest component = +1)\n\n",
        d.model.name,
        modes.len()
    );
    let _ = writeln!(
        s,
        "{:>3}  {:>11}  {:>9}  {:>9}  dominant motion",
        "#", "undamped Hz", "damped Hz", "damping"
    );
    for (i, m) in modes.iter().enumerate() {
        let dominant = dominant_motion(m.shape.as_slice(), &q);
        let ratio = if m.rigid_body {
            "rigid".to_string()
        } else {
            format!("{:.1} %", 100.0 * m.damping_ratio)
        };
        let _ = writeln!(
            s,
            "{:>3}  {:>11.3}  {:>9.3}  {:>9}  {}",
            i + 1,
            m.undamped_hz,
            m.damped_hz,
            ratio,
            dominant
        );
    }
    s.push_str("\nmode shapes\n");
    let w = q.iter().map(|n| n.len()).max().unwrap_or(0);
    let _ = write!(s, "{:w$}", "");
    for i in 0..modes.len() {
        let _ = write!(s, "  {:>7}", format!("{}", i + 1));
    }
    s.push('\n');
    for (j, name) in q.iter().enumerate() {
        let _ = write!(s, "{name:w$}");
        for m in modes {
            let _ = write!(s, "  {:>7.3}", m.shape[j]);
        }
        s.push('\n');
    }
    s
}

/// `ridegen static --format json`.
pub fn statics(eq: &StaticEquilibrium) -> json::Static<'_> {
    json::Static {
        total_weight_n: eq.total_weight,
        contacts: eq
            .contact_loads
            .iter()
            .map(|(name, load_n)| json::ContactLoad {
                name,
                load_n: *load_n,
            })
            .collect(),
        deflections: named(eq.deflections.iter().map(|(n, v)| (n.as_str(), *v))),
        joints: eq
            .joints
            .iter()
            .map(|j| json::JointLoad {
                name: &j.name,
                vertical_n: j.vertical_n,
                fore_aft_n: j.fore_aft_n,
                roll_moment_nm: j.roll_moment_nm,
            })
            .collect(),
    }
}

/// [`statics`] as JSON text.
pub fn static_json(eq: &StaticEquilibrium) -> String {
    pretty(&statics(eq))
}

pub fn static_text(d: &Derivation, eq: &StaticEquilibrium) -> String {
    let mut s = format!(
        "model: {} — static equilibrium under gravity (g = {} m/s^2)\n\n",
        d.model.name,
        d.model.default_parameters().get("g").unwrap_or(f64::NAN)
    );
    let sum: f64 = eq.contact_loads.iter().map(|c| c.1).sum();
    let _ = writeln!(s, "{:<12} {:>12} {:>9}", "contact", "load [N]", "share");
    for (n, l) in &eq.contact_loads {
        let _ = writeln!(s, "{:<12} {:>12.1} {:>8.2}%", n, l, 100.0 * l / eq.total_weight);
    }
    let _ = writeln!(
        s,
        "{:<12} {:>12.1}   (total weight {:.1} N)",
        "sum", sum, eq.total_weight
    );
    let _ = writeln!(s, "\n{:<20} {:>14}", "coordinate", "deflection");
    for ((n, v), c) in eq.deflections.iter().zip(&d.coordinates) {
        let (shown, unit) = if c.unit == "rad" {
            (v.to_degrees(), "deg")
        } else {
            (v * 1000.0, "mm")
        };
        let _ = writeln!(s, "{:<20} {:>10.3} {unit}", n, shown);
    }
    if !eq.joints.is_empty() {
        // The roll moment's column only where a joint couples roll (a pitch-plane model's table
        // stays as it was).
        let roll = eq.joints.iter().any(|j| j.roll_moment_nm.is_some());
        let cell = |v: Option<f64>| v.map_or_else(|| "—".to_string(), |v| format!("{v:.1}"));
        if roll {
            let _ = writeln!(
                s,
                "\n{:<16} {:>14} {:>14} {:>16}   (force and moment on the joint's second body; up, forward, left side up positive)",
                "joint", "vertical [N]", "fore-aft [N]", "roll [N*m]"
            );
        } else {
            let _ = writeln!(
                s,
                "\n{:<16} {:>14} {:>14}   (force on the joint's second body; up, forward positive)",
                "joint", "vertical [N]", "fore-aft [N]"
            );
        }
        for j in &eq.joints {
            let _ = write!(
                s,
                "{:<16} {:>14} {:>14}",
                j.name,
                cell(j.vertical_n),
                cell(j.fore_aft_n)
            );
            if roll {
                let _ = write!(s, " {:>16}", cell(j.roll_moment_nm));
            }
            s.push('\n');
        }
    }
    s
}

/// A mode's dominant motion for the tables: its (up to) three components of magnitude at least
/// 0.3 (shapes scaled to a largest component of +1), largest first, as `name ±0.00`, joined by
/// commas; `?` for a component without a name.
pub fn dominant_motion<S: AsRef<str>>(shape: &[f64], names: &[S]) -> String {
    let mut parts: Vec<(usize, f64)> = shape
        .iter()
        .copied()
        .enumerate()
        .filter(|(_, v)| v.abs() >= 0.3)
        .collect();
    parts.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    parts
        .iter()
        .take(3)
        .map(|(j, v)| format!("{} {v:+.2}", names.get(*j).map_or("?", AsRef::as_ref)))
        .collect::<Vec<_>>()
        .join(", ")
}
