//! Hostile inputs and outputs: nothing the user wrote is replaced, nothing blocks, a result that
//! is not a number is an error, and an error known at the start is reported before the work.
//! Each test reproduces one failure of an earlier version.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const QUARTER: &str = "models/quarter_car.yaml";

fn ridegen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridegen"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null())
        .output()
        .expect("the ridegen binary runs")
}

/// Runs and requires exit status 1; returns stderr.
fn fails(args: &[&str]) -> String {
    let out = ridegen(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "ridegen {args:?} should fail: {err}");
    err
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ridegen-reliability-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn mkfifo(path: &Path) -> bool {
    Command::new("mkfifo")
        .arg(path)
        .status()
        .is_ok_and(|s| s.success())
}

fn is_fifo(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_fifo())
}

fn simulate_args<'a>(model: &'a str, out: &'a str) -> Vec<&'a str> {
    vec![
        "simulate",
        model,
        "--road",
        "iso8608:C",
        "--speed",
        "60",
        "--duration",
        "1",
        "--rate",
        "500",
        "--seed",
        "1",
        "--out",
        out,
    ]
}

/// `simulate --out` naming the model just read refuses, and the model is unchanged.
#[test]
fn an_output_never_overwrites_the_input() {
    let dir = scratch("input");
    let model = dir.join("qc.yaml");
    let text = std::fs::read_to_string(QUARTER).unwrap();
    std::fs::write(&model, &text).unwrap();
    let m = model.to_str().unwrap();
    let err = fails(&simulate_args(m, m));
    assert!(err.contains("is an input of this command"), "{err}");
    assert_eq!(std::fs::read_to_string(&model).unwrap(), text);
}

/// A FIFO as `--out` is refused before the simulation runs, and stays a FIFO.
#[test]
fn a_fifo_as_the_output_is_refused_before_the_work() {
    let dir = scratch("fifo-out");
    let fifo = dir.join("sim.csv");
    if !mkfifo(&fifo) {
        eprintln!("mkfifo is not available: skipped");
        return;
    }
    let err = fails(&simulate_args(QUARTER, fifo.to_str().unwrap()));
    assert!(err.contains("not a regular file"), "{err}");
    assert!(is_fifo(&fifo), "the FIFO was replaced");
}

/// A FIFO or a directory as the model is refused at once (reading a FIFO would block forever).
#[test]
fn a_fifo_or_a_directory_as_the_model_is_refused_without_blocking() {
    let dir = scratch("fifo-in");
    let fifo = dir.join("model.yaml");
    let started = Instant::now();
    if mkfifo(&fifo) {
        let err = fails(&["check", fifo.to_str().unwrap()]);
        assert!(err.contains("not a regular file"), "{err}");
    }
    let err = fails(&["check", dir.to_str().unwrap()]);
    assert!(err.contains("a directory"), "{err}");
    assert!(started.elapsed() < Duration::from_secs(30));
}

/// Bytes that are not UTF-8 are located by line and column.
#[test]
fn invalid_utf8_is_located() {
    let dir = scratch("utf8");
    let model = dir.join("latin1.yaml");
    let mut bytes = std::fs::read(QUARTER).unwrap();
    bytes.extend_from_slice(b"\n# caf\xe9\n");
    std::fs::write(&model, &bytes).unwrap();
    let err = fails(&["check", model.to_str().unwrap()]);
    assert!(
        err.contains("not UTF-8: line") && err.contains("column 6"),
        "{err}"
    );
}

/// A power that would blow up the exact expansion is refused at the expression, quickly.
#[test]
fn a_huge_power_is_refused_with_its_location() {
    let dir = scratch("power");
    let model = dir.join("power.yaml");
    let text = std::fs::read_to_string(QUARTER).unwrap();
    // The body's mass becomes an expression with a 4096th power (dimensionally a mass).
    assert!(text.contains("mass: m_s\n"));
    let bad = text.replacen("mass: m_s\n", "mass: \"((m_s + m_u)/m_s)^4096*m_s\"\n", 1);
    std::fs::write(&model, bad).unwrap();
    let started = Instant::now();
    let err = fails(&["check", model.to_str().unwrap()]);
    assert!(err.contains("a power of 4096 is beyond the limit"), "{err}");
    assert!(err.contains("power.yaml:"), "no location: {err}");
    assert!(started.elapsed() < Duration::from_secs(30));
}

