//! Time stepping of `M q̈ + C q̇ + K q = Kq r(t) + Cq ṙ(t)`.
//!
//! Method: **Newmark-β, average acceleration** (β = 1/4, γ = 1/2). Why: it is unconditionally
//! stable and second-order accurate, has no numerical damping (so it does not hide the lightly
//! damped body modes comfort depends on), needs one factorisation of the effective stiffness
//! `K + γ/(βh) C + 1/(βh²) M` and then one triangular solve per step — fixed-size, on the
//! stack, no allocation. Its one error is period elongation, `ΔT/T ≈ (ωh)²/12`: for the
//! 14 Hz axle-hop modes of a truck at 1 kHz, 0.065 %; for the 1–3 Hz body modes, under
//! 0.003 %. (An exact zero-order-hold discretisation via the matrix exponential would remove
//! that error for piecewise-constant input, but road input is not piecewise constant, so the
//! input-interpolation error of any scheme dominates at these rates anyway.)
//!
//! The road input is sampled at the step times; `ṙ` is supplied by the caller (for a road
//! profile seen at speed V, `ṙ = V dz/dx`).

#[cfg(feature = "std")]
use crate::lanes::{F64x4, LANES, add_columns, add_columns_fastest, fill_columns};
use crate::model::{Matrices, Model, OutputMaps, SymmetricFactor};
use core::marker::PhantomData;
use nalgebra::SVector;

/// Newmark average-acceleration integrator for one model at a fixed step. The operators
/// (mass, damping, road force, the factorised effective stiffness, output rows) are the
/// model's own, so a generated model steps with straight-line sparse code.
#[derive(Debug, Clone)]
pub struct Newmark<T, const N: usize, const R: usize, const O: usize> {
    matrices: Matrices<N, R>,
    effective: SymmetricFactor<N>,
    mass: SymmetricFactor<N>,
    scheme: Scheme,
    /// Displacements q.
    pub q: SVector<f64, N>,
    /// Velocities q̇.
    pub v: SVector<f64, N>,
    /// Accelerations q̈.
    pub a: SVector<f64, N>,
    model: PhantomData<T>,
}

/// Newmark's β (average acceleration).
pub const BETA: f64 = 0.25;
/// Newmark's γ (average acceleration).
pub const GAMMA: f64 = 0.5;

/// The average-acceleration scheme at step `h`: its coefficients and its corrector, shared by
/// every integrator (the fixed-size [`Newmark`] and the dynamic-size one of the analysis
/// crate), so the scheme is written once.
///
/// Predictor: the effective force is `f(t+h) + M (a0 q + a1 q̇ + a2 q̈) + C (c0 q + c1 q̇ + c2 q̈)`
/// and the effective stiffness `K + c0 C + a0 M`; corrector:
/// `q̈⁺ = a0 (q⁺ − q) − a1 q̇ − a2 q̈`, `q̇⁺ = q̇ + h ((1 − γ) q̈ + γ q̈⁺)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scheme {
    /// The step, s.
    pub h: f64,
    /// Mass coefficients `[a0, a1, a2]` of `q, q̇, q̈` in the effective force.
    pub mass: [f64; 3],
    /// Damping coefficients `[c0, c1, c2]` of `q, q̇, q̈` in the effective force.
    pub damping: [f64; 3],
}

impl Scheme {
    /// The scheme at step `h`; `None` unless `h` is positive and finite.
    pub fn new(h: f64) -> Option<Scheme> {
        if !(h > 0.0 && h.is_finite()) {
            return None;
        }
        Some(Scheme {
            h,
            mass: [1.0 / (BETA * h * h), 1.0 / (BETA * h), 1.0 / (2.0 * BETA) - 1.0],
            damping: [
                GAMMA / (BETA * h),
                GAMMA / BETA - 1.0,
                h * (GAMMA / (2.0 * BETA) - 1.0),
            ],
        })
    }

    /// The weights `(of C, of M)` of the effective stiffness `K + c0 C + a0 M`.
    pub fn effective_weights(&self) -> (f64, f64) {
        (self.damping[0], self.mass[0])
    }

