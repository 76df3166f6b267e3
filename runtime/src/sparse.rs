//! A structure-specialised symmetric `L D Lᵀ` executed from index schedules: the run-time
//! counterpart of the straight-line factorisation the code generator emits.
//!
//! # The system
//!
//! The dynamic stiffness of a ride model, `A(ω) = K − ω²M + iωC`, is complex symmetric
//! (`Aᵀ = A`, no conjugation) and sparse. Given a symmetric elimination order `P` (`order[k]`
//! is the coordinate eliminated k-th) the permuted matrix factors as `P A Pᵀ = L D Lᵀ` with L
//! unit lower triangular and D diagonal, without pivoting: with damping the pivots are complex
//! with a non-zero imaginary part except at ω = 0, where K is positive definite on the
//! non-free coordinates, so a zero pivot means a singular system and the factorisation reports
//! failure. The real symmetric variant factors K itself for the static equilibrium
//! `K q_s = f_g` and requires every pivot to be positive (K positive definite).
//!
//! # Slots
//!
//! Everything lives in one packed array of *slots*, the lower pattern of `P A Pᵀ` with its
//! fill, numbered column by column: column k's diagonal, then its rows `i > k` in ascending
//! order. The pattern of L is exactly the strictly lower slots, so `L[i][k]` lives in the same
//! slot as `A[i][k]`. The caller supplies M, C and K in slot order ([`SparseLdl::slot`] maps
//! an original `(i, j)` to its slot; fill slots are 0), so assembling `A(ω)` is one pass over
//! three arrays.
//!
//! # Schedules
//!
//! At construction, the right-looking elimination — for each column k: `d_k = a_kk`,
//! `l_ik = a_ik / d_k` for the rows of column k, then `a_ij −= l_ik a_jk` for every pair
//! `j ≤ i` of those rows — is flattened into index lists: per column, a contiguous range of
//! L slots and a list of `(target, l, source)` updates. Per ω the work is one tight loop over
//! those lists, with no search, no branching on structure and no arithmetic on structural
//! zeros. The reciprocal pivot of a complex `a` is `ā / |a|²` (one real division).
//!
//! Substitution solves `A x = b` in the original indices (forward `L y = P b`, diagonal
//! `D z = y`, backward `Lᵀ w = z`, `x = Pᵀ w`). The backward pass can be *gated*: a
//! [`Gate`] keeps only the columns that some needed coordinate depends on — `w_k` feeds
//! `w_j` (j < k) through `L[k][j]`, so the needed set is closed over the pattern of L in
//! elimination order — and the other coordinates are left unfinished. Many right-hand sides
//! reuse one factor.
//!
//! The arithmetic (operation order included) is the generated solver's, so for the same
//! order and the same matrices both give the same numbers.

use crate::lanes::{C64x4, F64x4};
use nalgebra::Complex;
use std::collections::BTreeSet;
use std::fmt;
use std::vec::Vec;

type C64 = Complex<f64>;

/// Why a pattern was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PatternError(pub std::string::String);

impl fmt::Display for PatternError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for PatternError {}

/// The symbolic factorisation and its schedules; see the [module docs](self).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SparseLdl {
    n: usize,
    order: Vec<u32>,
    /// `pos[order[k]] = k`.
    pos: Vec<u32>,
    /// `diag[k]` is the slot of `(k, k)`; `diag[n]` the slot count. Column k's L entries are
    /// the slots `diag[k] + 1 .. diag[k + 1]`.
    diag: Vec<u32>,
    /// Per slot: its row's original coordinate, `order[row]`.
    row: Vec<u32>,
    /// `updates[upd[k]..upd[k + 1]]`: column k's `(target, l, source)`.
    upd: Vec<u32>,
    updates: Vec<[u32; 3]>,
    /// Original `(i, j)`, either triangle → slot, `u32::MAX` where structurally zero.
    lookup: Vec<u32>,
    /// Per column k, everything its elimination and substitution read, in one place (the
    /// hot loops touch one array per column instead of four).
    cols: Vec<Column>,
    /// The forward pass flattened: per strictly lower slot in slot order, `(row coordinate,
    /// slot, column coordinate)` for `y_i −= l_ik y_k` (column k's `y_k` is final when its
    /// slots are reached, since the earlier columns' slots come first).
    forward: Vec<[u32; 3]>,
}

