//! A flat f64 evaluation tape: straight-line arithmetic recorded once, replayed for every
//! parameter set without allocating.
//!
//! A model file loaded at run time has its matrices as exact expressions in the parameters
//! (`ridegen-model-spec`); the code generator turns them into straight-line Rust. The tape is
//! the run-time counterpart of that straight-line code: a [`TapeBuilder`] records the same
//! operations (the lowering lives with the caller, which knows the expressions; the runtime
//! knows nothing of them), [`TapeBuilder::finish`] packs them, and [`Tape::eval`] replays them.
//!
//! # Registers
//!
//! Evaluation works on one register file of f64, laid out as
//!
//! ```text
//! [ parameters (P) | constants (C) | temporaries (one per instruction) ]
//! ```
//!
//! [`Tape::eval`] copies the parameters and the constants in, then runs the instructions in
//! order; instruction `t` writes temporary `t` and reads only registers written before it
//! (static single assignment, so no register is ever overwritten during a replay). The
//! results are registers named at [`TapeBuilder::finish`], copied to the output slice in that
//! order; a structurally zero result is simply the constant `0.0`.
//!
//! # Sharing
//!
//! The builder numbers values: an operation whose kind and operands match an earlier one
//! returns the earlier register (`a + b` and `b + a`, `a · b` and `b · a` are the same value in
//! IEEE arithmetic, so those operands are put in a canonical order first). Whatever the
//! caller computes twice — a denominator polynomial hoisted for several entries, a monomial
//! shared by several entries, an entry repeated in a symmetric matrix — is computed once. An
//! operation on two constants is folded at build time (the same IEEE operation, so the same
//! value as at run time).
//!
//! # Exactness
//!
//! Every instruction performs exactly the IEEE operations it was recorded with, in the same
//! order: `MulAdd` is `a · b + c` with two roundings (not a fused multiply-add) and exists only
//! to halve the dispatch of a product feeding one sum. A tape therefore reproduces the
//! straight-line code it mirrors bit for bit, as long as the caller records the same
//! association (`a · b · c` is `(a · b) · c`).

use std::collections::HashMap;
use std::vec::Vec;

/// A value during recording: a parameter, a constant or an earlier operation's result.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Reg(Source);

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Source {
    Param(u32),
    Const(u32),
    Temp(u32),
}

/// Operation kinds (recorded and packed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Kind {
    Add,
    Sub,
    Mul,
    Div,
    Neg,
    /// `a · b + c`.
    MulAdd,
    /// `c − a · b`.
    MulSub,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct Recorded {
    kind: Kind,
    a: Reg,
    b: Reg,
    c: Reg,
}

/// Records straight-line f64 arithmetic over `P` parameters; see the [module docs](self).
#[derive(Debug, Clone)]
pub struct TapeBuilder {
    params: usize,
    consts: Vec<f64>,
    const_index: HashMap<u64, u32>,
    ops: Vec<Recorded>,
    memo: HashMap<Recorded, u32>,
}

impl TapeBuilder {
    /// A builder over `params` parameters.
    pub fn new(params: usize) -> TapeBuilder {
        TapeBuilder {
            params,
            consts: Vec::new(),
            const_index: HashMap::new(),
            ops: Vec::new(),
            memo: HashMap::new(),
        }
    }

    /// Parameter `index`.
    ///
    /// # Panics
    /// If `index` is not below the builder's parameter count.
    pub fn param(&self, index: usize) -> Reg {
        assert!(index < self.params, "parameter {index} of {}", self.params);
        Reg(Source::Param(index as u32))
    }

    /// A constant (one register per distinct bit pattern).
    pub fn constant(&mut self, value: f64) -> Reg {
        let bits = value.to_bits();
        let next = self.consts.len() as u32;
        let i = *self.const_index.entry(bits).or_insert(next);
        if i == next {
            self.consts.push(value);
        }
        Reg(Source::Const(i))
    }

    fn const_value(&self, r: Reg) -> Option<f64> {
        match r.0 {
            Source::Const(i) => Some(self.consts[i as usize]),
            _ => None,
        }
    }

    fn record(&mut self, kind: Kind, a: Reg, b: Reg) -> Reg {
        let (a, b) = match kind {
            Kind::Add | Kind::Mul if b < a => (b, a),
            _ => (a, b),
        };
        if let (Some(x), Some(y)) = (self.const_value(a), self.const_value(b)) {
            let v = match kind {
                Kind::Add => x + y,
                Kind::Sub => x - y,
                Kind::Mul => x * y,
                Kind::Div => x / y,
                Kind::Neg => -x,
                Kind::MulAdd | Kind::MulSub => unreachable!("fused kinds are formed at finish"),
            };
            return self.constant(v);
        }
        let op = Recorded { kind, a, b, c: b };
        if let Some(&t) = self.memo.get(&op) {
            return Reg(Source::Temp(t));
        }
        let t = self.ops.len() as u32;
        self.ops.push(op);
        self.memo.insert(op, t);
        Reg(Source::Temp(t))
    }

    /// `a + b`.
    pub fn add(&mut self, a: Reg, b: Reg) -> Reg {
        self.record(Kind::Add, a, b)
    }

