//! Two versions of a model compared by their consequences (`ridegen diff OLD NEW`).
//!
//! A model change is reviewed by what it does, not by its text: the parameters that changed
//! (in SI, so a value written in another unit is no change), the structure (coordinates,
//! bodies, axles, elements, joints, outputs — by name), the symbolic entries of the equations
//! of motion that changed (by coordinate and input name, so a reordering is no change), the
//! modes matched by their shapes (MAC on the common coordinates, not by index), the static
//! contact loads and deflections, and every output's weighted r.m.s. on a set of cases.
//!
//! Nothing here evaluates anything itself: modes and statics come from
//! [`InterpretedModel`], the ride values from [`response::ride_response_with`] (what
//! `ridegen response` runs) or, for a study's cases, [`study::run_with`], both on the model's
//! run-time plan ([`Planned`](crate::planned::Planned)).

use crate::cases::Tracks;
use crate::front::{self, ModelFile, Override, Refusal};
use crate::interpreted::InterpretedModel;
use crate::response::{self, LogGrid, OutputRequest};
use crate::study::{self, Study};
use ridegen_model_spec::derive::{Derivation, SymMatrix};
use ridegen_model_spec::spec::{LoadError, Model, ParameterSet};
use ridegen_model_spec::symbolic::Expr;
use ridegen_runtime::metrics::Band;
use ridegen_runtime::road::RoadProfile;
use ridegen_runtime::weighting::Weighting;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::fmt;
use std::path::Path;
use std::sync::Arc;

/// Which of the two models.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The model before the change.
    Old,
    /// The model after the change.
    New,
}

impl Side {
    /// `"old"` or `"new"`.
    pub fn name(self) -> &'static str {
        match self {
            Side::Old => "old",
            Side::New => "new",
        }
    }
}

/// Why a comparison could not be made.
#[derive(Debug, Clone, PartialEq)]
pub enum DiffError {
    /// One side could not be read (file or git revision).
    Read {
        /// Which side.
        side: Side,
        /// The input as given.
        spec: String,
        /// What went wrong.
        message: String,
    },
    /// One side is not a valid model: its diagnostics.
    Invalid {
        /// Which side.
        side: Side,
        /// The input as given.
        spec: String,
        /// The diagnostics (every problem).
        diagnostics: ridegen_model_spec::diagnostics::Diagnostics,
    },
    /// An analysis of one side failed.
    Analysis {
        /// Which side.
        side: Side,
        /// What failed.
        message: String,
    },
    /// The case set does not apply (a study's overrides naming a parameter one model lacks).
    Cases(String),
}

impl fmt::Display for DiffError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DiffError::Read { side, spec, message } => {
                write!(f, "cannot read '{spec}' (the {} model): {message}", side.name())
            }
            DiffError::Invalid {
                side,
                spec,
                diagnostics,
            } => write!(
                f,
                "the {} model '{spec}' has errors ({} problem(s))",
                side.name(),
                diagnostics.items.len()
            ),
            DiffError::Analysis { side, message } => write!(f, "the {} model: {message}", side.name()),
            DiffError::Cases(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for DiffError {}

/// One version of a model: where it came from, and the model file through the front door
/// (derived once, its plan built once for every ride case of the comparison).
#[derive(Debug, Clone)]
pub struct Version {
    /// The input as given (a path, or `REV:PATH`).
    pub spec: String,
    /// The model file.
    pub model: Arc<ModelFile>,
}

impl Version {
    /// The derived model (which holds the model).
    pub fn derivation(&self) -> &Derivation {
        self.model.derivation()
    }
}

/// Reads a side: a path that exists is a file; otherwise `REV:PATH` is read with
/// `git show REV:PATH` from the current directory (the work tree is never touched).
pub fn read_version(spec: &str, side: Side) -> Result<Version, DiffError> {
    let read_err = |message: String| DiffError::Read {
        side,
        spec: spec.to_string(),
        message,
    };
    let path = Path::new(spec);
    let loaded = if path.exists() {
        ModelFile::open(path)
    } else if let Some((rev, file)) = spec.split_once(':')
        && !rev.is_empty()
        && !file.is_empty()
    {
        // The revision is an argument, never an option: one that starts with '-' is refused
        // here, and `--end-of-options` keeps git from reading anything after it as one
        // (`diff -- --output=victim:x q.yaml` would otherwise truncate a file).
        if rev.starts_with('-') || spec.chars().any(char::is_control) {
            return Err(read_err(format!(
                "'{rev}' is not a revision: a revision neither starts with '-' nor contains control characters"
            )));
        }
        let out = std::process::Command::new("git")
            .arg("show")
            .arg("--end-of-options")
            .arg(spec)
            .stdin(std::process::Stdio::null())
            .output()
            .map_err(|e| read_err(format!("cannot run git: {e}")))?;
        if !out.status.success() {
            let stderr = String::from_utf8_lossy(&out.stderr);
            let first = stderr
                .lines()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("git show failed")
                .trim()
                .trim_start_matches("fatal: ");
            return Err(read_err(format!(
                "not a file, and `git show {spec}` failed: {first}"
            )));
        }
        if out.stdout.len() as u64 > ridegen_model_spec::source::MAX_SOURCE_BYTES {
            return Err(read_err(format!(
                "{} bytes, more than an input may have",
                out.stdout.len()
            )));
        }
        let text = String::from_utf8(out.stdout)
            .map_err(|e| read_err(format!("the file at this revision is not UTF-8 text: {e}")))?;
        ModelFile::from_source(&text, spec)
    } else {
        return Err(read_err(
            "no such file (and not a git revision REV:PATH)".to_string(),
        ));
    };
    let model = match loaded {
        Ok(m) => m,
        Err(LoadError::Invalid(diagnostics)) => {
            return Err(DiffError::Invalid {
                side,
                spec: spec.to_string(),
                diagnostics,
            });
        }
        Err(LoadError::Io { message, .. }) => return Err(read_err(message)),
    };
    Ok(Version {
        spec: spec.to_string(),
        model: Arc::new(model),
    })
}

/// The cases the ride section is evaluated on.
#[derive(Debug, Clone)]
pub enum CaseSet {
    /// Roads × speeds at each model's own parameters, on a logarithmic grid.
    Default {
        /// `(spec, profile)` of each road.
        roads: Vec<(String, RoadProfile)>,
        /// Speeds, km/h.
        speeds_kmh: Vec<f64>,
        /// Integration band.
        band: Band,
        /// Grid points.
        points: usize,
    },
    /// A study's roads × loads × speeds, its outputs and weightings, its band and grid.
    Study(Box<Study>),
}

impl CaseSet {
    /// The standard ride cases ([`response::STANDARD_ROAD`], ISO 8608 class B, at
    /// [`response::STANDARD_SPEEDS_KMH`], 40, 60 and 80 km/h) on `ridegen response`'s default
    /// band and grid: the cases of the review cards.
    pub fn standard() -> CaseSet {
        let spec = response::STANDARD_ROAD;
        let profile = RoadProfile::parse(spec).unwrap_or_else(|_| unreachable!("a valid road class"));
        CaseSet::Default {
            roads: vec![(spec.to_string(), profile)],
            speeds_kmh: response::STANDARD_SPEEDS_KMH.to_vec(),
            band: Band::ISO_2631,
            points: response::DEFAULT_POINTS,
        }
    }
}

/// What happened to a parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParameterChangeKind {
    /// Only in the new model.
    Added,
    /// Only in the old model.
    Removed,
    /// Its value changed (and maybe its source or assumed flag).
    Value,
    /// Same value; its source or `assumed` flag changed.
    Provenance,
}

