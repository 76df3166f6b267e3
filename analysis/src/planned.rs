//! The planned path: any model file, at run time, executed with the plan the code generator
//! would compile for it.
//!
//! `ridegen::model!` turns a [`Derivation`] into straight-line Rust: matrix builders with
//! common subexpressions hoisted (`codegen/src/emit.rs`) and a structure-specialised complex
//! `L D Lᵀ` of the dynamic stiffness (`codegen/src/solver.rs`). [`PlannedModel::new`] builds
//! the same thing as data when the model is loaded:
//!
//! - one [`Tape`] evaluates every number the solvers read — M, C, K on the factor's slots,
//!   the structural non-zeros of Kq and Cq, of the output maps (q, q̇, q̈, r, ṙ rows) and the
//!   gravity force — from the parameters in the model's [`ParameterSet`] order. The lowering
//!   records the generator's arithmetic: per matrix, a denominator polynomial once, a monomial
//!   used by more than one entry once (`c·(a·b)`), otherwise inline (`(c·a)·b`), rational
//!   coefficients as `numerator / denominator` each converted to f64 (as `rational_literal`),
//!   polynomials summed term by term in canonical order, `num / (d₀·d₀·d₁)`. So the tape's
//!   values are the generated code's, bit for bit. Derived parameters (`expr:`) were
//!   substituted by the derivation, so the expressions name declared parameters only;
//! - a [`SparseLdl`] runs the elimination order and fill of
//!   [`elimination_plan`], the one the
//!   generated solver unrolls, from index schedules;
//! - the right-hand side `(Kq + iωCq) u` and the outputs
//!   `y = (Oq − ω²Oa + iωOv) x + (Or + iωOrv) u` are term lists over the structural non-zeros;
//!   per ω each term's coefficient `q − ω²a + iωv` is formed once and shared by every phasor
//!   set solved at that ω.
//!
//! [`Planned`] is the [`Backend`] over it: `prepare` evaluates the tape (and the gate of the
//! back-substitution: only the coordinates the tracked outputs read are finished), `factor`
//! factors once per ω, `respond` solves once per phasor set. Nothing allocates after the
//! first `prepare`.
//!
//! # Four frequencies at once
//!
//! A schedule step (load three indices, one complex operation) costs more in the indices than
//! in the arithmetic. [`Planned`] therefore has four lanes ([`Backend::lanes`]): it runs each
//! step of the factorisation, the substitution and the term lists on four frequencies at once
//! ([`ridegen_runtime::lanes`], structure of arrays), compiled for AVX2 where the CPU has it
//! (detected at run time, [`lanes::run`]) and for the baseline otherwise. Each lane's
//! arithmetic is the scalar path's, in its order, so the results are the scalar
//! `factor`/`respond`'s bit for bit.
//! [`Planned::scalar`] turns the lanes off (the reference, and the benchmarks' baseline).

use rustc_hash::FxHashMap as HashMap;
use std::fmt;
use std::sync::Arc;

use nalgebra::{Complex, DMatrix, DVector};
use num_traits::{One, Signed, ToPrimitive};
use ridegen_model_spec::derive::Derivation;
use ridegen_model_spec::derive::structure::elimination_plan;
use ridegen_model_spec::spec::ParameterSet;
use ridegen_model_spec::symbolic::{Expr, Poly, Rational, Symbol};
use ridegen_runtime::lanes::{self, C64x4, F64x4, Isa, Kernel};
use ridegen_runtime::sparse::{ComplexFactor, ComplexFactorX4, Gate, RealFactor, SparseLdl};
use ridegen_runtime::tape::{Reg, Tape, TapeBuilder};

use crate::engine::{Backend, EvalError};

type C64 = Complex<f64>;

/// Why a derivation could not be planned.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlanError(pub String);

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for PlanError {}

/// Absent index in a term.
const NONE: u32 = u32::MAX;

/// One term of the right-hand side or of an output: `coefficient · z` with `z` a coordinate of
/// x (or an input), the coefficient `re + iω·im` read from the tape's values. `re` is `q − ω²a`
/// (outputs: `q`, `a` either absent) or `k` (right-hand side: `a` absent).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Term {
    /// Row of b (right-hand side) or coordinate / input index (outputs).
    at: u32,
    /// Input index (right-hand side) or whether `at` is an input (outputs: 1).
    from: u32,
    q: u32,
    a: u32,
    v: u32,
}

