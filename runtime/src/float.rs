//! Comparisons that keep NaN, and a value echoed in a message.
//!
//! `f64::max` and `f64::min` return the other operand when one is NaN, so a running maximum
//! of errors, or the worst case of an objective, silently forgets a NaN. Every aggregate in
//! ridegen that must not forget one uses these instead.

/// The larger of `a` and `b`, or NaN if either is NaN.
#[inline]
pub fn max_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// The smaller of `a` and `b`, or NaN if either is NaN.
#[inline]
pub fn min_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_is_kept_on_either_side() {
        assert!(max_nan(f64::NAN, 1.0).is_nan());
        assert!(max_nan(1.0, f64::NAN).is_nan());
        assert!(min_nan(f64::NAN, 1.0).is_nan());
        assert!(min_nan(1.0, f64::NAN).is_nan());
        assert_eq!(max_nan(1.0, 2.0), 2.0);
        assert_eq!(min_nan(1.0, 2.0), 1.0);
        assert_eq!(max_nan(f64::NEG_INFINITY, -3.0), -3.0);
        // The fold that tests use: a NaN anywhere survives to the end.
        let worst = [0.1, f64::NAN, 0.3].iter().fold(0.0, |m, &x| max_nan(m, x));
        assert!(worst.is_nan());
    }
}

/// A value a user gave, for a message: the shortest digits that read back as it (the standard
/// formatter's), plain for moderate magnitudes (`60`, `0.5`, `-0.0001`) and with an exponent
/// below 1e-5 or from 1e16 up (`5e-324`, `1.8446744073709552e19`) — never hundreds of zeros.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Echo(pub f64);

impl core::fmt::Display for Echo {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let v = self.0;
        if v.is_finite() && v != 0.0 && !(1e-5..1e16).contains(&v.abs()) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}
