//! Rational expressions: a polynomial numerator over a product of primitive
//! polynomial factors.

use rustc_hash::FxHashMap as HashMap;
use std::cmp::Ordering;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::iter::{Product, Sum};
use std::ops;

use num_traits::{One, Zero};

use super::poly::{Monomial, Term};
use super::print;
use super::rational;
use super::{Poly, Rational, SymError, Symbol};

/// Largest exponent magnitude accepted by [`Expr::powi`]; larger exponents
/// give [`SymError::Overflow`]. Ride models need small powers only, and the
/// limit keeps a typo such as `x^99999999` from exhausting memory.
pub const MAX_POWI: u32 = 4096;

/// An exact rational expression in canonical form.
///
/// An `Expr` is `num / Π den_i^p_i`, where `num` is a [`Poly`] and each
/// denominator factor `den_i` is a *primitive* polynomial (integer
/// coefficients with gcd 1, positive leading coefficient, not constant); a
/// factor is either a single symbol or a polynomial with at least two terms
/// and no monomial factor. Factors are distinct, no factor divides another,
/// and none divides the numerator (such factors are cancelled after every
/// operation). Rational constants always live in the numerator. Zero is
/// `0` with no denominator. See the [module docs](super) for the ordering
/// rules and the limits of the simplification.
///
/// Equality and hashing are structural, which for this canonical form is
/// mathematical equality in all but rare cases involving denominators that
/// share a non-trivial factor neither divides (no multivariate gcd is done).
/// `Ord` is an arbitrary but fixed total order (numerator first, then the
/// denominator factors), useful for sorting and as map keys.
#[derive(Clone, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct Expr {
    num: Poly,
    den: Vec<(Poly, u32)>,
}

/// Denominator factors with their powers.
type Den = [(Poly, u32)];

/// A denominator being assembled: distinct primitive factors, each with one
/// exponent per "side" (one side for products, one per summand for sums).
/// Invariant: no factor divides another.
struct Basis {
    items: Vec<(Poly, Vec<u32>)>,
    sides: usize,
}

impl Basis {
    fn new(sides: usize) -> Basis {
        Basis {
            items: Vec::new(),
            sides,
        }
    }

    /// Adds the factors of an existing canonical denominator on `side`.
    fn add_den(&mut self, den: &[(Poly, u32)], side: usize) {
        let fresh = self.items.is_empty();
        for (f, p) in den {
            let mut exps = vec![0; self.sides];
            exps[side] = *p;
            if fresh {
                // Factors of one canonical denominator are already pairwise
                // non-dividing.
                self.items.push((f.clone(), exps));
            } else {
                self.insert(f.clone(), exps);
            }
        }
    }

    /// Inserts a normalised factor (primitive, positive leading coefficient,
    /// no monomial content unless it is a single symbol), splitting it or
    /// existing factors where one divides the other.
    fn insert(&mut self, poly: Poly, exps: Vec<u32>) {
        let mut stack = vec![(poly, exps)];
        while let Some((p, e)) = stack.pop() {
            // By Gauss's lemma the quotient of two such factors is again one
            // (primitive, positive leading coefficient, no monomial content),
            // so constants never reach this point; skipping them is purely
            // defensive.
            if p.is_constant() {
                continue;
            }
            let p_single = p.as_symbol().is_some();
            let p_deg = p.total_degree();
            let mut action = None;
            for (i, (f, _)) in self.items.iter().enumerate() {
                if *f == p {
                    action = Some((i, Relation::Equal));
                    break;
                }
                // A single symbol and a factor without monomial content never
                // divide each other.
                if p_single || f.as_symbol().is_some() {
                    continue;
                }
                let f_deg = f.total_degree();
                if f_deg < p_deg
                    && let Some(q) = p.div_exact(f)
                {
                    action = Some((i, Relation::Multiple(q)));
                    break;
                }
                if p_deg < f_deg
                    && let Some(q) = f.div_exact(&p)
                {
                    action = Some((i, Relation::Divisor(q)));
                    break;
                }
            }
            match action {
                None => self.items.push((p, e)),
                Some((i, Relation::Equal)) => add_exps(&mut self.items[i].1, &e),
                Some((i, Relation::Multiple(q))) => {
                    // p = f * q
                    add_exps(&mut self.items[i].1, &e);
                    stack.push((q, e));
                }
                Some((i, Relation::Divisor(q))) => {
                    // f = p * q: replace f by its two parts.
                    let (_, old) = self.items.swap_remove(i);
                    let mut combined = e;
                    add_exps(&mut combined, &old);
                    stack.push((q, old));
                    stack.push((p, combined));
                }
            }
        }
    }

    /// Inserts an arbitrary non-zero polynomial raised to `k` on side 0 and
    /// returns the rational constant that was split off (`poly^k = c *
    /// (inserted factors)`).
    fn insert_raw(&mut self, poly: &Poly, k: u32) -> Rational {
        let (c, prim) = poly.primitive();
        let mono = prim.monomial_content();
        for (s, e) in mono.factors() {
            let mut exps = vec![0; self.sides];
            exps[0] = e.saturating_mul(k);
            self.insert(Poly::symbol(s), exps);
        }
        // `mono` divides every term of `prim` by construction.
        let rest = prim.div_monomial(&mono).unwrap_or(prim);
        if !rest.is_constant() {
            let (root, e) = rest.perfect_power();
            let mut exps = vec![0; self.sides];
            exps[0] = k.saturating_mul(e);
            self.insert(root, exps);
        }
        rational::pow(&c, k)
    }

    /// The single-sided factor list.
    fn into_single(self) -> Vec<(Poly, u32)> {
        self.items
            .into_iter()
            .map(|(f, e)| (f, e.first().copied().unwrap_or(0)))
            .collect()
    }
}

/// How a new factor relates to an existing one.
enum Relation {
    /// They are equal.
    Equal,
    /// The new factor is the existing one times the quotient.
    Multiple(Poly),
    /// The existing factor is the new one times the quotient.
    Divisor(Poly),
}

fn add_exps(into: &mut [u32], from: &[u32]) {
    for (a, b) in into.iter_mut().zip(from) {
        *a = a.saturating_add(*b);
    }
}

/// Order of denominator factors: single symbols first (by name), then the
/// other factors by [`Poly`]'s order.
fn den_order(a: &(Poly, u32), b: &(Poly, u32)) -> Ordering {
    match (a.0.as_symbol(), b.0.as_symbol()) {
        (Some(x), Some(y)) => x.cmp(y),
        (Some(_), None) => Ordering::Less,
        (None, Some(_)) => Ordering::Greater,
        (None, None) => a.0.cmp(&b.0),
    }
}

/// Builds the canonical expression `num / Π items`: cancels every factor as
/// often as it divides the numerator, drops exhausted factors and sorts.
fn finish(num: Poly, mut items: Vec<(Poly, u32)>) -> Expr {
    if num.is_zero() {
        return Expr::zero();
    }
    items.retain(|(_, p)| *p > 0);
    if items.is_empty() {
        return Expr { num, den: items };
    }
    items.sort_by(den_order);
    let mut num = num;
    for (f, p) in &mut items {
        if num.is_constant() {
            break;
        }
        if let Some(s) = f.as_symbol() {
            let k = num
                .raw_terms()
                .iter()
                .map(|t| t.0.degree_in(s))
                .min()
                .unwrap_or(0)
                .min(*p);
            if k > 0 {
                // Every term contains `s^k`, so the division is exact.
                if let Some(q) = num.div_monomial(&Monomial::var(s).pow(k)) {
                    num = q;
                    *p -= k;
                }
            }
            continue;
        }
        while *p > 0 {
            match num.div_exact(f) {
                Some(q) => {
                    num = q;
                    *p -= 1;
                }
                None => break,
            }
        }
    }
    items.retain(|(_, p)| *p > 0);
    Expr { num, den: items }
}

