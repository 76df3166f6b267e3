//! Natural frequencies, damping ratios and mode shapes of a linear ride model.
//!
//! # Model
//!
//! The free motion of a linearised ride model with `N` generalised coordinates `q` is
//!
//! ```text
//! M q̈ + C q̇ + K q = 0
//! ```
//!
//! with `M`, `C`, `K` real, symmetric `N × N` matrices in SI units (kg, N·s/m, N/m, or their
//! rotational counterparts). `M` must be positive definite; `C` and `K` are usually positive
//! semi-definite (a coordinate that no spring touches, such as a free fore-aft coordinate, makes
//! `K` singular).
//!
//! # Input checks
//!
//! Every public function validates its input and returns a [`ModesError`] instead of panicking:
//!
//! * all matrices square and of the same size ([`ModesError::DimensionMismatch`]);
//! * all entries finite ([`ModesError::NonFinite`]);
//! * each matrix symmetric: an entry pair with `|A_ij − A_ji| > 1e-9 · max|A|`
//!   ([`SYMMETRY_TOLERANCE`]) is rejected with [`ModesError::NotSymmetric`] (the worst pair is
//!   named); smaller asymmetries are treated as round-off and removed by using `(A + Aᵀ)/2`;
//! * `M` numerically positive definite ([`ModesError::MassNotPositiveDefinite`], see below).
//!
//! An empty (`0 × 0`) model is valid and has no modes.
//!
//! # Undamped modes
//!
//! The undamped problem is the symmetric-definite generalised eigenproblem
//! `K φ = ω² M φ`. It is reduced to a standard symmetric problem:
//!
//! 1. Jacobi scaling `D = diag(M_ii)^(-1/2)`, rounded to powers of two so that the scaling is
//!    exact: `M_s = D M D` has a diagonal in `[0.5, 2)` whatever the units of the coordinates
//!    (metres next to radians, kilograms next to kg·m²).
//! 2. Cholesky factorisation `M_s = L Lᵀ`. `M` is declared not positive definite if the
//!    factorisation breaks down or a pivot satisfies `L_ii² ≤ 16 · N · ε` (`ε` = machine epsilon).
//!    The Cholesky backward error of a unit-diagonal matrix is of order `N ε`, so such a pivot
//!    cannot be told apart from zero: some combination of coordinates carries (almost) no
//!    kinetic energy.
//! 3. `A = L⁻¹ (D K D) L⁻ᵀ` (two triangular solves), symmetrised, eigen-decomposed by the
//!    symmetric QR algorithm: `A = Y Λ Yᵀ`.
//! 4. Back-transformation `Φ = D L⁻ᵀ Y`, which gives `Φᵀ M Φ = I` and `Φᵀ K Φ = Λ`.
//!
//! Eigenvalues `ω²` are returned in ascending order. Each shape column is given the sign that
//! makes its component of largest magnitude positive (components equal in magnitude to within a
//! relative `1e-9` are resolved towards the lowest index), so results are reproducible.
//!
//! **Rigid-body tolerance.** An eigenvalue with `|ω²| ≤ 1e-9 · max_i |ω²_i|`
//! ([`RIGID_BODY_TOLERANCE`]) is set to exactly zero and its mode is a rigid-body mode. The
//! symmetric eigensolver's absolute error is about `ε · max|ω²|`, so the threshold sits several
//! orders of magnitude above round-off while still resolving any physical frequency down to
//! `√(1e-9) ≈ 3·10⁻⁵` of the highest one. If every eigenvalue is zero (`K = 0`) every mode is
//! rigid.
//!
//! **Negative stiffness.** An eigenvalue below `−1e-9 · max|ω²|` means that `K` is indefinite:
//! the equilibrium is statically unstable (divergent) in that direction. It is kept as a negative
//! `ω²`, and [`Mode::undamped_hz`] reports it with a negative sign, `−√|ω²| / 2π`.
//!
//! # Damped poles
//!
//! The poles are the `2N` eigenvalues `λ` of the state matrix
//!
//! ```text
//! A = [    0        I    ]
//!     [ −M⁻¹K    −M⁻¹C   ]
//! ```
//!
//! i.e. the roots of `det(λ² M + λ C + K) = 0`. They are computed from a similar matrix that is
//! better balanced: with the undamped shapes `q = Φ η`, `K̂ = Φᵀ K Φ ≈ diag(ω²)`,
//! `Ĉ = Φᵀ C Φ`, and the scaled state `z = [S η; η̇]`, `S = diag(s_i)`,
//!
//! ```text
//! A_s = [     0       S  ]        A_s = T⁻¹ A T,   T = [ Φ S⁻¹   0 ]
//!       [ −K̂ S⁻¹    −Ĉ ]                               [   0     Φ ]
//! ```
//!
//! with `s_i = √|ω²_i|` for a non-rigid mode and `s_i = √max|ω²|` (or 1 s⁻¹ when `K = 0`) for a
//! rigid one. (`A_s` uses `M⁻¹ = Φ Φᵀ`, exact up to the round-off in `Φᵀ M Φ = I`.) Every
//! block of `A_s` then has entries of the size of the frequencies themselves, which keeps the
//! absolute eigenvalue error near `ε · max(ω_max, ‖Ĉ‖)` instead of `ε · ‖M⁻¹K‖`. The
//! eigenvalues are taken from the real Schur form (Francis double-shift QR); each 2 × 2 block
//! of the quasi-triangular factor is solved in closed form, as a conjugate pair or as two real
//! roots.
//!
//! # Matching poles to undamped modes
//!
//! Each undamped mode owns two poles: a complex-conjugate pair (under-damped), or two real
//! poles (over-damped, critically damped or rigid-body). Sorting by `|λ|` is not enough: the two
//! real poles of an over-damped mode straddle its undamped frequency (`λ₁ λ₂ ≈ ω²`) and
//! interleave with the poles of other modes. Instead:
//!
//! 1. *Candidates* are the poles with `Im λ > 0` (standing for their conjugate pair, weight 2)
//!    and the real poles (weight 1). The two halves of the complex plane are checked to hold the
//!    same number of poles.
//! 2. For each candidate the complex mode shape is the null vector of the modal quadratic
//!    pencil `Q(λ) = λ² I + λ Ĉ + K̂` (i.e. of `λ² M + λ C + K` in modal coordinates). It is
//!    found by two steps of inverse iteration with a complex LU factorisation of `Q(λ)`, started
//!    from a fixed, deliberately irregular vector. If the factorisation has an exactly zero pivot
//!    the pole is shifted by `10⁻¹²`, `10⁻⁹` and then `10⁻⁶` times the largest pole modulus (in
//!    the direction `e^{iπ/4}`) until it succeeds; the shift barely changes the computed vector
//!    because inverse iteration converges at the rate `|shift| / (distance to the next pole)`.
//! 3. The correlation of candidate shape `ψ = Φ η` with undamped shape `φ_j` is the
//!    **mass-weighted modal assurance criterion**
//!    `MAC_M = |φ_jᵀ M ψ|² / ((φ_jᵀ M φ_j)(ψᴴ M ψ)) = |η_j|² / ‖η‖²`. Weighting by `M` makes the
//!    criterion independent of the coordinates' units and gives exactly 0 between distinct
//!    undamped shapes (they are `M`-orthogonal). See [`mass_weighted_mac`]; the unweighted
//!    textbook criterion is [`mac`].
//! 4. Greedy assignment on descending MAC: every (candidate, mode) pair is visited in order of
//!    decreasing MAC, and the candidate is given to the mode if both are still open, the mode has
//!    room for the candidate's weight, and the assignment keeps the rest solvable — a real pole
//!    may occupy an empty mode only while more modes stay empty than complex candidates remain
//!    unassigned. With that rule the greedy pass always places every pole: the slack
//!    "empty modes − unplaced complex candidates" starts non-negative and never increases, so
//!    once a real pole has been turned away no real pole opens a mode again, and every
//!    half-filled mode was opened while the slack was positive, when the turned-away pole
//!    could have joined it as well. Two real poles therefore always end up together in one
//!    mode. (The result is still checked, and a failure is reported as
//!    [`ModesError::EigenFailed`].)
//!
//! The greedy rule is a heuristic: with strongly non-proportional damping undamped and damped
//! shapes can differ so much that "the damped version of undamped mode j" is not well defined.
//! For classical (proportional) damping the damped shapes equal the undamped ones and the
//! assignment is exact; with repeated frequencies any split of the repeated poles is as good as
//! another.
//!
//! # Reported quantities
//!
//! For a mode with the complex pole `λ` (`Im λ > 0`): `damped_hz = Im λ / 2π` and
//! `damping_ratio = −Re λ / |λ|`. For a mode with two real poles `λ₁`, `λ₂` and `λ₁ λ₂ > 0`:
//! `damped_hz = 0` and `damping_ratio = −(λ₁ + λ₂) / (2 √(λ₁ λ₂))`, which is `≥ 1` for a stable
//! over-damped mode and agrees with the first formula at critical damping. A real pair with
//! `λ₁ λ₂ ≤ 0` only occurs for a divergent (negative-stiffness) mode, where a damping ratio is not
//! defined; it is reported as 0. Rigid-body modes report `damped_hz = 0` and
//! `damping_ratio = 0`; their poles (near 0, or `0` and a real decay pole when the free coordinate
//! has damping to ground) take part in the matching so that other modes cannot claim them.
//!
//! A negative `damping_ratio` means a growing (unstable) oscillation.
//!
//! # Tolerances
//!
//! | constant | value | use |
//! |---|---|---|
//! | [`SYMMETRY_TOLERANCE`] | `1e-9` | largest accepted asymmetry, relative to the largest entry |
//! | [`RIGID_BODY_TOLERANCE`] | `1e-9` | eigenvalue `ω²` within `tol · max(abs ω²)` of 0: rigid body |
//! | mass pivot | `16 N ε` | Cholesky pivot of the Jacobi-scaled `M` below which `M` is singular |
//! | shape tie | `1e-9` | relative tie between largest components when fixing shape signs |

