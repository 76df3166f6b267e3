//! Running a study: every load's transfer functions once, every speed's wheelbase filtering
//! once, every road as a PSD scale; the ISO-class mode and the calibrated mode.
//!
//! # Calibrated mode
//!
//! For a fixed waviness and spatial band the output PSD is proportional to `Gd(n0)`, so
//! every r.m.s. value is proportional to `√Gd(n0)`. Fitting one `Gd(n0)` per road type to that
//! road's published values `p_i` by least squares on `ln a_w` is then closed-form: with the
//! model's values `a_i` at the stated class `Gd_0`,
//! `min Σ (ln p_i − ln a_i − ½ ln(Gd/Gd_0))²` gives
//! `Gd = Gd_0 · exp(2 · mean(ln(p_i/a_i)))`: one scale per road (the square of the geometric
//! mean of the ratios). The residuals `ln(p_i/a_i^cal)` of the road's cases sum to zero; the
//! speed and load trends within a road are not fitted, they are predictions.

use ridegen_model_spec::spec::ParameterSet;
use ridegen_runtime::modes::Mode;
use ridegen_runtime::road::RoadProfile;
use std::fmt;

use nalgebra::Complex;
use ridegen_runtime::float::max_nan;

use crate::cases::{CaseInputs, Coherences, Combiner, Lines, case_loop};
use crate::engine::Backend;
use crate::interpreted::modes_at;
use crate::response::{LogGrid, ResponseError, contact_offsets, road_psd, speed_mps};

use super::{CaseTable, Quantity, Study};

/// A failure while running a study.
#[derive(Debug)]
pub enum RunError {
    /// Evaluating or analysing the model at a load failed.
    Model {
        /// The load.
        load: String,
        /// Why.
        reason: String,
    },
    /// The frequency response failed.
    Response(ResponseError),
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Model { load, reason } => write!(f, "load '{load}': {reason}"),
            RunError::Response(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for RunError {}

impl From<ResponseError> for RunError {
    fn from(e: ResponseError) -> Self {
        RunError::Response(e)
    }
}

/// What depends on the load only.
#[derive(Debug, Clone)]
pub struct LoadAnalysis {
    /// The modes at this load.
    pub modes: Vec<Mode>,
    /// Contacts and distances behind the front contact, m.
    pub contacts: Vec<(String, f64)>,
    /// `transfer_squared[road][speed][output][k]`: the wheelbase-filtered `|H_y(f_k)|²` on the
    /// road's tracks (the output PSD over the road's; the same for every road on one track).
    pub transfer_squared: Vec<Vec<Vec<Vec<f64>>>>,
    /// The front contact's `|H_y1(f_k)|²` (no wheelbase filtering) per output, for comparison.
    pub front_only_squared: Vec<Vec<f64>>,
    /// Per output: zero by structure under the study's road input at this load (the tracks'
    /// contributions cancel at every frequency and speed,
    /// [`crate::cases::Combiner::zero_by_structure`]) — its values are round-off.
    pub zero_by_structure: Vec<bool>,
}

impl StudyResults {
    /// The study's outputs that are zero by structure at some load (indices into the study's
    /// outputs).
    pub fn zero_by_structure(&self) -> Vec<usize> {
        let outputs = self.loads.first().map_or(0, |l| l.zero_by_structure.len());
        (0..outputs)
            .filter(|&o| self.loads.iter().any(|l| l.zero_by_structure[o]))
            .collect()
    }
}

/// One case's result for one output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputValue {
    /// Unweighted r.m.s. over the band.
    pub rms: f64,
    /// Weighted r.m.s. over the band.
    pub weighted_rms: f64,
}

/// A mode's results: `values[road][load][speed][output]`, and the road PSDs the case PSDs
/// are made of ([`StudyResults::psd`]).
#[derive(Debug, Clone)]
pub struct ModeResults {
    /// "iso8608" or "calibrated".
    pub name: &'static str,
    /// The road spectra used, per road.
    pub roads: Vec<RoadProfile>,
    /// `values[road][load][speed][output]`.
    pub values: CaseTable<OutputValue>,
    /// `road_psd[road][speed][k]`: the temporal road PSD `G_r(f_k)` at the speed, m²/Hz.
    pub road_psd: Vec<Vec<Vec<f64>>>,
}

impl ModeResults {
    /// The value compared with the reference (its output and quantity).
    pub fn reference_value(&self, study: &Study, road: usize, load: usize, speed: usize) -> Option<f64> {
        let r = study.reference.as_ref()?;
        let v = self.values[road][load][speed][r.output];
        Some(match r.quantity {
            Quantity::WeightedRms => v.weighted_rms,
            Quantity::Rms => v.rms,
        })
    }
}

/// The calibration of one road.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadCalibration {
    /// Fitted Gd(n0), m³ (the stated class's value if the road has no reference values).
    pub gd_n0: f64,
    /// The stated class's Gd(n0), m³.
    pub stated_gd_n0: f64,
    /// Number of reference values fitted.
    pub fitted: usize,
}

