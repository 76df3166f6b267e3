//! The JSON contracts: every JSON document ridegen prints or writes, as a type.
//!
//! Field names, their order and their meaning are a stable contract for scripts (README.md,
//! `docs/variation.md`); the doc comment of each field is its documentation. The types borrow
//! from the results they describe and are serialised with `serde_json` (pretty-printed by
//! [`pretty`]). Numbers follow `serde_json`: shortest round-trip form, and `null` for a value
//! that is not finite (NaN or infinite).
//!
//! An object keyed by names (coordinates, outputs, variables, cases) is a [`Named`] map, in
//! the declared order.

use indexmap::IndexMap;
use serde::Serialize;

/// An object keyed by names, in insertion order (a repeated name keeps its first place and
/// takes the last value).
pub type Named<K, V> = IndexMap<K, V>;

/// `value` as pretty-printed JSON (two-space indent), without a trailing newline.
pub fn pretty<T: Serialize + ?Sized>(value: &T) -> String {
    serde_json::to_string_pretty(value).unwrap_or_else(|_| "null".into())
}

/// `pairs` as a [`Named`] map.
pub fn named<K: std::hash::Hash + Eq, V>(pairs: impl IntoIterator<Item = (K, V)>) -> Named<K, V> {
    let mut map = IndexMap::new();
    for (k, v) in pairs {
        map.insert(k, v);
    }
    map
}

// ---------------------------------------------------------------------------------------------
// Errors

/// A failure with `--format json`: printed on stdout, exit status 1.
#[derive(Debug, Serialize)]
pub struct Failure<'a> {
    /// Always `false`.
    pub ok: bool,
    /// Every problem found, in the order found.
    pub diagnostics: Vec<Diagnostic<'a>>,
}

/// One located problem.
#[derive(Debug, Serialize)]
pub struct Diagnostic<'a> {
    /// `"error"` or `"warning"`.
    pub severity: &'static str,
    /// The file as the user named it (or `<inline>`).
    pub file: &'a str,
    /// 1-based line; 0 when unknown.
    pub line: u64,
    /// 1-based column; 0 when unknown.
    pub column: u64,
    /// Key path in the document, e.g. `bodies.trailer.mass`.
    pub path: &'a str,
    /// What is wrong.
    pub message: &'a str,
    /// How to fix it, when known (else `null`).
    pub hint: Option<&'a str>,
    /// Other places in the same file that explain it (e.g. the declaration of a parameter
    /// used with the wrong unit); empty when there are none.
    pub notes: Vec<Note<'a>>,
}

/// A secondary location of a diagnostic, in its file.
#[derive(Debug, Serialize)]
pub struct Note<'a> {
    /// 1-based line.
    pub line: u64,
    /// 1-based column.
    pub column: u64,
    /// What is there.
    pub message: &'a str,
}

/// A failure with `--format json` that has no place in a file (a command-line value, an I/O
/// failure, an evaluation): the same shape as [`Failure`], one diagnostic.
#[derive(Debug, Serialize)]
pub struct UnlocatedFailure<'a> {
    /// Always `false`.
    pub ok: bool,
    /// The one problem.
    pub diagnostics: [Unlocated<'a>; 1],
}

/// A problem without a place in a file.
#[derive(Debug, Serialize)]
pub struct Unlocated<'a> {
    /// Always `"error"`.
    pub severity: &'static str,
    /// The command's input file, if it has one.
    pub file: Option<&'a str>,
    /// Always `null`.
    pub line: Option<u64>,
    /// Always `null`.
    pub column: Option<u64>,
    /// Always `null`.
    pub path: Option<&'a str>,
    /// What is wrong (it names the flag or value).
    pub message: &'a str,
    /// Always `null`.
    pub hint: Option<&'a str>,
}

// ---------------------------------------------------------------------------------------------
// Models: check, matrices, modes, static

/// `ridegen check --format json`.
#[derive(Debug, Serialize)]
pub struct Check<'a> {
    /// Always `true` (a failed check prints a [`Failure`]).
    pub ok: bool,
    /// The model's name.
    pub model: &'a str,
    /// The independent coordinates, in declared order.
    pub coordinates: Vec<&'a str>,
    /// Coordinates eliminated by constraints.
    pub eliminated: Vec<&'a str>,
    /// The road inputs (one per tire contact).
    pub inputs: Vec<&'a str>,
    /// The outputs.
    pub outputs: Vec<&'a str>,
    /// Every parameter with its value and provenance.
    pub parameters: Vec<Parameter<'a>>,
    /// Warnings, each as the rustc-like text the terminal shows.
    pub warnings: Vec<String>,
}

/// A model parameter.
#[derive(Debug, Serialize)]
pub struct Parameter<'a> {
    /// The parameter's name.
    pub name: &'a str,
    /// Its value in SI units.
    pub value: f64,
    /// The SI unit of `value`, e.g. `kg*m^2`.
    pub unit_si: String,
    /// The unit the model file gave it in.
    pub unit: &'a str,
    /// Where the value comes from (else `null`).
    pub source: Option<&'a str>,
    /// Whether the value is assumed rather than sourced.
    pub assumed: bool,
    /// A note on the value (else `null`).
    pub note: Option<&'a str>,
}

