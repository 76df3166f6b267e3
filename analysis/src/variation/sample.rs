//! Deterministic sample designs on the unit cube `[0, 1]^d`, and the inverse normal CDF that maps
//! them to normal variates.
//!
//! # Determinism and sharding
//!
//! A [`Sampler`] is built once from `(design, dimensions, count, seed)`; afterwards
//! [`Sampler::point`] fills sample `index` (0-based) from those five values alone. It takes
//! `&self`, never advances hidden state, and so gives the same coordinates whatever order, thread
//! or shard asks for them. Everything a design needs beyond the index (permutation tables) is
//! computed in [`Sampler::new`].
//!
//! # Random numbers
//!
//! All randomness comes from [`SplitMix64`] (Steele, Lea and Flood, "Fast splittable
//! pseudorandom number generators", OOPSLA 2014): a Weyl sequence `state += γ` with
//! `γ = 0x9e3779b97f4a7c15` followed by a bijective 64-bit finaliser. It is the generator the rest
//! of ridegen uses (road realisations), platform independent and bit-for-bit reproducible.
//! Independent streams (one per sample, per dimension, per design table) are seeded by
//! [`mix`]`(seed, stream)`, so no stream's values depend on how many values another stream drew.
//!
//! # Designs
//!
//! - **Grid** (full factorial). Dimension `k` has `L_k` levels; sample `index` is the mixed-radix
//!   number `index = ((i_0 · L_1 + i_1) · L_2 + i_2) …` with **the first dimension varying
//!   slowest**, like nested loops with dimension 0 outermost (a 2-D grid reads row by row).
//!   Level `i` of `L` sits at `i / (L − 1)`, so the end levels are exactly 0 and 1; a single level
//!   sits at the centre, 0.5. The count is the product of the levels (use [`Sampler::grid`] to
//!   have it computed). The seed is not used.
//! - **Latin hypercube** (McKay, Beckman and Conover 1979). Each dimension `k` has its own seeded
//!   permutation `π_k` of `0..count`; sample `i` lies in stratum `π_k(i)` of width `1/count` at a
//!   uniformly random position `u_{i,k}`: `x = (π_k(i) + u_{i,k}) / count`. So every stratum of
//!   every dimension holds exactly one sample. The tables take `count · dimensions` entries, at
//!   most [`MAX_TABLE_ENTRIES`].
//! - **Halton** (Halton 1960), scrambled. Dimension `k` uses the `k`-th prime `b` and the radical
//!   inverse of `n = index + 1` (the `+ 1` skips the origin, which every unscrambled dimension
//!   shares): with the base-`b` digits `n = Σ a_j b^j`, `x = Σ σ_k(a_j) b^(−j−1)`, where `σ_k` is
//!   a seeded uniformly random permutation of the digits `0..b`, the same for every digit
//!   position (Braaten and Weller 1979 used one fixed optimised permutation per dimension; here it
//!   is random). Scrambling removes the strong correlation between dimensions with nearby large
//!   primes that makes plain Halton unusable beyond a dozen dimensions, and keeps the
//!   stratification: because `σ_k` is a bijection on each digit, every block of `b^m` consecutive
//!   `n` still puts exactly one point in each interval `[j b^(−m), (j+1) b^(−m))`. The seed always
//!   scrambles (there is no "unscrambled" seed; `seed = 0` is just another permutation).
//! - **Random**: independent uniform `[0, 1)` coordinates, sample `i` drawn in dimension order
//!   from `SplitMix64::new(mix(seed, i))`.
//!
//! ## Why the Halton digit 0 is permuted too, and how the point stays below 1
//!
//! Fixing `σ(0) = 0` (the usual choice) leaves the infinitely many leading zeros of `n` unscrambled,
//! so early points sit on the left edges of their intervals. Permuting 0 as well avoids that bias,
//! but `σ(0) ≠ 0` turns the zero padding into a non-zero tail `σ(0)/(b−1) · b^(−K)`. The radical
//! inverse is therefore **truncated to the `K` digits** with `b^K ≤ 2^53`: it is computed exactly
//! as the integer `N = Σ_{j<K} σ(a_j) b^(K−1−j)` and returned as `N / b^K`. `N ≤ b^K − 1` and both
//! are exact doubles, so the correctly rounded quotient is at most `1 − 2^(−53) < 1`. The
//! truncation costs nothing a double could show (`b^(−K) < b · 2^(−53)`), but it caps the index:
//! `n` must have at most `K` digits, i.e. `count < b^K` for every base used (about `10^12` at the
//! 1000-th prime, 7919). [`Sampler::new`] checks it.
//!
//! # Coordinates
//!
//! Grid coordinates are in `[0, 1]` (ends included); the other designs give `[0, 1)`. Map them to
//! a parameter range by `lower + x (upper − lower)`, or to a normal variate by
//! [`inverse_normal_cdf`] (for which a coordinate of exactly 0 gives `−∞`; add half a stratum or
//! clamp if that matters).

use std::fmt;

/// The most table entries [`Sampler::new`] allocates (Latin hypercube permutations,
/// `count · dimensions`): 10⁷, i.e. 40 MB of `u32`.
pub const MAX_TABLE_ENTRIES: usize = 10_000_000;

/// The most dimensions the Halton design supports (the 1000-th prime is 7919).
pub const HALTON_MAX_DIMENSIONS: usize = 1000;

/// The Weyl increment of SplitMix64: the odd integer nearest `2^64 / φ`.
const GOLDEN_GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// Stream numbers that separate the tables of different designs built from the same seed, so
/// that, e.g., a Latin hypercube's permutations are unrelated to a Halton scramble. Arbitrary
/// distinct constants (ASCII tags).
const LATIN_PERMUTATION_STREAM: u64 = u64::from_be_bytes(*b"lhs-perm");
const LATIN_POSITION_STREAM: u64 = u64::from_be_bytes(*b"lhs-posn");
const HALTON_STREAM: u64 = u64::from_be_bytes(*b"halton-s");

/// `2^53`: the doubles below it are exactly the integers, and `[0, 1)` doubles with 53 random
/// bits are `k / 2^53`.
const TWO_POW_53: u64 = 1 << 53;

