//! Command-line interface: argument parsing, and text / JSON / LaTeX rendering of results.
//!
//! Text output is for people (aligned tables with units); JSON output is for programs and its
//! field names are a stable contract. Exit status: 0 success, 1 the model or an input is
//! invalid (diagnostics on stderr), 2 usage errors, 3 a `diff --fail-on`
//! threshold exceeded.

mod diff;
mod fmu;
mod ride;
mod variation;

use ridegen_cli::report::model as render;

use clap::{Parser, Subcommand, ValueEnum};
use ridegen_analysis::front::{ModelAt, ModelFile, Override, Refusal};
use ridegen_analysis::study::time_domain::TimeDomain;
use ridegen_model_spec::diagnostics::Diagnostics;
use ridegen_model_spec::spec::LoadError;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

#[derive(Parser, Debug)]
#[command(
    name = "ridegen",
    version,
    about = "Vehicle ride models from YAML: exact equations of motion, modes, static loads, ride comfort",
    long_about = "Vehicle ride models from YAML: exact equations of motion, modes, static loads, ride comfort.\n\n\
                  Without a command, runs the bundled study studies/table5.yaml (the reference paper's Table 5) \
                  into results/ and prints the comparison table."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

/// The output format of every command but `matrices` and `diff`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Format {
    Text,
    Json,
}

/// `matrices`' output format: also LaTeX, the one command that can write it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum MatricesFormat {
    Text,
    Json,
    Latex,
}

/// `matrices`' arguments: [`ModelArgs`] with [`MatricesFormat`].
#[derive(clap::Args, Debug)]
struct MatricesArgs {
    /// The model file (YAML).
    model: PathBuf,
    /// Override a parameter: NAME=VALUE in SI, or with a unit (`k_1=400N/mm`). Repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = MatricesFormat::Text)]
    format: MatricesFormat,
    /// Print the exact symbolic entries instead of numbers.
    #[arg(long)]
    symbolic: bool,
}

impl MatricesArgs {
    /// The model arguments, with errors in JSON where JSON was asked for, else in text.
    fn model_args(&self) -> ModelArgs {
        ModelArgs {
            model: self.model.clone(),
            set: self.set.clone(),
            format: if self.format == MatricesFormat::Json {
                Format::Json
            } else {
                Format::Text
            },
        }
    }
}

