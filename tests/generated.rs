//! Generated (compile-time) models against the interpreted path, and the specialised
//! dynamic-stiffness solver against nalgebra's generic LU.

use nalgebra::{Complex, DMatrix};
use ridegen::runtime::Model;
use ridegen::runtime::float::max_nan;
use ridegen::runtime::frequency::{
    factor_dynamic_dense, input_vector, solve_dynamic_dense, solve_dynamic_lu, solve_factored_dense,
};
use ridegen::runtime::model::DynamicFactor;
use ridegen_analysis::interpreted::InterpretedModel;
use ridegen_model_spec::derive::derive;
use ridegen_model_spec::spec::{ParameterSet, load_file};

ridegen::model!(QuarterCar, "models/quarter_car.yaml");
ridegen::model!(TractorSemitrailer, "models/tractor_semitrailer.yaml");
ridegen::model!(TractorSuspendedCab, "models/tractor_suspended_cab.yaml");
ridegen::model!(ArticulatedOutputs, "tests/models/articulated_outputs.yaml");
ridegen::model!(TractorSemitrailer3d, "models/tractor_semitrailer_3d.yaml");
ridegen::model!(RigidTruckCab3d, "models/rigid_truck_cab_3d.yaml");
ridegen::model!(
    Inline,
    yaml = "model: inline\nparameters:\n  m: {value: 1, unit: kg, source: test}\n  k: {value: 4, unit: N/m, source: test}\n  kt: {value: 40, unit: N/m, source: test}\n  mu: {value: 0.1, unit: kg, source: test}\nbodies:\n  b: {mass: m, motions: [bounce]}\naxles:\n  w: {body: b, x: 0, mass: mu, suspension: {stiffness: k}, tire: {stiffness: kt}}\n"
);

#[path = "common/lcg.rs"]
mod lcg;
use lcg::Lcg;

fn assert_close(a: &[f64], b: &[f64], rel: f64, what: &str) {
    let scale = b.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(1e-300);
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= rel * scale,
            "{what}[{i}]: generated {x} vs interpreted {y}"
        );
    }
}

