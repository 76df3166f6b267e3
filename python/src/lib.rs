//! # ridegen-python
//!
//! The compiled half of the Python package `ridegen` (`python/ridegen/` is the other): a model
//! file loaded once, then its matrices, modes, static loads, ride response, per-contact
//! frequency response, time-domain simulation and studies as NumPy arrays.
//!
//! The binding computes nothing of its own: every number comes from the same library calls the
//! `ridegen` command line makes (`ridegen_model_spec` to load and derive,
//! `ridegen_analysis` for the analyses, on the model's run-time plan where the command line
//! uses it), and every document the command line prints with `--format json` (modes, static,
//! response, study, diff) is built by the same `ridegen_report` function and serialised by the
//! same `serde_json`, then read by Python's `json.loads`: the same keys and the same numbers.
//! What is here is argument checking, the conversion to and from NumPy, errors as
//! `ridegen.ModelError` with the located diagnostics, and releasing the GIL around the work
//! that loops (frequency response, ride response, simulation, studies, diff).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::DMatrix;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{Complex64, IntoPyArray, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use ridegen_analysis::cases::{TrackOption, Tracks};
use ridegen_analysis::engine::Backend;
use ridegen_analysis::front::{ModelAt, ModelFile, Override, Refusal};
use ridegen_analysis::interpreted::InterpretedModel;
use ridegen_analysis::planned::{Planned, PlannedModel};
use ridegen_analysis::response::{self, ContactTransfers, LogGrid, OutputRequest};
use ridegen_analysis::simulate::{self, RoadInput};
use ridegen_analysis::study as studies;
use ridegen_model_spec::diagnostics::{Diagnostics, Severity};
use ridegen_model_spec::spec::LoadError;
use ridegen_model_spec::suggest::did_you_mean;
use ridegen_report::{card, diff as diff_report, model as model_report, ride as ride_report};
use ridegen_runtime::metrics::Band;
use ridegen_runtime::road::RoadProfile;
use ridegen_runtime::weighting::Weighting;

create_exception!(
    ridegen,
    ModelError,
    PyValueError,
    "A model or study file (or a value given for it) is invalid. `diagnostics` lists every \
     problem as a `ridegen.Diagnostic` (severity, file, line, column, path, message, hint — \
     the fields of the command line's JSON error object); str() shows them located."
);

/// One problem, as the command line's JSON error object has it: located in a file (`line`,
/// `column`, `path` and usually `hint` set), or not (they are `None`; `file` is the input the
/// problem concerns).
#[pyclass(frozen, get_all, module = "ridegen")]
#[derive(Debug, Clone)]
struct Diagnostic {
    /// `"error"` or `"warning"`.
    severity: String,
    /// The file, as given.
    file: Option<String>,
    /// 1-based line.
    line: Option<u64>,
    /// 1-based column.
    column: Option<u64>,
    /// Key path in the file, e.g. `axles.axle_4.body`.
    path: Option<String>,
    /// What is wrong.
    message: String,
    /// How to fix it.
    hint: Option<String>,
    /// Other places the problem involves, as `(line, column, message)` in the same file (the
    /// declaration of a parameter whose unit or value is wrong).
    notes: Vec<(u64, u64, String)>,
}

impl Diagnostic {
    fn unlocated(file: Option<&str>, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: "error".into(),
            file: file.map(str::to_string),
            line: None,
            column: None,
            path: None,
            message: message.into(),
            hint: None,
            notes: Vec::new(),
        }
    }

    /// The command line's layout (`error: … --> file:line:column`, `= at:`, `= hint:`).
    fn text(&self) -> String {
        let mut s = format!("{}: {}", self.severity, self.message);
        match (&self.file, self.line, self.column) {
            (Some(f), Some(l), Some(c)) => s.push_str(&format!("\n  --> {f}:{l}:{c}")),
            (Some(f), _, _) => s.push_str(&format!("\n  --> {f}")),
            _ => {}
        }
        if let Some(p) = self.path.as_deref().filter(|p| !p.is_empty()) {
            s.push_str(&format!("\n   = at: {p}"));
        }
        if let Some(h) = &self.hint {
            s.push_str(&format!("\n   = hint: {h}"));
        }
        for (line, column, message) in &self.notes {
            s.push_str(&format!("\n   = note: {message}"));
            if let Some(f) = &self.file {
                s.push_str(&format!("\n     --> {f}:{line}:{column}"));
            }
        }
        s
    }
}

#[pymethods]
impl Diagnostic {
    fn __str__(&self) -> String {
        self.text()
    }

    fn __repr__(&self) -> String {
        fn text(s: &Option<String>) -> String {
            s.as_deref().map_or_else(|| "None".into(), |s| format!("{s:?}"))
        }
        fn number(n: Option<u64>) -> String {
            n.map_or_else(|| "None".into(), |n| n.to_string())
        }
        format!(
            "Diagnostic(severity={:?}, file={}, line={}, column={}, path={}, message={:?}, hint={})",
            self.severity,
            text(&self.file),
            number(self.line),
            number(self.column),
            text(&self.path),
            self.message,
            text(&self.hint)
        )
    }
}