/// Where each block of results lies in the tape's output.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Layout {
    slots: usize,
    /// Kq, Cq packed: `(i, j)` per value, row-major.
    kq: Vec<(usize, usize)>,
    cq: Vec<(usize, usize)>,
    kq_at: usize,
    cq_at: usize,
    /// Output maps packed, per kind (q, q̇, q̈, r, ṙ): `(output, column)` and the offset.
    maps: [(Vec<(usize, usize)>, usize); 5],
    gravity_at: usize,
    total: usize,
}

/// A derivation lowered to a tape, an elimination schedule and term lists; see the
/// [module docs](self).
#[derive(Debug, Clone)]
pub struct PlannedModel {
    n: usize,
    r: usize,
    o: usize,
    defaults: ParameterSet,
    tape: Tape,
    layout: Layout,
    ldl: SparseLdl,
    rhs: Vec<Term>,
    /// `outputs[out_ptr[o]..out_ptr[o + 1]]`: output o's terms.
    out_ptr: Vec<usize>,
    outputs: Vec<Term>,
}

/// The generator's per-function sharing (`codegen/src/emit.rs`'s `Scope`), recording into a
/// shared tape builder.
struct Scope<'a> {
    b: &'a mut TapeBuilder,
    index: &'a HashMap<String, usize>,
    mono_uses: HashMap<Vec<(Symbol, u32)>, usize>,
    monos: HashMap<Vec<(Symbol, u32)>, Reg>,
    dens: HashMap<Poly, Reg>,
    entries: HashMap<Expr, Reg>,
}

fn degree(mono: &[(Symbol, u32)]) -> u32 {
    mono.iter().map(|(_, e)| e).sum()
}

/// An exact rational as the generator writes it: numerator and denominator magnitudes each to
/// f64, divided, then the sign.
pub fn rational_value(r: &Rational) -> f64 {
    fn magnitude(i: &impl ToPrimitive) -> f64 {
        i.to_f64().unwrap_or(f64::NAN).abs()
    }
    let n = magnitude(r.numer());
    let body = if r.denom().is_one() {
        n
    } else {
        n / magnitude(r.denom())
    };
    if r.numer().is_negative() { -body } else { body }
}

