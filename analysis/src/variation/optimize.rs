//! Optimisation: multi-start, bounded, feasibility-first Nelder–Mead over the range variables.
//!
//! The search runs on the unit cube (each variable's `u`, so a log range is searched in
//! log space). A variant's key is `(violation, objective)` compared lexicographically
//! ([`Evaluation::key`]): a feasible variant beats an infeasible one, a smaller violation a
//! larger one, then the smaller objective wins — Deb's feasibility rules, which need no
//! penalty weight because Nelder–Mead only compares keys. Starts: the baseline (the model's
//! values, clamped into the ranges) and `starts − 1` points of a scrambled Halton sequence
//! with the optimiser's seed; the starts run in parallel, each sequentially, and the best is
//! chosen in start order, so the result does not depend on the thread count.

use rayon::prelude::*;

use super::Progress;

use super::engine::{Backend, CasePlan, EvalError, Evaluation, Workspace, evaluate};
use super::nelder_mead::{Options, minimize};
use super::sample::{Design, Sampler};
use super::spec::VariationStudy;
use super::sweep::assignments;

/// One start's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct StartOutcome {
    /// Start point (variable values).
    pub start: Vec<f64>,
    /// Best point (variable values).
    pub best: Vec<f64>,
    /// Its evaluation.
    pub evaluation: Evaluation,
    /// Evaluations used.
    pub evaluations: usize,
    /// Whether the simplex converged (rather than running out of evaluations).
    pub converged: bool,
}

/// The optimisation result.
#[derive(Debug, Clone, PartialEq)]
pub struct Optimum {
    /// The baseline's values and evaluation.
    pub baseline: (Vec<f64>, Evaluation),
    /// Every start, in order.
    pub starts: Vec<StartOutcome>,
    /// Index of the best start.
    pub best: usize,
}

impl Optimum {
    /// The best start's outcome.
    pub fn best(&self) -> &StartOutcome {
        &self.starts[self.best]
    }

    /// Relative change of the objective from the baseline, in percent (negative: better).
    pub fn improvement_percent(&self) -> f64 {
        100.0 * (self.best().evaluation.objective / self.baseline.1.objective - 1.0)
    }
}

/// Why the optimisation could not run.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimizeError(pub String);

impl std::fmt::Display for OptimizeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for OptimizeError {}

/// The key of a failed evaluation: worse than any finite one.
const FAILED: (f64, f64) = (f64::INFINITY, f64::INFINITY);

/// Evaluates variable values.
pub fn evaluate_values<B: Backend>(
    v: &VariationStudy,
    plan: &CasePlan,
    backend: &mut B,
    work: &mut Workspace,
    values: &[f64],
) -> Result<Evaluation, EvalError> {
    evaluate(plan, &v.study, backend, &assignments(v, values), work)
}

/// The baseline's variable values: the model's value of each variable's first parameter.
pub fn baseline_values(v: &VariationStudy) -> Vec<f64> {
    v.variables.iter().map(|x| x.baseline).collect()
}

