//! The ISO 2631-1 weightings, ISO 8608 roads and ISO 2631-1 metrics against the standards'
//! published numbers (`tests/data/*.json`, copied into the repository with their citation in
//! `tests/data/README.md`) and against
//! independent closed forms.

use std::f64::consts::PI;
use std::path::PathBuf;

use nalgebra::DMatrix;
use ridegen_runtime::metrics::{self, Band};
use ridegen_runtime::road::{self, RoadClass, RoadProfile};
use ridegen_runtime::weighting::{
    self, DigitalWeighting, RateError, THIRD_OCTAVE_CENTRES, Weighting, exact_centre,
};

// ---------------------------------------------------------------------------------------------
// A minimal JSON reader (objects, arrays, strings, numbers, true/false/null) for the reference
// files; enough for their structure, and no dependency.
// ---------------------------------------------------------------------------------------------

#[derive(Debug, Clone, PartialEq)]
enum Json {
    Null,
    Bool(bool),
    /// The value and its text (the printed digits matter for rounding tolerances).
    Num(f64, String),
    Str(String),
    Arr(Vec<Json>),
    Obj(Vec<(String, Json)>),
}

impl Json {
    fn get(&self, key: &str) -> &Json {
        match self {
            Json::Obj(m) => m
                .iter()
                .find(|(k, _)| k == key)
                .map(|(_, v)| v)
                .unwrap_or_else(|| panic!("missing key {key}")),
            _ => panic!("not an object looking up {key}"),
        }
    }
    fn num(&self) -> f64 {
        match self {
            Json::Num(x, _) => *x,
            other => panic!("not a number: {other:?}"),
        }
    }
    fn opt_num(&self) -> Option<f64> {
        match self {
            Json::Null => None,
            other => Some(other.num()),
        }
    }
    fn arr(&self) -> &[Json] {
        match self {
            Json::Arr(v) => v,
            other => panic!("not an array: {other:?}"),
        }
    }
    fn str(&self) -> &str {
        match self {
            Json::Str(s) => s,
            other => panic!("not a string: {other:?}"),
        }
    }
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
}

impl Parser<'_> {
    fn ws(&mut self) {
        while self.i < self.s.len() && self.s[self.i].is_ascii_whitespace() {
            self.i += 1;
        }
    }
    fn eat(&mut self, c: u8) {
        self.ws();
        assert_eq!(self.s[self.i], c, "expected {} at {}", c as char, self.i);
        self.i += 1;
    }
    fn value(&mut self) -> Json {
        self.ws();
        match self.s[self.i] {
            b'{' => {
                self.i += 1;
                let mut m = Vec::new();
                self.ws();
                if self.s[self.i] == b'}' {
                    self.i += 1;
                    return Json::Obj(m);
                }
                loop {
                    self.ws();
                    let Json::Str(k) = self.value() else {
                        panic!("object key")
                    };
                    self.eat(b':');
                    let v = self.value();
                    m.push((k, v));
                    self.ws();
                    let c = self.s[self.i];
                    self.i += 1;
                    if c == b'}' {
                        return Json::Obj(m);
                    }
                    assert_eq!(c, b',');
                }
            }
            b'[' => {
                self.i += 1;
                let mut v = Vec::new();
                self.ws();
                if self.s[self.i] == b']' {
                    self.i += 1;
                    return Json::Arr(v);
                }
                loop {
                    v.push(self.value());
                    self.ws();
                    let c = self.s[self.i];
                    self.i += 1;
                    if c == b']' {
                        return Json::Arr(v);
                    }
                    assert_eq!(c, b',');
                }
            }
            b'"' => {
                self.i += 1;
                let mut out = String::new();
                loop {
                    let c = self.s[self.i];
                    self.i += 1;
                    match c {
                        b'"' => return Json::Str(out),
                        b'\\' => {
                            let e = self.s[self.i];
                            self.i += 1;
                            out.push(match e {
                                b'n' => '\n',
                                b't' => '\t',
                                other => other as char,
                            });
                        }
                        _ => {
                            // Copy the UTF-8 sequence starting here.
                            let start = self.i - 1;
                            let len = match c {
                                0x00..=0x7f => 1,
                                0xc0..=0xdf => 2,
                                0xe0..=0xef => 3,
                                _ => 4,
                            };
                            self.i = start + len;
                            out.push_str(std::str::from_utf8(&self.s[start..self.i]).unwrap());
                        }
                    }
                }
            }
            b't' => {
                self.i += 4;
                Json::Bool(true)
            }
            b'f' => {
                self.i += 5;
                Json::Bool(false)
            }
            b'n' => {
                self.i += 4;
                Json::Null
            }
            _ => {
                let start = self.i;
                while self.i < self.s.len() && b"+-0123456789.eE".contains(&self.s[self.i]) {
                    self.i += 1;
                }
                let t = std::str::from_utf8(&self.s[start..self.i]).unwrap();
                Json::Num(
                    t.parse().unwrap_or_else(|_| panic!("number {t:?}")),
                    t.to_string(),
                )
            }
        }
    }
}

fn reference(name: &str) -> Json {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
    Parser {
        s: text.as_bytes(),
        i: 0,
    }
    .value()
}

/// A tabulated row: nominal frequency, exact centre, factor.
struct Row {
    f: f64,
    f_exact: f64,
    w: f64,
}

