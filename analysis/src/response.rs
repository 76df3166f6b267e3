//! Frequency-domain ride response on the interpreted path: road PSD → wheelbase-filtered
//! transfer functions → output PSDs → r.m.s. and ISO 2631-1 weighted r.m.s.
//!
//! # Method
//!
//! For a model at a parameter set, a road profile `Gd(n)` (ISO 8608 law, see
//! [`ridegen_runtime::road`]) and a speed `V`:
//!
//! 1. **Contacts.** Each road contact's station `x_j` is the model's axle station evaluated at
//!    the parameters; its distance behind the front contact is `d_j = max_k x_k − x_j`
//!    ([`contact_offsets`]). Every contact sees the same profile `d_j/V` seconds later (both
//!    wheel tracks are assumed to carry the same profile, as the pitch-plane model does).
//! 2. **Per-contact transfer functions.** At each frequency `f` (`ω = 2πf`) one LU
//!    factorisation of `K − ω²M + iωC` is solved for all `R` right-hand sides
//!    `(Kq + iωCq) e_j`, and each output row `(Oq + iωOv − ω²Oa) X + (Or + iωOrv)` gives
//!    `H_yj(f)`, the output per unit road displacement at contact `j` alone
//!    ([`ContactTransfers`]). Acceleration outputs carry the `−ω² Oa` term from the output
//!    map, so no differentiation is done here.
//! 3. **Wheelbase filtering.** `H_y(f) = Σ_j H_yj(f) e^{−iω d_j/V}` (the crate-wide `e^{+iωt}`
//!    convention, [`ridegen_runtime::road::contact_phasors`]).
//! 4. **PSD.** `G_y(f) = |H_y(f)|² G_r(f)` with the one-sided temporal road PSD
//!    `G_r(f) = Gd(f/V)/V` (m²/Hz).
//! 5. **Integrals.** `rms = [∫ G_y df]^{1/2}` and `a_w = [∫ |W(f)|² G_y df]^{1/2}` over the
//!    band (0.5–80 Hz by default) by the trapezoidal rule in `ln f` on a logarithmic grid
//!    ([`LogGrid`], the same rule as [`ridegen_runtime::metrics::integrate`]).
//!
//! The default weighting is Wk for vertical accelerations and Wd for fore-aft accelerations
//! (ISO 2631-1 seated comfort and health); other outputs are unweighted.

use nalgebra::Complex;
use ridegen_model_spec::derive::Derivation;
use ridegen_model_spec::spec::{Model, OutputQuantity, ParameterSet};
use ridegen_runtime::float::max_nan;
use ridegen_runtime::metrics::Band;
use ridegen_runtime::road::{RoadProfile, TemporalRoad};
use ridegen_runtime::weighting::Weighting;
use std::fmt;

use crate::cases::{CaseInputs, Combiner, Lines, Tracks, case_loop};
use crate::engine::{Backend, Interpreted, PhasorTable, frequency_loop};
use crate::interpreted::InterpretedModel;

/// Default number of points of the logarithmic frequency grid.
pub const DEFAULT_POINTS: usize = 2000;

/// The fewest grid points accepted.
pub const MIN_POINTS: usize = 2;

/// The road of the standard ride cases, which describe a model without a study (review
/// cards, `ridegen diff`): ISO 8608 class B, at [`STANDARD_SPEEDS_KMH`], over the ISO 2631-1
/// band with [`DEFAULT_POINTS`] frequencies.
pub const STANDARD_ROAD: &str = "iso8608:B";

/// The speeds of the standard ride cases, km/h.
pub const STANDARD_SPEEDS_KMH: [f64; 3] = [40.0, 60.0, 80.0];

/// The most grid points accepted (the per-contact transfers of a model hold
/// `points × contacts × outputs` complex values).
pub const MAX_POINTS: usize = 200_000;

/// A problem with the inputs of a ride-response computation.
#[derive(Debug, Clone, PartialEq)]
pub enum ResponseError {
    /// The speed is not a positive finite number (km/h as given).
    Speed(f64),
    /// The frequency band is empty or invalid.
    Band(String),
    /// Too few or too many grid points.
    Points(usize),
    /// An axle station could not be evaluated.
    Station {
        /// The axle.
        axle: String,
        /// Why.
        reason: String,
    },
    /// The dynamic stiffness is singular at a frequency.
    Singular {
        /// The frequency, Hz.
        frequency_hz: f64,
    },
    /// An output index or name that the model does not have.
    UnknownOutput(String),
    /// The road description is invalid.
    Road(String),
    /// A result is not a finite number.
    NotFinite(String),
}

