//! The frequency-domain ride response (interpreted path) against closed forms and physical
//! limits, its grid convergence, the time-domain simulation against it, and the dynamic-size
//! Newmark against the runtime's fixed-size one.

use nalgebra::{Complex, DVector, SVector};
use ridegen::runtime::Model as _;
use ridegen::runtime::float::max_nan;
use ridegen::runtime::metrics::{self, Band};
use ridegen::runtime::road::{RoadClass, RoadProfile};
use ridegen::runtime::time::Newmark;
use ridegen::runtime::weighting::Weighting;
use ridegen_analysis::interpreted::InterpretedModel;
use ridegen_analysis::response::{
    self as response, ContactTransfers, LogGrid, OutputRequest, contact_offsets, ride_response,
    third_octave_rms,
};
use ridegen_analysis::simulate::{self, DynamicNewmark, SimulationSettings};
use ridegen_model_spec::derive::{Derivation, derive};
use ridegen_model_spec::spec::{Model, load, load_file};
use std::f64::consts::PI;
use std::path::Path;

ridegen::model!(TractorSemitrailer, "models/tractor_semitrailer.yaml");

fn tractor() -> (Model, Derivation) {
    let m = load_file(Path::new("models/tractor_semitrailer.yaml")).expect("loads");
    let d = derive(&m).expect("derives");
    (m, d)
}

fn output_index(d: &Derivation, name: &str) -> usize {
    d.outputs
        .iter()
        .position(|o| o.name == name)
        .expect("output exists")
}

/// A quarter car without tire damping, so the classical closed form applies.
const QUARTER_NO_TIRE_DAMPING: &str = r#"
model: quarter_closed_form
parameters:
  m_s: {value: 250, unit: kg, assumed: true, note: "test"}
  m_u: {value: 35, unit: kg, assumed: true, note: "test"}
  k_s: {value: 16000, unit: N/m, assumed: true, note: "test"}
  c_s: {value: 1000, unit: N*s/m, assumed: true, note: "test"}
  k_t: {value: 160000, unit: N/m, assumed: true, note: "test"}
bodies:
  body: {mass: m_s, motions: [bounce]}
axles:
  wheel: {body: body, x: 0, mass: m_u, suspension: {stiffness: k_s, damping: c_s}, tire: {stiffness: k_t}}
outputs:
  body_vertical: {kind: vertical_acceleration, point: body}
"#;

/// The classical result for the sprung-mass acceleration variance of a quarter car (no tire
/// damping) under white road-velocity input. With states `z_s − z_u`, `ż_s`, `z_u − r`, `ż_u`
/// and `ṙ = w(t)`, `E[w(t)w(t+τ)] = S δ(τ)`, the stationary Lyapunov equation
/// `A P + P Aᵀ + S B Bᵀ = 0` solved by hand (or by any computer algebra) gives
/// `σ²(z̈_s) = S (k_t c_s² + k_s² (m_s + m_u)) / (2 c_s m_s²)`. The one-sided velocity PSD is
/// `G_v = 2S` per Hz, and an ISO 8608 road with `w = 2` has the white velocity PSD
/// `G_v = (2π)² Gd(n0) n0² V`. So `σ² = G_v (k_t c_s² + k_s²(m_s + m_u)) / (4 c_s m_s²)`.
#[test]
fn quarter_car_body_acceleration_matches_the_white_velocity_closed_form() {
    let model = load(QUARTER_NO_TIRE_DAMPING, "inline.yaml").expect("loads");
    let d = derive(&model).expect("derives");
    let params = model.default_parameters();
    let m = InterpretedModel::new(&d, &params).expect("evaluates");
    let (ms, mu, ks, cs, kt) = (250.0, 35.0, 16000.0, 1000.0, 160000.0);
    let v = 20.0;
    // A road band far wider than the integration band, so the input is white in velocity there.
    let road = RoadProfile {
        gd_n0: 1e-4,
        n0: 0.1,
        waviness: 2.0,
        n_min: 1e-6,
        n_max: 1e4,
    };
    road.validate().expect("valid road");
    let grid = LogGrid::new(Band::new(1e-3, 1e4).expect("band"), 20_000).expect("grid");
    let req = [OutputRequest {
        index: 0,
        weighting: None,
    }];
    let r = ride_response(&m, &params, &req, &road, v, &grid).expect("response");
    let gv = (2.0 * PI).powi(2) * road.gd_n0 * road.n0 * road.n0 * v;
    let exact = (gv * (kt * cs * cs + ks * ks * (ms + mu)) / (4.0 * cs * ms * ms)).sqrt();
    let got = r.outputs[0].rms;
    assert!(
        (got / exact - 1.0).abs() < 1e-5,
        "rms {got} vs closed form {exact} (ratio {})",
        got / exact
    );
    // Sensitivity: the closed form with the tire term dropped is far off, so the test can fail.
    let wrong = (gv * ks * ks * (ms + mu) / (4.0 * cs * ms * ms)).sqrt();
    assert!((got / wrong - 1.0).abs() > 0.1);
}

