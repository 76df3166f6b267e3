//! A study's `time_domain:` comparison (linear against nonlinear, on one shared road
//! realisation per case), against references it does not use: the frequency domain's a_w
//! (the linear run is an estimate of it), the linear run itself where no wheel lifts (the
//! nonlinear run must equal it), and the Gaussian prediction of the airborne fraction from the
//! frequency domain's dynamic load coefficient.

use ridegen_analysis::interpreted::InterpretedModel;
use ridegen_analysis::study::{self, load_study_str};
use std::path::Path;

fn study_text(extra: &str) -> String {
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/tractor_semitrailer.yaml");
    format!(
        "study: td
model: {}
outputs:
  driver_seat_vertical: {{weighting: Wk}}
  tire_force_6: {{weighting: none}}
speeds_kmh: [60]
roads:
  rough: {{road: \"iso8608:C\"}}
  smooth: {{road: \"iso8608:A\"}}
loads:
  low: {{set: {{m_s: 7790 kg, I_s: 101224 kg*m^2}}}}
{extra}",
        model.display()
    )
}

/// The standard normal distribution function (Abramowitz & Stegun 7.1.26, |error| < 1.5e-7).
fn normal_cdf(x: f64) -> f64 {
    let z = x.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * z);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736 + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erfc = poly * (-z * z).exp();
    if x >= 0.0 { 1.0 - 0.5 * erfc } else { 0.5 * erfc }
}

#[test]
fn the_linear_run_estimates_the_frequency_domain_and_lift_off_follows_the_load_coefficient() {
    let text = study_text("time_domain: {duration_s: 120, rate_hz: 500, seed: 2, lift_off: all}\n");
    let s = load_study_str(&text, Path::new("td.yaml")).unwrap_or_else(|e| panic!("{e}"));
    let results = study::run(&s).expect("runs");
    let td = study::time_domain::run(&s, &results, &ridegen_analysis::progress::NoProgress)
        .expect("time domain")
        .expect("declared");
    assert_eq!(td.roads, "iso8608", "no reference: the stated roads");
    let load = &s.loads[0].params;
    let im = InterpretedModel::new(&s.derivation, load).expect("evaluates");
    let p6 = im.static_equilibrium().expect("statics").contact_loads[5].1;
    for (ri, road) in s.roads.iter().enumerate() {
        let case = td.case(ri, 0, 0);
        let freq = results.iso.values[ri][0][0][0].weighted_rms;
        // 120 s of a Wk-weighted seat acceleration (a few Hz wide): the mean square's relative
        // standard error is about 1/√(B T) ≈ 5 %, the r.m.s.'s half of it.
        let lin = case.linear[0];
        assert!(
            (lin / freq - 1.0).abs() < 0.08,
            "{}: time a_w {lin} vs frequency {freq}",
            road.name
        );
        let dlc = results.iso.values[ri][0][0][1].rms / p6;
        let airborne = case
            .elements
            .iter()
            .find(|e| e.element == "axle_6")
            .expect("axle_6 may lift")
            .fraction;
        let gaussian = normal_cdf(-1.0 / dlc);
        if case.elements.iter().all(|e| e.fraction == 0.0) {
            // No wheel lifted: the nonlinear run is the linear one.
            for (a, b) in case.linear.iter().zip(&case.nonlinear) {
                assert!((a - b).abs() <= 1e-9 * a.abs(), "{}: {a} vs {b}", road.name);
            }
            assert!(gaussian < 1e-3, "{}: DLC {dlc} predicts lifting", road.name);
        } else {
            // A Gaussian dynamic force of r.m.s. DLC·P is below −P for Φ(−1/DLC) of the time;
            // the nonlinear record is not Gaussian once wheels lift, so within a factor 2.
            assert!(
                airborne > 0.5 * gaussian && airborne < 2.0 * gaussian,
                "{}: axle_6 airborne {airborne} vs Φ(−1/{dlc}) = {gaussian}",
                road.name
            );
        }
    }
    // The rough road lifts the lightly laden trailer's last wheel; the smooth one does not.
    assert!(td.case(0, 0, 0).elements.iter().any(|e| e.fraction > 0.0));
    assert!(td.case(1, 0, 0).elements.iter().all(|e| e.fraction == 0.0));
}

#[test]
fn a_time_domain_section_is_validated_where_it_is_written() {
    let text = study_text("time_domain: {duration_s: -1, rate_hz: 20, lift_off: sometimes}\n");
    let e = load_study_str(&text, Path::new("td.yaml"))
        .expect_err("invalid")
        .to_string();
    for want in ["time_domain.duration_s", "time_domain.lift_off", "sometimes"] {
        assert!(e.contains(want), "{want} missing from:\n{e}");
    }
    let text = study_text("time_domain: {rate_hz: 20}\n");
    let e = load_study_str(&text, Path::new("td.yaml"))
        .expect_err("too slow")
        .to_string();
    assert!(e.contains("time_domain.rate_hz"), "{e}");
    // Without lift-off and without nonlinear elements in the model, a warning says the two
    // runs are the same (the study still loads).
    let text = study_text("time_domain: {}\n");
    assert!(load_study_str(&text, Path::new("td.yaml")).is_ok());
}

/// A study's own `vibration_totals:` (here the health set, which the model does not declare):
/// every case's a_v is the root-sum-of-squares of the case's weighted axes with ISO 2631-1's
/// health factors written here (x 1.4, z 1.0), beside the model's own comfort total.
#[test]
fn a_study_declares_its_own_vibration_totals() {
    let with = |outputs: &str, totals: &str| {
        let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/tractor_semitrailer.yaml");
        format!(
            "study: totals
model: {}
outputs:
{outputs}
speeds_kmh: [40, 60]
roads:
  rough: {{road: \"iso8608:C\"}}
loads:
  nominal: {{set: {{}}}}
vibration_totals:
{totals}",
            model.display()
        )
    };
    let outputs = "  driver_seat_vertical: {weighting: Wk}\n  driver_seat_fore_aft: {weighting: Wd}";
    let text = with(
        outputs,
        "  seat_health: {factors: health, axes: {x: driver_seat_fore_aft, z: driver_seat_vertical}}\n",
    );
    let s = load_study_str(&text, Path::new("totals.yaml")).unwrap_or_else(|e| panic!("{e}"));
    let results = study::run(&s).expect("runs");
    let json =
        serde_json::to_value(ridegen_cli::report::study::results_json(&s, &results, &[])).expect("json");
    let cases = json["modes"]["iso8608"]["cases"].as_array().expect("cases");
    assert_eq!(cases.len(), 2);
    for c in cases {
        let z = c["outputs"]["driver_seat_vertical"]["weighted_rms"]
            .as_f64()
            .expect("z");
        let x = c["outputs"]["driver_seat_fore_aft"]["weighted_rms"]
            .as_f64()
            .expect("x");
        let health = c["vibration_totals"]["seat_health"]
            .as_f64()
            .expect("the study's total");
        let comfort = c["vibration_totals"]["driver_seat"]
            .as_f64()
            .expect("the model's total");
        let want = ((1.4 * x).powi(2) + z * z).sqrt();
        assert!((health - want).abs() <= 1e-12 * want, "{health} vs {want}");
        assert!((comfort - (x * x + z * z).sqrt()).abs() <= 1e-12 * comfort);
        assert!(health > comfort, "the health set weighs x by 1.4");
    }
    // Its axes must be study outputs, its name must not repeat the model's, and its outputs
    // must exist: each located at the total.
    let e = load_study_str(
        &with(
            "  driver_seat_vertical: {weighting: Wk}",
            "  seat_health: {factors: health, axes: {x: driver_seat_fore_aft, z: driver_seat_vertical}}\n  driver_seat: {axes: {z: driver_seat_vertical}}\n  other: {axes: {z: driver_sat_vertical}}\n",
        ),
        Path::new("totals.yaml"),
    )
    .expect_err("invalid")
    .to_string();
    for want in [
        "vibration_totals.seat_health",
        "the study does not evaluate: driver_seat_fore_aft",
        "the model declares a vibration total 'driver_seat' already",
        "unknown output 'driver_sat_vertical'",
        "did you mean 'driver_seat_vertical'?",
    ] {
        assert!(e.contains(want), "{want} missing from:\n{e}");
    }
}
