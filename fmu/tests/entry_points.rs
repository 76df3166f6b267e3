//! The FMI 3.0 entry points called directly, as an importer calls them: instantiation from a
//! resources folder, inputs, steps, outputs — against `simulate_on` (the `ridegen simulate`
//! loop) on the same histories and against the factor-and-solve reference `DynamicNewmark`
//! for a parameter changed mid-run; and the error paths, which return `fmi3Error` and leave
//! the instance usable.

use nalgebra::DVector;
use ridegen_analysis::interpreted::InterpretedModel;
use ridegen_analysis::response::{OutputRequest, contact_offsets};
use ridegen_analysis::simulate::{DynamicNewmark, RoadInput, simulate_on};
use ridegen_fmu::abi::{self, ERROR, OK};
use ridegen_fmu::description::{instantiation_token, start_values};
use ridegen_fmu::instance::{MODEL_FILE, STARTS_FILE};
use ridegen_fmu::variables::{Role, Variables};
use ridegen_model_spec::derive::{Derivation, derive};
use ridegen_model_spec::spec::{Model, ParameterSet, load_file};
use std::ffi::{CStr, CString, c_char, c_void};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

fn model_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../models").join(name)
}

/// Messages the instance logged (the instance environment points at it).
type Log = Mutex<Vec<String>>;

unsafe extern "C" fn logger(env: *mut c_void, status: i32, _category: *const c_char, message: *const c_char) {
    let log = unsafe { &*(env as *const Log) };
    let text = unsafe { CStr::from_ptr(message) }.to_string_lossy().into_owned();
    log.lock().unwrap().push(format!("[{status}] {text}"));
}

/// A resources folder as `ridegen fmu` writes it, and its token.
fn resources(model: &str, params: &ParameterSet) -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    let yaml = std::fs::read(model_path(model)).unwrap();
    let starts = start_values(params);
    std::fs::write(dir.path().join(MODEL_FILE), &yaml).unwrap();
    std::fs::write(dir.path().join(STARTS_FILE), &starts).unwrap();
    let token = instantiation_token(&yaml, starts.as_bytes());
    (dir, token)
}

struct Fmu {
    ptr: *mut c_void,
    log: Box<Log>,
}

impl Fmu {
    fn new(dir: &Path, token: &str) -> Result<Fmu, Vec<String>> {
        let log: Box<Log> = Box::default();
        let name = CString::new("test").unwrap();
        let token = CString::new(token).unwrap();
        let path = CString::new(format!("{}/", dir.display())).unwrap();
        let ptr = unsafe {
            abi::fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                path.as_ptr(),
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                &*log as *const Log as *mut c_void,
                Some(logger),
                std::ptr::null(),
            )
        };
        if ptr.is_null() {
            Err(log.lock().unwrap().clone())
        } else {
            Ok(Fmu { ptr, log })
        }
    }
    fn set(&self, vrs: &[u32], values: &[f64]) -> i32 {
        unsafe { abi::fmi3SetFloat64(self.ptr, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len()) }
    }
    fn get(&self, vrs: &[u32]) -> Result<Vec<f64>, i32> {
        let mut out = vec![f64::NAN; vrs.len()];
        let s =
            unsafe { abi::fmi3GetFloat64(self.ptr, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) };
        if s == OK { Ok(out) } else { Err(s) }
    }
    fn init(&self, start: f64) -> i32 {
        unsafe { abi::fmi3EnterInitializationMode(self.ptr, false, 0.0, start, false, 0.0) }
    }
    fn exit_init(&self) -> i32 {
        unsafe { abi::fmi3ExitInitializationMode(self.ptr) }
    }
    fn step(&self, t: f64, h: f64) -> i32 {
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
        let s = unsafe {
            abi::fmi3DoStep(
                self.ptr,
                t,
                h,
                false,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        if s == OK {
            assert!(!event && !terminate && !early);
            assert_eq!(last, t + h);
        }
        s
    }
    fn last_message(&self) -> String {
        self.log.lock().unwrap().last().cloned().unwrap_or_default()
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe {
            abi::fmi3Terminate(self.ptr);
            abi::fmi3FreeInstance(self.ptr);
        }
    }
}

fn load(name: &str) -> (Model, Derivation) {
    let model = load_file(&model_path(name)).expect("loads");
    let d = derive(&model).expect("derives");
    (model, d)
}

/// Smooth, different histories per contact (three sines each): `r` and its exact rate.
fn histories(contacts: usize, samples: usize, rate: f64) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let wave = |j: usize, t: f64| {
        let mut r = 0.0;
        let mut rd = 0.0;
        for (a, f, p) in [(0.01, 1.3, 0.2), (0.004, 4.7, 1.1), (0.001, 11.0, 2.9)] {
            let (w, ph) = (
                2.0 * std::f64::consts::PI * f * (1.0 + 0.07 * j as f64),
                p + j as f64,
            );
            r += a * (w * t + ph).sin();
            rd += a * w * (w * t + ph).cos();
        }
        (r, rd)
    };
    (0..contacts)
        .map(|j| (0..samples).map(|i| wave(j, i as f64 / rate)).unzip())
        .unzip()
}

