//! Summaries of sweeps, optimisations and sensitivities: JSON (a stable contract for scripts),
//! Markdown for people, and the plots. Everything is written atomically.

use super::json::{self, named};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use ridegen_analysis::number::Eng;
use ridegen_analysis::output::write_atomic;
use ridegen_analysis::variation::engine::{Evaluation, excess};
use ridegen_analysis::variation::optimize::{Optimum, TimeDomainCheck, active_constraints};
use ridegen_analysis::variation::sensitivity::ParameterSensitivity;
use ridegen_analysis::variation::spec::VariationStudy;
use ridegen_analysis::variation::sweep::{Bound, Row, best, constraint_reach};

/// Four significant digits, for people ([`Eng`]).
fn sig(x: f64) -> String {
    Eng::new(x).digits(4).to_string()
}

fn values_json<'a>(v: &'a VariationStudy, values: &[f64]) -> json::Named<&'a str, f64> {
    named(
        v.variables
            .iter()
            .map(|x| x.name.as_str())
            .zip(values.iter().copied()),
    )
}

fn case_name(v: &VariationStudy, i: usize) -> String {
    v.objective.case_label(&v.study, i)
}

/// The objective's description.
pub fn objective_json(v: &VariationStudy) -> json::Objective<'_> {
    let s = &v.study;
    json::Objective {
        output: &s.outputs[v.objective.output].name,
        quantity: v.objective.quantity.name(),
        aggregate: v.objective.aggregate.name(),
        cases: v.objective.cases.len(),
        case_weights: v
            .objective
            .cases
            .iter()
            .map(|c| json::CaseWeight {
                road: &s.roads[c.road].name,
                load: &s.loads[c.load].name,
                speed_kmh: s.speeds_kmh[c.speed],
                weight: c.weight,
            })
            .collect(),
    }
}

/// The objective and the cases it uses with their weights, for people: one line when it is
/// every case at weight 1, else the cases and weights listed (a study's `only:` and
/// `weights:` — or an older `cases:` that left cases out — are visible in every command).
pub fn objective_text(v: &VariationStudy) -> String {
    let s = &v.study;
    let o = &v.objective;
    let total = s.roads.len() * s.loads.len() * s.speeds_kmh.len();
    let mut t = format!(
        "objective: {} {} of {} over ",
        o.aggregate.name(),
        o.quantity.name(),
        s.outputs[o.output].name
    );
    if o.uses_every_case_equally(s) {
        let _ = writeln!(
            t,
            "all {total} cases ({} road(s) × {} load(s) × {} speed(s)), weight 1 each",
            s.roads.len(),
            s.loads.len(),
            s.speeds_kmh.len()
        );
        return t;
    }
    let _ = writeln!(t, "{} of the study's {total} cases:", o.cases.len());
    let width = (0..o.cases.len())
        .map(|i| case_name(v, i).chars().count())
        .max()
        .unwrap_or(0);
    for (i, c) in o.cases.iter().enumerate() {
        let _ = writeln!(t, "  {:<width$}  weight {}", case_name(v, i), c.weight);
    }
    t
}

/// The objective's cases and weights in Markdown (a sentence, or a table when they are
/// selected or weighted): what [`objective_text`] says, for `optimize.md`.
fn objective_markdown(v: &VariationStudy) -> String {
    let s = &v.study;
    let o = &v.objective;
    let total = s.roads.len() * s.loads.len() * s.speeds_kmh.len();
    if o.uses_every_case_equally(s) {
        return format!(
            "Cases: all {total} ({} road(s) × {} load(s) × {} speed(s)), weight 1 each.\n\n",
            s.roads.len(),
            s.loads.len(),
            s.speeds_kmh.len()
        );
    }
    let mut t = format!(
        "Cases: {} of the study's {total}:\n\n| case | weight |\n|---|---:|\n",
        o.cases.len()
    );
    for (i, c) in o.cases.iter().enumerate() {
        let _ = writeln!(t, "| {} | {} |", case_name(v, i), c.weight);
    }
    t.push('\n');
    t
}