/// Everything a study computes.
#[derive(Debug, Clone)]
pub struct StudyResults {
    /// The frequency grid.
    pub grid: LogGrid,
    /// Per load.
    pub loads: Vec<LoadAnalysis>,
    /// On the stated road spectra.
    pub iso: ModeResults,
    /// On the fitted spectra (with reference values only).
    pub calibrated: Option<ModeResults>,
    /// The fit, per road (with reference values only).
    pub calibration: Vec<RoadCalibration>,
    /// The time-domain comparison, linear against nonlinear, when the study asks for it and
    /// [`super::time_domain::run`] has run (the frequency-domain [`run`] leaves it `None`).
    pub time_domain: Option<super::time_domain::TimeDomainResults>,
}

impl StudyResults {
    /// One case's output PSD `|H_y(f_k)|² G_r(f_k)` (unit²/Hz) on the grid, in `mode`
    /// ([`StudyResults::iso`] or [`StudyResults::calibrated`]): the product of the load's
    /// wheelbase-filtered transfer and the road's PSD at the speed, which the results keep
    /// instead of every case's PSD.
    pub fn psd<'a>(
        &'a self,
        mode: &'a ModeResults,
        road: usize,
        load: usize,
        speed: usize,
        output: usize,
    ) -> impl ExactSizeIterator<Item = f64> + 'a {
        let h2 = &self.loads[load].transfer_squared[road][speed][output];
        h2.iter().zip(&mode.road_psd[road][speed]).map(|(h, g)| h * g)
    }
}

/// The parameter set of a load.
pub fn load_params(study: &Study, load: usize) -> &ParameterSet {
    &study.loads[load].params
}

/// Runs a study on the run-time plan of its model (the same specialised solver as generated
/// code; see [`crate::engine`]).
pub fn run(study: &Study) -> Result<StudyResults, RunError> {
    let mut backend =
        crate::planned::Planned::from_derivation(&study.derivation).map_err(|e| RunError::Model {
            load: "(all)".into(),
            reason: format!("the model's solver plan cannot be built: {e}"),
        })?;
    run_with(study, &mut backend)
}