impl fmt::Display for ResponseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ResponseError::Speed(v) => write!(
                f,
                "speed must be a positive finite number of km/h (above 0 once in m/s), got {}",
                crate::number::echo(*v)
            ),
            ResponseError::Band(m) => f.write_str(m),
            ResponseError::Points(n) => write!(
                f,
                "the frequency grid needs {MIN_POINTS} to {MAX_POINTS} points, got {n}"
            ),
            ResponseError::Station { axle, reason } => {
                write!(f, "cannot evaluate the station of axle '{axle}': {reason}")
            }
            ResponseError::Singular { frequency_hz } => write!(
                f,
                "the dynamic stiffness K − ω²M + iωC is singular at {frequency_hz} Hz"
            ),
            ResponseError::UnknownOutput(m) => f.write_str(m),
            ResponseError::Road(m) => f.write_str(m),
            ResponseError::NotFinite(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for ResponseError {}

/// Converts a speed in km/h to m/s, refusing a value that is not positive and finite.
pub fn speed_mps(kmh: f64) -> Result<f64, ResponseError> {
    // Also refused: a speed so small that it is 0 m/s in double precision (4e-324 km/h).
    if kmh > 0.0 && kmh.is_finite() && kmh / 3.6 > 0.0 {
        Ok(kmh / 3.6)
    } else {
        Err(ResponseError::Speed(kmh))
    }
}

/// A speed in m/s as km/h for messages, rounded to 12 significant digits so that the round
/// trip `60 / 3.6 * 3.6` prints `60`, not `60.00000000000001`.
pub fn kmh_text(speed_mps: f64) -> String {
    let kmh = speed_mps * 3.6;
    format!("{kmh:.11e}")
        .parse::<f64>()
        .map_or_else(|_| kmh.to_string(), |v| v.to_string())
}

/// The temporal band `[n_min v, n_max v]` (Hz) a road's spatial band covers at a speed, and
/// an error if it does not overlap the analysis band: then no road input reaches the band and
/// every response would be a silent zero.
pub fn road_band_at_speed(road: &RoadProfile, speed_mps: f64, band: Band) -> Result<(f64, f64), String> {
    let (lo, hi) = (road.n_min * speed_mps, road.n_max * speed_mps);
    if lo < band.hi_hz() && hi > band.lo_hz() {
        Ok((lo, hi))
    } else {
        Err(format!(
            "at {} km/h the road's spatial band {}–{} cycle/m is {:.3e}–{:.3e} Hz, entirely outside the analysis band {}–{} Hz: no road input reaches it and every response would be 0",
            kmh_text(speed_mps),
            road.n_min,
            road.n_max,
            lo,
            hi,
            band.lo_hz(),
            band.hi_hz()
        ))
    }
}

/// The highest upper edge of an analysis band, Hz: a thousand times ISO 2631-1's 80 Hz, yet
/// far from where `ω²` and `ω²M` overflow (a study band to 1e300 Hz ended as "singular at
/// 1e300 Hz").
pub const MAX_BAND_HZ: f64 = 1.0e5;

/// An analysis band checked for use (positive, finite, `lo < hi ≤` [`MAX_BAND_HZ`]).
pub fn band(lo_hz: f64, hi_hz: f64) -> Result<Band, ResponseError> {
    let b = Band::new(lo_hz, hi_hz).map_err(|e| ResponseError::Band(e.to_string()))?;
    if hi_hz > MAX_BAND_HZ {
        return Err(ResponseError::Band(format!(
            "the band's upper edge {hi_hz:e} Hz is above {MAX_BAND_HZ:e} Hz: ride and vibration \
             analyses end far below, and beyond it ω²M leaves what f64 holds for real vehicles"
        )));
    }
    Ok(b)
}

/// Parses `LO-HI` (Hz), e.g. `0.5-80`.
pub fn parse_band(text: &str) -> Result<Band, ResponseError> {
    let bad = || {
        ResponseError::Band(format!(
            "cannot read the band '{text}': expected LO-HI in Hz, e.g. 0.5-80"
        ))
    };
    // The separator is a '-' that does not belong to a number's exponent (`1e-9-1e-8`).
    let t = text.trim();
    let at = t
        .char_indices()
        .skip(1)
        .find(|&(i, c)| c == '-' && !matches!(t.as_bytes()[i - 1], b'e' | b'E'))
        .map(|(i, _)| i)
        .ok_or_else(bad)?;
    let (lo, hi) = (&t[..at], &t[at + 1..]);
    let lo: f64 = lo.trim().parse().map_err(|_| bad())?;
    let hi: f64 = hi.trim().parse().map_err(|_| bad())?;
    band(lo, hi)
}

/// A logarithmic frequency grid over a band, with the trapezoidal rule in `ln f`.
#[derive(Debug, Clone, PartialEq)]
pub struct LogGrid {
    band: Band,
    frequencies: Vec<f64>,
    /// Quadrature weights: `∫ g df ≈ Σ weights[i] g(f_i)`.
    weights: Vec<f64>,
}

impl LogGrid {
    /// `points` (≥ 2) frequencies from `band.lo_hz()` to `band.hi_hz()`, equally spaced in
    /// `ln f` (the points of [`Band::log_point`]).
    pub fn new(band: Band, points: usize) -> Result<Self, ResponseError> {
        if !(MIN_POINTS..=MAX_POINTS).contains(&points) {
            return Err(ResponseError::Points(points));
        }
        let frequencies: Vec<f64> = (0..points).map(|i| band.log_point(i, points)).collect();
        let h = (band.hi_hz() / band.lo_hz()).ln() / (points - 1) as f64;
        let weights = frequencies
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let end = if i == 0 || i + 1 == points { 0.5 } else { 1.0 };
                end * h * f
            })
            .collect();
        Ok(LogGrid {
            band,
            frequencies,
            weights,
        })
    }

    /// The band.
    pub fn band(&self) -> Band {
        self.band
    }

    /// The frequencies, Hz.
    pub fn frequencies(&self) -> &[f64] {
        &self.frequencies
    }

    /// The quadrature weights (Hz).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// `∫ g df ≈ Σ w_i g_i` for samples `g_i` at the grid's frequencies.
    pub fn integrate(&self, samples: &[f64]) -> f64 {
        self.weights.iter().zip(samples).map(|(w, g)| w * g).sum()
    }

    /// The mean squares of a response PSD `h2_i · g_i` over the band, unweighted and
    /// weighted by `w2_i` (see [`LogGrid::integrate`]), in one pass without storing it.
    pub fn integrate_psd(&self, h2: &[f64], g: &[f64], w2: &[f64]) -> (f64, f64) {
        let mut sums = (0.0, 0.0);
        for (((w, h), g), w2) in self.weights.iter().zip(h2).zip(g).zip(w2) {
            let p = h * g;
            sums.0 += w * p;
            sums.1 += w * (p * w2);
        }
        sums
    }

    /// `|W(f_i)|²` at every grid frequency (1 for no weighting).
    pub fn weighting_squared(&self, weighting: Option<Weighting>) -> Vec<f64> {
        self.frequencies
            .iter()
            .map(|&f| weighting.map_or(1.0, |w| w.magnitude(f).powi(2)))
            .collect()
    }
}

