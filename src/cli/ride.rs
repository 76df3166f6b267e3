//! The ride-comfort commands: `response`, `simulate`, `weighting`, `study`.

use super::{Format, ModelArgs, Reported, emit, fail, prepare};
use ridegen::runtime::road::RoadProfile;
use ridegen::runtime::weighting::Weighting;
use ridegen_analysis::cases::{self, TrackOption, Tracks};
use ridegen_analysis::interpreted::InterpretedModel;
use ridegen_analysis::output;
use ridegen_analysis::response::{self, LogGrid, OutputRequest, RideResponse};
use ridegen_analysis::simulate::{self, SimulationSettings};
use ridegen_analysis::study;
use ridegen_analysis::two_track;
use ridegen_cli::plot::{self, Figure, Legend, Panel, Series, Stroke};
use ridegen_cli::progress::TerminalProgress;
use ridegen_cli::report::json::pretty;
use ridegen_cli::report::ride::{self as report, totals_text, tracks_json, tracks_text};
use ridegen_model_spec::derive::Derivation;
use ridegen_model_spec::suggest::did_you_mean;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Options shared by `response` and `simulate`.
#[derive(clap::Args, Debug)]
pub struct RoadArgs {
    /// The road: `iso8608:A` … `iso8608:H`, or `gd0=VALUE[,w=W][,n0=N0][,nmin=NMIN][,nmax=NMAX]`
    /// (Gd(n0) in m³, spatial frequencies in cycle/m; its r.m.s. elevation over the band at most
    /// 10 m).
    #[arg(long, allow_hyphen_values = true)]
    pub road: String,
    /// Speed, km/h.
    #[arg(long, allow_hyphen_values = true)]
    pub speed: f64,
    /// Weighting of an output, `OUTPUT=Wk|Wd|Wf|Wc|We|Wj|none` (default: Wk for vertical,
    /// Wd for fore-aft accelerations, none otherwise). Repeatable.
    #[arg(long = "weighting", value_name = "OUTPUT=W")]
    pub weighting: Vec<String>,
    /// A model with contacts off the centre line runs on two wheel tracks: how they are
    /// related, `isotropic` (default: an isotropic surface, Dodds and Robson 1973) or
    /// `identical` (both tracks one profile).
    #[arg(long)]
    pub coherence: Option<String>,
    /// Distance between the two wheel tracks, m (default: the mean lateral distance between the
    /// model's left and right contacts).
    #[arg(long = "track-width", allow_hyphen_values = true)]
    pub track_width: Option<f64>,
}

/// The two-track road of a model whose contacts are off the centre line (`None` for a
/// pitch-plane model, which runs on one track; the flags are then an error), and the lines
/// it places the contacts on (a contact on the centre line is an error).
fn tracks(
    derivation: &Derivation,
    params: &ridegen_model_spec::spec::ParameterSet,
    coherence: Option<&str>,
    track_width: Option<f64>,
) -> Result<Option<Tracks>, Reported> {
    let tracks =
        Tracks::choose(&derivation.model, coherence, track_width).map_err(|(which, e)| match which {
            TrackOption::Coherence => fail(format!("--coherence: {e}")),
            TrackOption::TrackWidth => fail(format!("--track-width: {e}")),
        })?;
    cases::Lines::new(&derivation.model, params, tracks.as_ref()).map_err(fail)?;
    Ok(tracks)
}

/// The warning every run that reports an output zero by structure prints (stderr).
pub(crate) fn zero_by_structure_warning(output: &str, tracks: Option<&Tracks>) -> String {
    let input = tracks.map_or_else(|| "one road track".to_string(), Tracks::describe);
    format!(
        "warning: output '{output}' is zero by structure on {input}: the tracks' contributions cancel at every frequency, so its values are round-off, not a response (choose another coherence, e.g. isotropic)"
    )
}

fn parse_road(text: &str) -> Result<RoadProfile, Reported> {
    RoadProfile::parse(text).map_err(|e| fail(format!("--road {text}: {e}")))
}

fn parse_speed(kmh: f64) -> Result<f64, Reported> {
    response::speed_mps(kmh)
        .map_err(|e| fail(format!("--speed {}: {e}", ridegen_analysis::number::echo(kmh))))
}

