//! `ridegen diff OLD NEW`: every number the diff reports is checked against the commands that
//! compute it on one model (`modes`, `static`, `response`), run separately on the two files;
//! pairings against MACs computed here from `modes --format json` shapes.

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

const TRACTOR: &str = "models/tractor_semitrailer.yaml";
const CAB: &str = "models/tractor_suspended_cab.yaml";
const QUARTER: &str = "models/quarter_car.yaml";
const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn run_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridegen"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the ridegen binary runs")
}

fn run(args: &[&str]) -> Output {
    run_in(Path::new(ROOT), args)
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn parse(out: &Output, args: &[&str]) -> Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "ridegen {args:?}: stdout is not JSON ({e}):\n{}\nstderr:\n{}",
            text(&out.stdout),
            text(&out.stderr)
        )
    })
}

fn json_ok_in(dir: &Path, args: &[&str]) -> Value {
    let out = run_in(dir, args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "ridegen {args:?} failed:\n{}",
        text(&out.stderr)
    );
    parse(&out, args)
}

fn json_ok(args: &[&str]) -> Value {
    json_ok_in(Path::new(ROOT), args)
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// `|a − b| ≤ tol·|b|`; false for NaN.
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs()
}

fn tractor_text() -> String {
    std::fs::read_to_string(Path::new(ROOT).join(TRACTOR)).expect("the bundled model")
}

/// Writes `text` to `dir/name` and returns its absolute path as a string.
fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write the test model");
    p.display().to_string()
}

/// The tractor with `k_2` raised by 10 % (1 327 350 → 1 460 085 N/m).
fn stiffer_k2() -> String {
    let t = tractor_text();
    let old = "k_2: {value: 1327350, unit: N/m";
    assert!(t.contains(old));
    t.replace(old, "k_2: {value: 1460085, unit: N/m")
}

fn dominant(shape: &Value, coords: &[String]) -> String {
    coords
        .iter()
        .max_by(|a, b| {
            num(&shape[a.as_str()])
                .abs()
                .total_cmp(&num(&shape[b.as_str()]).abs())
        })
        .expect("coordinates")
        .clone()
}

fn coords(modes: &Value) -> Vec<String> {
    modes["coordinates"]
        .as_array()
        .expect("coordinates")
        .iter()
        .map(|c| c.as_str().expect("name").to_string())
        .collect()
}

/// MAC of two modes of `modes --format json` documents on the coordinates both have.
fn mac_of(a: &Value, b: &Value, common: &[String]) -> f64 {
    let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
    for c in common {
        let (x, y) = (num(&a["shape"][c.as_str()]), num(&b["shape"][c.as_str()]));
        ab += x * y;
        aa += x * x;
        bb += y * y;
    }
    ab * ab / (aa * bb)
}

