//! The ride-comfort commands of the `ridegen` binary: JSON shapes (a contract), errors (exit 1
//! with a clear message), atomic outputs, and located study diagnostics.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const TRACTOR: &str = "models/tractor_semitrailer.yaml";
const QUARTER: &str = "models/quarter_car.yaml";

fn ridegen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridegen"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the ridegen binary runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn json_ok(args: &[&str]) -> Value {
    let out = ridegen(args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "ridegen {args:?}: {}",
        text(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("not JSON ({e}): {}", text(&out.stdout)))
}

/// Runs, requires exit status 1, returns stderr.
fn fails(args: &[&str]) -> String {
    let out = ridegen(args);
    assert_eq!(
        out.status.code(),
        Some(1),
        "ridegen {args:?} should fail: {}{}",
        text(&out.stdout),
        text(&out.stderr)
    );
    text(&out.stderr)
}

/// A fresh, empty directory under the target directory's tmp.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("ride_cli_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|it| {
            it.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

fn keys(v: &Value) -> Vec<String> {
    let mut k: Vec<String> = v.as_object().expect("object").keys().cloned().collect();
    k.sort();
    k
}

#[test]
fn response_json_is_the_documented_shape() {
    let v = json_ok(&[
        "response",
        TRACTOR,
        "--road",
        "iso8608:B",
        "--speed",
        "60",
        "--format",
        "json",
    ]);
    assert_eq!(keys(&v), ["outputs", "road", "speed_kmh", "vibration_totals"]);
    assert_eq!(v["speed_kmh"], 60.0);
    assert_eq!(v["road"]["class"], "B");
    assert_eq!(v["road"]["gd_n0_m3"], 64e-6);
    let outputs = v["outputs"].as_object().expect("outputs");
    assert_eq!(outputs.len(), 16);
    let seat = &outputs["driver_seat_vertical"];
    assert_eq!(keys(seat), ["rms", "weighted_rms", "weighting"]);
    assert_eq!(seat["weighting"], "Wk");
    assert_eq!(outputs["driver_seat_fore_aft"]["weighting"], "Wd");
    assert_eq!(outputs["tire_force_1"]["weighting"], "none");
    let (rms, aw) = (
        seat["rms"].as_f64().unwrap(),
        seat["weighted_rms"].as_f64().unwrap(),
    );
    assert!(
        aw > 0.0 && aw < rms,
        "Wk < 1 below 4 Hz lowers the r.m.s.: {aw} vs {rms}"
    );
    // An unweighted output has weighted = unweighted.
    let t = &outputs["tire_force_1"];
    assert_eq!(t["rms"], t["weighted_rms"]);
}

#[test]
fn response_scales_with_the_square_root_of_roughness_and_takes_options() {
    let a = json_ok(&[
        "response", QUARTER, "--road", "gd0=1e-4", "--speed", "72", "--format", "json",
    ]);
    let b = json_ok(&[
        "response",
        QUARTER,
        "--road",
        "gd0=4e-4,w=2",
        "--speed",
        "72",
        "--format",
        "json",
    ]);
    let ra = a["outputs"]["body_vertical"]["weighted_rms"].as_f64().unwrap();
    let rb = b["outputs"]["body_vertical"]["weighted_rms"].as_f64().unwrap();
    assert!((rb / ra - 2.0).abs() < 1e-9, "{rb} / {ra}");
    // --weighting and --band change what is integrated.
    let c = json_ok(&[
        "response",
        QUARTER,
        "--road",
        "gd0=1e-4",
        "--speed",
        "72",
        "--weighting",
        "body_vertical=none",
        "--band",
        "1-20",
        "--format",
        "json",
    ]);
    let body = &c["outputs"]["body_vertical"];
    assert_eq!(body["weighting"], "none");
    assert_eq!(body["rms"], body["weighted_rms"]);
    assert!(body["rms"].as_f64().unwrap() < a["outputs"]["body_vertical"]["rms"].as_f64().unwrap());
}

