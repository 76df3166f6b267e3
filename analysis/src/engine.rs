//! The one evaluation engine: every frequency-domain analysis of ridegen runs through it.
//!
//! # The loop
//!
//! For a model at one parameter set (one load of a study, one variant of a sweep) and a
//! frequency grid `f_i`, the response of output `y` to a road profile that reaches contact `j`
//! `d_j / V` seconds after the front contact is
//!
//! `H_y(f_i) = (Oq + iω Ov − ω² Oa) X + (Or + iω Orv) u`,  `(K − ω²M + iωC) X = (Kq + iω Cq) u`
//!
//! with `ω = 2π f_i` and the contact phasors `u_j = e^{−iω d_j / V}` (the crate-wide `e^{+iωt}`
//! convention). [`frequency_loop`] is that loop, once: per frequency it factors the dynamic
//! stiffness once ([`Backend::factor`]), then solves it for every phasor set it is given (one
//! per speed, and any other set such as "the front contact alone") with
//! [`Backend::respond`], and hands the tracked outputs' transfer values to the caller. What
//! the caller does with them — accumulate `Σ w_i |W|² |H|² G_r` for a sweep's objective, keep
//! `|H|²` for a study's spectra — is the caller's; the solving is here.
//!
//! Per road only the PSD scales: `G_r = Gd(n0) · g_V(f)`, so a road never costs a solve.
//!
//! # Backends
//!
//! A [`Backend`] is the numeric model at one parameter set. Three implement it:
//!
//! - [`Generated`]: a compile-time model (`ridegen::model!`), fixed-size, allocation-free, with
//!   the generated structure-specialised `L D Lᵀ`; a user's own `model!` type runs every
//!   analysis of this crate through it.
//! - the run-time plan (`crate::planned`), built when a model file is loaded: the same
//!   elimination order and fill as the generated code, executed from flat schedules.
//! - [`Interpreted`]: the symbolic matrices evaluated and solved by a dense LU: the reference
//!   every faster path is tested against.

use nalgebra::{Complex, DMatrix, DVector, SVector};
use ridegen_model_spec::derive::Derivation;
use ridegen_model_spec::spec::ParameterSet;
use ridegen_runtime::lanes::{C64x4, F64x4, Isa, LANES};
use ridegen_runtime::model::{DynamicFactor, DynamicFactorX4, Model};
use ridegen_runtime::road::contact_phasor;
use ridegen_runtime::statics;
use std::f64::consts::PI;

use crate::interpreted::InterpretedModel;

/// Why an evaluation failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EvalError(pub String);

impl std::fmt::Display for EvalError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for EvalError {}

/// The numeric model at one parameter set: what the engine needs from a compiled, a planned or
/// an interpreted model.
pub trait Backend: Clone + Send {
    /// Builds the model at the parameter set `at` — every parameter of this model, SI, each
    /// value already checked where the set was made (the front door:
    /// [`crate::front::ModelAt`], a study's loads, a variant) — and prepares the `tracked`
    /// outputs (indices into the model's outputs). A set of another model is an error.
    fn prepare(&mut self, at: &ParameterSet, tracked: &[usize]) -> Result<(), EvalError>;
    /// Static values of `outputs` at the prepared parameters (`K q_s = f_g`, output rows'
    /// displacement part).
    fn static_values(&mut self, outputs: &[usize], out: &mut [f64]) -> Result<(), EvalError>;
    /// Factors the dynamic stiffness at `omega`; false if it is singular there.
    fn factor(&mut self, omega: f64) -> bool;
    /// The tracked outputs' transfer values for the contact phasors `inputs`, at the `omega`
    /// last factored.
    fn respond(&mut self, omega: f64, inputs: &[Complex<f64>], out: &mut [Complex<f64>]);
    /// How many frequencies [`Backend::factor_lanes`] and [`Backend::respond_lanes`] evaluate
    /// in one call: 1, the default (the backend is scalar and [`frequency_loop`] uses
    /// [`Backend::factor`] and [`Backend::respond`] only), or [`MAX_LANES`].
    fn lanes(&self) -> usize {
        1
    }
    /// Factors the dynamic stiffness at every `omegas[l]` (one to [`Backend::lanes`] of them)
    /// at once; false if it is singular at any of them. Implemented by backends with more than
    /// one lane.
    fn factor_lanes(&mut self, omegas: &[f64]) -> bool {
        omegas.len() == 1 && self.factor(omegas[0])
    }
    /// The tracked outputs' transfer values at each frequency of the last
    /// [`Backend::factor_lanes`], for the contact phasors `inputs` (one [`C64x4`] per contact:
    /// lane `l` at `omegas[l]`, the spare lanes of a partial block repeating the last, as
    /// [`PhasorTable::lanes_block`] holds them), lane-major (`omegas.len()` blocks of one value
    /// per tracked output), in the backend's own buffer. Implemented by backends with more
    /// than one lane (the default answers nothing, which the loop treats as a failed solve).
    fn respond_lanes(&mut self, omegas: &[f64], inputs: &[C64x4]) -> &[Complex<f64>] {
        let _ = (omegas, inputs);
        &[]
    }
}