/// Each road contact's name and distance behind the front contact (m): the model's axle
/// stations evaluated at `params`, `d_j = max_k x_k − x_j`, in input order.
pub fn contact_offsets(model: &Model, params: &ParameterSet) -> Result<Vec<(String, f64)>, ResponseError> {
    let mut stations = Vec::with_capacity(model.axles.len());
    for axle in &model.axles {
        let x = axle
            .x
            .expr
            .eval(&|s| params.lookup(s))
            .map_err(|e| ResponseError::Station {
                axle: axle.name.clone(),
                reason: e.to_string(),
            })?;
        // Every wheel of the axle is at its station (a beam axle's two, in order).
        stations.extend(axle.wheels.iter().map(|w| (w.contact.clone(), x)));
    }
    let front = stations.iter().map(|(_, x)| *x).fold(f64::NEG_INFINITY, f64::max);
    Ok(stations.into_iter().map(|(n, x)| (n, front - x)).collect())
}

/// The weighting ridegen applies by default to an output of the given kind (ISO 2631-1:1997,
/// seated, Table 1): Wk for vertical acceleration, Wd for fore-aft acceleration, We for pitch
/// and roll (rotational) acceleration; none for the others (they are not accelerations a person feels).
/// Exhaustive: a new kind must say.
pub fn default_weighting(kind: OutputQuantity) -> Option<Weighting> {
    match kind {
        OutputQuantity::VerticalAcceleration => Some(Weighting::Wk),
        OutputQuantity::ForeAftAcceleration => Some(Weighting::Wd),
        OutputQuantity::PitchAcceleration | OutputQuantity::RollAcceleration => Some(Weighting::We),
        OutputQuantity::VerticalDisplacement
        | OutputQuantity::SuspensionDeflection
        | OutputQuantity::DynamicTireForce
        | OutputQuantity::RelativeDisplacement
        | OutputQuantity::SuspensionVelocity
        | OutputQuantity::ArticulationAngle
        | OutputQuantity::JointForce => None,
    }
}