/// Splits `monomial` into the part in `is_var` symbols and the rest.
fn split_monomial(m: &Monomial, is_var: &dyn Fn(&Symbol) -> bool) -> (Monomial, Monomial) {
    let (vars, rest): (Vec<_>, Vec<_>) = m.factors().iter().cloned().partition(|f| is_var(&f.0));
    (Monomial::from_factors(&vars), Monomial::from_factors(&rest))
}

impl Expr {
    /// The constant 0.
    pub fn zero() -> Expr {
        Expr::default()
    }

    /// The constant 1.
    pub fn one() -> Expr {
        Expr::from_poly(Poly::one())
    }

    /// The integer constant `v`.
    pub fn int(v: i64) -> Expr {
        Expr::rational(rational::from_i64(v))
    }

    /// The rational constant `r`.
    pub fn rational(r: Rational) -> Expr {
        Expr::from_poly(Poly::constant(r))
    }

    /// The rational constant `num/den`; [`SymError::DivisionByZero`] if `den`
    /// is zero.
    pub fn ratio(num: i64, den: i64) -> Result<Expr, SymError> {
        if den == 0 {
            return Err(SymError::DivisionByZero);
        }
        Ok(Expr::rational(Rational::new(num.into(), den.into())))
    }

    /// The symbol `s`.
    pub fn symbol(s: &Symbol) -> Expr {
        Expr::from_poly(Poly::symbol(s))
    }

    /// The symbol named `name` (same as `Expr::symbol(&Symbol::new(name))`).
    pub fn var(name: &str) -> Expr {
        Expr::symbol(&Symbol::new(name))
    }

    /// A polynomial as an expression.
    pub fn from_poly(p: Poly) -> Expr {
        Expr {
            num: p,
            den: Vec::new(),
        }
    }

    /// The quotient `num / den` in canonical form;
    /// [`SymError::DivisionByZero`] if `den` is zero.
    pub fn fraction(num: &Poly, den: &Poly) -> Result<Expr, SymError> {
        Expr::from_poly(num.clone()).div(&Expr::from_poly(den.clone()))
    }

    /// Whether the expression is 0.
    pub fn is_zero(&self) -> bool {
        self.num.is_zero()
    }

    /// Whether the expression is 1.
    pub fn is_one(&self) -> bool {
        self.den.is_empty() && self.num.is_one()
    }

    /// The value if the expression is a constant.
    pub fn as_rational(&self) -> Option<Rational> {
        if self.den.is_empty() {
            self.num.as_constant()
        } else {
            None
        }
    }

    /// The symbol if the expression is exactly one symbol.
    pub fn as_symbol(&self) -> Option<&Symbol> {
        if self.den.is_empty() {
            self.num.as_symbol()
        } else {
            None
        }
    }

    /// The polynomial if the expression has no denominator.
    pub fn as_poly(&self) -> Option<&Poly> {
        self.den.is_empty().then_some(&self.num)
    }

    /// The numerator (expanded).
    pub fn numerator(&self) -> &Poly {
        &self.num
    }

    /// The denominator factors with their powers, in canonical order (single
    /// symbols by name first, then larger polynomials); empty for a
    /// polynomial.
    pub fn denominator_factors(&self) -> &[(Poly, u32)] {
        &self.den
    }

    /// The expanded denominator `Π den_i^p_i` (1 for a polynomial).
    pub fn denominator(&self) -> Poly {
        self.den
            .iter()
            .fold(Poly::one(), |acc, (f, p)| acc.mul(&f.pow(*p)))
    }

    /// Sum.
    pub fn add(&self, o: &Expr) -> Expr {
        if o.is_zero() {
            return self.clone();
        }
        if self.is_zero() {
            return o.clone();
        }
        if self.den.is_empty() && o.den.is_empty() {
            return Expr::from_poly(self.num.add(&o.num));
        }
        if self.den == o.den {
            return finish(self.num.add(&o.num), self.den.clone());
        }
        Expr::sum([self, o])
    }

    /// Difference.
    pub fn sub(&self, o: &Expr) -> Expr {
        self.add(&o.neg())
    }

    /// Negation.
    pub fn neg(&self) -> Expr {
        Expr {
            num: self.num.neg(),
            den: self.den.clone(),
        }
    }

    /// Multiplication by a rational constant.
    pub fn scale(&self, r: &Rational) -> Expr {
        if r.is_zero() {
            return Expr::zero();
        }
        Expr {
            num: self.num.scale(r),
            den: self.den.clone(),
        }
    }

    /// Product.
    pub fn mul(&self, o: &Expr) -> Expr {
        if self.is_zero() || o.is_zero() {
            return Expr::zero();
        }
        if self.den.is_empty() && o.den.is_empty() {
            return Expr::from_poly(self.num.mul(&o.num));
        }
        if let Some(c) = o.as_rational() {
            return self.scale(&c);
        }
        if let Some(c) = self.as_rational() {
            return o.scale(&c);
        }
        let mut basis = Basis::new(1);
        basis.add_den(&self.den, 0);
        basis.add_den(&o.den, 0);
        finish(self.num.mul(&o.num), basis.into_single())
    }

    /// Multiplication by a monomial.
    fn mul_monomial(&self, m: &Monomial) -> Expr {
        if m.is_one() {
            return self.clone();
        }
        finish(self.num.mul_term(m, &Rational::one()), self.den.clone())
    }

    /// Quotient; [`SymError::DivisionByZero`] if `o` is zero.
    ///
    /// The divisor's numerator is split into its rational content (moved to
    /// the numerator), its monomial content (one denominator factor per
    /// symbol) and the remaining primitive polynomial; if that is an exact
    /// power `g^k` it enters as `g` with power `k`. It is merged with an equal
    /// factor, or split against an existing factor where one divides the
    /// other.
    pub fn div(&self, o: &Expr) -> Result<Expr, SymError> {
        self.div_pow(o, 1)
    }

    /// `self / o^k`, keeping `o`'s numerator as a denominator factor with
    /// power `k` (rather than expanding the power first).
    pub(crate) fn div_pow(&self, o: &Expr, k: u32) -> Result<Expr, SymError> {
        if o.is_zero() {
            return Err(SymError::DivisionByZero);
        }
        if self.is_zero() || k == 0 {
            return Ok(self.clone());
        }
        if let Some(c) = o.as_rational() {
            return Ok(self.scale(&rational::pow(&c.recip(), k)));
        }
        let mut basis = Basis::new(1);
        basis.add_den(&self.den, 0);
        let c = basis.insert_raw(&o.num, k);
        let num = self.num.mul(&o.denominator().pow(k)).scale(&c.recip());
        Ok(finish(num, basis.into_single()))
    }

