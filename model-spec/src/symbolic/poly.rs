//! Sparse multivariate polynomials with exact rational coefficients.

use rustc_hash::FxHashMap as HashMap;
use std::cmp::Ordering;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

use num_traits::{One, Signed, Zero};

use super::rational;
use super::{Rational, SymError, Symbol};

/// A power product `Π sym^exp`: factors sorted by symbol, each exponent ≥ 1.
///
/// The `Ord` implementation is the monomial order used throughout the engine:
/// pure lexicographic order with the variables ranked by name, the
/// byte-smallest name being the most significant (`a > b^5`, `b_1 > b_2`,
/// `x^2 > x*y > x > y^3 > 1`). It is a true monomial order (a well-order
/// compatible with multiplication), which exact division relies on.
#[derive(Clone, PartialEq, Eq, Hash, Default)]
pub(crate) struct Monomial(Vec<(Symbol, u32)>);

impl Monomial {
    /// The empty product `1`.
    pub(crate) fn one() -> Monomial {
        Monomial(Vec::new())
    }

    /// The monomial `s`.
    pub(crate) fn var(s: &Symbol) -> Monomial {
        Monomial(vec![(s.clone(), 1)])
    }

    /// Builds a monomial from arbitrary factors: sorts them, merges repeated
    /// symbols and drops zero exponents.
    pub(crate) fn from_factors(factors: &[(Symbol, u32)]) -> Monomial {
        let mut v: Vec<(Symbol, u32)> = factors.iter().filter(|f| f.1 > 0).cloned().collect();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        let mut out: Vec<(Symbol, u32)> = Vec::with_capacity(v.len());
        for (s, e) in v {
            match out.last_mut() {
                Some(last) if last.0 == s => last.1 = last.1.saturating_add(e),
                _ => out.push((s, e)),
            }
        }
        Monomial(out)
    }

    /// The factors, sorted by symbol.
    pub(crate) fn factors(&self) -> &[(Symbol, u32)] {
        &self.0
    }

    /// Whether this is the empty product.
    pub(crate) fn is_one(&self) -> bool {
        self.0.is_empty()
    }

    /// Total degree.
    pub(crate) fn degree(&self) -> u64 {
        self.0.iter().map(|f| u64::from(f.1)).sum()
    }

    /// Exponent of `s` (0 if absent).
    pub(crate) fn degree_in(&self, s: &Symbol) -> u32 {
        match self.0.binary_search_by(|f| f.0.cmp(s)) {
            Ok(i) => self.0[i].1,
            Err(_) => 0,
        }
    }

    /// Product (exponents saturate at `u32::MAX`).
    pub(crate) fn mul(&self, other: &Monomial) -> Monomial {
        if other.0.is_empty() {
            return self.clone();
        }
        if self.0.is_empty() {
            return other.clone();
        }
        let (a, b) = (&self.0, &other.0);
        let mut out = Vec::with_capacity(a.len() + b.len());
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < b.len() {
            match a[i].0.cmp(&b[j].0) {
                Ordering::Less => {
                    out.push(a[i].clone());
                    i += 1;
                }
                Ordering::Greater => {
                    out.push(b[j].clone());
                    j += 1;
                }
                Ordering::Equal => {
                    out.push((a[i].0.clone(), a[i].1.saturating_add(b[j].1)));
                    i += 1;
                    j += 1;
                }
            }
        }
        out.extend_from_slice(&a[i..]);
        out.extend_from_slice(&b[j..]);
        Monomial(out)
    }

    /// `self / other` if `other` divides `self`.
    pub(crate) fn div(&self, other: &Monomial) -> Option<Monomial> {
        let (a, b) = (&self.0, &other.0);
        if b.len() > a.len() {
            return None;
        }
        let mut out = Vec::with_capacity(a.len());
        let mut j = 0;
        for (s, e) in a {
            if j < b.len() {
                match b[j].0.cmp(s) {
                    Ordering::Less => return None,
                    Ordering::Equal => {
                        let (_, eb) = &b[j];
                        j += 1;
                        match e.cmp(eb) {
                            Ordering::Less => return None,
                            Ordering::Equal => continue,
                            Ordering::Greater => {
                                out.push((s.clone(), e - eb));
                                continue;
                            }
                        }
                    }
                    Ordering::Greater => {}
                }
            }
            out.push((s.clone(), *e));
        }
        if j < b.len() {
            return None;
        }
        Some(Monomial(out))
    }

    /// Whether `other` divides `self`.
    pub(crate) fn is_divisible_by(&self, other: &Monomial) -> bool {
        other.0.iter().all(|(s, e)| self.degree_in(s) >= *e)
    }