/// One axis of an evaluated vibration total.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisValue {
    /// The axis (`x`, `z`, `ry`, …).
    pub axis: &'static str,
    /// The output measuring it.
    pub output: String,
    /// Its multiplying factor (m/rad for a rotation).
    pub k: f64,
    /// Its weighted r.m.s.
    pub a_w: f64,
}

/// A model's vibration total (`vibration_totals:`, ISO 2631-1:1997 6.5) evaluated:
/// `a_v = √(Σ (k a_w)²)` over its axes.
#[derive(Debug, Clone, PartialEq)]
pub struct TotalValue {
    /// Its name.
    pub name: String,
    /// The factor set (`comfort` or `health`).
    pub factors: &'static str,
    /// The overall vibration total value, m/s².
    pub a_v: f64,
    /// The axes, in the standard's order.
    pub axes: Vec<AxisValue>,
}

/// The model's vibration totals whose every axis an analysis evaluated: `a_w(name)` is the
/// weighted r.m.s. of the output of that name (`None` if it was not evaluated, e.g. left out of
/// `simulate --output`).
pub fn vibration_totals(d: &Derivation, a_w: &dyn Fn(&str) -> Option<f64>) -> Vec<TotalValue> {
    totals_of(d, &d.model.vibration_totals, a_w)
}

/// [`vibration_totals`] of any list of totals over `d`'s outputs (a study's own).
pub fn totals_of(
    d: &Derivation,
    totals: &[ridegen_model_spec::spec::VibrationTotal],
    a_w: &dyn Fn(&str) -> Option<f64>,
) -> Vec<TotalValue> {
    let m = &d.model;
    totals
        .iter()
        .filter_map(|t| {
            let value = |o: usize| a_w(&m.outputs[o].name);
            let a_v = t.combine(value)?;
            let axes = t
                .axes
                .iter()
                .map(|&(axis, o)| AxisValue {
                    axis: axis.name(),
                    output: m.outputs[o].name.clone(),
                    k: t.factors.factor(axis).unwrap_or(f64::NAN),
                    a_w: value(o).unwrap_or(f64::NAN),
                })
                .collect();
            Some(TotalValue {
                name: t.name.clone(),
                factors: t.factors.name(),
                a_v,
                axes,
            })
        })
        .collect()
}

/// Per-contact transfer functions `H_yj(f)` of selected outputs on a frequency grid.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactTransfers {
    /// Output indices (into the derivation's outputs), in the order requested.
    pub outputs: Vec<usize>,
    /// Frequencies, Hz.
    pub frequencies: Vec<f64>,
    /// Number of contacts R.
    pub contacts: usize,
    /// `h[o][k * R + j]`: output `o` per unit road displacement at contact `j`, frequency `k`.
    pub h: Vec<Vec<Complex<f64>>>,
}

impl ContactTransfers {
    /// Solves the model at every frequency for every contact alone (one factorisation per
    /// frequency, one solve per contact), on the interpreted reference.
    pub fn compute(
        model: &InterpretedModel,
        outputs: &[usize],
        frequencies: &[f64],
    ) -> Result<Self, ResponseError> {
        let mut backend =
            Interpreted::prepared(model, outputs).map_err(|e| ResponseError::UnknownOutput(e.to_string()))?;
        Self::compute_with(&mut backend, outputs, model.input_stiffness.ncols(), frequencies)
    }

