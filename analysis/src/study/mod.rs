//! Study files: a model, cases (roads × loads × speeds), outputs, weighting, band, grid and
//! optional reference values, run into a report.
//!
//! A study file is YAML, read with the same located-tree reader as models
//! ([`ridegen_model_spec::reader::Reader`], so the same mistake is worded the same way); every
//! problem is reported at once as a [`Diagnostic`] with file, line, column, key path and hint. The format:
//!
//! ```yaml
//! study: table5                      # identifier
//! title: "..."                       # optional
//! description: "..."                 # optional
//! model: ../models/tractor_semitrailer.yaml   # relative to the study file
//! outputs:                           # model outputs and their ISO 2631-1 weighting
//!   driver_seat_vertical: {weighting: Wk}     # Wk | Wd | Wf | Wc | We | Wj | none
//! band: {lo_hz: 0.5, hi_hz: 80}      # integration band (default 0.5–80 Hz)
//! grid: {points: 2000}               # logarithmic grid over the band (default 2000)
//! speeds_kmh: [40, 50, 60]
//! roads:                             # name: {road: ISO 8608 description, label, note}
//!   paved: {road: "iso8608:C", label: "Paved road", note: "why this class"}
//! loads:                             # name: {set: parameter overrides, label, note}
//!   low: {label: "GVW 15 t", set: {m_s: 7790 kg, I_s: 101224 kg*m^2}}
//! reference:                         # optional: published values to compare with
//!   source: "Table 5"
//!   output: driver_seat_vertical
//!   quantity: weighted_rms           # weighted_rms | rms
//!   values:                          # road → load → one value per speed, in the output's SI unit
//!     paved: {low: [1.269, 1.346, 1.518]}
//! assumptions: ["..."]               # optional: the study's own assumptions, for the report
//! vibration_totals:                  # optional: ISO 2631-1 totals over the study's outputs, as
//!   seat: {factors: comfort, axes: {x: driver_seat_fore_aft, z: driver_seat_vertical}}  # in a model
//! time_domain:                       # optional: every case simulated linear and nonlinear
//!   duration_s: 60                   # record per case (default 60 s)
//!   rate_hz: 1000                    # default 1 kHz
//!   seed: 1                          # road realisations (default 1)
//!   lift_off: all                    # all: every tire may lift | model: as declared (default)
//! tracks:                            # optional, a model with wheels at both sides only
//!   coherence: isotropic             # isotropic (default) | identical | uncorrelated
//!   track_width: axles               # axles: each axle's own (default) | metres, one for all
//! ```

pub mod run;
pub mod time_domain;

pub use run::{StudyResults, analyse_loads, run, run_with};

use crate::front::{Override, Refusal};
use ridegen_model_spec::derive::{Derivation, derive};
use ridegen_model_spec::diagnostics::{Diagnostic, Diagnostics, Severity};
use ridegen_model_spec::reader::{Map, Reader, is_identifier, join, suggestion};
use ridegen_model_spec::spec::{LoadError, Model, ParameterSet, SetError, load_file};
use ridegen_model_spec::yaml::{Node, Pos, Value};
use ridegen_runtime::metrics::Band;
use ridegen_runtime::road::RoadProfile;
use ridegen_runtime::weighting::Weighting;
use std::fmt;
use std::path::{Path, PathBuf};

use crate::cases::{Coherence, TrackWidth, Tracks};
use crate::response::{DEFAULT_POINTS, MAX_POINTS, MIN_POINTS};

/// An output of the study.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyOutput {
    /// Output name.
    pub name: String,
    /// Index into the derivation's outputs.
    pub index: usize,
    /// SI unit.
    pub unit: &'static str,
    /// Weighting for the weighted r.m.s.
    pub weighting: Option<Weighting>,
}

/// A road of the study.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyRoad {
    /// Name (key).
    pub name: String,
    /// Label for the report.
    pub label: String,
    /// The road description as written.
    pub spec: String,
    /// The spectrum.
    pub profile: RoadProfile,
    /// Why this road.
    pub note: Option<String>,
}

/// A load case: parameter overrides.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyLoad {
    /// Name (key).
    pub name: String,
    /// Label for the report.
    pub label: String,
    /// Overrides as written (`name`, text).
    pub overrides: Vec<(String, String)>,
    /// The parameter set with the overrides applied.
    pub params: ParameterSet,
    /// Why these values.
    pub note: Option<String>,
}

/// What the reference values are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Weighted r.m.s.
    WeightedRms,
    /// Unweighted r.m.s.
    Rms,
}

impl Quantity {
    /// As written in study files.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::WeightedRms => "weighted_rms",
            Quantity::Rms => "rms",
        }
    }
}

/// Values by case: `[road][load][speed]`, `None` where not given.
pub type ReferenceTable = Vec<Vec<Vec<Option<f64>>>>;