/// Column k's schedule: its diagonal slot, the end of its L slots, its updates' range and its
/// original coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Column {
    diag: u32,
    end: u32,
    upd: u32,
    upd_end: u32,
    coordinate: u32,
}

/// Which columns the backward substitution runs: see [`SparseLdl::gate`].
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Gate {
    /// Columns in descending order.
    columns: Vec<u32>,
    /// The backward pass flattened: per gated column, descending, its `(coordinate, L slot,
    /// source coordinate)` updates `w_k −= l_ik w_i`.
    back: Vec<[u32; 3]>,
    /// Scratch: need per column.
    need: Vec<bool>,
}

impl Gate {
    /// Number of coordinates the backward substitution finishes.
    pub fn len(&self) -> usize {
        self.columns.len()
    }

    /// Whether none is.
    pub fn is_empty(&self) -> bool {
        self.columns.is_empty()
    }
}

/// A complex factor `L D Lᵀ` of `K − ω²M + iωC` at one ω, with the working copy of A.
#[derive(Debug, Clone, PartialEq)]
pub struct ComplexFactor {
    a: Vec<C64>,
    l: Vec<C64>,
    inv_d: Vec<C64>,
}

/// Four complex factors at once, one per lane ([`crate::lanes`]): `K − ω_l²M + iω_l C` for
/// four frequencies `ω_l`, in structure-of-arrays form.
#[derive(Debug, Clone, PartialEq)]
pub struct ComplexFactorX4 {
    a: Vec<C64x4>,
    l: Vec<C64x4>,
    inv_d: Vec<C64x4>,
}

/// A real factor `L D Lᵀ` of a symmetric positive definite matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct RealFactor {
    a: Vec<f64>,
    l: Vec<f64>,
    inv_d: Vec<f64>,
}

/// What the complex factorisation needs of an entry: one complex number ([`C64`]) or four
/// lanes of them ([`C64x4`]), with the same arithmetic per lane.
trait Entry: Copy + core::ops::Mul<Output = Self> + core::ops::SubAssign {
    /// `ω` (one, or one per lane).
    type Real: Copy;
    /// `k − ω²m + iωc`, from `(ω, ω²)`.
    fn dynamic(k: f64, m: f64, c: f64, omega: (Self::Real, Self::Real)) -> Self;
    /// `1/a` as `ā/|a|²`, or `None` if `|a|²` is zero or not finite (in any lane).
    fn pivot_inverse(self) -> Option<Self>;
}

impl Entry for C64 {
    type Real = f64;
    #[inline(always)]
    fn dynamic(k: f64, m: f64, c: f64, (w, w2): (f64, f64)) -> Self {
        C64::new(k - w2 * m, w * c)
    }
    #[inline(always)]
    fn pivot_inverse(self) -> Option<Self> {
        let s = self.re * self.re + self.im * self.im;
        if s == 0.0 || !s.is_finite() {
            return None;
        }
        let s = 1.0 / s;
        Some(C64::new(self.re * s, -self.im * s))
    }
}

impl Entry for C64x4 {
    type Real = F64x4;
    #[inline(always)]
    fn dynamic(k: f64, m: f64, c: f64, (w, w2): (F64x4, F64x4)) -> Self {
        C64x4::new(F64x4::splat(k) - w2 * F64x4::splat(m), w * F64x4::splat(c))
    }
    #[inline(always)]
    fn pivot_inverse(self) -> Option<Self> {
        let (inv, s) = self.recip_with_norm();
        s.all_finite_nonzero().then_some(inv)
    }
}

