//! One FMU instance in safe Rust: the model from the resources, its parameter values, the
//! inputs, and the stepping. The C entry points ([`crate::abi`]) are thin wrappers over it.
//!
//! # Stepping: the discrete-time Newmark system
//!
//! The FMU is the recurrence `ridegen simulate` steps ([`DenseStepper`], Newmark average
//! acceleration), one step per `doStep` of the communication step size. The scheme is
//! implicit in the input: the state at `t + h` depends on the road input at `t + h`. So the
//! state at the current communication point is evaluated lazily, from the state committed at
//! the previous point and the inputs as they are *now*: an importer that sets the inputs at a
//! communication point and then reads the outputs gets, to rounding, the numbers
//! `ridegen simulate` gives on the same input samples. The next `doStep` commits that state.
//! At the start (after initialisation, before the first step) the state is at rest with the
//! acceleration consistent with the inputs then set, as `simulate` starts.
//!
//! A step size other than the last one rebuilds the recurrence (a factorisation of an N×N
//! matrix). Setting a parameter (all are tunable) re-evaluates the matrices at the next
//! evaluation: the step that ends at the current communication point is taken with the new
//! values, from the committed displacements and velocities, with the acceleration made
//! consistent with the new matrices.

use crate::variables::{Role, Variables};
use nalgebra::{DMatrix, DVector};
use ridegen_analysis::front::{ModelFile, Refusal};
use ridegen_analysis::simulate::{DenseStepper, Stepper};
use ridegen_model_spec::spec::{LoadError, Model, ParameterSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The model file in the FMU's `resources/`.
pub const MODEL_FILE: &str = "model.yaml";
/// The parameters' start values in `resources/`: `NAME=VALUE` lines, SI, shortest round-trip
/// digits (the model's defaults with `ridegen fmu --set` applied).
pub const STARTS_FILE: &str = "start-values.txt";
/// Step used to build the recurrence before the first `doStep` gives one (only the start,
/// which does not depend on the step, is evaluated with it).
const PROVISIONAL_STEP: f64 = 1e-3;

/// The instance's state machine (FMI 3.0 co-simulation without event mode).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// After instantiation or reset.
    Instantiated,
    /// Between enter and exit initialisation mode.
    Initialization,
    /// Stepping.
    Step,
    /// After terminate.
    Terminated,
}

/// The numbers of the model at the current parameters and step.
struct Built {
    stepper: DenseStepper,
    h: f64,
    mass: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    damping: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    input_stiffness: DMatrix<f64>,
    input_damping: DMatrix<f64>,
}

/// A committed state: `[q | q̇ | q̈]` and the input `[r | ṙ]` it was computed with.
#[derive(Debug, Clone)]
struct Committed {
    state: Vec<f64>,
    input: Vec<f64>,
}

/// An FMU instance.
pub struct Instance {
    /// The model file, through the front door: loaded and derived once.
    file: Arc<ModelFile>,
    /// The variables (value references).
    pub variables: Variables,
    starts: ParameterSet,
    params: ParameterSet,
    u: Vec<f64>,
    time: f64,
    /// The state machine.
    pub mode: Mode,
    committed: Option<Committed>,
    /// The size of the step that ends at the current time (`None` before the first step).
    pending_h: Option<f64>,
    built: Option<Built>,
    /// Outputs and state at the current time and inputs (cleared when anything changes).
    current: Option<(Vec<f64>, Vec<f64>)>,
}

/// Reads and derives the model in `resources` and its start values, checking the token.
fn load(resources: &Path, token: &str) -> Result<(Arc<ModelFile>, ParameterSet), String> {
    let model_path = resources.join(MODEL_FILE);
    let starts_path = resources.join(STARTS_FILE);
    // The one input policy: regular files of bounded size (a FIFO planted in an unpacked FMU
    // never blocks the importer).
    let read = |p: &PathBuf| {
        ridegen_model_spec::source::read_bytes(p, ridegen_model_spec::source::MAX_SOURCE_BYTES)
            .map_err(|e| e.to_string())
    };
    let (yaml, starts) = (read(&model_path)?, read(&starts_path)?);
    let expected = crate::description::instantiation_token(&yaml, &starts);
    if token != expected {
        return Err(format!(
            "instantiation token {token} does not match the resources in {} ({expected}): \
             the FMU's modelDescription.xml and resources/ come from different exports",
            resources.display()
        ));
    }
    let file = match ModelFile::open(&model_path) {
        Ok(m) => Arc::new(m),
        Err(LoadError::Invalid(d)) => return Err(d.to_string()),
        Err(e) => return Err(e.to_string()),
    };
    let mut params = file.model().default_parameters();
    let text = String::from_utf8(starts).map_err(|_| format!("{} is not UTF-8", starts_path.display()))?;
    for (i, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let bad = |m: String| format!("{}:{}: {m}", starts_path.display(), i + 1);
        let (name, value) = line
            .split_once('=')
            .ok_or_else(|| bad(format!("expected NAME=VALUE, got '{line}'")))?;
        let value: f64 = value
            .trim()
            .parse()
            .map_err(|_| bad(format!("'{}' is not a number", value.trim())))?;
        params.set(name.trim(), value).map_err(|e| bad(e.to_string()))?;
    }
    Ok((file, params))
}

