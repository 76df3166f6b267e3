//! A study's time-domain comparison (`time_domain:` in the study file): every case simulated
//! twice on the same seeded realisation of its road — once with the linear model (the frequency
//! domain's), once with the model's nonlinear elements (with `lift_off: all`, every tire may
//! leave the road) — reported side by side with each element's fraction of time in its
//! nonlinear state.
//!
//! The roads are the calibrated spectra when the study has reference values (what the
//! published levels imply), else the stated ones. The two runs of a case share the road input,
//! so their difference is the nonlinearity alone, not the realisation.

use super::run::{RunError, StudyResults};
use super::{CaseTable, Study};
use crate::interpreted::InterpretedModel;
use crate::response::OutputRequest;
use crate::simulate::{DEFAULT_LEAD_IN_S, NonlinearActivity, SimulationSettings, road_input, simulate_on};
use rayon::prelude::*;
use ridegen_model_spec::derive::Derivation;
use ridegen_runtime::road::RoadProfile;

/// Which nonlinear elements the nonlinear run has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LiftOff {
    /// The model's own, as declared.
    Model,
    /// The model's, and every tire with `lift_off: true`.
    All,
}

impl LiftOff {
    /// As written in study files.
    pub fn name(self) -> &'static str {
        match self {
            LiftOff::Model => "model",
            LiftOff::All => "all",
        }
    }
}

/// `time_domain:` of a study file.
#[derive(Debug, Clone)]
pub struct TimeDomain {
    /// Record length per case, s.
    pub duration_s: f64,
    /// Sampling and stepping rate, Hz.
    pub rate_hz: f64,
    /// Seed of the road realisations (one per road and speed, shared by the loads and both runs).
    pub seed: u64,
    /// Which elements the nonlinear run has.
    pub lift_off: LiftOff,
    /// The derivation of the nonlinear run (the study's model, with every tire lifting for
    /// [`LiftOff::All`]).
    pub derivation: Derivation,
}

impl TimeDomain {
    /// Defaults: 60 s at 1 kHz, seed 1.
    pub const DEFAULT_DURATION_S: f64 = 60.0;
    /// See [`TimeDomain::DEFAULT_DURATION_S`].
    pub const DEFAULT_RATE_HZ: f64 = 1000.0;

    /// The linear model of the nonlinear run's derivation: the same equations without the
    /// elements' corrections.
    pub fn linear(&self) -> Derivation {
        Derivation {
            nonlinear: Vec::new(),
            ..self.derivation.clone()
        }
    }
}

/// One case of the comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeDomainCase {
    /// Per study output: the linear run's value (a_w if weighted, else r.m.s.).
    pub linear: Vec<f64>,
    /// Per study output: the nonlinear run's value.
    pub nonlinear: Vec<f64>,
    /// The nonlinear run's elements and their fractions of time in their nonlinear states.
    pub elements: Vec<NonlinearActivity>,
}

/// The comparison over every case.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeDomainResults {
    /// Record length, s.
    pub duration_s: f64,
    /// Rate, Hz.
    pub rate_hz: f64,
    /// Seed.
    pub seed: u64,
    /// Which elements.
    pub lift_off: LiftOff,
    /// `calibrated` or `iso8608`: which road spectra.
    pub roads: &'static str,
    /// The road spectra used, per road.
    pub profiles: Vec<RoadProfile>,
    /// `[road][load][speed][0]`.
    pub cases: CaseTable<TimeDomainCase>,
}

impl TimeDomainResults {
    /// One case.
    pub fn case(&self, road: usize, load: usize, speed: usize) -> &TimeDomainCase {
        &self.cases[road][load][speed][0]
    }
}

/// Runs the comparison of `study` (which has `time_domain:`) on the roads of `results`;
/// `progress` counts the cases (each simulated linear and nonlinear).
pub fn run(
    study: &Study,
    results: &StudyResults,
    progress: &dyn crate::progress::Progress,
) -> Result<Option<TimeDomainResults>, RunError> {
    let Some(td) = &study.time_domain else {
        return Ok(None);
    };
    let (roads, profiles): (&'static str, Vec<RoadProfile>) =
        match (&results.calibrated, results.calibration.is_empty()) {
            (Some(_), false) => (
                "calibrated",
                study
                    .roads
                    .iter()
                    .zip(&results.calibration)
                    .map(|(r, c)| RoadProfile {
                        gd_n0: c.gd_n0,
                        ..r.profile
                    })
                    .collect(),
            ),
            _ => ("iso8608", study.roads.iter().map(|r| r.profile).collect()),
        };
    let nonlinear = &td.derivation;
    let linear = td.linear();
    let requests: Vec<OutputRequest> = study
        .outputs
        .iter()
        .map(|o| OutputRequest {
            index: o.index,
            weighting: o.weighting,
        })
        .collect();
    let fail = |load: usize, what: String| RunError::Model {
        load: study.loads[load].name.clone(),
        reason: what,
    };
    let (nr, nl, ns) = (study.roads.len(), study.loads.len(), study.speeds_kmh.len());
    let jobs: Vec<(usize, usize, usize)> = (0..nr)
        .flat_map(|r| (0..nl).flat_map(move |l| (0..ns).map(move |s| (r, l, s))))
        .collect();
    progress.start("time domain (cases)", jobs.len() as u64, 0);
    let done: Vec<Result<TimeDomainCase, RunError>> = jobs
        .par_iter()
        .map(|&(r, l, s)| {
            let params = &study.loads[l].params;
            let lin = InterpretedModel::new(&linear, params).map_err(|e| fail(l, e.to_string()))?;
            let non = InterpretedModel::new(nonlinear, params).map_err(|e| fail(l, e.to_string()))?;
            let settings = SimulationSettings {
                road: profiles[r],
                speed_mps: study.speeds_kmh[s] / 3.6,
                duration_s: td.duration_s,
                rate_hz: td.rate_hz,
                seed: td.seed,
                lead_in_s: DEFAULT_LEAD_IN_S,
                tracks: study.tracks,
            };
            let road = road_input(&lin, params, &settings).map_err(|e| fail(l, e.to_string()))?;
            let value = |m: &crate::simulate::OutputHistory| match m.weighting {
                Some(_) => m.metrics.a_w,
                None => m.metrics.rms,
            };
            let a = simulate_on(&lin, &requests, &road).map_err(|e| fail(l, e.to_string()))?;
            let b = simulate_on(&non, &requests, &road).map_err(|e| fail(l, e.to_string()))?;
            progress.advance(1);
            Ok(TimeDomainCase {
                linear: a.outputs.iter().map(value).collect(),
                nonlinear: b.outputs.iter().map(value).collect(),
                elements: b.nonlinear,
            })
        })
        .collect();
    progress.finish();
    let mut done = done.into_iter();
    let mut cases: CaseTable<TimeDomainCase> = Vec::with_capacity(nr);
    for _ in 0..nr {
        let mut by_load = Vec::with_capacity(nl);
        for _ in 0..nl {
            let mut by_speed = Vec::with_capacity(ns);
            for _ in 0..ns {
                let case = done.next().ok_or_else(|| fail(0, "a case is missing".into()))??;
                by_speed.push(vec![case]);
            }
            by_load.push(by_speed);
        }
        cases.push(by_load);
    }
    Ok(Some(TimeDomainResults {
        duration_s: td.duration_s,
        rate_hz: td.rate_hz,
        seed: td.seed,
        lift_off: td.lift_off,
        roads,
        profiles,
        cases,
    }))
}