/// The most frequencies a [`Backend`] evaluates in one call ([`Backend::lanes`]): 4, the
/// `f64` lanes of a 256-bit vector register (AVX2).
pub const MAX_LANES: usize = 4;

/// The dynamic stiffness is singular (or its solution not finite) at a frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Singular {
    /// The frequency, Hz.
    pub frequency_hz: f64,
}

impl std::fmt::Display for Singular {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the dynamic stiffness K − ω²M + iωC is singular at {} Hz",
            self.frequency_hz
        )
    }
}

impl From<Singular> for EvalError {
    fn from(s: Singular) -> Self {
        EvalError(s.to_string())
    }
}

/// The error of a [`Backend::prepare`] given a parameter set that is not its model's.
fn another_models_set(at: &ParameterSet) -> EvalError {
    EvalError(format!(
        "the parameter set ({} parameters: {}…) is not this model's",
        at.names().len(),
        at.names().first().map_or("", String::as_str)
    ))
}

/// Contact phasor sets on a frequency grid: `at(set, i)` is the input vector `u` of set `set`
/// at frequency `i`. A set is a speed (delayed contacts) or any fixed vector (one contact
/// alone).
///
/// The table is stored once, in the layout the four-lane kernels read
/// ([`PhasorTable::lanes_block`]): blocks of [`MAX_LANES`] frequencies, one [`C64x4`] per
/// contact. A scalar backend gathers its one frequency from it ([`PhasorTable::at`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PhasorTable {
    contacts: usize,
    points: usize,
    sets: usize,
    /// `lanes[(set · blocks + b) · contacts + j]`: lane `l` is frequency `4b + l`; a partial
    /// last block repeats its last frequency.
    lanes: Vec<C64x4>,
}

impl PhasorTable {
    /// No sets yet, for `points` frequencies and `contacts` contacts (add sets with
    /// [`PhasorTable::push_delayed`] and [`PhasorTable::push_single`]).
    pub fn empty(points: usize, contacts: usize) -> Self {
        PhasorTable {
            contacts,
            points,
            sets: 0,
            lanes: Vec::new(),
        }
    }

    fn blocks(&self) -> usize {
        self.points.div_ceil(MAX_LANES)
    }

    /// Appends a set whose phasor at frequency `i` and contact `j` is `phasor(i, j)`.
    fn push_with(&mut self, phasor: impl Fn(usize, usize) -> Complex<f64>) -> usize {
        let (blocks, r, last) = (self.blocks(), self.contacts, self.points.saturating_sub(1));
        self.lanes.reserve(blocks * r);
        for b in 0..blocks {
            for j in 0..r {
                self.lanes.push(C64x4::from_lanes(core::array::from_fn(|l| {
                    phasor((b * MAX_LANES + l).min(last), j)
                })));
            }
        }
        self.sets += 1;
        self.sets - 1
    }

    /// One set per speed: `u_j = e^{−iω_i d_j / V}` for contacts `offsets` (m behind the front
    /// one) at `speeds_mps`.
    pub fn delayed(frequencies: &[f64], speeds_mps: &[f64], offsets: &[f64]) -> Self {
        let mut t = PhasorTable::empty(frequencies.len(), offsets.len());
        t.reserve_sets(speeds_mps.len());
        for &v in speeds_mps {
            t.push_delayed(frequencies, v, offsets);
        }
        t
    }