use std::f64::consts::{FRAC_PI_4, PI};
use std::fmt;

use nalgebra::{Cholesky, Complex, DMatrix, DVector, Schur, SymmetricEigen};

/// Largest accepted asymmetry `|A_ij − A_ji|`, relative to the largest entry magnitude of `A`.
pub const SYMMETRY_TOLERANCE: f64 = 1e-9;

pub use crate::balance::RIGID_BODY_TOLERANCE;

/// Multiple of `N ε` below which a Cholesky pivot of the Jacobi-scaled mass matrix counts as 0.
const MASS_PIVOT_FACTOR: f64 = 16.0;

/// Relative tolerance within which two components count as equally large (sign convention).
const TIE_TOLERANCE: f64 = 1e-9;

/// Relative pole shifts tried, in order, when the pencil factorisation hits a zero pivot.
const INVERSE_ITERATION_SHIFTS: [f64; 4] = [0.0, 1e-12, 1e-9, 1e-6];

/// One vibration mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Natural frequency of the undamped system `(M, K)`, Hz: `√ω² / 2π`. Exactly 0 for a
    /// rigid-body mode; negative (`−√|ω²| / 2π`) for a divergent mode of an indefinite `K`.
    pub undamped_hz: f64,
    /// Damped natural frequency `|Im λ| / 2π` of the matching state-space pole, Hz; 0 for
    /// over-damped, critically damped (real-pole) and rigid-body modes.
    pub damped_hz: f64,
    /// Damping ratio `ζ = −Re λ / |λ|` of the matching pole; for two real poles
    /// `ζ = −(λ₁ + λ₂) / (2 √(λ₁ λ₂))` (≥ 1 when over-damped). 0 for rigid-body modes.
    pub damping_ratio: f64,
    /// Undamped mode shape, scaled so that its component of largest magnitude is `+1`.
    pub shape: DVector<f64>,
    /// `true` when the undamped frequency is zero to within [`RIGID_BODY_TOLERANCE`] (`K` is
    /// singular in that direction, e.g. a free fore-aft coordinate).
    pub rigid_body: bool,
}

impl Mode {
    /// How the mode's kinetic energy is distributed over the coordinates:
    /// `M_ii φ_i² / Σ_j M_jj φ_j²`, each coordinate's own inertia times its squared amplitude.
    /// The shares are positive, sum to 1 and, unlike the shape's components, do not depend on
    /// the coordinates' units (m against rad). The coupling terms `M_ij φ_i φ_j` of a
    /// non-diagonal `M` (a coordinate not at its body's centre of mass) belong to no single
    /// coordinate and are left out. `mass` must be the `M` the mode was computed with; a zero
    /// or non-finite total gives NaN shares.
    pub fn kinetic_energy_shares(&self, mass: &DMatrix<f64>) -> DVector<f64> {
        let own = DVector::from_fn(self.shape.len(), |i, _| {
            mass[(i, i)] * self.shape[i] * self.shape[i]
        });
        let total = own.sum();
        if !(total.is_finite() && total > 0.0) {
            return DVector::from_element(self.shape.len(), f64::NAN);
        }
        own / total
    }
}

/// Why a modal analysis could not be carried out.
#[derive(Debug, Clone, PartialEq)]
pub enum ModesError {
    /// A matrix is not square, or not the size of the mass matrix.
    DimensionMismatch {
        /// `"M"`, `"C"` or `"K"`.
        matrix: &'static str,
        /// Rows of the offending matrix.
        rows: usize,
        /// Columns of the offending matrix.
        cols: usize,
        /// The expected size `N` (the number of rows of `M`).
        expected: usize,
    },
    /// `|A_ij − A_ji|` exceeds [`SYMMETRY_TOLERANCE`] times the largest entry of the matrix.
    /// `row < col` name the worst pair (zero-based).
    NotSymmetric {
        /// `"M"`, `"C"` or `"K"`.
        matrix: &'static str,
        /// Zero-based row of the worst asymmetric entry (`row < col`).
        row: usize,
        /// Zero-based column of the worst asymmetric entry.
        col: usize,
    },
    /// The mass matrix is not (numerically) positive definite.
    MassNotPositiveDefinite,
    /// A matrix holds a NaN or an infinity.
    NonFinite {
        /// `"M"`, `"C"` or `"K"`.
        matrix: &'static str,
    },
    /// An eigenvalue iteration did not converge, or the computation overflowed.
    EigenFailed(String),
}

impl fmt::Display for ModesError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::DimensionMismatch {
                matrix,
                rows,
                cols,
                expected,
            } => write!(
                f,
                "matrix {matrix} is {rows}×{cols}, but the model has {expected} coordinates: \
                 M, C and K must all be square and {expected}×{expected}"
            ),
            Self::NotSymmetric { matrix, row, col } => write!(
                f,
                "matrix {matrix} is not symmetric: entries ({row}, {col}) and ({col}, {row}) \
                 (zero-based) differ by more than {SYMMETRY_TOLERANCE:e} of its largest entry"
            ),
            Self::MassNotPositiveDefinite => write!(
                f,
                "mass matrix M is not positive definite: every coordinate, and every \
                 combination of coordinates, must carry positive mass or inertia"
            ),
            Self::NonFinite { matrix } => {
                write!(f, "matrix {matrix} contains a NaN or infinite entry")
            }
            Self::EigenFailed(why) => write!(f, "modal analysis failed: {why}"),
        }
    }
}

impl std::error::Error for ModesError {}

/// All vibration modes of `M q̈ + C q̇ + K q = 0`, sorted by [`Mode::undamped_hz`] ascending.
///
/// Computes the undamped modes (see [`undamped`]), the `2N` state-space poles (see
/// [`state_space_poles`]) and assigns two poles to each undamped mode by the mass-weighted modal
/// assurance criterion, as described in the [module documentation](self).
///
/// # Errors
///
/// [`ModesError::DimensionMismatch`], [`ModesError::NonFinite`], [`ModesError::NotSymmetric`] or
/// [`ModesError::MassNotPositiveDefinite`] for invalid input; [`ModesError::EigenFailed`] if an
/// eigenvalue iteration does not converge or the numbers overflow.
pub fn modes(m: &DMatrix<f64>, c: &DMatrix<f64>, k: &DMatrix<f64>) -> Result<Vec<Mode>, ModesError> {
    let system = System::new(m, Some(c), k)?;
    let reduction = reduce(&system.m, &system.k)?;
    let n = system.m.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    let (omega_sq, rigid) = classify(&reduction.omega_sq);
    let modal = ModalSystem::new(&reduction, &system.c, &system.k, &rigid);
    let poles = modal.poles()?;
    let assignment = assign_poles(&modal, &poles)?;

    let mut out = Vec::with_capacity(n);
    for (j, owned) in assignment.iter().enumerate() {
        let w = omega_sq[j];
        let undamped_hz = w.signum() * w.abs().sqrt() / (2.0 * PI);
        let (damped_hz, damping_ratio) = if rigid[j] { (0.0, 0.0) } else { damping_of(owned) };
        let column = reduction.phi.column(j).into_owned();
        let shape = match dominant_index(column.as_slice()) {
            Some(i) => column.unscale(column[i]),
            None => column,
        };
        out.push(Mode {
            undamped_hz,
            damped_hz,
            damping_ratio,
            shape,
            rigid_body: rigid[j],
        });
    }
    Ok(out)
}

/// Undamped eigen-solution of `K φ = ω² M φ`.
///
/// Returns `(ω², Φ)`: the eigenvalues `ω²` in rad²/s², ascending, and the shapes as the columns
/// of `Φ`, normalised to `Φᵀ M Φ = I` (mass-orthonormal) with the sign that makes each column's
/// component of largest magnitude positive. Eigenvalues within [`RIGID_BODY_TOLERANCE`] of zero
/// are returned as exactly 0; a negative value means `K` is indefinite.
///
/// # Errors
///
/// As for [`modes`], without the checks on `C`.
pub fn undamped(m: &DMatrix<f64>, k: &DMatrix<f64>) -> Result<(DVector<f64>, DMatrix<f64>), ModesError> {
    let system = System::new(m, None, k)?;
    let reduction = reduce(&system.m, &system.k)?;
    let (omega_sq, _) = classify(&reduction.omega_sq);
    Ok((omega_sq, reduction.phi))
}

