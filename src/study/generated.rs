//! A study run on a compile-time generated model (`ridegen::model!`): the same numbers as the
//! interpreted [`run`](super::run()), with fixed-size, allocation-free solves and everything
//! shared between cases computed once.
//!
//! What is shared: the frequency grid, its quadrature weights and every weighting's `|W(f)|²`
//! (once per run); the contact phasors `e^{−iω d_j/V}` (once per speed, for every load); the
//! road PSD's shape `G_r(f)/Gd(n0)` (once per speed: a road's roughness only scales it); and
//! each load × speed case's `|H(f)|²`, whose integrals against that shape give every road and
//! both modes by one multiplication. Per load and frequency the work is one factorisation of
//! the dynamic stiffness ([`Model::factor_dynamic`]), then per speed one
//! [`response_factored`] (right-hand side, gated substitution, outputs).

use nalgebra::Complex;
use ridegen_runtime::frequency::{OutputSelection, response_factored};
use ridegen_runtime::metrics::Band;
use ridegen_runtime::model::{DynamicFactor, Model};
use ridegen_runtime::road::RoadProfile;
use ridegen_runtime::weighting::Weighting;
use std::f64::consts::PI;

use super::{CaseTable, Quantity, ReferenceTable, Study};
use crate::analysis::{LogGrid, contact_offsets};

/// Everything a generated-model study needs, prepared from a [`Study`]: its definition in
/// numbers, nothing computed from them.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan<const R: usize, const K: usize> {
    /// Integration band.
    pub band: Band,
    /// Grid points.
    pub points: usize,
    /// Weighting per output.
    pub weightings: [Option<Weighting>; K],
    /// The outputs' indices in the model.
    pub outputs: [usize; K],
    /// Per load: parameter overrides `(name, SI value)`.
    pub loads: Vec<Vec<(String, f64)>>,
    /// Speeds, m/s.
    pub speeds_mps: Vec<f64>,
    /// Contacts' distances behind the front one, m (the same for every load).
    pub offsets: [f64; R],
    /// The roads' common spectrum shape (its `gd_n0` is 1).
    pub shape: RoadProfile,
    /// Stated Gd(n0) per road, m³.
    pub roads_gd: Vec<f64>,
    /// `reference[road][load][speed]` and the output slot and quantity it refers to.
    pub reference: Option<(ReferenceTable, usize, Quantity)>,
}

/// Why a study cannot run on a generated model.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlanError(pub String);

impl std::fmt::Display for PlanError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for PlanError {}

impl<const R: usize, const K: usize> Plan<R, K> {
    /// Prepares a study for a generated model with `R` contacts and `K` outputs. Requires the
    /// roads to share one spectrum shape (waviness, n0, band) and the loads to leave the
    /// contact stations unchanged.
    pub fn from_study(study: &Study) -> Result<Self, PlanError> {
        if study.outputs.len() != K {
            return Err(PlanError(format!(
                "the study has {} outputs, the plan {K}",
                study.outputs.len()
            )));
        }
        LogGrid::new(study.band, study.points).map_err(|e| PlanError(e.to_string()))?;
        let first = study
            .roads
            .first()
            .ok_or_else(|| PlanError("no roads".into()))?
            .profile;
        let shape = RoadProfile { gd_n0: 1.0, ..first };
        for r in &study.roads {
            if (RoadProfile {
                gd_n0: 1.0,
                ..r.profile
            }) != shape
            {
                return Err(PlanError(format!(
                    "road '{}' has another spectrum shape than the first",
                    r.name
                )));
            }
        }
        let mut offsets: Option<[f64; R]> = None;
        for l in &study.loads {
            let o = contact_offsets(&study.model, &l.params).map_err(|e| PlanError(e.to_string()))?;
            if o.len() != R {
                return Err(PlanError(format!(
                    "the model has {} contacts, the plan {R}",
                    o.len()
                )));
            }
            let o: [f64; R] = core::array::from_fn(|j| o[j].1);
            match offsets {
                None => offsets = Some(o),
                Some(prev) if prev != o => {
                    return Err(PlanError(format!("load '{}' moves the contacts", l.name)));
                }
                Some(_) => {}
            }
        }
        let loads = study
            .loads
            .iter()
            .map(|l| {
                l.overrides
                    .iter()
                    .map(|(n, _)| (n.clone(), l.params.get(n).unwrap_or(f64::NAN)))
                    .collect()
            })
            .collect();
        Ok(Plan {
            band: study.band,
            points: study.points,
            weightings: core::array::from_fn(|k| study.outputs[k].weighting),
            outputs: core::array::from_fn(|k| study.outputs[k].index),
            loads,
            speeds_mps: study.speeds_kmh.iter().map(|v| v / 3.6).collect(),
            offsets: offsets.ok_or_else(|| PlanError("no loads".into()))?,
            shape,
            roads_gd: study.roads.iter().map(|r| r.profile.gd_n0).collect(),
            reference: study
                .reference
                .as_ref()
                .map(|r| (r.values.clone(), r.output, r.quantity)),
        })
    }
}

