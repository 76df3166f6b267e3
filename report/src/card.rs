//! The review card of a model: its physical summary at a parameter set, what a reviewer of a
//! model change asks — the modes with the coordinates that hold their kinetic energy, the
//! static tire loads, and every output's r.m.s. and ISO 2631-1 weighted r.m.s. on the standard
//! ride cases ([`response::STANDARD_ROAD`] at [`response::STANDARD_SPEEDS_KMH`]).
//!
//! `ridegen card MODEL` prints it; `tests/snapshots/<model>@card.snap` keeps the bundled
//! models' cards beside their matrices, so a model edit shows its consequences in the same
//! review; as a git `textconv` it turns the diff of a model file into the diff of its card
//! (`docs/reviewing-changes.md`).
//!
//! Numbers: **4 significant digits** in engineering form ([`Eng`]: plain decimals, SI prefixes
//! on a unit, an exponent only at the extremes; exact zeros as `0`); energy shares in whole
//! percent.

use std::fmt::Write;

use ridegen_analysis::interpreted::InterpretedModel;
use ridegen_analysis::number::Eng;
use ridegen_analysis::response::{self, LogGrid};
use ridegen_model_spec::spec::ParameterSet;
use ridegen_runtime::metrics::Band;
use ridegen_runtime::modes::Mode;
use ridegen_runtime::road::RoadProfile;

/// Coordinates holding at least this share of a mode's kinetic energy are named.
pub const NAMED_SHARE: f64 = 0.10;

/// 4 significant digits ([`Eng`]); exact zeros as `0`.
fn sig4(v: f64) -> String {
    Eng::new(v).digits(4).to_string()
}

/// 4 significant digits with `unit`, SI-prefixed ([`Eng`]).
fn sig4_unit(v: f64, unit: &str) -> String {
    Eng::new(v).digits(4).unit(unit).to_string()
}

/// The review card of `model` at `params` (the set `model` was evaluated at) with its `modes`.
/// Errors: the static equilibrium or a standard case's response cannot be computed.
pub fn review_card(
    model: &InterpretedModel,
    params: &ParameterSet,
    modes: &[Mode],
) -> Result<String, String> {
    let d = model.derivation;
    let q: Vec<&str> = d.coordinates.iter().map(|c| c.name.as_str()).collect();
    let mut s = format!(
        "{}: review card; frequencies, damping ratios, loads and r.m.s. values to 4 significant \
         digits, kinetic-energy shares in whole percent\n",
        d.model.name
    );
    let _ = writeln!(
        s,
        "\nmodes (undamped Hz, damping ratio; coordinates holding at least {:.0} % of the mode's \
         kinetic energy M_ii φ_i², largest first):",
        100.0 * NAMED_SHARE
    );
    for (i, mode) in modes.iter().enumerate() {
        let shares = mode.kinetic_energy_shares(&model.mass);
        let mut held: Vec<(usize, f64)> = shares
            .iter()
            .copied()
            .enumerate()
            .filter(|(_, e)| *e >= NAMED_SHARE)
            .collect();
        // By the printed percentage, then in coordinate order: a share that moves in a digit
        // the card does not print does not reorder the line.
        let percent = |e: f64| (100.0 * e).round() as i64;
        held.sort_by(|a, b| percent(b.1).cmp(&percent(a.1)).then(a.0.cmp(&b.0)));
        let held: Vec<String> = held
            .iter()
            .map(|(j, e)| format!("{} {:.0} %", q[*j], 100.0 * e))
            .collect();
        let _ = writeln!(
            s,
            "  {:>2}  {:>10}  zeta {:>8}  {}",
            i + 1,
            sig4_unit(mode.undamped_hz, "Hz"),
            sig4(mode.damping_ratio),
            held.join(", ")
        );
    }
    let eq = model.static_equilibrium().map_err(|e| e.to_string())?;
    let _ = writeln!(s, "\nstatic tire loads (compression positive):");
    let w = eq
        .contact_loads
        .iter()
        .map(|c| c.0.len())
        .max()
        .unwrap_or(0)
        .max(8);
    for (n, l) in &eq.contact_loads {
        let _ = writeln!(s, "  {n:<w$}  {:>10}", sig4_unit(*l, "N"));
    }
    if !eq.joints.is_empty() {
        let _ = writeln!(
            s,
            "\nstatic joint forces (on the joint's second body; up, forward positive; - not constrained):"
        );
        let w = eq.joints.iter().map(|j| j.name.len()).max().unwrap_or(0).max(8);
        let cell = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| sig4_unit(v, "N"));
        for j in &eq.joints {
            let _ = writeln!(
                s,
                "  {:<w$}  vertical {:>10}  fore-aft {:>10}",
                j.name,
                cell(j.vertical_n),
                cell(j.fore_aft_n)
            );
        }
    }
    if !d.nonlinear.is_empty() {
        nonlinear_elements(&mut s, model, params);
    }
    let road = RoadProfile::parse(response::STANDARD_ROAD).map_err(|e| e.to_string())?;
    let grid = LogGrid::new(Band::ISO_2631, response::DEFAULT_POINTS).map_err(|e| e.to_string())?;
    let requests = response::default_requests(model);
    let by_speed = response::STANDARD_SPEEDS_KMH
        .iter()
        .map(|&v| {
            let v = response::speed_mps(v).map_err(|e| e.to_string())?;
            response::ride_response(model, params, &requests, &road, v, &grid).map_err(|e| e.to_string())
        })
        .collect::<Result<Vec<_>, String>>()?;
    let _ = writeln!(
        s,
        "\nride on the standard cases ({}, {}–{} Hz, {} points): r.m.s. and weighted r.m.s. a_w \
         of every output",
        response::STANDARD_ROAD,
        Band::ISO_2631.lo_hz(),
        Band::ISO_2631.hi_hz(),
        response::DEFAULT_POINTS
    );
    if let Some(t) = ridegen_analysis::cases::Tracks::default_for(&d.model) {
        let _ = writeln!(s, "  on {}", t.describe());
    }
    let w = d.outputs.iter().map(|o| o.name.len()).max().unwrap_or(0).max(6);
    let mut head = format!("  {:w$}  {:>6}", "output", "weight");
    for v in response::STANDARD_SPEEDS_KMH {
        let _ = write!(head, "  {:>10}  {:>10}", format!("rms {v}"), format!("a_w {v}"));
    }
    let _ = writeln!(s, "{head}  (km/h; unit of the output)");
    for (o, out) in d.outputs.iter().enumerate() {
        let weighting = by_speed[0].outputs[o].weighting.map_or("-", |w| w.name());
        let mut line = format!("  {:w$}  {weighting:>6}", out.name);
        for r in &by_speed {
            let v = &r.outputs[o];
            let a_w = if v.weighting.is_some() {
                sig4(v.weighted_rms)
            } else {
                "-".into()
            };
            let _ = write!(line, "  {:>10}  {a_w:>10}", sig4(v.rms));
        }
        let _ = writeln!(s, "{line}  {}", out.unit);
    }
    let totals: Vec<Vec<response::TotalValue>> = by_speed
        .iter()
        .map(|r| {
            response::vibration_totals(d, &|name| {
                r.outputs.iter().find(|o| o.name == name).map(|o| o.weighted_rms)
            })
        })
        .collect();
    if let Some(first) = totals.first().filter(|t| !t.is_empty()) {
        let _ = writeln!(
            s,
            "\nvibration total values a_v [m/s^2] (ISO 2631-1 6.5) at 40, 60, 80 km/h:"
        );
        for (i, t) in first.iter().enumerate() {
            let axes: Vec<&str> = t.axes.iter().map(|a| a.axis).collect();
            let values: Vec<String> = totals.iter().map(|ts| sig4(ts[i].a_v)).collect();
            let _ = writeln!(
                s,
                "  {} ({}; {}): {}",
                t.name,
                t.factors,
                axes.join(", "),
                values.join(", ")
            );
        }
    }
    Ok(s)
}

