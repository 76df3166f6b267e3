//! The `ridegen` binary: exit codes, streams, and the JSON shapes the README promises as a
//! stable contract. Expected numbers come from the model files' values, added by hand.

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output, Stdio};

const TRACTOR: &str = "models/tractor_semitrailer.yaml";
const QUARTER: &str = "models/quarter_car.yaml";
const BAD: &str = "tests/bad_models/unknown_body.yaml";

/// The paper's coordinate order (Eq. 2), declared in the tractor model.
const TRACTOR_Q: [&str; 9] = [
    "tractor.bounce",
    "tractor.pitch",
    "trailer.pitch",
    "axle_1.bounce",
    "axle_2.bounce",
    "axle_3.bounce",
    "axle_4.bounce",
    "axle_5.bounce",
    "axle_6.bounce",
];

/// Standard gravity, the default of every bundled model.
const G: f64 = 9.80665;

/// Runs the binary from the package root, so model paths are relative and stable.
fn ridegen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridegen"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the ridegen binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).expect("UTF-8 output")
}

/// Runs, requires exit status 0, and parses stdout as JSON.
fn json_ok(args: &[&str]) -> Value {
    let out = ridegen(args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "ridegen {args:?} failed:\n{}",
        text(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "ridegen {args:?}: stdout is not JSON ({e}):\n{}",
            text(&out.stdout)
        )
    })
}

fn keys(v: &Value) -> Vec<String> {
    let mut k: Vec<String> = v
        .as_object()
        .unwrap_or_else(|| panic!("expected a JSON object, got {v}"))
        .keys()
        .cloned()
        .collect();
    k.sort();
    k
}

fn sorted(names: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    v.sort();
    v
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .expect("a JSON array")
        .iter()
        .map(|s| s.as_str().expect("a string").to_string())
        .collect()
}

fn number(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("expected a number, got {v}"))
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .expect("rows")
        .iter()
        .map(|r| r.as_array().expect("a row").iter().map(number).collect())
        .collect()
}

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs())
}

// ---------------------------------------------------------------------------------------------
// modes
// ---------------------------------------------------------------------------------------------

#[test]
fn modes_json_has_the_documented_shape() {
    let v = json_ok(&["modes", TRACTOR, "--format", "json"]);
    assert_eq!(keys(&v), sorted(&["model", "coordinates", "modes"]));
    assert_eq!(v["model"], "tractor_semitrailer");
    assert_eq!(strings(&v["coordinates"]), TRACTOR_Q);
    let modes = v["modes"].as_array().expect("modes is a list");
    assert_eq!(modes.len(), 9, "one mode per coordinate");
    let mut previous = f64::NEG_INFINITY;
    for m in modes {
        assert_eq!(
            keys(m),
            sorted(&["undamped_hz", "damped_hz", "damping_ratio", "rigid_body", "shape"])
        );
        let f = number(&m["undamped_hz"]);
        assert!(
            f >= previous,
            "modes are sorted by undamped_hz: {f} after {previous}"
        );
        previous = f;
        assert!(f > 0.5 && f < 50.0, "ride frequencies of a truck: {f} Hz");
        assert!(number(&m["damped_hz"]) > 0.0);
        let zeta = number(&m["damping_ratio"]);
        assert!(zeta > 0.0 && zeta < 1.0, "under-damped: ζ = {zeta}");
        assert_eq!(m["rigid_body"], Value::Bool(false));
        assert_eq!(keys(&m["shape"]), sorted(&TRACTOR_Q));
        // Shapes are scaled so that the largest component is +1.
        let shape: Vec<f64> = TRACTOR_Q.iter().map(|q| number(&m["shape"][*q])).collect();
        let largest = shape.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
        assert!((largest - 1.0).abs() < 1e-12, "largest |component| {largest}");
        assert!(
            shape.iter().any(|c| (c - 1.0).abs() < 1e-12),
            "the largest component is +1"
        );
    }
}