#[test]
fn response_plots_to_svg_and_png() {
    let dir = scratch("plot");
    for ext in ["svg", "png"] {
        let file = dir.join(format!("psd.{ext}"));
        let out = ridegen(&[
            "response",
            QUARTER,
            "--road",
            "iso8608:C",
            "--speed",
            "50",
            "--plot",
            file.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
        let bytes = std::fs::read(&file).expect("plot written");
        if ext == "png" {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        } else {
            assert!(text(&bytes).contains("<svg"));
        }
    }
    assert_eq!(files(&dir), ["psd.png", "psd.svg"], "no temporary files left");
    let e = fails(&[
        "response",
        QUARTER,
        "--road",
        "iso8608:C",
        "--speed",
        "50",
        "--plot",
        dir.join("psd.pdf").to_str().unwrap(),
    ]);
    assert!(e.contains(".svg or .png"), "{e}");
}

#[test]
fn bad_response_inputs_fail_with_clear_errors() {
    let e = fails(&["response", TRACTOR, "--road", "iso8608:K", "--speed", "60"]);
    assert!(e.contains("unknown ISO 8608 class 'K'"), "{e}");
    let e = fails(&["response", TRACTOR, "--road", "iso8608:B", "--speed", "-60"]);
    assert!(e.contains("--speed") && e.contains("positive"), "{e}");
    let e = fails(&["response", TRACTOR, "--road", "iso8608:B", "--speed", "0"]);
    assert!(e.contains("positive"), "{e}");
    let e = fails(&[
        "response",
        TRACTOR,
        "--road",
        "iso8608:B",
        "--speed",
        "60",
        "--band",
        "80-0.5",
    ]);
    assert!(e.contains("empty or invalid frequency band"), "{e}");
    let e = fails(&[
        "response",
        TRACTOR,
        "--road",
        "iso8608:B",
        "--speed",
        "60",
        "--band",
        "10-10",
    ]);
    assert!(e.contains("band"), "{e}");
    let e = fails(&[
        "response",
        TRACTOR,
        "--road",
        "gd0=1e-4,nmin=3,nmax=1",
        "--speed",
        "60",
    ]);
    assert!(e.contains("empty spatial-frequency band"), "{e}");
    let e = fails(&[
        "response",
        TRACTOR,
        "--road",
        "iso8608:B",
        "--speed",
        "60",
        "--weighting",
        "driver_seat_vertcal=Wk",
    ]);
    assert!(e.contains("did you mean 'driver_seat_vertical'"), "{e}");
    let e = fails(&[
        "response",
        TRACTOR,
        "--road",
        "iso8608:B",
        "--speed",
        "60",
        "--weighting",
        "driver_seat_vertical=Wz",
    ]);
    assert!(e.contains("unknown weighting 'Wz'"), "{e}");
}

#[test]
fn weighting_json_lists_the_third_octave_centres() {
    let v = json_ok(&["weighting", "Wk", "--format", "json"]);
    assert_eq!(keys(&v), ["points", "weighting"]);
    assert_eq!(v["weighting"], "Wk");
    let pts = v["points"].as_array().expect("points");
    assert_eq!(pts.len(), 37, "0.1–400 Hz");
    assert_eq!(keys(&pts[0]), ["f_hz", "magnitude"]);
    assert_eq!(pts[0]["f_hz"], 0.1);
    // ISO 2631-1 Table 3: Wk at 6.3 Hz is 1.054 (factor ×1000 = 1054).
    let p63 = pts.iter().find(|p| p["f_hz"] == 6.3).expect("6.3 Hz");
    assert!((p63["magnitude"].as_f64().unwrap() - 1.054).abs() < 0.002);
    let wf = json_ok(&["weighting", "wf", "--format", "json"]);
    assert_eq!(wf["weighting"], "Wf");
    assert_eq!(wf["points"].as_array().unwrap().len(), 24, "Wf: 0.02–4 Hz");
    let e = fails(&["weighting", "Wq"]);
    assert!(e.contains("unknown weighting 'Wq'") && e.contains("Wk"), "{e}");
}

#[test]
fn simulate_writes_time_histories_and_metrics() {
    let dir = scratch("simulate");
    let csv = dir.join("run.csv");
    let v = json_ok(&[
        "simulate",
        QUARTER,
        "--road",
        "iso8608:C",
        "--speed",
        "50",
        "--duration",
        "4",
        "--rate",
        "500",
        "--seed",
        "3",
        "--lead-in",
        "2",
        "--out",
        csv.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let body = &v["outputs"]["body_vertical"];
    for k in ["a_w", "vdv", "mtvv", "crest_factor", "rms", "weighting"] {
        assert!(body.get(k).is_some(), "{k}");
    }
    assert_eq!(body["weighting"], "Wk");
    let content = std::fs::read_to_string(&csv).expect("csv");
    let mut lines = content.lines();
    let header = lines.next().expect("header");
    assert_eq!(
        header,
        "time_s,r_road_m,body_vertical_m_s2,body_vertical_Wk_m_s2,suspension_travel_m,tire_force_N"
    );
    assert_eq!(lines.count(), 2000, "4 s at 500 Hz");
    assert_eq!(files(&dir), ["run.csv"], "no temporary file left");
    // Same seed, same history.
    let csv2 = dir.join("again.csv");
    json_ok(&[
        "simulate",
        QUARTER,
        "--road",
        "iso8608:C",
        "--speed",
        "50",
        "--duration",
        "4",
        "--rate",
        "500",
        "--seed",
        "3",
        "--lead-in",
        "2",
        "--out",
        csv2.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(content, std::fs::read_to_string(&csv2).expect("csv"));
}

#[test]
fn simulate_writes_only_the_outputs_asked_for_and_without_out_only_the_summary() {
    let dir = scratch("simulate_only");
    let csv = dir.join("run.csv");
    let base = [
        "simulate",
        QUARTER,
        "--road",
        "iso8608:C",
        "--speed",
        "50",
        "--duration",
        "4",
        "--rate",
        "500",
        "--seed",
        "3",
        "--lead-in",
        "2",
    ];
    let run = |extra: &[&str]| {
        let mut args = base.to_vec();
        args.extend_from_slice(&["--format", "json"]);
        args.extend_from_slice(extra);
        json_ok(&args)
    };
    let all = run(&[]);
    assert_eq!(all["csv"], Value::Null, "no --out, no file");
    assert!(files(&dir).is_empty(), "nothing written: {:?}", files(&dir));
    let some = run(&[
        "--output",
        "tire_force",
        "--output",
        "body_vertical",
        "--out",
        csv.to_str().unwrap(),
    ]);
    // The selected outputs, in the model's order, with the same metrics as when all are
    // simulated (the outputs do not interact).
    assert_eq!(keys(&some["outputs"]), ["body_vertical", "tire_force"]);
    for name in ["body_vertical", "tire_force"] {
        for k in ["rms", "a_w", "vdv", "mtvv", "crest_factor"] {
            let (a, b) = (
                some["outputs"][name][k].as_f64().expect("number"),
                all["outputs"][name][k].as_f64().expect("number"),
            );
            assert!((a - b).abs() <= 1e-12 * b.abs(), "{name}.{k}: {a} vs {b}");
        }
    }
    let content = std::fs::read_to_string(&csv).expect("csv");
    assert_eq!(
        content.lines().next(),
        Some("time_s,r_road_m,body_vertical_m_s2,body_vertical_Wk_m_s2,tire_force_N")
    );
    let message = fails(&[&base[..], &["--output", "body_vertcal"]].concat());
    assert!(
        message.contains("--output body_vertcal") && message.contains("did you mean 'body_vertical'"),
        "{message}"
    );
}

#[test]
fn simulate_refuses_a_rate_too_low_and_writes_nothing() {
    let dir = scratch("simulate_bad");
    let csv = dir.join("run.csv");
    let e = fails(&[
        "simulate",
        QUARTER,
        "--road",
        "iso8608:C",
        "--speed",
        "50",
        "--duration",
        "4",
        "--rate",
        "250",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(e.contains("--rate") && e.contains("too low for Wk"), "{e}");
    let e = fails(&[
        "simulate",
        QUARTER,
        "--road",
        "iso8608:C",
        "--speed",
        "-5",
        "--duration",
        "4",
        "--rate",
        "500",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(e.contains("positive"), "{e}");
    let e = fails(&[
        "simulate",
        QUARTER,
        "--road",
        "iso8608:C",
        "--speed",
        "50",
        "--duration",
        "-4",
        "--rate",
        "500",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(e.contains("duration"), "{e}");
    assert!(files(&dir).is_empty(), "nothing written: {:?}", files(&dir));
}

#[test]
fn study_writes_report_csv_and_plots_atomically() {
    let dir = scratch("study");
    let out = ridegen(&["study", "studies/table5.yaml", "--out", dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("calibrated Gd(n0) per road"), "{stdout}");
    let f = files(&dir);
    for name in [
        "report.md",
        "results.csv",
        "transfer.png",
        "transfer.svg",
        "spectra_third_octave_low.png",
        "spectra_psd_high.svg",
        "paper_vs_ridegen.png",
    ] {
        assert!(f.contains(&name.to_string()), "{name} missing from {f:?}");
    }
    assert!(
        f.iter().all(|n| !n.starts_with(".tmp")),
        "temporary files left: {f:?}"
    );
    let csv = std::fs::read_to_string(dir.join("results.csv")).expect("csv");
    // 2 modes × 27 cases × 3 outputs + header.
    assert_eq!(csv.lines().count(), 1 + 2 * 27 * 3);
    let report = std::fs::read_to_string(dir.join("report.md")).expect("report");
    for needle in [
        "Table 5",
        "Trend checks",
        "predictions, not fits",
        "seat_x",
        "c_2",
        "## Modes",
        "reduced comfort",
    ] {
        assert!(report.contains(needle), "report lacks {needle}");
    }
}

fn write_study(dir: &Path, body: &str) -> PathBuf {
    let p = dir.join("study.yaml");
    std::fs::write(&p, body).expect("write study");
    p
}

const STUDY_HEAD: &str = "study: t\nmodel: MODEL\noutputs:\n  body_vertical: {weighting: Wk}\nspeeds_kmh: [50]\nroads:\n  r: {road: \"iso8608:B\"}\n";

fn study_text(dir: &Path, rest: &str) -> String {
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join(QUARTER);
    let _ = dir;
    format!("{}{rest}", STUDY_HEAD.replace("MODEL", model.to_str().unwrap()))
}

#[test]
fn study_errors_are_located_with_suggestions_and_nothing_is_written() {
    let dir = scratch("study_bad");
    let out_dir = dir.join("out");
    // An unknown parameter in a load.
    let path = write_study(&dir, &study_text(&dir, "loads:\n  l: {set: {m_ss: 300 kg}}\n"));
    let e = fails(&[
        "study",
        path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(e.contains("unknown parameter 'm_ss'"), "{e}");
    assert!(e.contains("did you mean 'm_s'"), "{e}");
    assert!(e.contains("study.yaml:9:"), "located at line 9: {e}");
    assert!(e.contains("loads.l.set.m_ss"), "{e}");
    assert!(!out_dir.exists(), "nothing written");
    // An unknown output.
    let text = study_text(&dir, "loads:\n  l: {set: {}}\n").replace("body_vertical: {", "body_vertcal: {");
    let path = write_study(&dir, &text);
    let e = fails(&[
        "study",
        path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(
        e.contains("unknown output 'body_vertcal'") && e.contains("did you mean 'body_vertical'"),
        "{e}"
    );
    assert!(e.contains("study.yaml:4:3"), "{e}");
    // A bad road class, a negative speed and an unknown key, all in one run.
    let text = study_text(&dir, "loads:\n  l: {set: {}}\nbandd: {lo_hz: 1}\n")
        .replace("iso8608:B", "iso8608:Z")
        .replace("[50]", "[-50]");
    let path = write_study(&dir, &text);
    let e = fails(&[
        "study",
        path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(e.contains("unknown ISO 8608 class 'Z'"), "{e}");
    assert!(e.contains("must be positive"), "{e}");
    assert!(
        e.contains("unknown key 'bandd'") && e.contains("did you mean 'band'"),
        "{e}"
    );
    // Reference values for an unknown load, and the wrong count.
    let text = study_text(
        &dir,
        "loads:\n  l: {set: {}}\nreference:\n  source: x\n  output: body_vertical\n  values:\n    r: {ll: [1.0], l: [1.0, 2.0]}\n",
    );
    let path = write_study(&dir, &text);
    let e = fails(&[
        "study",
        path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(
        e.contains("unknown load 'll'") && e.contains("did you mean 'l'"),
        "{e}"
    );
    assert!(e.contains("2 values for 1 speeds"), "{e}");
    assert!(!out_dir.exists(), "nothing written");
    // Invalid YAML.
    let path = write_study(&dir, "study: [unclosed\n");
    let e = fails(&[
        "study",
        path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(e.contains("study.yaml:"), "{e}");
    assert!(!out_dir.exists());
    // A missing model file, located at `model:`.
    let path = write_study(
        &dir,
        "study: t\nmodel: nowhere.yaml\noutputs: {}\nspeeds_kmh: [1]\nroads: {}\nloads: {}\n",
    );
    let e = fails(&[
        "study",
        path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(
        e.contains("cannot read the model") && e.contains("study.yaml:2:8"),
        "{e}"
    );
}

#[test]
fn a_study_file_that_is_missing_is_an_error() {
    let e = fails(&["study", "studies/none.yaml"]);
    assert!(e.contains("cannot read"), "{e}");
}

/// With no command, ridegen runs studies/table5.yaml (relative to the working directory) into
/// results/ and prints the table.
#[test]
fn no_command_runs_the_table5_study_into_results() {
    let dir = scratch("default_run");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for sub in ["studies", "models"] {
        std::fs::create_dir_all(dir.join(sub)).expect("dir");
    }
    std::fs::copy(root.join("studies/table5.yaml"), dir.join("studies/table5.yaml")).expect("copy study");
    std::fs::copy(root.join(TRACTOR), dir.join(TRACTOR)).expect("copy model");
    let out = Command::new(env!("CARGO_BIN_EXE_ridegen"))
        .current_dir(&dir)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("paved        low          40     1.269"),
        "{stdout}"
    );
    assert!(dir.join("results/report.md").is_file());
    assert!(dir.join("results/results.csv").is_file());
    // Without the study file it is a clear error.
    let empty = scratch("default_run_empty");
    let out = Command::new(env!("CARGO_BIN_EXE_ridegen"))
        .current_dir(&empty)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("studies/table5.yaml"));
}

#[test]
fn study_json_summary_lists_both_modes_and_the_files() {
    let dir = scratch("study_json");
    let v = json_ok(&[
        "study",
        "studies/table5.yaml",
        "--out",
        dir.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(v["study"], "table5");
    let modes = v["modes"].as_object().expect("modes");
    assert_eq!(modes.keys().collect::<Vec<_>>(), ["iso8608", "calibrated"]);
    assert_eq!(modes["calibrated"]["cases"].as_array().unwrap().len(), 27);
    let case = &modes["iso8608"]["cases"][0];
    assert_eq!(case["road"], "paved");
    assert_eq!(case["reference"], 1.269);
    assert_eq!(case["outputs"]["driver_seat_vertical"]["weighting"], "Wk");
    assert_eq!(v["files"].as_array().unwrap().len(), 18);
}

/// ISO 2631-1:1997's multiplying factors, written here from the standard (7.2.3 health, 8.2.2
/// and 8.2.3 comfort, seated, seat surface), not read from ridegen.
fn iso_factor(set: &str, axis: &str) -> f64 {
    match (set, axis) {
        ("comfort", "x" | "y" | "z") => 1.0,
        ("comfort", "rx") => 0.63,
        ("comfort", "ry") => 0.4,
        ("comfort", "rz") => 0.2,
        ("health", "x" | "y") => 1.4,
        ("health", "z") => 1.0,
        other => panic!("no factor for {other:?}"),
    }
}

/// `a_v = √(Σ (k a_w)²)` over each total's axes, from the document's own outputs.
fn check_totals(v: &Value, a_w_key: &str) -> Vec<(String, f64)> {
    let totals = v["vibration_totals"]
        .as_object()
        .expect("vibration_totals object");
    let mut out = Vec::new();
    for (name, t) in totals {
        let set = t["factors"].as_str().expect("factors");
        let mut sum = 0.0;
        for (axis, a) in t["axes"].as_object().expect("axes") {
            let output = a["output"].as_str().expect("output");
            let a_w = v["outputs"][output][a_w_key]
                .as_f64()
                .expect("the axis output is reported");
            assert_eq!(a["a_w"].as_f64(), Some(a_w), "{name}.{axis}");
            assert_eq!(
                a["k"].as_f64(),
                Some(iso_factor(set, axis)),
                "{name}.{axis} factor"
            );
            sum += (iso_factor(set, axis) * a_w).powi(2);
        }
        let a_v = t["a_v"].as_f64().expect("a_v");
        assert!(
            (a_v - sum.sqrt()).abs() <= 1e-12 * a_v,
            "{name}: a_v {a_v} vs {}",
            sum.sqrt()
        );
        out.push((name.clone(), a_v));
    }
    out
}

/// The seat's overall vibration total value over x, z and pitch (comfort factors) and over x,
/// z (health factors), in `response` and in `simulate`: each the root-sum-of-squares of its
/// axes' a_w times the standard's factors, and the time-domain value (digital weighting
/// filters on a road realisation) within 3 % of the frequency-domain one (analog weighting on
/// the PSD).
#[test]
fn vibration_totals_combine_the_axes_with_the_iso_factors() {
    let model = "tests/models/articulated_outputs.yaml";
    let road = ["--road", "iso8608:B", "--speed", "60"];
    let mut args = vec!["response", model, "--format", "json"];
    args.extend(road);
    let freq = check_totals(&json_ok(&args), "weighted_rms");
    assert_eq!(
        freq.iter().map(|t| t.0.as_str()).collect::<Vec<_>>(),
        ["seat", "seat_health"]
    );
    let mut args = vec![
        "simulate",
        model,
        "--format",
        "json",
        "--duration",
        "120",
        "--rate",
        "400",
        "--seed",
        "2",
    ];
    args.extend(road);
    let time = check_totals(&json_ok(&args), "a_w");
    for ((name, f), (_, t)) in freq.iter().zip(&time) {
        assert!(
            (t / f - 1.0).abs() < 0.03,
            "{name}: simulate a_v {t} vs response {f}"
        );
    }
    // An axis left out of the simulation leaves its totals out.
    let mut args = vec![
        "simulate",
        model,
        "--format",
        "json",
        "--duration",
        "5",
        "--rate",
        "400",
        "--seed",
        "2",
    ];
    args.extend(road);
    args.extend(["--output", "seat_vertical", "--output", "seat_fore_aft"]);
    let v = json_ok(&args);
    let names: Vec<&String> = v["vibration_totals"].as_object().unwrap().keys().collect();
    assert_eq!(names, ["seat_health"]);
}

/// `simulate --out FILE.npy` writes NumPy's format (NEP 1): the magic, version 1.0, a header
/// padded so the data starts at a multiple of 64 bytes, naming the CSV's columns as `<f8`
/// fields and the record count as its shape; then the values, which equal the CSV's (read back
/// from its shortest digits) bit for bit. The JSON names the file as `npy`, `csv` null.
#[test]
fn simulate_writes_npy_that_equals_the_csv() {
    let dir = scratch("simulate-npy");
    let run = |out: &Path| {
        json_ok(&[
            "simulate",
            QUARTER,
            "--road",
            "iso8608:C",
            "--speed",
            "50",
            "--duration",
            "2",
            "--rate",
            "500",
            "--seed",
            "3",
            "--out",
            out.to_str().unwrap(),
            "--format",
            "json",
        ])
    };
    let (csv, npy) = (dir.join("run.csv"), dir.join("run.npy"));
    let (vc, vn) = (run(&csv), run(&npy));
    assert_eq!(vn["npy"], npy.to_str().unwrap());
    assert_eq!(vn["csv"], Value::Null);
    assert_eq!(vc["npy"], Value::Null);
    assert_eq!(vc["outputs"], vn["outputs"]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let bytes = std::fs::read(&npy).unwrap();
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert_eq!((10 + len) % 64, 0, "data aligned to 64 bytes");
    let head = std::str::from_utf8(&bytes[10..10 + len]).unwrap();
    assert!(head.ends_with('\n'));
    let fields: Vec<String> = header.iter().map(|n| format!("('{n}', '<f8')")).collect();
    assert!(
        head.starts_with(&format!(
            "{{'descr': [{}], 'fortran_order': False, 'shape': ({},), }}",
            fields.join(", "),
            rows.len()
        )),
        "{head}"
    );
    let data = &bytes[10 + len..];
    assert_eq!(data.len(), rows.len() * header.len() * 8);
    for (i, row) in rows.iter().enumerate() {
        for (k, v) in row.iter().enumerate() {
            let at = (i * header.len() + k) * 8;
            let x = f64::from_le_bytes(data[at..at + 8].try_into().unwrap());
            assert_eq!(x.to_bits(), v.to_bits(), "row {i}, {}", header[k]);
        }
    }
    assert_eq!(files(&dir), ["run.csv", "run.npy"], "no temporary file left");
}

/// Without `--duration` and `--rate`, `simulate` records what a study's `time_domain:` does by
/// default (60 s at 1 kHz): the same numbers as when both are given.
#[test]
fn simulate_defaults_to_a_studys_record() {
    let base = [
        "simulate",
        QUARTER,
        "--road",
        "iso8608:B",
        "--speed",
        "60",
        "--format",
        "json",
    ];
    let defaults = json_ok(&base);
    let mut given: Vec<&str> = base.to_vec();
    given.extend(["--duration", "60", "--rate", "1000"]);
    let given = json_ok(&given);
    assert_eq!(defaults["outputs"], given["outputs"]);
    let mut other: Vec<&str> = base.to_vec();
    other.extend(["--duration", "30"]);
    assert_ne!(
        json_ok(&other)["outputs"],
        defaults["outputs"],
        "the duration reaches the run"
    );
    let err = fails(&["simulate", QUARTER, "--road-input", "nothing.csv"]);
    assert!(err.contains("needs --rate: the file's sampling rate"), "{err}");
}

/// ISO 2631-1 (6.3.1): a shock (crest factor above 9, MTVV and VDV well above what a_w
/// implies) gets the note that the r.m.s. method may underestimate it; a random road does not.
#[test]
fn a_shock_gets_the_iso_2631_note_and_a_random_road_does_not() {
    let dir = scratch("shock");
    let input = dir.join("bump.csv");
    // A 2 cm, 0.1 s raised-cosine bump at 5 s in a 20 s record at 1 kHz.
    let mut csv = String::from("r_road_m,rd_road_m_per_s\n");
    for i in 0..20_000 {
        let t = i as f64 / 1000.0;
        let (r, rd) = if (5.0..5.1).contains(&t) {
            let p = 2.0 * std::f64::consts::PI * (t - 5.0) / 0.1;
            (
                0.01 * (1.0 - p.cos()),
                0.01 * 2.0 * std::f64::consts::PI / 0.1 * p.sin(),
            )
        } else {
            (0.0, 0.0)
        };
        csv.push_str(&format!("{r},{rd}\n"));
    }
    std::fs::write(&input, csv).unwrap();
    let out = ridegen(&[
        "simulate",
        QUARTER,
        "--road-input",
        input.to_str().unwrap(),
        "--rate",
        "1000",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let shock = text(&out.stdout);
    let note = shock
        .lines()
        .find(|l| l.starts_with("note: body_vertical: crest factor "))
        .unwrap_or_else(|| panic!("no note:\n{shock}"));
    assert!(
        note.contains("ISO 2631-1 (6.3.1)") && note.contains("MTVV/a_w"),
        "{note}"
    );
    // Only weighted outputs are judged by ISO 2631-1.
    assert!(!shock.contains("note: tire_force"), "{shock}");
    let out = ridegen(&[
        "simulate",
        QUARTER,
        "--road",
        "iso8608:B",
        "--speed",
        "60",
        "--duration",
        "20",
    ]);
    assert!(out.status.success());
    assert!(!text(&out.stdout).contains("note:"), "{}", text(&out.stdout));
}

/// A study of the user's own (no published reference values, no calibration) reports only the
/// columns it has, says nothing is fitted, and by default writes `results/<study name>`, as
/// the variation commands do.
#[test]
fn a_users_study_reports_its_own_columns_into_its_own_folder() {
    let dir = scratch("own_study");
    std::fs::create_dir_all(dir.join("models")).unwrap();
    std::fs::copy(QUARTER, dir.join("models/quarter_car.yaml")).unwrap();
    std::fs::write(
        dir.join("own.yaml"),
        "study: own_comfort
model: models/quarter_car.yaml
outputs:
  body_vertical:
grid: {points: 200}
speeds_kmh: [60, 100]
roads:
  good: {road: \"iso8608:B\"}
loads:
  driver: {set: {}}
",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_ridegen"))
        .args(["study", "own.yaml"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let table = text(&out.stdout);
    let header = table
        .lines()
        .find(|l| l.starts_with("road "))
        .unwrap_or_else(|| panic!("{table}"));
    assert_eq!(
        header.split_whitespace().collect::<Vec<_>>(),
        ["road", "load", "km/h", "ridegen"]
    );
    let report = std::fs::read_to_string(dir.join("results/own_comfort/report.md")).expect("results/<study>");
    assert!(
        report.contains("nothing is fitted.") && !report.contains("calibrated"),
        "{report}"
    );
    assert!(!dir.join("results/report.md").exists());
}