/// `ridegen matrices --format json`: `M q'' + C q' + K q = Kq r + Cq r'` at the parameter
/// set, in SI units; rows and columns in coordinate (and input) order.
#[derive(Debug, Serialize)]
pub struct Matrices<'a> {
    /// Row and column names of M, C, K; row names of Kq, Cq.
    pub coordinates: Vec<&'a str>,
    /// Column names of Kq, Cq.
    pub inputs: Vec<&'a str>,
    /// Mass matrix, rows of numbers.
    #[serde(rename = "M")]
    pub m: Vec<Vec<f64>>,
    /// Damping matrix.
    #[serde(rename = "C")]
    pub c: Vec<Vec<f64>>,
    /// Stiffness matrix.
    #[serde(rename = "K")]
    pub k: Vec<Vec<f64>>,
    /// Road-input stiffness matrix.
    #[serde(rename = "Kq")]
    pub kq: Vec<Vec<f64>>,
    /// Road-input damping matrix.
    #[serde(rename = "Cq")]
    pub cq: Vec<Vec<f64>>,
    /// Each input's contact distance behind the front contact, m (its road delay is this over
    /// the speed); omitted where the contacts cannot be placed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub input_offsets_m: Option<Vec<f64>>,
    /// Every output as a linear map `y = Oq q + Ov q̇ + Oa q̈ + Or r + Orv ṙ`, in model order.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub outputs: Vec<OutputMap<'a>>,
}

/// One output's rows in `ridegen matrices --format json`.
#[derive(Debug, Serialize)]
pub struct OutputMap<'a> {
    /// The output's name.
    pub name: &'a str,
    /// Its SI unit.
    pub unit: &'a str,
    /// Coefficients of q (one per coordinate).
    pub displacement: &'a [f64],
    /// Coefficients of q̇.
    pub velocity: &'a [f64],
    /// Coefficients of q̈.
    pub acceleration: &'a [f64],
    /// Coefficients of r (one per input).
    pub road: &'a [f64],
    /// Coefficients of ṙ.
    pub road_rate: &'a [f64],
}

/// `ridegen matrices --symbolic --format json`: the exact entries as text, and as LaTeX.
#[derive(Debug, Serialize)]
pub struct SymbolicMatrices<'a> {
    /// Row and column names of M, C, K; row names of Kq, Cq.
    pub coordinates: Vec<&'a str>,
    /// Column names of Kq, Cq.
    pub inputs: Vec<&'a str>,
    /// The five matrices' entries as expression text (flattened into this object).
    #[serde(flatten)]
    pub text: SymbolicSet,
    /// The same entries as LaTeX.
    pub latex: SymbolicSet,
}

/// M, C, K, Kq, Cq as rows of expression strings.
#[derive(Debug, Serialize)]
pub struct SymbolicSet {
    /// Mass matrix.
    #[serde(rename = "M")]
    pub m: Vec<Vec<String>>,
    /// Damping matrix.
    #[serde(rename = "C")]
    pub c: Vec<Vec<String>>,
    /// Stiffness matrix.
    #[serde(rename = "K")]
    pub k: Vec<Vec<String>>,
    /// Road-input stiffness matrix.
    #[serde(rename = "Kq")]
    pub kq: Vec<Vec<String>>,
    /// Road-input damping matrix.
    #[serde(rename = "Cq")]
    pub cq: Vec<Vec<String>>,
}

/// `ridegen modes --format json`.
#[derive(Debug, Serialize)]
pub struct Modes<'a> {
    /// The model's name.
    pub model: &'a str,
    /// The coordinates, in declared order (the keys of every `shape`).
    pub coordinates: Vec<&'a str>,
    /// The modes, sorted by `undamped_hz`.
    pub modes: Vec<Mode<'a>>,
}

/// One mode.
#[derive(Debug, Serialize)]
pub struct Mode<'a> {
    /// Undamped natural frequency, Hz.
    pub undamped_hz: f64,
    /// Damped natural frequency from the 2N state-space eigenvalues, Hz.
    pub damped_hz: f64,
    /// Damping ratio from the same eigenvalues.
    pub damping_ratio: f64,
    /// Whether this is a rigid-body (zero-frequency) mode.
    pub rigid_body: bool,
    /// The undamped mode shape by coordinate, largest component +1.
    pub shape: Named<&'a str, f64>,
}

/// `ridegen static --format json`: static equilibrium under gravity.
#[derive(Debug, Serialize)]
pub struct Static<'a> {
    /// Total weight of the vehicle, N.
    pub total_weight_n: f64,
    /// Every tire's contact load.
    pub contacts: Vec<ContactLoad<'a>>,
    /// Static deflection by coordinate (m or rad).
    pub deflections: Named<&'a str, f64>,
    /// Every joint's static force on its second body (up and forward positive, the roll moment
    /// left side up positive; `null` for a component the joint does not constrain in the model).
    pub joints: Vec<JointLoad<'a>>,
}