/// SplitMix64 (Steele, Lea and Flood 2014): a small, fast, seedable 64-bit generator.
///
/// The state advances by the golden-ratio increment and each output is the state passed
/// through Stafford's "Mix13" finaliser, a bijection, so every seed gives a full-period (2^64)
/// sequence.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator whose first output is the finaliser of `seed + γ`.
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    /// The next 64 uniformly distributed bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GOLDEN_GAMMA);
        finalise(self.state)
    }

    /// Uniform on `[0, 1)`: the top 53 bits as `k / 2^53`, every value exactly representable.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / TWO_POW_53 as f64)
    }

    /// Uniform on `0..bound` without modulo bias (Lemire, "Fast random integer generation in an
    /// interval", ACM TOMACS 2019): the high word of `x · bound` is uniform once the few low
    /// words that would over-represent some results are rejected. `bound` must be non-zero
    /// (callers here pass table lengths ≥ 1).
    fn next_below(&mut self, bound: u64) -> u64 {
        let mut product = u128::from(self.next_u64()) * u128::from(bound);
        let mut low = product as u64;
        if low < bound {
            // 2^64 mod bound: the number of low words to reject.
            let threshold = bound.wrapping_neg() % bound;
            while low < threshold {
                product = u128::from(self.next_u64()) * u128::from(bound);
                low = product as u64;
            }
        }
        (product >> 64) as u64
    }
}

/// The SplitMix64 output function (Stafford's Mix13): xor-shift-multiply rounds, a bijection on
/// `u64` with good avalanche.
fn finalise(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of stream `stream` derived from `seed`: output number `stream + 1` of a SplitMix64
/// generator started from the finalised seed, computed directly (the Weyl state is
/// `finalise(seed) + (stream + 1) γ`).
///
/// For a fixed `seed` it is a bijection of `stream` (γ is odd and the finaliser is bijective), so
/// distinct streams never share a seed, and the seeds are scattered over the 2^64 Weyl states:
/// two generators seeded from different streams would have to start within a few draws of each
/// other on the same Weyl sequence to overlap, which for pseudo-random seeds has probability
/// about `draws · streams / 2^64`.
pub fn mix(seed: u64, stream: u64) -> u64 {
    finalise(finalise(seed).wrapping_add(stream.wrapping_add(1).wrapping_mul(GOLDEN_GAMMA)))
}

/// A uniformly random permutation of `0..length` (Fisher–Yates, Durstenfeld's in-place form).
fn random_permutation(generator: &mut SplitMix64, length: usize) -> Vec<u32> {
    // Callers keep `length` within `u32` (Latin hypercube: ≤ MAX_TABLE_ENTRIES; Halton: a prime
    // ≤ 7919), so the cast is exact.
    let mut permutation: Vec<u32> = (0..length as u32).collect();
    for last in (1..length).rev() {
        let other = generator.next_below(last as u64 + 1) as usize;
        permutation.swap(last, other);
    }
    permutation
}

/// A sample design on the unit cube (module documentation).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Design {
    /// Full factorial grid with `levels[k]` levels in dimension `k`; the first dimension varies
    /// slowest.
    Grid {
        /// Number of levels per dimension, each ≥ 1.
        levels: Vec<usize>,
    },
    /// Latin hypercube: one sample per stratum in every dimension, random position inside it.
    LatinHypercube,
    /// Halton sequence in the first primes, scrambled by seeded random digit permutations.
    Halton,
    /// Independent uniform coordinates.
    Random,
}

/// Why a [`Sampler`] could not be built or a point not produced.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SampleError {
    /// `dimensions` was 0.
    NoDimensions,
    /// `count` was 0.
    NoSamples,
    /// A grid's `levels` did not have one entry per dimension.
    GridLevelsMismatch {
        /// Entries in `levels`.
        levels: usize,
        /// Requested dimensions.
        dimensions: usize,
    },
    /// A grid dimension had 0 levels.
    GridLevelZero {
        /// The dimension (0-based).
        dimension: usize,
    },
    /// The product of a grid's levels overflows `usize`.
    GridTooLarge,
    /// The requested count differs from the product of the grid's levels.
    GridCountMismatch {
        /// The product of the levels.
        expected: usize,
        /// The requested count.
        given: usize,
    },
    /// The design's tables would exceed [`MAX_TABLE_ENTRIES`].
    TablesTooLarge {
        /// Entries the tables would need (saturated at `usize::MAX`).
        entries: usize,
        /// The limit.
        maximum: usize,
    },
    /// More dimensions than the design supports.
    TooManyDimensions {
        /// Requested dimensions.
        dimensions: usize,
        /// The limit.
        maximum: usize,
    },
    /// More samples than the design can tell apart (Halton: `count < b^K`, module documentation).
    TooManySamples {
        /// Requested count.
        count: usize,
        /// The largest count allowed.
        maximum: usize,
    },
    /// A sample index at or beyond the count.
    IndexOutOfRange {
        /// The index asked for.
        index: usize,
        /// The number of samples.
        count: usize,
    },
    /// The output buffer does not have one entry per dimension.
    BufferLength {
        /// The sampler's dimensions.
        expected: usize,
        /// The buffer's length.
        given: usize,
    },
}

impl fmt::Display for SampleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SampleError::NoDimensions => write!(f, "a sample design needs at least one dimension"),
            SampleError::NoSamples => write!(f, "a sample design needs at least one sample"),
            SampleError::GridLevelsMismatch { levels, dimensions } => write!(
                f,
                "the grid has levels for {levels} dimensions but {dimensions} dimensions were requested"
            ),
            SampleError::GridLevelZero { dimension } => {
                write!(
                    f,
                    "grid dimension {dimension} has 0 levels; each needs at least 1"
                )
            }
            SampleError::GridTooLarge => write!(f, "the grid's number of points overflows"),
            SampleError::GridCountMismatch { expected, given } => write!(
                f,
                "the grid has {expected} points (the product of its levels) but {given} were requested"
            ),
            SampleError::TablesTooLarge { entries, maximum } => write!(
                f,
                "the design needs {entries} table entries (count × dimensions), more than the limit {maximum}"
            ),
            SampleError::TooManyDimensions { dimensions, maximum } => write!(
                f,
                "{dimensions} dimensions requested; the design supports at most {maximum}"
            ),
            SampleError::TooManySamples { count, maximum } => {
                write!(
                    f,
                    "{count} samples requested; the design supports at most {maximum}"
                )
            }
            SampleError::IndexOutOfRange { index, count } => {
                write!(f, "sample index {index} is out of range for {count} samples")
            }
            SampleError::BufferLength { expected, given } => write!(
                f,
                "the output buffer has {given} entries but the design has {expected} dimensions"
            ),
        }
    }
}

