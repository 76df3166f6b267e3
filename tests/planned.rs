//! The planned path (`ridegen_analysis::planned`: a model file lowered at run time to a tape and a
//! scheduled sparse factorisation) against independent references: the interpreted
//! evaluation of the exact matrices (`InterpretedModel`), the compile-time generated models
//! (`ridegen::model!`) for the frequency response and the variation engine, and a model file
//! the binary has never seen. Every comparison fails on NaN (`a <= b` is false for NaN).

use nalgebra::{Complex, DMatrix};
use ridegen::runtime::Model;
use ridegen_analysis::interpreted::InterpretedModel;
use ridegen_analysis::planned::{Planned, PlannedModel};
use ridegen_analysis::variation::engine::{Backend, CasePlan, Evaluation, Generated, Workspace, evaluate};
use ridegen_analysis::variation::spec::{load_variation, load_variation_str};
use ridegen_analysis::variation::sweep::{Variants, assignments};
use ridegen_model_spec::derive::{Derivation, derive};
use ridegen_model_spec::spec::{ParameterSet, load_file};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::Ordering;

ridegen::model!(QuarterCar, "models/quarter_car.yaml");
ridegen::model!(TractorSemitrailer, "models/tractor_semitrailer.yaml");
ridegen::model!(TractorSuspendedCab, "models/tractor_suspended_cab.yaml");

const TOL: f64 = 1e-12;

#[path = "common/lcg.rs"]
mod lcg;
use lcg::Lcg;

fn load(path: &Path) -> Derivation {
    derive(&load_file(path).expect("model loads")).expect("derives")
}

/// `|a − b| ≤ TOL · max |b|` entry by entry (false on NaN), both the same shape.
fn assert_matrix_close(a: &DMatrix<f64>, b: &DMatrix<f64>, what: &str) {
    assert_eq!(a.shape(), b.shape(), "{what}: shape");
    let scale = b
        .iter()
        .fold(0.0_f64, |m, x| if x.abs() > m { x.abs() } else { m });
    assert!(scale.is_finite(), "{what}: reference not finite");
    for (k, (x, y)) in a.iter().zip(b.iter()).enumerate() {
        assert!(
            (x - y).abs() <= TOL * scale,
            "{what}[{k}]: planned {x} vs interpreted {y} (scale {scale})"
        );
    }
}

/// The defaults, then 5 draws of every parameter within ±30 %.
fn parameter_sets(d: &Derivation, seed: u64) -> Vec<ParameterSet> {
    let defaults = d.model.default_parameters();
    let mut rng = Lcg(seed);
    let mut sets = vec![defaults.clone()];
    for _ in 0..5 {
        let mut p = defaults.clone();
        for (name, v) in defaults.names().iter().zip(defaults.values()) {
            p.set(name, v * (0.7 + 0.6 * rng.next())).expect("settable");
        }
        sets.push(p);
    }
    sets
}

fn check_tapes(file: &str) {
    let d = load(Path::new(file));
    let planned = PlannedModel::new(&d).expect("plans");
    let (n, r) = (d.coordinates.len(), d.inputs.len());
    for (t, p) in parameter_sets(&d, 0x7a9e ^ n as u64).iter().enumerate() {
        let i = InterpretedModel::new(&d, p).expect("evaluates");
        let m = planned.matrices(p).expect("tape evaluates");
        let at = |what: &str| format!("{file} set {t}: {what}");
        assert_matrix_close(&m.mass, &i.mass, &at("M"));
        assert_matrix_close(&m.damping, &i.damping, &at("C"));
        assert_matrix_close(&m.stiffness, &i.stiffness, &at("K"));
        assert_matrix_close(&m.input_stiffness, &i.input_stiffness, &at("Kq"));
        assert_matrix_close(&m.input_damping, &i.input_damping, &at("Cq"));
        let o = i.numeric.outputs.len();
        let rows =
            |pick: &dyn Fn(usize) -> Vec<f64>, cols: usize| DMatrix::from_fn(o, cols, |k, j| pick(k)[j]);
        let reference = [
            rows(&|k| i.numeric.outputs[k].displacement.clone(), n),
            rows(&|k| i.numeric.outputs[k].velocity.clone(), n),
            rows(&|k| i.numeric.outputs[k].acceleration.clone(), n),
            rows(&|k| i.numeric.outputs[k].road.clone(), r),
            rows(&|k| i.numeric.outputs[k].road_rate.clone(), r),
        ];
        for (k, (a, b)) in m.output_maps.iter().zip(&reference).enumerate() {
            assert_matrix_close(a, b, &at(&format!("output map {k}")));
        }
        let g = DMatrix::from_column_slice(n, 1, &i.numeric.gravity_force);
        assert_matrix_close(
            &DMatrix::from_column_slice(n, 1, m.gravity.as_slice()),
            &g,
            &at("gravity"),
        );
    }
}

