//! Piecewise-linear elements in the time domain: tires that leave the road, asymmetric or
//! tabulated dampers, bump and rebound stops.
//!
//! # The element
//!
//! Each element reads one scalar `y`, linear in the state and the road input,
//!
//! `y = g_x R·q + g_v R·q̇ + y₀ + k_in r_c + c_in ṙ_c`,
//!
//! (`R` the element's reading row over q: a tire's axle displacement, a damper's or stop's
//! deflection `z_from − z_to`), and adds the generalised force `F λ` (`F` its force row) with
//! the **correction** `λ = φ(y)`, a continuous piecewise-linear law: what the element's real
//! force adds to the linear one already in M, C, K. So the linear model is the frequency
//! domain's, and the time domain adds only the corrections:
//!
//! | element | `y` | `λ = φ(y)` | `F` |
//! |---|---|---|---|
//! | tire, `lift_off` | total force `P + k_t (r − J q) + c_t (ṙ − J q̇)` | `−y` for `y < 0`, else 0 | `+J` |
//! | damper, bound/rebound or table | deflection rate `Δ̇` | `f(Δ̇) − c_lin Δ̇` | `−Δ` row |
//! | bump stop (gap `g`) | deflection `Δ` | `k_b (Δ + g)` for `Δ < −g`, else 0 | `−Δ` row |
//! | rebound stop (gap `g`) | deflection `Δ` | `k_r (Δ − g)` for `Δ > g`, else 0 | `−Δ` row |
//!
//! # The step
//!
//! Newmark average acceleration with the corrections evaluated at the step's end (implicit,
//! so unconditionally stable as the linear scheme). With the linear prediction `q_lin` and
//! `w_b = K_eff⁻¹ F_b`, `q⁺ = q_lin + Σ λ_b w_b`; the new velocity is `c0 q⁺` plus old-state
//! terms (the corrector), so every `y_e` at the step's end is affine in the corrections:
//! `y = y_lin + S λ`, `S_eb = (g_x,e + c0 g_v,e) R_e·w_b`. On a guess of each law's segment
//! (slope `b`, intercept `a`), `λ = a + b y` gives the small system
//! `(I − B S) λ = a + B y_lin` on the elements whose segment is not zero. Newton's method on a
//! piecewise-linear system is exactly this active-set iteration: solve, re-read every element's
//! segment at the new `y`, repeat until the segments repeat. It starts from the last step's
//! segments, so a step with no contact change takes one solve.
//!
//! Why this scheme rather than an event-locating one: every law here is continuous (a tire's
//! force passes through zero at lift-off and touch-down, a stop engages at zero force), so only
//! the slope jumps at a switch and the step stays consistent through it; the switch is resolved
//! at the step's end, an error of at most one step in the switching time, which a drop test
//! bounds (`tests/lift_off.rs`), at the cost of one small solve per step and no step-size
//! control — what a fixed-rate co-simulation or a generated solver needs.
//!
//! The discrete energy balance holds exactly for this step, whatever the laws: over a step,
//! `Δ(½ q̇ᵀ M q̇ + ½ qᵀ K q) = (q⁺ − q)ᵀ (f⁺ + f)/2` with `f` every force but the stiffness
//! (`tests/lift_off.rs` checks it to 1e-6 of the input work with the laws evaluated
//! independently).
//!
//! This module holds the laws and the active-set solve once; the dense stepper of the
//! analysis crate and the fixed-size [`crate::time::Newmark`] of a generated model keep their
//! rows in their own storage and call [`solve`].

use crate::time::Scheme;
use nalgebra::{SMatrix, SVector};

/// At most this many points in one element's law (a damper table's rows).
pub const MAX_LAW_POINTS: usize = 16;

/// A continuous piecewise-linear law `λ = φ(y)`: through `points` (strictly increasing `y`),
/// continued below the first point with slope `below` and above the last with slope `above`.
///
/// Segments are numbered `0..=len`: segment 0 lies below the first point, segment `len` above
/// the last, segment `s` between points `s − 1` and `s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Law {
    /// `(y, λ)` breakpoints; the first `len` are used.
    pub points: [[f64; 2]; MAX_LAW_POINTS],
    /// Breakpoints used (at least 1).
    pub len: usize,
    /// Slope below the first point.
    pub below: f64,
    /// Slope above the last point.
    pub above: f64,
}

