//! Study files: a model, cases (roads × loads × speeds), outputs, weighting, band, grid and
//! optional reference values, run into a report.
//!
//! A study file is YAML, read with the same located tree as models
//! ([`ridegen_model_spec::yaml::parse`]); every problem is reported at once as a
//! [`Diagnostic`] with file, line, column, key path and hint. The format:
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
//! ```

pub mod run;

pub use run::{StudyResults, run, run_with};

use ridegen_model_spec::derive::{Derivation, derive};
use ridegen_model_spec::diagnostics::{Diagnostic, Diagnostics, Severity};
use ridegen_model_spec::spec::{LoadError, Model, ParameterSet, SetError, load_file};
use ridegen_model_spec::suggest::did_you_mean;
use ridegen_model_spec::yaml::{self, Key, Node, Pos, Value};
use ridegen_runtime::metrics::Band;
use ridegen_runtime::road::RoadProfile;
use ridegen_runtime::weighting::Weighting;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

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

/// A validation context: the file being read and every problem found so far.
pub(crate) struct Cx {
    pub(crate) file: Arc<str>,
    pub(crate) diags: Vec<Diagnostic>,
}

pub(crate) fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

impl Cx {
    pub(crate) fn error(&mut self, pos: Pos, path: &str, message: impl Into<String>, hint: Option<String>) {
        self.diags.push(Diagnostic {
            severity: Severity::Error,
            file: self.file.clone(),
            pos,
            path: path.to_string(),
            message: message.into(),
            hint,
        });
    }

    /// The entries of a mapping, checking key names against `allowed` (None: any identifier)
    /// and reporting duplicates. Returns `None` (after an error) if the node is not a mapping.
    pub(crate) fn map<'a>(
        &mut self,
        node: &'a Node,
        path: &str,
        allowed: Option<&[&str]>,
    ) -> Option<Vec<(&'a Key, &'a Node)>> {
        let Value::Map(entries) = &node.value else {
            self.error(
                node.pos,
                path,
                format!("expected a mapping, found {}", node.value.kind_name()),
                None,
            );
            return None;
        };
        let mut out: Vec<(&Key, &Node)> = Vec::new();
        for (key, value) in entries {
            let child = join(path, &key.name);
            if let Some(allowed) = allowed
                && !allowed.contains(&key.name.as_str())
            {
                let hint = did_you_mean(&key.name, allowed.iter().copied())
                    .map(|s| format!("did you mean '{s}'?"))
                    .or_else(|| Some(format!("allowed keys: {}", allowed.join(", "))));
                self.error(key.pos, &child, format!("unknown key '{}'", key.name), hint);
                continue;
            }
            if let Some((first, _)) = out.iter().find(|(k, _)| k.name == key.name) {
                let line = first.pos.line;
                self.error(
                    key.pos,
                    &child,
                    format!("duplicate key '{}' (first given on line {line})", key.name),
                    Some("remove one of them".into()),
                );
                continue;
            }
            out.push((key, value));
        }
        Some(out)
    }

    pub(crate) fn string(&mut self, node: &Node, path: &str) -> Option<String> {
        match &node.value {
            Value::Str(s) => Some(s.clone()),
            Value::Number(_, text) => Some(text.clone()),
            other => {
                self.error(
                    node.pos,
                    path,
                    format!("expected a string, found {}", other.kind_name()),
                    None,
                );
                None
            }
        }
    }

    /// One of `options` (`(spelling, value)`; several spellings may share a value); an unknown
    /// one is reported with a did-you-mean hint, or the list of choices.
    pub(crate) fn choose<T: Copy>(
        &mut self,
        node: &Node,
        path: &str,
        what: &str,
        options: &[(&str, T)],
    ) -> Option<T> {
        let text = self.string(node, path)?;
        if let Some((_, v)) = options.iter().find(|(s, _)| *s == text) {
            return Some(*v);
        }
        let names: Vec<&str> = options.iter().map(|(s, _)| *s).collect();
        let hint = did_you_mean(&text, names.iter().copied())
            .map(|s| format!("did you mean '{s}'?"))
            .or_else(|| Some(format!("one of: {}", names.join(", "))));
        self.error(node.pos, path, format!("unknown {what} '{text}'"), hint);
        None
    }

    pub(crate) fn number(&mut self, node: &Node, path: &str, what: &str) -> Option<f64> {
        match &node.value {
            Value::Number(v, _) if v.is_finite() => Some(*v),
            other => {
                self.error(
                    node.pos,
                    path,
                    format!("expected a number ({what}), found {}", other.kind_name()),
                    None,
                );
                None
            }
        }
    }

    pub(crate) fn positive(&mut self, node: &Node, path: &str, what: &str) -> Option<f64> {
        let v = self.number(node, path, what)?;
        if v > 0.0 {
            Some(v)
        } else {
            self.error(node.pos, path, format!("{what} must be positive, got {v}"), None);
            None
        }
    }
}

