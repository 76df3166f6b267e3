//! Evaluation of the exact matrices for one parameter set, and the numeric checks that need
//! numbers (mechanisms).

use super::{Derivation, SymMatrix};
use crate::diagnostics::{Diagnostic, Severity};
use crate::spec::ParameterSet;
use crate::symbolic::SymError;
use crate::validate::{Origin, parameter_diagnostic};
use std::fmt;

/// The equations of motion evaluated at one parameter set; dense, row-major, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct NumericModel {
    /// Degrees of freedom N.
    pub n: usize,
    /// Road inputs R.
    pub r: usize,
    /// M, N×N.
    pub mass: Vec<f64>,
    /// C, N×N.
    pub damping: Vec<f64>,
    /// K, N×N.
    pub stiffness: Vec<f64>,
    /// Kq, N×R.
    pub input_stiffness: Vec<f64>,
    /// Cq, N×R.
    pub input_damping: Vec<f64>,
    /// Generalised gravity force, N.
    pub gravity_force: Vec<f64>,
    /// Output rows: (q, q̇, q̈, r, ṙ) coefficients per output.
    pub outputs: Vec<NumericOutput>,
    /// Tire stiffness and axle displacement row, per contact.
    pub contacts: Vec<(f64, Vec<f64>)>,
    /// `g Σ m`, N.
    pub total_weight: f64,
    /// Per joint force component ([`Derivation::joint_forces`], in order): its value in the
    /// unloaded geometry under gravity and its row over q, so the static force is
    /// `gravity + row · q_s`.
    pub joint_forces: Vec<(f64, Vec<f64>)>,
    /// Per joint force component (as `joint_forces`): the coefficients of the time-domain
    /// elements' corrections ([`crate::derive::JointForce::corrections`]).
    pub joint_force_corrections: Vec<Vec<f64>>,
    /// The time domain's piecewise-linear elements ([`Derivation::nonlinear`], in order).
    pub nonlinear: Vec<NumericNonlinear>,
}

/// A [`crate::derive::NonlinearElement`], evaluated.
#[derive(Debug, Clone, PartialEq)]
pub struct NumericNonlinear {
    /// `R` over q.
    pub reading: Vec<f64>,
    /// `F` over q.
    pub force: Vec<f64>,
    /// `g_x`.
    pub gain_x: f64,
    /// `g_v`.
    pub gain_v: f64,
    /// The road input read, with `k_in`, `c_in`.
    pub input: Option<(usize, f64, f64)>,
    /// `φ`'s breakpoints `(y, λ)`.
    pub points: Vec<[f64; 2]>,
    /// Slope below the first breakpoint.
    pub below: f64,
    /// Slope above the last breakpoint.
    pub above: f64,
    /// In its reported state above (`true`) or below `threshold`.
    pub state_above: bool,
    /// See `state_above`.
    pub threshold: f64,
}

/// One output row, evaluated.
#[derive(Debug, Clone, PartialEq)]
pub struct NumericOutput {
    /// Coefficients of q.
    pub displacement: Vec<f64>,
    /// Coefficients of q̇.
    pub velocity: Vec<f64>,
    /// Coefficients of q̈.
    pub acceleration: Vec<f64>,
    /// Coefficients of r.
    pub road: Vec<f64>,
    /// Coefficients of ṙ.
    pub road_rate: Vec<f64>,
}

/// Why evaluation failed (a parameter set that makes a denominator zero, or a non-finite
/// result).
#[derive(Debug, Clone, PartialEq)]
pub struct EvalError {
    /// Which quantity.
    pub what: String,
    /// The symbolic engine's reason.
    pub reason: String,
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot evaluate {}: {}", self.what, self.reason)
    }
}

impl std::error::Error for EvalError {}

fn eval_all(exprs: &[crate::symbolic::Expr], p: &ParameterSet, what: &str) -> Result<Vec<f64>, EvalError> {
    exprs
        .iter()
        .map(|e| e.eval(&|s| p.lookup(s)))
        .collect::<Result<Vec<f64>, SymError>>()
        .map_err(|e| EvalError {
            what: what.to_string(),
            reason: e.to_string(),
        })
}

impl SymMatrix {
    /// Row-major values at a parameter set.
    pub fn eval(&self, p: &ParameterSet) -> Result<Vec<f64>, EvalError> {
        eval_all(&self.entries, p, "matrix")
    }
}

