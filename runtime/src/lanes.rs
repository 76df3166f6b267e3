//! Four frequency points at once: `f64` and complex numbers in structure-of-arrays form.
//!
//! A frequency sweep solves the same sparse complex system at many frequencies; the operations
//! are identical from point to point, only the numbers differ. [`F64x4`] holds one real number
//! per lane and [`C64x4`] one complex number per lane as two [`F64x4`] (all real parts, then
//! all imaginary parts), so that each arithmetic operation below is one loop over four lanes,
//! which the compiler turns into one 256-bit vector instruction (AVX2) where the calling
//! function is compiled for it, and into scalar code elsewhere. The arithmetic of each lane is
//! exactly the scalar arithmetic of [`nalgebra::Complex`] (`(a+ib)(c+id) = (ac−bd) + i(ad+bc)`,
//! no fused multiply-add), so a lane equals the scalar path to rounding of the same
//! operations.
//!
//! # Dispatch
//!
//! Code is compiled for the target's baseline (x86-64: SSE2) unless a function asks for more
//! with `#[target_feature(enable = "avx2")]`. [`avx2`] says whether the running CPU has it
//! (detected once at run time with `std`; without `std`, whether the build already enables
//! it), so a caller can keep one generic kernel, instantiate it inside a `target_feature`
//! function and choose at run time, with the plain build as the fallback and the reference. No
//! `-C target-cpu=native` is needed.

use core::ops::{Add, AddAssign, Mul, MulAssign, Neg, Sub, SubAssign};
use nalgebra::Complex;

/// Lanes per vector.
pub const LANES: usize = 4;

/// Four `f64`, one per lane.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C, align(32))]
pub struct F64x4(pub [f64; LANES]);

/// Four complex numbers, one per lane, as their real and imaginary parts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C, align(32))]
pub struct C64x4 {
    /// Real parts.
    pub re: F64x4,
    /// Imaginary parts.
    pub im: F64x4,
}

macro_rules! lanewise {
    ($a:expr, $b:expr, $op:tt) => {
        F64x4([$a.0[0] $op $b.0[0], $a.0[1] $op $b.0[1], $a.0[2] $op $b.0[2], $a.0[3] $op $b.0[3]])
    };
}

impl F64x4 {
    /// Every lane `x`.
    #[inline(always)]
    pub const fn splat(x: f64) -> Self {
        F64x4([x; LANES])
    }

    /// Every lane zero.
    pub const ZERO: F64x4 = F64x4([0.0; LANES]);

    /// `1/x` per lane.
    #[inline(always)]
    pub fn recip(self) -> Self {
        lanewise!(F64x4::splat(1.0), self, /)
    }

    /// Whether every lane is finite and not zero.
    #[inline(always)]
    pub fn all_finite_nonzero(self) -> bool {
        // Without short-circuits, so that it compiles to one vector comparison.
        let ok = |x: f64| (x != 0.0) & x.is_finite();
        ok(self.0[0]) & ok(self.0[1]) & ok(self.0[2]) & ok(self.0[3])
    }
}

/// Whether every lane of every value [`Pivots::check`]ed was finite and not zero, the test
/// the scalar factorisations make of each pivot's `|d|²` (`s != 0.0 && s.is_finite()`),
/// gathered without a branch or a lane extraction per pivot.
///
/// On the bits: with `a` the magnitude bits of `s` (sign cleared), `s` is finite and non-zero
/// exactly when `1 ≤ a < INF` (the bits of `+∞`). Both `a − 1` (which wraps to all ones for
/// `a = 0`) and `a − 1 + (2⁶³ − (INF − 1))` then have their top bit clear, and at least one of
/// them has it set otherwise; the top bits of both are or-ed into one word per lane.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Pivots([u64; LANES]);

impl Pivots {
    const MAGNITUDE: u64 = !(1 << 63);
    const INF: u64 = 0x7ff0_0000_0000_0000;
    const SHIFT: u64 = (1 << 63) - (Self::INF - 1);

