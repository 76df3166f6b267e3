//! Evaluating one variant: the objective's cases and the constraints at one parameter set.
//!
//! # What one evaluation computes
//!
//! For each load the objective's cases use, the variant's parameters are the model's values,
//! then the design variables, then the load's overrides. At those parameters the backend
//! builds `M, C, K, Kq, Cq` and the output maps; for each grid frequency `f_i` it factors
//! `K − ω²M + iωC` once and, for each speed the load's cases use, solves for the delayed
//! contact phasors `u_j = e^{−iω d_j / V}` (wheelbase filtering: contact `j` sees the front
//! contact's profile `d_j / V` later) and forms the tracked outputs' transfer values `H_y`.
//! With the road displacement PSD `G_r(f) = Gd(n0) · g_V(f)` (a road's roughness only scales
//! it), the mean square of output `y` on road `ρ` is
//!
//! `σ²_y = Gd_ρ · Σ_i w_i |W(f_i)|² |H_y(f_i)|² g_V(f_i)`
//!
//! with the grid's quadrature weights `w_i` (the study's logarithmic grid over its band) and
//! the ISO 2631-1 weighting `W` of the objective (1 for constraints). Everything that does not
//! depend on the parameters — the grid, `|W|²`, the phasors, `g_V` — is in a [`CasePlan`],
//! built once per study; a worker's [`Backend`] holds the buffers, so an evaluation on a
//! generated model allocates nothing but its result.
//!
//! Static measures use the static equilibrium `K q_s = f_g`: an output's static value is its
//! displacement row times `q_s` (no road input). For a dynamic tire force that is the static
//! wheel load; for a suspension deflection the static deflection from the unloaded length.

use nalgebra::Complex;
use ridegen_model_spec::spec::ParameterSet;
use ridegen_runtime::float::{max_nan, min_nan};

use super::spec::{Aggregate, Measure, VariationStudy};
use crate::cases::{CaseInputs, Coherences, Combiner, Lines, Tracks, case_loop};
pub use crate::engine::{Backend, EvalError, Generated, Interpreted};
use crate::response::{LogGrid, contact_offsets};
use crate::study::{Quantity, Study};

/// Everything an evaluation needs that does not depend on the parameters.
#[derive(Debug, Clone)]
pub struct CasePlan {
    /// Grid frequencies, Hz.
    pub frequencies: Vec<f64>,
    /// Quadrature weights, Hz.
    pub weights: Vec<f64>,
    /// `|W(f_i)|²` of the objective (1 without weighting).
    pub objective_weighting: Vec<f64>,
    /// Contacts.
    pub contacts: usize,
    /// The phasor sets (per speed, one per line of the road's tracks) at the model's values.
    pub inputs: CaseInputs,
    /// The lines' coherence per speed and frequency at the model's values (the study's one
    /// road shape).
    pub coherences: Coherences,
    /// The study's two-track input (`None`: one track).
    pub tracks: Option<Tracks>,
    /// `shape[speed · points + i]`: the road PSD per unit Gd(n0), m²/Hz per m³.
    pub shape: Vec<f64>,
    /// Gd(n0) per road, m³.
    pub roads_gd: Vec<f64>,
    /// Per load: overrides `(parameter, SI value)`.
    pub loads: Vec<Vec<(String, f64)>>,
    /// The loads the cases use, each with the speeds its cases use.
    pub load_speeds: Vec<(usize, Vec<usize>)>,
    /// The objective's cases: `(road, load, speed, weight)`.
    pub cases: Vec<(usize, usize, usize, f64)>,
    /// Model outputs whose r.m.s. is computed; the objective's output is slot 0.
    pub tracked: Vec<usize>,
    /// Whether slot 0 is weighted.
    pub weighted: bool,
    /// Mean or worst.
    pub aggregate: Aggregate,
    /// Model outputs whose static value is needed.
    pub statics: Vec<usize>,
    /// Constraints in study order.
    pub constraints: Vec<ConstraintPlan>,
    /// Whether a design variable moves the contacts, along or across (then the phasors are
    /// per variant).
    pub geometry_varies: bool,
    /// Speeds, m/s.
    pub speeds_mps: Vec<f64>,
    /// The road shape's waviness.
    pub waviness: f64,
    /// The model's values (what a variant does not set).
    pub base: ParameterSet,
    /// The fields that must be positive (masses, stiffnesses, …) and involve a design
    /// variable: every variant is checked on them, as `--set` checks its values, before it is
    /// evaluated.
    pub guarded: Vec<Guard>,
}

