//! `ridegen sweep | optimize | sensitivity | merge STUDY`: parameter variation from the CLI.

use ridegen_analysis::study::StudyError;
use ridegen_analysis::variation::engine::{Backend, CasePlan, Workspace, evaluate};
use ridegen_analysis::variation::optimize::{Optimum, confirm_in_time_domain, optimize};
use ridegen_analysis::variation::sensitivity::{self, ParameterSensitivity};
use ridegen_analysis::variation::spec::{Scale, VariationStudy, load_variation};
use ridegen_analysis::variation::sweep::{self, Shard, SweepOptions, SweepRun};
use ridegen_analysis::variation::{WithBackend, dispatch};
use ridegen_cli::plot::variation::{
    ParallelAxis, ParallelChart, SensitivityChart, parallel_coordinates, response_surface, sensitivity_chart,
};
use ridegen_cli::progress::TerminalProgress;
use ridegen_cli::report::json;
use ridegen_cli::report::variation as report;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{Format, Reported, emit, fail, report_diagnostics};

/// Options shared by the variation commands.
#[derive(clap::Args, Debug)]
pub struct VariationArgs {
    /// The study file (YAML) with its variation sections.
    pub study: PathBuf,
    /// Output directory (default: results/<study name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// Use the interpreted model (dense solves, the reference) instead of the model's run-time
    /// plan.
    #[arg(long)]
    pub interpreted: bool,
    /// Output format of the summary printed.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

fn load(args: &VariationArgs) -> Result<(VariationStudy, CasePlan, PathBuf), Reported> {
    let v = load_variation(&args.study).map_err(|e| match e {
        StudyError::Invalid(d) => report_diagnostics(&d, args.format),
        other => fail(other),
    })?;
    for w in &v.warnings {
        eprintln!("{w}");
    }
    let plan = CasePlan::new(&v).map_err(fail)?;
    // An objective or constraint output that is zero by structure under the study's road input
    // would be optimised on round-off: say so on every run (the baseline's cases, once).
    if let Ok(results) = ridegen_analysis::study::run(&v.study) {
        for w in ridegen_cli::report::study::zero_by_structure_warnings(&v.study, &results) {
            eprintln!("{w}");
        }
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("results").join(&v.study.name));
    ridegen_analysis::output::check_folder(&out, "--out").map_err(fail)?;
    Ok((v, plan, out))
}

/// `sweep` and `merge` need the study's `sampling:` section: its absence is a located error at
/// the top of the study file, like every other problem of the file.
fn require_sampling(v: &VariationStudy, args: &VariationArgs, command: &str) -> Result<(), Reported> {
    use ridegen_model_spec::diagnostics::{Diagnostic, Diagnostics, Severity};
    if v.sampling.is_some() {
        return Ok(());
    }
    let d = Diagnostics {
        items: vec![Diagnostic {
            severity: Severity::Error,
            file: args.study.display().to_string().into(),
            pos: ridegen_model_spec::yaml::Pos {
                line: 1,
                column: 1,
                byte: Some(0),
            },
            path: "sampling".into(),
            message: format!("the study has no `sampling` section; `{command}` needs one"),
            hint: Some(
                "add one at the top level, e.g. `sampling: {method: halton, samples: 256, seed: 1}` (docs/variation.md)"
                    .into(),
            ),
            notes: Vec::new(),
        }],
    };
    Err(report_diagnostics(&d, args.format))
}

/// Runs `f` on a pool of `threads` workers (or rayon's global pool).
fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T, Reported> {
    match threads {
        None => Ok(f()),
        Some(0) => Err(fail("--threads must be at least 1")),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(fail)?;
            Ok(pool.install(f))
        }
    }
}

fn file_names(paths: &[PathBuf]) -> String {
    paths
        .iter()
        .map(|p| {
            p.file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
        })
        .collect::<Vec<_>>()
        .join(", ")
}

struct SweepJob<'a> {
    v: &'a VariationStudy,
    plan: &'a CasePlan,
    options: &'a SweepOptions,
}