fn check_model<T: Model<N, R, O>, const N: usize, const R: usize, const O: usize>(
    file: &str,
    set: impl Fn(&mut T::Params, &str, f64),
    get: impl Fn(&T::Params, &str) -> f64,
) where
    nalgebra::Const<N>: nalgebra::DimMin<nalgebra::Const<N>, Output = nalgebra::Const<N>>,
{
    let model = load_file(std::path::Path::new(file)).expect("bundled model loads");
    let d = derive(&model).expect("derives");
    assert_eq!(
        T::COORDINATES.to_vec(),
        d.coordinates.iter().map(|c| c.name.as_str()).collect::<Vec<_>>()
    );
    let mut rng = Lcg(0x5eed ^ N as u64);
    for trial in 0..5 {
        let mut params = T::Params::default();
        let mut set_i: ParameterSet = model.default_parameters();
        for name in set_i.names().to_vec() {
            let default = get(&params, &name);
            let v = if trial == 0 {
                default
            } else {
                default * (0.7 + 0.6 * rng.next())
            };
            set(&mut params, &name, v);
            set_i.set(&name, v).expect("known parameter");
        }
        let interp = InterpretedModel::new(&d, &set_i).expect("evaluates");
        let generated = T::matrices(&params);
        // The fused effective force (Newmark's right-hand side) against the dense products,
        // random states, road rates and coefficients (every term present).
        {
            // Its own generator, so the parameter draws above and below are unchanged.
            let mut rng = Lcg(0xf0ce ^ N as u64);
            let mut vec_n = || nalgebra::SVector::<f64, N>::from_fn(|_, _| rng.next() - 0.5);
            let (q, v, a) = (vec_n(), vec_n(), vec_n());
            let r: [f64; R] = core::array::from_fn(|_| rng.next() - 0.5);
            let rd: [f64; R] = core::array::from_fn(|_| rng.next() - 0.5);
            let m = [1e6 * rng.next(), 1e3 * rng.next(), 1.0 + rng.next()];
            let c = [1e3 * rng.next(), 1.0 + rng.next(), rng.next() - 0.5];
            let fast = T::effective_force(&generated, &m, &c, &q, &v, &a, &r, &rd);
            let direct = generated.input_stiffness * nalgebra::SVector::<f64, R>::from(r)
                + generated.input_damping * nalgebra::SVector::<f64, R>::from(rd)
                + generated.mass * (q * m[0] + v * m[1] + a * m[2])
                + generated.damping * (q * c[0] + v * c[1] + a * c[2]);
            assert!(
                (fast - direct).norm() <= 1e-12 * direct.norm(),
                "{file}: effective force {fast} vs {direct}"
            );
        }
        let flat = |m: &DMatrix<f64>| m.transpose().as_slice().to_vec();
        let flat_s = |m: &[f64], r: usize, c: usize| {
            DMatrix::from_column_slice(r, c, m)
                .transpose()
                .as_slice()
                .to_vec()
        };
        assert_close(
            &flat_s(generated.mass.as_slice(), N, N),
            &flat(&interp.mass),
            1e-12,
            "M",
        );
        assert_close(
            &flat_s(generated.damping.as_slice(), N, N),
            &flat(&interp.damping),
            1e-12,
            "C",
        );
        assert_close(
            &flat_s(generated.stiffness.as_slice(), N, N),
            &flat(&interp.stiffness),
            1e-12,
            "K",
        );
        assert_close(
            &flat_s(generated.input_stiffness.as_slice(), N, R),
            &flat(&interp.input_stiffness),
            1e-12,
            "Kq",
        );
        assert_close(
            &flat_s(generated.input_damping.as_slice(), N, R),
            &flat(&interp.input_damping),
            1e-12,
            "Cq",
        );
        let g = T::gravity_force(&params);
        assert_close(g.as_slice(), &interp.numeric.gravity_force, 1e-12, "gravity");
        let maps = T::output_maps(&params);
        for (o, row) in interp.numeric.outputs.iter().enumerate() {
            let gen_row: Vec<f64> = (0..N).map(|i| maps.acceleration[(o, i)]).collect();
            assert_close(&gen_row, &row.acceleration, 1e-12, "output acceleration");
            let gen_row: Vec<f64> = (0..N).map(|i| maps.displacement[(o, i)]).collect();
            assert_close(&gen_row, &row.displacement, 1e-12, "output displacement");
        }
        // Specialised LDLᵀ vs generic LU, 0.1–100 Hz, with delayed inputs.
        for step in 0..=60 {
            let f = 0.1 * 1000f64.powf(step as f64 / 60.0);
            let w = 2.0 * std::f64::consts::PI * f;
            let u: [Complex<f64>; R] =
                core::array::from_fn(|j| Complex::from_polar(1.0, -w * 0.37 * j as f64));
            let b = input_vector(&generated, w, &u);
            let (mut x1, mut x2) = (b, b);
            assert!(
                T::solve_dynamic(&generated, w, &mut x1),
                "specialised solve at {f} Hz"
            );
            assert!(solve_dynamic_lu(&generated, w, &mut x2), "LU solve at {f} Hz");
            let mut x3 = b;
            assert!(
                solve_dynamic_dense(&generated, w, &mut x3),
                "dense solve at {f} Hz"
            );
            for (a, c) in x3.iter().zip(x2.iter()) {
                assert!((a - c).norm() <= 1e-10 * x2.iter().fold(0.0_f64, |m, z| max_nan(m, z.norm())));
            }
            let scale = x2.iter().fold(0.0_f64, |m, z| max_nan(m, z.norm()));
            for (a, b) in x1.iter().zip(x2.iter()) {
                assert!((a - b).norm() <= 1e-10 * scale, "{file} at {f} Hz: {a} vs {b}");
            }
            // Factor once, solve with every coordinate needed, then with each single
            // coordinate needed: the needed one must still match LU (the gating skips only
            // back-substitutions nothing needed depends on).
            let mut factor = DynamicFactor::<N>::new();
            assert!(T::factor_dynamic(&generated, w, &mut factor), "factor at {f} Hz");
            let mut dense = DynamicFactor::<N>::new();
            assert!(
                factor_dynamic_dense(&generated, w, &mut dense),
                "dense factor at {f} Hz"
            );
            let mut x4 = b;
            T::solve_factored(&factor, &mut x4, &[true; N]);
            let mut x5 = b;
            solve_factored_dense(&dense, &mut x5);
            for i in 0..N {
                assert!(
                    (x4[i] - x2[i]).norm() <= 1e-10 * scale,
                    "{file} factored at {f} Hz, {i}"
                );
                assert!(
                    (x5[i] - x2[i]).norm() <= 1e-10 * scale,
                    "{file} dense factored at {f} Hz, {i}"
                );
                let mut needed = [false; N];
                needed[i] = true;
                let mut x6 = b;
                T::solve_factored(&factor, &mut x6, &needed);
                assert!(
                    (x6[i] - x2[i]).norm() <= 1e-10 * scale,
                    "{file} gated at {f} Hz, {i}"
                );
            }
        }
    }
}

