//! Parser for the expressions users write in model files: `b_1 + b_6`,
//! `-(b_5 + b_8)`, `0.5*b_1`, `2*a_1/3`, `b_1^2`, `1.5e-3`.
//!
//! Grammar (whitespace between tokens is ignored):
//!
//! ```text
//! expr     := term (('+' | '-') term)*          left associative
//! term     := unary (('*' | '/') unary)*        left associative
//! unary    := '-' unary | power
//! power    := primary ('^' exponent)?           binds tighter than unary '-'
//! exponent := '-'? INTEGER | '(' '-'? INTEGER ')'
//! primary  := NUMBER | IDENT | '(' expr ')'
//! IDENT    := [A-Za-z_][A-Za-z0-9_]*
//! NUMBER   := DIGITS ('.' DIGITS?)? EXP? | '.' DIGITS EXP?
//! EXP      := ('e' | 'E') ('+' | '-')? DIGITS
//! INTEGER  := DIGITS
//! ```
//!
//! So `-x^2` is `-(x^2)`, `a - b - c` is `(a - b) - c` and `a/b*c` is
//! `(a/b)*c`. An exponent is an integer literal, so a repeated power needs
//! parentheses: `(x^2)^3`. Numbers are exact: `0.1` is `1/10` and `1.5e-3` is
//! `3/2000`. There is no implicit multiplication (`2x` is an error) and no
//! unary `+`.
//!
//! Limits: at most [`MAX_NESTING`] levels of parentheses and unary minus, and
//! syntax trees at most [`MAX_TREE_DEPTH`] deep (a chain `a + b + c + ...` is
//! one level per operator); decimal exponents are limited to
//! ±[`MAX_DECIMAL_EXPONENT`]. The parser and [`Ast::to_expr`] use explicit
//! stacks rather than recursion, and the depth limit keeps the recursive
//! `Drop`, `Clone` and `PartialEq` of parsed trees shallow, so no input can
//! exhaust the call stack.

use std::fmt;

use num_bigint::BigInt;
use num_traits::{ToPrimitive, Zero};

use super::{Expr, Rational, SymError};

/// Maximum nesting of parentheses and unary minus.
pub const MAX_NESTING: usize = 256;

/// Maximum depth of a parsed syntax tree.
pub const MAX_TREE_DEPTH: usize = 1000;

/// Maximum magnitude of the decimal exponent of a number literal (`1e-1000`
/// is accepted, `1e1001` is not).
pub const MAX_DECIMAL_EXPONENT: i64 = 1000;

/// Largest magnitude of a power, including nested powers (`(x^4)^4` is a 16th power): the exact
/// expansion of a sum grows with it, and no vehicle formula needs more.
pub const MAX_POWER: i64 = 16;

/// Largest number of terms of one model expression, expanded exactly (numerator and
/// denominator factors together). Vehicle geometry and parameter formulas are short sums; the
/// derivation multiplies them (squares in the energies, products in the constraint
/// elimination), so an expression of many terms makes the derivation's work grow with a power
/// of its size.
pub const MAX_TERMS: usize = 128;

/// The number of terms of `e` expanded, numerator and denominator factors.
fn size(e: &Expr) -> usize {
    e.numerator().len()
        + e.denominator_factors()
            .iter()
            .map(|(p, _)| p.len())
            .sum::<usize>()
}

/// `e`, or [`SymError::TooLarge`] if it has more than [`MAX_TERMS`] terms.
fn bounded(e: Expr) -> Result<Expr, SymError> {
    match size(&e) {
        n if n > MAX_TERMS => Err(SymError::TooLarge(n as u128, false)),
        _ => Ok(e),
    }
}

/// Refuses `e^k` before expanding it when its numerator's expansion could have more than
/// [`MAX_TERMS`] terms: a sum of `t` terms to the `k`-th has at most `C(t + k − 1, k)`, and
/// that many when the terms are independent.
fn power_fits(e: &Expr, k: u32) -> Result<(), SymError> {
    let t = e.numerator().len() as u128;
    let mut c: u128 = 1;
    for i in 1..=u128::from(k) {
        c = c.saturating_mul(t + i - 1) / i;
        if c > MAX_TERMS as u128 {
            // The exact bound, for the message, saturating.
            let mut full: u128 = 1;
            for j in 1..=u128::from(k) {
                full = full.saturating_mul(t + j - 1) / j;
            }
            return Err(SymError::TooLarge(full, true));
        }
    }
    Ok(())
}

/// A syntax tree node with its location in the source.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Ast {
    /// What the node is.
    pub kind: AstKind,
    /// Byte offsets `(start, end)` of the node's source text. For operators
    /// this runs from the start of the first operand to the end of the last,
    /// including parentheses *around operands* but not parentheses around
    /// the node itself: in `(a + b)*c` the product spans the whole text and
    /// the sum spans `a + b`.
    pub span: (usize, usize),
}

