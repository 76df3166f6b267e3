//! The derivation checked against things it does not compute itself: closed-form frequencies,
//! hand derivations, statics of rigid bodies, and an independent assembly of the full-coordinate
//! mass and stiffness matrices projected through the constraint Jacobian.
//!
//! Conventions are those of docs/model-format.md: x forward, z up, pitch nose-up positive; a
//! body point at station `x_p` moves vertically by `z + (x_p - x_g) θ` and fore-aft by
//! `x - (z_p - z_g) θ`.

use nalgebra::{DMatrix, DVector};
use ridegen_analysis::interpreted::InterpretedModel;
use ridegen_model_spec::derive::{Derivation, SymMatrix, derive};
use ridegen_model_spec::spec::{
    Anchor, Body, ForeAft, JointKind, JointRoll, Model, Motion, ParameterSet, load, load_file,
};
use ridegen_model_spec::symbolic::Expr;
use std::collections::HashMap;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

fn model_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name)
}

fn model_text(name: &str) -> String {
    std::fs::read_to_string(model_path(name)).expect("bundled model is readable")
}

fn load_bundled(name: &str) -> Model {
    load_file(&model_path(name)).unwrap_or_else(|e| panic!("{name} must load:\n{e}"))
}

fn load_text(text: &str, file: &str) -> Model {
    load(text, file).unwrap_or_else(|e| panic!("{file} must load:\n{e}"))
}

fn derive_ok(model: &Model) -> Derivation {
    derive(model).unwrap_or_else(|d| panic!("{} must derive:\n{d}", model.name))
}

/// Every `models/*.yaml`, sorted by file name. At least the three documented ones.
fn bundled_models() -> Vec<String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("models/ exists")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".yaml"))
        .collect();
    names.sort();
    for expected in [
        "quarter_car.yaml",
        "tractor_semitrailer.yaml",
        "tractor_suspended_cab.yaml",
    ] {
        assert!(
            names.iter().any(|n| n == expected),
            "models/{expected} is missing"
        );
    }
    names
}

fn eval(e: &Expr, p: &ParameterSet) -> f64 {
    e.eval(&|s| p.lookup(s))
        .unwrap_or_else(|err| panic!("cannot evaluate {e}: {err}"))
}

fn param(p: &ParameterSet, name: &str) -> f64 {
    p.get(name)
        .unwrap_or_else(|| panic!("parameter {name} is not in the set"))
}

fn dmatrix(m: &SymMatrix, p: &ParameterSet) -> DMatrix<f64> {
    let v = m.eval(p).expect("matrix evaluates");
    DMatrix::from_row_slice(m.rows, m.cols, &v)
}

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs())
}

/// `max |a - b| <= tol * max(|a|, |b|)` over the whole matrix (a scale-aware comparison: the
/// entries of M span kg to kg·m², so the tolerance refers to the largest entry).
fn assert_matrix_close(what: &str, a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64) {
    assert_eq!(a.shape(), b.shape(), "{what}: shapes differ");
    let scale = a.amax().max(b.amax());
    let diff = (a - b).amax();
    assert!(
        diff <= tol * scale,
        "{what}: max |difference| {diff:e} exceeds {tol:e} of the largest entry {scale:e}\nleft = {a:.6}\nright = {b:.6}"
    );
}

/// A deterministic pseudo-random generator (Knuth's MMIX LCG), uniform in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn next_u64(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        self.0
    }
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Every parameter multiplied by an independent factor in [0.7, 1.3].
fn perturbed(model: &Model, rng: &mut Lcg) -> ParameterSet {
    let mut p = model.default_parameters();
    let names: Vec<String> = p.names().to_vec();
    for n in names {
        let v = param(&p, &n) * (1.0 + 0.3 * (2.0 * rng.uniform() - 1.0));
        p.set(&n, v).expect("known parameter");
    }
    p
}

fn undamped_hz(d: &Derivation, p: &ParameterSet) -> Vec<f64> {
    let im = InterpretedModel::new(d, p).expect("evaluates");
    im.modes()
        .expect("modal analysis")
        .iter()
        .map(|m| m.undamped_hz)
        .collect()
}

/// Replaces exactly one occurrence of `from` (panics if there are none or several, so that a
/// silent no-op edit cannot make a test vacuous).
fn replace_once(text: &str, from: &str, to: &str) -> String {
    assert_eq!(
        text.matches(from).count(),
        1,
        "expected exactly one '{from}' in the model text"
    );
    text.replacen(from, to, 1)
}

/// Replaces the block `coordinates:` + `  - name` lines by the given list.
fn with_coordinates(text: &str, coordinates: &[&str]) -> String {
    let start = text.find("\ncoordinates:\n").expect("a coordinates block") + 1;
    let mut end = start + "coordinates:\n".len();
    while text[end..].starts_with("  - ") {
        end += text[end..].find('\n').expect("line end") + 1;
    }
    let mut block = String::from("coordinates:\n");
    for c in coordinates {
        block.push_str(&format!("  - {c}\n"));
    }
    format!("{}{}{}", &text[..start], block, &text[end..])
}

/// Drops the `coordinates:` block, so the derivation chooses the coordinates.
fn without_coordinates(text: &str) -> String {
    let listed = with_coordinates(text, &[]);
    replace_once(&listed, "\ncoordinates:\n", "\n")
}

fn declared_coordinates(text: &str) -> Vec<String> {
    let start = text.find("\ncoordinates:\n").expect("a coordinates block") + "\ncoordinates:\n".len();
    text[start..]
        .lines()
        .take_while(|l| l.starts_with("  - "))
        .map(|l| l["  - ".len()..].trim().to_string())
        .collect()
}

// ---------------------------------------------------------------------------------------------
// 1. Quarter car: closed-form frequencies and the exact matrices
// ---------------------------------------------------------------------------------------------

/// det(K − ω² M) = 0 for M = diag(m_s, m_u), K = [[k_s, −k_s], [−k_s, k_s + k_t]]:
/// m_s m_u ω⁴ − (k_s m_u + (k_s + k_t) m_s) ω² + k_s k_t = 0, so
/// ω² = (b ∓ √(b² − 4 a c)) / (2 a) with a = m_s m_u, b = k_s m_u + (k_s + k_t) m_s,
/// c = k_s k_t. The smaller root is written as 2c / (b + √…) to avoid cancellation.
fn quarter_car_closed_form_hz(m_s: f64, m_u: f64, k_s: f64, k_t: f64) -> [f64; 2] {
    let a = m_s * m_u;
    let b = k_s * m_u + (k_s + k_t) * m_s;
    let c = k_s * k_t;
    let root = (b * b - 4.0 * a * c).sqrt();
    let low = 2.0 * c / (b + root);
    let high = (b + root) / (2.0 * a);
    [low.sqrt() / (2.0 * PI), high.sqrt() / (2.0 * PI)]
}