impl std::error::Error for SampleError {}

/// What each design precomputes.
#[derive(Debug, Clone)]
enum Tables {
    Grid {
        levels: Vec<usize>,
    },
    LatinHypercube {
        /// Dimension-major: `permutations[k * count + i]` is the stratum of sample `i` in
        /// dimension `k`.
        permutations: Vec<u32>,
        /// Seeds the per-sample positions inside the strata.
        position_seed: u64,
    },
    Halton {
        /// Per dimension: the base, its digit permutation, the digits kept `K` and `b^K`.
        dimensions: Vec<HaltonDimension>,
    },
    Random,
}

/// One scrambled Halton coordinate (module documentation).
#[derive(Debug, Clone)]
struct HaltonDimension {
    base: u64,
    digit_permutation: Vec<u32>,
    digits: u32,
    /// `base^digits ≤ 2^53`, exact as a double.
    scale: u64,
}

impl HaltonDimension {
    fn new(base: u64, digit_permutation: Vec<u32>) -> Self {
        let mut digits = 0;
        let mut scale: u64 = 1;
        while let Some(next) = scale.checked_mul(base).filter(|&next| next <= TWO_POW_53) {
            scale = next;
            digits += 1;
        }
        HaltonDimension {
            base,
            digit_permutation,
            digits,
            scale,
        }
    }
}

/// The scrambled radical inverse of `n` in `base`, truncated to `digits` digits with
/// `scale = base^digits` (module documentation): `N / base^digits` with
/// `N = Σ_{j<digits} σ(a_j) base^(digits−1−j)`, in `[0, 1)`.
fn radical_inverse(mut n: u64, base: u64, digit_permutation: &[u32], digits: u32, scale: u64) -> f64 {
    let mut numerator: u64 = 0;
    for _ in 0..digits {
        let digit = (n % base) as usize;
        n /= base;
        // Horner's scheme with the least significant digit of n entering first, so it ends up
        // the most significant digit of the numerator: the digit reversal of the radical inverse.
        numerator = numerator * base + u64::from(digit_permutation[digit]);
    }
    numerator as f64 / scale as f64
}

/// The first `count` primes, by trial division (count ≤ 1000, so this is instant).
fn first_primes(count: usize) -> Vec<u64> {
    let mut primes: Vec<u64> = Vec::with_capacity(count);
    let mut candidate = 2;
    while primes.len() < count {
        if primes
            .iter()
            .take_while(|&&p| p * p <= candidate)
            .all(|&p| candidate % p != 0)
        {
            primes.push(candidate);
        }
        candidate += 1;
    }
    primes
}

/// A deterministic sample design, ready to produce any sample by index (module documentation).
#[derive(Debug, Clone)]
pub struct Sampler {
    design: Design,
    dimensions: usize,
    count: usize,
    seed: u64,
    tables: Tables,
}

impl Sampler {
    /// Builds `design` with `count` samples in `dimensions` dimensions from `seed`, validating
    /// every argument and precomputing the design's tables.
    ///
    /// For [`Design::Grid`] `levels` must have `dimensions` entries, each ≥ 1, and `count` must
    /// equal their product ([`Sampler::grid`] computes it for you).
    pub fn new(design: Design, dimensions: usize, count: usize, seed: u64) -> Result<Sampler, SampleError> {
        if dimensions == 0 {
            return Err(SampleError::NoDimensions);
        }
        if count == 0 {
            return Err(SampleError::NoSamples);
        }
        let tables = match &design {
            Design::Grid { levels } => {
                let expected = grid_count(levels)?;
                if levels.len() != dimensions {
                    return Err(SampleError::GridLevelsMismatch {
                        levels: levels.len(),
                        dimensions,
                    });
                }
                if expected != count {
                    return Err(SampleError::GridCountMismatch {
                        expected,
                        given: count,
                    });
                }
                Tables::Grid {
                    levels: levels.clone(),
                }
            }
            Design::LatinHypercube => Self::latin_hypercube_tables(dimensions, count, seed)?,
            Design::Halton => Self::halton_tables(dimensions, count, seed)?,
            Design::Random => Tables::Random,
        };
        Ok(Sampler {
            design,
            dimensions,
            count,
            seed,
            tables,
        })
    }

    /// A full factorial grid with `levels[k]` levels in dimension `k`; the dimensions and the
    /// count (the product of the levels) follow from `levels`.
    pub fn grid(levels: Vec<usize>) -> Result<Sampler, SampleError> {
        let count = grid_count(&levels)?;
        let dimensions = levels.len();
        Sampler::new(Design::Grid { levels }, dimensions, count, 0)
    }

    fn latin_hypercube_tables(dimensions: usize, count: usize, seed: u64) -> Result<Tables, SampleError> {
        let entries = dimensions.saturating_mul(count);
        if entries > MAX_TABLE_ENTRIES {
            return Err(SampleError::TablesTooLarge {
                entries,
                maximum: MAX_TABLE_ENTRIES,
            });
        }
        let permutation_seed = mix(seed, LATIN_PERMUTATION_STREAM);
        let mut permutations = Vec::with_capacity(entries);
        for dimension in 0..dimensions {
            // One stream per dimension: dimension k's permutation does not depend on how many
            // dimensions there are, so adding a parameter leaves the others' strata unchanged.
            let mut generator = SplitMix64::new(mix(permutation_seed, dimension as u64));
            permutations.extend(random_permutation(&mut generator, count));
        }
        Ok(Tables::LatinHypercube {
            permutations,
            position_seed: mix(seed, LATIN_POSITION_STREAM),
        })
    }