/// A joint's static force on its second body.
#[derive(Debug, Serialize)]
pub struct JointLoad<'a> {
    /// The joint's name.
    pub name: &'a str,
    /// Vertical force, N, up positive.
    pub vertical_n: Option<f64>,
    /// Fore-aft force, N, forward positive.
    pub fore_aft_n: Option<f64>,
    /// Roll moment, N·m, positive raising the second body's left side; `null` unless the
    /// joint couples roll (`roll: coupled`).
    pub roll_moment_nm: Option<f64>,
}

/// A tire's static contact load.
#[derive(Debug, Serialize)]
pub struct ContactLoad<'a> {
    /// The contact (road input) name.
    pub name: &'a str,
    /// Its load, N.
    pub load_n: f64,
}

// ---------------------------------------------------------------------------------------------
// Ride: response, simulate, weighting

/// A road profile (ISO 8608 form).
#[derive(Debug, Serialize)]
pub struct Road<'a> {
    /// The road as given on the command line, e.g. `iso8608:B`.
    pub spec: &'a str,
    /// The ISO 8608 class letter of `gd_n0_m3` (else `null`).
    pub class: Option<String>,
    /// Displacement PSD at the reference spatial frequency, m³.
    pub gd_n0_m3: f64,
    /// Reference spatial frequency, cycle/m.
    pub n0_cycle_per_m: f64,
    /// Waviness (the PSD's slope exponent).
    pub waviness: f64,
    /// Lowest spatial frequency, cycle/m.
    pub n_min_cycle_per_m: f64,
    /// Highest spatial frequency, cycle/m.
    pub n_max_cycle_per_m: f64,
}

/// `ridegen response --format json`.
#[derive(Debug, Serialize)]
pub struct Response<'a> {
    /// Speed as given, km/h.
    pub speed_kmh: f64,
    /// The road.
    pub road: Road<'a>,
    /// Every output's r.m.s. values, by output name.
    pub outputs: Named<&'a str, OutputRms>,
    /// The model's vibration totals, by name (ISO 2631-1 a_v).
    pub vibration_totals: Named<&'a str, VibrationTotal<'a>>,
    /// The two wheel tracks, for a model with contacts off the centre line (absent for one
    /// track).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tracks: Option<Tracks>,
}

/// A two-track road: the tracks' distance and their coherence.
#[derive(Debug, Serialize)]
pub struct Tracks {
    /// Distance between the tracks, m: the uniform width, or with each axle's own the mean
    /// distance of the left and right contacts.
    pub track_width_m: f64,
    /// `isotropic` (Dodds and Robson 1973), `identical` or `uncorrelated`.
    pub coherence: &'static str,
    /// `axles` (every axle on its own track width, the default) or `uniform`
    /// (`--track-width`).
    pub track_width: &'static str,
}

/// An overall vibration total value `a_v = √(Σ (k a_w)²)` (ISO 2631-1:1997 6.5).
#[derive(Debug, Serialize)]
pub struct VibrationTotal<'a> {
    /// a_v, m/s².
    pub a_v: f64,
    /// The multiplying factors' set: `comfort` or `health`.
    pub factors: &'static str,
    /// Each axis (`x`, `z`, `ry`, …): its output, factor and weighted r.m.s.
    pub axes: Named<&'static str, TotalAxis<'a>>,
}

/// One axis of a vibration total.
#[derive(Debug, Serialize)]
pub struct TotalAxis<'a> {
    /// The output measuring the axis.
    pub output: &'a str,
    /// The multiplying factor (m/rad for a rotation).
    pub k: f64,
    /// The output's weighted r.m.s.
    pub a_w: f64,
}

/// The frequency-domain r.m.s. values of one output.
#[derive(Debug, Serialize)]
pub struct OutputRms {
    /// Unweighted r.m.s., in the output's unit.
    pub rms: f64,
    /// ISO 2631-1 weighted r.m.s. (equal to `rms` when the weighting is `none`).
    pub weighted_rms: f64,
    /// The weighting's name, e.g. `Wk`, or `none`.
    pub weighting: &'static str,
    /// `true` when the output is zero by structure under the road input (its tracks'
    /// contributions cancel at every frequency: a roll output of a symmetric vehicle on
    /// identical tracks), so its values are round-off; absent otherwise.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub zero_by_structure: bool,
}

/// `ridegen simulate --format json`.
#[derive(Debug, Serialize)]
pub struct Simulation<'a> {
    /// Speed as given, km/h.
    pub speed_kmh: f64,
    /// The road.
    pub road: Road<'a>,
    /// Record length, s.
    pub duration_s: f64,
    /// Sampling and time-step rate, Hz.
    pub rate_hz: f64,
    /// Seed of the road realisation.
    pub seed: u64,
    /// Lead-in simulated and discarded before the record, s.
    pub lead_in_s: f64,
    /// Harmonics of the road realisation.
    pub harmonics: usize,
    /// Whether the realisation repeats within the record.
    pub repeats: bool,
    /// The CSV file written with the time histories; `null` without `--out` or when it is a
    /// `.npy` file.
    pub csv: Option<String>,
    /// The NumPy `.npy` file written with the time histories (`--out` ending in `.npy`: a
    /// structured array with the CSV's column names as fields); `null` otherwise.
    pub npy: Option<String>,
    /// Every output's metrics, by output name.
    pub outputs: Named<&'a str, SimulatedOutput>,
    /// The model's vibration totals over the simulated outputs, by name (from the weighted
    /// histories' a_w).
    pub vibration_totals: Named<&'a str, VibrationTotal<'a>>,
    /// Elements that can leave their linear law (tires with `lift_off`), with the fraction of
    /// the record spent in the nonlinear state.
    pub nonlinear: Vec<NonlinearElement<'a>>,
}

