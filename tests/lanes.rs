//! The four-lane (SIMD across frequencies) generated kernels against the scalar generated
//! solver, lane by lane: factor, right-hand side, solve and outputs of the bundled models, in
//! both instantiations (AVX2 where the CPU has it, and the plain baseline build), the
//! runtime's lane-by-lane defaults of a hand-written model, and the engine's block loop on
//! [`Generated`] including partial blocks and bad input.

use nalgebra::{Complex, SVector};
use ridegen::runtime::lanes::{self, C64x4, F64x4, Isa, LANES};
use ridegen::runtime::model::{DynamicFactor, DynamicFactorX4};
use ridegen::runtime::{Matrices, Model, OutputMaps};
use ridegen_analysis::engine::{Backend, EvalError, Generated, PhasorTable, frequency_loop};
use ridegen_model_spec::spec::ParameterSet;
use std::f64::consts::PI;

ridegen::model!(QuarterCar, "models/quarter_car.yaml");
ridegen::model!(TractorSemitrailer, "models/tractor_semitrailer.yaml");
ridegen::model!(TractorSuspendedCab, "models/tractor_suspended_cab.yaml");

const TOL: f64 = 1e-12;

/// Relative closeness that fails on NaN and infinities.
fn close(a: Complex<f64>, b: Complex<f64>, scale: f64) -> bool {
    (a - b).norm() <= TOL * scale && a.re.is_finite() && a.im.is_finite()
}

#[path = "common/lcg.rs"]
mod lcg;
use lcg::Lcg;

/// Frequencies (rad/s) of a few blocks: a low one, around the body and axle modes, high.
fn blocks() -> Vec<[f64; LANES]> {
    vec![
        [0.01, 0.5, 1.0, 2.0],
        [2.0 * PI * 1.3, 2.0 * PI * 1.31, 2.0 * PI * 2.7, 2.0 * PI * 9.5],
        [2.0 * PI * 11.0, 2.0 * PI * 23.0, 2.0 * PI * 47.0, 2.0 * PI * 80.0],
        // One frequency in every lane (a padded partial block).
        [7.0; LANES],
    ]
}

/// Every four-lane method of `T` in every lane against its scalar method at that lane's
/// frequency, for `isa`, with parameters drawn around the defaults by `set`.
fn check_lanes<T: Model<N, R, O>, const N: usize, const R: usize, const O: usize>(
    what: &str,
    isa: Isa,
    set: impl Fn(&mut T::Params, usize, f64),
) {
    let mut rng = Lcg(0x1a9e5 ^ N as u64);
    for trial in 0..4 {
        let mut params = T::Params::default();
        if trial > 0 {
            for p in 0..64 {
                set(&mut params, p, 0.7 + 0.6 * rng.next());
            }
        }
        let matrices = T::matrices(&params);
        let maps = T::output_maps(&params);
        let indices: Vec<usize> = (0..O).collect();
        for omegas in blocks() {
            let w = F64x4(omegas);
            let mut factor = DynamicFactorX4::<N>::new();
            assert!(
                T::factor_dynamic_x4(&matrices, w, &mut factor, isa),
                "{what}: factors at {omegas:?}"
            );
            let inputs: [C64x4; R] = core::array::from_fn(|_| {
                C64x4::from_lanes(core::array::from_fn(|_| {
                    Complex::from_polar(1.0, 2.0 * PI * rng.next())
                }))
            });
            let rhs = T::input_rhs_x4(&matrices, w, &inputs, isa);
            // Everything needed, then only the first coordinate (the gated back-substitution).
            let mut first = [false; N];
            first[0] = true;
            for needed in [[true; N], first] {
                let mut x = rhs;
                T::solve_factored_x4(&factor, &mut x, &needed, isa);
                let mut out = vec![C64x4::ZERO; O];
                T::outputs_x4(&maps, &indices, w, &x, &inputs, &mut out, isa);
                // The fused kernel is the three in one: the same operations.
                let mut fused = vec![C64x4::ZERO; O];
                T::respond_x4(
                    &matrices, &maps, &factor, w, &inputs, &needed, &indices, &mut fused, isa,
                );
                if needed == [true; N] {
                    assert_eq!(fused, out, "{what} {isa:?}: respond_x4");
                }
                for (l, &omega) in omegas.iter().enumerate() {
                    let mut scalar = DynamicFactor::<N>::new();
                    assert!(T::factor_dynamic(&matrices, omega, &mut scalar));
                    let u: [Complex<f64>; R] = core::array::from_fn(|j| inputs[j].lane(l));
                    let b = T::input_rhs(&matrices, omega, &u);
                    let scale = b.norm().max(1e-300);
                    for i in 0..N {
                        assert!(
                            close(rhs[i].lane(l), b[i], scale),
                            "{what} {isa:?}: rhs[{i}] lane {l}: {} vs {}",
                            rhs[i].lane(l),
                            b[i]
                        );
                    }
                    let mut xs = b;
                    T::solve_factored(&scalar, &mut xs, &needed);
                    let scale = (0..N)
                        .filter(|&i| needed[i])
                        .map(|i| xs[i].norm())
                        .fold(1e-300, f64::max);
                    for i in (0..N).filter(|&i| needed[i]) {
                        assert!(
                            close(x[i].lane(l), xs[i], scale),
                            "{what} {isa:?}: x[{i}] lane {l} at ω = {omega}: {} vs {}",
                            x[i].lane(l),
                            xs[i]
                        );
                    }
                    if needed != [true; N] {
                        continue;
                    }
                    for (o, y) in out.iter().enumerate() {
                        let ys = T::output(&maps, o, omega, &xs, &u);
                        assert!(
                            close(y.lane(l), ys, ys.norm().max(1e-300)),
                            "{what} {isa:?}: output {o} lane {l} at ω = {omega}: {} vs {ys}",
                            y.lane(l)
                        );
                    }
                }
            }
        }
    }
}