/// The `2N` eigenvalues of the state matrix `A = [[0, I], [−M⁻¹K, −M⁻¹C]]`, i.e. the roots of
/// `det(λ² M + λ C + K) = 0`, in rad/s.
///
/// Complex poles come in exact conjugate pairs. The list is sorted by modulus `|λ|`, then by
/// imaginary part, then by real part (ascending), so that the conjugate with negative imaginary
/// part comes first. The poles are computed from a balanced similar matrix (see the
/// [module documentation](self)); no rounding to zero is applied.
///
/// # Errors
///
/// As for [`modes`].
pub fn state_space_poles(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<Vec<Complex<f64>>, ModesError> {
    let system = System::new(m, Some(c), k)?;
    let reduction = reduce(&system.m, &system.k)?;
    if system.m.nrows() == 0 {
        return Ok(Vec::new());
    }
    let (_, rigid) = classify(&reduction.omega_sq);
    let modal = ModalSystem::new(&reduction, &system.c, &system.k, &rigid);
    let mut poles = modal.poles()?;
    poles.sort_by(|a, b| {
        a.norm()
            .total_cmp(&b.norm())
            .then(a.im.total_cmp(&b.im))
            .then(a.re.total_cmp(&b.re))
    });
    Ok(poles)
}

/// Modal assurance criterion between a complex shape `a` and a real shape `b`:
/// `|bᵀ a|² / ((bᵀ b)(aᴴ a))`, a number in `[0, 1]` that is 1 when `a` is a (complex) multiple
/// of `b` and 0 when they are orthogonal.
///
/// Returns 0 when the lengths differ, when either vector is zero, or when an entry is not finite.
/// The unweighted criterion depends on the units of the coordinates; [`modes`] uses
/// [`mass_weighted_mac`] instead.
#[must_use]
pub fn mac(a: &DVector<Complex<f64>>, b: &DVector<f64>) -> f64 {
    if a.len() != b.len() {
        return 0.0;
    }
    let cross: Complex<f64> = a.iter().zip(b.iter()).map(|(ai, &bi)| *ai * bi).sum();
    let aa: f64 = a.iter().map(Complex::norm_sqr).sum();
    let bb: f64 = b.iter().map(|x| x * x).sum();
    ratio(cross.norm_sqr(), aa * bb)
}

/// Mass-weighted modal assurance criterion
/// `|bᵀ M a|² / ((bᵀ M b)(aᴴ M a))` between a complex shape `a` and a real shape `b`.
///
/// For a symmetric positive definite `M` this is the squared cosine of the angle between the
/// shapes in the kinetic-energy inner product: it does not depend on the units of the
/// coordinates and is exactly 0 between two distinct undamped mode shapes. Returns 0 when the
/// sizes disagree, when either shape has zero (or negative) `M`-norm, or when a value is not
/// finite.
#[must_use]
pub fn mass_weighted_mac(a: &DVector<Complex<f64>>, b: &DVector<f64>, m: &DMatrix<f64>) -> f64 {
    let n = b.len();
    if a.len() != n || m.nrows() != n || m.ncols() != n {
        return 0.0;
    }
    let mb = m * b;
    let cross: Complex<f64> = a.iter().zip(mb.iter()).map(|(ai, &x)| *ai * x).sum();
    let bmb = b.dot(&mb);
    let a_re = a.map(|z| z.re);
    let a_im = a.map(|z| z.im);
    let ama = a_re.dot(&(m * &a_re)) + a_im.dot(&(m * &a_im));
    if bmb <= 0.0 || ama <= 0.0 {
        return 0.0;
    }
    ratio(cross.norm_sqr(), ama * bmb)
}

/// `num / den` when both are finite and `den > 0`, clamped to `[0, 1]`; 0 otherwise.
fn ratio(num: f64, den: f64) -> f64 {
    if num.is_finite() && den.is_finite() && den > 0.0 {
        (num / den).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// Validated and symmetrised model matrices.
struct System {
    m: DMatrix<f64>,
    c: DMatrix<f64>,
    k: DMatrix<f64>,
}

impl System {
    /// Checks sizes, finiteness and symmetry, in that order, and symmetrises. A missing `C` is
    /// taken as zero.
    fn new(m: &DMatrix<f64>, c: Option<&DMatrix<f64>>, k: &DMatrix<f64>) -> Result<Self, ModesError> {
        let n = m.nrows();
        let mut named = vec![("M", m)];
        if let Some(c) = c {
            named.push(("C", c));
        }
        named.push(("K", k));
        for &(matrix, a) in &named {
            if a.nrows() != n || a.ncols() != n {
                return Err(ModesError::DimensionMismatch {
                    matrix,
                    rows: a.nrows(),
                    cols: a.ncols(),
                    expected: n,
                });
            }
        }
        for &(matrix, a) in &named {
            if !a.iter().all(|x| x.is_finite()) {
                return Err(ModesError::NonFinite { matrix });
            }
        }
        Ok(Self {
            m: symmetrised("M", m)?,
            c: match c {
                Some(c) => symmetrised("C", c)?,
                None => DMatrix::zeros(n, n),
            },
            k: symmetrised("K", k)?,
        })
    }
}

/// `(A + Aᵀ) / 2`, or [`ModesError::NotSymmetric`] naming the worst pair if some
/// `|A_ij − A_ji| > SYMMETRY_TOLERANCE · max|A|`. `A` must be square and finite.
fn symmetrised(matrix: &'static str, a: &DMatrix<f64>) -> Result<DMatrix<f64>, ModesError> {
    let n = a.nrows();
    let limit = SYMMETRY_TOLERANCE * a.amax();
    let mut worst: Option<(f64, usize, usize)> = None;
    for row in 0..n {
        for col in row + 1..n {
            let gap = (a[(row, col)] - a[(col, row)]).abs();
            if gap > limit && worst.is_none_or(|(g, _, _)| gap > g) {
                worst = Some((gap, row, col));
            }
        }
    }
    if let Some((_, row, col)) = worst {
        return Err(ModesError::NotSymmetric { matrix, row, col });
    }
    Ok(symmetric_part(a))
}

/// `A/2 + Aᵀ/2` (halving first so that the sum cannot overflow).
fn symmetric_part(a: &DMatrix<f64>) -> DMatrix<f64> {
    let half = a * 0.5;
    &half + half.transpose()
}

/// Raw undamped eigen-solution.
struct Reduction {
    /// Eigenvalues `ω²`, ascending, not rounded.
    omega_sq: DVector<f64>,
    /// Mass-orthonormal shapes as columns, in the order of `omega_sq`.
    phi: DMatrix<f64>,
}

/// Iteration budget for the QR-type eigensolvers on a matrix of size `dim`.
fn iteration_budget(dim: usize) -> usize {
    10_000 + 1_000 * dim
}

/// Power of two nearest to `1 / √x` for `x > 0`, so that scaling by it is exact.
fn inv_sqrt_pow2(x: f64) -> f64 {
    let exponent = (-0.5 * x.log2()).round().clamp(-1000.0, 1000.0);
    // The clamp keeps the exponent in the range where powi of 2 is exact and finite.
    2f64.powi(exponent as i32)
}

/// `D A D` for the diagonal `D = diag(d)`.
fn scale_both(a: &DMatrix<f64>, d: &DVector<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| d[i] * a[(i, j)] * d[j])
}

/// Cholesky reduction of `K φ = ω² M φ` (module documentation, steps 1–4). `m` and `k` are
/// validated, symmetric and of equal size.
fn reduce(m: &DMatrix<f64>, k: &DMatrix<f64>) -> Result<Reduction, ModesError> {
    let n = m.nrows();
    if n == 0 {
        return Ok(Reduction {
            omega_sq: DVector::zeros(0),
            phi: DMatrix::zeros(0, 0),
        });
    }
    let mut d = DVector::zeros(n);
    for i in 0..n {
        let mii = m[(i, i)];
        if mii <= 0.0 {
            return Err(ModesError::MassNotPositiveDefinite);
        }
        d[i] = inv_sqrt_pow2(mii);
    }
    let chol = Cholesky::new(scale_both(m, &d)).ok_or(ModesError::MassNotPositiveDefinite)?;
    let l = chol.l();
    let pivot_floor = MASS_PIVOT_FACTOR * n as f64 * f64::EPSILON;
    if l.diagonal().iter().any(|&p| p * p <= pivot_floor) {
        return Err(ModesError::MassNotPositiveDefinite);
    }

    let overflow = || {
        ModesError::EigenFailed("the numbers overflowed: stiffness too large relative to mass".to_string())
    };
    let x = l
        .solve_lower_triangular(&scale_both(k, &d))
        .ok_or_else(overflow)?;
    let a = l.solve_lower_triangular(&x.transpose()).ok_or_else(overflow)?;
    let a = symmetric_part(&a);
    if !a.iter().all(|v| v.is_finite()) {
        return Err(overflow());
    }

    let eigen = SymmetricEigen::try_new(a, f64::EPSILON, iteration_budget(n)).ok_or_else(|| {
        ModesError::EigenFailed("the symmetric eigenvalue iteration did not converge".to_string())
    })?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eigen.eigenvalues[i].total_cmp(&eigen.eigenvalues[j]));
    let omega_sq = DVector::from_fn(n, |i, _| eigen.eigenvalues[order[i]]);
    let y = DMatrix::from_fn(n, n, |i, j| eigen.eigenvectors[(i, order[j])]);

    let mut phi = l.tr_solve_lower_triangular(&y).ok_or_else(overflow)?;
    for (i, mut row) in phi.row_iter_mut().enumerate() {
        row *= d[i];
    }
    for mut column in phi.column_iter_mut() {
        if let Some(i) = dominant_index(column.as_slice())
            && column[i] < 0.0
        {
            column.neg_mut();
        }
    }
    if !phi.iter().chain(omega_sq.iter()).all(|v| v.is_finite()) {
        return Err(overflow());
    }
    Ok(Reduction { omega_sq, phi })
}

/// Rounds eigenvalues within [`RIGID_BODY_TOLERANCE`] of zero to zero and flags them rigid.
fn classify(omega_sq: &DVector<f64>) -> (DVector<f64>, Vec<bool>) {
    let max_abs = omega_sq.amax();
    let rigid: Vec<bool> = omega_sq
        .iter()
        .map(|&w| crate::balance::is_rigid(w, max_abs))
        .collect();
    let rounded = DVector::from_fn(omega_sq.len(), |i, _| if rigid[i] { 0.0 } else { omega_sq[i] });
    (rounded, rigid)
}

/// Index of the component of largest magnitude; components within a relative
/// [`TIE_TOLERANCE`] of the largest count as equal and the lowest index wins. `None` for an
/// empty, zero or non-finite vector.
fn dominant_index(values: &[f64]) -> Option<usize> {
    let largest = values.iter().fold(0.0_f64, |acc, v| acc.max(v.abs()));
    if !(largest.is_finite() && largest > 0.0) {
        return None;
    }
    values
        .iter()
        .position(|v| v.abs() >= (1.0 - TIE_TOLERANCE) * largest)
}

/// The model in undamped modal coordinates, with the balanced state matrix.
struct ModalSystem {
    /// `Φᵀ K Φ` (≈ `diag(ω²)`).
    khat: DMatrix<f64>,
    /// `Φᵀ C Φ`.
    chat: DMatrix<f64>,
    /// State scaling `s_i` (rad/s).
    scale: DVector<f64>,
}

impl ModalSystem {
    fn new(reduction: &Reduction, c: &DMatrix<f64>, k: &DMatrix<f64>, rigid: &[bool]) -> Self {
        let phi = &reduction.phi;
        let khat = symmetric_part(&(phi.transpose() * k * phi));
        let chat = symmetric_part(&(phi.transpose() * c * phi));
        let max_abs = reduction.omega_sq.amax();
        let scale = DVector::from_fn(rigid.len(), |i, _| {
            crate::balance::state_scale(reduction.omega_sq[i], rigid[i], max_abs)
        });
        Self { khat, chat, scale }
    }

    /// The `2N` eigenvalues of the balanced modal state matrix `A_s`.
    fn poles(&self) -> Result<Vec<Complex<f64>>, ModesError> {
        let n = self.khat.nrows();
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        crate::balance::balanced_state(
            n,
            |i, j| self.khat[(i, j)],
            |i, j| self.chat[(i, j)],
            |i| self.scale[i],
            |r, c, v| a[(r, c)] = v,
        );
        if !a.iter().all(|v| v.is_finite()) {
            return Err(ModesError::EigenFailed(
                "the numbers overflowed while forming the state matrix".to_string(),
            ));
        }
        let schur = Schur::try_new(a, f64::EPSILON, iteration_budget(2 * n)).ok_or_else(|| {
            ModesError::EigenFailed("the QR iteration for the state-space poles did not converge".to_string())
        })?;
        let (_, t) = schur.unpack();
        let poles = quasi_triangular_eigenvalues(&t);
        if !poles.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
            return Err(ModesError::EigenFailed(
                "the state-space poles are not finite".to_string(),
            ));
        }
        Ok(poles)
    }

    /// Normalised null vector of `λ² I + λ Ĉ + K̂` by inverse iteration, or `None` if every
    /// shifted factorisation failed.
    fn null_vector(&self, lambda: Complex<f64>, shift_unit: f64) -> Option<DVector<Complex<f64>>> {
        let n = self.khat.nrows();
        let start = DVector::from_fn(n, |i, _| {
            let t = i as f64 + 1.0;
            Complex::new(
                1.0 + (t * 0.618_033_988_749_895).fract(),
                (t * 0.414_213_562_373_095).fract() - 0.5,
            )
        });
        'shifts: for relative in INVERSE_ITERATION_SHIFTS {
            let mu = lambda + Complex::from_polar(relative * shift_unit, FRAC_PI_4);
            let pencil = DMatrix::from_fn(n, n, |i, j| {
                let diagonal = if i == j { mu * mu } else { Complex::new(0.0, 0.0) };
                diagonal + mu * self.chat[(i, j)] + self.khat[(i, j)]
            });
            let lu = pencil.lu();
            let mut x = start.clone();
            for _ in 0..2 {
                let Some(y) = lu.solve(&x) else {
                    continue 'shifts;
                };
                let size = y.iter().fold(0.0_f64, |acc, z| acc.max(z.norm()));
                if !(size.is_finite() && size > 0.0) {
                    continue 'shifts;
                }
                x = y.map(|z| z / size);
            }
            return Some(x);
        }
        None
    }
}

