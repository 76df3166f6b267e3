//! ISO 2631-1 frequency weightings: analog transfer functions for the frequency domain and
//! digital filters for time histories.
//!
//! # The analog definition
//!
//! ISO 2631-1:1997 Annex A (mathematical definition of the weightings), restated with the
//! same parameters in ISO 8041-1:2017 (its Table 3), defines every weighting as a product of
//! four analog stages in the Laplace variable `s`, evaluated at `s = j2πf`:
//!
//! ```text
//! H(s)  = Hh(s) · Hl(s) · Ht(s) · Hs(s)                        ωi = 2π fi
//! Hh(s) = s² / (s² + ω1 s/Q1 + ω1²)                            band-limiting high-pass
//! Hl(s) = ω2² / (s² + ω2 s/Q2 + ω2²)                           band-limiting low-pass
//! Ht(s) = K (1 + s/ω3) / (1 + s/(Q4 ω4) + s²/ω4²)              acceleration–velocity transition
//! Hs(s) = (ω5/ω6)² (1 + s/(Q5 ω5) + s²/ω5²) / (1 + s/(Q6 ω6) + s²/ω6²)   upward step
//! ```
//!
//! with `Q1 = Q2 = 1/√2` (second-order Butterworth band limiting). A frequency the standard
//! gives as infinite removes its factor: `f3 = ∞` leaves `Ht` without its numerator (Wf),
//! `f3 = f4 = ∞` removes `Ht` (Wj), `f5 = f6 = ∞` removes `Hs` (Wd, Wc, We). The upward
//! step tends to `(ω5/ω6)²` below f5 and to 1 above f6, so Wk is about 0.5 at 1 Hz and about
//! 1 on its 5–10 Hz plateau. The parameters, from ISO 2631-1:1997 Annex A (all K = 1):
//!
//! | | f1 Hz | f2 Hz | f3 Hz | f4 Hz | Q4 | f5 Hz | Q5 | f6 Hz | Q6 | use (ISO 2631-1) |
//! |---|---|---|---|---|---|---|---|---|---|---|
//! | Wk | 0.4 | 100 | 12.5 | 12.5 | 0.63 | 2.37 | 0.91 | 3.35 | 0.91 | z, seat surface, standing, recumbent (not head) |
//! | Wd | 0.4 | 100 | 2.0 | 2.0 | 0.63 | ∞ | – | ∞ | – | x, y, seat surface and backrest |
//! | Wf | 0.08 | 0.63 | ∞ | 0.25 | 0.86 | 0.0625 | 0.80 | 0.1 | 0.80 | vertical, motion sickness |
//! | Wc | 0.4 | 100 | 8.0 | 8.0 | 0.63 | ∞ | – | ∞ | – | x, backrest |
//! | We | 0.4 | 100 | 1.0 | 1.0 | 0.63 | ∞ | – | ∞ | – | rotational, seat |
//! | Wj | 0.4 | 100 | ∞ | ∞ | – | 3.75 | 0.91 | 5.32 | 0.91 | vertical (x), under the head, recumbent |
//!
//! [`Weighting::response`] is the complex value `H(j2πf)` including band limiting; its phase
//! follows the `e^{+jωt}` convention used throughout the crate (the same as
//! [`crate::frequency`]). Units: the weighting is dimensionless; weighted acceleration has
//! the unit of the input (m/s², or rad/s² for We).
//!
//! **Tabulated factors.** ISO 2631-1 Tables 3 and 4 print the factors at the *nominal*
//! one-third-octave band frequencies 0.1, 0.125, 0.16, … Hz ([`THIRD_OCTAVE_CENTRES`]) and
//! were computed at those rounded values, not at the exact centres `10^(n/10)` Hz
//! ([`exact_centre`]); the two differ by up to 1 % in frequency, which changes the factor by
//! up to 1.8 % where the weighting is steep. ISO 8041-1:2017 Annex B tabulates at the exact
//! centres instead.
//!
//! # The digital filters
//!
//! [`DigitalWeighting`] realises the same cascade for a sampled time history as up to four
//! biquads (transposed direct form II, no allocation). Discretisation: the **bilinear
//! transform with frequency pre-warping, applied to each analog polynomial separately**:
//! every numerator and denominator factor `p0 + p1 s + p2 s²` is mapped with
//! `s = c (1 − z⁻¹)/(1 + z⁻¹)`, `c = ωw / tan(ωw T/2)`, pre-warped at its own natural
//! frequency `ωw` (f1 for Hh, f2 for Hl, f3 and f4 for the numerator and denominator of Ht,
//! f5 and f6 for those of Hs). Each digital pole and zero pair therefore lands exactly at its
//! analog natural frequency, and each factor's value at frequency f is its analog value at
//! the warped frequency `f' = c tan(πf/fs)/(2π)`, which departs from f by `(πf/fs)²/3`
//! (relative) for a factor pre-warped well below f. The bilinear map is stable-to-stable and
//! does not alias the response; towards Nyquist it compresses the response onto the zeros
//! at `z = −1`, which is what limits the accepted rates (through the 100 Hz low-pass at
//! 80 Hz).
//!
//! **Accepted sampling rates.** [`DigitalWeighting::new`] evaluates the digital and analog
//! magnitudes at every exact one-third-octave centre from 0.1 Hz (Wf: 0.02 Hz) to 79.4 Hz
//! (band 19, the 80 Hz band) and refuses the rate unless the Nyquist frequency is above 80 Hz
//! and above every pre-warping frequency, and the ratio `|H_d|/|H_a|` stays within
//! [`DIGITAL_TOLERANCE`]. That budget is half (in dB) of the ISO 8041-1:2017 Table 5
//! instrument tolerances on a frequency weighting (as transcribed in public sources, e.g. the
//! reference data of the `phonometry` project: +12 %/−11 %,
//! about ±1 dB, between the transition frequencies ft2 and ft3; +26 %/−21 %, about ±2 dB,
//! between ft1 and ft2 and between ft3 and ft4; +26 %/−100 % outside, with
//! ft1…ft4 = 10^−0.6, 10^−0.2, 10^1.8, 10^2.2 Hz for the whole-body weightings and
//! 10^−1.3, 10^−0.9, 10^−0.4, 1 Hz for Wf, ISO 8041-1:2017 Table 4), so the discretisation
//! uses at most half of what a class-conforming instrument may deviate:
//! ±0.5 dB between ft2 and ft3, ±1 dB in the transition regions, at most +1 dB outside.
//! The digital filter holds no anti-aliasing: the time history itself must be sampled
//! without aliasing.
//!
//! ```
//! use ridegen_runtime::weighting::{DigitalWeighting, RateError, Weighting};
//!
//! let wk = Weighting::from_name("wk").unwrap();
//! assert!((wk.magnitude(6.3) - 1.054).abs() < 1e-3); // ISO 2631-1 Table 3
//! let mut filter = DigitalWeighting::new(wk, 1000.0)?;
//! let _weighted = filter.process(0.1);
//! assert!(DigitalWeighting::new(wk, 100.0).is_err()); // Nyquist below 80 Hz
//! # Ok::<(), RateError>(())
//! ```