impl WithBackend for SweepJob<'_> {
    type Output = Result<SweepRun, sweep::SweepError>;
    fn run<B: Backend + Sync>(self, backend: B) -> Self::Output {
        sweep::run(
            self.v,
            self.plan,
            &backend,
            self.options,
            &TerminalProgress::new(),
        )
    }
}

/// The summary and plots of a complete sweep file.
fn finish_sweep<'a>(
    v: &'a VariationStudy,
    csv: &Path,
    out: &Path,
) -> Result<(json::Sweep<'a>, Vec<PathBuf>), Reported> {
    let (_, _, rows, _) = sweep::read_csv(csv, v).map_err(fail)?;
    let total = sweep::Variants::new(v).map_err(fail)?.total();
    let summary = report::sweep_json(v, &rows, total);
    let json = out.join("sweep.json");
    report::write_json(&json, &summary).map_err(|e| fail(format!("{}: {e}", json.display())))?;
    let mut written = vec![csv.to_path_buf(), json];
    // Plots: parallel coordinates of the variables and the objective; a response surface over
    // the first two variables.
    let ok: Vec<&sweep::Row> = rows.iter().filter(|r| r.error.is_none()).collect();
    if !ok.is_empty() {
        let mut axes: Vec<ParallelAxis> = v
            .variables
            .iter()
            .map(|x| ParallelAxis {
                name: x.name.clone(),
                unit: x.unit.clone(),
                log: matches!(
                    x.domain,
                    ridegen_analysis::variation::spec::Domain::Range {
                        scale: Scale::Log,
                        ..
                    }
                ),
                // The declared design range, so that the axes show where the variants could
                // have gone, not only where the feasible ones went.
                range: match &x.domain {
                    ridegen_analysis::variation::spec::Domain::Range { lo, hi, .. } => Some((*lo, *hi)),
                    ridegen_analysis::variation::spec::Domain::Values(vals) => {
                        vals.iter().copied().fold(None, |r: Option<(f64, f64)>, v| {
                            Some(r.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))))
                        })
                    }
                    _ => None,
                },
            })
            .collect();
        let o = &v.study.outputs[v.objective.output];
        axes.push(ParallelAxis {
            // Short: the colour bar's title repeats it at the top right.
            name: format!(
                "J: {} {}",
                v.objective.aggregate.name(),
                v.objective.quantity.name()
            ),
            unit: o.unit.to_string(),
            log: false,
            range: None,
        });
        // Infeasible variants are drawn grey (shown, not candidates), unless none is feasible.
        let any_feasible = ok.iter().any(|r| r.feasible);
        let chart_rows: Vec<Vec<f64>> = ok
            .iter()
            .map(|r| {
                let mut x = r.values.clone();
                x.push(r.objective);
                x
            })
            .collect();
        let best = sweep::best(&rows).and_then(|b| ok.iter().position(|r| r.index == b.index));
        let chart = ParallelChart {
            title: if any_feasible {
                format!(
                    "{}: {} variants, feasible ones coloured by the objective, infeasible grey",
                    v.study.name,
                    rows.len()
                )
            } else {
                format!(
                    "{}: {} variants, none feasible; coloured by the objective",
                    v.study.name,
                    rows.len()
                )
            },
            axes,
            rows: chart_rows,
            feasible: ok.iter().map(|r| r.feasible).collect(),
            colour_axis: v.variables.len(),
            highlight: best.filter(|&i| ok[i].feasible),
        };
        match parallel_coordinates(&chart, &out.join("sweep_parallel")) {
            Ok(p) => written.extend(p),
            Err(e) => eprintln!("warning: parallel-coordinates plot not written: {e}"),
        }
        if v.variables.len() >= 2 {
            match response_surface(&chart, 0, 1, &out.join("sweep_surface")) {
                Ok(p) => written.extend(p),
                Err(e) => eprintln!("warning: response-surface plot not written: {e}"),
            }
        }
    }
    Ok((summary, written))
}

