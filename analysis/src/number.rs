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

/// A number for people — the one formatter of every human text output (text and Markdown
/// reports, the card, the variation and study text, plot labels and ticks); JSON and CSV keep
/// full precision and never use it.
///
/// Rules, after rounding to [`Eng::digits`] significant digits (3 by default; the rounding is
/// done first, so `999.95` is `1.00 k`, never `1000`):
///
/// - **plain decimals at moderate magnitudes**: `0.634`, `1.05`, `12.3`, `4512` — from 0.1 to
///   below 1000 with a unit that takes an SI prefix, from 0.001 to below a million otherwise
///   (`16000`, `45123 kg`: a table whose column heading carries the unit reads best in plain
///   digits); the integer part of a plain number is never rounded away (`4512 kg`, not
///   `4510 kg`);
/// - **SI prefixes** (p n µ m k M G T) outside that span on a unit that takes one — a unit whose
///   first factor is N, m, s, Hz, rad, W, J or Pa without a power: `39.4 kN/m`,
///   `7.20 kN·s/m`, `11.8 mm`, `2.50 mm/s²`; a dimensionless number gets the large prefixes
///   only, from a million, written on the number (`1.20M`), since `m` would read as metres
///   ([`Eng::compact`], for plot labels: from 10 000, `39.4k`);
/// - **an exponent only at the extremes**: beyond the prefixes, or below 0.001 without a
///   prefixable unit (`1.23e-5`, `6.40e-5 m³`, `4.51e6 kg`);
/// - zero is `0`, NaN `NaN`, the infinities `inf` and `-inf`, each followed by the unit.
///
/// [`Eng::trimmed`] drops the trailing zeros of the digits (`2M`, `0.5`, `1e-6`): for tick
/// labels at round values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eng<'a> {
    value: f64,
    unit: &'a str,
    digits: usize,
    trim: bool,
    compact: bool,
}

/// `v` to 3 significant digits, dimensionless ([`Eng`]).
pub fn eng(v: f64) -> String {
    Eng::new(v).to_string()
}

/// `v` to 3 significant digits with its unit and an SI prefix where the unit takes one
/// ([`Eng`]): `39.4 kN/m`.
pub fn eng_unit(v: f64, unit: &str) -> String {
    Eng::new(v).unit(unit).to_string()
}

/// The SI prefixes from pico to tera, by the exponent of their power of 1000 (`-4..=4`).
const PREFIXES: [&str; 9] = ["p", "n", "µ", "m", "", "k", "M", "G", "T"];

/// The unit factors that take an SI prefix (a kilogram already has one; a power such as `m²`
/// would apply the prefix to the power).
const PREFIXABLE: [&str; 8] = ["N", "m", "s", "Hz", "rad", "W", "J", "Pa"];

/// Whether `unit` takes an SI prefix: its first factor is one of [`PREFIXABLE`].
fn prefixable(unit: &str) -> bool {
    let first = unit.split(['·', '/', '*', ' ', '(', ')']).next().unwrap_or("");
    PREFIXABLE.contains(&first)
}

impl<'a> Eng<'a> {
    /// `value`, dimensionless, to 3 significant digits.
    pub fn new(value: f64) -> Self {
        Eng {
            value,
            unit: "",
            digits: 3,
            trim: false,
            compact: false,
        }
    }

    /// With `unit` (SI, e.g. `N/m`), written after the number and prefixed where it takes a
    /// prefix.
    pub fn unit(self, unit: &'a str) -> Self {
        Eng { unit, ..self }
    }

    /// To `digits` significant digits (clamped to 1..=6).
    pub fn digits(self, digits: usize) -> Self {
        Eng {
            digits: digits.clamp(1, 6),
            ..self
        }
    }

    /// Without trailing zeros in the digits (`2M`, `0.5`): for tick labels.
    pub fn trimmed(self) -> Self {
        Eng { trim: true, ..self }
    }

    /// Short, for plot labels and ticks where width is scarce: a dimensionless number takes
    /// the prefix `k` from 10 000 (`39.4k`, `20k`) instead of plain digits up to a million.
    pub fn compact(self) -> Self {
        Eng {
            compact: true,
            ..self
        }
    }