fn vrs_of(v: &Variables, pick: impl Fn(Role) -> bool) -> Vec<u32> {
    v.list
        .iter()
        .filter(|x| pick(x.role))
        .map(|x| x.value_reference)
        .collect()
}

/// The FMU driven as an importer that sets the inputs at each communication point and then
/// reads the outputs: every output at every sample equals `simulate_on`'s raw history on the
/// same histories to 1e-9 of the output's r.m.s.; the same with a parameter changed at
/// initialisation (a `--set` done through FMI).
#[test]
fn the_fmu_steps_as_simulate_on_the_same_histories() {
    for (file, set) in [
        ("tractor_semitrailer.yaml", None),
        ("tractor_suspended_cab.yaml", None),
        ("quarter_car.yaml", Some(("m_s", 400.0))),
    ] {
        let (model, d) = load(file);
        let defaults = model.default_parameters();
        let (dir, token) = resources(file, &defaults);
        let fmu = Fmu::new(dir.path(), &token).expect("instantiates");
        let vars = Variables::of(&model, &d).unwrap();
        let inputs = vrs_of(&vars, |r| {
            matches!(r, Role::Elevation(_) | Role::ElevationRate(_))
        });
        let outputs = vrs_of(&vars, |r| matches!(r, Role::Output(_)));
        let (rate, samples) = (400.0, 1200);
        let (elev, vel) = histories(d.inputs.len(), samples, rate);
        let u = |i: usize| -> Vec<f64> { elev.iter().chain(&vel).map(|s| s[i]).collect() };

        let mut params = defaults.clone();
        assert_eq!(fmu.init(0.0), OK);
        if let Some((name, value)) = set {
            params.set(name, value).unwrap();
            let vr = vars.list.iter().find(|v| v.name == name).unwrap().value_reference;
            assert_eq!(fmu.set(&[vr], &[value]), OK);
        }
        assert_eq!(fmu.set(&inputs, &u(0)), OK);
        assert_eq!(fmu.exit_init(), OK);
        let h = 1.0 / rate;
        let mut got = vec![fmu.get(&outputs).unwrap()];
        for i in 1..samples {
            assert_eq!(fmu.step((i - 1) as f64 * h, h), OK, "{}", fmu.last_message());
            assert_eq!(fmu.set(&inputs, &u(i)), OK);
            got.push(fmu.get(&outputs).unwrap());
        }

        let im = InterpretedModel::new(&d, &params).unwrap();
        let requests: Vec<OutputRequest> = (0..d.outputs.len())
            .map(|index| OutputRequest {
                index,
                weighting: None,
            })
            .collect();
        let contacts = contact_offsets(&d.model, &params).unwrap();
        let road = RoadInput::from_histories(contacts, elev.clone(), vel.clone(), rate).unwrap();
        let sim = simulate_on(&im, &requests, &road).unwrap();
        let mut worst = 0.0_f64;
        for (k, o) in sim.outputs.iter().enumerate() {
            assert!(o.metrics.rms > 0.0, "{file}: {} is silent", o.name);
            assert_eq!(o.raw.len(), got.len());
            for (i, (row, &want)) in got.iter().zip(&o.raw).enumerate() {
                let e = (row[k] - want).abs() / o.metrics.rms;
                // NaN fails this comparison.
                assert!(
                    e <= 1e-9,
                    "{file}: {} at sample {i}: FMU {} vs simulate {}",
                    o.name,
                    row[k],
                    want
                );
                worst = worst.max(e);
            }
        }
        eprintln!("{file}: worst |FMU - simulate| / rms = {worst:e}");
    }
}