impl ParameterChangeKind {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            ParameterChangeKind::Added => "added",
            ParameterChangeKind::Removed => "removed",
            ParameterChangeKind::Value => "value",
            ParameterChangeKind::Provenance => "provenance",
        }
    }
}

/// A parameter that differs.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterChange {
    /// Name.
    pub name: String,
    /// What changed.
    pub kind: ParameterChangeKind,
    /// Old value, SI.
    pub old: Option<f64>,
    /// New value, SI.
    pub new: Option<f64>,
    /// SI unit of the value.
    pub unit: String,
    /// `(new − old) / old`.
    pub relative_change: Option<f64>,
    /// Old and new source.
    pub source: (Option<String>, Option<String>),
    /// Old and new `assumed` flag.
    pub assumed: (Option<bool>, Option<bool>),
}

/// Names added and removed.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct NameChanges {
    /// Only in the new model.
    pub added: Vec<String>,
    /// Only in the old model.
    pub removed: Vec<String>,
}

impl NameChanges {
    fn between<'a>(old: impl IntoIterator<Item = &'a str>, new: impl IntoIterator<Item = &'a str>) -> Self {
        let old: Vec<&str> = old.into_iter().collect();
        let new: Vec<&str> = new.into_iter().collect();
        NameChanges {
            added: new
                .iter()
                .filter(|n| !old.contains(n))
                .map(|s| s.to_string())
                .collect(),
            removed: old
                .iter()
                .filter(|n| !new.contains(n))
                .map(|s| s.to_string())
                .collect(),
        }
    }

    /// Whether nothing was added or removed.
    pub fn is_empty(&self) -> bool {
        self.added.is_empty() && self.removed.is_empty()
    }
}

/// The structure compared by name.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Structure {
    /// Generalised coordinates.
    pub coordinates: NameChanges,
    /// Whether the coordinates both models have come in another order.
    pub coordinates_reordered: bool,
    /// Rigid bodies.
    pub bodies: NameChanges,
    /// Axles (unsprung masses).
    pub axles: NameChanges,
    /// Springs (axle suspension springs named after their axle).
    pub springs: NameChanges,
    /// Dampers.
    pub dampers: NameChanges,
    /// Tires (named after their axle).
    pub tires: NameChanges,
    /// Joints.
    pub joints: NameChanges,
    /// Named points.
    pub points: NameChanges,
    /// Road inputs (contacts).
    pub inputs: NameChanges,
    /// Outputs.
    pub outputs: NameChanges,
}

impl Structure {
    /// The named groups in report order.
    pub fn groups(&self) -> [(&'static str, &NameChanges); 10] {
        [
            ("coordinates", &self.coordinates),
            ("bodies", &self.bodies),
            ("axles", &self.axles),
            ("springs", &self.springs),
            ("dampers", &self.dampers),
            ("tires", &self.tires),
            ("joints", &self.joints),
            ("points", &self.points),
            ("inputs", &self.inputs),
            ("outputs", &self.outputs),
        ]
    }

    /// Whether the structure is the same.
    pub fn is_empty(&self) -> bool {
        !self.coordinates_reordered && self.groups().iter().all(|(_, g)| g.is_empty())
    }
}

/// A symbolic entry that differs. `None` on a side that lacks the row or column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EquationChange {
    /// `M`, `C`, `K`, `Kq`, `Cq`, or an output map (`Y.q`, `Y.v`, `Y.a`, `Y.r`, `Y.rv`), or
    /// `x` (a contact station).
    pub matrix: &'static str,
    /// Row name (a coordinate; an output for `Y.*`; an input for `x`).
    pub row: String,
    /// Column name (a coordinate, or an input for `Kq`, `Cq`, `Y.r`, `Y.rv`).
    pub col: String,
    /// Old entry as text.
    pub old: Option<String>,
    /// New entry as text.
    pub new: Option<String>,
}

/// One mode's numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeSummary {
    /// Index in its model's list (sorted by undamped frequency).
    pub index: usize,
    /// Undamped natural frequency, Hz.
    pub undamped_hz: f64,
    /// Damped natural frequency, Hz.
    pub damped_hz: f64,
    /// Damping ratio.
    pub damping_ratio: f64,
}

/// A pair of modes matched by MAC, or a mode of one model only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModePair {
    /// The old model's mode.
    pub old: Option<ModeSummary>,
    /// The new model's mode.
    pub new: Option<ModeSummary>,
    /// Modal assurance criterion on the common coordinates (matched pairs).
    pub mac: Option<f64>,
}

impl ModePair {
    /// `(f_new − f_old) / f_old` of the undamped frequencies of a matched pair.
    pub fn relative_change(&self) -> Option<f64> {
        Some(relative(self.old?.undamped_hz, self.new?.undamped_hz))
    }
}