/// A field that must be positive at every variant: what it is, and where it is in the model
/// file (for the refusal's message).
#[derive(Debug, Clone, PartialEq)]
pub struct Guard {
    /// The field (its expression, text, position and key path).
    pub field: ridegen_model_spec::spec::Field,
    /// What it is (`stiffness`, `mass`).
    pub what: &'static str,
    /// The model file.
    pub file: String,
}

/// A constraint in slots of [`CasePlan::tracked`] and [`CasePlan::statics`].
#[derive(Debug, Clone, PartialEq)]
pub struct ConstraintPlan {
    /// What it measures.
    pub measure: Measure,
    /// Per output: (tracked slot, static slot), as the measure needs.
    pub slots: Vec<(Option<usize>, Option<usize>)>,
    /// Upper limit.
    pub max: Option<f64>,
    /// Lower limit (static).
    pub min: Option<f64>,
}

fn slot(list: &mut Vec<usize>, o: usize) -> usize {
    match list.iter().position(|&x| x == o) {
        Some(i) => i,
        None => {
            list.push(o);
            list.len() - 1
        }
    }
}

impl CasePlan {
    /// Prepares a study's cases, objective and constraints.
    pub fn new(v: &VariationStudy) -> Result<CasePlan, EvalError> {
        let study = &v.study;
        let grid = LogGrid::new(study.band, study.points).map_err(|e| EvalError(e.to_string()))?;
        let frequencies = grid.frequencies().to_vec();
        let weights = grid.weights().to_vec();
        let out = &study.outputs[v.objective.output];
        let weighted = v.objective.quantity == Quantity::WeightedRms && out.weighting.is_some();
        let objective_weighting = if weighted {
            grid.weighting_squared(out.weighting)
        } else {
            vec![1.0; frequencies.len()]
        };
        let base = study.model.default_parameters();
        let tracks = study.tracks;
        let geometry_at = |p: &ParameterSet| -> Result<(Vec<f64>, Lines), EvalError> {
            let offsets = contact_offsets(&study.model, p)
                .map_err(|e| EvalError(e.to_string()))?
                .into_iter()
                .map(|(_, d)| d)
                .collect();
            let lines = Lines::new(&study.model, p, tracks.as_ref()).map_err(EvalError)?;
            Ok((offsets, lines))
        };
        let (offsets, lines) = geometry_at(&base)?;
        for l in &study.loads {
            if geometry_at(&l.params)? != (offsets.clone(), lines.clone()) {
                return Err(EvalError(format!(
                    "load '{}' moves the contacts; not supported in variation studies",
                    l.name
                )));
            }
        }
        // A variable moves the contacts if setting it to either end of its values does.
        let mut geometry_varies = false;
        for var in &v.variables {
            for u in [0.0, 1.0] {
                let mut p = base.clone();
                for name in &var.parameters {
                    let _ = p.set(name, var.value(u));
                }
                if geometry_at(&p)
                    .map(|g| g != (offsets.clone(), lines.clone()))
                    .unwrap_or(true)
                {
                    geometry_varies = true;
                }
            }
        }
        let speeds_mps: Vec<f64> = study.speeds_kmh.iter().map(|k| k / 3.6).collect();
        let first = study
            .roads
            .first()
            .ok_or_else(|| EvalError("no roads".into()))?
            .profile;
        let unit_shape = ridegen_runtime::road::RoadProfile { gd_n0: 1.0, ..first };
        for r in &study.roads {
            if (ridegen_runtime::road::RoadProfile {
                gd_n0: 1.0,
                ..r.profile
            }) != unit_shape
            {
                return Err(EvalError(format!(
                    "road '{}' has another spectrum shape (waviness, band) than the first; variation studies scale one shape",
                    r.name
                )));
            }
        }
        let mut shape = Vec::with_capacity(speeds_mps.len() * frequencies.len());
        for &speed in &speeds_mps {
            let road = unit_shape.at_speed(speed).map_err(|e| EvalError(e.to_string()))?;
            shape.extend(frequencies.iter().map(|&f| road.displacement_psd(f)));
        }
        let contacts = offsets.len();
        let inputs = CaseInputs::new(&frequencies, &speeds_mps, offsets, lines);
        let coherences = inputs.coherences(&frequencies, &[first.waviness]);
        let loads: Vec<Vec<(String, f64)>> = study
            .loads
            .iter()
            .map(|l| {
                l.overrides
                    .iter()
                    .map(|(n, _)| (n.clone(), l.params.get(n).unwrap_or(f64::NAN)))
                    .collect()
            })
            .collect();
        let cases: Vec<(usize, usize, usize, f64)> = v
            .objective
            .cases
            .iter()
            .map(|c| (c.road, c.load, c.speed, c.weight))
            .collect();
        let mut load_speeds: Vec<(usize, Vec<usize>)> = Vec::new();
        for &(_, l, s, _) in &cases {
            match load_speeds.iter_mut().find(|(x, _)| *x == l) {
                Some((_, speeds)) => {
                    if !speeds.contains(&s) {
                        speeds.push(s);
                    }
                }
                None => load_speeds.push((l, vec![s])),
            }
        }
        for (_, speeds) in &mut load_speeds {
            speeds.sort_unstable();
        }
        load_speeds.sort_by_key(|(l, _)| *l);
        let mut tracked = vec![out.index];
        let mut statics = Vec::new();
        let constraints = v
            .constraints
            .iter()
            .map(|c| ConstraintPlan {
                measure: c.measure,
                slots: c
                    .outputs
                    .iter()
                    .map(|&(_, o)| match c.measure {
                        Measure::Rms => (Some(slot(&mut tracked, o)), None),
                        Measure::Static => (None, Some(slot(&mut statics, o))),
                        Measure::DynamicLoadCoefficient => {
                            (Some(slot(&mut tracked, o)), Some(slot(&mut statics, o)))
                        }
                    })
                    .collect(),
                max: c.max,
                min: c.min,
            })
            .collect();
        Ok(CasePlan {
            frequencies,
            weights,
            objective_weighting,
            contacts,
            inputs,
            coherences,
            tracks,
            shape,
            roads_gd: study.roads.iter().map(|r| r.profile.gd_n0).collect(),
            loads,
            load_speeds,
            cases,
            tracked,
            weighted,
            aggregate: v.objective.aggregate,
            statics,
            constraints,
            geometry_varies,
            speeds_mps,
            waviness: first.waviness,
            guarded: {
                let varied: Vec<&str> = v
                    .variables
                    .iter()
                    .flat_map(|x| x.parameters.iter().map(String::as_str))
                    .collect();
                study
                    .model
                    .positive_fields()
                    .into_iter()
                    .filter(|(f, _)| f.expr.symbols().iter().any(|s| varied.contains(&s.name())))
                    .map(|(f, what)| Guard {
                        field: f.clone(),
                        what,
                        file: study.model.file.to_string(),
                    })
                    .collect()
            },
            base,
        })
    }

