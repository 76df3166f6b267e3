//! Pole–residue (modal superposition) frequency response: the alternative to solving
//! `(K − ω²M + iωC) X = b` at every frequency, set up once from the damped modes.
//!
//! # Method
//!
//! With the state `s = [q; q̇]`, `M q̈ + C q̇ + K q = F` reads `ṡ = A s + B F` with
//! `A = [[0, I], [−M⁻¹K, −M⁻¹C]]` and `B = [[0], [M⁻¹]]`. If `A = V Λ V⁻¹` (distinct poles
//! `λ_k`, `V` the right eigenvectors, rows `w_k` of `W = V⁻¹` the left ones), then at `s = iω`
//!
//! `q(ω) = Σ_k V^q_k (w_k B F(ω)) / (iω − λ_k)`,  `F(ω) = (Kq + iωCq) u`,
//!
//! exactly (all `2N` modes kept, no truncation). Everything but the scalar factors is
//! precomputed: per mode and contact the projections `w_k B Kq_j` and `w_k B Cq_j`, per
//! output and mode the output rows applied to `V^q_k`. A frequency then costs `2N·R` complex
//! multiply–adds for the modal forces, `2N` divisions and `2N·K` for the outputs — no
//! factorisation. Whether that beats the direct solve depends on `R`: with six delayed
//! contacts the modal forces dominate (`benches/modal.rs` measures it on the 9-DOF model).
//!
//! # Eigenvectors
//!
//! The poles come from [`crate::fixed_modes::poles`]; each right eigenvector by three steps of
//! inverse iteration with the shift `λ_k (1 + 10⁻¹²)` (a nearly singular system whose solution
//! is dominated by the wanted eigenvector), `W` by inverting `V` — both with the runtime's dense
//! complex LU ([`lu_in_place`]).
//! [`PoleResidue::new`] returns `None` for a defective or nearly defective `A`
//! (`‖V‖ ‖V⁻¹‖ > 10¹⁰`), where modal superposition is ill-conditioned; use the direct solve.

use crate::fixed_modes::poles;
use crate::frequency::{lu_in_place, solve_factored_dense};
use crate::model::{DynamicFactor, Matrices, OutputMaps};
use nalgebra::allocator::Allocator;
use nalgebra::{ArrayStorage, Complex, Const, DefaultAllocator, DimDiff, DimSub, SMatrix, SVector, U1};

type C64 = Complex<f64>;

const ZERO: C64 = Complex { re: 0.0, im: 0.0 };

/// A pole–residue model of the chosen outputs: `N` coordinates, `N2 = 2N` poles, `R`
/// contacts, `K` outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct PoleResidue<const N: usize, const N2: usize, const R: usize, const K: usize> {
    poles: [C64; N2],
    /// `w_k B Kq_j`.
    force_stiffness: [[C64; R]; N2],
    /// `w_k B Cq_j`.
    force_damping: [[C64; R]; N2],
    /// Output rows on `V^q_k`: displacement, velocity, acceleration coefficients.
    displacement: [[C64; N2]; K],
    velocity: [[C64; N2]; K],
    acceleration: [[C64; N2]; K],
    /// Direct road terms of the outputs.
    road: [[f64; R]; K],
    road_rate: [[f64; R]; K],
}

fn norm(v: &[C64]) -> f64 {
    libm_sqrt(v.iter().map(|x| x.norm_sqr()).sum())
}

/// `|z|` without std (`Complex::norm` needs `hypot`).
fn abs(z: C64) -> f64 {
    libm_sqrt(z.norm_sqr())
}

fn libm_sqrt(x: f64) -> f64 {
    <f64 as nalgebra::ComplexField>::sqrt(x)
}