fn table(w: Weighting) -> Vec<Row> {
    let key = match w {
        Weighting::Wk => "wk_table",
        Weighting::Wd => "wd_table",
        Weighting::Wf => "wf_table",
        _ => panic!("no table for {w}"),
    };
    reference("iso2631-1-weightings.json")
        .get(key)
        .arr()
        .iter()
        .map(|r| Row {
            f: r.get("f_hz").num(),
            f_exact: r.get("f_exact_hz").num(),
            w: r.get("w").num(),
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Weightings
// ---------------------------------------------------------------------------------------------

/// Half a unit of the last digit the standard prints a factor with. The tables print
/// `1000 w`: whole numbers from 100 up (so w to 0.001), three significant figures from 1 to
/// 100, two below 1 (e.g. "0,64"). `table_digits_are_as_assumed` checks the reference file
/// has no more digits than that, and exactly two for the smallest factors.
fn half_unit(w: f64) -> f64 {
    if w >= 0.1 {
        return 0.5e-3;
    }
    let figures = if w >= 1e-3 { 3 } else { 2 };
    0.5 * 10f64.powi(w.log10().floor() as i32 - (figures - 1))
}

/// Allowed `|W(f) − w|` at a tabulated row: the print rounding plus 0.1 % of the factor for
/// the table's own arithmetic (the reference file reports the formulas within 0.28 % (Wk) and
/// 0.61 % (Wd) of the table over 0.1–400 Hz, rounding included; between 0.1 and 80 Hz no row
/// of Wk, Wd or Wf departs by more than 0.03 % beyond its rounding). Evaluating at the exact
/// centres instead misses by up to 1.8 %, which this detects (`exact_centres_fail_the_table`).
fn table_tolerance(w: f64) -> f64 {
    half_unit(w) + 1e-3 * w
}

fn table_rows(w: Weighting) -> Vec<Row> {
    // ISO 2631-1 applies 0.5–80 Hz (0.1–0.5 Hz for Wf); the tables run to 400 Hz (Wf: 4 Hz).
    table(w).into_iter().filter(|r| r.f <= 80.0).collect()
}

#[test]
fn table_digits_are_as_assumed() {
    let json = reference("iso2631-1-weightings.json");
    for key in ["wk_table", "wd_table", "wf_table"] {
        for r in json.get(key).arr() {
            let Json::Num(w, text) = r.get("w") else { panic!() };
            let digits = text
                .split(['e', 'E'])
                .next()
                .unwrap()
                .chars()
                .filter(char::is_ascii_digit)
                .collect::<String>();
            let significant = digits.trim_start_matches('0').len();
            if *w >= 0.1 {
                let decimals = text.split('.').nth(1).map_or(0, str::len);
                assert!(!text.contains('e') && decimals <= 3, "{key} {text}");
            } else if *w >= 1e-3 {
                assert!(significant <= 3, "{key} {text}");
            } else {
                assert_eq!(significant, 2, "{key} {text}");
            }
        }
    }
}

#[test]
fn weightings_match_the_iso_2631_tables_at_the_nominal_band_frequencies() {
    for w in [Weighting::Wk, Weighting::Wd, Weighting::Wf] {
        let rows = table_rows(w);
        assert!(rows.len() >= 24, "{w}: {} rows", rows.len());
        for r in &rows {
            let got = w.magnitude(r.f);
            assert!(
                (got - r.w).abs() <= table_tolerance(r.w),
                "{w} at {} Hz: {got:.5} vs table {} (tolerance {:.2e})",
                r.f,
                r.w,
                table_tolerance(r.w)
            );
        }
    }
}

#[test]
fn nominal_band_frequencies_are_the_printed_ones() {
    for w in [Weighting::Wk, Weighting::Wd, Weighting::Wf] {
        for r in table(w) {
            let n = (10.0 * r.f_exact.log10()).round() as i32;
            assert!((weighting::nominal_centre(n) / r.f - 1.0).abs() < 1e-12);
            // The file gives the exact centres to six decimals.
            assert!((exact_centre(n) - r.f_exact).abs() < 1e-6, "{n}");
            if (-10..=26).contains(&n) {
                assert_eq!(THIRD_OCTAVE_CENTRES[(n + 10) as usize], r.f);
            }
        }
    }
}

#[test]
fn exact_centres_fail_the_table() {
    // The table is computed at the rounded frequencies: evaluated at 10^(n/10) Hz instead, Wk
    // and Wd miss it beyond the tolerance where the weighting is steep (0.125, 0.16 Hz, …).
    for w in [Weighting::Wk, Weighting::Wd, Weighting::Wf] {
        let misses: Vec<f64> = table_rows(w)
            .iter()
            .filter(|r| (w.magnitude(r.f_exact) - r.w).abs() > table_tolerance(r.w))
            .map(|r| r.f)
            .collect();
        assert!(misses.len() >= 3, "{w}: only {misses:?}");
    }
    let r = &table(Weighting::Wk)[2];
    assert_eq!(r.f, 0.16);
    let at_exact = Weighting::Wk.magnitude(r.f_exact);
    assert!((at_exact / r.w - 1.0).abs() > 0.015, "{at_exact}");
    assert!((Weighting::Wk.magnitude(r.f) / r.w - 1.0).abs() < 0.002);
}

/// ISO 8041-1:2017 Annex B design-goal factors and phases (degrees) at the exact centres
/// `10^(n/10)` Hz, four significant figures, as transcribed in the public `phonometry`
/// project's reference data (github.com/jmrplens/phonometry, tests/reference_data/
/// vibration.py): band, factor, phase. They cover the three weightings the ISO 2631-1 tables
/// in the reference file do not (Wc, We, Wj) and the phase of Wk and Wd.
const ISO8041_ANNEX_B: &[(Weighting, i32, f64, f64)] = &[
    (Weighting::Wc, -10, 0.06238, 158.8),
    (Weighting::Wc, -4, 0.7042, 88.38),
    (Weighting::Wc, 0, 0.991, 28.88),
    (Weighting::Wc, 6, 1.024, -15.0),
    (Weighting::Wc, 10, 0.7762, -59.37),
    (Weighting::Wc, 15, 0.2549, -106.4),
    (Weighting::Wc, 19, 0.08538, -158.0),
    (Weighting::We, -10, 0.06252, 155.9),
    (Weighting::We, -2, 0.9389, 29.04),
    (Weighting::We, 0, 0.8798, -11.85),
    (Weighting::We, 9, 0.1263, -88.06),
    (Weighting::We, 19, 0.01065, -161.0),
    (Weighting::Wj, -10, 0.03099, 159.8),
    (Weighting::Wj, 0, 0.4844, 38.57),
    (Weighting::Wj, 8, 0.947, 27.42),
    (Weighting::Wj, 10, 1.03, 8.688),
    (Weighting::Wj, 19, 0.8465, -70.15),
    (Weighting::Wk, -10, 0.03121, 159.8),
    (Weighting::Wk, 0, 0.4825, 40.06),
    (Weighting::Wk, 8, 1.054, -6.841),
    (Weighting::Wk, 19, 0.1339, -155.2),
    (Weighting::Wd, 0, 1.011, 13.09),
    (Weighting::Wd, 10, 0.2017, -87.9),
    (Weighting::Wf, -10, 0.6951, 68.36),
    (Weighting::Wf, -8, 1.004, -5.596),
    (Weighting::Wf, 0, 0.02352, -277.7),
];

#[test]
fn weightings_match_iso_8041_annex_b_in_magnitude_and_phase() {
    for &(w, n, factor, phase_deg) in ISO8041_ANNEX_B {
        let h = w.response(exact_centre(n));
        // Four significant figures: half a unit plus 0.05 % for the transcription's arithmetic.
        let unit = 10f64.powi(factor.log10().floor() as i32 - 3);
        assert!(
            (h.norm() - factor).abs() <= 0.5 * unit + 5e-4 * factor,
            "{w} band {n}: {} vs {factor}",
            h.norm()
        );
        // Phases are printed to four significant figures on one continuous branch; compare
        // modulo 360° within half a unit.
        let d = (h.arg().to_degrees() - phase_deg).rem_euclid(360.0);
        let d = d.min(360.0 - d);
        let unit = 10f64.powi(phase_deg.abs().log10().floor() as i32 - 3);
        assert!(
            d <= 0.5 * unit + 1e-3,
            "{w} band {n}: phase {} vs {phase_deg}",
            h.arg().to_degrees()
        );
    }
}

/// `d ln|W| / d ln f` by a central difference.
fn log_slope(w: Weighting, f: f64) -> f64 {
    let r = 1.0001f64;
    (w.magnitude(f * r) / w.magnitude(f / r)).ln() / (2.0 * r.ln())
}

#[test]
fn asymptotic_slopes_and_gains_follow_the_parameters() {
    let json = reference("iso2631-1-weightings.json");
    let params = json.get("filter_params");
    for w in Weighting::ALL {
        let p = params.get(w.name());
        let f = |k: &str| p.get(k).opt_num();
        let (f1, f2) = (f("f1").unwrap(), f("f2").unwrap());
        let k = f("K").unwrap();
        // Far below f1: +40 dB/decade (the band-limiting high-pass), gain
        // (f/f1)² · K · (f5/f6)² (the upward step tends to (f5/f6)² at low frequency).
        let lo = 1e-4 * f1;
        assert!((log_slope(w, lo) - 2.0).abs() < 1e-3, "{w}");
        let step_low = match (f("f5"), f("f6")) {
            (Some(f5), Some(f6)) => (f5 / f6).powi(2),
            _ => 1.0,
        };
        let expected = (lo / f1).powi(2) * k * step_low;
        assert!((w.magnitude(lo) / expected - 1.0).abs() < 1e-3, "{w}");
        // Far above f2: the low-pass (−2) and the transition: −1 with f3 (velocity
        // proportional), −2 without f3, 0 without the stage; the step tends to 1.
        let hi = 1e4 * f2;
        let (slope, gain) = match (f("f3"), f("f4")) {
            (Some(f3), Some(f4)) => (-3.0, k * f4 * f4 / f3 / hi),
            (None, Some(f4)) => (-4.0, k * (f4 / hi).powi(2)),
            _ => (-2.0, k),
        };
        assert!((log_slope(w, hi) - slope).abs() < 1e-3, "{w}");
        let expected = (f2 / hi).powi(2) * gain;
        assert!((w.magnitude(hi) / expected - 1.0).abs() < 1e-3, "{w}");
    }
}

#[test]
fn weightings_are_near_unity_on_their_plateaus() {
    // The band where each weighting is most sensitive is normalised near 1 (ISO 2631-1
    // Figures 2 and 3): Wk peaks at +0.46 dB near 6.3 Hz, Wd at +0.1 dB near 1 Hz, Wj is flat
    // near 1 between about 10 and 40 Hz, Wf peaks at about 1.014 between its 0.16 and 0.2 Hz
    // bands (1.006 and 0.992 in the table).
    let max_on = |w: Weighting, lo: f64, hi: f64| {
        (0..=400)
            .map(|i| w.magnitude(lo * (hi / lo).powf(i as f64 / 400.0)))
            .fold(0.0, f64::max)
    };
    let cases = [
        (Weighting::Wk, 4.0, 10.0, 1.05, 1.06),
        (Weighting::Wd, 0.5, 2.0, 1.005, 1.015),
        (Weighting::Wc, 1.0, 5.0, 1.01, 1.03),
        (Weighting::We, 0.5, 1.0, 0.93, 0.95),
        (Weighting::Wj, 10.0, 40.0, 1.02, 1.04),
        (Weighting::Wf, 0.1, 0.25, 1.006, 1.02),
    ];
    for (w, lo, hi, min, max) in cases {
        let m = max_on(w, lo, hi);
        assert!(m > min && m < max, "{w}: max {m} on {lo}–{hi} Hz");
    }
}

// ---------------------------------------------------------------------------------------------
// Digital weighting filters
// ---------------------------------------------------------------------------------------------

#[test]
fn digital_filters_at_1_khz_match_the_analog_weightings() {
    for w in Weighting::ALL {
        let d = DigitalWeighting::new(w, 1000.0).unwrap();
        let [ft1, _, _, ft4] = w.tolerance_transition_bands();
        for n in w.digital_check_bands() {
            let f = exact_centre(n);
            let ratio = d.response(f).norm() / w.magnitude(f);
            let db = 20.0 * ratio.log10();
            if n > ft1 && n < ft4 {
                // Within 0.15 dB (1.8 %) up to 80 Hz at 1 kHz; 0.02 dB below 10 Hz.
                assert!(db.abs() < 0.15, "{w} at {f} Hz: {db} dB");
                if f < 10.0 {
                    assert!(db.abs() < 0.02, "{w} at {f} Hz: {db} dB");
                }
            } else {
                // Outside ft1…ft4 (Wf above 1 Hz, where it is below −30 dB) ISO 8041 sets
                // only an upper limit; the bilinear map only lowers the response there.
                assert!(db < 0.02, "{w} at {f} Hz: {db} dB");
            }
        }
        assert!(d.worst_deviation_db().abs() < 0.15);
    }
}

#[test]
fn digital_filters_refuse_rates_that_cannot_meet_the_tolerance() {
    // 100 Hz: Nyquist 50 Hz is below the 80 Hz band.
    let e = DigitalWeighting::new(Weighting::Wk, 100.0).unwrap_err();
    assert!(matches!(e, RateError::BelowNyquist { needed_hz, .. } if needed_hz == 80.0));
    let text = e.to_string();
    assert!(
        text.contains("100 Hz") && text.contains("too low for Wk"),
        "{text}"
    );
    // 200 Hz: above 80 Hz but the 100 Hz band-limiting corner is at Nyquist.
    assert!(matches!(
        DigitalWeighting::new(Weighting::Wd, 200.0),
        Err(RateError::BelowNyquist { needed_hz, .. }) if needed_hz == 100.0
    ));
    // 250 Hz: representable, but the bilinear warping costs 2.6 dB at 80 Hz.
    match DigitalWeighting::new(Weighting::Wk, 250.0) {
        Err(RateError::OutOfTolerance {
            frequency_hz,
            deviation_db,
            limit_db,
            ..
        }) => {
            assert!((frequency_hz - 79.43).abs() < 0.01);
            assert!(deviation_db < limit_db && limit_db == -1.0, "{deviation_db}");
        }
        other => panic!("{other:?}"),
    }
    let text = DigitalWeighting::new(Weighting::Wk, 250.0)
        .unwrap_err()
        .to_string();
    assert!(text.contains("ISO 8041") && text.contains("79.433 Hz"), "{text}");
    // Accepted from about 400 Hz (Wk, Wd, Wc, We), 300 Hz (Wj), 161 Hz (Wf).
    for w in Weighting::ALL {
        assert!(DigitalWeighting::new(w, 500.0).is_ok(), "{w}");
    }
    assert!(DigitalWeighting::new(Weighting::Wf, 200.0).is_ok());
    for bad in [0.0, -1000.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            DigitalWeighting::new(Weighting::Wk, bad),
            Err(RateError::Invalid { .. })
        ));
    }
}

/// Amplitude of the component at `f` of `y` (sampled at `fs`), by projection on cos and sin
/// over a whole number of periods.
fn amplitude_at(y: &[f64], fs: f64, f: f64) -> f64 {
    let (mut c, mut s) = (0.0, 0.0);
    for (i, v) in y.iter().enumerate() {
        let t = i as f64 / fs;
        c += v * (2.0 * PI * f * t).cos();
        s += v * (2.0 * PI * f * t).sin();
    }
    2.0 * (c * c + s * s).sqrt() / y.len() as f64
}

#[test]
fn a_sine_through_the_digital_filter_has_amplitude_w_at_steady_state() {
    let fs = 1000.0;
    let cases: [(Weighting, f64); 6] = [
        (Weighting::Wk, 0.5),
        (Weighting::Wk, 6.3),
        (Weighting::Wk, 50.0),
        (Weighting::Wd, 2.0),
        (Weighting::Wj, 16.0),
        (Weighting::Wf, 0.2),
    ];
    for (w, f) in cases {
        let mut d = DigitalWeighting::new(w, fs).unwrap();
        // Settle for 40 s (Wf: 200 s; its slowest pole decays as e^{-2π·0.0625·0.625 t}),
        // then measure over a whole number of periods.
        let settle = if w == Weighting::Wf { 200.0 } else { 40.0 };
        let periods = (20.0 * f).ceil();
        let n_settle = (settle * fs) as usize;
        let n_measure = (periods / f * fs).round() as usize;
        let mut y = Vec::with_capacity(n_measure);
        for i in 0..n_settle + n_measure {
            let out = d.process((2.0 * PI * f * i as f64 / fs).sin());
            if i >= n_settle {
                y.push(out);
            }
        }
        let amp = amplitude_at(&y, fs, f);
        // Exactly the digital response, and within 1 % of the analog weighting.
        assert!((amp / d.response(f).norm() - 1.0).abs() < 1e-3, "{w} {f}");
        assert!((amp / w.magnitude(f) - 1.0).abs() < 0.01, "{w} {f}: {amp}");
        // reset() returns the filter to rest: the first outputs repeat.
        let first: Vec<f64> = {
            let mut fresh = DigitalWeighting::new(w, fs).unwrap();
            (0..50).map(|i| fresh.process((i as f64).sin())).collect()
        };
        d.reset();
        let again: Vec<f64> = (0..50).map(|i| d.process((i as f64).sin())).collect();
        assert_eq!(first, again);
    }
}

// ---------------------------------------------------------------------------------------------
// ISO 8608 roads
// ---------------------------------------------------------------------------------------------

#[test]
fn road_classes_match_iso_8608() {
    let json = reference("iso8608-classes.json");
    let classes = json.get("classes").arr();
    assert_eq!(classes.len(), 8);
    for (c, row) in RoadClass::ALL.into_iter().zip(classes) {
        assert_eq!(row.get("class").str(), c.letter().to_string());
        let mean = row.get("gd_n0_m3").num();
        assert!((c.gd_n0() / mean - 1.0).abs() < 1e-12, "{c}");
        let (lo, hi) = c.limits();
        let close = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => (a / b - 1.0).abs() < 1e-12,
            (None, None) => true,
            _ => false,
        };
        assert!(close(lo, row.get("lower_m3").opt_num()), "{c}");
        assert!(close(hi, row.get("upper_m3").opt_num()), "{c}");
        assert_eq!(RoadClass::classify(mean), Some(c));
        if let Some(lo) = lo {
            assert_eq!(RoadClass::classify(lo), Some(c), "a limit is the rougher class");
            assert_eq!(
                RoadClass::classify(lo * 0.999),
                RoadClass::ALL.get(c as usize - 1).copied()
            );
        }
        // The file's reference frequency and waviness.
        let p = RoadProfile::iso8608(c);
        assert_eq!((p.n0, p.waviness), (0.1, 2.0));
    }
    assert!(json.get("about").str().contains("n0 = 0.1 cycle/m, w = 2"));
    assert_eq!(RoadClass::classify(0.0), None);
    assert_eq!(RoadClass::classify(1.0), Some(RoadClass::H));
}