/// Runs the optimiser (`progress` counts the evaluation budget).
pub fn optimize<B: Backend + Sync>(
    v: &VariationStudy,
    plan: &CasePlan,
    backend: &B,
    progress: &dyn Progress,
) -> Result<Optimum, OptimizeError> {
    if v.variables.is_empty() {
        return Err(OptimizeError("the study has no `variables` to optimise".into()));
    }
    if let Some(x) = v.variables.iter().find(|x| !x.is_range()) {
        return Err(OptimizeError(format!(
            "variable '{}' is a list or a distribution; `optimize` needs ranges (`range: [lower, upper]`)",
            x.name
        )));
    }
    let s = v.optimizer;
    let dims = v.variables.len();
    let to_values = |u: &[f64]| -> Vec<f64> { v.variables.iter().zip(u).map(|(x, &u)| x.value(u)).collect() };
    let base_values = baseline_values(v);
    let base_u: Vec<f64> = v
        .variables
        .iter()
        .zip(&base_values)
        .map(|(x, &b)| x.unit_coordinate(b).unwrap_or(0.5))
        .collect();
    let mut starts = vec![base_u];
    if s.starts > 1 {
        let sampler = Sampler::new(Design::Halton, dims, s.starts - 1, s.seed)
            .map_err(|e| OptimizeError(e.to_string()))?;
        for i in 0..s.starts - 1 {
            let mut u = vec![0.0; dims];
            sampler
                .point(i, &mut u)
                .map_err(|e| OptimizeError(e.to_string()))?;
            starts.push(u);
        }
    }
    let mut b = backend.clone();
    let mut work = Workspace::default();
    // The baseline is the model as written (a variable grouping parameters of different values
    // cannot express it; its start point takes the first parameter's value).
    let baseline = evaluate(plan, &v.study, &mut b, &[], &mut work)
        .map_err(|e| OptimizeError(format!("the baseline cannot be evaluated: {e}")))?;
    let options = Options {
        max_evaluations: s.max_evaluations,
        tolerance: s.tolerance,
        initial_step: 0.15,
    };
    progress.start(
        "optimising (evaluation budget)",
        (starts.len() * s.max_evaluations) as u64,
        0,
    );
    let lower = vec![0.0; dims];
    let upper = vec![1.0; dims];
    let outcomes: Vec<Result<StartOutcome, OptimizeError>> = starts
        .par_iter()
        .map_init(
            || (backend.clone(), Workspace::default()),
            |(b, work), u0| {
                let mut calls = 0usize;
                let mut objective = |u: &[f64]| -> (f64, f64) {
                    calls += 1;
                    progress.advance(1);
                    evaluate_values(v, plan, b, work, &to_values(u)).map_or(FAILED, |e| e.key())
                };
                let out = minimize(&mut objective, u0, &lower, &upper, &options);
                // A start that converges before its budget is spent hands the rest back: the
                // bar (and its ETA) then counts only what the running starts may still use.
                progress.advance(s.max_evaluations.saturating_sub(calls) as u64);
                let out = out.map_err(|e| OptimizeError(e.to_string()))?;
                let best = to_values(&out.best);
                let evaluation = evaluate_values(v, plan, b, work, &best)
                    .map_err(|e| OptimizeError(format!("the optimum cannot be evaluated: {e}")))?;
                Ok(StartOutcome {
                    start: to_values(u0),
                    best,
                    evaluation,
                    evaluations: out.evaluations,
                    converged: out.converged,
                })
            },
        )
        .collect();
    progress.finish();
    let starts: Vec<StartOutcome> = outcomes.into_iter().collect::<Result<_, _>>()?;
    let best = (0..starts.len())
        .min_by(|&a, &b| {
            starts[a]
                .evaluation
                .key()
                .partial_cmp(&starts[b].evaluation.key())
                .unwrap_or(std::cmp::Ordering::Equal)
                .then(a.cmp(&b))
        })
        .unwrap_or(0);
    Ok(Optimum {
        baseline: (base_values, baseline),
        starts,
        best,
    })
}

/// Constraints that bind at an evaluation: violated, or within `within` (relative) of a limit.
pub fn active_constraints(v: &VariationStudy, e: &Evaluation, within: f64) -> Vec<String> {
    let mut out = Vec::new();
    for (c, &(hi, lo)) in v.constraints.iter().zip(&e.constraint_values) {
        if let Some(max) = c.max
            && hi >= max * (1.0 - within)
        {
            out.push(format!("{} (max {})", c.name, max));
        }
        if let Some(min) = c.min
            && lo <= min * (1.0 + within)
        {
            out.push(format!("{} (min {})", c.name, min));
        }
    }
    out
}

