//! Time-domain ride simulation on the interpreted path: a seeded random road realisation,
//! wheelbase-delayed at every contact, through Newmark average-acceleration time stepping,
//! then ISO 2631-1 digital weighting and the time-domain metrics (a_w, VDV, MTVV, crest
//! factor).
//!
//! # Method
//!
//! - **Road.** [`ridegen_runtime::road::Realisation::on_grid`]: harmonic superposition with
//!   seeded phases, its harmonics on the bins `m Δn` of the sampling's FFT grid (spacing
//!   `dx = V/rate`, `Δn = 1/(N dx)`), synthesised by inverse real FFT — equal to the harmonic
//!   sum at the samples to rounding, at a cost independent of the number of harmonics. The
//!   transform length `N` (even, with factors 2, 3, 5 only) is the shortest with `Δn ≤ n_min`,
//!   a period `N dx` at least 1.05 × the distance travelled (lead-in, record and the contacts'
//!   span), so no part of the record repeats, and at least [`MIN_HARMONICS`] bins in the band;
//!   the period yields only to the memory cap [`MAX_VALUES`] (then the record repeats, which
//!   the result states). Contact `j`, `d_j` behind the front contact, is at `x = V t − d_j` and
//!   sees `r_j = z(x)` and `ṙ_j = V z'(x)`: the delay is a phase shift `e^{−i2π n d_j}` of
//!   every harmonic and the slope the transform of `i2πn` times the spectrum, both exact (no
//!   interpolation).
//! - **Stepping.** Newmark-β with β = 1/4, γ = 1/2 (the runtime's scheme,
//!   [`ridegen_runtime::time`]), step `1/rate`, through a [`Stepper`]: for a model file the
//!   precomputed recurrence [`DenseNewmark`] (the effective stiffness inverted once, a step is
//!   a matrix–vector product, four rows at a time) with the outputs as one operator
//!   ([`DenseStepper`]); for a compiled `model!` type its fixed-size generated Newmark
//!   ([`GeneratedStepper`]). [`DynamicNewmark`] (a Cholesky solve per step) is the reference
//!   they are tested against. The state starts at rest; a lead-in (default
//!   [`DEFAULT_LEAD_IN_S`]) is simulated and discarded so that the start transient of the
//!   vehicle and of the weighting filters has decayed before the record starts.
//! - **One pass.** [`simulate_with`] is the one loop: road input, step, outputs, weighting;
//!   then the metrics; the CSV is written from the histories with ryu's shortest digits
//!   ([`crate::number`]).
//! - **Weighting and metrics.** Each acceleration output is weighted by
//!   [`ridegen_runtime::weighting::DigitalWeighting`] (which refuses a sampling rate at which
//!   its bilinear discretisation leaves the tolerance), run through the lead-in as well, then
//!   [`ridegen_runtime::metrics`] gives a_w, VDV, MTVV (1 s) and the crest factor over the
//!   record.

use nalgebra::{DMatrix, DVector};
use ridegen_model_spec::derive::NonlinearKind;
use ridegen_model_spec::spec::ParameterSet;
use ridegen_runtime::lanes;
use ridegen_runtime::metrics;
use ridegen_runtime::nonlinear;
use ridegen_runtime::road::{FftGrid, RoadProfile};
use ridegen_runtime::time::{DenseNewmark, Scheme};
use ridegen_runtime::weighting::{DigitalWeighting, Weighting};
use std::fmt;

use crate::cases::{Lines, Tracks};
use crate::interpreted::InterpretedModel;
use crate::progress::{NoProgress, Progress};
use crate::response::{OutputRequest, contact_offsets};

/// Default lead-in simulated before the record, s.
pub const DEFAULT_LEAD_IN_S: f64 = 10.0;

/// The most values (samples × series) a simulation holds in memory (1.6 GB of f64), counted
/// over everything it holds at once ([`held_values`]): the road input (elevation and slope of
/// every contact over lead-in and record), the time axis, the contacts' record, and every
/// output's raw and weighted history. The CSV is streamed a row at a time from these, so it
/// adds nothing.
pub const MAX_VALUES: f64 = 2e8;

/// The values a simulation of `outputs` outputs at `contacts` road contacts holds at once, for
/// `lead` lead-in and `record` record samples (see [`MAX_VALUES`]).
pub fn held_values(contacts: usize, outputs: usize, lead: f64, record: f64) -> f64 {
    let (c, o) = (contacts as f64, outputs as f64);
    2.0 * c * (lead + record) + record * (1.0 + c + 2.0 * o)
}

/// The fewest harmonics (FFT bins in the road's band) a realisation is given: the transform is
/// lengthened to reach it when the record alone would give fewer.
pub const MIN_HARMONICS: usize = 500;

/// Values (f64) the FFT synthesis holds per point of its transform length `N`: two half
/// spectra (`N + 2`), scratch (about `N`), two periods of output (`2N`) and the bins'
/// phasors (at most `N`). Counted against [`MAX_VALUES`] with the road input.
pub const FFT_VALUES_PER_POINT: f64 = 6.0;

/// A problem with a simulation's inputs or its numerics.
#[derive(Debug, Clone, PartialEq)]
pub enum SimulateError {
    /// A setting that must be positive and finite is not.
    NotPositive {
        /// Which.
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// The sampling rate cannot carry the weighting (the digital filter's own message).
    Rate(String),
    /// The record would be too long to hold.
    TooLong {
        /// Samples requested.
        samples: f64,
    },
    /// The road or a contact station is invalid.
    Road(String),
    /// The road's lowest spatial frequency needs a transform longer than the memory cap at
    /// this sample spacing (speed / rate).
    GridTooFine {
        /// Lowest spatial frequency, cycle/m.
        n_min: f64,
        /// Transform length needed, samples.
        required: f64,
        /// Sample spacing, m.
        spacing_m: f64,
    },
    /// At this speed the road's band reaches above the sampling's Nyquist frequency: the
    /// sampled input aliases and the stepping cannot resolve it.
    Aliased {
        /// The speed, m/s.
        speed_mps: f64,
        /// The road's highest temporal frequency `n_max · V`, Hz.
        road_hz: f64,
        /// The sampling rate, Hz.
        rate_hz: f64,
    },
    /// The effective stiffness is not positive definite.
    Integrator,
    /// An output's history or metrics are not finite: the inputs make the response overflow.
    NotFinite {
        /// The output.
        output: String,
        /// What is not finite, e.g. `inf at t = 0.25 s` or `its r.m.s. overflows`.
        detail: String,
    },
    /// A metric failed.
    Metric {
        /// The output.
        output: String,
        /// Why.
        reason: String,
    },
}

impl fmt::Display for SimulateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimulateError::NotPositive { what, value } => {
                write!(
                    f,
                    "{what} must be a positive finite number, got {}",
                    crate::number::echo(*value)
                )
            }
            SimulateError::Rate(m) => f.write_str(m),
            SimulateError::TooLong { samples } => write!(
                f,
                "the simulation would have {samples:.4e} samples (lead-in and record), more than \
                 its memory cap of {MAX_VALUES:.0e} values (1.6 GB) holds; use a shorter \
                 --duration or a lower --rate"
            ),
            SimulateError::Road(m) => f.write_str(m),
            SimulateError::GridTooFine {
                n_min,
                required,
                spacing_m,
            } => write!(
                f,
                "the road's lowest spatial frequency nmin = {n_min} cycle/m needs a transform of \
                 at least {required:.4e} samples at {spacing_m:.4e} m spacing (speed / rate), \
                 more than the memory cap of {MAX_VALUES:.0e} values holds; raise nmin, the \
                 speed or lower --rate"
            ),
            SimulateError::Aliased {
                speed_mps,
                road_hz,
                rate_hz,
            } => write!(
                f,
                "--speed: at {} km/h the road's spatial band reaches {road_hz:.4e} Hz, above the \
                 Nyquist frequency {:.4e} Hz of --rate {rate_hz} Hz: the sampled road input would \
                 alias and the response would be meaningless; lower --speed, or raise --rate above \
                 {:.4e} Hz (or lower the road's n_max)",
                crate::response::kmh_text(*speed_mps),
                rate_hz / 2.0,
                2.0 * road_hz
            ),
            SimulateError::Integrator => f.write_str(
                "Newmark set-up failed: the mass or effective stiffness matrix is not positive definite",
            ),
            SimulateError::NotFinite { output, detail } => write!(
                f,
                "the simulated '{output}' is not finite ({detail}): the parameters, road or \
                 speed make the response overflow"
            ),
            SimulateError::Metric { output, reason } => {
                write!(f, "cannot evaluate the metrics of '{output}': {reason}")
            }
        }
    }
}

