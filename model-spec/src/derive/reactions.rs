//! Joint reactions: the Lagrange multipliers of the eliminated constraints, exactly.
//!
//! With the constraints kept, Lagrange's equations over the full coordinates read
//! `M_f q̈_f + C_f q̇_f + K_f q_f − Kq_f r − Cq_f ṙ − f_g = Aᵀ λ`, where `A q_f = 0` are the
//! constraint rows and `λ` their multipliers; a row `u_first(P) − u_second(P)` does the
//! virtual work `λ (δu_first − δu_second)`, so it pushes the first body with `λ` and the
//! second with `−λ`. Along a motion `q_f = J q` that satisfies the reduced equations, the
//! residual `R_f` (the left side) lies in the range of `Aᵀ`, because `Jᵀ R_f = 0` is exactly the
//! reduced system and `range(Aᵀ) = null(Jᵀ)`. So `λ` follows from any `k` rows of it whose
//! columns of `A` are independent — the pivots the elimination chose: `A_Dᵀ λ = R_D`, a `k × k`
//! exact solve. Substituting `q_f = J q` makes every multiplier a linear output of
//! `q, q̇, q̈, r, ṙ`, like any other output; the gravity part gives the static load.
//!
//! The full-coordinate energies come from the same assembly as the reduced ones
//! ([`super::energies`]) with the identity in place of the reduction, so no element kind is
//! written twice.
//!
//! **The time domain's corrections.** A nonlinear element (lift-off, an asymmetric damper, a
//! stop) adds the generalised force `F_f λ_e` along its full-coordinate force row `F_f` (the
//! same row before the elimination: its reduced row is `Jᵀ F_f`), so the full equations read
//! `R_f − Σ_e F_f,e λ_e = Aᵀ λ` and the multipliers gain `−B⁻¹ F_D,e λ_e`: the force on the
//! second body gains `+ (B⁻¹ F_D,e)_c λ_e` per element ([`JointForce::corrections`]). The rows
//! come from the same [`crate::kinds::nonlinear_elements`] as the reduced elements, over the
//! full coordinates, so they are in the same order.

use super::constraints::Solution;
use super::kinematics::{Kinematics, Lin};
use super::{Energies, JointForce, OutputMap, SymMatrix, energies};
use crate::kinds::{DeriveCx, OutputQuantity};
use crate::spec::{CoordinateId, Model, Motion};
use crate::symbolic::{Expr, Symbol};

