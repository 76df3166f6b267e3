//! The front door: a model file loaded once, derived once, its solver plan built once (lazily,
//! shared), and "the model at a parameter set" produced only through the one validation,
//! [`Derivation::validate`](ridegen_model_spec::validate).
//!
//! Every interface comes in here: the command line (every command's model and `--set`), the
//! Python package (`ridegen.load(path, set=)`), the FMU (its start values and every change of a
//! tunable parameter), a study's loads ([`parameters_at`]) and the two sides of a `diff`. An
//! interface names where its values come from in each [`Override`]'s `origin`
//! (`"--set k_1=1e200"`, `"load 'low' (studies/x.yaml:12:5)"`, `"set={'k_1': 1e200}"`,
//! `"fmi3SetFloat64 k_1"`); the validation's message bodies are the same whatever the
//! interface, and only that origin differs.
//!
//! ```text
//! ModelFile::open(path)          load + derive (check at the file's values), once; in an Arc
//!   ├─ .plan()                   Arc<PlannedModel>, built on first use, then shared
//!   └─ .at(&overrides)           apply typed overrides → validate → ModelAt (owns an Arc)
//!        └─ .interpreted(), .planned(), .parameters()
//! ```

use crate::interpreted::{AnalysisError, InterpretedModel};
use crate::planned::{PlanError, Planned, PlannedModel};
use ridegen_model_spec::derive::{Derivation, derive};
use ridegen_model_spec::diagnostics::{Diagnostic, Diagnostics, Severity};
use ridegen_model_spec::spec::{LoadError, Model, ParameterSet, SetError, load, load_file};
use std::path::Path;
use std::sync::{Arc, OnceLock};

/// An override's value: a number in SI, or text with an optional unit (`"400 N/mm"`).
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// SI.
    Si(f64),
    /// `VALUE [UNIT]` as `--set NAME=VALUE` takes it.
    Text(String),
}

/// One parameter given a value other than the file's, and where that value came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The parameter's name.
    pub name: String,
    /// Its value.
    pub value: Value,
    /// Where it came from, as the validation's messages name it: `--set k_1=1e200`.
    pub origin: String,
}

impl Override {
    /// `name` = `value` (SI).
    pub fn si(name: &str, value: f64, origin: impl Into<String>) -> Override {
        Override {
            name: name.to_string(),
            value: Value::Si(value),
            origin: origin.into(),
        }
    }

    /// `name` = `text` (`"17790"`, `"400 N/mm"`).
    pub fn text(name: &str, text: &str, origin: impl Into<String>) -> Override {
        Override {
            name: name.to_string(),
            value: Value::Text(text.to_string()),
            origin: origin.into(),
        }
    }

    /// `NAME=VALUE [UNIT]` (the command line's `--set`), its origin `--set NAME=VALUE`.
    pub fn assignment(text: &str) -> Result<Override, SetError> {
        let (name, value) = text
            .split_once('=')
            .ok_or_else(|| SetError::Malformed(text.to_string()))?;
        Ok(Override::text(name.trim(), value, format!("--set {text}")))
    }

    fn apply(&self, params: &mut ParameterSet) -> Result<(), SetError> {
        match &self.value {
            Value::Si(v) => params.set(&self.name, *v),
            Value::Text(t) => params.apply(&format!("{}={t}", self.name)),
        }
    }
}

/// Why a model was refused at a parameter set.
#[derive(Debug, Clone)]
pub enum Refusal {
    /// Overrides that cannot be applied (an unknown or derived parameter, a bad value or
    /// unit): their index in the list given, and why. Every one is reported.
    Overrides(Vec<(usize, SetError)>),
    /// The model is not usable at the values: the validation's located diagnostics.
    Invalid(Diagnostics),
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Refusal::Overrides(errors) => {
                let text: Vec<String> = errors.iter().map(|(_, e)| e.to_string()).collect();
                f.write_str(&text.join("; "))
            }
            Refusal::Invalid(d) => write!(f, "{d}"),
        }
    }
}

impl std::error::Error for Refusal {}

/// The model's default values with `overrides` applied, validated: the one route from
/// overrides to a parameter set an analysis may use. A study's loads call it with their
/// model's derivation; [`ModelFile::at`] is the same for a loaded file.
pub fn parameters_at(d: &Derivation, overrides: &[Override]) -> Result<ParameterSet, Refusal> {
    let mut params = d.model.default_parameters();
    let errors: Vec<(usize, SetError)> = overrides
        .iter()
        .enumerate()
        .filter_map(|(i, o)| o.apply(&mut params).err().map(|e| (i, e)))
        .collect();
    if !errors.is_empty() {
        return Err(Refusal::Overrides(errors));
    }
    let origin = |name: &str| {
        overrides
            .iter()
            .rev()
            .find(|o| o.name == name)
            .map(|o| o.origin.clone())
    };
    check(d, &params, &origin)?;
    Ok(params)
}