/// The kinds of syntax tree nodes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum AstKind {
    /// An exact number literal: `0.1` is `1/10`, `1.5e-3` is `3/2000`.
    Number(Rational),
    /// An identifier.
    Symbol(String),
    /// Unary minus.
    Neg(Box<Ast>),
    /// `a + b`.
    Add(Box<Ast>, Box<Ast>),
    /// `a - b`.
    Sub(Box<Ast>, Box<Ast>),
    /// `a * b`.
    Mul(Box<Ast>, Box<Ast>),
    /// `a / b`.
    Div(Box<Ast>, Box<Ast>),
    /// `a ^ n` with an integer literal `n` (possibly negative: `x^-1`,
    /// `x^(-1)`).
    Pow(Box<Ast>, i32),
}

/// A syntax error with the byte offset where it was detected.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseError {
    /// Byte offset into the source (the source length for "unexpected end").
    pub offset: usize,
    /// Human-readable description, e.g. `expected an operand after '+'`.
    pub message: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (at byte {})", self.message, self.offset)
    }
}

impl std::error::Error for ParseError {}

fn error(offset: usize, message: impl Into<String>) -> ParseError {
    ParseError {
        offset,
        message: message.into(),
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    /// A number and whether it was written as a plain digit string.
    Number(Rational, bool),
    Ident(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    LParen,
    RParen,
    End,
}

#[derive(Clone, Debug)]
struct Token {
    tok: Tok,
    start: usize,
    end: usize,
}

fn describe(tok: &Tok, src: &str, start: usize, end: usize) -> String {
    match tok {
        Tok::End => "end of input".to_string(),
        _ => format!("'{}'", &src[start..end]),
    }
}

fn tokenize(src: &str) -> Result<Vec<Token>, ParseError> {
    let bytes = src.as_bytes();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        let start = i;
        let single = match b {
            b'+' => Some(Tok::Plus),
            b'-' => Some(Tok::Minus),
            b'*' => Some(Tok::Star),
            b'/' => Some(Tok::Slash),
            b'^' => Some(Tok::Caret),
            b'(' => Some(Tok::LParen),
            b')' => Some(Tok::RParen),
            _ => None,
        };
        if let Some(tok) = single {
            tokens.push(Token {
                tok,
                start,
                end: i + 1,
            });
            i += 1;
            continue;
        }
        if b.is_ascii_alphabetic() || b == b'_' {
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            tokens.push(Token {
                tok: Tok::Ident(src[start..i].to_string()),
                start,
                end: i,
            });
            continue;
        }
        if b.is_ascii_digit() || b == b'.' {
            let (tok, end) = lex_number(src, start)?;
            tokens.push(Token { tok, start, end });
            i = end;
            continue;
        }
        // Whitespace and anything else: work on whole characters.
        let Some(c) = src[start..].chars().next() else {
            break;
        };
        if c.is_whitespace() {
            i += c.len_utf8();
            continue;
        }
        return Err(error(start, format!("unexpected character '{c}'")));
    }
    tokens.push(Token {
        tok: Tok::End,
        start: src.len(),
        end: src.len(),
    });
    Ok(tokens)
}

/// Lexes a number starting at `start`; returns the token and its end.
fn lex_number(src: &str, start: usize) -> Result<(Tok, usize), ParseError> {
    let bytes = src.as_bytes();
    let digits_from = |mut i: usize| {
        while i < bytes.len() && bytes[i].is_ascii_digit() {
            i += 1;
        }
        i
    };
    let int_end = digits_from(start);
    let mut digits = src[start..int_end].to_string();
    let mut frac_len: i64 = 0;
    let mut i = int_end;
    let mut plain = true;
    if i < bytes.len() && bytes[i] == b'.' {
        plain = false;
        let frac_end = digits_from(i + 1);
        digits.push_str(&src[i + 1..frac_end]);
        frac_len = i64::try_from(frac_end - i - 1).map_err(|_| error(start, "number literal is too long"))?;
        i = frac_end;
    }
    if digits.is_empty() {
        return Err(error(start, "malformed number: expected a digit"));
    }
    let mut exponent: i64 = 0;
    if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
        plain = false;
        let mut j = i + 1;
        let negative = j < bytes.len() && bytes[j] == b'-';
        if j < bytes.len() && (bytes[j] == b'-' || bytes[j] == b'+') {
            j += 1;
        }
        let exp_end = digits_from(j);
        if exp_end == j {
            return Err(error(
                j,
                format!("malformed number: expected digits after '{}'", &src[i..j]),
            ));
        }
        let magnitude: i64 = src[j..exp_end]
            .parse::<i64>()
            .ok()
            .filter(|m| *m <= MAX_DECIMAL_EXPONENT)
            .ok_or_else(|| {
                error(
                    j,
                    format!("number exponent out of range (limit ±{MAX_DECIMAL_EXPONENT})"),
                )
            })?;
        exponent = if negative { -magnitude } else { magnitude };
        i = exp_end;
    }
    let mantissa: BigInt = digits.parse().map_err(|_| error(start, "malformed number"))?;
    let scale = exponent - frac_len;
    let power_of_ten = |k: i64| {
        usize::try_from(k)
            .map(|k| num_traits::pow(BigInt::from(10), k))
            .map_err(|_| error(start, "number literal is too long"))
    };
    let value = if mantissa.is_zero() {
        Rational::zero()
    } else if scale >= 0 {
        Rational::from_integer(mantissa * power_of_ten(scale)?)
    } else {
        Rational::new(mantissa, power_of_ten(-scale)?)
    };
    Ok((Tok::Number(value, plain), i))
}