/// The outputs to evaluate with their weightings (defaults, then `--weighting` overrides).
fn requests(model: &InterpretedModel, overrides: &[String]) -> Result<Vec<OutputRequest>, Reported> {
    let mut reqs = response::default_requests(model);
    let names: Vec<&str> = model.derivation.outputs.iter().map(|o| o.name.as_str()).collect();
    for item in overrides {
        let (name, w) = item.split_once('=').ok_or_else(|| {
            fail(format!(
                "--weighting {item}: expected OUTPUT=W, e.g. driver_seat_vertical=Wk"
            ))
        })?;
        let (name, w) = (name.trim(), w.trim());
        let Some(index) = names.iter().position(|n| *n == name) else {
            let hint = did_you_mean(name, names.iter().copied())
                .map(|s| format!(" — did you mean '{s}'?"))
                .unwrap_or_default();
            return Err(fail(format!("--weighting {item}: unknown output '{name}'{hint}")));
        };
        reqs[index].weighting = if w.eq_ignore_ascii_case("none") {
            None
        } else {
            Some(Weighting::from_name(w).ok_or_else(|| {
                fail(format!(
                    "--weighting {item}: unknown weighting '{w}' — use Wk, Wd, Wf, Wc, We, Wj or none"
                ))
            })?)
        };
    }
    Ok(reqs)
}

#[allow(clippy::too_many_arguments)]
pub fn response(
    args: &ModelArgs,
    road: &RoadArgs,
    band: Option<&str>,
    points: usize,
    plot_path: Option<&Path>,
) -> Result<(), Reported> {
    if let Some(path) = plot_path {
        ridegen_analysis::output::check_output(path, &[&args.model])
            .map_err(|e| fail(format!("--plot: {e}")))?;
    }
    let profile = parse_road(&road.road)?;
    let v = parse_speed(road.speed)?;
    let band = match band {
        Some(b) => response::parse_band(b).map_err(|e| fail(format!("--band: {e}")))?,
        None => ridegen::runtime::metrics::Band::ISO_2631,
    };
    let grid = LogGrid::new(band, points).map_err(|e| fail(format!("--points: {e}")))?;
    response::road_band_at_speed(&profile, v, band)
        .map_err(|e| fail(format!("--speed {}: {e}", road.speed)))?;
    let at = prepare(args)?;
    let (derivation, params) = (at.derivation(), at.parameters());
    let model = at.interpreted().map_err(fail)?;
    let reqs = requests(&model, &road.weighting)?;
    // The model's run-time plan: the solver the code generator would emit for it.
    let mut backend = at.planned().map_err(fail)?;
    let two = tracks(derivation, params, road.coherence.as_deref(), road.track_width)?;
    let resp = response::ride_response_with(
        &mut backend,
        derivation,
        params,
        &reqs,
        &profile,
        v,
        &grid,
        two.as_ref(),
    )
    .map_err(fail)?;
    let totals = report::response_totals(derivation, &resp);
    for o in resp.outputs.iter().filter(|o| o.zero_by_structure) {
        eprintln!("{}", zero_by_structure_warning(&o.name, two.as_ref()));
    }
    if let Some(path) = plot_path {
        plot::write_figure_to(&response_figure(derivation, &resp, road), path).map_err(fail)?;
    }
    match args.format {
        Format::Json => {
            let v = report::response(
                road.speed,
                &road.road,
                &profile,
                &resp,
                &totals,
                tracks_json(derivation, params, two.as_ref()),
            );
            emit(&format!("{}\n", pretty(&v)))?;
        }
        _ => emit(&format!(
            "{}{}{}",
            tracks_text(two.as_ref()),
            report::response_text(derivation, &resp, road.speed, &road.road),
            totals_text(&totals)
        ))?,
    }
    Ok(())
}

/// `--output NAME ...`: keeps only the requests of the outputs named (an unknown name is an
/// error with a suggestion); none named keeps them all.
fn select_outputs(d: &Derivation, only: &[String], reqs: &mut Vec<OutputRequest>) -> Result<(), Reported> {
    if only.is_empty() {
        return Ok(());
    }
    let names: Vec<&str> = d.outputs.iter().map(|o| o.name.as_str()).collect();
    for name in only {
        if !names.contains(&name.as_str()) {
            let hint = did_you_mean(name, names.iter().copied())
                .map(|s| format!(" — did you mean '{s}'?"))
                .unwrap_or_default();
            return Err(fail(format!("--output {name}: unknown output '{name}'{hint}")));
        }
    }
    reqs.retain(|r| only.iter().any(|n| *n == names[r.index]));
    Ok(())
}