pub(crate) fn get<'a>(entries: &[(&'a Key, &'a Node)], key: &str) -> Option<(&'a Key, &'a Node)> {
    entries.iter().find(|(k, _)| k.name == key).copied()
}

pub(crate) fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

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
    // Parameter variation (read by `crate::variation::spec`; a plain study ignores them).
    "variables",
    "sampling",
    "objective",
    "constraints",
    "optimizer",
];

/// Reads and validates a study file; the model path in it is relative to the file.
pub fn load_study(path: &Path) -> Result<Study, StudyError> {
    let source = std::fs::read_to_string(path).map_err(|e| StudyError::Io {
        file: path.display().to_string(),
        message: e.to_string(),
    })?;
    load_study_str(&source, path)
}

/// Validates study text as if read from `path` (which locates the model and names the file in
/// diagnostics).
pub fn load_study_str(source: &str, path: &Path) -> Result<Study, StudyError> {
    let mut cx = Cx {
        file: Arc::from(path.display().to_string()),
        diags: Vec::new(),
    };
    let root = match yaml::parse(source) {
        Ok(n) => n,
        Err(e) => {
            cx.error(e.pos, "", e.message, Some("check the YAML syntax".into()));
            return Err(finish(cx));
        }
    };
    let Some(top) = cx.map(&root, "", Some(TOP_KEYS)) else {
        return Err(finish(cx));
    };
    let required = |cx: &mut Cx, key: &str, hint: &str| {
        if get(&top, key).is_none() {
            cx.error(
                root.pos,
                key,
                format!("missing required key '{key}'"),
                Some(hint.into()),
            );
        }
    };
    required(&mut cx, "study", "name the study, e.g. `study: table5`");
    required(&mut cx, "model", "the model file, relative to the study file");
    required(
        &mut cx,
        "outputs",
        "the outputs to evaluate, e.g. `driver_seat_vertical: {weighting: Wk}`",
    );
    required(&mut cx, "speeds_kmh", "e.g. `speeds_kmh: [40, 50, 60]`");
    required(&mut cx, "roads", "e.g. `paved: {road: \"iso8608:C\"}`");
    required(&mut cx, "loads", "e.g. `nominal: {set: {}}`");

    let name = get(&top, "study").and_then(|(_, n)| {
        let s = cx.string(n, "study")?;
        if is_identifier(&s) {
            Some(s)
        } else {
            cx.error(
                n.pos,
                "study",
                format!("'{s}' is not an identifier"),
                Some("use letters, digits and _".into()),
            );
            None
        }
    });
    let title = get(&top, "title").and_then(|(_, n)| cx.string(n, "title"));
    let description = get(&top, "description").and_then(|(_, n)| cx.string(n, "description"));

    // The model.
    let mut model_and_derivation: Option<(PathBuf, Model, Derivation)> = None;
    if let Some((_, node)) = get(&top, "model")
        && let Some(rel) = cx.string(node, "model")
    {
        let dir = path.parent().unwrap_or(Path::new(""));
        let model_path = dir.join(&rel);
        match load_file(&model_path) {
            Ok(model) => match derive(&model) {
                Ok(d) => model_and_derivation = Some((model_path, model, d)),
                Err(d) => cx.diags.extend(d.items),
            },
            Err(LoadError::Invalid(d)) => cx.diags.extend(d.items),
            Err(LoadError::Io { message, .. }) => cx.error(
                node.pos,
                "model",
                format!("cannot read the model '{}': {message}", model_path.display()),
                Some("the path is relative to the study file".into()),
            ),
        }
    }

    let outputs = match (&model_and_derivation, get(&top, "outputs")) {
        (Some((_, _, d)), Some((_, node))) => read_outputs(&mut cx, d, node),
        _ => Vec::new(),
    };

    let mut band = Band::ISO_2631;
    if let Some((_, node)) = get(&top, "band")
        && let Some(entries) = cx.map(node, "band", Some(&["lo_hz", "hi_hz"]))
    {
        let lo = get(&entries, "lo_hz").and_then(|(_, n)| cx.positive(n, "band.lo_hz", "Hz"));
        let hi = get(&entries, "hi_hz").and_then(|(_, n)| cx.positive(n, "band.hi_hz", "Hz"));
        match Band::new(lo.unwrap_or(band.lo_hz()), hi.unwrap_or(band.hi_hz())) {
            Ok(b) => band = b,
            Err(e) => cx.error(
                node.pos,
                "band",
                e.to_string(),
                Some("e.g. {lo_hz: 0.5, hi_hz: 80}".into()),
            ),
        }
    }

    let mut points = DEFAULT_POINTS;
    if let Some((_, node)) = get(&top, "grid")
        && let Some(entries) = cx.map(node, "grid", Some(&["points"]))
        && let Some((_, n)) = get(&entries, "points")
        && let Some(v) = cx.number(n, "grid.points", "a count")
    {
        if v.fract() == 0.0 && (MIN_POINTS as f64..=MAX_POINTS as f64).contains(&v) {
            points = v as usize;
        } else {
            cx.error(
                n.pos,
                "grid.points",
                format!("grid.points must be a whole number from {MIN_POINTS} to {MAX_POINTS}, got {v}"),
                None,
            );
        }
    }

    let mut speeds_kmh = Vec::new();
    if let Some((_, node)) = get(&top, "speeds_kmh") {
        match &node.value {
            Value::Seq(items) if !items.is_empty() => {
                for (i, item) in items.iter().enumerate() {
                    if let Some(v) = cx.positive(item, &format!("speeds_kmh[{i}]"), "the speed (km/h)") {
                        speeds_kmh.push(v);
                    }
                }
            }
            other => cx.error(
                node.pos,
                "speeds_kmh",
                format!(
                    "expected a non-empty list of speeds (km/h), found {}",
                    other.kind_name()
                ),
                None,
            ),
        }
    }

    let roads = get(&top, "roads").map_or_else(Vec::new, |(_, n)| read_roads(&mut cx, n));
    let loads = match (&model_and_derivation, get(&top, "loads")) {
        (Some((_, model, _)), Some((_, n))) => read_loads(&mut cx, model, n),
        _ => Vec::new(),
    };

    let reference = match get(&top, "reference") {
        Some((_, node)) if !outputs.is_empty() => {
            read_reference(&mut cx, node, &outputs, &roads, &loads, speeds_kmh.len())
        }
        _ => None,
    };

    let mut assumptions = Vec::new();
    if let Some((_, node)) = get(&top, "assumptions") {
        match &node.value {
            Value::Seq(items) => {
                for (i, item) in items.iter().enumerate() {
                    if let Some(s) = cx.string(item, &format!("assumptions[{i}]")) {
                        assumptions.push(s);
                    }
                }
            }
            other => cx.error(
                node.pos,
                "assumptions",
                format!("expected a list of strings, found {}", other.kind_name()),
                None,
            ),
        }
    }

    if !cx.diags.is_empty() {
        return Err(finish(cx));
    }
    let (Some(name), Some((model_path, model, derivation))) = (name, model_and_derivation) else {
        return Err(finish(cx));
    };
    Ok(Study {
        name,
        title,
        description,
        file: path.to_path_buf(),
        model_path,
        model,
        derivation,
        outputs,
        band,
        points,
        speeds_kmh,
        roads,
        loads,
        reference,
        assumptions,
    })
}