#[test]
fn quarter_car_modes_match_the_closed_form() {
    // models/quarter_car.yaml: m_s = 250 kg, m_u = 35 kg, k_s = 16 N/mm, k_t = 160 kN/m.
    let (m_s, m_u, k_s, k_t) = (250.0_f64, 35.0, 16_000.0, 160_000.0);
    let b = k_s / m_s + (k_s + k_t) / m_u;
    let disc = (b * b - 4.0 * k_s * k_t / (m_s * m_u)).sqrt();
    let hz = |w2: f64| w2.sqrt() / (2.0 * std::f64::consts::PI);
    let expected = [
        hz(2.0 * k_s * k_t / (m_s * m_u) / (b + disc)),
        hz((b + disc) / 2.0),
    ];
    let v = json_ok(&["modes", QUARTER, "--format", "json"]);
    let got: Vec<f64> = v["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| number(&m["undamped_hz"]))
        .collect();
    assert_eq!(got.len(), 2);
    for (g, e) in got.iter().zip(expected) {
        assert!(rel_close(*g, e, 1e-10), "{g} Hz vs closed form {e} Hz");
    }
}

// ---------------------------------------------------------------------------------------------
// static
// ---------------------------------------------------------------------------------------------

#[test]
fn static_json_has_the_documented_shape_and_balances_the_weight() {
    let v = json_ok(&["static", TRACTOR, "--format", "json"]);
    assert_eq!(
        keys(&v),
        sorted(&["total_weight_n", "contacts", "deflections", "joints"])
    );
    // Table 3: tractor, loaded semi-trailer and the six axles.
    let mass = 3259.0 + 33_400.0 + 426.0 + 765.0 + 4.0 * 690.0;
    let weight = number(&v["total_weight_n"]);
    assert!(rel_close(weight, G * mass, 1e-12), "{weight} N vs {} N", G * mass);
    // The fifth wheel: the documented fields; it carries the part of the trailer and its three
    // axles (33 400 + 3 × 690 kg, Table 3) that the trailer's tires (q_4..q_6) do not.
    let joints = v["joints"].as_array().expect("joints is a list");
    assert_eq!(joints.len(), 1);
    assert_eq!(
        keys(&joints[0]),
        sorted(&["name", "vertical_n", "fore_aft_n", "roll_moment_nm"])
    );
    assert_eq!(joints[0]["name"], "fifth_wheel");
    // A pitch-plane fifth wheel couples no roll.
    assert!(joints[0]["roll_moment_nm"].is_null(), "{}", joints[0]);
    let pin = number(&joints[0]["vertical_n"]);
    let trailer_tires: f64 = v["contacts"].as_array().unwrap()[3..]
        .iter()
        .map(|c| number(&c["load_n"]))
        .sum();
    let trailer_weight = G * (33_400.0 + 3.0 * 690.0);
    assert!(
        rel_close(pin + trailer_tires, trailer_weight, 1e-9),
        "pin {pin} N + trailer tires {trailer_tires} N vs {trailer_weight} N"
    );
    assert!(
        number(&joints[0]["fore_aft_n"]).abs() < 1e-6 * pin,
        "no static fore-aft force"
    );

    let contacts = v["contacts"].as_array().expect("contacts is a list");
    let names: Vec<&str> = contacts.iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["q_1", "q_2", "q_3", "q_4", "q_5", "q_6"]);
    let loads: Vec<f64> = contacts
        .iter()
        .map(|c| {
            assert_eq!(keys(c), sorted(&["name", "load_n"]));
            number(&c["load_n"])
        })
        .collect();
    let sum: f64 = loads.iter().sum();
    assert!(
        rel_close(sum, weight, 1e-9),
        "Σ loads {sum} N vs weight {weight} N"
    );
    assert!(
        loads.iter().all(|l| *l > 0.0),
        "every tire is in compression: {loads:?}"
    );

    let deflections = &v["deflections"];
    assert_eq!(keys(deflections), sorted(&TRACTOR_Q));
    // Each tire load is its stiffness times the axle's drop: load = −kt z (Table 4 kt values).
    let kt = [1.66e6, 4e6, 4e6, 4e6, 4e6, 4e6];
    for (i, (load, kt)) in loads.iter().zip(kt).enumerate() {
        let z = number(&deflections[format!("axle_{}.bounce", i + 1)]);
        assert!(
            rel_close(*load, -kt * z, 1e-9),
            "axle {}: {load} N vs −kt z = {} N",
            i + 1,
            -kt * z
        );
    }
}