impl SparseLdl {
    /// The schedules for an `n × n` symmetric pattern.
    ///
    /// - `order`: a permutation of `0..n`, `order[k]` eliminated k-th;
    /// - `pattern`: the structural non-zeros of A (original indices, either triangle; the
    ///   diagonal is always included);
    /// - `factor`: the pattern of L in permuted indices (`(i, j)`, `i > j`), fill included.
    ///
    /// Refused if `order` is not a permutation or `factor` misses an entry that the
    /// elimination of `pattern` makes non-zero.
    pub fn new(
        n: usize,
        order: &[usize],
        pattern: &[(usize, usize)],
        factor: &[(usize, usize)],
    ) -> Result<SparseLdl, PatternError> {
        if order.len() != n || u32::try_from(n).is_err() {
            return Err(PatternError(format!(
                "order has {} entries for {n} coordinates",
                order.len()
            )));
        }
        let mut pos = vec![usize::MAX; n];
        for (k, &v) in order.iter().enumerate() {
            if v >= n || pos[v] != usize::MAX {
                return Err(PatternError(format!("order is not a permutation of 0..{n}")));
            }
            pos[v] = k;
        }
        let mut lower: BTreeSet<(usize, usize)> = BTreeSet::new();
        for &(i, j) in factor {
            if i <= j || i >= n {
                return Err(PatternError(format!(
                    "factor entry ({i}, {j}) is not strictly lower"
                )));
            }
            lower.insert((j, i)); // column-major: (column, row)
        }
        for &(i, j) in pattern {
            if i >= n || j >= n {
                return Err(PatternError(format!(
                    "pattern entry ({i}, {j}) is outside {n}×{n}"
                )));
            }
            let (a, b) = (pos[i].max(pos[j]), pos[i].min(pos[j]));
            if a != b && !lower.contains(&(b, a)) {
                return Err(PatternError(format!(
                    "matrix entry ({i}, {j}) is not in the factor pattern"
                )));
            }
        }
        for k in 0..n {
            lower.insert((k, k));
        }
        // Slots, column by column (BTreeSet order: column, then row).
        let mut slot_of = std::collections::HashMap::new();
        let mut diag = Vec::with_capacity(n + 1);
        let mut row = Vec::with_capacity(lower.len());
        for (s, &(col, r)) in lower.iter().enumerate() {
            if r == col {
                diag.push(s as u32);
            }
            row.push(order[r] as u32);
            slot_of.insert((r, col), s as u32);
        }
        diag.push(lower.len() as u32);
        let mut upd = Vec::with_capacity(n + 1);
        let mut updates = Vec::new();
        for k in 0..n {
            upd.push(updates.len() as u32);
            let rows: Vec<usize> = lower.range((k, k + 1)..(k + 1, 0)).map(|&(_, r)| r).collect();
            for &i in &rows {
                for &j in &rows {
                    if j > i {
                        continue;
                    }
                    let target = *slot_of.get(&(i, j)).ok_or_else(|| {
                        PatternError(format!(
                            "eliminating column {k} fills ({i}, {j}), which is not in the factor pattern"
                        ))
                    })?;
                    updates.push([target, slot_of[&(i, k)], slot_of[&(j, k)]]);
                }
            }
        }
        upd.push(updates.len() as u32);
        let mut lookup = vec![u32::MAX; n * n];
        for (&(r, col), &s) in &slot_of {
            let (i, j) = (order[r], order[col]);
            lookup[i * n + j] = s;
            lookup[j * n + i] = s;
        }
        let cols: Vec<Column> = (0..n)
            .map(|k| Column {
                diag: diag[k],
                end: diag[k + 1],
                upd: upd[k],
                upd_end: upd[k + 1],
                coordinate: order[k] as u32,
            })
            .collect();
        let mut forward = Vec::with_capacity(row.len() - n);
        for c in &cols {
            for s in c.diag + 1..c.end {
                forward.push([row[s as usize], s, c.coordinate]);
            }
        }
        Ok(SparseLdl {
            forward,
            cols,
            n,
            order: order.iter().map(|&v| v as u32).collect(),
            pos: pos.iter().map(|&k| k as u32).collect(),
            diag,
            row,
            upd,
            updates,
            lookup,
        })
    }

    /// Coordinates N.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Slots (the packed length of M, C, K and of L).
    pub fn slots(&self) -> usize {
        self.row.len()
    }

    /// Number of `a_ij −= l_ik a_jk` updates per factorisation.
    pub fn updates(&self) -> usize {
        self.updates.len()
    }

    /// The slot holding original entry `(i, j)` (either triangle), if it is in the pattern
    /// of `P A Pᵀ` (matrix or fill).
    pub fn slot(&self, i: usize, j: usize) -> Option<usize> {
        if i >= self.n || j >= self.n {
            return None;
        }
        match self.lookup[i * self.n + j] {
            u32::MAX => None,
            s => Some(s as usize),
        }
    }