    /// Greatest common divisor (minimum exponent per common symbol).
    pub(crate) fn gcd(&self, other: &Monomial) -> Monomial {
        let mut out = Vec::new();
        let (a, b) = (&self.0, &other.0);
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < b.len() {
            match a[i].0.cmp(&b[j].0) {
                Ordering::Less => i += 1,
                Ordering::Greater => j += 1,
                Ordering::Equal => {
                    out.push((a[i].0.clone(), a[i].1.min(b[j].1)));
                    i += 1;
                    j += 1;
                }
            }
        }
        Monomial(out)
    }

    /// `self^k` (exponents saturate at `u32::MAX`).
    pub(crate) fn pow(&self, k: u32) -> Monomial {
        if k == 0 {
            return Monomial::one();
        }
        Monomial(
            self.0
                .iter()
                .map(|(s, e)| (s.clone(), e.saturating_mul(k)))
                .collect(),
        )
    }

    /// Splits off the factor `s`: returns its exponent and the rest.
    pub(crate) fn split(&self, s: &Symbol) -> (u32, Monomial) {
        match self.0.binary_search_by(|f| f.0.cmp(s)) {
            Ok(i) => {
                let mut rest = self.0.clone();
                let (_, e) = rest.remove(i);
                (e, Monomial(rest))
            }
            Err(_) => (0, self.clone()),
        }
    }
}

impl Ord for Monomial {
    fn cmp(&self, other: &Monomial) -> Ordering {
        let (a, b) = (&self.0, &other.0);
        let mut i = 0;
        loop {
            match (a.get(i), b.get(i)) {
                (None, None) => return Ordering::Equal,
                (Some(_), None) => return Ordering::Greater,
                (None, Some(_)) => return Ordering::Less,
                (Some((sa, ea)), Some((sb, eb))) => match sa.cmp(sb) {
                    // `self` has the more significant variable `sa`, which is
                    // absent from `other`.
                    Ordering::Less => return Ordering::Greater,
                    Ordering::Greater => return Ordering::Less,
                    Ordering::Equal => match ea.cmp(eb) {
                        Ordering::Equal => i += 1,
                        unequal => return unequal,
                    },
                },
            }
        }
    }
}

impl PartialOrd for Monomial {
    fn partial_cmp(&self, other: &Monomial) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl fmt::Debug for Monomial {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Monomial(")?;
        for (i, (s, e)) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str("*")?;
            }
            write!(f, "{s}^{e}")?;
        }
        f.write_str(")")
    }
}

/// Largest total degree for which [`Poly::perfect_power`] looks for roots.
const MAX_POWER_DETECTION_DEGREE: u64 = 32;

/// One term: monomial and non-zero coefficient.
pub(crate) type Term = (Monomial, Rational);

/// A multivariate polynomial with exact rational coefficients.
///
/// Canonical form: a list of terms `coef * Π sym^exp` with non-zero
/// coefficients and distinct monomials, sorted by *decreasing* monomial in the
/// lexicographic monomial order described in the [module docs](super) (the
/// byte-smallest symbol name is the most significant variable). The first term
/// is the *leading term*. The text printer writes terms in this order, e.g.
/// `I_t + b_5^2*m_s`, `c_1 + c_2 + c_3`, `x^2 + 2*x*y + y^2 + 1`.
///
/// Because the form is canonical, structural equality (`==`, `Hash`) is
/// mathematical equality of polynomials. `Ord` is a total order used to sort
/// denominator factors: polynomials compare term by term in print order, a
/// larger leading monomial sorting first.
#[derive(Clone, PartialEq, Eq, Hash, Default)]
pub struct Poly {
    terms: Vec<Term>,
}

impl Poly {
    /// The zero polynomial.
    pub fn zero() -> Poly {
        Poly { terms: Vec::new() }
    }

    /// The constant polynomial `1`.
    pub fn one() -> Poly {
        Poly::constant(Rational::one())
    }

    /// The constant polynomial `c`.
    pub fn constant(c: Rational) -> Poly {
        if c.is_zero() {
            Poly::zero()
        } else {
            Poly {
                terms: vec![(Monomial::one(), c)],
            }
        }
    }

    /// The polynomial `s`.
    pub fn symbol(s: &Symbol) -> Poly {
        Poly {
            terms: vec![(Monomial::var(s), Rational::one())],
        }
    }

    /// The single term `coef * Π factors`; repeated symbols are merged and
    /// zero exponents ignored.
    pub fn monomial(coef: Rational, factors: &[(Symbol, u32)]) -> Poly {
        if coef.is_zero() {
            return Poly::zero();
        }
        Poly {
            terms: vec![(Monomial::from_factors(factors), coef)],
        }
    }

    /// Builds a polynomial from `(coefficient, factors)` pairs in any order;
    /// like terms are combined and zero terms dropped.
    pub fn from_terms(terms: impl IntoIterator<Item = (Rational, Vec<(Symbol, u32)>)>) -> Poly {
        Poly::from_unsorted(
            terms
                .into_iter()
                .map(|(c, f)| (Monomial::from_factors(&f), c))
                .collect(),
        )
    }