/// Every limit of every constraint over a sweep's rows, for the JSON summary.
pub fn constraint_reach_json<'a>(v: &'a VariationStudy, rows: &[Row]) -> Vec<json::ConstraintReach<'a>> {
    constraint_reach(v, rows)
        .into_iter()
        .map(|r| {
            let c = &v.constraints[r.constraint];
            json::ConstraintReach {
                name: &c.name,
                measure: c.measure.name(),
                bound: match r.bound {
                    Bound::Max => "max",
                    Bound::Min => "min",
                },
                limit: r.limit,
                unit: &c.unit,
                met: r.met,
                best_value: r.best.map(|b| b.0),
                best_index: r.best.map(|b| b.1),
            }
        })
        .collect()
}

/// An evaluation with its constraints.
pub fn evaluation_json<'a>(v: &'a VariationStudy, e: &Evaluation) -> json::Evaluation<'a> {
    json::Evaluation {
        objective: e.objective,
        feasible: e.feasible(),
        violation: e.violation,
        constraints: named(
            v.constraints
                .iter()
                .zip(&e.constraint_values)
                .map(|(c, &(hi, lo))| {
                    let value = json::ConstraintValue {
                        measure: c.measure.name(),
                        largest: hi,
                        smallest: lo,
                        max: c.max,
                        min: c.min,
                        unit: &c.unit,
                    };
                    (c.name.as_str(), value)
                }),
        ),
        cases: named(
            e.case_values
                .iter()
                .enumerate()
                .map(|(i, &x)| (case_name(v, i), x)),
        ),
    }
}

/// The variables' description.
pub fn variables_json(v: &VariationStudy) -> Vec<json::Variable<'_>> {
    v.variables
        .iter()
        .map(|x| json::Variable {
            name: &x.name,
            label: &x.label,
            parameters: &x.parameters,
            unit: &x.unit,
            baseline: x.baseline,
        })
        .collect()
}

/// The sweep summary, computed from the rows of the CSV (so a merged run's summary equals the
/// single run's).
pub fn sweep_json<'a>(v: &'a VariationStudy, rows: &[Row], total: usize) -> json::Sweep<'a> {
    let s = v.sampling;
    json::Sweep {
        study: &v.study.name,
        fingerprint: format!("{:016x}", v.fingerprint),
        method: s.map(|s| s.method.name()),
        seed: s.map(|s| s.seed),
        variants: total,
        evaluated: rows.len(),
        failed: rows.iter().filter(|r| r.error.is_some()).count(),
        feasible: rows.iter().filter(|r| r.feasible).count(),
        variables: variables_json(v),
        objective: objective_json(v),
        constraints: constraint_reach_json(v, rows),
        best: best(rows).map(|b| json::SweepBest {
            index: b.index,
            values: values_json(v, &b.values),
            objective: b.objective,
            feasible: b.feasible,
            violation: b.violation,
        }),
    }
}

/// Writes `value` as pretty JSON with a final newline, atomically.
pub fn write_json<T: Serialize + ?Sized>(path: &Path, value: &T) -> std::io::Result<()> {
    let text = json::pretty(value) + "\n";
    write_atomic(path, text.as_bytes())
}