#[test]
fn road_descriptions_parse_with_clear_errors() {
    let b = RoadProfile::parse("iso8608:B").unwrap();
    assert_eq!(b, RoadProfile::iso8608(RoadClass::B));
    assert_eq!(RoadProfile::parse(" ISO8608:c ").unwrap().gd_n0, 256e-6);
    let band = RoadProfile::parse("iso8608:A,nmin=0.05,nmax=1").unwrap();
    assert_eq!((band.n_min, band.n_max, band.gd_n0), (0.05, 1.0, 16e-6));
    let g = RoadProfile::parse("gd0=1e-4,w=2").unwrap();
    assert_eq!((g.gd_n0, g.waviness, g.n0), (1e-4, 2.0, 0.1));
    let g = RoadProfile::parse("gd0=3e-4, w=2.5, n0=1, nmin=0.02, nmax=5").unwrap();
    assert_eq!(
        (g.gd_n0, g.waviness, g.n0, g.n_min, g.n_max),
        (3e-4, 2.5, 1.0, 0.02, 5.0)
    );

    let err = |s: &str| RoadProfile::parse(s).unwrap_err().to_string();
    assert_eq!(
        err("iso8608:Z"),
        "unknown ISO 8608 class 'Z' — classes are A to H"
    );
    assert_eq!(
        err("iso8608:AB"),
        "unknown ISO 8608 class 'AB' — classes are A to H"
    );
    assert_eq!(
        err("gd0=-1e-4"),
        "gd0 must be positive and finite, got -0.0001 m³"
    );
    assert_eq!(err("gd0=0,w=2"), "gd0 must be positive and finite, got 0 m³");
    assert_eq!(err("gd0=1e-4,w=0"), "w must be positive and finite, got 0");
    assert!(err("gd0=abc").contains("cannot read 'gd0=abc'"));
    assert!(err("w=2").contains("needs gd0=VALUE"));
    assert!(err("gd0=1e-4,x=1").contains("unknown road key 'x'"));
    assert!(err("iso8608:B,w=3").contains("unknown road key 'w' — expected nmin or nmax"));
    assert!(err("gd0=1e-4,gd0=2e-4").contains("given twice"));
    assert!(err("gd0=1e-4,nmin=3").contains("empty spatial-frequency band"));
    assert!(err("").contains("empty road description"));
    assert!(err("gd0=1e-4,").contains("cannot read ''"));
}