    /// Sorts, combines like terms and drops zeros.
    pub(crate) fn from_unsorted(mut terms: Vec<Term>) -> Poly {
        terms.sort_by(|a, b| b.0.cmp(&a.0));
        let mut out: Vec<Term> = Vec::with_capacity(terms.len());
        for (m, c) in terms {
            match out.last_mut() {
                Some(last) if last.0 == m => last.1 += c,
                _ => {
                    if let Some(last) = out.last()
                        && last.1.is_zero()
                    {
                        out.pop();
                    }
                    out.push((m, c));
                }
            }
        }
        if let Some(last) = out.last()
            && last.1.is_zero()
        {
            out.pop();
        }
        Poly { terms: out }
    }

    /// Wraps terms that are already sorted (decreasing), distinct and non-zero.
    fn from_sorted(terms: Vec<Term>) -> Poly {
        Poly { terms }
    }

    /// The terms in canonical (print) order, as `(factors, coefficient)`;
    /// the factors are sorted by symbol and have exponents ≥ 1.
    pub fn terms(&self) -> impl ExactSizeIterator<Item = (&[(Symbol, u32)], &Rational)> + '_ {
        self.terms.iter().map(|(m, c)| (m.factors(), c))
    }

    /// The terms with their internal monomials.
    pub(crate) fn raw_terms(&self) -> &[Term] {
        &self.terms
    }

    /// Number of terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Whether this is the zero polynomial (same as [`Poly::is_zero`]).
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// Whether this is the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// Whether this is the constant `1`.
    pub fn is_one(&self) -> bool {
        self.as_constant().is_some_and(|c| c.is_one())
    }

    /// Whether the polynomial is a constant (including zero).
    pub fn is_constant(&self) -> bool {
        match self.terms.as_slice() {
            [] => true,
            [(m, _)] => m.is_one(),
            _ => false,
        }
    }

    /// The value if the polynomial is constant.
    pub fn as_constant(&self) -> Option<Rational> {
        match self.terms.as_slice() {
            [] => Some(Rational::zero()),
            [(m, c)] if m.is_one() => Some(c.clone()),
            _ => None,
        }
    }

    /// If the polynomial is exactly one symbol with coefficient 1, that symbol.
    pub fn as_symbol(&self) -> Option<&Symbol> {
        match self.terms.as_slice() {
            [(m, c)] if c.is_one() => match m.factors() {
                [(s, 1)] => Some(s),
                _ => None,
            },
            _ => None,
        }
    }

    /// The leading (first) coefficient, zero for the zero polynomial.
    pub fn leading_coefficient(&self) -> Rational {
        self.terms.first().map_or_else(Rational::zero, |t| t.1.clone())
    }

    /// Total degree (0 for constants and for zero).
    pub fn total_degree(&self) -> u64 {
        self.terms.iter().map(|t| t.0.degree()).max().unwrap_or(0)
    }

    /// Degree in the symbol `s`.
    pub fn degree(&self, s: &Symbol) -> u32 {
        self.terms.iter().map(|t| t.0.degree_in(s)).max().unwrap_or(0)
    }

    /// The symbols occurring in the polynomial.
    pub fn symbols(&self) -> BTreeSet<Symbol> {
        let mut out = BTreeSet::new();
        self.collect_symbols(&mut out);
        out
    }

    pub(crate) fn collect_symbols(&self, out: &mut BTreeSet<Symbol>) {
        for (m, _) in &self.terms {
            for (s, _) in m.factors() {
                if !out.contains(s) {
                    out.insert(s.clone());
                }
            }
        }
    }

    /// Whether `s` occurs in the polynomial.
    pub fn depends_on(&self, s: &Symbol) -> bool {
        self.terms.iter().any(|t| t.0.degree_in(s) > 0)
    }

    /// Sum.
    pub fn add(&self, other: &Poly) -> Poly {
        merge(&self.terms, &other.terms, false)
    }

    /// Difference.
    pub fn sub(&self, other: &Poly) -> Poly {
        merge(&self.terms, &other.terms, true)
    }

    /// Negation.
    pub fn neg(&self) -> Poly {
        Poly::from_sorted(self.terms.iter().map(|(m, c)| (m.clone(), -c.clone())).collect())
    }

    /// Multiplication by a rational.
    pub fn scale(&self, r: &Rational) -> Poly {
        if r.is_zero() {
            return Poly::zero();
        }
        Poly::from_sorted(self.terms.iter().map(|(m, c)| (m.clone(), c * r)).collect())
    }

    /// Multiplication by the term `c * m` (order preserving).
    pub(crate) fn mul_term(&self, m: &Monomial, c: &Rational) -> Poly {
        if c.is_zero() {
            return Poly::zero();
        }
        Poly::from_sorted(self.terms.iter().map(|(tm, tc)| (tm.mul(m), tc * c)).collect())
    }

    /// Product. Exponents saturate at `u32::MAX`.
    pub fn mul(&self, other: &Poly) -> Poly {
        match (self.terms.as_slice(), other.terms.as_slice()) {
            ([], _) | (_, []) => Poly::zero(),
            ([(m, c)], _) => other.mul_term(m, c),
            (_, [(m, c)]) => self.mul_term(m, c),
            (a, b) => {
                let mut out = Vec::with_capacity(a.len() * b.len());
                for (ma, ca) in a {
                    for (mb, cb) in b {
                        out.push((ma.mul(mb), ca * cb));
                    }
                }
                Poly::from_unsorted(out)
            }
        }
    }

    /// `self^k` (`p^0 = 1`, including `0^0`). Exponents saturate at
    /// `u32::MAX`; [`Expr::powi`](super::Expr::powi) checks for overflow.
    pub fn pow(&self, k: u32) -> Poly {
        if k == 0 {
            return Poly::one();
        }
        match self.terms.as_slice() {
            [] => Poly::zero(),
            [(m, c)] => Poly::from_sorted(vec![(m.pow(k), rational::pow(c, k))]),
            _ => {
                let mut result = Poly::one();
                let mut base = self.clone();
                let mut k = k;
                while k > 0 {
                    if k & 1 == 1 {
                        result = result.mul(&base);
                    }
                    k >>= 1;
                    if k > 0 {
                        base = base.mul(&base);
                    }
                }
                result
            }
        }
    }

    /// Largest exponent of any symbol.
    pub(crate) fn max_exponent(&self) -> u32 {
        self.terms
            .iter()
            .flat_map(|t| t.0.factors().iter().map(|f| f.1))
            .max()
            .unwrap_or(0)
    }

    /// Exact division: `Some(q)` with `self == q * d` if `d` divides `self` in
    /// the ring of polynomials with rational coefficients, `None` otherwise
    /// (including `d == 0`).
    ///
    /// Uses multivariate division by the lexicographic monomial order with
    /// early exits: a leading term of the running remainder not divisible by
    /// the leading term of `d`, or a quotient term exceeding the degree bounds
    /// implied by `self` and `d`, proves that the remainder is non-zero.
    pub fn div_exact(&self, d: &Poly) -> Option<Poly> {
        let (d_lead, d_rest) = d.terms.split_first()?;
        let Some((s_lead, _)) = self.terms.first() else {
            return Some(Poly::zero());
        };
        if d_rest.is_empty() {
            return self.div_term(&d_lead.0, &d_lead.1);
        }
        // The smallest term of a product is the product of the smallest terms,
        // and likewise for the largest.
        let (s_last, d_last) = (self.terms.last()?, d.terms.last()?);
        if !s_lead.is_divisible_by(&d_lead.0) || !s_last.0.is_divisible_by(&d_last.0) {
            return None;
        }
        // Degrees in each variable add up under multiplication.
        let s_deg = self.degree_map();
        let d_deg = d.degree_map();
        let mut bound: BTreeMap<Symbol, u32> = BTreeMap::new();
        for (s, e) in &s_deg {
            let de = d_deg.get(s).copied().unwrap_or(0);
            bound.insert(s.clone(), e.checked_sub(de)?);
        }
        if d_deg.keys().any(|s| !s_deg.contains_key(s)) {
            return None;
        }
        let mut rem: BTreeMap<Monomial, Rational> = self.terms.iter().cloned().collect();
        let mut quotient: Vec<Term> = Vec::new();
        while let Some((m, c)) = rem.pop_last() {
            let qm = m.div(&d_lead.0)?;
            if qm
                .factors()
                .iter()
                .any(|(s, e)| bound.get(s).is_none_or(|b| e > b))
            {
                return None;
            }
            let qc = c / &d_lead.1;
            for (dm, dc) in d_rest {
                let key = qm.mul(dm);
                let delta = &qc * dc;
                match rem.entry(key) {
                    std::collections::btree_map::Entry::Occupied(mut e) => {
                        *e.get_mut() -= delta;
                        if e.get().is_zero() {
                            e.remove();
                        }
                    }
                    std::collections::btree_map::Entry::Vacant(e) => {
                        e.insert(-delta);
                    }
                }
            }
            // Leading terms of the remainder strictly decrease, so the
            // quotient comes out already sorted.
            quotient.push((qm, qc));
        }
        Some(Poly::from_sorted(quotient))
    }

    /// Division by a single term, if exact.
    fn div_term(&self, m: &Monomial, c: &Rational) -> Option<Poly> {
        if c.is_zero() {
            return None;
        }
        let mut out = Vec::with_capacity(self.terms.len());
        for (tm, tc) in &self.terms {
            out.push((tm.div(m)?, tc / c));
        }
        Some(Poly::from_sorted(out))
    }

    /// Division by a monomial, if exact (order preserving).
    pub(crate) fn div_monomial(&self, m: &Monomial) -> Option<Poly> {
        self.div_term(m, &Rational::one())
    }

    /// Maximum degree of each symbol.
    fn degree_map(&self) -> BTreeMap<Symbol, u32> {
        let mut out: BTreeMap<Symbol, u32> = BTreeMap::new();
        for (m, _) in &self.terms {
            for (s, e) in m.factors() {
                match out.get_mut(s) {
                    Some(d) => *d = (*d).max(*e),
                    None => {
                        out.insert(s.clone(), *e);
                    }
                }
            }
        }
        out
    }

    /// The content: the (non-negative) rational gcd of the coefficients, i.e.
    /// the gcd of the numerators over the lcm of the denominators. Zero for
    /// the zero polynomial.
    pub fn content(&self) -> Rational {
        rational::gcd_all(self.terms.iter().map(|t| &t.1))
    }

    /// Splits `self = r * p` with `p` primitive: integer coefficients with gcd
    /// 1 and a positive leading coefficient. Returns `(0, 0)` for zero.
    pub fn primitive(&self) -> (Rational, Poly) {
        let content = self.content();
        if content.is_zero() {
            return (Rational::zero(), Poly::zero());
        }
        let r = if self.leading_coefficient().is_negative() {
            -content
        } else {
            content
        };
        let inv = r.recip();
        (r, self.scale(&inv))
    }

    /// The greatest monomial dividing every term (`1` for zero).
    pub(crate) fn monomial_content(&self) -> Monomial {
        let mut iter = self.terms.iter();
        let Some((first, _)) = iter.next() else {
            return Monomial::one();
        };
        let mut g = first.clone();
        for (m, _) in iter {
            if g.is_one() {
                break;
            }
            g = g.gcd(m);
        }
        g
    }

    /// Writes `self = root^e` with the largest `e` found (`e = 1` if `self` is
    /// not a perfect power). Only exact powers are detected, and only for
    /// polynomials of total degree at most [`MAX_POWER_DETECTION_DEGREE`]
    /// (the root is found term by term, which gets slow for high powers);
    /// the root keeps a positive leading coefficient where `self` has one.
    pub(crate) fn perfect_power(&self) -> (Poly, u32) {
        if self.total_degree() > MAX_POWER_DETECTION_DEGREE {
            return (self.clone(), 1);
        }
        let mut base = self.clone();
        let mut exp: u32 = 1;
        'search: loop {
            let g = base.power_candidate();
            if g < 2 {
                break;
            }
            let mut rest = g;
            let mut p = 2;
            while p <= rest {
                if rest.is_multiple_of(p) {
                    if let Some(root) = base.nth_root(p) {
                        base = root;
                        exp = exp.saturating_mul(p);
                        continue 'search;
                    }
                    while rest.is_multiple_of(p) {
                        rest /= p;
                    }
                }
                p += 1;
            }
            break;
        }
        (base, exp)
    }

    /// The gcd of the numbers that must all be multiples of `k` if `self` is
    /// a `k`-th power: the exponents of the largest and smallest terms and
    /// every symbol's degree. 0 or 1 means "not a power".
    fn power_candidate(&self) -> u32 {
        fn gcd(mut a: u32, mut b: u32) -> u32 {
            while b != 0 {
                (a, b) = (b, a % b);
            }
            a
        }
        if self.terms.len() < 2 {
            return 0;
        }
        let mut g = 0;
        for (m, _) in [self.terms.first(), self.terms.last()].into_iter().flatten() {
            for (_, e) in m.factors() {
                g = gcd(g, *e);
            }
        }
        for e in self.degree_map().values() {
            g = gcd(g, *e);
        }
        g
    }

    /// The `k`-th root if `self` is exactly the `k`-th power of a polynomial
    /// with positive leading coefficient.
    ///
    /// If `self = G^k` with `G = g_1 + g_2 + ...` in decreasing order, the
    /// leading term of `self - (g_1 + ... + g_i)^k` is `k * g_1^(k-1) * g_(i+1)`,
    /// which determines the terms of `G` one at a time.
    fn nth_root(&self, k: u32) -> Option<Poly> {
        if k < 2 {
            return Some(self.clone());
        }
        let (m1, c1) = self.terms.first()?;
        let root_mono = Monomial(
            m1.factors()
                .iter()
                .map(|(s, e)| e.is_multiple_of(k).then(|| (s.clone(), e / k)))
                .collect::<Option<Vec<_>>>()?,
        );
        let root_coef = rational::nth_root(c1, k)?;
        let bounds: BTreeMap<Symbol, u32> = self.degree_map().into_iter().map(|(s, e)| (s, e / k)).collect();
        let step_mono = root_mono.pow(k - 1);
        let step_coef = rational::pow(&root_coef, k - 1) * Rational::from_integer(k.into());
        let mut root: Vec<Term> = vec![(root_mono, root_coef)];
        loop {
            let candidate = Poly::from_sorted(root.clone());
            let residual = self.sub(&candidate.pow(k));
            let Some((m, c)) = residual.terms.first() else {
                return Some(candidate);
            };
            // Give up on implausibly long roots (only detection is lost).
            if root.len() >= self.terms.len() {
                return None;
            }
            let next = m.div(&step_mono)?;
            let last = &root.last()?.0;
            if next >= *last
                || next
                    .factors()
                    .iter()
                    .any(|(s, e)| bounds.get(s).is_none_or(|b| e > b))
            {
                return None;
            }
            let coef = c / &step_coef;
            root.push((next, coef));
        }
    }

    /// Partial derivative with respect to `s`.
    pub fn diff(&self, s: &Symbol) -> Poly {
        // Dividing every surviving monomial by `s` preserves their order.
        Poly::from_sorted(
            self.terms
                .iter()
                .filter_map(|(m, c)| {
                    let (e, rest) = m.split(s);
                    if e == 0 {
                        return None;
                    }
                    let mut reduced = rest.0;
                    if e > 1 {
                        let pos = reduced.partition_point(|f| f.0 < *s);
                        reduced.insert(pos, (s.clone(), e - 1));
                    }
                    Some((Monomial(reduced), c * Rational::from_integer(e.into())))
                })
                .collect(),
        )
    }

    /// Substitutes the polynomial `value` for `s`.
    pub fn subs(&self, s: &Symbol, value: &Poly) -> Poly {
        let mut map = BTreeMap::new();
        map.insert(s.clone(), value.clone());
        self.subs_all(&map)
    }

    /// Substitutes all mapped symbols simultaneously.
    pub fn subs_all(&self, map: &BTreeMap<Symbol, Poly>) -> Poly {
        if !self
            .terms
            .iter()
            .any(|t| t.0.factors().iter().any(|f| map.contains_key(&f.0)))
        {
            return self.clone();
        }
        let mut powers: HashMap<(Symbol, u32), Poly> = HashMap::default();
        let mut out: Vec<Term> = Vec::new();
        for (m, c) in &self.terms {
            let mut kept = Vec::new();
            let mut acc = Poly::one();
            for (s, e) in m.factors() {
                match map.get(s) {
                    Some(v) => {
                        let p = powers.entry((s.clone(), *e)).or_insert_with(|| v.pow(*e));
                        acc = acc.mul(p);
                    }
                    None => kept.push((s.clone(), *e)),
                }
            }
            let acc = acc.mul_term(&Monomial(kept), c);
            out.extend(acc.terms);
        }
        Poly::from_unsorted(out)
    }

    /// Numeric value with the symbols' values given by `lookup`.
    ///
    /// Errors: [`SymError::UnknownSymbol`] if `lookup` returns `None`,
    /// [`SymError::NonFinite`] if the result is not finite.
    pub fn eval(&self, lookup: &dyn Fn(&Symbol) -> Option<f64>) -> Result<f64, SymError> {
        let v = self.eval_raw(lookup)?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(SymError::NonFinite(format!(
                "value of `{}` is {v}",
                super::print::abbreviate(&self.to_string())
            )))
        }
    }

    /// Numeric value, possibly non-finite.
    pub(crate) fn eval_raw(&self, lookup: &dyn Fn(&Symbol) -> Option<f64>) -> Result<f64, SymError> {
        let mut sum = 0.0;
        for (m, c) in &self.terms {
            let mut t = rational::to_f64(c)
                .ok_or_else(|| SymError::NonFinite(format!("coefficient {c} is not representable as f64")))?;
            for (s, e) in m.factors() {
                let x = lookup(s).ok_or_else(|| SymError::UnknownSymbol(s.name().to_string()))?;
                t *= match i32::try_from(*e) {
                    Ok(e) => x.powi(e),
                    Err(_) => x.powf(f64::from(*e)),
                };
            }
            sum += t;
        }
        Ok(sum)
    }
}