// ---------------------------------------------------------------------------------------------
// matrices
// ---------------------------------------------------------------------------------------------

#[test]
fn matrices_json_has_the_documented_shape() {
    let v = json_ok(&["matrices", TRACTOR, "--format", "json"]);
    assert_eq!(
        keys(&v),
        sorted(&[
            "coordinates",
            "inputs",
            "M",
            "C",
            "K",
            "Kq",
            "Cq",
            "input_offsets_m",
            "outputs"
        ])
    );
    // The contacts behind the front one: the steer axle at 0, then the drive and trailer axles
    // further back in order.
    let offsets: Vec<f64> = v["input_offsets_m"]
        .as_array()
        .expect("offsets")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect();
    assert_eq!(offsets.len(), 6);
    assert_eq!(offsets[0], 0.0);
    assert!(offsets.windows(2).all(|w| w[1] > w[0]), "{offsets:?}");
    // Output rows: the seat's vertical acceleration reads accelerations only; a tire force
    // reads its axle's coordinate and its own road input.
    let outputs = v["outputs"].as_array().expect("outputs");
    let seat = &outputs[0];
    assert_eq!(seat["name"], "driver_seat_vertical");
    assert_eq!(seat["unit"], "m/s^2");
    for part in ["displacement", "velocity", "road", "road_rate"] {
        assert!(
            seat[part].as_array().expect(part).iter().all(|x| x == 0.0),
            "{part} of a vertical acceleration"
        );
    }
    let tire = outputs
        .iter()
        .find(|o| o["name"] == "tire_force_1")
        .expect("tire_force_1");
    let road: Vec<f64> = tire["road"]
        .as_array()
        .expect("road")
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(road[0] > 0.0 && road[1..].iter().all(|x| *x == 0.0), "{road:?}");
    assert_eq!(strings(&v["coordinates"]), TRACTOR_Q);
    assert_eq!(strings(&v["inputs"]), ["q_1", "q_2", "q_3", "q_4", "q_5", "q_6"]);
    for (name, cols) in [("M", 9), ("C", 9), ("K", 9), ("Kq", 6), ("Cq", 6)] {
        let m = matrix(&v[name]);
        assert_eq!(m.len(), 9, "{name} has 9 rows");
        assert!(m.iter().all(|r| r.len() == cols), "{name} has {cols} columns");
    }
    let (m, c, k, kq, cq) = (
        matrix(&v["M"]),
        matrix(&v["C"]),
        matrix(&v["K"]),
        matrix(&v["Kq"]),
        matrix(&v["Cq"]),
    );
    for (name, a) in [("M", &m), ("C", &c), ("K", &k)] {
        for (i, row) in a.iter().enumerate() {
            for (j, x) in row.iter().enumerate() {
                assert_eq!(*x, a[j][i], "{name} is symmetric at ({i}, {j})");
            }
        }
    }
    // Entries a reader checks against Tables 3 and 4: the bounce of the tractor carries the
    // tractor and (through the fifth wheel) the trailer; the steer axle is axle 1.
    assert!(rel_close(m[0][0], 3259.0 + 33_400.0, 1e-15));
    assert_eq!(m[3][3], 426.0);
    assert_eq!(m[3][4], 0.0);
    assert_eq!(k[0][3], -365_150.0);
    assert_eq!(k[3][3], 365_150.0 + 1_660_000.0);
    assert_eq!(c[3][3], 7168.0 + 700.0);
    assert_eq!(kq[3][0], 1_660_000.0);
    assert_eq!(cq[3][0], 700.0);
    // The road acts on the axles only.
    for (row, r) in kq.iter().enumerate().take(3) {
        assert!(
            r.iter().all(|x| *x == 0.0),
            "Kq row {row} (a body coordinate) is zero"
        );
    }
}

