//! The structure-specialised solver for `(K − ω²M + iωC) x = b`.
//!
//! The dynamic stiffness of a ride model is complex symmetric and sparse: an axle couples only
//! to the coordinates of the body carrying it, so the 9-DOF tractor semi-trailer is a 3×3
//! sprung block bordered by a diagonal 6×6 axle block. The generator knows that pattern from
//! the exact matrices, so it
//!
//! 1. chooses an elimination order by minimum degree (ties to fewer original neighbours, then
//!    the lower index) — axles first,
//!    which creates fill only inside the sprung block;
//! 2. runs the symbolic factorisation to find that fill;
//! 3. emits a straight-line `LDLᵀ` (complex symmetric: `A = L D Lᵀ`, no conjugation) with no
//!    pivot search, no loops and no arithmetic on structural zeros, followed by the forward,
//!    diagonal and backward substitutions.
//!
//! Matrix entries are read as `matrix.data.0[col][row]` with constant indices: the storage is a
//! fixed-size array, so these compile to plain loads with no bounds checks.
//!
//! No pivoting is safe here in practice: with damping present the pivots are complex with a
//! non-zero imaginary part except at ω = 0, where `K` is positive definite on the non-free
//! coordinates. A zero pivot (a free coordinate at ω = 0) makes the solver return `false`.

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};
use ridegen_model_spec::derive::Derivation;
pub use ridegen_model_spec::derive::structure::{EliminationPlan, elimination_plan};
use std::collections::{BTreeSet, HashMap, HashSet};

fn a(i: usize, j: usize) -> Ident {
    format_ident!("a{}_{}", i, j)
}
fn l(i: usize, j: usize) -> Ident {
    format_ident!("l{}_{}", i, j)
}

/// Which arithmetic a factorisation walk emits.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Arithmetic {
    /// `K − ω²M + iωC`, complex symmetric, read from `matrices`.
    Dynamic,
    /// The same at four frequencies at once, one per lane of `C64x4` (`omega`, `w2` are
    /// `F64x4`; matrix entries are splat with `sp`). Pivot failures are gathered into
    /// `pivots` (`lanes::Pivots`) instead of returning early, so the walk stays one straight
    /// line.
    DynamicX4,
    /// A real symmetric positive definite `a` (e.g. Newmark's effective stiffness).
    Real,
}

/// Where a factorisation walk leaves its results.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Store {
    /// In local variables only (the single-shot solver substitutes right after).
    Locals,
    /// Also into `factor` (`factor.<field>` for L, `factor.inv_d` for the pivots' reciprocals).
    Factor,
}

/// Columns of L: `columns[k]` lists the rows i > k with `(i, k)` in the factor pattern.
fn columns(plan: &EliminationPlan) -> Vec<Vec<usize>> {
    let mut cols = vec![Vec::new(); plan.order.len()];
    for &(i, j) in &plan.factor {
        cols[j].push(i);
    }
    cols
}