/// An element's time outside its linear law in a simulation.
#[derive(Debug, Serialize)]
pub struct NonlinearElement<'a> {
    /// The element (an axle, for its tire).
    pub element: &'a str,
    /// The state: `airborne` (a tire), `in rebound` (an asymmetric or tabulated damper), `on the
    /// bump stop`, `on the rebound stop` (a spring's stops).
    pub state: &'static str,
    /// Fraction of the record's samples in it.
    pub fraction: f64,
}

/// `ridegen simulate --road-input FILE --format json`: a simulation on a given road input.
#[derive(Debug, Serialize)]
pub struct SimulationOnInput<'a> {
    /// The road input file as given.
    pub road_input: &'a str,
    /// Samples in the file (the record; there is no lead-in).
    pub samples: usize,
    /// Record length `samples / rate_hz`, s.
    pub duration_s: f64,
    /// Sampling and time-step rate, Hz.
    pub rate_hz: f64,
    /// The CSV file written with the time histories; `null` without `--out` or when it is a
    /// `.npy` file.
    pub csv: Option<String>,
    /// The NumPy `.npy` file written with the time histories (`--out` ending in `.npy`: a
    /// structured array with the CSV's column names as fields); `null` otherwise.
    pub npy: Option<String>,
    /// Every output's metrics, by output name.
    pub outputs: Named<&'a str, SimulatedOutput>,
    /// As in [`Simulation`].
    pub vibration_totals: Named<&'a str, VibrationTotal<'a>>,
    /// As in [`Simulation`].
    pub nonlinear: Vec<NonlinearElement<'a>>,
}

/// `ridegen fmu --format json`: the FMU written.
#[derive(Debug, Serialize)]
pub struct Fmu<'a> {
    /// The FMU file.
    pub fmu: String,
    /// `"3.0"`.
    pub fmi_version: &'static str,
    /// `"co-simulation"`.
    pub interface: &'static str,
    /// The model identifier (the shared library's name in `binaries/`).
    pub model_identifier: &'a str,
    /// The instantiation token.
    pub instantiation_token: &'a str,
    /// The platform tuple of the binary, e.g. `x86_64-linux`.
    pub platform: &'a str,
    /// The shared library packed.
    pub library: String,
    /// The default experiment's communication step, s.
    pub step_size_s: f64,
    /// Parameters (causality parameter, tunable) with their start values, SI.
    pub parameters: Named<&'a str, f64>,
    /// Inputs `r_<contact>` (m) and `rd_<contact>` (m/s), by name: their value references.
    pub inputs: Named<&'a str, u32>,
    /// Outputs by name: their value references.
    pub outputs: Named<&'a str, u32>,
}

/// The time-domain metrics of one output (of its weighted history).
#[derive(Debug, Serialize)]
pub struct SimulatedOutput {
    /// The weighting's name, e.g. `Wk`, or `none`.
    pub weighting: &'static str,
    /// Unweighted r.m.s.
    pub rms: f64,
    /// Weighted r.m.s. a_w.
    pub a_w: f64,
    /// Vibration dose value, unit·s^0.25.
    pub vdv: f64,
    /// Maximum transient vibration value (`null` when the record is shorter than its 1 s
    /// window).
    pub mtvv: Option<f64>,
    /// Crest factor.
    pub crest_factor: f64,
}

/// `ridegen weighting --format json`.
#[derive(Debug, Serialize)]
pub struct Weighting<'a> {
    /// The weighting's name, e.g. `Wk`.
    pub weighting: &'a str,
    /// |W(f)| at the nominal one-third-octave band frequencies.
    pub points: Vec<WeightingPoint>,
}

/// One point of a weighting.
#[derive(Debug, Serialize)]
pub struct WeightingPoint {
    /// Nominal band frequency, Hz.
    pub f_hz: f64,
    /// |W(f)|.
    pub magnitude: f64,
}

// ---------------------------------------------------------------------------------------------
// Studies

/// `ridegen study --format json`.
#[derive(Debug, Serialize)]
pub struct Study<'a> {
    /// The study's name.
    pub study: &'a str,
    /// The results by road-spectrum mode: `iso8608`, and `calibrated` when the study has one.
    pub modes: Named<&'static str, StudyMode<'a>>,
    /// The files written.
    pub files: Vec<String>,
    /// The time-domain comparison (`time_domain:` in the study file), linear against nonlinear.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_domain: Option<StudyTimeDomain<'a>>,
}

/// A study's time-domain comparison: every case simulated with the linear model and with the
/// nonlinear elements, on one shared road realisation.
#[derive(Debug, Serialize)]
pub struct StudyTimeDomain<'a> {
    /// Record per case, s.
    pub duration_s: f64,
    /// Rate, Hz.
    pub rate_hz: f64,
    /// Road seed.
    pub seed: u64,
    /// `all` (every tire may lift) or `model` (the elements as declared).
    pub lift_off: &'static str,
    /// `calibrated` or `iso8608`: which road spectra.
    pub roads: &'static str,
    /// One entry per road, load and speed.
    pub cases: Vec<StudyTimeDomainCase<'a>>,
}

