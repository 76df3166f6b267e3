//! Floating-point numbers as text, fast: the shortest digits that read back as the same
//! `f64` (a time-history CSV of a minute at 1 kHz is 1.6 million numbers; with the standard
//! formatter they were most of `ridegen simulate`'s time).
//!
//! The digits come from [`ryu`] (Adams, "Ryū: fast float-to-string conversion", PLDI 2018):
//! the shortest round-trip digits, as the standard library's Grisu/Dragon formatter gives,
//! several times faster. Two layouts:
//!
//! - [`Formatter::shortest_into`]: ryu's own — decimal for moderate magnitudes (`-0.00125`,
//!   `771.45`, `1.0`), exponent otherwise (`1e-7`, `1.5e300`) — written as ryu writes it, the
//!   fastest;
//! - [`Formatter::plain_into`]: Rust's `{}` layout (`0.0025`, `60`, no exponent), for values
//!   people read as numbers, such as times.
//!
//! The digits are the standard library's except where two shortest candidates are exactly as
//! close (a tie, e.g. `1149636667324797.25`): both libraries then write a digit string of the
//! same length that reads back as the same number, but may round the tie differently in the
//! last digit.

/// Reusable buffers for formatting; one per writer.
#[derive(Default)]
pub struct Formatter {
    ryu: ryu::Buffer,
    out: Vec<u8>,
}

/// The decimal digits `d₁d₂…` (no leading or trailing zeros) and the exponent `e` of a finite,
/// non-zero number `0.d₁d₂… × 10^e` that ryu wrote as `text` (sign removed): one pass over the
/// bytes (`123.456`, `1.5e-7`, `1e20`, `0.0012`).
fn decompose(text: &[u8], digits: &mut [u8; 24]) -> (usize, i32) {
    // Every digit of the mantissa, and how many come before the point.
    let (mut len, mut before_point, mut leading_zeros) = (0usize, None, 0i32);
    let mut i = 0;
    while i < text.len() && text[i] != b'e' {
        match text[i] {
            b'.' => before_point = Some(len as i32 + leading_zeros),
            b'0' if len == 0 => leading_zeros += 1,
            b => {
                if len < digits.len() {
                    digits[len] = b;
                    len += 1;
                }
            }
        }
        i += 1;
    }
    let point = before_point.unwrap_or(len as i32 + leading_zeros) - leading_zeros;
    let mut exponent = 0i32;
    if i < text.len() {
        let negative = text.get(i + 1) == Some(&b'-');
        for &b in &text[i + 1 + usize::from(negative)..] {
            exponent = exponent * 10 + i32::from(b.wrapping_sub(b'0'));
        }
        if negative {
            exponent = -exponent;
        }
    }
    while len > 0 && digits[len - 1] == b'0' {
        len -= 1;
    }
    (len, point + exponent)
}

/// The text of a number ryu does not write: NaN, the infinities and the zeros (`zero` is the
/// layout's zero, `0e0` or `0`).
fn special(x: f64, zero: &'static str, negative_zero: &'static str) -> Option<&'static str> {
    if x.is_nan() {
        Some("NaN")
    } else if x == f64::INFINITY {
        Some("inf")
    } else if x == f64::NEG_INFINITY {
        Some("-inf")
    } else if x == 0.0 {
        Some(if x.is_sign_negative() { negative_zero } else { zero })
    } else {
        None
    }
}

impl Formatter {
    /// A formatter.
    pub fn new() -> Self {
        Self::default()
    }

    /// `x` in ryu's layout, appended to `out` (non-finite values as `NaN`, `inf`, `-inf`).
    #[inline]
    pub fn shortest_into(&mut self, x: f64, out: &mut Vec<u8>) {
        out.extend_from_slice(self.ryu.format(x).as_bytes());
    }