impl Law {
    /// The law through `points` with the end slopes; `None` if there are no points, too many,
    /// a value is not finite, or the `y` are not strictly increasing.
    pub fn new(points: &[[f64; 2]], below: f64, above: f64) -> Option<Law> {
        if points.is_empty() || points.len() > MAX_LAW_POINTS {
            return None;
        }
        let finite = points.iter().flatten().all(|v| v.is_finite()) && below.is_finite() && above.is_finite();
        if !finite
            || points
                .windows(2)
                .any(|w| w[1][0].partial_cmp(&w[0][0]) != Some(core::cmp::Ordering::Greater))
        {
            return None;
        }
        let mut p = [[0.0; 2]; MAX_LAW_POINTS];
        p[..points.len()].copy_from_slice(points);
        Some(Law {
            points: p,
            len: points.len(),
            below,
            above,
        })
    }

    /// The segment `y` lies on (a breakpoint belongs to the segment above it).
    #[inline]
    pub fn segment(&self, y: f64) -> usize {
        self.points[..self.len].iter().take_while(|p| y >= p[0]).count()
    }

    /// `(slope, intercept)` of segment `s`: `λ = intercept + slope · y` on it.
    #[inline]
    pub fn line(&self, s: usize) -> (f64, f64) {
        let n = self.len;
        let slope = if s == 0 {
            self.below
        } else if s == n {
            self.above
        } else {
            let ([y0, l0], [y1, l1]) = (self.points[s - 1], self.points[s]);
            (l1 - l0) / (y1 - y0)
        };
        let [y, l] = self.points[if s == 0 { 0 } else { s - 1 }];
        (slope, l - slope * y)
    }

    /// `φ(y)`.
    #[inline]
    pub fn eval(&self, y: f64) -> f64 {
        let (b, a) = self.line(self.segment(y));
        a + b * y
    }
}

/// The scalar part of one element (its rows are kept by the caller): how `y` is read and how
/// `λ` follows from it. See the module docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Element {
    /// `g_x`, the weight of `R·q` in `y`.
    pub gain_x: f64,
    /// `g_v`, the weight of `R·q̇` in `y`.
    pub gain_v: f64,
    /// `y₀` (a tire's static load).
    pub offset: f64,
    /// The road input the element reads (a tire's contact), if any, with `k_in`, `c_in`.
    pub input: Option<(usize, f64, f64)>,
    /// `λ = φ(y)`.
    pub law: Law,
    /// The element is in its reported nonlinear state (airborne, on the stop, in rebound)
    /// when `y` is below (`false`) or above (`true`) `threshold`.
    pub state_above: bool,
    /// See `state_above`.
    pub threshold: f64,
}

/// The dot products of an element's reading row with the old state and the linear prediction.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Readings {
    /// `R·q`.
    pub q: f64,
    /// `R·q̇`.
    pub v: f64,
    /// `R·q̈`.
    pub a: f64,
    /// `R·q_lin⁺`.
    pub predicted: f64,
}

impl Element {
    /// `g_x + c0 g_v`: the change of `y` per unit `R·q⁺`.
    pub fn step_gain(&self, scheme: &Scheme) -> f64 {
        self.gain_x + scheme.damping[0] * self.gain_v
    }

    /// `y` at the state `R·q`, `R·q̇` and road input `r`, `ṙ`.
    #[inline]
    pub fn value(&self, rq: f64, rv: f64, road: &[f64], road_rate: &[f64]) -> f64 {
        let input = self.input.map_or(0.0, |(c, k, d)| k * road[c] + d * road_rate[c]);
        self.gain_x * rq + self.gain_v * rv + self.offset + input
    }