    /// Sum of many expressions, brought over one common denominator at once.
    pub fn sum<'a>(terms: impl IntoIterator<Item = &'a Expr>) -> Expr {
        // Group the numerators by denominator.
        let mut index: HashMap<&'a Den, usize> = HashMap::default();
        let mut groups: Vec<(&'a Den, Vec<Term>)> = Vec::new();
        for t in terms {
            if t.is_zero() {
                continue;
            }
            let i = *index.entry(t.den.as_slice()).or_insert_with(|| {
                groups.push((t.den.as_slice(), Vec::new()));
                groups.len() - 1
            });
            groups[i].1.extend(t.num.raw_terms().iter().cloned());
        }
        let groups: Vec<(&Den, Poly)> = groups
            .into_iter()
            .map(|(d, terms)| (d, Poly::from_unsorted(terms)))
            .collect();
        match groups.as_slice() {
            [] => return Expr::zero(),
            [(den, num)] => return finish(num.clone(), den.to_vec()),
            _ => {}
        }
        let mut basis = Basis::new(groups.len());
        for (side, (den, _)) in groups.iter().enumerate() {
            basis.add_den(den, side);
        }
        let common: Vec<u32> = basis
            .items
            .iter()
            .map(|(_, e)| e.iter().copied().max().unwrap_or(0))
            .collect();
        let mut powers: HashMap<(usize, u32), Poly> = HashMap::default();
        let mut total: Vec<Term> = Vec::new();
        for (side, (_, num)) in groups.iter().enumerate() {
            let mut term = num.clone();
            for (j, (f, e)) in basis.items.iter().enumerate() {
                let missing = common[j] - e[side];
                if missing > 0 {
                    let p = powers.entry((j, missing)).or_insert_with(|| f.pow(missing));
                    term = term.mul(p);
                }
            }
            total.extend(term.raw_terms().iter().cloned());
        }
        let items = basis
            .items
            .into_iter()
            .zip(common)
            .map(|((f, _), p)| (f, p))
            .collect();
        finish(Poly::from_unsorted(total), items)
    }

    /// Integer power; a negative exponent gives the reciprocal power and
    /// `x^0 = 1` (also for `x = 0`).
    ///
    /// Errors: [`SymError::DivisionByZero`] for `0^n` with `n < 0`;
    /// [`SymError::Overflow`] if `|n|` exceeds [`MAX_POWI`] or an exponent of
    /// the result would not fit in `u32`.
    pub fn powi(&self, n: i32) -> Result<Expr, SymError> {
        if n == 0 {
            return Ok(Expr::one());
        }
        let k = n.unsigned_abs();
        if k > MAX_POWI {
            return Err(SymError::Overflow);
        }
        let base = if n < 0 {
            Expr::one().div(self)?
        } else {
            self.clone()
        };
        // Numerator exponents and denominator powers are multiplied by `k`.
        let fits = |e: u32| e.checked_mul(k).is_some();
        if !fits(base.num.max_exponent()) || base.den.iter().any(|(_, p)| !fits(*p)) {
            return Err(SymError::Overflow);
        }
        Ok(base.pow_u32(k))
    }

    /// `self^k` without limits (exponents saturate).
    pub(crate) fn pow_u32(&self, k: u32) -> Expr {
        if k == 1 {
            return self.clone();
        }
        let den = self
            .den
            .iter()
            .map(|(f, p)| (f.clone(), p.saturating_mul(k)))
            .collect();
        finish(self.num.pow(k), den)
    }

    /// Partial derivative with respect to `s`, by the quotient rule on the
    /// factored denominator: only factors depending on `s` gain one power.
    pub fn diff(&self, s: &Symbol) -> Expr {
        let dnum = self.num.diff(s);
        let moving: Vec<usize> = (0..self.den.len())
            .filter(|&i| self.den[i].0.depends_on(s))
            .collect();
        if moving.is_empty() {
            return finish(dnum, self.den.clone());
        }
        // d(N / Π F_i^p_i) = (N' Π_G F_i - N Σ_G p_i F_i' Π_{G∖i} F_j) / Π F_i^(p_i + [i∈G])
        let product_except = |skip: Option<usize>| {
            moving
                .iter()
                .filter(|&&j| Some(j) != skip)
                .fold(Poly::one(), |acc, &j| acc.mul(&self.den[j].0))
        };
        let mut correction = Poly::zero();
        for &i in &moving {
            let (f, p) = &self.den[i];
            let term = f
                .diff(s)
                .scale(&Rational::from_integer((*p).into()))
                .mul(&product_except(Some(i)));
            correction = correction.add(&term);
        }
        let num = dnum.mul(&product_except(None)).sub(&self.num.mul(&correction));
        let mut den = self.den.clone();
        for &i in &moving {
            den[i].1 = den[i].1.saturating_add(1);
        }
        finish(num, den)
    }

    /// Substitutes `value` for `s`. [`SymError::DivisionByZero`] if a
    /// denominator becomes zero.
    pub fn subs(&self, s: &Symbol, value: &Expr) -> Result<Expr, SymError> {
        let mut map = BTreeMap::new();
        map.insert(s.clone(), value.clone());
        self.subs_all(&map)
    }

    /// Substitutes all mapped symbols simultaneously (a value's own symbols
    /// are not substituted again). [`SymError::DivisionByZero`] if a
    /// denominator becomes zero.
    pub fn subs_all(&self, map: &BTreeMap<Symbol, Expr>) -> Result<Expr, SymError> {
        let relevant: BTreeMap<Symbol, Expr> = map
            .iter()
            .filter(|(s, _)| self.depends_on(s))
            .map(|(s, v)| (s.clone(), v.clone()))
            .collect();
        if relevant.is_empty() {
            return Ok(self.clone());
        }
        let polys: Option<BTreeMap<Symbol, Poly>> = relevant
            .iter()
            .map(|(s, v)| v.as_poly().map(|p| (s.clone(), p.clone())))
            .collect();
        let apply = |p: &Poly| -> Expr {
            match &polys {
                Some(pm) => Expr::from_poly(p.subs_all(pm)),
                None => subs_poly(p, &relevant),
            }
        };
        let num = apply(&self.num);
        let mut den = Expr::one();
        for (f, p) in &self.den {
            den = den.mul(&apply(f).pow_u32(*p));
        }
        num.div(&den)
    }

    /// The symbols occurring in the expression.
    pub fn symbols(&self) -> BTreeSet<Symbol> {
        let mut out = BTreeSet::new();
        self.num.collect_symbols(&mut out);
        for (f, _) in &self.den {
            f.collect_symbols(&mut out);
        }
        out
    }

    /// Whether `s` occurs in the expression.
    pub fn depends_on(&self, s: &Symbol) -> bool {
        self.num.depends_on(s) || self.den.iter().any(|(f, _)| f.depends_on(s))
    }

    /// Numeric value; `lookup` gives each symbol's value (it is called for
    /// every occurrence of a symbol in a term, so it should be cheap).
    ///
    /// Errors: [`SymError::UnknownSymbol`] if `lookup` returns `None`;
    /// [`SymError::NonFinite`] if the result is not finite (for example a
    /// denominator evaluates to zero).
    pub fn eval(&self, lookup: &dyn Fn(&Symbol) -> Option<f64>) -> Result<f64, SymError> {
        // Every symbol of the expression is in a term of the numerator or of a denominator
        // factor, so evaluating them names the first unknown one.
        let n = self.num.eval_raw(lookup)?;
        let mut d = 1.0_f64;
        for (f, p) in &self.den {
            let v = f.eval_raw(lookup)?;
            if v == 0.0 {
                return Err(SymError::NonFinite(format!(
                    "denominator factor `{}` evaluates to zero",
                    print::abbreviate(&f.to_string())
                )));
            }
            d *= match i32::try_from(*p) {
                Ok(p) => v.powi(p),
                Err(_) => v.powf(f64::from(*p)),
            };
        }
        let r = n / d;
        if r.is_finite() {
            Ok(r)
        } else {
            Err(SymError::NonFinite(format!(
                "value of `{}` is {r}",
                print::abbreviate(&self.to_text())
            )))
        }
    }

    /// Treating the given symbols as variables: the polynomial coefficient of
    /// the monomial `Π vars^exps` (exps given as pairs), i.e. the part of the
    /// expression that multiplies exactly that monomial in those variables,
    /// with everything else a coefficient.
    ///
    /// Symbols named in `monomial` count as variables even if missing from
    /// `variables`; zero exponents and repeated symbols are allowed (`x^0 =
    /// 1`, `x*x = x^2`). The denominator is kept as part of every coefficient,
    /// so `Σ coefficient(m) * m` over the monomials of
    /// [`Expr::polynomial_terms`] always reproduces the expression, even if
    /// the denominator depends on the variables (in which case the expression
    /// is not a polynomial in them and the "coefficients" still contain them).
    pub fn coefficient(&self, monomial: &[(Symbol, u32)], variables: &BTreeSet<Symbol>) -> Expr {
        let target = Monomial::from_factors(monomial);
        let is_var = |s: &Symbol| variables.contains(s) || target.degree_in(s) > 0;
        let mut out: Vec<Term> = Vec::new();
        for (m, c) in self.num.raw_terms() {
            let (vars, rest) = split_monomial(m, &is_var);
            if vars == target {
                out.push((rest, c.clone()));
            }
        }
        finish(Poly::from_unsorted(out), self.den.clone())
    }

    /// Treating the given symbols as variables: every monomial in them that
    /// occurs in the numerator, with its coefficient (see
    /// [`Expr::coefficient`]), largest monomial first in the engine's
    /// monomial order.
    pub fn polynomial_terms(&self, variables: &BTreeSet<Symbol>) -> Vec<(Vec<(Symbol, u32)>, Expr)> {
        let is_var = |s: &Symbol| variables.contains(s);
        let mut groups: BTreeMap<Monomial, Vec<Term>> = BTreeMap::new();
        for (m, c) in self.num.raw_terms() {
            let (vars, rest) = split_monomial(m, &is_var);
            groups.entry(vars).or_default().push((rest, c.clone()));
        }
        groups
            .into_iter()
            .rev()
            .map(|(m, terms)| {
                (
                    m.factors().to_vec(),
                    finish(Poly::from_unsorted(terms), self.den.clone()),
                )
            })
            .collect()
    }

    /// The text form (same as `Display`): e.g. `m_7*m_8/(m_7 + m_8)`.
    pub fn to_text(&self) -> String {
        print::expr_text(self)
    }

    /// LaTeX form, with `name` giving the LaTeX for each symbol name (for
    /// example [`latex_name`](super::latex_name)).
    pub fn to_latex(&self, name: &dyn Fn(&str) -> String) -> String {
        print::expr_latex(self, name)
    }
}