impl std::error::Error for SimulateError {}

/// Newmark average acceleration (β = 1/4, γ = 1/2) on dynamic-size matrices: the scheme of
/// [`ridegen_runtime::time::Scheme`] (shared with the fixed-size
/// [`ridegen_runtime::time::Newmark`]), for models whose size is known only at run time.
#[derive(Debug, Clone)]
pub struct DynamicNewmark {
    mass: DMatrix<f64>,
    damping: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    input_stiffness: DMatrix<f64>,
    input_damping: DMatrix<f64>,
    effective: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    mass_factor: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    scheme: Scheme,
    /// Displacements q.
    pub q: DVector<f64>,
    /// Velocities q̇.
    pub v: DVector<f64>,
    /// Accelerations q̈.
    pub a: DVector<f64>,
}

impl DynamicNewmark {
    /// At rest, step `h` (s). `None` if `h` is not positive and finite or M or the effective
    /// stiffness `K + γ/(βh) C + 1/(βh²) M` is not positive definite.
    pub fn new(model: &InterpretedModel, h: f64) -> Option<Self> {
        let scheme = Scheme::new(h)?;
        let (wc, wm) = scheme.effective_weights();
        let k_eff = &model.stiffness + &model.damping * wc + &model.mass * wm;
        let n = model.mass.nrows();
        Some(DynamicNewmark {
            effective: k_eff.cholesky()?,
            mass_factor: model.mass.clone().cholesky()?,
            mass: model.mass.clone(),
            damping: model.damping.clone(),
            stiffness: model.stiffness.clone(),
            input_stiffness: model.input_stiffness.clone(),
            input_damping: model.input_damping.clone(),
            scheme,
            q: DVector::zeros(n),
            v: DVector::zeros(n),
            a: DVector::zeros(n),
        })
    }

    fn input_force(&self, r: &DVector<f64>, rd: &DVector<f64>) -> DVector<f64> {
        &self.input_stiffness * r + &self.input_damping * rd
    }

    /// Sets the state and the consistent acceleration at road input `r`, `ṙ`.
    pub fn set_state(&mut self, q: DVector<f64>, v: DVector<f64>, r: &DVector<f64>, rd: &DVector<f64>) {
        let rhs = self.input_force(r, rd) - &self.damping * &v - &self.stiffness * &q;
        self.a = self.mass_factor.solve(&rhs);
        self.q = q;
        self.v = v;
    }

    /// One step to the road input `r`, `ṙ` at the new time.
    pub fn advance(&mut self, r: &DVector<f64>, rd: &DVector<f64>) {
        let ([a0, a1, a2], [c0, c1, c2]) = (self.scheme.mass, self.scheme.damping);
        let rhs = self.input_force(r, rd)
            + &self.mass * (&self.q * a0 + &self.v * a1 + &self.a * a2)
            + &self.damping * (&self.q * c0 + &self.v * c1 + &self.a * c2);
        let q_new = self.effective.solve(&rhs);
        for i in 0..q_new.len() {
            let (a_new, v_new) = self.scheme.correct(q_new[i], self.q[i], self.v[i], self.a[i]);
            self.a[i] = a_new;
            self.v[i] = v_new;
        }
        self.q = q_new;
    }
}

/// Settings of a simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationSettings {
    /// The road spectrum.
    pub road: RoadProfile,
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Record length, s.
    pub duration_s: f64,
    /// Sampling (and stepping) rate, Hz.
    pub rate_hz: f64,
    /// Seed of the realisation's phases.
    pub seed: u64,
    /// Lead-in simulated and discarded before the record, s (≥ 0).
    pub lead_in_s: f64,
    /// The two wheel tracks of a model with contacts at both sides (`None`: one track, every
    /// contact on the same profile); [`Tracks::default_for`] is what every command runs.
    pub tracks: Option<Tracks>,
}

/// Time-domain metrics of one weighted output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeMetrics {
    /// Unweighted r.m.s.
    pub rms: f64,
    /// Weighted r.m.s. a_w.
    pub a_w: f64,
    /// Vibration dose value, unit·s^0.25 (m/s^1.75 for m/s²).
    pub vdv: f64,
    /// Maximum transient vibration value (1 s running r.m.s.); `None` for a record shorter
    /// than 1 s.
    pub mtvv: Option<f64>,
    /// Crest factor of the weighted history.
    pub crest_factor: f64,
}

/// One output's history.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputHistory {
    /// Output name.
    pub name: String,
    /// Unit.
    pub unit: &'static str,
    /// Weighting, if any.
    pub weighting: Option<Weighting>,
    /// Samples of the output.
    pub raw: Vec<f64>,
    /// Samples of the weighted output (empty without weighting).
    pub weighted: Vec<f64>,
    /// Metrics (of the weighted history, or of the raw one without weighting).
    pub metrics: TimeMetrics,
}

/// A simulation result.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// Sample times from the record start, s.
    pub time: Vec<f64>,
    /// Contact names, distances behind the front contact (m) and their elevations (m).
    pub contacts: Vec<(String, f64, Vec<f64>)>,
    /// The outputs.
    pub outputs: Vec<OutputHistory>,
    /// Harmonics used for the realisation.
    pub harmonics: usize,
    /// Whether the realisation repeats within the simulated distance.
    pub repeats: bool,
    /// Every element that can leave its linear law (a tire with `lift_off`): the fraction of
    /// the record it spent in its nonlinear state.
    pub nonlinear: Vec<NonlinearActivity>,
}

/// How much of a record an element spent outside its linear law.
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearActivity {
    /// The element (an axle, for its tire).
    pub element: String,
    /// The state (`airborne`).
    pub state: &'static str,
    /// The fraction of the record's samples in that state.
    pub fraction: f64,
}

fn positive(what: &'static str, value: f64) -> Result<f64, SimulateError> {
    if value > 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(SimulateError::NotPositive { what, value })
    }
}

/// Checks a rate against every weighting requested: the digital filter's own refusal.
pub fn check_rate(requests: &[OutputRequest], rate_hz: f64) -> Result<(), SimulateError> {
    positive("the sampling rate (Hz)", rate_hz)?;
    for w in requests.iter().filter_map(|r| r.weighting) {
        DigitalWeighting::new(w, rate_hz).map_err(|e| SimulateError::Rate(e.to_string()))?;
    }
    Ok(())
}

/// A seeded road realisation sampled at every contact for the record and its lead-in: what a
/// simulation needs from the road. It depends on the road, the speed, the duration, the rate,
/// the seed and the contact stations only, so simulations of several parameter sets (or
/// outputs) on one road can share it ([`simulate_on`]).
#[derive(Debug, Clone, PartialEq)]
pub struct RoadInput {
    /// Contact names and distances behind the front contact, m.
    pub contacts: Vec<(String, f64)>,
    /// Per contact: elevation at each sample, m.
    elevation: Vec<Vec<f64>>,
    /// Per contact: elevation rate dz/dt at each sample (speed × slope for a road travelled),
    /// m/s.
    velocity: Vec<Vec<f64>>,
    /// Lead-in samples.
    lead: usize,
    /// Record samples.
    record: usize,
    /// Rate, Hz.
    rate_hz: f64,
    /// Harmonics of the realisation.
    pub harmonics: usize,
    /// Whether the realisation repeats within the simulated distance.
    pub repeats: bool,
}

impl RoadInput {
    /// The first `samples` of the histories as lead-in (simulated, not reported; at least one
    /// sample stays in the record), as a synthesised input's.
    pub fn with_lead_in(mut self, samples: usize) -> Self {
        let moved = samples.min(self.record.saturating_sub(1));
        self.lead += moved;
        self.record -= moved;
        self
    }