    /// `y` at the linear prediction of a step from the state `readings` describes to the road
    /// input `road`, `road_rate`: `R·q̇⁺` from the corrector of `scheme`.
    #[inline]
    pub fn predicted(&self, scheme: &Scheme, r: &Readings, road: &[f64], road_rate: &[f64]) -> f64 {
        let h = scheme.h;
        let (c0, [_, a1, a2]) = (scheme.damping[0], scheme.mass);
        let gamma = crate::time::GAMMA;
        let e = r.v - c0 * r.q - h * gamma * a1 * r.v + h * (1.0 - gamma - gamma * a2) * r.a;
        self.value(r.predicted, c0 * r.predicted + e, road, road_rate)
    }

    /// Whether `y` is in the reported nonlinear state.
    #[inline]
    pub fn in_state(&self, y: f64) -> bool {
        if self.state_above {
            y > self.threshold
        } else {
            y < self.threshold
        }
    }
}

/// The workspace of [`solve`] for `m` elements, in the caller's storage.
#[derive(Debug)]
pub struct Workspace<'a> {
    /// `m × m`.
    pub system: &'a mut [f64],
    /// `m`.
    pub rhs: &'a mut [f64],
    /// `m`.
    pub active: &'a mut [usize],
    /// `m`.
    pub slope: &'a mut [f64],
}

/// Solves `λ = φ(y_lin + S λ)` for the `m` elements by the active-set iteration of the module
/// docs: `s` is `S` (`m × m`, row-major), `segments` the starting guess (updated to the
/// solution's), `lambda` the corrections, `y` the elements' values at the solution. Returns
/// false if a system was singular or the segments did not settle within `2m + 4` solves (the
/// last iterate stands).
pub fn solve(
    elements: &[Element],
    s: &[f64],
    y_lin: &[f64],
    segments: &mut [usize],
    lambda: &mut [f64],
    y: &mut [f64],
    work: Workspace<'_>,
) -> bool {
    let m = elements.len();
    for _ in 0..2 * m + 4 {
        // The elements whose segment is not zero, with the segment's line.
        let mut k = 0;
        for i in 0..m {
            let (b, a) = elements[i].law.line(segments[i]);
            if b != 0.0 || a != 0.0 {
                work.active[k] = i;
                work.slope[k] = b;
                work.rhs[k] = a + b * y_lin[i];
                k += 1;
            }
        }
        if k > 0 {
            for ri in 0..k {
                let (i, b) = (work.active[ri], work.slope[ri]);
                for ci in 0..k {
                    let identity = if ri == ci { 1.0 } else { 0.0 };
                    work.system[ri * k + ci] = identity - b * s[i * m + work.active[ci]];
                }
            }
            if !solve_small(&mut work.system[..k * k], &mut work.rhs[..k], k) {
                return false;
            }
        }
        lambda.fill(0.0);
        for ri in 0..k {
            lambda[work.active[ri]] = work.rhs[ri];
        }
        // Every element's value at the corrected state (only the active corrections move it).
        let mut changed = false;
        for i in 0..m {
            let row = &s[i * m..(i + 1) * m];
            let shift: f64 = (0..k).map(|ri| row[work.active[ri]] * work.rhs[ri]).sum();
            y[i] = y_lin[i] + shift;
            let seg = elements[i].law.segment(y[i]);
            changed |= seg != segments[i];
            segments[i] = seg;
        }
        if !changed {
            return true;
        }
    }
    false
}

/// Solves the `k × k` system `a x = b` in place (`b` becomes `x`) by Gaussian elimination with
/// partial pivoting; false if it is singular.
fn solve_small(a: &mut [f64], b: &mut [f64], k: usize) -> bool {
    for col in 0..k {
        let mut p = col;
        for i in col + 1..k {
            if a[i * k + col].abs() > a[p * k + col].abs() {
                p = i;
            }
        }
        if a[p * k + col] == 0.0 || !a[p * k + col].is_finite() {
            return false;
        }
        if p != col {
            for j in 0..k {
                a.swap(p * k + j, col * k + j);
            }
            b.swap(p, col);
        }
        for i in col + 1..k {
            let f = a[i * k + col] / a[col * k + col];
            for j in col..k {
                a[i * k + j] -= f * a[col * k + j];
            }
            b[i] -= f * b[col];
        }
    }
    for col in (0..k).rev() {
        let s: f64 = (col + 1..k).map(|j| a[col * k + j] * b[j]).sum();
        b[col] = (b[col] - s) / a[col * k + col];
    }
    true
}