    /// Room for `additional` more sets without moving the table.
    pub fn reserve_sets(&mut self, additional: usize) {
        self.lanes.reserve(additional * self.blocks() * self.contacts);
    }

    /// Appends the set of one speed (see [`PhasorTable::delayed`]) on `frequencies` (as many as
    /// the table's points); returns its index.
    pub fn push_delayed(&mut self, frequencies: &[f64], speed_mps: f64, offsets: &[f64]) -> usize {
        debug_assert_eq!((frequencies.len(), offsets.len()), (self.points, self.contacts));
        self.push_with(|i, j| contact_phasor(2.0 * PI * frequencies[i], offsets[j], speed_mps))
    }

    /// Appends the set of one speed with each contact's phasor multiplied by `signs[j]` (a
    /// two-track road's anti-phase part: `+1` on the left track, `−1` on the right); returns
    /// its index.
    pub fn push_delayed_signed(
        &mut self,
        frequencies: &[f64],
        speed_mps: f64,
        offsets: &[f64],
        signs: &[f64],
    ) -> usize {
        debug_assert_eq!(
            (frequencies.len(), offsets.len(), signs.len()),
            (self.points, self.contacts, self.contacts)
        );
        self.push_with(|i, j| signs[j] * contact_phasor(2.0 * PI * frequencies[i], offsets[j], speed_mps))
    }

    /// Appends a set in which only `contact` moves (unit amplitude, no delay); returns its
    /// index.
    pub fn push_single(&mut self, contact: usize) -> usize {
        self.push_with(|_, j| Complex::new(if j == contact { 1.0 } else { 0.0 }, 0.0))
    }

    /// Number of sets.
    pub fn sets(&self) -> usize {
        self.sets
    }

    /// Contacts per set.
    pub fn contacts(&self) -> usize {
        self.contacts
    }

    /// The input vector of `set` at frequency `i`, contact by contact.
    pub fn at(&self, set: usize, i: usize) -> impl ExactSizeIterator<Item = Complex<f64>> + '_ {
        let at = (set * self.blocks() + i / MAX_LANES) * self.contacts;
        self.lanes[at..at + self.contacts]
            .iter()
            .map(move |z| z.lane(i % MAX_LANES))
    }

    /// The input vectors of `set` at the [`MAX_LANES`] frequencies from `i` (a multiple of
    /// [`MAX_LANES`]), one [`C64x4`] per contact, as [`Backend::respond_lanes`] takes them.
    pub fn lanes_block(&self, set: usize, i: usize) -> &[C64x4] {
        let at = (set * self.blocks() + i / MAX_LANES) * self.contacts;
        &self.lanes[at..at + self.contacts]
    }
}

/// The evaluation loop: for every frequency, one factorisation; for every phasor set in
/// `sets`, one solve; `visit(k, i, h)` receives the tracked outputs' transfer values `h` of
/// `sets[k]` at frequency `i`. `responses` is the caller's scratch, one slot per tracked
/// output. The backend must be prepared. A solution that is not finite is [`Singular`].
///
/// A backend with several lanes ([`Backend::lanes`]) is factored and solved for that many
/// consecutive frequencies at once; the visits then come a block of frequencies at a time
/// (per block: per set, per frequency), so a visitor must not assume the scalar order beyond
/// "every `(k, i)` exactly once". [`frequency_blocks`] is the same loop with one visit per
/// block.
pub fn frequency_loop<B: Backend>(
    backend: &mut B,
    frequencies: &[f64],
    phasors: &PhasorTable,
    sets: &[usize],
    responses: &mut [Complex<f64>],
    mut visit: impl FnMut(usize, usize, &[Complex<f64>]),
) -> Result<(), Singular> {
    let t = responses.len().max(1);
    frequency_blocks(backend, frequencies, phasors, sets, responses, |k, start, h| {
        for (l, h) in h.chunks_exact(t).enumerate() {
            visit(k, start + l, h);
        }
    })
}

