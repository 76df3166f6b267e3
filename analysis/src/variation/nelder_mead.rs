//! A bounded, comparison-based Nelder–Mead simplex search.
//!
//! # Method
//!
//! Nelder and Mead (Computer Journal 7, 308–313, 1965), in the precise form of Lagarias, Reeds,
//! Wright and Wright ("Convergence properties of the Nelder–Mead simplex method in low
//! dimensions", SIAM J. Optim. 9(1), 112–147, 1998) with the standard coefficients reflection
//! `ρ = 1`, expansion `χ = 2`, contraction `γ = ½` and shrink `σ = ½`. Each iteration orders the
//! `n + 1` vertices best to worst, `x_1 … x_{n+1}`, takes the centroid `c` of the best `n` and
//! tries, along `d = c − x_{n+1}`:
//!
//! - reflection `x_r = c + ρ d`; accepted if `x_1 ≤ x_r < x_n` (in key order);
//! - expansion `x_e = c + ρχ d` if `x_r < x_1`; the better of `x_e`, `x_r` is accepted;
//! - outside contraction `x_c = c + ργ d` if `x_n ≤ x_r < x_{n+1}`; accepted if `x_c ≤ x_r`;
//! - inside contraction `x_cc = c − γ d` if `x_r ≥ x_{n+1}`; accepted if `x_cc < x_{n+1}`;
//! - otherwise a shrink towards the best vertex, `x_i ← x_1 + σ (x_i − x_1)`.
//!
//! Ties keep the older vertex ahead (the insertion order is stable), which makes the search
//! fully deterministic: no randomness anywhere.
//!
//! # Comparisons only
//!
//! The objective returns a key `K` that is only ever **compared** (`<`), never added or
//! subtracted — Nelder–Mead needs nothing more. So a key may be a lexicographic tuple, and the
//! intended use for constrained problems is the feasibility-first key
//! `(constraint violation, objective)`: any point with less violation is better, and among points
//! with equal violation (in particular all feasible ones, violation 0) the objective decides
//! (Deb's feasibility rules, Comput. Methods Appl. Mech. Engrg. 186, 2000). Rust's tuples compare
//! lexicographically already:
//!
//! ```
//! use ridegen_analysis::variation::nelder_mead::{Options, minimize};
//!
//! // Minimise (x − 2)² + (y − 1)² subject to x + y ≤ 2: the optimum is (1.5, 0.5).
//! let key = |p: &[f64]| {
//!     let violation = (p[0] + p[1] - 2.0).max(0.0);
//!     (violation, (p[0] - 2.0).powi(2) + (p[1] - 1.0).powi(2))
//! };
//! let options = Options { max_evaluations: 2000, ..Options::default() };
//! let outcome = minimize(key, &[0.0, 0.0], &[-1.0, -1.0], &[3.0, 3.0], &options).unwrap();
//! assert_eq!(outcome.key.0, 0.0); // feasible
//! assert!((outcome.best[0] - 1.5).abs() < 1e-3 && (outcome.best[1] - 0.5).abs() < 1e-3);
//! ```
//!
//! A key that is not comparable with itself (a NaN, or a tuple containing one) is treated as
//! worse than every comparable key, and two such keys as equal; the search never panics on them.
//! Keys that are comparable with themselves but not with each other (a genuinely partial order)
//! count as ties.
//!
//! # Bounds
//!
//! The search works in the box `lower ≤ x ≤ upper` (finite, `lower < upper` per coordinate):
//! every trial point is projected (clamped) into the box before it is evaluated, so the
//! objective is never called outside it. The initial simplex is `start` (clamped) plus, for each
//! coordinate `i`, a vertex displaced by `h_i = initial_step · (upper_i − lower_i)`: forwards if
//! that stays in the box, otherwise backwards, and if neither fits, to the farther bound.
//! Clamping can flatten the simplex against a face; that is what the restart is for.
//!
//! # Termination and restart
//!
//! A run has converged when the simplex's extent, relative to the box,
//! `max over vertices v and coordinates i of |v_i − x_1,i| / (upper_i − lower_i)`, is at most
//! `tolerance`. Nelder–Mead can converge falsely (a collapsed simplex, McKinnon 1998); the
//! classic guard is to **restart once** from the best point with a fresh initial simplex of the
//! original size and run to convergence again. The best point's key is reused, so a restart
//! costs `n` evaluations before its first iteration. `max_evaluations` bounds the evaluations of
//! both runs together; the search stops as soon as the next evaluation would exceed it, and
//! [`Outcome::converged`] is true only if the restarted run converged.

