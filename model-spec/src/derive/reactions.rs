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
//!
//! **The momentum row's multiplier vanishes.** Under `fore_aft: momentum` the rows include
//! `Σ m x = 0` (no joint). Its multiplier `λ_m` is the external fore-aft force the condition
//! would need, zero when nothing pushes the vehicle fore-aft: with `c` the rigid fore-aft
//! translation of every body (every joint row is blind to it, `A_J c = 0`), `cᵀ R_f =
//! λ_m (A_m c)`, so `λ_m ≡ 0` exactly when `cᵀ R_f ≡ 0` — checked as rational functions, part
//! by part (and for every nonlinear element's row). Then the joint multipliers follow from the
//! joint rows alone at their own pivots, `A_{J,D_J}ᵀ λ_J = R_{D_J}`, whose matrix holds lengths
//! only. Solving with the momentum row instead brings the total mass into `B⁻¹` and multiplies
//! it into every residual, whose rows already carry it through `J`: the same rational
//! functions, reached through products of sums of masses whose cancellation cost 95 % of a
//! 53-DOF road train's derivation. When the check fails (an element acting fore-aft against
//! the ground), every row is solved together as before.

use super::constraints::{Solution, SolvedRow};
use super::energy::QuadraticForm;
use super::kinematics::{Kinematics, Lin};
use super::{Energies, JointForce, NonlinearElement, OutputMap, SymMatrix, energies};
use crate::kinds::{DeriveCx, OutputQuantity};
use crate::spec::{CoordinateId, ForeAft, Model, Motion};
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
    solve(model, kin, solution, jac, nr, false).0
}

