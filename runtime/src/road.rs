//! Road profiles: ISO 8608 roughness spectra, their temporal form at a speed, wheelbase
//! filtering, random realisations and measured profiles.
//!
//! # Conventions (set once, here)
//!
//! - **Spatial frequency** `n` in cycle/m (wavelength `1/n`); the angular form `Ω = 2πn` rad/m
//!   is not used anywhere in this crate.
//! - **One-sided PSDs.** `Gd(n)` is the one-sided displacement PSD of the elevation, m³
//!   (= m²/(cycle/m)), defined for `n ≥ 0` so that the variance is `σ² = ∫₀^∞ Gd(n) dn`. The
//!   two-sided density is `Gd/2` on `(−∞, ∞)`; the angular density is `Gd/(2π)` per rad/m.
//!   Mixing these is the usual factor-2 and factor-2π error: ridegen uses only the one-sided
//!   cycle/m (spatial) and Hz (temporal) forms.
//! - **ISO 8608 law.** `Gd(n) = Gd(n0) (n/n0)^−w` with `n0 = 0.1` cycle/m and waviness
//!   `w = 2` (ISO 8608:2016, the basis of its classification). The classes are named by the
//!   geometric mean of their range of `Gd(n0)`: A = 16·10⁻⁶ m³ and each following class four
//!   times the previous, to H = 262 144·10⁻⁶ m³; a class spans a factor 2 either side of its
//!   mean (A has no lower, H no upper limit).
//! - **Band.** A profile is band-limited to `n_min ≤ n ≤ n_max`: `Gd` is zero outside. The
//!   defaults 0.011–2.83 cycle/m are the range ISO 8608 reports over (the band edges of its
//!   octave bands centred from 1/64 to 2 cycle/m; wavelengths 91 m to 0.35 m). With `w = 2`
//!   the variance is dominated by the long waves, so `n_min` sets `σ`; state it.
//! - **At speed V** (m/s, > 0) the profile seen by a contact is a time history with
//!   `f = V n` and the one-sided temporal PSD `G(f) = Gd(f/V)/V`, m²/Hz, so that
//!   `∫G(f) df = ∫Gd(n) dn`. Velocity and acceleration of the elevation have
//!   `Gv(f) = (2πf)² G(f)` ((m/s)²/Hz) and `Ga(f) = (2πf)⁴ G(f)` ((m/s²)²/Hz).
//!
//! # One track or two
//!
//! A pitch-plane model has one contact per axle: the left and right wheel tracks are taken to
//! carry the same profile (cross-track coherence 1), so the road excites bounce and pitch but
//! no roll. A three-dimensional model has a contact per wheel; real roads decorrelate between
//! tracks at short wavelengths, which [`isotropic_coherence`] describes for an isotropic
//! surface (Dodds and Robson 1973) and `ridegen-analysis`'s `two_track` module turns into the
//! two tracks' inputs, in the frequency and the time domain ([`GridRealisation::scaled`]).
//!
//! # Wheelbase filtering
//!
//! Contact `j` at distance `x_j` behind the front contact (m, positive behind) meets the
//! same elevation `x_j/V` seconds later: `r_j(t) = r_0(t − x_j/V)`. With the crate's
//! `e^{+iωt}` convention the input phasors are `U_j = e^{−iωx_j/V}` ([`contact_phasors`]),
//! as [`crate::frequency`] expects, and an output with transfer functions `H_j` to the
//! contacts has the PSD `|Σ_j H_j U_j|² G(f)`.
//!
//! # Realisations and measured profiles (with `std`)
//!
//! [`Realisation`] is a random profile by harmonic superposition,
//! `z(x) = Σ_k A_k cos(2π n_k x + φ_k)`, with amplitudes `A_k = √(2 ∫_bin Gd(n) dn)` over
//! each harmonic's bin (the exact bin integral, `≈ √(2 Gd(n_k) Δn)`, so the variance
//! `Σ A_k²/2` equals `∫Gd dn` exactly) and phases independent and uniform on `[0, 2π)` from
//! a seeded SplitMix64 generator (Steele, Lea and Flood, OOPSLA 2014; deterministic and
//! platform independent), drawn in bin order. Two sets of bins:
//!
//! - [`Realisation::new`]: `N` equal bins `Δn = (n_max − n_min)/N` tiling the band, harmonics
//!   at their centres `n_k = n_min + (k + ½) Δn`. Sampled by the harmonic sum
//!   ([`Realisation::sample_with_slope`], `O(N × samples)`).
//! - [`Realisation::on_grid`]: the bins of an FFT grid ([`FftGrid`], below), harmonics at
//!   `n_m = m Δn`. Sampled by inverse FFT ([`GridRealisation::synthesiser`],
//!   `O(samples log samples)`), equal to the harmonic sum at the samples to rounding.
//!
//! With equal spacing `Δn` the profile repeats, up to one phase rotation common to all
//! harmonics, every `1/Δn` metres (on an FFT grid, exactly): keep records shorter than that.
//! [`SampledProfile`] holds points `(x, z)` from a CSV file or a sampled realisation and
//! interpolates linearly; at a midpoint linear interpolation scales a harmonic of wavenumber
//! `n` by `cos(π n Δx)`, so sample at `Δx ≪ 1/n_max` (e.g. `Δx ≤ 1/(20 n_max)` keeps that
//! factor above 0.988).
//!
//! # Synthesis by FFT (with `std`)
//!
//! An [`FftGrid`] is a sample spacing `dx` and a transform length `N`. Its bins are
//! `[(m − ½)Δn, (m + ½)Δn]` with `Δn = 1/(N dx)`; [`Realisation::on_grid`] gives every bin
//! that overlaps the band a harmonic at its centre `n_m = m Δn`, with `A_m² /2` the integral
//! of `Gd` over the bin's overlap with the band. It requires `Δn ≤ n_min` (so `m ≥ 1`: no bin
//! at zero frequency) and `n_max ≤ 1/(2 dx)` (so `m ≤ N/2`: nothing above the Nyquist
//! frequency, which the samples could not tell from a lower frequency).
//!
//! **Why the DFT is exact.** At the samples `x_i = x0 + i dx`,
//! `2π n_m x_i = 2π m i/N + 2π n_m x0`, so with the phasors `C_m = A_m e^{i(φ_m + 2π n_m x0)}`
//!
//! `z(x_i) = Σ_m Re(C_m e^{i2π m i/N}) = Σ_{k=0}^{N−1} X_k e^{i2π k i/N}`,
//!
//! with `X_m = C_m/2` and `X_{N−m} = conj(X_m)`: the inverse DFT of a Hermitian spectrum,
//! i.e. an inverse real FFT (c2r) of the half spectrum `X_0 … X_{N/2}` (realfft on rustfft;
//! unnormalised, `x_i = Σ_k X_k e^{+i2πki/N}`). This is an identity, not an approximation:
//! the transform equals the harmonic sum at the samples up to the FFT's rounding
//! (`~ε log N` relative). A harmonic on the Nyquist bin `m = N/2` has no conjugate partner: at
//! the samples it is `A cos(πi + θ) = Re(C)(−1)^i`, so its bin is the real `Re(C_m)`. The
//! samples are `N`-periodic, exactly: past one period they repeat.
//!
//! **Delays are phase shifts.** Contact `j`, `d_j` behind the front one, is at `x − d_j`; the
//! shift multiplies harmonic `m` by `e^{−i2π n_m d_j}`, exactly, for any `d_j` (not a whole
//! number of samples: nothing is interpolated). In general a start `x0` multiplies it by
//! `e^{i2π m f}`, `f = x0 Δn`; since `m` is an integer, `f` is first reduced to `[−½, ½]`, and
//! the phasors are stepped along the bins by `e^{i2πf}` and recomputed exactly every 64 bins,
//! so rounding cannot accumulate.
//!
//! **The slope is a transform too.** `d/dx Re(C e^{i2πnx}) = Re(i2πn C e^{i2πnx})`: the
//! slope's spectrum is `i2πn_m X_m`, transformed by the same plan (the contact's `ṙ` is
//! `V dz/dx`).
//!
//! **Band-limited, so transformed in phases.** A vehicle's sampling rate puts the Nyquist
//! frequency far above the road's band (1 kHz at 50 km/h: 36 cycle/m against `n_max` ≈ 2.8):
//! only the bins up to `K = n_max N dx` are non-zero. With `N = L·M` for a transform length `M`
//! above `2K`, the samples `x_{r+Lp}` of one phase `r` are, since
//! `e^{i2πm(r+Lp)/N} = e^{i2πmr/N} e^{i2πmp/M}`, the inverse real transform of length `M` of
//! the bins shifted by `r dx` (exactly the start `x0 + r dx`). So a series costs `L` transforms
//! of length `M` (`N log M` rather than `N log N`, each in cache) instead of one of length `N`;
//! the identity is the same, so the result is too, to rounding. `M` is the shortest even
//! divisor of `N` above `2K` ([`FftSynthesiser`] falls back to `M = N`).
//!
//! ```
//! # #[cfg(feature = "std")] {
//! use ridegen_runtime::road::RoadProfile;
//!
//! let road = RoadProfile::parse("iso8608:B").unwrap().at_speed(72.0 / 3.6).unwrap();
//! // At 20 m/s, 2 Hz is n = 0.1 cycle/m: G = Gd(n0)/V = 64e-6 / 20 m²/Hz.
//! assert!((road.displacement_psd(2.0) - 3.2e-6).abs() < 1e-18);
//! // The rear axle 4.2 m behind the front one lags by ω x/V.
//! let omega = 2.0 * std::f64::consts::PI * 2.0;
//! let u = road.contact_phasors(omega, &[0.0, 4.2]);
//! let lag = omega * 4.2 / 20.0;
//! assert!((u[1] - ridegen_runtime::nalgebra::Complex::new(lag.cos(), -lag.sin())).norm() < 1e-12);
//! # }
//! ```

use core::f64::consts::PI;
use core::fmt;

