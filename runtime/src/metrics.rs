//! ISO 2631-1 evaluation: weighted r.m.s., VDV, MTVV, crest factor, vibration total value,
//! weighted r.m.s. from a PSD, the Annex C comfort reactions and the Annex B health guidance
//! caution zone.
//!
//! Every time-domain metric takes a *frequency-weighted* acceleration history `a_w(t)`
//! (e.g. from [`crate::weighting::DigitalWeighting`]), sampled uniformly at `fs` Hz, in m/s²
//! (rad/s² for rotational axes). Integrals are sums over samples times `1/fs` (rectangle
//! rule; exact for the r.m.s. of a record sampled over whole periods). Nothing allocates.
//!
//! # Definitions (ISO 2631-1:1997)
//!
//! - **Weighted r.m.s.** (6.1): `a_w = [1/T ∫₀ᵀ a_w²(t) dt]^{1/2}`.
//! - **Running r.m.s. and MTVV** (6.3.1): `a_w(t0) = [1/τ ∫_{t0−τ}^{t0} a_w²(t) dt]^{1/2}`,
//!   the *linear* integration over the last τ seconds, with τ = 1 s recommended for the
//!   maximum transient vibration value `MTVV = max a_w(t0)`. Here `τ fs` is rounded to a whole
//!   number of samples and only windows lying entirely inside the record are considered, so a
//!   record shorter than τ has no MTVV (the standard's running r.m.s. at `t0 < τ` would
//!   include the time before the record, where the signal is unknown, not zero).
//! - **Vibration dose value** (6.3.2): `VDV = [∫₀ᵀ a_w⁴(t) dt]^{1/4}`, m/s^1.75; for a sine
//!   of amplitude `a` over whole periods, `VDV = a (3T/8)^{1/4}`.
//! - **Crest factor** (6.2.1): `max |a_w(t)| / a_w`; the basic r.m.s. method is normally
//!   sufficient for crest factors up to 9, above which VDV or MTVV should be reported.
//! - **Vibration total value** (6.5): `a_v = (k_x² a_wx² + k_y² a_wy² + k_z² a_wz²)^{1/2}`.
//!   For comfort of a seated person on the seat surface (8.2), `k_x = k_y = k_z = 1` with Wd
//!   on x and y and Wk on z ([`SEAT_COMFORT`]); for health (7.2), `k_x = k_y = 1.4`,
//!   `k_z = 1` ([`SEAT_HEALTH`]). Clause 7.2 assesses health on the axis of highest
//!   `k a_w`; the total value applies to health only where two or more axes are comparable.
//! - **From a PSD**: `a_w = [∫_band |W(f)|² G_a(f) df]^{1/2}` for a one-sided acceleration PSD
//!   `G_a` ((m/s²)²/Hz). The band defaults to ISO 2631-1's 0.5–80 Hz
//!   ([`Band::ISO_2631`]). [`integrate`] uses the trapezoidal rule on a logarithmic grid,
//!   `∫ g df = ∫ g(f) f d(ln f)`, with error `O(h²)`, `h = ln(hi/lo)/(points − 1)`; it is
//!   exact for `g ∝ 1/f` and its convergence is tested. A jump of the integrand inside the
//!   band (e.g. the edge `V n_max` of a band-limited road spectrum) makes the error `O(h)`:
//!   with the default grid, still of order `10⁻⁴` of the result.
//! - **Comfort reactions** (Annex C, C.2.3, public transport): the overlapping ranges of
//!   `a_v` (or `a_w`) in m/s²: below 0.315 not uncomfortable; 0.315–0.63 a little
//!   uncomfortable; 0.5–1 fairly uncomfortable; 0.8–1.6 uncomfortable; 1.25–2.5 very
//!   uncomfortable; above 2 extremely uncomfortable. [`comfort_reactions`] returns every
//!   label whose range holds the value (one or two), ranges closed except the first (open
//!   above) and the last (open below).
//! - **Health guidance caution zone** (Annex B, B.3.1 and Figure B.1): for a daily exposure
//!   `T`, the zone by Formula (B.1), `a_w1 T1^{1/2} = a_w2 T2^{1/2}`, through reference
//!   points at 8 h. **The reference values used, 0.45 and 0.9 m/s² at 8 h
//!   ([`CAUTION_ZONE_8H`]), are read from Figure B.1 as secondary sources quote it; they have
//!   not been checked against the standard's figure** (other readings give 0.43–0.87 or
//!   0.47–0.93 m/s²). Durations are limited to the figure's axis, 10 min to 24 h. Formula
//!   (B.2) (`T^{1/4}`, the VDV-consistent zone) is not implemented.
//!
//! ```
//! use ridegen_runtime::metrics::{self, Band};
//! use ridegen_runtime::weighting::Weighting;
//!
//! // Wk-weighted r.m.s. of white acceleration noise, 0.01 (m/s²)²/Hz, over 0.5–80 Hz.
//! let a_w = metrics::rms_from_psd(Some(Weighting::Wk), Band::ISO_2631, |_f| 0.01);
//! assert!(a_w > 0.4 && a_w < 0.46);
//! let labels = metrics::comfort_reactions(a_w).to_string();
//! assert_eq!(labels, "a little uncomfortable");
//! ```

