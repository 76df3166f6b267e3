//! One validation of "a model at a parameter set", from every interface (the issue "Every
//! model in every analysis, from every interface"): a value `--set` refuses is refused by a
//! study's load with the same message body, located at the load's `set:`; and the inertia
//! tensor is checked at the set values, not only at the file's. (Python's `load(set=)` is in
//! `python/tests/test_errors.py`, the FMU's `fmi3SetFloat64` in `fmu/tests/entry_points.rs`.)

use ridegen_analysis::front::{ModelFile, Override, Refusal};
use ridegen_analysis::study::{StudyError, load_study};
use ridegen_model_spec::validate::file_values;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::Arc;

const TRACTOR: &str = "models/tractor_semitrailer.yaml";

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn ridegen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridegen"))
        .args(args)
        .current_dir(root())
        .stdin(Stdio::null())
        .output()
        .expect("the ridegen binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ridegen-front-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The validation's message body for `name = value` on `model`: the message at the file's
/// values (no origin), which every interface must carry after its own origin.
fn body(model: &Path, name: &str, value: f64) -> String {
    let file = ModelFile::open(model).unwrap_or_else(|e| panic!("{e}"));
    let mut params = file.model().default_parameters();
    params.set(name, value).unwrap();
    let found = file.derivation().validate(&params, &file_values);
    assert!(!found.is_empty(), "{name} = {value} must be refused");
    found[0].message.clone()
}

/// `ridegen check MODEL --set SET --format json`: exit status 1 and the documented JSON error
/// object; its first diagnostic.
fn refused_by_set(model: &str, set: &str) -> serde_json::Value {
    let out = ridegen(&["check", model, "--set", set, "--format", "json"]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("a JSON error object");
    assert_eq!(doc["ok"], false);
    doc["diagnostics"][0].clone()
}

/// A study of one load `bad` setting `name: value` on `model`.
fn study_with_load(dir: &Path, model: &Path, name: &str, value: &str) -> (PathBuf, usize) {
    let text = format!(
        "study: front\nmodel: {}\noutputs:\n  driver_seat_vertical: {{weighting: Wk}}\nspeeds_kmh: [40]\nroads:\n  b: {{road: \"iso8608:B\"}}\nloads:\n  nominal: {{set: {{}}}}\n  bad: {{set: {{{name}: \"{value}\"}}}}\n",
        model.display()
    );
    let path = dir.join("study.yaml");
    std::fs::write(&path, &text).unwrap();
    let line = text.lines().position(|l| l.contains("  bad:")).unwrap() + 1;
    (path, line)
}

/// A 1e200 N/m spring: `--set` refuses it at the parameter's declaration naming the matrix
/// entry; a study load with the same value is refused with the same body, at its `set:`.
#[test]
fn a_value_set_refuses_is_refused_by_a_study_load_with_the_same_body() {
    let model = root().join(TRACTOR);
    let body = body(&model, "k_1", 1e200);
    assert!(
        body.contains("K[1, 1]") && body.contains("k_1 = 1e200 N/m"),
        "{body}"
    );

    let d = refused_by_set(TRACTOR, "k_1=1e200");
    let message = d["message"].as_str().unwrap();
    assert_eq!(message, format!("with --set k_1=1e200: {body}"));
    assert_eq!(d["path"], "parameters.k_1");
    assert!(d["line"].as_u64().is_some() && d["hint"].is_string(), "{d}");

    let dir = scratch("k1");
    let (study, line) = study_with_load(&dir, &model, "k_1", "1e200");
    let Err(StudyError::Invalid(diags)) = load_study(&study) else {
        panic!("the load must be refused");
    };
    let e = diags
        .items
        .iter()
        .find(|x| x.message.contains(&body))
        .unwrap_or_else(|| panic!("no diagnostic with the body:\n{diags}"));
    assert!(e.message.starts_with("with load 'bad': "), "{}", e.message);
    assert_eq!((e.pos.line, e.path.as_str()), (line as u64, "loads.bad.set"));
    assert!(
        e.message.contains("parameters.k_1"),
        "the model's place: {}",
        e.message
    );

    // The command line's `study` reports the same, located in the study file.
    let out = ridegen(&[
        "study",
        study.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&body) && err.contains(&format!("study.yaml:{line}:")),
        "{err}"
    );
}

/// The rigid truck with a product of inertia on its cab (0 in the file, so the file loads).
fn truck_with_inertia_xy(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("models/rigid_truck_cab_3d.yaml")).unwrap();
    let text = text
        .replacen(
            "\nbodies:\n",
            "\n  Ixy_cab: {value: 0, unit: kg*m^2, source: test}\nbodies:\n",
            1,
        )
        .replacen(
            "    roll_inertia: Ix_cab\n",
            "    roll_inertia: Ix_cab\n    inertia_xy: Ixy_cab\n",
            1,
        );
    assert!(text.contains("inertia_xy: Ixy_cab"));
    let path = dir.join("truck_xy.yaml");
    std::fs::write(&path, text).unwrap();
    path
}

/// `I_xy² ≥ I_x I_y` (here 900² > 929 · 724) makes M indefinite: the loader refuses it in the
/// file, and now `--set`, a study load and the front door refuse it at the set values with the
/// same body, naming the parameter.
#[test]
fn the_inertia_tensor_is_checked_at_the_set_values() {
    let dir = scratch("inertia");
    let model = truck_with_inertia_xy(&dir);
    let model_str = model.to_str().unwrap();
    assert_eq!(
        ridegen(&["check", model_str]).status.code(),
        Some(0),
        "the file's values are fine"
    );
    let body = body(&model, "Ixy_cab", 900.0);
    assert!(
        body.contains("inertia tensor is not positive definite") && body.contains("Ixy_cab = 900"),
        "{body}"
    );

    let d = refused_by_set(model_str, "Ixy_cab=900");
    assert_eq!(
        d["message"].as_str().unwrap(),
        format!("with --set Ixy_cab=900: {body}")
    );
    assert_eq!(d["path"], "bodies.cab.inertia_xy");

    let (study, line) = study_with_load(&dir, &model, "Ixy_cab", "900");
    let Err(StudyError::Invalid(diags)) = load_study(&study) else {
        panic!("the load must be refused");
    };
    let e = diags
        .items
        .iter()
        .find(|x| x.message.contains(&body))
        .unwrap_or_else(|| panic!("{diags}"));
    assert_eq!(e.pos.line, line as u64);

    // The front door: typed overrides, the origin as the caller words it.
    let file = Arc::new(ModelFile::open(&model).unwrap());
    let Err(Refusal::Invalid(diags)) = file.at(&[Override::si("Ixy_cab", 900.0, "my tool's Ixy_cab")]) else {
        panic!("refused");
    };
    assert_eq!(diags.items[0].message, format!("with my tool's Ixy_cab: {body}"));
    assert!(file.at(&[Override::text("Ixy_cab", "800 kg*m^2", "x")]).is_ok());
}

/// A negative mass through `--set`: located at the mass it makes negative, the same body as
/// the file's own negative mass gives.
#[test]
fn a_positivity_refusal_is_located_and_names_its_origin() {
    let d = refused_by_set(TRACTOR, "m_s=-1");
    let message = d["message"].as_str().unwrap();
    assert!(
        message.starts_with("with --set m_s=-1: mass must be positive, but 'm_s' is -1"),
        "{message}"
    );
    assert!(d["path"].as_str().unwrap().starts_with("bodies."), "{d}");
}