#[derive(clap::Args, Debug)]
struct ModelArgs {
    /// The model file (YAML).
    model: PathBuf,
    /// Override a parameter: NAME=VALUE in SI, or with a unit (`k_1=400N/mm`). Repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Validate a model and derive its equations; report every problem.
    Check(ModelArgs),
    /// Print M, C, K, Kq, Cq (numeric at the parameter set, or --symbolic).
    Matrices(MatricesArgs),
    /// Natural frequencies, damped frequencies, damping ratios and mode shapes.
    Modes(ModelArgs),
    /// Static equilibrium under gravity: tire contact loads and deflections.
    Static(ModelArgs),
    /// The model's review card: modes with the coordinates that hold their energy, static tire
    /// loads, and every output's a_w on the standard ride cases (ISO 8608 class B at 40, 60 and
    /// 80 km/h). Text only; use it as a git textconv to review a model file's diff by its
    /// consequences (docs/reviewing-changes.md).
    Card(ModelArgs),
    /// Print the Rust code `ridegen::model!` generates for a model (formatted).
    Generate {
        /// The model file (YAML).
        model: PathBuf,
        /// Name of the generated type (default: the model name in UpperCamelCase).
        #[arg(long = "type")]
        type_name: Option<String>,
    },
    /// Frequency-domain ride response on a road at a speed: r.m.s. and ISO 2631-1 weighted
    /// r.m.s. of every output (wheelbase-filtered road input).
    Response {
        #[command(flatten)]
        args: ModelArgs,
        #[command(flatten)]
        road: ride::RoadArgs,
        /// Integration band LO-HI in Hz (default 0.5-80, ISO 2631-1).
        #[arg(long, value_name = "LO-HI", allow_hyphen_values = true)]
        band: Option<String>,
        /// Points of the logarithmic frequency grid.
        #[arg(long, default_value_t = ridegen_analysis::response::DEFAULT_POINTS, allow_hyphen_values = true)]
        points: usize,
        /// Also plot the acceleration PSDs to FILE (.svg or .png).
        #[arg(long, value_name = "FILE")]
        plot: Option<PathBuf>,
    },
    /// Time-domain ride simulation on a seeded random road realisation: time histories (CSV)
    /// and a_w, VDV, MTVV, crest factor.
    Simulate {
        #[command(flatten)]
        args: ModelArgs,
        #[command(flatten)]
        road: ride::SimulateRoadArgs,
        /// Record length, s [default: 60, as a study's `time_domain`] (with --road-input: the
        /// file's length; with --road-profile: the profile's).
        #[arg(
            long,
            allow_hyphen_values = true,
            conflicts_with_all = ["road_input", "road_profile"]
        )]
        duration: Option<f64>,
        /// Sampling and time-step rate, Hz, which must suit the digital weighting filters
        /// [default: 1000, as a study's `time_domain`; with --road-input required: the file's
        /// sampling rate].
        #[arg(long, allow_hyphen_values = true)]
        rate: Option<f64>,
        /// Seed of the road realisation.
        #[arg(
            long,
            default_value_t = 1,
            allow_hyphen_values = true,
            conflicts_with = "road_input"
        )]
        seed: u64,
        /// Lead-in simulated and discarded before the record, s.
        #[arg(long = "lead-in", default_value_t = ridegen_analysis::simulate::DEFAULT_LEAD_IN_S, allow_hyphen_values = true, conflicts_with = "road_input")]
        lead_in: f64,
        /// The file for the time histories (written atomically): CSV, or with a `.npy` name
        /// NumPy's binary format (a structured array, the CSV's columns as fields). Without it
        /// only the metrics are reported.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Simulate (and write) only this output; repeatable (default: every output).
        #[arg(long = "output", value_name = "OUTPUT")]
        outputs: Vec<String>,
    },
    /// Writes the model as an FMI 3.0 co-simulation FMU: tunable parameters (with units and
    /// descriptions), the road elevation and its rate at each contact as inputs, the model's
    /// outputs; inside, the ridegen-fmu library steps the simulate command's Newmark
    /// recurrence (docs/fmi.md).
    Fmu {
        #[command(flatten)]
        args: ModelArgs,
        /// The FMU file to write (.fmu, atomically).
        #[arg(long)]
        out: PathBuf,
        /// The ridegen-fmu shared library to pack (default: $RIDEGEN_FMU_LIBRARY, else
        /// libridegen_fmu.so beside the ridegen executable).
        #[arg(long, value_name = "PATH")]
        binary: Option<PathBuf>,
        /// The default experiment's communication step, s (each doStep is one Newmark step of
        /// the communication step size; any size is accepted).
        #[arg(long, default_value_t = 1e-3, allow_hyphen_values = true)]
        step: f64,
        /// The default experiment's stop time, s.
        #[arg(long = "stop-time", default_value_t = 10.0, allow_hyphen_values = true)]
        stop_time: f64,
    },
    /// |W(f)| of an ISO 2631-1 weighting (Wk, Wd, Wf, Wc, We, Wj) at the one-third-octave
    /// band frequencies.
    Weighting {
        /// The weighting's name.
        name: String,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Runs a study file (roads × loads × speeds) into a report, CSV and plots.
    Study {
        /// The study file (YAML).
        study: PathBuf,
        /// Output directory (created if needed) [default: results/<study name>, as for the
        /// variation commands].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Output format of the summary printed.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
        /// Replace files in --out that ridegen cannot prove it wrote (by default a folder
        /// holding files not in ridegen's manifest, or changed since, is refused).
        #[arg(long)]
        force: bool,
    },
    /// Evaluates a study's sampling design (grid, lhs, halton, random) in parallel, streaming
    /// every variant to sweep.csv; resumable and shardable.
    Sweep {
        #[command(flatten)]
        args: variation::VariationArgs,
        /// Continue an interrupted run in the same --out (checks it is the same run).
        #[arg(long)]
        resume: bool,
        /// Replace an earlier sweep's results in --out (after editing the study); only a
        /// sweep file ridegen wrote is replaced.
        #[arg(long, conflicts_with = "resume")]
        overwrite: bool,
        /// Run part K of N (1-based) of the design, for batch schedulers; join with `merge`.
        #[arg(long, value_name = "K/N", allow_hyphen_values = true)]
        shard: Option<String>,
    },
    /// Minimises the study's objective over its range variables subject to its constraints
    /// (multi-start bounded Nelder–Mead), then confirms the result in the time domain.
    Optimize {
        #[command(flatten)]
        args: variation::VariationArgs,
        /// Length of each time-domain confirmation record, s (0: skip the confirmation)
        /// [default: the study's `time_domain.duration_s`, else 60].
        #[arg(long = "confirm-seconds", allow_hyphen_values = true)]
        confirm_seconds: Option<f64>,
        /// Sampling rate of the confirmation, Hz [default: the study's `time_domain.rate_hz`,
        /// else 1000].
        #[arg(long = "confirm-rate", allow_hyphen_values = true)]
        confirm_rate: Option<f64>,
        /// Seed of the confirmation's road realisations [default: the study's
        /// `time_domain.seed`, else 1].
        #[arg(long = "confirm-seed", allow_hyphen_values = true)]
        confirm_seed: Option<u64>,
    },
    /// Normalised sensitivities ∂ln J/∂ln p of the objective to every model parameter (exact,
    /// checked by finite differences), ranked, with a bar chart.
    Sensitivity {
        #[command(flatten)]
        args: variation::VariationArgs,
        /// Step in ln p of the finite-difference check.
        #[arg(long, default_value_t = 1e-3, allow_hyphen_values = true)]
        step: f64,
    },
    /// Compares two versions of a model by their consequences (parameters, structure,
    /// equations, modes, statics, ride).
    ///
    /// Parameters added, removed and changed; structure by name; the changed symbolic entries
    /// of M, C, K, Kq, Cq and the output maps; modes matched by MAC, not by index; static
    /// contact loads; every output's a_w on a case set. OLD and NEW are files or git
    /// revisions REV:PATH.
    #[command(
        after_help = "Exit status: 0 compared; 1 an input (file, revision, study, rule) is invalid; 2 usage; 3 a --fail-on threshold was exceeded (the report is still printed)."
    )]
    Diff(diff::DiffArgs),
    /// Joins the shard files of a sweep (`sweep --shard K/N`) into one sweep.csv and summary.
    Merge {
        #[command(flatten)]
        args: variation::VariationArgs,
        /// The shard files (sweep.shard-K-of-N.csv), all N of them.
        #[arg(required = true, num_args = 1..)]
        shards: Vec<PathBuf>,
    },
}