    /// `x` as `format!("{x}")` writes it (no exponent: `1e-7` is `0.0000001`), appended to
    /// `out`.
    pub fn plain_into(&mut self, x: f64, out: &mut Vec<u8>) {
        if let Some(s) = special(x, "0", "-0") {
            out.extend_from_slice(s.as_bytes());
            return;
        }
        if x < 0.0 {
            out.push(b'-');
        }
        let mut digits = [0u8; 24];
        let (len, point) = decompose(self.ryu.format_finite(x.abs()).as_bytes(), &mut digits);
        let digits = &digits[..len];
        if point <= 0 {
            out.extend_from_slice(b"0.");
            out.extend(std::iter::repeat_n(b'0', point.unsigned_abs() as usize));
            out.extend_from_slice(digits);
        } else if point as usize >= len {
            out.extend_from_slice(digits);
            out.extend(std::iter::repeat_n(b'0', point as usize - len));
        } else {
            out.extend_from_slice(&digits[..point as usize]);
            out.push(b'.');
            out.extend_from_slice(&digits[point as usize..]);
        }
    }

    /// `x` as `format!("{x}")` writes it.
    pub fn plain(&mut self, x: f64) -> &str {
        let mut out = std::mem::take(&mut self.out);
        out.clear();
        self.plain_into(x, &mut out);
        self.out = out;
        std::str::from_utf8(&self.out).unwrap_or("NaN")
    }
}

/// A value a user gave, echoed in a message ([`ridegen_runtime::float::Echo`]: plain for
/// moderate magnitudes, with an exponent at the extremes — never hundreds of zeros).
pub fn echo(x: f64) -> String {
    ridegen_runtime::float::Echo(x).to_string()
}

#[cfg(test)]
mod tests {

    /// Echoed values read back exactly and stay short at both ends of the range.
    #[test]
    fn echo_is_short_and_exact() {
        for (x, t) in [(60.0, "60"), (0.5, "0.5"), (5e-324, "5e-324"), (-1e300, "-1e300")] {
            assert_eq!(echo(x), t);
        }
        for x in [18446744073709551616.0, 2.2e-308, 1.0 / 3.0, f64::MAX] {
            let t = echo(x);
            assert!(t.len() <= 24, "{t}");
            assert_eq!(t.parse::<f64>().unwrap(), x);
        }
        assert_eq!(echo(f64::NAN), "NaN");
    }

    use super::*;

    /// Both layouts against the standard library on special values, boundaries and 300 000
    /// random bit patterns (every exponent, subnormals included): `plain` is `{}` (up to a
    /// tie's last digit), `shortest` reads back as the same number with as many significant
    /// digits as `{:e}` writes.
    #[test]
    fn both_layouts_are_the_standard_shortest_digits() {
        let mut f = Formatter::new();
        let (mut ties, mut total) = (0, 0);
        let significant = |text: &str| {
            let mantissa = text.split(['e', 'E']).next().unwrap_or("");
            let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
            digits.trim_start_matches('0').trim_end_matches('0').len()
        };
        let mut check = |x: f64| {
            total += 1;
            let mut out = Vec::new();
            f.shortest_into(x, &mut out);
            let shortest = String::from_utf8(out).expect("ascii");
            let back: f64 = shortest.parse().expect("a number");
            assert!(
                back.to_bits() == x.to_bits() || (x.is_nan() && back.is_nan()),
                "{shortest} reads back as {back}, not {x:e}"
            );
            if x.is_finite() && x != 0.0 {
                assert_eq!(
                    significant(&shortest),
                    significant(&format!("{x:e}")),
                    "{shortest}"
                );
            }
            let (ours, std) = (f.plain(x).to_string(), format!("{x}"));
            if ours != std {
                // A tie: as short, and the same number when read back.
                let back: f64 = ours.parse().expect("a number");
                assert!(
                    ours.len() == std.len() && back.to_bits() == x.to_bits(),
                    "{ours} vs the standard {std} (bits {:#x})",
                    x.to_bits()
                );
                ties += 1;
            }
        };
        for x in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            100.0,
            123456.789,
            1e-300,
            -1.25e-3,
            0.0025,
            59.999,
            1e21,
            1e22,
            1e-7,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            f64::EPSILON,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            check(x);
        }
        for i in 0..60_001 {
            check(i as f64 * 1e-3);
        }
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        for _ in 0..300_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            check(f64::from_bits(state));
        }
        // Ties are rare (exact halves between the two shortest candidates).
        assert!(ties * 1000 < total, "{ties} ties in {total}");
    }
}