#[test]
fn ten_percent_on_one_spring_is_that_parameter_and_its_consequences() {
    let dir = tempfile::tempdir().expect("temp dir");
    let new = write(dir.path(), "stiffer.yaml", &stiffer_k2());
    let d = json_ok(&["diff", TRACTOR, &new, "--format", "json"]);
    assert_eq!(d["old"], TRACTOR);
    assert_eq!(d["new"], new.as_str());
    assert_eq!(d["changed"], true);
    let params = d["parameters"].as_array().expect("parameters");
    assert_eq!(params.len(), 1, "{params:?}");
    assert_eq!(params[0]["name"], "k_2");
    assert_eq!(params[0]["change"], "value");
    assert_eq!(num(&params[0]["old"]), 1_327_350.0);
    assert_eq!(num(&params[0]["new"]), 1_460_085.0);
    assert_eq!(params[0]["unit"], "N/m");
    assert!((num(&params[0]["relative_change"]) - 0.1).abs() <= 1e-12);
    assert_eq!(d["equations"].as_array().expect("equations").len(), 0);
    for (k, g) in d["structure"].as_object().expect("structure") {
        if k == "coordinates_reordered" {
            assert_eq!(g, false);
        } else {
            assert_eq!(g["added"].as_array().unwrap().len(), 0, "{k}");
            assert_eq!(g["removed"].as_array().unwrap().len(), 0, "{k}");
        }
    }

    // Modes: against `ridegen modes` on each file, pairs checked by a MAC computed here.
    let mo = json_ok(&["modes", TRACTOR, "--format", "json"]);
    let mn = json_ok(&["modes", &new, "--format", "json"]);
    let q = coords(&mo);
    assert_eq!(q, coords(&mn));
    let pairs = d["modes"].as_array().expect("modes");
    assert_eq!(pairs.len(), 9);
    let mut seen_new = Vec::new();
    for p in pairs {
        let (i, j) = (
            p["old_index"].as_u64().expect("matched") as usize,
            p["new_index"].as_u64().expect("matched") as usize,
        );
        seen_new.push(j);
        let (a, b) = (&mo["modes"][i], &mn["modes"][j]);
        assert_eq!(num(&p["old_hz"]), num(&a["undamped_hz"]));
        assert_eq!(num(&p["new_hz"]), num(&b["undamped_hz"]));
        assert_eq!(num(&p["old_damping_ratio"]), num(&a["damping_ratio"]));
        assert_eq!(num(&p["new_damping_ratio"]), num(&b["damping_ratio"]));
        let df = num(&b["undamped_hz"]) / num(&a["undamped_hz"]) - 1.0;
        assert!((num(&p["relative_change"]) - df).abs() <= 1e-12, "{p}");
        let m = mac_of(a, b, &q);
        assert!((num(&p["mac"]) - m).abs() <= 1e-9, "{p} vs MAC {m}");
        // The best partner by MAC among the new modes is the one reported.
        let best = (0..9)
            .max_by(|&x, &y| mac_of(a, &mn["modes"][x], &q).total_cmp(&mac_of(a, &mn["modes"][y], &q)))
            .unwrap();
        assert_eq!(best, j, "mode {i}: the largest MAC is with new mode {best}");
    }
    seen_new.sort();
    assert_eq!(seen_new, (0..9).collect::<Vec<_>>());
    // k_2 is the drive axle's spring: some mode must move.
    assert!(pairs.iter().any(|p| num(&p["relative_change"]).abs() > 1e-4));

    // Statics against `ridegen static`.
    let so = json_ok(&["static", TRACTOR, "--format", "json"]);
    let sn = json_ok(&["static", &new, "--format", "json"]);
    let st = d["static"].as_array().expect("static");
    assert_eq!(st.len(), 6);
    for (k, c) in st.iter().enumerate() {
        assert_eq!(c["name"], so["contacts"][k]["name"]);
        assert!(
            close(num(&c["old_n"]), num(&so["contacts"][k]["load_n"]), 1e-12),
            "{c}"
        );
        assert!(
            close(num(&c["new_n"]), num(&sn["contacts"][k]["load_n"]), 1e-12),
            "{c}"
        );
    }

    // a_w against `ridegen response` on each file at each speed.
    let outputs = d["outputs"].as_array().expect("outputs");
    assert_eq!(outputs.len(), 16 * 3);
    let mut last = f64::INFINITY;
    for speed in ["40", "60", "80"] {
        let ro = json_ok(&[
            "response",
            TRACTOR,
            "--road",
            "iso8608:B",
            "--speed",
            speed,
            "--format",
            "json",
        ]);
        let rn = json_ok(&[
            "response",
            &new,
            "--road",
            "iso8608:B",
            "--speed",
            speed,
            "--format",
            "json",
        ]);
        let case = format!("iso8608:B {speed} km/h");
        for (name, o) in ro["outputs"].as_object().expect("outputs") {
            let row = outputs
                .iter()
                .find(|r| r["name"] == name.as_str() && r["case"] == case.as_str())
                .unwrap_or_else(|| panic!("{name} in {case} missing"));
            let (a, b) = (num(&o["weighted_rms"]), num(&rn["outputs"][name]["weighted_rms"]));
            assert!(close(num(&row["old"]), a, 1e-12), "{row} vs {a}");
            assert!(close(num(&row["new"]), b, 1e-12), "{row} vs {b}");
            assert!(close(num(&row["old_rms"]), num(&o["rms"]), 1e-12), "{row}");
            let r = (b - a) / a;
            assert!(
                (num(&row["relative_change"]) - r).abs() <= 1e-9 * r.abs().max(1e-6),
                "{row} vs {r}"
            );
        }
    }
    // Worst first.
    for row in outputs {
        let r = num(&row["relative_change"]).abs();
        assert!(r <= last, "not sorted worst first at {row}");
        last = r;
    }
    assert_eq!(d["failed_rules"].as_array().unwrap().len(), 0);
}