use core::f64::consts::PI;
use core::fmt;

use nalgebra::Complex;

/// Scalar functions for `no_std` builds: nalgebra's `ComplexField` (libm without `std`).
pub(crate) mod math {
    use nalgebra::ComplexField;

    #[inline]
    pub(crate) fn sqrt(x: f64) -> f64 {
        <f64 as ComplexField>::sqrt(x)
    }
    #[inline]
    pub(crate) fn sin(x: f64) -> f64 {
        <f64 as ComplexField>::sin(x)
    }
    #[inline]
    pub(crate) fn cos(x: f64) -> f64 {
        <f64 as ComplexField>::cos(x)
    }
    #[inline]
    pub(crate) fn tan(x: f64) -> f64 {
        <f64 as ComplexField>::tan(x)
    }
    #[inline]
    pub(crate) fn ln(x: f64) -> f64 {
        <f64 as ComplexField>::ln(x)
    }
    #[inline]
    pub(crate) fn exp(x: f64) -> f64 {
        <f64 as ComplexField>::exp(x)
    }
    #[inline]
    pub(crate) fn powf(x: f64, y: f64) -> f64 {
        <f64 as ComplexField>::powf(x, y)
    }
    #[inline]
    pub(crate) fn log10(x: f64) -> f64 {
        <f64 as ComplexField>::log10(x)
    }
    #[inline]
    pub(crate) fn round(x: f64) -> f64 {
        <f64 as ComplexField>::round(x)
    }
}

use math::{cos, log10, powf, sin, sqrt, tan};