/// The optimisation summary.
pub fn optimize_json<'a>(
    v: &'a VariationStudy,
    o: &Optimum,
    check: Option<&'a TimeDomainCheck>,
    backend: &'a str,
) -> json::Optimize<'a> {
    let best = o.best();
    let pair = |(frequency_domain, time_domain): (f64, f64)| json::Domains {
        frequency_domain,
        time_domain,
    };
    json::Optimize {
        study: &v.study.name,
        backend,
        objective: objective_json(v),
        variables: variables_json(v),
        settings: json::OptimizerSettings {
            starts: v.optimizer.starts,
            max_evaluations: v.optimizer.max_evaluations,
            tolerance: v.optimizer.tolerance,
            seed: v.optimizer.seed,
        },
        baseline: json::Baseline {
            values: values_json(v, &o.baseline.0),
            evaluation: evaluation_json(v, &o.baseline.1),
        },
        best: json::OptimizeBest {
            values: values_json(v, &best.best),
            evaluation: evaluation_json(v, &best.evaluation),
            start: o.best,
        },
        improvement_percent: o.improvement_percent(),
        active_constraints: active_constraints(v, &best.evaluation, 0.01),
        starts: o
            .starts
            .iter()
            .map(|s| json::Start {
                start: values_json(v, &s.start),
                best: values_json(v, &s.best),
                objective: s.evaluation.objective,
                feasible: s.evaluation.feasible(),
                evaluations: s.evaluations,
                converged: s.converged,
            })
            .collect(),
        time_domain: check.map(|c| json::TimeDomain {
            duration_s: c.duration_s,
            rate_hz: c.rate_hz,
            seed: c.seed,
            lift_off: c.lift_off,
            cases: c
                .cases
                .iter()
                .map(|k| json::TimeDomainCase {
                    case: &k.case,
                    baseline: pair((k.baseline_frequency, k.baseline_time)),
                    best: pair((k.best_frequency, k.best_time)),
                    nonlinear_max: c.lift_off.map(|_| json::BaselineBest {
                        baseline: k.nonlinear_max.0,
                        best: k.nonlinear_max.1,
                    }),
                })
                .collect(),
            improvement_percent: pair(c.improvement_percent()),
        }),
    }
}

