//! The calibrated mode's closed-form fit: one Gd(n0) per road by least squares on ln a_w.

// The tables are indexed [road][load][speed][output] in parallel; index loops read best.
#![allow(clippy::needless_range_loop)]

use ridegen_analysis::study::{load_study_str, run};
use std::fmt::Write;
use std::path::Path;

fn study(reference: Option<&str>) -> String {
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/quarter_car.yaml");
    let mut s = format!(
        "study: fit\nmodel: {}\noutputs:\n  body_vertical: {{weighting: Wk}}\n  tire_force: {{}}\nspeeds_kmh: [30, 60, 90]\n\
         roads:\n  a: {{road: \"iso8608:A\"}}\n  b: {{road: \"gd0=2e-4,w=2\"}}\n\
         loads:\n  light: {{set: {{m_s: 200 kg}}}}\n  heavy: {{set: {{m_s: 300 kg}}}}\n",
        model.display()
    );
    if let Some(r) = reference {
        s.push_str(r);
    }
    s
}

fn path() -> &'static Path {
    Path::new("inline_study.yaml")
}

/// Reference values that are the model's own times 2 on road a and times 0.5 on road b must be
/// fitted exactly by Gd × 4 and Gd × 0.25, with zero residuals.
#[test]
fn an_exact_scale_is_recovered_with_zero_residuals() {
    let base = load_study_str(&study(None), path()).expect("study loads");
    let r0 = run(&base).expect("runs");
    let mut reference = String::from("reference:\n  source: synthetic\n  output: body_vertical\n  values:\n");
    for (ri, (road, k)) in [("a", 2.0), ("b", 0.5)].iter().enumerate() {
        let _ = writeln!(reference, "    {road}:");
        for (li, load) in ["light", "heavy"].iter().enumerate() {
            let vals: Vec<String> = (0..3)
                .map(|si| format!("{:e}", k * r0.iso.values[ri][li][si][0].weighted_rms))
                .collect();
            let _ = writeln!(reference, "      {load}: [{}]", vals.join(", "));
        }
    }
    let s = load_study_str(&study(Some(&reference)), path()).expect("study loads");
    let r = run(&s).expect("runs");
    let cal = r.calibrated.as_ref().expect("calibrated mode");
    for (ri, k) in [2.0_f64, 0.5].iter().enumerate() {
        let c = &r.calibration[ri];
        assert_eq!(c.fitted, 6);
        assert!(
            (c.gd_n0 / (c.stated_gd_n0 * k * k) - 1.0).abs() < 1e-12,
            "road {ri}: {c:?}"
        );
        for li in 0..2 {
            for si in 0..3 {
                let p = s.reference.as_ref().unwrap().values[ri][li][si].unwrap();
                let m = cal.values[ri][li][si][0].weighted_rms;
                assert!((m / p - 1.0).abs() < 1e-12, "residual {}", m / p - 1.0);
                // The other outputs scale by the same factor.
                let t0 = r.iso.values[ri][li][si][1].rms;
                assert!((cal.values[ri][li][si][1].rms / (t0 * k) - 1.0).abs() < 1e-12);
            }
        }
    }
}

/// With scattered reference values the fit is the geometric mean of the ratios: the log
/// residuals of each road sum to zero and the ISO-mode values are untouched.
#[test]
fn scattered_values_give_zero_mean_log_residuals() {
    let reference = "reference:\n  source: synthetic\n  output: body_vertical\n  values:\n    \
                     a: {light: [0.3, 0.5, 0.4], heavy: [0.2, 0.6, 0.45]}\n    b: {light: [1.0, 1.2, 1.1]}\n";
    let s = load_study_str(&study(Some(reference)), path()).expect("study loads");
    let r = run(&s).expect("runs");
    let cal = r.calibrated.as_ref().expect("calibrated");
    let refs = &s.reference.as_ref().unwrap().values;
    for ri in 0..2 {
        let mut sum = 0.0;
        let mut n = 0;
        for li in 0..2 {
            for si in 0..3 {
                if let Some(p) = refs[ri][li][si] {
                    sum += (p / cal.values[ri][li][si][0].weighted_rms).ln();
                    n += 1;
                }
            }
        }
        assert_eq!(
            n,
            if ri == 0 { 6 } else { 3 },
            "road b has values for one load only"
        );
        assert!(sum.abs() < 1e-12, "road {ri}: Σ ln residual = {sum}");
        assert_eq!(r.calibration[ri].fitted, n);
    }
    // The speed trend is a prediction: the fit scales each road as a whole.
    for ri in 0..2 {
        for li in 0..2 {
            let iso: Vec<f64> = (0..3)
                .map(|si| r.iso.values[ri][li][si][0].weighted_rms)
                .collect();
            let c: Vec<f64> = (0..3).map(|si| cal.values[ri][li][si][0].weighted_rms).collect();
            assert!((c[2] / c[0] - iso[2] / iso[0]).abs() < 1e-12);
        }
    }
}