/// The nominal one-third-octave band frequencies from 0.1 Hz to 400 Hz (bands −10 to 26), Hz,
/// as ISO 2631-1:1997 Tables 3 and 4 print them and compute their factors at.
pub const THIRD_OCTAVE_CENTRES: [f64; 37] = [
    0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3,
    8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0, 200.0, 250.0,
    315.0, 400.0,
];

/// Band number of the first entry of [`THIRD_OCTAVE_CENTRES`] (0.1 Hz).
pub const FIRST_BAND: i32 = -10;

/// Mantissas of the nominal band frequencies within a decade (the R10 preferred numbers as
/// the one-third-octave band designations round them).
const NOMINAL_MANTISSA: [f64; 10] = [1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0];

/// The exact (base-ten) centre frequency of one-third-octave band `n`, `10^(n/10)` Hz
/// (band 0 is 1 Hz, band 19 is 79.43 Hz, the band called 80 Hz).
pub fn exact_centre(n: i32) -> f64 {
    powf(10.0, f64::from(n) / 10.0)
}

/// The nominal (rounded, printed) frequency of one-third-octave band `n`, Hz: 0.1, 0.125,
/// 0.16, … for n = −10, −9, −8, … (the frequencies the ISO 2631-1 tables are computed at).
pub fn nominal_centre(n: i32) -> f64 {
    let decade = n.div_euclid(10);
    let index = n.rem_euclid(10) as usize;
    NOMINAL_MANTISSA[index] * powf(10.0, f64::from(decade))
}

/// The ISO 2631-1 frequency weightings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Weighting {
    /// Vertical (z) on the seat surface, standing and recumbent (except the head): health,
    /// comfort and perception.
    Wk,
    /// Horizontal (x, y) on the seat surface, backrest (y, z), standing and recumbent.
    Wd,
    /// Vertical, motion sickness (0.1–0.5 Hz).
    Wf,
    /// Fore-aft (x) on the backrest.
    Wc,
    /// Rotational (roll, pitch, yaw) on the seat.
    We,
    /// Vertical (x) under the head of a recumbent person.
    Wj,
}

/// The analog parameters of one weighting (ISO 2631-1:1997 Annex A); `None` is the
/// standard's "infinite" (the factor is absent). `Q1 = Q2 = 1/√2` for all.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameters {
    /// High-pass band-limiting corner, Hz.
    pub f1: f64,
    /// Low-pass band-limiting corner, Hz.
    pub f2: f64,
    /// Acceleration–velocity transition numerator frequency, Hz.
    pub f3: Option<f64>,
    /// Acceleration–velocity transition denominator frequency, Hz.
    pub f4: Option<f64>,
    /// Quality factor of the transition.
    pub q4: f64,
    /// Upward-step numerator frequency, Hz.
    pub f5: Option<f64>,
    /// Quality factor of the upward-step numerator.
    pub q5: f64,
    /// Upward-step denominator frequency, Hz.
    pub f6: Option<f64>,
    /// Quality factor of the upward-step denominator.
    pub q6: f64,
    /// Gain of the transition stage.
    pub k: f64,
}

/// Quality factor of the Butterworth band-limiting stages, `1/√2`.
pub const Q_BAND_LIMITING: f64 = core::f64::consts::FRAC_1_SQRT_2;

impl Weighting {
    /// All six, in declaration order.
    pub const ALL: [Weighting; 6] = [
        Weighting::Wk,
        Weighting::Wd,
        Weighting::Wf,
        Weighting::Wc,
        Weighting::We,
        Weighting::Wj,
    ];