impl<'a> Scope<'a> {
    fn new(b: &'a mut TapeBuilder, index: &'a HashMap<String, usize>, entries: &[Expr]) -> Scope<'a> {
        let mut mono_uses: HashMap<Vec<(Symbol, u32)>, usize> = HashMap::default();
        for e in entries.iter().filter(|e| !e.is_zero()) {
            let polys = std::iter::once(e.numerator()).chain(e.denominator_factors().iter().map(|(d, _)| d));
            for p in polys {
                for (mono, _) in p.terms() {
                    if degree(mono) >= 2 {
                        *mono_uses.entry(mono.to_vec()).or_default() += 1;
                    }
                }
            }
        }
        Scope {
            b,
            index,
            mono_uses,
            monos: HashMap::default(),
            dens: HashMap::default(),
            entries: HashMap::default(),
        }
    }

    fn param(&mut self, s: &Symbol) -> Result<Reg, PlanError> {
        self.index.get(s.name()).map(|&i| self.b.param(i)).ok_or_else(|| {
            PlanError(format!(
                "the derivation names '{}', which is not a parameter",
                s.name()
            ))
        })
    }

    /// `coef · Π factors`: `(coef · a) · b` inline, `coef · t` for a shared monomial `t`.
    fn monomial(&mut self, mono: &[(Symbol, u32)], coef: Option<Reg>) -> Result<Reg, PlanError> {
        let shared = degree(mono) >= 2 && self.mono_uses.get(mono).copied().unwrap_or(0) >= 2;
        if shared {
            let t = match self.monos.get(mono) {
                Some(&t) => t,
                None => {
                    let t = self.product(mono, None)?;
                    self.monos.insert(mono.to_vec(), t);
                    t
                }
            };
            return Ok(match coef {
                Some(c) => self.b.mul(c, t),
                None => t,
            });
        }
        self.product(mono, coef)
    }

    fn product(&mut self, mono: &[(Symbol, u32)], start: Option<Reg>) -> Result<Reg, PlanError> {
        let mut acc = start;
        for (s, e) in mono {
            let p = self.param(s)?;
            for _ in 0..*e {
                acc = Some(match acc {
                    None => p,
                    Some(a) => self.b.mul(a, p),
                });
            }
        }
        Ok(acc.unwrap_or_else(|| self.b.constant(1.0)))
    }

    fn poly(&mut self, p: &Poly) -> Result<Reg, PlanError> {
        let mut out: Option<Reg> = None;
        for (mono, coef) in p.terms() {
            let magnitude = coef.abs();
            let term = if mono.is_empty() {
                self.b.constant(rational_value(&magnitude))
            } else if magnitude.is_one() {
                self.monomial(mono, None)?
            } else {
                let c = self.b.constant(rational_value(&magnitude));
                self.monomial(mono, Some(c))?
            };
            out = Some(match (out, coef.is_negative()) {
                (None, false) => term,
                (None, true) => self.b.neg(term),
                (Some(o), false) => self.b.add(o, term),
                (Some(o), true) => self.b.sub(o, term),
            });
        }
        Ok(out.unwrap_or_else(|| self.b.constant(0.0)))
    }

    fn expr(&mut self, e: &Expr) -> Result<Reg, PlanError> {
        if e.is_zero() {
            return Ok(self.b.constant(0.0));
        }
        if let Some(c) = e.as_rational() {
            return Ok(self.b.constant(rational_value(&c)));
        }
        if let Some(&r) = self.entries.get(e) {
            return Ok(r);
        }
        let num = self.poly(e.numerator())?;
        let mut den: Option<Reg> = None;
        for (d, pow) in e.denominator_factors() {
            let id = match self.dens.get(d) {
                Some(&id) => id,
                None => {
                    let id = self.poly(d)?;
                    self.dens.insert(d.clone(), id);
                    id
                }
            };
            for _ in 0..*pow {
                den = Some(match den {
                    None => id,
                    Some(acc) => self.b.mul(acc, id),
                });
            }
        }
        let value = match den {
            None => num,
            Some(d) => self.b.div(num, d),
        };
        self.entries.insert(e.clone(), value);
        Ok(value)
    }

    /// Every entry of a matrix, row-major (zeros as the constant 0).
    fn matrix(&mut self, entries: &[Expr]) -> Result<Vec<Reg>, PlanError> {
        entries.iter().map(|e| self.expr(e)).collect()
    }
}

/// The generator's lowering of one matrix function: its own sharing scope.
fn lower(
    b: &mut TapeBuilder,
    index: &HashMap<String, usize>,
    entries: &[Expr],
) -> Result<Vec<Reg>, PlanError> {
    Scope::new(b, index, entries).matrix(entries)
}

/// Output-map kinds in tape order.
const MAP_KINDS: [&str; 5] = [
    "output displacement map",
    "output velocity map",
    "output acceleration map",
    "output road map",
    "output road-rate map",
];

/// A model's matrices as the tape evaluates them (dense, for inspection and tests).
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedMatrices {
    /// M.
    pub mass: DMatrix<f64>,
    /// C.
    pub damping: DMatrix<f64>,
    /// K.
    pub stiffness: DMatrix<f64>,
    /// Kq (N×R).
    pub input_stiffness: DMatrix<f64>,
    /// Cq (N×R).
    pub input_damping: DMatrix<f64>,
    /// Output coefficients of q, q̇, q̈ (O×N) and of r, ṙ (O×R), in that order.
    pub output_maps: [DMatrix<f64>; 5],
    /// Generalised gravity force.
    pub gravity: DVector<f64>,
}