/// The time domain's nonlinear elements and their laws at `params` (the frequency-domain
/// results below use the linear model).
fn nonlinear_elements(s: &mut String, model: &InterpretedModel, params: &ParameterSet) {
    use ridegen_model_spec::derive::NonlinearKind;
    use ridegen_model_spec::kinds::DamperLaw;
    let d = model.derivation;
    let value = |e: &ridegen_model_spec::symbolic::Expr, unit: &str| {
        sig4_unit(e.eval(&|x| params.lookup(x)).unwrap_or(f64::NAN), unit)
    };
    let _ = writeln!(
        s,
        "\nnonlinear elements (time domain only; the results below use the linear model):"
    );
    let w = d.nonlinear.iter().map(|e| e.name.len()).max().unwrap_or(0).max(8);
    for e in &d.nonlinear {
        let law = match e.kind {
            NonlinearKind::LiftOff(_) => "tire lifts off: force max(P + f, 0)".to_string(),
            NonlinearKind::Damper(i) => match &d.model.dampers[i].law {
                DamperLaw::BoundRebound { bound, rebound } => format!(
                    "damper bound {} rebound {} (linear {})",
                    value(&bound.expr, "N*s/m"),
                    value(&rebound.expr, "N*s/m"),
                    value(&d.model.dampers[i].coefficient.expr, "N*s/m")
                ),
                DamperLaw::Table { rows, .. } => format!(
                    "damper table of {} rows (linear {})",
                    rows.len(),
                    value(&d.model.dampers[i].coefficient.expr, "N*s/m")
                ),
                DamperLaw::Linear => "damper".to_string(),
            },
            NonlinearKind::BumpStop(i) | NonlinearKind::ReboundStop(i) => {
                let spring = &d.model.springs[i];
                let (which, stop) = match e.kind {
                    NonlinearKind::BumpStop(_) => ("bump", &spring.bump_stop),
                    _ => ("rebound", &spring.rebound_stop),
                };
                stop.as_ref().map_or_else(String::new, |st| {
                    format!(
                        "{which} stop gap {}, {}",
                        value(&st.gap.expr, "m"),
                        value(&st.stiffness.expr, "N/m")
                    )
                })
            }
        };
        let _ = writeln!(s, "  {:<w$}  {law}", e.name);
    }
}