/// The optimum confirmed in the time domain: for every case of the objective, the baseline's
/// and the best set's objective quantity from a simulated record on a seeded realisation of
/// the case's road (the same realisation for both sets), beside the frequency-domain values.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeDomainCheck {
    /// Record length, s.
    pub duration_s: f64,
    /// Rate, Hz.
    pub rate_hz: f64,
    /// Road seed.
    pub seed: u64,
    /// The study's `time_domain.lift_off` (`all` or `model`) when the records were stepped with
    /// the nonlinear elements of its `time_domain:`, `None` for the linear model.
    pub lift_off: Option<&'static str>,
    /// Per case.
    pub cases: Vec<CaseCheck>,
}

/// One case of a [`TimeDomainCheck`]: the objective's quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseCheck {
    /// `road/load/speed`.
    pub case: String,
    /// Baseline, frequency domain.
    pub baseline_frequency: f64,
    /// Baseline, time domain.
    pub baseline_time: f64,
    /// Best set, frequency domain.
    pub best_frequency: f64,
    /// Best set, time domain.
    pub best_time: f64,
    /// The largest fraction of the record any nonlinear element spent in its nonlinear state
    /// (a wheel airborne), baseline and best; 0 for the linear model.
    pub nonlinear_max: (f64, f64),
}

impl TimeDomainCheck {
    /// Change of the case mean from the baseline to the best, percent: (frequency, time).
    pub fn improvement_percent(&self) -> (f64, f64) {
        let n = self.cases.len().max(1) as f64;
        let mean = |f: fn(&CaseCheck) -> f64| self.cases.iter().map(f).sum::<f64>() / n;
        let (fb, tb) = (mean(|c| c.baseline_frequency), mean(|c| c.baseline_time));
        let (fo, to) = (mean(|c| c.best_frequency), mean(|c| c.best_time));
        (100.0 * (fo / fb - 1.0), 100.0 * (to / tb - 1.0))
    }
}