impl PlannedModel {
    /// Lowers a derivation: the tape, the elimination schedules and the term lists.
    pub fn new(d: &Derivation) -> Result<PlannedModel, PlanError> {
        let (n, r, o) = (d.coordinates.len(), d.inputs.len(), d.outputs.len());
        let defaults = d.model.default_parameters();
        let index: HashMap<String, usize> = defaults
            .names()
            .iter()
            .enumerate()
            .map(|(i, name)| (name.clone(), i))
            .collect();
        let plan = elimination_plan(d);
        let pattern: Vec<(usize, usize)> = plan
            .mass
            .iter()
            .chain(&plan.damping)
            .chain(&plan.stiffness)
            .copied()
            .collect();
        let factor: Vec<(usize, usize)> = plan.factor.iter().copied().collect();
        let ldl = SparseLdl::new(n, &plan.order, &pattern, &factor).map_err(|e| PlanError(e.to_string()))?;
        let slots = ldl.slots();
        let mut b = TapeBuilder::new(defaults.names().len());
        let mut results = Vec::new();
        // M, C, K on the factor's slots: entry (i, j) with i eliminated after j, as the
        // generated factorisation reads it; fill and absent entries are 0.
        for (m, pat) in [
            (&d.mass, &plan.mass),
            (&d.damping, &plan.damping),
            (&d.stiffness, &plan.stiffness),
        ] {
            let regs = lower(&mut b, &index, &m.entries)?;
            for s in 0..slots {
                let (i, j) = ldl.slot_entry(s);
                results.push(if pat.contains(&(i.max(j), i.min(j))) {
                    regs[i * n + j]
                } else {
                    b.constant(0.0)
                });
            }
        }
        // Structural non-zeros of a row-major block, packed.
        let packed = |b: &mut TapeBuilder,
                      entries: &[Expr],
                      cols: usize,
                      results: &mut Vec<Reg>|
         -> Result<(Vec<(usize, usize)>, usize), PlanError> {
            let regs = lower(b, &index, entries)?;
            let at = results.len();
            let mut list = Vec::new();
            for (k, e) in entries.iter().enumerate() {
                if !e.is_zero() {
                    list.push((k / cols, k % cols));
                    results.push(regs[k]);
                }
            }
            Ok((list, at))
        };
        let (kq, kq_at) = packed(&mut b, &d.input_stiffness.entries, r, &mut results)?;
        let (cq, cq_at) = packed(&mut b, &d.input_damping.entries, r, &mut results)?;
        type Pick = fn(&ridegen_model_spec::derive::OutputMap) -> &Vec<Expr>;
        let picks: [(Pick, usize); 5] = [
            (|m| &m.displacement, n),
            (|m| &m.velocity, n),
            (|m| &m.acceleration, n),
            (|m| &m.road, r),
            (|m| &m.road_rate, r),
        ];
        let mut maps: Vec<(Vec<(usize, usize)>, usize)> = Vec::new();
        for (pick, cols) in picks {
            let entries: Vec<Expr> = d.outputs.iter().flat_map(|m| pick(m).iter().cloned()).collect();
            maps.push(packed(&mut b, &entries, cols, &mut results)?);
        }
        let gravity_at = results.len();
        let g = lower(&mut b, &index, &d.gravity_force)?;
        results.extend(g);
        let total = results.len();
        let tape = b.finish(&results);
        let maps: [(Vec<(usize, usize)>, usize); 5] = maps
            .try_into()
            .map_err(|_| PlanError("five output maps".into()))?;

        // Value index of every packed entry.
        let at = |list: &[(usize, usize)], base: usize, cols: usize, rows: usize| -> Vec<u32> {
            let mut v = vec![NONE; rows * cols];
            for (k, &(i, j)) in list.iter().enumerate() {
                v[i * cols + j] = (base + k) as u32;
            }
            v
        };
        let (kq_i, cq_i) = (at(&kq, kq_at, r, n), at(&cq, cq_at, r, n));
        let mut rhs = Vec::new();
        for i in 0..n {
            for j in 0..r {
                let (q, v) = (kq_i[i * r + j], cq_i[i * r + j]);
                if q != NONE || v != NONE {
                    rhs.push(Term {
                        at: i as u32,
                        from: j as u32,
                        q,
                        a: NONE,
                        v,
                    });
                }
            }
        }
        let map_i: Vec<Vec<u32>> = maps
            .iter()
            .zip([n, n, n, r, r])
            .map(|((list, base), cols)| at(list, *base, cols, o))
            .collect();
        let mut outputs = Vec::new();
        let mut out_ptr = vec![0];
        for k in 0..o {
            for i in 0..n {
                let (q, v, a) = (map_i[0][k * n + i], map_i[1][k * n + i], map_i[2][k * n + i]);
                if q != NONE || v != NONE || a != NONE {
                    outputs.push(Term {
                        at: i as u32,
                        from: 0,
                        q,
                        a,
                        v,
                    });
                }
            }
            for j in 0..r {
                let (q, v) = (map_i[3][k * r + j], map_i[4][k * r + j]);
                if q != NONE || v != NONE {
                    outputs.push(Term {
                        at: j as u32,
                        from: 1,
                        q,
                        a: NONE,
                        v,
                    });
                }
            }
            out_ptr.push(outputs.len());
        }
        Ok(PlannedModel {
            n,
            r,
            o,
            defaults,
            tape,
            layout: Layout {
                slots,
                kq,
                cq,
                kq_at,
                cq_at,
                maps,
                gravity_at,
                total,
            },
            ldl,
            rhs,
            out_ptr,
            outputs,
        })
    }

