//! Snapshots of the Table 5 study (both modes, 4 significant digits) and of the ISO 2631-1
//! weighting tables (|W| at the nominal one-third-octave band frequencies, 4 significant
//! digits), plus the generated-model study against the interpreted one.

use ridegen::runtime::float::max_nan;
use ridegen::runtime::weighting::Weighting;
use ridegen_analysis::engine::{Backend, Generated, Interpreted};
use ridegen_analysis::study::{load_study, run, run_with};
use ridegen_cli::report::study::{sig, table_text};
use std::fmt::Write;
use std::path::Path;

ridegen::model!(TractorSemitrailer, "models/tractor_semitrailer.yaml");

#[test]
fn table5_both_modes() {
    let study = load_study(Path::new("studies/table5.yaml")).expect("the study loads");
    let results = run(&study).expect("the study runs");
    insta::assert_snapshot!("table5", table_text(&study, &results));
}

#[test]
fn weighting_tables() {
    for w in Weighting::ALL {
        let mut s = format!("ISO 2631-1 {} |W(f)| at the nominal band frequencies\n", w.name());
        for n in w.tabulated_bands() {
            let f = ridegen_analysis::response::nominal_band_hz(n);
            let _ = writeln!(s, "{f:>8} {}", sig(w.magnitude(f)));
        }
        insta::assert_snapshot!(format!("weighting_{}", w.name()), s);
    }
}

/// Relative difference that is NaN-proof: NaN or infinite on either side counts as infinitely
/// different.
fn rel(a: f64, b: f64) -> f64 {
    let d = ((a - b) / b).abs();
    if d.is_finite() { d } else { f64::INFINITY }
}

/// The study on the generated model (fixed-size, structure-specialised solver) through the
/// one engine gives the same study as on the interpreted reference (dense LU per frequency), to
/// 1e-9: every case value of both modes, every PSD point and the calibration.
#[test]
fn generated_study_equals_the_interpreted_study() {
    let study = load_study(Path::new("studies/table5.yaml")).expect("the study loads");
    let interpreted = run_with(&study, &mut Interpreted::new(&study.derivation)).expect("runs");
    let mut backend =
        Generated::<TractorSemitrailer, 9, 6, 16>::new(|p: &mut TractorSemitrailerParams, n, v| {
            p.set(n, v).is_ok()
        });
    let generated = run_with(&study, &mut backend).expect("runs");
    let mut worst = 0.0_f64;
    let mut count = 0;
    for (a, b) in [
        (&interpreted.iso, &generated.iso),
        (
            interpreted.calibrated.as_ref().expect("calibrated"),
            generated.calibrated.as_ref().expect("calibrated"),
        ),
    ] {
        for (ra, rb) in a
            .values
            .iter()
            .flatten()
            .flatten()
            .flatten()
            .zip(b.values.iter().flatten().flatten().flatten())
        {
            worst = max_nan(
                max_nan(worst, rel(ra.rms, rb.rms)),
                rel(ra.weighted_rms, rb.weighted_rms),
            );
            count += 2;
        }
        let mut cases = 0;
        for (ri, by_load) in b.values.iter().enumerate() {
            for (li, by_speed) in by_load.iter().enumerate() {
                for (si, by_output) in by_speed.iter().enumerate() {
                    for (oi, v) in by_output.iter().enumerate() {
                        let pa: Vec<f64> = interpreted.psd(a, ri, li, si, oi).collect();
                        let pb: Vec<f64> = generated.psd(b, ri, li, si, oi).collect();
                        assert_eq!((pa.len(), pb.len()), (study.points, study.points));
                        for (x, y) in pa.iter().zip(&pb) {
                            worst = max_nan(worst, if *x == 0.0 && *y == 0.0 { 0.0 } else { rel(*x, *y) });
                        }
                        // The case value is the integral of the case PSD (one fused pass in the
                        // runner; here the PSD is summed on its own).
                        let integral = generated.grid.integrate(&pb);
                        worst = max_nan(worst, rel(v.rms * v.rms, integral));
                        cases += 1;
                    }
                }
            }
        }
        assert_eq!(cases, 27 * 3);
    }
    assert_eq!(count, 2 * 2 * 27 * 3);
    assert!(worst < 1e-9, "largest relative difference {worst}");
    for (c, g) in interpreted.calibration.iter().zip(&generated.calibration) {
        assert!(rel(c.gd_n0, g.gd_n0) < 1e-9);
    }
    // Another model's parameter set is an error, not a silent default.
    let other = ridegen_model_spec::spec::load_file(Path::new("models/quarter_car.yaml"))
        .expect("loads")
        .default_parameters();
    let e = backend.prepare(&other, &[0]).unwrap_err();
    assert!(e.0.contains("is not this model's"), "{e}");
}
