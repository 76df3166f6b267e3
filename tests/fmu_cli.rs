//! `ridegen fmu` (the archive, its modelDescription.xml, the errors) and
//! `ridegen simulate --road-input` (a given road input: a closed-form check and located
//! errors). The FMU's numbers are checked in `fmu/tests/entry_points.rs` and, through fmpy, by
//! `fmu/tests/check_fmu.py` in CI.

use ridegen_fmu::description::{instantiation_token, start_values};
use ridegen_model_spec::derive::derive;
use ridegen_model_spec::spec::load_file;
use serde_json::Value;
use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const TRACTOR: &str = "models/tractor_semitrailer.yaml";
const QUARTER: &str = "models/quarter_car.yaml";

fn ridegen(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_ridegen"));
    c.args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("RIDEGEN_FMU_LIBRARY");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("the ridegen binary runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A stand-in for the library: the archive test needs only its bytes and the exported name.
fn fake_library(dir: &Path) -> PathBuf {
    let p = dir.join("libridegen_fmu.so");
    std::fs::write(
        &p,
        b"\x7fELF stand-in exporting fmi3InstantiateCoSimulation and more",
    )
    .unwrap();
    p
}

fn archive(path: &Path) -> HashMap<String, Vec<u8>> {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    (0..zip.len())
        .map(|i| {
            let mut f = zip.by_index(i).unwrap();
            let mut bytes = Vec::new();
            f.read_to_end(&mut bytes).unwrap();
            (f.name().unwrap().to_string(), bytes)
        })
        .collect()
}

/// The archive holds exactly the description, the model file byte for byte, the start values
/// and the library; the description is well-formed XML naming every parameter (tunable, with
/// its start value — `--set` applied — and a defined unit), every contact's two inputs and
/// every output; the token is the resources' hash.
#[test]
fn fmu_writes_the_archive_and_a_complete_model_description() {
    let dir = tempfile::tempdir().unwrap();
    let lib = fake_library(dir.path());
    let out = dir.path().join("tractor.fmu");
    let o = ridegen(
        &[
            "fmu",
            TRACTOR,
            "--out",
            out.to_str().unwrap(),
            "--binary",
            lib.to_str().unwrap(),
            "--set",
            "k_1=400N/mm",
            "--format",
            "json",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let summary: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["fmi_version"], "3.0");
    assert_eq!(summary["model_identifier"], "tractor_semitrailer");
    assert_eq!(summary["parameters"]["k_1"], 400_000.0);

    let model = load_file(&Path::new(env!("CARGO_MANIFEST_DIR")).join(TRACTOR)).unwrap();
    let d = derive(&model).unwrap();
    let mut params = model.default_parameters();
    params.apply("k_1=400N/mm").unwrap();

    let files = archive(&out);
    let mut names: Vec<&str> = files.keys().map(String::as_str).collect();
    names.sort();
    assert_eq!(
        names,
        [
            "binaries/x86_64-linux/tractor_semitrailer.so",
            "modelDescription.xml",
            "resources/model.yaml",
            "resources/start-values.txt"
        ]
    );
    let yaml = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(TRACTOR)).unwrap();
    assert_eq!(files["resources/model.yaml"], yaml);
    assert_eq!(
        files["binaries/x86_64-linux/tractor_semitrailer.so"],
        std::fs::read(&lib).unwrap()
    );
    let starts = text(&files["resources/start-values.txt"]);
    assert_eq!(starts, start_values(&params));
    assert!(starts.contains("k_1=400000.0\n"), "{starts}");

    let xml = text(&files["modelDescription.xml"]);
    let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "fmiModelDescription");
    assert_eq!(root.attribute("fmiVersion"), Some("3.0"));
    assert_eq!(
        root.attribute("instantiationToken"),
        Some(instantiation_token(&yaml, starts.as_bytes()).as_str())
    );
    let cs = root.children().find(|n| n.has_tag_name("CoSimulation")).unwrap();
    assert_eq!(cs.attribute("modelIdentifier"), Some("tractor_semitrailer"));
    let units: Vec<&str> = root
        .descendants()
        .filter(|n| n.has_tag_name("Unit"))
        .filter_map(|n| n.attribute("name"))
        .collect();
    let vars: Vec<roxmltree::Node> = root.descendants().filter(|n| n.has_tag_name("Float64")).collect();
    let by_name: HashMap<&str, roxmltree::Node> =
        vars.iter().map(|n| (n.attribute("name").unwrap(), *n)).collect();
    assert_eq!(by_name.len(), vars.len(), "unique names");
    let mut vrs: Vec<u32> = vars
        .iter()
        .map(|n| n.attribute("valueReference").unwrap().parse().unwrap())
        .collect();
    vrs.sort();
    vrs.dedup();
    assert_eq!(vrs.len(), vars.len(), "unique value references");
    for v in &vars {
        if let Some(u) = v.attribute("unit") {
            assert!(
                units.contains(&u),
                "unit {u} of {:?} is defined",
                v.attribute("name")
            );
        }
    }
    for p in &model.parameters {
        let v = by_name
            .get(p.name.as_str())
            .unwrap_or_else(|| panic!("parameter {}", p.name));
        assert_eq!(v.attribute("causality"), Some("parameter"));
        assert_eq!(v.attribute("variability"), Some("tunable"));
        let start: f64 = v.attribute("start").unwrap().parse().unwrap();
        assert_eq!(start, params.get(&p.name).unwrap(), "{}", p.name);
        assert!(!v.attribute("description").unwrap_or("").is_empty());
        if p.dimension != ridegen_model_spec::units::Dimension::NONE {
            assert!(v.attribute("unit").is_some(), "{} has a unit", p.name);
        }
    }
    assert_eq!(by_name["m_t"].attribute("unit"), Some("kg"));
    assert_eq!(by_name["k_1"].attribute("unit"), Some("N/m"));
    for c in &d.inputs {
        for (name, unit) in [(format!("r_{}", c.name), "m"), (format!("rd_{}", c.name), "m/s")] {
            let v = by_name
                .get(name.as_str())
                .unwrap_or_else(|| panic!("input {name}"));
            assert_eq!(v.attribute("causality"), Some("input"));
            assert_eq!(v.attribute("unit"), Some(unit));
            assert_eq!(v.attribute("start"), Some("0.0"));
        }
    }
    let structure: Vec<&str> = root
        .descendants()
        .filter(|n| n.has_tag_name("Output"))
        .map(|n| n.attribute("valueReference").unwrap())
        .collect();
    assert_eq!(structure.len(), d.outputs.len());
    for o in &d.outputs {
        let v = by_name
            .get(o.name.as_str())
            .unwrap_or_else(|| panic!("output {}", o.name));
        assert_eq!(v.attribute("causality"), Some("output"));
        assert_eq!(v.attribute("unit"), Some(o.unit));
        assert!(structure.contains(&v.attribute("valueReference").unwrap()));
    }
    assert_eq!(
        vars.len(),
        1 + model.parameters.len() + 2 * d.inputs.len() + d.outputs.len()
    );
}

/// An angular output keeps its radians in the description (a roll acceleration was declared
/// `s^-2`): the 3-D tractor's `tractor_roll` is `rad/s^2`, whose unit definition has `rad="1"`
/// and `s="-2"`.
#[test]
fn angular_outputs_are_declared_in_radians() {
    let dir = tempfile::tempdir().unwrap();
    let lib = fake_library(dir.path());
    let out = dir.path().join("t3.fmu");
    let o = ridegen(
        &[
            "fmu",
            "models/tractor_semitrailer_3d.yaml",
            "--out",
            out.to_str().unwrap(),
            "--binary",
            lib.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let xml = text(&archive(&out)["modelDescription.xml"]);
    let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
    let roll = doc
        .descendants()
        .find(|n| n.has_tag_name("Float64") && n.attribute("name") == Some("tractor_roll"))
        .expect("tractor_roll");
    assert_eq!(roll.attribute("unit"), Some("rad/s^2"));
    let unit = doc
        .descendants()
        .find(|n| n.has_tag_name("Unit") && n.attribute("name") == Some("rad/s^2"))
        .expect("rad/s^2 defined");
    let base = unit
        .children()
        .find(|n| n.has_tag_name("BaseUnit"))
        .expect("BaseUnit");
    assert_eq!(
        (base.attribute("rad"), base.attribute("s"), base.attribute("m")),
        (Some("1"), Some("-2"), None)
    );
}

/// The errors: no library (beside the binary, by --binary, by the environment variable), a
/// file that is not the library, a bad --set, a wrong extension — each names the fix, with
/// --format json the documented error object, and no FMU is written.
#[test]
fn fmu_errors_name_the_fix_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("q.fmu");
    let o_str = out.to_str().unwrap();
    let missing = dir.path().join("nowhere.so");
    let foreign = dir.path().join("foreign.so");
    std::fs::write(&foreign, b"not a library").unwrap();
    let lib = fake_library(dir.path());
    // (extra arguments, environment, what the message must contain)
    type Case<'a> = (Vec<&'a str>, Vec<(&'a str, &'a str)>, &'a str);
    let cases: Vec<Case> = vec![
        (
            vec!["--binary", missing.to_str().unwrap()],
            vec![],
            "cargo build --release -p ridegen-fmu",
        ),
        (
            vec![],
            vec![("RIDEGEN_FMU_LIBRARY", missing.to_str().unwrap())],
            "$RIDEGEN_FMU_LIBRARY",
        ),
        (
            vec!["--binary", foreign.to_str().unwrap()],
            vec![],
            "not the ridegen FMU library",
        ),
        (
            vec!["--binary", lib.to_str().unwrap(), "--set", "m_s=heavy"],
            vec![],
            "--set m_s=heavy",
        ),
        (
            vec!["--binary", lib.to_str().unwrap(), "--set", "m_q=1"],
            vec![],
            "unknown parameter",
        ),
        (
            vec!["--binary", lib.to_str().unwrap(), "--step", "0"],
            vec![],
            "--step",
        ),
    ];
    for (extra, env, needle) in cases {
        let mut args = vec!["fmu", QUARTER, "--out", o_str];
        args.extend(&extra);
        let o = ridegen(&args, &env);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert!(text(&o.stderr).contains(needle), "{args:?}: {}", text(&o.stderr));
        assert!(!out.exists(), "{args:?} wrote the FMU");
        args.extend(["--format", "json"]);
        let o = ridegen(&args, &env);
        let v: Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{args:?}: {e}"));
        assert_eq!(v["ok"], false);
        let msg = v["diagnostics"][0]["message"].as_str().unwrap();
        assert!(msg.contains(needle), "{msg}");
        assert_eq!(v["diagnostics"][0]["file"], QUARTER);
    }
    let o = ridegen(
        &[
            "fmu",
            QUARTER,
            "--out",
            dir.path().join("q.zip").to_str().unwrap(),
            "--binary",
            lib.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains(".fmu"));
}

fn write_input(dir: &Path, name: &str, rows: &[String]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, rows.join("\n") + "\n").unwrap();
    p
}

/// A road that steps up by 10 mm at t = 0 under the quarter car at rest: at the first sample
/// only the tire feels it (dynamic tire force k_t · 10 mm = 1600 N, the wheel accelerates by
/// k_t r / m_u, the body not at all, no suspension travel); 4 s later everything has decayed.
#[test]
fn simulate_on_a_given_road_input_matches_the_closed_form_start() {
    let dir = tempfile::tempdir().unwrap();
    let (rate, n) = (500.0, 2000);
    let mut rows = vec!["time_s,r_road_m,rd_road_m_per_s".to_string()];
    for i in 0..n {
        rows.push(format!("{},0.01,0", i as f64 / rate));
    }
    let input = write_input(dir.path(), "step.csv", &rows);
    let out = dir.path().join("sim.csv");
    let o = ridegen(
        &[
            "simulate",
            QUARTER,
            "--road-input",
            input.to_str().unwrap(),
            "--rate",
            "500",
            "--out",
            out.to_str().unwrap(),
            "--format",
            "json",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["samples"], n);
    assert_eq!(v["duration_s"], 4.0);
    let csv = std::fs::read_to_string(&out).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), n);
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{name} in {header:?}"))
    };
    let (r, body, travel, tire) = (
        col("r_road_m"),
        col("body_vertical_m_s2"),
        col("suspension_travel_m"),
        col("tire_force_N"),
    );
    assert!(rows.iter().all(|x| x[r] == 0.01));
    let (k_t, m_u) = (160e3, 35.0);
    assert!(
        (rows[0][tire].abs() - k_t * 0.01).abs() <= 1e-9 * k_t * 0.01,
        "{}",
        rows[0][tire]
    );
    assert_eq!(rows[0][body], 0.0);
    assert_eq!(rows[0][travel], 0.0);
    // The wheel's acceleration is not an output; the body's after one step is positive (the
    // wheel pushes it up through the suspension) and small against the wheel's k_t r / m_u.
    assert!(
        rows[1][body] > 0.0 && rows[1][body] < k_t * 0.01 / m_u,
        "{}",
        rows[1][body]
    );
    let last = &rows[n - 1];
    assert!(last[tire].abs() < 1e-2 * k_t * 0.01, "{}", last[tire]);
    assert!(last[travel].abs() < 1e-5, "{}", last[travel]);
}