/// Eigenvalues of a real quasi-upper-triangular (real Schur) matrix: the diagonal 1 × 1 blocks,
/// and each 2 × 2 block solved in closed form (a conjugate pair, or two real roots when its
/// discriminant is non-negative).
fn quasi_triangular_eigenvalues(t: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let dim = t.nrows();
    let mut out = Vec::with_capacity(dim);
    let mut i = 0;
    while i < dim {
        if i + 1 == dim || t[(i + 1, i)] == 0.0 {
            out.push(Complex::new(t[(i, i)], 0.0));
            i += 1;
            continue;
        }
        let (a, b, c, d) = (t[(i, i)], t[(i, i + 1)], t[(i + 1, i)], t[(i + 1, i + 1)]);
        let half_trace = 0.5 * (a + d);
        let p = 0.5 * (a - d);
        let discriminant = p * p + b * c;
        if discriminant >= 0.0 {
            // Two real roots; compute the larger-magnitude one without cancellation and the
            // other from the determinant.
            let root = discriminant.sqrt();
            let big = if half_trace >= 0.0 {
                half_trace + root
            } else {
                half_trace - root
            };
            let det = a * d - b * c;
            let small = if big != 0.0 { det / big } else { 0.0 };
            out.push(Complex::new(big, 0.0));
            out.push(Complex::new(small, 0.0));
        } else {
            let im = (-discriminant).sqrt();
            out.push(Complex::new(half_trace, im));
            out.push(Complex::new(half_trace, -im));
        }
        i += 2;
    }
    out
}

/// A pole standing for its share of a mode.
#[derive(Debug, Clone, Copy)]
enum Candidate {
    /// A pole with `Im λ > 0`; its conjugate is implied. Fills a mode on its own.
    Pair(Complex<f64>),
    /// A real pole; two of them fill a mode.
    Real(f64),
}

impl Candidate {
    fn weight(self) -> u8 {
        match self {
            Self::Pair(_) => 2,
            Self::Real(_) => 1,
        }
    }

    fn pole(self) -> Complex<f64> {
        match self {
            Self::Pair(z) => z,
            Self::Real(x) => Complex::new(x, 0.0),
        }
    }
}

/// Assigns the poles to the undamped modes by greedy descending mass-weighted MAC (module
/// documentation). Returns, for each mode, the candidates it received.
fn assign_poles(modal: &ModalSystem, poles: &[Complex<f64>]) -> Result<Vec<Vec<Candidate>>, ModesError> {
    let n = modal.khat.nrows();
    let upper = poles.iter().filter(|z| z.im > 0.0).count();
    let lower = poles.iter().filter(|z| z.im < 0.0).count();
    if upper != lower || poles.len() != 2 * n {
        return Err(ModesError::EigenFailed(
            "the state-space poles do not form conjugate pairs".to_string(),
        ));
    }
    let candidates: Vec<Candidate> = poles
        .iter()
        .filter_map(|z| {
            if z.im > 0.0 {
                Some(Candidate::Pair(*z))
            } else if z.im == 0.0 {
                Some(Candidate::Real(z.re))
            } else {
                None
            }
        })
        .collect();

    let largest = poles.iter().fold(0.0_f64, |acc, z| acc.max(z.norm()));
    let shift_unit = if largest > 0.0 { largest } else { 1.0 };
    let mut scored: Vec<(f64, usize, usize)> = Vec::with_capacity(candidates.len() * n);
    for (ci, candidate) in candidates.iter().enumerate() {
        let shape = modal.null_vector(candidate.pole(), shift_unit);
        let total: f64 = shape
            .as_ref()
            .map_or(0.0, |s| s.iter().map(Complex::norm_sqr).sum());
        for mode in 0..n {
            let mac = match &shape {
                Some(s) => ratio(s[mode].norm_sqr(), total),
                None => 0.0,
            };
            scored.push((mac, ci, mode));
        }
    }
    scored.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));

    let weights: Vec<u8> = candidates.iter().map(|c| c.weight()).collect();
    let owners = greedy_assignment(&weights, n, &scored).ok_or_else(|| {
        ModesError::EigenFailed("could not assign the state-space poles to the undamped modes".to_string())
    })?;
    Ok(owners
        .into_iter()
        .map(|owned| owned.into_iter().map(|ci| candidates[ci]).collect())
        .collect())
}