/// A road so rough that the response would overflow (or so smooth that it underflows) is
/// refused at the road, naming the flag and the roughness bound, not answered with `inf` (or
/// a finite 1e75 m/s²); ISO 8608's roughest class still runs.
#[test]
fn a_road_rougher_than_any_road_is_refused_at_the_road() {
    for road in [
        "gd0=1e308",
        "gd0=1e300,w=2",
        "gd0=1e-4,w=50",
        "gd0=1e-4,nmin=1e-12",
    ] {
        let err = fails(&["response", QUARTER, "--road", road, "--speed", "60"]);
        assert!(
            err.contains(&format!("--road {road}")) && err.contains("exceeds 10 m"),
            "{road}: {err}"
        );
    }
    // And smoother than any road: a Gd(n0) of 4e-324 gave responses of 1e-162 and `NaN %`
    // in a study's report (long fuzz run seed 11, case 1915).
    for road in ["gd0=4e-324", "gd0=1e-30,w=2"] {
        let err = fails(&["response", QUARTER, "--road", road, "--speed", "60"]);
        assert!(
            err.contains(&format!("--road {road}")) && err.contains("is below 1e-9 m"),
            "{road}: {err}"
        );
    }
    let out = ridegen(&["response", QUARTER, "--road", "iso8608:H", "--speed", "60"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// The same bound in a study: a sweep over a road with `gd0=1e300` (long fuzz run, seed 7,
/// case 63817: it exited 0 with an objective of 5e151 and infinite tire loads) is refused at
/// the road's key before any variant runs, as the JSON error document.
#[test]
fn a_study_road_rougher_than_any_road_is_refused_at_its_key() {
    let dir = scratch("rough-study");
    let text = std::fs::read_to_string("studies/best_comfort.yaml").unwrap();
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    let text = text
        .replace("model: ../models/", &format!("model: {}/", model.display()))
        .replacen("gd0=1.28e-4,w=2", "gd0=1e300,w=2", 1);
    assert!(text.contains("gd0=1e300"));
    let study = dir.join("rough.yaml");
    std::fs::write(&study, &text).unwrap();
    let line = text.lines().position(|l| l.contains("gd0=1e300")).unwrap() + 1;
    let out_dir = dir.join("out");
    let out = ridegen(&[
        "sweep",
        study.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    let d = &json["diagnostics"][0];
    assert_eq!(d["line"], line, "{json}");
    assert_eq!(d["path"], "roads.herringbone.road", "{json}");
    assert!(d["message"].as_str().unwrap().contains("exceeds 10 m"), "{json}");
    assert!(!out_dir.join("sweep.csv").exists());
}

/// A lever arm of 9.2e18 m makes the momentum formulation's closed-form M cancel into a
/// matrix that is not positive definite in double precision: `check` passed it and `modes`
/// failed with no location (long fuzz run seed 11, case 11508). Now both refuse it at the
/// parameter.
#[test]
fn a_mass_matrix_that_cancels_in_double_precision_is_refused_at_the_parameter() {
    let dir = scratch("cancel");
    let m = mutated(
        &dir,
        "cancel.yaml",
        "models/tractor_suspended_cab.yaml",
        &[(
            "cab_mount_z: {value: 0.3,",
            "cab_mount_z: {value: -9223372036854775809,",
        )],
    );
    for command in ["check", "modes"] {
        let err = fails(&[command, &m]);
        assert!(
            err.contains("not positive definite in double precision")
                && err.contains("cancel.yaml:")
                && err.contains("parameters.cab_mount_z"),
            "{command}: {err}"
        );
    }
}

/// `simulate`'s errors about the record name the flag that causes them, with the value in a
/// few characters (long fuzz run seed 11: a speed of 4e-324 km/h, 0 m/s after the division,
/// was "the speed (m/s) … got 0"; a speed of 1e-300 km/h printed the sample spacing in 300
/// digits naming no flag; a lead-in of 1.8e19 s named --duration and --rate only).
#[test]
fn simulate_errors_about_the_record_name_their_flag() {
    let run = |extra: &[&str]| {
        let mut args = vec![
            "simulate",
            QUARTER,
            "--road",
            "iso8608:C",
            "--duration",
            "0.5",
            "--rate",
            "500",
        ];
        args.extend_from_slice(extra);
        fails(&args)
    };
    for (extra, start) in [
        (&["--speed", "4e-324"][..], "error: --speed 5e-324: "),
        (
            &["--speed", "1e-300"][..],
            "error: --speed 1e-300 (at --rate 500): ",
        ),
        (
            &["--speed", "60", "--lead-in", "18446744073709551616"][..],
            "error: --lead-in 1.8446744073709552e19: ",
        ),
    ] {
        let err = run(extra);
        let first = err.lines().find(|l| l.starts_with("error: ")).unwrap_or("");
        assert!(first.starts_with(start), "{extra:?}: {err}");
        assert!(
            !first.contains("0000000000"),
            "{extra:?}: a number in hundreds of digits: {err}"
        );
    }
}

/// `optimize --confirm-rate` too low for the weighting fails at once, not after the
/// optimisation.
#[test]
fn the_confirmation_rate_is_checked_before_the_optimisation() {
    let dir = scratch("confirm");
    let started = Instant::now();
    let err = fails(&[
        "optimize",
        "studies/best_comfort.yaml",
        "--confirm-rate",
        "10",
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert!(err.contains("--confirm-rate"), "{err}");
    assert!(!dir.join("out").join("optimize.json").exists());
    assert!(
        started.elapsed() < Duration::from_secs(20),
        "it ran the optimisation first"
    );
}

/// A shard with no variants is an error, not a silent empty run.
#[test]
fn an_empty_shard_is_an_error() {
    let dir = scratch("shard");
    let err = fails(&[
        "sweep",
        "studies/best_comfort.yaml",
        "--shard",
        "1/100000",
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert!(err.contains("has no variants"), "{err}");
}

/// A study's output folder holds one study's results: another study is refused, and a second
/// run of the same study removes the files the first wrote that it does not write again.
#[test]
fn study_results_are_not_mixed_or_left_stale() {
    let dir = scratch("study-out");
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join(QUARTER);
    let study = |name: &str| {
        let p = dir.join(format!("{name}.yaml"));
        std::fs::write(
            &p,
            format!(
                "study: {name}\nmodel: {}\noutputs:\n  body_vertical: {{weighting: Wk}}\ngrid: {{points: 50}}\nspeeds_kmh: [50]\nroads:\n  r: {{road: \"iso8608:B\"}}\nloads:\n  nominal: {{set: {{}}}}\n",
                model.display()
            ),
        )
        .unwrap();
        p
    };
    let (a, b) = (study("first"), study("second"));
    let out = dir.join("results");
    let o = out.to_str().unwrap();
    let run = ridegen(&["study", a.to_str().unwrap(), "--out", o]);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let stale = out.join("left_by_an_earlier_run.svg");
    // Record a file as the first study's, as an earlier run of it might have written: its name
    // and the SHA-256 of its content (the manifest proves only such files ridegen's).
    let manifest = out.join(".ridegen-study");
    let mut m = std::fs::read_to_string(&manifest).expect("the run records what it wrote");
    // sha256("old")
    m.push_str(
        "cba06b5736faf67e54b07b561eae94395e774c517a7d910a54369e1263ccfbd4  left_by_an_earlier_run.svg\n",
    );
    std::fs::write(&manifest, m).unwrap();
    std::fs::write(&stale, "old").unwrap();
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    let err = fails(&["study", b.to_str().unwrap(), "--out", o]);
    assert!(err.contains("holds the results of study 'first'"), "{err}");
    assert_eq!(std::fs::read_to_string(out.join("report.md")).unwrap(), report);
    let again = ridegen(&["study", a.to_str().unwrap(), "--out", o]);
    assert_eq!(again.status.code(), Some(0));
    assert!(
        !stale.exists(),
        "the stale file of the earlier run is still there"
    );
    assert!(out.join("report.md").exists());
}

/// A band written with exponents parses (`1e-9-1e-8` has three minus signs).
#[test]
fn a_band_with_exponents_parses() {
    use ridegen_analysis::response::parse_band;
    let b = parse_band("1e-9-1e-8").expect("parses");
    assert_eq!((b.lo_hz(), b.hi_hz()), (1e-9, 1e-8));
    let b = parse_band("0.5-8E1").expect("parses");
    assert_eq!((b.lo_hz(), b.hi_hz()), (0.5, 80.0));
    for bad in ["80-0.5", "x-3", "5", "1e-9"] {
        assert!(parse_band(bad).is_err(), "{bad}");
    }
}

/// A value that overflows is reported as typed, not as the converted `inf`.
#[test]
fn an_overflowing_set_value_is_reported_as_typed() {
    let err = fails(&["static", QUARTER, "--set", "m_s=1e309"]);
    assert!(err.contains("'1e309'") && !err.contains("'inf'"), "{err}");
    let err = fails(&["static", QUARTER, "--set", "k_s=1e306 kN/m"]);
    assert!(err.contains("1e306 kN/m"), "{err}");
}

/// A finite-difference step so small that every difference is round-off is refused.
#[test]
fn a_vanishing_sensitivity_step_is_refused() {
    let dir = scratch("step");
    let err = fails(&[
        "sensitivity",
        "studies/best_comfort.yaml",
        "--step",
        "1e-300",
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert!(err.contains("--step") && err.contains("1e-8"), "{err}");
}

/// The quarter car with `old` replaced by `new` (once; `old` must occur), written to a scratch
/// folder; returns its path.
fn mutated(dir: &Path, file: &str, model: &str, edits: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(model).unwrap();
    for (old, new) in edits {
        assert!(text.contains(old), "{old} is not in {model}");
        text = text.replacen(old, new, 1);
    }
    let path = dir.join(file);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

/// A value that overflows when converted to SI is a located `check` error, and `generate` (the
/// `model!` path) reports it instead of panicking in proc-macro2.
#[test]
fn a_value_overflowing_in_si_is_located_by_check_and_generate() {
    let dir = scratch("si-overflow");
    let m = mutated(
        &dir,
        "kt.yaml",
        QUARTER,
        &[("k_t: {value: 160, unit: kN/m", "k_t: {value: 1e306, unit: kN/m")],
    );
    let line = std::fs::read_to_string(&m)
        .unwrap()
        .lines()
        .position(|l| l.contains("k_t: {value: 1e306"))
        .unwrap()
        + 1;
    for command in ["check", "generate", "modes"] {
        let err = fails(&[command, &m]);
        assert!(
            err.contains(&format!("kt.yaml:{line}:")) && err.contains("parameters.k_t.value"),
            "{command}: {err}"
        );
        assert!(err.contains("1e306 kN/m overflows"), "{command}: {err}");
        assert!(!err.contains("panicked"), "{command}: {err}");
    }
}

/// `check` evaluates what the analyses will: a length of 1e200 m makes a matrix entry
/// infinite, reported at the parameter, with the parameters of the entry.
#[test]
fn check_evaluates_the_matrices_and_names_the_parameters() {
    let dir = scratch("evaluate");
    let m = mutated(
        &dir,
        "long.yaml",
        "models/tractor_semitrailer.yaml",
        &[("a_1: {value: 0.446, unit: m", "a_1: {value: 1e200, unit: m")],
    );
    let line = std::fs::read_to_string(&m)
        .unwrap()
        .lines()
        .position(|l| l.contains("a_1: {value: 1e200"))
        .unwrap()
        + 1;
    for command in ["check", "generate", "modes"] {
        let err = fails(&[command, &m]);
        assert!(
            err.contains("is not a finite number (")
                && err.contains(&format!("long.yaml:{line}:"))
                && err.contains("parameters.a_1")
                && err.contains("a_1 = 1e200 m"),
            "{command}: {err}"
        );
    }
    // With --format json the same diagnostic is the JSON error document.
    let out = ridegen(&["check", &m, "--format", "json"]);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(out.status.code(), Some(1));
    assert!(json.to_string().contains("parameters.a_1"), "{json}");
}

/// A stiffness ratio of 1e9 is ill-conditioning, not a mechanism, and names both parameters.
#[test]
fn a_huge_stiffness_ratio_is_ill_conditioning_not_a_mechanism() {
    let dir = scratch("ratio");
    let m = mutated(
        &dir,
        "ratio.yaml",
        QUARTER,
        &[("k_s: {value: 16,", "k_s: {value: 1.6e11,")],
    );
    let err = fails(&["check", &m]);
    assert!(
        err.contains("ill-conditioned")
            && !err.contains("(a mechanism)")
            && err.contains("k_s")
            && err.contains("k_t"),
        "{err}"
    );
    assert!(err.contains("ratio of 1e9"), "{err}");
}

/// Names that become Rust identifiers follow one rule: what `check` accepts, `generate`
/// emits; what it refuses is located.
#[test]
fn names_rust_cannot_use_are_refused_by_check_with_a_location() {
    let dir = scratch("names");
    type Case<'a> = (&'a str, Vec<(&'a str, &'a str)>, &'a str);
    let cases: Vec<Case> = vec![
        ("self", vec![("model: quarter_car", "model: self")], "model"),
        ("under", vec![("model: quarter_car", "model: _")], "model"),
        ("digit", vec![("model: quarter_car", "model: _1")], "model"),
        (
            "pself",
            vec![("  c_t: {", "  self: {"), ("damping: c_t}", "damping: self}")],
            "parameters.self",
        ),
        (
            "pSelf",
            vec![("  c_t: {", "  Self: {"), ("damping: c_t}", "damping: Self}")],
            "parameters.Self",
        ),
        (
            "pcrate",
            vec![("  c_t: {", "  crate: {"), ("damping: c_t}", "damping: crate}")],
            "parameters.crate",
        ),
        (
            "p_",
            vec![("  c_t: {", "  _: {"), ("damping: c_t}", "damping: _}")],
            "parameters._",
        ),
    ];
    for (file, edits, path) in cases {
        let m = mutated(&dir, &format!("{file}.yaml"), QUARTER, &edits);
        for command in ["check", "generate"] {
            let err = fails(&[command, &m]);
            assert!(
                err.contains(&format!("{file}.yaml:"))
                    && err.contains(&format!("at: {path}"))
                    && err.contains("hint:"),
                "{command} {file}: {err}"
            );
        }
    }
    // Other keywords are raw identifiers: check and generate both accept them.
    for kw in ["type", "gen", "async"] {
        let m = mutated(
            &dir,
            &format!("{kw}.yaml"),
            QUARTER,
            &[
                ("  c_t: {", &format!("  {kw}: {{")),
                ("damping: c_t}", &format!("damping: {kw}}}")),
            ],
        );
        let out = ridegen(&["check", &m]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let out = ridegen(&["generate", &m]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(String::from_utf8_lossy(&out.stdout).contains(&format!("pub r#{kw}: f64")));
    }
}

/// A study file from `studies/` with edits, its model path made absolute; returns its path.
fn mutated_study(dir: &Path, file: &str, study: &str, edits: &[(&str, &str)]) -> String {
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/tractor_semitrailer.yaml");
    let mut all = vec![(
        "model: ../models/tractor_semitrailer.yaml",
        format!("model: {}", model.display()),
    )];
    all.extend(edits.iter().map(|(a, b)| (*a, b.to_string())));
    let pairs: Vec<(&str, &str)> = all.iter().map(|(a, b)| (*a, b.as_str())).collect();
    mutated(dir, file, study, &pairs)
}

/// `--set` values that make the matrices ill-conditioned say so, name the flag, and do not
/// blame a mechanism, a singular matrix or a matrix that is not positive definite.
#[test]
fn extreme_set_values_are_reported_as_ill_conditioning_with_the_flag() {
    let dir = scratch("ill-conditioned");
    let sim = dir.join("sim.csv").to_str().unwrap().to_string();
    for set in ["k_s=1e300", "c_s=1e300", "k_t=1e-300"] {
        for command in [
            vec!["response", QUARTER, "--road", "iso8608:C", "--speed", "60"],
            vec!["modes", QUARTER],
            vec!["static", QUARTER],
            vec![
                "simulate",
                QUARTER,
                "--road",
                "iso8608:C",
                "--speed",
                "60",
                "--duration",
                "1",
                "--rate",
                "500",
                "--out",
                sim.as_str(),
            ],
        ] {
            let mut args = command.clone();
            args.extend(["--set", set]);
            let err = fails(&args);
            // Ill-conditioned, or (at 1e300) an entry whose square overflows: refused either way
            // before any analysis, naming the flag.
            assert!(
                (err.contains("ill-conditioned") || err.contains("is too large"))
                    && err.contains(&format!("--set {set}")),
                "{args:?}: {err}"
            );
            for wrong in ["(a mechanism)", "is singular", "not positive definite"] {
                assert!(!err.contains(wrong), "{args:?}: {err}");
            }
        }
    }
    // The JSON error contract holds for the new error.
    let out = ridegen(&["modes", QUARTER, "--set", "k_s=1e100", "--format", "json"]);
    assert_eq!(out.status.code(), Some(1));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("a JSON error on stdout");
    assert!(json.to_string().contains("ill-conditioned"), "{json}");
    // Ordinary overrides still run.
    let out = ridegen(&["modes", QUARTER, "--set", "k_s=30 N/mm", "--set", "c_s=3000"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A speed at which the road's spatial band lies outside the analysis band is an error naming
/// `--speed` (no silent zeros), and in a study, located at the speed.
#[test]
fn a_speed_whose_road_band_misses_the_analysis_band_is_an_error() {
    let err = fails(&["response", QUARTER, "--road", "iso8608:C", "--speed", "1e9"]);
    assert!(
        err.contains("--speed") && err.contains("outside the analysis band 0.5–80 Hz"),
        "{err}"
    );
    let out = ridegen(&["response", QUARTER, "--road", "iso8608:C", "--speed", "60"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains(" 60 km/h"), "{text}");
    let dir = scratch("study-speed");
    let s = mutated_study(
        &dir,
        "fast.yaml",
        "studies/table5.yaml",
        &[("speeds_kmh: [", "speeds_kmh: [1e9, ")],
    );
    let err = fails(&["study", &s, "--out", dir.join("out").to_str().unwrap()]);
    assert!(
        err.contains("fast.yaml:")
            && err.contains("speeds_kmh[0]")
            && err.contains("outside the analysis band"),
        "{err}"
    );
}

/// Numbers a study cannot compute with — a subnormal reference value, a subnormal log-range
/// bound, a limit that is subnormal in SI — are located errors, not inf results.
#[test]
fn study_numbers_that_cannot_be_computed_with_are_located() {
    let dir = scratch("study-numbers");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let s = mutated_study(
        &dir,
        "ref.yaml",
        "studies/table5.yaml",
        &[("low: [1.269,", "low: [4e-324,")],
    );
    let err = fails(&["study", &s, "--out", o]);
    assert!(
        err.contains("ref.yaml:") && err.contains("reference.values.paved.low[0]"),
        "{err}"
    );
    assert!(err.contains("smallest normal number"), "{err}");
    let s = mutated_study(
        &dir,
        "log.yaml",
        "studies/best_comfort.yaml",
        &[("range: [150 kN/m, 700 kN/m]", "range: [4e-324, 700 kN/m]")],
    );
    let err = fails(&["sweep", &s, "--out", o]);
    assert!(
        err.contains("log.yaml:") && err.contains("variables.k_steer.range[0]"),
        "{err}"
    );
    let s = mutated_study(
        &dir,
        "wide.yaml",
        "studies/best_comfort.yaml",
        &[("range: [150 kN/m, 700 kN/m]", "range: [1e-300, 1e300]")],
    );
    let err = fails(&["sweep", &s, "--out", o]);
    assert!(
        err.contains("wide.yaml:") && err.contains("beyond what f64 holds"),
        "{err}"
    );
    let s = mutated_study(
        &dir,
        "max.yaml",
        "studies/best_comfort.yaml",
        &[("max: 20 mm", "max: 2.2e-308 mm")],
    );
    let err = fails(&["sweep", &s, "--out", o]);
    assert!(
        err.contains("max.yaml:") && err.contains("constraints.suspension_travel.max"),
        "{err}"
    );
}

/// `simulate --rate 1e6` for 33 s is refused at once by the memory cap on everything the run
/// holds (the road input, the histories); it used to peak at 4.5 GB.
#[test]
fn a_simulation_beyond_the_memory_cap_is_refused_up_front() {
    let dir = scratch("memory");
    let out = dir.join("s.csv");
    let mut args = simulate_args(QUARTER, out.to_str().unwrap());
    let at = |a: &[&str], k: &str| a.iter().position(|x| *x == k).unwrap() + 1;
    let (d, r) = (at(&args, "--duration"), at(&args, "--rate"));
    args[d] = "33";
    args[r] = "1e6";
    let started = Instant::now();
    let err = fails(&args);
    assert!(err.contains("memory cap"), "{err}");
    assert!(
        started.elapsed() < Duration::from_secs(10),
        "{:?}",
        started.elapsed()
    );
    assert!(!out.exists());
}

/// A rate that is refused names the lowest rate that works (Wk: about 390 Hz; the old hint
/// said "more than 160 Hz", and 161–380 Hz failed too), and an absurd rate is too high.
#[test]
fn a_refused_rate_names_a_rate_that_works() {
    let dir = scratch("rate");
    let out = dir.join("s.csv");
    let mut args = simulate_args(QUARTER, out.to_str().unwrap());
    let r = args.iter().position(|x| *x == "--rate").unwrap() + 1;
    args[r] = "150";
    let err = fails(&args);
    let hint = err
        .split("use at least ")
        .nth(1)
        .unwrap_or_else(|| panic!("{err}"));
    let min: f64 = hint.split(' ').next().unwrap().parse().unwrap();
    assert!((380.0..=400.0).contains(&min), "{err}");
    args[r] = &*Box::leak(format!("{min}").into_boxed_str());
    let ok = ridegen(&args);
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    args[r] = "1e9";
    let err = fails(&args);
    assert!(err.contains("--rate") && err.contains("too high"), "{err}");
    assert!(!err.contains("inf dB"), "{err}");
}

/// A parameter that makes the time response overflow is an error naming it, not `inf` in the
/// tire force with exit 0.
#[test]
fn a_simulation_that_is_not_finite_is_an_error_naming_the_input() {
    let dir = scratch("sim-inf");
    let out = dir.join("s.csv");
    let mut args = vec!["--set", "k_t=1e300"];
    args.splice(0..0, simulate_args(QUARTER, out.to_str().unwrap()));
    let err = fails(&args);
    // Refused before stepping (an entry whose square overflows) or by the stepping (not finite).
    assert!(
        (err.contains("not finite") || err.contains("is too large")) && err.contains("k_t=1e300"),
        "{err}"
    );
    assert!(!out.exists());
}

/// A second YAML document and the parser's limits are user-facing, located messages (they
/// named a library function, or printed `budget breached: Nodes { nodes: 250001 }`).
#[test]
fn yaml_documents_and_limits_are_worded_for_the_user() {
    let dir = scratch("yaml-limits");
    let text = std::fs::read_to_string(QUARTER).unwrap();
    let two = dir.join("two.yaml");
    std::fs::write(&two, format!("{text}---\n{text}")).unwrap();
    let err = fails(&["check", two.to_str().unwrap()]);
    // At the second `---` or in the second document, before its first key (its comments
    // may come between).
    let dashes = text.lines().count() + 1;
    let first_key = dashes + text.lines().position(|l| l.starts_with("model:")).unwrap() + 1;
    let line: usize = err
        .split("two.yaml:")
        .nth(1)
        .and_then(|r| r.split(':').next())
        .and_then(|l| l.parse().ok())
        .unwrap_or_else(|| panic!("no location: {err}"));
    assert!(
        (dashes..=first_key).contains(&line),
        "{line} not in {dashes}..={first_key}: {err}"
    );
    assert!(
        err.contains("more than one YAML document") && err.contains("hint"),
        "{err}"
    );
    assert!(!err.contains("from_str"), "{err}");

    let big = dir.join("big.yaml");
    let many: String = (0..260_000).map(|i| format!("- {i}\n")).collect();
    std::fs::write(&big, many).unwrap();
    let err = fails(&["check", big.to_str().unwrap()]);
    assert!(
        err.contains("big.yaml:") && err.contains("exceeds the YAML reader's limits"),
        "{err}"
    );
    assert!(
        !err.contains("budget breached") && !err.contains("Nodes {"),
        "{err}"
    );
}

/// A plot of spectra near the f64 limits is drawn (or refused) quickly: the log-axis ticks
/// used to loop without end.
#[test]
fn plots_near_the_f64_limits_end() {
    let dir = scratch("plot-limits");
    for gd0 in ["1e-300", "1e-200", "1e200"] {
        let plot = dir.join(format!("p{gd0}.svg"));
        let road = format!("gd0={gd0}");
        let started = Instant::now();
        let out = ridegen(&[
            "response",
            QUARTER,
            "--road",
            &road,
            "--speed",
            "60",
            "--points",
            "40",
            "--plot",
            plot.to_str().unwrap(),
        ]);
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "{gd0}: {:?}",
            started.elapsed()
        );
        let code = out.status.code();
        assert!(code == Some(0) || code == Some(1), "{gd0}: {out:?}");
        if code == Some(0) {
            assert!(plot.exists(), "{gd0}");
        }
    }
}

/// A study load's `set:` values are checked as `check` checks the file's: a load whose masses
/// overflow the mass matrix is a located error at that load (it was "load 'low': cannot
/// evaluate M" with no file, line or parameter), naming the parameter and its value.
#[test]
fn a_load_whose_values_overflow_the_matrices_is_located_at_the_load() {
    let dir = scratch("load-overflow");
    let s = mutated_study(
        &dir,
        "load.yaml",
        "studies/table5.yaml",
        &[("m_s: 7790 kg", "m_s: 1e300 kg")],
    );
    let out = dir.join("out");
    let err = fails(&["study", &s, "--out", out.to_str().unwrap()]);
    assert!(err.contains("load.yaml:"), "{err}");
    assert!(err.contains("loads.low.set"), "{err}");
    assert!(
        (err.contains("not a finite number") || err.contains("is too large")) && err.contains("m_s = 1e300"),
        "{err}"
    );
}

/// `sweep` and `merge` of a study without `sampling:` say so at the study file's top level,
/// located, with a hint (the message named the file but no line).
#[test]
fn a_sweep_without_sampling_is_a_located_error() {
    let dir = scratch("no-sampling");
    let text = std::fs::read_to_string("studies/best_comfort.yaml").unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("sampling:"))
        .expect("the fixture has a sampling line");
    let s = mutated_study(
        &dir,
        "nosampling.yaml",
        "studies/best_comfort.yaml",
        &[(line, "")],
    );
    let out = dir.join("out");
    let shard = dir.join("sweep.shard-1-of-2.csv");
    let shard = shard.to_str().unwrap();
    for command in [vec!["sweep", &s], vec!["merge", &s, shard]] {
        let mut args = command.clone();
        args.extend(["--out", out.to_str().unwrap()]);
        let err = fails(&args);
        let command = command[0];
        assert!(err.contains("nosampling.yaml:1:1"), "{command}: {err}");
        assert!(
            err.contains("no `sampling` section") && err.contains("hint"),
            "{err}"
        );
    }
}

/// `simulate --speed 1e9` printed metrics of hundreds of metres of suspension travel with exit
/// 0: at that speed the road's band lies far above the Nyquist frequency and the sampled input
/// aliases. It is an error naming `--speed` and `--rate`; an ordinary speed still runs.
#[test]
fn a_simulation_whose_road_aliases_is_an_error_naming_speed_and_rate() {
    let dir = scratch("aliased");
    let out = dir.join("s.csv");
    let mut args = simulate_args(QUARTER, out.to_str().unwrap());
    let speed = args.iter().position(|x| *x == "--speed").unwrap() + 1;
    args[speed] = "1e9";
    let err = fails(&args);
    assert!(
        err.contains("--speed") && err.contains("--rate") && err.contains("Nyquist"),
        "{err}"
    );
    assert!(!out.exists(), "nothing is written");
    args[speed] = "60";
    let o = ridegen(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A damping rate in the file that swamps every stiffness passes the static checks but makes
/// every frequency analysis singular: `check` checks the dynamic stiffness at the ends of the
/// ISO 2631-1 band and locates it at the parameter (a fuzzed model gave "singular at 1 Hz" from
/// `response` with no location).
#[test]
fn a_damping_that_swamps_the_dynamic_stiffness_fails_check_at_the_parameter() {
    let dir = scratch("swamping-damping");
    let m = mutated(
        &dir,
        "damped.yaml",
        QUARTER,
        &[("c_s: {value: 1000,", "c_s: {value: 1e140,")],
    );
    let err = fails(&["check", &m]);
    assert!(
        err.contains("damped.yaml:") && err.contains("parameters.c_s"),
        "{err}"
    );
    assert!(err.contains("ill-conditioned") && err.contains("0.5 Hz"), "{err}");
    assert!(!err.contains("singular"), "{err}");
}

/// An analysis band's upper edge is bounded where ω²M could overflow: a fuzzed study with
/// `hi_hz: 1e300` ended as "singular at 1e300 Hz" without a location; `--band` too.
#[test]
fn a_band_beyond_the_analysis_limit_is_a_located_error() {
    let dir = scratch("band-limit");
    let s = mutated_study(
        &dir,
        "band.yaml",
        "studies/table5.yaml",
        &[("hi_hz: 80", "hi_hz: 1e300")],
    );
    let err = fails(&["study", &s, "--out", dir.join("out").to_str().unwrap()]);
    assert!(err.contains("band.yaml:") && err.contains("= at: band"), "{err}");
    assert!(err.contains("1e300 Hz is above 1e5 Hz"), "{err}");
    let err = fails(&[
        "response",
        QUARTER,
        "--road",
        "iso8608:C",
        "--speed",
        "60",
        "--band",
        "0.5-1e300",
    ]);
    assert!(err.contains("--band") && err.contains("above 1e5 Hz"), "{err}");
}

/// A finite but huge matrix entry (a 1e300 kg axle) overflows when the solvers square it; every
/// command refuses it at the parameter instead of reporting a singular dynamic stiffness (the
/// CI fuzz run's seed 1 case 394, through `diff`).
#[test]
fn a_matrix_entry_whose_square_overflows_is_refused_at_the_parameter() {
    let dir = scratch("huge_entry");
    let m = mutated(
        &dir,
        "huge.yaml",
        "models/tractor_semitrailer.yaml",
        &[("m_2: {value: 765, unit: kg", "m_2: {value: 1e300, unit: kg")],
    );
    for args in [
        vec!["check", m.as_str()],
        vec!["response", m.as_str(), "--road", "iso8608:B", "--speed", "40"],
        vec!["card", m.as_str()],
        vec!["diff", "models/tractor_semitrailer.yaml", m.as_str()],
    ] {
        let err = fails(&args);
        assert!(
            err.contains("is too large") && err.contains("parameters.m_2") && err.contains("huge.yaml:"),
            "{args:?}: {err}"
        );
    }
}

/// A finite but huge output coefficient (a seat 1e300 m above the CG) overflows when the mean
/// squares square it: `check` refuses it at the parameter, from the file and from `--set` alike,
/// instead of `response` reporting a NaN r.m.s. without a place (the helper's fuzz run, seed 2).
#[test]
fn an_output_coefficient_whose_square_overflows_is_refused() {
    let dir = scratch("huge_output");
    let m = mutated(
        &dir,
        "seat.yaml",
        "models/tractor_semitrailer.yaml",
        &[("seat_z: {value: 0.538,", "seat_z: {value: 1e300,")],
    );
    for args in [
        vec!["check", m.as_str()],
        vec!["response", m.as_str(), "--road", "iso8608:B", "--speed", "40"],
        vec!["diff", "models/tractor_semitrailer.yaml", m.as_str()],
    ] {
        let err = fails(&args);
        assert!(
            err.contains("is too large") && err.contains("parameters.seat_z") && err.contains("seat.yaml:"),
            "{args:?}: {err}"
        );
    }
    let err = fails(&[
        "response",
        "models/tractor_semitrailer.yaml",
        "--set",
        "seat_z=1e300",
        "--road",
        "iso8608:B",
        "--speed",
        "40",
    ]);
    assert!(
        err.contains("with --set seat_z=1e300") && err.contains("is too large"),
        "{err}"
    );
}

/// A unit mistake involves two places, the field and the parameter's declaration: both are
/// shown, in text and in the JSON error object's `notes`.
#[test]
fn a_unit_mistake_points_at_the_field_and_at_the_declaration() {
    let dir = scratch("unit-notes");
    let m = mutated(
        &dir,
        "ks.yaml",
        QUARTER,
        &[("k_s: {value: 16, unit: N/mm", "k_s: {value: 16, unit: N*s/mm")],
    );
    let text = std::fs::read_to_string(&m).unwrap();
    let line_of = |needle: &str| text.lines().position(|l| l.contains(needle)).unwrap() as u64 + 1;
    let declared = line_of("k_s: {value: 16");
    let used = line_of("suspension: {stiffness: k_s");
    let err = fails(&["check", &m]);
    assert!(
        err.contains(&format!("ks.yaml:{used}:"))
            && err.contains("but parameter 'k_s' is a damping coefficient")
            && err.contains("= note: 'k_s' is declared here in N*s/mm")
            && err.contains(&format!("ks.yaml:{declared}:3")),
        "{err}"
    );
    let out = ridegen(&["check", &m, "--format", "json"]);
    assert_eq!(out.status.code(), Some(1));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    let d = &json["diagnostics"][0];
    assert_eq!(d["line"], used);
    assert_eq!(d["notes"][0]["line"], declared, "{json}");
    assert_eq!(d["notes"][0]["column"], 3, "{json}");
    assert!(
        d["notes"][0]["message"]
            .as_str()
            .unwrap()
            .contains("'k_s' is declared here")
    );
}