/// A failure, before it becomes a Python exception (it crosses the GIL release).
#[derive(Debug)]
enum Failure {
    /// A model or study problem: `ridegen.ModelError`.
    Model(Vec<Diagnostic>),
    /// A bad argument to a call: `ValueError`.
    Value(String),
}

impl Failure {
    fn model(file: &str, message: impl std::fmt::Display) -> Self {
        Failure::Model(vec![Diagnostic::unlocated(Some(file), message.to_string())])
    }

    fn value(message: impl std::fmt::Display) -> Self {
        Failure::Value(message.to_string())
    }

    fn into_py(self, py: Python<'_>) -> PyErr {
        match self {
            Failure::Value(m) => PyValueError::new_err(m),
            Failure::Model(diagnostics) => {
                let errors = diagnostics.iter().filter(|d| d.severity == "error").count();
                let mut text: Vec<String> = diagnostics.iter().map(Diagnostic::text).collect();
                if errors > 1 {
                    text.push(format!("{errors} errors"));
                }
                let err = ModelError::new_err(text.join("\n"));
                let list = diagnostics
                    .into_iter()
                    .map(|d| Py::new(py, d))
                    .collect::<PyResult<Vec<_>>>()
                    .and_then(|items| PyList::new(py, items));
                match list.and_then(|l| err.value(py).setattr("diagnostics", l)) {
                    Ok(()) => err,
                    Err(e) => e,
                }
            }
        }
    }
}

fn located(x: &ridegen_model_spec::diagnostics::Diagnostic) -> Diagnostic {
    Diagnostic {
        severity: if x.severity == Severity::Error {
            "error"
        } else {
            "warning"
        }
        .into(),
        file: Some(x.file.to_string()),
        line: Some(x.pos.line),
        column: Some(x.pos.column),
        path: Some(x.path.clone()),
        message: x.message.clone(),
        hint: x.hint.clone(),
        notes: x
            .notes
            .iter()
            .map(|n| (n.pos.line, n.pos.column, n.message.clone()))
            .collect(),
    }
}

fn diagnostics(d: &Diagnostics) -> Failure {
    Failure::Model(d.items.iter().map(located).collect())
}

type Outcome<T> = Result<T, Failure>;

/// Runs `f` without the GIL and turns its failure into the Python exception.
fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> Outcome<T> + Send) -> PyResult<T> {
    py.detach(f).map_err(|e| e.into_py(py))
}

/// A value for `set=`: a number (SI) or a string with a unit (`"400 N/mm"`), as the front
/// door's typed override, its origin worded as Python wrote it (`set={'k_1': 1e200}`).
fn set_override(name: String, value: Bound<'_, PyAny>) -> PyResult<Override> {
    if let Ok(text) = value.extract::<String>() {
        let origin = format!("set={{'{name}': '{text}'}}");
        Ok(Override::text(&name, &text, origin))
    } else if let Ok(x) = value.extract::<f64>() {
        let origin = format!("set={{'{name}': {x:?}}}");
        Ok(Override::si(&name, x, origin))
    } else {
        Err(PyValueError::new_err(format!(
            "set={{'{name}': …}}: the value must be a number (SI) or a string with a unit, e.g. '400 N/mm'"
        )))
    }
}

fn read_set(set: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<Override>> {
    let Some(set) = set else {
        return Ok(Vec::new());
    };
    let mut out = Vec::with_capacity(set.len());
    for (k, v) in set.iter() {
        let name: String = k
            .extract()
            .map_err(|_| PyValueError::new_err("set=: parameter names must be strings"))?;
        out.push(set_override(name, v)?);
    }
    Ok(out)
}

/// The model file through the front door (load and derive once), at the `set` values through
/// its one validation: the command line's `--set` checks, with the same messages.
fn prepare(path: &Path, set: &[Override]) -> Outcome<(ModelAt, Vec<Diagnostic>)> {
    let file = path.display().to_string();
    let model = match ModelFile::open(path) {
        Ok(m) => Arc::new(m),
        Err(LoadError::Invalid(d)) => return Err(diagnostics(&d)),
        Err(e) => return Err(Failure::model(&file, e.to_string().trim_start_matches("error: "))),
    };
    let warnings = model.warnings().iter().map(located).collect();
    let at = model.at(set).map_err(|r| match r {
        Refusal::Overrides(errors) => {
            let (i, e) = &errors[0];
            Failure::model(&file, format!("{}: {e}", set[*i].origin))
        }
        Refusal::Invalid(d) => diagnostics(&d),
    })?;
    Ok((at, warnings))
}

/// The tracks of `coherence=` and `track_width=` (`ridegen_analysis::cases::Tracks::choose`),
/// an error naming the argument.
fn chosen_tracks(
    model: &ridegen_model_spec::spec::Model,
    coherence: Option<&str>,
    track_width: Option<f64>,
) -> Outcome<Option<Tracks>> {
    Tracks::choose(model, coherence, track_width).map_err(|(which, e)| {
        Failure::value(match which {
            TrackOption::Coherence => format!("coherence={coherence:?}: {e}"),
            TrackOption::TrackWidth => format!("track_width={track_width:?}: {e}"),
        })
    })
}

/// A derived model at one parameter set (`ridegen.load`).
#[pyclass(frozen, module = "ridegen", name = "Model")]
struct PyModel {
    file: String,
    warnings: Vec<Diagnostic>,
    /// The model at its validated parameter set.
    at: ModelAt,
    /// The file's shared run-time plan.
    plan: Arc<PlannedModel>,
}

fn dense<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, numpy::PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

fn rows<'py>(py: Python<'py>, rows: &[&[f64]], cols: usize) -> Bound<'py, numpy::PyArray2<f64>> {
    Array2::from_shape_fn((rows.len(), cols), |(i, j)| rows[i][j]).into_pyarray(py)
}