    /// Degrees of freedom N.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// Road inputs R.
    pub fn inputs(&self) -> usize {
        self.r
    }

    /// Outputs O.
    pub fn outputs(&self) -> usize {
        self.o
    }

    /// The model's default parameters; the tape reads them in this order.
    pub fn defaults(&self) -> &ParameterSet {
        &self.defaults
    }

    /// The evaluation tape.
    pub fn tape(&self) -> &Tape {
        &self.tape
    }

    /// The elimination schedules.
    pub fn solver(&self) -> &SparseLdl {
        &self.ldl
    }

    /// The values at `params` (declared order), or which quantity is not finite.
    fn evaluate_into(
        &self,
        params: &[f64],
        regs: &mut [f64],
        values: &mut [f64],
    ) -> Result<(), &'static str> {
        self.tape.eval(params, regs, values);
        match values.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(k) => Err(self.quantity(k)),
        }
    }

    fn quantity(&self, k: usize) -> &'static str {
        let l = &self.layout;
        let ends = [
            (l.slots, "M"),
            (2 * l.slots, "C"),
            (3 * l.slots, "K"),
            (l.cq_at, "Kq"),
            (l.maps[0].1, "Cq"),
            (l.maps[1].1, MAP_KINDS[0]),
            (l.maps[2].1, MAP_KINDS[1]),
            (l.maps[3].1, MAP_KINDS[2]),
            (l.maps[4].1, MAP_KINDS[3]),
            (l.gravity_at, MAP_KINDS[4]),
        ];
        ends.iter()
            .find(|(end, _)| k < *end)
            .map_or("gravity force", |(_, what)| what)
    }

    /// The matrices at a parameter set, dense (allocates; for inspection and tests).
    pub fn matrices(&self, params: &ParameterSet) -> Result<PlannedMatrices, PlanError> {
        let mut values = vec![0.0; self.layout.total];
        let mut regs = self.tape.scratch();
        self.evaluate_into(params.values(), &mut regs, &mut values)
            .map_err(|what| PlanError(format!("cannot evaluate {what}: a value is not finite")))?;
        let (n, r, o, l) = (self.n, self.r, self.o, &self.layout);
        let square = |block: usize| {
            DMatrix::from_fn(n, n, |i, j| {
                self.ldl.slot(i, j).map_or(0.0, |s| values[block * l.slots + s])
            })
        };
        let unpack = |list: &[(usize, usize)], base: usize, rows: usize, cols: usize| {
            let mut m = DMatrix::zeros(rows, cols);
            for (k, &(i, j)) in list.iter().enumerate() {
                m[(i, j)] = values[base + k];
            }
            m
        };
        let maps = [0, 1, 2, 3, 4].map(|k| {
            let (list, base) = &l.maps[k];
            unpack(list, *base, o, if k < 3 { n } else { r })
        });
        Ok(PlannedMatrices {
            mass: square(0),
            damping: square(1),
            stiffness: square(2),
            input_stiffness: unpack(&l.kq, l.kq_at, n, r),
            input_damping: unpack(&l.cq, l.cq_at, n, r),
            output_maps: maps,
            gravity: DVector::from_column_slice(&values[l.gravity_at..l.gravity_at + n]),
        })
    }
}