use core::fmt;

use crate::weighting::Weighting;
use crate::weighting::math::{exp, ln, powf, round, sqrt};

/// Why a metric could not be computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MetricError {
    /// No samples.
    Empty,
    /// The sampling rate is not positive and finite.
    InvalidRate(f64),
    /// A sample is not finite.
    NonFinite {
        /// Its index.
        index: usize,
    },
    /// The record is shorter than the integration time.
    TooShort {
        /// Samples available.
        samples: usize,
        /// Samples in one window.
        window: usize,
    },
    /// The integration time is not positive and finite.
    InvalidWindow(f64),
    /// The r.m.s. is zero, so a ratio to it is undefined.
    ZeroRms,
    /// An exposure duration outside the range the guidance covers.
    DurationOutOfRange {
        /// The duration, s.
        duration_s: f64,
    },
}

impl fmt::Display for MetricError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            MetricError::Empty => f.write_str("no samples"),
            MetricError::InvalidRate(r) => {
                write!(f, "sampling rate {r} Hz is not a positive finite number")
            }
            MetricError::NonFinite { index } => write!(f, "sample {index} is not finite"),
            MetricError::TooShort { samples, window } => write!(
                f,
                "the record ({samples} samples) is shorter than the integration time \
                 ({window} samples)"
            ),
            MetricError::InvalidWindow(t) => {
                write!(f, "integration time {t} s is not a positive finite number")
            }
            MetricError::ZeroRms => f.write_str("the r.m.s. value is zero"),
            MetricError::DurationOutOfRange { duration_s } => write!(
                f,
                "daily exposure {:.4} h is outside the 10 min to 24 h that ISO 2631-1 \
                 Figure B.1 covers",
                duration_s / 3600.0
            ),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for MetricError {}

fn check_samples(samples: &[f64]) -> Result<(), MetricError> {
    if samples.is_empty() {
        return Err(MetricError::Empty);
    }
    match samples.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(MetricError::NonFinite { index }),
        None => Ok(()),
    }
}

fn check_rate(rate_hz: f64) -> Result<(), MetricError> {
    if rate_hz > 0.0 && rate_hz.is_finite() {
        Ok(())
    } else {
        Err(MetricError::InvalidRate(rate_hz))
    }
}

/// The r.m.s. value `[mean a²]^{1/2}` of a (weighted) history, in its unit.
pub fn rms(samples: &[f64]) -> Result<f64, MetricError> {
    check_samples(samples)?;
    let sum: f64 = samples.iter().map(|x| x * x).sum();
    Ok(sqrt(sum / samples.len() as f64))
}

/// The vibration dose value `[Σ a⁴ / fs]^{1/4}`, m/s^1.75 for m/s² input.
pub fn vdv(samples: &[f64], sample_rate_hz: f64) -> Result<f64, MetricError> {
    check_samples(samples)?;
    check_rate(sample_rate_hz)?;
    let sum: f64 = samples.iter().map(|x| (x * x) * (x * x)).sum();
    Ok(sqrt(sqrt(sum / sample_rate_hz)))
}