use nalgebra::{Complex, ComplexField};

use crate::weighting::math::{cos, ln, sin};

/// The reference spatial frequency of ISO 8608, cycle/m.
pub const N0: f64 = 0.1;
/// The waviness ISO 8608 classifies with.
pub const WAVINESS: f64 = 2.0;
/// Default lowest spatial frequency, cycle/m (wavelength 91 m).
pub const N_MIN_DEFAULT: f64 = 0.011;
/// Default highest spatial frequency, cycle/m (wavelength 0.35 m).
pub const N_MAX_DEFAULT: f64 = 2.83;

/// The ISO 8608 road classes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RoadClass {
    /// Gd(n0) = 16·10⁻⁶ m³.
    A,
    /// 64·10⁻⁶ m³.
    B,
    /// 256·10⁻⁶ m³.
    C,
    /// 1 024·10⁻⁶ m³.
    D,
    /// 4 096·10⁻⁶ m³.
    E,
    /// 16 384·10⁻⁶ m³.
    F,
    /// 65 536·10⁻⁶ m³.
    G,
    /// 262 144·10⁻⁶ m³.
    H,
}

impl RoadClass {
    /// A to H.
    pub const ALL: [RoadClass; 8] = [
        RoadClass::A,
        RoadClass::B,
        RoadClass::C,
        RoadClass::D,
        RoadClass::E,
        RoadClass::F,
        RoadClass::G,
        RoadClass::H,
    ];

    /// The class letter.
    pub fn letter(self) -> char {
        b"ABCDEFGH"[self as usize] as char
    }

    /// The class of a letter, ignoring case.
    pub fn from_letter(c: char) -> Option<Self> {
        let i = (c.to_ascii_uppercase() as u32).checked_sub('A' as u32)? as usize;
        RoadClass::ALL.get(i).copied()
    }

    /// The geometric mean of the class's range of Gd(n0), m³ (ISO 8608): `16·10⁻⁶ · 4^i`.
    pub fn gd_n0(self) -> f64 {
        16e-6 * f64::from(1u32 << (2 * self as u32))
    }

    /// The class limits on Gd(n0), m³: half and twice the mean; A has no lower and H no upper
    /// limit.
    pub fn limits(self) -> (Option<f64>, Option<f64>) {
        let g = self.gd_n0();
        (
            (self != RoadClass::A).then_some(g / 2.0),
            (self != RoadClass::H).then_some(g * 2.0),
        )
    }

    /// The class whose range holds `gd_n0` (m³; a limit belongs to the rougher class), or
    /// `None` for a value that is not positive and finite.
    pub fn classify(gd_n0: f64) -> Option<Self> {
        if !(gd_n0 > 0.0 && gd_n0.is_finite()) {
            return None;
        }
        RoadClass::ALL
            .into_iter()
            .find(|c| c.limits().1.is_none_or(|upper| gd_n0 < upper))
    }
}

impl fmt::Display for RoadClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "ISO 8608 class {}", self.letter())
    }
}

/// An invalid road description.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RoadError {
    /// A quantity that must be positive and finite is not.
    NotPositive {
        /// Which (`"gd0"`, `"n0"`, `"w"`, `"nmin"`, `"nmax"`, `"speed"`, `"dx"`).
        quantity: &'static str,
        /// The value given.
        value: f64,
    },
    /// `n_min ≥ n_max`.
    EmptyBand {
        /// Lowest spatial frequency, cycle/m.
        n_min: f64,
        /// Highest spatial frequency, cycle/m.
        n_max: f64,
    },
    /// A realisation needs at least one harmonic.
    NoHarmonics,
    /// An FFT grid whose bins are wider than the band's lowest frequency: its first bin
    /// would reach zero frequency.
    CoarseGrid {
        /// Bin width `1/(N dx)`, cycle/m.
        spacing: f64,
        /// Lowest spatial frequency, cycle/m.
        n_min: f64,
    },
    /// A band reaching above an FFT grid's Nyquist frequency `1/(2 dx)`.
    AboveNyquist {
        /// Highest spatial frequency, cycle/m.
        n_max: f64,
        /// The grid's Nyquist frequency, cycle/m.
        nyquist: f64,
    },
    /// A spectrum whose r.m.s. elevation over its band exceeds [`MAX_RMS_ELEVATION`]: a
    /// typing slip (`gd0=1e300`, `w=50`) rather than a road, refused before it reaches a
    /// response that f64 cannot hold.
    TooRough {
        /// `√∫ Gd(n) dn` over the band, m (infinite or NaN when the integral overflows).
        rms: f64,
    },
    /// A spectrum whose r.m.s. elevation over its band is below [`MIN_RMS_ELEVATION`]: a slip
    /// in an exponent (`gd0=4e-324`), whose responses underflow to zero and whose shares and
    /// ratios are then 0/0.
    TooSmooth {
        /// `√∫ Gd(n) dn` over the band, m.
        rms: f64,
    },
}

/// The smallest r.m.s. road elevation over a spectrum's band that a road is accepted with, m:
/// a nanometre, six orders of magnitude below ISO 8608 class A's (about 4 mm over the default
/// band). A perfectly smooth road is no road input at all; ask for zero response directly.
pub const MIN_RMS_ELEVATION: f64 = 1e-9;

/// The largest r.m.s. road elevation over a spectrum's band that a road is accepted with, m:
/// twenty times ISO 8608's roughest class (H, `Gd(n0) = 262 144e-6 m³`, `w = 2`, about
/// 0.49 m over the default band 0.011–2.83 cycle/m). Hills and long waves below the band are
/// not road roughness; anything rougher is a slip in `gd0`, `w` or `nmin`.
pub const MAX_RMS_ELEVATION: f64 = 10.0;

impl fmt::Display for RoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            RoadError::NotPositive { quantity, value } => {
                let unit = match quantity {
                    "gd0" => " m³",
                    "n0" | "nmin" | "nmax" => " cycle/m",
                    "dx" => " m",
                    "speed" => " m/s",
                    _ => "",
                };
                write!(
                    f,
                    "{quantity} must be positive and finite, got {}{unit}",
                    crate::float::Echo(value)
                )
            }
            RoadError::EmptyBand { n_min, n_max } => write!(
                f,
                "empty spatial-frequency band: nmin = {n_min} cycle/m is not below \
                 nmax = {n_max} cycle/m"
            ),
            RoadError::NoHarmonics => f.write_str("a realisation needs at least one harmonic"),
            RoadError::CoarseGrid { spacing, n_min } => write!(
                f,
                "FFT grid too coarse: its bin width {spacing} cycle/m exceeds nmin = {n_min} \
                 cycle/m (a longer transform is needed)"
            ),
            RoadError::AboveNyquist { n_max, nyquist } => write!(
                f,
                "nmax = {n_max} cycle/m lies above the sampling's Nyquist frequency \
                 {nyquist} cycle/m (a finer sample spacing is needed)"
            ),
            RoadError::TooRough { rms } => write!(
                f,
                "the spectrum's r.m.s. elevation over its band, √∫Gd dn = {rms:.4e} m, exceeds \
                 {MAX_RMS_ELEVATION} m: no road is that rough (ISO 8608 class H is about \
                 0.5 m); check gd0 (m³), the waviness w and nmin"
            ),
            RoadError::TooSmooth { rms } => write!(
                f,
                "the spectrum's r.m.s. elevation over its band, √∫Gd dn = {rms:.4e} m, is below \
                 {MIN_RMS_ELEVATION:e} m: smoother than any road (ISO 8608 class A is about \
                 4 mm), its responses would underflow; check gd0 (m³), the waviness w and the band"
            ),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for RoadError {}

fn positive(quantity: &'static str, value: f64) -> Result<f64, RoadError> {
    if value > 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(RoadError::NotPositive { quantity, value })
    }
}

/// A road roughness spectrum `Gd(n) = Gd(n0)(n/n0)^−w` on `n_min ≤ n ≤ n_max` (module
/// documentation). Construct with [`RoadProfile::new`] or [`RoadProfile::iso8608`]; a value
/// built field by field should be checked with [`RoadProfile::validate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadProfile {
    /// Gd(n0), m³.
    pub gd_n0: f64,
    /// Reference spatial frequency, cycle/m.
    pub n0: f64,
    /// Waviness w.
    pub waviness: f64,
    /// Lowest spatial frequency, cycle/m.
    pub n_min: f64,
    /// Highest spatial frequency, cycle/m.
    pub n_max: f64,
}

impl RoadProfile {
    /// A profile with `Gd(n0) = gd_n0` (m³) and waviness `waviness`, at `n0 = 0.1` cycle/m
    /// over the default band.
    pub fn new(gd_n0: f64, waviness: f64) -> Result<Self, RoadError> {
        let p = RoadProfile {
            gd_n0,
            waviness,
            ..RoadProfile::iso8608(RoadClass::A)
        };
        p.validate()?;
        Ok(p)
    }

    /// The class's geometric-mean profile: `w = 2`, `n0 = 0.1` cycle/m, default band.
    pub fn iso8608(class: RoadClass) -> Self {
        RoadProfile {
            gd_n0: class.gd_n0(),
            n0: N0,
            waviness: WAVINESS,
            n_min: N_MIN_DEFAULT,
            n_max: N_MAX_DEFAULT,
        }
    }

    /// The same spectrum on another band (cycle/m).
    pub fn with_band(self, n_min: f64, n_max: f64) -> Result<Self, RoadError> {
        let p = RoadProfile { n_min, n_max, ..self };
        p.validate()?;
        Ok(p)
    }