/// Runs a study on any [`Backend`] of its model (a `model!` type through
/// [`Generated`](crate::engine::Generated), the run-time plan, or the interpreted reference):
/// per load one factorisation per frequency, per speed one solve ([`crate::cases::case_loop`]).
pub fn run_with<B: Backend>(study: &Study, backend: &mut B) -> Result<StudyResults, RunError> {
    let (grid, loads) = analyse_loads(study, backend)?;
    let speeds = speeds_mps(study)?;
    let stated: Vec<RoadProfile> = study.roads.iter().map(|r| r.profile).collect();
    let w2: Vec<Vec<f64>> = study
        .outputs
        .iter()
        .map(|o| grid.weighting_squared(o.weighting))
        .collect();
    let iso = evaluate_mode(study, &grid, &w2, &loads, &speeds, "iso8608", stated.clone())?;
    let (calibrated, calibration) = match &study.reference {
        None => (None, Vec::new()),
        Some(_) => {
            let mut calibration = Vec::with_capacity(study.roads.len());
            let mut fitted_roads = Vec::with_capacity(study.roads.len());
            for (ri, road) in stated.iter().enumerate() {
                let mut sum = 0.0;
                let mut n = 0usize;
                for li in 0..study.loads.len() {
                    for si in 0..speeds.len() {
                        let paper = study.reference.as_ref().and_then(|r| r.values[ri][li][si]);
                        let model = iso.reference_value(study, ri, li, si);
                        if let (Some(p), Some(m)) = (paper, model)
                            && m > 0.0
                        {
                            sum += (p / m).ln();
                            n += 1;
                        }
                    }
                }
                let gd = if n > 0 {
                    road.gd_n0 * (2.0 * sum / n as f64).exp()
                } else {
                    road.gd_n0
                };
                calibration.push(RoadCalibration {
                    gd_n0: gd,
                    stated_gd_n0: road.gd_n0,
                    fitted: n,
                });
                fitted_roads.push(RoadProfile { gd_n0: gd, ..*road });
            }
            let cal = evaluate_mode(study, &grid, &w2, &loads, &speeds, "calibrated", fitted_roads)?;
            (Some(cal), calibration)
        }
    };
    Ok(StudyResults {
        grid,
        loads,
        iso,
        calibrated,
        calibration,
        time_domain: None,
    })
}

/// The study's speeds, m/s.
fn speeds_mps(study: &Study) -> Result<Vec<f64>, RunError> {
    Ok(study
        .speeds_kmh
        .iter()
        .map(|&v| speed_mps(v))
        .collect::<Result<_, _>>()?)
}

/// The frequency-domain part of a study, what depends on the load only: per load its modes,
/// its contacts and the wheelbase-filtered transfer of every output at every speed on every
/// road's tracks (one factorisation per frequency, one solve per speed and line and one for
/// the front contact alone, [`crate::cases::case_loop`]). [`run_with`] adds the cases
/// (roads × loads × speeds) to it.
pub fn analyse_loads<B: Backend>(
    study: &Study,
    backend: &mut B,
) -> Result<(LogGrid, Vec<LoadAnalysis>), RunError> {
    let grid = LogGrid::new(study.band, study.points)?;
    let speeds = speeds_mps(study)?;
    let indices: Vec<usize> = study.outputs.iter().map(|o| o.index).collect();
    let (nf, no, ns) = (grid.frequencies().len(), indices.len(), speeds.len());
    let speed_sets: Vec<usize> = (0..ns).collect();
    // The roads' shapes differ only in waviness for the coherence of their tracks.
    let mut wavinesses: Vec<f64> = Vec::new();
    let road_wave: Vec<usize> = study
        .roads
        .iter()
        .map(
            |r| match wavinesses.iter().position(|&w| w == r.profile.waviness) {
                Some(i) => i,
                None => {
                    wavinesses.push(r.profile.waviness);
                    wavinesses.len() - 1
                }
            },
        )
        .collect();
    let mut responses = vec![Complex::new(0.0, 0.0); no];
    let mut combiner = Combiner::default();
    let mut table: Option<(CaseInputs, Coherences, usize)> = None;
    let mut loads = Vec::with_capacity(study.loads.len());
    for load in &study.loads {
        let model_err = |reason: String| RunError::Model {
            load: load.name.clone(),
            reason,
        };
        let modes = modes_at(&study.derivation, &load.params).map_err(|e| model_err(e.to_string()))?;
        let contacts = contact_offsets(&study.model, &load.params)?;
        let offsets: Vec<f64> = contacts.iter().map(|c| c.1).collect();
        let lines = Lines::new(&study.model, &load.params, study.tracks.as_ref()).map_err(model_err)?;
        // The phasors depend on the contacts only: shared by every load that leaves them.
        if table
            .as_ref()
            .is_none_or(|(t, _, _)| t.offsets != offsets || t.lines != lines)
        {
            let front = offsets
                .iter()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |best, (j, &d)| if d < best.1 { (j, d) } else { best },
                )
                .0;
            let mut inputs = CaseInputs::new(grid.frequencies(), &speeds, offsets.clone(), lines);
            let front_set = inputs.push_single(front);
            let coherences = inputs.coherences(grid.frequencies(), &wavinesses);
            table = Some((inputs, coherences, front_set));
        }
        let Some((inputs, coherences, front_set)) = table.as_ref() else {
            unreachable!("the phasor table was just built")
        };
        backend
            .prepare(&load.params, &indices)
            .map_err(|e| model_err(e.to_string()))?;
        let mut by_wave = vec![vec![vec![vec![0.0; nf]; no]; ns]; wavinesses.len()];
        let mut front_only_squared = vec![vec![0.0; nf]; no];
        case_loop(
            backend,
            grid.frequencies(),
            inputs,
            coherences,
            &speed_sets,
            &[*front_set],
            &mut responses,
            &mut combiner,
            |k, w, i, h2| {
                for (o, v) in h2.iter().enumerate() {
                    by_wave[w][k][o][i] = *v;
                }
            },
            |_, i, h| {
                for (o, y) in h.iter().enumerate() {
                    front_only_squared[o][i] = y.norm_sqr();
                }
            },
        )
        .map_err(|e| model_err(e.to_string()))?;
        loads.push(LoadAnalysis {
            modes,
            contacts,
            transfer_squared: road_wave.iter().map(|&w| by_wave[w].clone()).collect(),
            front_only_squared,
            zero_by_structure: combiner.zero_by_structure(),
        });
    }
    Ok((grid, loads))
}