use std::cmp::Ordering;
use std::fmt;

/// Reflection coefficient ρ.
const REFLECTION: f64 = 1.0;
/// Expansion coefficient χ.
const EXPANSION: f64 = 2.0;
/// Contraction coefficient γ.
const CONTRACTION: f64 = 0.5;
/// Shrink coefficient σ.
const SHRINK: f64 = 0.5;

/// Search settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// The most objective evaluations, over both runs (≥ 1).
    pub max_evaluations: usize,
    /// Convergence threshold on the simplex extent relative to the box (finite, ≥ 0).
    pub tolerance: f64,
    /// Initial simplex step as a fraction of each coordinate's range, in `(0, 1]`.
    pub initial_step: f64,
}

impl Default for Options {
    /// 400 evaluations, tolerance 10⁻⁶, initial step 10 % of the range.
    fn default() -> Self {
        Options {
            max_evaluations: 400,
            tolerance: 1e-6,
            initial_step: 0.1,
        }
    }
}

/// The result of [`minimize`].
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome<K> {
    /// The best point evaluated (inside the box).
    pub best: Vec<f64>,
    /// Its key.
    pub key: K,
    /// Objective evaluations made.
    pub evaluations: usize,
    /// Whether the restarted run reached the tolerance (false if the budget ran out first).
    pub converged: bool,
}

/// Invalid arguments to [`minimize`].
#[derive(Debug, Clone, PartialEq)]
pub enum NelderMeadError {
    /// `start` was empty.
    NoDimensions,
    /// `start`, `lower` and `upper` differ in length.
    LengthMismatch {
        /// Length of `start`.
        start: usize,
        /// Length of `lower`.
        lower: usize,
        /// Length of `upper`.
        upper: usize,
    },
    /// A coordinate's bounds are not finite with `lower < upper` and a finite range.
    InvalidBounds {
        /// The coordinate (0-based).
        coordinate: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// A start coordinate is not finite.
    NonFiniteStart {
        /// The coordinate (0-based).
        coordinate: usize,
        /// Its value.
        value: f64,
    },
    /// `max_evaluations` was 0.
    NoEvaluations,
    /// `tolerance` was negative or not finite.
    InvalidTolerance(f64),
    /// `initial_step` was outside `(0, 1]`.
    InvalidInitialStep(f64),
}

impl fmt::Display for NelderMeadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NelderMeadError::NoDimensions => write!(f, "the start point has no coordinates"),
            NelderMeadError::LengthMismatch { start, lower, upper } => write!(
                f,
                "start, lower and upper must have equal lengths (got {start}, {lower} and {upper})"
            ),
            NelderMeadError::InvalidBounds {
                coordinate,
                lower,
                upper,
            } => write!(
                f,
                "coordinate {coordinate}: bounds [{lower}, {upper}] must be finite with lower < upper"
            ),
            NelderMeadError::NonFiniteStart { coordinate, value } => {
                write!(
                    f,
                    "coordinate {coordinate}: the start value {value} is not finite"
                )
            }
            NelderMeadError::NoEvaluations => write!(f, "max_evaluations must be at least 1"),
            NelderMeadError::InvalidTolerance(tolerance) => {
                write!(f, "the tolerance {tolerance} must be finite and non-negative")
            }
            NelderMeadError::InvalidInitialStep(step) => {
                write!(
                    f,
                    "the initial step {step} must be in (0, 1] (a fraction of each range)"
                )
            }
        }
    }
}

impl std::error::Error for NelderMeadError {}

