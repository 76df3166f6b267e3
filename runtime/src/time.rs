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
    pub fn advance(&mut self, r: &[f64; R], rd: &[f64; R]) {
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
        for i in 0..N {
            let (a_new, v_new) = self.scheme.correct(rhs[i], self.q[i], self.v[i], self.a[i]);
            self.a[i] = a_new;
            self.v[i] = v_new;
        }
        self.q = rhs;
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