fn response_figure(d: &Derivation, r: &RideResponse, args: &RoadArgs) -> Figure {
    let f = r.grid.frequencies();
    let mut series: Vec<Series> = Vec::new();
    for (i, o) in r.outputs.iter().filter(|o| o.unit == "m/s^2").enumerate() {
        let color = plot::PALETTE[i % plot::PALETTE.len()];
        series.push(Series {
            label: o.name.clone(),
            points: f.iter().copied().zip(o.psd.iter().copied()).collect(),
            color,
            stroke: Stroke::Solid,
            width: 2,
        });
        // Beside it, the spectrum whose integral is the reported weighted r.m.s.: |W(f)|² G(f).
        if let Some(w) = o.weighting {
            series.push(Series {
                label: format!("{} ({} weighted)", o.name, w.name()),
                points: f
                    .iter()
                    .zip(&o.psd)
                    .map(|(&f, &g)| (f, w.magnitude(f).powi(2) * g))
                    .collect(),
                color,
                stroke: Stroke::Dashed,
                width: 2,
            });
        }
    }
    Figure {
        title: format!(
            "{}: acceleration PSDs at {} km/h, road {}",
            d.model.name, args.speed, args.road
        ),
        panels: vec![Panel {
            title: "wheelbase-filtered; solid unweighted, dashed ISO 2631-1 weighted".into(),
            x_label: "frequency [Hz]".into(),
            y_label: "PSD [(m/s²)²/Hz]".into(),
            x_range: (r.grid.band().lo_hz(), r.grid.band().hi_hz()),
            y_range: None,
            y_floor: plot::PSD_FLOOR,
            series,
            legend: Legend::UpperRight,
        }],
        panel_width: 900,
        height: 600,
    }
}

/// The record `simulate` is asked for.
#[derive(Debug, Clone, Copy)]
pub struct Record {
    /// Record length, s.
    pub duration: f64,
    /// Sampling and step rate, Hz.
    pub rate: f64,
    /// Seed of the road realisation.
    pub seed: u64,
    /// Lead-in, s.
    pub lead_in: f64,
}

pub fn simulate(
    args: &ModelArgs,
    road: &RoadArgs,
    record: &Record,
    only: &[String],
    out: Option<&Path>,
) -> Result<(), Reported> {
    let Record {
        duration,
        rate,
        seed,
        lead_in,
    } = *record;
    let profile = parse_road(&road.road)?;
    let v = parse_speed(road.speed)?;
    if let Some(out) = out {
        ridegen_analysis::output::check_output(out, &[&args.model])
            .map_err(|e| fail(format!("--out: {e}")))?;
    }
    // The flags first, by name (the library's words do not know them).
    if !(duration > 0.0 && duration.is_finite()) {
        return Err(fail(format!(
            "--duration: must be a positive finite number of seconds, got {}",
            ridegen_analysis::number::echo(duration)
        )));
    }
    if !(lead_in >= 0.0 && lead_in.is_finite()) {
        return Err(fail(format!(
            "--lead-in: must be a non-negative finite number of seconds, got {}",
            ridegen_analysis::number::echo(lead_in)
        )));
    }
    let at = prepare(args)?;
    let (spec, derivation, params) = (at.model(), at.derivation(), at.parameters());
    let model = at.interpreted().map_err(fail)?;
    let mut reqs = requests(&model, &road.weighting)?;
    select_outputs(derivation, only, &mut reqs)?;
    simulate::check_rate(&reqs, rate).map_err(|e| fail(format!("--rate: {e}")))?;
    let settings = SimulationSettings {
        road: profile,
        speed_mps: v,
        duration_s: duration,
        rate_hz: rate,
        seed,
        lead_in_s: lead_in,
        tracks: None,
    };
    let two = tracks(derivation, params, road.coherence.as_deref(), road.track_width)?;
    let settings = SimulationSettings {
        tracks: two,
        ..settings
    };
    let result = simulate::simulate(&model, params, &reqs, &settings, &TerminalProgress::new());
    if let Some(t) = &two {
        eprint!("{}", tracks_text(Some(t)));
    }
    let sim = result.map_err(|e| match e {
        // Name the inputs: what the user set, and the parameters of extreme magnitude, with
        // where they are declared (the likeliest causes of an overflow).
        simulate::SimulateError::NotFinite { .. } => {
            let mut causes = Vec::new();
            if !args.set.is_empty() {
                causes.push(format!("set on the command line: {}", args.set.join(", ")));
            }
            let extreme: Vec<String> = spec
                .parameters
                .iter()
                .filter(|p| {
                    !args
                        .set
                        .iter()
                        .any(|s| s.split('=').next() == Some(p.name.as_str()))
                })
                .filter(|p| {
                    let a = p.value.abs();
                    a > 1e100 || (a > 0.0 && a < 1e-100)
                })
                .map(|p| match p.pos {
                    Some(pos) => format!(
                        "{}:{}:{}: {} = {:e} (SI)",
                        args.model.display(),
                        pos.line,
                        pos.column,
                        p.name,
                        p.value
                    ),
                    None => format!("{} = {:e} (SI)", p.name, p.value),
                })
                .collect();
            if !extreme.is_empty() {
                causes.push(format!("parameters of extreme magnitude: {}", extreme.join("; ")));
            }
            causes.push(format!("road {}, --speed {}", road.road, road.speed));
            fail(format!("{e} ({})", causes.join("; ")))
        }
        // The record's length: named by the longer of its two parts.
        e @ simulate::SimulateError::TooLong { .. } => {
            let echo = ridegen_analysis::number::echo;
            if lead_in > duration {
                fail(format!("--lead-in {}: {e}", echo(lead_in)))
            } else {
                fail(format!(
                    "--duration {} (at --rate {}): {e}",
                    echo(duration),
                    echo(rate)
                ))
            }
        }
        // The road grid's spacing is speed / rate.
        e @ simulate::SimulateError::GridTooFine { .. } => {
            let echo = ridegen_analysis::number::echo;
            fail(format!(
                "--speed {} (at --rate {}): {e}",
                echo(road.speed),
                echo(rate)
            ))
        }
        e => fail(e),
    })?;
    let totals = report::simulation_totals(derivation, &sim);
    if let Some(out) = out {
        ridegen_analysis::output::write_atomic_to(out, |w| simulate::HistoryFormat::of(out).write(&sim, w))
            .map_err(|e| fail(format!("cannot write {}: {e}", out.display())))?;
    }
    match args.format {
        Format::Json => {
            let v = report::simulation(
                road.speed, &road.road, &profile, duration, rate, seed, lead_in, out, &sim, &totals,
            );
            emit(&format!("{}\n", pretty(&v)))?;
        }
        _ => emit(&format!(
            "{}{}",
            report::simulate_text(
                derivation,
                &sim,
                Some((road.speed, &road.road)),
                duration,
                rate,
                seed,
                out
            ),
            totals_text(&totals)
        ))?,
    }
    Ok(())
}