/// Merges two sorted term lists, `a + b` or `a - b`.
fn merge(a: &[Term], b: &[Term], negate: bool) -> Poly {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    let take_b = |t: &Term| {
        if negate {
            (t.0.clone(), -t.1.clone())
        } else {
            t.clone()
        }
    };
    while i < a.len() && j < b.len() {
        match a[i].0.cmp(&b[j].0) {
            Ordering::Greater => {
                out.push(a[i].clone());
                i += 1;
            }
            Ordering::Less => {
                out.push(take_b(&b[j]));
                j += 1;
            }
            Ordering::Equal => {
                let c = if negate {
                    &a[i].1 - &b[j].1
                } else {
                    &a[i].1 + &b[j].1
                };
                if !c.is_zero() {
                    out.push((a[i].0.clone(), c));
                }
                i += 1;
                j += 1;
            }
        }
    }
    out.extend(a[i..].iter().cloned());
    out.extend(b[j..].iter().map(take_b));
    Poly::from_sorted(out)
}

impl Ord for Poly {
    fn cmp(&self, other: &Poly) -> Ordering {
        for (a, b) in self.terms.iter().zip(&other.terms) {
            // Larger monomial first, then smaller coefficient first.
            match b.0.cmp(&a.0).then_with(|| a.1.cmp(&b.1)) {
                Ordering::Equal => {}
                unequal => return unequal,
            }
        }
        self.terms.len().cmp(&other.terms.len())
    }
}