/// A parsed node with its extent (including surrounding parentheses) and
/// tree depth.
struct Parsed {
    ast: Ast,
    extent: (usize, usize),
    depth: usize,
}

/// Constructor of a binary node kind, e.g. `AstKind::Add`.
type NodeKind = fn(Box<Ast>, Box<Ast>) -> AstKind;

/// Divisor factors with their powers, and whether the divisor is negated.
type DivisorFactors<'a> = (Vec<(&'a Ast, i64)>, bool);

/// A pending operator of the operator-precedence parser.
enum Pending {
    /// A binary operator token with its node constructor and precedence.
    Binary(Token, NodeKind, u8),
    /// A unary minus token.
    Neg(Token),
    /// An open parenthesis.
    Open(Token),
}

/// An operator-precedence parser working with explicit stacks (no
/// recursion), so that no input can exhaust the call stack.
struct Parser<'s> {
    src: &'s str,
    tokens: Vec<Token>,
    pos: usize,
    operands: Vec<Parsed>,
    pending: Vec<Pending>,
    /// Open parentheses and unary minus signs on `pending`.
    nesting: usize,
}

fn too_deep(at: usize) -> ParseError {
    error(
        at,
        format!("expression too complex (tree deeper than {MAX_TREE_DEPTH})"),
    )
}