/// Where a parameter's value came from, for the validation's messages: set through FMI
/// (differs from the start value), or the FMU's start value (differs from the model file's).
fn origin(model: &Model, starts: &ParameterSet, params: &ParameterSet, name: &str) -> Option<String> {
    let file_value = model.parameters.iter().find(|p| p.name == name).map(|p| p.value);
    if params.get(name) != starts.get(name) {
        Some(format!("fmi3SetFloat64 {name}"))
    } else if starts.get(name) != file_value {
        Some(format!("the start value of {name} ({STARTS_FILE})"))
    } else {
        None
    }
}

/// The validation's refusal as one message (the diagnostics, located in the model file).
fn refusal(r: Refusal) -> String {
    match r {
        Refusal::Invalid(d) => d.to_string(),
        other => other.to_string(),
    }
}

impl Instance {
    /// An instance of the FMU whose resources are in `resources`, checking the instantiation
    /// token against them.
    pub fn new(resources: &Path, token: &str) -> Result<Instance, String> {
        let (file, starts) = load(resources, token)?;
        // The start values, validated as `--set` values are (a hand-edited start-values.txt).
        let file = file
            .at_values(starts.clone(), &|name| {
                origin(file.model(), &starts, &starts, name)
            })
            .map_err(refusal)?
            .file()
            .clone();
        let variables = Variables::of(file.model(), file.derivation())?;
        let u = vec![0.0; 2 * variables.contacts];
        Ok(Instance {
            file,
            variables,
            params: starts.clone(),
            starts,
            u,
            time: 0.0,
            mode: Mode::Instantiated,
            committed: None,
            pending_h: None,
            built: None,
            current: None,
        })
    }

    /// Back to the state after instantiation: start values, time 0, at rest.
    pub fn reset(&mut self) {
        self.params = self.starts.clone();
        self.u.fill(0.0);
        self.time = 0.0;
        self.mode = Mode::Instantiated;
        self.committed = None;
        self.pending_h = None;
        self.built = None;
        self.current = None;
    }

    /// The current time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Enters initialisation mode at `start` (s).
    pub fn enter_initialization(&mut self, start: f64) -> Result<(), String> {
        if self.mode != Mode::Instantiated {
            return Err(format!("enter initialization mode in {:?} mode", self.mode));
        }
        if !start.is_finite() {
            return Err(format!("start time {start} is not finite"));
        }
        self.time = start;
        self.mode = Mode::Initialization;
        Ok(())
    }

    /// Leaves initialisation mode for step mode: the model is evaluated at the parameters set
    /// (an error names what makes it unusable).
    pub fn exit_initialization(&mut self) -> Result<(), String> {
        if self.mode != Mode::Initialization {
            return Err(format!("exit initialization mode in {:?} mode", self.mode));
        }
        self.evaluate()?;
        self.mode = Mode::Step;
        Ok(())
    }

    /// Terminates.
    pub fn terminate(&mut self) -> Result<(), String> {
        if !matches!(self.mode, Mode::Step | Mode::Initialization) {
            return Err(format!("terminate in {:?} mode", self.mode));
        }
        self.mode = Mode::Terminated;
        Ok(())
    }

    /// Sets Float64 variables.
    pub fn set(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        if vrs.len() != values.len() {
            return Err(format!(
                "{} values for {} value references (every variable is a scalar)",
                values.len(),
                vrs.len()
            ));
        }
        if self.mode == Mode::Terminated {
            return Err("set a variable after terminate".into());
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = self
                .variables
                .get(vr)
                .ok_or_else(|| format!("no variable has value reference {vr}"))?;
            let name = v.name.clone();
            if !value.is_finite() {
                return Err(format!("{name} = {value}: not a finite number"));
            }
            match v.role {
                Role::Parameter(i) => {
                    let pname = &self.file.model().parameters[i].name;
                    if self.params.get(pname) != Some(value) {
                        self.params
                            .set(pname, value)
                            .map_err(|e| format!("{name}: {e}"))?;
                        self.built = None;
                    }
                }
                Role::Elevation(j) => self.u[j] = value,
                Role::ElevationRate(j) => self.u[self.variables.contacts + j] = value,
                Role::Time | Role::Output(_) => {
                    return Err(format!("{name} (value reference {vr}) cannot be set"));
                }
            }
            self.current = None;
        }
        Ok(())
    }