    /// A road input given as histories sampled at `rate_hz`: per contact (in the model's
    /// contact order, `contacts` naming them with their distance behind the front contact), its
    /// elevation `r` (m) and elevation rate `ṙ` (m/s) at every sample; the whole record is
    /// reported (no lead-in). This is how a measured or externally generated input (a Python
    /// array, an FMU's inputs) enters the one time-domain loop.
    ///
    /// Errors: a rate that is not positive and finite, a count of series other than the
    /// contacts', series of unequal or zero length, a value that is not finite, or more samples
    /// than the memory cap.
    pub fn from_histories(
        contacts: Vec<(String, f64)>,
        elevation: Vec<Vec<f64>>,
        velocity: Vec<Vec<f64>>,
        rate_hz: f64,
    ) -> Result<Self, SimulateError> {
        let rate = positive("the sampling rate (Hz)", rate_hz)?;
        let n = contacts.len();
        if elevation.len() != n || velocity.len() != n {
            return Err(SimulateError::Road(format!(
                "{} elevation and {} rate series given for {n} contacts",
                elevation.len(),
                velocity.len()
            )));
        }
        let record = elevation.first().map_or(0, Vec::len);
        if record == 0 {
            return Err(SimulateError::Road("the road input has no samples".into()));
        }
        if (record as f64) * (2 * n + 1) as f64 > MAX_VALUES {
            return Err(SimulateError::TooLong {
                samples: record as f64,
            });
        }
        for (kind, series) in [("elevation", &elevation), ("rate", &velocity)] {
            for ((name, _), s) in contacts.iter().zip(series.iter()) {
                if s.len() != record {
                    return Err(SimulateError::Road(format!(
                        "the {kind} series of contact `{name}` has {} samples, the first {record}",
                        s.len()
                    )));
                }
                if let Some(i) = s.iter().position(|x| !x.is_finite()) {
                    return Err(SimulateError::Road(format!(
                        "the {kind} series of contact `{name}` is {} at sample {i}",
                        s[i]
                    )));
                }
            }
        }
        Ok(RoadInput {
            contacts,
            elevation,
            velocity,
            lead: 0,
            record,
            rate_hz: rate,
            harmonics: 0,
            repeats: false,
        })
    }

    /// The sampling rate, Hz.
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// Per contact: the elevation at each sample (lead-in first), m.
    pub fn elevation(&self) -> &[Vec<f64>] {
        &self.elevation
    }

    /// Per contact: the elevation rate at each sample (lead-in first), m/s.
    pub fn elevation_rate(&self) -> &[Vec<f64>] {
        &self.velocity
    }

    /// Lead-in samples (simulated, not reported).
    pub fn lead_len(&self) -> usize {
        self.lead
    }

    /// Samples in the record (after the lead-in).
    pub fn record_len(&self) -> usize {
        self.record
    }
}

/// Synthesises the road input of a simulation (validating the settings).
pub fn road_input(
    model: &InterpretedModel,
    params: &ParameterSet,
    settings: &SimulationSettings,
) -> Result<RoadInput, SimulateError> {
    let v = positive("the speed (m/s)", settings.speed_mps)?;
    let duration = positive("the duration (s)", settings.duration_s)?;
    let rate = positive("the sampling rate (Hz)", settings.rate_hz)?;
    if !(settings.lead_in_s >= 0.0 && settings.lead_in_s.is_finite()) {
        return Err(SimulateError::NotPositive {
            what: "the lead-in (s)",
            value: settings.lead_in_s,
        });
    }
    settings
        .road
        .validate()
        .map_err(|e| SimulateError::Road(e.to_string()))?;
    // The sampled input must resolve the road's band at this speed (the realisation is exact
    // at the samples, but above the Nyquist frequency it aliases).
    let road_hz = settings.road.n_max * v;
    if road_hz > rate / 2.0 {
        return Err(SimulateError::Aliased {
            speed_mps: v,
            road_hz,
            rate_hz: rate,
        });
    }
    let lead = (settings.lead_in_s * rate).round();
    let record = (duration * rate).round().max(1.0);
    // Memory: the contacts' elevations and slopes; the outputs are checked in `simulate_on`.
    let per_sample = (2 * model.input_stiffness.ncols() + 1) as f64;
    if (lead + record) * per_sample > MAX_VALUES {
        return Err(SimulateError::TooLong {
            samples: lead + record,
        });
    }
    let (lead, record) = (lead as usize, record as usize);
    let total = lead + record;
    let dt = 1.0 / rate;
    let contacts =
        contact_offsets(&model.derivation.model, params).map_err(|e| SimulateError::Road(e.to_string()))?;
    // The span of the contacts (the front one at 0; a contact may be ahead of it).
    let (behind, ahead) = contacts
        .iter()
        .fold((0.0, 0.0), |(b, a): (f64, f64), c| (b.max(c.1), a.min(c.1)));
    let dx = v * dt;
    let distance = dx * total as f64 + (behind - ahead);
    let grid = road_grid(&settings.road, dx, distance, total as f64, per_sample)?;
    if let Some(t) = &settings.tracks {
        t.check_road(settings.road.waviness)
            .map_err(SimulateError::Road)?;
    }
    let lines =
        Lines::new(&model.derivation.model, params, settings.tracks.as_ref()).map_err(SimulateError::Road)?;
    let road_err = |e: ridegen_runtime::road::RoadError| SimulateError::Road(e.to_string());
    let realisations =
        crate::two_track::line_realisations(&settings.road, grid, &lines, settings.seed).map_err(road_err)?;
    let harmonics = realisations.harmonics;
    let repeats = grid.period_m() < distance;
    let mut synthesisers: Vec<_> = realisations.lines.iter().map(|r| r.synthesiser()).collect();
    let (elevation, velocity): (Vec<Vec<f64>>, Vec<Vec<f64>>) = contacts
        .iter()
        .zip(&lines.contact_line)
        .map(|((_, d), &line)| {
            let (z, mut slope) = synthesisers[line].sample(-d, total);
            slope.iter_mut().for_each(|s| *s *= v);
            (z, slope)
        })
        .unzip();
    Ok(RoadInput {
        contacts,
        elevation,
        velocity,
        lead,
        record,
        rate_hz: rate,
        harmonics,
        repeats,
    })
}

/// The FFT grid of a road input: sample spacing `dx` (m, `V/rate`) and the shortest fast
/// transform length that (a) keeps the bins within the band, `Δn = 1/(N dx) ≤ n_min` (required),
/// (b) makes the period `N dx` at least 1.05 × the `distance` travelled (lead-in, record and
/// wheelbase), so no part of the record repeats, and (c) gives at least [`MIN_HARMONICS`] bins
/// in the band. (b) and (c) yield to memory: the transform's working set
/// ([`FFT_VALUES_PER_POINT`] per point) and the road input (`samples × per_sample` values) must
/// fit in [`MAX_VALUES`]; a shorter period then repeats, which the result states.
fn road_grid(
    road: &RoadProfile,
    dx: f64,
    distance: f64,
    samples: f64,
    per_sample: f64,
) -> Result<FftGrid, SimulateError> {
    let budget = (MAX_VALUES - samples * per_sample) / FFT_VALUES_PER_POINT;
    let too_long = || SimulateError::TooLong { samples };
    let longest = FftGrid::fast_len_at_most(budget.max(0.0) as usize).ok_or_else(too_long)?;
    let required = (1.0 / (road.n_min * dx)).ceil();
    let wanted = (1.05 * distance / dx)
        .max(MIN_HARMONICS as f64 / ((road.n_max - road.n_min) * dx))
        .ceil();
    let len = if required > longest as f64 {
        return Err(SimulateError::GridTooFine {
            n_min: road.n_min,
            required,
            spacing_m: dx,
        });
    } else if wanted.max(required) > longest as f64 {
        longest
    } else {
        // Both are at most `longest` here, so the conversions are exact.
        FftGrid::fast_len(wanted.max(required) as usize)
            .filter(|&n| n <= longest)
            .unwrap_or(longest)
    };
    FftGrid::new(dx, len).map_err(|e| SimulateError::Road(e.to_string()))
}

/// Runs a simulation of the requested outputs; `progress` counts the time steps.
pub fn simulate(
    model: &InterpretedModel,
    params: &ParameterSet,
    requests: &[OutputRequest],
    settings: &SimulationSettings,
    progress: &dyn Progress,
) -> Result<Simulation, SimulateError> {
    // The order of the checks is the order users read the errors in: inputs, then the rate.
    positive("the speed (m/s)", settings.speed_mps)?;
    let duration = positive("the duration (s)", settings.duration_s)?;
    check_rate(requests, settings.rate_hz)?;
    // Memory, before any work: everything the run will hold.
    let rate = settings.rate_hz;
    let lead = (settings.lead_in_s.max(0.0) * rate).round();
    let record = (duration * rate).round().max(1.0);
    if held_values(model.input_stiffness.ncols(), requests.len(), lead, record) > MAX_VALUES {
        return Err(SimulateError::TooLong {
            samples: lead + record,
        });
    }
    let road = road_input(model, params, settings)?;
    simulate_on_with(model, requests, &road, progress)
}