pub fn weighting(name: &str, format: Format) -> Result<(), Reported> {
    let w = Weighting::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = Weighting::ALL.iter().map(|w| w.name()).collect();
        fail(format!(
            "unknown weighting '{name}' — ISO 2631-1 defines {}",
            names.join(", ")
        ))
    })?;
    match format {
        Format::Json => emit(&format!("{}\n", pretty(&report::weighting(w))))?,
        Format::Text => emit(&report::weighting_text(w))?,
    }
    Ok(())
}

/// The file in a study's output folder that names the study and the files its run wrote.
const MANIFEST: &str = ".ridegen-study";
const MANIFEST_HEAD: &str = "ridegen study results: ";

/// Takes `out` for study `name` (the one file-safety policy, `ridegen_analysis::output`): the
/// folder's lock (a concurrent run into it refuses), and its manifest, which must be this
/// study's; every file in the folder must be one the manifest proves ridegen wrote (its
/// recorded SHA-256), unless `force`. Returns the lock and the previous manifest.
fn claim_results(
    out: &Path,
    name: &str,
    force: bool,
) -> Result<(output::Lock, Option<output::Manifest>), Reported> {
    output::check_folder(out, "--out").map_err(fail)?;
    std::fs::create_dir_all(out)
        .map_err(|e| fail(format!("--out {}: cannot create the folder: {e}", out.display())))?;
    let lock = output::lock(out, "study", &out.display().to_string()).map_err(fail)?;
    let manifest = output::Manifest::read(&out.join(MANIFEST), MANIFEST_HEAD)
        .map_err(|e| fail(format!("{}: {e}", out.join(MANIFEST).display())))?;
    if let Some(m) = manifest.as_ref().filter(|m| m.owner != name) {
        return Err(fail(format!(
            "{} holds the results of study '{}'; this is study '{name}': use another --out (nothing was written)",
            out.display(),
            output::escape_control(&m.owner)
        )));
    }
    output::claim_folder(out, manifest.as_ref(), force, "--force").map_err(|e| fail(format!("--out {e}")))?;
    Ok((lock, manifest))
}