    /// Gets Float64 variables into `values`.
    pub fn get(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), String> {
        if vrs.len() != values.len() {
            return Err(format!(
                "{} values for {} value references (every variable is a scalar)",
                values.len(),
                vrs.len()
            ));
        }
        for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
            let role = self
                .variables
                .get(vr)
                .ok_or_else(|| format!("no variable has value reference {vr}"))?
                .role;
            *value = match role {
                Role::Time => self.time,
                Role::Parameter(i) => self.params.values()[i],
                Role::Elevation(j) => self.u[j],
                Role::ElevationRate(j) => self.u[self.variables.contacts + j],
                Role::Output(k) => {
                    if self.mode == Mode::Instantiated {
                        return Err("outputs are available from initialization mode on".into());
                    }
                    self.evaluate()?[k]
                }
            };
        }
        Ok(())
    }

    /// One communication step from `t` (the current time) of size `h`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        if self.mode != Mode::Step {
            return Err(format!("doStep in {:?} mode", self.mode));
        }
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!("communication step size {h} is not positive and finite"));
        }
        // The importer's own time arithmetic may differ from ours by rounding.
        let tol = 1e-9 * h + 8.0 * f64::EPSILON * self.time.abs();
        if (t - self.time).abs() > tol {
            return Err(format!(
                "doStep from t = {t} s, but the FMU is at t = {} s",
                self.time
            ));
        }
        self.evaluate()?;
        let (_, state) = self.current.take().expect("evaluated");
        self.committed = Some(Committed {
            state,
            input: self.u.clone(),
        });
        self.pending_h = Some(h);
        self.time = t + h;
        Ok(())
    }

    /// Builds the recurrence at the current parameters and the pending step.
    fn build(&mut self) -> Result<(), String> {
        let h = self.pending_h.unwrap_or(PROVISIONAL_STEP);
        if self.built.as_ref().is_some_and(|b| b.h == h) {
            return Ok(());
        }
        // The model at these values only through the front door's one validation: a value that
        // `--set` refuses is refused here with the same message.
        let (starts, params) = (&self.starts, &self.params);
        let at = self
            .file
            .at_values(params.clone(), &|name| {
                origin(self.file.model(), starts, params, name)
            })
            .map_err(refusal)?;
        let model = at.interpreted().map_err(|e| e.to_string())?;
        let outputs: Vec<usize> = (0..self.variables.outputs).collect();
        let stepper = DenseStepper::new(&model, &outputs, h).ok_or_else(|| {
            "the mass matrix or the effective stiffness K + 2/h C + 4/h² M is not positive \
             definite at these parameter values"
                .to_string()
        })?;
        let mass = model
            .mass
            .clone()
            .cholesky()
            .ok_or("the mass matrix is not positive definite at these parameter values")?;
        self.built = Some(Built {
            stepper,
            h,
            mass,
            damping: model.damping.clone(),
            stiffness: model.stiffness.clone(),
            input_stiffness: model.input_stiffness.clone(),
            input_damping: model.input_damping.clone(),
        });
        Ok(())
    }

    /// The outputs at the current time and inputs (computed once per change).
    fn evaluate(&mut self) -> Result<&[f64], String> {
        if self.current.is_none() {
            let rebuilt = self.built.is_none();
            self.build()?;
            let b = self.built.as_mut().expect("built");
            let n = self.file.derivation().coordinates.len();
            match &mut self.committed {
                None => b.stepper.start(&self.u),
                Some(c) => {
                    if rebuilt {
                        // New matrices: the acceleration consistent with them at the committed
                        // displacement, velocity and input.
                        let r = self.variables.contacts;
                        let (q, v) = (
                            DVector::from_column_slice(&c.state[..n]),
                            DVector::from_column_slice(&c.state[n..2 * n]),
                        );
                        let (ur, urd) = (
                            DVector::from_column_slice(&c.input[..r]),
                            DVector::from_column_slice(&c.input[r..]),
                        );
                        let rhs = &b.input_stiffness * ur + &b.input_damping * urd
                            - &b.damping * v
                            - &b.stiffness * q;
                        let a = b.mass.solve(&rhs);
                        c.state[2 * n..].copy_from_slice(a.as_slice());
                    }
                    b.stepper.set_state(&c.state);
                    b.stepper.advance(&self.u);
                }
            }
            let mut y = vec![0.0; self.variables.outputs];
            b.stepper.output(&self.u, &mut y);
            if let Some(k) = y.iter().position(|y| !y.is_finite()) {
                return Err(format!(
                    "output {} is {} at t = {} s: the inputs or parameters make the response overflow",
                    self.file.derivation().outputs[k].name,
                    y[k],
                    self.time
                ));
            }
            self.current = Some((y, b.stepper.state().to_vec()));
        }
        Ok(&self.current.as_ref().expect("evaluated").0)
    }
}