    /// The standard's name, e.g. `"Wk"`.
    pub fn name(self) -> &'static str {
        match self {
            Weighting::Wk => "Wk",
            Weighting::Wd => "Wd",
            Weighting::Wf => "Wf",
            Weighting::Wc => "Wc",
            Weighting::We => "We",
            Weighting::Wj => "Wj",
        }
    }

    /// The weighting of a name, ignoring ASCII case and surrounding whitespace (`"wk"`,
    /// `"Wk"`, `"WK"`).
    pub fn from_name(name: &str) -> Option<Self> {
        Weighting::ALL
            .into_iter()
            .find(|w| w.name().eq_ignore_ascii_case(name.trim()))
    }

    /// The analog parameters, ISO 2631-1:1997 Annex A.
    pub fn parameters(self) -> Parameters {
        let base = Parameters {
            f1: 0.4,
            f2: 100.0,
            f3: None,
            f4: None,
            q4: 0.63,
            f5: None,
            q5: 1.0,
            f6: None,
            q6: 1.0,
            k: 1.0,
        };
        match self {
            Weighting::Wk => Parameters {
                f3: Some(12.5),
                f4: Some(12.5),
                f5: Some(2.37),
                q5: 0.91,
                f6: Some(3.35),
                q6: 0.91,
                ..base
            },
            Weighting::Wd => Parameters {
                f3: Some(2.0),
                f4: Some(2.0),
                ..base
            },
            Weighting::Wf => Parameters {
                f1: 0.08,
                f2: 0.63,
                f3: None,
                f4: Some(0.25),
                q4: 0.86,
                f5: Some(0.0625),
                q5: 0.80,
                f6: Some(0.1),
                q6: 0.80,
                ..base
            },
            Weighting::Wc => Parameters {
                f3: Some(8.0),
                f4: Some(8.0),
                ..base
            },
            Weighting::We => Parameters {
                f3: Some(1.0),
                f4: Some(1.0),
                ..base
            },
            Weighting::Wj => Parameters {
                q4: 1.0,
                f5: Some(3.75),
                q5: 0.91,
                f6: Some(5.32),
                q6: 0.91,
                ..base
            },
        }
    }

    /// The one-third-octave bands the standard tabulates this weighting over: 0.02–4 Hz
    /// (bands −17 to 6) for Wf, 0.1–400 Hz (bands −10 to 26) for the others.
    pub fn tabulated_bands(self) -> core::ops::RangeInclusive<i32> {
        match self {
            Weighting::Wf => -17..=6,
            _ => -10..=26,
        }
    }

    /// The complex transfer value `H(j2πf)`, band limiting included (dimensionless).
    /// `f_hz` may be zero (the value is then 0) but should not be negative.
    pub fn response(self, f_hz: f64) -> Complex<f64> {
        let s = Complex::new(0.0, 2.0 * PI * f_hz);
        let mut h = Complex::new(1.0, 0.0);
        for section in sections(self).iter().flatten() {
            h *= section.num.eval(s) / section.den.eval(s);
        }
        h
    }

    /// The magnitude `|H(j2πf)|`.
    pub fn magnitude(self, f_hz: f64) -> f64 {
        modulus(self.response(f_hz))
    }
}

impl fmt::Display for Weighting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

pub(crate) fn modulus(z: Complex<f64>) -> f64 {
    sqrt(z.norm_sqr())
}

/// A polynomial `p0 + p1 s + p2 s²` with the frequency (Hz) it is pre-warped at when
/// discretised.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Poly {
    p: [f64; 3],
    warp_hz: f64,
}

impl Poly {
    fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        (s * self.p[2] + self.p[1]) * s + self.p[0]
    }

    /// Bilinear map of the polynomial multiplied by `(1 + z⁻¹)²`: coefficients of
    /// `1, z⁻¹, z⁻²`. `None` if the pre-warping frequency is not below Nyquist.
    fn bilinear(&self, fs: f64) -> Option<[f64; 3]> {
        let [p0, p1, p2] = self.p;
        if p1 == 0.0 && p2 == 0.0 {
            return Some([p0, 2.0 * p0, p0]);
        }
        let theta = PI * self.warp_hz / fs;
        if !(theta > 0.0 && theta < 0.5 * PI) {
            return None;
        }
        let c = 2.0 * PI * self.warp_hz / tan(theta);
        Some([
            p0 + p1 * c + p2 * c * c,
            2.0 * p0 - 2.0 * p2 * c * c,
            p0 - p1 * c + p2 * c * c,
        ])
    }
}

/// One analog stage: numerator over denominator.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Section {
    num: Poly,
    den: Poly,
}