/// One case of a [`StudyTimeDomain`].
#[derive(Debug, Serialize)]
pub struct StudyTimeDomainCase<'a> {
    /// Road name.
    pub road: &'a str,
    /// Load name.
    pub load: &'a str,
    /// Speed, km/h.
    pub speed_kmh: f64,
    /// Per output: a_w (weighted) or r.m.s., linear model.
    pub linear: Named<&'a str, f64>,
    /// Per output: the same, with the nonlinear elements.
    pub nonlinear: Named<&'a str, f64>,
    /// The nonlinear run's elements and their fractions of time in their nonlinear states.
    pub elements: Vec<NonlinearElement<'a>>,
}

/// A study's results under one road-spectrum mode.
#[derive(Debug, Serialize)]
pub struct StudyMode<'a> {
    /// The road spectra used.
    pub roads: Vec<StudyRoad<'a>>,
    /// One entry per road, load and speed, in that nesting.
    pub cases: Vec<StudyCase<'a>>,
}

/// The road spectrum of one of a study's roads.
#[derive(Debug, Serialize)]
pub struct StudyRoad<'a> {
    /// The road's name.
    pub road: &'a str,
    /// Its displacement PSD at the reference spatial frequency, m³.
    pub gd_n0_m3: f64,
}

/// One case of a study.
#[derive(Debug, Serialize)]
pub struct StudyCase<'a> {
    /// The road's name.
    pub road: &'a str,
    /// The load's name.
    pub load: &'a str,
    /// Speed, km/h.
    pub speed_kmh: f64,
    /// The study's reference value for this case (else `null`).
    pub reference: Option<f64>,
    /// Every output's r.m.s. values, by output name.
    pub outputs: Named<&'a str, OutputRms>,
    /// The model's vibration totals whose axes are all among the study's outputs: a_v (m/s²)
    /// by name.
    pub vibration_totals: Named<String, f64>,
}

// ---------------------------------------------------------------------------------------------
// Variation: sweep, merge, optimize, sensitivity

/// The objective J of a variation study.
#[derive(Debug, Serialize)]
pub struct Objective<'a> {
    /// The output it is computed from.
    pub output: &'a str,
    /// `weighted_rms` or `rms`.
    pub quantity: &'static str,
    /// How the cases are combined: `mean` or `worst`.
    pub aggregate: &'static str,
    /// The number of cases.
    pub cases: usize,
    /// Every case the objective and the constraints use, with its weight in the mean.
    pub case_weights: Vec<CaseWeight<'a>>,
}

/// One case of the objective and its weight.
#[derive(Debug, Serialize)]
pub struct CaseWeight<'a> {
    /// The road's name in the study.
    pub road: &'a str,
    /// The load's name in the study.
    pub load: &'a str,
    /// The speed (km/h).
    pub speed_kmh: f64,
    /// The weight in the mean (for `aggregate: worst` a positive weight only selects).
    pub weight: f64,
}

/// How close a sweep's variants came to one limit of a constraint.
#[derive(Debug, Serialize)]
pub struct ConstraintReach<'a> {
    /// The constraint's name.
    pub name: &'a str,
    /// What is measured.
    pub measure: &'static str,
    /// `max` or `min`.
    pub bound: &'static str,
    /// The limit.
    pub limit: f64,
    /// The unit of the limit and the value.
    pub unit: &'a str,
    /// Evaluated variants that satisfy this limit.
    pub met: usize,
    /// The best value achieved (smallest against a `max`, largest against a `min`; `null` when
    /// no variant has a finite value).
    pub best_value: Option<f64>,
    /// The variant that achieved it.
    pub best_index: Option<usize>,
}

/// A design variable.
#[derive(Debug, Serialize)]
pub struct Variable<'a> {
    /// The variable's name (the key of every `values` object).
    pub name: &'a str,
    /// Its label for people.
    pub label: &'a str,
    /// The model parameters it sets.
    pub parameters: &'a [String],
    /// Its unit.
    pub unit: &'a str,
    /// Its value in the model.
    pub baseline: f64,
}

/// `sweep.json`, and `ridegen sweep` / `ridegen merge --format json` on a whole run: the
/// summary computed from the rows of `sweep.csv`.
#[derive(Debug, Serialize)]
pub struct Sweep<'a> {
    /// The study's name.
    pub study: &'a str,
    /// The variation study's fingerprint, 16 hex digits.
    pub fingerprint: String,
    /// The sampling method (else `null`).
    pub method: Option<&'static str>,
    /// The sampling seed (else `null`).
    pub seed: Option<u64>,
    /// Variants in the design.
    pub variants: usize,
    /// Rows in the CSV.
    pub evaluated: usize,
    /// Rows whose evaluation failed.
    pub failed: usize,
    /// Rows that satisfy every constraint.
    pub feasible: usize,
    /// The design variables.
    pub variables: Vec<Variable<'a>>,
    /// The objective.
    pub objective: Objective<'a>,
    /// Every limit of every constraint: how many variants meet it and the best value achieved
    /// (what binds when no variant is feasible).
    pub constraints: Vec<ConstraintReach<'a>>,
    /// The best row (else `null`).
    pub best: Option<SweepBest<'a>>,
}