#[test]
fn quarter_car_frequencies_match_the_closed_form() {
    let model = load_bundled("quarter_car.yaml");
    let d = derive_ok(&model);
    let defaults = model.default_parameters();
    // The file's values, converted to SI by hand: 250 kg, 35 kg, 16 N/mm, 160 kN/m.
    assert_eq!(param(&defaults, "m_s"), 250.0);
    assert_eq!(param(&defaults, "m_u"), 35.0);
    assert!(rel_close(param(&defaults, "k_s"), 16_000.0, 1e-15));
    assert!(rel_close(param(&defaults, "k_t"), 160_000.0, 1e-15));

    let mut sets = vec![defaults.clone()];
    for (m_s, m_u, k_s, k_t) in [
        (400.0, 50.0, 25_000.0, 200_000.0),
        (180.0, 20.0, 9_000.0, 300_000.0),
        // A heavy wheel and a soft tire: the two modes are strongly coupled.
        (300.0, 150.0, 40_000.0, 60_000.0),
    ] {
        let mut p = defaults.clone();
        p.set("m_s", m_s).unwrap();
        p.set("m_u", m_u).unwrap();
        p.set("k_s", k_s).unwrap();
        p.set("k_t", k_t).unwrap();
        sets.push(p);
    }
    for p in &sets {
        let expected =
            quarter_car_closed_form_hz(param(p, "m_s"), param(p, "m_u"), param(p, "k_s"), param(p, "k_t"));
        let got = undamped_hz(&d, p);
        assert_eq!(got.len(), 2);
        for (g, e) in got.iter().zip(expected) {
            assert!(
                rel_close(*g, e, 1e-10),
                "quarter car: {g} Hz vs closed form {e} Hz"
            );
        }
    }
    // The bundled values give the documented body frequency "near 1.2 Hz".
    let f = undamped_hz(&d, &defaults);
    assert!((1.1..1.3).contains(&f[0]), "body mode {} Hz", f[0]);
}

#[test]
fn quarter_car_matrices_are_the_textbook_ones() {
    let model = load_bundled("quarter_car.yaml");
    let d = derive_ok(&model);
    let names: Vec<&str> = d.coordinates.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["body.bounce", "wheel.bounce"]);
    let inputs: Vec<&str> = d.inputs.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(inputs, ["road"]);
    let text = |m: &SymMatrix| -> Vec<String> { m.entries.iter().map(Expr::to_text).collect() };
    assert_eq!(text(&d.mass), ["m_s", "0", "0", "m_u"]);
    assert_eq!(text(&d.stiffness), ["k_s", "-k_s", "-k_s", "k_s + k_t"]);
    assert_eq!(text(&d.damping), ["c_s", "-c_s", "-c_s", "c_s + c_t"]);
    assert_eq!((d.input_stiffness.rows, d.input_stiffness.cols), (2, 1));
    assert_eq!(text(&d.input_stiffness), ["0", "k_t"]);
    assert_eq!(text(&d.input_damping), ["0", "c_t"]);
}

// ---------------------------------------------------------------------------------------------
// 2. Symmetry and definiteness of every bundled model
// ---------------------------------------------------------------------------------------------

fn min_eigenvalue_ratio(k: &DMatrix<f64>) -> f64 {
    let eig = k.clone().symmetric_eigen().eigenvalues;
    let max = eig.amax();
    eig.min() / max
}