    /// `a − b`.
    pub fn sub(&mut self, a: Reg, b: Reg) -> Reg {
        self.record(Kind::Sub, a, b)
    }

    /// `a · b`.
    pub fn mul(&mut self, a: Reg, b: Reg) -> Reg {
        self.record(Kind::Mul, a, b)
    }

    /// `a / b`.
    pub fn div(&mut self, a: Reg, b: Reg) -> Reg {
        self.record(Kind::Div, a, b)
    }

    /// `−a`.
    pub fn neg(&mut self, a: Reg) -> Reg {
        self.record(Kind::Neg, a, a)
    }

    /// Operations recorded so far (after sharing and folding, before fusion).
    pub fn recorded(&self) -> usize {
        self.ops.len()
    }

    /// Packs the tape with `results` as its outputs, in order: products feeding exactly one
    /// sum or difference are fused into it, operations no result depends on are dropped, and
    /// registers are numbered densely.
    pub fn finish(self, results: &[Reg]) -> Tape {
        let mut ops = self.ops;
        let n = ops.len();
        let temp = |r: Reg| match r.0 {
            Source::Temp(t) => Some(t as usize),
            _ => None,
        };
        let mut uses = vec![0usize; n];
        let operands = |op: &Recorded| -> [Option<Reg>; 3] {
            match op.kind {
                Kind::Neg => [Some(op.a), None, None],
                Kind::MulAdd | Kind::MulSub => [Some(op.a), Some(op.b), Some(op.c)],
                _ => [Some(op.a), Some(op.b), None],
            }
        };
        for op in &ops {
            for t in operands(op).into_iter().flatten().filter_map(temp) {
                uses[t] += 1;
            }
        }
        for t in results.iter().filter_map(|&r| temp(r)) {
            uses[t] += 1;
        }
        // Fusion: `x + a·b` → MulAdd(a, b, x), `x − a·b` → MulSub(a, b, x) when the product has
        // no other use (its operands are SSA registers, still valid at the sum).
        for k in 0..n {
            let op = ops[k];
            let single_mul = |r: Reg, ops: &[Recorded], uses: &[usize]| {
                temp(r).filter(|&t| uses[t] == 1 && ops[t].kind == Kind::Mul)
            };
            let fused = match op.kind {
                Kind::Add => single_mul(op.b, &ops, &uses)
                    .map(|t| (t, op.a))
                    .or_else(|| single_mul(op.a, &ops, &uses).map(|t| (t, op.b)))
                    .map(|(t, x)| (Kind::MulAdd, t, x)),
                Kind::Sub => single_mul(op.b, &ops, &uses).map(|t| (Kind::MulSub, t, op.a)),
                _ => None,
            };
            if let Some((kind, t, x)) = fused {
                let m = ops[t];
                ops[k] = Recorded {
                    kind,
                    a: m.a,
                    b: m.b,
                    c: x,
                };
                uses[t] = 0;
            }
        }
        // Liveness from the results backwards.
        let mut live = vec![false; n];
        for t in results.iter().filter_map(|&r| temp(r)) {
            live[t] = true;
        }
        for k in (0..n).rev() {
            if live[k] {
                for t in operands(&ops[k]).into_iter().flatten().filter_map(temp) {
                    live[t] = true;
                }
            }
        }
        // Scheduling: an instruction's depth is one more than its deepest operand's;
        // instructions of one depth are independent, so each depth is emitted grouped by
        // kind, and the replay dispatches once per run of one kind instead of once per
        // instruction (the operations and operands are unchanged, so are the values).
        let mut depth = vec![0u32; n];
        for k in 0..n {
            if live[k] {
                depth[k] = 1 + operands(&ops[k])
                    .into_iter()
                    .flatten()
                    .filter_map(temp)
                    .map(|t| depth[t])
                    .max()
                    .unwrap_or(0);
            }
        }
        let mut schedule: Vec<usize> = (0..n).filter(|&k| live[k]).collect();
        schedule.sort_by_key(|&k| (depth[k], ops[k].kind as u8));
        let (p, c) = (self.params, self.consts.len());
        let mut number = vec![u32::MAX; n];
        for (new, &k) in schedule.iter().enumerate() {
            number[k] = new as u32;
        }
        let index = |r: Reg| -> u32 {
            match r.0 {
                Source::Param(i) => i,
                Source::Const(i) => (p + i as usize) as u32,
                Source::Temp(t) => (p + c) as u32 + number[t as usize],
            }
        };
        let mut code: Vec<[u32; 3]> = Vec::with_capacity(schedule.len());
        let mut runs: Vec<(Kind, u32)> = Vec::new();
        for &k in &schedule {
            let op = ops[k];
            code.push([index(op.a), index(op.b), index(op.c)]);
            match runs.last_mut() {
                Some((kind, end)) if *kind == op.kind => *end += 1,
                _ => runs.push((op.kind, code.len() as u32)),
            }
        }
        Tape {
            params: p,
            consts: self.consts,
            code,
            runs,
            results: results.iter().map(|&r| index(r)).collect(),
        }
    }
}