/// A failure already reported to the user.
struct Reported(ExitCode);

/// Where errors go besides stderr: with `--format json` every error is also the documented
/// JSON error object on stdout, naming the command's input file.
struct ErrorSink {
    json: bool,
    file: Option<String>,
}

static ERROR_SINK: std::sync::OnceLock<ErrorSink> = std::sync::OnceLock::new();

/// The output format and input file a command was given.
fn format_and_input(command: &Option<Command>) -> (Format, Option<&std::path::Path>) {
    match command {
        None => (Format::Text, None),
        Some(Command::Check(a) | Command::Modes(a) | Command::Static(a) | Command::Card(a)) => {
            (a.format, Some(&a.model))
        }
        Some(Command::Matrices(a)) => (a.model_args().format, Some(&a.model)),
        Some(Command::Response { args, .. } | Command::Simulate { args, .. } | Command::Fmu { args, .. }) => {
            (args.format, Some(&args.model))
        }
        Some(Command::Generate { model, .. }) => (Format::Text, Some(model)),
        Some(Command::Weighting { format, .. }) => (*format, None),
        Some(Command::Diff(a)) => (
            if a.format == diff::DiffFormat::Json {
                Format::Json
            } else {
                Format::Text
            },
            None,
        ),
        Some(Command::Study { study, format, .. }) => (*format, Some(study)),
        Some(
            Command::Sweep { args, .. }
            | Command::Optimize { args, .. }
            | Command::Sensitivity { args, .. }
            | Command::Merge { args, .. },
        ) => (args.format, Some(&args.study)),
    }
}