#[test]
fn spatial_psd_follows_the_power_law_inside_the_band_only() {
    let p = RoadProfile::iso8608(RoadClass::C);
    assert_eq!(p.gd(0.1), 256e-6);
    assert!((p.gd(0.2) / (256e-6 / 4.0) - 1.0).abs() < 1e-14); // w = 2: ×1/4 per octave
    assert!((p.gd(1.0) / (256e-6 / 100.0) - 1.0).abs() < 1e-14);
    assert_eq!(p.gd(0.01), 0.0);
    assert_eq!(p.gd(3.0), 0.0);
    // Closed form of the variance for w = 2: Gd(n0) n0² (1/nmin − 1/nmax).
    let exact = 256e-6 * 0.01 * (1.0 / 0.011 - 1.0 / 2.83);
    assert!((p.variance() / exact - 1.0).abs() < 1e-12);
}

/// Every convention error worth catching scales a variance or PSD by one of these.
const WRONG_FACTORS: [f64; 6] = [0.5, 2.0, PI, 1.0 / PI, 2.0 * PI, 1.0 / (2.0 * PI)];

/// Asserts `ratio` (estimate over truth) is within `tol` of 1 and that any of the usual
/// convention errors would put it at least `3 tol` outside.
fn assert_convention_margin(what: &str, ratio: f64, tol: f64) {
    assert!((ratio - 1.0).abs() < tol, "{what}: ratio {ratio}");
    for c in WRONG_FACTORS {
        assert!(
            (ratio * c - 1.0).abs() > 3.0 * tol,
            "{what}: a factor {c} would not be detected (ratio {ratio}, tol {tol})"
        );
    }
}

#[test]
fn temporal_psd_integrates_to_the_spatial_variance() {
    let p = RoadProfile::iso8608(RoadClass::B);
    let (g0, n0) = (64e-6, 0.1);
    let (a, b) = (0.011, 2.83);
    for v in [5.0, 20.0, 30.0] {
        let road = p.at_speed(v).unwrap();
        assert_eq!(road.band_hz(), (v * a, v * b));
        let band = Band::new(v * a, v * b).unwrap();
        let integral = |g: &dyn Fn(f64) -> f64| metrics::integrate(band, 20_001, g);
        // Displacement: ∫G df = ∫Gd dn = G0 n0² (1/a − 1/b).
        let var = g0 * n0 * n0 * (1.0 / a - 1.0 / b);
        let got = integral(&|f| road.displacement_psd(f));
        assert_convention_margin("displacement", got / var, 1e-3);
        // Velocity: ∫(2πf)² G df = (2πV)² ∫ n² Gd dn = (2πV)² G0 n0² (b − a).
        let var_v = (2.0 * PI * v).powi(2) * g0 * n0 * n0 * (b - a);
        let got = integral(&|f| road.velocity_psd(f));
        assert_convention_margin("velocity", got / var_v, 1e-3);
        // Acceleration: (2πV)⁴ G0 n0² (b³ − a³)/3.
        let var_a = (2.0 * PI * v).powi(4) * g0 * n0 * n0 * (b.powi(3) - a.powi(3)) / 3.0;
        let got = integral(&|f| road.acceleration_psd(f));
        assert_convention_margin("acceleration", got / var_a, 1e-3);
        // Pointwise: G(V n0) = Gd(n0)/V.
        assert!((road.displacement_psd(v * n0) * v / g0 - 1.0).abs() < 1e-12);
    }
    assert!(p.at_speed(0.0).is_err());
    assert!(
        p.at_speed(-10.0)
            .unwrap_err()
            .to_string()
            .contains("speed must be positive")
    );
}