/// The smallest MAC at which two modes are taken for the same mode.
pub const MIN_MAC: f64 = 0.5;

/// A value on both sides (a contact load, a deflection).
#[derive(Debug, Clone, PartialEq)]
pub struct ValueChange {
    /// Name.
    pub name: String,
    /// Old value.
    pub old: Option<f64>,
    /// New value.
    pub new: Option<f64>,
}

impl ValueChange {
    /// `(new − old) / old` when both exist.
    pub fn relative_change(&self) -> Option<f64> {
        Some(relative(self.old?, self.new?))
    }
}

/// One case of the ride section.
#[derive(Debug, Clone)]
pub struct Case {
    /// Label, e.g. `iso8608:B 40 km/h` or `paved/low/40 km/h`.
    pub label: String,
    /// The road.
    pub road: RoadProfile,
    /// Speed, km/h.
    pub speed_kmh: f64,
    /// The old model's parameters for the case.
    pub old_params: ParameterSet,
    /// The new model's parameters for the case.
    pub new_params: ParameterSet,
    /// The two-track input the study declares (`None`: each side's default,
    /// [`tracks_for`]).
    pub tracks: Option<Tracks>,
}

/// The tracks a version of a model runs a case on: a declared two-track input if the version
/// has contacts at both sides, else its default ([`Tracks::default_for`]; `None` on one track).
pub fn tracks_for(d: &Derivation, declared: Option<Tracks>) -> Option<Tracks> {
    if crate::cases::has_two_tracks(&d.model) {
        declared.or(Tracks::default_for(&d.model))
    } else {
        None
    }
}

/// An output's values in one case.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputChange {
    /// Output name.
    pub name: String,
    /// Index into [`Comparison::cases`].
    pub case: usize,
    /// SI unit.
    pub unit: &'static str,
    /// Weighting of the old and new values.
    pub weighting: (Option<Weighting>, Option<Weighting>),
    /// Old weighted r.m.s.
    pub old: f64,
    /// New weighted r.m.s.
    pub new: f64,
    /// Old r.m.s.
    pub old_rms: f64,
    /// New r.m.s.
    pub new_rms: f64,
}

impl OutputChange {
    /// `(new − old) / old` of the weighted r.m.s.
    pub fn relative_change(&self) -> f64 {
        relative(self.old, self.new)
    }
}

/// The whole comparison.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// The parameters that differ, in the old model's order, then the added ones.
    pub parameters: Vec<ParameterChange>,
    /// Structure by name.
    pub structure: Structure,
    /// Symbolic entries that differ.
    pub equations: Vec<EquationChange>,
    /// Mode pairs in the old model's order, then the new model's unmatched modes.
    pub modes: Vec<ModePair>,
    /// Static contact loads, N.
    pub contacts: Vec<ValueChange>,
    /// Static deflections of the coordinates (m or rad).
    pub deflections: Vec<ValueChange>,
    /// The ride cases.
    pub cases: Vec<Case>,
    /// Every common output in every case, worst (largest |relative change| of a_w) first.
    pub outputs: Vec<OutputChange>,
    /// Outputs evaluated on one side only (not compared): old only, new only.
    pub unpaired_outputs: NameChanges,
    /// The frequency grid of the ride cases.
    pub grid: LogGrid,
}

impl Comparison {
    /// Whether the model changed: parameters, structure or equations (numbers follow from
    /// these).
    pub fn changed(&self) -> bool {
        !(self.parameters.is_empty() && self.structure.is_empty() && self.equations.is_empty())
    }
}

/// `(new − old) / old`; 0 when both are 0, ±∞ from 0, NaN kept.
pub fn relative(old: f64, new: f64) -> f64 {
    if old == new { 0.0 } else { (new - old) / old.abs() }
}

fn analysis_err(side: Side) -> impl Fn(String) -> DiffError {
    move |message| DiffError::Analysis { side, message }
}

/// Compares two versions on a case set.
pub fn compare(old: &Version, new: &Version, cases: &CaseSet) -> Result<Comparison, DiffError> {
    let (od, nd) = (old.derivation(), new.derivation());
    let (om, nm) = (&od.model, &nd.model);
    let parameters = parameter_changes(om, nm);
    let structure = structure(od, nd);
    let equations = equation_changes(od, nd);
    let op = om.default_parameters();
    let np = nm.default_parameters();
    let oi = InterpretedModel::new(od, &op).map_err(|e| analysis_err(Side::Old)(e.to_string()))?;
    let ni = InterpretedModel::new(nd, &np).map_err(|e| analysis_err(Side::New)(e.to_string()))?;
    let modes = match_modes(od, nd, &oi, &ni)?;
    let os = oi
        .static_equilibrium()
        .map_err(|e| analysis_err(Side::Old)(format!("static equilibrium: {e}")))?;
    let ns = ni
        .static_equilibrium()
        .map_err(|e| analysis_err(Side::New)(format!("static equilibrium: {e}")))?;
    let contacts = pair_values(&os.contact_loads, &ns.contact_loads);
    let deflections = pair_values(&os.deflections, &ns.deflections);
    let ride = match cases {
        CaseSet::Default {
            roads,
            speeds_kmh,
            band,
            points,
        } => default_ride(old, new, &oi, &ni, roads, speeds_kmh, *band, *points)?,
        CaseSet::Study(s) => study_ride(old, new, s)?,
    };
    let mut outputs = ride.outputs;
    // Worst first; NaN counts as the worst.
    outputs.sort_by(|a, b| {
        let key = |o: &OutputChange| {
            let r = o.relative_change().abs();
            if r.is_nan() { f64::INFINITY } else { r }
        };
        key(b).total_cmp(&key(a))
    });
    Ok(Comparison {
        parameters,
        structure,
        equations,
        modes,
        contacts,
        deflections,
        cases: ride.cases,
        outputs,
        unpaired_outputs: ride.unpaired,
        grid: ride.grid,
    })
}