/// Scales the `p`-th parameter (if there is one) of a generated parameter struct.
macro_rules! scaler {
    ($params:ident) => {
        |p: &mut $params, i: usize, k: f64| {
            if let Some(name) = $params::NAMES.get(i) {
                let v = p.get(name).expect("named");
                p.set(name, v * k).expect("known");
            }
        }
    };
}

fn isas() -> Vec<Isa> {
    // The baseline always; AVX2 where the CPU has it (on others `run` would fall back to the
    // baseline, which is tested already).
    let mut isas = vec![Isa::Baseline];
    if lanes::avx2() {
        isas.push(Isa::Avx2);
    }
    isas
}

#[test]
fn x4_kernels_equal_the_scalar_solver_per_lane_quarter_car() {
    for isa in isas() {
        check_lanes::<QuarterCar, 2, 1, 3>("quarter car", isa, scaler!(QuarterCarParams));
    }
}

#[test]
fn x4_kernels_equal_the_scalar_solver_per_lane_tractor_semitrailer() {
    for isa in isas() {
        check_lanes::<TractorSemitrailer, 9, 6, 16>(
            "tractor semi-trailer",
            isa,
            scaler!(TractorSemitrailerParams),
        );
    }
}

#[test]
fn x4_kernels_equal_the_scalar_solver_per_lane_tractor_suspended_cab() {
    for isa in isas() {
        check_lanes::<
            TractorSuspendedCab,
            { TractorSuspendedCab::DOF },
            { TractorSuspendedCab::INPUTS },
            { TractorSuspendedCab::OUTPUTS },
        >("tractor suspended cab", isa, scaler!(TractorSuspendedCabParams));
    }
}

#[test]
fn the_avx2_and_the_baseline_builds_agree_to_the_last_bit() {
    // Same operations in the same order, no fused multiply-add: identical results.
    let p = TractorSemitrailerParams::default();
    let matrices = TractorSemitrailer::matrices(&p);
    let w = F64x4([3.0, 17.0, 40.0, 400.0]);
    let mut a = DynamicFactorX4::<9>::new();
    let mut b = DynamicFactorX4::<9>::new();
    assert!(TractorSemitrailer::factor_dynamic_x4(
        &matrices,
        w,
        &mut a,
        Isa::Baseline
    ));
    assert!(TractorSemitrailer::factor_dynamic_x4(
        &matrices,
        w,
        &mut b,
        Isa::Avx2
    ));
    assert_eq!(a, b);
    assert_eq!(Isa::Baseline.effective(), Isa::Baseline);
    assert_eq!(Isa::Avx2.effective() == Isa::Avx2, lanes::avx2());
}