/// `ridegen study`: the study's cases into `out` (default `results/<study name>`).
pub fn study(path: &Path, out: Option<&Path>, format: Format, force: bool) -> Result<(), Reported> {
    let spec = study::load_study(path).map_err(|e| match e {
        study::StudyError::Invalid(d) => super::report_diagnostics(&d, format),
        other => fail(other),
    })?;
    let default_out;
    let out = match out {
        Some(out) => out,
        None => {
            default_out = Path::new("results").join(&spec.name);
            &default_out
        }
    };
    let (_lock, previous) = claim_results(out, &spec.name, force)?;
    let mut results = study::run(&spec).map_err(fail)?;
    for w in ridegen_cli::report::study::zero_by_structure_warnings(&spec, &results) {
        eprintln!("{w}");
    }
    results.time_domain = study::time_domain::run(&spec, &results, &TerminalProgress::new()).map_err(fail)?;
    let written = ridegen_cli::report::study::write_all(&spec, &results, out).map_err(fail)?;
    let names: Vec<String> = written
        .iter()
        .filter_map(|p| p.file_name())
        .map(|n| n.to_string_lossy().into_owned())
        .collect();
    // Files of this study's previous run that this run did not write again are stale: remove
    // them — only those the manifest proves ridegen wrote — so the folder holds one run; then
    // record what this run wrote, with its hashes.
    if let Some(previous) = &previous {
        for (stale, _) in previous.files.iter().filter(|(n, _)| !names.contains(n)) {
            if previous.proves(out, stale) {
                let _ = std::fs::remove_file(out.join(stale));
            }
        }
    }
    output::Manifest::of(out, &spec.name, &names)
        .and_then(|m| output::write_atomic(&out.join(MANIFEST), m.render(MANIFEST_HEAD).as_bytes()))
        .map_err(|e| fail(format!("{}: {e}", out.join(MANIFEST).display())))?;
    match format {
        Format::Json => {
            let v = ridegen_cli::report::study::results_json(&spec, &results, &written);
            emit(&format!("{}\n", pretty(&v)))?;
        }
        _ => {
            let mut s = ridegen_cli::report::study::table_text(&spec, &results);
            let _ = writeln!(
                s,
                "\nwritten to {}: {}",
                out.display(),
                written
                    .iter()
                    .map(|p| p
                        .file_name()
                        .map_or_else(String::new, |n| n.to_string_lossy().into_owned()))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            emit(&s)?;
        }
    }
    Ok(())
}

/// The default job: the Table 5 study into `results/`.
pub fn default_study() -> Result<(), Reported> {
    let path = PathBuf::from("studies/table5.yaml");
    if !path.exists() {
        return Err(fail(
            "no command given and studies/table5.yaml is not in the current directory; run from the \
             ridegen repository root, or see `ridegen --help`",
        ));
    }
    study(&path, Some(Path::new("results")), Format::Text, false)
}

/// `simulate`'s road: a synthesised realisation (`--road`, `--speed`) or a given input
/// (`--road-input`).
#[derive(clap::Args, Debug)]
pub struct SimulateRoadArgs {
    /// The road: `iso8608:A` … `iso8608:H`, or `gd0=VALUE[,w=W][,n0=N0][,nmin=NMIN][,nmax=NMAX]`
    /// (Gd(n0) in m³, spatial frequencies in cycle/m; its r.m.s. elevation over the band at most
    /// 10 m). Not with --road-input.
    #[arg(
        long,
        allow_hyphen_values = true,
        required_unless_present_any = ["road_input", "road_profile"],
        conflicts_with_all = ["road_input", "road_profile"]
    )]
    pub road: Option<String>,
    /// Speed, km/h (with --road-profile: over the profile). Not with --road-input.
    #[arg(
        long,
        allow_hyphen_values = true,
        required_unless_present = "road_input",
        conflicts_with = "road_input"
    )]
    pub speed: Option<f64>,
    /// Weighting of an output, `OUTPUT=Wk|Wd|Wf|Wc|We|Wj|none` (default: Wk for vertical,
    /// Wd for fore-aft accelerations, none otherwise). Repeatable.
    #[arg(long = "weighting", value_name = "OUTPUT=W")]
    pub weighting: Vec<String>,
    /// Two wheel tracks (a model with contacts off the centre line): `isotropic` (default) or
    /// `identical`. Not with --road-input.
    #[arg(long, conflicts_with = "road_input")]
    pub coherence: Option<String>,
    /// Distance between the two wheel tracks, m (default: from the model's contacts). Not with
    /// --road-input.
    #[arg(
        long = "track-width",
        allow_hyphen_values = true,
        conflicts_with = "road_input"
    )]
    pub track_width: Option<f64>,
    /// A given road input instead of a realisation: a CSV with, per contact, the elevation
    /// `r_<contact>_m` (m) and its rate `rd_<contact>_m_per_s` (m/s), one row per sample at
    /// --rate from t = 0 (an optional `time_s` column is checked against it); the whole file
    /// is the record, without lead-in.
    #[arg(long = "road-input", value_name = "FILE.csv", conflicts_with = "road_profile")]
    pub road_input: Option<PathBuf>,
    /// A measured two-track profile instead of a realisation (a model with wheels at both
    /// sides): a CSV `distance_m,left_m,right_m`, driven at --speed; the record runs from the
    /// rear contact's arrival at its start to the front contact's arrival at its end.
    #[arg(long = "road-profile", value_name = "FILE.csv")]
    pub road_profile: Option<PathBuf>,
}