/// The planned model as a [`Backend`]: shared lowering, per-worker buffers. See the
/// [module docs](self).
#[derive(Debug, Clone)]
pub struct Planned {
    model: Arc<PlannedModel>,
    params: Vec<f64>,
    regs: Vec<f64>,
    values: Vec<f64>,
    factor: ComplexFactor,
    real: RealFactor,
    gate: Gate,
    full: Gate,
    needed: Vec<bool>,
    tracked: Vec<usize>,
    q: Vec<f64>,
    /// `[x | u]`: the solution, then the inputs of the last [`Backend::respond`].
    z: Vec<C64>,
    /// Per term (the right-hand side's, then the tracked outputs'): the values of its q, a and
    /// v parts at the prepared parameters (0 where absent), as three arrays.
    qav: [Vec<f64>; 3],
    /// Per term: `q − ω² a + iω v` at the ω last factored.
    coef: Vec<C64>,
    /// Per tracked output term: where in `z` its multiplicand is, and its output's slot.
    out_terms: Vec<[u32; 2]>,
    prepared: bool,
    /// Lanes: 4, or 1 after [`Planned::scalar`].
    lanes: usize,
    /// The instruction set the four lanes are run for ([`Planned::with_isa`]).
    isa: Isa,
    /// The four-lane factor, term coefficients, `[x | u]` and outputs (lane-major).
    factor4: ComplexFactorX4,
    coef4: Vec<C64x4>,
    z4: Vec<C64x4>,
    out4: Vec<C64x4>,
    out_lanes: Vec<C64>,
}

impl Planned {
    /// A backend over a lowered model (share the model between workers).
    pub fn new(model: Arc<PlannedModel>) -> Planned {
        let ldl = &model.ldl;
        Planned {
            params: model.defaults.values().to_vec(),
            regs: model.tape.scratch(),
            values: vec![0.0; model.layout.total],
            factor: ldl.complex_factor(),
            real: ldl.real_factor(),
            gate: ldl.full_gate(),
            full: ldl.full_gate(),
            needed: vec![false; model.n],
            tracked: Vec::with_capacity(model.o),
            q: vec![0.0; model.n],
            z: vec![C64::new(0.0, 0.0); model.n + model.r],
            qav: std::array::from_fn(|_| Vec::with_capacity(model.rhs.len() + model.outputs.len())),
            coef: Vec::with_capacity(model.rhs.len() + model.outputs.len()),
            out_terms: Vec::with_capacity(model.outputs.len()),
            prepared: false,
            lanes: lanes::LANES,
            isa: Isa::detect(),
            factor4: ldl.complex_factor_x4(),
            coef4: Vec::with_capacity(model.rhs.len() + model.outputs.len()),
            z4: vec![C64x4::ZERO; model.n + model.r],
            out4: Vec::with_capacity(model.o),
            out_lanes: Vec::with_capacity(lanes::LANES * model.o),
            model,
        }
    }

    /// This backend with one lane: every frequency through the scalar `factor` and `respond`.
    pub fn scalar(mut self) -> Planned {
        self.lanes = 1;
        self
    }

    /// The same backend with its four lanes run for `isa` (by default the best the CPU has;
    /// [`Isa::Baseline`] is the fallback's build, testable on any CPU).
    pub fn with_isa(mut self, isa: Isa) -> Planned {
        self.isa = isa;
        self
    }

    /// The term coefficients and the factorisation at four frequencies.
    #[inline(always)]
    fn factor_x4(&mut self, omegas: [f64; 4]) -> bool {
        let w = F64x4(omegas);
        let w2 = w * w;
        let nt = self.coef4.len();
        let [q, a, v] = &self.qav;
        let (q, a, v, coef) = (&q[..nt], &a[..nt], &v[..nt], &mut self.coef4[..nt]);
        for i in 0..nt {
            coef[i] = C64x4::new(
                F64x4::splat(q[i]) - w2 * F64x4::splat(a[i]),
                w * F64x4::splat(v[i]),
            );
        }
        let s = self.model.layout.slots;
        let (m, rest) = self.values.split_at(s);
        let (c, rest) = rest.split_at(s);
        self.model
            .ldl
            .factor_dynamic_x4(m, c, &rest[..s], omegas, &mut self.factor4)
    }