    /// The slot's original `(row, column)` coordinates, `row` eliminated after `column`.
    pub fn slot_entry(&self, slot: usize) -> (usize, usize) {
        let col = self.diag.partition_point(|&d| d as usize <= slot) - 1;
        (self.row[slot] as usize, self.order[col] as usize)
    }

    /// A zeroed complex factor of the right size (allocate once, reuse for every ω).
    pub fn complex_factor(&self) -> ComplexFactor {
        ComplexFactor {
            a: vec![C64::new(0.0, 0.0); self.slots()],
            l: vec![C64::new(0.0, 0.0); self.slots()],
            inv_d: vec![C64::new(0.0, 0.0); self.n],
        }
    }

    /// A zeroed four-lane complex factor of the right size.
    pub fn complex_factor_x4(&self) -> ComplexFactorX4 {
        ComplexFactorX4 {
            a: vec![C64x4::ZERO; self.slots()],
            l: vec![C64x4::ZERO; self.slots()],
            inv_d: vec![C64x4::ZERO; self.n],
        }
    }

    /// A zeroed real factor of the right size.
    pub fn real_factor(&self) -> RealFactor {
        RealFactor {
            a: vec![0.0; self.slots()],
            l: vec![0.0; self.slots()],
            inv_d: vec![0.0; self.n],
        }
    }

    /// Factors `K − ω²M + iωC` (each in slot order) into `f`; false on a zero or non-finite
    /// pivot. Allocates nothing.
    ///
    /// # Panics
    /// If a slice is not [`SparseLdl::slots`] long or `f` is another pattern's.
    #[inline]
    pub fn factor_dynamic(&self, m: &[f64], c: &[f64], k: &[f64], omega: f64, f: &mut ComplexFactor) -> bool {
        self.factor_entries(m, c, k, (omega, omega * omega), &mut f.a, &mut f.l, &mut f.inv_d)
    }

    /// [`SparseLdl::factor_dynamic`] at four frequencies at once, lane `l` at `omegas[l]`:
    /// each lane's operations are the scalar factorisation's, in its order, so lane `l` equals
    /// `factor_dynamic(.., omegas[l], ..)` exactly. False if any lane has a zero or
    /// non-finite pivot. Allocates nothing. Always inlined, so that a caller compiled for a
    /// wider vector unit (`#[target_feature(enable = "avx2")]`) compiles it for that unit.
    ///
    /// # Panics
    /// If a slice is not [`SparseLdl::slots`] long or `f` is another pattern's.
    #[inline(always)]
    pub fn factor_dynamic_x4(
        &self,
        m: &[f64],
        c: &[f64],
        k: &[f64],
        omegas: [f64; 4],
        f: &mut ComplexFactorX4,
    ) -> bool {
        let w = F64x4(omegas);
        self.factor_entries(m, c, k, (w, w * w), &mut f.a, &mut f.l, &mut f.inv_d)
    }