/// The largest running r.m.s. with linear integration over `tau_s` seconds (whole windows
/// inside the record; `tau_s · fs` rounded to whole samples, at least one).
pub fn max_running_rms(samples: &[f64], sample_rate_hz: f64, tau_s: f64) -> Result<f64, MetricError> {
    check_samples(samples)?;
    check_rate(sample_rate_hz)?;
    if !(tau_s > 0.0 && tau_s.is_finite()) {
        return Err(MetricError::InvalidWindow(tau_s));
    }
    let window = (round(tau_s * sample_rate_hz) as usize).max(1);
    if window > samples.len() {
        return Err(MetricError::TooShort {
            samples: samples.len(),
            window,
        });
    }
    // A running sum, re-summed from scratch every `window` steps so rounding cannot drift.
    let mut sum: f64 = samples[..window].iter().map(|x| x * x).sum();
    let mut best = sum;
    for end in window..samples.len() {
        if (end - window).is_multiple_of(window) {
            sum = samples[end + 1 - window..end].iter().map(|x| x * x).sum();
        } else {
            sum -= samples[end - window] * samples[end - window];
        }
        sum += samples[end] * samples[end];
        best = best.max(sum);
    }
    Ok(sqrt(crate::float::max_nan(best, 0.0) / window as f64))
}

/// The integration time ISO 2631-1 6.3.1 recommends for the MTVV, s.
pub const MTVV_TAU_S: f64 = 1.0;

/// The maximum transient vibration value: [`max_running_rms`] with τ = 1 s.
pub fn mtvv(samples: &[f64], sample_rate_hz: f64) -> Result<f64, MetricError> {
    max_running_rms(samples, sample_rate_hz, MTVV_TAU_S)
}

/// The peak `max |a|`.
pub fn peak(samples: &[f64]) -> Result<f64, MetricError> {
    check_samples(samples)?;
    Ok(samples.iter().fold(0.0, |m: f64, x| m.max(x.abs())))
}

/// The crest factor, peak over r.m.s. (dimensionless).
pub fn crest_factor(samples: &[f64]) -> Result<f64, MetricError> {
    let r = rms(samples)?;
    if r == 0.0 {
        return Err(MetricError::ZeroRms);
    }
    Ok(peak(samples)? / r)
}

/// Multiplying factors of the three translational axes for the vibration total value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisFactors {
    /// k_x.
    pub x: f64,
    /// k_y.
    pub y: f64,
    /// k_z.
    pub z: f64,
}

/// Seat surface, seated person, comfort (ISO 2631-1 8.2): 1, 1, 1 (Wd, Wd, Wk).
pub const SEAT_COMFORT: AxisFactors = AxisFactors {
    x: 1.0,
    y: 1.0,
    z: 1.0,
};

/// Seat surface, seated person, health (ISO 2631-1 7.2): 1.4, 1.4, 1 (Wd, Wd, Wk).
pub const SEAT_HEALTH: AxisFactors = AxisFactors {
    x: 1.4,
    y: 1.4,
    z: 1.0,
};

impl AxisFactors {
    /// `a_v = (k_x² a_wx² + k_y² a_wy² + k_z² a_wz²)^{1/2}` from the axes' weighted r.m.s.
    pub fn total_value(&self, a_wx: f64, a_wy: f64, a_wz: f64) -> f64 {
        vibration_total_value(&[(self.x, a_wx), (self.y, a_wy), (self.z, a_wz)])
    }

    /// The largest `k a_w` of the three axes: the value ISO 2631-1 7.2 assesses health by.
    pub fn dominant(&self, a_wx: f64, a_wy: f64, a_wz: f64) -> f64 {
        (self.x * a_wx)
            .abs()
            .max((self.y * a_wy).abs())
            .max((self.z * a_wz).abs())
    }
}

/// `a_v = (Σ (k_i a_wi)²)^{1/2}` for any set of `(k_i, a_wi)` (ISO 2631-1 6.5; also backrest,
/// feet and rotational axes with their factors).
pub fn vibration_total_value(axes: &[(f64, f64)]) -> f64 {
    sqrt(axes.iter().map(|(k, a)| (k * a) * (k * a)).sum())
}

/// A frequency band `lo_hz < hi_hz` (Hz) for PSD integrals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    lo_hz: f64,
    hi_hz: f64,
}

/// An invalid [`Band`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandError {
    /// Lower edge given, Hz.
    pub lo_hz: f64,
    /// Upper edge given, Hz.
    pub hi_hz: f64,
}

/// A band edge as people write it: `0.5`, `80`, `1e300`.
struct Edge(f64);

impl fmt::Display for Edge {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a != 0.0 && a.is_finite() && !(1e-3..1e6).contains(&a) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

impl fmt::Display for BandError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "empty or invalid frequency band {}–{} Hz: the edges must be positive and finite \
             with the lower below the upper",
            Edge(self.lo_hz),
            Edge(self.hi_hz)
        )
    }
}