    /// The right-hand side, the solve and the outputs at the four frequencies of the last
    /// factorisation, for the inputs `u` (one [`C64x4`] per contact).
    #[inline(always)]
    fn respond_x4(&mut self, u: &[C64x4]) {
        let model = &*self.model;
        let (x, uz) = self.z4.split_at_mut(model.n);
        x.fill(C64x4::ZERO);
        uz.copy_from_slice(u);
        let (rhs_coef, out_coef) = self.coef4.split_at(model.rhs.len());
        for (t, c) in model.rhs.iter().zip(rhs_coef) {
            x[t.at as usize] += *c * uz[t.from as usize];
        }
        model.ldl.solve_dynamic_x4(&self.factor4, &self.gate, x);
        self.out4.fill(C64x4::ZERO);
        for (&[at, slot], c) in self.out_terms.iter().zip(out_coef) {
            self.out4[slot as usize] += *c * self.z4[at as usize];
        }
    }

    /// Lowers `d` and wraps it.
    pub fn from_derivation(d: &Derivation) -> Result<Planned, PlanError> {
        Ok(Planned::new(Arc::new(PlannedModel::new(d)?)))
    }

    /// The lowered model.
    pub fn model(&self) -> &Arc<PlannedModel> {
        &self.model
    }

    /// The solution x of the last [`Backend::respond`] (only the coordinates the tracked
    /// outputs read are finished).
    pub fn solution(&self) -> &[C64] {
        &self.z[..self.model.n]
    }
}

impl Backend for Planned {
    fn prepare(&mut self, at: &ParameterSet, tracked: &[usize]) -> Result<(), EvalError> {
        let model = &*self.model;
        self.prepared = false;
        if at.names() != model.defaults.names() {
            return Err(EvalError(format!(
                "the parameter set ({} parameters) is not this model's ({})",
                at.names().len(),
                model.defaults.names().len()
            )));
        }
        self.params.copy_from_slice(at.values());
        model
            .evaluate_into(&self.params, &mut self.regs, &mut self.values)
            .map_err(|what| {
                EvalError(format!(
                    "cannot evaluate {what}: a value is not finite at these parameters"
                ))
            })?;
        if let Some(&o) = tracked.iter().find(|&&o| o >= model.o) {
            return Err(EvalError(format!("output {o} of {}", model.o)));
        }
        self.tracked.clear();
        self.tracked.extend_from_slice(tracked);
        self.needed.fill(false);
        for &o in tracked {
            for t in &model.outputs[model.out_ptr[o]..model.out_ptr[o + 1]] {
                if t.from == 0 {
                    self.needed[t.at as usize] = true;
                }
            }
        }
        model.ldl.gate(&self.needed, &mut self.gate);
        let part = |at: u32| if at == NONE { 0.0 } else { self.values[at as usize] };
        self.qav.iter_mut().for_each(Vec::clear);
        self.out_terms.clear();
        let tracked_terms = tracked
            .iter()
            .flat_map(|&o| &model.outputs[model.out_ptr[o]..model.out_ptr[o + 1]]);
        for t in model.rhs.iter().chain(tracked_terms) {
            for (values, at) in self.qav.iter_mut().zip([t.q, t.a, t.v]) {
                values.push(part(at));
            }
        }
        for (slot, &o) in tracked.iter().enumerate() {
            for t in &model.outputs[model.out_ptr[o]..model.out_ptr[o + 1]] {
                let z = if t.from == 0 { t.at } else { model.n as u32 + t.at };
                self.out_terms.push([z, slot as u32]);
            }
        }
        self.coef.clear();
        self.coef.resize(self.qav[0].len(), C64::new(0.0, 0.0));
        self.coef4.clear();
        self.coef4.resize(self.qav[0].len(), C64x4::ZERO);
        self.out4.clear();
        self.out4.resize(tracked.len(), C64x4::ZERO);
        self.prepared = true;
        Ok(())
    }