#[test]
fn contacts_are_the_table_2_stations_behind_the_steer_axle() {
    let (model, _) = tractor();
    let p = model.default_parameters();
    let offsets = contact_offsets(&model, &p).expect("stations evaluate");
    let (b1, b2, b3, b4, b5, b6, b7, b8) = (1.511, 1.642, 3.042, 3.91, 3.5, 1.991, 5.31, 2.51);
    let expected = [
        ("q_1", 0.0),
        ("q_2", b1 + b2),
        ("q_3", b1 + b3),
        ("q_4", b1 + b6 + b5 + b8),
        ("q_5", b1 + b6 + b5 + b4),
        ("q_6", b1 + b6 + b5 + b7),
    ];
    assert_eq!(offsets.len(), 6);
    for ((name, d), (en, ed)) in offsets.iter().zip(expected) {
        assert_eq!(name, en);
        assert!((d - ed).abs() < 1e-12, "{name}: {d} vs {ed}");
    }
}

/// At very low frequency the whole vehicle follows the road: every point's vertical
/// acceleration per unit road elevation tends to −ω² (phase π), whatever the wheelbase delays.
#[test]
fn the_vehicle_follows_the_road_quasi_statically() {
    let (_, d) = tractor();
    let model = d.model.clone();
    let p = model.default_parameters();
    let m = InterpretedModel::new(&d, &p).expect("evaluates");
    let seat = output_index(&d, "driver_seat_vertical");
    let f = 0.005;
    let t = ContactTransfers::compute(&m, &[seat], &[f]).expect("solves");
    let offsets: Vec<f64> = contact_offsets(&model, &p)
        .expect("ok")
        .iter()
        .map(|c| c.1)
        .collect();
    let h = t.filtered(0, &offsets, 20.0)[0];
    let w2 = (2.0 * PI * f).powi(2);
    assert!((h.re / -w2 - 1.0).abs() < 2e-3, "H/(−ω²) = {}", h / -w2);
    assert!(h.im.abs() < 0.05 * w2, "{h}");
    // The per-contact transfers add up to the same limit (static load shares sum to one).
    let sum: Complex<f64> = t.h[0].iter().sum();
    assert!((sum.re / -w2 - 1.0).abs() < 2e-3);
}

/// Wheelbase filtering with the sign convention of the runtime: a later contact lags. For a
/// single-frequency check, the filtered transfer must equal the runtime's generic frequency
/// response (LU) with `road::contact_phasors` as inputs.
#[test]
fn wheelbase_filtering_matches_the_runtime_response_with_contact_phasors() {
    let (_, d) = tractor();
    let model = d.model.clone();
    let p = model.default_parameters();
    let m = InterpretedModel::new(&d, &p).expect("evaluates");
    let offsets: Vec<f64> = contact_offsets(&model, &p)
        .expect("ok")
        .iter()
        .map(|c| c.1)
        .collect();
    let offs: [f64; 6] = core::array::from_fn(|j| offsets[j]);
    let gp = TractorSemitrailerParams::default();
    let mats = TractorSemitrailer::matrices(&gp);
    let maps = TractorSemitrailer::output_maps(&gp);
    let outputs: Vec<usize> = (0..16).collect();
    let freqs = [0.7, 1.9, 3.3, 9.8, 41.0];
    let t = ContactTransfers::compute(&m, &outputs, &freqs).expect("solves");
    for v in [11.0, 16.7] {
        for (k, &f) in freqs.iter().enumerate() {
            let w = 2.0 * PI * f;
            let u = ridegen::runtime::road::contact_phasors(w, &offs, v);
            let y = ridegen::runtime::frequency::response_lu(&mats, &maps, w, &u).expect("regular");
            for (o, yo) in y.iter().enumerate() {
                let h = t.filtered(o, &offsets, v)[k];
                let scale = yo.norm().max(1e-300);
                assert!(
                    (h - yo).norm() / scale < 1e-9,
                    "output {o} at {f} Hz, {v} m/s: {h} vs {}",
                    yo
                );
            }
        }
    }
}