    /// Nothing checked yet.
    pub const fn new() -> Self {
        Pivots([0; LANES])
    }

    /// Checks every lane of `s`.
    #[inline(always)]
    pub fn check(&mut self, s: F64x4) {
        for l in 0..LANES {
            let a = (s.0[l].to_bits() & Self::MAGNITUDE).wrapping_sub(1);
            self.0[l] |= a | a.wrapping_add(Self::SHIFT);
        }
    }

    /// Whether every lane of every value checked was finite and not zero.
    #[inline(always)]
    pub fn ok(self) -> bool {
        (self.0[0] | self.0[1] | self.0[2] | self.0[3]) >> 63 == 0
    }
}

impl Add for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn add(self, b: F64x4) -> F64x4 {
        lanewise!(self, b, +)
    }
}

impl Sub for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn sub(self, b: F64x4) -> F64x4 {
        lanewise!(self, b, -)
    }
}

impl Mul for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn mul(self, b: F64x4) -> F64x4 {
        lanewise!(self, b, *)
    }
}

impl Neg for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn neg(self) -> F64x4 {
        F64x4([-self.0[0], -self.0[1], -self.0[2], -self.0[3]])
    }
}

impl C64x4 {
    /// Every lane zero.
    pub const ZERO: C64x4 = C64x4 {
        re: F64x4::ZERO,
        im: F64x4::ZERO,
    };

    /// Every lane `z`.
    #[inline(always)]
    pub fn splat(z: Complex<f64>) -> Self {
        C64x4 {
            re: F64x4::splat(z.re),
            im: F64x4::splat(z.im),
        }
    }

    /// From one complex number per lane.
    #[inline(always)]
    pub fn from_lanes(z: [Complex<f64>; LANES]) -> Self {
        C64x4 {
            re: F64x4([z[0].re, z[1].re, z[2].re, z[3].re]),
            im: F64x4([z[0].im, z[1].im, z[2].im, z[3].im]),
        }
    }

    /// Lane `l`.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> Complex<f64> {
        Complex::new(self.re.0[l], self.im.0[l])
    }

    /// Sets lane `l` to `z`.
    #[inline(always)]
    pub fn set_lane(&mut self, l: usize, z: Complex<f64>) {
        self.re.0[l] = z.re;
        self.im.0[l] = z.im;
    }

    /// `re + i·im` per lane from two real vectors.
    #[inline(always)]
    pub fn new(re: F64x4, im: F64x4) -> Self {
        C64x4 { re, im }
    }

    /// `|z|²` per lane.
    #[inline(always)]
    pub fn norm_sqr(self) -> F64x4 {
        self.re * self.re + self.im * self.im
    }

    /// `z̄ / |z|²` per lane: the reciprocal as the scalar factorisations form it (one real
    /// division, then two multiplications), and `|z|²` for the caller's pivot check.
    #[inline(always)]
    pub fn recip_with_norm(self) -> (C64x4, F64x4) {
        let s = self.norm_sqr();
        let inv = s.recip();
        (
            C64x4 {
                re: self.re * inv,
                im: -(self.im * inv),
            },
            s,
        )
    }

    /// Real scaling per lane.
    #[inline(always)]
    pub fn scale(self, k: F64x4) -> Self {
        C64x4 {
            re: self.re * k,
            im: self.im * k,
        }
    }
}

impl Add for C64x4 {
    type Output = C64x4;
    #[inline(always)]
    fn add(self, b: C64x4) -> C64x4 {
        C64x4 {
            re: self.re + b.re,
            im: self.im + b.im,
        }
    }
}

impl Sub for C64x4 {
    type Output = C64x4;
    #[inline(always)]
    fn sub(self, b: C64x4) -> C64x4 {
        C64x4 {
            re: self.re - b.re,
            im: self.im - b.im,
        }
    }
}