#[test]
fn realisation_variance_equals_the_integral_of_the_psd() {
    let p = RoadProfile::iso8608(RoadClass::C);
    let exact = 256e-6 * 0.01 * (1.0 / 0.011 - 1.0 / 2.83); // m², independent closed form
    // (1) Spatial average of one realisation over its repeat length, 1419 m: 16 cycles of the
    // longest wave, which with w = 2 carries a fifth of the variance, so a record's variance
    // is within about 1 % of the ensemble's.
    for seed in [1u64, 2] {
        let r = road::Realisation::new(&p, 4000, seed).unwrap();
        assert!((r.variance() / exact - 1.0).abs() < 1e-12);
        let dx = 0.1;
        let count = (r.repeat_length_m() / dx).round() as usize;
        let z = r.sample(0.0, dx, count);
        let mean = z.iter().sum::<f64>() / count as f64;
        let var = z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / count as f64;
        assert_convention_margin("spatial variance", var / exact, 0.02);
    }
    // (2) Ensemble over seeds at one point: E[z(x)²] = Σ A_k² E[cos² φ_k] = Σ A_k²/2. With
    // 4000 seeds the estimate scatters by about (2/4000)^½ = 2.2 % (1 σ).
    let seeds = 4000;
    let mean_square = (0..seeds)
        .map(|seed| {
            let z = road::Realisation::new(&p, 200, seed).unwrap().elevation(12.5);
            z * z
        })
        .sum::<f64>()
        / seeds as f64;
    assert_convention_margin("ensemble variance", mean_square / exact, 0.08);
}

/// In-place radix-2 FFT (forward, `e^{-2πi jk/N}`), `N` a power of two.
fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    assert!(n.is_power_of_two() && im.len() == n);
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = -2.0 * PI / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (wr, wi) = ((ang * k as f64).cos(), (ang * k as f64).sin());
                let (a, b) = (start + k, start + k + len / 2);
                let tr = re[b] * wr - im[b] * wi;
                let ti = re[b] * wi + im[b] * wr;
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
            }
        }
        len <<= 1;
    }
}

/// Welch's one-sided PSD estimate of `x` sampled at spacing `dx`: Hann segments of `m`
/// samples with 50 % overlap, `P(k/(m dx)) = 2 dx |X_k|² / Σ w²` (a white sequence of variance
/// σ² gives `2 dx σ²`, its one-sided density up to the Nyquist frequency `1/(2dx)`).
/// Returns (frequency, density) for bins 1 … m/2 − 1.
fn welch(x: &[f64], dx: f64, m: usize) -> Vec<(f64, f64)> {
    let w: Vec<f64> = (0..m)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / m as f64).cos())
        .collect();
    let w2: f64 = w.iter().map(|v| v * v).sum();
    let mut acc = vec![0.0; m / 2];
    let mut segments = 0;
    let mut start = 0;
    while start + m <= x.len() {
        let mut re: Vec<f64> = (0..m).map(|i| x[start + i] * w[i]).collect();
        let mut im = vec![0.0; m];
        fft(&mut re, &mut im);
        for k in 1..m / 2 {
            acc[k] += 2.0 * dx * (re[k] * re[k] + im[k] * im[k]) / w2;
        }
        segments += 1;
        start += m / 2;
    }
    (1..m / 2)
        .map(|k| (k as f64 / (m as f64 * dx), acc[k] / segments as f64))
        .collect()
}

#[test]
fn fft_and_welch_are_normalised() {
    // The estimator itself: white noise of variance σ² has the one-sided density 2 dx σ².
    let mut state = 12345u64;
    let mut uniform = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let x: Vec<f64> = (0..1 << 16).map(|_| uniform() - 0.5).collect(); // σ² = 1/12
    let dx = 0.1;
    let est = welch(&x, dx, 1024);
    let mean = est.iter().map(|(_, p)| p).sum::<f64>() / est.len() as f64;
    assert_convention_margin("white noise", mean / (2.0 * dx / 12.0), 0.02);
}

#[test]
fn realisation_psd_matches_the_iso_8608_spectrum() {
    let p = RoadProfile::iso8608(RoadClass::D);
    let r = road::Realisation::new(&p, 3000, 2024).unwrap();
    let dx = 0.125; // Nyquist 4 cycle/m, above nmax = 2.83
    let count = (r.repeat_length_m() / dx) as usize;
    let z = r.sample(0.0, dx, count);
    let est = welch(&z, dx, 1024);
    // Compare in one-third-octave bands of n from 0.1 to 2 cycle/m: the mean estimate over the
    // bins in a band against the mean of Gd over the same bins.
    let mut log_ratios = Vec::new();
    for k in -10..=3 {
        let centre = 10f64.powf(k as f64 / 10.0);
        let (lo, hi) = (centre * 10f64.powf(-0.05), centre * 10f64.powf(0.05));
        let bins: Vec<&(f64, f64)> = est.iter().filter(|(n, _)| *n >= lo && *n < hi).collect();
        assert!(bins.len() >= 3, "band {centre}");
        let got = bins.iter().map(|(_, g)| g).sum::<f64>() / bins.len() as f64;
        let want = bins
            .iter()
            .map(|(n, _)| 1.024e-3 * (n / 0.1).powi(-2))
            .sum::<f64>()
            / bins.len() as f64;
        // One band averages about 3–30 bins of 15 overlapping segments: a few per cent of
        // scatter; ±20 % is several standard deviations.
        let lr = (got / want).ln();
        assert!(lr.abs() < 0.2, "band {centre} cycle/m: ratio {}", got / want);
        log_ratios.push(lr);
    }
    let mean = log_ratios.iter().sum::<f64>() / log_ratios.len() as f64;
    assert_convention_margin("PSD (geometric mean over bands)", mean.exp(), 0.05);
}

#[test]
fn realisation_is_deterministic_and_samples_consistently() {
    let p = RoadProfile::iso8608(RoadClass::B);
    let a = road::Realisation::new(&p, 500, 7).unwrap();
    let b = road::Realisation::new(&p, 500, 7).unwrap();
    let c = road::Realisation::new(&p, 500, 8).unwrap();
    assert_eq!(a, b);
    assert_ne!(a.harmonics()[0].phase, c.harmonics()[0].phase);
    // SplitMix64's published first output for seed 0 is 0xE220A8397B1DCDAF.
    let z = road::Realisation::new(&p, 1, 0).unwrap();
    let u = (0xE220_A839_7B1D_CDAFu64 >> 11) as f64 / (1u64 << 53) as f64;
    assert_eq!(z.harmonics()[0].phase, 2.0 * PI * u);
    // The sampled recurrence equals the direct sum; the slope is the derivative.
    let s = a.sample(3.0, 0.05, 1000);
    let sigma = a.variance().sqrt();
    for i in [0, 1, 255, 256, 257, 600, 999] {
        let x = 3.0 + i as f64 * 0.05;
        assert!((s[i] - a.elevation(x)).abs() < 1e-10 * sigma, "{i}");
        let h = 1e-5;
        let fd = (a.elevation(x + h) - a.elevation(x - h)) / (2.0 * h);
        assert!((a.slope(x) - fd).abs() < 1e-6 * a.slope(x).abs().max(1e-3), "{i}");
    }
    assert!(road::Realisation::new(&p, 0, 1).is_err());
    let sampled = a.sampled(0.0, 0.01, 101).unwrap();
    assert_eq!(sampled.range(), (0.0, 1.0));
    assert!((sampled.elevation(0.5).unwrap() - a.elevation(0.5)).abs() < 1e-12);
}