/// Values by case and output: `[road][load][speed][output]`.
pub type CaseTable<T> = Vec<Vec<Vec<Vec<T>>>>;

/// Published values to compare with.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// Where they come from.
    pub source: String,
    /// Index into [`Study::outputs`].
    pub output: usize,
    /// What they are.
    pub quantity: Quantity,
    /// `values[road][load][speed]`, in the output's SI unit; `None` where not given.
    pub values: ReferenceTable,
}

/// A validated study.
#[derive(Debug, Clone)]
pub struct Study {
    /// Identifier.
    pub name: String,
    /// Title.
    pub title: Option<String>,
    /// Description.
    pub description: Option<String>,
    /// The study file.
    pub file: PathBuf,
    /// The model file (resolved).
    pub model_path: PathBuf,
    /// The model.
    pub model: Model,
    /// Its derivation.
    pub derivation: Derivation,
    /// Outputs.
    pub outputs: Vec<StudyOutput>,
    /// Integration band.
    pub band: Band,
    /// Grid points.
    pub points: usize,
    /// Speeds, km/h.
    pub speeds_kmh: Vec<f64>,
    /// Roads.
    pub roads: Vec<StudyRoad>,
    /// Loads.
    pub loads: Vec<StudyLoad>,
    /// Reference values.
    pub reference: Option<Reference>,
    /// The study's own assumptions.
    pub assumptions: Vec<String>,
    /// The time-domain comparison, linear against nonlinear (`time_domain:`).
    pub time_domain: Option<time_domain::TimeDomain>,
    /// The study's own ISO 2631-1 vibration totals (`vibration_totals:`, beside the model's).
    pub vibration_totals: Vec<ridegen_model_spec::spec::VibrationTotal>,
    /// The two wheel tracks of a model with contacts at both sides (`tracks:`; by default an
    /// isotropic surface under each axle's own track width, [`Tracks::default_for`]); `None`
    /// for a pitch-plane model.
    pub tracks: Option<Tracks>,
}

/// Why a study could not be loaded.
#[derive(Debug, Clone)]
pub enum StudyError {
    /// The file could not be read.
    Io {
        /// File.
        file: String,
        /// OS message.
        message: String,
    },
    /// Problems in the study file (or in the model it names), all of them.
    Invalid(Diagnostics),
}

impl fmt::Display for StudyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StudyError::Io { file, message } => write!(f, "cannot read '{file}': {message}"),
            StudyError::Invalid(d) => write!(f, "{d}"),
        }
    }
}

impl std::error::Error for StudyError {}

const TOP_KEYS: &[&str] = &[
    "study",
    "title",
    "description",
    "model",
    "outputs",
    "band",
    "grid",
    "speeds_kmh",
    "roads",
    "loads",
    "reference",
    "assumptions",
    "time_domain",
    "vibration_totals",
    "tracks",
    // Parameter variation (read by `crate::variation::spec`; a plain study ignores them).
    "variables",
    "sampling",
    "objective",
    "constraints",
    "optimizer",
];

/// Reads and validates a study file; the model path in it is relative to the file.
pub fn load_study(path: &Path) -> Result<Study, StudyError> {
    let source = read_source(path)?;
    load_study_str(&source, path)
}

/// Validates study text as if read from `path` (which locates the model and names the file in
/// diagnostics). The variation sections, if any, are not read (see
/// [`load_variation_str`](crate::variation::spec::load_variation_str)).
pub fn load_study_str(source: &str, path: &Path) -> Result<Study, StudyError> {
    let file = path.display().to_string();
    let mut r = Reader::new(&file, source);
    let study = r.parse().and_then(|root| {
        let top = read_top(&mut r, &root)?;
        read_base(&mut r, &top, path).into_study(path)
    });
    finish(r, study)
}

pub(crate) fn read_source(path: &Path) -> Result<String, StudyError> {
    let file = path.display().to_string();
    ridegen_model_spec::source::read_source(path).map_err(|e| match e.diagnostics(&file) {
        Some(d) => StudyError::Invalid(d),
        None => StudyError::Io {
            file,
            message: e.to_string(),
        },
    })
}

/// The reader's verdict: `value` if nothing was reported, else every problem.
pub(crate) fn finish<T>(r: Reader, value: Option<T>) -> Result<T, StudyError> {
    finish_with_warnings(r, value).map(|(v, _)| v)
}

/// As [`finish`], keeping the warnings of a study that has no error.
pub(crate) fn finish_with_warnings<T>(
    r: Reader,
    value: Option<T>,
) -> Result<(T, Vec<Diagnostic>), StudyError> {
    let file = r.file().clone();
    let has_errors = r.has_errors();
    let mut diagnostics = r.finish();
    match value {
        Some(v) if !has_errors => Ok((v, diagnostics.items)),
        _ => {
            if diagnostics.items.is_empty() {
                // Unreachable in practice (every None has reported); keep the error located.
                diagnostics.items.push(Diagnostic {
                    severity: Severity::Error,
                    file,
                    pos: Pos::default(),
                    path: String::new(),
                    message: "the study is incomplete".into(),
                    hint: None,
                    notes: Vec::new(),
                });
            }
            Err(StudyError::Invalid(diagnostics))
        }
    }
}