/// A tunable parameter changed in step mode takes effect in the step that ends at the current
/// communication point, from the committed displacements and velocities with the acceleration
/// made consistent: the outputs equal the factor-and-solve reference doing exactly that.
#[test]
fn a_parameter_changed_while_stepping_continues_from_the_state() {
    let file = "tractor_semitrailer.yaml";
    let (model, d) = load(file);
    let defaults = model.default_parameters();
    let (dir, token) = resources(file, &defaults);
    let fmu = Fmu::new(dir.path(), &token).expect("instantiates");
    let vars = Variables::of(&model, &d).unwrap();
    let inputs = vrs_of(&vars, |r| {
        matches!(r, Role::Elevation(_) | Role::ElevationRate(_))
    });
    let outputs = vrs_of(&vars, |r| matches!(r, Role::Output(_)));
    let (rate, samples, change_at) = (500.0, 1000, 400);
    let (elev, vel) = histories(d.inputs.len(), samples, rate);
    let nr = d.inputs.len();
    let name = &model.parameters[0].name;
    let vr = vars
        .list
        .iter()
        .find(|v| &v.name == name)
        .unwrap()
        .value_reference;
    let changed_value = defaults.values()[0] * 1.5;
    let mut changed = defaults.clone();
    changed.set(name, changed_value).unwrap();

    assert_eq!(fmu.init(0.0), OK);
    let h = 1.0 / rate;
    let mut got = Vec::new();
    for i in 0..samples {
        if i == 0 {
            assert_eq!(
                fmu.set(
                    &inputs,
                    &elev.iter().chain(&vel).map(|s| s[0]).collect::<Vec<_>>()
                ),
                OK
            );
            assert_eq!(fmu.exit_init(), OK);
        } else {
            assert_eq!(fmu.step((i - 1) as f64 * h, h), OK);
            if i == change_at {
                assert_eq!(fmu.set(&[vr], &[changed_value]), OK);
                assert_eq!(fmu.get(&[vr]).unwrap(), vec![changed_value]);
            }
            let u: Vec<f64> = elev.iter().chain(&vel).map(|s| s[i]).collect();
            assert_eq!(fmu.set(&inputs, &u), OK);
        }
        got.push(fmu.get(&outputs).unwrap());
    }

    let (a, b) = (
        InterpretedModel::new(&d, &defaults).unwrap(),
        InterpretedModel::new(&d, &changed).unwrap(),
    );
    let n = a.mass.nrows();
    let mut reference = DynamicNewmark::new(&a, h).unwrap();
    let (mut r, mut rd) = (DVector::zeros(nr), DVector::zeros(nr));
    let mut scale = vec![0.0_f64; d.outputs.len()];
    let mut expected = Vec::new();
    for i in 0..samples {
        let (r_prev, rd_prev) = (r.clone(), rd.clone());
        for j in 0..nr {
            r[j] = elev[j][i];
            rd[j] = vel[j][i];
        }
        if i == 0 {
            reference.set_state(DVector::zeros(n), DVector::zeros(n), &r, &rd);
        } else {
            if i == change_at {
                let (q, v) = (reference.q.clone(), reference.v.clone());
                reference = DynamicNewmark::new(&b, h).unwrap();
                reference.set_state(q, v, &r_prev, &rd_prev);
            }
            reference.advance(&r, &rd);
        }
        let m = if i < change_at { &a } else { &b };
        let y: Vec<f64> = m
            .numeric
            .outputs
            .iter()
            .map(|row| {
                (0..n)
                    .map(|c| {
                        row.displacement[c] * reference.q[c]
                            + row.velocity[c] * reference.v[c]
                            + row.acceleration[c] * reference.a[c]
                    })
                    .sum::<f64>()
                    + (0..nr)
                        .map(|j| row.road[j] * r[j] + row.road_rate[j] * rd[j])
                        .sum::<f64>()
            })
            .collect();
        for (s, y) in scale.iter_mut().zip(&y) {
            *s = s.max(y.abs());
        }
        expected.push(y);
    }
    let mut differs = false;
    for i in 0..samples {
        for k in 0..d.outputs.len() {
            let e = (got[i][k] - expected[i][k]).abs() / scale[k];
            assert!(
                e <= 1e-9,
                "{} at sample {i}: FMU {} vs reference {}",
                d.outputs[k].name,
                got[i][k],
                expected[i][k]
            );
        }
        differs |= i >= change_at && got[i] != got[change_at - 1];
    }
    assert!(differs);
    // Without the change the run differs after it: the change had an effect.
    let last = &got[samples - 1];
    let unchanged_model_output = {
        let sim_defaults = InterpretedModel::new(&d, &defaults).unwrap();
        let requests: Vec<OutputRequest> = (0..d.outputs.len())
            .map(|index| OutputRequest {
                index,
                weighting: None,
            })
            .collect();
        let road = RoadInput::from_histories(contact_offsets(&d.model, &defaults).unwrap(), elev, vel, rate)
            .unwrap();
        simulate_on(&sim_defaults, &requests, &road).unwrap()
    };
    assert!(
        unchanged_model_output
            .outputs
            .iter()
            .enumerate()
            .any(|(k, o)| (o.raw[samples - 1] - last[k]).abs() > 1e-6 * o.metrics.rms),
        "the parameter change left every output as it was"
    );
}