#[test]
fn weighted_rms_converges_on_the_log_grid() {
    let (_, d) = tractor();
    let p = d.model.default_parameters();
    let m = InterpretedModel::new(&d, &p).expect("evaluates");
    let req = response::default_requests(&m);
    let road = RoadProfile::iso8608(RoadClass::B);
    let value = |points: usize| {
        let grid = LogGrid::new(Band::ISO_2631, points).expect("grid");
        let r = ride_response(&m, &p, &req[..3], &road, 60.0 / 3.6, &grid).expect("response");
        [
            r.outputs[0].weighted_rms,
            r.outputs[1].weighted_rms,
            r.outputs[2].weighted_rms,
        ]
    };
    let fine = value(16_000);
    let default = value(response::DEFAULT_POINTS);
    let coarse = value(60);
    for o in 0..3 {
        let e_default = (default[o] / fine[o] - 1.0).abs();
        let e_coarse = (coarse[o] / fine[o] - 1.0).abs();
        assert!(e_default < 1e-6, "output {o}: 2000-point error {e_default}");
        // The check has teeth: a coarse grid is visibly off.
        assert!(
            e_coarse > 20.0 * e_default,
            "output {o}: coarse {e_coarse} vs default {e_default}"
        );
    }
}

#[test]
fn log_grid_integrates_like_the_runtime_rule() {
    let band = Band::new(0.5, 80.0).expect("band");
    let grid = LogGrid::new(band, 777).expect("grid");
    let g = |f: f64| (f / 3.0).sin().powi(2) / (1.0 + f);
    let samples: Vec<f64> = grid.frequencies().iter().map(|&f| g(f)).collect();
    let ours = grid.integrate(&samples);
    let theirs = metrics::integrate(band, 777, g);
    assert!((ours / theirs - 1.0).abs() < 1e-13, "{ours} vs {theirs}");
    // Exact for 1/f.
    let inv: Vec<f64> = grid.frequencies().iter().map(|f| 1.0 / f).collect();
    assert!((grid.integrate(&inv) / (160f64).ln() - 1.0).abs() < 1e-13);
}

#[test]
fn third_octave_bands_partition_the_mean_square() {
    let band = Band::new(0.5, 80.0).expect("band");
    let grid = LogGrid::new(band, 4000).expect("grid");
    let psd: Vec<f64> = grid
        .frequencies()
        .iter()
        .map(|&f| 1.0 / (1.0 + (f - 2.0).powi(2)))
        .collect();
    let total = grid.integrate(&psd);
    // Bands −3 (0.5 Hz, from 0.447 Hz) to 19 (80 Hz, to 89 Hz) cover the grid.
    let bands = third_octave_rms(&grid, &psd, -3..=19);
    let sum: f64 = bands.iter().map(|(_, r)| r * r).sum();
    assert!((sum / total - 1.0).abs() < 1e-4, "{sum} vs {total}");
    assert_eq!(bands[3].0, 1.0);
    // A PSD of 1 in the 1 Hz band alone: band r.m.s.² = its width 10^0.05 − 10^−0.05 Hz.
    let ones = vec![1.0; 4000];
    let b = third_octave_rms(&grid, &ones, [0]);
    let width = 10f64.powf(0.05) - 10f64.powf(-0.05);
    assert!((b[0].1.powi(2) / width - 1.0).abs() < 1e-5, "{}", b[0].1.powi(2));
}