/// The top-level mapping of a study file: known keys, and the required ones.
pub(crate) fn read_top<'n>(r: &mut Reader, root: &'n Node) -> Option<Map<'n>> {
    let top = r.mapping(root, "", TOP_KEYS, &[])?;
    for (key, hint) in [
        ("study", "name the study, e.g. `study: table5`"),
        ("model", "the model file, relative to the study file"),
        (
            "outputs",
            "the outputs to evaluate, e.g. `driver_seat_vertical: {weighting: Wk}`",
        ),
        ("speeds_kmh", "e.g. `speeds_kmh: [40, 50, 60]`"),
        ("roads", "e.g. `paved: {road: \"iso8608:C\"}`"),
        ("loads", "e.g. `nominal: {set: {}}`"),
    ] {
        r.require(&top, key, Some(hint));
    }
    Some(top)
}

/// Whether a node declares nothing: an empty mapping or an empty value.
pub(crate) fn lists_nothing(node: &Node) -> bool {
    match &node.value {
        Value::Null => true,
        Value::Map(entries) => entries.is_empty(),
        _ => false,
    }
}

/// The keys of a mapping node as written (none if it is not a mapping).
fn keys_of(node: Option<&Node>) -> Vec<String> {
    match node.map(|n| &n.value) {
        Some(Value::Map(entries)) => entries.iter().map(|(k, _)| k.name.clone()).collect(),
        _ => Vec::new(),
    }
}

/// The base part of a study file as read: whatever is valid, plus the names it declares. The
/// variation sections are read against it in the same pass, so a study with problems in both
/// parts reports them all; a name that was declared but rejected is not reported again where
/// it is used.
pub(crate) struct Base {
    pub(crate) name: Option<String>,
    pub(crate) title: Option<String>,
    pub(crate) description: Option<String>,
    pub(crate) model: Option<(PathBuf, Model, Derivation)>,
    pub(crate) outputs: Vec<StudyOutput>,
    pub(crate) band: Band,
    pub(crate) points: usize,
    pub(crate) speeds_kmh: Vec<f64>,
    pub(crate) roads: Vec<StudyRoad>,
    pub(crate) loads: Vec<StudyLoad>,
    pub(crate) reference: Option<Reference>,
    pub(crate) assumptions: Vec<String>,
    pub(crate) time_domain: Option<time_domain::TimeDomain>,
    pub(crate) vibration_totals: Vec<ridegen_model_spec::spec::VibrationTotal>,
    pub(crate) tracks: Option<Tracks>,
    /// Names under `outputs:`, `roads:` and `loads:` as written, accepted or not.
    pub(crate) declared_outputs: Vec<String>,
    pub(crate) declared_roads: Vec<String>,
    pub(crate) declared_loads: Vec<String>,
    /// Whether every speed was accepted.
    pub(crate) speeds_ok: bool,
}

impl Base {
    /// The model, if it loaded and derived.
    pub(crate) fn model(&self) -> Option<&Model> {
        self.model.as_ref().map(|(_, m, _)| m)
    }

    /// The model's derivation, if it loaded and derived.
    pub(crate) fn derivation(&self) -> Option<&Derivation> {
        self.model.as_ref().map(|(_, _, d)| d)
    }

    /// The study, if its name and model are known (the caller checks that nothing else was
    /// reported).
    pub(crate) fn into_study(self, path: &Path) -> Option<Study> {
        let (Some(name), Some((model_path, model, derivation))) = (self.name, self.model) else {
            return None;
        };
        Some(Study {
            name,
            title: self.title,
            description: self.description,
            file: path.to_path_buf(),
            model_path,
            model,
            derivation,
            outputs: self.outputs,
            band: self.band,
            points: self.points,
            speeds_kmh: self.speeds_kmh,
            roads: self.roads,
            loads: self.loads,
            reference: self.reference,
            assumptions: self.assumptions,
            time_domain: self.time_domain,
            vibration_totals: self.vibration_totals,
            tracks: self.tracks,
        })
    }
}