#[test]
fn tapes_match_the_interpreted_matrices_quarter_car() {
    check_tapes("models/quarter_car.yaml");
}

#[test]
fn tapes_match_the_interpreted_matrices_tractor_semitrailer() {
    check_tapes("models/tractor_semitrailer.yaml");
}

#[test]
fn tapes_match_the_interpreted_matrices_tractor_suspended_cab() {
    check_tapes("models/tractor_suspended_cab.yaml");
}

/// Contact phasors delayed by 1.9 m per contact at 20 m/s.
fn delayed(omega: f64, r: usize) -> Vec<Complex<f64>> {
    (0..r)
        .map(|j| Complex::from_polar(1.0, -omega * 1.9 * j as f64 / 20.0))
        .collect()
}

/// The planned frequency response (every output tracked) against the generated model's
/// straight-line solver, 0.1–100 Hz, at the defaults and at one ±30 % draw.
fn check_response<T: Model<N, R, O>, const N: usize, const R: usize, const O: usize>(
    d: &Derivation,
    set: impl Fn(&mut T::Params, &str, f64),
) {
    let mut planned = Planned::from_derivation(d).expect("plans");
    let all: Vec<usize> = (0..O).collect();
    for (t, p) in parameter_sets(d, 0x5e7 ^ N as u64).iter().take(2).enumerate() {
        let mut params = T::Params::default();
        for (n, v) in p.names().iter().zip(p.values()) {
            set(&mut params, n, *v);
        }
        planned.prepare(p, &all).expect("prepares");
        let (mats, maps) = (T::matrices(&params), T::output_maps(&params));
        let points = 120;
        let mut generated = vec![Complex::new(0.0, 0.0); points * O];
        let mut ours = vec![Complex::new(0.0, 0.0); points * O];
        for k in 0..points {
            let f = 0.1 * 1000f64.powf(k as f64 / (points - 1) as f64);
            let omega = 2.0 * std::f64::consts::PI * f;
            let u = delayed(omega, R);
            let ua: [Complex<f64>; R] = core::array::from_fn(|j| u[j]);
            let mut x = T::input_rhs(&mats, omega, &ua);
            assert!(
                T::solve_dynamic(&mats, omega, &mut x),
                "generated solve at {f} Hz"
            );
            for o in 0..O {
                generated[k * O + o] = T::output(&maps, o, omega, &x, &ua);
            }
            assert!(planned.factor(omega), "planned factor at {f} Hz");
            planned.respond(omega, &u, &mut ours[k * O..(k + 1) * O]);
        }
        for o in 0..O {
            let scale = (0..points).fold(0.0_f64, |m, k| {
                let v = generated[k * O + o].norm();
                if v > m { v } else { m }
            });
            assert!(scale.is_finite() && scale > 0.0, "output {o}: scale {scale}");
            for k in 0..points {
                let (a, b) = (ours[k * O + o], generated[k * O + o]);
                assert!(
                    (a - b).norm() <= TOL * scale,
                    "{} set {t} output {o} point {k}: planned {a} vs generated {b}",
                    T::NAME
                );
            }
        }
    }
}

#[test]
fn frequency_response_matches_the_generated_models() {
    check_response::<QuarterCar, { QuarterCar::DOF }, { QuarterCar::INPUTS }, { QuarterCar::OUTPUTS }>(
        &load(Path::new("models/quarter_car.yaml")),
        |p, n, v| p.set(n, v).expect("known"),
    );
    check_response::<TractorSemitrailer, 9, 6, 16>(
        &load(Path::new("models/tractor_semitrailer.yaml")),
        |p, n, v| p.set(n, v).expect("known"),
    );
    check_response::<
        TractorSuspendedCab,
        { TractorSuspendedCab::DOF },
        { TractorSuspendedCab::INPUTS },
        { TractorSuspendedCab::OUTPUTS },
    >(
        &load(Path::new("models/tractor_suspended_cab.yaml")),
        |p, n, v| p.set(n, v).expect("known"),
    );
}

