//! `ridegen diff OLD NEW`: review a model change by its consequences.

use super::{Reported, emit, fail, render};
use ridegen_analysis::diff::{self, CaseSet, DiffError, Side, Version};
use ridegen_analysis::study;
use ridegen_cli::plot;
use ridegen_cli::report::diff::{self as report, Style};
use ridegen_cli::report::json::pretty;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The exit status when a `--fail-on` threshold is exceeded.
pub const EXIT_THRESHOLD: u8 = 3;

/// Output format of `diff`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum DiffFormat {
    /// Aligned plain text.
    Text,
    /// Markdown (headings, tables), to post as a pull-request comment.
    Markdown,
    /// The JSON document (README).
    Json,
}

/// The arguments of `diff`.
#[derive(clap::Args, Debug)]
pub struct DiffArgs {
    /// The old model: a file, or a git revision REV:PATH (read with `git show REV:PATH` from
    /// the current directory: PATH is relative to the repository's root, or `./` relative).
    pub old: String,
    /// The new model: a file, or a git revision REV:PATH.
    pub new: String,
    /// Compare on this study's cases (roads × loads × speeds, its outputs and grid) instead of
    /// ISO 8608 class B at 40, 60, 80 km/h.
    #[arg(long, value_name = "STUDY")]
    pub study: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = DiffFormat::Text)]
    pub format: DiffFormat,
    /// Thresholds, e.g. `modes>2%,aw>5%,static>1%`: exit status 3 when one is exceeded
    /// (modes: |Δf/f| of a matched pair, or any unmatched mode; aw: the rise of any weighted
    /// output's a_w in any case, so better comfort never fails; static: |relative change| of
    /// any contact load).
    #[arg(long = "fail-on", value_name = "RULES")]
    pub fail_on: Option<String>,
    /// Plot the first output's weighted PSD old vs new, in the case where its a_w changed
    /// most, to FILE (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

/// An error naming one side, as text on stderr and, with JSON, the error object naming that
/// side's input.
fn side_error(e: DiffError, json: bool, specs: (&str, &str)) -> Reported {
    match e {
        DiffError::Invalid {
            side,
            spec,
            mut diagnostics,
        } => {
            eprintln!("{diagnostics}");
            eprintln!(
                "error: the {} model '{spec}' is not a valid model (problems above)",
                side.name()
            );
            if json {
                for d in &mut diagnostics.items {
                    d.message = format!("{} model: {}", side.name(), d.message);
                }
                let _ = emit(&format!("{}\n", render::diagnostics_json(&diagnostics)));
            }
            Reported(ExitCode::from(1))
        }
        DiffError::Read { ref spec, .. } => {
            let message = e.to_string();
            eprintln!("error: {message}");
            if json {
                let _ = emit(&format!("{}\n", render::error_json(Some(spec), &message)));
            }
            Reported(ExitCode::from(1))
        }
        DiffError::Analysis { side, .. } => {
            let message = e.to_string();
            eprintln!("error: {message}");
            if json {
                let spec = if side == Side::Old { specs.0 } else { specs.1 };
                let _ = emit(&format!("{}\n", render::error_json(Some(spec), &message)));
            }
            Reported(ExitCode::from(1))
        }
        other => fail(other),
    }
}

pub fn diff_command(args: &DiffArgs) -> Result<(), Reported> {
    let json = args.format == DiffFormat::Json;
    let specs = (args.old.as_str(), args.new.as_str());
    let rules = match &args.fail_on {
        Some(text) => diff::parse_rules(text).map_err(|e| fail(format!("--fail-on {e}")))?,
        None => Vec::new(),
    };
    if let Some(p) = &args.plot {
        check_plot_extension(p)?;
        // Never onto a file this command reads: either side given as a file, or the study.
        let mut inputs = vec![Path::new(&args.old), Path::new(&args.new)];
        inputs.extend(args.study.as_deref());
        ridegen_analysis::output::check_output(p, &inputs).map_err(|e| fail(format!("--plot: {e}")))?;
    }
    let cases = match &args.study {
        Some(path) => {
            let s = study::load_study(path).map_err(|e| match e {
                study::StudyError::Invalid(d) => super::report_diagnostics(&d, super::Format::Text),
                other => super::fail_in(path, format!("--study: {other}")),
            })?;
            CaseSet::Study(Box::new(s))
        }
        None => CaseSet::standard(),
    };
    let old = diff::read_version(&args.old, Side::Old).map_err(|e| side_error(e, json, specs))?;
    let new = diff::read_version(&args.new, Side::New).map_err(|e| side_error(e, json, specs))?;
    for (side, v) in [(Side::Old, &old), (Side::New, &new)] {
        for w in &v.derivation().model.warnings {
            eprintln!("({} model) {w}", side.name());
        }
    }
    let comparison = diff::compare(&old, &new, &cases).map_err(|e| side_error(e, json, specs))?;
    let violations = comparison.violations(&rules);
    if let Some(path) = &args.plot {
        write_plot(&old, &new, &comparison, path)?;
    }
    match args.format {
        DiffFormat::Json => emit(&format!(
            "{}\n",
            pretty(&report::to_json(&args.old, &args.new, &comparison, &violations))
        ))?,
        DiffFormat::Text => emit(&report::render(
            &args.old,
            &args.new,
            &comparison,
            &violations,
            Style::Text,
        ))?,
        DiffFormat::Markdown => emit(&report::render(
            &args.old,
            &args.new,
            &comparison,
            &violations,
            Style::Markdown,
        ))?,
    }
    if !violations.is_empty() {
        for v in &violations {
            eprintln!(
                "diff: --fail-on {} exceeded: {} ({})",
                v.rule,
                if v.worst.is_finite() {
                    format!("{:.3} %", 100.0 * v.worst)
                } else {
                    v.worst.to_string()
                },
                v.what
            );
        }
        return Err(Reported(ExitCode::from(EXIT_THRESHOLD)));
    }
    Ok(())
}

fn check_plot_extension(p: &Path) -> Result<(), Reported> {
    match p.extension().and_then(|e| e.to_str()) {
        Some("svg" | "png") => Ok(()),
        _ => Err(fail(format!(
            "--plot {}: the file name must end in .svg or .png",
            p.display()
        ))),
    }
}

fn write_plot(old: &Version, new: &Version, c: &diff::Comparison, path: &Path) -> Result<(), Reported> {
    // The first output of the old model that both compare (the driver seat in the bundled
    // models).
    let Some(output) = old
        .derivation()
        .outputs
        .iter()
        .map(|o| o.name.as_str())
        .find(|n| c.outputs.iter().any(|o| o.name == *n))
    else {
        eprintln!("note: --plot: the two models have no output in common; nothing plotted");
        return Ok(());
    };
    let Some(case) = c.case_changed_most(output) else {
        return Ok(());
    };
    let (fo, po) = diff::weighted_psd(old, Side::Old, c, case, output).map_err(fail)?;
    let (fn_, pn) = diff::weighted_psd(new, Side::New, c, case, output).map_err(fail)?;
    let band = (c.grid.band().lo_hz(), c.grid.band().hi_hz());
    let fig = report::psd_figure(output, &c.cases[case].label, (&fo, &po), (&fn_, &pn), band);
    plot::write_figure_to(&fig, path).map_err(fail)?;
    Ok(())
}