fn evaluate_mode(
    study: &Study,
    grid: &LogGrid,
    weighting_squared: &[Vec<f64>],
    loads: &[LoadAnalysis],
    speeds: &[f64],
    name: &'static str,
    roads: Vec<RoadProfile>,
) -> Result<ModeResults, RunError> {
    // The road PSD depends on the road and speed only, shared by every load; each case's
    // mean squares are two dot products over the grid (no PSD is stored per case).
    let road_psd: Vec<Vec<Vec<f64>>> = roads
        .iter()
        .map(|road| {
            speeds
                .iter()
                .map(|&v| {
                    road.at_speed(v)
                        .map(|t| road_psd(&t, grid.frequencies()))
                        .map_err(|e| RunError::Response(ResponseError::Road(e.to_string())))
                })
                .collect::<Result<Vec<_>, _>>()
        })
        .collect::<Result<_, _>>()?;
    let values: CaseTable<OutputValue> = road_psd
        .iter()
        .enumerate()
        .map(|(ri, by_speed)| {
            loads
                .iter()
                .map(|load| {
                    by_speed
                        .iter()
                        .zip(&load.transfer_squared[ri])
                        .map(|(g, by_output)| {
                            by_output
                                .iter()
                                .zip(weighting_squared)
                                .map(|(h2, w2)| {
                                    let (rms2, weighted2) = grid.integrate_psd(h2, g, w2);
                                    OutputValue {
                                        rms: max_nan(rms2, 0.0).sqrt(),
                                        weighted_rms: max_nan(weighted2, 0.0).sqrt(),
                                    }
                                })
                                .collect()
                        })
                        .collect()
                })
                .collect()
        })
        .collect();
    for (ri, by_load) in values.iter().enumerate() {
        for (li, by_speed) in by_load.iter().enumerate() {
            for (si, by_output) in by_speed.iter().enumerate() {
                for (oi, v) in by_output.iter().enumerate() {
                    if !(v.rms.is_finite() && v.weighted_rms.is_finite()) {
                        return Err(RunError::Response(ResponseError::NotFinite(format!(
                            "{name} mode: the r.m.s. of '{}' on road '{}' (Gd(n0) = {:e} m³), load '{}', {} km/h is not a finite number ({})",
                            study.derivation.outputs[study.outputs[oi].index].name,
                            study.roads[ri].name,
                            roads[ri].gd_n0,
                            study.loads[li].name,
                            study.speeds_kmh[si],
                            v.rms
                        ))));
                    }
                }
            }
        }
    }
    Ok(ModeResults {
        name,
        roads,
        values,
        road_psd,
    })
}