/// Whether the raw arguments ask for JSON (for errors found before they parse).
fn json_requested(args: &[std::ffi::OsString]) -> bool {
    args.windows(2).any(|w| w[0] == "--format" && w[1] == "json") || args.iter().any(|a| a == "--format=json")
}

pub fn run() -> ExitCode {
    let argv: Vec<std::ffi::OsString> = std::env::args_os().collect();
    let cli = match Cli::try_parse_from(&argv) {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if json_requested(&argv)
                && !matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion)
            {
                let _ = e.print();
                let text = e.to_string();
                let message = text.lines().next().unwrap_or("").trim_start_matches("error: ");
                let _ = emit(&format!("{}\n", render::error_json(None, message)));
                return ExitCode::from(2);
            }
            e.exit()
        }
    };
    let (format, input) = format_and_input(&cli.command);
    let _ = ERROR_SINK.set(ErrorSink {
        json: format == Format::Json,
        file: input.map(|p| p.display().to_string()),
    });
    let result = match &cli.command {
        None => ride::default_study(),
        Some(Command::Check(a)) => check(a),
        Some(Command::Matrices(a)) => matrices(a),
        Some(Command::Modes(a)) => modes(a),
        Some(Command::Static(a)) => statics(a),
        Some(Command::Card(a)) => card(a),
        Some(Command::Generate { model, type_name }) => generate(model, type_name.as_deref()),
        Some(Command::Response {
            args,
            road,
            band,
            points,
            plot,
        }) => ride::response(args, road, band.as_deref(), *points, plot.as_deref()),
        Some(Command::Simulate {
            args,
            road,
            duration,
            rate,
            seed,
            lead_in,
            out,
            outputs,
        }) => match (&road.road_input, &road.road, road.speed, *duration) {
            (Some(input), ..) => match rate {
                Some(rate) => {
                    ride::simulate_on_input(args, &road.weighting, input, *rate, outputs, out.as_deref())
                }
                None => Err(fail(
                    "simulate --road-input needs --rate: the file's sampling rate (its rows are \
                     samples at --rate from t = 0)",
                )),
            },
            (None, None, Some(speed), _) if road.road_profile.is_some() => ride::simulate_on_profile(
                args,
                &road.weighting,
                road.road_profile.as_deref().unwrap_or(std::path::Path::new("")),
                speed,
                rate.unwrap_or(TimeDomain::DEFAULT_RATE_HZ),
                outputs,
                out.as_deref(),
            ),
            (None, Some(spec), Some(speed), duration) => ride::simulate(
                args,
                &ride::RoadArgs {
                    road: spec.clone(),
                    speed,
                    weighting: road.weighting.clone(),
                    coherence: road.coherence.clone(),
                    track_width: road.track_width,
                },
                &ride::Record {
                    duration: duration.unwrap_or(TimeDomain::DEFAULT_DURATION_S),
                    rate: rate.unwrap_or(TimeDomain::DEFAULT_RATE_HZ),
                    seed: *seed,
                    lead_in: *lead_in,
                },
                outputs,
                out.as_deref(),
            ),
            // clap requires --road and --speed without --road-input.
            _ => Err(fail(
                "simulate needs --road and --speed, or --road-input FILE.csv, or --road-profile \
                 FILE.csv with --speed",
            )),
        },
        Some(Command::Fmu {
            args,
            out,
            binary,
            step,
            stop_time,
        }) => fmu::fmu_command(
            args,
            out,
            binary.as_deref(),
            &fmu::Experiment {
                step: *step,
                stop_time: *stop_time,
            },
        ),
        Some(Command::Weighting { name, format }) => ride::weighting(name, *format),
        Some(Command::Study {
            study,
            out,
            format,
            force,
        }) => ride::study(study, out.as_deref(), *format, *force),
        Some(Command::Sweep {
            args,
            resume,
            overwrite,
            shard,
        }) => variation::sweep_command(args, *resume, *overwrite, shard.as_deref()),
        Some(Command::Optimize {
            args,
            confirm_seconds,
            confirm_rate,
            confirm_seed,
        }) => variation::optimize_command(args, *confirm_seconds, *confirm_rate, *confirm_seed),
        Some(Command::Sensitivity { args, step }) => variation::sensitivity_command(args, *step),
        Some(Command::Merge { args, shards }) => variation::merge_command(args, shards),
        Some(Command::Diff(a)) => diff::diff_command(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Reported(code)) => code,
    }
}