    /// The corrector, component by component: the new acceleration and velocity from the new
    /// displacement `q_new` and the old state `(q, v, a)`.
    #[inline]
    pub fn correct(&self, q_new: f64, q: f64, v: f64, a: f64) -> (f64, f64) {
        let [a0, a1, a2] = self.mass;
        let a_new = (q_new - q) * a0 - v * a1 - a * a2;
        (a_new, v + (a * (1.0 - GAMMA) + a_new * GAMMA) * self.h)
    }
}

impl<T: Model<N, R, O>, const N: usize, const R: usize, const O: usize> Newmark<T, N, R, O> {
    /// Sets up the integrator at rest (`q = q̇ = q̈ = 0`) with step `h` (s). `None` if the step
    /// is not positive and finite or M or the effective stiffness is not positive definite.
    pub fn new(m: &Matrices<N, R>, h: f64) -> Option<Self> {
        let scheme = Scheme::new(h)?;
        let (wc, wm) = scheme.effective_weights();
        let k_eff = m.stiffness + m.damping * wc + m.mass * wm;
        Some(Newmark {
            matrices: *m,
            effective: T::factor_symmetric(&k_eff)?,
            mass: T::factor_symmetric(&m.mass)?,
            scheme,
            q: SVector::zeros(),
            v: SVector::zeros(),
            a: SVector::zeros(),
            model: PhantomData,
        })
    }

    /// The step, s.
    pub fn step_size(&self) -> f64 {
        self.scheme.h
    }

    /// Sets the state and makes the acceleration consistent with the equations of motion at
    /// road input `r`, `ṙ`.
    pub fn set_state(&mut self, q: SVector<f64, N>, v: SVector<f64, N>, r: &[f64; R], rd: &[f64; R]) {
        self.q = q;
        self.v = v;
        let mut rhs = T::input_force(&self.matrices, r, rd)
            - T::apply_damping(&self.matrices, &v)
            - self.matrices.stiffness * q;
        T::solve_symmetric(&self.mass, &mut rhs);
        self.a = rhs;
    }

    /// Advances one step to the road input `r`, `ṙ` at the new time.
    #[inline]
    pub fn advance(&mut self, r: &[f64; R], rd: &[f64; R]) {
        self.advance_with(r, rd, |_, _, _, _| {});
    }

    /// One step with `adjust(q, q̇, q̈, q⁺)` changing the new displacement the linear step
    /// predicts before the corrector: how the corrections of [`crate::nonlinear`] enter (as
    /// the dense recurrence's `advance_with`).
    #[inline]
    pub fn advance_with(
        &mut self,
        r: &[f64; R],
        rd: &[f64; R],
        adjust: impl FnOnce(&SVector<f64, N>, &SVector<f64, N>, &SVector<f64, N>, &mut SVector<f64, N>),
    ) {
        let mut rhs = T::effective_force(
            &self.matrices,
            &self.scheme.mass,
            &self.scheme.damping,
            &self.q,
            &self.v,
            &self.a,
            r,
            rd,
        );
        T::solve_symmetric(&self.effective, &mut rhs);
        adjust(&self.q, &self.v, &self.a, &mut rhs);
        for i in 0..N {
            let (a_new, v_new) = self.scheme.correct(rhs[i], self.q[i], self.v[i], self.a[i]);
            self.a[i] = a_new;
            self.v[i] = v_new;
        }
        self.q = rhs;
    }

    /// The scheme's coefficients.
    pub fn scheme(&self) -> Scheme {
        self.scheme
    }

    /// `K_eff⁻¹ f`: what a unit generalised force `f` at the step's end adds to `q⁺`.
    pub fn effective_solve(&self, f: &SVector<f64, N>) -> SVector<f64, N> {
        let mut x = *f;
        T::solve_symmetric(&self.effective, &mut x);
        x
    }