/// The statements that assemble the permuted lower pattern of A and factorise it, right-looking
/// `A = L D Lᵀ`: one walk for the complex dynamic stiffness and the real symmetric matrices, so
/// both solvers share one elimination order and fill. A failed pivot returns `fail`.
fn factor_walk(
    plan: &EliminationPlan,
    kind: Arithmetic,
    store: Store,
    fail: &TokenStream,
) -> Vec<TokenStream> {
    let n = plan.order.len();
    let order = &plan.order;
    let cols = columns(plan);
    // How often each permuted entry is written during the factorisation: matrix entries
    // written at least once, and fill entries (whose first write declares them) written at
    // least twice, need `mut`.
    let mut writes: HashMap<(usize, usize), usize> = HashMap::new();
    for col in &cols {
        for &i in col {
            for &j in col {
                if j <= i {
                    *writes.entry((i, j)).or_default() += 1;
                }
            }
        }
    }
    let mutability = |e: (usize, usize), is_fill: bool| {
        if writes.get(&e).copied().unwrap_or(0) > usize::from(is_fill) {
            quote!(mut)
        } else {
            quote!()
        }
    };
    let mut body = Vec::new();
    let mut declared: HashSet<(usize, usize)> = HashSet::new();
    // The four-lane walk is emitted left-looking: column k is assembled and receives all its
    // updates `a_ik −= l_ij a_kj` (j ascending) just before its pivot, instead of every entry
    // being assembled up front and updated as each earlier column is eliminated. An entry of
    // four lanes takes two vector registers, and the right-looking order keeps all pending
    // entries live (spilled) at once. Each entry sees the same operations in the same order
    // (its assembly, then its updates by ascending j); only independent statements move.
    let lazy = kind == Arithmetic::DynamicX4;
    // updates[(i, j)]: the columns k whose elimination updates entry (i, j), ascending.
    let mut updates: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    for (k, col) in cols.iter().enumerate() {
        for &i in col {
            for &j in col {
                if j <= i {
                    updates.entry((i, j)).or_default().push(k);
                }
            }
        }
    }
    let mut assembly: HashMap<(usize, usize), TokenStream> = HashMap::new();
    for pi in 0..n {
        for pj in 0..=pi {
            let (oi, oj) = (order[pi], order[pj]);
            let key = (oi.max(oj), oi.min(oj));
            let (hm, hc, hk) = (
                plan.mass.contains(&key),
                plan.damping.contains(&key),
                plan.stiffness.contains(&key),
            );
            if !(hm || hc || hk) {
                continue;
            }
            let (il, jl) = (Literal::usize_unsuffixed(oi), Literal::usize_unsuffixed(oj));
            let value = match kind {
                Arithmetic::Real => quote!(a.data.0[#jl][#il]),
                Arithmetic::DynamicX4 => {
                    let re = match (hk, hm) {
                        (true, true) => quote!(sp(k.data.0[#jl][#il]) - w2 * sp(m.data.0[#jl][#il])),
                        (true, false) => quote!(sp(k.data.0[#jl][#il])),
                        (false, true) => quote!(-w2 * sp(m.data.0[#jl][#il])),
                        (false, false) => quote!(F64x4::ZERO),
                    };
                    let im = if hc {
                        quote!(omega * sp(c.data.0[#jl][#il]))
                    } else {
                        quote!(F64x4::ZERO)
                    };
                    quote!(C64x4::new(#re, #im))
                }
                Arithmetic::Dynamic => {
                    let re = match (hk, hm) {
                        (true, true) => quote!(k.data.0[#jl][#il] - w2 * m.data.0[#jl][#il]),
                        (true, false) => quote!(k.data.0[#jl][#il]),
                        (false, true) => quote!(-w2 * m.data.0[#jl][#il]),
                        (false, false) => quote!(0.0),
                    };
                    let im = if hc {
                        quote!(omega * c.data.0[#jl][#il])
                    } else {
                        quote!(0.0)
                    };
                    quote!(C64::new(#re, #im))
                }
            };
            let (id, mutability) = (a(pi, pj), mutability((pi, pj), false));
            let statement = quote!(let #mutability #id = #value;);
            if lazy {
                assembly.insert((pi, pj), statement);
            } else {
                body.push(statement);
                declared.insert((pi, pj));
            }
        }
    }
    // Emits the assembly of entry `e` if it has one not emitted yet.
    let mut assemble =
        |e: (usize, usize), body: &mut Vec<TokenStream>, declared: &mut HashSet<(usize, usize)>| {
            if let Some(statement) = assembly.remove(&e) {
                body.push(statement);
                declared.insert(e);
            }
        };
    let field = match kind {
        Arithmetic::Dynamic | Arithmetic::DynamicX4 => quote!(lu),
        Arithmetic::Real => quote!(l),
    };
    if kind == Arithmetic::DynamicX4 {
        body.push(quote!(let mut pivots = Pivots::new();));
    }
    for (kk, col) in cols.iter().enumerate() {
        let akk = a(kk, kk);
        let inv = format_ident!("inv{}", kk);
        let kl = Literal::usize_unsuffixed(kk);
        if lazy {
            for e in core::iter::once((kk, kk)).chain(col.iter().map(|&i| (i, kk))) {
                assemble(e, &mut body, &mut declared);
                for &k in updates.get(&e).map(Vec::as_slice).unwrap_or(&[]) {
                    let (aij, lik, ajk) = (a(e.0, e.1), l(e.0, k), a(e.1, k));
                    if declared.insert(e) {
                        let mutability = mutability(e, true);
                        body.push(quote!(let #mutability #aij = -(#lik * #ajk);));
                    } else {
                        body.push(quote!(#aij -= #lik * #ajk;));
                    }
                }
            }
        }
        body.push(match kind {
            // 1/a = ā/|a|²: one real division instead of a general complex division.
            Arithmetic::Dynamic => {
                let s = format_ident!("s{}", kk);
                quote! {
                    let #s = #akk.re * #akk.re + #akk.im * #akk.im;
                    if #s == 0.0 || !#s.is_finite() {
                        return #fail;
                    }
                    let #s = 1.0 / #s;
                    let #inv = C64::new(#akk.re * #s, -#akk.im * #s);
                }
            }
            // The same operations per lane (`recip_with_norm`).
            Arithmetic::DynamicX4 => {
                let s = format_ident!("s{}", kk);
                quote! {
                    let (#inv, #s) = #akk.recip_with_norm();
                    pivots.check(#s);
                }
            }
            Arithmetic::Real => quote! {
                if !(#akk > 0.0 && #akk.is_finite()) {
                    return #fail;
                }
                let #inv = 1.0 / #akk;
            },
        });
        let x4 = kind == Arithmetic::DynamicX4;
        if store == Store::Factor {
            body.push(if x4 {
                quote!(factor.inv_d[#kl] = #inv;)
            } else {
                quote!(factor.inv_d.data.0[0][#kl] = #inv;)
            });
        }
        for &i in col {
            let (lik, aik, il) = (l(i, kk), a(i, kk), Literal::usize_unsuffixed(i));
            body.push(quote!(let #lik = #aik * #inv;));
            if store == Store::Factor {
                body.push(if x4 {
                    quote!(factor.#field[#kl][#il] = #lik;)
                } else {
                    quote!(factor.#field.data.0[#kl][#il] = #lik;)
                });
            }
        }
        for &i in col {
            for &j in col {
                if j > i || lazy {
                    continue;
                }
                let (aij, lik, ajk) = (a(i, j), l(i, kk), a(j, kk));
                if declared.insert((i, j)) {
                    let mutability = mutability((i, j), true);
                    body.push(quote!(let #mutability #aij = -(#lik * #ajk);));
                } else {
                    body.push(quote!(#aij -= #lik * #ajk;));
                }
            }
        }
    }
    body
}

/// Where the substitutions read L and the pivots' reciprocals.
#[derive(Clone, Copy)]
enum Source<'a> {
    /// The locals `l{i}_{j}`, `inv{k}` of a [`factor_walk`] just emitted.
    Locals,
    /// `factor.<field>` and `factor.inv_d`.
    Factor(&'a TokenStream),
    /// `factor.lu[j][i]` and `factor.inv_d[k]` of a `DynamicFactorX4`, `b` an array of
    /// `C64x4`.
    FactorX4,
}

/// Forward, diagonal and backward substitution on `b` (permuted into locals `y{k}` and back).
/// With `gated`, the back-substitution of a coordinate runs only if some coordinate in
/// `needed` depends on it: `y_k` feeds `y_j` (j < k) through `L[k][j]`, so the flags are
/// closed over the factor pattern in elimination order first.
fn substitutions(plan: &EliminationPlan, source: Source<'_>, gated: bool) -> Vec<TokenStream> {
    let n = plan.order.len();
    let cols = columns(plan);
    let lij = |i: usize, j: usize| -> TokenStream {
        match source {
            Source::Locals => {
                let id = l(i, j);
                quote!(#id)
            }
            Source::Factor(field) => {
                let (il, jl) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
                quote!(factor.#field.data.0[#jl][#il])
            }
            Source::FactorX4 => {
                let (il, jl) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
                quote!(factor.lu[#jl][#il])
            }
        }
    };
    let inv = |k: usize| -> TokenStream {
        match source {
            Source::Locals => {
                let id = format_ident!("inv{}", k);
                quote!(#id)
            }
            Source::Factor(_) => {
                let kl = Literal::usize_unsuffixed(k);
                quote!(factor.inv_d.data.0[0][#kl])
            }
            Source::FactorX4 => {
                let kl = Literal::usize_unsuffixed(k);
                quote!(factor.inv_d[#kl])
            }
        }
    };
    let b_at = |o: usize| -> TokenStream {
        let ol = Literal::usize_unsuffixed(o);
        match source {
            Source::FactorX4 => quote!(b[#ol]),
            _ => quote!(b.data.0[0][#ol]),
        }
    };
    let y = |k: usize| format_ident!("y{}", k);
    let mut body = Vec::new();
    for (pk, &ok) in plan.order.iter().enumerate() {
        let (yk, bk) = (y(pk), b_at(ok));
        body.push(quote!(let mut #yk = #bk;));
    }
    for (kk, col) in cols.iter().enumerate() {
        let yk = y(kk);
        for &i in col {
            let (yi, lik) = (y(i), lij(i, kk));
            body.push(quote!(#yi -= #lik * #yk;));
        }
    }
    if gated {
        // need{i} = needed[coordinate] or any earlier need{k} with L[i][k] ≠ 0.
        let mut feeds: Vec<Vec<usize>> = vec![Vec::new(); n];
        for &(i, k) in &plan.factor {
            feeds[i].push(k);
        }
        for (pk, &ok) in plan.order.iter().enumerate() {
            let (flag, ol) = (format_ident!("need{}", pk), Literal::usize_unsuffixed(ok));
            let earlier = feeds[pk].iter().map(|&k| format_ident!("need{}", k));
            body.push(quote!(let #flag = needed[#ol] #(|| #earlier)*;));
        }
        for kk in (0..n).rev() {
            let (yk, flag, invk, bk) = (y(kk), format_ident!("need{}", kk), inv(kk), b_at(plan.order[kk]));
            let terms = cols[kk].iter().map(|&i| {
                let (yi, lik) = (y(i), lij(i, kk));
                quote!(#yk -= #lik * #yi;)
            });
            body.push(quote! {
                if #flag {
                    #yk *= #invk;
                    #(#terms)*
                    #bk = #yk;
                }
            });
        }
        return body;
    }
    for kk in 0..n {
        let (yk, invk) = (y(kk), inv(kk));
        body.push(quote!(#yk *= #invk;));
    }
    for kk in (0..n).rev() {
        let yk = y(kk);
        for &i in &cols[kk] {
            let (yi, lik) = (y(i), lij(i, kk));
            body.push(quote!(#yk -= #lik * #yi;));
        }
    }
    for (pk, &ok) in plan.order.iter().enumerate() {
        let (yk, bk) = (y(pk), b_at(ok));
        body.push(quote!(#bk = #yk;));
    }
    body
}

fn dynamic_prelude(rt: &TokenStream) -> TokenStream {
    quote! {
        type C64 = #rt::nalgebra::Complex<f64>;
        let w2 = omega * omega;
        let m = &matrices.mass;
        let c = &matrices.damping;
        let k = &matrices.stiffness;
    }
}

/// The body of `solve_dynamic(matrices, omega, b) -> bool`: factorise and substitute in one
/// straight line, L kept in registers.
pub(crate) fn emit_solver(plan: &EliminationPlan, rt: &TokenStream) -> TokenStream {
    let prelude = dynamic_prelude(rt);
    let factor = factor_walk(plan, Arithmetic::Dynamic, Store::Locals, &quote!(false));
    let subs = substitutions(plan, Source::Locals, false);
    quote!(#prelude #(#factor)* #(#subs)* true)
}

/// The body of `solve_dynamic_needed(matrices, omega, b, needed) -> bool`: as
/// [`emit_solver`], with the back-substitution gated by `needed`.
pub(crate) fn emit_solver_needed(plan: &EliminationPlan, rt: &TokenStream) -> TokenStream {
    let prelude = dynamic_prelude(rt);
    let factor = factor_walk(plan, Arithmetic::Dynamic, Store::Locals, &quote!(false));
    let subs = substitutions(plan, Source::Locals, true);
    quote!(#prelude #(#factor)* #(#subs)* true)
}

/// The body of `factor_dynamic(matrices, omega, factor) -> bool`.
pub(crate) fn emit_dynamic_factor(plan: &EliminationPlan, rt: &TokenStream) -> TokenStream {
    let prelude = dynamic_prelude(rt);
    let factor = factor_walk(plan, Arithmetic::Dynamic, Store::Factor, &quote!(false));
    quote!(#prelude #(#factor)* true)
}

/// The body of `solve_factored(factor, b, needed)`: back-substitution gated by `needed`.
pub(crate) fn emit_dynamic_solve(plan: &EliminationPlan) -> TokenStream {
    let subs = substitutions(plan, Source::Factor(&quote!(lu)), true);
    quote!(#(#subs)*)
}

/// The x4 kernels' local names for the runtime's lane types and the splat of a matrix entry.
fn lane_prelude(rt: &TokenStream) -> TokenStream {
    quote! {
        type C64x4 = #rt::lanes::C64x4;
        type F64x4 = #rt::lanes::F64x4;
        let sp = F64x4::splat;
    }
}

/// The body of the kernel of `factor_dynamic_x4` (`matrices`, `omega: F64x4`, `factor:
/// &mut DynamicFactorX4<N>` in scope) `-> bool`: [`emit_dynamic_factor`]'s walk on four lanes,
/// operation for operation.
pub(crate) fn emit_dynamic_factor_x4(plan: &EliminationPlan, rt: &TokenStream) -> TokenStream {
    let lanes = lane_prelude(rt);
    let factor = factor_walk(plan, Arithmetic::DynamicX4, Store::Factor, &quote!(false));
    quote! {
        #lanes
        type Pivots = #rt::lanes::Pivots;
        let w2 = omega * omega;
        let m = &matrices.mass;
        let c = &matrices.damping;
        let k = &matrices.stiffness;
        #(#factor)*
        pivots.ok()
    }
}

/// The body of the kernel of `solve_factored_x4` (`factor`, `b: &mut [C64x4; N]`, `needed`
/// in scope): [`emit_dynamic_solve`] on four lanes.
pub(crate) fn emit_dynamic_solve_x4(plan: &EliminationPlan) -> TokenStream {
    let subs = substitutions(plan, Source::FactorX4, true);
    quote!(#(#subs)*)
}

/// The body of the kernel of `respond_x4` (`matrices`, `maps`, `factor`, `omega`, `inputs`,
/// `needed`, `indices`, `out` in scope): [`emit_input_rhs_x4`], [`emit_dynamic_solve_x4`] and
/// [`emit_outputs_x4`] in one straight line, the solution kept in a local array.
pub(crate) fn emit_respond_x4(d: &Derivation, plan: &EliminationPlan, rt: &TokenStream) -> TokenStream {
    let rhs = emit_input_rhs_x4(d, rt);
    let solve = emit_dynamic_solve_x4(plan);
    let outputs = emit_outputs_x4(d, rt);
    quote! {
        let mut b = { #rhs };
        {
            let b = &mut b;
            #solve
        }
        let x = &b;
        { #outputs }
    }
}

/// The body of `factor_symmetric(a) -> Option<SymmetricFactor<N>>`: the same elimination order
/// and fill as the complex solver, real arithmetic, the factor stored in permuted indices.
pub(crate) fn emit_real_factor(plan: &EliminationPlan, rt: &TokenStream) -> TokenStream {
    let nl = Literal::usize_unsuffixed(plan.order.len());
    let walk = factor_walk(
        plan,
        Arithmetic::Real,
        Store::Factor,
        &quote!(::core::option::Option::None),
    );
    quote! {
        #[allow(unused_mut, unused_assignments)]
        {
            let mut factor = #rt::model::SymmetricFactor::<#nl> {
                l: #rt::nalgebra::SMatrix::<f64, #nl, #nl>::zeros(),
                inv_d: #rt::nalgebra::SVector::<f64, #nl>::zeros(),
            };
            #(#walk)*
            ::core::option::Option::Some(factor)
        }
    }
}

/// The body of `solve_symmetric(factor, b)`.
pub(crate) fn emit_real_solve(plan: &EliminationPlan) -> TokenStream {
    let subs = substitutions(plan, Source::Factor(&quote!(l)), false);
    quote!(#(#subs)*)
}

/// The body of a sparse symmetric matrix–vector product `out = A x` over a pattern (lower
/// triangle, original indices), reading `matrices.<field>`.
pub(crate) fn emit_sym_matvec(
    pattern: &BTreeSet<(usize, usize)>,
    field: &TokenStream,
    n: usize,
    rt: &TokenStream,
) -> TokenStream {
    let nl = Literal::usize_unsuffixed(n);
    let mut rows: Vec<Vec<TokenStream>> = vec![Vec::new(); n];
    for &(i, j) in pattern {
        let (il, jl) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
        rows[i].push(quote!(m.data.0[#jl][#il] * x.data.0[0][#jl]));
        if i != j {
            rows[j].push(quote!(m.data.0[#jl][#il] * x.data.0[0][#il]));
        }
    }
    let sets = rows
        .iter()
        .enumerate()
        .filter(|(_, t)| !t.is_empty())
        .map(|(i, t)| {
            let il = Literal::usize_unsuffixed(i);
            quote!(out.data.0[0][#il] = #(#t)+*;)
        });
    quote! {
        let m = &matrices.#field;
        let _ = (m, x);
        let mut out = #rt::nalgebra::SVector::<f64, #nl>::zeros();
        #(#sets)*
        out
    }
}

/// Row `i` of `Kq r + Cq ṙ` as terms over the structural non-zeros (`kq`, `cq`, `r`, `rd` in
/// scope in the emitted code).
fn road_force_terms(d: &Derivation, i: usize) -> Vec<TokenStream> {
    let mut terms = Vec::new();
    for j in 0..d.inputs.len() {
        let (il, jl) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
        if !d.input_stiffness.get(i, j).is_zero() {
            terms.push(quote!(kq.data.0[#jl][#il] * r[#jl]));
        }
        if !d.input_damping.get(i, j).is_zero() {
            terms.push(quote!(cq.data.0[#jl][#il] * rd[#jl]));
        }
    }
    terms
}

/// The body of `input_force(matrices, r, rd)`: `Kq r + Cq ṙ`, structural non-zeros only.
pub(crate) fn emit_input_force(d: &Derivation, rt: &TokenStream) -> TokenStream {
    let n = d.coordinates.len();
    let mut rows = Vec::new();
    for i in 0..n {
        let terms = road_force_terms(d, i);
        if !terms.is_empty() {
            let il = Literal::usize_unsuffixed(i);
            rows.push(quote!(f.data.0[0][#il] = #(#terms)+*;));
        }
    }
    let nl = Literal::usize_unsuffixed(n);
    quote! {
        let kq = &matrices.input_stiffness;
        let cq = &matrices.input_damping;
        let _ = (kq, cq, r, rd);
        let mut f = #rt::nalgebra::SVector::<f64, #nl>::zeros();
        #(#rows)*
        f
    }
}

/// The body of `effective_force(matrices, m, c, q, v, a, r, rd)`:
/// `Kq r + Cq ṙ + M (m·(q, v, a)) + C (c·(q, v, a))`, structural non-zeros only. The
/// combinations `u_j = m[0] q_j + m[1] v_j + m[2] a_j` (and `w_j` with `c`) are formed once,
/// only for the columns j that M (C) has entries in; the patterns are the lower triangles in
/// original indices, read from the stored lower entry for both halves (M and C are symmetric).
pub(crate) fn emit_effective_force(d: &Derivation, plan: &EliminationPlan, rt: &TokenStream) -> TokenStream {
    let n = d.coordinates.len();
    let mut rows: Vec<Vec<TokenStream>> = vec![Vec::new(); n];
    for (i, row) in rows.iter_mut().enumerate() {
        row.extend(road_force_terms(d, i));
    }
    let mut combos = Vec::new();
    for (pattern, field, coef, prefix) in [
        (&plan.mass, quote!(mm), quote!(m), "u"),
        (&plan.damping, quote!(cm), quote!(c), "w"),
    ] {
        let mut used = BTreeSet::new();
        for &(i, j) in pattern {
            let (il, jl) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
            let (ui, uj) = (format_ident!("{}{}", prefix, i), format_ident!("{}{}", prefix, j));
            rows[i].push(quote!(#field.data.0[#jl][#il] * #uj));
            used.insert(j);
            if i != j {
                rows[j].push(quote!(#field.data.0[#jl][#il] * #ui));
                used.insert(i);
            }
        }
        for j in used {
            let (uj, jl) = (format_ident!("{}{}", prefix, j), Literal::usize_unsuffixed(j));
            combos.push(quote! {
                let #uj = #coef[0] * q.data.0[0][#jl] + #coef[1] * v.data.0[0][#jl] + #coef[2] * a.data.0[0][#jl];
            });
        }
    }
    let sets = rows
        .iter()
        .enumerate()
        .filter(|(_, t)| !t.is_empty())
        .map(|(i, t)| {
            let il = Literal::usize_unsuffixed(i);
            quote!(f.data.0[0][#il] = #(#t)+*;)
        });
    let nl = Literal::usize_unsuffixed(n);
    quote! {
        let mm = &matrices.mass;
        let cm = &matrices.damping;
        let kq = &matrices.input_stiffness;
        let cq = &matrices.input_damping;
        let _ = (mm, cm, kq, cq, m, c, q, v, a, r, rd);
        #(#combos)*
        let mut f = #rt::nalgebra::SVector::<f64, #nl>::zeros();
        #(#sets)*
        f
    }
}

/// The body of `output_real`: one match arm per output, structural non-zeros only.
pub(crate) fn emit_output_real(d: &Derivation) -> TokenStream {
    let mut arms = Vec::new();
    for (o, out) in d.outputs.iter().enumerate() {
        let ol = Literal::usize_unsuffixed(o);
        let mut terms = Vec::new();
        for i in 0..d.coordinates.len() {
            let il = Literal::usize_unsuffixed(i);
            if !out.displacement[i].is_zero() {
                terms.push(quote!(maps.displacement.data.0[#il][#ol] * q.data.0[0][#il]));
            }
            if !out.velocity[i].is_zero() {
                terms.push(quote!(maps.velocity.data.0[#il][#ol] * v.data.0[0][#il]));
            }
            if !out.acceleration[i].is_zero() {
                terms.push(quote!(maps.acceleration.data.0[#il][#ol] * a.data.0[0][#il]));
            }
        }
        for j in 0..d.inputs.len() {
            let jl = Literal::usize_unsuffixed(j);
            if !out.road[j].is_zero() {
                terms.push(quote!(maps.road.data.0[#jl][#ol] * r[#jl]));
            }
            if !out.road_rate[j].is_zero() {
                terms.push(quote!(maps.road_rate.data.0[#jl][#ol] * rd[#jl]));
            }
        }
        let body = if terms.is_empty() {
            quote!(0.0)
        } else {
            quote!(#(#terms)+*)
        };
        arms.push(quote!(#ol => #body,));
    }
    quote! {
        let _ = (maps, q, v, a, r, rd);
        match index {
            #(#arms)*
            _ => 0.0,
        }
    }
}

/// The body of `input_rhs`: `(Kq + iωCq) u`, structural non-zeros only.
pub(crate) fn emit_input_rhs(d: &Derivation, rt: &TokenStream) -> TokenStream {
    input_rhs(d, rt, false)
}

/// The body of the kernel of `input_rhs_x4` (`matrices`, `omega: F64x4`, `inputs: &[C64x4;
/// R]` in scope) `-> [C64x4; N]`: [`emit_input_rhs`] on four lanes, operation for operation.
pub(crate) fn emit_input_rhs_x4(d: &Derivation, rt: &TokenStream) -> TokenStream {
    input_rhs(d, rt, true)
}

fn input_rhs(d: &Derivation, rt: &TokenStream, x4: bool) -> TokenStream {
    let n = d.coordinates.len();
    let mut rows = Vec::new();
    for i in 0..n {
        let mut terms = Vec::new();
        for j in 0..d.inputs.len() {
            let (hk, hc) = (
                !d.input_stiffness.get(i, j).is_zero(),
                !d.input_damping.get(i, j).is_zero(),
            );
            if !(hk || hc) {
                continue;
            }
            let (il, jl) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
            // Real (or imaginary) coefficients scale the input: see `emit_output`.
            terms.push(if x4 {
                let (re, im) = (
                    quote!(sp(kq.data.0[#jl][#il])),
                    quote!(omega * sp(cq.data.0[#jl][#il])),
                );
                match (hk, hc) {
                    (true, false) => quote!(inputs[#jl].scale(#re)),
                    (false, true) => quote!(C64x4::new(-inputs[#jl].im * #im, inputs[#jl].re * #im)),
                    _ => quote!(C64x4::new(#re, #im) * inputs[#jl]),
                }
            } else {
                let (re, im) = (quote!(kq.data.0[#jl][#il]), quote!(omega * cq.data.0[#jl][#il]));
                match (hk, hc) {
                    (true, false) => quote!(inputs[#jl] * #re),
                    (false, true) => quote!(C64::new(-inputs[#jl].im * #im, inputs[#jl].re * #im)),
                    _ => quote!(C64::new(#re, #im) * inputs[#jl]),
                }
            });
        }
        if !terms.is_empty() {
            let il = Literal::usize_unsuffixed(i);
            rows.push(if x4 {
                quote!(b[#il] = #(#terms)+*;)
            } else {
                quote!(b.data.0[0][#il] = #(#terms)+*;)
            });
        }
    }
    let nl = Literal::usize_unsuffixed(n);
    if x4 {
        let lanes = lane_prelude(rt);
        return quote! {
            #lanes
            let kq = &matrices.input_stiffness;
            let cq = &matrices.input_damping;
            let _ = (kq, cq, omega, inputs, sp);
            let mut b = [C64x4::ZERO; #nl];
            #(#rows)*
            b
        };
    }
    quote! {
        type C64 = #rt::nalgebra::Complex<f64>;
        let kq = &matrices.input_stiffness;
        let cq = &matrices.input_damping;
        let _ = (kq, cq, omega, inputs);
        let mut b = #rt::nalgebra::SVector::<C64, #nl>::zeros();
        #(#rows)*
        b
    }
}

/// The body of `output`: one match arm per output, structural non-zeros only.
pub(crate) fn emit_output(d: &Derivation, rt: &TokenStream) -> TokenStream {
    output(d, rt, false)
}

/// The body of the kernel of `outputs_x4` (`maps`, `indices`, `omega: F64x4`, `x: &[C64x4;
/// N]`, `inputs: &[C64x4; R]`, `out: &mut [C64x4]` in scope): [`emit_output`] on four lanes,
/// operation for operation, for each index.
pub(crate) fn emit_outputs_x4(d: &Derivation, rt: &TokenStream) -> TokenStream {
    output(d, rt, true)
}

fn output(d: &Derivation, rt: &TokenStream, x4: bool) -> TokenStream {
    // In the lanes, matrix entries are splat (`sp`) and `x`, `inputs` are arrays of `C64x4`.
    let e = |t: TokenStream| if x4 { quote!(sp(#t)) } else { t };
    let xi = |il: &Literal| {
        if x4 {
            quote!(x[#il])
        } else {
            quote!(x.data.0[0][#il])
        }
    };
    let mut arms = Vec::new();
    for (o, out) in d.outputs.iter().enumerate() {
        let ol = Literal::usize_unsuffixed(o);
        let mut terms = Vec::new();
        for i in 0..d.coordinates.len() {
            let (hq, hv, ha) = (
                !out.displacement[i].is_zero(),
                !out.velocity[i].is_zero(),
                !out.acceleration[i].is_zero(),
            );
            if !(hq || hv || ha) {
                continue;
            }
            let il = Literal::usize_unsuffixed(i);
            let (dq, dv, da) = (
                e(quote!(maps.displacement.data.0[#il][#ol])),
                e(quote!(maps.velocity.data.0[#il][#ol])),
                e(quote!(maps.acceleration.data.0[#il][#ol])),
            );
            let re = match (hq, ha) {
                (true, true) => quote!(#dq - w2 * #da),
                (true, false) => dq,
                (false, true) => quote!(-w2 * #da),
                (false, false) => quote!(0.0),
            };
            let x = xi(&il);
            // A purely real (or purely imaginary) coefficient scales x: 2 products, not a
            // full complex multiplication.
            terms.push(match (hq || ha, hv) {
                (true, false) if x4 => quote!(#x.scale(#re)),
                (true, false) => quote!(#x * (#re)),
                (false, true) => quote!(i_times(#x, omega * #dv)),
                _ if x4 => quote!(C64x4::new(#re, omega * #dv) * #x),
                _ => quote!(C64::new(#re, omega * #dv) * #x),
            });
        }
        for j in 0..d.inputs.len() {
            let (hr, hrv) = (!out.road[j].is_zero(), !out.road_rate[j].is_zero());
            if !(hr || hrv) {
                continue;
            }
            let jl = Literal::usize_unsuffixed(j);
            let (dr, drv) = (
                e(quote!(maps.road.data.0[#jl][#ol])),
                e(quote!(maps.road_rate.data.0[#jl][#ol])),
            );
            terms.push(match (hr, hrv) {
                (true, false) if x4 => quote!(inputs[#jl].scale(#dr)),
                (true, false) => quote!(inputs[#jl] * (#dr)),
                (false, true) => quote!(i_times(inputs[#jl], omega * #drv)),
                _ if x4 => quote!(C64x4::new(#dr, omega * #drv) * inputs[#jl]),
                _ => quote!(C64::new(#dr, omega * #drv) * inputs[#jl]),
            });
        }
        let body = if terms.is_empty() {
            if x4 {
                quote!(C64x4::ZERO)
            } else {
                quote!(C64::new(0.0, 0.0))
            }
        } else {
            quote!(#(#terms)+*)
        };
        arms.push(quote!(#ol => #body,));
    }
    if x4 {
        let lanes = lane_prelude(rt);
        return quote! {
            #lanes
            /// `i c z` for real c, per lane.
            #[inline(always)]
            #[allow(dead_code)]
            fn i_times(z: C64x4, c: F64x4) -> C64x4 {
                C64x4::new(-z.im * c, z.re * c)
            }
            let w2 = omega * omega;
            let _ = (maps, w2, x, inputs, sp);
            for (slot, &index) in out.iter_mut().zip(indices) {
                *slot = match index {
                    #(#arms)*
                    _ => C64x4::ZERO,
                };
            }
        };
    }
    quote! {
        type C64 = #rt::nalgebra::Complex<f64>;
        /// `i c z` for real c.
        #[inline(always)]
        #[allow(dead_code)]
        fn i_times(z: C64, c: f64) -> C64 {
            C64::new(-z.im * c, z.re * c)
        }
        let w2 = omega * omega;
        let _ = (maps, w2, x, inputs);
        match index {
            #(#arms)*
            _ => C64::new(0.0, 0.0),
        }
    }
}