fn weighting_name(w: Option<Weighting>) -> &'static str {
    w.map_or("none", Weighting::name)
}

/// A `ridegen_report` document as Python objects: serialised by `serde_json` as the command
/// line prints it (NaN and infinities as `null`), read back by `json.loads`.
fn document<'py>(py: Python<'py>, doc: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(doc).map_err(|e| PyValueError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

impl PyModel {
    fn model(&self) -> Outcome<InterpretedModel<'_>> {
        self.at.interpreted().map_err(|e| Failure::model(&self.file, e))
    }

    /// The outputs with their default weightings, then `weighting` overrides
    /// (`{output: "Wk" | … | "none"}`), restricted to `only` if given.
    fn requests(
        &self,
        weighting: &[(String, Option<String>)],
        only: Option<&[String]>,
    ) -> Outcome<Vec<OutputRequest>> {
        let names: Vec<&str> = self
            .at
            .derivation()
            .outputs
            .iter()
            .map(|o| o.name.as_str())
            .collect();
        let index = |name: &str, what: &str| {
            names.iter().position(|n| *n == name).ok_or_else(|| {
                let hint = did_you_mean(name, names.iter().copied())
                    .map(|s| format!(" — did you mean '{s}'?"))
                    .unwrap_or_default();
                Failure::value(format!("{what}: unknown output '{name}'{hint}"))
            })
        };
        let mut reqs: Vec<OutputRequest> = self
            .at
            .derivation()
            .outputs
            .iter()
            .enumerate()
            .map(|(index, o)| OutputRequest {
                index,
                weighting: response::default_weighting(o.kind),
            })
            .collect();
        for (name, w) in weighting {
            let i = index(name, "weighting=")?;
            reqs[i].weighting = match w.as_deref() {
                None => None,
                Some(w) if w.eq_ignore_ascii_case("none") => None,
                Some(w) => Some(Weighting::from_name(w).ok_or_else(|| {
                    Failure::value(format!(
                        "weighting={{'{name}': '{w}'}}: unknown weighting — use Wk, Wd, Wf, Wc, We, Wj or 'none'"
                    ))
                })?),
            };
        }
        if let Some(only) = only {
            let mut chosen = Vec::with_capacity(only.len());
            for name in only {
                chosen.push(reqs[index(name, "outputs=")?]);
            }
            reqs = chosen;
        }
        Ok(reqs)
    }
}

fn read_weighting(w: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, Option<String>)>> {
    let Some(w) = w else {
        return Ok(Vec::new());
    };
    w.iter()
        .map(|(k, v)| {
            let name: String = k
                .extract()
                .map_err(|_| PyValueError::new_err("weighting=: output names must be strings"))?;
            let value: Option<String> = v.extract().map_err(|_| {
                PyValueError::new_err(format!(
                    "weighting={{'{name}': …}}: the weighting must be a name ('Wk', …, 'none') or None"
                ))
            })?;
            Ok((name, value))
        })
        .collect()
}

/// `numpy.gradient(r, 1/rate)` of one series: central differences inside, one-sided first
/// differences at the two ends, 0 for a single sample.
fn gradient(r: &[f64], rate: f64) -> Vec<f64> {
    // Spelled as NumPy computes it (division by the spacing), so that the two agree bit for bit.
    let (n, h) = (r.len(), 1.0 / rate);
    (0..n)
        .map(|i| match (i, n) {
            (_, 1) => 0.0,
            (0, _) => (r[1] - r[0]) / h,
            (i, n) if i == n - 1 => (r[n - 1] - r[n - 2]) / h,
            (i, _) => (r[i + 1] - r[i - 1]) / (2.0 * h),
        })
        .collect()
}