    /// Checks every field is positive and finite, the band is not empty and the r.m.s.
    /// elevation over the band lies between [`MIN_RMS_ELEVATION`] and [`MAX_RMS_ELEVATION`].
    pub fn validate(&self) -> Result<(), RoadError> {
        positive("gd0", self.gd_n0)?;
        positive("n0", self.n0)?;
        positive("w", self.waviness)?;
        positive("nmin", self.n_min)?;
        positive("nmax", self.n_max)?;
        if self.n_min >= self.n_max {
            return Err(RoadError::EmptyBand {
                n_min: self.n_min,
                n_max: self.n_max,
            });
        }
        let rms = self.band_variance(self.n_min, self.n_max).sqrt();
        // NaN (an overflowing integral) is refused too.
        if rms.is_nan() || rms > MAX_RMS_ELEVATION {
            return Err(RoadError::TooRough { rms });
        }
        if rms < MIN_RMS_ELEVATION {
            return Err(RoadError::TooSmooth { rms });
        }
        Ok(())
    }

    /// The one-sided spatial displacement PSD at `n` (cycle/m), m³; zero outside the band.
    pub fn gd(&self, n: f64) -> f64 {
        if n >= self.n_min && n <= self.n_max {
            self.gd_law(n)
        } else {
            0.0
        }
    }

    /// The power law `Gd(n0)(n/n0)^−w` without band limits, m³.
    pub fn gd_law(&self, n: f64) -> f64 {
        if self.waviness == 2.0 {
            // ISO 8608's waviness: a square instead of a general power (within an ulp or
            // two of `powf`, several times cheaper; a study evaluates thousands).
            let t = self.n0 / n;
            return self.gd_n0 * (t * t);
        }
        self.gd_n0 * ComplexField::powf(n / self.n0, -self.waviness)
    }

    /// `∫ Gd(n) dn` over `[lo, hi] ∩ [n_min, n_max]` (cycle/m), m², in closed form.
    pub fn band_variance(&self, lo: f64, hi: f64) -> f64 {
        let a = lo.max(self.n_min);
        let b = hi.min(self.n_max);
        if b.is_nan() || a.is_nan() || b <= a {
            return 0.0;
        }
        // ∫ₐᵇ G0 (n/n0)^−w dn = G0 n0 (u_b^{1−w} − u_a^{1−w})/(1 − w), u = n/n0, evaluated as
        // G0 n0 u_a^{1−w} · expm1((1−w) ln(b/a))/(1−w) so that w → 1 stays accurate.
        let e = 1.0 - self.waviness;
        let l = ln(b / a);
        let x = e * l;
        let factor = if x == 0.0 { l } else { ComplexField::exp_m1(x) / e };
        self.gd_n0 * self.n0 * ComplexField::powf(a / self.n0, e) * factor
    }

    /// The elevation variance `σ² = ∫ Gd(n) dn` over the band, m².
    pub fn variance(&self) -> f64 {
        self.band_variance(self.n_min, self.n_max)
    }

    /// The profile seen at `speed_mps` (m/s, positive).
    pub fn at_speed(&self, speed_mps: f64) -> Result<TemporalRoad, RoadError> {
        self.validate()?;
        Ok(TemporalRoad {
            profile: *self,
            speed: positive("speed", speed_mps)?,
        })
    }
}

/// A road profile traversed at a constant speed: temporal PSDs in Hz (module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TemporalRoad {
    profile: RoadProfile,
    speed: f64,
}

impl TemporalRoad {
    /// The spatial profile.
    pub fn profile(&self) -> &RoadProfile {
        &self.profile
    }

    /// The speed, m/s.
    pub fn speed_mps(&self) -> f64 {
        self.speed
    }

    /// The temporal band `(V n_min, V n_max)`, Hz.
    pub fn band_hz(&self) -> (f64, f64) {
        (self.speed * self.profile.n_min, self.speed * self.profile.n_max)
    }

    /// One-sided temporal displacement PSD `Gd(f/V)/V`, m²/Hz.
    pub fn displacement_psd(&self, f_hz: f64) -> f64 {
        self.profile.gd(f_hz / self.speed) / self.speed
    }

    /// One-sided PSD of the elevation rate, `(2πf)² G(f)`, (m/s)²/Hz.
    pub fn velocity_psd(&self, f_hz: f64) -> f64 {
        let w = 2.0 * PI * f_hz;
        w * w * self.displacement_psd(f_hz)
    }

    /// One-sided PSD of the elevation's second derivative, `(2πf)⁴ G(f)`, (m/s²)²/Hz.
    pub fn acceleration_psd(&self, f_hz: f64) -> f64 {
        let w2 = (2.0 * PI * f_hz) * (2.0 * PI * f_hz);
        w2 * w2 * self.displacement_psd(f_hz)
    }

    /// The contact phasors at `omega` (rad/s) for contacts `offsets_m` behind the front one;
    /// see [`contact_phasors`].
    pub fn contact_phasors<const R: usize>(&self, omega: f64, offsets_m: &[f64; R]) -> [Complex<f64>; R] {
        contact_phasors(omega, offsets_m, self.speed)
    }
}

/// Input phasors `e^{−iω x_j/V}` for contacts at `offsets_m[j]` metres behind the front
/// contact (negative: ahead of it) at `speed_mps`: a later contact sees the same profile
/// delayed by `x_j/V`. `speed_mps` must be positive and finite (validate it once, e.g. with
/// [`RoadProfile::at_speed`]); otherwise every phasor is NaN. Never panics.
pub fn contact_phasors<const R: usize>(
    omega: f64,
    offsets_m: &[f64; R],
    speed_mps: f64,
) -> [Complex<f64>; R] {
    core::array::from_fn(|j| contact_phasor(omega, offsets_m[j], speed_mps))
}

/// The input phasor `e^{−iω x/V}` of one contact `offset_m` metres behind the front contact
/// at `speed_mps` (see [`contact_phasors`]; exactly 1 at `offset_m = 0`). NaN unless the
/// speed is positive and finite. Every phasor table of ridegen is built from this function.
#[inline]
pub fn contact_phasor(omega: f64, offset_m: f64, speed_mps: f64) -> Complex<f64> {
    if !(speed_mps > 0.0 && speed_mps.is_finite()) {
        return Complex::new(f64::NAN, f64::NAN);
    }
    if offset_m == 0.0 {
        return Complex::new(1.0, 0.0);
    }
    let phase = omega * offset_m / speed_mps;
    Complex::new(cos(phase), -sin(phase))
}

/// Contact phasors `e^{−iω_n τ_j}` on a uniform frequency grid `ω_n = ω_0 + n Δω`, by a
/// recurrence instead of one sine and cosine per contact and point: `u_{n+1} = u_n s` with the
/// fixed step phasor `s_j = e^{−iΔω τ_j}`.
///
/// Why it stays accurate: each complex product adds a rounding error of a few ulp to the
/// modulus and phase, so the drift grows linearly with the steps taken since the last exact
/// value. Every [`UniformPhasors::RESEED`] points the phasors are recomputed exactly from
/// `ω_n` (which also restores `|u| = 1`), so the relative error stays below ~1e-14 however
/// long the sweep; the test bounds it at 1e-12 against the direct evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UniformPhasors<const R: usize> {
    omega0: f64,
    step: f64,
    delays: [f64; R],
    step_phasors: [Complex<f64>; R],
    current: [Complex<f64>; R],
    n: usize,
}

impl<const R: usize> UniformPhasors<R> {
    /// Points between exact re-evaluations.
    pub const RESEED: usize = 64;

    /// Phasors for delays `delays_s[j]` (s; `x_j/V` for a contact `x_j` behind the front one
    /// at speed V) on the grid `ω_n = omega0 + n·step` (rad/s), starting at n = 0.
    pub fn new(omega0: f64, step: f64, delays_s: &[f64; R]) -> Self {
        let mut s = UniformPhasors {
            omega0,
            step,
            delays: *delays_s,
            step_phasors: core::array::from_fn(|j| polar(-step * delays_s[j])),
            current: [Complex::new(1.0, 0.0); R],
            n: 0,
        };
        s.seed();
        s
    }

    /// The grid frequency of the next point, `omega0 + n·step`.
    pub fn omega(&self) -> f64 {
        self.omega0 + self.n as f64 * self.step
    }

    fn seed(&mut self) {
        let w = self.omega();
        self.current = core::array::from_fn(|j| polar(-w * self.delays[j]));
    }

    /// The phasors at the current point `ω_n`, then advances to `ω_{n+1}`.
    #[inline]
    pub fn next_phasors(&mut self) -> [Complex<f64>; R] {
        let u = self.current;
        self.n += 1;
        if self.n.is_multiple_of(Self::RESEED) {
            self.seed();
        } else {
            for (c, s) in self.current.iter_mut().zip(&self.step_phasors) {
                *c *= s;
            }
        }
        u
    }
}

/// `e^{iφ}`.
fn polar(phi: f64) -> Complex<f64> {
    Complex::new(cos(phi), sin(phi))
}

#[cfg(feature = "std")]
pub use with_std::*;

#[cfg(feature = "std")]
mod with_std {
    use super::*;
    use realfft::num_complex::Complex as FftComplex;
    use realfft::{ComplexToReal, RealFftPlanner};
    use std::string::String;
    use std::vec;
    use std::vec::Vec;

    // -----------------------------------------------------------------------------------------
    // Parsing a road description
    // -----------------------------------------------------------------------------------------

    /// A road description that could not be read.
    #[derive(Debug, Clone, PartialEq)]
    pub enum RoadSpecError {
        /// Nothing given.
        Empty,
        /// `iso8608:X` with X not a class.
        UnknownClass(String),
        /// A `key=value` item with an unknown key.
        UnknownKey {
            /// The key.
            key: String,
            /// The keys accepted here.
            expected: &'static str,
        },
        /// A key given twice.
        DuplicateKey(String),
        /// An item that is not `key=value`, or a value that is not a number.
        Syntax(String),
        /// `gd0=` missing from a numeric description.
        MissingGd0,
        /// A value out of range.
        Invalid(RoadError),
    }