/// The tractor semi-trailer with the runtime's default (lane-by-lane) four-lane methods.
struct Defaults;
impl Model<9, 6, 16> for Defaults {
    type Params = TractorSemitrailerParams;
    const NAME: &'static str = "defaults";
    const COORDINATES: [&'static str; 9] = <TractorSemitrailer as Model<9, 6, 16>>::COORDINATES;
    const INPUTS: [&'static str; 6] = <TractorSemitrailer as Model<9, 6, 16>>::INPUTS;
    const OUTPUTS: [&'static str; 16] = <TractorSemitrailer as Model<9, 6, 16>>::OUTPUTS;
    fn matrices(p: &Self::Params) -> Matrices<9, 6> {
        TractorSemitrailer::matrices(p)
    }
    fn output_maps(p: &Self::Params) -> OutputMaps<9, 6, 16> {
        TractorSemitrailer::output_maps(p)
    }
    fn gravity_force(p: &Self::Params) -> SVector<f64, 9> {
        TractorSemitrailer::gravity_force(p)
    }
}

#[test]
fn the_default_x4_methods_of_a_hand_written_model_equal_its_scalar_ones() {
    check_lanes::<Defaults, 9, 6, 16>("defaults", Isa::Baseline, scaler!(TractorSemitrailerParams));
}

#[test]
fn a_singular_lane_fails_the_factorisation() {
    let p = TractorSemitrailerParams::default();
    let matrices = TractorSemitrailer::matrices(&p);
    let mut f = DynamicFactorX4::<9>::new();
    for isa in [Isa::Baseline, Isa::Avx2] {
        for bad in [f64::NAN, f64::INFINITY] {
            assert!(!TractorSemitrailer::factor_dynamic_x4(
                &matrices,
                F64x4([1.0, 2.0, bad, 3.0]),
                &mut f,
                isa
            ));
        }
    }
}

/// [`Generated`] with one lane: the scalar loop.
#[derive(Clone)]
struct Scalar<B>(B);
impl<B: Backend> Backend for Scalar<B> {
    fn prepare(&mut self, at: &ParameterSet, tracked: &[usize]) -> Result<(), EvalError> {
        self.0.prepare(at, tracked)
    }
    fn static_values(&mut self, outputs: &[usize], out: &mut [f64]) -> Result<(), EvalError> {
        self.0.static_values(outputs, out)
    }
    fn factor(&mut self, omega: f64) -> bool {
        self.0.factor(omega)
    }
    fn respond(&mut self, omega: f64, inputs: &[Complex<f64>], out: &mut [Complex<f64>]) {
        self.0.respond(omega, inputs, out)
    }
}

fn tractor() -> Generated<TractorSemitrailer, 9, 6, 16> {
    Generated::new(|p: &mut TractorSemitrailerParams, n, x| p.set(n, x).is_ok())
}

/// The tractor semi-trailer's parameters, from its model file.
fn tractor_set() -> ParameterSet {
    ridegen_model_spec::spec::load_file(std::path::Path::new("models/tractor_semitrailer.yaml"))
        .expect("loads")
        .default_parameters()
}

#[test]
fn the_block_loop_on_generated_equals_the_scalar_loop_with_partial_blocks() {
    let tracked = [0, 2, 5, 9];
    let offsets = [0.0, 3.153, 4.553, 9.512, 10.912, 12.312];
    for points in [1, 2, 3, 4, 5, 11] {
        let frequencies: Vec<f64> = (0..points).map(|i| 0.4 + 2.3 * i as f64).collect();
        let mut phasors = PhasorTable::delayed(&frequencies, &[8.0, 23.0], &offsets);
        let front = phasors.push_single(0);
        let sets = [1, front, 0];
        let mut overrides = tractor_set();
        overrides.set("k_1", 5.1e5).expect("sets");
        let mut scalar = Scalar(tractor());
        scalar.prepare(&overrides, &tracked).expect("prepares");
        let mut responses = vec![Complex::new(0.0, 0.0); tracked.len()];
        let mut expected = vec![Vec::new(); sets.len() * points];
        frequency_loop(
            &mut scalar,
            &frequencies,
            &phasors,
            &sets,
            &mut responses,
            |k, i, h| expected[k * points + i] = h.to_vec(),
        )
        .expect("solves");
        for isa in [Isa::Baseline, Isa::Avx2] {
            let mut laned = tractor().with_isa(isa);
            assert_eq!(laned.lanes(), 4);
            laned.prepare(&overrides, &tracked).expect("prepares");
            let mut seen = vec![0; expected.len()];
            frequency_loop(
                &mut laned,
                &frequencies,
                &phasors,
                &sets,
                &mut responses,
                |k, i, h| {
                    let e = &expected[k * points + i];
                    seen[k * points + i] += 1;
                    let scale = e.iter().map(|y| y.norm()).fold(1e-300, f64::max);
                    for (t, (y, z)) in h.iter().zip(e).enumerate() {
                        assert!(
                            close(*y, *z, scale),
                            "{isa:?}, {points} points: set {k}, frequency {i}, output {t}: {y} vs {z}"
                        );
                    }
                },
            )
            .expect("solves");
            assert!(seen.iter().all(|&n| n == 1), "{isa:?}: visits {seen:?}");
        }
    }
}

#[test]
fn bad_lane_input_is_refused_not_a_panic() {
    let mut b = tractor();
    b.prepare(&tractor_set(), &[0, 1]).expect("prepares");
    assert!(!b.factor_lanes(&[]));
    assert!(!b.factor_lanes(&[1.0; 5]));
    assert!(!b.factor_lanes(&[1.0, f64::NAN]));
    assert!(b.factor_lanes(&[1.0, 2.0]));
    let u = [ridegen::runtime::lanes::C64x4::splat(Complex::new(1.0, 0.0)); 7];
    assert!(b.respond_lanes(&[1.0, 2.0], &u[..5]).is_empty());
    assert!(b.respond_lanes(&[1.0, 2.0], &u).is_empty());
    assert!(b.respond_lanes(&[], &[]).is_empty());
    assert!(b.respond_lanes(&[1.0; 5], &u[..6]).is_empty());
    assert_eq!(b.respond_lanes(&[1.0, 2.0], &u[..6]).len(), 4);
    // A singular frequency inside a block is named by the loop.
    let frequencies = [1.0, 2.0, f64::NAN, 4.0, 5.0];
    let phasors = PhasorTable::delayed(&frequencies, &[10.0], &[0.0; 6]);
    let mut responses = [Complex::new(0.0, 0.0); 2];
    let err = frequency_loop(&mut b, &frequencies, &phasors, &[0], &mut responses, |_, _, _| {})
        .expect_err("singular");
    assert!(err.frequency_hz.is_nan());
}