/// A float64 NumPy array as it is (read in place), or anything else through
/// `numpy.asarray(x, dtype=float64)` (a list, an integer array: a converted copy).
fn float_array<'py, D: numpy::ndarray::Dimension>(
    x: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<numpy::PyReadonlyArray<'py, f64, D>> {
    if let Ok(a) = x.extract::<numpy::PyReadonlyArray<'py, f64, D>>() {
        return Ok(a);
    }
    let converted = x
        .py()
        .import("numpy")?
        .call_method1("asarray", (x, "float64"))
        .map_err(|e| PyValueError::new_err(format!("{what}: not an array of numbers ({e})")))?;
    converted
        .extract::<numpy::PyReadonlyArray<'py, f64, D>>()
        .map_err(|e| {
            let ndim = converted
                .getattr("ndim")
                .map_or_else(|_| "?".to_string(), |n| n.to_string());
            PyValueError::new_err(format!("{what}: {e} (the array has {ndim} dimensions)"))
        })
}

/// Columns of a (samples × contacts) array, one `Vec` per contact.
fn columns(a: &PyReadonlyArray2<'_, f64>, what: &str, contacts: usize) -> PyResult<Vec<Vec<f64>>> {
    let shape = a.shape();
    if shape[1] != contacts {
        return Err(PyValueError::new_err(format!(
            "{what}: expected an array of shape (samples, {contacts}) — one column per road contact — got {shape:?}"
        )));
    }
    let v = a.as_array();
    Ok((0..contacts).map(|j| v.column(j).to_vec()).collect())
}

#[pymethods]
impl PyModel {
    /// The model's name.
    #[getter]
    fn name(&self) -> &str {
        &self.at.derivation().model.name
    }

    /// The file it was loaded from, as given.
    #[getter]
    fn file(&self) -> &str {
        &self.file
    }

    /// The model file's warnings (each also issued as a Python `UserWarning` by `load`).
    #[getter]
    fn warnings(&self) -> Vec<Diagnostic> {
        self.warnings.clone()
    }

    /// Generalised coordinates, in declared order (the rows of M, C, K).
    #[getter]
    fn coordinates(&self) -> Vec<String> {
        self.at
            .derivation()
            .coordinates
            .iter()
            .map(|c| c.name.clone())
            .collect()
    }

    /// Road inputs (one per tire contact), in order (the columns of Kq, Cq).
    #[getter]
    fn inputs(&self) -> Vec<String> {
        self.at
            .derivation()
            .inputs
            .iter()
            .map(|c| c.name.clone())
            .collect()
    }

    /// Output names, in order.
    #[getter]
    fn outputs(&self) -> Vec<String> {
        self.at
            .derivation()
            .outputs
            .iter()
            .map(|o| o.name.clone())
            .collect()
    }

    /// Every parameter's value at this parameter set, SI.
    #[getter]
    fn parameters(&self) -> Vec<(String, f64)> {
        self.at
            .parameters()
            .names()
            .iter()
            .cloned()
            .zip(self.at.parameters().values().iter().copied())
            .collect()
    }