/// The four-lane planned path (AVX2 where the CPU has it, and the baseline build) equals the
/// scalar planned path bit for bit, through the engine's loop, on every bundled model and the
/// 31-DOF chain, for a grid whose last block is partial and two phasor sets.
#[test]
fn four_lanes_equal_the_scalar_path_bit_for_bit() {
    use ridegen_analysis::engine::{PhasorTable, frequency_loop};
    for file in [
        "models/quarter_car.yaml",
        "models/tractor_semitrailer.yaml",
        "models/tractor_suspended_cab.yaml",
        "benches/chain_31dof.yaml",
    ] {
        let d = load(Path::new(file));
        let all: Vec<usize> = (0..d.outputs.len()).collect();
        let frequencies: Vec<f64> = (0..123).map(|k| 0.3 * 1.05f64.powi(k)).collect();
        let offsets: Vec<f64> = (0..d.inputs.len()).map(|j| 1.7 * j as f64).collect();
        let phasors = PhasorTable::delayed(&frequencies, &[9.0, 23.0], &offsets);
        let run = |mut b: Planned| {
            assert_eq!(b.lanes(), if b.lanes() == 1 { 1 } else { 4 });
            b.prepare(&d.model.default_parameters(), &all).expect("prepares");
            let mut out = vec![Vec::new(); 2 * frequencies.len()];
            let mut responses = vec![Complex::new(0.0, 0.0); all.len()];
            frequency_loop(
                &mut b,
                &frequencies,
                &phasors,
                &[1, 0],
                &mut responses,
                |k, i, h| {
                    out[k * frequencies.len() + i] = h.to_vec();
                },
            )
            .expect("solves");
            out
        };
        let planned = Planned::from_derivation(&d).expect("plans");
        assert_eq!(planned.lanes(), 4, "{file}");
        let scalar = run(planned.clone().scalar());
        assert!(scalar.iter().all(|h| h.len() == all.len()));
        assert_eq!(run(planned.clone()), scalar, "{file}: four lanes");
        assert_eq!(
            run(planned.with_isa(ridegen::runtime::lanes::Isa::Baseline)),
            scalar,
            "{file}: four lanes, baseline build"
        );
    }
}

fn generated_backend() -> Generated<TractorSemitrailer, 9, 6, 16> {
    Generated::new(|p: &mut TractorSemitrailerParams, n, x| p.set(n, x).is_ok())
}

fn assert_evaluations_close(a: &Evaluation, b: &Evaluation, what: &str) {
    let close = |x: f64, y: f64| (x - y).abs() <= TOL * y.abs();
    assert!(
        close(a.objective, b.objective),
        "{what}: objective {} vs {}",
        a.objective,
        b.objective
    );
    assert_eq!(a.case_values.len(), b.case_values.len());
    for (k, (x, y)) in a.case_values.iter().zip(&b.case_values).enumerate() {
        assert!(close(*x, *y), "{what}: case {k}: {x} vs {y}");
    }
    assert_eq!(a.constraint_values.len(), b.constraint_values.len());
    for (k, (x, y)) in a.constraint_values.iter().zip(&b.constraint_values).enumerate() {
        assert!(
            close(x.0, y.0) && close(x.1, y.1),
            "{what}: constraint {k}: {x:?} vs {y:?}"
        );
    }
    assert!(
        close(a.violation, b.violation) || a.violation == b.violation,
        "{what}: violation"
    );
}

