//! Frequency response: `(K − ω²M + iωC) X = (Kq + iωCq) U`, outputs
//! `Y = (Oq + iω Ov − ω² Oa) X + (Or + iω Orv) U`.
//!
//! `U` holds one complex amplitude per road contact (for a road profile seen with a time delay
//! `τ_j` at contact j, `U_j = e^{−iωτ_j}`). The inputs are combined into a single right-hand
//! side before solving, so one solve per frequency serves every output.

use crate::model::{DynamicFactor, Matrices, Model, OutputMaps};
use nalgebra::{Complex, Const, DimMin, SMatrix, SVector};

/// Solves `(K − ω²M + iωC) x = b` with nalgebra's generic fixed-size LU (partial pivoting).
/// Returns false if the matrix is singular.
pub fn solve_dynamic_lu<const N: usize, const R: usize>(
    m: &Matrices<N, R>,
    omega: f64,
    b: &mut SVector<Complex<f64>, N>,
) -> bool
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    let a: SMatrix<Complex<f64>, N, N> = SMatrix::from_fn(|i, j| {
        Complex::new(
            m.stiffness[(i, j)] - omega * omega * m.mass[(i, j)],
            omega * m.damping[(i, j)],
        )
    });
    let lu = a.lu();
    lu.solve_mut(b)
}

/// Solves `(K − ω²M + iωC) x = b` by dense LU with partial pivoting on a stack copy of the
/// matrix ([`factor_dynamic_dense`], [`solve_factored_dense`]). Returns false if a pivot is
/// zero or not finite.
pub fn solve_dynamic_dense<const N: usize, const R: usize>(
    m: &Matrices<N, R>,
    omega: f64,
    b: &mut SVector<Complex<f64>, N>,
) -> bool {
    let mut f = DynamicFactor::new();
    if !factor_dynamic_dense(m, omega, &mut f) {
        return false;
    }
    solve_factored_dense(&f, b);
    true
}

/// Dense LU with partial pivoting of `K − ω²M + iωC` into `f` (the default
/// [`Model::factor_dynamic`]). Returns false if a pivot is exactly zero or not finite.
pub fn factor_dynamic_dense<const N: usize, const R: usize>(
    m: &Matrices<N, R>,
    omega: f64,
    f: &mut DynamicFactor<N>,
) -> bool {
    for j in 0..N {
        for i in 0..N {
            f.lu[(i, j)] = Complex::new(
                m.stiffness[(i, j)] - omega * omega * m.mass[(i, j)],
                omega * m.damping[(i, j)],
            );
        }
    }
    lu_in_place(f)
}

/// Dense LU with partial pivoting of the complex matrix already in `f.lu`, in place (L strictly
/// below the diagonal, U on and above it, whole rows interchanged; `f.pivots` and the
/// reciprocal pivots `f.inv_d` filled). Returns false if a pivot is exactly zero or not finite.
pub fn lu_in_place<const N: usize>(f: &mut DynamicFactor<N>) -> bool {
    let a = &mut f.lu;
    for k in 0..N {
        let mut p = k;
        for i in k + 1..N {
            if a[(i, k)].norm_sqr() > a[(p, k)].norm_sqr() {
                p = i;
            }
        }
        let s = a[(p, k)].norm_sqr();
        if s == 0.0 || !s.is_finite() {
            return false;
        }
        f.pivots[k] = p;
        if p != k {
            a.swap_rows(p, k);
        }
        let inv = Complex::new(1.0, 0.0) / a[(k, k)];
        f.inv_d[k] = inv;
        for i in k + 1..N {
            let l = a[(i, k)] * inv;
            a[(i, k)] = l;
            if l.norm_sqr() == 0.0 {
                continue;
            }
            for j in k + 1..N {
                let v = a[(k, j)];
                a[(i, j)] -= l * v;
            }
        }
    }
    true
}

/// Solves with a factor from [`factor_dynamic_dense`] or [`lu_in_place`] (the default
/// [`Model::solve_factored`]).
pub fn solve_factored_dense<const N: usize>(f: &DynamicFactor<N>, b: &mut SVector<Complex<f64>, N>) {
    // The stored L has every later row interchange applied, so all swaps come first.
    for k in 0..N {
        let p = f.pivots[k];
        if p != k {
            b.swap_rows(p, k);
        }
    }
    for k in 0..N {
        let bk = b[k];
        for i in k + 1..N {
            b[i] -= f.lu[(i, k)] * bk;
        }
    }
    for k in (0..N).rev() {
        let mut s = b[k];
        for j in k + 1..N {
            s -= f.lu[(k, j)] * b[j];
        }
        b[k] = s * f.inv_d[k];
    }
}

/// A choice of K outputs and the coordinates they read, computed once from the output maps
/// so that [`response_factored`] can tell the solver which coordinates it needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputSelection<const N: usize, const K: usize> {
    /// Output indices, in the order results are returned.
    pub outputs: [usize; K],
    /// `needed[i]`: some selected output reads coordinate i (its displacement, velocity or
    /// acceleration coefficient is non-zero).
    pub needed: [bool; N],
}

impl<const N: usize, const K: usize> OutputSelection<N, K> {
    /// The coordinates read by `outputs` under `maps`. An index out of range selects nothing
    /// (its value is zero, as in [`output_row`]).
    pub fn new<const R: usize, const O: usize>(maps: &OutputMaps<N, R, O>, outputs: [usize; K]) -> Self {
        let mut needed = [false; N];
        for &o in outputs.iter().filter(|&&o| o < O) {
            for (i, n) in needed.iter_mut().enumerate() {
                *n |= maps.displacement[(o, i)] != 0.0
                    || maps.velocity[(o, i)] != 0.0
                    || maps.acceleration[(o, i)] != 0.0;
            }
        }
        OutputSelection { outputs, needed }
    }
}