#[test]
fn every_bundled_model_is_symmetric_with_positive_definite_mass() {
    let mut rng = Lcg(0x5eed_1234);
    for name in bundled_models() {
        let model = load_bundled(&name);
        let d = derive_ok(&model);
        assert!(d.mass.is_symmetric(), "{name}: M is not exactly symmetric");
        assert!(d.damping.is_symmetric(), "{name}: C is not exactly symmetric");
        assert!(d.stiffness.is_symmetric(), "{name}: K is not exactly symmetric");
        let mut sets = vec![model.default_parameters()];
        sets.extend((0..5).map(|_| perturbed(&model, &mut rng)));
        for p in &sets {
            let m = dmatrix(&d.mass, p);
            assert!(
                m.clone().cholesky().is_some(),
                "{name}: M is not positive definite"
            );
            let k = dmatrix(&d.stiffness, p);
            // V = ½ Σ k Δ² ≥ 0 for positive rates, so K is positive semi-definite; none of
            // the bundled models keeps a free coordinate, so K must even be definite.
            let ratio = min_eigenvalue_ratio(&k);
            assert!(
                ratio > 1e-12,
                "{name}: K is not positive definite (λmin/λmax = {ratio:e})"
            );
            let c = dmatrix(&d.damping, p);
            assert!(
                min_eigenvalue_ratio(&c) > -1e-12,
                "{name}: C is not positive semi-definite"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 3. Static equilibrium: force and moment balance of rigid bodies
// ---------------------------------------------------------------------------------------------

/// A weight `g m` acting at station `x`.
struct Weight {
    body: Option<usize>,
    x: f64,
    y: f64,
    w: f64,
}

/// The weights of all bodies and axles, from the model's fields (not from the derivation).
fn weights(model: &Model, p: &ParameterSet) -> Vec<Weight> {
    let g = param(p, "g");
    let mut out: Vec<Weight> = model
        .bodies
        .iter()
        .enumerate()
        .map(|(i, b)| Weight {
            body: Some(i),
            x: eval(&b.cg_x.expr, p),
            y: eval(&b.cg_y.expr, p),
            w: g * eval(&b.mass.expr, p),
        })
        .collect();
    out.extend(model.axles.iter().map(|a| Weight {
        body: Some(a.body),
        x: eval(&a.x.expr, p),
        y: eval(&a.y.expr, p),
        w: g * eval(&a.mass.expr, p),
    }));
    out
}

/// (parent body, station, static load, lateral position) of every tire, from
/// `static_equilibrium`; the lateral position from the axle's fields (a beam axle's left wheel
/// at `y + track/2`, its right at `y − track/2`).
fn contact_loads(d: &Derivation, p: &ParameterSet) -> Vec<(usize, f64, f64, f64)> {
    let im = InterpretedModel::new(d, p).expect("evaluates");
    let eq = im.static_equilibrium().expect("static equilibrium");
    let wheels: usize = d.model.axles.iter().map(|a| if a.rolls() { 2 } else { 1 }).sum();
    assert_eq!(eq.contact_loads.len(), wheels);
    eq.contact_loads
        .iter()
        .map(|(name, load)| {
            let (axle, side) = d
                .model
                .axles
                .iter()
                .find_map(|a| a.wheels.iter().position(|w| w.contact == *name).map(|w| (a, w)))
                .unwrap_or_else(|| panic!("contact {name} belongs to no axle"));
            let y = eval(&axle.y.expr, p)
                + axle.beam.as_ref().map_or(0.0, |b| {
                    let half = eval(&b.track.expr, p) / 2.0;
                    if side == 0 { half } else { -half }
                });
            (axle.body, eval(&axle.x.expr, p), *load, y)
        })
        .collect()
}

/// Total mass by parameter name, as a reader of each YAML file adds it up.
fn hand_total_mass(file: &str, p: &ParameterSet) -> f64 {
    let names: &[&str] = match file {
        "quarter_car.yaml" => &["m_s", "m_u"],
        "tractor_semitrailer.yaml"
        | "tractor_semitrailer_best_comfort.yaml"
        | "tractor_semitrailer_nonlinear.yaml" => &["m_t", "m_s", "m_1", "m_2", "m_3", "m_4", "m_5", "m_6"],
        // The frame is m_t − m_cab − m_seat, so neither the cab nor the seat adds mass.
        "tractor_suspended_cab.yaml" => &["m_t", "m_s", "m_1", "m_2", "m_3", "m_4", "m_5", "m_6"],
        "tractor_semitrailer_3d.yaml" => &["m_t", "m_s", "m_1", "m_2", "m_3", "m_4", "m_5", "m_6"],
        "rigid_truck_cab_3d.yaml" => &["m_c", "m_cab", "m_fa", "m_ra"],
        other => panic!("add the masses of {other} to hand_total_mass"),
    };
    names.iter().map(|n| param(p, n)).sum()
}

/// Σ F = Σ W and Σ F (x − x0) = Σ W (x − x0) about the front axle. Both follow from virtual
/// work with a rigid vertical translation and a rigid rotation of the whole vehicle, which
/// deform no spring (so they hold exactly in the linear model, whatever the stiffnesses).
fn assert_global_balance(name: &str, d: &Derivation, p: &ParameterSet) {
    let loads = contact_loads(d, p);
    let w = weights(&d.model, p);
    let total: f64 = w.iter().map(|w| w.w).sum();
    let sum_loads: f64 = loads.iter().map(|l| l.2).sum();
    assert!(
        rel_close(sum_loads, total, 1e-9),
        "{name}: Σ loads {sum_loads} ≠ weight {total}"
    );
    // Moments about the front axle (the front-most tire station).
    let x0 = loads.iter().map(|l| l.1).fold(f64::NEG_INFINITY, f64::max);
    let span = loads.iter().map(|l| (l.1 - x0).abs()).fold(0.0, f64::max);
    let moment_loads: f64 = loads.iter().map(|l| l.2 * (l.1 - x0)).sum();
    let moment_weights: f64 = w.iter().map(|w| w.w * (w.x - x0)).sum();
    assert!(
        (moment_loads - moment_weights).abs() <= 1e-9 * total * span,
        "{name}: moments about the front axle: loads {moment_loads} N·m, weights {moment_weights} N·m"
    );
    // Moments about the centre line (a rigid roll of the whole vehicle deforms no spring either).
    let width = loads.iter().map(|l| l.3.abs()).fold(1.0, f64::max);
    let roll_loads: f64 = loads.iter().map(|l| l.2 * l.3).sum();
    let roll_weights: f64 = w.iter().map(|w| w.w * w.y).sum();
    assert!(
        (roll_loads - roll_weights).abs() <= 1e-9 * total * width,
        "{name}: moments about the centre line: loads {roll_loads} N·m, weights {roll_weights} N·m"
    );
    for l in &loads {
        assert!(l.2 > 0.0, "{name}: a tire is in tension ({} N)", l.2);
    }
}

#[test]
fn static_loads_balance_weight_and_moment_for_every_bundled_model() {
    for name in bundled_models() {
        let model = load_bundled(&name);
        let d = derive_ok(&model);
        let p = model.default_parameters();
        let g = param(&p, "g");
        assert_eq!(g, 9.80665, "{name}: standard gravity");
        let hand_weight = g * hand_total_mass(&name, &p);
        let im = InterpretedModel::new(&d, &p).unwrap();
        let eq = im.static_equilibrium().unwrap();
        assert!(
            rel_close(eq.total_weight, hand_weight, 1e-12),
            "{name}: total weight"
        );
        let sum: f64 = eq.contact_loads.iter().map(|c| c.1).sum();
        assert!(
            rel_close(sum, hand_weight, 1e-9),
            "{name}: Σ loads {sum} vs {hand_weight}"
        );
        assert_global_balance(&name, &d, &p);
    }
}

#[test]
fn tractor_semitrailer_fifth_wheel_load_split() {
    let model = load_bundled("tractor_semitrailer.yaml");
    let d = derive_ok(&model);
    let p = model.default_parameters();
    let g = param(&p, "g");
    let trailer = model.bodies.iter().position(|b| b.name == "trailer").unwrap();
    let fifth_wheel = model.joints.iter().find(|j| j.name == "fifth_wheel").unwrap();
    let x_fw = eval(&fifth_wheel.x.expr, &p);
    assert!(
        rel_close(x_fw, -1.991, 1e-15),
        "fifth wheel 1.991 m behind the tractor CG"
    );

    let loads = contact_loads(&d, &p);
    let w = weights(&model, &p);
    // The trailer and the axles it carries, cut free at the kingpin: the tires push up, the
    // fifth wheel pushes up with R, gravity pulls down.
    let trailer_weight: f64 = w.iter().filter(|w| w.body == Some(trailer)).map(|w| w.w).sum();
    let hand_trailer_weight = g * (33_400.0 + 3.0 * 690.0);
    assert!(rel_close(trailer_weight, hand_trailer_weight, 1e-14));
    let trailer_tires: f64 = loads.iter().filter(|l| l.0 == trailer).map(|l| l.2).sum();
    let r = trailer_weight - trailer_tires;
    assert!(
        r > 0.0 && r < trailer_weight,
        "kingpin load {r} N must be a fraction of the trailer weight {trailer_weight} N"
    );
    // Moments about the fifth wheel (R has no arm there).
    let m_tires: f64 = loads
        .iter()
        .filter(|l| l.0 == trailer)
        .map(|l| l.2 * (l.1 - x_fw))
        .sum();
    let m_weights: f64 = w
        .iter()
        .filter(|w| w.body == Some(trailer))
        .map(|w| w.w * (w.x - x_fw))
        .sum();
    assert!(
        (m_tires - m_weights).abs() <= 1e-9 * trailer_weight * 10.0,
        "trailer about the fifth wheel: tires {m_tires} N·m, weights {m_weights} N·m"
    );
    // The tractor carries its own weight plus R at the fifth wheel.
    let tractor_weight: f64 = w.iter().filter(|w| w.body != Some(trailer)).map(|w| w.w).sum();
    let tractor_tires: f64 = loads.iter().filter(|l| l.0 != trailer).map(|l| l.2).sum();
    assert!(rel_close(tractor_tires, tractor_weight + r, 1e-9));
}

#[test]
fn parameter_override_changes_the_loads_by_the_weight_removed() {
    let model = load_bundled("tractor_semitrailer.yaml");
    let d = derive_ok(&model);
    let p0 = model.default_parameters();
    let mut p1 = p0.clone();
    p1.apply("m_s=17790").expect("override");
    assert_eq!(param(&p1, "m_s"), 17_790.0);
    let g = param(&p0, "g");
    let dw = (33_400.0 - 17_790.0) * g;
    let eq = |p: &ParameterSet| {
        InterpretedModel::new(&d, p)
            .unwrap()
            .static_equilibrium()
            .unwrap()
    };
    let (e0, e1) = (eq(&p0), eq(&p1));
    assert!(rel_close(e0.total_weight - e1.total_weight, dw, 1e-12));
    let sum = |e: &ridegen_analysis::interpreted::StaticEquilibrium| {
        e.contact_loads.iter().map(|c| c.1).sum::<f64>()
    };
    assert!(rel_close(sum(&e0) - sum(&e1), dw, 1e-9));
    // Every trailer tire is unloaded by the lighter trailer, and the lighter kingpin load
    // also unloads the tractor's drive axles (the fifth wheel is between them and the CG).
    for (c0, c1) in e0.contact_loads.iter().zip(&e1.contact_loads) {
        if ["q_2", "q_3", "q_4", "q_5", "q_6"].contains(&c0.0.as_str()) {
            assert!(c1.1 < c0.1, "{}: {} N → {} N", c0.0, c0.1, c1.1);
        }
    }
    assert_global_balance("tractor_semitrailer (m_s = 17790 kg)", &d, &p1);
}

// ---------------------------------------------------------------------------------------------
// 4. Two pin-jointed bodies, derived by hand
// ---------------------------------------------------------------------------------------------

const PINNED_PAIR: &str = r#"model: pinned_pair
description: front body (bounce, pitch) on two axles; rear body on one axle, pinned to it
parameters:
  m_f: {value: 4000, unit: kg, source: hand test}
  I_f: {value: 11000, unit: kg*m^2, source: hand test}
  m_r: {value: 9000, unit: kg, source: hand test}
  I_r: {value: 70000, unit: kg*m^2, source: hand test}
  m_1: {value: 400, unit: kg, source: hand test}
  m_2: {value: 700, unit: kg, source: hand test}
  m_3: {value: 650, unit: kg, source: hand test}
  k_1: {value: 300, unit: kN/m, source: hand test}
  k_2: {value: 900, unit: kN/m, source: hand test}
  k_3: {value: 1100, unit: kN/m, source: hand test}
  kt_1: {value: 1500, unit: kN/m, source: hand test}
  kt_2: {value: 3000, unit: kN/m, source: hand test}
  kt_3: {value: 3500, unit: kN/m, source: hand test}
  x_f: {value: 0.3, unit: m, source: hand test}
  z_f: {value: 0.8, unit: m, source: hand test}
  x_1: {value: 1.6, unit: m, source: hand test}
  x_2: {value: -1.9, unit: m, source: hand test}
  x_p: {value: -1.4, unit: m, source: hand test}
  z_p: {value: 1.1, unit: m, source: hand test}
  x_r: {value: -5.2, unit: m, source: hand test}
  z_r: {value: 1.6, unit: m, source: hand test}
  x_3: {value: -8.1, unit: m, source: hand test}
bodies:
  front: {mass: m_f, pitch_inertia: I_f, cg: {x: x_f, z: z_f}, motions: [bounce, pitch]}
  rear: {mass: m_r, pitch_inertia: I_r, cg: {x: x_r, z: z_r}, motions: [bounce, pitch]}
joints:
  pin: {type: pin, bodies: [front, rear], at: {x: x_p, z: z_p}}
axles:
  a1: {body: front, x: x_1, mass: m_1, suspension: {stiffness: k_1}, tire: {stiffness: kt_1}}
  a2: {body: front, x: x_2, mass: m_2, suspension: {stiffness: k_2}, tire: {stiffness: kt_2}}
  a3: {body: rear, x: x_3, mass: m_3, suspension: {stiffness: k_3}, tire: {stiffness: kt_3}}
"#;

/// Hand derivation. Neither body moves fore-aft, so the pin gives one constraint, the
/// coincidence of the vertical displacement of the pin point on both bodies:
///
///   z_f + (x_p − x_f) θ_f = z_r + (x_p − x_r) θ_r
///   ⇒ z_r = z_f + d_f θ_f − d_r θ_r,   d_f = x_p − x_f,  d_r = x_p − x_r.
///
/// q = (z_f, θ_f, θ_r, z_1, z_2, z_3). Kinetic energy:
///
///   2T = m_f ż_f² + I_f θ̇_f² + m_r (ż_f + d_f θ̇_f − d_r θ̇_r)² + I_r θ̇_r² + Σ m_i ż_i²
///
/// so (M = ∂²T/∂q̇²)
///   M[z_f,z_f] = m_f + m_r        M[z_f,θ_f] = m_r d_f          M[z_f,θ_r] = −m_r d_r
///   M[θ_f,θ_f] = I_f + m_r d_f²   M[θ_f,θ_r] = −m_r d_f d_r     M[θ_r,θ_r] = I_r + m_r d_r²
///   M[z_i,z_i] = m_i, all other entries 0.
///
/// Suspension deflections (body point above the axle minus the axle):
///   Δ_1 = z_f + (x_1 − x_f) θ_f − z_1,   Δ_2 = z_f + (x_2 − x_f) θ_f − z_2,
///   Δ_3 = z_r + (x_3 − x_r) θ_r − z_3 = z_f + d_f θ_f + (x_3 − x_p) θ_r − z_3,
/// and 2V = Σ k_i Δ_i² + Σ kt_i z_i² (road at rest). With e_i the coefficient of θ_f in Δ_i
/// (e_1 = x_1 − x_f, e_2 = x_2 − x_f, e_3 = d_f) and s = x_3 − x_p:
///   K[z_f,z_f] = k_1 + k_2 + k_3      K[z_f,θ_f] = Σ k_i e_i        K[z_f,θ_r] = k_3 s
///   K[θ_f,θ_f] = Σ k_i e_i²           K[θ_f,θ_r] = k_3 d_f s        K[θ_r,θ_r] = k_3 s²
///   K[z_f,z_i] = −k_i   K[θ_f,z_i] = −k_i e_i   K[θ_r,z_3] = −k_3 s   K[z_i,z_i] = k_i + kt_i.
///
/// Gravity, V_g = g (m_f z_f + m_r z_r + Σ m_i z_i), f_g = −∂V_g/∂q:
///   f_g = −g (m_f + m_r, m_r d_f, −m_r d_r, m_1, m_2, m_3).
struct Hand {
    m: DMatrix<f64>,
    k: DMatrix<f64>,
    f_g: DVector<f64>,
    rear_bounce: [f64; 6],
}

fn pinned_pair_by_hand(p: &ParameterSet) -> Hand {
    let v = |n: &str| param(p, n);
    let (m_f, i_f, m_r, i_r) = (v("m_f"), v("I_f"), v("m_r"), v("I_r"));
    let m = [v("m_1"), v("m_2"), v("m_3")];
    let k = [v("k_1"), v("k_2"), v("k_3")];
    let kt = [v("kt_1"), v("kt_2"), v("kt_3")];
    let (x_f, x_p, x_r) = (v("x_f"), v("x_p"), v("x_r"));
    let (d_f, d_r) = (x_p - x_f, x_p - x_r);
    let e = [v("x_1") - x_f, v("x_2") - x_f, d_f];
    let s = v("x_3") - x_p;
    let g = v("g");
    let (zf, tf, tr) = (0, 1, 2);

    let mut mm = DMatrix::zeros(6, 6);
    mm[(zf, zf)] = m_f + m_r;
    mm[(zf, tf)] = m_r * d_f;
    mm[(zf, tr)] = -m_r * d_r;
    mm[(tf, tf)] = i_f + m_r * d_f * d_f;
    mm[(tf, tr)] = -m_r * d_f * d_r;
    mm[(tr, tr)] = i_r + m_r * d_r * d_r;
    for (i, m_i) in m.iter().enumerate() {
        mm[(3 + i, 3 + i)] = *m_i;
    }

    let mut kk = DMatrix::zeros(6, 6);
    kk[(zf, zf)] = k[0] + k[1] + k[2];
    kk[(zf, tf)] = (0..3).map(|i| k[i] * e[i]).sum();
    kk[(zf, tr)] = k[2] * s;
    kk[(tf, tf)] = (0..3).map(|i| k[i] * e[i] * e[i]).sum();
    kk[(tf, tr)] = k[2] * d_f * s;
    kk[(tr, tr)] = k[2] * s * s;
    for i in 0..3 {
        kk[(zf, 3 + i)] = -k[i];
        kk[(tf, 3 + i)] = -k[i] * e[i];
        kk[(3 + i, 3 + i)] = k[i] + kt[i];
    }
    kk[(tr, 5)] = -k[2] * s;
    // Fill the lower triangle from the upper one.
    for i in 0..6 {
        for j in 0..i {
            mm[(i, j)] = mm[(j, i)];
            kk[(i, j)] = kk[(j, i)];
        }
    }
    let f_g = DVector::from_vec(vec![
        -g * (m_f + m_r),
        -g * m_r * d_f,
        g * m_r * d_r,
        -g * m[0],
        -g * m[1],
        -g * m[2],
    ]);
    Hand {
        m: mm,
        k: kk,
        f_g,
        rear_bounce: [1.0, d_f, -d_r, 0.0, 0.0, 0.0],
    }
}

#[test]
fn pin_jointed_pair_matches_the_hand_derivation() {
    let model = load_text(PINNED_PAIR, "pinned_pair.yaml");
    let d = derive_ok(&model);
    let names: Vec<&str> = d.coordinates.iter().map(|c| c.name.as_str()).collect();
    // The pin eliminates the later body's bounce (docs/model-format.md, `coordinates`).
    assert_eq!(
        names,
        [
            "front.bounce",
            "front.pitch",
            "rear.pitch",
            "a1.bounce",
            "a2.bounce",
            "a3.bounce"
        ]
    );
    assert_eq!(d.eliminated.len(), 1);
    assert_eq!(d.eliminated[0].name, "rear.bounce");

    // The simplest mass-coupling terms, exactly as text.
    assert_eq!(d.mass.get(0, 0).to_text(), "m_f + m_r");
    assert!(d.mass.get(3, 4).is_zero() && d.mass.get(0, 3).is_zero());
    assert_eq!(d.stiffness.get(0, 0).to_text(), "k_1 + k_2 + k_3");

    let mut rng = Lcg(42);
    let mut sets = vec![model.default_parameters()];
    sets.extend((0..3).map(|_| perturbed(&model, &mut rng)));
    for p in &sets {
        let hand = pinned_pair_by_hand(p);
        assert_matrix_close("pinned pair M", &dmatrix(&d.mass, p), &hand.m, 1e-12);
        assert_matrix_close("pinned pair K", &dmatrix(&d.stiffness, p), &hand.k, 1e-12);
        let f_g = DVector::from_vec(d.gravity_force.iter().map(|e| eval(e, p)).collect());
        assert!(
            (&f_g - &hand.f_g).amax() <= 1e-12 * hand.f_g.amax(),
            "gravity force {f_g} vs {}",
            hand.f_g
        );
        for (c, h) in d.eliminated[0].coefficients.iter().zip(hand.rear_bounce) {
            let c = eval(c, p);
            assert!(
                (c - h).abs() <= 1e-12 * h.abs().max(1.0),
                "z_r coefficient {c} vs {h}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 5. Independent route: full-coordinate matrices projected through J
// ---------------------------------------------------------------------------------------------

fn motion_name(m: Motion) -> &'static str {
    match m {
        Motion::Bounce => "bounce",
        Motion::Pitch => "pitch",
        Motion::ForeAft => "fore_aft",
        Motion::Roll => "roll",
    }
}

/// The test's own small-motion kinematics over the derivation's full coordinates.
struct FullKinematics<'a> {
    model: &'a Model,
    p: &'a ParameterSet,
    index: HashMap<String, usize>,
    n: usize,
}

impl<'a> FullKinematics<'a> {
    fn new(d: &'a Derivation, p: &'a ParameterSet) -> Self {
        let index: HashMap<String, usize> = d
            .full_coordinates
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), i))
            .collect();
        // Every physical displacement of the model, and nothing else, is a full coordinate.
        let mut expected = 0;
        for b in &d.model.bodies {
            for m in &b.motions {
                expected += 1;
                assert!(index.contains_key(&format!("{}.{}", b.name, motion_name(*m))));
            }
        }
        for a in &d.model.axles {
            expected += 1;
            assert!(index.contains_key(&format!("{}.bounce", a.name)));
            if a.rolls() {
                expected += 1;
                assert!(index.contains_key(&format!("{}.roll", a.name)));
            }
        }
        assert_eq!(index.len(), expected, "full coordinates {:?}", d.full_coordinates);
        FullKinematics {
            model: &d.model,
            p,
            n: d.full_coordinates.len(),
            index,
        }
    }

    fn body_coordinate(&self, body: &Body, m: Motion) -> Option<usize> {
        body.has(m)
            .then(|| self.index[&format!("{}.{}", body.name, motion_name(m))])
    }

    fn axle_coordinate(&self, axle: usize) -> usize {
        self.index[&format!("{}.bounce", self.model.axles[axle].name)]
    }

    fn axle_roll_coordinate(&self, axle: usize) -> Option<usize> {
        let a = &self.model.axles[axle];
        a.rolls().then(|| self.index[&format!("{}.roll", a.name)])
    }

    /// Row of the vertical displacement `z + (x − x_g) θ + (y − y_g) φ` of a body point at
    /// station `x`, lateral position `y`.
    fn body_vertical(&self, body: usize, x: f64, y: f64) -> DVector<f64> {
        let b = &self.model.bodies[body];
        let mut r = DVector::zeros(self.n);
        if let Some(i) = self.body_coordinate(b, Motion::Bounce) {
            r[i] += 1.0;
        }
        if let Some(i) = self.body_coordinate(b, Motion::Pitch) {
            r[i] += x - eval(&b.cg_x.expr, self.p);
        }
        if let Some(i) = self.body_coordinate(b, Motion::Roll) {
            r[i] += y - eval(&b.cg_y.expr, self.p);
        }
        r
    }

    /// Row of the vertical displacement `z_a + (y − y_a) φ_a` of an axle's point at `y`.
    fn axle_vertical(&self, axle: usize, y: f64) -> DVector<f64> {
        let mut r = DVector::zeros(self.n);
        r[self.axle_coordinate(axle)] = 1.0;
        if let Some(i) = self.axle_roll_coordinate(axle) {
            r[i] += y - eval(&self.model.axles[axle].y.expr, self.p);
        }
        r
    }

    /// Each tire as (axle, row of its upper end's vertical displacement), in contact order: a
    /// single wheel at the axle's `y`, a beam axle's left wheel at `y + track/2`, then its right.
    fn wheels(&self) -> Vec<(usize, DVector<f64>)> {
        let mut out = Vec::new();
        for (a, axle) in self.model.axles.iter().enumerate() {
            let y = eval(&axle.y.expr, self.p);
            match &axle.beam {
                None => out.push((a, self.axle_vertical(a, y))),
                Some(beam) => {
                    let half = eval(&beam.track.expr, self.p) / 2.0;
                    out.push((a, self.axle_vertical(a, y + half)));
                    out.push((a, self.axle_vertical(a, y - half)));
                }
            }
        }
        out
    }

    /// Row of the fore-aft displacement `x − (z − z_g) θ` of a body point at height `z`.
    fn body_fore_aft(&self, body: usize, z: f64) -> DVector<f64> {
        let b = &self.model.bodies[body];
        let mut r = DVector::zeros(self.n);
        if let Some(i) = self.body_coordinate(b, Motion::ForeAft) {
            r[i] += 1.0;
        }
        if let Some(i) = self.body_coordinate(b, Motion::Pitch) {
            r[i] -= z - eval(&b.cg_z.expr, self.p);
        }
        r
    }

    fn anchor(&self, a: &Anchor) -> DVector<f64> {
        match a {
            Anchor::Body { body, x, y } => {
                self.body_vertical(*body, eval(&x.expr, self.p), eval(&y.expr, self.p))
            }
            Anchor::AxlePoint { axle, y } => self.axle_vertical(*axle, eval(&y.expr, self.p)),
            Anchor::Axle(i) => {
                let mut r = DVector::zeros(self.n);
                r[self.axle_coordinate(*i)] = 1.0;
                r
            }
            Anchor::Ground => DVector::zeros(self.n),
        }
    }

    /// M_full: each body's mass on its bounce and fore-aft, its inertia on its pitch; each
    /// axle's mass on its own bounce and on its parent body's fore-aft coordinate.
    fn mass(&self) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(self.n, self.n);
        for b in &self.model.bodies {
            let mass = eval(&b.mass.expr, self.p);
            for motion in [Motion::Bounce, Motion::ForeAft] {
                if let Some(i) = self.body_coordinate(b, motion) {
                    m[(i, i)] += mass;
                }
            }
            if let Some(i) = self.body_coordinate(b, Motion::Pitch) {
                let inertia = b.pitch_inertia.as_ref().expect("a pitching body has an inertia");
                m[(i, i)] += eval(&inertia.expr, self.p);
            }
            // Roll inertia, and the product of inertia: T ∋ ½ I_x φ̇² + I_xy φ̇ θ̇.
            if let Some(i) = self.body_coordinate(b, Motion::Roll) {
                let inertia = b.roll_inertia.as_ref().expect("a rolling body has an inertia");
                m[(i, i)] += eval(&inertia.expr, self.p);
                if let (Some(j), Some(ixy)) = (self.body_coordinate(b, Motion::Pitch), &b.inertia_xy) {
                    m[(i, j)] += eval(&ixy.expr, self.p);
                    m[(j, i)] += eval(&ixy.expr, self.p);
                }
            }
        }
        for (a, axle) in self.model.axles.iter().enumerate() {
            let mass = eval(&axle.mass.expr, self.p);
            let i = self.axle_coordinate(a);
            m[(i, i)] += mass;
            if let (Some(r), Some(beam)) = (self.axle_roll_coordinate(a), &axle.beam) {
                m[(r, r)] += eval(&beam.roll_inertia.expr, self.p);
            }
            if let Some(j) = self.body_coordinate(&self.model.bodies[axle.body], Motion::ForeAft) {
                m[(j, j)] += mass;
            }
        }
        m
    }

    /// Σ c r rᵀ over the elements' deflection rows, plus the tires on the axle bounces.
    fn elements(&self, stiffness: bool) -> DMatrix<f64> {
        let mut k = DMatrix::zeros(self.n, self.n);
        let list = if stiffness {
            &self.model.springs
        } else {
            &self.model.dampers
        };
        for e in list {
            let r = self.anchor(&e.from) - self.anchor(&e.to);
            k += (&r * r.transpose()) * eval(&e.coefficient.expr, self.p);
        }
        for (a, row) in self.wheels() {
            let axle = &self.model.axles[a];
            let tire = if stiffness {
                Some(&axle.tire.stiffness)
            } else {
                axle.tire.damping.as_ref()
            };
            if let Some(t) = tire {
                k += (&row * row.transpose()) * eval(&t.expr, self.p);
            }
        }
        // Anti-roll bars: ½ k_φ (φ_body − φ_axle)², or between two wheels ½ k_φ ψ² with
        // ψ = (u_a − u_b)/(y_a − y_b), u = z_wheel − z_body at the wheel.
        if stiffness {
            for bar in &self.model.anti_roll_bars {
                let r: DVector<f64> = match bar.links {
                    ridegen_model_spec::spec::BarLinks::Axle(axle) => {
                        let mut r = DVector::zeros(self.n);
                        r[self
                            .body_coordinate(&self.model.bodies[bar.body], Motion::Roll)
                            .unwrap()] += 1.0;
                        r[self.axle_roll_coordinate(axle).unwrap()] -= 1.0;
                        r
                    }
                    ridegen_model_spec::spec::BarLinks::Wheels([a, b]) => {
                        let travel = |i: usize| {
                            let axle = &self.model.axles[i];
                            self.anchor(&Anchor::Axle(i))
                                - self.anchor(&Anchor::Body {
                                    body: bar.body,
                                    x: axle.x.clone(),
                                    y: axle.y.clone(),
                                })
                        };
                        let (ya, yb) = (
                            eval(&self.model.axles[a].y.expr, self.p),
                            eval(&self.model.axles[b].y.expr, self.p),
                        );
                        (travel(a) - travel(b)) / (ya - yb)
                    }
                };
                k += (&r * r.transpose()) * eval(&bar.stiffness.expr, self.p);
            }
        }
        k
    }

    /// Road-input matrix: the tire of contact j pulls its wheel's upper end with `c_t r_j`.
    fn inputs(&self, d: &Derivation, stiffness: bool) -> DMatrix<f64> {
        let wheels = self.wheels();
        assert_eq!(wheels.len(), d.inputs.len(), "one road input per tire");
        let mut k = DMatrix::zeros(self.n, d.inputs.len());
        for (j, (r, (a, row))) in d.inputs.iter().zip(&wheels).enumerate() {
            assert_eq!(r.axle, *a, "contact {} is on its axle", r.name);
            let axle = &self.model.axles[*a];
            let tire = if stiffness {
                Some(&axle.tire.stiffness)
            } else {
                axle.tire.damping.as_ref()
            };
            if let Some(t) = tire {
                k.set_column(j, &(row * eval(&t.expr, self.p)));
            }
        }
        k
    }

    /// The constraint equations `A q_full = 0`, written from docs/model-format.md.
    fn constraints(&self) -> DMatrix<f64> {
        let mut rows: Vec<DVector<f64>> = Vec::new();
        for j in &self.model.joints {
            let [a, b] = j.bodies;
            let (x, y, z) = (
                eval(&j.x.expr, self.p),
                eval(&j.y.expr, self.p),
                eval(&j.z.expr, self.p),
            );
            let both_fore_aft =
                self.model.bodies[a].has(Motion::ForeAft) && self.model.bodies[b].has(Motion::ForeAft);
            if j.kind == JointKind::Pin {
                rows.push(self.body_vertical(a, x, y) - self.body_vertical(b, x, y));
            }
            if both_fore_aft {
                rows.push(self.body_fore_aft(a, z) - self.body_fore_aft(b, z));
            }
            // `roll: coupled`: equal roll angles.
            if j.roll == Some(JointRoll::Coupled) {
                let roll = |body: usize| {
                    let mut r = DVector::zeros(self.n);
                    r[self
                        .body_coordinate(&self.model.bodies[body], Motion::Roll)
                        .unwrap()] = 1.0;
                    r
                };
                rows.push(roll(a) - roll(b));
            }
        }
        let fore_aft: Vec<usize> = (0..self.model.bodies.len())
            .filter(|&b| self.model.bodies[b].has(Motion::ForeAft))
            .collect();
        if let Some(&lead) = fore_aft.first() {
            match self.model.fore_aft {
                ForeAft::Momentum => {
                    let mut r = DVector::zeros(self.n);
                    for &b in &fore_aft {
                        let body = &self.model.bodies[b];
                        let mut mass = eval(&body.mass.expr, self.p);
                        for a in self.model.axles.iter().filter(|a| a.body == b) {
                            mass += eval(&a.mass.expr, self.p);
                        }
                        r[self.body_coordinate(body, Motion::ForeAft).unwrap()] += mass;
                    }
                    rows.push(r);
                }
                ForeAft::Locked => {
                    let mut r = DVector::zeros(self.n);
                    r[self
                        .body_coordinate(&self.model.bodies[lead], Motion::ForeAft)
                        .unwrap()] = 1.0;
                    rows.push(r);
                }
                ForeAft::Free => {}
            }
        }
        let mut a = DMatrix::zeros(rows.len(), self.n);
        for (i, r) in rows.iter().enumerate() {
            a.set_row(i, &r.transpose());
        }
        a
    }
}

fn check_projection(name: &str, d: &Derivation, p: &ParameterSet) {
    let kin = FullKinematics::new(d, p);
    let j = dmatrix(&d.constraint_jacobian, p);
    let n = d.coordinates.len();
    assert_eq!(j.shape(), (kin.n, n), "{name}: J is full × independent");

    // J maps each independent coordinate onto itself.
    for (col, c) in d.coordinates.iter().enumerate() {
        let row = kin.index[&c.name];
        for k in 0..n {
            assert_eq!(
                j[(row, k)],
                if k == col { 1.0 } else { 0.0 },
                "{name}: J row {}",
                c.name
            );
        }
    }
    // The constraints hold for every admissible motion, and J spans all of them: A J = 0,
    // A has full row rank and the columns of J fill the rest of the space.
    let a = kin.constraints();
    let aj = &a * &j;
    assert!(
        aj.amax() <= 1e-12 * a.amax().max(1.0) * j.amax().max(1.0),
        "{name}: A J ≠ 0:\n{aj:.3e}"
    );
    if a.nrows() > 0 {
        assert_eq!(
            a.rank(1e-9 * a.amax()),
            a.nrows(),
            "{name}: constraints are redundant"
        );
    }
    assert_eq!(
        kin.n - a.nrows(),
        n,
        "{name}: one coordinate eliminated per constraint"
    );
    assert_eq!(j.rank(1e-12), n, "{name}: J has full column rank");

    let jt = j.transpose();
    assert_matrix_close(
        &format!("{name}: JᵀM_full J vs M"),
        &(&jt * kin.mass() * &j),
        &dmatrix(&d.mass, p),
        1e-12,
    );
    assert_matrix_close(
        &format!("{name}: JᵀK_full J vs K"),
        &(&jt * kin.elements(true) * &j),
        &dmatrix(&d.stiffness, p),
        1e-12,
    );
    assert_matrix_close(
        &format!("{name}: JᵀC_full J vs C"),
        &(&jt * kin.elements(false) * &j),
        &dmatrix(&d.damping, p),
        1e-12,
    );
    assert_matrix_close(
        &format!("{name}: JᵀKq_full vs Kq"),
        &(&jt * kin.inputs(d, true)),
        &dmatrix(&d.input_stiffness, p),
        1e-12,
    );
    assert_matrix_close(
        &format!("{name}: JᵀCq_full vs Cq"),
        &(&jt * kin.inputs(d, false)),
        &dmatrix(&d.input_damping, p),
        1e-12,
    );
    // Gravity acts on the bounce of every body and axle: f_full = −g m on those rows.
    let g = param(p, "g");
    let mut f_full = DVector::zeros(kin.n);
    for b in &d.model.bodies {
        if let Some(i) = kin.body_coordinate(b, Motion::Bounce) {
            f_full[i] -= g * eval(&b.mass.expr, p);
        }
    }
    for (a, axle) in d.model.axles.iter().enumerate() {
        f_full[kin.axle_coordinate(a)] -= g * eval(&axle.mass.expr, p);
    }
    let f = DVector::from_vec(d.gravity_force.iter().map(|e| eval(e, p)).collect());
    let expected = &jt * f_full;
    assert!(
        (&f - &expected).amax() <= 1e-12 * expected.amax(),
        "{name}: gravity force {f} vs {expected}"
    );
}

#[test]
fn projected_full_matrices_equal_the_derived_ones() {
    let mut rng = Lcg(7);
    let mut models: Vec<(String, Model)> = bundled_models()
        .into_iter()
        .map(|n| {
            let m = load_bundled(&n);
            (n, m)
        })
        .collect();
    models.push(("pinned_pair".into(), load_text(PINNED_PAIR, "pinned_pair.yaml")));
    for (name, model) in &models {
        let d = derive_ok(model);
        check_projection(name, &d, &model.default_parameters());
        let p = perturbed(model, &mut rng);
        check_projection(name, &d, &p);
    }
}

// ---------------------------------------------------------------------------------------------
// 6. Fore-aft treatments
// ---------------------------------------------------------------------------------------------

/// `free` keeps tractor.fore_aft as a coordinate. K does not depend on it (springs are
/// vertical), and its row of M is ∂T/∂ẋ_t, the total fore-aft momentum (the trailer follows
/// through the pin with ∂x_s/∂x_t = 1). So its equation of motion reads d/dt(momentum) = 0;
/// starting from rest about equilibrium that is exactly the momentum constraint Σ m x = 0,
/// and the reduced mass matrix on the other coordinates is the Schur complement
/// M_qq − M_qx M_xq / M_xx, which is the `momentum` model's M. Hence: one 0 Hz rigid-body
/// mode, and the same nine non-zero frequencies.
///
/// `locked` (x_t = 0) keeps the *unreduced* block M_qq = M_momentum + M_qx M_xq / M_xx,
/// a rank-one positive semi-definite increase of the mass with the same K. By Rayleigh's
/// interlacing theorem for a rank-one update, ω²_locked,i ≤ ω²_momentum,i ≤ ω²_locked,i+1:
/// locking the fore-aft motion *lowers* (or keeps) the frequencies — the pitch modes must now
/// drag the fore-aft inertia of the elevated CGs instead of letting the vehicle recoil.
#[test]
fn free_fore_aft_adds_one_rigid_mode_and_keeps_the_spectrum() {
    let text = model_text("tractor_semitrailer.yaml");
    let momentum = derive_ok(&load_text(&text, "momentum.yaml"));
    let p = momentum.model.default_parameters();
    let reference = undamped_hz(&momentum, &p);
    assert_eq!(reference.len(), 9);
    assert!(reference.iter().all(|f| *f > 0.5));

    let free_text = replace_once(&text, "fore_aft: momentum", "fore_aft: free");
    let mut declared = declared_coordinates(&free_text);
    declared.push("tractor.fore_aft".into());
    let declared: Vec<&str> = declared.iter().map(String::as_str).collect();
    let variants = [
        (
            "free, tractor.fore_aft declared",
            with_coordinates(&free_text, &declared),
        ),
        ("free, default coordinates", without_coordinates(&free_text)),
    ];
    for (what, yaml) in &variants {
        let model = load_text(yaml, "free.yaml");
        assert_eq!(model.fore_aft, ForeAft::Free);
        let d = derive_ok(&model);
        assert_eq!(d.coordinates.len(), 10, "{what}");
        let free: Vec<&str> = d
            .coordinates
            .iter()
            .filter(|c| c.free)
            .map(|c| c.name.as_str())
            .collect();
        assert_eq!(free, ["tractor.fore_aft"], "{what}");
        let im = InterpretedModel::new(&d, &p).unwrap();
        let modes = im.modes().unwrap();
        let rigid: Vec<_> = modes.iter().filter(|m| m.rigid_body).collect();
        assert_eq!(rigid.len(), 1, "{what}: exactly one rigid-body mode");
        assert!(
            rigid[0].undamped_hz.abs() < 1e-6,
            "{what}: rigid mode at {} Hz",
            rigid[0].undamped_hz
        );
        // The rigid-body mode is a pure fore-aft translation.
        let fa = d.coordinates.iter().position(|c| c.free).unwrap();
        for (i, v) in rigid[0].shape.iter().enumerate() {
            assert!(
                (v - if i == fa { 1.0 } else { 0.0 }).abs() < 1e-6,
                "{what}: rigid shape {}",
                rigid[0].shape
            );
        }
        let mut elastic: Vec<f64> = modes
            .iter()
            .filter(|m| !m.rigid_body)
            .map(|m| m.undamped_hz)
            .collect();
        elastic.sort_by(f64::total_cmp);
        assert_eq!(elastic.len(), 9);
        for (f, r) in elastic.iter().zip(&reference) {
            assert!(rel_close(*f, *r, 1e-8), "{what}: {f} Hz vs momentum {r} Hz");
        }
    }

    let locked = derive_ok(&load_text(
        &replace_once(&text, "fore_aft: momentum", "fore_aft: locked"),
        "locked.yaml",
    ));
    let lf = undamped_hz(&locked, &p);
    assert_eq!(lf.len(), 9);
    assert!(lf.iter().all(|f| *f > 0.0), "locked: {lf:?}");
    for (i, (l, r)) in lf.iter().zip(&reference).enumerate() {
        assert!(
            l <= &(r * (1.0 + 1e-9)),
            "locked mode {i}: {l} Hz > momentum {r} Hz"
        );
        if let Some(next) = lf.get(i + 1) {
            assert!(
                *r <= next * (1.0 + 1e-9),
                "interlacing at {i}: {r} Hz > locked {next} Hz"
            );
        }
    }
    // And the rank-one change is real: the pitch-dominated modes move.
    assert!(lf.iter().zip(&reference).any(|(l, r)| (l - r).abs() > 1e-3 * r));
}

// ---------------------------------------------------------------------------------------------
// 7. Coordinate order
// ---------------------------------------------------------------------------------------------

#[test]
fn declared_coordinate_order_is_kept_and_permutes_the_matrices() {
    let paper = [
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
    for file in ["tractor_semitrailer.yaml", "tractor_suspended_cab.yaml"] {
        let text = model_text(file);
        let d = derive_ok(&load_text(&text, file));
        let names: Vec<String> = d.coordinates.iter().map(|c| c.name.clone()).collect();
        assert_eq!(names, declared_coordinates(&text), "{file}: declared order");
        if file == "tractor_semitrailer.yaml" {
            assert_eq!(names, paper, "the paper's order, Eq. 2");
        }
        // A fixed permutation: new position i holds old coordinate perm[i].
        let n = names.len();
        let perm: Vec<usize> = (0..n).map(|i| (5 * i + 3) % n).collect();
        let mut sorted = perm.clone();
        sorted.sort();
        assert_eq!(sorted, (0..n).collect::<Vec<_>>(), "5 is coprime with {n}");
        let permuted_names: Vec<&str> = perm.iter().map(|&i| names[i].as_str()).collect();
        let dp = derive_ok(&load_text(&with_coordinates(&text, &permuted_names), file));
        let got: Vec<&str> = dp.coordinates.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(got, permuted_names);
        for (what, a, b) in [
            ("M", &d.mass, &dp.mass),
            ("C", &d.damping, &dp.damping),
            ("K", &d.stiffness, &dp.stiffness),
        ] {
            for (i, &pi) in perm.iter().enumerate() {
                for (j, &pj) in perm.iter().enumerate() {
                    assert_eq!(b.get(i, j), a.get(pi, pj), "{file}: {what}[{i},{j}] of P M Pᵀ");
                }
            }
        }
        for (what, a, b) in [
            ("Kq", &d.input_stiffness, &dp.input_stiffness),
            ("Cq", &d.input_damping, &dp.input_damping),
        ] {
            for (i, &pi) in perm.iter().enumerate() {
                for j in 0..a.cols {
                    assert_eq!(b.get(i, j), a.get(pi, j), "{file}: {what}[{i},{j}] of P Kq");
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 8. Determinism
// ---------------------------------------------------------------------------------------------

/// The `parameters:` block with its entries (each entry with its continuation lines) reversed.
fn with_reversed_parameters(text: &str) -> String {
    let start = text.find("\nparameters:\n").expect("parameters block") + "\nparameters:\n".len();
    let end = start
        + text[start..]
            .find("\nbodies:\n")
            .expect("bodies after parameters")
        + 1;
    let mut entries: Vec<String> = Vec::new();
    for line in text[start..end].lines() {
        let t = line.trim_start();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let indent = line.len() - t.len();
        if indent == 2 {
            entries.push(format!("{line}\n"));
        } else {
            entries
                .last_mut()
                .expect("a continuation follows an entry")
                .push_str(&format!("{line}\n"));
        }
    }
    assert!(entries.len() > 3, "found {} parameter entries", entries.len());
    entries.reverse();
    format!("{}{}\n{}", &text[..start], entries.concat(), &text[end..])
}

#[test]
fn derivation_is_deterministic() {
    for file in bundled_models() {
        let text = model_text(&file);
        let a = derive_ok(&load_text(&text, &file)).symbolic_text();
        let b = derive_ok(&load_text(&text, &file)).symbolic_text();
        assert_eq!(a, b, "{file}: two derivations differ");
        assert!(a.contains("M: mass matrix"));

        let reversed = with_reversed_parameters(&text);
        assert_ne!(reversed, text);
        let mr = load_text(&reversed, &file);
        let first: Vec<&str> = mr.parameters.iter().take(2).map(|p| p.name.as_str()).collect();
        let original = load_text(&text, &file);
        assert_ne!(
            first,
            original
                .parameters
                .iter()
                .take(2)
                .map(|p| p.name.as_str())
                .collect::<Vec<_>>(),
            "{file}: the parameters really were reordered"
        );
        let c = derive_ok(&mr).symbolic_text();
        assert_eq!(
            a, c,
            "{file}: reordering the parameter declarations changed the derivation"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 9. Units
// ---------------------------------------------------------------------------------------------

#[test]
fn equivalent_units_give_identical_numbers() {
    let text = model_text("quarter_car.yaml");
    let original = "k_s: {value: 16, unit: N/mm,";
    let mut stiffness = Vec::new();
    for replacement in [
        "k_s: {value: 16000, unit: N/m,",
        "k_s: {value: 16, unit: N/mm,",
        "k_s: {value: 16, unit: kN/m,",
        "k_s: {value: 16, unit: kN*m^-1,",
        "k_s: {value: 0.016, unit: kN/mm,",
    ] {
        let yaml = replace_once(&text, original, replacement);
        let model = load_text(&yaml, "units.yaml");
        let d = derive_ok(&model);
        let p = model.default_parameters();
        assert!(rel_close(param(&p, "k_s"), 16_000.0, 1e-15), "{replacement}");
        stiffness.push((replacement, d.stiffness.eval(&p).unwrap()));
    }
    let k = &stiffness[0].1;
    assert_eq!(k, &vec![16_000.0, -16_000.0, -16_000.0, 176_000.0]);
    for (what, other) in &stiffness[1..3] {
        assert_eq!(other, k, "{what}");
    }
    // Through a two-step conversion (0.016 × 10³ / 10⁻³) only rounding may differ.
    for (what, other) in &stiffness[3..] {
        for (a, b) in other.iter().zip(k) {
            assert!(rel_close(*a, *b, 1e-15), "{what}: {a} vs {b}");
        }
    }
}

/// The suspended-cab variant redistributes the paper's tractor mass over frame, cab and seat
/// without moving its CG, so its static tire loads must be the unsuspended model's.
#[test]
fn suspended_cab_keeps_the_static_axle_loads() {
    let loads = |file: &str| {
        let model = load_file(Path::new(file)).unwrap();
        let d = derive(&model).unwrap();
        let m = InterpretedModel::new(&d, &model.default_parameters()).unwrap();
        m.static_equilibrium().unwrap().contact_loads
    };
    let a = loads("models/tractor_semitrailer.yaml");
    let b = loads("models/tractor_suspended_cab.yaml");
    assert_eq!(a.len(), b.len());
    for ((na, la), (nb, lb)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!((la - lb).abs() <= 1e-9 * la.abs(), "{na}: {la} vs {lb}");
    }
}