/// The (up to four) analog stages of a weighting: Hh, Hl, Ht, Hs.
fn sections(w: Weighting) -> [Option<Section>; 4] {
    let p = w.parameters();
    let q1 = Q_BAND_LIMITING;
    let w1 = 2.0 * PI * p.f1;
    let w2 = 2.0 * PI * p.f2;
    let hh = Section {
        num: Poly {
            p: [0.0, 0.0, 1.0],
            warp_hz: p.f1,
        },
        den: Poly {
            p: [w1 * w1, w1 / q1, 1.0],
            warp_hz: p.f1,
        },
    };
    let hl = Section {
        num: Poly {
            p: [w2 * w2, 0.0, 0.0],
            warp_hz: p.f2,
        },
        den: Poly {
            p: [w2 * w2, w2 / q1, 1.0],
            warp_hz: p.f2,
        },
    };
    let ht = p.f4.map(|f4| {
        let w4 = 2.0 * PI * f4;
        let num = match p.f3 {
            Some(f3) => Poly {
                p: [p.k, p.k / (2.0 * PI * f3), 0.0],
                warp_hz: f3,
            },
            None => Poly {
                p: [p.k, 0.0, 0.0],
                warp_hz: f4,
            },
        };
        Section {
            num,
            den: Poly {
                p: [1.0, 1.0 / (p.q4 * w4), 1.0 / (w4 * w4)],
                warp_hz: f4,
            },
        }
    });
    let hs = match (p.f5, p.f6) {
        (Some(f5), Some(f6)) => {
            let w5 = 2.0 * PI * f5;
            let w6 = 2.0 * PI * f6;
            let g = (w5 / w6) * (w5 / w6);
            Some(Section {
                num: Poly {
                    p: [g, g / (p.q5 * w5), g / (w5 * w5)],
                    warp_hz: f5,
                },
                den: Poly {
                    p: [1.0, 1.0 / (p.q6 * w6), 1.0 / (w6 * w6)],
                    warp_hz: f6,
                },
            })
        }
        _ => None,
    };
    [Some(hh), Some(hl), ht, hs]
}

/// The budget for the digital filter's magnitude error, in dB: half of the ISO 8041-1:2017
/// Table 5 tolerances (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Between ft2 and ft3 (inclusive): `±core_db`.
    pub core_db: f64,
    /// Between ft1 and ft2 and between ft3 and ft4 (exclusive): `±transition_db`.
    pub transition_db: f64,
    /// At or below ft1 and at or above ft4: at most `+outer_upper_db`, no lower limit
    /// (ISO 8041-1 allows −100 % there).
    pub outer_upper_db: f64,
}

/// The tolerance [`DigitalWeighting::new`] applies.
pub const DIGITAL_TOLERANCE: Tolerance = Tolerance {
    core_db: 0.5,
    transition_db: 1.0,
    outer_upper_db: 1.0,
};

/// Highest frequency at which the digital response is checked: the 80 Hz band (79.43 Hz).
pub const CHECK_TOP_BAND: i32 = 19;

/// The nominal frequency the band limit of the check is named by, Hz.
const CHECK_TOP_NOMINAL_HZ: f64 = 80.0;

impl Weighting {
    /// The ISO 8041-1:2017 Table 4 tolerance transition frequencies as band numbers:
    /// `ft_i = 10^(n_i/10)` Hz.
    pub fn tolerance_transition_bands(self) -> [i32; 4] {
        match self {
            Weighting::Wf => [-13, -9, -4, 0],
            _ => [-6, -2, 18, 22],
        }
    }

    /// The bands the digital response is checked at: from 0.1 Hz (Wf: 0.02 Hz) to the 80 Hz
    /// band.
    pub fn digital_check_bands(self) -> core::ops::RangeInclusive<i32> {
        *self.tabulated_bands().start()..=CHECK_TOP_BAND
    }

    /// Allowed `20 lg(|H_d|/|H_a|)` at band `n`: `(lower, upper)` in dB (lower may be −∞).
    fn allowed_db(self, n: i32, tol: &Tolerance) -> (f64, f64) {
        let [t1, t2, t3, t4] = self.tolerance_transition_bands();
        if (t2..=t3).contains(&n) {
            (-tol.core_db, tol.core_db)
        } else if n > t1 && n < t4 {
            (-tol.transition_db, tol.transition_db)
        } else {
            (f64::NEG_INFINITY, tol.outer_upper_db)
        }
    }
}