    /// The number without its unit's prefix applied: `(text of the number, prefix)`.
    fn parts(&self) -> (String, &'static str) {
        let v = self.value;
        if v.is_nan() {
            return ("NaN".into(), "");
        }
        if v.is_infinite() {
            return (if v > 0.0 { "inf" } else { "-inf" }.into(), "");
        }
        if v == 0.0 {
            return ("0".into(), "");
        }
        let with_unit = prefixable(self.unit);
        let dimensionless = self.unit.trim().is_empty();
        // Plain-decimal span of the rounded value's decimal exponent.
        let plain = if with_unit {
            -1..3
        } else if self.compact && dimensionless {
            -3..4
        } else {
            -3..6
        };
        let n = self.digits;
        let (mut digits, exp) = round_to(v.abs(), n);
        // The integer part of a plain number is kept whole (4512, not 4510): rounded again to
        // every integer digit — unless that undoes a carry (999.7 stays 1000, not 999.7).
        if plain.contains(&exp) && exp + 1 > n as i32 {
            let (whole, e) = round_to(v.abs(), (exp + 1) as usize);
            if e == exp {
                digits = whole;
            }
        }
        let sign = if v < 0.0 { "-" } else { "" };
        let (body, prefix) = if plain.contains(&exp) {
            (place(&digits, exp), "")
        } else {
            let group = exp.div_euclid(3);
            let lowest = if with_unit { -4 } else { 1 };
            if (with_unit || dimensionless) && (lowest..=4).contains(&group) {
                let prefix = PREFIXES[(group + 4) as usize];
                (place(&digits, exp - 3 * group), prefix)
            } else {
                let mantissa = place(&digits, 0);
                (format!("{mantissa}e{exp}"), "")
            }
        };
        let body = if self.trim { trim_zeros(&body) } else { body };
        (format!("{sign}{body}"), prefix)
    }
}

/// The `n` significant digits of `a > 0` rounded (as the standard library's `{:e}` rounds)
/// and the decimal exponent of the first: `999.95, 3` → `("100", 3)`.
fn round_to(a: f64, n: usize) -> (String, i32) {
    let s = format!("{a:.prec$e}", prec = n.saturating_sub(1));
    let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
    (m.replace('.', ""), e.parse().unwrap_or(0))
}

/// `digits` (`d₁d₂…`) as a decimal whose first digit has the exponent `exp`: `("634", -1)` →
/// `0.634`, `("451", 3)` → `4510`.
fn place(digits: &str, exp: i32) -> String {
    if exp < 0 {
        format!("0.{}{digits}", "0".repeat((-exp - 1) as usize))
    } else {
        let int = exp as usize + 1;
        if digits.len() <= int {
            format!("{digits}{}", "0".repeat(int - digits.len()))
        } else {
            format!("{}.{}", &digits[..int], &digits[int..])
        }
    }
}

/// `body` without the trailing zeros of its fraction (and without a bare point), exponent kept.
fn trim_zeros(body: &str) -> String {
    let (m, e) = body.split_once('e').map_or((body, None), |(m, e)| (m, Some(e)));
    let m = if m.contains('.') {
        m.trim_end_matches('0').trim_end_matches('.')
    } else {
        m
    };
    e.map_or_else(|| m.to_string(), |e| format!("{m}e{e}"))
}