/// Minimises `objective` over the box `[lower, upper]` from `start` (module documentation).
///
/// `K` is only compared: return an `f64`, or a lexicographic tuple such as
/// `(constraint violation, objective)` for feasibility-first constrained search. Incomparable
/// keys (NaN) rank worst.
pub fn minimize<K, F>(
    objective: F,
    start: &[f64],
    lower: &[f64],
    upper: &[f64],
    options: &Options,
) -> Result<Outcome<K>, NelderMeadError>
where
    K: PartialOrd + Clone,
    F: FnMut(&[f64]) -> K,
{
    validate(start, lower, upper, options)?;
    let mut search = Search {
        objective,
        lower,
        upper,
        max_evaluations: options.max_evaluations,
        evaluations: 0,
        best: None,
    };
    let converged = search.run(start, options);
    // At least one evaluation is allowed (validated), and the first thing a run does is evaluate
    // the start, so a best point exists.
    match search.best {
        Some((best, key)) => Ok(Outcome {
            best,
            key,
            evaluations: search.evaluations,
            converged,
        }),
        None => Err(NelderMeadError::NoEvaluations),
    }
}

fn validate(start: &[f64], lower: &[f64], upper: &[f64], options: &Options) -> Result<(), NelderMeadError> {
    if start.len() != lower.len() || start.len() != upper.len() {
        return Err(NelderMeadError::LengthMismatch {
            start: start.len(),
            lower: lower.len(),
            upper: upper.len(),
        });
    }
    if start.is_empty() {
        return Err(NelderMeadError::NoDimensions);
    }
    for (coordinate, ((&value, &low), &high)) in start.iter().zip(lower).zip(upper).enumerate() {
        // `!(low < high)` also rejects NaN bounds; the range must be finite for the relative
        // extent and the steps.
        if !low.is_finite() || !high.is_finite() || low >= high || !(high - low).is_finite() {
            return Err(NelderMeadError::InvalidBounds {
                coordinate,
                lower: low,
                upper: high,
            });
        }
        if !value.is_finite() {
            return Err(NelderMeadError::NonFiniteStart { coordinate, value });
        }
    }
    if options.max_evaluations == 0 {
        return Err(NelderMeadError::NoEvaluations);
    }
    if !options.tolerance.is_finite() || options.tolerance < 0.0 {
        return Err(NelderMeadError::InvalidTolerance(options.tolerance));
    }
    if !(options.initial_step > 0.0 && options.initial_step <= 1.0) {
        return Err(NelderMeadError::InvalidInitialStep(options.initial_step));
    }
    Ok(())
}

/// Whether a key is comparable with itself; a NaN-like key is not.
fn is_comparable<K: PartialOrd>(key: &K) -> bool {
    key.partial_cmp(key) == Some(Ordering::Equal)
}

/// Whether `a` ranks strictly ahead of `b`: comparable keys by `<`, incomparable ones last.
fn better<K: PartialOrd>(a: &K, b: &K) -> bool {
    match (is_comparable(a), is_comparable(b)) {
        (true, true) => a < b,
        (true, false) => true,
        (false, _) => false,
    }
}

/// A simplex vertex and its key.
#[derive(Debug, Clone)]
struct Vertex<K> {
    point: Vec<f64>,
    key: K,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum RunEnd {
    Converged,
    BudgetExhausted,
}

/// What became of a trial point.
enum Trial<K> {
    /// Evaluated.
    New(Vertex<K>),
    /// Projected onto an existing vertex; not evaluated.
    Duplicate,
    /// Not evaluated: the budget is spent.
    BudgetExhausted,
}

/// The objective with its budget, box and best point so far.
struct Search<'a, K, F> {
    objective: F,
    lower: &'a [f64],
    upper: &'a [f64],
    max_evaluations: usize,
    evaluations: usize,
    best: Option<(Vec<f64>, K)>,
}