impl Mul for C64x4 {
    type Output = C64x4;
    /// `(a+ib)(c+id) = (ac − bd) + i(ad + bc)` per lane, as [`Complex`] multiplies.
    #[inline(always)]
    fn mul(self, b: C64x4) -> C64x4 {
        C64x4 {
            re: self.re * b.re - self.im * b.im,
            im: self.re * b.im + self.im * b.re,
        }
    }
}

impl Neg for C64x4 {
    type Output = C64x4;
    #[inline(always)]
    fn neg(self) -> C64x4 {
        C64x4 {
            re: -self.re,
            im: -self.im,
        }
    }
}

impl AddAssign for C64x4 {
    #[inline(always)]
    fn add_assign(&mut self, b: C64x4) {
        *self = *self + b;
    }
}

impl SubAssign for C64x4 {
    #[inline(always)]
    fn sub_assign(&mut self, b: C64x4) {
        *self = *self - b;
    }
}

impl MulAssign for C64x4 {
    #[inline(always)]
    fn mul_assign(&mut self, b: C64x4) {
        *self = *self * b;
    }
}

/// `out += Σ_j x_j · op_j`: a matrix–vector product with the matrix stored column by column,
/// each column `out.len()` vectors of four rows (the rows padded with zeros to a multiple of
/// four), so every operation updates four rows. The sum over the columns is split into the
/// even and the odd columns (then added), so it is not the left-to-right sum to the last bit.
/// Always inlined, so that a caller compiled for AVX2 compiles it for AVX2.
///
/// # Panics
/// If `op` is not `x.len()` columns of `out.len()` vectors.
#[inline(always)]
pub fn add_columns(op: &[F64x4], x: &[f64], out: &mut [F64x4]) {
    let rows = out.len();
    assert_eq!(op.len(), rows * x.len(), "columns");
    // Up to four vectors (16 rows) accumulate in registers; taller operators go four vectors
    // at a time.
    let mut done = 0;
    while done < rows {
        let band = (rows - done).min(4);
        match band {
            1 => band_of::<1>(op, x, out, done),
            2 => band_of::<2>(op, x, out, done),
            3 => band_of::<3>(op, x, out, done),
            _ => band_of::<4>(op, x, out, done),
        }
        done += band;
    }
}

/// Rows `from .. from + 4V` of [`add_columns`], the accumulators in registers: two sets, for
/// the even and the odd columns, so that consecutive additions do not wait for each other.
#[inline(always)]
fn band_of<const V: usize>(op: &[F64x4], x: &[f64], out: &mut [F64x4], from: usize) {
    let rows = out.len();
    let mut even = [F64x4::ZERO; V];
    let mut odd = [F64x4::ZERO; V];
    let mut pairs = x.chunks_exact(2);
    let mut j = 0;
    for pair in &mut pairs {
        let (a, b) = (F64x4::splat(pair[0]), F64x4::splat(pair[1]));
        let (ca, cb) = (&op[j * rows + from..], &op[(j + 1) * rows + from..]);
        for v in 0..V {
            even[v] = even[v] + ca[v] * a;
            odd[v] = odd[v] + cb[v] * b;
        }
        j += 2;
    }
    if let [last] = pairs.remainder() {
        let a = F64x4::splat(*last);
        let ca = &op[j * rows + from..];
        for v in 0..V {
            even[v] = even[v] + ca[v] * a;
        }
    }
    for v in 0..V {
        out[from + v] = out[from + v] + (even[v] + odd[v]);
    }
}

/// [`add_columns`] as a [`Kernel`].
struct AddColumns<'a> {
    op: &'a [F64x4],
    x: &'a [f64],
    out: &'a mut [F64x4],
}

impl Kernel for AddColumns<'_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        add_columns(self.op, self.x, self.out)
    }
}

/// [`add_columns`], compiled for AVX2 when the CPU has it ([`run`] with [`Isa::detect`]).
#[inline]
pub fn add_columns_fastest(op: &[F64x4], x: &[f64], out: &mut [F64x4]) {
    run(Isa::detect(), AddColumns { op, x, out })
}

