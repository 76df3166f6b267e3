//! Exact expressions → straight-line f64 code, with common subexpressions hoisted.
//!
//! Within one generated function: every distinct denominator polynomial is computed once
//! (`let d0 = …`), every product of two or more parameters used by more than one entry once
//! (`let t0 = …`), every distinct entry once (`let e0 = …`; a symmetric matrix's mirrored
//! entries reuse it). Structurally zero entries generate nothing.

use num_traits::{One, Signed, ToPrimitive};
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};
use ridegen_model_spec::derive::SymMatrix;
use ridegen_model_spec::symbolic::{Expr, Poly, Rational, Symbol};
use std::collections::HashMap;

type Monomial = Vec<(Symbol, u32)>;

#[derive(Default)]
struct Scope {
    lets: Vec<TokenStream>,
    dens: HashMap<Poly, Ident>,
    monos: HashMap<Monomial, Ident>,
    entries: HashMap<Expr, Ident>,
    mono_uses: HashMap<Monomial, usize>,
}

pub(crate) fn param(s: &Symbol) -> TokenStream {
    let id = crate::ident(s.name()).unwrap_or_else(|_| format_ident!("invalid"));
    quote!(p.#id)
}

/// An f64 literal for an exact rational (correctly rounded by rustc's constant folding when
/// the denominator is not 1).
pub(crate) fn rational_literal(r: &Rational) -> TokenStream {
    let finite = |i: &num_bigint::BigInt| i.to_f64().is_some_and(f64::is_finite);
    if !(finite(r.numer()) && finite(r.denom())) {
        // A numerator or denominator beyond f64 (proc-macro2 panics on an infinite literal):
        // the quotient, correctly rounded, or ±∞ if even that is beyond f64.
        let v = r.to_f64().unwrap_or(f64::NAN);
        return if v.is_finite() {
            let l = Literal::f64_unsuffixed(v.abs());
            if v < 0.0 { quote!((-#l)) } else { quote!(#l) }
        } else if r.numer().is_negative() {
            quote!(::core::f64::NEG_INFINITY)
        } else {
            quote!(::core::f64::INFINITY)
        };
    }
    let lit = |i: &num_bigint::BigInt| -> TokenStream {
        let f = i.to_f64().unwrap_or(f64::NAN);
        let l = Literal::f64_unsuffixed(f.abs());
        quote!(#l)
    };
    let num = r.numer();
    let den = r.denom();
    let n = lit(num);
    let body = if den.is_one() {
        n
    } else {
        let d = lit(den);
        quote!((#n / #d))
    };
    if num.is_negative() { quote!((-#body)) } else { body }
}

fn product(factors: &[(Symbol, u32)]) -> TokenStream {
    join_product(
        factors
            .iter()
            .flat_map(|(s, e)| std::iter::repeat_n(param(s), *e as usize)),
    )
}

/// `a * b * c` (quote's repetition cannot use `*` as a separator).
fn join_product(parts: impl IntoIterator<Item = TokenStream>) -> TokenStream {
    let mut out: Option<TokenStream> = None;
    for p in parts {
        out = Some(match out {
            None => p,
            Some(acc) => quote!(#acc * #p),
        });
    }
    out.unwrap_or_else(|| quote!(1.0))
}

impl Scope {
    fn count(&mut self, e: &Expr) {
        for (mono, _) in e.numerator().terms() {
            if degree(mono) >= 2 {
                *self.mono_uses.entry(mono.to_vec()).or_default() += 1;
            }
        }
        for (d, _) in e.denominator_factors() {
            for (mono, _) in d.terms() {
                if degree(mono) >= 2 {
                    *self.mono_uses.entry(mono.to_vec()).or_default() += 1;
                }
            }
        }
    }

    fn monomial(&mut self, mono: &[(Symbol, u32)]) -> TokenStream {
        if degree(mono) < 2 || self.mono_uses.get(mono).copied().unwrap_or(0) < 2 {
            return product(mono);
        }
        if let Some(id) = self.monos.get(mono) {
            return quote!(#id);
        }
        let id = format_ident!("t{}", self.monos.len());
        let value = product(mono);
        self.lets.push(quote!(let #id = #value;));
        self.monos.insert(mono.to_vec(), id.clone());
        quote!(#id)
    }

    fn poly(&mut self, p: &Poly) -> TokenStream {
        if p.is_zero() {
            return quote!(0.0);
        }
        let mut out = TokenStream::new();
        for (k, (mono, coef)) in p.terms().enumerate() {
            let negative = coef.is_negative();
            let magnitude = coef.abs();
            let m = if mono.is_empty() {
                TokenStream::new()
            } else {
                self.monomial(mono)
            };
            let term = match (mono.is_empty(), magnitude.is_one()) {
                (true, _) => rational_literal(&magnitude),
                (false, true) => m,
                (false, false) => {
                    let c = rational_literal(&magnitude);
                    quote!(#c * #m)
                }
            };
            out = match (k == 0, negative) {
                (true, false) => term,
                (true, true) => quote!(-#term),
                (false, false) => quote!(#out + #term),
                (false, true) => quote!(#out - #term),
            };
        }
        out
    }

    fn denominator(&mut self, d: &Poly) -> TokenStream {
        if let Some(id) = self.dens.get(d) {
            return quote!(#id);
        }
        let value = self.poly(d);
        let id = format_ident!("d{}", self.dens.len());
        self.lets.push(quote!(let #id = #value;));
        self.dens.insert(d.clone(), id.clone());
        quote!(#id)
    }

    fn expr(&mut self, e: &Expr) -> TokenStream {
        if let Some(id) = self.entries.get(e) {
            return quote!(#id);
        }
        let num = self.poly(e.numerator());
        let mut den = Vec::new();
        for (d, pow) in e.denominator_factors() {
            let id = self.denominator(d);
            for _ in 0..*pow {
                den.push(id.clone());
            }
        }
        let value = if den.is_empty() {
            num
        } else {
            let den = join_product(den.into_iter().map(|d| quote!(#d)));
            quote!((#num) / (#den))
        };
        let id = format_ident!("e{}", self.entries.len());
        self.lets.push(quote!(let #id = #value;));
        self.entries.insert(e.clone(), id.clone());
        quote!(#id)
    }
}

fn degree(mono: &[(Symbol, u32)]) -> u32 {
    mono.iter().map(|(_, e)| e).sum()
}

/// The body of a function building an `SMatrix<f64, rows, cols>` from `p: &Params`.
pub(crate) fn matrix_fn(m: &SymMatrix, rows: usize, cols: usize, rt: &TokenStream) -> TokenStream {
    let mut scope = Scope::default();
    for e in &m.entries {
        if !e.is_zero() {
            scope.count(e);
        }
    }
    let mut sets = Vec::new();
    for i in 0..rows {
        for j in 0..cols {
            let e = m.get(i, j);
            if e.is_zero() {
                continue;
            }
            let v = if let Some(c) = e.as_rational() {
                rational_literal(&c)
            } else {
                scope.expr(e)
            };
            let (il, jl) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
            sets.push(quote!(m[(#il, #jl)] = #v;));
        }
    }
    let (rl, cl) = (Literal::usize_unsuffixed(rows), Literal::usize_unsuffixed(cols));
    let lets = &scope.lets;
    let unused = if sets.is_empty() {
        quote!(let _ = p;)
    } else {
        quote!()
    };
    let mutability = if sets.is_empty() { quote!() } else { quote!(mut) };
    quote! {
        #unused
        #(#lets)*
        let #mutability m = #rt::nalgebra::SMatrix::<f64, #rl, #cl>::zeros();
        #(#sets)*
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_traits::Zero;

    #[test]
    fn literals_are_exact_rationals() {
        let half = Rational::new(1.into(), 2.into());
        assert_eq!(rational_literal(&half).to_string(), "(1.0 / 2.0)");
        let minus_three = Rational::from_integer((-3).into());
        assert_eq!(rational_literal(&minus_three).to_string(), "(- 3.0)");
        assert!(Rational::zero().is_zero());
    }
}