/// A model in the time domain at one parameter set and step: what a simulation steps. Two
/// implement it — [`DenseStepper`] (any model file: the precomputed recurrence
/// [`DenseNewmark`]) and [`GeneratedStepper`] (a compile-time `model!` type: the runtime's
/// fixed-size [`ridegen_runtime::time::Newmark`] with the generated sparse operators) — so
/// that [`simulate_with`], the road, the weighting, the metrics and the CSV are one path for
/// both.
pub trait Stepper {
    /// Road inputs R (the input `u = [r | ṙ]` has 2R values).
    fn inputs(&self) -> usize;
    /// Tracked outputs.
    fn outputs(&self) -> usize;
    /// At rest, with the acceleration consistent with the input `u`.
    fn start(&mut self, u: &[f64]);
    /// One step to the input `u` at the new time.
    fn advance(&mut self, u: &[f64]);
    /// The tracked outputs at the current state and input `u`, into `y`.
    fn output(&mut self, u: &[f64], y: &mut [f64]);
    /// Elements that can leave their linear law (tires with `lift_off`); none for a linear
    /// stepper.
    fn nonlinear_elements(&self) -> usize {
        0
    }
    /// Element `i`'s name and the name of its nonlinear state.
    fn nonlinear_name(&self, _i: usize) -> (&str, &'static str) {
        ("", "")
    }
    /// Whether element `i` is in its nonlinear state now.
    fn nonlinear_state(&self, _i: usize) -> bool {
        false
    }
}

/// [`Stepper`] of any model: [`DenseNewmark`] and the tracked outputs as one operator over
/// `[q | q̇ | q̈ | r | ṙ]`, stored column by column in four-output vectors
/// ([`lanes::add_columns`]: every output updated four at a time per state or input value).
///
/// Nonlinear elements (lift-off tires, asymmetric dampers, stops) make the stepping nonlinear
/// ([`Corrections`]); without them it is
/// the linear recurrence alone.
#[derive(Debug, Clone)]
pub struct DenseStepper {
    newmark: DenseNewmark,
    rows: Vec<lanes::F64x4>,
    state_input: Vec<f64>,
    y4: Vec<lanes::F64x4>,
    outputs: usize,
    corrections: Option<Corrections>,
    /// Per tracked output: the elements whose corrections add to it, with their coefficients
    /// ([`output_corrections`]).
    corrected_outputs: Vec<Vec<(usize, f64)>>,
}

/// The time-domain elements' corrections `λ_e` that add to output `output` of `model`, with
/// their coefficients: a lift-off tire's to its own dynamic force (coefficient 1), and every
/// element whose force reaches a joint's eliminated coordinates to that joint's force
/// ([`ridegen_model_spec::derive::JointForce::corrections`]). Empty for a linear output.
pub fn output_corrections(model: &InterpretedModel, output: usize) -> Vec<(usize, f64)> {
    use ridegen_model_spec::spec::OutputKind;
    let d = model.derivation;
    match d.model.outputs.get(output).map(|o| &o.kind) {
        Some(OutputKind::DynamicTireForce(a)) => d
            .nonlinear
            .iter()
            .position(|e| e.kind == NonlinearKind::LiftOff(*a))
            .map(|e| (e, 1.0))
            .into_iter()
            .collect(),
        Some(OutputKind::JointForce(j, c)) => d
            .joint_forces
            .iter()
            .zip(&model.numeric.joint_force_corrections)
            .find(|(f, _)| f.joint == *j && f.component == *c)
            .map(|(_, gains)| {
                gains
                    .iter()
                    .enumerate()
                    .filter(|(_, g)| **g != 0.0)
                    .map(|(e, g)| (e, *g))
                    .collect()
            })
            .unwrap_or_default(),
        _ => Vec::new(),
    }
}

/// The time domain's piecewise-linear elements ([`ridegen_runtime::nonlinear`]: tires that
/// leave the road, asymmetric or tabulated dampers, travel stops) in the dense stepping: their
/// rows over q, the step's `w = K_eff⁻¹ F` and `S`, and the active-set state. The laws and the
/// solve are the runtime's, shared with the generated stepping.
#[derive(Debug, Clone)]
pub struct Corrections {
    names: Vec<(String, &'static str)>,
    elements: Vec<nonlinear::Element>,
    /// `R` per element, its nonzero `(coordinate, coefficient)`s.
    reading: Vec<Vec<(usize, f64)>>,
    /// `K_eff⁻¹ F` per element.
    w: Vec<Vec<f64>>,
    /// `S`, m × m row-major.
    s: Vec<f64>,
    segments: Vec<usize>,
    lambda: Vec<f64>,
    y: Vec<f64>,
    y_lin: Vec<f64>,
    system: Vec<f64>,
    rhs: Vec<f64>,
    active: Vec<usize>,
    slope: Vec<f64>,
    /// The linear prediction `q⁺`, flat.
    predicted: Vec<f64>,
    scheme: Scheme,
    n: usize,
    r: usize,
}

/// The runtime's element of an evaluated one, with its offset `y₀`; `None` if its law is not
/// one (`check` refuses such values before).
pub fn element(
    num: &ridegen_model_spec::derive::NumericNonlinear,
    offset: f64,
) -> Option<nonlinear::Element> {
    Some(nonlinear::Element {
        gain_x: num.gain_x,
        gain_v: num.gain_v,
        offset,
        input: num.input,
        law: nonlinear::Law::new(&num.points, num.below, num.above)?,
        state_above: num.state_above,
        threshold: num.threshold,
    })
}

impl Corrections {
    /// The elements of `model` at step `h`; `None` if it has none. `Err` if the static
    /// equilibrium (a lift-off tire's load), a law, or the effective stiffness cannot be had.
    fn new(model: &InterpretedModel, h: f64) -> Result<Option<Corrections>, ()> {
        let d = model.derivation;
        if d.nonlinear.is_empty() {
            return Ok(None);
        }
        let scheme = Scheme::new(h).ok_or(())?;
        let (wc, wm) = scheme.effective_weights();
        let effective = (&model.stiffness + &model.damping * wc + &model.mass * wm)
            .cholesky()
            .ok_or(())?;
        let needs_statics = d
            .nonlinear
            .iter()
            .any(|e| matches!(e.kind, NonlinearKind::LiftOff(_)));
        let statics = match needs_statics {
            true => Some(model.static_equilibrium().map_err(|_| ())?),
            false => None,
        };
        let m = d.nonlinear.len();
        let mut c = Corrections {
            names: Vec::with_capacity(m),
            elements: Vec::with_capacity(m),
            reading: Vec::with_capacity(m),
            w: Vec::with_capacity(m),
            s: vec![0.0; m * m],
            segments: vec![0; m],
            lambda: vec![0.0; m],
            y: vec![0.0; m],
            y_lin: vec![0.0; m],
            system: vec![0.0; m * m],
            rhs: vec![0.0; m],
            active: vec![0; m],
            slope: vec![0.0; m],
            predicted: vec![0.0; model.mass.nrows()],
            scheme,
            n: model.mass.nrows(),
            r: model.input_stiffness.ncols(),
        };
        for (e, num) in d.nonlinear.iter().zip(&model.numeric.nonlinear) {
            let offset = match (e.kind, &statics) {
                (NonlinearKind::LiftOff(a), Some(st)) => st.contact_loads[a].1,
                _ => 0.0,
            };
            c.elements.push(element(num, offset).ok_or(())?);
            c.names.push((e.name.clone(), e.kind.state()));
            c.reading.push(
                num.reading
                    .iter()
                    .copied()
                    .enumerate()
                    .filter(|(_, x)| *x != 0.0)
                    .collect(),
            );
            let w = effective.solve(&DVector::from_column_slice(&num.force));
            c.w.push(w.iter().copied().collect());
        }
        for i in 0..m {
            let gain = c.elements[i].step_gain(&scheme);
            for j in 0..m {
                c.s[i * m + j] = gain * c.reading[i].iter().map(|&(k, x)| x * c.w[j][k]).sum::<f64>();
            }
        }
        Ok(Some(c))
    }

    /// At rest at the input `u`: every element's segment and correction there.
    fn start(&mut self, u: &[f64]) {
        for (i, e) in self.elements.iter().enumerate() {
            let y = e.value(0.0, 0.0, &u[..self.r], &u[self.r..]);
            self.y[i] = y;
            self.segments[i] = e.law.segment(y);
            self.lambda[i] = e.law.eval(y);
        }
    }