    /// As [`ContactTransfers::compute`], on any backend prepared with `outputs` tracked.
    pub fn compute_with<B: Backend>(
        backend: &mut B,
        outputs: &[usize],
        contacts: usize,
        frequencies: &[f64],
    ) -> Result<Self, ResponseError> {
        let mut phasors = PhasorTable::empty(frequencies.len(), contacts);
        let sets: Vec<usize> = (0..contacts).map(|j| phasors.push_single(j)).collect();
        let mut h = vec![vec![Complex::new(0.0, 0.0); frequencies.len() * contacts]; outputs.len()];
        let mut responses = vec![Complex::new(0.0, 0.0); outputs.len()];
        frequency_loop(
            backend,
            frequencies,
            &phasors,
            &sets,
            &mut responses,
            |j, k, y| {
                for (slot, v) in h.iter_mut().zip(y) {
                    slot[k * contacts + j] = *v;
                }
            },
        )
        .map_err(|s| ResponseError::Singular {
            frequency_hz: s.frequency_hz,
        })?;
        Ok(ContactTransfers {
            outputs: outputs.to_vec(),
            frequencies: frequencies.to_vec(),
            contacts,
            h,
        })
    }

    /// The wheelbase-filtered transfer `H_y(f_k) = Σ_j H_yj(f_k) e^{−iω d_j/V}` of the `o`-th
    /// selected output, for contacts `offsets_m` behind the front one at `speed_mps`.
    pub fn filtered(&self, o: usize, offsets_m: &[f64], speed_mps: f64) -> Vec<Complex<f64>> {
        let r = self.contacts;
        // A contact without an offset is taken at the front (no delay).
        let offsets: Vec<f64> = (0..r).map(|j| offsets_m.get(j).copied().unwrap_or(0.0)).collect();
        let phasors = PhasorTable::delayed(&self.frequencies, &[speed_mps], &offsets);
        (0..self.frequencies.len())
            .map(|k| {
                phasors
                    .at(0, k)
                    .zip(&self.h[o][k * r..(k + 1) * r])
                    .map(|(u, h)| h * u)
                    .sum()
            })
            .collect()
    }
}

/// One output of a ride-response computation.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputResponse {
    /// Output name.
    pub name: String,
    /// SI unit of the output.
    pub unit: &'static str,
    /// The weighting applied for `weighted_rms`, if any.
    pub weighting: Option<Weighting>,
    /// `|H_y(f)|²` on the grid (wheelbase-filtered), (unit/m)².
    pub transfer_squared: Vec<f64>,
    /// `G_y(f)` on the grid, unit²/Hz.
    pub psd: Vec<f64>,
    /// `[∫_band G_y df]^{1/2}`, in the output's unit.
    pub rms: f64,
    /// `[∫_band |W|² G_y df]^{1/2}` (equal to `rms` without a weighting).
    pub weighted_rms: f64,
    /// Zero by structure under this road input: the tracks' contributions cancel at every
    /// frequency ([`crate::cases::Combiner::zero_by_structure`]; a roll output of a symmetric
    /// vehicle on identical tracks) — its r.m.s. values are round-off, not a response.
    pub zero_by_structure: bool,
}

/// The ride response of a model on a road at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct RideResponse {
    /// Speed, m/s.
    pub speed_mps: f64,
    /// The road.
    pub road: RoadProfile,
    /// The grid.
    pub grid: LogGrid,
    /// Contacts and their distances behind the front contact, m.
    pub contacts: Vec<(String, f64)>,
    /// The temporal road displacement PSD `G_r(f)` on the grid, m²/Hz.
    pub road_psd: Vec<f64>,
    /// The outputs, in the order requested.
    pub outputs: Vec<OutputResponse>,
}

/// An output to evaluate: its index in the model and its weighting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputRequest {
    /// Index into the derivation's outputs.
    pub index: usize,
    /// Weighting for the weighted r.m.s. (`None`: unweighted).
    pub weighting: Option<Weighting>,
}

/// Every output of the model with its [`default_weighting`].
pub fn default_requests(model: &InterpretedModel) -> Vec<OutputRequest> {
    model
        .derivation
        .outputs
        .iter()
        .enumerate()
        .map(|(index, o)| OutputRequest {
            index,
            weighting: default_weighting(o.kind),
        })
        .collect()
}

/// `G_r(f_k)` of a road at a speed on the grid, m²/Hz.
pub fn road_psd(road: &TemporalRoad, frequencies: &[f64]) -> Vec<f64> {
    frequencies.iter().map(|&f| road.displacement_psd(f)).collect()
}

