//! `ridegen sweep | merge | optimize | sensitivity`: shards merged equal the single run, a
//! killed run resumed equals an uninterrupted one, the thread count changes nothing, nothing
//! is overwritten, and the JSON summaries carry their contract fields.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn ridegen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridegen"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the ridegen binary runs")
}

fn ok(args: &[&str]) -> String {
    let out = ridegen(args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "ridegen {args:?}: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn fails(args: &[&str]) -> String {
    let out = ridegen(args);
    assert_eq!(out.status.code(), Some(1), "ridegen {args:?} should fail");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ridegen-variation-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A quarter-car sweep over three variables (the bundled model: generated backend).
fn study(dir: &Path, samples: usize, points: usize) -> PathBuf {
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/quarter_car.yaml");
    let text = format!(
        r#"study: qc_sweep
model: {}
outputs:
  body_vertical: {{weighting: Wk}}
grid: {{points: {points}}}
speeds_kmh: [50, 90]
roads:
  b: {{road: "iso8608:B"}}
  c: {{road: "iso8608:C"}}
loads:
  nominal: {{set: {{}}}}
  laden: {{set: {{m_s: 320 kg}}}}
variables:
  k_s: {{set: [k_s], range: [10 N/mm, 40 N/mm], scale: log}}
  c_s: {{set: [c_s], range: [400, 4000], scale: log}}
  m_u: {{set: [m_u], values: [30 kg, 35 kg, 45 kg]}}
sampling: {{method: halton, samples: {samples}, seed: 11}}
objective: {{output: body_vertical, aggregate: worst}}
constraints:
  travel: {{measure: rms, outputs: [suspension_travel], max: 12 mm}}
  grip: {{measure: dynamic_load_coefficient, outputs: [tire_force], max: 0.3}}
  sag: {{measure: static, outputs: [suspension_travel], max: 300 mm, min: 50 mm}}
"#,
        model.display()
    );
    let path = dir.join("qc_sweep.yaml");
    std::fs::write(&path, text).unwrap();
    path
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn shards_merged_equal_the_single_run_whatever_the_threads() {
    let dir = scratch("shards");
    let s = study(&dir, 500, 300);
    let s = s.to_str().unwrap();
    let single = dir.join("single");
    ok(&["sweep", s, "--out", single.to_str().unwrap(), "--threads", "1"]);
    let two = dir.join("two");
    ok(&["sweep", s, "--out", two.to_str().unwrap(), "--threads", "2"]);
    assert_eq!(
        read(&single.join("sweep.csv")),
        read(&two.join("sweep.csv")),
        "thread count changed the rows"
    );
    let shards = dir.join("shards");
    for k in 1..=3 {
        let out = ok(&[
            "sweep",
            s,
            "--out",
            shards.to_str().unwrap(),
            "--shard",
            &format!("{k}/3"),
        ]);
        assert!(out.contains(&format!("shard {k}/3")), "{out}");
    }
    let files: Vec<String> = (1..=3)
        .map(|k| {
            shards
                .join(format!("sweep.shard-{k}-of-3.csv"))
                .display()
                .to_string()
        })
        .collect();
    // Shards in any order; a missing one is an error.
    let merged = dir.join("merged");
    let e = fails(&[
        "merge",
        s,
        "--out",
        merged.to_str().unwrap(),
        &files[0],
        &files[2],
    ]);
    assert!(e.contains("missing shards: 2/3"), "{e}");
    ok(&[
        "merge",
        s,
        "--out",
        merged.to_str().unwrap(),
        &files[2],
        &files[0],
        &files[1],
    ]);
    assert_eq!(read(&single.join("sweep.csv")), read(&merged.join("sweep.csv")));
    assert_eq!(read(&single.join("sweep.json")), read(&merged.join("sweep.json")));
    // The summary is a contract.
    let v: Value = serde_json::from_str(&read(&merged.join("sweep.json"))).unwrap();
    assert_eq!(v["variants"], 500);
    assert_eq!(v["evaluated"], 500);
    assert_eq!(v["method"], "halton");
    let best = &v["best"];
    assert!(
        best["index"].as_u64().is_some() && best["objective"].as_f64().is_some(),
        "{v}"
    );
    // The best row is the feasible minimum of the CSV's objective column.
    let csv = read(&single.join("sweep.csv"));
    let mut lines = csv.lines().skip(1);
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (io, ifeas) = (
        head.iter().position(|c| *c == "objective").unwrap(),
        head.iter().position(|c| *c == "feasible").unwrap(),
    );
    let min = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| f[ifeas] == "true")
        .map(|f| f[io].parse::<f64>().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(best["objective"].as_f64().unwrap(), min);
    // Merging over an existing result is refused.
    let e = fails(&[
        "merge",
        s,
        "--out",
        merged.to_str().unwrap(),
        &files[0],
        &files[1],
        &files[2],
    ]);
    assert!(e.contains("exists"), "{e}");
    // Plots of the sweep.
    for f in ["sweep_parallel.svg", "sweep_parallel.png", "sweep_surface.png"] {
        assert!(single.join(f).exists(), "{f} missing");
    }
}

#[test]
fn a_killed_sweep_resumes_to_the_same_file() {
    let dir = scratch("resume");
    // Large enough that it is still running when killed.
    let s = study(&dir, 40_000, 200);
    let s = s.to_str().unwrap();
    let out = dir.join("run");
    let csv = out.join("sweep.csv");
    let mut child = Command::new(env!("CARGO_BIN_EXE_ridegen"))
        .args(["sweep", s, "--out", out.to_str().unwrap(), "--threads", "2"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        let rows = std::fs::read_to_string(&csv)
            .map(|t| t.lines().count())
            .unwrap_or(0);
        if rows > 1000 || start.elapsed() > Duration::from_secs(60) {
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap();
    let status = child.wait().unwrap();
    let partial = read(&csv);
    let rows_before = partial.lines().count() - 2;
    assert!(
        !status.success(),
        "the sweep finished before it was killed; make it larger"
    );
    assert!(rows_before < 40_000, "the run was complete");
    // Without --resume nothing is touched.
    let e = fails(&["sweep", s, "--out", out.to_str().unwrap()]);
    assert!(e.contains("--resume"), "{e}");
    assert_eq!(read(&csv), partial);
    // Cut the last row in half too (as a kill during a write leaves it).
    let cut = partial.len() - partial.lines().last().unwrap().len() / 2 - 1;
    std::fs::write(&csv, &partial[..cut]).unwrap();
    let said = ok(&["sweep", s, "--out", out.to_str().unwrap(), "--resume"]);
    assert!(said.contains("resumed"), "{said}");
    let fresh = dir.join("fresh");
    ok(&["sweep", s, "--out", fresh.to_str().unwrap()]);
    let (a, b) = (read(&csv), read(&fresh.join("sweep.csv")));
    assert_eq!(a.len(), b.len());
    assert!(a == b, "the resumed file differs from the uninterrupted one");
    assert_eq!(read(&out.join("sweep.json")), read(&fresh.join("sweep.json")));
}

#[test]
fn resuming_another_run_is_refused() {
    let dir = scratch("mismatch");
    let s = study(&dir, 50, 100);
    let out = dir.join("run");
    ok(&["sweep", s.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let before = read(&out.join("sweep.csv"));
    // Another seed is another run.
    std::fs::write(&s, read(&s).replace("seed: 11", "seed: 12")).unwrap();
    let e = fails(&[
        "sweep",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--resume",
    ]);
    assert!(e.contains("belongs to another run"), "{e}");
    assert_eq!(read(&out.join("sweep.csv")), before);
    let e = fails(&["sweep", s.to_str().unwrap(), "--shard", "4/3"]);
    assert!(e.contains("K/N"), "{e}");
}

#[test]
fn optimize_and_sensitivity_write_their_summaries() {
    let dir = scratch("optimize");
    let s = study(&dir, 10, 300);
    // The list variable is not optimisable.
    let e = fails(&["optimize", s.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    assert!(e.contains("variable 'm_u' is a list"), "{e}");
    // Ranges only, and a travel limit the baseline meets (so the optimum must improve on it).
    let text = read(&s).replace("values: [30 kg, 35 kg, 45 kg]", "range: [30 kg, 45 kg]");
    std::fs::write(&s, text.replace("max: 12 mm", "max: 20 mm")).unwrap();
    let out = dir.join("o");
    let text = ok(&[
        "optimize",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--confirm-seconds",
        "10",
        "--format",
        "json",
    ]);
    let v: Value = serde_json::from_str(&text).unwrap();
    for key in [
        "baseline",
        "best",
        "improvement_percent",
        "active_constraints",
        "starts",
        "time_domain",
    ] {
        assert!(!v[key].is_null(), "missing '{key}' in {v}");
    }
    assert_eq!(v["baseline"]["evaluation"]["feasible"], true, "{v}");
    assert_eq!(v["best"]["evaluation"]["feasible"], true, "{v}");
    let imp = v["improvement_percent"].as_f64().unwrap();
    assert!(imp < 0.0, "the optimum is no better than the baseline: {imp}");
    // The time domain confirms the frequency-domain values within a few percent.
    for c in v["time_domain"]["cases"].as_array().unwrap() {
        for set in ["baseline", "best"] {
            let (f, t) = (
                c[set]["frequency_domain"].as_f64().unwrap(),
                c[set]["time_domain"].as_f64().unwrap(),
            );
            assert!(
                (t / f - 1.0).abs() < 0.08,
                "{}: {set} frequency {f} vs time {t}",
                c["case"]
            );
        }
    }
    assert!(out.join("optimize.md").exists());
    let text = ok(&[
        "sensitivity",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let v: Value = serde_json::from_str(&text).unwrap();
    assert!(
        v["max_abs_difference_exact_vs_finite_difference"]
            .as_f64()
            .unwrap()
            < 1e-4,
        "{v}"
    );
    let params = v["parameters"].as_array().unwrap();
    // Ranked by |exact|.
    let mags: Vec<f64> = params
        .iter()
        .map(|p| p["exact"].as_f64().unwrap().abs())
        .collect();
    assert!(mags.windows(2).all(|w| w[0] >= w[1]), "{mags:?}");
    for f in ["sensitivity.csv", "sensitivity.svg", "sensitivity.png"] {
        assert!(out.join(f).exists(), "{f} missing");
    }
}

/// A sweep killed after any write — or in the middle of one — resumes to a file byte-identical
/// to an uninterrupted run: every prefix of the clean file that a kill can leave (nothing, a
/// part of the identification line or the header, each complete row, each row cut after its
/// first byte or before its newline) is resumed in place and compared with the clean file.
#[test]
fn a_sweep_killed_after_any_write_resumes_byte_identical() {
    use ridegen_analysis::planned::Planned;
    use ridegen_analysis::variation::NoProgress;
    use ridegen_analysis::variation::engine::CasePlan;
    use ridegen_analysis::variation::spec::load_variation;
    use ridegen_analysis::variation::sweep::{self, Shard, SweepOptions};
    let dir = scratch("kill-every-write");
    let path = study(&dir, 6, 40);
    let v = load_variation(&path).expect("the study loads");
    let plan = CasePlan::new(&v).expect("plan");
    let backend = Planned::from_derivation(&v.study.derivation).expect("plans");
    let run = |out: &Path, resume: bool| {
        let options = SweepOptions {
            out: out.to_path_buf(),
            resume,
            overwrite: false,
            shard: Shard::WHOLE,
        };
        sweep::run(&v, &plan, &backend, &options, &NoProgress).expect("the sweep runs")
    };
    let clean_dir = dir.join("clean");
    let clean_run = run(&clean_dir, false);
    let clean = std::fs::read(&clean_run.csv).unwrap();
    // Where the writes end: after the preamble (identification + header) and after each row.
    let mut cuts: Vec<usize> = vec![0, 1];
    for (i, b) in clean.iter().enumerate() {
        if *b == b'\n' {
            cuts.extend([i, i + 1, i + 2]);
        }
    }
    cuts.retain(|&c| c < clean.len());
    cuts.sort_unstable();
    cuts.dedup();
    let killed = dir.join("killed");
    std::fs::create_dir_all(&killed).unwrap();
    for &cut in &cuts {
        std::fs::write(killed.join("sweep.csv"), &clean[..cut]).unwrap();
        let r = run(&killed, true);
        let resumed = std::fs::read(&r.csv).unwrap();
        assert!(
            resumed == clean,
            "killed at byte {cut} of {}: the resumed file differs:\n{}",
            clean.len(),
            String::from_utf8_lossy(&resumed)
        );
    }
    assert!(cuts.len() >= 3 * 8, "{} kill points", cuts.len());
}

/// A design variable may be called `objective` (or any other column's name): the summary reads
/// the file by the study's header, so the columns do not shift.
#[test]
fn a_variable_named_objective_does_not_shift_the_columns() {
    let dir = scratch("objective-named");
    let p = study(&dir, 5, 30);
    let text = read(&p).replace("  c_s: {set: [c_s]", "  objective: {set: [c_s]");
    std::fs::write(&p, text).unwrap();
    let out = dir.join("out");
    let _ = ok(&[
        "sweep",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let json: serde_json::Value = serde_json::from_str(&read(&out.join("sweep.json"))).unwrap();
    let best = &json["best"];
    let objective = best["objective"].as_f64().expect("a finite objective");
    // The body's worst-case a_w on these roads is of the order of 1 m/s²; a shifted column
    // would report a damping rate (hundreds to thousands) or NaN.
    assert!(
        objective > 0.01 && objective < 20.0,
        "best objective {objective} in {best}"
    );
}

/// The optimum is written before its time-domain confirmation, so a confirmation that fails
/// after the search (here: the record aliases a road band that reaches 222 Hz at 90 km/h with
/// the 400 Hz confirmation rate) loses nothing: the error says so and the files exist.
#[test]
fn an_optimum_survives_a_failed_confirmation() {
    let dir = scratch("optimize-unconfirmed");
    let s = study(&dir, 10, 60);
    let text = read(&s)
        .replace("values: [30 kg, 35 kg, 45 kg]", "range: [30 kg, 45 kg]")
        .replace("max: 12 mm", "max: 20 mm")
        .replace("road: \"iso8608:B\"", "road: \"gd0=6.4e-5,w=2,nmax=8.9\"")
        .replace("road: \"iso8608:C\"", "road: \"gd0=2.56e-4,w=2,nmax=8.9\"");
    std::fs::write(&s, text).unwrap();
    let out = dir.join("o");
    let e = fails(&[
        "optimize",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--confirm-seconds",
        "2",
        "--confirm-rate",
        "400",
    ]);
    assert!(e.contains("confirmation failed") && e.contains("Nyquist"), "{e}");
    let v: Value = serde_json::from_str(&read(&out.join("optimize.json"))).unwrap();
    assert_eq!(v["best"]["evaluation"]["feasible"], true, "{v}");
    assert!(v["time_domain"].is_null(), "unconfirmed: {v}");
    assert!(out.join("optimize.md").exists());
}

/// `optimize` confirms in the time domain as the study's `time_domain:` says (issue 24 item 9:
/// the study's record length was ignored in favour of `--confirm-seconds`'s default); a flag
/// given overrides the study.
#[test]
fn optimize_confirms_as_the_studys_time_domain_says() {
    let dir = scratch("optimize-time-domain");
    let s = study(&dir, 10, 200);
    let text = read(&s).replace("values: [30 kg, 35 kg, 45 kg]", "range: [30 kg, 45 kg]");
    let text = text.replace("max: 12 mm", "max: 20 mm");
    std::fs::write(
        &s,
        format!("{text}time_domain: {{duration_s: 4, rate_hz: 400, seed: 3}}\n"),
    )
    .unwrap();
    let run = |extra: &[&str]| -> Value {
        let out = dir.join("o");
        let mut args = vec![
            "optimize",
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--format",
            "json",
        ];
        args.extend_from_slice(extra);
        serde_json::from_str(&ok(&args)).unwrap()
    };
    let v = run(&[]);
    let td = &v["time_domain"];
    assert_eq!(
        (
            td["duration_s"].as_f64(),
            td["rate_hz"].as_f64(),
            td["seed"].as_u64()
        ),
        (Some(4.0), Some(400.0), Some(3)),
        "{td}"
    );
    let v = run(&["--confirm-seconds", "2", "--confirm-seed", "5"]);
    let td = &v["time_domain"];
    assert_eq!(
        (
            td["duration_s"].as_f64(),
            td["rate_hz"].as_f64(),
            td["seed"].as_u64()
        ),
        (Some(2.0), Some(400.0), Some(5)),
        "{td}"
    );
}

/// A variable's values are checked as `--set` checks a value (issue 23: the front door): a
/// stiffness range crossing zero is refused at the variable's `range:` key, with the model's
/// field named, before anything runs.
#[test]
fn a_range_outside_the_model_is_refused_at_its_key() {
    let dir = scratch("range-refused");
    let s = study(&dir, 10, 60);
    let text = read(&s).replace(
        "range: [10 N/mm, 40 N/mm], scale: log",
        "range: [-10 N/mm, 40 N/mm]",
    );
    std::fs::write(&s, &text).unwrap();
    let line = 1 + text
        .lines()
        .position(|l| l.contains("[-10 N/mm"))
        .expect("the edited line");
    let out = dir.join("out");
    for command in ["sweep", "optimize", "sensitivity"] {
        let e = fails(&[command, s.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert!(
            e.contains(&format!("qc_sweep.yaml:{line}:")) && e.contains("variables.k_s.range"),
            "{command}: {e}"
        );
        assert!(
            e.contains("quarter_car.yaml:") && e.contains("stiffness must be positive"),
            "{command}: {e}"
        );
        assert!(!out.exists(), "{command} wrote {}", out.display());
    }
}

/// A variant whose values are each valid but together make a field invalid (here a spring
/// `k_s - k_x`) is a failed row with the `--set` reason, not a number; the other variants run.
#[test]
fn a_variant_that_makes_the_model_invalid_is_a_failed_row() {
    let dir = scratch("variant-refused");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let model = read(&root.join("models/quarter_car.yaml"))
        .replace("stiffness: k_s, damping: c_s", "stiffness: k_s - k_x, damping: c_s")
        .replace(
            "  c_s: {value: 1000",
            "  k_x: {value: 5, unit: N/mm, assumed: true, note: \"test\", description: \"Preload relief\"}\n  c_s: {value: 1000",
        );
    let model_path = dir.join("qc.yaml");
    std::fs::write(&model_path, model).unwrap();
    let study = dir.join("s.yaml");
    std::fs::write(
        &study,
        format!(
            r#"study: relief
model: {}
outputs:
  body_vertical: {{weighting: Wk}}
grid: {{points: 40}}
speeds_kmh: [60]
roads:
  b: {{road: "iso8608:B"}}
loads:
  nominal: {{set: {{}}}}
variables:
  k_s: {{set: [k_s], values: [10 N/mm, 40 N/mm]}}
  k_x: {{set: [k_x], values: [1 N/mm, 14 N/mm]}}
sampling: {{method: grid}}
objective: {{output: body_vertical, aggregate: worst}}
"#,
            model_path.display()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let _ = ridegen(&["sweep", study.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let csv = read(&out.join("sweep.csv"));
    let rows: Vec<&str> = csv.lines().filter(|l| !l.starts_with('#')).skip(1).collect();
    assert_eq!(rows.len(), 4, "{csv}");
    for row in &rows {
        let cells: Vec<&str> = row.split(',').collect();
        let (k_s, k_x): (f64, f64) = (cells[1].parse().unwrap(), cells[2].parse().unwrap());
        let refused = k_s - k_x <= 0.0;
        assert_eq!(
            row.contains("stiffness must be positive"),
            refused,
            "k_s = {k_s}, k_x = {k_x}: {row}"
        );
        if refused {
            assert!(row.contains("k_s - k_x") && row.contains("qc.yaml:"), "{row}");
        } else {
            let objective: f64 = cells[3].parse().unwrap();
            assert!(objective > 0.0 && objective.is_finite(), "{row}");
        }
    }
}

/// An infeasible sweep says why: every limit with how many variants meet it and the best value
/// any variant achieved (read back here from `sweep.csv`'s own column), and the limit no variant
/// meets; the objective's cases and weights are printed.
#[test]
fn an_infeasible_sweep_names_the_constraint_that_binds() {
    let dir = scratch("infeasible");
    let s = study(&dir, 40, 60);
    let text = read(&s).replace("max: 0.3}", "max: 0.01}");
    std::fs::write(&s, &text).unwrap();
    let out = dir.join("out");
    let s = s.to_str().unwrap();
    let stdout = ok(&["sweep", s, "--out", out.to_str().unwrap()]);
    assert!(
        stdout.contains("objective: worst weighted_rms of body_vertical over all 8 cases"),
        "{stdout}"
    );
    assert!(stdout.contains("(0 feasible, 0 failed)"), "{stdout}");
    assert!(
        stdout.contains("no variant meets every constraint (no variant meets grip)"),
        "{stdout}"
    );
    let grip = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("grip"))
        .expect("a line for grip");
    assert!(
        grip.contains("met by 0 of 40") && grip.contains("no variant meets it"),
        "{grip}"
    );

    // The best achieved value against the CSV's column, computed here.
    let csv = read(&out.join("sweep.csv"));
    let mut lines = csv.lines().skip(1);
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = head.iter().position(|h| *h == "grip_max").unwrap();
    let idx = head.iter().position(|h| *h == "index").unwrap();
    let (mut best, mut at) = (f64::INFINITY, usize::MAX);
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        let x: f64 = f[col].parse().unwrap();
        assert!(x.is_finite(), "{l}");
        if x < best {
            (best, at) = (x, f[idx].parse().unwrap());
        }
    }
    let json: Value = serde_json::from_str(&ok(&[
        "sweep",
        s,
        "--out",
        dir.join("j").to_str().unwrap(),
        "--format",
        "json",
    ]))
    .unwrap();
    let reach = json["constraints"].as_array().unwrap();
    let g = reach.iter().find(|c| c["name"] == "grip").unwrap();
    assert_eq!(g["bound"], "max");
    assert_eq!(g["met"], 0);
    // serde_json's parser (without its `float_roundtrip` feature) may be an ulp off.
    let got = g["best_value"].as_f64().unwrap();
    assert!((got - best).abs() <= 1e-15 * best.abs(), "{got} vs {best}");
    assert_eq!(g["best_index"].as_u64().unwrap() as usize, at);
    // `sag` has both limits: two entries.
    assert_eq!(
        reach.iter().filter(|c| c["name"] == "sag").count(),
        2,
        "{reach:?}"
    );
    let weights = json["objective"]["case_weights"].as_array().unwrap();
    assert_eq!(weights.len(), 8);
    assert!(weights.iter().all(|w| w["weight"] == 1.0), "{weights:?}");

    // optimize.md names the limit its infeasible best violates, both sides in its unit.
    // (The optimiser takes ranges only: the same study without the listed `m_u`.)
    let ranged = dir.join("ranged.yaml");
    let listed = "  m_u: {set: [m_u], values: [30 kg, 35 kg, 45 kg]}\n";
    assert!(text.contains(listed));
    std::fs::write(&ranged, text.replace(listed, "")).unwrap();
    let o = dir.join("o");
    ok(&[
        "optimize",
        ranged.to_str().unwrap(),
        "--out",
        o.to_str().unwrap(),
        "--confirm-seconds",
        "0",
    ]);
    let md = read(&o.join("optimize.md"));
    assert!(md.contains("**No feasible set was found**"), "{md}");
    let line = md
        .lines()
        .find(|l| l.starts_with("- grip: dynamic_load_coefficient "))
        .unwrap_or_else(|| panic!("no violated grip limit:\n{md}"));
    let (value, limit) = line
        .trim_start_matches("- grip: dynamic_load_coefficient ")
        .split_once(" > ")
        .unwrap_or_else(|| panic!("{line}"));
    assert_eq!(limit, "0.01000", "{line}");
    let value: f64 = value.parse().unwrap_or_else(|_| panic!("{line}"));
    assert!(value > 0.01, "{line}");
    assert!(
        !md.lines().any(|l| l.starts_with("- travel:")),
        "travel is met: {md}"
    );
}

/// An edited study re-runs into the same folder with `--overwrite`: the new sweep's rows equal
/// a fresh run's, and a file ridegen did not write is never replaced.
#[test]
fn overwrite_replaces_an_earlier_sweep_and_only_a_sweep() {
    let dir = scratch("overwrite");
    let s = study(&dir, 12, 100);
    let s = s.to_str().unwrap();
    let out = dir.join("out");
    let out_s = out.to_str().unwrap();
    ok(&["sweep", s, "--out", out_s, "--threads", "1"]);
    let edited = study(&dir, 8, 100);
    let edited = edited.to_str().unwrap();
    let err = fails(&["sweep", edited, "--out", out_s]);
    assert!(err.contains("--overwrite to replace it"), "{err}");
    ok(&["sweep", edited, "--out", out_s, "--overwrite", "--threads", "1"]);
    let fresh = dir.join("fresh");
    ok(&[
        "sweep",
        edited,
        "--out",
        fresh.to_str().unwrap(),
        "--threads",
        "1",
    ]);
    assert_eq!(read(&out.join("sweep.csv")), read(&fresh.join("sweep.csv")));
    // Not a sweep file: refused, left as it was.
    std::fs::write(out.join("sweep.csv"), "my,own,table\n").unwrap();
    let err = fails(&["sweep", edited, "--out", out_s, "--overwrite"]);
    assert!(err.contains("is not a sweep file ridegen wrote"), "{err}");
    assert_eq!(read(&out.join("sweep.csv")), "my,own,table\n");
    // Not with --resume.
    assert_eq!(
        ridegen(&["sweep", edited, "--out", out_s, "--overwrite", "--resume"])
            .status
            .code(),
        Some(2)
    );
}
