//! The variation part of a study file: design variables, sampling, objective, constraints and
//! optimiser settings, validated against the study's model with every problem located.
//!
//! ```yaml
//! # ... the study keys (model, outputs, roads, loads, speeds_kmh, band, grid) ...
//! variables:                     # design variables; each sets one or more model parameters
//!   k_drive:
//!     set: [k_2, k_3]            # both drive axles get the same value
//!     range: [0.6 MN/m, 2.5 MN/m]   # or a value without a unit, in SI
//!     scale: log                 # lin (default) | log
//!     label: "Drive axle spring rate"
//!   seat_x: {set: [seat_x], values: [0.8 m, 1.0 m, 1.2 m]}           # a list
//!   m_s: {set: [m_s], distribution: {normal: {mean: 30 t, sd: 3 t}}}   # for sweeps only
//! sampling: {method: halton, samples: 512, seed: 7}   # grid | lhs | halton | random
//!                                                     # grid takes `levels: 5` instead
//! objective:
//!   output: driver_seat_vertical # one of the study's outputs
//!   quantity: weighted_rms       # weighted_rms (default) | rms
//!   aggregate: mean              # mean (weighted by the case weights) | worst
//!   only:                        # which cases (default: every road × load × speed)
//!     - {road: paved}                             # omitted keys match every value; the union
//!   weights:                     # their weights in the mean (default 1; later items win)
//!     - {road: paved, load: high, weight: 2}
//!   # cases: [...]               # older form: selects *and* weights (warned about)
//! constraints:                   # each: the worst value over the objective's cases
//!   suspension_travel: {measure: rms, outputs: "suspension_deflection_*", max: 20 mm}
//!   tire_load: {measure: dynamic_load_coefficient, outputs: "tire_force_*", max: 0.25}
//!   static_deflection: {measure: static, outputs: "suspension_deflection_*", max: 150 mm}
//! optimizer: {starts: 8, max_evaluations: 300, tolerance: 1e-4, seed: 1}
//! ```
//!
//! Conventions. A variable's value is SI. Every variable maps a unit coordinate `u ∈ [0, 1]` to
//! its value: a range linearly (`lo + u (hi − lo)`) or logarithmically (`lo (hi/lo)^u`); a list
//! by `values[⌊u n⌋]` (the last for `u = 1`); a distribution by its inverse CDF at `u` (clamped
//! to `[1e-9, 1 − 1e-9]` so the tails stay finite). Samplers and the optimiser work on `u`.
//! Variables apply on top of the model's values and are applied before each load's overrides,
//! so a variable may not set a parameter that a load sets.

use ridegen_model_spec::derive::Derivation;
use ridegen_model_spec::diagnostics::{Diagnostic, Severity};
use ridegen_model_spec::reader::{Map, Reader, join, suggestion};
use ridegen_model_spec::spec::Model;
use ridegen_model_spec::units::{Dimension, Unit};
use ridegen_model_spec::yaml::{Node, Pos, Value};
use std::path::Path;
use std::sync::Arc;

use super::sample::inverse_normal_cdf;
use crate::number::echo;
use crate::study::{
    Base, Quantity, Study, StudyError, finish_with_warnings, lists_nothing, read_base, read_source, read_top,
};

/// How a range is traversed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// `lo + u (hi − lo)`.
    Linear,
    /// `lo (hi/lo)^u`; both bounds positive.
    Log,
}

/// The values a design variable takes.
#[derive(Debug, Clone, PartialEq)]
pub enum Domain {
    /// A closed interval.
    Range {
        /// Lower bound (SI).
        lo: f64,
        /// Upper bound (SI).
        hi: f64,
        /// Traversal.
        scale: Scale,
    },
    /// A list of values.
    Values(Vec<f64>),
    /// A normal distribution.
    Normal {
        /// Mean (SI).
        mean: f64,
        /// Standard deviation (SI).
        sd: f64,
    },
    /// A log-normal distribution: `ln x ~ N(ln median, sigma²)`.
    LogNormal {
        /// Median (SI).
        median: f64,
        /// Standard deviation of `ln x`.
        sigma: f64,
    },
}

/// Tail clamp of distributions' unit coordinate.
const TAIL: f64 = 1e-9;

/// A design variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Name (key).
    pub name: String,
    /// Label for reports.
    pub label: String,
    /// The model parameters it sets.
    pub parameters: Vec<String>,
    /// Its values.
    pub domain: Domain,
    /// The SI unit of its parameters.
    pub unit: String,
    /// The model's value of its first parameter (the baseline).
    pub baseline: f64,
}

impl Variable {
    /// The value at unit coordinate `u ∈ [0, 1]`.
    pub fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        match &self.domain {
            Domain::Range { lo, hi, scale } => match scale {
                Scale::Linear => lo + u * (hi - lo),
                Scale::Log => lo * (hi / lo).powf(u),
            },
            Domain::Values(v) => v[((u * v.len() as f64) as usize).min(v.len() - 1)],
            Domain::Normal { mean, sd } => mean + sd * inverse_normal_cdf(u.clamp(TAIL, 1.0 - TAIL)),
            Domain::LogNormal { median, sigma } => {
                median * (sigma * inverse_normal_cdf(u.clamp(TAIL, 1.0 - TAIL))).exp()
            }
        }
    }

    /// The unit coordinate of `value` for a range (the inverse of [`Variable::value`]), clamped
    /// to `[0, 1]`; `None` for lists and distributions.
    pub fn unit_coordinate(&self, value: f64) -> Option<f64> {
        match &self.domain {
            Domain::Range { lo, hi, scale } => Some(
                match scale {
                    Scale::Linear => (value - lo) / (hi - lo),
                    Scale::Log => (value / lo).ln() / (hi / lo).ln(),
                }
                .clamp(0.0, 1.0),
            ),
            _ => None,
        }
    }

    /// Whether the optimiser can move it (a range).
    pub fn is_range(&self) -> bool {
        matches!(self.domain, Domain::Range { .. })
    }

    /// The number of grid levels it has by itself (a list's length), if any.
    pub fn natural_levels(&self) -> Option<usize> {
        match &self.domain {
            Domain::Values(v) => Some(v.len()),
            _ => None,
        }
    }
}

/// How the sweep's variants are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Every combination of `levels` per range or distribution variable (lists: every value).
    Grid,
    /// Latin hypercube.
    LatinHypercube,
    /// Scrambled Halton low-discrepancy sequence.
    Halton,
    /// Independent uniform samples.
    Random,
}