/// Reads the base part of a study (everything but the variation sections).
pub(crate) fn read_base(r: &mut Reader, top: &Map, path: &Path) -> Base {
    let name = top.get("study").and_then(|n| {
        let s = r.string(n, "study")?;
        if is_identifier(&s) {
            Some(s)
        } else {
            r.error(
                n.pos,
                "study",
                format!("'{s}' is not an identifier"),
                Some("use letters, digits and _".into()),
            );
            None
        }
    });
    let title = top.get("title").and_then(|n| r.string(n, "title"));
    let description = top.get("description").and_then(|n| r.string(n, "description"));

    // The model.
    let mut model: Option<(PathBuf, Model, Derivation)> = None;
    if let Some(node) = top.get("model")
        && let Some(rel) = r.string(node, "model")
    {
        let dir = path.parent().unwrap_or(Path::new(""));
        let model_path = dir.join(&rel);
        match load_file(&model_path) {
            Ok(m) => match derive(&m) {
                Ok(d) => model = Some((model_path, m, d)),
                Err(d) => r.extend(d.items),
            },
            Err(LoadError::Invalid(d)) => r.extend(d.items),
            Err(LoadError::Io { message, .. }) => r.error(
                node.pos,
                "model",
                format!("cannot read the model '{}': {message}", model_path.display()),
                Some("the path is relative to the study file".into()),
            ),
        }
    }

    let outputs = match (&model, top.get("outputs")) {
        (Some((_, _, d)), Some(node)) => read_outputs(r, d, node),
        _ => Vec::new(),
    };

    let mut band = Band::ISO_2631;
    if let Some(node) = top.get("band")
        && let Some(fields) = r.mapping(node, "band", &["lo_hz", "hi_hz"], &[])
    {
        let lo = fields
            .get("lo_hz")
            .and_then(|n| r.positive(n, "band.lo_hz", "Hz"));
        let hi = fields
            .get("hi_hz")
            .and_then(|n| r.positive(n, "band.hi_hz", "Hz"));
        match crate::response::band(lo.unwrap_or(band.lo_hz()), hi.unwrap_or(band.hi_hz())) {
            Ok(b) => band = b,
            Err(e) => r.error(
                node.pos,
                "band",
                e.to_string(),
                Some("e.g. {lo_hz: 0.5, hi_hz: 80}".into()),
            ),
        }
    }

    let mut points = DEFAULT_POINTS;
    if let Some(node) = top.get("grid")
        && let Some(fields) = r.mapping(node, "grid", &["points"], &[])
        && let Some(n) = fields.get("points")
        && let Some(v) = r.count(n, "grid.points", MIN_POINTS..=MAX_POINTS)
    {
        points = v;
    }

    let mut speeds_kmh = Vec::new();
    let mut speed_pos = Vec::new();
    let mut speeds_ok = true;
    if let Some(node) = top.get("speeds_kmh") {
        match r.list(node, "speeds_kmh", "speeds (km/h)") {
            Some(items) => {
                for (i, item) in items.iter().enumerate() {
                    match r.positive(item, &format!("speeds_kmh[{i}]"), "the speed (km/h)") {
                        Some(v) => {
                            speeds_kmh.push(v);
                            speed_pos.push(item.pos);
                        }
                        None => speeds_ok = false,
                    }
                }
            }
            None => speeds_ok = false,
        }
    }

    let roads = top.get("roads").map_or_else(Vec::new, |n| read_roads(r, n));
    // A speed at which a road's spatial band maps entirely outside the analysis band would
    // give silent zeros.
    for (i, (&v, &pos)) in speeds_kmh.iter().zip(&speed_pos).enumerate() {
        for road in &roads {
            if let Err(e) = crate::response::road_band_at_speed(&road.profile, v / 3.6, band) {
                r.error(
                    pos,
                    &format!("speeds_kmh[{i}]"),
                    format!("road '{}': {e}", road.name),
                    Some("choose a speed (or band, or the road's n_min/n_max) at which the road excites the band".into()),
                );
            }
        }
    }
    let loads = match (&model, top.get("loads")) {
        (Some((_, _, d)), Some(n)) => read_loads(r, d, n),
        _ => Vec::new(),
    };

    let reference = match top.get("reference") {
        Some(node) if !outputs.is_empty() => {
            read_reference(r, node, &outputs, &roads, &loads, speeds_kmh.len())
        }
        _ => None,
    };

    let mut assumptions = Vec::new();
    if let Some(node) = top.get("assumptions")
        && let Some(items) = r.seq(node, "assumptions", "assumptions")
    {
        for (i, item) in items.iter().enumerate() {
            if let Some(s) = r.string(item, &format!("assumptions[{i}]")) {
                assumptions.push(s);
            }
        }
    }

    let time_domain = match (top.get("time_domain"), &model) {
        (Some(node), Some((_, m, d))) => read_time_domain(r, node, m, d, &outputs),
        _ => None,
    };

    if let (Some(td), Some(node), Some((_, _, d))) = (&time_domain, top.get("time_domain"), &model) {
        check_record(
            r,
            node,
            td,
            d.inputs.len(),
            outputs.len(),
            &roads,
            &speeds_kmh,
            &speed_pos,
        );
    }

    let vibration_totals = match (top.get("vibration_totals"), &model) {
        (Some(node), Some((_, m, _))) => read_totals(r, node, m, &outputs),
        _ => Vec::new(),
    };

    let tracks = match &model {
        Some((_, m, _)) => read_tracks(r, top.get("tracks"), m),
        None => None,
    };
    // Every road must be one the tracks can carry, said at the road.
    if let (Some(t), Some(node)) = (&tracks, top.get("roads")) {
        for road in &roads {
            if let Err(e) = t.check_road(road.profile.waviness) {
                let pos = match &node.value {
                    Value::Map(entries) => entries
                        .iter()
                        .find(|(k, _)| k.name == road.name)
                        .map_or(node.pos, |(k, _)| k.pos),
                    _ => node.pos,
                };
                r.error(
                    pos,
                    &format!("roads.{}", road.name),
                    e,
                    Some("or run the study on `tracks: {coherence: identical}`".into()),
                );
            }
        }
    }

    Base {
        time_domain,
        vibration_totals,
        tracks,
        name,
        title,
        description,
        model,
        outputs,
        band,
        points,
        speeds_kmh,
        roads,
        loads,
        reference,
        assumptions,
        declared_outputs: keys_of(top.get("outputs")),
        declared_roads: keys_of(top.get("roads")),
        declared_loads: keys_of(top.get("loads")),
        speeds_ok,
    }
}