    /// Each contact's distance behind the front contact, m (the wheelbase delays).
    #[getter]
    fn input_offsets_m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let c = response::contact_offsets(&self.at.derivation().model, self.at.parameters())
            .map_err(|e| Failure::model(&self.file, e).into_py(py))?;
        Ok(Array1::from_iter(c.into_iter().map(|(_, d)| d)).into_pyarray(py))
    }

    /// Each contact's lateral position, m (left positive; all 0 on a pitch-plane model).
    #[getter]
    fn input_lateral_m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let c = ridegen_analysis::cases::contact_lateral(&self.at.derivation().model, self.at.parameters())
            .map_err(|e| Failure::model(&self.file, e).into_py(py))?;
        Ok(Array1::from_iter(c.into_iter().map(|(_, y)| y)).into_pyarray(py))
    }

    /// `{"M", "C", "K", "Kq", "Cq"}` at this parameter set (what `ridegen matrices` prints).
    fn matrices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.model().map_err(|e| e.into_py(py))?;
        let d = PyDict::new(py);
        d.set_item("M", dense(py, &m.mass))?;
        d.set_item("C", dense(py, &m.damping))?;
        d.set_item("K", dense(py, &m.stiffness))?;
        d.set_item("Kq", dense(py, &m.input_stiffness))?;
        d.set_item("Cq", dense(py, &m.input_damping))?;
        Ok(d)
    }

    /// The output maps `y = Oq q + Ov q̇ + Oa q̈ + Or r + Orv ṙ`, as `ridegen matrices
    /// --format json` names them: `displacement`, `velocity`, `acceleration` (outputs ×
    /// coordinates), `road`, `road_rate` (outputs × inputs).
    fn output_maps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.model().map_err(|e| e.into_py(py))?;
        let (n, r) = (m.numeric.n, m.numeric.r);
        let o = &m.numeric.outputs;
        let d = PyDict::new(py);
        macro_rules! pick {
            ($field:ident, $cols:expr) => {
                rows(
                    py,
                    &o.iter().map(|x| x.$field.as_slice()).collect::<Vec<_>>(),
                    $cols,
                )
            };
        }
        d.set_item("displacement", pick!(displacement, n))?;
        d.set_item("velocity", pick!(velocity, n))?;
        d.set_item("acceleration", pick!(acceleration, n))?;
        d.set_item("road", pick!(road, r))?;
        d.set_item("road_rate", pick!(road_rate, r))?;
        Ok(d)
    }

    /// Undamped and damped modes: the document `ridegen modes --format json` prints,
    /// `{"model", "coordinates", "modes": [{"undamped_hz", "damped_hz", "damping_ratio",
    /// "rigid_body", "shape": {coordinate: value}}]}`.
    fn modes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let modes = detached(py, || {
            let m = self.model()?;
            m.modes().map_err(|e| Failure::model(&self.file, e))
        })?;
        document(py, &model_report::modes(self.at.derivation(), &modes))
    }

    /// Static equilibrium under gravity: the document `ridegen static --format json` prints,
    /// `{"total_weight_n", "contacts": [{"name", "load_n"}], "deflections": {coordinate: value},
    /// "joints": [{"name", "vertical_n", "fore_aft_n", "roll_moment_nm"}]}`.
    #[pyo3(name = "static")]
    fn statics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let eq = self
            .model()
            .and_then(|m| m.static_equilibrium().map_err(|e| Failure::model(&self.file, e)))
            .map_err(|e| e.into_py(py))?;
        document(py, &model_report::statics(&eq))
    }

    /// The review card `ridegen card` prints: the model's physical summary as text.
    fn card(&self, py: Python<'_>) -> PyResult<String> {
        detached(py, || {
            let m = self.model()?;
            let modes = m.modes().map_err(|e| Failure::model(&self.file, e))?;
            card::review_card(&m, self.at.parameters(), &modes).map_err(|e| Failure::model(&self.file, e))
        })
    }

    /// Frequency-domain ride response on a road at a speed: the document `ridegen response
    /// --format json` prints (`speed_kmh`, `road`, `outputs: {name: {rms, weighted_rms,
    /// weighting[, zero_by_structure]}}`, `vibration_totals`, `tracks`), plus the NumPy arrays
    /// of the grid `frequencies_hz`, the temporal road PSD `road_psd` and each output's `psd`. A model with contacts at both sides runs on two wheel tracks
    /// (`coherence`: "isotropic" (default), "identical" or "uncorrelated"; `track_width`: one
    /// width for every axle, m, default each axle's own), reported as `tracks`.
    #[pyo3(signature = (road = "iso8608:B", speed_kmh = 60.0, band = None, points = response::DEFAULT_POINTS, weighting = None, coherence = None, track_width = None))]
    #[allow(clippy::too_many_arguments)]
    fn response<'py>(
        &self,
        py: Python<'py>,
        road: &str,
        speed_kmh: f64,
        band: Option<(f64, f64)>,
        points: usize,
        weighting: Option<&Bound<'py, PyDict>>,
        coherence: Option<&str>,
        track_width: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let weighting = read_weighting(weighting)?;
        let resp = detached(py, || {
            let profile =
                RoadProfile::parse(road).map_err(|e| Failure::value(format!("road={road:?}: {e}")))?;
            let v = response::speed_mps(speed_kmh).map_err(|e| Failure::value(format!("speed_kmh: {e}")))?;
            let band = match band {
                Some((lo, hi)) => response::band(lo, hi).map_err(|e| Failure::value(format!("band: {e}")))?,
                None => Band::ISO_2631,
            };
            let grid = LogGrid::new(band, points).map_err(|e| Failure::value(format!("points: {e}")))?;
            response::road_band_at_speed(&profile, v, band)
                .map_err(|e| Failure::value(format!("speed_kmh={speed_kmh}: {e}")))?;
            let reqs = self.requests(&weighting, None)?;
            let tracks = chosen_tracks(self.at.model(), coherence, track_width)?;
            let mut backend = Planned::new(self.plan.clone());
            response::ride_response_with(
                &mut backend,
                self.at.derivation(),
                self.at.parameters(),
                &reqs,
                &profile,
                v,
                &grid,
                tracks.as_ref(),
            )
            .map(|r| (r, tracks, profile))
            .map_err(|e| Failure::model(&self.file, e))
        })?;
        let (resp, tracks, profile) = resp;
        let (derivation, params) = (self.at.derivation(), self.at.parameters());
        let totals = ride_report::response_totals(derivation, &resp);
        let tracks = ride_report::tracks_json(derivation, params, tracks.as_ref());
        let d = document(
            py,
            &ride_report::response(speed_kmh, road, &profile, &resp, &totals, tracks),
        )?;
        let outputs = d.get_item("outputs")?;
        for o in &resp.outputs {
            outputs
                .get_item(&o.name)?
                .set_item("psd", o.psd.clone().into_pyarray(py))?;
        }
        d.set_item(
            "frequencies_hz",
            resp.grid.frequencies().to_vec().into_pyarray(py),
        )?;
        d.set_item("road_psd", resp.road_psd.clone().into_pyarray(py))?;
        Ok(d)
    }

    /// The receptance of every output to every road input alone, at each frequency of `f_hz`
    /// (Hz, finite, ≥ 0): a complex array of shape `(len(f_hz), outputs, inputs)`,
    /// `H[k, o, j] = (Oq − ω²Oa + iωOv) X_j + (Or + iωOrv) e_j` with
    /// `(K − ω²M + iωC) X_j = (Kq + iωCq) e_j`, `ω = 2π f_hz[k]`. Solved on the model's
    /// run-time plan (the structure-specialised LDLᵀ) without the GIL; a contiguous float64
    /// `f_hz` is read in place.
    fn frequency_response<'py>(
        &self,
        py: Python<'py>,
        f_hz: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, numpy::PyArray3<Complex64>>> {
        let f_hz: PyReadonlyArray1<'py, f64> = float_array(f_hz, "f_hz")?;
        let copied;
        let f: &[f64] = match f_hz.as_slice() {
            Ok(s) => s,
            Err(_) => {
                copied = f_hz.as_array().to_vec();
                &copied
            }
        };
        let (o, r) = (
            self.at.derivation().outputs.len(),
            self.at.derivation().inputs.len(),
        );
        let data = detached(py, || {
            if let Some(bad) = f.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
                return Err(Failure::value(format!(
                    "f_hz: every frequency must be finite and non-negative, got {bad}"
                )));
            }
            let tracked: Vec<usize> = (0..o).collect();
            let mut backend = Planned::new(self.plan.clone());
            backend
                .prepare(self.at.parameters(), &tracked)
                .map_err(|e| Failure::model(&self.file, e))?;
            let t = ContactTransfers::compute_with(&mut backend, &tracked, r, f)
                .map_err(|e| Failure::model(&self.file, e))?;
            // h[o][k * R + j] → (k, o, j).
            let mut data = vec![Complex64::new(0.0, 0.0); f.len() * o * r];
            for (oi, h) in t.h.iter().enumerate() {
                for k in 0..f.len() {
                    for j in 0..r {
                        data[(k * o + oi) * r + j] = h[k * r + j];
                    }
                }
            }
            Ok(data)
        })?;
        let a = Array3::from_shape_vec((f.len(), o, r), data)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(a.into_pyarray(py))
    }

    /// A seeded ISO 8608 road input, as `ridegen simulate --road` synthesises it: every
    /// contact's elevation (m) and its rate (m/s) at `rate_hz` for `duration_s` at
    /// `speed_kmh`, each delayed by its distance behind the front contact; a model with wheels
    /// at both sides on two correlated tracks (`coherence`, `track_width` as for `response`).
    /// Returns `{"rate_hz", "time", "contacts", "elevation", "elevation_rate", "harmonics",
    /// "repeats", "tracks"}`, the arrays of shape `(samples, inputs)` — what `simulate` takes.
    #[pyo3(signature = (road = "iso8608:B", speed_kmh = 60.0, duration_s = 60.0, rate_hz = 1000.0, seed = 1, coherence = None, track_width = None))]
    #[allow(clippy::too_many_arguments)]
    fn road_input<'py>(
        &self,
        py: Python<'py>,
        road: &str,
        speed_kmh: f64,
        duration_s: f64,
        rate_hz: f64,
        seed: u64,
        coherence: Option<&str>,
        track_width: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (input, tracks) = detached(py, || {
            let profile =
                RoadProfile::parse(road).map_err(|e| Failure::value(format!("road={road:?}: {e}")))?;
            let v = response::speed_mps(speed_kmh).map_err(|e| Failure::value(format!("speed_kmh: {e}")))?;
            let tracks = chosen_tracks(self.at.model(), coherence, track_width)?;
            let settings = ridegen_analysis::simulate::SimulationSettings {
                road: profile,
                speed_mps: v,
                duration_s,
                rate_hz,
                seed,
                lead_in_s: 0.0,
                tracks,
            };
            let model = self.model()?;
            let input = ridegen_analysis::simulate::road_input(&model, self.at.parameters(), &settings)
                .map_err(|e| Failure::value(e.to_string()))?;
            Ok((input, tracks))
        })?;
        let n = input.record_len();
        let columns = |h: &[Vec<f64>]| {
            Array2::from_shape_fn((n, h.len()), |(i, j)| h[j][input.lead_len() + i]).into_pyarray(py)
        };
        let d = PyDict::new(py);
        d.set_item("rate_hz", rate_hz)?;
        d.set_item(
            "time",
            Array1::from_iter((0..n).map(|i| i as f64 / rate_hz)).into_pyarray(py),
        )?;
        d.set_item(
            "contacts",
            input.contacts.iter().map(|c| c.0.clone()).collect::<Vec<_>>(),
        )?;
        d.set_item("elevation", columns(input.elevation()))?;
        d.set_item("elevation_rate", columns(input.elevation_rate()))?;
        d.set_item("harmonics", input.harmonics)?;
        d.set_item("repeats", input.repeats)?;
        d.set_item("tracks", tracks.map(|t| t.coherence.name()))?;
        Ok(d)
    }

    /// Time-domain simulation on a given road input (the command line's one time-domain loop,
    /// Newmark average acceleration, with its digital ISO 2631-1 weighting and metrics).
    ///
    /// `elevation`: float array of shape `(samples, inputs)`, each contact's road elevation
    /// (m) at `rate_hz`; `elevation_rate`: the same shape, dr/dt (m/s), or `None` for
    /// `numpy.gradient(elevation, 1/rate_hz, axis=0)`. The model starts at rest. Returns
    /// `{"rate_hz", "time", "outputs": {name: {"weighting", "rms", "a_w", "vdv", "mtvv",
    /// "crest_factor", "history", "weighted"}}}`.
    #[pyo3(signature = (elevation, rate_hz, elevation_rate = None, outputs = None, weighting = None))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        elevation: &Bound<'py, PyAny>,
        rate_hz: f64,
        elevation_rate: Option<&Bound<'py, PyAny>>,
        outputs: Option<Vec<String>>,
        weighting: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let elevation: PyReadonlyArray2<'py, f64> = float_array(elevation, "elevation")?;
        let elevation_rate: Option<PyReadonlyArray2<'py, f64>> = elevation_rate
            .map(|a| float_array(a, "elevation_rate"))
            .transpose()?;
        let weighting = read_weighting(weighting)?;
        let r = self.at.derivation().inputs.len();
        let z = columns(&elevation, "elevation", r)?;
        let zd = match &elevation_rate {
            Some(a) => {
                if a.shape() != elevation.shape() {
                    return Err(PyValueError::new_err(format!(
                        "elevation_rate: shape {:?} differs from elevation's {:?}",
                        a.shape(),
                        elevation.shape()
                    )));
                }
                Some(columns(a, "elevation_rate", r)?)
            }
            None => None,
        };
        let sim = detached(py, move || {
            if !(rate_hz > 0.0 && rate_hz.is_finite()) {
                return Err(Failure::value(format!(
                    "rate_hz: must be a positive finite number, got {rate_hz}"
                )));
            }
            let reqs = self.requests(&weighting, outputs.as_deref())?;
            simulate::check_rate(&reqs, rate_hz).map_err(|e| Failure::value(format!("rate_hz: {e}")))?;
            let zd = zd.unwrap_or_else(|| z.iter().map(|s| gradient(s, rate_hz)).collect());
            let contacts = response::contact_offsets(&self.at.derivation().model, self.at.parameters())
                .map_err(|e| Failure::model(&self.file, e))?;
            let road = RoadInput::from_histories(contacts, z, zd, rate_hz).map_err(Failure::value)?;
            let model = self.model()?;
            simulate::simulate_on(&model, &reqs, &road).map_err(|e| match e {
                simulate::SimulateError::NotFinite { .. } => Failure::model(&self.file, e),
                e => Failure::value(e),
            })
        })?;
        let out = PyDict::new(py);
        for o in sim.outputs {
            let d = PyDict::new(py);
            let m = &o.metrics;
            d.set_item("weighting", weighting_name(o.weighting))?;
            d.set_item("rms", m.rms)?;
            d.set_item("a_w", m.a_w)?;
            d.set_item("vdv", m.vdv)?;
            d.set_item("mtvv", m.mtvv)?;
            d.set_item("crest_factor", m.crest_factor)?;
            d.set_item("history", o.raw.into_pyarray(py))?;
            if o.weighting.is_some() {
                d.set_item("weighted", o.weighted.into_pyarray(py))?;
            } else {
                d.set_item("weighted", py.None())?;
            }
            out.set_item(o.name, d)?;
        }
        let d = PyDict::new(py);
        d.set_item("rate_hz", rate_hz)?;
        d.set_item("time", sim.time.into_pyarray(py))?;
        d.set_item("outputs", out)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "<ridegen.Model '{}' from {}: {} coordinates, {} inputs, {} outputs>",
            self.at.derivation().model.name,
            self.file,
            self.at.derivation().coordinates.len(),
            self.at.derivation().inputs.len(),
            self.at.derivation().outputs.len()
        )
    }
}