/// Why a sampling rate was refused by [`DigitalWeighting::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RateError {
    /// Not a positive finite number.
    Invalid {
        /// The rate given, Hz.
        rate_hz: f64,
    },
    /// The Nyquist frequency is not above the 80 Hz band or a corner of the weighting.
    BelowNyquist {
        /// The weighting.
        weighting: Weighting,
        /// The rate given, Hz.
        rate_hz: f64,
        /// The frequency that must lie below Nyquist, Hz.
        needed_hz: f64,
        /// The lowest rate this weighting accepts, Hz ([`DigitalWeighting::minimum_rate_hz`]).
        minimum_hz: f64,
    },
    /// The digital magnitude leaves [`DIGITAL_TOLERANCE`] at some band.
    OutOfTolerance {
        /// The weighting.
        weighting: Weighting,
        /// The rate given, Hz.
        rate_hz: f64,
        /// The exact band centre of the worst violation, Hz.
        frequency_hz: f64,
        /// `20 lg(|H_d|/|H_a|)` there, dB.
        deviation_db: f64,
        /// The limit that was exceeded, dB (signed).
        limit_db: f64,
        /// The lowest rate this weighting accepts, Hz ([`DigitalWeighting::minimum_rate_hz`]).
        minimum_hz: f64,
    },
    /// The rate is so high that the filter's coefficients lose their precision (the poles
    /// crowd at `z = 1`) and the digital magnitude leaves the tolerance.
    TooHigh {
        /// The weighting.
        weighting: Weighting,
        /// The rate given, Hz.
        rate_hz: f64,
        /// The highest rate this weighting accepts (about), Hz.
        maximum_hz: f64,
    },
}

impl fmt::Display for RateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            RateError::Invalid { rate_hz } => {
                write!(f, "sampling rate {rate_hz} Hz is not a positive finite number")
            }
            RateError::BelowNyquist {
                weighting,
                rate_hz,
                needed_hz,
                minimum_hz,
            } => write!(
                f,
                "sampling rate {rate_hz} Hz is too low for {weighting}: its Nyquist frequency \
                 {} Hz must exceed {needed_hz} Hz (use at least {minimum_hz} Hz)",
                rate_hz / 2.0,
            ),
            RateError::OutOfTolerance {
                weighting,
                rate_hz,
                frequency_hz,
                deviation_db,
                limit_db,
                minimum_hz,
            } => write!(
                f,
                "sampling rate {rate_hz} Hz is too low for {weighting}: the digital filter \
                 deviates from the ISO 2631-1 weighting by {deviation_db:+.2} dB at \
                 {frequency_hz:.3} Hz, beyond the {limit_db:+.1} dB allowed (half the \
                 ISO 8041-1 tolerance; use at least {minimum_hz} Hz)"
            ),
            RateError::TooHigh {
                weighting,
                rate_hz,
                maximum_hz,
            } => write!(
                f,
                "sampling rate {rate_hz} Hz is too high for {weighting}: the digital filter's \
                 coefficients lose precision (its poles crowd at z = 1) and its response \
                 leaves the ISO 2631-1 weighting (use at most {maximum_hz:.3e} Hz)"
            ),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for RateError {}

/// One biquad `(b0 + b1 z⁻¹ + b2 z⁻²)/(1 + a1 z⁻¹ + a2 z⁻²)` in transposed direct form II.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    s: [f64; 2],
}

impl Biquad {
    const IDENTITY: Biquad = Biquad {
        b: [1.0, 0.0, 0.0],
        a: [0.0, 0.0],
        s: [0.0, 0.0],
    };

    #[inline]
    fn process(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.s[0];
        self.s[0] = self.b[1] * x - self.a[0] * y + self.s[1];
        self.s[1] = self.b[2] * x - self.a[1] * y;
        y
    }

    /// The value at `z⁻¹ = zi`.
    fn eval(&self, zi: Complex<f64>) -> Complex<f64> {
        let num = (zi * self.b[2] + self.b[1]) * zi + self.b[0];
        let den = (zi * self.a[1] + self.a[0]) * zi + 1.0;
        num / den
    }
}

/// An ISO 2631-1 weighting as a digital filter at a fixed sampling rate: a cascade of four
/// biquads (unused stages are identities), designed by the pre-warped bilinear transform and
/// checked against the analog weighting (module documentation). No allocation.
#[derive(Debug, Clone, PartialEq)]
pub struct DigitalWeighting {
    weighting: Weighting,
    rate_hz: f64,
    stages: [Biquad; 4],
    worst_db: f64,
}