/// [`joint_forces`], with every row solved together if `every_row` (the general path, which
/// the tests hold the momentum shortcut to); also whether the momentum row was dropped.
fn solve(
    model: &Model,
    kin: &Kinematics,
    solution: &Solution,
    jac: &SymMatrix,
    nr: usize,
    every_row: bool,
) -> (Vec<JointForce>, bool) {
    let rows = &solution.rows;
    if rows.iter().all(|r| r.joint.is_none()) {
        return (Vec::new(), false);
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
    let sparse_j = SparseRows::of(jac);
    let times_j = |m: &SymMatrix| -> Vec<Expr> { sparse_j.left_multiply(&m.entries) };
    // The rows whose multipliers are solved for (module documentation).
    let active = if every_row {
        (0..rows.len()).collect()
    } else {
        multiplier_rows(
            model,
            kin,
            rows,
            &kinetic,
            &potential,
            &dissipation,
            &full_elements,
            &times_j,
        )
    };
    let dropped = active.len() < rows.len();
    let rows: Vec<&SolvedRow> = active.iter().map(|&r| &rows[r]).collect();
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
        return (Vec::new(), dropped);
    };
    let mut out = Vec::new();
    for (c, row) in rows.iter().enumerate() {
        let Some((joint, component)) = row.joint else {
            continue;
        };
        // Force on the second body: −λ_c = −Σ_r B⁻¹[c][r] R_r.
        let combine = |part: &dyn Fn(&Residual) -> &Vec<Expr>, len: usize| -> Vec<Expr> {
            // Σ_r over the non-zero products only: B⁻¹ and the residuals are sparse.
            let mut terms: Vec<Vec<Expr>> = vec![Vec::new(); len];
            for (r, w) in binv[c].iter().enumerate().filter(|(_, w)| !w.is_zero()) {
                for (i, v) in part(&residuals[r])
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| !v.is_zero())
                {
                    terms[i].push(w * v);
                }
            }
            terms.iter().map(|t| Expr::sum(t).neg()).collect()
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
    (out, dropped)
}

/// The indices of the rows whose multipliers are solved for: the joint rows alone when the
/// momentum row's multiplier vanishes identically (module documentation), every row otherwise.
#[allow(clippy::too_many_arguments)]
fn multiplier_rows(
    model: &Model,
    kin: &Kinematics,
    rows: &[SolvedRow],
    kinetic: &QuadraticForm,
    potential: &QuadraticForm,
    dissipation: &QuadraticForm,
    elements: &[NonlinearElement],
    times_j: &dyn Fn(&SymMatrix) -> Vec<Expr>,
) -> Vec<usize> {
    let all: Vec<usize> = (0..rows.len()).collect();
    let free_rows: Vec<usize> = all.iter().copied().filter(|&r| rows[r].joint.is_none()).collect();
    if model.fore_aft != ForeAft::Momentum || free_rows.len() != 1 {
        return all;
    }
    let m = free_rows[0];
    let full = kin.full();
    let nf = full.len();
    // c: every body's fore-aft coordinate moved by one.
    let translation: Vec<usize> = (0..nf)
        .filter(|&u| matches!(full[u], CoordinateId::Body(_, Motion::ForeAft)))
        .collect();
    let along = |coefficients: &[Expr]| Expr::sum(translation.iter().map(|&u| &coefficients[u]));
    let blind = rows
        .iter()
        .enumerate()
        .all(|(r, row)| r == m || along(&row.lin.0).is_zero());
    if !blind || along(&rows[m].lin.0).is_zero() {
        return all;
    }
    // cᵀ R_f, part by part: the sum of the translated coordinates' rows, times J where the
    // part is over the coordinates.
    let summed = |form: &QuadraticForm, cols: std::ops::Range<usize>| -> SymMatrix {
        let parts: Vec<SymMatrix> = translation
            .iter()
            .map(|&u| form.hessian(u..u + 1, cols.clone(), 1))
            .collect();
        let width = cols.len();
        SymMatrix {
            rows: 1,
            cols: width,
            entries: (0..width)
                .map(|j| Expr::sum(parts.iter().map(|p| p.get(0, j))))
                .collect(),
        }
    };
    let nr = potential.len - nf;
    let vanishes = |entries: &[Expr]| entries.iter().all(Expr::is_zero);
    let momentum_free = [kinetic, dissipation, potential]
        .iter()
        .all(|form| vanishes(&times_j(&summed(form, 0..nf))))
        && [dissipation, potential]
            .iter()
            .all(|form| vanishes(&summed(form, nf..nf + nr).entries))
        && elements.iter().all(|e| along(&e.force).is_zero());
    // Gravity has no fore-aft component.
    if momentum_free {
        all.into_iter().filter(|&r| r != m).collect()
    } else {
        all
    }
}

/// A matrix's non-zero entries by row: `(column, entry)`.
struct SparseRows {
    rows: Vec<Vec<(usize, Expr)>>,
    cols: usize,
}

impl SparseRows {
    fn of(m: &SymMatrix) -> SparseRows {
        SparseRows {
            rows: (0..m.rows)
                .map(|i| {
                    (0..m.cols)
                        .filter(|&j| !m.get(i, j).is_zero())
                        .map(|j| (j, m.get(i, j).clone()))
                        .collect()
                })
                .collect(),
            cols: m.cols,
        }
    }

    /// The row vector `v · M`, each entry summed once over its non-zero products.
    fn left_multiply(&self, v: &[Expr]) -> Vec<Expr> {
        let mut terms: Vec<Vec<Expr>> = vec![Vec::new(); self.cols];
        for (vi, row) in v.iter().zip(&self.rows).filter(|(vi, _)| !vi.is_zero()) {
            for (j, e) in row {
                terms[*j].push(vi * e);
            }
        }
        terms.iter().map(Expr::sum).collect()
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench_models::{chain_yaml, road_train_yaml};
    use crate::spec::load;

    fn reduced(m: &Model) -> (Kinematics<'_>, Solution, SymMatrix, usize) {
        let kin = Kinematics::new(m);
        let solution = super::super::constraints::solve(m, &kin, &mut Vec::new()).expect("solves");
        let jac = super::super::jacobian(m, &kin, &solution);
        (kin, solution, jac, m.wheels().len())
    }

    /// The joint rows alone give the same reactions, as rational functions (canonical forms
    /// compared structurally), as every row solved together, on every bundled and test model
    /// and on chains and road trains under `momentum` and `locked`; the momentum row is
    /// dropped on every momentum model with joints (the shortcut is taken, not the fallback)
    /// and never otherwise.
    #[test]
    fn dropping_the_momentum_row_keeps_every_reaction() {
        let mut models = super::super::momentum_tests::bundled_and_test_models();
        for fore_aft in ["momentum", "locked"] {
            for k in 2..=4 {
                models.push((
                    format!("chain {k} {fore_aft}"),
                    load(&chain_yaml(k, fore_aft), "chain.yaml").expect("loads"),
                ));
            }
            models.push((
                format!("road train 2 {fore_aft}"),
                load(&road_train_yaml(2, fore_aft), "train.yaml").expect("loads"),
            ));
        }
        let mut shortcuts = 0;
        for (name, m) in &models {
            let (kin, solution, jac, nr) = reduced(m);
            let (fast, dropped) = solve(m, &kin, &solution, &jac, nr, false);
            let (general, all) = solve(m, &kin, &solution, &jac, nr, true);
            assert!(!all, "{name}");
            let expected = m.fore_aft == ForeAft::Momentum
                && !m.joints.is_empty()
                && m.bodies.iter().any(|b| b.has(Motion::ForeAft));
            assert_eq!(dropped, expected, "{name}: the momentum row dropped");
            shortcuts += usize::from(dropped);
            assert_eq!(fast.len(), general.len(), "{name}");
            for (f, g) in fast.iter().zip(&general) {
                let what = format!("{name}: {}", f.dynamic.name);
                assert_eq!(f.dynamic.name, g.dynamic.name, "{what}");
                for (a, b) in [
                    (&f.dynamic.acceleration, &g.dynamic.acceleration),
                    (&f.dynamic.velocity, &g.dynamic.velocity),
                    (&f.dynamic.displacement, &g.dynamic.displacement),
                    (&f.dynamic.road, &g.dynamic.road),
                    (&f.dynamic.road_rate, &g.dynamic.road_rate),
                    (&f.corrections, &g.corrections),
                ] {
                    assert_eq!(a, b, "{what}");
                }
                assert_eq!(f.gravity, g.gravity, "{what}");
            }
        }
        assert!(shortcuts >= 5, "momentum models with joints: {shortcuts}");
    }

    /// The check can fail: a fore-aft spring to the ground (which no element kind builds
    /// today) makes the momentum row's multiplier non-zero, and every row is kept.
    #[test]
    fn a_fore_aft_force_against_the_ground_keeps_the_momentum_row() {
        let m = load(&chain_yaml(2, "momentum"), "chain.yaml").expect("loads");
        let (kin, solution, jac, nr) = reduced(&m);
        let nf = kin.full().len();
        let identity = |l: &Lin| -> Vec<Expr> { l.0.clone() };
        let full = DeriveCx {
            model: &m,
            kin: &kin,
            reduce: &identity,
            n: nf,
            joint_forces: &[],
        };
        let Energies {
            kinetic,
            mut potential,
            dissipation,
        } = energies(&full, nr);
        let sparse_j = SparseRows::of(&jac);
        let times_j = |row: &SymMatrix| -> Vec<Expr> { sparse_j.left_multiply(&row.entries) };
        let rows = &solution.rows;
        let kept = |potential: &QuadraticForm| {
            multiplier_rows(&m, &kin, rows, &kinetic, potential, &dissipation, &[], &times_j).len()
        };
        assert_eq!(kept(&potential), rows.len() - 1);
        let x = kin
            .full()
            .iter()
            .position(|id| matches!(id, CoordinateId::Body(_, Motion::ForeAft)))
            .unwrap();
        potential.add(&Expr::var("k_x"), [(x, Expr::one())]);
        assert_eq!(kept(&potential), rows.len());
    }
}