    /// Adjusts the linear prediction `next` (q⁺, four rows per vector) of the step from
    /// `state = [q | q̇ | q̈]` to the input `u = [r | ṙ]`.
    fn adjust(&mut self, state: &[f64], u: &[f64], next: &mut [lanes::F64x4]) {
        let n = self.n;
        let (q, v, a) = (&state[..n], &state[n..2 * n], &state[2 * n..3 * n]);
        for (k, p) in self.predicted.iter_mut().enumerate() {
            *p = next[k / lanes::LANES].0[k % lanes::LANES];
        }
        for (i, e) in self.elements.iter().enumerate() {
            // A reading row touches a few coordinates (a deflection, an axle): its nonzeros.
            let (mut rq, mut rv, mut ra, mut rp) = (0.0, 0.0, 0.0, 0.0);
            for &(k, c) in &self.reading[i] {
                rq += c * q[k];
                rv += c * v[k];
                ra += c * a[k];
                rp += c * self.predicted[k];
            }
            let readings = nonlinear::Readings {
                q: rq,
                v: rv,
                a: ra,
                predicted: rp,
            };
            self.y_lin[i] = e.predicted(&self.scheme, &readings, &u[..self.r], &u[self.r..]);
        }
        // A singular system or unsettled segments leave the last iterate: the step stands as
        // the best available (the laws are monotone, so this does not arise in practice).
        let _settled = nonlinear::solve(
            &self.elements,
            &self.s,
            &self.y_lin,
            &mut self.segments,
            &mut self.lambda,
            &mut self.y,
            nonlinear::Workspace {
                system: &mut self.system,
                rhs: &mut self.rhs,
                active: &mut self.active,
                slope: &mut self.slope,
            },
        );
        for (w, &l) in self.w.iter().zip(&self.lambda) {
            if l != 0.0 {
                for (i, w) in w.iter().enumerate() {
                    next[i / lanes::LANES].0[i % lanes::LANES] += l * w;
                }
            }
        }
    }
}

impl DenseStepper {
    /// The stepper of `model` at step `h` (s) tracking the model outputs `outputs` (indices).
    /// `None` if the step is not positive and finite, an index is out of range, or M or the
    /// effective stiffness is not positive definite.
    pub fn new(model: &InterpretedModel, outputs: &[usize], h: f64) -> Option<Self> {
        let newmark = DenseNewmark::new(
            &model.mass,
            &model.damping,
            &model.stiffness,
            &model.input_stiffness,
            &model.input_damping,
            h,
        )?;
        let rows: Vec<_> = outputs
            .iter()
            .map(|&o| model.numeric.outputs.get(o))
            .collect::<Option<_>>()?;
        let width = 3 * newmark.dof() + 2 * newmark.inputs();
        let coefficient = |k: usize, c: usize| {
            let o = rows[k];
            [
                &o.displacement,
                &o.velocity,
                &o.acceleration,
                &o.road,
                &o.road_rate,
            ]
            .into_iter()
            .flatten()
            .nth(c)
            .copied()
            .unwrap_or(0.0)
        };
        let vectors = outputs.len().div_ceil(lanes::LANES);
        let mut ops = vec![lanes::F64x4::ZERO; width * vectors];
        lanes::fill_columns(outputs.len(), width, coefficient, &mut ops);
        let corrections = Corrections::new(model, h).ok()?;
        let corrected_outputs = outputs
            .iter()
            .map(|&o| match corrections {
                Some(_) => output_corrections(model, o),
                None => Vec::new(),
            })
            .collect();
        Some(DenseStepper {
            newmark,
            rows: ops,
            state_input: vec![0.0; width],
            y4: vec![lanes::F64x4::ZERO; vectors],
            outputs: outputs.len(),
            corrections,
            corrected_outputs,
        })
    }
}

impl DenseStepper {
    /// The state `[q | q̇ | q̈]` of the recurrence.
    pub fn state(&self) -> &[f64] {
        self.newmark.state()
    }

    /// Sets the state `[q | q̇ | q̈]` to step on from ([`DenseNewmark::set_state`]): what a
    /// co-simulation step needs to be taken again when its input changes.
    ///
    /// # Panics
    /// If `s` is not 3N long.
    pub fn set_state(&mut self, s: &[f64]) {
        self.newmark.set_state(s);
    }
}

impl Stepper for DenseStepper {
    fn inputs(&self) -> usize {
        self.newmark.inputs()
    }
    fn outputs(&self) -> usize {
        self.outputs
    }
    fn start(&mut self, u: &[f64]) {
        self.newmark.start(u);
        if let Some(c) = &mut self.corrections {
            c.start(u);
        }
    }
    fn advance(&mut self, u: &[f64]) {
        match &mut self.corrections {
            None => self.newmark.advance(u),
            Some(c) => self
                .newmark
                .advance_with(u, |state, next| c.adjust(state, u, next)),
        }
    }
    fn output(&mut self, u: &[f64], y: &mut [f64]) {
        let s = self.newmark.state();
        self.state_input[..s.len()].copy_from_slice(s);
        self.state_input[s.len()..].copy_from_slice(u);
        self.y4.fill(lanes::F64x4::ZERO);
        lanes::add_columns_fastest(&self.rows, &self.state_input, &mut self.y4);
        for (k, y) in y.iter_mut().enumerate().take(self.outputs) {
            *y = self.y4[k / lanes::LANES].0[k % lanes::LANES];
        }
        // A lift-off tire's dynamic force is the linear one plus its correction (airborne:
        // minus its static load, no force at all); a joint's force gains the corrections of
        // the elements whose forces reach its multiplier.
        if let Some(c) = &self.corrections {
            for (y, gains) in y.iter_mut().zip(&self.corrected_outputs) {
                for &(e, g) in gains {
                    *y += g * c.lambda[e];
                }
            }
        }
    }
    fn nonlinear_elements(&self) -> usize {
        self.corrections.as_ref().map_or(0, |c| c.elements.len())
    }
    fn nonlinear_name(&self, i: usize) -> (&str, &'static str) {
        self.corrections
            .as_ref()
            .map_or(("", ""), |c| (c.names[i].0.as_str(), c.names[i].1))
    }
    fn nonlinear_state(&self, i: usize) -> bool {
        self.corrections
            .as_ref()
            .is_some_and(|c| c.elements[i].in_state(c.y[i]))
    }
}

/// [`Stepper`] of a compile-time generated model (`ridegen::model!`): the runtime's
/// fixed-size Newmark with the model's own (structure-specialised) operators and output rows,
/// and its `E` nonlinear elements ([`ridegen_runtime::Nonlinear`], generated; the active-set
/// step of [`ridegen_runtime::nonlinear::Fixed`], on the stack). `E` is the model type's
/// `NONLINEAR` length (0, the default, for a linear model).
pub struct GeneratedStepper<
    T: ridegen_runtime::Nonlinear<N, R, O, E>,
    const N: usize,
    const R: usize,
    const O: usize,
    const E: usize = 0,
> {
    newmark: ridegen_runtime::time::Newmark<T, N, R, O>,
    maps: ridegen_runtime::OutputMaps<N, R, O>,
    corrections: nonlinear::Fixed<N, E>,
    tracked: Vec<usize>,
    /// Per tracked output, the elements whose corrections add to it, with their
    /// coefficients ([`ridegen_runtime::Nonlinear::output_corrections`]).
    corrected: Vec<Vec<(usize, f64)>>,
}

impl<
    T: ridegen_runtime::Nonlinear<N, R, O, E>,
    const N: usize,
    const R: usize,
    const O: usize,
    const E: usize,
> GeneratedStepper<T, N, R, O, E>
{
    /// The stepper of `T` at `params` and step `h` (s), tracking the outputs `outputs`
    /// (indices); `None` as [`DenseStepper::new`].
    pub fn new(params: &T::Params, outputs: &[usize], h: f64) -> Option<Self> {
        if outputs.iter().any(|&o| o >= O) {
            return None;
        }
        let newmark = ridegen_runtime::time::Newmark::<T, N, R, O>::new(&T::matrices(params), h)?;
        let elements = T::nonlinear_elements(params)?;
        let corrections = nonlinear::Fixed::new(elements, newmark.scheme(), |f| newmark.effective_solve(f));
        let gains = T::output_corrections(params);
        let corrected = outputs
            .iter()
            .map(|&o| {
                (0..E)
                    .filter(|&e| gains[(o, e)] != 0.0)
                    .map(|e| (e, gains[(o, e)]))
                    .collect()
            })
            .collect();
        Some(GeneratedStepper {
            newmark,
            maps: T::output_maps(params),
            corrections,
            tracked: outputs.to_vec(),
            corrected,
        })
    }

    fn split(u: &[f64]) -> ([f64; R], [f64; R]) {
        (core::array::from_fn(|j| u[j]), core::array::from_fn(|j| u[R + j]))
    }
}

impl<
    T: ridegen_runtime::Nonlinear<N, R, O, E>,
    const N: usize,
    const R: usize,
    const O: usize,
    const E: usize,
> Stepper for GeneratedStepper<T, N, R, O, E>
{
    fn inputs(&self) -> usize {
        R
    }
    fn outputs(&self) -> usize {
        self.tracked.len()
    }
    fn start(&mut self, u: &[f64]) {
        let (r, rd) = Self::split(u);
        self.newmark
            .set_state(nalgebra::SVector::zeros(), nalgebra::SVector::zeros(), &r, &rd);
        self.corrections.start(&r, &rd);
    }
    fn advance(&mut self, u: &[f64]) {
        let (r, rd) = Self::split(u);
        if E == 0 {
            self.newmark.advance(&r, &rd);
        } else {
            let c = &mut self.corrections;
            self.newmark
                .advance_with(&r, &rd, |q, v, a, next| c.adjust((q, v, a), &r, &rd, next));
        }
    }
    fn output(&mut self, u: &[f64], y: &mut [f64]) {
        let (r, rd) = Self::split(u);
        for ((y, &o), e) in y.iter_mut().zip(&self.tracked).zip(&self.corrected) {
            *y = self.newmark.output(&self.maps, o, &r, &rd);
            for &(e, g) in e {
                *y += g * self.corrections.lambda[e];
            }
        }
    }
    fn nonlinear_elements(&self) -> usize {
        E
    }
    fn nonlinear_name(&self, i: usize) -> (&str, &'static str) {
        T::NONLINEAR[i]
    }
    fn nonlinear_state(&self, i: usize) -> bool {
        self.corrections.elements()[i].in_state(self.corrections.y[i])
    }
}

/// What a simulation reports of each output it steps.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputInfo {
    /// Name.
    pub name: String,
    /// Unit.
    pub unit: &'static str,
    /// ISO 2631-1 weighting, if any.
    pub weighting: Option<Weighting>,
}