impl DigitalWeighting {
    /// Designs the filter for `sample_rate_hz`, or refuses the rate (see [`RateError`]); a
    /// refusal names the lowest rate that is accepted, or, for an absurdly high rate, the
    /// highest.
    pub fn new(weighting: Weighting, sample_rate_hz: f64) -> Result<Self, RateError> {
        let fs = sample_rate_hz;
        let e = match Self::design(weighting, fs) {
            Ok(filter) => return Ok(filter),
            Err(e @ RateError::Invalid { .. }) => return Err(e),
            Err(e) => e,
        };
        let minimum = Self::minimum_rate_hz(weighting);
        if fs > minimum {
            return Err(RateError::TooHigh {
                weighting,
                rate_hz: fs,
                maximum_hz: Self::maximum_rate_below(weighting, minimum, fs),
            });
        }
        Err(match e {
            RateError::BelowNyquist {
                weighting,
                rate_hz,
                needed_hz,
                ..
            } => RateError::BelowNyquist {
                weighting,
                rate_hz,
                needed_hz,
                minimum_hz: minimum,
            },
            RateError::OutOfTolerance {
                weighting,
                rate_hz,
                frequency_hz,
                deviation_db,
                limit_db,
                ..
            } => RateError::OutOfTolerance {
                weighting,
                rate_hz,
                frequency_hz,
                deviation_db,
                limit_db,
                minimum_hz: minimum,
            },
            other => other,
        })
    }

    /// The lowest whole-hertz sampling rate at which `weighting` is accepted: a bisection on
    /// the same check [`new`](Self::new) makes (the check passes from there up).
    pub fn minimum_rate_hz(weighting: Weighting) -> f64 {
        let ok = |fs: f64| Self::design(weighting, fs).is_ok();
        // Below twice the top band nothing passes.
        let mut lo = 2.0 * CHECK_TOP_NOMINAL_HZ;
        let mut hi = 2.0 * lo;
        while !ok(hi) && hi < 1e7 {
            lo = hi;
            hi *= 2.0;
        }
        while hi - lo > 0.5 {
            let mid = 0.5 * (lo + hi);
            if ok(mid) { hi = mid } else { lo = mid }
        }
        // The whole hertz at or above `hi` that passes.
        let mut whole = (hi as u64) as f64;
        while !ok(whole) && whole < 1e7 {
            whole += 1.0;
        }
        whole
    }

    /// The highest rate (to about 0.1 %) below `fail` at which `weighting` passes, given that
    /// `pass` passes: a bisection in log space.
    fn maximum_rate_below(weighting: Weighting, pass: f64, fail: f64) -> f64 {
        let (mut lo, mut hi) = (pass, fail);
        for _ in 0..200 {
            if hi / lo < 1.001 {
                break;
            }
            let mid = sqrt(lo * hi);
            if Self::design(weighting, mid).is_ok() {
                lo = mid
            } else {
                hi = mid
            }
        }
        lo
    }

    /// The design and the check of [`new`](Self::new), with no search for a better rate.
    fn design(weighting: Weighting, fs: f64) -> Result<Self, RateError> {
        if !(fs > 0.0 && fs.is_finite()) {
            return Err(RateError::Invalid { rate_hz: fs });
        }
        let nyquist_needed = |needed_hz: f64| RateError::BelowNyquist {
            weighting,
            rate_hz: fs,
            needed_hz,
            minimum_hz: f64::NAN,
        };
        if fs / 2.0 <= CHECK_TOP_NOMINAL_HZ {
            return Err(nyquist_needed(CHECK_TOP_NOMINAL_HZ));
        }
        let mut stages = [Biquad::IDENTITY; 4];
        for (stage, section) in stages.iter_mut().zip(sections(weighting)) {
            let Some(section) = section else { continue };
            let b = section
                .num
                .bilinear(fs)
                .ok_or(nyquist_needed(section.num.warp_hz))?;
            let a = section
                .den
                .bilinear(fs)
                .ok_or(nyquist_needed(section.den.warp_hz))?;
            *stage = Biquad {
                b: [b[0] / a[0], b[1] / a[0], b[2] / a[0]],
                a: [a[1] / a[0], a[2] / a[0]],
                s: [0.0, 0.0],
            };
        }
        let mut filter = DigitalWeighting {
            weighting,
            rate_hz: fs,
            stages,
            worst_db: 0.0,
        };
        let mut worst: Option<(f64, f64, f64, f64)> = None; // (excess, f, dev, limit)
        for n in weighting.digital_check_bands() {
            let f = exact_centre(n);
            let dev = 20.0 * log10(modulus(filter.response(f)) / weighting.magnitude(f));
            let (lo, hi) = weighting.allowed_db(n, &DIGITAL_TOLERANCE);
            if dev.abs() > filter.worst_db.abs() && lo.is_finite() {
                filter.worst_db = dev;
            }
            let (excess, limit) = if dev > hi {
                (dev - hi, hi)
            } else if dev < lo {
                (lo - dev, lo)
            } else if dev.is_nan() {
                (f64::INFINITY, hi)
            } else {
                continue;
            };
            if worst.is_none_or(|w| excess > w.0) {
                worst = Some((excess, f, dev, limit));
            }
        }
        if let Some((_, frequency_hz, deviation_db, limit_db)) = worst {
            return Err(RateError::OutOfTolerance {
                weighting,
                rate_hz: fs,
                frequency_hz,
                deviation_db,
                limit_db,
                minimum_hz: f64::NAN,
            });
        }
        Ok(filter)
    }