/// Every misuse returns fmi3Error (or a null instance) with a logged reason, never a panic,
/// and the instance keeps working afterwards.
#[test]
fn misuse_is_an_error_not_a_panic() {
    let file = "quarter_car.yaml";
    let (model, d) = load(file);
    let defaults = model.default_parameters();
    let (dir, token) = resources(file, &defaults);

    // Instantiation: wrong token, missing resources, edited resources.
    let e = Fmu::new(dir.path(), "{ridegen-0000000000000000}")
        .err()
        .expect("refused");
    assert!(e.iter().any(|m| m.contains("does not match")), "{e:?}");
    let e = Fmu::new(&dir.path().join("nowhere"), &token)
        .err()
        .expect("refused");
    assert!(e.iter().any(|m| m.contains("cannot read")), "{e:?}");
    let edited = tempfile::tempdir().unwrap();
    std::fs::write(edited.path().join(MODEL_FILE), "model: [").unwrap();
    std::fs::write(edited.path().join(STARTS_FILE), "").unwrap();
    let edited_token = instantiation_token(b"model: [", b"");
    let e = Fmu::new(edited.path(), &edited_token).err().expect("refused");
    assert!(e.iter().any(|m| m.contains("model.yaml")), "{e:?}");
    let null = unsafe {
        abi::fmi3InstantiateCoSimulation(
            std::ptr::null(),
            std::ptr::null(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            None,
            std::ptr::null(),
        )
    };
    assert!(null.is_null());
    // A null instance.
    assert_eq!(
        unsafe {
            abi::fmi3DoStep(
                std::ptr::null_mut(),
                0.0,
                1e-3,
                false,
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
            )
        },
        ERROR
    );
    assert_eq!(
        unsafe { abi::fmi3ExitInitializationMode(std::ptr::null_mut()) },
        ERROR
    );

    let fmu = Fmu::new(dir.path(), &token).expect("instantiates");
    let vars = Variables::of(&model, &d).unwrap();
    let output = vrs_of(&vars, |r| matches!(r, Role::Output(_)))[0];
    let input = vrs_of(&vars, |r| matches!(r, Role::Elevation(_)))[0];
    let mass = vars
        .list
        .iter()
        .find(|v| v.name == "m_s")
        .unwrap()
        .value_reference;
    let unknown = vars.list.len() as u32;
    let expect_error = |status: i32, needle: &str| {
        assert_eq!(status, ERROR);
        let m = fmu.last_message();
        assert!(m.contains(needle), "expected '{needle}' in '{m}'");
    };
    expect_error(fmu.step(0.0, 1e-3), "doStep in Instantiated");
    expect_error(fmu.get(&[output]).unwrap_err(), "initialization mode");
    expect_error(fmu.set(&[output], &[1.0]), "cannot be set");
    expect_error(fmu.set(&[0], &[1.0]), "cannot be set");
    expect_error(fmu.set(&[unknown], &[1.0]), "no variable");
    expect_error(fmu.set(&[input], &[f64::NAN]), "not a finite");
    expect_error(
        unsafe { abi::fmi3SetFloat64(fmu.ptr, [input].as_ptr(), 1, [1.0, 2.0].as_ptr(), 2) },
        "2 values for 1",
    );
    expect_error(
        unsafe { abi::fmi3SetFloat64(fmu.ptr, std::ptr::null(), 1, [1.0].as_ptr(), 1) },
        "null array",
    );
    expect_error(
        unsafe { abi::fmi3GetInt32(fmu.ptr, [0].as_ptr(), 1, [0].as_mut_ptr(), 1) },
        "not provided",
    );
    expect_error(unsafe { abi::fmi3EnterStepMode(fmu.ptr) }, "not provided");
    // A mass that is not positive: refused when the model is evaluated.
    assert_eq!(fmu.init(0.0), OK);
    assert_eq!(fmu.set(&[mass], &[-1.0]), OK);
    expect_error(fmu.exit_init(), "must be positive");
    assert_eq!(fmu.set(&[mass], &[250.0]), OK);
    assert_eq!(fmu.exit_init(), OK);
    expect_error(fmu.step(1.0, 1e-3), "FMU is at t = 0");
    expect_error(fmu.step(0.0, 0.0), "not positive");
    expect_error(fmu.step(0.0, f64::INFINITY), "not positive");
    // Still usable after all of it.
    assert_eq!(fmu.set(&[input], &[0.01]), OK);
    assert_eq!(fmu.step(0.0, 1e-3), OK);
    let y = fmu.get(&[output]).unwrap();
    assert!(y[0].is_finite() && y[0] != 0.0, "{y:?}");
    assert_eq!(fmu.get(&[0]).unwrap(), vec![1e-3]);
    assert_eq!(
        unsafe { CStr::from_ptr(abi::fmi3GetVersion()) }.to_str().unwrap(),
        "3.0"
    );
}

/// The FMU refuses what `ridegen … --set` refuses, with the same message body (the one
/// validation, `Derivation::validate`), naming where the value came from: a 1e200 N/m spring
/// set through `fmi3SetFloat64` (it was refused as "the mass matrix or the effective
/// stiffness … is not positive definite"), and the same value as a start value, at
/// instantiation.
#[test]
fn a_value_set_refuses_is_refused_through_fmi_with_the_same_body() {
    let file = "tractor_semitrailer.yaml";
    let (model, d) = load(file);
    let defaults = model.default_parameters();
    let mut stiff = defaults.clone();
    stiff.set("k_1", 1e200).unwrap();
    let found = d.validate(&stiff, &ridegen_model_spec::validate::file_values);
    let body = found.first().expect("refused").message.clone();
    assert!(
        body.contains("K[1, 1]") && body.contains("k_1 = 1e200 N/m"),
        "{body}"
    );

    let (dir, token) = resources(file, &defaults);
    let fmu = Fmu::new(dir.path(), &token).expect("instantiates");
    let vars = Variables::of(&model, &d).unwrap();
    let k1 = vars
        .list
        .iter()
        .find(|v| v.name == "k_1")
        .unwrap()
        .value_reference;
    assert_eq!(fmu.init(0.0), OK);
    assert_eq!(fmu.set(&[k1], &[1e200]), OK);
    assert_eq!(fmu.exit_init(), ERROR);
    let m = fmu.last_message();
    assert!(m.contains(&format!("with fmi3SetFloat64 k_1: {body}")), "{m}");
    assert!(
        m.contains("parameters.k_1") && !m.contains("positive definite"),
        "{m}"
    );
    // Back to a usable value, the instance goes on.
    assert_eq!(fmu.set(&[k1], &[defaults.get("k_1").unwrap()]), OK);
    assert_eq!(fmu.exit_init(), OK);

    let (dir, token) = resources(file, &stiff);
    let log = Fmu::new(dir.path(), &token)
        .err()
        .expect("refused at instantiation");
    let m = log.join("\n");
    assert!(m.contains(&body) && m.contains("the start value of k_1"), "{m}");
}