    fn halton_tables(dimensions: usize, count: usize, seed: u64) -> Result<Tables, SampleError> {
        if dimensions > HALTON_MAX_DIMENSIONS {
            return Err(SampleError::TooManyDimensions {
                dimensions,
                maximum: HALTON_MAX_DIMENSIONS,
            });
        }
        let scramble_seed = mix(seed, HALTON_STREAM);
        let halton_dimensions: Vec<HaltonDimension> = first_primes(dimensions)
            .into_iter()
            .enumerate()
            .map(|(dimension, base)| {
                let mut generator = SplitMix64::new(mix(scramble_seed, dimension as u64));
                HaltonDimension::new(base, random_permutation(&mut generator, base as usize))
            })
            .collect();
        // n = index + 1 ≤ count must have at most K digits in every base: count < b^K.
        let maximum = halton_dimensions.iter().map(|d| d.scale - 1).min().unwrap_or(0);
        if count as u64 > maximum {
            return Err(SampleError::TooManySamples {
                count,
                maximum: usize::try_from(maximum).unwrap_or(usize::MAX),
            });
        }
        Ok(Tables::Halton {
            dimensions: halton_dimensions,
        })
    }

    /// The design.
    pub fn design(&self) -> &Design {
        &self.design
    }

    /// The number of dimensions (coordinates per sample).
    pub fn dimensions(&self) -> usize {
        self.dimensions
    }

    /// The number of samples; valid indices are `0..count`.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Fills `out` (one entry per dimension) with the coordinates of sample `index`, in
    /// `[0, 1]`. The result depends only on the sampler's parameters and `index`.
    pub fn point(&self, index: usize, out: &mut [f64]) -> Result<(), SampleError> {
        if index >= self.count {
            return Err(SampleError::IndexOutOfRange {
                index,
                count: self.count,
            });
        }
        if out.len() != self.dimensions {
            return Err(SampleError::BufferLength {
                expected: self.dimensions,
                given: out.len(),
            });
        }
        match &self.tables {
            Tables::Grid { levels } => {
                // Peel mixed-radix digits from the last (fastest) dimension to the first.
                let mut remainder = index;
                for (coordinate, &level_count) in out.iter_mut().zip(levels).rev() {
                    let level = remainder % level_count;
                    remainder /= level_count;
                    *coordinate = if level_count == 1 {
                        0.5
                    } else {
                        level as f64 / (level_count - 1) as f64
                    };
                }
            }
            Tables::LatinHypercube {
                permutations,
                position_seed,
            } => {
                let strata = self.count as f64;
                let mut generator = SplitMix64::new(mix(*position_seed, index as u64));
                for (dimension, coordinate) in out.iter_mut().enumerate() {
                    let stratum = f64::from(permutations[dimension * self.count + index]);
                    let position = generator.next_f64();
                    // stratum + position rounds up to stratum + 1 when position is within half an
                    // ulp of 1; clamp so the sample never leaves its stratum.
                    let stratum_end = ((stratum + 1.0) / strata).next_down();
                    *coordinate = ((stratum + position) / strata).min(stratum_end);
                }
            }
            Tables::Halton { dimensions } => {
                // usize → u64 is lossless on every supported platform; +1 cannot overflow as the
                // count was checked against b^K ≤ 2^53.
                let n = index as u64 + 1;
                for (coordinate, d) in out.iter_mut().zip(dimensions) {
                    *coordinate = radical_inverse(n, d.base, &d.digit_permutation, d.digits, d.scale);
                }
            }
            Tables::Random => {
                let mut generator = SplitMix64::new(mix(self.seed, index as u64));
                for coordinate in out.iter_mut() {
                    *coordinate = generator.next_f64();
                }
            }
        }
        Ok(())
    }
}

/// The number of grid points: the product of the levels, validated.
fn grid_count(levels: &[usize]) -> Result<usize, SampleError> {
    if levels.is_empty() {
        return Err(SampleError::NoDimensions);
    }
    let mut count: usize = 1;
    for (dimension, &level_count) in levels.iter().enumerate() {
        if level_count == 0 {
            return Err(SampleError::GridLevelZero { dimension });
        }
        count = count.checked_mul(level_count).ok_or(SampleError::GridTooLarge)?;
    }
    Ok(count)
}

/// The quantile function of the standard normal distribution, `Φ⁻¹(p)`.
///
/// Wichura's algorithm AS 241, PPND16 (Applied Statistics 37(3), 477–484, 1988): rational
/// approximations of degree 7/7 in three regions, about 1 part in 10¹⁶ —
/// `|p − ½| ≤ 0.425` in `r = 0.180625 − q²` with `q = p − ½`; otherwise in
/// `r = √(−ln min(p, 1−p))`, shifted by 1.6 for `r ≤ 5` (down to `p ≈ 1.4·10⁻¹¹`) and by 5
/// beyond, which covers every positive double (at `p = 5·10⁻³²⁴`, `r ≈ 27.3`). The coefficients are
/// the published ones.
///
/// Returns `−∞` at 0, `+∞` at 1 and NaN for NaN or `p` outside `[0, 1]`. Above ½ the tail is
/// evaluated from `1 − p`, exact in floating point there, so the upper tail is as accurate as the
/// double `p` allows (its resolution near 1 is 1.1·10⁻¹⁶, i.e. `Φ⁻¹` cannot exceed about 8.2).
pub fn inverse_normal_cdf(p: f64) -> f64 {
    if p.is_nan() || !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    if p == 1.0 {
        return f64::INFINITY;
    }
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        let r = 0.180625 - q * q;
        return q * polynomial(r, &CENTRAL_NUMERATOR) / polynomial(r, &CENTRAL_DENOMINATOR);
    }
    let tail = if q < 0.0 { p } else { 1.0 - p };
    let r = (-tail.ln()).sqrt();
    let magnitude = if r <= 5.0 {
        let r = r - 1.6;
        polynomial(r, &INTERMEDIATE_NUMERATOR) / polynomial(r, &INTERMEDIATE_DENOMINATOR)
    } else {
        let r = r - 5.0;
        polynomial(r, &FAR_NUMERATOR) / polynomial(r, &FAR_DENOMINATOR)
    };
    if q < 0.0 { -magnitude } else { magnitude }
}

/// `Σ c_j x^j` by Horner's scheme, coefficients from the constant term up.
fn polynomial(x: f64, coefficients: &[f64; 8]) -> f64 {
    coefficients.iter().rev().fold(0.0, |sum, &c| sum * x + c)
}