/// The whole computation for one model, road and speed on the interpreted reference:
/// contacts from the parameters, wheelbase-filtered transfers on the grid, PSDs and r.m.s.
/// values, on the model's default tracks ([`Tracks::default_for`]: a model with contacts off
/// the centre line runs on two tracks).
pub fn ride_response(
    model: &InterpretedModel,
    params: &ParameterSet,
    requests: &[OutputRequest],
    road: &RoadProfile,
    speed_mps: f64,
    grid: &LogGrid,
) -> Result<RideResponse, ResponseError> {
    // `ride_response_with` prepares the backend at `params` itself.
    let tracks = Tracks::default_for(&model.derivation.model);
    ride_response_with(
        &mut Interpreted::new(model.derivation),
        model.derivation,
        params,
        requests,
        road,
        speed_mps,
        grid,
        tracks.as_ref(),
    )
}

/// As [`ride_response`], on any backend of the derivation (it is prepared here at `params`)
/// and on the given tracks (`None`: one track; [`crate::cases`]): one phasor set per line, one
/// factorisation per frequency, the output PSD `G Σ_pq Γ_pq Re(T_p T_q*)`; the reported
/// `transfer_squared` is that PSD over `G`.
#[allow(clippy::too_many_arguments)]
pub fn ride_response_with<B: Backend>(
    backend: &mut B,
    derivation: &Derivation,
    params: &ParameterSet,
    requests: &[OutputRequest],
    road: &RoadProfile,
    speed_mps: f64,
    grid: &LogGrid,
    tracks: Option<&Tracks>,
) -> Result<RideResponse, ResponseError> {
    if !(speed_mps > 0.0 && speed_mps.is_finite()) {
        return Err(ResponseError::Speed(speed_mps * 3.6));
    }
    road_band_at_speed(road, speed_mps, grid.band()).map_err(ResponseError::Road)?;
    let contacts = contact_offsets(&derivation.model, params)?;
    let offsets: Vec<f64> = contacts.iter().map(|c| c.1).collect();
    let indices: Vec<usize> = requests.iter().map(|r| r.index).collect();
    backend
        .prepare(params, &indices)
        .map_err(|e| ResponseError::UnknownOutput(e.to_string()))?;
    let temporal = road
        .at_speed(speed_mps)
        .map_err(|e| ResponseError::Road(e.to_string()))?;
    let gr = road_psd(&temporal, grid.frequencies());
    let nf = grid.frequencies().len();
    if let Some(t) = tracks {
        t.check_road(road.waviness).map_err(ResponseError::Road)?;
    }
    let lines = Lines::new(&derivation.model, params, tracks).map_err(ResponseError::Road)?;
    let inputs = CaseInputs::new(grid.frequencies(), &[speed_mps], offsets, lines);
    let coherences = inputs.coherences(grid.frequencies(), &[road.waviness]);
    let mut h2 = vec![vec![0.0; nf]; requests.len()];
    let mut responses = vec![Complex::new(0.0, 0.0); requests.len()];
    let mut combiner = Combiner::default();
    case_loop(
        backend,
        grid.frequencies(),
        &inputs,
        &coherences,
        &[0],
        &[],
        &mut responses,
        &mut combiner,
        |_, _, i, y| {
            for (slot, v) in h2.iter_mut().zip(y) {
                slot[i] = *v;
            }
        },
        |_, _, _| {},
    )
    .map_err(|s| ResponseError::Singular {
        frequency_hz: s.frequency_hz,
    })?;
    let mut outputs = Vec::with_capacity(requests.len());
    let zero = combiner.zero_by_structure();
    for ((req, h2), zero_by_structure) in requests.iter().zip(h2).zip(zero) {
        let map = &derivation.outputs[req.index];
        let psd: Vec<f64> = h2.iter().zip(&gr).map(|(h, g)| h * g).collect();
        let w2 = grid.weighting_squared(req.weighting);
        let weighted: Vec<f64> = psd.iter().zip(&w2).map(|(p, w)| p * w).collect();
        outputs.push(OutputResponse {
            name: map.name.clone(),
            unit: map.unit,
            weighting: req.weighting,
            rms: max_nan(grid.integrate(&psd), 0.0).sqrt(),
            weighted_rms: max_nan(grid.integrate(&weighted), 0.0).sqrt(),
            transfer_squared: h2,
            psd,
            zero_by_structure,
        });
    }
    if let Some(o) = outputs
        .iter()
        .find(|o| !(o.rms.is_finite() && o.weighted_rms.is_finite()))
    {
        return Err(ResponseError::NotFinite(format!(
            "the r.m.s. of output '{}' is not a finite number ({}): the road (Gd(n0) = {:e} m³, waviness {}) at {} km/h or the parameters give a response beyond what f64 holds",
            o.name,
            o.rms,
            road.gd_n0,
            road.waviness,
            kmh_text(speed_mps)
        )));
    }
    Ok(RideResponse {
        speed_mps,
        road: *road,
        grid: grid.clone(),
        contacts,
        road_psd: gr,
        outputs,
    })
}