impl Derivation {
    /// Evaluates every matrix and map at a parameter set.
    pub fn evaluate(&self, p: &ParameterSet) -> Result<NumericModel, EvalError> {
        let outputs = self
            .outputs
            .iter()
            .map(|o| {
                Ok(NumericOutput {
                    displacement: eval_all(&o.displacement, p, &o.name)?,
                    velocity: eval_all(&o.velocity, p, &o.name)?,
                    acceleration: eval_all(&o.acceleration, p, &o.name)?,
                    road: eval_all(&o.road, p, &o.name)?,
                    road_rate: eval_all(&o.road_rate, p, &o.name)?,
                })
            })
            .collect::<Result<Vec<_>, EvalError>>()?;
        let contacts = self
            .contacts
            .iter()
            .map(|c| {
                Ok((
                    eval_all(std::slice::from_ref(&c.tire_stiffness), p, &c.name)?[0],
                    eval_all(&c.axle_displacement, p, &c.name)?,
                ))
            })
            .collect::<Result<Vec<_>, EvalError>>()?;
        Ok(NumericModel {
            n: self.coordinates.len(),
            r: self.inputs.len(),
            mass: eval_all(&self.mass.entries, p, "M")?,
            damping: eval_all(&self.damping.entries, p, "C")?,
            stiffness: eval_all(&self.stiffness.entries, p, "K")?,
            input_stiffness: eval_all(&self.input_stiffness.entries, p, "Kq")?,
            input_damping: eval_all(&self.input_damping.entries, p, "Cq")?,
            gravity_force: eval_all(&self.gravity_force, p, "gravity force")?,
            outputs,
            contacts,
            total_weight: eval_all(std::slice::from_ref(&self.total_weight), p, "total weight")?[0],
            joint_forces: self
                .joint_forces
                .iter()
                .map(|f| {
                    let what = &f.dynamic.name;
                    Ok((
                        eval_all(std::slice::from_ref(&f.gravity), p, what)?[0],
                        eval_all(&f.dynamic.displacement, p, what)?,
                    ))
                })
                .collect::<Result<Vec<_>, EvalError>>()?,
            joint_force_corrections: self
                .joint_forces
                .iter()
                .map(|f| eval_all(&f.corrections, p, &f.dynamic.name))
                .collect::<Result<Vec<_>, EvalError>>()?,
            nonlinear: self
                .nonlinear
                .iter()
                .map(|e| {
                    let one = |x: &crate::symbolic::Expr| {
                        eval_all(std::slice::from_ref(x), p, &e.name).map(|v| v[0])
                    };
                    Ok(NumericNonlinear {
                        reading: eval_all(&e.reading, p, &e.name)?,
                        force: eval_all(&e.force, p, &e.name)?,
                        gain_x: one(&e.gain_x)?,
                        gain_v: one(&e.gain_v)?,
                        input: match &e.input {
                            Some((c, k, d)) => Some((*c, one(k)?, one(d)?)),
                            None => None,
                        },
                        points: e
                            .points
                            .iter()
                            .map(|[y, l]| Ok([one(y)?, one(l)?]))
                            .collect::<Result<Vec<_>, EvalError>>()?,
                        below: one(&e.below)?,
                        above: one(&e.above)?,
                        state_above: e.state_above,
                        threshold: one(&e.threshold)?,
                    })
                })
                .collect::<Result<Vec<_>, EvalError>>()?,
        })
    }
}

/// Relative pivot at or below which a coordinate is degenerate: after eliminating the earlier
/// coordinates, at most this fraction of its own diagonal entry is left.
pub const DEGENERATE_PIVOT: f64 = 1e-9;

/// A value as people write it: `2e5`, `1e300`, `0.35`.
pub fn short(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-3..1e5).contains(&v.abs()) {
        let t = format!("{v:.3e}");
        // 2.000e5 → 2e5
        match t.split_once('e') {
            Some((m, e)) => {
                let m = m.trim_end_matches('0').trim_end_matches('.');
                format!("{m}e{e}")
            }
            None => t,
        }
    } else {
        let t = format!("{v:.4}");
        if t.contains('.') {
            t.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            t
        }
    }
}