/// A fixed-size model's `E` elements with their rows, as a generated model returns them
/// ([`crate::model::Nonlinear`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elements<const N: usize, const E: usize> {
    /// The scalar parts.
    pub elements: [Element; E],
    /// `R` per element.
    pub reading: [SVector<f64, N>; E],
    /// `F` per element.
    pub force: [SVector<f64, N>; E],
}

/// The corrections of a fixed-size model in its [`crate::time::Newmark`] stepping: the rows,
/// `w = K_eff⁻¹ F`, `S`, and the active-set state, all on the stack.
#[derive(Debug, Clone)]
pub struct Fixed<const N: usize, const E: usize> {
    elements: Elements<N, E>,
    /// Per element, the coordinates its reading row touches (the first `touched[e]`).
    nonzero: [[usize; N]; E],
    touched: [usize; E],
    w: [SVector<f64, N>; E],
    /// `Sᵀ`: its column-major storage is `S` row-major, as [`solve`] reads it.
    s_rows: SMatrix<f64, E, E>,
    segments: [usize; E],
    /// The corrections at the last step's end.
    pub lambda: [f64; E],
    /// The elements' values at the last step's end.
    pub y: [f64; E],
    y_lin: [f64; E],
    system: SMatrix<f64, E, E>,
    rhs: [f64; E],
    active: [usize; E],
    slope: [f64; E],
    scheme: Scheme,
}

impl<const N: usize, const E: usize> Fixed<N, E> {
    /// The corrections of `elements` in the step of `scheme`, with `effective_solve` the
    /// effective stiffness's solve (`K_eff⁻¹ f`).
    pub fn new(
        elements: Elements<N, E>,
        scheme: Scheme,
        effective_solve: impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
    ) -> Self {
        let w: [SVector<f64, N>; E] = core::array::from_fn(|e| effective_solve(&elements.force[e]));
        let s_rows = SMatrix::<f64, E, E>::from_fn(|j, i| {
            elements.elements[i].step_gain(&scheme) * elements.reading[i].dot(&w[j])
        });
        let mut nonzero = [[0; N]; E];
        let mut touched = [0; E];
        for e in 0..E {
            for k in 0..N {
                if elements.reading[e][k] != 0.0 {
                    nonzero[e][touched[e]] = k;
                    touched[e] += 1;
                }
            }
        }
        Fixed {
            elements,
            nonzero,
            touched,
            w,
            s_rows,
            segments: [0; E],
            lambda: [0.0; E],
            y: [0.0; E],
            y_lin: [0.0; E],
            system: SMatrix::zeros(),
            rhs: [0.0; E],
            active: [0; E],
            slope: [0.0; E],
            scheme,
        }
    }

    /// The scalar parts.
    pub fn elements(&self) -> &[Element; E] {
        &self.elements.elements
    }

    /// At rest at the road input: every element's segment and correction there.
    pub fn start(&mut self, road: &[f64], road_rate: &[f64]) {
        for (i, e) in self.elements.elements.iter().enumerate() {
            let y = e.value(0.0, 0.0, road, road_rate);
            self.y[i] = y;
            self.segments[i] = e.law.segment(y);
            self.lambda[i] = e.law.eval(y);
        }
    }