#[test]
fn contact_phasors_delay_later_contacts() {
    // A single harmonic z(x) = A cos(2π n x + φ): at speed V the contact d metres behind the
    // front one is at V t − d, so r_d(t) = Re[A e^{iφ} e^{iωt} U_d] with ω = 2πnV.
    let p = RoadProfile::iso8608(RoadClass::A);
    let r = road::Realisation::new(&p, 1, 3).unwrap();
    let h = r.harmonics()[0];
    let v = 22.0;
    let omega = 2.0 * PI * h.n * v;
    let offsets = [0.0, 3.6, 10.5];
    let u = road::contact_phasors(omega, &offsets, v);
    assert_eq!(u[0], nalgebra::Complex::new(1.0, 0.0));
    for (j, d) in offsets.iter().enumerate() {
        for t in [0.0, 0.37, 1.9] {
            let direct = r.elevation(v * t - d);
            let phasor = nalgebra::Complex::from_polar(h.amplitude, h.phase + omega * t) * u[j];
            assert!((direct - phasor.re).abs() < 1e-12, "{j} {t}");
        }
        // The phase lags by ω d / V.
        assert!(
            (u[j].arg() + (omega * d / v))
                .rem_euclid(2.0 * PI)
                .min((-(u[j].arg() + omega * d / v)).rem_euclid(2.0 * PI))
                < 1e-9
        );
    }
    let road = p.at_speed(v).unwrap();
    assert_eq!(road.contact_phasors(omega, &offsets), u);
    assert!(road::contact_phasors(omega, &offsets, 0.0)[1].re.is_nan());
}

#[test]
fn measured_profiles_parse_interpolate_and_locate_errors() {
    let csv = "# measured on the test track\n\
               distance_m,elevation_m\n\
               \n\
               0.0, 0.000\n\
               0.5, 0.002   # a bump\n\
               1.0,-0.001\n\
               2.0, 0.000\n";
    let prof = road::SampledProfile::parse_csv(csv).unwrap();
    assert_eq!(prof.distances(), [0.0, 0.5, 1.0, 2.0]);
    assert_eq!(prof.range(), (0.0, 2.0));
    assert!((prof.elevation(0.25).unwrap() - 0.001).abs() < 1e-15);
    assert!((prof.elevation(1.5).unwrap() + 0.0005).abs() < 1e-15);
    assert_eq!(prof.elevation(2.0), Some(0.0));
    assert_eq!(prof.elevation(0.0), Some(0.0));
    assert_eq!(prof.elevation(2.01), None);
    assert!((prof.slope(0.75).unwrap() + 0.006).abs() < 1e-12);
    let r = prof.resample_uniform(0.0, 0.5, 5).unwrap();
    assert_eq!(r.len(), 5);
    let e = prof.resample(&[0.1, 2.5]).unwrap_err();
    assert_eq!(e.x, 2.5);
    assert!(e.to_string().contains("outside the profile"));
    // Without a header.
    assert!(road::SampledProfile::parse_csv("0,0\n1,1\n").is_ok());

    let err = |s: &str| road::SampledProfile::parse_csv(s).unwrap_err();
    let e = err("x,z\n0,0\n1,0.1\n1,0.2\n");
    assert_eq!(e.line, 4);
    assert!(
        e.to_string()
            .starts_with("line 4: distance 1 m does not increase")
    );
    let e = err("0,0\n1,abc\n");
    assert_eq!(e.line, 2);
    assert!(e.to_string().contains("elevation 'abc' is not a finite number"));
    let e = err("0,0\n# c\n\n1,2,3\n");
    assert_eq!(e.line, 4);
    assert!(e.to_string().contains("expected 2 fields"));
    let e = err("x,z\n0,0\nheader,again\n");
    assert_eq!(e.line, 3);
    let e = err("0,NaN\n1,0\n");
    assert_eq!(e.line, 1);
    let e = err("# nothing\n0,0\n");
    assert_eq!(e.line, 0);
    assert!(e.to_string().contains("at least 2 points, found 1"));
    assert!(road::SampledProfile::from_points(vec![0.0, 0.0], vec![1.0, 2.0]).is_err());
}

// ---------------------------------------------------------------------------------------------
// ISO 2631-1 metrics
// ---------------------------------------------------------------------------------------------

fn sine(a: f64, f: f64, fs: f64, seconds: f64) -> Vec<f64> {
    let n = (seconds * fs).round() as usize;
    (0..n).map(|i| a * (2.0 * PI * f * i as f64 / fs).cos()).collect()
}

#[test]
fn rms_vdv_and_crest_factor_of_a_sine() {
    let (a, f, fs, t) = (1.3, 4.0, 1000.0, 10.0);
    let x = sine(a, f, fs, t);
    assert!((metrics::rms(&x).unwrap() - a / 2f64.sqrt()).abs() < 1e-12);
    let vdv = metrics::vdv(&x, fs).unwrap();
    assert!(
        (vdv / (a * (3.0 * t / 8.0).powf(0.25)) - 1.0).abs() < 1e-12,
        "{vdv}"
    );
    assert!((metrics::crest_factor(&x).unwrap() - 2f64.sqrt()).abs() < 1e-12);
    assert!(metrics::rms(&[]).is_err());
    assert!(metrics::vdv(&x, 0.0).is_err());
    assert!(metrics::crest_factor(&[0.0; 10]).is_err());
    assert!(metrics::rms(&[1.0, f64::NAN]).is_err());
}

#[test]
fn mtvv_of_a_steady_sine_is_its_rms_and_catches_a_burst() {
    let fs = 1000.0;
    // Whole periods in the 1 s window: every running r.m.s. equals the r.m.s.
    let x = sine(1.0, 4.0, fs, 30.0);
    let rms = metrics::rms(&x).unwrap();
    assert!((metrics::mtvv(&x, fs).unwrap() / rms - 1.0).abs() < 1e-12);
    // 3.3 periods per window: the mean of cos²(ωt) over [t0 − τ, t0] is
    // ½ + cos(2ωt0 − ωτ) sin(ωτ)/(2ωτ), so over a long record the largest running r.m.s. is
    // the r.m.s. times (1 + |sin ωτ|/(ωτ))^½ (here 1.0227); a whole-record r.m.s. would be 1.
    let f = 3.3;
    let x = sine(1.0, f, fs, 30.0);
    let ratio = metrics::mtvv(&x, fs).unwrap() / metrics::rms(&x).unwrap();
    let wt = 2.0 * PI * f * metrics::MTVV_TAU_S;
    let expected = (1.0 + wt.sin().abs() / wt).sqrt();
    assert!((ratio - expected).abs() < 2e-4, "{ratio} vs {expected}");
    // A 1 s burst of five times the amplitude: MTVV = 5 a/√2, while the r.m.s. barely moves.
    let mut x = sine(1.0, 4.0, fs, 60.0);
    for v in &mut x[20_000..21_000] {
        *v *= 5.0;
    }
    let mtvv = metrics::mtvv(&x, fs).unwrap();
    assert!((mtvv - 5.0 / 2f64.sqrt()).abs() < 1e-9, "{mtvv}");
    assert!(metrics::rms(&x).unwrap() < 1.0);
    assert!(matches!(
        metrics::mtvv(&x[..999], fs),
        Err(metrics::MetricError::TooShort { window: 1000, .. })
    ));
}