/// The results: `[road][load][speed][output]` as `(rms, weighted_rms)`, for the stated roads
/// and (with reference values) the calibrated ones, and the fitted Gd(n0) per road.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GeneratedResults {
    /// Stated roads.
    pub iso: CaseTable<(f64, f64)>,
    /// Calibrated roads.
    pub calibrated: Option<CaseTable<(f64, f64)>>,
    /// Fitted Gd(n0) per road, m³.
    pub calibrated_gd: Vec<f64>,
}

/// Reusable buffers: the grid, the weightings on it, phasors per speed and frequency, the road
/// shape per speed, the per-case integrals.
#[derive(Debug, Clone, Default)]
pub struct Scratch<const N: usize, const R: usize> {
    factor: DynamicFactor<N>,
    frequencies: Vec<f64>,
    weights: Vec<f64>,
    /// `[output · points + i]`: `|W(f_i)|²`.
    weighting_squared: Vec<f64>,
    phasors: Vec<[Complex<f64>; R]>,
    shape: Vec<f64>,
    /// `[(load · speeds + speed) · K + output]`: `(∫|H|² G_unit df, ∫|W|²|H|² G_unit df)`.
    unit: Vec<(f64, f64)>,
}

/// Runs the plan on the generated model `T`; `set` applies one override to its parameters
/// (the generated `Params::set`), returning false for an unknown name.
pub fn run<T, const N: usize, const R: usize, const O: usize, const K: usize>(
    plan: &Plan<R, K>,
    set: impl Fn(&mut T::Params, &str, f64) -> bool,
    scratch: &mut Scratch<N, R>,
) -> Result<GeneratedResults, PlanError>
where
    T: Model<N, R, O>,
{
    let (nf, ns, nl) = (plan.points, plan.speeds_mps.len(), plan.loads.len());
    // Once per grid: frequencies, quadrature weights, |W|² of every output.
    let grid = LogGrid::new(plan.band, plan.points).map_err(|e| PlanError(e.to_string()))?;
    scratch.frequencies.clear();
    scratch.frequencies.extend_from_slice(grid.frequencies());
    scratch.weights.clear();
    scratch.weights.extend_from_slice(grid.weights());
    scratch.weighting_squared.clear();
    for (k, w) in plan.weightings.iter().enumerate() {
        // Outputs with the same weighting share one evaluation.
        if let Some(first) = plan.weightings[..k].iter().position(|v| v == w) {
            scratch
                .weighting_squared
                .extend_from_within(first * nf..(first + 1) * nf);
            continue;
        }
        scratch.weighting_squared.extend(
            scratch
                .frequencies
                .iter()
                .map(|&f| w.map_or(1.0, |w| w.magnitude(f).powi(2))),
        );
    }
    // Shared per speed: phasors and the unit-roughness road PSD.
    scratch.phasors.clear();
    scratch.shape.clear();
    for &v in &plan.speeds_mps {
        let road = plan.shape.at_speed(v).map_err(|e| PlanError(e.to_string()))?;
        // Delays once per speed; the front contact's τ = 0 gives exactly 1.
        let tau: [f64; R] = core::array::from_fn(|j| plan.offsets[j] / v);
        for &f in &scratch.frequencies {
            let w = 2.0 * PI * f;
            scratch.phasors.push(core::array::from_fn(|j| {
                let (s, c) = (w * tau[j]).sin_cos();
                Complex::new(c, -s)
            }));
            scratch.shape.push(road.displacement_psd(f));
        }
    }
    scratch.unit.clear();
    scratch.unit.resize(nl * ns * K, (0.0, 0.0));
    for (li, overrides) in plan.loads.iter().enumerate() {
        let mut p = T::Params::default();
        for (name, value) in overrides {
            if !set(&mut p, name, *value) {
                return Err(PlanError(format!("unknown parameter '{name}'")));
            }
        }
        let m = T::matrices(&p);
        let maps = T::output_maps(&p);
        let selection = OutputSelection::new(&maps, plan.outputs);
        // The dynamic stiffness depends on the load and ω, not on the speed: factor it once
        // per frequency and solve for every speed's phasors with that factor.
        for (i, &f) in scratch.frequencies.iter().enumerate() {
            let w = 2.0 * PI * f;
            if !T::factor_dynamic(&m, w, &mut scratch.factor) {
                return Err(PlanError(format!("singular at {f} Hz")));
            }
            for si in 0..ns {
                let k = si * nf + i;
                let y = response_factored::<T, N, R, O, K>(
                    &m,
                    &maps,
                    &scratch.factor,
                    w,
                    &scratch.phasors[k],
                    &selection,
                );
                let g = scratch.weights[i] * scratch.shape[k];
                let acc = &mut scratch.unit[(li * ns + si) * K..(li * ns + si + 1) * K];
                for o in 0..K {
                    let h2g = y[o].norm_sqr() * g;
                    acc[o].0 += h2g;
                    acc[o].1 += h2g * scratch.weighting_squared[o * nf + i];
                }
            }
        }
    }
    let values = |gd: &[f64]| -> CaseTable<(f64, f64)> {
        gd.iter()
            .map(|&g| {
                (0..nl)
                    .map(|li| {
                        (0..ns)
                            .map(|si| {
                                let acc = &scratch.unit[(li * ns + si) * K..(li * ns + si + 1) * K];
                                (0..K)
                                    .map(|o| ((g * acc[o].0).sqrt(), (g * acc[o].1).sqrt()))
                                    .collect()
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect()
    };
    let iso = values(&plan.roads_gd);
    let (calibrated, calibrated_gd) = match &plan.reference {
        None => (None, Vec::new()),
        Some((refs, slot, q)) => {
            let gd: Vec<f64> = plan
                .roads_gd
                .iter()
                .enumerate()
                .map(|(ri, &g0)| {
                    let (mut sum, mut n) = (0.0, 0usize);
                    for li in 0..nl {
                        for si in 0..ns {
                            let (rms, wrms) = iso[ri][li][si][*slot];
                            let m = if *q == Quantity::WeightedRms { wrms } else { rms };
                            if let Some(p) = refs[ri][li][si]
                                && m > 0.0
                            {
                                sum += (p / m).ln();
                                n += 1;
                            }
                        }
                    }
                    if n > 0 {
                        g0 * (2.0 * sum / n as f64).exp()
                    } else {
                        g0
                    }
                })
                .collect();
            (Some(values(&gd)), gd)
        }
    };
    Ok(GeneratedResults {
        iso,
        calibrated,
        calibrated_gd,
    })
}