/// Every joint component's reaction on the joint's second body, over the independent
/// coordinates (`jac` is `J`, full × independent; `nr` road inputs).
pub(crate) fn joint_forces(
    model: &Model,
    kin: &Kinematics,
    solution: &Solution,
    jac: &SymMatrix,
    nr: usize,
) -> Vec<JointForce> {
    let rows = &solution.rows;
    if rows.iter().all(|r| r.joint.is_none()) {
        return Vec::new();
    }
    let nf = kin.full().len();
    let n = jac.cols;
    let identity = |l: &Lin| -> Vec<Expr> { l.0.clone() };
    let full = DeriveCx {
        model,
        kin,
        reduce: &identity,
        n: nf,
        joint_forces: &[],
    };
    let Energies {
        kinetic,
        potential,
        dissipation,
    } = energies(&full, nr);
    let full_elements = crate::kinds::nonlinear_elements(&full);
    // The generalised gravity force on each full coordinate: −g m on a bounce.
    let g = Expr::symbol(&Symbol::new("g"));
    let gravity = |id: CoordinateId| -> Expr {
        match id {
            CoordinateId::Body(b, Motion::Bounce) => (&g * &model.bodies[b].mass.expr).neg(),
            CoordinateId::Axle(a) => (&g * &model.axles[a].mass.expr).neg(),
            CoordinateId::Body(..) | CoordinateId::AxleRoll(_) => Expr::zero(),
        }
    };
    // Row d of a full matrix times J: coefficients over the independent coordinates.
    let times_j = |m: &SymMatrix| -> Vec<Expr> {
        (0..n)
            .map(|c| {
                Expr::sum(
                    (0..nf)
                        .map(|i| m.get(0, i) * jac.get(i, c))
                        .collect::<Vec<_>>()
                        .iter(),
                )
            })
            .collect()
    };
    // The residual's rows at the pivots, as the parts of an output map (signs of R_f).
    struct Residual {
        acceleration: Vec<Expr>,
        velocity: Vec<Expr>,
        displacement: Vec<Expr>,
        road: Vec<Expr>,
        road_rate: Vec<Expr>,
        gravity: Expr,
    }
    let residuals: Vec<Residual> = rows
        .iter()
        .map(|r| {
            let d = r.pivot;
            let row = |m: SymMatrix| m.entries;
            Residual {
                acceleration: times_j(&kinetic.hessian(d..d + 1, 0..nf, 1)),
                velocity: times_j(&dissipation.hessian(d..d + 1, 0..nf, 1)),
                displacement: times_j(&potential.hessian(d..d + 1, 0..nf, 1)),
                // −Kq_f r − Cq_f ṙ: Kq_f = −∂²V/∂q∂r, so the coefficient is +∂²V/∂q∂r.
                road: row(potential.hessian(d..d + 1, nf..nf + nr, 1)),
                road_rate: row(dissipation.hessian(d..d + 1, nf..nf + nr, 1)),
                gravity: gravity(kin.full()[d]).neg(),
            }
        })
        .collect();
    // B = A_Dᵀ: B[r][c] = A[c][pivot r]; λ = B⁻¹ R_D.
    let k = rows.len();
    let b: Vec<Vec<Expr>> = (0..k)
        .map(|r| (0..k).map(|c| rows[c].lin.0[rows[r].pivot].clone()).collect())
        .collect();
    let Some(binv) = invert(b) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for (c, row) in rows.iter().enumerate() {
        let Some((joint, component)) = row.joint else {
            continue;
        };
        // Force on the second body: −λ_c = −Σ_r B⁻¹[c][r] R_r.
        let combine = |part: &dyn Fn(&Residual) -> &Vec<Expr>, len: usize| -> Vec<Expr> {
            (0..len)
                .map(|i| {
                    let terms: Vec<Expr> = (0..k)
                        .filter(|&r| !binv[c][r].is_zero())
                        .map(|r| &binv[c][r] * &part(&residuals[r])[i])
                        .collect();
                    Expr::sum(terms.iter()).neg()
                })
                .collect()
        };
        let name = format!("{}.{}", model.joints[joint].name, component.name());
        let mut dynamic = OutputMap::zero(&name, OutputQuantity::JointForce, n, nr);
        dynamic.acceleration = combine(&|r| &r.acceleration, n);
        dynamic.velocity = combine(&|r| &r.velocity, n);
        dynamic.displacement = combine(&|r| &r.displacement, n);
        dynamic.road = combine(&|r| &r.road, nr);
        dynamic.road_rate = combine(&|r| &r.road_rate, nr);
        let gravity_terms: Vec<Expr> = (0..k).map(|r| &binv[c][r] * &residuals[r].gravity).collect();
        // Each element's correction λ_e: + Σ_r B⁻¹[c][r] F_e[pivot r].
        let corrections = full_elements
            .iter()
            .map(|e| {
                let terms: Vec<Expr> = (0..k)
                    .filter(|&r| !binv[c][r].is_zero() && !e.force[rows[r].pivot].is_zero())
                    .map(|r| &binv[c][r] * &e.force[rows[r].pivot])
                    .collect();
                Expr::sum(terms.iter())
            })
            .collect();
        out.push(JointForce {
            joint,
            component,
            dynamic,
            gravity: Expr::sum(gravity_terms.iter()).neg(),
            corrections,
        });
    }
    out
}

/// The exact inverse of a small square matrix by Gauss–Jordan (pivoting on the first entry
/// that is not identically zero); `None` if it is singular.
fn invert(mut a: Vec<Vec<Expr>>) -> Option<Vec<Vec<Expr>>> {
    let k = a.len();
    let mut inv: Vec<Vec<Expr>> = (0..k)
        .map(|i| {
            (0..k)
                .map(|j| if i == j { Expr::one() } else { Expr::zero() })
                .collect()
        })
        .collect();
    for col in 0..k {
        let p = (col..k).find(|&r| !a[r][col].is_zero())?;
        a.swap(col, p);
        inv.swap(col, p);
        let pivot = a[col][col].clone();
        for j in 0..k {
            a[col][j] = a[col][j].div(&pivot).ok()?;
            inv[col][j] = inv[col][j].div(&pivot).ok()?;
        }
        for r in 0..k {
            if r == col || a[r][col].is_zero() {
                continue;
            }
            let f = a[r][col].clone();
            for j in 0..k {
                let (ac, ic) = (a[col][j].clone(), inv[col][j].clone());
                a[r][j] = &a[r][j] - &(&f * &ac);
                inv[r][j] = &inv[r][j] - &(&f * &ic);
            }
        }
    }
    Some(inv)
}