/// One element's share of a matrix: a spring, tire, damper, mass or inertia term.
#[derive(Debug, Clone, PartialEq)]
pub struct Contribution {
    /// `stiffness`, `damping` or `mass`.
    pub kind: &'static str,
    /// Its coefficient's value (SI).
    pub value: f64,
    /// Its weight in the checked matrix: `value · s^k · max d²` (`s = 2πf`, `k` 0, 1, 2).
    pub weight: f64,
    /// The coefficient as written (an expression in the parameters).
    pub text: String,
    /// The parameters in it.
    pub parameters: Vec<String>,
}

/// What makes the model's matrices numerically unusable at a parameter set.
#[derive(Debug, Clone, PartialEq)]
pub enum Degeneracy {
    /// The coordinate can move without deforming any spring or tire, whatever their values
    /// (it stays degenerate with every element coefficient set to 1).
    Mechanism {
        /// Index into [`Derivation::coordinates`].
        coordinate: usize,
    },
    /// The coordinate is connected, but the element values are so far apart that its share
    /// of the matrix is lost to round-off (with every coefficient 1 it is not degenerate).
    IllConditioned {
        /// Index into [`Derivation::coordinates`].
        coordinate: usize,
        /// `None`: the stiffness K; `Some(f)`: `K + sC + s²M` at `s = 2πf`.
        frequency_hz: Option<f64>,
        /// The fraction of the coordinate's diagonal entry left after eliminating the earlier
        /// ones (`1/retained` estimates the condition number; 0: nothing left).
        retained: f64,
        /// The largest contribution on the coordinate.
        largest: Contribution,
        /// The smallest contribution on the coordinate.
        smallest: Contribution,
    },
}

impl Degeneracy {
    /// The coordinate concerned.
    pub fn coordinate(&self) -> usize {
        match self {
            Degeneracy::Mechanism { coordinate } | Degeneracy::IllConditioned { coordinate, .. } => {
                *coordinate
            }
        }
    }

    /// The parameters to look at (of the largest contribution, then the smallest).
    pub fn parameters(&self) -> Vec<String> {
        match self {
            Degeneracy::Mechanism { .. } => Vec::new(),
            Degeneracy::IllConditioned {
                largest, smallest, ..
            } => {
                let mut out = largest.parameters.clone();
                for p in &smallest.parameters {
                    if !out.contains(p) {
                        out.push(p.clone());
                    }
                }
                out
            }
        }
    }

    /// A sentence for people; `origin(name)` may say where a parameter's value came from
    /// (` (--set k_s=1e300)`).
    pub fn describe(&self, d: &Derivation, origin: &dyn Fn(&str) -> String) -> String {
        let name = &d.coordinates[self.coordinate()].name;
        match self {
            Degeneracy::Mechanism { .. } => format!(
                "coordinate '{name}' has no stiffness to ground: it can move without deforming any spring or tire (a mechanism)"
            ),
            Degeneracy::IllConditioned {
                frequency_hz,
                retained,
                largest,
                smallest,
                ..
            } => {
                let matrix = match frequency_hz {
                    None => "the stiffness matrix K".to_string(),
                    Some(f) => format!("the dynamic stiffness K + sC + s²M at {} Hz", short(*f)),
                };
                let kept = if *retained > 0.0 {
                    format!(
                        "only {} of its diagonal entry survives elimination (condition ≳ {})",
                        short(*retained),
                        short(1.0 / retained)
                    )
                } else {
                    "none of its diagonal entry survives elimination (condition beyond 1e16)".to_string()
                };
                let part = |c: &Contribution| {
                    let params: Vec<String> =
                        c.parameters.iter().map(|p| format!("{p}{}", origin(p))).collect();
                    let of = if params.is_empty() || (params.len() == 1 && params[0].starts_with(&c.text)) {
                        params.join(", ")
                    } else {
                        format!("{} in {}", c.text, params.join(", "))
                    };
                    format!("{} {} = {}", c.kind, of, short(c.value))
                };
                format!(
                    "{matrix} is ill-conditioned at coordinate '{name}' (not a mechanism): {kept}; its terms range from {} to {}, a ratio of {}",
                    part(smallest),
                    part(largest),
                    short(largest.weight / smallest.weight)
                )
            }
        }
    }
}