pub(crate) fn finish(cx: Cx) -> StudyError {
    let mut items = cx.diags;
    if items.is_empty() {
        // Unreachable in practice (every None above has reported); keep the error located.
        items.push(Diagnostic {
            severity: Severity::Error,
            file: cx.file,
            pos: Pos::default(),
            path: String::new(),
            message: "the study is incomplete".into(),
            hint: None,
        });
    }
    items.sort_by(|a, b| {
        (a.severity, &*a.file, a.pos.line, a.pos.column).cmp(&(
            b.severity,
            &*b.file,
            b.pos.line,
            b.pos.column,
        ))
    });
    items.dedup();
    StudyError::Invalid(Diagnostics { items })
}

fn read_outputs(cx: &mut Cx, d: &Derivation, node: &Node) -> Vec<StudyOutput> {
    let Some(entries) = cx.map(node, "outputs", None) else {
        return Vec::new();
    };
    if entries.is_empty() {
        cx.error(
            node.pos,
            "outputs",
            "no outputs listed",
            Some("name at least one model output".into()),
        );
    }
    let names: Vec<&str> = d.outputs.iter().map(|o| o.name.as_str()).collect();
    let mut out = Vec::new();
    for (key, value) in entries {
        let path = join("outputs", &key.name);
        let Some(index) = names.iter().position(|n| *n == key.name) else {
            let hint = did_you_mean(&key.name, names.iter().copied())
                .map(|s| format!("did you mean '{s}'?"))
                .or_else(|| Some(format!("the model's outputs: {}", names.join(", "))));
            cx.error(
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
            && let Some(fields) = cx.map(value, &path, Some(&["weighting"]))
            && let Some((_, w)) = get(&fields, "weighting")
            && let Some(text) = cx.string(w, &join(&path, "weighting"))
        {
            if text.eq_ignore_ascii_case("none") {
                weighting = None;
            } else if let Some(parsed) = Weighting::from_name(&text) {
                weighting = Some(parsed);
            } else {
                let all = ["Wk", "Wd", "Wf", "Wc", "We", "Wj", "none"];
                let hint = did_you_mean(&text, all)
                    .map(|s| format!("did you mean '{s}'?"))
                    .or_else(|| Some(format!("one of: {}", all.join(", "))));
                cx.error(
                    w.pos,
                    &join(&path, "weighting"),
                    format!("unknown weighting '{text}'"),
                    hint,
                );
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

fn read_roads(cx: &mut Cx, node: &Node) -> Vec<StudyRoad> {
    let Some(entries) = cx.map(node, "roads", None) else {
        return Vec::new();
    };
    if entries.is_empty() {
        cx.error(node.pos, "roads", "no roads listed", None);
    }
    let mut out = Vec::new();
    for (key, value) in entries {
        let path = join("roads", &key.name);
        if !is_identifier(&key.name) {
            cx.error(
                key.pos,
                &path,
                format!("road name '{}' is not an identifier", key.name),
                None,
            );
            continue;
        }
        let Some(fields) = cx.map(value, &path, Some(&["road", "label", "note"])) else {
            continue;
        };
        let label = get(&fields, "label").and_then(|(_, n)| cx.string(n, &join(&path, "label")));
        let note = get(&fields, "note").and_then(|(_, n)| cx.string(n, &join(&path, "note")));
        let Some((_, spec_node)) = get(&fields, "road") else {
            cx.error(
                value.pos,
                &join(&path, "road"),
                "missing required key 'road'",
                Some("e.g. road: \"iso8608:B\" or \"gd0=1e-4,w=2\"".into()),
            );
            continue;
        };
        let Some(spec) = cx.string(spec_node, &join(&path, "road")) else {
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
            Err(e) => cx.error(spec_node.pos, &join(&path, "road"), e.to_string(), None),
        }
    }
    out
}

fn read_loads(cx: &mut Cx, model: &Model, node: &Node) -> Vec<StudyLoad> {
    let Some(entries) = cx.map(node, "loads", None) else {
        return Vec::new();
    };
    if entries.is_empty() {
        cx.error(
            node.pos,
            "loads",
            "no loads listed",
            Some("a load with no overrides is `nominal: {set: {}}`".into()),
        );
    }
    let mut out = Vec::new();
    for (key, value) in entries {
        let path = join("loads", &key.name);
        if !is_identifier(&key.name) {
            cx.error(
                key.pos,
                &path,
                format!("load name '{}' is not an identifier", key.name),
                None,
            );
            continue;
        }
        let Some(fields) = cx.map(value, &path, Some(&["set", "label", "note"])) else {
            continue;
        };
        let label = get(&fields, "label").and_then(|(_, n)| cx.string(n, &join(&path, "label")));
        let note = get(&fields, "note").and_then(|(_, n)| cx.string(n, &join(&path, "note")));
        let mut params = model.default_parameters();
        let mut overrides = Vec::new();
        let mut ok = true;
        if let Some((_, set)) = get(&fields, "set") {
            let set_path = join(&path, "set");
            if let Some(items) = cx.map(set, &set_path, None) {
                for (pk, pv) in items {
                    let p_path = join(&set_path, &pk.name);
                    let Some(text) = cx.string(pv, &p_path) else {
                        ok = false;
                        continue;
                    };
                    match params.apply(&format!("{}={text}", pk.name)) {
                        Ok(()) => overrides.push((pk.name.clone(), text)),
                        Err(e) => {
                            ok = false;
                            match &e {
                                SetError::Unknown { name, suggestion } => cx.error(
                                    pk.pos,
                                    &p_path,
                                    format!("unknown parameter '{name}' (not in the model)"),
                                    suggestion
                                        .as_ref()
                                        .map(|s| format!("did you mean '{s}'?"))
                                        .or_else(|| {
                                            Some("loads override the model's base parameters".into())
                                        }),
                                ),
                                _ => cx.error(pv.pos, &p_path, e.to_string(), None),
                            }
                        }
                    }
                }
            } else {
                ok = false;
            }
        }
        if ok {
            let bad = model.non_positive_fields(&params);
            for (field, what, v) in bad {
                cx.error(
                    value.pos,
                    &path,
                    format!(
                        "with this load, {what} '{}' at {} is {v}, but must be positive",
                        field.text, field.path
                    ),
                    None,
                );
                ok = false;
            }
        }
        if ok {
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
    cx: &mut Cx,
    node: &Node,
    outputs: &[StudyOutput],
    roads: &[StudyRoad],
    loads: &[StudyLoad],
    speeds: usize,
) -> Option<Reference> {
    let entries = cx.map(
        node,
        "reference",
        Some(&["source", "output", "quantity", "values"]),
    )?;
    let source = match get(&entries, "source") {
        Some((_, n)) => cx.string(n, "reference.source")?,
        None => {
            cx.error(
                node.pos,
                "reference.source",
                "missing required key 'source'",
                Some("where the values are published, e.g. \"Table 5\"".into()),
            );
            return None;
        }
    };
    let (out_key, out_node) = match get(&entries, "output") {
        Some(e) => e,
        None => {
            cx.error(
                node.pos,
                "reference.output",
                "missing required key 'output'",
                Some("one of the study's outputs".into()),
            );
            return None;
        }
    };
    let _ = out_key;
    let out_name = cx.string(out_node, "reference.output")?;
    let Some(output) = outputs.iter().position(|o| o.name == out_name) else {
        let hint = did_you_mean(&out_name, outputs.iter().map(|o| o.name.as_str()))
            .map(|s| format!("did you mean '{s}'?"))
            .or_else(|| Some("the reference output must be listed under `outputs:`".into()));
        cx.error(
            out_node.pos,
            "reference.output",
            format!("unknown output '{out_name}' (not among the study's outputs)"),
            hint,
        );
        return None;
    };
    let quantity = match get(&entries, "quantity") {
        None => Quantity::WeightedRms,
        Some((_, n)) => cx.choose(
            n,
            "reference.quantity",
            "quantity",
            &[("weighted_rms", Quantity::WeightedRms), ("rms", Quantity::Rms)],
        )?,
    };
    let mut values = vec![vec![vec![None; speeds]; loads.len()]; roads.len()];
    let Some((_, vnode)) = get(&entries, "values") else {
        cx.error(
            node.pos,
            "reference.values",
            "missing required key 'values'",
            Some("road → load → one value per speed".into()),
        );
        return None;
    };
    let road_entries = cx.map(vnode, "reference.values", None)?;
    for (rk, rv) in road_entries {
        let rpath = join("reference.values", &rk.name);
        let Some(ri) = roads.iter().position(|r| r.name == rk.name) else {
            let hint = did_you_mean(&rk.name, roads.iter().map(|r| r.name.as_str()))
                .map(|s| format!("did you mean '{s}'?"));
            cx.error(
                rk.pos,
                &rpath,
                format!("unknown road '{}'", rk.name),
                hint.or(Some("roads are declared under `roads:`".into())),
            );
            continue;
        };
        let Some(load_entries) = cx.map(rv, &rpath, None) else {
            continue;
        };
        for (lk, lv) in load_entries {
            let lpath = join(&rpath, &lk.name);
            let Some(li) = loads.iter().position(|l| l.name == lk.name) else {
                let hint = did_you_mean(&lk.name, loads.iter().map(|l| l.name.as_str()))
                    .map(|s| format!("did you mean '{s}'?"));
                cx.error(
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
                        values[ri][li][si] =
                            cx.positive(item, &format!("{lpath}[{si}]"), "a reference value");
                    }
                }
                Value::Seq(items) => cx.error(
                    lv.pos,
                    &lpath,
                    format!("{} values for {speeds} speeds", items.len()),
                    Some("give one value per entry of `speeds_kmh`, in the same order".into()),
                ),
                other => cx.error(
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