/// [`frequency_loop`] with one visit per block of consecutive frequencies: `visit(k, i, h)`
/// receives, for `sets[k]`, the tracked outputs' values at frequencies `i, i + 1, …` as
/// consecutive groups of `responses.len()` values (one group per frequency of the block; one
/// frequency on a scalar backend). For visitors whose per-frequency work is small, so that the
/// call is amortised over the block.
pub fn frequency_blocks<B: Backend>(
    backend: &mut B,
    frequencies: &[f64],
    phasors: &PhasorTable,
    sets: &[usize],
    responses: &mut [Complex<f64>],
    mut visit: impl FnMut(usize, usize, &[Complex<f64>]),
) -> Result<(), Singular> {
    let lanes = if backend.lanes() > 1 { MAX_LANES } else { 1 };
    if lanes == 1 {
        return frequency_loop_with(backend, frequencies, phasors, sets, responses, |_, k, i, h| {
            visit(k, i, h)
        });
    }
    let t = responses.len();
    let mut omegas = [0.0; MAX_LANES];
    for start in (0..frequencies.len()).step_by(lanes) {
        let block = &frequencies[start..(start + lanes).min(frequencies.len())];
        let omegas = &mut omegas[..block.len()];
        for (w, &f) in omegas.iter_mut().zip(block) {
            *w = 2.0 * PI * f;
        }
        if !backend.factor_lanes(omegas) {
            // Which one: the scalar factorisation names the frequency.
            let at = block
                .iter()
                .find(|&&f| !backend.factor(2.0 * PI * f))
                .unwrap_or(&block[0]);
            return Err(Singular { frequency_hz: *at });
        }
        for (k, &s) in sets.iter().enumerate() {
            let h = backend.respond_lanes(omegas, phasors.lanes_block(s, start));
            let Some(h) = h.get(..block.len() * t) else {
                return Err(Singular {
                    frequency_hz: block[0],
                });
            };
            if !all_finite(h) {
                let l = h.chunks_exact(t.max(1)).position(|h| !all_finite(h)).unwrap_or(0);
                return Err(Singular {
                    frequency_hz: block[l],
                });
            }
            visit(k, start, h);
        }
    }
    Ok(())
}

/// Whether every value is finite, without a branch per value (the non-short-circuiting `|`
/// of each value's test, which the compiler vectorises).
#[inline]
fn all_finite(h: &[Complex<f64>]) -> bool {
    let mut bad = false;
    for y in h {
        bad |= !y.re.is_finite() | !y.im.is_finite();
    }
    !bad
}

/// [`frequency_loop`] whose visitor also gets the backend, factored at frequency `i` and just
/// solved for `sets[k]`: what a derivative needs (the full solution, more solves with the
/// same factor — [`Interpreted::solution`], [`Interpreted::solve_factored`]). It is always
/// scalar (one frequency at a time), whatever [`Backend::lanes`] says.
pub fn frequency_loop_with<B: Backend>(
    backend: &mut B,
    frequencies: &[f64],
    phasors: &PhasorTable,
    sets: &[usize],
    responses: &mut [Complex<f64>],
    mut visit: impl FnMut(&mut B, usize, usize, &[Complex<f64>]),
) -> Result<(), Singular> {
    let mut u = Vec::with_capacity(phasors.contacts());
    for (i, &f) in frequencies.iter().enumerate() {
        let omega = 2.0 * PI * f;
        if !backend.factor(omega) {
            return Err(Singular { frequency_hz: f });
        }
        for (k, &s) in sets.iter().enumerate() {
            u.clear();
            u.extend(phasors.at(s, i));
            backend.respond(omega, &u, responses);
            if !all_finite(responses) {
                return Err(Singular { frequency_hz: f });
            }
            visit(backend, k, i, responses);
        }
    }
    Ok(())
}

/// A compile-time generated model (`ridegen::model!`): fixed-size, allocation-free solves with
/// the generated structure-specialised factorisation.
///
/// It has four lanes ([`Backend::lanes`]): [`frequency_loop`] hands it four frequencies at a
/// time, which it solves with the model's four-lane methods ([`Model::factor_dynamic_x4`] and
/// the rest: one frequency per lane, in AVX2 where the CPU has it, see
/// [`ridegen_runtime::lanes`]). Each lane equals the scalar path's result at its frequency to
/// the last bit; a partial last block repeats its last frequency in the unused lanes.
pub struct Generated<T: Model<N, R, O>, const N: usize, const R: usize, const O: usize> {
    set: fn(&mut T::Params, &str, f64) -> bool,
    matrices: ridegen_runtime::Matrices<N, R>,
    maps: ridegen_runtime::OutputMaps<N, R, O>,
    gravity: SVector<f64, N>,
    factor: DynamicFactor<N>,
    /// The four-lane factor (boxed: 64 N² bytes).
    factor_x4: Box<DynamicFactorX4<N>>,
    isa: Isa,
    /// 4, or 1 after [`Generated::scalar`].
    lanes: usize,
    needed: [bool; N],
    tracked: Vec<usize>,
    /// [`Backend::respond_lanes`]' answer and its lanes' outputs.
    out: Vec<Complex<f64>>,
    out_x4: Vec<C64x4>,
}