/// The best row of a sweep.
#[derive(Debug, Serialize)]
pub struct SweepBest<'a> {
    /// The variant's index in the design.
    pub index: usize,
    /// The variables' values, by name.
    pub values: Named<&'a str, f64>,
    /// The objective J.
    pub objective: f64,
    /// Whether it satisfies every constraint.
    pub feasible: bool,
    /// The total constraint violation (0 when feasible).
    pub violation: f64,
}

/// `ridegen sweep --shard K/N --format json`: what one shard wrote.
#[derive(Debug, Serialize)]
pub struct Shard {
    /// The shard's CSV file.
    pub csv: String,
    /// Variants in the shard.
    pub variants: usize,
    /// Variants evaluated by this run (the rest were resumed).
    pub evaluated_now: usize,
}

/// An evaluation of the objective and the constraints at one set of values.
#[derive(Debug, Serialize)]
pub struct Evaluation<'a> {
    /// The objective J.
    pub objective: f64,
    /// Whether every constraint is satisfied.
    pub feasible: bool,
    /// The total constraint violation (0 when feasible).
    pub violation: f64,
    /// Every constraint's measured range, by constraint name.
    pub constraints: Named<&'a str, ConstraintValue<'a>>,
    /// The objective's quantity per case, by `road/load/speed`.
    pub cases: Named<String, f64>,
}

/// A constraint's measure over the cases, with its limits.
#[derive(Debug, Serialize)]
pub struct ConstraintValue<'a> {
    /// What is measured, e.g. `rms` or `dynamic_load_coefficient`.
    pub measure: &'static str,
    /// The largest value over the cases.
    pub largest: f64,
    /// The smallest value over the cases.
    pub smallest: f64,
    /// The upper limit (else `null`).
    pub max: Option<f64>,
    /// The lower limit (else `null`).
    pub min: Option<f64>,
    /// The unit of the values and limits.
    pub unit: &'a str,
}

/// `optimize.json` and `ridegen optimize --format json`.
#[derive(Debug, Serialize)]
pub struct Optimize<'a> {
    /// The study's name.
    pub study: &'a str,
    /// The evaluation backend used.
    pub backend: &'a str,
    /// The objective.
    pub objective: Objective<'a>,
    /// The design variables.
    pub variables: Vec<Variable<'a>>,
    /// The optimiser's settings.
    pub settings: OptimizerSettings,
    /// The model's own values and their evaluation.
    pub baseline: Baseline<'a>,
    /// The best set found.
    pub best: OptimizeBest<'a>,
    /// Relative change of the objective from the baseline to the best set, % (negative:
    /// better).
    pub improvement_percent: f64,
    /// Constraints within 1 % of a limit at the best set.
    pub active_constraints: Vec<String>,
    /// Every start of the multi-start search.
    pub starts: Vec<Start<'a>>,
    /// The time-domain confirmation (else `null`).
    pub time_domain: Option<TimeDomain<'a>>,
}

/// The optimiser's settings.
#[derive(Debug, Serialize)]
pub struct OptimizerSettings {
    /// Nelder–Mead starts.
    pub starts: usize,
    /// Evaluations allowed per start.
    pub max_evaluations: usize,
    /// Convergence tolerance.
    pub tolerance: f64,
    /// Seed of the starting points.
    pub seed: u64,
}

/// The baseline of an optimisation.
#[derive(Debug, Serialize)]
pub struct Baseline<'a> {
    /// The variables' values, by name.
    pub values: Named<&'a str, f64>,
    /// Their evaluation.
    pub evaluation: Evaluation<'a>,
}

/// The best set of an optimisation.
#[derive(Debug, Serialize)]
pub struct OptimizeBest<'a> {
    /// The variables' values, by name.
    pub values: Named<&'a str, f64>,
    /// Their evaluation.
    pub evaluation: Evaluation<'a>,
    /// The index of the start that found it.
    pub start: usize,
}

/// One start of the multi-start search.
#[derive(Debug, Serialize)]
pub struct Start<'a> {
    /// The starting values, by name.
    pub start: Named<&'a str, f64>,
    /// The best values this start reached, by name.
    pub best: Named<&'a str, f64>,
    /// The objective there.
    pub objective: f64,
    /// Whether it is feasible.
    pub feasible: bool,
    /// Evaluations this start used.
    pub evaluations: usize,
    /// Whether it met the tolerance.
    pub converged: bool,
}

/// The time-domain confirmation of an optimisation.
#[derive(Debug, Serialize)]
pub struct TimeDomain<'a> {
    /// Record length, s.
    pub duration_s: f64,
    /// Sampling rate, Hz.
    pub rate_hz: f64,
    /// Seed of the road realisations.
    pub seed: u64,
    /// The study's `time_domain.lift_off` (`all`, `model`) when the records were stepped with
    /// its nonlinear elements; absent for the linear model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lift_off: Option<&'static str>,
    /// Every case of the objective.
    pub cases: Vec<TimeDomainCase<'a>>,
    /// Relative change of the case mean from the baseline to the best set, % (negative:
    /// better).
    pub improvement_percent: Domains,
}