impl Parser<'_> {
    fn peek(&self) -> &Token {
        // `tokenize` always ends the list with `End`, and `advance` never moves
        // past it.
        &self.tokens[self.pos.min(self.tokens.len() - 1)]
    }

    fn advance(&mut self) -> Token {
        let t = self.peek().clone();
        if t.tok != Tok::End {
            self.pos += 1;
        }
        t
    }

    fn text(&self, t: &Token) -> String {
        describe(&t.tok, self.src, t.start, t.end)
    }

    fn pop_operand(&mut self) -> Parsed {
        // Operators are only reduced after their operands were pushed: a
        // binary operator follows a complete left operand and is reduced only
        // once a right operand completed, a unary minus likewise.
        self.operands
            .pop()
            .expect("the parser pushes operands before reducing operators")
    }

    /// Pushes a pending unary minus or parenthesis, enforcing the nesting
    /// limit.
    fn open(&mut self, p: Pending, at: usize) -> Result<(), ParseError> {
        self.nesting += 1;
        if self.nesting > MAX_NESTING {
            return Err(error(
                at,
                format!("expression nested too deeply (more than {MAX_NESTING} levels)"),
            ));
        }
        self.pending.push(p);
        Ok(())
    }

    /// Applies the top pending operator (a binary operator or unary minus).
    fn reduce(&mut self) -> Result<(), ParseError> {
        match self.pending.pop() {
            Some(Pending::Binary(op, kind, _)) => {
                let r = self.pop_operand();
                let l = self.pop_operand();
                let depth = 1 + l.depth.max(r.depth);
                if depth > MAX_TREE_DEPTH {
                    return Err(too_deep(op.start));
                }
                let extent = (l.extent.0, r.extent.1);
                self.operands.push(Parsed {
                    ast: Ast {
                        kind: kind(Box::new(l.ast), Box::new(r.ast)),
                        span: extent,
                    },
                    extent,
                    depth,
                });
            }
            Some(Pending::Neg(minus)) => {
                self.nesting -= 1;
                let inner = self.pop_operand();
                let depth = inner.depth + 1;
                if depth > MAX_TREE_DEPTH {
                    return Err(too_deep(minus.start));
                }
                let extent = (minus.start, inner.extent.1);
                self.operands.push(Parsed {
                    ast: Ast {
                        kind: AstKind::Neg(Box::new(inner.ast)),
                        span: extent,
                    },
                    extent,
                    depth,
                });
            }
            Some(open @ Pending::Open(_)) => self.pending.push(open),
            None => {}
        }
        Ok(())
    }

    /// Reduces pending operators that bind at least as tightly as a binary
    /// operator of precedence `prec` (all operators are left associative;
    /// unary minus binds tighter than any binary operator).
    fn reduce_for(&mut self, prec: u8) -> Result<(), ParseError> {
        loop {
            match self.pending.last() {
                Some(Pending::Neg(_)) => self.reduce()?,
                Some(Pending::Binary(_, _, p)) if *p >= prec => self.reduce()?,
                _ => return Ok(()),
            }
        }
    }

    /// After an operand: applies a following `^ exponent`.
    fn postfix_power(&mut self) -> Result<(), ParseError> {
        if self.peek().tok != Tok::Caret {
            return Ok(());
        }
        let caret = self.advance();
        let (n, end) = self.exponent()?;
        if self.peek().tok == Tok::Caret {
            return Err(error(
                self.peek().start,
                "exponent must be an integer literal; use parentheses for repeated powers, e.g. (x^2)^3",
            ));
        }
        let base = self.pop_operand();
        let depth = base.depth + 1;
        if depth > MAX_TREE_DEPTH {
            return Err(too_deep(caret.start));
        }
        // A power of a power multiplies the exponents.
        let mut total = i64::from(n);
        let mut inner = &base.ast;
        while let AstKind::Pow(b, m) = &inner.kind {
            total = total.saturating_mul(i64::from(*m));
            inner = b;
        }
        if total.abs() > MAX_POWER {
            return Err(error(
                caret.start,
                format!(
                    "a power of {total} is beyond the limit of ±{MAX_POWER} for model expressions (its exact expansion would grow without bound); write the quantity as a parameter"
                ),
            ));
        }
        let extent = (base.extent.0, end);
        self.operands.push(Parsed {
            ast: Ast {
                kind: AstKind::Pow(Box::new(base.ast), n),
                span: extent,
            },
            extent,
            depth,
        });
        Ok(())
    }

    /// Parses the exponent after `^`; returns its value and end offset.
    fn exponent(&mut self) -> Result<(i32, usize), ParseError> {
        let open = (self.peek().tok == Tok::LParen).then(|| self.advance());
        let negative = self.peek().tok == Tok::Minus;
        if negative {
            self.advance();
        }
        let t = self.advance();
        let value = match &t.tok {
            Tok::Number(v, true) => v.to_integer(),
            Tok::End => return Err(error(t.start, "expected an integer exponent after '^'")),
            _ => return Err(error(t.start, "exponent must be an integer literal")),
        };
        let value = if negative { -value } else { value };
        let n = value
            .to_i32()
            .ok_or_else(|| error(t.start, "exponent out of range"))?;
        let mut end = t.end;
        if let Some(open) = open {
            let close = self.advance();
            match close.tok {
                Tok::RParen => end = close.end,
                Tok::End => return Err(error(open.start, "unbalanced '(': missing ')'")),
                _ => return Err(error(close.start, "exponent must be an integer literal")),
            }
        }
        Ok((n, end))
    }

    /// The error for a missing operand at token `t` (token index `index`).
    fn missing_operand(&self, t: &Token, index: usize) -> ParseError {
        let found = self.text(t);
        match index.checked_sub(1).map(|i| &self.tokens[i]) {
            None if t.tok == Tok::RParen => error(t.start, "unbalanced ')'"),
            None => error(t.start, format!("expected an operand, found {found}")),
            Some(op) => {
                let op_text = &self.src[op.start..op.end];
                if t.tok == Tok::End {
                    error(t.start, format!("expected an operand after '{op_text}'"))
                } else {
                    error(
                        t.start,
                        format!("expected an operand after '{op_text}', found {found}"),
                    )
                }
            }
        }
    }

    fn parse(mut self) -> Result<Ast, ParseError> {
        let mut expect_operand = true;
        loop {
            let index = self.pos;
            let t = self.advance();
            if expect_operand {
                let leaf = match &t.tok {
                    Tok::Number(v, _) => AstKind::Number(v.clone()),
                    Tok::Ident(name) => AstKind::Symbol(name.clone()),
                    Tok::Minus => {
                        let at = t.start;
                        self.open(Pending::Neg(t), at)?;
                        continue;
                    }
                    Tok::LParen => {
                        let at = t.start;
                        self.open(Pending::Open(t), at)?;
                        continue;
                    }
                    _ => return Err(self.missing_operand(&t, index)),
                };
                self.operands.push(Parsed {
                    ast: Ast {
                        kind: leaf,
                        span: (t.start, t.end),
                    },
                    extent: (t.start, t.end),
                    depth: 1,
                });
                self.postfix_power()?;
                expect_operand = false;
                continue;
            }
            let binary: Option<(NodeKind, u8)> = match t.tok {
                Tok::Plus => Some((AstKind::Add, 1)),
                Tok::Minus => Some((AstKind::Sub, 1)),
                Tok::Star => Some((AstKind::Mul, 2)),
                Tok::Slash => Some((AstKind::Div, 2)),
                _ => None,
            };
            if let Some((kind, prec)) = binary {
                self.reduce_for(prec)?;
                self.pending.push(Pending::Binary(t, kind, prec));
                expect_operand = true;
                continue;
            }
            match t.tok {
                Tok::RParen => {
                    self.reduce_for(0)?;
                    let Some(Pending::Open(open)) = self.pending.pop() else {
                        return Err(error(t.start, "unbalanced ')'"));
                    };
                    self.nesting -= 1;
                    if let Some(group) = self.operands.last_mut() {
                        group.extent = (open.start, t.end);
                    }
                    self.postfix_power()?;
                }
                Tok::End => {
                    self.reduce_for(0)?;
                    if let Some(Pending::Open(open)) = self.pending.last() {
                        return Err(error(open.start, "unbalanced '(': missing ')'"));
                    }
                    return Ok(self.pop_operand().ast);
                }
                _ => {
                    let inside = self.pending.iter().any(|p| matches!(p, Pending::Open(_)));
                    let wanted = if inside {
                        "an operator or ')'"
                    } else {
                        "an operator"
                    };
                    return Err(error(
                        t.start,
                        format!("expected {wanted}, found {}", self.text(&t)),
                    ));
                }
            }
        }
    }
}