impl<K, F> Search<'_, K, F>
where
    K: PartialOrd + Clone,
    F: FnMut(&[f64]) -> K,
{
    /// Two runs, the second restarted from the first's best point; whether the second converged.
    fn run(&mut self, start: &[f64], options: &Options) -> bool {
        if self.vertex(start.to_vec()).is_none() {
            return false;
        }
        for _ in 0..2 {
            // The best point so far: the start for the first run, the first run's result for
            // the restart.
            let Some((point, key)) = self.best.clone() else {
                return false;
            };
            let Some(mut simplex) = self.initial_simplex(Vertex { point, key }, options.initial_step) else {
                return false;
            };
            if self.run_to_convergence(&mut simplex, options.tolerance) == RunEnd::BudgetExhausted {
                return false;
            }
        }
        true
    }

    /// Clamps `point` into the box.
    fn project(&self, point: &mut [f64]) {
        for ((x, &low), &high) in point.iter_mut().zip(self.lower).zip(self.upper) {
            *x = x.clamp(low, high);
        }
    }

    /// A trial point of an iteration: projected, and evaluated unless the projection put it on
    /// an existing vertex. Such a point carries no new information and, accepted, would collapse
    /// the simplex onto a face of the box (e.g. a reflection through a vertex sitting on the
    /// bound); the iteration treats it as a failed trial instead.
    fn trial(&mut self, mut point: Vec<f64>, simplex: &[Vertex<K>]) -> Trial<K> {
        self.project(&mut point);
        if simplex.iter().any(|vertex| vertex.point == point) {
            return Trial::Duplicate;
        }
        match self.vertex(point) {
            Some(vertex) => Trial::New(vertex),
            None => Trial::BudgetExhausted,
        }
    }

    /// Projects `point` into the box and evaluates it, or `None` when the budget is spent.
    fn vertex(&mut self, mut point: Vec<f64>) -> Option<Vertex<K>> {
        if self.evaluations >= self.max_evaluations {
            return None;
        }
        self.project(&mut point);
        let key = (self.objective)(&point);
        self.evaluations += 1;
        let improves = match &self.best {
            Some((_, best_key)) => better(&key, best_key),
            None => true,
        };
        if improves {
            self.best = Some((point.clone(), key.clone()));
        }
        Some(Vertex { point, key })
    }

    /// `base` plus one vertex per coordinate displaced by the initial step (module documentation).
    fn initial_simplex(&mut self, base: Vertex<K>, initial_step: f64) -> Option<Vec<Vertex<K>>> {
        let mut simplex = Vec::with_capacity(base.point.len() + 1);
        for coordinate in 0..base.point.len() {
            let (low, high) = (self.lower[coordinate], self.upper[coordinate]);
            let step = initial_step * (high - low);
            let here = base.point[coordinate];
            let mut point = base.point.clone();
            point[coordinate] = if here + step <= high {
                here + step
            } else if here - step >= low {
                here - step
            } else if high - here >= here - low {
                high
            } else {
                low
            };
            simplex.push(self.vertex(point)?);
        }
        simplex.insert(0, base);
        Some(simplex)
    }

    /// Nelder–Mead iterations until the simplex is within `tolerance` or the budget runs out.
    fn run_to_convergence(&mut self, simplex: &mut [Vertex<K>], tolerance: f64) -> RunEnd {
        let n = simplex.len() - 1;
        loop {
            sort_best_first(simplex);
            if self.extent(simplex) <= tolerance {
                return RunEnd::Converged;
            }
            let centroid = centroid(&simplex[..n]);
            let worst = &simplex[n].point;
            // d = c − x_{n+1}: every trial point is c + t d for some t.
            let direction: Vec<f64> = centroid.iter().zip(worst).map(|(c, w)| c - w).collect();
            let along =
                |t: f64| -> Vec<f64> { centroid.iter().zip(&direction).map(|(c, d)| c + t * d).collect() };

            let reflected = match self.trial(along(REFLECTION), simplex) {
                Trial::New(vertex) => Some(vertex),
                Trial::Duplicate => None,
                Trial::BudgetExhausted => return RunEnd::BudgetExhausted,
            };
            let accepted = match reflected {
                Some(reflected) if better(&reflected.key, &simplex[0].key) => {
                    let mut expanded = along(REFLECTION * EXPANSION);
                    self.project(&mut expanded);
                    if expanded == reflected.point {
                        // The box stopped the expansion where the reflection already was.
                        Some(reflected)
                    } else {
                        match self.trial(expanded, simplex) {
                            Trial::New(expanded) if better(&expanded.key, &reflected.key) => Some(expanded),
                            Trial::New(_) | Trial::Duplicate => Some(reflected),
                            Trial::BudgetExhausted => return RunEnd::BudgetExhausted,
                        }
                    }
                }
                Some(reflected) if better(&reflected.key, &simplex[n - 1].key) => Some(reflected),
                Some(reflected) if better(&reflected.key, &simplex[n].key) => {
                    match self.trial(along(REFLECTION * CONTRACTION), simplex) {
                        // Accept if x_c ≤ x_r, i.e. not x_r < x_c.
                        Trial::New(contracted) => {
                            (!better(&reflected.key, &contracted.key)).then_some(contracted)
                        }
                        // Projected onto a vertex: keep the reflection, which beats the worst vertex.
                        Trial::Duplicate => Some(reflected),
                        Trial::BudgetExhausted => return RunEnd::BudgetExhausted,
                    }
                }
                // The reflection is no better than the worst vertex, or was projected onto a vertex.
                _ => match self.trial(along(-CONTRACTION), simplex) {
                    Trial::New(contracted) => better(&contracted.key, &simplex[n].key).then_some(contracted),
                    Trial::Duplicate => None,
                    Trial::BudgetExhausted => return RunEnd::BudgetExhausted,
                },
            };
            match accepted {
                Some(vertex) => simplex[n] = vertex,
                None => {
                    let best = simplex[0].point.clone();
                    for vertex in simplex[1..].iter_mut() {
                        let point = best
                            .iter()
                            .zip(&vertex.point)
                            .map(|(b, v)| b + SHRINK * (v - b))
                            .collect();
                        let Some(shrunk) = self.vertex(point) else {
                            return RunEnd::BudgetExhausted;
                        };
                        *vertex = shrunk;
                    }
                }
            }
        }
    }

    /// The simplex's largest coordinate distance from its best vertex, relative to the box.
    fn extent(&self, simplex: &[Vertex<K>]) -> f64 {
        let best = &simplex[0].point;
        simplex[1..]
            .iter()
            .flat_map(|vertex| {
                vertex
                    .point
                    .iter()
                    .zip(best)
                    .zip(self.lower.iter().zip(self.upper))
                    .map(|((x, b), (low, high))| (x - b).abs() / (high - low))
            })
            .fold(0.0, f64::max)
    }
}