impl<const N: usize, const N2: usize, const R: usize, const K: usize> PoleResidue<N, N2, R, K> {
    /// Sets up outputs `outputs` (indices into the maps) of the model with matrices `m`;
    /// `None` if `N2 ≠ 2N`, `M` is not positive definite, or the modes are (nearly) defective.
    pub fn new<const O: usize>(
        m: &Matrices<N, R>,
        maps: &OutputMaps<N, R, O>,
        outputs: [usize; K],
    ) -> Option<Self>
    where
        Const<N>: DimSub<U1>,
        Const<N2>: DimSub<U1>,
        DefaultAllocator: Allocator<DimDiff<Const<N>, U1>>
            + Allocator<Const<N2>, DimDiff<Const<N2>, U1>>
            + Allocator<DimDiff<Const<N2>, U1>>,
    {
        if N2 != 2 * N || outputs.iter().any(|&o| o >= O) {
            return None;
        }
        let lambda: [C64; N2] = poles::<N, R, N2>(m)?;
        let mass_inv = m.mass.cholesky()?.inverse();
        let mk = mass_inv * m.stiffness;
        let mc = mass_inv * m.damping;
        let mut a = SMatrix::<C64, N2, N2>::from_array_storage(ArrayStorage([[ZERO; N2]; N2]));
        for i in 0..N {
            a[(i, N + i)] = C64::new(1.0, 0.0);
            for j in 0..N {
                a[(N + i, j)] = C64::new(-mk[(i, j)], 0.0);
                a[(N + i, N + j)] = C64::new(-mc[(i, j)], 0.0);
            }
        }
        // One dense complex LU for both systems below (the runtime's default factorisation).
        let mut factor = DynamicFactor::<N2>::new();
        // Right eigenvectors by inverse iteration: columns of V.
        let scale = lambda.iter().map(|l| abs(*l)).fold(1.0, f64::max);
        let mut v = [[ZERO; N2]; N2]; // v[row][mode]
        for (k, &l) in lambda.iter().enumerate() {
            let shift = l + C64::new(1e-12 * scale, 1e-12 * scale);
            factor.lu = a;
            for i in 0..N2 {
                factor.lu[(i, i)] -= shift;
            }
            if !lu_in_place(&mut factor) {
                return None;
            }
            // A start with a component along every eigenvector (deterministic).
            let mut x = SVector::<C64, N2>::from_array_storage(ArrayStorage([core::array::from_fn(|i| {
                C64::new(1.0 + 0.1 * i as f64, 0.3 - 0.05 * k as f64)
            })]));
            for _ in 0..3 {
                solve_factored_dense(&factor, &mut x);
                let n = norm(x.as_slice());
                if !(n > 0.0 && n.is_finite()) {
                    return None;
                }
                x /= C64::new(n, 0.0);
            }
            for i in 0..N2 {
                v[i][k] = x[i];
            }
        }
        // W = V⁻¹, column by column.
        for (i, row) in v.iter().enumerate() {
            for (k, x) in row.iter().enumerate() {
                factor.lu[(i, k)] = *x;
            }
        }
        if !lu_in_place(&mut factor) {
            return None;
        }
        let mut w = [[ZERO; N2]; N2]; // w[mode][row]
        for c in 0..N2 {
            let mut e = SVector::<C64, N2>::from_array_storage(ArrayStorage([[ZERO; N2]]));
            e[c] = C64::new(1.0, 0.0);
            solve_factored_dense(&factor, &mut e);
            for k in 0..N2 {
                w[k][c] = e[k];
            }
        }
        let size = |x: &[[C64; N2]; N2]| x.iter().flatten().map(|z| abs(*z)).fold(0.0, f64::max);
        let condition = size(&v) * size(&w);
        if condition.is_nan() || condition > 1e10 {
            return None;
        }
        // Modal forces: w_k B = (lower half of w_k) M⁻¹, then onto Kq and Cq.
        let mut force_stiffness = [[ZERO; R]; N2];
        let mut force_damping = [[ZERO; R]; N2];
        for k in 0..N2 {
            let wb: [C64; N] = core::array::from_fn(|c| (0..N).map(|i| w[k][N + i] * mass_inv[(i, c)]).sum());
            for j in 0..R {
                force_stiffness[k][j] = (0..N).map(|c| wb[c] * m.input_stiffness[(c, j)]).sum();
                force_damping[k][j] = (0..N).map(|c| wb[c] * m.input_damping[(c, j)]).sum();
            }
        }
        let project = |coefficients: &nalgebra::SMatrix<f64, O, N>| -> [[C64; N2]; K] {
            core::array::from_fn(|s| {
                core::array::from_fn(|k| (0..N).map(|i| v[i][k] * coefficients[(outputs[s], i)]).sum())
            })
        };
        Some(PoleResidue {
            poles: lambda,
            force_stiffness,
            force_damping,
            displacement: project(&maps.displacement),
            velocity: project(&maps.velocity),
            acceleration: project(&maps.acceleration),
            road: core::array::from_fn(|s| core::array::from_fn(|j| maps.road[(outputs[s], j)])),
            road_rate: core::array::from_fn(|s| core::array::from_fn(|j| maps.road_rate[(outputs[s], j)])),
        })
    }

    /// The poles, rad/s (unordered).
    pub fn poles(&self) -> &[C64; N2] {
        &self.poles
    }

    /// The outputs' transfer values at `omega` for the contact phasors `inputs`.
    pub fn response(&self, omega: f64, inputs: &[C64; R]) -> [C64; K] {
        let s = C64::new(0.0, omega);
        let su: [C64; R] = core::array::from_fn(|j| s * inputs[j]);
        let mut h = [ZERO; N2];
        for (k, hk) in h.iter_mut().enumerate() {
            let mut g = ZERO;
            for j in 0..R {
                g += self.force_stiffness[k][j] * inputs[j] + self.force_damping[k][j] * su[j];
            }
            *hk = g / (s - self.poles[k]);
        }
        let s2 = -omega * omega;
        core::array::from_fn(|o| {
            let mut y = ZERO;
            for (k, hk) in h.iter().enumerate() {
                y += (self.displacement[o][k] + s * self.velocity[o][k] + self.acceleration[o][k] * s2) * hk;
            }
            for j in 0..R {
                y += inputs[j] * self.road[o][j] + su[j] * self.road_rate[o][j];
            }
            y
        })
    }
}