/// The optimisation summary for people.
pub fn optimize_markdown(
    v: &VariationStudy,
    o: &Optimum,
    check: Option<&TimeDomainCheck>,
    backend: &str,
) -> String {
    let best = o.best();
    let obj = &v.study.outputs[v.objective.output];
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Optimisation: {}\n",
        v.study.title.as_deref().unwrap_or(&v.study.name)
    );
    let _ = writeln!(
        s,
        "Objective: the {} of the {} {} ({}). Backend: {backend}. \
         {} Nelder–Mead start(s), at most {} evaluations each.\n",
        v.objective.aggregate.name(),
        v.objective.quantity.name(),
        obj.name,
        obj.unit,
        o.starts.len(),
        v.optimizer.max_evaluations
    );
    s.push_str(&objective_markdown(v));
    let _ = writeln!(
        s,
        "| variable | parameters | baseline | best | unit |\n|---|---|---:|---:|---|"
    );
    for (i, x) in v.variables.iter().enumerate() {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            x.label,
            x.parameters.join(", "),
            sig(o.baseline.0[i]),
            sig(best.best[i]),
            x.unit
        );
    }
    let _ = writeln!(
        s,
        "\nObjective: baseline {} → best {} {} ({:+.1} %).",
        sig(o.baseline.1.objective),
        sig(best.evaluation.objective),
        obj.unit,
        o.improvement_percent()
    );
    if !v.constraints.is_empty() {
        let _ = writeln!(
            s,
            "\n| constraint | measure | baseline | best | limit |\n|---|---|---:|---:|---|"
        );
        for (i, c) in v.constraints.iter().enumerate() {
            let limit = match (c.min, c.max) {
                (Some(lo), Some(hi)) => format!("{} … {}", sig(lo), unprefixed(hi, &c.unit)),
                (None, Some(hi)) => format!("≤ {}", unprefixed(hi, &c.unit)),
                (Some(lo), None) => format!("≥ {}", unprefixed(lo, &c.unit)),
                (None, None) => String::new(),
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {limit} |",
                c.name,
                c.measure.name(),
                sig(o.baseline.1.constraint_values[i].0),
                sig(best.evaluation.constraint_values[i].0),
            );
        }
        let active = active_constraints(v, &best.evaluation, 0.01);
        let _ = writeln!(
            s,
            "\nActive constraints at the best set (within 1 % of a limit): {}.",
            if active.is_empty() {
                "none".to_string()
            } else {
                active.join(", ")
            }
        );
        if !o.baseline.1.feasible() {
            let _ = writeln!(
                s,
                "\nThe baseline itself violates the constraints (by {}), so the best feasible set can be \
                 less comfortable than the baseline.",
                sig(o.baseline.1.violation)
            );
        }
        if !best.evaluation.feasible() {
            let _ = writeln!(
                s,
                "\n**No feasible set was found**: the best set violates the constraints by {} \
                 (total relative violation):",
                sig(best.evaluation.violation)
            );
            for line in violated(v, &best.evaluation.constraint_values) {
                let _ = writeln!(s, "- {line}");
            }
        }
    }
    let _ = writeln!(
        s,
        "\n## Starts\n\nThe baseline and {} scrambled-Halton point(s) (seed {}); `*` the start whose result is the best \
         (feasible before infeasible, then the smaller objective; among infeasible results the smaller violation).\n",
        o.starts.len().saturating_sub(1),
        v.optimizer.seed
    );
    let mut head = "| start |".to_string();
    let mut rule = "|---:|".to_string();
    for x in &v.variables {
        let _ = write!(head, " {} (start → end) |", x.name);
        rule.push_str("---|");
    }
    let _ = writeln!(
        s,
        "{head} objective | feasible | evaluations | converged |\n{rule}---:|---|---:|---|"
    );
    for (k, st) in o.starts.iter().enumerate() {
        let _ = write!(s, "| {}{} |", k + 1, if k == o.best { " *" } else { "" });
        for (a, b) in st.start.iter().zip(&st.best) {
            let _ = write!(s, " {} → {} |", sig(*a), sig(*b));
        }
        let _ = writeln!(
            s,
            " {} | {} | {} | {} |",
            sig(st.evaluation.objective),
            if st.evaluation.feasible() { "yes" } else { "no" },
            st.evaluations,
            if st.converged { "yes" } else { "no" }
        );
    }
    if let Some(c) = check {
        let (f, t) = c.improvement_percent();
        let _ = writeln!(
            s,
            "\n## Time-domain confirmation\n\n{} s records at {} Hz (seed {}), the output's digital ISO 2631-1 weighting\
             , every case of the objective.",
            c.duration_s, c.rate_hz, c.seed
        );
        let (extra, rule) = match c.lift_off {
            Some(mode) => {
                let _ = writeln!(
                    s,
                    "The records are stepped in the nonlinear time domain (the study's \
                     `time_domain: {{lift_off: {mode}}}`); the last column is the largest fraction of \
                     a record any element spent in its nonlinear state (a wheel airborne), baseline / best."
                );
                (" nonlinear |", "---:|")
            }
            None => ("", ""),
        };
        let _ = writeln!(
            s,
            "\n| case | baseline (freq.) | baseline (time) | best (freq.) | best (time) |{extra}\n|---|---:|---:|---:|---:|{rule}"
        );
        for k in &c.cases {
            let _ = write!(
                s,
                "| {} | {} | {} | {} | {} |",
                k.case,
                sig(k.baseline_frequency),
                sig(k.baseline_time),
                sig(k.best_frequency),
                sig(k.best_time)
            );
            if c.lift_off.is_some() {
                let _ = write!(
                    s,
                    " {:.1} % / {:.1} % |",
                    100.0 * k.nonlinear_max.0,
                    100.0 * k.nonlinear_max.1
                );
            }
            s.push('\n');
        }
        let _ = writeln!(
            s,
            "\nChange of the mean (negative: better): {f:+.1} % in the frequency domain, {t:+.1} % in the time domain."
        );
    }
    s
}

/// A unit for text: a dimensionless measure's `-` is left out.
fn unit_text(u: &str) -> &str {
    if u == "-" { "" } else { u }
}

/// A value with its unit, for text (`0.02 m`, `0.35` for a dimensionless measure).
fn value_unit(x: f64, unit: &str) -> String {
    Eng::new(x).digits(4).unit(unit_text(unit)).to_string()
}

/// A value with its unit and no SI prefix, for a table whose other columns are in the unit
/// itself (`0.01800 m` beside `0.01522`).
fn unprefixed(x: f64, unit: &str) -> String {
    match unit_text(unit) {
        "" => sig(x),
        u => format!("{} {u}", sig(x)),
    }
}