#[test]
fn quarter_car_generated_matches_interpreted() {
    check_model::<QuarterCar, 2, 1, 3>(
        "models/quarter_car.yaml",
        |p, n, v| p.set(n, v).expect("known"),
        |p, n| p.get(n).expect("known"),
    );
}

#[test]
fn tractor_semitrailer_generated_matches_interpreted() {
    check_model::<TractorSemitrailer, 9, 6, 16>(
        "models/tractor_semitrailer.yaml",
        |p, n, v| p.set(n, v).expect("known"),
        |p, n| p.get(n).expect("known"),
    );
}

#[test]
fn suspended_cab_generated_matches_interpreted() {
    check_model::<TractorSuspendedCab, 12, 6, 19>(
        "models/tractor_suspended_cab.yaml",
        |p, n, v| p.set(n, v).expect("known"),
        |p, n| p.get(n).expect("known"),
    );
}

/// Three-dimensional models (roll, beam axles, two tracks, anti-roll bars) through the
/// generated solver.
#[test]
fn three_dimensional_models_generated_match_interpreted() {
    check_model::<TractorSemitrailer3d, 16, 12, 17>(
        "models/tractor_semitrailer_3d.yaml",
        |p, n, v| p.set(n, v).expect("known"),
        |p, n| p.get(n).expect("known"),
    );
    check_model::<RigidTruckCab3d, 10, 4, 8>(
        "models/rigid_truck_cab_3d.yaml",
        |p, n, v| p.set(n, v).expect("known"),
        |p, n| p.get(n).expect("known"),
    );
}

/// Joint forces, pitch acceleration, articulation, relative displacement and suspension
/// velocities (by damper and by spring) through the generated solver.
#[test]
fn joint_force_and_rotational_outputs_generated_match_interpreted() {
    check_model::<ArticulatedOutputs, 6, 3, 10>(
        "tests/models/articulated_outputs.yaml",
        |p, n, v| p.set(n, v).expect("known"),
        |p, n| p.get(n).expect("known"),
    );
}

#[test]
fn generated_constants_and_setters() {
    assert_eq!(TractorSemitrailer::DOF, 9);
    assert_eq!(TractorSemitrailer::INPUTS, 6);
    assert_eq!(
        <TractorSemitrailer as Model<9, 6, 16>>::OUTPUTS[0],
        "driver_seat_vertical"
    );
    let mut p = TractorSemitrailerParams::default();
    assert_eq!(p.m_s, 33400.0);
    p.set("m_s", 17790.0).expect("m_s exists");
    assert_eq!(p.get("m_s"), Some(17790.0));
    assert!(p.set("m_q", 1.0).is_err());
    assert_eq!(InlineParams::NAMES, ["m", "k", "kt", "mu", "g"]);
    // Inline model: K = [[k, -k], [-k, k + kt]].
    let k = Inline::stiffness(&InlineParams::default());
    assert_eq!((k[(0, 0)], k[(0, 1)], k[(1, 1)]), (4.0, -4.0, 44.0));
}