/// Greedy assignment of weighted candidates (weight 2: a complex pair, weight 1: a real pole) to
/// `modes` modes of capacity 2, visiting `scored = (MAC, candidate, mode)` in the given order
/// (descending MAC). A weight-1 candidate may open an empty mode only while more modes stay
/// empty than weight-2 candidates remain, so every weight-2 candidate keeps an empty mode to go
/// to. Returns the candidate indices owned by each mode, or `None` if the weights do not add up
/// to `2 · modes` or some candidate could not be placed.
fn greedy_assignment(
    weights: &[u8],
    modes: usize,
    scored: &[(f64, usize, usize)],
) -> Option<Vec<Vec<usize>>> {
    let total: usize = weights.iter().map(|&w| usize::from(w)).sum();
    if total != 2 * modes || weights.iter().any(|&w| w != 1 && w != 2) {
        return None;
    }
    let mut room = vec![2_u8; modes];
    let mut taken = vec![false; weights.len()];
    let mut owned: Vec<Vec<usize>> = vec![Vec::new(); modes];
    let mut empty_modes = modes;
    let mut open_pairs = weights.iter().filter(|&&w| w == 2).count();
    for &(_, ci, mode) in scored {
        if ci >= weights.len() || mode >= modes || taken[ci] || room[mode] < weights[ci] {
            continue;
        }
        let weight = weights[ci];
        let opens_mode = room[mode] == 2;
        if weight == 1 && opens_mode && open_pairs >= empty_modes {
            // A real pole here would leave some complex pair without an empty mode.
            continue;
        }
        taken[ci] = true;
        room[mode] -= weight;
        owned[mode].push(ci);
        if opens_mode {
            empty_modes -= 1;
        }
        if weight == 2 {
            open_pairs -= 1;
        }
    }
    (taken.iter().all(|&t| t) && room.iter().all(|&r| r == 0)).then_some(owned)
}