/// Runs a simulation of the requested outputs on a synthesised road input (whose contacts
/// must be the model's), on the model file's [`DenseStepper`].
pub fn simulate_on(
    model: &InterpretedModel,
    requests: &[OutputRequest],
    road: &RoadInput,
) -> Result<Simulation, SimulateError> {
    simulate_on_with(model, requests, road, &NoProgress)
}

/// [`simulate_on`], with `progress` counting the time steps.
pub fn simulate_on_with(
    model: &InterpretedModel,
    requests: &[OutputRequest],
    road: &RoadInput,
    progress: &dyn Progress,
) -> Result<Simulation, SimulateError> {
    check_rate(requests, road.rate_hz)?;
    let indices: Vec<usize> = requests.iter().map(|r| r.index).collect();
    let mut stepper =
        DenseStepper::new(model, &indices, 1.0 / road.rate_hz).ok_or(SimulateError::Integrator)?;
    let info: Vec<OutputInfo> = requests
        .iter()
        .map(|r| {
            let map = &model.derivation.outputs[r.index];
            OutputInfo {
                name: map.name.clone(),
                unit: map.unit,
                weighting: r.weighting,
            }
        })
        .collect();
    simulate_with(&mut stepper, &info, road, progress)
}

/// Runs a simulation on any [`Stepper`] tracking the outputs `info` describes (in its order)
/// on a synthesised road input: the one time-domain loop (road input, stepping, digital
/// weighting, metrics); `progress` counts the time steps (lead-in and record).
pub fn simulate_with<S: Stepper>(
    stepper: &mut S,
    info: &[OutputInfo],
    road: &RoadInput,
    progress: &dyn Progress,
) -> Result<Simulation, SimulateError> {
    let rate = road.rate_hz;
    positive("the sampling rate (Hz)", rate)?;
    let r_count = road.contacts.len();
    if r_count != stepper.inputs() {
        return Err(SimulateError::Road(format!(
            "the road input has {r_count} contacts, the model {}",
            stepper.inputs()
        )));
    }
    if info.len() != stepper.outputs() {
        return Err(SimulateError::Road(format!(
            "{} outputs described for a stepper tracking {}",
            info.len(),
            stepper.outputs()
        )));
    }
    let (lead, record) = (road.lead, road.record);
    let total = lead + record;
    if held_values(r_count, info.len(), lead as f64, record as f64) > MAX_VALUES {
        return Err(SimulateError::TooLong {
            samples: total as f64,
        });
    }
    let dt = 1.0 / rate;
    let (elev, velocity) = (&road.elevation, &road.velocity);
    let (harmonics, repeats) = (road.harmonics, road.repeats);
    let mut filters: Vec<Option<DigitalWeighting>> = info
        .iter()
        .map(|r| r.weighting.map(|w| DigitalWeighting::new(w, rate)))
        .map(|f| f.transpose().map_err(|e| SimulateError::Rate(e.to_string())))
        .collect::<Result<_, _>>()?;
    let no = info.len();
    let mut y = vec![0.0; no];
    let mut raw = vec![Vec::with_capacity(record); no];
    let mut weighted = vec![Vec::with_capacity(record); no];
    let mut u = vec![0.0; 2 * r_count];
    let mut in_state = vec![0usize; stepper.nonlinear_elements()];
    // Progress in chunks: one call per 65 536 steps keeps it off the stepping's cost.
    const CHUNK: usize = 1 << 16;
    progress.start("time steps", total as u64, 0);
    for i in 0..total {
        if i % CHUNK == CHUNK - 1 {
            progress.advance(CHUNK as u64);
        }
        for j in 0..r_count {
            u[j] = elev[j][i];
            u[r_count + j] = velocity[j][i];
        }
        if i == 0 {
            stepper.start(&u);
        } else {
            stepper.advance(&u);
        }
        stepper.output(&u, &mut y);
        if i >= lead {
            for (e, count) in in_state.iter_mut().enumerate() {
                *count += usize::from(stepper.nonlinear_state(e));
            }
        }
        for (k, &y) in y.iter().enumerate() {
            let yw = filters[k].as_mut().map(|f| f.process(y));
            if i >= lead {
                raw[k].push(y);
                if let Some(yw) = yw {
                    weighted[k].push(yw);
                }
            }
        }
    }
    progress.advance((total % CHUNK) as u64);
    progress.finish();
    let mut outputs = Vec::with_capacity(no);
    for (k, map) in info.iter().enumerate() {
        let err = |e: metrics::MetricError| SimulateError::Metric {
            output: map.name.clone(),
            reason: e.to_string(),
        };
        for history in [&raw[k], &weighted[k]] {
            if let Some(i) = history.iter().position(|y| !y.is_finite()) {
                return Err(SimulateError::NotFinite {
                    output: map.name.clone(),
                    detail: format!("{} at t = {} s", history[i], i as f64 / rate),
                });
            }
        }
        let series = if map.weighting.is_some() {
            &weighted[k]
        } else {
            &raw[k]
        };
        let a_w = metrics::rms(series).map_err(err)?;
        let m = TimeMetrics {
            rms: metrics::rms(&raw[k]).map_err(err)?,
            a_w,
            vdv: metrics::vdv(series, rate).map_err(err)?,
            mtvv: metrics::mtvv(series, rate).ok(),
            crest_factor: if a_w > 0.0 {
                metrics::crest_factor(series).map_err(err)?
            } else {
                0.0
            },
        };
        let finite = [m.rms, m.a_w, m.vdv, m.crest_factor, m.mtvv.unwrap_or(0.0)]
            .iter()
            .all(|v| v.is_finite());
        if !finite {
            let peak = series.iter().fold(0.0_f64, |p, y| p.max(y.abs()));
            return Err(SimulateError::NotFinite {
                output: map.name.clone(),
                detail: format!(
                    "its metrics overflow: the history reaches {peak:.3e} {}",
                    map.unit
                ),
            });
        }
        outputs.push(OutputHistory {
            name: map.name.clone(),
            unit: map.unit,
            weighting: map.weighting,
            raw: std::mem::take(&mut raw[k]),
            weighted: std::mem::take(&mut weighted[k]),
            metrics: m,
        });
    }
    let nonlinear = in_state
        .iter()
        .enumerate()
        .map(|(e, &count)| {
            let (element, state) = stepper.nonlinear_name(e);
            NonlinearActivity {
                element: element.to_string(),
                state,
                fraction: count as f64 / record as f64,
            }
        })
        .collect();
    Ok(Simulation {
        nonlinear,
        time: (0..record).map(|i| i as f64 * dt).collect(),
        contacts: road
            .contacts
            .iter()
            .zip(elev)
            .map(|((name, d), z)| (name.clone(), *d, z[lead..].to_vec()))
            .collect(),
        outputs,
        harmonics,
        repeats,
    })
}