#[test]
fn bad_inputs_are_errors() {
    assert!(response::speed_mps(-10.0).is_err());
    assert!(response::speed_mps(0.0).is_err());
    assert!(response::speed_mps(f64::NAN).is_err());
    assert!(response::parse_band("80-0.5").is_err());
    assert!(response::parse_band("5-5").is_err());
    assert!(response::parse_band("x-3").is_err());
    assert!(response::parse_band("0.5-80").is_ok());
    assert!(LogGrid::new(Band::ISO_2631, 1).is_err());
    assert!(LogGrid::new(Band::ISO_2631, usize::MAX).is_err());
}

/// The interpreted Newmark on dynamic matrices steps exactly like the runtime's fixed-size
/// Newmark on the generated model (same scheme, different code).
#[test]
fn dynamic_newmark_matches_the_generated_fixed_size_newmark() {
    let (_, d) = tractor();
    let p = d.model.default_parameters();
    let m = InterpretedModel::new(&d, &p).expect("evaluates");
    let gp = TractorSemitrailerParams::default();
    let mats = TractorSemitrailer::matrices(&gp);
    let h = 2e-3;
    let mut fixed = Newmark::<TractorSemitrailer, 9, 6, 16>::new(&mats, h).expect("integrator");
    let mut dynamic = DynamicNewmark::new(&m, h).expect("integrator");
    let offs = [0.0, 3.153, 4.553, 9.512, 10.912, 12.312];
    let road = |t: f64| -> ([f64; 6], [f64; 6]) {
        let v = 15.0;
        let r = core::array::from_fn(|j| 0.01 * (3.0 * (v * t - offs[j])).sin());
        let rd = core::array::from_fn(|j| 0.03 * v * (3.0 * (v * t - offs[j])).cos());
        (r, rd)
    };
    let (r0, rd0) = road(0.0);
    fixed.set_state(SVector::zeros(), SVector::zeros(), &r0, &rd0);
    dynamic.set_state(
        DVector::zeros(9),
        DVector::zeros(9),
        &DVector::from_row_slice(&r0),
        &DVector::from_row_slice(&rd0),
    );
    let mut worst = 0.0_f64;
    let mut scale = 0.0_f64;
    for n in 1..=1500 {
        let (r, rd) = road(n as f64 * h);
        fixed.advance(&r, &rd);
        dynamic.advance(&DVector::from_row_slice(&r), &DVector::from_row_slice(&rd));
        for i in 0..9 {
            worst = max_nan(worst, (fixed.a[i] - dynamic.a[i]).abs());
            scale = max_nan(scale, fixed.a[i].abs());
        }
    }
    assert!(scale > 1e-3, "the road excites the model");
    assert!(
        worst / scale < 1e-9,
        "max acceleration difference {worst} (scale {scale})"
    );
}

fn time_vs_frequency(
    model_path: &str,
    output: &str,
    road: RoadProfile,
    v: f64,
    duration: f64,
) -> (f64, f64, f64) {
    let m = load_file(Path::new(model_path)).expect("loads");
    let d = derive(&m).expect("derives");
    let p = m.default_parameters();
    let im = InterpretedModel::new(&d, &p).expect("evaluates");
    let index = output_index(&d, output);
    let req = [OutputRequest {
        index,
        weighting: Some(Weighting::Wk),
    }];
    let grid = LogGrid::new(Band::ISO_2631, 2000).expect("grid");
    let fd = ride_response(&im, &p, &req, &road, v, &grid).expect("response");
    let settings = SimulationSettings {
        road,
        speed_mps: v,
        duration_s: duration,
        rate_hz: 400.0,
        seed: 7,
        lead_in_s: 5.0,
        tracks: None,
    };
    let sim = simulate::simulate(&im, &p, &req, &settings, &ridegen_analysis::progress::NoProgress)
        .expect("simulates");
    (
        fd.outputs[0].weighted_rms,
        sim.outputs[0].metrics.a_w,
        sim.outputs[0].metrics.vdv,
    )
}

