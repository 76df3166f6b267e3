//! The balanced modal state matrix whose eigenvalues are a model's damped poles, in one place
//! for the dynamic-size modal analysis ([`crate::modes`]) and the fixed-size one
//! ([`crate::fixed_modes`]).
//!
//! With the M-orthonormal undamped shapes `q = Φ η`, `K̂ = Φᵀ K Φ ≈ diag(ω²)`, `Ĉ = Φᵀ C Φ`
//! and the scaled state `z = [S η; η̇]`, `S = diag(s_i)`:
//!
//! ```text
//! A_s = [     0       S  ]        A_s = T⁻¹ A T,   T = [ Φ S⁻¹   0 ]
//!       [ −K̂ S⁻¹    −Ĉ ]                               [   0     Φ ]
//! ```
//!
//! is similar to the physical state matrix `[[0, I], [−M⁻¹K, −M⁻¹C]]`, with `s_i = √|ω²_i|`
//! for a non-rigid mode and `s_i = √max|ω²|` (1 s⁻¹ when `K = 0`) for a rigid one. Every block
//! then has entries of the size of the frequencies, which keeps the absolute eigenvalue error
//! near `ε · max(ω_max, ‖Ĉ‖)` instead of `ε · ‖M⁻¹K‖` (see [`crate::modes`]).

/// An undamped eigenvalue with `|ω²| ≤ RIGID_BODY_TOLERANCE · max|ω²|` is a rigid-body mode.
pub const RIGID_BODY_TOLERANCE: f64 = 1e-9;

/// Whether `omega_sq` is a rigid-body eigenvalue among eigenvalues of largest magnitude
/// `max_abs`.
pub fn is_rigid(omega_sq: f64, max_abs: f64) -> bool {
    omega_sq.abs() <= RIGID_BODY_TOLERANCE * max_abs
}

/// The state scaling `s_i` of a mode (rad/s).
pub fn state_scale(omega_sq: f64, rigid: bool, max_abs: f64) -> f64 {
    let sqrt = <f64 as nalgebra::ComplexField>::sqrt;
    if rigid {
        let reference = sqrt(max_abs);
        if reference > 0.0 { reference } else { 1.0 }
    } else {
        sqrt(omega_sq.abs())
    }
}

/// Writes the `2N × 2N` balanced state matrix `A_s` through `set(row, column, value)` (entries
/// not written are zero), from `K̂`, `Ĉ` and the scaling.
pub fn balanced_state(
    n: usize,
    khat: impl Fn(usize, usize) -> f64,
    chat: impl Fn(usize, usize) -> f64,
    scale: impl Fn(usize) -> f64,
    mut set: impl FnMut(usize, usize, f64),
) {
    for i in 0..n {
        set(i, n + i, scale(i));
        for j in 0..n {
            set(n + i, j, -khat(i, j) / scale(j));
            set(n + i, n + j, -chat(i, j));
        }
    }
}