/// Writes to stdout; a reader that went away (`ridegen modes … | head -1`) ends the command
/// quietly instead of panicking.
fn emit(text: &str) -> Result<(), Reported> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(Reported(ExitCode::SUCCESS)),
        Err(e) => Err(fail(format!("cannot write output: {e}"))),
    }
}

fn fail(message: impl std::fmt::Display) -> Reported {
    eprintln!("error: {message}");
    if let Some(sink) = ERROR_SINK.get().filter(|s| s.json) {
        let _ = emit(&format!(
            "{}\n",
            render::error_json(sink.file.as_deref(), &message.to_string())
        ));
    }
    Reported(ExitCode::from(1))
}

/// [`fail`] for an error about one input file other than the command's own (a `--study`, a
/// `--road-profile`): the JSON error object names that file.
fn fail_in(file: &std::path::Path, message: impl std::fmt::Display) -> Reported {
    eprintln!("error: {message}");
    if ERROR_SINK.get().is_some_and(|s| s.json) {
        let file = file.display().to_string();
        let _ = emit(&format!(
            "{}\n",
            render::error_json(Some(&file), &message.to_string())
        ));
    }
    Reported(ExitCode::from(1))
}

fn report_diagnostics(d: &Diagnostics, format: Format) -> Reported {
    eprintln!("{d}");
    if format == Format::Json || ERROR_SINK.get().is_some_and(|s| s.json) {
        // Best effort: the diagnostics are on stderr already.
        let _ = emit(&format!("{}\n", render::diagnostics_json(d)));
    }
    Reported(ExitCode::from(1))
}

/// Opens a model file through the front door (load and derive once), printing its warnings.
fn open(path: &std::path::Path, format: Format) -> Result<Arc<ModelFile>, Reported> {
    let file = match ModelFile::open(path) {
        Ok(f) => f,
        Err(LoadError::Invalid(d)) => return Err(report_diagnostics(&d, format)),
        Err(e) => return Err(fail(e.to_string().trim_start_matches("error: "))),
    };
    for w in file.warnings() {
        eprintln!("{w}");
    }
    Ok(Arc::new(file))
}

