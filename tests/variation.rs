//! Parameter variation against independent references: the quarter car's closed-form optimum
//! damping and mean square, generated vs interpreted evaluation, exact vs finite-difference
//! sensitivities, and located errors for bad study files.

use ridegen_analysis::study::StudyError;
use ridegen_analysis::variation::engine::{CasePlan, Generated, Interpreted, Workspace, evaluate};
use ridegen_analysis::variation::optimize::optimize;
use ridegen_analysis::variation::sensitivity;
use ridegen_analysis::variation::spec::{VariationStudy, load_variation, load_variation_str};
use ridegen_analysis::variation::sweep::{Variants, assignments};
use std::path::Path;

ridegen::model!(QuarterCar, "models/quarter_car.yaml");
ridegen::model!(TractorSemitrailer, "models/tractor_semitrailer.yaml");

/// A quarter car on a white-velocity road (ISO 8608 waviness 2 over a band much wider than the
/// integration band) with no tire damping, body acceleration unweighted.
fn quarter_car_study(extra: &str) -> VariationStudy {
    let text = format!(
        r#"
study: quarter_car_damping
model: ../models/quarter_car.yaml
outputs:
  body_vertical: {{weighting: none}}
band: {{lo_hz: 0.02, hi_hz: 400}}
grid: {{points: 4000}}
speeds_kmh: [72]
roads:
  white_velocity: {{road: "gd0=1e-4,w=2,nmin=0.0001,nmax=1000"}}
loads:
  no_tire_damping: {{set: {{c_t: 1e-6}}}}
variables:
  c_s: {{set: [c_s], range: [100, 5000], scale: log}}
objective: {{output: body_vertical, quantity: rms}}
{extra}
"#
    );
    load_variation_str(&text, Path::new("tests/quarter_car_damping.yaml"))
        .expect("the quarter-car study loads")
}

/// Closed form for the 2-DOF quarter car without tire damping on road velocity white noise of
/// one-sided PSD `A` (m²/s² per Hz): with `H(s) = z̈_s/ṙ = k_t (c s² + k s) / D(s)`, the table
/// integral `I₄ = (1/2π)∫|H|²dω = [k²(m_s+m_u) + c² k_t] / (2 c m_s²)`, and `E[z̈²] = A I₄ / 2`.
/// Its minimum over `c` is at `c* = k √((m_s+m_u)/k_t)`.
fn closed_form_mean_square(c: f64) -> f64 {
    let (ms, mu, k, kt) = (250.0, 35.0, 16_000.0, 160_000.0);
    let (gd, n0, v) = (1e-4, 0.1, 20.0);
    let a = 4.0 * std::f64::consts::PI.powi(2) * gd * n0 * n0 * v;
    a / 4.0 * (k * k * (ms + mu) / c + c * kt) / (ms * ms)
}

fn quarter_car_backend() -> Generated<QuarterCar, 2, 1, 3> {
    Generated::new(|p: &mut QuarterCarParams, n, v| p.set(n, v).is_ok())
}

#[test]
fn quarter_car_mean_square_matches_the_closed_form() {
    let v = quarter_car_study("");
    let plan = CasePlan::new(&v).unwrap();
    let mut b = quarter_car_backend();
    let mut work = Workspace::default();
    for c in [300.0, 675.0, 1000.0, 3000.0] {
        let e = evaluate(&plan, &v.study, &mut b, &[("c_s", c)], &mut work).unwrap();
        let expected = closed_form_mean_square(c).sqrt();
        let rel = (e.objective / expected - 1.0).abs();
        // The band 0.02–400 Hz truncates the integral: the tail beyond 400 Hz is ~1e-3.
        assert!(
            rel < 2e-3,
            "c = {c}: {} vs closed form {expected} ({rel:e})",
            e.objective
        );
    }
}