#[test]
fn a_reformatted_file_is_no_change() {
    let dir = tempfile::tempdir().expect("temp dir");
    let t = tractor_text();
    // Keys reordered (outputs before the parameters, flow-map keys swapped), comments added,
    // a value in another unit spelling (4 000 kN/m = 4 000 000 N/m).
    let (head, rest) = t.split_at(t.find("parameters:").expect("parameters"));
    let (params, tail) = rest.split_at(rest.find("outputs:").expect("outputs"));
    let kt2 = "kt_2: {value: 4000000, unit: N/m, source: \"Table 4\"";
    assert!(params.contains(kt2));
    let params = params.replace(kt2, "kt_2: {source: \"Table 4\", unit: kN/m, value: 4000");
    let reformatted = format!("{head}# outputs first\n{tail}\n# then the parameters\n{params}\n# end\n");
    let new = write(dir.path(), "reformatted.yaml", &reformatted);
    let d = json_ok(&["diff", TRACTOR, &new, "--format", "json"]);
    assert_eq!(d["changed"], false, "{:#}", d["parameters"]);
    assert_eq!(d["parameters"].as_array().unwrap().len(), 0);
    assert_eq!(d["equations"].as_array().unwrap().len(), 0);
    for row in d["outputs"].as_array().unwrap() {
        assert_eq!(num(&row["relative_change"]), 0.0, "{row}");
    }
    for p in d["modes"].as_array().unwrap() {
        assert_eq!(p["old_index"], p["new_index"]);
        assert_eq!(num(&p["relative_change"]), 0.0);
    }
    let out = run(&["diff", TRACTOR, &new]);
    assert_eq!(out.status.code(), Some(0));
    assert!(
        text(&out.stdout).contains("No change in the model"),
        "{}",
        text(&out.stdout)
    );
    assert!(text(&out.stdout).contains("Equations unchanged"));
}