impl std::fmt::Display for Eng<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (number, prefix) = self.parts();
        let unit = self.unit.trim();
        let text = if unit.is_empty() {
            format!("{number}{prefix}")
        } else {
            format!("{number} {prefix}{unit}")
        };
        // Padding and alignment (`{:>9}`) apply to the whole text.
        f.pad(&text)
    }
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

    /// The formatter's rules, each case written out by hand.
    #[test]
    fn eng_rounds_prefixes_and_keeps_specials() {
        let cases: [(f64, &str, &str); 38] = [
            (39432.15, "N/m", "39.4 kN/m"),
            (7200.0, "N·s/m", "7.20 kN·s/m"),
            (0.634, "", "0.634"),
            (0.0118, "m", "11.8 mm"),
            (0.597525, "m/s^2", "0.598 m/s^2"),
            (999.95, "N", "1.00 kN"),
            (999.49, "N", "999 N"),
            (999.5, "N", "1.00 kN"),
            (999.95, "", "1000"),
            (999.7, "kg", "1000 kg"),
            (4999.6, "kg", "5000 kg"),
            (9999.6, "", "10000"),
            (99.95, "", "100"),
            (0.099995, "m", "0.100 m"),
            (0.09994, "m", "99.9 mm"),
            (-0.0118, "m", "-11.8 mm"),
            (-39432.15, "", "-39432"),
            (0.0, "N/m", "0 N/m"),
            (-0.0, "", "0"),
            (f64::NAN, "", "NaN"),
            (f64::INFINITY, "N", "inf N"),
            (f64::NEG_INFINITY, "", "-inf"),
            (4512.0, "kg", "4512 kg"),
            (45123.0, "kg", "45123 kg"),
            (4.5123e6, "kg", "4.51e6 kg"),
            (6.4e-5, "m³", "6.40e-5 m³"),
            (0.00123, "", "0.00123"),
            (0.000123, "", "1.23e-4"),
            (1.2e6, "", "1.20M"),
            (3.5e15, "", "3.50e15"),
            (2.5e-3, "m/s²", "2.50 mm/s²"),
            (1.5e-13, "m", "1.50e-13 m"),
            (4e-7, "s", "400 ns"),
            (1.234e9, "Pa", "1.23 GPa"),
            (1.6734, "Hz", "1.67 Hz"),
            (5e-324, "", "4.94e-324"),
            (f64::MAX, "N", "1.80e308 N"),
            (12.0, "(m/s^2)^2/Hz", "12.0 (m/s^2)^2/Hz"),
        ];
        for (v, unit, want) in cases {
            assert_eq!(Eng::new(v).unit(unit).to_string(), want, "{v:e} {unit}");
        }
    }

    #[test]
    fn eng_digits_trim_and_padding() {
        assert_eq!(Eng::new(1.6734).digits(4).unit("Hz").to_string(), "1.673 Hz");
        assert_eq!(Eng::new(11.01).digits(4).to_string(), "11.01");
        assert_eq!(Eng::new(0.07918).digits(4).to_string(), "0.07918");
        assert_eq!(Eng::new(37390.0).digits(4).unit("N").to_string(), "37.39 kN");
        assert_eq!(Eng::new(9999.95).digits(4).to_string(), "10000");
        assert_eq!(Eng::new(1.23456e6).digits(4).to_string(), "1.235M");
        assert_eq!(Eng::new(20000.0).trimmed().to_string(), "20000");
        assert_eq!(Eng::new(2e6).trimmed().to_string(), "2M");
        assert_eq!(Eng::new(20000.0).trimmed().compact().to_string(), "20k");
        assert_eq!(Eng::new(39432.15).compact().to_string(), "39.4k");
        assert_eq!(Eng::new(9999.6).compact().to_string(), "10.0k");
        assert_eq!(Eng::new(4512.0).compact().to_string(), "4512");
        assert_eq!(Eng::new(45123.0).unit("kg").compact().to_string(), "45123 kg");
        assert_eq!(Eng::new(0.5).trimmed().to_string(), "0.5");
        assert_eq!(Eng::new(1e-6).trimmed().to_string(), "1e-6");
        assert_eq!(Eng::new(100.0).trimmed().to_string(), "100");
        assert_eq!(format!("{:>9}", Eng::new(0.634)), "    0.634");
        assert_eq!(format!("{:<7}|", Eng::new(1.0).unit("m")), "1.00 m |");
        assert_eq!(eng(0.397), "0.397");
        assert_eq!(eng_unit(150e3, "N/m"), "150 kN/m");
    }

    /// Over many magnitudes and both signs the text reads back within half a unit of its last
    /// digit, and it is short.
    #[test]
    fn eng_reads_back_within_its_rounding() {
        let scale = |p: &str| match p {
            "p" => 1e-12,
            "n" => 1e-9,
            "µ" => 1e-6,
            "m" => 1e-3,
            "k" => 1e3,
            "M" => 1e6,
            "G" => 1e9,
            "T" => 1e12,
            _ => 1.0,
        };
        let mut x = 1.234_567e-14;
        while x < 1e16 {
            for v in [x, -x, x * 7.77] {
                for unit in ["", "N"] {
                    let t = Eng::new(v).unit(unit).to_string();
                    assert!(t.chars().count() <= 12, "{t}");
                    let number = t.trim_end_matches(unit).trim_end();
                    let (digits, prefix) = match number.char_indices().last() {
                        Some((i, c)) if c.is_alphabetic() && !number.contains('e') => {
                            (&number[..i], &number[i..])
                        }
                        _ => (number, ""),
                    };
                    let back: f64 = digits.trim().parse::<f64>().expect(&t) * scale(prefix);
                    // Three significant digits: within 0.5 % (NaN fails).
                    assert!((back - v).abs() <= 5e-3 * v.abs(), "{v:e} → {t}");
                }
            }
            x *= 3.7;
        }
    }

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