impl Method {
    /// As written in study files.
    pub fn name(self) -> &'static str {
        match self {
            Method::Grid => "grid",
            Method::LatinHypercube => "lhs",
            Method::Halton => "halton",
            Method::Random => "random",
        }
    }
}

/// Sweep settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sampling {
    /// Design.
    pub method: Method,
    /// Samples (not for grids).
    pub samples: usize,
    /// Levels per range/distribution variable (grids).
    pub levels: usize,
    /// Seed.
    pub seed: u64,
}

/// How the objective combines its cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Aggregate {
    /// Weighted mean.
    Mean,
    /// Largest value (weights ignored except zero, which drops a case).
    Worst,
}

impl Aggregate {
    /// As written in study files.
    pub fn name(self) -> &'static str {
        match self {
            Aggregate::Mean => "mean",
            Aggregate::Worst => "worst",
        }
    }
}

/// One case of the objective: indices into the study's roads, loads and speeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaseRef {
    /// Road.
    pub road: usize,
    /// Load.
    pub load: usize,
    /// Speed.
    pub speed: usize,
    /// Weight (positive).
    pub weight: f64,
}

/// What is minimised.
#[derive(Debug, Clone, PartialEq)]
pub struct Objective {
    /// Index into [`Study::outputs`].
    pub output: usize,
    /// Weighted or plain r.m.s.
    pub quantity: Quantity,
    /// Mean or worst.
    pub aggregate: Aggregate,
    /// The cases, in study order (road, load, speed).
    pub cases: Vec<CaseRef>,
}

impl Objective {
    /// A case's name, `road/load/speed` (the sweep CSV's column and the reports' label).
    pub fn case_label(&self, study: &Study, i: usize) -> String {
        let c = &self.cases[i];
        format!(
            "{}/{}/{}",
            study.roads[c.road].name, study.loads[c.load].name, study.speeds_kmh[c.speed]
        )
    }

    /// Whether the objective uses every case of the study, each with weight 1.
    pub fn uses_every_case_equally(&self, study: &Study) -> bool {
        self.cases.len() == study.roads.len() * study.loads.len() * study.speeds_kmh.len()
            && self.cases.iter().all(|c| c.weight == 1.0)
    }
}

/// What a constraint measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// Unweighted r.m.s. over the band, in the output's unit.
    Rms,
    /// R.m.s. over the band divided by the output's magnitude at static equilibrium (for a
    /// dynamic tire force: the static wheel load), dimensionless.
    DynamicLoadCoefficient,
    /// The output's value at static equilibrium under gravity, in the output's unit (for a
    /// suspension deflection: the static deflection from the unloaded length).
    Static,
}

impl Measure {
    /// As written in study files.
    pub fn name(self) -> &'static str {
        match self {
            Measure::Rms => "rms",
            Measure::DynamicLoadCoefficient => "dynamic_load_coefficient",
            Measure::Static => "static",
        }
    }
}

/// A constraint `min ≤ worst value ≤ max` over the listed outputs and the objective's cases
/// (static measures: over the loads those cases use; the magnitude is taken).
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// Name (key).
    pub name: String,
    /// Measure.
    pub measure: Measure,
    /// Model outputs: `(name, index)`.
    pub outputs: Vec<(String, usize)>,
    /// Upper limit (SI or dimensionless).
    pub max: Option<f64>,
    /// Lower limit (static measures only).
    pub min: Option<f64>,
    /// Unit of the limits, for reports.
    pub unit: String,
}

/// Optimiser settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimizerSettings {
    /// Nelder–Mead starts: the baseline and `starts − 1` scrambled-Halton points.
    pub starts: usize,
    /// Evaluations per start.
    pub max_evaluations: usize,
    /// Simplex size at convergence, as a fraction of each range.
    pub tolerance: f64,
    /// Seed of the start points.
    pub seed: u64,
}

impl Default for OptimizerSettings {
    fn default() -> Self {
        OptimizerSettings {
            starts: 6,
            max_evaluations: 300,
            tolerance: 1e-4,
            seed: 1,
        }
    }
}

/// A study with its variation sections.
#[derive(Debug, Clone)]
pub struct VariationStudy {
    /// The base study (model, outputs, cases).
    pub study: Study,
    /// Design variables.
    pub variables: Vec<Variable>,
    /// Sweep settings (required by `sweep`).
    pub sampling: Option<Sampling>,
    /// The objective.
    pub objective: Objective,
    /// Constraints.
    pub constraints: Vec<Constraint>,
    /// Optimiser settings.
    pub optimizer: OptimizerSettings,
    /// FNV-1a hash of the study and model files' bytes: identifies the run for `--resume` and
    /// `merge`.
    pub fingerprint: u64,
    /// What the reader warned about (located), for the commands to print.
    pub warnings: Vec<Diagnostic>,
}