/// `ridegen sweep`.
pub fn sweep_command(
    args: &VariationArgs,
    resume: bool,
    overwrite: bool,
    shard: Option<&str>,
) -> Result<(), Reported> {
    let (v, plan, out) = load(args)?;
    require_sampling(&v, args, "sweep")?;
    let shard = match shard {
        None => Shard::WHOLE,
        Some(s) => Shard::parse(s).map_err(fail)?,
    };
    let options = SweepOptions {
        out: out.clone(),
        resume,
        overwrite,
        shard,
    };
    let (dispatched, threads) = with_threads(args.threads, || {
        (
            dispatch(
                &v.study,
                args.interpreted,
                SweepJob {
                    v: &v,
                    plan: &plan,
                    options: &options,
                },
            ),
            rayon::current_num_threads(),
        )
    })?;
    let (result, kind) = dispatched.map_err(fail)?;
    let run = result.map_err(|e| fail(format!("{}: {e}", args.study.display())))?;
    let rate = run.evaluated as f64 / run.elapsed.as_secs_f64().max(1e-9);
    let mut text = format!(
        "sweep {}: shard {}/{} — {} variants ({} evaluated now, {} resumed) in {:.2} s on {threads} thread(s): {:.0} variants/s; backend {kind}\n",
        v.study.name,
        shard.index,
        shard.count,
        run.variants,
        run.evaluated,
        run.variants - run.evaluated,
        run.elapsed.as_secs_f64(),
        rate
    );
    let mut written = vec![run.csv.clone()];
    let json = if shard == Shard::WHOLE {
        let (summary, w) = finish_sweep(&v, &run.csv, &out)?;
        text.push_str(&report::sweep_text(&v, &summary));
        written = w;
        json::pretty(&summary)
    } else {
        let _ = writeln!(
            text,
            "a shard: join the shards with `ridegen merge {} --out DIR SHARD_FILES…`",
            args.study.display()
        );
        json::pretty(&json::Shard {
            csv: run.csv.display().to_string(),
            variants: run.variants,
            evaluated_now: run.evaluated,
        })
    };
    let _ = writeln!(text, "written to {}: {}", out.display(), file_names(&written));
    match args.format {
        Format::Json => emit(&format!("{json}\n")),
        _ => emit(&text),
    }
}

/// `ridegen merge`.
pub fn merge_command(args: &VariationArgs, shards: &[PathBuf]) -> Result<(), Reported> {
    let (v, _, out) = load(args)?;
    require_sampling(&v, args, "merge")?;
    let target = out.join(Shard::WHOLE.file_name());
    if target.exists() {
        return Err(fail(format!(
            "{} exists; merge writes a new file and overwrites nothing — move it away or choose another --out",
            target.display()
        )));
    }
    let csv = sweep::merge(&v, shards, &out).map_err(fail)?;
    let (summary, written) = finish_sweep(&v, &csv, &out)?;
    match args.format {
        Format::Json => emit(&format!("{}\n", json::pretty(&summary))),
        _ => emit(&format!(
            "merged {} shard(s)\n{}written to {}: {}\n",
            shards.len(),
            report::sweep_text(&v, &summary),
            out.display(),
            file_names(&written)
        )),
    }
}

struct OptimizeJob<'a> {
    v: &'a VariationStudy,
    plan: &'a CasePlan,
}

impl WithBackend for OptimizeJob<'_> {
    type Output = Result<Optimum, ridegen_analysis::variation::optimize::OptimizeError>;
    fn run<B: Backend + Sync>(self, backend: B) -> Self::Output {
        optimize(self.v, self.plan, &backend, &TerminalProgress::new())
    }
}