/// Parses an expression. Errors carry the byte offset of the problem.
pub fn parse_expr(src: &str) -> Result<Ast, ParseError> {
    let tokens = tokenize(src)?;
    if tokens.len() == 1 {
        return Err(error(0, "empty expression"));
    }
    Parser {
        src,
        tokens,
        pos: 0,
        operands: Vec::new(),
        pending: Vec::new(),
        nesting: 0,
    }
    .parse()
}

impl Ast {
    /// Every symbol occurrence with its span, in source order.
    pub fn symbols(&self) -> Vec<(String, (usize, usize))> {
        let mut out = Vec::new();
        let mut stack = vec![self];
        while let Some(node) = stack.pop() {
            match &node.kind {
                AstKind::Number(_) => {}
                AstKind::Symbol(name) => out.push((name.clone(), node.span)),
                AstKind::Neg(a) | AstKind::Pow(a, _) => stack.push(a),
                AstKind::Add(a, b) | AstKind::Sub(a, b) | AstKind::Mul(a, b) | AstKind::Div(a, b) => {
                    stack.push(b);
                    stack.push(a);
                }
            }
        }
        out
    }

    /// Builds the expression, with `resolve` mapping each identifier to its
    /// value (usually `Expr::var(name)`).
    ///
    /// A divisor written as a product, quotient or power (`x/((a + b)*(c +
    /// d)^2)`) is divided out factor by factor, so the written factors become
    /// separate denominator factors instead of one expanded polynomial.
    ///
    /// Errors: [`SymError::DivisionByZero`] for a division by an expression
    /// that is identically zero (such as `a/(b - b)`) or a negative power of
    /// zero; [`SymError::Overflow`] for exponents beyond
    /// [`MAX_POWI`](super::MAX_POWI). Works without recursion, so trees of
    /// any depth are safe.
    pub fn to_expr(&self, resolve: &mut dyn FnMut(&str) -> Expr) -> Result<Expr, SymError> {
        enum Step<'a> {
            Visit(&'a Ast),
            Apply(&'a AstKind),
            /// Divide the value below the `powers.len()` factor values by
            /// each factor to its power (negative: multiply), then negate if
            /// asked.
            Divide {
                powers: Vec<i64>,
                negate: bool,
            },
        }
        let mut stack = vec![Step::Visit(self)];
        let mut values: Vec<Expr> = Vec::new();
        while let Some(step) = stack.pop() {
            match step {
                Step::Visit(node) => match &node.kind {
                    AstKind::Number(r) => values.push(Expr::rational(r.clone())),
                    AstKind::Symbol(name) => values.push(resolve(name)),
                    AstKind::Neg(a) | AstKind::Pow(a, _) => {
                        stack.push(Step::Apply(&node.kind));
                        stack.push(Step::Visit(a));
                    }
                    AstKind::Div(a, b) => {
                        let (factors, negate) = divisor_factors(b)?;
                        let powers = factors.iter().map(|f| f.1).collect();
                        stack.push(Step::Divide { powers, negate });
                        for (f, _) in factors.iter().rev() {
                            stack.push(Step::Visit(f));
                        }
                        stack.push(Step::Visit(a));
                    }
                    AstKind::Add(a, b) | AstKind::Sub(a, b) | AstKind::Mul(a, b) => {
                        stack.push(Step::Apply(&node.kind));
                        stack.push(Step::Visit(b));
                        stack.push(Step::Visit(a));
                    }
                },
                Step::Apply(kind) => {
                    // Every `Apply` is pushed below the visits of its operands,
                    // each of which leaves exactly one value, so the operands
                    // are on the value stack when it runs.
                    let right = values.pop().expect("operand value is on the stack");
                    let value = match kind {
                        AstKind::Neg(_) => right.neg(),
                        AstKind::Pow(_, n) => {
                            power_fits(&right, n.unsigned_abs())?;
                            right.powi(*n)?
                        }
                        _ => {
                            let left = values.pop().expect("operand value is on the stack");
                            match kind {
                                AstKind::Add(..) => left.add(&right),
                                AstKind::Sub(..) => left.sub(&right),
                                _ => left.mul(&right),
                            }
                        }
                    };
                    values.push(bounded(value)?);
                }
                Step::Divide { powers, negate } => {
                    // As for `Apply`: the dividend and one value per factor
                    // were pushed by the visits above this step.
                    let at = values
                        .len()
                        .checked_sub(powers.len() + 1)
                        .expect("dividend and factor values are on the stack");
                    let factors = values.split_off(at + 1);
                    let mut value = values.pop().expect("dividend value is on the stack");
                    for (f, p) in factors.iter().zip(&powers) {
                        let k = u32::try_from(p.unsigned_abs()).map_err(|_| SymError::Overflow)?;
                        value = match p.cmp(&0) {
                            std::cmp::Ordering::Greater => value.div_pow(f, k)?,
                            // The factor is a divisor's divisor or has a
                            // negative exponent: it was itself divided by.
                            std::cmp::Ordering::Less if f.is_zero() => {
                                return Err(SymError::DivisionByZero);
                            }
                            std::cmp::Ordering::Less => {
                                power_fits(f, k)?;
                                value.mul(&f.pow_u32(k))
                            }
                            // `f^0 = 1`; `f` was still evaluated, so errors
                            // inside it are reported.
                            std::cmp::Ordering::Equal => value,
                        };
                    }
                    values.push(bounded(if negate { value.neg() } else { value })?);
                }
            }
        }
        // The root visit leaves exactly one value.
        Ok(values.pop().expect("the root value is on the stack"))
    }
}

/// Flattens a divisor into `(factor, power)` pairs through products,
/// quotients (negative powers), integer powers and negations (the returned
/// flag). A node reached with power 0 stays whole.
fn divisor_factors(divisor: &Ast) -> Result<DivisorFactors<'_>, SymError> {
    let mut factors: Vec<(&Ast, i64)> = Vec::new();
    let mut negate = false;
    let mut work: Vec<(&Ast, i64)> = vec![(divisor, 1)];
    while let Some((node, p)) = work.pop() {
        if p == 0 {
            factors.push((node, 0));
            continue;
        }
        match &node.kind {
            AstKind::Mul(x, y) => {
                work.push((y, p));
                work.push((x, p));
            }
            AstKind::Div(x, y) => {
                work.push((y, -p));
                work.push((x, p));
            }
            AstKind::Pow(x, e) => {
                if e.unsigned_abs() > super::MAX_POWI {
                    return Err(SymError::Overflow);
                }
                let q = p.checked_mul(i64::from(*e)).ok_or(SymError::Overflow)?;
                work.push((x, q));
            }
            AstKind::Neg(x) => {
                negate = !negate;
                work.push((x, p));
            }
            _ => factors.push((node, p)),
        }
    }
    Ok((factors, negate))
}