/// Substitutes expressions into a polynomial.
fn subs_poly(p: &Poly, map: &BTreeMap<Symbol, Expr>) -> Expr {
    let mut powers: HashMap<(Symbol, u32), Expr> = HashMap::default();
    let mut terms: Vec<Expr> = Vec::with_capacity(p.len());
    for (m, c) in p.raw_terms() {
        let mut kept = Vec::new();
        let mut acc = Expr::rational(c.clone());
        for (s, e) in m.factors() {
            match map.get(s) {
                Some(v) => {
                    let pw = powers.entry((s.clone(), *e)).or_insert_with(|| v.pow_u32(*e));
                    acc = acc.mul(pw);
                }
                None => kept.push((s.clone(), *e)),
            }
        }
        terms.push(acc.mul_monomial(&Monomial::from_factors(&kept)));
    }
    Expr::sum(&terms)
}

impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&print::expr_text(self))
    }
}

impl fmt::Debug for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Expr({self})")
    }
}

impl From<i64> for Expr {
    fn from(v: i64) -> Expr {
        Expr::int(v)
    }
}

impl From<Rational> for Expr {
    fn from(r: Rational) -> Expr {
        Expr::rational(r)
    }
}

impl From<Poly> for Expr {
    fn from(p: Poly) -> Expr {
        Expr::from_poly(p)
    }
}

impl From<&Symbol> for Expr {
    fn from(s: &Symbol) -> Expr {
        Expr::symbol(s)
    }
}

macro_rules! binary_op {
    ($trait:ident, $method:ident, $assign_trait:ident, $assign_method:ident) => {
        impl ops::$trait<&Expr> for &Expr {
            type Output = Expr;
            fn $method(self, rhs: &Expr) -> Expr {
                Expr::$method(self, rhs)
            }
        }
        impl ops::$trait<Expr> for &Expr {
            type Output = Expr;
            fn $method(self, rhs: Expr) -> Expr {
                Expr::$method(self, &rhs)
            }
        }
        impl ops::$trait<&Expr> for Expr {
            type Output = Expr;
            fn $method(self, rhs: &Expr) -> Expr {
                Expr::$method(&self, rhs)
            }
        }
        impl ops::$trait<Expr> for Expr {
            type Output = Expr;
            fn $method(self, rhs: Expr) -> Expr {
                Expr::$method(&self, &rhs)
            }
        }
        impl ops::$assign_trait<&Expr> for Expr {
            fn $assign_method(&mut self, rhs: &Expr) {
                *self = Expr::$method(self, rhs);
            }
        }
        impl ops::$assign_trait<Expr> for Expr {
            fn $assign_method(&mut self, rhs: Expr) {
                *self = Expr::$method(self, &rhs);
            }
        }
    };
}

binary_op!(Add, add, AddAssign, add_assign);
binary_op!(Sub, sub, SubAssign, sub_assign);
binary_op!(Mul, mul, MulAssign, mul_assign);

impl ops::Neg for Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        Expr::neg(&self)
    }
}

impl ops::Neg for &Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        Expr::neg(self)
    }
}

impl Sum for Expr {
    fn sum<I: Iterator<Item = Expr>>(iter: I) -> Expr {
        let v: Vec<Expr> = iter.collect();
        Expr::sum(&v)
    }
}

impl<'a> Sum<&'a Expr> for Expr {
    fn sum<I: Iterator<Item = &'a Expr>>(iter: I) -> Expr {
        Expr::sum(iter)
    }
}

impl Product for Expr {
    fn product<I: Iterator<Item = Expr>>(iter: I) -> Expr {
        iter.fold(Expr::one(), |acc, x| acc.mul(&x))
    }
}

impl<'a> Product<&'a Expr> for Expr {
    fn product<I: Iterator<Item = &'a Expr>>(iter: I) -> Expr {
        iter.fold(Expr::one(), |acc, x| acc.mul(x))
    }
}

impl One for Expr {
    fn one() -> Expr {
        Expr::one()
    }
}

impl Zero for Expr {
    fn zero() -> Expr {
        Expr::zero()
    }
    fn is_zero(&self) -> bool {
        Expr::is_zero(self)
    }
}

#[cfg(test)]
mod tests {
    use super::super::parse::parse_expr;
    use super::*;

    fn ex(src: &str) -> Expr {
        parse_expr(src)
            .expect("test input parses")
            .to_expr(&mut |n| Expr::var(n))
            .expect("test input is well defined")
    }

    fn v(name: &str) -> Expr {
        Expr::var(name)
    }

    fn sym(name: &str) -> Symbol {
        Symbol::new(name)
    }

    fn q(n: i64, d: i64) -> Rational {
        Rational::new(n.into(), d.into())
    }