// AS 241 coefficients (Wichura 1988, PPND16), constant term first. Published "hash sums" of the
// mantissas: AB 55.88319 28806 14901 4439, CD 49.33206 50330 16102 89036, EF 47.52583 31754 92896
// 71629.
#[allow(clippy::excessive_precision)]
const CENTRAL_NUMERATOR: [f64; 8] = [
    3.387132872796366608,
    133.14166789178437745,
    1971.5909503065514427,
    13731.693765509461125,
    45921.953931549871457,
    67265.770927008700853,
    33430.575583588128105,
    2509.0809287301226727,
];
#[allow(clippy::excessive_precision)]
const CENTRAL_DENOMINATOR: [f64; 8] = [
    1.0,
    42.313330701600911252,
    687.1870074920579083,
    5394.1960214247511077,
    21213.794301586595867,
    39307.89580009271061,
    28729.085735721942674,
    5226.495278852854561,
];
#[allow(clippy::excessive_precision)]
const INTERMEDIATE_NUMERATOR: [f64; 8] = [
    1.42343711074968357734,
    4.6303378461565452959,
    5.7694972214606914055,
    3.64784832476320460504,
    1.27045825245236838258,
    0.24178072517745061177,
    0.0227238449892691845833,
    7.7454501427834140764e-4,
];
#[allow(clippy::excessive_precision)]
const INTERMEDIATE_DENOMINATOR: [f64; 8] = [
    1.0,
    2.05319162663775882187,
    1.6763848301838038494,
    0.68976733498510000455,
    0.14810397642748007459,
    0.0151986665636164571966,
    5.475938084995344946e-4,
    1.05075007164441684324e-9,
];
#[allow(clippy::excessive_precision)]
const FAR_NUMERATOR: [f64; 8] = [
    6.6579046435011037772,
    5.4637849111641143699,
    1.7848265399172913358,
    0.29656057182850489123,
    0.026532189526576123093,
    0.0012426609473880784386,
    2.71155556874348757815e-5,
    2.01033439929228813265e-7,
];
#[allow(clippy::excessive_precision)]
const FAR_DENOMINATOR: [f64; 8] = [
    1.0,
    0.59983220655588793769,
    0.13692988092273580531,
    0.0148753612908506148525,
    7.868691311456132591e-4,
    1.8463183175100546818e-5,
    1.4215117583164458887e-7,
    2.04426310338993978564e-15,
];

#[cfg(test)]
mod tests {
    use super::*;
    use ridegen_runtime::float::max_nan;

    fn all_points(sampler: &Sampler) -> Vec<Vec<f64>> {
        (0..sampler.count())
            .map(|index| {
                let mut point = vec![0.0; sampler.dimensions()];
                sampler.point(index, &mut point).unwrap();
                point
            })
            .collect()
    }

    /// The unscrambled radical inverse (identity digit permutation), for comparison with the
    /// textbook values.
    fn unscrambled_radical_inverse(n: u64, base: u64) -> f64 {
        let identity: Vec<u32> = (0..base as u32).collect();
        let d = HaltonDimension::new(base, identity);
        radical_inverse(n, d.base, &d.digit_permutation, d.digits, d.scale)
    }

    /// Squared L2-star discrepancy by Warnock's closed form (Warnock 1972):
    /// `T² = 3^−d − 2^(1−d)/N Σ_i Π_k (1 − x_ik²) + 1/N² Σ_i Σ_j Π_k (1 − max(x_ik, x_jk))`.
    fn l2_star_discrepancy_squared(points: &[Vec<f64>]) -> f64 {
        let n = points.len() as f64;
        let d = points[0].len() as i32;
        let single: f64 = points
            .iter()
            .map(|x| x.iter().map(|&v| 1.0 - v * v).product::<f64>())
            .sum();
        let mut pairs = 0.0;
        for x in points {
            for y in points {
                pairs += x.iter().zip(y).map(|(&a, &b)| 1.0 - a.max(b)).product::<f64>();
            }
        }
        3f64.powi(-d) - 2f64.powi(1 - d) / n * single + pairs / (n * n)
    }

    #[test]
    fn splitmix64_matches_reference_outputs() {
        // First outputs for seed 0 of Vigna's reference splitmix64.c (x = 0).
        let mut generator = SplitMix64::new(0);
        assert_eq!(generator.next_u64(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(generator.next_u64(), 0x6e78_9e6a_a1b9_65f4);
        assert_eq!(generator.next_u64(), 0x06c4_5d18_8009_454f);
    }

    #[test]
    fn mix_is_the_jumped_splitmix_stream_and_separates_streams() {
        // mix(seed, s) is by construction output s+1 of SplitMix64 started at finalise(seed).
        let mut generator = SplitMix64::new(finalise(42));
        for stream in 0..5 {
            assert_eq!(mix(42, stream), generator.next_u64());
        }
        let mut seen: Vec<u64> = (0..1000).map(|s| mix(7, s)).collect();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), 1000);
        assert_ne!(mix(1, 0), mix(2, 0));
    }

    #[test]
    fn next_below_is_uniform() {
        // Chi-square over 7 cells from 70 000 draws: 6 degrees of freedom, P(χ² > 22.5) ≈ 0.001.
        let mut generator = SplitMix64::new(3);
        let mut cells = [0u32; 7];
        for _ in 0..70_000 {
            cells[generator.next_below(7) as usize] += 1;
        }
        let chi_square: f64 = cells
            .iter()
            .map(|&c| (f64::from(c) - 10_000.0).powi(2) / 10_000.0)
            .sum();
        assert!(chi_square < 22.5, "chi-square {chi_square}");
    }

    #[test]
    fn grid_enumerates_every_combination_once_in_nested_loop_order() {
        let sampler = Sampler::grid(vec![3, 1, 4]).unwrap();
        assert_eq!(sampler.count(), 12);
        assert_eq!(sampler.dimensions(), 3);
        let mut expected = Vec::new();
        for i in 0..3 {
            for _ in 0..1 {
                for k in 0..4 {
                    expected.push(vec![f64::from(i) / 2.0, 0.5, f64::from(k) / 3.0]);
                }
            }
        }
        assert_eq!(all_points(&sampler), expected);
    }

