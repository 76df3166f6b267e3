//! Fixed-size modal analysis, on the stack: undamped modes by Cholesky reduction of
//! `K φ = ω² M φ` (`M = L Lᵀ`, symmetric eigenproblem of `L⁻¹ K L⁻ᵀ`, shapes `φ = L⁻ᵀ ψ`,
//! M-orthonormal), and the damped poles as the eigenvalues of the 2N state matrix
//! `A = [[0, I], [−M⁻¹K, −M⁻¹C]]` (real Schur form).
//!
//! The functions are generic over the sizes with nalgebra's dimension bounds; generated
//! models call them at their concrete sizes (`N` and `N2 = 2N`, passed separately because
//! stable Rust has no `2 * N` in types), where the bounds hold.

use crate::model::Matrices;
use nalgebra::allocator::Allocator;
use nalgebra::{ArrayStorage, Complex, Const, DefaultAllocator, DimDiff, DimSub, SMatrix, SVector, U1};

/// Undamped natural frequencies (rad/s, ascending) and M-orthonormal mode shapes (columns).
/// `None` if M is not positive definite.
pub fn undamped<const N: usize>(
    m: &SMatrix<f64, N, N>,
    k: &SMatrix<f64, N, N>,
) -> Option<(SVector<f64, N>, SMatrix<f64, N, N>)>
where
    Const<N>: DimSub<U1>,
    DefaultAllocator: Allocator<DimDiff<Const<N>, U1>>,
{
    let chol = m.cholesky()?;
    let l = chol.l();
    let l_inv = l.try_inverse()?;
    let mut a = l_inv * k * l_inv.transpose();
    a = (a + a.transpose()) * 0.5;
    let eig = a.symmetric_eigen();
    let mut idx: [usize; N] = core::array::from_fn(|i| i);
    idx.sort_unstable_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let shapes_unsorted = l_inv.transpose() * eig.eigenvectors;
    // Built from array storage: with the extra allocator bound in scope, nalgebra's
    // `from_fn`/`zeros` constructors are not found by inference.
    let mut omega = SVector::<f64, N>::from_array_storage(ArrayStorage([[0.0; N]; 1]));
    let mut shapes = SMatrix::<f64, N, N>::from_array_storage(ArrayStorage([[0.0; N]; N]));
    for c in 0..N {
        let w2 = eig.eigenvalues[idx[c]];
        omega[c] = if w2 > 0.0 { libm_sqrt(w2) } else { 0.0 };
        for r in 0..N {
            shapes[(r, c)] = shapes_unsorted[(r, idx[c])];
        }
    }
    Some((omega, shapes))
}

/// `sqrt` through nalgebra's `ComplexField`, which uses libm without std.
fn libm_sqrt(x: f64) -> f64 {
    <f64 as nalgebra::ComplexField>::sqrt(x)
}

/// The 2N poles λ of `det(λ²M + λC + K) = 0`, unordered; `N2` must equal `2N` (else `None`).
/// They are the eigenvalues of the balanced modal state matrix of [`crate::balance`] (the same
/// matrix the dynamic-size [`modes`](crate::modes) analysis uses), built from the undamped modes.
pub fn poles<const N: usize, const R: usize, const N2: usize>(
    m: &Matrices<N, R>,
) -> Option<[Complex<f64>; N2]>
where
    Const<N>: DimSub<U1>,
    Const<N2>: DimSub<U1>,
    DefaultAllocator: Allocator<DimDiff<Const<N>, U1>>
        + Allocator<Const<N2>, DimDiff<Const<N2>, U1>>
        + Allocator<DimDiff<Const<N2>, U1>>,
{
    if N2 != 2 * N {
        return None;
    }
    let (omega, phi) = undamped(&m.mass, &m.stiffness)?;
    let khat = phi.transpose() * m.stiffness * phi;
    let chat = phi.transpose() * m.damping * phi;
    let omega_sq: [f64; N] = core::array::from_fn(|i| khat[(i, i)].signum() * omega[i] * omega[i]);
    let max_abs = omega_sq
        .iter()
        .fold(0.0_f64, |a, w| if w.abs() > a { w.abs() } else { a });
    let scale: [f64; N] = core::array::from_fn(|i| {
        crate::balance::state_scale(
            omega_sq[i],
            crate::balance::is_rigid(omega_sq[i], max_abs),
            max_abs,
        )
    });
    let mut a = SMatrix::<f64, N2, N2>::from_array_storage(ArrayStorage([[0.0; N2]; N2]));
    crate::balance::balanced_state(
        N,
        |i, j| 0.5 * (khat[(i, j)] + khat[(j, i)]),
        |i, j| 0.5 * (chat[(i, j)] + chat[(j, i)]),
        |i| scale[i],
        |r, c, v| a[(r, c)] = v,
    );
    if !a.iter().all(|v| v.is_finite()) {
        return None;
    }
    let ev = a.complex_eigenvalues();
    Some(core::array::from_fn(|i| ev[i]))
}