impl<T: Model<N, R, O>, const N: usize, const R: usize, const O: usize> Clone for Generated<T, N, R, O> {
    fn clone(&self) -> Self {
        Generated {
            set: self.set,
            matrices: self.matrices,
            maps: self.maps,
            gravity: self.gravity,
            factor: self.factor,
            factor_x4: self.factor_x4.clone(),
            isa: self.isa,
            lanes: self.lanes,
            needed: self.needed,
            tracked: self.tracked.clone(),
            out: self.out.clone(),
            out_x4: self.out_x4.clone(),
        }
    }
}

impl<T: Model<N, R, O>, const N: usize, const R: usize, const O: usize> Generated<T, N, R, O> {
    /// A backend for `T`; `set` is its parameter setter by name (`|p, n, v| p.set(n, v).is_ok()`).
    pub fn new(set: fn(&mut T::Params, &str, f64) -> bool) -> Self {
        let p = T::Params::default();
        Generated {
            set,
            matrices: T::matrices(&p),
            maps: T::output_maps(&p),
            gravity: T::gravity_force(&p),
            factor: DynamicFactor::new(),
            factor_x4: Box::new(DynamicFactorX4::new()),
            isa: Isa::detect(),
            lanes: LANES,
            needed: [true; N],
            tracked: Vec::new(),
            out: Vec::new(),
            out_x4: Vec::new(),
        }
    }

    /// The same backend with its four-lane kernels run for `isa` (by default the best the CPU
    /// has, [`Isa::detect`]); [`Isa::Baseline`] runs the plain build, the fallback on CPUs
    /// without AVX2.
    pub fn with_isa(mut self, isa: Isa) -> Self {
        self.isa = isa;
        self
    }

    /// The same backend with one lane: every frequency through the scalar `factor` and
    /// `respond` (the generated solver before SIMD across frequencies; the benchmarks'
    /// baseline).
    pub fn scalar(mut self) -> Self {
        self.lanes = 1;
        self
    }

    /// The instruction set the four-lane kernels request.
    pub fn isa(&self) -> Isa {
        self.isa
    }

    /// `omegas` (1 ..= 4 of them) as four lanes, the last repeated; `None` if there are none
    /// or too many.
    fn lanes_of(omegas: &[f64]) -> Option<F64x4> {
        let last = *omegas.last()?;
        if omegas.len() > LANES {
            return None;
        }
        Some(F64x4(core::array::from_fn(|l| {
            omegas.get(l).copied().unwrap_or(last)
        })))
    }
}

impl<T: Model<N, R, O>, const N: usize, const R: usize, const O: usize> Backend for Generated<T, N, R, O> {
    fn prepare(&mut self, at: &ParameterSet, tracked: &[usize]) -> Result<(), EvalError> {
        let mut p = T::Params::default();
        for (n, v) in at.names().iter().zip(at.values()) {
            if !(self.set)(&mut p, n, *v) {
                return Err(another_models_set(at));
            }
        }
        if let Some(&o) = tracked.iter().find(|&&o| o >= O) {
            return Err(EvalError(format!(
                "output index {o} is out of range (the model has {O})"
            )));
        }
        self.matrices = T::matrices(&p);
        self.maps = T::output_maps(&p);
        self.gravity = T::gravity_force(&p);
        self.tracked.clear();
        self.tracked.extend_from_slice(tracked);
        self.out.clear();
        self.out.resize(LANES * tracked.len(), Complex::new(0.0, 0.0));
        self.out_x4.clear();
        self.out_x4.resize(tracked.len(), C64x4::ZERO);
        self.needed = [false; N];
        for &o in tracked {
            for i in 0..N {
                self.needed[i] |= self.maps.displacement[(o, i)] != 0.0
                    || self.maps.velocity[(o, i)] != 0.0
                    || self.maps.acceleration[(o, i)] != 0.0;
            }
        }
        Ok(())
    }