fn parameter_changes(old: &Model, new: &Model) -> Vec<ParameterChange> {
    let mut out = Vec::new();
    for p in &old.parameters {
        let si = p.dimension.si_unit();
        match new.parameters.iter().find(|q| q.name == p.name) {
            None => out.push(ParameterChange {
                name: p.name.clone(),
                kind: ParameterChangeKind::Removed,
                old: Some(p.value),
                new: None,
                unit: si,
                relative_change: None,
                source: (p.source.clone(), None),
                assumed: (Some(p.assumed), None),
            }),
            Some(q) => {
                // Values compare in SI: `400 N/mm` and `400000 N/m` are the same value.
                let value = p.value != q.value || p.dimension != q.dimension;
                let provenance = p.source != q.source || p.assumed != q.assumed;
                if value || provenance {
                    out.push(ParameterChange {
                        name: p.name.clone(),
                        kind: if value {
                            ParameterChangeKind::Value
                        } else {
                            ParameterChangeKind::Provenance
                        },
                        old: Some(p.value),
                        new: Some(q.value),
                        unit: if p.dimension == q.dimension {
                            si
                        } else {
                            format!("{si} → {}", q.dimension.si_unit())
                        },
                        relative_change: Some(relative(p.value, q.value)),
                        source: (p.source.clone(), q.source.clone()),
                        assumed: (Some(p.assumed), Some(q.assumed)),
                    });
                }
            }
        }
    }
    for q in &new.parameters {
        if !old.parameters.iter().any(|p| p.name == q.name) {
            out.push(ParameterChange {
                name: q.name.clone(),
                kind: ParameterChangeKind::Added,
                old: None,
                new: Some(q.value),
                unit: q.dimension.si_unit(),
                relative_change: None,
                source: (None, q.source.clone()),
                assumed: (None, Some(q.assumed)),
            });
        }
    }
    out
}

fn structure(od: &Derivation, nd: &Derivation) -> Structure {
    let (om, nm) = (&od.model, &nd.model);
    let oq: Vec<&str> = od.coordinates.iter().map(|c| c.name.as_str()).collect();
    let nq: Vec<&str> = nd.coordinates.iter().map(|c| c.name.as_str()).collect();
    let common_old: Vec<&str> = oq.iter().copied().filter(|n| nq.contains(n)).collect();
    let common_new: Vec<&str> = nq.iter().copied().filter(|n| oq.contains(n)).collect();
    // The names of a list on both sides (every kind of item has a `name`).
    macro_rules! by_name {
        ($old:expr, $new:expr) => {
            NameChanges::between(
                $old.iter().map(|b| b.name.as_str()),
                $new.iter().map(|b| b.name.as_str()),
            )
        };
    }
    Structure {
        coordinates: NameChanges::between(oq.iter().copied(), nq.iter().copied()),
        coordinates_reordered: common_old != common_new,
        bodies: by_name!(om.bodies, nm.bodies),
        axles: by_name!(om.axles, nm.axles),
        springs: by_name!(om.springs, nm.springs),
        dampers: by_name!(om.dampers, nm.dampers),
        // Every axle has its tire: the tires are named by their axles.
        tires: by_name!(om.axles, nm.axles),
        joints: by_name!(om.joints, nm.joints),
        points: by_name!(om.points, nm.points),
        inputs: by_name!(od.inputs, nd.inputs),
        outputs: by_name!(om.outputs, nm.outputs),
    }
}

/// A matrix as `(row name, col name) → text`, with its names in order.
struct Named {
    rows: Vec<String>,
    cols: Vec<String>,
    entries: HashMap<(String, String), String>,
    symmetric: bool,
}

impl Named {
    fn of(m: &SymMatrix, rows: &[String], cols: &[String], symmetric: bool) -> Named {
        let mut entries = HashMap::new();
        for (i, r) in rows.iter().enumerate().take(m.rows) {
            for (j, c) in cols.iter().enumerate().take(m.cols) {
                entries.insert((r.clone(), c.clone()), m.get(i, j).to_text());
            }
        }
        Named {
            rows: rows.to_vec(),
            cols: cols.to_vec(),
            entries,
            symmetric,
        }
    }

    fn of_rows(rows: &[String], cols: &[String], values: impl Fn(usize) -> Vec<Expr>) -> Named {
        let mut entries = HashMap::new();
        for (i, r) in rows.iter().enumerate() {
            for (j, e) in values(i).iter().enumerate() {
                if let Some(c) = cols.get(j) {
                    entries.insert((r.clone(), c.clone()), e.to_text());
                }
            }
        }
        Named {
            rows: rows.to_vec(),
            cols: cols.to_vec(),
            entries,
            symmetric: false,
        }
    }

    /// The entry, `None` when the row or column does not exist.
    fn get(&self, r: &str, c: &str) -> Option<&str> {
        self.entries
            .get(&(r.to_string(), c.to_string()))
            .map(String::as_str)
    }

    /// Every (row, col) in order, the upper triangle only when symmetric.
    fn keys(&self) -> Vec<(String, String)> {
        let mut k = Vec::new();
        for (i, r) in self.rows.iter().enumerate() {
            for (j, c) in self.cols.iter().enumerate() {
                if !self.symmetric || j >= i {
                    k.push((r.clone(), c.clone()));
                }
            }
        }
        k
    }
}

fn diff_named(matrix: &'static str, old: &Named, new: &Named, out: &mut Vec<EquationChange>) {
    let mut seen: HashSet<(String, String)> = HashSet::new();
    let lookup = |m: &Named, r: &str, c: &str| -> Option<String> {
        m.get(r, c)
            .or_else(|| if m.symmetric { m.get(c, r) } else { None })
            .map(str::to_string)
    };
    for (r, c) in new.keys().into_iter().chain(old.keys()) {
        let canon = if new.symmetric && c < r {
            (c.clone(), r.clone())
        } else {
            (r.clone(), c.clone())
        };
        if !seen.insert(canon) {
            continue;
        }
        let (o, n) = (lookup(old, &r, &c), lookup(new, &r, &c));
        let differs = match (&o, &n) {
            (Some(a), Some(b)) => a != b,
            (Some(a), None) | (None, Some(a)) => a != "0",
            (None, None) => false,
        };
        if differs {
            out.push(EquationChange {
                matrix,
                row: r,
                col: c,
                old: o,
                new: n,
            });
        }
    }
}