    #[test]
    fn grid_validation() {
        assert_eq!(Sampler::grid(vec![]).unwrap_err(), SampleError::NoDimensions);
        assert_eq!(
            Sampler::grid(vec![2, 0]).unwrap_err(),
            SampleError::GridLevelZero { dimension: 1 }
        );
        assert_eq!(
            Sampler::grid(vec![usize::MAX, 2]).unwrap_err(),
            SampleError::GridTooLarge
        );
        let levels = Design::Grid { levels: vec![2, 3] };
        assert_eq!(
            Sampler::new(levels.clone(), 2, 5, 0).unwrap_err(),
            SampleError::GridCountMismatch {
                expected: 6,
                given: 5
            }
        );
        assert_eq!(
            Sampler::new(levels.clone(), 3, 6, 0).unwrap_err(),
            SampleError::GridLevelsMismatch {
                levels: 2,
                dimensions: 3
            }
        );
        assert!(Sampler::new(levels, 2, 6, 0).is_ok());
    }

    #[test]
    fn invalid_arguments_are_errors_not_panics() {
        assert_eq!(
            Sampler::new(Design::Random, 0, 5, 1).unwrap_err(),
            SampleError::NoDimensions
        );
        assert_eq!(
            Sampler::new(Design::Halton, 2, 0, 1).unwrap_err(),
            SampleError::NoSamples
        );
        assert!(matches!(
            Sampler::new(Design::LatinHypercube, 1000, 1_000_000, 1),
            Err(SampleError::TablesTooLarge { .. })
        ));
        assert!(matches!(
            Sampler::new(Design::LatinHypercube, usize::MAX, usize::MAX, 1),
            Err(SampleError::TablesTooLarge {
                entries: usize::MAX,
                ..
            })
        ));
        assert!(matches!(
            Sampler::new(Design::Halton, HALTON_MAX_DIMENSIONS + 1, 10, 1),
            Err(SampleError::TooManyDimensions { .. })
        ));
        // Base 2 keeps 53 digits: n = count must stay below 2^53.
        assert!(matches!(
            Sampler::new(Design::Halton, 1, 1 << 53, 1),
            Err(SampleError::TooManySamples { maximum, .. }) if maximum == (1 << 53) - 1
        ));
        let sampler = Sampler::new(Design::Random, 2, 3, 1).unwrap();
        let mut two = [0.0; 2];
        assert_eq!(
            sampler.point(3, &mut two).unwrap_err(),
            SampleError::IndexOutOfRange { index: 3, count: 3 }
        );
        assert_eq!(
            sampler.point(0, &mut [0.0; 3]).unwrap_err(),
            SampleError::BufferLength {
                expected: 2,
                given: 3
            }
        );
        assert!(!SampleError::GridTooLarge.to_string().is_empty());
    }

    #[test]
    fn latin_hypercube_has_one_sample_per_stratum_in_every_dimension() {
        for count in [1, 2, 7, 500] {
            let sampler = Sampler::new(Design::LatinHypercube, 5, count, 11).unwrap();
            let points = all_points(&sampler);
            for dimension in 0..5 {
                let mut strata: Vec<usize> = points
                    .iter()
                    .map(|p| (p[dimension] * count as f64).floor() as usize)
                    .collect();
                strata.sort_unstable();
                assert_eq!(
                    strata,
                    (0..count).collect::<Vec<_>>(),
                    "count {count} dimension {dimension}"
                );
            }
        }
    }

    #[test]
    fn latin_hypercube_positions_are_uniform_within_strata() {
        // The offset inside the stratum is U(0, 1): mean ½ and variance 1/12. With 5 × 2000
        // offsets the standard error of the mean is 0.0029; allow 5 of them.
        let count = 2000;
        let sampler = Sampler::new(Design::LatinHypercube, 5, count, 5).unwrap();
        let offsets: Vec<f64> = all_points(&sampler)
            .iter()
            .flatten()
            .map(|&x| x * count as f64 - (x * count as f64).floor())
            .collect();
        let mean = offsets.iter().sum::<f64>() / offsets.len() as f64;
        let variance = offsets.iter().map(|o| (o - mean).powi(2)).sum::<f64>() / offsets.len() as f64;
        assert!(
            (mean - 0.5).abs() < 5.0 * (1.0 / 12.0 / offsets.len() as f64).sqrt(),
            "mean {mean}"
        );
        // Var of (U − ½)² is 1/180: standard error of the variance 0.0013.
        assert!((variance - 1.0 / 12.0).abs() < 0.0067, "variance {variance}");
    }

    #[test]
    fn latin_hypercube_is_reproducible_and_seed_dependent() {
        let a = Sampler::new(Design::LatinHypercube, 3, 50, 99).unwrap();
        let b = Sampler::new(Design::LatinHypercube, 3, 50, 99).unwrap();
        let c = Sampler::new(Design::LatinHypercube, 3, 50, 100).unwrap();
        assert_eq!(all_points(&a), all_points(&b));
        let (pa, pc) = (all_points(&a), all_points(&c));
        let differing = pa
            .iter()
            .flatten()
            .zip(pc.iter().flatten())
            .filter(|(x, y)| x != y)
            .count();
        assert_eq!(differing, 150);
    }

    #[test]
    fn points_do_not_depend_on_call_order() {
        for design in [Design::LatinHypercube, Design::Halton, Design::Random] {
            let sampler = Sampler::new(design, 4, 64, 2024).unwrap();
            let forward = all_points(&sampler);
            let mut backward = vec![Vec::new(); 64];
            for index in (0..64).rev() {
                let mut point = vec![0.0; 4];
                sampler.point(index, &mut point).unwrap();
                backward[index] = point;
            }
            assert_eq!(forward, backward);
            // A sampler built afresh (another shard) gives the same sample.
            let shard = Sampler::new(sampler.design().clone(), 4, 64, 2024).unwrap();
            let mut point = vec![0.0; 4];
            shard.point(37, &mut point).unwrap();
            assert_eq!(point, forward[37]);
        }
    }