/// Each violated limit at a set of constraint values: `name: value > limit unit`.
fn violated(v: &VariationStudy, values: &[(f64, f64)]) -> Vec<String> {
    let mut out = Vec::new();
    for (c, &(hi, lo)) in v.constraints.iter().zip(values) {
        let Some((over, under)) = excess(c.max, c.min, hi, lo) else {
            out.push(format!(
                "{}: {} not defined ({}, {})",
                c.name,
                c.measure.name(),
                sig(hi),
                sig(lo)
            ));
            continue;
        };
        for (limit, value, excess, sign) in [(c.max, hi, over, '>'), (c.min, lo, under, '<')] {
            if let Some(limit) = limit.filter(|_| excess > 0.0) {
                out.push(format!(
                    "{}: {} {} {sign} {}",
                    c.name,
                    c.measure.name(),
                    value_unit(value, &c.unit),
                    value_unit(limit, &c.unit)
                ));
            }
        }
    }
    out
}

/// The sensitivity table, ranked by |exact|.
pub fn sensitivity_json<'a>(
    v: &'a VariationStudy,
    s: &'a [ParameterSensitivity],
    baseline: f64,
) -> json::Sensitivity<'a> {
    json::Sensitivity {
        study: &v.study.name,
        objective: objective_json(v),
        baseline_objective: baseline,
        quantity: "d ln J / d ln p",
        method: "exact (symbolic derivatives of M, C, K, Kq, Cq and the output rows; direct differentiation of the frequency response), checked by central differences in ln p",
        max_abs_difference_exact_vs_finite_difference: max_abs_difference(s),
        parameters: s
            .iter()
            .map(|p| json::ParameterSensitivity {
                parameter: &p.parameter,
                value: p.value,
                exact: p.exact,
                finite_difference: p.finite_difference,
            })
            .collect(),
    }
}

/// The largest |exact − finite difference| over the parameters with an exact value; NaN if any
/// of them is NaN (a check that cannot be made fails, it is not dropped).
pub fn max_abs_difference(s: &[ParameterSensitivity]) -> f64 {
    s.iter()
        .filter_map(|p| p.exact.map(|e| (e - p.finite_difference).abs()))
        .fold(0.0, ridegen_runtime::float::max_nan)
}

/// Writes the sensitivity table as CSV to `out`: `parameter,value,exact,finite_difference`,
/// numbers as Rust prints them (`{}`), the name quoted where RFC 4180 needs it.
pub fn write_sensitivity_csv<W: std::io::Write>(s: &[ParameterSensitivity], out: W) -> std::io::Result<()> {
    let mut csv = csv::Writer::from_writer(out);
    csv.write_record(["parameter", "value", "exact", "finite_difference"])?;
    for p in s {
        csv.write_record([
            p.parameter.clone(),
            p.value.to_string(),
            p.exact.map_or_else(String::new, |x| x.to_string()),
            p.finite_difference.to_string(),
        ])?;
    }
    csv.flush()
}

/// Files written, for the CLI to list.
pub type Written = Vec<PathBuf>;

/// `ridegen sweep` and `merge` as text: the counts and the best variant.
pub fn sweep_text(v: &VariationStudy, summary: &json::Sweep) -> String {
    let mut s = objective_text(v);
    let o = &v.study.outputs[v.objective.output];
    let _ = writeln!(
        s,
        "{} variants evaluated ({} feasible, {} failed)",
        summary.evaluated, summary.feasible, summary.failed
    );
    if !summary.constraints.is_empty() {
        let _ = writeln!(s, "constraints over the evaluated variants:");
        let width = summary
            .constraints
            .iter()
            .map(|c| c.name.chars().count())
            .max()
            .unwrap_or(0);
        for c in &summary.constraints {
            let op = if c.bound == "max" { "≤" } else { "≥" };
            // A dimensionless measure's unit is "-" in the JSON; nothing in text.
            let best = match (c.best_value, c.best_index) {
                (Some(x), Some(i)) => format!("best {} (variant {i})", value_unit(x, c.unit)),
                _ => "no finite value".to_string(),
            };
            let _ = writeln!(
                s,
                "  {:<width$}  {} {op} {}: met by {} of {}; {best}{}",
                c.name,
                c.measure,
                value_unit(c.limit, c.unit),
                c.met,
                summary.evaluated - summary.failed,
                if c.met == 0 && summary.evaluated > summary.failed {
                    " — no variant meets it"
                } else {
                    ""
                }
            );
        }
        if summary.feasible == 0 && summary.evaluated > summary.failed {
            let binding: Vec<&str> = summary
                .constraints
                .iter()
                .filter(|c| c.met == 0)
                .map(|c| c.name)
                .collect();
            let _ = writeln!(
                s,
                "no variant meets every constraint{}; the best below is the least violating (total relative violation)",
                if binding.is_empty() {
                    " at once (each is met by some variant)".to_string()
                } else {
                    format!(" (no variant meets {})", binding.join(", "))
                }
            );
        }
    }
    if let Some(best) = &summary.best {
        let _ = writeln!(
            s,
            "best: variant {} — {} {} = {}{}",
            best.index,
            v.objective.aggregate.name(),
            v.objective.quantity.name(),
            Eng::new(best.objective).digits(4).unit(o.unit),
            if best.feasible { "" } else { " (infeasible)" }
        );
        for x in &v.variables {
            let _ = writeln!(
                s,
                "  {:<20} {:>16}",
                x.name,
                Eng::new(best.values.get(x.name.as_str()).copied().unwrap_or(f64::NAN))
                    .digits(4)
                    .unit(&x.unit),
            );
        }
    }
    s
}