#[cfg(test)]
mod tests {

    /// The expanded size is bounded before the expansion: a ten-term sum to the 16th power
    /// (C(25, 9) = 2 042 975 terms) is refused without being computed, a product that grows
    /// past the limit after it is formed, and expressions within it are exact as before.
    #[test]
    fn the_expanded_size_is_bounded() {
        let expand = |text: &str| parse_expr(text).unwrap().to_expr(&mut |n| Expr::var(n));
        let ten = "(b_1+b_2+b_3+b_4+b_5+b_6+b_7+b_8+a_1+a_2)";
        let e = expand(&format!("({ten}/b_1)^16*b_1")).unwrap_err();
        // `true`: the bound of the power, so it was refused before the expansion.
        assert_eq!(e, SymError::TooLarge(2_042_975, true));
        assert!(e.to_string().contains("limit of 128"), "{e}");
        // 12 × 12 distinct products: formed, then refused.
        let twelve = |v: &str| (1..=12).map(|i| format!("{v}_{i}")).collect::<Vec<_>>().join("+");
        let e = expand(&format!("({})*({})", twelve("x"), twelve("y"))).unwrap_err();
        assert_eq!(e, SymError::TooLarge(144, false));
        // Within the limit: (a + b)^16 has its 17 binomial terms.
        assert_eq!(expand("(a+b)^16").unwrap().numerator().len(), 17);
        // A product whose cancellation keeps it small is fine whatever its operands' sizes.
        assert!(expand(&format!("({})*0", twelve("x"))).is_ok());
    }

    #[test]
    fn powers_are_bounded_including_nested_ones() {
        assert!(parse_expr("((b_1 + b_2)/b_1)^16*b_1").is_ok());
        for (text, total) in [
            ("((b_1 + b_2)/b_1)^4096*b_1", 4096),
            ("(x^4)^5", 20),
            ("x^-17", -17),
        ] {
            let e = parse_expr(text).unwrap_err();
            assert!(
                e.message
                    .contains(&format!("a power of {total} is beyond the limit")),
                "{text}: {}",
                e.message
            );
        }
        assert!(parse_expr("(x^4)^4").is_ok());
    }
    use super::*;

    fn parse(src: &str) -> Ast {
        parse_expr(src).unwrap_or_else(|e| panic!("{src:?} should parse: {e}"))
    }

    /// A compact rendering of the tree for precedence checks.
    fn shape(a: &Ast) -> String {
        match &a.kind {
            AstKind::Number(r) => r.to_string(),
            AstKind::Symbol(s) => s.clone(),
            AstKind::Neg(x) => format!("neg({})", shape(x)),
            AstKind::Add(x, y) => format!("({} + {})", shape(x), shape(y)),
            AstKind::Sub(x, y) => format!("({} - {})", shape(x), shape(y)),
            AstKind::Mul(x, y) => format!("({} * {})", shape(x), shape(y)),
            AstKind::Div(x, y) => format!("({} / {})", shape(x), shape(y)),
            AstKind::Pow(x, n) => format!("{}^{n}", shape(x)),
        }
    }

    fn value(src: &str) -> Result<Expr, SymError> {
        parse(src).to_expr(&mut |n| Expr::var(n))
    }

    fn err(src: &str) -> ParseError {
        match parse_expr(src) {
            Ok(ast) => panic!("{src:?} should not parse, got {}", shape(&ast)),
            Err(e) => e,
        }
    }

    fn q(n: i64, d: i64) -> Rational {
        Rational::new(n.into(), d.into())
    }