    /// Output `index` at the current state for road input `r`, `ṙ`.
    pub fn output(&self, maps: &OutputMaps<N, R, O>, index: usize, r: &[f64; R], rd: &[f64; R]) -> f64 {
        T::output_real(maps, index, &self.q, &self.v, &self.a, r, rd)
    }

    /// All outputs at the current state.
    pub fn outputs(&self, maps: &OutputMaps<N, R, O>, r: &[f64; R], rd: &[f64; R]) -> [f64; O] {
        core::array::from_fn(|i| self.output(maps, i, r, rd))
    }
}

/// Newmark average acceleration for a model whose size is known only at run time, as a
/// precomputed linear recurrence: the scheme of [`Scheme`] with the effective stiffness
/// inverted once.
///
/// # The recurrence
///
/// With the state `s = [q | q̇ | q̈]` (3N) and the input `u = [r | ṙ]` (2R) at the new time,
/// the predictor's solve `K_eff q⁺ = Kq r + Cq ṙ + M (a0 q + a1 q̇ + a2 q̈) + C (c0 q + c1 q̇ + c2 q̈)`
/// is linear in `s` and `u`, so it is the matrix–vector product
///
/// `q⁺ = S s + U u`, `S = K_eff⁻¹ [a0 M + c0 C | a1 M + c1 C | a2 M + c2 C]`, `U = K_eff⁻¹ [Kq | Cq]`
///
/// (N × 3N and N × 2R, formed once by a Cholesky solve), followed by the corrector
/// ([`Scheme::correct`]). A step is `N (3N + 2R)` multiply–adds with no solve; the operators
/// are stored column by column in four-row vectors ([`crate::lanes::add_columns`]), each column
/// an update of all N rows four at a time (AVX2 where the CPU has it).
/// It is the same scheme as [`Newmark`] (fixed size, generated) to rounding of the inverse.
#[cfg(feature = "std")]
#[derive(Debug, Clone)]
pub struct DenseNewmark {
    n: usize,
    r: usize,
    scheme: Scheme,
    /// `[S | U]` by columns (3N + 2R columns of ⌈N/4⌉ four-row vectors,
    /// [`crate::lanes::add_columns`]), applied to `[s | u]`.
    step_op: std::vec::Vec<F64x4>,
    /// `[s | u]`.
    state_input: std::vec::Vec<f64>,
    /// `M⁻¹ [Kq | Cq]` by columns: the consistent acceleration at rest.
    rest_op: std::vec::Vec<F64x4>,
    /// `[q | q̇ | q̈]`.
    s: std::vec::Vec<f64>,
    /// `q⁺`, four rows per vector.
    next: std::vec::Vec<F64x4>,
}