/// A located problem in a road input file: line, column (the field's 1-based number), the
/// column's name as the path.
fn csv_problem(
    file: &Path,
    line: u64,
    column: u64,
    path: &str,
    message: String,
    hint: Option<String>,
) -> ridegen_model_spec::diagnostics::Diagnostics {
    use ridegen_model_spec::diagnostics::{Diagnostic, Diagnostics, Severity};
    Diagnostics {
        items: vec![Diagnostic {
            severity: Severity::Error,
            file: file.display().to_string().into(),
            pos: ridegen_model_spec::yaml::Pos {
                line,
                column,
                byte: None,
            },
            path: path.to_string(),
            message,
            hint,
            notes: Vec::new(),
        }],
    }
}

/// The largest road input or measured profile read: 1 GiB.
const MAX_ROAD_FILE_BYTES: u64 = 1 << 30;

/// Per contact: the elevation series and the rate series.
pub type Histories = (Vec<Vec<f64>>, Vec<Vec<f64>>);

/// Why a road input file was refused.
pub enum RoadInputError {
    /// A problem at a place in the file.
    Located(ridegen_model_spec::diagnostics::Diagnostics),
    /// The file cannot be read.
    Io(String),
}

/// The largest road elevation a road-input file may give (m).
const ROAD_ELEVATION_BOUND: f64 = 1e3;
/// The largest road rate a road-input file may give (m/s).
const ROAD_RATE_BOUND: f64 = 1e6;