    #[test]
    fn precedence_and_associativity() {
        let cases = [
            ("a + b*c", "(a + (b * c))"),
            ("a*b + c", "((a * b) + c)"),
            ("a - b - c", "((a - b) - c)"),
            ("a/b*c", "((a / b) * c)"),
            ("a/b/c", "((a / b) / c)"),
            ("-x^2", "neg(x^2)"),
            ("-(b_5 + b_8)", "neg((b_5 + b_8))"),
            ("2*-x", "(2 * neg(x))"),
            ("--x", "neg(neg(x))"),
            ("a - -b", "(a - neg(b))"),
            ("x^-1", "x^-1"),
            ("x^(-1)", "x^-1"),
            ("x ^ ( 2 )", "x^2"),
            ("(x^2)^3", "x^2^3"),
            ("2*a_1/3", "((2 * a_1) / 3)"),
            ("(a + b)*(c - d)", "((a + b) * (c - d))"),
            ("  b_1\t+\nb_6 ", "(b_1 + b_6)"),
            ("a*b^2*c", "((a * b^2) * c)"),
            ("x^-16", "x^-16"),
        ];
        for (src, want) in cases {
            assert_eq!(shape(&parse(src)), want, "parsing {src:?}");
        }
    }

    #[test]
    fn exact_numbers() {
        assert_eq!(value("0.1 + 0.2"), Ok(Expr::rational(q(3, 10))));
        assert_eq!(value("1.5e-3"), Ok(Expr::rational(q(3, 2000))));
        assert_eq!(value("2.5E+2"), Ok(Expr::int(250)));
        assert_eq!(value("12e2"), Ok(Expr::int(1200)));
        assert_eq!(value(".5"), Ok(Expr::rational(q(1, 2))));
        assert_eq!(value("5."), Ok(Expr::int(5)));
        assert_eq!(value("0.000"), Ok(Expr::zero()));
        assert_eq!(value("007"), Ok(Expr::int(7)));
        assert_eq!(value("2*a_1/3"), Ok(Expr::var("a_1").scale(&q(2, 3))));
        assert_eq!(value("0.5*b_1"), Ok(Expr::var("b_1").scale(&q(1, 2))));
        assert_eq!(
            parse("1e-1000").kind,
            AstKind::Number(Rational::new(1.into(), num_traits::pow(BigInt::from(10), 1000)))
        );
        assert_eq!(
            parse("123456789012345678901234567890").kind,
            AstKind::Number(Rational::from_integer(
                "123456789012345678901234567890".parse().expect("valid integer")
            ))
        );
    }

    #[test]
    fn spans_and_symbols() {
        let src = "(a + b)*c";
        let ast = parse(src);
        assert_eq!(ast.span, (0, 9));
        let AstKind::Mul(l, r) = &ast.kind else {
            panic!("expected a product");
        };
        assert_eq!(l.span, (1, 6));
        assert_eq!(r.span, (8, 9));
        let src = "-x_1^2 + 2.5*theta/(m_t)";
        let ast = parse(src);
        assert_eq!(ast.span, (0, src.len()));
        let syms = ast.symbols();
        assert_eq!(
            syms,
            vec![
                ("x_1".to_string(), (1, 4)),
                ("theta".to_string(), (13, 18)),
                ("m_t".to_string(), (20, 23)),
            ]
        );
        for (name, (s, e)) in &syms {
            assert_eq!(&src[*s..*e], name);
        }
        let AstKind::Add(neg, _) = &ast.kind else {
            panic!("expected a sum");
        };
        assert_eq!(neg.span, (0, 6), "unary minus spans its operand");
        assert_eq!(parse("x^(-1)").span, (0, 6));
        assert_eq!(parse("((a))").span, (2, 3));
        assert_eq!(parse("a + a").symbols().len(), 2);
        assert!(parse("1 + 2").symbols().is_empty());
    }

    #[test]
    fn error_messages_and_offsets() {
        let cases: [(&str, usize, &str); 22] = [
            ("", 0, "empty expression"),
            ("   ", 0, "empty expression"),
            ("a +", 3, "expected an operand after '+'"),
            ("a + * b", 4, "expected an operand after '+', found '*'"),
            ("a * ", 4, "expected an operand after '*'"),
            ("(a + b", 0, "unbalanced '(': missing ')'"),
            ("a + b)", 5, "unbalanced ')'"),
            (")", 0, "unbalanced ')'"),
            ("()", 1, "expected an operand after '(', found ')'"),
            ("a $ b", 2, "unexpected character '$'"),
            ("a + é", 4, "unexpected character 'é'"),
            ("x^y", 2, "exponent must be an integer literal"),
            ("x^2.5", 2, "exponent must be an integer literal"),
            ("x^1e2", 2, "exponent must be an integer literal"),
            ("x^(1+1)", 4, "exponent must be an integer literal"),
            ("x^", 2, "expected an integer exponent after '^'"),
            ("x^99999999999", 2, "exponent out of range"),
            ("2x", 1, "expected an operator, found 'x'"),
            ("a b", 2, "expected an operator, found 'b'"),
            ("1e", 2, "malformed number: expected digits after 'e'"),
            ("1e+", 3, "malformed number: expected digits after 'e+'"),
            ("(a b)", 3, "expected an operator or ')', found 'b'"),
        ];
        for (src, offset, message) in cases {
            let e = err(src);
            assert_eq!((e.offset, e.message.as_str()), (offset, message), "for {src:?}");
        }
        assert!(
            err("x^2^3")
                .message
                .starts_with("exponent must be an integer literal")
        );
        assert_eq!(err("x^2^3").offset, 3);
        assert_eq!(err(".").message, "malformed number: expected a digit");
        assert_eq!(err("+x").message, "expected an operand, found '+'");
        assert!(err("1e1001").message.contains("out of range"));
        assert_eq!(
            err("a +").to_string(),
            "expected an operand after '+' (at byte 3)"
        );
    }