/// A long record's time-domain a_w (realisation → Newmark → digital Wk) agrees with the
/// frequency-domain a_w, and the VDV with the Gaussian estimate `a_w (3T)^{1/4}`.
#[test]
fn time_domain_a_w_agrees_with_the_frequency_domain_quarter_car() {
    let road = RoadProfile::iso8608(RoadClass::C)
        .with_band(0.011, 1.0)
        .expect("band");
    let (fd, td, vdv) = time_vs_frequency("models/quarter_car.yaml", "body_vertical", road, 20.0, 100.0);
    assert!((td / fd - 1.0).abs() < 0.03, "time {td} vs frequency {fd}");
    let gaussian = fd * (3.0_f64 * 100.0).powf(0.25);
    assert!(
        (vdv / gaussian - 1.0).abs() < 0.06,
        "VDV {vdv} vs Gaussian {gaussian}"
    );
}

/// The same on the tractor semi-trailer: six delayed contacts, so this also checks the sign of
/// the wheelbase delays (advancing instead of delaying the rear contacts changes |H|²).
#[test]
fn time_domain_a_w_agrees_with_the_frequency_domain_tractor() {
    let road = RoadProfile::iso8608(RoadClass::B)
        .with_band(0.011, 0.8)
        .expect("band");
    let (fd, td, _) = time_vs_frequency(
        "models/tractor_semitrailer.yaml",
        "driver_seat_vertical",
        road,
        50.0 / 3.6,
        60.0,
    );
    assert!((td / fd - 1.0).abs() < 0.04, "time {td} vs frequency {fd}");
}

/// The simulation's road input is the grid realisation the documented rule gives (the shortest
/// even 2·3·5 transform with Δn ≤ n_min, a period ≥ 1.05 × the distance and ≥ MIN_HARMONICS
/// bins), sampled exactly at `x = V t − d_j` for every contact: against the harmonic sum of that
/// realisation to 1e-12 of the r.m.s.
#[test]
fn simulated_road_input_is_the_grid_realisation_at_every_contact() {
    use ridegen::runtime::road::{FftGrid, Realisation};
    let (m, d) = tractor();
    let p = m.default_parameters();
    let im = InterpretedModel::new(&d, &p).expect("evaluates");
    let req = [OutputRequest {
        index: output_index(&d, "driver_seat_vertical"),
        weighting: Some(Weighting::Wk),
    }];
    let road = RoadProfile::iso8608(RoadClass::B);
    let (v, rate, lead_s, duration) = (50.0 / 3.6, 500.0, 1.0, 3.0);
    let settings = SimulationSettings {
        road,
        speed_mps: v,
        duration_s: duration,
        rate_hz: rate,
        seed: 11,
        lead_in_s: lead_s,
        tracks: None,
    };
    let sim = simulate::simulate(&im, &p, &req, &settings, &ridegen_analysis::progress::NoProgress)
        .expect("simulates");
    let (lead, total) = (500usize, 2000usize);
    let dx = v / rate;
    let contacts = contact_offsets(&m, &p).expect("stations");
    let span = contacts.iter().map(|c| c.1).fold(0.0, f64::max);
    let distance = dx * total as f64 + span;
    let wanted = (1.05 * distance / dx)
        .max(simulate::MIN_HARMONICS as f64 / ((road.n_max - road.n_min) * dx))
        .max(1.0 / (road.n_min * dx))
        .ceil() as usize;
    let grid = FftGrid::new(dx, FftGrid::fast_len(wanted).unwrap()).unwrap();
    let r = Realisation::on_grid(&road, grid, 11).expect("realisation");
    assert_eq!(sim.harmonics, r.realisation().harmonics().len());
    assert!(!sim.repeats);
    assert_eq!(sim.contacts.len(), 6);
    for ((name, dj, z), (_, d_expected)) in sim.contacts.iter().zip(&contacts) {
        assert_eq!(dj, d_expected);
        let (z_ref, _) = r
            .realisation()
            .sample_with_slope(lead as f64 * dx - dj, dx, total - lead);
        let rms = (z_ref.iter().map(|v| v * v).sum::<f64>() / z_ref.len() as f64).sqrt();
        let worst = z
            .iter()
            .zip(&z_ref)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, max_nan);
        assert!(worst <= 1e-12 * rms, "{name}: {worst:e} of r.m.s. {rms:e}");
    }
}