/// Validates `params` (values already set, e.g. an FMU's), `origin` saying where a value that
/// is not the file's came from.
pub fn check(
    d: &Derivation,
    params: &ParameterSet,
    origin: &dyn Fn(&str) -> Option<String>,
) -> Result<(), Refusal> {
    let found = d.validate(params, origin);
    if found.iter().any(|x| x.severity == Severity::Error) {
        return Err(Refusal::Invalid(Diagnostics { items: found }));
    }
    Ok(())
}

/// A model file, loaded and derived once (which validates it at the file's values), with its
/// run-time solver plan built on first use and shared from then on.
#[derive(Debug)]
pub struct ModelFile {
    derivation: Derivation,
    plan: OnceLock<Result<Arc<PlannedModel>, PlanError>>,
}

impl ModelFile {
    /// Loads and derives the file at `path`; every problem of the file, located.
    pub fn open(path: &Path) -> Result<ModelFile, LoadError> {
        ModelFile::of(load_file(path)?).map_err(LoadError::Invalid)
    }

    /// Loads and derives model text read from `file` (a name for the diagnostics, e.g. a git
    /// revision `main:models/x.yaml`).
    pub fn from_source(text: &str, file: &str) -> Result<ModelFile, LoadError> {
        ModelFile::of(load(text, file)?).map_err(LoadError::Invalid)
    }

    /// Derives a loaded model.
    pub fn of(model: Model) -> Result<ModelFile, Diagnostics> {
        Ok(ModelFile::derived(derive(&model)?))
    }

    /// A model derived already.
    pub fn derived(derivation: Derivation) -> ModelFile {
        ModelFile {
            derivation,
            plan: OnceLock::new(),
        }
    }

    /// The model as read.
    pub fn model(&self) -> &Model {
        &self.derivation.model
    }

    /// Its exact derivation.
    pub fn derivation(&self) -> &Derivation {
        &self.derivation
    }

    /// The loader's warnings (usable, but suspicious).
    pub fn warnings(&self) -> &[Diagnostic] {
        &self.derivation.model.warnings
    }

    /// The run-time plan (the structure-specialised solver), built once.
    pub fn plan(&self) -> Result<Arc<PlannedModel>, PlanError> {
        self.plan
            .get_or_init(|| PlannedModel::new(&self.derivation).map(Arc::new))
            .clone()
    }

    /// A backend on the shared plan: the solver every frequency-domain analysis of a model
    /// file runs on.
    pub fn planned(&self) -> Result<Planned, PlanError> {
        Ok(Planned::new(self.plan()?))
    }

    /// The model at its file's values (validated when it was derived).
    pub fn at_file_values(self: &Arc<Self>) -> ModelAt {
        ModelAt {
            file: self.clone(),
            params: self.derivation.model.default_parameters(),
        }
    }

    /// The model with `overrides` applied, validated.
    pub fn at(self: &Arc<Self>, overrides: &[Override]) -> Result<ModelAt, Refusal> {
        Ok(ModelAt {
            file: self.clone(),
            params: parameters_at(&self.derivation, overrides)?,
        })
    }

    /// The model at `params`, validated; `origin` names where a value that is not the file's
    /// came from.
    pub fn at_values(
        self: &Arc<Self>,
        params: ParameterSet,
        origin: &dyn Fn(&str) -> Option<String>,
    ) -> Result<ModelAt, Refusal> {
        check(&self.derivation, &params, origin)?;
        Ok(ModelAt {
            file: self.clone(),
            params,
        })
    }
}

/// The model at a validated parameter set: what analyses take. Made only by
/// [`ModelFile::at`], [`ModelFile::at_values`] and [`ModelFile::at_file_values`].
#[derive(Debug, Clone)]
pub struct ModelAt {
    file: Arc<ModelFile>,
    params: ParameterSet,
}

impl ModelAt {
    /// The model file.
    pub fn file(&self) -> &Arc<ModelFile> {
        &self.file
    }

    /// The model as read.
    pub fn model(&self) -> &Model {
        self.file.model()
    }

    /// The derivation.
    pub fn derivation(&self) -> &Derivation {
        &self.file.derivation
    }

    /// The parameter values (SI).
    pub fn parameters(&self) -> &ParameterSet {
        &self.params
    }

    /// The matrices evaluated (the dense reference).
    pub fn interpreted(&self) -> Result<InterpretedModel<'_>, AnalysisError> {
        InterpretedModel::new(&self.file.derivation, &self.params)
    }

    /// A backend on the file's shared plan.
    pub fn planned(&self) -> Result<Planned, PlanError> {
        self.file.planned()
    }
}