#[cfg(feature = "std")]
impl DenseNewmark {
    /// The recurrence at step `h` (s) for `M q̈ + C q̇ + K q = Kq r + Cq ṙ`, at rest. `None` if
    /// the step is not positive and finite, the shapes disagree, or M or the effective
    /// stiffness `K + c0 C + a0 M` is not positive definite.
    pub fn new(
        mass: &nalgebra::DMatrix<f64>,
        damping: &nalgebra::DMatrix<f64>,
        stiffness: &nalgebra::DMatrix<f64>,
        input_stiffness: &nalgebra::DMatrix<f64>,
        input_damping: &nalgebra::DMatrix<f64>,
        h: f64,
    ) -> Option<Self> {
        let scheme = Scheme::new(h)?;
        let n = mass.nrows();
        let r = input_stiffness.ncols();
        let square = |m: &nalgebra::DMatrix<f64>| m.nrows() == n && m.ncols() == n;
        if !(square(mass) && square(damping) && square(stiffness))
            || input_stiffness.nrows() != n
            || input_damping.shape() != (n, r)
        {
            return None;
        }
        let (wc, wm) = scheme.effective_weights();
        let effective = (stiffness + damping * wc + mass * wm).cholesky()?;
        let mass_factor = mass.clone().cholesky()?;
        let ([a0, a1, a2], [c0, c1, c2]) = (scheme.mass, scheme.damping);
        let mut rhs = nalgebra::DMatrix::zeros(n, 3 * n);
        for (block, (a, c)) in [(a0, c0), (a1, c1), (a2, c2)].into_iter().enumerate() {
            rhs.columns_mut(block * n, n).copy_from(&(mass * a + damping * c));
        }
        let mut inputs = nalgebra::DMatrix::zeros(n, 2 * r);
        inputs.columns_mut(0, r).copy_from(input_stiffness);
        inputs.columns_mut(r, r).copy_from(input_damping);
        let finite = |m: &nalgebra::DMatrix<f64>| m.iter().all(|x| x.is_finite());
        let mut step = nalgebra::DMatrix::zeros(n, 3 * n + 2 * r);
        step.columns_mut(0, 3 * n).copy_from(&rhs);
        step.columns_mut(3 * n, 2 * r).copy_from(&inputs);
        let (step_op, rest_op) = (effective.solve(&step), mass_factor.solve(&inputs));
        if !(finite(&step_op) && finite(&rest_op)) {
            return None;
        }
        let vectors = n.div_ceil(LANES);
        let by_columns = |m: &nalgebra::DMatrix<f64>| {
            let mut out = std::vec![F64x4::ZERO; vectors * m.ncols()];
            fill_columns(n, m.ncols(), |i, j| m[(i, j)], &mut out);
            out
        };
        Some(DenseNewmark {
            n,
            r,
            scheme,
            step_op: by_columns(&step_op),
            state_input: std::vec![0.0; 3 * n + 2 * r],
            rest_op: by_columns(&rest_op),
            s: std::vec![0.0; 3 * n],
            next: std::vec![F64x4::ZERO; vectors],
        })
    }

    /// Coordinates N.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// Road inputs R (`u` has 2R values).
    pub fn inputs(&self) -> usize {
        self.r
    }

    /// The step, s.
    pub fn step_size(&self) -> f64 {
        self.scheme.h
    }

    /// At rest (`q = q̇ = 0`) with the acceleration consistent with the equations of motion at
    /// the input `u = [r | ṙ]`.
    ///
    /// # Panics
    /// If `u` is not 2R long.
    pub fn start(&mut self, u: &[f64]) {
        assert_eq!(u.len(), 2 * self.r, "input [r | ṙ]");
        self.s.fill(0.0);
        self.next.fill(F64x4::ZERO);
        add_columns(&self.rest_op, u, &mut self.next);
        let n = self.n;
        for (i, a) in self.s[2 * n..].iter_mut().enumerate() {
            *a = self.next[i / LANES].0[i % LANES];
        }
    }

    /// One step to the input `u = [r | ṙ]` at the new time.
    ///
    /// # Panics
    /// If `u` is not 2R long.
    #[inline]
    pub fn advance(&mut self, u: &[f64]) {
        self.advance_with(u, |_, _| {});
    }

    /// One step to the input `u`, with `adjust(old_state, q⁺)` changing the new displacement
    /// the linear recurrence predicts before the corrector derives the velocity and the
    /// acceleration from it: how a force the linear operators do not hold (a tire leaving the
    /// road) enters the same scheme. `q⁺` is N long, four rows per vector.
    ///
    /// # Panics
    /// If `u` is not 2R long.
    #[inline]
    pub fn advance_with(&mut self, u: &[f64], adjust: impl FnOnce(&[f64], &mut [F64x4])) {
        assert_eq!(u.len(), 2 * self.r, "input [r | ṙ]");
        let n = self.n;
        self.state_input[..3 * n].copy_from_slice(&self.s);
        self.state_input[3 * n..].copy_from_slice(u);
        self.next.fill(F64x4::ZERO);
        add_columns_fastest(&self.step_op, &self.state_input, &mut self.next);
        adjust(&self.s, &mut self.next);
        let (q, rest) = self.s.split_at_mut(n);
        let (v, a) = rest.split_at_mut(n);
        for i in 0..n {
            let q_new = self.next[i / LANES].0[i % LANES];
            let (a_new, v_new) = self.scheme.correct(q_new, q[i], v[i], a[i]);
            q[i] = q_new;
            v[i] = v_new;
            a[i] = a_new;
        }
    }