/// `(damped_hz, damping_ratio)` of a non-rigid mode from the poles it owns.
fn damping_of(owned: &[Candidate]) -> (f64, f64) {
    match *owned {
        [Candidate::Pair(z)] => (z.im / (2.0 * PI), -z.re / z.norm()),
        [Candidate::Real(a), Candidate::Real(b)] => {
            let product = a * b;
            if product > 0.0 {
                (0.0, -(a + b) / (2.0 * product.sqrt()))
            } else {
                (0.0, 0.0)
            }
        }
        _ => (0.0, 0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn diag(values: &[f64]) -> DMatrix<f64> {
        DMatrix::from_diagonal(&DVector::from_column_slice(values))
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / a.abs().max(b.abs())
    }

    /// Energy shares of a hand-made shape: `M = diag(2, 8, 1)` and `φ = (1, 0.5, 0)` hold
    /// `2·1² = 8·0.5² = 2` each, so half and half and nothing; the coupling term of a full `M`
    /// is left out; a zero shape is NaN, not a division by zero.
    #[test]
    fn kinetic_energy_shares_weigh_each_coordinate_by_its_own_inertia() {
        let mode = |shape: &[f64]| Mode {
            undamped_hz: 1.0,
            damped_hz: 1.0,
            damping_ratio: 0.0,
            shape: DVector::from_column_slice(shape),
            rigid_body: false,
        };
        let e = mode(&[1.0, 0.5, 0.0]).kinetic_energy_shares(&diag(&[2.0, 8.0, 1.0]));
        assert_eq!(e.as_slice(), &[0.5, 0.5, 0.0]);
        let mut coupled = diag(&[2.0, 8.0, 1.0]);
        coupled[(0, 1)] = 3.0;
        coupled[(1, 0)] = 3.0;
        let e = mode(&[1.0, 0.5, 0.0]).kinetic_energy_shares(&coupled);
        assert_eq!(e.as_slice(), &[0.5, 0.5, 0.0]);
        let e = mode(&[0.0, 0.0, 0.0]).kinetic_energy_shares(&coupled);
        assert!(e.iter().all(|v| v.is_nan()));
    }

    /// Stiffness (or damping) matrix of a chain ground–1–2–…–n: `ground` to coordinate 0,
    /// `links[i]` between coordinates i and i+1.
    fn chain(ground: f64, links: &[f64]) -> DMatrix<f64> {
        let n = links.len() + 1;
        let mut a = DMatrix::zeros(n, n);
        a[(0, 0)] += ground;
        for (i, &s) in links.iter().enumerate() {
            a[(i, i)] += s;
            a[(i + 1, i + 1)] += s;
            a[(i, i + 1)] -= s;
            a[(i + 1, i)] -= s;
        }
        a
    }

    /// Determinant by Laplace expansion along the first row (independent of any LU).
    fn cdet(a: &[Vec<Complex<f64>>]) -> Complex<f64> {
        let n = a.len();
        if n == 1 {
            return a[0][0];
        }
        let mut sum = Complex::new(0.0, 0.0);
        for j in 0..n {
            let minor: Vec<Vec<Complex<f64>>> = a[1..]
                .iter()
                .map(|row| {
                    row.iter()
                        .enumerate()
                        .filter(|&(c, _)| c != j)
                        .map(|(_, v)| *v)
                        .collect()
                })
                .collect();
            let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
            sum += a[0][j] * cdet(&minor) * sign;
        }
        sum
    }

    /// `|det(λ²M + λC + K)|` divided by Hadamard's bound `Π ‖row_i‖`: 0 exactly at a root,
    /// at most 1, independent of the scaling of rows and of λ.
    fn pencil_residual(lambda: Complex<f64>, m: &DMatrix<f64>, c: &DMatrix<f64>, k: &DMatrix<f64>) -> f64 {
        let n = m.nrows();
        let q: Vec<Vec<Complex<f64>>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| lambda * lambda * m[(i, j)] + lambda * c[(i, j)] + k[(i, j)])
                    .collect()
            })
            .collect();
        let bound: f64 = q
            .iter()
            .map(|row| row.iter().map(Complex::norm_sqr).sum::<f64>().sqrt())
            .product();
        cdet(&q).norm() / bound
    }

    /// The pole (Im ≥ 0) implied by a reported non-rigid mode.
    fn reported_pole(mode: &Mode) -> Complex<f64> {
        let z = mode.damping_ratio;
        assert!(z < 1.0, "under-damped mode expected");
        let magnitude = 2.0 * PI * mode.damped_hz / (1.0 - z * z).sqrt();
        Complex::new(-z * magnitude, magnitude * (1.0 - z * z).sqrt())
    }

    // Quarter car: sprung 400 kg, unsprung 40 kg, suspension 20 kN/m, tyre 180 kN/m.
    const MS: f64 = 400.0;
    const MU: f64 = 40.0;
    const KS: f64 = 20e3;
    const KT: f64 = 180e3;
    const CS: f64 = 1500.0;

    fn quarter_car() -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let m = diag(&[MS, MU]);
        let k = DMatrix::from_row_slice(2, 2, &[KS, -KS, -KS, KS + KT]);
        let c = DMatrix::from_row_slice(2, 2, &[CS, -CS, -CS, CS]);
        (m, c, k)
    }

    #[test]
    fn quarter_car_undamped_frequencies_match_the_closed_form() {
        let (m, _, k) = quarter_car();
        // det(K − ω²M) = MS·MU·ω⁴ − (MS(KS+KT) + MU·KS)·ω² + KS·KT.
        let a = MS * MU;
        let b = MS * (KS + KT) + MU * KS;
        let c = KS * KT;
        let root = (b * b - 4.0 * a * c).sqrt();
        let high = (b + root) / (2.0 * a);
        let low = 2.0 * c / (b + root); // Vieta: no cancellation.
        let (w2, phi) = undamped(&m, &k).unwrap();
        assert!(rel(w2[0], low) < 1e-10, "{} vs {low}", w2[0]);
        assert!(rel(w2[1], high) < 1e-10, "{} vs {high}", w2[1]);
        // First row of (K − ω²M)φ = 0 fixes the shape ratio φ₂/φ₁ = (KS − ω²MS)/KS.
        for j in 0..2 {
            let expected = (KS - w2[j] * MS) / KS;
            assert!(rel(phi[(1, j)] / phi[(0, j)], expected) < 1e-9);
        }
        let modes = modes(&m, &DMatrix::zeros(2, 2), &k).unwrap();
        assert!(rel(modes[0].undamped_hz, low.sqrt() / (2.0 * PI)) < 1e-10);
        assert!(rel(modes[1].undamped_hz, high.sqrt() / (2.0 * PI)) < 1e-10);
        for mode in &modes {
            assert!(mode.damping_ratio.abs() < 1e-14);
            assert!(rel(mode.damped_hz, mode.undamped_hz) < 1e-10);
            assert!(!mode.rigid_body);
        }
        // Body bounce is dominated by the sprung mass, wheel hop by the unsprung mass.
        assert_eq!(modes[0].shape[0], 1.0);
        assert_eq!(modes[1].shape[1], 1.0);
    }

    /// det(λ²M + λC + K) of the damped quarter car, coefficients worked out by hand:
    /// (MS λ² + CS λ + KS)(MU λ² + CS λ + KS + KT) − (CS λ + KS)².
    fn quarter_car_quartic() -> [f64; 5] {
        [
            KS * KT,
            CS * KT,
            MS * (KS + KT) + MU * KS,
            CS * (MS + MU),
            MS * MU,
        ]
    }

    fn quartic_residual(lambda: Complex<f64>) -> f64 {
        let coefficients = quarter_car_quartic();
        let mut value = Complex::new(0.0, 0.0);
        let mut scale = 0.0;
        for (i, &a) in coefficients.iter().enumerate() {
            value += lambda.powu(i as u32) * a;
            scale += a.abs() * lambda.norm().powi(i as i32);
        }
        value.norm() / scale
    }

    #[test]
    fn quarter_car_poles_are_the_roots_of_the_quartic() {
        let (m, c, k) = quarter_car();
        let poles = state_space_poles(&m, &c, &k).unwrap();
        assert_eq!(poles.len(), 4);
        for p in &poles {
            assert!(quartic_residual(*p) < 1e-13, "{p}: {}", quartic_residual(*p));
        }
        // Vieta's formulas: the poles are the four roots, not one root found four times.
        let [a0, _, _, a3, a4] = quarter_car_quartic();
        let sum: Complex<f64> = poles.iter().sum();
        let product: Complex<f64> = poles.iter().product();
        assert!((sum.re + a3 / a4).abs() < 1e-10 * a3 / a4 && sum.im.abs() < 1e-9);
        assert!(rel(product.re, a0 / a4) < 1e-10 && product.im.abs() < 1e-9 * a0 / a4);
        // Sorted by modulus, conjugates adjacent with the negative imaginary part first.
        assert!(poles[0].im < 0.0 && poles[1] == poles[0].conj());
        assert!(poles[2].im < 0.0 && poles[3] == poles[2].conj());

        let modes = modes(&m, &c, &k).unwrap();
        for mode in &modes {
            let pole = reported_pole(mode);
            assert!(quartic_residual(pole) < 1e-12, "{mode:?}");
            assert!(poles.iter().any(|p| (p - pole).norm() < 1e-9 * p.norm()));
        }
        // The lighter-damped body mode is the low one; both poles sit near their modes.
        assert!(modes[0].damping_ratio > 0.1 && modes[0].damping_ratio < 0.5);
        assert!(modes[1].damped_hz > 5.0 * modes[0].damped_hz);
    }

    #[test]
    fn single_dof_damping_ratio_is_c_over_2_sqrt_km() {
        let (m, k, c) = (250.0_f64, 3.0e4_f64, 800.0_f64);
        let modes = modes(&diag(&[m]), &diag(&[c]), &diag(&[k])).unwrap();
        assert_eq!(modes.len(), 1);
        let zeta = c / (2.0 * (k * m).sqrt());
        let omega = (k / m).sqrt();
        assert!(rel(modes[0].damping_ratio, zeta) < 1e-12);
        assert!(rel(modes[0].undamped_hz, omega / (2.0 * PI)) < 1e-14);
        let damped = omega * (1.0 - zeta * zeta).sqrt() / (2.0 * PI);
        assert!(rel(modes[0].damped_hz, damped) < 1e-12);
        assert_eq!(modes[0].shape.as_slice(), &[1.0]);
    }

    #[test]
    fn overdamped_single_dof_reports_zeta_two_and_no_damped_frequency() {
        let (m, k) = (3.0_f64, 1200.0_f64);
        let c = 2.0 * 2.0 * (k * m).sqrt();
        let modes = modes(&diag(&[m]), &diag(&[c]), &diag(&[k])).unwrap();
        assert!(rel(modes[0].damping_ratio, 2.0) < 1e-12, "{modes:?}");
        assert_eq!(modes[0].damped_hz, 0.0);
        assert!(rel(modes[0].undamped_hz, (k / m).sqrt() / (2.0 * PI)) < 1e-14);
        // The poles are −ω(2 ± √3).
        let poles = state_space_poles(&diag(&[m]), &diag(&[c]), &diag(&[k])).unwrap();
        let omega = (k / m).sqrt();
        assert!(rel(poles[0].re, -omega * (2.0 - 3f64.sqrt())) < 1e-12);
        assert!(rel(poles[1].re, -omega * (2.0 + 3f64.sqrt())) < 1e-12);
    }

    #[test]
    fn critically_damped_single_dof_has_zeta_one() {
        let (m, k) = (2.0_f64, 800.0_f64);
        let c = 2.0 * (k * m).sqrt();
        let modes = modes(&diag(&[m]), &diag(&[c]), &diag(&[k])).unwrap();
        // The double root is ill-conditioned (error ~ √ε |λ|) but ζ is not.
        assert!(rel(modes[0].damping_ratio, 1.0) < 1e-12, "{modes:?}");
        assert!(modes[0].damped_hz < 1e-6 * modes[0].undamped_hz);
    }

    fn consistent_mass_chain() -> (DMatrix<f64>, DMatrix<f64>) {
        let m = DMatrix::from_row_slice(3, 3, &[2.0, 0.3, 0.0, 0.3, 1.5, 0.2, 0.0, 0.2, 1.0]);
        let k = chain(4000.0, &[2500.0, 1500.0]);
        (m, k)
    }

    #[test]
    fn undamped_shapes_are_mass_orthonormal_eigenvectors() {
        let (m, k) = consistent_mass_chain();
        let (w2, phi) = undamped(&m, &k).unwrap();
        let gram = phi.transpose() * &m * &phi;
        assert!((gram - DMatrix::identity(3, 3)).amax() < 1e-13);
        let residual = &k * &phi - &m * &phi * DMatrix::from_diagonal(&w2);
        assert!(residual.amax() < 1e-12 * k.amax() * phi.amax());
        assert!(w2[0] > 0.0 && w2[0] < w2[1] && w2[1] < w2[2]);
        for column in phi.column_iter() {
            let largest = column.iter().copied().fold(0.0_f64, |a, v| a.max(v.abs()));
            assert!(column.iter().any(|&v| v == largest), "sign convention");
        }
        let modes = modes(&m, &DMatrix::zeros(3, 3), &k).unwrap();
        for (j, mode) in modes.iter().enumerate() {
            assert!(rel(mode.undamped_hz, w2[j].sqrt() / (2.0 * PI)) < 1e-14);
            assert_eq!(mode.shape.amax(), 1.0);
            assert!(mode.shape.iter().any(|&v| v == 1.0));
            let scaled = phi.column(j) / phi.column(j).amax();
            assert!((scaled - &mode.shape).amax() < 1e-14);
        }
    }

    #[test]
    fn frequencies_do_not_depend_on_coordinate_units() {
        // Half car: bounce (m) and pitch (rad); then bounce in millimetres and pitch in
        // milliradians. The frequencies are physical and must not change.
        let (mb, iy, kf, kr, a, b) = (1500.0, 2500.0, 35e3, 38e3, 1.2, 1.5);
        let m = diag(&[mb, iy]);
        let k = DMatrix::from_row_slice(
            2,
            2,
            &[kf + kr, kr * b - kf * a, kr * b - kf * a, kf * a * a + kr * b * b],
        );
        let c = &k * 0.01;
        let t = diag(&[1e-3, 1e-3]);
        let (mt, ct, kt) = (&t * &m * &t, &t * &c * &t, &t * &k * &t);
        let si = modes(&m, &c, &k).unwrap();
        let scaled = modes(&mt, &ct, &kt).unwrap();
        for (p, q) in si.iter().zip(&scaled) {
            assert!(rel(p.undamped_hz, q.undamped_hz) < 1e-12);
            assert!(rel(p.damped_hz, q.damped_hz) < 1e-12);
            assert!(rel(p.damping_ratio, q.damping_ratio) < 1e-10);
        }
        // Extremely unequal units (one coordinate in km) still work.
        let t = diag(&[1e3, 1e-3]);
        let far = modes(&(&t * &m * &t), &(&t * &c * &t), &(&t * &k * &t)).unwrap();
        for (p, q) in si.iter().zip(&far) {
            assert!(rel(p.undamped_hz, q.undamped_hz) < 1e-10);
            assert!(rel(p.damping_ratio, q.damping_ratio) < 1e-8);
        }
    }

    /// A 3-DOF chain with classical damping C = M Φ diag(2 ζ_j ω_j) Φᵀ M, so that each undamped
    /// mode has exactly the prescribed ζ_j.
    fn classically_damped_chain(zeta: [f64; 3]) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let m = diag(&[1.0, 1.0, 1.0]);
        let k = chain(1000.0, &[1000.0, 1000.0]);
        let (w2, phi) = undamped(&m, &k).unwrap();
        let z = DMatrix::from_fn(
            3,
            3,
            |i, j| {
                if i == j { 2.0 * zeta[i] * w2[i].sqrt() } else { 0.0 }
            },
        );
        let c = &m * &phi * z * phi.transpose() * &m;
        (m, c, k)
    }

    #[test]
    fn classical_damping_assigns_each_mode_its_own_poles() {
        let zeta = [2.0, 0.02, 0.3];
        let (m, c, k) = classically_damped_chain(zeta);
        let (w2, _) = undamped(&m, &k).unwrap();
        let omega: Vec<f64> = w2.iter().map(|w| w.sqrt()).collect();
        // The over-damped mode's fast pole ω₁(2 + √3) lies beyond ω₂: ordering the poles by
        // modulus would hand it to the wrong mode.
        assert!(omega[0] * (2.0 + 3f64.sqrt()) > omega[1]);
        let modes = modes(&m, &c, &k).unwrap();
        for j in 0..3 {
            assert!(rel(modes[j].damping_ratio, zeta[j]) < 1e-9, "{j}: {modes:?}");
            let damped = if zeta[j] < 1.0 {
                omega[j] * (1.0 - zeta[j] * zeta[j]).sqrt() / (2.0 * PI)
            } else {
                0.0
            };
            assert!((modes[j].damped_hz - damped).abs() < 1e-9 * omega[j]);
        }
    }

    /// Chain of a heavy, a medium and a light mass with well separated frequencies
    /// (≈ 30, 100 and 333 rad/s) and grounded dampers `c` at the three masses.
    fn graded_chain(c: [f64; 3]) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        (diag(&[100.0, 10.0, 1.0]), diag(&c), chain(1.0e5, &[1.0e5, 1.0e5]))
    }

    #[test]
    fn non_proportional_damping_poles_match_the_right_modes() {
        let (m, c, k) = graded_chain([300.0, 40.0, 0.3]);
        let modes = modes(&m, &c, &k).unwrap();
        let poles = state_space_poles(&m, &c, &k).unwrap();
        let (w2, phi) = undamped(&m, &k).unwrap();
        let chat = phi.transpose() * &c * &phi;
        let mut estimates = Vec::new();
        for (j, mode) in modes.iter().enumerate() {
            let pole = reported_pole(mode);
            // ζ and damped_hz together give a true root of det(λ²M + λC + K) …
            assert!(pencil_residual(pole, &m, &c, &k) < 1e-10, "{j}");
            assert!(poles.iter().any(|p| (p - pole).norm() < 1e-9 * p.norm()));
            // … and the root of *this* mode: light damping perturbs ω_j by O(ζ²) and gives
            // ζ_j ≈ ĉ_jj / (2 ω_j) to first order.
            let omega = w2[j].sqrt();
            assert!(rel(pole.norm(), omega) < 0.01, "{j}: {} vs {omega}", pole.norm());
            let estimate = chat[(j, j)] / (2.0 * omega);
            assert!(rel(mode.damping_ratio, estimate) < 0.1, "{j}");
            estimates.push(estimate);
        }
        // The levels differ enough that a wrong assignment would fail the check above.
        for i in 0..3 {
            for j in 0..i {
                assert!(rel(estimates[i], estimates[j]) > 0.5, "{estimates:?}");
            }
        }
    }

    #[test]
    fn non_proportional_overdamped_mode_gets_both_real_poles() {
        // A heavy damper makes the first mode over-damped; its fast real pole (≈ −105 s⁻¹) is
        // larger in modulus than the second mode's pair (≈ 97 s⁻¹).
        let (m, c, k) = graded_chain([12000.0, 40.0, 0.3]);
        let poles = state_space_poles(&m, &c, &k).unwrap();
        let real: Vec<f64> = poles.iter().filter(|p| p.im == 0.0).map(|p| p.re).collect();
        assert_eq!(real.len(), 2);
        let (w2, _) = undamped(&m, &k).unwrap();
        assert!(real[0].abs().max(real[1].abs()) > w2[1].sqrt());
        for &r in &real {
            assert!(pencil_residual(Complex::new(r, 0.0), &m, &c, &k) < 1e-10);
        }
        let modes = modes(&m, &c, &k).unwrap();
        let zeta = -(real[0] + real[1]) / (2.0 * (real[0] * real[1]).sqrt());
        assert!(rel(modes[0].damping_ratio, zeta) < 1e-12, "{modes:?}");
        assert!(modes[0].damping_ratio > 1.0);
        assert_eq!(modes[0].damped_hz, 0.0);
        for j in 1..3 {
            let pole = reported_pole(&modes[j]);
            assert!(pencil_residual(pole, &m, &c, &k) < 1e-10, "{j}");
            assert!(rel(pole.norm(), w2[j].sqrt()) < 0.05, "{j}");
        }
    }

    #[test]
    fn poles_agree_with_the_unbalanced_physical_state_matrix() {
        let m = diag(&[10.0, 4.0, 1.0]);
        let k = chain(2.0e4, &[8.0e3, 3.0e3]);
        let c = chain(50.0, &[30.0, 5.0]) + diag(&[0.0, 0.0, 40.0]);
        let minv = diag(&[0.1, 0.25, 1.0]);
        let mut a = DMatrix::zeros(6, 6);
        a.view_mut((0, 3), (3, 3)).copy_from(&DMatrix::identity(3, 3));
        a.view_mut((3, 0), (3, 3)).copy_from(&(-&minv * &k));
        a.view_mut((3, 3), (3, 3)).copy_from(&(-&minv * &c));
        let direct = a.complex_eigenvalues();
        let poles = state_space_poles(&m, &c, &k).unwrap();
        let scale = poles.iter().fold(0.0_f64, |s, p| s.max(p.norm()));
        for p in &poles {
            assert!(direct.iter().any(|d| (d - p).norm() < 1e-10 * scale), "{p}");
            assert!(pencil_residual(*p, &m, &c, &k) < 1e-10);
        }
        for d in direct.iter() {
            assert!(poles.iter().any(|p| (d - p).norm() < 1e-10 * scale), "{d}");
        }
    }

    #[test]
    fn free_free_two_masses_have_one_rigid_body_mode() {
        let (m1, m2, s) = (300.0, 50.0, 1.0e4);
        let m = diag(&[m1, m2]);
        let k = chain(0.0, &[s]);
        let c = &k * 0.002; // proportional: ζ = 0.002 ω / 2
        let modes = modes(&m, &c, &k).unwrap();
        assert!(modes[0].rigid_body && !modes[1].rigid_body);
        assert_eq!(modes[0].undamped_hz, 0.0);
        assert_eq!(modes[0].damped_hz, 0.0);
        assert_eq!(modes[0].damping_ratio, 0.0);
        assert!((&modes[0].shape - DVector::from_column_slice(&[1.0, 1.0])).amax() < 1e-12);
        let omega = (s * (1.0 / m1 + 1.0 / m2)).sqrt();
        assert!(rel(modes[1].undamped_hz, omega / (2.0 * PI)) < 1e-12);
        assert!(rel(modes[1].damping_ratio, 0.002 * omega / 2.0) < 1e-9);
        let (w2, _) = undamped(&m, &k).unwrap();
        assert_eq!(w2[0], 0.0);
    }

    #[test]
    fn rigid_body_mode_with_damping_to_ground_keeps_its_decay_pole() {
        // Coordinate 0 is free fore-aft motion with a damper to ground (poles 0 and −c/m);
        // coordinate 1 is a lightly damped oscillator whose decay pole could be mistaken for it.
        let m = diag(&[1000.0, 200.0]);
        let k = diag(&[0.0, 5.0e4]);
        let mut c = diag(&[500.0, 1000.0]);
        c[(0, 1)] = 100.0;
        c[(1, 0)] = 100.0;
        let modes = modes(&m, &c, &k).unwrap();
        assert!(modes[0].rigid_body && !modes[1].rigid_body);
        assert_eq!((modes[0].damped_hz, modes[0].damping_ratio), (0.0, 0.0));
        let pole = reported_pole(&modes[1]);
        assert!(pencil_residual(pole, &m, &c, &k) < 1e-10);
        let estimate = 1000.0 / (2.0 * (5.0e4_f64 * 200.0).sqrt());
        assert!(rel(modes[1].damping_ratio, estimate) < 0.05);
    }

    #[test]
    fn model_without_springs_is_all_rigid_body_modes() {
        let m = diag(&[2.0, 3.0]);
        let z = DMatrix::zeros(2, 2);
        let modes = modes(&m, &z, &z).unwrap();
        assert!(modes.iter().all(|m| m.rigid_body && m.undamped_hz == 0.0));
        assert!(modes.iter().all(|m| m.damped_hz == 0.0 && m.damping_ratio == 0.0));
        let poles = state_space_poles(&m, &z, &z).unwrap();
        assert!(poles.iter().all(|p| p.norm() == 0.0));
    }

    #[test]
    fn two_free_coordinates_give_two_rigid_body_modes() {
        let m = diag(&[1500.0, 2500.0, 40.0]);
        let k = diag(&[0.0, 0.0, 2.0e5]);
        let c = diag(&[0.0, 0.0, 800.0]);
        let modes = modes(&m, &c, &k).unwrap();
        assert_eq!(modes.iter().filter(|m| m.rigid_body).count(), 2);
        let zeta = 800.0 / (2.0 * (2.0e5_f64 * 40.0).sqrt());
        assert!(rel(modes[2].damping_ratio, zeta) < 1e-10);
    }

    #[test]
    fn repeated_frequencies_share_the_repeated_pole() {
        let m = diag(&[2.0, 2.0]);
        let k = diag(&[800.0, 800.0]);
        let c = diag(&[4.0, 4.0]);
        let modes = modes(&m, &c, &k).unwrap();
        let zeta = 4.0 / (2.0 * (800.0_f64 * 2.0).sqrt());
        for mode in &modes {
            assert!(rel(mode.damping_ratio, zeta) < 1e-10);
            assert!(rel(mode.undamped_hz, 20.0 / (2.0 * PI)) < 1e-12);
        }
    }

    #[test]
    fn negative_stiffness_is_reported_as_a_negative_frequency() {
        let modes = modes(&diag(&[1.0]), &diag(&[0.5]), &diag(&[-100.0])).unwrap();
        assert!(rel(modes[0].undamped_hz, -10.0 / (2.0 * PI)) < 1e-14);
        assert!(!modes[0].rigid_body);
        assert_eq!((modes[0].damped_hz, modes[0].damping_ratio), (0.0, 0.0));
        let poles = state_space_poles(&diag(&[1.0]), &diag(&[0.5]), &diag(&[-100.0])).unwrap();
        assert!(poles.iter().any(|p| p.re > 0.0), "divergent pole");
    }

    #[test]
    fn larger_model_assigns_every_pole_exactly_once() {
        // 12-DOF chain with irregular masses, springs and dampers.
        let n = 12;
        let masses: Vec<f64> = (0..n).map(|i| 5.0 + 37.0 * ((i * 7 % 11) as f64)).collect();
        let springs: Vec<f64> = (0..n - 1).map(|i| 1e4 * (1.0 + (i * 5 % 7) as f64)).collect();
        let dampers: Vec<f64> = (0..n - 1).map(|i| 20.0 * ((i * 3 % 5) as f64)).collect();
        let m = diag(&masses);
        let k = chain(3e4, &springs);
        let c = chain(100.0, &dampers);
        let modes = modes(&m, &c, &k).unwrap();
        let poles = state_space_poles(&m, &c, &k).unwrap();
        let mut used = vec![false; poles.len()];
        for mode in &modes {
            let pole = reported_pole(mode);
            let scale = pole.norm();
            let hit = (0..poles.len())
                .find(|&i| !used[i] && (poles[i] - pole).norm() < 1e-8 * scale)
                .expect("each mode's pole is a distinct computed pole");
            used[hit] = true;
        }
        assert!(modes.windows(2).all(|w| w[0].undamped_hz <= w[1].undamped_hz));
    }

    #[test]
    fn invalid_input_gives_errors() {
        let (m, c, k) = quarter_car();
        let mut bad_k = k.clone();
        bad_k[(0, 1)] += 1.0; // 5e-6 of max|K|
        assert_eq!(
            modes(&m, &c, &bad_k),
            Err(ModesError::NotSymmetric {
                matrix: "K",
                row: 0,
                col: 1
            })
        );
        let mut bad_c = c.clone();
        bad_c[(1, 0)] = 0.0;
        assert!(matches!(
            state_space_poles(&m, &bad_c, &k),
            Err(ModesError::NotSymmetric { matrix: "C", .. })
        ));
        // Round-off asymmetry is accepted.
        let mut nearly = k.clone();
        nearly[(0, 1)] *= 1.0 + 1e-13;
        assert!(modes(&m, &c, &nearly).is_ok());

        let indefinite = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert_eq!(
            undamped(&indefinite, &k),
            Err(ModesError::MassNotPositiveDefinite)
        );
        let negative = diag(&[400.0, -1.0]);
        assert_eq!(modes(&negative, &c, &k), Err(ModesError::MassNotPositiveDefinite));
        // Singular: a massless combination (equal masses rigidly tied).
        let singular = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        assert_eq!(modes(&singular, &c, &k), Err(ModesError::MassNotPositiveDefinite));
        // Numerically singular: the pivot 1 − (1 − 1e-15)² is round-off.
        let nearly = DMatrix::from_row_slice(2, 2, &[1.0, 1.0 - 1e-15, 1.0 - 1e-15, 1.0]);
        assert_eq!(modes(&nearly, &c, &k), Err(ModesError::MassNotPositiveDefinite));
        let massless = diag(&[400.0, 0.0]);
        assert_eq!(undamped(&massless, &k), Err(ModesError::MassNotPositiveDefinite));

        let mut nan = c.clone();
        nan[(1, 1)] = f64::NAN;
        assert_eq!(modes(&m, &nan, &k), Err(ModesError::NonFinite { matrix: "C" }));
        let mut inf = k.clone();
        inf[(0, 0)] = f64::INFINITY;
        assert_eq!(undamped(&m, &inf), Err(ModesError::NonFinite { matrix: "K" }));

        assert_eq!(
            modes(&m, &DMatrix::zeros(2, 3), &k),
            Err(ModesError::DimensionMismatch {
                matrix: "C",
                rows: 2,
                cols: 3,
                expected: 2
            })
        );
        assert!(matches!(
            undamped(&DMatrix::zeros(2, 3), &k),
            Err(ModesError::DimensionMismatch { matrix: "M", .. })
        ));
        assert!(matches!(
            state_space_poles(&m, &c, &DMatrix::zeros(3, 3)),
            Err(ModesError::DimensionMismatch { matrix: "K", .. })
        ));
    }

    #[test]
    fn empty_model_has_no_modes() {
        let e = DMatrix::<f64>::zeros(0, 0);
        assert!(modes(&e, &e, &e).unwrap().is_empty());
        assert!(state_space_poles(&e, &e, &e).unwrap().is_empty());
        let (w2, phi) = undamped(&e, &e).unwrap();
        assert_eq!((w2.len(), phi.shape()), (0, (0, 0)));
    }

    #[test]
    fn extreme_magnitudes_do_not_panic() {
        let m = diag(&[1e-300, 1.0]);
        let k = diag(&[1e300, 1.0]);
        let c = diag(&[1e300, 0.0]);
        // Overflow must come back as an error or a finite answer, never a panic.
        if let Ok(modes) = modes(&m, &c, &k) {
            assert!(modes.iter().all(|m| m.undamped_hz.is_finite()));
        }
        let _ = state_space_poles(&m, &c, &k);
        // Wildly different but legitimate magnitudes (diagonal M is never ill-conditioned in
        // the Jacobi-scaled sense): exact frequencies.
        let tiny = diag(&[1e-20, 1e12]);
        let modes = modes(&tiny, &DMatrix::zeros(2, 2), &diag(&[1e-20, 1e12])).unwrap();
        assert!(modes.iter().all(|m| rel(m.undamped_hz, 1.0 / (2.0 * PI)) < 1e-14));
    }

    #[test]
    fn error_messages_name_the_problem() {
        let text = ModesError::NotSymmetric {
            matrix: "K",
            row: 1,
            col: 2,
        }
        .to_string();
        assert!(text.contains("K") && text.contains("(1, 2)"), "{text}");
        let text = ModesError::DimensionMismatch {
            matrix: "C",
            rows: 2,
            cols: 3,
            expected: 4,
        }
        .to_string();
        assert!(text.contains("2×3") && text.contains("4×4"), "{text}");
        assert!(ModesError::MassNotPositiveDefinite.to_string().contains("mass"));
        let boxed: Box<dyn std::error::Error> = Box::new(ModesError::NonFinite { matrix: "M" });
        assert!(boxed.to_string().contains("NaN"));
    }

    #[test]
    fn greedy_assignment_keeps_room_for_complex_pairs() {
        // Candidates: 0 and 1 real, 2 a complex pair; modes A = 0, B = 1. Real pole 1 prefers
        // the empty mode B, which the pair needs: it must go to A with real pole 0 instead.
        let weights = [1, 1, 2];
        let scored = [
            (0.9, 0, 0),
            (0.8, 1, 1),
            (0.7, 2, 1),
            (0.6, 1, 0),
            (0.5, 2, 0),
            (0.1, 0, 1),
        ];
        let owned = greedy_assignment(&weights, 2, &scored).unwrap();
        assert_eq!(owned, vec![vec![0, 1], vec![2]]);
        // Best MAC wins when there is no conflict.
        let scored = [(0.9, 2, 0), (0.8, 0, 1), (0.7, 1, 1), (0.1, 1, 0)];
        let owned = greedy_assignment(&weights, 2, &scored).unwrap();
        assert_eq!(owned, vec![vec![2], vec![0, 1]]);
        // Inconsistent weights are refused rather than half-assigned.
        assert!(greedy_assignment(&[2, 1], 2, &scored).is_none());
        assert!(greedy_assignment(&[1, 1, 2], 2, &[(1.0, 0, 0)]).is_none());
    }

    #[test]
    fn inverse_iteration_shifts_off_an_exactly_singular_pencil() {
        // Q(0) = K̂ = diag(0, 4) has an exactly zero pivot; the shifted pencil still yields the
        // null vector e₀.
        let modal = ModalSystem {
            khat: diag(&[0.0, 4.0]),
            chat: DMatrix::zeros(2, 2),
            scale: DVector::from_column_slice(&[2.0, 2.0]),
        };
        let v = modal.null_vector(Complex::new(0.0, 0.0), 2.0).unwrap();
        assert!((v[0].norm() - 1.0).abs() < 1e-12 && v[1].norm() < 1e-12, "{v}");
    }

    #[test]
    fn mac_properties() {
        let b = DVector::from_column_slice(&[1.0, -2.0, 0.5]);
        let scaled = b.map(|v| Complex::new(2.0, -3.0) * v);
        assert!((mac(&scaled, &b) - 1.0).abs() < 1e-15);
        let orthogonal = DVector::from_column_slice(&[
            Complex::new(2.0, 0.0),
            Complex::new(1.0, 0.0),
            Complex::new(0.0, 0.0),
        ]);
        assert_eq!(mac(&orthogonal, &b), 0.0);
        let half = DVector::from_column_slice(&[Complex::new(1.0, 0.0), Complex::new(0.0, 1.0)]);
        let e0 = DVector::from_column_slice(&[1.0, 0.0]);
        assert!((mac(&half, &e0) - 0.5).abs() < 1e-15);
        assert_eq!(mac(&half, &b), 0.0, "length mismatch");
        assert_eq!(mac(&half, &DVector::zeros(2)), 0.0, "zero shape");

        // Distinct undamped shapes are M-orthogonal, but not orthogonal in the plain sense.
        let (m, k) = consistent_mass_chain();
        let (_, phi) = undamped(&m, &k).unwrap();
        let a = phi.column(0).map(|v| Complex::new(v, 0.0));
        let b = phi.column(1).into_owned();
        assert!(mass_weighted_mac(&a, &b, &m) < 1e-25);
        assert!(mac(&a, &b) > 1e-6);
        let same = phi.column(1).map(|v| Complex::new(0.0, -v));
        assert!((mass_weighted_mac(&same, &b, &m) - 1.0).abs() < 1e-14);
        assert_eq!(mass_weighted_mac(&a, &b, &DMatrix::zeros(2, 2)), 0.0);
    }
}