#[test]
fn suspended_cab_against_the_semitrailer_reports_new_coordinates_and_unmatched_modes() {
    let d = json_ok(&["diff", TRACTOR, CAB, "--format", "json"]);
    assert_eq!(d["changed"], true);
    let added: Vec<&str> = d["structure"]["coordinates"]["added"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(added, ["cab.bounce", "cab.pitch", "seat.bounce"]);
    assert!(
        d["structure"]["bodies"]["added"]
            .as_array()
            .unwrap()
            .iter()
            .any(|b| b == "cab")
    );
    let mo = json_ok(&["modes", TRACTOR, "--format", "json"]);
    let mn = json_ok(&["modes", CAB, "--format", "json"]);
    let (no, nn) = (
        mo["modes"].as_array().unwrap().len(),
        mn["modes"].as_array().unwrap().len(),
    );
    assert_eq!((no, nn), (9, 12));
    let pairs = d["modes"].as_array().unwrap();
    let mut olds: Vec<u64> = pairs.iter().filter_map(|p| p["old_index"].as_u64()).collect();
    let mut news: Vec<u64> = pairs.iter().filter_map(|p| p["new_index"].as_u64()).collect();
    olds.sort();
    news.sort();
    assert_eq!(olds, (0..9).collect::<Vec<u64>>(), "every old mode once");
    assert_eq!(news, (0..12).collect::<Vec<u64>>(), "every new mode once");
    let unmatched_new = pairs.iter().filter(|p| p["old_hz"].is_null()).count();
    assert!(unmatched_new >= 3, "{pairs:?}");
    for p in pairs.iter().filter(|p| p["old_hz"].is_null()) {
        assert!(p["mac"].is_null() && p["old_damping_ratio"].is_null());
        let j = p["new_index"].as_u64().unwrap() as usize;
        assert_eq!(num(&p["new_hz"]), num(&mn["modes"][j]["undamped_hz"]));
    }
    // Outputs of one side only are listed, not compared.
    let only_new = d["unpaired_outputs"]["added"].as_array().unwrap();
    assert!(only_new.iter().any(|o| o == "cab_floor_vertical"));
    assert!(
        !d["outputs"]
            .as_array()
            .unwrap()
            .iter()
            .any(|o| o["name"] == "cab_floor_vertical")
    );
    // Equations: the cab's rows are new entries, absent in the old model.
    let eq = d["equations"].as_array().unwrap();
    assert!(
        eq.iter()
            .any(|e| e["matrix"] == "M" && e["row"] == "cab.bounce" && e["old"].is_null())
    );
    // Text and Markdown render it.
    let md = run(&["diff", TRACTOR, CAB, "--format", "markdown"]);
    assert_eq!(md.status.code(), Some(0), "{}", text(&md.stderr));
    let md = text(&md.stdout);
    for h in [
        "## Parameters",
        "## Structure",
        "## Equations",
        "## Modes",
        "## Statics",
        "## Ride",
        "|---|",
    ] {
        assert!(md.contains(h), "markdown lacks {h}:\n{md}");
    }
    let order: Vec<usize> = [
        "## Parameters",
        "## Structure",
        "## Equations",
        "## Modes",
        "## Statics",
        "## Ride",
    ]
    .iter()
    .map(|h| md.find(h).unwrap())
    .collect();
    assert!(order.windows(2).all(|w| w[0] < w[1]), "sections out of order");
}

#[test]
fn modes_that_swap_order_are_matched_by_shape_not_index() {
    // The steer axle's tire five times stiffer: its wheel hop (about 11 Hz) moves above the
    // other axles' (13-14 Hz).
    let dir = tempfile::tempdir().expect("temp dir");
    let t = tractor_text();
    let kt1 = "kt_1: {value: 1660000, unit: N/m";
    assert!(t.contains(kt1));
    let new = write(
        dir.path(),
        "stiff_tire.yaml",
        &t.replace(kt1, "kt_1: {value: 8300000, unit: N/m"),
    );
    let mo = json_ok(&["modes", TRACTOR, "--format", "json"]);
    let mn = json_ok(&["modes", &new, "--format", "json"]);
    let q = coords(&mo);
    let hop = |m: &Value| {
        m["modes"]
            .as_array()
            .unwrap()
            .iter()
            .position(|x| dominant(&x["shape"], &q) == "axle_1.bounce")
            .expect("a steer-axle hop mode")
    };
    let (io, jn) = (hop(&mo), hop(&mn));
    assert_ne!(
        io, jn,
        "the edit must reorder the modes for this test to mean anything"
    );
    let d = json_ok(&["diff", TRACTOR, &new, "--format", "json"]);
    let pairs = d["modes"].as_array().unwrap();
    let p = pairs
        .iter()
        .find(|p| p["old_index"].as_u64() == Some(io as u64))
        .expect("the old hop mode");
    assert_eq!(p["new_index"].as_u64(), Some(jn as u64), "{p}");
    assert_eq!(num(&p["new_hz"]), num(&mn["modes"][jn]["undamped_hz"]));
    assert!(num(&p["new_hz"]) > num(&p["old_hz"]) * 1.5, "{p}");
    assert!(num(&p["mac"]) > 0.9, "{p}");
    // Not index pairing: at least one pair has different indices.
    assert!(pairs.iter().any(|p| p["old_index"] != p["new_index"]));
}

/// A git repository in `d` with everything in it committed.
fn commit_all(d: &Path) {
    git(d, &["init", "-q"]);
    git(d, &["add", "-A"]);
    git(
        d,
        &[
            "-c",
            "user.name=t",
            "-c",
            "user.email=t@example.invalid",
            "commit",
            "-q",
            "-m",
            "model",
        ],
    );
}

fn git(dir: &Path, args: &[&str]) {
    let out = Command::new("git")
        .args(args)
        .current_dir(dir)
        .output()
        .expect("git runs");
    assert!(out.status.success(), "git {args:?}: {}", text(&out.stderr));
}

/// A side that looks like an option is never passed to git as one: `diff -- --output=victim:x
/// q.yaml` used to run `git show --output=victim:x`, which creates or truncates `victim:x`. It
/// is refused as a revision, and no file is written.
#[test]
fn a_revision_that_looks_like_an_option_is_refused_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let q = std::fs::read_to_string(Path::new(ROOT).join(QUARTER)).unwrap();
    write(d, "q.yaml", &q);
    write(d, "victim:x", "precious");
    commit_all(d);
    for side in ["--output=victim:x", "-p:q.yaml"] {
        let out = run_in(d, &["diff", "--", side, "q.yaml"]);
        assert_eq!(out.status.code(), Some(1), "{side}");
        let err = text(&out.stderr);
        assert!(
            err.contains("is not a revision") && err.contains("'-"),
            "{side}: {err}"
        );
    }
    assert_eq!(std::fs::read_to_string(d.join("victim:x")).unwrap(), "precious");
    assert!(!d.join("victim").exists());
}