#[test]
fn optimizer_finds_the_closed_form_optimum_damping() {
    let v = quarter_car_study("optimizer: {starts: 3, max_evaluations: 200, tolerance: 1e-7, seed: 3}");
    let plan = CasePlan::new(&v).unwrap();
    let o = optimize(
        &v,
        &plan,
        &quarter_car_backend(),
        &ridegen_analysis::variation::NoProgress,
    )
    .unwrap();
    let best = o.best();
    let c_star = 16_000.0 * (285.0f64 / 160_000.0).sqrt();
    let rel = (best.best[0] / c_star - 1.0).abs();
    assert!(rel < 5e-3, "optimum {} vs closed form {c_star}", best.best[0]);
    // The baseline (1000 N·s/m) is worse than the optimum, by the closed form's amount.
    let expected = (closed_form_mean_square(c_star) / closed_form_mean_square(1000.0)).sqrt() - 1.0;
    assert!((o.improvement_percent() / 100.0 - expected).abs() < 2e-3);
    assert!(best.evaluation.feasible());
}

#[test]
fn optimizer_respects_a_binding_constraint() {
    // Softer damping than the comfort optimum lets the body travel more; cap the suspension
    // travel below its value at c* so the constraint binds and the optimum moves to stiffer
    // damping, onto the limit.
    let mut b = quarter_car_backend();
    let c_star = 16_000.0 * (285.0f64 / 160_000.0).sqrt();
    let travel_at = |v: &VariationStudy, plan: &CasePlan, b: &mut Generated<QuarterCar, 2, 1, 3>, c: f64| {
        let e = evaluate(plan, &v.study, b, &[("c_s", c)], &mut Workspace::default()).unwrap();
        e.constraint_values[0].0
    };
    let limited = quarter_car_study(
        "constraints:\n  travel: {measure: rms, outputs: [suspension_travel], max: 1 m}\n\
         optimizer: {starts: 2, max_evaluations: 300, tolerance: 1e-8}",
    );
    let lplan = CasePlan::new(&limited).unwrap();
    let at_star = travel_at(&limited, &lplan, &mut b, c_star);
    let limit = 0.9 * at_star;
    let v = quarter_car_study(&format!(
        "constraints:\n  travel: {{measure: rms, outputs: [suspension_travel], max: {limit}}}\n\
         optimizer: {{starts: 2, max_evaluations: 300, tolerance: 1e-8}}"
    ));
    let vplan = CasePlan::new(&v).unwrap();
    let o = optimize(
        &v,
        &vplan,
        &quarter_car_backend(),
        &ridegen_analysis::variation::NoProgress,
    )
    .unwrap();
    let best = o.best();
    assert!(best.evaluation.feasible(), "{:?}", best.evaluation);
    assert!(
        best.best[0] > c_star * 1.01,
        "the constraint must push the damping up: {}",
        best.best[0]
    );
    let travel = best.evaluation.constraint_values[0].0;
    assert!(
        (travel / limit - 1.0).abs() < 1e-3,
        "on the limit: {travel} vs {limit}"
    );
}

fn best_comfort() -> VariationStudy {
    load_variation(Path::new("studies/best_comfort.yaml")).expect("studies/best_comfort.yaml loads")
}

#[test]
fn generated_and_interpreted_evaluations_agree() {
    let v = best_comfort();
    let plan = CasePlan::new(&v).unwrap();
    let mut generated =
        Generated::<TractorSemitrailer, 9, 6, 16>::new(|p: &mut TractorSemitrailerParams, n, x| {
            p.set(n, x).is_ok()
        });
    let mut interpreted = Interpreted::new(&v.study.derivation);
    let variants = Variants::new(&v).unwrap();
    let mut values = Vec::new();
    let (mut wg, mut wi) = (Workspace::default(), Workspace::default());
    for i in [0, 17, 101] {
        variants.values(&v, i, &mut values);
        let a = assignments(&v, &values);
        let g = evaluate(&plan, &v.study, &mut generated, &a, &mut wg).unwrap();
        let it = evaluate(&plan, &v.study, &mut interpreted, &a, &mut wi).unwrap();
        assert!(
            (g.objective / it.objective - 1.0).abs() < 1e-10,
            "{} vs {}",
            g.objective,
            it.objective
        );
        for (x, y) in g.case_values.iter().zip(&it.case_values) {
            assert!((x / y - 1.0).abs() < 1e-10);
        }
        for ((x, _), (y, _)) in g.constraint_values.iter().zip(&it.constraint_values) {
            assert!((x / y - 1.0).abs() < 1e-9, "constraint {x} vs {y}");
        }
        assert_eq!(g.feasible(), it.feasible());
    }
}