/// Bad road input files: each error is located (file, line, column = the field's number, the
/// column's name as the path, a hint), in text and in the JSON error object; conflicting flags
/// are usage errors.
#[test]
fn road_input_errors_are_located() {
    let dir = tempfile::tempdir().unwrap();
    let good = [
        "time_s,r_road_m,rd_road_m_per_s",
        "0,0,0",
        "0.002,0.001,0.5",
        "0.004,0.002,0.5",
    ];
    let edit = |line: usize, text: &str| {
        let mut rows: Vec<String> = good.iter().map(|s| s.to_string()).collect();
        rows[line] = text.to_string();
        rows
    };
    let cases: Vec<(Vec<String>, u64, u64, &str, &str)> = vec![
        (
            edit(0, "time_s,r_raod_m,rd_road_m_per_s"),
            1,
            2,
            "r_raod_m",
            "did you mean 'r_road_m'?",
        ),
        (
            edit(0, "time_s,r_road_m"),
            1,
            0,
            "rd_road_m_per_s",
            "add a column 'rd_road_m_per_s'",
        ),
        (edit(0, "time_s,r_road_m,r_road_m"), 1, 3, "r_road_m", ""),
        (
            edit(2, "0.002,abc,0.5"),
            3,
            2,
            "r_road_m",
            "values are numbers in SI",
        ),
        (
            edit(3, "0.004,0.002,inf"),
            4,
            3,
            "rd_road_m_per_s",
            "values are numbers in SI",
        ),
        (
            edit(3, "0.005,0.002,0.5"),
            4,
            1,
            "time_s",
            "give the file's sampling rate as --rate",
        ),
    ];
    for (k, (rows, line, column, path, hint)) in cases.into_iter().enumerate() {
        let file = write_input(dir.path(), &format!("bad{k}.csv"), &rows);
        let f = file.to_str().unwrap();
        let o = ridegen(&["simulate", QUARTER, "--road-input", f, "--rate", "500"], &[]);
        assert_eq!(o.status.code(), Some(1), "{rows:?}");
        let err = text(&o.stderr);
        assert!(err.contains(&format!("{f}:{line}:{column}")), "{rows:?}: {err}");
        assert!(err.contains(hint), "{rows:?}: {err}");
        let o = ridegen(
            &[
                "simulate",
                QUARTER,
                "--road-input",
                f,
                "--rate",
                "500",
                "--format",
                "json",
            ],
            &[],
        );
        let v: Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["ok"], false);
        let d = &v["diagnostics"][0];
        assert_eq!(
            (d["file"].as_str(), d["line"].as_u64(), d["column"].as_u64()),
            (Some(f), Some(line), Some(column))
        );
        assert_eq!(d["path"], path);
        assert_eq!(d["severity"], "error");
    }
    let only_header = write_input(dir.path(), "empty.csv", &[good[0].to_string()]);
    let o = ridegen(
        &[
            "simulate",
            QUARTER,
            "--road-input",
            only_header.to_str().unwrap(),
            "--rate",
            "500",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("no samples"));
    let o = ridegen(
        &[
            "simulate",
            QUARTER,
            "--road-input",
            "nowhere.csv",
            "--rate",
            "500",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("nowhere.csv"));
    let file = write_input(dir.path(), "ok.csv", &good.map(String::from));
    let o = ridegen(
        &[
            "simulate",
            QUARTER,
            "--road-input",
            file.to_str().unwrap(),
            "--rate",
            "500",
            "--road",
            "iso8608:B",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    let o = ridegen(
        &[
            "simulate",
            QUARTER,
            "--rate",
            "500",
            "--speed",
            "60",
            "--duration",
            "1",
        ],
        &[],
    );
    assert_eq!(
        o.status.code(),
        Some(2),
        "--road is required without --road-input"
    );
}