#[test]
fn fixed_size_modes_match_interpreted() {
    let model = load_file(std::path::Path::new("models/tractor_semitrailer.yaml")).expect("loads");
    let d = derive(&model).expect("derives");
    let interp = InterpretedModel::new(&d, &model.default_parameters()).expect("evaluates");
    let reference = interp.modes().expect("modes");
    let mats = TractorSemitrailer::matrices(&TractorSemitrailerParams::default());
    let (omega, shapes) = TractorSemitrailer::undamped_modes(&mats).expect("M positive definite");
    for (i, m) in reference.iter().enumerate() {
        let f = omega[i] / (2.0 * std::f64::consts::PI);
        assert!(
            (f - m.undamped_hz).abs() <= 1e-9 * m.undamped_hz,
            "mode {i}: {f} vs {}",
            m.undamped_hz
        );
    }
    // M-orthonormal shapes.
    let gram = shapes.transpose() * mats.mass * shapes;
    assert!((gram - nalgebra::SMatrix::<f64, 9, 9>::identity()).norm() < 1e-9);
    // Poles: every fixed-size pole is one of the dynamic-size ones.
    let poles = TractorSemitrailer::poles(&mats).expect("poles");
    let dyn_poles =
        ridegen::runtime::modes::state_space_poles(&interp.mass, &interp.damping, &interp.stiffness)
            .expect("poles");
    for p in poles {
        let best = dyn_poles
            .iter()
            .map(|q| (q - p).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(best <= 1e-7 * p.norm(), "pole {p} not found (closest {best})");
    }
}

/// The same model with the runtime's dense default operators (no generated overrides).
struct DenseTractor;
impl Model<9, 6, 16> for DenseTractor {
    type Params = TractorSemitrailerParams;
    const NAME: &'static str = "dense";
    const COORDINATES: [&'static str; 9] = <TractorSemitrailer as Model<9, 6, 16>>::COORDINATES;
    const INPUTS: [&'static str; 6] = <TractorSemitrailer as Model<9, 6, 16>>::INPUTS;
    const OUTPUTS: [&'static str; 16] = <TractorSemitrailer as Model<9, 6, 16>>::OUTPUTS;
    fn matrices(p: &Self::Params) -> ridegen::runtime::Matrices<9, 6> {
        TractorSemitrailer::matrices(p)
    }
    fn output_maps(p: &Self::Params) -> ridegen::runtime::OutputMaps<9, 6, 16> {
        TractorSemitrailer::output_maps(p)
    }
    fn gravity_force(p: &Self::Params) -> nalgebra::SVector<f64, 9> {
        TractorSemitrailer::gravity_force(p)
    }
}

/// Road offsets of the six contacts behind the front one, from the default geometry (m).
const BEHIND: [f64; 6] = [0.0, 3.153, 4.553, 9.512, 10.912, 12.312];

#[test]
fn generated_time_stepping_matches_the_dense_operators() {
    use ridegen::runtime::time::Newmark;
    let p = TractorSemitrailerParams::default();
    let mats = TractorSemitrailer::matrices(&p);
    let maps = TractorSemitrailer::output_maps(&p);
    let mut sparse = Newmark::<TractorSemitrailer, 9, 6, 16>::new(&mats, 1e-3).expect("integrator");
    let mut dense = Newmark::<DenseTractor, 9, 6, 16>::new(&mats, 1e-3).expect("integrator");
    let speed = 50.0 / 3.6;
    let mut worst = 0.0_f64;
    let mut scale = 0.0_f64;
    for n in 0..5000 {
        let t = n as f64 * 1e-3;
        let r: [f64; 6] = core::array::from_fn(|j| 0.005 * (9.0 * (t - BEHIND[j] / speed)).sin().max(0.0));
        sparse.advance(&r, &[0.0; 6]);
        dense.advance(&r, &[0.0; 6]);
        for o in 0..16 {
            let (a, b) = (
                sparse.output(&maps, o, &r, &[0.0; 6]),
                dense.output(&maps, o, &r, &[0.0; 6]),
            );
            worst = max_nan(worst, (a - b).abs());
            scale = max_nan(scale, b.abs());
        }
    }
    assert!(
        worst <= 1e-9 * scale,
        "generated vs dense stepping: {worst} of {scale}"
    );
}

/// The generated fused effective force (Newmark's right-hand side) against the dense default
/// composition of input force, M and C products, for arbitrary states, road rates and
/// coefficients (every term non-zero, so a dropped or misplaced entry shows).
#[test]
fn generated_effective_force_matches_the_dense_operators() {
    let p = TractorSemitrailerParams::default();
    let mats = TractorSemitrailer::matrices(&p);
    let vec = |s: f64| nalgebra::SVector::<f64, 9>::from_fn(|i, _| (s * (i as f64 + 1.0)).sin());
    for (n, (m, c)) in [
        ([4e6, 4e3, 1.0], [2e3, 1.0, 0.0]),
        ([1.5, -2.0, 0.25], [0.5, 3.0, -1.25]),
    ]
    .into_iter()
    .enumerate()
    {
        let s = 0.3 + n as f64;
        let (q, v, a) = (vec(s) * 1e-2, vec(2.0 * s) * 1e-1, vec(3.0 * s));
        let r: [f64; 6] = core::array::from_fn(|j| 1e-3 * (j as f64 + s).cos());
        let rd: [f64; 6] = core::array::from_fn(|j| 1e-2 * (j as f64 - s).sin());
        let fast = TractorSemitrailer::effective_force(&mats, &m, &c, &q, &v, &a, &r, &rd);
        let dense = DenseTractor::effective_force(&mats, &m, &c, &q, &v, &a, &r, &rd);
        let direct = mats.input_stiffness * nalgebra::SVector::<f64, 6>::from(r)
            + mats.input_damping * nalgebra::SVector::<f64, 6>::from(rd)
            + mats.mass * (q * m[0] + v * m[1] + a * m[2])
            + mats.damping * (q * c[0] + v * c[1] + a * c[2]);
        assert!(
            (fast - dense).norm() <= 1e-13 * dense.norm(),
            "case {n}: {fast} vs {dense}"
        );
        assert!((dense - direct).norm() <= 1e-13 * direct.norm(), "case {n}");
    }
}

/// Frequency domain against time domain: the steady-state amplitude of the seat acceleration
/// under a sinusoidal road (delayed per contact) equals |H(f)| from the transfer function.
#[test]
fn time_domain_steady_state_matches_the_transfer_function() {
    use ridegen::runtime::frequency::{OutputSelection, response_selected};
    use ridegen::runtime::time::Newmark;
    let p = TractorSemitrailerParams::default();
    let mats = TractorSemitrailer::matrices(&p);
    let maps = TractorSemitrailer::output_maps(&p);
    let speed = 60.0 / 3.6;
    for f in [1.5, 3.0, 8.0] {
        let w = 2.0 * std::f64::consts::PI * f;
        let u: [Complex<f64>; 6] = core::array::from_fn(|j| Complex::from_polar(1.0, -w * BEHIND[j] / speed));
        let h = response_selected::<TractorSemitrailer, 9, 6, 16, 1>(
            &mats,
            &maps,
            w,
            &u,
            &OutputSelection::new(&maps, [0]),
        )
        .expect("solves")[0];
        let dt = 2e-4;
        let mut sim = Newmark::<TractorSemitrailer, 9, 6, 16>::new(&mats, dt).expect("integrator");
        let amp = 1e-3;
        let (settle, record) = (30.0, 10.0 / f);
        let mut peak = 0.0_f64;
        let steps = ((settle + record) / dt) as usize;
        for n in 1..=steps {
            let t = n as f64 * dt;
            let r: [f64; 6] = core::array::from_fn(|j| amp * (w * (t - BEHIND[j] / speed)).sin());
            let rd: [f64; 6] = core::array::from_fn(|j| amp * w * (w * (t - BEHIND[j] / speed)).cos());
            sim.advance(&r, &rd);
            if t > settle {
                peak = max_nan(peak, sim.output(&maps, 0, &r, &rd).abs());
            }
        }
        let expected = amp * h.norm();
        assert!(
            (peak - expected).abs() <= 0.01 * expected,
            "{f} Hz: time domain {peak}, |H| {expected}"
        );
    }
}

#[test]
fn generated_static_deflection_matches_interpreted() {
    let model = load_file(std::path::Path::new("models/tractor_semitrailer.yaml")).expect("loads");
    let d = derive(&model).expect("derives");
    let interp = InterpretedModel::new(&d, &model.default_parameters()).expect("evaluates");
    let expected = interp.static_equilibrium().expect("equilibrium");
    let q = TractorSemitrailer::static_deflection(&TractorSemitrailerParams::default())
        .expect("K positive definite");
    for (i, (name, v)) in expected.deflections.iter().enumerate() {
        assert!(
            (q[i] - v).abs() <= 1e-12 * v.abs().max(1e-3),
            "{name}: {} vs {v}",
            q[i]
        );
    }
}