#[test]
fn vibration_total_value_uses_the_axis_factors() {
    // Health, seated (ISO 2631-1 7.2.3): k = 1.4, 1.4, 1.
    let (x, y, z) = (0.35, 0.28, 0.62);
    let health = metrics::SEAT_HEALTH.total_value(x, y, z);
    let expected = ((1.4 * x).powi(2) + (1.4 * y).powi(2) + z * z).sqrt();
    assert!((health - expected).abs() < 1e-15);
    assert!((health - 0.882).abs() < 5e-4);
    let comfort = metrics::SEAT_COMFORT.total_value(x, y, z);
    assert!((comfort - (x * x + y * y + z * z).sqrt()).abs() < 1e-15);
    assert_eq!(metrics::SEAT_HEALTH.dominant(x, y, z), z);
    assert!((metrics::SEAT_HEALTH.dominant(0.5, 0.1, 0.6) - 0.7).abs() < 1e-15);
    assert_eq!(
        metrics::vibration_total_value(&[(0.4, 1.0), (0.25, 2.0)]),
        (0.16f64 + 0.25).sqrt()
    );
}

#[test]
fn health_caution_zone_scales_with_the_square_root_of_duration() {
    let h8 = metrics::health_caution_zone(8.0 * 3600.0).unwrap();
    assert_eq!((h8.lower, h8.upper), metrics::CAUTION_ZONE_8H);
    for hours in [0.5, 1.0, 2.0, 4.0, 12.0, 24.0] {
        let z = metrics::health_caution_zone(hours * 3600.0).unwrap();
        // Formula (B.1): a1 T1^½ = a2 T2^½.
        assert!((z.lower * hours.sqrt() - h8.lower * 8f64.sqrt()).abs() < 1e-12);
        assert!((z.upper * hours.sqrt() - h8.upper * 8f64.sqrt()).abs() < 1e-12);
    }
    use metrics::HealthGuidance::*;
    assert_eq!(h8.assess(0.3), BelowZone);
    assert_eq!(h8.assess(0.45), InZone);
    assert_eq!(h8.assess(0.9), InZone);
    assert_eq!(h8.assess(1.0), AboveZone);
    assert!(metrics::health_caution_zone(300.0).is_err());
    assert!(metrics::health_caution_zone(25.0 * 3600.0).is_err());
    assert!(metrics::health_caution_zone(f64::NAN).is_err());
}

// ------------------------------------------------------------------------------------------
// Frequency-domain weighted r.m.s.
// ------------------------------------------------------------------------------------------

/// `∫₀^∞ |W(j2πf)|² df` of a weighting built from the reference file's parameters and
/// formulas (not the library's), exactly: the cascade as a state-space model `(A, B, C)`
/// with `∫₀^∞ |W|² df = ½ · (1/2π) ∫_{−∞}^{∞} |W(jω)|² dω = ½ C P Cᵀ`, where
/// `A P + P Aᵀ + B Bᵀ = 0` (the H₂ norm by the Lyapunov equation).
fn exact_white_noise_integral(name: &str) -> f64 {
    let json = reference("iso2631-1-weightings.json");
    let p = json.get("filter_params").get(name);
    let f = |k: &str| p.get(k).opt_num().map(|v| 2.0 * PI * v);
    let q = |k: &str| p.get(k).num();
    let q12 = std::f64::consts::FRAC_1_SQRT_2;
    // Sections as (numerator, denominator) coefficients [c0, c1, c2] of c0 + c1 s + c2 s².
    let mut sections: Vec<([f64; 3], [f64; 3])> = Vec::new();
    let w1 = f("f1").unwrap();
    let w2 = f("f2").unwrap();
    sections.push(([0.0, 0.0, 1.0], [w1 * w1, w1 / q12, 1.0]));
    sections.push(([w2 * w2, 0.0, 0.0], [w2 * w2, w2 / q12, 1.0]));
    let k = q("K");
    if let Some(w4) = f("f4") {
        let num = match f("f3") {
            Some(w3) => [k, k / w3, 0.0],
            None => [k, 0.0, 0.0],
        };
        sections.push((num, [1.0, 1.0 / (q("Q4") * w4), 1.0 / (w4 * w4)]));
    }
    if let (Some(w5), Some(w6)) = (f("f5"), f("f6")) {
        let g = (w5 / w6).powi(2);
        sections.push((
            [g, g / (q("Q5") * w5), g / (w5 * w5)],
            [1.0, 1.0 / (q("Q6") * w6), 1.0 / (w6 * w6)],
        ));
    }
    // Each section in controllable canonical form, then cascaded.
    let n = 2 * sections.len();
    let mut a = DMatrix::<f64>::zeros(n, n);
    let mut b = DMatrix::<f64>::zeros(n, 1);
    let mut c = DMatrix::<f64>::zeros(1, n);
    let mut d = 1.0;
    for (i, (num, den)) in sections.iter().enumerate() {
        let (a0, a1) = (den[0] / den[2], den[1] / den[2]);
        let (b0, b1, b2) = (num[0] / den[2], num[1] / den[2], num[2] / den[2]);
        let (dd, c0, c1) = (b2, b0 - b2 * a0, b1 - b2 * a1);
        let o = 2 * i;
        a[(o, o + 1)] = 1.0;
        a[(o + 1, o)] = -a0;
        a[(o + 1, o + 1)] = -a1;
        // The input of this section is the output of the previous: y = C x + D u.
        for j in 0..o {
            a[(o + 1, j)] = c[(0, j)];
        }
        b[(o + 1, 0)] = d;
        let prev_c = c.clone();
        for j in 0..o {
            c[(0, j)] = dd * prev_c[(0, j)];
        }
        c[(0, o)] = c0;
        c[(0, o + 1)] = c1;
        d *= dd;
    }
    assert_eq!(d, 0.0, "strictly proper");
    // (I ⊗ A + A ⊗ I) vec(P) = −vec(B Bᵀ).
    let id = DMatrix::<f64>::identity(n, n);
    let kron = |x: &DMatrix<f64>, y: &DMatrix<f64>| {
        let mut out = DMatrix::<f64>::zeros(n * n, n * n);
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    for l in 0..n {
                        out[(i * n + k, j * n + l)] = x[(i, j)] * y[(k, l)];
                    }
                }
            }
        }
        out
    };
    let lhs = kron(&id, &a) + kron(&a, &id);
    let bbt = &b * b.transpose();
    let rhs = DMatrix::from_iterator(n * n, 1, bbt.iter().map(|v| -v));
    let vec_p = lhs.lu().solve(&rhs).unwrap();
    let pm = DMatrix::from_column_slice(n, n, vec_p.as_slice());
    0.5 * (&c * pm * c.transpose())[(0, 0)]
}

#[test]
fn white_noise_through_each_weighting_matches_the_exact_integral() {
    let g0 = 0.01; // (m/s²)²/Hz
    let wide = Band::new(1e-5, 1e6).unwrap();
    for w in Weighting::ALL {
        let exact = (g0 * exact_white_noise_integral(w.name())).sqrt();
        let got = metrics::rms_from_psd_with(Some(w), wide, 40_000, |_| g0);
        // The integrand is smooth and decays as f⁴ and f⁻⁶ (Wf: f⁻⁸) at the ends, where
        // the trapezoidal rule in ln f converges faster than any power: 10⁻⁹ is loose.
        assert_convention_margin(w.name(), got / exact, 1e-9);
        // ISO 2631-1's 0.5–80 Hz keeps most of it for the whole-body weightings (Wj, flat to
        // 100 Hz, loses most: 19 %).
        if w != Weighting::Wf {
            let band = metrics::rms_from_psd(Some(w), Band::ISO_2631, |_| g0);
            assert!(band < got && band > 0.8 * got, "{w}: {band} vs {got}");
        }
    }
}