/// Loads a model file, derives its equations of motion and applies `set` (parameter name →
/// SI number, or a string with a unit such as `"400 N/mm"`), as `ridegen … --set` does.
#[pyfunction]
#[pyo3(signature = (path, set = None))]
fn load(py: Python<'_>, path: PathBuf, set: Option<&Bound<'_, PyDict>>) -> PyResult<PyModel> {
    let set = read_set(set)?;
    let model = detached(py, || {
        let (at, warnings) = prepare(&path, &set)?;
        let file = path.display().to_string();
        let plan = at
            .file()
            .plan()
            .map_err(|e| Failure::model(&file, format!("the model's solver plan cannot be built: {e}")))?;
        Ok(PyModel {
            file,
            warnings,
            at,
            plan,
        })
    })?;
    // The model's warnings (usable, but suspicious), as the command line prints them.
    for w in &model.warnings {
        warn(py, &w.text())?;
    }
    Ok(model)
}

/// Runs a study file as `ridegen study` does (the frequency-domain cases and the study's
/// `time_domain:` comparison) without writing anything: the document `ridegen study --format
/// json` prints, with `files` empty. Each output zero by structure under the study's road
/// input is a `UserWarning`, as the command line prints it.
#[pyfunction]
fn study<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let file = path.display().to_string();
    let (text, warnings) = detached(py, || {
        let spec = studies::load_study(&path).map_err(|e| match e {
            studies::StudyError::Invalid(d) => diagnostics(&d),
            other => Failure::model(&file, other),
        })?;
        let mut results = studies::run(&spec).map_err(|e| Failure::model(&file, e))?;
        let warnings = ridegen_report::study::zero_by_structure_warnings(&spec, &results);
        results.time_domain =
            studies::time_domain::run(&spec, &results, &ridegen_analysis::progress::NoProgress)
                .map_err(|e| Failure::model(&file, e))?;
        let doc = ridegen_report::study::results_json(&spec, &results, &[]);
        let text = serde_json::to_string(&doc).map_err(|e| Failure::model(&file, e))?;
        Ok((text, warnings))
    })?;
    for w in &warnings {
        warn(py, w)?;
    }
    py.import("json")?.call_method1("loads", (text,))
}