    fn static_values(&mut self, outputs: &[usize], out: &mut [f64]) -> Result<(), EvalError> {
        if !self.prepared {
            return Err(EvalError("not prepared".into()));
        }
        let model = &*self.model;
        let s = model.layout.slots;
        if !model.ldl.factor_real(&self.values[2 * s..3 * s], &mut self.real) {
            return Err(EvalError(
                "no static equilibrium: the stiffness matrix is singular".into(),
            ));
        }
        let g = model.layout.gravity_at;
        self.q.copy_from_slice(&self.values[g..g + model.n]);
        model.ldl.solve_real(&self.real, &self.full, &mut self.q);
        for (&o, v) in outputs.iter().zip(out.iter_mut()) {
            *v = model.outputs[model.out_ptr[o]..model.out_ptr[o + 1]]
                .iter()
                .filter(|t| t.from == 0 && t.q != NONE)
                .map(|t| self.values[t.q as usize] * self.q[t.at as usize])
                .sum();
        }
        Ok(())
    }

    fn factor(&mut self, omega: f64) -> bool {
        if !self.prepared {
            return false;
        }
        // Every term's coefficient once per ω, shared by all the phasor sets solved at it.
        let w2 = omega * omega;
        let nt = self.coef.len();
        let [q, a, v] = &self.qav;
        let (q, a, v, coef) = (&q[..nt], &a[..nt], &v[..nt], &mut self.coef[..nt]);
        for i in 0..nt {
            coef[i] = C64::new(q[i] - w2 * a[i], omega * v[i]);
        }
        let s = self.model.layout.slots;
        let (m, rest) = self.values.split_at(s);
        let (c, rest) = rest.split_at(s);
        self.model
            .ldl
            .factor_dynamic(m, c, &rest[..s], omega, &mut self.factor)
    }

    fn respond(&mut self, _omega: f64, inputs: &[Complex<f64>], out: &mut [Complex<f64>]) {
        let model = &*self.model;
        let (x, u) = self.z.split_at_mut(model.n);
        x.fill(C64::new(0.0, 0.0));
        u.copy_from_slice(inputs);
        let (rhs_coef, out_coef) = self.coef.split_at(model.rhs.len());
        for (t, c) in model.rhs.iter().zip(rhs_coef) {
            x[t.at as usize] += c * u[t.from as usize];
        }
        model.ldl.solve_dynamic(&self.factor, &self.gate, x);
        out.fill(C64::new(0.0, 0.0));
        for (&[at, slot], c) in self.out_terms.iter().zip(out_coef) {
            out[slot as usize] += c * self.z[at as usize];
        }
    }

    fn lanes(&self) -> usize {
        self.lanes
    }

    fn factor_lanes(&mut self, omegas: &[f64]) -> bool {
        if !self.prepared || omegas.is_empty() || omegas.len() > lanes::LANES {
            return false;
        }
        // A partial block repeats its last frequency in the spare lanes.
        let last = omegas[omegas.len() - 1];
        let w: [f64; 4] = std::array::from_fn(|l| omegas.get(l).copied().unwrap_or(last));
        let isa = self.isa;
        lanes::run(
            isa,
            FactorX4 {
                planned: self,
                omegas: w,
            },
        )
    }

    fn respond_lanes(&mut self, omegas: &[f64], inputs: &[C64x4]) -> &[C64] {
        let (r, count) = (self.model.r, omegas.len());
        if !self.prepared || count == 0 || count > lanes::LANES || inputs.len() != r {
            return &[];
        }
        let isa = self.isa;
        lanes::run(
            isa,
            RespondX4 {
                planned: self,
                inputs,
            },
        );
        self.out_lanes.clear();
        for l in 0..count {
            self.out_lanes.extend(self.out4.iter().map(|y| y.lane(l)));
        }
        &self.out_lanes
    }
}

/// [`Planned::factor_x4`] as a [`Kernel`], compiled per instruction set by [`lanes::run`].
struct FactorX4<'a> {
    planned: &'a mut Planned,
    omegas: [f64; 4],
}

impl Kernel for FactorX4<'_> {
    type Output = bool;
    #[inline(always)]
    fn run(self) -> bool {
        self.planned.factor_x4(self.omegas)
    }
}

/// [`Planned::respond_x4`] as a [`Kernel`].
struct RespondX4<'a> {
    planned: &'a mut Planned,
    inputs: &'a [C64x4],
}

impl Kernel for RespondX4<'_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        self.planned.respond_x4(self.inputs)
    }
}
