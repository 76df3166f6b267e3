//! Every bundled model through every command on one shared ride case.
//!
//! One case — ISO 8608 class B at 60 km/h, the ISO 2631-1 band on 2000 points, the model's
//! values, and for a model with wheels at both sides its default two-track input (an isotropic
//! surface under each axle's own track width) — is evaluated by every command that reports a
//! ride value: `response`, `study`, `sweep` (a one-variant grid at the model's value),
//! `optimize`'s baseline, `sensitivity`'s J, `card` (its 60 km/h column, 4 significant digits),
//! `diff` (a model whose only change is a parameter's description) and `diff --study`. They must
//! agree to 1e-9: they are one case assembly (`analysis/src/cases.rs`), and a command that ran a
//! 3-D model on identical tracks — the defect this test was written for — is off by 10 % in the
//! seat and by everything in roll. The time domain (`simulate`) agrees within its statistical
//! error. Python and the FMU have their own tests on the same models (`python/tests`;
//! `fmu/tests/check_fmu.py`, run by CI: the pitch-plane, nonlinear and both 3-D models'
//! FMUs, driven by fmpy, against `simulate --road-input` on one input to 1e-9 of each r.m.s.).

use std::path::{Path, PathBuf};
use std::process::Command;

fn ridegen(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_ridegen"))
        .args(args)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "ridegen {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8")
}

fn json(args: &[&str]) -> serde_json::Value {
    let mut a = args.to_vec();
    a.extend_from_slice(&["--format", "json"]);
    serde_json::from_str(&ridegen(&a)).expect("JSON")
}

fn number(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// Relative agreement that fails on NaN.
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs())
}

struct Case {
    model: &'static str,
    /// The outputs compared; the objective of the variation commands is the last.
    outputs: &'static [(&'static str, &'static str)],
    /// A parameter for the one-variable design.
    parameter: &'static str,
    /// Whether it runs on two wheel tracks.
    two_tracks: bool,
}