    /// The first guarded field that is not positive at `values` (a variant's, on top of the
    /// model's) under any load, as the message `--set` gives for it; `None` when all are.
    fn refused(&self, values: &[(&str, f64)]) -> Option<String> {
        let none = [Vec::new()];
        let loads: &[Vec<(String, f64)>] = if self.loads.is_empty() { &none } else { &self.loads };
        for load in loads {
            for g in &self.guarded {
                let lookup = |s: &ridegen_model_spec::symbolic::Symbol| {
                    let n = s.name();
                    load.iter()
                        .find(|(l, _)| l == n)
                        .map(|x| x.1)
                        .or_else(|| values.iter().rev().find(|(v, _)| *v == n).map(|x| x.1))
                        .or_else(|| self.base.get(n))
                };
                let v = g.field.expr.eval(&lookup).unwrap_or(f64::NAN);
                if v.is_nan() || v <= 0.0 {
                    let set: Vec<String> = values
                        .iter()
                        .filter(|(n, _)| g.field.expr.symbols().iter().any(|s| s.name() == *n))
                        .map(|(n, x)| format!("{n} = {x}"))
                        .collect();
                    let v = if v == 0.0 { 0.0 } else { v };
                    return Some(format!(
                        "with the variant's {}: {} must be positive, but '{}' is {v} ({}:{}:{}, {})",
                        set.join(", "),
                        g.what,
                        g.field.text,
                        g.file,
                        g.field.pos.line,
                        g.field.pos.column,
                        g.field.path
                    ));
                }
            }
        }
        None
    }

    /// Grid points.
    pub fn points(&self) -> usize {
        self.frequencies.len()
    }
}

/// A variant's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The objective (mean or worst of `case_values`).
    pub objective: f64,
    /// The objective's quantity per case, in [`CasePlan::cases`] order.
    pub case_values: Vec<f64>,
    /// Per constraint: the largest and smallest value over its outputs and cases.
    pub constraint_values: Vec<(f64, f64)>,
    /// Total relative violation `Σ max(0, v/max − 1) + max(0, 1 − v/min)`; 0 when feasible.
    pub violation: f64,
}