#[test]
fn variation_engine_planned_equals_generated_on_best_comfort() {
    let v = load_variation(Path::new("studies/best_comfort.yaml")).expect("loads");
    let plan = CasePlan::new(&v).unwrap();
    let mut generated = generated_backend();
    let mut planned = Planned::from_derivation(&v.study.derivation).expect("plans");
    let variants = Variants::new(&v).unwrap();
    let mut values = Vec::new();
    let (mut wg, mut wp) = (Workspace::default(), Workspace::default());
    for i in [0, 17, 101, 2048] {
        variants.values(&v, i, &mut values);
        let a = assignments(&v, &values);
        let g = evaluate(&plan, &v.study, &mut generated, &a, &mut wg).unwrap();
        let p = evaluate(&plan, &v.study, &mut planned, &a, &mut wp).unwrap();
        assert!(!p.constraint_values.is_empty() && p.objective > 0.0);
        assert_evaluations_close(&p, &g, &format!("variant {i}"));
    }
}

#[test]
fn a_model_file_never_seen_gives_the_same_results() {
    let text = std::fs::read_to_string("models/tractor_semitrailer.yaml").unwrap();
    let unseen = format!("# a copy the binary was not compiled with\n{text}");
    let dir = std::env::temp_dir().join(format!("ridegen-planned-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model_path = dir.join("tractor_copy.yaml");
    std::fs::write(&model_path, &unseen).unwrap();
    // The study, pointing at the copy.
    let study = std::fs::read_to_string("studies/best_comfort.yaml").unwrap();
    let from = "model: ../models/tractor_semitrailer.yaml";
    assert!(study.contains(from));
    let study = study.replace(from, &format!("model: {}", model_path.display()));
    let v_copy = load_variation_str(&study, &dir.join("best_comfort.yaml")).expect("copy study loads");
    let v = load_variation(Path::new("studies/best_comfort.yaml")).expect("loads");
    check_response::<TractorSemitrailer, 9, 6, 16>(&v_copy.study.derivation, |p, n, x| {
        p.set(n, x).expect("known")
    });
    let plan = CasePlan::new(&v).unwrap();
    let plan_copy = CasePlan::new(&v_copy).unwrap();
    let mut generated = generated_backend();
    let mut planned = Planned::from_derivation(&v_copy.study.derivation).expect("plans");
    let variants = Variants::new(&v).unwrap();
    let mut values = Vec::new();
    let (mut wg, mut wp) = (Workspace::default(), Workspace::default());
    for i in [3, 99] {
        variants.values(&v, i, &mut values);
        let a = assignments(&v, &values);
        let g = evaluate(&plan, &v.study, &mut generated, &a, &mut wg).unwrap();
        let p = evaluate(&plan_copy, &v_copy.study, &mut planned, &a, &mut wp).unwrap();
        assert_evaluations_close(&p, &g, &format!("copy, variant {i}"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_plan_takes_only_its_models_parameter_set() {
    let d = load(Path::new("models/tractor_suspended_cab.yaml"));
    let mut planned = Planned::from_derivation(&d).unwrap();
    // What cannot be set is refused where the set is made, before any backend sees it.
    let mut p = d.model.default_parameters();
    assert!(p.set("m_f", 1.0).unwrap_err().to_string().contains("derived"));
    assert!(
        p.set("k_1x", 1.0)
            .unwrap_err()
            .to_string()
            .contains("unknown parameter")
    );
    assert!(p.set("m_t", f64::NAN).is_err());
    assert!(planned.prepare(&p, &[0]).is_ok());
    // Another model's set, even one of the same length, is refused.
    let other = load(Path::new("models/tractor_semitrailer.yaml"))
        .model
        .default_parameters();
    let e = planned.prepare(&other, &[0]).unwrap_err();
    assert!(e.0.contains("is not this model's"), "{e}");
}

#[path = "common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::{ALLOCATIONS, COUNTING};

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;

#[test]
fn nothing_allocates_after_the_first_prepare() {
    let d = load(Path::new("models/tractor_semitrailer.yaml"));
    let model = Arc::new(PlannedModel::new(&d).unwrap());
    let mut b = Planned::new(model);
    let tracked = [0, 4, 10];
    let mut p = d.model.default_parameters();
    b.prepare(&p, &tracked).unwrap();
    let u = delayed(3.0, 6);
    let mut out = [Complex::new(0.0, 0.0); 3];
    let mut statics = [0.0; 3];
    COUNTING.with(|c| c.set(true));
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for k in 0..50 {
        p.set("k_1", 3e5 + k as f64).unwrap();
        p.set("c_2", 2e4).unwrap();
        b.prepare(&p, &tracked).unwrap();
        b.static_values(&tracked, &mut statics).unwrap();
        for i in 0..20 {
            let omega = 1.0 + i as f64;
            assert!(b.factor(omega));
            b.respond(omega, &u, &mut out);
        }
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(false));
    assert_eq!(after - before, 0, "allocations after the first prepare");
    assert!(out.iter().all(|y| y.re.is_finite() && y.norm() > 0.0));
    assert!(statics.iter().all(|s| s.is_finite()));
}

/// A sweep of a model file the binary has never seen (run on its run-time plan, as `ridegen
/// sweep` runs it) gives the same rows as the same model compiled with `model!`: every column
/// of every row to 1e-12 relative (NaN fails).
#[test]
fn a_sweep_of_an_unseen_model_file_equals_the_compiled_sweep() {
    use ridegen_analysis::variation::sweep::evaluate_rows;
    let text = std::fs::read_to_string("models/tractor_semitrailer.yaml").unwrap();
    let dir = std::env::temp_dir().join(format!("ridegen-planned-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model_path = dir.join("my_truck.yaml");
    std::fs::write(&model_path, format!("# my own truck\n{text}")).unwrap();
    let study = std::fs::read_to_string("studies/best_comfort.yaml").unwrap();
    let study = study.replace(
        "model: ../models/tractor_semitrailer.yaml",
        &format!("model: {}", model_path.display()),
    );
    let v_copy = load_variation_str(&study, &dir.join("best_comfort.yaml")).expect("copy loads");
    let v = load_variation(Path::new("studies/best_comfort.yaml")).expect("loads");
    let (plan, plan_copy) = (CasePlan::new(&v).unwrap(), CasePlan::new(&v_copy).unwrap());
    let design = Variants::new(&v).unwrap();
    let compiled = evaluate_rows(&v, &plan, &generated_backend(), &design, 0..24);
    let planned = Planned::from_derivation(&v_copy.study.derivation).expect("plans");
    let unseen = evaluate_rows(&v_copy, &plan_copy, &planned, &design, 0..24);
    assert_eq!(compiled.len(), 24);
    assert_eq!(unseen.len(), compiled.len());
    let mut columns = 0;
    for (a, b) in compiled.iter().zip(&unseen) {
        let (fa, fb): (Vec<&str>, Vec<&str>) = (a.split(',').collect(), b.split(',').collect());
        assert_eq!(fa.len(), fb.len(), "{a}\n{b}");
        for (x, y) in fa.iter().zip(&fb) {
            match (x.parse::<f64>(), y.parse::<f64>()) {
                (Ok(x), Ok(y)) => {
                    let scale = x.abs().max(y.abs());
                    let d = if scale == 0.0 { 0.0 } else { (x - y).abs() / scale };
                    assert!(d <= 1e-12, "{x} vs {y} (relative {d})\n{a}\n{b}");
                    columns += 1;
                }
                _ => assert_eq!(x, y, "non-numeric fields differ"),
            }
        }
    }
    // Index, 6 variables, objective, violation, 3 constraints, 27 cases at least.
    assert!(columns >= 24 * 30, "{columns} numeric fields compared");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Steps a compiled model (`stepper`) on the road `file` was simulated on, through the one
/// simulation loop, and asserts the same histories (to 1e-9 of each output's r.m.s.) and
/// a_w; returns the compiled run.
fn assert_steps_as_file(
    stepper: &mut impl ridegen_analysis::simulate::Stepper,
    file: &ridegen_analysis::simulate::Simulation,
    road: &ridegen_analysis::simulate::RoadInput,
) -> ridegen_analysis::simulate::Simulation {
    assert_steps_as_file_to(stepper, file, road, 1e-9)
}

/// [`assert_steps_as_file`] to `rel` of each output's r.m.s.
fn assert_steps_as_file_to(
    stepper: &mut impl ridegen_analysis::simulate::Stepper,
    file: &ridegen_analysis::simulate::Simulation,
    road: &ridegen_analysis::simulate::RoadInput,
    rel: f64,
) -> ridegen_analysis::simulate::Simulation {
    use ridegen_analysis::simulate::{OutputInfo, simulate_with};
    let info: Vec<OutputInfo> = file
        .outputs
        .iter()
        .map(|o| OutputInfo {
            name: o.name.clone(),
            unit: o.unit,
            weighting: o.weighting,
        })
        .collect();
    let compiled =
        simulate_with(stepper, &info, road, &ridegen_analysis::progress::NoProgress).expect("simulates");
    assert_eq!(compiled.outputs.len(), file.outputs.len());
    for (a, b) in compiled.outputs.iter().zip(&file.outputs) {
        let tol = rel * b.metrics.rms;
        assert!(tol > 0.0, "{}", b.name);
        for (i, (x, y)) in a.raw.iter().zip(&b.raw).enumerate() {
            assert!((x - y).abs() <= tol, "{} at {i}: {x} vs {y}", a.name);
        }
        assert!(
            (a.metrics.a_w - b.metrics.a_w).abs() <= rel * b.metrics.a_w,
            "{}: a_w {} vs {}",
            a.name,
            a.metrics.a_w,
            b.metrics.a_w
        );
    }
    compiled
}

/// The time domain on a compiled model: the generated model's fixed-size Newmark
/// (`GeneratedStepper`) and the model file's precomputed recurrence (`DenseStepper`, what
/// `ridegen simulate` runs) give the same histories and metrics on the same road through the
/// one simulation loop (the same scheme; the inverse is precomputed in one and solved per
/// step in the other, so to 1e-9 of each output's r.m.s.).
#[test]
fn a_compiled_model_simulates_as_its_model_file() {
    use ridegen::runtime::road::RoadProfile;
    use ridegen_analysis::response::default_requests;
    use ridegen_analysis::simulate::{GeneratedStepper, SimulationSettings, road_input, simulate_on};
    let d = load(Path::new("models/tractor_semitrailer.yaml"));
    let params = d.model.default_parameters();
    let model = InterpretedModel::new(&d, &params).expect("evaluates");
    let requests = default_requests(&model);
    let settings = SimulationSettings {
        road: RoadProfile::parse("iso8608:C").expect("road"),
        speed_mps: 60.0 / 3.6,
        duration_s: 4.0,
        rate_hz: 500.0,
        seed: 5,
        lead_in_s: 2.0,
        tracks: None,
    };
    let road = road_input(&model, &params, &settings).expect("road");
    let file = simulate_on(&model, &requests, &road).expect("simulates");
    let indices: Vec<usize> = requests.iter().map(|r| r.index).collect();
    let mut stepper = GeneratedStepper::<TractorSemitrailer, 9, 6, 16>::new(
        &TractorSemitrailerParams::default(),
        &indices,
        1.0 / settings.rate_hz,
    )
    .expect("steps");
    let compiled = assert_steps_as_file(&mut stepper, &file, &road);
    assert_eq!(compiled.outputs.len(), 16);
}

ridegen::model!(NonlinearTruck, "tests/models/nonlinear_truck.yaml");

/// The nonlinear time domain on a compiled model: the generated elements (rows and laws
/// evaluated by the generated code, stepped by the runtime's fixed-size active set) against
/// the model file's dense stepping, on a road rough enough that every element leaves its
/// linear law: the same histories to 1e-9 of each output's r.m.s. and the same fraction of
/// time in each nonlinear state.
#[test]
fn a_compiled_nonlinear_model_steps_as_its_model_file() {
    use ridegen::runtime::road::RoadProfile;
    use ridegen_analysis::response::default_requests;
    use ridegen_analysis::simulate::{GeneratedStepper, SimulationSettings, road_input, simulate_on};
    let d = load(Path::new("tests/models/nonlinear_truck.yaml"));
    assert_eq!(d.nonlinear.len(), 7);
    let params = d.model.default_parameters();
    let model = InterpretedModel::new(&d, &params).expect("evaluates");
    let requests = default_requests(&model);
    let settings = SimulationSettings {
        road: RoadProfile::parse("iso8608:D").expect("road"),
        speed_mps: 60.0 / 3.6,
        duration_s: 10.0,
        rate_hz: 1000.0,
        seed: 3,
        lead_in_s: 1.0,
        tracks: None,
    };
    let road = road_input(&model, &params, &settings).expect("road");
    let file = simulate_on(&model, &requests, &road).expect("simulates");
    let indices: Vec<usize> = requests.iter().map(|r| r.index).collect();
    let mut stepper = GeneratedStepper::<NonlinearTruck, 4, 2, 6, 7>::new(
        &NonlinearTruckParams::default(),
        &indices,
        1.0 / settings.rate_hz,
    )
    .expect("steps");
    let compiled = assert_steps_as_file(&mut stepper, &file, &road);
    assert_eq!(compiled.nonlinear.len(), 7);
    for (a, b) in compiled.nonlinear.iter().zip(&file.nonlinear) {
        assert_eq!((a.element.as_str(), a.state), (b.element.as_str(), b.state));
        // At most one sample apart (a value within rounding of a breakpoint).
        let samples = compiled.outputs[0].raw.len() as f64;
        assert!(
            (a.fraction - b.fraction).abs() <= 1.0 / samples,
            "{} {}",
            a.element,
            a.state
        );
        assert!(
            a.fraction > 0.0 && a.fraction < 1.0,
            "{} {}: {}",
            a.element,
            a.state,
            a.fraction
        );
    }
}

ridegen::model!(ArticulatedNonlinear, "tests/models/articulated_nonlinear.yaml");

/// A compiled model's joint forces in a nonlinear run: the generated `output_corrections`
/// (each element's share of the fifth wheel's multiplier) equal the model file's to 1e-12,
/// and the compiled run steps as the file's on a road on which the trailer's stops and its
/// asymmetric damper leave their linear laws. The histories agree to 1e-7 of each output's
/// r.m.s. — every output, the linear ones too: the stiff stops amplify the rounding
/// differences of the two recurrences (a precomputed inverse against a solve per step); a
/// missing or wrong correction would miss by the order of the force itself.
#[test]
fn a_compiled_nonlinear_joint_force_steps_as_its_model_file() {
    use ridegen::runtime::Nonlinear;
    use ridegen::runtime::road::RoadProfile;
    use ridegen_analysis::response::default_requests;
    use ridegen_analysis::simulate::{
        GeneratedStepper, SimulationSettings, output_corrections, road_input, simulate_on,
    };
    let d = load(Path::new("tests/models/articulated_nonlinear.yaml"));
    assert_eq!(d.nonlinear.len(), 6);
    let params = d.model.default_parameters();
    let model = InterpretedModel::new(&d, &params).expect("evaluates");
    let gains = ArticulatedNonlinear::output_corrections(&ArticulatedNonlinearParams::default());
    let mut joint_gains = 0;
    for o in 0..d.outputs.len() {
        let file: Vec<(usize, f64)> = output_corrections(&model, o);
        for e in 0..d.nonlinear.len() {
            let want = file.iter().find(|(k, _)| *k == e).map_or(0.0, |(_, g)| *g);
            assert!(
                (gains[(o, e)] - want).abs() <= 1e-12 * want.abs().max(1.0),
                "output {o} element {e}: {} vs {want}",
                gains[(o, e)]
            );
        }
        if d.outputs[o].name.starts_with("fifth_wheel") {
            joint_gains += file.len();
        }
    }
    assert!(
        joint_gains >= 3,
        "the trailer's damper and stops reach the fifth wheel"
    );
    let requests = default_requests(&model);
    let settings = SimulationSettings {
        road: RoadProfile::parse("iso8608:C").expect("road"),
        speed_mps: 60.0 / 3.6,
        duration_s: 4.0,
        rate_hz: 1000.0,
        seed: 7,
        lead_in_s: 1.0,
        tracks: None,
    };
    let road = road_input(&model, &params, &settings).expect("road");
    let file = simulate_on(&model, &requests, &road).expect("simulates");
    // The trailer's damper and stops leave their linear laws.
    for e in file
        .nonlinear
        .iter()
        .filter(|e| e.element == "tandem" && e.state != "airborne")
    {
        assert!(e.fraction > 0.0, "{} {} never", e.element, e.state);
    }
    let indices: Vec<usize> = requests.iter().map(|r| r.index).collect();
    let mut stepper = GeneratedStepper::<ArticulatedNonlinear, 6, 3, 9, 6>::new(
        &ArticulatedNonlinearParams::default(),
        &indices,
        1.0 / settings.rate_hz,
    )
    .expect("steps");
    assert_steps_as_file_to(&mut stepper, &file, &road, 1e-7);
}