#[test]
fn exact_sensitivities_match_finite_differences() {
    let v = best_comfort();
    let plan = CasePlan::new(&v).unwrap();
    // A spread of kinds: stiffness, damping, mass, inertia, geometry (which moves contacts),
    // tire, seat position, and a load-overridden parameter.
    let names: Vec<String> = [
        "k_1", "c_2", "m_t", "I_t", "b_3", "b_6", "kt_1", "ct_2", "seat_x", "m_s", "a_1",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    // A pitch-plane model: every parameter has an exact value.
    let exact: Vec<f64> = sensitivity::exact(&v, &plan, &names)
        .unwrap()
        .into_iter()
        .map(|e| e.expect("derived"))
        .collect();
    let mut b = Interpreted::new(&v.study.derivation);
    let fd = sensitivity::finite_difference(&v, &plan, &mut b, &names, 1e-3).unwrap();
    for ((n, e), f) in names.iter().zip(&exact).zip(&fd) {
        assert!(
            (e - f).abs() < 2e-5 + 1e-4 * e.abs(),
            "{n}: exact {e} vs finite difference {f}"
        );
    }
    // Not trivially zero: the seat position and the steer spring matter.
    assert!(exact[0].abs() > 0.1 && exact[8].abs() > 0.1, "{exact:?}");
}

fn load_error(extra: &str, replace: Option<(&str, &str)>) -> String {
    load_error_all(extra, replace.as_slice())
}

fn load_error_all(extra: &str, replace: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string("studies/best_comfort.yaml").unwrap();
    for &(from, to) in replace {
        assert!(text.contains(from), "fixture text '{from}' not found");
        text = text.replace(from, to);
    }
    text.push_str(extra);
    match load_variation_str(&text, Path::new("studies/bad.yaml")) {
        Ok(_) => panic!("expected an error"),
        Err(StudyError::Invalid(d)) => d.to_string(),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_study_files_get_located_errors() {
    // (text replaced in the study, fragments the error must contain)
    type Case<'a> = (Option<(&'a str, &'a str)>, &'a [&'a str]);
    let cases: &[Case] = &[
        (
            Some(("set: [k_1], range", "set: [k_l], range")),
            &[
                "unknown parameter 'k_l'",
                "did you mean 'k_1'?",
                "variables.k_steer.set[0]",
                "bad.yaml:",
            ],
        ),
        (
            Some(("range: [150 kN/m, 700 kN/m]", "range: [700 kN/m, 700 kN/m]")),
            &["the range is empty", "variables.k_steer.range"],
        ),
        (
            Some(("range: [150 kN/m, 700 kN/m]", "range: [900 kN/m, 700 kN/m]")),
            &["lower bound", "above the upper bound", "variables.k_steer.range"],
        ),
        (
            Some(("range: [150 kN/m, 700 kN/m]", "range: [150 kg, 700 kN/m]")),
            &["unit 'kg'", "variables.k_steer.range[0]"],
        ),
        (
            Some(("max: 150 mm}", "max: 150 mm, min: 200 mm}")),
            &["no value is feasible", "constraints.static_deflection"],
        ),
        (
            Some(("outputs: \"tire_force_*\"", "outputs: \"tyre_force_*\"")),
            &[
                "no model output matches 'tyre_force_*'",
                "did you mean 'tire_force_1'?",
            ],
        ),
        (
            Some(("method: halton", "method: sobel")),
            &["unknown sampling method 'sobel'", "sampling.method"],
        ),
        (
            Some(("set: [c_1]", "set: [m_s]")),
            &["set by load 'low'", "variables.c_steer.set[0]"],
        ),
        (
            Some(("set: [k_2, k_3]", "set: [k_2, c_2]")),
            &["different dimensions", "variables.k_drive.set"],
        ),
        (
            Some(("aggregate: mean", "aggregate: average")),
            &["unknown aggregate 'average'", "objective.aggregate"],
        ),
        (
            Some(("max: 20 mm}", "max: -20 mm}")),
            &["must be positive", "constraints.suspension_travel.max"],
        ),
        (
            Some(("700 kN/m], scale: log", "700 kN/m], scale: logarithmic")),
            &["unknown scale 'logarithmic'", "variables.k_steer.scale"],
        ),
    ];
    for (replace, expected) in cases {
        let e = load_error("", *replace);
        for x in *expected {
            assert!(e.contains(x), "expected '{x}' in:\n{e}");
        }
        // Located: file:line:column.
        assert!(e.contains("bad.yaml:"), "no location in:\n{e}");
    }
    // Several problems at once are all reported.
    let e = load_error_all(
        "",
        &[
            ("set: [k_1]", "set: [k_l]"),
            ("range: [2 kN*s/m, 40 kN*s/m]", "range: [40 kN*s/m, 2 kN*s/m]"),
        ],
    );
    assert!(
        e.contains("unknown parameter 'k_l'") && e.contains("variables.c_steer.range"),
        "{e}"
    );
    assert!(e.contains("2 errors"), "{e}");
}

#[test]
fn best_comfort_grid_is_converged() {
    // studies/best_comfort.yaml integrates on 500 points; 2000 change the baseline objective by
    // less than 1e-4 relative (the study file's comment states it).
    let text = std::fs::read_to_string("studies/best_comfort.yaml").unwrap();
    let fine = text.replace("grid: {points: 500}", "grid: {points: 2000}");
    assert_ne!(text, fine);
    let objective = |t: &str| {
        let v = load_variation_str(t, Path::new("studies/best_comfort.yaml")).unwrap();
        let plan = CasePlan::new(&v).unwrap();
        let mut b =
            Generated::<TractorSemitrailer, 9, 6, 16>::new(|p: &mut TractorSemitrailerParams, n, x| {
                p.set(n, x).is_ok()
            });
        evaluate(&plan, &v.study, &mut b, &[], &mut Workspace::default())
            .unwrap()
            .objective
    };
    let (coarse, fine) = (objective(&text), objective(&fine));
    assert!(
        (coarse / fine - 1.0).abs() < 1e-4,
        "500 points {coarse} vs 2000 points {fine}"
    );
}

#[test]
fn grid_designs_enumerate_every_level_combination() {
    let text = r#"
study: grid
model: ../models/quarter_car.yaml
outputs: {body_vertical: {weighting: Wk}}
speeds_kmh: [72]
roads: {b: {road: "iso8608:B"}}
loads: {nominal: {set: {}}}
variables:
  c_s: {set: [c_s], range: [100, 5000], scale: log}
  k_s: {set: [k_s], values: [12 N/mm, 20 N/mm]}
  m_u: {set: [m_u], distribution: {normal: {mean: 35 kg, sd: 3 kg}}}
sampling: {method: grid, levels: 3}
"#;
    let v = load_variation_str(text, Path::new("tests/grid.yaml")).expect("the grid study loads");
    let variants = Variants::new(&v).unwrap();
    // c_s (range, 3 levels) × k_s (list of 2) × m_u (distribution, 3 levels).
    assert_eq!(variants.total(), 18);
    let mut seen = Vec::new();
    let mut values = Vec::new();
    for i in 0..18 {
        variants.values(&v, i, &mut values);
        seen.push(values.clone());
    }
    // The first variable varies slowest: c_s = 100 for the first six variants, then √(100·5000), then 5000.
    let c_levels = [100.0, (100.0f64 * 5000.0).sqrt(), 5000.0];
    // Mid-quantiles of N(35, 3²) at 1/6, 1/2, 5/6: Φ⁻¹(5/6) = 0.967421566101701.
    let m_levels = [
        35.0 - 3.0 * 0.967421566101701,
        35.0,
        35.0 + 3.0 * 0.967421566101701,
    ];
    for (i, x) in seen.iter().enumerate() {
        let (c, k, m) = (i / 6, (i / 3) % 2, i % 3);
        assert!((x[0] / c_levels[c] - 1.0).abs() < 1e-12, "variant {i}: {x:?}");
        assert_eq!(x[1], [12_000.0, 20_000.0][k], "variant {i}: {x:?}");
        assert!((x[2] - m_levels[m]).abs() < 1e-9, "variant {i}: {x:?}");
    }
}

/// The base study and its variation sections are read in one pass: a mistake in each is
/// reported in the same run, each at its own place.
#[test]
fn errors_in_the_base_study_and_the_variation_sections_are_reported_together() {
    let text = std::fs::read_to_string("studies/best_comfort.yaml")
        .unwrap()
        .replace(
            r#"paved: {road: "gd0=1.61e-4,w=2""#,
            r#"paved: {road: "iso8608:Z""#,
        )
        .replace("k_steer: {set: [k_1]", "k_steer: {set: [k_l]");
    let Err(StudyError::Invalid(d)) = load_variation_str(&text, Path::new("studies/bad.yaml")) else {
        panic!("expected diagnostics")
    };
    let got: Vec<(&str, &str, u64, u64)> = d
        .items
        .iter()
        .map(|d| (d.message.as_str(), d.path.as_str(), d.pos.line, d.pos.column))
        .collect();
    assert_eq!(
        got,
        [
            (
                "unknown ISO 8608 class 'Z' — classes are A to H",
                "roads.paved.road",
                29,
                17
            ),
            (
                "unknown parameter 'k_l' (not in the model)",
                "variables.k_steer.set[0]",
                44,
                19
            ),
        ],
        "{d}"
    );
    assert!(d.to_string().ends_with("2 errors in studies/bad.yaml"), "{d}");
    // The road that was rejected is not reported again where the objective names it.
    let text = text.replace(
        "aggregate: mean          # every Table 5 case, weight 1",
        "aggregate: mean\n  cases: [{road: paved}]",
    );
    let Err(StudyError::Invalid(d)) = load_variation_str(&text, Path::new("studies/bad.yaml")) else {
        panic!("expected diagnostics")
    };
    assert_eq!(d.items.len(), 2, "{d}");
}

/// A variation study scales one road shape by each road's Gd(n0): a road of another waviness
/// is a located error at its `road:` (it was an error of the engine without a place, the fuzz
/// harness's seed 2 case 251).
#[test]
fn a_road_of_another_shape_is_located_at_its_road() {
    let e = load_error_all("", &[("\"gd0=9.0e-5,w=2\"", "\"gd0=9.0e-5,w=2.5\"")]);
    let (line, column) = {
        let text = std::fs::read_to_string("studies/best_comfort.yaml").unwrap();
        let at = text.find("\"gd0=9.0e-5,w=2\"").unwrap();
        let line = text[..at].matches('\n').count() + 1;
        let start = text[..at].rfind('\n').map_or(0, |i| i + 1);
        (line, text[start..at].chars().count() + 1)
    };
    assert!(
        e.contains("road 'smooth' has another spectrum shape")
            && e.contains(&format!("studies/bad.yaml:{line}:{column}"))
            && e.contains("roads.smooth.road"),
        "{e}"
    );
}

/// `studies/best_comfort.yaml` with its objective's case selection replaced by `cases` (a
/// YAML fragment under `objective:`), loaded.
fn best_comfort_with(cases: &str) -> Result<VariationStudy, String> {
    let text = std::fs::read_to_string("studies/best_comfort.yaml").unwrap();
    let from = "aggregate: mean          # every Table 5 case, weight 1";
    assert!(text.contains(from), "fixture text not found");
    let text = text.replace(from, &format!("aggregate: mean\n{cases}"));
    load_variation_str(&text, Path::new("studies/best_comfort.yaml")).map_err(|e| match e {
        StudyError::Invalid(d) => d.to_string(),
        e => e.to_string(),
    })
}

/// `(road, load, speed_kmh, weight)` of every case of the objective.
fn case_list(v: &VariationStudy) -> Vec<(String, String, f64, f64)> {
    let s = &v.study;
    v.objective
        .cases
        .iter()
        .map(|c| {
            (
                s.roads[c.road].name.clone(),
                s.loads[c.load].name.clone(),
                s.speeds_kmh[c.speed],
                c.weight,
            )
        })
        .collect()
}

/// `weights:` weights without selecting; `only:` selects the union of its items; together,
/// the weights apply to the selected cases. The weighted mean equals the mean of the
/// unweighted run's case values with those weights (an independent evaluation).
#[test]
fn only_selects_and_weights_weight() {
    let all = best_comfort();
    assert_eq!(all.objective.cases.len(), 27);
    let weighted =
        best_comfort_with("  weights: [{road: paved, weight: 2}, {road: paved, load: high, weight: 3}]")
            .unwrap();
    let got = case_list(&weighted);
    assert_eq!(got.len(), 27, "weights must not drop cases");
    for (road, load, _, w) in &got {
        let want = match (road.as_str(), load.as_str()) {
            ("paved", "high") => 3.0,
            ("paved", _) => 2.0,
            _ => 1.0,
        };
        assert_eq!(*w, want, "{road}/{load}");
    }
    assert!(weighted.warnings.is_empty(), "{:?}", weighted.warnings);

    let only = best_comfort_with("  only: [{road: paved}, {speed_kmh: 40}]").unwrap();
    let got = case_list(&only);
    // 9 paved cases and the 9 at 40 km/h, 3 of which are both.
    assert_eq!(got.len(), 15, "{got:?}");
    assert!(
        got.iter()
            .all(|(r, _, s, w)| (r == "paved" || *s == 40.0) && *w == 1.0),
        "{got:?}"
    );

    let both = best_comfort_with("  only: [{road: smooth}]\n  weights: [{load: low, weight: 4}]").unwrap();
    let got = case_list(&both);
    assert_eq!(got.len(), 9, "{got:?}");
    assert!(
        got.iter()
            .all(|(r, l, _, w)| r == "smooth" && *w == if l == "low" { 4.0 } else { 1.0 }),
        "{got:?}"
    );

    // The weighted mean against the unweighted run's per-case values.
    let run = |v: &VariationStudy| {
        let plan = CasePlan::new(v).unwrap();
        let mut b =
            Generated::<TractorSemitrailer, 9, 6, 16>::new(|p: &mut TractorSemitrailerParams, n, x| {
                p.set(n, x).is_ok()
            });
        evaluate(&plan, &v.study, &mut b, &[], &mut Workspace::default()).unwrap()
    };
    let plain = run(&all);
    let plain_cases = case_list(&all);
    let value = |road: &str, load: &str, speed: f64| {
        let i = plain_cases
            .iter()
            .position(|(r, l, s, _)| r == road && l == load && *s == speed)
            .unwrap();
        plain.case_values[i]
    };
    let (mut num, mut den) = (0.0, 0.0);
    for (r, l, s, w) in case_list(&both) {
        num += w * value(&r, &l, s);
        den += w;
    }
    let e = run(&both);
    let want = num / den;
    assert!(
        (e.objective - want).abs() <= 1e-12 * want.abs(),
        "{} vs {want}",
        e.objective
    );
    // Not the unweighted mean of the same cases (the weights count).
    let unweighted: f64 = case_list(&both)
        .iter()
        .map(|(r, l, s, _)| value(r, l, *s))
        .sum::<f64>()
        / 9.0;
    assert!(
        (e.objective - unweighted).abs() > 1e-6 * want,
        "the weights changed nothing"
    );
}

/// The older `cases:` selects as well as weights: it keeps working, with a located warning
/// saying how many cases it leaves out; mixing it with the new keys is an error; slips in the
/// new keys are located.
#[test]
fn the_older_cases_key_is_warned_about_and_slips_are_located() {
    let legacy = best_comfort_with("  cases: [{road: paved, weight: 2}]").unwrap();
    assert_eq!(legacy.objective.cases.len(), 9);
    let w: Vec<String> = legacy.warnings.iter().map(ToString::to_string).collect();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("18 of the study's 27 cases") && w[0].contains("objective.cases"),
        "{w:?}"
    );
    assert!(w[0].contains("best_comfort.yaml:"), "located: {w:?}");
    // Matching every case leaves none out: no warning.
    let every = best_comfort_with("  cases: [{weight: 1}, {road: paved, weight: 2}]").unwrap();
    assert!(every.warnings.is_empty(), "{:?}", every.warnings);

    let e = best_comfort_with("  cases: [{road: paved}]\n  only: [{road: paved}]").unwrap_err();
    assert!(e.contains("cannot be combined with `only:`"), "{e}");
    let e = best_comfort_with("  weights: [{road: paved, weight: 0}]").unwrap_err();
    assert!(
        e.contains("a weight must be positive") && e.contains("objective.weights[0].weight"),
        "{e}"
    );
    assert!(e.contains("only:"), "the hint names `only:`: {e}");
    let e = best_comfort_with("  weights: [{road: paved}]").unwrap_err();
    assert!(e.contains("weight") && e.contains("objective.weights[0]"), "{e}");
    let e = best_comfort_with("  only: [{road: pavd}]").unwrap_err();
    assert!(e.contains("pavd") && e.contains("paved"), "a suggestion: {e}");
    let e = best_comfort_with("  only: [{road: paved, weight: 2}]").unwrap_err();
    assert!(e.contains("weight"), "only has no weight: {e}");
    // A weight on a case `only:` did not select weights nothing: a warning at its item.
    let stray = best_comfort_with("  only: [{road: paved}]\n  weights: [{road: smooth, weight: 2}]").unwrap();
    let w: Vec<String> = stray.warnings.iter().map(ToString::to_string).collect();
    assert!(
        w.len() == 1 && w[0].contains("objective.weights[0]") && w[0].contains("weights nothing"),
        "{w:?}"
    );
}

/// The optimiser's progress counts its budget: a start that converges early hands back what it
/// did not use, so the bar ends at its total (its ETA is the remaining budget's, not a
/// pessimistic count of evaluations that will never run).
#[test]
fn the_optimisers_progress_ends_at_its_budget() {
    use std::sync::atomic::{AtomicU64, Ordering};
    #[derive(Default)]
    struct Count {
        total: AtomicU64,
        done: AtomicU64,
    }
    impl ridegen_analysis::variation::Progress for Count {
        fn start(&self, _what: &str, total: u64, done: u64) {
            self.total.store(total, Ordering::SeqCst);
            self.done.store(done, Ordering::SeqCst);
        }
        fn advance(&self, steps: u64) {
            self.done.fetch_add(steps, Ordering::SeqCst);
        }
    }
    let v = quarter_car_study("optimizer: {starts: 3, max_evaluations: 400, tolerance: 1e-4, seed: 3}");
    let plan = CasePlan::new(&v).unwrap();
    let count = Count::default();
    let o = optimize(&v, &plan, &quarter_car_backend(), &count).unwrap();
    let used: usize = o.starts.iter().map(|s| s.evaluations).sum();
    assert!(used < 3 * 400, "every start converges before its budget: {used}");
    assert_eq!(count.total.load(Ordering::SeqCst), 3 * 400);
    assert_eq!(count.done.load(Ordering::SeqCst), 3 * 400);
}