/// Reads a road input file for the model's `contacts` (in the model's order): the elevation
/// and rate series, or a located problem.
pub fn read_road_input(
    file: &Path,
    contacts: &[(String, f64)],
    rate: f64,
) -> Result<Histories, RoadInputError> {
    let located = |line: u64, column: u64, path: &str, message: String, hint: Option<String>| {
        Err(RoadInputError::Located(csv_problem(
            file, line, column, path, message, hint,
        )))
    };
    // The input policy: a regular file of bounded size (a FIFO is refused, never opened),
    // UTF-8 (located).
    let text = ridegen_model_spec::source::read_text(file, MAX_ROAD_FILE_BYTES).map_err(|e| {
        match e.diagnostics(&file.display().to_string()) {
            Some(d) => RoadInputError::Located(d),
            None => RoadInputError::Io(format!("--road-input: {e}")),
        }
    })?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(text.as_bytes());
    let headers = match reader.headers() {
        Ok(h) => h.clone(),
        Err(e) => {
            let message = output::escape_control(&format!("cannot read the header row: {e}"));
            return located(1, 1, "", message, None);
        }
    };
    // What each column is: time, or (contact, rate?).
    let mut expected: Vec<String> = vec!["time_s".into()];
    for (c, _) in contacts {
        expected.push(format!("r_{c}_m"));
        expected.push(format!("rd_{c}_m_per_s"));
    }
    let mut time_column = None;
    let mut columns: Vec<(usize, usize, bool)> = Vec::new(); // (field, contact, is_rate)
    for (k, name) in headers.iter().enumerate() {
        let name = name.trim();
        let col = k as u64 + 1;
        let role = if name == "time_s" {
            None
        } else if let Some(j) = contacts.iter().position(|(c, _)| name == format!("r_{c}_m")) {
            Some((j, false))
        } else if let Some(j) = contacts
            .iter()
            .position(|(c, _)| name == format!("rd_{c}_m_per_s"))
        {
            Some((j, true))
        } else {
            let hint = did_you_mean(name, expected.iter().map(String::as_str))
                .map(|s| format!("did you mean '{s}'?"))
                .unwrap_or_else(|| format!("the columns are {}", expected.join(", ")));
            let shown = output::escape_control(name);
            return located(1, col, &shown, format!("unknown column '{shown}'"), Some(hint));
        };
        let duplicate = match role {
            None => time_column.replace(k).is_some(),
            Some((j, r)) => {
                let d = columns.iter().any(|&(_, jj, rr)| jj == j && rr == r);
                columns.push((k, j, r));
                d
            }
        };
        if duplicate {
            let shown = output::escape_control(name);
            return located(1, col, &shown, format!("column '{shown}' appears twice"), None);
        }
    }
    for (j, (c, _)) in contacts.iter().enumerate() {
        for (is_rate, name, what) in [
            (
                false,
                format!("r_{c}_m"),
                "the road elevation under the contact, m",
            ),
            (true, format!("rd_{c}_m_per_s"), "its rate dr/dt, m/s"),
        ] {
            if !columns.iter().any(|&(_, jj, r)| jj == j && r == is_rate) {
                return located(
                    1,
                    0,
                    &name,
                    format!("no column '{name}' for contact {c}"),
                    Some(format!(
                        "add a column '{name}' ({what}); every contact needs r_<contact>_m and rd_<contact>_m_per_s"
                    )),
                );
            }
        }
    }
    let (mut elevation, mut velocity) = (vec![Vec::new(); contacts.len()], vec![Vec::new(); contacts.len()]);
    let dt = 1.0 / rate;
    for (i, record) in reader.records().enumerate() {
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                let line = e.position().map_or(i as u64 + 2, |p| p.line());
                // The field where the row goes wrong: one past its last for a short row, the
                // first extra one for a long row.
                let column = match e.kind() {
                    csv::ErrorKind::UnequalLengths {
                        expected_len, len, ..
                    } => (*len).min(*expected_len) + 1,
                    _ => 1,
                };
                return located(
                    line,
                    column,
                    "",
                    output::escape_control(&format!("unreadable row: {e}")),
                    Some(format!(
                        "every row has one value per column ({} columns)",
                        headers.len()
                    )),
                );
            }
        };
        let line = record.position().map_or(i as u64 + 2, |p| p.line());
        let value = |k: usize| -> Result<f64, RoadInputError> {
            let text = record.get(k).unwrap_or("").trim();
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(RoadInputError::Located(csv_problem(
                    file,
                    line,
                    k as u64 + 1,
                    headers.get(k).unwrap_or("").trim(),
                    format!("'{}' is not a finite number", output::escape_control(text)),
                    Some("values are numbers in SI: m for r_<contact>_m, m/s for rd_<contact>_m_per_s, s for time_s".into()),
                ))),
            }
        };
        if let Some(k) = time_column {
            let t = value(k)?;
            let want = i as f64 * dt;
            if (t - want).abs() > 1e-6 * dt.max(want.abs() * 1e-6) {
                return located(
                    line,
                    k as u64 + 1,
                    "time_s",
                    format!("time_s is {t} at sample {i}, but --rate {rate} puts sample {i} at {want} s"),
                    Some(
                        "rows are samples at --rate from t = 0; give the file's sampling rate as --rate"
                            .into(),
                    ),
                );
            }
        }
        for &(k, j, is_rate) in &columns {
            let v = value(k)?;
            // Far beyond any road, low enough that the response stays finite: a value past
            // these is a unit or column mistake, refused here rather than met as an overflow.
            let (bound, unit, what) = if is_rate {
                (ROAD_RATE_BOUND, "m/s", "road rate")
            } else {
                (ROAD_ELEVATION_BOUND, "m", "road elevation")
            };
            if v.abs() > bound {
                return located(
                    line,
                    k as u64 + 1,
                    headers.get(k).unwrap_or("").trim(),
                    format!("{v:e} {unit} is not a {what}: its magnitude is over {bound:e} {unit}"),
                    Some("values are in SI: m for r_<contact>_m, m/s for rd_<contact>_m_per_s".into()),
                );
            }
            if is_rate {
                velocity[j].push(v);
            } else {
                elevation[j].push(v);
            }
        }
    }
    if elevation.first().is_none_or(Vec::is_empty) {
        return located(
            2,
            0,
            "",
            "the road input has no samples (only a header row)".into(),
            None,
        );
    }
    Ok((elevation, velocity))
}

/// `simulate --road-input`: the model on a given road input.
pub fn simulate_on_input(
    args: &ModelArgs,
    weighting: &[String],
    input: &Path,
    rate: f64,
    only: &[String],
    out: Option<&Path>,
) -> Result<(), Reported> {
    if let Some(out) = out {
        ridegen_analysis::output::check_output(out, &[&args.model, input])
            .map_err(|e| fail(format!("--out: {e}")))?;
    }
    let at = prepare(args)?;
    let (derivation, params) = (at.derivation(), at.parameters());
    let model = at.interpreted().map_err(fail)?;
    let mut reqs = requests(&model, weighting)?;
    select_outputs(derivation, only, &mut reqs)?;
    simulate::check_rate(&reqs, rate).map_err(|e| fail(format!("--rate: {e}")))?;
    let contacts = response::contact_offsets(&derivation.model, params).map_err(fail)?;
    let (elevation, velocity) = read_road_input(input, &contacts, rate).map_err(|e| match e {
        RoadInputError::Located(d) => super::report_diagnostics(&d, args.format),
        RoadInputError::Io(message) => super::fail_in(input, message),
    })?;
    let road = simulate::RoadInput::from_histories(contacts, elevation, velocity, rate)
        .map_err(|e| super::fail_in(input, format!("--road-input {}: {e}", input.display())))?;
    report_on_input(args, derivation, &model, &reqs, &road, input, rate, out)
}