    fn static_values(&mut self, outputs: &[usize], out: &mut [f64]) -> Result<(), EvalError> {
        let factor = T::factor_symmetric(&self.matrices.stiffness)
            .ok_or_else(|| EvalError("no static equilibrium: the stiffness matrix is singular".into()))?;
        let mut q = self.gravity;
        T::solve_symmetric(&factor, &mut q);
        for (o, v) in outputs.iter().zip(out.iter_mut()) {
            *v = (0..N).map(|i| self.maps.displacement[(*o, i)] * q[i]).sum();
        }
        Ok(())
    }

    fn factor(&mut self, omega: f64) -> bool {
        T::factor_dynamic(&self.matrices, omega, &mut self.factor)
    }

    fn respond(&mut self, omega: f64, inputs: &[Complex<f64>], out: &mut [Complex<f64>]) {
        let u: [Complex<f64>; R] = core::array::from_fn(|j| inputs[j]);
        let mut x = T::input_rhs(&self.matrices, omega, &u);
        T::solve_factored(&self.factor, &mut x, &self.needed);
        for (slot, &o) in out.iter_mut().zip(&self.tracked) {
            *slot = T::output(&self.maps, o, omega, &x, &u);
        }
    }

    fn lanes(&self) -> usize {
        self.lanes
    }

    fn factor_lanes(&mut self, omegas: &[f64]) -> bool {
        match Self::lanes_of(omegas) {
            Some(w) => T::factor_dynamic_x4(&self.matrices, w, &mut self.factor_x4, self.isa),
            None => false,
        }
    }

    fn respond_lanes(&mut self, omegas: &[f64], inputs: &[C64x4]) -> &[Complex<f64>] {
        let Some(w) = Self::lanes_of(omegas) else {
            return &[];
        };
        let n = omegas.len();
        let Ok(u) = <[C64x4; R]>::try_from(inputs) else {
            return &[];
        };
        T::respond_x4(
            &self.matrices,
            &self.maps,
            &self.factor_x4,
            w,
            &u,
            &self.needed,
            &self.tracked,
            &mut self.out_x4,
            self.isa,
        );
        let t = self.tracked.len();
        let out = &mut self.out[..n * t];
        for (l, block) in out.chunks_exact_mut(t.max(1)).enumerate() {
            for (slot, y) in block.iter_mut().zip(&self.out_x4) {
                *slot = y.lane(l);
            }
        }
        out
    }
}

/// The interpreted model (any model file): the symbolic matrices evaluated at each parameter
/// set, a dense complex LU per frequency. The reference the other backends are tested against.
#[derive(Clone)]
pub struct Interpreted<'d> {
    derivation: &'d Derivation,
    model: Option<InterpretedModel<'d>>,
    lu: Option<nalgebra::LU<Complex<f64>, nalgebra::Dyn, nalgebra::Dyn>>,
    tracked: Vec<usize>,
    /// The full solution of the last [`Backend::respond`].
    x: DVector<Complex<f64>>,
}

impl<'d> Interpreted<'d> {
    /// A backend over a derivation.
    pub fn new(derivation: &'d Derivation) -> Self {
        Interpreted {
            derivation,
            model: None,
            lu: None,
            tracked: Vec::new(),
            x: DVector::zeros(0),
        }
    }
}

impl<'d> Interpreted<'d> {
    /// A backend already prepared at an evaluated model, tracking `tracked`.
    pub fn prepared(model: &InterpretedModel<'d>, tracked: &[usize]) -> Result<Self, EvalError> {
        let outputs = model.numeric.outputs.len();
        if let Some(&o) = tracked.iter().find(|&&o| o >= outputs) {
            return Err(EvalError(format!(
                "output index {o} is out of range (the model has {outputs})"
            )));
        }
        Ok(Interpreted {
            derivation: model.derivation,
            model: Some(model.clone()),
            lu: None,
            tracked: tracked.to_vec(),
            x: DVector::zeros(0),
        })
    }
}