#[cfg(feature = "std")]
impl std::error::Error for BandError {}

impl Band {
    /// ISO 2631-1's band for health, comfort and perception: 0.5–80 Hz.
    pub const ISO_2631: Band = Band {
        lo_hz: 0.5,
        hi_hz: 80.0,
    };

    /// `lo_hz`–`hi_hz`, both positive and finite, `lo < hi`.
    pub fn new(lo_hz: f64, hi_hz: f64) -> Result<Self, BandError> {
        if lo_hz > 0.0 && hi_hz.is_finite() && lo_hz < hi_hz {
            Ok(Band { lo_hz, hi_hz })
        } else {
            Err(BandError { lo_hz, hi_hz })
        }
    }

    /// Lower edge, Hz.
    pub fn lo_hz(&self) -> f64 {
        self.lo_hz
    }

    /// Upper edge, Hz.
    pub fn hi_hz(&self) -> f64 {
        self.hi_hz
    }

    /// Frequency `i` of a logarithmic grid of `points` (≥ 2) from `lo` to `hi` inclusive.
    pub fn log_point(&self, i: usize, points: usize) -> f64 {
        if i == 0 {
            return self.lo_hz;
        }
        if i + 1 >= points {
            return self.hi_hz;
        }
        self.lo_hz * exp(ln(self.hi_hz / self.lo_hz) * i as f64 / (points - 1) as f64)
    }
}

/// Default number of points of the logarithmic integration grid: ≈ 400 per decade over
/// 0.5–80 Hz, `h ≈ 0.0025` (a mode with damping ratio ζ has a half-power width of about `2ζ`
/// in `ln f`: 16 points across it at ζ = 0.02).
pub const DEFAULT_POINTS: usize = 2000;

/// `∫_band g(f) df` by the trapezoidal rule in `ln f` on `points` (≥ 2) logarithmically
/// spaced frequencies (module documentation). `points < 2` is treated as 2.
pub fn integrate(band: Band, points: usize, mut g: impl FnMut(f64) -> f64) -> f64 {
    let points = points.max(2);
    let h = ln(band.hi_hz / band.lo_hz) / (points - 1) as f64;
    let mut sum = 0.0;
    for i in 0..points {
        let f = band.log_point(i, points);
        let w = if i == 0 || i + 1 == points { 0.5 } else { 1.0 };
        sum += w * g(f) * f;
    }
    sum * h
}

/// The r.m.s. `[∫_band |W(f)|² G_a(f) df]^{1/2}` of a one-sided PSD `psd` (unit²/Hz), weighted
/// by `weighting` (or unweighted for `None`), on [`DEFAULT_POINTS`] points.
pub fn rms_from_psd(weighting: Option<Weighting>, band: Band, psd: impl FnMut(f64) -> f64) -> f64 {
    rms_from_psd_with(weighting, band, DEFAULT_POINTS, psd)
}

/// As [`rms_from_psd`] with a chosen number of grid points.
pub fn rms_from_psd_with(
    weighting: Option<Weighting>,
    band: Band,
    points: usize,
    mut psd: impl FnMut(f64) -> f64,
) -> f64 {
    let ms = integrate(band, points, |f| {
        let w2 = weighting.map_or(1.0, |w| {
            let m = w.magnitude(f);
            m * m
        });
        w2 * psd(f)
    });
    sqrt(crate::float::max_nan(ms, 0.0))
}

/// The ISO 2631-1 Annex C comfort reactions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ComfortReaction {
    /// Below 0.315 m/s².
    NotUncomfortable,
    /// 0.315 to 0.63 m/s².
    ALittleUncomfortable,
    /// 0.5 to 1 m/s².
    FairlyUncomfortable,
    /// 0.8 to 1.6 m/s².
    Uncomfortable,
    /// 1.25 to 2.5 m/s².
    VeryUncomfortable,
    /// Above 2 m/s².
    ExtremelyUncomfortable,
}

impl ComfortReaction {
    /// All, from the least to the most uncomfortable.
    pub const ALL: [ComfortReaction; 6] = [
        ComfortReaction::NotUncomfortable,
        ComfortReaction::ALittleUncomfortable,
        ComfortReaction::FairlyUncomfortable,
        ComfortReaction::Uncomfortable,
        ComfortReaction::VeryUncomfortable,
        ComfortReaction::ExtremelyUncomfortable,
    ];