#[test]
fn simulation_refuses_a_rate_too_low_for_the_weighting() {
    let req = [OutputRequest {
        index: 0,
        weighting: Some(Weighting::Wk),
    }];
    let e = simulate::check_rate(&req, 150.0).expect_err("refused");
    assert!(e.to_string().contains("too low for Wk"), "{e}");
    assert!(simulate::check_rate(&req, 1000.0).is_ok());
}

#[test]
fn nominal_band_frequencies_print_cleanly() {
    use ridegen::runtime::weighting::{FIRST_BAND, THIRD_OCTAVE_CENTRES};
    for (i, &f) in THIRD_OCTAVE_CENTRES.iter().enumerate() {
        assert_eq!(response::nominal_band_hz(FIRST_BAND + i as i32), f);
    }
    assert_eq!(response::nominal_band_hz(-17), 0.02);
    assert_eq!(response::nominal_band_hz(-8).to_string(), "0.16");
}

/// The tabulated ISO 2631:1978 8 h FDP boundary follows its shape law (∝ f^−½ to 4 Hz, flat to
/// 8 Hz, ∝ f above) within the rounding to the R10 series (steps of 10^0.1, so ±12 %/2), and
/// the reduced-comfort boundary is it divided by 3.15.
#[test]
fn the_1978_boundary_table_follows_its_law() {
    use ridegen_cli::report::boundary::{FDP_8H_VERTICAL, fdp_8h_vertical_law, reduced_comfort_8h_vertical};
    assert_eq!(FDP_8H_VERTICAL.len(), 20);
    assert_eq!(FDP_8H_VERTICAL[0].0, 1.0);
    assert_eq!(FDP_8H_VERTICAL[19].0, 80.0);
    for (f, a) in FDP_8H_VERTICAL {
        let law = fdp_8h_vertical_law(f);
        assert!((a / law - 1.0).abs() < 0.035, "{f} Hz: table {a} vs law {law}");
    }
    for w in FDP_8H_VERTICAL.windows(2) {
        assert!(w[1].0 > w[0].0);
    }
    let rc = reduced_comfort_8h_vertical();
    assert!((rc[7].1 - 0.1).abs() < 1e-12, "0.315/3.15 = 0.1 m/s² at 5 Hz");
}

/// A simulation's progress counts every time step, lead-in and record (a long record shows
/// its progress), and ends at its total.
#[test]
fn a_simulation_reports_its_time_steps() {
    use std::sync::atomic::{AtomicU64, Ordering};
    #[derive(Default)]
    struct Count {
        total: AtomicU64,
        done: AtomicU64,
        finished: AtomicU64,
    }
    impl ridegen_analysis::progress::Progress for Count {
        fn start(&self, _what: &str, total: u64, _done: u64) {
            self.total.store(total, Ordering::SeqCst);
        }
        fn advance(&self, steps: u64) {
            self.done.fetch_add(steps, Ordering::SeqCst);
        }
        fn finish(&self) {
            self.finished.fetch_add(1, Ordering::SeqCst);
        }
    }
    let m = load_file(Path::new("models/quarter_car.yaml")).expect("loads");
    let d = derive(&m).expect("derives");
    let p = m.default_parameters();
    let im = InterpretedModel::new(&d, &p).expect("evaluates");
    let req = [OutputRequest {
        index: output_index(&d, "body_vertical"),
        weighting: Some(Weighting::Wk),
    }];
    let settings = SimulationSettings {
        road: RoadProfile::iso8608(RoadClass::B),
        speed_mps: 20.0,
        duration_s: 150.0,
        rate_hz: 500.0,
        seed: 3,
        lead_in_s: 2.0,
        tracks: None,
    };
    let count = Count::default();
    simulate::simulate(&im, &p, &req, &settings, &count).expect("simulates");
    // 2 s of lead-in and 150 s of record at 500 Hz: more than one 65 536-step chunk.
    assert_eq!(count.total.load(Ordering::SeqCst), (2 + 150) * 500);
    assert_eq!(count.done.load(Ordering::SeqCst), (2 + 150) * 500);
    assert_eq!(count.finished.load(Ordering::SeqCst), 1);
}