impl Evaluation {
    /// Feasible: no constraint violated.
    pub fn feasible(&self) -> bool {
        self.violation == 0.0
    }

    /// The feasibility-first ordering key: feasible beats infeasible, then the smaller
    /// violation, then the smaller objective (Deb's rules, for comparison-based optimisers).
    pub fn key(&self) -> (f64, f64) {
        (self.violation, self.objective)
    }
}

/// Reusable buffers of one worker.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    /// The parameter set of the load being evaluated (the model's values, the variant's, the
    /// load's): made once per worker, its values reset per load.
    params: Option<ParameterSet>,
    /// `[speed · tracked + slot]`: `Σ w |W|² |H|² g`.
    sums: Vec<f64>,
    /// `[load][slot]` static values.
    statics: Vec<f64>,
    responses: Vec<Complex<f64>>,
    /// A variant's own phasor sets and coherences (when it moves the contacts).
    inputs: Option<(CaseInputs, Coherences)>,
    combiner: Combiner,
    /// `[(load · speeds + speed) · tracked + slot]` per-unit-Gd mean squares.
    unit: Vec<f64>,
}

/// How far a constraint's values `hi` (its largest) and `lo` (its smallest) exceed its limits,
/// relative to them: `(hi/max − 1, 1 − lo/min)`, each clamped at zero (zero for an absent limit);
/// `None` when a value is not finite (undefined, e.g. a zero static load). The one definition
/// of a violated limit: the search's violation is their sum, the reports name each positive one.
pub fn excess(max: Option<f64>, min: Option<f64>, hi: f64, lo: f64) -> Option<(f64, f64)> {
    if !hi.is_finite() || !lo.is_finite() {
        return None;
    }
    let over = max.map_or(0.0, |max| (hi / max - 1.0).max(0.0));
    let under = min.map_or(0.0, |min| (1.0 - lo / min).max(0.0));
    Some((over, under))
}

/// Evaluates a variant: `values` are `(parameter, SI value)` set on top of the model's values
/// (the design variables expanded to their parameters).
pub fn evaluate<B: Backend>(
    plan: &CasePlan,
    model: &Study,
    backend: &mut B,
    values: &[(&str, f64)],
    work: &mut Workspace,
) -> Result<Evaluation, EvalError> {
    evaluate_scaled(plan, model, backend, values, None, work)
}