/// Writes a `rows × columns` matrix (`get(i, j)`) into `out` as the column vectors of
/// [`add_columns`]: column by column, `rows` padded with zeros to a multiple of four.
///
/// # Panics
/// If `out` is not `columns · ⌈rows/4⌉` long.
pub fn fill_columns(rows: usize, columns: usize, get: impl Fn(usize, usize) -> f64, out: &mut [F64x4]) {
    let vectors = rows.div_ceil(LANES);
    assert_eq!(out.len(), vectors * columns, "column vectors");
    for j in 0..columns {
        for v in 0..vectors {
            out[j * vectors + v] = F64x4(core::array::from_fn(|l| {
                let i = v * LANES + l;
                if i < rows { get(i, j) } else { 0.0 }
            }));
        }
    }
}

/// An instruction set a four-lane [`Kernel`] is compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Isa {
    /// The target's baseline (x86-64: SSE2): two lanes per instruction at best. The fallback,
    /// and the reference the others are tested against.
    #[default]
    Baseline,
    /// AVX2: four `f64` lanes per instruction. Requested, not promised: [`run`] falls back to
    /// [`Isa::Baseline`] on a CPU without it.
    Avx2,
}

impl Isa {
    /// The best instruction set of the running CPU ([`avx2`]).
    #[inline]
    pub fn detect() -> Isa {
        if avx2() { Isa::Avx2 } else { Isa::Baseline }
    }

    /// What [`run`] actually executes for this request on the running CPU.
    #[inline]
    pub fn effective(self) -> Isa {
        match self {
            Isa::Avx2 if avx2() => Isa::Avx2,
            _ => Isa::Baseline,
        }
    }
}

/// A computation written once and compiled once per [`Isa`] by [`run`].
///
/// The implementation must mark [`Kernel::run`] `#[inline(always)]` (and everything it calls
/// should be `#[inline(always)]` too, as the arithmetic of this module is), so that each
/// instantiation compiles the whole body with its instruction set instead of calling one
/// shared baseline copy.
pub trait Kernel {
    /// The result.
    type Output;
    /// The computation.
    fn run(self) -> Self::Output;
}

/// Runs `kernel` compiled for `isa` if the running CPU has it ([`Isa::effective`]), else for
/// the baseline. Bad requests cannot cause undefined behaviour: the check is made here, at
/// run time, every call (a cached flag).
#[inline]
pub fn run<K: Kernel>(isa: Isa, kernel: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    {
        if isa.effective() == Isa::Avx2 {
            // SAFETY: `effective` has just confirmed that the running CPU has AVX2, the only
            // feature `run_avx2` is compiled with.
            return unsafe { run_avx2(kernel) };
        }
    }
    let _ = isa;
    run_baseline(kernel)
}

/// The baseline instantiation of a kernel.
#[inline(never)]
fn run_baseline<K: Kernel>(kernel: K) -> K::Output {
    kernel.run()
}

/// The AVX2 instantiation of a kernel.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
fn run_avx2<K: Kernel>(kernel: K) -> K::Output {
    kernel.run()
}