    /// The weighting realised.
    pub fn weighting(&self) -> Weighting {
        self.weighting
    }

    /// The sampling rate, Hz.
    pub fn sample_rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// The largest `|20 lg(|H_d|/|H_a|)|` over the checked bands where a lower limit applies
    /// (signed), dB.
    pub fn worst_deviation_db(&self) -> f64 {
        self.worst_db
    }

    /// The digital filter's complex response at `f_hz` (`z = e^{j2πf/fs}`).
    pub fn response(&self, f_hz: f64) -> Complex<f64> {
        let theta = 2.0 * PI * f_hz / self.rate_hz;
        let zi = Complex::new(cos(theta), -sin(theta));
        self.stages
            .iter()
            .fold(Complex::new(1.0, 0.0), |h, st| h * st.eval(zi))
    }

    /// Filters one sample.
    #[inline]
    pub fn process(&mut self, x: f64) -> f64 {
        self.stages.iter_mut().fold(x, |v, st| st.process(v))
    }

    /// Filters `samples` in place.
    pub fn process_in_place(&mut self, samples: &mut [f64]) {
        for x in samples {
            *x = self.process(*x);
        }
    }

    /// Clears the filter state (as if the input had always been zero).
    pub fn reset(&mut self) {
        for st in &mut self.stages {
            st.s = [0.0, 0.0];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_case_insensitively() {
        for w in Weighting::ALL {
            assert_eq!(Weighting::from_name(w.name()), Some(w));
            assert_eq!(Weighting::from_name(&w.name().to_ascii_lowercase()), Some(w));
            assert_eq!(Weighting::from_name(&w.name().to_ascii_uppercase()), Some(w));
        }
        assert_eq!(Weighting::from_name("Wb"), None);
        assert_eq!(Weighting::from_name(""), None);
    }

    #[test]
    fn nominal_centres_match_the_printed_series() {
        for (i, &f) in THIRD_OCTAVE_CENTRES.iter().enumerate() {
            let n = FIRST_BAND + i as i32;
            assert!((nominal_centre(n) - f).abs() <= 1e-12 * f, "band {n}");
            // Nominal and exact centres differ by less than 1 % (the rounding of the series).
            assert!((exact_centre(n) / f - 1.0).abs() < 0.01, "band {n}");
        }
        assert_eq!(nominal_centre(-17), 0.02);
        assert!((exact_centre(19) - 79.432_823).abs() < 1e-6);
    }

    #[test]
    fn polynomial_bilinear_maps_dc_and_nyquist() {
        // p(s) at s = 0 is p0 and maps to z = 1 (z⁻¹ = 1): the sum b0+b1+b2 = 4 p0 (the (1+z⁻¹)²
        // factor is 4 there); at z = −1 the (1+z⁻¹)² factor vanishes and leaves 4 p2 c².
        let p = Poly {
            p: [3.0, 0.5, 0.25],
            warp_hz: 10.0,
        };
        let fs = 1000.0;
        let b = p.bilinear(fs).unwrap();
        assert!((b[0] + b[1] + b[2] - 4.0 * 3.0).abs() < 1e-9);
        let c = 2.0 * PI * 10.0 / tan(PI * 10.0 / fs);
        assert!((b[0] - b[1] + b[2] - 4.0 * 0.25 * c * c).abs() < 1e-6 * c * c);
        assert!(
            Poly {
                p: [1.0, 1.0, 0.0],
                warp_hz: 600.0
            }
            .bilinear(fs)
            .is_none()
        );
    }
}
