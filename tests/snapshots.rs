//! Snapshot tests of every bundled model: the exact symbolic matrices, the numeric matrices at
//! the default parameters, the modes and the static equilibrium, and the model's **review
//! card** (`<model>@card.snap`): its physical summary — modes with the coordinates that hold
//! their kinetic energy, static tire loads, and every output's ISO 2631-1 weighted r.m.s. on the
//! standard ride cases — so that a model edit shows its consequences in the same review as its
//! matrices.
//!
//! The snapshots (`tests/snapshots/<model>@<artefact>.snap`) are review artefacts: a change to
//! the derivation, the evaluation or the solvers shows up as a readable diff. Accept a reviewed
//! change with `INSTA_UPDATE=always cargo test --test snapshots` (or `cargo insta review`).
//!
//! Numbers are rounded before they are printed so that the snapshots do not depend on the last
//! bits of floating point (summation order, libm, the eigensolver's iteration):
//!
//! - matrices, frequencies, damping ratios, loads, weights and deflections: **6 significant
//!   digits**, `{:.5e}` (one digit before the point, five after), exact zeros as `0`;
//! - mode shapes: **4 decimals** (`{:.4}`; the largest component is +1 by the runtime's sign
//!   convention, so 4 decimals are 4 digits relative to it), `-0.0000` printed as `0.0000`;
//! - review cards (`ridegen card`, [`review_card`]): **4 significant digits** (`{:.3e}`),
//!   kinetic-energy shares in whole percent.

use ridegen::runtime::modes::Mode;
use ridegen_analysis::interpreted::InterpretedModel;
use ridegen_cli::report::card::review_card;
use ridegen_model_spec::derive::Derivation;
use ridegen_model_spec::derive::derive;
use ridegen_model_spec::spec::load;
use std::fmt::Write;

/// The bundled models, relative to the package root.
const MODELS: [&str; 7] = [
    "models/quarter_car.yaml",
    "models/tractor_semitrailer.yaml",
    "models/tractor_suspended_cab.yaml",
    "models/tractor_semitrailer_best_comfort.yaml",
    "models/tractor_semitrailer_nonlinear.yaml",
    "models/tractor_semitrailer_3d.yaml",
    "models/rigid_truck_cab_3d.yaml",
];

/// Two neighbouring undamped frequencies closer than this (relative) form a degenerate cluster:
/// their modes span a common eigenspace in which any orthonormal basis is as valid as another,
/// so the individual shapes depend on round-off in the eigensolver and are not printed, and
/// the cluster's damped values are listed in sorted order (which pole pair the runtime gives
/// to which of two equal modes is arbitrary).
///
/// No bundled model has such a cluster today. The tractors' two trailer-axle modes near
/// 13.985 Hz are 13.98464 Hz (axles 4, 5, 6 at −0.5, 1, −0.5: no net force or moment on the
/// trailer, exactly `√((k + k_t)/m)`) and 13.98502 Hz, 2.8e-5 apart relative: an eigenvector
/// gap large enough that their shapes are reproducible to about 1e-11 (checked by solving with
/// the coordinates reversed and the matrices scaled), so they are printed.
const DEGENERATE: f64 = 1e-6;

/// 6 significant digits; exact zeros (also `-0.0`) as `0`.
fn sig6(v: f64) -> String {
    if v == 0.0 {
        "0".to_string()
    } else {
        format!("{v:.5e}")
    }
}

/// 4 decimals, without a negative zero.
fn dec4(v: f64) -> String {
    let s = format!("{v:.4}");
    if s == "-0.0000" { "0.0000".to_string() } else { s }
}

/// Reads, loads and derives a bundled model. The file is named by its path relative to the
/// package root so that nothing depends on where the repository is checked out.
fn derived(path: &str) -> Derivation {
    let full = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    let source = std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("{path}: {e}"));
    let model = load(&source, path).unwrap_or_else(|e| panic!("{path} does not load:\n{e}"));
    derive(&model).unwrap_or_else(|e| panic!("{path} does not derive:\n{e}"))
}