/// The file format of a simulation's time histories, chosen by the `--out` file's extension:
/// `.npy` (any case) is NumPy's, anything else CSV, the default.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HistoryFormat {
    /// [`write_csv`].
    Csv,
    /// [`write_npy`].
    Npy,
}

impl HistoryFormat {
    /// The format of a file named `path`.
    pub fn of(path: &std::path::Path) -> HistoryFormat {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("npy") => HistoryFormat::Npy,
            _ => HistoryFormat::Csv,
        }
    }

    /// Writes `sim` in this format.
    pub fn write<W: std::io::Write>(self, sim: &Simulation, out: W) -> std::io::Result<()> {
        match self {
            HistoryFormat::Csv => write_csv(sim, out),
            HistoryFormat::Npy => write_npy(sim, out),
        }
    }
}

/// The record's columns, in order: `time_s`, each contact's elevation `r_<contact>_m`, then
/// each output `<name>_<unit>` and, if weighted, `<name>_<W>_<unit>` (`m/s^2` as `m_s2`, `/` as
/// `_per_`, `N*m` as `N_m`): the CSV's header and the `.npy` file's field names.
pub fn column_names(sim: &Simulation) -> Vec<String> {
    let unit = |u: &str| {
        u.replace("/s^2", "_s2")
            .replace('/', "_per_")
            .replace('^', "")
            .replace('*', "_")
    };
    let mut names = vec!["time_s".to_string()];
    names.extend(sim.contacts.iter().map(|(name, _, _)| format!("r_{name}_m")));
    for o in &sim.outputs {
        names.push(format!("{}_{}", o.name, unit(o.unit)));
        if let Some(w) = o.weighting {
            names.push(format!("{}_{}_{}", o.name, w.name(), unit(o.unit)));
        }
    }
    names
}

/// The record's values of row `i`, in [`column_names`] order, appended to `row`.
fn row_values(sim: &Simulation, i: usize, row: &mut Vec<f64>) {
    row.push(sim.time[i]);
    row.extend(sim.contacts.iter().map(|(_, _, z)| z[i]));
    for o in &sim.outputs {
        row.push(o.raw[i]);
        if o.weighting.is_some() {
            row.push(o.weighted[i]);
        }
    }
}

/// Writes the simulation as a NumPy `.npy` file to `out`: one structured array with a record
/// per sample and a little-endian `f64` field per column, named as the CSV's header
/// ([`column_names`]) — `numpy.load(path)["time_s"]` is a column, `pandas.DataFrame(numpy.load(path))`
/// the table — the values bit for bit (the CSV's shortest digits read back to the same).
///
/// The format is NumPy's NEP 1: the magic `\x93NUMPY`, the version (1.0; 2.0 for a header
/// over 64 KiB; 3.0 when a name is not ASCII, its header UTF-8), the header's length
/// (little-endian `u16`, `u32` from 2.0), the header — a Python dict literal of `descr`,
/// `fortran_order` and `shape`, padded with spaces so that the data starts at a multiple of 64
/// bytes, ending in a newline — then the records row after row. Written here because the
/// format is this one header; the crates for it add zip and a reader a one-way writer does not
/// need. Two columns with one name (an output `r_front` in metres beside the contact `front`)
/// are refused: NumPy would not read the file.
pub fn write_npy<W: std::io::Write>(sim: &Simulation, mut out: W) -> std::io::Result<()> {
    let names = column_names(sim);
    let mut seen = std::collections::HashSet::new();
    if let Some(twice) = names.iter().find(|n| !seen.insert(n.as_str())) {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "two columns are named '{twice}', which a .npy file cannot hold; rename an output, or write CSV"
            ),
        ));
    }
    // A Python string literal: quotes, backslashes and control characters escaped.
    let quote = |s: &str| {
        let mut q = String::from("'");
        for c in s.chars() {
            match c {
                '\\' => q.push_str("\\\\"),
                '\'' => q.push_str("\\'"),
                c if c.is_control() => q.push_str(&format!("\\u{:04x}", c as u32)),
                c => q.push(c),
            }
        }
        q.push('\'');
        q
    };
    let descr: Vec<String> = names.iter().map(|n| format!("({}, '<f8')", quote(n))).collect();
    let rows = sim.time.len();
    let mut header = format!(
        "{{'descr': [{}], 'fortran_order': False, 'shape': ({rows},), }}",
        descr.join(", ")
    );
    let ascii = header.is_ascii();
    // Magic (6), version (2), length (2 in 1.0, 4 after), then the header ending in '\n'.
    let wide = !ascii || header.len() + 1 + 64 > usize::from(u16::MAX);
    let prefix = if wide { 12 } else { 10 };
    let pad = (64 - (prefix + header.len() + 1) % 64) % 64;
    header.extend(std::iter::repeat_n(' ', pad));
    header.push('\n');
    out.write_all(b"\x93NUMPY")?;
    if wide {
        out.write_all(&[if ascii { 2 } else { 3 }, 0])?;
        out.write_all(&(header.len() as u32).to_le_bytes())?;
    } else {
        out.write_all(&[1, 0])?;
        out.write_all(&(header.len() as u16).to_le_bytes())?;
    }
    out.write_all(header.as_bytes())?;
    let mut row = Vec::with_capacity(names.len());
    let mut bytes = Vec::with_capacity(names.len() * 8 * 4096);
    for i in 0..rows {
        row.clear();
        row_values(sim, i, &mut row);
        for v in &row {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        if bytes.len() >= names.len() * 8 * 4096 {
            out.write_all(&bytes)?;
            bytes.clear();
        }
    }
    out.write_all(&bytes)?;
    out.flush()
}