/// Stable insertion sort, best first. Written out rather than `sort_by` because the comparison
/// is only a preorder for arbitrary `PartialOrd` keys, and the standard sorts may panic on
/// comparators that are not total orders; insertion sort never does, and `n + 1` is small.
fn sort_best_first<K: PartialOrd>(simplex: &mut [Vertex<K>]) {
    for unsorted in 1..simplex.len() {
        let mut position = unsorted;
        while position > 0 && better(&simplex[position].key, &simplex[position - 1].key) {
            simplex.swap(position, position - 1);
            position -= 1;
        }
    }
}

/// The mean of the vertices' points.
fn centroid<K>(vertices: &[Vertex<K>]) -> Vec<f64> {
    let mut sum = vec![0.0; vertices[0].point.len()];
    for vertex in vertices {
        for (s, x) in sum.iter_mut().zip(&vertex.point) {
            *s += x;
        }
    }
    let count = vertices.len() as f64;
    sum.iter().map(|s| s / count).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    fn distance(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt()
    }

    #[test]
    fn rosenbrock_reaches_its_minimum() {
        // 100 (y − x²)² + (1 − x)² has its only minimum, 0, at (1, 1).
        let rosenbrock = |p: &[f64]| 100.0 * (p[1] - p[0] * p[0]).powi(2) + (1.0 - p[0]).powi(2);
        let options = Options {
            max_evaluations: 5000,
            tolerance: 1e-10,
            initial_step: 0.1,
        };
        let outcome = minimize(rosenbrock, &[-1.2, 1.0], &[-2.0, -2.0], &[2.0, 2.0], &options).unwrap();
        assert!(distance(&outcome.best, &[1.0, 1.0]) < 1e-4, "{outcome:?}");
        assert!(outcome.converged);
        assert!(outcome.evaluations <= 5000);
    }

    #[test]
    fn unconstrained_optimum_outside_the_box_goes_to_the_corner() {
        // (x − 3)² + (y + 2)² on [0, 1]²: separable, so the box optimum is the nearest corner (1, 0).
        let objective = |p: &[f64]| (p[0] - 3.0).powi(2) + (p[1] + 2.0).powi(2);
        let outcome = minimize(
            objective,
            &[0.5, 0.5],
            &[0.0, 0.0],
            &[1.0, 1.0],
            &Options::default(),
        )
        .unwrap();
        assert!(distance(&outcome.best, &[1.0, 0.0]) < 1e-6, "{outcome:?}");
        // Clamping makes the corner itself reachable exactly, and the objective is never
        // evaluated outside the box.
        assert!(outcome.best.iter().all(|x| (0.0..=1.0).contains(x)));
    }

    #[test]
    fn unconstrained_optimum_outside_the_box_goes_to_the_face_point() {
        // f = (x − 3)² + 2 (y − 0.6 − 0.1 (x − 3))², unconstrained minimum (3, 0.6), outside
        // [0, 1]². On the face x = 1, f = 4 + 2 (y − 0.4)², minimal at y = 0.4, and there
        // ∂f/∂x = −4 < 0, so (1, 0.4) is the KKT point of the convex problem: the box optimum.
        let objective = |p: &[f64]| (p[0] - 3.0).powi(2) + 2.0 * (p[1] - 0.6 - 0.1 * (p[0] - 3.0)).powi(2);
        let outcome = minimize(
            objective,
            &[0.2, 0.9],
            &[0.0, 0.0],
            &[1.0, 1.0],
            &Options::default(),
        )
        .unwrap();
        assert!(distance(&outcome.best, &[1.0, 0.4]) < 1e-5, "{outcome:?}");
        assert!(outcome.best[0] <= 1.0);
    }

    #[test]
    fn lexicographic_key_solves_a_constrained_problem() {
        // min (x − 2)² + (y − 1)² s.t. x + y ≤ 2: the projection of (2, 1) on the half-plane,
        // (2, 1) − ½ (1, 1) = (1.5, 0.5), objective 0.5.
        let key = |p: &[f64]| {
            let violation = (p[0] + p[1] - 2.0).max(0.0);
            (violation, (p[0] - 2.0).powi(2) + (p[1] - 1.0).powi(2))
        };
        let options = Options {
            max_evaluations: 3000,
            tolerance: 1e-9,
            initial_step: 0.1,
        };
        let outcome = minimize(key, &[0.0, 0.0], &[-1.0, -1.0], &[3.0, 3.0], &options).unwrap();
        assert_eq!(outcome.key.0, 0.0, "{outcome:?}");
        assert!(distance(&outcome.best, &[1.5, 0.5]) < 1e-4, "{outcome:?}");
        assert!((outcome.key.1 - 0.5).abs() < 1e-4);
    }

    #[test]
    fn feasibility_comes_first_from_an_infeasible_start() {
        // Start infeasible (x + y = 5 > 2); the key drives violation to 0 before the objective.
        let key = |p: &[f64]| {
            let violation = (p[0] + p[1] - 2.0).max(0.0);
            (violation, (p[0] - 2.0).powi(2) + (p[1] - 1.0).powi(2))
        };
        let options = Options {
            max_evaluations: 3000,
            tolerance: 1e-9,
            initial_step: 0.1,
        };
        let outcome = minimize(key, &[2.5, 2.5], &[-1.0, -1.0], &[3.0, 3.0], &options).unwrap();
        assert_eq!(outcome.key.0, 0.0, "{outcome:?}");
        assert!(distance(&outcome.best, &[1.5, 0.5]) < 1e-3, "{outcome:?}");
    }

    #[test]
    fn max_evaluations_is_respected_and_counted() {
        for budget in [1, 2, 3, 7, 30, 101] {
            let calls = Cell::new(0usize);
            let rosenbrock = |p: &[f64]| {
                calls.set(calls.get() + 1);
                100.0 * (p[1] - p[0] * p[0]).powi(2) + (1.0 - p[0]).powi(2)
            };
            let options = Options {
                max_evaluations: budget,
                ..Options::default()
            };
            let outcome = minimize(rosenbrock, &[-1.2, 1.0], &[-2.0, -2.0], &[2.0, 2.0], &options).unwrap();
            assert_eq!(calls.get(), budget, "budget {budget}");
            assert_eq!(outcome.evaluations, budget);
            assert!(!outcome.converged);
        }
        // With one evaluation the outcome is the start itself.
        let options = Options {
            max_evaluations: 1,
            ..Options::default()
        };
        let outcome = minimize(|p: &[f64]| p[0], &[0.25], &[0.0], &[1.0], &options).unwrap();
        assert_eq!((outcome.best, outcome.key), (vec![0.25], 0.25));
    }

    #[test]
    fn evaluations_are_counted_across_the_restart() {
        let calls = Cell::new(0usize);
        let objective = |p: &[f64]| {
            calls.set(calls.get() + 1);
            (p[0] - 0.3).powi(2) + (p[1] - 0.6).powi(2)
        };
        let outcome = minimize(
            objective,
            &[0.9, 0.1],
            &[0.0, 0.0],
            &[1.0, 1.0],
            &Options::default(),
        )
        .unwrap();
        assert!(outcome.converged);
        assert_eq!(outcome.evaluations, calls.get());
        assert!(distance(&outcome.best, &[0.3, 0.6]) < 1e-5);
    }

    #[test]
    fn one_dimension_works() {
        let outcome = minimize(
            |p: &[f64]| (p[0] - 0.3).powi(2),
            &[0.9],
            &[0.0],
            &[1.0],
            &Options::default(),
        )
        .unwrap();
        assert!((outcome.best[0] - 0.3).abs() < 1e-6, "{outcome:?}");
        assert!(outcome.converged);
        // Non-smooth, minimum at 1.7 of [−4, 4]:
        let outcome = minimize(
            |p: &[f64]| (p[0] - 1.7).abs(),
            &[-3.0],
            &[-4.0],
            &[4.0],
            &Options::default(),
        )
        .unwrap();
        assert!((outcome.best[0] - 1.7).abs() < 1e-5, "{outcome:?}");
    }

    #[test]
    fn nan_keys_rank_worst_and_never_panic() {
        // NaN above 0.5; the minimum of the defined part is at 0.2.
        let objective = |p: &[f64]| {
            if p[0] > 0.5 {
                f64::NAN
            } else {
                (p[0] - 0.2).powi(2)
            }
        };
        let outcome = minimize(objective, &[0.45], &[0.0], &[1.0], &Options::default()).unwrap();
        assert!((outcome.best[0] - 0.2).abs() < 1e-5, "{outcome:?}");
        // NaN inside a lexicographic key, and a start whose key is NaN.
        let key = |p: &[f64]| {
            if p[0] < 0.7 {
                (f64::NAN, 0.0)
            } else {
                (0.0, (p[0] - 0.8).powi(2))
            }
        };
        // The start 0.65 is NaN; its first simplex neighbour 0.75 is not.
        let outcome = minimize(key, &[0.65], &[0.0], &[1.0], &Options::default()).unwrap();
        assert!((outcome.best[0] - 0.8).abs() < 1e-5, "{outcome:?}");
        // Always NaN: the search terminates with a NaN key.
        let outcome = minimize(
            |_: &[f64]| f64::NAN,
            &[0.5, 0.5],
            &[0.0, 0.0],
            &[1.0, 1.0],
            &Options::default(),
        )
        .unwrap();
        assert!(outcome.key.is_nan());
        assert!(outcome.evaluations <= 400);
    }

    #[test]
    fn initial_simplex_steps_inward_at_the_bounds() {
        // From the upper corner the step must go backwards; all evaluations stay in the box.
        let inside = Cell::new(true);
        let objective = |p: &[f64]| {
            inside.set(inside.get() && p.iter().all(|x| (0.0..=1.0).contains(x)));
            (p[0] - 0.1).powi(2) + (p[1] - 0.2).powi(2)
        };
        let outcome = minimize(
            objective,
            &[5.0, 1.0],
            &[0.0, 0.0],
            &[1.0, 1.0],
            &Options::default(),
        )
        .unwrap();
        assert!(inside.get());
        assert!(distance(&outcome.best, &[0.1, 0.2]) < 1e-5, "{outcome:?}");
        // A full-range step from the middle reaches the farther bound.
        let options = Options {
            initial_step: 1.0,
            ..Options::default()
        };
        let outcome = minimize(|p: &[f64]| (p[0] - 0.9).powi(2), &[0.4], &[0.0], &[1.0], &options).unwrap();
        assert!((outcome.best[0] - 0.9).abs() < 1e-5, "{outcome:?}");
    }

    #[test]
    fn deterministic() {
        let rosenbrock = |p: &[f64]| 100.0 * (p[1] - p[0] * p[0]).powi(2) + (1.0 - p[0]).powi(2);
        let run = || {
            minimize(
                rosenbrock,
                &[-1.2, 1.0],
                &[-2.0, -2.0],
                &[2.0, 2.0],
                &Options::default(),
            )
            .unwrap()
        };
        assert_eq!(run(), run());
    }

    #[test]
    fn invalid_inputs_are_errors() {
        let f = |p: &[f64]| p[0];
        let ok = Options::default();
        let err = |start: &[f64], lower: &[f64], upper: &[f64], options: &Options| {
            minimize(f, start, lower, upper, options).unwrap_err()
        };
        assert_eq!(err(&[], &[], &[], &ok), NelderMeadError::NoDimensions);
        assert_eq!(
            err(&[0.5], &[0.0, 0.0], &[1.0], &ok),
            NelderMeadError::LengthMismatch {
                start: 1,
                lower: 2,
                upper: 1
            }
        );
        for (low, high) in [
            (1.0, 1.0),
            (2.0, 1.0),
            (f64::NAN, 1.0),
            (0.0, f64::INFINITY),
            (-f64::MAX, f64::MAX),
        ] {
            assert!(
                matches!(
                    err(&[0.5], &[low], &[high], &ok),
                    NelderMeadError::InvalidBounds { coordinate: 0, .. }
                ),
                "[{low}, {high}]"
            );
        }
        assert!(matches!(
            err(&[0.5, f64::NAN], &[0.0, 0.0], &[1.0, 1.0], &ok),
            NelderMeadError::NonFiniteStart { coordinate: 1, .. }
        ));
        assert_eq!(
            err(
                &[0.5],
                &[0.0],
                &[1.0],
                &Options {
                    max_evaluations: 0,
                    ..ok
                }
            ),
            NelderMeadError::NoEvaluations
        );
        for tolerance in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                err(&[0.5], &[0.0], &[1.0], &Options { tolerance, ..ok }),
                NelderMeadError::InvalidTolerance(_)
            ));
        }
        for initial_step in [0.0, -0.1, 1.5, f64::NAN] {
            assert!(matches!(
                err(&[0.5], &[0.0], &[1.0], &Options { initial_step, ..ok }),
                NelderMeadError::InvalidInitialStep(_)
            ));
        }
        assert!(
            NelderMeadError::NoEvaluations
                .to_string()
                .contains("max_evaluations")
        );
    }

    #[test]
    fn insertion_sort_orders_and_keeps_ties_stable() {
        let vertex = |tag: f64, key: f64| Vertex {
            point: vec![tag],
            key,
        };
        let mut simplex = vec![
            vertex(0.0, 3.0),
            vertex(1.0, f64::NAN),
            vertex(2.0, 1.0),
            vertex(3.0, 3.0),
        ];
        sort_best_first(&mut simplex);
        let tags: Vec<f64> = simplex.iter().map(|v| v.point[0]).collect();
        assert_eq!(tags, vec![2.0, 0.0, 3.0, 1.0]);
    }
}