/// A packed tape: parameters in, results out. See the [module docs](self).
#[derive(Debug, Clone, PartialEq)]
pub struct Tape {
    params: usize,
    consts: Vec<f64>,
    /// Operand registers `[a, b, c]` per instruction, in schedule order.
    code: Vec<[u32; 3]>,
    /// Runs of one kind: `(kind, end)`, instructions `previous end .. end`.
    runs: Vec<(Kind, u32)>,
    results: Vec<u32>,
}

impl Tape {
    /// Number of parameters it reads.
    pub fn params(&self) -> usize {
        self.params
    }

    /// Number of results it writes.
    pub fn results(&self) -> usize {
        self.results.len()
    }

    /// Number of instructions.
    pub fn len(&self) -> usize {
        self.code.len()
    }

    /// Whether it has no instructions (every result a parameter or a constant).
    pub fn is_empty(&self) -> bool {
        self.code.is_empty()
    }

    /// Size of the register file [`Tape::eval`] needs.
    pub fn registers(&self) -> usize {
        self.params + self.consts.len() + self.code.len()
    }

    /// A register file of the right size, to be reused across evaluations.
    pub fn scratch(&self) -> Vec<f64> {
        vec![0.0; self.registers()]
    }

    /// Evaluates the results at `params` into `out`, using `regs` (any contents, length
    /// [`Tape::registers`]) as the register file. Allocates nothing.
    ///
    /// # Panics
    /// If a slice has the wrong length.
    pub fn eval(&self, params: &[f64], regs: &mut [f64], out: &mut [f64]) {
        assert_eq!(params.len(), self.params, "parameter count");
        assert_eq!(regs.len(), self.registers(), "register file size");
        assert_eq!(out.len(), self.results.len(), "result count");
        let base = self.params + self.consts.len();
        regs[..self.params].copy_from_slice(params);
        regs[self.params..base].copy_from_slice(&self.consts);
        let mut start = 0usize;
        for &(kind, end) in &self.runs {
            let end = end as usize;
            let run = self.code[start..end].iter().zip(base + start..base + end);
            macro_rules! replay {
                (|$a:ident, $b:ident, $c:ident| $e:expr) => {
                    for (&[ia, ib, ic], t) in run {
                        let ($a, $b) = (regs[ia as usize], regs[ib as usize]);
                        let $c = || regs[ic as usize];
                        regs[t] = $e;
                    }
                };
            }
            match kind {
                Kind::Add => replay!(|a, b, _c| a + b),
                Kind::Sub => replay!(|a, b, _c| a - b),
                Kind::Mul => replay!(|a, b, _c| a * b),
                Kind::Div => replay!(|a, b, _c| a / b),
                Kind::Neg => replay!(|a, _b, _c| -a),
                Kind::MulAdd => replay!(|a, b, c| a * b + c()),
                Kind::MulSub => replay!(|a, b, c| c() - a * b),
            }
            start = end;
        }
        for (o, &r) in out.iter_mut().zip(&self.results) {
            *o = regs[r as usize];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replays_the_recorded_arithmetic_bit_for_bit() {
        let mut b = TapeBuilder::new(3);
        let (x, y, z) = (b.param(0), b.param(1), b.param(2));
        let half = b.constant(0.5);
        let xy = b.mul(x, y);
        let yx = b.mul(y, x); // shared with xy
        assert_eq!(xy, yx);
        let s = b.add(z, xy); // fused MulAdd? xy has two uses below, so not fused
        let d = b.sub(s, b.param(0));
        let q = b.div(d, xy);
        let t = b.mul(half, z);
        let r = b.sub(q, t); // MulSub
        let n = b.neg(r);
        let folded = {
            let two = b.constant(2.0);
            let three = b.constant(3.0);
            b.mul(two, three)
        };
        let tape = b.finish(&[n, xy, folded, x]);
        let mut regs = tape.scratch();
        let mut out = [0.0; 4];
        let p = [1.3, -2.7, 0.45];
        tape.eval(&p, &mut regs, &mut out);
        let xy = p[0] * p[1];
        let expected = -(((p[2] + xy) - p[0]) / xy - 0.5 * p[2]);
        assert_eq!(out[0].to_bits(), expected.to_bits());
        assert_eq!(out, [expected, xy, 6.0, p[0]]);
        // Re-evaluation on a dirty register file gives the same.
        regs.fill(f64::NAN);
        let mut again = [0.0; 4];
        tape.eval(&p, &mut regs, &mut again);
        assert_eq!(out, again);
    }

    #[test]
    fn single_use_products_are_fused_and_dead_code_dropped() {
        let mut b = TapeBuilder::new(2);
        let (x, y) = (b.param(0), b.param(1));
        let xy = b.mul(x, y);
        let s = b.add(xy, x);
        let _dead = b.div(x, y);
        let tape = b.finish(&[s]);
        assert_eq!(tape.len(), 1);
        let mut regs = tape.scratch();
        let mut out = [0.0];
        tape.eval(&[0.1, 0.7], &mut regs, &mut out);
        assert_eq!(out[0].to_bits(), (0.1f64 * 0.7 + 0.1).to_bits());
    }
}