    /// The factorisation of [`SparseLdl::factor_dynamic`], once for both entry types (one
    /// complex number, or four lanes of them): form `A = K − ω²M + iωC` on the slots, then
    /// eliminate column by column.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn factor_entries<T: Entry>(
        &self,
        m: &[f64],
        c: &[f64],
        k: &[f64],
        omega: (T::Real, T::Real),
        a: &mut [T],
        l: &mut [T],
        inv_d: &mut [T],
    ) -> bool {
        let ns = self.slots();
        assert!(m.len() == ns && c.len() == ns && k.len() == ns, "slot arrays");
        assert!(
            a.len() == ns && l.len() == ns && inv_d.len() == self.n,
            "factor size"
        );
        let (m, c, k, a, l) = (&m[..ns], &c[..ns], &k[..ns], &mut a[..ns], &mut l[..ns]);
        for s in 0..ns {
            a[s] = T::dynamic(k[s], m[s], c[s], omega);
        }
        for (c, inv_d) in self.cols.iter().zip(inv_d.iter_mut()) {
            let d = c.diag as usize;
            let Some(inv) = a[d].pivot_inverse() else {
                return false;
            };
            *inv_d = inv;
            for i in d + 1..c.end as usize {
                l[i] = a[i] * inv;
            }
            for &[t, li, si] in &self.updates[c.upd as usize..c.upd_end as usize] {
                let v = l[li as usize] * a[si as usize];
                a[t as usize] -= v;
            }
        }
        true
    }

    /// [`SparseLdl::solve_dynamic`] on four lanes: lane `l` of `b` is solved with lane `l` of
    /// `f`. Always inlined (see [`SparseLdl::factor_dynamic_x4`]).
    #[inline(always)]
    pub fn solve_dynamic_x4(&self, f: &ComplexFactorX4, gate: &Gate, b: &mut [C64x4]) {
        self.solve(&f.l, &f.inv_d, gate, b);
    }

    /// Factors a real symmetric positive definite matrix (in slot order) into `f`; false on
    /// a pivot that is not positive and finite.
    ///
    /// # Panics
    /// If a slice is not [`SparseLdl::slots`] long or `f` is another pattern's.
    pub fn factor_real(&self, values: &[f64], f: &mut RealFactor) -> bool {
        assert!(
            values.len() == self.slots() && f.a.len() == self.slots(),
            "slot arrays"
        );
        f.a.copy_from_slice(values);
        let (a, l) = (&mut f.a, &mut f.l);
        for col in 0..self.n {
            let d = self.diag[col] as usize;
            let akk = a[d];
            if !(akk > 0.0 && akk.is_finite()) {
                return false;
            }
            let inv = 1.0 / akk;
            f.inv_d[col] = inv;
            let end = self.diag[col + 1] as usize;
            for (l, a) in l[d + 1..end].iter_mut().zip(&a[d + 1..end]) {
                *l = a * inv;
            }
            for &[t, li, si] in &self.updates[self.upd[col] as usize..self.upd[col + 1] as usize] {
                a[t as usize] -= l[li as usize] * a[si as usize];
            }
        }
        true
    }

    /// The gate for the coordinates with `needed[i]` (original indices): the columns whose
    /// backward substitution some needed coordinate depends on. Reuses `gate`'s storage.
    ///
    /// # Panics
    /// If `needed` is not N long.
    pub fn gate(&self, needed: &[bool], gate: &mut Gate) {
        assert_eq!(needed.len(), self.n, "needed");
        // need[k] = needed[order[k]] or need[j] for some j < k with L[k][j] ≠ 0: walking the
        // columns in elimination order, column j's need is final when it is reached and
        // passes to the rows of column j.
        let need = &mut gate.need;
        need.clear();
        need.extend(self.order.iter().map(|&o| needed[o as usize]));
        for col in 0..self.n {
            if need[col] {
                let (d, end) = (self.diag[col] as usize + 1, self.diag[col + 1] as usize);
                for &r in &self.row[d..end] {
                    need[self.pos[r as usize] as usize] = true;
                }
            }
        }
        gate.columns.clear();
        gate.columns
            .extend((0..self.n as u32).rev().filter(|&k| need[k as usize]));
        self.flatten_back(gate);
    }

    /// Fills `gate.back` from `gate.columns`.
    fn flatten_back(&self, gate: &mut Gate) {
        gate.back.clear();
        for &col in &gate.columns {
            let c = self.cols[col as usize];
            for s in c.diag + 1..c.end {
                gate.back.push([c.coordinate, s, self.row[s as usize]]);
            }
        }
    }

    /// Solves `A x = b` in place with the factor `f` (original indices); only the coordinates
    /// in `gate` are finished (pass [`SparseLdl::full_gate`] for all). Allocates nothing.
    #[inline]
    pub fn solve_dynamic(&self, f: &ComplexFactor, gate: &Gate, b: &mut [C64]) {
        self.solve(&f.l, &f.inv_d, gate, b);
    }

    /// Solves `A x = b` in place with the real factor `f`, every coordinate.
    pub fn solve_real(&self, f: &RealFactor, gate: &Gate, b: &mut [f64]) {
        self.solve(&f.l, &f.inv_d, gate, b);
    }

    /// The gate that finishes every coordinate.
    pub fn full_gate(&self) -> Gate {
        let mut gate = Gate {
            columns: (0..self.n as u32).rev().collect(),
            back: Vec::with_capacity(self.forward.len()),
            need: vec![true; self.n],
        };
        self.flatten_back(&mut gate);
        gate
    }

    #[inline(always)]
    fn solve<T>(&self, l: &[T], inv_d: &[T], gate: &Gate, b: &mut [T])
    where
        T: Copy + core::ops::Mul<Output = T> + core::ops::SubAssign + core::ops::MulAssign,
    {
        assert_eq!(b.len(), self.n, "right-hand side");
        // Forward `L y = P b`, then `D z = y` and backward `Lᵀ w = z` on the gated columns:
        // per coordinate the generated solver's operations in its order (`w_k = z_k·d_k⁻¹`, then
        // `w_k −= l_ik w_i` for the rows of column k), as flat lists without per-column set-up.
        for &[t, s, src] in &self.forward {
            let y = b[src as usize];
            b[t as usize] -= l[s as usize] * y;
        }
        for &col in &gate.columns {
            b[self.cols[col as usize].coordinate as usize] *= inv_d[col as usize];
        }
        for &[t, s, src] in &gate.back {
            let w = b[src as usize];
            b[t as usize] -= l[s as usize] * w;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// An arrow-shaped 5×5 pattern eliminated leaves first: 0–2 hang from 3 and 4.
    fn arrow() -> (SparseLdl, Vec<(usize, usize)>) {
        let pattern = vec![(0, 3), (1, 3), (1, 4), (2, 4), (3, 4)];
        let order = [0, 1, 2, 3, 4];
        let factor = [(3, 0), (3, 1), (4, 1), (4, 2), (4, 3)];
        (SparseLdl::new(5, &order, &pattern, &factor).unwrap(), pattern)
    }

    fn fill(
        s: &SparseLdl,
        pattern: &[(usize, usize)],
        f: impl Fn(usize, usize) -> f64,
    ) -> (Vec<f64>, DMatrix<f64>) {
        let mut slots = vec![0.0; s.slots()];
        let mut dense = DMatrix::zeros(5, 5);
        for &(i, j) in pattern.iter().chain(&[(0, 0), (1, 1), (2, 2), (3, 3), (4, 4)]) {
            let v = f(i, j);
            slots[s.slot(i, j).unwrap()] = v;
            dense[(i, j)] = v;
            dense[(j, i)] = v;
        }
        (slots, dense)
    }

    #[test]
    fn complex_solve_matches_a_dense_lu_and_the_gate_finishes_what_is_needed() {
        let (s, pattern) = arrow();
        assert_eq!(s.slots(), 10);
        let (m, md) = fill(&s, &pattern, |i, j| if i == j { 2.0 + i as f64 } else { 0.1 });
        let (c, cd) = fill(&s, &pattern, |i, j| if i == j { 30.0 } else { -3.0 - j as f64 });
        let (k, kd) = fill(&s, &pattern, |i, j| {
            if i == j {
                900.0 + 10.0 * i as f64
            } else {
                -50.0 * (i + j) as f64
            }
        });
        let omega = 7.3;
        let mut f = s.complex_factor();
        assert!(s.factor_dynamic(&m, &c, &k, omega, &mut f));
        let a = DMatrix::from_fn(5, 5, |i, j| {
            C64::new(kd[(i, j)] - omega * omega * md[(i, j)], omega * cd[(i, j)])
        });
        let b = DVector::from_fn(5, |i, _| C64::new(1.0 + i as f64, -0.5 * i as f64));
        let x = a.clone().lu().solve(&b).unwrap();
        let mut y: Vec<C64> = b.iter().copied().collect();
        s.solve_dynamic(&f, &s.full_gate(), &mut y);
        for i in 0..5 {
            assert!(
                (y[i] - x[i]).norm() <= 1e-13 * x.norm(),
                "{i}: {} vs {}",
                y[i],
                x[i]
            );
        }
        // Coordinate 0 needs 3 and 4 (its column's rows, closed), not 1 or 2.
        let mut gate = Gate::default();
        s.gate(&[true, false, false, false, false], &mut gate);
        assert_eq!(gate.columns, vec![4, 3, 0]);
        let mut z: Vec<C64> = b.iter().copied().collect();
        s.solve_dynamic(&f, &gate, &mut z);
        assert_eq!(z[0], y[0]);
    }

    /// Each lane of the four-lane factor and solve is the scalar factor and solve at its own
    /// frequency, bit for bit; a singular lane fails the whole block.
    #[test]
    fn four_lanes_are_four_scalar_factorisations_exactly() {
        let (s, pattern) = arrow();
        let (m, _) = fill(&s, &pattern, |i, j| if i == j { 2.0 + i as f64 } else { 0.1 });
        let (c, _) = fill(&s, &pattern, |i, j| if i == j { 30.0 } else { -3.0 - j as f64 });
        let (k, _) = fill(&s, &pattern, |i, j| {
            if i == j {
                900.0 + 10.0 * i as f64
            } else {
                -50.0 * (i + j) as f64
            }
        });
        let omegas = [0.4, 7.3, 16.0, 55.5];
        let mut f4 = s.complex_factor_x4();
        assert!(s.factor_dynamic_x4(&m, &c, &k, omegas, &mut f4));
        let mut gate = Gate::default();
        s.gate(&[true, false, true, false, false], &mut gate);
        let rhs = |l: usize, i: usize| C64::new(1.0 + i as f64 * l as f64, -0.5 * i as f64 + l as f64);
        let mut b4: Vec<C64x4> = (0..5)
            .map(|i| C64x4::from_lanes(core::array::from_fn(|l| rhs(l, i))))
            .collect();
        s.solve_dynamic_x4(&f4, &gate, &mut b4);
        for (l, &omega) in omegas.iter().enumerate() {
            let mut f = s.complex_factor();
            assert!(s.factor_dynamic(&m, &c, &k, omega, &mut f));
            let mut b: Vec<C64> = (0..5).map(|i| rhs(l, i)).collect();
            s.solve_dynamic(&f, &gate, &mut b);
            for i in [0, 2] {
                assert_eq!(b4[i].lane(l), b[i], "lane {l}, coordinate {i}");
            }
        }
        // ω² m = k (exactly: ω = 16) and no damping on the first diagonal, at lane 2 only: its pivot is zero, the block fails.
        let mut m0 = m.clone();
        let mut c0 = c.clone();
        let d0 = s.slot(0, 0).unwrap();
        m0[d0] = k[d0] / 256.0;
        c0[d0] = 0.0;
        for i in 0..5 {
            if let Some(slot) = s.slot(0, i).filter(|_| i != 0) {
                c0[slot] = 0.0;
            }
        }
        let mut f = s.complex_factor();
        assert!(
            !s.factor_dynamic(&m0, &c0, &k, 16.0, &mut f),
            "the scalar pivot is zero"
        );
        assert!(s.factor_dynamic(&m0, &c0, &k, 7.3, &mut f), "only at 16 rad/s");
        assert!(!s.factor_dynamic_x4(&m0, &c0, &k, omegas, &mut f4));
    }

    #[test]
    fn real_solve_matches_a_dense_cholesky_and_refuses_indefinite() {
        let (s, pattern) = arrow();
        let (k, kd) = fill(&s, &pattern, |i, j| if i == j { 10.0 } else { -1.0 });
        let mut f = s.real_factor();
        assert!(s.factor_real(&k, &mut f));
        let b = DVector::from_fn(5, |i, _| 1.0 - i as f64);
        let x = kd.cholesky().unwrap().solve(&b);
        let mut y: Vec<f64> = b.iter().copied().collect();
        s.solve_real(&f, &s.full_gate(), &mut y);
        for i in 0..5 {
            assert!((y[i] - x[i]).abs() <= 1e-14 * x.norm(), "{i}");
        }
        let (k, _) = fill(&s, &pattern, |i, j| if i == j { -1.0 } else { 0.0 });
        assert!(!s.factor_real(&k, &mut f));
    }

    #[test]
    fn a_factor_pattern_missing_fill_is_refused() {
        // Eliminating 0 first couples 1 and 2 (fill (2, 1)), which this factor lacks.
        let e = SparseLdl::new(3, &[0, 1, 2], &[(0, 1), (0, 2)], &[(1, 0), (2, 0)]).unwrap_err();
        assert!(e.0.contains("fills"), "{e}");
        assert!(SparseLdl::new(2, &[0, 0], &[], &[]).is_err());
    }
}