/// One case of the time-domain confirmation.
#[derive(Debug, Serialize)]
pub struct TimeDomainCase<'a> {
    /// The case, `road/load/speed`.
    pub case: &'a str,
    /// The objective's quantity at the baseline.
    pub baseline: Domains,
    /// The objective's quantity at the best set.
    pub best: Domains,
    /// With `lift_off`: the largest fraction of the record any nonlinear element spent in its
    /// nonlinear state (a wheel airborne).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nonlinear_max: Option<BaselineBest>,
}

/// A value at the baseline and at the best set.
#[derive(Debug, Serialize)]
pub struct BaselineBest {
    /// At the baseline.
    pub baseline: f64,
    /// At the best set.
    pub best: f64,
}

/// A value computed in the frequency domain and in the time domain.
#[derive(Debug, Serialize)]
pub struct Domains {
    /// From the frequency response.
    pub frequency_domain: f64,
    /// From the simulated history.
    pub time_domain: f64,
}

/// `sensitivity.json` and `ridegen sensitivity --format json`.
#[derive(Debug, Serialize)]
pub struct Sensitivity<'a> {
    /// The study's name.
    pub study: &'a str,
    /// The objective.
    pub objective: Objective<'a>,
    /// J at the model's values.
    pub baseline_objective: f64,
    /// What is computed: `d ln J / d ln p`.
    pub quantity: &'static str,
    /// How it is computed and checked.
    pub method: &'static str,
    /// The largest |exact − finite difference| over the parameters.
    pub max_abs_difference_exact_vs_finite_difference: f64,
    /// Every parameter, ranked by |exact|.
    pub parameters: Vec<ParameterSensitivity<'a>>,
}

/// The sensitivity of J to one parameter.
#[derive(Debug, Serialize)]
pub struct ParameterSensitivity<'a> {
    /// The parameter's name.
    pub parameter: &'a str,
    /// Its value, SI.
    pub value: f64,
    /// `d ln J / d ln p`, exact (`null`: not derived — a parameter that moves wheels across
    /// an isotropic road surface, whose coherence it changes).
    pub exact: Option<f64>,
    /// The same by central differences in ln p.
    pub finite_difference: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_names_serialise_as_the_contract_says() {
        let s = Static {
            total_weight_n: 1.0,
            contacts: vec![ContactLoad {
                name: "front",
                load_n: f64::NAN,
            }],
            deflections: named([("z", -0.0), ("theta", 1e-7), ("z", 2.5)]),
            joints: vec![JointLoad {
                name: "pin",
                vertical_n: Some(3.0),
                fore_aft_n: None,
                roll_moment_nm: Some(-12.5),
            }],
        };
        assert_eq!(
            serde_json::to_string(&s).unwrap(),
            r#"{"total_weight_n":1.0,"contacts":[{"name":"front","load_n":null}],"deflections":{"z":2.5,"theta":1e-7},"joints":[{"name":"pin","vertical_n":3.0,"fore_aft_n":null,"roll_moment_nm":-12.5}]}"#
        );
        let m = Matrices {
            coordinates: vec!["z"],
            inputs: vec![],
            m: vec![vec![2.0]],
            c: vec![],
            k: vec![],
            kq: vec![],
            cq: vec![],
            input_offsets_m: None,
            outputs: vec![],
        };
        assert_eq!(
            serde_json::to_string(&m).unwrap(),
            r#"{"coordinates":["z"],"inputs":[],"M":[[2.0]],"C":[],"K":[],"Kq":[],"Cq":[]}"#
        );
    }
}

// ---------------------------------------------------------------------------------------------
// diff

/// `ridegen diff OLD NEW --format json`: two versions of a model compared by their
/// consequences.
#[derive(Debug, Serialize)]
pub struct Diff<'a> {
    /// The old model as given (a path or `REV:PATH`).
    pub old: &'a str,
    /// The new model as given.
    pub new: &'a str,
    /// Whether the model changed (parameters, structure or equations); `false` for a pure
    /// reformatting.
    pub changed: bool,
    /// Parameters added, removed or changed (values in SI).
    pub parameters: Vec<DiffParameter<'a>>,
    /// Names added and removed, by kind.
    pub structure: DiffStructure<'a>,
    /// Symbolic entries that changed, by row and column name.
    pub equations: Vec<DiffEquation<'a>>,
    /// Modes matched by MAC on the common coordinates; an unmatched mode has `null` on the
    /// missing side.
    pub modes: Vec<DiffMode>,
    /// Static tire contact loads.
    #[serde(rename = "static")]
    pub statics: Vec<DiffStatic<'a>>,
    /// Static deflections of the coordinates (m or rad).
    pub deflections: Vec<DiffDeflection<'a>>,
    /// The ride cases, in order.
    pub cases: Vec<&'a str>,
    /// Every common output's weighted r.m.s. in every case, worst change first.
    pub outputs: Vec<DiffOutput<'a>>,
    /// Outputs evaluated on one side only (not compared).
    pub unpaired_outputs: DiffNames<'a>,
    /// The `--fail-on` rules exceeded (empty without `--fail-on`).
    pub failed_rules: Vec<DiffViolation<'a>>,
}