/// FNV-1a, 64 bit: a stable fingerprint of the inputs (not cryptographic; it guards against
/// resuming or merging runs of a different study by mistake).
pub fn fnv1a(bytes: &[u8], mut hash: u64) -> u64 {
    for b in bytes {
        hash ^= u64::from(*b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

/// FNV-1a's offset basis.
pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// Reads a study file with its variation sections.
pub fn load_variation(path: &Path) -> Result<VariationStudy, StudyError> {
    let source = read_source(path)?;
    load_variation_str(&source, path)
}

/// A variation study scales one road spectrum shape (waviness and band) by each road's
/// Gd(n0): a road of another shape is an error at its `road:`.
fn one_road_shape(r: &mut Reader, base: &crate::study::Base, top: &ridegen_model_spec::reader::Map) {
    let Some(first) = base.roads.first() else { return };
    let shape =
        |p: &ridegen_runtime::road::RoadProfile| ridegen_runtime::road::RoadProfile { gd_n0: 1.0, ..*p };
    let Some(ridegen_model_spec::yaml::Node {
        value: ridegen_model_spec::yaml::Value::Map(entries),
        ..
    }) = top.get("roads")
    else {
        return;
    };
    for road in &base.roads[1..] {
        if shape(&road.profile) == shape(&first.profile) {
            continue;
        }
        let pos = entries
            .iter()
            .find(|(k, _)| k.name == road.name)
            .map(|(k, v)| match &v.value {
                ridegen_model_spec::yaml::Value::Map(fields) => fields
                    .iter()
                    .find(|(k, _)| k.name == "road")
                    .map_or(k.pos, |(_, n)| n.pos),
                _ => k.pos,
            })
            .unwrap_or_default();
        r.error(
            pos,
            &format!("roads.{}.road", road.name),
            format!(
                "road '{}' has another spectrum shape (waviness, band) than '{}'; a variation study scales one shape by each road's Gd(n0)",
                road.name, first.name
            ),
            Some("give every road the same waviness and band".into()),
        );
    }
}

/// As [`load_variation`], from text read from `path`. The base study and its variation
/// sections are read from one tree by one reader, so problems in both are reported together.
pub fn load_variation_str(source: &str, path: &Path) -> Result<VariationStudy, StudyError> {
    let file = path.display().to_string();
    let mut r = Reader::new(&file, source);
    let read = r.parse().and_then(|root| {
        let top = read_top(&mut r, &root)?;
        let base = read_base(&mut r, &top, path);
        one_road_shape(&mut r, &base, &top);
        let variation = read_variation(&mut r, &base, &top);
        Some((base.into_study(path)?, variation?))
    });
    let ((study, (variables, sampling, objective, constraints, optimizer)), warnings) =
        finish_with_warnings(r, read)?;
    // The model was read (and checked) when the study was loaded.
    let model_bytes = ridegen_model_spec::source::read_source(&study.model_path)
        .map(String::into_bytes)
        .unwrap_or_default();
    let fingerprint = fnv1a(&model_bytes, fnv1a(source.as_bytes(), FNV_OFFSET));
    Ok(VariationStudy {
        study,
        variables,
        sampling,
        objective,
        constraints,
        optimizer,
        fingerprint,
        warnings,
    })
}

/// The variation sections, as read.
type Sections = (
    Vec<Variable>,
    Option<Sampling>,
    Objective,
    Vec<Constraint>,
    OptimizerSettings,
);

/// Reads the variation sections against what the base part gave. Those that are checked
/// against the model (variables, objective, constraints) are skipped when the model did not
/// load: its own problems are reported instead.
fn read_variation(r: &mut Reader, base: &Base, top: &Map) -> Option<Sections> {
    let (variables, objective, constraints) = match (base.model(), base.derivation()) {
        (Some(model), Some(derivation)) => (
            top.get("variables")
                .map_or_else(Vec::new, |node| read_variables(r, base, model, node)),
            read_objective(r, base, top.get("objective"), top.pos),
            top.get("constraints")
                .map_or_else(Vec::new, |node| read_constraints(r, derivation, node)),
        ),
        _ => (Vec::new(), None, Vec::new()),
    };
    let sampling = top.get("sampling").and_then(|n| read_sampling(r, n, &variables));
    let optimizer = top
        .get("optimizer")
        .map_or_else(OptimizerSettings::default, |node| read_optimizer(r, node));
    Some((variables, sampling, objective?, constraints, optimizer))
}

/// The SI value of `node` for a model parameter: a number in SI, or text `VALUE UNIT` checked
/// against the parameter's dimension.
fn parameter_value(r: &mut Reader, model: &Model, parameter: &str, node: &Node, path: &str) -> Option<f64> {
    let dimension = model
        .parameters
        .iter()
        .find(|p| p.name == parameter)
        .map_or(Dimension::NONE, |p| p.dimension);
    r.quantity(node, path, dimension, &format!("parameter '{parameter}'"))
}

/// A constraint limit in `si_unit` (an output's unit, or `1`): a number, or `VALUE UNIT` of
/// the same dimension.
fn limit(r: &mut Reader, node: &Node, path: &str, si_unit: &str) -> Option<f64> {
    let dimension = Unit::parse(si_unit).map_or(Dimension::NONE, |u| u.dimension);
    r.quantity(node, path, dimension, "this limit")
}

fn read_variables(r: &mut Reader, study: &Base, model: &Model, node: &Node) -> Vec<Variable> {
    let entries = r.named(node, "variables", "variable");
    if lists_nothing(node) {
        r.error(node.pos, "variables", "no variables listed", None);
    }
    let names = model.default_parameters().names().to_vec();
    let mut taken: Vec<(String, String)> = Vec::new(); // (parameter, variable)
    let mut out = Vec::new();
    for (key, value) in entries {
        let path = join("variables", &key.name);
        let Some(fields) = r.mapping(
            value,
            &path,
            &["set", "range", "scale", "values", "distribution", "label"],
            &[],
        ) else {
            continue;
        };
        let label = fields
            .entry("label")
            .and_then(|(_, n)| r.string(n, &join(&path, "label")))
            .unwrap_or_else(|| key.name.clone());
        // The parameters.
        let mut parameters = Vec::new();
        let set_hint = format!(
            "the model parameters this variable sets, e.g. `set: [{}]`",
            key.name
        );
        match r.require(&fields, "set", Some(&set_hint)) {
            None => {}
            Some(set) => {
                let set_path = join(&path, "set");
                let items: Vec<&Node> = match &set.value {
                    Value::Seq(items) => items.iter().collect(),
                    _ => vec![set],
                };
                if items.is_empty() {
                    r.error(set.pos, &set_path, "the list of parameters is empty", None);
                }
                for (i, item) in items.into_iter().enumerate() {
                    let item_path = format!("{set_path}[{i}]");
                    let Some(p) = r.string(item, &item_path) else {
                        continue;
                    };
                    if !names.contains(&p) {
                        let hint = suggestion(&p, names.iter().map(String::as_str))
                            .or_else(|| Some("variables set the model's base parameters".into()));
                        r.error(
                            item.pos,
                            &item_path,
                            format!("unknown parameter '{p}' (not in the model)"),
                            hint,
                        );
                        continue;
                    }
                    if let Some((_, other)) = taken.iter().find(|(q, _)| *q == p) {
                        r.error(
                            item.pos,
                            &item_path,
                            format!("parameter '{p}' is already set by variable '{other}'"),
                            Some("each parameter belongs to at most one variable".into()),
                        );
                        continue;
                    }
                    if let Some(load) = study
                        .loads
                        .iter()
                        .find(|l| l.overrides.iter().any(|(n, _)| *n == p))
                    {
                        r.error(
                            item.pos,
                            &item_path,
                            format!(
                                "parameter '{p}' is set by load '{}', which would override the variable",
                                load.name
                            ),
                            Some("vary it through the loads, or remove it from the load".into()),
                        );
                        continue;
                    }
                    taken.push((p.clone(), key.name.clone()));
                    parameters.push(p);
                }
            }
        }
        let Some(first) = parameters.first().cloned() else {
            continue;
        };
        let defaults = model.default_parameters();
        let baseline = defaults.get(&first).unwrap_or(f64::NAN);
        let unit = model
            .parameters
            .iter()
            .find(|p| p.name == first)
            .map(|p| p.dimension.si_unit())
            .unwrap_or_default();
        // Mixed dimensions would make one value meaningless for some of the parameters.
        for p in &parameters[1..] {
            let dim = |n: &str| model.parameters.iter().find(|q| q.name == n).map(|q| q.dimension);
            if dim(p) != dim(&first) {
                r.error(
                    value.pos,
                    &join(&path, "set"),
                    format!("parameters '{first}' and '{p}' have different dimensions"),
                    Some("one variable sets one value; group parameters of the same kind".into()),
                );
            }
        }
        let kinds: Vec<&str> = ["range", "values", "distribution"]
            .into_iter()
            .filter(|k| fields.entry(k).is_some())
            .collect();
        if kinds.len() != 1 {
            r.error(
                value.pos,
                &path,
                if kinds.is_empty() {
                    "a variable needs one of 'range', 'values' or 'distribution'".to_string()
                } else {
                    format!(
                        "a variable takes one of 'range', 'values' or 'distribution', not {}",
                        kinds.join(" and ")
                    )
                },
                Some("e.g. `range: [100 kN/m, 400 kN/m]`".into()),
            );
            continue;
        }
        let scale = match fields.entry("scale") {
            None => Scale::Linear,
            Some((_, n)) => r
                .choose(
                    n,
                    &join(&path, "scale"),
                    "scale",
                    &[
                        ("lin", Scale::Linear),
                        ("log", Scale::Log),
                        ("linear", Scale::Linear),
                    ],
                )
                .unwrap_or(Scale::Linear),
        };
        let domain = if let Some((_, range)) = fields.entry("range") {
            let rp = join(&path, "range");
            let Some(items) = r.list(range, &rp, "two bounds") else {
                continue;
            };
            if items.len() != 2 {
                r.error(
                    range.pos,
                    &rp,
                    format!("a range has two bounds [lower, upper], got {}", items.len()),
                    None,
                );
                continue;
            }
            let lo = parameter_value(r, model, &first, &items[0], &format!("{rp}[0]"));
            let hi = parameter_value(r, model, &first, &items[1], &format!("{rp}[1]"));
            let (Some(lo), Some(hi)) = (lo, hi) else {
                continue;
            };
            if lo >= hi {
                r.error(
                    range.pos,
                    &rp,
                    if lo == hi {
                        format!("the range is empty: both bounds are {lo} {unit}")
                    } else {
                        format!("the lower bound {lo} {unit} is above the upper bound {hi} {unit}")
                    },
                    Some("write [lower, upper] with lower < upper".into()),
                );
                continue;
            }
            if scale == Scale::Log && lo <= 0.0 {
                r.error(
                    range.pos,
                    &rp,
                    format!("a log range needs positive bounds, got {lo} {unit}"),
                    None,
                );
                continue;
            }
            // The design computes `lo + u (hi − lo)` or `lo (hi/lo)^u`: the span must be finite.
            let span = if scale == Scale::Log { hi / lo } else { hi - lo };
            if !span.is_finite() {
                r.error(
                    range.pos,
                    &rp,
                    format!(
                        "the range [{lo:e}, {hi:e}] {unit} spans beyond what f64 holds (its {} is {span})",
                        if scale == Scale::Log { "ratio" } else { "width" }
                    ),
                    Some("narrow the range".into()),
                );
                continue;
            }
            Domain::Range { lo, hi, scale }
        } else if let Some((_, values)) = fields.entry("values") {
            let vp = join(&path, "values");
            let Some(items) = r.list(values, &vp, "values") else {
                continue;
            };
            let parsed: Vec<Option<f64>> = items
                .iter()
                .enumerate()
                .map(|(i, n)| parameter_value(r, model, &first, n, &format!("{vp}[{i}]")))
                .collect();
            if parsed.iter().any(Option::is_none) {
                continue;
            }
            Domain::Values(parsed.into_iter().flatten().collect())
        } else {
            let Some((_, dist)) = fields.entry("distribution") else {
                continue;
            };
            let dp = join(&path, "distribution");
            let Some(d) = r.mapping(dist, &dp, &["normal", "lognormal", "uniform"], &[]) else {
                continue;
            };
            let Some((dk, dn)) = d.iter().next() else {
                r.error(dist.pos, &dp, "expected one of normal, lognormal, uniform", None);
                continue;
            };
            let dpath = join(&dp, &dk.name);
            match dk.name.as_str() {
                "uniform" => {
                    let Some(items) = r.list(dn, &dpath, "two bounds") else {
                        continue;
                    };
                    if items.len() != 2 {
                        r.error(dn.pos, &dpath, "uniform takes [lower, upper]", None);
                        continue;
                    }
                    let lo = parameter_value(r, model, &first, &items[0], &format!("{dpath}[0]"));
                    let hi = parameter_value(r, model, &first, &items[1], &format!("{dpath}[1]"));
                    let (Some(lo), Some(hi)) = (lo, hi) else {
                        continue;
                    };
                    if lo >= hi {
                        r.error(
                            dn.pos,
                            &dpath,
                            format!("lower bound {lo} is not below upper bound {hi}"),
                            None,
                        );
                        continue;
                    }
                    Domain::Range {
                        lo,
                        hi,
                        scale: Scale::Linear,
                    }
                }
                "normal" => {
                    let Some(f) = r.mapping(dn, &dpath, &["mean", "sd"], &[]) else {
                        continue;
                    };
                    let mean = f
                        .entry("mean")
                        .and_then(|(_, n)| parameter_value(r, model, &first, n, &join(&dpath, "mean")));
                    let sd = f
                        .entry("sd")
                        .and_then(|(_, n)| parameter_value(r, model, &first, n, &join(&dpath, "sd")));
                    match (mean, sd) {
                        (Some(mean), Some(sd)) if sd > 0.0 => Domain::Normal { mean, sd },
                        (Some(_), Some(sd)) => {
                            r.error(dn.pos, &dpath, format!("sd must be positive, got {sd}"), None);
                            continue;
                        }
                        _ => {
                            r.error(dn.pos, &dpath, "normal takes {mean, sd}", None);
                            continue;
                        }
                    }
                }
                _ => {
                    let Some(f) = r.mapping(dn, &dpath, &["median", "sigma"], &[]) else {
                        continue;
                    };
                    let median = f
                        .entry("median")
                        .and_then(|(_, n)| parameter_value(r, model, &first, n, &join(&dpath, "median")));
                    let sigma = f
                        .entry("sigma")
                        .and_then(|(_, n)| r.positive(n, &join(&dpath, "sigma"), "σ of ln x"));
                    match (median, sigma) {
                        (Some(median), Some(sigma)) if median > 0.0 => Domain::LogNormal { median, sigma },
                        _ => {
                            r.error(dn.pos, &dpath, "lognormal takes {median > 0, sigma > 0}", None);
                            continue;
                        }
                    }
                }
            }
        };
        if fields.entry("scale").is_some() && !matches!(domain, Domain::Range { .. }) {
            let (k, n) = fields
                .entry("scale")
                .map(|(k, n)| (k.pos, n))
                .unwrap_or((value.pos, value));
            let _ = n;
            r.error(k, &join(&path, "scale"), "'scale' applies to ranges only", None);
        }
        let variable = Variable {
            name: key.name.clone(),
            label,
            parameters,
            domain,
            unit,
            baseline,
        };
        if let Some((_, _, d)) = &study.model {
            refuse_invalid_ends(r, d, &variable, &fields, &path);
        }
        out.push(variable);
    }
    out
}

/// The ends of a variable's values — a range's bounds, every listed value, a distribution's
/// extreme quantiles — validated as `--set` validates a value (the front door's checks), each
/// refusal located at the variable's `range:` (`values:`, `distribution:`) with the model
/// file's place in the message: a sweep over `[-10 N/mm, 40 N/mm]` of a spring's stiffness is
/// refused here, not run on a negative spring.
fn refuse_invalid_ends(r: &mut Reader, d: &Derivation, v: &Variable, fields: &Map, path: &str) {
    let Some((key, node)) = ["range", "values", "distribution"]
        .iter()
        .find_map(|k| fields.entry(k))
    else {
        return;
    };
    let at = join(path, &key.name);
    let ends: Vec<(String, f64)> = match &v.domain {
        Domain::Range { lo, hi, .. } => vec![("lower bound".into(), *lo), ("upper bound".into(), *hi)],
        Domain::Values(values) => values
            .iter()
            .enumerate()
            .map(|(i, x)| (format!("value [{i}]"), *x))
            .collect(),
        Domain::Normal { .. } | Domain::LogNormal { .. } => vec![
            ("lowest quantile".into(), v.value(0.0)),
            ("highest quantile".into(), v.value(1.0)),
        ],
    };
    for (which, value) in ends {
        let mut params = d.model.default_parameters();
        for p in &v.parameters {
            let _ = params.set(p, value);
        }
        let origin = |name: &str| {
            v.parameters.iter().any(|p| p == name).then(|| {
                format!(
                    "variable '{}' at its {which}, {}",
                    v.name,
                    ridegen_model_spec::derive::short(value)
                )
            })
        };
        if let Err(crate::front::Refusal::Invalid(diags)) = crate::front::check(d, &params, &origin) {
            for diag in diags.items.into_iter().filter(|x| x.severity == Severity::Error) {
                r.error(
                    node.pos,
                    &at,
                    format!(
                        "{} (in the model: {}:{}:{}, {})",
                        diag.message, diag.file, diag.pos.line, diag.pos.column, diag.path
                    ),
                    Some("keep the variable's values where the model is valid".into()),
                );
            }
        }
    }
}

/// The largest sweep accepted (variants), so a typo cannot ask for years of work.
pub const MAX_SAMPLES: usize = 100_000_000;

fn read_sampling(r: &mut Reader, node: &Node, variables: &[Variable]) -> Option<Sampling> {
    let fields = r.mapping(node, "sampling", &["method", "samples", "levels", "seed"], &[])?;
    let method = match fields.entry("method") {
        None => {
            r.require(&fields, "method", Some("grid, lhs, halton or random"));
            return None;
        }
        Some((_, n)) => r.choose(
            n,
            "sampling.method",
            "sampling method",
            &[
                ("grid", Method::Grid),
                ("lhs", Method::LatinHypercube),
                ("halton", Method::Halton),
                ("random", Method::Random),
                ("latin_hypercube", Method::LatinHypercube),
            ],
        )?,
    };
    let seed = match fields.entry("seed") {
        None => 0,
        Some((_, n)) => {
            let v = r.number(n, "sampling.seed", "a seed")?;
            if v.fract() != 0.0 || v < 0.0 || v > 2f64.powi(53) {
                r.error(
                    n.pos,
                    "sampling.seed",
                    format!("a seed is a whole number from 0 to 2^53, got {v}"),
                    None,
                );
                return None;
            }
            v as u64
        }
    };
    let samples = match (method, fields.entry("samples")) {
        (Method::Grid, Some((k, _))) => {
            r.error(
                k.pos,
                "sampling.samples",
                "a grid's size follows from its levels",
                Some("use `levels: N`".into()),
            );
            return None;
        }
        (Method::Grid, None) => 0,
        (_, None) => {
            r.require(&fields, "samples", Some("e.g. `samples: 512`"));
            return None;
        }
        (_, Some((_, n))) => r.count(n, "sampling.samples", 1..=MAX_SAMPLES)?,
    };
    let levels = match (method, fields.entry("levels")) {
        (Method::Grid, Some((_, n))) => r.count(n, "sampling.levels", 1..=10_000)?,
        (Method::Grid, None) => 5,
        (_, Some((k, _))) => {
            r.error(
                k.pos,
                "sampling.levels",
                "'levels' applies to grids only",
                Some("use `samples: N`".into()),
            );
            return None;
        }
        (_, None) => 0,
    };
    if method == Method::Grid {
        let mut total: usize = 1;
        for v in variables {
            total = total.saturating_mul(v.natural_levels().unwrap_or(levels));
        }
        if total > MAX_SAMPLES {
            r.error(
                node.pos,
                "sampling",
                format!("the grid has {total} variants, more than {MAX_SAMPLES}"),
                Some("use fewer levels, or lhs/halton sampling".into()),
            );
            return None;
        }
    }
    Some(Sampling {
        method,
        samples,
        levels,
        seed,
    })
}

fn read_objective(r: &mut Reader, study: &Base, node: Option<&Node>, root: Pos) -> Option<Objective> {
    let all_cases = || {
        let mut v = Vec::new();
        for road in 0..study.roads.len() {
            for load in 0..study.loads.len() {
                for speed in 0..study.speeds_kmh.len() {
                    v.push(CaseRef {
                        road,
                        load,
                        speed,
                        weight: 1.0,
                    });
                }
            }
        }
        v
    };
    let Some(node) = node else {
        // Default: the first output, weighted r.m.s., mean over every case.
        if study.outputs.is_empty() {
            // The outputs' own problems are reported; without the first output there is no
            // default objective.
            if study.declared_outputs.is_empty() {
                r.error(root, "", "missing required key 'objective'", None);
            }
            return None;
        }
        return Some(Objective {
            output: 0,
            quantity: Quantity::WeightedRms,
            aggregate: Aggregate::Mean,
            cases: all_cases(),
        });
    };
    let fields = r.mapping(
        node,
        "objective",
        &["output", "quantity", "aggregate", "only", "weights", "cases"],
        &[],
    )?;
    let names: Vec<&str> = study.outputs.iter().map(|o| o.name.as_str()).collect();
    let output = match fields.entry("output") {
        None => 0,
        Some((_, n)) => {
            let name = r.string(n, "objective.output")?;
            match names.iter().position(|o| *o == name) {
                Some(i) => i,
                // Declared under `outputs:` but rejected there: reported once.
                None if study.declared_outputs.contains(&name) => return None,
                None => {
                    let hint = suggestion(&name, names.iter().copied())
                        .or_else(|| Some(format!("the study's outputs: {}", names.join(", "))));
                    r.error(
                        n.pos,
                        "objective.output",
                        format!("unknown output '{name}' (not in the study's outputs)"),
                        hint,
                    );
                    return None;
                }
            }
        }
    };
    let quantity = match fields.entry("quantity") {
        None => Quantity::WeightedRms,
        Some((_, n)) => r.choose(
            n,
            "objective.quantity",
            "quantity",
            &[("weighted_rms", Quantity::WeightedRms), ("rms", Quantity::Rms)],
        )?,
    };
    let aggregate = match fields.entry("aggregate") {
        None => Aggregate::Mean,
        Some((_, n)) => r.choose(
            n,
            "objective.aggregate",
            "aggregate",
            &[
                ("mean", Aggregate::Mean),
                ("worst", Aggregate::Worst),
                ("max", Aggregate::Worst),
            ],
        )?,
    };
    let cases = read_objective_cases(r, study, &fields)?;
    if quantity == Quantity::WeightedRms && study.outputs.get(output).is_some_and(|o| o.weighting.is_none()) {
        r.error(
            node.pos,
            "objective.quantity",
            format!(
                "output '{}' has no weighting in the study, so it has no weighted r.m.s.",
                study.outputs[output].name
            ),
            Some("use `quantity: rms`, or give the output a weighting".into()),
        );
        return None;
    }
    Some(Objective {
        output,
        quantity,
        aggregate,
        cases,
    })
}

/// What an item of a case list says about weights.
#[derive(Clone, Copy, PartialEq, Eq)]
enum WeightKey {
    /// `only:` selects; it has no weight.
    Forbidden,
    /// `weights:` sets a weight, which must be positive.
    Required,
    /// The old `cases:` both selects and weights (default 1, zero drops a case).
    Optional,
}

/// One item of `objective.only`, `objective.weights` or `objective.cases`: the cases whose
/// road, load and speed it names (an omitted key matches every value) and its weight.
struct Selector {
    road: Option<usize>,
    load: Option<usize>,
    speed: Option<usize>,
    weight: f64,
}

impl Selector {
    fn matches(&self, road: usize, load: usize, speed: usize) -> bool {
        self.road.is_none_or(|x| x == road)
            && self.load.is_none_or(|x| x == load)
            && self.speed.is_none_or(|x| x == speed)
    }
}

/// Reads a list of case selectors; an item with a problem is reported and left out.
fn read_selectors(
    r: &mut Reader,
    study: &Base,
    node: &Node,
    key: &str,
    weight_key: WeightKey,
) -> Option<Vec<Selector>> {
    let list_path = format!("objective.{key}");
    let items = r.list(node, &list_path, key)?;
    let keys: &[&str] = match weight_key {
        WeightKey::Forbidden => &["road", "load", "speed_kmh"],
        _ => &["road", "load", "speed_kmh", "weight"],
    };
    let road_names: Vec<&str> = study.roads.iter().map(|x| x.name.as_str()).collect();
    let load_names: Vec<&str> = study.loads.iter().map(|l| l.name.as_str()).collect();
    let mut out = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let path = format!("{list_path}[{i}]");
        let required: &[&str] = if weight_key == WeightKey::Required {
            &["weight"]
        } else {
            &[]
        };
        let Some(f) = r.mapping(item, &path, keys, required) else {
            continue;
        };
        let pick =
            |r: &mut Reader, what: &str, names: &[&str], declared: &[String]| -> Option<Option<usize>> {
                let Some((_, n)) = f.entry(what) else {
                    return Some(None);
                };
                let p = join(&path, what);
                let s = r.string(n, &p)?;
                match names.iter().position(|x| *x == s) {
                    Some(i) => Some(Some(i)),
                    // Declared in the study but rejected there: reported once.
                    None if declared.contains(&s) => None,
                    None => {
                        r.unknown(n.pos, &p, what, &s, names);
                        None
                    }
                }
            };
        let road = pick(r, "road", &road_names, &study.declared_roads);
        let load = pick(r, "load", &load_names, &study.declared_loads);
        let speed = match f.entry("speed_kmh") {
            None => Some(None),
            Some((_, n)) => {
                let p = join(&path, "speed_kmh");
                let v = r.number(n, &p, "km/h");
                match v.and_then(|v| study.speeds_kmh.iter().position(|s| *s == v)) {
                    Some(i) => Some(Some(i)),
                    None => {
                        if let Some(v) = v
                            && study.speeds_ok
                        {
                            r.error(
                                n.pos,
                                &p,
                                format!("speed {} km/h is not one of the study's speeds_kmh", echo(v)),
                                Some(format!(
                                    "one of: {}",
                                    study
                                        .speeds_kmh
                                        .iter()
                                        .map(|s| echo(*s))
                                        .collect::<Vec<_>>()
                                        .join(", ")
                                )),
                            );
                        }
                        None
                    }
                }
            }
        };
        let weight = match f.entry("weight") {
            None => Some(1.0),
            Some((_, n)) => {
                let p = join(&path, "weight");
                match r.number(n, &p, "a weight") {
                    Some(w) if w > 0.0 && w.is_finite() => Some(w),
                    Some(w) if w == 0.0 && weight_key == WeightKey::Optional => Some(0.0),
                    Some(w) => {
                        let hint = if weight_key == WeightKey::Required {
                            "to leave a case out of the objective, select the others with `only:`"
                        } else {
                            "a weight is a positive number (zero leaves the case out)"
                        };
                        r.error(
                            n.pos,
                            &p,
                            format!("a weight must be positive, got {}", echo(w)),
                            Some(hint.into()),
                        );
                        None
                    }
                    None => None,
                }
            }
        };
        if let (Some(road), Some(load), Some(speed), Some(weight)) = (road, load, speed, weight) {
            out.push(Selector {
                road,
                load,
                speed,
                weight,
            });
        }
    }
    Some(out)
}

/// The objective's cases and weights from `only:` (which cases), `weights:` (their weights in
/// the mean) or the older `cases:` (both at once: the cases it does not match are left out,
/// which is warned about, since it reads like a weight override).
fn read_objective_cases(r: &mut Reader, study: &Base, fields: &Map) -> Option<Vec<CaseRef>> {
    let (nr, nl, ns) = (study.roads.len(), study.loads.len(), study.speeds_kmh.len());
    let errors_before = r.error_count();
    // Not when a road, load or speed was rejected: the cases naming it were dropped.
    let all_accepted =
        nr == study.declared_roads.len() && nl == study.declared_loads.len() && study.speeds_ok;
    let every = || (0..nr).flat_map(move |ri| (0..nl).flat_map(move |l| (0..ns).map(move |s| (ri, l, s))));
    let only = fields.entry("only");
    let weights = fields.entry("weights");
    if let Some((key, _)) = fields.entry("cases") {
        if only.is_some() || weights.is_some() {
            r.error(
                key.pos,
                "objective.cases",
                "`cases:` cannot be combined with `only:` or `weights:`",
                Some("`cases:` both selects and weights; write the selection as `only:` and the weights as `weights:`".into()),
            );
            return None;
        }
        let (_, n) = fields.entry("cases")?;
        let selectors = read_selectors(r, study, n, "cases", WeightKey::Optional)?;
        // A later item overrides an earlier one; a case no item matches has weight zero.
        let mut cases = Vec::new();
        for (ri, l, s) in every() {
            let w = selectors
                .iter()
                .rev()
                .find(|x| x.matches(ri, l, s))
                .map_or(0.0, |x| x.weight);
            if w > 0.0 {
                cases.push(CaseRef {
                    road: ri,
                    load: l,
                    speed: s,
                    weight: w,
                });
            }
        }
        if cases.is_empty() && all_accepted && r.error_count() == errors_before {
            r.error(n.pos, "objective.cases", "no case has a positive weight", None);
            return None;
        }
        let left_out = nr * nl * ns - cases.len();
        if left_out > 0 && all_accepted && r.error_count() == errors_before {
            r.warn(
                key.pos,
                "objective.cases",
                format!(
                    "`cases:` selects as well as weights: {left_out} of the study's {} cases match no item and are left out of the objective and the constraints",
                    nr * nl * ns
                ),
                Some("to weight some cases and keep the others, write `weights:`; to choose cases, `only:`".into()),
            );
        }
        return Some(cases);
    }
    let only = match only {
        None => None,
        Some((_, n)) => Some((n, read_selectors(r, study, n, "only", WeightKey::Forbidden)?)),
    };
    let weights = match weights {
        None => Vec::new(),
        Some((_, n)) => read_selectors(r, study, n, "weights", WeightKey::Required)?,
    };
    let cases: Vec<CaseRef> = every()
        .filter(|&(ri, l, s)| {
            only.as_ref()
                .is_none_or(|(_, o)| o.iter().any(|x| x.matches(ri, l, s)))
        })
        .map(|(ri, l, s)| CaseRef {
            road: ri,
            load: l,
            speed: s,
            // A later item overrides an earlier one.
            weight: weights
                .iter()
                .rev()
                .find(|x| x.matches(ri, l, s))
                .map_or(1.0, |x| x.weight),
        })
        .collect();
    if r.error_count() != errors_before || !all_accepted {
        return if r.error_count() == errors_before {
            Some(cases)
        } else {
            None
        };
    }
    if let Some((n, _)) = only
        && cases.is_empty()
    {
        r.error(n.pos, "objective.only", "selects no case of the study", None);
        return None;
    }
    // A weight on a case the objective does not use is a slip (a misspelled selection).
    if let Some((_, n)) = fields.entry("weights")
        && let Value::Seq(items) = &n.value
    {
        for (i, (item, w)) in items.iter().zip(&weights).enumerate() {
            if !cases.iter().any(|c| w.matches(c.road, c.load, c.speed)) {
                r.warn(
                    item.pos,
                    &format!("objective.weights[{i}]"),
                    "matches none of the objective's cases, so it weights nothing",
                    Some("`weights:` only weights the cases `only:` selects".into()),
                );
            }
        }
    }
    Some(cases)
}

fn read_constraints(r: &mut Reader, derivation: &Derivation, node: &Node) -> Vec<Constraint> {
    let Some(entries) = r.entries(node, "constraints") else {
        return Vec::new();
    };
    let outputs = &derivation.outputs;
    let names: Vec<&str> = outputs.iter().map(|o| o.name.as_str()).collect();
    let mut out = Vec::new();
    for (key, value) in entries.iter() {
        let path = join("constraints", &key.name);
        let Some(fields) = r.mapping(value, &path, &["measure", "outputs", "max", "min"], &[]) else {
            continue;
        };
        let measure = r
            .require(
                &fields,
                "measure",
                Some("rms, dynamic_load_coefficient or static"),
            )
            .and_then(|n| {
                let options = [
                    ("rms", Measure::Rms),
                    ("dynamic_load_coefficient", Measure::DynamicLoadCoefficient),
                    ("static", Measure::Static),
                ];
                r.choose(n, &join(&path, "measure"), "measure", &options)
            });
        let op = join(&path, "outputs");
        let on = r.require(&fields, "outputs", Some("e.g. \"suspension_deflection_*\""));
        let (Some(measure), Some(on)) = (measure, on) else {
            continue;
        };
        let errors_before = r.error_count();
        let patterns: Vec<(&Node, String)> = match &on.value {
            Value::Seq(items) => items
                .iter()
                .enumerate()
                .filter_map(|(i, n)| r.string(n, &format!("{op}[{i}]")).map(|s| (n, s)))
                .collect(),
            _ => r.string(on, &op).map(|s| vec![(on, s)]).unwrap_or_default(),
        };
        let mut chosen: Vec<(String, usize)> = Vec::new();
        for (n, pattern) in &patterns {
            let matched: Vec<usize> = match pattern.strip_suffix('*') {
                Some(prefix) => (0..names.len())
                    .filter(|&i| names[i].starts_with(prefix))
                    .collect(),
                None => names.iter().position(|x| x == pattern).into_iter().collect(),
            };
            if matched.is_empty() {
                let hint = suggestion(pattern.trim_end_matches('*'), names.iter().copied())
                    .or_else(|| Some(format!("the model's outputs: {}", names.join(", "))));
                r.error(n.pos, &op, format!("no model output matches '{pattern}'"), hint);
            }
            for i in matched {
                if !chosen.iter().any(|(_, j)| *j == i) {
                    chosen.push((names[i].to_string(), i));
                }
            }
        }
        if chosen.is_empty() {
            if patterns.is_empty() && r.error_count() == errors_before {
                r.error(on.pos, &op, "no outputs listed", None);
            }
            continue;
        }
        // A joint force output is the dynamic force about the static one; its static value
        // (gravity included) is reported by `ridegen static`, not through the output's map.
        if measure != Measure::Rms
            && let Some((name, _)) = chosen
                .iter()
                .find(|(_, i)| outputs[*i].kind == ridegen_model_spec::spec::OutputQuantity::JointForce)
        {
            r.error(
                on.pos,
                &op,
                format!(
                    "'{name}' is a joint_force output: the {} measure is not available for joint forces",
                    measure.name()
                ),
                Some("limit the dynamic joint force with `measure: rms` and `max` in N; `ridegen static` reports the static one".into()),
            );
            continue;
        }
        let units: Vec<&str> = chosen.iter().map(|(_, i)| outputs[*i].unit).collect();
        if units.iter().any(|u| *u != units[0]) {
            r.error(
                on.pos,
                &op,
                format!("the outputs have different units ({})", units.join(", ")),
                None,
            );
            continue;
        }
        let unit = match measure {
            Measure::DynamicLoadCoefficient => "-".to_string(),
            _ => units[0].to_string(),
        };
        let limit_unit = if measure == Measure::DynamicLoadCoefficient {
            "1"
        } else {
            units[0]
        };
        let max = fields
            .entry("max")
            .and_then(|(_, n)| limit(r, n, &join(&path, "max"), limit_unit));
        let min = fields
            .entry("min")
            .and_then(|(_, n)| limit(r, n, &join(&path, "min"), limit_unit));
        if fields.entry("max").is_none() && fields.entry("min").is_none() {
            r.error(
                value.pos,
                &path,
                "a constraint needs 'max' (or, for static measures, 'min')",
                None,
            );
            continue;
        }
        if let Some((k, _)) = fields.entry("min")
            && measure != Measure::Static
        {
            r.error(
                k.pos,
                &join(&path, "min"),
                "'min' applies to static measures only",
                None,
            );
            continue;
        }
        if let Some(m) = max
            && (m <= 0.0 || !m.is_finite())
        {
            let pos = fields.entry("max").map_or(value.pos, |(_, n)| n.pos);
            r.error(
                pos,
                &join(&path, "max"),
                format!("the limit must be positive, got {m}"),
                Some("constraints bound magnitudes".into()),
            );
            continue;
        }
        if let (Some(lo), Some(hi)) = (min, max)
            && lo >= hi
        {
            r.error(
                value.pos,
                &path,
                format!("min {lo} is not below max {hi}: no value is feasible"),
                None,
            );
            continue;
        }
        out.push(Constraint {
            name: key.name.clone(),
            measure,
            outputs: chosen,
            max,
            min,
            unit,
        });
    }
    out
}

fn read_optimizer(r: &mut Reader, node: &Node) -> OptimizerSettings {
    let mut s = OptimizerSettings::default();
    let Some(fields) = r.mapping(
        node,
        "optimizer",
        &["starts", "max_evaluations", "tolerance", "seed"],
        &[],
    ) else {
        return s;
    };
    if let Some((_, n)) = fields.entry("starts")
        && let Some(v) = r.count(n, "optimizer.starts", 1..=10_000)
    {
        s.starts = v;
    }
    if let Some((_, n)) = fields.entry("max_evaluations")
        && let Some(v) = r.count(n, "optimizer.max_evaluations", 1..=10_000_000)
    {
        s.max_evaluations = v;
    }
    if let Some((_, n)) = fields.entry("tolerance")
        && let Some(v) = r.positive(n, "optimizer.tolerance", "a fraction of each range")
    {
        if v < 1.0 {
            s.tolerance = v;
        } else {
            r.error(
                n.pos,
                "optimizer.tolerance",
                format!("the tolerance is a fraction of each range, below 1; got {v}"),
                None,
            );
        }
    }
    if let Some((_, n)) = fields.entry("seed")
        && let Some(v) = r.number(n, "optimizer.seed", "a seed")
    {
        if v.fract() == 0.0 && (0.0..=2f64.powi(53)).contains(&v) {
            s.seed = v as u64;
        } else {
            r.error(
                n.pos,
                "optimizer.seed",
                format!("a seed is a whole number from 0 to 2^53, got {v}"),
                None,
            );
        }
    }
    s
}

/// Errors that only a command can detect (e.g. `optimize` with list variables), located at the
/// study file's top.
pub fn command_error(
    study: &VariationStudy,
    path: &str,
    message: String,
    hint: Option<String>,
) -> StudyError {
    StudyError::Invalid(ridegen_model_spec::diagnostics::Diagnostics {
        items: vec![Diagnostic {
            severity: Severity::Error,
            file: Arc::from(study.study.file.display().to_string()),
            pos: Pos {
                line: 1,
                column: 1,
                byte: None,
            },
            path: path.into(),
            message,
            hint,
            notes: Vec::new(),
        }],
    })
}
