//! The file policies (issue 24): every path a command writes is never one of its inputs, never
//! written through a symbolic link, never a file ridegen did not write unless the user says so,
//! and one run at a time per output folder or shard; every file a command reads is a regular
//! file of bounded size (a FIFO never blocks), located when it is not UTF-8, and a CSV's
//! columns are read by their header's names. Each test reproduces one failure of an earlier
//! version.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const QUARTER: &str = "models/quarter_car.yaml";
const TRUCK_3D: &str = "models/rigid_truck_cab_3d.yaml";

fn command(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_ridegen"));
    c.args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    c
}

/// Runs ridegen, killing it (and failing the test) if it has not ended within `limit`: a
/// command that would block on a FIFO fails the test instead of hanging it.
fn run_within(args: &[&str], limit: Duration) -> Output {
    let mut child = command(args).spawn().expect("the ridegen binary runs");
    let start = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            return child.wait_with_output().expect("output");
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("ridegen {args:?} did not end within {limit:?} (blocked?)");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn ridegen(args: &[&str]) -> Output {
    run_within(args, Duration::from_secs(300))
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn ok(args: &[&str]) -> String {
    let o = ridegen(args);
    assert_eq!(
        o.status.code(),
        Some(0),
        "ridegen {args:?}: {}{}",
        text(&o.stdout),
        text(&o.stderr)
    );
    text(&o.stdout)
}

/// Runs and requires exit status 1; returns stderr.
fn fails(args: &[&str]) -> String {
    let o = ridegen(args);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "ridegen {args:?} should fail: {err}");
    err
}

/// The JSON error object of a failing `--format json` run: its first diagnostic.
fn json_error(args: &[&str]) -> Value {
    let o = ridegen(args);
    assert_eq!(o.status.code(), Some(1), "ridegen {args:?}: {}", text(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("{args:?}: not JSON ({e}): {}", text(&o.stdout)));
    assert_eq!(v["ok"], false, "{v}");
    v["diagnostics"][0].clone()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ridegen-file-safety-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn mkfifo(path: &Path) {
    let made = Command::new("mkfifo").arg(path).status();
    assert!(made.is_ok_and(|s| s.success()), "mkfifo {}", path.display());
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn copy_model(dir: &Path, name: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::copy(Path::new(env!("CARGO_MANIFEST_DIR")).join(QUARTER), &p).unwrap();
    p
}

/// `response m.svg --plot m.svg` (or any other spelling of it) refused, the model unchanged.
#[test]
fn a_plot_onto_the_model_is_refused() {
    let dir = scratch("plot");
    let model = copy_model(&dir, "m.svg");
    let before = std::fs::read(&model).unwrap();
    let other = dir.join(".").join("m.svg");
    for plot in [s(&model), s(&other)] {
        let err = fails(&[
            "response",
            s(&model),
            "--road",
            "iso8608:B",
            "--speed",
            "60",
            "--plot",
            plot,
        ]);
        assert!(
            err.contains("--plot") && err.contains("is an input of this command"),
            "{err}"
        );
    }
    assert_eq!(std::fs::read(&model).unwrap(), before);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `diff old.svg new.yaml --plot old.svg` refused, the old side unchanged.
#[test]
fn a_diff_plot_onto_a_side_is_refused() {
    let dir = scratch("diff-plot");
    let old = copy_model(&dir, "old.svg");
    let new = copy_model(&dir, "new.yaml");
    let before = std::fs::read(&old).unwrap();
    let err = fails(&["diff", s(&old), s(&new), "--plot", s(&old)]);
    assert!(err.contains("is an input of this command"), "{err}");
    assert_eq!(std::fs::read(&old).unwrap(), before);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `fmu --out L.fmu --binary L.fmu` refused, the library unchanged; a FIFO as `--binary` is
/// refused at once.
#[test]
fn an_fmu_never_replaces_the_library_it_packs() {
    let dir = scratch("fmu");
    let lib = dir.join("L.fmu");
    std::fs::write(&lib, b"\x7fELF ... fmi3InstantiateCoSimulation ...").unwrap();
    let before = std::fs::read(&lib).unwrap();
    let err = fails(&["fmu", QUARTER, "--out", s(&lib), "--binary", s(&lib)]);
    assert!(err.contains("is an input of this command"), "{err}");
    assert_eq!(std::fs::read(&lib).unwrap(), before);
    let fifo = dir.join("lib.so");
    mkfifo(&fifo);
    let out = dir.join("q.fmu");
    let o = run_within(
        &["fmu", QUARTER, "--out", s(&out), "--binary", s(&fifo)],
        Duration::from_secs(60),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr).contains("not a regular file"),
        "{}",
        text(&o.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn study_file(dir: &Path, name: &str) -> PathBuf {
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join(QUARTER);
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
}

/// `study --out DIR` into a folder with the user's own `report.md` (no manifest) is refused
/// naming `--force`, and the file is kept; with `--force` it runs.
#[test]
fn a_study_never_replaces_files_it_did_not_write_unless_forced() {
    let dir = scratch("study-foreign");
    let study = study_file(&dir, "mine");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("report.md"), "the user's own notes").unwrap();
    let err = fails(&["study", s(&study), "--out", s(&out)]);
    assert!(err.contains("report.md") && err.contains("--force"), "{err}");
    assert_eq!(
        std::fs::read_to_string(out.join("report.md")).unwrap(),
        "the user's own notes"
    );
    ok(&["study", s(&study), "--out", s(&out), "--force"]);
    // Now the folder is ridegen's: a second run needs no flag; a file edited since is the
    // user's again.
    ok(&["study", s(&study), "--out", s(&out)]);
    std::fs::write(out.join("results.csv"), "edited by hand").unwrap();
    let err = fails(&["study", s(&study), "--out", s(&out)]);
    assert!(err.contains("results.csv"), "{err}");
    assert_eq!(
        std::fs::read_to_string(out.join("results.csv")).unwrap(),
        "edited by hand"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A planted `.ridegen-study` manifest listing the user's files (by name, or with a wrong
/// hash) makes `study` neither replace nor delete them, even with `--force`.
#[test]
fn a_planted_manifest_deletes_nothing() {
    let dir = scratch("study-planted");
    let study = study_file(&dir, "planted");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("precious.txt"), "keep me").unwrap();
    std::fs::write(out.join("thesis.tex"), "keep me too").unwrap();
    std::fs::write(
        out.join(".ridegen-study"),
        format!(
            "ridegen study results: planted\nprecious.txt\n{}  thesis.tex\n",
            "ab".repeat(32)
        ),
    )
    .unwrap();
    let err = fails(&["study", s(&study), "--out", s(&out)]);
    assert!(
        err.contains("precious.txt") && err.contains("thesis.tex"),
        "{err}"
    );
    ok(&["study", s(&study), "--out", s(&out), "--force"]);
    assert_eq!(
        std::fs::read_to_string(out.join("precious.txt")).unwrap(),
        "keep me"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("thesis.tex")).unwrap(),
        "keep me too"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A quarter-car sweep study (as `tests/variation_cli.rs`'s).
fn sweep_study(dir: &Path, samples: usize, points: usize) -> PathBuf {
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join(QUARTER);
    let text = format!(
        r#"study: qc_sweep
model: {}
outputs:
  body_vertical: {{weighting: Wk}}
grid: {{points: {points}}}
speeds_kmh: [50, 90]
roads:
  b: {{road: "iso8608:B"}}
loads:
  nominal: {{set: {{}}}}
variables:
  k_s: {{set: [k_s], range: [10 N/mm, 40 N/mm], scale: log}}
  c_s: {{set: [c_s], range: [400, 4000], scale: log}}
sampling: {{method: halton, samples: {samples}, seed: 11}}
objective: {{output: body_vertical, aggregate: worst}}
"#,
        model.display()
    );
    let path = dir.join("qc_sweep.yaml");
    std::fs::write(&path, text).unwrap();
    path
}

/// A dangling `OUT/sweep.csv` link is not written through (nothing appears at its target), and
/// `--resume` does not append through a link to a file.
#[cfg(unix)]
#[test]
fn a_sweep_never_writes_through_a_link() {
    let dir = scratch("sweep-link");
    let st = sweep_study(&dir, 20, 50);
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let outside = dir.join("outside.csv");
    std::os::unix::fs::symlink(&outside, out.join("sweep.csv")).unwrap();
    for resume in [false, true] {
        let mut args = vec!["sweep", s(&st), "--out", s(&out)];
        if resume {
            args.push("--resume");
        }
        let err = fails(&args);
        assert!(err.contains("symbolic link"), "{err}");
        assert!(!outside.exists(), "written through the dangling link");
    }
    // A link to a partial sweep file elsewhere: --resume must not append to it.
    let real = dir.join("real");
    ok(&["sweep", s(&st), "--out", s(&real)]);
    let full = std::fs::read_to_string(real.join("sweep.csv")).unwrap();
    let partial: String = full.split_inclusive('\n').take(5).collect();
    std::fs::write(&outside, &partial).unwrap();
    let err = fails(&["sweep", s(&st), "--out", s(&out), "--resume"]);
    assert!(err.contains("symbolic link"), "{err}");
    assert_eq!(std::fs::read_to_string(&outside).unwrap(), partial);
    let _ = std::fs::remove_dir_all(&dir);
}

/// N simultaneous `sweep --resume` runs on one shard and `--out` (a re-submitted batch job):
/// exactly one proceeds, the others refuse at once naming the other run, and the result is
/// byte-identical to an uninterrupted run.
#[test]
fn concurrent_resumes_of_one_shard_refuse_all_but_one() {
    const N: usize = 4;
    let dir = scratch("sweep-concurrent");
    // Long enough that every run starts while the first is still evaluating.
    let st = sweep_study(&dir, 6000, 200);
    let fresh = dir.join("fresh");
    ok(&[
        "sweep",
        s(&st),
        "--out",
        s(&fresh),
        "--shard",
        "2/3",
        "--threads",
        "1",
    ]);
    let name = "sweep.shard-2-of-3.csv";
    let clean = std::fs::read(fresh.join(name)).unwrap();
    // A run killed after a few rows, cut in the middle of one.
    let out = dir.join("run");
    std::fs::create_dir_all(&out).unwrap();
    let keep: usize = clean
        .split_inclusive(|&b| b == b'\n')
        .take(12)
        .map(<[u8]>::len)
        .sum();
    std::fs::write(out.join(name), &clean[..keep + 7]).unwrap();
    let children: Vec<_> = (0..N)
        .map(|_| {
            command(&[
                "sweep",
                s(&st),
                "--out",
                s(&out),
                "--shard",
                "2/3",
                "--resume",
                "--threads",
                "1",
            ])
            .spawn()
            .unwrap()
        })
        .collect();
    let outputs: Vec<Output> = children
        .into_iter()
        .map(|c| c.wait_with_output().unwrap())
        .collect();
    let proceeded = outputs.iter().filter(|o| o.status.success()).count();
    let refusals: Vec<String> = outputs
        .iter()
        .filter(|o| !o.status.success())
        .map(|o| text(&o.stderr))
        .collect();
    assert_eq!(proceeded, 1, "exactly one run proceeds: {refusals:?}");
    for r in &refusals {
        assert!(
            r.contains("another ridegen run") && r.contains("is writing"),
            "{r}"
        );
    }
    let resumed = std::fs::read(out.join(name)).unwrap();
    assert!(
        resumed == clean,
        "the resumed shard differs from the uninterrupted one"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A FIFO as `--road-input`, `--road-profile`, a `merge` shard or a resumed `sweep.csv` is
/// refused at once (it would block forever).
#[cfg(unix)]
#[test]
fn a_fifo_input_is_refused_at_once() {
    let dir = scratch("fifo-inputs");
    let fifo = dir.join("input.csv");
    mkfifo(&fifo);
    let f = s(&fifo);
    let limit = Duration::from_secs(60);
    let check = |args: &[&str]| {
        let o = run_within(args, limit);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains("not a regular file"), "{args:?}: {err}");
    };
    check(&["simulate", QUARTER, "--road-input", f, "--rate", "500"]);
    check(&[
        "simulate",
        TRUCK_3D,
        "--road-profile",
        f,
        "--speed",
        "36",
        "--rate",
        "500",
    ]);
    let st = sweep_study(&dir, 20, 50);
    check(&["merge", s(&st), "--out", s(&dir.join("merged")), f]);
    let out = dir.join("resumed");
    std::fs::create_dir_all(&out).unwrap();
    mkfifo(&out.join("sweep.csv"));
    check(&["sweep", s(&st), "--out", s(&out), "--resume"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A two-track profile with `rows` after the header `head` (None: no header).
fn profile(dir: &Path, name: &str, head: Option<&str>, start: f64, swap: bool) -> PathBuf {
    let mut t = String::new();
    if let Some(h) = head {
        t.push_str(h);
        t.push('\n');
    }
    for i in 0..=600 {
        let x = start + i as f64 * 0.05;
        let (l, r) = (0.01 * (x * 1.3).sin(), 0.008 * (x * 0.7).cos());
        let (a, b) = if swap { (r, l) } else { (l, r) };
        t.push_str(&format!("{x},{a},{b}\n"));
    }
    let p = dir.join(name);
    std::fs::write(&p, t).unwrap();
    p
}

fn simulate_profile(p: &Path) -> Output {
    ridegen(&[
        "simulate",
        TRUCK_3D,
        "--road-profile",
        s(p),
        "--speed",
        "36",
        "--rate",
        "500",
        "--format",
        "json",
    ])
}

/// A profile's header maps the columns by name: `distance_m,right_m,left_m` is the same road as
/// `distance_m,left_m,right_m` with the columns swapped; other names are refused naming the
/// expected ones, located in the file (JSON line and column too).
#[test]
fn profile_columns_are_read_by_header_name() {
    let dir = scratch("profile-header");
    let named = profile(&dir, "a.csv", Some("distance_m,left_m,right_m"), 0.0, false);
    let swapped = profile(&dir, "b.csv", Some("distance_m,right_m,left_m"), 0.0, true);
    let (a, b) = (simulate_profile(&named), simulate_profile(&swapped));
    assert_eq!(a.status.code(), Some(0), "{}", text(&a.stderr));
    let (mut va, mut vb): (Value, Value) = (
        serde_json::from_slice(&a.stdout).unwrap(),
        serde_json::from_slice(&b.stdout).unwrap(),
    );
    va["road_input"] = Value::Null;
    vb["road_input"] = Value::Null;
    assert_eq!(va, vb, "the swapped header reads the tracks by name");
    let bad = profile(&dir, "c.csv", Some("time_s,foo,bar"), 0.0, false);
    let d = json_error(&[
        "simulate",
        TRUCK_3D,
        "--road-profile",
        s(&bad),
        "--speed",
        "36",
        "--rate",
        "500",
        "--format",
        "json",
    ]);
    assert_eq!(d["file"].as_str(), Some(s(&bad)), "{d}");
    assert_eq!(
        (d["line"].as_u64(), d["column"].as_u64()),
        (Some(1), Some(1)),
        "{d}"
    );
    let all = format!("{} {}", d["message"], d["hint"]);
    assert!(
        all.contains("time_s") && all.contains("distance_m,left_m,right_m"),
        "{all}"
    );
    // A bad value: its line and column.
    let mut rows = std::fs::read_to_string(&named).unwrap();
    rows = rows.replacen("\n0.05,", "\n0.05,x", 1);
    let bad = dir.join("d.csv");
    std::fs::write(&bad, rows).unwrap();
    let d = json_error(&[
        "simulate",
        TRUCK_3D,
        "--road-profile",
        s(&bad),
        "--speed",
        "36",
        "--rate",
        "500",
        "--format",
        "json",
    ]);
    assert_eq!(d["file"].as_str(), Some(s(&bad)), "{d}");
    assert_eq!(
        (d["line"].as_u64(), d["column"].as_u64()),
        (Some(3), Some(2)),
        "{d}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A valid profile starting at 0.05, 0.1 or 0.3 m is accepted (rounding put the rear contact
/// just before the start: "NaN at sample 0").
#[test]
fn a_profile_starting_anywhere_is_sampled_inside() {
    let dir = scratch("profile-start");
    for start in [0.05, 0.1, 0.3] {
        let p = profile(&dir, &format!("p{start}.csv"), None, start, false);
        let o = simulate_profile(&p);
        assert_eq!(o.status.code(), Some(0), "start {start}: {}", text(&o.stderr));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A profile or a model that is not UTF-8: the JSON error carries the line and column (and the
/// profile's own file).
#[test]
fn invalid_utf8_is_located_in_json() {
    let dir = scratch("utf8-json");
    let model = dir.join("latin1.yaml");
    let mut bytes = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(QUARTER)).unwrap();
    let lines = bytes.iter().filter(|&&b| b == b'\n').count() as u64;
    bytes.extend_from_slice(b"# caf\xe9\n");
    std::fs::write(&model, &bytes).unwrap();
    let d = json_error(&["check", s(&model), "--format", "json"]);
    assert_eq!(
        (d["line"].as_u64(), d["column"].as_u64()),
        (Some(lines + 1), Some(6)),
        "{d}"
    );
    let p = dir.join("p.csv");
    std::fs::write(&p, b"distance_m,left_m,right_m\n0,0,0\n1,0,\xff\n").unwrap();
    let d = json_error(&[
        "simulate",
        TRUCK_3D,
        "--road-profile",
        s(&p),
        "--speed",
        "36",
        "--rate",
        "500",
        "--format",
        "json",
    ]);
    assert_eq!(d["file"].as_str(), Some(s(&p)), "{d}");
    assert_eq!(
        (d["line"].as_u64(), d["column"].as_u64()),
        (Some(3), Some(5)),
        "{d}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A short or long `--road-input` row is located at the field where it goes wrong (not column
/// 0), and raw control bytes from the file are escaped, never sent to the terminal.
#[test]
fn road_input_rows_are_located_and_control_bytes_escaped() {
    let dir = scratch("road-input-rows");
    let head = "time_s,r_road_m,rd_road_m_per_s\n";
    let p = dir.join("short.csv");
    std::fs::write(&p, format!("{head}0,0,0\n0.002,0\n")).unwrap();
    let d = json_error(&[
        "simulate",
        QUARTER,
        "--road-input",
        s(&p),
        "--rate",
        "500",
        "--format",
        "json",
    ]);
    assert_eq!(
        (d["line"].as_u64(), d["column"].as_u64()),
        (Some(3), Some(3)),
        "{d}"
    );
    let p = dir.join("long.csv");
    std::fs::write(&p, format!("{head}0,0,0\n0.002,0,0,9\n")).unwrap();
    let d = json_error(&[
        "simulate",
        QUARTER,
        "--road-input",
        s(&p),
        "--rate",
        "500",
        "--format",
        "json",
    ]);
    assert_eq!(
        (d["line"].as_u64(), d["column"].as_u64()),
        (Some(3), Some(4)),
        "{d}"
    );
    let p = dir.join("control.csv");
    std::fs::write(&p, format!("{head}0,\x1b[31mred\x00,0\n")).unwrap();
    let o = ridegen(&["simulate", QUARTER, "--road-input", s(&p), "--rate", "500"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        !o.stderr.iter().any(|&b| b == 0x1b || b == 0),
        "raw control bytes on stderr: {:?}",
        text(&o.stderr)
    );
    assert!(
        text(&o.stderr).contains("\\u{1b}[31mred\\u{0}"),
        "{}",
        text(&o.stderr)
    );
    let p = dir.join("control-head.csv");
    std::fs::write(&p, "time_s,r_\x1broad_m,rd_road_m_per_s\n0,0,0\n").unwrap();
    let o = ridegen(&["simulate", QUARTER, "--road-input", s(&p), "--rate", "500"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(!o.stderr.contains(&0x1b), "{:?}", text(&o.stderr));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `diff --study` with a study that cannot be read: the JSON error names the study file.
#[test]
fn a_diff_study_error_names_the_study_in_json() {
    let dir = scratch("diff-study");
    let missing = dir.join("missing.yaml");
    let d = json_error(&[
        "diff",
        QUARTER,
        QUARTER,
        "--study",
        s(&missing),
        "--format",
        "json",
    ]);
    assert_eq!(d["file"].as_str(), Some(s(&missing)), "{d}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A study whose `time_domain:` record is beyond the memory cap, or whose speed aliases at its
/// rate, is refused when it is read, located at the study file's key (`file:line:column`, JSON
/// line and column), in the study's words: no `--duration`, `--rate` or `--speed`, flags a
/// study file does not have.
#[test]
fn study_time_domain_limits_are_located_at_the_study_keys() {
    let dir = scratch("study-record");
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join(QUARTER);
    let cases = [
        ("60", "1e7", (11, 27), "time_domain.duration_s"),
        ("20000", "10", (6, 14), "speeds_kmh[0]"),
    ];
    for (k, (speed, duration, (line, column), path)) in cases.into_iter().enumerate() {
        let p = dir.join(format!("s{k}.yaml"));
        std::fs::write(
            &p,
            format!(
                "study: s\nmodel: {}\noutputs:\n  body_vertical: {{weighting: Wk}}\ngrid: {{points: 50}}\nspeeds_kmh: [{speed}]\nroads:\n  r: {{road: \"iso8608:B\"}}\nloads:\n  nominal: {{set: {{}}}}\ntime_domain: {{duration_s: {duration}, rate_hz: 1000}}\n",
                model.display()
            ),
        )
        .unwrap();
        let out = dir.join(format!("out{k}"));
        let err = fails(&["study", s(&p), "--out", s(&out)]);
        assert!(err.contains(&format!("{}:{line}:{column}", s(&p))), "{err}");
        for flag in ["--duration", "--rate", "--speed"] {
            assert!(!err.contains(flag), "{flag} named: {err}");
        }
        let o = ridegen(&["study", s(&p), "--out", s(&out), "--format", "json"]);
        let v: Value = serde_json::from_slice(&o.stdout).unwrap();
        let d = &v["diagnostics"][0];
        assert_eq!(
            (d["line"].as_u64(), d["column"].as_u64(), d["path"].as_str()),
            (Some(line), Some(column), Some(path)),
            "{d}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A road-input value no road has (a unit or column mistake, `-1e308` m) is refused at its row
/// and column, not met as an overflow of the response; the same file within bounds runs.
#[test]
fn a_road_input_value_beyond_any_road_is_located() {
    let dir = scratch("road-input-bounds");
    let head = "time_s,r_road_m,rd_road_m_per_s\n";
    for (row, column) in [("0.002,-1e308,0", 2), ("0.002,0,1e300", 3)] {
        let p = dir.join("huge.csv");
        std::fs::write(&p, format!("{head}0,0,0\n{row}\n0.004,0,0\n")).unwrap();
        let d = json_error(&[
            "simulate",
            QUARTER,
            "--road-input",
            s(&p),
            "--rate",
            "500",
            "--format",
            "json",
        ]);
        assert_eq!(
            (d["line"].as_u64(), d["column"].as_u64()),
            (Some(3), Some(column)),
            "{d}"
        );
        assert!(d["message"].as_str().unwrap().contains("is not a road"), "{d}");
    }
    let p = dir.join("fine.csv");
    std::fs::write(&p, format!("{head}0,0,0\n0.002,0.01,5\n0.004,0,0\n")).unwrap();
    ok(&["simulate", QUARTER, "--road-input", s(&p), "--rate", "500"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// An `--out` folder that cannot be one — a dangling link, a link to a file, a file (here the
/// study itself) — is refused before any work by every command that writes a folder, naming
/// `--out`; nothing appears at a link's target and the file is unchanged. A link to a folder
/// is a folder.
#[cfg(unix)]
#[test]
fn an_out_folder_that_is_not_one_is_refused_naming_out() {
    let dir = scratch("out-not-a-folder");
    let study = study_file(&dir, "plain");
    let sweep = sweep_study(&dir, 4, 30);
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, "the user's\n").unwrap();
    std::os::unix::fs::symlink(dir.join("outside"), dir.join("dangling")).unwrap();
    std::os::unix::fs::symlink(&victim, dir.join("to-file")).unwrap();
    let before = std::fs::read(&sweep).unwrap();
    for out in [dir.join("dangling"), dir.join("to-file"), sweep.clone()] {
        for args in [
            vec!["study", s(&study), "--out", s(&out)],
            vec!["sweep", s(&sweep), "--out", s(&out)],
            vec!["sensitivity", s(&sweep), "--out", s(&out)],
            vec!["optimize", s(&sweep), "--out", s(&out)],
        ] {
            let err = fails(&args);
            assert!(
                err.contains(&format!("--out {}", out.display())) && err.contains("not a folder"),
                "{args:?}: {err}"
            );
        }
    }
    assert!(!dir.join("outside").exists(), "created through the dangling link");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "the user's\n");
    assert_eq!(std::fs::read(&sweep).unwrap(), before);
    let real = dir.join("real");
    std::fs::create_dir_all(&real).unwrap();
    std::os::unix::fs::symlink(&real, dir.join("to-folder")).unwrap();
    ok(&["study", s(&study), "--out", s(&dir.join("to-folder"))]);
    assert!(real.join("report.md").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