    /// The scheme's coefficients.
    pub fn scheme(&self) -> Scheme {
        self.scheme
    }

    /// The state `[q | q̇ | q̈]`.
    pub fn state(&self) -> &[f64] {
        &self.s
    }

    /// Sets the state `[q | q̇ | q̈]` (3N values) to continue stepping from, e.g. one saved by
    /// [`DenseNewmark::state`] (a co-simulation step retried with another input) or carried over
    /// to the recurrence of changed matrices (then with the acceleration consistent with them).
    ///
    /// # Panics
    /// If `s` is not 3N long.
    pub fn set_state(&mut self, s: &[f64]) {
        assert_eq!(s.len(), 3 * self.n, "state [q | q̇ | q̈]");
        self.s.copy_from_slice(s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SMatrix;

    /// A single-DOF oscillator as a (hand-written, dense-default) model.
    struct Sdof;
    impl Model<1, 1, 1> for Sdof {
        type Params = ();
        const NAME: &'static str = "sdof";
        const COORDINATES: [&'static str; 1] = ["x"];
        const INPUTS: [&'static str; 1] = ["r"];
        const OUTPUTS: [&'static str; 1] = ["x"];
        fn matrices(_: &()) -> Matrices<1, 1> {
            sdof(1.0, 0.0, 1.0)
        }
        fn output_maps(_: &()) -> OutputMaps<1, 1, 1> {
            OutputMaps {
                displacement: SMatrix::from_element(1.0),
                velocity: SMatrix::zeros(),
                acceleration: SMatrix::zeros(),
                road: SMatrix::zeros(),
                road_rate: SMatrix::zeros(),
            }
        }
        fn gravity_force(_: &()) -> SVector<f64, 1> {
            SVector::zeros()
        }
    }
    type Stepper = Newmark<Sdof, 1, 1, 1>;

    fn sdof(m: f64, c: f64, k: f64) -> Matrices<1, 1> {
        Matrices {
            mass: SMatrix::from_element(m),
            damping: SMatrix::from_element(c),
            stiffness: SMatrix::from_element(k),
            input_stiffness: SMatrix::from_element(k),
            input_damping: SMatrix::from_element(c),
        }
    }

    /// Damped free vibration against the closed form
    /// x(t) = e^{−ζω t}(x0 cos ω_d t + (ζω x0/ω_d) sin ω_d t).
    #[test]
    fn free_vibration_matches_closed_form() {
        let (m, k) = (2.0_f64, 800.0_f64);
        let w = (k / m).sqrt();
        let zeta = 0.05;
        let c = 2.0 * zeta * w * m;
        let h = 1e-3;
        let mut s = Stepper::new(&sdof(m, c, k), h).expect("valid");
        s.set_state(SVector::from_element(0.01), SVector::zeros(), &[0.0], &[0.0]);
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let mut worst = 0.0_f64;
        for n in 1..=2000 {
            s.advance(&[0.0], &[0.0]);
            let t = n as f64 * h;
            let exact = 0.01 * (-zeta * w * t).exp() * ((wd * t).cos() + zeta * w / wd * (wd * t).sin());
            worst = worst.max((s.q[0] - exact).abs());
        }
        // Period elongation (ωh)²/12 over 2 s (~6.4 cycles) gives a phase error ≈ 2π·6.4·(ωh)²/12
        // ≈ 1.3e-3 rad, i.e. ≈ 1.3e-5 m on 0.01 m amplitude.
        assert!(worst < 2.5e-5, "max error {worst}");
        assert!(worst > 1e-9, "suspiciously exact: {worst}");
    }

    /// Second-order convergence: halving h quarters the error.
    #[test]
    fn converges_at_second_order() {
        let err = |h: f64| {
            let mut s = Stepper::new(&sdof(1.0, 0.0, 400.0), h).expect("valid");
            s.set_state(SVector::from_element(1.0), SVector::zeros(), &[0.0], &[0.0]);
            let steps = (1.0 / h).round() as usize;
            for _ in 0..steps {
                s.advance(&[0.0], &[0.0]);
            }
            (s.q[0] - (20.0_f64).cos()).abs()
        };
        let ratio = err(2e-3) / err(1e-3);
        assert!((ratio - 4.0).abs() < 0.2, "ratio {ratio}");
    }

    #[test]
    fn rejects_bad_steps() {
        assert!(Stepper::new(&sdof(1.0, 0.0, 1.0), 0.0).is_none());
        assert!(Stepper::new(&sdof(1.0, 0.0, 1.0), f64::NAN).is_none());
    }
}

#[cfg(all(test, feature = "std"))]
mod dense_tests {
    use super::*;
    use nalgebra::DMatrix;

    /// Two masses on springs, road under the lower one: the dense recurrence against the
    /// factor-and-solve form of the same scheme, stepped side by side (a rearrangement, so
    /// equal to rounding), and the static limit (a constant road lifts both masses by it).
    #[test]
    fn the_recurrence_is_the_scheme_solved_each_step() {
        let m = DMatrix::from_row_slice(2, 2, &[400.0, 0.0, 0.0, 40.0]);
        let c = DMatrix::from_row_slice(2, 2, &[1500.0, -1500.0, -1500.0, 1500.0]);
        let k = DMatrix::from_row_slice(2, 2, &[2e4, -2e4, -2e4, 2e4 + 2e5]);
        let kq = DMatrix::from_row_slice(2, 1, &[0.0, 2e5]);
        let cq = DMatrix::zeros(2, 1);
        let h = 1e-3;
        let mut dense = DenseNewmark::new(&m, &c, &k, &kq, &cq, h).expect("valid");
        let scheme = Scheme::new(h).expect("step");
        let (wc, wm) = scheme.effective_weights();
        let effective = (&k + &c * wc + &m * wm).cholesky().expect("spd");
        let (mut q, mut v) = (nalgebra::DVector::zeros(2), nalgebra::DVector::zeros(2));
        let road = |i: usize| 0.01 * (1.0 - (-(i as f64) * 0.01).exp());
        let mut a = m.clone().cholesky().expect("spd").solve(&(&kq * road(0)));
        dense.start(&[road(0), 0.0]);
        assert!((dense.state()[5] - a[1]).abs() <= 1e-12 * a[1].abs());
        let (mut worst, mut scale) = (0.0_f64, 0.0_f64);
        for i in 1..10_000 {
            let ([a0, a1, a2], [c0, c1, c2]) = (scheme.mass, scheme.damping);
            let rhs = &kq * road(i) + &m * (&q * a0 + &v * a1 + &a * a2) + &c * (&q * c0 + &v * c1 + &a * c2);
            let q_new = effective.solve(&rhs);
            for j in 0..2 {
                let (an, vn) = scheme.correct(q_new[j], q[j], v[j], a[j]);
                a[j] = an;
                v[j] = vn;
            }
            q = q_new;
            dense.advance(&[road(i), 0.0]);
            for (j, x) in q.iter().chain(v.iter()).chain(a.iter()).enumerate() {
                let d = (dense.state()[j] - x).abs();
                worst = if d > worst || d.is_nan() { d } else { worst };
                scale = scale.max(x.abs());
            }
        }
        // Relative to the largest state component (the accelerations, ~10 m/s²).
        assert!(worst <= 1e-11 * scale, "largest difference {worst} of {scale}");
        // Static limit: 10 s after a 0.01 m ramp both masses are lifted by 0.01 m.
        for x in &dense.state()[..2] {
            assert!((x - 0.01).abs() < 1e-5, "lift {x}");
        }
        assert!(DenseNewmark::new(&m, &c, &k, &kq, &cq, 0.0).is_none());
        assert!(DenseNewmark::new(&(-&m), &c, &k, &kq, &cq, h).is_none());
        assert!(DenseNewmark::new(&m, &c, &k, &kq, &DMatrix::zeros(2, 2), h).is_none());
    }
}