    /// The standard's wording.
    pub fn label(self) -> &'static str {
        match self {
            ComfortReaction::NotUncomfortable => "not uncomfortable",
            ComfortReaction::ALittleUncomfortable => "a little uncomfortable",
            ComfortReaction::FairlyUncomfortable => "fairly uncomfortable",
            ComfortReaction::Uncomfortable => "uncomfortable",
            ComfortReaction::VeryUncomfortable => "very uncomfortable",
            ComfortReaction::ExtremelyUncomfortable => "extremely uncomfortable",
        }
    }

    /// The range of the reaction, m/s² (`0` and `∞` for the open ends).
    pub fn range(self) -> (f64, f64) {
        match self {
            ComfortReaction::NotUncomfortable => (0.0, 0.315),
            ComfortReaction::ALittleUncomfortable => (0.315, 0.63),
            ComfortReaction::FairlyUncomfortable => (0.5, 1.0),
            ComfortReaction::Uncomfortable => (0.8, 1.6),
            ComfortReaction::VeryUncomfortable => (1.25, 2.5),
            ComfortReaction::ExtremelyUncomfortable => (2.0, f64::INFINITY),
        }
    }

    fn holds(self, a: f64) -> bool {
        let (lo, hi) = self.range();
        match self {
            ComfortReaction::NotUncomfortable => a < hi,
            ComfortReaction::ExtremelyUncomfortable => a > lo,
            _ => a >= lo && a <= hi,
        }
    }
}

impl fmt::Display for ComfortReaction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.label())
    }
}

/// The set of comfort reactions a value falls in (the ranges overlap: one or two labels).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct ComfortReactions(u8);

impl ComfortReactions {
    /// Whether `r` is in the set.
    pub fn contains(&self, r: ComfortReaction) -> bool {
        self.0 & (1 << r as u8) != 0
    }

    /// The reactions, least uncomfortable first.
    pub fn iter(&self) -> impl Iterator<Item = ComfortReaction> + '_ {
        ComfortReaction::ALL
            .into_iter()
            .filter(move |r| self.contains(*r))
    }

    /// How many.
    pub fn len(&self) -> usize {
        self.0.count_ones() as usize
    }

    /// Whether none applies (only for a negative or NaN value).
    pub fn is_empty(&self) -> bool {
        self.0 == 0
    }
}

impl fmt::Display for ComfortReactions {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, r) in self.iter().enumerate() {
            if i > 0 {
                f.write_str(" / ")?;
            }
            f.write_str(r.label())?;
        }
        Ok(())
    }
}

/// The Annex C reactions whose ranges hold `a` (m/s², the vibration total value or a weighted
/// r.m.s.). Empty for a negative or NaN value.
pub fn comfort_reactions(a: f64) -> ComfortReactions {
    if a.is_nan() || a < 0.0 {
        return ComfortReactions(0);
    }
    ComfortReactions(
        ComfortReaction::ALL
            .into_iter()
            .filter(|r| r.holds(a))
            .fold(0, |bits, r| bits | (1 << r as u8)),
    )
}

/// Reference daily exposure of the caution-zone bounds, s (8 h).
pub const CAUTION_ZONE_REFERENCE_S: f64 = 8.0 * 3600.0;

/// Lower and upper bounds of the health guidance caution zone at 8 h by Formula (B.1), m/s².
/// **Unverified**: Figure B.1 as read by secondary sources (module documentation).
pub const CAUTION_ZONE_8H: (f64, f64) = (0.45, 0.9);

/// The shortest and longest daily exposure of Figure B.1, s (10 min, 24 h).
pub const CAUTION_ZONE_DURATIONS_S: (f64, f64) = (600.0, 24.0 * 3600.0);

/// Where a weighted r.m.s. lies relative to the caution zone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum HealthGuidance {
    /// Below the zone: health effects have not been clearly documented or observed.
    BelowZone,
    /// In the zone: caution with respect to potential health risks is indicated.
    InZone,
    /// Above the zone: health risks are likely.
    AboveZone,
}

impl HealthGuidance {
    /// A short description.
    pub fn label(self) -> &'static str {
        match self {
            HealthGuidance::BelowZone => "below the health guidance caution zone",
            HealthGuidance::InZone => "in the health guidance caution zone",
            HealthGuidance::AboveZone => "above the health guidance caution zone",
        }
    }
}