/// `simulate --road-profile`: the model driven at `speed_kmh` over a measured two-track
/// profile (`distance_m,left_m,right_m`), the record from the rear contact's arrival at its
/// start to the front contact's arrival at its end.
pub fn simulate_on_profile(
    args: &ModelArgs,
    weighting: &[String],
    profile: &Path,
    speed_kmh: f64,
    rate: f64,
    only: &[String],
    out: Option<&Path>,
) -> Result<(), Reported> {
    if let Some(out) = out {
        ridegen_analysis::output::check_output(out, &[&args.model, profile])
            .map_err(|e| fail(format!("--out: {e}")))?;
    }
    let v = parse_speed(speed_kmh)?;
    let at = prepare(args)?;
    let (derivation, params) = (at.derivation(), at.parameters());
    let model = at.interpreted().map_err(fail)?;
    let mut reqs = requests(&model, weighting)?;
    select_outputs(derivation, only, &mut reqs)?;
    simulate::check_rate(&reqs, rate).map_err(|e| fail(format!("--rate: {e}")))?;
    if !cases::has_two_tracks(&derivation.model) {
        return Err(fail(format!(
            "--road-profile {}: every contact of this model is on the centre line (a pitch-plane model); a two-track profile needs wheels at both sides",
            profile.display()
        )));
    }
    // The input policy: a regular file of bounded size, UTF-8 (located), columns by name.
    let file = profile.display().to_string();
    let text = ridegen_model_spec::source::read_text(profile, MAX_ROAD_FILE_BYTES).map_err(|e| {
        match e.diagnostics(&file) {
            Some(d) => super::report_diagnostics(&d, args.format),
            None => super::fail_in(profile, format!("--road-profile: {e}")),
        }
    })?;
    let tracks = two_track::MeasuredTracks::parse_csv_located(&text).map_err(|p| {
        super::report_diagnostics(
            &csv_problem(profile, p.line, p.column, "", p.message, p.hint),
            args.format,
        )
    })?;
    let road = two_track::measured_road_input(&model, params, &tracks, v, rate)
        .map_err(|e| super::fail_in(profile, format!("--road-profile {}: {e}", profile.display())))?;
    report_on_input(args, derivation, &model, &reqs, &road, profile, rate, out)
}

/// Simulates on a given road input (`input` names it in the report) and reports.
#[allow(clippy::too_many_arguments)]
fn report_on_input(
    args: &ModelArgs,
    derivation: &Derivation,
    model: &InterpretedModel,
    reqs: &[OutputRequest],
    road: &simulate::RoadInput,
    input: &Path,
    rate: f64,
    out: Option<&Path>,
) -> Result<(), Reported> {
    let sim = simulate::simulate_on_with(model, reqs, road, &TerminalProgress::new())
        .map_err(|e| fail(format!("{e} (on the road input {})", input.display())))?;
    if let Some(out) = out {
        ridegen_analysis::output::write_atomic_to(out, |w| simulate::HistoryFormat::of(out).write(&sim, w))
            .map_err(|e| fail(format!("cannot write {}: {e}", out.display())))?;
    }
    let totals = report::simulation_totals(derivation, &sim);
    let samples = road.record_len();
    let duration = samples as f64 / rate;
    match args.format {
        Format::Json => {
            let input_text = input.display().to_string();
            let v = report::simulation_on_input(&input_text, samples, rate, out, &sim, &totals);
            emit(&format!("{}\n", pretty(&v)))?;
        }
        _ => {
            let text = report::simulate_text(derivation, &sim, None, duration, rate, 0, out);
            // The first line names the input instead of a realisation.
            let rest = text.split_once('\n').map_or("", |(_, r)| r);
            emit(&format!(
                "model: {} — given road input {}: {samples} samples at {rate} Hz ({duration} s)\n{rest}{}",
                derivation.model.name,
                input.display(),
                totals_text(&totals)
            ))?;
        }
    }
    Ok(())
}