/// Selected output transfer values for one set of input phasors, reusing a factor of the
/// dynamic stiffness at ω (from [`Model::factor_dynamic`]): the way to evaluate several
/// speeds (phasor sets) at one frequency with one factorisation.
pub fn response_factored<
    T: Model<N, R, O>,
    const N: usize,
    const R: usize,
    const O: usize,
    const K: usize,
>(
    matrices: &Matrices<N, R>,
    maps: &OutputMaps<N, R, O>,
    factor: &DynamicFactor<N>,
    omega: f64,
    inputs: &[Complex<f64>; R],
    selection: &OutputSelection<N, K>,
) -> [Complex<f64>; K] {
    let mut x = T::input_rhs(matrices, omega, inputs);
    T::solve_factored(factor, &mut x, &selection.needed);
    core::array::from_fn(|k| T::output(maps, selection.outputs[k], omega, &x, inputs))
}

/// The combined right-hand side `(Kq + iωCq) u`.
pub fn input_vector<const N: usize, const R: usize>(
    m: &Matrices<N, R>,
    omega: f64,
    inputs: &[Complex<f64>; R],
) -> SVector<Complex<f64>, N> {
    SVector::from_fn(|i, _| {
        let mut s = Complex::new(0.0, 0.0);
        for (j, u) in inputs.iter().enumerate() {
            s += Complex::new(m.input_stiffness[(i, j)], omega * m.input_damping[(i, j)]) * u;
        }
        s
    })
}

/// One output phasor (row `o` of the output maps); zero for an index out of range.
pub fn output_row<const N: usize, const R: usize, const O: usize>(
    maps: &OutputMaps<N, R, O>,
    o: usize,
    omega: f64,
    x: &SVector<Complex<f64>, N>,
    inputs: &[Complex<f64>; R],
) -> Complex<f64> {
    let mut s = Complex::new(0.0, 0.0);
    if o >= O {
        return s;
    }
    for i in 0..N {
        let c = Complex::new(
            maps.displacement[(o, i)] - omega * omega * maps.acceleration[(o, i)],
            omega * maps.velocity[(o, i)],
        );
        s += c * x[i];
    }
    for (j, u) in inputs.iter().enumerate() {
        s += Complex::new(maps.road[(o, j)], omega * maps.road_rate[(o, j)]) * u;
    }
    s
}

/// Output phasors for a coordinate response `x` and inputs `u`.
pub fn outputs<const N: usize, const R: usize, const O: usize>(
    maps: &OutputMaps<N, R, O>,
    omega: f64,
    x: &SVector<Complex<f64>, N>,
    inputs: &[Complex<f64>; R],
) -> [Complex<f64>; O] {
    let mut y = [Complex::new(0.0, 0.0); O];
    for (o, yo) in y.iter_mut().enumerate() {
        let mut s = Complex::new(0.0, 0.0);
        for i in 0..N {
            let c = Complex::new(
                maps.displacement[(o, i)] - omega * omega * maps.acceleration[(o, i)],
                omega * maps.velocity[(o, i)],
            );
            s += c * x[i];
        }
        for (j, u) in inputs.iter().enumerate() {
            s += Complex::new(maps.road[(o, j)], omega * maps.road_rate[(o, j)]) * u;
        }
        *yo = s;
    }
    y
}

/// Output transfer values at ω for the given input phasors, using the model's own solver
/// (`Model::solve_dynamic`). Returns `None` if the dynamic stiffness is singular.
pub fn response<T: Model<N, R, O>, const N: usize, const R: usize, const O: usize>(
    matrices: &Matrices<N, R>,
    maps: &OutputMaps<N, R, O>,
    omega: f64,
    inputs: &[Complex<f64>; R],
) -> Option<[Complex<f64>; O]> {
    let mut x = T::input_rhs(matrices, omega, inputs);
    if !T::solve_dynamic(matrices, omega, &mut x) {
        return None;
    }
    Some(core::array::from_fn(|o| T::output(maps, o, omega, &x, inputs)))
}

/// The selected outputs only (e.g. the three a ride study evaluates), with the model's own
/// right-hand side, solver and output rows. `None` if the dynamic stiffness is singular.
pub fn response_selected<
    T: Model<N, R, O>,
    const N: usize,
    const R: usize,
    const O: usize,
    const K: usize,
>(
    matrices: &Matrices<N, R>,
    maps: &OutputMaps<N, R, O>,
    omega: f64,
    inputs: &[Complex<f64>; R],
    selection: &OutputSelection<N, K>,
) -> Option<[Complex<f64>; K]> {
    let mut x = T::input_rhs(matrices, omega, inputs);
    if !T::solve_dynamic_needed(matrices, omega, &mut x, &selection.needed) {
        return None;
    }
    Some(core::array::from_fn(|k| {
        T::output(maps, selection.outputs[k], omega, &x, inputs)
    }))
}

/// As [`response`], with the generic LU solver whatever the model provides (the baseline).
pub fn response_lu<const N: usize, const R: usize, const O: usize>(
    matrices: &Matrices<N, R>,
    maps: &OutputMaps<N, R, O>,
    omega: f64,
    inputs: &[Complex<f64>; R],
) -> Option<[Complex<f64>; O]>
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    let mut x = input_vector(matrices, omega, inputs);
    if !solve_dynamic_lu(matrices, omega, &mut x) {
        return None;
    }
    Some(outputs(maps, omega, &x, inputs))
}