/// `tracks: {coherence: isotropic|identical|uncorrelated, track_width: axles|METRES}` — the
/// two wheel tracks of a model with contacts at both sides (default: isotropic, each axle's
/// own track width); an error on a pitch-plane model, which runs on one track.
fn read_tracks(r: &mut Reader, node: Option<&Node>, model: &Model) -> Option<Tracks> {
    let default = Tracks::default_for(model);
    let Some(node) = node else {
        return default;
    };
    let Some(mut tracks) = default else {
        r.error(
            node.pos,
            "tracks",
            "every contact of this model is on the centre line, so it runs on one track (a pitch-plane model)",
            Some("remove `tracks:`, or place the wheels at their sides (a beam axle, or `y` on the axle)".into()),
        );
        return None;
    };
    let fields = r.mapping(node, "tracks", &["coherence", "track_width"], &[])?;
    if let Some(c) = fields.get("coherence") {
        let options: Vec<(&str, Coherence)> = Coherence::ALL.iter().map(|c| (c.name(), *c)).collect();
        tracks.coherence = r.choose(c, "tracks.coherence", "coherence", &options)?;
    }
    if let Some(w) = fields.get("track_width") {
        if matches!(&w.value, Value::Str(s) if s == "axles") {
            tracks.width = TrackWidth::PerAxle;
        } else {
            let b = r.positive(w, "tracks.track_width", "the track width (m), or `axles`")?;
            tracks.width = TrackWidth::Uniform(b);
        }
    }
    Some(tracks)
}

/// `vibration_totals:` of a study, as a model's (the model-spec reader), whose axes must be
/// among the study's outputs and whose names must not repeat the model's.
fn read_totals(
    r: &mut Reader,
    node: &Node,
    model: &Model,
    outputs: &[StudyOutput],
) -> Vec<ridegen_model_spec::spec::VibrationTotal> {
    let totals = ridegen_model_spec::spec::read_vibration_totals(r, node, model, &[]);
    let mut kept = Vec::new();
    for t in totals {
        let path = format!("vibration_totals.{}", t.name);
        if let Some(m) = model.vibration_totals.iter().find(|m| m.name == t.name) {
            r.error(
                t.pos,
                &path,
                format!(
                    "the model declares a vibration total '{}' already (line {})",
                    t.name, m.pos.line
                ),
                Some("give the study's total another name".into()),
            );
            continue;
        }
        let missing: Vec<&str> = t
            .axes
            .iter()
            .map(|&(_, o)| model.outputs[o].name.as_str())
            .filter(|name| !outputs.iter().any(|s| s.name == *name))
            .collect();
        if !missing.is_empty() {
            r.error(
                t.pos,
                &path,
                format!(
                    "its axes read outputs the study does not evaluate: {}",
                    missing.join(", ")
                ),
                Some("add them under `outputs:` with their weighting".into()),
            );
            continue;
        }
        kept.push(t);
    }
    kept
}