    /// Deterministic xorshift generator for randomised tests.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
        fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }
        /// Uniform in [lo, hi).
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            let unit = (self.next() >> 11) as f64 / (1u64 << 53) as f64;
            lo + (hi - lo) * unit
        }
    }

    fn lookup<'a>(values: &'a [(&'a str, f64)]) -> impl Fn(&Symbol) -> Option<f64> + 'a {
        move |s: &Symbol| values.iter().find(|(n, _)| *n == s.name()).map(|(_, x)| *x)
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-12)
    }

    #[test]
    fn same_expression_in_any_order_is_identical() {
        let (a, b, c, d) = (v("a"), v("b"), v("c"), v("d"));
        let half = Expr::rational(q(1, 2));
        let e1 = &(&a + &(&b * &c)) - &(&half * &d);
        let e2 = &(&(&c * &b) - &(&d * &half)) + &a;
        let e3 = -(&(&d * &half) - &a - &(&b * &c));
        assert_eq!(e1, e2);
        assert_eq!(e1, e3);
        assert_eq!(e1.to_text(), "a + b*c - 1/2*d");
        assert_eq!(e2.to_text(), e3.to_text());

        // With denominators: a/(a + b) + b/c in different orders and groupings.
        let s = &a + &b;
        let f1 = a.div(&s).expect("non-zero") + b.div(&c).expect("non-zero");
        let f2 = b.div(&c).expect("non-zero") + a.div(&(&b + &a)).expect("non-zero");
        let f3 = (&a * &c + &b * &s).div(&(&c * &s)).expect("non-zero");
        assert_eq!(f1, f2);
        assert_eq!(f1, f3);
        assert_eq!(f1.to_text(), "(a*b + a*c + b^2)/(c*(a + b))");

        use std::collections::hash_map::DefaultHasher;
        use std::hash::{Hash, Hasher};
        let h = |e: &Expr| {
            let mut hs = DefaultHasher::new();
            e.hash(&mut hs);
            hs.finish()
        };
        assert_eq!(h(&f1), h(&f3));
    }

    #[test]
    fn expansion_and_zero() {
        assert_eq!(ex("(a+b)^2").to_text(), "a^2 + 2*a*b + b^2");
        assert_eq!(ex("(a-b)^3").to_text(), "a^3 - 3*a^2*b + 3*a*b^2 - b^3");
        let z = ex("a - a");
        assert!(z.is_zero());
        assert_eq!(z, Expr::zero());
        assert_eq!(z.to_text(), "0");
        let z2 = ex("1/(a+b) - 1/(b+a)");
        assert_eq!(z2, Expr::zero());
        assert!(z2.denominator_factors().is_empty());
        assert!(ex("x/x").is_one());
    }

    #[test]
    fn documented_simplifications() {
        let lhs = ex("m_7*m_8^2/(m_7+m_8)^2 + m_7^2*m_8/(m_7+m_8)^2");
        assert_eq!(lhs, ex("m_7*m_8/(m_7+m_8)"));
        assert_eq!(lhs.to_text(), "m_7*m_8/(m_7 + m_8)");
        assert_eq!(ex("(a^2-b^2)/(a+b)"), ex("a - b"));
        assert_eq!(ex("x/x"), Expr::one());
        assert_eq!(ex("(2*a+2*b)/(a+b)"), Expr::int(2));
        assert_eq!(ex("(a+b)/(2*a+2*b)"), Expr::rational(q(1, 2)));
        assert_eq!(ex("(b*k + b*m)/b"), ex("k + m"));
        // Monomial content of a divisor becomes separate factors.
        let e = ex("1/(b*k + b*m)");
        let den: Vec<String> = e
            .denominator_factors()
            .iter()
            .map(|(f, p)| format!("{f}^{p}"))
            .collect();
        assert_eq!(den, ["b^1", "k + m^1"]);
        let e = ex("x/(b_1^2*m_t)");
        assert_eq!(e.denominator_factors().len(), 2);
        assert_eq!(e.to_text(), "x/(b_1^2*m_t)");
        // Signs and contents are pulled out of denominators.
        assert_eq!(ex("x/(-2*a - 2*b)").to_text(), "-x/(2*(a + b))");
        assert_eq!(ex("1/(1 - a)").to_text(), "-1/(a - 1)");
    }

    #[test]
    fn documented_limitation_without_gcd() {
        let e = ex("(x^2 - 1)/(x^2 + 3*x + 2)");
        assert_eq!(e.to_text(), "(x^2 - 1)/(x^2 + 3*x + 2)");
        assert_ne!(e, ex("(x - 1)/(x + 2)"));
        // Once one of the factors is known, the rest follows.
        assert_eq!(e.mul(&ex("x + 2")), ex("x - 1"));
        assert_eq!(ex("(x^2 - 1)/((x + 1)*(x + 2))"), ex("(x - 1)/(x + 2)"));
        // An exact square is recognised even when expanded.
        assert_eq!(ex("(x^2 - 1)/(x^2 + 2*x + 1)").to_text(), "(x - 1)/(x + 1)");
    }

    #[test]
    fn full_car_stiffness_matrix() {
        // Body heave z, pitch th, roll ph on four springs k_i at (a_i, c_i),
        // each over an unsprung mass with tyre stiffness kt_i.
        let z = ["z", "th", "ph", "u_1", "u_2", "u_3", "u_4"];
        let mut pe = Expr::zero();
        for i in 1..=4 {
            let corner = ex(&format!("z + a_{i}*th + c_{i}*ph - u_{i}"));
            pe += ex(&format!("k_{i}/2")) * corner.powi(2).expect("small");
            pe += ex(&format!("kt_{i}/2*u_{i}^2"));
        }
        let vars: BTreeSet<Symbol> = z.iter().map(|n| sym(n)).collect();
        let entry = |a: &str, b: &str| {
            let (sa, sb) = (sym(a), sym(b));
            let by_diff = pe.diff(&sa).diff(&sb);
            let by_coef = if a == b {
                pe.coefficient(&[(sa, 2)], &vars).scale(&q(2, 1))
            } else {
                pe.coefficient(&[(sa, 1), (sb, 1)], &vars)
            };
            assert_eq!(by_diff, by_coef, "K[{a}][{b}]");
            by_diff
        };
        assert_eq!(entry("z", "z"), ex("k_1 + k_2 + k_3 + k_4"));
        assert_eq!(entry("z", "th"), ex("a_1*k_1 + a_2*k_2 + a_3*k_3 + a_4*k_4"));
        assert_eq!(
            entry("th", "th").to_text(),
            "a_1^2*k_1 + a_2^2*k_2 + a_3^2*k_3 + a_4^2*k_4"
        );
        assert_eq!(
            entry("th", "ph"),
            ex("a_1*c_1*k_1 + a_2*c_2*k_2 + a_3*c_3*k_3 + a_4*c_4*k_4")
        );
        assert_eq!(entry("u_2", "u_2"), ex("k_2 + kt_2"));
        assert_eq!(entry("u_2", "th"), ex("-a_2*k_2"));
        assert!(entry("u_1", "u_2").is_zero());
        // Symmetric.
        for a in z {
            for b in z {
                assert_eq!(pe.diff(&sym(a)).diff(&sym(b)), pe.diff(&sym(b)).diff(&sym(a)));
            }
        }
    }

    #[test]
    fn expanded_products_in_divisors_are_split_by_known_factors() {
        let x = v("x");
        let product = ex("(a + b)*(c + d)");
        assert!(product.denominator_factors().is_empty());
        let e = x.div(&product).expect("non-zero");
        assert_eq!(e.to_text(), "x/(a*c + a*d + b*c + b*d)");
        let one_over_ab = Expr::one().div(&ex("a + b")).expect("non-zero");
        // Adding 1/(a + b) splits the product into its two factors.
        let sum = &e + &one_over_ab;
        assert_eq!(sum.to_text(), "(c + d + x)/((a + b)*(c + d))");
        // So does multiplying.
        let prod = &e * &one_over_ab;
        assert_eq!(prod.to_text(), "x/((a + b)^2*(c + d))");
        // The known factor may also come second.
        let prod2 = &one_over_ab * &e;
        assert_eq!(prod, prod2);
        // A factor of an existing factor's square.
        let sq = Expr::one().div(&ex("(a + b)^2*(c + d)")).expect("non-zero");
        let mixed = &sq * &one_over_ab.div(&ex("c + d")).expect("non-zero");
        assert_eq!(mixed.to_text(), "1/((a + b)^3*(c + d)^2)");
    }

    #[test]
    fn denominator_factors_are_refined() {
        // (a + b) and (a + b)^2 written out share the factor a + b.
        let e = ex("1/(a+b) * 1/(a^2 + 2*a*b + b^2)");
        assert_eq!(e.to_text(), "1/(a + b)^3");
        let e = ex("(a + b)/(a^2 + 2*a*b + b^2)");
        assert_eq!(e.to_text(), "1/(a + b)");
        let e = ex("1/((a+b)*(a+b)) + 1/(a+b)");
        assert_eq!(e.to_text(), "(a + b + 1)/(a + b)^2");
        // A product of two binomials divided by one of them.
        let e = ex("1/((a + b)*(c + d)) * (a + b)");
        assert_eq!(e.to_text(), "1/(c + d)");
        let e = ex("1/((a + b)*(c + d)) + 1/(c + d)");
        assert_eq!(e, ex("(1 + a + b)/((a+b)*(c+d))"));
        // Factors that do not divide each other stay separate.
        let e = ex("1/(a + b) + 1/(a + c)");
        assert_eq!(e.denominator_factors().len(), 2);
        assert_eq!(e.to_text(), "(2*a + b + c)/((a + b)*(a + c))");
    }

    #[test]
    fn exact_powers_in_divisors_stay_factored() {
        let (a, b, x) = (v("a"), v("b"), v("x"));
        let s = &a + &b;
        let e = x.div(&s.powi(2).expect("small")).expect("non-zero");
        assert_eq!(e.denominator_factors(), &[(s.numerator().clone(), 2)]);
        assert_eq!(e.to_text(), "x/(a + b)^2");
        let e = x.div(&ex("(a - 2*b + 3)^3*c^2")).expect("non-zero");
        assert_eq!(e.to_text(), "x/(c^2*(a - 2*b + 3)^3)");
        let e = x.div(&ex("(a + b)^6")).expect("non-zero");
        assert_eq!(e.to_text(), "x/(a + b)^6");
        let e = x.div(&ex("4*(a + b)^2")).expect("non-zero");
        assert_eq!(e.to_text(), "x/(4*(a + b)^2)");
        // Not powers.
        assert_eq!(
            x.div(&ex("a^2 + b^2")).expect("non-zero").to_text(),
            "x/(a^2 + b^2)"
        );
        assert_eq!(
            x.div(&ex("a^2 + 2*a*b + 2*b^2")).expect("non-zero").to_text(),
            "x/(a^2 + 2*a*b + 2*b^2)"
        );
        assert_eq!(
            x.div(&ex("a^4 + b^4 + c^4")).expect("non-zero").to_text(),
            "x/(a^4 + b^4 + c^4)"
        );
    }

    #[test]
    fn division_by_zero_is_an_error() {
        assert_eq!(v("a").div(&Expr::zero()), Err(SymError::DivisionByZero));
        assert_eq!(v("a").div(&ex("b - b")), Err(SymError::DivisionByZero));
        assert_eq!(Expr::ratio(1, 0), Err(SymError::DivisionByZero));
        assert_eq!(Expr::zero().powi(-1), Err(SymError::DivisionByZero));
        assert_eq!(Expr::zero().powi(0), Ok(Expr::one()));
        let e = ex("1/(a - b)");
        assert_eq!(e.subs(&sym("a"), &v("b")), Err(SymError::DivisionByZero));
        assert_eq!(
            parse_expr("x/(y - y)")
                .expect("parses")
                .to_expr(&mut |n| Expr::var(n)),
            Err(SymError::DivisionByZero)
        );
        assert_eq!(Expr::ratio(6, -4), Ok(Expr::rational(q(-3, 2))));
    }

    #[test]
    fn powers() {
        assert_eq!(ex("x^-2"), ex("1/(x*x)"));
        assert_eq!(ex("(a+b)^-1 * (a+b)^3"), ex("(a+b)^2"));
        assert_eq!(ex("(x/(a+b))^2").to_text(), "x^2/(a + b)^2");
        assert_eq!(ex("(2/3)^-2"), Expr::rational(q(9, 4)));
        assert_eq!(v("x").powi(5000), Err(SymError::Overflow));
        let big = v("x").powi(4096).expect("within limits");
        let bigger = big.powi(4096).expect("exponent 2^24 fits");
        assert_eq!(bigger.powi(4096), Err(SymError::Overflow));
        assert_eq!(v("x").powi(i32::MIN), Err(SymError::Overflow));
    }

    #[test]
    fn substitution() {
        // Constraint elimination: x_t = m_8/(m_7 + m_8) * y.
        let ke = ex("1/2*m_7*x_t^2 + 1/2*m_8*(y - x_t)^2");
        let xt = ex("m_8/(m_7+m_8)*y");
        let r = ke.subs(&sym("x_t"), &xt).expect("no zero denominators");
        assert_eq!(r, ex("1/2*m_7*m_8/(m_7+m_8)*y^2"));
        assert_eq!(r.to_text(), "m_7*m_8*y^2/(2*(m_7 + m_8))");
        // Substitution into denominators.
        let e = ex("a/(b + c)");
        assert_eq!(e.subs(&sym("c"), &ex("b")).expect("ok"), ex("a/(2*b)"));
        assert_eq!(e.subs(&sym("b"), &ex("1/c")).expect("ok"), ex("a*c/(1 + c^2)"));
        // Simultaneous substitution swaps.
        let mut map = BTreeMap::new();
        map.insert(sym("a"), v("b"));
        map.insert(sym("b"), v("a"));
        assert_eq!(
            ex("a^2*b/(a + 2*b)").subs_all(&map).expect("ok"),
            ex("b^2*a/(b + 2*a)")
        );
        // Unrelated symbols leave the expression unchanged.
        assert_eq!(e.subs(&sym("z"), &Expr::zero()).expect("ok"), e);
        // Numeric substitution matches evaluation.
        let mut nums = BTreeMap::new();
        nums.insert(sym("a"), Expr::rational(q(3, 2)));
        nums.insert(sym("b"), Expr::int(2));
        nums.insert(sym("c"), Expr::rational(q(-1, 4)));
        let val = e.subs_all(&nums).expect("ok").as_rational().expect("constant");
        assert_eq!(val, q(6, 7));
    }

    #[test]
    fn derivatives_exact() {
        let p = ex("x^3*y + 5*x*y^2 + 7");
        assert_eq!(p.diff(&sym("x")), ex("3*x^2*y + 5*y^2"));
        assert_eq!(p.diff(&sym("y")), ex("x^3 + 10*x*y"));
        assert!(p.diff(&sym("z")).is_zero());
        // Product rule.
        let (f, g) = (ex("x^2 + a*x"), ex("b*x^3 - 1"));
        let x = sym("x");
        assert_eq!((&f * &g).diff(&x), f.diff(&x) * &g + &f * g.diff(&x));
        // Quotient rule against (N'D - ND')/D^2 computed with expanded polynomials.
        let n = ex("a*x^2 + b");
        let d = ex("(x + c)^2*(a*x + 1)");
        let quotient = n.div(&d).expect("non-zero");
        let expected = (n.diff(&x) * &d - &n * d.diff(&x))
            .div(&(&d * &d))
            .expect("non-zero");
        assert_eq!(quotient.diff(&x), expected);
        // Only factors depending on the variable gain a power.
        let e = ex("x/(m*(x + 1))");
        assert_eq!(e.diff(&x).to_text(), "1/(m*(x + 1)^2)");
        assert_eq!(e.diff(&sym("m")), ex("-x/(m^2*(x+1))"));
    }

    #[test]
    fn quotient_rule_matches_finite_differences() {
        let e = ex("(a*x^2 + b*x*y - 3)/((x + c)^2*(a*y + x^2 + 1)) + x*y/(a + b)");
        let mut rng = Rng(0x5eed_1234_abcd_ef01);
        for _ in 0..50 {
            let vals: Vec<(&str, f64)> = ["a", "b", "c", "x", "y"]
                .iter()
                .map(|n| (*n, rng.uniform(0.5, 2.5)))
                .collect();
            for var in ["x", "y", "a", "c"] {
                let d = e.diff(&sym(var));
                let exact = d.eval(&lookup(&vals)).expect("finite");
                let h = 1e-5;
                let shifted = |delta: f64| {
                    let moved: Vec<(&str, f64)> = vals
                        .iter()
                        .map(|(n, x)| (*n, if *n == var { x + delta } else { *x }))
                        .collect();
                    e.eval(&lookup(&moved)).expect("finite")
                };
                let numeric = (shifted(h) - shifted(-h)) / (2.0 * h);
                assert!(
                    (exact - numeric).abs() <= 1e-6 * (1.0 + exact.abs()),
                    "d/d{var}: {exact} vs {numeric}"
                );
            }
        }
    }

    #[test]
    fn mass_matrix_from_quadratic_form() {
        let t = ex("1/2*m*(v1 + b*v2)^2");
        let vars: BTreeSet<Symbol> = [sym("v1"), sym("v2")].into_iter().collect();
        let c11 = t.coefficient(&[(sym("v1"), 2)], &vars);
        let c12 = t.coefficient(&[(sym("v1"), 1), (sym("v2"), 1)], &vars);
        let c22 = t.coefficient(&[(sym("v2"), 2)], &vars);
        // M = [[m, b*m], [b*m, b^2*m]].
        assert_eq!(c11.scale(&q(2, 1)), ex("m"));
        assert_eq!(c12, ex("b*m"));
        assert_eq!(c22.scale(&q(2, 1)), ex("b^2*m"));
        // The same entries from second derivatives.
        let (v1, v2) = (sym("v1"), sym("v2"));
        assert_eq!(t.diff(&v1).diff(&v1), ex("m"));
        assert_eq!(t.diff(&v1).diff(&v2), c12);
        assert_eq!(t.diff(&v2).diff(&v2), ex("b^2*m"));
        // Absent monomials, order and duplicates in the request.
        assert!(t.coefficient(&[(sym("v1"), 1)], &vars).is_zero());
        assert!(t.coefficient(&[], &vars).is_zero());
        assert_eq!(
            t.coefficient(&[(sym("v2"), 1), (sym("v1"), 1), (sym("b"), 0)], &vars),
            c12
        );
        assert_eq!(t.coefficient(&[(sym("v1"), 1), (sym("v1"), 1)], &vars), c11);
        // A symbol named in the monomial counts as a variable.
        assert_eq!(
            ex("a*x + b*x*y").coefficient(&[(sym("x"), 1)], &BTreeSet::new()),
            ex("a + b*y")
        );
        // Coefficients keep the denominator.
        let e = ex("(m_7*v^2 + k*v)/(m_7 + m_8)");
        let vs: BTreeSet<Symbol> = [sym("v")].into_iter().collect();
        assert_eq!(e.coefficient(&[(sym("v"), 2)], &vs), ex("m_7/(m_7+m_8)"));
        assert_eq!(e.coefficient(&[], &vs), Expr::zero());
    }

    #[test]
    fn polynomial_terms_reconstruct_the_expression() {
        let e = ex("(a*x^2 + b*x*y - 3 + c*y^2*a)/(a + b) + x");
        let vars: BTreeSet<Symbol> = [sym("x"), sym("y")].into_iter().collect();
        let terms = e.polynomial_terms(&vars);
        let names: Vec<String> = terms
            .iter()
            .map(|(m, c)| format!("{}: {c}", Expr::from_poly(Poly::monomial(q(1, 1), m))))
            .collect();
        assert_eq!(
            names,
            [
                "x^2: a/(a + b)",
                "x*y: b/(a + b)",
                "x: 1",
                "y^2: a*c/(a + b)",
                "1: -3/(a + b)"
            ]
        );
        let rebuilt: Expr = terms
            .iter()
            .map(|(m, c)| c * Expr::from_poly(Poly::monomial(q(1, 1), m)))
            .sum();
        assert_eq!(rebuilt, e);
    }

    #[test]
    fn evaluation() {
        let e = ex("(a + b)/(c*(d + e)^2)");
        let vals = [("a", 1.0), ("b", 2.0), ("c", 4.0), ("d", 0.5), ("e", 1.0)];
        assert_eq!(e.eval(&lookup(&vals)), Ok(3.0 / (4.0 * 2.25)));
        let e2 = ex("1/2*m*v^2 - k*x^2/3");
        let vals2 = [("m", 2.0), ("v", 3.0), ("k", 6.0), ("x", 0.5)];
        assert_eq!(e2.eval(&lookup(&vals2)), Ok(9.0 - 0.5));
        assert_eq!(e.eval(&|_| None), Err(SymError::UnknownSymbol("a".into())));
        let pole = [("a", 1.0), ("b", 2.0), ("c", 4.0), ("d", 1.0), ("e", -1.0)];
        assert!(matches!(e.eval(&lookup(&pole)), Err(SymError::NonFinite(_))));
        let overflow = [("x", 1e300)];
        assert!(matches!(
            ex("x^2").eval(&lookup(&overflow)),
            Err(SymError::NonFinite(_))
        ));
        assert_eq!(Expr::rational(q(1, 3)).eval(&|_| None), Ok(1.0 / 3.0));
    }

    #[test]
    fn queries_and_operators() {
        let e = ex("a*x/(b + c)");
        let names: Vec<String> = e.symbols().iter().map(|s| s.name().to_string()).collect();
        assert_eq!(names, ["a", "b", "c", "x"]);
        assert!(e.depends_on(&sym("c")));
        assert!(!e.depends_on(&sym("d")));
        assert_eq!(Expr::int(3).as_rational(), Some(q(3, 1)));
        assert_eq!(e.as_rational(), None);
        assert_eq!(v("m").as_symbol(), Some(&sym("m")));
        assert_eq!(e.numerator().to_string(), "a*x");
        assert_eq!(e.denominator().to_string(), "b + c");
        assert_eq!(
            Expr::fraction(&Poly::one(), &Poly::zero()),
            Err(SymError::DivisionByZero)
        );
        let mut acc = Expr::zero();
        acc += v("a");
        acc -= &v("b");
        acc *= Expr::int(2);
        assert_eq!(acc, ex("2*a - 2*b"));
        let p: Expr = [v("a"), v("b")].iter().product();
        assert_eq!(p, ex("a*b"));
        assert_eq!(-&p, ex("-a*b"));
        assert_eq!(Expr::default(), Expr::zero());
        assert_eq!(format!("{:?}", ex("1/m")), "Expr(1/m)");
        assert_eq!(e.scale(&q(0, 1)), Expr::zero());
    }

    /// A random expression tree over a few symbols.
    #[derive(Debug)]
    enum Tree {
        Sym(&'static str),
        Int(i64),
        Add(Box<Tree>, Box<Tree>),
        Sub(Box<Tree>, Box<Tree>),
        Mul(Box<Tree>, Box<Tree>),
        Div(Box<Tree>, Box<Tree>),
        Neg(Box<Tree>),
        Pow(Box<Tree>, i32),
    }

    const NAMES: [&str; 4] = ["a", "b", "c", "d"];

    fn random_tree(rng: &mut Rng, depth: u32) -> Tree {
        if depth == 0 || rng.below(4) == 0 {
            return if rng.below(3) == 0 {
                Tree::Int(rng.below(7) as i64 - 3)
            } else {
                Tree::Sym(NAMES[rng.below(4) as usize])
            };
        }
        let mut sub = || Box::new(random_tree(rng, depth - 1));
        let (l, r) = (sub(), sub());
        match rng.below(8) {
            0 | 1 => Tree::Add(l, r),
            2 => Tree::Sub(l, r),
            3 | 4 => Tree::Mul(l, r),
            5 => Tree::Div(l, r),
            // A division by a sum of symbols (non-zero at positive values).
            6 => Tree::Div(
                l,
                Box::new(Tree::Add(
                    Box::new(Tree::Sym(NAMES[rng.below(4) as usize])),
                    Box::new(Tree::Sym(NAMES[rng.below(4) as usize])),
                )),
            ),
            _ => {
                if rng.below(2) == 0 {
                    Tree::Neg(l)
                } else {
                    Tree::Pow(l, rng.below(5) as i32 - 2)
                }
            }
        }
    }

    /// Direct numeric evaluation; `None` near a pole.
    fn eval_tree(t: &Tree, vals: &[(&str, f64)]) -> Option<f64> {
        Some(match t {
            Tree::Sym(n) => vals.iter().find(|(m, _)| m == n)?.1,
            Tree::Int(i) => *i as f64,
            Tree::Add(a, b) => eval_tree(a, vals)? + eval_tree(b, vals)?,
            Tree::Sub(a, b) => eval_tree(a, vals)? - eval_tree(b, vals)?,
            Tree::Mul(a, b) => eval_tree(a, vals)? * eval_tree(b, vals)?,
            Tree::Div(a, b) => {
                let d = eval_tree(b, vals)?;
                if d.abs() < 1e-3 {
                    return None;
                }
                eval_tree(a, vals)? / d
            }
            Tree::Neg(a) => -eval_tree(a, vals)?,
            Tree::Pow(a, n) => {
                let x = eval_tree(a, vals)?;
                if *n < 0 && x.abs() < 1e-3 {
                    return None;
                }
                x.powi(*n)
            }
        })
    }

    /// Exact evaluation at rational points; `None` at a pole.
    fn exact_tree(t: &Tree, vals: &[(&str, Rational)]) -> Option<Rational> {
        Some(match t {
            Tree::Sym(n) => vals.iter().find(|(m, _)| m == n)?.1.clone(),
            Tree::Int(i) => q(*i, 1),
            Tree::Add(a, b) => exact_tree(a, vals)? + exact_tree(b, vals)?,
            Tree::Sub(a, b) => exact_tree(a, vals)? - exact_tree(b, vals)?,
            Tree::Mul(a, b) => exact_tree(a, vals)? * exact_tree(b, vals)?,
            Tree::Div(a, b) => {
                let d = exact_tree(b, vals)?;
                if d.is_zero() {
                    return None;
                }
                exact_tree(a, vals)? / d
            }
            Tree::Neg(a) => -exact_tree(a, vals)?,
            Tree::Pow(a, n) => {
                let x = exact_tree(a, vals)?;
                if *n < 0 && x.is_zero() {
                    return None;
                }
                if *n == 0 { q(1, 1) } else { x.pow(*n) }
            }
        })
    }

    fn build_tree(t: &Tree) -> Result<Expr, SymError> {
        Ok(match t {
            Tree::Sym(n) => v(n),
            Tree::Int(i) => Expr::int(*i),
            Tree::Add(a, b) => build_tree(a)? + build_tree(b)?,
            Tree::Sub(a, b) => build_tree(a)? - build_tree(b)?,
            Tree::Mul(a, b) => build_tree(a)? * build_tree(b)?,
            Tree::Div(a, b) => build_tree(a)?.div(&build_tree(b)?)?,
            Tree::Neg(a) => -build_tree(a)?,
            Tree::Pow(a, n) => build_tree(a)?.powi(*n)?,
        })
    }

    #[test]
    fn random_trees_match_numeric_and_exact_evaluation() {
        let mut rng = Rng(0x0123_4567_89ab_cdef);
        let (mut compared, mut exact_compared) = (0, 0);
        for _ in 0..400 {
            let tree = random_tree(&mut rng, 4);
            let Ok(e) = build_tree(&tree) else {
                // Only an identically zero divisor may fail.
                continue;
            };
            // Canonical invariants.
            for (f, p) in e.denominator_factors() {
                assert!(*p > 0 && !f.is_constant(), "{e}");
                assert_eq!(f.content(), q(1, 1), "primitive factor in {e}");
                assert!(e.numerator().div_exact(f).is_none(), "uncancelled {f} in {e}");
            }
            // Printed text parses back to the same expression.
            assert_eq!(ex(&e.to_text()), e, "round trip of {}", e.to_text());
            for _ in 0..3 {
                let vals: Vec<(&str, f64)> = NAMES.iter().map(|n| (*n, rng.uniform(0.5, 2.5))).collect();
                if let Some(want) = eval_tree(&tree, &vals)
                    && want.is_finite()
                    && want.abs() < 1e12
                {
                    let got = e.eval(&lookup(&vals)).expect("finite away from poles");
                    assert!(close(got, want, 1e-6), "{tree:?}: {got} vs {want}");
                    compared += 1;
                }
                let rvals: Vec<(&str, Rational)> = NAMES
                    .iter()
                    .map(|n| (*n, q(rng.below(40) as i64 - 20, rng.below(7) as i64 + 1)))
                    .collect();
                if let Some(want) = exact_tree(&tree, &rvals) {
                    let map: BTreeMap<Symbol, Expr> = rvals
                        .iter()
                        .map(|(n, r)| (sym(n), Expr::rational(r.clone())))
                        .collect();
                    // The canonical form may have removed a removable pole,
                    // but never adds one.
                    let got = e.subs_all(&map).expect("no pole where the tree has none");
                    assert_eq!(got.as_rational(), Some(want), "{tree:?}");
                    exact_compared += 1;
                }
            }
        }
        assert!(compared > 300, "only {compared} numeric comparisons");
        assert!(exact_compared > 300, "only {exact_compared} exact comparisons");
    }

    #[test]
    fn random_sums_are_order_independent() {
        let mut rng = Rng(0xfeed_beef_0000_1111);
        for _ in 0..50 {
            let parts: Vec<Expr> = (0..5)
                .filter_map(|_| build_tree(&random_tree(&mut rng, 3)).ok())
                .collect();
            let forward = parts.iter().fold(Expr::zero(), |acc, p| acc + p);
            let backward = parts.iter().rev().fold(Expr::zero(), |acc, p| acc + p);
            let at_once = Expr::sum(&parts);
            assert_eq!(forward, backward);
            assert_eq!(forward, at_once);
            assert_eq!(forward.to_text(), at_once.to_text());
        }
    }

    #[test]
    fn derivatives_of_random_trees_match_finite_differences() {
        let mut rng = Rng(0x7777_1234_0000_9999);
        let mut compared = 0;
        for _ in 0..200 {
            let tree = random_tree(&mut rng, 3);
            let Ok(e) = build_tree(&tree) else { continue };
            let da = e.diff(&sym("a"));
            let vals: Vec<(&str, f64)> = NAMES.iter().map(|n| (*n, rng.uniform(0.5, 2.5))).collect();
            let at = |delta: f64| {
                let moved: Vec<(&str, f64)> = vals
                    .iter()
                    .map(|(n, x)| (*n, if *n == "a" { x + delta } else { *x }))
                    .collect();
                eval_tree(&tree, &moved)
            };
            let h = 1e-6;
            let (Some(up), Some(down), Some(mid)) = (at(h), at(-h), at(0.0)) else {
                continue;
            };
            if mid.abs() > 1e6 {
                continue;
            }
            let numeric = (up - down) / (2.0 * h);
            let exact = da.eval(&lookup(&vals)).expect("finite away from poles");
            assert!(
                (exact - numeric).abs() <= 1e-4 * (1.0 + exact.abs()),
                "{tree:?}: {exact} vs {numeric}"
            );
            compared += 1;
        }
        assert!(compared > 100, "only {compared} comparisons");
    }

    #[test]
    fn hundred_term_kinetic_energy_builds_and_differentiates_quickly() {
        let w = sym("w");
        let half = Expr::rational(q(1, 2));
        let mut terms = Vec::new();
        for i in 0..100 {
            let vel = v(&format!("v_{i}")) + v(&format!("x_{i}")) * Expr::symbol(&w);
            terms.push(&half * v(&format!("m_{i}")) * vel.powi(2).expect("small power"));
        }
        let mut t = Expr::zero();
        for term in &terms {
            t += term;
        }
        assert_eq!(t.numerator().len(), 300);
        let d2 = t.diff(&w).diff(&w);
        let expected: Expr = (0..100)
            .map(|i| v(&format!("m_{i}")) * v(&format!("x_{i}")).powi(2).expect("small power"))
            .sum();
        assert_eq!(d2, expected);
        // Mixed second derivatives give the off-diagonal mass entries.
        let d_v7_w = t.diff(&sym("v_7")).diff(&w);
        assert_eq!(d_v7_w, ex("m_7*x_7"));
    }
}