/// `ridegen sensitivity` as text: the objective, the ranked table of exact and finite-difference
/// sensitivities (the finite differences with relative `step` on the `backend` named).
pub fn sensitivity_text(
    v: &VariationStudy,
    rows: &[ParameterSensitivity],
    baseline: f64,
    step: f64,
    kind: &str,
) -> String {
    let o = &v.study.outputs[v.objective.output];
    let mut s = objective_text(v);
    let _ = write!(
        s,
        "sensitivities of J = {} {} of {} over {} case(s), J = {} at the model's values\n\
         exact: symbolic derivatives through the matrices; check: central differences in ln p (step {step}) on the {kind} backend\n\n\
         {:<14} {:>14} {:>14} {:>14}\n",
        v.objective.aggregate.name(),
        v.objective.quantity.name(),
        o.name,
        v.objective.cases.len(),
        Eng::new(baseline).digits(4).unit(o.unit),
        "parameter",
        "value",
        "exact",
        "finite diff."
    );
    for r in rows {
        let exact = r.exact.map_or_else(|| "—".to_string(), sig);
        let _ = writeln!(
            s,
            "{:<14} {:>14} {:>14} {:>14}",
            r.parameter,
            sig(r.value),
            exact,
            sig(r.finite_difference)
        );
    }
    if rows.iter().any(|r| r.exact.is_none()) {
        let _ = writeln!(
            s,
            "— : the parameter moves wheels across the road, whose isotropic coherence it changes; that derivative is not derived, the finite difference covers it"
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sensitivity_csv_prints_numbers_as_rust_does_and_quotes_where_needed() {
        let row = |parameter: &str, value, exact, finite_difference| ParameterSensitivity {
            parameter: parameter.into(),
            value,
            exact,
            finite_difference,
        };
        let rows = [
            row("m_s", 250.0, Some(-0.5), -0.25),
            row("odd,\"name", 1e-7, Some(0.0), f64::NAN),
            row("B_1", 2.04, None, 0.125),
        ];
        let mut out = Vec::new();
        write_sensitivity_csv(&rows, &mut out).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "parameter,value,exact,finite_difference\n\
             m_s,250,-0.5,-0.25\n\
             \"odd,\"\"name\",0.0000001,0,NaN\n\
             B_1,2.04,,0.125\n"
        );
    }

    #[test]
    fn the_largest_difference_keeps_nan_and_skips_parameters_without_an_exact_value() {
        let row = |exact: Option<f64>, finite_difference| ParameterSensitivity {
            parameter: "p".into(),
            value: 1.0,
            exact,
            finite_difference,
        };
        assert_eq!(max_abs_difference(&[row(Some(0.5), 0.25), row(None, 9.0)]), 0.25);
        assert!(max_abs_difference(&[row(Some(0.5), f64::NAN), row(Some(0.5), 0.25)]).is_nan());
        assert!(max_abs_difference(&[row(Some(0.5), 0.25), row(Some(f64::NAN), 0.5)]).is_nan());
    }
}