/// Issues `text` as a Python `UserWarning`.
fn warn(py: Python<'_>, text: &str) -> PyResult<()> {
    let text =
        std::ffi::CString::new(text.replace('\0', " ")).map_err(|e| PyValueError::new_err(e.to_string()))?;
    PyErr::warn(py, &py.get_type::<pyo3::exceptions::PyUserWarning>(), &text, 1)
}

/// Compares two versions of a model by their consequences, as `ridegen diff OLD NEW` does:
/// the document `ridegen diff --format json` prints. `old` and `new` are files or git
/// revisions `REV:PATH`; `study` compares on that study's cases instead of ISO 8608 class B at
/// 40, 60, 80 km/h; `fail_on` (`"modes>2%,aw>5%,static>1%"`) fills `failed_rules`.
#[pyfunction]
#[pyo3(signature = (old, new, study = None, fail_on = None))]
fn diff<'py>(
    py: Python<'py>,
    old: String,
    new: String,
    study: Option<PathBuf>,
    fail_on: Option<String>,
) -> PyResult<Bound<'py, PyAny>> {
    use ridegen_analysis::diff::{self as diffs, CaseSet, DiffError, Side};
    let text = detached(py, || {
        let rules = match &fail_on {
            Some(text) => diffs::parse_rules(text).map_err(|e| Failure::value(format!("fail_on: {e}")))?,
            None => Vec::new(),
        };
        let cases = match &study {
            Some(path) => CaseSet::Study(Box::new(studies::load_study(path).map_err(|e| match e {
                studies::StudyError::Invalid(d) => diagnostics(&d),
                other => Failure::model(&path.display().to_string(), other),
            })?)),
            None => CaseSet::standard(),
        };
        let side_error = |e: DiffError| match e {
            DiffError::Invalid {
                side,
                mut diagnostics,
                ..
            } => {
                for d in &mut diagnostics.items {
                    d.message = format!("{} model: {}", side.name(), d.message);
                }
                self::diagnostics(&diagnostics)
            }
            DiffError::Read { ref spec, .. } => Failure::model(&spec.clone(), e),
            DiffError::Analysis { side, .. } => {
                Failure::model(if side == Side::Old { &old } else { &new }, e)
            }
            other => Failure::model(&old, other),
        };
        let a = diffs::read_version(&old, Side::Old).map_err(side_error)?;
        let b = diffs::read_version(&new, Side::New).map_err(side_error)?;
        let comparison = diffs::compare(&a, &b, &cases).map_err(side_error)?;
        let violations = comparison.violations(&rules);
        serde_json::to_string(&diff_report::to_json(&old, &new, &comparison, &violations))
            .map_err(|e| Failure::model(&old, e))
    })?;
    py.import("json")?.call_method1("loads", (text,))
}

/// The compiled module; `import ridegen` re-exports it.
#[pymodule]
fn _ridegen(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ModelError", m.py().get_type::<ModelError>())?;
    m.add_class::<Diagnostic>()?;
    m.add_class::<PyModel>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(study, m)?)?;
    m.add_function(wrap_pyfunction!(diff, m)?)?;
    Ok(())
}