    #[test]
    fn unscrambled_radical_inverse_matches_known_values() {
        // Base 2: 1/2, 1/4, 3/4, 1/8, 5/8, 3/8, 7/8. Each is correctly rounded from N / 2^53 and
        // N / 3^33, so it equals the double nearest the fraction exactly.
        let base_two = [
            1.0 / 2.0,
            1.0 / 4.0,
            3.0 / 4.0,
            1.0 / 8.0,
            5.0 / 8.0,
            3.0 / 8.0,
            7.0 / 8.0,
        ];
        for (n, &expected) in (1..).zip(&base_two) {
            assert_eq!(unscrambled_radical_inverse(n, 2), expected, "base 2, n = {n}");
        }
        let base_three = [
            1.0 / 3.0,
            2.0 / 3.0,
            1.0 / 9.0,
            4.0 / 9.0,
            7.0 / 9.0,
            2.0 / 9.0,
            5.0 / 9.0,
            8.0 / 9.0,
            1.0 / 27.0,
        ];
        for (n, &expected) in (1..).zip(&base_three) {
            assert_eq!(unscrambled_radical_inverse(n, 3), expected, "base 3, n = {n}");
        }
    }

    #[test]
    fn first_primes_are_primes() {
        assert_eq!(first_primes(10), vec![2, 3, 5, 7, 11, 13, 17, 19, 23, 29]);
        assert_eq!(first_primes(HALTON_MAX_DIMENSIONS).last(), Some(&7919));
    }

    #[test]
    fn scrambled_halton_keeps_the_elementary_interval_stratification() {
        // n = 1..=b^m covers every residue mod b^m once, so the first b^m points put exactly one
        // point into each interval of width b^−m, whatever the digit permutations. Checked in
        // bases 2 (m = 10), 3 (m = 6) and the 64-th prime 311 (m = 1), with 64 dimensions.
        let sampler = Sampler::new(Design::Halton, 64, 1024, 8).unwrap();
        let points = all_points(&sampler);
        // The exact values lie in [j b^−m, (j+1) b^−m); a point exactly on a left edge (digits
        // beyond m all mapping to 0) may be computed an ulp below it, so the edges get a 1e-12
        // margin, far below the interval widths (≥ 1/1024).
        for (dimension, intervals) in [(0, 1024), (1, 729), (63, 311)] {
            let mut values: Vec<f64> = points[..intervals].iter().map(|p| p[dimension]).collect();
            values.sort_by(f64::total_cmp);
            for (j, &x) in values.iter().enumerate() {
                let (left, right) = (j as f64 / intervals as f64, (j + 1) as f64 / intervals as f64);
                assert!(
                    x > left - 1e-12 && x < right + 1e-12,
                    "dimension {dimension}: {x} not in [{left}, {right})"
                );
            }
        }
        assert!(points.iter().flatten().all(|&x| (0.0..1.0).contains(&x)));
    }

    #[test]
    fn scrambled_halton_is_scrambled_reproducibly() {
        let a = all_points(&Sampler::new(Design::Halton, 3, 20, 1).unwrap());
        let b = all_points(&Sampler::new(Design::Halton, 3, 20, 1).unwrap());
        let c = all_points(&Sampler::new(Design::Halton, 3, 20, 2).unwrap());
        assert_eq!(a, b);
        assert_ne!(a, c);
        // Not the plain sequence (1/2, 1/3, 1/5), with overwhelming probability over seeds.
        let plain: Vec<Vec<f64>> = (1..=20)
            .map(|n| {
                [2, 3, 5]
                    .iter()
                    .map(|&base| unscrambled_radical_inverse(n, base))
                    .collect()
            })
            .collect();
        assert_ne!(a, plain);
    }

    #[test]
    fn halton_stays_below_one_at_the_largest_digits() {
        // A permutation sending every digit to b − 1 is the worst case: N = b^K − 1.
        let base = 7919;
        let worst: Vec<u32> = vec![base as u32 - 1; base as usize];
        let d = HaltonDimension::new(base, worst);
        let x = radical_inverse(12345, d.base, &d.digit_permutation, d.digits, d.scale);
        assert!(x < 1.0 && x > 1.0 - 1e-11, "{x}");
        let d = HaltonDimension::new(2, vec![1, 1]);
        assert_eq!(
            radical_inverse(1, 2, &d.digit_permutation, d.digits, d.scale),
            1.0 - f64::EPSILON / 2.0
        );
    }

    #[test]
    fn warnock_formula_matches_the_one_dimensional_closed_form() {
        // N centred points (2i − 1)/(2N) in 1-D: T² = 1/(12 N²).
        for n in [1usize, 4, 10] {
            let points: Vec<Vec<f64>> = (1..=n)
                .map(|i| vec![(2 * i - 1) as f64 / (2 * n) as f64])
                .collect();
            let expected = 1.0 / (12.0 * (n * n) as f64);
            assert!((l2_star_discrepancy_squared(&points) - expected).abs() < 1e-15);
        }
    }

    #[test]
    fn scrambled_halton_discrepancy_is_well_below_random() {
        // For N independent uniform points E[T²] = (2^−d − 3^−d)/N (Warnock's formula averaged);
        // the scrambled Halton set must be far below it and below an actual random set.
        let n = 1024;
        let expected_random = (0.25 - 1.0 / 9.0) / n as f64;
        let halton =
            l2_star_discrepancy_squared(&all_points(&Sampler::new(Design::Halton, 2, n, 3).unwrap()));
        let random =
            l2_star_discrepancy_squared(&all_points(&Sampler::new(Design::Random, 2, n, 3).unwrap()));
        assert!(
            halton < 0.05 * expected_random,
            "halton T² {halton} vs random {expected_random}"
        );
        assert!(halton < 0.1 * random, "halton T² {halton} vs random set {random}");
        // And the random set is consistent with its expectation (T² has a spread of about its
        // mean; a factor 5 either side is generous).
        assert!(
            random > 0.2 * expected_random && random < 5.0 * expected_random,
            "{random}"
        );
    }