/// The time-domain comparison's record, checked when the study is read (where the study file
/// can say where the problem is, and in the study's own words — its keys, not `simulate`'s
/// flags): a record beyond the simulation's memory cap is an error at
/// `time_domain.duration_s`, a speed at which a road's band aliases at `time_domain.rate_hz` an
/// error at that speed.
#[allow(clippy::too_many_arguments)]
fn check_record(
    r: &mut Reader,
    node: &Node,
    td: &time_domain::TimeDomain,
    contacts: usize,
    outputs: usize,
    roads: &[StudyRoad],
    speeds_kmh: &[f64],
    speed_pos: &[Pos],
) {
    use crate::simulate::{DEFAULT_LEAD_IN_S, MAX_VALUES, held_values};
    let field = |name: &str| match &node.value {
        Value::Map(entries) => entries
            .iter()
            .find(|(k, _)| k.name == name)
            .map_or(node.pos, |(_, v)| v.pos),
        _ => node.pos,
    };
    let rate = td.rate_hz;
    let lead = (DEFAULT_LEAD_IN_S * rate).round();
    let record = (td.duration_s * rate).round().max(1.0);
    if held_values(contacts, outputs, lead, record) > MAX_VALUES {
        r.error(
            field("duration_s"),
            "time_domain.duration_s",
            format!(
                "a time-domain record of {} s at {rate} Hz is {:.0} samples with the {DEFAULT_LEAD_IN_S} s lead-in, more than a simulation's memory cap of {MAX_VALUES:.0e} values holds",
                td.duration_s,
                lead + record
            ),
            Some("shorten time_domain.duration_s or lower time_domain.rate_hz".into()),
        );
    }
    for (i, (&v, &pos)) in speeds_kmh.iter().zip(speed_pos).enumerate() {
        for road in roads {
            let road_hz = road.profile.n_max * v / 3.6;
            if road_hz > rate / 2.0 {
                r.error(
                    pos,
                    &format!("speeds_kmh[{i}]"),
                    format!(
                        "road '{}': at {v} km/h the road's spatial band reaches {road_hz:.4e} Hz, above the Nyquist frequency {:.4e} Hz of time_domain.rate_hz {rate} Hz: the sampled road input of the time-domain comparison would alias",
                        road.name,
                        rate / 2.0
                    ),
                    Some(format!(
                        "lower the speed, raise time_domain.rate_hz above {:.4e} Hz, or lower the road's nmax",
                        2.0 * road_hz
                    )),
                );
            }
        }
    }
}

/// `time_domain: {duration_s?, rate_hz?, seed?, lift_off?}`.
fn read_time_domain(
    r: &mut Reader,
    node: &Node,
    model: &Model,
    d: &Derivation,
    outputs: &[StudyOutput],
) -> Option<time_domain::TimeDomain> {
    use time_domain::{LiftOff, TimeDomain};
    let f = r.mapping(
        node,
        "time_domain",
        &["duration_s", "rate_hz", "seed", "lift_off"],
        &[],
    )?;
    // Every field is read before any is given up on, so all their problems come in one run.
    let duration_s = match f.get("duration_s") {
        Some(n) => r.positive(n, "time_domain.duration_s", "the record length (s)"),
        None => Some(TimeDomain::DEFAULT_DURATION_S),
    };
    let rate_hz = match f.get("rate_hz") {
        Some(n) => r.positive(n, "time_domain.rate_hz", "the rate (Hz)"),
        None => Some(TimeDomain::DEFAULT_RATE_HZ),
    };
    let seed = match f.get("seed") {
        Some(n) => r.seed(n, "time_domain.seed"),
        None => Some(1),
    };
    let lift_off = match f.get("lift_off") {
        Some(n) => r.choose(
            n,
            "time_domain.lift_off",
            "lift_off mode",
            &[("all", LiftOff::All), ("model", LiftOff::Model)],
        ),
        None => Some(LiftOff::Model),
    };
    let (duration_s, rate_hz, seed, lift_off) = (duration_s, rate_hz?, seed, lift_off);
    let requests: Vec<crate::response::OutputRequest> = outputs
        .iter()
        .map(|o| crate::response::OutputRequest {
            index: o.index,
            weighting: o.weighting,
        })
        .collect();
    if let Err(e) = crate::simulate::check_rate(&requests, rate_hz) {
        let pos = f.get("rate_hz").map_or(node.pos, |n| n.pos);
        r.error(
            pos,
            "time_domain.rate_hz",
            e.to_string(),
            Some("raise the rate".into()),
        );
        return None;
    }
    let (Some(duration_s), Some(seed), Some(lift_off)) = (duration_s, seed, lift_off) else {
        return None;
    };
    let derivation = match lift_off {
        LiftOff::Model => d.clone(),
        LiftOff::All => {
            let mut m = model.clone();
            for a in &mut m.axles {
                a.tire.lift_off = true;
            }
            match derive(&m) {
                Ok(d) => d,
                Err(e) => {
                    r.extend(e.items);
                    return None;
                }
            }
        }
    };
    if derivation.nonlinear.is_empty() {
        r.warn(
            node.pos,
            "time_domain",
            "the model has no nonlinear elements: the linear and the nonlinear runs are the same",
            Some("write `lift_off: all` to let every tire leave the road".into()),
        );
    }
    Some(TimeDomain {
        duration_s,
        rate_hz,
        seed,
        lift_off,
        derivation,
    })
}