    #[test]
    fn nesting_and_length_limits() {
        let ok = format!("{}x{}", "(".repeat(MAX_NESTING), ")".repeat(MAX_NESTING));
        assert_eq!(parse(&ok).kind, AstKind::Symbol("x".into()));
        let deep = format!("{}x{}", "(".repeat(MAX_NESTING + 1), ")".repeat(MAX_NESTING + 1));
        let e = err(&deep);
        assert!(e.message.contains("nested too deeply"), "{e}");
        assert_eq!(e.offset, MAX_NESTING);
        let minus = format!("{}x", "-".repeat(100_000));
        assert!(err(&minus).message.contains("nested too deeply"));
        let huge = format!("{}x{}", "(".repeat(100_000), ")".repeat(100_000));
        assert!(err(&huge).message.contains("nested too deeply"));
        // Long flat chains are fine up to the tree depth limit.
        let chain = vec!["a"; MAX_TREE_DEPTH].join(" + ");
        assert_eq!(
            value(&chain),
            Ok(Expr::var("a").scale(&q(MAX_TREE_DEPTH as i64, 1)))
        );
        let too_long = vec!["a"; MAX_TREE_DEPTH + 1].join(" + ");
        assert!(err(&too_long).message.contains("too complex"));
        let long_product = vec!["a"; 5000].join("*");
        assert!(err(&long_product).message.contains("too complex"));
    }

    #[test]
    fn conversion_to_expressions() {
        let e = parse("b_1 + 2*b_6")
            .to_expr(&mut |n| {
                if n == "b_6" { Expr::int(10) } else { Expr::var(n) }
            })
            .expect("defined");
        assert_eq!(e, Expr::var("b_1") + Expr::int(20));
        assert_eq!(value("x/(y - y)"), Err(SymError::DivisionByZero));
        // Huge powers no longer reach the conversion: the parser bounds them (MAX_POWER).
        assert!(parse_expr("x^5000").is_err());
        assert!(parse_expr("1/x^5000").is_err());
        assert_eq!(value("0^-1"), Err(SymError::DivisionByZero));
        assert_eq!(value("0^0"), Ok(Expr::one()));
        // Written divisor factors become separate denominator factors.
        let e = value("x/((a + b)*(c + d)^2)").expect("defined");
        assert_eq!(e.denominator_factors().len(), 2);
        assert_eq!(e.to_text(), "x/((a + b)*(c + d)^2)");
        assert_eq!(
            value("x/(a/(b + c))").expect("defined").to_text(),
            "(b*x + c*x)/a"
        );
        assert_eq!(value("1/(-(a + b))").expect("defined").to_text(), "-1/(a + b)");
        assert_eq!(value("a/(b^0)"), Ok(Expr::var("a")));
        assert_eq!(value("a/(x/x)"), Ok(Expr::var("a")));
        assert_eq!(value("(a + b)*c/((a + b)*d)").expect("defined").to_text(), "c/d");
        // Zero divisors are reported however they are written.
        assert_eq!(value("a/(1/(b - b))"), Err(SymError::DivisionByZero));
        assert_eq!(value("a/(0^-1)"), Err(SymError::DivisionByZero));
        assert_eq!(value("a/((1/(b - b))^0)"), Err(SymError::DivisionByZero));
        assert_eq!(value("a/((b - b)*c)"), Err(SymError::DivisionByZero));
        // The factored path agrees with plain division.
        let plain = Expr::var("x")
            .div(&value("(a + b)*(c + d)^2").expect("defined"))
            .expect("non-zero");
        assert_eq!(
            plain
                .sub(&value("x/((a + b)*(c + d)^2)").expect("defined"))
                .to_text(),
            "0"
        );
    }

    #[test]
    fn deep_user_built_trees_convert_without_recursion() {
        let mut ast = Ast {
            kind: AstKind::Symbol("x".into()),
            span: (0, 1),
        };
        for _ in 0..50_000 {
            ast = Ast {
                kind: AstKind::Add(
                    Box::new(ast),
                    Box::new(Ast {
                        kind: AstKind::Number(q(1, 1)),
                        span: (0, 1),
                    }),
                ),
                span: (0, 1),
            };
        }
        assert_eq!(ast.symbols().len(), 1);
        let e = ast.to_expr(&mut |n| Expr::var(n)).expect("defined");
        assert_eq!(e, Expr::var("x") + Expr::int(50_000));
        // Dropping a deep tree recurses; take it apart iteratively instead.
        let mut node = ast;
        while let AstKind::Add(l, _) = node.kind {
            node = *l;
        }
    }
}