/// An `L D Lᵀ` sweep in declared order of the symmetric `m × m` matrix `a`; the indices whose
/// pivot is at most [`DEGENERATE_PIVOT`] of their own diagonal entry, with that fraction. A
/// degenerate coordinate is removed and the sweep continues.
fn degenerate_pivots(mut a: Vec<f64>, m: usize) -> Vec<(usize, f64)> {
    let diag: Vec<f64> = (0..m).map(|i| a[i * m + i]).collect();
    let mut out = Vec::new();
    for p in 0..m {
        let pivot = a[p * m + p];
        let retained = if diag[p] > 0.0 {
            (pivot / diag[p]).max(0.0)
        } else {
            0.0
        };
        if retained.is_nan() || retained <= DEGENERATE_PIVOT {
            out.push((p, retained));
            for j in 0..m {
                a[p * m + j] = 0.0;
                a[j * m + p] = 0.0;
            }
            a[p * m + p] = 1.0;
            continue;
        }
        for i in p + 1..m {
            let f = a[i * m + p] / pivot;
            if f != 0.0 {
                for j in p..m {
                    a[i * m + j] -= f * a[p * m + j];
                }
            }
        }
    }
    out
}

struct Term {
    kind: &'static str,
    value: f64,
    text: String,
    parameters: Vec<String>,
    /// (coordinate, coefficient) for the coordinates only.
    direction: Vec<(usize, f64)>,
}