fn numeric_text(m: &InterpretedModel) -> String {
    let d = m.derivation;
    let q: Vec<&str> = d.coordinates.iter().map(|c| c.name.as_str()).collect();
    let r: Vec<&str> = d.inputs.iter().map(|c| c.name.as_str()).collect();
    let mut s = format!(
        "{}: M, C, K, Kq, Cq at the default parameters, SI units; \
         every entry rounded to 6 significant digits ({{:.5e}}), exact zeros as 0\n",
        d.model.name
    );
    let _ = writeln!(s, "columns of M, C, K (rows in the same order):");
    for (i, n) in q.iter().enumerate() {
        let _ = writeln!(s, "  {:>2}  {n}", i + 1);
    }
    let _ = writeln!(s, "columns of Kq, Cq (road inputs):");
    for (i, n) in r.iter().enumerate() {
        let _ = writeln!(s, "  {:>2}  {n}", i + 1);
    }
    let w = q.iter().map(|n| n.len()).max().unwrap_or(0);
    for (name, mat) in [
        ("M", &m.mass),
        ("C", &m.damping),
        ("K", &m.stiffness),
        ("Kq", &m.input_stiffness),
        ("Cq", &m.input_damping),
    ] {
        let _ = writeln!(s, "\n{name}:");
        let _ = write!(s, "{:w$}", "");
        for j in 0..mat.ncols() {
            let _ = write!(s, " {:>12}", j + 1);
        }
        s.push('\n');
        for i in 0..mat.nrows() {
            let _ = write!(s, "{:w$}", q[i]);
            for j in 0..mat.ncols() {
                let _ = write!(s, " {:>12}", sig6(mat[(i, j)]));
            }
            s.push('\n');
        }
    }
    s
}

fn modes_text(d: &Derivation, modes: &[Mode]) -> String {
    let q: Vec<&str> = d.coordinates.iter().map(|c| c.name.as_str()).collect();
    let mut s = format!(
        "{}: {} modes at the default parameters, sorted by undamped frequency; frequencies and \
         damping ratios to 6 significant digits ({{:.5e}}), undamped shapes (largest component \
         +1) to 4 decimals; shapes of modes whose undamped frequency is within {DEGENERATE:e} \
         (relative) of a neighbour's are not printed: they are not unique\n",
        d.model.name,
        modes.len()
    );
    // A mode is degenerate when its frequency is that close to the previous or the next one.
    let close = |a: f64, b: f64| (a - b).abs() <= DEGENERATE * a.abs().max(b.abs());
    let degenerate: Vec<bool> = (0..modes.len())
        .map(|i| {
            (i > 0 && close(modes[i].undamped_hz, modes[i - 1].undamped_hz))
                || (i + 1 < modes.len() && close(modes[i].undamped_hz, modes[i + 1].undamped_hz))
        })
        .collect();
    // Damped values of a degenerate cluster, sorted (damped Hz, then ζ) and dealt out in order.
    let mut damped: Vec<(f64, f64)> = modes.iter().map(|m| (m.damped_hz, m.damping_ratio)).collect();
    let mut start = 0;
    while start < modes.len() {
        let mut end = start + 1;
        while end < modes.len() && close(modes[end - 1].undamped_hz, modes[end].undamped_hz) {
            end += 1;
        }
        damped[start..end].sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        start = end;
    }
    let _ = writeln!(
        s,
        "\n{:>3}  {:>12}  {:>12}  {:>12}  rigid",
        "#", "undamped Hz", "damped Hz", "zeta"
    );
    for (i, m) in modes.iter().enumerate() {
        let _ = writeln!(
            s,
            "{:>3}  {:>12}  {:>12}  {:>12}  {}{}",
            i + 1,
            sig6(m.undamped_hz),
            sig6(damped[i].0),
            sig6(damped[i].1),
            if m.rigid_body { "yes" } else { "no" },
            if degenerate[i] {
                "  (degenerate: shape not printed)"
            } else {
                ""
            }
        );
    }
    let _ = writeln!(s, "\nshapes:");
    let w = q.iter().map(|n| n.len()).max().unwrap_or(0);
    let shown: Vec<usize> = (0..modes.len()).filter(|&i| !degenerate[i]).collect();
    let _ = write!(s, "{:w$}", "");
    for &i in &shown {
        let _ = write!(s, " {:>8}", i + 1);
    }
    s.push('\n');
    for (j, name) in q.iter().enumerate() {
        let _ = write!(s, "{name:w$}");
        for &i in &shown {
            let _ = write!(s, " {:>8}", dec4(modes[i].shape[j]));
        }
        s.push('\n');
    }
    s
}