    #[test]
    fn random_has_uniform_moments_and_uncorrelated_dimensions() {
        // 3 × 20 000 coordinates: standard errors 0.0012 (mean), 0.00053 (variance, from
        // Var((U − ½)²) = 1/180) and 0.0041 (correlation); allow 5 each.
        let n = 20_000;
        let points = all_points(&Sampler::new(Design::Random, 3, n, 77).unwrap());
        let values: Vec<f64> = points.iter().flatten().copied().collect();
        let m = values.len() as f64;
        let mean = values.iter().sum::<f64>() / m;
        let variance = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / m;
        assert!((mean - 0.5).abs() < 5.0 * (1.0 / 12.0 / m).sqrt(), "mean {mean}");
        assert!(
            (variance - 1.0 / 12.0).abs() < 5.0 * (1.0 / 180.0 / m).sqrt(),
            "variance {variance}"
        );
        assert!(values.iter().all(|v| (0.0..1.0).contains(v)));
        let correlation = |a: usize, b: usize| {
            points.iter().map(|p| (p[a] - 0.5) * (p[b] - 0.5)).sum::<f64>() / n as f64 * 12.0
        };
        for (a, b) in [(0, 1), (1, 2), (0, 2)] {
            assert!(
                correlation(a, b).abs() < 5.0 / (n as f64).sqrt(),
                "dimensions {a}, {b}"
            );
        }
        // Consecutive samples (neighbouring streams) are uncorrelated too.
        let lag: f64 = points
            .windows(2)
            .map(|w| (w[0][0] - 0.5) * (w[1][0] - 0.5))
            .sum::<f64>()
            / (n - 1) as f64
            * 12.0;
        assert!(lag.abs() < 5.0 / (n as f64).sqrt(), "lag correlation {lag}");
    }

    /// Standard normal density.
    fn normal_density(x: f64) -> f64 {
        (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt()
    }

    /// Independent reference Φ(x): the Taylor series `Φ(x) = ½ + φ(x) Σ x^(2k+1)/(2k+1)!!` for
    /// |x| < 1.5 (all terms positive, little cancellation while Φ > 0.066), and the Laplace
    /// continued fraction of the Mills ratio `Φ(−t) = φ(t) / (t + 1/(t + 2/(t + 3/(t + …))))`
    /// beyond (Lentz's method), evaluated for the lower tail.
    fn normal_cdf(x: f64) -> f64 {
        if x.abs() < 1.5 {
            let mut term = x;
            let mut sum = x;
            let mut k = 0.0;
            while term.abs() > 1e-18 * sum.abs() {
                k += 1.0;
                term *= x * x / (2.0 * k + 1.0);
                sum += term;
            }
            return 0.5 + normal_density(x) * sum;
        }
        let t = x.abs();
        let mut fraction = t;
        let (mut c, mut d) = (t, 0.0);
        for k in 1..100_000 {
            let a = f64::from(k);
            d = 1.0 / (t + a * d);
            c = t + a / c;
            let delta = c * d;
            fraction *= delta;
            if (delta - 1.0).abs() < 1e-17 {
                break;
            }
        }
        let lower = normal_density(t) / fraction;
        if x < 0.0 { lower } else { 1.0 - lower }
    }

    #[test]
    fn reference_normal_cdf_is_itself_right() {
        // Φ(−1.959963984540054) = 0.025, Φ(1) = 0.8413447460685429 and Φ(−5) = 2.866515718791939e-7
        // (standard tables).
        assert!((normal_cdf(-1.959963984540054) - 0.025).abs() < 1e-16);
        assert!((normal_cdf(1.0) - 0.8413447460685429).abs() < 2e-16);
        assert!((normal_cdf(-5.0) / 2.866515718791939e-7 - 1.0).abs() < 1e-14);
        // Continuity across the method switch at 1.5.
        assert!((normal_cdf(-1.5) - normal_cdf(-1.5f64.next_up())).abs() < 1e-15);
    }

    #[test]
    fn inverse_normal_cdf_known_quantiles() {
        let close = |p: f64, expected: f64| {
            let x = inverse_normal_cdf(p);
            assert!(
                (x - expected).abs() <= 1e-14 * expected.abs(),
                "Φ⁻¹({p}) = {x}, want {expected}"
            );
        };
        close(0.975, 1.959963984540054);
        close(0.025, -1.959963984540054);
        close(1e-10, -6.361340902404056);
        assert_eq!(inverse_normal_cdf(0.5), 0.0);
    }

    #[test]
    fn inverse_normal_cdf_edges() {
        assert_eq!(inverse_normal_cdf(0.0), f64::NEG_INFINITY);
        assert_eq!(inverse_normal_cdf(1.0), f64::INFINITY);
        for bad in [
            f64::NAN,
            -1e-300,
            1.0 + f64::EPSILON,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            assert!(inverse_normal_cdf(bad).is_nan(), "{bad}");
        }
        // Finite for the smallest positive double.
        assert!(inverse_normal_cdf(f64::from_bits(1)).is_finite());
    }

    #[test]
    fn inverse_normal_cdf_round_trips_through_an_independent_cdf() {
        // The quantile error implied by the CDF mismatch, δx = (Φ(x) − p)/φ(x), relative to
        // max(|x|, 1). This measures Φ⁻¹ itself and is insensitive to how badly conditioned p is
        // in x far in the tail.
        let mut probabilities: Vec<f64> = (1..=300).map(|k| 10f64.powf(-f64::from(k))).collect();
        probabilities.extend((1..1000).map(|k| f64::from(k) / 2000.0));
        probabilities.extend((1..100).map(|k| 10f64.powf(-f64::from(k) / 7.0) * 0.37));
        let mut worst: f64 = 0.0;
        for &p in &probabilities {
            let x = inverse_normal_cdf(p);
            let error = ((normal_cdf(x) - p) / normal_density(x)).abs() / x.abs().max(1.0);
            worst = max_nan(worst, error);
            assert!(
                error < 1e-14,
                "p = {p:e}: x = {x}, relative quantile error {error:e}"
            );
        }
        assert!(worst > 0.0, "the check must be able to see an error");
    }

    #[test]
    fn inverse_normal_cdf_is_antisymmetric_and_monotone() {
        for k in 1..1024 {
            let p = f64::from(k) / 2048.0;
            // 1 − p is exact for these dyadic p.
            assert_eq!(inverse_normal_cdf(1.0 - p), -inverse_normal_cdf(p));
        }
        let mut previous = f64::NEG_INFINITY;
        for k in 1..10_000 {
            let x = inverse_normal_cdf(f64::from(k) / 10_000.0);
            assert!(x > previous);
            previous = x;
        }
    }
}