/// The model at the `--set` values, through the front door's one validation: a value no
/// analysis could use is refused with located diagnostics naming the `--set` flag.
fn prepare(args: &ModelArgs) -> Result<ModelAt, Reported> {
    let file = open(&args.model, args.format)?;
    let overrides = args
        .set
        .iter()
        .map(|s| Override::assignment(s).map_err(|e| fail(format!("--set {s}: {e}"))))
        .collect::<Result<Vec<_>, _>>()?;
    file.at(&overrides).map_err(|r| match r {
        Refusal::Overrides(errors) => {
            let lines: Vec<String> = errors
                .iter()
                .map(|(i, e)| format!("--set {}: {e}", args.set[*i]))
                .collect();
            fail(lines.join("\nerror: "))
        }
        Refusal::Invalid(d) => report_diagnostics(&d, args.format),
    })
}

fn check(args: &ModelArgs) -> Result<(), Reported> {
    let at = prepare(args)?;
    let (model, derivation) = (at.model(), at.derivation());
    match args.format {
        Format::Json => emit(&format!("{}\n", render::check_json(model, derivation)))?,
        _ => emit(&render::check_text(model, derivation))?,
    }
    Ok(())
}

fn matrices(m: &MatricesArgs) -> Result<(), Reported> {
    let (args, symbolic) = (&m.model_args(), m.symbolic);
    let at = prepare(args)?;
    let (derivation, params) = (at.derivation(), at.parameters());
    if symbolic {
        if !args.set.is_empty() {
            eprintln!("note: --set has no effect with --symbolic");
        }
        match m.format {
            MatricesFormat::Text => emit(&derivation.symbolic_text())?,
            MatricesFormat::Latex => emit(&derivation.symbolic_latex())?,
            MatricesFormat::Json => emit(&format!("{}\n", render::symbolic_json(derivation)))?,
        }
        return Ok(());
    }
    let numeric = at.interpreted().map_err(fail)?;
    match m.format {
        MatricesFormat::Text => emit(&render::matrices_text(&numeric))?,
        MatricesFormat::Json => emit(&format!("{}\n", render::matrices_json(&numeric, params)))?,
        MatricesFormat::Latex => emit(&render::matrices_latex(&numeric))?,
    }
    Ok(())
}

fn modes(args: &ModelArgs) -> Result<(), Reported> {
    let at = prepare(args)?;
    let numeric = at.interpreted().map_err(fail)?;
    let modes = numeric.modes().map_err(fail)?;
    match args.format {
        Format::Json => emit(&format!("{}\n", render::modes_json(at.derivation(), &modes)))?,
        _ => emit(&render::modes_text(at.derivation(), &modes))?,
    }
    Ok(())
}

fn statics(args: &ModelArgs) -> Result<(), Reported> {
    let at = prepare(args)?;
    let numeric = at.interpreted().map_err(fail)?;
    let eq = numeric.static_equilibrium().map_err(fail)?;
    match args.format {
        Format::Json => emit(&format!("{}\n", render::static_json(&eq)))?,
        _ => emit(&render::static_text(at.derivation(), &eq))?,
    }
    Ok(())
}

fn card(args: &ModelArgs) -> Result<(), Reported> {
    if args.format == Format::Json {
        return Err(fail(
            "card is a text report; for JSON use `modes`, `static` and `response --format json`",
        ));
    }
    let at = prepare(args)?;
    let numeric = at.interpreted().map_err(fail)?;
    let modes = numeric.modes().map_err(fail)?;
    emit(&ridegen_cli::report::card::review_card(&numeric, at.parameters(), &modes).map_err(fail)?)
}

fn generate(path: &std::path::Path, type_name: Option<&str>) -> Result<(), Reported> {
    let file = open(path, Format::Text)?;
    let name = type_name.map_or_else(
        || ridegen_codegen::type_name_for(&file.model().name),
        str::to_string,
    );
    let code =
        ridegen_codegen::generate_pretty(file.derivation(), &name, &ridegen_codegen::Options::default())
            .map_err(fail)?;
    emit(&code)?;
    Ok(())
}