fn statics_text(m: &InterpretedModel) -> String {
    let d = m.derivation;
    let eq = m
        .static_equilibrium()
        .unwrap_or_else(|e| panic!("{}: {e}", d.model.name));
    // `g` is always a parameter: the model's own, or standard gravity added by the loader.
    let g = d.model.parameters.iter().find(|p| p.name == "g");
    let mut s = format!(
        "{}: static equilibrium under gravity at the default parameters; loads (N, compression \
         positive), weight and deflections (m or rad, from the unloaded geometry) to 6 \
         significant digits ({{:.5e}}), exact zeros as 0\n",
        d.model.name
    );
    let _ = writeln!(
        s,
        "g = {} m/s^2 ({})",
        sig6(g.map_or(f64::NAN, |p| p.value)),
        g.and_then(|p| p.source.as_deref()).unwrap_or("no source")
    );
    let w = eq
        .contact_loads
        .iter()
        .map(|c| c.0.len())
        .chain(eq.deflections.iter().map(|c| c.0.len()))
        .chain(["sum of loads".len(), "total weight".len()])
        .max()
        .unwrap_or(0);
    let _ = writeln!(s, "\ncontact loads [N]:");
    for (n, l) in &eq.contact_loads {
        let _ = writeln!(s, "  {n:w$}  {:>12}", sig6(*l));
    }
    let sum: f64 = eq.contact_loads.iter().map(|c| c.1).sum();
    let _ = writeln!(s, "  {:w$}  {:>12}", "sum of loads", sig6(sum));
    let _ = writeln!(s, "  {:w$}  {:>12}", "total weight", sig6(eq.total_weight));
    let _ = writeln!(s, "\ndeflections:");
    for ((n, v), c) in eq.deflections.iter().zip(&d.coordinates) {
        let _ = writeln!(s, "  {n:w$}  {:>12} {}", sig6(*v), c.unit);
    }
    s
}

fn snapshot(name: &str, input: &str, artefact: &str, text: &str) {
    let mut settings = insta::Settings::clone_current();
    settings.set_prepend_module_to_snapshot(false);
    settings.set_snapshot_suffix(artefact);
    settings.set_input_file(input);
    settings.set_omit_expression(true);
    settings.bind(|| insta::assert_snapshot!(name, text));
}

/// Writes the five snapshots of one bundled model.
fn check(path: &str) {
    let d = derived(path);
    let name = d.model.name.clone();
    let m =
        InterpretedModel::new(&d, &d.model.default_parameters()).unwrap_or_else(|e| panic!("{path}: {e}"));
    let modes = m.modes().unwrap_or_else(|e| panic!("{path}: {e}"));

    // Sanity independent of the snapshots: the static tire loads carry the whole weight.
    let eq = m.static_equilibrium().unwrap_or_else(|e| panic!("{path}: {e}"));
    let sum: f64 = eq.contact_loads.iter().map(|c| c.1).sum();
    assert!(
        (sum - eq.total_weight).abs() <= 1e-9 * eq.total_weight,
        "{path}: contact loads sum to {sum} N, weight {} N",
        eq.total_weight
    );

    snapshot(&name, path, "symbolic", &d.symbolic_text());
    snapshot(&name, path, "numeric", &numeric_text(&m));
    snapshot(&name, path, "modes", &modes_text(&d, &modes));
    snapshot(&name, path, "statics", &statics_text(&m));
    let card =
        review_card(&m, &d.model.default_parameters(), &modes).unwrap_or_else(|e| panic!("{path}: {e}"));
    snapshot(&name, path, "card", &card);
}

#[test]
fn quarter_car() {
    check(MODELS[0]);
}

#[test]
fn tractor_semitrailer() {
    check(MODELS[1]);
}

#[test]
fn tractor_suspended_cab() {
    check(MODELS[2]);
}

#[test]
fn tractor_semitrailer_best_comfort() {
    check(MODELS[3]);
}

#[test]
fn tractor_semitrailer_nonlinear() {
    check(MODELS[4]);
}

#[test]
fn tractor_semitrailer_3d() {
    check(MODELS[5]);
}

#[test]
fn rigid_truck_cab_3d() {
    check(MODELS[6]);
}