/// As [`evaluate`], with one parameter multiplied by a factor in every case after the loads'
/// overrides (`(parameter, factor)`): the perturbation of a logarithmic sensitivity.
pub fn evaluate_scaled<B: Backend>(
    plan: &CasePlan,
    model: &Study,
    backend: &mut B,
    values: &[(&str, f64)],
    scaled: Option<(&str, f64)>,
    work: &mut Workspace,
) -> Result<Evaluation, EvalError> {
    // A variant is refused as `--set` would refuse its values: a mass or stiffness that is not
    // positive is an error of that variant, not a number.
    if let Some(message) = plan.refused(values) {
        return Err(EvalError(message));
    }
    let nf = plan.points();
    let ns = plan.speeds_mps.len();
    let nt = plan.tracked.len();
    let nl = plan.loads.len();
    work.unit.clear();
    work.unit.resize(nl * ns * nt, 0.0);
    work.statics.clear();
    work.statics.resize(nl * plan.statics.len(), 0.0);
    work.responses.clear();
    work.responses.resize(nt, Complex::new(0.0, 0.0));
    // The contacts move only if a variable (or the scaled parameter) is a station's geometry.
    let moved = if plan.geometry_varies || scaled.is_some() {
        let mut p = model.model.default_parameters();
        for (n, v) in values {
            p.set(n, *v).map_err(|e| EvalError(e.to_string()))?;
        }
        if let Some((name, factor)) = scaled {
            let x = p
                .get(name)
                .ok_or_else(|| EvalError(format!("unknown parameter '{name}'")))?;
            p.set(name, x * factor).map_err(|e| EvalError(e.to_string()))?;
        }
        let offsets: Vec<f64> = contact_offsets(&model.model, &p)
            .map_err(|e| EvalError(e.to_string()))?
            .into_iter()
            .map(|(_, d)| d)
            .collect();
        let lines = Lines::new(&model.model, &p, plan.tracks.as_ref()).map_err(EvalError)?;
        if offsets == plan.inputs.offsets && lines == plan.inputs.lines {
            false
        } else {
            let same_lines = lines == plan.inputs.lines;
            let inputs = CaseInputs::new(&plan.frequencies, &plan.speeds_mps, offsets, lines);
            let coherences = if same_lines {
                plan.coherences.clone()
            } else {
                inputs.coherences(&plan.frequencies, &[plan.waviness])
            };
            work.inputs = Some((inputs, coherences));
            true
        }
    } else {
        false
    };
    let (inputs, coherences) = match (&work.inputs, moved) {
        (Some((i, c)), true) => (i, c),
        _ => (&plan.inputs, &plan.coherences),
    };
    for (load, speeds) in &plan.load_speeds {
        // The model's values, then the variant's, then the load's; the scaled parameter
        // multiplied last, at the value in use.
        let p = work.params.get_or_insert_with(|| plan.base.clone());
        p.reset_to(&plan.base);
        for (n, v) in values {
            p.set(n, *v).map_err(|e| EvalError(e.to_string()))?;
        }
        for (n, v) in &plan.loads[*load] {
            p.set(n, *v).map_err(|e| EvalError(e.to_string()))?;
        }
        if let Some((name, factor)) = scaled {
            let in_use = p
                .get(name)
                .ok_or_else(|| EvalError(format!("unknown parameter '{name}'")))?;
            p.set(name, in_use * factor)
                .map_err(|e| EvalError(e.to_string()))?;
        }
        backend.prepare(p, &plan.tracked)?;
        if !plan.statics.is_empty() {
            let s = plan.statics.len();
            backend.static_values(&plan.statics, &mut work.statics[load * s..(load + 1) * s])?;
        }
        work.sums.clear();
        work.sums.resize(speeds.len() * nt, 0.0);
        let sums = &mut work.sums;
        case_loop(
            backend,
            &plan.frequencies,
            inputs,
            coherences,
            speeds,
            &[],
            &mut work.responses,
            &mut work.combiner,
            |k, _, i, h2| {
                let sums = &mut sums[k * nt..(k + 1) * nt];
                let g = plan.weights[i] * plan.shape[speeds[k] * nf + i];
                sums[0] += h2[0] * g * plan.objective_weighting[i];
                for (sum, y) in sums[1..].iter_mut().zip(&h2[1..]) {
                    *sum += y * g;
                }
            },
            |_, _, _| {},
        )?;
        for (k, &s) in speeds.iter().enumerate() {
            let at = (load * ns + s) * nt;
            work.unit[at..at + nt].copy_from_slice(&work.sums[k * nt..(k + 1) * nt]);
        }
    }
    // Cases: objective and constraints.
    let mut case_values = Vec::with_capacity(plan.cases.len());
    let mut constraint_values = vec![(f64::NEG_INFINITY, f64::INFINITY); plan.constraints.len()];
    let (mut sum, mut weight, mut worst) = (0.0, 0.0, f64::NEG_INFINITY);
    let nstat = plan.statics.len();
    for &(road, load, speed, w) in &plan.cases {
        let gd = plan.roads_gd[road];
        let unit = &work.unit[(load * ns + speed) * nt..(load * ns + speed + 1) * nt];
        let value = (gd * unit[0]).sqrt();
        case_values.push(value);
        sum += w * value;
        weight += w;
        worst = max_nan(worst, value);
        for (c, cv) in plan.constraints.iter().zip(&mut constraint_values) {
            for &(t, st) in &c.slots {
                let v = match c.measure {
                    Measure::Rms => t.map_or(f64::NAN, |t| (gd * unit[t]).sqrt()),
                    Measure::Static => st.map_or(f64::NAN, |s| work.statics[load * nstat + s].abs()),
                    Measure::DynamicLoadCoefficient => match (t, st) {
                        (Some(t), Some(s)) => (gd * unit[t]).sqrt() / work.statics[load * nstat + s].abs(),
                        _ => f64::NAN,
                    },
                };
                cv.0 = max_nan(cv.0, v);
                cv.1 = min_nan(cv.1, v);
            }
        }
    }
    let objective = match plan.aggregate {
        Aggregate::Mean => sum / weight,
        Aggregate::Worst => worst,
    };
    let mut violation = 0.0;
    for (c, &(hi, lo)) in plan.constraints.iter().zip(&constraint_values) {
        violation += match excess(c.max, c.min, hi, lo) {
            Some((over, under)) => over + under,
            None => 1.0e6, // undefined (e.g. zero static load): never feasible
        };
    }
    if !objective.is_finite() {
        return Err(EvalError("the objective is not finite".into()));
    }
    Ok(Evaluation {
        objective,
        case_values,
        constraint_values,
        violation,
    })
}
