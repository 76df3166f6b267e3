//! Energies as structured quadratic forms, and Lagrange's equations on them.
//!
//! Each energy is `E = ½ Σ_k c_k (d_k · x)²`: kinetic energy over `x = q̇` (one term per
//! velocity component of a mass or inertia), potential energy over `x = (q, r)` (one term per
//! spring and tire), dissipation over `x = (q̇, ṙ)`. Lagrange's equations need the second
//! derivatives `∂²E/∂x_u∂x_v = Σ_k c_k d_ku d_kv`, so the Hessian is accumulated per entry
//! from the terms that touch it and each entry is summed once (one cancellation), instead of
//! expanding E into one polynomial and differentiating it. Both give the same exact result —
//! `tests::hessian_equals_differentiated_expansion` checks it — but expanding first makes the
//! intermediate numerator grow with the product of all terms' denominators.

use super::SymMatrix;
use crate::symbolic::{Expr, Symbol};
use std::collections::BTreeMap;

/// One term `½ c (d · x)²`.
#[derive(Debug, Clone, PartialEq)]
pub struct EnergyTerm {
    /// `c`: a mass, inertia, stiffness or damping.
    pub coefficient: Expr,
    /// `d`, sparse: (index into x, coefficient).
    pub direction: Vec<(usize, Expr)>,
}

/// `E = ½ Σ c_k (d_k · x)²` over a vector `x` of `len` variables.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct QuadraticForm {
    /// Number of variables.
    pub len: usize,
    /// The terms.
    pub terms: Vec<EnergyTerm>,
}

impl QuadraticForm {
    pub(crate) fn new(len: usize) -> QuadraticForm {
        QuadraticForm {
            len,
            terms: Vec::new(),
        }
    }

    /// Adds `½ c (d · x)²` with `d` given densely; zero coefficients are dropped.
    pub(crate) fn add(&mut self, coefficient: &Expr, direction: impl IntoIterator<Item = (usize, Expr)>) {
        let direction: Vec<(usize, Expr)> = direction.into_iter().filter(|(_, e)| !e.is_zero()).collect();
        if !direction.is_empty() && !coefficient.is_zero() {
            self.terms.push(EnergyTerm {
                coefficient: coefficient.clone(),
                direction,
            });
        }
    }

    /// The block `∂²E/∂x_u∂x_v` for `u` in `rows`, `v` in `cols` (index ranges into x), times
    /// `sign`.
    pub fn hessian(
        &self,
        rows: std::ops::Range<usize>,
        cols: std::ops::Range<usize>,
        sign: i64,
    ) -> SymMatrix {
        // A diagonal block is symmetric: each entry above the diagonal is summed once and
        // mirrored (half the products of M, C and K).
        let symmetric = rows == cols;
        let mut products: BTreeMap<(usize, usize), Vec<Expr>> = BTreeMap::new();
        for t in &self.terms {
            for (u, du) in t.direction.iter().filter(|(u, _)| rows.contains(u)) {
                let cu = &t.coefficient * du;
                for (v, dv) in t.direction.iter().filter(|(v, _)| cols.contains(v)) {
                    if symmetric && v < u {
                        continue;
                    }
                    products.entry((*u, *v)).or_default().push(&cu * dv);
                }
            }
        }
        let mut m = SymMatrix::zeros(rows.len(), cols.len());
        for ((u, v), list) in products {
            let e = Expr::sum(list.iter());
            let e = if sign < 0 { e.neg() } else { e };
            if symmetric && u != v {
                m.set(v - cols.start, u - rows.start, e.clone());
            }
            m.set(u - rows.start, v - cols.start, e);
        }
        m
    }

    /// The expanded energy as one expression in the given variable symbols (for review and
    /// the differentiation cross-check; expensive for large models).
    pub fn to_expr(&self, vars: &[Symbol]) -> Expr {
        let half = Expr::ratio(1, 2).unwrap_or_else(|_| Expr::zero());
        let terms: Vec<Expr> = self
            .terms
            .iter()
            .map(|t| {
                let lin = Expr::sum(
                    t.direction
                        .iter()
                        .map(|(i, c)| c * &Expr::symbol(&vars[*i]))
                        .collect::<Vec<_>>()
                        .iter(),
                );
                &(&half * &t.coefficient) * &(&lin * &lin)
            })
            .collect();
        Expr::sum(terms.iter())
    }
}

#[cfg(test)]
mod tests {
    use crate::derive::{derive, q_symbol, r_symbol};
    use crate::spec::load_file;

    /// Lagrange's equations by literal differentiation of the expanded energies agree exactly
    /// with the structured Hessians, on the bundled models with small denominators.
    #[test]
    fn hessian_equals_differentiated_expansion() {
        for file in ["quarter_car.yaml", "tractor_semitrailer.yaml"] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../models")
                .join(file);
            let model = load_file(&path).expect("loads");
            let d = derive(&model).expect("derives");
            let q: Vec<_> = d.coordinates.iter().map(|c| q_symbol(&c.name)).collect();
            let r: Vec<_> = d.inputs.iter().map(|i| r_symbol(&i.name)).collect();
            let mut vars = q.clone();
            vars.extend(r.iter().cloned());
            let v_expr = d.potential.to_expr(&vars);
            for (i, si) in q.iter().enumerate() {
                let di = v_expr.diff(si);
                for (j, sj) in q.iter().enumerate() {
                    assert_eq!(&di.diff(sj), d.stiffness.get(i, j), "{file} K[{i},{j}]");
                }
                for (j, sj) in r.iter().enumerate() {
                    assert_eq!(
                        &di.diff(sj).neg(),
                        d.input_stiffness.get(i, j),
                        "{file} Kq[{i},{j}]"
                    );
                }
            }
            let t_expr = d.kinetic.to_expr(&q);
            for (i, si) in q.iter().enumerate() {
                let di = t_expr.diff(si);
                for (j, sj) in q.iter().enumerate() {
                    assert_eq!(&di.diff(sj), d.mass.get(i, j), "{file} M[{i},{j}]");
                }
            }
        }
    }
}