impl Derivation {
    fn terms(&self, p: &ParameterSet, with_dynamics: bool) -> Result<Vec<(Term, i32)>, EvalError> {
        let n = self.coordinates.len();
        let mut forms: Vec<(&super::QuadraticForm, &'static str, i32)> =
            vec![(&self.potential, "stiffness", 0)];
        if with_dynamics {
            forms.push((&self.dissipation, "damping", 1));
            forms.push((&self.kinetic, "mass", 2));
        }
        let mut out = Vec::new();
        for (form, kind, power) in forms {
            for t in &form.terms {
                let value = eval_all(std::slice::from_ref(&t.coefficient), p, kind)?[0];
                let mut direction = Vec::new();
                for (i, e) in t.direction.iter().filter(|(i, _)| *i < n) {
                    direction.push((*i, eval_all(std::slice::from_ref(e), p, kind)?[0]));
                }
                out.push((
                    Term {
                        kind,
                        value,
                        text: t.coefficient.to_string(),
                        parameters: t
                            .coefficient
                            .symbols()
                            .iter()
                            .map(|s| s.name().to_string())
                            .collect(),
                        direction,
                    },
                    power,
                ));
            }
        }
        Ok(out)
    }

    /// Mechanisms and ill-conditioning at a parameter set: the stiffness K over the coordinates
    /// that are not free, and for each frequency `f` in `frequencies_hz` the dynamic stiffness
    /// `K + sC + s²M` at the real `s = 2πf` (symmetric positive definite for a sound model,
    /// so its pivots measure conditioning as the analyses meet it). A degenerate pivot is a
    /// mechanism if it stays degenerate with every element coefficient 1 (the geometry alone
    /// allows the motion), otherwise ill-conditioning, with the largest and smallest terms on
    /// the coordinate.
    pub fn degeneracies(
        &self,
        p: &ParameterSet,
        frequencies_hz: &[f64],
    ) -> Result<Vec<Degeneracy>, EvalError> {
        let n = self.coordinates.len();
        let mut out: Vec<Degeneracy> = Vec::new();
        let statics = self.terms(p, false)?;
        let dynamics = if frequencies_hz.is_empty() {
            Vec::new()
        } else {
            self.terms(p, true)?
        };
        let cases = std::iter::once(None).chain(frequencies_hz.iter().map(|&f| Some(f)));
        for f in cases {
            let (terms, idx): (&[(Term, i32)], Vec<usize>) = match f {
                None => (&statics, (0..n).filter(|&i| !self.coordinates[i].free).collect()),
                Some(_) => (&dynamics, (0..n).collect()),
            };
            let s = f.map_or(0.0, |f| 2.0 * std::f64::consts::PI * f);
            let m = idx.len();
            let pos: Vec<Option<usize>> = (0..n).map(|i| idx.iter().position(|&k| k == i)).collect();
            let mut a = vec![0.0; m * m];
            let mut unit = vec![0.0; m * m];
            for (t, k) in terms {
                let w = t.value * s.powi(*k);
                for (i, di) in &t.direction {
                    for (j, dj) in &t.direction {
                        if let (Some(i), Some(j)) = (pos[*i], pos[*j]) {
                            a[i * m + j] += w * di * dj;
                            unit[i * m + j] += di * dj;
                        }
                    }
                }
            }
            if a.iter().any(|v| !v.is_finite()) {
                return Err(EvalError {
                    what: "the dynamic stiffness".into(),
                    reason: "result is not finite".into(),
                });
            }
            let structural: Vec<usize> = degenerate_pivots(unit, m).into_iter().map(|(q, _)| q).collect();
            for (q, retained) in degenerate_pivots(a, m) {
                let coordinate = idx[q];
                if out.iter().any(|d| d.coordinate() == coordinate) {
                    continue;
                }
                if structural.contains(&q) {
                    if f.is_none() {
                        out.push(Degeneracy::Mechanism { coordinate });
                    }
                    continue;
                }
                let on: Vec<Contribution> = terms
                    .iter()
                    .filter_map(|(t, k)| {
                        let d = t.direction.iter().find(|(i, _)| *i == coordinate)?.1;
                        let weight = (t.value * s.powi(*k) * d * d).abs();
                        (weight > 0.0).then(|| Contribution {
                            kind: t.kind,
                            value: t.value,
                            weight,
                            text: t.text.clone(),
                            parameters: t.parameters.clone(),
                        })
                    })
                    .collect();
                let pick = |better: fn(f64, f64) -> bool| {
                    on.iter()
                        .fold(None::<&Contribution>, |acc, c| match acc {
                            Some(b) if !better(c.weight, b.weight) => Some(b),
                            _ => Some(c),
                        })
                        .cloned()
                };
                if let (Some(largest), Some(smallest)) = (pick(|a, b| a > b), pick(|a, b| a < b)) {
                    out.push(Degeneracy::IllConditioned {
                        coordinate,
                        frequency_hz: f,
                        retained,
                        largest,
                        smallest,
                    });
                }
            }
        }
        Ok(out)
    }
}

/// The frequencies (Hz) at which `check` (and the CLI after `--set`) checks the dynamic
/// stiffness `K + sC + s²M` for conditioning: the ends of the ISO 2631-1 band, so a damping
/// rate that swamps the stiffness is found before an analysis meets a singular matrix.
pub const CONDITIONING_HZ: [f64; 2] = [0.5, 80.0];

/// Steps 2–4 of [`Derivation::validate`](crate::validate): evaluates everything an analysis
/// will at `params` — M, C, K, Kq, Cq, the output maps, gravity, the contacts and their
/// stations, the time-domain laws — and reports each quantity that is not a finite number (or
/// a matrix entry beyond the solvers' range), with the parameters in the failing entry
/// (located at the most extreme of them). Then the laws, and the mechanism and conditioning
/// check ([`Derivation::degeneracies`]); it is never skipped silently: if K cannot be
/// evaluated, that is the error reported.
pub(crate) fn numeric_checks(
    d: &Derivation,
    params: &ParameterSet,
    origin: Origin,
    diags: &mut Vec<Diagnostic>,
) {
    check_values(d, params, origin, diags);
}

/// The largest magnitude of a matrix entry or output coefficient an analysis accepts: the
/// solvers square entries (complex pivot magnitudes), the mean squares square the outputs, and
/// `f64` overflows beyond about 1.3e154.
const MAX_MATRIX_ENTRY: f64 = 1e150;

fn check_values(d: &Derivation, params: &ParameterSet, origin: Origin, diags: &mut Vec<Diagnostic>) {
    let coord = |i: usize| d.coordinates[i].name.as_str();
    let input = |j: usize| d.inputs[j].name.as_str();
    let mut quantities: Vec<(String, Vec<(String, &crate::symbolic::Expr)>)> = Vec::new();
    fn matrix<'a>(
        name: &str,
        m: &'a SymMatrix,
        row: &dyn Fn(usize) -> String,
        col: &dyn Fn(usize) -> String,
    ) -> (String, Vec<(String, &'a crate::symbolic::Expr)>) {
        let entries = (0..m.rows)
            .flat_map(|i| (0..m.cols).map(move |j| (i, j)))
            .map(|(i, j)| {
                (
                    format!("{name}[{}, {}] ({}, {})", i + 1, j + 1, row(i), col(j)),
                    m.get(i, j),
                )
            })
            .collect();
        (name.to_string(), entries)
    }
    let by_coord = |j: usize| format!("'{}'", coord(j));
    let by_input = |j: usize| format!("'{}'", input(j));
    quantities.push(matrix("M", &d.mass, &by_coord, &by_coord));
    quantities.push(matrix("C", &d.damping, &by_coord, &by_coord));
    quantities.push(matrix("K", &d.stiffness, &by_coord, &by_coord));
    quantities.push(matrix("Kq", &d.input_stiffness, &by_coord, &by_input));
    quantities.push(matrix("Cq", &d.input_damping, &by_coord, &by_input));
    quantities.push((
        "gravity".into(),
        d.gravity_force
            .iter()
            .enumerate()
            .map(|(i, e)| (format!("the gravity force on '{}'", coord(i)), e))
            .chain(std::iter::once(("the total weight".to_string(), &d.total_weight)))
            .collect(),
    ));
    for o in &d.outputs {
        let mut entries = Vec::new();
        for (what, row, names) in [
            (
                "displacement",
                &o.displacement,
                &by_coord as &dyn Fn(usize) -> String,
            ),
            ("velocity", &o.velocity, &by_coord),
            ("acceleration", &o.acceleration, &by_coord),
            ("road", &o.road, &by_input),
            ("road rate", &o.road_rate, &by_input),
        ] {
            for (j, e) in row.iter().enumerate() {
                entries.push((
                    format!("output '{}' ({what} coefficient of {})", o.name, names(j)),
                    e,
                ));
            }
        }
        quantities.push((o.name.clone(), entries));
    }
    for (c, r) in d.contacts.iter().zip(&d.inputs) {
        let mut entries = vec![
            (
                format!("the tire stiffness of contact '{}'", c.name),
                &c.tire_stiffness,
            ),
            (format!("the station of contact '{}'", r.name), &r.station),
        ];
        for (j, e) in c.axle_displacement.iter().enumerate() {
            entries.push((
                format!("the axle displacement of contact '{}' ('{}')", c.name, coord(j)),
                e,
            ));
        }
        quantities.push((c.name.clone(), entries));
    }
    // The laws first: a table whose velocities do not increase makes its segments' slopes
    // divide by zero, and that is the error to report (at the row), not an overflow at a
    // parameter of the law.
    let before = diags.len();
    check_laws(d, params, origin, diags);
    let laws_failed = diags.len() > before;
    for e in d.nonlinear.iter().filter(|_| !laws_failed) {
        let mut entries: Vec<(String, &crate::symbolic::Expr)> = vec![
            (format!("the law of '{}' ({})", e.name, e.path), &e.below),
            (format!("the law of '{}' ({})", e.name, e.path), &e.above),
            (format!("the law of '{}' ({})", e.name, e.path), &e.threshold),
        ];
        for [y, l] in &e.points {
            entries.push((format!("the law of '{}' ({})", e.name, e.path), y));
            entries.push((format!("the law of '{}' ({})", e.name, e.path), l));
        }
        quantities.push((e.name.clone(), entries));
    }
    let mut failed = false;
    for (name, entries) in &quantities {
        // Matrix entries are squared by the solvers, output coefficients by the mean squares.
        let is_matrix =
            ["M", "C", "K", "Kq", "Cq"].contains(&name.as_str()) || d.outputs.iter().any(|o| o.name == *name);
        let Some((what, expr, reason)) = entries.iter().find_map(|(what, e)| match e.eval(&|s| params.lookup(s)) {
            // A matrix entry beyond 1e150 is finite, but the solvers' pivot tests square it.
            Ok(v) if is_matrix && v.abs() > MAX_MATRIX_ENTRY => Some((
                what,
                *e,
                format!("is too large: {v:e}, beyond {MAX_MATRIX_ENTRY:e}, whose square overflows in the solvers"),
            )),
            Ok(_) => None,
            Err(err) => {
                // The symbolic engine names the whole (long) polynomial; the value is enough.
                let text = err.to_string();
                let reason = match text.rsplit_once("` is ") {
                    Some((_, v)) if text.starts_with("result is not finite") => {
                        format!("it evaluates to {v}")
                    }
                    _ => text,
                };
                Some((what, *e, format!("is not a finite number ({reason})")))
            }
        }) else {
            continue;
        };
        failed = true;
        diags.push(parameter_diagnostic(
            &d.model,
            params,
            origin,
            &expr.symbols().iter().map(|s| s.name().to_string()).collect::<Vec<_>>(),
            format!("{what} {reason}"),
            "no analysis can use this model: a value this large or small overflows in the equations of motion; check the value and unit of the parameters named",
        ));
    }
    if failed || laws_failed {
        return;
    }
    // M as every analysis evaluates it (its closed-form entries, not the energy terms the
    // conditioning check below sums): values of extreme magnitude can cancel it into a matrix
    // that is not positive definite in double precision, which `modes` and the solvers' Cholesky
    // factorisations then refuse.
    if let Ok(values) = d.mass.eval(params) {
        let n = d.coordinates.len();
        if let Some(&(q, retained)) = degenerate_pivots(values, n).first() {
            let names: Vec<String> = (0..n)
                .flat_map(|j| d.mass.get(q, j).symbols())
                .map(|s| s.name().to_string())
                .collect::<std::collections::BTreeSet<_>>()
                .into_iter()
                .collect();
            diags.push(parameter_diagnostic(
                &d.model,
                params,
                origin,
                &names,
                format!(
                    "the mass matrix M at these values is not positive definite in double \
                     precision: at coordinate '{}' its pivot keeps {} of its diagonal entry \
                     (the values' products cancel)",
                    d.coordinates[q].name,
                    short(retained)
                ),
                "the values are too far apart for double precision; check the values and units of the parameters named",
            ));
            return;
        }
    }
    match d.degeneracies(params, &CONDITIONING_HZ) {
        Err(e) => diags.push(parameter_diagnostic(
            &d.model,
            params,
            origin,
            &[],
            e.to_string(),
            "check the parameter values",
        )),
        Ok(found) => {
            for g in found {
                match &g {
                    Degeneracy::Mechanism { coordinate } => {
                        let c = &d.coordinates[*coordinate];
                        let (pos, path) = match c.id {
                            crate::spec::CoordinateId::Body(b, _) => {
                                let body = &d.model.bodies[b];
                                (body.pos, format!("bodies.{}", body.name))
                            }
                            crate::spec::CoordinateId::Axle(a) | crate::spec::CoordinateId::AxleRoll(a) => {
                                let axle = &d.model.axles[a];
                                (axle.pos, format!("axles.{}", axle.name))
                            }
                        };
                        diags.push(Diagnostic {
                            severity: Severity::Error,
                            file: d.model.file.clone(),
                            pos,
                            path,
                            message: format!(
                                "{}{}",
                                crate::validate::prefix(&d.model, &[], origin),
                                g.describe(d, &|_| String::new())
                            ),
                            hint: Some("connect it with a spring (or tire) to the ground through the structure, or remove the motion".into()),
                            notes: Vec::new(),
                        });
                    }
                    Degeneracy::IllConditioned { .. } => diags.push(parameter_diagnostic(
                        &d.model,
                        params,
                        origin,
                        &g.parameters(),
                        g.describe(d, &|_| String::new()),
                        "the values are too far apart for double precision; check the values and units of the parameters named",
                    )),
                }
            }
        }
    }
}

/// The time-domain laws at `params`: a damper table's velocities increase, its end segments
/// do not fall away from the origin (the law continues along them), a stop's gap is positive,
/// and no correction makes a damper or stop push the wrong way (a negative coefficient or stop
/// stiffness). A value that is not a finite number is left to the value checks.
fn check_laws(d: &Derivation, params: &ParameterSet, origin: Origin, diags: &mut Vec<Diagnostic>) {
    use crate::derive::NonlinearKind;
    use crate::kinds::DamperLaw;
    let value = |e: &crate::symbolic::Expr| e.eval(&|s| params.lookup(s)).unwrap_or(f64::NAN);
    let mut error = |pos, path: &str, exprs: &[&crate::symbolic::Expr], message: String, hint: &str| {
        let mut names: Vec<String> = Vec::new();
        for s in exprs.iter().flat_map(|e| e.symbols()) {
            if !names.iter().any(|n| n == s.name()) {
                names.push(s.name().to_string());
            }
        }
        diags.push(Diagnostic {
            severity: Severity::Error,
            file: d.model.file.clone(),
            pos,
            path: path.to_string(),
            message: format!("{}{message}", crate::validate::prefix(&d.model, &names, origin)),
            hint: Some(hint.into()),
            notes: Vec::new(),
        })
    };
    for e in &d.nonlinear {
        match e.kind {
            NonlinearKind::Damper(i) => match &d.model.dampers[i].law {
                DamperLaw::BoundRebound { bound, rebound } => {
                    for f in [bound, rebound] {
                        if value(&f.expr) < 0.0 {
                            error(
                                f.pos,
                                &f.path,
                                &[&f.expr],
                                format!(
                                    "'{}' is {}: a damper dissipates, its coefficient is not negative",
                                    f.text,
                                    value(&f.expr)
                                ),
                                "check the value and sign of the coefficient",
                            );
                        }
                    }
                }
                DamperLaw::Table { rows, .. } => {
                    let v: Vec<f64> = rows.iter().map(|r| value(&r[0].expr)).collect();
                    let f: Vec<f64> = rows.iter().map(|r| value(&r[1].expr)).collect();
                    let ordered =
                        (1..v.len()).find(|&k| v[k].is_finite() && v[k - 1].is_finite() && v[k] <= v[k - 1]);
                    if let Some(k) = ordered {
                        let f = &rows[k][0];
                        error(
                            f.pos,
                            &f.path,
                            &[&rows[k - 1][0].expr, &f.expr],
                            format!(
                                "the table's velocities do not increase: row {k} has {} m/s after {} m/s",
                                v[k],
                                v[k - 1]
                            ),
                            "order the rows by velocity, bound (negative) first",
                        );
                    }
                    if let Some(r) = rows.iter().find(|r| value(&r[0].expr) * value(&r[1].expr) < 0.0) {
                        error(
                            r[1].pos,
                            &r[1].path,
                            &[&r[0].expr, &r[1].expr],
                            format!(
                                "'{}' opposes its velocity '{}': the damper would feed energy in",
                                r[1].text, r[0].text
                            ),
                            "a damper's force has its velocity's sign (tension in rebound, compression in bound)",
                        );
                    }
                    // The law continues along its end segments: one whose force falls away from
                    // the origin crosses zero beyond the table, where the damper would feed
                    // energy in (and a simulation diverges).
                    let n = v.len();
                    if ordered.is_none() && n >= 2 {
                        for (a, b, end) in [(n - 2, n - 1, "last"), (1, 0, "first")] {
                            let slope = (f[b] - f[a]) / (v[b] - v[a]);
                            if slope < 0.0 {
                                let zero = v[b] - f[b] / slope;
                                error(
                                    rows[b][1].pos,
                                    &rows[b][1].path,
                                    &[
                                        &rows[a][0].expr,
                                        &rows[a][1].expr,
                                        &rows[b][0].expr,
                                        &rows[b][1].expr,
                                    ],
                                    format!(
                                        "the table's {end} segment, from [{}, {}] to [{}, {}], loses force away from the origin: \
                                         continued beyond the table its force crosses zero at {} m/s and the damper would feed energy in",
                                        v[a.min(b)],
                                        f[a.min(b)],
                                        v[a.max(b)],
                                        f[a.max(b)],
                                        short(zero)
                                    ),
                                    "end the table with a segment whose force keeps or gains magnitude away from the origin (the law continues along its end segments)",
                                );
                            }
                        }
                    }
                }
                DamperLaw::Linear => {}
            },
            NonlinearKind::BumpStop(i) | NonlinearKind::ReboundStop(i) => {
                let s = &d.model.springs[i];
                let stop = if matches!(e.kind, NonlinearKind::BumpStop(_)) {
                    &s.bump_stop
                } else {
                    &s.rebound_stop
                };
                if let Some(stop) = stop {
                    if value(&stop.gap.expr) <= 0.0 {
                        error(
                            stop.gap.pos,
                            &stop.gap.path,
                            &[&stop.gap.expr],
                            format!(
                                "the stop's gap is {} m; it is the travel from the static position to contact",
                                value(&stop.gap.expr)
                            ),
                            "give a positive gap (a stop in contact at rest is part of the spring)",
                        );
                    }
                    if value(&stop.stiffness.expr) < 0.0 {
                        error(
                            stop.stiffness.pos,
                            &stop.stiffness.path,
                            &[&stop.stiffness.expr],
                            format!("the stop's stiffness is {} N/m", value(&stop.stiffness.expr)),
                            "give a positive stiffness",
                        );
                    }
                }
            }
            NonlinearKind::LiftOff(_) => {}
        }
    }
}