/// One-third-octave band r.m.s. values `[∫_band G df]^{1/2}` of a PSD sampled on `grid`, for
/// the bands `n` in `bands` (exact edges `10^((n ± 1/2)/10)` Hz), integrated on the part of
/// each band inside the grid by the trapezoidal rule in `ln f` with linear interpolation of
/// `ln f ↦ G f` at the band edges. Returns `(nominal centre Hz, r.m.s.)`.
pub fn third_octave_rms(
    grid: &LogGrid,
    psd: &[f64],
    bands: impl IntoIterator<Item = i32>,
) -> Vec<(f64, f64)> {
    let f = grid.frequencies();
    let g: Vec<f64> = psd.iter().zip(f).map(|(p, f)| p * f).collect();
    let lnf: Vec<f64> = f.iter().map(|x| x.ln()).collect();
    let at = |x: f64| -> f64 {
        // Linear interpolation of g in ln f.
        let i = lnf.partition_point(|&v| v <= x).clamp(1, lnf.len() - 1);
        let t = (x - lnf[i - 1]) / (lnf[i] - lnf[i - 1]);
        g[i - 1] + t * (g[i] - g[i - 1])
    };
    bands
        .into_iter()
        .map(|n| {
            let lo = (f64::from(n) - 0.5) / 10.0 * std::f64::consts::LN_10;
            let hi = (f64::from(n) + 0.5) / 10.0 * std::f64::consts::LN_10;
            let a = lo.max(lnf[0]);
            let b = hi.min(lnf[lnf.len() - 1]);
            let mut ms = 0.0;
            if b > a {
                let mut x0 = a;
                let mut g0 = at(a);
                for (k, &x) in lnf.iter().enumerate() {
                    if x <= a || x >= b {
                        continue;
                    }
                    ms += 0.5 * (g0 + g[k]) * (x - x0);
                    x0 = x;
                    g0 = g[k];
                }
                ms += 0.5 * (g0 + at(b)) * (b - x0);
            }
            (nominal_band_hz(n), max_nan(ms, 0.0).sqrt())
        })
        .collect()
}

/// The nominal frequency of one-third-octave band `n` (Hz) as printed — 0.02, 0.16, 1.25,
/// 3.15, 80 … — i.e. [`ridegen_runtime::weighting::nominal_centre`] rounded to the three
/// significant digits the series has, so that it prints without binary noise.
pub fn nominal_band_hz(n: i32) -> f64 {
    let f = ridegen_runtime::weighting::nominal_centre(n);
    format!("{f:.2e}").parse().unwrap_or(f)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every output kind has its default weighting stated, and exactly the accelerations (what a
    /// seated person feels, ISO 2631-1) are weighted: the vertical one by Wk, the fore-aft one
    /// by Wd, the pitch one by We. Every kind is documented in the model format's table.
    #[test]
    fn accelerations_and_only_accelerations_are_weighted_by_default() {
        let doc = include_str!("../../docs/model-format.md");
        for q in OutputQuantity::ALL {
            assert_eq!(default_weighting(q).is_some(), q.is_acceleration(), "{q}");
            assert_eq!(q.is_acceleration(), q.unit().ends_with("/s^2"), "{q}");
            assert!(
                doc.contains(&format!("| `{}` |", q.name())),
                "{q} is not in docs/model-format.md"
            );
        }
        assert_eq!(
            default_weighting(OutputQuantity::VerticalAcceleration),
            Some(Weighting::Wk)
        );
        assert_eq!(
            default_weighting(OutputQuantity::ForeAftAcceleration),
            Some(Weighting::Wd)
        );
        assert_eq!(
            default_weighting(OutputQuantity::PitchAcceleration),
            Some(Weighting::We)
        );
    }
}