impl<'d> Interpreted<'d> {
    /// The evaluated model of the last [`Backend::prepare`].
    pub fn model(&self) -> Option<&InterpretedModel<'d>> {
        self.model.as_ref()
    }

    /// Every coordinate of the last [`Backend::respond`]'s solution `X`.
    pub fn solution(&self) -> &DVector<Complex<f64>> {
        &self.x
    }

    /// Solves `A(ω) x = b` with the factor of the last [`Backend::factor`]; `None` if there is
    /// none or it is singular.
    pub fn solve_factored(&self, b: &DVector<Complex<f64>>) -> Option<DVector<Complex<f64>>> {
        self.lu.as_ref()?.solve(b)
    }
}

impl Backend for Interpreted<'_> {
    fn prepare(&mut self, at: &ParameterSet, tracked: &[usize]) -> Result<(), EvalError> {
        let ours = &self.derivation.model.parameters;
        if at.names().len() != ours.len() || at.names().iter().zip(ours).any(|(n, p)| *n != p.name) {
            return Err(another_models_set(at));
        }
        let outputs = self.derivation.outputs.len();
        if let Some(&o) = tracked.iter().find(|&&o| o >= outputs) {
            return Err(EvalError(format!(
                "output index {o} is out of range (the model has {outputs})"
            )));
        }
        self.model = Some(InterpretedModel::new(self.derivation, at).map_err(|e| EvalError(e.to_string()))?);
        self.tracked = tracked.to_vec();
        Ok(())
    }

    fn static_values(&mut self, outputs: &[usize], out: &mut [f64]) -> Result<(), EvalError> {
        let m = self
            .model
            .as_ref()
            .ok_or_else(|| EvalError("not prepared".into()))?;
        let f = DVector::from_column_slice(&m.numeric.gravity_force);
        let q = statics::static_deflection(&m.stiffness, &f)
            .map_err(|e| EvalError(format!("static equilibrium: {e}")))?;
        for (o, v) in outputs.iter().zip(out.iter_mut()) {
            *v = m.numeric.outputs[*o]
                .displacement
                .iter()
                .zip(q.iter())
                .map(|(a, b)| a * b)
                .sum();
        }
        Ok(())
    }

    fn factor(&mut self, omega: f64) -> bool {
        let Some(m) = &self.model else {
            return false;
        };
        let n = m.mass.nrows();
        let a = DMatrix::from_fn(n, n, |i, j| {
            Complex::new(
                m.stiffness[(i, j)] - omega * omega * m.mass[(i, j)],
                omega * m.damping[(i, j)],
            )
        });
        let lu = a.lu();
        let ok = lu.is_invertible();
        self.lu = Some(lu);
        ok
    }

    fn respond(&mut self, omega: f64, inputs: &[Complex<f64>], out: &mut [Complex<f64>]) {
        let (Some(m), Some(lu)) = (&self.model, &self.lu) else {
            out.fill(Complex::new(f64::NAN, 0.0));
            return;
        };
        let n = m.mass.nrows();
        let b = DVector::from_fn(n, |i, _| {
            inputs
                .iter()
                .enumerate()
                .map(|(j, u)| Complex::new(m.input_stiffness[(i, j)], omega * m.input_damping[(i, j)]) * u)
                .sum::<Complex<f64>>()
        });
        let Some(x) = lu.solve(&b) else {
            out.fill(Complex::new(f64::NAN, 0.0));
            return;
        };
        self.x = x;
        let x = &self.x;
        for (slot, &o) in out.iter_mut().zip(&self.tracked) {
            let row = &m.numeric.outputs[o];
            let mut y = Complex::new(0.0, 0.0);
            for i in 0..n {
                y += Complex::new(
                    row.displacement[i] - omega * omega * row.acceleration[i],
                    omega * row.velocity[i],
                ) * x[i];
            }
            for (j, u) in inputs.iter().enumerate() {
                y += Complex::new(row.road[j], omega * row.road_rate[j]) * u;
            }
            *slot = y;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ridegen_model_spec::derive::derive;
    use ridegen_model_spec::spec::load_file;

    /// A backend of `lanes` lanes made of one scalar backend per lane: what the block loop
    /// must reduce to.
    #[derive(Clone)]
    struct Laned<B: Backend> {
        lanes: Vec<B>,
        out: Vec<Complex<f64>>,
        tracked: usize,
    }

    impl<B: Backend> Backend for Laned<B> {
        fn prepare(&mut self, at: &ParameterSet, tracked: &[usize]) -> Result<(), EvalError> {
            self.tracked = tracked.len();
            self.lanes.iter_mut().try_for_each(|b| b.prepare(at, tracked))
        }
        fn static_values(&mut self, outputs: &[usize], out: &mut [f64]) -> Result<(), EvalError> {
            self.lanes[0].static_values(outputs, out)
        }
        fn factor(&mut self, omega: f64) -> bool {
            self.lanes[0].factor(omega)
        }
        fn respond(&mut self, omega: f64, inputs: &[Complex<f64>], out: &mut [Complex<f64>]) {
            self.lanes[0].respond(omega, inputs, out)
        }
        fn lanes(&self) -> usize {
            self.lanes.len()
        }
        fn factor_lanes(&mut self, omegas: &[f64]) -> bool {
            omegas.iter().zip(&mut self.lanes).all(|(&w, b)| b.factor(w))
        }
        fn respond_lanes(&mut self, omegas: &[f64], inputs: &[C64x4]) -> &[Complex<f64>] {
            let t = self.tracked;
            self.out.resize(omegas.len() * t, Complex::new(0.0, 0.0));
            for (l, (&w, b)) in omegas.iter().zip(&mut self.lanes).enumerate() {
                let u: Vec<Complex<f64>> = inputs.iter().map(|z| z.lane(l)).collect();
                b.respond(w, &u, &mut self.out[l * t..(l + 1) * t]);
            }
            &self.out
        }
    }

    #[test]
    fn a_value_that_is_not_finite_is_seen_wherever_it_is() {
        let ok = vec![Complex::new(1e300, -1e300); 7];
        assert!(
            all_finite(&ok),
            "large but finite (the sum of 0·x cannot overflow)"
        );
        assert!(all_finite(&[]));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for at in 0..7 {
                for part in 0..2 {
                    let mut h = ok.clone();
                    if part == 0 {
                        h[at].re = bad;
                    } else {
                        h[at].im = bad;
                    }
                    assert!(!all_finite(&h), "{bad} at {at}.{part}");
                }
            }
        }
    }

    #[test]
    fn the_block_loop_visits_every_frequency_and_set_once_with_the_scalar_values() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../models/tractor_semitrailer.yaml");
        let d = derive(&load_file(std::path::Path::new(path)).expect("loads")).expect("derives");
        let tracked = [0, 2, 5];
        let mut scalar = Interpreted::new(&d);
        let defaults = d.model.default_parameters();
        scalar.prepare(&defaults, &tracked).expect("prepares");
        // 11 frequencies: two full blocks of 4 and a partial one of 3.
        let frequencies: Vec<f64> = (0..11).map(|i| 0.7 + 1.9 * i as f64).collect();
        let offsets: Vec<f64> = (0..d.inputs.len()).map(|j| 1.3 * j as f64).collect();
        let phasors = PhasorTable::delayed(&frequencies, &[11.0, 17.0], &offsets);
        let sets = [1, 0];
        let mut responses = vec![Complex::new(0.0, 0.0); tracked.len()];
        let mut expected = vec![None; sets.len() * frequencies.len()];
        frequency_loop(
            &mut scalar,
            &frequencies,
            &phasors,
            &sets,
            &mut responses,
            |k, i, h| {
                expected[k * frequencies.len() + i] = Some(h.to_vec());
            },
        )
        .expect("solves");
        let mut laned = Laned {
            lanes: vec![Interpreted::new(&d); MAX_LANES],
            out: Vec::new(),
            tracked: 0,
        };
        laned.prepare(&defaults, &tracked).expect("prepares");
        let mut seen = vec![0; expected.len()];
        frequency_loop(
            &mut laned,
            &frequencies,
            &phasors,
            &sets,
            &mut responses,
            |k, i, h| {
                let at = k * frequencies.len() + i;
                seen[at] += 1;
                assert_eq!(Some(h), expected[at].as_deref(), "set {k}, frequency {i}");
            },
        )
        .expect("solves");
        assert!(seen.iter().all(|&n| n == 1), "visits: {seen:?}");
    }
}