/// `ridegen optimize`.
pub fn optimize_command(
    args: &VariationArgs,
    confirm_seconds: Option<f64>,
    confirm_rate: Option<f64>,
    seed: Option<u64>,
) -> Result<(), Reported> {
    let (v, plan, out) = load(args)?;
    // The confirmation runs as the study's `time_domain:` says, unless a flag says otherwise.
    use ridegen_analysis::study::time_domain::TimeDomain;
    let td = v.study.time_domain.as_ref();
    let confirm_seconds = confirm_seconds
        .or(td.map(|t| t.duration_s))
        .unwrap_or(TimeDomain::DEFAULT_DURATION_S);
    let confirm_rate = confirm_rate
        .or(td.map(|t| t.rate_hz))
        .unwrap_or(TimeDomain::DEFAULT_RATE_HZ);
    let seed = seed.or(td.map(|t| t.seed)).unwrap_or(1);
    if !(confirm_seconds >= 0.0 && confirm_seconds.is_finite()) {
        return Err(fail(format!(
            "--confirm-seconds must be 0 or positive, got {}",
            ridegen_analysis::number::echo(confirm_seconds)
        )));
    }
    // Everything the time-domain check will need is validated before the optimisation runs.
    if confirm_seconds > 0.0 {
        let o = &v.study.outputs[v.objective.output];
        let request = [ridegen_analysis::response::OutputRequest {
            index: o.index,
            weighting: o.weighting,
        }];
        ridegen_analysis::simulate::check_rate(&request, confirm_rate)
            .map_err(|e| fail(format!("--confirm-rate: {e}")))?;
    }
    let started = std::time::Instant::now();
    let dispatched = with_threads(args.threads, || {
        let (result, kind) = dispatch(&v.study, args.interpreted, OptimizeJob { v: &v, plan: &plan })?;
        let check = match (&result, confirm_seconds > 0.0) {
            (Ok(o), true) => Some(confirm_in_time_domain(
                &v,
                o,
                confirm_seconds,
                confirm_rate,
                seed,
                &TerminalProgress::new(),
            )),
            _ => None,
        };
        Ok::<_, String>(((result, kind), check))
    })?;
    let ((result, kind), check) = dispatched.map_err(fail)?;
    let o = result.map_err(|e| fail(format!("{}: {e}", args.study.display())))?;
    // The optimum is written even when its time-domain confirmation fails: the search's result
    // is not lost to a failure after it.
    let (check, confirmation_error) = match check.transpose() {
        Ok(c) => (c, None),
        Err(e) => (None, Some(e)),
    };
    let backend = kind.to_string();
    std::fs::create_dir_all(&out).map_err(|e| fail(format!("{}: {e}", out.display())))?;
    let json = report::optimize_json(&v, &o, check.as_ref(), &backend);
    let md = report::optimize_markdown(&v, &o, check.as_ref(), &backend);
    let (jp, mp) = (out.join("optimize.json"), out.join("optimize.md"));
    report::write_json(&jp, &json).map_err(|e| fail(format!("{}: {e}", jp.display())))?;
    ridegen_analysis::output::write_atomic(&mp, md.as_bytes())
        .map_err(|e| fail(format!("{}: {e}", mp.display())))?;
    if let Some(e) = confirmation_error {
        return Err(fail(format!(
            "the time-domain confirmation failed: {e} (the optimum is written, unconfirmed, to {} and {})",
            jp.display(),
            mp.display()
        )));
    }
    let evaluations: usize = o.starts.iter().map(|s| s.evaluations).sum();
    match args.format {
        Format::Json => emit(&format!("{}\n", json::pretty(&json))),
        _ => emit(&format!(
            "{md}\n{evaluations} evaluations in {:.2} s; written to {}: optimize.json, optimize.md\n",
            started.elapsed().as_secs_f64(),
            out.display()
        )),
    }
}

struct FiniteDifferenceJob<'a> {
    v: &'a VariationStudy,
    plan: &'a CasePlan,
    names: &'a [String],
    step: f64,
}

impl WithBackend for FiniteDifferenceJob<'_> {
    type Output = Result<(Vec<f64>, f64), ridegen_analysis::variation::engine::EvalError>;
    fn run<B: Backend + Sync>(self, mut backend: B) -> Self::Output {
        let mut work = Workspace::default();
        let base = evaluate(self.plan, &self.v.study, &mut backend, &[], &mut work)?.objective;
        Ok((
            sensitivity::finite_difference(self.v, self.plan, &mut backend, self.names, self.step)?,
            base,
        ))
    }
}