#[test]
fn a_git_revision_is_read_with_git_show() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let q = std::fs::read_to_string(Path::new(ROOT).join(QUARTER)).unwrap();
    write(d, "model.yaml", &q);
    commit_all(d);
    let old = "k_s: {value: 16, unit: N/mm";
    assert!(q.contains(old));
    write(d, "model.yaml", &q.replace(old, "k_s: {value: 20, unit: N/mm"));
    let v = json_ok_in(d, &["diff", "HEAD:model.yaml", "model.yaml", "--format", "json"]);
    assert_eq!(v["old"], "HEAD:model.yaml");
    let params = v["parameters"].as_array().unwrap();
    assert_eq!(params.len(), 1);
    assert_eq!(params[0]["name"], "k_s");
    assert_eq!(num(&params[0]["old"]), 16_000.0);
    assert_eq!(num(&params[0]["new"]), 20_000.0);
    assert!((num(&params[0]["relative_change"]) - 0.25).abs() <= 1e-12);
    // The work tree is untouched.
    assert!(
        std::fs::read_to_string(d.join("model.yaml"))
            .unwrap()
            .contains("value: 20, unit: N/mm")
    );
    // The revision against itself: no change.
    let same = json_ok_in(
        d,
        &["diff", "HEAD:model.yaml", "HEAD:model.yaml", "--format", "json"],
    );
    assert_eq!(same["changed"], false);

    // A missing revision: a clear error naming the side, the JSON error object.
    let out = run_in(d, &["diff", "nosuchrev:model.yaml", "model.yaml"]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("old model") && err.contains("nosuchrev:model.yaml"),
        "{err}"
    );
    assert!(!err.contains("panicked"));
    let args = ["diff", "model.yaml", "HEAD:missing.yaml", "--format", "json"];
    let out = run_in(d, &args);
    assert_eq!(out.status.code(), Some(1));
    let v = parse(&out, &args);
    assert_eq!(v["ok"], false);
    assert_eq!(v["diagnostics"][0]["file"], "HEAD:missing.yaml");
    assert!(
        v["diagnostics"][0]["message"]
            .as_str()
            .unwrap()
            .contains("new model"),
        "{v}"
    );
}