#[test]
fn log_grid_trapezoid_converges_at_second_order() {
    // Seat acceleration of a quarter-body resonance (1.5 Hz, ζ = 0.05) on an ISO 8608 class C
    // road at 20 m/s: a sharp peak on a steep background. The road band is widened so that
    // its edges (jumps, which make the rule first order) lie outside 0.5–80 Hz.
    let road = RoadProfile::iso8608(RoadClass::C)
        .with_band(1e-3, 100.0)
        .unwrap()
        .at_speed(20.0)
        .unwrap();
    let (fn_, zeta) = (1.5, 0.05);
    let psd = |f: f64| {
        let r = f / fn_;
        let h2 = (1.0 + (2.0 * zeta * r).powi(2)) / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2));
        h2 * road.acceleration_psd(f)
    };
    let band = Band::ISO_2631;
    let reference = metrics::integrate(band, 409_601, psd);
    let err = |points: usize| (metrics::integrate(band, points, psd) / reference - 1.0).abs();
    let errors: Vec<f64> = [401, 801, 1601, 3201].into_iter().map(err).collect();
    for pair in errors.windows(2) {
        let order = (pair[0] / pair[1]).log2();
        assert!((order - 2.0).abs() < 0.15, "observed order {order} ({errors:?})");
    }
    assert!(
        err(metrics::DEFAULT_POINTS) < 2e-5,
        "{}",
        err(metrics::DEFAULT_POINTS)
    );
    // Exact for 1/f.
    let ln = metrics::integrate(Band::new(0.3, 70.0).unwrap(), 7, |f| 1.0 / f);
    assert!((ln - (70.0f64 / 0.3).ln()).abs() < 1e-13);
    assert!(Band::new(80.0, 0.5).is_err());
    assert!(Band::new(0.0, 80.0).is_err());
    assert!(Band::new(1.0, 1.0).unwrap_err().to_string().contains("empty"));
}

#[test]
fn time_and_frequency_domain_weighted_rms_agree() {
    let fs = 1000.0;
    let settle = 10.0;
    let weighted = |w: Weighting, signal: &dyn Fn(f64) -> f64, seconds: f64| {
        let mut d = DigitalWeighting::new(w, fs).unwrap();
        let n_settle = (settle * fs) as usize;
        let n = (seconds * fs) as usize;
        let y: Vec<f64> = (0..n_settle + n)
            .map(|i| d.process(signal(i as f64 / fs)))
            .skip(n_settle)
            .collect();
        metrics::rms(&y).unwrap()
    };
    // (1) A sum of sines: a_w² = Σ (a_i²/2) |W(f_i)|².
    let lines = [
        (0.8, 0.3),
        (2.1, 0.5),
        (4.7, 0.4),
        (9.3, 0.6),
        (17.0, 0.2),
        (33.0, 0.3),
        (71.0, 0.5),
    ];
    let signal = |t: f64| {
        lines
            .iter()
            .map(|(f, a)| a * (2.0 * PI * f * t).sin())
            .sum::<f64>()
    };
    for w in [Weighting::Wk, Weighting::Wd] {
        let freq: f64 = lines
            .iter()
            .map(|(f, a)| 0.5 * a * a * w.magnitude(*f).powi(2))
            .sum::<f64>()
            .sqrt();
        let time = weighted(w, &signal, 100.0);
        assert!((time / freq - 1.0).abs() < 0.01, "{w}: {time} vs {freq}");
    }
    // (2) A dense multisine with the flat one-sided PSD G0 on 0.5–80 Hz (lines every 0.1 Hz,
    // amplitude √(2 G0 Δf), seeded phases) against the PSD integral over ISO 2631-1's band;
    // the record is one period of the multisine, 10 s, so the lines are orthogonal.
    let (g0, df) = (0.02, 0.1);
    let mut state = 99u64;
    let lines: Vec<(f64, f64, f64)> = (0..795)
        .map(|k| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let phase = 2.0 * PI * (state >> 11) as f64 / (1u64 << 53) as f64;
            (0.5 + (k as f64 + 0.5) * df, (2.0 * g0 * df).sqrt(), phase)
        })
        .collect();
    // Evaluate the multisine by phasor recurrence (one rotation per line and sample).
    let n_total = ((settle + 1.0 / df) * fs) as usize;
    let mut x = vec![0.0; n_total];
    for (f, a, ph) in &lines {
        let step = nalgebra::Complex::from_polar(1.0, 2.0 * PI * f / fs);
        let mut p = nalgebra::Complex::from_polar(*a, *ph);
        for v in x.iter_mut() {
            *v += p.im;
            p *= step;
        }
    }
    for w in [Weighting::Wk, Weighting::Wd, Weighting::Wc] {
        let mut d = DigitalWeighting::new(w, fs).unwrap();
        let y: Vec<f64> = x.iter().map(|v| d.process(*v)).collect();
        let time = metrics::rms(&y[(settle * fs) as usize..]).unwrap();
        let freq = metrics::rms_from_psd(Some(w), Band::ISO_2631, |_| g0);
        assert!((time / freq - 1.0).abs() < 0.01, "{w}: {time} vs {freq}");
    }
}

/// The hint of a refused rate is the true minimum: every whole rate from twice the top band to
/// one below it is refused, it and a span above it are accepted, and an absurdly high rate is
/// called too high (with a maximum that is itself accepted), never "too low by -inf dB".
#[test]
fn a_refused_rate_names_the_true_minimum_and_a_huge_rate_is_too_high() {
    for w in Weighting::ALL {
        let min = DigitalWeighting::minimum_rate_hz(w);
        assert!(min > 160.0 && min < 1000.0, "{w}: {min}");
        assert!(DigitalWeighting::new(w, min).is_ok(), "{w}: {min}");
        for fs in [min + 1.0, min * 1.5, 1000.0, 1e4, 1e5] {
            assert!(DigitalWeighting::new(w, fs).is_ok(), "{w}: {fs}");
        }
        let mut fs = 161.0;
        while fs < min {
            let e = DigitalWeighting::new(w, fs).unwrap_err();
            let text = e.to_string();
            assert!(
                text.contains("too low") && text.contains(&format!("use at least {min} Hz")),
                "{w} at {fs}: {text}"
            );
            fs += 1.0;
        }
    }
    // Wk: about 390 Hz (the old hint said "more than 160 Hz" at 150 Hz).
    let min = DigitalWeighting::minimum_rate_hz(Weighting::Wk);
    assert!((380.0..=400.0).contains(&min), "{min}");
    let text = DigitalWeighting::new(Weighting::Wk, 150.0)
        .unwrap_err()
        .to_string();
    assert!(text.contains(&format!("use at least {min} Hz")), "{text}");

    let e = DigitalWeighting::new(Weighting::Wk, 1e9).unwrap_err();
    let RateError::TooHigh { maximum_hz, .. } = e else {
        panic!("{e:?}")
    };
    assert!(maximum_hz > 1e5 && maximum_hz < 1e9, "{maximum_hz}");
    assert!(DigitalWeighting::new(Weighting::Wk, maximum_hz).is_ok());
    let text = e.to_string();
    assert!(text.contains("too high") && !text.contains("inf"), "{text}");
}