/// `ridegen sensitivity`.
pub fn sensitivity_command(args: &VariationArgs, step: f64) -> Result<(), Reported> {
    let (v, plan, out) = load(args)?;
    // Below about 1e-8 the central difference is lost in f64 round-off (every difference is 0).
    if !(1e-8..0.1).contains(&step) {
        return Err(fail(format!(
            "--step is a relative step in ln p from 1e-8 (round-off) to 0.1, got {}",
            ridegen_analysis::number::echo(step)
        )));
    }
    let params = sensitivity::parameters(&v);
    let names: Vec<String> = params.iter().map(|(n, _)| n.clone()).collect();
    let dispatched = with_threads(args.threads, || {
        dispatch(
            &v.study,
            args.interpreted,
            FiniteDifferenceJob {
                v: &v,
                plan: &plan,
                names: &names,
                step,
            },
        )
    })?;
    let (result, kind) = dispatched.map_err(fail)?;
    let (fd, baseline) = result.map_err(fail)?;
    let exact = sensitivity::exact(&v, &plan, &names).map_err(fail)?;
    let mut rows: Vec<ParameterSensitivity> = params
        .iter()
        .zip(exact.iter().zip(&fd))
        .map(|((n, x), (e, f))| ParameterSensitivity {
            parameter: n.clone(),
            value: *x,
            exact: *e,
            finite_difference: *f,
        })
        .collect();
    // Ranked by |exact| (by the finite difference where there is no exact value); NaN first,
    // where a reader sees it.
    let rank = |r: &ParameterSensitivity| {
        let x = r.exact.unwrap_or(r.finite_difference).abs();
        if x.is_nan() { f64::INFINITY } else { x }
    };
    rows.sort_by(|a, b| rank(b).total_cmp(&rank(a)));
    std::fs::create_dir_all(&out).map_err(|e| fail(format!("{}: {e}", out.display())))?;
    let json = report::sensitivity_json(&v, &rows, baseline);
    let (jp, cp) = (out.join("sensitivity.json"), out.join("sensitivity.csv"));
    report::write_json(&jp, &json).map_err(|e| fail(format!("{}: {e}", jp.display())))?;
    ridegen_analysis::output::write_atomic_to(&cp, |w| report::write_sensitivity_csv(&rows, w))
        .map_err(|e| fail(format!("{}: {e}", cp.display())))?;
    let mut written = vec![jp, cp];
    let o = &v.study.outputs[v.objective.output];
    let chart = SensitivityChart {
        title: format!(
            "{}: sensitivity of the {} {} of {} ({} cases)",
            v.study.name,
            v.objective.aggregate.name(),
            v.objective.quantity.name(),
            o.name,
            v.objective.cases.len()
        ),
        quantity: "∂ln J / ∂ln p (exact)".into(),
        bars: rows
            .iter()
            .filter_map(|r| r.exact.filter(|e| *e != 0.0).map(|e| (r.parameter.clone(), e)))
            .collect(),
    };
    if !chart.bars.is_empty() {
        match sensitivity_chart(&chart, &out.join("sensitivity")) {
            Ok(p) => written.extend(p),
            Err(e) => eprintln!("warning: sensitivity chart not written: {e}"),
        }
    }
    match args.format {
        Format::Json => {
            check_finite(&rows)?;
            emit(&format!("{}\n", json::pretty(&json)))
        }
        _ => {
            let mut s = report::sensitivity_text(&v, &rows, baseline, step, &kind.to_string());
            let _ = writeln!(
                s,
                "\nlargest |exact − finite difference|: {}\nwritten to {}: {}",
                ridegen_analysis::number::Eng::new(json.max_abs_difference_exact_vs_finite_difference),
                out.display(),
                file_names(&written)
            );
            emit(&s)?;
            check_finite(&rows)
        }
    }
}

/// A NaN exact value, finite difference or difference fails the check, after the report is
/// written (it says NaN where it is).
fn check_finite(rows: &[ParameterSensitivity]) -> Result<(), Reported> {
    let bad: Vec<&str> = rows
        .iter()
        .filter(|r| !r.finite_difference.is_finite() || r.exact.is_some_and(|e| !e.is_finite()))
        .map(|r| r.parameter.as_str())
        .collect();
    if bad.is_empty() {
        return Ok(());
    }
    Err(fail(format!(
        "the sensitivity of {} is not a finite number (exact or finite difference): the check fails",
        bad.join(", ")
    )))
}