    impl fmt::Display for RoadSpecError {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            const FORMS: &str = "use iso8608:A … iso8608:H or gd0=VALUE[,w=W][,n0=N0]\
                                 [,nmin=NMIN][,nmax=NMAX] (m³, cycle/m)";
            match self {
                RoadSpecError::Empty => write!(f, "empty road description: {FORMS}"),
                RoadSpecError::UnknownClass(c) => {
                    write!(f, "unknown ISO 8608 class '{c}' — classes are A to H")
                }
                RoadSpecError::UnknownKey { key, expected } => {
                    write!(f, "unknown road key '{key}' — expected {expected}")
                }
                RoadSpecError::DuplicateKey(k) => write!(f, "road key '{k}' given twice"),
                RoadSpecError::Syntax(item) => {
                    write!(f, "cannot read '{item}' in the road description: {FORMS}")
                }
                RoadSpecError::MissingGd0 => {
                    write!(f, "the road description needs gd0=VALUE (m³): {FORMS}")
                }
                RoadSpecError::Invalid(e) => e.fmt(f),
            }
        }
    }

    impl std::error::Error for RoadSpecError {}

    impl From<RoadError> for RoadSpecError {
        fn from(e: RoadError) -> Self {
            RoadSpecError::Invalid(e)
        }
    }

    impl RoadProfile {
        /// Reads `iso8608:B` (a class, case-insensitive, optionally followed by
        /// `,nmin=…,nmax=…`) or `gd0=1e-4[,w=2][,n0=0.1][,nmin=…][,nmax=…]` (m³, cycle/m).
        pub fn parse(spec: &str) -> Result<Self, RoadSpecError> {
            let spec = spec.trim();
            if spec.is_empty() {
                return Err(RoadSpecError::Empty);
            }
            let mut items = spec.split(',').map(str::trim);
            let first = items.next().unwrap_or_default();
            let (mut profile, keys, expected): (RoadProfile, &[&str], &'static str) =
                match split_prefix(first, "iso8608:") {
                    Some(letter) => {
                        let mut chars = letter.chars();
                        let class = match (chars.next(), chars.next()) {
                            (Some(c), None) => RoadClass::from_letter(c),
                            _ => None,
                        }
                        .ok_or_else(|| RoadSpecError::UnknownClass(letter.into()))?;
                        (
                            RoadProfile::iso8608(class),
                            &["nmin", "nmax"],
                            "nmin or nmax after a class",
                        )
                    }
                    None => {
                        // Re-read the first item as a key=value pair below.
                        items = spec.split(',').map(str::trim);
                        (
                            RoadProfile {
                                gd_n0: f64::NAN,
                                ..RoadProfile::iso8608(RoadClass::A)
                            },
                            &["gd0", "w", "n0", "nmin", "nmax"],
                            "gd0, w, n0, nmin or nmax",
                        )
                    }
                };
            let mut seen: Vec<&str> = Vec::new();
            for item in items {
                let (key, value) = item
                    .split_once('=')
                    .map(|(k, v)| (k.trim(), v.trim()))
                    .ok_or_else(|| RoadSpecError::Syntax(item.into()))?;
                let key_lc = key.to_ascii_lowercase();
                let Some(&key_static) = keys.iter().find(|k| **k == key_lc) else {
                    return Err(RoadSpecError::UnknownKey {
                        key: key.into(),
                        expected,
                    });
                };
                if seen.contains(&key_static) {
                    return Err(RoadSpecError::DuplicateKey(key.into()));
                }
                seen.push(key_static);
                let v: f64 = value.parse().map_err(|_| RoadSpecError::Syntax(item.into()))?;
                let v = positive(key_static, v)?;
                match key_static {
                    "gd0" => profile.gd_n0 = v,
                    "w" => profile.waviness = v,
                    "n0" => profile.n0 = v,
                    "nmin" => profile.n_min = v,
                    _ => profile.n_max = v,
                }
            }
            if profile.gd_n0.is_nan() {
                return Err(RoadSpecError::MissingGd0);
            }
            profile.validate()?;
            Ok(profile)
        }
    }

    fn split_prefix<'a>(s: &'a str, prefix: &str) -> Option<&'a str> {
        let head = s.get(..prefix.len())?;
        head.eq_ignore_ascii_case(prefix)
            .then(|| s[prefix.len()..].trim())
    }

    // -----------------------------------------------------------------------------------------
    // Random realisations
    // -----------------------------------------------------------------------------------------

    /// SplitMix64 (Steele, Lea and Flood 2014): a tiny, well-mixed, seedable generator.
    #[derive(Debug, Clone)]
    struct SplitMix64(u64);

    impl SplitMix64 {
        fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }

        /// Uniform on [0, 1) with 53 random bits.
        fn next_f64(&mut self) -> f64 {
            (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
        }
    }

    /// One harmonic of a [`Realisation`]: `amplitude · cos(2π n x + phase)`.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Harmonic {
        /// Spatial frequency, cycle/m.
        pub n: f64,
        /// Amplitude, m.
        pub amplitude: f64,
        /// Phase, rad, in `[0, 2π)`.
        pub phase: f64,
    }

    /// A random road profile by harmonic superposition (module documentation).
    #[derive(Debug, Clone, PartialEq)]
    pub struct Realisation {
        harmonics: Vec<Harmonic>,
        dn: f64,
    }

    impl Realisation {
        /// `harmonics` equal bins over the profile's band, phases from `seed`.
        pub fn new(profile: &RoadProfile, harmonics: usize, seed: u64) -> Result<Self, RoadError> {
            profile.validate()?;
            if harmonics == 0 {
                return Err(RoadError::NoHarmonics);
            }
            let dn = (profile.n_max - profile.n_min) / harmonics as f64;
            let mut rng = SplitMix64(seed);
            let harmonics = (0..harmonics)
                .map(|k| {
                    let lo = profile.n_min + k as f64 * dn;
                    let hi = if k + 1 == harmonics {
                        profile.n_max
                    } else {
                        lo + dn
                    };
                    Harmonic {
                        n: 0.5 * (lo + hi),
                        amplitude: (2.0 * profile.band_variance(lo, hi)).sqrt(),
                        phase: 2.0 * PI * rng.next_f64(),
                    }
                })
                .collect();
            Ok(Realisation { harmonics, dn })
        }

        /// The harmonics, by increasing spatial frequency.
        pub fn harmonics(&self) -> &[Harmonic] {
            &self.harmonics
        }

        /// The bin width Δn, cycle/m.
        pub fn spacing(&self) -> f64 {
            self.dn
        }

        /// The length after which the harmonics realign, `1/Δn`, m.
        pub fn repeat_length_m(&self) -> f64 {
            1.0 / self.dn
        }

        /// The variance `Σ A_k²/2`, m² (equal to the profile's band variance).
        pub fn variance(&self) -> f64 {
            self.harmonics
                .iter()
                .map(|h| 0.5 * h.amplitude * h.amplitude)
                .sum()
        }

        /// The elevation at `x` (m), m.
        pub fn elevation(&self, x: f64) -> f64 {
            self.harmonics
                .iter()
                .map(|h| h.amplitude * (2.0 * PI * h.n * x + h.phase).cos())
                .sum()
        }

        /// The slope `dz/dx` at `x`, m/m (the contact's `ṙ` is `V dz/dx`).
        pub fn slope(&self, x: f64) -> f64 {
            self.harmonics
                .iter()
                .map(|h| -2.0 * PI * h.n * h.amplitude * (2.0 * PI * h.n * x + h.phase).sin())
                .sum()
        }

        /// Elevations at `x0 + i dx`, `i = 0 … count−1`, m, by the harmonic sum (see
        /// [`Realisation::sample_with_slope`], which this shares its loop with).
        pub fn sample(&self, x0: f64, dx: f64, count: usize) -> Vec<f64> {
            let mut z = vec![0.0; count];
            self.harmonic_sum(x0, dx, &mut z, None);
            z
        }

        /// Elevations (m) and slopes `dz/dx` (m/m) at `x0 + i dx`, `i = 0 … count−1`, by the
        /// harmonic sum: the reference the FFT synthesis ([`GridRealisation`]) is checked
        /// against. A phasor recurrence per harmonic (re-anchored every 256 samples, so
        /// rounding cannot accumulate) makes the cost a few multiplications per harmonic and
        /// sample: `O(harmonics × count)`.
        pub fn sample_with_slope(&self, x0: f64, dx: f64, count: usize) -> (Vec<f64>, Vec<f64>) {
            let mut z = vec![0.0; count];
            let mut s = vec![0.0; count];
            self.harmonic_sum(x0, dx, &mut z, Some(&mut s));
            (z, s)
        }

        /// Adds every harmonic's elevation at `x0 + i dx` to `z[i]` and, if given, its slope to
        /// `slope[i]` (which must be as long as `z`; extra entries are left alone).
        fn harmonic_sum(&self, x0: f64, dx: f64, z: &mut [f64], mut slope: Option<&mut [f64]>) {
            const ANCHOR: usize = 256;
            for h in &self.harmonics {
                let k = 2.0 * PI * h.n;
                let (a, ka) = (h.amplitude, k * h.amplitude);
                let (sin_step, cos_step) = (k * dx).sin_cos();
                let rotate =
                    |re: f64, im: f64| (re * cos_step - im * sin_step, re * sin_step + im * cos_step);
                for (block, zs) in z.chunks_mut(ANCHOR).enumerate() {
                    let start = block * ANCHOR;
                    let (mut im, mut re) = (k * (x0 + start as f64 * dx) + h.phase).sin_cos();
                    match slope
                        .as_deref_mut()
                        .and_then(|s| s.get_mut(start..start + zs.len()))
                    {
                        Some(ss) => {
                            for (zi, si) in zs.iter_mut().zip(ss) {
                                *zi += a * re;
                                *si -= ka * im;
                                (re, im) = rotate(re, im);
                            }
                        }
                        None => {
                            for zi in zs {
                                *zi += a * re;
                                (re, im) = rotate(re, im);
                            }
                        }
                    }
                }
            }
        }

        /// The realisation sampled at `x0 + i dx` as a [`SampledProfile`] (linear
        /// interpolation in between; see the module documentation for the choice of `dx`).
        pub fn sampled(&self, x0: f64, dx: f64, count: usize) -> Option<SampledProfile> {
            if !(dx > 0.0 && dx.is_finite() && x0.is_finite()) || count < 2 {
                return None;
            }
            let distance = (0..count).map(|i| x0 + i as f64 * dx).collect();
            SampledProfile::from_points(distance, self.sample(x0, dx, count)).ok()
        }
    }

    // -----------------------------------------------------------------------------------------
    // Realisations on an FFT grid
    // -----------------------------------------------------------------------------------------

    /// A sampling grid for FFT synthesis: sample spacing `dx` (m) and transform length `N`,
    /// whose bins are `Δn = 1/(N dx)` cycle/m wide and whose Nyquist frequency is `1/(2 dx)`
    /// (module documentation, "Synthesis by FFT").
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct FftGrid {
        dx: f64,
        len: usize,
    }

    impl FftGrid {
        /// The grid of `len` samples `dx` metres apart (`dx` positive and finite). Whether it
        /// suits a profile is checked by [`Realisation::on_grid`].
        pub fn new(dx: f64, len: usize) -> Result<Self, RoadError> {
            Ok(FftGrid {
                dx: positive("dx", dx)?,
                len,
            })
        }

        /// The shortest grid of spacing `dx` with a fast transform length
        /// ([`FftGrid::fast_len`]) of at least `min_len` samples that also suits `profile`:
        /// `Δn ≤ n_min`, so no bin reaches zero frequency. `None` if no such length fits in a
        /// `usize`, or `dx` is not positive and finite.
        pub fn at_least(profile: &RoadProfile, dx: f64, min_len: usize) -> Option<Self> {
            let dx = positive("dx", dx).ok()?;
            let coarsest = (1.0 / (profile.n_min * dx)).ceil();
            if coarsest.is_nan() || coarsest >= usize::MAX as f64 {
                return None;
            }
            let len = FftGrid::fast_len(min_len.max(coarsest as usize))?;
            Some(FftGrid { dx, len })
        }

        /// The smallest even length `≥ min` whose prime factors are 2, 3 and 5 (which the FFT
        /// transforms fastest; a real transform of even length `N` is a complex one of `N/2`),
        /// or `None` past `usize::MAX`.
        pub fn fast_len(min: usize) -> Option<usize> {
            let half = (min as u128).div_ceil(2).max(1);
            // The least 5-smooth number ≥ half (found among the candidates 2^a 3^b 5^c with the
            // least power of two that reaches `half`; u128 cannot overflow here).
            let mut best = u128::MAX;
            let mut p5: u128 = 1;
            loop {
                let mut p35 = p5;
                loop {
                    let mut m = p35;
                    while m < half {
                        m *= 2;
                    }
                    best = best.min(m);
                    if p35 >= half {
                        break;
                    }
                    p35 *= 3;
                }
                if p5 >= half {
                    break;
                }
                p5 *= 5;
            }
            usize::try_from(2 * best).ok()
        }

        /// The largest even length `≤ max` whose prime factors are 2, 3 and 5, or `None` if
        /// `max < 2`.
        pub fn fast_len_at_most(max: usize) -> Option<usize> {
            let half = (max / 2) as u128;
            if half == 0 {
                return None;
            }
            let mut best: u128 = 1;
            let mut p5: u128 = 1;
            while p5 <= half {
                let mut p35 = p5;
                while p35 <= half {
                    let mut m = p35;
                    while 2 * m <= half {
                        m *= 2;
                    }
                    best = best.max(m);
                    p35 *= 3;
                }
                p5 *= 5;
            }
            // 2 best ≤ 2 half ≤ max.
            usize::try_from(2 * best).ok()
        }

        /// Sample spacing, m.
        pub fn dx(&self) -> f64 {
            self.dx
        }

        /// Transform length N (samples in one period).
        pub fn len(&self) -> usize {
            self.len
        }

        /// Whether the grid has no samples.
        pub fn is_empty(&self) -> bool {
            self.len == 0
        }

        /// Bin width `Δn = 1/(N dx)`, cycle/m.
        pub fn spacing(&self) -> f64 {
            1.0 / (self.len as f64 * self.dx)
        }

        /// Period `N dx`, m: a profile on this grid repeats exactly after it.
        pub fn period_m(&self) -> f64 {
            self.len as f64 * self.dx
        }

        /// Nyquist frequency `1/(2 dx)`, cycle/m.
        pub fn nyquist(&self) -> f64 {
            0.5 / self.dx
        }
    }

    /// A [`Realisation`] whose harmonics lie on an [`FftGrid`]'s bins, so that its samples on
    /// the grid are an inverse real FFT (module documentation, "Synthesis by FFT"). Build with
    /// [`Realisation::on_grid`]; sample with [`GridRealisation::synthesiser`].
    #[derive(Debug, Clone, PartialEq)]
    pub struct GridRealisation {
        realisation: Realisation,
        grid: FftGrid,
        first_bin: usize,
    }

    impl Realisation {
        /// The realisation of `profile` on `grid`'s bins: harmonic `m` at `n_m = m Δn`
        /// (`Δn = 1/(N dx)`), for every bin `[(m−½)Δn, (m+½)Δn]` that overlaps the band, with
        /// amplitude `√(2 ∫ Gd dn)` over the bin's overlap with the band (so `Σ A_m²/2` is the
        /// band variance exactly) and phases from `seed` in bin order, as [`Realisation::new`].
        ///
        /// Errors: an invalid profile; a grid too coarse for the band, `Δn > n_min`, whose
        /// lowest bin would hold zero frequency ([`RoadError::CoarseGrid`]); a band above the
        /// grid's Nyquist frequency `1/(2dx)` ([`RoadError::AboveNyquist`]).
        pub fn on_grid(
            profile: &RoadProfile,
            grid: FftGrid,
            seed: u64,
        ) -> Result<GridRealisation, RoadError> {
            profile.validate()?;
            positive("dx", grid.dx)?;
            let dn = grid.spacing();
            if dn.is_nan() || dn > profile.n_min {
                return Err(RoadError::CoarseGrid {
                    spacing: dn,
                    n_min: profile.n_min,
                });
            }
            if profile.n_max > grid.nyquist() {
                return Err(RoadError::AboveNyquist {
                    n_max: profile.n_max,
                    nyquist: grid.nyquist(),
                });
            }
            // Bin m overlaps (n_min, n_max) iff (m + ½)Δn > n_min and (m − ½)Δn < n_max; with
            // Δn ≤ n_min the first is m ≥ 1, and with n_max ≤ 1/(2dx) the last is m ≤ N/2.
            let first = ((profile.n_min / dn - 0.5).floor() + 1.0).max(1.0) as usize;
            let last = (((profile.n_max / dn + 0.5).ceil() - 1.0) as usize).min(grid.len / 2);
            let mut rng = SplitMix64(seed);
            let harmonics = (first..=last)
                .map(|m| {
                    let centre = m as f64;
                    Harmonic {
                        n: centre * dn,
                        amplitude: (2.0 * profile.band_variance((centre - 0.5) * dn, (centre + 0.5) * dn))
                            .sqrt(),
                        phase: 2.0 * PI * rng.next_f64(),
                    }
                })
                .collect::<Vec<_>>();
            if harmonics.is_empty() {
                return Err(RoadError::NoHarmonics);
            }
            Ok(GridRealisation {
                realisation: Realisation { harmonics, dn },
                grid,
                first_bin: first,
            })
        }
    }

    // -----------------------------------------------------------------------------------------
    // Two wheel tracks
    // -----------------------------------------------------------------------------------------

    /// The wavinesses `w` for which [`isotropic_coherence`] is evaluated (`ν = w/2` from 0.25
    /// to 4).
    pub const COHERENCE_WAVINESS: core::ops::RangeInclusive<f64> = 0.5..=8.0;

    /// The coherence `γ(n) = G_lr(n) / G(n)` of two parallel tracks `track_m` apart on an
    /// **isotropic** surface (Dodds and Robson, "The description of road surface roughness",
    /// J. Sound Vib. 31(2), 175–183, 1973) whose tracks have the ISO 8608 law `G ∝ n^−w`.
    ///
    /// Isotropy means a two-dimensional PSD `S(κ)` of the wavenumber's magnitude alone; a track
    /// is its line integral `G(n) = ∫ S(√(n² + m²)) dm`, which gives `G ∝ n^−w` for
    /// `S ∝ κ^−(w+1)`, and two tracks `B` apart have the cross-spectrum
    /// `G_lr(n) = ∫ S(√(n² + m²)) cos(2π m B) dm` — real, so `γ` is the normalised
    /// cross-spectrum (its square is the usual coherence `|G_lr|²/(G_ll G_rr)`). With
    /// `∫₀^∞ cos(a t)(t² + n²)^−(ν+½) dt = √π (a/2n)^ν K_ν(a n)/Γ(ν + ½)`, `ν = w/2`:
    ///
    /// `γ(n) = x^ν K_ν(x) / (2^{ν−1} Γ(ν))`, `x = 2π n B`
    ///
    /// — for the ISO waviness `w = 2`, `γ = x K₁(x)`. `γ(0) = 1`, and `γ` falls monotonically
    /// to 0 as `x` grows: short waves are uncorrelated between the tracks. Evaluated as
    /// `∫ u^{ν−1} e^{−u − x²/4u} du / ∫ u^{ν−1} e^{−u} du` (the integral form
    /// `x^ν K_ν(x) = 2^{ν−1} ∫₀^∞ u^{ν−1} e^{−u − x²/(4u)} du`), both by the trapezoidal rule
    /// in `ln u`, whose error for these smooth, doubly exponentially decaying integrands is far
    /// below 1e-12. A negative or NaN argument gives NaN, and so does a waviness outside
    /// [`COHERENCE_WAVINESS`] (ISO 8608's is 2; measured roads lie within 1.5–3.5), which keeps
    /// the rule's work bounded: at most about 5 300 points. `x = ∞` (an infinite width, or a
    /// product `n B` beyond the largest double) is the limit `γ = 0`: tracks that far apart
    /// are uncorrelated.
    pub fn isotropic_coherence(n: f64, track_m: f64, waviness: f64) -> f64 {
        let x = 2.0 * PI * n * track_m;
        if !(x >= 0.0 && COHERENCE_WAVINESS.contains(&waviness)) {
            return f64::NAN;
        }
        if x == f64::INFINITY {
            return 0.0;
        }
        let nu = waviness / 2.0;
        let quarter_x2 = 0.25 * x * x;
        // s = ln u from where u^ν = e^{νs} is below e^−40 to where u^ν e^{−u} is below e^−40
        // (u = 55 + 10ν: e^{-50} at ν = 1, e^{-76} at ν = 4).
        let (lo, hi, h) = (-40.0 / nu, (55.0 + 10.0 * nu).ln(), 1.0 / 32.0);
        let steps = ((hi - lo) / h).ceil() as usize;
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..=steps {
            let s = lo + i as f64 * h;
            let u = s.exp();
            let base = (nu * s - u).exp();
            let weight = if i == 0 || i == steps { 0.5 } else { 1.0 };
            den += weight * base;
            num += weight * base * (-quarter_x2 / u).exp();
        }
        (num / den).clamp(0.0, 1.0)
    }

    impl GridRealisation {
        /// The same realisation with every harmonic's amplitude multiplied by `factor(n)`, so
        /// that its PSD is `factor² · Gd` (at the bins' centres): the in-phase and anti-phase
        /// parts of a two-track road, `√((1 ± γ)/2)`.
        pub fn scaled(mut self, factor: impl Fn(f64) -> f64) -> GridRealisation {
            for h in &mut self.realisation.harmonics {
                h.amplitude *= factor(h.n);
            }
            self
        }

        /// A linear combination of realisations on one grid, harmonic by harmonic: harmonic `k`
        /// of the result is `Σ_m weight(k, m) C_{m,k}` with `C = A e^{iφ}` the harmonics of
        /// `parts[m]` (amplitude and phase of the complex sum). Correlated profiles — a road's
        /// wheel tracks — are combinations of independent realisations by a factor of their
        /// coherence matrix. `None` if the parts are not on the same grid and bins (or there are
        /// none).
        pub fn combined(
            parts: &[&GridRealisation],
            weight: impl Fn(usize, usize) -> f64,
        ) -> Option<GridRealisation> {
            let first = parts.first()?;
            let len = first.realisation.harmonics.len();
            if parts.iter().any(|p| {
                p.grid != first.grid || p.first_bin != first.first_bin || p.realisation.harmonics.len() != len
            }) {
                return None;
            }
            let mut out = (*first).clone();
            for (k, h) in out.realisation.harmonics.iter_mut().enumerate() {
                let (mut re, mut im) = (0.0, 0.0);
                for (m, p) in parts.iter().enumerate() {
                    let c = &p.realisation.harmonics[k];
                    let (sin, cos) = c.phase.sin_cos();
                    let a = weight(k, m) * c.amplitude;
                    re += a * cos;
                    im += a * sin;
                }
                h.amplitude = re.hypot(im);
                let phase = im.atan2(re);
                h.phase = if phase < 0.0 { phase + 2.0 * PI } else { phase };
            }
            Some(out)
        }

        /// The realisation (its harmonics, for the harmonic sum and the variance).
        pub fn realisation(&self) -> &Realisation {
            &self.realisation
        }

        /// The grid.
        pub fn grid(&self) -> FftGrid {
            self.grid
        }

        /// The bin index `m` of the first harmonic (`n = m Δn`); harmonic `k` is bin
        /// `first_bin + k`.
        pub fn first_bin(&self) -> usize {
            self.first_bin
        }

        /// A synthesiser: the inverse-FFT plan and buffers, reused for every contact.
        pub fn synthesiser(&self) -> FftSynthesiser<'_> {
            let len = self.grid.len;
            let last = self.first_bin + self.realisation.harmonics.len().saturating_sub(1);
            // The phase transform length M: the shortest even divisor of N whose half exceeds
            // the last bin (so no bin is M's Nyquist bin and none aliases); N itself if none.
            let phase_len = shortest_even_divisor_above(len, 2 * last + 1).unwrap_or(len);
            let mut planner = RealFftPlanner::<f64>::new();
            let plan = planner.plan_fft_inverse(phase_len);
            // C_m/2 = (A_m/2) e^{iφ_m}: half of each harmonic's phasor, as the inverse real
            // transform adds the conjugate bin N − m.
            let half_phasors = self
                .realisation
                .harmonics
                .iter()
                .map(|h| {
                    let (s, c) = h.phase.sin_cos();
                    FftComplex::new(0.5 * h.amplitude * c, 0.5 * h.amplitude * s)
                })
                .collect();
            FftSynthesiser {
                road: self,
                elevation_spectrum: plan.make_input_vec(),
                slope_spectrum: plan.make_input_vec(),
                scratch: plan.make_scratch_vec(),
                phase_len,
                elevation: Vec::new(),
                slope: Vec::new(),
                half_phasors,
                plan,
            }
        }
    }

    /// The shortest even divisor of `n` greater than `min`, if any.
    fn shortest_even_divisor_above(n: usize, min: usize) -> Option<usize> {
        let mut best: Option<usize> = None;
        let mut d = 1;
        while d * d <= n {
            if n.is_multiple_of(d) {
                for m in [d, n / d] {
                    if m.is_multiple_of(2) && m > min && best.is_none_or(|b| m < b) {
                        best = Some(m);
                    }
                }
            }
            d += 1;
        }
        best
    }

    /// Samples a [`GridRealisation`] by inverse real FFT: elevation and slope at
    /// `x0 + i dx` for any `x0` (a contact `d` behind the front one is `x0 = −d`), in `L`
    /// phases of `M` samples (module documentation, "Band-limited, so transformed in phases"),
    /// two transforms per phase, whatever the number of harmonics. The plan and the buffers
    /// are made once ([`GridRealisation::synthesiser`]) and reused.
    pub struct FftSynthesiser<'a> {
        road: &'a GridRealisation,
        /// The inverse real transform of length `M`.
        plan: std::sync::Arc<dyn ComplexToReal<f64>>,
        half_phasors: Vec<FftComplex<f64>>,
        elevation_spectrum: Vec<FftComplex<f64>>,
        slope_spectrum: Vec<FftComplex<f64>>,
        scratch: Vec<FftComplex<f64>>,
        /// The phase transform length `M`.
        phase_len: usize,
        /// The staging buffers, `L` phases of `M` samples.
        elevation: Vec<f64>,
        slope: Vec<f64>,
    }

    impl fmt::Debug for FftSynthesiser<'_> {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.debug_struct("FftSynthesiser")
                .field("grid", &self.road.grid)
                .field("harmonics", &self.half_phasors.len())
                .field("phase_len", &self.phase_len())
                .finish_non_exhaustive()
        }
    }

    impl FftSynthesiser<'_> {
        /// Bins between exact evaluations of the shift phasor `e^{i2π m Δn x0}` (a recurrence
        /// in between).
        const REANCHOR: usize = 64;

        /// The length `M` of each phase's transform (`N` when the band leaves no shorter one).
        pub fn phase_len(&self) -> usize {
            self.phase_len
        }

        /// Elevations (m) and slopes `dz/dx` (m/m) at `x0 + i dx`, `i = 0 … count−1`: equal
        /// to [`Realisation::sample_with_slope`] of the grid realisation to rounding (the
        /// shift by `x0` is exact, not interpolated). Past one period (`count > N`) the
        /// samples repeat exactly. A non-finite `x0` gives NaN samples.
        pub fn sample(&mut self, x0: f64, count: usize) -> (Vec<f64>, Vec<f64>) {
            let (mut elevation, mut slope) = (vec![0.0; count], vec![0.0; count]);
            self.sample_into(x0, &mut elevation, &mut slope);
            (elevation, slope)
        }

        /// [`FftSynthesiser::sample`] into the caller's buffers: `elevation.len()` samples
        /// (`slope` as long; if it is not, both are filled with NaN).
        pub fn sample_into(&mut self, x0: f64, elevation: &mut [f64], slope: &mut [f64]) {
            let len = self.road.grid.len;
            if !x0.is_finite() || elevation.len() != slope.len() || len == 0 {
                elevation.fill(f64::NAN);
                slope.fill(f64::NAN);
                return;
            }
            if elevation.len() <= len {
                self.period_into(x0, elevation, slope);
                return;
            }
            let (mut e, mut s) = (vec![0.0; len], vec![0.0; len]);
            self.period_into(x0, &mut e, &mut s);
            for (out, period) in [(elevation, &e), (slope, &s)] {
                for chunk in out.chunks_mut(len) {
                    chunk.copy_from_slice(&period[..chunk.len()]);
                }
            }
        }

        /// The first `elevation.len()` (at most `N`) samples from `x0`: each phase `r`
        /// transformed into its row of the staging buffers (`L` rows of `M`), then read out
        /// column by column (`x_{r+Lp}` is row `r`, column `p`).
        fn period_into(&mut self, x0: f64, elevation: &mut [f64], slope: &mut [f64]) {
            let m = self.phase_len();
            let phases = self.road.grid.len / m;
            if phases == 1 && elevation.len() == m {
                self.transform(x0, elevation, slope);
                return;
            }
            let dx = self.road.grid.dx;
            let (mut stage_e, mut stage_s) = (
                std::mem::take(&mut self.elevation),
                std::mem::take(&mut self.slope),
            );
            stage_e.resize(phases * m, 0.0);
            stage_s.resize(phases * m, 0.0);
            let rows = phases.min(elevation.len());
            for (r, (e, s)) in stage_e
                .chunks_exact_mut(m)
                .zip(stage_s.chunks_exact_mut(m))
                .take(rows)
                .enumerate()
            {
                self.transform(x0 + r as f64 * dx, e, s);
            }
            for (out, stage) in [(elevation, &stage_e), (slope, &stage_s)] {
                for (p, column) in out.chunks_mut(phases).enumerate() {
                    for (r, v) in column.iter_mut().enumerate() {
                        *v = stage[r * m + p];
                    }
                }
            }
            (self.elevation, self.slope) = (stage_e, stage_s);
        }

        /// Fills the spectra for the start `x0` and transforms them into one phase, `M`
        /// samples `N/M · dx` apart, in `elevation` and `slope` (`M` each).
        fn transform(&mut self, x0: f64, elevation: &mut [f64], slope: &mut [f64]) {
            let grid = self.road.grid;
            let dn = grid.spacing();
            let len = self.phase_len();
            let first = self.road.first_bin;
            // e^{i2π m Δn x0} = e^{i2π m f} with f = x0 Δn reduced to [−½, ½] (exact: m is an
            // integer), so the phase stays small however far x0 is.
            let f = x0 * dn;
            let f = f - f.round();
            let phasor = |m: usize| {
                let t = m as f64 * f;
                let (s, c) = (2.0 * PI * (t - t.round())).sin_cos();
                FftComplex::new(c, s)
            };
            let step = phasor(1);
            self.elevation_spectrum.fill(FftComplex::new(0.0, 0.0));
            self.slope_spectrum.fill(FftComplex::new(0.0, 0.0));
            let bins = self.half_phasors.len();
            for chunk_start in (0..bins).step_by(Self::REANCHOR) {
                let mut rot = phasor(first + chunk_start);
                let end = (chunk_start + Self::REANCHOR).min(bins);
                for k in chunk_start..end {
                    let m = first + k;
                    let x = self.half_phasors[k] * rot;
                    rot *= step;
                    // d/dx e^{i2πnx} = i2πn e^{i2πnx}: the slope's bin is i2πn times the
                    // elevation's.
                    let w = 2.0 * PI * m as f64 * dn;
                    let s = FftComplex::new(-w * x.im, w * x.re);
                    if 2 * m == len {
                        // The Nyquist bin has no conjugate partner and must be real: the
                        // harmonic is A cos(πi + θ) = Re(C)(−1)^i at the samples, C = 2x.
                        self.elevation_spectrum[m] = FftComplex::new(2.0 * x.re, 0.0);
                        self.slope_spectrum[m] = FftComplex::new(2.0 * s.re, 0.0);
                    } else {
                        self.elevation_spectrum[m] = x;
                        self.slope_spectrum[m] = s;
                    }
                }
            }
            for (spectrum, out) in [
                (&mut self.elevation_spectrum, elevation),
                (&mut self.slope_spectrum, slope),
            ] {
                // The lengths are the plan's own and the end bins are real, so this cannot
                // fail; if it did, the samples are NaN rather than wrong.
                if self
                    .plan
                    .process_with_scratch(spectrum, out, &mut self.scratch)
                    .is_err()
                {
                    out.fill(f64::NAN);
                }
            }
        }
    }

    // -----------------------------------------------------------------------------------------
    // Sampled (measured) profiles
    // -----------------------------------------------------------------------------------------

    /// What is wrong with a profile's points.
    #[derive(Debug, Clone, PartialEq)]
    pub enum ProfileErrorKind {
        /// A row without exactly two fields.
        FieldCount {
            /// Fields found.
            found: usize,
        },
        /// A field that is not a finite number.
        NotANumber {
            /// `"distance"` or `"elevation"`.
            column: &'static str,
            /// The text.
            text: String,
        },
        /// A distance not greater than the previous one.
        NotIncreasing {
            /// Previous distance, m.
            previous: f64,
            /// This distance, m.
            distance: f64,
        },
        /// Fewer than two points.
        TooFewPoints {
            /// Points found.
            found: usize,
        },
        /// Different numbers of distances and elevations.
        LengthMismatch {
            /// Distances.
            distances: usize,
            /// Elevations.
            elevations: usize,
        },
    }

    /// An error reading or building a [`SampledProfile`], with the 1-based line (CSV) or point
    /// index (from points) it was found at; 0 when it concerns the whole input.
    #[derive(Debug, Clone, PartialEq)]
    pub struct ProfileError {
        /// Line of the CSV text (1-based), or index of the point; 0 for the whole input.
        pub line: usize,
        /// What is wrong.
        pub kind: ProfileErrorKind,
    }

    impl fmt::Display for ProfileError {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            if self.line > 0 {
                write!(f, "line {}: ", self.line)?;
            }
            match &self.kind {
                ProfileErrorKind::FieldCount { found } => {
                    write!(f, "expected 2 fields 'distance_m,elevation_m', found {found}")
                }
                ProfileErrorKind::NotANumber { column, text } => {
                    write!(f, "{column} '{text}' is not a finite number (metres)")
                }
                ProfileErrorKind::NotIncreasing { previous, distance } => write!(
                    f,
                    "distance {distance} m does not increase on the previous {previous} m \
                     (distances must increase strictly)"
                ),
                ProfileErrorKind::TooFewPoints { found } => {
                    write!(f, "a profile needs at least 2 points, found {found}")
                }
                ProfileErrorKind::LengthMismatch {
                    distances,
                    elevations,
                } => write!(f, "{distances} distances but {elevations} elevations"),
            }
        }
    }

    impl std::error::Error for ProfileError {}

    /// A position outside a profile's range.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct OutOfRange {
        /// The position asked for, m.
        pub x: f64,
        /// The profile's first and last distance, m.
        pub range: (f64, f64),
    }

    impl fmt::Display for OutOfRange {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(
                f,
                "position {} m is outside the profile, which covers {} m to {} m",
                self.x, self.range.0, self.range.1
            )
        }
    }

    impl std::error::Error for OutOfRange {}

    /// A profile given by points `(x_i, z_i)` (m) with strictly increasing `x`, linearly
    /// interpolated.
    #[derive(Debug, Clone, PartialEq)]
    pub struct SampledProfile {
        distance: Vec<f64>,
        elevation: Vec<f64>,
    }

    impl SampledProfile {
        /// From distances and elevations, m.
        pub fn from_points(distance: Vec<f64>, elevation: Vec<f64>) -> Result<Self, ProfileError> {
            if distance.len() != elevation.len() {
                return Err(ProfileError {
                    line: 0,
                    kind: ProfileErrorKind::LengthMismatch {
                        distances: distance.len(),
                        elevations: elevation.len(),
                    },
                });
            }
            for (i, (&x, &z)) in distance.iter().zip(&elevation).enumerate() {
                for (column, v) in [("distance", x), ("elevation", z)] {
                    if !v.is_finite() {
                        return Err(ProfileError {
                            line: i + 1,
                            kind: ProfileErrorKind::NotANumber {
                                column,
                                text: v.to_string(),
                            },
                        });
                    }
                }
                if i > 0 && x <= distance[i - 1] {
                    return Err(ProfileError {
                        line: i + 1,
                        kind: ProfileErrorKind::NotIncreasing {
                            previous: distance[i - 1],
                            distance: x,
                        },
                    });
                }
            }
            if distance.len() < 2 {
                return Err(ProfileError {
                    line: 0,
                    kind: ProfileErrorKind::TooFewPoints {
                        found: distance.len(),
                    },
                });
            }
            Ok(SampledProfile { distance, elevation })
        }

        /// Reads CSV text `distance_m,elevation_m`, one point a line, metres. `#` starts a
        /// comment to the end of the line; blank lines are skipped; the first remaining line
        /// is a header (and skipped) if its first field is not a number. Errors carry the
        /// 1-based line number.
        pub fn parse_csv(text: &str) -> Result<Self, ProfileError> {
            let mut distance = Vec::new();
            let mut elevation = Vec::new();
            let mut first = true;
            for (i, raw) in text.lines().enumerate() {
                let line_no = i + 1;
                let line = raw.split('#').next().unwrap_or_default().trim();
                if line.is_empty() {
                    continue;
                }
                let fields: Vec<&str> = line.split(',').map(str::trim).collect();
                let is_first = core::mem::replace(&mut first, false);
                if is_first && fields[0].parse::<f64>().is_err() {
                    continue; // header
                }
                let err = |kind| ProfileError { line: line_no, kind };
                if fields.len() != 2 {
                    return Err(err(ProfileErrorKind::FieldCount { found: fields.len() }));
                }
                let mut values = [0.0; 2];
                for (k, column) in ["distance", "elevation"].into_iter().enumerate() {
                    values[k] = fields[k]
                        .parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| {
                            err(ProfileErrorKind::NotANumber {
                                column,
                                text: fields[k].into(),
                            })
                        })?;
                }
                if let Some(&previous) = distance.last()
                    && values[0] <= previous
                {
                    return Err(err(ProfileErrorKind::NotIncreasing {
                        previous,
                        distance: values[0],
                    }));
                }
                distance.push(values[0]);
                elevation.push(values[1]);
            }
            if distance.len() < 2 {
                return Err(ProfileError {
                    line: 0,
                    kind: ProfileErrorKind::TooFewPoints {
                        found: distance.len(),
                    },
                });
            }
            Ok(SampledProfile { distance, elevation })
        }

        /// The distances, m.
        pub fn distances(&self) -> &[f64] {
            &self.distance
        }

        /// The elevations, m.
        pub fn elevations(&self) -> &[f64] {
            &self.elevation
        }

        /// First and last distance, m.
        pub fn range(&self) -> (f64, f64) {
            (self.distance[0], self.distance[self.distance.len() - 1])
        }

        /// The segment `i` with `x_i ≤ x ≤ x_{i+1}`, or `None` outside the range.
        fn segment(&self, x: f64) -> Option<usize> {
            let (a, b) = self.range();
            if !(x >= a && x <= b) {
                return None;
            }
            let i = self.distance.partition_point(|&d| d <= x);
            Some(i.clamp(1, self.distance.len() - 1) - 1)
        }

        /// The linearly interpolated elevation at `x` (m), or `None` outside the range.
        pub fn elevation(&self, x: f64) -> Option<f64> {
            let i = self.segment(x)?;
            let (x0, x1) = (self.distance[i], self.distance[i + 1]);
            let (z0, z1) = (self.elevation[i], self.elevation[i + 1]);
            Some(z0 + (z1 - z0) * (x - x0) / (x1 - x0))
        }

        /// The slope of the interpolant at `x` (that of the segment holding it; at a point the
        /// following segment's), m/m, or `None` outside the range.
        pub fn slope(&self, x: f64) -> Option<f64> {
            let i = self.segment(x)?;
            Some((self.elevation[i + 1] - self.elevation[i]) / (self.distance[i + 1] - self.distance[i]))
        }

        /// Elevations at the given positions, or the first position outside the range.
        pub fn resample(&self, positions: &[f64]) -> Result<Vec<f64>, OutOfRange> {
            positions
                .iter()
                .map(|&x| {
                    self.elevation(x).ok_or(OutOfRange {
                        x,
                        range: self.range(),
                    })
                })
                .collect()
        }

        /// Elevations at `x0 + i dx`, `i = 0 … count−1`.
        pub fn resample_uniform(&self, x0: f64, dx: f64, count: usize) -> Result<Vec<f64>, OutOfRange> {
            let positions: Vec<f64> = (0..count).map(|i| x0 + i as f64 * dx).collect();
            self.resample(&positions)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The recurrence against one direct evaluation per point, over a long sweep with large
    /// phases (up to ~600 rad), to 1e-12 relative; and it must hit the grid points exactly
    /// where it re-seeds.
    #[test]
    fn uniform_phasors_match_direct_evaluation() {
        let delays = [0.0, 0.19, 0.27, 0.57, 0.65, 1.1];
        let (w0, dw) = (2.0 * PI * 0.5, 2.0 * PI * 79.5 / 1999.0);
        let mut rec = UniformPhasors::new(w0, dw, &delays);
        let mut worst = 0.0_f64;
        for n in 0..5000 {
            let w = w0 + n as f64 * dw;
            assert_eq!(rec.omega(), w);
            let u = rec.next_phasors();
            for (j, &tau) in delays.iter().enumerate() {
                let exact = Complex::new(cos(w * tau), -sin(w * tau));
                worst = worst.max((u[j] - exact).norm());
            }
        }
        assert!(worst < 1e-12, "worst deviation {worst}");
    }

    /// The roughness bounds against the closed form for w = 2, `σ² = G0 n0² (1/n_min − 1/n_max)`:
    /// ISO 8608 class H passes with σ ≈ 0.487 m; a spectrum whose σ is just above the bound,
    /// one whose integral overflows (`gd0 = 1e300`) and one that is NaN (`w = 1e3`) are refused.
    #[test]
    fn the_roughness_bound_follows_the_band_variance() {
        let h = RoadProfile::iso8608(RoadClass::H);
        let closed = (h.gd_n0 * h.n0 * h.n0 * (1.0 / h.n_min - 1.0 / h.n_max)).sqrt();
        assert!((h.band_variance(h.n_min, h.n_max).sqrt() - closed).abs() < 1e-12 * closed);
        assert!((closed - 0.487).abs() < 1e-3, "{closed}");
        assert_eq!(h.validate(), Ok(()));
        // σ scales as √G0: the G0 putting σ at 1.001 × the bound is refused, 0.999 × passes.
        for (factor, ok) in [(0.999, true), (1.001, false)] {
            let g = h.gd_n0 * (factor * MAX_RMS_ELEVATION / closed).powi(2);
            let p = RoadProfile { gd_n0: g, ..h };
            assert_eq!(p.validate().is_ok(), ok, "factor {factor}");
        }
        for p in [
            RoadProfile { gd_n0: 1e300, ..h },
            RoadProfile { waviness: 1e3, ..h },
        ] {
            assert!(matches!(p.validate(), Err(RoadError::TooRough { .. })), "{p:?}");
        }
        // And the lower bound on class A (σ ≈ 3.8 mm), the same way.
        let a = RoadProfile::iso8608(RoadClass::A);
        let sigma_a = (a.gd_n0 * a.n0 * a.n0 * (1.0 / a.n_min - 1.0 / a.n_max)).sqrt();
        assert!((sigma_a - 3.8e-3).abs() < 1e-4, "{sigma_a}");
        for (factor, ok) in [(1.001, true), (0.999, false)] {
            let g = a.gd_n0 * (factor * MIN_RMS_ELEVATION / sigma_a).powi(2);
            assert_eq!(
                RoadProfile { gd_n0: g, ..a }.validate().is_ok(),
                ok,
                "factor {factor}"
            );
        }
        let denormal = RoadProfile { gd_n0: 4e-324, ..a };
        assert!(matches!(denormal.validate(), Err(RoadError::TooSmooth { .. })));
    }

    /// The waviness-2 fast path against the general power law.
    #[test]
    fn square_law_matches_the_power_law() {
        let p = RoadProfile::new(16e-6, 2.0).unwrap();
        for i in 0..1000 {
            let n = 0.011 * 1.01_f64.powi(i);
            let general = p.gd_n0 * ComplexField::powf(n / p.n0, -p.waviness);
            assert!((p.gd_law(n) / general - 1.0).abs() < 1e-15, "n = {n}");
        }
    }

    #[test]
    fn class_letters_round_trip() {
        for c in RoadClass::ALL {
            assert_eq!(RoadClass::from_letter(c.letter()), Some(c));
            assert_eq!(RoadClass::from_letter(c.letter().to_ascii_lowercase()), Some(c));
        }
        assert_eq!(RoadClass::from_letter('I'), None);
        assert_eq!(RoadClass::from_letter('@'), None);
    }

    #[test]
    fn band_variance_is_additive_and_handles_unit_waviness() {
        let p = RoadProfile::new(1e-4, 2.0).unwrap();
        let whole = p.variance();
        let split = p.band_variance(0.0, 0.3) + p.band_variance(0.3, 10.0);
        assert!((whole - split).abs() < 1e-14 * whole);
        // w = 1: ∫ G0 n0/n dn = G0 n0 ln(b/a).
        let p1 = RoadProfile::new(1e-4, 1.0).unwrap();
        let exact = 1e-4 * 0.1 * (N_MAX_DEFAULT / N_MIN_DEFAULT).ln();
        assert!((p1.variance() - exact).abs() < 1e-14);
        let near = RoadProfile::new(1e-4, 1.0 + 1e-9).unwrap();
        assert!((near.variance() / exact - 1.0).abs() < 1e-8);
    }

    /// The coherence of two tracks on an isotropic surface against (a) the tabulated Bessel
    /// function for `w = 2`, `γ = x K₁(x)` (Abramowitz and Stegun, Table 9.8:
    /// `K₁(1) = 0.6019072302`, `K₁(2) = 0.1398658818`), and (b) its definition, the line
    /// integrals of the two-dimensional spectrum `S ∝ κ^−(w+1)` computed here by a different
    /// quadrature (`m = n sinh t`): `∫ cosh^−w(t) cos(2π n B sinh t) dt / ∫ cosh^−w(t) dt`.
    #[test]
    #[cfg(feature = "std")]
    fn isotropic_coherence_matches_bessel_values_and_the_line_integral() {
        let b = 1.0 / (2.0 * PI); // x = n
        assert!((isotropic_coherence(1.0, b, 2.0) - 0.6019072302).abs() < 2e-10);
        assert!((isotropic_coherence(2.0, b, 2.0) - 2.0 * 0.1398658818).abs() < 2e-10);
        assert_eq!(isotropic_coherence(0.0, 1.8, 2.0), 1.0);
        assert!(isotropic_coherence(-1.0, 1.8, 2.0).is_nan());
        assert!(isotropic_coherence(f64::NAN, 1.8, 2.0).is_nan());
        // Far-apart tracks are uncorrelated, up to and past the double's range of n B (issue 24
        // item 9: 1e308 gave NaN above 0.16 cycle/m, whose harmonics were then dropped).
        assert_eq!(isotropic_coherence(0.1, 1e300, 2.0), 0.0);
        assert_eq!(isotropic_coherence(0.2, 1e308, 2.0), 0.0);
        assert_eq!(isotropic_coherence(0.2, f64::INFINITY, 2.0), 0.0);
        // Outside the evaluated wavinesses: NaN at once (the rule's work would grow as 1/w).
        for w in [1e-300, 1e-3, 0.49, 8.01, 1e300, f64::NAN] {
            assert!(isotropic_coherence(0.1, 1.8, w).is_nan(), "w = {w}");
        }
        // (The trapezoidal rule resolves the oscillation where the weight matters: at the step
        // 2.5e-4 it is unresolved only where cosh t > 1100, weight below 1e-6.)
        for w in [1.5, 2.0, 2.5, 3.0, 5.0, 8.0] {
            for n in [0.01, 0.05, 0.1, 0.3, 1.0] {
                let track = 1.8;
                let h = 2.5e-4;
                let (mut num, mut den) = (0.0, 0.0);
                for i in -48_000..=48_000 {
                    let t = i as f64 * h;
                    let weight = t.cosh().powf(-w);
                    den += weight;
                    num += weight * (2.0 * PI * n * track * t.sinh()).cos();
                }
                let direct = num / den;
                let got = isotropic_coherence(n, track, w);
                assert!(
                    (got - direct).abs() < 1e-6,
                    "w = {w}, n = {n}: {got} vs line integral {direct}"
                );
            }
        }
        // Monotone from 1 to 0.
        let mut last = 1.0;
        for i in 1..200 {
            let g = isotropic_coherence(i as f64 * 0.02, 1.8, 2.0);
            assert!(g < last && g > 0.0, "γ at n = {}: {g}", i as f64 * 0.02);
            last = g;
        }
    }
}