#[test]
fn set_overrides_reach_every_command() {
    let set = ["--set", "m_s=17790", "--set", "I_s=231163"];
    let with = |cmd: &str| -> Vec<String> {
        let mut a: Vec<String> = [cmd, TRACTOR, "--format", "json"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        a.extend(set.iter().map(|s| s.to_string()));
        a
    };
    let run = |a: &[String]| json_ok(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let m = matrix(&run(&with("matrices"))["M"]);
    assert!(
        rel_close(m[0][0], 3259.0 + 17_790.0, 1e-15),
        "M[0][0] = {}",
        m[0][0]
    );

    let light = run(&with("static"));
    let heavy = json_ok(&["static", TRACTOR, "--format", "json"]);
    let dw = number(&heavy["total_weight_n"]) - number(&light["total_weight_n"]);
    assert!(
        rel_close(dw, G * (33_400.0 - 17_790.0), 1e-12),
        "weight removed {dw} N"
    );

    let f = |v: &Value| -> Vec<f64> {
        v["modes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| number(&m["undamped_hz"]))
            .collect()
    };
    let (f_light, f_heavy) = (
        f(&run(&with("modes"))),
        f(&json_ok(&["modes", TRACTOR, "--format", "json"])),
    );
    // A lighter trailer raises the body modes.
    assert!(f_light[0] > f_heavy[0], "{} Hz vs {} Hz", f_light[0], f_heavy[0]);

    // A unit converts to SI.
    let k = matrix(&json_ok(&["matrices", TRACTOR, "--format", "json", "--set", "k_1=400N/mm"])["K"]);
    assert_eq!(k[3][3], 400_000.0 + 1_660_000.0);
}

#[test]
fn unknown_set_name_fails_with_a_suggestion() {
    let out = ridegen(&["modes", TRACTOR, "--set", "ms=17790"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty(), "nothing on stdout: {}", text(&out.stdout));
    assert_eq!(
        text(&out.stderr),
        "error: --set ms=17790: unknown parameter 'ms' — did you mean 'm_s'?\n"
    );
}

#[test]
fn set_with_a_wrong_unit_fails() {
    let out = ridegen(&["static", TRACTOR, "--set", "m_s=17 kN"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    let err = text(&out.stderr);
    assert!(
        err.starts_with("error: --set m_s=17 kN: unit 'kN' is a force"),
        "{err}"
    );
}

#[test]
fn symbolic_latex_has_one_align_block_per_matrix() {
    let out = ridegen(&["matrices", QUARTER, "--symbolic", "--format", "latex"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    assert_eq!(s.matches("\\begin{align*}").count(), 5, "M, C, K, Kq, Cq:\n{s}");
    assert_eq!(s.matches("\\end{align*}").count(), 5);
    assert!(!s.contains("NaN"));
}

#[test]
fn symbolic_json_has_exact_entries() {
    let v = json_ok(&["matrices", QUARTER, "--symbolic", "--format", "json"]);
    assert_eq!(
        keys(&v),
        sorted(&["coordinates", "inputs", "M", "C", "K", "Kq", "Cq", "latex"])
    );
    assert_eq!(
        v["K"],
        serde_json::json!([["k_s", "-k_s"], ["-k_s", "k_s + k_t"]])
    );
    assert_eq!(v["M"], serde_json::json!([["m_s", "0"], ["0", "m_u"]]));
    assert_eq!(keys(&v["latex"]), sorted(&["M", "C", "K", "Kq", "Cq"]));
}

// ---------------------------------------------------------------------------------------------
// check and errors
// ---------------------------------------------------------------------------------------------

#[test]
fn check_accepts_every_bundled_model() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".yaml"))
        .collect();
    files.sort();
    assert!(files.len() >= 3, "{files:?}");
    for f in files {
        let path = format!("models/{f}");
        let out = ridegen(&["check", &path]);
        assert_eq!(out.status.code(), Some(0), "{path}:\n{}", text(&out.stderr));
        let model = f.trim_end_matches(".yaml");
        assert!(
            text(&out.stdout).starts_with(&format!("ok: {model} — ")),
            "{}",
            text(&out.stdout)
        );
        let v = json_ok(&["check", &path, "--format", "json"]);
        assert_eq!(v["ok"], Value::Bool(true), "{path}");
        assert_eq!(v["model"], model);
    }
}

#[test]
fn invalid_model_reports_diagnostics_on_stderr() {
    let out = ridegen(&["check", BAD]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty(), "{}", text(&out.stdout));
    assert_eq!(
        text(&out.stderr),
        "error: unknown body 'trailr'
  --> tests/bad_models/unknown_body.yaml:24:18
   = at: axles.tandem.body
   = hint: did you mean 'trailer'?
1 error in tests/bad_models/unknown_body.yaml
"
    );
    // Every command validates first.
    for cmd in ["modes", "static", "matrices"] {
        let out = ridegen(&[cmd, BAD]);
        assert_eq!(out.status.code(), Some(1), "{cmd}");
        assert!(text(&out.stderr).contains("unknown body 'trailr'"), "{cmd}");
    }
}

#[test]
fn invalid_model_reports_json_diagnostics_on_stdout() {
    let out = ridegen(&["modes", BAD, "--format", "json"]);
    assert_eq!(out.status.code(), Some(1));
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(
        v,
        serde_json::json!({
            "ok": false,
            "diagnostics": [{
                "severity": "error",
                "file": BAD,
                "line": 24,
                "column": 18,
                "path": "axles.tandem.body",
                "message": "unknown body 'trailr'",
                "hint": "did you mean 'trailer'?",
                "notes": [],
            }],
        })
    );
    assert!(text(&out.stderr).contains("unknown body 'trailr'"));
}

#[test]
fn several_json_diagnostics_are_all_listed() {
    let out = ridegen(&["check", "tests/bad_models/many_errors.yaml", "--format", "json"]);
    assert_eq!(out.status.code(), Some(1));
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    let d = v["diagnostics"].as_array().unwrap();
    assert_eq!(d.len(), 6);
    let lines: Vec<u64> = d.iter().map(|x| x["line"].as_u64().unwrap()).collect();
    assert_eq!(lines, [9, 10, 12, 15, 21, 22], "in file order");
    // A diagnostic without a hint has `"hint": null`, not a missing key; without other places,
    // `"notes": []`.
    assert_eq!(d[1]["hint"], Value::Null);
    assert_eq!(d[1]["notes"], serde_json::json!([]));
    assert_eq!(keys(&d[1]).len(), 8);
}

#[test]
fn missing_file_and_usage_errors() {
    let out = ridegen(&["check", "models/no_such_model.yaml"]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.starts_with("error: cannot read 'models/no_such_model.yaml': "),
        "{err}"
    );

    let out = ridegen(&["modes"]);
    assert_eq!(out.status.code(), Some(2), "a usage error");
    let out = ridegen(&["frequencies", TRACTOR]);
    assert_eq!(out.status.code(), Some(2), "an unknown command");

    // Only `matrices` offers LaTeX; elsewhere it is not among the possible values.
    let out = ridegen(&["modes", QUARTER, "--format", "latex"]);
    assert_eq!(out.status.code(), Some(2), "a usage error");
    assert!(
        text(&out.stderr).contains("[possible values: text, json]"),
        "{}",
        text(&out.stderr)
    );
    let help = text(&ridegen(&["matrices", "--help"]).stdout);
    assert!(help.contains("[possible values: text, json, latex]"), "{help}");
}

#[test]
fn closed_stdout_is_not_a_panic() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ridegen"))
        .args(["modes", TRACTOR])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before ridegen writes
    let out = child.wait_with_output().unwrap();
    let err = text(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_ne!(out.status.code(), Some(101), "{err}");
}

#[test]
fn non_positive_override_is_refused() {
    let out = ridegen(&["static", QUARTER, "--set", "m_s=-5"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stdout));
    let err = text(&out.stderr);
    assert!(err.contains("m_s") && err.contains("must be positive"), "{err}");
}

#[test]
fn zero_stiffness_override_is_refused_before_it_makes_a_mechanism() {
    let out = ridegen(&["static", QUARTER, "--set", "k_s=0"]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(err.contains("k_s") && err.contains("must be positive"), "{err}");
}

#[test]
fn singular_statics_names_the_coordinate() {
    // Through the library, which does not refuse the override: K = [[0, 0], [0, k_t]] leaves the
    // body unsupported, and the error must name it rather than an index.
    let model = ridegen_model_spec::spec::load_file(std::path::Path::new(QUARTER)).unwrap();
    let d = ridegen_model_spec::derive::derive(&model).unwrap();
    let mut p = model.default_parameters();
    p.set("k_s", 0.0).unwrap();
    let m = ridegen_analysis::interpreted::InterpretedModel::new(&d, &p).unwrap();
    let err = m.static_equilibrium().unwrap_err().to_string();
    assert!(
        err.contains("body.bounce") && !err.contains("zero-based"),
        "{err}"
    );
}

/// With `--format json`, every error — not only a model file's diagnostics — is the documented
/// error object on stdout: a missing file, a bad `--set`, a bad `--road`, a bad `--rate`, a
/// study that cannot be read, a usage error.
#[test]
fn every_error_is_the_json_error_object_with_format_json() {
    let out_csv = std::env::temp_dir().join(format!("ridegen-json-error-{}.csv", std::process::id()));
    let out_csv = out_csv.to_str().expect("a UTF-8 temporary path");
    let cases: &[(&[&str], &str, i32)] = &[
        (
            &["modes", "models/no_such_model.yaml", "--format", "json"],
            "no_such_model",
            1,
        ),
        (
            &["modes", QUARTER, "--set", "m_q=3", "--format", "json"],
            "m_q",
            1,
        ),
        (
            &["static", QUARTER, "--set", "m_s=abc", "--format", "json"],
            "m_s",
            1,
        ),
        (
            &[
                "response",
                QUARTER,
                "--road",
                "iso8608:Q",
                "--speed",
                "60",
                "--format",
                "json",
            ],
            "iso8608:Q",
            1,
        ),
        (
            &[
                "simulate",
                QUARTER,
                "--road",
                "iso8608:B",
                "--speed",
                "60",
                "--duration",
                "1",
                "--rate",
                "10",
                "--seed",
                "1",
                "--out",
                out_csv,
                "--format",
                "json",
            ],
            "rate",
            1,
        ),
        (
            &["sweep", "studies/no_such_study.yaml", "--format", "json"],
            "no_such_study",
            1,
        ),
        (&["modes", QUARTER, "--format", "json", "--bogus"], "--bogus", 2),
    ];
    for (args, needle, code) in cases {
        let out = ridegen(args);
        assert_eq!(
            out.status.code(),
            Some(*code),
            "ridegen {args:?}: {}",
            text(&out.stderr)
        );
        let v: Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
            panic!(
                "ridegen {args:?}: stdout is not JSON ({e}): {}",
                text(&out.stdout)
            )
        });
        assert_eq!(v["ok"], Value::Bool(false), "{args:?}");
        let d = &v["diagnostics"][0];
        assert_eq!(d["severity"], "error", "{args:?}");
        for key in ["file", "line", "column", "path", "message", "hint"] {
            assert!(d.get(key).is_some(), "{args:?}: no '{key}' in {d}");
        }
        let message = d["message"].as_str().unwrap_or_default();
        assert!(
            message.contains(needle),
            "{args:?}: '{message}' does not name '{needle}'"
        );
    }
}

/// `ridegen card` prints the review card the snapshot keeps (`tests/snapshots.rs` renders the
/// same function's text at the default parameters), a `--set` moves it, and it refuses
/// `--format json` with the JSON error object.
#[test]
fn card_prints_the_review_card_and_follows_set() {
    let out = ridegen(&["card", "models/tractor_semitrailer.yaml"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let snap = std::fs::read_to_string("tests/snapshots/tractor_semitrailer@card.snap").unwrap();
    let body = snap.splitn(3, "---\n").nth(2).expect("an insta header");
    assert_eq!(text.trim_end(), body.trim_end());
    // Stiffer front tires raise the axle-1 hop mode (11.01 Hz at the defaults).
    let stiff = ridegen(&["card", "models/tractor_semitrailer.yaml", "--set", "kt_1=2e6"]);
    assert!(
        stiff.status.success(),
        "{}",
        String::from_utf8_lossy(&stiff.stderr)
    );
    let stiff = String::from_utf8(stiff.stdout).unwrap();
    assert_ne!(stiff, text);
    assert!(text.contains(" 11.01 Hz") && !stiff.contains(" 11.01 Hz"));
    let json = ridegen(&["card", "models/tractor_semitrailer.yaml", "--format", "json"]);
    assert!(!json.status.success());
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).expect("a JSON error object");
    assert_eq!(v["ok"], false);
}
