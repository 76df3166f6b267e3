//! The ISO 2631:1978 eight-hour boundaries for vertical (a_z) whole-body vibration, by
//! one-third-octave band, 1–80 Hz.
//!
//! ISO 2631:1978 (and its 1985 revision ISO 2631-1:1985, both withdrawn by ISO 2631-1:1997)
//! gives the **fatigue-decreased proficiency** (FDP) boundary as unweighted r.m.s. acceleration
//! in each one-third-octave band for exposure times from 1 min to 24 h. The **reduced comfort**
//! boundary is the FDP boundary divided by 3.15 (10 dB lower) and the exposure limit is twice
//! it (6 dB higher). For 8 h and vertical vibration the FDP boundary is 0.315 m/s² on its most
//! sensitive range, 4–8 Hz; it rises as `f^−1/2` below 4 Hz and as `f` above 8 Hz.
//!
//! **Provenance.** [`FDP_8H_VERTICAL`] is the standard's 8 h vertical column as printed in
//! secondary sources (values on the R10 series). ridegen could not check it against the
//! standard itself. What was verified: the 0.315 m/s² plateau at 4–8 Hz for 8 h and the 1–80 Hz
//! frequency axis, against the FDP figure reproduced in the Spanish INSHT sheet "Vibraciones
//! (II): límites de capacidad reducida por fatiga … según ISO 2631" (public copy:
//! studylib.es document 3937372); and (tested) that every value follows the boundary's shape
//! law above within the rounding to the R10 series.

/// The 8 h fatigue-decreased proficiency boundary, vertical: (band centre Hz, r.m.s. m/s²).
pub const FDP_8H_VERTICAL: [(f64, f64); 20] = [
    (1.0, 0.63),
    (1.25, 0.56),
    (1.6, 0.50),
    (2.0, 0.45),
    (2.5, 0.40),
    (3.15, 0.355),
    (4.0, 0.315),
    (5.0, 0.315),
    (6.3, 0.315),
    (8.0, 0.315),
    (10.0, 0.40),
    (12.5, 0.50),
    (16.0, 0.63),
    (20.0, 0.80),
    (25.0, 1.0),
    (31.5, 1.25),
    (40.0, 1.6),
    (50.0, 2.0),
    (63.0, 2.5),
    (80.0, 3.15),
];

/// Reduced comfort is the FDP boundary divided by this factor (10 dB).
pub const REDUCED_COMFORT_DIVISOR: f64 = 3.15;

/// The 8 h reduced-comfort boundary, vertical: (band centre Hz, r.m.s. m/s²).
pub fn reduced_comfort_8h_vertical() -> Vec<(f64, f64)> {
    FDP_8H_VERTICAL
        .iter()
        .map(|&(f, a)| (f, a / REDUCED_COMFORT_DIVISOR))
        .collect()
}

/// The shape law of the 8 h FDP boundary, m/s²: `0.315 (4/f)^½` below 4 Hz, 0.315 on
/// 4–8 Hz, `0.315 f/8` above 8 Hz.
pub fn fdp_8h_vertical_law(f_hz: f64) -> f64 {
    if f_hz < 4.0 {
        0.315 * (4.0 / f_hz).sqrt()
    } else if f_hz <= 8.0 {
        0.315
    } else {
        0.315 * f_hz / 8.0
    }
}