impl fmt::Display for HealthGuidance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.label())
    }
}

/// The health guidance caution zone for one daily exposure duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CautionZone {
    /// The daily exposure, s.
    pub duration_s: f64,
    /// Lower bound of the zone, m/s².
    pub lower: f64,
    /// Upper bound of the zone, m/s².
    pub upper: f64,
}

impl CautionZone {
    /// Where `a_w` (m/s², the dominant axis's `k a_w`) lies; the bounds belong to the zone.
    pub fn assess(&self, a_w: f64) -> HealthGuidance {
        if a_w < self.lower {
            HealthGuidance::BelowZone
        } else if a_w <= self.upper {
            HealthGuidance::InZone
        } else {
            HealthGuidance::AboveZone
        }
    }
}

/// The caution zone for a daily exposure of `duration_s` seconds by Formula (B.1),
/// `a(T) = a(8 h) (8 h / T)^{1/2}`, between 10 min and 24 h.
pub fn health_caution_zone(duration_s: f64) -> Result<CautionZone, MetricError> {
    let (t_min, t_max) = CAUTION_ZONE_DURATIONS_S;
    if !(duration_s >= t_min && duration_s <= t_max) {
        return Err(MetricError::DurationOutOfRange { duration_s });
    }
    let scale = powf(CAUTION_ZONE_REFERENCE_S / duration_s, 0.5);
    Ok(CautionZone {
        duration_s,
        lower: CAUTION_ZONE_8H.0 * scale,
        upper: CAUTION_ZONE_8H.1 * scale,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Invalid bands are refused; the message writes the edges as people do (`1e300`, not
    /// three hundred digits).
    #[test]
    fn invalid_bands_are_refused_with_readable_edges() {
        for (lo, hi) in [(0.5, f64::INFINITY), (0.5, f64::NAN), (0.0, 80.0), (80.0, 0.5)] {
            assert!(Band::new(lo, hi).is_err(), "{lo}–{hi}");
        }
        let text = std::string::ToString::to_string(&Band::new(1e300, 0.5).unwrap_err());
        assert!(text.contains("1e300–0.5 Hz"), "{text}");
    }

    #[test]
    fn comfort_boundaries_follow_the_stated_closure() {
        let labels = |a: f64| comfort_reactions(a).iter().collect::<Vec<_>>();
        use ComfortReaction::*;
        assert_eq!(labels(0.0), [NotUncomfortable]);
        assert_eq!(labels(0.315), [ALittleUncomfortable]);
        assert_eq!(labels(0.5), [ALittleUncomfortable, FairlyUncomfortable]);
        assert_eq!(labels(0.63), [ALittleUncomfortable, FairlyUncomfortable]);
        assert_eq!(labels(0.7), [FairlyUncomfortable]);
        assert_eq!(labels(1.0), [FairlyUncomfortable, Uncomfortable]);
        assert_eq!(labels(1.3), [Uncomfortable, VeryUncomfortable]);
        assert_eq!(labels(2.0), [VeryUncomfortable]);
        assert_eq!(labels(2.2), [VeryUncomfortable, ExtremelyUncomfortable]);
        assert_eq!(labels(3.0), [ExtremelyUncomfortable]);
        assert!(comfort_reactions(-1.0).is_empty());
        assert!(comfort_reactions(f64::NAN).is_empty());
        // Every non-negative value has one or two labels.
        for i in 0..4000 {
            let n = comfort_reactions(i as f64 * 1e-3).len();
            assert!((1..=2).contains(&n), "{i}");
        }
        assert_eq!(
            comfort_reactions(0.55).to_string(),
            "a little uncomfortable / fairly uncomfortable"
        );
    }

    #[test]
    fn running_rms_resummation_matches_direct_windows() {
        // A ramp with a burst: compare against recomputing every window from scratch.
        let x: Vec<f64> = (0..537)
            .map(|i| (i as f64 * 0.37).sin() * if (200..260).contains(&i) { 5.0 } else { 1.0 })
            .collect();
        let window = 50;
        let direct = (window..=x.len())
            .map(|end| x[end - window..end].iter().map(|v| v * v).sum::<f64>())
            .fold(0.0, f64::max);
        let got = max_running_rms(&x, 100.0, 0.5).unwrap();
        assert!((got - (direct / window as f64).sqrt()).abs() < 1e-12);
    }
}