    /// Adjusts the linear prediction `next` of the step from `q`, `q̇`, `q̈` to the road
    /// input: the corrections solved at the step's end, `q⁺ += Σ λ_b w_b`.
    pub fn adjust(
        &mut self,
        (q, v, a): (&SVector<f64, N>, &SVector<f64, N>, &SVector<f64, N>),
        road: &[f64],
        road_rate: &[f64],
        next: &mut SVector<f64, N>,
    ) {
        for (i, e) in self.elements.elements.iter().enumerate() {
            // A reading row touches a few coordinates (a deflection, an axle): its nonzeros.
            let row = &self.elements.reading[i];
            let mut r = Readings::default();
            for &k in &self.nonzero[i][..self.touched[i]] {
                r.q += row[k] * q[k];
                r.v += row[k] * v[k];
                r.a += row[k] * a[k];
                r.predicted += row[k] * next[k];
            }
            let readings = r;
            self.y_lin[i] = e.predicted(&self.scheme, &readings, road, road_rate);
        }
        let _settled = solve(
            &self.elements.elements,
            self.s_rows.as_slice(),
            &self.y_lin,
            &mut self.segments,
            &mut self.lambda,
            &mut self.y,
            Workspace {
                system: self.system.as_mut_slice(),
                rhs: &mut self.rhs,
                active: &mut self.active,
                slope: &mut self.slope,
            },
        );
        for (w, &l) in self.w.iter().zip(&self.lambda) {
            if l != 0.0 {
                *next += w * l;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tire() -> Law {
        Law::new(&[[0.0, 0.0]], -1.0, 0.0).expect("law")
    }

    #[test]
    fn a_law_is_continuous_and_reads_its_segments() {
        // A digressive table: 0 → 0, 0.1 → 300, 1 → 1200, slope 500 above; −0.1 → −100 below.
        let l = Law::new(
            &[[-0.1, -100.0], [0.0, 0.0], [0.1, 300.0], [1.0, 1200.0]],
            200.0,
            500.0,
        )
        .expect("law");
        for (y, want) in [
            (-1.1, -100.0 - 200.0),
            (-0.05, -50.0),
            (0.05, 150.0),
            (0.55, 750.0),
            (2.0, 1700.0),
        ] {
            let got = l.eval(y);
            assert!((got - want).abs() < 1e-9, "φ({y}) = {got}, want {want}");
        }
        for p in &l.points[..l.len] {
            for dy in [-1e-12, 0.0, 1e-12] {
                assert!((l.eval(p[0] + dy) - p[1]).abs() < 1e-6, "discontinuous at {p:?}");
            }
        }
        assert!(Law::new(&[[0.0, 0.0], [0.0, 1.0]], 0.0, 0.0).is_none());
        assert!(Law::new(&[[f64::NAN, 0.0]], 0.0, 0.0).is_none());
        assert!(Law::new(&[], 0.0, 0.0).is_none());
    }

    /// Two coupled tires, one pulled: the solve gives exactly the λ that cancels its force, the
    /// other's force shifted by the coupling, and both laws hold at the solution.
    #[test]
    fn the_active_set_solves_coupled_laws() {
        let el = Element {
            gain_x: -1.0,
            gain_v: 0.0,
            offset: 0.0,
            input: None,
            law: tire(),
            state_above: false,
            threshold: 0.0,
        };
        let elements = [el, el];
        let s = [-0.5, -0.2, -0.2, -0.4];
        let y_lin = [-3.0, 1.0];
        let (mut seg, mut lambda, mut y) = ([1, 1], [0.0; 2], [0.0; 2]);
        let (mut system, mut rhs, mut active, mut slope) = ([0.0; 4], [0.0; 2], [0; 2], [0.0; 2]);
        let ok = solve(
            &elements,
            &s,
            &y_lin,
            &mut seg,
            &mut lambda,
            &mut y,
            Workspace {
                system: &mut system,
                rhs: &mut rhs,
                active: &mut active,
                slope: &mut slope,
            },
        );
        assert!(ok);
        // Lifting tire 0 alone (λ0 = 6) pulls tire 1 to y1 = −0.2: both lift, and the law
        // must hold for both at the solution.
        for i in 0..2 {
            let yi = y_lin[i] + s[2 * i] * lambda[0] + s[2 * i + 1] * lambda[1];
            assert!((yi - y[i]).abs() < 1e-12);
            assert!(
                (lambda[i] - elements[i].law.eval(yi)).abs() < 1e-12,
                "law {i} broken: {lambda:?} {y:?}"
            );
        }
        assert_eq!(seg, [0, 0]);
    }
}