/// A parameter that differs.
#[derive(Debug, Serialize)]
pub struct DiffParameter<'a> {
    /// Name.
    pub name: &'a str,
    /// `"added"`, `"removed"`, `"value"` or `"provenance"` (source or `assumed` only).
    pub change: &'static str,
    /// Old value in SI (`null` if added).
    pub old: Option<f64>,
    /// New value in SI (`null` if removed).
    pub new: Option<f64>,
    /// SI unit.
    pub unit: &'a str,
    /// `(new − old) / old` (`null` if added or removed).
    pub relative_change: Option<f64>,
    /// Old source.
    pub old_source: Option<&'a str>,
    /// New source.
    pub new_source: Option<&'a str>,
    /// Old `assumed` flag.
    pub old_assumed: Option<bool>,
    /// New `assumed` flag.
    pub new_assumed: Option<bool>,
}

/// Names only in the new (`added`) or the old (`removed`) model.
#[derive(Debug, Serialize)]
pub struct DiffNames<'a> {
    /// Only in the new model.
    pub added: &'a [String],
    /// Only in the old model.
    pub removed: &'a [String],
}

/// The structure compared by name.
#[derive(Debug, Serialize)]
pub struct DiffStructure<'a> {
    /// Whether the common coordinates come in another order.
    pub coordinates_reordered: bool,
    /// `coordinates`, `bodies`, `axles`, `springs`, `dampers`, `tires`, `joints`, `points`,
    /// `inputs`, `outputs`.
    #[serde(flatten)]
    pub groups: Named<&'static str, DiffNames<'a>>,
}

/// A symbolic entry that changed.
#[derive(Debug, Serialize)]
pub struct DiffEquation<'a> {
    /// `M`, `C`, `K`, `Kq`, `Cq`; `Y.q`, `Y.v`, `Y.a`, `Y.r`, `Y.rv` (output maps); `x` (a
    /// contact's station).
    pub matrix: &'static str,
    /// Row: a coordinate (an output for `Y.*`, an input for `x`).
    pub row: &'a str,
    /// Column: a coordinate, or an input for `Kq`, `Cq`, `Y.r`, `Y.rv`.
    pub col: &'a str,
    /// Old entry (`null` when the old model lacks the row or column).
    pub old: Option<&'a str>,
    /// New entry (`null` when the new model lacks the row or column).
    pub new: Option<&'a str>,
}

/// A mode pair.
#[derive(Debug, Serialize)]
pub struct DiffMode {
    /// Index of the old mode in `ridegen modes` (sorted by frequency).
    pub old_index: Option<usize>,
    /// Index of the new mode.
    pub new_index: Option<usize>,
    /// Old undamped natural frequency, Hz.
    pub old_hz: Option<f64>,
    /// New undamped natural frequency, Hz.
    pub new_hz: Option<f64>,
    /// `(new_hz − old_hz) / old_hz`.
    pub relative_change: Option<f64>,
    /// Old damped natural frequency, Hz.
    pub old_damped_hz: Option<f64>,
    /// New damped natural frequency, Hz.
    pub new_damped_hz: Option<f64>,
    /// Old damping ratio.
    pub old_damping_ratio: Option<f64>,
    /// New damping ratio.
    pub new_damping_ratio: Option<f64>,
    /// Modal assurance criterion on the common coordinates (`null` if unmatched).
    pub mac: Option<f64>,
}

/// A static contact load.
#[derive(Debug, Serialize)]
pub struct DiffStatic<'a> {
    /// Contact name.
    pub name: &'a str,
    /// Old load, N.
    pub old_n: Option<f64>,
    /// New load, N.
    pub new_n: Option<f64>,
    /// `(new_n − old_n) / old_n`.
    pub relative_change: Option<f64>,
}

/// A static deflection.
#[derive(Debug, Serialize)]
pub struct DiffDeflection<'a> {
    /// Coordinate name.
    pub name: &'a str,
    /// Old value (m or rad).
    pub old: Option<f64>,
    /// New value.
    pub new: Option<f64>,
}

/// An output's weighted r.m.s. in one case.
#[derive(Debug, Serialize)]
pub struct DiffOutput<'a> {
    /// Output name.
    pub name: &'a str,
    /// The case's label.
    pub case: &'a str,
    /// Old weighted r.m.s. (a_w), SI.
    pub old: f64,
    /// New weighted r.m.s.
    pub new: f64,
    /// `(new − old) / old`.
    pub relative_change: f64,
    /// Old r.m.s.
    pub old_rms: f64,
    /// New r.m.s.
    pub new_rms: f64,
    /// SI unit.
    pub unit: &'static str,
    /// The new value's weighting (`none` when unweighted).
    pub weighting: &'static str,
}

/// A `--fail-on` rule exceeded.
#[derive(Debug, Serialize)]
pub struct DiffViolation<'a> {
    /// The rule as written.
    pub rule: &'a str,
    /// The largest |relative change| found (`null` if infinite: an unmatched mode).
    pub worst: f64,
    /// Where.
    pub what: &'a str,
}