/// Writes the simulation as CSV to `out`, a row at a time: `time_s`, each contact's elevation
/// `r_<contact>_m`, then each output `<name>_<unit>` and, if weighted, `<name>_<W>_<unit>`
/// (`m/s^2` as `m_s2`, `/` as `_per_`, `N*m` as `N_m`).
/// Times in Rust's `{}` layout (`0.0025`), values in ryu's (`-0.00125`, `1.0`, `1e-300`), both
/// the shortest digits that read back as the same number ([`crate::number`]). Fields are quoted
/// by the `csv` crate where RFC 4180 needs it (a name with a comma or quote).
pub fn write_csv<W: std::io::Write>(sim: &Simulation, out: W) -> std::io::Result<()> {
    let mut csv = csv::Writer::from_writer(out);
    csv.write_record(column_names(sim))?;
    csv.flush()?;
    // The rows are numbers only (nothing to quote): formatted as bytes, blocks of rows on every
    // core at once (each thread its own formatter and buffer, reused from block to block), and
    // the blocks written in order, so a long record allocates nothing per row.
    let mut out = csv.into_inner().map_err(|e| e.into_error())?;
    const BLOCK: usize = 4096;
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, 8);
    let width = 32 * (1 + sim.contacts.len() + 2 * sim.outputs.len());
    let mut buffers: Vec<Vec<u8>> = (0..threads).map(|_| Vec::with_capacity(BLOCK * width)).collect();
    let format_rows = |rows: std::ops::Range<usize>, buf: &mut Vec<u8>| {
        let mut f = crate::number::Formatter::new();
        buf.clear();
        for i in rows {
            f.plain_into(sim.time[i], buf);
            for (_, _, z) in &sim.contacts {
                buf.push(b',');
                f.shortest_into(z[i], buf);
            }
            for o in &sim.outputs {
                buf.push(b',');
                f.shortest_into(o.raw[i], buf);
                if o.weighting.is_some() {
                    buf.push(b',');
                    f.shortest_into(o.weighted[i], buf);
                }
            }
            buf.push(b'\n');
        }
    };
    let rows = sim.time.len();
    for round in (0..rows).step_by(BLOCK * threads) {
        let ranges = (0..threads).map(|t| {
            let start = (round + t * BLOCK).min(rows);
            start..(start + BLOCK).min(rows)
        });
        if threads == 1 {
            for (range, buf) in ranges.zip(&mut buffers) {
                format_rows(range, buf);
            }
        } else {
            std::thread::scope(|scope| {
                for (range, buf) in ranges.zip(&mut buffers) {
                    scope.spawn(move || format_rows(range, buf));
                }
            });
        }
        for buf in &buffers {
            out.write_all(buf)?;
        }
    }
    out.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_has_the_documented_columns_and_number_forms() {
        let metrics = TimeMetrics {
            rms: 0.0,
            a_w: 0.0,
            vdv: 0.0,
            mtvv: None,
            crest_factor: 0.0,
        };
        let sim = Simulation {
            nonlinear: Vec::new(),
            time: vec![0.0, 0.0025],
            contacts: vec![("front".into(), 0.0, vec![0.0, -1.25e-3])],
            outputs: vec![
                OutputHistory {
                    name: "seat".into(),
                    unit: "m/s^2",
                    weighting: Some(Weighting::Wk),
                    raw: vec![1.0, 123456.789],
                    weighted: vec![0.5, f64::NAN],
                    metrics,
                },
                OutputHistory {
                    name: "travel, front".into(),
                    unit: "m",
                    weighting: None,
                    raw: vec![1e-300, -0.1],
                    weighted: Vec::new(),
                    metrics,
                },
            ],
            harmonics: 1,
            repeats: false,
        };
        let mut out = Vec::new();
        write_csv(&sim, &mut out).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "time_s,r_front_m,seat_m_s2,seat_Wk_m_s2,\"travel, front_m\"\n\
             0,0.0,1.0,0.5,1e-300\n\
             0.0025,-0.00125,123456.789,NaN,-0.1\n"
        );
    }

    /// The grid rule: Δn ≤ n_min always; the period reaches 1.05 × the distance when memory
    /// allows; else the longest transform that fits (and the record repeats); a band that would
    /// need more than the cap is an error, not a panic.
    #[test]
    fn road_grid_follows_the_documented_rule_and_yields_to_memory() {
        let road = RoadProfile::iso8608(ridegen_runtime::road::RoadClass::B);
        let dx = 50.0 / 3.6 / 1000.0;
        // 70 000 samples, 6 contacts: the period covers the distance.
        let distance = 70_000.0 * dx + 12.3;
        let g = road_grid(&road, dx, distance, 70_000.0, 13.0).unwrap();
        assert_eq!(g.len(), 75_000);
        assert!(g.period_m() >= 1.05 * distance && g.spacing() <= road.n_min);
        // A short record still gets MIN_HARMONICS bins and Δn ≤ n_min.
        let g = road_grid(&road, dx, 10.0 * dx, 10.0, 13.0).unwrap();
        assert!((road.n_max - road.n_min) / g.spacing() >= MIN_HARMONICS as f64);
        assert!(g.spacing() <= road.n_min);
        // 1.4e7 samples of 13 values leave room for 3e6 points only: the period is shorter
        // than the distance.
        let samples = 1.4e7;
        let g = road_grid(&road, dx, samples * dx, samples, 13.0).unwrap();
        let room = (MAX_VALUES - samples * 13.0) / FFT_VALUES_PER_POINT;
        assert!(
            g.len() as f64 <= room && g.len() as f64 > 0.9 * room,
            "{}",
            g.len()
        );
        assert!(g.period_m() < samples * dx);
        // n_min so low that Δn ≤ n_min needs more than the cap: an error naming nmin.
        // (Gd(n0) a thousandth of class B's keeps its r.m.s. elevation a road's.)
        let low = RoadProfile {
            gd_n0: road.gd_n0 * 1e-3,
            ..road
        }
        .with_band(1e-9, 2.83)
        .unwrap();
        let e = road_grid(&low, dx, 100.0, 100.0, 13.0).unwrap_err();
        assert!(e.to_string().contains("nmin"), "{e}");
        // No room at all.
        let e = road_grid(&road, dx, 100.0, MAX_VALUES, 13.0).unwrap_err();
        assert!(matches!(e, SimulateError::TooLong { .. }), "{e:?}");
    }
}

#[cfg(test)]
mod stepping_tests {
    use super::*;
    use ridegen_model_spec::derive::derive;
    use ridegen_model_spec::spec::load_file;

    /// The simulation's recurrence against the factor-and-solve reference [`DynamicNewmark`],
    /// stepped on the same road input, for every output of the 9-DOF tractor semi-trailer:
    /// the raw histories agree to 1e-9 of each output's r.m.s. at every sample.
    #[test]
    fn the_simulation_steps_as_the_reference_integrator() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../models/tractor_semitrailer.yaml");
        let d = derive(&load_file(std::path::Path::new(path)).expect("loads")).expect("derives");
        let params = d.model.default_parameters();
        let model = InterpretedModel::new(&d, &params).expect("evaluates");
        let requests = crate::response::default_requests(&model);
        let settings = SimulationSettings {
            road: RoadProfile::parse("iso8608:C").expect("road"),
            speed_mps: 15.0,
            duration_s: 3.0,
            rate_hz: 500.0,
            seed: 11,
            lead_in_s: 1.0,
            tracks: None,
        };
        let road = road_input(&model, &params, &settings).expect("road");
        let sim = simulate_on(&model, &requests, &road).expect("simulates");
        let mut reference = DynamicNewmark::new(&model, 1.0 / settings.rate_hz).expect("valid");
        let (nr, n) = (road.contacts.len(), model.mass.nrows());
        let (mut r, mut rd) = (DVector::zeros(nr), DVector::zeros(nr));
        for i in 0..road.lead + road.record {
            for j in 0..nr {
                r[j] = road.elevation[j][i];
                rd[j] = road.velocity[j][i];
            }
            if i == 0 {
                reference.set_state(DVector::zeros(n), DVector::zeros(n), &r, &rd);
            } else {
                reference.advance(&r, &rd);
            }
            if i < road.lead {
                continue;
            }
            for (req, out) in requests.iter().zip(&sim.outputs) {
                let row = &model.numeric.outputs[req.index];
                let mut y = 0.0;
                for c in 0..n {
                    y += row.displacement[c] * reference.q[c]
                        + row.velocity[c] * reference.v[c]
                        + row.acceleration[c] * reference.a[c];
                }
                for j in 0..nr {
                    y += row.road[j] * r[j] + row.road_rate[j] * rd[j];
                }
                let got = out.raw[i - road.lead];
                let tol = 1e-9 * out.metrics.rms;
                assert!(
                    (got - y).abs() <= tol,
                    "{} at sample {i}: {got} vs reference {y}",
                    out.name
                );
            }
        }
    }

    /// A road input given as histories (the path of an array or an FMU's inputs) runs exactly
    /// as the synthesised input it was copied from; bad histories are refused with the reason.
    #[test]
    fn histories_run_as_the_synthesised_input_they_copy() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../models/tractor_semitrailer.yaml");
        let d = derive(&load_file(std::path::Path::new(path)).expect("loads")).expect("derives");
        let params = d.model.default_parameters();
        let model = InterpretedModel::new(&d, &params).expect("evaluates");
        let requests = crate::response::default_requests(&model);
        let settings = SimulationSettings {
            road: RoadProfile::parse("iso8608:B").expect("road"),
            speed_mps: 20.0,
            duration_s: 2.0,
            rate_hz: 400.0,
            seed: 3,
            lead_in_s: 0.0,
            tracks: None,
        };
        let road = road_input(&model, &params, &settings).expect("road");
        assert_eq!(road.lead, 0);
        let copy = RoadInput::from_histories(
            road.contacts.clone(),
            road.elevation.clone(),
            road.velocity.clone(),
            road.rate_hz,
        )
        .expect("valid histories");
        let a = simulate_on(&model, &requests, &road).expect("simulates");
        let b = simulate_on(&model, &requests, &copy).expect("simulates");
        assert_eq!(a.outputs, b.outputs);
        assert_eq!(copy.record_len(), road.record_len());

        let c = road.contacts.clone();
        let n = c.len();
        let ok = vec![vec![0.0; 8]; n];
        let bad = |e: Vec<Vec<f64>>, v: Vec<Vec<f64>>, rate: f64| {
            RoadInput::from_histories(c.clone(), e, v, rate)
                .unwrap_err()
                .to_string()
        };
        assert!(bad(ok.clone(), ok.clone(), 0.0).contains("rate"));
        assert!(bad(ok.clone(), ok.clone(), f64::NAN).contains("rate"));
        assert!(bad(ok[1..].to_vec(), ok.clone(), 100.0).contains("contacts"));
        let mut short = ok.clone();
        short[2].pop();
        assert!(bad(short, ok.clone(), 100.0).contains(&c[2].0));
        let mut nan = ok.clone();
        nan[1][5] = f64::NAN;
        let e = bad(ok.clone(), nan, 100.0);
        assert!(e.contains("NaN") && e.contains("sample 5"), "{e}");
        assert!(bad(vec![vec![]; n], vec![vec![]; n], 100.0).contains("no samples"));
    }
}