#[test]
fn bad_inputs_are_clear_errors() {
    let dir = tempfile::tempdir().expect("temp dir");
    let not_model = write(dir.path(), "notes.yaml", "hello: world\n");
    let out = run(&["diff", QUARTER, &not_model]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(err.contains("new model") && err.contains("notes.yaml"), "{err}");
    let args = ["diff", &not_model, QUARTER, "--format", "json"];
    let out = run(&args);
    assert_eq!(out.status.code(), Some(1));
    let v = parse(&out, &args);
    assert_eq!(v["ok"], false);
    let diags = v["diagnostics"].as_array().unwrap();
    assert!(!diags.is_empty());
    assert!(
        diags
            .iter()
            .all(|x| x["message"].as_str().unwrap().starts_with("old model: "))
    );
    assert!(
        diags
            .iter()
            .all(|x| x["file"].as_str().unwrap().ends_with("notes.yaml"))
    );
    // Neither a file nor a revision.
    let out = run(&["diff", "no/such/file.yaml", QUARTER]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("cannot read 'no/such/file.yaml' (the old model)"),
        "{}",
        text(&out.stderr)
    );
    // A model with errors.
    let out = run(&["diff", QUARTER, "tests/bad_models/unknown_body.yaml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("new model"));
}

#[test]
fn fail_on_sets_exit_status_3_and_names_the_rule() {
    let dir = tempfile::tempdir().expect("temp dir");
    let new = write(dir.path(), "stiffer.yaml", &stiffer_k2());
    // Limits far above the change: exit 0.
    let ok = run(&["diff", TRACTOR, &new, "--fail-on", "modes>50%,aw>50%,static>50%"]);
    assert_eq!(ok.status.code(), Some(0), "{}", text(&ok.stderr));
    // Any a_w change exceeds 0 %; the contact loads move too (k_2 shifts the tractor's load).
    let args = [
        "diff",
        TRACTOR,
        &new,
        "--fail-on",
        "modes>50%,aw>0%",
        "--format",
        "json",
    ];
    let out = run(&args);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("aw>0%"));
    assert!(!text(&out.stderr).contains("modes>50%"));
    let v = parse(&out, &args);
    let failed = v["failed_rules"].as_array().unwrap();
    assert_eq!(failed.len(), 1);
    assert_eq!(failed[0]["rule"], "aw>0%");
    // The worst is the largest rise of a weighted output's a_w (unweighted outputs, such as
    // tire forces, and falls do not count).
    let rise = v["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|o| o["weighting"] != "none")
        .map(|o| num(&o["relative_change"]))
        .fold(f64::NEG_INFINITY, |a, b| if b > a || b.is_nan() { b } else { a });
    assert!(rise > 0.0, "stiffer k_2 raises some a_w: {rise}");
    assert!(close(num(&failed[0]["worst"]), rise, 1e-15));
    // Unmatched modes fail a modes rule whatever the threshold.
    let out = run(&["diff", TRACTOR, CAB, "--fail-on", "modes>1000%"]);
    assert_eq!(out.status.code(), Some(3));
    // A bad rule is an error before anything runs.
    for bad in ["speed>2%", "aw=5%", "aw>five%"] {
        let out = run(&["diff", TRACTOR, &new, "--fail-on", bad]);
        assert_eq!(out.status.code(), Some(1), "{bad}");
        assert!(
            text(&out.stderr).contains("--fail-on"),
            "{bad}: {}",
            text(&out.stderr)
        );
    }
}

#[test]
fn plot_writes_the_seat_psd_old_vs_new() {
    let dir = tempfile::tempdir().expect("temp dir");
    let new = write(dir.path(), "stiffer.yaml", &stiffer_k2());
    let svg = dir.path().join("seat.svg");
    let out = run(&["diff", TRACTOR, &new, "--plot", svg.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let s = std::fs::read_to_string(&svg).expect("the plot is written");
    assert!(
        s.contains("<svg") && s.contains("driver_seat_vertical"),
        "{}",
        &s[..s.len().min(300)]
    );
    let out = run(&["diff", TRACTOR, &new, "--plot", "x.pdf"]);
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn a_study_gives_its_cases_checked_against_response() {
    let dir = tempfile::tempdir().expect("temp dir");
    let new = write(dir.path(), "stiffer.yaml", &stiffer_k2());
    let d = json_ok(&[
        "diff",
        TRACTOR,
        &new,
        "--study",
        "studies/table5.yaml",
        "--format",
        "json",
    ]);
    let cases = d["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 27);
    let outputs = d["outputs"].as_array().unwrap();
    assert_eq!(outputs.len(), 27 * 3);
    // The herringbone road is class B; the medium load sets m_s and I_s; 60 km/h; the study's
    // grid is `response`'s default (2000 points, 0.5-80 Hz).
    let row = outputs
        .iter()
        .find(|r| r["name"] == "driver_seat_vertical" && r["case"] == "herringbone/medium/60 km/h")
        .expect("the case");
    for (file, key) in [(TRACTOR, "old"), (new.as_str(), "new")] {
        let r = json_ok(&[
            "response",
            file,
            "--road",
            "iso8608:B",
            "--speed",
            "60",
            "--set",
            "m_s=17790",
            "--set",
            "I_s=231163",
            "--format",
            "json",
        ]);
        let aw = num(&r["outputs"]["driver_seat_vertical"]["weighted_rms"]);
        assert!(close(num(&row[key]), aw, 1e-9), "{key}: {row} vs {aw}");
    }
}

#[test]
fn reordered_coordinates_are_a_structural_change_but_no_equation_change() {
    let dir = tempfile::tempdir().expect("temp dir");
    let t = tractor_text();
    let order = "  - axle_1.bounce\n  - axle_2.bounce\n";
    assert!(t.contains(order));
    let new = write(
        dir.path(),
        "reordered.yaml",
        &t.replace(order, "  - axle_2.bounce\n  - axle_1.bounce\n"),
    );
    let d = json_ok(&["diff", TRACTOR, &new, "--format", "json"]);
    assert_eq!(d["structure"]["coordinates_reordered"], true);
    assert_eq!(
        d["structure"]["coordinates"]["added"].as_array().unwrap().len(),
        0
    );
    // Entries compare by coordinate name: a reordering changes none.
    assert_eq!(
        d["equations"].as_array().unwrap().len(),
        0,
        "{:#}",
        d["equations"]
    );
    assert_eq!(d["parameters"].as_array().unwrap().len(), 0);
    // The same vehicle: every mode matched, the same frequencies and a_w.
    let pairs = d["modes"].as_array().unwrap();
    assert_eq!(pairs.len(), 9);
    for p in pairs {
        assert!(num(&p["mac"]) > 1.0 - 1e-9, "{p}");
        assert!(num(&p["relative_change"]).abs() < 1e-12, "{p}");
    }
    for row in d["outputs"].as_array().unwrap() {
        assert!(num(&row["relative_change"]).abs() < 1e-9, "{row}");
    }
}

#[test]
fn a_study_that_does_not_fit_a_model_is_an_error_naming_the_side() {
    // The quarter car has m_s but no I_s, which table5's loads set.
    let out = run(&["diff", QUARTER, QUARTER, "--study", "studies/table5.yaml"]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(err.contains("I_s") && err.contains("old model"), "{err}");
    let out = run(&["diff", QUARTER, QUARTER, "--study", "no/such/study.yaml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("--study"), "{}", text(&out.stderr));
}

#[test]
fn quarter_car_body_mode_that_moves_above_another_is_paired_by_shape() {
    // A light body on a heavy wheel: the body-on-suspension mode (1.2 Hz, below the 11 Hz
    // wheel hop) becomes the upper one; the lower one is body and wheel together on the tire.
    let dir = tempfile::tempdir().expect("temp dir");
    let q = std::fs::read_to_string(Path::new(ROOT).join(QUARTER)).unwrap();
    let (ms, mu) = ("m_s: {value: 250, unit: kg", "m_u: {value: 35, unit: kg");
    assert!(q.contains(ms) && q.contains(mu));
    let edited = q
        .replace(ms, "m_s: {value: 20, unit: kg")
        .replace(mu, "m_u: {value: 2000, unit: kg");
    let new = write(dir.path(), "swapped.yaml", &edited);
    let mo = json_ok(&["modes", QUARTER, "--format", "json"]);
    let mn = json_ok(&["modes", &new, "--format", "json"]);
    let c = coords(&mo);
    let macs: Vec<Vec<f64>> = (0..2)
        .map(|i| {
            (0..2)
                .map(|j| mac_of(&mo["modes"][i], &mn["modes"][j], &c))
                .collect()
        })
        .collect();
    // The old first mode looks most like the new second one.
    assert!(macs[0][1] > 0.9 && macs[0][1] > macs[0][0], "{macs:?}");
    let d = json_ok(&["diff", QUARTER, &new, "--format", "json"]);
    let pairs = d["modes"].as_array().unwrap();
    let first = pairs.iter().find(|p| p["old_index"] == 0).expect("old mode 0");
    assert_eq!(first["new_index"], 1, "paired by index: {first}");
    assert!((num(&first["mac"]) - macs[0][1]).abs() < 1e-9, "{first}");
    assert_eq!(num(&first["new_hz"]), num(&mn["modes"][1]["undamped_hz"]));
    // The old wheel hop and the new first mode: a pair when their MAC reaches 0.5, else both
    // unmatched.
    let second = pairs.iter().find(|p| p["old_index"] == 1).expect("old mode 1");
    if macs[1][0] >= 0.5 {
        assert_eq!(second["new_index"], 0);
        assert_eq!(pairs.len(), 2);
    } else {
        assert!(
            second["new_index"].is_null() && second["mac"].is_null(),
            "{second}"
        );
        assert!(
            pairs
                .iter()
                .any(|p| p["old_index"].is_null() && p["new_index"] == 0)
        );
        assert_eq!(pairs.len(), 3);
    }
}

/// The textconv recipe of `docs/reviewing-changes.md`: with `ridegen card` as a model file's
/// git textconv, `git diff` of an edit shows the change of the card (a mode's frequency and the
/// seat's a_w), not of the YAML line; `--no-textconv` shows the YAML.
#[test]
fn card_as_git_textconv_diffs_a_model_by_its_consequences() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let q = std::fs::read_to_string(Path::new(ROOT).join(QUARTER)).unwrap();
    write(d, "model.yaml", &q);
    write(d, ".gitattributes", "*.yaml diff=ridegen\n");
    commit_all(d);
    let old = "k_s: {value: 16, unit: N/mm";
    assert!(q.contains(old));
    write(d, "model.yaml", &q.replace(old, "k_s: {value: 20, unit: N/mm"));
    let textconv = format!("diff.ridegen.textconv={} card", env!("CARGO_BIN_EXE_ridegen"));
    let diff = |extra: &[&str]| {
        let out = Command::new("git")
            .args(["-c", &textconv, "diff", "--no-color", "-U0"])
            .args(extra)
            .arg("model.yaml")
            .current_dir(d)
            .output()
            .expect("git runs");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let by_card = diff(&[]);
    let changed: Vec<&str> = by_card
        .lines()
        .filter(|l| {
            (l.starts_with('-') || l.starts_with('+')) && !l.starts_with("---") && !l.starts_with("+++")
        })
        .collect();
    // The body mode and the body's a_w moved; the YAML line itself is not in the diff.
    assert!(changed.iter().any(|l| l.contains("body.bounce")), "{by_card}");
    assert!(changed.iter().any(|l| l.contains("body_vertical")), "{by_card}");
    assert!(!by_card.contains("k_s:"), "{by_card}");
    let by_yaml = diff(&["--no-textconv"]);
    assert!(by_yaml.contains("+  k_s: {value: 20, unit: N/mm"), "{by_yaml}");
}