fn read_outputs(r: &mut Reader, d: &Derivation, node: &Node) -> Vec<StudyOutput> {
    let Some(entries) = r.entries(node, "outputs") else {
        return Vec::new();
    };
    if entries.is_empty() {
        r.error(
            node.pos,
            "outputs",
            "no outputs listed",
            Some("name at least one model output".into()),
        );
    }
    let names: Vec<&str> = d.outputs.iter().map(|o| o.name.as_str()).collect();
    let mut out = Vec::new();
    for (key, value) in entries.iter() {
        let path = join("outputs", &key.name);
        let Some(index) = names.iter().position(|n| *n == key.name) else {
            let hint = suggestion(&key.name, names.iter().copied())
                .or_else(|| Some(format!("the model's outputs: {}", names.join(", "))));
            r.error(
                key.pos,
                &path,
                format!("unknown output '{}' (not in the model)", key.name),
                hint,
            );
            continue;
        };
        let map = &d.outputs[index];
        let mut weighting = crate::response::default_weighting(map.kind);
        if !matches!(value.value, Value::Null)
            && let Some(fields) = r.mapping(value, &path, &["weighting"], &[])
            && let Some(w) = fields.get("weighting")
            && let Some(text) = r.string(w, &join(&path, "weighting"))
        {
            if text.eq_ignore_ascii_case("none") {
                weighting = None;
            } else if let Some(parsed) = Weighting::from_name(&text) {
                weighting = Some(parsed);
            } else {
                let all = ["Wk", "Wd", "Wf", "Wc", "We", "Wj", "none"];
                r.unknown(w.pos, &join(&path, "weighting"), "weighting", &text, &all);
            }
        }
        out.push(StudyOutput {
            name: key.name.clone(),
            index,
            unit: map.unit,
            weighting,
        });
    }
    out
}

fn read_roads(r: &mut Reader, node: &Node) -> Vec<StudyRoad> {
    let entries = r.named(node, "roads", "road");
    if lists_nothing(node) {
        r.error(node.pos, "roads", "no roads listed", None);
    }
    let mut out = Vec::new();
    for (key, value) in entries {
        let path = join("roads", &key.name);
        let Some(fields) = r.mapping(value, &path, &["road", "label", "note"], &[]) else {
            continue;
        };
        let label = fields
            .get("label")
            .and_then(|n| r.string(n, &join(&path, "label")));
        let note = fields.get("note").and_then(|n| r.string(n, &join(&path, "note")));
        let Some(spec_node) = r.require(
            &fields,
            "road",
            Some("e.g. road: \"iso8608:B\" or \"gd0=1e-4,w=2\""),
        ) else {
            continue;
        };
        let Some(spec) = r.string(spec_node, &join(&path, "road")) else {
            continue;
        };
        match RoadProfile::parse(&spec) {
            Ok(profile) => out.push(StudyRoad {
                label: label.unwrap_or_else(|| key.name.clone()),
                name: key.name.clone(),
                spec,
                profile,
                note,
            }),
            Err(e) => r.error(spec_node.pos, &join(&path, "road"), e.to_string(), None),
        }
    }
    out
}

fn read_loads(r: &mut Reader, d: &Derivation, node: &Node) -> Vec<StudyLoad> {
    let entries = r.named(node, "loads", "load");
    if lists_nothing(node) {
        r.error(
            node.pos,
            "loads",
            "no loads listed",
            Some("a load with no overrides is `nominal: {set: {}}`".into()),
        );
    }
    let mut out = Vec::new();
    for (key, value) in entries {
        let path = join("loads", &key.name);
        let Some(fields) = r.mapping(value, &path, &["set", "label", "note"], &[]) else {
            continue;
        };
        let label = fields
            .get("label")
            .and_then(|n| r.string(n, &join(&path, "label")));
        let note = fields.get("note").and_then(|n| r.string(n, &join(&path, "note")));
        // Every override read first (each problem at its key), then applied and validated
        // through the front door, as `--set` is: a refusal is located at this load's `set:`.
        let mut overrides: Vec<(String, String)> = Vec::new();
        let mut positions = Vec::new();
        let mut ok = true;
        let set = fields.get("set");
        if let Some(set) = set {
            let set_path = join(&path, "set");
            if let Some(items) = r.entries(set, &set_path) {
                for (pk, pv) in items.iter() {
                    let p_path = join(&set_path, &pk.name);
                    let Some(text) = r.string(pv, &p_path) else {
                        ok = false;
                        continue;
                    };
                    overrides.push((pk.name.clone(), text));
                    positions.push((pk.pos, pv.pos, p_path));
                }
            } else {
                ok = false;
            }
        }
        let origin = format!("load '{}'", key.name);
        let typed: Vec<Override> = overrides
            .iter()
            .map(|(name, text)| Override::text(name, text, origin.clone()))
            .collect();
        let refusal = if ok {
            crate::front::parameters_at(d, &typed)
        } else {
            Err(Refusal::Overrides(Vec::new()))
        };
        let params = match refusal {
            Ok(params) => Some(params),
            Err(Refusal::Overrides(errors)) => {
                for (i, e) in errors {
                    let (key_pos, value_pos, p_path) = &positions[i];
                    match &e {
                        SetError::Unknown { name, suggestion } => r.error(
                            *key_pos,
                            p_path,
                            format!("unknown parameter '{name}' (not in the model)"),
                            suggestion
                                .as_ref()
                                .map(|s| format!("did you mean '{s}'?"))
                                .or_else(|| Some("loads override the model's base parameters".into())),
                        ),
                        _ => r.error(*value_pos, p_path, e.to_string(), None),
                    }
                }
                None
            }
            Err(Refusal::Invalid(diags)) => {
                // Located at the load's `set:`; the model file's place is in the message.
                let (pos, at) = match set {
                    Some(set) => (set.pos, join(&path, "set")),
                    None => (value.pos, path.clone()),
                };
                for diag in diags.items {
                    let place = if diag.path.is_empty() {
                        format!("{}:{}:{}", diag.file, diag.pos.line, diag.pos.column)
                    } else {
                        format!(
                            "{}:{}:{}, {}",
                            diag.file, diag.pos.line, diag.pos.column, diag.path
                        )
                    };
                    r.error(
                        pos,
                        &at,
                        format!("{} (in the model: {place})", diag.message),
                        diag.hint,
                    );
                }
                None
            }
        };
        if let (true, Some(params)) = (ok, params) {
            out.push(StudyLoad {
                label: label.unwrap_or_else(|| key.name.clone()),
                name: key.name.clone(),
                overrides,
                params,
                note,
            });
        }
    }
    out
}