/// Whether the running CPU has AVX2 (x86-64; false elsewhere). With `std` it is detected at
/// run time (and cached by the standard library); without, it is whether the build enables it.
#[inline]
pub fn avx2() -> bool {
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(all(feature = "std", target_arch = "x86_64")))]
    {
        cfg!(target_feature = "avx2")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn z(l: usize, k: f64) -> Complex<f64> {
        Complex::new(k * (l as f64 + 1.5) - 2.0, 0.75 * k - l as f64)
    }

    #[test]
    fn each_lane_is_the_scalar_complex_arithmetic_exactly() {
        let a = C64x4::from_lanes(core::array::from_fn(|l| z(l, 1.3)));
        let b = C64x4::from_lanes(core::array::from_fn(|l| z(l, -0.7)));
        let (inv, s) = a.recip_with_norm();
        for l in 0..LANES {
            let (x, y) = (z(l, 1.3), z(l, -0.7));
            assert_eq!((a * b).lane(l), x * y);
            assert_eq!((a + b).lane(l), x + y);
            assert_eq!((a - b).lane(l), x - y);
            assert_eq!((-a).lane(l), -x);
            let n = x.re * x.re + x.im * x.im;
            assert_eq!(s.0[l], n);
            assert_eq!(inv.lane(l), Complex::new(x.re * (1.0 / n), -(x.im * (1.0 / n))));
            // And it is the reciprocal (to rounding).
            assert!((inv.lane(l) * x - Complex::new(1.0, 0.0)).norm() < 1e-15);
        }
        let mut c = a;
        c -= b;
        c *= b;
        c += a;
        for l in 0..LANES {
            let (x, y) = (z(l, 1.3), z(l, -0.7));
            assert_eq!(c.lane(l), (x - y) * y + x);
        }
        assert!(!F64x4([1.0, 0.0, 2.0, 3.0]).all_finite_nonzero());
        assert!(!F64x4([1.0, f64::NAN, 2.0, 3.0]).all_finite_nonzero());
        assert!(F64x4([1.0, -1.0, 2.0, 3.0]).all_finite_nonzero());
    }

    /// The column product against the plain sum, five rows (one padded vector) by three
    /// columns, both builds.
    #[test]
    fn column_products_are_the_matrix_vector_product() {
        let a = |i: usize, j: usize| (i * 3 + j) as f64 - 4.5;
        let mut op = [F64x4::ZERO; 6];
        fill_columns(5, 3, a, &mut op);
        let x = [0.5, -2.0, 3.25];
        for product in [add_columns, add_columns_fastest] {
            let mut out = [F64x4::splat(1.0); 2];
            product(&op, &x, &mut out);
            for i in 0..8 {
                let expected = if i < 5 {
                    1.0 + (0..3).map(|j| a(i, j) * x[j]).sum::<f64>()
                } else {
                    1.0
                };
                // Small integers and halves: every partial sum is exact.
                assert_eq!(out[i / 4].0[i % 4], expected, "row {i}");
            }
        }
        // 37 rows (ten vectors: bands of 4, 4 and 2) by 7 columns, against the plain sum.
        let b = |i: usize, j: usize| ((i * 7 + j * 3) % 11) as f64 * 0.37 - 1.1;
        let mut op = [F64x4::ZERO; 70];
        fill_columns(37, 7, b, &mut op);
        let x: [f64; 7] = core::array::from_fn(|j| 0.3 * j as f64 - 0.8);
        for product in [add_columns, add_columns_fastest] {
            let mut out = [F64x4::ZERO; 10];
            product(&op, &x, &mut out);
            for i in 0..40 {
                let expected: f64 = if i < 37 {
                    (0..7).map(|j| b(i, j) * x[j]).sum()
                } else {
                    0.0
                };
                let got = out[i / 4].0[i % 4];
                assert!((got - expected).abs() <= 1e-14, "row {i}: {got} vs {expected}");
            }
        }
    }

    #[test]
    fn pivots_checks_exactly_what_the_scalar_test_checks() {
        let values = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 4.0,
            5e-324,
            1.0,
            -3.5,
            f64::MAX,
            -f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            f64::from_bits(0x7ff0_0000_0000_0001),
            f64::from_bits(0x7fef_ffff_ffff_ffff),
        ];
        for &x in &values {
            for l in 0..LANES {
                let mut lanes = F64x4::splat(1.25);
                lanes.0[l] = x;
                let mut p = Pivots::new();
                p.check(F64x4::splat(2.0));
                p.check(lanes);
                p.check(F64x4::splat(7.0));
                assert_eq!(p.ok(), x != 0.0 && x.is_finite(), "{x:e} in lane {l}");
            }
        }
        assert!(Pivots::new().ok());
    }
}