impl PartialOrd for Poly {
    fn partial_cmp(&self, other: &Poly) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl fmt::Debug for Poly {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Poly({self})")
    }
}

impl From<Rational> for Poly {
    fn from(c: Rational) -> Poly {
        Poly::constant(c)
    }
}

impl From<&Symbol> for Poly {
    fn from(s: &Symbol) -> Poly {
        Poly::symbol(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(name: &str) -> Symbol {
        Symbol::new(name)
    }

    fn v(name: &str) -> Poly {
        Poly::symbol(&s(name))
    }

    fn c(n: i64) -> Poly {
        Poly::constant(rational::from_i64(n))
    }

    fn m(f: &[(&str, u32)]) -> Monomial {
        Monomial::from_factors(&f.iter().map(|(n, e)| (s(n), *e)).collect::<Vec<_>>())
    }

    #[test]
    fn monomial_order_is_lex_by_name() {
        assert!(m(&[("a", 1)]) > m(&[("b", 5)]));
        assert!(m(&[("x", 2)]) > m(&[("x", 1), ("y", 1)]));
        assert!(m(&[("x", 1), ("y", 1)]) > m(&[("x", 1)]));
        assert!(m(&[("x", 1)]) > m(&[("y", 3)]));
        assert!(m(&[("y", 3)]) > Monomial::one());
        assert!(m(&[("I_t", 1)]) > m(&[("b_5", 2), ("m_s", 1)]));
        // Compatible with multiplication.
        let (p, q, r) = (m(&[("x", 1)]), m(&[("y", 7)]), m(&[("y", 1), ("z", 2)]));
        assert!(p.mul(&r) > q.mul(&r));
    }

    #[test]
    fn monomial_division_and_gcd() {
        let a = m(&[("x", 3), ("y", 1)]);
        let b = m(&[("x", 1), ("y", 1)]);
        assert_eq!(a.div(&b), Some(m(&[("x", 2)])));
        assert_eq!(b.div(&a), None);
        assert_eq!(a.div(&m(&[("z", 1)])), None);
        assert_eq!(a.gcd(&m(&[("x", 2), ("z", 1)])), m(&[("x", 2)]));
        assert_eq!(m(&[("x", 1), ("x", 2), ("y", 0)]), m(&[("x", 3)]));
    }

    #[test]
    fn arithmetic_is_canonical() {
        let (a, b) = (v("a"), v("b"));
        let s1 = a.add(&b).mul(&a.add(&b));
        let s2 = a
            .mul(&a)
            .add(&b.mul(&b))
            .add(&a.mul(&b).scale(&rational::from_i64(2)));
        assert_eq!(s1, s2);
        assert_eq!(s1.to_string(), "a^2 + 2*a*b + b^2");
        assert!(a.sub(&a).is_zero());
        assert_eq!(a.add(&c(1)).pow(3).to_string(), "a^3 + 3*a^2 + 3*a + 1");
        let from = Poly::from_terms(vec![
            (rational::from_i64(1), vec![(s("b"), 1)]),
            (rational::from_i64(2), vec![(s("a"), 1)]),
            (rational::from_i64(-1), vec![(s("b"), 1)]),
        ]);
        assert_eq!(from, a.scale(&rational::from_i64(2)));
    }

    #[test]
    fn exact_division() {
        let (a, b) = (v("a"), v("b"));
        let diff = a.mul(&a).sub(&b.mul(&b));
        assert_eq!(diff.div_exact(&a.add(&b)), Some(a.sub(&b)));
        assert_eq!(diff.div_exact(&a.sub(&b)), Some(a.add(&b)));
        assert_eq!(diff.div_exact(&a.add(&c(1))), None);
        assert_eq!(a.div_exact(&Poly::zero()), None);
        assert_eq!(Poly::zero().div_exact(&a), Some(Poly::zero()));
        assert_eq!(a.add(&b).div_exact(&a), None);
        let big = a.add(&b).add(&c(3)).pow(4).mul(&a.sub(&c(2)));
        assert_eq!(big.div_exact(&a.sub(&c(2))), Some(a.add(&b).add(&c(3)).pow(4)));
        assert_eq!(big.div_exact(&a.add(&b).pow(2)), None);
        // Lex-order trap: x^5 / (x - y^2) must fail, not loop.
        let x5 = v("x").pow(5);
        assert_eq!(x5.div_exact(&v("x").sub(&v("y").pow(2))), None);
        // Rational quotients.
        let half = Rational::new(1.into(), 2.into());
        assert_eq!(
            a.add(&b).div_exact(&a.add(&b).scale(&rational::from_i64(2))),
            Some(Poly::constant(half))
        );
    }

    #[test]
    fn perfect_powers() {
        let (a, b, x) = (v("a"), v("b"), v("x"));
        let g = a.sub(&b.scale(&rational::from_i64(2))).add(&c(3));
        assert_eq!(g.pow(3).perfect_power(), (g.clone(), 3));
        assert_eq!(g.pow(6).perfect_power(), (g.clone(), 6));
        assert_eq!(a.add(&b).pow(2).perfect_power(), (a.add(&b), 2));
        let h = x.pow(2).add(&x.mul(&a)).add(&c(1));
        assert_eq!(h.pow(4).perfect_power(), (h.clone(), 4));
        for not_power in [
            a.pow(2).add(&b.pow(2)),
            a.pow(2)
                .add(&a.mul(&b).scale(&rational::from_i64(2)))
                .add(&b.pow(2).scale(&rational::from_i64(2))),
            g.pow(2).mul(&a.add(&c(1))),
            a.pow(4).add(&b.pow(4)).add(&c(1)),
        ] {
            assert_eq!(not_power.perfect_power(), (not_power.clone(), 1), "{not_power}");
        }
        // Beyond the degree limit nothing is searched.
        let high = a.add(&b).pow(40);
        assert_eq!(high.perfect_power().1, 1);
    }

    #[test]
    fn content_and_primitive_part() {
        let p = Poly::from_terms(vec![
            (Rational::new((-4).into(), 3.into()), vec![(s("a"), 1)]),
            (Rational::new(2.into(), 9.into()), vec![(s("b"), 1)]),
        ]);
        assert_eq!(p.content(), Rational::new(2.into(), 9.into()));
        let (r, q) = p.primitive();
        assert_eq!(r, Rational::new((-2).into(), 9.into()));
        assert_eq!(q.to_string(), "6*a - b");
        assert_eq!(q.scale(&r), p);
        assert_eq!(Poly::zero().content(), Rational::zero());
    }

    #[test]
    fn derivative_substitution_and_eval() {
        let (x, y) = (v("x"), v("y"));
        let p = x
            .pow(3)
            .mul(&y)
            .add(&x.mul(&y.pow(2)).scale(&rational::from_i64(5)))
            .add(&c(7));
        assert_eq!(p.diff(&s("x")).to_string(), "3*x^2*y + 5*y^2");
        assert_eq!(p.diff(&s("y")).to_string(), "x^3 + 10*x*y");
        assert!(p.diff(&s("z")).is_zero());
        let q = p.subs(&s("x"), &y.add(&c(1)));
        let expect = y
            .add(&c(1))
            .pow(3)
            .mul(&y)
            .add(&y.add(&c(1)).mul(&y.pow(2)).scale(&rational::from_i64(5)))
            .add(&c(7));
        assert_eq!(q, expect);
        let mut map = BTreeMap::new();
        map.insert(s("x"), y.clone());
        map.insert(s("y"), x.clone());
        let swapped = x.mul(&y.pow(2)).subs_all(&map);
        assert_eq!(swapped, y.mul(&x.pow(2)));
        let val = p.eval(&|sym: &Symbol| match sym.name() {
            "x" => Some(2.0),
            "y" => Some(-1.0),
            _ => None,
        });
        // 8*(-1) + 5*2*1 + 7
        assert_eq!(val, Ok(9.0));
        assert_eq!(p.eval(&|_| None), Err(SymError::UnknownSymbol("x".into())));
        assert!(matches!(
            x.eval(&|_| Some(f64::INFINITY)),
            Err(SymError::NonFinite(_))
        ));
    }

    #[test]
    fn ordering_of_polys_for_denominators() {
        let (a, b, cc) = (v("c"), v("d").add(&v("e")), v("b_1"));
        assert!(a < b, "c sorts before d + e");
        assert!(cc < a);
        assert_eq!(a.cmp(&a.clone()), Ordering::Equal);
    }
}
