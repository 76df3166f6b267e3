//! Exact symbolic engine for deriving linear ride models.
//!
//! This is not a general computer algebra system: it provides exactly what a
//! Lagrangian derivation of mass, damping and stiffness matrices needs, with
//! exact rational arithmetic ([`Rational`], never floats) and a canonical form
//! that makes results deterministic: the same mathematical inputs combined in
//! any order of operations give the same structure and the same printed text
//! (within the limits described under *Simplification*).
//!
//! # Types
//!
//! - [`Symbol`]: a named symbol (`m_t`, `b_1`, `dot_q_1`), ordered by name
//!   in byte order (so `I_t < b_1 < b_10 < b_2 < m_t`).
//! - [`Poly`]: a sparse polynomial in symbols with rational coefficients.
//! - [`Expr`]: a polynomial numerator over a product of polynomial
//!   denominator factors; the entries of M, C and K, and energies whose
//!   coefficients involve eliminated constraints, are `Expr`s.
//! - [`parse`]: the parser for expressions written in model files.
//!
//! # Canonical form
//!
//! **Monomials** `Π sym^exp` keep their factors sorted by symbol, with every
//! exponent at least 1.
//!
//! **Monomial order** (used both for term order and for exact division): pure
//! lexicographic, variables ranked by name with the byte-smallest name most
//! significant. So `a > b^5`, `x^2 > x*y > x > y^3 > 1`, and `b_1 > b_2`.
//!
//! **Polynomials** list their terms by decreasing monomial, with distinct
//! monomials and non-zero coefficients. This reads naturally: terms come
//! grouped by their alphabetically first symbol, higher powers first, and the
//! constant last: `I_t + b_5^2*m_s`, `c_1 + c_2 + c_3`,
//! `b_1^2*k_1 - 2*b_1*b_2*k_1 + b_2^2*k_1`, `x^2 + 2*x + 1`.
//!
//! **Expressions** are `num / Π den_i^p_i` where each denominator factor is a
//! primitive polynomial: integer coefficients with gcd 1, positive leading
//! coefficient, not constant. A factor is either a single symbol or a
//! polynomial of two or more terms with no common monomial factor. Rational
//! constants always live in the numerator (`m_t/2` is `1/2*m_t`; `1/(2*m)` is
//! `1/2` over `m`). Factors are distinct, no factor divides another, and they
//! are sorted with single symbols first (by name), then the other factors in
//! [`Poly`]'s order (larger leading monomial first). Zero is `0` with no
//! denominator.
//!
//! After every operation the result is *cancelled*: each denominator factor is
//! divided out of the numerator as often as it divides it exactly. Division by
//! an expression `E` multiplies by `E`'s denominator and moves `E`'s numerator
//! into the denominator, split into its rational content (back to the
//! numerator), its monomial content (one factor per symbol, so `1/(b_1^2*m_t)`
//! has factors `b_1^2` and `m_t`, and `1/(b*k + b*m)` has `b` and `k + m`) and
//! the remaining primitive polynomial. If that polynomial is an exact power
//! `g^k` (checked up to total degree 32) it enters as `g` with power `k`, so
//! dividing by the expanded `(m_7 + m_8)^2` gives the factor `m_7 + m_8`
//! squared. It is then merged with an equal factor, or split against an
//! existing factor when one divides the other (so `a + b` and
//! `a*c + a*d + b*c + b*d` become `a + b` and `c + d`). Addition brings its
//! operands over the common denominator (maximum power per factor) and then
//! cancels. The parser's [`Ast::to_expr`] additionally divides by written
//! divisor factors one at a time: `x/((a + b)*(c + d))` has two factors.
//!
//! # Simplification and its limits
//!
//! Cancellation uses exact multivariate division only; there is no
//! multivariate gcd or factorisation. Common cases simplify fully:
//! `m_7*m_8^2/(m_7 + m_8)^2 + m_7^2*m_8/(m_7 + m_8)^2` is
//! `m_7*m_8/(m_7 + m_8)`, `(a^2 - b^2)/(a + b)` is `a - b`, `x/x` is 1 and
//! `(2*a + 2*b)/(a + b)` is 2. What is *not* found is a common factor of
//! two polynomials neither of which divides the other:
//! `(x^2 - 1)/(x^2 + 3*x + 2)` (both contain `x + 1`) stays as it is, so two
//! mathematically equal expressions can occasionally differ structurally.
//!
//! # Limits
//!
//! Exponents are `u32`. [`Expr::powi`] accepts `|n| ≤` [`MAX_POWI`] and
//! reports [`SymError::Overflow`] if a result exponent would not fit; the
//! other (infallible) operations saturate exponents at `u32::MAX`, which
//! needs degrees above four billion to reach. Work and memory grow with the
//! size of the expanded results, as in any exact engine.
//!
//! # Printing
//!
//! [`Expr::to_text`] (and `Display`) prints conventional, compact, re-parsable
//! text: `2*b_1*k_1`, `1/2*dot_q_1^2*m_t`, `-b_1*k_1 + b_2*k_2`,
//! `m_7*m_8/(m_7 + m_8)`, `b_1/m_t`, `(a + b)/(c*(d + e)^2)`, and with the
//! integer denominators of the numerator moved below the line:
//! `b/(2*m)`. [`Expr::to_latex`] prints `\frac{...}{...}` with factors
//! separated by spaces, using [`latex_name`] or any other naming function.

mod expr;
pub mod parse;
mod poly;
mod print;
mod rational;
mod symbol;

use std::fmt;

pub use expr::{Expr, MAX_POWI};
pub use num_rational::BigRational as Rational;
pub use parse::{Ast, AstKind, ParseError, parse_expr};
pub use poly::Poly;
pub use print::latex_name;
pub use symbol::Symbol;

/// Errors of symbolic operations.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SymError {
    /// Division by an expression that is identically zero, or a negative
    /// power of zero.
    DivisionByZero,
    /// [`Expr::eval`] found no value for the named symbol.
    UnknownSymbol(String),
    /// An exponent too large for the engine (see [`MAX_POWI`]).
    Overflow,
    /// A numeric evaluation produced an infinite or NaN value; the text says
    /// where.
    NonFinite(String),
    /// A model expression would expand to more terms than
    /// [`parse::MAX_TERMS`]: the count, and whether it is the bound of a power
    /// refused before expanding it.
    TooLarge(u128, bool),
}

impl fmt::Display for SymError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SymError::DivisionByZero => f.write_str("division by zero"),
            SymError::UnknownSymbol(name) => write!(f, "no value given for symbol `{name}`"),
            SymError::Overflow => {
                write!(f, "exponent too large (the limit for powers is {MAX_POWI})")
            }
            SymError::NonFinite(what) => write!(f, "result is not finite: {what}"),
            SymError::TooLarge(terms, bound) => write!(
                f,
                "its exact expansion {} {terms} terms, beyond the limit of {} for one model expression (the derivation multiplies such expressions together); write the quantity as a parameter or simplify it",
                if *bound { "would have up to" } else { "has" },
                parse::MAX_TERMS
            ),
        }
    }
}

impl std::error::Error for SymError {}