fn equation_changes(od: &Derivation, nd: &Derivation) -> Vec<EquationChange> {
    let q = |d: &Derivation| d.coordinates.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
    let r = |d: &Derivation| d.inputs.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
    let y = |d: &Derivation| d.outputs.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
    let (oq, nq, or, nr, oy, ny) = (q(od), q(nd), r(od), r(nd), y(od), y(nd));
    let mut out = Vec::new();
    type Pick = fn(&Derivation) -> &SymMatrix;
    let square: [(&'static str, Pick); 3] =
        [("M", |d| &d.mass), ("C", |d| &d.damping), ("K", |d| &d.stiffness)];
    for (name, pick) in square {
        let (a, b) = (pick(od), pick(nd));
        let (sa, sb) = (a.is_symmetric(), b.is_symmetric());
        diff_named(
            name,
            &Named::of(a, &oq, &oq, sa && sb),
            &Named::of(b, &nq, &nq, sa && sb),
            &mut out,
        );
    }
    let inputs: [(&'static str, Pick); 2] = [("Kq", |d| &d.input_stiffness), ("Cq", |d| &d.input_damping)];
    for (name, pick) in inputs {
        diff_named(
            name,
            &Named::of(pick(od), &oq, &or, false),
            &Named::of(pick(nd), &nq, &nr, false),
            &mut out,
        );
    }
    type Row = fn(&ridegen_model_spec::derive::OutputMap) -> &Vec<Expr>;
    let maps: [(&'static str, Row, bool); 5] = [
        ("Y.q", |o| &o.displacement, true),
        ("Y.v", |o| &o.velocity, true),
        ("Y.a", |o| &o.acceleration, true),
        ("Y.r", |o| &o.road, false),
        ("Y.rv", |o| &o.road_rate, false),
    ];
    for (name, pick, on_q) in maps {
        let (oc, nc) = if on_q { (&oq, &nq) } else { (&or, &nr) };
        diff_named(
            name,
            &Named::of_rows(&oy, oc, |i| pick(&od.outputs[i]).clone()),
            &Named::of_rows(&ny, nc, |i| pick(&nd.outputs[i]).clone()),
            &mut out,
        );
    }
    let x = ["x".to_string()];
    diff_named(
        "x",
        &Named::of_rows(&or, &x, |i| vec![od.inputs[i].station.clone()]),
        &Named::of_rows(&nr, &x, |i| vec![nd.inputs[i].station.clone()]),
        &mut out,
    );
    out
}

/// The modal assurance criterion `(φ·ψ)² / ((φ·φ)(ψ·ψ))`; 0 for a zero vector.
pub fn mac(phi: &[f64], psi: &[f64]) -> f64 {
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let (pp, ss) = (dot(phi, phi), dot(psi, psi));
    if pp == 0.0 || ss == 0.0 {
        return 0.0;
    }
    let ps = dot(phi, psi);
    ps * ps / (pp * ss)
}

fn match_modes(
    od: &Derivation,
    nd: &Derivation,
    oi: &InterpretedModel,
    ni: &InterpretedModel,
) -> Result<Vec<ModePair>, DiffError> {
    let om = oi
        .modes()
        .map_err(|e| analysis_err(Side::Old)(format!("modes: {e}")))?;
    let nm = ni
        .modes()
        .map_err(|e| analysis_err(Side::New)(format!("modes: {e}")))?;
    // The common coordinates, by name: (old index, new index).
    let common: Vec<(usize, usize)> = od
        .coordinates
        .iter()
        .enumerate()
        .filter_map(|(i, c)| {
            nd.coordinates
                .iter()
                .position(|d| d.name == c.name)
                .map(|j| (i, j))
        })
        .collect();
    let restrict = |shape: &nalgebra::DVector<f64>, pick: fn(&(usize, usize)) -> usize| {
        common.iter().map(|p| shape[pick(p)]).collect::<Vec<f64>>()
    };
    let oshapes: Vec<Vec<f64>> = om.iter().map(|m| restrict(&m.shape, |p| p.0)).collect();
    let nshapes: Vec<Vec<f64>> = nm.iter().map(|m| restrict(&m.shape, |p| p.1)).collect();
    let mut candidates: Vec<(usize, usize, f64)> = Vec::new();
    for (i, a) in oshapes.iter().enumerate() {
        for (j, b) in nshapes.iter().enumerate() {
            let v = mac(a, b);
            if v >= MIN_MAC {
                candidates.push((i, j, v));
            }
        }
    }
    // Greedy on the largest MAC; ties by the closest frequencies, then by index.
    candidates.sort_by(|a, b| {
        b.2.total_cmp(&a.2)
            .then_with(|| {
                let d = |c: &(usize, usize, f64)| (om[c.0].undamped_hz - nm[c.1].undamped_hz).abs();
                d(a).total_cmp(&d(b))
            })
            .then((a.0, a.1).cmp(&(b.0, b.1)))
    });
    let mut old_match: Vec<Option<(usize, f64)>> = vec![None; om.len()];
    let mut new_taken = vec![false; nm.len()];
    for (i, j, v) in candidates {
        if old_match[i].is_none() && !new_taken[j] {
            old_match[i] = Some((j, v));
            new_taken[j] = true;
        }
    }
    let summary = |m: &ridegen_runtime::modes::Mode, index: usize| ModeSummary {
        index,
        undamped_hz: m.undamped_hz,
        damped_hz: m.damped_hz,
        damping_ratio: m.damping_ratio,
    };
    let mut pairs: Vec<ModePair> = old_match
        .iter()
        .enumerate()
        .map(|(i, m)| ModePair {
            old: Some(summary(&om[i], i)),
            new: m.map(|(j, _)| summary(&nm[j], j)),
            mac: m.map(|(_, v)| v),
        })
        .collect();
    for (j, taken) in new_taken.iter().enumerate() {
        if !taken {
            pairs.push(ModePair {
                old: None,
                new: Some(summary(&nm[j], j)),
                mac: None,
            });
        }
    }
    Ok(pairs)
}

fn pair_values(old: &[(String, f64)], new: &[(String, f64)]) -> Vec<ValueChange> {
    let mut out: Vec<ValueChange> = old
        .iter()
        .map(|(n, v)| ValueChange {
            name: n.clone(),
            old: Some(*v),
            new: new.iter().find(|(m, _)| m == n).map(|p| p.1),
        })
        .collect();
    for (n, v) in new {
        if !old.iter().any(|(m, _)| m == n) {
            out.push(ValueChange {
                name: n.clone(),
                old: None,
                new: Some(*v),
            });
        }
    }
    out
}

struct Ride {
    cases: Vec<Case>,
    outputs: Vec<OutputChange>,
    unpaired: NameChanges,
    grid: LogGrid,
}

/// One side's value of an output: (unit, weighting, rms, weighted rms).
type SideValue = (&'static str, Option<Weighting>, f64, f64);

#[allow(clippy::too_many_arguments)]
fn default_ride(
    old: &Version,
    new: &Version,
    oi: &InterpretedModel,
    ni: &InterpretedModel,
    roads: &[(String, RoadProfile)],
    speeds_kmh: &[f64],
    band: Band,
    points: usize,
) -> Result<Ride, DiffError> {
    let grid = LogGrid::new(band, points).map_err(|e| DiffError::Cases(format!("the grid: {e}")))?;
    let mut sides = Vec::new();
    for (side, v, interp) in [(Side::Old, old, oi), (Side::New, new, ni)] {
        let d = v.derivation();
        let err = analysis_err(side);
        let params = v.model.at_file_values().parameters().clone();
        let requests = response::default_requests(interp);
        let mut backend = v.model.planned().map_err(|e| err(format!("solver plan: {e}")))?;
        let mut by_case: Vec<BTreeMap<String, SideValue>> = Vec::new();
        for (_, road) in roads {
            for &kmh in speeds_kmh {
                let speed = response::speed_mps(kmh).map_err(|e| DiffError::Cases(e.to_string()))?;
                let tracks = tracks_for(d, None);
                let r = response::ride_response_with(
                    &mut backend,
                    d,
                    &params,
                    &requests,
                    road,
                    speed,
                    &grid,
                    tracks.as_ref(),
                )
                .map_err(|e| err(format!("ride response at {kmh} km/h: {e}")))?;
                by_case.push(
                    r.outputs
                        .into_iter()
                        .map(|o| (o.name, (o.unit, o.weighting, o.rms, o.weighted_rms)))
                        .collect(),
                );
            }
        }
        sides.push((params, by_case));
    }
    let mut cases = Vec::new();
    for (spec, road) in roads {
        for &kmh in speeds_kmh {
            cases.push(Case {
                label: format!("{spec} {kmh} km/h"),
                road: *road,
                speed_kmh: kmh,
                old_params: sides[0].0.clone(),
                new_params: sides[1].0.clone(),
                tracks: None,
            });
        }
    }
    let order = |d: &Derivation| d.outputs.iter().map(|o| o.name.clone()).collect::<Vec<_>>();
    Ok(pair_outputs(
        cases,
        &order(old.derivation()),
        &order(new.derivation()),
        &sides[0].1,
        &sides[1].1,
        grid,
    ))
}

fn pair_outputs(
    cases: Vec<Case>,
    old_names: &[String],
    new_names: &[String],
    old: &[BTreeMap<String, SideValue>],
    new: &[BTreeMap<String, SideValue>],
    grid: LogGrid,
) -> Ride {
    let mut outputs = Vec::new();
    for (ci, (o, n)) in old.iter().zip(new).enumerate() {
        for name in old_names {
            if let (Some(a), Some(b)) = (o.get(name), n.get(name)) {
                outputs.push(OutputChange {
                    name: name.clone(),
                    case: ci,
                    unit: b.0,
                    weighting: (a.1, b.1),
                    old: a.3,
                    new: b.3,
                    old_rms: a.2,
                    new_rms: b.2,
                });
            }
        }
    }
    let unpaired = NameChanges::between(
        old_names
            .iter()
            .map(String::as_str)
            .filter(|n| old.first().is_some_and(|m| m.contains_key(*n))),
        new_names
            .iter()
            .map(String::as_str)
            .filter(|n| new.first().is_some_and(|m| m.contains_key(*n))),
    );
    Ride {
        cases,
        outputs,
        unpaired,
        grid,
    }
}

/// The study on another model: its outputs by name (those the model lacks are dropped), its
/// loads' overrides applied to the model's own parameters, no reference values.
fn study_for(s: &Study, d: &Derivation, side: Side) -> Result<Study, DiffError> {
    let mut t = s.clone();
    t.model = d.model.clone();
    t.derivation = d.clone();
    t.reference = None;
    t.tracks = tracks_for(d, s.tracks);
    t.outputs = s
        .outputs
        .iter()
        .filter_map(|o| {
            d.outputs
                .iter()
                .position(|m| m.name == o.name)
                .map(|index| study::StudyOutput {
                    index,
                    unit: d.outputs[index].unit,
                    ..o.clone()
                })
        })
        .collect();
    for load in &mut t.loads {
        // The load's overrides on this side's model, through the front door's validation.
        let origin = format!("load '{}'", load.name);
        let overrides: Vec<Override> = load
            .overrides
            .iter()
            .map(|(name, text)| Override::text(name, text, origin.clone()))
            .collect();
        load.params = front::parameters_at(d, &overrides).map_err(|r| match r {
            Refusal::Overrides(errors) => {
                let (i, e) = &errors[0];
                let (name, text) = &load.overrides[*i];
                DiffError::Cases(format!(
                    "the study's load '{}' sets {name} = {text}, which the {} model does not take: {e}",
                    load.name,
                    side.name()
                ))
            }
            Refusal::Invalid(diags) => DiffError::Cases(format!(
                "the study's load '{}' on the {} model:\n{diags}",
                load.name,
                side.name()
            )),
        })?;
    }
    Ok(t)
}

fn study_ride(old: &Version, new: &Version, s: &Study) -> Result<Ride, DiffError> {
    let mut sides = Vec::new();
    for (side, v) in [(Side::Old, old), (Side::New, new)] {
        let err = analysis_err(side);
        let t = study_for(s, v.derivation(), side)?;
        let mut backend = v.model.planned().map_err(|e| err(format!("solver plan: {e}")))?;
        let results =
            study::run_with(&t, &mut backend).map_err(|e| err(format!("study '{}': {e}", s.name)))?;
        let mut by_case: Vec<BTreeMap<String, SideValue>> = Vec::new();
        for by_load in &results.iso.values {
            for by_speed in by_load {
                for by_output in by_speed {
                    by_case.push(
                        t.outputs
                            .iter()
                            .zip(by_output)
                            .map(|(o, val)| {
                                (o.name.clone(), (o.unit, o.weighting, val.rms, val.weighted_rms))
                            })
                            .collect(),
                    );
                }
            }
        }
        sides.push((t, results.grid, by_case));
    }
    let mut cases = Vec::new();
    for road in &s.roads {
        for (li, load) in s.loads.iter().enumerate() {
            for &kmh in &s.speeds_kmh {
                cases.push(Case {
                    label: format!("{}/{}/{kmh} km/h", road.name, load.name),
                    road: road.profile,
                    speed_kmh: kmh,
                    old_params: sides[0].0.loads[li].params.clone(),
                    new_params: sides[1].0.loads[li].params.clone(),
                    tracks: s.tracks,
                });
            }
        }
    }
    let names: Vec<String> = s.outputs.iter().map(|o| o.name.clone()).collect();
    let grid = sides[1].1.clone();
    Ok(pair_outputs(
        cases,
        &names,
        &names,
        &sides[0].2,
        &sides[1].2,
        grid,
    ))
}

/// The weighted acceleration PSD of an output in a case, on one side (for a plot):
/// `(frequencies, |H|² G W²)`, through [`response::ride_response_with`].
pub fn weighted_psd(
    version: &Version,
    side: Side,
    comparison: &Comparison,
    case: usize,
    output: &str,
) -> Result<(Vec<f64>, Vec<f64>), DiffError> {
    let err = analysis_err(side);
    let d = version.derivation();
    let c = comparison
        .cases
        .get(case)
        .ok_or_else(|| DiffError::Cases(format!("no case {case}")))?;
    let params = match side {
        Side::Old => &c.old_params,
        Side::New => &c.new_params,
    };
    let index = d
        .outputs
        .iter()
        .position(|o| o.name == output)
        .ok_or_else(|| err(format!("no output '{output}'")))?;
    let weighting = comparison
        .outputs
        .iter()
        .find(|o| o.name == output)
        .and_then(|o| match side {
            Side::Old => o.weighting.0,
            Side::New => o.weighting.1,
        });
    let requests = [OutputRequest { index, weighting }];
    let mut backend = version
        .model
        .planned()
        .map_err(|e| err(format!("solver plan: {e}")))?;
    let speed = response::speed_mps(c.speed_kmh).map_err(|e| DiffError::Cases(e.to_string()))?;
    let r = response::ride_response_with(
        &mut backend,
        d,
        params,
        &requests,
        &c.road,
        speed,
        &comparison.grid,
        tracks_for(d, c.tracks).as_ref(),
    )
    .map_err(|e| err(e.to_string()))?;
    let w2 = comparison.grid.weighting_squared(weighting);
    let psd = r.outputs[0].psd.iter().zip(&w2).map(|(p, w)| p * w).collect();
    Ok((comparison.grid.frequencies().to_vec(), psd))
}

/// What a `--fail-on` rule looks at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RuleKind {
    /// |Δf/f| of a matched mode pair, or any unmatched mode.
    Modes,
    /// The rise `(new − old)/old` of a comfort value: the weighted r.m.s. a_w of any output
    /// with an ISO 2631-1 weighting (on either side), in any case. A fall (better comfort)
    /// never fails the rule; a value that is not a number always does.
    Aw,
    /// |relative change| of any static contact load.
    Static,
}

/// A `--fail-on` threshold.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// What it looks at.
    pub kind: RuleKind,
    /// Largest allowed |relative change| (a fraction: `2%` is 0.02).
    pub threshold: f64,
    /// As written.
    pub text: String,
}

/// Parses `modes>2%,aw>5%,static>1%` (a value without `%` is a fraction).
pub fn parse_rules(text: &str) -> Result<Vec<Rule>, String> {
    let mut rules = Vec::new();
    for item in text.split(',').map(str::trim) {
        if item.is_empty() {
            return Err(format!(
                "'{text}': an empty rule; expected e.g. modes>2%,aw>5%,static>1%"
            ));
        }
        let Some((kind, value)) = item.split_once('>') else {
            return Err(format!(
                "'{item}': expected KIND>VALUE, e.g. modes>2% (KIND: modes, aw, static)"
            ));
        };
        let kind = match kind.trim() {
            "modes" => RuleKind::Modes,
            "aw" => RuleKind::Aw,
            "static" => RuleKind::Static,
            other => {
                return Err(format!(
                    "'{item}': unknown quantity '{other}' (use modes, aw or static)"
                ));
            }
        };
        let value = value.trim();
        let (number, scale) = match value.strip_suffix('%') {
            Some(n) => (n.trim(), 0.01),
            None => (value, 1.0),
        };
        let threshold = number
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && *v >= 0.0)
            .map(|v| v * scale)
            .ok_or_else(|| format!("'{item}': '{value}' is not a non-negative number (e.g. 2% or 0.02)"))?;
        rules.push(Rule {
            kind,
            threshold,
            text: item.to_string(),
        });
    }
    Ok(rules)
}

/// A rule exceeded: the rule, the largest change found (NaN or ∞ possible) and where.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// The rule as written.
    pub rule: String,
    /// The largest |relative change| (∞ for an unmatched mode or a missing value).
    pub worst: f64,
    /// Where it was found.
    pub what: String,
}

impl Comparison {
    /// The rules exceeded (a NaN change exceeds every threshold).
    pub fn violations(&self, rules: &[Rule]) -> Vec<Violation> {
        let mut out = Vec::new();
        for rule in rules {
            let mut worst: Option<(f64, String)> = None;
            let mut consider = |v: f64, what: String| {
                let v = v.abs();
                let bigger = match &worst {
                    None => true,
                    Some((w, _)) => v.is_nan() || (!w.is_nan() && v > *w),
                };
                if bigger {
                    worst = Some((v, what));
                }
            };
            match rule.kind {
                RuleKind::Modes => {
                    for p in &self.modes {
                        match (p.old, p.new) {
                            (Some(o), Some(n)) => consider(
                                relative(o.undamped_hz, n.undamped_hz),
                                format!("mode {:.3} Hz → {:.3} Hz", o.undamped_hz, n.undamped_hz),
                            ),
                            (Some(o), None) => consider(
                                f64::INFINITY,
                                format!("old mode {:.3} Hz unmatched", o.undamped_hz),
                            ),
                            (None, Some(n)) => consider(
                                f64::INFINITY,
                                format!("new mode {:.3} Hz unmatched", n.undamped_hz),
                            ),
                            (None, None) => {}
                        }
                    }
                }
                RuleKind::Aw => {
                    for o in self
                        .outputs
                        .iter()
                        .filter(|o| o.weighting.0.is_some() || o.weighting.1.is_some())
                    {
                        // Only a rise counts (`max` would drop a NaN: kept by hand).
                        let rise = o.relative_change();
                        consider(
                            if rise.is_nan() { rise } else { rise.max(0.0) },
                            format!("{} a_w, {}", o.name, self.cases[o.case].label),
                        );
                    }
                }
                RuleKind::Static => {
                    for c in &self.contacts {
                        consider(
                            c.relative_change().unwrap_or(f64::INFINITY),
                            format!("contact load {}", c.name),
                        );
                    }
                }
            }
            if let Some((w, what)) = worst
                && (w.is_nan() || w > rule.threshold)
            {
                out.push(Violation {
                    rule: rule.text.clone(),
                    worst: w,
                    what,
                });
            }
        }
        out
    }

    /// The index of the case in which `output`'s a_w changed most (NaN counts as most).
    pub fn case_changed_most(&self, output: &str) -> Option<usize> {
        self.outputs.iter().find(|o| o.name == output).map(|o| o.case)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mac_of_parallel_and_orthogonal_vectors() {
        assert_eq!(mac(&[1.0, 2.0], &[-2.0, -4.0]), 1.0);
        assert_eq!(mac(&[1.0, 0.0], &[0.0, 3.0]), 0.0);
        assert_eq!(mac(&[0.0, 0.0], &[0.0, 3.0]), 0.0);
        assert!((mac(&[1.0, 1.0], &[1.0, 0.0]) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn rules_parse_and_reject() {
        let r = parse_rules("modes>2%, aw>0.05,static>1%").unwrap();
        assert_eq!(r.len(), 3);
        assert_eq!(r[0].kind, RuleKind::Modes);
        assert!((r[0].threshold - 0.02).abs() < 1e-15);
        assert_eq!(r[1].threshold, 0.05);
        assert_eq!(r[2].kind, RuleKind::Static);
        for bad in [
            "", "modes", "modes>", "speed>2%", "aw>x%", "aw>-1%", "aw>nan", "aw>2%,",
        ] {
            assert!(parse_rules(bad).is_err(), "{bad:?} parsed");
        }
    }

    #[test]
    fn relative_change_keeps_nan_and_zero() {
        assert_eq!(relative(0.0, 0.0), 0.0);
        assert_eq!(relative(2.0, 2.2), (2.2 - 2.0) / 2.0);
        assert!(relative(f64::NAN, 1.0).is_nan());
        assert_eq!(relative(0.0, 1.0), f64::INFINITY);
    }

    fn comparison(new_aw: f64) -> Comparison {
        let quarter = concat!(env!("CARGO_MANIFEST_DIR"), "/../models/quarter_car.yaml");
        let model = ridegen_model_spec::spec::load_file(Path::new(quarter)).unwrap_or_else(|e| panic!("{e}"));
        let params = model.default_parameters();
        let mode = |hz| ModeSummary {
            index: 0,
            undamped_hz: hz,
            damped_hz: hz,
            damping_ratio: 0.1,
        };
        Comparison {
            parameters: Vec::new(),
            structure: Structure::default(),
            equations: Vec::new(),
            modes: vec![
                ModePair {
                    old: Some(mode(1.0)),
                    new: Some(mode(1.01)),
                    mac: Some(1.0),
                },
                ModePair {
                    old: None,
                    new: Some(mode(5.0)),
                    mac: None,
                },
            ],
            contacts: vec![ValueChange {
                name: "q".into(),
                old: Some(100.0),
                new: Some(100.0),
            }],
            deflections: Vec::new(),
            cases: vec![Case {
                label: "c".into(),
                road: RoadProfile::parse("iso8608:B").unwrap_or_else(|_| unreachable!()),
                speed_kmh: 40.0,
                old_params: params.clone(),
                new_params: params,
                tracks: None,
            }],
            outputs: vec![OutputChange {
                name: "y".into(),
                case: 0,
                unit: "m/s^2",
                weighting: (Some(Weighting::Wk), Some(Weighting::Wk)),
                old: 1.0,
                new: new_aw,
                old_rms: 1.0,
                new_rms: 1.0,
            }],
            unpaired_outputs: NameChanges::default(),
            grid: LogGrid::new(Band::ISO_2631, 10).unwrap_or_else(|e| panic!("{e}")),
        }
    }

    #[test]
    fn violations_count_nan_and_unmatched_modes() {
        let rules = parse_rules("aw>1000%,static>0%,modes>50%").unwrap();
        let v = comparison(f64::NAN).violations(&rules);
        let names: Vec<&str> = v.iter().map(|x| x.rule.as_str()).collect();
        assert_eq!(names, ["aw>1000%", "modes>50%"], "{v:?}");
        assert!(v[0].worst.is_nan());
        assert_eq!(v[1].worst, f64::INFINITY);
        // A finite change under its limit passes; above it fails.
        assert!(
            comparison(1.04)
                .violations(&parse_rules("aw>5%").unwrap())
                .is_empty()
        );
        let over = comparison(1.06).violations(&parse_rules("aw>5%").unwrap());
        assert_eq!(over.len(), 1);
        assert!((over[0].worst - 0.06).abs() < 1e-12);
        // Better comfort never fails an a_w rule, however large the change.
        assert!(
            comparison(0.5)
                .violations(&parse_rules("aw>0%").unwrap())
                .is_empty()
        );
    }
}