const CASES: &[Case] = &[
    Case {
        model: "models/tractor_semitrailer.yaml",
        outputs: &[("driver_seat_fore_aft", "Wd"), ("driver_seat_vertical", "Wk")],
        parameter: "k_1",
        two_tracks: false,
    },
    Case {
        model: "models/tractor_semitrailer_nonlinear.yaml",
        outputs: &[("driver_seat_vertical", "Wk")],
        parameter: "k_1",
        two_tracks: false,
    },
    Case {
        model: "models/tractor_semitrailer_3d.yaml",
        outputs: &[("driver_seat_vertical", "Wk"), ("tractor_roll", "We")],
        parameter: "k_1",
        two_tracks: true,
    },
    Case {
        model: "models/rigid_truck_cab_3d.yaml",
        outputs: &[
            ("driver_seat_vertical", "Wk"),
            ("chassis_roll", "We"),
            ("cab_roll", "We"),
        ],
        parameter: "k_f",
        two_tracks: true,
    },
    // A user-written 7-DOF full car with roll (independent wheels, a front anti-roll bar, the
    // seat off the centre line): its roll objective in the variation commands.
    Case {
        model: "tests/models/full_car.yaml",
        outputs: &[("driver_seat_vertical", "Wk"), ("body_roll", "We")],
        parameter: "k_f",
        two_tracks: true,
    },
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// The parameter's value in the model file (SI), from `matrices --format json`'s sibling:
/// the model reader itself.
fn value_of(model: &Path, name: &str) -> f64 {
    let m = ridegen_model_spec::spec::load_file(model).expect("loads");
    m.default_parameters().get(name).expect("a parameter")
}

fn study_file(dir: &Path, case: &Case) -> PathBuf {
    let model = root().join(case.model);
    let v = value_of(&model, case.parameter);
    let outputs: String = case
        .outputs
        .iter()
        .map(|(o, w)| format!("  {o}: {{weighting: {w}}}\n"))
        .collect();
    let objective = case.outputs.last().expect("an output").0;
    let text = format!(
        "study: consistency
model: {}
outputs:
{outputs}band: {{lo_hz: 0.5, hi_hz: 80}}
grid: {{points: 2000}}
speeds_kmh: [60]
roads:
  b: {{road: \"iso8608:B\"}}
loads:
  base: {{label: the model's values}}
variables:
  v: {{set: [{p}], range: [{lo} N/m, {hi} N/m]}}
sampling: {{method: grid, levels: 1}}
objective: {{output: {objective}, quantity: weighted_rms, aggregate: mean}}
optimizer: {{starts: 1, max_evaluations: 8, tolerance: 1e-4, seed: 1}}
",
        model.display(),
        p = case.parameter,
        lo = 0.5 * v,
        hi = 2.0 * v,
    );
    let path = dir.join(format!("{}.yaml", case.parameter));
    std::fs::write(&path, text).expect("writes");
    path
}

#[test]
fn every_bundled_model_gives_the_same_ride_values_in_every_command() {
    for case in CASES {
        let dir = tempfile::tempdir().expect("a temporary folder");
        let d = dir.path();
        let model = root().join(case.model);
        let m = model.to_str().expect("UTF-8 path");
        let study = study_file(d, case);
        let s = study.to_str().expect("UTF-8 path");
        let objective = case.outputs.last().expect("an output").0;

        let response = json(&["response", m, "--road", "iso8608:B", "--speed", "60"]);
        let a_w = |o: &str| number(&response["outputs"][o]["weighted_rms"]);
        let rms = |o: &str| number(&response["outputs"][o]["rms"]);
        assert_eq!(
            response["tracks"].is_object(),
            case.two_tracks,
            "{}: tracks",
            case.model
        );
        for (o, _) in case.outputs {
            assert!(a_w(o) > 0.0, "{}: {o} is excited", case.model);
        }

        // study
        let out = d.join("study");
        let st = json(&["study", s, "--out", out.to_str().unwrap()]);
        let c = &st["modes"]["iso8608"]["cases"][0]["outputs"];
        for (o, _) in case.outputs {
            for (q, want) in [("weighted_rms", a_w(o)), ("rms", rms(o))] {
                let got = number(&c[o][q]);
                assert!(
                    close(got, want, 1e-9),
                    "{} study {o} {q}: {got} vs response {want}",
                    case.model
                );
            }
        }

        // sweep: one variant, the grid's single level at the middle of the range — not the
        // model's value; so it is compared with `response --set` at that value.
        let out = d.join("sweep");
        ridegen(&["sweep", s, "--out", out.to_str().unwrap()]);
        let csv = std::fs::read_to_string(out.join("sweep.csv")).expect("sweep.csv");
        let rows: Vec<&str> = csv.lines().filter(|l| !l.starts_with('#')).collect();
        let header: Vec<&str> = rows[0].split(',').collect();
        let row: Vec<&str> = rows[1].split(',').collect();
        let at = |name: &str| row[header.iter().position(|h| *h == name).expect("a column")];
        let level: f64 = at("v").parse().expect("a number");
        let swept: f64 = at("objective").parse().expect("a number");
        let set = format!("{}={level}", case.parameter);
        let there = json(&[
            "response",
            m,
            "--road",
            "iso8608:B",
            "--speed",
            "60",
            "--set",
            &set,
        ]);
        let want = number(&there["outputs"][objective]["weighted_rms"]);
        assert!(
            close(swept, want, 1e-9),
            "{} sweep: {swept} vs response --set {set}: {want}",
            case.model
        );

        // optimize's baseline and sensitivity's J: the model's values.
        let out = d.join("optimize");
        let op = json(&[
            "optimize",
            s,
            "--out",
            out.to_str().unwrap(),
            "--confirm-seconds",
            "0",
        ]);
        let baseline = number(&op["baseline"]["evaluation"]["objective"]);
        assert!(
            close(baseline, a_w(objective), 1e-9),
            "{} optimize baseline {baseline} vs {}",
            case.model,
            a_w(objective)
        );
        let out = d.join("sensitivity");
        let se = json(&["sensitivity", s, "--out", out.to_str().unwrap()]);
        let j = number(&se["baseline_objective"]);
        assert!(
            close(j, a_w(objective), 1e-9),
            "{} sensitivity J {j} vs {}",
            case.model,
            a_w(objective)
        );
        let check = number(&se["max_abs_difference_exact_vs_finite_difference"]);
        assert!(
            check < 1e-4,
            "{}: exact against finite differences {check}",
            case.model
        );

        // card: 4 significant digits of the 60 km/h a_w.
        let card = ridegen(&["card", m]);
        for (o, _) in case.outputs {
            let line = card
                .lines()
                .find(|l| l.split_whitespace().next() == Some(o))
                .unwrap_or_else(|| panic!("{}: {o} in the card", case.model));
            let cells: Vec<&str> = line.split_whitespace().collect();
            // output, weighting, then (rms, a_w) per speed 40, 60, 80.
            let shown: f64 = cells[5].parse().expect("a number");
            assert!(
                close(shown, a_w(o), 6e-4),
                "{} card {o}: {shown} vs {}",
                case.model,
                a_w(o)
            );
        }

        // diff: a change of a parameter's description only; both sides' values are the response's.
        let text = std::fs::read_to_string(&model).expect("reads");
        let changed = d.join("changed.yaml");
        let marker = "description: \"";
        let at = text.find(marker).expect("a description") + marker.len();
        std::fs::write(&changed, format!("{}(checked) {}", &text[..at], &text[at..])).expect("writes");
        for extra in [&[][..], &["--study", s][..]] {
            let mut args = vec!["diff", m, changed.to_str().unwrap()];
            args.extend_from_slice(extra);
            let df = json(&args);
            let label = if extra.is_empty() {
                "iso8608:B 60 km/h"
            } else {
                "b/base/60 km/h"
            };
            let case_index = df["cases"]
                .as_array()
                .expect("cases")
                .iter()
                .position(|c| c == label)
                .unwrap_or_else(|| panic!("{}: case {label} in {}", case.model, df["cases"]));
            for (o, _) in case.outputs {
                let entry = df["outputs"]
                    .as_array()
                    .expect("outputs")
                    .iter()
                    .find(|e| e["name"] == *o && e["case"] == df["cases"][case_index])
                    .unwrap_or_else(|| panic!("{}: {o} in diff {extra:?}", case.model));
                for side in ["old", "new"] {
                    let got = number(&entry[side]);
                    assert!(
                        close(got, a_w(o), 1e-9),
                        "{} diff {extra:?} {side} {o}: {got} vs {}",
                        case.model,
                        a_w(o)
                    );
                }
            }
        }
    }
}

/// The time domain on the same two-track input: `simulate`'s a_w of a 3-D model's seat and
/// roll within the statistical error of a 120 s record of `response`'s (8 %, as the study's
/// time-domain test allows), and not within it of the identical-tracks response for roll.
#[test]
fn simulate_on_two_tracks_agrees_with_the_frequency_domain() {
    let m = root().join("models/tractor_semitrailer_3d.yaml");
    let m = m.to_str().unwrap();
    let base = ["--road", "iso8608:B", "--speed", "60"];
    let response = json(&[&["response", m][..], &base[..]].concat());
    let identical = json(&[&["response", m][..], &base[..], &["--coherence", "identical"][..]].concat());
    let sim = json(
        &[
            &["simulate", m][..],
            &base[..],
            &["--duration", "120", "--rate", "500", "--seed", "3"][..],
        ]
        .concat(),
    );
    for o in ["driver_seat_vertical", "tractor_roll"] {
        let f = number(&response["outputs"][o]["weighted_rms"]);
        let t = number(&sim["outputs"][o]["a_w"]);
        assert!(close(t, f, 0.08), "{o}: simulate {t} vs response {f}");
    }
    let roll = number(&identical["outputs"]["tractor_roll"]["weighted_rms"]);
    let t = number(&sim["outputs"]["tractor_roll"]["a_w"]);
    assert!(
        !close(t, roll, 0.5),
        "roll on identical tracks {roll} vs simulate {t}"
    );
}