fn read_reference(
    r: &mut Reader,
    node: &Node,
    outputs: &[StudyOutput],
    roads: &[StudyRoad],
    loads: &[StudyLoad],
    speeds: usize,
) -> Option<Reference> {
    let fields = r.mapping(
        node,
        "reference",
        &["source", "output", "quantity", "values"],
        &[],
    )?;
    let source = r.require(
        &fields,
        "source",
        Some("where the values are published, e.g. \"Table 5\""),
    );
    let out_node = r.require(&fields, "output", Some("one of the study's outputs"));
    let values_node = r.require(&fields, "values", Some("road → load → one value per speed"));
    let source = r.string(source?, "reference.source")?;
    let out_node = out_node?;
    let out_name = r.string(out_node, "reference.output")?;
    let Some(output) = outputs.iter().position(|o| o.name == out_name) else {
        let hint = suggestion(&out_name, outputs.iter().map(|o| o.name.as_str()))
            .or_else(|| Some("the reference output must be listed under `outputs:`".into()));
        r.error(
            out_node.pos,
            "reference.output",
            format!("unknown output '{out_name}' (not among the study's outputs)"),
            hint,
        );
        return None;
    };
    let quantity = match fields.get("quantity") {
        None => Quantity::WeightedRms,
        Some(n) => r.choose(
            n,
            "reference.quantity",
            "quantity",
            &[("weighted_rms", Quantity::WeightedRms), ("rms", Quantity::Rms)],
        )?,
    };
    let mut values = vec![vec![vec![None; speeds]; loads.len()]; roads.len()];
    let road_entries = r.entries(values_node?, "reference.values")?;
    for (rk, rv) in road_entries.iter() {
        let rpath = join("reference.values", &rk.name);
        let Some(ri) = roads.iter().position(|x| x.name == rk.name) else {
            let hint = suggestion(&rk.name, roads.iter().map(|x| x.name.as_str()));
            r.error(
                rk.pos,
                &rpath,
                format!("unknown road '{}'", rk.name),
                hint.or(Some("roads are declared under `roads:`".into())),
            );
            continue;
        };
        let Some(load_entries) = r.entries(rv, &rpath) else {
            continue;
        };
        for (lk, lv) in load_entries.iter() {
            let lpath = join(&rpath, &lk.name);
            let Some(li) = loads.iter().position(|l| l.name == lk.name) else {
                let hint = suggestion(&lk.name, loads.iter().map(|l| l.name.as_str()));
                r.error(
                    lk.pos,
                    &lpath,
                    format!("unknown load '{}'", lk.name),
                    hint.or(Some("loads are declared under `loads:`".into())),
                );
                continue;
            };
            match &lv.value {
                Value::Seq(items) if items.len() == speeds => {
                    for (si, item) in items.iter().enumerate() {
                        values[ri][li][si] = r.positive(item, &format!("{lpath}[{si}]"), "a reference value");
                    }
                }
                Value::Seq(items) => r.error(
                    lv.pos,
                    &lpath,
                    format!("{} values for {speeds} speeds", items.len()),
                    Some("give one value per entry of `speeds_kmh`, in the same order".into()),
                ),
                other => r.error(
                    lv.pos,
                    &lpath,
                    format!("expected a list of values, found {}", other.kind_name()),
                    None,
                ),
            }
        }
    }
    Some(Reference {
        source,
        output,
        quantity,
        values,
    })
}