/// Simulates every objective case at the baseline and at the optimum (`progress` counts the
/// records).
pub fn confirm_in_time_domain(
    v: &VariationStudy,
    o: &Optimum,
    duration_s: f64,
    rate_hz: f64,
    seed: u64,
    progress: &dyn Progress,
) -> Result<TimeDomainCheck, OptimizeError> {
    use crate::interpreted::InterpretedModel;
    use crate::response::OutputRequest;
    use crate::simulate::{DEFAULT_LEAD_IN_S, RoadInput, SimulationSettings, road_input, simulate_on};
    use ridegen_model_spec::spec::ParameterSet;
    let study = &v.study;
    let out = &study.outputs[v.objective.output];
    let weighting = if v.objective.quantity == crate::study::Quantity::WeightedRms {
        out.weighting
    } else {
        None
    };
    let requests = [OutputRequest {
        index: out.index,
        weighting,
    }];
    let params_at =
        |values: Option<&[f64]>, case: &super::spec::CaseRef| -> Result<ParameterSet, OptimizeError> {
            let mut p = study.model.default_parameters();
            if let Some(values) = values {
                for (n, x) in assignments(v, values) {
                    p.set(n, x).map_err(|e| OptimizeError(e.to_string()))?;
                }
            }
            for (n, text) in &study.loads[case.load].overrides {
                p.apply(&format!("{n}={text}"))
                    .map_err(|e| OptimizeError(e.to_string()))?;
            }
            Ok(p)
        };
    let settings = |case: &super::spec::CaseRef| SimulationSettings {
        road: study.roads[case.road].profile,
        speed_mps: study.speeds_kmh[case.speed] / 3.6,
        duration_s,
        rate_hz,
        seed,
        lead_in_s: DEFAULT_LEAD_IN_S,
        tracks: study.tracks,
    };
    // With the study's `time_domain:`, the records are stepped with its nonlinear elements.
    let derivation = study
        .time_domain
        .as_ref()
        .map_or(&study.derivation, |t| &t.derivation);
    let simulate_at = |p: &ParameterSet, road: &RoadInput| -> Result<(f64, f64), OptimizeError> {
        let model = InterpretedModel::new(derivation, p).map_err(|e| OptimizeError(e.to_string()))?;
        let sim = simulate_on(&model, &requests, road).map_err(|e| OptimizeError(e.to_string()))?;
        let m = sim.outputs[0].metrics;
        let most = sim
            .nonlinear
            .iter()
            .map(|n| n.fraction)
            .fold(0.0, ridegen_runtime::float::max_nan);
        Ok((if weighting.is_some() { m.a_w } else { m.rms }, most))
    };
    let best = o.best();
    // The road input depends on the road, the speed and the contacts only: synthesise it once
    // per (road, speed) and share it between the loads and both parameter sets (unless the
    // variables move the contacts).
    let mut groups: Vec<(usize, usize)> = v.objective.cases.iter().map(|c| (c.road, c.speed)).collect();
    groups.sort_unstable();
    groups.dedup();
    progress.start(
        "time-domain confirmation",
        (2 * v.objective.cases.len()) as u64,
        0,
    );
    let results: Vec<Result<Vec<(usize, CaseCheck)>, OptimizeError>> = groups
        .par_iter()
        .map(|&(road, speed)| {
            let mut out = Vec::new();
            let mut shared: Option<(Vec<f64>, RoadInput)> = None;
            for (i, c) in v
                .objective
                .cases
                .iter()
                .enumerate()
                .filter(|(_, c)| (c.road, c.speed) == (road, speed))
            {
                let mut values = [None, Some(best.best.as_slice())].into_iter().map(|values| {
                    let p = params_at(values, c)?;
                    let offsets: Vec<f64> = crate::response::contact_offsets(&study.model, &p)
                        .map_err(|e| OptimizeError(e.to_string()))?
                        .into_iter()
                        .map(|(_, d)| d)
                        .collect();
                    if shared.as_ref().is_none_or(|(o, _)| *o != offsets) {
                        let model = InterpretedModel::new(&study.derivation, &p)
                            .map_err(|e| OptimizeError(e.to_string()))?;
                        let road =
                            road_input(&model, &p, &settings(c)).map_err(|e| OptimizeError(e.to_string()))?;
                        shared = Some((offsets, road));
                    }
                    let road = shared
                        .as_ref()
                        .map(|(_, r)| r)
                        .ok_or_else(|| OptimizeError("no road".into()))?;
                    let value = simulate_at(&p, road);
                    progress.advance(1);
                    value
                });
                let baseline_time = values
                    .next()
                    .unwrap_or_else(|| Err(OptimizeError("no value".into())))?;
                let best_time = values
                    .next()
                    .unwrap_or_else(|| Err(OptimizeError("no value".into())))?;
                let name = format!(
                    "{}/{}/{}",
                    study.roads[c.road].name, study.loads[c.load].name, study.speeds_kmh[c.speed]
                );
                out.push((
                    i,
                    CaseCheck {
                        case: name,
                        baseline_frequency: o.baseline.1.case_values[i],
                        baseline_time: baseline_time.0,
                        best_frequency: best.evaluation.case_values[i],
                        best_time: best_time.0,
                        nonlinear_max: (baseline_time.1, best_time.1),
                    },
                ));
            }
            Ok(out)
        })
        .collect();
    progress.finish();
    let mut cases: Vec<(usize, CaseCheck)> = Vec::new();
    for r in results {
        cases.extend(r?);
    }
    cases.sort_by_key(|(i, _)| *i);
    let cases: Vec<CaseCheck> = cases.into_iter().map(|(_, c)| c).collect();
    Ok(TimeDomainCheck {
        duration_s,
        rate_hz,
        seed,
        lift_off: study.time_domain.as_ref().map(|t| t.lift_off.name()),
        cases,
    })
}
